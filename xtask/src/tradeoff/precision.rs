//! One precision's worlds, cameras, builds and renders for `cargo xtask tradeoff`: compiled
//! once per precision (`single.rs`, `double.rs`) over `sahara::shade::$p`
//! and `sahara::accel::$p`, as `crates/render/src/pipeline.rs` is. Films are f32 linear RGB in
//! both.

// Widening the tree's reals to f64 is a no-op in the f64 build.
#![allow(clippy::useless_conversion)]

use super::super::sweep::{rows_of, Coverage, Measured, Setting};
use super::{acc, sh};
use anyhow::{anyhow, Result};
use rayon::prelude::*;
use sahara::accel::{AccelKind, NoCount};
use sahara::geometry::Vec3 as Color;
use sahara::scene::Scene;
use sahara::shade::{Control, Settings, Tally};
use std::time::Instant;

/// A scene's world and camera in this precision.
pub struct Prepared {
    pub world: sh::World,
    pub camera: sh::Camera,
}

impl Prepared {
    /// The world of `scene` and its camera (or the framing of its bounds) at `width x height`.
    pub fn new(name: &str, scene: &Scene, width: u32, height: u32) -> Result<Prepared> {
        let world = sh::World::new(scene).map_err(|e| anyhow!("{name}: {e}"))?;
        let camera =
            sh::Camera::for_scene(scene.camera.as_ref(), &world.bounding_box(), width, height)
                .map_err(|e| anyhow!("{name}: {e}"))?;
        Ok(Prepared { world, camera })
    }
}

/// The SAH cost of `tree` with the constants `c_t` and `c_i`:
/// `sum_inner C_T S(n)/S(root) + sum_leaf C_I N S(n)/S(root)` (what `Tree::stats` reports
/// with the constants the tree was built with), so that trees built with other constants can
/// be compared on one scale.
pub fn sah_cost(tree: &acc::Tree, c_t: f64, c_i: f64) -> f64 {
    let nodes = tree.nodes();
    if nodes.is_empty() {
        return 0.0;
    }
    let root = f64::from(tree.bounds().surface_area());
    let mut cost = 0.0;
    let mut stack: Vec<(u32, acc::Aabb)> = vec![(0, tree.bounds())];
    while let Some((i, cell)) = stack.pop() {
        let node = nodes[i as usize];
        let area = if root > 0.0 {
            f64::from(cell.surface_area()) / root
        } else {
            1.0
        };
        if node.is_leaf() {
            cost += c_i * node.leaf_range().len() as f64 * area;
        } else {
            cost += c_t * area;
            let (k, split) = (node.axis(), node.split());
            let (mut left, mut right) = (cell, cell);
            left.max[k] = split;
            right.min[k] = split;
            stack.push((node.right_child(), right));
            stack.push((i + 1, left));
        }
    }
    cost
}

/// Builds and renders one setting (its precision is this module's): build time, the median
/// of `repeats` render times (scaled to the image for [`Coverage::Rows`]), SAH cost and pixels.
pub fn render_setting(
    p: &Prepared,
    name: &str,
    s: &Setting,
    settings: &Settings,
    repeats: u32,
    (c_t, c_i): (f64, f64),
) -> Result<Measured> {
    let t = Instant::now();
    let accel = acc::Accel::build_with(s.accel, &p.world, &s.params);
    let build_s = t.elapsed().as_secs_f64();
    let (sah_cost, nodes) = accel.tree().map_or((0.0, 0), |tree| {
        (sah_cost(tree, c_t, c_i), tree.nodes().len())
    });
    let height = p.camera.height();
    let rows = rows_of(s.coverage, height);
    let mut times = Vec::new();
    let mut pixels = Vec::new();
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        pixels = match s.coverage {
            Coverage::Full => sh::render(&p.world, &accel, &p.camera, settings, Control::default())
                .map_err(|e| anyhow!("{name}: {e}"))?
                .film
                .pixels()
                .to_vec(),
            Coverage::Rows { .. } => trace_rows(&p.world, &accel, &p.camera, settings, &rows),
        };
        times.push(t.elapsed().as_secs_f64() * f64::from(height) / rows.len() as f64);
    }
    times.sort_by(f64::total_cmp);
    Ok(Measured {
        build_s,
        render_s: times[times.len() / 2],
        sah_cost,
        nodes,
        rows,
        pixels,
    })
}

/// The pixels of `rows` traced with the integrator `render` uses.
fn trace_rows(
    world: &sh::World,
    accel: &acc::Accel,
    camera: &sh::Camera,
    settings: &Settings,
    rows: &[u32],
) -> Vec<Color> {
    let tracer = sh::Whitted::new(world, accel, settings);
    let samples: Vec<(acc::Real, acc::Real)> = sahara::shade::sample_offsets(settings.spp)
        .into_iter()
        .map(|(dx, dy)| (dx as acc::Real, dy as acc::Real))
        .collect();
    let samples = &samples;
    let w = camera.width();
    let per_row: Vec<Vec<Color>> = rows
        .par_iter()
        .flat_map_iter(|&y| (0..w).step_by(16).map(move |x0| (y, x0)))
        .map(|(y, x0)| {
            let mut tally = Tally::<NoCount>::default();
            (x0..(x0 + 16).min(w))
                .map(|x| tracer.pixel(camera, x, y, samples, &mut tally))
                .collect()
        })
        .collect();
    per_row.into_iter().flatten().collect()
}

/// The image of `world` through `camera` with the default settings (depth 3) and a `kind`
/// accelerator of the default parameters.
pub fn image(world: &sh::World, camera: &sh::Camera, kind: AccelKind) -> Result<Vec<Color>> {
    let accel = acc::Accel::build(kind, world);
    Ok(sh::render(
        world,
        &accel,
        camera,
        &Settings::default(),
        Control::default(),
    )
    .map_err(|e| anyhow!("{e}"))?
    .film
    .pixels()
    .to_vec())
}
