//! The tree validator: [`validate`] checks that a finished [`Tree`] is well formed and holds
//! its primitives where the traversal will look for them. The builds run it when debug
//! assertions are on (a walk over the nodes and references, small against the build: the
//! dev and test profiles pay it, release builds do not), and the tests after every build.
//!
//! It must not know how a tree was built: it reads only the node array, the primitive indices,
//! the root box and the primitives' bounds.

use super::geo::Aabb;
use super::tree::{Tree, MAX_TREE_DEPTH};
use super::PrimitiveSet;

/// What is wrong with a tree, with the node or primitive it was found at.
#[derive(Clone, Debug, PartialEq)]
pub enum TreeError {
    /// An inner node's child index is outside the node array, or not after its left child.
    ChildOutOfRange { node: u32, child: u32, nodes: usize },
    /// A leaf's range of primitive indices runs past the index array.
    LeafOutOfRange {
        node: u32,
        range: std::ops::Range<usize>,
        indices: usize,
    },
    /// A leaf names a primitive the set does not have.
    PrimitiveOutOfRange { node: u32, prim: u32, prims: usize },
    /// A node lies deeper than [`MAX_TREE_DEPTH`], the traversal stack's size.
    TooDeep { node: u32, depth: u32 },
    /// A leaf holds a primitive whose bounds do not touch the leaf's cell.
    OutsideCell {
        node: u32,
        prim: u32,
        bounds: Aabb,
        cell: Aabb,
    },
    /// A primitive with a finite, non-empty box is in no leaf: rays would miss it.
    Unreferenced { prim: u32 },
    /// Some nodes are not reachable from the root (or reached twice).
    Unreachable { reached: usize, nodes: usize },
}

impl std::fmt::Display for TreeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TreeError::ChildOutOfRange { node, child, nodes } => write!(
                f,
                "node {node}: right child {child} is not in {}..{nodes}",
                node + 2
            ),
            TreeError::LeafOutOfRange {
                node,
                range,
                indices,
            } => write!(
                f,
                "leaf {node}: primitive range {range:?} runs past the {indices} indices"
            ),
            TreeError::PrimitiveOutOfRange { node, prim, prims } => write!(
                f,
                "leaf {node}: primitive {prim} is not in the set of {prims}"
            ),
            TreeError::TooDeep { node, depth } => write!(
                f,
                "node {node}: depth {depth} exceeds the limit of {MAX_TREE_DEPTH}"
            ),
            TreeError::OutsideCell {
                node,
                prim,
                bounds,
                cell,
            } => write!(
                f,
                "leaf {node}: primitive {prim} with bounds {bounds:?} does not touch the leaf's \
                 cell {cell:?}"
            ),
            TreeError::Unreferenced { prim } => {
                write!(f, "primitive {prim} has a finite box but is in no leaf")
            }
            TreeError::Unreachable { reached, nodes } => write!(
                f,
                "{reached} nodes reached from the root, but the tree has {nodes}"
            ),
        }
    }
}

impl std::error::Error for TreeError {}

/// Whether `a` and `b` share a point (closed boxes: touching faces count).
fn touches(a: &Aabb, b: &Aabb) -> bool {
    (0..3).all(|k| a.min[k] <= b.max[k] && b.min[k] <= a.max[k])
}

