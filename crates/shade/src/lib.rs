//! Whitted shading: turns a Scene into a World and a World into a Film.
//!
//! This crate owns
//! - [`World`]: a [`scene::Scene`] flattened for tracing (triangles, then spheres, as one
//!   [`accel::PrimitiveSet`]) with compact per-primitive shading data;
//! - [`Camera`]: pinhole pixel rays with the peers' conventions, or a framing of the scene's
//!   bounds when the scene has no camera; [`orbit`] turns a view about its look-at point, for
//!   frame sequences;
//! - [`Whitted`]: the integrator (hard shadows, Lambert + Phong, mirror reflection), matching
//!   the peer renderers' shading term for term, and refraction through transmitters (NFF's `T`
//!   and index of refraction), which the peers ignore;
//! - [`Film`] and [`render`]: a linear RGB `f32` image rendered in parallel over tiles (2x2
//!   pixel blocks as ray packets), with [`RenderStats`] (rays and hits by kind), progress
//!   reports and cancellation through [`Control`]; [`count_work`], a separate pass that traces
//!   ray by ray and also counts the accelerator's traversal steps and intersection tests;
//!   [`render_window`] and [`count_work_window`], the same of a [`Window`] of the image (a
//!   crop, a tile of a frame split over machines: every pixel as the whole render has it);
//!   [`render_rows`], the same pixels for a few rows of the image;
//! - [`aov`]: the per-pixel channels a render can write beside the colour (depth, normal,
//!   albedo, primitive, and the work counts of each pixel's rays), asked for in
//!   [`Settings::aovs`] and returned in [`Rendered::aovs`].
//!
//! The world, camera, integrator and renderer exist in single precision ([`single`],
//! re-exported at the crate root) and in double precision ([`double`]), compiled from the
//! same source files (`per_precision.rs` and the modules it lists) over `geometry`'s and
//! `accel`'s two precisions; radiance, the film, settings and statistics are f32 and shared.
//! Unit tests of the shared files run in both. [`Precision`], implemented by [`F32`] and
//! [`F64`], names one precision's types and functions, for callers generic over it.
//!
//! It must not know files, the command line or image formats: loading is `scene`'s job,
//! encoding and writing images is `render`'s.
//!
//! ```
//! use shade::{render, Camera, Control, Settings, World};
//! use scene::{Light, Scene, SphereDesc};
//! use glam::{DVec3, Vec3};
//!
//! let scene = Scene {
//!     spheres: vec![SphereDesc { center: DVec3::ZERO, radius: 1.0, material: 0 }],
//!     lights: vec![Light { position: DVec3::new(0.0, 0.0, 5.0), color: None }],
//!     ..Scene::default()
//! };
//! let world = World::new(&scene).unwrap();
//! let accel = accel::Accel::build(accel::AccelKind::None, &world);
//! let camera = Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 45.0, 8, 8).unwrap();
//! let out = render(&world, &accel, &camera, &Settings::default(), Control::default()).unwrap();
//! assert_eq!(out.stats.rays.primary, 64);
//! assert!(out.film.get(4, 4).x > 0.5); // the lit sphere's centre
//!
//! // The same in double precision: same API under `double`, same (f32) film.
//! let world = shade::double::World::new(&scene).unwrap();
//! let accel = accel::double::Accel::build(accel::AccelKind::Kd, &world);
//! let camera = shade::double::Camera::look_at(
//!     DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, DVec3::Y, 45.0, 8, 8).unwrap();
//! let out64 = shade::double::render(&world, &accel, &camera, &Settings::default(),
//!     Control::default()).unwrap();
//! assert!((out64.film.get(4, 4) - out.film.get(4, 4)).abs().max_element() < 1e-5);
//! ```

pub mod aov;
mod errors;
mod film;
mod orbit;
mod precision;
mod stats;

pub use aov::{Aov, AovError, AovSet, Aovs, PixelAov, TileDone};
pub use errors::{CameraError, WorldError};
pub use film::{
    sample_offsets, Cancelled, Control, Film, Rendered, Settings, Window, DEFAULT_MAX_DEPTH,
    DEFAULT_TILE_SIZE, MAX_SPP, MAX_TILE_SIZE,
};
pub use orbit::orbit;
pub use precision::{Precision, WorldFigures, F32, F64};
pub use stats::{ByKind, RenderStats, Tally, WorkCounter};

/// Linear RGB radiance: f32 in both precisions (colours need no more).
pub type Color = glam::Vec3;

/// The intensity of light `color` in a scene of `light_count` lights, as the peers compute it:
/// the light's colour (white when the file gives none) times `1/sqrt(light_count)`.
///
/// This is the SPD convention for renderers other than NFF's own. Note that the peers
/// (`embree_whitted.c`, `nff2pov.py`) apply the `1/sqrt(n)` scale to coloured lights as well,
/// and so does sahara, so that images compare pixel for pixel.
pub fn light_intensity(color: Option<Color>, light_count: usize) -> Color {
    let scale = if light_count == 0 {
        1.0
    } else {
        1.0 / (light_count as f32).sqrt()
    };
    color.unwrap_or(Color::ONE) * scale
}

pub mod double;
pub mod single;

pub use single::{
    albedo, count_work, count_work_window, render, render_rows, render_window, Camera, PointLight,
    SurfacePoint, Whitted, World, FRAMING_FOV_Y_DEG,
};

#[cfg(test)]
mod tests;
