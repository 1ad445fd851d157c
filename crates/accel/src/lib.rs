//! Acceleration structures over anything with bounds: brute force, midpoint BSP, SAH kd-tree.
//!
//! This crate owns the [`PrimitiveSet`] view of a scene's primitives (count, bounds, clipped
//! bounds, intersection by index), the query interface shared by every accelerator (nearest hit,
//! any hit up to a distance, for one ray or a packet of [`LANES`] rays), and the accelerators
//! themselves. Trees store primitive indices only and are queried together with the primitive
//! set they were built from. A packet's answer is, lane for lane, the single ray's.
//!
//! Every precision-dependent item exists in single precision ([`single`], re-exported at the
//! crate root) and in double precision ([`double`]), compiled from the same source files over
//! `geometry::single` and `geometry::double`; build options, kinds and statistics are shared.
//! The unit tests next to the code run on [`single`]; the integration tests exercise [`double`].
//!
//! It must not know spheres or triangles by name, nor shading, scenes or files.

mod counter;
mod params;
mod stats;

pub use counter::{Counter, NoCount, RayCounts};

/// The `skip` of an any-hit query that skips no primitive.
pub const SKIP_NONE: u32 = u32::MAX;
pub use params::{AccelKind, AccelParams, BspParams, KdBuild, KdParams, DEFAULT_BINS, EXACT_BELOW};
pub use stats::TreeStats;

/// Declares one precision's accelerators from the shared source files over `geometry::$geo`.
macro_rules! accel_in_precision {
    ($geo:ident) => {
        pub use crate::{Counter, NoCount, RayCounts};
        use ::geometry::$geo as geo;
        pub use geo::{Aabb, Hit, Ray, Real};

        // Each precision compiles the same files: the duplication is the point, and widening
        // conversions to f64 (or casts to RealBits) are no-ops in the f64 build.
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "binned.rs"]
        mod binned;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "brute.rs"]
        mod brute;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "bsp.rs"]
        mod bsp;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "kd.rs"]
        mod kd;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "packet.rs"]
        mod packet;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "query.rs"]
        mod query;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "runtime.rs"]
        mod runtime;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "set.rs"]
        mod set;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "traverse.rs"]
        mod traverse;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "tree.rs"]
        mod tree;

        pub use crate::{AccelKind, AccelParams, BspParams, KdBuild, KdParams, TreeStats};
        pub use brute::BruteForce;
        pub use bsp::BspTree;
        pub use kd::{AxisCost, KdTree, SahCost};
        pub use packet::{LaneMask, ALL_LANES, LANES};
        pub use query::Query;
        pub use runtime::Accel;
        pub use set::PrimitiveSet;
        pub use tree::{default_max_depth, Node, Tree, MAX_TREE_DEPTH};
    };
}

#[cfg(not(test))]
pub mod double;
pub mod single;

pub use single::{
    default_max_depth, Aabb, Accel, AxisCost, BruteForce, BspTree, Hit, KdTree, LaneMask, Node,
    PrimitiveSet, Query, Ray, Real, SahCost, Tree, ALL_LANES, LANES, MAX_TREE_DEPTH,
};
