//! Tests of the PLY reader: files written here in every encoding, type name and list width,
//! header line ends, skipped elements, normals, colours, polygons, each error, the real bunny
//! (through `SAHARA_MODELS`), and the no-panic property tests.

use super::*;
use glam::{DVec3, Vec3};
use proptest::prelude::*;

const HEAD: &str = "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n";
const QUAD: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
];

fn p(bytes: &[u8]) -> Result<Scene, LoadError> {
    parse(bytes, "t.ply".as_ref())
}

fn err(bytes: &[u8]) -> String {
    p(bytes).unwrap_err().to_string()
}

/// A PLY file: `header` lines (after `ply`) joined by `eol`, then `body`.
fn file(eol: &str, header: &[&str], body: &[u8]) -> Vec<u8> {
    let mut s = format!("ply{eol}");
    for line in header {
        s.push_str(line);
        s.push_str(eol);
    }
    s.push_str("end_header");
    s.push_str(eol);
    let mut b = s.into_bytes();
    b.extend_from_slice(body);
    b
}

/// Binary writer of values of any PLY type in either byte order.
struct Bin {
    out: Vec<u8>,
    big: bool,
}

impl Bin {
    fn put(&mut self, ty: &str, v: f64) -> &mut Self {
        let mut b: Vec<u8> = match ty {
            "char" | "int8" => vec![v as i8 as u8],
            "uchar" | "uint8" => vec![v as u8],
            "short" | "int16" => (v as i16).to_le_bytes().to_vec(),
            "ushort" | "uint16" => (v as u16).to_le_bytes().to_vec(),
            "int" | "int32" => (v as i32).to_le_bytes().to_vec(),
            "uint" | "uint32" => (v as u32).to_le_bytes().to_vec(),
            "float" | "float32" => (v as f32).to_le_bytes().to_vec(),
            "double" | "float64" => v.to_le_bytes().to_vec(),
            _ => unreachable!("{ty}"),
        };
        if self.big {
            b.reverse();
        }
        self.out.extend(b);
        self
    }
}

const TYPES: [&str; 16] = [
    "char", "uchar", "short", "ushort", "int", "uint", "float", "double", "int8", "uint8", "int16",
    "uint16", "int32", "uint32", "float32", "float64",
];
const INT_TYPES: [&str; 12] = [
    "char", "uchar", "short", "ushort", "int", "uint", "int8", "uint8", "int16", "uint16", "int32",
    "uint32",
];

/// The unit quad with coordinate type `ty`, one face with list `count`/`index` types, in
/// `format` (`ascii`, `binary_little_endian`, `binary_big_endian`).
fn quad(format: &str, ty: &str, count: &str, index: &str, eol: &str) -> Vec<u8> {
    let h = [
        format!("format {format} 1.0"),
        "comment written by the tests".to_owned(),
        "obj_info nothing".to_owned(),
        "element vertex 4".to_owned(),
        format!("property {ty} x"),
        format!("property {ty} y"),
        format!("property {ty} z"),
        "element face 1".to_owned(),
        format!("property list {count} {index} vertex_indices"),
    ];
    let h: Vec<&str> = h.iter().map(String::as_str).collect();
    if format == "ascii" {
        let body = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n".replace('\n', eol);
        return file(eol, &h, body.as_bytes());
    }
    let mut b = Bin {
        out: Vec::new(),
        big: format == "binary_big_endian",
    };
    for v in QUAD {
        b.put(ty, v[0]).put(ty, v[1]).put(ty, v[2]);
    }
    b.put(count, 4.0);
    for i in 0..4 {
        b.put(index, f64::from(i));
    }
    file(eol, &h, &b.out)
}

fn assert_quad(s: &Scene) {
    assert_eq!(s.meshes.len(), 1);
    let m = &s.meshes[0];
    let want: Vec<DVec3> = QUAD.iter().map(|&v| DVec3::from(v)).collect();
    assert_eq!(m.positions, want);
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert!(m.normals.is_none() && m.colors.is_none() && m.uvs.is_none());
    assert_eq!(s.materials, vec![Material::default()]);
    assert!(s.camera.is_none() && s.lights.is_empty());
}

