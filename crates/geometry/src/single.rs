//! Geometry in single precision (f32; 12-byte vectors): the default, re-exported at the crate root.

geometry_in_precision!(f32, glam::Vec3, u32, u64, crate::lanes::F32x4);
