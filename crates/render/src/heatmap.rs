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

pub mod font;

use anyhow::Context;
use image::codecs::png::PngEncoder;
use image::ImageEncoder;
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

/// Writes the heatmap of `arg`'s count in `aovs` (which must hold it) as PNG into `out`;
/// returns the scale's top.
pub fn write(
    arg: &HeatmapArg,
    aovs: &shade::Aovs,
    out: impl std::io::Write,
) -> anyhow::Result<f64> {
    let counts = arg
        .kind
        .values(aovs)
        .with_context(|| format!("the {} count was not recorded", arg.kind.name()))?;
    let values: Vec<f64> = counts.iter().map(|&c| f64::from(c)).collect();
    let top = scale_top(values.iter().copied(), arg.scale);
    let fixed = matches!(arg.scale, Scale::Fixed(_));
    draw(
        &values,
        aovs.width(),
        aovs.height(),
        top,
        fixed,
        arg.kind.name(),
    )
    .write_png(out)?;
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

/// The colour of `t` in [0, 1] (clamped; NaN as 0) on the map.
pub fn map_color(t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let c = colorous::VIRIDIS.eval_continuous(t);
    [c.r, c.g, c.b]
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

/// Background and text colours.
const BACKGROUND: [u8; 3] = [255, 255, 255];
const INK: [u8; 3] = [24, 24, 24];

/// Where the parts of a heatmap lie on its canvas.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    pub canvas: (u32, u32),
    /// Font scale (font pixels to image pixels).
    pub scale: u32,
    /// The bar's left column and width; its top row and one past its bottom row.
    pub bar_x: u32,
    pub bar_w: u32,
    pub bar_top: u32,
    pub bar_bottom: u32,
}

/// Tick values from 0 to `top`: steps of 1, 2 or 5 times a power of ten, at most about six of
/// them, never finer than 1 for a top of 1 or more (counts are whole numbers), and `top`
/// itself; and the decimals their labels need.
pub fn ticks(top: f64) -> (Vec<f64>, usize) {
    let raw = top / 6.0;
    let p = 10f64.powf(raw.log10().floor());
    let mut step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p);
    if top >= 1.0 {
        step = step.max(1.0);
    }
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let mut v = Vec::new();
    let mut k = 0.0;
    // Regular ticks up to the top, leaving room (3/4 of a step) below the top's label.
    while k * step <= top - 0.75 * step {
        v.push(k * step);
        k += 1.0;
    }
    v.push(top);
    (v, decimals)
}

