//! Figures of a built tree, the same in both precisions.

/// Figures describing a built tree (all zero for brute force).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TreeStats {
    pub nodes: usize,
    pub leaves: usize,
    pub empty_leaves: usize,
    pub max_depth: u32,
    /// Primitive references in leaves (a primitive in several leaves counts several times).
    pub references: usize,
    /// Mean number of primitives in a non-empty leaf.
    pub avg_leaf_prims: f64,
    /// The tree's SAH cost: `sum_inner C_T S(n)/S(root) + sum_leaf C_I N S(n)/S(root)`.
    pub sah_cost: f64,
}
