//! Tests of meshopt-compressed glTF written here with the `meshopt` crate's encoders (vertex
//! codec with and without the exponential filter, octahedral normals, the index buffer and
//! index sequence codecs), corrupt and truncated compressed data, and the no-panic property
//! test over damaged compressed bytes. Draco is tested on the real `Box.glb` in
//! `tests/compressed.rs`.

use super::buffers::base64_decode;
use crate::{LoadError, Scene};
use glam::{DVec3, Vec3};
use proptest::prelude::*;
use serde_json::{json, Value};

const QUAD: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
];
const TRIS: [u32; 6] = [0, 1, 2, 0, 2, 3];

fn b64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            out.push(if k <= c.len() {
                char::from(A[(n >> (18 - 6 * k) & 63) as usize])
            } else {
                '='
            });
        }
    }
    out
}

/// The compressed streams of the test file: positions, indices, normals.
struct Streams {
    positions: Vec<u8>,
    position_filter: &'static str,
    indices: Vec<u8>,
    index_mode: &'static str,
    index_stride: usize,
    normals: Vec<u8>,
}

fn streams(exp_filter: bool, sequence: bool, u16_indices: bool) -> Streams {
    let positions = if exp_filter {
        let words = meshopt::encode_filter_exp::<3>(&QUAD, 15, meshopt::EncodeExpMode::Separate);
        meshopt::encode_vertex_buffer(&words).unwrap()
    } else {
        meshopt::encode_vertex_buffer(&QUAD).unwrap()
    };
    let indices = if sequence {
        meshopt::encode_index_sequence(&TRIS, 4).unwrap()
    } else {
        meshopt::encode_index_buffer(&TRIS, 4).unwrap()
    };
    let normals: Vec<[i8; 4]> = meshopt::encode_filter_oct(&[[0.0, 0.0, 1.0, 0.0]; 4], 8);
    Streams {
        positions,
        position_filter: if exp_filter { "EXPONENTIAL" } else { "NONE" },
        indices,
        index_mode: if sequence { "INDICES" } else { "TRIANGLES" },
        index_stride: if u16_indices { 2 } else { 4 },
        normals: meshopt::encode_vertex_buffer(&normals).unwrap(),
    }
}

/// A glTF whose three buffer views are meshopt-compressed in buffer 0 (a data: URI); buffer 1
/// is the data-less fallback.
fn document(s: &Streams, ext: &str) -> Value {
    let mut data = Vec::new();
    let mut range = |bytes: &[u8]| {
        let start = data.len();
        data.extend_from_slice(bytes);
        while !data.len().is_multiple_of(4) {
            data.push(0);
        }
        (start, bytes.len())
    };
    let (p0, pn) = range(&s.positions);
    let (i0, in_) = range(&s.indices);
    let (n0, nn) = range(&s.normals);
    let view =
        |offset: usize, length: usize, stride: usize, count: usize, mode: &str, filter: &str| {
            json!({"buffer": 1, "byteLength": stride * count, "byteStride": stride,
               "extensions": {ext: {"buffer": 0, "byteOffset": offset, "byteLength": length,
                   "byteStride": stride, "count": count, "mode": mode, "filter": filter}}})
        };
    let mut index_view = view(i0, in_, s.index_stride, 6, s.index_mode, "NONE");
    index_view.as_object_mut().unwrap().remove("byteStride");
    json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": [ext],
        "extensionsRequired": [ext],
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 2}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 1, "componentType": if s.index_stride == 2 { 5123 } else { 5125 },
             "count": 6, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5120, "normalized": true, "count": 4, "type": "VEC3"}
        ],
        "bufferViews": [
            view(p0, pn, 12, 4, "ATTRIBUTES", s.position_filter),
            index_view,
            view(n0, nn, 4, 4, "ATTRIBUTES", "OCTAHEDRAL"),
        ],
        "buffers": [
            {"byteLength": data.len(),
             "uri": format!("data:application/octet-stream;base64,{}", b64(&data))},
            {"byteLength": 96, "extensions": {ext: {"fallback": true}}}
        ]
    })
}

fn parse_value(v: &Value) -> Result<Scene, LoadError> {
    super::parse(
        v.to_string().as_bytes(),
        "m.gltf".as_ref(),
        &Default::default(),
    )
}

#[test]
fn meshopt_views_decode_with_every_codec_and_filter() {
    for ext in ["EXT_meshopt_compression", "KHR_meshopt_compression"] {
        for (exp, sequence, u16_indices) in [
            (false, false, false),
            (true, false, true),
            (false, true, true),
            (true, true, false),
        ] {
            let what = format!("{ext} exp {exp} sequence {sequence} u16 {u16_indices}");
            let s = parse_value(&document(&streams(exp, sequence, u16_indices), ext))
                .unwrap_or_else(|e| panic!("{what}: {e}"));
            assert_eq!(s.meshes.len(), 1, "{what}");
            let m = &s.meshes[0];
            assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]], "{what}");
            let want: Vec<DVec3> = QUAD.iter().map(|&p| Vec3::from(p).as_dvec3()).collect();
            if exp {
                // 15-bit mantissas: within 2^-14 of the values.
                for (a, b) in m.positions.iter().zip(&want) {
                    assert!((*a - *b).abs().max_element() < 1e-4, "{what}: {a} {b}");
                }
            } else {
                assert_eq!(m.positions, want, "{what}");
            }
            let n = m.normals.as_ref().unwrap();
            assert!(
                n.iter().all(|n| (*n - Vec3::Z).length() < 1e-6),
                "{what}: {n:?}"
            );
        }
    }
}

