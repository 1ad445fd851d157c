//! The midpoint BSP tree of the paper's section 3.1.
//!
//! Each node's cell is halved along its longest axis; a primitive whose bounds (clipped to the
//! cell) reach across the plane goes to both halves; recursion stops at a minimum number of
//! primitives or at a maximum depth.

use super::geo::{Aabb, Real};
use super::tree::{
    bounded_items, default_max_depth, Subtree, Tree, MAX_TREE_DEPTH, PARALLEL_MIN_PRIMS,
};
use super::{BspParams, PrimitiveSet};

/// A split whose halves hold more than this many times the node's primitives is not made.
const MAX_GROWTH: f64 = 1.8;

/// Primitives of a node with their bounds clipped to the node's cell.
type Items = Vec<(u32, Aabb)>;

/// A midpoint BSP tree over a [`PrimitiveSet`] (paper section 3.1).
#[derive(Clone, Debug)]
pub struct BspTree {
    tree: Tree,
}

impl BspTree {
    /// Builds the tree; primitives with empty or NaN bounds are left out (they are never hit).
    ///
    /// # Panics
    /// When `params` are invalid ([`BspParams::validate`] names the problem).
    pub fn build<S: PrimitiveSet + ?Sized>(prims: &S, params: &BspParams) -> Self {
        if let Err(e) = params.validate() {
            panic!("invalid BSP parameters: {e}");
        }
        let (items, bounds) = bounded_items(prims);
        let max_depth = params
            .max_depth
            .unwrap_or_else(|| default_max_depth(items.len()))
            .min(MAX_TREE_DEPTH);
        let builder = Builder {
            prims,
            max_depth,
            min_prims: params.min_prims as usize,
        };
        let mut out = Subtree::default();
        builder.node(items, bounds, 0, &mut out);
        let (c_t, c_i) = BspParams::STATS_COSTS;
        let tree = Tree::new(out, bounds, c_t.into(), c_i.into());
        if cfg!(debug_assertions) {
            if let Err(e) = super::validate(&tree, prims) {
                panic!("the BSP build made an invalid tree: {e}");
            }
        }
        BspTree { tree }
    }

    pub fn tree(&self) -> &Tree {
        &self.tree
    }
}

struct Builder<'a, S: ?Sized> {
    prims: &'a S,
    max_depth: u32,
    min_prims: usize,
}

impl<S: PrimitiveSet + ?Sized> Builder<'_, S> {
    fn node(&self, items: Items, cell: Aabb, depth: u32, out: &mut Subtree) {
        let k = cell.longest_axis();
        let extent = cell.extent()[k];
        if items.len() <= self.min_prims || depth >= self.max_depth || !(extent > 0.0) {
            out.push_leaf(items.into_iter().map(|(i, _)| i));
            return;
        }
        let split = cell.min[k] + 0.5 * extent;
        let (left_cell, right_cell) = cell.split_at(k, split);
        let (left, right) = self.distribute(&items, k, split, &left_cell, &right_cell);
        // Cells smaller than their primitives copy nearly every primitive into both halves;
        // past that point splitting only multiplies references (a soup of 100k spheres built to
        // depth 30 made ~10^9 of them), so such a node stays a leaf.
        if (left.len() + right.len()) as f64 > MAX_GROWTH * items.len() as f64 {
            out.push_leaf(items.into_iter().map(|(i, _)| i));
            return;
        }
        let parallel = left.len() + right.len() > PARALLEL_MIN_PRIMS;
        out.push_inner(
            k,
            split,
            parallel,
            |o| self.node(left, left_cell, depth + 1, o),
            |o| self.node(right, right_cell, depth + 1, o),
        );
    }

    /// Sends each primitive to the halves its clipped bounds reach into; straddlers are clipped
    /// again against each half. A primitive lying in the plane goes to both.
    fn distribute(
        &self,
        items: &Items,
        k: usize,
        split: Real,
        left_cell: &Aabb,
        right_cell: &Aabb,
    ) -> (Items, Items) {
        let (mut left, mut right) = (Vec::new(), Vec::new());
        for &(i, b) in items {
            let in_plane = b.min[k] == split && b.max[k] == split;
            let goes_left = b.min[k] < split || in_plane;
            let goes_right = b.max[k] > split || in_plane;
            match (goes_left, goes_right) {
                (true, false) => left.push((i, b)),
                (false, true) => right.push((i, b)),
                _ => {
                    for (cell, side) in [(left_cell, &mut left), (right_cell, &mut right)] {
                        let c = self.prims.clipped_bounds(i, cell);
                        if !c.is_empty() {
                            side.push((i, c));
                        }
                    }
                }
            }
        }
        (left, right)
    }
}

#[cfg(test)]
mod tests {
    use super::super::geo::{Ray, Sphere, Triangle, Vec3};
    use super::super::Query;
    use super::*;

