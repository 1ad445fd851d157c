//! The oracle: the Whitted ray tree of a pixel traced in double-double ([`super::dd`]), with
//! the integrator's model (`shade::Whitted`: pinhole camera through the pixel centre, nearest
//! hit, one shadow ray per light in front of the surface, shortened by the integrator's
//! fraction, mirror rays to the same depth, the same f32 colour arithmetic) but no ray
//! offsets: secondary rays start on the exact hit point and skip the surface they leave.
//!
//! Every decision comes with its margin, a length: how far a sphere (or a triangle's edge)
//! would have to move for the decision to flip. A missed sphere's margin is the distance from
//! the ray (or the shadow segment) to its surface, a hit sphere's how deep the ray passes
//! inside it, the nearest hit's also the gap to the next hit along the ray; a light's side is
//! decided by its distance from the tangent plane. Margins are capped at the candidate
//! search's margin ([`Oracle::margin`], 1e-4 of the scene's extent).
//!
//! Each decision also carries a tolerance: a first-order bound on how far rounding the scene
//! to f32 moves the ray and the surfaces there, the unit roundoff times each coordinate's
//! magnitude carried along the ray tree: a ray's position error grows by its direction error
//! over the distance travelled, divided by the cosine at the surface it meets, plus that
//! surface's own rounding; a sphere turns a position error `e` into a normal error `e / r`
//! and the mirror ray's direction error grows by twice that. A decision whose margin is below
//! its tolerance is decided by less than the scene's own rounding.
//!
//! The scene is the one given (the NFF's decimals as f64, which stand in for the exact scene:
//! their rounding is 2^-53 relative, far below any decision that matters here), or that scene
//! rounded through f32 (`round_to_f32`), the scene an f32 render actually holds.

use super::bvh::{Bounds, Bvh};
use super::dd::{dd, div, Dd, D3};
use super::tree::{Event, LightState};
use anyhow::{bail, Result};
use glam::{DVec3, Vec3 as Color};
use sahara::scene::{Material, Scene};

/// The integrator's shadow-ray shortening (`shade`'s `SHADOW_SHORTEN`).
const SHADOW_SHORTEN: f64 = 1e-5;

/// A decision and its margin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decision {
    pub event: Event,
    pub margin: f64,
    /// The first-order bound of the scene's f32 rounding at this decision (see above).
    pub tolerance: f64,
}

/// A pixel's colour and ray tree as the oracle sees them.
#[derive(Clone, Debug, Default)]
pub struct Traced {
    pub color: Color,
    pub tree: Vec<Decision>,
}

#[derive(Clone, Copy)]
enum Prim {
    Triangle([DVec3; 3]),
    Sphere(DVec3, f64),
}

/// The scene in double-double with its candidate search.
pub struct Oracle {
    prims: Vec<Prim>,
    material_of: Vec<u32>,
    materials: Vec<Material>,
    lights: Vec<(DVec3, Color)>,
    background: Color,
    bvh: Bvh,
    /// The candidate search's margin: primitives farther than this from a ray are not tested.
    pub margin: f64,
    camera: DdCamera,
    max_depth: u32,
    /// Per primitive, how far rounding to f32 moves it: `u sqrt 3` times its largest
    /// coordinate magnitude (a sphere's centre plus radius).
    rounding: Vec<f64>,
    /// The largest of `rounding`, for occluders.
    max_rounding: f64,
    /// The camera's position and direction errors from rounding its points.
    camera_errors: (f64, f64),
}

/// f32's unit roundoff.
const U32: f64 = f32::EPSILON as f64 * 0.5;

struct DdCamera {
    origin: D3,
    fwd: D3,
    right: D3,
    up: D3,
    half_w: Dd,
    half_h: Dd,
    width: u32,
    height: u32,
}

/// `v` rounded through f32 when `round` is set.
fn r64(v: f64, round: bool) -> f64 {
    if round {
        v as f32 as f64
    } else {
        v
    }
}

