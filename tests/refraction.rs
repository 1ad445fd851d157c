//! Refraction end to end: an NFF scene with transmitters (a glass sphere, a glass cube whose
//! inner faces reflect totally past the critical angle, a mirror and a matte floor) through the
//! loader, the world, every accelerator and the renderer, in both precisions.

use sahara::accel::AccelKind;
use sahara::scene::nff;
use sahara::shade::{Control, Film, RenderStats, Settings};
use std::path::Path;

const SCENE: &str = "\
v
from 0.3 2.2 6
at 0 0.7 0
up 0 1 0
angle 45
hither 1
resolution 80 60
b 0.2 0.3 0.5
l 3 6 4
l -4 5 2 0.6 0.6 0.5
# floor
f 0.8 0.7 0.6 1 0 0 0 0
p 4
-5 0 -5
-5 0 5
5 0 5
5 0 -5
# mirror
f 0.1 0.1 0.1 0.2 0.8 100 0 0
p 4
-3 0 -2.5
3 0 -2.5
3 3 -2.5
-3 3 -2.5
# glass sphere, some reflection
f 1 1 1 0.05 0.1 200 0.85 1.5
s 0.8 0.8 0.4 0.8
# glass cube just above the floor (faces counterclockwise seen from outside), no reflection:
# its mirror rays are total internal reflections only
f 0.9 1 0.9 0.05 0 1 0.9 1.6
p 4
-0.7 0.02 -0.6
-0.7 1.2 -0.6
-0.7 1.2 0.6
-0.7 0.02 0.6
p 4
-1.9 0.02 -0.6
-1.9 0.02 0.6
-1.9 1.2 0.6
-1.9 1.2 -0.6
p 4
-1.9 1.2 -0.6
-1.9 1.2 0.6
-0.7 1.2 0.6
-0.7 1.2 -0.6
p 4
-1.9 0.02 -0.6
-0.7 0.02 -0.6
-0.7 0.02 0.6
-1.9 0.02 0.6
p 4
-1.9 0.02 0.6
-0.7 0.02 0.6
-0.7 1.2 0.6
-1.9 1.2 0.6
p 4
-1.9 0.02 -0.6
-1.9 1.2 -0.6
-0.7 1.2 -0.6
-0.7 0.02 -0.6
";

fn scene() -> sahara::scene::Scene {
    let s = nff::parse(SCENE, Path::new("glass.nff")).unwrap();
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    s
}

/// Renders the scene with `kind` in f32 (`double` false) or f64, at depth `depth`.
fn render(kind: AccelKind, double: bool, depth: u32) -> (Film, RenderStats) {
    let scene = scene();
    let (w, h) = scene.resolution.unwrap();
    let settings = Settings {
        max_depth: depth,
        tile_size: 7,
        ..Settings::default()
    };
    let c = scene.camera.as_ref().unwrap();
    let out = if double {
        use sahara::shade::double as s;
        let world = s::World::new(&scene).unwrap();
        let accel = sahara::accel::double::Accel::build(kind, &world);
        let camera = s::Camera::from_scene(c, w, h).unwrap();
        s::render(&world, &accel, &camera, &settings, Control::default()).unwrap()
    } else {
        use sahara::shade as s;
        let world = s::World::new(&scene).unwrap();
        let accel = sahara::accel::Accel::build(kind, &world);
        let camera = s::Camera::from_scene(c, w, h).unwrap();
        s::render(&world, &accel, &camera, &settings, Control::default()).unwrap()
    };
    (out.film, out.stats)
}

/// Brute force, the BSP and the kd-tree make the same image with the same rays and hits, in
/// each precision; the render refracts, and reflects totally inside the cube.
#[test]
fn every_accelerator_refracts_the_same_in_both_precisions() {
    for double in [false, true] {
        let (film, stats) = render(AccelKind::None, double, 4);
        let (r, h) = (stats.rays, stats.hits);
        assert!(r.refraction > 500 && h.refraction > 500, "{double}: {r:?}");
        assert!(
            h.refraction < r.refraction,
            "some leave into the sky: {h:?}"
        );
        for kind in [AccelKind::Bsp, AccelKind::Kd] {
            let (f, s) = render(kind, double, 4);
            assert!(
                f == film,
                "{kind:?} (f64 {double}) image differs from brute force"
            );
            assert_eq!(
                (s.rays, s.hits),
                (stats.rays, stats.hits),
                "{kind:?} {double}"
            );
        }
    }
}

/// With only the cube transmitting and no mirror, every hit on the cube casts a mirror ray
/// and, unless the reflection is total, a transmitted one: the eye's hits (from outside) cast
/// both, and deeper the inner faces reflect totally, so reflections outnumber refractions.
/// f32 and f64 see the same scene (the images differ only where rounding tips a ray across an
/// edge).
#[test]
fn total_internal_reflection_and_the_depth_limit() {
    let text = SCENE
        .replace("f 0.1 0.1 0.1 0.2 0.8 100 0 0", "f 0.1 0.1 0.1 1 0 1 0 0")
        .replace("f 1 1 1 0.05 0.1 200 0.85 1.5", "f 1 1 1 1 0 1 0 0");
    let scene = nff::parse(&text, Path::new("cube.nff")).unwrap();
    let (w, h) = scene.resolution.unwrap();
    let world = sahara::shade::World::new(&scene).unwrap();
    let accel = sahara::accel::Accel::build(AccelKind::Kd, &world);
    let camera = sahara::shade::Camera::from_scene(scene.camera.as_ref().unwrap(), w, h).unwrap();
    let run = |max_depth| {
        let settings = Settings {
            max_depth,
            ..Settings::default()
        };
        sahara::shade::render(&world, &accel, &camera, &settings, Control::default())
            .unwrap()
            .stats
    };
    let (d1, d4) = (run(1), run(4));
    assert_eq!(
        d1.rays.reflection, d1.rays.refraction,
        "depth 1: the eye's hits on the cube"
    );
    assert!(d1.rays.refraction > 100, "{:?}", d1.rays);
    assert!(
        d4.rays.reflection > d4.rays.refraction + 50,
        "total internal reflections: {:?}",
        d4.rays
    );
    assert!(d4.rays.refraction > d1.rays.refraction);

    let (a, _) = render(AccelKind::Kd, false, 4);
    let (b, _) = render(AccelKind::Kd, true, 4);
    let differ = a
        .pixels()
        .iter()
        .zip(b.pixels())
        .filter(|(p, q)| (**p - **q).abs().max_element() > 1.0 / 255.0)
        .count();
    assert!(differ * 100 < a.pixels().len(), "{differ} pixels differ");
}
