//! The Whitted integrator: hard shadows from point lights, Lambert plus Phong, mirror
//! reflection, following the peers' shading (`embree_whitted.c`, `nff2pov.py`) term for term,
//! and refraction through transmitters (T. Whitted, "An Improved Illumination Model for Shaded
//! Display", CACM 23(6), 1980), which the peers do not render.
//!
//! # The shading model
//! At a hit, with `n` the shading normal turned toward the ray:
//!
//! `I = sum over unshadowed lights of I_l (Kd C (n·L) + Ks max(0, R·L)^shine)
//!      + ambient Kd C + Ks I(R) + T I(T_dir)`
//!
//! the last two terms only below the depth limit. `Ks` weighs the mirror ray and `T` (NFF's
//! transmittance, "fraction of contribution of the transmitting ray") the transmitted one, each
//! on its own, as NFF weighs them: nothing couples `Kd`, `Ks` and `T` (NFF does not ask that
//! they sum to 1), no Fresnel term moves weight between the two rays, and both are white (the
//! material's colour tints neither). The transmitted direction follows Snell's law with the
//! material's index: entering where the ray meets the outward side (`d·n_out < 0`, see
//! [`World::faces_outward`]) with relative index `1 / ior`, leaving elsewhere with `ior`. Past
//! the critical angle (total internal reflection) no ray is transmitted and `T` goes to the
//! mirror ray, which is then traced with weight `Ks + T` and counted once, as a reflection
//! ray: it is the same ray, so tracing it twice would buy nothing. Where no direction can be
//! transmitted at all (a shading normal that bends the refracted ray back to the incident side,
//! or a direction that vanishes) `T` goes to the mirror ray in the same way, so the pixel loses
//! no weight and the ray counts stay those of total internal reflection. A transmitter casts its
//! mirror ray even when `Ks = 0` (weight 0 then, unless reflection is total): a transparent
//! surface spawns a reflected and a transmitted ray, as in Whitted's model and as the SPD
//! counts them (its `gears`, whose glass has `Ks = 0`, publishes 47 % more reflected than
//! refracted rays; without these rays sahara casts 71 % fewer reflected rays than that, with
//! them it lands within 3 % on all four counts). Shadow rays treat transmitters as opaque, as
//! Whitted's model does: a shadow ray is an any-hit query for occlusion, and letting light
//! through glass would take the nearest hits along it with their materials (and still not bend
//! the light, so caustics would be wrong anyway); the SPD counts its shadow rays this way.
//!
//! Depth: the primary ray is level 1 and each reflection or refraction adds one, as in the
//! SPD's testing procedure; `max_depth` (`--depth`) is the number of levels after the primary
//! ray, so the SPD's "at most 5 levels" is `--depth 4`.

use super::acc::{Accel, Counter, PrimitiveSet, Query};
use super::geo::{offset_ray_origin, offset_ray_origin_through, Hit, Ray, Real, Vec3};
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
    /// colour, not the material's). Then `ambient Kd C`, and, when fewer than `max_depth`
    /// bounces were taken, `Ks` times the radiance along `R` (when `Ks > 0`, or `T > 0`) and `T`
    /// times the radiance along the transmitted ray (when `T > 0`; see the module docs for
    /// total internal reflection). A miss is the background colour.
    ///
    /// Shadow rays first test the light's last occluder on this thread (see `Occluders`),
    /// except when the counter counts work: traversal steps and intersection tests measure the
    /// accelerator, and must not depend on which pixels a thread traced before
    /// ([`accel::Counter::COUNTS`]).
    #[inline]
    pub fn trace<C: Counter>(&self, ray: &Ray, tally: &mut Tally<C>) -> Color {
        if C::COUNTS {
            return self.radiance(ray, 0, Kind::Primary, tally, None);
        }
        OCCLUDERS.with(|cell| match cell.try_borrow_mut() {
            Ok(mut occ) => {
                occ.prepare(self.world, self.max_depth);
                self.radiance(ray, 0, Kind::Primary, tally, Some(&mut occ.prims))
            }
            // Only a trace inside a trace on one thread gets here: no cache then.
            Err(_) => self.radiance(ray, 0, Kind::Primary, tally, None),
        })
    }

    fn radiance<C: Counter>(
        &self,
        ray: &Ray,
        depth: u32,
        kind: Kind,
        tally: &mut Tally<C>,
        mut occluders: Option<&mut Vec<u32>>,
    ) -> Color {
        let w = self.world;
        let hit = self
            .accel
            .nearest_counted(w, ray, Real::INFINITY, &mut tally.counter);
        let Some(hit) = count_hit(tally, kind, hit) else {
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
                    (*slot != NO_OCCLUDER && *slot != skip && {
                        tally.counter.intersection_test();
                        w.intersect(*slot, &ls.ray, ls.t_max).is_some()
                    }) || {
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
        self.ambient_and_secondary(&sh, color, depth, tally, occluders)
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
            prim: hit.prim,
            dir: ray.dir,
            surface: s,
        }
    }

    /// `color` (the lights' sum) plus the ambient term and, below `max_depth`, the mirror's
    /// and the transmitter's rays (the module docs give the weights). An opaque material
    /// (`T <= 0`) takes the mirror branch alone (when `Ks > 0`), as a scene without
    /// transmitters always does.
    #[inline]
    pub(super) fn ambient_and_secondary<C: Counter>(
        &self,
        sh: &Shading,
        mut color: Color,
        depth: u32,
        tally: &mut Tally<C>,
        mut occluders: Option<&mut Vec<u32>>,
    ) -> Color {
        let m = sh.material;
        if self.ambient != 0.0 {
            color += m.color * (self.ambient * m.kd);
        }
        if depth >= self.max_depth {
            return color;
        }
        let mut mirror = m.ks;
        let mut reflect = mirror > 0.0;
        let mut through = None;
        if m.is_transmitter() {
            // A transmitter casts its mirror ray whatever its Ks (module docs).
            reflect = true;
            mirror = mirror.max(0.0);
            match sh.transmitted(self.world) {
                Transmitted::Ray(r) => through = Some(r),
                // T goes to the mirror ray, counted once as a reflection (module docs).
                Transmitted::TotalInternalReflection | Transmitted::Nothing => {
                    mirror += m.transmittance
                }
            }
        }
        if reflect {
            let dir = sh.refl.normalize_or_zero();
            if dir != Vec3::ZERO {
                let r = Ray::new(sh.origin, dir);
                let cache = occluders.as_deref_mut();
                color += self.radiance(&r, depth + 1, Kind::Reflection, tally, cache) * mirror;
            }
        }
        if let Some(r) = through {
            color +=
                self.radiance(&r, depth + 1, Kind::Refraction, tally, occluders) * m.transmittance;
        }
        color
    }
}

