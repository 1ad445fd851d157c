//! The accelerators in double precision (over `geometry::double`).

use ::geometry::double as geo;

#[allow(clippy::duplicate_mod)]
#[path = "per_precision.rs"]
mod per_precision;
pub use per_precision::*;
