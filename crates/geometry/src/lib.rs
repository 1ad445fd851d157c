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
//! default) and in double precision ([`double`]). Each of the two modules declares its aliases
//! ([`Real`], [`Vec3`], [`Lanes`], ...) and includes the same `per_precision.rs`, whose modules
//! are written over those aliases, so the f64 path cannot drift from the f32 path. The unit
//! tests next to the code are written over the aliases too and run in both precisions; the
//! lanes ([`lanes`]) are precision-explicit and compiled once.
//!
//! It must not know about trees, shading, scenes or files.

pub mod double;
pub mod lanes;
pub mod single;

pub use single::*;
