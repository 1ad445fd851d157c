//! One precision's world, camera, integrator and renderer, compiled twice: once in
//! [`crate::single`] and once in [`crate::double`], over the `geo` (`geometry::single` or
//! `geometry::double`) and `acc` (`accel::single` or `accel::double`) that the including module
//! names. This module owns the list of shared modules and the public names they export; they
//! name no concrete precision (geometry is `geo::Real`, radiance is f32 in both).

// Casts to the build's own scalar are no-ops in one of the two precisions.
#![allow(clippy::useless_conversion, clippy::unnecessary_cast)]

use super::{acc, geo, Marker};

mod camera;
mod lights;
mod precision_impl;
mod primary_aov;
mod render;
mod render_aov;
mod whitted;
mod whitted_packet;
mod world;
mod world_packet;

pub use camera::{Camera, FRAMING_FOV_Y_DEG};
pub use lights::{Light, Shape};
pub use render::{count_work, count_work_window, render, render_rows, render_window};
pub use render_aov::albedo;
pub use whitted::Whitted;
pub use world::{SurfacePoint, World};
