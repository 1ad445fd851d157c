//! Shading and rendering tests on scenes built in code.

use crate::*;
use accel::{Accel, AccelKind, RayCounts};
use geometry::{Ray, Vec3};
use glam::DVec3;
use scene::{Light, Material, Mesh, Scene, SphereDesc};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

fn mat(color: Vec3, kd: f32, ks: f32, shine: f32) -> Material {
    Material {
        color,
        kd,
        ks,
        shine,
        transmittance: 0.0,
        ior: 1.0,
    }
}

/// A quad with corners in order `c` (two triangles 0-1-2, 0-2-3).
fn quad(c: [Vec3; 4], material: u32) -> Mesh {
    Mesh {
        positions: c.iter().map(|p| p.as_dvec3()).collect(),
        normals: None,
        colors: None,
        uvs: None,
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        material,
    }
}

/// The square `|x|, |y| <= s` in the plane `z = z`.
fn square_z(z: f32, s: f32, material: u32) -> Mesh {
    quad(
        [
            Vec3::new(-s, -s, z),
            Vec3::new(s, -s, z),
            Vec3::new(s, s, z),
            Vec3::new(-s, s, z),
        ],
        material,
    )
}

/// The ground square `|x|, |z| <= s` at `y = 0`.
fn ground(s: f32, material: u32) -> Mesh {
    quad(
        [
            Vec3::new(-s, 0.0, -s),
            Vec3::new(-s, 0.0, s),
            Vec3::new(s, 0.0, s),
            Vec3::new(s, 0.0, -s),
        ],
        material,
    )
}

fn light(p: Vec3) -> Light {
    Light {
        position: p.into(),
        color: None,
    }
}

fn sphere(c: Vec3, r: f32, material: u32) -> SphereDesc {
    SphereDesc {
        center: c.into(),
        radius: r.into(),
        material,
    }
}

/// Traces the ray from `from` toward `to` through `scene`, counting everything.
fn trace(scene: &Scene, settings: Settings, from: Vec3, to: Vec3) -> (Vec3, RenderStats) {
    let world = World::new(scene).unwrap();
    let accel = Accel::build(AccelKind::None, &world);
    let tracer = Whitted::new(&world, &accel, &settings);
    let mut tally = Tally::<RayCounts>::default();
    let c = tracer.trace(&Ray::new(from, (to - from).normalize()), &mut tally);
    (c, tally.stats())
}

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

#[test]
fn a_point_behind_a_blocker_is_darker_than_an_unblocked_one() {
    let scene = Scene {
        materials: vec![mat(Vec3::ONE, 1.0, 0.0, 1.0)],
        meshes: vec![ground(10.0, 0)],
        spheres: vec![sphere(Vec3::new(0.0, 5.0, 0.0), 1.0, 0)],
        lights: vec![light(Vec3::new(0.0, 10.0, 0.0))],
        ..Scene::default()
    };
    let eye = Vec3::new(6.0, 2.0, 0.3);
    let (shadowed, s1) = trace(&scene, Settings::default(), eye, Vec3::new(0.0, 0.0, 0.0));
    let (lit, s2) = trace(&scene, Settings::default(), eye, Vec3::new(3.0, 0.0, 0.0));
    assert_eq!(shadowed, Vec3::ZERO, "no ambient: full shadow is black");
    // Lambert with n = +y and the light at (0, 10, 0): n.L = 10 / sqrt(109).
    let want = 10.0 / 109f32.sqrt();
    assert!(close(lit, Vec3::splat(want), 1e-4), "{lit:?} vs {want}");
    assert!(lit.x > shadowed.x);
    assert_eq!((s1.rays.shadow, s1.hits.shadow), (1, 1));
    assert_eq!((s2.rays.shadow, s2.hits.shadow), (1, 0));
    assert_eq!((s1.rays.primary, s1.hits.primary), (1, 1));
}

