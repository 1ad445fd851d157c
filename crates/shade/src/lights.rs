//! Lights ready for shading, and what one adds at a surface point: NFF's Whitted lights, and
//! `KHR_lights_punctual`'s photometric point, spot and directional lights (Khronos,
//! `KHR_lights_punctual` README: candela and lux, inverse-square falloff, the recommended
//! `range` window and the spot cone's smooth falloff).
//!
//! # The two light models
//! - **Whitted** ([`scene::Falloff::Whitted`], every NFF light): the light's intensity
//!   ([`light_intensity`]: the colour, white without one, times `1/sqrt(n)` over the scene's
//!   `n` Whitted lights) arrives undiminished, and adds `I (Kd C (n·L) + Ks max(0, R·L)^shine)`,
//!   the peers' term (see `whitted.rs`). A Whitted point light takes this path alone (no
//!   falloff, no cone), so the SPD images and ray counts are those of the paper's model.
//! - **Photometric** ([`scene::Falloff::Photometric`], glTF lights): the irradiance at the
//!   point is `E = I cos(theta) / d²` for point and spot lights (`I` = colour × intensity in
//!   candela), times the spot's cone factor and the range window, and `E = I cos(theta)` for
//!   directional lights (`I` in lux). The surface reflects `f E` with the BRDF
//!   `f = Kd C / pi + Ks (shine + 2) / (2 pi) max(0, R·L)^shine`: Lambert with the base colour
//!   (what a glTF viewer shows without tone mapping), and the energy-normalised Phong lobe
//!   (E. Lafortune and Y. Willems, "Using the modified Phong reflectance model for physically
//!   based rendering", 1994), so a highlight carries at most `Ks` of the light, however sharp.
//!   The mirror and transmitted rays carry radiance and need no units: they are unchanged.
//!
//! # Cones, ranges and directions
//! With `d` the distance from the surface point to the light:
//! - range window (point, spot; photometric only): `clamp(1 - (d / range)^4, 0, 1)`;
//! - spot factor: `clamp(cos(a) s + o, 0, 1)²`, `a` the angle between the spot's axis and the
//!   direction from the light to the point, `s = 1 / max(0.001, cos(inner) - cos(outer))`,
//!   `o = -cos(outer) s`: 1 inside the inner cone, 0 beyond the outer one.
//!
//! Where a factor is 0 (outside the outer cone, beyond the range) the light adds nothing and no
//! shadow ray is cast (nor counted). A directional light's shadow ray runs parallel to the
//! light, against its direction, without end (`t_max` infinite).

use super::geo::{vec3_from_f64, Ray, Real, Vec3};
use super::whitted::Shading;
use crate::{light_intensity, Color};
use scene::{Falloff, LightKind};

/// A light ready for shading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// The light's origin (zero for a directional light).
    pub position: Vec3,
    /// Whitted lights: [`light_intensity`] (the `1/sqrt(n)` scale applied); photometric lights:
    /// colour × intensity, in candela (point, spot) or lux (directional).
    pub intensity: Color,
    pub shape: Shape,
    /// `Some(range)` for photometric lights (infinite without a range), `None` for Whitted's.
    pub photometric: Option<Real>,
}

/// The shape of a light's emission, as [`scene::LightKind`], with the spot's cone factor
/// precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Point,
    /// `direction`: the unit axis the light shines along; the cone factor is
    /// `clamp(cos(a) scale + offset, 0, 1)²` (module docs).
    Spot {
        direction: Vec3,
        scale: Real,
        offset: Real,
    },
    /// `direction`: the unit vector the light travels along.
    Directional {
        direction: Vec3,
    },
}

/// A light as seen from a surface point: its direction `l`, the cosine `n·l`, the shadow ray
/// toward it (ending at `t_max`), and `falloff`, the factor on the light's intensity (1 for a
/// Whitted point light; with the cone, `1/d²` and the range window for photometric lights).
#[derive(Clone, Copy)]
pub(super) struct LightSample {
    pub(super) l: Vec3,
    pub(super) ndl: Real,
    pub(super) ray: Ray,
    pub(super) t_max: Real,
    pub(super) falloff: f32,
}

