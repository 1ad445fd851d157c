//! `render` on PLY and compressed glTF: the real bunny (`bun_zipper.ply`) and the Draco
//! `Box.glb` through `SAHARA_MODELS` (skipped with a note where it is unset), and PLY files the
//! test writes: a point cloud and a broken file exit 2 with one error line.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sahara-plyc-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn render(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_render"))
        .args(args)
        .output()
        .expect("run render")
}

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

fn render_to(model: &Path, out: &Path, w: u32, h: u32) -> Output {
    let (w, h) = (w.to_string(), h.to_string());
    render(&[
        model.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--width".as_ref(),
        w.as_ref(),
        "--height".as_ref(),
        h.as_ref(),
    ])
}

#[test]
fn draco_box_renders_red() {
    let Some(m) = models() else { return };
    let d = scratch("box");
    let out = d.join("box.png");
    let o = render_to(&m.join("Box.glb"), &out, 64, 48);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("12 triangles"), "{err}");
    let img = image::open(&out).unwrap().to_rgb8();
    let [r, g, b] = img.get_pixel(32, 24).0;
    assert!(
        r > 100 && g < 20 && b < 20,
        "centre pixel {r} {g} {b}: not red"
    );
    assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0]);
}

#[test]
fn stanford_bunny_ply_renders() {
    let Some(m) = models() else { return };
    let d = scratch("bunny");
    let out = d.join("bunny.png");
    let o = render_to(&m.join("bun_zipper.ply"), &out, 64, 64);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("69451 triangles"), "{err}");
    let img = image::open(&out).unwrap().to_rgb8();
    let lit = img.pixels().filter(|p| p.0 != [0, 0, 0]).count();
    assert!(
        lit > 64 * 64 / 10 && lit < 64 * 64 * 9 / 10,
        "{lit} pixels show the bunny"
    );
}

#[test]
fn point_clouds_and_broken_ply_exit_2_with_one_line() {
    let d = scratch("bad");
    let cloud = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
                 property float z\nend_header\n0 0 0\n1 1 1\n";
    let broken = cloud.replace("element vertex 2", "element vertex 3");
    for (name, text, want) in [
        ("cloud.ply", cloud.to_owned(), "element face: a point cloud"),
        (
            "broken.ply",
            broken,
            "broken.ply:3: element vertex: 3 items impossible",
        ),
    ] {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        let out = d.join("out.png");
        let o = render_to(&p, &out, 8, 8);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{name}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(want),
            "{name}: {err}"
        );
        assert!(!out.exists(), "{name}");
    }
}