#[test]
fn shadow_rays_stop_at_the_light() {
    // A sphere beyond the light (on the far side from the surface) must not shadow.
    let scene = Scene {
        meshes: vec![ground(10.0, 0)],
        spheres: vec![sphere(Vec3::new(0.0, 10.0, 0.0), 2.0, 0)],
        lights: vec![light(Vec3::new(0.0, 5.0, 0.0))],
        ..Scene::default()
    };
    let (c, s) = trace(
        &scene,
        Settings::default(),
        Vec3::new(4.0, 1.0, 0.0),
        Vec3::ZERO,
    );
    assert_eq!(s.hits.shadow, 0);
    // Default material: grey 0.8, kd 1, light straight above.
    assert!(close(c, Vec3::splat(0.8), 1e-4), "{c:?}");
}

#[test]
fn a_mirror_shows_the_reflected_colour() {
    let red = Vec3::new(1.0, 0.0, 0.0);
    let scene = Scene {
        materials: vec![
            mat(Vec3::ONE, 0.0, 1.0, 10_000.0), // mirror, highlight negligible off-axis
            mat(red, 1.0, 0.0, 1.0),
        ],
        meshes: vec![square_z(0.0, 10.0, 0)],
        // Behind the eye: only the reflection sees it.
        spheres: vec![sphere(Vec3::new(0.0, 0.0, 10.0), 1.0, 1)],
        lights: vec![light(Vec3::new(3.0, 0.0, 8.0))],
        background: Vec3::new(0.0, 0.0, 0.25),
        ..Scene::default()
    };
    let eye = Vec3::new(0.0, 0.0, 5.0);
    let (c, s) = trace(&scene, Settings::default(), eye, Vec3::ZERO);
    // What the mirror sees: the sphere point (0, 0, 9), lit at n.L = 1 / sqrt(10).
    let (direct, _) = trace(
        &scene,
        Settings::default(),
        Vec3::new(0.0, 0.0, 0.001),
        Vec3::new(0.0, 0.0, 9.0),
    );
    let want = red / 10f32.sqrt();
    assert!(close(direct, want, 1e-4), "{direct:?}");
    assert!(close(c, direct, 1e-4), "mirror {c:?} vs sphere {direct:?}");
    assert_eq!((s.rays.reflection, s.hits.reflection), (1, 1));
    // Without bounces the mirror (kd 0) shows nothing of the sphere.
    let no_bounce = Settings {
        max_depth: 0,
        ..Settings::default()
    };
    let (c0, s0) = trace(&scene, no_bounce, eye, Vec3::ZERO);
    assert!(c0.x < 1e-3, "{c0:?}");
    assert_eq!(s0.rays.reflection, 0);
}

#[test]
fn a_miss_is_the_background_exactly() {
    let bg = Vec3::new(0.1, 0.2, 0.3);
    let scene = Scene {
        spheres: vec![sphere(Vec3::ZERO, 1.0, 0)],
        lights: vec![light(Vec3::new(0.0, 0.0, 5.0))],
        background: bg,
        ..Scene::default()
    };
    let (c, s) = trace(
        &scene,
        Settings::default(),
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::new(0.0, 5.0, 5.1),
    );
    assert_eq!(c, bg);
    assert_eq!((s.rays.primary, s.hits.primary, s.rays.shadow), (1, 0, 0));
    assert_eq!(s.work.intersection_tests, 1);
}

#[test]
fn lights_behind_the_surface_cast_no_shadow_ray_and_add_nothing() {
    let scene = |light_z: f32| Scene {
        meshes: vec![square_z(0.0, 5.0, 0)],
        lights: vec![light(Vec3::new(0.0, 0.0, light_z))],
        ..Scene::default()
    };
    let eye = Vec3::new(0.0, 1.0, 3.0);
    let (behind, s) = trace(&scene(-4.0), Settings::default(), eye, Vec3::ZERO);
    assert_eq!(behind, Vec3::ZERO);
    assert_eq!(s.rays.shadow, 0, "n.L <= 0: no shadow ray");
    let (front, s) = trace(&scene(4.0), Settings::default(), eye, Vec3::ZERO);
    assert_eq!(s.rays.shadow, 1);
    assert!(close(front, Vec3::splat(0.8), 1e-4), "{front:?}");
    // A light exactly in the surface's plane: n.L = 0, skipped too.
    let side = Scene {
        lights: vec![light(Vec3::new(8.0, 0.0, 0.0))],
        ..scene(0.0)
    };
    let (c, s) = trace(&side, Settings::default(), eye, Vec3::ZERO);
    assert!(c.max_element() < 1e-4 && s.rays.shadow <= 1, "{c:?}");
}

