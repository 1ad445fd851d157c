//! `cargo xtask tradeoff [--quick]`: accuracy against speed, measured.
//!
//! Sweeps the knobs one at a time from the default render (f32, kd with the default hybrid
//! build, depth 3) on the paper's three scenes (generated in memory by [`sahara::spd`],
//! rendered small): the kd build (exact, binned:8, binned:32), the reflection depth 1..8, the kd
//! depth limit, `C_T`, the BSP depth and leaf limits, the accelerator (none, bsp, kd) and the
//! precision (f64 kd, bsp, and none where it is cheap). For each setting: build time, render time
//! (median of `--repeats`), the tree's SAH cost (at `C_T` 15, `C_I` 20 for every tree, so that
//! trees built with other constants compare), and the image error against a reference: RMSE
//! and max error in linear RGB, the share of pixels whose sRGB values differ by more than
//! 1/255, and mean FLIP.
//!
//! The reference: f64, kd exact, depth 8, 16 spp, checked against f64 brute force
//! at 16 spp (on every `--none-every`-th row for tree and balls, in full for ships).
//!
//! Checked before anything is reported: every setting of equal depth, precision and spp made
//! the same image bit for bit (the tree's shape is a speed knob only), `none` on its rows
//! included.
//!
//! Then the extremes report: every scene of [`sahara::fixtures::extreme`] x precision x
//! accelerator -> max error against the f64 brute-force image, acne, leak and spill pixels; and
//! the scale/offset table: the example scene at every placement of [`sahara::fixtures::scaled`]
//! x precision x accelerator -> max error and pixels differing by more than 1/255 (sRGB) from
//! the f64 image of the unmoved scene.
//!
//! The builds and renders are in `tradeoff/precision.rs`, generic over `shade::Precision`.
//!
//! Output: Markdown on stdout and in `target/bench/tradeoff.md`, the records in
//! `tradeoff.json`, and `tradeoff.png`, render time against RMSE with each scene's Pareto front
//! (`tradeoff-quick.*` with `--quick`).

mod config;
mod measure;
pub(crate) mod metrics;
mod plot;
mod precision;
mod report;
mod sweep;

#[cfg(test)]
mod tests;

pub use config::Args;

use anyhow::{Context, Result};
use measure::measure;
use report::markdown;
use std::path::{Path, PathBuf};

pub fn run(args: &Args) -> Result<()> {
    if cfg!(debug_assertions) {
        eprintln!("warning: a debug build: run `cargo xtask tradeoff` (release) for real figures");
    }
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = args.threads {
        pool = pool.num_threads(n as usize);
    }
    let pool = pool.build().context("cannot start the thread pool")?;
    // Fail early, before minutes of measuring, when no font can be found.
    let font = plot::find_font(args.font.as_deref())?;
    let report = pool.install(|| measure(args))?;
    let md = markdown(&report);
    println!("{md}");
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| workspace_root().join("target").join("bench"));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let stem = if args.quick {
        "tradeoff-quick"
    } else {
        "tradeoff"
    };
    let md_path = dir.join(format!("{stem}.md"));
    std::fs::write(&md_path, &md).with_context(|| format!("cannot write {}", md_path.display()))?;
    let json_path = dir.join(format!("{stem}.json"));
    let json = serde_json::to_string_pretty(&report).context("cannot encode the report")?;
    std::fs::write(&json_path, json + "\n")
        .with_context(|| format!("cannot write {}", json_path.display()))?;
    let png_path = dir.join(format!("{stem}.png"));
    plot::draw(&report.records, &font, &png_path)?;
    println!(
        "wrote {}, {} and {} ({:.1} s in all)",
        md_path.display(),
        json_path.display(),
        png_path.display(),
        report.seconds
    );
    Ok(())
}

fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    match manifest.parent() {
        Some(root) if root.join("Cargo.toml").is_file() => root.to_path_buf(),
        _ => PathBuf::from("."),
    }
}
