use super::{Aabb, Lanes, Ray, Real};
use crate::lanes::Mask4;

/// A ray/primitive intersection as a primitive reports it: distance and surface parameters.
///
/// For triangles `u` and `v` are the barycentric weights of the second and third vertex; for
/// spheres they are unused (0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimHit {
    pub t: Real,
    pub u: Real,
    pub v: Real,
}

/// One primitive's hits for a packet of four rays: the lanes hit and, in those lanes, the
/// [`PrimHit`] fields.
#[derive(Clone, Copy, Debug)]
pub struct PacketHits {
    pub mask: Mask4,
    pub t: Lanes,
    pub u: Lanes,
    pub v: Lanes,
}

impl PacketHits {
    /// No lane hit.
    #[inline]
    pub fn none() -> Self {
        let zero = Lanes::splat(0.0);
        PacketHits {
            mask: 0,
            t: zero,
            u: zero,
            v: zero,
        }
    }

    /// The hits of the lanes of `mask`, computed one by one by `hit(lane)` (`None`: a miss).
    #[inline]
    pub fn per_lane(mask: Mask4, mut hit: impl FnMut(usize) -> Option<PrimHit>) -> Self {
        let hits: [Option<PrimHit>; 4] =
            std::array::from_fn(|l| if mask >> l & 1 != 0 { hit(l) } else { None });
        let field = |f: fn(&PrimHit) -> Real| {
            Lanes::from_array(hits.each_ref().map(|h| h.as_ref().map_or(0.0, f)))
        };
        PacketHits {
            mask: (0..4).fold(0, |m, l| m | (hits[l].is_some() as Mask4) << l),
            t: field(|h| h.t),
            u: field(|h| h.u),
            v: field(|h| h.v),
        }
    }

    /// `self` with the lanes of `lanes` (a subset of the lanes it was computed for) replaced
    /// by `other`'s.
    #[inline]
    pub fn merge(self, lanes: Mask4, other: PacketHits) -> Self {
        PacketHits {
            mask: (self.mask & !lanes) | (other.mask & lanes),
            t: Lanes::select(lanes, other.t, self.t),
            u: Lanes::select(lanes, other.u, self.u),
            v: Lanes::select(lanes, other.v, self.v),
        }
    }
}

/// The nearest hit of a ray in a set of primitives: a [`PrimHit`] plus the primitive's index.
///
/// Hits are ordered by `(t, prim)`: of two hits at the same distance the lower index wins, which
/// makes the nearest hit unique and independent of the order in which primitives are tested.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: Real,
    pub prim: u32,
    pub u: Real,
    pub v: Real,
}

impl Hit {
    /// Attaches a primitive index to a primitive's hit.
    #[inline]
    pub fn new(prim: u32, h: PrimHit) -> Self {
        Hit {
            t: h.t,
            prim,
            u: h.u,
            v: h.v,
        }
    }

    /// True if `self` is nearer than `other` in the `(t, prim)` order.
    #[inline]
    pub fn is_before(&self, other: &Hit) -> bool {
        self.t < other.t || (self.t == other.t && self.prim < other.prim)
    }
}

/// What an acceleration structure needs of a primitive, and nothing more.
pub trait Primitive {
    /// The primitive's axis-aligned bounds.
    fn bounds(&self) -> Aabb;

    /// Bounds of the part of the primitive inside `cell`, never smaller than that part (it may
    /// be larger). Empty when the primitive certainly does not meet the cell.
    fn clipped_bounds(&self, cell: &Aabb) -> Aabb;

    /// Bounds of the parts of the primitive in both halves of `cell` split at `pos` on axis `k`
    /// (below, above), each never smaller than that part and within `bounds`: what a build
    /// needs for a primitive that straddles the plane, given `bounds`, the (conservative)
    /// bounds it holds for the part in `cell`. Primitives that clip can do both halves for less
    /// than twice one.
    fn split_bounds(&self, bounds: &Aabb, cell: &Aabb, k: usize, pos: Real) -> (Aabb, Aabb) {
        let (below, above) = cell.split_at(k, pos);
        (
            self.clipped_bounds(&below).intersection(*bounds),
            self.clipped_bounds(&above).intersection(*bounds),
        )
    }

    /// The nearest intersection with `0 < t <= t_max`, if any.
    fn intersect(&self, ray: &Ray, t_max: Real) -> Option<PrimHit>;
}
