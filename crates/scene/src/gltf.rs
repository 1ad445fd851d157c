//! glTF 2.0 (`.gltf` JSON with external or `data:` buffers, and binary `.glb`), read through the
//! `gltf` crate's document model. Only the buffers the meshes use are loaded, and only the
//! images base-colour textures use are decoded (`gltf::import` is not used).
//!
//! # What is read
//! - The default scene (or the first, or without any scene all root nodes, with a warning), its
//!   node hierarchy depth first, with each node's matrix or translation/rotation/scale.
//! - Mesh primitives of mode triangles, triangle strip and triangle fan (strips and fans are
//!   converted), indexed or not; points and lines are skipped with a warning. Positions are
//!   transformed by the node's world matrix, normals by its inverse transpose (as the cofactor
//!   matrix, so that singular matrices do not fail) and normalised; a mirroring transform
//!   (negative determinant) flips the winding back. Triangles whose normals are missing or
//!   vanish are flat. Attributes may be floats or (normalised) integers (`KHR_mesh_quantization`),
//!   and sparse. One [`Mesh`](crate::Mesh) per material and kind, as for OBJ.
//! - Camera: the first node (in that depth-first order) with a perspective camera: `from` is the
//!   node's origin, the view direction its −Z axis, `up` its +Y axis (`at` is one unit, or
//!   `|from|` units when larger, along the view direction), `fov_y_deg` = `yfov` in degrees,
//!   `hither` = `znear`. The aspect ratio is not used (the image size is the renderer's choice).
//!   Orthographic cameras are skipped with a warning.
//! - Lights (`KHR_lights_punctual`), as the extension defines them, with
//!   [`Falloff::Photometric`](crate::Falloff) and `color × intensity` as
//!   [`Light::color`](crate::Light): point lights (candela) at their node's origin, spot lights
//!   (candela) there too, shining along the node's −Z axis with the cone angles clamped to
//!   `0 <= inner <= outer <= pi/2` (a warning when they were not), and directional lights (lux)
//!   travelling along the node's −Z axis. `range` is kept for point and spot lights; one that
//!   is not positive (some exporters write 0 for "none") is taken as no range, with a warning.
//!   A light whose node gives no finite position or direction is an error naming it.
//!
//! # glTF material → [`Material`]
//! With `m` = metallicFactor, `r` = roughnessFactor (clamped to 0..1) and `F0` the reflectance
//! of the dielectric part, 0.04, or with `KHR_materials_specular`
//! `0.04 × specularFactor × max(specularColorFactor)`:
//!
//! | Material | from |
//! |---|---|
//! | `color` | baseColorFactor RGB (alpha ignored) |
//! | `ks` (highlight and mirror weight) | `(1 − r) × (m + (1 − m) × F0)`: a smooth metal is a mirror, a rough one (the glTF default `m = r = 1`) is not |
//! | `kd` | `(1 − ks) (1 − t)` |
//! | `shine` | `2 / α² − 2` with `α = r²` (the Blinn–Phong exponent matching the GGX roughness), clamped to 1..10⁴ |
//! | `transmittance` | `(1 − ks) t`, with `t` = `KHR_materials_transmission`'s transmissionFactor (0 without) times `1 − m` (metal transmits nothing): the diffuse share becomes the transmitted one, as the extension says |
//! | `ior` | `KHR_materials_ior`'s ior, 1.5 without it (the extension's default), for a transmitter (`t > 0`); 1 otherwise |
//!
//! Primitives without a material get the glTF default material (white, `m = r = 1`: matte
//! white). The `baseColorTexture` (PNG or JPEG, with its sampler, `texCoord` set and
//! `KHR_texture_transform`) multiplies the base colour: [`Material::texture`](crate::Material::texture), its image in
//! [`Scene::textures`], decoded once however many materials use it, the primitive's
//! `TEXCOORD_n` in [`Mesh::uvs`](crate::Mesh::uvs); an image that cannot be read or decoded is
//! a warning naming it and the material, which keeps its constant colour. Other textures are
//! not sampled (one warning per scene); emission and alpha modes are ignored (a warning each).
//! `COLOR_0` (VEC3 or VEC4, floats or normalised unsigned bytes or shorts; alpha ignored)
//! becomes [`Mesh::colors`](crate::Mesh::colors), multiplying the base colour.
//!
//! # Hostile input
//! - A buffer URI that resolves outside the model's folder (absolute path, `file:` URI, `..`
//!   climbing out, a symbolic link leading out) is [`LoadError::OutsideUri`] unless
//!   [`LoadOptions::allow_outside_uris`]; other schemes (`http:`...) are refused.
//! - Sizes are checked before anything is allocated from them: a buffer's `byteLength` against the
//!   file, the GLB `BIN` chunk or the decoded `data:` URI; a buffer view against its buffer; an
//!   accessor's `offset + (count − 1) × stride + element size` against its buffer view;
//!   GLB chunk lengths against the file. An accessor without a buffer view (all zeros, or sparse)
//!   may have at most [`MAX_VIEWLESS_COUNT`] elements.
//! - The node hierarchy must be a tree: a node reached twice (a cycle or a shared child) is an
//!   error, so a hostile file cannot make the traversal loop or blow up.
//! - Every error names the file and the element: `GLB header`, `GLB chunk 1`, `buffer 0`,
//!   `buffer view 2`, `mesh 0 primitive 1 (accessor 3)`, `node 4`, `light 0`, or the JSON path of a
//!   validation error, e.g. `meshes[0].primitives[0].indices`; JSON syntax errors of a `.gltf` are
//!   [`LoadError::Parse`] with the line. Files that require an extension this loader cannot honour
//!   (e.g. `EXT_mesh_gpu_instancing`) are refused with its name.
//!
//! # Compressed geometry
//! `KHR_draco_mesh_compression` primitives are decoded by `draco-core` (module `draco`);
//! `EXT_meshopt_compression` / `KHR_meshopt_compression` buffer views by `meshopt` (module
//! `meshopt`, at most [`MAX_DECODED_VIEW`] bytes each). Decoding errors name the mesh, the
//! primitive and the buffer view.

