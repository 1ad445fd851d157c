//! Shading in double precision (over `geometry::double` and `accel::double`).

shade_in_precision!(double);
