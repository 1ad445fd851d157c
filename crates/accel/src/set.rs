//! The primitives an accelerator is built over and queried with ([`PrimitiveSet`]): count,
//! bounds, bounds clipped to a cell, and intersection by index, for one ray or a packet. Slices
//! and vectors of any [`Primitive`] are sets; a scene mixing kinds implements it itself.

use super::geo::{Aabb, Hit, Lanes, PacketHits, PrimHit, Primitive, Ray, RayPacket, Real};
use super::LaneMask;

/// The primitives an accelerator is built over, addressed by index.
///
/// A slice of any [`Primitive`] is a set; a scene that mixes kinds implements this directly
/// (for example triangles first, then spheres), so that trees never learn what they hold.
pub trait PrimitiveSet: Sync {
    /// Number of primitives; indices run over `0..len()`.
    fn len(&self) -> usize;

    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Bounds of primitive `i`.
    fn bounds(&self, i: u32) -> Aabb;

    /// Bounds of the part of primitive `i` inside `cell` (see [`Primitive::clipped_bounds`]).
    fn clipped_bounds(&self, i: u32, cell: &Aabb) -> Aabb;

    /// [`PrimitiveSet::clipped_bounds`] for both halves of `cell` split at `pos` on axis `k`,
    /// for a primitive that straddles the plane and holds `bounds` in `cell`; each half within
    /// `bounds` (see [`Primitive::split_bounds`]).
    fn split_bounds(
        &self,
        i: u32,
        bounds: &Aabb,
        cell: &Aabb,
        k: usize,
        pos: Real,
    ) -> (Aabb, Aabb) {
        let (below, above) = cell.split_at(k, pos);
        (
            self.clipped_bounds(i, &below).intersection(*bounds),
            self.clipped_bounds(i, &above).intersection(*bounds),
        )
    }

    /// The nearest intersection of primitive `i` with `0 < t <= t_max`.
    fn intersect(&self, i: u32, ray: &Ray, t_max: Real) -> Option<Hit>;

    /// [`PrimitiveSet::intersect`] for the lanes of `mask` in a packet (lanes `t_max[l]`),
    /// each lane's answer the single ray's; a set may test the lanes together.
    #[inline]
    fn intersect_packet(
        &self,
        i: u32,
        packet: &RayPacket,
        t_max: Lanes,
        mask: LaneMask,
    ) -> PacketHits {
        let t_max = t_max.to_array();
        PacketHits::per_lane(mask, |l| {
            self.intersect(i, &packet.ray(l), t_max[l])
                .map(|h| PrimHit {
                    t: h.t,
                    u: h.u,
                    v: h.v,
                })
        })
    }
}

impl<P: Primitive + Sync> PrimitiveSet for [P] {
    #[inline]
    fn len(&self) -> usize {
        <[P]>::len(self)
    }

    #[inline]
    fn bounds(&self, i: u32) -> Aabb {
        self[i as usize].bounds()
    }

    #[inline]
    fn clipped_bounds(&self, i: u32, cell: &Aabb) -> Aabb {
        self[i as usize].clipped_bounds(cell)
    }

    #[inline]
    fn split_bounds(
        &self,
        i: u32,
        bounds: &Aabb,
        cell: &Aabb,
        k: usize,
        pos: Real,
    ) -> (Aabb, Aabb) {
        self[i as usize].split_bounds(bounds, cell, k, pos)
    }

    #[inline]
    fn intersect(&self, i: u32, ray: &Ray, t_max: Real) -> Option<Hit> {
        self[i as usize]
            .intersect(ray, t_max)
            .map(|h| Hit::new(i, h))
    }
}

impl<P: Primitive + Sync> PrimitiveSet for Vec<P> {
    #[inline]
    fn len(&self) -> usize {
        self.as_slice().len()
    }

    #[inline]
    fn bounds(&self, i: u32) -> Aabb {
        self.as_slice().bounds(i)
    }

    #[inline]
    fn clipped_bounds(&self, i: u32, cell: &Aabb) -> Aabb {
        self.as_slice().clipped_bounds(i, cell)
    }

    #[inline]
    fn split_bounds(
        &self,
        i: u32,
        bounds: &Aabb,
        cell: &Aabb,
        k: usize,
        pos: Real,
    ) -> (Aabb, Aabb) {
        self.as_slice().split_bounds(i, bounds, cell, k, pos)
    }

    #[inline]
    fn intersect(&self, i: u32, ray: &Ray, t_max: Real) -> Option<Hit> {
        self.as_slice().intersect(i, ray, t_max)
    }
}
