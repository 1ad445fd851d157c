//! Wavefront OBJ with MTL material libraries, read through `tobj`.
//!
//! # What is read
//! - `v` (with an optional `w`, by which the coordinates are divided, or an ignored vertex
//!   colour), `vn`, `f` (triangles, quads and polygons, fan-triangulated by `tobj`), `mtllib`,
//!   `usemtl`; `vt` and the texture indices of faces are checked, and used only under a material
//!   with a `map_Kd` (elsewhere a vertex used with several texture coordinates stays one
//!   vertex); `o`, `g`, `s` and unknown statements are ignored.
//! - One [`Mesh`](crate::Mesh) per material and kind (with or without vertex normals), whatever
//!   the objects and groups. Triangles whose three vertices have usable normals (`vn` referenced,
//!   not of zero length) keep them; the others are flat. Exporters such as MeshLab write
//!   `vn 0 0 0` for "no normal": treated as absent, with a warning.
//! - No camera and no lights ([`Scene::camera`] is `None`): the renderer frames the model.
//! - Skipped with a warning: polylines (`l`), faces of fewer than 3 vertices, texture maps other
//!   than `map_Kd`.
//! - `map_Kd` (the diffuse colour map, multiplying `Kd`) with the faces' `vt` coordinates: see
//!   `obj/textures.rs`; the image is found beside the library that names it, confined to the
//!   model's folder like the library (a map outside it, missing or broken, is a warning naming
//!   it and the material, which keeps its constant colour). Only the faces of such materials keep
//!   their texture coordinates.
//!
//! # MTL → [`Material`]
//! | MTL | Material |
//! |---|---|
//! | `Kd` | `color` (grey 0.8 without `Kd`), with `kd = 1` |
//! | `illum 3`, `5`, `7` (ray-traced reflection) | `ks` = mean of `Ks` (0 without `Ks`), clamped to 0..1: the weight of the highlight *and* of the mirror reflection; `shine` = `Ns` (1000 without `Ns`) |
//! | any other `illum` (or none) | `ks = 0`: no mirror, hence no highlight either, since the tracer uses one `ks` for both; `shine` = `Ns` (1000 without) is kept |
//! | `d` (or `Tr` without `d`) | `transmittance = 1 - d` (or `Tr`), clamped to 0..1: a transmitter when above 0 |
//! | `Ni` | `ior` (1 without `Ni`, or with one that is not positive) |
//!
//! Transparency comes from `d` (dissolve), not from `Tf` (the transmission filter colour): `d`
//! is what exporters write to make a material see-through, and `d 1` for opaque ones, whereas
//! many write `Tf 1 1 1` for every material, opaque or not, so reading `Tf` would turn whole
//! models into glass; a colour filter would also not fit the Whitted material's single weight.
//! `Tf` is ignored. Glass is then `d 0` (or `Tr 1`) with its `Ni`: `transmittance 1`, refracted
//! by `Ni`; `Tf` and `illum` 4, 6, 7 or 9 change nothing.
//!
//! `illum 2` (the common "highlight on") therefore loses its highlight: a mirror on every
//! `illum 2` material, as most exporters write it with `Ks 0.5`, would look far more wrong. Faces
//! without a material, or with a `usemtl` name no library defines, get [`Material::default`].
//! Colours are clamped to non-negative values; values that are not finite are replaced by the
//! defaults above (warning).
//!
//! # Material libraries
//! `mtllib` names are resolved relative to the OBJ file's folder; a name outside it (absolute,
//! climbing out with `..`, or through a symbolic link) is not read unless
//! [`LoadOptions::allow_outside_uris`]. A library that is missing, refused or broken is a
//! warning, and the faces that use its materials get the default grey. `mtllib a.mtl b.mtl`
//! (several libraries on one line) is read as their concatenation when no single file has that
//! name. `Ka`/`Kd`/`Ks`/`Ke` with one or two numbers repeat the first (as the MTL format says);
//! without numbers, or with non-numeric forms (`Kd spectral ...`), the statement is ignored.
//!
//! # Errors
//! `tobj` reports no line numbers, and accepts non-finite coordinates and some malformed
//! statements. So before it runs, the text is checked statement by statement with the same
//! tokenisation, and a problem is a [`LoadError::Parse`] naming the line and the vertex, normal
//! or face (1-based, as OBJ counts them): a coordinate that is not a number or not finite, a `w`
//! of 0, a face index that is 0, malformed, or out of range (positive indices must refer to
//! elements defined before the face, negative ones count back from it), a `usemtl` without a
//! name, bytes that are not UTF-8 outside comments (inside comments they are tolerated with a
//! warning). A scene without triangles is [`LoadError::Empty`]. What `tobj` returns is checked
//! again (finite positions, indices in range) and a problem there is a
//! [`LoadError::Element`] naming the object and the vertex or triangle.
//!
//! `tobj` 4.0.5 can panic on two inputs: an MTL colour with fewer than three numbers (avoided by
//! the rewriting above) and, with overflow checks on, relative indices far out of range (avoided
//! by the index check). As a last resort the call is wrapped in `catch_unwind`, and a panic
//! becomes a [`LoadError::Element`] instead of taking the program down.

