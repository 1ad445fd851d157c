//! The accelerator chosen at run time ([`Accel`]): brute force, the BSP or the kd-tree behind
//! one type, built from an [`AccelKind`] and [`AccelParams`], answering [`Query`] by delegating
//! to the one it holds.

use super::geo::{Hit, Ray, RayPacket, Real};
use super::{
    BruteForce, BspTree, Counter, KdTree, LaneCounter, LaneMask, PrimitiveSet, Query, Tree, LANES,
};
use crate::{AccelKind, AccelParams, TreeStats};

/// An accelerator chosen at run time.
#[derive(Debug)]
pub enum Accel {
    None(BruteForce),
    Bsp(BspTree),
    Kd(KdTree),
}

impl Accel {
    /// Builds the accelerator of `kind` over `prims` with default options.
    pub fn build<S: PrimitiveSet + ?Sized>(kind: AccelKind, prims: &S) -> Self {
        Self::build_with(kind, prims, &AccelParams::default())
    }

    /// Builds the accelerator of `kind` over `prims`.
    pub fn build_with<S: PrimitiveSet + ?Sized>(
        kind: AccelKind,
        prims: &S,
        params: &AccelParams,
    ) -> Self {
        match kind {
            AccelKind::None => Accel::None(BruteForce::new(prims)),
            AccelKind::Bsp => Accel::Bsp(BspTree::build(prims, &params.bsp)),
            AccelKind::Kd => Accel::Kd(KdTree::build(prims, &params.kd)),
        }
    }

    /// Which accelerator this is.
    pub fn kind(&self) -> AccelKind {
        match self {
            Accel::None(_) => AccelKind::None,
            Accel::Bsp(_) => AccelKind::Bsp,
            Accel::Kd(_) => AccelKind::Kd,
        }
    }

    /// The tree behind a BSP or kd accelerator.
    pub fn tree(&self) -> Option<&Tree> {
        match self {
            Accel::None(_) => None,
            Accel::Bsp(t) => Some(t.tree()),
            Accel::Kd(t) => Some(t.tree()),
        }
    }

    /// Bytes the accelerator keeps beyond the primitives: 8 per node, 4 per leaf reference.
    pub fn memory_bytes(&self) -> usize {
        self.tree().map_or(0, |t| {
            std::mem::size_of_val(t.nodes()) + std::mem::size_of_val(t.prim_indices())
        })
    }

    /// Node and leaf figures of the tree (all zero for brute force).
    pub fn stats(&self) -> TreeStats {
        self.tree().map(Tree::stats).unwrap_or_default()
    }
}

impl Query for Accel {
    #[inline]
    fn nearest_counted<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        c: &mut C,
    ) -> Option<Hit> {
        match self {
            Accel::None(b) => b.nearest_counted(prims, ray, t_max, c),
            Accel::Bsp(t) => t.tree().nearest_counted(prims, ray, t_max, c),
            Accel::Kd(t) => t.tree().nearest_counted(prims, ray, t_max, c),
        }
    }

    #[inline]
    fn occluder_counted<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        skip: u32,
        c: &mut C,
    ) -> Option<u32> {
        match self {
            Accel::None(b) => b.occluder_counted(prims, ray, t_max, skip, c),
            Accel::Bsp(t) => t.tree().occluder_counted(prims, ray, t_max, skip, c),
            Accel::Kd(t) => t.tree().occluder_counted(prims, ray, t_max, skip, c),
        }
    }

    #[inline]
    fn nearest_packet_counted<S: PrimitiveSet + ?Sized, C: LaneCounter>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
        c: &mut C,
    ) -> [Option<Hit>; LANES] {
        match self {
            Accel::None(b) => b.nearest_packet_counted(prims, packet, t_max, active, c),
            Accel::Bsp(t) => t
                .tree()
                .nearest_packet_counted(prims, packet, t_max, active, c),
            Accel::Kd(t) => t
                .tree()
                .nearest_packet_counted(prims, packet, t_max, active, c),
        }
    }

    #[inline]
    fn occluder_packet_counted<S: PrimitiveSet + ?Sized, C: LaneCounter>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
        skip: &[u32; LANES],
        c: &mut C,
    ) -> [Option<u32>; LANES] {
        match self {
            Accel::None(b) => b.occluder_packet_counted(prims, packet, t_max, active, skip, c),
            Accel::Bsp(t) => t
                .tree()
                .occluder_packet_counted(prims, packet, t_max, active, skip, c),
            Accel::Kd(t) => t
                .tree()
                .occluder_packet_counted(prims, packet, t_max, active, skip, c),
        }
    }
}
