//! Trees against brute force: same nearest hit (primitive, t, u, v), same any-hit answer, on
//! random scenes built to hit the hard cases: coplanar, coincident, axis-aligned and degenerate
//! triangles, primitives lying exactly in candidate planes, axis-parallel rays and rays lying in
//! split planes.

use accel::{
    Accel, AccelKind, AccelParams, BspParams, KdBuild, KdParams, LaneMask, NoCount, PrimitiveSet,
    Query, ALL_LANES, LANES, SKIP_NONE,
};
use geometry::{
    Aabb, Hit, Lanes, PacketHits, Primitive, Ray, RayPacket, Real, Sphere, Triangle, Vec3,
};
use proptest::prelude::*;

/// Triangles first, then spheres: the layout the shading crate uses.
#[derive(Debug, Clone)]
struct Mixed {
    tris: Vec<Triangle>,
    spheres: Vec<Sphere>,
}

impl PrimitiveSet for Mixed {
    fn len(&self) -> usize {
        self.tris.len() + self.spheres.len()
    }
    fn bounds(&self, i: u32) -> Aabb {
        match self.tris.get(i as usize) {
            Some(t) => t.bounds(),
            None => self.spheres[i as usize - self.tris.len()].bounds(),
        }
    }
    fn clipped_bounds(&self, i: u32, cell: &Aabb) -> Aabb {
        match self.tris.get(i as usize) {
            Some(t) => t.clipped_bounds(cell),
            None => self.spheres[i as usize - self.tris.len()].clipped_bounds(cell),
        }
    }
    fn split_bounds(
        &self,
        i: u32,
        bounds: &Aabb,
        cell: &Aabb,
        k: usize,
        pos: Real,
    ) -> (Aabb, Aabb) {
        match self.tris.get(i as usize) {
            Some(t) => t.split_bounds(bounds, cell, k, pos),
            None => self.spheres[i as usize - self.tris.len()].split_bounds(bounds, cell, k, pos),
        }
    }
    fn intersect(&self, i: u32, ray: &Ray, t_max: Real) -> Option<Hit> {
        let h = match self.tris.get(i as usize) {
            Some(t) => t.intersect(ray, t_max),
            None => self.spheres[i as usize - self.tris.len()].intersect(ray, t_max),
        };
        h.map(|h| Hit::new(i, h))
    }
    /// The four-lane primitive tests, as the shading crate's world uses them, so that packets
    /// are checked with them inside the trees.
    fn intersect_packet(
        &self,
        i: u32,
        packet: &RayPacket,
        t_max: Lanes,
        mask: LaneMask,
    ) -> PacketHits {
        match self.tris.get(i as usize) {
            Some(t) => t.intersect_packet(packet, t_max, mask),
            None => {
                self.spheres[i as usize - self.tris.len()].intersect_packet(packet, t_max, mask)
            }
        }
    }
}

/// Coordinates on a coarse grid, so that many primitives share planes, edges and vertices.
fn grid() -> impl Strategy<Value = Real> {
    (0i32..=8).prop_map(|i| i as Real * 0.5)
}

