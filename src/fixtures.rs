//! Deterministic random primitive soups shared by the benches, the tests and `cargo xtask`.
//!
//! A tiny generator (xorshift64*) keeps them free of extra dependencies and identical on every
//! machine, so that figures measured on them can be compared run to run.

use geometry::{Ray, Sphere, Triangle, Vec3};

/// xorshift64* (Vigna 2016): fast, deterministic, good enough for scattering primitives.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.max(1))
    }

    /// Uniform in `[0, 1)` with 24 random bits.
    pub fn next_f32(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32) / (1u64 << 24) as f32
    }

    /// Uniform in the unit cube.
    pub fn unit_vec(&mut self) -> Vec3 {
        Vec3::new(self.next_f32(), self.next_f32(), self.next_f32())
    }
}

/// `n` small triangles scattered through the unit cube, edges about `2.5 / n^(1/3)` long, so
/// that the density of the soup does not depend on `n`.
pub fn random_triangles(n: usize, seed: u64) -> Vec<Triangle> {
    let mut rng = Rng::new(seed);
    let size = 2.5 / (n.max(1) as f32).cbrt();
    (0..n)
        .map(|_| {
            let p = rng.unit_vec();
            let a = p + (rng.unit_vec() - 0.5) * size;
            let b = p + (rng.unit_vec() - 0.5) * size;
            Triangle::new(p, a, b)
        })
        .collect()
}

/// `n` spheres scattered through the unit cube, radii about `0.6 / n^(1/3)`.
pub fn random_spheres(n: usize, seed: u64) -> Vec<Sphere> {
    let mut rng = Rng::new(seed);
    let r = 0.6 / (n.max(1) as f32).cbrt();
    (0..n)
        .map(|_| Sphere::new(rng.unit_vec(), r * (0.5 + rng.next_f32())))
        .collect()
}

/// `n` rays from a point in front of the unit cube toward random points inside it.
pub fn random_rays(n: usize, seed: u64) -> Vec<Ray> {
    let mut rng = Rng::new(seed);
    let eye = Vec3::new(0.5, 0.5, -2.0);
    (0..n)
        .map(|_| Ray::new(eye, rng.unit_vec() - eye))
        .collect()
}

/// Small scenes at the numerical extremes (issue 6), each with what every pixel must show
/// known by construction, in f64 analytic geometry: shared by `tests/extreme_cases.rs` and the
/// extremes report of `cargo xtask tradeoff`.
///
/// Every case has one white point light, a matte material (`kd` 1, `ks` 0) and no ambient term,
/// so a pixel that sees a lit surface is positive and a shadowed one exactly black.
pub mod extreme {
    use geometry::Vec3;
    pub use glam::DVec3;
    use scene::{Light, Material, Mesh, Scene, SphereDesc};
    use shade::Camera;

    /// The background: no shaded pixel of these scenes can take this colour.
    pub const BACKGROUND: Vec3 = Vec3::new(0.25, 0.5, 1.0);