#[test]
fn every_encoding_and_scalar_type_name() {
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        for ty in TYPES {
            let s = p(&quad(format, ty, "uchar", "int", "\n"))
                .unwrap_or_else(|e| panic!("{format} {ty}: {e}"));
            assert_quad(&s);
        }
    }
}

#[test]
fn list_count_and_index_types_of_every_width() {
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        for count in INT_TYPES {
            for index in TYPES {
                let s = p(&quad(format, "float", count, index, "\n"))
                    .unwrap_or_else(|e| panic!("{format} list {count} {index}: {e}"));
                assert_quad(&s);
            }
        }
    }
}

#[test]
fn header_lines_ended_by_lf_crlf_or_cr() {
    for eol in ["\n", "\r\n", "\r"] {
        for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
            assert_quad(&p(&quad(format, "float", "uchar", "int", eol)).unwrap());
        }
    }
    // A CR-ended header followed by binary data starting with byte 10 (LF): the LF is data.
    let h = [
        "format binary_little_endian 1.0",
        "element vertex 3",
        "property uchar x",
        "property uchar y",
        "property uchar z",
        "element face 1",
        "property list uchar uchar vertex_indices",
    ];
    let body = [10, 0, 0, 0, 10, 0, 0, 0, 10, 3, 0, 1, 2];
    let s = p(&file("\r", &h, &body)).unwrap();
    assert_eq!(s.meshes[0].positions[0], DVec3::new(10.0, 0.0, 0.0));
}

#[test]
fn ascii_line_numbers_count_every_line_end() {
    for eol in ["\n", "\r\n", "\r"] {
        let mut b = quad("ascii", "float", "uchar", "int", eol);
        let at = b.len() - eol.len() - 1; // the last face index "3"
        b[at] = b'9';
        let text = err(&b);
        // Header: ply, 9 lines, end_header = 11 lines; vertices 12..15, the face on 16.
        assert!(
            text.starts_with("t.ply:16: element face 0: vertex index 9"),
            "{eol:?}: {text}"
        );
    }
}

#[test]
fn other_elements_skipped_lists_included() {
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let h = [
            format!("format {format} 1.0"),
            "element material 1".into(),
            "property list uint float weights".into(),
            "property uchar red".into(),
            HEAD.trim_end().split('\n').next().unwrap().into(),
        ];
        let mut h: Vec<String> = h.to_vec();
        h.extend(HEAD.trim_end().split('\n').skip(1).map(String::from));
        h.push("property list uchar short extra".into());
        h.push("element edge 2".into());
        h.push("property int vertex1".into());
        h.push("property list ushort int path".into());
        h.push("element face 1".into());
        h.push("property uchar flags".into());
        h.push("property list uchar int vertex_indices".into());
        h.push("property list uchar float texcoord".into());
        let h: Vec<&str> = h.iter().map(String::as_str).collect();
        let body = if format == "ascii" {
            "3 0.5 0.25 1 7\n\
             0 0 0 2 5 6\n1 0 0 0\n1 1 0 1 -3\n0 1 0 0\n\
             0 2 9 9\n1 0\n\
             7 4 0 1 2 3 2 0.5 0.5\n"
                .as_bytes()
                .to_vec()
        } else {
            let mut b = Bin {
                out: Vec::new(),
                big: format == "binary_big_endian",
            };
            b.put("uint", 3.0)
                .put("float", 0.5)
                .put("float", 0.25)
                .put("float", 1.0);
            b.put("uchar", 7.0);
            let extra: [&[f64]; 4] = [&[5.0, 6.0], &[], &[-3.0], &[]];
            for (v, e) in QUAD.iter().zip(extra) {
                b.put("float", v[0]).put("float", v[1]).put("float", v[2]);
                b.put("uchar", e.len() as f64);
                for &x in e {
                    b.put("short", x);
                }
            }
            b.put("int", 0.0)
                .put("ushort", 2.0)
                .put("int", 9.0)
                .put("int", 9.0);
            b.put("int", 1.0).put("ushort", 0.0);
            b.put("uchar", 7.0).put("uchar", 4.0);
            for i in 0..4 {
                b.put("int", f64::from(i));
            }
            b.put("uchar", 2.0).put("float", 0.5).put("float", 0.5);
            b.out
        };
        let s = p(&file("\n", &h, &body)).unwrap_or_else(|e| panic!("{format}: {e}"));
        assert_quad(&s);
        assert_eq!(
            s.warnings,
            vec!["PLY elements other than vertex and face skipped: material, edge".to_owned()]
        );
    }
}

