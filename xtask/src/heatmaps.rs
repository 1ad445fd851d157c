//! `cargo xtask heatmaps [--quick]`: the figure of where the work goes, in the style of the
//! acceleration papers' cost images: traversal steps and intersection tests per pixel of
//! ships, tree and balls, the BSP beside the kd-tree, one colour scale per scene and count so
//! the two trees compare.
//!
//! Each scene (`assets/generated/*.nff`, written first when missing, as `cargo xtask scenes`
//! does) is rendered by the release `render` binary with `--accel bsp` and `--accel kd` and
//! `--aov steps,tests` to EXR: the counts of the path that renders the image (docs/aov.md
//! defines a step and a test). The scale of each (scene, count) runs from 0 to the larger of
//! the two trees' largest counts; the panels are drawn with `render`'s own heatmap code
//! (`crates/render/src/heatmap/draw.rs`, included by path) and joined into one PNG:
//! `assets/docs/heatmaps.png` (256 pixels a panel), or `target/heatmaps/heatmaps.png` with
//! `--quick` (64 pixels, for CI). The per-pixel means and maxima are printed as a table.

#[path = "../../crates/render/src/heatmap/draw.rs"]
#[allow(dead_code)]
mod draw;

use anyhow::{bail, ensure, Context, Result};
use draw::font;
use sahara::scene::nff;
use sahara::spd::PAPER_SCENES;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Small panels (64 pixels) written under target/heatmaps, for CI.
    #[arg(long)]
    quick: bool,
    /// Panel width in pixels [default: 256, or 64 with --quick].
    #[arg(long, value_parser = clap::value_parser!(u32).range(16..=1024))]
    width: Option<u32>,
    /// The figure's file [default: assets/docs/heatmaps.png, or target/heatmaps/heatmaps.png
    /// with --quick].
    #[arg(long, value_name = "FILE.png")]
    out: Option<PathBuf>,
}

/// The trees compared, in column order.
const ACCELS: [&str; 2] = ["bsp", "kd"];
/// The counts shown, in column order (their EXR channel names).
const COUNTS: [&str; 2] = ["steps", "tests"];

fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    match manifest.parent() {
        Some(root) if root.join("Cargo.toml").is_file() => root.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Builds the release `render` binary and returns its path.
fn build_render(root: &Path) -> Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "build",
            "--release",
            "-p",
            "render",
            "--message-format=json-render-diagnostics",
        ])
        .current_dir(root)
        .stderr(Stdio::inherit())
        .output()
        .context("cannot run cargo to build the render binary")?;
    ensure!(
        out.status.success(),
        "cargo build --release -p render failed"
    );
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Ok(v) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        if v["reason"] == "compiler-artifact" && v["target"]["name"] == "render" {
            if let Some(exe) = v["executable"].as_str() {
                return Ok(PathBuf::from(exe));
            }
        }
    }
    bail!("cargo built no render executable")
}

/// The scene files, generated into `dir` when missing (what `cargo xtask scenes` writes).
fn scene_files(dir: &Path) -> Result<Vec<(&'static str, PathBuf)>> {
    let mut files = Vec::new();
    for p in &PAPER_SCENES {
        let path = dir.join(p.file_name());
        if !path.is_file() {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
            println!("generating {}", path.display());
            let temp = dir.join(format!("{}.tmp", p.file_name()));
            let file = std::fs::File::create(&temp)
                .with_context(|| format!("cannot create {}", temp.display()))?;
            let mut w = BufWriter::with_capacity(1 << 20, file);
            nff::write_to(&p.generate(), &mut w)
                .and_then(|()| w.flush())
                .with_context(|| format!("cannot write {}", temp.display()))?;
            drop(w);
            std::fs::rename(&temp, &path)
                .with_context(|| format!("cannot move {} to {}", temp.display(), path.display()))?;
        }
        files.push((p.name, path));
    }
    Ok(files)
}

