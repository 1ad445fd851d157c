//! The AOVs of a tile ([`crate::aov`]): the surface at each pixel's first primary hit, and the
//! work each pixel's rays cost.

use super::acc::{Query, RayCounts};
use super::geo::Real;
use super::{Camera, SurfacePoint, Whitted};
use crate::aov::{AovSet, Aovs, PixelAov};
use crate::stats::Tally;
use crate::{Color, Window};
use scene::Material;

/// The diffuse reflectance at a surface point: `Kd` times the material's colour, the factor
/// of the light's colour in the Lambert term (the `albedo` AOV).
#[inline]
pub fn albedo(material: &Material, _surface: &SurfacePoint) -> Color {
    material.color * material.kd
}

impl Whitted<'_> {
    /// The surface AOVs of the primary ray through offset `(dx, dy)` of pixel `(x, y)`: its
    /// nearest hit (the render's, which is the single ray's lane for lane), the distance to
    /// it, the shading normal facing the ray, the albedo and the primitive.
    fn surface_aov(
        &self,
        camera: &Camera,
        x: u32,
        y: u32,
        (dx, dy): (Real, Real),
        p: &mut PixelAov,
    ) {
        let ray = camera.ray_at(x, y, dx, dy);
        let Some(hit) = self.accel.nearest(self.world, &ray, Real::INFINITY) else {
            return;
        };
        let s = self.world.surface(&ray, &hit);
        let n = s.shading_normal;
        p.depth = hit.t as f32;
        p.normal = [n.x as f32, n.y as f32, n.z as f32];
        p.albedo = albedo(&self.world.materials()[s.material], &s);
        p.primitive = hit.prim;
    }

    /// The AOVs of `set` for the pixels of `rect` (image coordinates), row-major at its width.
    pub(super) fn tile_aovs(
        &self,
        camera: &Camera,
        rect: &Window,
        samples: &[(Real, Real)],
        set: AovSet,
    ) -> Aovs {
        let mut out = Aovs::new(set, rect.width(), rect.height());
        let tw = rect.width() as usize;
        for y in rect.y0..rect.y1 {
            for x in rect.x0..rect.x1 {
                let mut p = PixelAov::default();
                if set.has_surface() {
                    self.surface_aov(camera, x, y, samples[0], &mut p);
                }
                if set.has_counts() {
                    let mut tally = Tally::<RayCounts>::default();
                    self.pixel(camera, x, y, samples, &mut tally);
                    let sat = |v: u64| v.min(u64::from(u32::MAX)) as u32;
                    p.steps = sat(tally.counter.traversal_steps);
                    p.tests = sat(tally.counter.intersection_tests);
                    p.rays = sat(tally.rays.total());
                }
                out.put((y - rect.y0) as usize * tw + (x - rect.x0) as usize, &p);
            }
        }
        out
    }
}
