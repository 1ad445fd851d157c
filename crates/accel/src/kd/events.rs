//! Split events and the sweep over them (Wald & Havran 2006, sec. 4): the events of a
//! primitive's clipped bounds, their order, the sweep that finds an axis's cheapest plane, the
//! classification of a node's primitives from the chosen axis's events, and the split of
//! sorted event lists into the children's in order (sec. 5.2).

use super::super::geo::{Aabb, Real, RealBits, WideBits};
use super::{SahCost, SplitChoice};

/// Kinds of split events, in the order they sort at equal positions.
pub(crate) const END: u8 = 0;
pub(crate) const PLANAR: u8 = 1;
pub(crate) const START: u8 = 2;

/// A split event: a primitive's (clipped) bounds begin, end or lie flat at `pos` on one axis.
/// `prim` is the primitive's index in its node's list.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Event {
    pub pos: Real,
    pub prim: u32,
    pub kind: u8,
}

impl Event {
    #[inline]
    fn key(&self) -> (RealBits, u8, u32) {
        (ordered_bits(self.pos), self.kind, self.prim)
    }
}

/// A total order on [`Real`] as an unsigned key (the order of `total_cmp`).
#[inline]
pub(super) fn ordered_bits(x: Real) -> RealBits {
    let b = x.to_bits();
    let sign: RealBits = 1 << (RealBits::BITS - 1);
    if b & sign != 0 {
        !b
    } else {
        b | sign
    }
}

/// The [`Real`] of an [`ordered_bits`] key.
#[inline]
pub(super) fn from_ordered_bits(bits: RealBits) -> Real {
    let sign: RealBits = 1 << (RealBits::BITS - 1);
    Real::from_bits(if bits & sign != 0 {
        bits & !sign
    } else {
        !bits
    })
}

/// Positions of events: `-0` becomes `+0`, so that equal positions have equal keys.
#[inline]
pub(crate) fn event_pos(x: Real) -> Real {
    x + 0.0
}

/// The split events of a primitive with clipped bounds `b`, appended per axis.
#[inline]
pub(crate) fn split_events(b: &Aabb, prim: u32, events: &mut [Vec<Event>; 3]) {
    for (k, list) in events.iter_mut().enumerate() {
        axis_events(b, k, prim, list);
    }
}

/// The split events of a primitive with clipped bounds `b` on axis `k`, appended to `list`.
#[inline]
pub(super) fn axis_events(b: &Aabb, k: usize, prim: u32, list: &mut Vec<Event>) {
    let (lo, hi) = (event_pos(b.min[k]), event_pos(b.max[k]));
    if lo == hi {
        list.push(Event {
            pos: lo,
            prim,
            kind: PLANAR,
        });
    } else {
        list.push(Event {
            pos: lo,
            prim,
            kind: START,
        });
        list.push(Event {
            pos: hi,
            prim,
            kind: END,
        });
    }
}

pub(crate) fn sort_events(list: &mut [Event]) {
    list.sort_unstable_by_key(Event::key);
}

/// Finds the cheapest plane of one axis by sweeping its sorted events (Wald & Havran, sec. 4.2).
pub(crate) fn sweep(
    cost: &SahCost,
    cell: &Aabb,
    k: usize,
    events: &[Event],
    n: usize,
    best: &mut Option<SplitChoice>,
) {
    sweep_by(cost, cell, k, events, n, best, |e| (e.pos, e.kind));
}

/// [`sweep`] over events in any sorted representation, read through `pos_kind`.
#[inline(always)]
pub(super) fn sweep_by<E: Copy>(
    cost: &SahCost,
    cell: &Aabb,
    k: usize,
    events: &[E],
    n: usize,
    best: &mut Option<SplitChoice>,
    pos_kind: impl Fn(E) -> (Real, u8),
) {
    let axis = cost.axis(cell, k);
    let (mut n_l, mut n_r) = (0usize, n);
    let mut i = 0;
    while i < events.len() {
        let pos = pos_kind(events[i]).0;
        // The events at `pos` by kind; sorted, they come as ends, planar, starts.
        let mut count = [0usize; 3];
        while let Some(&e) = events.get(i) {
            let (p, kind) = pos_kind(e);
            if p != pos {
                break;
            }
            count[kind as usize] += 1;
            i += 1;
        }
        let [ends, planar, starts] = [
            count[END as usize],
            count[PLANAR as usize],
            count[START as usize],
        ];
        n_r -= planar + ends;
        let left = axis.split(pos, n_l + planar, n_r);
        SplitChoice::offer(
            best,
            SplitChoice {
                cost: left,
                axis: k,
                pos,
                planar_left: true,
            },
        );
        if planar > 0 {
            let right = axis.split(pos, n_l, n_r + planar);
            SplitChoice::offer(
                best,
                SplitChoice {
                    cost: right,
                    axis: k,
                    pos,
                    planar_left: false,
                },
            );
        }
        n_l += starts + planar;
    }
}

