//! glTF 2.0 (`.gltf` JSON with external or `data:` buffers, and binary `.glb`), read through the
//! `gltf` crate's document model. Only the buffers the meshes use are loaded; images are never
//! decoded (`gltf::import` is not used).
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
//! - Lights (`KHR_lights_punctual`): point lights at their node's origin with
//!   `color × intensity` as [`Light::color`] (glTF intensities are physical, in candela; they are
//!   passed on as they are). Spot lights become point lights (warning: no cone). Directional
//!   lights become point lights far away against their direction: at the centre of the scene's
//!   bounding box minus [`DIRECTIONAL_DISTANCE`] bounding-box radii along the light's direction
//!   (the node's −Z axis), colour × intensity (lux) unchanged, with a warning.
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
//! | `kd` | `1 − ks` |
//! | `shine` | `2 / α² − 2` with `α = r²` (the Blinn–Phong exponent matching the GGX roughness), clamped to 1..10⁴ |
//! | `transmittance`, `ior` | 0 and 1 |
//!
//! Primitives without a material get the glTF default material (white, `m = r = 1`: matte
//! white). Textures are not sampled (one warning per scene); emission and alpha modes are
//! ignored (a warning each).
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
//!   (e.g. `KHR_draco_mesh_compression`) are refused with its name.

use crate::files;
use crate::meshes::MeshSink;
use crate::{Camera, Light, LoadError, LoadOptions, Material, Scene};
use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::json;
use ::gltf::mesh::{Mode, Semantic};
use glam::{DMat3, DMat4, DQuat, DVec3, Vec3};
use std::borrow::Cow;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Distance of the point light standing in for a directional light, in bounding-box radii of the
/// scene (from the centre of the box).
pub const DIRECTIONAL_DISTANCE: f32 = 100.0;

/// Largest element count of an accessor without a buffer view (its values are zeros or sparse
/// substitutions, so nothing in the file bounds its size).
pub const MAX_VIEWLESS_COUNT: usize = 1 << 22;

/// Extensions a file may require: read, or safe to approximate (materials; textures are not
/// sampled anyway).
const REQUIRED_OK: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_specular",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
    "KHR_texture_basisu",
    "EXT_texture_webp",
];

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

const WARN_NOT_TRIANGLES: &str = "primitives that are points or lines skipped";
const WARN_NO_POSITIONS: &str = "primitives without POSITION skipped";
const WARN_TRAILING_INDICES: &str =
    "a triangle list whose index count is not a multiple of 3: the trailing indices are ignored";
const WARN_TEXTURES: &str = "textures are not sampled: materials use their constant factors";
const WARN_EMISSION: &str = "emission of materials ignored";
const WARN_ALPHA: &str = "transparency (alpha modes) of materials ignored";
const WARN_SPOT: &str = "spot lights are loaded as point lights (no cone)";
const WARN_DIRECTIONAL: &str =
    "directional lights are loaded as far point lights against their direction";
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
        let (json, bin, trailing) = split_glb(bytes, path)?;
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
    let doc = validate(root, path)?;
    let mut loader = Loader {
        doc: &doc,
        path,
        dir: files::model_dir(path),
        allow_outside: options.allow_outside_uris,
        bin,
        buffers: vec![None; doc.buffers().len()],
        sink: MeshSink::default(),
        scene: Scene::default(),
        materials: HashMap::new(),
        directional: Vec::new(),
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

/// The JSON chunk, the BIN chunk if any, and whether bytes follow the length in the header.
type GlbParts<'a> = (&'a [u8], Option<&'a [u8]>, bool);

/// Splits a GLB file into its chunks, checking every length against the file.
fn split_glb<'a>(bytes: &'a [u8], path: &Path) -> Result<GlbParts<'a>, LoadError> {
    let header = |m: String| LoadError::element(path, "GLB header", m);
    let word = |at: usize| -> Option<u32> {
        let b = bytes.get(at..at.checked_add(4)?)?;
        Some(u32::from_le_bytes(<[u8; 4]>::try_from(b).ok()?))
    };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err(header(format!(
            "truncated: the file has {} bytes, a GLB header 12",
            bytes.len()
        )));
    };
    if version != 2 {
        return Err(header(format!(
            "GLB version {version}: only version 2 is supported"
        )));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(header(format!(
            "truncated file: the header gives a length of {length} bytes, the file has {}",
            bytes.len()
        )));
    }
    if length < 12 {
        return Err(header(format!(
            "the header gives a length of {length} bytes, less than the header itself"
        )));
    }
    let mut json = None;
    let mut bin = None;
    let mut at = 12usize;
    let mut index = 0usize;
    while at < length {
        let chunk = |m: String| LoadError::element(path, format!("GLB chunk {index}"), m);
        let (Some(len), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(chunk(format!(
                "truncated chunk header at byte {at} (the file has {length} bytes)"
            )));
        };
        let start = at + 8;
        let end = start.checked_add(len as usize).filter(|&e| e <= length);
        let Some(end) = end else {
            return Err(chunk(format!(
                "the chunk gives a length of {len} bytes, only {} remain in the file (truncated?)",
                length.saturating_sub(start)
            )));
        };
        let data = &bytes[start..end];
        match (index, kind) {
            (0, CHUNK_JSON) => json = Some(data),
            (0, _) => {
                let m = format!("the first chunk must be JSON (type 0x{CHUNK_JSON:08X})");
                return Err(chunk(format!("{m}, found type 0x{kind:08X}")));
            }
            (_, CHUNK_BIN) if bin.is_none() => bin = Some(data),
            _ => {} // unknown chunks are skipped, as the format says
        }
        at = end;
        index += 1;
    }
    let Some(json) = json else {
        return Err(header("the file has no JSON chunk".to_owned()));
    };
    Ok((json, bin, length < bytes.len()))
}

