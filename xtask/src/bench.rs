//! `cargo xtask bench [--quick] [--scenes ships,tree,balls] [--accels bsp,kd,none] [--repeats N]`:
//! the paper's Table 2, measured.
//!
//! For each scene (generated in memory by [`sahara::spd`]; parsing is not part of Table 2) and
//! each accelerator: the build time, the render time and their total at 1024x1024 with
//! reflections to depth 3 and shadows, the median and the min–max spread of `--repeats` runs
//! (each run builds the accelerator afresh and renders; the runs of the accelerators of a scene
//! are interleaved so that drift of the shared machine hits them alike). Timed runs are
//! `shade::render`; the traversal steps and intersection tests (N_TS, N_IT) come from one
//! separate counted pass (`shade::count_work`) over the same pixels.
//!
//! Rendering goes through the library as the `render` command does: `World::new`,
//! `Camera::for_scene`, `Accel::build_with` with the default parameters, `shade::render`.
//! `none` (brute force) on tree and balls would take hours: there it traces every
//! `--none-every`-th row only (default 64, in the middle of each band) through the same
//! integrator, `shade::Whitted::trace` ([`rows`]), and the render time is the time of those rows
//! times `height / rows`, marked "est.". Ships is rendered in full with `none`.
//!
//! Before it reports anything the bench checks, and fails unless, every accelerator made the
//! same image bit for bit (bsp and kd over the whole film; `none` on the sampled rows when it
//! is estimated, against the other films' rows) with the same rays of each kind, and that the
//! counted pass saw the same rays as the timed runs.
//!
//! Output: Markdown on stdout and in `target/bench/table2.md`, the records in
//! `target/bench/table2.json` (`table2-quick.*` for `--quick`, so that CI does not overwrite a
//! full run).

pub(crate) mod report;
mod rows;

use anyhow::{anyhow, bail, ensure, Context, Result};
use report::{Machine, Rays, Record, Report, SceneInfo, Spread, TreeFigures, PAPER_TABLE2};
use sahara::accel::{Accel, AccelKind, AccelParams, NoCount, RayCounts};
use sahara::geometry::Vec3;
use sahara::scene::Scene;
use sahara::shade::{self, Camera, Control, Film, RenderStats, Settings, World};
use sahara::spd;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The paper's image edge.
const FULL_SIZE: u32 = 1024;
/// `--quick`'s image edge.
const QUICK_SIZE: u32 = 128;
/// `--quick`'s size factors: tree(8) has 511 branches (22486 triangles), balls(4) 7381
/// spheres.
const QUICK_TREE: u32 = 8;
const QUICK_BALLS: u32 = 4;
/// `none` on tree and balls traces every this many rows (16 rows of 1024; 16 of 128 in quick
/// mode).
const FULL_NONE_EVERY: u32 = 64;
const QUICK_NONE_EVERY: u32 = 8;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Small scenes (tree(8), balls(4), ships) at 128x128: the whole machinery in seconds, for
    /// CI; writes target/bench/table2-quick.{md,json}.
    #[arg(long)]
    quick: bool,
    /// Scenes, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![SceneName::Ships, SceneName::Tree, SceneName::Balls])]
    scenes: Vec<SceneName>,
    /// Accelerators, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![AccelKind::Bsp, AccelKind::Kd, AccelKind::None])]
    accels: Vec<AccelKind>,
    /// Timed runs per scene and accelerator; the median and the min–max are reported.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    repeats: u32,
    /// Image edge in pixels [default: 1024, 128 with --quick].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    size: Option<u32>,
    /// `none` on tree and balls traces every N-th row and extrapolates (1: render in full)
    /// [default: 64, 8 with --quick].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    none_every: Option<u32>,
    /// Worker threads [default: one per core].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// Output directory [default: target/bench in the workspace root].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Measure nothing: print the Markdown of a saved run's JSON and write it beside it (same
    /// name, .md).
    #[arg(long, value_name = "FILE.json", conflicts_with_all = ["quick", "scenes", "accels", "repeats", "size", "none_every", "threads", "out", "peers"])]
    from_json: Option<PathBuf>,
    /// Also run the peer renderers of ../shared/peers (POV-Ray, Embree) and sahara's `render`
    /// binary on the same NFF files, interleaved with the runs: adds the peer table (build,
    /// render, total, peak memory, ratios, image differences) and a bar chart of the render
    /// times. A peer that is not installed is left out with a hint.
    #[arg(long)]
    peers: bool,
    /// Where nff2pov.py and build_embree.sh are [default: ../shared/peers beside the workspace].
    #[arg(long, value_name = "DIR", requires = "peers")]
    peers_dir: Option<PathBuf>,
    /// The Embree peer [default: $EMBREE_BIN, else /tmp/peers_bin/embree_whitted].
    #[arg(long, value_name = "FILE", requires = "peers")]
    embree_bin: Option<PathBuf>,
    /// sahara's `render` binary for the peer runs [default: `cargo build --release -p render`].
    #[arg(long, value_name = "FILE", requires = "peers")]
    render_bin: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SceneName {
    Ships,
    Tree,
    Balls,
}