#[test]
fn shading_is_two_sided() {
    let make = |flip: bool, light_z: f32| {
        let mut m = square_z(0.0, 5.0, 0);
        if flip {
            m.triangles = vec![[0, 2, 1], [0, 3, 2]];
        }
        Scene {
            meshes: vec![m],
            lights: vec![light(Vec3::new(1.0, 2.0, light_z))],
            ..Scene::default()
        }
    };
    let target = Vec3::new(0.5, 0.5, 0.0);
    let (front, _) = trace(
        &make(false, 4.0),
        Settings::default(),
        Vec3::new(0.0, 0.0, 3.0),
        target,
    );
    let (back, _) = trace(
        &make(false, -4.0),
        Settings::default(),
        Vec3::new(0.0, 0.0, -3.0),
        target,
    );
    let (flipped, _) = trace(
        &make(true, 4.0),
        Settings::default(),
        Vec3::new(0.0, 0.0, 3.0),
        target,
    );
    assert!(front.x > 0.1);
    assert!(close(front, back, 1e-5), "{front:?} vs {back:?}");
    assert!(close(front, flipped, 1e-6));
    // Seen from behind with the light in front: dark.
    let (dark, _) = trace(
        &make(false, 4.0),
        Settings::default(),
        Vec3::new(0.0, 0.0, -3.0),
        target,
    );
    assert_eq!(dark, Vec3::ZERO);
}

#[test]
fn specular_is_phong_of_the_reflected_view_vector_in_the_light_colour() {
    let scene = Scene {
        materials: vec![mat(Vec3::new(1.0, 0.0, 0.0), 0.0, 0.5, 2.0)],
        meshes: vec![square_z(0.0, 5.0, 0)],
        lights: vec![light(Vec3::new(0.0, 0.0, 5.0))],
        ..Scene::default()
    };
    // View along (1, 0, -1): R = (1, 0, 1)/sqrt 2, L = +z, R.L = 1/sqrt 2, squared = 1/2.
    let settings = Settings {
        max_depth: 0,
        ..Settings::default()
    };
    let (c, _) = trace(&scene, settings, Vec3::new(-1.0, 0.0, 1.0), Vec3::ZERO);
    assert!(close(c, Vec3::splat(0.25), 1e-4), "{c:?}");
}

#[test]
fn intensity_is_one_over_sqrt_of_the_light_count() {
    let one = Scene {
        meshes: vec![square_z(0.0, 5.0, 0)],
        lights: vec![light(Vec3::new(0.0, 0.0, 4.0))],
        ..Scene::default()
    };
    let two = Scene {
        lights: vec![light(Vec3::new(0.0, 0.0, 4.0)); 2],
        ..one.clone()
    };
    let eye = Vec3::new(0.0, 0.5, 3.0);
    let (c1, _) = trace(&one, Settings::default(), eye, Vec3::ZERO);
    let (c2, _) = trace(&two, Settings::default(), eye, Vec3::ZERO);
    assert!(close(c2, c1 * 2.0 / 2f32.sqrt(), 1e-5), "{c1:?} {c2:?}");
}

#[test]
fn ambient_adds_k_kd_c_even_in_shadow() {
    let c = Vec3::new(0.2, 0.4, 0.6);
    let scene = Scene {
        materials: vec![mat(c, 0.5, 0.0, 1.0)],
        meshes: vec![square_z(0.0, 5.0, 0)],
        lights: vec![light(Vec3::new(0.0, 0.0, -4.0))],
        ..Scene::default()
    };
    let settings = Settings {
        ambient: 0.5,
        ..Settings::default()
    };
    let (got, _) = trace(&scene, settings, Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO);
    assert!(close(got, c * 0.25, 1e-6), "{got:?}");
}

