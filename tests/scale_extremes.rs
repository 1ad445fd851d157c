//! Scale and offset extremes: the example scene (`assets/example.nff`) scaled by 1e-6
//! .. 1e6 about the origin and moved 1e2 .. 1e7 away from it (`sahara::fixtures::scaled`: every
//! point mapped by `p * s + offset` in f64, so every placement shows the same picture), rendered
//! at 80x60 with none, bsp and kd in f32 and f64, each image compared with the f64 image of the
//! unmoved scene: pixels whose sRGB values differ by more than 1/255, and the max error.
//!
//! Asserted: the three accelerators make the same image bit for bit in every placement and
//! precision; no pixel is NaN or Inf; f64 matches the reference within [`TOLERANCE`] at every
//! scale and offset; f32 does too wherever [`f32_claimed`] says it works.
//!
//! What it measures (`cargo test --release --test scale_extremes -- --nocapture` prints the
//! table): f64 is within 1.8e-7 of the reference everywhere, no pixel off by 1/255; f32 is
//! within 2.3e-5 at every scale from 1e-6 to 1e6, but moved away from the origin it is off in
//! 1 pixel at 1e2, 20 at 1e3, 125 at 1e4, 712 at 1e5, 977 at 1e6 and 1877 (of 4800) at 1e7:
//! its origin offset (up to 256 ulps of the coordinates) grows to 0.016, 0.12, 1, 16 and 128
//! scene units from 1e3 to 1e7, so contact shadows and then all shadows are lost and
//! reflections start off their mirror, and at 1e7 the coordinates themselves round to half
//! units (holes, faceted spheres). The test guards the error-box origin offset
//! (`geometry::offset_ray_origin`): an offset that ignores the hit point's error bound gives
//! f64 shadow acne on the ground plane at scales 1e3 and 1e6, and an absolute offset step near
//! the origin puts f32's shadow rays past the lights at 1e-6.

use sahara::accel::{AccelKind, AccelParams};
use sahara::fixtures::scaled::{self, Diff, Placement, HEIGHT, WIDTH};
use sahara::geometry::Vec3;
use sahara::scene::Scene;
use sahara::shade::{Control, Precision, Settings, F32, F64};

const KINDS: [AccelKind; 3] = [AccelKind::None, AccelKind::Bsp, AccelKind::Kd];

/// How far an image may be from the reference and still count as the same picture.
#[derive(Debug)]
struct Tolerance {
    /// Pixels one of whose channels differs by more than 1/255 after sRGB encoding.
    differing: usize,
    /// The largest channel difference in linear RGB.
    max_error: f64,
}

/// No pixel off by 1/255, and no channel by more than 1e-4 (f32's own rounding of the unmoved
/// scene costs 2.3e-5).
const TOLERANCE: Tolerance = Tolerance {
    differing: 0,
    max_error: 1e-4,
};

/// Where f32 is claimed to make the reference picture: every scale about the origin (1e-6 ..
/// 1e6), no translation (from 1e2 away it is off, see the module's note).
fn f32_claimed(p: &Placement) -> bool {
    p.offset == 0.0 && (1e-6..=1e6).contains(&p.scale)
}

fn within(d: &Diff, t: &Tolerance) -> bool {
    d.non_finite == 0 && d.differing <= t.differing && d.max_error <= t.max_error
}

/// The image of `scene` in precision `P` with a `kind` accelerator of the default parameters.
fn render<P: Precision>(scene: &Scene, kind: AccelKind) -> Vec<Vec3> {
    let world = P::world(scene).unwrap();
    let camera = P::camera(scene.camera.as_ref(), &world, WIDTH, HEIGHT).unwrap();
    let accel = P::build_accel(kind, &world, &AccelParams::default());
    P::render(
        &world,
        &accel,
        &camera,
        &Settings::default(),
        Control::default(),
    )
    .unwrap()
    .film
    .pixels()
    .to_vec()
}

/// Renders `scene` with none, bsp and kd in one precision; asserts the images are finite and
/// identical; returns none's.
fn render_all(name: &str, precision: &str, scene: &Scene) -> Vec<Vec3> {
    let mut first: Option<Vec<Vec3>> = None;
    for kind in KINDS {
        let px = if precision == "f32" {
            render::<F32>(scene, kind)
        } else {
            render::<F64>(scene, kind)
        };
        let bad = px.iter().filter(|p| !p.is_finite()).count();
        assert_eq!(
            bad, 0,
            "{name}, {precision}, {kind}: {bad} NaN or Inf pixels"
        );
        match &first {
            None => first = Some(px),
            Some(f) => {
                let at = f.iter().zip(&px).position(|(a, b)| a != b);
                assert_eq!(at, None, "{name}, {precision}: {kind} differs from none");
            }
        }
    }
    first.unwrap()
}

/// Every placement in `precision` against the f64 reference; prints the table.
fn measure(precision: &str) -> Vec<(Placement, Diff)> {
    let base = scaled::example();
    let reference = render::<F64>(&base, AccelKind::None);
    let mut out = Vec::new();
    for p in scaled::placements() {
        let image = render_all(&p.name, precision, &scaled::scene(&p));
        let d = scaled::diff(&image, &reference, base.background);
        eprintln!(
            "{precision} {:<14} max error {:.3e}  differing {:>4} (geometry {}, darker {}, \
             lighter {})",
            p.name, d.max_error, d.differing, d.geometry, d.darker, d.lighter
        );
        out.push((p, d));
    }
    out
}

#[test]
fn f64_makes_the_reference_picture_at_every_scale_and_offset() {
    for (p, d) in measure("f64") {
        assert!(
            within(&d, &TOLERANCE),
            "f64, {}: {d:?}, beyond {TOLERANCE:?}: f64 should make the same picture at every \
             scale and offset (see geometry's offset_ray_origin)",
            p.name
        );
    }
}

#[test]
fn f32_makes_the_reference_picture_where_it_is_claimed_to() {
    let rows = measure("f32");
    let claimed: Vec<&str> = rows
        .iter()
        .filter(|(p, _)| f32_claimed(p))
        .map(|(p, _)| p.name.as_str())
        .collect();
    assert_eq!(claimed.len(), scaled::SCALES.len(), "{claimed:?}");
    for (p, d) in rows.iter().filter(|(p, _)| f32_claimed(p)) {
        assert!(
            within(d, &TOLERANCE),
            "f32, {} (claimed to work): {d:?}, beyond {TOLERANCE:?}",
            p.name
        );
    }
}
