//! `render` on glTF files with `KHR_lights_punctual` lights that the tests write (JSON with a
//! data-URI buffer): the red cube under a 100 cd point light at the analytic value in
//! linear EXR, spots placed and turned by their node, the range cut-off, directional lights,
//! colour × intensity, both precisions; and `--exposure`.

use serde_json::{json, Value};
use std::f32::consts::PI;
use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};

mod common;

use common::{render, stderr};

fn scratch(name: &str) -> PathBuf {
    common::scratch("lights", name)
}

fn os<S: AsRef<OsStr> + ?Sized>(s: &S) -> OsString {
    s.as_ref().to_owned()
}

fn base64(bytes: &[u8]) -> String {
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

/// The cube `[-1, 1]³`: 8 corners (f32) and 12 outward-wound triangles (u16): 96 + 72 bytes.
fn cube_bin() -> Vec<u8> {
    let mut b = Vec::new();
    for i in 0..8 {
        for axis in 0..3 {
            let v: f32 = if i >> axis & 1 == 1 { 1.0 } else { -1.0 };
            b.extend(v.to_le_bytes());
        }
    }
    // Corner index = x + 2y + 4z (bit set: +1); each face two triangles, counterclockwise seen
    // from outside.
    let faces: [[u16; 4]; 6] = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    for [a, b_, c, d] in faces {
        for i in [a, b_, c, a, c, d] {
            b.extend(i.to_le_bytes());
        }
    }
    b
}

/// A glTF of the red cube (baseColorFactor 0.9, 0.1, 0.1; dielectric, rough: matte), a camera
/// at (0, 0, 8) looking down −Z at the +z face, and `light` on a node with `transform` (TRS
/// properties).
fn cube_gltf(dir: &Path, light: Value, transform: Value) -> PathBuf {
    let mut light_node = transform;
    light_node["extensions"] = json!({"KHR_lights_punctual": {"light": 0}});
    let doc = json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [light]}},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2]}],
        "nodes": [
            {"mesh": 0},
            {"translation": [0.0, 0.0, 8.0], "camera": 0},
            light_node
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.2, "znear": 0.1}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {
            "baseColorFactor": [0.9, 0.1, 0.1, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0
        }}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3",
             "min": [-1.0, -1.0, -1.0], "max": [1.0, 1.0, 1.0]},
            {"bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 96},
            {"buffer": 0, "byteOffset": 96, "byteLength": 72}
        ],
        "buffers": [{"byteLength": 168,
                     "uri": format!("data:application/octet-stream;base64,{}", base64(&cube_bin()))}]
    });
    let p = dir.join("cube.gltf");
    std::fs::write(&p, doc.to_string()).unwrap();
    p
}

/// The linear RGB pixels of an EXR, row by row, and its width.
fn exr_pixels(path: &Path) -> (usize, Vec<[f32; 3]>) {
    let image = exr::prelude::read_first_rgba_layer_from_file(
        path,
        |res, _| (res.width(), vec![[0f32; 3]; res.width() * res.height()]),
        |(w, px): &mut (usize, Vec<[f32; 3]>), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            px[pos.y() * *w + pos.x()] = [r, g, b];
        },
    )
    .unwrap();
    image.layer_data.channel_data.pixels
}

const SIZE: &str = "9";

/// Renders `scene` to `name` (EXR or PNG) with `extra` arguments at 9 x 9 pixels.
fn render_to(scene: &Path, out: &Path, extra: &[&str]) {
    let mut a = vec![
        os(scene),
        os("-o"),
        os(out),
        os("--width"),
        os(SIZE),
        os("-q"),
    ];
    a.extend(extra.iter().map(os));
    let o = render(&a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// The centre pixel of the 9 x 9 EXR render of `scene`: the cube's +z face at (0, 0, 1), seen
/// head on from the camera.
fn centre(scene: &Path, extra: &[&str]) -> [f32; 3] {
    let out = scene.with_extension("exr");
    render_to(scene, &out, extra);
    let (w, px) = exr_pixels(&out);
    px[4 * w + 4]
}

#[track_caller]
fn assert_close(got: [f32; 3], want: [f32; 3]) {
    for c in 0..3 {
        let tol = 1e-5 * want[c].abs().max(1e-3);
        assert!((got[c] - want[c]).abs() <= tol, "{got:?} is not {want:?}");
    }
}

const RED: [f32; 3] = [0.9, 0.1, 0.1];

fn red_times(k: f32) -> [f32; 3] {
    RED.map(|c| c / PI * k)
}

/// The scene: 100 cd seven units from the face it lights head on gives base colour / pi
/// × 100 / 7², in both precisions; the light's colour multiplies channel by channel.
#[test]
fn the_red_cube_under_a_100_cd_point_light_has_the_analytic_value() {
    let d = scratch("cube");
    let at_8 = json!({"translation": [0.0, 0.0, 8.0]});
    let scene = cube_gltf(
        &d,
        json!({"type": "point", "intensity": 100.0}),
        at_8.clone(),
    );
    let want = red_times(100.0 / 49.0);
    assert_close(centre(&scene, &[]), want);
    assert_close(centre(&scene, &["--precision", "f64"]), want);
    // No headlight is added, no approximation warned about.
    let o = render(&[
        os(&scene),
        os("-o"),
        os(&d.join("w.png")),
        os("--width"),
        os(SIZE),
    ]);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));

    let coloured = json!({"type": "point", "intensity": 100.0, "color": [1.0, 0.5, 0.25]});
    let scene = cube_gltf(&d, coloured, at_8);
    let [r, g, b] = want;
    assert_close(centre(&scene, &[]), [r, g * 0.5, b * 0.25]);
}

