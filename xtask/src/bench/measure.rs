//! The timed runs and the counted pass of every (scene, accelerator), and the checks that all
//! accelerators made the same image with the same rays before anything is reported.

use super::config::{Config, FULL_SIZE};
use super::figures::{Machine, Spread};
use super::host::{cpu_model, git_commit, load_average, utc_now};
use super::report::{Rays, Record, Report, SceneInfo, TreeFigures, PAPER_TABLE2};
use super::rows;
use super::spec::{SceneName, SceneSpec};
use anyhow::{anyhow, bail, ensure, Result};
use sahara::accel::{Accel, AccelKind, AccelParams, NoCount, RayCounts};
use sahara::geometry::Vec3;
use sahara::shade::{self, Camera, Control, Film, RenderStats, Settings, World};
use std::time::Instant;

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
