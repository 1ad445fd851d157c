//! The [`World`](super::World)'s side tables of texture coordinates and vertex colours: per
//! triangle three of each, addressed by sorted runs of triangle indices as the smooth normals
//! are, so that a scene without textured or coloured meshes stores nothing (and its shading
//! never looks here), and the base colour at a hit, `material colour × texture(uv) × vertex
//! colour`, interpolated with the hit's barycentrics.

use crate::texture::Textures;
use crate::{Color, WorldError};
use scene::{Material, Mesh};

/// A run of consecutive triangles `first..end` whose entries start at `start` in a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Run {
    first: u32,
    end: u32,
    start: u32,
}

/// Three values per triangle for the triangles of sorted, disjoint runs (merged when adjacent).
#[derive(Clone, Debug)]
struct Table<T> {
    runs: Vec<Run>,
    values: Vec<[T; 3]>,
}

impl<T: Copy> Table<T> {
    fn new() -> Self {
        Table {
            runs: Vec::new(),
            values: Vec::new(),
        }
    }

    /// Appends the triangles `first..first + tris.len()` with per-vertex `values`.
    fn push(&mut self, first: u32, tris: &[[u32; 3]], values: &[T]) {
        if tris.is_empty() {
            return;
        }
        let start = self.values.len() as u32;
        for t in tris {
            // Indices were checked against the positions, which `values` matches in length.
            self.values
                .push(t.map(|i| values[(i as usize).min(values.len() - 1)]));
        }
        let end = first + tris.len() as u32;
        match self.runs.last_mut() {
            Some(last) if last.end == first => last.end = end,
            _ => self.runs.push(Run { first, end, start }),
        }
    }

    #[inline]
    fn get(&self, tri: u32) -> Option<&[T; 3]> {
        let i = self.runs.partition_point(|r| r.end <= tri);
        let run = self.runs.get(i)?;
        (run.first <= tri).then(|| &self.values[(run.start + (tri - run.first)) as usize])
    }

    fn bytes(&self) -> usize {
        self.runs.len() * std::mem::size_of::<Run>()
            + self.values.len() * std::mem::size_of::<[T; 3]>()
    }
}

/// Texture coordinates of triangles with a textured material, vertex colours of triangles of
/// coloured meshes, and the textures.
#[derive(Clone, Debug)]
pub(super) struct Attributes {
    uvs: Table<[f32; 2]>,
    colors: Table<Color>,
    textures: Textures,
}

impl Attributes {
    pub(super) fn new(textures: Textures) -> Self {
        Attributes {
            uvs: Table::new(),
            colors: Table::new(),
            textures,
        }
    }

    /// Checks the attribute counts of `mesh` (number `index`, material `material`) and keeps
    /// its texture coordinates (when the material has a texture) and colours for its
    /// triangles, which start at `first`. Call after its vertex indices are checked.
    pub(super) fn add_mesh(
        &mut self,
        index: usize,
        mesh: &Mesh,
        material: &Material,
        first: u32,
    ) -> Result<(), WorldError> {
        let n = mesh.positions.len();
        let count = |what: &'static str, len: usize| {
            if len == n {
                Ok(())
            } else {
                Err(WorldError::AttributeCount {
                    mesh: index,
                    what,
                    count: len,
                    positions: n,
                })
            }
        };
        if let Some(c) = &mesh.colors {
            count("vertex colours", c.len())?;
            self.colors.push(first, &mesh.triangles, c);
        }
        if let (Some(uv), Some(_)) = (&mesh.uvs, material.texture) {
            count("texture coordinates", uv.len())?;
            self.uvs.push(first, &mesh.triangles, uv);
        }
        Ok(())
    }

    /// True when no triangle has texture coordinates or colours: the base colour is the
    /// material's.
    #[inline]
    pub(super) fn is_empty(&self) -> bool {
        self.uvs.runs.is_empty() && self.colors.runs.is_empty()
    }

    /// `material.color × texture(uv) × colour` at barycentrics `w` of triangle `tri`, each
    /// factor where the triangle has it.
    #[inline]
    pub(super) fn base_color(&self, material: &Material, tri: u32, w: [f32; 3]) -> Color {
        let mut c = material.color;
        if let (Some(t), Some(uv)) = (&material.texture, self.uvs.get(tri)) {
            let at = [0, 1].map(|k| uv[0][k] * w[0] + uv[1][k] * w[1] + uv[2][k] * w[2]);
            c *= self.textures.sample(t, at);
        }
        if let Some(vc) = self.colors.get(tri) {
            c *= vc[0] * w[0] + vc[1] * w[1] + vc[2] * w[2];
        }
        c
    }

    /// Bytes of the tables and the texel data.
    pub(super) fn bytes(&self) -> usize {
        self.uvs.bytes() + self.colors.bytes() + self.textures.bytes()
    }

    pub(super) fn texture_count(&self) -> usize {
        self.textures.len()
    }
}