#[test]
fn normals_read_and_zero_ones_absent() {
    let h = [
        "format ascii 1.0",
        "element vertex 5",
        "property float x",
        "property float y",
        "property float z",
        "property float nx",
        "property float ny",
        "property float nz",
        "property float confidence",
        "element face 2",
        "property list uchar int vertex_indices",
    ];
    let body = b"0 0 0 0 0 1 0.5\n1 0 0 0 0 1 0.5\n0 1 0 0 0 1 0.5\n1 1 0 0 0 0 0.5\n\
                 2 2 2 0 0 2 0.5\n3 0 1 2\n3 1 3 2\n";
    let s = p(&file("\n", &h, body)).unwrap();
    assert_eq!(s.meshes.len(), 2);
    let smooth = &s.meshes[0];
    assert_eq!(smooth.triangles, vec![[0, 1, 2]]);
    assert_eq!(smooth.normals.as_deref(), Some(&[Vec3::Z; 3][..]));
    let flat = &s.meshes[1];
    assert!(flat.normals.is_none());
    assert_eq!(flat.triangles, vec![[0, 1, 2]]);
    assert_eq!(flat.positions[1], DVec3::new(1.0, 1.0, 0.0));
    assert!(s.warnings.iter().any(|w| w.contains("vertex normals")));
    // All usable: one mesh keeping every vertex.
    let body = b"0 0 0 0 0 1 0\n1 0 0 0 0 1 0\n0 1 0 0 0 1 0\n1 1 0 0 0 1 0\n2 2 2 0 0 1 0\n\
                 3 0 1 2\n3 1 3 2\n";
    let s = p(&file("\n", &h, body)).unwrap();
    assert_eq!(s.meshes.len(), 1);
    assert_eq!(s.meshes[0].normals.as_ref().unwrap().len(), 5);
}

#[test]
fn colours_decoded_from_srgb_to_linear() {
    for (ty, full) in [("uchar", 255.0), ("ushort", 65535.0), ("float", 1.0)] {
        let h = [
            "format binary_little_endian 1.0".to_owned(),
            "element vertex 3".into(),
            "property double x".into(),
            "property double y".into(),
            "property double z".into(),
            format!("property {ty} red"),
            format!("property {ty} green"),
            format!("property {ty} blue"),
            "property uchar alpha".into(),
            "element face 1".into(),
            "property list uchar uint vertex_indices".into(),
        ];
        let h: Vec<&str> = h.iter().map(String::as_str).collect();
        let mut b = Bin {
            out: Vec::new(),
            big: false,
        };
        let colours = [[full, 0.0, 0.0], [0.0, full, full], [full * 0.5, 0.0, full]];
        for (v, c) in QUAD.iter().zip(colours) {
            b.put("double", v[0])
                .put("double", v[1])
                .put("double", v[2]);
            b.put(ty, c[0])
                .put(ty, c[1])
                .put(ty, c[2])
                .put("uchar", 255.0);
        }
        b.put("uchar", 3.0)
            .put("uint", 0.0)
            .put("uint", 1.0)
            .put("uint", 2.0);
        let s = p(&file("\n", &h, &b.out)).unwrap();
        let c = s.meshes[0].colors.as_ref().unwrap();
        assert_eq!(c[0], Vec3::X, "{ty}");
        assert_eq!(c[1], Vec3::new(0.0, 1.0, 1.0), "{ty}");
        // sRGB 0.5 (127.5/255) is linear 0.214; 127/255 (uchar truncation) is 0.212.
        assert!((c[2].x - 0.2140).abs() < 0.003, "{ty}: {}", c[2].x);
        assert_eq!(s.materials[0].color, Vec3::ONE);
    }
}

