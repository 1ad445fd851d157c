//! The bench end to end on tiny scenes, its command line, and the dates it stamps.

use super::host::civil_from_days;
use super::measure::measure;
use super::*;
use clap::Parser;
use config::Config;
use sahara::accel::AccelKind;
use spec::{SceneName, SceneSpec};

#[derive(Parser, Debug)]
struct Cli {
    #[command(flatten)]
    args: Args,
}

fn tiny() -> Config {
    Config {
        mode: "test".to_string(),
        scenes: vec![
            SceneSpec {
                name: SceneName::Ships,
                size_factor: 0,
            },
            SceneSpec {
                name: SceneName::Tree,
                size_factor: 2,
            },
            SceneSpec {
                name: SceneName::Balls,
                size_factor: 1,
            },
        ],
        accels: vec![AccelKind::Bsp, AccelKind::Kd, AccelKind::None],
        width: 16,
        height: 16,
        depth: 3,
        repeats: 1,
        none_every: 4,
        verbose: false,
    }
}

/// Every number in `v` is finite and nothing is null.
fn all_filled(v: &serde_json::Value, at: &str) {
    match v {
        serde_json::Value::Null => panic!("{at} is null"),
        serde_json::Value::Number(n) => {
            assert!(n.as_f64().is_some_and(f64::is_finite), "{at} = {n}")
        }
        serde_json::Value::String(s) => assert!(!s.is_empty(), "{at} is empty"),
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                all_filled(x, &format!("{at}[{i}]"));
            }
        }
        serde_json::Value::Object(o) => {
            for (k, x) in o {
                all_filled(x, &format!("{at}.{k}"));
            }
        }
        serde_json::Value::Bool(_) => {}
    }
}

#[test]
fn tiny_bench_fills_every_column_and_the_accelerators_agree() {
    let report = measure(&tiny()).expect("the bench's own checks pass");
    let v = serde_json::to_value(&report).unwrap();
    let records = v["records"].as_array().unwrap();
    assert_eq!(records.len(), 9);
    let keys = [
        "scene",
        "accel",
        "width",
        "height",
        "depth",
        "threads",
        "repeats",
        "build_s",
        "render_s",
        "total_s",
        "estimated",
        "sampled_rows",
        "row_stride",
        "sampled_render_s",
        "rays",
        "mrays_per_s",
        "tree",
        "traversal_steps",
        "intersection_tests",
        "nts_per_ray",
        "nit_per_ray",
    ];
    for (i, r) in records.iter().enumerate() {
        for k in keys {
            assert!(r.get(k).is_some(), "record {i} has no {k}");
        }
        all_filled(r, &format!("records[{i}]"));
        for k in ["median", "min", "max"] {
            assert!(r["build_s"][k].as_f64().unwrap() >= 0.0);
            assert!(r["render_s"][k].as_f64().unwrap() > 0.0);
        }
        for k in ["primary", "shadow", "reflection", "total"] {
            assert!(r["rays"][k].is_u64());
        }
        assert!(r["rays"]["primary"].as_u64().unwrap() > 0);
        assert!(r["mrays_per_s"].as_f64().unwrap() > 0.0);
        assert!(r["nit_per_ray"].as_f64().unwrap() > 0.0);
        let tree = r["accel"] != "none";
        assert_eq!(r["tree"]["nodes"].as_u64().unwrap() > 0, tree);
        assert_eq!(r["nts_per_ray"].as_f64().unwrap() > 0.0, tree);
    }
    all_filled(&v["machine"], "machine");

    for scene in ["ships", "tree", "balls"] {
        let of = |accel: &str| {
            records
                .iter()
                .find(|r| r["scene"] == scene && r["accel"] == accel)
                .unwrap()
        };
        let (bsp, kd, none) = (of("bsp"), of("kd"), of("none"));
        assert_eq!(bsp["rays"], kd["rays"], "{scene}");
        assert_eq!(bsp["rays"]["primary"], 256, "{scene}");
        if scene == "ships" {
            // Rendered in full.
            assert_eq!(none["estimated"], false);
            assert_eq!(none["rays"], kd["rays"]);
            assert_eq!(none["sampled_rows"], 16);
        } else {
            // Rows 2, 6, 10 and 14: a quarter of the primary rays.
            assert_eq!(none["estimated"], true, "{scene}");
            assert_eq!(none["sampled_rows"], 4);
            assert_eq!(none["rays"]["primary"], 64);
            let (r, s) = (
                &none["render_s"]["median"],
                &none["sampled_render_s"]["median"],
            );
            assert!((r.as_f64().unwrap() / s.as_f64().unwrap() - 4.0).abs() < 1e-9);
        }
    }
    let md = report.markdown();
    let back: Report = serde_json::from_value(v.clone()).expect("the JSON reads back");
    assert_eq!(back.markdown(), md);
    assert!(md.contains("| balls(1) | sahara |"), "{md}");
    assert!(md.contains(" est."), "{md}");
    // Reduced scenes are not set beside the paper's figures.
    assert!(!md.contains("| | paper |"), "{md}");
}

#[test]
fn arguments_resolve_to_modes() {
    let parse = |a: &[&str]| {
        Config::from_args(&Cli::try_parse_from([&["bench"], a].concat()).unwrap().args).unwrap()
    };
    let full = parse(&[]);
    assert_eq!(full.mode, "full");
    assert_eq!((full.width, full.repeats, full.none_every), (1024, 3, 64));
    assert!(full.scenes.iter().all(SceneSpec::is_paper_size));
    let quick = parse(&["--quick"]);
    assert_eq!(quick.mode, "quick");
    assert_eq!((quick.width, quick.none_every), (128, 8));
    assert_eq!(quick.scenes[1].generator(), "tree(8)");
    let custom = parse(&["--scenes", "balls,tree", "--accels", "kd", "--repeats", "5"]);
    assert_eq!(custom.mode, "custom");
    assert_eq!(custom.accels, vec![AccelKind::Kd]);
    assert_eq!(custom.scenes.len(), 2);
    assert!(Cli::try_parse_from(["bench", "--repeats", "0"]).is_err());
    assert!(Cli::try_parse_from(["bench", "--scenes", "teapot"]).is_err());
    assert!(Cli::try_parse_from(["bench", "--accels", "bvh"]).is_err());
}

#[test]
fn dates() {
    assert_eq!(civil_from_days(0), (1970, 1, 1));
    assert_eq!(civil_from_days(19_723), (2024, 1, 1));
    assert_eq!(civil_from_days(11_016), (2000, 2, 29));
}
