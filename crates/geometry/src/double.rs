//! Geometry in double precision (f64): for scenes far from the origin or at extreme scales.

geometry_in_precision!(f64, glam::DVec3, u64, u128, crate::lanes::F64x4);
