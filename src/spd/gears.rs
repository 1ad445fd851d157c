//! SPD's `gears`: a cube of `SF³` meshing gears (every fifth one glass) over a reflective
//! square floor, five lights.
//!
//! Rebuilt from the facts of Eric Haines' `gears.c` (SPD 3.x): 36 teeth per gear; a tooth's
//! outline is two points on the outer radius at ±0.19 of the tooth's angle and two on the inner
//! radius at 0.3 and 0.7 of it; the outer radius is 0.995 of the gear's, the inner 0.9 of it;
//! gears of radius `1 / (SF - (SF - 1) 0.05)` stand on a grid of pitch `1.9` radii in x and y,
//! `1 / SF` apart in z from z = 1 down, `min(0.1, 1 / (2 SF))` thick, turned by half a tooth
//! on alternate cells so neighbours mesh; materials and colours as SPD writes them for NFF.
//! SPD outputs each gear face as one concave 144-gon; here it is the fan of triangles from the
//! gear's centre (the outline is star-shaped about it: the same surface). Faces are wound
//! counterclockwise seen from outside, as SPD writes them, which the refraction needs.

use super::math::{v3, M3, V3};
use super::{empty_scene, ground_square, material, phong_power, MeshBuilder, View, SPD_BACKGROUND};
use scene::Scene;
use std::f64::consts::PI;

/// SPD's default size factor: 64 gears.
pub const GEARS_SIZE_FACTOR: u32 = 4;

/// The largest size factor [`gears`] accepts: 8 is 512 gears, 295 000 triangles.
pub const MAX_GEARS_SIZE_FACTOR: u32 = 8;

/// Teeth per gear (a multiple of 4).
const TEETH: usize = 36;
/// Outer radius of the teeth against the gear's radius: a little short of it, so meshing gears
/// keep a gap.
const OUTER_EDGE_RATIO: f64 = 0.995;
/// Radius of the tooth roots against the gear's radius.
const INNER_EDGE_RATIO: f64 = 0.9;
const EDGE_DIFF: f64 = 1.0 - INNER_EDGE_RATIO;
/// Thickness of a gear against the unit cube's width (at most).
const DEPTH_RATIO: f64 = 0.1;

/// Triangles of one gear: two faces of `4 TEETH` fan triangles and `4 TEETH` side quads.
pub fn gear_triangle_count() -> usize {
    4 * TEETH * 4
}

/// SPD's gears at `size_factor` (SPD's `-s`; its default is [`GEARS_SIZE_FACTOR`]): `SF³` gears
/// of [`gear_triangle_count`] triangles over a floor square of 2, five lights, SPD's view,
/// at 512 x 512 as SPD writes it.
///
/// # Panics
/// When `size_factor` is 0 or above [`MAX_GEARS_SIZE_FACTOR`].
pub fn gears(size_factor: u32) -> Scene {
    assert!(
        (1..=MAX_GEARS_SIZE_FACTOR).contains(&size_factor),
        "gears size factor {size_factor} is not in 1..={MAX_GEARS_SIZE_FACTOR}"
    );
    let view = View {
        from: v3(-1.1, -2.1, 2.6),
        at: v3(0.0, 0.0, 0.0),
        up: v3(0.0, 0.0, 1.0),
        angle_deg: 45.0,
        hither: 1.0,
    };
    let lights = [
        v3(2.0, 4.0, 4.0),
        v3(-2.0, 4.0, 3.0),
        v3(2.0, -2.5, 2.5),
        v3(-1.0, -4.0, 2.0),
        // Just behind the eye.
        v3(-1.111, -2.121, 2.626),
    ];
    let mut scene = empty_scene(view, SPD_BACKGROUND, &lights);
    scene.resolution = Some((512, 512));
    // The floor: off white, diffuse 0.3, mirror 0.6, highlight angle 37 degrees.
    scene.materials = vec![material([
        1.0,
        0.85,
        0.7,
        0.3,
        0.6,
        phong_power(37.0),
        0.0,
        0.0,
    ])];
    scene.meshes = vec![ground_square(2.0, 0.0, 0)];

    let sf = f64::from(size_factor);
    let radius = 1.0 / (sf - (sf - 1.0) * EDGE_DIFF / 2.0);
    let first = v3(-1.0 + radius, -1.0 + radius, 1.0);
    let step = v3(
        radius * (2.0 - EDGE_DIFF),
        radius * (2.0 - EDGE_DIFF),
        -1.0 / sf,
    );
    let thickness = DEPTH_RATIO.min(1.0 / (2.0 * sf));
    let n = size_factor as usize;
    for iz in 0..n {
        for iy in 0..n {
            for ix in 0..n {
                let centre = v3(
                    first.x + ix as f64 * step.x,
                    first.y + iy as f64 * step.y,
                    first.z + iz as f64 * step.z,
                );
                let k = scene.materials.len() as u32;
                scene.materials.push(gear_material(ix, iy, iz));
                let offset = PI * ((ix + iy + iz) % 2) as f64 / TEETH as f64;
                let mut mesh = MeshBuilder::with_capacity(false, 8 * TEETH + 2, 16 * TEETH);
                gear(
                    &mut mesh,
                    centre,
                    offset,
                    OUTER_EDGE_RATIO * radius,
                    (1.0 - EDGE_DIFF) * radius,
                    thickness,
                );
                scene.meshes.push(mesh.finish(k));
            }
        }
    }
    scene
}

