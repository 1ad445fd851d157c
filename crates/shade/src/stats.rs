//! What a render counts: rays and hits by kind, and the accelerator's work.

use accel::{Counter, LaneCounter, LaneCounts, NoCount, RayCounts, LANES};
use std::ops::AddAssign;

/// One number per kind of ray.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ByKind {
    /// Camera rays, one per pixel.
    pub primary: u64,
    /// Any-hit rays toward point lights.
    pub shadow: u64,
    /// Mirror rays, the total internal reflections at transmitters among them.
    pub reflection: u64,
    /// Transmitted rays, refracted into or out of a transmitter.
    pub refraction: u64,
}

impl ByKind {
    pub fn total(&self) -> u64 {
        self.primary + self.shadow + self.reflection + self.refraction
    }
}

impl AddAssign for ByKind {
    fn add_assign(&mut self, o: ByKind) {
        self.primary += o.primary;
        self.shadow += o.shadow;
        self.reflection += o.reflection;
        self.refraction += o.refraction;
    }
}

/// Totals of a render (or of one tile of it).
///
/// A shadow ray's "hit" means it was occluded. `work` holds the accelerator's traversal steps
/// and intersection tests after the counting pass ([`crate::count_work`]), and zeros after
/// [`crate::render`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderStats {
    pub rays: ByKind,
    pub hits: ByKind,
    pub work: RayCounts,
}

impl AddAssign for RenderStats {
    fn add_assign(&mut self, o: RenderStats) {
        self.rays += o.rays;
        self.hits += o.hits;
        self.work += o.work;
    }
}

/// An accelerator counter whose totals can be read back: [`RayCounts`], or [`NoCount`] (zeros),
/// so that the uncounted render path is compiled without any counting; `Lanes` is its
/// counterpart for a packet's lanes, one pixel each ([`LaneWork`], or [`NoCount`], a
/// zero-sized no-op).
pub trait WorkCounter: Counter + Default {
    type Lanes: LaneTally;
    fn counts(&self) -> RayCounts;
}

impl WorkCounter for NoCount {
    type Lanes = NoCount;
    #[inline]
    fn counts(&self) -> RayCounts {
        RayCounts::default()
    }
}

impl WorkCounter for RayCounts {
    type Lanes = LaneWork;
    #[inline]
    fn counts(&self) -> RayCounts {
        *self
    }
}

/// The per-lane work of a packet's pixels: the packet queries' counts ([`LaneCounter`]), plus
/// the work of rays traced one by one for a lane and the rays cast for it.
pub trait LaneTally: LaneCounter + Default {
    /// Adds `work`, done by lane `l`'s rays traced one by one.
    fn add_single(&mut self, l: usize, work: RayCounts);
    /// Adds `n` rays cast for lane `l`.
    fn add_rays(&mut self, l: usize, n: u64);
}

impl LaneTally for NoCount {
    #[inline(always)]
    fn add_single(&mut self, _l: usize, _work: RayCounts) {}
    #[inline(always)]
    fn add_rays(&mut self, _l: usize, _n: u64) {}
}

/// The work of a packet's lanes, each lane one pixel's: what its packet queries cost
/// (`packets`), what its rays traced one by one cost (`single`: mirror and transmitted rays
/// and the shadow rays from their hits; these are also in the [`Tally`]'s counter, the
/// packets' are not), and the rays cast for it, of every kind.
#[derive(Clone, Copy, Debug, Default)]
pub struct LaneWork {
    pub packets: LaneCounts,
    pub single: [RayCounts; LANES],
    pub rays: [u64; LANES],
}

impl LaneWork {
    /// Lane `l`'s traversal steps, intersection tests and rays.
    pub fn lane(&self, l: usize) -> (u64, u64, u64) {
        let (p, s) = (self.packets.lane(l), self.single[l]);
        (
            p.traversal_steps + s.traversal_steps,
            p.intersection_tests + s.intersection_tests,
            self.rays[l],
        )
    }
}

impl LaneCounter for LaneWork {
    const COUNTS: bool = true;
    #[inline(always)]
    fn traversal_steps(&mut self, lanes: accel::LaneMask) {
        self.packets.traversal_steps(lanes);
    }
    #[inline(always)]
    fn intersection_tests(&mut self, lanes: accel::LaneMask) {
        self.packets.intersection_tests(lanes);
    }
}

impl LaneTally for LaneWork {
    #[inline(always)]
    fn add_single(&mut self, l: usize, work: RayCounts) {
        self.single[l] += work;
    }
    #[inline(always)]
    fn add_rays(&mut self, l: usize, n: u64) {
        self.rays[l] += n;
    }
}

/// The running tally of one thread: ray and hit counts plus the accelerator counter `C`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Tally<C> {
    pub rays: ByKind,
    pub hits: ByKind,
    pub counter: C,
}

impl<C: WorkCounter> Tally<C> {
    pub fn stats(&self) -> RenderStats {
        RenderStats {
            rays: self.rays,
            hits: self.hits,
            work: self.counter.counts(),
        }
    }
}
