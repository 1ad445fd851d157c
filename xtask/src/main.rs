//! Repository automation (the cargo-xtask pattern): `cargo xtask <command>`.
//!
//! Heavy, measured runs live here rather than in the test suite: they report figures, and the
//! tests stay quick.

use clap::{Parser, Subcommand};

mod bench;
mod exr_pixels;
mod heatmaps;
mod precision;
mod scaling;
mod scenes;
mod tradeoff;

#[derive(Parser, Debug)]
#[command(name = "xtask", about = "sahara repository tasks")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Times kd-tree builds on random triangle soups of growing size and fits the exponent.
    KdScaling(scaling::Args),
    /// Generates the paper's test scenes (ships, tree, balls) as NFF files and checks Table 1's
    /// counts; `--check` verifies the files on disk instead.
    Scenes(scenes::Args),
    /// Measures the paper's Table 2 (build, render and total per scene and accelerator) and
    /// writes target/bench/table2.{md,json}; `--quick` runs it small, in seconds; `--peers` adds
    /// POV-Ray and Embree on the same job; `--update-readme` rewrites README.md's Table 2 and
    /// peers blocks.
    Bench(bench::Args),
    /// Sweeps the speed/accuracy knobs and reports time against image error, plus the extremes
    /// report; writes target/bench/tradeoff.{md,json,png}; `--quick` runs it small.
    Tradeoff(tradeoff::Args),
    /// Writes an OpenEXR file's windows, channels and sample bits to standard output as one
    /// canonical stream, for `cmp` and `sha256sum` (the render farm's identity checks).
    ExrPixels(exr_pixels::Args),
    /// Draws the steps and tests heatmaps of ships, tree and balls for bsp and kd side by side
    /// (one scale per scene and count) into assets/docs/heatmaps.png; `--quick` runs it small.
    Heatmaps(heatmaps::Args),
    /// Decides the f32 and f64 images of balls pixel by pixel with a double-double oracle and
    /// says what parts them; writes target/precision/precision.{md,json}; `--quick` runs it small.
    Precision(precision::Args),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::KdScaling(args) => scaling::run(&args),
        Command::Scenes(args) => scenes::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Tradeoff(args) => tradeoff::run(&args),
        Command::ExrPixels(args) => exr_pixels::run(&args),
        Command::Heatmaps(args) => heatmaps::run(&args),
        Command::Precision(args) => precision::run(&args),
    }
}
