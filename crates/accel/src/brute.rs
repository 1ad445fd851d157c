//! Brute force: every query tests every primitive, in index order. The oracle the trees are
//! tested against, and the accelerator of scenes too small for a tree.

use super::geo::{Hit, Ray, RayPacket, Real};
use super::{Counter, LaneCounter, LaneMask, OneLane, PrimitiveSet, Query, LANES};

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
}

/// A packet is answered lane by lane with the single-ray test.
impl Query for BruteForce {
    /// The nearest hit with `0 < t <= t_max`; on equal `t` the lowest index (the first tested).
    fn nearest_counted<S: PrimitiveSet + ?Sized, C: Counter>(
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

    /// The lowest-index primitive other than `skip` hit with `0 < t <= t_max`, if any.
    fn occluder_counted<S: PrimitiveSet + ?Sized, C: Counter>(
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

    fn nearest_packet_counted<S: PrimitiveSet + ?Sized, C: LaneCounter>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
        c: &mut C,
    ) -> [Option<Hit>; LANES] {
        std::array::from_fn(|l| {
            (active >> l & 1 != 0)
                .then(|| {
                    let mut one = OneLane {
                        lanes: &mut *c,
                        lane: l,
                    };
                    self.nearest_counted(prims, &packet.ray(l), t_max[l], &mut one)
                })
                .flatten()
        })
    }

    fn occluder_packet_counted<S: PrimitiveSet + ?Sized, C: LaneCounter>(
        &self,
        prims: &S,
        packet: &RayPacket,
        t_max: &[Real; LANES],
        active: LaneMask,
        skip: &[u32; LANES],
        c: &mut C,
    ) -> [Option<u32>; LANES] {
        std::array::from_fn(|l| {
            (active >> l & 1 != 0)
                .then(|| {
                    let mut one = OneLane {
                        lanes: &mut *c,
                        lane: l,
                    };
                    self.occluder_counted(prims, &packet.ray(l), t_max[l], skip[l], &mut one)
                })
                .flatten()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::geo::{Sphere, Vec3};
    use super::super::{Accel, AccelKind, RayCounts};
    use super::*;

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
