//! `render --aov` end to end through the binary: the EXR's channel layout read back by the
//! `exr` crate's reader (names, UINT and FLOAT types, miss values), colours unchanged, the
//! per-pixel counts summed equal to the `--stats` totals of the render path, AOV tiles
//! assembled byte for byte into the one-machine EXR, and the errors (a PNG output, bad lists,
//! tiles with different channels) exit 2 with a message.

use exr::prelude::{read, FlatSamples, ReadChannels, ReadLayers};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod common;

use common::{example, render as run, stderr};

fn scratch(name: &str) -> PathBuf {
    common::scratch("aov", name)
}

/// Renders the example at 64x48 to `out` with `extra`; panics unless it succeeds.
#[track_caller]
fn render(out: &Path, extra: &[&str]) {
    let ex = example();
    let mut a = vec![
        ex.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "64",
        "--height",
        "48",
        "-q",
    ];
    a.extend(extra);
    let o = run(&a);
    assert_eq!(o.status.code(), Some(0), "{extra:?}: {}", stderr(&o));
}

#[derive(Debug, PartialEq)]
enum Samples {
    F32(Vec<f32>),
    U32(Vec<u32>),
}

/// The channels of an EXR by name, read by the `exr` crate.
fn channels(path: &Path) -> BTreeMap<String, Samples> {
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .unwrap();
    image
        .layer_data
        .channel_data
        .list
        .iter()
        .map(|c| {
            let s = match &c.sample_data {
                FlatSamples::F32(v) => Samples::F32(v.clone()),
                FlatSamples::U32(v) => Samples::U32(v.clone()),
                FlatSamples::F16(_) => panic!("no half channels"),
            };
            (c.name.to_string(), s)
        })
        .collect()
}

fn f32s<'a>(c: &'a BTreeMap<String, Samples>, name: &str) -> &'a [f32] {
    match &c[name] {
        Samples::F32(v) => v,
        other => panic!("{name} is {other:?}"),
    }
}

fn u32s<'a>(c: &'a BTreeMap<String, Samples>, name: &str) -> &'a [u32] {
    match &c[name] {
        Samples::U32(v) => v,
        other => panic!("{name} is not UINT: {other:?}"),
    }
}