use crate::files;
use crate::meshes::MeshSink;
use crate::{LoadError, LoadOptions, Scene};
use ::gltf::json;
use std::borrow::Cow;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use document::GLB_MAGIC;
pub use meshopt::MAX_DECODED_VIEW;

/// Largest element count of an accessor without a buffer view (its values are zeros or sparse
/// substitutions, so nothing in the file bounds its size).
pub const MAX_VIEWLESS_COUNT: usize = 1 << 22;

const WARN_NOT_TRIANGLES: &str = "primitives that are points or lines skipped";
const WARN_NO_POSITIONS: &str = "primitives without POSITION skipped";
const WARN_TRAILING_INDICES: &str =
    "a triangle list whose index count is not a multiple of 3: the trailing indices are ignored";
const WARN_TEXTURES: &str = "textures other than the base colour (metallic-roughness, normal, \
                             occlusion, emission, specular, transmission) are not sampled";
const WARN_NO_TEXCOORDS: &str =
    "primitives with a textured material but without its TEXCOORD set use the constant colour";
const WARN_DRACO_ATTRIBUTES: &str = "Draco-compressed primitives: vertex colours and texture \
                                     coordinates are not decoded (the constant colour is used)";
const WARN_EMISSION: &str = "emission of materials ignored";
const WARN_ALPHA: &str = "transparency (alpha modes) of materials ignored";
const WARN_SPOT_CONE: &str =
    "spot cone angles outside 0 <= inner <= outer <= pi/2 were clamped into that range";
const WARN_LIGHT_RANGE: &str =
    "a light range that is not a positive number was taken as no range (infinite)";
const WARN_ORTHOGRAPHIC: &str = "orthographic cameras skipped";
const WARN_SEVERAL_CAMERAS: &str = "several cameras: the first one is used";
const WARN_BAD_CAMERA: &str = "a camera with a degenerate transform or field of view was skipped";
const WARN_NO_SCENE: &str = "the file has no scene: all root nodes are loaded";
const WARN_SKINS: &str = "skins and morph targets ignored: meshes are loaded in their rest pose";
const WARN_GLB_TRAILING: &str = "bytes after the length the GLB header gives were ignored";

/// Loads a `.gltf` or `.glb` file (see the [module](self) docs).
pub fn load(path: &Path, options: &LoadOptions) -> Result<Scene, LoadError> {
    let bytes = std::fs::read(path).map_err(|source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&bytes, path, options)
}

