//! The sahara command line: arguments, progress, output files, statistics.
//!
//! `render SCENE.{nff,obj,gltf,glb} [-o OUT.png|OUT.exr] [--accel KIND] [--width W]
//! [--height H] [--camera FROM,AT,UP,FOV] [--light X,Y,Z[,R,G,B]]... [--allow-outside-uris]
//! [--precision f32|f64] [--spp N] [--depth D] [--ambient K] [--threads N] [--linear-png]
//! [--stats FILE.json] [--quiet]`
//!
//! Exit status: 0 on success; 2 for bad arguments and for scenes that cannot be loaded (one
//! line on stderr naming the file, the line or element and what was expected; no image is
//! written); 1 for other failures (output not writable); 130 when interrupted by Ctrl-C
//! (nothing written, previous files untouched).
//!
//! Outputs (the image and the `--stats` document) are written atomically
//! ([`atomic::AtomicFile`]): both are written to temporary files first, then renamed over the
//! targets.

mod atomic;
mod interrupt;
mod job;
mod output;
mod pipeline;
mod stats;

use accel::{AccelKind, AccelParams, BspParams, KdParams, TreeStats};
use anyhow::{anyhow, Context};
use atomic::AtomicFile;
use clap::{Parser, ValueEnum};
use glam::{DVec3, Vec3};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use job::{Outcome, Stages, Stop};
use output::Format;
use shade::{Control, Settings};
use stats::{AccelSection, RenderSection, SceneSection, StatsFile};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// The accelerator used when `--accel` is not given (parsed by `AccelKind::from_str`).
const DEFAULT_ACCEL: &str = "kd";
/// Image size when neither the command line nor the scene gives one.
const DEFAULT_SIZE: (u32, u32) = (1024, 1024);
/// The largest image edge accepted.
const MAX_SIZE: u32 = 16384;
/// The most pixels accepted in all (2^27, e.g. 16384x8192: a 1.5 GiB film of linear RGB
/// floats, plus the 8-bit copy being encoded).
const MAX_PIXELS: u64 = 1 << 27;
/// The largest `--depth`: mirror bounces recurse on the stack.
const MAX_DEPTH: u32 = 64;

/// The precision of geometry, trees and intersection (`--precision`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Precision {
    /// Single precision (f32): the default; smaller and faster.
    F32,
    /// Double precision (f64): for scenes far from the origin or at extreme scales.
    F64,
}

