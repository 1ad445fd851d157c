//! The [`Film`] and the render settings, the same in both precisions.

use crate::aov::{AovSet, Aovs, TileDone};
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
    /// The AOV channels to render beside the colour (none by default, which costs nothing;
    /// see [`crate::aov`]).
    pub aovs: AovSet,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_depth: DEFAULT_MAX_DEPTH,
            ambient: 0.0,
            tile_size: DEFAULT_TILE_SIZE,
            spp: 1,
            aovs: AovSet::EMPTY,
        }
    }
}

impl Settings {
    pub(crate) fn tile(&self) -> u32 {
        self.tile_size.clamp(1, MAX_TILE_SIZE)
    }

    /// Number of tiles of a `width x height` image (what the progress callback counts up to).
    pub fn tile_count(&self, width: u32, height: u32) -> usize {
        self.window_tile_count(&Window::full(width, height))
    }

    /// Number of tiles a render of `window` traces (what the progress callback of
    /// [`render_window`](crate::render_window) counts up to): the image's tiles, on the grid
    /// from the image's corner, that the window overlaps. 0 for an empty window.
    pub fn window_tile_count(&self, window: &Window) -> usize {
        if window.is_empty() {
            return 0;
        }
        let t = self.tile();
        let across = |lo: u32, hi: u32| ((hi - 1) / t - lo / t + 1) as usize;
        across(window.x0, window.x1) * across(window.y0, window.y1)
    }
}

/// A rectangle of an image's pixels: columns `x0..x1` and rows `y0..y1`, half-open, row 0 at
/// the top (pbrt-v4's pixel bounds). What [`render_window`](crate::render_window) renders: a
/// crop of the image, or one tile of a frame split over several machines.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Window {
    pub x0: u32,
    pub x1: u32,
    pub y0: u32,
    pub y1: u32,
}

impl Window {
    /// The whole of a `width x height` image.
    pub fn full(width: u32, height: u32) -> Window {
        Window {
            x0: 0,
            x1: width,
            y0: 0,
            y1: height,
        }
    }

    /// Columns in the window (0 when empty).
    pub fn width(&self) -> u32 {
        self.x1.saturating_sub(self.x0)
    }

    /// Rows in the window (0 when empty).
    pub fn height(&self) -> u32 {
        self.y1.saturating_sub(self.y0)
    }

    /// True when the window holds no pixel.
    pub fn is_empty(&self) -> bool {
        self.width() == 0 || self.height() == 0
    }

    /// True when the window holds pixels and all of them lie in a `width x height` image.
    pub fn fits(&self, width: u32, height: u32) -> bool {
        !self.is_empty() && self.x1 <= width && self.y1 <= height
    }

    /// True when both windows hold pixel `(x, y)` for some pixel.
    pub fn overlaps(&self, other: &Window) -> bool {
        !self.intersection(other).is_empty()
    }

    /// The pixels in both windows (empty when none).
    pub fn intersection(&self, other: &Window) -> Window {
        Window {
            x0: self.x0.max(other.x0),
            x1: self.x1.min(other.x1),
            y0: self.y0.max(other.y0),
            y1: self.y1.min(other.y1),
        }
    }
}

impl std::fmt::Display for Window {
    /// `x X0..X1, y Y0..Y1` (half-open ranges).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "x {}..{}, y {}..{}", self.x0, self.x1, self.y0, self.y1)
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

/// Hooks into a running render: progress reports, finished tiles and cancellation.
#[derive(Clone, Copy, Default)]
pub struct Control<'a> {
    /// Called after each finished tile with the number of tiles finished so far (from any
    /// thread; the numbers reach [`Settings::tile_count`] on a complete render).
    pub progress: Option<&'a (dyn Fn(usize) + Sync)>,
    /// When set, tiles not yet started are skipped and [`render`](crate::render) returns [`Cancelled`].
    pub cancel: Option<&'a AtomicBool>,
    /// Called after each finished tile (from any thread, in no particular order) with its
    /// rectangle in image coordinates, its colours and its AOVs: for streaming tiles to a
    /// viewer while the render runs.
    pub on_tile: Option<&'a (dyn Fn(&TileDone<'_>) + Sync)>,
}

impl std::fmt::Debug for Control<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Control")
            .field("progress", &self.progress.is_some())
            .field("cancel", &self.cancel)
            .field("on_tile", &self.on_tile.is_some())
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

    /// A film of the given pixels, row by row (an image read back or assembled from tiles);
    /// `None` unless there are `width * height` of them.
    pub fn from_pixels(width: u32, height: u32, pixels: Vec<Vec3>) -> Option<Film> {
        (pixels.len() == width as usize * height as usize).then_some(Film {
            width,
            height,
            pixels,
        })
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

/// A finished render: the image (of the window rendered: the whole image for
/// [`render`](crate::render)) and what it counted.
#[derive(Clone, Debug)]
pub struct Rendered {
    pub film: Film,
    pub stats: RenderStats,
    /// The AOVs of [`Settings::aovs`] over the same pixels as the film (no buffer when none
    /// was asked for).
    pub aovs: Aovs,
}
