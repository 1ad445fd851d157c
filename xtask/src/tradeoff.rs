//! `cargo xtask tradeoff [--quick]`: accuracy against speed, measured (issue 6).
//!
//! Sweeps the knobs one at a time from the default render (f32, kd with the default hybrid
//! build, depth 3) on the paper's three scenes (generated in memory by [`sahara::spd`],
//! rendered small): the kd build (exact, binned:8, binned:32), the reflection depth 1..8, the kd
//! depth limit, `C_T`, the BSP depth and leaf limits, the accelerator (none, bsp, kd) and the
//! precision (f64 kd, bsp, and none where it is cheap). For each setting: build time, render time
//! (median of `--repeats`), the tree's SAH cost (at `C_T` 15, `C_I` 20 for every tree, so that
//! trees built with other constants compare), and the image error against a reference: RMSE
//! and max error in linear RGB, the share of pixels whose sRGB values differ by more than
//! 1/255, and mean FLIP.
//!
//! The reference is the issue's: f64, kd exact, depth 8, 16 spp, checked against f64 brute force
//! at 16 spp (on every `--none-every`-th row for tree and balls, in full for ships).
//!
//! Checked before anything is reported: every setting of equal depth, precision and spp made
//! the same image bit for bit (the tree's shape is a speed knob only), `none` on its rows
//! included.
//!
//! Then the extremes report: every scene of [`sahara::fixtures::extreme`] x precision x
//! accelerator -> max error against the f64 brute-force image, acne, leak and spill pixels; and
//! the scale/offset table: the example scene at every placement of [`sahara::fixtures::scaled`]
//! x precision x accelerator -> max error and pixels differing by more than 1/255 (sRGB) from
//! the f64 image of the unmoved scene.
//!
//! Each precision's builds and renders are in `tradeoff_precision.rs`, compiled once per
//! precision (`tradeoff_single.rs`, `tradeoff_double.rs`).
//!
//! Output: Markdown on stdout and in `target/bench/tradeoff.md`, the records in
//! `tradeoff.json`, and `tradeoff.png`, render time against RMSE with each scene's Pareto front
//! (`tradeoff-quick.*` with `--quick`).

#[path = "tradeoff_double.rs"]
mod double;
#[path = "tradeoff_metrics.rs"]
mod metrics;
#[path = "tradeoff_plot.rs"]
mod plot;
#[path = "tradeoff_single.rs"]
mod single;

use anyhow::{anyhow, bail, ensure, Context, Result};
use sahara::accel::{AccelKind, AccelParams, BspParams, KdBuild, KdParams};
use sahara::fixtures::{extreme, scaled};
use sahara::geometry::Vec3;
use sahara::scene::Scene;
use sahara::shade::{self, Settings};
use sahara::spd;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Image edge of a full run and of `--quick`.
const FULL_SIZE: u32 = 256;
const QUICK_SIZE: u32 = 64;
/// `--quick`'s size factors (as `cargo xtask bench --quick`).
const QUICK_TREE: u32 = 8;
const QUICK_BALLS: u32 = 4;
/// The reference's reflection depth.
const REFERENCE_DEPTH: u32 = 8;
/// Samples per pixel of the reference image.
const REFERENCE_SPP: u32 = 16;
/// The reference's kd build.
const REFERENCE_BUILD: KdBuild = KdBuild::Exact;
/// The SAH constants every tree's cost is reported at (the kd defaults).
const SAH_C_T: f64 = 15.0;
const SAH_C_I: f64 = 20.0;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Small scenes (ships, tree(8), balls(4)) at 64x64 and small extreme scenes: for CI;
    /// writes target/bench/tradeoff-quick.{md,json,png}.
    #[arg(long)]
    quick: bool,
    /// Image edge in pixels [default: 256, 64 with --quick].
    #[arg(long, value_parser = clap::value_parser!(u32).range(8..=4096))]
    size: Option<u32>,
    /// Timed renders per setting (median) [default: 3, 1 with --quick].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100))]
    repeats: Option<u32>,
    /// `none` on tree and balls traces every N-th row [default: 64, 16 with --quick].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    none_every: Option<u32>,
    /// Worker threads [default: one per core].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// Output directory [default: target/bench in the workspace root].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// A TrueType font for the plot [default: the first .ttf under /usr/share/fonts,
    /// DejaVuSans preferred].
    #[arg(long, value_name = "FILE.ttf")]
    font: Option<PathBuf>,
}

/// Arithmetic of geometry, trees and intersection.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Precision {
    /// f32: `geometry::single`, `accel::single`, `shade::single` (the crate roots).
    Single,
    /// f64: `geometry::double`, `accel::double`, `shade::double`.
    Double,
}

