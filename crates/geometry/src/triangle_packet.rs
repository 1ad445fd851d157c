//! The four-ray triangle test, [`Triangle::intersect_packet`]: the packet side of `triangle.rs`.
//! Rays that share the watertight test's axis permutation are tested four lanes at a time
//! ([`Triangle::intersect_sheared`]), with the distance refined in f64 as the single-ray test
//! does; lanes on an edge and packets that do not share the permutation go to the single-ray
//! test, so every lane is answered exactly as one ray would be.

use super::triangle::{AGREE, REFINE_IN_F64};
use super::{Lanes, PacketHits, RayPacket, Real, ShearedLanes, Triangle, Vec3};
use crate::lanes::{F64x4, Mask4};

impl Triangle {
    /// [`Triangle::intersect_watertight`] for the lanes of `mask` of a packet: four lanes at
    /// once when the rays share the test's axis permutation ([`Triangle::intersect_sheared`]),
    /// the single-ray test for the lanes that does not decide and for packets that do not
    /// share it. The same answers as the single-ray test, lane for lane.
    #[inline(always)]
    pub fn intersect_packet(&self, p: &RayPacket, t_max: Lanes, mask: Mask4) -> PacketHits {
        // (Only for the rare lanes that need it: no per-test unpacking of `t_max`.)
        let one_by_one = |lanes: Mask4| {
            let limits = t_max.to_array();
            PacketHits::per_lane(lanes, |l| self.intersect_watertight(&p.ray(l), limits[l]))
        };
        match &p.sheared {
            Some(sheared) => {
                let (hits, on_edge) = self.intersect_sheared(p, sheared, t_max, mask);
                if on_edge == 0 {
                    hits
                } else {
                    hits.merge(on_edge, one_by_one(on_edge))
                }
            }
            None => one_by_one(mask),
        }
    }

    /// [`Triangle::intersect_watertight`] for the lanes of `mask` at once, rays sharing one
    /// axis permutation: the same operations lane by lane, so the same answers.
    ///
    /// Returns the hits with `0 < t <= t_max`, and the lanes this test leaves to the
    /// single-ray one: those where an edge function is exactly zero (the f64 recomputation and
    /// the edge-ownership rule).
    #[inline(always)]
    pub fn intersect_sheared(
        &self,
        packet: &RayPacket,
        p: &ShearedLanes,
        t_max: Lanes,
        mask: Mask4,
    ) -> (PacketHits, Mask4) {
        let [kx, ky, kz] = p.k;
        let [sx, sy, sz] = p.shear;
        // `(v - origin)[k]` per lane, then sheared: the scalar test's `a`, `b`, `c`.
        // (Read in place by index: a copy of the vertex would go through the stack.)
        let sheared = |q: &Vec3| {
            let q: &[Real; 3] = q.as_ref();
            let rel = |k: usize, o: Lanes| Lanes::splat(q[k]) - o;
            let (x, y, z) = (
                rel(kx, p.origin[0]),
                rel(ky, p.origin[1]),
                rel(kz, p.origin[2]),
            );
            (x - sx * z, y - sy * z, z)
        };
        let (ax, ay, a_z) = sheared(&self.v[0]);
        let (bx, by, b_z) = sheared(&self.v[1]);
        let (cx, cy, c_z) = sheared(&self.v[2]);
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        let zero = Lanes::splat(0.0);
        let on_edge = mask & (u.eq(zero) | v.eq(zero) | w.eq(zero));
        let negative = u.lt(zero) | v.lt(zero) | w.lt(zero);
        let positive = zero.lt(u) | zero.lt(v) | zero.lt(w);
        let det = u + v + w;
        let inside = mask & !on_edge & !(negative & positive) & !det.eq(zero);
        if inside == 0 {
            return (PacketHits::none(), on_edge);
        }
        let t_scaled = u * (sz * a_z) + v * (sz * b_z) + w * (sz * c_z);
        let inv_det = Lanes::splat(1.0) / det;
        let t = self.plane_distance_lanes(packet, t_scaled * inv_det, inside);
        let hits = PacketHits {
            mask: inside & zero.lt(t) & t.le(t_max),
            t,
            u: v * inv_det,
            v: w * inv_det,
        };
        (hits, on_edge)
    }

