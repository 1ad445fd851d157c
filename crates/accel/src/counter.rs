//! Work counters of a query: Havran's N_TS (traversal steps) and N_IT (intersection tests).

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
