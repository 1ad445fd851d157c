//! Refraction against analytic answers (a glass sphere, a glass slab, the critical angle), in
//! the precision this module is compiled for.

use super::super::acc::AccelKind;
use super::super::geo::vec3_to_f64;
use super::*;
use crate::stats::{ByKind, RenderStats};
use accel::RayCounts;
use glam::DVec3;
use scene::{Light, Mesh, Scene, SphereDesc};

/// Glass: transmits everything, reflects and diffuses nothing.
fn glass(ior: f32) -> Material {
    Material {
        color: glam::Vec3::ONE,
        kd: 0.0,
        ks: 0.0,
        shine: 1.0,
        transmittance: 1.0,
        ior,
        texture: None,
    }
}

/// A matte material of colour `c`.
fn matte(c: glam::Vec3) -> Material {
    Material {
        color: c,
        kd: 1.0,
        ks: 0.0,
        shine: 1.0,
        transmittance: 0.0,
        ior: 1.0,
        texture: None,
    }
}

/// The square `|x|, |y| <= s` at `z`, wound counterclockwise seen from `+z` when `up`, from `-z`
/// otherwise (its outward side).
fn square(z: f64, s: f64, up: bool, material: u32) -> Mesh {
    let c = [(-s, -s), (s, -s), (s, s), (-s, s)].map(|(x, y)| DVec3::new(x, y, z));
    Mesh {
        positions: c.to_vec(),
        normals: None,
        colors: None,
        uvs: None,
        triangles: if up {
            vec![[0, 1, 2], [0, 2, 3]]
        } else {
            vec![[0, 2, 1], [0, 3, 2]]
        },
        material,
    }
}

/// A glass slab between `z = -thickness` and `z = 0`, outward normals `-z` and `+z`.
fn slab(thickness: f64, material: u32) -> Vec<Mesh> {
    vec![
        square(0.0, 4.0, true, material),
        square(-thickness, 4.0, false, material),
    ]
}

fn world(scene: &Scene) -> World {
    World::new(scene).unwrap()
}

/// Traces `ray` with all the counting, at depth limit `max_depth`.
fn trace(w: &World, max_depth: u32, ray: &Ray) -> (crate::Color, RenderStats) {
    let accel = Accel::build(AccelKind::None, w);
    let settings = crate::Settings {
        max_depth,
        ..crate::Settings::default()
    };
    let tracer = Whitted::new(w, &accel, &settings);
    let mut tally = Tally::<RayCounts>::default();
    let c = tracer.trace(ray, &mut tally);
    (c, tally.stats())
}

/// The transmitted ray where `ray` first meets `w`, as the integrator makes it.
fn transmitted(w: &World, ray: &Ray) -> Transmitted {
    let accel = Accel::build(AccelKind::None, w);
    let tracer = Whitted::new(w, &accel, &crate::Settings::default());
    let hit = accel.nearest(w, ray, Real::INFINITY).expect("a hit");
    tracer.shading(ray, &hit).transmitted(w)
}

fn refracted(w: &World, ray: &Ray) -> Ray {
    match transmitted(w, ray) {
        Transmitted::Ray(r) => r,
        other => panic!("no refracted ray: {other:?}"),
    }
}

/// The angle between two vectors, in radians, in f64 (`atan2` of the cross and dot products:
/// accurate near 0, where `acos` of the dot is not).
fn angle(a: Vec3, b: Vec3) -> f64 {
    let (a, b) = (vec3_to_f64(a), vec3_to_f64(b));
    a.cross(b).length().atan2(a.dot(b))
}

/// Angles agree to this many radians: well above the refraction's own rounding in f32 (a few
/// ulps of the direction, 1e-7), far below any error of the model (a wrong index or normal
/// moves them by 0.01 or more).
const ANGLE_TOL: f64 = 2e-6;

fn sphere_scene(ior: f32) -> Scene {
    Scene {
        materials: vec![glass(ior), matte(glam::Vec3::new(1.0, 0.2, 0.1))],
        meshes: vec![square(-5.0, 20.0, true, 1)],
        spheres: vec![SphereDesc {
            center: DVec3::ZERO,
            radius: 1.0,
            material: 0,
        }],
        // Off to the side, so the wall behind the sphere is lit past it.
        lights: vec![Light::whitted(DVec3::new(4.0, 4.0, 0.0), None)],
        background: glam::Vec3::new(0.0, 0.0, 0.3),
        ..Scene::default()
    }
}

