//! SPD's `tree`: a recursive tree after Aono & Kunii (IEEE CG&A, May 1984).
//!
//! A branch lives in a local frame `M` with a scale `s`: it is the cone from `M(0, 0, 0)`, radius
//! `0.15 s`, to `M(0, 0, 1)`, radius `0.67 × 0.15 s`, with a joint sphere of the apex radius at
//! `M(0, 0, 1)`. Each branch above the last level has two children of scale `0.67 s` in the
//! frames `M ∘ T(0, 0, 1) ∘ S(c) ∘ Rz(divergence) ∘ Rx(branch angle)`, with (angle, divergence,
//! contraction) = (40°, 90°, 0.65) and (25°, 230°, 0.70). Branches are listed depth first.
//!
//! # Tessellation: 44 triangles a branch, as the paper's
//! - The cone: 12 sides, open (no caps), 24 triangles, smooth: each vertex carries the cone's
//!   exact surface normal at its angle (so it is written as `pp` polygons).
//! - The joint sphere: an icosahedron with its 12 vertices on the sphere, 20 triangles, also
//!   smooth (vertex normals radial), so that joints shade like the spheres they stand for.
//!
//! Both go into one smooth mesh, branch after branch (cone, then joint); the field is a flat
//! mesh of 2 triangles.

use super::math::{v3, Affine, M3, V3};
use super::{empty_scene, ground_square, material, MeshBuilder, View, SPD_BACKGROUND};
use glam::DVec3;
use scene::Scene;

/// The paper's size factor: `2^12 - 1 = 4095` branches.
pub const TREE_SIZE_FACTOR: u32 = 11;

/// The largest size factor [`tree`] accepts: 18 is half a million branches, 23 million triangles.
pub const MAX_TREE_SIZE_FACTOR: u32 = 18;

/// Triangles of one branch: a 12-sided open cone (24) and an icosahedron (20).
pub const TREE_TRIANGLES_PER_BRANCH: usize = 2 * CONE_SIDES + ICOSAHEDRON_FACES.len();

const CONE_SIDES: usize = 12;
const RADIUS: f64 = 0.15;
const TAPER: f64 = 0.67;
/// (branch angle in degrees, divergence in degrees, contraction) of the two children.
const CHILDREN: [(f64, f64, f64); 2] = [(40.0, 90.0, 0.65), (25.0, 230.0, 0.70)];

/// Number of branches of the tree of size factor `d`: `2^(d+1) - 1`.
pub fn tree_branch_count(size_factor: u32) -> usize {
    (1usize << (size_factor + 1)) - 1
}

/// One branch of the tree: the cone from `base` (radius `base_radius`) to `apex` (radius
/// `apex_radius`); the joint sphere is centred on `apex` with radius `apex_radius`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    pub base: DVec3,
    pub base_radius: f64,
    pub apex: DVec3,
    pub apex_radius: f64,
}

/// A branch in double precision: its frame and scale.
#[derive(Clone, Copy, Debug)]
struct Frame {
    m: Affine,
    s: f64,
}

impl Frame {
    fn base(&self) -> V3 {
        self.m.point(v3(0.0, 0.0, 0.0))
    }
    fn apex(&self) -> V3 {
        self.m.point(V3::Z)
    }
    fn base_radius(&self) -> f64 {
        RADIUS * self.s
    }
    fn apex_radius(&self) -> f64 {
        RADIUS * self.s * TAPER
    }
}

fn frames(size_factor: u32) -> Vec<Frame> {
    assert!(
        size_factor <= MAX_TREE_SIZE_FACTOR,
        "tree size factor {size_factor} is above {MAX_TREE_SIZE_FACTOR}"
    );
    let children = CHILDREN.map(|(angle, divergence, contraction)| {
        let rx = M3::rotation(V3::X, angle.to_radians());
        let rz = M3::rotation(V3::Z, divergence.to_radians());
        Affine::translation(V3::Z).then_after(&Affine::linear(M3::scale(contraction) * rz * rx))
    });
    let mut out = Vec::with_capacity(tree_branch_count(size_factor));
    grow(
        &mut out,
        &children,
        Frame {
            m: Affine::IDENTITY,
            s: 1.0,
        },
        size_factor,
    );
    out
}

