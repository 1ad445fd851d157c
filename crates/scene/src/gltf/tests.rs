//! Tests of the glTF loader on files the tests write: node hierarchies (TRS and matrices), a
//! camera, lights, external, data-URI and GLB buffers, refused URIs, errors naming the element,
//! material mapping, and no-panic property tests.

use super::document::{CHUNK_BIN, CHUNK_JSON};
use super::*;
use glam::{DVec3, Vec3};
use proptest::prelude::*;
use serde_json::{json, Value};

const TOL: f64 = 1e-5;

#[track_caller]
fn assert_near(a: impl Into<glam::DVec3>, b: impl Into<glam::DVec3>) {
    let (a, b) = (a.into(), b.into());
    assert!((a - b).abs().max_element() < TOL, "{a} is not near {b}");
}

/// One triangle (0,0,0) (1,0,0) (0,1,0) with normals +Z and u16 indices 0 1 2: 80 bytes.
fn triangle_bin(indices: [u16; 3]) -> Vec<u8> {
    let mut b = Vec::new();
    for v in [
        0f32, 0., 0., 1., 0., 0., 0., 1., 0., 0., 0., 1., 0., 0., 1., 0., 0., 1.,
    ] {
        b.extend(v.to_le_bytes());
    }
    for i in indices {
        b.extend(i.to_le_bytes());
    }
    b.extend([0, 0]);
    b
}

pub(super) fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                out.push(char::from(A[(n >> (18 - 6 * k) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn data_uri(bytes: &[u8]) -> String {
    format!("data:application/octet-stream;base64,{}", base64(bytes))
}

/// A document around `triangle_bin`'s layout; `buffer` is the buffer object, `nodes` and
/// `scene_nodes` the hierarchy (mesh 0 is the triangle, camera 0 a perspective camera, lights 0..3
/// a point, a spot and a directional light).
fn doc(buffer: Value, nodes: Value, scene_nodes: Value) -> Value {
    json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1.0, 0.5, 0.25], "intensity": 2.0},
            {"type": "spot", "spot": {}, "intensity": 1.0},
            {"type": "directional", "intensity": 3.0}
        ]}},
        "scene": 0,
        "scenes": [{"nodes": scene_nodes}],
        "nodes": nodes,
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "aspectRatio": 1.5}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1.0, 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.0}}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 36},
            {"buffer": 0, "byteOffset": 72, "byteLength": 6}
        ],
        "buffers": [buffer]
    })
}

fn one_node() -> Value {
    json!([{"mesh": 0}])
}

