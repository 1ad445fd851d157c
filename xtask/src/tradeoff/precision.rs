//! One precision's worlds, cameras, builds and renders for `cargo xtask tradeoff`, generic over
//! [`shade::Precision`] (`shade::F32` or `shade::F64`), as `crates/render/src/pipeline.rs` is.
//! Films are f32 linear RGB in both.

use super::sweep::{rows_of, Coverage, Measured, Setting};
use anyhow::{anyhow, Result};
use sahara::accel::{AccelKind, AccelParams};
use sahara::geometry::Vec3 as Color;
use sahara::scene::Scene;
use sahara::shade::{self, Control, Settings};
use std::time::Instant;

/// A scene's world and camera in precision `P`.
pub struct Prepared<P: shade::Precision> {
    pub world: P::World,
    pub camera: P::Camera,
}

impl<P: shade::Precision> Prepared<P> {
    /// The world of `scene` and its camera (or the framing of its bounds) at `width x height`.
    pub fn new(name: &str, scene: &Scene, width: u32, height: u32) -> Result<Prepared<P>> {
        let world = P::world(scene).map_err(|e| anyhow!("{name}: {e}"))?;
        let camera = P::camera(scene.camera.as_ref(), &world, width, height)
            .map_err(|e| anyhow!("{name}: {e}"))?;
        Ok(Prepared { world, camera })
    }
}

/// Builds and renders one setting in precision `P`: build time, the median of `repeats`
/// render times (scaled to the image for [`Coverage::Rows`]), the SAH cost at the constants
/// `(c_t, c_i)` (`Tree::sah_cost_at`, so that trees built with other constants compare on one
/// scale), the node count and the pixels.
pub fn render_setting<P: shade::Precision>(
    p: &Prepared<P>,
    name: &str,
    s: &Setting,
    settings: &Settings,
    repeats: u32,
    (c_t, c_i): (f64, f64),
) -> Result<Measured> {
    let t = Instant::now();
    let accel = P::build_accel(s.accel, &p.world, &s.params);
    let build_s = t.elapsed().as_secs_f64();
    let sah_cost = P::tree_sah_cost(&accel, c_t, c_i).unwrap_or(0.0);
    let nodes = P::tree_stats(&accel).map_or(0, |stats| stats.nodes);
    let (_, height) = P::camera_size(&p.camera);
    let rows = rows_of(s.coverage, height);
    let mut times = Vec::new();
    let mut pixels = Vec::new();
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        pixels = match s.coverage {
            Coverage::Full => P::render(&p.world, &accel, &p.camera, settings, Control::default())
                .map_err(|e| anyhow!("{name}: {e}"))?
                .film
                .pixels()
                .to_vec(),
            Coverage::Rows { .. } => P::render_rows(&p.world, &accel, &p.camera, settings, &rows),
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

/// The image of `world` through `camera` with the default settings (depth 3) and a `kind`
/// accelerator of the default parameters, in precision `P`.
pub fn image<P: shade::Precision>(
    world: &P::World,
    camera: &P::Camera,
    kind: AccelKind,
) -> Result<Vec<Color>> {
    let accel = P::build_accel(kind, world, &AccelParams::default());
    Ok(P::render(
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
