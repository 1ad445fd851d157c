//! The Whitted integrator: hard shadows from point lights, Lambert plus Phong, mirror
//! reflection, following the peers' shading (`embree_whitted.c`, `nff2pov.py`) term for term.

use super::acc::{Accel, Counter, PrimitiveSet, Query};
use super::geo::{offset_ray_origin, Hit, Ray, Real, Vec3};
use super::{Camera, PointLight, SurfacePoint, World};
use crate::stats::{ByKind, Tally};
use crate::{Color, Settings};
use accel::SKIP_NONE;
use scene::Material;
use std::cell::RefCell;

/// Shadow rays stop this fraction short of the light, as the peers do, so that a light lying
/// on a surface is not shadowed by that surface.
pub(super) const SHADOW_SHORTEN: Real = 1e-5;

/// No primitive in a [`Occluders`] slot.
pub(super) const NO_OCCLUDER: u32 = u32::MAX;

/// The last-occluder cache: per bounce depth and light, the primitive that blocked the last
/// shadow ray toward that light from that depth on this thread (or none, when that ray was
/// unoccluded). Neighbouring shadow rays are mostly blocked by the same primitive, so it is
/// tested first and, when it blocks the ray, the traversal is skipped; after an unoccluded ray
/// nothing is tested first. The answer is the same either way (a shadow ray asks whether *any*
/// primitive is hit), so images do not change.
#[derive(Debug)]
pub(super) struct Occluders {
    /// The [`World::id`] the slots refer to (0: none yet).
    world: u64,
    pub(super) prims: Vec<u32>,
}

impl Occluders {
    /// Readies the slots for `world`: cleared when the world changed, grown (the only
    /// allocation, once per thread and world) when it has more lights.
    pub(super) fn prepare(&mut self, world: &World, max_depth: u32) {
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
    pub(super) static OCCLUDERS: RefCell<Occluders> = const {
        RefCell::new(Occluders {
            world: 0,
            prims: Vec::new(),
        })
    };
}

/// Traces rays through a [`World`] with an accelerator built over it.
#[derive(Clone, Copy, Debug)]
pub struct Whitted<'a> {
    pub(super) world: &'a World,
    pub(super) accel: &'a Accel,
    pub(super) max_depth: u32,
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

    /// The colour of pixel `(x, y)`: the mean radiance of the primary rays through the
    /// `samples` offsets in it (see [`sample_offsets`](crate::sample_offsets)), added in order;
    /// one sample is traced as is. [`render`](super::render()) and row-sampled measurements share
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
    /// Shadow rays first test the light's last occluder on this thread (see `Occluders`),
    /// except when the counter counts work: traversal steps and intersection tests measure the
    /// accelerator, and must not depend on which pixels a thread traced before
    /// ([`accel::Counter::COUNTS`]).
    #[inline]
    pub fn trace<C: Counter>(&self, ray: &Ray, tally: &mut Tally<C>) -> Color {
        if C::COUNTS {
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
        let Some(hit) = count_hit(tally, depth, hit) else {
            return w.background();
        };
        let sh = self.shading(ray, &hit);
        let mut color = Color::ZERO;
        for (li, light) in w.lights().iter().enumerate() {
            let Some(ls) = sh.toward(light) else {
                continue;
            };
            tally.rays.shadow += 1;
            let skip = sh.cannot_occlude(&ls.ray);
            let occluded = match occluders.as_deref_mut() {
                Some(cache) => {
                    let slot = &mut cache[self.slot(depth, li)];
                    (*slot != NO_OCCLUDER
                        && *slot != skip
                        && w.intersect(*slot, &ls.ray, ls.t_max).is_some())
                        || {
                            let found = self.accel.occluder_counted(
                                w,
                                &ls.ray,
                                ls.t_max,
                                skip,
                                &mut tally.counter,
                            );
                            *slot = found.unwrap_or(NO_OCCLUDER);
                            found.is_some()
                        }
                }
                None => self
                    .accel
                    .occluder_counted(w, &ls.ray, ls.t_max, skip, &mut tally.counter)
                    .is_some(),
            };
            if occluded {
                tally.hits.shadow += 1;
                continue;
            }
            color += sh.lit(light, ls.l, ls.ndl);
        }
        self.ambient_and_mirror(&sh, color, depth, tally, occluders)
    }

    /// The cache slot of light `li` at bounce `depth`.
    #[inline]
    pub(super) fn slot(&self, depth: u32, li: usize) -> usize {
        depth as usize * self.world.lights().len() + li
    }

    /// The shading frame at `hit`, the nearest hit of `ray`.
    #[inline]
    fn shading(&self, ray: &Ray, hit: &Hit) -> Shading<'a> {
        let s = self.world.surface(ray, hit);
        let n = s.shading_normal;
        Shading {
            convex_prim: if self.world.convex_toward_normal(hit.prim, &s) {
                hit.prim
            } else {
                SKIP_NONE
            },
            material: &self.world.materials()[s.material],
            origin: offset_ray_origin(s.position, s.geometric_normal, s.position_error),
            refl: ray.dir - n * (2.0 * ray.dir.dot(n)),
            surface: s,
        }
    }

