//! PLY (the Stanford polygon format of Greg Turk, 1994: `ply`, a header of `element` and
//! `property` lines up to `end_header`, then the elements' data in ASCII or binary), read by
//! this crate's own reader.
//!
//! # Why not a PLY crate
//! The loaders' rules need two things the PLY crates do not give: errors that name the element
//! and the line (ASCII) or byte offset (binary) where the data went wrong, and element counts
//! checked against the bytes left in the file before anything is allocated from them (a header
//! saying `element vertex 4000000000` in a 200-byte file must be an error, not a 100 GB
//! allocation). Headers ended by a lone CR (some exporters) are read as well.
//!
//! # What is read
//! - `format ascii 1.0`, `binary_little_endian 1.0` and `binary_big_endian 1.0`; header lines
//!   ended by LF, CRLF or CR; `comment` and `obj_info` lines ignored.
//! - Every scalar type name: `char uchar short ushort int uint float double` and
//!   `int8 uint8 int16 uint16 int32 uint32 float32 float64`; lists with any integer count type
//!   and any item type.
//! - Element `vertex`: `x y z` (required), `nx ny nz` as vertex normals (a zero or non-finite
//!   normal counts as absent, as in OBJ: triangles touching one are flat), `red green blue` (or
//!   `r g b`, `diffuse_red diffuse_green diffuse_blue`) as [`Mesh::colors`]. Other properties
//!   (confidence, intensity, alpha, texture coordinates...) are ignored.
//! - Element `face`: the list `vertex_indices` (or `vertex_index`); a polygon of n ≥ 3 vertices
//!   becomes the n − 2 triangles of a fan around its first vertex (exact for the convex
//!   polygons PLY files hold in practice). Other face properties are ignored.
//! - Every other element (`edge`, `material`, `tristrips`, anything) is skipped, lists included,
//!   with one warning naming the skipped elements.
//!
//! # Colours
//! PLY colours are display colours: 8-bit (`uchar`) values as scanners, photogrammetry and
//! MeshLab write them, i.e. sRGB-encoded (Blender's PLY importer decodes them as sRGB by
//! default). They are decoded to linear RGB with the sRGB transfer function (IEC 61966-2-1),
//! after scaling integers by their type's maximum (255 for `uchar`, 65535 for `ushort`); float
//! colours are taken as sRGB values in 0..1 in the same way. The mesh's material is then white,
//! so the colour is the vertex colour; a PLY without colours gets the default grey material.
//!
//! # Scene
//! One material, one mesh (two when some triangles are flat among smooth ones), no camera and
//! no lights: the renderer frames the model, as for OBJ.
//!
//! # Hostile input
//! Every error names the file, the element and item, and the line (ASCII) or byte offset
//! (binary): a header without `end_header` (or longer than [`MAX_HEADER`]), truncated data, bad
//! numbers, non-finite coordinates, out-of-range or negative indices, faces with fewer than 3
//! vertices, element counts impossible for the file size (checked before allocating: each item
//! needs at least its fixed binary size, or 2 bytes per ASCII value), more vertices than `u32`
//! indices reach, and a PLY without faces (a point cloud: nothing to render).

use crate::{LoadError, Material, Mesh, Scene};
use std::path::Path;

mod body;
mod header;

pub use header::MAX_HEADER;

/// Loads a `.ply` file (see the [module](self) docs).
pub fn load(path: &Path) -> Result<Scene, LoadError> {
    let bytes = std::fs::read(path).map_err(|source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&bytes, path)
}

/// Parses the bytes of a PLY file; `path` names it in errors.
///
/// ```
/// let ply = b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
/// property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
/// 0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
/// let s = scene::ply::parse(ply, "quad.ply".as_ref()).unwrap();
/// assert_eq!(s.meshes[0].triangles, vec![[0, 1, 2], [0, 2, 3]]); // a fan
/// ```
pub fn parse(bytes: &[u8], path: &Path) -> Result<Scene, LoadError> {
    let header = header::parse(bytes, path)?;
    let data = body::read(bytes, &header, path)?;
    assemble(data, &header, path)
}

