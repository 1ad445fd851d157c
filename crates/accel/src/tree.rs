//! The node layout and the finished tree shared by the BSP and kd builders.

use super::geo::{Aabb, Real, RealBits};
use crate::TreeStats;

/// The deepest tree any builder makes; the traversal stack holds one frame per level.
pub const MAX_TREE_DEPTH: u32 = 60;

/// Tag of a leaf in the two low bits of [`Node::bits`] (0, 1, 2 name the split axis).
const LEAF: u32 = 3;

/// One tree node in 8 bytes (16 in the f64 build), the layout of pbrt's and Havran's kd-trees.
///
/// - Inner node: `bits = (right_child << 2) | axis`, `data` = the split position's bits.
///   The left child is always the next node in the array.
/// - Leaf: `bits = (prim_count << 2) | 3`, `data` = offset of its first primitive index in
///   [`Tree::prim_indices`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C)]
pub struct Node {
    bits: u32,
    data: RealBits,
}

impl Node {
    pub(crate) fn inner(axis: usize, split: Real, right_child: u32) -> Self {
        debug_assert!(axis < 3 && right_child < (1 << 30));
        Node {
            bits: (right_child << 2) | axis as u32,
            data: split.to_bits(),
        }
    }

    pub(crate) fn leaf(first: u32, count: u32) -> Self {
        debug_assert!(count < (1 << 30));
        Node {
            bits: (count << 2) | LEAF,
            data: first as RealBits,
        }
    }

    #[inline(always)]
    pub fn is_leaf(self) -> bool {
        self.bits & 3 == LEAF
    }

    /// Split axis of an inner node.
    #[inline(always)]
    pub fn axis(self) -> usize {
        (self.bits & 3) as usize
    }

    /// Split position of an inner node.
    #[inline(always)]
    pub fn split(self) -> Real {
        Real::from_bits(self.data)
    }

    /// Index of the right child of an inner node (the left child is `self + 1`).
    #[inline(always)]
    pub fn right_child(self) -> u32 {
        self.bits >> 2
    }

    /// Range of a leaf's primitives in [`Tree::prim_indices`].
    #[inline(always)]
    pub fn leaf_range(self) -> std::ops::Range<usize> {
        let first = self.data as usize;
        first..first + (self.bits >> 2) as usize
    }

    /// Shifts the child and primitive offsets when a subtree is appended at `node_base`.
    pub(crate) fn rebased(self, node_base: u32, prim_base: u32) -> Self {
        if self.is_leaf() {
            Node {
                bits: self.bits,
                data: self.data + prim_base as RealBits,
            }
        } else {
            Node::inner(self.axis(), self.split(), self.right_child() + node_base)
        }
    }
}

/// Nodes and leaf primitive lists as a builder produces them, before they become a [`Tree`].
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Subtree {
    pub nodes: Vec<Node>,
    pub prim_indices: Vec<u32>,
}

impl Subtree {
    pub fn push_leaf(&mut self, prims: impl IntoIterator<Item = u32>) {
        let first = self.prim_indices.len() as u32;
        self.prim_indices.extend(prims);
        let count = self.prim_indices.len() as u32 - first;
        self.nodes.push(Node::leaf(first, count));
    }

    /// Appends an inner node splitting at `split` on axis `axis`, then its left and right
    /// subtrees as `left` and `right` build them: in parallel (each into its own subtree, then
    /// appended) when `parallel`, else in place. The layout is the same either way.
    pub fn push_inner<L, R>(&mut self, axis: usize, split: Real, parallel: bool, left: L, right: R)
    where
        L: FnOnce(&mut Subtree) + Send,
        R: FnOnce(&mut Subtree) + Send,
    {
        let at = self.nodes.len();
        self.nodes.push(Node::leaf(0, 0));
        let right_index = if parallel {
            let (l, r) = rayon::join(
                || {
                    let mut sub = Subtree::default();
                    left(&mut sub);
                    sub
                },
                || {
                    let mut sub = Subtree::default();
                    right(&mut sub);
                    sub
                },
            );
            self.append(l);
            let right_index = self.nodes.len() as u32;
            self.append(r);
            right_index
        } else {
            left(self);
            let right_index = self.nodes.len() as u32;
            right(self);
            right_index
        };
        self.nodes[at] = Node::inner(axis, split, right_index);
    }

    /// Appends `other` (built on its own) as the subtree rooted at the next node index.
    pub fn append(&mut self, other: Subtree) {
        let node_base = self.nodes.len() as u32;
        let prim_base = self.prim_indices.len() as u32;
        self.nodes.extend(
            other
                .nodes
                .into_iter()
                .map(|n| n.rebased(node_base, prim_base)),
        );
        self.prim_indices.extend(other.prim_indices);
    }
}

/// A finished BSP or kd-tree: the flat node array, the flat primitive index array and the box
/// the traversal starts from.
#[derive(Clone, Debug)]
pub struct Tree {
    pub(crate) nodes: Vec<Node>,
    pub(crate) prim_indices: Vec<u32>,
    /// Bounds of all primitives; traversal starts from this box slightly padded.
    pub(crate) bounds: Aabb,
    /// Largest absolute coordinate of `bounds`: the scale of rounding errors in the scene.
    pub(crate) scale: Real,
    /// Filled on first use ([`Tree::stats`]): a walk over every node that tracing does not
    /// need, so it is no part of the build.
    stats: std::sync::OnceLock<TreeStats>,
    /// `C_T` and `C_I` weighing the SAH cost in the statistics.
    cost_weights: (f64, f64),
}