/// Checks required extensions, then the `gltf` crate's validation (indices in range, required
/// fields), except for the required extensions accepted here and the `min`/`max` that POSITION
/// accessors should have (not needed: tolerated when missing).
fn validate(root: json::Root, path: &Path) -> Result<::gltf::Document, LoadError> {
    for name in &root.extensions_required {
        if !REQUIRED_OK.contains(&name.as_str()) && !name.starts_with("KHR_materials_") {
            let what = match name.as_str() {
                "KHR_draco_mesh_compression" => " (Draco-compressed geometry)",
                "EXT_meshopt_compression" => " (meshoptimizer-compressed buffers)",
                _ => "",
            };
            return Err(LoadError::element(
                path,
                "extensionsRequired",
                format!(
                    "the file requires the extension {name}{what}, which this loader does not support"
                ),
            ));
        }
    }
    // gltf-json 1.4.1 indexes the accessors with the POSITION index before checking it is in
    // range (a panic on hostile input): checked here first, for every attribute.
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (j, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &prim.attributes {
                if index.value() >= root.accessors.len() {
                    let name = match semantic {
                        json::validation::Checked::Valid(s) => s.to_string(),
                        json::validation::Checked::Invalid => "?".to_owned(),
                    };
                    return Err(LoadError::element(
                        path,
                        format!("meshes[{m}].primitives[{j}].attributes[\"{name}\"]"),
                        format!(
                            "accessor {} is out of range ({} accessors)",
                            index.value(),
                            root.accessors.len()
                        ),
                    ));
                }
            }
        }
    }
    use json::validation::Validate;
    let mut errors = Vec::new();
    let mut report = |p: &dyn Fn() -> json::Path, e: json::validation::Error| {
        let p = p();
        let accepted_extension = matches!(e, json::validation::Error::Unsupported)
            && p.as_str().starts_with("extensionsRequired");
        // POSITION accessors must have min and max; the bounds are computed here instead.
        let bounds = matches!(e, json::validation::Error::Missing)
            && (p.as_str().ends_with(".min") || p.as_str().ends_with(".max"));
        if !accepted_extension && !bounds {
            errors.push((p, e));
        }
    };
    // Last resort against other panics of the validation on hostile input: an error, not a crash.
    let validated = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        root.validate(&root, json::Path::new, &mut report)
    }));
    if validated.is_err() {
        return Err(LoadError::element(
            path,
            "document",
            "the glTF validation (gltf crate) panicked on this input",
        ));
    }
    if let Some((p, e)) = errors.first() {
        use json::validation::Error as E;
        let what = match e {
            E::IndexOutOfBounds => "index out of range",
            E::Invalid => "invalid value",
            E::Missing => "missing",
            E::Oversize => "too large",
            E::Unsupported => "not supported",
        };
        let more = match errors.len() {
            1 => String::new(),
            n => format!(" (and {} more problems)", n - 1),
        };
        return Err(LoadError::element(
            path,
            p.as_str(),
            format!("{what}{more}"),
        ));
    }
    Ok(::gltf::Document::from_json_without_validation(root))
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
    sink: MeshSink,
    scene: Scene,
    /// glTF material index (None: the default material) → index in `scene.materials`.
    materials: HashMap<Option<usize>, u32>,
    /// Directional lights: direction of travel and colour, placed once the bounds are known.
    directional: Vec<(DVec3, Vec3)>,
    warnings: Vec<String>,
}

