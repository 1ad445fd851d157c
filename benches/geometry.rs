//! Hot paths below the trees: ray/triangle (watertight), ray/sphere (precise) and ray/box tests,
//! one ray at a time and four (a packet's lanes) at a time.
//!
//! `cargo bench --bench geometry`; each iteration tests a fixed set of 4096 rays against one
//! primitive set, so a regression shows up as tests per second.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use sahara::fixtures::{random_rays, random_spheres, random_triangles};
use sahara::geometry::{Aabb, Lanes, Primitive, Ray, RayPacket, Real, Vec3};
use std::hint::black_box;

const RAYS: usize = 4096;

fn primitives(c: &mut Criterion) {
    let rays = random_rays(RAYS, 11);
    // Few, large primitives: about half the tests hit, so both branches are measured.
    let tris = random_triangles(16, 12);
    let spheres = random_spheres(16, 13);
    let boxes: Vec<Aabb> = tris.iter().map(Primitive::bounds).collect();
    let mut g = c.benchmark_group("intersect");
    g.throughput(Throughput::Elements((RAYS * 16) as u64));
    g.bench_function("triangle_watertight", |b| {
        b.iter(|| {
            let mut hits = 0usize;
            for r in &rays {
                for t in &tris {
                    hits += black_box(t).intersect(r, Real::INFINITY).is_some() as usize;
                }
            }
            hits
        })
    });
    g.bench_function("sphere_precise", |b| {
        b.iter(|| {
            let mut hits = 0usize;
            for r in &rays {
                for s in &spheres {
                    hits += black_box(s).intersect(r, Real::INFINITY).is_some() as usize;
                }
            }
            hits
        })
    });
    // Packets of four coherent rays (one ray and three with nearby origins, as a 2x2 block's
    // shadow rays), which share the watertight test's permutation: the four-lane tests.
    let packets: Vec<[Ray; 4]> = rays
        .chunks_exact(4)
        .map(|c| {
            std::array::from_fn(|l| Ray::new(c[0].origin + Vec3::splat(l as Real * 1e-3), c[0].dir))
        })
        .collect();
    g.bench_function("triangle_packet4", |b| {
        b.iter(|| {
            let mut hits = 0u32;
            for p in &packets {
                let packet = RayPacket::new(p, 0b1111);
                assert!(
                    packet.sheared.is_some(),
                    "coherent rays share the permutation"
                );
                for t in &tris {
                    let h = black_box(t).intersect_packet(
                        &packet,
                        Lanes::splat(Real::INFINITY),
                        0b1111,
                    );
                    hits += h.mask.count_ones();
                }
            }
            hits
        })
    });
    g.bench_function("sphere_packet4", |b| {
        b.iter(|| {
            let mut hits = 0u32;
            for p in &packets {
                let packet = RayPacket::new(p, 0b1111);
                for s in &spheres {
                    let h = black_box(s).intersect_packet(
                        &packet,
                        Lanes::splat(Real::INFINITY),
                        0b1111,
                    );
                    hits += h.mask.count_ones();
                }
            }
            hits
        })
    });
    g.bench_function("aabb_slab", |b| {
        b.iter(|| {
            let mut hits = 0usize;
            for r in &rays {
                for bx in &boxes {
                    hits += black_box(bx)
                        .intersect_ray(r, 0.0, Real::INFINITY)
                        .is_some() as usize;
                }
            }
            hits
        })
    });
    g.finish();
}

criterion_group!(benches, primitives);
criterion_main!(benches);
