//! The exact SAH builder: every primitive boundary is a candidate. Large nodes keep their
//! events sorted per axis and split the lists in order into the children's (Wald & Havran
//! 2006, the O(N log N) build); nodes of at most [`SORT_BELOW`](super::SORT_BELOW) primitives
//! sort their events afresh over one reused buffer (the O(N log^2 N) variant, sec. 4.1), and
//! of those, nodes of at most [`COUNT_BELOW`](super::COUNT_BELOW) count instead of sorting.

use super::super::geo::{Aabb, WideBits};
use super::super::tree::{Node, Subtree, PARALLEL_MIN_PRIMS};
use super::super::PrimitiveSet;
use super::count::count_axis;
use super::events::{
    classify, packed_events, side_of, sort_events, split_events, split_events_in_order, sweep,
    sweep_by, unpack_event, AxisLists, Event, Side, END, START,
};
use super::{Builder, Item, SahCost, SplitChoice};
use rayon::prelude::*;

/// Buffers of the per-node-sort builder, reused by all nodes of one subtree. A node's items are
/// `items[start..]`; its children's are appended after them and dropped when built.
#[derive(Default)]
struct Scratch {
    items: Vec<Item>,
    events: Vec<WideBits>,
    /// The left halves of a node's straddlers, between the right and the left pass.
    halves: Vec<Aabb>,
}

/// A node waiting to be built: its cell, its primitives (global indices, ascending) and their
/// events, sorted per axis.
pub(crate) struct Pending {
    cell: Aabb,
    prims: Vec<u32>,
    events: [Vec<Event>; 3],
    depth: u32,
}
impl Pending {
    /// The node's primitives with their clipped bounds, read back from the events.
    fn items(&self) -> Vec<Item> {
        let mut items: Vec<Item> = self.prims.iter().map(|&i| (i, Aabb::EMPTY)).collect();
        for (k, list) in self.events.iter().enumerate() {
            for e in list {
                let b = &mut items[e.prim as usize].1;
                if e.kind != END {
                    b.min[k] = e.pos;
                }
                if e.kind != START {
                    b.max[k] = e.pos;
                }
            }
        }
        items
    }

    /// A node for the exact sweep from primitives (ascending) and their clipped bounds.
    pub(crate) fn from_items(cell: Aabb, items: &[(u32, Aabb)], depth: u32) -> Self {
        let mut node = Pending {
            cell,
            prims: Vec::with_capacity(items.len()),
            events: Default::default(),
            depth,
        };
        for (j, (i, b)) in items.iter().enumerate() {
            split_events(b, j as u32, &mut node.events);
            node.prims.push(*i);
        }
        for list in &mut node.events {
            sort_events(list);
        }
        node
    }
}

