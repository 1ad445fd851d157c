//! Shading in double precision (over `geometry::double` and `accel::double`).

// The `crate::Precision` marker this precision implements.
use crate::F64 as Marker;
use ::accel::double as acc;
use ::geometry::double as geo;

#[allow(clippy::duplicate_mod)]
#[path = "per_precision.rs"]
mod per_precision;
pub use per_precision::*;
