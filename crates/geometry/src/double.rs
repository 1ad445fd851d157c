//! Geometry in double precision (f64): for scenes far from the origin or at extreme scales.

/// Four [`Real`]s at once, for ray packets (see [`crate::lanes`]).
pub type Lanes = crate::lanes::F64x4;
/// The scalar of all geometry in this precision.
pub type Real = f64;
/// The 3-vector of all geometry in this precision.
pub type Vec3 = glam::DVec3;
/// The unsigned integer with the bits of one [`Real`] (for total orders and ulp steps).
pub type RealBits = u64;
/// An unsigned integer twice as wide as [`RealBits`] (sort keys with extra low bits).
pub type WideBits = u128;

#[allow(clippy::duplicate_mod)]
#[path = "per_precision.rs"]
mod per_precision;
pub use per_precision::*;
