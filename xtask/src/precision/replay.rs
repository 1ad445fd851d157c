//! The renderer's own ray tree of a pixel, in f32 ([`single`]) and f64 ([`double`]): the
//! decisions of `shade::Whitted` replayed through the public API (the camera's ray, the
//! accelerator's nearest and any-hit queries, `World::surface`, `offset_ray_origin`), one
//! source compiled per precision. The colour is computed as the integrator computes it, so
//! the study checks that it equals the rendered pixel bit for bit before trusting the tree.

use super::tree::{Event, LightState};
use sahara::geometry::Vec3 as Color;

/// The replay of one precision: `$shade`, `$acc` and `$geo` are that precision's modules of
/// shade, accel and geometry.
macro_rules! replay {
    ($name:ident, $shade:ident, $acc:ident, $geo:ident) => {
        pub mod $name {
            use super::{Color, Event, LightState};
            use sahara::accel::$acc::{Accel, NoCount, Query};
            use sahara::accel::SKIP_NONE;
            use sahara::geometry::$geo::{offset_ray_origin, Ray, Real, Vec3};
            use sahara::shade::$shade::{Camera, World};

            /// The integrator's shadow-ray shortening and its threshold of a ray moving away
            /// from a tangent plane (`shade`'s `SHADOW_SHORTEN` and `AWAY_FROM_PLANE`).
            const SHADOW_SHORTEN: Real = 1e-5;
            const AWAY_FROM_PLANE: Real = 16.0 * Real::EPSILON;

            /// The colour and ray tree of pixel `(x, y)`, mirror rays to `max_depth`.
            pub fn pixel(
                world: &World,
                accel: &Accel,
                camera: &Camera,
                (x, y): (u32, u32),
                max_depth: u32,
            ) -> (Color, Vec<Event>) {
                let mut tree = Vec::new();
                let c = radiance(world, accel, &camera.ray(x, y), 0, max_depth, &mut tree);
                (c, tree)
            }

            fn radiance(
                w: &World,
                accel: &Accel,
                ray: &Ray,
                depth: u32,
                max_depth: u32,
                tree: &mut Vec<Event>,
            ) -> Color {
                let hit = accel.nearest(w, ray, Real::INFINITY);
                tree.push(Event::Hit {
                    depth: depth as u8,
                    prim: hit.map(|h| h.prim),
                });
                let Some(hit) = hit else {
                    return w.background();
                };
                let s = w.surface(ray, &hit);
                let n = s.shading_normal;
                let convex = w.convex_toward_normal(hit.prim, &s);
                let m = &w.materials()[s.material];
                let origin = offset_ray_origin(s.position, s.geometric_normal, s.position_error);
                let refl = ray.dir - n * (2.0 * ray.dir.dot(n));
                let mut color = Color::ZERO;
                for (li, light) in w.lights().iter().enumerate() {
                    let event = |state| Event::Light {
                        depth: depth as u8,
                        light: li as u8,
                        state,
                    };
                    let l = (light.position - s.position).normalize_or_zero();
                    let ndl = n.dot(l);
                    let to_light = light.position - origin;
                    let dist = to_light.length();
                    if ndl.is_nan() || ndl <= 0.0 || !(dist > 0.0) {
                        tree.push(event(LightState::Back));
                        continue;
                    }
                    let shadow = Ray::new(origin, to_light / dist);
                    let skip = if convex && s.geometric_normal.dot(shadow.dir) > AWAY_FROM_PLANE {
                        hit.prim
                    } else {
                        SKIP_NONE
                    };
                    let t_max = dist * (1.0 - SHADOW_SHORTEN);
                    if accel
                        .occluder_counted(w, &shadow, t_max, skip, &mut NoCount)
                        .is_some()
                    {
                        tree.push(event(LightState::Shadowed));
                        continue;
                    }
                    tree.push(event(LightState::Lit));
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
                if m.ks > 0.0 && depth < max_depth {
                    let dir = refl.normalize_or_zero();
                    if dir != Vec3::ZERO {
                        let r = Ray::new(origin, dir);
                        color += radiance(w, accel, &r, depth + 1, max_depth, tree) * m.ks;
                    }
                }
                color
            }
        }
    };
}

replay!(single, single, single, single);
replay!(double, double, double, double);
