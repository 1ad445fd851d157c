//! Shading in single precision (over `geometry::single` and `accel::single`): the default,
//! re-exported at the crate root.

// The `crate::Precision` marker this precision implements.
use crate::F32 as Marker;
use ::accel::single as acc;
use ::geometry::single as geo;

#[allow(clippy::duplicate_mod)]
#[path = "per_precision.rs"]
mod per_precision;
pub use per_precision::*;