impl std::fmt::Display for SceneName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl SceneName {
    fn name(self) -> &'static str {
        match self {
            SceneName::Ships => "ships",
            SceneName::Tree => "tree",
            SceneName::Balls => "balls",
        }
    }
}

/// A scene to benchmark: which, at what size factor (ignored for ships).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SceneSpec {
    pub name: SceneName,
    pub size_factor: u32,
}

impl SceneSpec {
    /// The scene of Table 1.
    pub fn paper(name: SceneName) -> SceneSpec {
        let size_factor = match name {
            SceneName::Ships => 0,
            SceneName::Tree => spd::TREE_SIZE_FACTOR,
            SceneName::Balls => spd::BALLS_SIZE_FACTOR,
        };
        SceneSpec { name, size_factor }
    }

    pub fn generate(&self) -> Scene {
        match self.name {
            SceneName::Ships => spd::ships(),
            SceneName::Tree => spd::tree(self.size_factor),
            SceneName::Balls => spd::balls(self.size_factor),
        }
    }

    fn generator(&self) -> String {
        match self.name {
            SceneName::Ships => "ships()".to_string(),
            n => format!("{}({})", n.name(), self.size_factor),
        }
    }

    pub(crate) fn is_paper_size(&self) -> bool {
        *self == SceneSpec::paper(self.name)
    }
}

/// Everything a bench run needs; [`Args`] resolved.
#[derive(Clone, Debug)]
pub struct Config {
    pub mode: String,
    pub scenes: Vec<SceneSpec>,
    pub accels: Vec<AccelKind>,
    pub width: u32,
    pub height: u32,
    pub depth: u32,
    pub repeats: u32,
    /// `none` on scenes other than ships traces every this many rows (1: in full).
    pub none_every: u32,
    /// Progress lines on stderr.
    pub verbose: bool,
}

impl Config {
    fn from_args(args: &Args) -> Result<Config> {
        ensure!(!args.scenes.is_empty(), "no scenes given");
        ensure!(!args.accels.is_empty(), "no accelerators given");
        let mut scenes = Vec::new();
        for &name in &args.scenes {
            let mut spec = SceneSpec::paper(name);
            if args.quick {
                spec.size_factor = match name {
                    SceneName::Ships => 0,
                    SceneName::Tree => QUICK_TREE,
                    SceneName::Balls => QUICK_BALLS,
                };
            }
            if !scenes.contains(&spec) {
                scenes.push(spec);
            }
        }
        let mut accels = Vec::new();
        for &a in &args.accels {
            if !accels.contains(&a) {
                accels.push(a);
            }
        }
        let default_size = if args.quick { QUICK_SIZE } else { FULL_SIZE };
        let size = args.size.unwrap_or(default_size);
        let default_every = if args.quick {
            QUICK_NONE_EVERY
        } else {
            FULL_NONE_EVERY
        };
        let all_scenes = args.scenes.len() == 3 && accels.len() == 3;
        let mode = if args.quick && all_scenes && size == QUICK_SIZE && args.none_every.is_none() {
            "quick"
        } else if !args.quick
            && all_scenes
            && size == FULL_SIZE
            && args.none_every.is_none()
            && args.repeats >= 3
        {
            "full"
        } else {
            "custom"
        };
        Ok(Config {
            mode: mode.to_string(),
            scenes,
            accels,
            width: size,
            height: size,
            depth: shade::DEFAULT_MAX_DEPTH,
            repeats: args.repeats,
            none_every: args.none_every.unwrap_or(default_every),
            verbose: true,
        })
    }
}

