//! Tests of the NFF reader and writer: every statement with exact values, errors with their line,
//! round trips through the writer, a small SPD-like file, and property tests that the reader
//! never panics.

use super::*;
use crate::{Light, Material, Mesh, SphereDesc};
use glam::{DVec3, Vec3};
use proptest::prelude::*;
use std::path::PathBuf;

fn path() -> &'static Path {
    Path::new("scene.nff")
}

fn ok(text: &str) -> Scene {
    match parse(text, path()) {
        Ok(s) => s,
        Err(e) => panic!("unexpected error: {e}\n--- input ---\n{text}"),
    }
}

/// The line and the message of a parse error (panics on anything else).
fn parse_err(text: &str) -> (usize, String) {
    match parse(text, path()) {
        Err(LoadError::Parse {
            path: p,
            line,
            message,
        }) => {
            assert_eq!(p, PathBuf::from("scene.nff"));
            (line, message)
        }
        other => panic!("expected a parse error, got {other:?}\n--- input ---\n{text}"),
    }
}

#[track_caller]
fn assert_err(text: &str, line: usize, fragment: &str) {
    let (l, message) = parse_err(text);
    assert_eq!(l, line, "wrong line for: {message}");
    assert!(
        message.contains(fragment),
        "message {message:?} lacks {fragment:?}"
    );
}

/// A minimal primitive so that scenes testing other statements are not empty.
const PRIM: &str = "s 0 0 0 1\n";

/// Invariants every parsed scene satisfies.
fn check_invariants(s: &Scene) {
    assert!(!s.is_empty());
    let n_mat = s.materials.len() as u32;
    for m in &s.meshes {
        assert!(m.material < n_mat);
        assert!(!m.triangles.is_empty());
        if let Some(n) = &m.normals {
            assert_eq!(n.len(), m.positions.len());
            assert!(n.iter().all(|v| v.is_finite()));
        }
        assert!(m.positions.iter().all(|v| v.is_finite()));
        let len = m.positions.len() as u32;
        assert!(m.triangles.iter().flatten().all(|&i| i < len));
    }
    for sp in &s.spheres {
        assert!(sp.material < n_mat);
        assert!(sp.radius > 0.0 && sp.radius.is_finite() && sp.center.is_finite());
    }
    if let Some(c) = &s.camera {
        assert!(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0);
    }
    if let Some((w, h)) = s.resolution {
        assert!(w >= 1 && h >= 1 && w <= MAX_RESOLUTION && h <= MAX_RESOLUTION);
    }
}

type SoupTriangle = (u32, [DVec3; 3], Option<[Vec3; 3]>);

/// The scene's triangles with their vertices spelled out: what survives a write/parse round trip
/// whatever the vertex sharing.
fn soup(s: &Scene) -> Vec<SoupTriangle> {
    let mut out = Vec::new();
    for m in &s.meshes {
        for t in &m.triangles {
            let p = t.map(|i| m.positions[i as usize]);
            let n = m.normals.as_ref().map(|n| t.map(|i| n[i as usize]));
            out.push((m.material, p, n));
        }
    }
    out
}

fn round_trip(text: &str) -> (Scene, Scene) {
    let first = ok(text);
    let written = write(&first);
    let second = match parse(&written, path()) {
        Ok(s) => s,
        Err(e) => panic!("written scene does not parse: {e}\n{written}"),
    };
    (first, second)
}

// ---------------------------------------------------------------------------------------------
// Statements, exact values

#[test]
fn view_block() {
    let s = ok(
        "v\nfrom 2.1 1.3 1.7\nat 0 0 0\nup 0 0 1\nangle 45\nhither 0.01\nresolution 512 256\n\
                s 0 0 0 0.5\n",
    );
    let c = s.camera.unwrap();
    assert_eq!(c.from, DVec3::new(2.1, 1.3, 1.7));
    assert_eq!(c.at, DVec3::ZERO);
    assert_eq!(c.up, DVec3::Z);
    assert_eq!(c.fov_y_deg, 45.0);
    assert_eq!(c.hither, 0.01);
    assert_eq!(s.resolution, Some((512, 256)));
    assert!(s.warnings.is_empty());
}

#[test]
fn view_block_is_whitespace_tolerant_any_order_and_hither_resolution_optional() {
    let a = ok("v from 1 2 3 at 0 0 0 up 0 0 1 angle 30 hither 1 resolution 10 20 s 0 0 0 1");
    let b = ok(
        "v\r\n\tresolution 10\t20\r\n  up 0 0 1\r\nangle 30\r\nhither 1\r\n\
                from 1 2\r\n 3\r\nat 0 0 0\r\n\r\ns 0 0 0 1\r\n",
    );
    assert_eq!(a, b);
    let c = ok("v from 1 2 3 at 0 0 0 up 0 0 1 angle 30\ns 0 0 0 1");
    assert_eq!(c.camera.unwrap().hither, 0.0);
    assert_eq!(c.resolution, None);
    assert_eq!(ok(PRIM).camera, None);
}

