//! `cargo xtask bench`'s command line and what it resolves to: the scenes, accelerators,
//! image size, repeats and row sampling of a run, and whether it is the quick, the full or a
//! custom run. A leaf of the bench.

use super::spec::{SceneName, SceneSpec};
use anyhow::{ensure, Result};
use sahara::accel::AccelKind;
use sahara::shade;
use std::path::PathBuf;

/// The paper's image edge.
pub(crate) const FULL_SIZE: u32 = 1024;
/// `--quick`'s image edge.
const QUICK_SIZE: u32 = 128;
/// `--quick`'s size factors: tree(8) has 511 branches (22486 triangles), balls(4) 7381
/// spheres.
const QUICK_TREE: u32 = 8;
const QUICK_BALLS: u32 = 4;
/// `none` on tree and balls traces every this many rows (16 rows of 1024; 16 of 128 in quick
/// mode).
const FULL_NONE_EVERY: u32 = 64;
const QUICK_NONE_EVERY: u32 = 8;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Small scenes (tree(8), balls(4), ships) at 128x128: the whole machinery in seconds, for
    /// CI; writes target/bench/table2-quick.{md,json}.
    #[arg(long)]
    pub(crate) quick: bool,
    /// Scenes, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![SceneName::Ships, SceneName::Tree, SceneName::Balls])]
    pub(crate) scenes: Vec<SceneName>,
    /// Accelerators, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![AccelKind::Bsp, AccelKind::Kd, AccelKind::None])]
    pub(crate) accels: Vec<AccelKind>,
    /// Timed runs per scene and accelerator; the median and the min–max are reported.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub(crate) repeats: u32,
    /// Image edge in pixels [default: 1024, 128 with --quick].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub(crate) size: Option<u32>,
    /// `none` on tree and balls traces every N-th row and extrapolates (1: render in full)
    /// [default: 64, 8 with --quick].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub(crate) none_every: Option<u32>,
    /// Worker threads [default: one per core].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub(crate) threads: Option<u32>,
    /// Output directory [default: target/bench in the workspace root].
    #[arg(long, value_name = "DIR")]
    pub(crate) out: Option<PathBuf>,
    /// Measure nothing: print the Markdown of a saved run's JSON and write it beside it (same
    /// name, .md).
    #[arg(long, value_name = "FILE.json", conflicts_with_all = ["quick", "scenes", "accels", "repeats", "size", "none_every", "threads", "out", "peers"])]
    pub(crate) from_json: Option<PathBuf>,
    /// Also run the peer renderers of ../shared/peers (POV-Ray, Embree) and sahara's `render`
    /// binary on the same NFF files, interleaved with the runs: adds the peer table (build,
    /// render, total, peak memory, ratios, image differences) and a bar chart of the render
    /// times. A peer that is not installed is left out with a hint.
    #[arg(long)]
    pub(crate) peers: bool,
    /// Also rewrite README.md's Table 2 block (between `<!-- table2:begin ... -->` and
    /// `<!-- table2:end -->`) and, with peers, its peers block (`<!-- peers:begin ... -->`,
    /// `<!-- peers:end -->`) from this full run or from --from-json's report; the rest of the
    /// file is kept.
    #[arg(long, conflicts_with = "quick")]
    pub(crate) update_readme: bool,
    /// Where nff2pov.py and build_embree.sh are [default: ../shared/peers beside the workspace].
    #[arg(long, value_name = "DIR", requires = "peers")]
    pub(crate) peers_dir: Option<PathBuf>,
    /// The Embree peer [default: $EMBREE_BIN, else /tmp/peers_bin/embree_whitted].
    #[arg(long, value_name = "FILE", requires = "peers")]
    pub(crate) embree_bin: Option<PathBuf>,
    /// sahara's `render` binary for the peer runs [default: `cargo build --release -p render`].
    #[arg(long, value_name = "FILE", requires = "peers")]
    pub(crate) render_bin: Option<PathBuf>,
}

/// Everything a bench run needs; [`Args`] resolved.
#[derive(Clone, Debug)]
pub struct Config {
    pub mode: String,
    pub scenes: Vec<SceneSpec>,
    pub accels: Vec<AccelKind>,
    pub width: u32,
    pub height: u32,
    pub depth: u32,
    pub repeats: u32,
    /// `none` on scenes other than ships traces every this many rows (1: in full).
    pub none_every: u32,
    /// Progress lines on stderr.
    pub verbose: bool,
}

impl Config {
    pub(crate) fn from_args(args: &Args) -> Result<Config> {
        ensure!(!args.scenes.is_empty(), "no scenes given");
        ensure!(!args.accels.is_empty(), "no accelerators given");
        let mut scenes = Vec::new();
        for &name in &args.scenes {
            let mut spec = SceneSpec::paper(name);
            if args.quick {
                spec.size_factor = match name {
                    SceneName::Ships => 0,
                    SceneName::Tree => QUICK_TREE,
                    SceneName::Balls => QUICK_BALLS,
                };
            }
            if !scenes.contains(&spec) {
                scenes.push(spec);
            }
        }
        let mut accels = Vec::new();
        for &a in &args.accels {
            if !accels.contains(&a) {
                accels.push(a);
            }
        }
        let default_size = if args.quick { QUICK_SIZE } else { FULL_SIZE };
        let size = args.size.unwrap_or(default_size);
        let default_every = if args.quick {
            QUICK_NONE_EVERY
        } else {
            FULL_NONE_EVERY
        };
        let all_scenes = args.scenes.len() == 3 && accels.len() == 3;
        let mode = if args.quick && all_scenes && size == QUICK_SIZE && args.none_every.is_none() {
            "quick"
        } else if !args.quick
            && all_scenes
            && size == FULL_SIZE
            && args.none_every.is_none()
            && args.repeats >= 3
        {
            "full"
        } else {
            "custom"
        };
        Ok(Config {
            mode: mode.to_string(),
            scenes,
            accels,
            width: size,
            height: size,
            depth: shade::DEFAULT_MAX_DEPTH,
            repeats: args.repeats,
            none_every: args.none_every.unwrap_or(default_every),
            verbose: true,
        })
    }
}