pub fn run(args: &Args) -> Result<()> {
    if let Some(path) = &args.from_json {
        return reprint(path);
    }
    let config = Config::from_args(args)?;
    if cfg!(debug_assertions) {
        eprintln!("warning: a debug build: run `cargo xtask bench` (release) for real figures");
    }
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = args.threads {
        pool = pool.num_threads(n as usize);
    }
    let pool = pool.build().context("cannot start the thread pool")?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| workspace_root().join("target").join("bench"));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let stem = if args.quick { "table2-quick" } else { "table2" };

    let mut peers = if args.peers {
        let job = crate::peers::Job {
            width: config.width,
            height: config.height,
            depth: config.depth,
            threads: pool.current_num_threads() as u32,
        };
        let accels: Vec<&str> = config.accels.iter().map(|a| a.name()).collect();
        let opts = crate::peers::Options {
            peers_dir: args.peers_dir.clone(),
            embree_bin: args.embree_bin.clone(),
            render_bin: args.render_bin.clone(),
        };
        let mut p = crate::peers::Peers::detect(&opts, &dir, job, &accels, config.verbose)?;
        p.prepare(&config.scenes)?;
        Some(p)
    } else {
        None
    };
    let mut report = pool.install(|| {
        measure_with(&config, &mut |spec, r| match peers.as_mut() {
            Some(p) => p.run_repeat(spec, r),
            None => Ok(()),
        })
    })?;
    if let Some(p) = &peers {
        report.peers = Some(p.report(&report, config.repeats)?);
    }
    let md = report.markdown();
    println!("{md}");

    let md_path = dir.join(format!("{stem}.md"));
    let json_path = dir.join(format!("{stem}.json"));
    std::fs::write(&md_path, &md).with_context(|| format!("cannot write {}", md_path.display()))?;
    let json = serde_json::to_string_pretty(&report).context("cannot encode the report")?;
    std::fs::write(&json_path, json + "\n")
        .with_context(|| format!("cannot write {}", json_path.display()))?;
    println!(
        "wrote {} and {} ({:.1} s in all)",
        md_path.display(),
        json_path.display(),
        report.bench_s
    );
    write_peer_outputs(&report, &json_path)?;
    Ok(())
}

/// Beside `json_path` (`table2.json`): the peer section alone (`table2-peers.md`, for the
/// README) and the chart (`table2-peers.png`), when the report has peers.
fn write_peer_outputs(report: &Report, json_path: &Path) -> Result<()> {
    let Some(peers) = &report.peers else {
        return Ok(());
    };
    let stem = json_path
        .file_stem()
        .map_or("table2".into(), |s| s.to_string_lossy().to_string());
    let png = json_path.with_file_name(format!("{stem}-peers.png"));
    let md = json_path.with_file_name(format!("{stem}-peers.md"));
    crate::chart::draw(peers, &png)?;
    let section = peers.markdown(&report.machine, Some("assets/docs/peers-render.png"));
    std::fs::write(&md, section).with_context(|| format!("cannot write {}", md.display()))?;
    println!(
        "wrote {} and {} (copy the chart to assets/docs/peers-render.png for the README)",
        md.display(),
        png.display()
    );
    Ok(())
}

/// Prints and writes the Markdown of the report saved in `path`.
fn reprint(path: &Path) -> Result<()> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let report: Report = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a bench report", path.display()))?;
    let md = report.markdown();
    println!("{md}");
    let md_path = path.with_extension("md");
    std::fs::write(&md_path, &md).with_context(|| format!("cannot write {}", md_path.display()))?;
    println!("wrote {}", md_path.display());
    write_peer_outputs(&report, path)?;
    Ok(())
}

