//! Tree build time and traversal throughput (rays/s) on fixed random scenes.
//!
//! `cargo bench --bench accel`; the build benches use 100k primitives, the traversal benches a
//! fixed set of rays from outside the scene through it.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sahara::accel::{Accel, AccelKind, AccelParams, NoCount, PrimitiveSet, Query};
use sahara::fixtures::{random_rays, random_spheres, random_triangles};
use sahara::geometry::{Ray, Real, Sphere, Triangle};
use std::hint::black_box;

fn triangles(n: usize) -> Vec<Triangle> {
    random_triangles(n, 1)
}

fn spheres(n: usize) -> Vec<Sphere> {
    random_spheres(n, 2)
}

fn rays(n: usize) -> Vec<Ray> {
    random_rays(n, 3)
}

fn build(c: &mut Criterion) {
    let tris = triangles(100_000);
    let balls = spheres(100_000);
    let mut g = c.benchmark_group("build_100k");
    g.sample_size(10);
    for kind in [AccelKind::Bsp, AccelKind::Kd] {
        g.bench_function(BenchmarkId::new(kind.name(), "triangles"), |b| {
            b.iter(|| Accel::build(kind, black_box(&tris)))
        });
        g.bench_function(BenchmarkId::new(kind.name(), "spheres"), |b| {
            b.iter(|| Accel::build(kind, black_box(&balls)))
        });
    }
    g.finish();
}

fn traverse_set<S: PrimitiveSet + ?Sized>(c: &mut Criterion, name: &str, prims: &S) {
    let rays = rays(20_000);
    let mut g = c.benchmark_group(format!("traverse_{name}"));
    g.throughput(Throughput::Elements(rays.len() as u64));
    for kind in [AccelKind::Bsp, AccelKind::Kd] {
        let accel = Accel::build_with(kind, prims, &AccelParams::default());
        g.bench_function(BenchmarkId::new(kind.name(), "nearest"), |b| {
            b.iter(|| {
                rays.iter()
                    .filter(|r| {
                        accel
                            .nearest_counted(prims, r, Real::INFINITY, &mut NoCount)
                            .is_some()
                    })
                    .count()
            })
        });
        g.bench_function(BenchmarkId::new(kind.name(), "any_hit"), |b| {
            b.iter(|| {
                rays.iter()
                    .filter(|r| accel.occluded(prims, r, 3.0))
                    .count()
            })
        });
    }
    g.finish();
}

fn traverse(c: &mut Criterion) {
    traverse_set(c, "triangles_100k", &triangles(100_000));
    traverse_set(c, "spheres_100k", &spheres(100_000));
}

criterion_group!(benches, build, traverse);
criterion_main!(benches);
