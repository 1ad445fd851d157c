//! The paper's three test scenes (Table 1), generated procedurally and deterministically, and
//! two more of the SPD's, built around transmitters.
//!
//! Two are Eric Haines' Standard Procedural Databases (SPD), rebuilt from the facts in
//! `SPD-SCENES.md`: [`balls`] (the sphereflake) and [`tree`] (Aono & Kunii's recursive tree). The
//! third, [`ships`], is not an SPD scene; it is designed here to the paper's counts. [`gears`]
//! and [`mount`] are the SPD's scenes with glass (not in the paper), rebuilt from the facts of
//! their SPD 3.x generators for the refraction's ray counts.
//!
//! | scene | triangles | spheres | lights | generator |
//! |---|---:|---:|---:|---|
//! | ships | 1004 | 13 | 2 | [`ships()`] |
//! | tree | 180182 | 0 | 7 | [`tree`]`(`[`TREE_SIZE_FACTOR`]`)` |
//! | balls | 2 | 597871 | 3 | [`balls`]`(`[`BALLS_SIZE_FACTOR`]`)` |
//!
//! Everything is computed in `f64` and stored as f64 positions (f32 colours and normals); the same call gives the same [`Scene`]
//! (and so the same NFF bytes through [`scene::nff::write`]) on every run. The smaller size factors
//! of [`balls`] and [`tree`] follow SPD's formulas and keep tests quick. [`PAPER_SCENES`] lists
//! the three scenes with their Table 1 counts, for `cargo xtask scenes`, the tests and the benches.

use scene::{Camera, Light, Material, Mesh, Scene};

mod balls;
mod gears;
mod math;
mod mount;
mod ships;
mod tree;

pub use balls::{balls, balls_sphere_count, BALLS_SIZE_FACTOR, MAX_BALLS_SIZE_FACTOR};
pub use gears::{gear_triangle_count, gears, GEARS_SIZE_FACTOR, MAX_GEARS_SIZE_FACTOR};
pub use mount::{mount, MAX_MOUNT_SIZE_FACTOR, MOUNT_SIZE_FACTOR};
pub use ships::ships;
pub use tree::{
    tree, tree_branch_count, tree_branches, Branch, MAX_TREE_SIZE_FACTOR, TREE_SIZE_FACTOR,
    TREE_TRIANGLES_PER_BRANCH,
};

use math::V3;

/// The image size every generated scene asks for (`resolution` of its `v` block): the paper's
/// runs are 1024 × 1024 (SPD itself writes 512 × 512).
pub const RESOLUTION: u32 = 1024;

/// SPD's background colour (balls and tree).
const SPD_BACKGROUND: V3 = math::v3(0.078, 0.361, 0.753);

/// The figures of Table 1 for one scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Counts {
    pub triangles: usize,
    pub spheres: usize,
    pub lights: usize,
}

impl Counts {
    /// The counts of a scene as it is (after loading, triangles of all meshes).
    pub fn of(scene: &Scene) -> Counts {
        Counts {
            triangles: scene.triangle_count(),
            spheres: scene.spheres.len(),
            lights: scene.lights.len(),
        }
    }
}

impl std::fmt::Display for Counts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} triangles, {} spheres, {} lights",
            self.triangles, self.spheres, self.lights
        )
    }
}

/// One of the paper's test scenes: its name (file stem), Table 1's counts, its generator.
#[derive(Clone, Copy, Debug)]
pub struct PaperScene {
    pub name: &'static str,
    pub table1: Counts,
    generate: fn() -> Scene,
}

impl PaperScene {
    /// Generates the scene at the paper's size.
    pub fn generate(&self) -> Scene {
        (self.generate)()
    }

    /// The file the scene is written to: `<name>.nff`.
    pub fn file_name(&self) -> String {
        format!("{}.nff", self.name)
    }
}

fn paper_balls() -> Scene {
    balls(BALLS_SIZE_FACTOR)
}

fn paper_tree() -> Scene {
    tree(TREE_SIZE_FACTOR)
}

/// The three scenes of Table 1, in the table's order.
pub const PAPER_SCENES: [PaperScene; 3] = [
    PaperScene {
        name: "ships",
        table1: Counts {
            triangles: 1004,
            spheres: 13,
            lights: 2,
        },
        generate: ships,
    },
    PaperScene {
        name: "tree",
        table1: Counts {
            triangles: 180_182,
            spheres: 0,
            lights: 7,
        },
        generate: paper_tree,
    },
    PaperScene {
        name: "balls",
        table1: Counts {
            triangles: 2,
            spheres: 597_871,
            lights: 3,
        },
        generate: paper_balls,
    },
];

// ---------------------------------------------------------------------------------------------
// Shared construction helpers