fn r3(v: DVec3, round: bool) -> DVec3 {
    DVec3::new(r64(v.x, round), r64(v.y, round), r64(v.z, round))
}

impl Oracle {
    /// The oracle of `scene` (rounded through f32 first when `round_to_f32`), for a
    /// `width x height` image of its camera and mirror rays to `max_depth` bounces.
    pub fn new(
        scene: &Scene,
        round_to_f32: bool,
        width: u32,
        height: u32,
        max_depth: u32,
    ) -> Result<Oracle> {
        let Some(cam) = &scene.camera else {
            bail!("the oracle needs a scene with a camera");
        };
        let mut prims = Vec::new();
        let mut material_of = Vec::new();
        for m in &scene.meshes {
            if m.normals.is_some() {
                bail!("the oracle shades flat triangles only (a mesh has vertex normals)");
            }
            for t in &m.triangles {
                let v = t.map(|i| r3(m.positions[i as usize], round_to_f32));
                prims.push(Prim::Triangle(v));
                material_of.push(m.material);
            }
        }
        for s in &scene.spheres {
            prims.push(Prim::Sphere(
                r3(s.center, round_to_f32),
                r64(s.radius, round_to_f32),
            ));
            material_of.push(s.material);
        }
        let boxes: Vec<Bounds> = prims
            .iter()
            .map(|p| match *p {
                Prim::Triangle(v) => Bounds {
                    min: v[0].min(v[1]).min(v[2]),
                    max: v[0].max(v[1]).max(v[2]),
                },
                Prim::Sphere(c, r) => Bounds {
                    min: c - DVec3::splat(r.abs()),
                    max: c + DVec3::splat(r.abs()),
                },
            })
            .collect();
        let extent = boxes.iter().fold(0.0f64, |m, b| {
            m.max(b.min.abs().max_element())
                .max(b.max.abs().max_element())
        });
        let margin = 1e-4 * extent.max(1e-300);
        let rounding: Vec<f64> = prims
            .iter()
            .map(|p| {
                let m = match *p {
                    Prim::Triangle(v) => v[0].abs().max(v[1].abs()).max(v[2].abs()).max_element(),
                    Prim::Sphere(c, r) => c.abs().max_element() + r.abs(),
                };
                U32 * 3f64.sqrt() * m
            })
            .collect();
        let max_rounding = rounding.iter().copied().fold(0.0, f64::max);
        let camera_errors = {
            let (f, a) = (cam.from.abs().max_element(), cam.at.abs().max_element());
            let e = U32 * 3f64.sqrt();
            (
                e * f,
                e * (f + a) / (cam.at - cam.from).length().max(1e-300),
            )
        };
        let mut materials = scene.materials.clone();
        if materials.is_empty() {
            materials.push(Material::default());
        }
        let lights = scene
            .lights
            .iter()
            .map(|l| {
                (
                    r3(l.position, round_to_f32),
                    sahara::shade::light_intensity(l.color, scene.lights.len()),
                )
            })
            .collect();
        let (from, at, up) = (
            D3::of(r3(cam.from, round_to_f32)),
            D3::of(r3(cam.at, round_to_f32)),
            D3::of(r3(cam.up, round_to_f32)),
        );
        let fwd = (at - from).normalize();
        let right = fwd.cross(up).normalize();
        let up = right.cross(fwd);
        let fov = r64(cam.fov_y_deg, round_to_f32);
        // sin / cos: `twofloat`'s `tan` divides with f64's accuracy only.
        let half = div(dd(fov) * twofloat::consts::PI, dd(360.0));
        let th = div(half.sin(), half.cos());
        let camera = DdCamera {
            origin: from,
            fwd,
            right,
            up,
            half_w: div(th * dd(f64::from(width)), dd(f64::from(height))),
            half_h: th,
            width,
            height,
        };
        Ok(Oracle {
            bvh: Bvh::new(&boxes, margin),
            prims,
            material_of,
            materials,
            lights,
            background: scene.background,
            margin,
            camera,
            max_depth,
            rounding,
            max_rounding,
            camera_errors,
        })
    }

