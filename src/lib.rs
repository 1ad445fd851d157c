//! sahara: a fast, numerically robust Whitted ray tracer built on spatial subdivision.
//!
//! This facade re-exports the layers so that the workspace's cross-crate `tests/` and
//! `benches/` can reach them under one name.

pub use accel;
pub use geometry;
pub use scene;
pub use shade;

pub mod fixtures;
pub mod spd;
