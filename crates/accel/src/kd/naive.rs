//! The reference builder of the tests: at every node, every candidate plane is counted by
//! looking at every primitive (O(N^2) per node). It shares only the cost function and the rule
//! for which primitives are clipped again (straddlers only) with the real builder, so the
//! real builder must make exactly its tree.

use super::super::geo::{Aabb, Real};
use super::super::tree::{bounded_items, default_max_depth, Node, Subtree, MAX_TREE_DEPTH};
use super::super::{KdParams, PrimitiveSet};
use super::events::{event_pos, Side};
use super::{SahCost, SplitChoice};

/// The reference builder: at every node, every candidate plane is counted by looking at every
/// primitive (O(N^2) per node). It shares only the cost function and the rule for which
/// primitives are clipped again (straddlers only) with the real builder.
pub(super) fn naive_build<S: PrimitiveSet + ?Sized>(prims: &S, params: &KdParams) -> Subtree {
    let cost = SahCost::new(params).unwrap();
    let (items, bounds) = bounded_items(prims);
    let max_depth = params
        .max_depth
        .unwrap_or_else(|| default_max_depth(items.len()))
        .min(MAX_TREE_DEPTH);
    let mut out = Subtree::default();
    naive_node(prims, &cost, max_depth, items, bounds, 0, &mut out);
    out
}

fn naive_node<S: PrimitiveSet + ?Sized>(
    prims: &S,
    cost: &SahCost,
    max_depth: u32,
    items: Vec<(u32, Aabb)>,
    cell: Aabb,
    depth: u32,
    out: &mut Subtree,
) {
    let n = items.len();
    let mut best = None;
    if n > 0 && depth < max_depth && cell.surface_area() > 0.0 {
        for k in 0..3 {
            if !(cell.max[k] > cell.min[k]) {
                continue;
            }
            let mut candidates: Vec<Real> = items
                .iter()
                .flat_map(|(_, b)| [event_pos(b.min[k]), event_pos(b.max[k])])
                .collect();
            candidates.sort_by(|a, b| a.total_cmp(b));
            candidates.dedup();
            for x in candidates {
                let flat = |b: &Aabb| event_pos(b.min[k]) == event_pos(b.max[k]);
                let lo = |b: &Aabb| event_pos(b.min[k]);
                let hi = |b: &Aabb| event_pos(b.max[k]);
                let n_p = items.iter().filter(|(_, b)| flat(b) && lo(b) == x).count();
                // Left: everything that begins before the plane, flat or not.
                let n_l = items.iter().filter(|(_, b)| lo(b) < x).count();
                let n_r = items
                    .iter()
                    .filter(|(_, b)| if flat(b) { lo(b) > x } else { hi(b) > x })
                    .count();
                let l = cost.split(&cell, k, x, n_l + n_p, n_r);
                let r = cost.split(&cell, k, x, n_l, n_r + n_p);
                SplitChoice::offer(
                    &mut best,
                    SplitChoice {
                        cost: l,
                        axis: k,
                        pos: x,
                        planar_left: true,
                    },
                );
                SplitChoice::offer(
                    &mut best,
                    SplitChoice {
                        cost: r,
                        axis: k,
                        pos: x,
                        planar_left: false,
                    },
                );
            }
        }
    }
    let Some(split) = best.filter(|b| b.cost < cost.leaf(n)) else {
        out.push_leaf(items.into_iter().map(|(i, _)| i));
        return;
    };
    let (k, s) = (split.axis, split.pos);
    let (left_cell, right_cell) = cell.split_at(k, s);
    let (mut left, mut right) = (Vec::new(), Vec::new());
    for (i, b) in items {
        let (lo, hi) = (event_pos(b.min[k]), event_pos(b.max[k]));
        let side = if lo == hi {
            if lo < s || (lo == s && split.planar_left) {
                Side::Left
            } else {
                Side::Right
            }
        } else if hi <= s {
            Side::Left
        } else if lo >= s {
            Side::Right
        } else {
            Side::Both
        };
        match side {
            Side::Left => left.push((i, b)),
            Side::Right => right.push((i, b)),
            Side::Both => {
                let (l, r) = prims.split_bounds(i, &b, &cell, k, s);
                if !l.is_empty() {
                    left.push((i, l));
                }
                if !r.is_empty() {
                    right.push((i, r));
                }
            }
        }
    }
    let at = out.nodes.len();
    out.nodes.push(Node::leaf(0, 0));
    naive_node(prims, cost, max_depth, left, left_cell, depth + 1, out);
    let right_index = out.nodes.len() as u32;
    naive_node(prims, cost, max_depth, right, right_cell, depth + 1, out);
    out.nodes[at] = Node::inner(k, s, right_index);
}
