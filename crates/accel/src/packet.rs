//! Packets of [`LANES`] rays through a BSP or kd-tree: TA_rec^B (see [`super::traverse`]) for
//! several rays at once, each lane with exactly the arithmetic of the single-ray walk.
//!
//! Coherent rays (a 2x2 block of primary rays, or their shadow rays toward one light) cross
//! mostly the same cells. A packet fetches each node once and decides for all its lanes
//! together, as in Wald, Slusallek, Benthin and Wagner, "Interactive Rendering with Coherent
//! Ray Tracing" (Eurographics 2001), so the node loads and the hard-to-predict branches of the
//! walk are paid once per packet; the lanes' arithmetic runs four at once in
//! [`Lanes`](super::geo::Lanes) (SSE in f32 on x86-64).
//!
//! # Exactness
//! A lane is active in a cell exactly when the single-ray walk of its ray reaches that cell:
//! its entry and exit points come from the same operations (`RayFrame::classify`'s, and
//! `point_on_plane`) along the same path from the root. Only the order of the cells can differ
//! (the packet enters first the child that is nearer for most of its lanes), and with it the
//! candidate a lane holds when a deferred cell is popped. A cell is skipped only when it begins
//! beyond the candidate's distance plus the margin, which is sound whatever the order, and
//! candidates are compared by `(t, primitive)`: each lane returns the single-ray answer, which
//! is brute force's.
//!
//! The any-hit walk of shadow rays needs less: whether a lane is occluded depends neither on the
//! order of the cells nor on the cell a hit is found in, only on reaching one. It follows each
//! lane by its distances alone, with the same tolerances (see [`SpanFrame`]).

use super::geo::{Hit, Lanes, Ray, RayPacket, Real};
use super::traverse::{REL_TOL, STACK_SIZE};
use super::tree::Tree;
use super::PrimitiveSet;
use std::cell::RefCell;

/// Rays per packet.
pub const LANES: usize = 4;

/// A set of lanes, bit `l` for lane `l`.
pub type LaneMask = geometry::lanes::Mask4;

/// All lanes.
pub const ALL_LANES: LaneMask = (1 << LANES) - 1;

/// The number of lanes in `mask`, by table: `count_ones` is a dozen instructions on x86-64
/// without POPCNT, which the baseline target lacks.
#[inline(always)]
fn lane_count(mask: LaneMask) -> u8 {
    const COUNTS: [u8; 16] = [0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4];
    COUNTS[(mask & ALL_LANES) as usize]
}

/// Per-lane points of the rays: `t` and the coordinates `p[axis]`, four lanes each.
#[derive(Clone, Copy, Debug)]
struct Points {
    t: Lanes,
    p: [Lanes; 3],
}

/// A deferred cell: the node, the lanes that enter it and their entry and exit points.
#[derive(Clone, Copy, Debug)]
struct Frame {
    node: u32,
    mask: LaneMask,
    entry: Points,
    exit: Points,
}

const fn empty_frame() -> Frame {
    let zero = Points {
        t: Lanes::ZERO,
        p: [Lanes::ZERO; 3],
    };
    Frame {
        node: 0,
        mask: 0,
        entry: zero,
        exit: zero,
    }
}

/// Per-lane constants of the walk (each lane's `RayFrame`, four lanes at a time).
struct PacketFrame {
    origin: [Lanes; 3],
    dir: [Lanes; 3],
    inv_dir: [Lanes; 3],
    tau: Lanes,
    tau_t: Lanes,
}

impl PacketFrame {
    /// `RayFrame::new` for every lane.
    fn new(tree: &Tree, packet: &RayPacket) -> Self {
        let inv_dir = packet.inv_dir;
        // `Vec3::max_element` of the absolute values: `x.max(y.max(z))`.
        let abs_max = |v: &[Lanes; 3]| v[0].abs().max(v[1].abs().max(v[2].abs()));
        let tau = Lanes::splat(REL_TOL) * (abs_max(&packet.origin) + Lanes::splat(tree.scale));
        // `RayFrame`'s `tau * min |1/d|` (glam's `min_element`: `x.min(y.min(z))`).
        let abs_min = |v: &[Lanes; 3]| v[0].abs().min(v[1].abs().min(v[2].abs()));
        PacketFrame {
            origin: packet.origin,
            dir: packet.dir,
            inv_dir,
            tau,
            tau_t: tau * abs_min(&inv_dir),
        }
    }

