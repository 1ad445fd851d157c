//! `cargo xtask tradeoff`'s command line and the image sizes of its full and quick runs. A leaf
//! of the trade-off sweep.

use std::path::PathBuf;

/// Image edge of a full run and of `--quick`.
pub(crate) const FULL_SIZE: u32 = 256;
pub(crate) const QUICK_SIZE: u32 = 64;
/// `--quick`'s size factors (as `cargo xtask bench --quick`).
pub(crate) const QUICK_TREE: u32 = 8;
pub(crate) const QUICK_BALLS: u32 = 4;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Small scenes (ships, tree(8), balls(4)) at 64x64 and small extreme scenes: for CI;
    /// writes target/bench/tradeoff-quick.{md,json,png}.
    #[arg(long)]
    pub(crate) quick: bool,
    /// Image edge in pixels [default: 256, 64 with --quick].
    #[arg(long, value_parser = clap::value_parser!(u32).range(8..=4096))]
    pub(crate) size: Option<u32>,
    /// Timed renders per setting (median) [default: 3, 1 with --quick].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub(crate) repeats: Option<u32>,
    /// `none` on tree and balls traces every N-th row [default: 64, 16 with --quick].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub(crate) none_every: Option<u32>,
    /// Worker threads [default: one per core].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub(crate) threads: Option<u32>,
    /// Output directory [default: target/bench in the workspace root].
    #[arg(long, value_name = "DIR")]
    pub(crate) out: Option<PathBuf>,
    /// A TrueType font for the plot [default: the first .ttf under /usr/share/fonts,
    /// DejaVuSans preferred].
    #[arg(long, value_name = "FILE.ttf")]
    pub(crate) font: Option<PathBuf>,
}