#[test]
fn second_view_block_wins_with_one_warning() {
    let v = |x: i32| format!("v from {x} 0 0 at 0 0 1 up 0 1 0 angle 40 resolution 8 8\n");
    let s = ok(&format!("{}{}{}{PRIM}", v(1), v(2), v(3)));
    assert_eq!(s.camera.unwrap().from, DVec3::new(3.0, 0.0, 0.0));
    assert_eq!(s.warnings, vec![WARN_SEVERAL_VIEWS.to_owned()]);
}

#[test]
fn background() {
    let s = ok("b 0.078 0.361 0.753\ns 0 0 0 1\n");
    assert_eq!(s.background, Vec3::new(0.078, 0.361, 0.753));
    assert_eq!(ok(PRIM).background, Vec3::ZERO);
}

#[test]
fn lights_with_and_without_colour() {
    let s = ok("l 4 3 2\nl 1 -4 4 0.5 0.25 1\nl -3 1 5\ns 0 0 0 1\n");
    assert_eq!(
        s.lights,
        vec![
            Light::whitted(DVec3::new(4.0, 3.0, 2.0), None),
            Light::whitted(DVec3::new(1.0, -4.0, 4.0), Some(Vec3::new(0.5, 0.25, 1.0))),
            Light::whitted(DVec3::new(-3.0, 1.0, 5.0), None),
        ]
    );
    // The colour may follow on the next line; a light at the end of the file has none.
    let s = ok("s 0 0 0 1\nl 1 2 3\n0.1 0.2 0.3\nl 7 8 9");
    assert_eq!(s.lights[0].color, Some(Vec3::new(0.1, 0.2, 0.3)));
    assert_eq!(s.lights[1].color, None);
}

#[test]
fn materials_apply_to_the_primitives_after_them() {
    let s = ok(
        "s 0 0 0 1\nf 1 0.75 0.33 0.8 0 100000 0 1\ns 1 0 0 1\np 3 0 0 0 1 0 0 0 1 0\n\
                f 1 0.9 0.7 0.5 0.5 3.0827 0 1\ns 2 0 0 1\n",
    );
    assert_eq!(s.materials.len(), 3);
    assert_eq!(s.materials[0], Material::default());
    assert_eq!(
        s.materials[1],
        Material {
            color: Vec3::new(1.0, 0.75, 0.33),
            kd: 0.8,
            ks: 0.0,
            shine: 100000.0,
            transmittance: 0.0,
            ior: 1.0,
            texture: None,
        }
    );
    assert_eq!(s.materials[2].ks, 0.5);
    assert_eq!(s.materials[2].shine, 3.0827);
    let mats: Vec<u32> = s.spheres.iter().map(|x| x.material).collect();
    assert_eq!(mats, vec![0, 1, 2]);
    assert_eq!(s.meshes[0].material, 1);
    // No default material when `f` comes first.
    let s = ok("f 1 0 0 1 0 0 0 1\ns 0 0 0 1\n");
    assert_eq!(s.materials.len(), 1);
    assert_eq!(s.spheres[0].material, 0);
}

#[test]
fn material_keeps_transmittance_and_ior_without_warnings() {
    let s = ok("f 1 1 1 0.5 0.5 10 0.9 1.5\nf 1 1 1 0.5 0.5 10 0.2 1.33\ns 0 0 0 1\n");
    assert_eq!(s.materials[0].transmittance, 0.9);
    assert_eq!(s.materials[0].ior, 1.5);
    assert_eq!(s.materials[1].ior, 1.33);
    assert!(s.materials[0].is_transmitter());
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    // Opaque materials keep whatever index they are written with, 0 included (SPD's `0 0`).
    let s = ok("f 1 1 1 1 0 0 0 0\ns 0 0 0 1");
    assert!(s.warnings.is_empty());
    assert_eq!(
        (s.materials[0].transmittance, s.materials[0].ior),
        (0.0, 0.0)
    );
    assert!(!s.materials[0].is_transmitter());
}

#[test]
fn a_transmitter_needs_a_positive_index_of_refraction() {
    assert_err("f 1 1 1 1 0 0 0.5 0\n", 1, "positive index of refraction");
    assert_err("f 1 1 1 1 0 0 0.5 -1.5\n", 1, "found -1.5");
    let e = parse("s 0 0 0 1\nf 1 1 1 1 0 0 0.5\n0\n", path()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "scene.nff:3: expected a positive index of refraction for a transmitting material \
         (T = 0.5), found 0 (in the `f` statement of line 2)"
    );
}

#[test]
fn material_with_six_numbers_has_no_transmission() {
    let s = ok("f 0.2 0.7 0.2 1 0 100000\ns 0 0 0 1\n");
    assert_eq!(s.materials[0].transmittance, 0.0);
    assert_eq!(s.materials[0].ior, 1.0);
    assert_eq!(s.materials[0].shine, 100000.0);
}