use crate::files;
use crate::meshes::MeshSink;
use crate::{LoadError, LoadOptions, Material, Scene};
use glam::Vec3;
use std::borrow::Cow;
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::Path;

/// Largest material library read, in bytes (real ones have a few kilobytes).
pub const MAX_MTL_BYTES: u64 = 64 << 20;

/// `Ns` of a reflecting material without `Ns`: a tight highlight.
const DEFAULT_SHINE: f32 = 1000.0;

const WARN_NOT_UTF8: &str = "bytes that are not UTF-8 were found in comments and ignored";
const WARN_ZERO_NORMALS: &str = "some vertex normals have zero length (`vn 0 0 0`): \
                                 the triangles that use them are shaded flat";
const WARN_PARTIAL_NORMALS: &str =
    "some faces of an object have vertex normals and others not: that object is shaded flat";
const WARN_POLYLINES: &str = "polylines (`l`) skipped: only faces are rendered";
const WARN_SHORT_FACES: &str = "faces with fewer than 3 vertices skipped";
const WARN_TEXTURES: &str = "texture maps other than map_Kd are not sampled";
const WARN_NON_FINITE_MTL: &str =
    "material values that are not finite numbers were replaced by defaults";
const WARN_MTL_REWRITTEN: &str =
    "some MTL colour statements were incomplete or not plain numbers: completed or ignored";

/// Returns the bytes of the `map_Kd` image (second argument, as written) of a material of the
/// library named by the first (`None` when unknown), or why it cannot.
pub type ReadMap<'a> = dyn Fn(Option<&Path>, &Path) -> Result<Vec<u8>, String> + 'a;

