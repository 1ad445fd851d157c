//! Work counters of a query: Havran's N_TS (traversal steps) and N_IT (intersection tests),
//! for one ray ([`Counter`]) and per lane of a packet ([`LaneCounter`]).
//!
//! A traversal step is one node (inner or leaf) a ray's walk visits, as Havran counts N_TS; an
//! intersection test is one ray-primitive test, N_IT. For a packet lane: the lane counts a step
//! for each node the packet visits while the lane is active in it (its interval reaches the
//! node and it is not done), and a test for each primitive tested with the lane active in the
//! test's mask; brute force answers a packet lane by lane, so a lane's counts are its ray's.

/// Counts the work of a query: Havran's N_TS (traversal steps) and N_IT (intersection tests).
///
/// Queries are generic over the counter, so the uncounted path ([`NoCount`]) compiles to the same
/// code as if counting did not exist.
pub trait Counter {
    /// Whether this counter counts: callers that trace differently when counting (ray by ray,
    /// without caches whose hits depend on what a thread traced before) branch on this constant,
    /// which the compiler folds away.
    const COUNTS: bool;
    fn traversal_step(&mut self);
    fn intersection_test(&mut self);
}

/// The counter that counts nothing (zero cost).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoCount;

impl Counter for NoCount {
    const COUNTS: bool = false;
    #[inline(always)]
    fn traversal_step(&mut self) {}
    #[inline(always)]
    fn intersection_test(&mut self) {}
}

/// Totals of traversal steps and intersection tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounts {
    pub traversal_steps: u64,
    pub intersection_tests: u64,
}

impl Counter for RayCounts {
    const COUNTS: bool = true;
    #[inline(always)]
    fn traversal_step(&mut self) {
        self.traversal_steps += 1;
    }
    #[inline(always)]
    fn intersection_test(&mut self) {
        self.intersection_tests += 1;
    }
}

impl std::ops::AddAssign for RayCounts {
    fn add_assign(&mut self, o: RayCounts) {
        self.traversal_steps += o.traversal_steps;
        self.intersection_tests += o.intersection_tests;
    }
}

/// Lanes of a packet, bit `l` for lane `l` (the packets' `LaneMask`).
pub type LaneBits = geometry::lanes::Mask4;

/// Counts the work of a packet query per lane (see the module's definitions of a step and a
/// test for a lane).
///
/// Packet queries are generic over it, so the uncounted walk ([`NoCount`]) compiles to the same
/// code as if counting did not exist.
pub trait LaneCounter {
    /// Whether this counter counts (a constant the compiler folds away).
    const COUNTS: bool;
    /// A traversal step for each lane of `lanes`.
    fn traversal_steps(&mut self, lanes: LaneBits);
    /// An intersection test for each lane of `lanes`.
    fn intersection_tests(&mut self, lanes: LaneBits);
}

impl LaneCounter for NoCount {
    const COUNTS: bool = false;
    #[inline(always)]
    fn traversal_steps(&mut self, _lanes: LaneBits) {}
    #[inline(always)]
    fn intersection_tests(&mut self, _lanes: LaneBits) {}
}

/// Per-lane totals of traversal steps and intersection tests of a packet's lanes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LaneCounts {
    pub traversal_steps: [u64; 4],
    pub intersection_tests: [u64; 4],
}

impl LaneCounts {
    /// Lane `l`'s counts.
    pub fn lane(&self, l: usize) -> RayCounts {
        RayCounts {
            traversal_steps: self.traversal_steps[l],
            intersection_tests: self.intersection_tests[l],
        }
    }

    /// The sum over the lanes.
    pub fn total(&self) -> RayCounts {
        RayCounts {
            traversal_steps: self.traversal_steps.iter().sum(),
            intersection_tests: self.intersection_tests.iter().sum(),
        }
    }
}

/// Per lane mask, its lanes as ones: adding a row to the counts is two 128-bit adds.
const LANE_ONES: [[u64; 4]; 16] = {
    let mut t = [[0; 4]; 16];
    let mut m = 0;
    while m < 16 {
        let mut l = 0;
        while l < 4 {
            t[m][l] = (m as u64 >> l) & 1;
            l += 1;
        }
        m += 1;
    }
    t
};

#[inline(always)]
fn add_lanes(counts: &mut [u64; 4], lanes: LaneBits) {
    let ones = &LANE_ONES[(lanes & 15) as usize];
    for l in 0..4 {
        counts[l] += ones[l];
    }
}

impl LaneCounter for LaneCounts {
    const COUNTS: bool = true;
    #[inline(always)]
    fn traversal_steps(&mut self, lanes: LaneBits) {
        add_lanes(&mut self.traversal_steps, lanes);
    }
    #[inline(always)]
    fn intersection_tests(&mut self, lanes: LaneBits) {
        add_lanes(&mut self.intersection_tests, lanes);
    }
}

/// Lane `lane` of a [`LaneCounter`] seen as a single ray's [`Counter`]: for queries that answer
/// a packet lane by lane with the single-ray code.
#[derive(Debug)]
pub struct OneLane<'a, L> {
    pub lanes: &'a mut L,
    pub lane: usize,
}

impl<L: LaneCounter> Counter for OneLane<'_, L> {
    const COUNTS: bool = L::COUNTS;
    #[inline(always)]
    fn traversal_step(&mut self) {
        self.lanes.traversal_steps(1 << self.lane);
    }
    #[inline(always)]
    fn intersection_test(&mut self) {
        self.lanes.intersection_tests(1 << self.lane);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_counts_add_by_mask() {
        let mut c = LaneCounts::default();
        c.traversal_steps(0b1011);
        c.traversal_steps(0b0010);
        c.intersection_tests(0b1000);
        OneLane {
            lanes: &mut c,
            lane: 2,
        }
        .intersection_test();
        assert_eq!(c.traversal_steps, [1, 2, 0, 1]);
        assert_eq!(c.intersection_tests, [0, 0, 1, 1]);
        assert_eq!(c.total().traversal_steps, 4);
        assert_eq!(c.lane(1).traversal_steps, 2);
    }
}