#[test]
fn sphere() {
    let s = ok("s 0.272166 0.272166 0.544331 0.166667\n");
    assert_eq!(
        s.spheres,
        vec![SphereDesc {
            center: DVec3::new(0.272166, 0.272166, 0.544331),
            radius: 0.166667,
            material: 0
        }]
    );
    assert!(s.meshes.is_empty());
    assert_eq!(s.materials, vec![Material::default()]);
}

#[test]
fn pentagon_is_a_fan_of_three_triangles() {
    let s = ok("p 5\n0 0 0\n1 0 0\n1.5 1 0\n0.5 2 0\n-0.5 1 0\n");
    assert_eq!(s.meshes.len(), 1);
    let m = &s.meshes[0];
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
    assert_eq!(m.positions[2], DVec3::new(1.5, 1.0, 0.0));
    assert_eq!(m.positions[4], DVec3::new(-0.5, 1.0, 0.0));
    assert_eq!(m.normals, None);
    assert_eq!(m.material, 0);
}

#[test]
fn polygon_with_normals() {
    let s = ok("pp 4\n0 0 0 0 0 1\n1 0 0 0 0.6 0.8\n1 1 0 0 0 1\n0 1 0 1 0 0\n");
    let m = &s.meshes[0];
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    let n = m.normals.as_ref().unwrap();
    assert_eq!(n.len(), 4);
    assert_eq!(n[1], Vec3::new(0.0, 0.6, 0.8));
    assert_eq!(n[3], Vec3::X);
    assert_eq!(m.positions[2], DVec3::new(1.0, 1.0, 0.0));
    assert!(s.warnings.is_empty());
    let z = ok("pp 3\n0 0 0 0 0 0\n1 0 0 0 0 1\n0 1 0 0 0 1\n");
    assert_eq!(z.warnings, vec![WARN_ZERO_NORMALS.to_owned()]);
}

#[test]
fn polygons_are_grouped_per_material_and_kind() {
    let tri = "p 3 0 0 0 1 0 0 0 1 0\n";
    let ptri = "pp 3 0 0 0 0 0 1 1 0 0 0 0 1 0 1 0 0 0 1\n";
    let s = ok(&format!(
        "{tri}{tri}{ptri}s 5 5 5 1\n{tri}{ptri}f 1 1 1 1 0 0 0 1\n{tri}{tri}"
    ));
    assert_eq!(s.meshes.len(), 3);
    assert_eq!((s.meshes[0].material, s.meshes[0].triangles.len()), (0, 3));
    assert!(s.meshes[0].normals.is_none());
    assert_eq!((s.meshes[1].material, s.meshes[1].triangles.len()), (0, 2));
    assert!(s.meshes[1].normals.is_some());
    assert_eq!((s.meshes[2].material, s.meshes[2].triangles.len()), (1, 2));
    assert_eq!(s.meshes[0].triangles[2], [6, 7, 8]);
    assert_eq!(s.triangle_count(), 7);
}

#[test]
fn cone_on_one_line_equals_cone_on_three_lines() {
    let one = ok("c 0 0 1 0.1005 0.417812 0 1.49793 0.067335\n");
    let three = ok("c\n0 0 1 0.1005\n0.417812 0 1.49793 0.067335\n");
    assert_eq!(one, three);
    let m = &one.meshes[0];
    let s = CONE_SEGMENTS as usize;
    assert_eq!(m.positions.len(), 2 * s);
    assert_eq!(m.triangles.len(), 2 * s);
    assert!(m.normals.is_some());
}

/// Every vertex lies on the cone's circles, normals are unit, point away from the axis and agree
/// with the triangles' winding; the open ends have no cap.
fn check_cone(m: &Mesh, base: DVec3, rb: f64, apex: DVec3, ra: f64) {
    let s = CONE_SEGMENTS as usize;
    let n = m.normals.as_ref().unwrap();
    let d = (apex - base).normalize();
    for (k, (p, nrm)) in m.positions.iter().zip(n).enumerate() {
        let (c, r) = if k < s { (base, rb) } else { (apex, ra) };
        assert!(
            ((*p - c).length() - r).abs() < 1e-5,
            "vertex {k} off its circle"
        );
        assert!((*p - c).dot(d).abs() < 1e-5);
        assert!((nrm.length() - 1.0).abs() < 1e-5);
        // Outward: the normal's radial part points away from the axis.
        let radial = nrm.as_dvec3().reject_from_normalized(d);
        assert!(radial.length() > 0.1);
        if r > 0.0 {
            assert!(radial.dot(*p - c) > 0.0);
        }
    }
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| m.positions[i as usize]);
        let geometric = (b - a).cross(c - a);
        assert!(geometric.length() > 0.0, "degenerate triangle {t:?}");
        let shading: DVec3 = t.iter().map(|&i| n[i as usize].as_dvec3()).sum();
        assert!(
            geometric.dot(shading) > 0.0,
            "winding disagrees with normals"
        );
    }
    let expected = if rb > 0.0 && ra > 0.0 { 2 * s } else { s };
    assert_eq!(m.triangles.len(), expected);
}

