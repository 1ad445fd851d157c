//! The peers' parsers on logs the renderers printed, the image differences, and the ratios and
//! Markdown of a made-up peer table.

use super::parse::*;
use super::table::*;
use crate::bench::figures::{Machine, Spread};

/// The statistics POV-Ray 3.7.0.10 printed here for ships at 256x256 (abridged, with its
/// carriage returns).
const POVRAY_LOG: &str = "==== [Parsing...] ========\r\n\
Parser Time\n  Parse Time:       0 hours  0 minutes  2 seconds (2.918 seconds)\n\
          using 1 thread(s) with 2.900 CPU-seconds total\n\
  Bounding Time:    0 hours  0 minutes  2 seconds (2.370 seconds)\n\
          using 1 thread(s) with 2.360 CPU-seconds total\n\
Pixels:            65536   Samples:               0   Smpls/Pxl: 0.00\n\
Rays:             104177   Saved:                 0   Max Level: 4/4\n\
Mesh                            327679           59674     18.21\n\
Shadow Ray Tests:             95840   Succeeded:                  4281\n\
Shadow Cache Hits:             4063\n\
Reflected Rays:               38641\n\
Render Time:\n  Photon Time:      No photons\n\
  Trace Time:       0 hours  0 minutes  4 seconds (4.204 seconds)\n\
          using 2 thread(s) with 8.083 CPU-seconds total\nPOV-Ray finished\n";

const EMBREE_LOG: &str = "scene: assets/generated/balls.nff\n\
  spheres 597871  triangles 2  lights 3  materials 5  (cones skipped 0)\n\
parse_s 0.331\n\
setup_s 0.012 (geometry buffers)\n\
build_s 0.128 (rtcCommitScene, quality high, 2 threads)\n\
render_s 0.921 (1024x1024, 2 threads, max depth 3)\n\
rays primary 1048576 shadow 3847194 reflect 727770 total 5623540\n\
mrays_per_s 6.106\nwrote balls.embree.ppm\n";

const TIME_V: &str = "\tCommand being timed: \"povray +Iships.pov\"\n\
\tUser time (seconds): 0.11\n\
\tMaximum resident set size (kbytes): 18652\n\
\tExit status: 0\n";

#[test]
fn povray_statistics() {
    let r = parse_povray(POVRAY_LOG).unwrap();
    assert_eq!(r.parse_s, Some(2.918));
    assert_eq!(r.build_s, 2.370);
    assert_eq!(r.render_s, 4.204);
    assert_eq!(r.rays, 104_177 + 95_840);
    assert!(parse_povray("Rays: 5\n").is_err());
    assert!(parse_povray(&POVRAY_LOG.replace("Trace Time", "Trace")).is_err());
}

#[test]
fn embree_report() {
    let r = parse_embree(EMBREE_LOG).unwrap();
    assert_eq!(r.parse_s, Some(0.331));
    assert_eq!(r.setup_s, Some(0.012));
    assert_eq!(r.build_s, 0.128);
    assert_eq!(r.render_s, 0.921);
    assert_eq!(r.rays, 5_623_540);
    assert!(parse_embree(&EMBREE_LOG.replace("render_s", "x")).is_err());
}

#[test]
fn sahara_stats_and_time() {
    let json = r#"{"scene": {"triangles": 2}, "accel": {"kind": "kd", "build_seconds": 1.5},
        "render": {"seconds": 1.25, "rays": {"primary": 10, "shadow": 20, "reflection": 3}}}"#;
    let r = parse_sahara_stats(json).unwrap();
    assert_eq!((r.build_s, r.render_s, r.rays), (1.5, 1.25, 33));
    assert!(parse_sahara_stats("{}").is_err());
    assert_eq!(parse_time_v(TIME_V), Some(18652));
    assert_eq!(parse_time_v("nothing"), None);
}

#[test]
fn ppm_and_differences() {
    let mut ppm = b"P6\n# a comment\n2 1\n255\n".to_vec();
    ppm.extend([10, 20, 30, 40, 50, 60]);
    let (w, h, px) = parse_ppm(&ppm).unwrap();
    assert_eq!((w, h), (2, 1));
    assert_eq!(px, vec![10, 20, 30, 40, 50, 60]);
    assert!(parse_ppm(b"P3\n1 1\n255\n").is_err());
    assert!(parse_ppm(b"P6\n2 2\n255\n\x01\x02").is_err());
    let (mean, frac, max) = diff_rgb8(&px, &[10, 20, 30, 40, 50, 72]).unwrap();
    assert!((mean - 2.0).abs() < 1e-12);
    assert_eq!((frac, max), (0.5, 12));
    assert!(diff_rgb8(&px, &[1, 2, 3]).is_err());
}

