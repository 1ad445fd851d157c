//! The render farm's half in `render`: crop windows, tiles to EXR, `render assemble` and frame
//! sequences, end to end through the binary. A frame assembled from tiles is the one-machine
//! render byte for byte (PNG and EXR) for 1, 4 and 7 tiles at 1 and 2 threads and for crop
//! windows with odd edges; every bad input exits 2 with a message and writes nothing.

use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The example scene at 57x43 (its 320x240 aspect): odd sizes, quick to render.
const WIDTH: &str = "57";

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/example.nff")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sahara-farm-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn os<S: AsRef<OsStr> + ?Sized>(s: &S) -> OsString {
    s.as_ref().to_owned()
}

fn run<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_render"))
        .args(args)
        .output()
        .expect("run render")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Renders the example to `out` with `extra` options; panics unless it succeeds.
#[track_caller]
fn render(out: &Path, extra: &[&str]) -> Output {
    let mut a = vec![
        os(&example()),
        os("-o"),
        os(out),
        os("--width"),
        os(WIDTH),
        os("-q"),
    ];
    a.extend(extra.iter().map(os));
    let o = run(&a);
    assert_eq!(o.status.code(), Some(0), "{extra:?}: {}", stderr(&o));
    o
}

/// `render assemble -o out [extra] tiles...`.
fn assemble(out: &Path, extra: &[&str], tiles: &[PathBuf]) -> Output {
    let mut a = vec![os("assemble"), os("-o"), os(out), os("-q")];
    a.extend(extra.iter().map(os));
    a.extend(tiles.iter().map(os));
    run(&a)
}

