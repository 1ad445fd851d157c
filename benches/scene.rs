//! Hot paths on the paper's scenes (reduced): kd and BSP traversal for primary rays (nearest)
//! and shadow rays (any hit), and the leaf loop (a leaf's primitives intersected in a tight
//! loop, `t_max` shrinking as hits are found), through `World`'s `PrimitiveSet` as the trees
//! call it.
//!
//! `cargo bench --bench scene`; tree(8) (22486 triangles) and balls(4) (7381 spheres), one
//! primary ray per pixel of a 128x128 view from the scene's camera and one shadow ray from each
//! primary hit to the first light. Each bench is short (10 samples, about 2 s), so that
//! `cargo bench` stays a few minutes; throughput is in rays.

use criterion::measurement::WallTime;
use criterion::{
    criterion_group, criterion_main, BenchmarkGroup, BenchmarkId, Criterion, Throughput,
};
use sahara::accel::{
    Accel, AccelKind, AccelParams, NoCount, PrimitiveSet, Query, ALL_LANES, LANES,
};
use sahara::geometry::{Ray, RayPacket, Real};
use sahara::shade::{Camera, World};
use sahara::spd;
use std::hint::black_box;
use std::time::Duration;

const EDGE: u32 = 128;
/// Primitives per leaf in the leaf-loop bench (about a kd leaf's size on these scenes).
const LEAF: u32 = 8;

struct Setup {
    name: &'static str,
    world: World,
    primary: Vec<Ray>,
    /// Shadow rays: `origin + t * dir` with `0 < t < 1` up to the light.
    shadow: Vec<Ray>,
    /// For each primary ray that hits, the `LEAF` primitives from the one it hits on (indices
    /// next to each other: neighbours in the file, as a leaf's usually are).
    leaves: Vec<(Ray, u32)>,
}

fn setup(name: &'static str, scene: sahara::scene::Scene) -> Setup {
    let world = World::new(&scene).expect("a valid scene");
    let camera = Camera::for_scene(scene.camera.as_ref(), &world.bounding_box(), EDGE, EDGE)
        .expect("a camera");
    let primary: Vec<Ray> = (0..EDGE)
        .flat_map(|y| (0..EDGE).map(move |x| (x, y)))
        .map(|(x, y)| camera.ray(x, y))
        .collect();
    let kd = Accel::build_with(AccelKind::Kd, &world, &AccelParams::default());
    let light = world.lights()[0].position;
    let n = world.len() as u32;
    let mut shadow = Vec::new();
    let mut leaves = Vec::new();
    for r in &primary {
        if let Some(h) = kd.nearest(&world, r, Real::INFINITY) {
            // Just before the surface on the ray's side, towards the light.
            let p = r.at(h.t * (1.0 - 1e-4));
            shadow.push(Ray::new(p, light - p));
            leaves.push((*r, h.prim.min(n.saturating_sub(LEAF))));
        }
    }
    Setup {
        name,
        world,
        primary,
        shadow,
        leaves,
    }
}

fn short<'a>(c: &'a mut Criterion, group: &str) -> BenchmarkGroup<'a, WallTime> {
    let mut g = c.benchmark_group(group);
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    g
}

fn scenes() -> Vec<Setup> {
    vec![setup("tree8", spd::tree(8)), setup("balls4", spd::balls(4))]
}

fn traversal(c: &mut Criterion) {
    for s in scenes() {
        for kind in [AccelKind::Kd, AccelKind::Bsp] {
            let accel = Accel::build_with(kind, &s.world, &AccelParams::default());
            let mut g = short(c, &format!("traverse_{}", s.name));
            g.throughput(Throughput::Elements(s.primary.len() as u64));
            g.bench_function(BenchmarkId::new(kind.name(), "nearest_primary"), |b| {
                b.iter(|| {
                    s.primary
                        .iter()
                        .filter(|r| {
                            accel
                                .nearest_counted(&s.world, r, Real::INFINITY, &mut NoCount)
                                .is_some()
                        })
                        .count()
                })
            });
            g.bench_function(
                BenchmarkId::new(kind.name(), "nearest_primary_packets"),
                |b| {
                    b.iter(|| {
                        s.primary
                            .chunks_exact(LANES)
                            .map(|c| {
                                let rays: [Ray; LANES] = std::array::from_fn(|l| c[l]);
                                let packet = RayPacket::new(&rays, ALL_LANES);
                                let t_max = [Real::INFINITY; LANES];
                                let hits =
                                    accel.nearest_packet(&s.world, &packet, &t_max, ALL_LANES);
                                hits.iter().filter(|h| h.is_some()).count()
                            })
                            .sum::<usize>()
                    })
                },
            );
            g.throughput(Throughput::Elements(s.shadow.len() as u64));
            g.bench_function(BenchmarkId::new(kind.name(), "any_hit_shadow"), |b| {
                b.iter(|| {
                    s.shadow
                        .iter()
                        .filter(|r| accel.occluded(&s.world, r, 1.0))
                        .count()
                })
            });
            g.bench_function(
                BenchmarkId::new(kind.name(), "any_hit_shadow_packets"),
                |b| {
                    b.iter(|| {
                        s.shadow
                            .chunks_exact(LANES)
                            .map(|c| {
                                let rays: [Ray; LANES] = std::array::from_fn(|l| c[l]);
                                let packet = RayPacket::new(&rays, ALL_LANES);
                                let found = accel.occluder_packet(
                                    &s.world,
                                    &packet,
                                    &[1.0; LANES],
                                    ALL_LANES,
                                    &[accel::SKIP_NONE; LANES],
                                );
                                found.iter().filter(|h| h.is_some()).count()
                            })
                            .sum::<usize>()
                    })
                },
            );
            g.finish();
        }
    }
}

fn leaf_loop(c: &mut Criterion) {
    for s in scenes() {
        let mut g = short(c, "leaf_loop");
        g.throughput(Throughput::Elements(
            s.leaves.len() as u64 * u64::from(LEAF),
        ));
        g.bench_function(s.name, |b| {
            b.iter(|| {
                let mut hits = 0u32;
                for (ray, first) in &s.leaves {
                    let mut t_max = Real::INFINITY;
                    for i in *first..*first + LEAF {
                        if let Some(h) = black_box(&s.world).intersect(i, ray, t_max) {
                            t_max = h.t;
                            hits += 1;
                        }
                    }
                }
                hits
            })
        });
        g.finish();
    }
}

criterion_group!(benches, traversal, leaf_loop);
criterion_main!(benches);
