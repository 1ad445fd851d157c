//! The SPD's scenes with glass, `gears` and `mount`, at the SPD's test settings (513 x 513 eye
//! rays, at most 5 levels: `max_depth` 4), against the ray counts the SPD publishes for them:
//! a classic Whitted ray tracer lands within about 10 % of each.

use sahara::accel::{Accel, AccelKind};
use sahara::shade::{render, ByKind, Camera, Control, Settings, World};

/// Eye rays that hit, reflected, refracted and shadow rays of one render.
fn spd_counts(scene: &sahara::scene::Scene) -> [u64; 4] {
    let world = World::new(scene).unwrap();
    let accel = Accel::build(AccelKind::Kd, &world);
    let camera = Camera::from_scene(scene.camera.as_ref().unwrap(), 513, 513).unwrap();
    let settings = Settings {
        max_depth: 4,
        ..Settings::default()
    };
    let out = render(&world, &accel, &camera, &settings, Control::default()).unwrap();
    let (r, h): (ByKind, ByKind) = (out.stats.rays, out.stats.hits);
    [h.primary, r.reflection, r.refraction, r.shadow]
}

fn assert_within_10_percent(name: &str, got: [u64; 4], spd: [u64; 4]) {
    eprintln!("{name}: sahara {got:?}, SPD {spd:?}");
    for (k, (g, s)) in ["eye hits", "reflected", "refracted", "shadow"]
        .iter()
        .zip(got.iter().zip(spd))
    {
        let off = (*g as f64 - s as f64) / s as f64;
        assert!(
            off.abs() < 0.10,
            "{name} {k}: {g} against {s} ({:+.1} %)",
            off * 100.0
        );
    }
}

#[test]
fn gears_casts_the_spds_rays() {
    let got = spd_counts(&sahara::spd::gears(sahara::spd::GEARS_SIZE_FACTOR));
    assert_within_10_percent("gears", got, [245_086, 304_643, 207_564, 2_246_955]);
}

#[test]
fn mount_casts_the_spds_rays() {
    let got = spd_counts(&sahara::spd::mount(sahara::spd::MOUNT_SIZE_FACTOR));
    assert_within_10_percent("mount", got, [173_125, 354_769, 354_769, 412_922]);
}
