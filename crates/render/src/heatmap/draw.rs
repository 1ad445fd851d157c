//! Drawing a heatmap: values in the viridis colour map (through `colorous`) and the colour
//! bar with its ticks and numbers in the bitmap font of [`font`], into RGB8 pixels, and their
//! PNG. Apart from the command line's side (`crate::heatmap`) and free of `crate::` paths:
//! `xtask heatmaps` includes this file by path to draw its figure with the same pixels.

#[path = "font.rs"]
pub mod font;

use anyhow::Context;
use image::codecs::png::PngEncoder;
use image::ImageEncoder;

/// The colour of `t` in [0, 1] (clamped; NaN as 0) on the map.
pub fn map_color(t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let c = colorous::VIRIDIS.eval_continuous(t);
    [c.r, c.g, c.b]
}

/// Background and text colours.
pub const BACKGROUND: [u8; 3] = [255, 255, 255];
pub const INK: [u8; 3] = [24, 24, 24];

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
pub fn label(v: f64, decimals: usize) -> String {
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
pub fn layout(width: u32, height: u32, longest_label: u32) -> Layout {
    let scale = (height / 256).clamp(1, 4);
    let m = 4 * scale;
    let text_h = font::text_height(scale);
    let bar_w = 12 * scale;
    let bar_x = width + 2 * m;
    // Below the title, with room for half the top label above the bar.
    let bar_top = m + text_h + m + text_h / 2;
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
