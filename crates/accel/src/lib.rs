//! Acceleration structures over anything with bounds: brute force, midpoint BSP, SAH kd-tree.
//!
//! This crate owns the [`PrimitiveSet`] view of a scene's primitives (count, bounds, clipped
//! bounds, intersection by index), the query interface shared by every accelerator ([`Query`]:
//! nearest hit, any hit up to a distance, for one ray or a packet of [`LANES`] rays), the
//! accelerators themselves, their build options with validated defaults ([`KdParams`],
//! [`BspParams`]) and a tree validator ([`validate`]). Trees store primitive indices only and are queried together with the primitive
//! set they were built from. A packet's answer is, lane for lane, the single ray's.
//!
//! Every precision-dependent item exists in single precision ([`single`], re-exported at the
//! crate root) and in double precision ([`double`]), compiled from the same source files over
//! `geometry::single` and `geometry::double` (`per_precision.rs`, compiled once in each);
//! build options, kinds and statistics are shared. The unit tests next to the code run in both.
//!
//! It must not know spheres or triangles by name, nor shading, scenes or files.

mod counter;
mod params;
mod stats;

pub use counter::{Counter, LaneCounter, LaneCounts, NoCount, OneLane, RayCounts};

/// The `skip` of an any-hit query that skips no primitive.
pub const SKIP_NONE: u32 = u32::MAX;
pub use params::{
    AccelKind, AccelParams, BspParams, KdBuild, KdParams, ParamError, BINS_RANGE, DEFAULT_BINS,
    EXACT_BELOW,
};
pub use stats::TreeStats;

pub mod double;
pub mod single;

pub use single::{
    default_max_depth, validate, Aabb, Accel, AxisCost, BruteForce, BspTree, Hit, KdTree, LaneMask,
    Node, PrimitiveSet, Query, Ray, Real, SahCost, Tree, TreeError, ALL_LANES, LANES,
    MAX_TREE_DEPTH,
};
