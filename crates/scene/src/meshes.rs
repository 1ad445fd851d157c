//! Collecting triangles of the OBJ and glTF loaders into few [`Mesh`]es: one open mesh per
//! material and kind (with or without vertex normals, vertex colours, texture coordinates), like
//! the NFF reader.

use crate::Mesh;
use glam::Vec3;
use std::collections::HashMap;

/// The number of vertices one mesh may hold (indices are `u32`).
const MESH_VERTEX_LIMIT: usize = u32::MAX as usize;

/// Is this vertex normal usable for smooth shading? Zero-length (and non-finite) normals are
/// treated as absent: exporters write `vn 0 0 0` where they have none.
pub(crate) fn usable_normal(n: Vec3) -> bool {
    n.is_finite() && n.length_squared() > 0.0
}

/// Per-vertex attributes besides positions and normals, each as many as the positions.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Extra<'a> {
    pub colors: Option<&'a [Vec3]>,
    pub uvs: Option<&'a [[f32; 2]]>,
}

/// Which attributes a mesh holds: smooth (normals), colours, texture coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Kind {
    smooth: bool,
    colors: bool,
    uvs: bool,
}

#[derive(Debug, Default)]
pub(crate) struct MeshSink {
    pub meshes: Vec<Mesh>,
    /// (material, kind) → index of the open mesh in `meshes`.
    open: HashMap<(u32, Kind), usize>,
    /// Some triangle had a vertex normal of zero length and was made flat.
    pub zero_normals: bool,
}

impl MeshSink {
    /// Adds the triangles `tris` (indices into `positions`, all in range: checked by the caller)
    /// with `material`. With `normals` (as many as `positions`), a triangle whose three normals
    /// are usable goes to the smooth mesh of the material, any other to the flat one; only the
    /// vertices the triangles use are copied.
    pub fn add(
        &mut self,
        material: u32,
        positions: &[Vec3],
        normals: Option<&[Vec3]>,
        tris: &[[u32; 3]],
    ) {
        self.add_with(material, positions, normals, Extra::default(), tris);
    }

    /// [`Self::add`] with vertex colours and texture coordinates (each kept when it has as many
    /// entries as `positions`): the triangles go to a mesh that has the same attributes.
    pub fn add_with(
        &mut self,
        material: u32,
        positions: &[Vec3],
        normals: Option<&[Vec3]>,
        extra: Extra<'_>,
        tris: &[[u32; 3]],
    ) {
        let normals = normals.filter(|n| n.len() == positions.len());
        let colors = extra.colors.filter(|c| c.len() == positions.len());
        let uvs = extra.uvs.filter(|c| c.len() == positions.len());
        // Source vertex → index in the smooth [1] or flat [0] target mesh.
        let mut remap: [Vec<u32>; 2] = [Vec::new(), Vec::new()];
        let mut target: [Option<usize>; 2] = [None, None];
        for tri in tris {
            let smooth = match normals {
                Some(n) => {
                    let ok = tri.iter().all(|&i| usable_normal(n[i as usize]));
                    self.zero_normals |= !ok;
                    ok
                }
                None => false,
            };
            let k = usize::from(smooth);
            let mi = match target[k] {
                Some(mi) => mi,
                None => {
                    let kind = Kind {
                        smooth,
                        colors: colors.is_some(),
                        uvs: uvs.is_some(),
                    };
                    let mi = self.open_mesh(material, kind, positions.len());
                    target[k] = Some(mi);
                    remap[k] = vec![u32::MAX; positions.len()];
                    mi
                }
            };
            let mesh = &mut self.meshes[mi];
            let mut out = [0u32; 3];
            for (o, &i) in out.iter_mut().zip(tri) {
                let slot = &mut remap[k][i as usize];
                if *slot == u32::MAX {
                    *slot = mesh.positions.len() as u32; // open_mesh left room for all
                    mesh.positions.push(positions[i as usize].as_dvec3());
                    if let (Some(dst), Some(src)) = (&mut mesh.normals, normals) {
                        dst.push(src[i as usize]);
                    }
                    if let (Some(dst), Some(src)) = (&mut mesh.colors, colors) {
                        dst.push(src[i as usize]);
                    }
                    if let (Some(dst), Some(src)) = (&mut mesh.uvs, uvs) {
                        dst.push(src[i as usize]);
                    }
                }
                *o = *slot;
            }
            mesh.triangles.push(out);
        }
    }

    /// The open mesh of (material, kind) with room for `vertices` more, created when needed.
    fn open_mesh(&mut self, material: u32, kind: Kind, vertices: usize) -> usize {
        if let Some(&mi) = self.open.get(&(material, kind)) {
            if self.meshes[mi].positions.len() + vertices <= MESH_VERTEX_LIMIT {
                return mi;
            }
        }
        self.meshes.push(Mesh {
            positions: Vec::new(),
            normals: kind.smooth.then(Vec::new),
            colors: kind.colors.then(Vec::new),
            uvs: kind.uvs.then(Vec::new),
            triangles: Vec::new(),
            material,
        });
        let mi = self.meshes.len() - 1;
        self.open.insert((material, kind), mi);
        mi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_by_material_and_kind_and_copies_used_vertices() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z, Vec3::ONE];
        let n = [Vec3::Z, Vec3::Z, Vec3::Z, Vec3::ZERO, Vec3::Z];
        let mut s = MeshSink::default();
        s.add(0, &p, Some(&n), &[[0, 1, 2], [1, 2, 3]]);
        s.add(0, &p, None, &[[4, 1, 2]]);
        s.add(1, &p, Some(&n), &[[0, 1, 4]]);
        assert!(s.zero_normals);
        assert_eq!(s.meshes.len(), 3);
        let smooth = &s.meshes[0];
        assert_eq!(smooth.normals.as_ref().unwrap().len(), 3);
        assert_eq!(smooth.triangles, vec![[0, 1, 2]]);
        let flat = &s.meshes[1];
        assert!(flat.normals.is_none());
        // Each call copies the vertices it uses (calls do not share source arrays).
        assert_eq!(
            flat.positions,
            vec![
                glam::DVec3::X,
                glam::DVec3::Y,
                glam::DVec3::Z,
                glam::DVec3::ONE,
                glam::DVec3::X,
                glam::DVec3::Y
            ]
        );
        assert_eq!(flat.triangles, vec![[0, 1, 2], [3, 4, 5]]);
        assert_eq!(s.meshes[2].material, 1);
    }
}