/// An event of the per-node-sort builder packed into one sortable word: the position's order
/// bits above the kind. The sweep needs no primitive, and one integer sorts fastest (a `u64`
/// in the f32 build, a `u128` in the f64 build).
#[inline]
pub(super) fn packed_event(pos: Real, kind: u8) -> WideBits {
    (WideBits::from(ordered_bits(pos)) << 2) | WideBits::from(kind)
}

/// The position and kind of a [`packed_event`].
#[inline]
pub(super) fn unpack_event(key: WideBits) -> (Real, u8) {
    (from_ordered_bits((key >> 2) as RealBits), (key & 3) as u8)
}

/// The packed split events of clipped bounds `b` on axis `k`, appended to `list`.
#[inline]
pub(super) fn packed_events(b: &Aabb, k: usize, list: &mut Vec<WideBits>) {
    let (lo, hi) = (event_pos(b.min[k]), event_pos(b.max[k]));
    if lo == hi {
        list.push(packed_event(lo, PLANAR));
    } else {
        list.push(packed_event(lo, START));
        list.push(packed_event(hi, END));
    }
}

/// Which children a primitive belongs to after a split.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Side {
    Left,
    Right,
    Both,
}

/// Classifies a node's primitives from the chosen axis's events (Wald & Havran, sec. 4.3).
pub(super) fn classify(events: &[Event], n: usize, split: &SplitChoice) -> Vec<Side> {
    let mut side = vec![Side::Both; n];
    let s = split.pos;
    for e in events {
        let p = e.prim as usize;
        match e.kind {
            END if e.pos <= s => side[p] = Side::Left,
            START if e.pos >= s => side[p] = Side::Right,
            PLANAR => {
                side[p] = if e.pos < s || (e.pos == s && split.planar_left) {
                    Side::Left
                } else {
                    Side::Right
                }
            }
            _ => {}
        }
    }
    side
}

/// Which children a primitive with clipped bounds `b` belongs to, from its bounds alone: the
/// same answer [`classify`] reads from the events.
#[inline]
pub(super) fn side_of(b: &Aabb, split: &SplitChoice) -> Side {
    let (lo, hi) = (b.min[split.axis], b.max[split.axis]);
    let s = split.pos;
    if lo == hi {
        if lo < s || (lo == s && split.planar_left) {
            Side::Left
        } else {
            Side::Right
        }
    } else if hi <= s {
        Side::Left
    } else if lo >= s {
        Side::Right
    } else {
        Side::Both
    }
}

/// One axis's events of a node and the fresh events of its straddlers in the two children.
pub(super) type AxisLists = (Vec<Event>, (Vec<Event>, Vec<Event>));

/// The two children's event lists of one axis: the events of `parent` whose primitive went to
/// one side only (renumbered by that side's map), merged with the side's `fresh` events of
/// re-clipped straddlers. Inputs are sorted by key and renumbering keeps the order, so the
/// results are sorted without a sort (Wald & Havran 2006, sec. 5.2).
pub(super) fn split_events_in_order(
    parent: &[Event],
    side: &[Side],
    maps: [&[u32]; 2],
    only: [usize; 2],
    fresh: [&[Event]; 2],
) -> [Vec<Event>; 2] {
    let mut out: [Vec<Event>; 2] =
        [0, 1].map(|c| Vec::with_capacity((2 * only[c]).min(parent.len()) + fresh[c].len()));
    let mut next = [0usize; 2];
    for e in parent {
        let c = match side[e.prim as usize] {
            Side::Left => 0,
            Side::Right => 1,
            Side::Both => continue,
        };
        let e = Event {
            prim: maps[c][e.prim as usize],
            ..*e
        };
        let (f, j, o) = (fresh[c], &mut next[c], &mut out[c]);
        while *j < f.len() && f[*j].key() < e.key() {
            o.push(f[*j]);
            *j += 1;
        }
        o.push(e);
    }
    for c in 0..2 {
        out[c].extend_from_slice(&fresh[c][next[c]..]);
    }
    out
}