#[test]
fn the_depth_limit_bounds_the_mirror_box() {
    // Two facing mirrors that also reflect diffusely; a light between them.
    let scene = Scene {
        materials: vec![mat(Vec3::ONE, 0.3, 0.5, 1e4)],
        meshes: vec![square_z(0.0, 100.0, 0), square_z(10.0, 100.0, 0)],
        lights: vec![light(Vec3::new(0.0, 0.0, 5.0))],
        ..Scene::default()
    };
    let eye = Vec3::new(0.0, 0.0, 5.0);
    let target = Vec3::new(1.0, 0.0, 0.0);
    let mut last = -1.0f32;
    for depth in 0..6 {
        let settings = Settings {
            max_depth: depth,
            ..Settings::default()
        };
        let (c, s) = trace(&scene, settings, eye, target);
        assert_eq!(s.rays.reflection, u64::from(depth), "depth {depth}");
        assert_eq!(s.hits.reflection, u64::from(depth));
        assert_eq!(s.rays.shadow, u64::from(depth) + 1);
        assert!(c.x > last, "depth {depth}: {} <= {last}", c.x);
        last = c.x;
    }
    // The default is three bounces.
    let (_, s) = trace(&scene, Settings::default(), eye, target);
    assert_eq!(s.rays.reflection, 3);
}

#[test]
fn smooth_triangles_interpolate_vertex_normals() {
    let a = Vec3::new(0.5, 0.0, 1.0).normalize();
    let b = Vec3::new(-0.5, 0.0, 1.0).normalize();
    let mut smooth = square_z(0.0, 1.0, 0);
    smooth.normals = Some(vec![b, a, a, b]);
    let light_pos = Vec3::new(0.0, 0.0, 100.0);
    let make = |m: Mesh| Scene {
        meshes: vec![m],
        lights: vec![light(light_pos)],
        ..Scene::default()
    };
    let smooth = make(smooth);
    let flat = make(square_z(0.0, 1.0, 0));
    let eye = Vec3::new(0.0, 0.0, 3.0);
    for x in [-0.75f32, -0.25, 0.0, 0.5, 0.9] {
        let p = Vec3::new(x, 0.3, 0.0);
        let (cs, _) = trace(&smooth, Settings::default(), eye, p);
        let (cf, _) = trace(&flat, Settings::default(), eye, p);
        let t = (x + 1.0) / 2.0; // weight of the +x normals
        let n = (a * t + b * (1.0 - t)).normalize();
        let l = (light_pos - p).normalize();
        assert!((cs.x - 0.8 * n.dot(l)).abs() < 1e-4, "x {x}: {cs:?}");
        assert!((cf.x - 0.8 * Vec3::Z.dot(l)).abs() < 1e-4, "x {x}: {cf:?}");
        if x.abs() > 0.2 {
            assert!(
                cs.x < cf.x - 1e-3,
                "tilted normals are darker under an overhead light"
            );
        }
    }
}

fn small_scene() -> Scene {
    Scene {
        materials: vec![
            mat(Vec3::new(0.9, 0.8, 0.7), 0.8, 0.0, 1.0),
            mat(Vec3::new(0.2, 0.3, 0.9), 0.6, 0.4, 20.0),
        ],
        meshes: vec![ground(6.0, 0)],
        spheres: vec![
            sphere(Vec3::new(0.0, 1.0, 0.0), 1.0, 1),
            sphere(Vec3::new(2.0, 0.5, 1.0), 0.5, 0),
        ],
        lights: vec![
            light(Vec3::new(4.0, 6.0, 3.0)),
            light(Vec3::new(-3.0, 4.0, 5.0)),
        ],
        background: Vec3::new(0.05, 0.1, 0.2),
        ..Scene::default()
    }
}

