//! Polygon patches and cones: `p` and `pp` fan-triangulated into the open mesh of the current
//! material and kind, `c` tessellated into a strip of [`CONE_SEGMENTS`](super::CONE_SEGMENTS)
//! quads.

use super::reader::{Stmt, What};
use super::{Parser, CONE_SEGMENTS, MESH_VERTEX_LIMIT, WARN_ZERO_NORMALS};
use crate::{LoadError, Mesh};
use glam::{DVec3, Vec3};

impl Parser<'_> {
    /// The open mesh of the current material (with or without normals) that can take `vertices`
    /// more vertices, created when needed.
    pub(super) fn mesh_for(&mut self, smooth: bool, vertices: usize) -> usize {
        let material = self.material_index();
        let slot = if smooth {
            self.smooth_mesh
        } else {
            self.flat_mesh
        };
        if let Some(i) = slot {
            if (self.scene.meshes[i].positions.len() + vertices) as u64 <= MESH_VERTEX_LIMIT {
                return i;
            }
        }
        self.scene.meshes.push(Mesh {
            positions: Vec::new(),
            normals: smooth.then(Vec::new),
            colors: None,
            uvs: None,
            triangles: Vec::new(),
            material,
        });
        let i = self.scene.meshes.len() - 1;
        if smooth {
            self.smooth_mesh = Some(i);
        } else {
            self.flat_mesh = Some(i);
        }
        i
    }

    /// `p n` or `pp n` and its vertices, appended to the open mesh as a triangle fan.
    pub(super) fn polygon(&mut self, line: usize, smooth: bool) -> Result<(), LoadError> {
        let stmt = Stmt {
            keyword: if smooth { "pp" } else { "p" },
            line,
        };
        let n = self.r.vertex_count(stmt)?;
        // Each vertex takes at least 3 (or 6) one-character numbers and their separators.
        let fits = self.r.lex.remaining() / if smooth { 12 } else { 6 };
        let reserve = n.min(fits);
        let mi = self.mesh_for(smooth, n);
        let mesh = &mut self.scene.meshes[mi];
        let base = mesh.positions.len() as u32; // mesh_for keeps every index below 2^32
        mesh.positions.reserve(reserve);
        mesh.triangles.reserve(reserve.saturating_sub(2));
        let what_p = What::new("the polygon vertex");
        let what_n = What::new("the polygon vertex normal");
        let mut zero_normal = false;
        match &mut mesh.normals {
            Some(normals) => {
                normals.reserve(reserve);
                for i in 1..=n {
                    mesh.positions.push(self.r.vec3(stmt, what_p.vertex(i, n))?);
                    let nrm = self.r.vec3(stmt, what_n.vertex(i, n))?.as_vec3();
                    zero_normal |= nrm == Vec3::ZERO;
                    normals.push(nrm);
                }
            }
            None => {
                for i in 1..=n {
                    mesh.positions.push(self.r.vec3(stmt, what_p.vertex(i, n))?);
                }
            }
        }
        mesh.triangles
            .extend((1..n as u32 - 1).map(|k| [base, base + k, base + k + 1]));
        if zero_normal {
            self.warn(WARN_ZERO_NORMALS);
        }
        Ok(())
    }

    /// `c`: an open cone (or cylinder) from a base circle to an apex circle, tessellated into
    /// [`CONE_SEGMENTS`] segments with smooth normals.
    ///
    /// The surface point at angle θ and height t is `B + t (A - B) + r(t) e(θ)`, with `e(θ)` the
    /// unit radial direction and `r` linear from `rb` to `ra`; its normal is
    /// `h e(θ) + (rb - ra) d` (normalised), `h` the axis length and `d` the axis direction.
    /// At a pointed end (radius 0) each segment gets its own tip vertex whose normal is that of
    /// the segment's middle, so the tip shades smoothly. Positions in f64, normals stored in f32.
    pub(super) fn cone(&mut self, line: usize) -> Result<(), LoadError> {
        const S: usize = CONE_SEGMENTS as usize;
        let stmt = Stmt { keyword: "c", line };
        let base = self.r.vec3(stmt, What::new("the cone base centre"))?;
        let rb = self
            .r
            .number(stmt, What::new("the cone base radius"))?
            .abs();
        let apex = self.r.vec3(stmt, What::new("the cone apex centre"))?;
        let ra = self
            .r
            .number(stmt, What::new("the cone apex radius"))?
            .abs();
        if rb == 0.0 && ra == 0.0 {
            return Err(self.r.error(
                line,
                "expected a non-zero radius at the cone base or apex, found 0 at both".to_owned(),
            ));
        }
        let (b, a) = (base, apex);
        let axis = a - b;
        let h = axis.length();
        if h == 0.0 {
            return Err(self.r.error(
                line,
                "expected distinct cone base and apex centres, found the same point".to_owned(),
            ));
        }
        let d = axis / h;
        let u = d.any_orthonormal_vector();
        let v = d.cross(u); // (u, v, d) is right-handed: the ring runs counter-clockwise about d
        let slant = h.hypot(rb - ra);
        let (cos_a, sin_a) = (h / slant, (rb - ra) / slant);
        let radial = |k: f64| {
            let t = std::f64::consts::TAU * k / S as f64;
            u * t.cos() + v * t.sin()
        };
        // Vertices 0..S: the base ring (or tips); S..2S: the apex ring (or tips).
        let mut pos = [DVec3::ZERO; 2 * S];
        let mut nrm = [Vec3::ZERO; 2 * S];
        for (end, (centre, r)) in [(b, rb), (a, ra)].into_iter().enumerate() {
            for j in 0..S {
                let e = radial(j as f64 + if r == 0.0 { 0.5 } else { 0.0 });
                pos[end * S + j] = centre + e * r;
                nrm[end * S + j] = (e * cos_a + d * sin_a).as_vec3();
            }
        }
        if !pos.iter().all(|p| p.is_finite()) {
            return Err(self.r.error(
                line,
                "expected a cone with finite coordinates, found coordinates that overflow"
                    .to_owned(),
            ));
        }
        let mi = self.mesh_for(true, 2 * S);
        let mesh = &mut self.scene.meshes[mi];
        let first = mesh.positions.len() as u32;
        mesh.positions.extend_from_slice(&pos);
        if let Some(normals) = &mut mesh.normals {
            normals.extend_from_slice(&nrm);
        }
        let s = S as u32;
        for j in 0..s {
            let j1 = (j + 1) % s;
            let (b0, b1, t0, t1) = (first + j, first + j1, first + s + j, first + s + j1);
            if rb > 0.0 && ra > 0.0 {
                mesh.triangles.push([b0, b1, t1]);
                mesh.triangles.push([b0, t1, t0]);
            } else if ra == 0.0 {
                mesh.triangles.push([b0, b1, t0]); // t0: the tip over the segment j..j+1
            } else {
                mesh.triangles.push([b0, t1, t0]); // b0: the tip under the segment j..j+1
            }
        }
        Ok(())
    }
}
