//! What a ray/primitive test reports and what the acceleration structures need of a primitive:
//! [`PrimHit`] (distance and surface parameters), [`Hit`] (plus the primitive's index, in the
//! `(t, prim)` order that makes the nearest hit unique) and the [`Primitive`] trait.

use super::{Aabb, Ray, Real};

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
