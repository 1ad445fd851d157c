//! The four-ray sphere test, [`Sphere::intersect_packet`]: the packet side of `sphere.rs`, the
//! precise test's operations lane by lane.

use super::{Lanes, PacketHits, RayPacket, Sphere};
use crate::lanes::Mask4;

impl Sphere {
    /// [`Sphere::intersect_precise`] for the lanes of `mask` at once: the same operations
    /// lane by lane, so the same answers: the hits with `0 < t <= t_max`.
    #[inline(always)]
    pub fn intersect_packet(&self, p: &RayPacket, t_max: Lanes, mask: Mask4) -> PacketHits {
        let c3 = self.center.to_array();
        let f: [Lanes; 3] = std::array::from_fn(|a| p.origin[a] - Lanes::splat(c3[a]));
        let d = &p.dir;
        let dot = |x: &[Lanes; 3], y: &[Lanes; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
        let zero = Lanes::splat(0.0);
        // `-x` as `-1 * x`, which is exact and keeps the sign of a zero (the root's sign).
        let b = Lanes::splat(-1.0) * dot(&f, d);
        let r2 = Lanes::splat(self.radius * self.radius);
        let c = dot(&f, &f) - r2;
        // The common miss (origin outside, closest approach not ahead), as the scalar test.
        let mut open = mask & !(zero.lt(c) & b.le(zero));
        if open == 0 {
            return PacketHits::none();
        }
        let a = dot(d, d);
        let s = b / a;
        let l: [Lanes; 3] = std::array::from_fn(|k| f[k] + d[k] * s);
        let disc = r2 - dot(&l, &l);
        open &= disc.ge(zero);
        if open == 0 {
            return PacketHits::none();
        }
        let q = b + (a * disc).sqrt().copysign(b);
        let (x, y) = (c / q, q / a);
        let x_first = x.le(y);
        let (t0, t1) = (Lanes::select(x_first, x, y), Lanes::select(x_first, y, x));
        // A tangent ray with b == 0: the single root at the closest approach.
        let tangent = q.eq(zero);
        let (t0, t1) = (Lanes::select(tangent, s, t0), Lanes::select(tangent, s, t1));
        let t = Lanes::select(zero.lt(t0), t0, t1);
        PacketHits {
            mask: open & zero.lt(t) & t.le(t_max),
            t,
            u: zero,
            v: zero,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Ray, Real, Vec3};
    use super::*;
    use proptest::prelude::*;

    fn coordinate() -> impl Strategy<Value = Real> {
        prop_oneof![(-6i32..=6).prop_map(|i| i as Real * 0.5), -4.0 as Real..4.0]
    }

    proptest! {
        /// The four-lane test answers every lane as the single-ray test does, bit for bit:
        /// origins inside, on and outside the sphere, tangent and axis-parallel rays.
        #[test]
        fn packet_test_equals_the_single_ray_test(
            c in prop::array::uniform3(coordinate()), r in prop_oneof![Just(1.0 as Real), 0.01 as Real..3.0],
            // Offsets of the origins from the centre: on the unit sphere (r = 1) often.
            o in prop::array::uniform4(prop::array::uniform3(prop_oneof![Just(0.0 as Real), Just(1.0), Just(-1.0), coordinate()])),
            d in prop::array::uniform4(prop::array::uniform3(prop_oneof![Just(0.0 as Real), Just(1.0), Just(-1.0), -1.0 as Real..1.0])),
            t_max in prop_oneof![Just(Real::INFINITY), 0.5 as Real..10.0],
            mask in 0u32..16,
        ) {
            let s = Sphere::new(c.into(), r);
            let rays: [Ray; 4] = std::array::from_fn(|l| {
                let d = Vec3::from(d[l]);
                let origin = s.center + Vec3::from(o[l]);
                Ray::new(origin, if d.length() > 1e-3 { d } else { Vec3::X })
            });
            let packet = RayPacket::new(&rays, mask);
            let limits = [t_max, t_max * 0.5, t_max, t_max * 2.0];
            let hits = s.intersect_packet(&packet, Lanes::from_array(limits), mask);
            let (hit, t) = (hits.mask, hits.t);
            prop_assert_eq!(hit & !mask, 0);
            let t = t.to_array();
            for l in 0..4 {
                if mask >> l & 1 == 0 {
                    continue;
                }
                let want = s.intersect_precise(&rays[l], limits[l]);
                prop_assert_eq!(hit >> l & 1 != 0, want.is_some(), "lane {}", l);
                if let Some(h) = want {
                    prop_assert_eq!(t[l].to_bits(), h.t.to_bits(), "lane {}", l);
                }
            }
        }
    }
}
