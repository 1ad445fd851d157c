//! The parallel tile renderer (of the whole image or of a pixel window of it), and the row
//! renderer that traces a sample of its rows.

use super::acc::{Accel, NoCount, RayCounts, LANES};
use super::geo::{Real, LANES_ARE_SIMD};
use super::{Camera, Whitted, World};
use crate::aov::{Aovs, TileDone};
use crate::stats::{RenderStats, Tally, WorkCounter};
use crate::{sample_offsets, Cancelled, Control, Film, Rendered, Settings, Window, MAX_TILE_SIZE};
use glam::Vec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Renders the image of `camera` (its width and height) with the Whitted integrator, in
/// parallel over square tiles on the current rayon pool: the render users run and time.
///
/// Each tile is traced into a stack buffer and copied into the film; no heap allocation happens
/// per ray. 2x2 blocks of pixels are traced as ray packets ([`Whitted::pixels_2x2`]) where the
/// packet lanes are SIMD registers (x86-64), ray by ray on targets without SSE; both make the
/// same image and the same ray and hit counts. Per-tile [`RenderStats`] are summed at the end;
/// their [`RenderStats::work`] is zero (see [`count_work`]), unless [`Settings::aovs`] asks for
/// per-pixel counts: then the tiles are traced with the same packets counted lane by lane, and
/// the work is the sum of the pixels' counts (the render path's, not the paper's N_TS and N_IT;
/// see `render_aov.rs`). `accel` must have been built over `world`.
pub fn render(
    world: &World,
    accel: &Accel,
    camera: &Camera,
    settings: &Settings,
    control: Control<'_>,
) -> Result<Rendered, Cancelled> {
    let full = Window::full(camera.width(), camera.height());
    render_with::<NoCount>(world, accel, camera, &full, settings, control)
}

/// [`render`]'s pixels of `window` alone, into a film of the window's size (its pixel
/// `(0, 0)` is the image's `(window.x0, window.y0)`): a crop, or one tile of a frame rendered
/// on several machines.
///
/// Every pixel is the one [`render`] gives it, bit for bit, whatever the window and the
/// thread count: the window is traced on the image's own tile grid (from the image's corner),
/// clipped, with the same 2x2 packet blocks, and a pixel's colour depends on its rays alone.
/// The statistics count the window's rays. Panics unless `window` is non-empty and inside
/// `camera`'s image ([`Window::fits`]); callers check it first.
pub fn render_window(
    world: &World,
    accel: &Accel,
    camera: &Camera,
    window: &Window,
    settings: &Settings,
    control: Control<'_>,
) -> Result<Rendered, Cancelled> {
    render_with::<NoCount>(world, accel, camera, window, settings, control)
}

/// The work-counting pass: [`render`]'s image, rays and hits, plus the accelerator's traversal
/// steps and intersection tests in [`RenderStats::work`].
///
/// It traces ray by ray with a [`RayCounts`] counter and without the last-occluder cache
/// (N_TS and N_IT are per-ray figures of the accelerator, and must not depend on which pixels
/// a thread traced before), so it is slower than [`render`]: time [`render`], and run this
/// separately for the figures.
pub fn count_work(
    world: &World,
    accel: &Accel,
    camera: &Camera,
    settings: &Settings,
    control: Control<'_>,
) -> Result<Rendered, Cancelled> {
    let full = Window::full(camera.width(), camera.height());
    render_with::<RayCounts>(world, accel, camera, &full, settings, control)
}

/// [`count_work`] of `window` alone, as [`render_window`] renders it: the window's pixels,
/// rays, hits and accelerator work (per ray, so the counts of windows that split an image sum
/// to the image's). Panics unless `window` fits `camera`'s image.
pub fn count_work_window(
    world: &World,
    accel: &Accel,
    camera: &Camera,
    window: &Window,
    settings: &Settings,
    control: Control<'_>,
) -> Result<Rendered, Cancelled> {
    render_with::<RayCounts>(world, accel, camera, window, settings, control)
}