#[test]
fn render_matches_per_pixel_tracing_and_counts_every_tile() {
    let scene = small_scene();
    let world = World::new(&scene).unwrap();
    let accel = Accel::build(AccelKind::None, &world);
    let camera = Camera::look_at(
        Vec3::new(0.0, 3.0, 8.0),
        Vec3::new(0.0, 0.5, 0.0),
        Vec3::Y,
        45.0,
        19,
        13,
    )
    .unwrap();
    let settings = Settings {
        tile_size: 4,
        ..Settings::default()
    };
    let calls = AtomicUsize::new(0);
    let max_seen = AtomicUsize::new(0);
    let progress = |n: usize| {
        calls.fetch_add(1, Ordering::Relaxed);
        max_seen.fetch_max(n, Ordering::Relaxed);
    };
    let out = count_work(
        &world,
        &accel,
        &camera,
        &settings,
        Control {
            progress: Some(&progress),
            cancel: None,
            on_tile: None,
        },
    )
    .unwrap();
    let tiles = settings.tile_count(19, 13);
    assert_eq!(tiles, 5 * 4);
    assert_eq!(calls.load(Ordering::Relaxed), tiles);
    assert_eq!(max_seen.load(Ordering::Relaxed), tiles);
    assert_eq!((out.film.width(), out.film.height()), (19, 13));

    let tracer = Whitted::new(&world, &accel, &settings);
    let mut tally = Tally::<RayCounts>::default();
    let mut distinct = std::collections::HashSet::new();
    for y in 0..13 {
        for x in 0..19 {
            let c = tracer.trace(&camera.ray(x, y), &mut tally);
            assert_eq!(out.film.get(x, y), c, "pixel ({x}, {y})");
            distinct.insert(c.to_array().map(f32::to_bits));
        }
    }
    assert!(distinct.len() > 20, "the image has content");
    assert_eq!(out.stats, tally.stats());
    assert_eq!(out.stats.rays.primary, 19 * 13);
    assert!(out.stats.rays.shadow > 0 && out.stats.rays.reflection > 0);
    assert!(out.stats.hits.primary > 0 && out.stats.hits.primary < 19 * 13);
    // Brute force: one intersection test per primitive per ray, at least.
    assert!(out.stats.work.intersection_tests >= 4 * out.stats.rays.primary);

    // The render renders the same pixels and counts no work.
    let plain = Settings {
        tile_size: 16,
        ..settings
    };
    let out2 = render(&world, &accel, &camera, &plain, Control::default()).unwrap();
    assert_eq!(out2.film, out.film);
    assert_eq!(out2.stats.rays, out.stats.rays);
    assert_eq!(out2.stats.work, RayCounts::default());
}

/// `small_scene` with mirrors (reflection rays leave the packet) and a third light; with
/// `glass`, the big sphere and a thin vertical slab of two triangle pairs also transmit.
fn packet_scene(glass: bool) -> Scene {
    let mut scene = small_scene();
    scene.materials[0].ks = 0.3;
    scene.lights.push(light(Vec3::new(0.5, 9.0, -2.0)));
    if glass {
        scene.materials[1].transmittance = 0.6;
        scene.materials[1].ior = 1.5;
        scene.materials.push(Material {
            transmittance: 0.9,
            ior: 1.33,
            ..mat(Vec3::ONE, 0.1, 0.1, 50.0)
        });
        let pane = |z: f32, up: bool| {
            let c = [(-1.5, 0.0), (1.5, 0.0), (1.5, 2.5), (-1.5, 2.5)]
                .map(|(x, y)| Vec3::new(x - 1.0, y, z));
            let mut q = quad(c, 2);
            if !up {
                q.triangles = vec![[0, 2, 1], [0, 3, 2]];
            }
            q
        };
        scene.meshes.push(pane(2.2, true));
        scene.meshes.push(pane(2.0, false));
    }
    scene
}

/// The render traces 2x2 blocks as ray packets, the counting pass ray by ray: the same pixels,
/// rays and hits for every accelerator, with blocks cut by odd tile and image edges, and with
/// several samples per pixel, with and without transmitters; only the counting pass counts
/// work.
#[test]
fn packets_render_what_single_rays_render() {
    for glass in [false, true] {
        packets_render_what_single_rays_render_in(&packet_scene(glass), glass);
    }
}