#[track_caller]
fn assert_fails(o: &Output, says: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(err.contains(says), "expected {says:?} in: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(p)).unwrap()
}

/// The display window's size, the data window's corner and size, and the channel names of an
/// EXR.
type Layout = ((usize, usize), (i32, i32), (usize, usize), Vec<String>);

fn exr_layout(p: &Path) -> Layout {
    let meta = exr::meta::MetaData::read_from_file(p, false).unwrap();
    let h = &meta.headers[0];
    let d = h.shared_attributes.display_window;
    let pos = h.own_attributes.layer_position;
    (
        (d.size.x(), d.size.y()),
        (pos.x(), pos.y()),
        (h.layer_size.x(), h.layer_size.y()),
        h.channels.list.iter().map(|c| c.name.to_string()).collect(),
    )
}

/// The RGB values of an EXR by pixel of the whole image, as bits.
fn exr_pixels(p: &Path) -> Vec<((i32, i32), [u32; 3])> {
    use exr::prelude::{read_first_rgba_layer_from_file, Vec2};
    let (_, pos, _, _) = exr_layout(p);
    let img = read_first_rgba_layer_from_file(
        p,
        |res, _| (res.width(), vec![[0u32; 3]; res.area()]),
        move |(w, px), Vec2(x, y), (r, g, b, _a): (f32, f32, f32, f32)| {
            px[y * *w + x] = [r.to_bits(), g.to_bits(), b.to_bits()];
        },
    )
    .unwrap();
    let (w, px) = img.layer_data.channel_data.pixels;
    px.into_iter()
        .enumerate()
        .map(|(i, v)| ((pos.0 + (i % w) as i32, pos.1 + (i / w) as i32), v))
        .collect()
}

#[test]
fn tiles_assemble_to_the_one_machine_render_byte_for_byte() {
    let d = scratch("tiles");
    let (full_png, full_exr) = (d.join("full.png"), d.join("full.exr"));
    render(&full_png, &["--threads", "1"]);
    render(
        &full_exr,
        &[
            "--threads",
            "1",
            "--stats",
            d.join("full.json").to_str().unwrap(),
        ],
    );
    let full = json(&d.join("full.json"));
    for n in [1u32, 4, 7] {
        for threads in ["1", "2"] {
            let tiles: Vec<PathBuf> = (0..n)
                .map(|i| d.join(format!("t{n}-{threads}-{i}.exr")))
                .collect();
            // The stats beside each tile, as the farm script names them.
            for (i, t) in tiles.iter().enumerate() {
                let stats = t.with_extension("json");
                render(
                    t,
                    &[
                        "--tiles",
                        &n.to_string(),
                        "--tile",
                        &i.to_string(),
                        "--threads",
                        threads,
                        "--stats",
                        stats.to_str().unwrap(),
                    ],
                );
                let (display, pos, size, channels) = exr_layout(t);
                assert_eq!(display, (57, 43), "display window = the whole image");
                let (y0, y1) = (
                    (i as u32 * 43).div_ceil(n),
                    ((i as u32 + 1) * 43).div_ceil(n),
                );
                assert_eq!((pos, size), ((0, y0 as i32), (57, (y1 - y0) as usize)));
                assert_eq!(channels, exr_layout(&full_exr).3);
            }
            let (png, exr_out, stats) = (
                d.join(format!("a{n}-{threads}.png")),
                d.join(format!("a{n}-{threads}.exr")),
                d.join(format!("a{n}-{threads}.json")),
            );
            // Any order of the tiles.
            let mut shuffled = tiles.clone();
            shuffled.reverse();
            let o = assemble(&png, &["--stats", stats.to_str().unwrap()], &shuffled);
            assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
            let o = assemble(&exr_out, &[], &tiles);
            assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
            assert!(
                read(&png) == read(&full_png),
                "{n} tiles, {threads} threads: PNG differs"
            );
            assert_eq!(exr_pixels(&exr_out), exr_pixels(&full_exr), "{n} tiles");
            assert!(
                read(&exr_out) == read(&full_exr),
                "{n} tiles: EXR file differs"
            );
            // The summed counts are the whole frame's.
            let s = json(&stats);
            assert_eq!(s["tiles"], n);
            for k in ["rays", "hits", "traversal_steps", "intersection_tests"] {
                assert_eq!(s["render"][k], full["render"][k], "{n} tiles: {k}");
            }
            assert_eq!(s["render"]["width"], 57);
            let t = &s["render"]["seconds"];
            assert!(
                t["max"].as_f64().unwrap() <= t["sum"].as_f64().unwrap(),
                "{s}"
            );
            assert!(s["accel"]["build_seconds"]["sum"].is_f64());
            assert_eq!(s["scene"], full["scene"]);
        }
    }
}

#[test]
fn crops_with_odd_edges_hold_the_whole_render_s_pixels() {
    let d = scratch("crops");
    let full_exr = d.join("full.exr");
    let full_png = d.join("full.png");
    render(&full_exr, &[]);
    render(&full_png, &[]);
    let whole: std::collections::HashMap<_, _> = exr_pixels(&full_exr).into_iter().collect();
    // Fractions that meet tile the image; their pixel bounds round up (ceil) on both sides.
    let crops = [
        "0,0.37,0,0.61",
        "0.37,1,0,0.61",
        "0,0.5,0.61,1",
        "0.5,1,0.61,1",
    ];
    let mut parts = Vec::new();
    for (i, c) in crops.iter().enumerate() {
        let p = d.join(format!("c{i}.exr"));
        render(
            &p,
            &["--crop", c, "--threads", if i % 2 == 0 { "1" } else { "2" }],
        );
        for (at, v) in exr_pixels(&p) {
            assert_eq!(whole[&at], v, "{c}: pixel {at:?}");
        }
        parts.push(p);
    }
    // 57 * 0.37 = 21.09 -> 22, 43 * 0.61 = 26.23 -> 27.
    assert_eq!(exr_layout(&parts[0]).2, (22, 27));
    assert_eq!(exr_layout(&parts[1]).1, (22, 0));
    let out = d.join("crops.png");
    let o = assemble(&out, &[], &parts);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(read(&out) == read(&full_png));

    // Pixel bounds with odd corners, to PNG: the crop alone, and one warning.
    let png = d.join("px.png");
    let mut a = vec![os(&example()), os("-o"), os(&png), os("--width"), os(WIDTH)];
    a.extend(["--pixel-bounds", "3,40,5,30"].map(os));
    let o = run(&a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let warnings: Vec<_> = stderr(&o)
        .lines()
        .filter(|l| l.starts_with("warning"))
        .map(String::from)
        .collect();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].contains("only EXR tiles"), "{warnings:?}");
    let crop = image::open(&png).unwrap().to_rgb8();
    let all = image::open(&full_png).unwrap().to_rgb8();
    assert_eq!(crop.dimensions(), (37, 25));
    for (x, y, p) in crop.enumerate_pixels() {
        assert_eq!(
            p,
            all.get_pixel(x + 3, y + 5),
            "pixel ({x}, {y}) of the crop"
        );
    }
    // A window's statistics count its pixels and say which they are.
    let stats = d.join("px.json");
    render(
        &d.join("px.exr"),
        &[
            "--pixel-bounds",
            "3,40,5,30",
            "--stats",
            stats.to_str().unwrap(),
        ],
    );
    let s = json(&stats);
    assert_eq!(s["render"]["rays"]["primary"], 37 * 25);
    assert_eq!(
        s["render"]["window"],
        serde_json::json!({"x0": 3, "x1": 40, "y0": 5, "y1": 30})
    );
}

