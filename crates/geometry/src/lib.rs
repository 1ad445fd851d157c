//! Rays, boxes and primitives, with robust ray/primitive intersection on glam.
//!
//! This crate owns the numeric core of sahara: the scalar and vector types ([`Real`], [`Vec3`]),
//! [`Ray`], [`Aabb`], the two primitives ([`Triangle`], [`Sphere`]), the small `Copy` hit records
//! and the [`Primitive`] trait (bounds, bounds clipped to a box, intersection) through which the
//! acceleration structures see primitives; and, for ray packets, four scalars at once
//! ([`lanes`]), [`RayPacket`] and the four-ray triangle and sphere tests, which answer every
//! lane exactly as the single-ray tests do.
//!
//! # Two precisions, one source
//! Every type exists in single precision ([`single`], re-exported at the crate root: the
//! default) and in double precision ([`double`]). Both modules are compiled from the same source
//! files with different [`Real`]/[`Vec3`] aliases, so the f64 path cannot drift from the f32
//! path. The unit tests next to the code are written for f32 and run on [`single`]; the
//! integration tests (`tests/` of the workspace) exercise [`double`].
//!
//! It must not know about trees, shading, scenes or files.

/// Declares one precision's geometry from the shared source files.
macro_rules! geometry_in_precision {
    ($real:ty, $vec:ty, $bits:ty, $wide:ty, $lanes:ty) => {
        /// Four [`Real`]s at once, for ray packets (see [`crate::lanes`]).
        pub type Lanes = $lanes;
        /// Whether [`Lanes`] is a SIMD register here (else an array, with which packets are
        /// slower than single rays: renderers then trace ray by ray).
        pub const LANES_ARE_SIMD: bool = <$lanes>::SIMD;
        /// The scalar of all geometry in this precision.
        pub type Real = $real;
        /// The 3-vector of all geometry in this precision.
        pub type Vec3 = $vec;
        /// The unsigned integer with the bits of one [`Real`] (for total orders and ulp steps).
        pub type RealBits = $bits;
        /// An unsigned integer twice as wide as [`RealBits`] (sort keys with extra low bits).
        pub type WideBits = $wide;

        // Each precision compiles the same files: the duplication is the point, and widening
        // conversions to f64 (or casts to RealBits) are no-ops in the f64 build.
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "aabb.rs"]
        mod aabb;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "hit.rs"]
        mod hit;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "offset.rs"]
        mod offset;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "ray.rs"]
        mod ray;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "sphere.rs"]
        mod sphere;
        #[allow(
            clippy::duplicate_mod,
            clippy::useless_conversion,
            clippy::unnecessary_cast
        )]
        #[path = "triangle.rs"]
        mod triangle;

        pub use aabb::Aabb;
        pub use hit::{Hit, PacketHits, PrimHit, Primitive};
        pub use offset::{
            normalize_or_lanes, normalize_or_zero_lanes, offset_ray_origin,
            offset_ray_origin_lanes, HIT_POINT_REL_ERROR,
        };
        pub use ray::{lane_vec3s, vec3_lanes, Ray, RayPacket, ShearedLanes};
        pub use sphere::Sphere;
        pub use triangle::{clip_polygon_bounds, Triangle};

        /// Rounds a double-precision vector (as scenes store them) to this precision.
        #[inline]
        #[allow(clippy::unnecessary_cast)]
        pub fn vec3_from_f64(v: glam::DVec3) -> Vec3 {
            <$vec>::new(v.x as $real, v.y as $real, v.z as $real)
        }

        /// A single-precision vector in this precision (exact).
        #[inline]
        #[allow(clippy::unnecessary_cast)]
        pub fn vec3_from_f32(v: glam::Vec3) -> Vec3 {
            <$vec>::new(v.x as $real, v.y as $real, v.z as $real)
        }

        /// A vector of this precision in f64 (exact).
        #[inline]
        #[allow(clippy::unnecessary_cast)]
        pub fn vec3_to_f64(v: Vec3) -> glam::DVec3 {
            glam::DVec3::new(v.x as f64, v.y as f64, v.z as f64)
        }
    };
}

pub mod lanes;
pub mod single;

#[cfg(not(test))]
pub mod double;

pub use single::*;