/// Render a scene with sahara's Whitted ray tracer.
#[derive(Debug, Parser)]
#[command(name = "render", version, about)]
struct Args {
    /// Scene file: .nff, .obj (+ its .mtl), .gltf or .glb.
    scene: PathBuf,
    /// Output image: .png (8-bit sRGB) or .exr (linear 32-bit float).
    #[arg(short, long, default_value = "out.png")]
    output: PathBuf,
    /// Acceleration structure: "none" (brute force) or a tree of the accel crate (an unknown
    /// name lists them).
    #[arg(long, default_value = DEFAULT_ACCEL)]
    accel: AccelKind,
    /// Depth limit of the BSP or kd-tree [default: 8 + 1.3 log2 N, at most 60].
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=i64::from(accel::MAX_TREE_DEPTH)))]
    max_depth: Option<u32>,
    /// BSP: a node with at most this many primitives becomes a leaf.
    #[arg(long, default_value_t = accel::BspParams::default().min_prims,
          value_parser = clap::value_parser!(u32).range(1..))]
    min_prims: u32,
    /// kd-tree: cost of a traversal step (C_T in the SAH).
    #[arg(long, default_value_t = accel::KdParams::default().c_t)]
    ct: f32,
    /// kd-tree: cost of an intersection test (C_I in the SAH).
    #[arg(long, default_value_t = accel::KdParams::default().c_i)]
    ci: f32,
    /// kd-tree: fraction of the cost taken off splits that cut off empty space (0 = the
    /// paper's cost).
    #[arg(long, default_value_t = accel::KdParams::default().empty_bonus)]
    empty_bonus: f32,
    /// kd-tree build: "exact" (every primitive boundary a candidate, O(N log N)) or
    /// "binned[:BINS]" (SAH at BINS-1 planes per axis above 32 primitives, the exact sweep
    /// below: faster build, slightly worse tree; the picture is the same; "binned" alone is
    /// the default).
    #[arg(long, default_value_t = accel::KdBuild::default())]
    kd_build: accel::KdBuild,
    /// Precision of geometry, trees and intersection: f32 (default; 8-byte tree nodes) or f64
    /// (16-byte nodes, about twice the primitive memory; exact far from the origin and at
    /// extreme scales, where f32 shows acne and holes). Colours are f32 either way.
    #[arg(long, value_enum, default_value = "f32")]
    precision: Precision,
    /// Image width [default: the scene's, else 1024; with --height only, the scene's aspect].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SIZE as i64))]
    width: Option<u32>,
    /// Image height [default: the scene's, else 1024; with --width only, the scene's aspect].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SIZE as i64))]
    height: Option<u32>,
    /// Camera in place of the scene's (or of the automatic framing): from x,y,z, at x,y,z,
    /// up x,y,z and the vertical field of view in degrees, 10 numbers.
    #[arg(long, value_name = "FX,FY,FZ,AX,AY,AZ,UX,UY,UZ,FOV", allow_hyphen_values = true,
          value_parser = parse_camera)]
    camera: Option<CameraArg>,
    /// A point light at x,y,z with colour r,g,b [default colour: white]; repeat for more. The
    /// lights given replace the scene's. Intensities are colour / sqrt(number of lights).
    #[arg(long, value_name = "X,Y,Z[,R,G,B]", allow_hyphen_values = true,
          value_parser = parse_light)]
    light: Vec<LightArg>,
    /// Read files a model references (glTF buffers, OBJ material libraries) even when they lie
    /// outside the model's folder (absolute paths, `..`, symbolic links leading out).
    #[arg(long)]
    allow_outside_uris: bool,
    /// Bounces (reflections or refractions) after the primary ray.
    #[arg(long, default_value_t = shade::DEFAULT_MAX_DEPTH,
          value_parser = clap::value_parser!(u32).range(0..=MAX_DEPTH as i64))]
    depth: u32,
    /// Primary rays per pixel (antialiasing), averaged: a k x k grid when N = k^2, else a
    /// stratified lattice. Costs N times the render time of 1; the default 1 is the paper's
    /// (and the peers') one ray through each pixel centre.
    #[arg(long, default_value_t = 1,
          value_parser = clap::value_parser!(u32).range(1..=i64::from(shade::MAX_SPP)))]
    spp: u32,
    /// Ambient term K: adds K * Kd * colour at every hit.
    #[arg(long, default_value_t = 0.0, value_parser = parse_ambient)]
    ambient: f32,
    /// Worker threads [default: one per core].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// Write linear values to PNG, without the sRGB curve (as the peer renderers do).
    #[arg(long)]
    linear_png: bool,
    /// Write render statistics as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    stats: Option<PathBuf>,
    /// No progress bar, warnings or summary.
    #[arg(short, long)]
    quiet: bool,
}

/// `--camera`: a look-at camera.
#[derive(Clone, Copy, Debug, PartialEq)]
struct CameraArg {
    from: DVec3,
    at: DVec3,
    up: DVec3,
    fov_y_deg: f64,
}

/// `--light`: a point light; `color` `None` is white.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LightArg {
    position: DVec3,
    color: Option<Vec3>,
}

/// Comma-separated finite numbers (in f64: positions keep what was typed).
fn parse_numbers(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|t| {
            let t = t.trim();
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("'{t}' is not a finite number"))
        })
        .collect()
}

fn parse_camera(s: &str) -> Result<CameraArg, String> {
    const WANT: &str = "expected 10 comma-separated numbers: from x,y,z, at x,y,z, up x,y,z and \
                        the vertical field of view in degrees (e.g. 0,1,5,0,0,0,0,1,0,45)";
    let v = parse_numbers(s).map_err(|e| format!("{e}; {WANT}"))?;
    if v.len() != 10 {
        return Err(format!("{} numbers given; {WANT}", v.len()));
    }
    let c = CameraArg {
        from: DVec3::new(v[0], v[1], v[2]),
        at: DVec3::new(v[3], v[4], v[5]),
        up: DVec3::new(v[6], v[7], v[8]),
        fov_y_deg: v[9],
    };
    if c.from == c.at {
        return Err(format!(
            "from and at are the same point: no view direction; {WANT}"
        ));
    }
    if c.up == DVec3::ZERO {
        return Err(format!("the up vector is zero; {WANT}"));
    }
    if !(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0) {
        return Err(format!(
            "the field of view {} is not between 0 and 180 degrees (exclusive)",
            c.fov_y_deg
        ));
    }
    Ok(c)
}