impl Precision {
    fn name(self) -> &'static str {
        match self {
            Precision::Single => "f32",
            Precision::Double => "f64",
        }
    }
}

/// How much of the image a setting traces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Coverage {
    Full,
    /// Every `stride`-th row (brute force on the big scenes); times are scaled to the image.
    Rows {
        stride: u32,
    },
}

/// One point of the sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    /// The knob this setting varies ("base" for the default render, "reference").
    pub knob: &'static str,
    pub label: String,
    pub accel: AccelKind,
    pub params: AccelParams,
    /// Mirror bounces.
    pub depth: u32,
    pub precision: Precision,
    /// Samples per pixel; only 1 until `Settings::spp` lands.
    pub spp: u32,
    pub coverage: Coverage,
}

impl Setting {
    fn base() -> Setting {
        Setting {
            knob: "base",
            label: "f32, kd, depth 3 (the defaults)".to_string(),
            accel: AccelKind::Kd,
            params: AccelParams::default(),
            depth: shade::DEFAULT_MAX_DEPTH,
            precision: Precision::Single,
            spp: 1,
            coverage: Coverage::Full,
        }
    }

    /// The reference: the best image available (see the module's note).
    fn reference() -> Setting {
        Setting {
            knob: "reference",
            label: format!(
                "f64, kd exact, depth {REFERENCE_DEPTH}, {REFERENCE_SPP} spp (the reference)"
            ),
            params: AccelParams {
                kd: KdParams {
                    build: REFERENCE_BUILD,
                    ..KdParams::default()
                },
                ..AccelParams::default()
            },
            depth: REFERENCE_DEPTH,
            precision: Precision::Double,
            spp: REFERENCE_SPP,
            ..Setting::base()
        }
    }

    /// Settings whose images must be identical: same depth, precision and spp.
    fn image_class(&self) -> (u32, Precision, u32) {
        (self.depth, self.precision, self.spp)
    }
}

/// The sweep for a scene: one knob at a time from [`Setting::base`].
pub fn sweep(none_stride: u32) -> Vec<Setting> {
    let base = Setting::base();
    let kd = |knob, label: String, kd: KdParams| Setting {
        knob,
        label,
        params: AccelParams {
            kd,
            ..AccelParams::default()
        },
        ..Setting::base()
    };
    let bsp = |label: String, bsp: BspParams| Setting {
        knob: "bsp limits",
        label,
        accel: AccelKind::Bsp,
        params: AccelParams {
            bsp,
            ..AccelParams::default()
        },
        ..Setting::base()
    };
    let mut s = vec![base.clone()];
    for (label, build) in [
        ("kd exact".to_string(), KdBuild::Exact),
        (
            "kd binned:8".to_string(),
            KdBuild::binned(8).expect("8 bins"),
        ),
        (
            "kd binned:32".to_string(),
            KdBuild::binned(32).expect("32 bins"),
        ),
    ] {
        s.push(kd(
            "kd build",
            label,
            KdParams {
                build,
                ..KdParams::default()
            },
        ));
    }
    for depth in 1..=REFERENCE_DEPTH {
        if depth != base.depth {
            s.push(Setting {
                knob: "depth",
                label: format!("kd, depth {depth}"),
                depth,
                ..Setting::base()
            });
        }
    }
    for max_depth in [8, 16, 24] {
        s.push(kd(
            "kd max depth",
            format!("kd max depth {max_depth}"),
            KdParams {
                max_depth: Some(max_depth),
                ..KdParams::default()
            },
        ));
    }
    for c_t in [5.0, 30.0, 60.0] {
        s.push(kd(
            "C_T/C_I",
            format!("kd C_T {c_t}, C_I 20"),
            KdParams {
                c_t,
                ..KdParams::default()
            },
        ));
    }
    s.push(bsp("bsp (defaults)".to_string(), BspParams::default()));
    for max_depth in [16, 24] {
        s.push(bsp(
            format!("bsp max depth {max_depth}"),
            BspParams {
                max_depth: Some(max_depth),
                ..BspParams::default()
            },
        ));
    }
    for min_prims in [1, 16] {
        s.push(bsp(
            format!("bsp leaf <= {min_prims}"),
            BspParams {
                min_prims,
                ..BspParams::default()
            },
        ));
    }
    s.push(Setting {
        knob: "accel",
        label: if none_stride > 1 {
            format!("none (every {none_stride}th row, time scaled)")
        } else {
            "none".to_string()
        },
        accel: AccelKind::None,
        coverage: if none_stride > 1 {
            Coverage::Rows {
                stride: none_stride,
            }
        } else {
            Coverage::Full
        },
        ..Setting::base()
    });
    // Precision: the base in f64, with bsp, with brute force where it is cheap (traced in
    // full; on the big scenes f64 brute force runs on the sampled rows only, as the check of the
    // reference), and the reference itself for its time.
    let f64_of = |label: &str, accel| Setting {
        knob: "precision",
        label: label.to_string(),
        accel,
        precision: Precision::Double,
        ..Setting::base()
    };
    s.push(f64_of("f64, kd, depth 3", AccelKind::Kd));
    s.push(f64_of("f64, bsp, depth 3", AccelKind::Bsp));
    if none_stride <= 1 {
        s.push(f64_of("f64, none, depth 3", AccelKind::None));
    }
    s.push(Setting {
        knob: "precision",
        ..Setting::reference()
    });
    for spp in [4, 16] {
        s.push(Setting {
            knob: "spp",
            label: format!("f32, kd, depth 3, {spp} spp"),
            spp,
            ..Setting::base()
        });
    }
    s
}