    /// The colour and ray tree of pixel `(x, y)` (row 0 at the top), through its centre.
    pub fn pixel(&self, x: u32, y: u32) -> Traced {
        let c = &self.camera;
        let u = (div(dd(2.0 * (f64::from(x) + 0.5)), dd(f64::from(c.width))) - dd(1.0)) * c.half_w;
        let v = (dd(1.0) - div(dd(2.0 * (f64::from(y) + 0.5)), dd(f64::from(c.height)))) * c.half_h;
        let d = (c.fwd + c.right * u + c.up * v).normalize();
        let mut out = Traced::default();
        let (ep, ed) = self.camera_errors;
        out.color = self.radiance(c.origin, d, None, 0, (ep, ed), &mut out.tree);
        out
    }

    /// The radiance along `o + t d` leaving `from`; `(ep, ed)` are the ray's position and
    /// direction errors (first order) from the scene's rounding.
    fn radiance(
        &self,
        o: D3,
        d: D3,
        from: Option<u32>,
        depth: u32,
        (ep, ed): (f64, f64),
        tree: &mut Vec<Decision>,
    ) -> Color {
        let (hit, margin, (along, decider)) = self.nearest(o, d, from);
        tree.push(Decision {
            event: Event::Hit {
                depth: depth as u8,
                prim: hit.map(|h| h.0),
            },
            margin,
            tolerance: ep + along * ed + decider.map_or(0.0, |i| self.rounding[i as usize]),
        });
        let Some((prim, t)) = hit else {
            return self.background;
        };
        let p = o + d * t;
        let (p, mut n) = match self.prims[prim as usize] {
            Prim::Sphere(c, r) => {
                let c = D3::of(c);
                let n = (p - c).normalize();
                (c + n * dd(r), n)
            }
            Prim::Triangle(v) => {
                let [a, b, c] = v.map(D3::of);
                (p, (b - a).cross(c - a).normalize())
            }
        };
        if n.dot(d) > 0.0 {
            n = -n;
        }
        // The hit point's and the normal's errors.
        let cos = n.dot(d).hi().abs().max(1e-9);
        let eh = (ep + t.hi() * ed) / cos + self.rounding[prim as usize];
        let en = match self.prims[prim as usize] {
            Prim::Sphere(_, r) => eh / r.abs(),
            Prim::Triangle(_) => 0.0,
        };
        let m = &self.materials[self.material_of[prim as usize] as usize];
        let refl = (d - n * (dd(2.0) * d.dot(n))).normalize();
        let mut color = Color::ZERO;
        for (li, &(lp, intensity)) in self.lights.iter().enumerate() {
            let to = D3::of(lp) - p;
            let dist = to.length();
            let l = to * div(dd(1.0), dist);
            let ndl = n.dot(l);
            let side_margin = (ndl * dist).hi().abs();
            let side_tolerance = en * dist.hi() + eh + self.max_rounding;
            let event = |state| Event::Light {
                depth: depth as u8,
                light: li as u8,
                state,
            };
            if !(ndl > 0.0) {
                tree.push(Decision {
                    event: event(LightState::Back),
                    margin: side_margin.min(self.margin),
                    tolerance: side_tolerance,
                });
                continue;
            }
            let (blocked, margin) = self.shadow(p, l, dist * dd(1.0 - SHADOW_SHORTEN), prim);
            let state = if blocked {
                LightState::Shadowed
            } else {
                LightState::Lit
            };
            tree.push(Decision {
                event: event(state),
                margin: margin.min(side_margin).min(self.margin),
                tolerance: (2.0 * eh + self.max_rounding).max(side_tolerance),
            });
            if blocked {
                continue;
            }
            let ndl = ndl.hi();
            let diffuse = m.color * (m.kd * ndl as f32);
            let mut spec = 0.0;
            if m.ks > 0.0 {
                let rl = refl.dot(l).hi();
                if rl > 0.0 {
                    spec = m.ks * (rl as f32).powf(m.shine);
                }
            }
            color += intensity * (diffuse + Color::splat(spec));
        }
        if m.ks > 0.0 && depth < self.max_depth {
            let errors = (eh, ed + 2.0 * en);
            color += self.radiance(p, refl, Some(prim), depth + 1, errors, tree) * m.ks;
        }
        color
    }

