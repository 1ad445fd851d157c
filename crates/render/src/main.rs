//! The sahara command line: arguments, progress, output files, statistics.
//!
//! `render SCENE [-o OUT.png|OUT.exr] [--accel KIND] [--width W] [--height H] [--depth D]
//! [--ambient K] [--threads N] [--linear-png] [--stats FILE.json] [--quiet]`
//!
//! Exit status: 0 on success; 2 for bad arguments and for scenes that cannot be loaded (one
//! line on stderr naming the file, the line and what was expected; no image is written); 1 for
//! other failures (output not writable, render cancelled).

mod output;
mod stats;

use accel::{Accel, AccelKind, AccelParams, BspParams, KdParams};
use anyhow::{anyhow, Context};
use clap::Parser;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use output::Format;
use shade::{Camera, Control, Settings, World};
use stats::{AccelSection, RenderSection, SceneSection, StatsFile};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// The accelerator used when `--accel` is not given (parsed by `AccelKind::from_str`).
const DEFAULT_ACCEL: &str = "kd";
/// Image size when neither the command line nor the scene gives one.
const DEFAULT_SIZE: (u32, u32) = (1024, 1024);
/// The largest image edge accepted (a 16384² film takes 3 GiB).
const MAX_SIZE: u32 = 16384;
/// The largest `--depth`: mirror bounces recurse on the stack.
const MAX_DEPTH: u32 = 64;

/// Render a scene with sahara's Whitted ray tracer.
#[derive(Debug, Parser)]
#[command(name = "render", version, about)]
struct Args {
    /// Scene file (.nff).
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
    #[arg(long, default_value_t = accel::KdParams::default().c_t, value_parser = parse_cost)]
    ct: f32,
    /// kd-tree: cost of an intersection test (C_I in the SAH).
    #[arg(long, default_value_t = accel::KdParams::default().c_i, value_parser = parse_cost)]
    ci: f32,
    /// kd-tree: fraction of the cost taken off splits that cut off empty space (0 = the
    /// paper's cost).
    #[arg(long, default_value_t = accel::KdParams::default().empty_bonus, value_parser = parse_bonus)]
    empty_bonus: f32,
    /// Image width [default: the scene's, else 1024; with --height only, the scene's aspect].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SIZE as i64))]
    width: Option<u32>,
    /// Image height [default: the scene's, else 1024; with --width only, the scene's aspect].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SIZE as i64))]
    height: Option<u32>,
    /// Mirror bounces after the primary ray.
    #[arg(long, default_value_t = shade::DEFAULT_MAX_DEPTH,
          value_parser = clap::value_parser!(u32).range(0..=MAX_DEPTH as i64))]
    depth: u32,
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

fn parse_ambient(s: &str) -> Result<f32, String> {
    let k: f32 = s.parse().map_err(|e| format!("{e}"))?;
    if k.is_finite() && k >= 0.0 {
        Ok(k)
    } else {
        Err(format!("{s} is not a finite number >= 0"))
    }
}

fn parse_cost(s: &str) -> Result<f32, String> {
    let c: f32 = s.parse().map_err(|e| format!("{e}"))?;
    if c.is_finite() && c > 0.0 {
        Ok(c)
    } else {
        Err(format!("{s} is not a finite number > 0"))
    }
}

fn parse_bonus(s: &str) -> Result<f32, String> {
    let b: f32 = s.parse().map_err(|e| format!("{e}"))?;
    if (0.0..1.0).contains(&b) {
        Ok(b)
    } else {
        Err(format!("{s} is not in [0, 1)"))
    }
}

impl Args {
    /// The tree options given on the command line.
    fn accel_params(&self) -> AccelParams {
        AccelParams {
            bsp: BspParams {
                max_depth: self.max_depth,
                min_prims: self.min_prims,
            },
            kd: KdParams {
                c_t: self.ct,
                c_i: self.ci,
                empty_bonus: self.empty_bonus,
                max_depth: self.max_depth,
            },
        }
    }
}

/// The image size: both given, or one given and the other from the scene's aspect, or the
/// scene's resolution, or [`DEFAULT_SIZE`]; an error when an edge exceeds [`MAX_SIZE`].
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
    Ok((w as u32, h as u32))
}

/// A failure and the exit status it maps to.
enum Failure {
    /// Bad arguments or an unloadable scene: status 2.
    Input(anyhow::Error),
    /// Anything else: status 1.
    Other(anyhow::Error),
}