#[test]
fn cone_geometry_and_normals() {
    let s = ok("c 0 0 1 0.1005 0.417812 0 1.49793 0.067335\n");
    check_cone(
        &s.meshes[0],
        DVec3::new(0.0, 0.0, 1.0),
        0.1005,
        DVec3::new(0.417812, 0.0, 1.49793),
        0.067335,
    );
    // A cylinder: normals perpendicular to the axis.
    let s = ok("c 0 0 0 1 0 0 -3 1\n");
    check_cone(
        &s.meshes[0],
        DVec3::ZERO,
        1.0,
        DVec3::new(0.0, 0.0, -3.0),
        1.0,
    );
    assert!(s.meshes[0]
        .normals
        .as_ref()
        .unwrap()
        .iter()
        .all(|n| n.z.abs() < 1e-6));
    // Pointed at the apex, and pointed at the base.
    let s = ok("c 0 0 0 1 0 0 2 0\n");
    check_cone(
        &s.meshes[0],
        DVec3::ZERO,
        1.0,
        DVec3::new(0.0, 0.0, 2.0),
        0.0,
    );
    let tip_normal = s.meshes[0].normals.as_ref().unwrap()[CONE_SEGMENTS as usize];
    assert!((tip_normal.z - 1.0 / 5f32.sqrt()).abs() < 1e-5);
    let s = ok("c 1 1 1 0 3 1 1 0.5\n");
    check_cone(
        &s.meshes[0],
        DVec3::ONE,
        0.0,
        DVec3::new(3.0, 1.0, 1.0),
        0.5,
    );
}

#[test]
fn negative_cone_radii_are_absolute() {
    assert_eq!(ok("c 0 0 0 -1 0 0 1 -0.5"), ok("c 0 0 0 1 0 0 1 0.5"));
}

#[test]
fn cones_share_the_smooth_mesh_with_pp() {
    let s = ok("c 0 0 0 1 0 0 1 1\npp 3 0 0 0 0 0 1 1 0 0 0 0 1 0 1 0 0 0 1\nc 0 0 0 1 0 0 1 1\n");
    assert_eq!(s.meshes.len(), 1);
    let k = CONE_SEGMENTS as usize;
    assert_eq!(s.meshes[0].positions.len(), 4 * k + 3);
    assert_eq!(s.meshes[0].triangles.len(), 4 * k + 1);
}

#[test]
fn comments_blank_lines_and_whitespace() {
    let s = ok(
        "# SPD scene\n\n   # indented comment\n\ts 1 2 3 4 # trailing comment\n\
                s 5 6 7 8#no space\n\x0c\r\n#last line without newline",
    );
    assert_eq!(s.spheres.len(), 2);
    assert_eq!(s.spheres[0].center, DVec3::new(1.0, 2.0, 3.0));
    assert_eq!(s.spheres[1].radius, 8.0);
    // A comment between the numbers of a statement.
    let s = ok("s 1 2 # centre so far\n3 0.5\n");
    assert_eq!(s.spheres[0].center.z, 3.0);
    // A line count survives comments: the error is on line 4.
    assert_err("# a\n# b\ns 0 0 0 1\nbogus\n", 4, "\"bogus\"");
}

// ---------------------------------------------------------------------------------------------
// Errors

#[test]
fn bad_number() {
    assert_err(
        "s 0 0 0 1\n\n\ns 1 2 3 abc\n",
        4,
        "expected a number for the sphere radius, found \"abc\"",
    );
    let e = parse("s 0 0 0 1\ns 1 2 3 abc\n", path()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "scene.nff:2: expected a number for the sphere radius, found \"abc\""
    );
    assert_err("l 1 2 x\n", 1, "z of the light position");
    assert_err("f 1 1 1 1 0 0 0 oops\n", 1, "index of refraction");
}

#[test]
fn error_on_a_later_line_names_the_statement() {
    assert_err(
        "s 0 0 0 1\np 3\n0 0 0\n1 0 0\n0 one 0\n",
        5,
        "y of the polygon vertex (vertex 3 of 3), found \"one\" (in the `p` statement of line 2)",
    );
}

#[test]
fn truncated_statements_name_the_statement_line() {
    assert_err(
        "s 0 0 0 1\ns 1 2\n\n",
        2,
        "z of the sphere centre, found the end of the file (the `s` statement is incomplete)",
    );
    assert_err(
        "s 0 0 0 1\np 3\n0 0 0\n1 0 0\n",
        2,
        "x of the polygon vertex (vertex 3 of 3), found the end of the file",
    );
    assert_err(
        "s 0 0 0 1\npp 3\n0 0 0 0 0 1\n1 0 0",
        2,
        "normal (vertex 2 of 3)",
    );
    assert_err("s 0 0 0 1\nc\n0 0 0 1\n", 2, "the cone apex centre");
    assert_err(
        "s 0 0 0 1\nv\nfrom 0 0",
        3,
        "the `from` point, found the end",
    );
    assert_err("s 0 0 0 1\np", 2, "vertex count, found the end of the file");
    assert_err("s 0 0 0 1\nf 1 1", 2, "blue of the material colour");
    assert_err("s 0 0 0 1\nl 1 2 3 0.5", 2, "green of the light colour");
}