/// Parses the bytes of a glTF file: binary glTF when they start with the GLB magic `glTF` (and
/// required to when `path` ends in `.glb`), else JSON. `path` names the file in errors, and its
/// folder is where relative buffer URIs resolve.
///
/// ```
/// // One triangle in a data: URI buffer: three float VEC3 positions, (0,0,0) (1,0,0) (0,1,0).
/// let b64 = "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA";
/// let json = format!(r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],
///   "nodes":[{{"mesh":0,"translation":[0,0,5]}}],
///   "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
///   "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}}],
///   "bufferViews":[{{"buffer":0,"byteLength":36}}],
///   "buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,{b64}"}}]}}"#);
/// let s = scene::gltf::parse(json.as_bytes(), "t.gltf".as_ref(), &Default::default()).unwrap();
/// assert_eq!(s.triangle_count(), 1);
/// assert_eq!(s.meshes[0].positions[1], glam::DVec3::new(1.0, 0.0, 5.0));
/// ```
pub fn parse(bytes: &[u8], path: &Path, options: &LoadOptions) -> Result<Scene, LoadError> {
    let mut warnings = Vec::new();
    let is_glb_name = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    let (json_bytes, bin) = if bytes.starts_with(GLB_MAGIC) {
        let (json, bin, trailing) = document::split_glb(bytes, path)?;
        if trailing {
            warn(&mut warnings, WARN_GLB_TRAILING);
        }
        (json, bin)
    } else if is_glb_name {
        let found = if bytes.is_empty() {
            "the file is empty".to_owned()
        } else if bytes.len() < 4 {
            format!("the file has only {} bytes", bytes.len())
        } else if bytes.trim_ascii_start().starts_with(b"{") {
            "it looks like glTF JSON: name it .gltf".to_owned()
        } else {
            format!("it starts with {:?}", String::from_utf8_lossy(&bytes[..4]))
        };
        return Err(LoadError::element(
            path,
            "GLB header",
            format!("not a binary glTF file: it does not start with the magic \"glTF\" ({found})"),
        ));
    } else {
        (bytes, None)
    };
    let root: json::Root = match json::deserialize::from_slice(json_bytes) {
        Ok(root) => root,
        Err(e) if bin.is_some() || bytes.starts_with(GLB_MAGIC) => {
            return Err(LoadError::element(
                path,
                "GLB JSON chunk",
                format!("invalid glTF JSON: {e}"),
            ))
        }
        Err(e) => {
            return Err(LoadError::Parse {
                path: path.to_path_buf(),
                line: e.line().max(1),
                message: format!("invalid glTF JSON: {e}"),
            })
        }
    };
    let doc = document::validate(root, path)?;
    let mut loader = Loader {
        doc: &doc,
        path,
        dir: files::model_dir(path),
        allow_outside: options.allow_outside_uris,
        bin,
        buffers: vec![None; doc.buffers().len()],
        decoded_views: HashMap::new(),
        sink: MeshSink::default(),
        scene: Scene::default(),
        materials: HashMap::new(),
        images: HashMap::new(),
        warnings,
    };
    // The gltf crate's accessors unwrap what its validation checked; should a hostile file still
    // reach one of those unwraps, the panic becomes an error (last resort, never seen in the
    // property tests).
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| loader.run())) {
        Ok(result) => result?,
        Err(_) => {
            return Err(LoadError::element(
                path,
                "document",
                "the gltf crate panicked while reading this input",
            ))
        }
    }
    Ok(loader.scene)
}

fn warn(warnings: &mut Vec<String>, message: &str) {
    if !warnings.iter().any(|w| w == message) {
        warnings.push(message.to_owned());
    }
}

/// Clamps to 0..1 (NaN, impossible from JSON, to 0).
fn unit(x: f32) -> f32 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(0.0, 1.0)
    }
}

struct Loader<'a> {
    doc: &'a ::gltf::Document,
    path: &'a Path,
    dir: PathBuf,
    allow_outside: bool,
    bin: Option<&'a [u8]>,
    /// Buffers loaded so far (each truncated to its byteLength).
    buffers: Vec<Option<Cow<'a, [u8]>>>,
    /// Meshopt-compressed buffer views decoded so far, by view index.
    decoded_views: HashMap<usize, Vec<u8>>,
    sink: MeshSink,
    scene: Scene,
    /// glTF material index (None: the default material) → index in `scene.materials`.
    materials: HashMap<Option<usize>, u32>,
    /// glTF image index → index in `scene.textures` (`None`: it could not be used).
    images: HashMap<usize, Option<u32>>,
    warnings: Vec<String>,
}

impl<'a> Loader<'a> {
    fn err(&self, element: impl Into<String>, message: impl Into<String>) -> LoadError {
        LoadError::element(self.path, element, message)
    }

    fn warn(&mut self, message: &str) {
        warn(&mut self.warnings, message);
    }
}

mod accessors;
mod buffers;
mod cameras_lights;
mod document;
mod draco;
mod materials;
mod meshopt;
mod nodes;
mod primitives;
mod textures;

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_compressed;
#[cfg(test)]
mod tests_lights;
#[cfg(test)]
pub(crate) mod tests_textures;