/// The workspace root: the parent of this crate's manifest folder when it is still there, else
/// the current directory.
pub(crate) fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    match manifest.parent() {
        Some(root) if root.join("Cargo.toml").is_file() => root.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// What the timed runs of one accelerator on one scene produced.
struct Runs {
    kind: AccelKind,
    /// Rows traced (all rows when rendered in full).
    rows: Option<Vec<u32>>,
    build: Vec<f64>,
    /// Measured render (or sampled-rows) times.
    render: Vec<f64>,
    /// The image of the first run: the film, or the sampled rows' pixels.
    image: Option<Vec<Vec3>>,
    film: Option<Film>,
    stats: Option<RenderStats>,
    /// The accelerator of the last run, kept for the counted pass.
    accel: Option<Accel>,
}

/// Runs the bench on the current rayon pool.
#[cfg(test)]
pub fn measure(config: &Config) -> Result<Report> {
    measure_with(config, &mut |_, _| Ok(()))
}

/// [`measure`], calling `after_repeat(scene, r)` after the `r`-th timed runs (from 0) of every
/// accelerator on a scene: how the peers are interleaved with sahara's runs.
pub fn measure_with(
    config: &Config,
    after_repeat: &mut dyn FnMut(&SceneSpec, u32) -> Result<()>,
) -> Result<Report> {
    ensure!(config.repeats >= 1, "at least one run is needed");
    let start = Instant::now();
    let threads = rayon::current_num_threads() as u32;
    let load_before = load_average();
    // What is checked out when the runs start (the binary was built from it, or earlier).
    let git_commit = git_commit();
    let settings = Settings {
        max_depth: config.depth,
        ..Settings::default()
    };
    let say = |msg: String| {
        if config.verbose {
            eprintln!("{msg}");
        }
    };
    let mut scenes = Vec::new();
    let mut records = Vec::new();
    let mut notes = vec![
        format!(
            "Each run builds the accelerator afresh (default parameters, as `render` uses) and \
             renders with `shade::render` on {threads} threads; the runs of a scene's \
             accelerators are interleaved. Scenes are generated in memory by `sahara::spd` \
             (generation and parsing are not part of Table 2)."
        ),
        "Timed runs are `shade::render`; rays, N_TS and N_IT per ray come from a separate \
         counted pass (`shade::count_work`) over the same pixels."
            .to_string(),
        "Total: the median over the runs of build + render.".to_string(),
    ];

    for spec in &config.scenes {
        let name = spec.name.name();
        let t = Instant::now();
        let scene = spec.generate();
        let generate_s = t.elapsed().as_secs_f64();
        let world = World::new(&scene).map_err(|e| anyhow!("{name}: {e}"))?;
        ensure!(!world.lights().is_empty(), "{name} has no lights");
        let camera = Camera::for_scene(
            scene.camera.as_ref(),
            &world.bounding_box(),
            config.width,
            config.height,
        )
        .map_err(|e| anyhow!("{name}: {e}"))?;
        drop(scene);
        say(format!(
            "{}: {} triangles, {} spheres, {} lights (generated in {generate_s:.2} s)",
            spec.generator(),
            world.triangle_count(),
            world.sphere_count(),
            world.lights().len()
        ));
        let comparable = spec.is_paper_size()
            && config.width == FULL_SIZE
            && config.height == FULL_SIZE
            && config.depth == 3;
        scenes.push(SceneInfo {
            name: name.to_string(),
            generator: spec.generator(),
            comparable_to_paper: comparable,
            triangles: world.triangle_count() as u64,
            spheres: world.sphere_count() as u64,
            lights: world.lights().len() as u64,
            generate_s,
        });

        let sample = if spec.name != SceneName::Ships && config.none_every > 1 {
            Some(rows::sampled_rows(config.height, config.none_every))
        } else {
            None
        };
        let mut runs: Vec<Runs> = config
            .accels
            .iter()
            .map(|&kind| Runs {
                kind,
                rows: if kind == AccelKind::None {
                    sample.clone()
                } else {
                    None
                },
                build: Vec::new(),
                render: Vec::new(),
                image: None,
                film: None,
                stats: None,
                accel: None,
            })
            .collect();

        for r in 0..config.repeats {
            for run in &mut runs {
                let t = Instant::now();
                let accel = Accel::build_with(run.kind, &world, &AccelParams::default());
                let build_s = t.elapsed().as_secs_f64();
                let t = Instant::now();
                let (image, film, stats) = match &run.rows {
                    Some(rows) => {
                        let (px, stats) =
                            rows::trace_rows::<NoCount>(&world, &accel, &camera, &settings, rows);
                        (px, None, stats)
                    }
                    None => {
                        let out =
                            shade::render(&world, &accel, &camera, &settings, Control::default())
                                .map_err(|e| anyhow!("{name} {}: {e}", run.kind))?;
                        (Vec::new(), Some(out.film), out.stats)
                    }
                };
                let render_s = t.elapsed().as_secs_f64();
                say(format!(
                    "  {name} {:<4} run {}/{}: build {build_s:.3} s, render {render_s:.3} s{}",
                    run.kind,
                    r + 1,
                    config.repeats,
                    run.rows.as_ref().map_or(String::new(), |rows| format!(
                        " ({} of {} rows)",
                        rows.len(),
                        config.height
                    ))
                ));
                run.build.push(build_s);
                run.render.push(render_s);
                match &run.stats {
                    None => {
                        run.stats = Some(stats);
                        run.image = Some(image);
                        run.film = film;
                    }
                    Some(first) => ensure!(
                        first.rays == stats.rays && first.hits == stats.hits,
                        "{name} {}: run {} cast other rays than run 1 ({:?} against {:?})",
                        run.kind,
                        r + 1,
                        stats.rays,
                        first.rays
                    ),
                }
                if r + 1 == config.repeats {
                    run.accel = Some(accel);
                }
            }
            after_repeat(spec, r)?;
        }

        // The counted pass, over the same pixels as the timed runs.
        let mut work = Vec::new();
        for run in &runs {
            let accel = run.accel.as_ref().expect("the last run's accelerator");
            let t = Instant::now();
            let (image, stats) = match &run.rows {
                Some(rows) => {
                    rows::trace_rows::<RayCounts>(&world, accel, &camera, &settings, rows)
                }
                None => {
                    let out =
                        shade::count_work(&world, accel, &camera, &settings, Control::default())
                            .map_err(|e| anyhow!("{name} {}: {e}", run.kind))?;
                    (out.film.pixels().to_vec(), out.stats)
                }
            };
            say(format!(
                "  {name} {:<4} counted pass: {:.3} s",
                run.kind,
                t.elapsed().as_secs_f64()
            ));
            let timed = run.stats.expect("at least one run");
            ensure!(
                stats.rays == timed.rays && stats.hits == timed.hits,
                "{name} {}: the counted pass cast other rays ({:?}) than the timed runs ({:?})",
                run.kind,
                stats.rays,
                timed.rays
            );
            let timed_image = match &run.film {
                Some(f) => f.pixels(),
                None => run.image.as_deref().expect("the first run's image"),
            };
            if let Some(i) = rows::first_difference(&image, timed_image) {
                bail!(
                    "{name} {}: the counted pass made another image (first at pixel {i})",
                    run.kind
                );
            }
            work.push(stats.work);
        }

        check_images(name, &runs, &world, &camera, &settings, sample.as_deref())?;

        for (run, work) in runs.iter().zip(work) {
            let stats = run.stats.expect("at least one run");
            let (estimated, sampled_rows, row_stride, scale) = match &run.rows {
                Some(rows) => (
                    true,
                    rows.len() as u32,
                    config.none_every,
                    f64::from(config.height) / rows.len() as f64,
                ),
                None => (false, config.height, 1, 1.0),
            };
            let render: Vec<f64> = run.render.iter().map(|t| t * scale).collect();
            let totals: Vec<f64> = run.build.iter().zip(&render).map(|(b, r)| b + r).collect();
            let sampled = Spread::of(&run.render);
            let rays = Rays::from(stats.rays);
            let per_ray = |n: u64| n as f64 / rays.total.max(1) as f64;
            records.push(Record {
                scene: name.to_string(),
                accel: run.kind.name().to_string(),
                width: config.width,
                height: config.height,
                depth: config.depth,
                threads,
                repeats: config.repeats,
                build_s: Spread::of(&run.build),
                render_s: Spread::of(&render),
                total_s: Spread::of(&totals).median,
                estimated,
                sampled_rows,
                row_stride,
                sampled_render_s: sampled,
                rays,
                mrays_per_s: rays.total as f64 / sampled.median.max(1e-9) / 1e6,
                tree: run
                    .accel
                    .as_ref()
                    .map_or(TreeFigures::default(), |a| a.stats().into()),
                traversal_steps: work.traversal_steps,
                intersection_tests: work.intersection_tests,
                bytes_per_primitive: world
                    .bytes_per_primitive(run.accel.as_ref().map_or(0, |a| a.memory_bytes())),
                nts_per_ray: per_ray(work.traversal_steps),
                nit_per_ray: per_ray(work.intersection_tests),
            });
        }
        if let Some(rows) = &sample {
            if config.accels.contains(&AccelKind::None) {
                // How representative the sample is: its share of the rays against its share of
                // the rows (the full image's rays are known from a tree's render).
                let full = runs
                    .iter()
                    .find(|r| r.rows.is_none())
                    .and_then(|r| r.stats)
                    .map(|s| s.rays.total());
                let none = runs
                    .iter()
                    .find(|r| r.rows.is_some())
                    .and_then(|r| r.stats)
                    .map_or(0, |s| s.rays.total());
                let share = full.map_or(String::new(), |f| {
                    format!(
                        "; they hold {:.2} % of the image's rays",
                        100.0 * none as f64 / f.max(1) as f64
                    )
                });
                notes.push(format!(
                    "{name}, none: estimated (est.) from {} of {} rows (every {}th, starting at \
                     row {}: {:.2} % of the rows{share}): render time = time of those rows x \
                     {}/{}. Its rays, Mrays/s, N_TS and N_IT are those of the sampled rows.",
                    rows.len(),
                    config.height,
                    config.none_every,
                    rows[0],
                    100.0 * rows.len() as f64 / f64::from(config.height),
                    config.height,
                    rows.len()
                ));
            }
        }
    }
    let names: Vec<&str> = config.accels.iter().map(|a| a.name()).collect();
    let has_tree = config.accels.iter().any(|&a| a != AccelKind::None);
    let cross = if names.len() > 1 && has_tree {
        format!(
            "{} made the same image bit for bit with the same rays of each kind (none on its \
             sampled rows where estimated), and ",
            names.join(", ")
        )
    } else {
        String::new()
    };
    notes.push(format!(
        "Checked before reporting: {cross}the counted pass cast the same rays and made the same \
         image as the timed runs."
    ));
    Ok(Report {
        mode: config.mode.clone(),
        machine: Machine {
            threads,
            cores: std::thread::available_parallelism().map_or(0, |n| n.get() as u32),
            cpu: cpu_model(),
            date: utc_now(),
            load_before,
            load_after: load_average(),
            git_commit,
            debug_build: cfg!(debug_assertions),
        },
        scenes,
        records,
        paper: PAPER_TABLE2.to_vec(),
        notes,
        peers: None,
        bench_s: start.elapsed().as_secs_f64(),
    })
}

/// Fails unless every accelerator made the same image with the same rays: full films against
/// each other; the sampled rows of an estimated run against the same rows traced with a tree
/// (whose rows must in turn equal its film's).
fn check_images(
    name: &str,
    runs: &[Runs],
    world: &World,
    camera: &Camera,
    settings: &Settings,
    sample: Option<&[u32]>,
) -> Result<()> {
    let full: Vec<&Runs> = runs.iter().filter(|r| r.film.is_some()).collect();
    if let Some((first, rest)) = full.split_first() {
        let film = first.film.as_ref().expect("a film");
        let stats = first.stats.expect("stats");
        for other in rest {
            let f = other.film.as_ref().expect("a film");
            if let Some(i) = rows::first_difference(film.pixels(), f.pixels()) {
                let (x, y) = (i as u32 % film.width(), i as u32 / film.width());
                bail!(
                    "{name}: {} and {} made different images: pixel ({x}, {y}) is {:?} against {:?}",
                    first.kind,
                    other.kind,
                    film.get(x, y),
                    f.get(x, y)
                );
            }
            let o = other.stats.expect("stats");
            ensure!(
                o.rays == stats.rays && o.hits == stats.hits,
                "{name}: {} cast {:?} rays, {} {:?}",
                first.kind,
                stats.rays,
                other.kind,
                o.rays
            );
        }
    }
    let Some(rows) = sample else {
        return Ok(());
    };
    let Some(reference) = full.first() else {
        return Ok(());
    };
    let accel = reference
        .accel
        .as_ref()
        .expect("the last run's accelerator");
    let (pixels, stats) = rows::trace_rows::<NoCount>(world, accel, camera, settings, rows);
    let film_rows = rows::film_rows(reference.film.as_ref().expect("a film"), rows);
    if let Some(i) = rows::first_difference(&pixels, &film_rows) {
        bail!(
            "{name} {}: tracing the sampled rows gave another pixel than the render (pixel {} \
             of row {})",
            reference.kind,
            i % camera.width() as usize,
            rows[i / camera.width() as usize]
        );
    }
    for est in runs.iter().filter(|r| r.rows.is_some()) {
        let image = est.image.as_deref().expect("the first run's image");
        if let Some(i) = rows::first_difference(image, &pixels) {
            let (x, y) = (
                i % camera.width() as usize,
                rows[i / camera.width() as usize],
            );
            bail!(
                "{name}: {} and {} made different images: pixel ({x}, {y}) is {:?} against {:?}",
                est.kind,
                reference.kind,
                image[i],
                pixels[i]
            );
        }
        let s = est.stats.expect("stats");
        ensure!(
            s.rays == stats.rays && s.hits == stats.hits,
            "{name}: on the sampled rows {} cast {:?} rays, {} {:?}",
            est.kind,
            s.rays,
            reference.kind,
            stats.rays
        );
    }
    Ok(())
}

/// `/proc/loadavg`'s three averages (zeros where it cannot be read).
fn load_average() -> [f64; 3] {
    let text = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let mut v = text.split_whitespace().map(|s| s.parse().unwrap_or(0.0));
    [(); 3].map(|()| v.next().unwrap_or(0.0))
}

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".to_string())
}

