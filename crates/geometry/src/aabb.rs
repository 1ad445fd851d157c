//! Axis-aligned boxes, [`Aabb`]: union, intersection, splits at a plane, surface area (the
//! SAH's measure) and the slab test that clips a ray to a box, with its rules for zero
//! directions and NaN.

use super::{Ray, Real, Vec3};

/// An axis-aligned box, closed on all sides. The empty box has `min > max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    /// The empty box: the identity of [`Aabb::union`].
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(Real::INFINITY),
        max: Vec3::splat(Real::NEG_INFINITY),
    };

    pub fn new(min: Vec3, max: Vec3) -> Self {
        Aabb { min, max }
    }

    /// The smallest box holding all `points`.
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Self {
        points.into_iter().fold(Aabb::EMPTY, |b, p| b.grow(p))
    }

    /// True if the box holds no point (also for NaN bounds).
    #[inline]
    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }

    #[inline]
    pub fn grow(self, p: Vec3) -> Self {
        Aabb {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    #[inline]
    pub fn union(self, o: Aabb) -> Self {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    /// The common part of two boxes (possibly empty).
    #[inline]
    pub fn intersection(self, o: Aabb) -> Self {
        Aabb {
            min: self.min.max(o.min),
            max: self.max.min(o.max),
        }
    }

    /// The two halves of the box cut by the plane `axis k = pos`: below, above.
    #[inline]
    pub fn split_at(&self, k: usize, pos: Real) -> (Aabb, Aabb) {
        let (mut below, mut above) = (*self, *self);
        below.max[k] = pos;
        above.min[k] = pos;
        (below, above)
    }

    /// Edge lengths (zero or negative for flat or empty boxes).
    #[inline]
    pub fn extent(&self) -> Vec3 {
        self.max - self.min
    }

    /// Surface area; 0 for empty boxes, never NaN for finite boxes.
    #[inline]
    pub fn surface_area(&self) -> Real {
        if self.is_empty() {
            return 0.0;
        }
        let e = self.extent();
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    /// The axis of the longest edge (x on ties).
    pub fn longest_axis(&self) -> usize {
        let e = self.extent();
        if e.x >= e.y && e.x >= e.z {
            0
        } else if e.y >= e.z {
            1
        } else {
            2
        }
    }

    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// Slab test (Kay & Kajiya): the parameter interval `[t0, t1]` of the ray inside the box,
    /// clipped to `[t_min, t_max]`, or `None`.
    ///
    /// # Numerical robustness
    /// A zero direction component (+0 or -0) makes its inverse infinite. The slab bounds are then
    /// ±inf, or NaN (`0 * inf`) when the origin lies exactly on a slab face. A NaN bound is read as
    /// "no constraint" (the origin is on the closed face, so inside the slab); an origin strictly
    /// outside gives an interval at ±inf that empties the result. A ray with a NaN origin or
    /// direction makes both bounds of a slab NaN, and is a miss: no NaN ever becomes a hit.
    pub fn intersect_ray(&self, ray: &Ray, t_min: Real, t_max: Real) -> Option<(Real, Real)> {
        let mut t0 = t_min;
        let mut t1 = t_max;
        for k in 0..3 {
            let inv = ray.inv_dir[k];
            let a = (self.min[k] - ray.origin[k]) * inv;
            let b = (self.max[k] - ray.origin[k]) * inv;
            if a.is_nan() && b.is_nan() {
                return None;
            }
            let (near, far) = if inv >= 0.0 { (a, b) } else { (b, a) };
            // Comparisons with NaN are false: a NaN bound leaves the interval unchanged.
            if near > t0 {
                t0 = near;
            }
            if far < t1 {
                t1 = far;
            }
        }
        (t0 <= t1).then_some((t0, t1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Aabb {
        Aabb::new(Vec3::ZERO, Vec3::ONE)
    }

    #[test]
    fn slab_with_zero_and_negative_zero_directions() {
        let b = unit();
        let zeros: [Real; 2] = [0.0, -0.0];
        for dz in zeros {
            // Inside the x/y slabs, moving along +x with a zero (or -0) z component.
            let r = Ray::new(Vec3::new(-1.0, 0.5, 0.5), Vec3::new(1.0, 0.0, dz));
            assert_eq!(b.intersect_ray(&r, 0.0, Real::INFINITY), Some((1.0, 2.0)));
            // Outside the z slab: never a hit, whatever the sign of the zero.
            let r = Ray::new(Vec3::new(-1.0, 0.5, 1.5), Vec3::new(1.0, 0.0, dz));
            assert_eq!(b.intersect_ray(&r, 0.0, Real::INFINITY), None);
            let r = Ray::new(Vec3::new(-1.0, 0.5, -0.5), Vec3::new(1.0, dz, dz));
            assert_eq!(b.intersect_ray(&r, 0.0, Real::INFINITY), None);
        }
    }

    #[test]
    fn slab_with_origin_on_a_face_and_zero_direction_is_inside() {
        let b = unit();
        let faces: [(Real, Real); 4] = [(0.0, 0.0), (0.0, -0.0), (1.0, 0.0), (1.0, -0.0)];
        for (z, dz) in faces {
            let r = Ray::new(Vec3::new(-1.0, 0.5, z), Vec3::new(1.0, 0.0, dz));
            // 0 * inf is NaN on the z slab: the ray lies in the face, which belongs to the box.
            assert_eq!(
                b.intersect_ray(&r, 0.0, Real::INFINITY),
                Some((1.0, 2.0)),
                "z={z} dz={dz}"
            );
        }
    }

    #[test]
    fn slab_never_reports_nan_as_hit() {
        let b = unit();
        let mut r = Ray::new(Vec3::new(0.5, 0.5, 0.5), Vec3::X);
        r.origin.y = Real::NAN;
        assert_eq!(b.intersect_ray(&r, 0.0, Real::INFINITY), None);
        let mut r = Ray::new(Vec3::new(0.5, 0.5, 0.5), Vec3::X);
        r.inv_dir.z = Real::NAN;
        assert_eq!(b.intersect_ray(&r, 0.0, Real::INFINITY), None);
    }

    #[test]
    fn slab_negative_direction_and_inside_origin() {
        let b = unit();
        let r = Ray::new(Vec3::new(0.5, 0.5, 0.5), Vec3::new(0.0, -1.0, 0.0));
        assert_eq!(b.intersect_ray(&r, 0.0, Real::INFINITY), Some((0.0, 0.5)));
        let r = Ray::new(Vec3::new(2.0, 2.0, 2.0), Vec3::new(-1.0, -1.0, -1.0));
        assert_eq!(b.intersect_ray(&r, 0.0, Real::INFINITY), Some((1.0, 2.0)));
        // Pointing away.
        let r = Ray::new(Vec3::new(2.0, 2.0, 2.0), Vec3::new(1.0, 1.0, 1.0));
        assert_eq!(b.intersect_ray(&r, 0.0, Real::INFINITY), None);
    }

    #[test]
    fn flat_and_empty_boxes() {
        let flat = Aabb::new(Vec3::new(0.0, 0.0, 0.5), Vec3::new(1.0, 1.0, 0.5));
        assert_eq!(flat.surface_area(), 2.0);
        assert!(!flat.is_empty());
        assert!(Aabb::EMPTY.is_empty());
        assert_eq!(Aabb::EMPTY.surface_area(), 0.0);
        let r = Ray::new(Vec3::new(0.5, 0.5, 2.0), Vec3::new(0.0, 0.0, -1.0));
        assert_eq!(
            flat.intersect_ray(&r, 0.0, Real::INFINITY),
            Some((1.5, 1.5))
        );
    }
}
