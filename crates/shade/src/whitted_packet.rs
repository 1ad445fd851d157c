//! The Whitted integrator's packet path: the 2x2 pixel blocks [`super::render()`] traces, as
//! four-lane ray packets whose every lane gets [`Whitted::trace`]'s colour and tallies, bit for
//! bit (see `whitted.rs` for the scalar integrator, whose shading this reuses).

use super::acc::{LaneCounter, LaneMask, PrimitiveSet, Query, LANES};
use super::geo::{
    lane_vec3s, offset_ray_origin_lanes, vec3_lanes, Hit, Lanes, Ray, RayPacket, Real, Vec3,
};
use super::lights::Light;
use super::primary_aov::{NoSurfaces, PrimarySink};
use super::whitted::{
    count_hit, Kind, Shading, AWAY_FROM_PLANE, NO_OCCLUDER, OCCLUDERS, SHADOW_SHORTEN,
};
use super::{Camera, SurfacePoint, Whitted};
use crate::stats::{LaneTally, Tally, WorkCounter};
use crate::Color;
use accel::SKIP_NONE;

impl<'a> Whitted<'a> {
    /// [`Whitted::shading`] for each lane with a hit, four lanes at a time where they hit
    /// triangles ([`super::World::surface_lanes`], [`offset_ray_origin_lanes`]): the same
    /// frames, bit for bit.
    ///
    /// Generic over the counter of the packet walk that calls it and over its sink of primary
    /// hits, which it does not use, so that each walk (counted or not, recording the surface
    /// AOVs or not) has its own copy with a single caller, which the compiler inlines whole,
    /// lane arrays included, as it would without the other walks.
    #[inline]
    #[allow(clippy::extra_unused_type_parameters)]
    fn shading_lanes<C: WorkCounter, S: PrimarySink>(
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
        let dir = lane_vec3s(d);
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
                prim: hit.prim,
                dir: dir[l],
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

    /// The colours of the pixels of the 2x2 block at `(x, y)`: lane `l` is pixel
    /// `(x + l % 2, y + l / 2)`, traced when `active` has it; each is [`Whitted::pixel`]'s
    /// colour for that pixel, bit for bit, traced as packets (see [`Whitted::trace_packet`]).
    #[inline]
    pub fn pixels_2x2<C: WorkCounter>(
        &self,
        camera: &Camera,
        (x, y): (u32, u32),
        active: LaneMask,
        samples: &[(Real, Real)],
        tally: &mut Tally<C>,
    ) -> [Color; LANES] {
        let mut work = C::Lanes::default();
        self.pixels_2x2_counted(camera, (x, y), active, samples, tally, &mut work)
    }

    /// [`Whitted::pixels_2x2`], adding each lane's work (the packet queries', the rays traced
    /// one by one, the rays cast, over all samples) to `work` when `C` counts. The packet
    /// queries' work goes to `work.packets` alone, not to the tally's counter.
    #[inline]
    pub fn pixels_2x2_counted<C: WorkCounter>(
        &self,
        camera: &Camera,
        (x, y): (u32, u32),
        active: LaneMask,
        samples: &[(Real, Real)],
        tally: &mut Tally<C>,
        work: &mut C::Lanes,
    ) -> [Color; LANES] {
        self.pixels_2x2_with(
            camera,
            (x, y),
            active,
            samples,
            tally,
            work,
            &mut NoSurfaces,
        )
    }

    /// [`Whitted::pixels_2x2_counted`], handing the first sample's primary hits to `first`.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn pixels_2x2_with<C: WorkCounter, S: PrimarySink>(
        &self,
        camera: &Camera,
        (x, y): (u32, u32),
        active: LaneMask,
        samples: &[(Real, Real)],
        tally: &mut Tally<C>,
        work: &mut C::Lanes,
        first: &mut S,
    ) -> [Color; LANES] {
        // An inactive lane repeats pixel (x, y): a valid ray that is never traced.
        let rays_at = |(dx, dy): (Real, Real)| camera.packet_2x2((x, y), active, dx, dy);
        if let [offset] = samples {
            return self.trace_ray_packet_with(&rays_at(*offset), active, tally, work, first);
        }
        let mut sum = [Color::ZERO; LANES];
        for (k, &offset) in samples.iter().enumerate() {
            let packet = rays_at(offset);
            let c = if k == 0 {
                self.trace_ray_packet_with(&packet, active, tally, work, first)
            } else {
                self.trace_ray_packet_counted(&packet, active, tally, work)
            };
            for l in 0..LANES {
                sum[l] += c[l];
            }
        }
        sum.map(|c| c * (1.0 / samples.len() as f32))
    }