/// SPD's pseudo-random gear colour (the largest channel 1) and its material: every gear whose
/// `(4 ix + 2 iy + iz) mod 5` is 0 is glass (Kd 0.2, T 0.8, index 1.1), the others matte.
fn gear_material(ix: usize, iy: usize, iz: usize) -> scene::Material {
    let frac = |x: f64| x - x.floor();
    let c = [
        0.01 + frac((ix * 3 + iy * 2 + iz + 1) as f64 * 5.0 / 7.0),
        0.01 + frac((iy * 3 + iz * 2 + ix + 1) as f64 * 3.0 / 7.0),
        0.01 + frac((iz * 3 + ix * 2 + iy + 1) as f64 * 2.0 / 7.0),
    ];
    let scale = c[0].max(c[1]).max(c[2]);
    let [r, g, b] = c.map(|x| (x / scale) as f32);
    if (ix * 4 + iy * 2 + iz).is_multiple_of(5) {
        material([r, g, b, 0.2, 0.0, phong_power(0.0), 0.8, 1.1])
    } else {
        material([r, g, b, 1.0, 0.0, phong_power(0.0), 0.0, 0.0])
    }
}

/// One gear: its top face at `centre.z`, the bottom `thickness` below, the sides between.
fn gear(mesh: &mut MeshBuilder, centre: V3, offset: f64, outer: f64, inner: f64, thickness: f64) {
    let tooth = 2.0 * PI / TEETH as f64;
    // The outline counterclockwise about +z: per tooth, two outer points and two roots.
    let mut outline = Vec::with_capacity(4 * TEETH);
    for k in 0..TEETH {
        let a = offset + tooth * k as f64;
        for (frac, r) in [(-0.19, outer), (0.19, outer), (0.3, inner), (0.7, inner)] {
            outline.push(centre + M3::rotation(V3::Z, a + frac * tooth) * v3(r, 0.0, 0.0));
        }
    }
    let down = v3(0.0, 0.0, -thickness);
    let top: Vec<u32> = outline.iter().map(|&p| mesh.vertex(p, None)).collect();
    let bottom: Vec<u32> = outline
        .iter()
        .map(|&p| mesh.vertex(p + down, None))
        .collect();
    let (ct, cb) = (mesh.vertex(centre, None), mesh.vertex(centre + down, None));
    let m = outline.len();
    for i in 0..m {
        let j = (i + 1) % m;
        // Top faces +z, bottom -z (clockwise about +z), sides outward.
        mesh.triangle(ct, top[i], top[j]);
        mesh.triangle(cb, bottom[j], bottom[i]);
        mesh.quad(top[i], bottom[i], bottom[j], top[j]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_glass_follow_spd() {
        let s = gears(GEARS_SIZE_FACTOR);
        assert_eq!(s.meshes.len(), 1 + 64);
        assert_eq!(s.triangle_count(), 2 + 64 * gear_triangle_count());
        assert_eq!(s.lights.len(), 5);
        let glass = s.materials.iter().filter(|m| m.is_transmitter()).count();
        // (4 ix + 2 iy + iz) mod 5 == 0 over 4 x 4 x 4 cells.
        let want = (0..64)
            .filter(|i: &usize| (4 * (i % 4) + 2 * (i / 4 % 4) + i / 16).is_multiple_of(5))
            .count();
        assert_eq!(glass, want);
        assert!(glass > 8 && glass < 20, "{glass}");
        // The floor mirrors.
        assert_eq!(s.materials[0].ks, 0.6);
    }

    /// Every face of a gear is wound outward: the sum of area-weighted normals of a closed
    /// surface is zero, and every triangle's normal points away from the gear's axis or along
    /// z away from its mid-plane.
    #[test]
    fn gears_are_closed_and_wound_outward() {
        let s = gears(2);
        for mesh in &s.meshes[1..] {
            let p = |i: u32| mesh.positions[i as usize];
            let centre = mesh.positions.iter().sum::<glam::DVec3>() / mesh.positions.len() as f64;
            let mut sum = glam::DVec3::ZERO;
            for t in &mesh.triangles {
                let [a, b, c] = t.map(p);
                let n = (b - a).cross(c - a);
                sum += n;
                let mid = (a + b + c) / 3.0 - centre;
                assert!(n.dot(mid) > 0.0, "inward face at {mid:?}");
            }
            assert!(sum.length() < 1e-9, "{sum:?}");
        }
    }
}