/// The commit checked out, `+dirty` when tracked files have changes ("unknown" without git).
fn git_commit() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .arg("-C")
            .arg(workspace_root())
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match git(&["rev-parse", "--short", "HEAD"]) {
        Some(c) => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{c}+dirty")
            } else {
                c
            }
        }
        None => "unknown".to_string(),
    }
}

/// The current time in UTC as `YYYY-MM-DD HH:MM UTC`.
fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (y, m, d) = civil_from_days((secs / 86_400) as i64);
    let t = secs % 86_400;
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02} UTC",
        t / 3600,
        (t / 60) % 60
    )
}

/// Howard Hinnant's `civil_from_days`: days since 1970-01-01 to (year, month, day).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser, Debug)]
    struct Cli {
        #[command(flatten)]
        args: Args,
    }

    fn tiny() -> Config {
        Config {
            mode: "test".to_string(),
            scenes: vec![
                SceneSpec {
                    name: SceneName::Ships,
                    size_factor: 0,
                },
                SceneSpec {
                    name: SceneName::Tree,
                    size_factor: 2,
                },
                SceneSpec {
                    name: SceneName::Balls,
                    size_factor: 1,
                },
            ],
            accels: vec![AccelKind::Bsp, AccelKind::Kd, AccelKind::None],
            width: 16,
            height: 16,
            depth: 3,
            repeats: 1,
            none_every: 4,
            verbose: false,
        }
    }

    /// Every number in `v` is finite and nothing is null.
    fn all_filled(v: &serde_json::Value, at: &str) {
        match v {
            serde_json::Value::Null => panic!("{at} is null"),
            serde_json::Value::Number(n) => {
                assert!(n.as_f64().is_some_and(f64::is_finite), "{at} = {n}")
            }
            serde_json::Value::String(s) => assert!(!s.is_empty(), "{at} is empty"),
            serde_json::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    all_filled(x, &format!("{at}[{i}]"));
                }
            }
            serde_json::Value::Object(o) => {
                for (k, x) in o {
                    all_filled(x, &format!("{at}.{k}"));
                }
            }
            serde_json::Value::Bool(_) => {}
        }
    }

    #[test]
    fn tiny_bench_fills_every_column_and_the_accelerators_agree() {
        let report = measure(&tiny()).expect("the bench's own checks pass");
        let v = serde_json::to_value(&report).unwrap();
        let records = v["records"].as_array().unwrap();
        assert_eq!(records.len(), 9);
        let keys = [
            "scene",
            "accel",
            "width",
            "height",
            "depth",
            "threads",
            "repeats",
            "build_s",
            "render_s",
            "total_s",
            "estimated",
            "sampled_rows",
            "row_stride",
            "sampled_render_s",
            "rays",
            "mrays_per_s",
            "tree",
            "traversal_steps",
            "intersection_tests",
            "nts_per_ray",
            "nit_per_ray",
        ];
        for (i, r) in records.iter().enumerate() {
            for k in keys {
                assert!(r.get(k).is_some(), "record {i} has no {k}");
            }
            all_filled(r, &format!("records[{i}]"));
            for k in ["median", "min", "max"] {
                assert!(r["build_s"][k].as_f64().unwrap() >= 0.0);
                assert!(r["render_s"][k].as_f64().unwrap() > 0.0);
            }
            for k in ["primary", "shadow", "reflection", "total"] {
                assert!(r["rays"][k].is_u64());
            }
            assert!(r["rays"]["primary"].as_u64().unwrap() > 0);
            assert!(r["mrays_per_s"].as_f64().unwrap() > 0.0);
            assert!(r["nit_per_ray"].as_f64().unwrap() > 0.0);
            let tree = r["accel"] != "none";
            assert_eq!(r["tree"]["nodes"].as_u64().unwrap() > 0, tree);
            assert_eq!(r["nts_per_ray"].as_f64().unwrap() > 0.0, tree);
        }
        all_filled(&v["machine"], "machine");

        for scene in ["ships", "tree", "balls"] {
            let of = |accel: &str| {
                records
                    .iter()
                    .find(|r| r["scene"] == scene && r["accel"] == accel)
                    .unwrap()
            };
            let (bsp, kd, none) = (of("bsp"), of("kd"), of("none"));
            assert_eq!(bsp["rays"], kd["rays"], "{scene}");
            assert_eq!(bsp["rays"]["primary"], 256, "{scene}");
            if scene == "ships" {
                // Rendered in full.
                assert_eq!(none["estimated"], false);
                assert_eq!(none["rays"], kd["rays"]);
                assert_eq!(none["sampled_rows"], 16);
            } else {
                // Rows 2, 6, 10 and 14: a quarter of the primary rays.
                assert_eq!(none["estimated"], true, "{scene}");
                assert_eq!(none["sampled_rows"], 4);
                assert_eq!(none["rays"]["primary"], 64);
                let (r, s) = (
                    &none["render_s"]["median"],
                    &none["sampled_render_s"]["median"],
                );
                assert!((r.as_f64().unwrap() / s.as_f64().unwrap() - 4.0).abs() < 1e-9);
            }
        }
        let md = report.markdown();
        let back: Report = serde_json::from_value(v.clone()).expect("the JSON reads back");
        assert_eq!(back.markdown(), md);
        assert!(md.contains("| balls(1) | sahara |"), "{md}");
        assert!(md.contains(" est."), "{md}");
        // Reduced scenes are not set beside the paper's figures.
        assert!(!md.contains("| | paper |"), "{md}");
    }

    #[test]
    fn arguments_resolve_to_modes() {
        let parse = |a: &[&str]| {
            Config::from_args(&Cli::try_parse_from([&["bench"], a].concat()).unwrap().args).unwrap()
        };
        let full = parse(&[]);
        assert_eq!(full.mode, "full");
        assert_eq!((full.width, full.repeats, full.none_every), (1024, 3, 64));
        assert!(full.scenes.iter().all(SceneSpec::is_paper_size));
        let quick = parse(&["--quick"]);
        assert_eq!(quick.mode, "quick");
        assert_eq!((quick.width, quick.none_every), (128, 8));
        assert_eq!(quick.scenes[1].generator(), "tree(8)");
        let custom = parse(&["--scenes", "balls,tree", "--accels", "kd", "--repeats", "5"]);
        assert_eq!(custom.mode, "custom");
        assert_eq!(custom.accels, vec![AccelKind::Kd]);
        assert_eq!(custom.scenes.len(), 2);
        assert!(Cli::try_parse_from(["bench", "--repeats", "0"]).is_err());
        assert!(Cli::try_parse_from(["bench", "--scenes", "teapot"]).is_err());
        assert!(Cli::try_parse_from(["bench", "--accels", "bvh"]).is_err());
    }

    #[test]
    fn dates() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(19_723), (2024, 1, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
    }
}
