use super::geo::{Hit, Ray, RayPacket, Real};
use super::{BruteForce, BspTree, Counter, KdTree, NoCount, PrimitiveSet, Tree};
use super::{LaneMask, ALL_LANES, LANES};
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

    /// The nearest hit with `0 < t <= t_max`, ties broken by the lower primitive index.
    #[inline]
    pub fn nearest<S: PrimitiveSet + ?Sized>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
    ) -> Option<Hit> {
        self.nearest_counted(prims, ray, t_max, &mut NoCount)
    }

    /// Whether any primitive is hit with `0 < t <= t_max` (shadow rays); stops at the first.
    #[inline]
    pub fn occluded<S: PrimitiveSet + ?Sized>(&self, prims: &S, ray: &Ray, t_max: Real) -> bool {
        self.occluded_counted(prims, ray, t_max, &mut NoCount)
    }

    /// [`Accel::nearest`], counting traversal steps and intersection tests in `c`.
    #[inline]
    pub fn nearest_counted<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        c: &mut C,
    ) -> Option<Hit> {
        match self {
            Accel::None(b) => b.nearest(prims, ray, t_max, c),
            Accel::Bsp(t) => t.tree().nearest(prims, ray, t_max, c),
            Accel::Kd(t) => t.tree().nearest(prims, ray, t_max, c),
        }
    }

    /// [`Accel::occluded`], counting traversal steps and intersection tests in `c`.
    #[inline]
    pub fn occluded_counted<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        c: &mut C,
    ) -> bool {
        self.occluder_counted(prims, ray, t_max, crate::SKIP_NONE, c)
            .is_some()
    }

    /// A primitive other than `skip` hit with `0 < t <= t_max` (the first found; which one
    /// depends on the accelerator), or `None`: the occluder of a shadow ray, for a
    /// last-occluder cache. `skip` ([`crate::SKIP_NONE`] for none) is for the primitive a
    /// shadow ray leaves when it cannot occlude the ray (a plane the ray moves away from):
    /// the caller knows that, the tree does not.
    #[inline]
    pub fn occluder_counted<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        skip: u32,
        c: &mut C,
    ) -> Option<u32> {
        match self {
            Accel::None(b) => b.occluder(prims, ray, t_max, skip, c),
            Accel::Bsp(t) => t.tree().occluder(prims, ray, t_max, skip, c),
            Accel::Kd(t) => t.tree().occluder(prims, ray, t_max, skip, c),
        }
    }

    /// [`Accel::nearest`] for the lanes of `active` in a packet of rays (other lanes get
    /// `None`); each lane's answer is the single ray's.
    #[inline]
    pub fn nearest_packet<S: PrimitiveSet + ?Sized>(
        &self,
        prims: &S,
        rays: &[Ray; LANES],
        t_max: &[Real; LANES],
        active: LaneMask,
    ) -> [Option<Hit>; LANES] {
        let packet = RayPacket::new(rays, active & ALL_LANES);
        self.nearest_of_packet(prims, &packet, t_max, active)
    }

    /// [`Accel::occluder_counted`] for the lanes of `active` in a packet of rays (other lanes
    /// get `None`), lane `l` skipping `skip[l]`; whether a lane is occluded is the single
    /// ray's answer.
    #[inline]
    pub fn occluder_packet<S: PrimitiveSet + ?Sized>(
        &self,
        prims: &S,
        rays: &[Ray; LANES],
        t_max: &[Real; LANES],
        active: LaneMask,
        skip: &[u32; LANES],
    ) -> [Option<u32>; LANES] {
        let packet = RayPacket::new(rays, active & ALL_LANES);
        self.occluder_of_packet(prims, &packet, t_max, active, skip)
    }

    /// [`Accel::nearest_packet`] for a packet made from lanes
    /// ([`RayPacket::from_lanes`](super::geo::RayPacket::from_lanes)); `active` must be a subset
    /// of the packet's own lanes.
    #[inline]
    pub fn nearest_of_packet<S: PrimitiveSet + ?Sized>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
    ) -> [Option<Hit>; LANES] {
        match self {
            Accel::None(b) => std::array::from_fn(|l| {
                (active >> l & 1 != 0)
                    .then(|| b.nearest(prims, &packet.ray(l), t_max[l], &mut NoCount))
                    .flatten()
            }),
            Accel::Bsp(t) => t.tree().nearest_of_packet(prims, packet, t_max, active),
            Accel::Kd(t) => t.tree().nearest_of_packet(prims, packet, t_max, active),
        }
    }

    /// [`Accel::occluder_packet`] for a packet made from lanes
    /// ([`RayPacket::from_lanes`](super::geo::RayPacket::from_lanes)); `active` must be a subset
    /// of the packet's own lanes.
    #[inline]
    pub fn occluder_of_packet<S: PrimitiveSet + ?Sized>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
        skip: &[u32; LANES],
    ) -> [Option<u32>; LANES] {
        match self {
            Accel::None(b) => std::array::from_fn(|l| {
                (active >> l & 1 != 0)
                    .then(|| b.occluder(prims, &packet.ray(l), t_max[l], skip[l], &mut NoCount))
                    .flatten()
            }),
            Accel::Bsp(t) => t
                .tree()
                .occluder_of_packet(prims, packet, t_max, active, skip),
            Accel::Kd(t) => t
                .tree()
                .occluder_of_packet(prims, packet, t_max, active, skip),
        }
    }
}
