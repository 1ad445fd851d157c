//! Tests of the OBJ loader: triangulation, materials from in-memory MTL, normals, errors with
//! their line and element, files with material libraries, and no-panic property tests.

use super::*;
use proptest::prelude::*;
use std::path::PathBuf;

fn path() -> &'static Path {
    Path::new("model.obj")
}

fn no_mtl(_: &Path) -> Result<Vec<u8>, String> {
    Err("no such file".to_owned())
}

fn ok_with(text: &str, mtl: &dyn Fn(&Path) -> Result<Vec<u8>, String>) -> Scene {
    match parse(text.as_bytes(), path(), mtl) {
        Ok(s) => s,
        Err(e) => panic!("unexpected error: {e}\n--- input ---\n{text}"),
    }
}

fn ok(text: &str) -> Scene {
    ok_with(text, &no_mtl)
}

#[track_caller]
fn assert_err(text: &str, line: usize, fragment: &str) {
    match parse(text.as_bytes(), path(), &no_mtl) {
        Err(LoadError::Parse {
            path: p,
            line: l,
            message,
        }) => {
            assert_eq!(p, PathBuf::from("model.obj"));
            assert_eq!(l, line, "wrong line for: {message}");
            assert!(
                message.contains(fragment),
                "message {message:?} lacks {fragment:?}"
            );
        }
        other => panic!("expected a parse error, got {other:?}\n--- input ---\n{text}"),
    }
}

/// Invariants every loaded scene satisfies.
fn check_invariants(s: &Scene) {
    assert!(!s.is_empty());
    assert!(s.camera.is_none() && s.lights.is_empty() && s.spheres.is_empty());
    let n_mat = s.materials.len() as u32;
    for m in &s.meshes {
        assert!(m.material < n_mat);
        assert!(!m.triangles.is_empty());
        assert!(m.positions.iter().all(|v| v.is_finite()));
        if let Some(n) = &m.normals {
            assert_eq!(n.len(), m.positions.len());
            assert!(n.iter().all(|v| v.is_finite() && v.length() > 0.0));
        }
        let len = m.positions.len() as u32;
        assert!(m.triangles.iter().flatten().all(|&i| i < len));
    }
    for m in &s.materials {
        assert!(m.color.is_finite() && m.color.min_element() >= 0.0);
        assert!((0.0..=1.0).contains(&m.ks) && m.kd.is_finite() && m.shine.is_finite());
        assert!((0.0..=1.0).contains(&m.transmittance) && m.ior > 0.0);
    }
}

/// The triangles as vertex positions, mesh by mesh.
fn soup(s: &Scene) -> Vec<[Vec3; 3]> {
    // Positions come from f32 files: the f32 view compares them exactly.
    s.meshes
        .iter()
        .flat_map(|m| {
            m.triangles
                .iter()
                .map(|t| t.map(|i| m.positions[i as usize].as_vec3()))
        })
        .collect()
}

const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

// ---------------------------------------------------------------------------------------------
// Geometry

#[test]
fn polygons_are_fan_triangulated() {
    let s = ok(&format!("{QUAD}f 1 2 3 4\n"));
    check_invariants(&s);
    assert_eq!(s.meshes.len(), 1);
    assert_eq!(
        soup(&s),
        vec![
            [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0)],
            [Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]
        ]
    );
    assert!(s.meshes[0].normals.is_none());
    assert_eq!(s.materials, vec![Material::default()]);
    // A pentagon: 3 triangles; relative indices count back from the face.
    let s = ok("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf -5 -4 -3 -2 -1\n");
    assert_eq!(s.triangle_count(), 3);
    assert_eq!(soup(&s)[2][2], Vec3::Y);
}

