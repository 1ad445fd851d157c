//! Packets of [`LANES`] rays through a BSP or kd-tree, four lanes at a time.
//!
//! Coherent rays (a 2x2 block of primary rays, or their shadow rays toward one light) cross
//! mostly the same cells. A packet fetches each node once and decides for all its lanes
//! together, as in Wald, Slusallek, Benthin and Wagner, "Interactive Rendering with Coherent
//! Ray Tracing" (Eurographics 2001), so the node loads and the hard-to-predict branches of the
//! walk are paid once per packet; the lanes' arithmetic runs four at once in
//! [`Lanes`](super::geo::Lanes) (SSE in f32 on x86-64).
//!
//! # The walk, and why it is exact
//! The single-ray walk ([`super::traverse`], TA_rec^B) carries each cell's entry and exit
//! points. A packet follows each lane by its distances `[t_entry, t_exit]` alone (the recursive
//! walk that TA_rec^B refines, TA_rec^A in Havran's thesis), with the same tolerances: a third
//! of the stack traffic and no points to compute at a crossing (see [`SpanFrame`]).
//!
//! The answers do not depend on which cells a lane visits beyond those its segment reaches, nor
//! on their order, so they are the single ray's, which are brute force's:
//! - **Any hit.** Whether a ray is occluded depends only on reaching one leaf that holds a
//!   primitive the ray hits (with `t <= t_max`), and the walk reaches every cell the segment
//!   does, within the tolerances.
//! - **Nearest hit.** A leaf's hit is only a candidate; a deferred cell is skipped only when it
//!   begins (by a distance rounded down) beyond the candidate's distance plus the single-ray
//!   walk's margin, and candidates are compared by `(t, primitive)`. The cell that holds brute
//!   force's hit is therefore never skipped, whatever the order (the packet enters first the
//!   child nearer for most of its lanes).

use super::geo::{Hit, Lanes, RayPacket, Real};
use super::traverse::{REL_TOL, STACK_SIZE};
use super::tree::Tree;
use super::{LaneCounter, PrimitiveSet};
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

/// Per-lane constants of the walk (each lane's `RayFrame`, four lanes at a time).
struct PacketFrame {
    origin: [Lanes; 3],
    inv_dir: [Lanes; 3],
    tau: Lanes,
    tau_t: Lanes,
}

impl PacketFrame {
    /// `RayFrame::new` for every lane.
    #[inline(always)]
    fn new(tree: &Tree, packet: &RayPacket) -> Self {
        let inv_dir = packet.inv_dir;
        // `Vec3::max_element` of the absolute values: `x.max(y.max(z))`.
        let abs_max = |v: &[Lanes; 3]| v[0].abs().max(v[1].abs().max(v[2].abs()));
        let tau = Lanes::splat(REL_TOL) * (abs_max(&packet.origin) + Lanes::splat(tree.scale));
        // `RayFrame`'s `tau * min |1/d|` (glam's `min_element`: `x.min(y.min(z))`).
        let abs_min = |v: &[Lanes; 3]| v[0].abs().min(v[1].abs().min(v[2].abs()));
        PacketFrame {
            origin: packet.origin,
            inv_dir,
            tau,
            tau_t: tau * abs_min(&inv_dir),
        }
    }

    /// `RayFrame::root_interval` for the lanes of `active`, as distances: the lanes that meet
    /// the tree's padded box, and where they enter and leave it.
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
}

/// What a leaf does with the packet's lanes.
trait PacketVisitor {
    /// Visits the leaf's primitives for the lanes of `mask`, counting each lane's tests in
    /// `c`; returns the lanes that are done.
    fn visit<S: PrimitiveSet + ?Sized, C: LaneCounter>(
        &mut self,
        prims: &S,
        packet: &RayPacket,
        indices: &[u32],
        mask: LaneMask,
        c: &mut C,
    ) -> LaneMask;