    /// The nearest hit `(prim, t)` of the ray `o + t d` (`d` a unit vector) leaving primitive
    /// `from` (none for a primary ray), the decision's margin, and where along the ray and
    /// at which primitive that margin is taken.
    #[allow(clippy::type_complexity)]
    fn nearest(
        &self,
        o: D3,
        d: D3,
        from: Option<u32>,
    ) -> (Option<(u32, Dd)>, f64, (f64, Option<u32>)) {
        // Every candidate's answer: (prim, entry t if hit ahead, margin of a miss or depth of
        // a hit, where along the ray).
        let mut seen: Vec<(u32, Option<Dd>, f64, f64)> = Vec::new();
        self.bvh.candidates(o.hi(), d.hi(), f64::INFINITY, |i| {
            if let Some(a) = self.ray_answer(i, o, d, from) {
                seen.push(a);
            }
        });
        let best = seen
            .iter()
            .filter_map(|&(i, t, _, _)| t.map(|t| (i, t)))
            .min_by(|a, b| a.1.partial_cmp(&b.1).unwrap().then(a.0.cmp(&b.0)));
        let mut margin = self.margin;
        let mut at = (best.map_or(0.0, |b| b.1.hi()), None);
        for &(i, t, m, along) in &seen {
            let here = match (best, t) {
                // The nearest: how deep the ray passes inside it.
                (Some((b, _)), Some(_)) if b == i => m,
                // Another hit: how far behind the nearest.
                (Some((_, tb)), Some(t)) => (t - tb).hi(),
                // A miss: how far the ray passes from it.
                (_, None) => m,
                (None, Some(_)) => unreachable!("a hit without a nearest hit"),
            };
            if here < margin {
                margin = here;
                at = (along, Some(i));
            }
        }
        (best, margin, at)
    }

    /// Candidate `i` against the ray `o + t d` leaving `from`: `(i, entry t when hit at t > 0,
    /// margin, the t where the margin is taken)`, or `None` for a primitive the ray cannot decide on (the one it leaves, a
    /// triangle in whose plane it starts or that it runs parallel to, a sphere behind it).
    #[allow(clippy::type_complexity)]
    fn ray_answer(
        &self,
        i: u32,
        o: D3,
        d: D3,
        from: Option<u32>,
    ) -> Option<(u32, Option<Dd>, f64, f64)> {
        match self.prims[i as usize] {
            Prim::Sphere(c, r) => {
                let f = o - D3::of(c);
                let b = -f.dot(d);
                let r = dd(r);
                let c0 = f.dot(f) - r * r;
                if Some(i) == from {
                    // On its surface: the far root 2b when the ray goes in.
                    return (b > 0.0).then_some((i, Some(dd(2.0) * b), f64::INFINITY, 0.0));
                }
                if c0 > 0.0 && b <= 0.0 {
                    // Outside, moving away: the margin is the distance from the origin.
                    return Some((i, None, (f.length() - r).hi(), 0.0));
                }
                let l = f + d * b;
                let dist = l.length();
                if dist > r {
                    return Some((i, None, (dist - r).hi(), b.hi()));
                }
                let h = (r * r - l.dot(l)).sqrt();
                let t = if c0 > 0.0 { div(c0, b + h) } else { b + h };
                Some((i, (t > 0.0).then_some(t), (r - dist).hi(), t.hi().max(0.0)))
            }
            Prim::Triangle(v) => {
                if Some(i) == from {
                    return None;
                }
                let [a, b, c] = v.map(D3::of);
                let n = (b - a).cross(c - a);
                let nn = n.length();
                let h0 = n.dot(a - o);
                let den = n.dot(d);
                if den == 0.0 || nn == 0.0 || div(h0, nn).hi().abs() < 1e-25 {
                    return None;
                }
                let t = div(h0, den);
                if !(t > 0.0) {
                    return None;
                }
                let p = o + d * t;
                let inside = edge_distance(&[a, b, c], n, nn, p);
                Some((i, (inside >= 0.0).then_some(t), inside.abs(), t.hi()))
            }
        }
    }

