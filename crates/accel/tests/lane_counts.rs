//! Per-lane work counts of packet queries: counting changes no answer, brute force's lanes
//! count exactly what their single rays count, and a tree's lanes count steps and tests only
//! while they are active (none for an inactive lane or one that misses the tree's box, at least
//! one step and the test of its own hit for a lane that hits).

use accel::{Accel, AccelKind, LaneCounts, NoCount, Query, RayCounts, ALL_LANES, LANES, SKIP_NONE};
use geometry::{Ray, RayPacket, Real, Sphere, Vec3};

/// A 6x6x3 grid of spheres in front of the origin.
fn spheres() -> Vec<Sphere> {
    let mut s = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            for k in 0..3 {
                let c = Vec3::new(
                    i as Real * 2.0 - 5.0,
                    j as Real * 2.0 - 5.0,
                    10.0 + 3.0 * k as Real,
                );
                s.push(Sphere::new(c, 0.7));
            }
        }
    }
    s
}

/// Packets of four rays from the origin, fanned over the grid and beyond it.
fn packets() -> Vec<[Ray; LANES]> {
    let mut out = Vec::new();
    for a in 0..12 {
        for b in 0..12 {
            let d = |da: Real, db: Real| {
                let x = (a as Real + da) * 0.09 - 0.55;
                let y = (b as Real + db) * 0.09 - 0.55;
                Ray::new(Vec3::ZERO, Vec3::new(x, y, 1.0).normalize())
            };
            out.push([d(0.0, 0.0), d(0.4, 0.0), d(0.0, 0.4), d(0.4, 0.4)]);
        }
    }
    // One lane pointing away from everything.
    out.push([
        Ray::new(Vec3::ZERO, -Vec3::Z),
        Ray::new(Vec3::ZERO, Vec3::Z),
        Ray::new(Vec3::ZERO, Vec3::new(0.1, 0.0, 1.0).normalize()),
        Ray::new(Vec3::ZERO, Vec3::new(0.0, 0.1, 1.0).normalize()),
    ]);
    out
}

#[test]
fn counting_changes_no_answer_and_counts_active_lanes_only() {
    let s = spheres();
    let t_max = [Real::INFINITY, 12.0, Real::INFINITY, 30.0];
    for kind in [AccelKind::None, AccelKind::Bsp, AccelKind::Kd] {
        let accel = Accel::build(kind, &s);
        for rays in packets() {
            for active in [ALL_LANES, 0b0110, 0b1000] {
                let packet = RayPacket::new(&rays, active);
                let mut c = LaneCounts::default();
                let near = accel.nearest_packet_counted(&s, &packet, &t_max, active, &mut c);
                assert_eq!(near, accel.nearest_packet(&s, &packet, &t_max, active));
                let skip = [SKIP_NONE; LANES];
                let mut o = LaneCounts::default();
                let occ = accel.occluder_packet_counted(&s, &packet, &t_max, active, &skip, &mut o);
                assert_eq!(
                    occ,
                    accel.occluder_packet(&s, &packet, &t_max, active, &skip)
                );
                for l in 0..LANES {
                    let on = active >> l & 1 != 0;
                    let mut single = RayCounts::default();
                    let mut any = RayCounts::default();
                    accel.nearest_counted(&s, &rays[l], t_max[l], &mut single);
                    accel.occluder_counted(&s, &rays[l], t_max[l], SKIP_NONE, &mut any);
                    if !on {
                        assert_eq!(c.lane(l), RayCounts::default(), "{kind} lane {l} inactive");
                        assert_eq!(o.lane(l), RayCounts::default(), "{kind} lane {l} inactive");
                        continue;
                    }
                    if kind == AccelKind::None {
                        // Lane by lane with the single-ray code: the same counts.
                        assert_eq!(c.lane(l), single, "{kind} lane {l}");
                        assert_eq!(o.lane(l), any, "{kind} lane {l}");
                    } else {
                        // A lane that hits has walked to its hit's leaf and tested it.
                        if near[l].is_some() {
                            assert!(c.lane(l).traversal_steps >= 1, "{kind} lane {l}");
                            assert!(c.lane(l).intersection_tests >= 1, "{kind} lane {l}");
                            assert!(o.lane(l).intersection_tests >= 1, "{kind} lane {l}");
                        }
                        // Looking backwards the tree's box is missed: nothing counted.
                        if rays[l].dir.z < 0.0 {
                            assert_eq!(c.lane(l), RayCounts::default(), "{kind} lane {l}");
                        }
                    }
                }
                // The uncounted query counts nothing, and compiles with the no-op counter.
                let _ = accel.nearest_packet_counted(&s, &packet, &t_max, active, &mut NoCount);
            }
        }
    }
}
