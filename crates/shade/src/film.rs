//! The [`Film`] and the render settings, the same in both precisions.

use crate::stats::RenderStats;
use glam::Vec3;
use std::sync::atomic::AtomicBool;

/// Default number of bounces (reflections or refractions) after the primary ray (the paper's
/// "third level").
pub const DEFAULT_MAX_DEPTH: u32 = 3;
/// Default tile edge in pixels: 256 pixels per task, small enough to balance two cores on a
/// 320x240 image, large enough that the per-tile overhead is invisible.
pub const DEFAULT_TILE_SIZE: u32 = 16;
/// The largest tile edge: a tile is rendered into a buffer on the stack.
pub const MAX_TILE_SIZE: u32 = 32;

/// How to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Bounces after the primary ray, each a reflection or a refraction (0: none): the primary
    /// ray is level 1, so rays go to level `max_depth + 1`.
    pub max_depth: u32,
    /// Ambient term `K`: adds `K Kd C` at every hit (0 by default, like the peers).
    pub ambient: f32,
    /// Tile edge in pixels, `1..=MAX_TILE_SIZE` (clamped).
    pub tile_size: u32,
    /// Primary rays per pixel (antialiasing), on the stratified pattern of
    /// [`sample_offsets`]; their radiance is averaged. 1: one ray through the pixel centre.
    pub spp: u32,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_depth: DEFAULT_MAX_DEPTH,
            ambient: 0.0,
            tile_size: DEFAULT_TILE_SIZE,
            spp: 1,
        }
    }
}

impl Settings {
    pub(crate) fn tile(&self) -> u32 {
        self.tile_size.clamp(1, MAX_TILE_SIZE)
    }

    /// Number of tiles of a `width x height` image (what the progress callback counts up to).
    pub fn tile_count(&self, width: u32, height: u32) -> usize {
        let t = self.tile();
        width.div_ceil(t) as usize * height.div_ceil(t) as usize
    }
}

/// The largest `spp` the renderer accepts.
pub const MAX_SPP: u32 = 4096;

/// Where the `spp` samples of a pixel go, as offsets in `[0, 1)^2` from its top-left corner:
/// the centre for one sample; the centres of a `k x k` grid when `spp = k^2` (stratified in
/// both axes); otherwise a rank-1 lattice, `x_i = (i + 1/2)/spp` and
/// `y_i = frac((i + 1/2) / golden ratio)`, stratified in x and well spread in y. Deterministic,
/// so images are reproducible and the same for every accelerator.
pub fn sample_offsets(spp: u32) -> Vec<(f64, f64)> {
    let n = spp.clamp(1, MAX_SPP);
    let k = (f64::from(n).sqrt().round() as u32).max(1);
    if k * k == n {
        let step = 1.0 / f64::from(k);
        (0..n)
            .map(|i| {
                let (col, row) = (i % k, i / k);
                ((f64::from(col) + 0.5) * step, (f64::from(row) + 0.5) * step)
            })
            .collect()
    } else {
        let inv_phi = 0.5 * (5f64.sqrt() - 1.0);
        (0..n)
            .map(|i| {
                let c = f64::from(i) + 0.5;
                (c / f64::from(n), (c * inv_phi).fract())
            })
            .collect()
    }
}

/// Hooks into a running render: progress reports and cancellation.
#[derive(Clone, Copy, Default)]
pub struct Control<'a> {
    /// Called after each finished tile with the number of tiles finished so far (from any
    /// thread; the numbers reach [`Settings::tile_count`] on a complete render).
    pub progress: Option<&'a (dyn Fn(usize) + Sync)>,
    /// When set, tiles not yet started are skipped and [`render`](crate::render) returns [`Cancelled`].
    pub cancel: Option<&'a AtomicBool>,
}

impl std::fmt::Debug for Control<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Control")
            .field("progress", &self.progress.is_some())
            .field("cancel", &self.cancel)
            .finish()
    }
}

/// The render was cancelled through [`Control::cancel`] before every tile was done.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("render cancelled")]
pub struct Cancelled;

/// A linear RGB image in `f32`, row 0 at the top, unclamped.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub(crate) width: u32,
    height: u32,
    pub(crate) pixels: Vec<Vec3>,
}

impl Film {
    /// A black film.
    pub fn new(width: u32, height: u32) -> Film {
        Film {
            width,
            height,
            pixels: vec![Vec3::ZERO; width as usize * height as usize],
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// Pixel `(x, y)`; panics outside the film.
    pub fn get(&self, x: u32, y: u32) -> Vec3 {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside the film"
        );
        self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// All pixels, row by row.
    pub fn pixels(&self) -> &[Vec3] {
        &self.pixels
    }
}

/// A finished render: the image and what it counted.
#[derive(Clone, Debug)]
pub struct Rendered {
    pub film: Film,
    pub stats: RenderStats,
}
