//! The triangle, [`Triangle`]: the watertight ray/triangle test of Woop, Benthin and Wald (with
//! its f64 fallbacks for edge functions and distance), its bounds clipped to a cell and split at
//! a plane for the builds ("perfect splits"), and the polygon clipping they rest on.

use super::{Aabb, PrimHit, Primitive, Ray, Real, Vec3};

/// A triangle given by its three vertices (36 bytes in f32).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    pub v: [Vec3; 3],
}

impl Triangle {
    pub fn new(a: Vec3, b: Vec3, c: Vec3) -> Self {
        Triangle { v: [a, b, c] }
    }

    /// The unnormalised geometric normal `(v1 - v0) x (v2 - v0)`; zero for degenerate triangles.
    pub fn normal(&self) -> Vec3 {
        (self.v[1] - self.v[0]).cross(self.v[2] - self.v[0])
    }

    /// Watertight ray/triangle intersection after Woop, Benthin and Wald, "Watertight
    /// Ray/Triangle Intersection", JCGT 2(1), 2013.
    ///
    /// The vertices are translated to the ray origin and sheared so that the ray becomes the +z
    /// axis; the 2D edge functions `U, V, W` then decide the hit with no epsilon.
    ///
    /// # Numerical robustness
    /// Edge functions that evaluate to exactly zero are recomputed in f64 (the paper's fallback),
    /// so a ray through a shared edge or vertex is decided the same way for every triangle that
    /// shares it (no cracks); an edge-ownership rule then gives such a ray to exactly one of the
    /// neighbours (no double hits), whatever their winding. A
    /// degenerate (zero-area) triangle has `U + V + W == 0` and is never hit; no division by zero
    /// happens before that check, so no NaN leaves this function.
    #[inline]
    pub fn intersect_watertight(&self, ray: &Ray, t_max: Real) -> Option<PrimHit> {
        let (kx, ky, kz) = (ray.kx, ray.ky, ray.kz);
        // Arrays, so that the permutation indexes memory directly (a `Vec3` index is a branch
        // per access); the arithmetic is the same.
        let a = (self.v[0] - ray.origin).to_array();
        let b = (self.v[1] - ray.origin).to_array();
        let c = (self.v[2] - ray.origin).to_array();
        let ax = a[kx] - ray.sx * a[kz];
        let ay = a[ky] - ray.sy * a[kz];
        let bx = b[kx] - ray.sx * b[kz];
        let by = b[ky] - ray.sy * b[kz];
        let cx = c[kx] - ray.sx * c[kz];
        let cy = c[ky] - ray.sy * c[kz];
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        // (In the f64 build the recomputation would repeat the same arithmetic: skipped.)
        if Real::MANTISSA_DIGITS < f64::MANTISSA_DIGITS && (u == 0.0 || v == 0.0 || w == 0.0) {
            let (ax, ay, bx, by, cx, cy) = (
                widen(ax),
                widen(ay),
                widen(bx),
                widen(by),
                widen(cx),
                widen(cy),
            );
            u = (cx * by - cy * bx) as Real;
            v = (ax * cy - ay * cx) as Real;
            w = (bx * ay - by * ax) as Real;
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        // On an edge (an edge function exactly zero): a tie-break in the style of the top-left
        // rule of rasterisers gives the edge to exactly one of the two triangles sharing it,
        // whatever their winding, so rays through edges and vertices hit one neighbour only.
        if u == 0.0 || v == 0.0 || w == 0.0 {
            let s = det.signum();
            if (u == 0.0 && !owns_edge(cx - bx, cy - by, s))
                || (v == 0.0 && !owns_edge(ax - cx, ay - cy, s))
                || (w == 0.0 && !owns_edge(bx - ax, by - ay, s))
            {
                return None;
            }
        }
        let az = ray.sz * a[kz];
        let bz = ray.sz * b[kz];
        let cz = ray.sz * c[kz];
        let t_scaled = u * az + v * bz + w * cz;
        let inv_det = 1.0 / det;
        let t = self.plane_distance(ray, t_scaled * inv_det);
        // NaN fails both comparisons: it is a miss.
        if !(t > 0.0 && t <= t_max) {
            return None;
        }
        Some(PrimHit {
            t,
            u: v * inv_det,
            v: w * inv_det,
        })
    }

    /// The triangle's plane in f64: the normal `n = (v1 - v0) x (v2 - v0)` and `n . v0`, for
    /// [`Triangle::plane_distance`]. From f32 vertices each difference and each product of the
    /// cross product is exact, so each component of `n` is rounded once: accurate even for
    /// slivers, whose f32 normal is not.
    #[inline]
    pub(super) fn wide_plane(&self) -> ([f64; 3], f64) {
        let [p, q, r] = self.v.map(|v| v.to_array().map(widen));
        let e1 = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
        let e2 = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        (n, n[0] * p[0] + n[1] * p[1] + n[2] * p[2])
    }

    /// The distance along `ray` to the triangle's plane, `(n . v0 - n . o) / (n . d)` in f64,
    /// rounded once to f32; NaN (a miss) where that is not finite: a degenerate triangle whose
    /// f32 edge functions did not cancel exactly, or a ray parallel to the plane. `sheared`, the
    /// watertight test's own distance, is kept in the f64 build.
    ///
    /// Why: the watertight test decides hit or miss robustly, but its distance
    /// `(U z0 + V z1 + W z2) / (U + V + W)` is only as good as the edge functions, and those
    /// cancel on slivers and at grazing angles. There its f32 distance can fall 1e-4 of `t`
    /// short of the plane, more than the traversal's margin (`REL_TOL` in accel), and a tree,
    /// which clips the ray to the triangle's cells, would then disagree with brute force. The plane's
    /// f64 distance is good to far less than that margin: `n . v0` and `n . o` are each within
    /// 2^-53 of their magnitude, which is small beside the f32 tolerance of the ray's
    /// coordinates. (Ray Tracing Gems, ch. 6, makes the same point for the hit point, which
    /// `shade` computes from the barycentrics for that reason.) In the f64 build the same
    /// computation would add no precision.
    #[inline]
    fn plane_distance(&self, ray: &Ray, sheared: Real) -> Real {
        if !REFINE_IN_F64 {
            return sheared;
        }
        let (n, n_v0) = self.wide_plane();
        let o = ray.origin.to_array().map(widen);
        let d = ray.dir.to_array().map(widen);
        let n_o = n[0] * o[0] + n[1] * o[1] + n[2] * o[2];
        let n_d = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
        let t_wide = (n_v0 - n_o) / n_d;
        let t = t_wide as Real;
        if !(t.abs() < Real::INFINITY) {
            return Real::NAN;
        }
        // The plane's point must lie in the triangle's box; else the ray grazes past an edge
        // that the f32 test let it through, and the sheared distance, whose point is a blend
        // of the vertices, is the one the trees' cells agree with. Where the two distances
        // agree (nearly every hit) the point is as good as the blend's: no box to check.
        if (t - sheared).abs() <= AGREE * t.abs() {
            return t;
        }
        let (lo, hi) = self.wide_box();
        let inside = (0..3).all(|k| {
            let x = o[k] + d[k] * t_wide;
            lo[k] <= x && x <= hi[k]
        });
        if inside {
            t
        } else {
            sheared
        }
    }

    /// The triangle's box in f64 (exact: its vertices' coordinates).
    #[inline]
    pub(super) fn wide_box(&self) -> ([f64; 3], [f64; 3]) {
        let b = self.bounds();
        (b.min.to_array().map(widen), b.max.to_array().map(widen))
    }

    /// Bounds of the triangle clipped to `cell` ("perfect splits", Wald & Havran 2006), rounded
    /// outward so that they never cut the true triangle out.
    pub fn clip_to(&self, cell: &Aabb) -> Aabb {
        let tight = self.bounds().intersection(*cell);
        if tight.is_empty() {
            return Aabb::EMPTY;
        }
        if self.v.iter().all(|&p| cell.contains(p)) {
            return tight;
        }
        // Clip against a slightly widened cell so that rounding in the interpolation cannot lose
        // a sliver that touches the cell; the result is then cut back to the tight box.
        match clip_polygon_bounds(&self.v, &widen_by_ulps(*cell)) {
            None => Aabb::EMPTY,
            Some(b) => widen_by_ulps(b).intersection(tight),
        }
    }

    /// Bounds of the triangle's parts in both halves of `cell` split at `pos` on axis `k`,
    /// given `bounds`, conservative bounds of its part in `cell` (a build's straddler): the
    /// triangle itself is cut at the plane (three vertices, at most two crossing points) and
    /// each side's bounds, widened for rounding, are cut to `bounds` and the half.
    ///
    /// Why not clip the triangle to the cell first, as [`Triangle::clip_to`] does: that
    /// Sutherland-Hodgman pass over up to six planes costs a quarter of the kd build's
    /// instructions. Cutting at the one plane and keeping the parent's bounds gives each half
    /// the intersection, over the planes it was split at, of the bounds of the triangle's part
    /// beyond each; that is looser than the clipped part's bounds only where the triangle
    /// leaves the cell on other axes. On the paper's tree: 0.15 % more leaf references, the
    /// SAH cost within 3e-5, no more intersection tests, 12 % less build time.
    pub fn split_to(&self, bounds: &Aabb, cell: &Aabb, k: usize, pos: Real) -> (Aabb, Aabb) {
        let (below, above) = cell.split_at(k, pos);
        let (tight_below, tight_above) = (
            Growing::of(bounds).within(&below),
            Growing::of(bounds).within(&above),
        );
        if tight_below.is_empty() || tight_above.is_empty() {
            // Not a straddler after all: at most one half holds it.
            return (tight_below, tight_above);
        }
        // The plane moved out as `widen_by_ulps` moves each half's far face.
        let pad = |x: Real, y: Real| larger(x.abs(), y.abs()) * WIDEN + Real::MIN_POSITIVE;
        let (b, a) = split_polygon_bounds(
            &self.v,
            k,
            below.max[k] + pad(below.min[k], below.max[k]),
            above.min[k] - pad(above.min[k], above.max[k]),
        );
        (
            b.widened_within(&tight_below),
            a.widened_within(&tight_above),
        )
    }
}

/// The bounds of the parts of the convex polygon `poly` with `p[k] <= below` and with
/// `p[k] >= above`: one Sutherland-Hodgman step per side, in one pass, that keeps only the
/// bounds. A crossing point keeps its computed `k` coordinate (not pinned to the plane): the
/// caller widens the bounds and cuts them to the half anyway. The points are finite, so the
/// bounds grow by plain compares (`Vec3::min`'s NaN rules cost more than the rest of the cut).
fn split_polygon_bounds(poly: &[Vec3], k: usize, below: Real, above: Real) -> (Growing, Growing) {
    let (mut lower, mut upper) = (Growing::EMPTY, Growing::EMPTY);
    let mut p = poly[poly.len() - 1];
    let mut pk = p[k];
    for &q in poly {
        let qk = q[k];
        if (pk <= below) != (qk <= below) {
            lower.grow(p + (q - p) * ((below - pk) / (qk - pk)));
        }
        if qk <= below {
            lower.grow(q);
        }
        if (pk >= above) != (qk >= above) {
            upper.grow(p + (q - p) * ((above - pk) / (qk - pk)));
        }
        if qk >= above {
            upper.grow(q);
        }
        (p, pk) = (q, qk);
    }
    (lower, upper)
}

/// The larger of two numbers that are not NaN, by one compare (`f32::max` also handles NaN).
#[inline(always)]
fn larger(x: Real, y: Real) -> Real {
    if x > y {
        x
    } else {
        y
    }
}

/// The smaller of two numbers that are not NaN, by one compare.
#[inline(always)]
fn smaller(x: Real, y: Real) -> Real {
    if x < y {
        x
    } else {
        y
    }
}

/// The relative pad of [`widen_by_ulps`].
const WIDEN: Real = 8.0 * Real::EPSILON;

/// Bounds of finite points (or of boxes of them), grown and cut by compares: the build's
/// straddler split, where [`Aabb`]'s NaN-safe `min` and `max` cost more than the rest.
struct Growing {
    min: [Real; 3],
    max: [Real; 3],
}

impl Growing {
    const EMPTY: Growing = Growing {
        min: [Real::INFINITY; 3],
        max: [Real::NEG_INFINITY; 3],
    };