#[test]
fn frames_orbit_and_a_frame_alone_or_tiled_is_the_sequence_s() {
    let d = scratch("frames");
    let seq = d.join("f_%03d.png");
    render(
        &seq,
        &[
            "--frames",
            "3",
            "--orbit",
            "90",
            "--stats",
            d.join("s_%03d.json").to_str().unwrap(),
        ],
    );
    let names: Vec<PathBuf> = (0..3).map(|k| d.join(format!("f_{k:03}.png"))).collect();
    for n in &names {
        assert!(n.exists(), "{}", n.display());
    }
    assert_eq!(json(&d.join("s_002.json"))["render"]["frame"], 2);
    // Frame 0 is the scene's own camera; the others turn.
    let plain = d.join("plain.png");
    render(&plain, &[]);
    assert!(read(&names[0]) == read(&plain));
    assert!(read(&names[1]) != read(&names[0]));
    assert!(read(&names[2]) != read(&names[1]));
    // --frame K writes frame K's name of the sequence, the same bytes.
    let alone = d.join("g_%03d.png");
    render(&alone, &["--frames", "3", "--orbit", "90", "--frame", "1"]);
    assert_eq!(
        std::fs::read_dir(&d)
            .unwrap()
            .filter(|e| e
                .as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with("g_"))
            .count(),
        1
    );
    assert!(read(&d.join("g_001.png")) == read(&names[1]));
    // Tiles and frames combine.
    let tiles: Vec<PathBuf> = (0..2)
        .map(|i| {
            let pattern = d.join(format!("t_%03d-{i}.exr"));
            render(
                &pattern,
                &[
                    "--frames",
                    "3",
                    "--orbit",
                    "90",
                    "--frame",
                    "2",
                    "--tiles",
                    "2",
                    "--tile",
                    &i.to_string(),
                ],
            );
            d.join(format!("t_002-{i}.exr"))
        })
        .collect();
    let out = d.join("t2.png");
    let o = assemble(&out, &[], &tiles);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(read(&out) == read(&names[2]));
}