/// Through the centre of a glass sphere a ray is not bent: it enters and leaves along the
/// normal, and sees what it would see without the sphere (T = 1), at the cost of two
/// refraction rays and the two mirror rays (of weight 0) every transmitter casts.
#[test]
fn a_ray_through_the_centre_of_a_glass_sphere_goes_straight() {
    let w = world(&sphere_scene(1.5));
    let eye = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
    let inside = refracted(&w, &eye);
    assert!(angle(inside.dir, eye.dir) < ANGLE_TOL, "{:?}", inside.dir);
    assert!(inside.origin.z < 1.0, "starts inside: {:?}", inside.origin);
    let out = refracted(&w, &inside);
    assert!(angle(out.dir, eye.dir) < ANGLE_TOL, "{:?}", out.dir);
    assert!(out.origin.z < -1.0, "starts outside: {:?}", out.origin);

    let (c, s) = trace(&w, 2, &eye);
    let mut bare = sphere_scene(1.5);
    bare.spheres.clear();
    let (want, _) = trace(&world(&bare), 2, &eye);
    assert!((c - want).abs().max_element() < 1e-5, "{c:?} vs {want:?}");
    assert!(want.x > 0.1, "the wall is lit: {want:?}");
    // In, then out to the wall; the mirror rays: back to the sky, and inside to the front.
    assert_eq!((s.rays.refraction, s.hits.refraction), (2, 2));
    assert_eq!((s.rays.reflection, s.hits.reflection), (2, 1));
    assert_eq!(s.rays.primary, 1);
}

/// Off the centre, each refraction obeys Snell's law (`sin i = n sin t` entering, the inverse
/// leaving), and the ray leaves the sphere deviated by `2 (i - t)` in the plane of incidence.
#[test]
fn a_glass_sphere_bends_by_snells_law_at_both_walls() {
    for (ior, b) in [(1.5f64, 0.5f64), (1.33, 0.8), (2.0, 0.3), (1.5, -0.9)] {
        let w = world(&sphere_scene(ior as f32));
        let eye = Ray::new(Vec3::new(b as Real, 0.0, 5.0), -Vec3::Z);
        let (i, t) = (b.abs().asin(), (b.abs() / ior).asin());
        let inside = refracted(&w, &eye);
        let hit = ((b as Real), 0.0, (1.0 - b * b).sqrt() as Real);
        let n = Vec3::new(hit.0, hit.1, hit.2);
        assert!(
            (angle(-inside.dir, n) - t).abs() < ANGLE_TOL,
            "ior {ior}, b {b}"
        );
        let out = refracted(&w, &inside);
        let deviation = angle(out.dir, eye.dir);
        assert!(
            (deviation - 2.0 * (i - t)).abs() < 2.0 * ANGLE_TOL,
            "ior {ior}, b {b}: {deviation} against {}",
            2.0 * (i - t)
        );
        // Bent toward the axis, in the plane of incidence.
        assert!(out.dir.x * (b.signum() as Real) < 0.0 && out.dir.y.abs() < 1e-6);
    }
}

/// A slab's faces are parallel, so the ray leaves it in the direction it came, shifted sideways
/// by `h sin(i - t) / cos t`; inside it runs at the angle Snell's law gives.
#[test]
fn a_glass_slab_returns_the_entry_direction() {
    let h = 0.5;
    for (ior, deg) in [(1.5f64, 30.0f64), (1.5, 75.0), (1.33, 45.0), (2.4, 10.0)] {
        let scene = Scene {
            materials: vec![glass(ior as f32)],
            meshes: slab(h, 0),
            ..Scene::default()
        };
        let w = world(&scene);
        let i = deg.to_radians();
        let d = Vec3::new(i.sin() as Real, 0.0, -i.cos() as Real);
        // Entering at the origin, so the slab's size (4) bounds the offsets' errors.
        let eye = Ray::new(-d * 2.0, d);
        let inside = refracted(&w, &eye);
        let t = (i.sin() / ior).asin();
        assert!(
            (angle(inside.dir, -Vec3::Z) - t).abs() < ANGLE_TOL,
            "{ior} {deg}"
        );
        let out = refracted(&w, &inside);
        assert!(
            angle(out.dir, d) < 2.0 * ANGLE_TOL,
            "{ior} {deg}: {:?}",
            out.dir
        );
        // The exit ray's line against the entry ray's line, measured across them.
        let shift = f64::from((out.origin - eye.origin).cross(d).length());
        let want = h * (i - t).sin() / t.cos();
        assert!(
            (shift - want).abs() < 1e-4,
            "{ior} {deg}: {shift} against {want}"
        );
        // In and out (into the sky); the mirror rays: to the sky, and inside to the top.
        let (_, s) = trace(&w, 2, &eye);
        let counts =
            |k: ByKind, h: ByKind| (k.refraction, h.refraction, k.reflection, h.reflection);
        assert_eq!(counts(s.rays, s.hits), (2, 1, 2, 1), "{ior} {deg}");
    }
}

