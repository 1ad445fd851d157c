//! Deterministic fixtures shared by the benches, the tests and `cargo xtask`: random primitive
//! soups ([`soups`], re-exported here), small scenes at the numerical extremes ([`extreme`]) and
//! the example scene scaled and moved ([`scaled`]). Each is identical on every machine, so that
//! figures measured on them can be compared run to run.

pub mod extreme;
pub mod scaled;
mod soups;

pub use soups::{random_rays, random_spheres, random_triangles, Rng};

#[cfg(test)]
mod tests;