#[test]
fn bad_windows_tiles_and_frames_exit_2_without_output() {
    let d = scratch("bad-args");
    let out = d.join("out.exr");
    for (bad, says) in [
        (&["--crop", "0,1,0"][..], "3 values given"),
        (&["--crop", "0,1,0,x"], "'x' is not a finite number"),
        (&["--crop", "0,1.2,0,1"], "outside 0..1"),
        (&["--crop", "0.5,0.5,0,1"], "empty"),
        (&["--crop", "0.001,0.002,0,1"], "holds no pixel"),
        (&["--pixel-bounds", "0,58,0,10"], "outside the 57x43 image"),
        (&["--pixel-bounds", "5,5,0,10"], "empty"),
        (&["--pixel-bounds", "0,-1,0,10"], "not a whole number"),
        (
            &["--crop", "0,1,0,1", "--pixel-bounds", "0,1,0,1"],
            "cannot be used with",
        ),
        (
            &["--crop", "0,1,0,1", "--tiles", "2", "--tile", "0"],
            "cannot be used with",
        ),
        (&["--tiles", "3", "--tile", "3"], "numbered 0 to 2"),
        (&["--tiles", "44", "--tile", "0"], "at most 43 tiles"),
        (&["--tiles", "3"], "--tile"),
        (&["--frames", "3", "--orbit", "90"], "frame-number pattern"),
        (
            &["--frames", "3", "--orbit", "90", "--frame", "3"],
            "numbered 0 to 2",
        ),
        (&["--frames", "3"], "--orbit"),
    ] {
        let mut a = vec![os(&example()), os("-o"), os(&out), os("--width"), os(WIDTH)];
        a.extend(bad.iter().map(os));
        assert_fails(&run(&a), says);
        assert!(!out.exists(), "{bad:?}");
    }
    let pattern = d.join("x_%04d.exr");
    let mut a = vec![os(&example()), os("-o"), os(&pattern)];
    assert_fails(&run(&a), "without --frames");
    a.extend(["--frames", "2", "--orbit", "30", "--stats"].map(os));
    a.push(os(&d.join("one.json")));
    assert_fails(&run(&a), "--stats for 2 frames");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "nothing written");
}

/// A 2x2 RGB EXR tile at the origin of a `width x height` display window.
fn tiny_tile(p: &Path, width: usize, height: usize) {
    use exr::prelude::*;
    let layer = Layer::new(
        (2, 2),
        LayerAttributes::default(),
        Encoding::default(),
        SpecificChannels::rgb(|_| (0.5f32, 0.25f32, 0.125f32)),
    );
    Image::new(
        ImageAttributes::new(IntegerBounds::new(Vec2(0, 0), Vec2(width, height))),
        layer,
    )
    .write()
    .to_file(p)
    .unwrap();
}

#[test]
fn assemble_refuses_display_windows_larger_than_render_makes() {
    let d = scratch("assemble-huge");
    let out = d.join("out.exr");
    for (name, size, says) in [
        (
            "wide.exr",
            (100_000, 2),
            "wide.exr: the 100000x2 display window exceeds 16384 pixels per edge",
        ),
        (
            "tall.exr",
            (2, 16_385),
            "tall.exr: the 2x16385 display window exceeds 16384 pixels per edge",
        ),
        (
            "many.exr",
            (16_384, 16_384),
            "many.exr: the 16384x16384 display window is 268435456 pixels, more than the \
             134217728",
        ),
    ] {
        let tile = d.join(name);
        tiny_tile(&tile, size.0, size.1);
        assert_fails(&assemble(&out, &[], &[tile]), says);
        assert!(!out.exists(), "nothing written: {name}");
    }
    // At the limits the window is accepted, and the gap of the tiny tile is what is refused.
    let edge = d.join("edge.exr");
    tiny_tile(&edge, 16_384, 2);
    assert_fails(
        &assemble(&out, &[], &[edge]),
        "do not cover the 16384x2 image",
    );
    assert!(!out.exists());
}

/// Two tiles of the example at `width` in `d`, with their statistics.
fn two_tiles(d: &Path, name: &str, width: &str) -> Vec<PathBuf> {
    (0..2)
        .map(|i| {
            let t = d.join(format!("{name}-{i}.exr"));
            let stats = t.with_extension("json");
            let mut a = vec![
                os(&example()),
                os("-o"),
                os(&t),
                os("-q"),
                os("--width"),
                os(width),
            ];
            a.extend(["--tiles", "2", "--tile", &i.to_string(), "--stats"].map(os));
            a.push(os(&stats));
            let o = run(&a);
            assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
            t
        })
        .collect()
}