/// A tick's label.
fn label(v: f64, decimals: usize) -> String {
    if decimals == 0 && v.fract() == 0.0 {
        format!("{v:.0}")
    } else {
        // The top may carry more digits than the regular ticks: up to 3 more, trailing zeros
        // dropped.
        let s = format!("{v:.*}", decimals.max(if v.fract() == 0.0 { 0 } else { 3 }));
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

/// The canvas layout for a `width` x `height` image and the labels it needs.
fn layout(width: u32, height: u32, longest_label: u32) -> Layout {
    let scale = (height / 256).clamp(1, 4);
    let m = 4 * scale;
    let text_h = font::text_height(scale);
    let bar_w = 12 * scale;
    let bar_x = width + 2 * m;
    let bar_top = m + text_h + m;
    // Room for at least a bar of 12 text lines: labels 3/4 of a tick step apart stay clear.
    let min_h = bar_top + 12 * text_h + text_h / 2 + m;
    let canvas_h = height.max(min_h);
    let bar_bottom = canvas_h - m - text_h / 2;
    let canvas_w = bar_x + bar_w + 5 * scale + longest_label + m;
    Layout {
        canvas: (canvas_w, canvas_h),
        scale,
        bar_x,
        bar_w,
        bar_top,
        bar_bottom,
    }
}

/// A heatmap drawn into RGB8 pixels: the image and its layout.
#[derive(Clone, Debug)]
pub struct Heatmap {
    pub layout: Layout,
    /// Row-major RGB8 of `layout.canvas`.
    pub rgb: Vec<u8>,
}

/// Draws `values` (row-major, `width` x `height`) in false colour at the canvas's top left,
/// and the colour bar of 0..`top` with ticks and numbers to its right, headed by `title`.
/// `fixed`: the scale was given, and a `+` marks its top when a value lies above it.
pub fn draw(
    values: &[f64],
    width: u32,
    height: u32,
    top: f64,
    fixed: bool,
    title: &str,
) -> Heatmap {
    assert_eq!(
        values.len(),
        width as usize * height as usize,
        "values are not the image"
    );
    let (tick_values, decimals) = ticks(top);
    let clamped = fixed && values.iter().any(|&v| v > top);
    let mut labels: Vec<String> = tick_values.iter().map(|&v| label(v, decimals)).collect();
    if clamped {
        if let Some(l) = labels.last_mut() {
            l.push('+');
        }
    }
    let scale = (height / 256).clamp(1, 4);
    let longest = labels
        .iter()
        .map(|l| font::text_width(l, scale))
        .max()
        .unwrap_or(0)
        .max(font::text_width(title, scale).saturating_sub(12 * scale));
    let lay = layout(width, height, longest);
    let (cw, ch) = lay.canvas;
    let mut rgb = BACKGROUND.repeat(cw as usize * ch as usize);
    for y in 0..height {
        for x in 0..width {
            let v = values[(y * width + x) as usize];
            let at = (y as usize * cw as usize + x as usize) * 3;
            rgb[at..at + 3].copy_from_slice(&map_color(v / top));
        }
    }
    // The bar: its top row the map's top, its bottom row 0.
    let span = (lay.bar_bottom - lay.bar_top - 1).max(1);
    for y in lay.bar_top..lay.bar_bottom {
        let c = map_color(f64::from(lay.bar_bottom - 1 - y) / f64::from(span));
        for x in lay.bar_x..lay.bar_x + lay.bar_w {
            let at = (y as usize * cw as usize + x as usize) * 3;
            rgb[at..at + 3].copy_from_slice(&c);
        }
    }
    let s = lay.scale;
    let text_h = font::text_height(s);
    for (v, l) in tick_values.iter().zip(&labels) {
        let y = lay.bar_bottom - 1 - ((v / top) * f64::from(span)).round() as u32;
        for x in lay.bar_x + lay.bar_w..lay.bar_x + lay.bar_w + 3 * s {
            for dy in 0..s {
                let yy = (y + dy).min(ch - 1);
                let at = (yy as usize * cw as usize + x as usize) * 3;
                rgb[at..at + 3].copy_from_slice(&INK);
            }
        }
        let tx = lay.bar_x + lay.bar_w + 5 * s;
        let ty = i64::from(y) - i64::from(text_h / 2);
        font::draw_text(&mut rgb, cw, ch, i64::from(tx), ty, l, s, INK);
    }
    font::draw_text(
        &mut rgb,
        cw,
        ch,
        i64::from(lay.bar_x),
        i64::from(4 * s),
        title,
        s,
        INK,
    );
    Heatmap { layout: lay, rgb }
}

impl Heatmap {
    /// Encodes the heatmap as an 8-bit RGB PNG.
    pub fn write_png(&self, out: impl std::io::Write) -> anyhow::Result<()> {
        let (w, h) = self.layout.canvas;
        PngEncoder::new(out)
            .write_image(&self.rgb, w, h, image::ExtendedColorType::Rgb8)
            .context("cannot encode the heatmap as PNG")
    }

    /// The RGB of the canvas pixel (`x`, `y`).
    #[cfg(test)]
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let at = (y as usize * self.layout.canvas.0 as usize + x as usize) * 3;
        [self.rgb[at], self.rgb[at + 1], self.rgb[at + 2]]
    }
}

#[cfg(test)]
#[path = "heatmap/tests.rs"]
mod tests;