#[test]
fn polygons_triangulated_as_fans() {
    let h = [
        "format ascii 1.0",
        "element vertex 6",
        "property float x",
        "property float y",
        "property float z",
        "element face 2",
        "property list uchar int vertex_indices",
    ];
    let body = b"0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 1 0\n5 5 5\n5 0 1 2 3 4\n3 5 0 1\n";
    let s = p(&file("\n", &h, body)).unwrap();
    assert_eq!(
        s.meshes[0].triangles,
        vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [5, 0, 1]]
    );
    // The other name of the index list.
    let text = String::from_utf8(file("\n", &h, body)).unwrap();
    let s = p(text.replace("vertex_indices", "vertex_index").as_bytes()).unwrap();
    assert_eq!(s.triangle_count(), 4);
}

fn ascii_tri(body: &str) -> Vec<u8> {
    let h = [
        "format ascii 1.0",
        "element vertex 3",
        "property float x",
        "property float y",
        "property float z",
        "element face 1",
        "property list uchar int vertex_indices",
    ];
    file("\n", &h, body.as_bytes())
}

fn binary_tri(big: bool, index: f64, tail: usize) -> Vec<u8> {
    let h = [
        if big {
            "format binary_big_endian 1.0"
        } else {
            "format binary_little_endian 1.0"
        },
        "element vertex 3",
        "property float x",
        "property float y",
        "property float z",
        "element face 1",
        "property list uchar int vertex_indices",
    ];
    let mut b = Bin {
        out: Vec::new(),
        big,
    };
    for v in &QUAD[..3] {
        b.put("float", v[0]).put("float", v[1]).put("float", v[2]);
    }
    b.put("uchar", 3.0)
        .put("int", 0.0)
        .put("int", 1.0)
        .put("int", index);
    let mut f = file("\n", &h, &b.out);
    f.truncate(f.len() - tail);
    f
}

#[test]
fn errors_name_the_element_and_line_or_byte() {
    let ok = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    assert_eq!(p(&ascii_tri(ok)).unwrap().triangle_count(), 1);
    let cases = [
        (
            "0 0 0\n1 0 0\n0 1 0\n3 0 1",
            "t.ply:13: element face 0: truncated",
        ),
        (
            "0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n",
            "t.ply:11: element vertex 1: \"x\" is not a number",
        ),
        (
            "0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n",
            "t.ply:13: element face 0: \"2.5\" is not a number",
        ),
        (
            "0 0 0\n1 0 0\n0 1 0\n300 0 1 2\n",
            "t.ply:13: element face 0: 300 is out of range",
        ),
        (
            "0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n",
            "t.ply:11: element vertex 1: position",
        ),
        (
            "0 0 0\n1 0 0\n0 1 1e39\n3 0 1 2\n",
            "t.ply:12: element vertex 2: position",
        ),
        (
            "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
            "t.ply:13: element face 0: vertex index 3",
        ),
        (
            "0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n",
            "t.ply:13: element face 0: vertex index -1",
        ),
        (
            "0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
            "t.ply:13: element face 0: a face of 2 vertices",
        ),
    ];
    for (body, want) in cases {
        let text = err(&ascii_tri(body));
        assert!(text.starts_with(want), "{body:?}: {text}");
    }
    // Binary: the element, the item and the byte offset of the value.
    for big in [false, true] {
        let header_len = binary_tri(big, 2.0, 0).len() - 3 * 12 - 13;
        let last = header_len + 36 + 9;
        let text = err(&binary_tri(big, 3.0, 0));
        let want = format!("t.ply: element face 0 (byte {last}): vertex index 3");
        assert!(text.starts_with(&want), "{text}");
        let text = err(&binary_tri(big, -7.0, 0));
        assert!(text.contains("vertex index -7"), "{text}");
        let text = err(&binary_tri(big, 2.0, 2));
        let want = format!("t.ply: element face 0 (byte {last}): truncated: a int needs 4 bytes");
        assert!(text.starts_with(&want), "{text}");
    }
}

