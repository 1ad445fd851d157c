//! Binned SAH for the large nodes of the kd build (Wald, "On fast construction of SAH-based
//! bounding volume hierarchies", 2007; Shevtsov, Soupikov and Kapustin, "Highly parallel fast
//! kd-tree construction for interactive ray tracing of dynamic scenes", 2007).
//!
//! A node with many primitives counts the minima and maxima of its primitives' clipped bounds
//! into a fixed number of bins per axis and evaluates the SAH at the bin boundaries only: O(N)
//! per node instead of a sweep over sorted events. Nodes of at most [`EXACT_BELOW`](crate::EXACT_BELOW)
//! primitives switch to the exact sweep ([`super::exact`]), where the candidates matter most. The root's
//! binning and partition run over parallel chunks: there, one node holds every primitive and
//! the subtree parallelism has nothing to split yet.

use super::super::geo::{Aabb, Lanes, Real};
use super::super::tree::{Subtree, PARALLEL_MIN_PRIMS};
use super::super::PrimitiveSet;
use super::{Builder, SplitChoice};
use rayon::prelude::*;

/// The binning of one build.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Binning {
    pub bins: usize,
    pub exact_below: usize,
}

type Items = Vec<(u32, Aabb)>;

/// Builds the subtree of `cell` holding `items` (ascending indices with clipped bounds).
pub(crate) fn node<S: PrimitiveSet + ?Sized>(
    b: &Builder<'_, S>,
    how: &Binning,
    items: Items,
    cell: Aabb,
    depth: u32,
    out: &mut Subtree,
) {
    if items.len() <= how.exact_below {
        b.exact(&items, cell, depth, out);
        return;
    }
    let Some(split) = choose(b, how.bins, &items, &cell, depth) else {
        out.push_leaf(items.into_iter().map(|(i, _)| i));
        return;
    };
    let (k, s) = (split.axis, split.pos);
    let (left_cell, right_cell) = cell.split_at(k, s);
    let (left, right) = partition(b, items, &cell, k, s);
    let parallel = left.len() + right.len() > PARALLEL_MIN_PRIMS;
    out.push_inner(
        k,
        s,
        parallel,
        |o| node(b, how, left, left_cell, depth + 1, o),
        |o| node(b, how, right, right_cell, depth + 1, o),
    );
}

/// The cheapest bin boundary over the three axes, or `None` for a leaf.
fn choose<S: PrimitiveSet + ?Sized>(
    b: &Builder<'_, S>,
    bins: usize,
    items: &[(u32, Aabb)],
    cell: &Aabb,
    depth: u32,
) -> Option<SplitChoice> {
    let n = items.len();
    if depth >= b.max_depth || !(cell.surface_area() > 0.0) {
        return None;
    }
    let bins = bins_for(bins, n);
    let counts = bin_counts(bins, items, cell);
    // Planes are ranked by the part of the SAH that varies between them, `S_L N_L + S_R N_R`:
    // `C_T` and `C_I / S(cell)` are the same for every plane of the node. Plane `j` of axis `k`
    // cuts `j / bins` of the extent off, so its half areas are `cap + step j` and
    // `cap + step (bins - j)`: a few operations per plane, and the cost itself (with the
    // plane's f32 position) only for the winner.
    let mut best: Option<(f64, usize, Real, usize, usize)> = None;
    for k in 0..3 {
        let (lo, hi) = (cell.min[k], cell.max[k]);
        if !(hi > lo) {
            continue;
        }
        let (starts, ends) = counts[2 * k * bins..2 * (k + 1) * bins].split_at(bins);
        let (cap, ring) = b.cost.axis(cell, k).cap_and_ring();
        let step = ring * f64::from(hi - lo) / bins as f64;
        // Plane j lies between bins j-1 and j: left holds what starts below it, right what
        // ends at or above it (an estimate; the partition decides exactly).
        let (mut n_l, mut n_r) = (0u32, n as u32);
        for j in 1..bins {
            n_l += starts[j - 1];
            n_r -= ends[j - 1];
            let cut = j as f64;
            let weight = (cap + step * cut) * f64::from(n_l)
                + (cap + step * (bins as f64 - cut)) * f64::from(n_r);
            if best.is_none_or(|b| weight < b.0) {
                if let Some(pos) = plane(lo, hi, j, bins) {
                    best = Some((weight, k, pos, n_l as usize, n_r as usize));
                }
            }
        }
    }
    let (_, k, pos, n_l, n_r) = best?;
    let choice = SplitChoice {
        cost: b.cost.axis(cell, k).split(pos, n_l, n_r),
        axis: k,
        pos,
        planar_left: true,
    };
    Some(choice).filter(|c| b.worth_splitting(c, cell, n))
}

/// The position of plane `j` of `bins` across `[lo, hi]`, or `None` where rounding puts it on
/// a face (a tiny extent): such a plane would only copy the cell.
#[inline]
fn plane(lo: Real, hi: Real, j: usize, bins: usize) -> Option<Real> {
    let pos = lo + (hi - lo) * (j as Real / bins as Real);
    (pos > lo && pos < hi).then_some(pos)
}