/// sRGB-encoded value in 0..1 to linear (IEC 61966-2-1); values outside 0..1 are clamped.
pub(crate) fn srgb_to_linear(c: f32) -> f32 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn assemble(data: body::Data, header: &header::Header, path: &Path) -> Result<Scene, LoadError> {
    let body::Data {
        positions,
        normals,
        colors,
        triangles,
    } = data;
    if triangles.is_empty() {
        let what = match header.elements.iter().find(|e| e.name == "face") {
            None => "it has no face element".to_owned(),
            Some(f) if f.count == 0 => "its face element has 0 faces".to_owned(),
            Some(_) => "its faces make no triangle".to_owned(),
        };
        return Err(LoadError::element(
            path,
            "element face",
            format!(
                "a point cloud ({} vertices) has nothing to render: {what}",
                positions.len()
            ),
        ));
    }
    let mut scene = Scene::default();
    let mut material = Material::default();
    if colors.is_some() {
        material.color = glam::Vec3::ONE;
    }
    scene.materials.push(material);
    let usable = |i: u32, n: &[glam::Vec3]| crate::meshes::usable_normal(n[i as usize]);
    let (smooth, flat): (Vec<[u32; 3]>, Vec<[u32; 3]>) = match &normals {
        Some(n) => triangles
            .iter()
            .partition(|t| t.iter().all(|&i| usable(i, n))),
        None => (Vec::new(), triangles),
    };
    if normals.is_some() && !flat.is_empty() {
        scene
            .warnings
            .push("zero or non-finite vertex normals: the triangles touching them are flat".into());
    }
    let skipped: Vec<&str> = header
        .elements
        .iter()
        .filter(|e| e.name != "vertex" && e.name != "face")
        .map(|e| e.name.as_str())
        .collect();
    if !skipped.is_empty() {
        scene.warnings.push(format!(
            "PLY elements other than vertex and face skipped: {}",
            skipped.join(", ")
        ));
    }
    let both = !smooth.is_empty() && !flat.is_empty();
    for (tris, with_normals) in [(smooth, true), (flat, false)] {
        if tris.is_empty() {
            continue;
        }
        // Alone, a mesh keeps every vertex (no copy); beside the other, only those it uses.
        let mesh = if both {
            compact(&positions, &normals, &colors, &tris, with_normals)
        } else {
            Mesh {
                positions: positions.clone(),
                normals: if with_normals { normals.clone() } else { None },
                colors: colors.clone(),
                uvs: None,
                triangles: tris,
                material: 0,
            }
        };
        scene.meshes.push(mesh);
    }
    Ok(scene)
}

/// A mesh of the vertices `tris` use, renumbered in order of first use.
fn compact(
    positions: &[glam::DVec3],
    normals: &Option<Vec<glam::Vec3>>,
    colors: &Option<Vec<glam::Vec3>>,
    tris: &[[u32; 3]],
    with_normals: bool,
) -> Mesh {
    let mut remap = vec![u32::MAX; positions.len()];
    let mut mesh = Mesh {
        normals: (with_normals && normals.is_some()).then(Vec::new),
        colors: colors.as_ref().map(|_| Vec::new()),
        ..Mesh::default()
    };
    for t in tris {
        let mut out = [0u32; 3];
        for (o, &i) in out.iter_mut().zip(t) {
            let slot = &mut remap[i as usize];
            if *slot == u32::MAX {
                *slot = mesh.positions.len() as u32;
                mesh.positions.push(positions[i as usize]);
                if let (Some(dst), Some(src)) = (&mut mesh.normals, normals) {
                    dst.push(src[i as usize]);
                }
                if let (Some(dst), Some(src)) = (&mut mesh.colors, colors) {
                    dst.push(src[i as usize]);
                }
            }
            *o = *slot;
        }
        mesh.triangles.push(out);
    }
    mesh
}

#[cfg(test)]
mod tests;
