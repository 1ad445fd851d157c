//! The kd builders against the naive reference builder and each other, and the pieces of the
//! build (cost, events, sweep, parsing) on small cases.

use super::super::geo::{Sphere, Triangle, Vec3};
use super::super::tree::PARALLEL_MIN_PRIMS;
use super::super::Query;
use super::events::*;
use super::naive::naive_build;
use super::*;
use proptest::prelude::*;

/// The default parameters with the exact sweep at every node (the reference builder's).
fn exact_params() -> KdParams {
    KdParams {
        build: KdBuild::Exact,
        ..KdParams::default()
    }
}

fn grid() -> impl Strategy<Value = Real> {
    (0i32..=6).prop_map(|i| i as Real * 0.5)
}

fn point() -> impl Strategy<Value = Vec3> {
    prop_oneof![
        (grid(), grid(), grid()).prop_map(|(x, y, z)| Vec3::new(x, y, z)),
        ((0.0 as Real)..3.0, (0.0 as Real)..3.0, (0.0 as Real)..3.0)
            .prop_map(|(x, y, z)| Vec3::new(x, y, z)),
    ]
}

fn triangles() -> impl Strategy<Value = Vec<Triangle>> {
    prop::collection::vec(
        (point(), point(), point()).prop_map(|(a, b, c)| Triangle::new(a, b, c)),
        0..80,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn event_builder_matches_the_naive_builder(
        tris in triangles(),
        bonus in prop_oneof![Just(0.0f32), Just(0.8)],
        c_t in prop_oneof![Just(1.0f32), Just(15.0)],
    ) {
        let params = KdParams { c_t, c_i: 20.0, empty_bonus: bonus, ..exact_params() };
        let naive = naive_build(&tris, &params);
        // Sorting (or counting) per node everywhere, splitting event lists everywhere, a mix.
        for (sort_below, count_below) in [(usize::MAX, 0), (usize::MAX, COUNT_BELOW), (0, 0), (8, 4)] {
            let (fast, _) = build_subtree_sorting_below(&tris, &params, sort_below, count_below);
            prop_assert_eq!(&fast, &naive, "sort_below {} count_below {}", sort_below, count_below);
        }
    }

    #[test]
    fn sphere_scenes_match_too(
        centres in prop::collection::vec(point(), 0..40),
        r in (0.05 as Real)..1.0,
    ) {
        let spheres: Vec<Sphere> = centres.into_iter().map(|c| Sphere::new(c, r)).collect();
        let params = exact_params();
        let naive = naive_build(&spheres, &params);
        for (sort_below, count_below) in [(usize::MAX, 0), (usize::MAX, COUNT_BELOW), (0, 0), (8, 4)] {
            let (fast, _) = build_subtree_sorting_below(&spheres, &params, sort_below, count_below);
            prop_assert_eq!(&fast, &naive, "sort_below {} count_below {}", sort_below, count_below);
        }
    }
}

#[test]
fn parallel_build_equals_the_sequential_layout() {
    // Large enough to take the rayon path at the top; the naive builder is sequential.
    let mut tris = Vec::new();
    let mut x: Real = 0.5;
    for _ in 0..(PARALLEL_MIN_PRIMS + 1500) {
        // A cheap deterministic scatter.
        x = (x * 3.7 + 0.123).fract();
        let p = Vec3::new(
            x * 10.0,
            (x * 7.3).fract() * 10.0,
            (x * 13.1).fract() * 10.0,
        );
        tris.push(Triangle::new(p, p + Vec3::X * 0.1, p + Vec3::Y * 0.1));
    }
    let params = exact_params();
    let naive = naive_build(&tris, &params);
    for sort_below in [SORT_BELOW, 0] {
        let (fast, _) = build_subtree_sorting_below(&tris, &params, sort_below, COUNT_BELOW);
        assert!(fast.nodes.len() > 100);
        assert_eq!(fast, naive, "sort_below {sort_below}");
    }
}

#[test]
fn sah_cost_of_halves_and_flat_cells() {
    let cost = SahCost::new(&KdParams {
        c_t: 1.0,
        c_i: 1.0,
        empty_bonus: 0.0,
        ..KdParams::default()
    })
    .unwrap();
    let cube = Aabb::new(Vec3::ZERO, Vec3::ONE);
    // Halving a unit cube: each half has area 4 of the cube's 6.
    let k = cost.split(&cube, 0, 0.5, 3, 3);
    assert!((k - (1.0 + (4.0 * 3.0 + 4.0 * 3.0) / 6.0)).abs() < 1e-12);
    // A cell flat in z still has finite ratios.
    let flat = Aabb::new(Vec3::ZERO, Vec3::new(2.0, 1.0, 0.0));
    let k = cost.split(&flat, 0, 0.5, 1, 1);
    assert!(k.is_finite());
    assert!((k - (1.0 + 0.25 + 0.75)).abs() < 1e-12);
    // The bonus applies only to an empty side with volume.
    let bonus = SahCost::new(&KdParams {
        c_t: 1.0,
        c_i: 1.0,
        empty_bonus: 0.5,
        ..KdParams::default()
    })
    .unwrap();
    assert_eq!(
        bonus.split(&cube, 0, 0.5, 0, 3),
        0.5 * cost.split(&cube, 0, 0.5, 0, 3)
    );
    assert_eq!(
        bonus.split(&cube, 0, 0.0, 0, 3),
        cost.split(&cube, 0, 0.0, 0, 3)
    );
}

#[test]
fn sweep_counts_planar_primitives_on_the_cheaper_side() {
    // Three unit boxes on x: [0,1], a flat one at 1, [1,2]; the plane at 1 splits them.
    let boxes = [
        Aabb::new(Vec3::ZERO, Vec3::ONE),
        Aabb::new(Vec3::new(1.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 1.0)),
        Aabb::new(Vec3::new(1.0, 0.0, 0.0), Vec3::new(2.0, 1.0, 1.0)),
    ];
    let mut events: [Vec<Event>; 3] = Default::default();
    for (i, b) in boxes.iter().enumerate() {
        split_events(b, i as u32, &mut events);
    }
    sort_events(&mut events[0]);
    let kinds: Vec<_> = events[0].iter().map(|e| (e.pos, e.kind)).collect();
    assert_eq!(
        kinds,
        [
            (0.0, START),
            (1.0, END),
            (1.0, PLANAR),
            (1.0, START),
            (2.0, END)
        ]
    );
    let cell = Aabb::new(Vec3::ZERO, Vec3::new(2.0, 1.0, 1.0));
    let cost = SahCost::new(&KdParams::default()).unwrap();
    let mut best = None;
    sweep(&cost, &cell, 0, &events[0], 3, &mut best);
    let b = best.unwrap();
    assert_eq!(b.pos, 1.0);
    // Both sides have equal area: the planar primitive goes left (first found, ties kept).
    assert!(b.planar_left);
    assert_eq!(b.cost, cost.split(&cell, 0, 1.0, 2, 1));
    let side = classify(&events[0], 3, &b);
    assert_eq!(side, [Side::Left, Side::Left, Side::Right]);
}

#[test]
fn negative_zero_and_nan_bounds() {
    assert_eq!(event_pos(-0.0).to_bits(), (0.0 as Real).to_bits());
    assert!(ordered_bits(-1.0) < ordered_bits(-0.5));
    assert!(ordered_bits(-0.5) < ordered_bits(0.0));
    assert!(ordered_bits(0.0) < ordered_bits(Real::INFINITY));
    // Packed events keep position and kind, and sort by position, then kind.
    let xs = [Real::NEG_INFINITY, -3.5, -1e-30, 0.0, 1e-30, 2.0, Real::MAX];
    for (i, &x) in xs.iter().enumerate() {
        for kind in [END, PLANAR, START] {
            assert_eq!(unpack_event(packed_event(x, kind)), (x, kind));
        }
        if let Some(&y) = xs.get(i + 1) {
            assert!(packed_event(x, START) < packed_event(y, END));
        }
        assert!(packed_event(x, END) < packed_event(x, PLANAR));
        assert!(packed_event(x, PLANAR) < packed_event(x, START));
    }
    // A sphere with NaN bounds is left out of the tree instead of poisoning it.
    let spheres = vec![
        Sphere::new(Vec3::ZERO, 1.0),
        Sphere::new(Vec3::splat(Real::NAN), 1.0),
        Sphere::new(Vec3::X * 3.0, 1.0),
    ];
    let tree = KdTree::build(&spheres, &KdParams::default());
    assert!(!tree.tree().prim_indices().contains(&1));
    assert!(tree.tree().prim_indices().contains(&0));
    assert!(tree.tree().stats().sah_cost.is_finite());
    // A NaN vertex does not make triangle bounds NaN (min/max skip it); the tree stays exact.
    let tris = vec![
        Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y),
        Triangle::new(Vec3::splat(Real::NAN), Vec3::X, Vec3::Y),
    ];
    let tree = KdTree::build(&tris, &KdParams::default());
    let ray = super::super::geo::Ray::new(Vec3::new(0.25, 0.25, -1.0), Vec3::Z);
    let hit = tree.tree().nearest(&tris, &ray, Real::INFINITY);
    assert_eq!(hit.map(|h| h.prim), Some(0));
}

