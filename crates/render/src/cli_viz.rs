//! The command line's options for seeing the work: `--heatmap` (false-colour PNGs of the
//! per-pixel counts, [`crate::heatmap`]) and `--display-server` (live preview in tev,
//! [`crate::tev`]), and their checks before any work.

use crate::atomic::AtomicFile;
use crate::frames::Pattern;
use crate::heatmap::{parse_heatmap, CountKind, HeatmapArg};
use crate::tev::parse_address;
use std::path::Path;

/// `--heatmap` and `--display-server`, flattened into [`crate::cli::Args`].
#[derive(Clone, Debug, clap::Args)]
pub struct VizArgs {
    /// Also write a false-colour PNG of a per-pixel count with a colour bar: KIND is steps
    /// (traversal steps), tests (intersection tests) or rays (rays cast), counted on the
    /// render's own path (docs/aov.md); the scale runs from 0 to the image's largest count,
    /// or to MAX with KIND:MAX (counts above it take the top colour). Repeatable; with
    /// --frames the file name holds a frame-number pattern. See docs/heatmaps.md.
    #[arg(long, value_name = "KIND[:MAX]=FILE.png", value_parser = parse_heatmap)]
    pub heatmap: Vec<HeatmapArg>,
    /// Stream the image to the tev viewer listening at HOST:PORT (tev's default is
    /// 127.0.0.1:14158) while it renders: R, G, B and the --aov channels, tile by tile. If tev
    /// cannot be reached or the connection drops: one warning, and the render goes on.
    #[arg(long, value_name = "HOST:PORT", value_parser = parse_address)]
    pub display_server: Option<String>,
}

/// A `--heatmap` with its file name's frame pattern.
#[derive(Clone, Debug)]
pub struct HeatmapOut {
    pub arg: HeatmapArg,
    pub name: Pattern,
}

impl VizArgs {
    /// The counts the heatmaps need, each once, in the order of [`CountKind::ALL`].
    pub fn counts_needed(&self) -> Vec<CountKind> {
        CountKind::ALL
            .into_iter()
            .filter(|k| self.heatmap.iter().any(|h| h.kind == *k))
            .collect()
    }

    /// Checks the heatmaps' files before any work: frame patterns as `--frames` needs them
    /// (`frames`: its value; `rendered`: how many frames this process writes), no file named
    /// twice or the same as the image (`output`), and each folder writable (a temporary file
    /// is created there and removed).
    pub fn check_heatmaps(
        &self,
        output: &Path,
        frames: Option<u32>,
        rendered: usize,
    ) -> Result<Vec<HeatmapOut>, String> {
        let mut outs: Vec<HeatmapOut> = Vec::new();
        for h in &self.heatmap {
            let shown = h.path.display();
            let name = Pattern::parse(&h.path)?;
            if frames.is_none() && name.has_pattern() {
                return Err(format!(
                    "--heatmap {shown}: a frame-number pattern without --frames"
                ));
            }
            if rendered > 1 && !name.has_pattern() {
                return Err(format!(
                    "--heatmap {shown}: {rendered} frames need a frame-number pattern in the \
                     heatmap's name too, e.g. steps_%04d.png"
                ));
            }
            if h.path == output {
                return Err(format!(
                    "--heatmap {shown}: the same file as the image (-o)"
                ));
            }
            if outs.iter().any(|o| o.arg.path == h.path) {
                return Err(format!("--heatmap {shown}: the file is named twice"));
            }
            let probe = name.path(frames.map(|_| 0));
            AtomicFile::create(&probe)
                .map_err(|e| format!("--heatmap {}: cannot write there ({e})", probe.display()))?;
            outs.push(HeatmapOut {
                arg: h.clone(),
                name,
            });
        }
        Ok(outs)
    }
}

#[cfg(test)]
#[path = "cli_viz/tests.rs"]
mod tests;
