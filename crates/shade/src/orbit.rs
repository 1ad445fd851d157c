//! Frame sequences that orbit the scene: a look-at view turned about its look-at point, around
//! its up axis (a turntable), in f64 as scene files give views, so that both precisions see
//! the same camera positions.

use glam::DVec3;

/// `view` turned by `degrees` about the vertical line through its look-at point `at`, the
/// line along `view.up` (the given up vector, not the one made perpendicular to the view
/// direction: the camera keeps its height above the plane perpendicular to `up`, and the
/// horizon stays level). Positive angles turn counter-clockwise seen from the tip of `up`
/// (the right-hand rule). `at`, `up` and the field of view are kept.
///
/// Rodrigues' rotation formula, `v cos t + (k x v) sin t + k (k . v) (1 - cos t)` for
/// `v = from - at` and the unit axis `k`. An angle of 0 (and a zero up vector) returns `view`
/// unchanged, bit for bit: frame 0 of a sequence is the scene's own camera.
pub fn orbit(view: &scene::Camera, degrees: f64) -> scene::Camera {
    let k = view.up.normalize_or_zero();
    if degrees == 0.0 || k == DVec3::ZERO || !degrees.is_finite() {
        return *view;
    }
    let (sin, cos) = degrees.to_radians().sin_cos();
    let v = view.from - view.at;
    let turned = v * cos + k.cross(v) * sin + k * k.dot(v) * (1.0 - cos);
    scene::Camera {
        from: view.at + turned,
        ..*view
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view() -> scene::Camera {
        scene::Camera {
            from: DVec3::new(0.0, 2.0, 5.0),
            at: DVec3::new(0.0, 1.0, 0.0),
            up: DVec3::new(0.0, 3.0, 0.0),
            fov_y_deg: 40.0,
            hither: 1.0,
        }
    }

    #[test]
    fn quarter_turns_follow_the_right_hand_rule_about_up() {
        let v = view();
        assert_eq!(orbit(&v, 0.0), v);
        // +90 degrees about +y takes +z to +x.
        let q = orbit(&v, 90.0);
        assert!(
            (q.from - DVec3::new(5.0, 2.0, 0.0)).length() < 1e-12,
            "{q:?}"
        );
        assert_eq!((q.at, q.up, q.fov_y_deg, q.hither), (v.at, v.up, 40.0, 1.0));
        let h = orbit(&v, 180.0);
        assert!(
            (h.from - DVec3::new(0.0, 2.0, -5.0)).length() < 1e-12,
            "{h:?}"
        );
        // Distance to the look-at point and height along up are kept at any angle.
        for deg in [17.0, -33.5, 271.0] {
            let o = orbit(&v, deg);
            assert!(((o.from - o.at).length() - (v.from - v.at).length()).abs() < 1e-12);
            assert!((o.from.y - v.from.y).abs() < 1e-12);
        }
        let full = orbit(&v, 360.0);
        assert!((full.from - v.from).length() < 1e-12);
    }

    #[test]
    fn a_zero_up_vector_leaves_the_view_alone() {
        let v = scene::Camera {
            up: DVec3::ZERO,
            ..view()
        };
        assert_eq!(orbit(&v, 45.0), v);
    }
}