/// Node 0: translation (10,0,0), 90° about +Z, scale 2, parent of node 1: a matrix translating by
/// (0,0,1), with the mesh. Node 2: the camera at (5,0,0) turned 90° about +Y (looking along −X).
/// Nodes 3, 4, 5: the point light at (1,2,3), the spot at (0,5,0), the directional light.
fn hierarchy() -> (Value, Value) {
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let nodes = json!([
        {"translation": [10.0, 0.0, 0.0], "rotation": [0.0, 0.0, s, s], "scale": [2.0, 2.0, 2.0], "children": [1]},
        {"matrix": [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0], "mesh": 0},
        {"translation": [5.0, 0.0, 0.0], "rotation": [0.0, s, 0.0, s], "camera": 0},
        {"translation": [1.0, 2.0, 3.0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"translation": [0.0, 5.0, 0.0], "extensions": {"KHR_lights_punctual": {"light": 1}}},
        {"extensions": {"KHR_lights_punctual": {"light": 2}}}
    ]);
    (nodes, json!([0, 2, 3, 4, 5]))
}

pub(super) fn glb(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
    let pad = |v: &mut Vec<u8>, with: u8| {
        while !v.len().is_multiple_of(4) {
            v.push(with);
        }
    };
    let mut j = json.to_vec();
    pad(&mut j, b' ');
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend(0u32.to_le_bytes()); // length, below
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(CHUNK_JSON.to_le_bytes());
    out.extend(&j);
    if let Some(bin) = bin {
        let mut b = bin.to_vec();
        pad(&mut b, 0);
        out.extend((b.len() as u32).to_le_bytes());
        out.extend(CHUNK_BIN.to_le_bytes());
        out.extend(&b);
    }
    let len = out.len() as u32;
    out[8..12].copy_from_slice(&len.to_le_bytes());
    out
}

pub(super) fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sahara-scene-gltf-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn parse_value(v: &Value) -> Result<Scene, LoadError> {
    parse(
        v.to_string().as_bytes(),
        Path::new("/nonexistent-sahara/m.gltf"),
        &LoadOptions::default(),
    )
}

fn ok_value(v: &Value) -> Scene {
    parse_value(v).unwrap_or_else(|e| panic!("unexpected error: {e}"))
}

/// The element and message of an element error (panics on anything else).
#[track_caller]
fn element_err(r: Result<Scene, LoadError>) -> (String, String) {
    match r {
        Err(LoadError::Element {
            element, message, ..
        }) => (element, message),
        other => panic!("expected an element error, got {other:?}"),
    }
}

/// Invariants every loaded scene satisfies.
fn check_invariants(s: &Scene) {
    assert!(!s.is_empty());
    let n_mat = s.materials.len() as u32;
    for m in &s.meshes {
        assert!(m.material < n_mat);
        assert!(!m.triangles.is_empty());
        assert!(m.positions.iter().all(|v| v.is_finite()));
        if let Some(n) = &m.normals {
            assert_eq!(n.len(), m.positions.len());
            assert!(n.iter().all(|v| (v.length() - 1.0).abs() < 1e-3));
        }
        let len = m.positions.len() as u32;
        assert!(m.triangles.iter().flatten().all(|&i| i < len));
    }
    for m in &s.materials {
        assert!(m.color.is_finite() && (0.0..=1.0).contains(&m.ks) && (0.0..=1.0).contains(&m.kd));
        assert!((1.0..=1e4).contains(&m.shine));
    }
    for l in &s.lights {
        assert!(l.position.is_finite() && l.color.is_some_and(|c| c.is_finite()));
    }
    if let Some(c) = &s.camera {
        assert!(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0 && c.from != c.at);
        assert!(c.from.is_finite() && c.at.is_finite() && c.up.is_finite());
    }
}

/// Checks the scene of `hierarchy()`.
fn check_hierarchy(s: &Scene) {
    check_invariants(s);
    assert_eq!(s.meshes.len(), 1);
    let m = &s.meshes[0];
    let tri = m.triangles[0].map(|i| m.positions[i as usize]);
    assert_near(tri[0], Vec3::new(10.0, 0.0, 2.0));
    assert_near(tri[1], Vec3::new(10.0, 2.0, 2.0));
    assert_near(tri[2], Vec3::new(8.0, 0.0, 2.0));
    for n in m.normals.as_ref().unwrap() {
        assert_near(*n, Vec3::Z);
    }
    let c = s.camera.unwrap();
    assert_near(c.from, Vec3::new(5.0, 0.0, 0.0));
    assert_near(c.at, Vec3::ZERO);
    assert_near(c.up, Vec3::Y);
    assert!((c.fov_y_deg - 0.8f64.to_degrees()).abs() < 1e-4);
    assert_eq!(c.hither, f64::from(0.1f32)); // glTF stores f32
    assert_eq!(s.lights.len(), 3);
    assert_near(s.lights[0].position, Vec3::new(1.0, 2.0, 3.0));
    assert_near(s.lights[0].color.unwrap(), Vec3::new(2.0, 1.0, 0.5));
    assert_near(s.lights[1].position, Vec3::new(0.0, 5.0, 0.0));
    assert!(matches!(s.lights[1].kind, crate::LightKind::Spot { .. }));
    // Directional, travelling along the node's −Z.
    assert_eq!(
        s.lights[2].kind,
        crate::LightKind::Directional {
            direction: DVec3::NEG_Z
        }
    );
    assert_near(s.lights[2].color.unwrap(), Vec3::splat(3.0));
    // Smooth metal: a mirror.
    let mat = s.materials[m.material as usize];
    assert_eq!(
        (mat.color, mat.ks, mat.kd, mat.shine),
        (Vec3::new(0.5, 0.25, 1.0), 1.0, 0.0, 1e4)
    );
}

// ---------------------------------------------------------------------------------------------
// Buffers and files

#[test]
fn hierarchy_with_a_data_uri_buffer() {
    let (nodes, roots) = hierarchy();
    let bin = triangle_bin([0, 1, 2]);
    let v = doc(
        json!({"byteLength": 80, "uri": data_uri(&bin)}),
        nodes,
        roots,
    );
    check_hierarchy(&ok_value(&v));
}

#[test]
fn hierarchy_with_an_external_buffer() {
    let dir = temp_dir("external");
    std::fs::create_dir_all(dir.join("bin")).unwrap();
    std::fs::write(dir.join("bin/tri angle.bin"), triangle_bin([0, 1, 2])).unwrap();
    let (nodes, roots) = hierarchy();
    let v = doc(
        json!({"byteLength": 80, "uri": "bin/tri%20angle.bin"}),
        nodes,
        roots,
    );
    let p = dir.join("scene.gltf");
    std::fs::write(&p, v.to_string()).unwrap();
    check_hierarchy(&crate::load(&p).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn hierarchy_in_a_glb() {
    let dir = temp_dir("glb");
    let (nodes, roots) = hierarchy();
    let v = doc(json!({"byteLength": 80}), nodes, roots);
    let bytes = glb(v.to_string().as_bytes(), Some(&triangle_bin([0, 1, 2])));
    let p = dir.join("scene.GLB");
    std::fs::write(&p, &bytes).unwrap();
    check_hierarchy(&crate::load(&p).unwrap());
    // Truncated: the header's length is longer than the file.
    let t = dir.join("truncated.glb");
    std::fs::write(&t, &bytes[..bytes.len() - 10]).unwrap();
    let (element, message) = element_err(crate::load(&t));
    assert_eq!(element, "GLB header");
    assert!(message.contains("truncated file"), "{message}");
    // A BIN chunk shorter than the buffer.
    let v = doc(json!({"byteLength": 80}), one_node(), json!([0]));
    let short = glb(
        v.to_string().as_bytes(),
        Some(&triangle_bin([0, 1, 2])[..40]),
    );
    let (element, message) = element_err(parse(&short, &p, &LoadOptions::default()));
    assert_eq!(element, "buffer 0");
    assert!(
        message.contains("byteLength is 80, but its data has only 40 bytes"),
        "{message}"
    );
    // No BIN chunk at all.
    let none = glb(v.to_string().as_bytes(), None);
    let (element, message) = element_err(parse(&none, &p, &LoadOptions::default()));
    assert_eq!(element, "buffer 0");
    assert!(message.contains("no GLB BIN chunk"), "{message}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn not_a_glb() {
    let p = Path::new("x.glb");
    let o = LoadOptions::default();
    for (bytes, fragment) in [
        (&b"hello world"[..], "it starts with \"hell\""),
        (&b"  {\"asset\": {}}"[..], "name it .gltf"),
        (&b""[..], "the file is empty"),
        (&b"gl"[..], "only 2 bytes"),
    ] {
        let (element, message) = element_err(parse(bytes, p, &o));
        assert_eq!(element, "GLB header");
        assert!(message.contains("not a binary glTF file"), "{message}");
        assert!(message.contains(fragment), "{message}");
    }
    let (_, message) = element_err(parse(b"glTF\x02\0\0\0", p, &o));
    assert!(
        message.contains("truncated: the file has 8 bytes"),
        "{message}"
    );
    let (_, message) = element_err(parse(b"glTF\x01\0\0\0\x0c\0\0\0", p, &o));
    assert!(message.contains("GLB version 1"), "{message}");
    // A chunk longer than the file.
    let mut b = glb(b"{}", None);
    b[12] = 200;
    let (element, message) = element_err(parse(&b, p, &o));
    assert_eq!(element, "GLB chunk 0");
    assert!(message.contains("200 bytes"), "{message}");
}

#[test]
fn outside_uris_are_refused_unless_allowed() {
    let root = temp_dir("outside");
    let models = root.join("models");
    std::fs::create_dir_all(&models).unwrap();
    std::fs::write(root.join("outside.bin"), triangle_bin([0, 1, 2])).unwrap();
    let abs = root.join("outside.bin").display().to_string();
    let allow = LoadOptions {
        allow_outside_uris: true,
    };
    for (name, uri) in [
        ("rel", "../outside.bin".to_owned()),
        ("abs", abs.clone()),
        ("file", format!("file://{abs}")),
    ] {
        let v = doc(
            json!({"byteLength": 80, "uri": uri}),
            one_node(),
            json!([0]),
        );
        let p = models.join(format!("{name}.gltf"));
        std::fs::write(&p, v.to_string()).unwrap();
        match crate::load(&p) {
            Err(e @ LoadError::OutsideUri { .. }) => {
                let text = e.to_string();
                assert!(text.contains("buffer 0") && text.contains(&uri), "{text}");
            }
            other => panic!("{uri}: expected OutsideUri, got {other:?}"),
        }
        assert_eq!(
            crate::load_with(&p, &allow).unwrap().triangle_count(),
            1,
            "{uri}"
        );
    }
    // A symbolic link inside the folder that leads out of it.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(root.join("outside.bin"), models.join("link.bin")).unwrap();
        let v = doc(
            json!({"byteLength": 80, "uri": "link.bin"}),
            one_node(),
            json!([0]),
        );
        let p = models.join("link.gltf");
        std::fs::write(&p, v.to_string()).unwrap();
        assert!(matches!(crate::load(&p), Err(LoadError::OutsideUri { .. })));
        assert!(crate::load_with(&p, &allow).is_ok());
    }
    // Other schemes are never read; a missing file names the buffer.
    let v = doc(
        json!({"byteLength": 80, "uri": "http://example.invalid/x.bin"}),
        one_node(),
        json!([0]),
    );
    let (element, message) = element_err(parse_value(&v));
    assert_eq!(element, "buffer 0");
    assert!(message.contains("scheme \"http\""), "{message}");
    let v = doc(
        json!({"byteLength": 80, "uri": "missing.bin"}),
        one_node(),
        json!([0]),
    );
    let p = models.join("missing.gltf");
    std::fs::write(&p, v.to_string()).unwrap();
    let (element, message) = element_err(crate::load(&p));
    assert_eq!(element, "buffer 0");
    assert!(message.contains("cannot read \"missing.bin\""), "{message}");
    std::fs::remove_dir_all(&root).unwrap();
}

// ---------------------------------------------------------------------------------------------
// Errors

#[test]
fn sizes_and_indices_are_checked() {
    let uri = data_uri(&triangle_bin([0, 1, 5]));
    let v = doc(
        json!({"byteLength": 80, "uri": uri}),
        one_node(),
        json!([0]),
    );
    let (element, message) = element_err(parse_value(&v));
    assert_eq!(element, "mesh 0 primitive 0 (accessor 2)");
    assert!(
        message.contains("index 5 (entry 2) is out of range for 3 vertices"),
        "{message}"
    );

    let good = data_uri(&triangle_bin([0, 1, 2]));
    let mut v = doc(
        json!({"byteLength": 80, "uri": good}),
        one_node(),
        json!([0]),
    );
    v["accessors"][0]["count"] = json!(10);
    v["accessors"][1]["count"] = json!(10);
    let (element, message) = element_err(parse_value(&v));
    assert_eq!(element, "mesh 0 primitive 0 (accessor 0)");
    assert!(
        message.contains(
            "count 10 × stride 12 from offset 0 needs 120 bytes, but buffer view 0 has 36"
        ),
        "{message}"
    );

    let mut v = doc(
        json!({"byteLength": 80, "uri": good}),
        one_node(),
        json!([0]),
    );
    v["accessors"][0]["count"] = json!(1u64 << 62);
    let (_, message) = element_err(parse_value(&v));
    assert!(message.contains("needs more than 2^64 bytes"), "{message}");

    let mut v = doc(
        json!({"byteLength": 80, "uri": good}),
        one_node(),
        json!([0]),
    );
    v["bufferViews"][1]["byteOffset"] = json!(70);
    let (element, message) = element_err(parse_value(&v));
    assert_eq!(element, "buffer view 1");
    assert!(message.contains("exceeds buffer 0 (80 bytes)"), "{message}");

    let mut v = doc(
        json!({"byteLength": 800, "uri": good}),
        one_node(),
        json!([0]),
    );
    let (element, message) = element_err(parse_value(&v));
    assert_eq!(element, "buffer 0");
    assert!(message.contains("byteLength is 800"), "{message}");

    v["buffers"][0] = json!({"byteLength": 80, "uri": "data:application/octet-stream;base64,@@"});
    let (_, message) = element_err(parse_value(&v));
    assert!(message.contains("not valid base64"), "{message}");
}

#[test]
fn bad_documents() {
    let good = data_uri(&triangle_bin([0, 1, 2]));
    // JSON syntax error in a .gltf: a parse error with its line.
    match parse(
        b"{\n\"asset\": {\"version\": \"2.0\"},\n]\n",
        Path::new("x.gltf"),
        &LoadOptions::default(),
    ) {
        Err(LoadError::Parse { line, message, .. }) => {
            assert_eq!(line, 3);
            assert!(message.contains("invalid glTF JSON"), "{message}");
        }
        other => panic!("expected Parse, got {other:?}"),
    }
    // Validation: a node's mesh out of range.
    let v = doc(
        json!({"byteLength": 80, "uri": good}),
        json!([{"mesh": 7}]),
        json!([0]),
    );
    let (element, message) = element_err(parse_value(&v));
    assert_eq!(element, "nodes[0].mesh");
    assert!(message.contains("index out of range"), "{message}");
    // A cycle in the hierarchy.
    let v = doc(
        json!({"byteLength": 80, "uri": good}),
        json!([{"children": [1]}, {"children": [0], "mesh": 0}]),
        json!([0]),
    );
    let (element, message) = element_err(parse_value(&v));
    assert_eq!(element, "node 0");
    assert!(message.contains("must be a tree"), "{message}");
    // An extension the loader cannot honour: refused by name.
    let mut v = doc(
        json!({"byteLength": 80, "uri": good}),
        one_node(),
        json!([0]),
    );
    v["extensionsRequired"] = json!(["EXT_mesh_gpu_instancing"]);
    let (element, message) = element_err(parse_value(&v));
    assert_eq!(element, "extensionsRequired");
    assert!(
        message.contains("requires the extension EXT_mesh_gpu_instancing"),
        "{message}"
    );
    // Accepted required extension.
    v["extensionsRequired"] = json!(["KHR_lights_punctual"]);
    assert!(parse_value(&v).is_ok());
    // No meshes: empty. A NaN-free overflow: a node translation of 1e39 is infinite in f32.
    let v = doc(
        json!({"byteLength": 80, "uri": good}),
        json!([{"camera": 0}]),
        json!([0]),
    );
    assert!(matches!(parse_value(&v), Err(LoadError::Empty { .. })));
    let v = doc(
        json!({"byteLength": 80, "uri": good}),
        json!([{"mesh": 0, "translation": [1e39, 0, 0]}]),
        json!([0]),
    );
    let (element, message) = element_err(parse_value(&v));
    assert_eq!(element, "node 0");
    assert!(message.contains("not finite"), "{message}");
    // Missing file.
    let missing = Path::new("/nonexistent-sahara/m.glb");
    assert!(matches!(crate::load(missing), Err(LoadError::Io { .. })));
}

// ---------------------------------------------------------------------------------------------
// Primitives and materials

#[test]
fn modes_strips_fans_and_skipped_points() {
    let good = data_uri(&triangle_bin([0, 1, 2]));
    let mut v = doc(
        json!({"byteLength": 80, "uri": good}),
        one_node(),
        json!([0]),
    );
    let prim = v["meshes"][0]["primitives"][0].clone();
    let mut strip = prim.clone();
    strip["mode"] = json!(5);
    strip.as_object_mut().unwrap().remove("indices");
    let mut fan = strip.clone();
    fan["mode"] = json!(6);
    let mut points = prim.clone();
    points["mode"] = json!(0);
    let mut plain = prim.clone();
    plain.as_object_mut().unwrap().remove("material");
    v["meshes"][0]["primitives"] = json!([strip, fan, points, plain]);
    let s = ok_value(&v);
    check_invariants(&s);
    assert_eq!(s.triangle_count(), 3);
    assert!(s.warnings.iter().any(|w| w == WARN_NOT_TRIANGLES));
    // The default glTF material: white, rough metal → matte (ks 0, kd 1).
    assert_eq!(s.materials.len(), 2);
    let white = s.materials[1];
    assert_eq!((white.color, white.ks, white.kd), (Vec3::ONE, 0.0, 1.0));
}

#[test]
fn mirrored_transform_keeps_normals_outward() {
    let good = data_uri(&triangle_bin([0, 1, 2]));
    let v = doc(
        json!({"byteLength": 80, "uri": good}),
        json!([{"mesh": 0, "scale": [1.0, 1.0, -1.0]}]),
        json!([0]),
    );
    let s = ok_value(&v);
    let m = &s.meshes[0];
    let t = m.triangles[0].map(|i| m.positions[i as usize]);
    // Winding flipped back: the geometric normal agrees with the (mirrored) vertex normal −Z.
    let ng = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
    assert_near(ng, -Vec3::Z);
    assert_near(m.normals.as_ref().unwrap()[0], -Vec3::Z);
}

#[test]
fn material_mapping() {
    let good = data_uri(&triangle_bin([0, 1, 2]));
    let mut v = doc(
        json!({"byteLength": 80, "uri": good}),
        one_node(),
        json!([0]),
    );
    v["materials"][0] = json!({
        "pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 0.5,
                                 "baseColorTexture": {"index": 0}},
        "emissiveFactor": [1.0, 0.0, 0.0],
        "extensions": {"KHR_materials_specular": {"specularFactor": 0.5, "specularColorFactor": [1.0, 0.5, 0.5]}}
    });
    v["textures"] = json!([{"source": 0}]);
    v["images"] = json!([{"uri": "never-read.png"}]);
    let s = ok_value(&v);
    let m = s.materials[0];
    let ks = 0.5 * 0.04 * 0.5;
    assert!((m.ks - ks).abs() < 1e-7 && (m.kd - (1.0 - ks)).abs() < 1e-7);
    assert!((m.shine - 30.0).abs() < 1e-4, "2/α² − 2 with α = 0.25");
    assert_eq!(m.color, Vec3::ONE);
    assert!(
        s.warnings.iter().any(|x| x == WARN_EMISSION),
        "{:?}",
        s.warnings
    );
    // The missing image: a warning naming it and the material, and the constant colour.
    assert!(m.texture.is_none());
    assert!(
        s.warnings
            .iter()
            .any(|x| x.contains("\"never-read.png\"") && x.contains("material 0")),
        "{:?}",
        s.warnings
    );
}

/// `KHR_materials_transmission` makes the dielectric share a transmitter, refracted by
/// `KHR_materials_ior` (1.5 without it); metal transmits nothing.
#[test]
fn transmission_and_ior() {
    let good = data_uri(&triangle_bin([0, 1, 2]));
    let material = |m: serde_json::Value| {
        let mut v = doc(
            json!({"byteLength": 80, "uri": good.clone()}),
            one_node(),
            json!([0]),
        );
        v["materials"][0] = m;
        v["extensionsUsed"] = json!(["KHR_materials_transmission", "KHR_materials_ior"]);
        v["extensionsRequired"] = json!(["KHR_materials_transmission"]);
        ok_value(&v).materials[0]
    };
    let smooth = json!({"metallicFactor": 0.0, "roughnessFactor": 0.0});
    let glass = material(json!({
        "pbrMetallicRoughness": smooth,
        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                       "KHR_materials_ior": {"ior": 1.33}}
    }));
    // ks = F0 = 0.04; the rest transmits, nothing is diffuse.
    assert!((glass.ks - 0.04).abs() < 1e-7, "{glass:?}");
    assert!(
        (glass.transmittance - 0.96).abs() < 1e-6 && glass.kd == 0.0,
        "{glass:?}"
    );
    assert_eq!(glass.ior, 1.33);
    assert!(glass.is_transmitter());
    let half = material(json!({
        "pbrMetallicRoughness": smooth,
        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 0.5}}
    }));
    assert_eq!(half.ior, 1.5);
    assert!((half.transmittance - 0.48).abs() < 1e-6 && (half.kd - 0.48).abs() < 1e-6);
    let metal = material(json!({
        "pbrMetallicRoughness": {"metallicFactor": 1.0, "roughnessFactor": 0.0},
        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0}}
    }));
    assert!(!metal.is_transmitter() && metal.ior == 1.0, "{metal:?}");
}