/// The pixels of the image rows `rows` (in that order, each row left to right), traced with
/// the integrator [`render`] uses, ray by ray.
///
/// For measuring part of an image (a sample of rows) where a full render would take too long:
/// the colours are [`render`]'s for those pixels, bit for bit. Rows are split into runs of 16
/// pixels traced in parallel on the current rayon pool. `accel` must have been built over
/// `world`, and every row must be below `camera`'s height.
pub fn render_rows(
    world: &World,
    accel: &Accel,
    camera: &Camera,
    settings: &Settings,
    rows: &[u32],
) -> Vec<Vec3> {
    let tracer = Whitted::new(world, accel, settings);
    let samples: Vec<(Real, Real)> = sample_offsets(settings.spp)
        .into_iter()
        .map(|(dx, dy)| (dx as Real, dy as Real))
        .collect();
    let samples = &samples;
    let w = camera.width();
    let per_row: Vec<Vec<Vec3>> = rows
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

fn render_with<C: WorkCounter + Send>(
    world: &World,
    accel: &Accel,
    camera: &Camera,
    window: &Window,
    settings: &Settings,
    control: Control<'_>,
) -> Result<Rendered, Cancelled> {
    assert!(
        window.fits(camera.width(), camera.height()),
        "window {window} is empty or outside the {}x{} image",
        camera.width(),
        camera.height()
    );
    let tile = settings.tile();
    // The image's tiles the window overlaps, on the grid from the image's corner.
    let (tx0, ty0) = (window.x0 / tile, window.y0 / tile);
    let tiles_x = (window.x1 - 1) / tile - tx0 + 1;
    let tile_count = settings.window_tile_count(window);
    let tracer = Whitted::new(world, accel, settings);
    let samples: Vec<(Real, Real)> = sample_offsets(settings.spp)
        .into_iter()
        .map(|(dx, dy)| (dx as Real, dy as Real))
        .collect();
    let film = Mutex::new((
        Film::new(window.width(), window.height()),
        Aovs::new(settings.aovs, window.width(), window.height()),
    ));
    let done = AtomicUsize::new(0);

    let stats = (0..tile_count)
        .into_par_iter()
        .map(|i| {
            if control.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                return Err(Cancelled);
            }
            // The tile's corner on the image's grid, and the part of it inside the window.
            let gx = (tx0 + i as u32 % tiles_x) * tile;
            let gy = (ty0 + i as u32 / tiles_x) * tile;
            let x0 = gx.max(window.x0);
            let y0 = gy.max(window.y0);
            let x1 = (gx + tile).min(window.x1);
            let y1 = (gy + tile).min(window.y1);
            let tw = (x1 - x0) as usize;
            let rect = Window { x0, x1, y0, y1 };
            let mut buf = [Vec3::ZERO; (MAX_TILE_SIZE * MAX_TILE_SIZE) as usize];
            let mut aovs = Aovs::new(settings.aovs, rect.width(), rect.height());
            let mut tally = Tally::<C>::default();
            let mut counted = None;
            if !C::COUNTS && settings.aovs.has_counts() {
                // Per-pixel counts: the same packets, counted lane by lane.
                let grid = (gx, gy);
                counted = Some(
                    tracer.trace_tile_counted(camera, grid, &rect, &samples, &mut buf, &mut aovs),
                );
            } else if !C::COUNTS && LANES_ARE_SIMD {
                // Not counting work: 2x2 blocks of pixels as ray packets (same colours), the
                // blocks of the whole image's tile (from its corner), their lanes outside the
                // window inactive. Where the lanes are arrays (targets without SSE) packets
                // lose to single rays: with f64 lanes as arrays, tree rendered in 0.80 s
                // against 0.55 s ray by ray.
                let (bx0, by0) = (gx + (x0 - gx) / 2 * 2, gy + (y0 - gy) / 2 * 2);
                let surface = settings.aovs.has_surface();
                for y in (by0..y1).step_by(2) {
                    for x in (bx0..x1).step_by(2) {
                        let inside = |l: u32| {
                            let (px, py) = (x + l % 2, y + l / 2);
                            (x0..x1).contains(&px) && (y0..y1).contains(&py)
                        };
                        let active = (0..LANES as u32)
                            .filter(|&l| inside(l))
                            .fold(0, |m, l| m | 1 << l);
                        if surface {
                            // The surface AOVs from the packet's own primary hits.
                            let mut work = C::Lanes::default();
                            let (c, s) = tracer.pixels_2x2_surfaces(
                                camera,
                                (x, y),
                                active,
                                &samples,
                                &mut tally,
                                &mut work,
                            );
                            for l in (0..LANES as u32).filter(|&l| inside(l)) {
                                let (px, py) = (x + l % 2 - x0, y + l / 2 - y0);
                                let i = py as usize * tw + px as usize;
                                buf[i] = c[l as usize];
                                s.store(l as usize, &mut aovs, i);
                            }
                            continue;
                        }
                        let c = tracer.pixels_2x2(camera, (x, y), active, &samples, &mut tally);
                        for l in (0..LANES as u32).filter(|&l| inside(l)) {
                            let (px, py) = (x + l % 2 - x0, y + l / 2 - y0);
                            buf[py as usize * tw + px as usize] = c[l as usize];
                        }
                    }
                }
            } else {
                for y in y0..y1 {
                    for x in x0..x1 {
                        buf[(y - y0) as usize * tw + (x - x0) as usize] =
                            tracer.pixel(camera, x, y, &samples, &mut tally);
                    }
                }
            }
            if (C::COUNTS || !LANES_ARE_SIMD) && settings.aovs.has_surface() {
                // Traced ray by ray: the surface AOVs from a trace of each first primary ray.
                tracer.surface_aovs(camera, &rect, samples[0], &mut aovs);
            }
            {
                // A poisoned lock only means another tile panicked; the pixels are still valid.
                let mut guard = film.lock().unwrap_or_else(|e| e.into_inner());
                let (f, window_aovs) = &mut *guard;
                if !settings.aovs.is_empty() {
                    window_aovs.paste(&aovs, x0 - window.x0, y0 - window.y0);
                }
                let w = f.width as usize;
                for y in y0..y1 {
                    let row = (y - y0) as usize * tw;
                    let dst = (y - window.y0) as usize * w + (x0 - window.x0) as usize;
                    f.pixels[dst..dst + tw].copy_from_slice(&buf[row..row + tw]);
                }
            }
            if let Some(observe) = control.on_tile {
                observe(&TileDone {
                    rect,
                    rgb: &buf[..tw * rect.height() as usize],
                    aovs: &aovs,
                });
            }
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(p) = control.progress {
                p(n);
            }
            Ok(counted.unwrap_or_else(|| tally.stats()))
        })
        .try_reduce(RenderStats::default, |mut a, b| {
            a += b;
            Ok(a)
        })?;

    let (film, aovs) = film.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok(Rendered { film, stats, aovs })
}
