//! Cameras and lights: the first perspective camera's view, and `KHR_lights_punctual` lights
//! (point, spot, directional) placed by their node's transform, in the extension's photometric
//! units ([`Falloff::Photometric`]).

use super::{
    Loader, WARN_BAD_CAMERA, WARN_LIGHT_RANGE, WARN_ORTHOGRAPHIC, WARN_SEVERAL_CAMERAS,
    WARN_SPOT_CONE,
};
use crate::{Camera, Falloff, Light, LightKind, LoadError};
use glam::{DMat4, DVec3, Vec3};
use std::f64::consts::FRAC_PI_2;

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

    /// A `KHR_lights_punctual` light of node `node`, placed by the node's `world` matrix: point
    /// and spot lights at its origin, spot and directional lights along its −Z axis (scale
    /// changes neither the cone nor the intensity, as the extension says).
    pub(super) fn light(
        &mut self,
        node: usize,
        light: &::gltf::khr_lights_punctual::Light<'_>,
        world: &DMat4,
    ) -> Result<(), LoadError> {
        use ::gltf::khr_lights_punctual::Kind;
        let element = || format!("light {} (node {node})", light.index());
        let colour = Vec3::from(light.color()).max(Vec3::ZERO) * light.intensity().max(0.0);
        if !colour.is_finite() {
            return Err(self.err(element(), "colour × intensity is not finite"));
        }
        let range = match light.range() {
            Some(r) if r > 0.0 && r.is_finite() => Some(f64::from(r)),
            Some(_) => {
                self.warn(WARN_LIGHT_RANGE);
                None
            }
            None => None,
        };
        let falloff = Falloff::Photometric { range };
        let direction = world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
        let position = world.transform_point3(DVec3::ZERO);
        let (kind, position) = match light.kind() {
            Kind::Directional => (LightKind::Directional { direction }, DVec3::ZERO),
            Kind::Point => (LightKind::Point, position),
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => {
                let outer = f64::from(outer_cone_angle).clamp(0.0, FRAC_PI_2);
                let inner = f64::from(inner_cone_angle).clamp(0.0, outer);
                if outer != f64::from(outer_cone_angle) || inner != f64::from(inner_cone_angle) {
                    self.warn(WARN_SPOT_CONE);
                }
                let kind = LightKind::Spot {
                    direction,
                    inner_cone: inner,
                    outer_cone: outer,
                };
                (kind, position)
            }
        };
        let usable = match kind {
            LightKind::Point => position.is_finite(),
            LightKind::Spot { direction, .. } => position.is_finite() && direction != DVec3::ZERO,
            LightKind::Directional { direction } => direction != DVec3::ZERO,
        };
        if !usable {
            return Err(self.err(
                element(),
                "the node's transform gives no finite position or direction",
            ));
        }
        self.scene.lights.push(Light {
            position,
            color: Some(colour),
            kind,
            falloff,
        });
        Ok(())
    }
}
