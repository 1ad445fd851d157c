//! Mesh primitives: triangle lists, strips and fans (indexed or not) transformed by their
//! node's world matrix, normals by its cofactor matrix, the winding kept under mirroring, into
//! one mesh per material and kind; Draco-compressed primitives decoded from their stream.

use super::{Loader, WARN_NOT_TRIANGLES, WARN_NO_POSITIONS, WARN_SKINS, WARN_TRAILING_INDICES};
use crate::LoadError;
use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::mesh::{Mode, Semantic};
use glam::{DMat3, DMat4, Vec3};

impl<'a> Loader<'a> {
    pub(super) fn primitive(
        &mut self,
        node: usize,
        world: &DMat4,
        mesh: &::gltf::Mesh<'_>,
        prim: &::gltf::Primitive<'_>,
    ) -> Result<(), LoadError> {
        let context = format!("mesh {} primitive {}", mesh.index(), prim.index());
        let mode = prim.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            self.warn(WARN_NOT_TRIANGLES);
            return Ok(());
        }
        if prim.morph_targets().len() > 0 {
            self.warn(WARN_SKINS);
        }
        let Some(pa) = prim.get(&Semantic::Positions) else {
            self.warn(WARN_NO_POSITIONS);
            return Ok(());
        };
        // A Draco primitive's attributes and triangles come from its decoded stream.
        let mut draco = self.draco(mesh.index(), prim, &context)?;
        let positions = match draco.as_mut() {
            Some(d) => std::mem::take(&mut d.positions),
            None => self.vec3s(&pa, &context, "POSITION")?,
        };
        let nv = positions.len();
        if u32::try_from(nv).is_err() {
            return Err(self.err(
                format!("{context} (accessor {})", pa.index()),
                format!("{nv} vertices: more than a mesh may hold"),
            ));
        }
        let normals = match prim.get(&Semantic::Normals).filter(|_| draco.is_none()) {
            Some(na) => {
                let normals = self.vec3s(&na, &context, "NORMAL")?;
                if normals.len() != nv {
                    return Err(self.err(
                        format!("{context} (accessor {})", na.index()),
                        format!("{} normals for {nv} positions", normals.len()),
                    ));
                }
                Some(normals)
            }
            None => draco.as_mut().and_then(|d| d.normals.take()),
        };
        let indices: Vec<u32> = match prim.indices().filter(|_| draco.is_none()) {
            Some(ia) => {
                let element = format!("{context} (accessor {})", ia.index());
                if ia.dimensions() != Dimensions::Scalar
                    || !matches!(ia.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
                {
                    return Err(self.err(
                        element,
                        format!(
                            "indices must be SCALAR unsigned bytes, shorts or ints, found {:?} {:?}",
                            ia.dimensions(),
                            ia.data_type()
                        ),
                    ));
                }
                let raw = self.components(&ia, &context)?;
                let mut v = Vec::with_capacity(raw.len());
                for (k, &x) in raw.iter().enumerate() {
                    if x >= nv as f64 {
                        return Err(self.err(
                            element,
                            format!("index {x} (entry {k}) is out of range for {nv} vertices"),
                        ));
                    }
                    v.push(x as u32);
                }
                v
            }
            None => match draco.as_mut() {
                Some(d) => std::mem::take(&mut d.indices),
                None => (0..nv as u32).collect(),
            },
        };
        // Draco decodes to a triangle list whatever the mode says.
        let mode = if draco.is_some() {
            Mode::Triangles
        } else {
            mode
        };
        let mut tris: Vec<[u32; 3]> = match mode {
            Mode::TriangleStrip => indices
                .windows(3)
                .enumerate()
                .map(|(k, w)| {
                    if k % 2 == 0 {
                        [w[0], w[1], w[2]]
                    } else {
                        [w[1], w[0], w[2]]
                    }
                })
                .collect(),
            Mode::TriangleFan => match indices.split_first() {
                Some((&first, rest)) => rest.windows(2).map(|w| [first, w[0], w[1]]).collect(),
                None => Vec::new(),
            },
            _ => {
                if !indices.len().is_multiple_of(3) {
                    self.warn(WARN_TRAILING_INDICES);
                }
                indices
                    .chunks_exact(3)
                    .map(|c| [c[0], c[1], c[2]])
                    .collect()
            }
        };
        let m3 = DMat3::from_mat4(*world);
        let det = m3.determinant();
        if det < 0.0 {
            tris.iter_mut().for_each(|t| t.swap(1, 2));
        }
        let mut out = Vec::with_capacity(nv);
        for p in &positions {
            let q = world.transform_point3(*p).as_vec3();
            if !q.is_finite() {
                return Err(self.err(
                    format!("node {node}"),
                    format!("transformed positions of {context} overflow single precision ({q})"),
                ));
            }
            out.push(q);
        }
        let normals = normals.map(|ns| {
            // Cofactor matrix: det × inverse transpose, defined for singular matrices too.
            let (c0, c1, c2) = (m3.x_axis, m3.y_axis, m3.z_axis);
            let cof = DMat3::from_cols(c1.cross(c2), c2.cross(c0), c0.cross(c1));
            let sign = if det < 0.0 { -1.0 } else { 1.0 };
            ns.iter()
                .map(|n| (cof * *n * sign).normalize_or_zero().as_vec3())
                .collect::<Vec<Vec3>>()
        });
        let material = self.material(prim.material());
        self.sink.add(material, &out, normals.as_deref(), &tris);
        Ok(())
    }
}