fn sum(v: &[u32]) -> u64 {
    v.iter().map(|&c| u64::from(c)).sum()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

const ALL: &str = "rays,depth,normal,albedo,primitive,steps,tests";

#[test]
fn channel_layout_values_and_totals() {
    let d = scratch("layout");
    let (plain, aov, stats) = (d.join("plain.exr"), d.join("aov.exr"), d.join("aov.json"));
    render(&plain, &[]);
    render(&aov, &["--aov", ALL, "--stats", stats.to_str().unwrap()]);
    let c = channels(&aov);
    let names: Vec<&str> = c.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "B",
            "G",
            "N.X",
            "N.Y",
            "N.Z",
            "R",
            "Z",
            "albedo.B",
            "albedo.G",
            "albedo.R",
            "primitive",
            "rays",
            "steps",
            "tests"
        ]
    );
    // The colours are the plain render's.
    let p = channels(&plain);
    assert_eq!(p.len(), 3);
    for k in ["R", "G", "B"] {
        assert_eq!(c[k], p[k], "{k}");
    }
    let prim = u32s(&c, "primitive");
    let z = f32s(&c, "Z");
    let nz = f32s(&c, "N.Z");
    assert_eq!(prim.len(), 64 * 48);
    assert!(prim.contains(&u32::MAX) && prim.iter().any(|&p| p != u32::MAX));
    for i in 0..prim.len() {
        if prim[i] == u32::MAX {
            assert_eq!(z[i], f32::INFINITY, "pixel {i}");
            assert_eq!(nz[i], 0.0, "pixel {i}");
            assert_eq!(f32s(&c, "albedo.R")[i], 0.0, "pixel {i}");
        } else {
            assert!(z[i].is_finite() && z[i] > 0.0, "pixel {i}");
            let n = ["N.X", "N.Y", "N.Z"].map(|k| f32s(&c, k)[i]);
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            assert!((len - 1.0).abs() < 1e-4, "pixel {i}: |N| = {len}");
        }
    }
    // The per-pixel counts sum to the render path's totals in --stats, and the rays to the
    // render's ray count; the paper's counting pass stays beside them.
    let s = json(&stats);
    let r = &s["render"];
    let pc = &r["pixel_counts"];
    assert_eq!(
        sum(u32s(&c, "steps")),
        pc["traversal_steps"].as_u64().unwrap()
    );
    assert_eq!(
        sum(u32s(&c, "tests")),
        pc["intersection_tests"].as_u64().unwrap()
    );
    assert_eq!(sum(u32s(&c, "rays")), pc["rays"].as_u64().unwrap());
    let rays: u64 = ["primary", "shadow", "reflection", "refraction"]
        .iter()
        .map(|k| r["rays"][k].as_u64().unwrap())
        .sum();
    assert_eq!(pc["rays"].as_u64().unwrap(), rays);
    assert!(r["traversal_steps"].as_u64().unwrap() > 0);
    assert!(pc["source"].as_str().unwrap().contains("packets"));
    // Without counts asked for, no pixel_counts section.
    let (depth, depth_stats) = (d.join("depth.exr"), d.join("depth.json"));
    render(
        &depth,
        &["--aov", "depth", "--stats", depth_stats.to_str().unwrap()],
    );
    assert!(json(&depth_stats)["render"].get("pixel_counts").is_none());
    assert_eq!(f32s(&channels(&depth), "Z"), z);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn aov_tiles_assemble_into_the_one_machine_exr() {
    let d = scratch("tiles");
    let whole = d.join("whole.exr");
    render(&whole, &["--aov", ALL]);
    // Three bands of 16 rows: on the 16-pixel tile grid, so every count is the whole render's.
    let tiles: Vec<PathBuf> = (0..3).map(|i| d.join(format!("t{i}.exr"))).collect();
    for (i, t) in tiles.iter().enumerate() {
        let i = i.to_string();
        render(t, &["--aov", ALL, "--tiles", "3", "--tile", &i]);
    }
    let out = d.join("assembled.exr");
    let mut a = vec!["assemble", "-q", "-o", out.to_str().unwrap()];
    a.extend(tiles.iter().map(|t| t.to_str().unwrap()));
    let o = run(&a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&whole).unwrap());
    assert!(matches!(channels(&out)["primitive"], Samples::U32(_)));

    // Five bands cut the grid: colours and surface channels still the whole render's, counts
    // summed to the tiles' own totals.
    let tiles: Vec<PathBuf> = (0..5).map(|i| d.join(format!("f{i}.exr"))).collect();
    for (i, t) in tiles.iter().enumerate() {
        let (i, s) = (i.to_string(), t.with_extension("json"));
        render(
            t,
            &[
                "--aov",
                ALL,
                "--tiles",
                "5",
                "--tile",
                &i,
                "--stats",
                s.to_str().unwrap(),
            ],
        );
    }
    let (out, stats) = (d.join("five.exr"), d.join("five.json"));
    let mut a = vec![
        "assemble",
        "-q",
        "-o",
        out.to_str().unwrap(),
        "--stats",
        stats.to_str().unwrap(),
    ];
    a.extend(tiles.iter().map(|t| t.to_str().unwrap()));
    let o = run(&a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (got, want) = (channels(&out), channels(&whole));
    for k in ["R", "G", "B", "Z", "N.X", "albedo.G", "primitive"] {
        assert_eq!(got[k], want[k], "{k}");
    }
    let pc = &json(&stats)["render"]["pixel_counts"];
    assert_eq!(
        sum(u32s(&got, "tests")),
        pc["intersection_tests"].as_u64().unwrap()
    );
    assert_eq!(sum(u32s(&got, "rays")), sum(u32s(&want, "rays")));

    // Tiles with different channels, and AOV tiles to PNG: exit 2, nothing written.
    let plain = d.join("plain1.exr");
    render(&plain, &["--tiles", "3", "--tile", "1"]);
    let bad = d.join("bad.exr");
    let t0 = tiles_of(&d, 0);
    let o = run(&[
        "assemble",
        "-o",
        bad.to_str().unwrap(),
        t0.to_str().unwrap(),
        plain.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("channels"), "{}", stderr(&o));
    assert!(!bad.exists());
    let png = d.join("out.png");
    let mut a = vec!["assemble", "-o", png.to_str().unwrap()];
    let three: Vec<PathBuf> = (0..3).map(|i| d.join(format!("t{i}.exr"))).collect();
    a.extend(three.iter().map(|t| t.to_str().unwrap()));
    let o = run(&a);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(".exr"), "{}", stderr(&o));
    assert!(!png.exists());
    let _ = std::fs::remove_dir_all(&d);
}

fn tiles_of(d: &Path, i: usize) -> PathBuf {
    d.join(format!("t{i}.exr"))
}

#[test]
fn bad_aov_options_exit_2_with_a_message() {
    let d = scratch("bad");
    let ex = example();
    let png = d.join("x.png");
    let o = run(&[
        ex.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--aov",
        "depth",
        "--width",
        "8",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("use an .exr output") && e.contains("--aov depth"),
        "{e}"
    );
    assert!(!png.exists());
    let exr = d.join("x.exr");
    for (list, says) in [
        ("depth,depth", "given twice"),
        ("depth,heat", "unknown AOV `heat`"),
        ("", "empty AOV list"),
        ("normal,,rays", "empty AOV list"),
    ] {
        let o = run(&[
            ex.to_str().unwrap(),
            "-o",
            exr.to_str().unwrap(),
            "--aov",
            list,
        ]);
        assert_eq!(o.status.code(), Some(2), "{list}");
        assert!(stderr(&o).contains(says), "{list}: {}", stderr(&o));
        assert!(!exr.exists());
    }
    let _ = std::fs::remove_dir_all(&d);
}
