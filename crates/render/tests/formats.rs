//! `render` on OBJ and glTF: files the tests write (a glTF triangle with a camera and a light, an
//! OBJ quad with a material library), the camera and light overrides, refused outside URIs, and
//! the real models made by other tools found through `SAHARA_MODELS` (skipped with a note where
//! it is unset or not a folder).

use serde_json::json;
use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sahara-formats-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn render_in<S: AsRef<OsStr>>(dir: Option<&Path>, args: &[S]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_render"));
    c.args(args);
    if let Some(d) = dir {
        c.current_dir(d);
    }
    c.output().expect("run render")
}

fn render<S: AsRef<OsStr>>(args: &[S]) -> Output {
    render_in(None, args)
}

fn os<S: AsRef<OsStr> + ?Sized>(s: &S) -> OsString {
    s.as_ref().to_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[track_caller]
fn assert_one_error_line(o: &Output) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

fn base64(bytes: &[u8]) -> String {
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

/// The triangle (0,0,0) (1,0,0) (0,1,0) and u16 indices 0 1 2 (padded): 44 bytes.
fn triangle_bin() -> Vec<u8> {
    let mut b = Vec::new();
    for v in [0f32, 0., 0., 1., 0., 0., 0., 1., 0.] {
        b.extend(v.to_le_bytes());
    }
    for i in [0u16, 1, 2, 0] {
        b.extend(i.to_le_bytes());
    }
    b
}

/// A glTF with the triangle (default material: matte white), a perspective camera at
/// (0.3, 0.3, 3) looking down −Z at it, and a white point light of 4 pi cd at (0.3, 0.3, 2),
/// which gives the matte white under it radiance 1 (4 pi cd / 2² / pi).
fn triangle_gltf(buffer_uri: &str) -> String {
    json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1.0, 1.0, 1.0], "intensity": 12.566371}
        ]}},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2]}],
        "nodes": [
            {"mesh": 0},
            {"translation": [0.3, 0.3, 3.0], "camera": 0},
            {"translation": [0.3, 0.3, 2.0], "extensions": {"KHR_lights_punctual": {"light": 0}}}
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6}
        ],
        "buffers": [{"byteLength": 44, "uri": buffer_uri}]
    })
    .to_string()
}

fn data_uri_gltf(dir: &Path) -> PathBuf {
    let p = dir.join("triangle.gltf");
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64(&triangle_bin())
    );
    std::fs::write(&p, triangle_gltf(&uri)).unwrap();
    p
}

fn rgb(path: &Path) -> image::RgbImage {
    image::open(path).unwrap().to_rgb8()
}

#[test]
fn a_gltf_renders_with_its_camera_and_light() {
    let d = scratch("gltf");
    let scene = data_uri_gltf(&d);
    let out = d.join("t.png");
    let o = render(&[os(&scene), os("-o"), os(&out), os("--width"), os("32")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        !stderr(&o).contains("headlight"),
        "the file's light is used: {}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("1 lights"), "{}", stderr(&o));
    let img = rgb(&out);
    // No resolution in glTF: --width alone gives a square image.
    assert_eq!(img.dimensions(), (32, 32));
    // The camera looks at (0.3, 0.3) on the triangle, lit head-on by the white light.
    let [r, g, b] = img.get_pixel(16, 16).0;
    assert!(r > 200 && g > 200 && b > 200, "{:?}", [r, g, b]);
    // The top-left corner looks past the triangle's edge at the black background.
    assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0]);
}

