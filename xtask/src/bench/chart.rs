//! The bar chart of `cargo xtask bench --peers`: render time per scene of sahara BSP, sahara kd,
//! POV-Ray and Embree, one panel (own linear axis) per scene, as a PNG.
//!
//! plotters draws into an RGB buffer (bitmap backend, no system font libraries); text goes
//! through its `ab_glyph` feature with a TrueType font read at run time: `$SAHARA_CHART_FONT`, else
//! the first sans-serif font found under `/usr/share/fonts` (DejaVu Sans, Liberation Sans, Noto
//! Sans, then any `.ttf`). The PNG is encoded with `image`.

use super::figures::short_secs;
use super::peers::table::{PeerReport, Renderer, RENDERERS};
use anyhow::{bail, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const WIDTH: u32 = 1350;
const HEIGHT: u32 = 480;

/// The bar colours, in [`RENDERERS`] order.
fn colour(r: Renderer) -> RGBColor {
    match r {
        Renderer::SaharaBsp => RGBColor(0x9e, 0xc5, 0xe8),
        Renderer::SaharaKd => RGBColor(0x1f, 0x5f, 0xa8),
        Renderer::PovRay => RGBColor(0xe0, 0x8a, 0x2e),
        Renderer::Embree => RGBColor(0x3a, 0x9a, 0x4a),
    }
}

/// All `.ttf` files below `dir`.
fn fonts_below(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            fonts_below(&p, out);
        } else if p.extension().is_some_and(|x| x.eq_ignore_ascii_case("ttf")) {
            out.push(p);
        }
    }
}

/// The font to draw with (see the module documentation).
pub fn find_font() -> Result<PathBuf> {
    if let Some(p) = std::env::var_os("SAHARA_CHART_FONT") {
        let p = PathBuf::from(p);
        if !p.is_file() {
            bail!("SAHARA_CHART_FONT={} is not a file", p.display());
        }
        return Ok(p);
    }
    let mut all = Vec::new();
    fonts_below(Path::new("/usr/share/fonts"), &mut all);
    all.sort();
    let name = |p: &PathBuf| {
        p.file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default()
    };
    for want in [
        "DejaVuSans.ttf",
        "LiberationSans-Regular.ttf",
        "NotoSans-Regular.ttf",
    ] {
        if let Some(p) = all.iter().find(|p| name(p) == want) {
            return Ok(p.clone());
        }
    }
    all.into_iter().find(|p| name(p).contains("Sans")).context(
        "no TrueType sans-serif font under /usr/share/fonts for the chart's text: install one \
             (apt-get install -y fonts-dejavu-core) or set SAHARA_CHART_FONT=/path/to/font.ttf",
    )
}

/// Registers the font as plotters' "sans-serif" (once per process).
fn register_font() -> Result<()> {
    static DONE: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        let path = find_font().map_err(|e| e.to_string())?;
        let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        // plotters keeps fonts for the life of the process.
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| format!("{} is not a font ab_glyph reads", path.display()))
    })
    .clone()
    .map_err(anyhow::Error::msg)
}

/// Render seconds per scene: (scene, [(renderer, seconds)]).
pub fn render_times(report: &PeerReport) -> Vec<(String, Vec<(Renderer, f64)>)> {
    let mut out: Vec<(String, Vec<(Renderer, f64)>)> = Vec::new();
    for r in &report.records {
        let Some(renderer) = Renderer::from_key(&r.renderer) else {
            continue;
        };
        match out.iter_mut().find(|(s, _)| *s == r.scene) {
            Some((_, v)) => v.push((renderer, r.render_s.median)),
            None => out.push((r.scene.clone(), vec![(renderer, r.render_s.median)])),
        }
    }
    for (_, v) in &mut out {
        v.sort_by_key(|(r, _)| RENDERERS.iter().position(|x| x == r));
    }
    out
}

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> anyhow::Error {
    anyhow::anyhow!("drawing the chart: {e}")
}

fn panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    scene: &str,
    bars: &[(Renderer, f64)],
) -> Result<()> {
    let top = bars.iter().map(|b| b.1).fold(0.0, f64::max).max(1e-6) * 1.18;
    let n = bars.len();
    // Bar i is centred on x = i.
    let mut chart = ChartBuilder::on(area)
        .caption(scene, ("sans-serif", 24))
        .margin(12)
        .x_label_area_size(30)
        .y_label_area_size(58)
        .build_cartesian_2d(-0.5..n as f64 - 0.5, 0.0..top)
        .map_err(draw_err)?;
    let labels: Vec<&str> = bars.iter().map(|b| b.0.label()).collect();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .light_line_style(WHITE)
        .x_labels(n)
        .y_desc("render s")
        .x_label_formatter(&|x| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                labels.get(i as usize).unwrap_or(&"").to_string()
            } else {
                String::new()
            }
        })
        .x_label_style(("sans-serif", 15))
        .y_label_style(("sans-serif", 13))
        .draw()
        .map_err(draw_err)?;
    chart
        .draw_series(bars.iter().enumerate().map(|(i, &(r, v))| {
            let x = i as f64;
            Rectangle::new([(x - 0.36, 0.0), (x + 0.36, v)], colour(r).filled())
        }))
        .map_err(draw_err)?;
    let style = ("sans-serif", 15)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Bottom));
    chart
        .draw_series(bars.iter().enumerate().map(|(i, &(_, v))| {
            Text::new(
                format!("{} s", short_secs(v)),
                (i as f64, v + top * 0.01),
                style.clone(),
            )
        }))
        .map_err(draw_err)?;
    Ok(())
}

/// Draws the chart of `report` into `path` (PNG).
pub fn draw(report: &PeerReport, path: &Path) -> Result<()> {
    register_font()?;
    let scenes = render_times(report);
    if scenes.is_empty() {
        bail!("no render times to draw");
    }
    let mut buf = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let j = &report.job;
        let title = format!(
            "Render time, {}x{}, depth {}, {} threads (median of {}; lower is better)",
            j.width, j.height, j.depth, j.threads, report.repeats
        );
        let body = root.titled(&title, ("sans-serif", 22)).map_err(draw_err)?;
        let panels = body.split_evenly((1, scenes.len()));
        for ((scene, bars), area) in scenes.iter().zip(&panels) {
            panel(area, scene, bars)?;
        }
        root.present().map_err(draw_err)?;
    }
    let img = image::RgbImage::from_raw(WIDTH, HEIGHT, buf).context("the chart buffer")?;
    img.save(path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