/// Loads an OBJ file and the material libraries it names (see the [module](self) docs).
pub fn load(path: &Path, options: &LoadOptions) -> Result<Scene, LoadError> {
    let bytes = std::fs::read(path).map_err(|source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let dir = files::model_dir(path);
    let allow = options.allow_outside_uris;
    parse_with(
        &bytes,
        path,
        &|name: &Path| read_mtl(&dir, name, allow),
        &|library, map| textures::read_map(&dir, library, map, allow),
    )
}

/// Reads the library `name` of an `mtllib` statement: the file of that name, or else the
/// concatenation of the whitespace-separated names in it.
fn read_mtl(dir: &Path, name: &Path, allow: bool) -> Result<Vec<u8>, String> {
    let one = |p: &Path| -> Result<Vec<u8>, String> {
        match files::resolve(dir, p, allow) {
            Err(files::Outside) => Err(format!(
                "{} is outside the model's folder: not read (URIs outside the folder are not allowed)",
                p.display()
            )),
            Ok(full) => files::read_regular(&full, None, MAX_MTL_BYTES),
        }
    };
    match one(name) {
        Ok(bytes) => Ok(bytes),
        Err(first) => {
            let parts: Vec<&str> = name
                .to_str()
                .map(|s| s.split_whitespace().collect())
                .unwrap_or_default();
            if parts.len() < 2 {
                return Err(first);
            }
            let mut all = Vec::new();
            for part in parts {
                all.extend(one(Path::new(part))?);
                all.push(b'\n');
            }
            Ok(all)
        }
    }
}

/// Parses OBJ `bytes`; `path` names the file in errors. `mtl` returns the bytes of the material
/// library an `mtllib` statement names (as written in the file), or why it cannot: the reason
/// becomes a warning and the default material is used.
///
/// ```
/// let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n";
/// let s = scene::obj::parse(obj, "quad.obj".as_ref(), &|_| Err("none".into())).unwrap();
/// assert_eq!(s.triangle_count(), 2);
/// assert!(s.camera.is_none() && s.lights.is_empty());
/// ```
pub fn parse(
    bytes: &[u8],
    path: &Path,
    mtl: &dyn Fn(&Path) -> Result<Vec<u8>, String>,
) -> Result<Scene, LoadError> {
    parse_with(bytes, path, mtl, &|_, _| {
        Err("texture files are not read here".to_owned())
    })
}

/// [`parse`] with `images`, which returns the bytes of the `map_Kd` image `map` of a material
/// defined in the library `library` (as the `mtllib` statement names it; `None` when unknown),
/// or why it cannot: the reason becomes a warning and the material keeps its constant colour.
pub fn parse_with(
    bytes: &[u8],
    path: &Path,
    mtl: &dyn Fn(&Path) -> Result<Vec<u8>, String>,
    images: &ReadMap<'_>,
) -> Result<Scene, LoadError> {
    let mut warnings = Vec::new();
    let text: Cow<'_, str> = match std::str::from_utf8(bytes) {
        Ok(t) => Cow::Borrowed(t),
        Err(_) => {
            let t = String::from_utf8_lossy(bytes).into_owned();
            for (i, line) in t.split('\n').enumerate() {
                let comment = line
                    .split_whitespace()
                    .next()
                    .is_none_or(|w| w.starts_with('#'));
                if line.contains('\u{fffd}') && !comment {
                    return Err(parse_error(
                        path,
                        i + 1,
                        "bytes that are not UTF-8 (OBJ text must be UTF-8 or ASCII)".to_owned(),
                    ));
                }
            }
            warn(&mut warnings, WARN_NOT_UTF8);
            Cow::Owned(t)
        }
    };
    let scan = check(&text, path)?;
    if scan.polylines {
        warn(&mut warnings, WARN_POLYLINES);
    }
    if scan.short_faces {
        warn(&mut warnings, WARN_SHORT_FACES);
    }
    let strip_colours = scan.coloured > 0 && scan.coloured < scan.vertices;
    let rewrite = scan.polylines || strip_colours || scan.texcoord_refs;
    let first_text = if rewrite {
        Cow::Owned(rewrite_obj(&text, strip_colours, scan.texcoord_refs, &[]))
    } else {
        Cow::Borrowed(&*text)
    };

    let notes: RefCell<Vec<String>> = RefCell::new(Vec::new());
    let rewritten_mtl = RefCell::new(false);
    // Material name → the library (as the `mtllib` statement names it) that defines it.
    let libraries: RefCell<HashMap<String, std::path::PathBuf>> = RefCell::new(HashMap::new());
    let loader = |name: &Path| -> tobj::MTLLoadResult {
        let fail = |reason: String| {
            notes.borrow_mut().push(format!(
                "material library {:?} not used ({reason}): its materials are the default grey",
                name.display().to_string()
            ));
        };
        match mtl(name) {
            Ok(bytes) => {
                let (text, changed) = rewrite_mtl(&bytes);
                *rewritten_mtl.borrow_mut() |= changed;
                let loaded =
                    tobj::load_mtl_buf(&mut text.as_bytes()).inspect_err(|e| fail(e.to_string()));
                if let Ok((ms, _)) = &loaded {
                    let mut libs = libraries.borrow_mut();
                    for m in ms {
                        libs.entry(m.name.clone())
                            .or_insert_with(|| name.to_path_buf());
                    }
                }
                loaded
            }
            Err(reason) => {
                fail(reason);
                Err(tobj::LoadError::OpenFileFailed)
            }
        }
    };
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    // Last resort against panics inside tobj (see the module docs): the loader's state is
    // discarded with it, so no broken invariant can be observed.
    let run = |text: &str| {
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            tobj::load_obj_buf(&mut text.as_bytes(), &options, loader)
        }));
        match result {
            Ok(Ok(x)) => Ok(x),
            Ok(Err(e)) => Err(LoadError::element(
                path,
                "OBJ data",
                format!("the OBJ reader (tobj) failed: {e}"),
            )),
            Err(_) => Err(LoadError::element(
                path,
                "OBJ data",
                "the OBJ reader (tobj) panicked on this input",
            )),
        }
    };
    let (mut models, mut materials) = run(&first_text)?;
    // Faces of materials with a `map_Kd` keep their texture coordinates: read again with them
    // (only then, so that untextured models keep one vertex per position).
    let textured: Vec<String> = materials
        .as_deref()
        .unwrap_or_default()
        .iter()
        .filter(|m| m.diffuse_texture.is_some())
        .map(|m| m.name.clone())
        .collect();
    if scan.texcoord_refs && !textured.is_empty() {
        let again = rewrite_obj(&text, strip_colours, true, &textured);
        notes.borrow_mut().clear();
        (models, materials) = run(&again)?;
    }
    let notes = notes.into_inner();
    let library_failed = !notes.is_empty();
    warnings.extend(notes);
    if rewritten_mtl.into_inner() {
        warn(&mut warnings, WARN_MTL_REWRITTEN);
    }
    let tobj_materials = materials.unwrap_or_default();
    if !library_failed {
        let unknown: Vec<&String> = scan
            .usemtl
            .iter()
            .filter(|n| !tobj_materials.iter().any(|m| &&m.name == n))
            .collect();
        if let Some(first) = unknown.first() {
            warnings.push(format!(
                "`usemtl` names {} material(s) that no material library defines (first: {first:?}): \
                 they are the default grey",
                unknown.len()
            ));
        }
    }

    let libraries = libraries.into_inner();
    let mut scene = Scene::default();
    let mut maps = textures::Maps::default();
    let mut material_ids: HashMap<Option<usize>, u32> = HashMap::new();
    let mut sink = MeshSink::default();
    for model in &models {
        let m = &model.mesh;
        if m.indices.is_empty() {
            continue;
        }
        let object = || format!("object {:?}", model.name);
        let positions: Vec<Vec3> = m
            .positions
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect();
        if let Some((i, p)) = positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(LoadError::element(
                path,
                format!("{} vertex {i}", object()),
                format!("position {} {} {} is not finite", p.x, p.y, p.z),
            ));
        }
        let normals: Option<Vec<Vec3>> = if m.normals.is_empty() {
            None
        } else if m.normals.len() == m.positions.len() {
            Some(
                m.normals
                    .chunks_exact(3)
                    .map(|c| Vec3::new(c[0], c[1], c[2]))
                    .collect(),
            )
        } else {
            warn(&mut warnings, WARN_PARTIAL_NORMALS);
            None
        };
        if !m.indices.len().is_multiple_of(3) {
            return Err(LoadError::element(
                path,
                object(),
                format!(
                    "the OBJ reader returned {} indices, not a multiple of 3",
                    m.indices.len()
                ),
            ));
        }
        let mut tris = Vec::with_capacity(m.indices.len() / 3);
        for (t, c) in m.indices.chunks_exact(3).enumerate() {
            let tri = [c[0], c[1], c[2]];
            if tri.iter().any(|&i| i as usize >= positions.len()) {
                return Err(LoadError::element(
                    path,
                    format!("{} triangle {t}", object()),
                    format!(
                        "vertex index out of range ({:?} for {} vertices)",
                        tri,
                        positions.len()
                    ),
                ));
            }
            tris.push(tri);
        }
        let id = m.material_id.filter(|&i| i < tobj_materials.len());
        let material = match material_ids.get(&id) {
            Some(&k) => k,
            None => {
                let k = scene.materials.len() as u32; // at most one per library material + 1
                let mat = match id {
                    Some(i) => {
                        let source = &tobj_materials[i];
                        if has_texture(source) {
                            warn(&mut warnings, WARN_TEXTURES);
                        }
                        let (mut mat, clean) = material_from_mtl(source);
                        if !clean {
                            warn(&mut warnings, WARN_NON_FINITE_MTL);
                        }
                        if let Some(map) = &source.diffuse_texture {
                            let library = libraries.get(&source.name).map(|p| p.as_path());
                            mat.texture = maps.texture(
                                &mut scene,
                                &mut warnings,
                                images,
                                library,
                                &source.name,
                                map,
                            );
                        }
                        mat
                    }
                    None => Material::default(),
                };
                scene.materials.push(mat);
                material_ids.insert(id, k);
                k
            }
        };
        let uvs = match scene.materials[material as usize].texture {
            Some(_) => textures::uvs(m, positions.len(), &mut warnings),
            None => None,
        };
        match uvs {
            Some(uvs) => {
                let extra = crate::meshes::Extra {
                    colors: None,
                    uvs: Some(&uvs),
                };
                sink.add_with(material, &positions, normals.as_deref(), extra, &tris);
            }
            None => sink.add(material, &positions, normals.as_deref(), &tris),
        }
    }
    if sink.zero_normals {
        warn(&mut warnings, WARN_ZERO_NORMALS);
    }
    scene.meshes = sink.meshes;
    scene.warnings = warnings;
    if scene.is_empty() {
        return Err(LoadError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(scene)
}

fn warn(warnings: &mut Vec<String>, message: &str) {
    if !warnings.iter().any(|w| w == message) {
        warnings.push(message.to_owned());
    }
}

fn parse_error(path: &Path, line: usize, message: String) -> LoadError {
    LoadError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    }
}

