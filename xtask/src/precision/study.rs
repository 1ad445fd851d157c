//! The study itself: renders, replays, oracles, and the report (see the parent module).

use super::oracle::{Oracle, Traced};
use super::replay;
use super::tree::{first_divergence, Divergence, Event};
use crate::tradeoff::metrics::{max_error, srgb_diff_share, to_srgb8};
use anyhow::{bail, Context, Result};
use rayon::prelude::*;
use sahara::accel::{AccelKind, AccelParams};
use sahara::geometry::Vec3 as Color;
use sahara::scene::Scene;
use sahara::shade::{Control, Settings};
use sahara::spd;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A small run for CI: balls(3) at 64x64.
    #[arg(long)]
    pub quick: bool,
    /// Image width and height [default: 512; 64 with --quick].
    #[arg(long)]
    pub size: Option<u32>,
    /// The sphereflake's size factor (SPD `-s`) [default: 6, the paper's; 3 with --quick].
    #[arg(long)]
    pub balls: Option<u32>,
    /// Output directory [default: target/precision].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Pixel bins of the oracle's margin at a decision (lengths, upper bounds).
pub const MARGIN_BINS: [f64; 4] = [1e-7, 1e-6, 1e-5, 1e-4];

/// Two images compared.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Pair {
    pub name: String,
    /// Share of pixels one of whose sRGB channels differs by more than 1/255 (continuous
    /// values): the tradeoff sweep's ">1/255".
    pub differ: f64,
    /// Share of pixels one of whose 8-bit sRGB channels differs by more than 2 levels.
    pub over_2_levels: f64,
    pub max_error: f64,
}

/// The pixels of one divergence class (f32 against f64 render, more than 2 levels apart).
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct ClassRow {
    pub class: String,
    pub pixels: usize,
    /// Of those, the f32 render within 2 levels of the oracle of the scene as given.
    pub f32_right: usize,
    /// The f64 render within 2 levels of that oracle.
    pub f64_right: usize,
    /// The f32 render within 2 levels of the oracle of the scene rounded to f32.
    pub f32_right_on_its_scene: usize,
    /// The two oracles (scene as given, scene in f32) more than 2 levels apart.
    pub oracles_apart: usize,
    /// Pixels per margin bin of the oracle's decision where the renders part
    /// ([`MARGIN_BINS`], then above the last), and those where the oracle parts from both
    /// renders earlier; none for [`Divergence::None`].
    pub margins: [usize; 5],
    pub oracle_parts_earlier: usize,
    /// Pixels with a decision, up to the one where the renders part (the whole tree when none
    /// does), whose oracle margin is below its tolerance: decided by less than the scene's own
    /// rounding.
    pub below_rounding: usize,
}

/// Everything the study measured.
#[derive(Clone, Debug, Serialize)]
pub struct Study {
    pub scene: String,
    pub size: u32,
    pub spheres: usize,
    /// Pixels whose replayed colour differs from the render's (must be 0).
    pub replay_mismatches: [usize; 2],
    pub pairs: Vec<Pair>,
    pub classes: Vec<ClassRow>,
    /// The f32 unit roundoff times the scene's largest coordinate: how far rounding the scene
    /// to f32 moves a surface, about.
    pub scene_rounding: f64,
    /// The f32 renderer's ray offset at the scene's typical magnitude (8 epsilons of it).
    pub f32_offset: f64,
    /// Share of all pixels with a decision whose margin is below its tolerance.
    pub ill_conditioned: f64,
    pub seconds: f64,
}

fn pair(name: &str, a: &[Color], b: &[Color]) -> Pair {
    Pair {
        name: name.into(),
        differ: srgb_diff_share(a, b),
        over_2_levels: over_levels(a, b, 2).len() as f64 / a.len().max(1) as f64,
        max_error: max_error(a, b),
    }
}

/// The pixels one of whose 8-bit sRGB channels differ by more than `levels`.
fn over_levels(a: &[Color], b: &[Color], levels: u8) -> Vec<usize> {
    let (a, b) = (to_srgb8(a), to_srgb8(b));
    (0..a.len() / 3)
        .filter(|&i| (0..3).any(|k| a[3 * i + k].abs_diff(b[3 * i + k]) > levels))
        .collect()
}

fn close(a: Color, b: Color) -> bool {
    over_levels(&[a], &[b], 2).is_empty()
}