#[test]
fn sparse_and_quantized_accessors() {
    // u8 normalised positions: 0 0 0, 255 0 0, 0 255 0 (with padding to 4 bytes per element),
    // then a sparse substitution of vertex 2 by the float (0, 2, 0).
    let mut bin = vec![0u8, 0, 0, 0, 255, 0, 0, 0, 0, 255, 0, 0];
    bin.extend([2u8, 0, 0, 0]); // sparse index 2 (u8, padded)
    for f in [0f32, 2.0, 0.0] {
        bin.extend(f.to_le_bytes());
    }
    let v = json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC3"},
            {"componentType": 5126, "count": 3, "type": "VEC3",
             "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5121},
                        "values": {"bufferView": 2}}}
        ],
        "bufferViews": [
            {"buffer": 0, "byteLength": 12, "byteStride": 4},
            {"buffer": 0, "byteOffset": 12, "byteLength": 1},
            {"buffer": 0, "byteOffset": 16, "byteLength": 12}
        ],
        "buffers": [{"byteLength": bin.len(), "uri": data_uri(&bin)}]
    });
    let s = ok_value(&v);
    let m = &s.meshes[0];
    let t = m.triangles[0].map(|i| m.positions[i as usize]);
    assert_eq!(t, [DVec3::ZERO, DVec3::X, DVec3::Y]);
    // The sparse normals: only vertex 2 has one (0,1,0); the zero ones make the triangle flat.
    assert!(m.normals.is_none());
    let mut bad = v.clone();
    bad["accessors"][1]["sparse"]["count"] = json!(5);
    let (_, message) = element_err(parse_value(&bad));
    assert!(message.contains("sparse count 5 exceeds"), "{message}");
}

