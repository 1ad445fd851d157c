//! The accelerators in single precision (over `geometry::single`): the default, re-exported
//! at the crate root.

use ::geometry::single as geo;

#[allow(clippy::duplicate_mod)]
#[path = "per_precision.rs"]
mod per_precision;
pub use per_precision::*;
