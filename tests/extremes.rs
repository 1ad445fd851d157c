//! Numerics at the extremes, through the whole pipeline: closed meshes leak no ray, coincident
//! primitives build bounded trees, and no NaN or Inf reaches a pixel.

use glam::Vec3;
use sahara::accel::{Accel, AccelKind, Query};
use sahara::fixtures::extreme::uv_sphere;
use sahara::scene::{Light, Material, Mesh, Scene};
use sahara::shade::{render, Camera, Control, Settings, World};

const BACKGROUND: Vec3 = Vec3::new(0.25, 0.5, 1.0);

fn scene_with(meshes: Vec<Mesh>, light: Vec3) -> Scene {
    Scene {
        background: BACKGROUND,
        lights: vec![Light::whitted(light.into(), None)],
        materials: vec![Material::default()],
        meshes,
        ..Scene::default()
    }
}

/// Renders at `w`x`h` from `from` toward `at`; returns the pixels.
fn pixels(
    scene: &Scene,
    kind: AccelKind,
    from: Vec3,
    at: Vec3,
    fov: f32,
    w: u32,
    h: u32,
) -> Vec<Vec3> {
    let world = World::new(scene).unwrap();
    let accel = Accel::build(kind, &world);
    let camera = Camera::look_at(from, at, Vec3::Y, fov, w, h).unwrap();
    let out = render(
        &world,
        &accel,
        &camera,
        &Settings::default(),
        Control::default(),
    )
    .unwrap();
    let px = out.film.pixels().to_vec();
    assert!(
        px.iter().all(|p| p.is_finite()),
        "a NaN or Inf reached a pixel"
    );
    px
}

#[test]
fn a_closed_mesh_of_100k_triangles_leaks_no_ray() {
    // 2 * 225 * 223 = 100 350 triangles, centred off the origin at an awkward scale.
    let center = Vec3::new(3.1, -2.7, 5.3);
    let mesh = uv_sphere(center, 7.0, 225, 224);
    assert!(mesh.triangles.len() > 100_000);
    // Inside: every primary ray must hit the mesh, wherever it meets the triangles' edges.
    let inside = scene_with(vec![mesh.clone()], center + Vec3::new(0.5, 0.3, -0.2));
    for kind in [AccelKind::Kd, AccelKind::Bsp] {
        for at in [Vec3::X, Vec3::Z, Vec3::new(1.0, 1.0, 1.0)] {
            let px = pixels(&inside, kind, center, center + at, 120.0, 48, 48);
            let leaks = px.iter().filter(|&&p| p == BACKGROUND).count();
            assert_eq!(
                leaks, 0,
                "{kind}: rays escaped the closed mesh looking along {at}"
            );
        }
    }
    // Outside: the pixels whose ray passes well inside the silhouette all hit.
    let outside = scene_with(vec![mesh], center + Vec3::new(20.0, 30.0, 40.0));
    let from = center + Vec3::new(0.0, 0.0, 30.0);
    let (w, h) = (64u32, 64u32);
    let camera = Camera::look_at(from, center, Vec3::Y, 40.0, w, h).unwrap();
    let px = pixels(&outside, AccelKind::Kd, from, center, 40.0, w, h);
    let mut inner = 0;
    for y in 0..h {
        for x in 0..w {
            let ray = camera.ray(x, y);
            let d = ray.dir.normalize();
            // Distance of the sphere's centre from the ray line.
            let miss = (center - from).cross(d).length();
            if miss < 7.0 * 0.95 {
                inner += 1;
                assert_ne!(
                    px[(y * w + x) as usize],
                    BACKGROUND,
                    "leak at pixel ({x}, {y})"
                );
            }
        }
    }
    assert!(inner > 500, "the test looked at too few pixels: {inner}");
}

#[test]
fn many_coincident_triangles_build_bounded_trees() {
    // 100 000 copies of one triangle: no plane separates them; both builders must stop.
    let tri = Mesh {
        positions: vec![glam::DVec3::ZERO, glam::DVec3::X, glam::DVec3::Y],
        normals: None,
        colors: None,
        uvs: None,
        triangles: vec![[0, 1, 2]; 100_000],
        material: 0,
    };
    let scene = scene_with(vec![tri], Vec3::new(0.2, 0.2, 5.0));
    let world = World::new(&scene).unwrap();
    for kind in [AccelKind::Kd, AccelKind::Bsp] {
        let accel = Accel::build(kind, &world);
        let st = accel.stats();
        assert!(st.references <= 4 * 100_000, "{kind}: {st:?}");
        assert!(st.nodes < 10_000, "{kind}: {st:?}");
        // The lowest index wins the hundred-thousand-way tie, as brute force decides.
        let ray = sahara::geometry::Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z);
        let hit = accel.nearest(&world, &ray, f32::INFINITY).unwrap();
        assert_eq!((hit.prim, hit.t), (0, 1.0), "{kind}");
    }
}