    #[inline(always)]
    fn of(b: &Aabb) -> Self {
        Growing {
            min: b.min.to_array(),
            max: b.max.to_array(),
        }
    }

    #[inline(always)]
    fn grow(&mut self, p: Vec3) {
        for (a, x) in p.to_array().into_iter().enumerate() {
            self.min[a] = smaller(x, self.min[a]);
            self.max[a] = larger(x, self.max[a]);
        }
    }

    /// `Aabb::intersection` with `cell`.
    #[inline(always)]
    fn within(mut self, cell: &Aabb) -> Aabb {
        for a in 0..3 {
            self.min[a] = larger(self.min[a], cell.min[a]);
            self.max[a] = smaller(self.max[a], cell.max[a]);
        }
        Aabb::new(Vec3::from_array(self.min), Vec3::from_array(self.max))
    }

    /// `widen_by_ulps(self).intersection(*tight)`, or empty when no point was added.
    #[inline(always)]
    fn widened_within(mut self, tight: &Aabb) -> Aabb {
        if !(self.min[0] <= self.max[0]) {
            return Aabb::EMPTY;
        }
        for a in 0..3 {
            let pad = larger(self.min[a].abs(), self.max[a].abs()) * WIDEN + Real::MIN_POSITIVE;
            self.min[a] -= pad;
            self.max[a] += pad;
        }
        self.within(tight)
    }
}

/// Whether a triangle owns the edge with 2D (sheared) direction `(ex, ey)`, given the sign of its
/// determinant. Flipping the edge or the orientation flips the answer, so of two triangles that
/// share an edge exactly one owns it.
#[inline]
fn owns_edge(ex: Real, ey: Real, sign: Real) -> bool {
    let (ex, ey) = (ex * sign, ey * sign);
    ey > 0.0 || (ey == 0.0 && ex > 0.0)
}

/// Moves each bound outward by a few units in the last place of the box's magnitude, covering the
/// rounding of the clipping interpolation.
fn widen_by_ulps(b: Aabb) -> Aabb {
    let mag = b.min.abs().max(b.max.abs());
    let pad = mag * WIDEN + Vec3::splat(Real::MIN_POSITIVE);
    Aabb::new(b.min - pad, b.max + pad)
}

/// Sutherland-Hodgman clipping of a convex polygon against the six planes of `cell`; returns the
/// bounds of what is left, or `None` when nothing is.
pub fn clip_polygon_bounds(poly: &[Vec3], cell: &Aabb) -> Option<Aabb> {
    let mut buf = [[Vec3::ZERO; CLIP_CAP]; 2];
    clip_polygon(poly, cell, &mut buf).map(|p| Aabb::from_points(p.iter().copied()))
}

/// Room for a clipped polygon: a triangle clipped by 6 planes has at most 9 vertices.
const CLIP_CAP: usize = 16;

/// Sutherland-Hodgman clipping of a convex polygon against the six planes of `cell`, in the
/// two buffers of `buf`; returns what is left, or `None` when nothing is.
fn clip_polygon<'b>(
    poly: &'b [Vec3],
    cell: &Aabb,
    buf: &'b mut [[Vec3; CLIP_CAP]; 2],
) -> Option<&'b [Vec3]> {
    let mut n = poly.len().min(CLIP_CAP);
    buf[0][..n].copy_from_slice(&poly[..n]);
    let mut cur = 0;
    let extent = Aabb::from_points(poly[..n].iter().copied());
    for axis in 0..3 {
        for (bound, keep_below) in [(cell.min[axis], false), (cell.max[axis], true)] {
            // A plane that does not cut the polygon's bounds leaves it whole (the common case
            // in a kd build: a straddler crosses one or two of its cell's planes).
            let whole = if keep_below {
                extent.max[axis] <= bound
            } else {
                extent.min[axis] >= bound
            };
            if whole {
                continue;
            }
            let inside = |p: Vec3| {
                if keep_below {
                    p[axis] <= bound
                } else {
                    p[axis] >= bound
                }
            };
            let (src, dst) = if cur == 0 {
                let (a, b) = buf.split_at_mut(1);
                (&a[0], &mut b[0])
            } else {
                let (a, b) = buf.split_at_mut(1);
                (&b[0], &mut a[0])
            };
            let mut m = 0;
            let mut p = src[n - 1];
            let mut pin = inside(p);
            for &q in &src[..n] {
                let qin = inside(q);
                if pin != qin && m < CLIP_CAP {
                    let s = (bound - p[axis]) / (q[axis] - p[axis]);
                    let mut x = p + (q - p) * s;
                    x[axis] = bound;
                    dst[m] = x;
                    m += 1;
                }
                if qin && m < CLIP_CAP {
                    dst[m] = q;
                    m += 1;
                }
                (p, pin) = (q, qin);
            }
            n = m;
            if n == 0 {
                return None;
            }
            cur = 1 - cur;
        }
    }
    Some(&buf[cur][..n])
}