#[test]
fn polygon_with_fewer_vertices_than_announced() {
    // The next statement's keyword is where the missing vertex was expected.
    assert_err(
        "p 3\n0 0 0\n1 0 0\ns 0 0 0 1\n",
        4,
        "expected a number for x of the polygon vertex (vertex 3 of 3), found \"s\"",
    );
}

#[test]
fn nan_and_infinity_are_rejected() {
    assert_err(
        "s 0 0 0 1\ns nan 0 0 1\n",
        2,
        "finite number for x of the sphere centre",
    );
    assert_err(
        "s 0 0 0 1\ns 0 0 0 inf\n",
        2,
        "finite number for the sphere radius, found \"inf\"",
    );
    assert_err("s 0 0 0 1\nl 0 -Infinity 0\n", 2, "finite number");
    assert_err(
        "s 0 0 0 1\nb 0 0 1e39\n",
        2,
        "finite number for blue of the background colour",
    );
    assert_err(
        "p 3 0 0 0 1 0 0 0 NaN 0\n",
        1,
        "finite number for y of the polygon vertex",
    );
    // A light's colour starting with nan is read as a (bad) colour, not as a statement.
    assert_err(
        "s 0 0 0 1\nl 0 0 0 nan 1 1\n",
        2,
        "finite number for red of the light colour",
    );
}

#[test]
fn unknown_keyword_and_stray_numbers() {
    assert_err(
        "s 0 0 0 1\n\ncube 0 0 0 1\n",
        3,
        "unknown statement \"cube\": expected one of v, b, l, f, s, p, pp, c",
    );
    assert_err(
        "s 0 0 0 1 2\n",
        1,
        "expected a statement (v, b, l, f, s, p, pp, c), found \"2\": too many numbers",
    );
    assert_err(
        "s 0 0 0 1\nfrom 0 0 0\n",
        2,
        "`from` belongs to a viewpoint block: expected `v` before it",
    );
    assert_err("S 0 0 0 1\n", 1, "unknown statement \"S\"");
}

#[test]
fn vertex_counts() {
    assert_err("p 0\n", 1, "at least 3 vertices, found a vertex count of 0");
    assert_err(
        "s 0 0 0 1\npp 2 0 0 0 0 0 1 1 0 0 0 0 1\n",
        2,
        "at least 3 vertices",
    );
    assert_err("p 1000000000000\n0 0 0\n", 1, "at most 1048576 vertices");
    assert_err(
        "p 99999999999999999999999999999999\n",
        1,
        "at most 1048576 vertices",
    );
    assert_err(
        "p -3\n",
        1,
        "whole number of vertices after `p`, found \"-3\"",
    );
    assert_err("p 3.0\n", 1, "whole number of vertices");
    assert_err("pp x\n", 1, "whole number of vertices after `pp`");
    // A large but allowed count in a short file: an error at the end, nothing huge allocated.
    assert_err(
        "p 1048576\n0 0 0\n",
        1,
        "(vertex 2 of 1048576), found the end",
    );
}

#[test]
fn sphere_radius_must_be_positive() {
    assert_err(
        "s 0 0 0 -1\n",
        1,
        "expected a positive sphere radius, found -1",
    );
    assert_err(
        "s 0 0 0 1\ns 0 0 0\n0\n",
        3,
        "positive sphere radius, found 0 (in the `s` statement of line 2)",
    );
}

#[test]
fn degenerate_cones() {
    assert_err(
        "c 0 0 0 0 0 0 1 0\n",
        1,
        "non-zero radius at the cone base or apex",
    );
    assert_err(
        "c 1 1 1 1 1 1 1 2\n",
        1,
        "distinct cone base and apex centres",
    );
    // Positions are f64: a cone beyond f32's range is a scene (the f32 world refuses it).
    assert!(parse("c 3e38 0 0 1e38 3e38 0 1 1e38\n", Path::new("t.nff")).is_ok());
    assert_err(
        "c 1e308 0 0 1e308 -1e308 0 1 1e308\n",
        1,
        "finite coordinates",
    );
}