// ---------------------------------------------------------------------------------------------
// Properties

const REPLACEMENTS: &[&str] = &[
    "0",
    "1",
    "-1",
    "3",
    "2",
    "255",
    "5120",
    "5121",
    "5123",
    "5125",
    "5126",
    "0.5",
    "1e39",
    "-1e39",
    "1e400",
    "null",
    "true",
    "[]",
    "{}",
    "\"\"",
    "\"x\"",
    "\"VEC3\"",
    "\"SCALAR\"",
    "\"MAT4\"",
    "4294967295",
    "18446744073709551615",
    "9007199254740993",
    "\"../x.bin\"",
    "\"/etc/passwd\"",
    "\"data:,\"",
    "\"data:;base64,AAAA\"",
    "[0]",
    "[0,0,0,1]",
    "{\"light\":0}",
    "\"spot\"",
    "\"directional\"",
    "\"range\"",
    "\"outerConeAngle\"",
    "\"orthographic\"",
    ",",
    ":",
    "{",
    "}",
    "[",
    "]",
];

fn mutate(base: &str, ops: &[(u8, usize, usize)], cut: Option<usize>) -> String {
    let separators = [',', ':', '{', '}', '[', ']'];
    crate::fuzz::mutate(base, &separators, REPLACEMENTS, "", ops, cut)
}

