//! The node hierarchy: the default scene's nodes depth first (each reached once), each node's
//! local matrix from its matrix or translation/rotation/scale, and what the node carries
//! (meshes, camera, light) placed by its world matrix.

use super::{Loader, WARN_NO_SCENE, WARN_SKINS};
use crate::LoadError;
use glam::{DMat4, DQuat, DVec3};

impl<'a> Loader<'a> {
    pub(super) fn run(&mut self) -> Result<(), LoadError> {
        let doc = self.doc;
        let roots: Vec<::gltf::Node<'a>> = match doc.default_scene().or_else(|| doc.scenes().next())
        {
            Some(s) => s.nodes().collect(),
            None => {
                let mut child = vec![false; doc.nodes().len()];
                for n in doc.nodes() {
                    for c in n.children() {
                        child[c.index()] = true;
                    }
                }
                if doc.nodes().len() > 0 {
                    self.warn(WARN_NO_SCENE);
                }
                doc.nodes().filter(|n| !child[n.index()]).collect()
            }
        };
        let mut visited = vec![false; doc.nodes().len()];
        let mut stack: Vec<(::gltf::Node<'a>, DMat4)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, DMat4::IDENTITY))
            .collect();
        while let Some((node, parent)) = stack.pop() {
            let i = node.index();
            let element = || format!("node {i}");
            if visited[i] {
                return Err(self.err(
                    element(),
                    "reached a second time: the node hierarchy must be a tree \
                     (no cycles, no node with two parents)",
                ));
            }
            visited[i] = true;
            let world = parent * self.local_matrix(&node)?;
            if !world.is_finite() {
                return Err(self.err(element(), "the world transform is not finite"));
            }
            if node.skin().is_some() {
                self.warn(WARN_SKINS);
            }
            if let Some(mesh) = node.mesh() {
                for prim in mesh.primitives() {
                    self.primitive(i, &world, &mesh, &prim)?;
                }
            }
            if let Some(camera) = node.camera() {
                self.camera(&camera, &world);
            }
            if let Some(light) = node.light() {
                self.light(i, &light, &world)?;
            }
            let children: Vec<_> = node.children().collect();
            stack.extend(children.into_iter().rev().map(|c| (c, world)));
        }
        self.scene.meshes = std::mem::take(&mut self.sink.meshes);
        if self.scene.is_empty() {
            return Err(LoadError::Empty {
                path: self.path.to_path_buf(),
            });
        }
        self.scene.warnings = std::mem::take(&mut self.warnings);
        Ok(())
    }

    pub(super) fn local_matrix(&self, node: &::gltf::Node<'_>) -> Result<DMat4, LoadError> {
        let f = |v: [f32; 3]| DVec3::new(v[0].into(), v[1].into(), v[2].into());
        let m = match node.transform() {
            ::gltf::scene::Transform::Matrix { matrix } => {
                DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from)))
            }
            ::gltf::scene::Transform::Decomposed {
                translation,
                rotation,
                scale,
            } => {
                let q = DQuat::from_array(rotation.map(f64::from));
                let len = q.length();
                if !(len > 0.0 && len.is_finite()) {
                    return Err(self.err(
                        format!("node {}", node.index()),
                        format!("the rotation {rotation:?} is not a usable quaternion"),
                    ));
                }
                DMat4::from_scale_rotation_translation(f(scale), q / len, f(translation))
            }
        };
        if !m.is_finite() {
            return Err(self.err(
                format!("node {}", node.index()),
                "the transform has numbers that are not finite",
            ));
        }
        Ok(m)
    }
}