    /// What a pixel must show.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Expect {
        /// Its ray hits a surface that faces the light (cosine above the case's margin) with no
        /// occluder between it and the light, by construction: it must get direct light.
        Lit,
        /// Its ray hits a surface (lit or not): it must not be background.
        Hit,
        /// Its ray misses everything: it must be background.
        Background,
        /// Too close to an edge, silhouette or terminator to say.
        Unknown,
    }

    /// A scene, its camera and the expectation of every pixel (row by row).
    #[derive(Clone, Debug)]
    pub struct Case {
        pub name: &'static str,
        pub scene: Scene,
        pub camera: Camera,
        pub expect: Vec<Expect>,
    }

    /// How a rendered image of a [`Case`] breaks its expectations.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub struct Check {
        /// [`Expect::Lit`] pixels that got no direct light (exactly black): self-shadowing.
        pub acne: usize,
        /// [`Expect::Lit`] or [`Expect::Hit`] pixels that show the background: leaks, holes.
        pub leaks: usize,
        /// [`Expect::Background`] pixels that show a surface.
        pub spills: usize,
        /// Pixels not finite.
        pub non_finite: usize,
        /// How many pixels were expected lit, hit (lit included) and background.
        pub lit: usize,
        pub hit: usize,
        pub background: usize,
    }

    impl Case {
        /// [`Case::camera`] in double precision: the same view (the scene's camera), with the
        /// f64 camera's rays.
        pub fn camera64(&self) -> shade::double::Camera {
            let view = self
                .scene
                .camera
                .as_ref()
                .expect("every case has its camera");
            shade::double::Camera::from_scene(view, self.camera.width(), self.camera.height())
                .expect("the f32 camera of the same view exists")
        }

        /// Checks `pixels` (the film of [`Case::camera`]) against the expectations.
        pub fn check(&self, pixels: &[Vec3]) -> Check {
            self.check_lit(pixels, |p| p != Vec3::ZERO)
        }

        /// [`Case::check`] with `lit(pixel)` deciding whether a pixel got direct light (for
        /// shadow tests outside the renderer).
        pub fn check_lit(&self, pixels: &[Vec3], lit: impl Fn(Vec3) -> bool) -> Check {
            assert_eq!(pixels.len(), self.expect.len(), "{}: film size", self.name);
            let mut c = Check::default();
            for (&p, &e) in pixels.iter().zip(&self.expect) {
                c.non_finite += usize::from(!p.is_finite());
                let bg = p == BACKGROUND;
                match e {
                    Expect::Lit => {
                        c.lit += 1;
                        c.hit += 1;
                        c.leaks += usize::from(bg);
                        c.acne += usize::from(!bg && !lit(p));
                    }
                    Expect::Hit => {
                        c.hit += 1;
                        c.leaks += usize::from(bg);
                    }
                    Expect::Background => {
                        c.background += 1;
                        c.spills += usize::from(!bg);
                    }
                    Expect::Unknown => {}
                }
            }
            c
        }
    }

    fn dv(v: Vec3) -> DVec3 {
        DVec3::from(v)
    }

    /// The look-at camera of a case (y up, square image of edge `size`), and the same view as
    /// the scene's camera, from which [`Case::camera64`] builds the f64 camera: both precisions
    /// see the scene from the same (f32-exact) place.
    fn look_at(from: Vec3, at: Vec3, fov_y_deg: f32, size: u32) -> (Camera, scene::Camera) {
        let view = scene::Camera {
            from: dv(from),
            at: dv(at),
            up: DVec3::Y,
            fov_y_deg: f64::from(fov_y_deg),
            hither: 0.0,
        };
        let camera = Camera::from_scene(&view, size, size).unwrap();
        (camera, view)
    }

    fn scene(
        meshes: Vec<Mesh>,
        spheres: Vec<SphereDesc>,
        light: Vec3,
        view: scene::Camera,
    ) -> Scene {
        Scene {
            camera: Some(view),
            background: BACKGROUND,
            lights: vec![Light {
                position: dv(light),
                color: None,
            }],
            materials: vec![Material::default()],
            meshes,
            spheres,
            ..Scene::default()
        }
    }

    /// Expectations pixel by pixel from `f(ray origin, unit ray direction)` in f64.
    fn expect(camera: &Camera, f: impl Fn(DVec3, DVec3) -> Expect) -> Vec<Expect> {
        let mut out = Vec::with_capacity((camera.width() * camera.height()) as usize);
        for y in 0..camera.height() {
            for x in 0..camera.width() {
                let r = camera.ray(x, y);
                out.push(f(dv(r.origin), dv(r.dir).normalize()));
            }
        }
        out
    }

    /// Lit when the cosine at `p` (unit normal `n` on the viewer's side) toward `light` is
    /// above `margin`, Hit when it is below `-margin` or in between.
    fn lit_if_facing(p: DVec3, n: DVec3, light: DVec3, margin: f64) -> Expect {
        let cos = n.dot((light - p).normalize());
        if cos > margin {
            Expect::Lit
        } else {
            Expect::Hit
        }
    }

    /// The planar quad `c + s u + t v`, `|s|, |t| <= 1` (two triangles, or an `n x n` grid of
    /// quads sharing their vertices), the square's corners given exactly in f32.
    fn quad(c: Vec3, u: Vec3, v: Vec3, n: u32) -> Mesh {
        let mut positions = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let s = 2.0 * i as f32 / n as f32 - 1.0;
                let t = 2.0 * j as f32 / n as f32 - 1.0;
                positions.push(c + u * s + v * t);
            }
        }
        let at = |i: u32, j: u32| j * (n + 1) + i;
        let mut triangles = Vec::new();
        for j in 0..n {
            for i in 0..n {
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        Mesh {
            positions: positions.into_iter().map(dv).collect(),
            normals: None,
            triangles,
            material: 0,
        }
    }

    /// Ray `o + t d` against the plane through `c` spanned by `u`, `v`: the quad coordinates
    /// `(s, t)` and the point, when it hits in front of the origin.
    fn plane_hit(o: DVec3, d: DVec3, c: DVec3, u: DVec3, v: DVec3) -> Option<(f64, f64, DVec3)> {
        let n = u.cross(v);
        let den = n.dot(d);
        if den == 0.0 {
            return None;
        }
        let t = n.dot(c - o) / den;
        if t <= 0.0 {
            return None;
        }
        let p = o + d * t;
        Some((
            (p - c).dot(u) / u.length_squared(),
            (p - c).dot(v) / v.length_squared(),
            p,
        ))
    }

    /// A large plane (two triangles, 2000 units on a side, tilted, away from the origin) lit by
    /// a light 0.1 units above it and up to 2500 away: grazing angles of 4e-5 to 2e-4 rad.
    /// The square's four corners are exactly coplanar in f32 (`y = x / 2 + 500`), so neither
    /// triangle can shadow the other.
    pub fn grazing_plane(size: u32) -> Case {
        let c = Vec3::new(3000.0, 2000.0, -2000.0);
        let (u, v) = (Vec3::new(1000.0, 500.0, 0.0), Vec3::new(0.0, 0.0, 1000.0));
        let n = dv(u).cross(dv(v)).normalize();
        let n = if n.y < 0.0 { -n } else { n };
        let light = (dv(c) - dv(u).normalize() * 1500.0 + n * 0.1).as_vec3();
        let from = (dv(c) + n * 1200.0 + dv(u) * 0.8 + dv(v) * 1.3).as_vec3();
        let (camera, view) = look_at(from, c, 70.0, size);
        let l = dv(light);
        let expect = expect(&camera, |o, d| match plane_hit(o, d, dv(c), dv(u), dv(v)) {
            Some((s, t, p)) if s.abs() < 0.99 && t.abs() < 0.99 => {
                let nv = if n.dot(o - p) > 0.0 { n } else { -n };
                lit_if_facing(p, nv, l, 1e-5)
            }
            Some((s, t, _)) if s.abs() < 1.01 && t.abs() < 1.01 => Expect::Unknown,
            _ => Expect::Background,
        });
        Case {
            name: "grazing plane",
            scene: scene(vec![quad(c, u, v, 1)], vec![], light, view),
            camera,
            expect,
        }
    }

    /// One large sphere of radius `radius`, centred at `centre * radius`, lit by a light
    /// just above its top (`0.002 radius` above the tangent plane, `0.6 radius` along it), so
    /// that most of what the camera sees is lit at grazing angles; points within `1e-4` of the
    /// terminator's cosine are left out.
    pub fn grazing_sphere(name: &'static str, radius: f32, centre: Vec3, size: u32) -> Case {
        let r = f64::from(radius);
        let centre = dv(centre) * r;
        let top = centre + DVec3::Y * r;
        let light = top + DVec3::new(0.6 * r, 0.002 * r, 0.0);
        let from = top + DVec3::new(-0.3 * r, 0.5 * r, 0.4 * r);
        let at = top + DVec3::new(0.1 * r, 0.0, 0.0);
        let (camera, view) = look_at(from.as_vec3(), at.as_vec3(), 60.0, size);
        let c32 = centre.as_vec3();
        let (c, r) = (dv(c32), f64::from(radius));
        let l = dv(light.as_vec3());
        let expect = expect(&camera, |o, d| sphere_expect(o, d, c, r, l, 1e-4));
        Case {
            name,
            scene: scene(
                vec![],
                vec![SphereDesc {
                    center: dv(c32),
                    radius: f64::from(radius),
                    material: 0,
                }],
                light.as_vec3(),
                view,
            ),
            camera,
            expect,
        }
    }

    /// [`grazing_sphere`] with its lit cap far from the coordinate planes (centre
    /// `(0.3, 2, 0.2) radius`, the cap near y = 3 radius).
    pub fn grazing_sphere_far(radius: f32, size: u32) -> Case {
        let name = if radius >= 1e4 {
            "grazing sphere r=1e5"
        } else {
            "grazing sphere r=1e3"
        };
        grazing_sphere(name, radius, Vec3::new(0.3, 2.0, 0.2), size)
    }

    /// [`grazing_sphere`] with its top on the plane y = 0 (centre `(0.3, -1, 0.2) radius`):
    /// the lit cap has y coordinates near 0 but errors of the order of the radius.
    pub fn grazing_sphere_at_plane(radius: f32, size: u32) -> Case {
        let name = if radius >= 1e4 {
            "grazing sphere r=1e5, top at y=0"
        } else {
            "grazing sphere r=1e3, top at y=0"
        };
        grazing_sphere(name, radius, Vec3::new(0.3, -1.0, 0.2), size)
    }

    /// A sphere seen from outside with one light outside: Lit where the surface faces the light
    /// (cosine above `margin`), Hit inside 0.98 of the silhouette, Background outside 1.02.
    fn sphere_expect(o: DVec3, d: DVec3, c: DVec3, r: f64, light: DVec3, margin: f64) -> Expect {
        let oc = o - c;
        let b = oc.dot(d);
        let miss = (oc - d * b).length();
        if miss > 1.02 * r || b > 0.0 {
            return Expect::Background;
        }
        if miss > 0.98 * r {
            return Expect::Unknown;
        }
        let t = -b - (r * r - miss * miss).sqrt();
        let p = o + d * t;
        lit_if_facing(p, (p - c) / r, light, margin)
    }

    /// One sphere alone.
    pub fn one_sphere(size: u32) -> Case {
        let centre = Vec3::new(0.5, -0.25, 0.125);
        let light = Vec3::new(3.0, 4.0, 5.0);
        let (camera, view) = look_at(Vec3::new(1.0, 0.5, 4.0), centre, 40.0, size);
        let expect = expect(&camera, |o, d| {
            sphere_expect(o, d, dv(centre), 1.0, dv(light), 0.02)
        });
        Case {
            name: "one sphere",
            scene: scene(
                vec![],
                vec![SphereDesc {
                    center: dv(centre),
                    radius: 1.0,
                    material: 0,
                }],
                light,
                view,
            ),
            camera,
            expect,
        }
    }

    /// One triangle alone, seen at an angle; `copies` copies of it on top of each other
    /// (coincident primitives: none may shadow another).
    pub fn one_triangle(copies: u32, size: u32) -> Case {
        let v = [
            Vec3::new(-1.0, -0.5, 0.0),
            Vec3::new(1.5, -0.75, 0.25),
            Vec3::new(0.0, 1.25, -0.5),
        ];
        let light = Vec3::new(-1.0, 2.0, 6.0);
        let (camera, view) = look_at(Vec3::new(0.5, 0.25, 4.0), Vec3::ZERO, 50.0, size);
        let (a, b, c) = (dv(v[0]), dv(v[1]), dv(v[2]));
        let n = (b - a).cross(c - a).normalize();
        let expect = expect(&camera, |o, d| {
            let Some((_, _, p)) = plane_hit(o, d, a, b - a, c - a) else {
                return Expect::Background;
            };
            // Barycentric weights of p.
            let area = (b - a).cross(c - a).dot(n);
            let wa = (b - p).cross(c - p).dot(n) / area;
            let wb = (c - p).cross(a - p).dot(n) / area;
            let wc = 1.0 - wa - wb;
            let inner = wa.min(wb).min(wc);
            if inner > 0.02 {
                let nv = if n.dot(o - p) > 0.0 { n } else { -n };
                lit_if_facing(p, nv, dv(light), 0.02)
            } else if inner < -0.02 {
                Expect::Background
            } else {
                Expect::Unknown
            }
        });
        let mesh = Mesh {
            positions: v.iter().copied().map(dv).collect(),
            normals: None,
            triangles: vec![[0, 1, 2]; copies.max(1) as usize],
            material: 0,
        };
        Case {
            name: if copies > 1 {
                "coincident triangles"
            } else {
                "one triangle"
            },
            scene: scene(vec![mesh], vec![], light, view),
            camera,
            expect,
        }
    }

    /// A flat scene: a `n x n` checkerboard of squares (two triangles each, every other square
    /// left out) in the plane y = 0, seen at a grazing 3 degrees from `distance` away, lit from
    /// above. Present squares are Lit (nothing can occlude them), absent ones Background.
    pub fn flat_checker(n: u32, size: u32) -> Case {
        let cell = 1.0f32;
        let half = n as f32 * cell / 2.0;
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for j in 0..n {
            for i in 0..n {
                if (i + j) % 2 == 1 {
                    continue;
                }
                let x0 = i as f32 * cell - half;
                let z0 = j as f32 * cell - half;
                let k = positions.len() as u32;
                positions.extend([
                    Vec3::new(x0, 0.0, z0),
                    Vec3::new(x0 + cell, 0.0, z0),
                    Vec3::new(x0 + cell, 0.0, z0 + cell),
                    Vec3::new(x0, 0.0, z0 + cell),
                ]);
                triangles.push([k, k + 1, k + 2]);
                triangles.push([k, k + 2, k + 3]);
            }
        }
        let mesh = Mesh {
            positions: positions.into_iter().map(dv).collect(),
            normals: None,
            triangles,
            material: 0,
        };
        let light = Vec3::new(1.0, 5.0, 2.0);
        let elev = 3.0f64.to_radians();
        let dist = f64::from(half) * 1.2;
        let from = DVec3::new(0.0, dist * elev.sin(), dist * elev.cos()).as_vec3();
        let (camera, view) = look_at(from, Vec3::new(0.0, 0.0, -half * 0.3), 30.0, size);
        let expect = expect(&camera, |o, d| {
            let Some((_, _, p)) = plane_hit(o, d, DVec3::ZERO, DVec3::X, DVec3::Z) else {
                return Expect::Background;
            };
            let (gx, gz) = (
                (p.x + f64::from(half)) / f64::from(cell),
                (p.z + f64::from(half)) / f64::from(cell),
            );
            if gx < 0.0 || gz < 0.0 || gx >= f64::from(n) || gz >= f64::from(n) {
                let inside = gx > -0.05
                    && gz > -0.05
                    && gx < f64::from(n) + 0.05
                    && gz < f64::from(n) + 0.05;
                return if inside {
                    Expect::Unknown
                } else {
                    Expect::Background
                };
            }
            let (fx, fz) = (gx.fract(), gz.fract());
            if fx.min(1.0 - fx) < 0.05 || fz.min(1.0 - fz) < 0.05 {
                return Expect::Unknown;
            }
            if (gx as u32 + gz as u32).is_multiple_of(2) {
                lit_if_facing(p, DVec3::Y, dv(light), 0.02)
            } else {
                Expect::Background
            }
        });
        Case {
            name: "flat checkerboard",
            scene: scene(vec![mesh], vec![], light, view),
            camera,
            expect,
        }
    }

    /// The box `[-1, 1]^3` of `6 n^2` triangles seen from `(1, 1, 5)` along -z exactly, the
    /// image's size odd: the middle row's rays lie in the plane y = 1 and the middle column's
    /// in x = 1, the planes of two faces, which are split candidates of the kd build. The front
    /// face is Lit; the in-plane rays graze the top and right faces and are left Unknown.
    pub fn split_planes_box(n: u32, size: u32) -> Case {
        let size = size | 1;
        let faces = [
            (Vec3::Z, Vec3::X, Vec3::Y),
            (-Vec3::Z, Vec3::Y, Vec3::X),
            (Vec3::X, Vec3::Y, Vec3::Z),
            (-Vec3::X, Vec3::Z, Vec3::Y),
            (Vec3::Y, Vec3::Z, Vec3::X),
            (-Vec3::Y, Vec3::X, Vec3::Z),
        ];
        let meshes = faces.iter().map(|&(c, u, v)| quad(c, u, v, n)).collect();
        let light = Vec3::new(3.0, 4.0, 6.0);
        let from = Vec3::new(1.0, 1.0, 5.0);
        let (camera, view) = look_at(from, Vec3::new(1.0, 1.0, 0.0), 60.0, size);
        let expect = expect(&camera, |o, d| {
            // Slab test against the box, with margins.
            let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
            let (mut lo_in, mut hi_in) = (0.0f64, f64::INFINITY);
            for k in 0..3 {
                let inv = 1.0 / d[k];
                for (m, (a, b)) in [(1.0, (&mut t0, &mut t1)), (0.999, (&mut lo_in, &mut hi_in))] {
                    let (ta, tb) = ((-m - o[k]) * inv, (m - o[k]) * inv);
                    let (ta, tb) = if ta.is_nan() || tb.is_nan() {
                        // In the slab's plane, parallel to it: in it when inside the bounds.
                        if o[k].abs() <= m {
                            (f64::NEG_INFINITY, f64::INFINITY)
                        } else {
                            (f64::INFINITY, f64::NEG_INFINITY)
                        }
                    } else {
                        (ta.min(tb), ta.max(tb))
                    };
                    *a = a.max(ta);
                    *b = b.min(tb);
                }
            }
            let hits_outer = t0 <= t1;
            let hits_inner = lo_in <= hi_in;
            if hits_inner {
                let p = o + d * lo_in;
                if (p.z - 0.999).abs() < 1e-9 {
                    return lit_if_facing(p, DVec3::Z, dv(light), 0.02);
                }
                return Expect::Hit;
            }
            if hits_outer {
                // Within 0.001 of an edge, or exactly in a face's plane and so tangent to the
                // box (whether such a ray touches the box is a convention: the edge's owner
                // is the coplanar face, which a ray in its plane never hits): no expectation,
                // beyond the agreement of the accelerators.
                return Expect::Unknown;
            }
            // Misses by a clear margin? Test the box grown by 1 %.
            let (mut g0, mut g1) = (0.0f64, f64::INFINITY);
            for k in 0..3 {
                let inv = 1.0 / d[k];
                let (ta, tb) = ((-1.01 - o[k]) * inv, (1.01 - o[k]) * inv);
                g0 = g0.max(ta.min(tb));
                g1 = g1.min(ta.max(tb));
            }
            if g0 <= g1 {
                Expect::Unknown
            } else {
                Expect::Background
            }
        });
        Case {
            name: "rays in split planes",
            scene: scene(meshes, vec![], light, view),
            camera,
            expect,
        }
    }

    /// A closed UV sphere of `2 * rings * (segments - 1)` triangles sharing their vertices
    /// (poles included), so any gap a ray finds is a crack in the intersection test.
    pub fn uv_sphere(center: Vec3, r: f32, rings: u32, segments: u32) -> Mesh {
        let mut positions = vec![center + Vec3::Z * r];
        for i in 1..rings {
            let theta = std::f64::consts::PI * f64::from(i) / f64::from(rings);
            for j in 0..segments {
                let phi = 2.0 * std::f64::consts::PI * f64::from(j) / f64::from(segments);
                let d = DVec3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                );
                positions.push(center + d.as_vec3() * r);
            }
        }
        positions.push(center - Vec3::Z * r);
        let south = positions.len() as u32 - 1;
        let ring = |i: u32, j: u32| 1 + (i - 1) * segments + j % segments;
        let mut triangles = Vec::new();
        for j in 0..segments {
            triangles.push([0, ring(1, j), ring(1, j + 1)]);
            triangles.push([south, ring(rings - 1, j + 1), ring(rings - 1, j)]);
        }
        for i in 1..rings - 1 {
            for j in 0..segments {
                let (a, b, c, d) = (
                    ring(i, j),
                    ring(i, j + 1),
                    ring(i + 1, j),
                    ring(i + 1, j + 1),
                );
                triangles.push([a, c, b]);
                triangles.push([b, c, d]);
            }
        }
        Mesh {
            positions: positions.into_iter().map(dv).collect(),
            normals: None,
            triangles,
            material: 0,
        }
    }

    /// A closed mesh sphere (`rings` rings) seen from inside with the light inside: every
    /// pixel must be Lit (the inside of a convex mesh faces an inner light and nothing is in
    /// between).
    pub fn closed_mesh_inside(rings: u32, size: u32) -> Case {
        let center = Vec3::new(3.1, -2.7, 5.3);
        let mesh = uv_sphere(center, 7.0, rings, rings - 1);
        let light = center + Vec3::new(0.5, 0.3, -0.2);
        let (camera, view) = look_at(center, center + Vec3::new(1.0, 1.0, 1.0), 120.0, size);
        let expect = vec![Expect::Lit; (size * size) as usize];
        Case {
            name: "closed mesh, inside",
            scene: scene(vec![mesh], vec![], light, view),
            camera,
            expect,
        }
    }

    /// The same closed mesh seen from outside: Lit where the true sphere faces the light by
    /// more than the facets can tilt, Hit inside 0.98 of the silhouette.
    pub fn closed_mesh_outside(rings: u32, size: u32) -> Case {
        let center = Vec3::new(3.1, -2.7, 5.3);
        let r = 7.0f32;
        let mesh = uv_sphere(center, r, rings, rings - 1);
        let light = center + Vec3::new(20.0, 30.0, 40.0);
        let from = center + Vec3::new(0.0, 0.0, 30.0);
        let (camera, view) = look_at(from, center, 40.0, size);
        let margin = 4.0 * std::f64::consts::PI / f64::from(rings);
        let expect = expect(&camera, |o, d| {
            match sphere_expect(o, d, dv(center), f64::from(r), dv(light), margin) {
                // The facets lie inside the sphere: near the silhouette a ray may pass between
                // the sphere and its polygon, so only rays well inside count.
                e @ (Expect::Lit | Expect::Hit) => {
                    let oc = o - dv(center);
                    let miss = (oc - d * oc.dot(d)).length();
                    if miss < 0.95 * f64::from(r) {
                        e
                    } else {
                        Expect::Unknown
                    }
                }
                e => e,
            }
        });
        Case {
            name: "closed mesh, outside",
            scene: scene(vec![mesh], vec![], light, view),
            camera,
            expect,
        }
    }

    /// Every case at image edge `size` with meshes of about `mesh_triangles` triangles.
    pub fn cases(size: u32, mesh_triangles: u32) -> Vec<Case> {
        let rings = ((f64::from(mesh_triangles) / 2.0).sqrt().round() as u32).max(8);
        vec![
            grazing_plane(size),
            grazing_sphere_far(1e3, size),
            grazing_sphere_far(1e5, size),
            grazing_sphere_at_plane(1e3, size),
            grazing_sphere_at_plane(1e5, size),
            flat_checker(40, size),
            split_planes_box(8, size),
            one_triangle(1, size),
            one_sphere(size),
            one_triangle(mesh_triangles.max(2), size),
            closed_mesh_inside(rings, size),
            closed_mesh_outside(rings, size),
        ]
    }
}