    /// [`Whitted::trace`] for the lanes of `active` (the others get black), as a packet: the
    /// primary rays, then per light the shadow rays of the lanes it lights, go through the
    /// accelerator together; mirror and transmitted rays are traced one by one, by the scalar
    /// integrator's own code. Every lane's colour and the
    /// ray and hit tallies are those of [`Whitted::trace`], bit for bit.
    ///
    /// The accelerator's work is not counted here (see [`Whitted::pixels_2x2_counted`] for the
    /// per-lane counts of packets); the counting pass ([`crate::count_work`]) traces ray by ray.
    pub fn trace_packet<C: WorkCounter>(
        &self,
        rays: &[Ray; LANES],
        active: LaneMask,
        tally: &mut Tally<C>,
    ) -> [Color; LANES] {
        self.trace_ray_packet(&RayPacket::new(rays, active), active, tally)
    }

    /// [`Whitted::trace_packet`] for a packet made from lanes (a camera's
    /// [`Camera::packet_2x2`]); `active` must be a subset of its lanes.
    pub fn trace_ray_packet<C: WorkCounter>(
        &self,
        packet: &RayPacket,
        active: LaneMask,
        tally: &mut Tally<C>,
    ) -> [Color; LANES] {
        self.trace_ray_packet_counted(packet, active, tally, &mut C::Lanes::default())
    }

    /// [`Whitted::trace_ray_packet`], adding each lane's work to `work` as
    /// [`Whitted::pixels_2x2_counted`] does.
    pub fn trace_ray_packet_counted<C: WorkCounter>(
        &self,
        packet: &RayPacket,
        active: LaneMask,
        tally: &mut Tally<C>,
        work: &mut C::Lanes,
    ) -> [Color; LANES] {
        self.trace_ray_packet_with(packet, active, tally, work, &mut NoSurfaces)
    }

    /// [`Whitted::trace_ray_packet_counted`], handing the lanes' primary hits to `surfaces`.
    #[inline]
    fn trace_ray_packet_with<C: WorkCounter, S: PrimarySink>(
        &self,
        packet: &RayPacket,
        active: LaneMask,
        tally: &mut Tally<C>,
        work: &mut C::Lanes,
        surfaces: &mut S,
    ) -> [Color; LANES] {
        OCCLUDERS.with(|cell| match cell.try_borrow_mut() {
            Ok(mut occ) => {
                occ.prepare(self.world, self.max_depth);
                self.radiance_packet(packet, active, tally, Some(&mut occ.prims), work, surfaces)
            }
            Err(_) => self.radiance_packet(packet, active, tally, None, work, surfaces),
        })
    }