/// A word quoted for a message, cut short if long.
fn show(t: Option<&str>) -> String {
    const MAX_CHARS: usize = 40;
    match t {
        None => "the end of the line".to_owned(),
        Some(t) => match t.char_indices().nth(MAX_CHARS) {
            Some((cut, _)) => format!("{:?}...", &t[..cut]),
            None => format!("{t:?}"),
        },
    }
}

// ---------------------------------------------------------------------------------------------
// Checking the text before tobj reads it

/// What the check found besides errors.
#[derive(Debug, Default)]
struct Scan {
    vertices: usize,
    /// Vertices with a colour (`v x y z r g b`).
    coloured: usize,
    polylines: bool,
    short_faces: bool,
    /// Some face corner has a texture coordinate index.
    texcoord_refs: bool,
    /// Names of `usemtl` statements, each once.
    usemtl: Vec<String>,
}

/// Checks every statement tobj reads, splitting lines and words as tobj does (`\n`, then
/// `split_whitespace`), so that its errors become ours with a line number and what it accepts
/// silently (non-finite numbers, out-of-range indices) is refused.
fn check(text: &str, path: &Path) -> Result<Scan, LoadError> {
    let mut scan = Scan::default();
    let (mut texcoords, mut normals, mut faces) = (0usize, 0usize, 0usize);
    for (i, line) in text.split('\n').enumerate() {
        let n = i + 1;
        let err = |message: String| Err(parse_error(path, n, message));
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let k = scan.vertices + 1;
                let mut p = [0f32; 3];
                for (c, name) in p.iter_mut().zip(["x", "y", "z"]) {
                    let w = words.next();
                    match w.map(str::parse::<f32>) {
                        Some(Ok(x)) => *c = x,
                        _ => {
                            return err(format!(
                                "vertex {k}: expected a number for {name}, found {}",
                                show(w)
                            ))
                        }
                    }
                }
                let rest: Vec<&str> = words.collect();
                match rest.len() {
                    0 => {}
                    1 => match rest[0].parse::<f32>() {
                        Ok(0.0) => {
                            return err(format!(
                                "vertex {k}: w is 0 (the coordinates are divided by w)"
                            ))
                        }
                        Ok(w) => p.iter_mut().for_each(|c| *c /= w),
                        Err(_) => {
                            return err(format!(
                                "vertex {k}: expected a number for w, found {}",
                                show(Some(rest[0]))
                            ))
                        }
                    },
                    3 => {
                        if let Some(bad) = rest.iter().find(|w| w.parse::<f32>().is_err()) {
                            return err(format!(
                                "vertex {k}: expected a number for the vertex colour, found {}",
                                show(Some(bad))
                            ));
                        }
                        scan.coloured += 1;
                    }
                    m => {
                        return err(format!(
                            "vertex {k}: expected x y z, x y z w or x y z r g b, found {} numbers",
                            m + 3
                        ))
                    }
                }
                if !p.iter().all(|c| c.is_finite()) {
                    return err(format!(
                        "vertex {k}: position {} {} {} is not finite",
                        p[0], p[1], p[2]
                    ));
                }
                scan.vertices = k;
            }
            Some("vt") => {
                texcoords += 1;
                for name in ["u", "v"] {
                    let w = words.next();
                    if w.and_then(|w| w.parse::<f32>().ok()).is_none() {
                        return err(format!(
                            "texture coordinate {texcoords}: expected a number for {name}, found {}",
                            show(w)
                        ));
                    }
                }
            }
            Some("vn") => {
                normals += 1;
                let mut v = [0f32; 3];
                for (c, name) in v.iter_mut().zip(["x", "y", "z"]) {
                    let w = words.next();
                    match w.map(str::parse::<f32>) {
                        Some(Ok(x)) => *c = x,
                        _ => {
                            return err(format!(
                                "normal {normals}: expected a number for {name}, found {}",
                                show(w)
                            ))
                        }
                    }
                }
                if !v.iter().all(|c| c.is_finite()) {
                    return err(format!(
                        "normal {normals}: {} {} {} is not finite",
                        v[0], v[1], v[2]
                    ));
                }
            }
            Some("l") => scan.polylines = true,
            Some("f") => {
                faces += 1;
                let counts = [
                    ("vertex", "vertices", scan.vertices),
                    ("texture coordinate", "texture coordinates", texcoords),
                    ("normal", "normals", normals),
                ];
                let mut corners = 0;
                for w in words {
                    corners += 1;
                    let mut has_vertex = false;
                    for (k, part) in w.split('/').enumerate() {
                        if part.is_empty() {
                            continue;
                        }
                        let Some(&(what, plural, count)) = counts.get(k) else {
                            return err(format!(
                                "face {faces}: expected at most three indices per corner (v/vt/vn), found {}",
                                show(Some(w))
                            ));
                        };
                        let Ok(x) = part.parse::<isize>() else {
                            return err(format!(
                                "face {faces}: expected corners like 7, 7/2, 7//3 or 7/2/3, found {}",
                                show(Some(w))
                            ));
                        };
                        // Positive: 1..=count; negative: counted back, -1..=-count.
                        if x == 0 || x.unsigned_abs() > count {
                            let how = if x == 0 {
                                " (OBJ indices start at 1)"
                            } else if x < 0 {
                                " (relative: counted back from this face)"
                            } else {
                                ""
                            };
                            return err(format!(
                                "face {faces}: {what} index {x} is out of range{how}: \
                                 {count} {plural} are defined before this face"
                            ));
                        }
                        has_vertex |= k == 0;
                        scan.texcoord_refs |= k == 1;
                    }
                    if !has_vertex {
                        return err(format!(
                            "face {faces}: the corner {} has no vertex index",
                            show(Some(w))
                        ));
                    }
                }
                if corners == 0 {
                    return err(format!("face {faces}: expected vertex indices after `f`"));
                }
                scan.short_faces |= corners < 3;
            }
            Some("usemtl") => {
                let name = line.split_once(' ').map_or("", |(_, r)| r.trim());
                if name.is_empty() {
                    return err("expected a material name after `usemtl` (and a space)".to_owned());
                }
                if !scan.usemtl.iter().any(|m| m == name) {
                    scan.usemtl.push(name.to_owned());
                }
            }
            _ => {}
        }
    }
    Ok(scan)
}

