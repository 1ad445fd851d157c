//! Plain scene description and its loaders (NFF, OBJ/MTL, glTF); no rendering.
//!
//! This crate owns [`Scene`] (camera, point lights, materials, triangle meshes, spheres,
//! background) as plain data, and the loaders that fill it from files with errors that name the
//! file, the line or element, and what was expected.
//!
//! It must not know about accelerators, shading or image output.

use glam::Vec3;

mod error;
pub mod nff;

pub use error::LoadError;

/// A pinhole camera as scene files describe it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub from: Vec3,
    pub at: Vec3,
    pub up: Vec3,
    /// Full field of view in degrees, measured vertically (NFF `angle`; square pixels).
    pub fov_y_deg: f32,
    /// Distance of the near plane (NFF `hither`); parsed, kept, and not used for clipping.
    pub hither: f32,
}

/// A point light. `color` is `None` when the file gives none: the renderer then chooses the
/// intensity (the SPD convention is white at 1/sqrt(number of lights)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    pub position: Vec3,
    pub color: Option<Vec3>,
}

/// A Whitted material (NFF `f`): colour, diffuse weight, specular/mirror weight, Phong exponent.
/// `transmittance` and `ior` are kept as read; the tracer reflects only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub color: Vec3,
    pub kd: f32,
    pub ks: f32,
    pub shine: f32,
    pub transmittance: f32,
    pub ior: f32,
}

impl Default for Material {
    /// A matte grey, the material of primitives that precede any `f` statement.
    fn default() -> Self {
        Material {
            color: Vec3::splat(0.8),
            kd: 1.0,
            ks: 0.0,
            shine: 0.0,
            transmittance: 0.0,
            ior: 1.0,
        }
    }
}

/// An indexed triangle mesh with one material.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    /// Per-vertex shading normals, when the file has them (same length as `positions`).
    pub normals: Option<Vec<Vec3>>,
    /// Vertex indices, three per triangle, all `< positions.len()`.
    pub triangles: Vec<[u32; 3]>,
    /// Index into [`Scene::materials`].
    pub material: u32,
}

/// An analytic sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereDesc {
    pub center: Vec3,
    pub radius: f32,
    /// Index into [`Scene::materials`].
    pub material: u32,
}

/// A whole scene as plain data.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// `None` for formats without a camera (OBJ): the renderer frames the scene.
    pub camera: Option<Camera>,
    /// Image size the file asks for (NFF `resolution`), if any.
    pub resolution: Option<(u32, u32)>,
    pub background: Vec3,
    pub lights: Vec<Light>,
    pub materials: Vec<Material>,
    pub meshes: Vec<Mesh>,
    pub spheres: Vec<SphereDesc>,
    /// Non-fatal remarks of the loader (ignored statements, skipped features), one per kind.
    pub warnings: Vec<String>,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            camera: None,
            resolution: None,
            background: Vec3::ZERO,
            lights: Vec::new(),
            materials: Vec::new(),
            meshes: Vec::new(),
            spheres: Vec::new(),
            warnings: Vec::new(),
        }
    }
}

impl Scene {
    /// Total number of triangles over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangles.len()).sum()
    }

    /// True when the scene has no primitive at all.
    pub fn is_empty(&self) -> bool {
        self.triangle_count() == 0 && self.spheres.is_empty()
    }
}

/// Loads a scene file, choosing the loader by extension (`.nff` for now).
pub fn load(path: &std::path::Path) -> Result<Scene, LoadError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("nff") => nff::load(path),
        _ => Err(LoadError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}
