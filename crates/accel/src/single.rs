//! The accelerators in single precision (over `geometry::single`): the default, re-exported
//! at the crate root.

accel_in_precision!(single);