#[test]
fn w_divides_and_colours_are_ignored() {
    let s = ok("v 2 4 6 2\nv 1 0 0 0.5 0.5 0.5\nv 0 1 0\nf 1 2 3\n");
    assert_eq!(soup(&s)[0], [Vec3::new(1.0, 2.0, 3.0), Vec3::X, Vec3::Y]);
    // Only some vertices coloured: tobj would fail on the others; the colours are dropped.
    let s = ok("v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_eq!(s.triangle_count(), 1);
}

#[test]
fn vertex_normals_and_zero_normals() {
    let s = ok(&format!(
        "{QUAD}vn 0 0 1\nvn 0 0 0\nf 1//1 2//1 3//1\nf 1//2 3//2 4//2\n"
    ));
    check_invariants(&s);
    assert_eq!(s.meshes.len(), 2);
    let smooth = s.meshes.iter().find(|m| m.normals.is_some()).unwrap();
    assert_eq!(smooth.triangles.len(), 1);
    assert_eq!(smooth.normals.as_ref().unwrap(), &vec![Vec3::Z; 3]);
    assert!(s.warnings.iter().any(|w| w == WARN_ZERO_NORMALS));
    // Normals on some faces of an object only: that object is flat.
    let s = ok(&format!("{QUAD}vn 0 0 1\nf 1//1 2//1 3//1\nf 1 3 4\n"));
    assert!(s.meshes.iter().all(|m| m.normals.is_none()));
    assert!(s.warnings.iter().any(|w| w == WARN_PARTIAL_NORMALS));
}

#[test]
fn polylines_and_short_faces_are_skipped() {
    let s = ok(&format!("{QUAD}l 1 2 3 4\nf 1 2\nf 1 2 3\n"));
    assert_eq!(s.triangle_count(), 1);
    assert!(s.warnings.iter().any(|w| w == WARN_POLYLINES));
    assert!(s.warnings.iter().any(|w| w == WARN_SHORT_FACES));
}

// ---------------------------------------------------------------------------------------------
// Materials

const MTL: &str = "\
newmtl red
Kd 1 0 0
Ks 0.5 0.5 0.5
Ns 50
illum 2

newmtl mirror
Kd 0.1 0.1 0.1
Ks 0.9 0.6 0.3
Ns 200
illum 3
d 0.75
Ni 1.5

newmtl short
Kd 0.5
Ks 0.25 0.5
illum 5
map_Kd wood.png
";

fn mtl_lib(name: &Path) -> Result<Vec<u8>, String> {
    match name.to_str() {
        Some("lib.mtl") => Ok(MTL.as_bytes().to_vec()),
        _ => Err(format!("{} not found", name.display())),
    }
}

#[test]
fn mtl_mapping_and_one_mesh_per_material() {
    let text = format!(
        "mtllib lib.mtl\n{QUAD}usemtl red\nf 1 2 3\no other\nusemtl mirror\nf 1 3 4\n\
         usemtl red\nf 2 3 4\nusemtl short\nf 1 2 4\nusemtl nothing\nf 1 2 3\n"
    );
    let s = ok_with(&text, &mtl_lib);
    check_invariants(&s);
    // red (2 faces in two objects: one mesh), mirror, short, and the unknown name's default.
    assert_eq!(s.materials.len(), 4);
    assert_eq!(s.meshes.len(), 4);
    let by_colour = |c: Vec3| {
        let k = s.materials.iter().position(|m| m.color == c).unwrap() as u32;
        (
            s.materials[k as usize],
            s.meshes
                .iter()
                .filter(|m| m.material == k)
                .map(|m| m.triangles.len())
                .sum::<usize>(),
        )
    };
    let (red, n) = by_colour(Vec3::X);
    assert_eq!(n, 2);
    // illum 2: no mirror, hence ks 0 (the highlight is lost, as documented).
    assert_eq!((red.kd, red.ks, red.shine), (1.0, 0.0, 50.0));
    let (mirror, _) = by_colour(Vec3::splat(0.1));
    assert!((mirror.ks - 0.6).abs() < 1e-6, "mean of Ks");
    assert_eq!(mirror.shine, 200.0);
    assert!((mirror.transmittance - 0.25).abs() < 1e-6);
    assert_eq!(mirror.ior, 1.5);
    // `Kd 0.5` is grey 0.5, `Ks 0.25 0.5` is 0.25 0.5 0.25; no Ns: 1000.
    let (short, _) = by_colour(Vec3::splat(0.5));
    assert!((short.ks - 1.0 / 3.0).abs() < 1e-6);
    assert_eq!(short.shine, DEFAULT_SHINE);
    let (default, _) = by_colour(Material::default().color);
    assert_eq!(default, Material::default());
    assert!(
        s.warnings.iter().any(|x| x == WARN_MTL_REWRITTEN),
        "{:?}",
        s.warnings
    );
    // `map_Kd wood.png` cannot be read through `parse`: a warning naming it and the material.
    assert!(s
        .warnings
        .iter()
        .any(|w| w.contains("\"wood.png\"") && w.contains("\"short\"")));
    assert!(s.warnings.iter().any(|w| w.contains("\"nothing\"")));
}

/// Glass is `d` (or `Tr`) with `Ni`; `Tf`, which exporters write on opaque materials too, is
/// not read.
#[test]
fn transparency_comes_from_dissolve_and_ni_not_tf() {
    const GLASS: &str = "newmtl glass\nKd 1 1 1\nd 0\nNi 1.45\nTf 0.9 1 0.9\n\
                         newmtl tr\nKd 1 1 1\nTr 0.6\n\
                         newmtl opaque\nKd 1 0 0\nd 1\nNi 1.5\nTf 1 1 1\n";
    let lib = |name: &Path| match name.to_str() {
        Some("glass.mtl") => Ok(GLASS.as_bytes().to_vec()),
        _ => Err("not found".to_owned()),
    };
    let text = format!(
        "mtllib glass.mtl\n{QUAD}usemtl glass\nf 1 2 3\nusemtl tr\nf 1 3 4\n\
         usemtl opaque\nf 2 3 4\n"
    );
    let s = ok_with(&text, &lib);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let by_order = |i: usize| s.materials[s.meshes[i].material as usize];
    let (glass, tr, opaque) = (by_order(0), by_order(1), by_order(2));
    assert_eq!((glass.transmittance, glass.ior), (1.0, 1.45));
    assert!(
        (tr.transmittance - 0.6).abs() < 1e-6 && tr.ior == 1.0,
        "{tr:?}"
    );
    assert!(!opaque.is_transmitter(), "{opaque:?}");
}

#[test]
fn missing_or_broken_libraries_are_warnings() {
    let s = ok(&format!("mtllib gone.mtl\nusemtl red\n{QUAD}f 1 2 3\n"));
    assert_eq!(s.materials, vec![Material::default()]);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("\"gone.mtl\"") && w.contains("no such file")),
        "{:?}",
        s.warnings
    );
    // An MTL tobj rejects (an empty material name): a warning too.
    let broken = |_: &Path| Ok(b"newmtl\nKd 1 0 0\n".to_vec());
    let s = ok_with(&format!("mtllib x.mtl\nusemtl a\n{QUAD}f 1 2 3\n"), &broken);
    assert_eq!(s.materials, vec![Material::default()]);
    assert!(s.warnings.iter().any(|w| w.contains("\"x.mtl\"")));
    // Non-finite values are replaced.
    let nan = |_: &Path| Ok(b"newmtl a\nKd nan 0 0\nNs inf\n".to_vec());
    let s = ok_with(&format!("mtllib x.mtl\nusemtl a\n{QUAD}f 1 2 3\n"), &nan);
    check_invariants(&s);
    assert_eq!(s.materials[0].color, Material::default().color);
    assert!(s.warnings.iter().any(|w| w == WARN_NON_FINITE_MTL));
}