    /// `RayFrame::root_interval` for the lanes of `active`: the lanes that meet the tree's
    /// padded box, and their entry and exit points.
    fn root_interval(
        &self,
        tree: &Tree,
        t_max: &[Real; LANES],
        active: LaneMask,
    ) -> (LaneMask, Points, Points) {
        let (mask, t0, t1) = self.root_span(tree, t_max, active);
        let from_origin = t0.eq(Lanes::splat(0.0));
        let entry = self.points_at(t0);
        let entry = Points {
            t: t0,
            p: [0, 1, 2].map(|a| Lanes::select(from_origin, self.origin[a], entry.p[a])),
        };
        (mask, entry, self.points_at(t1))
    }

    /// The distances of [`PacketFrame::root_interval`]: the lanes that meet the tree's padded
    /// box, and where they enter and leave it.
    #[inline(always)]
    fn root_span(
        &self,
        tree: &Tree,
        t_max: &[Real; LANES],
        active: LaneMask,
    ) -> (LaneMask, Lanes, Lanes) {
        let zero = Lanes::splat(0.0);
        let t_max = Lanes::from_array(*t_max);
        let limit = t_max + (Lanes::splat(REL_TOL) * t_max.abs() + self.tau_t);
        let (lo, hi) = (tree.bounds.min.to_array(), tree.bounds.max.to_array());
        // `Aabb::intersect_ray` over `[0, limit]`, NaN slab bounds included.
        let (mut t0, mut t1) = (zero, limit);
        let mut dead: LaneMask = 0;
        for k in 0..3 {
            let inv = self.inv_dir[k];
            let a = (Lanes::splat(lo[k]) - self.tau - self.origin[k]) * inv;
            let b = (Lanes::splat(hi[k]) + self.tau - self.origin[k]) * inv;
            dead |= !a.eq(a) & !b.eq(b);
            let forward = inv.ge(zero);
            let (near, far) = (Lanes::select(forward, a, b), Lanes::select(forward, b, a));
            t0 = Lanes::select(t0.lt(near), near, t0);
            t1 = Lanes::select(far.lt(t1), far, t1);
        }
        let mask = if tree.nodes.is_empty() || tree.bounds.is_empty() {
            0
        } else {
            active & ALL_LANES & !dead & t0.le(t1)
        };
        (mask, t0, t1)
    }

    /// Each lane's point at `t` (`RayFrame::point`).
    #[inline(always)]
    fn points_at(&self, t: Lanes) -> Points {
        Points {
            t,
            p: [0, 1, 2].map(|a| self.origin[a] + self.dir[a] * t),
        }
    }

    /// Each lane's point at `t` on the plane `axis k = split` (`RayFrame::point_on_plane`).
    #[inline(always)]
    fn points_on_plane(&self, t: Lanes, k: usize, split: Real) -> Points {
        let mut q = self.points_at(t);
        q.p[k] = Lanes::splat(split);
        q
    }
}

/// Which lanes enter which child at an inner node (`RayFrame::classify`'s first part). The
/// masks only crossing needs are computed when the packet crosses, off the path of the steps
/// that stay on one side.
struct Sides {
    left: LaneMask,
    right: LaneMask,
    /// Each lane's entry and exit coordinates on the split axis, and the split.
    a: Lanes,
    b: Lanes,
    s: Lanes,
}

impl Sides {
    /// Lanes whose whole segment lies within `tau` of the plane (they enter both children
    /// with their interval unchanged).
    #[inline(always)]
    fn in_plane(&self, pf: &PacketFrame) -> LaneMask {
        (self.a - self.s).abs().le(pf.tau) & (self.b - self.s).abs().le(pf.tau)
    }

    /// Lanes whose segment runs from left to right (entry coordinate below the exit's).
    #[inline(always)]
    fn to_right(&self) -> LaneMask {
        self.a.lt(self.b)
    }
}

#[inline(always)]
fn sides(
    pf: &PacketFrame,
    k: usize,
    split: Real,
    mask: LaneMask,
    entry: &Points,
    exit: &Points,
) -> Sides {
    let (a, b) = (entry.p[k], exit.p[k]);
    let s = Lanes::splat(split);
    let (hi, lo) = (s + pf.tau, s - pf.tau);
    Sides {
        left: mask & (a.le(hi) | b.le(hi)),
        right: mask & (a.ge(lo) | b.ge(lo)),
        a,
        b,
        s,
    }
}

