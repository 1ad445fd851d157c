//! Origins of secondary rays: [`offset_ray_origin`] moves a hit point off its surface past its
//! error bound ([`HIT_POINT_REL_ERROR`]), so a shadow or reflection ray does not hit the surface
//! it leaves, at any scale and with no epsilon tuned per scene; [`offset_ray_origin_through`]
//! does the same to the far side, for a transmitted ray.

#[cfg(test)]
use super::Ray;
use super::{Real, RealBits, Vec3};

/// Relative error of a hit point computed from a primitive's own coordinates (a barycentric
/// blend of three vertices, or a sphere's centre plus its scaled normal), in units of the
/// primitive's magnitude: about four roundings (the blend's or the normal's and the sum's),
/// with a margin of two.
pub const HIT_POINT_REL_ERROR: Real = 8.0 * Real::EPSILON;

/// Moves a hit point off its surface for a secondary ray.
///
/// `p` is the computed hit point, `n` the geometric normal turned to the side the new ray
/// leaves on, `error` a bound on the absolute error of each coordinate of `p` (for a point
/// computed from a primitive's coordinates, [`HIT_POINT_REL_ERROR`] times their largest
/// magnitude). Two steps:
/// 1. `p` moves along `n` past its error box, by `error (|n_x| + |n_y| + |n_z|)`, as in Pharr,
///    Jakob and Humphreys, *Physically Based Rendering* 3rd ed., sec. 3.9.5 ("Robust spawned
///    ray origins"): this covers points whose coordinates are small against the primitive they
///    lie on (a large sphere's cap near a coordinate plane), where ulps of the point say
///    nothing about its error;
/// 2. each coordinate then moves a further 8 ulps along `n` by integer arithmetic on its
///    bits, after Wächter and Binder, "A Fast and Robust Method for Avoiding
///    Self-Intersection", Ray Tracing Gems, ch. 6 (2019), covering the rounding of step 1 and
///    of the ray's own arithmetic. The chapter's 256 ulps stand in for the error bound that
///    step 1 supplies; with them f32 would lose its contact shadows as soon as a scene lies
///    away from the origin (0.016 units at 1e3, 1 unit at 1e5). The chapter's absolute step
///    near the origin (2^-16 within 1/32 of it) is left out: step 1 sizes that case from the
///    primitive, so scenes a million times smaller than 1 keep their shadows.
///
/// # Numerical robustness
/// Needs no epsilon tuned per scene; valid for `n` of any length (only its direction is used).
pub fn offset_ray_origin(p: Vec3, n: Vec3, error: Real) -> Vec3 {
    const INT_SCALE: Real = 8.0;
    let n = n.normalize_or_zero();
    let d = error * (n.x.abs() + n.y.abs() + n.z.abs());
    let past = p + n * d;
    let mut out = past;
    for k in 0..3 {
        // Signed arithmetic on the bits: a step of `of_i` ulps away from zero or towards it.
        let of_i = (INT_SCALE * n[k]) as i64;
        let x = past[k];
        if x == 0.0 || of_i == 0 {
            continue;
        }
        let bits = x.to_bits() as i64;
        out[k] = Real::from_bits((if x < 0.0 { bits - of_i } else { bits + of_i }) as RealBits);
    }
    out
}

/// The origin of a ray that leaves a hit point through its surface (a transmitted ray, refracted
/// into or out of a transmitter): [`offset_ray_origin`] to the far side.
///
/// `n` is the geometric normal turned toward the *incoming* ray, as shading has it; the origin
/// moves against it, past the same error bound, so the new ray starts beyond the surface it
/// crosses and cannot hit it again there (a triangle's plane lies behind it; a sphere entered is
/// met next at its far wall, a sphere left is behind it). The two offsets are mirror images:
/// `offset_ray_origin(p, -n, e)`, bit for bit.
#[inline]
pub fn offset_ray_origin_through(p: Vec3, n: Vec3, error: Real) -> Vec3 {
    offset_ray_origin(p, -n, error)
}

#[cfg(test)]
mod tests {
    use super::super::{Primitive, Sphere, Triangle};
    use super::*;

    #[test]
    fn offset_moves_to_the_normal_side_at_every_scale() {
        let scales: [Real; 4] = [1e-3, 1.0, 1e3, 1e6];
        for scale in scales {
            let p = Vec3::new(0.3, -0.7, 0.5) * scale;
            let n = Vec3::new(0.2, -1.0, 0.4);
            let q = offset_ray_origin(p, n, HIT_POINT_REL_ERROR * p.abs().max_element());
            assert!((q - p).dot(n) > 0.0, "scale {scale}");
            // Small against the scale of the point.
            assert!(
                (q - p).length() <= 1e-3 * scale.max(1.0),
                "scale {scale}: {}",
                (q - p).length()
            );
        }
    }

    #[test]
    fn the_offset_clears_the_error_box_of_a_point_small_against_its_primitive() {
        // A point near y = 0 on a sphere of radius 1e5 centred at y = -1e5: its y is exact to
        // about ulp(1e5) = 0.008, far more than 256 ulps of y itself.
        let (p, n) = (Vec3::new(3.0, 1e-3, -2.0), Vec3::Y);
        let error = HIT_POINT_REL_ERROR * 2e5;
        let q = offset_ray_origin(p, n, error);
        assert!(q.y - p.y >= error, "moved only {}", q.y - p.y);
        assert!(q.y - p.y < 4.0 * error);
        // Without the error bound only the ulp step is left: less than the error.
        let bare = offset_ray_origin(p, n, 0.0);
        assert!(bare.y - p.y < 1e-6);
    }