/// Inside glass of index 1.5 the critical angle is asin(1 / 1.5) = 41.8 degrees: below it the
/// ray leaves, above it nothing is transmitted and the weight T goes to the mirror ray, which
/// is counted as a reflection. A transmitter at total internal reflection then shades exactly
/// as a mirror of weight Ks + T does.
#[test]
fn past_the_critical_angle_the_transmitted_ray_is_reflected() {
    let critical = (1.0f64 / 1.5).asin().to_degrees();
    let from_inside = |deg: f64| {
        let i = deg.to_radians();
        let d = Vec3::new(i.sin() as Real, 0.0, -i.cos() as Real);
        // In the slab, half way down; a ray toward the bottom face.
        Ray::new(Vec3::new(0.0, 0.0, -0.25), d)
    };
    let mut glass = glass(1.5);
    glass.ks = 0.25;
    glass.transmittance = 0.5;
    glass.kd = 0.5;
    let scene = |m: Material| Scene {
        materials: vec![m],
        meshes: slab(0.5, 0),
        // Inside the slab, so that its inner faces are lit.
        lights: vec![Light::whitted(DVec3::new(-0.2, 0.0, -0.1), None)],
        background: glam::Vec3::new(0.2, 0.4, 0.6),
        ..Scene::default()
    };
    let w = world(&scene(glass));
    for deg in [critical - 0.5, 30.0, 0.0] {
        assert!(
            matches!(transmitted(&w, &from_inside(deg)), Transmitted::Ray(_)),
            "{deg}"
        );
    }
    for deg in [critical + 0.5, 60.0, 80.0] {
        assert!(
            matches!(
                transmitted(&w, &from_inside(deg)),
                Transmitted::TotalInternalReflection
            ),
            "{deg}"
        );
    }
    let mirror = Material {
        ks: 0.75,
        transmittance: 0.0,
        ..glass
    };
    let mirror = world(&scene(mirror));
    for depth in [0, 1, 3] {
        let ray = from_inside(60.0);
        let (c, s) = trace(&w, depth, &ray);
        let (want, sm) = trace(&mirror, depth, &ray);
        assert_eq!(c, want, "depth {depth}");
        assert!(c.max_element() > 0.0);
        assert_eq!((s.rays, s.hits), (sm.rays, sm.hits), "depth {depth}");
        assert_eq!(
            (s.rays.reflection, s.rays.refraction),
            (u64::from(depth), 0)
        );
    }
    // Below the critical angle: one refraction out (seeing the background) and the mirror ray.
    let (c, s) = trace(&w, 1, &from_inside(30.0));
    assert_eq!((s.rays.refraction, s.hits.refraction), (1, 0));
    assert_eq!(s.rays.reflection, 1);
    let (m, _) = trace(&mirror, 1, &from_inside(30.0));
    assert!(c != m);
}

