//! AOVs against analytic answers on small scenes: the depth of a sphere seen head-on, its
//! normal facing the camera, the material's albedo, primitive ids that brute force, the BSP and
//! the kd-tree agree on (with the image bit for bit), in f32 and f64; per-pixel counts summed
//! over the image equal to the render's totals; tiles reported to the observer cover the image.

use accel::{AccelKind, AccelParams};
use glam::{DVec3, Vec3};
use scene::{Light, Material, Scene, SphereDesc};
use shade::{Aov, AovSet, Control, Precision, Rendered, Settings, TileDone, Window, F32, F64};
use std::path::Path;
use std::sync::Mutex;

fn example() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/example.nff");
    scene::load(&path).expect("the example scene loads")
}

/// A unit sphere at the origin, red with `Kd = 0.7`, seen from `z = 5` along `-z`.
fn sphere() -> Scene {
    Scene {
        spheres: vec![SphereDesc {
            center: DVec3::ZERO,
            radius: 1.0,
            material: 0,
        }],
        materials: vec![Material {
            color: Vec3::new(0.9, 0.2, 0.1),
            kd: 0.7,
            ..Material::default()
        }],
        lights: vec![Light {
            position: DVec3::new(0.0, 0.0, 5.0),
            color: None,
        }],
        camera: Some(scene::Camera {
            from: DVec3::new(0.0, 0.0, 5.0),
            at: DVec3::ZERO,
            up: DVec3::Y,
            fov_y_deg: 45.0,
            hither: 0.0,
        }),
        ..Scene::default()
    }
}

fn render<P: Precision>(scene: &Scene, kind: AccelKind, w: u32, h: u32, s: &Settings) -> Rendered {
    let world = P::world(scene).unwrap();
    let camera = P::camera(scene.camera.as_ref(), &world, w, h).unwrap();
    let accel = P::build_accel(kind, &world, &AccelParams::default());
    P::render(&world, &accel, &camera, s, Control::default()).unwrap()
}

fn all_aovs() -> Settings {
    Settings {
        aovs: AovSet::all(),
        ..Settings::default()
    }
}

fn sphere_head_on<P: Precision>() {
    // 9x9: the centre pixel's ray runs along the axis.
    let out = render::<P>(&sphere(), AccelKind::Kd, 9, 9, &all_aovs());
    let c = out.aovs.get(4, 4);
    assert!((c.depth - 4.0).abs() < 1e-5, "{}", c.depth);
    assert!(
        (Vec3::from(c.normal) - Vec3::Z).length() < 1e-5,
        "{:?}",
        c.normal
    );
    assert_eq!(c.albedo, Vec3::new(0.9, 0.2, 0.1) * 0.7);
    assert_eq!(c.primitive, 0);
    // A corner misses.
    let m = out.aovs.get(0, 0);
    assert_eq!(m.depth, f32::INFINITY);
    assert_eq!(m.normal, [0.0; 3]);
    assert_eq!(m.albedo, Vec3::ZERO);
    assert_eq!(m.primitive, u32::MAX);
    // Every hit pixel's normal faces the camera (its ray).
    let normals = out.aovs.normal.as_ref().unwrap();
    let prims = out.aovs.primitive.as_ref().unwrap();
    for (n, p) in normals.iter().zip(prims) {
        if *p == 0 {
            assert!(n[2] > 0.0, "{n:?}");
        }
    }
}

#[test]
fn sphere_head_on_f32() {
    sphere_head_on::<F32>();
}

#[test]
fn sphere_head_on_f64() {
    sphere_head_on::<F64>();
}

fn bits(r: &Rendered) -> Vec<[u32; 3]> {
    r.film
        .pixels()
        .iter()
        .map(|p| p.to_array().map(f32::to_bits))
        .collect()
}