impl<S: PrimitiveSet + ?Sized> Builder<'_, S> {
    /// Builds the subtree of `cell` over `items` (ascending indices, clipped bounds) with the
    /// exact sweep: by sorting per node when small, by splitting sorted event lists otherwise.
    pub(crate) fn exact(&self, items: &[Item], cell: Aabb, depth: u32, out: &mut Subtree) {
        if items.len() <= self.sort_below {
            let mut scratch = Scratch::default();
            scratch.items.extend_from_slice(items);
            self.sorted_node(&mut scratch, 0, cell, depth, out);
        } else {
            self.node(Pending::from_items(cell, items, depth), out);
        }
    }

    /// Builds the node over `scratch.items[start..]`, and drops those items.
    fn sorted_node(
        &self,
        scratch: &mut Scratch,
        start: usize,
        cell: Aabb,
        depth: u32,
        out: &mut Subtree,
    ) {
        let Some(split) = self.choose_sorted(scratch, start, &cell, depth) else {
            out.push_leaf(scratch.items[start..].iter().map(|it| it.0));
            scratch.items.truncate(start);
            return;
        };
        let (left_cell, right_cell) = cell.split_at(split.axis, split.pos);
        // Right items first, then left ones: the left child is built first and, once built,
        // leaves the right child's items at the end of the buffer.
        let end = scratch.items.len();
        let mid = self.push_sides(scratch, start..end, &split, &cell);
        let at = out.nodes.len();
        out.nodes.push(Node::leaf(0, 0));
        self.sorted_node(scratch, mid, left_cell, depth + 1, out);
        let right_index = out.nodes.len() as u32;
        self.sorted_node(scratch, end, right_cell, depth + 1, out);
        out.nodes[at] = Node::inner(split.axis, split.pos, right_index);
        scratch.items.truncate(start);
    }

    /// Appends the items of `range` that go right, then those that go left, each in order;
    /// straddlers are clipped to both halves of `cell` at once. Returns where the left ones
    /// begin.
    fn push_sides(
        &self,
        scratch: &mut Scratch,
        range: std::ops::Range<usize>,
        split: &SplitChoice,
        cell: &Aabb,
    ) -> usize {
        scratch.halves.clear();
        for j in range.clone() {
            let (i, b) = scratch.items[j];
            match side_of(&b, split) {
                Side::Right => scratch.items.push((i, b)),
                Side::Both => {
                    let (l, r) = self.prims.split_bounds(i, &b, cell, split.axis, split.pos);
                    if !r.is_empty() {
                        scratch.items.push((i, r));
                    }
                    scratch.halves.push(l);
                }
                Side::Left => {}
            }
        }
        let mid = scratch.items.len();
        let mut halves = 0;
        for j in range {
            let (i, b) = scratch.items[j];
            match side_of(&b, split) {
                Side::Left => scratch.items.push((i, b)),
                Side::Both => {
                    let l = scratch.halves[halves];
                    halves += 1;
                    if !l.is_empty() {
                        scratch.items.push((i, l));
                    }
                }
                Side::Right => {}
            }
        }
        mid
    }

    /// The cheapest plane of the node over `scratch.items[start..]`, sorting each axis's events.
    fn choose_sorted(
        &self,
        scratch: &mut Scratch,
        start: usize,
        cell: &Aabb,
        depth: u32,
    ) -> Option<SplitChoice> {
        let items = &scratch.items[start..];
        let n = items.len();
        if n == 0 || depth >= self.max_depth || !(cell.surface_area() > 0.0) {
            return None;
        }
        let mut best = None;
        for k in 0..3 {
            if !(cell.max[k] > cell.min[k]) {
                continue;
            }
            // No plane across this axis could be worth it (a tiny cell, far from paying back its
            // traversal step): none is looked for. The answer is the same; a leaf.
            if !self.worth_cost(self.cost.axis(cell, k).lower_bound(n), cell, n) {
                continue;
            }
            if n <= self.count_below {
                count_axis(&self.cost, cell, k, items, &mut best);
                continue;
            }
            let events = &mut scratch.events;
            events.clear();
            for (_, b) in items {
                packed_events(b, k, events);
            }
            events.sort_unstable();
            sweep_by(&self.cost, cell, k, events, n, &mut best, unpack_event);
        }
        best.filter(|b| self.worth_splitting(b, cell, n))
    }

    pub(crate) fn node(&self, node: Pending, out: &mut Subtree) {
        if node.prims.len() <= self.sort_below {
            let items = node.items();
            self.exact(&items, node.cell, node.depth, out);
            return;
        }
        let Some(split) = self.choose(&node) else {
            out.push_leaf(node.prims);
            return;
        };
        let (left, right) = self.split(node, &split);
        let parallel = left.prims.len() + right.prims.len() > PARALLEL_MIN_PRIMS;
        out.push_inner(
            split.axis,
            split.pos,
            parallel,
            |o| self.node(left, o),
            |o| self.node(right, o),
        );
    }

    /// The cheapest plane, or `None` when the node should be a leaf.
    fn choose(&self, node: &Pending) -> Option<SplitChoice> {
        choose_split(
            &self.cost,
            self.max_depth,
            node.depth,
            &node.cell,
            node.prims.len(),
            |k| &node.events[k],
        )
    }

    /// Splits the node's primitives and event lists into the two children's.
    fn split(&self, node: Pending, split: &SplitChoice) -> (Pending, Pending) {
        let n = node.prims.len();
        let side = classify(&node.events[split.axis], n, split);
        let (left_cell, right_cell) = node.cell.split_at(split.axis, split.pos);
        let mut left = Pending {
            cell: left_cell,
            prims: Vec::new(),
            events: Default::default(),
            depth: node.depth + 1,
        };
        let mut right = Pending {
            cell: right_cell,
            prims: Vec::new(),
            events: Default::default(),
            depth: node.depth + 1,
        };
        // New local indices, ascending with the global ones; u32::MAX = not in that child.
        let mut to_left = vec![u32::MAX; n];
        let mut to_right = vec![u32::MAX; n];
        let mut new_left: [Vec<Event>; 3] = Default::default();
        let mut new_right: [Vec<Event>; 3] = Default::default();
        let (k, pos) = (split.axis, split.pos);
        // The bounds the straddlers hold here, which their halves are cut from.
        let held = if side.contains(&Side::Both) {
            node.items()
        } else {
            Vec::new()
        };
        for (j, (&g, &s)) in node.prims.iter().zip(&side).enumerate() {
            let halves = (s == Side::Both)
                .then(|| self.prims.split_bounds(g, &held[j].1, &node.cell, k, pos));
            if s != Side::Right {
                let fresh = halves.map(|h| h.0);
                if fresh.is_none_or(|b| !b.is_empty()) {
                    to_left[j] = left.prims.len() as u32;
                    if let Some(b) = fresh {
                        split_events(&b, to_left[j], &mut new_left);
                    }
                    left.prims.push(g);
                }
            }
            if s != Side::Left {
                let fresh = halves.map(|h| h.1);
                if fresh.is_none_or(|b| !b.is_empty()) {
                    to_right[j] = right.prims.len() as u32;
                    if let Some(b) = fresh {
                        split_events(&b, to_right[j], &mut new_right);
                    }
                    right.prims.push(g);
                }
            }
        }
        // Primitives on one side only: their events are copied, at most two per axis.
        let only = [Side::Left, Side::Right].map(|w| side.iter().filter(|&&s| s == w).count());
        let split_axis = |(events, (mut fresh_l, mut fresh_r)): AxisLists| {
            sort_events(&mut fresh_l);
            sort_events(&mut fresh_r);
            let maps = [&to_left[..], &to_right[..]];
            split_events_in_order(&events, &side, maps, only, [&fresh_l, &fresh_r])
        };
        let lists = node
            .events
            .into_iter()
            .zip(new_left.into_iter().zip(new_right));
        let split: Vec<_> = if n > PARALLEL_MIN_PRIMS {
            lists
                .collect::<Vec<_>>()
                .into_par_iter()
                .map(split_axis)
                .collect()
        } else {
            lists.map(split_axis).collect()
        };
        for (k, [l, r]) in split.into_iter().enumerate() {
            left.events[k] = l;
            right.events[k] = r;
        }
        (left, right)
    }
}

