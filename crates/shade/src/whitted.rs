//! The Whitted integrator: hard shadows from point lights, Lambert plus Phong, mirror
//! reflection, following the peers' shading (`embree_whitted.c`, `nff2pov.py`) term for term.

use super::acc::{Accel, Counter, LaneMask, PrimitiveSet, Query, LANES};
use super::geo::{
    lane_vec3s, offset_ray_origin, offset_ray_origin_lanes, vec3_lanes, Hit, Lanes, Ray, RayPacket,
    Real, Vec3,
};
use super::{Camera, PointLight, SurfacePoint, World};
use crate::stats::{ByKind, Tally};
use crate::{Color, Settings};
use accel::SKIP_NONE;
use scene::Material;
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
    /// Shadow rays first test the light's last occluder on this thread (see `Occluders`),
    /// except when the counter counts work: traversal steps and intersection tests measure the
    /// accelerator, and must not depend on which pixels a thread traced before
    /// ([`accel::Counter::COUNTS`]).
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
    fn slot(&self, depth: u32, li: usize) -> usize {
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

    /// [`Whitted::shading`] for each lane with a hit, four lanes at a time where they hit
    /// triangles ([`World::surface_lanes`], [`offset_ray_origin_lanes`]): the same frames, bit
    /// for bit.
    #[inline]
    fn shading_lanes(
        &self,
        packet: &RayPacket,
        hits: &[Option<Hit>; LANES],
    ) -> ([Option<Shading<'a>>; LANES], ShadingLanes) {
        let surfaces = self.world.surface_lanes(packet, hits);
        if surfaces.iter().all(Option::is_none) {
            let zero = [Lanes::ZERO; 3];
            let points = ShadingLanes {
                live: 0,
                position: zero,
                normal: zero,
                geometric_normal: zero,
                origin: zero,
            };
            return ([None; LANES], points);
        }
        // A lane without a hit is zero throughout.
        let lanes = |f: fn(&SurfacePoint) -> Vec3| {
            vec3_lanes(surfaces.map(|s| s.as_ref().map_or(Vec3::ZERO, f)))
        };
        let position = lanes(|s| s.position);
        let ng = lanes(|s| s.geometric_normal);
        let n = lanes(|s| s.shading_normal);
        let error = Lanes::from_array(surfaces.map(|s| s.map_or(0.0, |s| s.position_error)));
        let origin = offset_ray_origin_lanes(position, ng, error);
        // `ray.dir - n * (2.0 * ray.dir.dot(n))`.
        let d = packet.dir;
        let twice = Lanes::splat(2.0) * ((d[0] * n[0] + d[1] * n[1]) + d[2] * n[2]);
        let refl = lane_vec3s([0, 1, 2].map(|a| d[a] - n[a] * twice));
        let shading = std::array::from_fn(|l| {
            let (s, hit) = (surfaces[l]?, hits[l]?);
            Some(Shading {
                convex_prim: if self.world.convex_toward_normal(hit.prim, &s) {
                    hit.prim
                } else {
                    SKIP_NONE
                },
                material: &self.world.materials()[s.material],
                origin: origin[l],
                refl: refl[l],
                surface: s,
            })
        });
        // The light sampling's lanes are these.
        let points = ShadingLanes {
            live: (0..LANES).fold(0, |m, l| m | (surfaces[l].is_some() as LaneMask) << l),
            position,
            normal: n,
            geometric_normal: ng,
            origin: vec3_lanes(origin),
        };
        (shading, points)
    }

    /// `color` (the lights' sum) plus the ambient term and, for a mirror below `max_depth`,
    /// the reflected radiance.
    #[inline]
    fn ambient_and_mirror<C: Counter>(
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

    /// The colours of the pixels of the 2x2 block at `(x, y)`: lane `l` is pixel
    /// `(x + l % 2, y + l / 2)`, traced when `active` has it; each is [`Whitted::pixel`]'s
    /// colour for that pixel, bit for bit, traced as packets (see [`Whitted::trace_packet`]).
    #[inline]
    pub fn pixels_2x2<C: Counter>(
        &self,
        camera: &Camera,
        (x, y): (u32, u32),
        active: LaneMask,
        samples: &[(Real, Real)],
        tally: &mut Tally<C>,
    ) -> [Color; LANES] {
        // An inactive lane repeats pixel (x, y): a valid ray that is never traced.
        let rays_at = |(dx, dy): (Real, Real)| camera.packet_2x2((x, y), active, dx, dy);
        if let [offset] = samples {
            return self.trace_ray_packet(&rays_at(*offset), active, tally);
        }
        let mut sum = [Color::ZERO; LANES];
        for &offset in samples {
            let c = self.trace_ray_packet(&rays_at(offset), active, tally);
            for l in 0..LANES {
                sum[l] += c[l];
            }
        }
        sum.map(|c| c * (1.0 / samples.len() as f32))
    }

    /// [`Whitted::trace`] for the lanes of `active` (the others get black), as a packet: the
    /// primary rays, then per light the shadow rays of the lanes it lights, go through the
    /// accelerator together; mirror rays are traced one by one. Every lane's colour and the
    /// ray and hit tallies are those of [`Whitted::trace`], bit for bit.
    ///
    /// The accelerator's work is not counted (a packet's traversal steps are not a ray's), so
    /// renders that count work trace ray by ray.
    pub fn trace_packet<C: Counter>(
        &self,
        rays: &[Ray; LANES],
        active: LaneMask,
        tally: &mut Tally<C>,
    ) -> [Color; LANES] {
        self.trace_ray_packet(&RayPacket::new(rays, active), active, tally)
    }

    /// [`Whitted::trace_packet`] for a packet made from lanes (a camera's
    /// [`Camera::packet_2x2`]); `active` must be a subset of its lanes.
    pub fn trace_ray_packet<C: Counter>(
        &self,
        packet: &RayPacket,
        active: LaneMask,
        tally: &mut Tally<C>,
    ) -> [Color; LANES] {
        OCCLUDERS.with(|cell| match cell.try_borrow_mut() {
            Ok(mut occ) => {
                occ.prepare(self.world, self.max_depth);
                self.radiance_packet(packet, active, tally, Some(&mut occ.prims))
            }
            Err(_) => self.radiance_packet(packet, active, tally, None),
        })
    }

    fn radiance_packet<C: Counter>(
        &self,
        packet: &RayPacket,
        active: LaneMask,
        tally: &mut Tally<C>,
        mut occluders: Option<&mut Vec<u32>>,
    ) -> [Color; LANES] {
        let w = self.world;
        let hits = self
            .accel
            .nearest_packet(w, packet, &[Real::INFINITY; LANES], active);
        let mut color = [Color::ZERO; LANES];
        let mut live = [None; LANES];
        for l in 0..LANES {
            if active >> l & 1 == 0 {
                continue;
            }
            match count_hit(tally, 0, hits[l]) {
                Some(hit) => live[l] = Some(hit),
                None => color[l] = w.background(),
            }
        }
        let (shading, points) = self.shading_lanes(packet, &live);
        // A packet that met nothing (sky) has no light to sample.
        let lights = if points.live == 0 {
            &[][..]
        } else {
            w.lights()
        };
        for (li, light) in lights.iter().enumerate() {
            let samples = points.toward(light);
            if samples.lit == 0 {
                continue;
            }
            let mut trace: LaneMask = 0;
            let mut cached: LaneMask = 0;
            let mut skip = [SKIP_NONE; LANES];
            let slot = occluders
                .as_deref()
                .map_or(NO_OCCLUDER, |c| c[self.slot(0, li)]);
            for (l, sh) in shading.iter().enumerate() {
                let Some(sh) = sh.as_ref().filter(|_| samples.lit >> l & 1 != 0) else {
                    continue;
                };
                tally.rays.shadow += 1;
                if samples.away >> l & 1 != 0 {
                    skip[l] = sh.convex_prim;
                }
                if slot != NO_OCCLUDER && slot != skip[l] {
                    cached |= 1 << l;
                } else {
                    trace |= 1 << l;
                }
            }
            if cached != 0 {
                // The last occluder, tested against those lanes at once (the packet test gives
                // each lane the single-ray test's answer).
                let t_max = Lanes::from_array(samples.t_max);
                let blocked = w
                    .intersect_packet(slot, &samples.packet, t_max, cached)
                    .mask;
                trace |= cached & !blocked;
                cached &= blocked;
            }
            let mut occluded = cached;
            if trace != 0 {
                let found =
                    self.accel
                        .occluder_packet(w, &samples.packet, &samples.t_max, trace, &skip);
                for (l, f) in found.iter().enumerate() {
                    if let Some(p) = f {
                        occluded |= 1 << l;
                        if let Some(c) = occluders.as_deref_mut() {
                            c[self.slot(0, li)] = *p;
                        }
                    }
                }
                if occluded == cached {
                    // Every traced lane was unoccluded: the next packet starts without a guess.
                    if let Some(c) = occluders.as_deref_mut() {
                        c[self.slot(0, li)] = NO_OCCLUDER;
                    }
                }
            }
            for (l, sh) in shading.iter().enumerate() {
                let Some(sh) = sh.as_ref().filter(|_| samples.lit >> l & 1 != 0) else {
                    continue;
                };
                if occluded >> l & 1 != 0 {
                    tally.hits.shadow += 1;
                } else {
                    color[l] += sh.lit(light, samples.l[l], samples.ndl[l]);
                }
            }
        }
        for l in 0..LANES {
            if let Some(sh) = &shading[l] {
                color[l] =
                    self.ambient_and_mirror(sh, color[l], 0, tally, occluders.as_deref_mut());
            }
        }
        color
    }
}

/// Counts a ray at `depth` (0: primary) and its hit.
#[inline]
fn count_hit<C: Counter>(tally: &mut Tally<C>, depth: u32, hit: Option<Hit>) -> Option<Hit> {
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
struct Shading<'a> {
    surface: SurfacePoint,
    /// The primitive hit when it is convex toward the geometric normal (a triangle; a sphere
    /// seen from outside), else `SKIP_NONE`.
    convex_prim: u32,
    material: &'a Material,
    /// Where shadow and mirror rays start: the hit point moved off the surface.
    origin: Vec3,
    /// The view direction reflected about the shading normal (not normalised).
    refl: Vec3,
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

/// The shading points of a packet's lanes, four lanes per coordinate, for the light samples
/// of all lanes at once.
struct ShadingLanes {
    /// Lanes with a hit.
    live: LaneMask,
    position: [Lanes; 3],
    normal: [Lanes; 3],
    geometric_normal: [Lanes; 3],
    origin: [Lanes; 3],
}

/// A light as seen from the shading points of a packet ([`ShadingLanes::toward`]).
struct LightLanes {
    /// Lanes the light reaches (`n·l > 0`): the lanes of `packet`.
    lit: LaneMask,
    /// Per lane, the direction `l` to the light and the cosine `n·l`.
    l: [Vec3; LANES],
    ndl: [Real; LANES],
    /// The shadow rays, made straight from lanes, and where they end.
    packet: RayPacket,
    t_max: [Real; LANES],
    /// Lanes whose shadow ray moves away from the tangent plane ([`Shading::cannot_occlude`]'s
    /// test).
    away: LaneMask,
}

impl ShadingLanes {
    /// [`Shading::toward`] for every lane, with the same operations lane by lane (glam's
    /// `normalize_or_zero`, `length`, `recip`, `dot` and `Ray::new` spelled out), so the same
    /// samples and shadow rays; the divisions and square roots, a good part of a shadow
    /// packet's cost, run four at once, and the rays go to the accelerator as lanes.
    #[inline]
    fn toward(&self, light: &PointLight) -> LightLanes {
        let zero = Lanes::splat(0.0);
        let lp = light.position.to_array();
        let from_light = |p: &[Lanes; 3]| [0, 1, 2].map(|a| Lanes::splat(lp[a]) - p[a]);
        let dot = |x: &[Lanes; 3], y: &[Lanes; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
        // `normalize_or_zero`: `v * (1 / |v|)` when that factor is finite and positive.
        let v = from_light(&self.position);
        let rcp = Lanes::splat(1.0) / dot(&v, &v).sqrt();
        let unit = rcp.abs().lt(Lanes::splat(Real::INFINITY)) & zero.lt(rcp);
        let l = v.map(|c| Lanes::select(unit, c * rcp, zero));
        let ndl = dot(&self.normal, &l);
        let to_light = from_light(&self.origin);
        let dist = dot(&to_light, &to_light).sqrt();
        let lit = self.live & zero.lt(ndl) & zero.lt(dist);
        let dir = to_light.map(|c| c / dist);
        let inv_dir = dir.map(|c| Lanes::splat(1.0) / c);
        let away = lit & Lanes::splat(AWAY_FROM_PLANE).lt(dot(&self.geometric_normal, &dir));
        LightLanes {
            lit,
            l: lane_vec3s(l),
            ndl: ndl.to_array(),
            packet: RayPacket::from_lanes(self.origin, dir, inv_dir, lit),
            t_max: (dist * Lanes::splat(1.0 - SHADOW_SHORTEN)).to_array(),
            away,
        }
    }
}

/// A shadow ray whose direction `d` has `n_g·d` above this moves away from the tangent plane
/// ([`Shading::cannot_occlude`]).
const AWAY_FROM_PLANE: Real = 16.0 * Real::EPSILON;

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
    fn lit(&self, light: &PointLight, l: Vec3, ndl: Real) -> Color {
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
