//! `--heatmap KIND[:MAX]=FILE.png`: a per-pixel count (traversal steps, intersection tests or
//! rays) in false colour, with a colour bar and its scale beside the image, as acceleration
//! papers show where the work goes (pbrt-v4's `--pixelstats` images, Embree's cost view).
//!
//! The colour map is viridis (van der Walt and Smith, matplotlib 2015, through `colorous`): its
//! lightness rises monotonically and evenly, so a count reads as brightness, in grey print and
//! to colour-blind readers too, which rainbow maps (jet, and turbo less so) do not promise.
//! The scale runs from 0 (the map's dark end) to the image's largest count, or to a fixed
//! `MAX` given with the kind, above which values take the top colour (and the top label gets
//! a `+`). Text is drawn with the built-in bitmap font of [`font`].

#[path = "heatmap/draw.rs"]
mod draw;

pub use draw::*;

use anyhow::Context;
use std::path::PathBuf;
use std::str::FromStr;

/// A per-pixel count a heatmap shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CountKind {
    /// Traversal steps (see docs/aov.md for what a step is).
    Steps,
    /// Ray-primitive intersection tests.
    Tests,
    /// Rays cast: primary, shadow, reflection, refraction.
    Rays,
}

impl CountKind {
    /// All kinds, in the order of the help text.
    pub const ALL: [CountKind; 3] = [CountKind::Steps, CountKind::Tests, CountKind::Rays];

    /// The kind's name on the command line, in the AOV list and on the colour bar.
    pub fn name(self) -> &'static str {
        match self {
            CountKind::Steps => "steps",
            CountKind::Tests => "tests",
            CountKind::Rays => "rays",
        }
    }
}

impl CountKind {
    /// The AOV that records this count.
    pub fn aov(self) -> shade::Aov {
        match self {
            CountKind::Steps => shade::Aov::Steps,
            CountKind::Tests => shade::Aov::Tests,
            CountKind::Rays => shade::Aov::Rays,
        }
    }

    /// This count's buffer in `aovs`, when recorded.
    pub fn values(self, aovs: &shade::Aovs) -> Option<&[u32]> {
        match self {
            CountKind::Steps => aovs.steps.as_deref(),
            CountKind::Tests => aovs.tests.as_deref(),
            CountKind::Rays => aovs.rays.as_deref(),
        }
    }
}

/// Moves the count buffers of `aovs` that `keep` does not hold into an [`shade::Aovs`] of
/// their own: the counts recorded for heatmaps alone stay out of the image file.
pub fn split_off(aovs: &mut shade::Aovs, keep: shade::AovSet) -> shade::Aovs {
    let mut extra = shade::Aovs::new(shade::AovSet::EMPTY, aovs.width(), aovs.height());
    for k in CountKind::ALL {
        if keep.contains(k.aov()) {
            continue;
        }
        match k {
            CountKind::Steps => extra.steps = aovs.steps.take(),
            CountKind::Tests => extra.tests = aovs.tests.take(),
            CountKind::Rays => extra.rays = aovs.rays.take(),
        }
    }
    extra
}

/// Writes the heatmap of `arg`'s count, found in either of `aovs` (over the same window), as
/// PNG into `out`; returns the scale's top.
pub fn write(
    arg: &HeatmapArg,
    aovs: [&shade::Aovs; 2],
    out: impl std::io::Write,
) -> anyhow::Result<f64> {
    let (a, counts) = aovs
        .into_iter()
        .find_map(|a| arg.kind.values(a).map(|c| (a, c)))
        .with_context(|| format!("the {} count was not recorded", arg.kind.name()))?;
    let values: Vec<f64> = counts.iter().map(|&c| f64::from(c)).collect();
    let top = scale_top(values.iter().copied(), arg.scale);
    let fixed = matches!(arg.scale, Scale::Fixed(_));
    draw(&values, a.width(), a.height(), top, fixed, arg.kind.name()).write_png(out)?;
    Ok(top)
}

impl FromStr for CountKind {
    type Err = String;

    fn from_str(s: &str) -> Result<CountKind, String> {
        CountKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown count '{s}' (expected one of steps, tests, rays)"))
    }
}

/// The scale's top: the image's largest count, or a fixed value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    Auto,
    /// Positive and finite; counts above it take the top colour.
    Fixed(f64),
}

/// One `--heatmap` argument.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatmapArg {
    pub kind: CountKind,
    pub scale: Scale,
    pub path: PathBuf,
}

/// Parses `KIND=FILE.png` or `KIND:MAX=FILE.png`.
pub fn parse_heatmap(s: &str) -> Result<HeatmapArg, String> {
    let Some((spec, file)) = s.split_once('=') else {
        return Err(format!(
            "'{s}': expected KIND=FILE.png or KIND:MAX=FILE.png (KIND steps, tests or rays)"
        ));
    };
    if file.is_empty() {
        return Err(format!("'{s}': no file after '=' (expected KIND=FILE.png)"));
    }
    let path = PathBuf::from(file);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if ext.as_deref() != Some("png") {
        return Err(format!(
            "'{s}': a heatmap is written as PNG: the file must end in .png"
        ));
    }
    let (kind, scale) = match spec.split_once(':') {
        None => (spec.parse::<CountKind>()?, Scale::Auto),
        Some((kind, max)) => {
            let kind = kind.parse::<CountKind>()?;
            let m = max
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|m| m.is_finite() && *m > 0.0)
                .ok_or_else(|| {
                    format!("'{s}': the scale's MAX '{max}' is not a positive finite number")
                })?;
            (kind, Scale::Fixed(m))
        }
    };
    Ok(HeatmapArg { kind, scale, path })
}

/// The scale's top for `values`: the fixed value, else their largest (1 when all are 0, so
/// that 0 maps to the bottom colour).
pub fn scale_top(values: impl IntoIterator<Item = f64>, scale: Scale) -> f64 {
    match scale {
        Scale::Fixed(m) => m,
        Scale::Auto => {
            let m = values
                .into_iter()
                .filter(|v| v.is_finite())
                .fold(0.0f64, f64::max);
            if m > 0.0 {
                m
            } else {
                1.0
            }
        }
    }
}
#[cfg(test)]
#[path = "heatmap/tests.rs"]
mod tests;