#[test]
fn view_errors() {
    let good = "from 0 0 5 at 0 0 0 up 0 1 0 angle 45";
    assert_err(
        &format!("s 0 0 0 1\nv\n{good}\nresolution 0 512\n"),
        4,
        "1 to 65536 for the image width, found \"0\"",
    );
    assert_err(
        &format!("v {good} resolution 512 -1\n{PRIM}"),
        1,
        "for the image height, found \"-1\"",
    );
    assert_err(
        &format!("v {good} resolution 512.0 512\n{PRIM}"),
        1,
        "found \"512.0\"",
    );
    assert_err(
        &format!("v {good} resolution 99999 512\n{PRIM}"),
        1,
        "found \"99999\"",
    );
    assert_err(
        &format!("{PRIM}v\nfrom 0 0 5\nat 0 0 0\nangle 45\n{PRIM}"),
        2,
        "lacks `up`",
    );
    assert_err(&format!("{PRIM}v\n"), 2, "lacks `from`");
    assert_err(
        &format!("v {good} from 1 1 1\n{PRIM}"),
        1,
        "`from` appears twice",
    );
    assert_err(
        &format!("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 180\n{PRIM}"),
        5,
        "between 0 and 180",
    );
    assert_err(
        &format!("v {good} hither -1\n{PRIM}"),
        1,
        "non-negative hither",
    );
    assert_err(
        &format!("v from 1 1 1 at 1 1 1 up 0 1 0 angle 45\n{PRIM}"),
        1,
        "distinct `from` and `at`",
    );
    assert_err(
        &format!("v from 0 0 5 at 0 0 0 up 0 0 2 angle 45\n{PRIM}"),
        1,
        "parallel to the viewing direction",
    );
    assert_err(
        &format!("v from 0 0 5 at 0 0 0 up 0 0 0 angle 45\n{PRIM}"),
        1,
        "not zero",
    );
}

#[test]
fn scenes_without_primitives_are_empty() {
    for text in [
        "",
        "# nothing\n",
        "v from 0 0 5 at 0 0 0 up 0 1 0 angle 45\nb 0 0 0\nl 1 1 1\nf 1 1 1 1 0 0 0 1\n",
    ] {
        match parse(text, path()) {
            Err(LoadError::Empty { path: p }) => assert_eq!(p, PathBuf::from("scene.nff")),
            other => panic!("expected Empty for {text:?}, got {other:?}"),
        }
    }
    assert!(parse("", path())
        .unwrap_err()
        .to_string()
        .contains("scene.nff: the scene has no primitives"));
}

// ---------------------------------------------------------------------------------------------
// Round trips through the writer

#[test]
fn round_trip_view_background_lights_materials_spheres() {
    let text =
        "v\nfrom 2.1 1.3 1.7\nat 0 0 0\nup 0 0 1\nangle 45\nhither 0.01\nresolution 1024 768\n\
                b 0.078 0.361 0.753\nl 4 3 2\nl 1 -4 4 0.3 0.2 0.1\n\
                s -1 -1 -1 0.25\nf 1 0.9 0.7 0.5 0.5 3.0827 0.5 1.5\ns 0 0 0 0.5\n\
                s 0.272166 0.272166 0.544331 0.166667\nf 0 0 0 0 0 0 0 0\ns 1e-7 3e20 -0 1e-30\n";
    let (a, b) = round_trip(text);
    assert_eq!(a, b);
    assert_eq!(a.spheres.len(), 4);
    assert_eq!(a.materials.len(), 3);
    assert!(a.warnings.is_empty(), "{:?}", a.warnings);
}

#[test]
fn round_trip_triangles_exactly() {
    let text = "p 3 0 0 0 1 0 0 0 1 0\np 3 0.1 0.2 0.3 -5 6 7 1e-6 1e6 3.4028235e38\n\
                pp 3 0 0 0 0 0 1 1 0 0 0 0 1 0 1 0 0.6 0 0.8\n\
                f 0.2 0.7 0.2 1 0 100000 0 0\np 3 -50 -50 0 50 -50 0 50 50 0\n\
                pp 3 0 0 0 0 0 1 1 0 0 0 0 1 0 1 0 0 0 1\np 3 -50 -50 0 50 50 0 -50 50 0\n";
    let (a, b) = round_trip(text);
    assert_eq!(a, b);
    assert_eq!(a.meshes.len(), 4);
}

#[test]
fn round_trip_polygons_and_cones_as_triangle_soup() {
    let text = "p 5 0 0 0 1 0 0 1.5 1 0 0.5 2 0 -0.5 1 0\n\
                pp 4 0 0 0 0 0 1 1 0 0 0 0 1 1 1 0 0 0 1 0 1 0 0 0 1\n\
                f 0.55 0.4 0.2 1 0 100000 0 0\n\
                c 0 0 0 0.15 0 0 1 0.1005\ns 0 0 1 0.1005\nc 0 0 1 0.1005 0.417812 0 1.49793 0\n";
    let (a, b) = round_trip(text);
    assert_eq!(soup(&a), soup(&b));
    assert_eq!(
        (&a.spheres, &a.materials, &a.lights, a.camera, a.background),
        (&b.spheres, &b.materials, &b.lights, b.camera, b.background)
    );
    // And once the content is triangles, the round trip is exact.
    let c = ok(&write(&b));
    assert_eq!(b, c);
}

#[test]
fn writer_handles_scenes_not_from_nff() {
    // No materials, a material index out of range, a bad triangle: written, not a panic.
    let scene = Scene {
        meshes: vec![Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
            normals: None,
            colors: None,
            uvs: None,
            triangles: vec![[0, 1, 2], [0, 1, 7]],
            material: 3,
        }],
        spheres: vec![SphereDesc {
            center: DVec3::ONE,
            radius: 2.0,
            material: 0,
        }],
        ..Scene::default()
    };
    let text = write(&scene);
    assert!(text.contains("# skipped triangle 1 of mesh 0"));
    let back = ok(&text);
    assert_eq!(back.triangle_count(), 1);
    assert_eq!(back.materials, vec![Material::default()]);
    assert_eq!(back.spheres[0].center, DVec3::ONE);
}

