//! Mesh primitives: triangle lists, strips and fans (indexed or not) transformed by their
//! node's world matrix, normals by its cofactor matrix, the winding kept under mirroring, into
//! one mesh per material and kind, with their vertex colours (`COLOR_0`) and, for textured
//! materials, the texture coordinates the texture uses; Draco-compressed primitives decoded from
//! their stream.

use super::{
    Loader, WARN_DRACO_ATTRIBUTES, WARN_NOT_TRIANGLES, WARN_NO_POSITIONS, WARN_NO_TEXCOORDS,
    WARN_SKINS, WARN_TRAILING_INDICES,
};
use crate::meshes::Extra;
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
        let texture = self.scene.materials[material as usize].texture;
        if draco.is_some() {
            // The stream holds them, but only positions, normals and faces are decoded: the
            // accessors have no buffer view to read instead.
            let wanted = prim.get(&Semantic::Colors(0)).is_some()
                || texture.is_some_and(|t| prim.get(&Semantic::TexCoords(t.tex_coord)).is_some());
            if wanted {
                self.warn(WARN_DRACO_ATTRIBUTES);
            }
            self.sink.add(material, &out, normals.as_deref(), &tris);
            return Ok(());
        }
        let colors = match prim.get(&Semantic::Colors(0)) {
            Some(ca) => Some(self.colors(&ca, &context, nv)?),
            None => None,
        };
        let uvs = match texture {
            Some(t) => match prim.get(&Semantic::TexCoords(t.tex_coord)) {
                Some(ta) => Some(self.tex_coords(&ta, &context, t.tex_coord, nv)?),
                None => {
                    self.warn(WARN_NO_TEXCOORDS);
                    None
                }
            },
            None => None,
        };
        let extra = Extra {
            colors: colors.as_deref(),
            uvs: uvs.as_deref(),
        };
        self.sink
            .add_with(material, &out, normals.as_deref(), extra, &tris);
        Ok(())
    }

    /// `COLOR_0`: VEC3 or VEC4 (alpha dropped) of floats or normalised unsigned bytes or
    /// shorts, one per vertex, finite.
    fn colors(
        &mut self,
        a: &::gltf::Accessor<'_>,
        context: &str,
        nv: usize,
    ) -> Result<Vec<Vec3>, LoadError> {
        let element = format!("{context} (accessor {})", a.index());
        let n = match a.dimensions() {
            Dimensions::Vec3 => 3,
            Dimensions::Vec4 => 4,
            d => {
                return Err(self.err(
                    element,
                    format!("COLOR_0 must be VEC3 or VEC4, found {d:?}"),
                ))
            }
        };
        let ok_type = match a.data_type() {
            DataType::F32 => true,
            DataType::U8 | DataType::U16 => a.normalized(),
            _ => false,
        };
        if !ok_type {
            return Err(self.err(
                element,
                format!(
                    "COLOR_0 must be floats or normalized unsigned bytes or shorts, found {:?}{}",
                    a.data_type(),
                    if a.normalized() { " (normalized)" } else { "" }
                ),
            ));
        }
        if a.count() != nv {
            return Err(self.err(element, format!("{} colours for {nv} positions", a.count())));
        }
        let c = self.components(a, context)?;
        let v: Vec<Vec3> = c
            .chunks_exact(n)
            .map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32))
            .collect();
        if let Some(i) = v.iter().position(|c| !c.is_finite()) {
            return Err(self.err(
                format!("{element} vertex {i}"),
                format!("COLOR_0 {} is not finite", v[i]),
            ));
        }
        Ok(v)
    }

    /// `TEXCOORD_set`: VEC2 of floats or normalised unsigned bytes or shorts, one per vertex;
    /// coordinates that are not finite become 0.
    fn tex_coords(
        &mut self,
        a: &::gltf::Accessor<'_>,
        context: &str,
        set: u32,
        nv: usize,
    ) -> Result<Vec<[f32; 2]>, LoadError> {
        let element = format!("{context} (accessor {})", a.index());
        let ok_type = match a.data_type() {
            DataType::F32 => true,
            DataType::U8 | DataType::U16 => a.normalized(),
            _ => false,
        };
        if a.dimensions() != Dimensions::Vec2 || !ok_type {
            return Err(self.err(
                element,
                format!(
                    "TEXCOORD_{set} must be VEC2 floats or normalized unsigned bytes or shorts, \
                     found {:?} {:?}",
                    a.dimensions(),
                    a.data_type()
                ),
            ));
        }
        if a.count() != nv {
            return Err(self.err(
                element,
                format!("{} texture coordinates for {nv} positions", a.count()),
            ));
        }
        let c = self.components(a, context)?;
        let finite = |x: f64| if x.is_finite() { x as f32 } else { 0.0 };
        Ok(c.chunks_exact(2)
            .map(|c| [finite(c[0]), finite(c[1])])
            .collect())
    }
}