/// The example scene (`assets/example.nff`) scaled and moved away from the origin (issue 6):
/// every position, centre, radius, camera and light of the file mapped by `p * scale + offset`
/// in f64, so that every placement shows the same picture and any difference between their
/// images is the renderer's numerics. Shared by `tests/scale_extremes.rs` and the scale/offset
/// table of `cargo xtask tradeoff`.
pub mod scaled {
    pub use glam::DVec3;
    use glam::Vec3;
    use scene::Scene;

    /// The image size of the comparison.
    pub const WIDTH: u32 = 80;
    pub const HEIGHT: u32 = 60;
    /// The scales, about the origin.
    pub const SCALES: [f64; 5] = [1e-6, 1e-3, 1.0, 1e3, 1e6];
    /// The distances of the translations (at scale 1).
    pub const OFFSETS: [f64; 6] = [1e2, 1e3, 1e4, 1e5, 1e6, 1e7];
    /// The direction of the translations: a unit vector (exactly, in f64 up to rounding) with
    /// all three coordinates large, so that every coordinate of the moved scene is about the
    /// distance.
    pub const DIRECTION: DVec3 = DVec3::new(0.48, 0.6, -0.64);

    /// One placement of the example scene.
    #[derive(Clone, Debug, PartialEq)]
    pub struct Placement {
        pub name: String,
        pub scale: f64,
        /// Distance along [`DIRECTION`].
        pub offset: f64,
    }