    /// Whether the shadow segment `p + t l`, `0 < t <= t_max`, leaving primitive `from` is
    /// blocked, and the margin: the deepest blocker's depth, else the nearest miss.
    fn shadow(&self, p: D3, l: D3, t_max: Dd, from: u32) -> (bool, f64) {
        let (mut deepest, mut nearest_miss) = (f64::NEG_INFINITY, f64::INFINITY);
        self.bvh
            .candidates(p.hi(), l.hi(), t_max.hi() * (1.0 + 1e-12), |i| {
                let m = match self.prims[i as usize] {
                    Prim::Sphere(c, r) => {
                        let (c, r) = (D3::of(c), dd(r));
                        if i == from {
                            // Leaves its surface: blocked by it only when it goes in (b > 0), at
                            // the far root 2b.
                            let b = (c - p).dot(l);
                            if b > 0.0 && dd(2.0) * b <= t_max {
                                b.hi()
                            } else {
                                return;
                            }
                        } else {
                            // The segment's closest point to the centre.
                            let f = p - c;
                            let b = -f.dot(l);
                            let tc = if b < 0.0 {
                                dd(0.0)
                            } else if b > t_max {
                                t_max
                            } else {
                                b
                            };
                            (r - (f + l * tc).length()).hi()
                        }
                    }
                    Prim::Triangle(v) => {
                        if i == from {
                            return;
                        }
                        let [a, b, c] = v.map(D3::of);
                        let n = (b - a).cross(c - a);
                        let nn = n.length();
                        if nn == 0.0 {
                            return;
                        }
                        let h0 = div(n.dot(p - a), nn).hi();
                        let h1 = div(n.dot(p + l * t_max - a), nn).hi();
                        if h0.abs() < 1e-25 {
                            // Starts in its plane (a coplanar neighbour of the surface left).
                            return;
                        }
                        if h0.signum() == h1.signum() {
                            -h0.abs().min(h1.abs())
                        } else {
                            let t = div(dd(h0.abs()), div(n.dot(l), nn).abs());
                            let inside = edge_distance(&[a, b, c], n, nn, p + l * t);
                            inside.min(h0.abs()).min(h1.abs()) * inside.signum()
                        }
                    }
                };
                if m > 0.0 {
                    deepest = deepest.max(m);
                } else {
                    nearest_miss = nearest_miss.min(-m);
                }
            });
        if deepest > 0.0 {
            (true, deepest)
        } else {
            (false, nearest_miss)
        }
    }
}

/// The signed distance of `p` (in the triangle's plane) from the nearest edge of `v`: positive
/// inside. `n` is the unnormalised normal, `nn` its length.
fn edge_distance(v: &[D3; 3], n: D3, nn: Dd, p: D3) -> f64 {
    (0..3)
        .map(|k| {
            let (a, b) = (v[k], v[(k + 1) % 3]);
            let e = b - a;
            div(e.cross(p - a).dot(n), nn * e.length()).hi()
        })
        .fold(f64::INFINITY, f64::min)
}