impl<'a> Loader<'a> {
    fn err(&self, element: impl Into<String>, message: impl Into<String>) -> LoadError {
        LoadError::element(self.path, element, message)
    }

    fn warn(&mut self, message: &str) {
        warn(&mut self.warnings, message);
    }

    fn run(&mut self) -> Result<(), LoadError> {
        let doc = self.doc;
        let roots: Vec<::gltf::Node<'a>> = match doc.default_scene().or_else(|| doc.scenes().next())
        {
            Some(s) => s.nodes().collect(),
            None => {
                let mut child = vec![false; doc.nodes().len()];
                for n in doc.nodes() {
                    for c in n.children() {
                        child[c.index()] = true;
                    }
                }
                if doc.nodes().len() > 0 {
                    self.warn(WARN_NO_SCENE);
                }
                doc.nodes().filter(|n| !child[n.index()]).collect()
            }
        };
        let mut visited = vec![false; doc.nodes().len()];
        let mut stack: Vec<(::gltf::Node<'a>, DMat4)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, DMat4::IDENTITY))
            .collect();
        while let Some((node, parent)) = stack.pop() {
            let i = node.index();
            let element = || format!("node {i}");
            if visited[i] {
                return Err(self.err(
                    element(),
                    "reached a second time: the node hierarchy must be a tree \
                     (no cycles, no node with two parents)",
                ));
            }
            visited[i] = true;
            let world = parent * self.local_matrix(&node)?;
            if !world.is_finite() {
                return Err(self.err(element(), "the world transform is not finite"));
            }
            if node.skin().is_some() {
                self.warn(WARN_SKINS);
            }
            if let Some(mesh) = node.mesh() {
                for prim in mesh.primitives() {
                    self.primitive(i, &world, &mesh, &prim)?;
                }
            }
            if let Some(camera) = node.camera() {
                self.camera(&camera, &world);
            }
            if let Some(light) = node.light() {
                self.light(i, &light, &world)?;
            }
            let children: Vec<_> = node.children().collect();
            stack.extend(children.into_iter().rev().map(|c| (c, world)));
        }
        self.scene.meshes = std::mem::take(&mut self.sink.meshes);
        if self.scene.is_empty() {
            return Err(LoadError::Empty {
                path: self.path.to_path_buf(),
            });
        }
        self.place_directional_lights();
        self.scene.warnings = std::mem::take(&mut self.warnings);
        Ok(())
    }

    fn local_matrix(&self, node: &::gltf::Node<'_>) -> Result<DMat4, LoadError> {
        let f = |v: [f32; 3]| DVec3::new(v[0].into(), v[1].into(), v[2].into());
        let m = match node.transform() {
            ::gltf::scene::Transform::Matrix { matrix } => {
                DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from)))
            }
            ::gltf::scene::Transform::Decomposed {
                translation,
                rotation,
                scale,
            } => {
                let q = DQuat::from_array(rotation.map(f64::from));
                let len = q.length();
                if !(len > 0.0 && len.is_finite()) {
                    return Err(self.err(
                        format!("node {}", node.index()),
                        format!("the rotation {rotation:?} is not a usable quaternion"),
                    ));
                }
                DMat4::from_scale_rotation_translation(f(scale), q / len, f(translation))
            }
        };
        if !m.is_finite() {
            return Err(self.err(
                format!("node {}", node.index()),
                "the transform has numbers that are not finite",
            ));
        }
        Ok(m)
    }

    // -----------------------------------------------------------------------------------------
    // Buffers and accessors

    /// Loads buffer `b` if not yet loaded.
    fn ensure_buffer(&mut self, b: &::gltf::Buffer<'_>) -> Result<(), LoadError> {
        let i = b.index();
        if self.buffers.get(i).is_some_and(Option::is_some) {
            return Ok(());
        }
        let element = format!("buffer {i}");
        let want = b.length();
        let data: Cow<'a, [u8]> = match b.source() {
            ::gltf::buffer::Source::Bin => match self.bin {
                Some(bin) => Cow::Borrowed(bin),
                None => {
                    return Err(self.err(
                        element,
                        "has no URI, and the file has no GLB BIN chunk to stand for it",
                    ))
                }
            },
            ::gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    Cow::Owned(decode_data_uri(rest).map_err(|m| self.err(&element, m))?)
                } else {
                    let file = self.external(uri, &element)?;
                    let want64 = u64::try_from(want).unwrap_or(u64::MAX);
                    Cow::Owned(
                        files::read_regular(&file, Some(want64), 0)
                            .map_err(|m| self.err(&element, format!("cannot read {uri:?}: {m}")))?,
                    )
                }
            }
        };
        if data.len() < want {
            return Err(self.err(
                element,
                format!(
                    "byteLength is {want}, but its data has only {} bytes (truncated?)",
                    data.len()
                ),
            ));
        }
        let data = match data {
            Cow::Borrowed(d) => Cow::Borrowed(&d[..want]),
            Cow::Owned(mut d) => {
                d.truncate(want);
                Cow::Owned(d)
            }
        };
        if let Some(slot) = self.buffers.get_mut(i) {
            *slot = Some(data);
        }
        Ok(())
    }

    fn buffer_data(&self, i: usize) -> &[u8] {
        self.buffers
            .get(i)
            .and_then(|b| b.as_deref())
            .unwrap_or(&[])
    }

    /// Where an external buffer URI points, if it may be read.
    fn external(&self, uri: &str, element: &str) -> Result<PathBuf, LoadError> {
        let outside = || LoadError::OutsideUri {
            path: self.path.to_path_buf(),
            element: element.to_owned(),
            uri: uri.to_owned(),
        };
        let decoded = percent_decode(uri).ok_or_else(|| {
            self.err(
                element,
                format!("{uri:?} is not a valid URI (bad % escape, or not UTF-8)"),
            )
        })?;
        let reference = match uri_scheme(&decoded) {
            Some(s) if s.eq_ignore_ascii_case("file") => {
                let rest = &decoded[5..];
                let file = match rest.strip_prefix("//") {
                    Some(r) => {
                        let host_end = r.find('/').unwrap_or(r.len());
                        let host = &r[..host_end];
                        if !host.is_empty() && !host.eq_ignore_ascii_case("localhost") {
                            return Err(
                                self.err(element, format!("{uri:?} names another host: not read"))
                            );
                        }
                        &r[host_end..]
                    }
                    None => rest,
                };
                if !self.allow_outside {
                    return Err(outside());
                }
                PathBuf::from(file)
            }
            // A Windows drive letter (`C:/...`): an absolute path.
            Some(s) if s.len() == 1 => {
                if !self.allow_outside {
                    return Err(outside());
                }
                PathBuf::from(decoded)
            }
            Some(s) => {
                return Err(self.err(
                    element,
                    format!(
                        "URI scheme {s:?} is not supported: buffers are read from relative paths, \
                         file: and data: URIs"
                    ),
                ))
            }
            None => PathBuf::from(decoded),
        };
        files::resolve(&self.dir, &reference, self.allow_outside).map_err(|_| outside())
    }

    /// The components of accessor `a` as f64 (integers converted, normalised ones mapped to
    /// −1..1 or 0..1), `count × multiplicity` of them, with every size checked first.
    fn components(
        &mut self,
        a: &::gltf::Accessor<'_>,
        context: &str,
    ) -> Result<Vec<f64>, LoadError> {
        let element = format!("{context} (accessor {})", a.index());
        let n = a.dimensions().multiplicity();
        let ty = a.data_type();
        let csize = ty.size();
        let esize = csize * n;
        let count = a.count();
        let normalized = a.normalized();
        let mut out: Vec<f64>;
        match a.view() {
            Some(view) => {
                let stride = view.stride().unwrap_or(esize);
                if stride < esize {
                    return Err(self.err(
                        element,
                        format!(
                            "buffer view {} has a byteStride of {stride}, less than one element \
                             ({esize} bytes)",
                            view.index()
                        ),
                    ));
                }
                let need = match count {
                    0 => Some(0),
                    c => (c - 1)
                        .checked_mul(stride)
                        .and_then(|x| x.checked_add(esize))
                        .and_then(|x| x.checked_add(a.offset())),
                };
                if need.is_none_or(|need| need > view.length()) {
                    return Err(self.err(
                        element,
                        format!(
                            "count {count} × stride {stride} from offset {} needs {} bytes, but \
                             buffer view {} has {}",
                            a.offset(),
                            need.map_or("more than 2^64".to_owned(), |x| x.to_string()),
                            view.index(),
                            view.length()
                        ),
                    ));
                }
                self.load_view(&view)?;
                let bytes = self.view_slice(&view)?;
                out = Vec::with_capacity(count * n);
                for e in 0..count {
                    let base = a.offset() + e * stride;
                    for c in 0..n {
                        let at = base + c * csize;
                        let Some(b) = bytes.get(at..at + csize) else {
                            return Err(self.err(element, "element outside its buffer view"));
                        };
                        out.push(component(ty, b, normalized));
                    }
                }
            }
            None => {
                if count > MAX_VIEWLESS_COUNT {
                    return Err(self.err(
                        element,
                        format!(
                            "count {count} without a buffer view: at most {MAX_VIEWLESS_COUNT} \
                             are accepted"
                        ),
                    ));
                }
                out = vec![0.0; count * n];
            }
        }
        if let Some(sparse) = self
            .doc
            .as_json()
            .accessors
            .get(a.index())
            .and_then(|j| j.sparse.as_ref())
        {
            self.apply_sparse(sparse, &element, count, ty, n, normalized, &mut out)?;
        }
        Ok(out)
    }

    /// Loads the buffer of a view when needed.
    fn load_view(&mut self, view: &::gltf::buffer::View<'_>) -> Result<(), LoadError> {
        self.ensure_buffer(&view.buffer())
    }

    /// The bytes of a buffer view (after [`Self::load_view`]), checked against its buffer.
    fn view_slice(&self, view: &::gltf::buffer::View<'_>) -> Result<&[u8], LoadError> {
        let buffer = view.buffer();
        let data = self.buffer_data(buffer.index());
        let end = view.offset().checked_add(view.length());
        match end.and_then(|end| data.get(view.offset()..end)) {
            Some(bytes) => Ok(bytes),
            None => Err(self.err(
                format!("buffer view {}", view.index()),
                format!(
                    "offset {} + length {} exceeds buffer {} ({} bytes)",
                    view.offset(),
                    view.length(),
                    buffer.index(),
                    data.len()
                ),
            )),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn apply_sparse(
        &mut self,
        sparse: &json::accessor::sparse::Sparse,
        element: &str,
        count: usize,
        ty: DataType,
        n: usize,
        normalized: bool,
        out: &mut [f64],
    ) -> Result<(), LoadError> {
        let doc = self.doc;
        let k = usize::try_from(sparse.count.0).unwrap_or(usize::MAX);
        if k > count {
            return Err(self.err(
                element,
                format!("sparse count {k} exceeds the accessor's count {count}"),
            ));
        }
        let itype = match sparse.indices.component_type {
            json::validation::Checked::Valid(json::accessor::IndexComponentType(t))
                if matches!(t, DataType::U8 | DataType::U16 | DataType::U32) =>
            {
                t
            }
            _ => {
                return Err(self.err(
                    element,
                    "sparse indices must be unsigned bytes, shorts or ints",
                ))
            }
        };
        let view_of = |index: usize| doc.views().nth(index);
        let (Some(iview), Some(vview)) = (
            view_of(sparse.indices.buffer_view.value()),
            view_of(sparse.values.buffer_view.value()),
        ) else {
            return Err(self.err(element, "sparse buffer view out of range"));
        };
        let ioff = usize::try_from(sparse.indices.byte_offset.0).unwrap_or(usize::MAX);
        let voff = usize::try_from(sparse.values.byte_offset.0).unwrap_or(usize::MAX);
        let isize_ = itype.size();
        let esize = ty.size() * n;
        let fits = |off: usize, size: usize, len: usize| {
            k.checked_mul(size)
                .and_then(|x| x.checked_add(off))
                .is_some_and(|x| x <= len)
        };
        if !fits(ioff, isize_, iview.length()) || !fits(voff, esize, vview.length()) {
            return Err(self.err(
                element,
                format!("sparse count {k} does not fit in its index or value buffer view"),
            ));
        }
        let indices: Vec<usize> = {
            self.load_view(&iview)?;
            let bytes = self.view_slice(&iview)?;
            let mut v = Vec::with_capacity(k);
            for j in 0..k {
                let at = ioff + j * isize_;
                let Some(b) = bytes.get(at..at + isize_) else {
                    return Err(self.err(element, "sparse index outside its buffer view"));
                };
                v.push(component(itype, b, false) as usize);
            }
            v
        };
        let values: Vec<f64> = {
            self.load_view(&vview)?;
            let bytes = self.view_slice(&vview)?;
            let csize = ty.size();
            let mut v = Vec::with_capacity(k * n);
            for j in 0..k * n {
                let at = voff + j * csize;
                let Some(b) = bytes.get(at..at + csize) else {
                    return Err(self.err(element, "sparse value outside its buffer view"));
                };
                v.push(component(ty, b, normalized));
            }
            v
        };
        for (j, &idx) in indices.iter().enumerate() {
            if idx >= count {
                return Err(self.err(
                    element,
                    format!("sparse index {idx} is out of range for {count} elements"),
                ));
            }
            out[idx * n..idx * n + n].copy_from_slice(&values[j * n..j * n + n]);
        }
        Ok(())
    }

    fn vec3s(
        &mut self,
        a: &::gltf::Accessor<'_>,
        context: &str,
        semantic: &str,
    ) -> Result<Vec<DVec3>, LoadError> {
        if a.dimensions() != Dimensions::Vec3 {
            return Err(self.err(
                format!("{context} (accessor {})", a.index()),
                format!("{semantic} must be VEC3, found {:?}", a.dimensions()),
            ));
        }
        let c = self.components(a, context)?;
        let v: Vec<DVec3> = c
            .chunks_exact(3)
            .map(|c| DVec3::new(c[0], c[1], c[2]))
            .collect();
        if let Some(i) = v.iter().position(|p| !p.is_finite()) {
            return Err(self.err(
                format!("{context} (accessor {}) vertex {i}", a.index()),
                format!("{semantic} {} is not finite", v[i]),
            ));
        }
        Ok(v)
    }

    // -----------------------------------------------------------------------------------------
    // Meshes, cameras, lights, materials

    fn primitive(
        &mut self,
        node: usize,
        world: &DMat4,
        mesh: &::gltf::Mesh<'_>,
        prim: &::gltf::Primitive<'_>,
    ) -> Result<(), LoadError> {
        let context = format!("mesh {} primitive {}", mesh.index(), prim.index());
        let mode = prim.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            self.warn(WARN_NOT_TRIANGLES);
            return Ok(());
        }
        if prim.morph_targets().len() > 0 {
            self.warn(WARN_SKINS);
        }
        let Some(pa) = prim.get(&Semantic::Positions) else {
            self.warn(WARN_NO_POSITIONS);
            return Ok(());
        };
        let positions = self.vec3s(&pa, &context, "POSITION")?;
        let nv = positions.len();
        if u32::try_from(nv).is_err() {
            return Err(self.err(
                format!("{context} (accessor {})", pa.index()),
                format!("{nv} vertices: more than a mesh may hold"),
            ));
        }
        let normals = match prim.get(&Semantic::Normals) {
            Some(na) => {
                let normals = self.vec3s(&na, &context, "NORMAL")?;
                if normals.len() != nv {
                    return Err(self.err(
                        format!("{context} (accessor {})", na.index()),
                        format!("{} normals for {nv} positions", normals.len()),
                    ));
                }
                Some(normals)
            }
            None => None,
        };
        let indices: Vec<u32> = match prim.indices() {
            Some(ia) => {
                let element = format!("{context} (accessor {})", ia.index());
                if ia.dimensions() != Dimensions::Scalar
                    || !matches!(ia.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
                {
                    return Err(self.err(
                        element,
                        format!(
                            "indices must be SCALAR unsigned bytes, shorts or ints, found {:?} {:?}",
                            ia.dimensions(),
                            ia.data_type()
                        ),
                    ));
                }
                let raw = self.components(&ia, &context)?;
                let mut v = Vec::with_capacity(raw.len());
                for (k, &x) in raw.iter().enumerate() {
                    if x >= nv as f64 {
                        return Err(self.err(
                            element,
                            format!("index {x} (entry {k}) is out of range for {nv} vertices"),
                        ));
                    }
                    v.push(x as u32);
                }
                v
            }
            None => (0..nv as u32).collect(),
        };
        let mut tris: Vec<[u32; 3]> = match mode {
            Mode::TriangleStrip => indices
                .windows(3)
                .enumerate()
                .map(|(k, w)| {
                    if k % 2 == 0 {
                        [w[0], w[1], w[2]]
                    } else {
                        [w[1], w[0], w[2]]
                    }
                })
                .collect(),
            Mode::TriangleFan => match indices.split_first() {
                Some((&first, rest)) => rest.windows(2).map(|w| [first, w[0], w[1]]).collect(),
                None => Vec::new(),
            },
            _ => {
                if !indices.len().is_multiple_of(3) {
                    self.warn(WARN_TRAILING_INDICES);
                }
                indices
                    .chunks_exact(3)
                    .map(|c| [c[0], c[1], c[2]])
                    .collect()
            }
        };
        let m3 = DMat3::from_mat4(*world);
        let det = m3.determinant();
        if det < 0.0 {
            tris.iter_mut().for_each(|t| t.swap(1, 2));
        }
        let mut out = Vec::with_capacity(nv);
        for p in &positions {
            let q = world.transform_point3(*p).as_vec3();
            if !q.is_finite() {
                return Err(self.err(
                    format!("node {node}"),
                    format!("transformed positions of {context} overflow single precision ({q})"),
                ));
            }
            out.push(q);
        }
        let normals = normals.map(|ns| {
            // Cofactor matrix: det × inverse transpose, defined for singular matrices too.
            let (c0, c1, c2) = (m3.x_axis, m3.y_axis, m3.z_axis);
            let cof = DMat3::from_cols(c1.cross(c2), c2.cross(c0), c0.cross(c1));
            let sign = if det < 0.0 { -1.0 } else { 1.0 };
            ns.iter()
                .map(|n| (cof * *n * sign).normalize_or_zero().as_vec3())
                .collect::<Vec<Vec3>>()
        });
        let material = self.material(prim.material());
        self.sink.add(material, &out, normals.as_deref(), &tris);
        Ok(())
    }

    fn camera(&mut self, camera: &::gltf::Camera<'_>, world: &DMat4) {
        if self.scene.camera.is_some() {
            self.warn(WARN_SEVERAL_CAMERAS);
            return;
        }
        let p = match camera.projection() {
            ::gltf::camera::Projection::Perspective(p) => p,
            ::gltf::camera::Projection::Orthographic(_) => {
                self.warn(WARN_ORTHOGRAPHIC);
                return;
            }
        };
        let fov = f64::from(p.yfov()).to_degrees();
        let from = world.transform_point3(DVec3::ZERO);
        let forward = world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
        let up = world.transform_vector3(DVec3::Y).normalize_or_zero();
        let usable = fov > 0.0
            && fov < 180.0
            && forward != DVec3::ZERO
            && up.cross(forward).length() > 1e-6
            && from.is_finite();
        if !usable {
            self.warn(WARN_BAD_CAMERA);
            return;
        }
        let at = from + forward * from.length().max(1.0);
        let c = Camera {
            from,
            at,
            up,
            fov_y_deg: fov,
            hither: if p.znear() > 0.0 {
                p.znear().into()
            } else {
                0.0
            },
        };
        if c.from.is_finite() && c.at.is_finite() && c.from != c.at {
            self.scene.camera = Some(c);
        } else {
            self.warn(WARN_BAD_CAMERA);
        }
    }

    fn light(
        &mut self,
        node: usize,
        light: &::gltf::khr_lights_punctual::Light<'_>,
        world: &DMat4,
    ) -> Result<(), LoadError> {
        use ::gltf::khr_lights_punctual::Kind;
        let colour = Vec3::from(light.color()).max(Vec3::ZERO) * light.intensity().max(0.0);
        if !colour.is_finite() {
            return Err(self.err(
                format!("light {} (node {node})", light.index()),
                "colour × intensity is not finite",
            ));
        }
        let position = world.transform_point3(DVec3::ZERO);
        match light.kind() {
            Kind::Point | Kind::Spot { .. } => {
                if matches!(light.kind(), Kind::Spot { .. }) {
                    self.warn(WARN_SPOT);
                }
                if !position.is_finite() {
                    return Err(self.err(
                        format!("light {} (node {node})", light.index()),
                        "the position is not finite",
                    ));
                }
                self.scene.lights.push(Light {
                    position,
                    color: Some(colour),
                });
            }
            Kind::Directional => {
                self.warn(WARN_DIRECTIONAL);
                let dir = world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
                if dir != DVec3::ZERO {
                    self.directional.push((dir, colour));
                }
            }
        }
        Ok(())
    }

    /// Directional lights as point lights far against their direction (see the module docs).
    fn place_directional_lights(&mut self) {
        if self.directional.is_empty() {
            return;
        }
        let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        for m in &self.scene.meshes {
            for p in &m.positions {
                lo = lo.min(*p);
                hi = hi.max(*p);
            }
        }
        let centre = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        for (dir, colour) in std::mem::take(&mut self.directional) {
            let position = centre - dir * radius * f64::from(DIRECTIONAL_DISTANCE);
            if position.is_finite() {
                self.scene.lights.push(Light {
                    position,
                    color: Some(colour),
                });
            }
        }
    }

    /// The index of the Whitted material for a glTF material (mapping in the module docs).
    fn material(&mut self, m: ::gltf::Material<'_>) -> u32 {
        if let Some(&k) = self.materials.get(&m.index()) {
            return k;
        }
        let pbr = m.pbr_metallic_roughness();
        let spec = m.specular();
        let textured = pbr.base_color_texture().is_some()
            || pbr.metallic_roughness_texture().is_some()
            || m.normal_texture().is_some()
            || m.occlusion_texture().is_some()
            || m.emissive_texture().is_some()
            || spec.as_ref().is_some_and(|s| {
                s.specular_texture().is_some() || s.specular_color_texture().is_some()
            });
        if textured {
            self.warn(WARN_TEXTURES);
        }
        if m.emissive_factor().iter().any(|&e| e > 0.0) {
            self.warn(WARN_EMISSION);
        }
        if m.alpha_mode() != ::gltf::material::AlphaMode::Opaque {
            self.warn(WARN_ALPHA);
        }
        let base = pbr.base_color_factor();
        let metallic = unit(pbr.metallic_factor());
        let rough = unit(pbr.roughness_factor());
        let f0 = match &spec {
            Some(s) => {
                let c = s.specular_color_factor();
                unit(0.04 * s.specular_factor() * c[0].max(c[1]).max(c[2]))
            }
            None => 0.04,
        };
        let ks = unit((1.0 - rough) * (metallic + (1.0 - metallic) * f0));
        let r4 = rough.powi(4);
        let shine = if r4 > 0.0 { 2.0 / r4 - 2.0 } else { 1e4 };
        let material = Material {
            color: Vec3::new(unit(base[0]), unit(base[1]), unit(base[2])),
            kd: 1.0 - ks,
            ks,
            shine: shine.clamp(1.0, 1e4),
            transmittance: 0.0,
            ior: 1.0,
        };
        let k = self.scene.materials.len() as u32; // one per glTF material at most, + 1
        self.scene.materials.push(material);
        self.materials.insert(m.index(), k);
        k
    }
}

/// One component at the start of `b` (`b` has its size), as f64.
fn component(ty: DataType, b: &[u8], normalized: bool) -> f64 {
    let get = |i: usize| b.get(i).copied().unwrap_or(0);
    match ty {
        DataType::I8 => {
            let v = f64::from(get(0) as i8);
            if normalized {
                (v / 127.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U8 => {
            let v = f64::from(get(0));
            if normalized {
                v / 255.0
            } else {
                v
            }
        }
        DataType::I16 => {
            let v = f64::from(i16::from_le_bytes([get(0), get(1)]));
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U16 => {
            let v = f64::from(u16::from_le_bytes([get(0), get(1)]));
            if normalized {
                v / 65535.0
            } else {
                v
            }
        }
        DataType::U32 => f64::from(u32::from_le_bytes([get(0), get(1), get(2), get(3)])),
        DataType::F32 => f64::from(f32::from_le_bytes([get(0), get(1), get(2), get(3)])),
    }
}

/// The scheme of a URI (`data`, `file`, `http`...), if it has one: letters, digits, `+-.`
/// starting with a letter, before a `:` that comes before any `/`.
fn uri_scheme(uri: &str) -> Option<&str> {
    let colon = uri.find(':')?;
    let scheme = &uri[..colon];
    let mut chars = scheme.chars();
    let first = chars.next()?;
    (first.is_ascii_alphabetic()
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.')))
    .then_some(scheme)
}

/// `%XX` escapes decoded; `None` for a bad escape or bytes that are not UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The bytes of a `data:` URI (`rest` is what follows `data:`): base64 when the media type ends
/// in `;base64`, else percent-encoded.
fn decode_data_uri(rest: &str) -> Result<Vec<u8>, String> {
    let Some((meta, data)) = rest.split_once(',') else {
        return Err("the data: URI has no ',' before its data".to_owned());
    };
    if meta.to_ascii_lowercase().ends_with(";base64") {
        base64_decode(data).map_err(|m| format!("the data: URI is not valid base64: {m}"))
    } else {
        percent_decode(data)
            .map(String::into_bytes)
            .ok_or_else(|| "the data: URI has a bad % escape".to_owned())
    }
}

/// Standard (and URL-safe) base64, padding optional, ASCII whitespace ignored.
fn base64_decode(s: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(s.len() / 4 * 3 + 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    let mut padded = false;
    for (i, c) in s.bytes().enumerate() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' => {
                padded = true;
                continue;
            }
            b' ' | b'\t' | b'\r' | b'\n' => continue,
            _ => {
                return Err(format!(
                    "character {:?} at position {i} is not base64",
                    char::from(c)
                ))
            }
        };
        if padded {
            return Err(format!("data after the '=' padding at position {i}"));
        }
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests;