/// The OBJ text without polylines (tobj would fill them as polygons), without vertex colours
/// when only some vertices have one (tobj then fails on the others), and without the texture
/// coordinate indices of faces (`7/2/3` → `7//3`) except under the materials `keep` (those
/// with a `map_Kd`): elsewhere they are not used, and with them tobj's single index would
/// duplicate every vertex used with several texture coordinates.
fn rewrite_obj(text: &str, strip_colours: bool, drop_texcoords: bool, keep: &[String]) -> String {
    let mut out = String::with_capacity(text.len());
    let mut keeping = false;
    for (i, line) in text.split('\n').enumerate() {
        if i > 0 {
            out.push('\n');
        }
        let mut words = line.split_whitespace();
        match words.next() {
            Some("l") => {}
            Some("usemtl") => {
                let name = line.split_once(' ').map_or("", |(_, r)| r.trim());
                keeping = keep.iter().any(|k| k == name);
                out.push_str(line);
            }
            Some("f") if drop_texcoords && !keeping => {
                out.push('f');
                for w in words {
                    let mut parts = w.split('/');
                    let v = parts.next().unwrap_or("");
                    let vn = parts.nth(1).unwrap_or("");
                    out.push(' ');
                    out.push_str(v);
                    if !vn.is_empty() {
                        out.push_str("//");
                        out.push_str(vn);
                    }
                }
            }
            Some("v") if strip_colours => {
                let rest: Vec<&str> = words.collect();
                if rest.len() == 6 {
                    out.push_str("v ");
                    out.push_str(&rest[..3].join(" "));
                } else {
                    out.push_str(line);
                }
            }
            _ => out.push_str(line),
        }
    }
    out
}

