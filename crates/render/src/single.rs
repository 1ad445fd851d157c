//! The render pipeline in single precision (f32).

use accel::single as acc;
use shade::single as sh;

#[path = "pipeline.rs"]
mod pipeline;

pub use pipeline::run;