fn packets_render_what_single_rays_render_in(scene: &Scene, glass: bool) {
    let world = World::new(scene).unwrap();
    let camera = Camera::look_at(
        Vec3::new(0.5, 3.0, 8.0),
        Vec3::new(0.0, 0.5, 0.0),
        Vec3::Y,
        50.0,
        23,
        17,
    )
    .unwrap();
    for kind in [AccelKind::None, AccelKind::Bsp, AccelKind::Kd] {
        let accel = Accel::build(kind, &world);
        for (tile_size, spp) in [(5, 1), (16, 1), (7, 4)] {
            let settings = Settings {
                tile_size,
                spp,
                ..Settings::default()
            };
            let a = count_work(&world, &accel, &camera, &settings, Control::default()).unwrap();
            let b = render(&world, &accel, &camera, &settings, Control::default()).unwrap();
            let what = format!("{kind:?}, tile {tile_size}, {spp} spp, glass {glass}");
            assert_eq!(a.film, b.film, "{what}");
            assert_eq!(a.stats.rays, b.stats.rays, "{what}");
            assert_eq!(a.stats.hits, b.stats.hits, "{what}");
            assert!(
                b.stats.rays.reflection > 0 && b.stats.hits.shadow > 0,
                "{what}"
            );
            assert_eq!(b.stats.rays.refraction > 0, glass, "{what}");
            assert_eq!(b.stats.work, RayCounts::default(), "{what}");
            assert!(a.stats.work.intersection_tests > 0, "{what}");
        }
    }
}

#[test]
fn cancellation_skips_the_remaining_tiles() {
    let scene = small_scene();
    let world = World::new(&scene).unwrap();
    let accel = Accel::build(AccelKind::None, &world);
    let camera =
        Camera::look_at(Vec3::new(0.0, 3.0, 8.0), Vec3::ZERO, Vec3::Y, 45.0, 64, 64).unwrap();
    let settings = Settings {
        tile_size: 4,
        ..Settings::default()
    };
    let cancel = AtomicBool::new(true);
    let r = render(
        &world,
        &accel,
        &camera,
        &settings,
        Control {
            progress: None,
            cancel: Some(&cancel),
            on_tile: None,
        },
    );
    assert_eq!(r.unwrap_err(), Cancelled);

    // Cancelled after the first finished tile: most of the 256 tiles never run.
    let cancel = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let progress = |n: usize| {
        done.store(n, Ordering::Relaxed);
        cancel.store(true, Ordering::Relaxed);
    };
    let r = render(
        &world,
        &accel,
        &camera,
        &settings,
        Control {
            progress: Some(&progress),
            cancel: Some(&cancel),
            on_tile: None,
        },
    );
    assert!(r.is_err());
    let n = done.load(Ordering::Relaxed);
    assert!(
        n >= 1 && n < settings.tile_count(64, 64) / 2,
        "{n} tiles done"
    );
}

#[test]
fn a_scene_without_camera_is_framed() {
    let scene = small_scene();
    let world = World::new(&scene).unwrap();
    let accel = Accel::build(AccelKind::None, &world);
    let camera = Camera::for_scene(None, &world.bounding_box(), 32, 24).unwrap();
    let out = render(
        &world,
        &accel,
        &camera,
        &Settings::default(),
        Control::default(),
    )
    .unwrap();
    // The framed scene covers the middle of the image and touches no border.
    let hits = out.stats.hits.primary;
    assert!(hits > 32 * 24 / 8, "{hits} primary hits");
    assert_ne!(out.film.get(16, 12), scene.background);
    for x in 0..32 {
        assert_eq!(out.film.get(x, 0), scene.background);
        assert_eq!(out.film.get(x, 23), scene.background);
    }
    for y in 0..24 {
        assert_eq!(out.film.get(0, y), scene.background);
        assert_eq!(out.film.get(31, y), scene.background);
    }
}

/// Renders `scene` with `kind`, counting rays.
fn render_counted(scene: &Scene, kind: AccelKind, w: u32, h: u32) -> Rendered {
    let world = World::new(scene).unwrap();
    let accel = Accel::build(kind, &world);
    let cam = scene.camera.unwrap();
    let camera = Camera::from_scene(&cam, w, h).unwrap();
    count_work(
        &world,
        &accel,
        &camera,
        &Settings::default(),
        Control::default(),
    )
    .unwrap()
}

