//! One precision's geometry, compiled twice: once in [`crate::single`] and once in
//! [`crate::double`], over the aliases ([`Real`], [`Vec3`], [`Lanes`], [`RealBits`]) that the
//! including module declares. This module owns the list of shared modules, the public names
//! they export and the conversions between this precision's vectors and glam's. Below it, code
//! names a concrete type only where it must: f64 (and [`crate::lanes::F64x4`]) for the
//! triangle test's exact fallbacks, glam's vectors in those conversions.

// Widening conversions to f64 and casts to `RealBits` are no-ops in the f64 build.
#![allow(clippy::useless_conversion, clippy::unnecessary_cast)]

pub(crate) use super::{Lanes, Real, RealBits, Vec3};

mod aabb;
mod hit;
mod hit_packet;
mod offset;
mod offset_packet;
mod ray;
mod ray_packet;
mod sphere;
mod sphere_packet;
mod triangle;
mod triangle_packet;

pub use aabb::Aabb;
pub use hit::{Hit, PrimHit, Primitive};
pub use hit_packet::PacketHits;
pub use offset::{offset_ray_origin, offset_ray_origin_through, HIT_POINT_REL_ERROR};
pub use offset_packet::{normalize_or_lanes, normalize_or_zero_lanes, offset_ray_origin_lanes};
pub use ray::Ray;
pub use ray_packet::{lane_vec3s, vec3_lanes, RayPacket, ShearedLanes};
pub use sphere::Sphere;
pub use triangle::{clip_polygon_bounds, Triangle};

/// Whether [`Lanes`] is a SIMD register here (else an array, with which packets are slower than
/// single rays: renderers then trace ray by ray).
pub const LANES_ARE_SIMD: bool = Lanes::SIMD;

/// Rounds a double-precision vector (as scenes store them) to this precision.
#[inline]
pub fn vec3_from_f64(v: glam::DVec3) -> Vec3 {
    Vec3::new(v.x as Real, v.y as Real, v.z as Real)
}

/// A single-precision vector in this precision (exact).
#[inline]
pub fn vec3_from_f32(v: glam::Vec3) -> Vec3 {
    Vec3::new(v.x as Real, v.y as Real, v.z as Real)
}

/// A vector of this precision in f64 (exact).
#[inline]
pub fn vec3_to_f64(v: Vec3) -> glam::DVec3 {
    glam::DVec3::new(v.x as f64, v.y as f64, v.z as f64)
}
