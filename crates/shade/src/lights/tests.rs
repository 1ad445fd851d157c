//! Photometric lights against the `KHR_lights_punctual` formulas (inverse square, the range
//! window, the spot cone, parallel unbounded shadows of directional lights), and the packet
//! path against the scalar one for them, in the precision this module is compiled for.

use super::super::acc::{Accel, AccelKind};
use super::super::geo::{Ray, Vec3};
use super::super::{count_work, render, Camera, Whitted, World};
use crate::stats::{RenderStats, Tally};
use crate::{Color, Control, Settings};
use accel::RayCounts;
use glam::DVec3;
use scene::{Falloff, LightKind, Material, Mesh, Scene};
use std::f32::consts::PI;

/// Radiances agree to this relative error: a few f32 roundings of the shading (1e-7 each),
/// far below what a wrong factor (cos, 1/d², pi) would move them.
const REL_TOL: f32 = 1e-5;

#[track_caller]
fn assert_close(got: Color, want: Color) {
    let err = (got - want).abs().max_element();
    assert!(
        err <= REL_TOL * want.abs().max_element().max(1e-6),
        "{got:?} is not {want:?}"
    );
}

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

/// The square `|x - cx|, |y - cy| <= s` at height `z`, facing `+z`.
fn square(cx: f64, cy: f64, z: f64, s: f64) -> Mesh {
    let c = [(-s, -s), (s, -s), (s, s), (-s, s)].map(|(x, y)| DVec3::new(cx + x, cy + y, z));
    Mesh {
        positions: c.to_vec(),
        normals: None,
        colors: None,
        uvs: None,
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        material: 0,
    }
}

fn photometric(
    position: DVec3,
    color: glam::Vec3,
    kind: LightKind,
    range: Option<f64>,
) -> scene::Light {
    scene::Light {
        position,
        color: Some(color),
        kind,
        falloff: Falloff::Photometric { range },
    }
}

/// A floor `z = 0` of 16 x 16 in `material`, lit by `light` (small, so that hit points are
/// accurate to a few 1e-7: the range window near its edge amplifies their error).
fn floor_scene(material: Material, light: scene::Light) -> Scene {
    Scene {
        materials: vec![material],
        meshes: vec![square(0.0, 0.0, 0.0, 8.0)],
        lights: vec![light],
        ..Scene::default()
    }
}

/// The radiance seen looking straight down at `(x, y)` from height `from_z`, and the counts.
fn look_down(scene: &Scene, x: f64, y: f64, from_z: f64) -> (Color, RenderStats) {
    let w = World::new(scene).unwrap();
    let accel = Accel::build(AccelKind::Kd, &w);
    let tracer = Whitted::new(&w, &accel, &Settings::default());
    let mut tally = Tally::<RayCounts>::default();
    let o = Vec3::new(x as _, y as _, from_z as _);
    let c = tracer.trace(&Ray::new(o, -Vec3::Z), &mut tally);
    (c, tally.stats())
}

const RED: glam::Vec3 = glam::Vec3::new(0.9, 0.1, 0.1);

/// The red cube seen head on: base colour / pi times 100 cd / 7².
#[test]
fn a_point_light_falls_off_with_the_inverse_square() {
    let light = photometric(
        DVec3::new(0.0, 0.0, 7.0),
        glam::Vec3::splat(100.0),
        LightKind::Point,
        None,
    );
    let s = floor_scene(matte(RED), light);
    let (c, stats) = look_down(&s, 0.0, 0.0, 10.0);
    assert_close(c, RED / PI * (100.0 / 49.0));
    assert_eq!(stats.rays.shadow, 1);
    // Off axis: E = I cos(theta) / d², cos(theta) = 7 / d.
    let d2 = 3.0f32 * 3.0 + 49.0;
    let (c, _) = look_down(&s, 3.0, 0.0, 10.0);
    assert_close(c, RED / PI * (100.0 * (7.0 / d2.sqrt()) / d2));
}

