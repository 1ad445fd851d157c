//! `cargo xtask kd-scaling`: the O(N log N) claim of the kd build, measured.
//!
//! Builds the SAH kd-tree on random triangle soups of growing size, takes the median of a few
//! builds per size, and fits `time = a N^b` by least squares on the logarithms. An O(N log N)
//! build shows `b` slightly above 1 and a flat `time / (N log2 N)`; O(N log^2 N) or O(N^2) show
//! up as a growing column.

use anyhow::{bail, Context, Result};
use sahara::accel::{KdParams, KdTree};
use sahara::fixtures::random_triangles;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Soup sizes, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![10_000usize, 100_000, 1_000_000])]
    sizes: Vec<usize>,
    /// Builds per size; the median is reported.
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Worker threads for the build (1 measures the algorithm, not the parallel speed-up).
    #[arg(long, default_value_t = 1)]
    threads: usize,
}

pub fn run(args: &Args) -> Result<()> {
    if args.sizes.len() < 2 || args.repeats == 0 {
        bail!("need at least two sizes and one repeat");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.max(1))
        .build()
        .context("cannot start the thread pool")?;
    println!(
        "kd build on random triangle soups, {} thread(s), median of {}",
        args.threads, args.repeats
    );
    println!(
        "{:>10} {:>12} {:>16} {:>10} {:>12}",
        "N", "seconds", "ns/(N log2 N)", "nodes", "references"
    );
    let mut points = Vec::new();
    for &n in &args.sizes {
        let tris = random_triangles(n, 1);
        let mut times = Vec::new();
        let mut stats = None;
        for _ in 0..args.repeats {
            let start = Instant::now();
            let tree = pool.install(|| KdTree::build(&tris, &KdParams::default()));
            times.push(start.elapsed().as_secs_f64());
            stats = Some(tree.tree().stats());
        }
        times.sort_by(f64::total_cmp);
        let t = times[times.len() / 2];
        let s = stats.expect("at least one repeat");
        let per = t * 1e9 / (n as f64 * (n as f64).log2());
        println!(
            "{n:>10} {t:>12.4} {per:>16.2} {:>10} {:>12}",
            s.nodes, s.references
        );
        points.push(((n as f64).ln(), t.ln()));
    }
    let b = slope(&points);
    println!("fitted exponent b in time = a N^b: {b:.3}");
    Ok(())
}

/// Least-squares slope of `y` over `x`.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (num, den) = points.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    num / den
}

#[cfg(test)]
mod tests {
    #[test]
    fn slope_of_a_power_law() {
        let pts: Vec<(f64, f64)> = [1.0f64, 10.0, 100.0]
            .iter()
            .map(|&n| (n.ln(), (3.0 * n.powf(1.5)).ln()))
            .collect();
        assert!((super::slope(&pts) - 1.5).abs() < 1e-12);
    }
}
