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
                "counting_seconds",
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
    // The counting pass is timed apart, and the image is the one rendered without --stats.
    assert!(v["render"]["counting_seconds"].as_f64().unwrap() >= 0.0);
    let plain = d.join("plain.png");
    let o = render(&[
        os(&example()),
        os("-o"),
        os(&plain),
        os("--width"),
        os("80"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read(&plain).unwrap(), std::fs::read(&out).unwrap());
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

/// The names in folder `d`, sorted.
fn entries(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn camera_and_light_arguments_are_validated() {
    let d = scratch("override-args");
    let out = d.join("out.png");
    for (bad, says) in [
        (["--camera", "1,2,3"], "expected 10 comma-separated numbers"),
        (["--camera", "0,0,5,0,0,0,0,1,0,200"], "between 0 and 180"),
        (["--camera", "1,1,1,1,1,1,0,1,0,45"], "same point"),
        (["--light", "1,2"], "expected x,y,z or x,y,z,r,g,b"),
        (["--light", "1,2,3,0,-1,0"], "negative"),
    ] {
        let o = render(&[os(&example()), os("-o"), os(&out), os(bad[0]), os(bad[1])]);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{bad:?}: {}", stderr(&o));
        assert!(!out.exists(), "{bad:?}");
    }
}

#[test]
fn sizes_above_the_limits_exit_2_before_rendering() {
    let d = scratch("limits");
    let out = d.join("out.png");
    // Each edge is allowed, the total is not.
    let o = render(&[
        os(&example()),
        os("-o"),
        os(&out),
        os("--width"),
        os("16384"),
        os("--height"),
        os("16384"),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("134217728"), "{}", stderr(&o));
    // A scene asking for too large an image, and --width beyond the edge limit.
    let huge = d.join("huge.nff");
    std::fs::write(
        &huge,
        "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nresolution 40000 30000\nl 0 0 5\ns 0 0 0 1\n",
    )
    .unwrap();
    let o = render(&[os(&huge), os("-o"), os(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("16384 pixels per edge"),
        "{}",
        stderr(&o)
    );
    assert_eq!(stderr(&o).trim().lines().count(), 1, "{}", stderr(&o));
    let o = render(&[
        os(&example()),
        os("-o"),
        os(&out),
        os("--width"),
        os("16385"),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!out.exists());
    assert_eq!(entries(&d), ["huge.nff"]);
}

#[test]
fn failed_writes_leave_no_temporary_file_and_keep_the_previous_files() {
    let d = scratch("atomic");
    let out = d.join("out.png");
    let stats = d.join("stats.json");
    // The image's place is taken by a folder: the rename fails after the image was written.
    std::fs::create_dir(&out).unwrap();
    std::fs::write(&stats, "previous stats").unwrap();
    let args = |out: &Path, stats: &Path| {
        vec![
            os(&example()),
            os("-o"),
            os(out),
            os("--stats"),
            os(stats),
            os("--width"),
            os("16"),
            os("-q"),
        ]
    };
    let o = render(&args(&out, &stats));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("out.png: cannot write PNG"),
        "{}",
        stderr(&o)
    );
    assert!(out.is_dir());
    assert_eq!(std::fs::read_to_string(&stats).unwrap(), "previous stats");
    assert_eq!(entries(&d), ["out.png", "stats.json"]);

    // A good run replaces both files, through temporary files that are gone afterwards.
    let png = d.join("good.png");
    std::fs::write(&png, "previous image").unwrap();
    let o = render(&args(&png, &stats));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(image::image_dimensions(&png).unwrap(), (16, 12));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
    assert_eq!(v["render"]["width"], 16);
    assert_eq!(entries(&d), ["good.png", "out.png", "stats.json"]);

    // An EXR goes the same way.
    let exr = d.join("x.exr");
    let o = render(&[
        os(&example()),
        os("-o"),
        os(&exr),
        os("--width"),
        os("8"),
        os("-q"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(exr::meta::MetaData::read_from_file(&exr, false).is_ok());
    assert_eq!(entries(&d), ["good.png", "out.png", "stats.json", "x.exr"]);
}

/// A slow scene: 1600 spheres in a grid, for brute force at a large size.
#[cfg(unix)]
fn many_spheres(path: &Path) {
    let mut s = String::from("v\nfrom 0 0 30\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\n");
    s += "resolution 64 64\nl 5 5 30\nf 1 0 0 1 0 0 0 1\n";
    for i in 0..40 {
        for j in 0..40 {
            s += &format!("s {} {} 0 0.4\n", i - 20, j - 20);
        }
    }
    std::fs::write(path, s).unwrap();
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_the_render_with_130_and_leaves_the_previous_files() {
    use std::process::Stdio;
    use std::time::{Duration, Instant};

    let d = scratch("interrupt");
    let scene = d.join("many.nff");
    many_spheres(&scene);
    let out = d.join("out.png");
    let stats = d.join("stats.json");
    std::fs::write(&out, "previous image").unwrap();
    std::fs::write(&stats, "previous stats").unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_render"))
        .args([os(&scene), os("-o"), os(&out), os("--stats"), os(&stats)])
        .args(["--accel", "none", "--width", "2048", "--height", "2048"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run render");
    std::thread::sleep(Duration::from_millis(300));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the render finished before the interrupt: make it slower"
    );
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(kill.success());
    let sent = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if sent.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("render still running 20 s after SIGINT");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let waited = sent.elapsed();
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(130), "status {status:?}, stderr: {err}");
    assert!(
        waited < Duration::from_secs(5),
        "stopped promptly: {waited:?}"
    );
    // Stopped by the render itself (not by the handler before it started), which cleaned up.
    assert!(err.contains("interrupted: render stopped"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "previous image");
    assert_eq!(std::fs::read_to_string(&stats).unwrap(), "previous stats");
    assert_eq!(
        entries(&d),
        ["many.nff", "out.png", "stats.json"],
        "no temporary files"
    );
}

#[test]
fn stats_report_memory_per_primitive_and_only_what_the_scene_has() {
    let d = scratch("memory");
    let out = d.join("out.png");
    let memory = |scene: &Path, accel: &str| {
        let stats = d.join("m.json");
        let o = render(&[
            os(scene),
            os("-o"),
            os(&out),
            os("--quiet"),
            os("--width"),
            os("16"),
            os("--height"),
            os("16"),
            os("--accel"),
            os(accel),
            os("--stats"),
            os(&stats),
        ]);
        assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
        v["memory"].clone()
    };
    // The example: 4 triangles (36 bytes each) and 4 spheres (16 bytes each).
    let none = memory(&example(), "none");
    assert_eq!(none["primitive_bytes"], 4 * 36 + 4 * 16);
    assert_eq!(none["accel_bytes"], 0);
    let kd = memory(&example(), "kd");
    assert!(kd["accel_bytes"].as_u64().unwrap() >= 8, "{kd}");
    // Spheres only: no byte of triangle storage.
    let balls = d.join("balls.nff");
    let mut text = String::from(
        "v\nfrom 0 0 -10\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nresolution 16 16\nl 0 5 -5\n",
    );
    for i in 0..10 {
        text.push_str(&format!("s {} 0 0 0.4\n", i as f32 - 4.5));
    }
    std::fs::write(&balls, text).unwrap();
    let m = memory(&balls, "kd");
    assert_eq!(m["primitive_bytes"], 10 * 16);
    let per = m["bytes_per_primitive"].as_f64().unwrap();
    assert!(per > 16.0 && per < 200.0, "{m}");
}
