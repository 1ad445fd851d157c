use super::{Real, RealBits, Vec3};

/// Moves a hit point off its surface for a secondary ray, after Wächter and Binder, "A Fast and
/// Robust Method for Avoiding Self-Intersection", Ray Tracing Gems, ch. 6 (2019).
///
/// `p` is the computed hit point, `n` the geometric normal turned to the side the new ray
/// leaves on. Each coordinate is moved along `n` by a fixed number of units in the last place
/// (integer arithmetic on the float's bits), or by a small absolute amount near the origin where
/// ulps vanish. The offset thus scales with the magnitude of the point, not with one scene's size.
///
/// # Numerical robustness
/// Needs no epsilon tuned per scene; valid for `n` of any length (only its direction is used
/// through the sign and relative magnitude of its components).
pub fn offset_ray_origin(p: Vec3, n: Vec3) -> Vec3 {
    // The chapter's constants are for f32: 256 ulps, and 2^-16 absolute within 1/32 of the
    // origin. In f64 the same 256 ulps are kept and the absolute step shrinks by the same factor
    // as the ulp of 1/32 (2^-29), so both precisions offset by the same number of ulps.
    const ORIGIN: Real = 1.0 / 32.0;
    const FLOAT_SCALE: Real = if Real::MANTISSA_DIGITS > 24 {
        1.0 / 35184372088832.0 // 2^-45
    } else {
        1.0 / 65536.0 // 2^-16
    };
    const INT_SCALE: Real = 256.0;
    let n = n.normalize_or_zero();
    let mut out = p;
    for k in 0..3 {
        // Signed arithmetic on the bits: a step of `of_i` ulps away from zero or towards it.
        let of_i = (INT_SCALE * n[k]) as i64;
        let bits = p[k].to_bits() as i64;
        let moved =
            Real::from_bits((if p[k] < 0.0 { bits - of_i } else { bits + of_i }) as RealBits);
        out[k] = if p[k].abs() < ORIGIN {
            p[k] + FLOAT_SCALE * n[k]
        } else {
            moved
        };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_moves_to_the_normal_side_at_every_scale() {
        for scale in [1e-3f32, 1.0, 1e3, 1e6] {
            let p = Vec3::new(0.3, -0.7, 0.5) * scale;
            let n = Vec3::new(0.2, -1.0, 0.4);
            let q = offset_ray_origin(p, n);
            assert!((q - p).dot(n) > 0.0, "scale {scale}");
            // Small against the scale of the point.
            assert!(
                (q - p).length() <= 1e-3 * scale.max(1.0),
                "scale {scale}: {}",
                (q - p).length()
            );
        }
    }
}