/// Runs the study on balls(`size_factor`) at `size x size` with the default settings.
pub fn study(size_factor: u32, size: u32) -> Result<Study> {
    let t0 = Instant::now();
    let scene = spd::balls(size_factor);
    let settings = Settings::default();
    let n = (size * size) as usize;
    let xy = |i: usize| (i as u32 % size, i as u32 / size);

    let (r32, e32) = {
        use sahara::accel::single::Accel;
        use sahara::shade::single::{render, Camera, World};
        let world = World::new(&scene)?;
        let camera = Camera::for_scene(scene.camera.as_ref(), &world.bounding_box(), size, size)?;
        let accel = Accel::build_with(AccelKind::Kd, &world, &AccelParams::default());
        let film = render(&world, &accel, &camera, &settings, Control::default())
            .map_err(|e| anyhow::anyhow!("{e}"))?
            .film;
        let trees: Vec<(Color, Vec<Event>)> = (0..n)
            .into_par_iter()
            .map(|i| replay::single::pixel(&world, &accel, &camera, xy(i), settings.max_depth))
            .collect();
        (film.pixels().to_vec(), trees)
    };
    let (r64, e64) = {
        use sahara::accel::double::Accel;
        use sahara::shade::double::{render, Camera, World};
        let world = World::new(&scene)?;
        let camera = Camera::for_scene(scene.camera.as_ref(), &world.bounding_box(), size, size)?;
        let accel = Accel::build_with(AccelKind::Kd, &world, &AccelParams::default());
        let film = render(&world, &accel, &camera, &settings, Control::default())
            .map_err(|e| anyhow::anyhow!("{e}"))?
            .film;
        let trees: Vec<(Color, Vec<Event>)> = (0..n)
            .into_par_iter()
            .map(|i| replay::double::pixel(&world, &accel, &camera, xy(i), settings.max_depth))
            .collect();
        (film.pixels().to_vec(), trees)
    };
    let mismatches = |film: &[Color], trees: &[(Color, Vec<Event>)]| {
        film.iter()
            .zip(trees)
            .filter(|(a, (b, _))| a.to_array().map(f32::to_bits) != b.to_array().map(f32::to_bits))
            .count()
    };
    let replay_mismatches = [mismatches(&r32, &e32), mismatches(&r64, &e64)];

    let oracle_image = |round: bool| -> Result<Vec<Traced>> {
        let o = Oracle::new(&scene, round, size, size, settings.max_depth)?;
        Ok((0..n)
            .into_par_iter()
            .map(|i| {
                let (x, y) = xy(i);
                o.pixel(x, y)
            })
            .collect())
    };
    let o64 = oracle_image(false)?;
    let o32 = oracle_image(true)?;
    let colors = |t: &[Traced]| t.iter().map(|p| p.color).collect::<Vec<_>>();
    let (c64, c32) = (colors(&o64), colors(&o32));

    let pairs = vec![
        pair("f32 render / f64 render", &r32, &r64),
        pair("f32 render / oracle", &r32, &c64),
        pair("f64 render / oracle", &r64, &c64),
        pair("f32 render / oracle of the f32 scene", &r32, &c32),
        pair("oracle of the f32 scene / oracle", &c32, &c64),
    ];

    // A margin at the search's cap is only a lower bound: never below a tolerance.
    let cap = oracle_cap(&scene)?;
    let below = |t: &Traced, upto: usize| {
        t.tree[..(upto + 1).min(t.tree.len())]
            .iter()
            .any(|d| d.margin < cap && d.margin < d.tolerance)
    };
    let ill_conditioned =
        o64.iter().filter(|t| below(t, usize::MAX - 1)).count() as f64 / n.max(1) as f64;
    let mut classes: BTreeMap<Divergence, ClassRow> = BTreeMap::new();
    for i in over_levels(&r32, &r64, 2) {
        let (k, class) = first_divergence(&e32[i].1, &e64[i].1);
        let row = classes.entry(class).or_insert_with(|| ClassRow {
            class: class.label(),
            ..ClassRow::default()
        });
        row.pixels += 1;
        row.f32_right += usize::from(close(r32[i], c64[i]));
        row.f64_right += usize::from(close(r64[i], c64[i]));
        row.f32_right_on_its_scene += usize::from(close(r32[i], c32[i]));
        row.oracles_apart += usize::from(!close(c32[i], c64[i]));
        let upto = if class == Divergence::None {
            usize::MAX - 1
        } else {
            k
        };
        row.below_rounding += usize::from(below(&o64[i], upto));
        if class == Divergence::None {
            // No decision parts the renders: there is no margin to take.
            continue;
        }
        let oracle_events: Vec<Event> = o64[i].tree.iter().map(|d| d.event).collect();
        let shared = &e64[i].1[..k.min(e64[i].1.len())];
        if oracle_events.len() > k && oracle_events[..k] == *shared {
            let m = o64[i].tree[k].margin;
            let bin = MARGIN_BINS.iter().position(|&b| m < b).unwrap_or(4);
            row.margins[bin] += 1;
        } else {
            row.oracle_parts_earlier += 1;
        }
    }
    let magnitude = scene
        .spheres
        .iter()
        .map(|s| s.center.abs().max_element() + s.radius)
        .fold(0.0f64, f64::max);
    Ok(Study {
        scene: format!("balls({size_factor})"),
        size,
        spheres: scene.spheres.len(),
        replay_mismatches,
        pairs,
        classes: classes.into_values().collect(),
        scene_rounding: magnitude * f64::from(f32::EPSILON) * 0.5,
        f32_offset: 8.0 * f64::from(f32::EPSILON) * typical_magnitude(&scene),
        ill_conditioned,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// The oracle's candidate margin for `scene` (its cap on margins).
fn oracle_cap(scene: &Scene) -> Result<f64> {
    Ok(Oracle::new(scene, false, 1, 1, 0)?.margin)
}

/// The median over spheres of `|centre|max + radius`, the magnitude the f32 offset scales with.
fn typical_magnitude(scene: &Scene) -> f64 {
    let mut m: Vec<f64> = scene
        .spheres
        .iter()
        .map(|s| s.center.abs().max_element() + s.radius)
        .collect();
    if m.is_empty() {
        return 0.0;
    }
    let mid = m.len() / 2;
    *m.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The study as Markdown.
pub fn markdown(s: &Study) -> String {
    let mut out = String::new();
    let pct = |x: f64| format!("{:.3} %", 100.0 * x);
    let _ = writeln!(
        out,
        "{} ({} spheres) at {}x{}, depth {}, 1 spp, kd; {:.1} s\n",
        s.scene,
        s.spheres,
        s.size,
        s.size,
        Settings::default().max_depth,
        s.seconds
    );
    let _ = writeln!(
        out,
        "| images | differ (>1/255 sRGB) | >2 levels (8-bit sRGB) | max error |"
    );
    let _ = writeln!(out, "|---|---:|---:|---:|");
    for p in &s.pairs {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.2e} |",
            p.name,
            pct(p.differ),
            pct(p.over_2_levels),
            p.max_error
        );
    }
    let _ = writeln!(
        out,
        "\nf32 and f64 renders more than 2 levels apart, by the first decision where their ray \
         trees part; margin: the oracle's, at that decision (scene rounding {:.1e}, f32 offset \
         {:.1e}):\n",
        s.scene_rounding, s.f32_offset
    );
    let _ = writeln!(
        out,
        "| first difference | pixels | f32 right | f64 right | f32 right on its scene | oracles apart | <1e-7 | 1e-7..1e-6 | 1e-6..1e-5 | 1e-5..1e-4 | >=1e-4 | oracle parts earlier | below the scene's rounding |"
    );
    let _ = writeln!(
        out,
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for r in &s.classes {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.class,
            r.pixels,
            r.f32_right,
            r.f64_right,
            r.f32_right_on_its_scene,
            r.oracles_apart,
            r.margins[0],
            r.margins[1],
            r.margins[2],
            r.margins[3],
            r.margins[4],
            r.oracle_parts_earlier,
            r.below_rounding
        );
    }
    let (pixels, below) = s
        .classes
        .iter()
        .fold((0, 0), |(p, b), r| (p + r.pixels, b + r.below_rounding));
    let _ = writeln!(
        out,
        "\n{below} of the {pixels} pixels are decided by less than the scene's rounding (a \
         decision's margin below its first-order tolerance); of all pixels, {}.",
        pct(s.ill_conditioned)
    );
    out
}

pub fn run(args: &Args) -> Result<()> {
    let (sf, size) = if args.quick {
        (3, 64)
    } else {
        (spd::BALLS_SIZE_FACTOR, 512)
    };
    let s = study(args.balls.unwrap_or(sf), args.size.unwrap_or(size))?;
    let md = markdown(&s);
    print!("{md}");
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("target/precision"));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    std::fs::write(dir.join("precision.md"), &md)?;
    std::fs::write(
        dir.join("precision.json"),
        serde_json::to_string_pretty(&s)?,
    )?;
    if s.replay_mismatches != [0, 0] {
        bail!(
            "the replayed ray trees do not reproduce the renders ({:?} pixels differ)",
            s.replay_mismatches
        );
    }
    Ok(())
}