    fn radiance_packet<C: WorkCounter, S: PrimarySink>(
        &self,
        packet: &RayPacket,
        active: LaneMask,
        tally: &mut Tally<C>,
        mut occluders: Option<&mut Vec<u32>>,
        work: &mut C::Lanes,
        surfaces: &mut S,
    ) -> [Color; LANES] {
        let w = self.world;
        let hits =
            self.accel
                .nearest_packet_counted(w, packet, &[Real::INFINITY; LANES], active, work);
        let mut color = [Color::ZERO; LANES];
        let mut live = [None; LANES];
        for l in 0..LANES {
            if active >> l & 1 == 0 {
                continue;
            }
            work.add_rays(l, 1);
            match count_hit(tally, Kind::Primary, hits[l]) {
                Some(hit) => live[l] = Some(hit),
                None => color[l] = w.background(),
            }
        }
        let (shading, points) = self.shading_lanes::<C, S>(packet, &live);
        if S::RECORDS {
            for l in 0..LANES {
                if let (Some(sh), Some(hit)) = (&shading[l], live[l]) {
                    surfaces.record(l, hit.t, sh);
                }
            }
        }
        // A packet that met nothing (sky) has no light to sample.
        let lights = if points.live == 0 {
            &[][..]
        } else {
            w.lights()
        };
        for (li, light) in lights.iter().enumerate() {
            let samples = if light.is_whitted_point() {
                points.toward(light)
            } else {
                LightLanes::sampled(light, &shading, points.live)
            };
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
                work.add_rays(l, 1);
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
                work.intersection_tests(cached);
                let blocked = w
                    .intersect_packet(slot, &samples.packet, t_max, cached)
                    .mask;
                trace |= cached & !blocked;
                cached &= blocked;
            }
            let mut occluded = cached;
            if trace != 0 {
                let found = self.accel.occluder_packet_counted(
                    w,
                    &samples.packet,
                    &samples.t_max,
                    trace,
                    &skip,
                    work,
                );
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
                    color[l] += samples.shade(light, sh, l);
                }
            }
        }
        for l in 0..LANES {
            if let Some(sh) = &shading[l] {
                let before = C::COUNTS.then(|| (tally.counter.counts(), tally.rays.total()));
                color[l] =
                    self.ambient_and_secondary(sh, color[l], 0, tally, occluders.as_deref_mut());
                if let Some((c0, r0)) = before {
                    let c1 = tally.counter.counts();
                    let single = accel::RayCounts {
                        traversal_steps: c1.traversal_steps - c0.traversal_steps,
                        intersection_tests: c1.intersection_tests - c0.intersection_tests,
                    };
                    work.add_single(l, single);
                    work.add_rays(l, tally.rays.total() - r0);
                }
            }
        }
        color
    }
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
    /// Per lane, the sample's falloff (`lights.rs`'s `LightSample`), when the light is not a
    /// Whitted point light.
    falloff: Option<[f32; LANES]>,
}

impl LightLanes {
    /// The samples of a light other than a Whitted point light, lane by lane with the scalar
    /// integrator's own [`Light::sample`] (so the same samples and shadow rays, bit for bit),
    /// for the lanes of `live` with a shading frame.
    fn sampled(light: &Light, shading: &[Option<Shading>; LANES], live: LaneMask) -> LightLanes {
        let mut lit: LaneMask = 0;
        let mut away: LaneMask = 0;
        let mut l = [Vec3::ZERO; LANES];
        let mut ndl = [0.0; LANES];
        let mut t_max = [0.0; LANES];
        let mut falloff = [0.0; LANES];
        // Lanes without a sample keep a valid ray that is never traced.
        let mut rays = [Ray::new(Vec3::ZERO, Vec3::Z); LANES];
        for (lane, sh) in shading.iter().enumerate() {
            let Some(sh) = sh.as_ref().filter(|_| live >> lane & 1 != 0) else {
                continue;
            };
            let Some(s) = light.sample(sh) else {
                continue;
            };
            lit |= 1 << lane;
            if sh.surface.geometric_normal.dot(s.ray.dir) > AWAY_FROM_PLANE {
                away |= 1 << lane;
            }
            (l[lane], ndl[lane], t_max[lane]) = (s.l, s.ndl, s.t_max);
            falloff[lane] = s.falloff;
            rays[lane] = s.ray;
        }
        LightLanes {
            lit,
            l,
            ndl,
            packet: RayPacket::new(&rays, lit),
            t_max,
            away,
            falloff: Some(falloff),
        }
    }

    /// What `light` adds at lane `lane` (shading frame `sh`) when its shadow ray is
    /// unoccluded: [`Light::shade`] of the lane's sample (Whitted point lights: the peers' term).
    #[inline]
    fn shade(&self, light: &Light, sh: &Shading, lane: usize) -> Color {
        match self.falloff {
            None => sh.lit(light, self.l[lane], self.ndl[lane]),
            Some(f) => light.shade(sh, self.l[lane], self.ndl[lane], f[lane]),
        }
    }
}

impl ShadingLanes {
    /// [`Shading::toward`] for every lane, with the same operations lane by lane (glam's
    /// `normalize_or_zero`, `length`, `recip`, `dot` and `Ray::new` spelled out), so the same
    /// samples and shadow rays; the divisions and square roots, a good part of a shadow
    /// packet's cost, run four at once, and the rays go to the accelerator as lanes.
    #[inline(always)]
    fn toward(&self, light: &Light) -> LightLanes {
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
            falloff: None,
        }
    }
}