fn grow(out: &mut Vec<Frame>, children: &[Affine; 2], f: Frame, levels: u32) {
    out.push(f);
    if levels == 0 {
        return;
    }
    for c in children {
        let child = Frame {
            m: f.m.then_after(c),
            s: f.s * TAPER,
        };
        grow(out, children, child, levels - 1);
    }
}

/// The branches of the tree of size factor `size_factor`, depth first (the trunk first, then its
/// first child's subtree).
///
/// # Panics
/// When `size_factor > MAX_TREE_SIZE_FACTOR`.
pub fn tree_branches(size_factor: u32) -> Vec<Branch> {
    frames(size_factor)
        .iter()
        .map(|f| Branch {
            base: f.base().dvec(),
            base_radius: f.base_radius(),
            apex: f.apex().dvec(),
            apex_radius: f.apex_radius(),
        })
        .collect()
}

/// SPD's tree at `size_factor` (SPD's `-s`; the paper's is [`TREE_SIZE_FACTOR`]):
/// [`tree_branch_count`] branches of [`TREE_TRIANGLES_PER_BRANCH`] triangles over a field
/// square of 2 triangles, 7 lights, SPD's view and materials, at
/// [`RESOLUTION`](super::RESOLUTION).
///
/// # Panics
/// When `size_factor > MAX_TREE_SIZE_FACTOR`.
pub fn tree(size_factor: u32) -> Scene {
    let view = View {
        from: v3(4.5, 0.4, 2.0),
        at: v3(0.0, 0.0, 1.5),
        up: v3(0.0, 0.0, 1.0),
        angle_deg: 45.0,
        hither: 1.0,
    };
    let lights = [
        v3(-5.0, 5.0, 50.0),
        v3(30.0, -30.0, 30.0),
        v3(-40.0, -30.0, 20.0),
        v3(10.0, 30.0, 40.0),
        v3(-30.0, 40.0, 10.0),
        v3(50.0, 25.0, 20.0),
        v3(-10.0, -60.0, 30.0),
    ];
    let mut scene = empty_scene(view, SPD_BACKGROUND, &lights);
    scene.materials = vec![
        material([0.2, 0.7, 0.2, 1.0, 0.0, 100000.0, 0.0, 0.0]), // field
        material([0.55, 0.4, 0.2, 1.0, 0.0, 100000.0, 0.0, 0.0]), // tree
    ];
    let frames = frames(size_factor);
    let mut mesh = MeshBuilder::with_capacity(
        true,
        frames.len() * (2 * CONE_SIDES + ICOSAHEDRON.len()),
        frames.len() * TREE_TRIANGLES_PER_BRANCH,
    );
    for f in &frames {
        cone(&mut mesh, f);
        icosahedron(&mut mesh, f.apex(), f.apex_radius());
    }
    scene.meshes = vec![ground_square(50.0, 0.0, 0), mesh.finish(1)];
    scene
}

/// The open cone of a branch: [`CONE_SIDES`] quads, each vertex with the cone's surface normal.
fn cone(mesh: &mut MeshBuilder, f: &Frame) {
    let (base, apex) = (f.base(), f.apex());
    let (rb, ra) = (f.base_radius(), f.apex_radius());
    let axis = apex - base;
    let h = axis.length();
    let u = axis * (1.0 / h);
    // The frame is a rotation times a uniform scale: its x column is perpendicular to the axis.
    let e1 = (f.m.linear * V3::X).normalize();
    let e2 = u.cross(e1);
    let first = mesh.positions.len() as u32;
    for i in 0..CONE_SIDES {
        let (sin, cos) = (i as f64 * std::f64::consts::TAU / CONE_SIDES as f64).sin_cos();
        let w = e1 * cos + e2 * sin;
        // Perpendicular to both the slant (h u + (ra - rb) w) and the tangent around the axis.
        let n = w * h + u * (rb - ra);
        mesh.vertex(base + w * rb, Some(n));
        mesh.vertex(apex + w * ra, Some(n));
    }
    let n = CONE_SIDES as u32;
    for i in 0..n {
        let j = (i + 1) % n;
        let (b0, t0) = (first + 2 * i, first + 2 * i + 1);
        let (b1, t1) = (first + 2 * j, first + 2 * j + 1);
        mesh.quad(b0, b1, t1, t0);
    }
}