fn same_across_accelerators<P: Precision>() {
    let scene = example();
    let (w, h) = (40, 30);
    let plain = render::<P>(&scene, AccelKind::Kd, w, h, &Settings::default());
    assert!(plain.aovs.set().is_empty());
    let outs: Vec<Rendered> = [AccelKind::None, AccelKind::Bsp, AccelKind::Kd]
        .into_iter()
        .map(|k| render::<P>(&scene, k, w, h, &all_aovs()))
        .collect();
    for o in &outs {
        // AOVs change no pixel.
        assert_eq!(bits(o), bits(&plain));
        assert_eq!(o.aovs.primitive, outs[0].aovs.primitive);
        assert_eq!(o.aovs.depth, outs[0].aovs.depth);
        assert_eq!(o.aovs.normal, outs[0].aovs.normal);
        assert_eq!(o.aovs.albedo, outs[0].aovs.albedo);
        assert_eq!(o.aovs.rays, outs[0].aovs.rays);
    }
    let prims = outs[0].aovs.primitive.as_ref().unwrap();
    assert!(prims.iter().any(|&p| p != u32::MAX));
    // The rays per pixel sum to the render's ray count.
    let (_, _, rays) = outs[0].aovs.count_sums();
    assert_eq!(rays, outs[0].stats.rays.total());
}

#[test]
fn same_across_accelerators_f32() {
    same_across_accelerators::<F32>();
}

#[test]
fn same_across_accelerators_f64() {
    same_across_accelerators::<F64>();
}

#[test]
fn first_sample_surface_and_summed_counts_with_spp() {
    let scene = example();
    let s = Settings {
        spp: 4,
        ..all_aovs()
    };
    let one = render::<F32>(&scene, AccelKind::Kd, 20, 15, &all_aovs());
    let four = render::<F32>(&scene, AccelKind::Kd, 20, 15, &s);
    let (_, _, rays) = four.aovs.count_sums();
    assert_eq!(rays, four.stats.rays.total());
    // Four primary rays per pixel at least.
    assert!(four.aovs.rays.as_ref().unwrap().iter().all(|&r| r >= 4));
    // The first of 4 samples is not the pixel centre, so some depths differ from 1 spp's.
    assert_ne!(one.aovs.depth, four.aovs.depth);
}

#[test]
fn tiles_reach_the_observer_and_cover_the_image() {
    let scene = example();
    let (w, h) = (37, 23);
    let world = F32::world(&scene).unwrap();
    let camera = F32::camera(scene.camera.as_ref(), &world, w, h).unwrap();
    let accel = F32::build_accel(AccelKind::Kd, &world, &AccelParams::default());
    let settings = Settings {
        aovs: AovSet::parse_list("primitive,depth").unwrap(),
        ..Settings::default()
    };
    let seen = Mutex::new(vec![(u32::MAX - 1, 0.0f32); (w * h) as usize]);
    let observe = |t: &TileDone<'_>| {
        let prims = t.aovs.primitive.as_ref().unwrap();
        assert_eq!(t.aovs.set(), settings.aovs);
        assert_eq!(t.rgb.len(), (t.rect.width() * t.rect.height()) as usize);
        let mut s = seen.lock().unwrap();
        for y in t.rect.y0..t.rect.y1 {
            for x in t.rect.x0..t.rect.x1 {
                let i = ((y - t.rect.y0) * t.rect.width() + x - t.rect.x0) as usize;
                s[(y * w + x) as usize] = (prims[i], t.rgb[i].x);
            }
        }
    };
    let control = Control {
        on_tile: Some(&observe),
        ..Control::default()
    };
    let window = Window {
        x0: 3,
        x1: 37,
        y0: 0,
        y1: 20,
    };
    let out = F32::render_window(&world, &accel, &camera, &window, &settings, control).unwrap();
    let seen = seen.into_inner().unwrap();
    for y in 0..h {
        for x in 0..w {
            let s = seen[(y * w + x) as usize];
            if x < window.x0 || y >= window.y1 {
                assert_eq!(s.0, u32::MAX - 1, "({x}, {y}) is outside the window");
            } else {
                let (wx, wy) = (x - window.x0, y - window.y0);
                assert_eq!(s.0, out.aovs.get(wx, wy).primitive);
                assert_eq!(s.1.to_bits(), out.film.get(wx, wy).x.to_bits());
            }
        }
    }
    assert!(out.aovs.steps.is_none());
    assert_eq!(Aov::Primitive.channels(), ["primitive"]);
}

