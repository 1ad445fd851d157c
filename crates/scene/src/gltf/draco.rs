//! `KHR_draco_mesh_compression`: a primitive's positions, normals and triangles decoded from
//! the Draco bitstream in its buffer view by `draco-core` (a pure-Rust port of Google's Draco
//! decoder), instead of read from its accessors.
//!
//! The extension (Khronos, glTF 2.0 extension registry) maps glTF attribute semantics to Draco
//! attribute unique ids; the accessors keep their count and type but have no buffer view. The
//! compressed bytes come from a buffer view checked like any other; the decoder's own
//! allocation budget refuses counts the stream does not back, and the faces it may produce are
//! capped at the count the indices accessor declares. Errors name the mesh, the primitive and
//! the buffer view.

use super::Loader;
use crate::LoadError;
use ::gltf::json;
use glam::DVec3;

pub(super) const EXTENSION: &str = "KHR_draco_mesh_compression";

/// What a Draco primitive decodes to: positions, normals if asked for, triangle indices.
pub(super) struct Decoded {
    pub positions: Vec<DVec3>,
    pub normals: Option<Vec<DVec3>>,
    pub indices: Vec<u32>,
}

impl<'a> Loader<'a> {
    /// The decoded geometry of primitive `prim` of mesh `m` when it has the Draco extension.
    pub(super) fn draco(
        &mut self,
        m: usize,
        prim: &::gltf::Primitive<'_>,
        context: &str,
    ) -> Result<Option<Decoded>, LoadError> {
        let doc = self.doc;
        let Some(ext) = doc
            .as_json()
            .meshes
            .get(m)
            .and_then(|mesh| mesh.primitives.get(prim.index()))
            .and_then(|p| p.extensions.as_ref())
            .and_then(|e| e.others.get(EXTENSION))
        else {
            return Ok(None);
        };
        let element = format!("{context} ({EXTENSION})");
        let bad = |what: &str| {
            self.err(
                &element,
                format!("the extension's {what} is missing or invalid"),
            )
        };
        let view_index = ext
            .get("bufferView")
            .and_then(json::Value::as_u64)
            .ok_or_else(|| bad("bufferView"))?;
        let attributes = ext
            .get("attributes")
            .and_then(json::Value::as_object)
            .ok_or_else(|| bad("attributes"))?;
        let id_of = |name: &str| -> Result<Option<u32>, LoadError> {
            match attributes.get(name) {
                None => Ok(None),
                Some(v) => v
                    .as_u64()
                    .and_then(|x| u32::try_from(x).ok())
                    .map(Some)
                    .ok_or_else(|| bad(&format!("attributes.{name}"))),
            }
        };
        let Some(position_id) = id_of("POSITION")? else {
            return Err(bad("attributes.POSITION"));
        };
        let normal_id = id_of("NORMAL")?;
        let Some(view) = usize::try_from(view_index)
            .ok()
            .and_then(|i| doc.views().nth(i))
        else {
            return Err(self.err(
                &element,
                format!("buffer view {view_index} is out of range"),
            ));
        };
        let element = format!("{context} ({EXTENSION}, buffer view {view_index})");
        self.load_view(&view, context)?;
        let bytes = self.view_slice(&view)?;
        let mut limits = draco_core::DecodeLimits::default();
        if let Some(ia) = prim.indices() {
            limits.max_faces = limits.max_faces.min((ia.count() / 3) as u64);
        }
        let mut buffer = draco_core::DecoderBuffer::new(bytes).with_limits(limits);
        let mut mesh = draco_core::Mesh::new();
        if let Err(e) = draco_core::MeshDecoder::new().decode(&mut buffer, &mut mesh) {
            return Err(self.err(element, format!("Draco decoding failed: {e}")));
        }
        let n = mesh.num_points();
        if u32::try_from(n).is_err() {
            return Err(self.err(element, format!("{n} points: more than a mesh may hold")));
        }
        let attribute = |id: u32, name: &str| -> Result<Vec<DVec3>, LoadError> {
            let Some(a) = mesh.attribute_by_unique_id(id) else {
                return Err(self.err(
                    &element,
                    format!("the Draco stream has no attribute {id} ({name})"),
                ));
            };
            if a.num_components() < 3 {
                return Err(self.err(
                    &element,
                    format!(
                        "Draco attribute {id} ({name}) has {} components, 3 needed",
                        a.num_components()
                    ),
                ));
            }
            let v: Vec<DVec3> = a
                .read_f32s(n, 3)
                .chunks_exact(3)
                .map(|c| DVec3::new(c[0].into(), c[1].into(), c[2].into()))
                .collect();
            if let Some(i) = v.iter().position(|p| !p.is_finite()) {
                return Err(self.err(
                    &element,
                    format!("decoded {name} {} of point {i} is not finite", v[i]),
                ));
            }
            Ok(v)
        };
        let positions = attribute(position_id, "POSITION")?;
        let normals = match normal_id {
            Some(id) => Some(attribute(id, "NORMAL")?),
            None => None,
        };
        let mut indices = Vec::with_capacity(mesh.num_faces() * 3);
        for (f, face) in mesh.faces().iter().enumerate() {
            for p in face {
                if p.0 as usize >= n {
                    return Err(self.err(
                        &element,
                        format!("decoded face {f} refers to point {}, of {n}", p.0),
                    ));
                }
                indices.push(p.0);
            }
        }
        Ok(Some(Decoded {
            positions,
            normals,
            indices,
        }))
    }
}