#[test]
fn a_huge_ground_seen_from_afar_never_shadows_itself() {
    // A 4000 x 4000 ground square, seen at grazing angles from 300 units away, lit from low
    // angles: nothing else is in the scene, so every shadow ray must reach its light. Hit points
    // taken as `origin + t dir` (errors growing with t) instead of from the vertices give acne
    // here.
    for (light_pos, from) in [
        (Vec3::new(900.0, 40.0, 100.0), Vec3::new(0.0, 3.0, -300.0)),
        (Vec3::new(-50.0, 1.0, 1500.0), Vec3::new(10.0, 25.0, 400.0)),
    ] {
        let scene = Scene {
            camera: Some(scene::Camera {
                from: from.into(),
                at: DVec3::new(0.0, 0.0, 0.0),
                up: DVec3::Y,
                fov_y_deg: 60.0,
                hither: 0.0,
            }),
            lights: vec![light(light_pos)],
            materials: vec![mat(Vec3::ONE, 1.0, 0.0, 0.0)],
            meshes: vec![ground(2000.0, 0)],
            ..Scene::default()
        };
        for kind in [AccelKind::None, AccelKind::Kd] {
            let out = render_counted(&scene, kind, 96, 64);
            assert!(out.stats.rays.shadow > 1000, "{:?}", out.stats.rays);
            assert_eq!(out.stats.hits.shadow, 0, "self-shadowed pixels with {kind}");
        }
    }
}

#[test]
fn a_large_sphere_lit_at_grazing_angles_never_shadows_itself() {
    let scene = Scene {
        camera: Some(scene::Camera {
            from: DVec3::new(0.0, 0.0, -3000.0),
            at: DVec3::ZERO,
            up: DVec3::Y,
            fov_y_deg: 40.0,
            hither: 0.0,
        }),
        // The light sits almost in the silhouette plane: most lit points see it at grazing angles.
        lights: vec![light(Vec3::new(5000.0, 10.0, 20.0))],
        materials: vec![mat(Vec3::ONE, 1.0, 0.0, 0.0)],
        spheres: vec![sphere(Vec3::new(0.0, 0.0, 0.0), 1000.0, 0)],
        ..Scene::default()
    };
    let out = render_counted(&scene, AccelKind::Kd, 96, 96);
    assert!(out.stats.rays.shadow > 1000, "{:?}", out.stats.rays);
    assert_eq!(out.stats.hits.shadow, 0);
}

#[test]
fn sample_patterns_are_stratified() {
    assert_eq!(sample_offsets(1), vec![(0.5, 0.5)]);
    // k x k: one sample in each of the k^2 cells.
    for k in [2u32, 3, 4] {
        let s = sample_offsets(k * k);
        let mut cells = vec![0; (k * k) as usize];
        for &(x, y) in &s {
            assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
            cells[((y * f64::from(k)) as u32 * k + (x * f64::from(k)) as u32) as usize] += 1;
        }
        assert!(cells.iter().all(|&c| c == 1), "k = {k}: {cells:?}");
    }
    // Any other count: one sample per column stratum, spread in y.
    for n in [2u32, 3, 5, 7] {
        let s = sample_offsets(n);
        let mut cols: Vec<u32> = s.iter().map(|&(x, _)| (x * f64::from(n)) as u32).collect();
        cols.sort_unstable();
        assert_eq!(cols, (0..n).collect::<Vec<_>>());
        assert!(s.iter().all(|&(_, y)| (0.0..1.0).contains(&y)));
    }
}