    /// The lanes of `mask` for which a cell entered at `t_entry` may still matter.
    fn wants(&self, t_entry: Lanes, sf: &SpanFrame, mask: LaneMask) -> LaneMask;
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
    fn visit<S: PrimitiveSet + ?Sized, C: LaneCounter>(
        &mut self,
        prims: &S,
        packet: &RayPacket,
        indices: &[u32],
        mask: LaneMask,
        c: &mut C,
    ) -> LaneMask {
        for &i in indices {
            c.intersection_tests(mask);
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
    fn wants(&self, t_entry: Lanes, sf: &SpanFrame, mask: LaneMask) -> LaneMask {
        // `t_entry <= b.t + RayFrame::margin(b.t)` for lanes with a candidate `b`.
        let t = self.t_limit;
        let limit = t + (Lanes::splat(REL_TOL) * t.abs() + sf.tau_t);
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
    fn visit<S: PrimitiveSet + ?Sized, C: LaneCounter>(
        &mut self,
        prims: &S,
        packet: &RayPacket,
        indices: &[u32],
        mask: LaneMask,
        c: &mut C,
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
            c.intersection_tests(lanes);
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
    fn wants(&self, _t_entry: Lanes, _sf: &SpanFrame, mask: LaneMask) -> LaneMask {
        mask
    }
}

/// The per-lane constants of the walk over distances (see the module's doc).
///
/// # Tolerances (the single-ray walk's)
/// A lane moving forward on axis `k` (`1/d_k >= 0`) stays in the left child while its
/// coordinate is at most `s + tau`, so up to `t = (s + tau - o_k) / d_k`, and is in the right
/// child from `t = (s - tau - o_k) / d_k` on (a lane moving backward, the other way round).
/// These are the single-ray walk's coordinate tolerance `tau`, on both sides, and each distance is
/// widened by `REL_TOL` relative for the rounding of the product. A ray parallel to the plane
/// (`1/d_k` infinite) gets `+-inf`, so it stays on its side unless it lies within `tau` of the
/// plane, where it visits both children whole, as Havran's rule for rays in the plane; a NaN
/// (an origin exactly at `s -+ tau`) visits.
struct SpanFrame {
    /// `1/d_k` scaled up and down by `REL_TOL`: a distance `x / d_k` widened either way is the
    /// larger (the smaller) of `x` times the two.
    inv_up: [Lanes; 3],
    inv_down: [Lanes; 3],
    /// `RayFrame`'s `tau_t`, for the margin beyond a candidate.
    tau_t: Lanes,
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
    #[inline(always)]
    fn new(pf: &PacketFrame, active: LaneMask) -> Self {
        let zero = Lanes::splat(0.0);
        let forward_lanes = pf.inv_dir.map(|inv| inv.ge(zero));
        let signed_tau = forward_lanes.map(|f| Lanes::select(f, pf.tau, zero - pf.tau));
        let (up, down) = (Lanes::splat(1.0 + REL_TOL), Lanes::splat(1.0 - REL_TOL));
        SpanFrame {
            inv_up: pf.inv_dir.map(|inv| inv * up),
            inv_down: pf.inv_dir.map(|inv| inv * down),
            tau_t: pf.tau_t,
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

/// The walk over distances ([`SpanFrame`]) for the lanes of `active`, calling `visitor` on
/// the leaves.
fn span_walk<S: PrimitiveSet + ?Sized, V: PacketVisitor, C: LaneCounter>(
    tree: &Tree,
    prims: &S,
    packet: &RayPacket,
    t_max: &[Real; LANES],
    active: LaneMask,
    visitor: &mut V,
    c: &mut C,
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
        Ok(mut stack) => span_walk_from(tree, prims, packet, &sf, start, visitor, c, &mut stack),
        Err(_) => {
            let mut stack = [EMPTY_SPAN; STACK_SIZE];
            span_walk_from(tree, prims, packet, &sf, start, visitor, c, &mut stack)
        }
    });
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn span_walk_from<S: PrimitiveSet + ?Sized, V: PacketVisitor, C: LaneCounter>(
    tree: &Tree,
    prims: &S,
    packet: &RayPacket,
    sf: &SpanFrame,
    start: SpanEntry,
    visitor: &mut V,
    c: &mut C,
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
        c.traversal_steps(mask);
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
                    let to_left = (
                        left,
                        (near & f) | (far & !f),
                        Lanes::select(f, entry, far_entry),
                        Lanes::select(f, near_exit, exit),
                    );
                    let to_right = (
                        right,
                        (far & f) | (near & !f),
                        Lanes::select(f, far_entry, entry),
                        Lanes::select(f, exit, near_exit),
                    );
                    // The child nearer for most lanes first.
                    if 2 * lane_count(mask & f) >= lane_count(mask) {
                        (to_left, to_right)
                    } else {
                        (to_right, to_left)
                    }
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
                done |= visitor.visit(prims, packet, indices, mask, c);
            }
        }
        loop {
            if top == 0 {
                return;
            }
            top -= 1;
            let f = &stack[top];
            let m = visitor.wants(f.entry, sf, f.mask & !done);
            if m != 0 {
                (node_index, mask, entry, exit) = (f.node, m, f.entry, f.exit);
                break;
            }
        }
    }
}

/// The nearest hit of each lane of `active` of `packet` in `tree` (other lanes get `None`)
/// ([`Query::nearest_packet`]); `active` must be a subset of the packet's own lanes.
///
/// [`Query::nearest_packet`]: super::Query::nearest_packet
pub(super) fn nearest_packet<S: PrimitiveSet + ?Sized, C: LaneCounter>(
    tree: &Tree,
    prims: &S,
    packet: &RayPacket,
    t_max: &[Real; LANES],
    active: LaneMask,
    c: &mut C,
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
    span_walk(tree, prims, packet, t_max, active, &mut v, c);
    v.hits()
}

/// An occluder of each lane of `active` of `packet` in `tree` (other lanes get `None`), lane
/// `l` skipping `skip[l]` ([`Query::occluder_packet`]); `active` must be a subset of the
/// packet's own lanes. Whether a lane is occluded is the single ray's answer; which occluder
/// is named may differ.
///
/// [`Query::occluder_packet`]: super::Query::occluder_packet
pub(super) fn occluder_packet<S: PrimitiveSet + ?Sized, C: LaneCounter>(
    tree: &Tree,
    prims: &S,
    packet: &RayPacket,
    t_max: &[Real; LANES],
    active: LaneMask,
    skip: &[u32; LANES],
    c: &mut C,
) -> [Option<u32>; LANES] {
    debug_assert_eq!(active & !packet.active & ALL_LANES, 0);
    let skipped = || skip.iter().filter(|&&s| s != crate::SKIP_NONE);
    let mut v = AnyHit {
        t_max: Lanes::from_array(*t_max),
        skip: *skip,
        skip_bits: skipped().fold(0, |bits, &s| bits | 1 << (s % 64)),
        hit: [None; LANES],
    };
    span_walk(tree, prims, packet, t_max, active, &mut v, c);
    v.hit
}