    /// `color` (the lights' sum) plus the ambient term and, for a mirror below `max_depth`,
    /// the reflected radiance.
    #[inline]
    pub(super) fn ambient_and_mirror<C: Counter>(
        &self,
        sh: &Shading,
        mut color: Color,
        depth: u32,
        tally: &mut Tally<C>,
        occluders: Option<&mut Vec<u32>>,
    ) -> Color {
        let m = sh.material;
        if self.ambient != 0.0 {
            color += m.color * (self.ambient * m.kd);
        }
        if m.ks > 0.0 && depth < self.max_depth {
            let dir = sh.refl.normalize_or_zero();
            if dir != Vec3::ZERO {
                let r = Ray::new(sh.origin, dir);
                color += self.radiance(&r, depth + 1, tally, occluders) * m.ks;
            }
        }
        color
    }
}

/// Counts a ray at `depth` (0: primary) and its hit.
#[inline]
pub(super) fn count_hit<C: Counter>(
    tally: &mut Tally<C>,
    depth: u32,
    hit: Option<Hit>,
) -> Option<Hit> {
    fn of_kind(k: &mut ByKind, depth: u32) -> &mut u64 {
        if depth == 0 {
            &mut k.primary
        } else {
            &mut k.reflection
        }
    }
    *of_kind(&mut tally.rays, depth) += 1;
    *of_kind(&mut tally.hits, depth) += u64::from(hit.is_some());
    hit
}

/// What shading needs at a hit, for every light and for the mirror ray.
#[derive(Clone, Copy)]
pub(super) struct Shading<'a> {
    pub(super) surface: SurfacePoint,
    /// The primitive hit when it is convex toward the geometric normal (a triangle; a sphere
    /// seen from outside), else `SKIP_NONE`.
    pub(super) convex_prim: u32,
    pub(super) material: &'a Material,
    /// Where shadow and mirror rays start: the hit point moved off the surface.
    pub(super) origin: Vec3,
    /// The view direction reflected about the shading normal (not normalised).
    pub(super) refl: Vec3,
}

/// A light as seen from a surface point: its direction `l`, the cosine `n·l`, and the shadow
/// ray toward it, which ends at `t_max`.
#[derive(Clone, Copy)]
struct LightSample {
    l: Vec3,
    ndl: Real,
    ray: Ray,
    t_max: Real,
}

/// A shadow ray whose direction `d` has `n_g·d` above this moves away from the tangent plane
/// ([`Shading::cannot_occlude`]).
pub(super) const AWAY_FROM_PLANE: Real = 16.0 * Real::EPSILON;

impl Shading<'_> {
    /// The primitive a shadow ray `ray` from here cannot hit, for the any-hit query to skip:
    /// the primitive it leaves, when that is convex toward the geometric normal and the ray
    /// moves away from the tangent plane (its origin is offset to that side, so a triangle's
    /// plane lies behind it and a sphere only falls away), else `SKIP_NONE`. Skipping it
    /// changes no answer and saves the test every shadow ray would make in its first leaf.
    /// The threshold keeps rays that graze the plane, whose rounded direction could point
    /// either way, tested.
    #[inline]
    fn cannot_occlude(&self, ray: &Ray) -> u32 {
        if self.surface.geometric_normal.dot(ray.dir) > AWAY_FROM_PLANE {
            self.convex_prim
        } else {
            SKIP_NONE
        }
    }

    /// The shadow ray toward `light`, or `None` when the light is behind the surface (or at
    /// the point itself).
    #[inline]
    fn toward(&self, light: &PointLight) -> Option<LightSample> {
        let s = &self.surface;
        // Shading sees the light from the surface point itself; only the shadow ray starts at
        // the offset origin (an offset can be large against a light that grazes the surface,
        // and must not turn it away).
        let l = (light.position - s.position).normalize_or_zero();
        let ndl = s.shading_normal.dot(l);
        // NaN or zero (a light at the point itself) is skipped too.
        if ndl.is_nan() || ndl <= 0.0 {
            return None;
        }
        let to_light = light.position - self.origin;
        let dist = to_light.length();
        if !(dist > 0.0) {
            return None;
        }
        Some(LightSample {
            l,
            ndl,
            ray: Ray::new(self.origin, to_light / dist),
            t_max: dist * (1.0 - SHADOW_SHORTEN),
        })
    }

    /// What an unoccluded `light` adds, seen in direction `l` at cosine `ndl`:
    /// `I (Kd C (n·L) + Ks max(0, R·L)^shine)`.
    #[inline]
    pub(super) fn lit(&self, light: &PointLight, l: Vec3, ndl: Real) -> Color {
        let m = self.material;
        // Geometry in the build's precision, colour in f32.
        let diffuse = m.color * (m.kd * ndl as f32);
        let mut spec = 0.0;
        if m.ks > 0.0 {
            let rl = self.refl.dot(l);
            if rl > 0.0 {
                spec = m.ks * (rl as f32).powf(m.shine);
            }
        }
        light.intensity * (diffuse + Color::splat(spec))
    }
}