/// The bins of a node of `n` primitives: `max_bins` for large nodes, fewer for small ones,
/// where `max_bins` planes per axis would far outnumber the `2n` bounds they stand for (and
/// their sweep would cost more than the binning).
fn bins_for(max_bins: usize, n: usize) -> usize {
    (n.next_power_of_two() / 4)
        .clamp(16, max_bins.max(16))
        .min(max_bins)
}

/// Per axis `k`, the bins of the items' minima (`[2k * bins..][..bins]`) and maxima (the next
/// `bins`), counted in one pass over the items; a flat axis keeps zero counts. Large nodes
/// count chunks in parallel and add them up.
fn bin_counts(bins: usize, items: &[(u32, Aabb)], cell: &Aabb) -> Vec<u32> {
    let lo = cell.min;
    let extent = cell.max - cell.min;
    let scale: [Real; 3] = std::array::from_fn(|k| {
        if extent[k] > 0.0 {
            bins as Real / extent[k]
        } else {
            0.0
        }
    });
    // Bin `trunc((x - lo[k]) * scale[k])` clamped to `0..bins` (NaN to 0), six bounds per item
    // in two groups of lanes: the three minima with the x maximum, then the y and z maxima.
    let top = (bins - 1) as Real;
    let group = |a: [usize; 4]| {
        (
            Lanes::from_array(a.map(|k| lo[k])),
            Lanes::from_array(a.map(|k| scale[k])),
        )
    };
    let (lo_a, scale_a) = group([0, 1, 2, 0]);
    let (lo_b, scale_b) = group([1, 2, 1, 2]);
    let count = |items: &[(u32, Aabb)]| {
        let mut counts = vec![0u32; 6 * bins];
        for (_, bx) in items {
            let (p, q) = (bx.min, bx.max);
            let a = ((Lanes::from_array([p.x, p.y, p.z, q.x]) - lo_a) * scale_a).bin_indices(top);
            let b = ((Lanes::from_array([q.y, q.z, q.y, q.z]) - lo_b) * scale_b).bin_indices(top);
            // Minima of axis k count at [2k * bins..], maxima at [(2k + 1) * bins..].
            counts[a[0] as usize] += 1;
            counts[2 * bins + a[1] as usize] += 1;
            counts[4 * bins + a[2] as usize] += 1;
            counts[bins + a[3] as usize] += 1;
            counts[3 * bins + b[0] as usize] += 1;
            counts[5 * bins + b[1] as usize] += 1;
        }
        counts
    };
    if items.len() <= PARALLEL_BIN_MIN {
        return count(items);
    }
    items
        .par_chunks(PARALLEL_BIN_MIN / 2)
        .map(count)
        .reduce_with(|mut a, b| {
            a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
            a
        })
        .unwrap_or_else(|| vec![0u32; 6 * bins])
}

/// Nodes with more items than this bin them in parallel chunks.
const PARALLEL_BIN_MIN: usize = 1 << 16;

/// Sends each primitive to the children its bounds reach into; straddlers are clipped again.
fn partition<S: PrimitiveSet + ?Sized>(
    b: &Builder<'_, S>,
    items: Items,
    cell: &Aabb,
    k: usize,
    s: Real,
) -> (Items, Items) {
    if items.len() > PARALLEL_BIN_MIN {
        // One node at the top of the tree: partition chunks in parallel, then concatenate in
        // order (children keep their items ascending).
        let parts: Vec<(Items, Items)> = items
            .par_chunks(PARALLEL_BIN_MIN / 2)
            .map(|chunk| partition_chunk(b, chunk, cell, k, s))
            .collect();
        let (mut left, mut right) = (Vec::new(), Vec::new());
        for (l, r) in parts {
            left.extend(l);
            right.extend(r);
        }
        return (left, right);
    }
    partition_chunk(b, &items, cell, k, s)
}

fn partition_chunk<S: PrimitiveSet + ?Sized>(
    b: &Builder<'_, S>,
    items: &[(u32, Aabb)],
    cell: &Aabb,
    k: usize,
    s: Real,
) -> (Items, Items) {
    let (mut left, mut right) = (
        Vec::with_capacity(items.len()),
        Vec::with_capacity(items.len()),
    );
    for &(i, bx) in items {
        let (lo, hi) = (bx.min[k], bx.max[k]);
        if hi <= s {
            // Below the plane, or lying in it (planar primitives go left).
            left.push((i, bx));
        } else if lo >= s {
            right.push((i, bx));
        } else {
            let (l, r) = b.prims.split_bounds(i, &bx, cell, k, s);
            if !l.is_empty() {
                left.push((i, l));
            }
            if !r.is_empty() {
                right.push((i, r));
            }
        }
    }
    (left, right)
}
