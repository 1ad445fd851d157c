//! Shading in single precision (over `geometry::single` and `accel::single`): the default,
//! re-exported at the crate root.

shade_in_precision!(single);