/// A valid document with every feature and its buffer in a data URI.
fn valid_json() -> String {
    let (nodes, roots) = hierarchy();
    doc(
        json!({"byteLength": 80, "uri": data_uri(&triangle_bin([0, 1, 2]))}),
        nodes,
        roots,
    )
    .to_string()
}

fn check_any(bytes: &[u8], name: &str) {
    let p = PathBuf::from("/nonexistent-sahara").join(name);
    if let Ok(s) = parse(bytes, &p, &LoadOptions::default()) {
        check_invariants(&s);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_bytes_never_panic(
        bytes in proptest::collection::vec(any::<u8>(), 0..300),
        magic in proptest::bool::ANY,
    ) {
        let mut b = bytes;
        if magic {
            let mut m = b"glTF\x02\0\0\0".to_vec();
            m.extend(&b);
            b = m;
        }
        check_any(&b, "x.glb");
        check_any(&b, "x.gltf");
    }

    #[test]
    fn mutated_gltf_never_panics(
        ops in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<usize>()), 0..6),
        cut in proptest::option::of(any::<usize>()),
    ) {
        let text = mutate(&valid_json(), &ops, cut);
        check_any(text.as_bytes(), "x.gltf");
    }

    #[test]
    fn mutated_glb_never_panics(
        ops in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<usize>()), 0..4),
        flips in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..4),
        cut in proptest::option::of(any::<usize>()),
    ) {
        let (nodes, roots) = hierarchy();
        let v = doc(json!({"byteLength": 80}), nodes, roots).to_string();
        let mut b = glb(mutate(&v, &ops, None).as_bytes(), Some(&triangle_bin([0, 1, 2])));
        for (at, x) in flips {
            let n = b.len();
            b[at % n] ^= x;
        }
        if let Some(cut) = cut {
            b.truncate(cut % (b.len() + 1));
        }
        check_any(&b, "x.glb");
    }
}