/// A shading normal far from the geometric one can bend the refracted ray back to the
/// incident side, where no ray can be transmitted; T then goes to the mirror ray, counted as a
/// reflection, exactly as at total internal reflection, and the pixel loses no weight.
#[test]
fn a_refracted_ray_bent_back_by_the_shading_normal_gives_its_weight_to_the_mirror() {
    // Leaving glass (the square's outward side faces -z; the ray comes from +z) at 88 degrees
    // to the geometric normal, 8 degrees to a shading normal tilted 80 degrees toward the
    // ray: Snell's law bends the ray to z > 0, the side it came from.
    let tilt = 80f64.to_radians();
    let n = glam::Vec3::new(-tilt.sin() as f32, 0.0, tilt.cos() as f32);
    let bg = glam::Vec3::new(0.2, 0.4, 0.6);
    let scene = |m: Material| {
        let mut face = square(0.0, 4.0, false, 0);
        face.normals = Some(vec![n; face.positions.len()]);
        Scene {
            materials: vec![m],
            meshes: vec![face],
            background: bg,
            ..Scene::default()
        }
    };
    let i = 88f64.to_radians();
    let d = Vec3::new(i.sin() as Real, 0.0, -i.cos() as Real);
    let ray = Ray::new(Vec3::new(0.3, -0.2, 0.0) - d * 2.0, d);
    let w = world(&scene(glass(1.5)));
    assert!(matches!(transmitted(&w, &ray), Transmitted::Nothing));
    let mirror = world(&scene(Material {
        ks: 1.0,
        transmittance: 0.0,
        ..glass(1.5)
    }));
    for depth in [0, 1, 3] {
        let (c, s) = trace(&w, depth, &ray);
        let (want, sm) = trace(&mirror, depth, &ray);
        assert_eq!(c, want, "depth {depth}");
        assert_eq!((s.rays, s.hits), (sm.rays, sm.hits), "depth {depth}");
        assert_eq!(
            (s.rays.reflection, s.rays.refraction),
            (u64::from(depth.min(1)), 0)
        );
    }
    // The mirror ray sees the background, with all of T's weight.
    assert_eq!(trace(&w, 1, &ray).0, bg);
}

/// The transmitted ray is weighted by T and the eye ray is level 1: `max_depth` levels follow
/// it, each refraction one.
#[test]
fn the_transmitted_radiance_is_weighted_by_t_and_counted_by_level() {
    let bg = glam::Vec3::new(0.2, 0.4, 0.8);
    let scene = |t: f32| Scene {
        materials: vec![Material {
            transmittance: t,
            ..glass(1.5)
        }],
        meshes: slab(0.5, 0),
        background: bg,
        ..Scene::default()
    };
    let eye = Ray::new(
        Vec3::new(0.3, 0.1, 2.0),
        Vec3::new(-0.1, 0.05, -1.0).normalize(),
    );
    for t in [1.0, 0.5, 0.25] {
        let (c, s) = trace(&world(&scene(t)), 2, &eye);
        // Twice through a surface: T².
        let want = bg * (t * t);
        assert!((c - want).abs().max_element() < 1e-6, "T {t}: {c:?}");
        assert_eq!(s.rays.refraction, 2);
    }
    let w = world(&scene(1.0));
    // Each level one more of each: out of the slab, or (after an inner reflection of weight 0)
    // out of it again.
    for depth in [0, 1, 2, 5] {
        let (c, s) = trace(&w, depth, &eye);
        assert_eq!(s.rays.refraction, u64::from(depth), "depth {depth}");
        assert_eq!(s.rays.reflection, u64::from(depth), "depth {depth}");
        // Stopped inside the glass: its own (black) shading, not the background.
        assert_eq!(c == bg, depth >= 2, "depth {depth}");
    }
}

/// Shadow rays do not pass transmitters: the wall behind a glass sphere, lit from behind the
/// sphere, is in its shadow (Whitted's opaque shadows).
#[test]
fn transmitters_cast_opaque_shadows() {
    let mut scene = sphere_scene(1.5);
    scene.lights[0].position = DVec3::new(0.0, 0.0, 3.0);
    let w = world(&scene);
    // Seen past the sphere, the wall point straight behind it.
    let ray = Ray::new(
        Vec3::new(3.0, 0.0, 3.0),
        (Vec3::new(0.0, 0.0, -5.0) - Vec3::new(3.0, 0.0, 3.0)).normalize(),
    );
    let (c, s) = trace(&w, 3, &ray);
    assert_eq!(s.rays.refraction, 0);
    assert_eq!((s.rays.shadow, s.hits.shadow), (1, 1));
    assert_eq!(c, glam::Vec3::ZERO);
}
