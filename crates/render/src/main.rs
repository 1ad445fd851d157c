//! The sahara command line: arguments, progress, output files, statistics.
//!
//! `render SCENE.{nff,obj,gltf,glb} [-o OUT.png|OUT.exr] [--accel KIND] [--width W]
//! [--height H] [--camera FROM,AT,UP,FOV] [--light X,Y,Z[,R,G,B]]... [--allow-outside-uris]
//! [--precision f32|f64] [--spp N] [--depth D] [--ambient K] [--threads N] [--linear-png]
//! [--exposure EV]
//! [--stats FILE.json] [--aov LIST] [--quiet] [--crop X0,X1,Y0,Y1 | --pixel-bounds
//! X0,X1,Y0,Y1 | --tiles N --tile I] [--frames N --orbit DEGREES [--frame K]]
//! [--heatmap KIND[:MAX]=FILE.png]... [--display-server HOST:PORT]`, and
//! `render assemble -o OUT.exr|OUT.png [--stats OUT.json] [--linear-png] TILE.exr...`
//! ([`assemble`]), which puts the tiles of a frame rendered on several machines back together.
//!
//! Exit status: 0 on success; 2 for bad arguments and for scenes that cannot be loaded (one
//! line on stderr naming the file, the line or element and what was expected; no image is
//! written); 1 for other failures (output not writable); 130 when interrupted by Ctrl-C
//! (nothing written, previous files untouched).
//!
//! Outputs (the image and the `--stats` document) are written atomically
//! ([`atomic::AtomicFile`]): both are written to temporary files first, then renamed over the
//! targets.

mod assemble;
mod atomic;
mod cli;
mod cli_viz;
mod crop;
mod exposure;
mod exr_aov;
mod frames;
mod heatmap;
mod interrupt;
mod job;
mod output;
mod pipeline;
mod stats;
mod tev;

use accel::{AccelKind, TreeStats};
use anyhow::{anyhow, Context};
use atomic::AtomicFile;
use clap::Parser;
use cli::{image_size, precision_name, Args, Precision};
use frames::{Frame, Pattern};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use job::{Outcome, Stages, Stop};
use output::{Format, Placement};
use shade::{Control, Settings, Window};
use stats::{AccelSection, RenderSection, SceneSection, StatsFile, WindowSection};
use std::io::{IsTerminal, Write};
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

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
        self.bar.set_position(0);
        // From here on Ctrl-C cancels the render and the writes; the main thread cleans up.
        interrupt::set_cooperative(true);
        self.bar.reset_elapsed();
    }

    fn counting(&self) {
        self.bar.set_position(0);
        self.bar.reset_elapsed();
    }
}