/// The intervals of the crossing lanes in the two children, `RayFrame::classify`'s `Cross`
/// case for every lane (other lanes of `mask` keep `entry` and `exit`; lanes outside it are
/// never read): `(left entry, left exit, right entry, right exit)`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn crossings(
    pf: &PacketFrame,
    k: usize,
    split: Real,
    mask: LaneMask,
    cross_to_right: LaneMask,
    cross_to_left: LaneMask,
    entry: &Points,
    exit: &Points,
) -> [Points; 4] {
    let inv = pf.inv_dir[k];
    let t = (Lanes::splat(split) - pf.origin[k]) * inv;
    let err = Lanes::splat(REL_TOL) * t.abs() + pf.tau * inv.abs();
    let near_points = pf.points_on_plane((t + err).min(exit.t), k, split);
    let far_points = pf.points_on_plane((t - err).max(entry.t), k, split);
    // A coherent packet mostly crosses as one: every lane of `mask` the same way, and then no
    // lane keeps its old point.
    if cross_to_right == mask {
        return [*entry, near_points, far_points, *exit];
    }
    if cross_to_left == mask {
        return [far_points, *exit, *entry, near_points];
    }
    let pick = |m: LaneMask, yes: &Points, no: &Points| Points {
        t: Lanes::select(m, yes.t, no.t),
        p: [0, 1, 2].map(|q| Lanes::select(m, yes.p[q], no.p[q])),
    };
    [
        pick(cross_to_left, &far_points, entry),
        pick(cross_to_right, &near_points, exit),
        pick(cross_to_right, &far_points, entry),
        pick(cross_to_left, &near_points, exit),
    ]
}

/// What a leaf does with the packet's lanes.
trait PacketVisitor {
    /// Visits the leaf's primitives for the lanes of `mask`; returns the lanes that are done.
    fn visit<S: PrimitiveSet + ?Sized>(
        &mut self,
        prims: &S,
        packet: &RayPacket,
        indices: &[u32],
        mask: LaneMask,
    ) -> LaneMask;

    /// The lanes of `mask` for which a cell entered at `t_entry` may still matter.
    fn wants(&self, t_entry: Lanes, pf: &PacketFrame, mask: LaneMask) -> LaneMask;
}

/// The nearest hit per lane so far, four lanes at once.
struct Nearest {
    /// Lanes that have a candidate.
    found: LaneMask,
    /// `t_max` until a lane has a candidate, then the candidate's `t`.
    t_limit: Lanes,
    prim: [u32; LANES],
    u: Lanes,
    v: Lanes,
}

impl Nearest {
    fn hits(&self) -> [Option<Hit>; LANES] {
        let (t, u, v) = (
            self.t_limit.to_array(),
            self.u.to_array(),
            self.v.to_array(),
        );
        std::array::from_fn(|l| {
            (self.found >> l & 1 != 0).then(|| Hit {
                t: t[l],
                prim: self.prim[l],
                u: u[l],
                v: v[l],
            })
        })
    }
}

impl PacketVisitor for Nearest {
    #[inline(always)]
    fn visit<S: PrimitiveSet + ?Sized>(
        &mut self,
        prims: &S,
        packet: &RayPacket,
        indices: &[u32],
        mask: LaneMask,
    ) -> LaneMask {
        for &i in indices {
            let h = prims.intersect_packet(i, packet, self.t_limit, mask);
            if h.mask == 0 {
                continue;
            }
            // `Hit::is_before` per lane: nearer, or as near with a lower index; any hit
            // beats no candidate.
            let mut lower = 0;
            for (l, &p) in self.prim.iter().enumerate() {
                lower |= ((i < p) as LaneMask) << l;
            }
            let tie = h.t.eq(self.t_limit) & lower;
            let better = h.mask & (!self.found | h.t.lt(self.t_limit) | tie);
            if better == 0 {
                continue;
            }
            self.t_limit = Lanes::select(better, h.t, self.t_limit);
            self.u = Lanes::select(better, h.u, self.u);
            self.v = Lanes::select(better, h.v, self.v);
            for (l, p) in self.prim.iter_mut().enumerate() {
                if better >> l & 1 != 0 {
                    *p = i;
                }
            }
            self.found |= better;
        }
        0
    }