    #[test]
    fn splits_at_the_midpoint_of_the_longest_axis_and_copies_straddlers() {
        // Three spheres along x in [0, 8]: the root plane is x = 4; the middle one straddles it.
        let s = vec![
            Sphere::new(Vec3::new(1.0, 0.0, 0.0), 1.0),
            Sphere::new(Vec3::new(4.0, 0.0, 0.0), 1.0),
            Sphere::new(Vec3::new(7.0, 0.0, 0.0), 1.0),
        ];
        let t = BspTree::build(
            &s,
            &BspParams {
                max_depth: Some(1),
                min_prims: 1,
            },
        );
        let nodes = t.tree().nodes();
        assert_eq!(nodes.len(), 3);
        assert_eq!((nodes[0].axis(), nodes[0].split()), (0, 4.0));
        let left = &t.tree().prim_indices()[nodes[1].leaf_range()];
        let right = &t.tree().prim_indices()[nodes[nodes[0].right_child() as usize].leaf_range()];
        assert_eq!((left, right), (&[0, 1][..], &[1, 2][..]));
        let st = t.tree().stats();
        assert_eq!(
            (st.nodes, st.leaves, st.references, st.max_depth),
            (3, 2, 4, 1)
        );
        assert_eq!(st.avg_leaf_prims, 2.0);
    }

    #[test]
    fn stops_at_min_prims_and_max_depth() {
        let s: Vec<Sphere> = (0..64)
            .map(|i| Sphere::new(Vec3::new(i as Real * 3.0, 0.0, 0.0), 1.0))
            .collect();
        let few = BspTree::build(
            &s,
            &BspParams {
                max_depth: None,
                min_prims: 64,
            },
        );
        assert_eq!(few.tree().stats().nodes, 1);
        let shallow = BspTree::build(
            &s,
            &BspParams {
                max_depth: Some(3),
                min_prims: 1,
            },
        );
        assert_eq!(shallow.tree().stats().max_depth, 3);
        let deep = BspTree::build(
            &s,
            &BspParams {
                max_depth: Some(20),
                min_prims: 1,
            },
        );
        assert!(deep.tree().stats().max_depth > 3);
        // Every sphere stays reachable.
        for (i, sp) in s.iter().enumerate() {
            let r = Ray::new(sp.center - Vec3::Y * 5.0, Vec3::Y);
            let h = deep.tree().nearest(&s, &r, Real::INFINITY).unwrap();
            assert_eq!(h.prim, i as u32);
        }
    }

    #[test]
    fn a_triangle_in_the_split_plane_goes_to_both_halves() {
        let tris = vec![
            Triangle::new(
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
            ),
            Triangle::new(
                Vec3::new(5.0, 0.0, 0.0),
                Vec3::new(5.0, 1.0, 0.0),
                Vec3::new(5.0, 0.0, 1.0),
            ),
            Triangle::new(
                Vec3::new(9.0, 0.0, 0.0),
                Vec3::new(10.0, 0.0, 0.0),
                Vec3::new(10.0, 1.0, 0.0),
            ),
        ];
        let t = BspTree::build(
            &tris,
            &BspParams {
                max_depth: Some(1),
                min_prims: 1,
            },
        );
        assert_eq!(t.tree().nodes()[0].split(), 5.0);
        assert_eq!(t.tree().stats().references, 4);
        // Rays crossing it from either side find it at the plane.
        for (x, d) in [(-1.0, Vec3::X), (11.0, -Vec3::X)] {
            let r = Ray::new(Vec3::new(x, 0.25, 0.25), d);
            let h = t.tree().nearest(&tris, &r, Real::INFINITY);
            assert_eq!(h.map(|h| (h.prim, h.t)), Some((1, 6.0)));
        }
    }

    #[test]
    fn a_dense_soup_does_not_multiply_references_without_bound() {
        // 20k spheres far larger than the cells the default depth (about 27) would make.
        let mut x: Real = 0.37;
        let mut next = || {
            x = (x * 9.73 + 0.329).fract();
            x
        };
        let s: Vec<Sphere> = (0..20_000)
            .map(|_| Sphere::new(Vec3::new(next(), next(), next()), 0.03))
            .collect();
        let t = BspTree::build(&s, &BspParams::default());
        let st = t.tree().stats();
        assert!(st.references < 40 * s.len(), "{st:?}");
        for (i, sp) in s.iter().enumerate().step_by(97) {
            let r = Ray::new(sp.center - Vec3::Z * 2.0, Vec3::Z);
            let brute = (0..s.len() as u32)
                .filter_map(|j| super::super::PrimitiveSet::intersect(&s, j, &r, Real::INFINITY))
                .fold(None, |b: Option<super::super::geo::Hit>, h| match b {
                    Some(b) if !h.is_before(&b) => Some(b),
                    _ => Some(h),
                });
            let got = t.tree().nearest(&s, &r, Real::INFINITY);
            assert_eq!(got, brute, "sphere {i}");
        }
    }
}