/// The kinds of rays traced for their radiance (shadow rays are counted apart).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Primary,
    Reflection,
    Refraction,
}

/// Counts a ray of `kind` and its hit.
#[inline]
pub(super) fn count_hit<C: Counter>(
    tally: &mut Tally<C>,
    kind: Kind,
    hit: Option<Hit>,
) -> Option<Hit> {
    fn of_kind(k: &mut ByKind, kind: Kind) -> &mut u64 {
        match kind {
            Kind::Primary => &mut k.primary,
            Kind::Reflection => &mut k.reflection,
            Kind::Refraction => &mut k.refraction,
        }
    }
    *of_kind(&mut tally.rays, kind) += 1;
    *of_kind(&mut tally.hits, kind) += u64::from(hit.is_some());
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
    /// The primitive hit.
    pub(super) prim: u32,
    /// The direction of the ray that hit (a unit vector).
    pub(super) dir: Vec3,
}

/// What a transmitter passes on at a hit ([`Shading::transmitted`]).
#[derive(Clone, Copy, Debug)]
pub(super) enum Transmitted {
    /// The refracted ray, starting on the far side of the surface.
    Ray(Ray),
    /// Past the critical angle: everything is reflected.
    TotalInternalReflection,
    /// A degenerate frame (a direction that vanished, or one bent back to the incoming side by
    /// a shading normal): no ray; the weight goes to the mirror ray, as at total internal
    /// reflection.
    Nothing,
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
    /// The ray refracted through the surface by Snell's law (module docs): relative index
    /// `eta = 1 / ior` entering, `ior` leaving; with `c = -d·n`, `k = 1 - eta² (1 - c²)` and
    /// the direction `eta d + (eta c - sqrt k) n` (Snell's law in vector form, as in Pharr,
    /// Jakob and Humphreys, *Physically Based Rendering* 3rd ed., sec. 8.2), total internal
    /// reflection when `k < 0`. `n` is the shading normal, or the geometric one where
    /// the shading normal faces away from the ray. The ray starts at the hit point moved to the
    /// far side ([`offset_ray_origin_through`]).
    #[inline]
    pub(super) fn transmitted(&self, world: &World) -> Transmitted {
        let s = &self.surface;
        let ior = self.material.ior as Real;
        let eta = if world.faces_outward(self.prim, s) {
            1.0 / ior
        } else {
            ior
        };
        let d = self.dir;
        let (n, c) = match -d.dot(s.shading_normal) {
            c if c > 0.0 => (s.shading_normal, c),
            _ => (s.geometric_normal, -d.dot(s.geometric_normal)),
        };
        let k = 1.0 - eta * eta * (1.0 - c * c);
        if !(k >= 0.0) {
            return Transmitted::TotalInternalReflection;
        }
        let dir = (d * eta + n * (eta * c - k.sqrt())).normalize_or_zero();
        // The far side is against the geometric normal; a direction that is not would start
        // behind a surface it then crosses back.
        if !(dir.dot(s.geometric_normal) < 0.0) {
            return Transmitted::Nothing;
        }
        let origin = offset_ray_origin_through(s.position, s.geometric_normal, s.position_error);
        Transmitted::Ray(Ray::new(origin, dir))
    }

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

#[cfg(test)]
mod tests;
