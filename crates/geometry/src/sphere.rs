//! The analytic sphere, [`Sphere`]: the precise ray/sphere test of Ray Tracing Gems, ch. 7, and
//! its bounds as a [`Primitive`].

use super::{vec3_from_f64, vec3_to_f64, Aabb, PrimHit, Primitive, Ray, Real, Vec3};

/// An analytic sphere (16 bytes in f32).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub center: Vec3,
    pub radius: Real,
}

impl Sphere {
    pub fn new(center: Vec3, radius: Real) -> Self {
        Sphere { center, radius }
    }

    /// Ray/sphere intersection after Haines, Günther and Akenine-Möller, "Precision Improvements
    /// for Ray/Sphere Intersection", Ray Tracing Gems, ch. 7 (2019).
    ///
    /// # Numerical robustness
    /// The textbook discriminant `b² - ac` cancels catastrophically when the sphere is small
    /// against its distance (and `c = |f|² - r²` when it is huge near the origin). Here the
    /// discriminant is `r² - |f - (f·d̂)d̂|²`, the squared distance from the centre to the ray's
    /// closest point, which stays accurate in both cases; the roots come from the stable
    /// `q = -b - sign(b)√Δ`, `t0 = c/q`, `t1 = q/a` pair. The direction need not be normalised.
    /// A ray that only grazes the sphere (Δ = 0) hits it once; no NaN is returned.
    #[inline]
    pub fn intersect_precise(&self, ray: &Ray, t_max: Real) -> Option<PrimHit> {
        let f = ray.origin - self.center;
        let d = ray.dir;
        let b = -f.dot(d); // The ray's closest approach is at t = b / a.
        let r2 = self.radius * self.radius;
        let c = f.dot(f) - r2;
        // The common miss first, before any division or root: an origin outside the sphere
        // (c > 0) whose closest approach is not ahead (b <= 0). Exactly the rays the full test
        // rejects there: for b < 0 both roots c/q and q/a are negative (q <= b < 0), and for
        // b == 0 the closest point is the origin, so the discriminant below is exactly -c < 0.
        if c > 0.0 && b <= 0.0 {
            return None;
        }
        let a = d.dot(d);
        let l = f + d * (b / a);
        let disc = r2 - l.dot(l);
        if !(disc >= 0.0) {
            return None;
        }
        let q = b + (a * disc).sqrt().copysign(b);
        let (t0, t1) = if q == 0.0 {
            // b == 0 and a tangent ray: the single root is at the closest approach.
            (b / a, b / a)
        } else {
            let (x, y) = (c / q, q / a);
            if x <= y {
                (x, y)
            } else {
                (y, x)
            }
        };
        let t = if t0 > 0.0 { t0 } else { t1 };
        (t > 0.0 && t <= t_max).then_some(PrimHit { t, u: 0.0, v: 0.0 })
    }
}

impl Sphere {
    /// The unit normal (pointing out of the sphere) at the hit `t` of `ray`, from the sphere's
    /// and the ray's own coordinates in f64.
    ///
    /// # Numerical robustness
    /// Normalising `ray.at(t) - center` in the build's precision carries the rounding of `t`,
    /// of the origin plus `t d` and of the difference, at the magnitude of the coordinates
    /// (about `ulp(|o|) + t ulp(1)`), into the normal divided by the radius: for the
    /// sphereflake's smallest spheres (radius 7e-4 seen from 3 units) some 3e-4 radians in f32,
    /// which mirror rays between neighbouring spheres then amplify bounce after bounce. Here
    /// `f = o - c` is formed in f64 (exact for f32 coordinates), the root `t` is refined by one
    /// Newton step on `|f + t d|² - r²` in f64 (the f32 root's relative error of about 1e-7
    /// becomes about 1e-14), and the normal `(f + t d) / |f + t d|` is rounded once: its error
    /// is a rounding of the normal itself. A step larger than the radius (a ray that grazes
    /// the sphere, where the derivative vanishes) is not taken. In the f64 build it is the
    /// same computation in the same precision.
    pub fn normal_at(&self, ray: &Ray, t: Real) -> Vec3 {
        let (c, o, d) = (
            vec3_to_f64(self.center),
            vec3_to_f64(ray.origin),
            vec3_to_f64(ray.dir),
        );
        let (r, t) = (f64::from(self.radius), f64::from(t));
        let f = o - c;
        let p = f + d * t;
        let step = (p.dot(p) - r * r) / (2.0 * d.dot(p));
        let p = if step.abs() <= r.abs() {
            f + d * (t - step)
        } else {
            p
        };
        vec3_from_f64(p.normalize_or_zero())
    }
}