// ---------------------------------------------------------------------------------------------
// Errors

#[test]
fn non_finite_and_malformed_vertices() {
    assert_err(
        "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n",
        2,
        "vertex 2: position 1 NaN 0 is not finite",
    );
    assert_err("v 0 0 1e39\n", 1, "vertex 1: position 0 0 inf");
    assert_err("v 0 0 1 0\n", 1, "vertex 1: w is 0");
    assert_err(
        "v 0 0\n",
        1,
        "vertex 1: expected a number for z, found the end",
    );
    assert_err("# c\nv 0 x 0\n", 2, "for y, found \"x\"");
    assert_err("v 0 0 0 1 2\n", 1, "found 5 numbers");
    assert_err("vn 0 0 inf\n", 1, "normal 1: 0 0 inf is not finite");
    assert_err("vt 0\n", 1, "texture coordinate 1: expected a number for v");
}

#[test]
fn faces_out_of_range_or_malformed() {
    assert_err(
        &format!("{QUAD}f 1 2 3\nf 1 2 9\n"),
        6,
        "face 2: vertex index 9 is out of range",
    );
    assert_err(
        &format!("{QUAD}f 1 2 -5\n"),
        5,
        "vertex index -5 is out of range (relative",
    );
    assert_err(
        &format!("{QUAD}f 0 1 2\n"),
        5,
        "index 0 is out of range (OBJ indices start at 1)",
    );
    assert_err(
        &format!("{QUAD}f 1/1 2/1 3/1\n"),
        5,
        "texture coordinate index 1 is out of range",
    );
    assert_err(
        &format!("{QUAD}vn 0 0 1\nf 1//2 2//1 3//1\n"),
        6,
        "normal index 2",
    );
    assert_err(
        &format!("{QUAD}f 1 2 x\n"),
        5,
        "face 1: expected corners like",
    );
    assert_err(
        &format!("{QUAD}vt 0 0\nvn 0 0 1\nf 1/1/1/1 2 3\n"),
        7,
        "at most three indices",
    );
    assert_err(&format!("{QUAD}f\n"), 5, "face 1: expected vertex indices");
    assert_err(
        &format!("{QUAD}vn 0 0 1\nf //1 2 3\n"),
        6,
        "has no vertex index",
    );
    // Forward references (a vertex defined after the face) are refused too.
    assert_err(
        "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n",
        3,
        "2 vertices are defined",
    );
    assert_err(
        &format!("{QUAD}usemtl\nf 1 2 3\n"),
        5,
        "material name after `usemtl`",
    );
    // Huge relative and absolute indices: errors, not overflows in tobj.
    assert_err(
        &format!("{QUAD}vn 0 0 1\nf 1//-99999999999 2//1 3//1\n"),
        6,
        "normal index -99999999999",
    );
    assert_err(
        &format!("{QUAD}f 1 2 9223372036854775807\n"),
        5,
        "out of range",
    );
}

