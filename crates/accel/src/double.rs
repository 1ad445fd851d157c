//! The accelerators in double precision (over `geometry::double`).

accel_in_precision!(double);