/// The golden ratio, of the icosahedron's vertices `(0, ±1, ±φ)` and their cyclic permutations.
const PHI: f64 = 1.618_033_988_749_895;

/// The icosahedron's vertices (before normalisation to the unit sphere).
const ICOSAHEDRON: [V3; 12] = [
    v3(-1.0, PHI, 0.0),
    v3(1.0, PHI, 0.0),
    v3(-1.0, -PHI, 0.0),
    v3(1.0, -PHI, 0.0),
    v3(0.0, -1.0, PHI),
    v3(0.0, 1.0, PHI),
    v3(0.0, -1.0, -PHI),
    v3(0.0, 1.0, -PHI),
    v3(PHI, 0.0, -1.0),
    v3(PHI, 0.0, 1.0),
    v3(-PHI, 0.0, -1.0),
    v3(-PHI, 0.0, 1.0),
];

/// Its faces, counter-clockwise seen from outside.
const ICOSAHEDRON_FACES: [[u32; 3]; 20] = [
    [0, 11, 5],
    [0, 5, 1],
    [0, 1, 7],
    [0, 7, 10],
    [0, 10, 11],
    [1, 5, 9],
    [5, 11, 4],
    [11, 10, 2],
    [10, 7, 6],
    [7, 1, 8],
    [3, 9, 4],
    [3, 4, 2],
    [3, 2, 6],
    [3, 6, 8],
    [3, 8, 9],
    [4, 9, 5],
    [2, 4, 11],
    [6, 2, 10],
    [8, 6, 7],
    [9, 8, 1],
];

/// The icosahedron inscribed in the sphere `(center, radius)`, with radial vertex normals.
fn icosahedron(mesh: &mut MeshBuilder, center: V3, radius: f64) {
    let first = mesh.positions.len() as u32;
    for v in ICOSAHEDRON {
        let n = v.normalize();
        mesh.vertex(center + n * radius, Some(n));
    }
    for [a, b, c] in ICOSAHEDRON_FACES {
        mesh.triangle(first + a, first + b, first + c);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn icosahedron_faces_point_outwards_and_cover_every_edge_twice() {
        let mut edges = std::collections::BTreeMap::new();
        for [a, b, c] in ICOSAHEDRON_FACES {
            let [p, q, r] = [a, b, c].map(|i| ICOSAHEDRON[i as usize]);
            let normal = (q - p).cross(r - p);
            assert!(
                normal.dot(p + q + r) > 0.0,
                "face {a} {b} {c} faces inwards"
            );
            for (x, y) in [(a, b), (b, c), (c, a)] {
                *edges.entry((x.min(y), x.max(y))).or_insert(0) += 1;
            }
        }
        assert_eq!(edges.len(), 30);
        assert!(edges.values().all(|&n| n == 2));
    }

    #[test]
    fn cone_triangles_face_outwards_and_normals_are_perpendicular_to_the_surface() {
        let f = frames(1)[1];
        let mut mesh = MeshBuilder::new(true);
        cone(&mut mesh, &f);
        assert_eq!(mesh.triangle_count(), 2 * CONE_SIDES);
        let (base, apex) = (f.base(), f.apex());
        let u = (apex - base).normalize();
        let normals = mesh.normals.as_ref().unwrap();
        for [a, b, c] in &mesh.triangles {
            let [p, q, r] = [*a, *b, *c].map(|i| mesh.positions[i as usize]);
            let centroid = (p + q + r) * (1.0 / 3.0);
            let foot = base + u * (centroid - base).dot(u);
            let geometric = (q - p).cross(r - p);
            assert!(geometric.dot(centroid - foot) > 0.0);
            // Each vertex normal is perpendicular to the slant line through that vertex.
            for i in [*a, *b, *c] {
                let k = (i / 2 * 2) as usize; // the base vertex of this vertex's slant line
                let slant = mesh.positions[k + 1] - mesh.positions[k];
                assert!(normals[i as usize].dot(slant).abs() < 1e-12);
            }
        }
    }
}
