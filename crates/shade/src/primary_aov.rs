//! The surface AOVs (depth, normal, albedo, primitive) taken from the primary hits the render
//! already computes: the packet path's [`Whitted::pixels_2x2_surfaces`] hands each lane's first
//! sample's hit and surface point to a [`PrimarySink`] as it shades them, so the AOVs cost
//! their writes, not a second trace. The plain render passes [`NoSurfaces`], whose
//! `RECORDS = false` compiles the recording out.

use super::acc::{LaneMask, LANES};
use super::geo::Real;
use super::render_aov::albedo;
use super::whitted::Shading;
use super::{Camera, Whitted};
use crate::aov::Aovs;
use crate::stats::{Tally, WorkCounter};
use crate::Color;

/// Receives the primary hits of a packet's lanes.
pub(super) trait PrimarySink {
    /// False for a sink that drops everything: the caller skips the recording then.
    const RECORDS: bool;
    /// Lane `lane`'s primary ray hit at distance `t`, with shading frame `sh`.
    fn record(&mut self, lane: usize, t: Real, sh: &Shading);
}

/// The sink of the plain render: records nothing.
pub(super) struct NoSurfaces;

impl PrimarySink for NoSurfaces {
    const RECORDS: bool = false;
    #[inline(always)]
    fn record(&mut self, _: usize, _: Real, _: &Shading) {}
}

/// The surface AOVs of one pixel's primary hit, as the buffers store them.
#[derive(Clone, Copy)]
pub(super) struct PixelSurface {
    pub(super) depth: f32,
    pub(super) normal: [f32; 3],
    pub(super) albedo: Color,
    pub(super) primitive: u32,
}

/// The primary hits of a 2x2 block's lanes (`None`: a miss, or a lane not traced).
#[derive(Default)]
pub(super) struct LaneSurfaces(pub(super) [Option<PixelSurface>; LANES]);

impl PrimarySink for LaneSurfaces {
    const RECORDS: bool = true;
    #[inline]
    fn record(&mut self, lane: usize, t: Real, sh: &Shading) {
        let n = sh.surface.shading_normal;
        self.0[lane] = Some(PixelSurface {
            depth: t as f32,
            normal: [n.x as f32, n.y as f32, n.z as f32],
            albedo: albedo(sh.material, &sh.surface),
            primitive: sh.prim,
        });
    }
}

impl LaneSurfaces {
    /// Writes the surface AOVs of lane `lane` into `aovs` at index `i`; a miss leaves the
    /// buffers' miss values.
    #[inline]
    pub(super) fn store(&self, lane: usize, aovs: &mut Aovs, i: usize) {
        let Some(p) = self.0[lane] else {
            return;
        };
        if let Some(d) = aovs.depth.as_deref_mut() {
            d[i] = p.depth;
        }
        if let Some(b) = aovs.normal.as_deref_mut() {
            b[i] = p.normal;
        }
        if let Some(b) = aovs.albedo.as_deref_mut() {
            b[i] = p.albedo;
        }
        if let Some(b) = aovs.primitive.as_deref_mut() {
            b[i] = p.primitive;
        }
    }
}

impl Whitted<'_> {
    /// [`Whitted::pixels_2x2_counted`] that also returns the surface AOVs of each lane's first
    /// sample's primary hit, from the packet's own hits and shading frames.
    #[inline]
    pub(super) fn pixels_2x2_surfaces<C: WorkCounter>(
        &self,
        camera: &Camera,
        (x, y): (u32, u32),
        active: LaneMask,
        samples: &[(Real, Real)],
        tally: &mut Tally<C>,
        work: &mut C::Lanes,
    ) -> ([Color; LANES], LaneSurfaces) {
        let mut surfaces = LaneSurfaces::default();
        let c = self.pixels_2x2_with(camera, (x, y), active, samples, tally, work, &mut surfaces);
        (c, surfaces)
    }
}
