//! The statements that are not geometry patches: the viewpoint block, lights, materials and
//! spheres.

use super::reader::{Reader, Stmt, What};
use super::{Parser, MAX_RESOLUTION, WARN_SEVERAL_VIEWS};
use crate::{Camera, Light, LoadError, Material, SphereDesc};
use glam::DVec3;

impl Parser<'_> {
    /// `v` and the viewpoint keywords after it.
    pub(super) fn view(&mut self, line: usize) -> Result<(), LoadError> {
        let (mut from, mut at, mut up, mut angle, mut hither, mut resolution) =
            (None, None, None, None, None, None);
        while let Some(tok) = self.r.lex.peek() {
            let keyword: &'static str = match tok.text {
                "from" => "from",
                "at" => "at",
                "up" => "up",
                "angle" => "angle",
                "hither" => "hither",
                "resolution" => "resolution",
                _ => break,
            };
            self.r.lex.next_token();
            let stmt = Stmt {
                keyword,
                line: tok.line,
            };
            let seen = match keyword {
                "from" => from.is_some(),
                "at" => at.is_some(),
                "up" => up.is_some(),
                "angle" => angle.is_some(),
                "hither" => hither.is_some(),
                _ => resolution.is_some(),
            };
            if seen {
                return Err(self.r.error(
                    tok.line,
                    format!("`{keyword}` appears twice in the viewpoint block of line {line}"),
                ));
            }
            match keyword {
                "from" => from = Some(self.r.vec3(stmt, What::new("the `from` point"))?),
                "at" => at = Some(self.r.vec3(stmt, What::new("the `at` point"))?),
                "up" => up = Some(self.r.vec3(stmt, What::new("the `up` vector"))?),
                "angle" => {
                    let a = self.r.number(stmt, What::new("the field-of-view angle"))?;
                    if !(a > 0.0 && a < 180.0) {
                        return Err(self.r.error(
                            tok.line,
                            format!("expected a field-of-view angle between 0 and 180 degrees (exclusive), found {a}"),
                        ));
                    }
                    angle = Some(a);
                }
                "hither" => {
                    let h = self.r.number(stmt, What::new("the hither distance"))?;
                    if h < 0.0 {
                        return Err(self.r.error(
                            tok.line,
                            format!("expected a non-negative hither distance, found {h}"),
                        ));
                    }
                    hither = Some(h);
                }
                _ => {
                    let w = self.r.dimension(stmt, "the image width", MAX_RESOLUTION)?;
                    let h = self.r.dimension(stmt, "the image height", MAX_RESOLUTION)?;
                    resolution = Some((w, h));
                }
            }
        }
        let missing = [
            ("from", from.is_none()),
            ("at", at.is_none()),
            ("up", up.is_none()),
            ("angle", angle.is_none()),
        ]
        .into_iter()
        .find(|&(_, missing)| missing);
        let (Some(from), Some(at), Some(up), Some(angle)) = (from, at, up, angle) else {
            let key = missing.map_or("from", |(k, _)| k);
            return Err(self.r.error(
                line,
                format!(
                    "the viewpoint block lacks `{key}` (expected from, at, up and angle; \
                     hither and resolution are optional)"
                ),
            ));
        };
        let dir = at - from;
        if dir == DVec3::ZERO {
            return Err(self.r.error(
                line,
                "expected distinct `from` and `at` points in the viewpoint block".to_owned(),
            ));
        }
        if up.normalize_or_zero().cross(dir.normalize()).length() < 1e-6 {
            return Err(self.r.error(
                line,
                "expected an `up` vector that is not zero and not parallel to the viewing direction"
                    .to_owned(),
            ));
        }
        if self.scene.camera.is_some() {
            self.warn(WARN_SEVERAL_VIEWS);
        }
        self.scene.camera = Some(Camera {
            from,
            at,
            up,
            fov_y_deg: angle,
            hither: hither.unwrap_or(0.0),
        });
        self.scene.resolution = resolution;
        Ok(())
    }

    pub(super) fn light(&mut self, line: usize) -> Result<(), LoadError> {
        let stmt = Stmt { keyword: "l", line };
        let position = self.r.vec3(stmt, What::new("the light position"))?;
        let color = if self.r.next_is_number() {
            Some(self.r.colour(stmt, "the light colour")?)
        } else {
            None
        };
        self.scene.lights.push(Light::whitted(position, color));
        Ok(())
    }

    pub(super) fn material(&mut self, line: usize) -> Result<(), LoadError> {
        let stmt = Stmt { keyword: "f", line };
        let color = self.r.colour(stmt, "the material colour")?;
        let kd = self
            .r
            .number_f32(stmt, What::new("the diffuse weight Kd"))?;
        let ks = self
            .r
            .number_f32(stmt, What::new("the specular weight Ks"))?;
        let shine = self.r.number_f32(stmt, What::new("the Phong exponent"))?;
        let (transmittance, ior) = if self.r.next_is_number() {
            let t = self.r.number_f32(stmt, What::new("the transmittance T"))?;
            let ior_line = self.r.lex.peek().map_or(line, |t| t.line);
            let ior = self
                .r
                .number_f32(stmt, What::new("the index of refraction"))?;
            if t > 0.0 && !(ior > 0.0 && ior.is_finite()) {
                return Err(self.r.error(
                    ior_line,
                    format!(
                        "expected a positive index of refraction for a transmitting material \
                         (T = {t}), found {ior}{}",
                        Reader::context(stmt, ior_line)
                    ),
                ));
            }
            (t, ior)
        } else {
            (0.0, 1.0)
        };
        let index = u32::try_from(self.scene.materials.len())
            .map_err(|_| self.r.error(line, "too many materials".to_owned()))?;
        self.scene.materials.push(Material {
            color,
            kd,
            ks,
            shine,
            transmittance,
            ior,
            texture: None,
        });
        self.material = Some(index);
        self.flat_mesh = None;
        self.smooth_mesh = None;
        Ok(())
    }

    /// The current material, adding the default one when no `f` came yet.
    pub(super) fn material_index(&mut self) -> u32 {
        match self.material {
            Some(m) => m,
            None => {
                let m = self.scene.materials.len() as u32; // 0: nothing added before the first `f`
                self.scene.materials.push(Material::default());
                self.material = Some(m);
                m
            }
        }
    }

    pub(super) fn sphere(&mut self, line: usize) -> Result<(), LoadError> {
        let stmt = Stmt { keyword: "s", line };
        let center = self.r.vec3(stmt, What::new("the sphere centre"))?;
        let radius_line = self.r.lex.peek().map_or(line, |t| t.line);
        let radius = self.r.number(stmt, What::new("the sphere radius"))?;
        if radius <= 0.0 {
            return Err(self.r.error(
                radius_line,
                format!(
                    "expected a positive sphere radius, found {radius}{}",
                    Reader::context(stmt, radius_line)
                ),
            ));
        }
        let material = self.material_index();
        self.scene.spheres.push(SphereDesc {
            center,
            radius,
            material,
        });
        Ok(())
    }
}