fn parse_light(s: &str) -> Result<LightArg, String> {
    const WANT: &str = "expected x,y,z or x,y,z,r,g,b (3 or 6 comma-separated numbers, colour \
                        components >= 0)";
    let v = parse_numbers(s).map_err(|e| format!("{e}; {WANT}"))?;
    let position = match v.len() {
        3 | 6 => DVec3::new(v[0], v[1], v[2]),
        n => return Err(format!("{n} numbers given; {WANT}")),
    };
    let color = (v.len() == 6).then(|| Vec3::new(v[3] as f32, v[4] as f32, v[5] as f32));
    if color.is_some_and(|c| c.min_element() < 0.0 || !c.is_finite()) {
        return Err(format!("a colour component is negative; {WANT}"));
    }
    Ok(LightArg { position, color })
}

fn parse_ambient(s: &str) -> Result<f32, String> {
    let k: f32 = s.parse().map_err(|e| format!("{e}"))?;
    if k.is_finite() && k >= 0.0 {
        Ok(k)
    } else {
        Err(format!("{s} is not a finite number >= 0"))
    }
}

impl Args {
    /// The tree options given on the command line, checked by the accel crate's constructors.
    fn accel_params(&self) -> Result<AccelParams, accel::ParamError> {
        Ok(AccelParams {
            bsp: BspParams::new(self.max_depth, self.min_prims)?,
            kd: KdParams::new(
                self.ct,
                self.ci,
                self.empty_bonus,
                self.max_depth,
                self.kd_build,
            )?,
        })
    }
}

/// The image size: both given, or one given and the other from the scene's aspect, or the
/// scene's resolution, or [`DEFAULT_SIZE`]; an error when an edge exceeds [`MAX_SIZE`] or the
/// whole [`MAX_PIXELS`] (checked before anything of that size is allocated).
fn image_size(
    width: Option<u32>,
    height: Option<u32>,
    scene: Option<(u32, u32)>,
) -> Result<(u32, u32), String> {
    let (sw, sh) = scene
        .filter(|&(w, h)| w > 0 && h > 0)
        .unwrap_or(DEFAULT_SIZE);
    let derive = |given: u32, num: u32, den: u32| {
        ((f64::from(given) * f64::from(num) / f64::from(den)).round() as u64).max(1)
    };
    let (w, h) = match (width, height) {
        (Some(w), Some(h)) => (u64::from(w), u64::from(h)),
        (Some(w), None) => (u64::from(w), derive(w, sh, sw)),
        (None, Some(h)) => (derive(h, sw, sh), u64::from(h)),
        (None, None) => (u64::from(sw), u64::from(sh)),
    };
    if w > u64::from(MAX_SIZE) || h > u64::from(MAX_SIZE) {
        return Err(format!(
            "image size {w}x{h} exceeds {MAX_SIZE} pixels per edge (set --width/--height)"
        ));
    }
    if w * h > MAX_PIXELS {
        return Err(format!(
            "image size {w}x{h} is {} pixels, more than the {MAX_PIXELS} accepted (set \
             --width/--height)",
            w * h
        ));
    }
    Ok((w as u32, h as u32))
}

/// A failure and the exit status it maps to (any failure after Ctrl-C: status 130).
enum Failure {
    /// Bad arguments or an unloadable scene: status 2.
    Input(anyhow::Error),
    /// Anything else: status 1.
    Other(anyhow::Error),
}

/// A load error as one line; a refused URI suggests the flag that allows it.
fn load_message(e: &scene::LoadError) -> String {
    let msg = match e {
        scene::LoadError::OutsideUri { path, element, uri } => format!(
            "{}: {element}: the URI {uri:?} points outside the model's folder and was not read \
             (pass --allow-outside-uris to read it)",
            path.display()
        ),
        other => other.to_string(),
    };
    msg.replace(['\r', '\n'], " ")
}

