//! The `render` binary on a transmitter: refracted rays and their hits in `--stats` and in the
//! summary on stderr, and none in an opaque scene.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A glass sphere (`T` 0.9, index 1.5) in front of a matte plane, 32x32.
const GLASS: &str = "v
from 0 0 6
at 0 0 0
up 0 1 0
angle 30
hither 1
resolution 32 32
b 0.2 0.3 0.5
l 4 5 6
f 0.9 0.9 0.9 0.8 0 0 0 1
p 4
-5 -5 -2
5 -5 -2
5 5 -2
-5 5 -2
f 1 1 1 0 0.1 10 0.9 1.5
s 0 0 0 1
";

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sahara-glass-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Renders `scene` with `extra` arguments and `--stats`: the stats document and stderr.
fn render_stats(d: &Path, scene: &Path, extra: &[&str]) -> (serde_json::Value, String) {
    let stats = d.join("stats.json");
    let o = Command::new(env!("CARGO_BIN_EXE_render"))
        .arg(scene)
        .arg("-o")
        .arg(d.join("out.png"))
        .args(extra)
        .arg("--stats")
        .arg(&stats)
        .output()
        .expect("run render");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(0), "{err}");
    let v = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
    (v, err)
}

/// The count before `kind` on the summary line that starts with `what` ("rays", "hits").
fn summary_count(err: &str, what: &str, kind: &str) -> u64 {
    let line = err
        .lines()
        .find(|l| l.starts_with(&format!("{what} ")))
        .unwrap_or_else(|| panic!("no {what} line: {err}"));
    let before = line
        .split(&format!(" {kind}"))
        .next()
        .filter(|b| b.len() < line.len())
        .unwrap_or_else(|| panic!("no {kind} in {line:?}"));
    let n = before.rsplit([' ', ',']).next().unwrap();
    n.parse()
        .unwrap_or_else(|_| panic!("count {n:?} in {line:?}"))
}

#[test]
fn a_glass_sphere_counts_refracted_rays_and_hits_in_stats_and_summary() {
    let d = scratch("sphere");
    let scene = d.join("glass.nff");
    std::fs::write(&scene, GLASS).unwrap();
    let (v, err) = render_stats(&d, &scene, &[]);
    let rays = v["render"]["rays"]["refraction"].as_u64().unwrap();
    let hits = v["render"]["hits"]["refraction"].as_u64().unwrap();
    assert!(rays > 0, "{v}");
    // Rays into the sphere hit its far side; some rays out of it hit the plane.
    assert!(hits > 0 && hits <= rays, "{v}");
    assert_eq!(summary_count(&err, "rays", "refraction"), rays, "{err}");
    assert_eq!(summary_count(&err, "hits", "refraction"), hits, "{err}");
    let reflection = v["render"]["hits"]["reflection"].as_u64().unwrap();
    assert_eq!(summary_count(&err, "hits", "reflection"), reflection);
}

#[test]
fn an_opaque_scene_casts_no_refracted_rays() {
    let d = scratch("opaque");
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/example.nff");
    let (v, err) = render_stats(&d, &example, &["--width", "40"]);
    assert_eq!(v["render"]["rays"]["refraction"], 0, "{v}");
    assert_eq!(v["render"]["hits"]["refraction"], 0, "{v}");
    assert!(v["render"]["rays"]["reflection"].as_u64().unwrap() > 0);
    assert_eq!(summary_count(&err, "rays", "refraction"), 0, "{err}");
    assert_eq!(summary_count(&err, "hits", "refraction"), 0, "{err}");
}