fn grid_point() -> impl Strategy<Value = Vec3> {
    (grid(), grid(), grid()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn free_point() -> impl Strategy<Value = Vec3> {
    (0.0f32..4.0, 0.0f32..4.0, 0.0f32..4.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn point() -> impl Strategy<Value = Vec3> {
    prop_oneof![3 => grid_point(), 1 => free_point()]
}

fn triangle() -> impl Strategy<Value = Triangle> {
    prop_oneof![
        // Anything on the grid: coplanar, axis-aligned, degenerate and coincident cases.
        (point(), point(), point()).prop_map(|(a, b, c)| Triangle::new(a, b, c)),
        // An axis-aligned triangle lying in a grid plane.
        (0usize..3, grid(), point(), point(), point()).prop_map(|(k, s, mut a, mut b, mut c)| {
            a[k] = s;
            b[k] = s;
            c[k] = s;
            Triangle::new(a, b, c)
        }),
    ]
}

fn sphere() -> impl Strategy<Value = Sphere> {
    (
        point(),
        prop_oneof![Just(0.25f32), Just(0.5), Just(1.0), 0.05f32..1.5],
    )
        .prop_map(|(c, r)| Sphere::new(c, r))
}

fn scene() -> impl Strategy<Value = Mixed> {
    (
        prop::collection::vec(triangle(), 0..60),
        prop::collection::vec(sphere(), 0..12),
    )
        .prop_map(|(tris, spheres)| Mixed { tris, spheres })
}

fn direction() -> impl Strategy<Value = Vec3> {
    prop_oneof![
        // Axis-parallel and diagonal: components in {-1, 0, 1}.
        (-1i32..=1, -1i32..=1, -1i32..=1)
            .prop_filter("non-zero", |d| *d != (0, 0, 0))
            .prop_map(|(x, y, z)| Vec3::new(x as Real, y as Real, z as Real)),
        // One zero component: the ray stays in a plane x, y or z = const.
        (0usize..3, -1.0f32..1.0, -1.0f32..1.0).prop_filter_map("non-zero", |(k, a, b)| {
            let mut d = Vec3::new(a, b, a - b);
            d[k] = 0.0;
            (d.length() > 1e-3).then_some(d)
        }),
        (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
            .prop_filter("non-zero", |d| Vec3::new(d.0, d.1, d.2).length() > 1e-3)
            .prop_map(|(x, y, z)| Vec3::new(x, y, z)),
    ]
}

fn ray() -> impl Strategy<Value = Ray> {
    // Origins on the grid put axis-parallel rays exactly into candidate planes.
    let origin = prop_oneof![
        2 => grid_point(),
        2 => (-2.0f32..6.0, -2.0f32..6.0, -2.0f32..6.0).prop_map(|(x, y, z)| Vec3::new(x, y, z)),
    ];
    (origin, direction()).prop_map(|(o, d)| Ray::new(o, d))
}

fn accels(s: &Mixed) -> Vec<Accel> {
    let small = AccelParams {
        bsp: BspParams {
            max_depth: Some(12),
            min_prims: 1,
        },
        kd: KdParams {
            c_t: 1.0,
            c_i: 2.0,
            empty_bonus: 0.5,
            ..KdParams::default()
        },
    };
    // Binned all the way down to 4 primitives, with few bins: planes off the primitives'
    // boundaries, through them, and anywhere in between.
    let binned = AccelParams {
        kd: KdParams {
            build: KdBuild::Binned {
                bins: 5,
                exact_below: 4,
            },
            ..KdParams::default()
        },
        ..AccelParams::default()
    };
    // The exact sweep everywhere, and the default hybrid switching to it below 8 primitives.
    let exact = AccelParams {
        kd: KdParams {
            build: KdBuild::Exact,
            ..KdParams::default()
        },
        ..AccelParams::default()
    };
    let hybrid = AccelParams {
        kd: KdParams {
            build: KdBuild::Binned {
                bins: accel::DEFAULT_BINS,
                exact_below: 8,
            },
            ..KdParams::default()
        },
        ..AccelParams::default()
    };
    let built = vec![
        Accel::build(AccelKind::Bsp, s),
        Accel::build(AccelKind::Kd, s),
        Accel::build_with(AccelKind::Kd, s, &exact),
        Accel::build_with(AccelKind::Kd, s, &hybrid),
        Accel::build_with(AccelKind::Bsp, s, &small),
        Accel::build_with(AccelKind::Kd, s, &small),
        Accel::build_with(AccelKind::Kd, s, &binned),
    ];
    for a in &built {
        assert_valid(a, s);
    }
    built
}

/// Panics with the validator's message when `a`'s tree (if any) is not valid over `prims`.
fn assert_valid<S: PrimitiveSet + ?Sized>(a: &Accel, prims: &S) {
    if let Some(t) = a.tree() {
        if let Err(e) = accel::validate(t, prims) {
            panic!("{} tree invalid: {e}", a.kind());
        }
    }
}

fn check(
    s: &Mixed,
    trees: &[Accel],
    brute: &Accel,
    ray: &Ray,
    t_max: Real,
) -> Result<(), TestCaseError> {
    let want = brute.nearest(s, ray, t_max);
    for tree in trees {
        let got = tree.nearest(s, ray, t_max);
        prop_assert_eq!(got, want, "{} nearest differs for {:?}", tree.kind(), ray);
        prop_assert_eq!(
            tree.occluded(s, ray, t_max),
            want.is_some(),
            "{} any-hit",
            tree.kind()
        );
        if let Some(h) = want {
            // Skipping the nearest primitive, the trees find another occluder exactly when
            // brute force does.
            prop_assert_eq!(
                tree.occluder_counted(s, ray, t_max, h.prim, &mut NoCount)
                    .is_some(),
                brute
                    .occluder_counted(s, ray, t_max, h.prim, &mut NoCount)
                    .is_some(),
                "{} any-hit skipping the nearest",
                tree.kind()
            );
            // Any-hit up to exactly the nearest distance sees it; just before, only ties.
            prop_assert!(tree.occluded(s, ray, h.t));
            let before = h.t * 0.999;
            prop_assert_eq!(
                tree.occluded(s, ray, before),
                brute.occluded(s, ray, before),
                "{} any-hit before nearest",
                tree.kind()
            );
        }
    }
    Ok(())
}

/// Packets of the rays, four at a time, against brute force ray by ray: all lanes, and some
/// lanes only (the others must answer `None`), with a different `t_max` per lane.
fn check_packets(
    s: &Mixed,
    trees: &[Accel],
    brute: &Accel,
    rays: &[Ray],
    t_max: Real,
) -> Result<(), TestCaseError> {
    for (n, chunk) in rays.chunks_exact(LANES).enumerate() {
        let packet: [Ray; LANES] = std::array::from_fn(|l| chunk[l]);
        let limits: [Real; LANES] = std::array::from_fn(|l| t_max * [1.0, 0.5, 1.0, 2.0][l]);
        for active in [ALL_LANES, 0b1011 >> (n % 2), 0] {
            for tree in trees.iter().chain([brute]) {
                let lanes = RayPacket::new(&packet, active & ALL_LANES);
                let near = tree.nearest_packet(s, &lanes, &limits, active);
                let occ = tree.occluder_packet(s, &lanes, &limits, active, &[SKIP_NONE; LANES]);
                // Each lane skipping its nearest primitive (lane 2 skipping none): what else
                // occludes is brute force's answer with the same skip.
                let skip: [u32; LANES] = std::array::from_fn(|l| {
                    brute
                        .nearest(s, &packet[l], limits[l])
                        .map_or(SKIP_NONE, |h| if l == 2 { SKIP_NONE } else { h.prim })
                });
                let occ_skip = tree.occluder_packet(s, &lanes, &limits, active, &skip);
                for l in 0..LANES {
                    let on = active >> l & 1 != 0;
                    let want = brute.nearest(s, &packet[l], limits[l]).filter(|_| on);
                    prop_assert_eq!(near[l], want, "{} packet lane {}", tree.kind(), l);
                    prop_assert_eq!(
                        occ[l].is_some(),
                        want.is_some(),
                        "{} packet any-hit",
                        tree.kind()
                    );
                    if let Some(p) = occ[l] {
                        prop_assert!(s.intersect(p, &packet[l], limits[l]).is_some());
                    }
                    let other = brute
                        .occluder_counted(s, &packet[l], limits[l], skip[l], &mut NoCount)
                        .filter(|_| on);
                    prop_assert_eq!(
                        occ_skip[l].is_some(),
                        other.is_some(),
                        "{} skipping",
                        tree.kind()
                    );
                    if let Some(p) = occ_skip[l] {
                        prop_assert!(
                            p != skip[l] && s.intersect(p, &packet[l], limits[l]).is_some()
                        );
                    }
                }
            }
        }
    }
    Ok(())
}

fn nearby(d: Vec3, spread: Real, k: usize) -> Vec3 {
    let e = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z][k % 4] * spread;
    d + e
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Packets of unrelated rays (lanes disagree on every decision) and of coherent rays (one
    /// origin, nearby directions, as a 2x2 block of primary rays or its shadow rays).
    #[test]
    fn packets_return_the_brute_force_answer_per_lane(
        s in scene(),
        rays in prop::collection::vec(ray(), 16),
        coherent in prop::collection::vec((ray(), prop_oneof![Just(0.0f32), 1e-3f32..0.2]), 4),
        t_max in prop_oneof![Just(Real::INFINITY), 0.5f32..8.0],
    ) {
        let brute = Accel::build(AccelKind::None, &s);
        let trees = accels(&s);
        check_packets(&s, &trees, &brute, &rays, t_max)?;
        let bundles: Vec<Ray> = coherent
            .iter()
            .flat_map(|(r, spread)| (0..LANES).map(move |k| Ray::new(r.origin, nearby(r.dir, *spread, k))))
            .collect();
        check_packets(&s, &trees, &brute, &bundles, t_max)?;
    }

    #[test]
    fn trees_return_the_brute_force_nearest_hit(
        s in scene(),
        rays in prop::collection::vec(ray(), 40),
        t_max in prop_oneof![Just(Real::INFINITY), 0.5f32..8.0],
    ) {
        let brute = Accel::build(AccelKind::None, &s);
        let trees = accels(&s);
        for r in &rays {
            check(&s, &trees, &brute, r, t_max)?;
        }
    }

    /// Rays through the vertices and along the edges of the scene's own triangles, where ties
    /// between neighbours and cell boundaries meet.
    #[test]
    fn rays_through_vertices_and_edges(s in scene(), pick in prop::collection::vec((any::<prop::sample::Index>(), 0.0f32..1.0, direction()), 20)) {
        prop_assume!(!s.tris.is_empty());
        let brute = Accel::build(AccelKind::None, &s);
        let trees = accels(&s);
        let rays: Vec<Ray> = pick
            .into_iter()
            .map(|(i, f, d)| ray_through_edge(&s.tris[i.index(s.tris.len())], f, d))
            .collect();
        for r in &rays {
            check(&s, &trees, &brute, r, Real::INFINITY)?;
        }
        // The same rays as packets: the any-hit packet walk follows distances only, and must
        // still reach every cell where these grazing rays meet an edge.
        check_packets(&s, &trees, &brute, &rays, Real::INFINITY)?;
        check_packets(&s, &trees, &brute, &rays, 2.5)?;
    }
}

#[test]
fn empty_and_single_primitive_scenes() {
    let empty = Mixed {
        tris: vec![],
        spheres: vec![],
    };
    let r = Ray::new(Vec3::ZERO, Vec3::X);
    for kind in [AccelKind::Bsp, AccelKind::Kd] {
        let a = Accel::build(kind, &empty);
        assert_valid(&a, &empty);
        assert!(a.nearest(&empty, &r, Real::INFINITY).is_none());
        assert!(!a.occluded(&empty, &r, Real::INFINITY));
    }
    let one = Mixed {
        tris: vec![],
        spheres: vec![Sphere::new(Vec3::new(5.0, 0.0, 0.0), 1.0)],
    };
    for kind in [AccelKind::Bsp, AccelKind::Kd] {
        let a = Accel::build(kind, &one);
        assert_valid(&a, &one);
        let h = a.nearest(&one, &r, Real::INFINITY).unwrap();
        assert_eq!((h.prim, h.t), (0, 4.0));
        assert!(!a.occluded(&one, &r, 3.5));
    }
}

#[test]
fn all_primitives_in_one_plane_and_at_one_point() {
    // A flat scene (every triangle in z = 1): flat cells must not produce NaN costs.
    let mut tris = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            let (x, y) = (i as Real, j as Real);
            tris.push(Triangle::new(
                Vec3::new(x, y, 1.0),
                Vec3::new(x + 1.0, y, 1.0),
                Vec3::new(x, y + 1.0, 1.0),
            ));
        }
    }
    // Coincident degenerate triangles at one point.
    tris.extend(
        (0..20).map(|_| Triangle::new(Vec3::splat(3.0), Vec3::splat(3.0), Vec3::splat(3.0))),
    );
    let s = Mixed {
        tris,
        spheres: vec![],
    };
    let brute = Accel::build(AccelKind::None, &s);
    for kind in [AccelKind::Bsp, AccelKind::Kd] {
        let a = Accel::build(kind, &s);
        assert_valid(&a, &s);
        let st = a.stats();
        assert!(st.sah_cost.is_finite() && st.nodes >= 1, "{kind}: {st:?}");
        for i in 0..50 {
            let o = Vec3::new(0.13 * i as Real, 0.21 * i as Real % 10.0, -1.0);
            for d in [Vec3::Z, Vec3::new(0.1, 0.2, 1.0), Vec3::new(1.0, 0.0, 0.0)] {
                let r = Ray::new(o, d);
                assert_eq!(
                    a.nearest(&s, &r, Real::INFINITY),
                    brute.nearest(&s, &r, Real::INFINITY)
                );
            }
            // In the plane of the triangles: grazing, parallel to every one of them.
            let r = Ray::new(Vec3::new(-1.0, 0.37 * i as Real % 10.0, 1.0), Vec3::X);
            assert_eq!(
                a.nearest(&s, &r, Real::INFINITY),
                brute.nearest(&s, &r, Real::INFINITY)
            );
        }
    }
}

/// Packet traversal in double precision (the portable four-lane type) against f64 brute force,
/// on touching spheres and a grid of triangles with rays through shared edges and vertices.
/// (The f64 four-lane primitive tests are checked through the world in `tests/`.)
#[test]
fn double_precision_packets_match_brute_force() {
    use accel::double::{Accel, PrimitiveSet, Query};
    use geometry::double::{Ray, RayPacket, Sphere, Triangle, Vec3};
    let mut tris = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            let p = Vec3::new(i as f64, j as f64, 0.0);
            tris.push(Triangle::new(p, p + Vec3::X, p + Vec3::new(1.0, 1.0, 0.0)));
            tris.push(Triangle::new(p, p + Vec3::new(1.0, 1.0, 0.0), p + Vec3::Y));
        }
    }
    let spheres: Vec<Sphere> = (0..5)
        .map(|i| Sphere::new(Vec3::new(0.5 + i as f64, 3.0, 1.0), 0.5))
        .collect();
    let (tri_accels, sphere_accels): (Vec<_>, Vec<_>) = [AccelKind::Bsp, AccelKind::Kd]
        .into_iter()
        .map(|k| (Accel::build(k, &tris), Accel::build(k, &spheres)))
        .unzip();
    for (a, b) in tri_accels.iter().zip(&sphere_accels) {
        let trees = [
            (a.tree().unwrap(), &tris as &dyn PrimitiveSet),
            (b.tree().unwrap(), &spheres),
        ];
        for (tree, prims) in trees {
            if let Err(e) = accel::double::validate(tree, prims) {
                panic!("{} tree invalid: {e}", a.kind());
            }
        }
    }
    let tri_brute = Accel::build(AccelKind::None, &tris);
    let sphere_brute = Accel::build(AccelKind::None, &spheres);
    let mut checked = 0;
    for y in 0..12 {
        for x in 0..12 {
            // 2x2 blocks of rays from one eye through grid points: vertices and edges.
            let eye = Vec3::new(2.7, -3.0, 6.0);
            let rays: [Ray; LANES] = std::array::from_fn(|l| {
                let target = Vec3::new(
                    (x + l % 2) as f64 * 0.5,
                    (y + l / 2) as f64 * 0.5,
                    if y % 3 == 0 { 1.0 } else { 0.0 },
                );
                Ray::new(eye, target - eye)
            });
            let t_max = [f64::INFINITY; LANES];
            for (accels, brute, prims) in [
                (&tri_accels, &tri_brute, &tris as &dyn PrimitiveSet),
                (&sphere_accels, &sphere_brute, &spheres),
            ] {
                for a in accels {
                    let packet = RayPacket::new(&rays, ALL_LANES);
                    let near = a.nearest_packet(prims, &packet, &t_max, ALL_LANES);
                    let occ =
                        a.occluder_packet(prims, &packet, &t_max, ALL_LANES, &[SKIP_NONE; LANES]);
                    for l in 0..LANES {
                        let want = brute.nearest(prims, &rays[l], f64::INFINITY);
                        assert_eq!(near[l], want, "{:?} lane {l} ({x}, {y})", a.kind());
                        assert_eq!(occ[l].is_some(), want.is_some());
                        checked += usize::from(want.is_some());
                    }
                }
            }
        }
    }
    assert!(checked > 500, "{checked} hits checked");
}

/// The ray along `d` through the point at fraction `f` of the edge `v0 v1` of `t`, starting
/// three units before it (the construction of `rays_through_vertices_and_edges`).
fn ray_through_edge(t: &Triangle, f: Real, d: Vec3) -> Ray {
    let target = t.v[0] + (t.v[1] - t.v[0]) * f;
    Ray::new(target - d * 3.0, d)
}

/// A scene of the one triangle `t`, and brute force over it.
fn one_triangle(t: Triangle) -> (Mixed, Accel) {
    let s = Mixed {
        tris: vec![t],
        spheres: vec![],
    };
    let brute = Accel::build(AccelKind::None, &s);
    (s, brute)
}

/// A sliver (three nearly collinear vertices in the plane x = 0) hit near a vertex: the sheared
/// edge functions of the watertight test cancel, and its `t` was 1e-4 short of the plane, so
/// the trees (which clip the ray to the triangle's flat box at x = 0) disagreed with brute force
/// on the any-hit query up to that `t`. Found by `rays_through_vertices_and_edges`.
#[test]
fn a_sliver_hit_is_where_the_ray_meets_its_plane() {
    let t = Triangle::new(
        Vec3::new(0.0, 1.1127207, 3.1981442),
        Vec3::new(0.0, 1.6276997, 2.3255136),
        Vec3::new(0.0, 3.0, 0.0),
    );
    let r = ray_through_edge(
        &t,
        0.0639638,
        Vec3::new(0.49493566, 0.6491948, -0.0061453413),
    );
    let (s, brute) = one_triangle(t);
    let h = brute
        .nearest(&s, &r, Real::INFINITY)
        .expect("the ray hits the sliver");
    let crossing = -r.origin.x / r.dir.x;
    assert!(
        (h.t - crossing).abs() <= 4.0 * Real::EPSILON * crossing,
        "{} vs {crossing}",
        h.t
    );
    check(&s, &accels(&s), &brute, &r, Real::INFINITY).unwrap();
}

/// A ray at a grazing angle (0.04 degrees to the plane) past the triangle's edge in x = 4, the
/// triangle's and the scene's box face: the f32 watertight test lets it through, while the
/// plane it meets 1.6e-5 beyond that face lies outside the box, so the trees (clipped to the
/// box) did not see the hit that brute force reported there on the any-hit query up to its
/// `t`. The plane's distance is kept only where its point lies in the triangle's box; here the
/// sheared distance, a blend of the vertices, is used. Found by `rays_through_vertices_and_edges`.
#[test]
fn a_grazing_hit_past_an_edge_lies_in_the_triangles_box() {
    let t = Triangle::new(
        Vec3::new(4.0, 2.0, 2.0),
        Vec3::new(4.0, 3.5, 3.5),
        Vec3::new(2.0, 0.0, 4.0),
    );
    let r = Ray::new(
        Vec3::new(5.167733, 4.999316, 2.659628),
        Vec3::new(-0.3892444, -0.77989614, 0.0),
    );
    let (s, brute) = one_triangle(t);
    if let Some(h) = brute.nearest(&s, &r, Real::INFINITY) {
        let p = r.at(h.t);
        let b = t.bounds();
        let slack = Vec3::splat(8.0 * Real::EPSILON * 4.0);
        assert!(
            (b.min - slack).cmple(p).all() && p.cmple(b.max + slack).all(),
            "hit point {p} outside {b:?}"
        );
    }
    check(&s, &accels(&s), &brute, &r, Real::INFINITY).unwrap();
}

/// A degenerate triangle (three collinear vertices) whose f32 edge functions do not cancel
/// exactly: the watertight test saw a hit of no area, with a meaningless distance. Its f64
/// plane has a zero normal, so it is a miss for brute force and trees alike.
#[test]
fn a_collinear_triangle_is_never_hit() {
    let t = Triangle::new(
        Vec3::new(0.5, 3.0, 1.5),
        Vec3::new(0.5, 1.5, 1.5),
        Vec3::new(0.5, 0.0, 1.5),
    );
    let r = ray_through_edge(
        &t,
        0.9346194,
        Vec3::new(-0.084151775, 0.9316256, 0.093769215),
    );
    let (s, brute) = one_triangle(t);
    assert_eq!(brute.nearest(&s, &r, Real::INFINITY), None);
    check(&s, &accels(&s), &brute, &r, Real::INFINITY).unwrap();
}
