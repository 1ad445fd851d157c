//! The `render` binary end to end: exit codes, messages, output files, the stats document.

use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/example.nff")
}

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sahara-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn render<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_render"))
        .args(args)
        .output()
        .expect("run render")
}

fn os<S: AsRef<OsStr> + ?Sized>(s: &S) -> OsString {
    s.as_ref().to_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_bad_scene_exits_2_names_file_and_line_and_writes_nothing() {
    let d = scratch("bad");
    let scene = d.join("bad.nff");
    std::fs::write(&scene, "b 0 0 0\nl 1 2 3\ns 0 0 zero 1\n").unwrap();
    let out = d.join("out.png");
    let o = render(&[os(&scene), os("-o"), os(&out)]);
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("bad.nff:3"), "stderr: {err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists(), "no image for a bad scene");
}

#[test]
fn a_missing_scene_or_unknown_format_exits_2() {
    let d = scratch("missing");
    let out = d.join("out.png");
    let o = render(&[os(&d.join("nope.nff")), os("-o"), os(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nope.nff"), "{}", stderr(&o));
    let txt = d.join("scene.txt");
    std::fs::write(&txt, "s 0 0 0 1\n").unwrap();
    let o = render(&[os(&txt), os("-o"), os(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.exists());
}

#[test]
fn bad_arguments_exit_2_without_output() {
    let d = scratch("args");
    let out = d.join("out.png");
    for bad in [
        vec!["--width", "0"],
        vec!["--depth", "100000"],
        vec!["--ambient", "nan"],
        vec!["--accel", "octree"],
    ] {
        let mut a = vec![os(&example()), os("-o"), os(&out)];
        a.extend(bad.iter().map(os));
        let o = render(&a);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(!out.exists(), "{bad:?}");
    }
    // An extension we cannot write: a usage error, found before rendering.
    let jpg = d.join("out.jpg");
    let o = render(&[os(&example()), os("-o"), os(&jpg)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(".png"), "{}", stderr(&o));
    assert!(!jpg.exists());
}

#[test]
fn an_unwritable_output_exits_1() {
    let d = scratch("unwritable");
    let out = d.join("no/such/dir/out.png");
    let o = render(&[
        os(&example()),
        os("-o"),
        os(&out),
        os("--width"),
        os("32"),
        os("-q"),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("out.png") && err.contains("cannot write"),
        "{err}"
    );
}

#[test]
fn renders_png_of_the_right_size_and_writes_stats() {
    let d = scratch("png");
    let out = d.join("ex.png");
    let stats = d.join("stats.json");
    // The example asks for 320x240: --width alone keeps the aspect.
    let o = render(&[
        os(&example()),
        os("-o"),
        os(&out),
        os("--width"),
        os("80"),
        os("--stats"),
        os(&stats),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(image::image_dimensions(&out).unwrap(), (80, 60));
    let err = stderr(&o);
    assert!(
        err.contains("Mrays/s") && err.contains("4 spheres"),
        "summary: {err}"
    );

    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
    for (section, keys) in [
        ("scene", &["triangles", "spheres", "lights"][..]),
        ("accel", &["kind", "build_seconds"][..]),
        (
            "render",
            &[
                "seconds",
                "width",
                "height",
                "rays",
                "hits",
                "traversal_steps",
                "intersection_tests",
            ][..],
        ),
    ] {
        for k in keys {
            assert!(v[section].get(*k).is_some(), "{section}.{k} missing in {v}");
        }
    }
    for kind in ["rays", "hits"] {
        for k in ["primary", "shadow", "reflection"] {
            assert!(v["render"][kind][k].is_u64(), "render.{kind}.{k} in {v}");
        }
    }
    assert_eq!(v["scene"]["triangles"], 4);
    assert_eq!(v["scene"]["spheres"], 4);
    assert_eq!(v["scene"]["lights"], 2);
    assert_eq!(v["accel"]["kind"], "kd");
    assert!(v["accel"]["nodes"].as_u64().unwrap() >= 1);
    assert_eq!(
        (v["render"]["width"].clone(), v["render"]["height"].clone()),
        (80.into(), 60.into())
    );
    assert_eq!(v["render"]["rays"]["primary"], 80 * 60);
    let hits = v["render"]["hits"]["primary"].as_u64().unwrap();
    assert!(hits > 0 && hits < 80 * 60, "the sky is visible: {hits}");
    assert!(v["render"]["rays"]["reflection"].as_u64().unwrap() > 0);
    assert!(
        v["render"]["intersection_tests"].as_u64().unwrap() > 0,
        "work counted with --stats"
    );
}

#[test]
fn linear_png_skips_the_srgb_curve_and_exr_is_float() {
    let d = scratch("formats");
    let srgb = d.join("srgb.png");
    let linear = d.join("linear.png");
    let exr = d.join("ex.exr");
    for (out, extra) in [(&srgb, None), (&linear, Some("--linear-png")), (&exr, None)] {
        let mut a = vec![
            os(&example()),
            os("-o"),
            os(out),
            os("--height"),
            os("30"),
            os("-q"),
        ];
        a.extend(extra.map(os));
        let o = render(&a);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(o.stderr.is_empty(), "--quiet: {}", stderr(&o));
    }
    let s = image::open(&srgb).unwrap().to_rgb8();
    let l = image::open(&linear).unwrap().to_rgb8();
    assert_eq!(s.dimensions(), (40, 30));
    // The corner sees the background (0.25, 0.35, 0.55), written as the peers write it.
    assert_eq!(l.get_pixel(0, 0).0, [64, 89, 140]);
    // ... and sRGB-encoded: 0.25 -> 0.5371, 0.35 -> 0.6257, 0.55 -> 0.7681.
    assert_eq!(s.get_pixel(0, 0).0, [137, 160, 196]);
    let brighter = s
        .pixels()
        .zip(l.pixels())
        .all(|(a, b)| (0..3).all(|c| a[c] >= b[c]));
    assert!(brighter, "the sRGB curve lifts every value");

    let meta = exr::meta::MetaData::read_from_file(&exr, false).unwrap();
    let h = &meta.headers[0];
    assert_eq!((h.layer_size.0, h.layer_size.1), (40, 30));
    assert_eq!(h.channels.list.len(), 3);
    assert!(h
        .channels
        .list
        .iter()
        .all(|c| c.sample_type == exr::meta::attribute::SampleType::F32));
}

#[test]
fn a_scene_without_camera_and_lights_is_framed_and_headlit() {
    let d = scratch("headlight");
    let scene = d.join("bare.nff");
    std::fs::write(&scene, "f 1 0 0 1 0 0 0 1\ns 3 2 1 0.5\n").unwrap();
    let out = d.join("bare.png");
    let o = render(&[
        os(&scene),
        os("-o"),
        os(&out),
        os("--width"),
        os("24"),
        os("--height"),
        os("16"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("headlight"), "warned: {}", stderr(&o));
    let img = image::open(&out).unwrap().to_rgb8();
    // The sphere sits in the middle of the frame, lit (red) where it faces the camera.
    let [r, g, b] = img.get_pixel(12, 8).0;
    assert!(r > 200 && g == 0 && b == 0, "{:?}", [r, g, b]);
    // The corners see the (black) background.
    assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0]);
    assert_eq!(img.get_pixel(23, 15).0, [0, 0, 0]);
}

#[test]
fn tree_options_shape_the_tree_and_are_validated() {
    let d = scratch("tree-options");
    let out = d.join("out.png");
    let figures = |accel: &str, extra: &[&str]| {
        let stats = d.join(format!("{accel}.json"));
        let mut args = vec![os(&example()), os("-o"), os(&out), os("--quiet")];
        args.extend([os("--width"), os("32"), os("--height"), os("24")]);
        args.extend([os("--accel"), os(accel), os("--stats"), os(&stats)]);
        args.extend(extra.iter().map(os));
        let o = render(&args);
        assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
        v["accel"].clone()
    };
    let shallow = figures("bsp", &["--max-depth", "2", "--min-prims", "1"]);
    assert_eq!(shallow["kind"], "bsp");
    assert!(shallow["max_depth"].as_u64().unwrap() <= 2, "{shallow}");
    let deep = figures("bsp", &["--max-depth", "12", "--min-prims", "1"]);
    assert!(
        deep["nodes"].as_u64() > shallow["nodes"].as_u64(),
        "{deep} vs {shallow}"
    );
    // Expensive traversal steps make a shallower kd-tree than cheap ones.
    let cheap = figures("kd", &["--ct", "1", "--ci", "100"]);
    let dear = figures("kd", &["--ct", "100", "--ci", "1"]);
    assert!(
        cheap["nodes"].as_u64() > dear["nodes"].as_u64(),
        "{cheap} vs {dear}"
    );
    for bad in [
        ["--ct", "0"],
        ["--ci", "nan"],
        ["--empty-bonus", "1.5"],
        ["--max-depth", "99"],
    ] {
        let o = render(&[os(&example()), os("-o"), os(&out), os(bad[0]), os(bad[1])]);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
    }
}
