//! Havran's TA_rec^B traversal, shared by the BSP and kd-trees, made exact against brute force.
//!
//! V. Havran, "Heuristic Ray Shooting Algorithms", PhD thesis, CTU Prague 2000, appendix C:
//! the ray's entry and exit points of the current cell live on an explicit stack; at an inner
//! node the split axis coordinates of the two points are compared with the split position
//! (no division, no direction sign), and only when the segment crosses the plane is the
//! crossing distance computed and a new point pushed. That keeps rays parallel to a plane safe.
//!
//! # Exactness against brute force
//! The nearest hit must be the brute-force nearest hit, `(t, primitive)` for `(t, primitive)`.
//! Three rules, each a small widening that only ever visits more cells:
//! - **Coordinate tolerance `tau`.** Entry and exit coordinates carry rounding errors; a side of
//!   a plane is skipped only when the whole segment is farther than `tau` from it. A segment that
//!   lies within `tau` of the plane (rays in the split plane, nearly parallel rays) visits both
//!   children over its whole interval: this is Havran's "Z" case made tolerant.
//! - **Overlapping children.** At a crossing the near child ends a little after the computed
//!   crossing distance and the far child begins a little before it (by the error bound of the
//!   division and by `tau / |d_k|`), so a hit computed just across the plane is never in a gap.
//! - **Keep the best, stop late.** A leaf's hit is only a candidate; every cell whose entry
//!   distance is not beyond the candidate (plus a margin) is still visited, and candidates are
//!   compared by `(t, primitive)`, so ties at a cell boundary go to the lower index as in brute
//!   force.

use super::geo::{Aabb, Hit, Ray, Real, Vec3};
use super::tree::{Tree, MAX_TREE_DEPTH};
use super::{Counter, PrimitiveSet};
use std::cell::RefCell;

/// Relative rounding tolerance of coordinates and distances: 8 machine epsilons (2^-20 in f32,
/// 2^-49 in f64).
pub(super) const REL_TOL: Real = 8.0 * Real::EPSILON;

/// A point of the ray: its distance and position (an array, so that the split axis indexes it
/// directly).
#[derive(Clone, Copy, Debug)]
struct RayPoint {
    t: Real,
    p: [Real; 3],
}

/// A deferred cell: the node and the ray's entry and exit points of it.
#[derive(Clone, Copy, Debug)]
struct Frame {
    node: u32,
    entry: RayPoint,
    exit: RayPoint,
}

const EMPTY_FRAME: Frame = Frame {
    node: 0,
    entry: RayPoint {
        t: 0.0,
        p: [0.0; 3],
    },
    exit: RayPoint {
        t: 0.0,
        p: [0.0; 3],
    },
};

/// One frame per tree level suffices: each inner node on the way down defers at most one child.
pub(super) const STACK_SIZE: usize = MAX_TREE_DEPTH as usize + 2;

/// Per-ray constants of the traversal.
struct RayFrame<'a> {
    ray: &'a Ray,
    /// The ray's origin, direction and inverse direction as arrays (indexed by the split axis
    /// without the branches of a `Vec3` index).
    origin: [Real; 3],
    dir: [Real; 3],
    inv_dir: [Real; 3],
    /// Absolute coordinate tolerance.
    tau: Real,
    /// `tau` in units of `t` along the ray's dominant axis (`tau * min |1/d|`).
    tau_t: Real,
}

impl<'a> RayFrame<'a> {
    fn new(tree: &Tree, ray: &'a Ray) -> Self {
        let tau = REL_TOL * (ray.origin.abs().max_element() + tree.scale);
        // `tau / max |d|`, as a product: `min |1/d|` is the rounded `1 / max |d|` exactly, so
        // this is that quotient within an ulp, without a division on the way to the first
        // node (the packet walk's margin uses the same product).
        let tau_t = tau * ray.inv_dir.abs().min_element();
        RayFrame {
            ray,
            origin: ray.origin.to_array(),
            dir: ray.dir.to_array(),
            inv_dir: ray.inv_dir.to_array(),
            tau,
            tau_t,
        }
    }

    /// The point at `t`: `ray.at(t)`, component for component the same arithmetic.
    #[inline(always)]
    fn point(&self, t: Real) -> RayPoint {
        let (o, d) = (&self.origin, &self.dir);
        RayPoint {
            t,
            p: [o[0] + d[0] * t, o[1] + d[1] * t, o[2] + d[2] * t],
        }
    }

    /// The point at `t` with its axis-`k` coordinate pinned to `split` (a point on that plane).
    ///
    /// Built in registers by selects: assigning `p[k]` through the index would make a narrow
    /// store that the next whole-point load cannot forward from (a store-forwarding stall, the
    /// traversal's hottest instruction in perf).
    #[inline(always)]
    fn point_on_plane(&self, t: Real, k: usize, split: Real) -> RayPoint {
        let q = self.point(t);
        RayPoint {
            t,
            p: [0, 1, 2].map(|i| if i == k { split } else { q.p[i] }),
        }
    }