#[test]
fn camera_and_lights_given_on_the_command_line_override_the_files() {
    let d = scratch("override");
    let scene = data_uri_gltf(&d);
    // A green light in place of the file's white one.
    let green = d.join("green.png");
    let o = render(&[
        os(&scene),
        os("-o"),
        os(&green),
        os("--width"),
        os("32"),
        os("--light"),
        os("0.3,0.3,2,0,1,0"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let [r, g, b] = rgb(&green).get_pixel(16, 16).0;
    assert!(r == 0 && g > 200 && b == 0, "{:?}", [r, g, b]);
    // Two lights: both are used (and scaled by 1/sqrt(2), as the peers do).
    let two = d.join("two.png");
    let o = render(&[
        os(&scene),
        os("-o"),
        os(&two),
        os("--width"),
        os("32"),
        os("--light"),
        os("0.3,0.3,2,1,0,0"),
        os("--light"),
        os("0.3,0.3,2,0,0,1"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("2 lights"), "{}", stderr(&o));
    let [r, g, b] = rgb(&two).get_pixel(16, 16).0;
    assert!(r > 150 && g == 0 && b > 150, "{:?}", [r, g, b]);
    // A camera looking away from the triangle sees only background.
    let away = d.join("away.png");
    let o = render(&[
        os(&scene),
        os("-o"),
        os(&away),
        os("--width"),
        os("32"),
        os("--camera"),
        os("0.3,0.3,3,0.3,0.3,10,0,1,0,30"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(rgb(&away).pixels().all(|p| p.0 == [0, 0, 0]));
    // ... and one looking back at it from behind (two-sided) sees it again.
    let back = d.join("back.png");
    let o = render(&[
        os(&scene),
        os("-o"),
        os(&back),
        os("--width"),
        os("32"),
        os("--camera"),
        os("0.3,0.3,-3,0.3,0.3,0,0,1,0,30"),
        os("--light"),
        os("0.3,0.3,-2"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let [r, g, b] = rgb(&back).get_pixel(16, 16).0;
    assert!(r > 200 && g > 200 && b > 200, "{:?}", [r, g, b]);
}

#[test]
fn an_outside_buffer_uri_exits_2_unless_allowed() {
    let d = scratch("outside");
    let models = d.join("models");
    std::fs::create_dir(&models).unwrap();
    std::fs::write(d.join("triangle.bin"), triangle_bin()).unwrap();
    let scene = models.join("outside.gltf");
    std::fs::write(&scene, triangle_gltf("../triangle.bin")).unwrap();
    let out = d.join("out.png");
    let o = render(&[os(&scene), os("-o"), os(&out), os("--width"), os("16")]);
    assert_one_error_line(&o);
    let err = stderr(&o);
    assert!(
        err.contains("outside.gltf") && err.contains("../triangle.bin"),
        "{err}"
    );
    assert!(err.contains("pass --allow-outside-uris"), "{err}");
    assert!(!out.exists());
    let o = render(&[
        os(&scene),
        os("-o"),
        os(&out),
        os("--width"),
        os("16"),
        os("--allow-outside-uris"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(rgb(&out).dimensions(), (16, 16));
    assert!(rgb(&out).pixels().any(|p| p.0 != [0, 0, 0]));
}

#[test]
fn broken_models_exit_2_with_one_line() {
    let d = scratch("broken");
    let out = d.join("out.png");
    for (name, bytes) in [
        ("not.glb", &b"this is not a glb at all"[..]),
        (
            "trunc.gltf",
            &b"{\"asset\": {\"version\": \"2.0\"}, \"nodes\": ["[..],
        ),
        ("nan.obj", &b"v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n"[..]),
        ("empty.obj", &b"# nothing\n"[..]),
        ("bad-index.obj", &b"v 0 0 0\nf 1 2 3\n"[..]),
    ] {
        let p = d.join(name);
        std::fs::write(&p, bytes).unwrap();
        let o = render(&[os(&p), os("-o"), os(&out)]);
        assert_one_error_line(&o);
        assert!(stderr(&o).contains(name), "{name}: {}", stderr(&o));
        assert!(!out.exists(), "{name}");
    }
}

#[test]
fn an_obj_is_framed_and_headlit_and_honours_its_materials() {
    let d = scratch("obj");
    std::fs::write(
        d.join("quad.obj"),
        "mtllib quad.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nusemtl blue\nf 1 2 3 4\n",
    )
    .unwrap();
    std::fs::write(d.join("quad.mtl"), "newmtl blue\nKd 0 0 1\n").unwrap();
    // As a new user would type it: no -o, the image goes to out.png in the current folder.
    let o = render_in(Some(&d), &["quad.obj", "--width", "24", "--height", "16"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("headlight"), "{}", stderr(&o));
    let img = rgb(&d.join("out.png"));
    assert_eq!(img.dimensions(), (24, 16));
    let [r, g, b] = img.get_pixel(12, 8).0;
    assert!(r == 0 && g == 0 && b > 150, "{:?}", [r, g, b]);
    // The framing fits the bounding sphere: the corners see the background.
    assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0]);
    assert_eq!(img.get_pixel(23, 15).0, [0, 0, 0]);
    // Seen edge-on (from +x, in the quad's plane), the quad vanishes.
    let o = render_in(
        Some(&d),
        &[
            "quad.obj",
            "-o",
            "edge.png",
            "--width",
            "24",
            "--camera",
            "10,0,0,0,0,0,0,1,0,40",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let lit = rgb(&d.join("edge.png"))
        .pixels()
        .filter(|p| p.0 != [0, 0, 0])
        .count();
    assert!(lit <= 24, "{lit} pixels see an edge-on quad");
}

/// The folder of the real models (`SAHARA_MODELS`; a relative path is taken from the workspace
/// root, as `.ci/run` means it), or `None` with a note.
fn models() -> Option<PathBuf> {
    let Some(d) = std::env::var_os("SAHARA_MODELS") else {
        println!("skipped: SAHARA_MODELS is not set (the real models live outside the project)");
        return None;
    };
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(d);
    if d.is_dir() {
        Some(d)
    } else {
        println!("skipped: SAHARA_MODELS={} is not a folder", d.display());
        None
    }
}

#[test]
fn real_obj_models_render_visibly() {
    let Some(m) = models() else { return };
    let d = scratch("real-obj");
    for name in ["stanford-bunny.obj", "teapot.obj"] {
        let out = d.join(format!("{name}.png"));
        let o = render(&[
            os(&m.join(name)),
            os("-o"),
            os(&out),
            os("--width"),
            os("64"),
            os("--height"),
            os("64"),
        ]);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
        let img = rgb(&out);
        assert_eq!(img.dimensions(), (64, 64), "{name}");
        let lit = img.pixels().filter(|p| p.0 != [0, 0, 0]).count();
        assert!(
            lit > 64 * 64 / 10,
            "{name}: only {lit} pixels show the model"
        );
        assert!(
            lit < 64 * 64 * 9 / 10,
            "{name}: {lit} pixels: the model fills the frame"
        );
        for (x, y) in [(0, 0), (63, 0), (0, 63), (63, 63)] {
            assert_eq!(
                img.get_pixel(x, y).0,
                [0, 0, 0],
                "{name}: corner ({x}, {y})"
            );
        }
    }
}