impl Primitive for Sphere {
    #[inline]
    fn bounds(&self) -> Aabb {
        let r = Vec3::splat(self.radius.abs());
        Aabb::new(self.center - r, self.center + r)
    }

    /// The sphere's box intersected with the cell (tight clipping of spheres buys little).
    fn clipped_bounds(&self, cell: &Aabb) -> Aabb {
        let b = self.bounds().intersection(*cell);
        if b.is_empty() {
            Aabb::EMPTY
        } else {
            b
        }
    }

    #[inline]
    fn intersect(&self, ray: &Ray, t_max: Real) -> Option<PrimHit> {
        self.intersect_precise(ray, t_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The spacing of `Real`s just above `x` (positive).
    fn ulp(x: Real) -> Real {
        Real::from_bits(x.to_bits() + 1) - x
    }

    #[test]
    fn small_sphere_far_away_is_hit_where_it_is() {
        // Radius 1 at distance 1e5: the textbook discriminant loses all its bits here in f32.
        let s = Sphere::new(Vec3::new(0.0, 0.0, 1.0e5), 1.0);
        let r = Ray::new(Vec3::ZERO, Vec3::Z);
        let h = s.intersect_precise(&r, Real::INFINITY).expect("hit");
        // Two and a half spacings of the sphere's distance (0.02 in f32).
        let tol = 2.5 * ulp(1.0e5);
        assert!((h.t - (1.0e5 - 1.0)).abs() <= tol, "t = {}", h.t);
        // Off-centre by 0.5: the hit is at 1e5 - sqrt(0.75).
        let r = Ray::new(Vec3::new(0.5, 0.0, 0.0), Vec3::Z);
        let h = s.intersect_precise(&r, Real::INFINITY).expect("hit");
        assert!(
            (h.t - (1.0e5 - Real::sqrt(0.75))).abs() <= tol,
            "t = {}",
            h.t
        );
        // Just outside the silhouette: a miss.
        let r = Ray::new(Vec3::new(1.01, 0.0, 0.0), Vec3::Z);
        assert!(s.intersect_precise(&r, Real::INFINITY).is_none());
        // Not normalised: the same point, half the parameter.
        let r = Ray::new(Vec3::ZERO, Vec3::Z * 2.0);
        let h = s.intersect_precise(&r, Real::INFINITY).unwrap();
        assert!((h.t * 2.0 - (1.0e5 - 1.0)).abs() <= tol);
    }

    #[test]
    fn huge_sphere_near_the_origin_is_hit_where_it_is() {
        // Radius 1e6 centred 1e6 + 1 below the origin: its top is at distance 1.
        let s = Sphere::new(Vec3::new(0.0, 0.0, -1.0e6 - 1.0), 1.0e6);
        let r = Ray::new(Vec3::ZERO, -Vec3::Z);
        let h = s.intersect_precise(&r, Real::INFINITY).expect("hit");
        // About the spacing of `Real`s at 1e6 (0.0625 in f32), the bound of any representation
        // of this sphere.
        let tol = 1.1 * ulp(1.0e6);
        assert!((h.t - 1.0).abs() <= tol, "t = {}", h.t);
        let r = Ray::new(Vec3::new(100.0, 0.0, 0.0), -Vec3::Z);
        let h = s.intersect_precise(&r, Real::INFINITY).expect("hit");
        let expect = 1.0 + (1.0e6f64 - (1.0e12f64 - 1.0e4).sqrt()) as Real;
        assert!((h.t - expect).abs() <= tol, "t = {} vs {}", h.t, expect);
    }

    #[test]
    fn inside_tangent_and_behind() {
        let s = Sphere::new(Vec3::ZERO, 1.0);
        let r = Ray::new(Vec3::ZERO, Vec3::X);
        assert_eq!(s.intersect_precise(&r, Real::INFINITY).unwrap().t, 1.0);
        let r = Ray::new(Vec3::new(-2.0, 1.0, 0.0), Vec3::X);
        assert_eq!(s.intersect_precise(&r, Real::INFINITY).unwrap().t, 2.0);
        let r = Ray::new(Vec3::new(2.0, 0.0, 0.0), Vec3::X);
        assert!(s.intersect_precise(&r, Real::INFINITY).is_none());
        let r = Ray::new(Vec3::new(-3.0, 0.0, 0.0), Vec3::X);
        assert!(s.intersect_precise(&r, 1.5).is_none());
    }

    #[test]
    fn the_normal_of_a_small_sphere_seen_from_afar_is_exact_to_a_rounding() {
        // One of the sphereflake's smallest spheres seen from its camera.
        let s = Sphere::new(Vec3::new(0.4813554, 0.4794154, 0.5706744), 0.000_685_871);
        let o = Vec3::new(2.1, 1.3, 1.7);
        for k in 0..16 {
            // Aim at points spread over the visible cap.
            let a = k as Real * 0.39;
            let aim = s.center + Vec3::new(a.cos(), a.sin(), 0.3) * (0.6 * s.radius);
            let ray = Ray::new(o, (aim - o).normalize());
            let h = s.intersect_precise(&ray, Real::INFINITY).expect("hit");
            let n = s.normal_at(&ray, h.t);
            // The exact normal, from the same inputs in f64 (exact enough for either build).
            let (c, ro, d) = (
                vec3_to_f64(s.center),
                vec3_to_f64(ray.origin),
                vec3_to_f64(ray.dir),
            );
            let f = ro - c;
            let (b, r) = (-f.dot(d) / d.dot(d), f64::from(s.radius));
            let l = f + d * b;
            let t = b - ((r * r - l.dot(l)) / d.dot(d)).sqrt();
            let exact = (f + d * t).normalize();
            let err = (vec3_to_f64(n) - exact).length();
            // A few roundings of the normal, plus what f64 itself reaches here (its epsilon
            // times distance over radius, 1e-12: the whole error in the f64 build).
            let tol = 4.0 * f64::from(Real::EPSILON) + 1e-10;
            assert!(err <= tol, "ray {k}: normal off by {err}");
        }
    }

    proptest! {
        #[test]
        fn hit_point_is_on_the_sphere(
            c in prop::array::uniform3(-10.0 as Real..10.0), r in 0.01 as Real..5.0,
            o in prop::array::uniform3(-20.0 as Real..20.0), d in prop::array::uniform3(-1.0 as Real..1.0),
        ) {
            let s = Sphere::new(c.into(), r);
            let d = Vec3::from(d);
            prop_assume!(d.length() > 1e-3);
            let ray = Ray::new(o.into(), d);
            if let Some(h) = s.intersect_precise(&ray, Real::INFINITY) {
                prop_assert!(h.t.is_finite() && h.t > 0.0);
                let dist = (ray.at(h.t) - s.center).length();
                prop_assert!((dist - r).abs() <= 1e3 * Real::EPSILON * (40.0 + r), "dist {} r {}", dist, r);
            }
        }
    }
}
