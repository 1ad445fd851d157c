//! Small nodes find their plane by counting: every candidate against every primitive, in
//! vector-friendly groups, instead of sorting events and sweeping. The same plane as the sweep.

use super::super::geo::{Aabb, Real};
use super::super::geo::{RealBits, WideBits};
use super::events::event_pos;
use super::events::{from_ordered_bits, ordered_bits};
use super::{Item, SahCost, SplitChoice, COUNT_BELOW};

/// The cheapest plane of one axis of a node of at most [`COUNT_BELOW`] primitives, offered to
/// `best` as [`sweep`](super::events::sweep) would offer it: every candidate (each distinct bound) is counted against
/// every primitive, `n_l` = bounds beginning below it, `n_r` = bounds ending above it (a flat
/// box ends where it begins), `n_p` = flat boxes in it. Ties go where the sweep puts them: to
/// the lowest position, and there to "planar left".
pub(super) fn count_axis(
    cost: &SahCost,
    cell: &Aabb,
    k: usize,
    items: &[Item],
    best: &mut Option<SplitChoice>,
) {
    debug_assert!(items.len() <= COUNT_BELOW);
    // Padding counts nowhere: it begins above and ends below every candidate, and is not flat.
    let mut lo = [Real::INFINITY; COUNT_BELOW];
    let mut hi = [Real::NEG_INFINITY; COUNT_BELOW];
    let mut flat = [Real::NAN; COUNT_BELOW];
    let mut any_flat = false;
    for (j, (_, b)) in items.iter().enumerate() {
        let (l, h) = (event_pos(b.min[k]), event_pos(b.max[k]));
        lo[j] = l;
        hi[j] = h;
        if l == h {
            flat[j] = l;
            any_flat = true;
        }
    }
    let lanes = items.len().div_ceil(COUNT_LANES) * COUNT_LANES;
    let (lo_n, hi_n, flat_n) = (&lo[..lanes], &hi[..lanes], &flat[..lanes]);
    let axis = cost.axis(cell, k);
    // The cheapest candidate as one key compared without branches: the cost's order bits,
    // then the position's, then "planar right" after "planar left" (the sweep's first wins).
    let mut best_key = (u64::MAX, WideBits::MAX);
    // A plane on the cell's face with nothing lying in it leaves one side empty and flat and
    // the other the whole cell: it costs `C_T + C_I N`, more than a leaf, so it can neither be
    // chosen nor beat a plane that would be (clipped straddlers put many bounds on the faces).
    let (face_lo, face_hi) = (cell.min[k], cell.max[k]);
    for j in 0..items.len() {
        for (x, is_hi) in [(lo[j], false), (hi[j], true)] {
            if (is_hi && x == lo[j]) || (!any_flat && (x <= face_lo || x >= face_hi)) {
                continue;
            }
            let (mut n_l, mut n_r, mut n_p) = (0u32, 0u32, 0u32);
            for (&l, &h) in lo_n.iter().zip(hi_n) {
                n_l += u32::from(l < x);
                n_r += u32::from(h > x);
            }
            // Without flat boxes (spheres never have one) `n_p` is 0: a third of the compares
            // saved.
            if any_flat {
                for &f in flat_n {
                    n_p += u32::from(f == x);
                }
            }
            let (n_l, n_r, n_p) = (n_l as usize, n_r as usize, n_p as usize);
            let at = WideBits::from(ordered_bits(x)) << 1;
            let mut key = (ordered_cost(axis.split(x, n_l + n_p, n_r)), at);
            // Flat primitives in the plane are rare (never for spheres): a predictable branch.
            if n_p > 0 {
                key = key.min((ordered_cost(axis.split(x, n_l, n_r + n_p)), at | 1));
            }
            best_key = best_key.min(key);
        }
    }
    if best_key.0 != u64::MAX {
        SplitChoice::offer(
            best,
            SplitChoice {
                cost: cost_from_ordered(best_key.0),
                axis: k,
                pos: from_ordered_bits((best_key.1 >> 1) as RealBits),
                planar_left: best_key.1 & 1 == 0,
            },
        );
    }
}

/// A cost as an unsigned key in the order of `total_cmp` (`u64::MAX` is above every cost).
#[inline(always)]
pub(super) fn ordered_cost(c: f64) -> u64 {
    let b = c.to_bits();
    if b >> 63 != 0 {
        !b
    } else {
        b | 1 << 63
    }
}

/// The cost of an [`ordered_cost`] key.
#[inline]
pub(super) fn cost_from_ordered(key: u64) -> f64 {
    f64::from_bits(if key >> 63 != 0 {
        key & !(1 << 63)
    } else {
        !key
    })
}

/// [`count_axis`] counts in groups of this many primitives (vector lanes).
pub(super) const COUNT_LANES: usize = 8;