/// An NFF material from its `f` numbers: `r g b Kd Ks Shine T ior`.
fn material(f: [f32; 8]) -> Material {
    Material {
        color: geometry::Vec3::new(f[0], f[1], f[2]),
        kd: f[3],
        ks: f[4],
        shine: f[5],
        transmittance: f[6],
        ior: f[7],
        texture: None,
    }
}

/// The Phong exponent SPD writes to NFF for a highlight that falls to half at `angle_deg`
/// degrees off the mirror direction, `ln(1/2) / ln(cos angle)`, and 100000 (a point) for 0.
fn phong_power(angle_deg: f64) -> f32 {
    if angle_deg > 0.0 {
        (0.5f64.ln() / angle_deg.to_radians().cos().ln()) as f32
    } else {
        100_000.0
    }
}

/// A scene with a camera (`v` block at [`RESOLUTION`]), background and lights without colour
/// (the renderer gives each `1/sqrt(n)`), and no primitives yet.
fn empty_scene(view: View, background: V3, lights: &[V3]) -> Scene {
    Scene {
        camera: Some(Camera {
            from: view.from.dvec(),
            at: view.at.dvec(),
            up: view.up.dvec(),
            fov_y_deg: view.angle_deg,
            hither: view.hither,
        }),
        resolution: Some((RESOLUTION, RESOLUTION)),
        background: background.f32(),
        lights: lights
            .iter()
            .map(|p| Light::whitted(p.dvec(), None))
            .collect(),
        ..Scene::default()
    }
}

/// An NFF viewpoint.
#[derive(Clone, Copy, Debug)]
struct View {
    from: V3,
    at: V3,
    up: V3,
    angle_deg: f64,
    hither: f64,
}

/// The square `|x|, |y| <= half` at height `z` as two triangles, facing up.
fn ground_square(half: f64, z: f64, material: u32) -> Mesh {
    let mut m = MeshBuilder::new(false);
    let c = [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
        .map(|(x, y)| m.vertex(math::v3(x * half, y * half, z), None));
    m.quad(c[0], c[1], c[2], c[3]);
    m.finish(material)
}

/// Collects the vertices and triangles of one [`Mesh`], in `f64` until [`MeshBuilder::finish`].
#[derive(Debug)]
struct MeshBuilder {
    positions: Vec<V3>,
    normals: Option<Vec<V3>>,
    triangles: Vec<[u32; 3]>,
}

impl MeshBuilder {
    /// An empty mesh; `smooth` meshes carry a normal per vertex.
    fn new(smooth: bool) -> Self {
        MeshBuilder {
            positions: Vec::new(),
            normals: smooth.then(Vec::new),
            triangles: Vec::new(),
        }
    }

    fn with_capacity(smooth: bool, vertices: usize, triangles: usize) -> Self {
        MeshBuilder {
            positions: Vec::with_capacity(vertices),
            normals: smooth.then(|| Vec::with_capacity(vertices)),
            triangles: Vec::with_capacity(triangles),
        }
    }

    /// Adds a vertex (its normal is used, and required, only by smooth meshes).
    fn vertex(&mut self, p: V3, normal: Option<V3>) -> u32 {
        let i = self.positions.len() as u32;
        self.positions.push(p);
        if let Some(n) = &mut self.normals {
            n.push(
                normal
                    .expect("a smooth mesh needs a normal per vertex")
                    .normalize(),
            );
        }
        i
    }

    fn triangle(&mut self, a: u32, b: u32, c: u32) {
        self.triangles.push([a, b, c]);
    }

    /// The quad `a b c d` (counter-clockwise seen from its front) as the triangles `abc`, `acd`.
    fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.triangle(a, b, c);
        self.triangle(a, c, d);
    }

    #[cfg(test)]
    fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Gives a mesh built without normals smooth vertex normals: the area-weighted mean of the
    /// normals of the triangles around each vertex (so only shared vertices are smoothed over).
    fn smoothed(mut self) -> Self {
        let mut sum = vec![math::v3(0.0, 0.0, 0.0); self.positions.len()];
        for &[a, b, c] in &self.triangles {
            let [p, q, r] = [a, b, c].map(|i| self.positions[i as usize]);
            let n = (q - p).cross(r - p);
            for i in [a, b, c] {
                sum[i as usize] = sum[i as usize] + n;
            }
        }
        self.normals = Some(sum.into_iter().map(V3::normalize).collect());
        self
    }

    fn finish(self, material: u32) -> Mesh {
        Mesh {
            positions: self.positions.iter().map(|p| p.dvec()).collect(),
            normals: self.normals.map(|n| n.iter().map(|v| v.f32()).collect()),
            colors: None,
            uvs: None,
            triangles: self.triangles,
            material,
        }
    }
}

#[cfg(test)]
mod tests;