    /// The ray's interval in the tree's (padded) box, clipped to `[0, t_max]`.
    fn root_interval(&self, tree: &Tree, t_max: Real) -> Option<(RayPoint, RayPoint)> {
        if tree.nodes.is_empty() || tree.bounds.is_empty() {
            return None;
        }
        let pad = Vec3::splat(self.tau);
        let padded = Aabb::new(tree.bounds.min - pad, tree.bounds.max + pad);
        let limit = t_max + self.margin(t_max);
        let (t0, t1) = padded.intersect_ray(self.ray, 0.0, limit)?;
        let entry = if t0 == 0.0 {
            RayPoint {
                t: 0.0,
                p: self.origin,
            }
        } else {
            self.point(t0)
        };
        Some((entry, self.point(t1)))
    }

    /// How far beyond a candidate's distance a cell may begin and still hold a hit that the
    /// candidate does not beat (rounding of the primitive's `t` and of the cell's entry).
    #[inline(always)]
    fn margin(&self, t: Real) -> Real {
        REL_TOL * t.abs() + self.tau_t
    }

    /// Where to go at an inner node: the children to visit, and for a crossing the distances
    /// at which the near child ends and the far child begins.
    #[inline(always)]
    fn classify(&self, axis: usize, split: Real, entry: &RayPoint, exit: &RayPoint) -> Step {
        let (a, b) = (entry.p[axis], exit.p[axis]);
        let tau = self.tau;
        // `min(a, b) <= hi` and `max(a, b) >= lo` without the NaN handling of `min`/`max`
        // (the same answer: a NaN operand is ignored either way).
        let (hi, lo) = (split + tau, split - tau);
        // (`|`, not `||`: two branch-free comparisons beat a short-circuit branch.)
        let left = (a <= hi) | (b <= hi);
        let right = (a >= lo) | (b >= lo);
        match (left, right) {
            (true, false) => Step::Only(Side::Left),
            (false, true) => Step::Only(Side::Right),
            // Only NaN coordinates get here; such a ray meets nothing.
            (false, false) => Step::Nothing,
            (true, true) => {
                if (a - split).abs() <= tau && (b - split).abs() <= tau {
                    Step::Both
                } else {
                    let near = if a < b { Side::Left } else { Side::Right };
                    let inv = self.inv_dir[axis];
                    let t = (split - self.origin[axis]) * inv;
                    let err = REL_TOL * t.abs() + self.tau * inv.abs();
                    Step::Cross {
                        near,
                        near_exit: (t + err).min(exit.t),
                        far_entry: (t - err).max(entry.t),
                    }
                }
            }
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    Left,
    Right,
}

enum Step {
    Only(Side),
    Both,
    Cross {
        near: Side,
        near_exit: Real,
        far_entry: Real,
    },
    Nothing,
}

/// What a leaf does with its primitives; `true` ends the traversal.
trait LeafVisitor {
    fn visit<S: PrimitiveSet + ?Sized, C: Counter>(
        &mut self,
        prims: &S,
        ray: &Ray,
        indices: &[u32],
        c: &mut C,
    ) -> bool;

    /// Whether a cell entered at `t_entry` may still matter.
    fn wants(&self, t_entry: Real, frame: &RayFrame) -> bool;
}

struct Nearest {
    /// `t_max` until a hit is found, then the best hit's `t`.
    t_limit: Real,
    best: Option<Hit>,
}

impl LeafVisitor for Nearest {
    #[inline(always)]
    fn visit<S: PrimitiveSet + ?Sized, C: Counter>(
        &mut self,
        prims: &S,
        ray: &Ray,
        indices: &[u32],
        c: &mut C,
    ) -> bool {
        for &i in indices {
            c.intersection_test();
            if let Some(h) = prims.intersect(i, ray, self.t_limit) {
                if self.best.is_none_or(|b| h.is_before(&b)) {
                    self.t_limit = h.t;
                    self.best = Some(h);
                }
            }
        }
        false
    }

    #[inline(always)]
    fn wants(&self, t_entry: Real, frame: &RayFrame) -> bool {
        match self.best {
            None => true,
            Some(b) => t_entry <= b.t + frame.margin(b.t),
        }
    }
}

struct AnyHit {
    t_max: Real,
    /// A primitive not to test (`SKIP_NONE`: none).
    skip: u32,
    /// The first primitive found that is hit.
    hit: Option<u32>,
}

impl LeafVisitor for AnyHit {
    #[inline(always)]
    fn visit<S: PrimitiveSet + ?Sized, C: Counter>(
        &mut self,
        prims: &S,
        ray: &Ray,
        indices: &[u32],
        c: &mut C,
    ) -> bool {
        self.hit = indices.iter().copied().find(|&i| {
            i != self.skip && {
                c.intersection_test();
                prims.intersect(i, ray, self.t_max).is_some()
            }
        });
        self.hit.is_some()
    }

    #[inline(always)]
    fn wants(&self, _t_entry: Real, _frame: &RayFrame) -> bool {
        true
    }
}

thread_local! {
    /// The traversal stack of this thread: filled once, reused by every ray (a fresh array per
    /// ray cost a 2 KiB memset, 6 % of a render).
    static STACK: RefCell<[Frame; STACK_SIZE]> = const { RefCell::new([EMPTY_FRAME; STACK_SIZE]) };
}

/// TA_rec^B over `tree`, calling `visitor` on the leaves the ray passes, near to far.
fn walk<S, C, V>(tree: &Tree, prims: &S, ray: &Ray, t_max: Real, visitor: &mut V, c: &mut C)
where
    S: PrimitiveSet + ?Sized,
    C: Counter,
    V: LeafVisitor,
{
    let frame = RayFrame::new(tree, ray);
    let Some((entry, exit)) = frame.root_interval(tree, t_max) else {
        return;
    };
    // A visitor never starts another walk, so the borrow is never taken twice; if it ever
    // were, the fallback is a fresh stack, not a panic.
    STACK.with(|cell| match cell.try_borrow_mut() {
        Ok(mut stack) => walk_from(
            tree, prims, ray, &frame, entry, exit, visitor, c, &mut stack,
        ),
        Err(_) => {
            let mut stack = [EMPTY_FRAME; STACK_SIZE];
            walk_from(
                tree, prims, ray, &frame, entry, exit, visitor, c, &mut stack,
            )
        }
    });
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn walk_from<S, C, V>(
    tree: &Tree,
    prims: &S,
    ray: &Ray,
    frame: &RayFrame,
    mut entry: RayPoint,
    mut exit: RayPoint,
    visitor: &mut V,
    c: &mut C,
    stack: &mut [Frame; STACK_SIZE],
) where
    S: PrimitiveSet + ?Sized,
    C: Counter,
    V: LeafVisitor,
{
    let nodes = &tree.nodes[..];
    let mut top = 0usize;
    let mut node_index = 0u32;
    loop {
        let node = nodes[node_index as usize];
        c.traversal_step();
        if !node.is_leaf() {
            let (k, split) = (node.axis(), node.split());
            let left = node_index + 1;
            let right = node.right_child();
            match frame.classify(k, split, &entry, &exit) {
                Step::Only(Side::Left) => node_index = left,
                Step::Only(Side::Right) => node_index = right,
                Step::Both => {
                    stack[top] = Frame {
                        node: right,
                        entry,
                        exit,
                    };
                    top += 1;
                    node_index = left;
                }
                Step::Cross {
                    near,
                    near_exit,
                    far_entry,
                } => {
                    let (near_node, far_node) = match near {
                        Side::Left => (left, right),
                        Side::Right => (right, left),
                    };
                    stack[top] = Frame {
                        node: far_node,
                        entry: frame.point_on_plane(far_entry, k, split),
                        exit,
                    };
                    top += 1;
                    exit = frame.point_on_plane(near_exit, k, split);
                    node_index = near_node;
                }
                Step::Nothing => return,
            }
            continue;
        }
        let indices = &tree.prim_indices[node.leaf_range()];
        if !indices.is_empty() && visitor.visit(prims, ray, indices, c) {
            return;
        }
        // Pop the next deferred cell that can still hold a better hit.
        loop {
            if top == 0 {
                return;
            }
            top -= 1;
            let f = stack[top];
            if visitor.wants(f.entry.t, frame) {
                node_index = f.node;
                entry = f.entry;
                exit = f.exit;
                break;
            }
        }
    }
}

/// The nearest hit of `ray` with `0 < t <= t_max` in `tree` ([`Query::nearest_counted`]).
///
/// [`Query::nearest_counted`]: super::Query::nearest_counted
pub(super) fn nearest<S: PrimitiveSet + ?Sized, C: Counter>(
    tree: &Tree,
    prims: &S,
    ray: &Ray,
    t_max: Real,
    c: &mut C,
) -> Option<Hit> {
    let mut v = Nearest {
        t_limit: t_max,
        best: None,
    };
    walk(tree, prims, ray, t_max, &mut v, c);
    v.best
}

/// A primitive other than `skip` hit by `ray` with `0 < t <= t_max` in `tree`, the first one
/// found ([`Query::occluder_counted`]).
///
/// [`Query::occluder_counted`]: super::Query::occluder_counted
pub(super) fn occluder<S: PrimitiveSet + ?Sized, C: Counter>(
    tree: &Tree,
    prims: &S,
    ray: &Ray,
    t_max: Real,
    skip: u32,
    c: &mut C,
) -> Option<u32> {
    let mut v = AnyHit {
        t_max,
        skip,
        hit: None,
    };
    walk(tree, prims, ray, t_max, &mut v, c);
    v.hit
}
