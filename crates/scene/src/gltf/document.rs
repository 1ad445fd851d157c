//! The glTF container and the document: a GLB file split into its JSON and BIN chunks (every
//! length checked against the file), the required extensions, and the `gltf` crate's
//! validation of the JSON. A leaf of the loader.

use crate::LoadError;
use ::gltf::json;
use std::path::Path;

/// Extensions a file may require: read (compressed geometry decoded), or safe to approximate
/// (materials; textures are not sampled anyway).
const REQUIRED_OK: &[&str] = &[
    "KHR_draco_mesh_compression",
    "EXT_meshopt_compression",
    "KHR_meshopt_compression",
    "KHR_lights_punctual",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_materials_ior",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
    "KHR_texture_basisu",
    "EXT_texture_webp",
];

pub(super) const GLB_MAGIC: &[u8; 4] = b"glTF";
pub(super) const CHUNK_JSON: u32 = 0x4E4F_534A;
pub(super) const CHUNK_BIN: u32 = 0x004E_4942;

/// The JSON chunk, the BIN chunk if any, and whether bytes follow the length in the header.
type GlbParts<'a> = (&'a [u8], Option<&'a [u8]>, bool);

/// Splits a GLB file into its chunks, checking every length against the file.
pub(super) fn split_glb<'a>(bytes: &'a [u8], path: &Path) -> Result<GlbParts<'a>, LoadError> {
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
/// fields), except for the required extensions accepted here, the `min`/`max` that POSITION
/// accessors should have (not needed: tolerated when missing), and the buffer view the crate
/// wants every non-sparse accessor to have (the spec does not: zeros, or Draco-decoded data).
pub(super) fn validate(root: json::Root, path: &Path) -> Result<::gltf::Document, LoadError> {
    for name in &root.extensions_required {
        if !REQUIRED_OK.contains(&name.as_str()) && !name.starts_with("KHR_materials_") {
            return Err(LoadError::element(
                path,
                "extensionsRequired",
                format!(
                    "the file requires the extension {name}, which this loader does not support"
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
        // The spec allows an accessor without a buffer view (zeros, or Draco-decoded data); the
        // gltf crate insists on one unless the accessor is sparse.
        let viewless = matches!(e, json::validation::Error::Missing)
            && p.as_str().starts_with("accessors[")
            && p.as_str().ends_with("].bufferView");
        if !accepted_extension && !bounds && !viewless {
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
