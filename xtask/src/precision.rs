//! `cargo xtask precision [--quick]`: which of the f32 and f64 images of the SPD's balls is
//! right, pixel by pixel, and why they differ.
//!
//! Renders the scene in both precisions, replays each pixel's ray tree in both
//! ([`replay`], checked bit for bit against the renders), finds the first decision where the
//! two trees part ([`tree`]), and decides every pixel with an oracle in double-double
//! ([`oracle`]) twice: on the scene as given (f64) and on the scene rounded to f32, the scene
//! an f32 render holds. Each decision of the oracle carries its margin, the distance a surface
//! would have to move to flip it, which says whether a pixel is decided by more or less than
//! the scene's own rounding. Writes `target/precision/precision.{md,json}`; `--quick` runs a
//! small sphereflake at a small size in seconds (what CI can afford).

mod bvh;
mod dd;
mod oracle;
mod replay;
mod study;
mod tree;

#[cfg(test)]
mod tests;

pub use study::{run, Args};