#[test]
fn assemble_refuses_gaps_overlaps_and_foreign_files() {
    let d = scratch("assemble-errors");
    let tiles = two_tiles(&d, "t", WIDTH);
    let out = d.join("out.png");
    let check = |tiles: &[PathBuf], extra: &[&str], says: &str| {
        assert_fails(&assemble(&out, extra, tiles), says);
        assert!(!out.exists(), "nothing written: {says}");
    };
    // A gap: the missing rows are listed.
    check(
        &tiles[..1],
        &[],
        "missing (1 range): pixels x 0..57, y 22..43",
    );
    // An overlap, named by both files and the shared pixels.
    let crop = d.join("crop.exr");
    render(&crop, &["--pixel-bounds", "10,20,15,30"]);
    check(
        &[tiles[0].clone(), tiles[1].clone(), crop.clone()],
        &[],
        "overlap in pixels x 10..20, y 15..22",
    );
    // A hole in the middle, bounded by crops.
    let around: Vec<PathBuf> = ["0,57,0,10", "0,5,10,43", "30,57,10,43", "5,30,20,43"]
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let p = d.join(format!("around{i}.exr"));
            render(&p, &["--pixel-bounds", b]);
            p
        })
        .collect();
    check(&around, &[], "pixels x 5..30, y 10..20");
    // Tiles of another image size.
    let other = two_tiles(&d, "w", "61");
    check(
        &[tiles[0].clone(), other[1].clone()],
        &[],
        "display window 61x46",
    );
    // Other channels: an EXR with R and G only, in the place of a tile.
    let rg = d.join("rg.exr");
    {
        use exr::prelude::*;
        let layer = Layer::new(
            (57, 21),
            LayerAttributes::default().with_position(Vec2(0, 22)),
            Encoding::default(),
            SpecificChannels::build()
                .with_channel("G")
                .with_channel("R")
                .with_pixel_fn(|_| (0.5f32, 0.25f32)),
        );
        Image::new(
            ImageAttributes::new(IntegerBounds::new(Vec2(0, 0), Vec2(57, 43))),
            layer,
        )
        .write()
        .to_file(&rg)
        .unwrap();
    }
    check(
        &[tiles[0].clone(), rg.clone()],
        &[],
        "channels G (F32), R (F32), but",
    );
    check(
        std::slice::from_ref(&rg),
        &[],
        "expected those render writes",
    );
    // Not an EXR at all, a missing file, and a truncated tile.
    let png = d.join("t.png");
    render(&png, &[]);
    check(
        &[tiles[0].clone(), png],
        &[],
        "t.png: not a readable OpenEXR tile",
    );
    check(
        &[d.join("nope.exr")],
        &[],
        "nope.exr: not a readable OpenEXR tile",
    );
    let cut = d.join("cut.exr");
    let bytes = read(&tiles[1]);
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    check(&[tiles[0].clone(), cut], &[], "cut.exr");
    // The output format is checked before anything is read.
    assert_fails(
        &assemble(&d.join("out.jpg"), &[], &tiles),
        "expected .png or .exr",
    );
    // --stats needs every tile's statistics, of the pixels the tile holds.
    let stats = d.join("sum.json");
    let moved = d.join("moved.exr");
    std::fs::copy(&tiles[1], &moved).unwrap();
    check(
        &[tiles[0].clone(), moved.clone()],
        &["--stats", stats.to_str().unwrap()],
        "moved.json: cannot read the statistics of",
    );
    std::fs::copy(
        tiles[0].with_extension("json"),
        moved.with_extension("json"),
    )
    .unwrap();
    check(
        &[tiles[0].clone(), moved],
        &["--stats", stats.to_str().unwrap()],
        "the statistics of pixels x 0..57, y 0..22, but",
    );
    assert!(!stats.exists());
    // No tile at all is a usage error.
    let o = run(&[os("assemble"), os("-o"), os(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // And with everything right, both outputs appear.
    let o = assemble(&out, &["--stats", stats.to_str().unwrap()], &tiles);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(out.exists() && stats.exists());
}

#[test]
fn an_unlit_scene_s_headlight_follows_each_frame_s_camera() {
    // No camera (framed) and no light (a headlight at the camera): a frame rendered alone
    // equals the same frame of the sequence, whose world gets the light per frame.
    let d = scratch("headlight-frames");
    let scene = d.join("bare.nff");
    std::fs::write(&scene, "f 1 0 0 1 0 0 0 1\ns 3 2 1 0.5\ns 0 0 0 1\n").unwrap();
    let frames = |out: &Path, extra: &[&str]| {
        let mut a = vec![os(&scene), os("-o"), os(out), os("-q")];
        a.extend(
            [
                "--width", "40", "--height", "30", "--frames", "3", "--orbit", "120",
            ]
            .map(os),
        );
        a.extend(extra.iter().map(os));
        let o = run(&a);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    };
    frames(&d.join("s_%d.png"), &[]);
    frames(&d.join("k_%d.png"), &["--frame", "1"]);
    assert!(read(&d.join("k_1.png")) == read(&d.join("s_1.png")));
    assert!(read(&d.join("s_0.png")) != read(&d.join("s_1.png")));
}

/// The `sahara.render` identity attribute of an EXR, if it has one.
fn exr_identity(p: &Path) -> Option<String> {
    let meta = exr::meta::MetaData::read_from_file(p, false).unwrap();
    let key = exr::prelude::Text::from("sahara.render");
    match meta.headers[0].own_attributes.other.get(&key) {
        Some(exr::prelude::AttributeValue::Text(t)) => Some(t.to_string()),
        None => None,
        Some(other) => panic!("{}: {other:?}", p.display()),
    }
}

#[test]
fn tiles_of_different_frames_or_without_identity_mixed_are_refused() {
    let d = scratch("identity");
    // Two tiles of each of the two frames of one sequence: the same size, the same scene.
    for i in 0..2 {
        render(
            &d.join(format!("f_%d-{i}.exr")),
            &[
                "--frames",
                "2",
                "--orbit",
                "40",
                "--tiles",
                "2",
                "--tile",
                &i.to_string(),
            ],
        );
    }
    let tile = |k: u32, i: u32| d.join(format!("f_{k}-{i}.exr"));
    let (a, b) = (exr_identity(&tile(0, 0)), exr_identity(&tile(1, 1)));
    let a = a.expect("render writes the identity");
    assert_eq!(exr_identity(&tile(0, 1)).as_ref(), Some(&a));
    assert!(a.contains("frame=0/2") && a.contains("example.nff"), "{a}");
    assert!(
        b.as_deref().is_some_and(|b| b.contains("frame=1/2")),
        "{b:?}"
    );
    let out = d.join("out.exr");
    let o = assemble(&out, &[], &[tile(0, 0), tile(1, 1)]);
    assert_fails(&o, "f_1-1.exr: sahara.render \"");
    assert_fails(&o, "frame=1/2");
    assert_fails(&o, "but ");
    assert_fails(&o, "f_0-0.exr has sahara.render \"");
    assert!(!out.exists(), "nothing written");
    // Each frame's own tiles assemble, and the result keeps the identity.
    let o = assemble(&out, &[], &[tile(1, 0), tile(1, 1)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(exr_identity(&out), b);
    // The accel does not enter the identity: none/bsp/kd give the same pixels.
    let none = d.join("none_%d-1.exr");
    render(
        &none,
        &[
            "--frames", "2", "--orbit", "40", "--tiles", "2", "--tile", "1", "--accel", "none",
        ],
    );
    assert_eq!(exr_identity(&d.join("none_0-1.exr")).as_ref(), Some(&a));
    // A tile from elsewhere (no identity) mixed with render's is refused; such tiles alone are
    // accepted (assemble_refuses_display_windows_larger_than_render_makes assembles them).
    let foreign = d.join("foreign.exr");
    tiny_tile(&foreign, 57, 43);
    let o = assemble(&out, &[], &[tile(0, 0), foreign.clone()]);
    assert_fails(&o, "foreign.exr: no sahara.render attribute, but");
    let o = assemble(&out, &[], &[foreign, tile(0, 0)]);
    assert_fails(&o, "has no sahara.render attribute");
}