/// The MTL text with colour statements tobj would panic on or reject completed or removed:
/// `Kd r` → `Kd r r r`, `Kd r g` → `Kd r g r`; no numbers or non-numbers → dropped. Also says
/// whether anything changed.
fn rewrite_mtl(bytes: &[u8]) -> (String, bool) {
    let text = String::from_utf8_lossy(bytes);
    let mut out = String::with_capacity(text.len());
    let mut changed = false;
    for (i, line) in text.split('\n').enumerate() {
        if i > 0 {
            out.push('\n');
        }
        let mut words = line.split_whitespace();
        if let Some(key @ ("Ka" | "Kd" | "Ks" | "Ke")) = words.next() {
            let rest: Vec<&str> = words.take(3).collect();
            if rest.is_empty() || rest.iter().any(|w| w.parse::<f32>().is_err()) {
                changed = true;
                continue;
            }
            if rest.len() < 3 {
                changed = true;
                let r = rest[0];
                let g = rest.get(1).copied().unwrap_or(r);
                out.push_str(&format!("{key} {r} {g} {r}"));
                continue;
            }
        }
        out.push_str(line);
    }
    (out, changed)
}

fn has_texture(m: &tobj::Material) -> bool {
    [
        &m.ambient_texture,
        &m.specular_texture,
        &m.normal_texture,
        &m.shininess_texture,
        &m.dissolve_texture,
    ]
    .iter()
    .any(|t| t.is_some())
}

