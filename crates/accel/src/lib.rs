//! Acceleration structures over anything with bounds: brute force, midpoint BSP, SAH kd-tree.
//!
//! This crate owns the [`PrimitiveSet`] view of a scene's primitives (count, bounds, clipped
//! bounds, intersection by index), the query interface shared by every accelerator (nearest hit,
//! any hit up to a distance), and the accelerators themselves. Trees store primitive indices
//! only and are queried together with the primitive set they were built from.
//!
//! It must not know spheres or triangles by name, nor shading, scenes or files.

mod brute;
mod counter;
mod set;

pub use brute::BruteForce;
pub use counter::{Counter, NoCount, RayCounts};
pub use geometry::{Aabb, Hit, Ray, Real};
pub use set::PrimitiveSet;

/// Which accelerator to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AccelKind {
    /// Test every primitive: the oracle every tree is checked against.
    None,
}

impl AccelKind {
    pub fn name(self) -> &'static str {
        match self {
            AccelKind::None => "none",
        }
    }
}

impl std::str::FromStr for AccelKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(AccelKind::None),
            other => Err(format!("unknown accelerator '{other}' (expected none)")),
        }
    }
}

/// An accelerator chosen at run time.
#[derive(Debug)]
pub enum Accel {
    None(BruteForce),
}

impl Accel {
    /// Builds the accelerator of `kind` over `prims`.
    pub fn build<S: PrimitiveSet + ?Sized>(kind: AccelKind, prims: &S) -> Self {
        match kind {
            AccelKind::None => Accel::None(BruteForce::new(prims)),
        }
    }

    pub fn kind(&self) -> AccelKind {
        match self {
            Accel::None(_) => AccelKind::None,
        }
    }

    /// The nearest hit with `0 < t <= t_max`, ties broken by the lower primitive index.
    #[inline]
    pub fn nearest<S: PrimitiveSet + ?Sized>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
    ) -> Option<Hit> {
        self.nearest_counted(prims, ray, t_max, &mut NoCount)
    }

    /// Whether any primitive is hit with `0 < t <= t_max` (shadow rays); stops at the first.
    #[inline]
    pub fn occluded<S: PrimitiveSet + ?Sized>(&self, prims: &S, ray: &Ray, t_max: Real) -> bool {
        self.occluded_counted(prims, ray, t_max, &mut NoCount)
    }

    /// [`Accel::nearest`], counting traversal steps and intersection tests in `c`.
    #[inline]
    pub fn nearest_counted<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        c: &mut C,
    ) -> Option<Hit> {
        match self {
            Accel::None(b) => b.nearest(prims, ray, t_max, c),
        }
    }

    /// [`Accel::occluded`], counting traversal steps and intersection tests in `c`.
    #[inline]
    pub fn occluded_counted<S: PrimitiveSet + ?Sized, C: Counter>(
        &self,
        prims: &S,
        ray: &Ray,
        t_max: Real,
        c: &mut C,
    ) -> bool {
        match self {
            Accel::None(b) => b.occluded(prims, ray, t_max, c),
        }
    }
}
