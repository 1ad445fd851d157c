//! Cameras and lights: the first perspective camera's view, `KHR_lights_punctual` point and
//! spot lights at their node's origin, and directional lights placed far against their
//! direction once the scene's bounds are known.

use super::{
    Loader, DIRECTIONAL_DISTANCE, WARN_BAD_CAMERA, WARN_DIRECTIONAL, WARN_ORTHOGRAPHIC,
    WARN_SEVERAL_CAMERAS, WARN_SPOT,
};
use crate::{Camera, Light, LoadError};
use glam::{DMat4, DVec3, Vec3};

impl<'a> Loader<'a> {
    pub(super) fn camera(&mut self, camera: &::gltf::Camera<'_>, world: &DMat4) {
        if self.scene.camera.is_some() {
            self.warn(WARN_SEVERAL_CAMERAS);
            return;
        }
        let p = match camera.projection() {
            ::gltf::camera::Projection::Perspective(p) => p,
            ::gltf::camera::Projection::Orthographic(_) => {
                self.warn(WARN_ORTHOGRAPHIC);
                return;
            }
        };
        let fov = f64::from(p.yfov()).to_degrees();
        let from = world.transform_point3(DVec3::ZERO);
        let forward = world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
        let up = world.transform_vector3(DVec3::Y).normalize_or_zero();
        let usable = fov > 0.0
            && fov < 180.0
            && forward != DVec3::ZERO
            && up.cross(forward).length() > 1e-6
            && from.is_finite();
        if !usable {
            self.warn(WARN_BAD_CAMERA);
            return;
        }
        let at = from + forward * from.length().max(1.0);
        let c = Camera {
            from,
            at,
            up,
            fov_y_deg: fov,
            hither: if p.znear() > 0.0 {
                p.znear().into()
            } else {
                0.0
            },
        };
        if c.from.is_finite() && c.at.is_finite() && c.from != c.at {
            self.scene.camera = Some(c);
        } else {
            self.warn(WARN_BAD_CAMERA);
        }
    }

    pub(super) fn light(
        &mut self,
        node: usize,
        light: &::gltf::khr_lights_punctual::Light<'_>,
        world: &DMat4,
    ) -> Result<(), LoadError> {
        use ::gltf::khr_lights_punctual::Kind;
        let colour = Vec3::from(light.color()).max(Vec3::ZERO) * light.intensity().max(0.0);
        if !colour.is_finite() {
            return Err(self.err(
                format!("light {} (node {node})", light.index()),
                "colour × intensity is not finite",
            ));
        }
        let position = world.transform_point3(DVec3::ZERO);
        match light.kind() {
            Kind::Point | Kind::Spot { .. } => {
                if matches!(light.kind(), Kind::Spot { .. }) {
                    self.warn(WARN_SPOT);
                }
                if !position.is_finite() {
                    return Err(self.err(
                        format!("light {} (node {node})", light.index()),
                        "the position is not finite",
                    ));
                }
                self.scene.lights.push(Light {
                    position,
                    color: Some(colour),
                });
            }
            Kind::Directional => {
                self.warn(WARN_DIRECTIONAL);
                let dir = world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
                if dir != DVec3::ZERO {
                    self.directional.push((dir, colour));
                }
            }
        }
        Ok(())
    }

    /// Directional lights as point lights far against their direction (see the module docs).
    pub(super) fn place_directional_lights(&mut self) {
        if self.directional.is_empty() {
            return;
        }
        let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        for m in &self.scene.meshes {
            for p in &m.positions {
                lo = lo.min(*p);
                hi = hi.max(*p);
            }
        }
        let centre = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        for (dir, colour) in std::mem::take(&mut self.directional) {
            let position = centre - dir * radius * f64::from(DIRECTIONAL_DISTANCE);
            if position.is_finite() {
                self.scene.lights.push(Light {
                    position,
                    color: Some(colour),
                });
            }
        }
    }
}