#[test]
fn header_errors() {
    let no_end = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n";
    assert!(err(no_end).contains("no end_header"), "{}", err(no_end));
    let no_end_binary = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\n\x00\x01\xff\xfe";
    assert!(err(no_end_binary).contains("no end_header"));
    assert!(err(b"PLY\n").contains("not a PLY file"));
    assert!(err(b"").contains("not a PLY file"));
    let cases = [
        ("format ascii 2.0", "t.ply:2: format version"),
        ("format xml 1.0", "t.ply:2: format"),
        (
            "format ascii 1.0\nelement vertex -1",
            "t.ply:3: element vertex: count",
        ),
        (
            "format ascii 1.0\nproperty float x",
            "t.ply:3: a property before any element",
        ),
        (
            "format ascii 1.0\nelement v 1\nproperty half x",
            "t.ply:4: unknown type \"half\"",
        ),
        (
            "format ascii 1.0\nelement v 1\nproperty list float int x",
            "t.ply:4: list x",
        ),
        (
            "format ascii 1.0\nelement v 1\nelement v 1",
            "t.ply:4: a second element v",
        ),
        ("format ascii 1.0\nbogus", "t.ply:3: unknown header keyword"),
        ("element vertex 0", "t.ply:3: the header has no format line"),
    ];
    for (h, want) in cases {
        let text = err(&file("\n", &h.split('\n').collect::<Vec<_>>(), b""));
        assert!(text.starts_with(want), "{h:?}: {text}");
    }
}

#[test]
fn impossible_counts_refused_before_allocating() {
    for format in ["ascii", "binary_little_endian"] {
        let h = [
            format!("format {format} 1.0"),
            "element vertex 4000000000".into(),
            "property float x".into(),
            "property float y".into(),
            "property float z".into(),
            "element face 1".into(),
            "property list uchar int vertex_indices".into(),
        ];
        let h: Vec<&str> = h.iter().map(String::as_str).collect();
        let text = err(&file("\n", &h, b"0 0 0 0 0 0 0 0 0"));
        assert!(
            text.starts_with("t.ply:3: element vertex: 4000000000 items impossible"),
            "{text}"
        );
    }
    // A skipped element's count is checked too, and counts whose byte sum overflows.
    let h = [
        "format binary_big_endian 1.0",
        "element junk 18446744073709551615",
        "property double a",
    ];
    assert!(err(&file("\n", &h, b"")).contains("element junk: 18446744073709551615 items"));
    let h = [
        "format binary_little_endian 1.0",
        "element vertex 4294967296",
    ];
    assert!(err(&file("\n", &h, b"")).contains("more than 32-bit indices reach"));
}

