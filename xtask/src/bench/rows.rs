//! Tracing a sample of an image's rows: how `none` is timed on scenes where a full brute-force
//! render takes hours.
//!
//! [`shade::render`] always renders a whole film, so the sample is traced here with the same
//! integrator it uses ([`Whitted::trace`] on [`Camera::ray`] of each pixel, one [`Tally`] per
//! task), in parallel over short runs of pixels of the sampled rows on the current rayon pool.

use rayon::prelude::*;
use sahara::accel::Accel;
use sahara::geometry::Vec3;
use sahara::shade::{Camera, RenderStats, Settings, Tally, Whitted, WorkCounter, World};

/// Pixels per parallel task: 16 rows of 1024 pixels make 1024 tasks, enough to balance the
/// uneven cost of pixels across two cores.
const RUN: u32 = 16;

/// The rows `stride / 2, stride / 2 + stride, ...` below `height` (every `stride`-th row, each
/// in the middle of its band); the middle row when that leaves none. A stride of 1 gives all
/// rows.
pub fn sampled_rows(height: u32, stride: u32) -> Vec<u32> {
    let stride = stride.max(1);
    let rows: Vec<u32> = (stride / 2..height).step_by(stride as usize).collect();
    if rows.is_empty() && height > 0 {
        vec![height / 2]
    } else {
        rows
    }
}

/// The pixels of `rows` (each row left to right, rows in the given order) and what tracing
/// them counted, with work counter `C` ([`sahara::accel::NoCount`] for the uncounted path).
pub fn trace_rows<C: WorkCounter + Send>(
    world: &World,
    accel: &Accel,
    camera: &Camera,
    settings: &Settings,
    rows: &[u32],
) -> (Vec<Vec3>, RenderStats) {
    let width = camera.width();
    let runs = width.div_ceil(RUN) as usize;
    let tracer = Whitted::new(world, accel, settings);
    let parts: Vec<(Vec<Vec3>, RenderStats)> = (0..rows.len() * runs)
        .into_par_iter()
        .map(|i| {
            let y = rows[i / runs];
            let x0 = (i % runs) as u32 * RUN;
            let x1 = (x0 + RUN).min(width);
            let mut tally = Tally::<C>::default();
            let pixels = (x0..x1)
                .map(|x| tracer.trace(&camera.ray(x, y), &mut tally))
                .collect();
            (pixels, tally.stats())
        })
        .collect();
    let mut pixels = Vec::with_capacity(rows.len() * width as usize);
    let mut stats = RenderStats::default();
    for (p, s) in parts {
        pixels.extend(p);
        stats += s;
    }
    (pixels, stats)
}

/// The pixels of `rows` of a full film, in the order [`trace_rows`] returns them.
pub fn film_rows(film: &sahara::shade::Film, rows: &[u32]) -> Vec<Vec3> {
    let w = film.width() as usize;
    rows.iter()
        .flat_map(|&y| {
            let start = y as usize * w;
            film.pixels()[start..start + w].iter().copied()
        })
        .collect()
}

/// The first pixel where `a` and `b` differ bit for bit, as an index, or `None` when they are
/// identical (a length mismatch counts as a difference at the shorter length).
pub fn first_difference(a: &[Vec3], b: &[Vec3]) -> Option<usize> {
    let bits = |v: &Vec3| v.to_array().map(f32::to_bits);
    a.iter()
        .zip(b)
        .position(|(p, q)| bits(p) != bits(q))
        .or((a.len() != b.len()).then(|| a.len().min(b.len())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_every_stride_th_in_the_middle_of_their_band() {
        assert_eq!(sampled_rows(1024, 64).len(), 16);
        assert_eq!(sampled_rows(1024, 64)[0], 32);
        assert_eq!(sampled_rows(1024, 64)[15], 992);
        assert_eq!(sampled_rows(16, 4), vec![2, 6, 10, 14]);
        assert_eq!(sampled_rows(5, 1), vec![0, 1, 2, 3, 4]);
        assert_eq!(sampled_rows(16, 64), vec![8]);
        assert_eq!(sampled_rows(3, 0), vec![0, 1, 2]);
    }

    #[test]
    fn differences_are_bitwise() {
        let a = [Vec3::ZERO, Vec3::ONE];
        assert_eq!(first_difference(&a, &a), None);
        assert_eq!(first_difference(&a, &[Vec3::ZERO, Vec3::X]), Some(1));
        assert_eq!(first_difference(&a, &a[..1]), Some(1));
        // -0.0 == 0.0 as numbers, but not as pixels bit for bit.
        assert_eq!(
            first_difference(&[Vec3::ZERO], &[Vec3::splat(-0.0)]),
            Some(0)
        );
    }
}