#[test]
fn sah_cost_rejects_bad_figures() {
    for (c_t, c_i, empty_bonus) in [(0.0, 20.0, 0.0), (15.0, f32::NAN, 0.0), (15.0, 20.0, 1.0)] {
        let params = KdParams {
            c_t,
            c_i,
            empty_bonus,
            ..KdParams::default()
        };
        let e = SahCost::new(&params).unwrap_err();
        assert!(!e.to_string().is_empty());
    }
}

#[test]
fn binned_builds_a_tree_close_to_the_exact_one() {
    let mut tris = Vec::new();
    let mut x: Real = 0.25;
    for _ in 0..20_000 {
        x = (x * 7.77 + 0.219).fract();
        let p = Vec3::new(
            x * 10.0,
            (x * 5.3).fract() * 10.0,
            (x * 11.7).fract() * 10.0,
        );
        tris.push(Triangle::new(p, p + Vec3::X * 0.2, p + Vec3::Z * 0.2));
    }
    let exact = KdTree::build(&tris, &exact_params()).tree().stats();
    let params = KdParams {
        build: KdBuild::binned(32).unwrap(),
        ..KdParams::default()
    };
    let binned = KdTree::build(&tris, &params).tree().stats();
    // Binning only moves planes near the root: the SAH cost stays within a few percent.
    assert!(
        binned.sah_cost < exact.sah_cost * 1.1,
        "{binned:?} vs {exact:?}"
    );
    assert!(
        binned.sah_cost >= exact.sah_cost * 0.9,
        "{binned:?} vs {exact:?}"
    );
    assert!(binned.nodes > 1000);
}

#[test]
fn sah_cost_at_the_build_constants_is_the_stats_cost() {
    let tris: Vec<Triangle> = (0..200)
        .map(|i| {
            let p = Vec3::new(
                (i % 7) as Real,
                (i % 11) as Real * 0.5,
                (i % 13) as Real * 0.25,
            );
            Triangle::new(p, p + Vec3::X * 0.3, p + Vec3::Y * 0.3)
        })
        .collect();
    let params = KdParams {
        c_t: 10.0,
        c_i: 30.0,
        ..KdParams::default()
    };
    let kd = KdTree::build(&tris, &params);
    let tree = kd.tree();
    assert!(tree.nodes().len() > 1);
    let cost = tree.sah_cost_at(params.c_t.into(), params.c_i.into());
    assert_eq!(cost, tree.stats().sah_cost);
    // Other constants weigh the same tree differently.
    assert!(tree.sah_cost_at(1.0, 1.0) < cost);
    // A single leaf of N primitives costs C_I N.
    let one = KdTree::build(&tris[..1], &KdParams::default());
    assert_eq!(one.tree().sah_cost_at(15.0, 20.0), 20.0);
}
