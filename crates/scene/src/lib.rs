//! Plain scene description and its loaders (NFF, OBJ/MTL, glTF, PLY); no rendering.
//!
//! This crate owns [`Scene`] (camera, lights, materials, triangle meshes, spheres,
//! background) as plain data, and the loaders that fill it from files with errors that name the
//! file, the line or element, and what was expected.
//!
//! It must not know about accelerators, shading or image output.
//!
//! | extension | loader | camera and lights |
//! |---|---|---|
//! | `.nff` | [`nff`] (Eric Haines' Neutral File Format) | from the file |
//! | `.obj` (+ `.mtl`) | [`obj`] (Wavefront OBJ through `tobj`) | none: the renderer frames the model |
//! | `.gltf`, `.glb` | [`gltf`] (glTF 2.0 through the `gltf` crate's document model; Draco and meshopt compression decoded) | first perspective camera, `KHR_lights_punctual` lights |
//! | `.ply` | [`ply`] (Stanford PLY, ASCII and binary, own reader) | none: the renderer frames the model |
//!
//! [`load`] picks the loader by extension; [`load_with`] takes [`LoadOptions`].

use glam::{DVec3, Vec3};

mod error;
mod files;
#[cfg(test)]
mod fuzz;
pub mod gltf;
mod meshes;
pub mod nff;
pub mod obj;
pub mod ply;
mod textures;

pub use error::LoadError;
pub use textures::{
    decode_image, texture_transform, Filter, Texture, TextureRef, Wrap, IDENTITY_TRANSFORM,
    MAX_IMAGE_FILE_BYTES, MAX_TEXTURE_ALLOC, MAX_TEXTURE_EDGE,
};

/// Options of the loaders that read files a model references.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Read referenced files (glTF buffer and image URIs, OBJ `mtllib` and `map_Kd` files) even
    /// when they resolve outside the model's folder: absolute paths, `file://` URIs, `..` that
    /// climbs out of the folder, or symbolic links that lead out of it. Off by default, so that a
    /// model from elsewhere cannot make the loader read arbitrary files; a refused glTF buffer
    /// is [`LoadError::OutsideUri`], a refused `mtllib` a warning (default materials), a refused
    /// image a warning (the material's constant colour).
    pub allow_outside_uris: bool,
}

/// A pinhole camera as scene files describe it.
///
/// Positions and sizes are f64 throughout the scene description, so that a file's coordinates
/// reach the renderer as written (up to f64) and the renderer's precision decides what is lost;
/// colours and normals are f32.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub from: DVec3,
    pub at: DVec3,
    pub up: DVec3,
    /// Full field of view in degrees, measured vertically (NFF `angle`; square pixels).
    pub fov_y_deg: f64,
    /// Distance of the near plane (NFF `hither`); parsed, kept, and not used for clipping.
    pub hither: f64,
}

/// A light: where it is, what it emits, and which of two light models it follows ([`Falloff`]).
///
/// `color` is `None` when the file gives none: the renderer then chooses the intensity (the SPD
/// convention is white at 1/sqrt(number of lights)); photometric lights always give it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// The light's origin; not used by [`LightKind::Directional`] lights (zero there).
    pub position: DVec3,
    pub color: Option<Vec3>,
    pub kind: LightKind,
    pub falloff: Falloff,
}

impl Light {
    /// An NFF point light: Whitted's model, no falloff.
    pub fn whitted(position: DVec3, color: Option<Vec3>) -> Light {
        Light {
            position,
            color,
            kind: LightKind::Point,
            falloff: Falloff::Whitted,
        }
    }
}

/// The shape of a light's emission (`KHR_lights_punctual`'s light types).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Light in all directions from [`Light::position`].
    Point,
    /// Light from [`Light::position`] in a cone about the unit vector `direction` (the way the
    /// light shines): full within `inner_cone` radians of it, none beyond `outer_cone`, the
    /// extension's smooth falloff between (`0 <= inner_cone < outer_cone <= pi/2`).
    Spot {
        direction: DVec3,
        inner_cone: f64,
        outer_cone: f64,
    },
    /// Parallel light travelling along the unit vector `direction`, from infinitely far away.
    Directional { direction: DVec3 },
}

/// How a light's intensity reaches a surface, and what it means.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Falloff {
    /// NFF and Whitted's model (the SPD's and the peers' images): the colour arrives
    /// undiminished at any distance and is scaled by the renderer's `1/sqrt(n)` convention.
    Whitted,
    /// `KHR_lights_punctual`'s units: `color` is colour × intensity, in candela for point and
    /// spot lights (inverse-square falloff, cut off smoothly at `range` when given) and in lux
    /// for directional lights.
    Photometric { range: Option<f64> },
}

/// A Whitted material (NFF `f`): colour, diffuse weight, specular/mirror weight, Phong exponent,
/// transmittance and index of refraction.
///
/// A material with `transmittance > 0` is a transmitter: the tracer adds `transmittance` times
/// the radiance of the ray refracted into (or out of) it by Snell's law with `ior`, the index of
/// the material against the medium outside (air, 1). The loaders guarantee `ior > 0` (finite)
/// for transmitters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub color: Vec3,
    pub kd: f32,
    pub ks: f32,
    pub shine: f32,
    /// NFF `T`: the weight of the transmitted ray, as `ks` is the mirror ray's (0: opaque).
    pub transmittance: f32,
    /// Index of refraction of the material's inside against its outside (1: no bending).
    pub ior: f32,
    /// A texture multiplying `color` (glTF `baseColorTexture`, MTL `map_Kd`), sampled at the
    /// mesh's [`Mesh::uvs`]; `None` for a constant colour.
    pub texture: Option<TextureRef>,
}

impl Material {
    /// Whether the tracer sends a transmitted ray through surfaces of this material.
    #[inline]
    pub fn is_transmitter(&self) -> bool {
        self.transmittance > 0.0
    }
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
            texture: None,
        }
    }
}

/// An indexed triangle mesh with one material.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<DVec3>,
    /// Per-vertex shading normals, when the file has them (same length as `positions`).
    pub normals: Option<Vec<Vec3>>,
    /// Per-vertex linear RGB colours (glTF `COLOR_0`, PLY `red green blue`), multiplying the
    /// material's colour, when the file has them (same length as `positions`).
    pub colors: Option<Vec<Vec3>>,
    /// Per-vertex texture coordinates `(u, v)`, kept only when the mesh's material has a
    /// texture (same length as `positions`), so untextured meshes store none.
    pub uvs: Option<Vec<[f32; 2]>>,
    /// Vertex indices, three per triangle, all `< positions.len()`.
    pub triangles: Vec<[u32; 3]>,
    /// Index into [`Scene::materials`].
    pub material: u32,
}

/// An analytic sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereDesc {
    pub center: DVec3,
    pub radius: f64,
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
    /// Decoded images, each once, referenced by [`Material::texture`].
    pub textures: Vec<Texture>,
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
            textures: Vec::new(),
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

/// Loads a scene file, choosing the loader by extension (`.nff`, `.obj`, `.gltf`, `.glb`, `.ply`, in any
/// letter case), with the default [`LoadOptions`].
pub fn load(path: &std::path::Path) -> Result<Scene, LoadError> {
    load_with(path, &LoadOptions::default())
}

/// Loads a scene file, choosing the loader by extension, with `options`.
pub fn load_with(path: &std::path::Path, options: &LoadOptions) -> Result<Scene, LoadError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("nff") => nff::load(path),
        Some("obj") => obj::load(path, options),
        Some("gltf" | "glb") => gltf::load(path, options),
        Some("ply") => ply::load(path),
        _ => Err(LoadError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}