/// Checks `tree`, built over `prims`: child and primitive indices in range, every node
/// reachable once and at most [`MAX_TREE_DEPTH`] deep, every referenced primitive's bounds
/// touching its leaf's cell (the cells derived from the root box down the splits), and every
/// primitive with a finite, non-empty box referenced by some leaf. The first problem found
/// is returned.
pub fn validate<S: PrimitiveSet + ?Sized>(tree: &Tree, prims: &S) -> Result<(), TreeError> {
    let nodes = tree.nodes();
    let indices = tree.prim_indices();
    let mut referenced = vec![false; prims.len()];
    let mut reached = 0usize;
    if !nodes.is_empty() {
        let mut stack = vec![(0u32, tree.bounds(), 0u32)];
        while let Some((i, cell, depth)) = stack.pop() {
            reached += 1;
            if reached > nodes.len() {
                break;
            }
            if depth > MAX_TREE_DEPTH {
                return Err(TreeError::TooDeep { node: i, depth });
            }
            let node = nodes[i as usize];
            if node.is_leaf() {
                let range = node.leaf_range();
                let Some(leaf) = indices.get(range.clone()) else {
                    return Err(TreeError::LeafOutOfRange {
                        node: i,
                        range,
                        indices: indices.len(),
                    });
                };
                for &p in leaf {
                    if p as usize >= prims.len() {
                        return Err(TreeError::PrimitiveOutOfRange {
                            node: i,
                            prim: p,
                            prims: prims.len(),
                        });
                    }
                    let bounds = prims.bounds(p);
                    if !touches(&bounds, &cell) {
                        return Err(TreeError::OutsideCell {
                            node: i,
                            prim: p,
                            bounds,
                            cell,
                        });
                    }
                    referenced[p as usize] = true;
                }
            } else {
                let right = node.right_child();
                if right <= i + 1 || right as usize >= nodes.len() {
                    return Err(TreeError::ChildOutOfRange {
                        node: i,
                        child: right,
                        nodes: nodes.len(),
                    });
                }
                let (left_cell, right_cell) = cell.split_at(node.axis(), node.split());
                stack.push((right, right_cell, depth + 1));
                stack.push((i + 1, left_cell, depth + 1));
            }
        }
    }
    if reached != nodes.len() {
        return Err(TreeError::Unreachable {
            reached,
            nodes: nodes.len(),
        });
    }
    for (p, &seen) in referenced.iter().enumerate() {
        let b = prims.bounds(p as u32);
        let finite = b.min.is_finite() && b.max.is_finite();
        if !seen && finite && !b.is_empty() {
            return Err(TreeError::Unreferenced { prim: p as u32 });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::geo::{Sphere, Vec3};
    use super::super::tree::Node;
    use super::super::BspTree;
    use super::*;
    use crate::BspParams;

    /// Spheres at x = 1, 4, 7 under one split at x = 4: `[inner, leaf {0, 1}, leaf {1, 2}]`.
    fn small() -> (Vec<Sphere>, Tree) {
        let s: Vec<Sphere> = [1.0, 4.0, 7.0]
            .map(|x| Sphere::new(Vec3::new(x, 0.0, 0.0), 1.0))
            .into();
        let params = BspParams::new(Some(1), 1).unwrap();
        let tree = BspTree::build(&s, &params).tree().clone();
        assert_eq!(tree.prim_indices(), [0, 1, 1, 2]);
        (s, tree)
    }

    #[test]
    fn a_built_tree_is_valid() {
        let (s, tree) = small();
        assert_eq!(validate(&tree, &s), Ok(()));
    }

    #[test]
    fn each_corruption_is_caught_with_its_place() {
        let (s, good) = small();
        let check = |tree: &Tree, want: &str| {
            let e = validate(tree, &s).unwrap_err();
            assert!(e.to_string().contains(want), "{e} (wanted {want:?})");
            e
        };

        let mut t = good.clone();
        t.nodes[0] = Node::inner(0, 4.0, 7);
        let e = check(&t, "right child 7 is not in 2..3");
        assert_eq!(
            e,
            TreeError::ChildOutOfRange {
                node: 0,
                child: 7,
                nodes: 3
            }
        );

        let mut t = good.clone();
        t.prim_indices[2] = 9;
        check(&t, "leaf 2: primitive 9 is not in the set of 3");

        let mut t = good.clone();
        t.prim_indices.truncate(3);
        check(&t, "leaf 2: primitive range 2..4 runs past the 3 indices");

        // Sphere 0 dropped from the left leaf (sphere 1 twice instead).
        let mut t = good.clone();
        t.prim_indices[0] = 1;
        assert_eq!(
            check(&t, "primitive 0 has a finite box but is in no leaf"),
            TreeError::Unreferenced { prim: 0 }
        );

        // Sphere 0 (x in [0, 2]) in the right leaf, whose cell is x in [4, 8].
        let mut t = good.clone();
        t.prim_indices[3] = 0;
        let e = check(&t, "leaf 2: primitive 0 with bounds");
        assert!(matches!(
            e,
            TreeError::OutsideCell {
                node: 2,
                prim: 0,
                ..
            }
        ));

        // A node nothing points to.
        let mut t = good.clone();
        t.nodes.push(Node::leaf(0, 0));
        check(&t, "3 nodes reached from the root, but the tree has 4");

        // A chain of splits, each with an empty left leaf, deeper than the stack.
        let mut t = good.clone();
        t.nodes.clear();
        let levels = MAX_TREE_DEPTH + 2;
        for d in 0..levels {
            t.nodes.push(Node::inner(0, 4.0, 2 * d + 2));
            t.nodes.push(Node::leaf(0, 0));
        }
        t.nodes.push(Node::leaf(0, 4));
        check(
            &t,
            &format!("depth {} exceeds the limit", MAX_TREE_DEPTH + 1),
        );
    }
}