/// `clamp(1 - (d / range)^4, 0, 1) / d²`; beyond the range no light and no shadow ray.
#[test]
fn the_range_window_cuts_light_off_smoothly() {
    let light = photometric(
        DVec3::new(0.0, 0.0, 2.0),
        glam::Vec3::splat(10.0),
        LightKind::Point,
        Some(4.0),
    );
    let s = floor_scene(matte(glam::Vec3::ONE), light);
    // Not too near the edge, where the window's cancellation (1 - q⁴) amplifies f32 rounding.
    for x in [0.0f64, 2.0, 3.0, 3.2] {
        let d2 = x * x + 4.0;
        let window = 1.0 - (d2 / 16.0) * (d2 / 16.0);
        let (c, stats) = look_down(&s, x, 0.0, 10.0);
        let e = 10.0 * (2.0 / d2.sqrt()) / d2 * window;
        assert_close(c, glam::Vec3::ONE / PI * e as f32);
        assert_eq!(stats.rays.shadow, 1);
    }
    // d = sqrt(3.5² + 4) > 4: outside.
    let (c, stats) = look_down(&s, 3.5, 0.0, 10.0);
    assert_eq!((c, stats.rays.shadow), (Color::ZERO, 0));
}

/// Inside the inner cone full intensity, between the cones the extension's
/// `clamp(cos(a) s + o, 0, 1)²`, outside the outer cone nothing and no shadow ray.
#[test]
fn a_spot_follows_the_extensions_cone_falloff() {
    let (inner, outer) = (0.2f64, 0.4f64);
    let kind = LightKind::Spot {
        direction: DVec3::NEG_Z,
        inner_cone: inner,
        outer_cone: outer,
    };
    let h = 5.0f64;
    let light = photometric(DVec3::new(0.0, 0.0, h), glam::Vec3::splat(50.0), kind, None);
    let s = floor_scene(matte(RED), light);
    let scale = 1.0 / (inner.cos() - outer.cos());
    for (a, lit) in [
        (0.0f64, true),
        (0.15, true),
        (0.25, true),
        (0.3, true),
        (0.38, true),
        (0.45, false),
    ] {
        let x = h * a.tan();
        let cone = (a.cos() * scale - outer.cos() * scale)
            .clamp(0.0, 1.0)
            .powi(2);
        if a <= inner {
            assert_eq!(cone, 1.0);
        }
        let d2 = h * h + x * x;
        let e = 50.0 * a.cos() / d2 * cone;
        let (c, stats) = look_down(&s, x, 0.0, 10.0);
        assert_close(c, RED / PI * e as f32);
        assert_eq!(stats.rays.shadow, u64::from(lit), "angle {a}");
    }
}

/// A directional light's shadow rays run parallel to it without end: squares at heights 1 and
/// 30 shade exactly their parallel projections along the light onto the floor.
#[test]
fn a_directional_light_casts_parallel_unbounded_shadows() {
    // Travelling along +x and down at 45°: a point (x, y, 0) sees the light towards (-1, 0, 1).
    let direction = DVec3::new(1.0, 0.0, -1.0).normalize();
    let light = photometric(
        DVec3::ZERO,
        glam::Vec3::splat(2.0),
        LightKind::Directional { direction },
        None,
    );
    let mut s = floor_scene(matte(RED), light);
    s.meshes[0] = square(15.0, 0.0, 0.0, 20.0);
    s.meshes.push(square(0.0, 0.0, 1.0, 0.5));
    s.meshes.push(square(0.0, 5.0, 30.0, 0.5));
    let lit = RED / PI * (2.0 * std::f32::consts::FRAC_1_SQRT_2);
    // Looking down from z = 0.5, under the low square.
    for (x, y, shadowed) in [
        (0.45, 0.0, false),
        (0.55, 0.0, true),
        (1.45, 0.0, true),
        (1.55, 0.0, false),
        (29.45, 5.0, false),
        (29.55, 5.0, true),
        (30.45, 5.0, true),
        (30.55, 5.0, false),
        (30.0, 5.55, false),
    ] {
        let (c, stats) = look_down(&s, x, y, 0.5);
        assert_eq!(stats.rays.shadow, 1);
        if shadowed {
            assert_eq!((c, stats.hits.shadow), (Color::ZERO, 1), "({x}, {y})");
        } else {
            assert_close(c, lit);
        }
    }
    // Facing away from the light: no shadow ray.
    let mut away = s.clone();
    away.lights[0].kind = LightKind::Directional {
        direction: -direction,
    };
    let (c, stats) = look_down(&away, 3.0, 0.0, 10.0);
    assert_eq!((c, stats.rays.shadow), (Color::ZERO, 0));
}