#[test]
fn more_samples_antialias_an_edge_and_count_every_ray() {
    // A white square on black filling the left part of a 16x16 image: with 16 samples per
    // pixel the pixels on its edge are partly covered (strictly between the two colours),
    // with 1 sample each pixel is one or the other.
    let scene = Scene {
        meshes: vec![square_z(0.0, 1.0, 0)],
        lights: vec![light(Vec3::new(0.0, 0.0, 10.0))],
        background: Vec3::ZERO,
        spheres: vec![],
        ..small_scene()
    };
    let world = World::new(&scene).unwrap();
    // Looking at the square's right edge x = 1, off-centre so the edge crosses pixels.
    let camera = Camera::look_at(
        Vec3::new(1.03, 0.0, 3.0),
        Vec3::new(1.03, 0.0, 0.0),
        Vec3::Y,
        20.0,
        16,
        16,
    )
    .unwrap();
    let run = |kind, spp| {
        let accel = Accel::build(kind, &world);
        let settings = Settings {
            spp,
            ..Settings::default()
        };
        render(&world, &accel, &camera, &settings, Control::default()).unwrap()
    };
    let one = run(AccelKind::Kd, 1);
    let many = run(AccelKind::Kd, 16);
    assert_eq!(many.stats.rays.primary, 16 * 16 * 16);
    assert_eq!(many.film, run(AccelKind::None, 16).film);
    let lit = one.film.get(0, 8).x;
    assert!(lit > 0.1 && one.film.get(15, 8) == world.background());
    let partial = |f: &Film| {
        f.pixels()
            .iter()
            .filter(|p| p.x > 0.02 * lit && p.x < 0.98 * lit)
            .count()
    };
    assert_eq!(partial(&one.film), 0);
    assert!(
        partial(&many.film) >= 16,
        "{} partial pixels",
        partial(&many.film)
    );
}

/// Builds, renders and counts `scene` through [`Precision`] `P` with a kd-tree.
fn through_the_trait<P: Precision>(scene: &Scene) -> (Rendered, Rendered, WorldFigures, usize) {
    let mut world = P::world(scene).unwrap();
    let camera = P::camera(None, &world, 21, 15).unwrap();
    P::add_light_at_camera(&mut world, &camera);
    let accel = P::build_accel(AccelKind::Kd, &world, &accel::AccelParams::default());
    let settings = Settings::default();
    let plain = P::render(&world, &accel, &camera, &settings, Control::default()).unwrap();
    let counted = P::count_work(&world, &accel, &camera, &settings, Control::default()).unwrap();
    assert!(P::tree_stats(&accel).is_some_and(|t| t.nodes > 0));
    assert!(P::bytes_per_primitive(&world, P::accel_bytes(&accel)) > 0.0);
    (
        plain,
        counted,
        P::world_figures(&world),
        P::accel_bytes(&accel),
    )
}

/// The trait's functions are the concrete types' ones: a generic caller renders in each
/// precision exactly the image and counts of that precision's concrete API, and the counting
/// pass agrees with the render on image, rays and hits.
#[test]
fn the_precision_trait_is_the_concrete_api() {
    let scene = small_scene();
    let (plain32, counted32, figures, accel_bytes) = through_the_trait::<F32>(&scene);
    let (plain64, counted64, figures64, _) = through_the_trait::<F64>(&scene);
    for (plain, counted) in [(&plain32, &counted32), (&plain64, &counted64)] {
        assert_eq!(plain.film, counted.film);
        assert_eq!(
            (plain.stats.rays, plain.stats.hits),
            (counted.stats.rays, counted.stats.hits)
        );
        assert_eq!(plain.stats.work, RayCounts::default());
        assert!(counted.stats.work.traversal_steps > 0);
    }
    // The same counts; f64 primitives take twice the bytes.
    let wide = WorldFigures {
        primitive_bytes: 2 * figures.primitive_bytes,
        ..figures
    };
    assert_eq!(figures64, wide);
    assert_eq!(
        (figures.triangles, figures.spheres, figures.lights),
        (2, 2, 3)
    );

    let mut world = World::new(&scene).unwrap();
    let camera = Camera::for_scene(None, &world.bounding_box(), 21, 15).unwrap();
    world.add_light(camera.origin(), None);
    let accel = Accel::build(AccelKind::Kd, &world);
    let out = render(
        &world,
        &accel,
        &camera,
        &Settings::default(),
        Control::default(),
    )
    .unwrap();
    assert_eq!(out.film, plain32.film);
    assert_eq!(accel.memory_bytes(), accel_bytes);
    let mut world = double::World::new(&scene).unwrap();
    let camera = double::Camera::for_scene(None, &world.bounding_box(), 21, 15).unwrap();
    world.add_light(camera.origin(), None);
    let accel = accel::double::Accel::build(AccelKind::Kd, &world);
    let out = double::render(
        &world,
        &accel,
        &camera,
        &Settings::default(),
        Control::default(),
    )
    .unwrap();
    assert_eq!(out.film, plain64.film);
    assert_eq!(out.stats, plain64.stats);
}