    #[inline(always)]
    fn wants(&self, t_entry: Lanes, pf: &PacketFrame, mask: LaneMask) -> LaneMask {
        // `t_entry <= b.t + RayFrame::margin(b.t)` for lanes with a candidate `b`.
        let t = self.t_limit;
        let limit = t + (Lanes::splat(REL_TOL) * t.abs() + pf.tau_t);
        mask & (!self.found | t_entry.le(limit))
    }
}

struct AnyHit {
    t_max: Lanes,
    /// Per lane, a primitive not to test (`SKIP_NONE`: none).
    skip: [u32; LANES],
    /// Bit `s % 64` set for each skipped primitive `s`: a clear bit rules a primitive out in
    /// one test (the lanes' skipped primitives are often far apart in index, so a range would
    /// not).
    skip_bits: u64,
    hit: [Option<u32>; LANES],
}

impl PacketVisitor for AnyHit {
    #[inline(always)]
    fn visit<S: PrimitiveSet + ?Sized>(
        &mut self,
        prims: &S,
        packet: &RayPacket,
        indices: &[u32],
        mask: LaneMask,
    ) -> LaneMask {
        let mut open = mask;
        for &i in indices {
            let mut lanes = open;
            if self.skip_bits >> (i % 64) & 1 != 0 {
                for (l, &s) in self.skip.iter().enumerate() {
                    lanes &= !(((s == i) as LaneMask) << l);
                }
            }
            if lanes == 0 {
                continue;
            }
            let h = prims.intersect_packet(i, packet, self.t_max, lanes);
            if h.mask != 0 {
                for (l, hit) in self.hit.iter_mut().enumerate() {
                    if h.mask >> l & 1 != 0 {
                        *hit = Some(i);
                    }
                }
                open &= !h.mask;
                if open == 0 {
                    break;
                }
            }
        }
        mask & !open
    }

    #[inline(always)]
    fn wants(&self, _t_entry: Lanes, _pf: &PacketFrame, mask: LaneMask) -> LaneMask {
        mask
    }
}

thread_local! {
    /// This thread's packet stack, reused by every packet (as the single-ray walk's).
    static STACK: RefCell<[Frame; STACK_SIZE]> = const { RefCell::new([empty_frame(); STACK_SIZE]) };
}

/// TA_rec^B over `tree` for the lanes of `active`, calling `visitor` on the leaves.
fn walk<S, V>(
    tree: &Tree,
    prims: &S,
    packet: &RayPacket,
    t_max: &[Real; LANES],
    active: LaneMask,
    visitor: &mut V,
) where
    S: PrimitiveSet + ?Sized,
    V: PacketVisitor,
{
    let pf = PacketFrame::new(tree, packet);
    let (mask, entry, exit) = pf.root_interval(tree, t_max, active);
    if mask == 0 {
        return;
    }
    // The permutation shared by the lanes that remain.
    let narrowed;
    let packet = if mask == packet.active & ALL_LANES {
        packet
    } else {
        narrowed = packet.narrowed(mask);
        &narrowed
    };
    let start = Frame {
        node: 0,
        mask,
        entry,
        exit,
    };
    STACK.with(|cell| match cell.try_borrow_mut() {
        Ok(mut stack) => walk_from(tree, prims, packet, &pf, start, visitor, &mut stack),
        Err(_) => {
            let mut stack = [empty_frame(); STACK_SIZE];
            walk_from(tree, prims, packet, &pf, start, visitor, &mut stack)
        }
    });
}

