//! The Whitted integrator: hard shadows from point lights, Lambert plus Phong, mirror
//! reflection, following the peers' shading (`embree_whitted.c`, `nff2pov.py`) term for term.

use super::acc::{Accel, Counter, PrimitiveSet};
use super::geo::{offset_ray_origin, Ray, Real, Vec3};
use super::{Camera, World};
use crate::stats::Tally;
use crate::{Color, Settings};
use std::cell::RefCell;

/// Shadow rays stop this fraction short of the light, as the peers do, so that a light lying
/// on a surface is not shadowed by that surface.
const SHADOW_SHORTEN: Real = 1e-5;

/// No primitive in a [`Occluders`] slot.
const NO_OCCLUDER: u32 = u32::MAX;

/// The last-occluder cache: per bounce depth and light, the primitive that blocked the last
/// shadow ray toward that light from that depth on this thread (or none, when that ray was
/// unoccluded). Neighbouring shadow rays are mostly blocked by the same primitive, so it is
/// tested first and, when it blocks the ray, the traversal is skipped; after an unoccluded ray
/// nothing is tested first. The answer is the same either way (a shadow ray asks whether *any*
/// primitive is hit), so images do not change.
#[derive(Debug)]
struct Occluders {
    /// The [`World::id`] the slots refer to (0: none yet).
    world: u64,
    prims: Vec<u32>,
}

impl Occluders {
    /// Readies the slots for `world`: cleared when the world changed, grown (the only
    /// allocation, once per thread and world) when it has more lights.
    fn prepare(&mut self, world: &World, max_depth: u32) {
        if self.world != world.id() {
            self.world = world.id();
            self.prims.clear();
        }
        let slots = world.lights().len() * (max_depth as usize + 1);
        if self.prims.len() < slots {
            self.prims.resize(slots, NO_OCCLUDER);
        }
    }
}

thread_local! {
    static OCCLUDERS: RefCell<Occluders> = const {
        RefCell::new(Occluders {
            world: 0,
            prims: Vec::new(),
        })
    };
}

/// Traces rays through a [`World`] with an accelerator built over it.
#[derive(Clone, Copy, Debug)]
pub struct Whitted<'a> {
    world: &'a World,
    accel: &'a Accel,
    max_depth: u32,
    ambient: f32,
}

impl<'a> Whitted<'a> {
    /// `accel` must have been built over `world`.
    pub fn new(world: &'a World, accel: &'a Accel, settings: &Settings) -> Self {
        Whitted {
            world,
            accel,
            max_depth: settings.max_depth,
            ambient: settings.ambient,
        }
    }

    /// The radiance (linear RGB, unclamped) arriving along the primary ray `ray`, whose
    /// direction must be a unit vector.
    ///
    /// At the nearest hit, per light whose direction makes `n·L > 0` with the shading normal
    /// `n`, one shadow ray goes from the offset hit point toward the light, up to (just short
    /// of) its distance; an unoccluded light `I` adds `I (Kd C (n·L) + Ks max(0, R·L)^shine)`,
    /// `R` the view direction reflected about `n` (the specular highlight is white: the light's
    /// colour, not the material's). Then `ambient Kd C`, and, when `Ks > 0` and fewer than
    /// `max_depth` bounces were taken, `Ks` times the radiance along `R`. A miss is the
    /// background colour.
    ///
    /// Shadow rays first test the light's last occluder on this thread (see [`Occluders`]),
    /// except when the counter counts work: traversal steps and intersection tests measure the
    /// accelerator, and must not depend on which pixels a thread traced before. (A counter that
    /// counts is one with state; [`accel::NoCount`] has none.)
    /// The colour of pixel `(x, y)`: the mean radiance of the primary rays through the
    /// `samples` offsets in it (see [`sample_offsets`](crate::sample_offsets)), added in order;
    /// one sample is traced as is. [`render`](super::render) and row-sampled measurements share
    /// it, so their pixels agree bit for bit.
    #[inline]
    pub fn pixel<C: Counter>(
        &self,
        camera: &Camera,
        x: u32,
        y: u32,
        samples: &[(Real, Real)],
        tally: &mut Tally<C>,
    ) -> Color {
        if let [(dx, dy)] = samples {
            return self.trace(&camera.ray_at(x, y, *dx, *dy), tally);
        }
        let sum = samples.iter().fold(Color::ZERO, |acc, &(dx, dy)| {
            acc + self.trace(&camera.ray_at(x, y, dx, dy), tally)
        });
        sum * (1.0 / samples.len() as f32)
    }

