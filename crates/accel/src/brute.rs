use super::geo::{Hit, Ray, Real};
use super::{Counter, PrimitiveSet};

/// No acceleration: every query tests every primitive, in index order.
///
/// The oracle of the test suite: a tree is correct when it returns what this returns.
#[derive(Debug, Clone, Copy)]
pub struct BruteForce {
    len: u32,
}

impl BruteForce {
    pub fn new<S: PrimitiveSet + ?Sized>(prims: &S) -> Self {
        BruteForce {
            len: prims.len() as u32,
        }
    }

    /// The nearest hit with `0 < t <= t_max`; on equal `t` the lowest index (the first tested).
    pub fn nearest<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        c: &mut C,
    ) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut t_best = t_max;
        for i in 0..self.len {
            c.intersection_test();
            if let Some(h) = prims.intersect(i, ray, t_best) {
                // Strictly nearer only: an equal t keeps the lower index found first.
                if best.is_none_or(|b| h.t < b.t) {
                    t_best = h.t;
                    best = Some(h);
                }
            }
        }
        best
    }

    /// Whether any primitive is hit with `0 < t <= t_max`.
    pub fn occluded<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        c: &mut C,
    ) -> bool {
        self.occluder(prims, ray, t_max, crate::SKIP_NONE, c)
            .is_some()
    }

    /// The lowest-index primitive other than `skip` hit with `0 < t <= t_max`, if any.
    pub fn occluder<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        skip: u32,
        c: &mut C,
    ) -> Option<u32> {
        (0..self.len).find(|&i| {
            i != skip && {
                c.intersection_test();
                prims.intersect(i, ray, t_max).is_some()
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Accel, AccelKind, RayCounts};
    use geometry::{Sphere, Vec3};

    #[test]
    fn nearest_and_ties_by_lowest_index() {
        let spheres = vec![
            Sphere::new(Vec3::new(0.0, 0.0, 10.0), 1.0),
            Sphere::new(Vec3::new(0.0, 0.0, 5.0), 1.0),
            Sphere::new(Vec3::new(0.0, 0.0, 5.0), 1.0),
        ];
        let accel = Accel::build(AccelKind::None, &spheres);
        let r = Ray::new(Vec3::ZERO, Vec3::Z);
        let h = accel.nearest(&spheres, &r, Real::INFINITY).unwrap();
        assert_eq!((h.prim, h.t), (1, 4.0));
        assert!(accel.occluded(&spheres, &r, 4.0));
        assert!(!accel.occluded(&spheres, &r, 3.9));
        let mut c = RayCounts::default();
        accel.nearest_counted(&spheres, &r, Real::INFINITY, &mut c);
        assert_eq!(c.intersection_tests, 3);
        // An empty set never hits.
        let none: Vec<Sphere> = Vec::new();
        let accel = Accel::build(AccelKind::None, &none);
        assert!(accel.nearest(&none, &r, Real::INFINITY).is_none());
    }
}