/// The accelerator's structure figures for the stats file (none for brute force).
fn tree_figures(tree: Option<&TreeStats>) -> serde_json::Map<String, serde_json::Value> {
    let mut m = serde_json::Map::new();
    if let Some(t) = tree {
        m.insert("nodes".into(), t.nodes.into());
        m.insert("leaves".into(), t.leaves.into());
        m.insert("empty_leaves".into(), t.empty_leaves.into());
        m.insert("max_depth".into(), t.max_depth.into());
        m.insert("references".into(), t.references.into());
        m.insert("avg_leaf_prims".into(), t.avg_leaf_prims.into());
        m.insert("sah_cost".into(), t.sah_cost.into());
    }
    m
}

fn precision_name(p: Precision) -> &'static str {
    match p {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    }
}

/// The spinner while loading and building, the bar while rendering.
struct Progress<'a> {
    spinner: &'a ProgressBar,
    bar: &'a ProgressBar,
}

impl Stages for Progress<'_> {
    fn building(&self, kind: AccelKind) {
        self.spinner.set_message(format!("building {kind}"));
    }

    fn rendering(&self) {
        self.spinner.finish_and_clear();
        // From here on Ctrl-C cancels the render and the writes; the main thread cleans up.
        interrupt::set_cooperative(true);
        self.bar.reset_elapsed();
    }

    fn counting(&self) {
        self.bar.set_position(0);
        self.bar.reset_elapsed();
    }
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        // A cancelled render, or a write refused after Ctrl-C: the temporary files are gone.
        Err(_) if interrupt::interrupted() => {
            eprintln!("interrupted: render stopped, no output written");
            ExitCode::from(interrupt::EXIT_STATUS)
        }
        Err(Failure::Input(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
        Err(Failure::Other(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn run(args: &Args) -> Result<(), Failure> {
    let params = args
        .accel_params()
        .map_err(|e| Failure::Input(anyhow!("{e}")))?;
    // Check what can be checked before any work.
    let format = Format::from_path(&args.output).map_err(Failure::Input)?;
    if let Err(e) = interrupt::install() {
        if !args.quiet {
            eprintln!("warning: no Ctrl-C handler ({e}): an interrupt ends the process at once");
        }
    }
    if let Some(n) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n as usize)
            .build_global()
            .map_err(|e| Failure::Other(anyhow!("cannot start {n} threads: {e}")))?;
    }

    let show_progress = !args.quiet && std::io::stderr().is_terminal();
    let spinner = if show_progress {
        let s = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr())
            .with_style(ProgressStyle::default_spinner());
        s.enable_steady_tick(std::time::Duration::from_millis(100));
        s
    } else {
        ProgressBar::hidden()
    };
    spinner.set_message(format!("loading {}", args.scene.display()));
    let t_load = Instant::now();
    // LoadError's Display already names its cause: no source chain on top of it.
    let options = scene::LoadOptions {
        allow_outside_uris: args.allow_outside_uris,
    };
    let mut scene = scene::load_with(&args.scene, &options).map_err(|e| {
        spinner.finish_and_clear();
        Failure::Input(anyhow!(load_message(&e)))
    })?;
    let load_s = t_load.elapsed().as_secs_f64();
    if !args.quiet {
        for w in &scene.warnings {
            spinner.suspend(|| eprintln!("warning: {}: {w}", args.scene.display()));
        }
    }
    if let Some(c) = args.camera {
        scene.camera = Some(scene::Camera {
            from: c.from,
            at: c.at,
            up: c.up,
            fov_y_deg: c.fov_y_deg,
            hither: 0.0,
        });
    }
    if !args.light.is_empty() {
        scene.lights = args
            .light
            .iter()
            .map(|l| scene::Light {
                position: l.position,
                color: l.color,
            })
            .collect();
    }
    // The size first: nothing of that size is allocated before it is checked.
    let (width, height) = image_size(args.width, args.height, scene.resolution).map_err(|e| {
        spinner.finish_and_clear();
        Failure::Input(anyhow!(e))
    })?;
    let settings = Settings {
        max_depth: args.depth,
        ambient: args.ambient,
        spp: args.spp,
        ..Settings::default()
    };
    let tiles = settings.tile_count(width, height);
    let bar = if !show_progress {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::with_draw_target(Some(tiles as u64), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(
            "{spinner} rendering [{elapsed_precise}] {wide_bar} {percent:>3}% ETA {eta}",
        ) {
            bar.set_style(style);
        }
        bar
    };
    let progress = |n: usize| bar.set_position(n as u64);
    let stages = Progress {
        spinner: &spinner,
        bar: &bar,
    };
    let control = Control {
        progress: Some(&progress),
        cancel: Some(interrupt::flag()),
    };
    let job = pipeline::Job {
        width,
        height,
        kind: args.accel,
        params: &params,
        settings: &settings,
        count_work: args.stats.is_some(),
    };
    let outcome = match args.precision {
        Precision::F32 => pipeline::run::<shade::F32>(scene, &job, &stages, control),
        Precision::F64 => pipeline::run::<shade::F64>(scene, &job, &stages, control),
    };
    bar.finish_and_clear();
    spinner.finish_and_clear();
    let Outcome {
        rendered,
        build_seconds: build_s,
        render_seconds: render_s,
        counting_seconds,
        kind,
        tree,
        memory: mem,
        triangles,
        spheres,
        lights,
        added_headlight,
    } = outcome.map_err(|stop| match stop {
        Stop::Setup(e) => Failure::Input(anyhow!("{}: {e}", args.scene.display())),
        Stop::Cancelled(e) => Failure::Other(e.into()),
    })?;
    if added_headlight && !args.quiet {
        eprintln!(
            "warning: {}: the scene has no lights: added a white headlight at the camera",
            args.scene.display()
        );
    }

    // Both outputs are written to temporary files, then renamed over their targets: a failure
    // on the way leaves both previous files as they were.
    let image_file = (|| -> anyhow::Result<AtomicFile> {
        let mut f = AtomicFile::create(&args.output)?;
        output::write(&rendered.film, &mut f, format, args.linear_png)?;
        Ok(f)
    })()
    .with_context(|| format!("{}: cannot write {}", args.output.display(), format.name()))
    .map_err(Failure::Other)?;

    let mut stats_file = None;
    if let Some(path) = &args.stats {
        let doc = StatsFile {
            scene: SceneSection {
                triangles: triangles as u64,
                spheres: spheres as u64,
                lights: lights as u64,
            },
            accel: AccelSection {
                kind: kind.name().to_string(),
                build_seconds: build_s,
                extra: tree_figures(tree.as_ref()),
            },
            precision: precision_name(args.precision).to_string(),
            render: RenderSection::new(
                (render_s, counting_seconds.unwrap_or(0.0)),
                (width, height),
                args.spp,
                &rendered.stats,
            ),
            memory: mem.clone(),
        };
        let f = (|| -> anyhow::Result<AtomicFile> {
            let text = serde_json::to_string_pretty(&doc).context("cannot encode statistics")?;
            let mut f = AtomicFile::create(path)?;
            f.write_all(text.as_bytes())?;
            f.write_all(b"\n")?;
            Ok(f)
        })()
        .with_context(|| format!("{}: cannot write statistics", path.display()))
        .map_err(Failure::Other)?;
        stats_file = Some((path, f));
    }
    image_file
        .commit()
        .with_context(|| format!("{}: cannot write {}", args.output.display(), format.name()))
        .map_err(Failure::Other)?;
    if let Some((path, f)) = stats_file {
        f.commit()
            .with_context(|| format!("{}: cannot write statistics", path.display()))
            .map_err(Failure::Other)?;
    }

    if !args.quiet {
        let s = &rendered.stats;
        eprintln!(
            "scene {}: {} triangles, {} spheres, {} lights (loaded in {:.3} s)",
            args.scene.display(),
            triangles,
            spheres,
            lights,
            load_s
        );
        let shape = match &tree {
            Some(t) => {
                format!(
                    " ({} nodes, {} leaves, depth {}, {:.2} prims/leaf)",
                    t.nodes, t.leaves, t.max_depth, t.avg_leaf_prims
                )
            }
            None => String::new(),
        };
        eprintln!(
            "accel {}{shape}: built in {:.3} s; {} memory {:.1} MB, {:.1} bytes per primitive",
            kind.name(),
            build_s,
            precision_name(args.precision),
            (mem.primitive_bytes + mem.shading_bytes + mem.accel_bytes) as f64 / 1e6,
            mem.bytes_per_primitive
        );
        eprintln!(
            "render {width}x{height}, {} spp, depth {}, {} threads: {:.3} s",
            args.spp,
            args.depth,
            rayon::current_num_threads(),
            render_s
        );
        eprintln!(
            "rays {} primary, {} shadow, {} reflection, {} refraction: {} total, {:.2} Mrays/s",
            s.rays.primary,
            s.rays.shadow,
            s.rays.reflection,
            s.rays.refraction,
            s.rays.total(),
            s.rays.total() as f64 / render_s.max(1e-9) / 1e6
        );
        if let Some(counting_s) = counting_seconds {
            let rays = s.rays.total().max(1) as f64;
            eprintln!(
                "work {} traversal steps, {} intersection tests ({:.2} N_TS, {:.2} N_IT per ray; \
                 counted in a separate pass of {:.3} s)",
                s.work.traversal_steps,
                s.work.intersection_tests,
                s.work.traversal_steps as f64 / rays,
                s.work.intersection_tests as f64 / rays,
                counting_s
            );
        }
        eprintln!("wrote {}", args.output.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn clap_definition_is_consistent() {
        Args::command().debug_assert();
    }

    #[test]
    fn size_rules() {
        assert_eq!(image_size(None, None, None), Ok((1024, 1024)));
        assert_eq!(image_size(None, None, Some((320, 240))), Ok((320, 240)));
        assert_eq!(
            image_size(Some(640), None, Some((320, 240))),
            Ok((640, 480))
        );
        assert_eq!(
            image_size(None, Some(120), Some((320, 240))),
            Ok((160, 120))
        );
        assert_eq!(
            image_size(Some(10), Some(20), Some((320, 240))),
            Ok((10, 20))
        );
        assert_eq!(image_size(Some(100), None, None), Ok((100, 100)));
        assert_eq!(image_size(Some(1), None, Some((1000, 1))), Ok((1, 1)));
        assert!(image_size(None, None, Some((40000, 10))).is_err());
        assert!(image_size(Some(16384), None, Some((1, 2))).is_err());
        // A zero scene resolution is ignored.
        assert_eq!(image_size(None, None, Some((0, 5))), Ok((1024, 1024)));
        // The total is capped too: each edge may reach the limit, not both.
        assert_eq!(image_size(Some(16384), Some(8192), None), Ok((16384, 8192)));
        let e = image_size(Some(16384), Some(16384), None).unwrap_err();
        assert!(e.contains("268435456 pixels"), "{e}");
        assert!(image_size(None, None, Some((16384, 16384))).is_err());
        assert!(image_size(None, Some(16384), Some((1, 1))).is_err());
    }

    #[test]
    fn camera_and_light_arguments() {
        let c = parse_camera("1, 2,3,0,0,0,0,1,0,45").unwrap();
        assert_eq!(c.from, DVec3::new(1.0, 2.0, 3.0));
        assert_eq!((c.at, c.up, c.fov_y_deg), (DVec3::ZERO, DVec3::Y, 45.0));
        for (bad, says) in [
            ("1,2,3", "3 numbers given"),
            ("1,2,3,0,0,0,0,1,0,45,7", "11 numbers"),
            ("1,2,x,0,0,0,0,1,0,45", "'x' is not a finite number"),
            ("1,2,3,0,0,0,0,1,0,inf", "not a finite number"),
            ("1,1,1,1,1,1,0,1,0,45", "same point"),
            ("0,0,1,0,0,0,0,0,0,45", "up vector is zero"),
            ("0,0,1,0,0,0,0,1,0,180", "between 0 and 180"),
            ("0,0,1,0,0,0,0,1,0,0", "between 0 and 180"),
        ] {
            let e = parse_camera(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
        assert!(parse_camera("1,2").unwrap_err().contains("expected 10"));

        assert_eq!(
            parse_light("-1,2,3").unwrap(),
            LightArg {
                position: DVec3::new(-1.0, 2.0, 3.0),
                color: None
            }
        );
        assert_eq!(
            parse_light("0,0,0,1,0.5,0").unwrap().color,
            Some(Vec3::new(1.0, 0.5, 0.0))
        );
        for bad in ["1,2", "1,2,3,4", "1,2,3,1,1,-1", "1,nan,3", ""] {
            let e = parse_light(bad).unwrap_err();
            assert!(e.contains("expected x,y,z"), "{bad}: {e}");
        }

        // Negative numbers are values, not flags; lights repeat.
        let a = Args::try_parse_from([
            "render",
            "m.obj",
            "--camera",
            "-1,-2,-3,0,0,0,0,1,0,30",
            "--light",
            "-5,5,5",
            "--light",
            "1,1,1,0,0,1",
            "--allow-outside-uris",
        ])
        .unwrap();
        assert_eq!(a.camera.unwrap().from, DVec3::new(-1.0, -2.0, -3.0));
        assert_eq!(a.light.len(), 2);
        assert_eq!(a.light[1].color, Some(Vec3::Z));
        assert!(a.allow_outside_uris);
        let a = Args::try_parse_from(["render", "m.obj"]).unwrap();
        assert!(a.camera.is_none() && a.light.is_empty() && !a.allow_outside_uris);
    }

    #[test]
    fn a_refused_uri_suggests_the_flag_on_one_line() {
        let e = scene::LoadError::OutsideUri {
            path: PathBuf::from("m/a.gltf"),
            element: "buffer 0".into(),
            uri: "../x\n.bin".into(),
        };
        let m = load_message(&e);
        assert!(m.starts_with("m/a.gltf: buffer 0: "), "{m}");
        assert!(m.contains("--allow-outside-uris"), "{m}");
        let e = scene::LoadError::Element {
            path: PathBuf::from("b.glb"),
            element: "node 1".into(),
            message: "two\nlines".into(),
        };
        assert_eq!(load_message(&e), "b.glb: node 1: two lines");
    }

    #[test]
    fn arguments_are_validated() {
        let parse = |a: &[&str]| Args::try_parse_from([&["render", "s.nff"], a].concat());
        assert!(parse(&[]).is_ok());
        let a = parse(&[]).unwrap();
        assert_eq!((a.depth, a.ambient, a.accel), (3, 0.0, AccelKind::Kd));
        assert_eq!(a.kd_build, accel::KdBuild::default());
        assert_eq!(a.accel_params(), Ok(AccelParams::default()));
        let bad_ct = parse(&["--ct", "0"]).unwrap().accel_params().unwrap_err();
        assert!(bad_ct.to_string().contains("C_T"), "{bad_ct}");
        for (name, kind) in [
            ("none", AccelKind::None),
            ("bsp", AccelKind::Bsp),
            ("kd", AccelKind::Kd),
        ] {
            assert_eq!(parse(&["--accel", name]).unwrap().accel, kind);
        }
        assert_eq!(a.output, PathBuf::from("out.png"));
        assert!(parse(&["--width", "0"]).is_err());
        assert!(parse(&["--height", "-3"]).is_err());
        assert!(parse(&["--depth", "1000"]).is_err());
        assert!(parse(&["--ambient", "NaN"]).is_err());
        assert!(parse(&["--ambient", "inf"]).is_err());
        assert!(parse(&["--ambient", "-1"]).is_err());
        assert!(parse(&["--accel", "octree"]).is_err());
        assert!(parse(&["--threads", "0"]).is_err());
        assert!(parse(&["--spp", "0"]).is_err());
        assert!(parse(&["--spp", "5000"]).is_err());
        assert_eq!(parse(&["--spp", "16"]).unwrap().spp, 16);
        assert_eq!(a.spp, 1);
        assert_eq!(a.precision, Precision::F32);
        assert_eq!(
            parse(&["--precision", "f64"]).unwrap().precision,
            Precision::F64
        );
        assert!(parse(&["--precision", "f16"]).is_err());
        assert!(parse(&["--ambient", "0.1", "--depth", "0", "--linear-png"]).is_ok());
    }
}
