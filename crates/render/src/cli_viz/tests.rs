//! Unit tests of the heatmap and display-server options' checks.

use super::*;
use crate::heatmap::Scale;
use clap::Parser;

#[derive(Debug, clap::Parser)]
struct Cmd {
    #[command(flatten)]
    viz: VizArgs,
}

fn parse(args: &[&str]) -> Result<VizArgs, String> {
    Cmd::try_parse_from(std::iter::once("render").chain(args.iter().copied()))
        .map(|c| c.viz)
        .map_err(|e| e.to_string())
}

#[test]
fn heatmaps_repeat_and_name_their_counts_once() {
    let v = parse(&[
        "--heatmap",
        "tests:40=t.png",
        "--heatmap",
        "steps=s.png",
        "--heatmap",
        "tests=t2.png",
    ])
    .unwrap();
    assert_eq!(v.heatmap.len(), 3);
    assert_eq!(v.heatmap[0].scale, Scale::Fixed(40.0));
    assert_eq!(v.counts_needed(), [CountKind::Steps, CountKind::Tests]);
    assert!(v.display_server.is_none());
}

#[test]
fn bad_values_are_errors_that_say_why() {
    for (args, says) in [
        (&["--heatmap", "nodes=a.png"][..], "unknown count 'nodes'"),
        (
            &["--heatmap", "steps:-1=a.png"],
            "not a positive finite number",
        ),
        (&["--heatmap", "steps"], "expected KIND=FILE.png"),
        (&["--display-server", "localhost"], "no ':PORT'"),
        (&["--display-server", "localhost:99999"], "1..=65535"),
    ] {
        let e = parse(args).unwrap_err();
        assert!(e.contains(says), "{args:?}: {e}");
    }
}

#[test]
fn files_are_checked_before_any_work() {
    let dir = std::env::temp_dir().join(format!("sahara-cli-viz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let a = dir.join("a.png");
    let arg = |s: &str| format!("steps={s}");
    let v = parse(&["--heatmap", &arg(a.to_str().unwrap())]).unwrap();
    let outs = v.check_heatmaps(Path::new("out.png"), None, 1).unwrap();
    assert_eq!(outs.len(), 1);
    // The probe leaves nothing behind.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    let e = v.check_heatmaps(&a, None, 1).unwrap_err();
    assert!(e.contains("the same file as the image"), "{e}");
    let twice = parse(&["--heatmap", &arg("x.png"), "--heatmap", "tests=x.png"]).unwrap();
    let e = twice
        .check_heatmaps(Path::new("o.png"), None, 1)
        .unwrap_err();
    assert!(e.contains("named twice"), "{e}");
    let missing = dir.join("no/such/folder/h.png");
    let v = parse(&["--heatmap", &arg(missing.to_str().unwrap())]).unwrap();
    let e = v.check_heatmaps(Path::new("o.png"), None, 1).unwrap_err();
    assert!(e.contains("cannot write there"), "{e}");
    let v = parse(&["--heatmap", &arg("h.png")]).unwrap();
    let e = v
        .check_heatmaps(Path::new("o_%d.png"), Some(3), 3)
        .unwrap_err();
    assert!(e.contains("frame-number pattern"), "{e}");
    let v = parse(&["--heatmap", &arg("h_%d.png")]).unwrap();
    let e = v.check_heatmaps(Path::new("o.png"), None, 1).unwrap_err();
    assert!(e.contains("without --frames"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
