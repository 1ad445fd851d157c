//! The secondary-ray offset for four hit points at once, and glam's normalisation lane by lane:
//! the packet side of `offset.rs`, with its operations in its order, so the same origins.

use super::{lane_vec3s, Lanes, Real, RealBits, Vec3};

/// [`offset_ray_origin`](super::offset_ray_origin) for four points at once, lane by lane with
/// its operations (glam's `normalize_or_zero` and the sums spelled out), so the same origins:
/// the normalisation, whose square root and division are most of the offset's latency, runs
/// four lanes at a time; the ulp steps are integer work on each coordinate.
pub fn offset_ray_origin_lanes(p: [Lanes; 3], n: [Lanes; 3], error: Lanes) -> [Vec3; 4] {
    const INT_SCALE: Real = 8.0;
    let n = normalize_or_zero_lanes(n);
    let d = error * ((n[0].abs() + n[1].abs()) + n[2].abs());
    let past = [0, 1, 2].map(|a| p[a] + n[a] * d);
    let (past, n) = (lane_vec3s(past), lane_vec3s(n));
    std::array::from_fn(|l| {
        let mut out = past[l].to_array();
        for (k, x) in out.iter_mut().enumerate() {
            let of_i = (INT_SCALE * n[l][k]) as i64;
            if *x == 0.0 || of_i == 0 {
                continue;
            }
            let bits = x.to_bits() as i64;
            *x = Real::from_bits((if *x < 0.0 { bits - of_i } else { bits + of_i }) as RealBits);
        }
        Vec3::from_array(out)
    })
}

/// glam's `normalize_or(fallback)` for each lane of `v`: `v * (1 / |v|)` when that factor is
/// finite and positive, else `fallback`, with glam's operations in glam's order.
#[inline]
pub fn normalize_or_lanes(v: [Lanes; 3], fallback: [Lanes; 3]) -> [Lanes; 3] {
    let rcp = Lanes::splat(1.0) / ((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]).sqrt();
    let unit = rcp.abs().lt(Lanes::splat(Real::INFINITY)) & Lanes::splat(0.0).lt(rcp);
    [0, 1, 2].map(|a| Lanes::select(unit, v[a] * rcp, fallback[a]))
}

/// glam's `normalize_or_zero` for each lane of `v` (see [`normalize_or_lanes`]).
#[inline]
pub fn normalize_or_zero_lanes(v: [Lanes; 3]) -> [Lanes; 3] {
    normalize_or_lanes(v, [Lanes::splat(0.0); 3])
}

#[cfg(test)]
mod tests {
    use super::super::{offset_ray_origin, vec3_lanes, HIT_POINT_REL_ERROR};
    use super::*;

    #[test]
    fn four_lanes_offset_as_one_point_each() {
        // Points at many scales and signs, normals of every length including zero (whose
        // offset is the error-free identity) and axis-aligned ones.
        let mut rng = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            ((rng >> 40) as f64 / (1u64 << 24) as f64 * 2.0 - 1.0) as Real
        };
        for round in 0..500 {
            let scale = [1e-6, 1e-3, 1.0, 1e3, 1e6][round % 5];
            let p: [Vec3; 4] = std::array::from_fn(|_| Vec3::new(next(), next(), next()) * scale);
            let n: [Vec3; 4] = std::array::from_fn(|l| match (round + l) % 7 {
                0 => Vec3::ZERO,
                1 => Vec3::X * next(),
                _ => Vec3::new(next(), next(), next()),
            });
            let error: [Real; 4] =
                std::array::from_fn(|l| HIT_POINT_REL_ERROR * p[l].abs().max_element());
            let lanes = vec3_lanes;
            let got = offset_ray_origin_lanes(lanes(p), lanes(n), Lanes::from_array(error));
            for l in 0..4 {
                let want = offset_ray_origin(p[l], n[l], error[l]);
                assert_eq!(
                    got[l].to_array().map(Real::to_bits),
                    want.to_array().map(Real::to_bits),
                    "{:?} {:?}",
                    p[l],
                    n[l]
                );
            }
        }
    }
}
