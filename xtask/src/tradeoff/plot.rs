//! `tradeoff.png`: render time against RMSE, one series per scene, Pareto fronts marked.
//!
//! plotters draws text with `ab_glyph` from a TrueType font read at run time (no system font
//! library is linked): `--font`, else the first `.ttf` under `/usr/share/fonts` (DejaVuSans
//! preferred).

use super::report::Record;
use anyhow::{anyhow, bail, Context, Result};
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::{Path, PathBuf};

/// The font to draw with: `given`, else a `.ttf` under `/usr/share/fonts`.
pub fn find_font(given: Option<&Path>) -> Result<PathBuf> {
    if let Some(p) = given {
        if !p.is_file() {
            bail!("--font {}: no such file", p.display());
        }
        return Ok(p.to_path_buf());
    }
    let mut found = Vec::new();
    let mut stack = vec![PathBuf::from("/usr/share/fonts")];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x.eq_ignore_ascii_case("ttf")) {
                found.push(p);
            }
        }
    }
    found.sort();
    found
        .iter()
        .find(|p| p.file_name().is_some_and(|n| n == "DejaVuSans.ttf"))
        .or(found.first())
        .cloned()
        .ok_or_else(|| {
            anyhow!(
                "no TrueType font (.ttf) under /usr/share/fonts for the plot's text: install \
                 one (e.g. `apt-get install fonts-dejavu-core`) or pass --font FILE.ttf"
            )
        })
}

const COLOURS: [RGBColor; 3] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
];

/// Draws the records into `path` (PNG, 1000x700).
pub fn draw(records: &[Record], font: &Path, path: &Path) -> Result<()> {
    let bytes = std::fs::read(font).with_context(|| format!("cannot read {}", font.display()))?;
    // plotters keeps registered fonts for the life of the process.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
        .map_err(|_| anyhow!("{} is not a usable TrueType font", font.display()))?;

    let mut scenes: Vec<&str> = Vec::new();
    for r in records {
        if !scenes.contains(&r.scene.as_str()) {
            scenes.push(&r.scene);
        }
    }
    let (t_min, t_max) = records
        .iter()
        .map(|r| r.render_s)
        .fold((f64::INFINITY, 0.0f64), |(a, b), t| (a.min(t), b.max(t)));
    if records.is_empty() || !(t_min > 0.0) {
        bail!("nothing to plot");
    }
    let e_max = records.iter().map(|r| r.rmse).fold(0.0, f64::max).max(1e-6);

    let root = BitMapBackend::new(path, (1000, 700)).into_drawing_area();
    let err = |e: DrawingAreaErrorKind<_>| anyhow!("cannot draw {}: {e:?}", path.display());
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "sahara: render time against error (Pareto fronts joined)",
            ("sans-serif", 24),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(
            ((t_min / 1.5)..(t_max * 1.5)).log_scale(),
            0.0..e_max * 1.08,
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("render time, s (log scale)")
        .y_desc("RMSE against the reference (linear RGB)")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(err)?;
    for (i, scene) in scenes.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let mine: Vec<&Record> = records.iter().filter(|r| r.scene == *scene).collect();
        chart
            .draw_series(
                mine.iter()
                    .map(|r| Circle::new((r.render_s, r.rmse), 4, colour.stroke_width(1))),
            )
            .map_err(err)?;
        let mut front: Vec<(f64, f64)> = mine
            .iter()
            .filter(|r| r.pareto)
            .map(|r| (r.render_s, r.rmse))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(front.clone(), colour.stroke_width(2)))
            .map_err(err)?
            .label(format!("{scene} (filled: Pareto front)"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart
            .draw_series(front.iter().map(|&p| Circle::new(p, 6, colour.filled())))
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}