/// The cheapest plane over all three axes, or `None` for a leaf (no plane beats `C_I N`, the
/// depth limit is reached, or the cell is flat or point-like).
pub(crate) fn choose_split<'e>(
    cost: &SahCost,
    max_depth: u32,
    depth: u32,
    cell: &Aabb,
    n: usize,
    events: impl Fn(usize) -> &'e [Event] + Sync,
) -> Option<SplitChoice> {
    if n == 0 || depth >= max_depth || !(cell.surface_area() > 0.0) {
        return None;
    }
    // A plane across a flat axis only makes copies of the cell: never cheaper than a leaf.
    let axis_best = |k: usize| {
        let mut best = None;
        if cell.max[k] > cell.min[k] {
            sweep(cost, cell, k, events(k), n, &mut best);
        }
        best
    };
    let per_axis: [Option<SplitChoice>; 3] = if n > PARALLEL_MIN_PRIMS {
        let (x, (y, z)) = rayon::join(
            || axis_best(0),
            || rayon::join(|| axis_best(1), || axis_best(2)),
        );
        [x, y, z]
    } else {
        [0, 1, 2].map(axis_best)
    };
    // Offered in axis order, the first cheapest plane wins as in one sequential sweep.
    let mut best = None;
    for c in per_axis.into_iter().flatten() {
        SplitChoice::offer(&mut best, c);
    }
    best.filter(|b| b.cost < cost.leaf(n))
}
