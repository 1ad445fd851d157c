//! The render pipeline in double precision (f64).

use accel::double as acc;
use shade::double as sh;

#[allow(clippy::duplicate_mod)] // the same pipeline as single.rs, over f64
#[path = "pipeline.rs"]
mod pipeline;

pub use pipeline::run;