/// Colour × intensity tints the light channel by channel; the highlight is the normalised
/// Phong lobe `Ks (shine + 2) / (2 pi)` at the mirror direction.
#[test]
fn colour_and_highlight_of_photometric_lights() {
    let light = photometric(
        DVec3::new(0.0, 0.0, 7.0),
        glam::Vec3::new(8.0, 4.0, 2.0),
        LightKind::Point,
        None,
    );
    let (c, _) = look_down(&floor_scene(matte(glam::Vec3::ONE), light), 0.0, 0.0, 10.0);
    assert_close(c, glam::Vec3::new(8.0, 4.0, 2.0) / (49.0 * PI));
    let shiny = Material {
        color: RED,
        kd: 0.5,
        ks: 0.5,
        shine: 10.0,
        transmittance: 0.0,
        ior: 1.0,
        texture: None,
    };
    let light = photometric(
        DVec3::new(0.0, 0.0, 7.0),
        glam::Vec3::splat(49.0),
        LightKind::Point,
        None,
    );
    let (c, _) = look_down(&floor_scene(shiny, light), 0.0, 0.0, 10.0);
    assert_close(
        c,
        RED * 0.5 / PI + glam::Vec3::splat(0.5 * 12.0 / (2.0 * PI)),
    );
}

/// The packet renderer gives every pixel and count of the ray-by-ray counting pass, with a
/// spot (partly outside its cone), a ranged point light and a directional light.
#[test]
fn packets_match_single_rays_for_photometric_lights() {
    let spot = LightKind::Spot {
        direction: DVec3::new(0.3, 0.0, -1.0).normalize(),
        inner_cone: 0.3,
        outer_cone: 0.6,
    };
    let mut s = floor_scene(
        matte(RED),
        photometric(
            DVec3::new(0.0, 0.0, 4.0),
            glam::Vec3::splat(30.0),
            spot,
            None,
        ),
    );
    s.meshes.push(square(0.5, 0.5, 1.0, 0.7));
    s.lights.push(photometric(
        DVec3::new(-2.0, 1.0, 3.0),
        glam::Vec3::new(5.0, 9.0, 2.0),
        LightKind::Point,
        Some(5.0),
    ));
    let direction = DVec3::new(-0.5, 0.2, -1.0).normalize();
    s.lights.push(photometric(
        DVec3::ZERO,
        glam::Vec3::ONE,
        LightKind::Directional { direction },
        None,
    ));
    let w = World::new(&s).unwrap();
    let accel = Accel::build(AccelKind::Kd, &w);
    let camera =
        Camera::look_at(Vec3::new(0.0, -6.0, 6.0), Vec3::ZERO, Vec3::Z, 60.0, 24, 20).unwrap();
    let settings = Settings::default();
    let packets = render(&w, &accel, &camera, &settings, Control::default()).unwrap();
    let rays = count_work(&w, &accel, &camera, &settings, Control::default()).unwrap();
    assert_eq!(packets.film, rays.film);
    assert_eq!(
        (packets.stats.rays, packets.stats.hits),
        (rays.stats.rays, rays.stats.hits)
    );
    // Some lanes are lit, some shadowed, some outside the spot or the range.
    let shadow = packets.stats.rays.shadow;
    assert!(shadow > 0 && shadow < 3 * 24 * 20, "{shadow}");
    assert!(packets.stats.hits.shadow > 0);
}
