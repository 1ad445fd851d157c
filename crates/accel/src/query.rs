//! The queries every accelerator answers ([`Query`]): the nearest hit and an occluder, for one
//! ray or a [`RayPacket`] of [`LANES`] rays, and their implementation for the trees (the BSP
//! and the kd-tree answer through their [`Tree`]; brute force implements it next to itself).
//!
//! It must not know how a tree is built; the walks themselves live in [`super::traverse`]
//! (one ray) and [`super::packet`] (a packet).

use super::geo::{Hit, Ray, RayPacket, Real};
use super::{packet, traverse};
use super::{Counter, LaneCounter, LaneMask, NoCount, PrimitiveSet, Tree, LANES};

/// Ray queries against the primitives an accelerator was built over.
///
/// `prims` must be the set the accelerator was built from. Single-ray queries are generic over
/// the [`Counter`] of their work, so the uncounted conveniences ([`Query::nearest`],
/// [`Query::occluded`]) compile to the same code as if counting did not exist. A packet's
/// answer is, lane for lane, the single ray's.
pub trait Query {
    /// The nearest hit with `0 < t <= t_max`, ties broken by the lower primitive index (the
    /// brute-force answer), counting traversal steps and intersection tests in `c`.
    fn nearest_counted<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        c: &mut C,
    ) -> Option<Hit>;

    /// A primitive other than `skip` hit with `0 < t <= t_max` (the first found; which one
    /// depends on the accelerator), or `None`: the occluder of a shadow ray, for a
    /// last-occluder cache. `skip` ([`crate::SKIP_NONE`] for none) is for the primitive a
    /// shadow ray leaves when it cannot occlude the ray (a plane the ray moves away from):
    /// the caller knows that, the accelerator does not. Counts its work in `c`.
    fn occluder_counted<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        skip: u32,
        c: &mut C,
    ) -> Option<u32>;

    /// [`Query::nearest_counted`] for the lanes of `active` of `packet`, lane `l` up to
    /// `t_max[l]` (other lanes get `None`); each lane's answer is the single ray's. `active`
    /// must be a subset of the packet's own lanes. Counts each lane's work in `c` (see
    /// [`crate::LaneCounter`] for what a lane's step and test are).
    fn nearest_packet_counted<S: PrimitiveSet + ?Sized, C: LaneCounter>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
        c: &mut C,
    ) -> [Option<Hit>; LANES];

    /// [`Query::occluder_counted`] for the lanes of `active` of `packet` (other lanes get
    /// `None`), lane `l` up to `t_max[l]` and skipping `skip[l]`; whether a lane is occluded
    /// is the single ray's answer. `active` must be a subset of the packet's own lanes.
    /// Counts each lane's work in `c`.
    fn occluder_packet_counted<S: PrimitiveSet + ?Sized, C: LaneCounter>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
        skip: &[u32; LANES],
        c: &mut C,
    ) -> [Option<u32>; LANES];

    /// [`Query::nearest_packet_counted`] without counting.
    #[inline]
    fn nearest_packet<S: PrimitiveSet + ?Sized>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
    ) -> [Option<Hit>; LANES] {
        self.nearest_packet_counted(prims, packet, t_max, active, &mut NoCount)
    }

    /// [`Query::occluder_packet_counted`] without counting.
    #[inline]
    fn occluder_packet<S: PrimitiveSet + ?Sized>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
        skip: &[u32; LANES],
    ) -> [Option<u32>; LANES] {
        self.occluder_packet_counted(prims, packet, t_max, active, skip, &mut NoCount)
    }

    /// [`Query::nearest_counted`] without counting.
    #[inline]
    fn nearest<S: PrimitiveSet + ?Sized>(&self, prims: &S, ray: &Ray, t_max: Real) -> Option<Hit> {
        self.nearest_counted(prims, ray, t_max, &mut NoCount)
    }

    /// Whether any primitive is hit with `0 < t <= t_max` (shadow rays); stops at the first.
    #[inline]
    fn occluded<S: PrimitiveSet + ?Sized>(&self, prims: &S, ray: &Ray, t_max: Real) -> bool {
        self.occluder_counted(prims, ray, t_max, crate::SKIP_NONE, &mut NoCount)
            .is_some()
    }
}

impl Query for Tree {
    fn nearest_counted<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        c: &mut C,
    ) -> Option<Hit> {
        traverse::nearest(self, prims, ray, t_max, c)
    }

    fn occluder_counted<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        skip: u32,
        c: &mut C,
    ) -> Option<u32> {
        traverse::occluder(self, prims, ray, t_max, skip, c)
    }

    fn nearest_packet_counted<S: PrimitiveSet + ?Sized, C: LaneCounter>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
        c: &mut C,
    ) -> [Option<Hit>; LANES] {
        packet::nearest_packet(self, prims, packet, t_max, active, c)
    }

    fn occluder_packet_counted<S: PrimitiveSet + ?Sized, C: LaneCounter>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
        skip: &[u32; LANES],
        c: &mut C,
    ) -> [Option<u32>; LANES] {
        packet::occluder_packet(self, prims, packet, t_max, active, skip, c)
    }
}