/// The compressed bytes of the data: URI buffer, to damage, and back.
fn buffer0(v: &Value) -> Vec<u8> {
    let uri = v["buffers"][0]["uri"].as_str().unwrap();
    base64_decode(uri.split_once(',').unwrap().1).unwrap()
}

fn set_buffer0(v: &mut Value, data: &[u8]) {
    v["buffers"][0]["uri"] = json!(format!(
        "data:application/octet-stream;base64,{}",
        b64(data)
    ));
    v["buffers"][0]["byteLength"] = json!(data.len());
}

#[test]
fn corrupt_or_truncated_meshopt_data_names_mesh_primitive_and_view() {
    let ext = "EXT_meshopt_compression";
    let base = document(&streams(false, false, false), ext);
    // A bad header byte of the position stream.
    let mut v = base.clone();
    let mut data = buffer0(&v);
    data[0] = 0x00;
    set_buffer0(&mut v, &data);
    let e = parse_value(&v).unwrap_err().to_string();
    assert!(
        e.contains("mesh 0 primitive 0 (buffer view 0, EXT_meshopt_compression)")
            && e.contains("meshopt decoding failed"),
        "{e}"
    );
    // The index stream cut short.
    let mut v = base.clone();
    let length = v["bufferViews"][1]["extensions"][ext]["byteLength"]
        .as_u64()
        .unwrap();
    v["bufferViews"][1]["extensions"][ext]["byteLength"] = json!(length / 2);
    let e = parse_value(&v).unwrap_err().to_string();
    assert!(
        e.contains("mesh 0 primitive 0 (buffer view 1, EXT_meshopt_compression)"),
        "{e}"
    );
    assert!(e.contains("meshopt decoding failed"), "{e}");
    // A compressed range beyond its buffer, sizes that do not agree, modes and filters.
    let cases: [(&str, Value, &str); 6] = [
        (
            "/bufferViews/0/extensions/EXT_meshopt_compression/byteLength",
            json!(100000),
            "exceeds buffer 0",
        ),
        (
            "/bufferViews/0/extensions/EXT_meshopt_compression/count",
            json!(5),
            "byteLength is 48",
        ),
        (
            "/bufferViews/0/extensions/EXT_meshopt_compression/count",
            json!(u64::MAX / 2),
            "exceeds the",
        ),
        (
            "/bufferViews/0/extensions/EXT_meshopt_compression/mode",
            json!("POINTS"),
            "mode \"POINTS\"",
        ),
        (
            "/bufferViews/0/extensions/EXT_meshopt_compression/filter",
            json!("QUATERNION"),
            "needs a byteStride of 8",
        ),
        (
            "/bufferViews/1/extensions/EXT_meshopt_compression/count",
            json!(4),
            "not a multiple of 3",
        ),
    ];
    for (pointer, value, want) in cases {
        let mut v = base.clone();
        *v.pointer_mut(pointer).unwrap() = value;
        if pointer.ends_with("count") && want != "byteLength is 48" {
            // Keep the view's own length in step, so the codec's own check is reached.
            let view = &pointer[..pointer.find("/extensions").unwrap()];
            let count = v.pointer(pointer).unwrap().as_u64().unwrap();
            let stride = v
                .pointer(&format!("{view}/extensions/{ext}/byteStride"))
                .unwrap()
                .as_u64()
                .unwrap();
            *v.pointer_mut(&format!("{view}/byteLength")).unwrap() =
                json!(count.saturating_mul(stride));
            if view.ends_with('1') {
                v["accessors"][1]["count"] = json!(count);
            }
        }
        let e = parse_value(&v).unwrap_err().to_string();
        assert!(
            e.contains("mesh 0 primitive 0") && e.contains(want),
            "{pointer}: {e}"
        );
    }
}

#[test]
fn other_required_extensions_still_refused() {
    let mut v = document(&streams(false, false, false), "EXT_meshopt_compression");
    v["extensionsRequired"] = json!(["EXT_meshopt_compression", "EXT_mesh_gpu_instancing"]);
    let e = parse_value(&v).unwrap_err().to_string();
    assert!(
        e.contains("extensionsRequired") && e.contains("EXT_mesh_gpu_instancing"),
        "{e}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn damaged_meshopt_data_never_panics(
        flips in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..6),
        cut in proptest::option::of(any::<usize>()),
        which in 0usize..4,
    ) {
        let ext = "EXT_meshopt_compression";
        let mut v = document(&streams(which & 1 == 1, which & 2 == 2, which == 1), ext);
        let mut data = buffer0(&v);
        let n = data.len();
        for (at, x) in flips {
            data[at % n] = x;
        }
        if let Some(cut) = cut {
            data.truncate(cut % (n + 1));
        }
        set_buffer0(&mut v, &data);
        match parse_value(&v) {
            Ok(s) => {
                for m in &s.meshes {
                    let nv = m.positions.len() as u32;
                    prop_assert!(m.triangles.iter().flatten().all(|&i| i < nv));
                }
            }
            Err(e) => prop_assert!(e.to_string().starts_with("m.gltf")),
        }
    }
}
