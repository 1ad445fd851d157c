//! SPD's `balls`: the sphereflake.
//!
//! A sphere of radius 0.5 at the origin grows along +z; every sphere below the size factor's level
//! blooms nine children of a third of its radius, touching it, in the nine directions of
//! [`child_directions`] turned to its own growth direction. Spheres are written depth first
//! (a sphere, then its first child's whole flake, then its second child's, ...).

use super::math::{v3, M3, V3};
use super::{empty_scene, ground_square, material, View, SPD_BACKGROUND};
use scene::{Scene, SphereDesc};

/// The paper's size factor: `(9^7 - 1) / 8 = 597 871` spheres.
pub const BALLS_SIZE_FACTOR: u32 = 6;

/// The largest size factor [`balls`] accepts: 8 is 48 million spheres (over 1 GiB as a scene).
pub const MAX_BALLS_SIZE_FACTOR: u32 = 8;

/// Number of spheres of the sphereflake of size factor `d`: `1 + 9 + ... + 9^d = (9^(d+1) - 1) / 8`.
pub fn balls_sphere_count(size_factor: u32) -> usize {
    (9usize.pow(size_factor + 1) - 1) / 8
}

/// SPD's sphereflake at `size_factor` (SPD's `-s`; the paper's is [`BALLS_SIZE_FACTOR`]): the
/// flake of [`balls_sphere_count`] spheres over a floor square of 2 triangles, 3 lights, SPD's
/// view and materials, at [`RESOLUTION`](super::RESOLUTION).
///
/// # Panics
/// When `size_factor > MAX_BALLS_SIZE_FACTOR`.
pub fn balls(size_factor: u32) -> Scene {
    assert!(
        size_factor <= MAX_BALLS_SIZE_FACTOR,
        "balls size factor {size_factor} is above {MAX_BALLS_SIZE_FACTOR}"
    );
    let view = View {
        from: v3(2.1, 1.3, 1.7),
        at: v3(0.0, 0.0, 0.0),
        up: v3(0.0, 0.0, 1.0),
        angle_deg: 45.0,
        hither: 0.01,
    };
    let lights = [v3(4.0, 3.0, 2.0), v3(1.0, -4.0, 4.0), v3(-3.0, 1.0, 5.0)];
    let mut scene = empty_scene(view, SPD_BACKGROUND, &lights);
    scene.materials = vec![
        material([1.0, 0.75, 0.33, 0.8, 0.0, 100000.0, 0.0, 1.0]), // floor
        material([1.0, 0.9, 0.7, 0.5, 0.5, 3.0827, 0.0, 1.0]),     // spheres
    ];
    scene.meshes = vec![ground_square(12.0, -0.5, 0)];
    scene.spheres = Vec::with_capacity(balls_sphere_count(size_factor));
    let dirs = child_directions();
    flake(
        &mut scene.spheres,
        &dirs,
        v3(0.0, 0.0, 0.0),
        0.5,
        V3::Z,
        size_factor,
    );
    scene
}

/// Writes the sphere `(center, radius)` and, if `levels > 0`, its nine sub-flakes.
fn flake(
    out: &mut Vec<SphereDesc>,
    dirs: &[V3; 9],
    center: V3,
    radius: f64,
    growth: V3,
    levels: u32,
) {
    out.push(SphereDesc {
        center: center.dvec(),
        radius,
        material: 1,
    });
    if levels == 0 {
        return;
    }
    let turn = rotation_from_z(growth);
    let child_radius = radius / 3.0;
    for &d in dirs {
        let dir = turn * d;
        let child = center + dir * (radius + child_radius);
        flake(out, dirs, child, child_radius, dir, levels - 1);
    }
}

/// The nine child directions of a sphere growing along +z: the unit vectors (1, 1, 0)/√2,
/// (1, 0, -1)/√2 and (0, 1, -1)/√2 turned about (1, -1, 0)/√2 by asin(2/√6), then those three
/// turned about z by 120° and by 240°.
pub(crate) fn child_directions() -> [V3; 9] {
    let s2 = std::f64::consts::SQRT_2;
    let base = [
        v3(1.0, 1.0, 0.0) * (1.0 / s2),
        v3(1.0, 0.0, -1.0) * (1.0 / s2),
        v3(0.0, 1.0, -1.0) * (1.0 / s2),
    ];
    let tilt = M3::rotation(v3(1.0, -1.0, 0.0) * (1.0 / s2), (2.0 / 6f64.sqrt()).asin());
    let tilted = base.map(|v| tilt * v);
    let mut out = [V3::Z; 9];
    for set in 0..3 {
        let rz = M3::rotation(V3::Z, set as f64 * 2.0 * std::f64::consts::PI / 3.0);
        for (k, &v) in tilted.iter().enumerate() {
            out[set * 3 + k] = rz * v;
        }
    }
    out
}

/// The rotation that takes +z to the unit vector `d`: the identity for +z, a half turn about y for
/// -z, otherwise the turn about `(z × d)/|z × d|` by `acos(d.z)`.
fn rotation_from_z(d: V3) -> M3 {
    let axis = V3::Z.cross(d);
    let len = axis.length();
    if len < 1e-12 {
        if d.z > 0.0 {
            M3::IDENTITY
        } else {
            M3::rotation(V3::Y, std::f64::consts::PI)
        }
    } else {
        M3::rotation(axis * (1.0 / len), d.z.clamp(-1.0, 1.0).acos())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_are_unit_and_turned_to_any_growth() {
        let dirs = child_directions();
        for d in dirs {
            assert!((d.length() - 1.0).abs() < 1e-12);
        }
        // The first direction is (1, 1, 2)/√6.
        assert!((dirs[0] - v3(1.0, 1.0, 2.0) * (1.0 / 6f64.sqrt())).length() < 1e-12);
        for g in [
            V3::Z,
            -V3::Z,
            V3::X,
            v3(1.0, -2.0, 0.5).normalize(),
            dirs[4],
        ] {
            assert!((rotation_from_z(g) * V3::Z - g).length() < 1e-12, "{g:?}");
        }
    }
}