    impl Placement {
        /// The scale-1, offset-0 placement: the reference picture.
        pub fn is_identity(&self) -> bool {
            self.scale == 1.0 && self.offset == 0.0
        }

        pub fn translation(&self) -> DVec3 {
            DIRECTION * self.offset
        }
    }

    /// Every scale at offset 0 (scale 1 being the reference), then every offset at scale 1.
    pub fn placements() -> Vec<Placement> {
        let scales = SCALES.iter().map(|&scale| Placement {
            name: format!("scale {scale:e}"),
            scale,
            offset: 0.0,
        });
        let offsets = OFFSETS.iter().map(|&offset| Placement {
            name: format!("offset {offset:e}"),
            scale: 1.0,
            offset,
        });
        scales.chain(offsets).collect()
    }

    /// `assets/example.nff`, loaded with `scene::load`.
    pub fn example() -> Scene {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/example.nff");
        scene::load(std::path::Path::new(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
    }

    /// `scene` with every point `p` mapped to `p * scale + offset` and every length times
    /// `scale` (radii, the camera's near distance), in f64; directions (the camera's up,
    /// normals), the field of view, colours and materials unchanged.
    pub fn transform(scene: &Scene, scale: f64, offset: DVec3) -> Scene {
        let at = |p: DVec3| p * scale + offset;
        let mut out = scene.clone();
        if let Some(c) = out.camera.as_mut() {
            c.from = at(c.from);
            c.at = at(c.at);
            c.hither *= scale;
        }
        for l in &mut out.lights {
            l.position = at(l.position);
        }
        for m in &mut out.meshes {
            for p in &mut m.positions {
                *p = at(*p);
            }
        }
        for s in &mut out.spheres {
            s.center = at(s.center);
            s.radius *= scale;
        }
        out
    }

    /// The example scene at `placement`.
    pub fn scene(placement: &Placement) -> Scene {
        transform(&example(), placement.scale, placement.translation())
    }

    /// The sRGB transfer function (IEC 61966-2-1) of a linear value clamped to `[0, 1]`.
    pub fn srgb(c: f32) -> f64 {
        let c = f64::from(c).clamp(0.0, 1.0);
        if c.is_nan() {
            0.0
        } else if c <= 0.003_130_8 {
            12.92 * c
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        }
    }

    /// How an image differs from the reference picture.
    #[derive(Clone, Copy, Debug, Default, PartialEq)]
    pub struct Diff {
        /// The largest channel difference in linear RGB.
        pub max_error: f64,
        /// Pixels one of whose sRGB-encoded channels differs by more than 1/255.
        pub differing: usize,
        /// Of those, pixels where one image shows the background and the other a surface
        /// (holes, spills, misplaced silhouettes).
        pub geometry: usize,
        /// Of the rest, pixels darker (sum of channels) than the reference: surplus shadow,
        /// acne; and lighter: missing shadow, light leaking in, misplaced reflections.
        pub darker: usize,
        pub lighter: usize,
        /// Pixels not finite.
        pub non_finite: usize,
    }

    /// `image` against `reference` (same size), both linear RGB; `background` tells holes from
    /// shading differences.
    pub fn diff(image: &[Vec3], reference: &[Vec3], background: Vec3) -> Diff {
        assert_eq!(image.len(), reference.len(), "images of different sizes");
        let mut d = Diff::default();
        for (&p, &q) in image.iter().zip(reference) {
            if !p.is_finite() {
                d.non_finite += 1;
                d.max_error = f64::INFINITY;
                continue;
            }
            d.max_error = d.max_error.max(f64::from((p - q).abs().max_element()));
            if (0..3).any(|k| (srgb(p[k]) - srgb(q[k])).abs() > 1.0 / 255.0) {
                d.differing += 1;
                if (p == background) != (q == background) {
                    d.geometry += 1;
                } else if p.element_sum() < q.element_sum() {
                    d.darker += 1;
                } else {
                    d.lighter += 1;
                }
            }
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn soups_are_deterministic_and_in_the_cube() {
        let a = random_triangles(100, 7);
        assert_eq!(a, random_triangles(100, 7));
        assert_ne!(a, random_triangles(100, 8));
        let mut rng = Rng::new(3);
        for _ in 0..1000 {
            let x = rng.next_f32();
            assert!((0.0..1.0).contains(&x));
        }
        for s in random_spheres(100, 1) {
            assert!(s.radius > 0.0 && s.center.cmpge(Vec3::ZERO).all());
        }
    }

    #[test]
    fn every_extreme_case_carries_its_view_as_the_scene_camera() {
        for case in extreme::cases(9, 50) {
            let view = case.scene.camera.as_ref().expect(case.name);
            assert_eq!(
                shade::Camera::from_scene(view, 9, 9).unwrap(),
                case.camera,
                "{}",
                case.name
            );
            let c64 = case.camera64();
            assert_eq!((c64.width(), c64.height()), (9, 9));
        }
    }

    #[test]
    fn placements_map_points_and_lengths_and_keep_directions() {
        let base = scaled::example();
        let p = scaled::placements();
        assert_eq!(p.len(), scaled::SCALES.len() + scaled::OFFSETS.len());
        assert_eq!(p.iter().filter(|x| x.is_identity()).count(), 1);
        let s = scaled::transform(&base, 1e3, scaled::DVec3::new(1.0, 2.0, 3.0));
        let (c0, c) = (base.camera.unwrap(), s.camera.unwrap());
        assert_eq!(c.from, c0.from * 1e3 + scaled::DVec3::new(1.0, 2.0, 3.0));
        assert_eq!((c.up, c.fov_y_deg), (c0.up, c0.fov_y_deg));
        assert_eq!(s.spheres[0].radius, base.spheres[0].radius * 1e3);
        assert_eq!(s.meshes[0].normals, base.meshes[0].normals);
        assert_eq!(
            s.lights[1].position,
            base.lights[1].position * 1e3 + scaled::DVec3::new(1.0, 2.0, 3.0)
        );
        assert_eq!(scaled::transform(&base, 1.0, scaled::DVec3::ZERO), base);
        assert!((scaled::DIRECTION.length() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn diff_counts_srgb_steps_holes_and_shadows() {
        let bg = Vec3::new(0.25, 0.35, 0.55);
        let r = [
            bg,
            Vec3::splat(0.5),
            Vec3::splat(0.5),
            Vec3::splat(0.5),
            Vec3::ZERO,
        ];
        let i = [
            Vec3::splat(0.5),        // a surface where the background was
            Vec3::splat(0.5 + 1e-4), // below 1/255 in sRGB
            Vec3::splat(0.3),        // darker
            Vec3::splat(0.7),        // lighter
            Vec3::ZERO,
        ];
        let d = scaled::diff(&i, &r, bg);
        assert_eq!(
            (d.differing, d.geometry, d.darker, d.lighter, d.non_finite),
            (3, 1, 1, 1, 0)
        );
        assert!((d.max_error - 0.25).abs() < 1e-6, "{}", d.max_error);
        let nan = scaled::diff(&[Vec3::NAN], &[Vec3::ZERO], bg);
        assert_eq!(nan.non_finite, 1);
        assert_eq!(scaled::diff(&r, &r, bg), scaled::Diff::default());
    }
}