impl Tree {
    /// Wraps a builder's output; `c_t`, `c_i` weigh the SAH cost reported in the statistics.
    pub(crate) fn new(sub: Subtree, bounds: Aabb, c_t: f64, c_i: f64) -> Self {
        let scale = if bounds.is_empty() {
            0.0
        } else {
            bounds.min.abs().max(bounds.max.abs()).max_element()
        };
        Tree {
            nodes: sub.nodes,
            prim_indices: sub.prim_indices,
            bounds,
            scale,
            stats: std::sync::OnceLock::new(),
            cost_weights: (c_t, c_i),
        }
    }

    /// Node, leaf and SAH figures of the tree, measured on the first call.
    pub fn stats(&self) -> TreeStats {
        *self.stats.get_or_init(|| {
            let (c_t, c_i) = self.cost_weights;
            self.measure(c_t, c_i)
        })
    }

    /// The SAH cost of this tree weighed with `c_t` and `c_i`: the paper's cost of a voxel
    /// (eq. 1, `K = C_T + P C_I N`, with the hit probability `P` the surface-area ratio
    /// `S(n)/S(root)`) summed over the tree, `sum_inner C_T S(n)/S(root) + sum_leaf C_I N
    /// S(n)/S(root)`. [`Tree::stats`] reports it at the constants the tree was built with;
    /// this one puts trees built with different constants on one scale.
    pub fn sah_cost_at(&self, c_t: f64, c_i: f64) -> f64 {
        self.measure(c_t, c_i).sah_cost
    }

    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    pub fn prim_indices(&self) -> &[u32] {
        &self.prim_indices
    }

    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Walks the tree once, with node boxes, to fill [`TreeStats`].
    fn measure(&self, c_t: f64, c_i: f64) -> TreeStats {
        let mut s = TreeStats::default();
        if self.nodes.is_empty() {
            return s;
        }
        let root_area = f64::from(self.bounds.surface_area());
        let mut stack = vec![(0u32, self.bounds, 0u32)];
        while let Some((i, cell, depth)) = stack.pop() {
            let node = self.nodes[i as usize];
            s.nodes += 1;
            s.max_depth = s.max_depth.max(depth);
            let area = if root_area > 0.0 {
                f64::from(cell.surface_area()) / root_area
            } else {
                1.0
            };
            if node.is_leaf() {
                let n = node.leaf_range().len();
                s.leaves += 1;
                s.references += n;
                if n == 0 {
                    s.empty_leaves += 1;
                }
                s.sah_cost += c_i * n as f64 * area;
            } else {
                s.sah_cost += c_t * area;
                let (k, split) = (node.axis(), node.split());
                let (mut left, mut right) = (cell, cell);
                left.max[k] = split;
                right.min[k] = split;
                stack.push((node.right_child(), right, depth + 1));
                stack.push((i + 1, left, depth + 1));
            }
        }
        let full = s.leaves - s.empty_leaves;
        s.avg_leaf_prims = if full > 0 {
            s.references as f64 / full as f64
        } else {
            0.0
        };
        s
    }
}

/// The default depth limit in the spirit of pbrt and Mitsuba: `8 + 1.3 log2 N`, capped.
pub fn default_max_depth(n: usize) -> u32 {
    let d = 8.0 + 1.3 * (n.max(1) as f64).log2();
    (d.round() as u32).min(MAX_TREE_DEPTH)
}

/// Nodes with more primitives than this build their two children in parallel.
pub(crate) const PARALLEL_MIN_PRIMS: usize = 4096;

/// The primitives a tree is built over, ascending, with their bounds, and the union of those
/// bounds (the empty box for an empty set). Primitives with empty or NaN bounds are left out:
/// they are never hit.
pub(crate) fn bounded_items<S: super::PrimitiveSet + ?Sized>(
    prims: &S,
) -> (Vec<(u32, Aabb)>, Aabb) {
    use rayon::prelude::*;
    // In parallel: it runs ahead of everything else in the build. Collecting keeps the order,
    // and the union of boxes does not depend on it.
    let items: Vec<(u32, Aabb)> = (0..prims.len() as u32)
        .into_par_iter()
        .map(|i| (i, prims.bounds(i)))
        .filter(|(_, b)| !b.is_empty())
        .collect();
    let bounds = items
        .par_iter()
        .fold(|| Aabb::EMPTY, |u, (_, b)| u.union(*b))
        .reduce(|| Aabb::EMPTY, Aabb::union);
    (items, bounds)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node_is_two_reals_and_round_trips() {
        // 8 bytes in f32, 16 in f64.
        assert_eq!(std::mem::size_of::<Node>(), 2 * std::mem::size_of::<Real>());
        let n = Node::inner(2, -1.5, 12345);
        assert!(!n.is_leaf());
        assert_eq!((n.axis(), n.split(), n.right_child()), (2, -1.5, 12345));
        let l = Node::leaf(77, 5);
        assert!(l.is_leaf());
        assert_eq!(l.leaf_range(), 77..82);
        assert_eq!(l.rebased(10, 3).leaf_range(), 80..85);
        assert_eq!(n.rebased(10, 3).right_child(), 12355);
    }

    #[test]
    fn default_depth_grows_with_log_n() {
        assert_eq!(default_max_depth(1), 8);
        assert_eq!(default_max_depth(1 << 20), 34);
        assert_eq!(default_max_depth(usize::MAX), MAX_TREE_DEPTH);
    }
}
