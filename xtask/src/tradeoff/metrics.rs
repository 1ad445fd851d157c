//! Image error metrics and the Pareto front of `cargo xtask tradeoff`.
//!
//! Images are linear RGB `f32` films (unclamped). RMSE and max error are taken over every
//! channel of every pixel in linear RGB; the sRGB share counts pixels one of whose channels
//! differs by more than `1/255` once both are clamped to `[0, 1]` and sRGB-encoded (continuous
//! values, before rounding to 8 bits); FLIP (NVIDIA's perceptual metric, LDR variant, through
//! the `nv-flip` crate) compares the 8-bit sRGB images. (The trees' SAH cost is per precision,
//! in `precision.rs`; its test is here.)

use sahara::geometry::Vec3;

/// The sRGB transfer function (IEC 61966-2-1) of a linear value clamped to `[0, 1]`, in f64.
pub fn srgb(c: f32) -> f64 {
    let c = f64::from(c).clamp(0.0, 1.0);
    if c.is_nan() {
        0.0
    } else if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Root mean square of the channel differences.
pub fn rmse(a: &[Vec3], b: &[Vec3]) -> f64 {
    assert_eq!(a.len(), b.len(), "images of different sizes");
    if a.is_empty() {
        return 0.0;
    }
    let sum: f64 = a
        .iter()
        .zip(b)
        .map(|(p, q)| {
            let d = (*p - *q).as_dvec3();
            d.dot(d)
        })
        .sum();
    (sum / (3 * a.len()) as f64).sqrt()
}

/// The largest channel difference.
pub fn max_error(a: &[Vec3], b: &[Vec3]) -> f64 {
    assert_eq!(a.len(), b.len(), "images of different sizes");
    a.iter()
        .zip(b)
        .map(|(p, q)| f64::from((*p - *q).abs().max_element()))
        .fold(0.0, f64::max)
}

/// The share (0..=1) of pixels one of whose sRGB-encoded channels differs by more than 1/255.
pub fn srgb_diff_share(a: &[Vec3], b: &[Vec3]) -> f64 {
    assert_eq!(a.len(), b.len(), "images of different sizes");
    if a.is_empty() {
        return 0.0;
    }
    let n = a
        .iter()
        .zip(b)
        .filter(|(p, q)| (0..3).any(|k| (srgb(p[k]) - srgb(q[k])).abs() > 1.0 / 255.0))
        .count();
    n as f64 / a.len() as f64
}

/// The image as 8-bit sRGB, RGB interleaved, rounded to nearest.
pub fn to_srgb8(px: &[Vec3]) -> Vec<u8> {
    px.iter()
        .flat_map(|p| p.to_array())
        .map(|c| (srgb(c) * 255.0 + 0.5) as u8)
        .collect()
}

/// Mean FLIP error (0: identical, 1: as different as can be) of `test` against `reference`,
/// both `width x height`, at FLIP's default 67 pixels per degree.
pub fn flip_mean(reference: &[Vec3], test: &[Vec3], width: u32, height: u32) -> f64 {
    let r = nv_flip::FlipImageRgb8::with_data(width, height, &to_srgb8(reference));
    let t = nv_flip::FlipImageRgb8::with_data(width, height, &to_srgb8(test));
    let err = nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    f64::from(nv_flip::FlipPool::from_image(&err).mean())
}

/// Which of `points` (cost, error), both to be minimised, are on the Pareto front: no other
/// point is at most as costly and at most as wrong and better in one of the two. Equal points
/// are all on the front.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<bool> {
    points
        .iter()
        .map(|&(c, e)| {
            !points
                .iter()
                .any(|&(c2, e2)| c2 <= c && e2 <= e && (c2 < c || e2 < e))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rmse_and_max_error_by_hand() {
        let a = [Vec3::ZERO, Vec3::ONE];
        let b = [Vec3::new(0.3, 0.0, 0.0), Vec3::new(1.0, 0.6, 1.0)];
        // Differences 0.3 and 0.4: squares 0.09 and 0.16 over 6 channels, sqrt(0.25 / 6).
        assert!((rmse(&a, &b) - (0.25f64 / 6.0).sqrt()).abs() < 1e-7);
        assert!((max_error(&a, &b) - 0.4).abs() < 1e-7);
        assert_eq!(rmse(&a, &a), 0.0);
        assert_eq!(max_error(&b, &b), 0.0);
    }

    #[test]
    fn srgb_curve_and_share() {
        assert_eq!(srgb(0.0), 0.0);
        assert!((srgb(1.0) - 1.0).abs() < 1e-12);
        assert_eq!(srgb(2.0), srgb(1.0));
        assert!((srgb(0.002) - 0.02584).abs() < 1e-8);
        // 0.5 linear is 0.7354 in sRGB.
        assert!((srgb(0.5) - 0.735_356_983).abs() < 1e-6);
        // Near black the curve is steep: a linear step of 1e-4 is 1.292e-3 in sRGB (< 1/255 =
        // 3.92e-3); 4e-4 is 5.17e-3 (> 1/255). Above 1 nothing differs after clamping.
        let a = [Vec3::ZERO, Vec3::ZERO, Vec3::splat(2.0), Vec3::splat(0.5)];
        let b = [
            Vec3::new(0.0, 1e-4, 0.0),
            Vec3::new(0.0, 0.0, 4e-4),
            Vec3::splat(3.0),
            Vec3::new(0.5, 0.5, 0.51),
        ];
        // Only pixels 1 (4e-4) and 3 (0.5 -> 0.51 is 0.7354 -> 0.7415 in sRGB) differ.
        assert_eq!(srgb_diff_share(&a, &b), 0.5);
        assert_eq!(to_srgb8(&[Vec3::new(0.0, 0.5, 1.0)]), vec![0, 188, 255]);
    }

    #[test]
    fn flip_is_zero_for_equal_images_and_grows_with_the_difference() {
        let a = vec![Vec3::splat(0.2); 16 * 16];
        let mut b = a.clone();
        assert_eq!(flip_mean(&a, &b, 16, 16), 0.0);
        b[5] = Vec3::ONE;
        let one = flip_mean(&a, &b, 16, 16);
        b[200] = Vec3::ONE;
        let two = flip_mean(&a, &b, 16, 16);
        assert!(0.0 < one && one < two && two < 1.0, "{one} {two}");
    }

    #[test]
    fn pareto_front_by_hand() {
        let p = [
            (1.0, 5.0),
            (2.0, 3.0),
            (3.0, 3.0),
            (4.0, 0.0),
            (2.0, 6.0),
            (4.0, 0.0),
        ];
        // (3, 3) is beaten by (2, 3), (2, 6) by (1, 5); both (4, 0) stay.
        assert_eq!(pareto_front(&p), vec![true, true, false, true, false, true]);
        assert_eq!(pareto_front(&[]), Vec::<bool>::new());
    }
}
