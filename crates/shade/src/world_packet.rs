//! The [`World`]'s packet kernels: the surface frames of a ray packet's hits, four lanes at a
//! time, each lane [`World::surface`]'s frame bit for bit (see `world.rs` for the scalar one).

use super::acc::{LaneMask, LANES};
use super::geo::{
    lane_vec3s, normalize_or_lanes, normalize_or_zero_lanes, vec3_lanes, Hit, Lanes, RayPacket,
    Vec3, HIT_POINT_REL_ERROR,
};
use super::{SurfacePoint, World};

impl World {
    /// [`World::surface`] for each lane of a packet that has a hit: the lanes that hit
    /// triangles four at a time, with `surface`'s operations lane by lane (glam's blends,
    /// cross product, normalisations and flips spelled out), so the same points bit for bit;
    /// sphere hits one by one. The normalisations, square roots and divisions in a chain, are
    /// most of a hit's shading cost, and four lanes take the time of one.
    pub fn surface_lanes(
        &self,
        packet: &RayPacket,
        hits: &[Option<Hit>; LANES],
    ) -> [Option<SurfacePoint>; LANES] {
        let t_count = self.triangles.len() as u32;
        let mut out = [None; LANES];
        let mut tri_lanes: LaneMask = 0;
        for (l, hit) in hits.iter().enumerate() {
            match hit {
                Some(h) if h.prim < t_count => tri_lanes |= 1 << l,
                Some(h) => out[l] = Some(self.surface(&packet.ray(l), h)),
                None => {}
            }
        }
        let Some(first) = (0..LANES).find(|&l| tri_lanes >> l & 1 != 0) else {
            return out;
        };
        // Lanes without a triangle hit repeat the first one's (computed, never used).
        let hit: [Hit; LANES] = std::array::from_fn(|l| {
            hits[l]
                .filter(|_| tri_lanes >> l & 1 != 0)
                .unwrap_or_else(|| hits[first].unwrap())
        });
        let tri = hit.map(|h| &self.triangles[h.prim as usize]);
        let [v0, v1, v2] = [0, 1, 2].map(|i| vec3_lanes(tri.map(|t| t.v[i])));
        let (u, v) = (
            Lanes::from_array(hit.map(|h| h.u)),
            Lanes::from_array(hit.map(|h| h.v)),
        );
        let w0 = (Lanes::splat(1.0) - u) - v;
        let blend = |a: &[Lanes; 3], b: &[Lanes; 3], c: &[Lanes; 3]| {
            [0, 1, 2].map(|k| (a[k] * w0 + b[k] * u) + c[k] * v)
        };
        let position = blend(&v0, &v1, &v2);
        // `v0.abs().max(v1.abs()).max(v2.abs()).max_element()`.
        let m = [0, 1, 2].map(|k| v0[k].abs().max(v1[k].abs()).max(v2[k].abs()));
        let magnitude = m[0].max(m[1].max(m[2]));
        // `(v1 - v0).cross(v2 - v0)`, then `normalize_or_zero`.
        let (e1, e2) = (
            [0, 1, 2].map(|k| v1[k] - v0[k]),
            [0, 1, 2].map(|k| v2[k] - v0[k]),
        );
        let cross = [
            e1[1] * e2[2] - e2[1] * e1[2],
            e1[2] * e2[0] - e2[2] * e1[0],
            e1[0] * e2[1] - e2[0] * e1[1],
        ];
        let mut ng = normalize_or_zero_lanes(cross);
        let smooth: [Option<&[Vec3; 3]>; LANES] =
            std::array::from_fn(|l| self.vertex_normals(hit[l].prim));
        let mut n = if smooth.iter().any(Option::is_some) {
            let vn = |i: usize| vec3_lanes(smooth.map(|vn| vn.map_or(Vec3::ZERO, |vn| vn[i])));
            let blended = normalize_or_lanes(blend(&vn(0), &vn(1), &vn(2)), ng);
            let is_smooth = (0..LANES).fold(0, |m, l| m | (smooth[l].is_some() as LaneMask) << l);
            [0, 1, 2].map(|k| Lanes::select(is_smooth, blended[k], ng[k]))
        } else {
            ng
        };
        let dot = |x: &[Lanes; 3], y: &[Lanes; 3]| (x[0] * y[0] + x[1] * y[1]) + x[2] * y[2];
        let neg =
            |x: &[Lanes; 3], m: LaneMask| x.map(|c| Lanes::select(m, Lanes::splat(-1.0) * c, c));
        let dir = packet.dir;
        let zero = Lanes::splat(0.0);
        ng = neg(&ng, zero.lt(dot(&ng, &dir)));
        n = neg(&n, dot(&n, &ng).lt(zero));
        let error = Lanes::splat(HIT_POINT_REL_ERROR) * magnitude;
        let (position, ng, n, error) = (
            lane_vec3s(position),
            lane_vec3s(ng),
            lane_vec3s(n),
            error.to_array(),
        );
        for (l, o) in out.iter_mut().enumerate() {
            if tri_lanes >> l & 1 != 0 {
                let material = self.material_of(hit[l].prim);
                *o = Some(SurfacePoint {
                    position: position[l],
                    position_error: error[l],
                    geometric_normal: ng[l],
                    shading_normal: n[l],
                    material,
                    base_color: self.base_color(material, &hit[l]),
                });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::acc::PrimitiveSet;
    use super::super::geo::{Ray, Real};
    use super::*;
    use crate::Color;
    use glam::DVec3;
    use scene::{Material, Mesh, Scene, SphereDesc};

    /// The default material and a red one.
    fn two_materials() -> Vec<Material> {
        vec![
            Material::default(),
            Material {
                color: Color::X,
                ..Material::default()
            },
        ]
    }

    /// Four lanes of hits on smooth and flat triangles and on spheres, seen from both sides,
    /// with lanes left empty: `surface_lanes` gives each lane `surface`'s frame, bit for bit.
    #[test]
    fn surface_lanes_are_surface_lane_by_lane() {
        let mut rng = 0x2545_F491_4F6C_DD1Du64;
        let mut next = move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 40) as f64 / (1u64 << 24) as f64 * 2.0 - 1.0
        };
        let mut mesh = |smooth: bool, offset: f64| {
            let positions: Vec<DVec3> = (0..12)
                .map(|_| DVec3::new(next() + offset, next(), next() * 0.3))
                .collect();
            let normals = smooth.then(|| {
                (0..12)
                    .map(|_| Color::new(next() as f32, next() as f32, 1.0 + next() as f32))
                    .collect()
            });
            Mesh {
                positions,
                normals,
                colors: None,
                uvs: None,
                triangles: (0..10).map(|i| [i, i + 1, i + 2]).collect(),
                material: (offset > 0.0) as u32,
            }
        };
        let meshes = vec![mesh(true, -2.0), mesh(false, 2.0)];
        let scene = Scene {
            materials: two_materials(),
            meshes,
            spheres: vec![SphereDesc {
                center: DVec3::new(0.0, 0.0, 0.5),
                radius: 0.4,
                material: 1,
            }],
            ..Scene::default()
        };
        let w = World::new(&scene).unwrap();
        let n = w.len() as u32;
        let mut checked = 0;
        for round in 0..400 {
            let rays: [Ray; LANES] = std::array::from_fn(|_| {
                let from = Vec3::new(
                    next() as Real * 6.0,
                    next() as Real * 3.0,
                    4.0 * next().signum() as Real,
                );
                // Toward a point of a primitive: a triangle's inside, or the sphere's centre.
                let i = ((next() + 1.0) * 0.5 * f64::from(n)) as usize % n as usize;
                let to = match w.triangles().get(i) {
                    Some(t) => (t.v[0] + t.v[1] + t.v[2] * 2.0) * 0.25,
                    None => w.spheres()[0].center,
                };
                Ray::new(from, to - from)
            });
            let hits: [Option<Hit>; LANES] = std::array::from_fn(|l| {
                // A lane in four without a hit; the others hit the nearest primitive, if any.
                (l != round % 4)
                    .then(|| {
                        (0..n)
                            .filter_map(|i| w.intersect(i, &rays[l], Real::INFINITY))
                            .min_by(|a, b| a.t.total_cmp(&b.t))
                    })
                    .flatten()
            });
            let got = w.surface_lanes(&RayPacket::new(&rays, 0b1111), &hits);
            for l in 0..LANES {
                let want = hits[l].map(|h| w.surface(&rays[l], &h));
                let bits = |s: Option<SurfacePoint>| {
                    s.map(|s| {
                        (
                            [s.position, s.geometric_normal, s.shading_normal]
                                .map(|v| v.to_array().map(Real::to_bits)),
                            s.position_error.to_bits(),
                            s.material,
                        )
                    })
                };
                assert_eq!(bits(got[l]), bits(want), "round {round}, lane {l}");
                checked += usize::from(want.is_some());
            }
        }
        assert!(checked > 1000, "{checked} hits checked");
    }
}