/// One render's counts: per count of [`COUNTS`], the row-major values.
struct Counts {
    width: u32,
    height: u32,
    values: Vec<Vec<u32>>,
}

/// Reads the `COUNTS` channels of the EXR at `path` (unsigned integers).
fn read_counts(path: &Path) -> Result<Counts> {
    use exr::prelude::{read_all_flat_layers_from_file, FlatSamples};
    let img = read_all_flat_layers_from_file(path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let layer = img
        .layer_data
        .first()
        .with_context(|| format!("{}: no layer", path.display()))?;
    let mut values = Vec::new();
    for name in COUNTS {
        let ch = layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .with_context(|| format!("{}: no {name} channel", path.display()))?;
        match &ch.sample_data {
            FlatSamples::U32(v) => values.push(v.clone()),
            _ => bail!("{}: the {name} channel is not UINT", path.display()),
        }
    }
    Ok(Counts {
        width: layer.size.0 as u32,
        height: layer.size.1 as u32,
        values,
    })
}

/// The figure's RGB canvas.
struct Canvas {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Canvas {
    fn new(width: u32, height: u32) -> Canvas {
        Canvas {
            width,
            height,
            rgb: draw::BACKGROUND.repeat(width as usize * height as usize),
        }
    }

    /// Copies the `w` x `h` top-left part of `h`eatmap `src` to (`x`, `y`).
    fn blit(&mut self, src: &draw::Heatmap, w: u32, h: u32, x: u32, y: u32) {
        let sw = src.layout.canvas.0 as usize;
        for row in 0..h as usize {
            let s = row * sw * 3;
            let d = ((y as usize + row) * self.width as usize + x as usize) * 3;
            self.rgb[d..d + w as usize * 3].copy_from_slice(&src.rgb[s..s + w as usize * 3]);
        }
    }

    fn text(&mut self, x: u32, y: u32, s: &str, scale: u32) {
        font::draw_text(
            &mut self.rgb,
            self.width,
            self.height,
            i64::from(x),
            i64::from(y),
            s,
            scale,
            draw::INK,
        );
    }
}

pub fn run(args: &Args) -> Result<()> {
    let root = workspace_root();
    let width = args.width.unwrap_or(if args.quick { 64 } else { 256 });
    let out = args.out.clone().unwrap_or_else(|| {
        if args.quick {
            root.join("target/heatmaps/heatmaps.png")
        } else {
            root.join("assets/docs/heatmaps.png")
        }
    });
    let work = root.join("target/heatmaps");
    std::fs::create_dir_all(&work).with_context(|| format!("cannot create {}", work.display()))?;
    let scenes = scene_files(&root.join("assets/generated"))?;
    let render = build_render(&root)?;

    // counts[scene][accel]
    let mut counts: Vec<Vec<Counts>> = Vec::new();
    println!(
        "{:<6} {:<4} {:>11} {:>10} {:>11} {:>10}",
        "scene", "tree", "steps mean", "steps max", "tests mean", "tests max"
    );
    for (name, path) in &scenes {
        let mut row = Vec::new();
        for accel in ACCELS {
            let exr = work.join(format!("{name}-{accel}-{width}.exr"));
            let status = Command::new(&render)
                .arg(path)
                .args([
                    "--accel",
                    accel,
                    "--aov",
                    "steps,tests",
                    "--quiet",
                    "--width",
                ])
                .arg(width.to_string())
                .arg("-o")
                .arg(&exr)
                .status()
                .with_context(|| format!("cannot run {}", render.display()))?;
            ensure!(status.success(), "render {name} --accel {accel} failed");
            let c = read_counts(&exr)?;
            let n = c.values[0].len().max(1) as f64;
            let mean = |v: &[u32]| v.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
            let max = |v: &[u32]| v.iter().copied().max().unwrap_or(0);
            println!(
                "{name:<6} {accel:<4} {:>11.2} {:>10} {:>11.2} {:>10}",
                mean(&c.values[0]),
                max(&c.values[0]),
                mean(&c.values[1]),
                max(&c.values[1])
            );
            row.push(c);
        }
        counts.push(row);
    }

    // Panels: per scene and count, the bsp image alone, then the kd image with the bar of
    // the scale both share.
    let text_scale = if width >= 192 { 2 } else { 1 };
    let th = font::text_height(text_scale);
    let pad = 4 * text_scale;
    let label_w = scenes
        .iter()
        .map(|(n, _)| font::text_width(n, text_scale))
        .max()
        .unwrap_or(0)
        + 2 * pad;
    let mut panels = Vec::new();
    for (s, row) in counts.iter().enumerate() {
        let mut per_count = Vec::new();
        for (k, count) in COUNTS.iter().enumerate() {
            let top = row
                .iter()
                .flat_map(|c| c.values[k].iter().copied())
                .max()
                .unwrap_or(0)
                .max(1);
            let maps: Vec<draw::Heatmap> = row
                .iter()
                .map(|c| {
                    let v: Vec<f64> = c.values[k].iter().map(|&x| f64::from(x)).collect();
                    draw::draw(&v, c.width, c.height, f64::from(top), false, count)
                })
                .collect();
            ensure!(
                row.iter()
                    .all(|c| (c.width, c.height) == (row[0].width, row[0].height)),
                "{}: the trees' images differ in size",
                scenes[s].0
            );
            per_count.push(maps);
        }
        panels.push(per_count);
    }
    let (pw, ph) = (counts[0][0].width, counts[0][0].height);
    let gap = pad;
    // Each count's column as wide as its widest row (bars' labels differ in width).
    let col_w: Vec<u32> = (0..COUNTS.len())
        .map(|k| {
            panels
                .iter()
                .map(|p| pw + gap + p[k][1].layout.canvas.0)
                .max()
                .unwrap_or(0)
        })
        .collect();
    let groups_w: u32 = col_w.iter().sum::<u32>() + 2 * gap;
    let row_h = |s: usize| {
        panels[s]
            .iter()
            .map(|m| m[1].layout.canvas.1)
            .max()
            .unwrap_or(ph)
            .max(ph)
    };
    let header_h = th + 2 * pad;
    let height = header_h + (0..panels.len()).map(|s| row_h(s) + gap).sum::<u32>();
    let fig_w = label_w + groups_w;
    let mut fig = Canvas::new(fig_w, height);
    let mut x = label_w;
    for (k, count) in COUNTS.iter().enumerate() {
        for (a, accel) in ACCELS.iter().enumerate() {
            let px = x + a as u32 * (pw + gap);
            fig.text(px, pad, &format!("{count} {accel}"), text_scale);
        }
        x += col_w[k] + gap;
    }
    let mut y = header_h;
    for (s, per_count) in panels.iter().enumerate() {
        fig.text(pad, y + ph / 2 - th / 2, scenes[s].0, text_scale);
        let mut x = label_w;
        for (k, maps) in per_count.iter().enumerate() {
            fig.blit(&maps[0], pw, ph, x, y);
            let (cw, ch) = maps[1].layout.canvas;
            fig.blit(&maps[1], cw, ch, x + pw + gap, y);
            x += col_w[k] + gap;
        }
        y += row_h(s) + gap;
    }
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let heat = draw::Heatmap {
        layout: draw::Layout {
            canvas: (fig.width, fig.height),
            ..panels[0][0][0].layout
        },
        rgb: fig.rgb,
    };
    let file =
        std::fs::File::create(&out).with_context(|| format!("cannot create {}", out.display()))?;
    heat.write_png(BufWriter::new(file))?;
    let bytes = std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0);
    println!(
        "wrote {} ({}x{}, {:.0} kB)",
        out.display(),
        fig.width,
        fig.height,
        bytes as f64 / 1e3
    );
    Ok(())
}