    /// [`Triangle::plane_distance`] for the four lanes of `p`, with the same operations; the
    /// lanes of `mask` are the ones that matter.
    #[inline]
    fn plane_distance_lanes(&self, p: &RayPacket, sheared: Lanes, mask: Mask4) -> Lanes {
        if !REFINE_IN_F64 {
            return sheared;
        }
        let (n, n_v0) = self.wide_plane();
        let n = n.map(F64x4::splat);
        let o = p.origin.map(Lanes::widen);
        let d = p.dir.map(Lanes::widen);
        let n_o = n[0] * o[0] + n[1] * o[1] + n[2] * o[2];
        let n_d = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
        let t_wide = (F64x4::splat(n_v0) - n_o) / n_d;
        let t = Lanes::from_wide(t_wide);
        let finite = t.abs().lt(Lanes::splat(Real::INFINITY));
        let agree = (t - sheared).abs().le(Lanes::splat(AGREE) * t.abs());
        if agree & mask == mask {
            return Lanes::select(finite, t, Lanes::splat(Real::NAN));
        }
        let (lo, hi) = self.wide_box();
        let inside = (0..3).fold(0b1111, |m, k| {
            let x = o[k] + d[k] * t_wide;
            m & F64x4::splat(lo[k]).le(x) & x.le(F64x4::splat(hi[k]))
        });
        Lanes::select(
            finite,
            Lanes::select(inside | agree, t, sheared),
            Lanes::splat(Real::NAN),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::super::Ray;
    use super::*;
    use proptest::prelude::*;

    fn grid_or_free() -> impl Strategy<Value = Real> {
        prop_oneof![(-4i32..=4).prop_map(|i| i as Real * 0.5), -2.0 as Real..2.0]
    }

    proptest! {
        /// The four-lane test decides every lane it keeps as the single-ray test does, bit
        /// for bit, and hands back only lanes on an edge; rays through vertices and edges
        /// (grid coordinates) and from grid points are frequent.
        #[test]
        fn packet_test_equals_the_single_ray_test(
            v in prop::array::uniform3(prop::array::uniform3(grid_or_free())),
            o in prop::array::uniform4(prop::array::uniform3(grid_or_free())),
            targets in prop::array::uniform4((0.0 as Real..1.0, 0.0 as Real..1.0)),
            t_max in prop_oneof![Just(Real::INFINITY), 0.5 as Real..10.0],
            mask in 0u32..16,
        ) {
            let t = Triangle::new(v[0].into(), v[1].into(), v[2].into());
            let rays: [Ray; 4] = std::array::from_fn(|l| {
                let (s, r) = targets[l];
                // Points of the triangle's plane, inside and outside it, and on its edges.
                let p = t.v[0] + (t.v[1] - t.v[0]) * (2.0 * s - 0.5) + (t.v[2] - t.v[0]) * r;
                let origin = Vec3::from(o[l]) + Vec3::new(0.0, 0.0, 5.0);
                let d = p - origin;
                Ray::new(origin, if d.length() > 1e-3 { d } else { Vec3::Z })
            });
            let packet = RayPacket::new(&rays, mask);
            let Some(sheared) = packet.sheared else {
                // Rays that permute differently are never tested together.
                prop_assume!(false);
                unreachable!()
            };
            let limits = [t_max, t_max * 0.5, t_max, t_max * 2.0];
            let (hits, on_edge) = t.intersect_sheared(&packet, &sheared, Lanes::from_array(limits), mask);
            let (hit, ts, us, vs) = (hits.mask, hits.t, hits.u, hits.v);
            prop_assert_eq!(hit & !mask, 0);
            prop_assert_eq!(on_edge & !mask, 0);
            let (ts, us, vs) = (ts.to_array(), us.to_array(), vs.to_array());
            for l in 0..4 {
                if mask >> l & 1 == 0 || on_edge >> l & 1 != 0 {
                    continue;
                }
                let want = t.intersect_watertight(&rays[l], limits[l]);
                prop_assert_eq!(hit >> l & 1 != 0, want.is_some(), "lane {}", l);
                if let Some(h) = want {
                    prop_assert_eq!(
                        (ts[l].to_bits(), us[l].to_bits(), vs[l].to_bits()),
                        (h.t.to_bits(), h.u.to_bits(), h.v.to_bits())
                    );
                }
            }
        }
    }
}
