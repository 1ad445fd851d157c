//! `--exposure EV`: the image scaled by `2^EV` before it is encoded, as a camera's exposure
//! scales what reaches the sensor (photometric glTF lights give radiances in physical units, a
//! sunlit scene far above 1).
//!
//! The scale applies to the linear pixels themselves, so to both formats: a PNG gets the
//! scaled values through the sRGB curve (or as they are with `--linear-png`), an EXR stores
//! them. Scaling the EXR too keeps the farm consistent: the tiles of a frame carry the exposed
//! pixels, `render assemble` joins them as they are, and its PNG is the one-machine PNG; the
//! exposure is part of the EXR's identity (when not 0), so tiles of different exposures are
//! refused. At 0 (the default) nothing is scaled: the pixels are the renderer's, bit for bit.

use shade::Film;

/// The largest exposure, in stops either way: `2^±EV` stays a normal, finite f32 scale.
pub const MAX_EXPOSURE: f32 = 100.0;

/// Parses `--exposure`: a finite number of stops within ±[`MAX_EXPOSURE`].
pub fn parse_exposure(s: &str) -> Result<f32, String> {
    let ev: f32 = s.parse().map_err(|e| format!("{e}"))?;
    if ev.is_finite() && ev.abs() <= MAX_EXPOSURE {
        Ok(ev)
    } else {
        Err(format!(
            "{s} is not a finite number of stops in -{MAX_EXPOSURE}..={MAX_EXPOSURE}"
        ))
    }
}

/// The linear factor of `ev` stops, `2^ev` (exact for whole stops).
pub fn factor(ev: f32) -> f32 {
    2f64.powf(f64::from(ev)) as f32
}

/// `film` with every pixel scaled by `2^ev`; `None` at `ev = 0` (the film as it is).
pub fn exposed(film: &Film, ev: f32) -> Option<Film> {
    if ev == 0.0 {
        return None;
    }
    let k = factor(ev);
    Film::from_pixels(
        film.width(),
        film.height(),
        film.pixels().iter().map(|p| *p * k).collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn whole_stops_scale_exactly() {
        assert_eq!(factor(1.0), 2.0);
        assert_eq!(factor(-2.0), 0.25);
        assert_eq!(factor(10.0), 1024.0);
        assert!((factor(0.5) - std::f32::consts::SQRT_2).abs() < 1e-6);
        let film = Film::from_pixels(2, 1, vec![Vec3::new(0.1, 0.2, 0.3), Vec3::ONE]).unwrap();
        assert!(exposed(&film, 0.0).is_none());
        let twice = exposed(&film, 1.0).unwrap();
        assert_eq!(twice.pixels(), [Vec3::new(0.2, 0.4, 0.6), Vec3::splat(2.0)]);
    }

    #[test]
    fn exposures_are_checked() {
        assert_eq!(parse_exposure("-1.5"), Ok(-1.5));
        for bad in ["nan", "inf", "-inf", "101", "-1e30", "one"] {
            assert!(parse_exposure(bad).is_err(), "{bad}");
        }
        assert!(factor(MAX_EXPOSURE).is_normal() && factor(-MAX_EXPOSURE).is_normal());
    }
}