fn in_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

fn counts_sum_to_the_totals<P: Precision>() {
    let scene = example();
    let (w, h) = (48, 32);
    let counts = Settings {
        aovs: AovSet::parse_list("steps,tests,rays").unwrap(),
        spp: 2,
        ..Settings::default()
    };
    let plain = render::<P>(
        &scene,
        AccelKind::Kd,
        w,
        h,
        &Settings {
            spp: 2,
            ..Settings::default()
        },
    );
    for kind in [AccelKind::None, AccelKind::Bsp, AccelKind::Kd] {
        let one = in_pool(1, || render::<P>(&scene, kind, w, h, &counts));
        let two = in_pool(2, || render::<P>(&scene, kind, w, h, &counts));
        // The image and the ray counts are the plain render's.
        assert_eq!(bits(&one), bits(&plain), "{kind:?}");
        assert_eq!(one.stats.rays, plain.stats.rays, "{kind:?}");
        assert_eq!(one.stats.hits, plain.stats.hits, "{kind:?}");
        let (steps, tests, rays) = one.aovs.count_sums();
        assert_eq!(steps, one.stats.work.traversal_steps, "{kind:?}");
        assert_eq!(tests, one.stats.work.intersection_tests, "{kind:?}");
        assert_eq!(rays, one.stats.rays.total(), "{kind:?}");
        assert!(tests > 0);
        // Brute force takes no steps; the trees do.
        assert_eq!(steps == 0, kind == AccelKind::None, "{kind:?}");
        // Every pixel casts its 2 primary rays at least.
        assert!(one.aovs.rays.as_ref().unwrap().iter().all(|&r| r >= 2));
        // The counts do not depend on the threads.
        assert_eq!(one.aovs, two.aovs, "{kind:?}");
        assert_eq!(one.stats, two.stats, "{kind:?}");
    }
    // Windows on the tile grid (16 pixels) count their pixels as the whole image does.
    let full = render::<P>(&scene, AccelKind::Kd, w, h, &counts);
    let world = P::world(&scene).unwrap();
    let camera = P::camera(scene.camera.as_ref(), &world, w, h).unwrap();
    let accel = P::build_accel(AccelKind::Kd, &world, &AccelParams::default());
    let band = Window {
        x0: 0,
        x1: w,
        y0: 16,
        y1: 32,
    };
    let part =
        P::render_window(&world, &accel, &camera, &band, &counts, Control::default()).unwrap();
    for y in band.y0..band.y1 {
        for x in band.x0..band.x1 {
            assert_eq!(
                part.aovs.get(x, y - band.y0),
                full.aovs.get(x, y),
                "({x}, {y})"
            );
        }
    }
}

#[test]
fn counts_sum_to_the_totals_f32() {
    counts_sum_to_the_totals::<F32>();
}

#[test]
fn counts_sum_to_the_totals_f64() {
    counts_sum_to_the_totals::<F64>();
}

fn one_sphere_counts<P: Precision>() {
    // One sphere lit from the camera: a hit pixel casts its primary ray (one test of the one
    // primitive) and a shadow ray that leaves the convex sphere and tests nothing; a miss pixel
    // casts its primary ray, which brute force tests against the sphere.
    let s = Settings {
        aovs: AovSet::parse_list("tests,rays,steps,primitive").unwrap(),
        ..Settings::default()
    };
    let out = render::<P>(&sphere(), AccelKind::None, 9, 9, &s);
    let a = &out.aovs;
    for (i, &p) in a.primitive.as_ref().unwrap().iter().enumerate() {
        let hit = p == 0;
        assert_eq!(a.rays.as_ref().unwrap()[i], 1 + u32::from(hit), "pixel {i}");
        assert_eq!(a.tests.as_ref().unwrap()[i], 1, "pixel {i}");
        assert_eq!(a.steps.as_ref().unwrap()[i], 0, "pixel {i}");
    }
}

#[test]
fn one_sphere_counts_f32() {
    one_sphere_counts::<F32>();
}

#[test]
fn one_sphere_counts_f64() {
    one_sphere_counts::<F64>();
}