#[inline(always)]
fn walk_from<S, V>(
    tree: &Tree,
    prims: &S,
    packet: &RayPacket,
    pf: &PacketFrame,
    start: Frame,
    visitor: &mut V,
    stack: &mut [Frame; STACK_SIZE],
) where
    S: PrimitiveSet + ?Sized,
    V: PacketVisitor,
{
    let nodes = &tree.nodes[..];
    let Frame {
        node: mut node_index,
        mut mask,
        mut entry,
        mut exit,
    } = start;
    let mut done: LaneMask = 0;
    let mut top = 0usize;
    loop {
        let node = nodes[node_index as usize];
        if !node.is_leaf() {
            let (k, split) = (node.axis(), node.split());
            let s = sides(pf, k, split, mask, &entry, &exit);
            let (left, right) = (node_index + 1, node.right_child());
            match (s.left != 0, s.right != 0) {
                // All lanes on one side: their intervals do not change.
                (true, false) => (node_index, mask) = (left, s.left),
                (false, true) => (node_index, mask) = (right, s.right),
                (true, true) => {
                    let cross = s.left & s.right & !s.in_plane(pf);
                    let to_right = s.to_right();
                    let (cross_to_right, cross_to_left) = (cross & to_right, cross & !to_right);
                    // The child nearer for most crossing lanes first.
                    let right_first = lane_count(cross_to_left) > lane_count(cross_to_right);
                    let (near, far) = if right_first {
                        ((right, s.right), (left, s.left))
                    } else {
                        ((left, s.left), (right, s.right))
                    };
                    if cross == 0 {
                        stack[top] = Frame {
                            node: far.0,
                            mask: far.1,
                            entry,
                            exit,
                        };
                    } else {
                        let [le, lx, re, rx] = crossings(
                            pf,
                            k,
                            split,
                            mask,
                            cross_to_right,
                            cross_to_left,
                            &entry,
                            &exit,
                        );
                        let ((ne, nx), (fe, fx)) = if right_first {
                            ((re, rx), (le, lx))
                        } else {
                            ((le, lx), (re, rx))
                        };
                        stack[top] = Frame {
                            node: far.0,
                            mask: far.1,
                            entry: fe,
                            exit: fx,
                        };
                        (entry, exit) = (ne, nx);
                    }
                    top += 1;
                    (node_index, mask) = near;
                }
                // Only NaN coordinates get here; such rays meet nothing.
                (false, false) => mask = 0,
            }
            if mask != 0 {
                continue;
            }
        } else {
            let indices = &tree.prim_indices[node.leaf_range()];
            if !indices.is_empty() {
                done |= visitor.visit(prims, packet, indices, mask);
            }
        }
        // Pop the next deferred cell that some lane still needs.
        loop {
            if top == 0 {
                return;
            }
            top -= 1;
            let f = &stack[top];
            let m = visitor.wants(f.entry.t, pf, f.mask & !done);
            if m != 0 {
                (node_index, mask, entry, exit) = (f.node, m, f.entry, f.exit);
                break;
            }
        }
    }
}

/// The any-hit walk over distances alone, for shadow rays.
///
/// Whether a ray is occluded does not depend on the order of the cells nor on which cell a hit
/// is found in: any visited leaf that holds a primitive the ray hits (with `t <= t_max`) gives
/// brute force's answer. So the walk need only visit every cell that the ray's segment reaches,
/// within the tolerances below, and it can follow each lane by its distances `[t_entry,
/// t_exit]` instead of carrying entry and exit points: the recursive walk over distances that
/// TA_rec^B refines (TA_rec^A in Havran's thesis), with a third of the stack traffic and no
/// points to compute at a crossing.
///
/// # Tolerances (the same as the point walk's)
/// A lane moving forward on axis `k` (`1/d_k >= 0`) stays in the left child while its
/// coordinate is at most `s + tau`, so up to `t = (s + tau - o_k) / d_k`, and is in the right
/// child from `t = (s - tau - o_k) / d_k` on (a lane moving backward, the other way round).
/// These are the point walk's coordinate tolerance `tau`, on both sides, and each distance is
/// widened by `REL_TOL` relative for the rounding of the product. A ray parallel to the plane
/// (`1/d_k` infinite) gets `+-inf`, so it stays on its side unless it lies within `tau` of the
/// plane, where it visits both children whole, as Havran's rule for rays in the plane; a NaN
/// (an origin exactly at `s -+ tau`) visits.
struct SpanFrame {
    /// `1/d_k` scaled up and down by `REL_TOL`: a distance `x / d_k` widened either way is the
    /// larger (the smaller) of `x` times the two.
    inv_up: [Lanes; 3],
    inv_down: [Lanes; 3],
    /// `o_k - tau` for forward lanes, `o_k + tau` for backward ones: `(s - near_origin) / d_k` is
    /// where a lane leaves the near child.
    near_origin: [Lanes; 3],
    /// `o_k + tau` forward, `o_k - tau` backward: where a lane enters the far child.
    far_origin: [Lanes; 3],
    /// Per axis, the lanes moving forward.
    forward: [LaneMask; 3],
    /// Per axis, whether every lane moves the same way (`Some(forward)`).
    uniform: [Option<bool>; 3],
}

