//! `cargo xtask tradeoff` in single precision (f32): the crate roots' API.

use sahara::accel::single as acc;
use sahara::shade::single as sh;

#[path = "precision.rs"]
mod precision;

pub use precision::*;