// ---------------------------------------------------------------------------------------------
// Files

/// A small SPD-like scene: the `tree` header (lights without colour), materials with 8 numbers,
/// the field square as `p 4`, branches as one-line cones with joint spheres, a `pp` patch.
const SPD_LIKE: &str = "\
# tree-like: SPD header, one branch level
v
from 4.5 0.4 2
at 0 0 1.5
up 0 0 1
angle 45
hither 1
resolution 512 512
b 0.078 0.361 0.753
l -5 5 50
l 30 -30 30
l -40 -30 20
f 0.2 0.7 0.2 1 0 100000 0 0
p 4
50 50 0
-50 50 0
-50 -50 0
50 -50 0
f 0.55 0.4 0.2 1 0 100000 0 0
c 0 0 0 0.15 0 0 1 0.1005
s 0 0 1 0.1005
c 0 0 1 0.1005 0.417812 0 1.49793 0.067335
s 0.417812 0 1.49793 0.067335
c
0 0 1 0.1005
-0.2 0.3 1.5 0.0703
s -0.2 0.3 1.5 0.0703
pp 3
0 0 2 0 0 1
1 0 2 0 0 1
0 1 2 0 0 1
";

/// A file of its own in the temporary directory (tests run in parallel: one name each).
fn temp_file(name: &str, bytes: &[u8]) -> PathBuf {
    let p = std::env::temp_dir().join(format!("sahara-scene-{}-{name}", std::process::id()));
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn load_an_spd_like_file() {
    let p = temp_file("tree.nff", SPD_LIKE.as_bytes());
    let s = crate::load(&p).unwrap();
    assert_eq!(s, load(&p).unwrap());
    check_invariants(&s);
    assert_eq!(s.camera.unwrap().from, DVec3::new(4.5, 0.4, 2.0));
    assert_eq!(s.resolution, Some((512, 512)));
    assert_eq!(s.lights.len(), 3);
    assert!(s.lights.iter().all(|l| l.color.is_none()));
    assert_eq!(s.materials.len(), 2);
    assert_eq!(s.spheres.len(), 3);
    assert!(s.spheres.iter().all(|x| x.material == 1));
    // The field (2 triangles, no normals), then one smooth mesh: 3 cones and the patch.
    assert_eq!(s.meshes.len(), 2);
    assert_eq!(s.meshes[0].triangles.len(), 2);
    assert_eq!(s.meshes[1].material, 1);
    assert_eq!(
        s.meshes[1].triangles.len(),
        3 * 2 * CONE_SEGMENTS as usize + 1
    );
    assert!(s.warnings.is_empty());
    std::fs::remove_file(&p).unwrap();
}

#[test]
fn load_errors() {
    let missing = std::env::temp_dir().join("sahara-scene-nff-does-not-exist.nff");
    match load(&missing) {
        Err(LoadError::Io { path: p, .. }) => assert_eq!(p, missing),
        other => panic!("expected Io, got {other:?}"),
    }
    // Non-UTF-8 bytes in a comment (Latin-1 "é"): loaded, with a warning.
    let p = temp_file("latin1.nff", b"# caf\xe9\ns 0 0 0 1\n");
    let s = load(&p).unwrap();
    assert_eq!(s.spheres.len(), 1);
    assert_eq!(s.warnings, vec![WARN_NOT_UTF8.to_owned()]);
    std::fs::remove_file(&p).unwrap();
    // ... and in a number: a parse error on its line, naming the file.
    let p = temp_file("bad.nff", b"s 0 0 0 1\ns 0 0 0 1\xff\n");
    match load(&p) {
        Err(LoadError::Parse {
            path: q,
            line,
            message,
        }) => {
            assert_eq!((q, line), (p.clone(), 2));
            assert!(message.contains("the sphere radius"), "{message}");
        }
        other => panic!("expected Parse, got {other:?}"),
    }
    std::fs::remove_file(&p).unwrap();
}

#[test]
fn many_triangles_make_one_mesh() {
    // Not a benchmark: checks the grouping keeps one mesh for many `p 3` (20 000 here).
    let mut text = String::from("f 1 1 1 1 0 0 0 1\n");
    for i in 0..20_000 {
        let x = i as f32;
        text.push_str(&format!("p 3\n{x} 0 0\n{x} 1 0\n{x} 0 1\n"));
    }
    let s = ok(&text);
    assert_eq!(s.meshes.len(), 1);
    assert_eq!(s.triangle_count(), 20_000);
    assert_eq!(s.meshes[0].triangles[19_999], [59_997, 59_998, 59_999]);
}

// ---------------------------------------------------------------------------------------------
// Properties

/// Tokens a mutation may put in place of another.
const REPLACEMENTS: &[&str] = &[
    "0",
    "1",
    "-1",
    "3",
    "0.5",
    "-0",
    "1e40",
    "nan",
    "inf",
    "-inf",
    "abc",
    "v",
    "b",
    "l",
    "f",
    "s",
    "p",
    "pp",
    "c",
    "from",
    "at",
    "up",
    "angle",
    "hither",
    "resolution",
    "#",
    "# x\n",
    "1000000000000",
    "4294967297",
    "1048576",
    "\u{e9}",
    "\u{fffd}",
    "\n",
    "+",
    ".",
    "e",
    "0x10",
];

fn mutate(base: &str, ops: &[(u8, usize, usize)], cut: Option<usize>) -> String {
    crate::fuzz::mutate(base, &[' ', '\n'], REPLACEMENTS, " ", ops, cut)
}

/// Parsing returns a value (never panics); a parse error's line exists in the input; a scene
/// read satisfies the invariants.
fn check_any(text: &str) {
    match parse(text, path()) {
        Ok(s) => {
            check_invariants(&s);
            let again = parse(&write(&s), path()).expect("a parsed scene writes back readably");
            assert_eq!(soup(&s), soup(&again));
        }
        Err(LoadError::Parse { line, .. }) => {
            assert!(
                line >= 1 && line <= text.split('\n').count(),
                "line {line} out of range"
            );
        }
        Err(LoadError::Empty { .. }) => {}
        Err(e) => panic!("unexpected error kind: {e}"),
    }
}

/// One random statement in NFF syntax, with values the writer writes back exactly.
fn statement() -> impl Strategy<Value = String> {
    let num = prop_oneof![
        -1000.0f32..1000.0,
        proptest::num::f32::NORMAL | proptest::num::f32::SUBNORMAL | proptest::num::f32::ZERO,
    ];
    let radius = prop_oneof![
        1e-6f32..1e6,
        proptest::num::f32::POSITIVE
            .prop_filter("positive and finite", |r| *r > 0.0 && r.is_finite()),
    ];
    let v3 = (num.clone(), num.clone(), num.clone()).prop_map(|(x, y, z)| format!("{x} {y} {z}"));
    prop_oneof![
        (v3.clone(), radius.clone()).prop_map(|(c, r)| format!("s {c} {r}")),
        (v3.clone(), proptest::option::of(v3.clone())).prop_map(|(p, c)| match c {
            Some(c) => format!("l {p} {c}"),
            None => format!("l {p}"),
        }),
        v3.clone().prop_map(|c| format!("b {c}")),
        // Any weights; a positive index, which a transmitter (T > 0) needs.
        (
            v3.clone(),
            proptest::collection::vec(num.clone(), 4),
            radius
        )
            .prop_map(|(c, k, ior)| format!("f {c} {} {} {} {} {ior}", k[0], k[1], k[2], k[3])),
        proptest::collection::vec(v3.clone(), 3..7).prop_map(|vs| format!(
            "p {}\n{}",
            vs.len(),
            vs.join("\n")
        )),
        proptest::collection::vec((v3.clone(), v3.clone()), 3..7).prop_map(|vs| {
            let lines: Vec<String> = vs.iter().map(|(p, n)| format!("{p} {n}")).collect();
            format!("pp {}\n{}", vs.len(), lines.join("\n"))
        }),
        (-100.0f32..100.0, 0.0f32..10.0, 0.01f32..10.0)
            .prop_map(|(x, r0, r1)| format!("c {x} 0 0 {r0} {x} 1 2 {r1}")),
    ]
}

proptest! {
    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        check_any(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn random_nff_like_text_never_panics(
        words in proptest::collection::vec(
            prop_oneof![
                proptest::sample::select(REPLACEMENTS).prop_map(str::to_owned),
                any::<f32>().prop_map(|x| x.to_string()),
                "[ -~\n]{0,6}",
            ],
            0..60,
        )
    ) {
        check_any(&words.join(" "));
    }

    #[test]
    fn mutated_valid_scenes_never_panic(
        ops in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<usize>()), 0..6),
        cut in proptest::option::of(any::<usize>()),
    ) {
        check_any(&mutate(SPD_LIKE, &ops, cut));
    }

    #[test]
    fn written_scenes_read_back_the_same(
        view in proptest::bool::ANY,
        statements in proptest::collection::vec(statement(), 1..12),
    ) {
        let mut text = String::new();
        if view {
            text.push_str("v from 1 2 3 at 0 0 0 up 0 0 1 angle 60 hither 0.5 resolution 640 480\n");
        }
        text.push_str(&statements.join("\n"));
        text.push_str("\ns 0 0 0 1\n");
        let first = ok(&text);
        let second = ok(&write(&first));
        prop_assert_eq!(soup(&first), soup(&second));
        // Once triangulated, exactly the same.
        let third = ok(&write(&second));
        prop_assert_eq!(&second, &third);
        prop_assert_eq!(
            (&first.spheres, &first.materials, &first.lights, first.camera, first.resolution, first.background),
            (&second.spheres, &second.materials, &second.lights, second.camera, second.resolution, second.background)
        );
        prop_assert_eq!(&first.warnings, &second.warnings);
    }
}
