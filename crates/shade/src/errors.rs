//! Why a camera or a world cannot be set up: the same errors in both precisions.

use glam::DVec3;

/// Why a camera cannot be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    #[error("camera 'from' and 'at' coincide or are not finite (from {from:?}, at {at:?})")]
    NoViewDirection { from: DVec3, at: DVec3 },
    #[error("camera field of view {0} degrees is not in (0, 180)")]
    FieldOfView(f64),
    #[error("the scene's bounds {min:?}..{max:?} are too large to frame with a camera")]
    Unframable { min: DVec3, max: DVec3 },
    #[error("image size {width}x{height}: both must be positive")]
    ImageSize { width: u32, height: u32 },
}

/// Why a [`scene::Scene`] cannot become a [`World`](crate::World). Each variant names the offending element.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldError {
    #[error("mesh {mesh}: material {index} does not exist (the scene has {count} materials)")]
    MeshMaterial {
        mesh: usize,
        index: u32,
        count: usize,
    },
    #[error("sphere {sphere}: material {index} does not exist (the scene has {count} materials)")]
    SphereMaterial {
        sphere: usize,
        index: u32,
        count: usize,
    },
    #[error(
        "mesh {mesh}, triangle {triangle}: vertex {index} does not exist (the mesh has {count} vertices)"
    )]
    VertexIndex {
        mesh: usize,
        triangle: usize,
        index: u32,
        count: usize,
    },
    #[error("mesh {mesh}: {normals} normals for {positions} vertices")]
    NormalCount {
        mesh: usize,
        normals: usize,
        positions: usize,
    },
    #[error("mesh {mesh}: {count} {what} for {positions} vertices")]
    AttributeCount {
        mesh: usize,
        /// `vertex colours` or `texture coordinates`.
        what: &'static str,
        count: usize,
        positions: usize,
    },
    #[error(
        "material {material}: texture {index} does not exist (the scene has {count} textures)"
    )]
    MaterialTexture {
        material: usize,
        index: u32,
        count: usize,
    },
    #[error("{element}: a coordinate overflows the {precision} the world is built in")]
    Overflow {
        element: String,
        precision: &'static str,
    },
    #[error("{count} primitives are more than the {max} a world can index")]
    TooManyPrimitives { count: usize, max: usize },
}
