//! The AOVs of a tile ([`crate::aov`]): the surface at each pixel's first primary hit, and the
//! work each pixel's rays cost on the path that renders the image.
//!
//! # What a pixel's counts are
//! `rays`: every ray cast for the pixel (primary, shadow, reflection, refraction), as
//! [`RenderStats::rays`] counts them. `steps` and `tests`: the accelerator's traversal steps
//! and ray-primitive intersection tests of those rays, where the render traces them. Primary
//! rays and their shadow rays go through the accelerator as 2x2 packets, whose lanes count as
//! [`accel::LaneCounter`] defines (a lane counts a node each time the packet visits it with
//! the lane active, a test for each primitive tested with the lane active); mirror and
//! transmitted rays and their shadow rays are traced one by one and count as Havran's N_TS and
//! N_IT do. A shadow ray's test of the last occluder (the cache that spares the traversal) is
//! one test. The cache starts empty in each tile, so a pixel's counts depend on its tile and
//! its 2x2 block only, not on the thread or on what was traced before; they are sums over the
//! pixel's samples.

use super::acc::{Query, RayCounts, LANES};
use super::geo::{Real, LANES_ARE_SIMD};
use super::whitted::{NO_OCCLUDER, OCCLUDERS};
use super::{Camera, SurfacePoint, Whitted};
use crate::aov::Aovs;
use crate::stats::{LaneWork, RenderStats, Tally};
use crate::{Color, Window};
use glam::Vec3 as Rgb;
use scene::Material;

/// The diffuse reflectance at a surface point: `Kd` times the surface's base colour (the
/// material's colour times its texture and vertex colours), the factor of the light's colour
/// in the Lambert term (the `albedo` AOV).
#[inline]
pub fn albedo(material: &Material, surface: &SurfacePoint) -> Color {
    surface.base_color * material.kd
}

/// A per-pixel count as stored: saturated at `u32::MAX`.
fn saturated(v: u64) -> u32 {
    v.min(u64::from(u32::MAX)) as u32
}

impl Whitted<'_> {
    /// Fills the surface AOVs (depth, normal, albedo, primitive) of `aovs`, the buffers of the
    /// pixels of `rect` (image coordinates), from the primary ray through `offset` of each
    /// pixel (the first sample's): its nearest hit, the distance to it, the shading normal
    /// facing the ray, the albedo and the primitive. For the render that traces ray by ray;
    /// the packet path takes them from its own hits (`primary_aov.rs`), the same values.
    pub(super) fn surface_aovs(
        &self,
        camera: &Camera,
        rect: &Window,
        (dx, dy): (Real, Real),
        aovs: &mut Aovs,
    ) {
        let tw = rect.width() as usize;
        for y in rect.y0..rect.y1 {
            for x in rect.x0..rect.x1 {
                let i = (y - rect.y0) as usize * tw + (x - rect.x0) as usize;
                let ray = camera.ray_at(x, y, dx, dy);
                // The buffers start as misses.
                let Some(hit) = self.accel.nearest(self.world, &ray, Real::INFINITY) else {
                    continue;
                };
                let s = self.world.surface(&ray, &hit);
                let n = s.shading_normal;
                if let Some(d) = aovs.depth.as_deref_mut() {
                    d[i] = hit.t as f32;
                }
                if let Some(b) = aovs.normal.as_deref_mut() {
                    b[i] = [n.x as f32, n.y as f32, n.z as f32];
                }
                if let Some(b) = aovs.albedo.as_deref_mut() {
                    b[i] = albedo(&self.world.materials()[s.material], &s);
                }
                if let Some(b) = aovs.primitive.as_deref_mut() {
                    b[i] = hit.prim;
                }
            }
        }
    }

    /// Renders the pixels of `rect` (a tile of the image's grid whose corner is `grid`, clipped
    /// to the window) into `buf` (row-major at the rect's width) exactly as the plain render
    /// does, the same 2x2 packets from the grid tile's corner, and stores each pixel's steps,
    /// tests and rays in `aovs` (see the module's definitions). Returns the tile's statistics,
    /// whose [`RenderStats::work`] is the sum of its pixels' counts.
    pub(super) fn trace_tile_counted(
        &self,
        camera: &Camera,
        (gx, gy): (u32, u32),
        rect: &Window,
        samples: &[(Real, Real)],
        buf: &mut [Rgb],
        aovs: &mut Aovs,
    ) -> RenderStats {
        let Window { x0, x1, y0, y1 } = *rect;
        let tw = rect.width() as usize;
        OCCLUDERS.with(|cell| {
            if let Ok(mut occ) = cell.try_borrow_mut() {
                occ.prepare(self.world, self.max_depth);
                occ.prims.fill(NO_OCCLUDER);
            }
        });
        let mut tally = Tally::<RayCounts>::default();
        // The count buffers, apart from the surface ones (`surfaces`) while the tile fills them.
        let (mut steps, mut tests, mut rays) =
            (aovs.steps.take(), aovs.tests.take(), aovs.rays.take());
        let surfaces = &mut *aovs;
        let surface = surfaces.set().has_surface();
        let mut store = |i: usize, counts: (u64, u64, u64)| {
            for (buf, c) in [
                (&mut steps, counts.0),
                (&mut tests, counts.1),
                (&mut rays, counts.2),
            ] {
                if let Some(b) = buf {
                    b[i] = saturated(c);
                }
            }
        };
        if LANES_ARE_SIMD {
            let (bx0, by0) = (gx + (x0 - gx) / 2 * 2, gy + (y0 - gy) / 2 * 2);
            let mut packet_work = RayCounts::default();
            for y in (by0..y1).step_by(2) {
                for x in (bx0..x1).step_by(2) {
                    let inside = |l: u32| {
                        let (px, py) = (x + l % 2, y + l / 2);
                        (x0..x1).contains(&px) && (y0..y1).contains(&py)
                    };
                    let active = (0..LANES as u32)
                        .filter(|&l| inside(l))
                        .fold(0, |m, l| m | 1 << l);
                    let mut work = LaneWork::default();
                    let (c, s) = if surface {
                        let (c, s) = self.pixels_2x2_surfaces(
                            camera,
                            (x, y),
                            active,
                            samples,
                            &mut tally,
                            &mut work,
                        );
                        (c, Some(s))
                    } else {
                        let c = self.pixels_2x2_counted(
                            camera,
                            (x, y),
                            active,
                            samples,
                            &mut tally,
                            &mut work,
                        );
                        (c, None)
                    };
                    packet_work += work.packets.total();
                    for l in (0..LANES as u32).filter(|&l| inside(l)) {
                        let (px, py) = (x + l % 2, y + l / 2);
                        let i = (py - y0) as usize * tw + (px - x0) as usize;
                        buf[i] = c[l as usize];
                        store(i, work.lane(l as usize));
                        if let Some(s) = &s {
                            s.store(l as usize, surfaces, i);
                        }
                    }
                }
            }
            tally.counter += packet_work;
        } else {
            for y in y0..y1 {
                for x in x0..x1 {
                    let (c0, r0) = (tally.counter, tally.rays.total());
                    buf[(y - y0) as usize * tw + (x - x0) as usize] =
                        self.pixel(camera, x, y, samples, &mut tally);
                    let c = tally.counter;
                    store(
                        (y - y0) as usize * tw + (x - x0) as usize,
                        (
                            c.traversal_steps - c0.traversal_steps,
                            c.intersection_tests - c0.intersection_tests,
                            tally.rays.total() - r0,
                        ),
                    );
                }
            }
        }
        (aovs.steps, aovs.tests, aovs.rays) = (steps, tests, rays);
        tally.stats()
    }
}
