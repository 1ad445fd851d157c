//! `cargo xtask tradeoff` in double precision (f64): `accel::double` and `shade::double`.

use sahara::accel::double as acc;
use sahara::shade::double as sh;

#[allow(clippy::duplicate_mod)] // the same file as single.rs, over f64
#[path = "precision.rs"]
mod precision;

pub use precision::*;