    #[test]
    fn tiny_scenes_get_tiny_offsets() {
        let p = Vec3::new(3e-7, -2e-7, 1e-7);
        let q = offset_ray_origin(p, Vec3::Z, HIT_POINT_REL_ERROR * 1e-6);
        assert!(q.z > p.z && q.z - p.z < 1e-9, "moved {}", q.z - p.z);
    }

    /// A small deterministic generator of reals in -1..1.
    fn rng(seed: u64) -> impl FnMut() -> Real {
        let mut x = seed;
        move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            ((x >> 40) as f64 / (1u64 << 24) as f64 * 2.0 - 1.0) as Real
        }
    }

    /// Rays crossing triangles at many scales and distances from the origin, in the direction
    /// they came (the limit of a refraction by index 1) and bent toward the far side's normal:
    /// the far-side origin lies behind the plane, and the ray leaving it never meets the
    /// triangle again.
    #[test]
    fn through_a_triangle_the_origin_is_behind_it_and_never_rehits() {
        let mut next = rng(0x9E37_79B9_7F4A_7C15);
        let mut crossed = 0;
        for round in 0..4000 {
            let scale = [1e-3, 1.0, 1e2, 1e4][round % 4];
            let centre = Vec3::new(next(), next(), next()) * scale * 10.0;
            let v = [0, 1, 2].map(|_| centre + Vec3::new(next(), next(), next()) * scale);
            let tri = Triangle::new(v[0], v[1], v[2]);
            let target = (v[0] + v[1] * 2.0 + v[2] * 3.0) / 6.0;
            let from = target + Vec3::new(next(), next(), next()) * scale * 3.0;
            let ray = Ray::new(from, (target - from).normalize());
            let Some(h) = tri.intersect(&ray, Real::INFINITY) else {
                continue;
            };
            let p = v[0] * (1.0 - h.u - h.v) + v[1] * h.u + v[2] * h.v;
            let mut n = tri.normal().normalize();
            if n.dot(ray.dir) > 0.0 {
                n = -n;
            }
            let error =
                HIT_POINT_REL_ERROR * v.iter().map(|x| x.abs().max_element()).fold(0.0, Real::max);
            let q = offset_ray_origin_through(p, n, error);
            assert_eq!(q, offset_ray_origin(p, -n, error));
            // Behind the plane: the plane's signed distance, to its own rounding.
            let behind = (q - v[0]).dot(n);
            assert!(behind < 0.0, "round {round}: {behind}");
            for dir in [ray.dir, (ray.dir - n * 0.5).normalize()] {
                let h = tri.intersect(&Ray::new(q, dir), Real::INFINITY);
                assert!(h.is_none(), "round {round}: {h:?}");
            }
            crossed += 1;
        }
        assert!(crossed > 2000, "{crossed}");
    }

    /// Rays entering spheres (at many scales, near and far from the origin) start inside past
    /// the surface and meet the sphere next at its far wall; rays leaving through the far wall
    /// start outside and miss it.
    #[test]
    fn through_a_sphere_the_ray_meets_the_far_wall_next_then_nothing() {
        let mut next = rng(0x2545_F491_4F6C_DD1D);
        let mut crossed = 0;
        for round in 0..4000 {
            let scale = [1e-3, 1.0, 1e2, 1e4][round % 4];
            let s = Sphere::new(Vec3::new(next(), next(), next()) * scale * 10.0, scale);
            let magnitude = s.center.abs().max_element() + s.radius;
            let error = HIT_POINT_REL_ERROR * magnitude;
            let aim = s.center + Vec3::new(next(), next(), next()) * scale * 0.7;
            let from = s.center + Vec3::new(next(), next(), next()).normalize() * scale * 4.0;
            let ray = Ray::new(from, (aim - from).normalize());
            let Some(h) = s.intersect(&ray, Real::INFINITY) else {
                continue;
            };
            // The hit point as shading takes it: reprojected onto the sphere.
            let out = (ray.at(h.t) - s.center).normalize();
            let p = s.center + out * s.radius;
            // Entering: the faced normal is the outward one.
            let inside = offset_ray_origin_through(p, out, error);
            assert!((inside - s.center).length() < s.radius, "round {round}");
            let far = s
                .intersect(&Ray::new(inside, ray.dir), Real::INFINITY)
                .expect("the far wall");
            let chord = 2.0 * -(p - s.center).dot(ray.dir);
            assert!(
                (far.t - chord).abs() <= 1e-2 * s.radius + 1e3 * error,
                "round {round}: {} against {chord}",
                far.t
            );
            // Leaving through the far wall: the faced normal is the inward one.
            let out2 = (Ray::new(inside, ray.dir).at(far.t) - s.center).normalize();
            let p2 = s.center + out2 * s.radius;
            let outside = offset_ray_origin_through(p2, -out2, error);
            assert!((outside - s.center).length() > s.radius, "round {round}");
            let again = s.intersect(&Ray::new(outside, ray.dir), Real::INFINITY);
            assert!(again.is_none(), "round {round}: {again:?}");
            crossed += 1;
        }
        assert!(crossed > 1000, "{crossed}");
    }
}