/// A scene ready to render in both precisions.
pub struct SceneCase {
    pub name: String,
    pub single: single::Prepared,
    pub double: double::Prepared,
}

impl SceneCase {
    fn new(name: String, scene: Scene, size: u32) -> Result<SceneCase> {
        let single = single::Prepared::new(&name, &scene, size, size)?;
        let double = double::Prepared::new(&name, &scene, size, size)?;
        Ok(SceneCase {
            name,
            single,
            double,
        })
    }

    fn width(&self) -> u32 {
        self.single.camera.width()
    }

    fn height(&self) -> u32 {
        self.single.camera.height()
    }
}

/// What one setting measured.
pub struct Measured {
    pub build_s: f64,
    /// Median render time, scaled to the whole image for [`Coverage::Rows`].
    pub render_s: f64,
    /// SAH cost at `C_T` 15, `C_I` 20 (0 for brute force).
    pub sah_cost: f64,
    pub nodes: usize,
    /// The traced rows (all for [`Coverage::Full`]) and their pixels, row by row.
    pub rows: Vec<u32>,
    pub pixels: Vec<Vec3>,
}

/// The rows of `coverage` in an image of `height` rows: every `stride`-th, in the middle of
/// its band.
fn rows_of(coverage: Coverage, height: u32) -> Vec<u32> {
    match coverage {
        Coverage::Full => (0..height).collect(),
        Coverage::Rows { stride } => {
            let r: Vec<u32> = (stride / 2..height).step_by(stride as usize).collect();
            if r.is_empty() {
                vec![height / 2]
            } else {
                r
            }
        }
    }
}

/// Builds and renders one setting in its precision (`tradeoff_precision.rs`).
pub fn render_setting(case: &SceneCase, s: &Setting, repeats: u32) -> Result<Measured> {
    let settings = Settings {
        max_depth: s.depth,
        spp: s.spp,
        ..Settings::default()
    };
    let sah = (SAH_C_T, SAH_C_I);
    match s.precision {
        Precision::Single => {
            single::render_setting(&case.single, &case.name, s, &settings, repeats, sah)
        }
        Precision::Double => {
            double::render_setting(&case.double, &case.name, s, &settings, repeats, sah)
        }
    }
}

/// The rows `rows` of a full image.
fn select_rows(full: &[Vec3], width: u32, rows: &[u32]) -> Vec<Vec3> {
    let w = width as usize;
    rows.iter()
        .flat_map(|&y| full[y as usize * w..(y as usize + 1) * w].iter().copied())
        .collect()
}

/// One line of the report.
#[derive(Clone, Debug, Serialize)]
pub struct Record {
    pub scene: String,
    pub knob: String,
    pub setting: String,
    pub accel: String,
    pub depth: u32,
    pub precision: String,
    pub spp: u32,
    /// Rows traced (all, unless brute force on a big scene).
    pub rows: usize,
    pub build_s: f64,
    pub render_s: f64,
    pub render_estimated: bool,
    pub sah_cost: f64,
    pub nodes: usize,
    pub rmse: f64,
    pub max_error: f64,
    pub srgb_diff_share: f64,
    /// Mean FLIP; `None` where only rows were traced.
    pub flip: Option<f64>,
    pub pareto: bool,
}

/// One line of the extremes report.
#[derive(Clone, Debug, Serialize)]
pub struct ExtremeRecord {
    pub scene: String,
    pub precision: String,
    pub accel: String,
    /// Against the f64 brute-force image.
    pub max_error: f64,
    pub acne: usize,
    pub leaks: usize,
    pub spills: usize,
    pub non_finite: usize,
    pub lit_checked: usize,
    pub hit_checked: usize,
    pub background_checked: usize,
}

