//! One precision's accelerators, compiled twice: once in [`crate::single`] over
//! `geometry::single` and once in [`crate::double`] over `geometry::double`, from the same
//! files. The modules below reach their precision's geometry as `super::geo`.

// The duplication is the point: widening conversions to f64 (or casts to RealBits) are
// no-ops in the f64 build.
#![allow(clippy::useless_conversion, clippy::unnecessary_cast)]

use super::geo;

mod brute;
mod bsp;
mod kd;
mod packet;
mod query;
mod runtime;
mod set;
mod traverse;
mod tree;
mod validate;

pub use crate::{AccelKind, AccelParams, BspParams, KdBuild, KdParams, TreeStats};
pub use crate::{Counter, LaneCounter, LaneCounts, NoCount, OneLane, RayCounts};
pub use brute::BruteForce;
pub use bsp::BspTree;
pub use geo::{Aabb, Hit, Ray, Real};
pub use kd::{AxisCost, KdTree, SahCost};
pub use packet::{LaneMask, ALL_LANES, LANES};
pub use query::Query;
pub use runtime::Accel;
pub use set::PrimitiveSet;
pub use tree::{default_max_depth, Node, Tree, MAX_TREE_DEPTH};
pub use validate::{validate, TreeError};