    #[inline]
    pub fn trace<C: Counter>(&self, ray: &Ray, tally: &mut Tally<C>) -> Color {
        if std::mem::size_of::<C>() != 0 {
            return self.radiance(ray, 0, tally, None);
        }
        OCCLUDERS.with(|cell| match cell.try_borrow_mut() {
            Ok(mut occ) => {
                occ.prepare(self.world, self.max_depth);
                self.radiance(ray, 0, tally, Some(&mut occ.prims))
            }
            // Only a trace inside a trace on one thread gets here: no cache then.
            Err(_) => self.radiance(ray, 0, tally, None),
        })
    }

    fn radiance<C: Counter>(
        &self,
        ray: &Ray,
        depth: u32,
        tally: &mut Tally<C>,
        mut occluders: Option<&mut Vec<u32>>,
    ) -> Color {
        let w = self.world;
        let hit = self
            .accel
            .nearest_counted(w, ray, Real::INFINITY, &mut tally.counter);
        if depth == 0 {
            tally.rays.primary += 1;
        } else {
            tally.rays.reflection += 1;
        }
        let Some(hit) = hit else {
            return w.background();
        };
        if depth == 0 {
            tally.hits.primary += 1;
        } else {
            tally.hits.reflection += 1;
        }

        let s = w.surface(ray, &hit);
        let m = &w.materials()[s.material];
        let n = s.shading_normal;
        let origin = offset_ray_origin(s.position, s.geometric_normal, s.position_error);
        let refl = ray.dir - n * (2.0 * ray.dir.dot(n));

        let mut color = Color::ZERO;
        for (li, light) in w.lights().iter().enumerate() {
            // Shading sees the light from the surface point itself; only the shadow ray starts
            // at the offset origin (an offset can be large against a light that grazes the
            // surface, and must not turn it away).
            let l = (light.position - s.position).normalize_or_zero();
            let ndl = n.dot(l);
            // NaN or zero (a light at the point itself) is skipped too.
            if ndl.is_nan() || ndl <= 0.0 {
                continue;
            }
            let to_light = light.position - origin;
            let dist = to_light.length();
            if !(dist > 0.0) {
                continue;
            }
            tally.rays.shadow += 1;
            let shadow = Ray::new(origin, to_light / dist);
            let t_max = dist * (1.0 - SHADOW_SHORTEN);
            let occluded = match occluders.as_deref_mut() {
                Some(cache) => {
                    let slot = &mut cache[depth as usize * w.lights().len() + li];
                    (*slot != NO_OCCLUDER && w.intersect(*slot, &shadow, t_max).is_some()) || {
                        let found =
                            self.accel
                                .occluder_counted(w, &shadow, t_max, &mut tally.counter);
                        *slot = found.unwrap_or(NO_OCCLUDER);
                        found.is_some()
                    }
                }
                None => self
                    .accel
                    .occluded_counted(w, &shadow, t_max, &mut tally.counter),
            };
            if occluded {
                tally.hits.shadow += 1;
                continue;
            }
            // Geometry in the build's precision, colour in f32.
            let diffuse = m.color * (m.kd * ndl as f32);
            let mut spec = 0.0;
            if m.ks > 0.0 {
                let rl = refl.dot(l);
                if rl > 0.0 {
                    spec = m.ks * (rl as f32).powf(m.shine);
                }
            }
            color += light.intensity * (diffuse + Color::splat(spec));
        }
        if self.ambient != 0.0 {
            color += m.color * (self.ambient * m.kd);
        }
        if m.ks > 0.0 && depth < self.max_depth {
            let dir = refl.normalize_or_zero();
            if dir != Vec3::ZERO {
                let r = Ray::new(origin, dir);
                color += self.radiance(&r, depth + 1, tally, occluders) * m.ks;
            }
        }
        color
    }
}