/// One line of the scale/offset table.
#[derive(Clone, Debug, Serialize)]
pub struct ScaleRecord {
    /// The placement ("scale 1e-6", "offset 1e4", ...).
    pub scene: String,
    pub scale: f64,
    pub offset: f64,
    pub precision: String,
    pub accel: String,
    /// Against the f64 brute-force image of the unmoved scene.
    pub max_error: f64,
    /// Pixels differing by more than 1/255 after sRGB encoding, and of those holes (background
    /// against a surface), darker and lighter ones.
    pub differing: usize,
    pub holes: usize,
    pub darker: usize,
    pub lighter: usize,
    pub non_finite: usize,
    /// Bit for bit the image of brute force in the same precision.
    pub same_as_none: bool,
}

#[derive(Debug, Serialize)]
pub struct Report {
    pub mode: String,
    pub width: u32,
    pub height: u32,
    pub repeats: u32,
    pub threads: usize,
    pub reference: String,
    pub flip: String,
    pub notes: Vec<String>,
    pub records: Vec<Record>,
    pub extremes: Vec<ExtremeRecord>,
    pub scales: Vec<ScaleRecord>,
    pub seconds: f64,
}

pub fn run(args: &Args) -> Result<()> {
    if cfg!(debug_assertions) {
        eprintln!("warning: a debug build: run `cargo xtask tradeoff` (release) for real figures");
    }
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = args.threads {
        pool = pool.num_threads(n as usize);
    }
    let pool = pool.build().context("cannot start the thread pool")?;
    // Fail early, before minutes of measuring, when no font can be found.
    let font = plot::find_font(args.font.as_deref())?;
    let report = pool.install(|| measure(args))?;
    let md = markdown(&report);
    println!("{md}");
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| workspace_root().join("target").join("bench"));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let stem = if args.quick {
        "tradeoff-quick"
    } else {
        "tradeoff"
    };
    let md_path = dir.join(format!("{stem}.md"));
    std::fs::write(&md_path, &md).with_context(|| format!("cannot write {}", md_path.display()))?;
    let json_path = dir.join(format!("{stem}.json"));
    let json = serde_json::to_string_pretty(&report).context("cannot encode the report")?;
    std::fs::write(&json_path, json + "\n")
        .with_context(|| format!("cannot write {}", json_path.display()))?;
    let png_path = dir.join(format!("{stem}.png"));
    plot::draw(&report.records, &font, &png_path)?;
    println!(
        "wrote {}, {} and {} ({:.1} s in all)",
        md_path.display(),
        json_path.display(),
        png_path.display(),
        report.seconds
    );
    Ok(())
}

fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    match manifest.parent() {
        Some(root) if root.join("Cargo.toml").is_file() => root.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn measure(args: &Args) -> Result<Report> {
    let start = Instant::now();
    let size = args
        .size
        .unwrap_or(if args.quick { QUICK_SIZE } else { FULL_SIZE });
    let repeats = args.repeats.unwrap_or(if args.quick { 1 } else { 3 });
    let none_every = args.none_every.unwrap_or(if args.quick { 16 } else { 64 });
    let (tree_sf, balls_sf) = if args.quick {
        (QUICK_TREE, QUICK_BALLS)
    } else {
        (spd::TREE_SIZE_FACTOR, spd::BALLS_SIZE_FACTOR)
    };
    let scenes = [
        ("ships()".to_string(), spd::ships(), 1),
        (format!("tree({tree_sf})"), spd::tree(tree_sf), none_every),
        (
            format!("balls({balls_sf})"),
            spd::balls(balls_sf),
            none_every,
        ),
    ];
    let mut records = Vec::new();
    let mut notes = Vec::new();
    for (name, scene, stride) in scenes {
        let case = SceneCase::new(name.clone(), scene, size)?;
        eprintln!(
            "{name}: {} triangles, {} spheres, {size}x{size}",
            case.single.world.triangle_count(),
            case.single.world.sphere_count()
        );
        let (recs, note) = measure_scene(&case, &sweep(stride), stride, repeats)?;
        records.extend(recs);
        notes.push(note);
    }
    let extreme_size = if args.quick { 33 } else { 65 };
    let mesh = if args.quick { 2_000 } else { 20_000 };
    let extremes = measure_extremes(extreme_size, mesh)?;
    notes.push(format!(
        "Extremes: the scenes of `sahara::fixtures::extreme` at {extreme_size}x{extreme_size}, \
         meshes of about {mesh} triangles, depth 3, each through the same view in f32 and f64. \
         Max error against the f64 brute-force image. Acne: pixels that see a surface facing \
         the light with no occluder by construction (f64 analytic geometry) that got no direct \
         light; leaks: pixels whose ray meets a surface by construction that show the \
         background; spills: the reverse."
    ));
    let t = Instant::now();
    let scales = measure_scales()?;
    notes.push(format!(
        "Scale and offset: `assets/example.nff` with every point mapped to `p * scale + \
         offset` in f64 (offsets along ({}, {}, {}), at scale 1), at {}x{}, depth 3 \
         ({:.1} s). Errors against the f64 brute-force image of the unmoved scene (scale 1, \
         offset 0). Differing: pixels one of whose sRGB channels differs by more than 1/255; \
         of those, holes: background on one side and a surface on the other; darker: surplus \
         shadow (acne); lighter: missing shadow or a misplaced reflection or highlight.",
        scaled::DIRECTION.x,
        scaled::DIRECTION.y,
        scaled::DIRECTION.z,
        scaled::WIDTH,
        scaled::HEIGHT,
        t.elapsed().as_secs_f64()
    ));
    Ok(Report {
        mode: if args.quick { "quick" } else { "full" }.to_string(),
        width: size,
        height: size,
        repeats,
        threads: rayon::current_num_threads(),
        reference: format!(
            "f64, kd exact, depth {REFERENCE_DEPTH}, {REFERENCE_SPP} spp, checked against f64 \
             brute force at {REFERENCE_SPP} spp"
        ),
        flip: "mean FLIP (LDR, 67 pixels per degree) of the 8-bit sRGB images, nv-flip 0.1.2"
            .to_string(),
        notes,
        records,
        extremes,
        scales,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// The sweep on one scene: the reference (checked against brute force), every setting, the
/// identical-image check, the error metrics and the Pareto front.
fn measure_scene(
    case: &SceneCase,
    settings: &[Setting],
    none_stride: u32,
    repeats: u32,
) -> Result<(Vec<Record>, String)> {
    let (w, h) = (case.width(), case.height());
    let reference = render_setting(case, &Setting::reference(), 1)?;
    // Brute force at the reference's settings, on the same rows as the sweep's `none`.
    let brute = Setting {
        accel: AccelKind::None,
        coverage: if none_stride > 1 {
            Coverage::Rows {
                stride: none_stride,
            }
        } else {
            Coverage::Full
        },
        ..Setting::reference()
    };
    let t = Instant::now();
    let b = render_setting(case, &brute, 1)?;
    ensure!(
        b.pixels == select_rows(&reference.pixels, w, &b.rows),
        "{}: the reference differs from brute force",
        case.name
    );
    let note = format!(
        "{}: the reference agrees with brute force bit for bit on {} of {h} rows (checked in \
         {:.1} s).",
        case.name,
        b.rows.len(),
        t.elapsed().as_secs_f64()
    );

    let mut measured: Vec<(&Setting, Measured)> = Vec::new();
    for s in settings {
        // Brute force on the big scenes takes seconds per row: one run is enough for a time
        // that is thousands of times the trees'.
        let runs = if s.coverage == Coverage::Full {
            repeats
        } else {
            1
        };
        let m = render_setting(case, s, runs)?;
        eprintln!(
            "  {:<44} build {:>7.3} s  render {:>8.3} s",
            s.label, m.build_s, m.render_s
        );
        measured.push((s, m));
    }
    // Equal depth, precision and spp: the same image, whatever the tree.
    for (i, (s, m)) in measured.iter().enumerate() {
        if let Some((s0, m0)) = measured[..i]
            .iter()
            .find(|(o, om)| o.image_class() == s.image_class() && om.rows.len() == h as usize)
        {
            let expect = select_rows(&m0.pixels, w, &m.rows);
            if let Some(p) = expect.iter().zip(&m.pixels).position(|(a, b)| a != b) {
                bail!(
                    "{}: '{}' and '{}' made different images (pixel {p} of the traced rows)",
                    case.name,
                    s0.label,
                    s.label
                );
            }
        }
    }
    let mut records: Vec<Record> = measured
        .iter()
        .map(|(s, m)| {
            let full = m.rows.len() == h as usize;
            let r = select_rows(&reference.pixels, w, &m.rows);
            Record {
                scene: case.name.clone(),
                knob: s.knob.to_string(),
                setting: s.label.clone(),
                accel: s.accel.name().to_string(),
                depth: s.depth,
                precision: s.precision.name().to_string(),
                spp: s.spp,
                rows: m.rows.len(),
                build_s: m.build_s,
                render_s: m.render_s,
                render_estimated: !full,
                sah_cost: m.sah_cost,
                nodes: m.nodes,
                rmse: metrics::rmse(&m.pixels, &r),
                max_error: metrics::max_error(&m.pixels, &r),
                srgb_diff_share: metrics::srgb_diff_share(&m.pixels, &r),
                flip: full.then(|| metrics::flip_mean(&r, &m.pixels, w, h)),
                pareto: false,
            }
        })
        .collect();
    let points: Vec<(f64, f64)> = records.iter().map(|r| (r.render_s, r.rmse)).collect();
    for (r, on) in records.iter_mut().zip(metrics::pareto_front(&points)) {
        r.pareto = on;
    }
    Ok((records, note))
}

/// The extremes report: every extreme scene x precision x accelerator.
fn measure_extremes(size: u32, mesh_triangles: u32) -> Result<Vec<ExtremeRecord>> {
    const KINDS: [AccelKind; 3] = [AccelKind::None, AccelKind::Bsp, AccelKind::Kd];
    let mut out = Vec::new();
    for case in extreme::cases(size, mesh_triangles) {
        let err = |e: anyhow::Error| anyhow!("{}: {e}", case.name);
        let w32 = shade::World::new(&case.scene).map_err(|e| anyhow!("{}: {e}", case.name))?;
        let w64 =
            shade::double::World::new(&case.scene).map_err(|e| anyhow!("{}: {e}", case.name))?;
        let camera64 = case.camera64();
        let mut films = Vec::new();
        for kind in KINDS {
            films.push((
                Precision::Single,
                kind,
                single::image(&w32, &case.camera, kind).map_err(err)?,
            ));
        }
        for kind in KINDS {
            films.push((
                Precision::Double,
                kind,
                double::image(&w64, &camera64, kind).map_err(err)?,
            ));
        }
        // The f64 brute-force image: the reference of both precisions.
        let reference = films[KINDS.len()].2.clone();
        for (precision, kind, film) in films {
            let check = case.check(&film);
            out.push(ExtremeRecord {
                scene: case.name.to_string(),
                precision: precision.name().to_string(),
                accel: kind.name().to_string(),
                max_error: metrics::max_error(&film, &reference),
                acne: check.acne,
                leaks: check.leaks,
                spills: check.spills,
                non_finite: check.non_finite,
                lit_checked: check.lit,
                hit_checked: check.hit,
                background_checked: check.background,
            });
        }
    }
    Ok(out)
}

/// The scale/offset table: the example scene at every placement x precision x accelerator,
/// against the f64 brute-force image of the unmoved scene.
fn measure_scales() -> Result<Vec<ScaleRecord>> {
    const KINDS: [AccelKind; 3] = [AccelKind::None, AccelKind::Bsp, AccelKind::Kd];
    let (w, h) = (scaled::WIDTH, scaled::HEIGHT);
    let base = scaled::example();
    let reference = {
        let p = double::Prepared::new("example", &base, w, h)?;
        double::image(&p.world, &p.camera, AccelKind::None)?
    };
    let mut out = Vec::new();
    for placement in scaled::placements() {
        let scene = scaled::scene(&placement);
        let name = &placement.name;
        let single = single::Prepared::new(name, &scene, w, h)?;
        let double = double::Prepared::new(name, &scene, w, h)?;
        for precision in [Precision::Single, Precision::Double] {
            let mut none: Option<Vec<Vec3>> = None;
            for kind in KINDS {
                let image = match precision {
                    Precision::Single => single::image(&single.world, &single.camera, kind),
                    Precision::Double => double::image(&double.world, &double.camera, kind),
                }
                .map_err(|e| anyhow!("{name}: {e}"))?;
                let d = scaled::diff(&image, &reference, base.background);
                let none = none.get_or_insert_with(|| image.clone());
                out.push(ScaleRecord {
                    scene: name.clone(),
                    scale: placement.scale,
                    offset: placement.offset,
                    precision: precision.name().to_string(),
                    accel: kind.name().to_string(),
                    max_error: d.max_error,
                    differing: d.differing,
                    holes: d.geometry,
                    darker: d.darker,
                    lighter: d.lighter,
                    non_finite: d.non_finite,
                    same_as_none: *none == image,
                });
            }
        }
    }
    Ok(out)
}

fn markdown(r: &Report) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "# Accuracy against speed ({} run: {}x{}, {} threads, render time the median of {} \
         runs)\n\n",
        r.mode, r.width, r.height, r.threads, r.repeats
    ));
    s.push_str(&format!("Reference: {}.\n\n", r.reference));
    s.push_str(&format!(
        "Errors against the reference: RMSE and max in linear RGB, the share of pixels whose \
         sRGB values differ by more than 1/255, and {}. SAH cost at C_T {SAH_C_T}, C_I \
         {SAH_C_I} for every tree. P: on the scene's Pareto front of render time against \
         RMSE. `est.`: brute force traced on sampled rows, once, time scaled to the image (its \
         errors are those of the traced rows). Build times are of one build.\n\n",
        r.flip
    ));
    s.push_str(
        "| scene | knob | setting | build s | render s | SAH cost | nodes | RMSE | max err | \
         >1/255 sRGB | FLIP | P |\n|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|:-:|\n",
    );
    for x in &r.records {
        s.push_str(&format!(
            "| {} | {} | {} | {:.3} | {:.3}{} | {:.1} | {} | {:.2e} | {:.3} | {:.2} % | {} | {} |\n",
            x.scene,
            x.knob,
            x.setting,
            x.build_s,
            x.render_s,
            if x.render_estimated { " est." } else { "" },
            x.sah_cost,
            x.nodes,
            x.rmse,
            x.max_error,
            100.0 * x.srgb_diff_share,
            x.flip.map_or("-".to_string(), |f| format!("{f:.4}")),
            if x.pareto { "P" } else { "" }
        ));
    }
    s.push_str(
        "\n## Extremes\n\n| scene | precision | accel | max error | acne pixels | leak pixels | \
         spill pixels | NaN/Inf | checked lit / hit / background |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for x in &r.extremes {
        s.push_str(&format!(
            "| {} | {} | {} | {:.3e} | {} | {} | {} | {} | {} / {} / {} |\n",
            x.scene,
            x.precision,
            x.accel,
            x.max_error,
            x.acne,
            x.leaks,
            x.spills,
            x.non_finite,
            x.lit_checked,
            x.hit_checked,
            x.background_checked
        ));
    }
    s.push_str(
        "\n## Scale and offset\n\n| scene | precision | accel | max error | differing pixels | \
         holes | darker | lighter | NaN/Inf | = none |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|:-:|\n",
    );
    for x in &r.scales {
        s.push_str(&format!(
            "| {} | {} | {} | {:.3e} | {} | {} | {} | {} | {} | {} |\n",
            x.scene,
            x.precision,
            x.accel,
            x.max_error,
            x.differing,
            x.holes,
            x.darker,
            x.lighter,
            x.non_finite,
            if x.same_as_none { "yes" } else { "NO" }
        ));
    }
    s.push('\n');
    for n in &r.notes {
        s.push_str(&format!("- {n}\n"));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sweep_varies_one_knob_at_a_time() {
        let s = sweep(8);
        assert_eq!(s[0], Setting::base());
        for x in &s {
            let reference = x.label == Setting::reference().label;
            assert_eq!(x.spp != 1, x.knob == "spp" || reference, "{}", x.label);
        }
        let spps: Vec<u32> = s
            .iter()
            .filter(|x| x.knob == "spp")
            .map(|x| x.spp)
            .collect();
        assert_eq!(spps, vec![4, 16]);
        // Every setting but the depth sweep and the reference renders at the default depth;
        // only the precision knob renders in f64.
        for x in &s {
            let reference = x.label == Setting::reference().label;
            assert_eq!(x.depth != 3, x.knob == "depth" || reference, "{}", x.label);
            assert_eq!(
                x.precision == Precision::Double,
                x.knob == "precision",
                "{}",
                x.label
            );
        }
        assert!(s.iter().any(|x| x.depth == REFERENCE_DEPTH));
        // Brute force: f32 on sampled rows; f64 only where it is traced in full.
        let none: Vec<_> = s.iter().filter(|x| x.accel == AccelKind::None).collect();
        assert_eq!(none.len(), 1);
        assert_eq!(none[0].coverage, Coverage::Rows { stride: 8 });
        let full = sweep(1);
        let none: Vec<_> = full.iter().filter(|x| x.accel == AccelKind::None).collect();
        assert_eq!(none.len(), 2);
        assert!(none.iter().all(|x| x.coverage == Coverage::Full));
        assert!(none.iter().any(|x| x.precision == Precision::Double));
        let labels: Vec<&str> = s.iter().map(|x| x.label.as_str()).collect();
        for l in [
            "kd exact",
            "kd binned:8",
            "kd binned:32",
            "bsp (defaults)",
            "kd C_T 60, C_I 20",
            "f64, kd, depth 3",
            "f64, bsp, depth 3",
        ] {
            assert!(labels.contains(&l), "{l}");
        }
        let r = Setting::reference();
        assert_eq!(
            (r.precision, r.accel, r.params.kd.build, r.depth, r.spp),
            (Precision::Double, AccelKind::Kd, KdBuild::Exact, 8, 16)
        );
    }

    #[test]
    fn f64_and_spp_render_and_sampled_rows_match_the_full_render() {
        let case = SceneCase::new("ships".into(), spd::ships(), 8).unwrap();
        let f32_image = render_setting(&case, &Setting::base(), 1).unwrap();
        let f64_setting = Setting {
            precision: Precision::Double,
            ..Setting::base()
        };
        let f64_image = render_setting(&case, &f64_setting, 1).unwrap();
        assert_eq!(f64_image.pixels.len(), 64);
        // The same picture, not the same bits.
        assert!(metrics::rmse(&f32_image.pixels, &f64_image.pixels) < 0.05);
        assert!(f64_image.sah_cost > 0.0 && f64_image.nodes > 0);
        // 4 spp: antialiased, so not the 1-spp image; the row-sampled path (brute force on
        // big scenes) traces the same pixels as the full render, bit for bit.
        let spp4 = Setting {
            spp: 4,
            ..Setting::base()
        };
        let full = render_setting(&case, &spp4, 1).unwrap();
        assert_ne!(full.pixels, f32_image.pixels);
        let rows = Setting {
            coverage: Coverage::Rows { stride: 4 },
            ..spp4
        };
        let sampled = render_setting(&case, &rows, 1).unwrap();
        let w = case.width() as usize;
        for (k, &y) in sampled.rows.iter().enumerate() {
            let y = y as usize;
            assert_eq!(
                sampled.pixels[k * w..(k + 1) * w],
                full.pixels[y * w..(y + 1) * w],
                "row {y}"
            );
        }
    }

    #[test]
    fn rows_cover_the_image_or_a_sample() {
        assert_eq!(rows_of(Coverage::Full, 3), vec![0, 1, 2]);
        assert_eq!(
            rows_of(Coverage::Rows { stride: 4 }, 16),
            vec![2, 6, 10, 14]
        );
        assert_eq!(rows_of(Coverage::Rows { stride: 64 }, 16), vec![8]);
    }

    #[test]
    fn a_tiny_scene_sweep_checks_images_and_fills_the_report() {
        let case = SceneCase::new("tree(2)".into(), spd::tree(2), 16).unwrap();
        let (records, note) = measure_scene(&case, &sweep(4), 4, 1).unwrap();
        assert!(note.contains("agrees with brute force"), "{note}");
        assert_eq!(records.len(), sweep(4).len());
        for r in &records {
            assert!(r.rmse.is_finite() && r.max_error.is_finite());
            if r.depth == REFERENCE_DEPTH && r.precision == "f64" {
                assert_eq!((r.rmse, r.max_error, r.srgb_diff_share), (0.0, 0.0, 0.0));
            }
            assert_eq!(r.flip.is_some(), r.accel != "none", "{}", r.setting);
        }
        // All settings of depth 3, one precision and 1 spp made one image: the same errors.
        for precision in ["f32", "f64"] {
            let mut same = records.iter().filter(|r| {
                r.depth == 3 && r.spp == 1 && r.accel != "none" && r.precision == precision
            });
            let base = same.next().unwrap();
            for r in same {
                assert_eq!(
                    (r.rmse, r.max_error),
                    (base.rmse, base.max_error),
                    "{}",
                    r.setting
                );
            }
        }
        // More samples come closer to the 16-spp reference.
        let err = |spp: u32| {
            records
                .iter()
                .find(|r| r.knob == "spp" && r.spp == spp)
                .map(|r| r.rmse)
                .unwrap()
        };
        let base = records.iter().find(|r| r.knob == "base").unwrap().rmse;
        assert!(
            err(16) < err(4) && err(4) < base,
            "{base} {} {}",
            err(4),
            err(16)
        );
        assert!(records.iter().any(|r| r.pareto));
        let report = Report {
            mode: "test".into(),
            width: 16,
            height: 16,
            repeats: 1,
            threads: 1,
            reference: "r".into(),
            flip: "f".into(),
            notes: vec![note],
            records,
            extremes: measure_extremes(9, 50).unwrap(),
            scales: measure_scales().unwrap(),
            seconds: 0.0,
        };
        let md = markdown(&report);
        assert!(md.contains("| tree(2) | base |"), "{md}");
        assert!(md.contains("| one sphere | f32 | kd |"), "{md}");
        assert!(md.contains("| one sphere | f64 | kd |"), "{md}");
        assert!(md.contains("| offset 1e7 | f32 | kd |"), "{md}");
        assert_eq!(report.extremes.len(), 6 * extreme::cases(9, 50).len());
        for e in report.extremes.iter().filter(|e| e.precision == "f64") {
            assert_eq!(e.non_finite, 0, "{}", e.scene);
            if e.accel == "none" {
                assert_eq!(e.max_error, 0.0);
            }
        }
        assert_eq!(report.scales.len(), 2 * 3 * scaled::placements().len());
        // The unmoved scene in f64 is the reference itself.
        let identity = report
            .scales
            .iter()
            .find(|x| x.scene == "scale 1e0" && x.precision == "f64" && x.accel == "none")
            .unwrap();
        assert_eq!((identity.max_error, identity.differing), (0.0, 0));
    }
}
