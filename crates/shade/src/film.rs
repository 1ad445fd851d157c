//! The [`Film`] and the parallel tile renderer.

use crate::stats::{RenderStats, Tally, WorkCounter};
use crate::{Camera, Whitted, World};
use accel::{Accel, NoCount, RayCounts};
use geometry::{Real, Vec3};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// Default number of mirror bounces after the primary ray (the paper's "third level").
pub const DEFAULT_MAX_DEPTH: u32 = 3;
/// Default tile edge in pixels: 256 pixels per task, small enough to balance two cores on a
/// 320x240 image, large enough that the per-tile overhead is invisible.
pub const DEFAULT_TILE_SIZE: u32 = 16;
/// The largest tile edge: a tile is rendered into a buffer on the stack.
pub const MAX_TILE_SIZE: u32 = 32;

/// How to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Mirror bounces after the primary ray (0: no reflection rays).
    pub max_depth: u32,
    /// Ambient term `K`: adds `K Kd C` at every hit (0 by default, like the peers).
    pub ambient: Real,
    /// Tile edge in pixels, `1..=MAX_TILE_SIZE` (clamped).
    pub tile_size: u32,
    /// Count the accelerator's traversal steps and intersection tests
    /// ([`RenderStats::work`]); off, the uncounted code path runs.
    pub count_work: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_depth: DEFAULT_MAX_DEPTH,
            ambient: 0.0,
            tile_size: DEFAULT_TILE_SIZE,
            count_work: false,
        }
    }
}

impl Settings {
    fn tile(&self) -> u32 {
        self.tile_size.clamp(1, MAX_TILE_SIZE)
    }

    /// Number of tiles of a `width x height` image (what the progress callback counts up to).
    pub fn tile_count(&self, width: u32, height: u32) -> usize {
        let t = self.tile();
        width.div_ceil(t) as usize * height.div_ceil(t) as usize
    }
}

/// Hooks into a running render: progress reports and cancellation.
#[derive(Clone, Copy, Default)]
pub struct Control<'a> {
    /// Called after each finished tile with the number of tiles finished so far (from any
    /// thread; the numbers reach [`Settings::tile_count`] on a complete render).
    pub progress: Option<&'a (dyn Fn(usize) + Sync)>,
    /// When set, tiles not yet started are skipped and [`render`] returns [`Cancelled`].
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
    width: u32,
    height: u32,
    pixels: Vec<Vec3>,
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

/// Renders the image of `camera` (its width and height) with the Whitted integrator, in
/// parallel over square tiles on the current rayon pool.
///
/// Each tile is traced into a stack buffer and copied into the film; no heap allocation happens
/// per ray. Per-tile [`RenderStats`] are summed at the end. `accel` must have been built over
/// `world`.
pub fn render(
    world: &World,
    accel: &Accel,
    camera: &Camera,
    settings: &Settings,
    control: Control<'_>,
) -> Result<Rendered, Cancelled> {
    if settings.count_work {
        render_with::<RayCounts>(world, accel, camera, settings, control)
    } else {
        render_with::<NoCount>(world, accel, camera, settings, control)
    }
}

fn render_with<C: WorkCounter + Send>(
    world: &World,
    accel: &Accel,
    camera: &Camera,
    settings: &Settings,
    control: Control<'_>,
) -> Result<Rendered, Cancelled> {
    let (width, height) = (camera.width(), camera.height());
    let tile = settings.tile();
    let tiles_x = width.div_ceil(tile);
    let tile_count = settings.tile_count(width, height);
    let tracer = Whitted::new(world, accel, settings);
    let film = Mutex::new(Film::new(width, height));
    let done = AtomicUsize::new(0);

    let stats = (0..tile_count)
        .into_par_iter()
        .map(|i| {
            if control.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                return Err(Cancelled);
            }
            let x0 = (i as u32 % tiles_x) * tile;
            let y0 = (i as u32 / tiles_x) * tile;
            let x1 = (x0 + tile).min(width);
            let y1 = (y0 + tile).min(height);
            let tw = (x1 - x0) as usize;
            let mut buf = [Vec3::ZERO; (MAX_TILE_SIZE * MAX_TILE_SIZE) as usize];
            let mut tally = Tally::<C>::default();
            for y in y0..y1 {
                for x in x0..x1 {
                    let ray = camera.ray(x, y);
                    buf[(y - y0) as usize * tw + (x - x0) as usize] =
                        tracer.trace(&ray, &mut tally);
                }
            }
            {
                // A poisoned lock only means another tile panicked; the pixels are still valid.
                let mut f = film.lock().unwrap_or_else(|e| e.into_inner());
                let w = f.width as usize;
                for y in y0..y1 {
                    let row = (y - y0) as usize * tw;
                    let dst = y as usize * w + x0 as usize;
                    f.pixels[dst..dst + tw].copy_from_slice(&buf[row..row + tw]);
                }
            }
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(p) = control.progress {
                p(n);
            }
            Ok(tally.stats())
        })
        .try_reduce(RenderStats::default, |mut a, b| {
            a += b;
            Ok(a)
        })?;

    Ok(Rendered {
        film: film.into_inner().unwrap_or_else(|e| e.into_inner()),
        stats,
    })
}