/// A spot at the camera: its node's rotation turns the cone; inside the inner cone full
/// intensity, between the cones the extension's falloff, beyond the outer cone black.
#[test]
fn spots_are_turned_by_their_node_and_fall_off_between_their_cones() {
    let d = scratch("spot");
    let (inner, outer) = (0.2f32, 0.4f32);
    let spot = json!({"type": "spot", "intensity": 100.0,
                      "spot": {"innerConeAngle": inner, "outerConeAngle": outer}});
    let full = red_times(100.0 / 49.0);
    for (tilt, factor) in [
        (0.0f32, 1.0f32),
        (0.15, 1.0),
        (0.3, {
            let t = (0.3f32.cos() - outer.cos()) / (inner.cos() - outer.cos());
            t * t
        }),
        (0.5, 0.0),
    ] {
        // Turned by `tilt` about +x: the axis leaves the face's centre at that angle.
        let (s, c) = (tilt / 2.0).sin_cos();
        let node = json!({"translation": [0.0, 0.0, 8.0], "rotation": [s, 0.0, 0.0, c]});
        let scene = cube_gltf(&d, spot.clone(), node);
        let got = centre(&scene, &[]);
        let want = full.map(|v| v * factor);
        if factor == 0.0 {
            assert_eq!(got, [0.0; 3], "tilt {tilt}");
        } else {
            // The cone factor's cosines are computed once in f64 and once here in f32.
            for ch in 0..3 {
                assert!(
                    (got[ch] - want[ch]).abs() <= 1e-4 * want[ch],
                    "tilt {tilt}: {got:?} vs {want:?}"
                );
            }
        }
    }
}

/// `range` cuts the point light off smoothly: `1 - (d / range)^4` inside, nothing beyond.
#[test]
fn a_light_range_windows_the_inverse_square() {
    let d = scratch("range");
    let at_8 = json!({"translation": [0.0, 0.0, 8.0]});
    let scene = cube_gltf(
        &d,
        json!({"type": "point", "intensity": 100.0, "range": 10.0}),
        at_8.clone(),
    );
    let window = 1.0 - (0.7f32).powi(4);
    assert_close(centre(&scene, &[]), red_times(100.0 / 49.0 * window));
    let scene = cube_gltf(
        &d,
        json!({"type": "point", "intensity": 100.0, "range": 6.5}),
        at_8,
    );
    assert_eq!(centre(&scene, &[]), [0.0; 3]);
}

/// A directional light travels along its node's −Z: lux × cos(theta), whatever its position.
#[test]
fn directional_lights_travel_along_their_nodes_minus_z() {
    let d = scratch("directional");
    let sun = json!({"type": "directional", "intensity": 3.0});
    // 60° about +x: cos(theta) = 1/2 on the +z face; the translation does not matter.
    let (s, c) = (PI / 6.0).sin_cos();
    let node = json!({"translation": [50.0, -7.0, 3.0], "rotation": [s, 0.0, 0.0, c]});
    let scene = cube_gltf(&d, sun.clone(), node);
    assert_close(centre(&scene, &["--precision", "f64"]), red_times(1.5));
    assert_close(centre(&scene, &[]), red_times(1.5));
    // Turned to travel up (+z): the +z face is unlit.
    let node = json!({"rotation": [1.0, 0.0, 0.0, 0.0]});
    assert_eq!(centre(&cube_gltf(&d, sun, node), &[]), [0.0; 3]);
}

/// `--exposure 1` doubles the linear (EXR) pixels exactly, and the PNG follows the sRGB curve
/// of the doubled values; the exposure joins the EXR's identity.
#[test]
fn exposure_scales_linear_values_before_the_srgb_curve() {
    let d = scratch("exposure");
    let at_8 = json!({"translation": [0.0, 0.0, 8.0]});
    let scene = cube_gltf(&d, json!({"type": "point", "intensity": 100.0}), at_8);
    let (plain, twice) = (d.join("plain.exr"), d.join("twice.exr"));
    render_to(&scene, &plain, &[]);
    render_to(&scene, &twice, &["--exposure", "1"]);
    let (_, a) = exr_pixels(&plain);
    let (_, b) = exr_pixels(&twice);
    assert!(a.iter().any(|p| p[0] > 0.0));
    for (p, q) in a.iter().zip(&b) {
        assert_eq!(p.map(|c| c * 2.0), *q);
    }
    let bytes = std::fs::read(&twice).unwrap();
    assert!(bytes.windows(12).any(|w| w == b"exposure=1.0"));
    assert!(!std::fs::read(&plain)
        .unwrap()
        .windows(9)
        .any(|w| w == b"exposure="));

    let png = d.join("twice.png");
    render_to(&scene, &png, &["--exposure", "1"]);
    let img = image::open(&png).unwrap().to_rgb8();
    let srgb8 = |v: f32| {
        let v = v.clamp(0.0, 1.0);
        let s = if v <= 0.003_130_8 {
            12.92 * v
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0 + 0.5) as u8
    };
    let want = a[4 * 9 + 4].map(|c| srgb8(2.0 * c));
    assert_eq!(img.get_pixel(4, 4).0, want);
}

#[test]
fn a_bad_exposure_exits_2_without_output() {
    let d = scratch("bad-exposure");
    let scene = cube_gltf(&d, json!({"type": "point", "intensity": 1.0}), json!({}));
    let out = d.join("x.png");
    for bad in ["nan", "inf", "-inf", "1e9", "-101", "bright"] {
        let o = render(&[os(&scene), os("-o"), os(&out), os("--exposure"), os(bad)]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        assert!(stderr(&o).contains("--exposure"), "{bad}: {}", stderr(&o));
        assert!(!out.exists(), "{bad}");
    }
}