impl Primitive for Triangle {
    #[inline]
    fn bounds(&self) -> Aabb {
        Aabb::from_points(self.v)
    }

    fn clipped_bounds(&self, cell: &Aabb) -> Aabb {
        self.clip_to(cell)
    }

    fn split_bounds(&self, bounds: &Aabb, cell: &Aabb, k: usize, pos: Real) -> (Aabb, Aabb) {
        self.split_to(bounds, cell, k, pos)
    }

    #[inline]
    fn intersect(&self, ray: &Ray, t_max: Real) -> Option<PrimHit> {
        self.intersect_watertight(ray, t_max)
    }
}

/// Whether the distance is recomputed in f64 (the f32 build; in the f64 build it would be the
/// same arithmetic).
pub(super) const REFINE_IN_F64: bool = Real::MANTISSA_DIGITS < f64::MANTISSA_DIGITS;

/// Relative difference within which the plane's and the sheared distance of a hit agree, so
/// that the plane's point needs no check against the triangle's box: far below the trees'
/// margins (8 epsilons of `t`).
pub(super) const AGREE: Real = 4.0 * Real::EPSILON;

/// A coordinate in f64 for the exact-zero fallback (a no-op cast in the f64 build).
#[inline]
fn widen(x: Real) -> f64 {
    x as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn tri(a: [Real; 3], b: [Real; 3], c: [Real; 3]) -> Triangle {
        Triangle::new(a.into(), b.into(), c.into())
    }

    #[test]
    fn hits_the_inside_and_misses_the_outside() {
        let t = tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let r = Ray::new(Vec3::new(0.25, 0.25, 1.0), Vec3::new(0.0, 0.0, -1.0));
        let h = t.intersect_watertight(&r, Real::INFINITY).unwrap();
        assert_eq!(h.t, 1.0);
        let tol = 8.0 * Real::EPSILON;
        assert!((h.u - 0.25).abs() <= tol && (h.v - 0.25).abs() <= tol);
        // Both sides: the back face is hit too.
        let r = Ray::new(Vec3::new(0.25, 0.25, -1.0), Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(t.intersect_watertight(&r, Real::INFINITY).unwrap().t, 1.0);
        let r = Ray::new(Vec3::new(0.75, 0.75, 1.0), Vec3::new(0.0, 0.0, -1.0));
        assert!(t.intersect_watertight(&r, Real::INFINITY).is_none());
        // Behind the origin and beyond t_max.
        let r = Ray::new(Vec3::new(0.25, 0.25, 1.0), Vec3::new(0.0, 0.0, 1.0));
        assert!(t.intersect_watertight(&r, Real::INFINITY).is_none());
        let r = Ray::new(Vec3::new(0.25, 0.25, 1.0), Vec3::new(0.0, 0.0, -1.0));
        assert!(t.intersect_watertight(&r, 0.5).is_none());
    }

    #[test]
    fn degenerate_triangles_never_hit_and_never_nan() {
        let cases = [
            tri([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
            tri([0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 2.0, 0.0]),
            tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ];
        let dirs = [
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(1.0, 1.0, -1.0),
            Vec3::X,
            Vec3::new(1.0, 1.0, 0.0),
        ];
        for t in cases {
            for d in dirs {
                for o in [
                    Vec3::new(0.5, 0.5, 1.0),
                    Vec3::new(-1.0, -1.0, 0.0),
                    Vec3::new(0.0, 0.0, 1.0),
                ] {
                    let r = Ray::new(o, d);
                    assert!(
                        t.intersect_watertight(&r, Real::INFINITY).is_none(),
                        "{t:?} {o} {d}"
                    );
                }
            }
        }
    }

    /// A fan of triangles around a shared vertex; rays aimed at the vertex, along the shared
    /// edges and at random points must hit exactly one triangle of the fan.
    fn fan(center: Vec3, n: usize, radius: Real, z_wobble: Real) -> Vec<Triangle> {
        let rim: Vec<Vec3> = (0..n)
            .map(|i| {
                let a = i as Real / n as Real * std::f64::consts::TAU as Real;
                center
                    + Vec3::new(
                        a.cos() * radius,
                        a.sin() * radius,
                        (i as Real * 1.7).sin() * z_wobble,
                    )
            })
            .collect();
        (0..n)
            .map(|i| Triangle::new(center, rim[i], rim[(i + 1) % n]))
            .collect()
    }

    fn count_hits(tris: &[Triangle], r: &Ray) -> usize {
        tris.iter()
            .filter(|t| t.intersect_watertight(r, Real::INFINITY).is_some())
            .count()
    }

    #[test]
    fn watertight_through_shared_vertex_and_edges() {
        let center = Vec3::new(0.3, -0.2, 0.1);
        let tris = fan(center, 7, 1.0, 0.3);
        let mut rng = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 40) as Real / (1u64 << 24) as Real
        };
        let mut checked = 0;
        for _ in 0..2000 {
            let o = Vec3::new(next() * 4.0 - 2.0, next() * 4.0 - 2.0, 3.0 + next() * 3.0);
            // Through the shared vertex.
            let r = Ray::new(o, center - o);
            assert_eq!(count_hits(&tris, &r), 1, "vertex ray from {o}");
            // Through a point on a shared edge.
            let e = (next() * 7.0) as usize % 7;
            let s = 0.05 + next() * 0.9;
            let p = center + (tris[e].v[1] - center) * s;
            let r = Ray::new(o, p - o);
            assert_eq!(count_hits(&tris, &r), 1, "edge ray from {o} to {p}");
            checked += 2;
        }
        assert_eq!(checked, 4000);
    }

    proptest! {
        #[test]
        fn watertight_two_triangles_of_a_quad(x in 0.001 as Real..0.999, o in prop::array::uniform3(-3.0 as Real..3.0)) {
            // Two triangles sharing the diagonal of a unit quad in z=0; every ray through a point
            // on the diagonal hits exactly one of them.
            let a = tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]);
            let b = tri([0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]);
            let origin = Vec3::new(o[0], o[1], o[2] + 4.0);
            let p = Vec3::new(x, x, 0.0);
            let r = Ray::new(origin, p - origin);
            prop_assert_eq!(count_hits(&[a, b], &r), 1);
        }

        #[test]
        fn hit_point_lies_on_the_triangle(
            v in prop::array::uniform3(prop::array::uniform3(-10.0 as Real..10.0)),
            o in prop::array::uniform3(-20.0 as Real..20.0),
            d in prop::array::uniform3(-1.0 as Real..1.0),
        ) {
            let t = Triangle::new(v[0].into(), v[1].into(), v[2].into());
            let d = Vec3::from(d);
            prop_assume!(d.length() > 1e-3);
            let r = Ray::new(o.into(), d);
            if let Some(h) = t.intersect_watertight(&r, Real::INFINITY) {
                prop_assert!(h.t.is_finite() && h.t > 0.0);
                prop_assert!(h.u >= 0.0 && h.v >= 0.0 && h.u + h.v <= 1.0 + 100.0 * Real::EPSILON);
                let p = t.v[0] * (1.0 - h.u - h.v) + t.v[1] * h.u + t.v[2] * h.v;
                let q = r.at(h.t);
                let scale = 1.0 + Vec3::from(o).abs().max_element() + 10.0;
                prop_assert!((p - q).length() <= 1e4 * Real::EPSILON * scale, "{} vs {}", p, q);
            }
        }

        #[test]
        fn clipped_bounds_cover_the_clipped_triangle(
            v in prop::array::uniform3(prop::array::uniform3(-10.0 as Real..10.0)),
            lo in prop::array::uniform3(-8.0 as Real..4.0),
            size in prop::array::uniform3(0.0 as Real..6.0),
            s in 0.0 as Real..1.0, r in 0.0 as Real..1.0,
        ) {
            let t = Triangle::new(v[0].into(), v[1].into(), v[2].into());
            let lo = Vec3::from(lo);
            let cell = Aabb::new(lo, lo + Vec3::from(size));
            let clipped = t.clip_to(&cell);
            prop_assert!(clipped.is_empty() || (cell.contains(clipped.min) && cell.contains(clipped.max)));
            // A random point of the triangle that lies inside the cell lies inside the clipped box.
            let (a, b) = if s + r > 1.0 { (1.0 - s, 1.0 - r) } else { (s, r) };
            let p = t.v[0] * (1.0 - a - b) + t.v[1] * a + t.v[2] * b;
            if cell.contains(p) {
                prop_assert!(clipped.contains(p), "{} outside {:?}", p, clipped);
            }
        }

        /// Both halves at once, as a build splits a straddler holding `clip_to`'s bounds in
        /// the cell: each half's bounds lie in the half and in those bounds, hold the
        /// triangle's points there, and, for a triangle inside the cell (where cutting at the
        /// plane is the whole clip), are no larger than `clip_to`'s of the half beyond rounding.
        #[test]
        fn split_bounds_cover_both_halves(
            v in prop::array::uniform3(prop::array::uniform3(-10.0 as Real..10.0)),
            lo in prop::array::uniform3(-8.0 as Real..4.0),
            size in prop::array::uniform3(0.0 as Real..6.0),
            k in 0usize..3, at in 0.0 as Real..1.0,
            points in prop::collection::vec((0.0 as Real..1.0, 0.0 as Real..1.0), 16),
            whole_cell in any::<bool>(),
        ) {
            let t = Triangle::new(v[0].into(), v[1].into(), v[2].into());
            let lo = Vec3::from(lo);
            // Half the cases the triangle's own box, so that it lies inside the cell.
            let cell = if whole_cell { t.bounds() } else { Aabb::new(lo, lo + Vec3::from(size)) };
            let held = t.clip_to(&cell);
            let pos = cell.min[k] + (cell.max[k] - cell.min[k]) * at;
            let (below, above) = t.split_to(&held, &cell, k, pos);
            let (mut below_cell, mut above_cell) = (cell, cell);
            below_cell.max[k] = pos;
            above_cell.min[k] = pos;
            for (half, half_cell) in [(below, below_cell), (above, above_cell)] {
                prop_assert!(half.is_empty() || (half_cell.contains(half.min) && half_cell.contains(half.max)));
                prop_assert!(half.is_empty() || (held.contains(half.min) && held.contains(half.max)));
                for &(s, r) in &points {
                    let (a, b) = if s + r > 1.0 { (1.0 - s, 1.0 - r) } else { (s, r) };
                    let p = t.v[0] * (1.0 - a - b) + t.v[1] * a + t.v[2] * b;
                    if half_cell.contains(p) {
                        prop_assert!(half.contains(p), "{} outside {:?}", p, half);
                    }
                }
                let alone = t.clip_to(&half_cell);
                if whole_cell && !half.is_empty() && !alone.is_empty() {
                    let slack = (cell.max.abs().max(cell.min.abs()) + Vec3::ONE) * (100.0 * Real::EPSILON);
                    prop_assert!(alone.min.cmple(half.min + slack).all() && half.max.cmple(alone.max + slack).all(),
                        "{:?} beyond {:?}", half, alone);
                }
            }
        }
    }

    #[test]
    fn clipping_a_triangle_to_half_its_box() {
        let t = tri([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]);
        let cell = Aabb::new(Vec3::new(1.0, -1.0, -1.0), Vec3::new(3.0, 3.0, 1.0));
        let c = t.clip_to(&cell);
        let tol = 8.0 * Real::EPSILON;
        assert!((c.min.x - 1.0).abs() <= tol && (c.max.x - 2.0).abs() <= 2.0 * tol);
        assert!(
            c.min.y <= 0.0 && (c.max.y - 1.0).abs() <= 10.0 * tol,
            "{c:?}"
        );
        // A cell the triangle's box overlaps but the triangle misses.
        let cell = Aabb::new(Vec3::new(1.5, 1.5, -1.0), Vec3::new(3.0, 3.0, 1.0));
        assert!(t.clip_to(&cell).is_empty());
    }
}