/// The accelerator's structure figures for the stats file (none for brute force).
fn tree_figures(accel: &Accel) -> serde_json::Map<String, serde_json::Value> {
    let mut m = serde_json::Map::new();
    if accel.tree().is_some() {
        let t = accel.stats();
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

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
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
    // Check what can be checked before any work.
    let format = Format::from_path(&args.output).map_err(Failure::Input)?;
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
    let scene = scene::load(&args.scene).map_err(|e| {
        spinner.finish_and_clear();
        Failure::Input(anyhow!("{e}"))
    })?;
    let load_s = t_load.elapsed().as_secs_f64();
    if !args.quiet {
        for w in &scene.warnings {
            spinner.suspend(|| eprintln!("warning: {}: {w}", args.scene.display()));
        }
    }
    let setup = || -> anyhow::Result<(World, u32, u32, Camera)> {
        let world = World::new(&scene).map_err(|e| anyhow!("{}: {e}", args.scene.display()))?;
        let (width, height) =
            image_size(args.width, args.height, scene.resolution).map_err(|e| anyhow!(e))?;
        let camera = Camera::for_scene(scene.camera.as_ref(), &world.bounding_box(), width, height)
            .map_err(|e| anyhow!("{}: {e}", args.scene.display()))?;
        Ok((world, width, height, camera))
    };
    let (mut world, width, height, camera) = setup().map_err(|e| {
        spinner.finish_and_clear();
        Failure::Input(e)
    })?;
    if world.lights().is_empty() {
        // An unlit scene (OBJ and glTF files bring none) would render black.
        world.add_light(camera.origin(), None);
        if !args.quiet {
            spinner.suspend(|| {
                eprintln!(
                    "warning: {}: the scene has no lights: added a white headlight at the camera",
                    args.scene.display()
                )
            });
        }
    }

    spinner.set_message(format!("building {}", args.accel));
    let t_build = Instant::now();
    let accel = Accel::build_with(args.accel, &world, &args.accel_params());
    let build_s = t_build.elapsed().as_secs_f64();
    spinner.finish_and_clear();

    let settings = Settings {
        max_depth: args.depth,
        ambient: args.ambient,
        count_work: args.stats.is_some(),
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
    // Set by nothing yet: the hook for a later Ctrl-C handler.
    let cancel = AtomicBool::new(false);
    let t_render = Instant::now();
    let rendered = shade::render(
        &world,
        &accel,
        &camera,
        &settings,
        Control {
            progress: Some(&progress),
            cancel: Some(&cancel),
        },
    );
    let render_s = t_render.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let rendered = rendered.map_err(|e| Failure::Other(e.into()))?;

    output::write(&rendered.film, &args.output, format, args.linear_png).map_err(Failure::Other)?;

    if let Some(path) = &args.stats {
        let doc = StatsFile {
            scene: SceneSection {
                triangles: world.triangle_count() as u64,
                spheres: world.sphere_count() as u64,
                lights: world.lights().len() as u64,
            },
            accel: AccelSection {
                kind: accel.kind().name().to_string(),
                build_seconds: build_s,
                extra: tree_figures(&accel),
            },
            render: RenderSection::new(render_s, width, height, &rendered.stats),
        };
        let text = serde_json::to_string_pretty(&doc)
            .context("cannot encode statistics")
            .map_err(Failure::Other)?;
        std::fs::write(path, text + "\n")
            .with_context(|| format!("{}: cannot write statistics", path.display()))
            .map_err(Failure::Other)?;
    }

    if !args.quiet {
        let s = &rendered.stats;
        eprintln!(
            "scene {}: {} triangles, {} spheres, {} lights (loaded in {:.3} s)",
            args.scene.display(),
            world.triangle_count(),
            world.sphere_count(),
            world.lights().len(),
            load_s
        );
        let shape = match accel.tree() {
            Some(_) => {
                let t = accel.stats();
                format!(
                    " ({} nodes, {} leaves, depth {}, {:.2} prims/leaf)",
                    t.nodes, t.leaves, t.max_depth, t.avg_leaf_prims
                )
            }
            None => String::new(),
        };
        eprintln!(
            "accel {}{shape}: built in {:.3} s",
            accel.kind().name(),
            build_s
        );
        eprintln!(
            "render {width}x{height}, depth {}, {} threads: {:.3} s",
            args.depth,
            rayon::current_num_threads(),
            render_s
        );
        eprintln!(
            "rays {} primary, {} shadow, {} reflection: {} total, {:.2} Mrays/s",
            s.rays.primary,
            s.rays.shadow,
            s.rays.reflection,
            s.rays.total(),
            s.rays.total() as f64 / render_s.max(1e-9) / 1e6
        );
        if settings.count_work {
            let rays = s.rays.total().max(1) as f64;
            eprintln!(
                "work {} traversal steps, {} intersection tests ({:.2} N_TS, {:.2} N_IT per ray)",
                s.work.traversal_steps,
                s.work.intersection_tests,
                s.work.traversal_steps as f64 / rays,
                s.work.intersection_tests as f64 / rays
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
    }

    #[test]
    fn arguments_are_validated() {
        let parse = |a: &[&str]| Args::try_parse_from([&["render", "s.nff"], a].concat());
        assert!(parse(&[]).is_ok());
        let a = parse(&[]).unwrap();
        assert_eq!((a.depth, a.ambient, a.accel), (3, 0.0, AccelKind::Kd));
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
        assert!(parse(&["--ambient", "0.1", "--depth", "0", "--linear-png"]).is_ok());
    }
}