impl SpanFrame {
    fn new(pf: &PacketFrame, active: LaneMask) -> Self {
        let zero = Lanes::splat(0.0);
        let forward_lanes = pf.inv_dir.map(|inv| inv.ge(zero));
        let signed_tau = forward_lanes.map(|f| Lanes::select(f, pf.tau, zero - pf.tau));
        let (up, down) = (Lanes::splat(1.0 + REL_TOL), Lanes::splat(1.0 - REL_TOL));
        SpanFrame {
            inv_up: pf.inv_dir.map(|inv| inv * up),
            inv_down: pf.inv_dir.map(|inv| inv * down),
            near_origin: [0, 1, 2].map(|k| pf.origin[k] - signed_tau[k]),
            far_origin: [0, 1, 2].map(|k| pf.origin[k] + signed_tau[k]),
            forward: forward_lanes,
            uniform: forward_lanes.map(|f| match f & active {
                m if m == active => Some(true),
                0 => Some(false),
                _ => None,
            }),
        }
    }

    /// Per lane, where the lanes leave the near child and enter the far one of a node on axis
    /// `k` at `split`: `(split - near_origin) / d_k` widened up, `(split - far_origin) / d_k`
    /// widened down. Infinite for rays parallel to the plane; NaN (which visits) where the
    /// shifted origin lies in it.
    #[inline(always)]
    fn bounds(&self, k: usize, split: Lanes) -> (Lanes, Lanes) {
        let (up, down) = (self.inv_up[k], self.inv_down[k]);
        let x = split - self.near_origin[k];
        let y = split - self.far_origin[k];
        (
            (x * up).max_or_second(x * down),
            (y * up).min_or_second(y * down),
        )
    }
}

/// A deferred cell of the span walk.
#[derive(Clone, Copy, Debug)]
struct SpanEntry {
    node: u32,
    mask: LaneMask,
    entry: Lanes,
    exit: Lanes,
}

const EMPTY_SPAN: SpanEntry = SpanEntry {
    node: 0,
    mask: 0,
    entry: Lanes::ZERO,
    exit: Lanes::ZERO,
};

thread_local! {
    /// This thread's span-walk stack.
    static SPAN_STACK: RefCell<[SpanEntry; STACK_SIZE]> = const { RefCell::new([EMPTY_SPAN; STACK_SIZE]) };
}

/// The any-hit walk ([`SpanFrame`]) for the lanes of `active`.
fn any_hit_walk<S: PrimitiveSet + ?Sized>(
    tree: &Tree,
    prims: &S,
    packet: &RayPacket,
    t_max: &[Real; LANES],
    active: LaneMask,
    visitor: &mut AnyHit,
) {
    let pf = PacketFrame::new(tree, packet);
    let (mask, entry, exit) = pf.root_span(tree, t_max, active);
    if mask == 0 {
        return;
    }
    let narrowed;
    let packet = if mask == packet.active & ALL_LANES {
        packet
    } else {
        narrowed = packet.narrowed(mask);
        &narrowed
    };
    let sf = SpanFrame::new(&pf, mask);
    let start = SpanEntry {
        node: 0,
        mask,
        entry,
        exit,
    };
    SPAN_STACK.with(|cell| match cell.try_borrow_mut() {
        Ok(mut stack) => any_hit_from(tree, prims, packet, &sf, start, visitor, &mut stack),
        Err(_) => {
            let mut stack = [EMPTY_SPAN; STACK_SIZE];
            any_hit_from(tree, prims, packet, &sf, start, visitor, &mut stack)
        }
    });
}