fn record(scene: &str, renderer: Renderer, build: f64, render: f64, mem: f64) -> PeerRecord {
    let s = |x: f64| Spread {
        median: x,
        min: x,
        max: x,
    };
    PeerRecord {
        scene: scene.to_string(),
        renderer: renderer.key().to_string(),
        runs: 3,
        build_s: s(build),
        render_s: s(render),
        total_s: build + render,
        parse_s: (!renderer.is_sahara()).then(|| s(0.3)),
        setup_s: None,
        process_build_s: None,
        process_render_s: None,
        wall_s: s(build + render + 1.0),
        peak_rss_mib: Some(mem),
        rays: 5_623_540,
    }
}

fn records_for_zero() -> Vec<PeerRecord> {
    vec![
        record("tree", Renderer::SaharaKd, 1.0, 1.0, 1.0),
        record("tree", Renderer::PovRay, 1.0, 1.0, 1.0),
    ]
}

#[test]
fn ratios_and_markdown() {
    let records = vec![
        record("balls", Renderer::SaharaBsp, 0.25, 1.5, 300.0),
        record("balls", Renderer::SaharaKd, 1.5, 1.25, 400.0),
        record("balls", Renderer::PovRay, 2.5, 5.0, 800.0),
        record("balls", Renderer::Embree, 0.125, 1.0, 200.0),
    ];
    let r = ratios(&records);
    assert_eq!(r.len(), 4);
    let kd_embree = r
        .iter()
        .find(|x| x.ours == "sahara-kd" && x.peer == "embree")
        .unwrap();
    assert_eq!(kd_embree.build, Some(12.0));
    assert_eq!(kd_embree.render, Some(1.25));
    assert!((kd_embree.total.unwrap() - 2.75 / 1.125).abs() < 1e-12);
    assert_eq!(kd_embree.peak_memory, Some(2.0));
    let kd_pov = r
        .iter()
        .find(|x| x.ours == "sahara-kd" && x.peer == "povray")
        .unwrap();
    assert_eq!(kd_pov.render, Some(0.25));
    // A peer's zero build makes no ratio.
    let mut zero = records_for_zero();
    zero[1].build_s.median = 0.0;
    assert_eq!(ratios(&zero)[0].build, None);
    assert_eq!(ratio(0.25), "0.25x");
    assert_eq!(ratio(12.0), "12.0x");
    assert_eq!(ratio(f64::NAN), "–");

    let report = PeerReport {
        job: Job {
            width: 1024,
            height: 1024,
            depth: 3,
            threads: 2,
        },
        repeats: 3,
        missing: vec![],
        scene_files: vec![],
        records,
        ratios: r,
        image_diffs: vec![ImageDiff {
            scene: "balls".into(),
            a: "sahara-kd".into(),
            b: "embree".into(),
            mean_abs_diff: 0.8,
            frac_pixels_over_10: 0.001,
            max_diff: 200,
        }],
        notes: vec!["a note".into()],
    };
    let machine = Machine {
        threads: 2,
        cores: 2,
        cpu: "AMD EPYC".into(),
        date: "2026-12-14 18:00 UTC".into(),
        load_before: [1.0, 1.0, 1.0],
        load_after: [2.0, 2.0, 2.0],
        git_commit: "abc1234".into(),
        debug_build: false,
    };
    let md = report.markdown(&machine, Some("assets/docs/peers-render.png"));
    assert!(
        md.contains("| balls | sahara BSP | – | 0.250 | 1.50 | 1.75 |"),
        "{md}"
    );
    assert!(
        md.contains("| | Embree | 0.300 | 0.125 | 1.00 | 1.12 | 2.12 | 200 | 5.62 M |"),
        "{md}"
    );
    assert!(
        md.contains("| balls | sahara kd / POV-Ray | 0.60x | 0.25x | 0.37x | 0.50x |"),
        "{md}"
    );
    assert!(
        md.contains("| | sahara kd / Embree | 12.0x | 1.25x | 2.44x | 2.00x |"),
        "{md}"
    );
    assert!(
        md.contains("| balls | sahara kd vs Embree | 0.800 | 0.100 % | 200 |"),
        "{md}"
    );
    assert!(md.contains("![render times against the peers](assets/docs/peers-render.png)"));
    assert!(md.contains("2 cores (AMD EPYC), commit abc1234"), "{md}");
    // The JSON reads back to the same Markdown.
    let back: PeerReport = serde_json::from_str(&serde_json::to_string(&report).unwrap()).unwrap();
    assert_eq!(
        back.markdown(&machine, None),
        report.markdown(&machine, None)
    );
}
