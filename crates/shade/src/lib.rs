//! Whitted shading: turns a Scene into a World and a World into a Film.
//!
//! This crate owns
//! - [`World`]: a [`scene::Scene`] flattened for tracing (triangles, then spheres, as one
//!   [`accel::PrimitiveSet`]) with compact per-primitive shading data;
//! - [`Camera`]: pinhole pixel rays with the peers' conventions, or a framing of the scene's
//!   bounds when the scene has no camera;
//! - [`Whitted`]: the integrator (hard shadows, Lambert + Phong, mirror reflection), matching
//!   the peer renderers' shading term for term;
//! - [`Film`] and [`render`]: a linear RGB `f32` image rendered in parallel over tiles, with
//!   [`RenderStats`] (rays and hits by kind, traversal steps, intersection tests), progress
//!   reports and cancellation through [`Control`].
//!
//! It must not know files, the command line or image formats: loading is `scene`'s job,
//! encoding and writing images is `render`'s.
//!
//! ```
//! use shade::{render, Camera, Control, Settings, World};
//! use scene::{Light, Scene, SphereDesc};
//! use glam::Vec3;
//!
//! let scene = Scene {
//!     spheres: vec![SphereDesc { center: Vec3::ZERO, radius: 1.0, material: 0 }],
//!     lights: vec![Light { position: Vec3::new(0.0, 0.0, 5.0), color: None }],
//!     ..Scene::default()
//! };
//! let world = World::new(&scene).unwrap();
//! let accel = accel::Accel::build(accel::AccelKind::None, &world);
//! let camera = Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 45.0, 8, 8).unwrap();
//! let out = render(&world, &accel, &camera, &Settings::default(), Control::default()).unwrap();
//! assert_eq!(out.stats.rays.primary, 64);
//! assert!(out.film.get(4, 4).x > 0.5); // the lit sphere's centre
//! ```

mod camera;
mod film;
mod stats;
mod whitted;
mod world;

pub use camera::{Camera, CameraError, FRAMING_FOV_Y_DEG};
pub use film::{
    render, Cancelled, Control, Film, Rendered, Settings, DEFAULT_MAX_DEPTH, DEFAULT_TILE_SIZE,
    MAX_TILE_SIZE,
};
pub use stats::{ByKind, RenderStats, Tally, WorkCounter};
pub use whitted::Whitted;
pub use world::{light_intensity, PointLight, SurfacePoint, World, WorldError};

#[cfg(test)]
mod tests;