/// The mapping of the module docs; the flag is false when a non-finite value was replaced.
fn material_from_mtl(m: &tobj::Material) -> (Material, bool) {
    let mut clean = true;
    let mut finite3 = |v: Option<[f32; 3]>| match v {
        Some(c) if c.iter().all(|x| x.is_finite()) => Some(Vec3::from(c)),
        Some(_) => {
            clean = false;
            None
        }
        None => None,
    };
    let kd_colour = finite3(m.diffuse);
    let ks_colour = finite3(m.specular);
    let mut finite = |v: Option<f32>| match v {
        Some(x) if x.is_finite() => Some(x),
        Some(_) => {
            clean = false;
            None
        }
        None => None,
    };
    let shine = finite(m.shininess);
    let dissolve = finite(m.dissolve);
    let tr = finite(
        m.unknown_param
            .get("Tr")
            .and_then(|t| t.split_whitespace().next())
            .and_then(|t| t.parse::<f32>().ok()),
    );
    let ior = finite(m.optical_density);
    let reflects = matches!(m.illumination_model, Some(3 | 5 | 7));
    let ks = if reflects {
        ks_colour.map_or(0.0, |c| (c.element_sum() / 3.0).clamp(0.0, 1.0))
    } else {
        0.0
    };
    let transmittance = match (dissolve, tr) {
        (Some(d), _) => 1.0 - d.clamp(0.0, 1.0),
        (None, Some(t)) => t.clamp(0.0, 1.0),
        (None, None) => 0.0,
    };
    let material = Material {
        color: kd_colour.map_or(Material::default().color, |c| c.max(Vec3::ZERO)),
        kd: 1.0,
        ks,
        shine: shine.map_or(DEFAULT_SHINE, |s| s.max(0.0)),
        transmittance,
        ior: ior.filter(|&x| x > 0.0).unwrap_or(1.0),
        texture: None,
    };
    (material, clean)
}

mod textures;

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_textures;