/// Writes `film` and `aovs` (the pixels of `at.window`) to `path` in `format` and, with `stats`, the
/// statistics document beside it (`identity`: the EXR's [`output::IDENTITY`] attribute); both
/// through temporary files renamed over their targets
/// once both are written, so a failure leaves both previous files as they were.
fn write_outputs<S: serde::Serialize>(
    path: &Path,
    (film, aovs): (&shade::Film, &shade::Aovs),
    at: &Placement,
    format: Format,
    linear_png: bool,
    identity: Option<&str>,
    stats: Option<(&Path, &S)>,
) -> anyhow::Result<()> {
    let image_file = (|| -> anyhow::Result<AtomicFile> {
        let mut f = AtomicFile::create(path)?;
        output::write_with_aovs(film, aovs, at, &mut f, format, linear_png, identity)?;
        Ok(f)
    })()
    .with_context(|| format!("{}: cannot write {}", path.display(), format.name()))?;
    let mut stats_file = None;
    if let Some((stats_path, doc)) = stats {
        let f = (|| -> anyhow::Result<AtomicFile> {
            let text = serde_json::to_string_pretty(doc).context("cannot encode statistics")?;
            let mut f = AtomicFile::create(stats_path)?;
            f.write_all(text.as_bytes())?;
            f.write_all(b"\n")?;
            Ok(f)
        })()
        .with_context(|| format!("{}: cannot write statistics", stats_path.display()))?;
        stats_file = Some((stats_path, f));
    }
    image_file
        .commit()
        .with_context(|| format!("{}: cannot write {}", path.display(), format.name()))?;
    if let Some((stats_path, f)) = stats_file {
        f.commit()
            .with_context(|| format!("{}: cannot write statistics", stats_path.display()))?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let argv: Vec<std::ffi::OsString> = std::env::args_os().collect();
    let result = if argv.get(1).is_some_and(|a| a == "assemble") {
        let args = assemble::AssembleArgs::parse_from(
            std::iter::once(std::ffi::OsString::from("render assemble")).chain(argv[2..].to_vec()),
        );
        assemble::run(&args)
    } else {
        run(&Args::parse_from(argv))
    };
    match result {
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
    let input = |e: String| Failure::Input(anyhow!(e));
    let params = args
        .accel_params()
        .map_err(|e| Failure::Input(anyhow!("{e}")))?;
    // Check what can be checked before any work.
    let format = Format::from_path(&args.output).map_err(Failure::Input)?;
    if let (Some(aovs), Format::Png) = (args.aov, format) {
        return Err(input(format!(
            "{}: --aov {aovs} writes extra channels, which a PNG cannot hold: use an .exr output",
            args.output.display()
        )));
    }
    let region = args.region().map_err(input)?;
    args.check_frame().map_err(input)?;
    let frame_list = frames::frames_to_render(args.frames, args.orbit.unwrap_or(0.0), args.frame);
    let output = Pattern::parse(&args.output).map_err(input)?;
    let stats_names = args
        .stats
        .as_deref()
        .map(Pattern::parse)
        .transpose()
        .map_err(input)?;
    frames::check_names(&output, stats_names.as_ref(), args.frames, frame_list.len())
        .map_err(input)?;
    let heatmaps = args
        .viz
        .check_heatmaps(&args.output, args.frames, frame_list.len())
        .map_err(input)?;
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
    // The scene file's size and hash, for the EXR identity: one more read of the file alone
    // (not of an OBJ's .mtl or a glTF's buffers), cheap beside loading it.
    let scene_digest = if format == Format::Exr {
        let bytes = std::fs::read(&args.scene).map_err(|e| {
            spinner.finish_and_clear();
            Failure::Input(anyhow!(
                "{}: cannot read the scene ({e})",
                args.scene.display()
            ))
        })?;
        (bytes.len() as u64, fnv1a64(&bytes))
    } else {
        (0, 0)
    };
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
            .map(|l| scene::Light::whitted(l.position, l.color))
            .collect();
    }
    // The size first: nothing of that size is allocated before it is checked.
    let (width, height) = image_size(args.width, args.height, scene.resolution).map_err(|e| {
        spinner.finish_and_clear();
        Failure::Input(anyhow!(e))
    })?;
    let window = region.window(width, height).map_err(|e| {
        spinner.finish_and_clear();
        Failure::Input(anyhow!(e))
    })?;
    let cropped = window != Window::full(width, height);
    if cropped && format == Format::Png && !args.quiet {
        spinner.suspend(|| {
            eprintln!(
                "warning: {}: a PNG of a window holds the window's pixels alone; only EXR tiles \
                 (-o TILE.exr) can be put together with `render assemble`",
                args.output.display()
            )
        });
    }
    let mut settings = Settings {
        max_depth: args.depth,
        ambient: args.ambient,
        spp: args.spp,
        aovs: args.aov.unwrap_or_default(),
        ..Settings::default()
    };
    // A heatmap's count is recorded whether or not --aov lists it.
    for k in args.viz.counts_needed() {
        settings.aovs.insert(k.aov());
    }
    let tiles = settings.window_tile_count(&window);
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
    let warn_preview = |w: String| {
        if !args.quiet {
            spinner.suspend(|| bar.suspend(|| eprintln!("warning: {w}")));
        }
    };
    let stream =
        args.viz.display_server.as_deref().and_then(|address| {
            match tev::Preview::connect(address) {
                Ok(p) => Some(
                    tev::TileStream::new(
                        p,
                        (width, height),
                        frame_list
                            .iter()
                            .map(|f| tev::image_name(&output.path(f.index)))
                            .collect(),
                        tev::channels(settings.aovs),
                        &warn_preview,
                    )
                    .with_rgb_scale(exposure::factor(args.exposure)),
                ),
                Err(w) => {
                    warn_preview(w);
                    None
                }
            }
        });
    let on_tile = |t: &shade::TileDone<'_>| {
        if let Some(s) = &stream {
            s.on_tile(t);
        }
    };
    let control = Control {
        progress: Some(&progress),
        cancel: Some(interrupt::flag()),
        on_tile: stream
            .as_ref()
            .map(|_| &on_tile as &(dyn Fn(&shade::TileDone<'_>) + Sync)),
    };
    let job = pipeline::Job {
        width,
        height,
        kind: args.accel,
        params: &params,
        settings: &settings,
        count_work: args.stats.is_some(),
        window,
        frames: &frame_list,
    };
    let placement = Placement {
        image: (width, height),
        window,
    };
    let mut warned_headlight = false;
    let mut each = |mut outcome: Outcome| -> anyhow::Result<()> {
        bar.finish_and_clear();
        spinner.finish_and_clear();
        if outcome.added_headlight && !args.quiet && !warned_headlight {
            warned_headlight = true;
            eprintln!(
                "warning: {}: the scene has no lights: added a white headlight at the camera",
                args.scene.display()
            );
        }
        let path = output.path(outcome.frame.index);
        let stats_path = stats_names.as_ref().map(|p| p.path(outcome.frame.index));
        let doc = stats_path
            .as_ref()
            .map(|_| stats_document(args, &outcome, (width, height), cropped.then_some(window)));
        let id = (format == Format::Exr)
            .then(|| identity(args, scene_digest, outcome.frame, (width, height)));
        let exposed = exposure::exposed(&outcome.rendered.film, args.exposure);
        // The counts recorded for heatmaps alone stay out of the image file.
        let heatmap_only =
            heatmap::split_off(&mut outcome.rendered.aovs, args.aov.unwrap_or_default());
        write_outputs(
            &path,
            (
                exposed.as_ref().unwrap_or(&outcome.rendered.film),
                &outcome.rendered.aovs,
            ),
            &placement,
            format,
            args.linear_png,
            id.as_deref(),
            stats_path.as_deref().zip(doc.as_ref()),
        )?;
        if let Some(s) = &stream {
            s.next_frame();
        }
        let mut wrote_heatmaps = Vec::new();
        for h in &heatmaps {
            let hp = h.name.path(outcome.frame.index);
            let top = (|| -> anyhow::Result<f64> {
                let mut f = AtomicFile::create(&hp)?;
                let top = heatmap::write(&h.arg, [&outcome.rendered.aovs, &heatmap_only], &mut f)?;
                f.commit()?;
                Ok(top)
            })()
            .with_context(|| format!("{}: cannot write the heatmap", hp.display()))?;
            wrote_heatmaps.push((hp, h.arg.kind, top));
        }
        if !args.quiet {
            summary(args, &outcome, (width, height), window, load_s, &path);
            for (hp, kind, top) in &wrote_heatmaps {
                eprintln!(
                    "wrote {} ({} heatmap, scale 0 to {top})",
                    hp.display(),
                    kind.name()
                );
            }
        }
        Ok(())
    };
    let outcome = match args.precision {
        Precision::F32 => pipeline::run::<shade::F32>(scene, &job, &stages, control, &mut each),
        Precision::F64 => pipeline::run::<shade::F64>(scene, &job, &stages, control, &mut each),
    };
    bar.finish_and_clear();
    spinner.finish_and_clear();
    outcome.map_err(|stop| match stop {
        Stop::Setup(e) => Failure::Input(anyhow!("{}: {e}", args.scene.display())),
        Stop::Cancelled(e) => Failure::Other(e.into()),
        Stop::Write(e) => Failure::Other(e),
    })
}

/// The 64-bit FNV-1a hash of `bytes` (Fowler, Noll, Vo): a cheap fingerprint, not a
/// cryptographic one.
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The identity of one frame's pixels, for the EXR's [`output::IDENTITY`] attribute: what
/// decides the pixels and nothing else, so that tiles of one frame agree (and the whole frame
/// rendered on one machine, which `render assemble` reproduces byte for byte) and tiles of
/// different frames or renders differ. In: the scene file's name, size and FNV-1a hash
/// (`digest`), the frame's number, the sequence's length and orbit, the image size, spp,
/// depth, precision, ambient, the `--camera` and `--light` overrides and a non-zero
/// `--exposure`. Out: the window or tile (tiles of one frame share the identity), the tree and
/// its parameters (none, bsp and kd give the same pixels), threads and output paths.
fn identity(args: &Args, digest: (u64, u64), frame: Frame, (width, height): (u32, u32)) -> String {
    let name = args
        .scene
        .file_name()
        .map(|n| n.to_string_lossy().escape_default().to_string())
        .unwrap_or_default();
    let frame = match (frame.index, args.frames) {
        (Some(k), Some(n)) => format!("{k}/{n} orbit={:?}", args.orbit.unwrap_or(0.0)),
        _ => "-".to_string(),
    };
    let precision = precision_name(args.precision);
    let mut s = format!(
        "scene={name} bytes={} fnv1a64={:016x} frame={frame} width={width} height={height} \
         spp={} depth={} precision={precision} ambient={:?}",
        digest.0, digest.1, args.spp, args.depth, args.ambient
    );
    if let Some(c) = &args.camera {
        s.push_str(&format!(" camera={c:?}"));
    }
    for l in &args.light {
        s.push_str(&format!(" light={l:?}"));
    }
    if args.exposure != 0.0 {
        s.push_str(&format!(" exposure={:?}", args.exposure));
    }
    s
}

/// The `--stats` document of one frame (`window`: the pixels rendered, when not all).
fn stats_document(args: &Args, o: &Outcome, size: (u32, u32), window: Option<Window>) -> StatsFile {
    let mut render = RenderSection::new(
        (o.render_seconds, o.counting_seconds.unwrap_or(0.0)),
        size,
        args.spp,
        &o.rendered.stats,
    );
    render.window = window.map(|w| WindowSection {
        x0: w.x0,
        x1: w.x1,
        y0: w.y0,
        y1: w.y1,
    });
    render.frame = o.frame.index;
    render.pixel_counts = o.pixel_work.map(stats::PixelCounts::new);
    StatsFile {
        scene: SceneSection {
            triangles: o.triangles as u64,
            spheres: o.spheres as u64,
            lights: o.lights as u64,
        },
        accel: AccelSection {
            kind: o.kind.name().to_string(),
            build_seconds: o.build_seconds,
            extra: tree_figures(o.tree.as_ref()),
        },
        precision: precision_name(args.precision).to_string(),
        render,
        memory: o.memory.clone(),
    }
}

/// The summary on stderr after a frame is written.
fn summary(
    args: &Args,
    o: &Outcome,
    (width, height): (u32, u32),
    window: Window,
    load_s: f64,
    path: &Path,
) {
    let s = &o.rendered.stats;
    let mem = &o.memory;
    let render_s = o.render_seconds;
    eprintln!(
        "scene {}: {} triangles, {} spheres, {} lights (loaded in {:.3} s)",
        args.scene.display(),
        o.triangles,
        o.spheres,
        o.lights,
        load_s
    );
    let shape = match &o.tree {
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
        o.kind.name(),
        o.build_seconds,
        precision_name(args.precision),
        (mem.primitive_bytes + mem.shading_bytes + mem.accel_bytes) as f64 / 1e6,
        mem.bytes_per_primitive
    );
    let part = if window == Window::full(width, height) {
        String::new()
    } else {
        format!(" (pixels {window})")
    };
    let frame = match o.frame.index {
        Some(k) => format!(", frame {k} ({} degrees)", o.frame.degrees),
        None => String::new(),
    };
    eprintln!(
        "render {width}x{height}{part}{frame}, {} spp, depth {}, {} threads: {:.3} s",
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
    eprintln!(
        "hits {} primary, {} shadow, {} reflection, {} refraction",
        s.hits.primary, s.hits.shadow, s.hits.reflection, s.hits.refraction
    );
    if let Some((w, rays)) = o.pixel_work {
        eprintln!(
            "per-pixel counts (the render's own packets, the --aov channels): {} traversal \
             steps, {} intersection tests, {rays} rays",
            w.traversal_steps, w.intersection_tests
        );
    }
    if let Some(counting_s) = o.counting_seconds {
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
    eprintln!("wrote {}", path.display());
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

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
}
