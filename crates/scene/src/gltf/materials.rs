//! glTF materials (metallic-roughness, `KHR_materials_specular`, `KHR_materials_transmission`,
//! `KHR_materials_ior`) mapped to Whitted materials, as the table in the loader's docs gives.

use super::{unit, Loader, WARN_ALPHA, WARN_EMISSION, WARN_TEXTURES};
use crate::Material;
use glam::Vec3;

/// `KHR_materials_ior`'s default index, that of a material without the extension (glass).
const DEFAULT_IOR: f32 = 1.5;

impl<'a> Loader<'a> {
    /// The index of the Whitted material for a glTF material (mapping in the module docs).
    pub(super) fn material(&mut self, m: ::gltf::Material<'_>) -> u32 {
        if let Some(&k) = self.materials.get(&m.index()) {
            return k;
        }
        let pbr = m.pbr_metallic_roughness();
        let spec = m.specular();
        let textured = pbr.metallic_roughness_texture().is_some()
            || m.normal_texture().is_some()
            || m.occlusion_texture().is_some()
            || m.emissive_texture().is_some()
            || spec.as_ref().is_some_and(|s| {
                s.specular_texture().is_some() || s.specular_color_texture().is_some()
            })
            || m.transmission()
                .is_some_and(|t| t.transmission_texture().is_some());
        if textured {
            self.warn(WARN_TEXTURES);
        }
        if m.emissive_factor().iter().any(|&e| e > 0.0) {
            self.warn(WARN_EMISSION);
        }
        if m.alpha_mode() != ::gltf::material::AlphaMode::Opaque {
            self.warn(WARN_ALPHA);
        }
        let base = pbr.base_color_factor();
        let metallic = unit(pbr.metallic_factor());
        let rough = unit(pbr.roughness_factor());
        let f0 = match &spec {
            Some(s) => {
                let c = s.specular_color_factor();
                unit(0.04 * s.specular_factor() * c[0].max(c[1]).max(c[2]))
            }
            None => 0.04,
        };
        let ks = unit((1.0 - rough) * (metallic + (1.0 - metallic) * f0));
        let r4 = rough.powi(4);
        let shine = if r4 > 0.0 { 2.0 / r4 - 2.0 } else { 1e4 };
        // The transmitting share of the dielectric part; metal transmits nothing.
        let t = m
            .transmission()
            .map_or(0.0, |t| unit(t.transmission_factor()) * (1.0 - metallic));
        let (transmittance, ior) = if t > 0.0 {
            let ior = m.ior().filter(|x| *x > 0.0 && x.is_finite());
            ((1.0 - ks) * t, ior.unwrap_or(DEFAULT_IOR))
        } else {
            (0.0, 1.0)
        };
        let texture = pbr
            .base_color_texture()
            .and_then(|info| self.base_color_texture(&m, &info));
        let material = Material {
            color: Vec3::new(unit(base[0]), unit(base[1]), unit(base[2])),
            kd: (1.0 - ks) * (1.0 - t),
            ks,
            shine: shine.clamp(1.0, 1e4),
            transmittance,
            ior,
            texture,
        };
        let k = self.scene.materials.len() as u32; // one per glTF material at most, + 1
        self.scene.materials.push(material);
        self.materials.insert(m.index(), k);
        k
    }
}
