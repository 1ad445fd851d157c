//! The Draco-compressed Khronos `Box.glb` (through `SAHARA_MODELS`, skipped with a note where it
//! is unset): decoded to its 12 triangles, and with its Draco stream damaged (magic, truncation,
//! byte flips), an error naming the mesh, the primitive and the extension, never a panic.

use serde_json::{json, Value};
use std::path::PathBuf;

fn models() -> Option<PathBuf> {
    let Some(d) = std::env::var_os("SAHARA_MODELS") else {
        println!("skipped: SAHARA_MODELS is not set (the real models live outside the project)");
        return None;
    };
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(d);
    if d.is_dir() {
        Some(d)
    } else {
        println!("skipped: SAHARA_MODELS={} is not a folder", d.display());
        None
    }
}

/// The GLB's JSON and BIN chunks.
fn split(glb: &[u8]) -> (Value, Vec<u8>) {
    let word = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    let jlen = word(12);
    let json = serde_json::from_slice(&glb[20..20 + jlen]).unwrap();
    let at = 20 + jlen;
    let blen = word(at);
    (json, glb[at + 8..at + 8 + blen].to_vec())
}

/// A GLB of `json` and `bin` (each padded to 4 bytes).
fn join(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut j = json.to_string().into_bytes();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(0x4E4F_534Au32.to_le_bytes());
    out.extend(j);
    out.extend((b.len() as u32).to_le_bytes());
    out.extend(0x004E_4942u32.to_le_bytes());
    out.extend(b);
    out
}

fn parse(glb: &[u8]) -> Result<scene::Scene, scene::LoadError> {
    scene::gltf::parse(glb, "Box.glb".as_ref(), &Default::default())
}

/// The Box's bytes, its JSON and BIN, and the byte range of its Draco stream in the BIN.
type TheBox = (Vec<u8>, Value, Vec<u8>, std::ops::Range<usize>);

fn the_box() -> Option<TheBox> {
    let glb = std::fs::read(models()?.join("Box.glb")).unwrap();
    let (json, bin) = split(&glb);
    let ext = &json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"];
    let view = &json["bufferViews"][ext["bufferView"].as_u64().unwrap() as usize];
    let start = view["byteOffset"].as_u64().unwrap_or(0) as usize;
    let end = start + view["byteLength"].as_u64().unwrap() as usize;
    Some((glb, json, bin, start..end))
}

#[test]
fn draco_box_decodes_to_its_12_triangles() {
    let Some((glb, json, _, _)) = the_box() else {
        return;
    };
    assert_eq!(
        json["extensionsRequired"],
        json!(["KHR_draco_mesh_compression"])
    );
    let s = parse(&glb).unwrap();
    assert_eq!(s.triangle_count(), 12);
    // The Khronos box: a unit cube about the origin (under the node's matrix, a rotation).
    let all: Vec<_> = s.meshes.iter().flat_map(|m| &m.positions).collect();
    assert!(
        all.iter()
            .all(|p| (p.abs().max_element() - 0.5).abs() < 1e-3),
        "{all:?}"
    );
    assert_eq!(s.materials.len(), 1);
    assert!((s.materials[0].color - glam::Vec3::new(0.8, 0.0, 0.0)).length() < 1e-6);
}

#[test]
fn damaged_draco_stream_is_an_error_naming_mesh_and_primitive() {
    let Some((_, json, bin, range)) = the_box() else {
        return;
    };
    // The "DRACO" magic destroyed.
    let mut b = bin.clone();
    b[range.start] = b'X';
    let e = parse(&join(&json, &b)).unwrap_err().to_string();
    let want = "mesh 0 primitive 0 (KHR_draco_mesh_compression, buffer view";
    assert!(
        e.contains(want) && e.contains("Draco decoding failed"),
        "{e}"
    );
    // The stream truncated (its view shortened).
    let view = json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]
        ["bufferView"]
        .as_u64()
        .unwrap() as usize;
    for keep in [0, 10, range.len() / 2, range.len() - 1] {
        let mut j = json.clone();
        j["bufferViews"][view]["byteLength"] = json!(keep);
        let e = parse(&join(&j, &bin)).unwrap_err().to_string();
        assert!(
            e.contains(want) && e.contains("Draco decoding failed"),
            "{keep}: {e}"
        );
    }
    // Byte flips all over the stream: decoded or refused, never a panic.
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut refused = 0;
    for _ in 0..400 {
        let mut b = bin.clone();
        for _ in 0..3 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let at = range.start + (state as usize) % range.len();
            b[at] = (state >> 32) as u8;
        }
        match parse(&join(&json, &b)) {
            Ok(s) => assert!(s.meshes.iter().all(|m| {
                let n = m.positions.len() as u32;
                m.triangles.iter().flatten().all(|&i| i < n)
            })),
            Err(e) => {
                refused += 1;
                assert!(e.to_string().contains("mesh 0 primitive 0"), "{e}");
            }
        }
    }
    assert!(refused > 0, "no damaged stream was refused");
}

#[test]
fn draco_colours_are_dropped_with_a_warning_not_read_as_zeros() {
    let Some((_, mut json, bin, _)) = the_box() else {
        return;
    };
    // A COLOR_0 accessor without a buffer view, its values in the Draco stream (attribute 1 is
    // the box's normal there, so decoding it as a colour would give garbage, not zeros).
    let prim = json["meshes"][0]["primitives"][0].clone();
    let position = prim["attributes"]["POSITION"].as_u64().unwrap() as usize;
    let count = json["accessors"][position]["count"].clone();
    let accessors = json["accessors"].as_array_mut().unwrap();
    accessors.push(json!({"componentType": 5126, "count": count, "type": "VEC3"}));
    let color = accessors.len() - 1;
    let p = &mut json["meshes"][0]["primitives"][0];
    p["attributes"]["COLOR_0"] = json!(color);
    p["extensions"]["KHR_draco_mesh_compression"]["attributes"]["COLOR_0"] = json!(1);
    let s = parse(&join(&json, &bin)).unwrap();
    assert_eq!(s.triangle_count(), 12);
    assert!(s.meshes.iter().all(|m| m.colors.is_none()));
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("Draco") && w.contains("colours")),
        "{:?}",
        s.warnings
    );
}
