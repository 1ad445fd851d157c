//! Geometry in single precision (f32; 12-byte vectors): the default, re-exported at the crate root.

/// Four [`Real`]s at once, for ray packets (see [`crate::lanes`]).
pub type Lanes = crate::lanes::F32x4;
/// The scalar of all geometry in this precision.
pub type Real = f32;
/// The 3-vector of all geometry in this precision.
pub type Vec3 = glam::Vec3;
/// The unsigned integer with the bits of one [`Real`] (for total orders and ulp steps).
pub type RealBits = u32;
/// An unsigned integer twice as wide as [`RealBits`] (sort keys with extra low bits).
pub type WideBits = u64;

#[allow(clippy::duplicate_mod)]
#[path = "per_precision.rs"]
mod per_precision;
pub use per_precision::*;