#[inline(always)]
fn any_hit_from<S: PrimitiveSet + ?Sized>(
    tree: &Tree,
    prims: &S,
    packet: &RayPacket,
    sf: &SpanFrame,
    start: SpanEntry,
    visitor: &mut AnyHit,
    stack: &mut [SpanEntry; STACK_SIZE],
) {
    let nodes = &tree.nodes[..];
    let SpanEntry {
        node: mut node_index,
        mut mask,
        mut entry,
        mut exit,
    } = start;
    let mut done: LaneMask = 0;
    let mut top = 0usize;
    loop {
        let node = nodes[node_index as usize];
        if !node.is_leaf() {
            let (k, split) = (node.axis(), Lanes::splat(node.split()));
            let (near_end, far_start) = sf.bounds(k, split);
            // `!(x < y)`: a NaN bound visits, and then leaves the interval as it is.
            let near = mask & !near_end.lt(entry);
            let far = mask & !exit.lt(far_start);
            let near_exit = near_end.min_or_second(exit);
            let far_entry = far_start.max_or_second(entry);
            let (left, right) = (node_index + 1, node.right_child());
            let (first, second) = match sf.uniform[k] {
                Some(true) => (
                    (left, near, entry, near_exit),
                    (right, far, far_entry, exit),
                ),
                Some(false) => (
                    (right, near, entry, near_exit),
                    (left, far, far_entry, exit),
                ),
                None => {
                    let f = sf.forward[k];
                    (
                        (
                            left,
                            (near & f) | (far & !f),
                            Lanes::select(f, entry, far_entry),
                            Lanes::select(f, near_exit, exit),
                        ),
                        (
                            right,
                            (far & f) | (near & !f),
                            Lanes::select(f, far_entry, entry),
                            Lanes::select(f, exit, near_exit),
                        ),
                    )
                }
            };
            match (first.1 != 0, second.1 != 0) {
                (true, second_too) => {
                    if second_too {
                        stack[top] = SpanEntry {
                            node: second.0,
                            mask: second.1,
                            entry: second.2,
                            exit: second.3,
                        };
                        top += 1;
                    }
                    (node_index, mask, entry, exit) = first;
                    continue;
                }
                (false, true) => {
                    (node_index, mask, entry, exit) = second;
                    continue;
                }
                // Only NaN coordinates get here; such rays meet nothing.
                (false, false) => {}
            }
        } else {
            let indices = &tree.prim_indices[node.leaf_range()];
            if !indices.is_empty() {
                done |= visitor.visit(prims, packet, indices, mask);
            }
        }
        loop {
            if top == 0 {
                return;
            }
            top -= 1;
            let f = &stack[top];
            let m = f.mask & !done;
            if m != 0 {
                (node_index, mask, entry, exit) = (f.node, m, f.entry, f.exit);
                break;
            }
        }
    }
}

impl Tree {
    /// [`Tree::nearest`] for each lane of `active` (other lanes get `None`): `rays[l]` up to
    /// `t_max[l]`, each answer the single ray's.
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

    /// [`Tree::nearest_packet`] for a packet made from lanes ([`RayPacket::from_lanes`]);
    /// `active` must be a subset of the packet's own lanes.
    pub fn nearest_of_packet<S: PrimitiveSet + ?Sized>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
    ) -> [Option<Hit>; LANES] {
        debug_assert_eq!(active & !packet.active & ALL_LANES, 0);
        let zero = Lanes::splat(0.0);
        let mut v = Nearest {
            found: 0,
            t_limit: Lanes::from_array(*t_max),
            prim: [0; LANES],
            u: zero,
            v: zero,
        };
        walk(self, prims, packet, t_max, active, &mut v);
        v.hits()
    }

    /// [`Tree::occluder`] for each lane of `active` (other lanes get `None`), lane `l`
    /// skipping `skip[l]`. Whether a lane is occluded is the single ray's answer; which
    /// occluder is named may differ.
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

    /// [`Tree::occluder_packet`] for a packet made from lanes ([`RayPacket::from_lanes`]);
    /// `active` must be a subset of the packet's own lanes.
    pub fn occluder_of_packet<S: PrimitiveSet + ?Sized>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
        skip: &[u32; LANES],
    ) -> [Option<u32>; LANES] {
        debug_assert_eq!(active & !packet.active & ALL_LANES, 0);
        let skipped = || skip.iter().filter(|&&s| s != crate::SKIP_NONE);
        let mut v = AnyHit {
            t_max: Lanes::from_array(*t_max),
            skip: *skip,
            skip_bits: skipped().fold(0, |bits, &s| bits | 1 << (s % 64)),
            hit: [None; LANES],
        };
        any_hit_walk(self, prims, packet, t_max, active, &mut v);
        v.hit
    }
}