#[test]
fn empty_and_non_utf8() {
    for text in [
        "",
        "# nothing\n",
        "v 0 0 0\nv 1 0 0\n",
        "mtllib x.mtl\n",
        "v 0 0 0\nf 1 1\n",
    ] {
        match parse(text.as_bytes(), path(), &no_mtl) {
            Err(LoadError::Empty { path: p }) => assert_eq!(p, PathBuf::from("model.obj")),
            other => panic!("expected Empty for {text:?}, got {other:?}"),
        }
    }
    // Latin-1 in a comment: a warning; in an object name or a number: an error on its line.
    let s = parse(
        b"# caf\xe9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        path(),
        &no_mtl,
    )
    .unwrap();
    assert!(s.warnings.iter().any(|w| w == WARN_NOT_UTF8));
    match parse(b"v 0 0 0\no caf\xe9\n", path(), &no_mtl) {
        Err(LoadError::Parse { line, message, .. }) => {
            assert_eq!(line, 2);
            assert!(message.contains("not UTF-8"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Files

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sahara-scene-obj-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn files_with_material_libraries() {
    let root = temp_dir("libs");
    let models = root.join("models");
    std::fs::create_dir_all(models.join("mat")).unwrap();
    std::fs::write(models.join("mat/lib.mtl"), MTL).unwrap();
    std::fs::write(root.join("outside.mtl"), MTL).unwrap();
    std::fs::write(models.join("a.mtl"), "newmtl a\nKd 0 1 0\n").unwrap();
    std::fs::write(models.join("b.mtl"), "newmtl b\nKd 0 0 1\n").unwrap();
    let write = |name: &str, text: String| {
        let p = models.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let inside = write(
        "in.obj",
        format!("mtllib mat/lib.mtl\n{QUAD}usemtl red\nf 1 2 3\n"),
    );
    let s = crate::load(&inside).unwrap();
    assert_eq!(s.materials[0].color, Vec3::X);
    assert!(
        !s.warnings.iter().any(|w| w.contains("library")),
        "{:?}",
        s.warnings
    );
    // Two libraries on one line.
    let two = write(
        "two.obj",
        format!("mtllib a.mtl b.mtl\n{QUAD}usemtl b\nf 1 2 3\n"),
    );
    assert_eq!(crate::load(&two).unwrap().materials[0].color, Vec3::Z);
    // Outside the folder: refused by default (a warning), read when allowed.
    let out = write(
        "out.obj",
        format!("mtllib ../outside.mtl\n{QUAD}usemtl red\nf 1 2 3\n"),
    );
    let s = crate::load(&out).unwrap();
    assert_eq!(s.materials, vec![Material::default()]);
    assert!(s
        .warnings
        .iter()
        .any(|w| w.contains("outside the model's folder")));
    let allow = LoadOptions {
        allow_outside_uris: true,
    };
    assert_eq!(
        crate::load_with(&out, &allow).unwrap().materials[0].color,
        Vec3::X
    );
    let abs = write(
        "abs.obj",
        format!(
            "mtllib {}\n{QUAD}usemtl red\nf 1 2 3\n",
            root.join("outside.mtl").display()
        ),
    );
    assert_eq!(
        crate::load(&abs).unwrap().materials,
        vec![Material::default()]
    );
    assert_eq!(
        crate::load_with(&abs, &allow).unwrap().materials[0].color,
        Vec3::X
    );
    // A folder named as a library: a warning, not a hang or an error.
    let dir = write("dir.obj", format!("mtllib mat\n{QUAD}f 1 2 3\n"));
    assert!(crate::load(&dir).unwrap().warnings[0].contains("not a regular file"));
    // Missing OBJ: an I/O error naming it.
    let missing = models.join("missing.obj");
    match crate::load(&missing) {
        Err(LoadError::Io { path: p, .. }) => assert_eq!(p, missing),
        other => panic!("expected Io, got {other:?}"),
    }
    std::fs::remove_dir_all(&root).unwrap();
}

// ---------------------------------------------------------------------------------------------
// Properties

const VALID: &str = "\
# a small OBJ
mtllib lib.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0 1
v 0.5 0.5 1
vt 0 0
vt 1 1
vn 0 0 1
vn 0 0 0
o first
usemtl red
f 1/1/1 2/2/1 3/1/1 4/2/1
g second
usemtl mirror
f -5//2 -4//2 -1//1
f 3 4 5
l 1 2
usemtl short
f 1 5 2
";

const REPLACEMENTS: &[&str] = &[
    "0",
    "1",
    "-1",
    "2",
    "5",
    "-6",
    "99",
    "0.5",
    "nan",
    "inf",
    "-inf",
    "1e40",
    "v",
    "vn",
    "vt",
    "f",
    "l",
    "o",
    "g",
    "usemtl",
    "mtllib",
    "red",
    "#",
    "\n",
    "/",
    "//",
    "1/1",
    "1//1",
    "1/1/1",
    "-1/-1/-1",
    "1/2/3/4",
    "9223372036854775807",
    "-9223372036854775808",
    "\u{e9}",
    "\u{a0}",
    "lib.mtl",
    "\t",
    "\r\n",
];

fn mutate(base: &str, ops: &[(u8, usize, usize)], cut: Option<usize>) -> String {
    crate::fuzz::mutate(base, &[' ', '\n'], REPLACEMENTS, " ", ops, cut)
}

/// Loading returns a value (never panics); a parse error's line exists; a scene satisfies the
/// invariants.
fn check_any(bytes: &[u8], mtl: &dyn Fn(&Path) -> Result<Vec<u8>, String>) {
    match parse(bytes, path(), mtl) {
        Ok(s) => check_invariants(&s),
        Err(LoadError::Parse { line, .. }) => {
            assert!(line >= 1 && line <= bytes.split(|&b| b == b'\n').count());
        }
        Err(LoadError::Empty { .. }) => {}
        Err(e) => panic!("unexpected error kind: {e}"),
    }
}

proptest! {
    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        check_any(&bytes, &mtl_lib);
    }

    #[test]
    fn mutated_valid_obj_never_panics(
        ops in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<usize>()), 0..6),
        cut in proptest::option::of(any::<usize>()),
    ) {
        check_any(mutate(VALID, &ops, cut).as_bytes(), &mtl_lib);
    }

    #[test]
    fn mutated_mtl_never_panics(
        ops in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<usize>()), 0..6),
        cut in proptest::option::of(any::<usize>()),
        bytes in proptest::collection::vec(any::<u8>(), 0..100),
    ) {
        let text = mutate(MTL, &ops, cut);
        check_any(VALID.as_bytes(), &|_| Ok(text.clone().into_bytes()));
        check_any(VALID.as_bytes(), &|_| Ok(bytes.clone()));
    }
}
