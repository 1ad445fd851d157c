//! Origins of secondary rays: [`offset_ray_origin`] moves a hit point off its surface past its
//! error bound ([`HIT_POINT_REL_ERROR`]), so a shadow or reflection ray does not hit the surface
//! it leaves, at any scale and with no epsilon tuned per scene.

use super::{Real, RealBits, Vec3};

/// Relative error of a hit point computed from a primitive's own coordinates (a barycentric
/// blend of three vertices, or a sphere's centre plus its scaled normal), in units of the
/// primitive's magnitude: about four roundings (the blend's or the normal's and the sum's),
/// with a margin of two.
pub const HIT_POINT_REL_ERROR: Real = 8.0 * Real::EPSILON;

/// Moves a hit point off its surface for a secondary ray.
///
/// `p` is the computed hit point, `n` the geometric normal turned to the side the new ray
/// leaves on, `error` a bound on the absolute error of each coordinate of `p` (for a point
/// computed from a primitive's coordinates, [`HIT_POINT_REL_ERROR`] times their largest
/// magnitude). Two steps:
/// 1. `p` moves along `n` past its error box, by `error (|n_x| + |n_y| + |n_z|)`, as in Pharr,
///    Jakob and Humphreys, *Physically Based Rendering* 3rd ed., sec. 3.9.5 ("Robust spawned
///    ray origins"): this covers points whose coordinates are small against the primitive they
///    lie on (a large sphere's cap near a coordinate plane), where ulps of the point say
///    nothing about its error;
/// 2. each coordinate then moves a further 8 ulps along `n` by integer arithmetic on its
///    bits, after Wächter and Binder, "A Fast and Robust Method for Avoiding
///    Self-Intersection", Ray Tracing Gems, ch. 6 (2019), covering the rounding of step 1 and
///    of the ray's own arithmetic. The chapter's 256 ulps stand in for the error bound that
///    step 1 supplies; with them f32 would lose its contact shadows as soon as a scene lies
///    away from the origin (0.016 units at 1e3, 1 unit at 1e5). The chapter's absolute step
///    near the origin (2^-16 within 1/32 of it) is left out: step 1 sizes that case from the
///    primitive, so scenes a million times smaller than 1 keep their shadows.
///
/// # Numerical robustness
/// Needs no epsilon tuned per scene; valid for `n` of any length (only its direction is used).
pub fn offset_ray_origin(p: Vec3, n: Vec3, error: Real) -> Vec3 {
    const INT_SCALE: Real = 8.0;
    let n = n.normalize_or_zero();
    let d = error * (n.x.abs() + n.y.abs() + n.z.abs());
    let past = p + n * d;
    let mut out = past;
    for k in 0..3 {
        // Signed arithmetic on the bits: a step of `of_i` ulps away from zero or towards it.
        let of_i = (INT_SCALE * n[k]) as i64;
        let x = past[k];
        if x == 0.0 || of_i == 0 {
            continue;
        }
        let bits = x.to_bits() as i64;
        out[k] = Real::from_bits((if x < 0.0 { bits - of_i } else { bits + of_i }) as RealBits);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_moves_to_the_normal_side_at_every_scale() {
        let scales: [Real; 4] = [1e-3, 1.0, 1e3, 1e6];
        for scale in scales {
            let p = Vec3::new(0.3, -0.7, 0.5) * scale;
            let n = Vec3::new(0.2, -1.0, 0.4);
            let q = offset_ray_origin(p, n, HIT_POINT_REL_ERROR * p.abs().max_element());
            assert!((q - p).dot(n) > 0.0, "scale {scale}");
            // Small against the scale of the point.
            assert!(
                (q - p).length() <= 1e-3 * scale.max(1.0),
                "scale {scale}: {}",
                (q - p).length()
            );
        }
    }

    #[test]
    fn the_offset_clears_the_error_box_of_a_point_small_against_its_primitive() {
        // A point near y = 0 on a sphere of radius 1e5 centred at y = -1e5: its y is exact to
        // about ulp(1e5) = 0.008, far more than 256 ulps of y itself.
        let (p, n) = (Vec3::new(3.0, 1e-3, -2.0), Vec3::Y);
        let error = HIT_POINT_REL_ERROR * 2e5;
        let q = offset_ray_origin(p, n, error);
        assert!(q.y - p.y >= error, "moved only {}", q.y - p.y);
        assert!(q.y - p.y < 4.0 * error);
        // Without the error bound only the ulp step is left: less than the error.
        let bare = offset_ray_origin(p, n, 0.0);
        assert!(bare.y - p.y < 1e-6);
    }

    #[test]
    fn tiny_scenes_get_tiny_offsets() {
        let p = Vec3::new(3e-7, -2e-7, 1e-7);
        let q = offset_ray_origin(p, Vec3::Z, HIT_POINT_REL_ERROR * 1e-6);
        assert!(q.z > p.z && q.z - p.z < 1e-9, "moved {}", q.z - p.z);
    }
}