impl Light {
    /// The shading light of `l`, a light of a scene with `whitted_count` Whitted lights; `None`
    /// when its position or direction does not fit the precision (overflow).
    pub fn from_scene(l: &scene::Light, whitted_count: usize) -> Option<Light> {
        let shape = match l.kind {
            LightKind::Point => Shape::Point,
            LightKind::Spot {
                direction,
                inner_cone,
                outer_cone,
            } => {
                let (cos_inner, cos_outer) = (inner_cone.cos(), outer_cone.cos());
                let scale = 1.0 / (cos_inner - cos_outer).max(0.001);
                Shape::Spot {
                    direction: vec3_from_f64(direction.normalize_or_zero()),
                    scale: scale as Real,
                    offset: (-cos_outer * scale) as Real,
                }
            }
            LightKind::Directional { direction } => Shape::Directional {
                direction: vec3_from_f64(direction.normalize_or_zero()),
            },
        };
        let (intensity, photometric) = match l.falloff {
            Falloff::Whitted => (light_intensity(l.color, whitted_count), None),
            Falloff::Photometric { range } => (
                l.color.unwrap_or(Color::ONE),
                Some(range.map_or(Real::INFINITY, |r| r as Real)),
            ),
        };
        let position = match shape {
            Shape::Directional { .. } => Vec3::ZERO,
            _ => vec3_from_f64(l.position),
        };
        let finite = position.is_finite()
            && match shape {
                Shape::Point => true,
                Shape::Spot {
                    direction,
                    scale,
                    offset,
                } => direction.is_finite() && scale.is_finite() && offset.is_finite(),
                Shape::Directional { direction } => direction.is_finite(),
            };
        finite.then_some(Light {
            position,
            intensity,
            shape,
            photometric,
        })
    }

    /// A Whitted point light: NFF's lights and the headlight, shaded as the peers shade.
    #[inline]
    pub fn is_whitted_point(&self) -> bool {
        self.photometric.is_none() && matches!(self.shape, Shape::Point)
    }

    /// The light seen from `sh`, or `None` when it is behind the surface, at the point itself,
    /// outside its cone or beyond its range (then no shadow ray is cast).
    #[inline]
    pub(super) fn sample(&self, sh: &Shading) -> Option<LightSample> {
        if self.is_whitted_point() {
            return sh.toward(self);
        }
        self.sample_general(sh)
    }

    /// [`Light::sample`] of lights other than Whitted's point lights (module docs).
    fn sample_general(&self, sh: &Shading) -> Option<LightSample> {
        let s = &sh.surface;
        if let Shape::Directional { direction } = self.shape {
            let l = -direction;
            let ndl = s.shading_normal.dot(l);
            if ndl.is_nan() || ndl <= 0.0 {
                return None;
            }
            return Some(LightSample {
                l,
                ndl,
                ray: Ray::new(sh.origin, l),
                t_max: Real::INFINITY,
                falloff: 1.0,
            });
        }
        let mut ls = sh.toward(self)?;
        let d = (self.position - s.position).length();
        let mut falloff: Real = 1.0;
        if let Shape::Spot {
            direction,
            scale,
            offset,
        } = self.shape
        {
            let cone = (direction.dot(-ls.l) * scale + offset).clamp(0.0, 1.0);
            falloff = cone * cone;
        }
        if let Some(range) = self.photometric {
            let q = d / range;
            let q2 = q * q;
            falloff *= (1.0 - q2 * q2).clamp(0.0, 1.0) / (d * d);
        }
        if !(falloff > 0.0) || !falloff.is_finite() {
            return None;
        }
        ls.falloff = falloff as f32;
        Some(ls)
    }

    /// What the light adds at `sh` when its sample (direction `l`, cosine `ndl`, `falloff`) is
    /// unoccluded (module docs).
    #[inline]
    pub(super) fn shade(&self, sh: &Shading, l: Vec3, ndl: Real, falloff: f32) -> Color {
        if self.photometric.is_none() {
            let c = sh.lit(self, l, ndl);
            return if self.is_whitted_point() {
                c
            } else {
                c * falloff
            };
        }
        let m = sh.material;
        let irradiance = self.intensity * (falloff * ndl as f32);
        let mut brdf = sh.surface.base_color * (m.kd * std::f32::consts::FRAC_1_PI);
        if m.ks > 0.0 {
            let rl = sh.refl.dot(l);
            if rl > 0.0 {
                let norm = (m.shine + 2.0) * (0.5 * std::f32::consts::FRAC_1_PI);
                brdf += Color::splat(m.ks * norm * (rl as f32).powf(m.shine));
            }
        }
        irradiance * brdf
    }
}

#[cfg(test)]
mod tests;