#[test]
fn point_clouds_and_missing_elements_are_errors() {
    let h = [
        "format ascii 1.0",
        "element vertex 2",
        "property float x",
        "property float y",
        "property float z",
    ];
    let text = err(&file("\n", &h, b"0 0 0\n1 1 1\n"));
    assert!(
        text.contains("element face: a point cloud (2 vertices) has nothing to render"),
        "{text}"
    );
    let h2 = [
        &h[..],
        &["element face 0", "property list uchar int vertex_indices"],
    ]
    .concat();
    assert!(err(&file("\n", &h2, b"0 0 0\n1 1 1\n")).contains("0 faces"));
    let h3 = [
        &h[..],
        &["element face 1", "property list uchar int corners"],
    ]
    .concat();
    assert!(err(&file("\n", &h3, b"0 0 0\n1 1 1\n3 0 1 1\n")).contains("no list property"));
    let h4 = [
        "format ascii 1.0",
        "element face 1",
        "property list uchar int vertex_indices",
    ];
    assert!(err(&file("\n", &h4, b"3 0 1 2\n")).contains("no vertex element"));
    let h5 = ["format ascii 1.0", "element vertex 1", "property float x"];
    assert!(err(&file("\n", &h5, b"0\n")).contains("needs the properties x, y and z"));
}

#[test]
fn load_picks_ply_by_extension() {
    let dir = std::env::temp_dir().join(format!("sahara-ply-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("Quad.PLY");
    std::fs::write(
        &f,
        quad("binary_little_endian", "float", "uchar", "int", "\n"),
    )
    .unwrap();
    assert_quad(&crate::load(&f).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn stanford_bunny_loads() {
    let Some(dir) = std::env::var_os("SAHARA_MODELS") else {
        println!("skipped: SAHARA_MODELS is not set");
        return;
    };
    let s = crate::load(&std::path::Path::new(&dir).join("bun_zipper.ply")).unwrap();
    assert_eq!(s.triangle_count(), 69451);
    assert_eq!(s.meshes.len(), 1);
    assert_eq!(s.meshes[0].positions.len(), 35947);
    assert!(s.meshes[0].normals.is_none() && s.meshes[0].colors.is_none());
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
}

fn check_any(bytes: &[u8]) {
    match p(bytes) {
        Ok(s) => {
            for m in &s.meshes {
                assert!(!m.triangles.is_empty());
                let n = m.positions.len() as u32;
                assert!(m.triangles.iter().flatten().all(|&i| i < n));
                assert!(m.positions.iter().all(|p| p.is_finite()));
                if let Some(c) = &m.colors {
                    assert_eq!(c.len(), m.positions.len());
                }
            }
        }
        Err(e) => assert!(e.to_string().starts_with("t.ply")),
    }
}

const REPLACEMENTS: &[&str] = &[
    "-1 ",
    "4000000000 ",
    "nan ",
    "1e39 ",
    "\r",
    "\n",
    "list ",
    "uchar ",
    "double ",
    "255 ",
    "end_header\n",
    "element ",
    "face ",
    "0 ",
    "",
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_bytes_never_panic(
        bytes in proptest::collection::vec(any::<u8>(), 0..300),
        head in 0usize..4,
    ) {
        let mut b = match head {
            0 => Vec::new(),
            1 => b"ply\nformat binary_little_endian 1.0\n".to_vec(),
            2 => b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\n\
                   property float y\nproperty float z\nelement face 1\n\
                   property list uchar int vertex_indices\nend_header\n".to_vec(),
            _ => b"ply\r".to_vec(),
        };
        b.extend(bytes);
        check_any(&b);
    }

    #[test]
    fn mutated_ascii_never_panics(
        ops in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<usize>()), 0..6),
        cut in proptest::option::of(any::<usize>()),
    ) {
        let base = String::from_utf8(quad("ascii", "float", "uchar", "int", "\n")).unwrap();
        let text = crate::fuzz::mutate(&base, &[' ', '\n'], REPLACEMENTS, "", &ops, cut);
        check_any(text.as_bytes());
    }

    #[test]
    fn mutated_binary_never_panics(
        flips in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..4),
        cut in proptest::option::of(any::<usize>()),
        big in proptest::bool::ANY,
    ) {
        let mut b = binary_tri(big, 2.0, 0);
        let n = b.len();
        for (at, v) in flips {
            b[at % n] = v;
        }
        if let Some(cut) = cut {
            b.truncate(cut % (n + 1));
        }
        check_any(&b);
    }
}
