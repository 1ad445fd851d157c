//! The pinhole camera, with the peers' conventions for pixel rays.

use super::acc::LaneMask;
use super::geo::{self, vec3_to_f64, Aabb, Lanes, Ray, RayPacket, Real, Vec3};
use crate::CameraError;

/// The field of view used when a scene has no camera (degrees, vertical).
pub const FRAMING_FOV_Y_DEG: Real = 45.0;

/// A pinhole camera for a `width x height` image, one ray through each pixel centre.
///
/// Conventions of the peers (`embree_whitted.c`): `fwd = normalize(at - from)`,
/// `right = normalize(fwd x up)`, `up' = right x fwd`, `th = tan(fov_y / 2)`; pixel `(x, y)`
/// (row 0 at the top) looks along
/// `normalize(fwd + u right + v up')` with `u = (2 (x + 0.5) / W - 1) th W/H` and
/// `v = (1 - 2 (y + 0.5) / H) th`. The field of view is vertical and pixels are square.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    origin: Vec3,
    fwd: Vec3,
    right: Vec3,
    up: Vec3,
    /// `tan(fov_y / 2) * aspect` and `tan(fov_y / 2)`.
    half_w: Real,
    half_h: Real,
    width: u32,
    height: u32,
}

impl Camera {
    /// A camera at `from` looking at `at`, `up` giving the vertical, `fov_y_deg` the full vertical
    /// field of view.
    ///
    /// An `up` parallel to the view direction (or zero) is replaced by the world axis least
    /// aligned with the view, so the camera is always defined.
    pub fn look_at(
        from: Vec3,
        at: Vec3,
        up: Vec3,
        fov_y_deg: Real,
        width: u32,
        height: u32,
    ) -> Result<Camera, CameraError> {
        if width == 0 || height == 0 {
            return Err(CameraError::ImageSize { width, height });
        }
        let d = at - from;
        if !d.is_finite() || !from.is_finite() || d.length_squared() == 0.0 {
            return Err(CameraError::NoViewDirection {
                from: vec3_to_f64(from),
                at: vec3_to_f64(at),
            });
        }
        if fov_y_deg.is_nan() || fov_y_deg <= 0.0 || fov_y_deg >= 180.0 {
            return Err(CameraError::FieldOfView(fov_y_deg as f64));
        }
        // Scaled before normalising, so that huge vectors do not overflow their squared length.
        let fwd = (d / d.abs().max_element()).normalize();
        let up = up / up.abs().max_element();
        let mut right = fwd.cross(up).normalize_or_zero();
        if right == Vec3::ZERO || !right.is_finite() {
            let a = fwd.abs();
            let axis = if a.y <= a.x && a.y <= a.z {
                Vec3::Y
            } else if a.z <= a.x {
                Vec3::Z
            } else {
                Vec3::X
            };
            right = fwd.cross(axis).normalize();
        }
        let up = right.cross(fwd);
        let th = (0.5 * fov_y_deg.to_radians()).tan();
        let aspect = width as Real / height as Real;
        Ok(Camera {
            origin: from,
            fwd,
            right,
            up,
            half_w: th * aspect,
            half_h: th,
            width,
            height,
        })
    }

    /// The camera of a scene file.
    pub fn from_scene(c: &scene::Camera, width: u32, height: u32) -> Result<Camera, CameraError> {
        Camera::look_at(
            geo::vec3_from_f64(c.from),
            geo::vec3_from_f64(c.at),
            geo::vec3_from_f64(c.up),
            c.fov_y_deg as Real,
            width,
            height,
        )
    }

    /// A camera for a scene without one: looking at the centre of `bounds` from the front
    /// (+z) and above (+y, about 27 degrees up), y up, [`FRAMING_FOV_Y_DEG`], far enough that the bounding
    /// sphere of `bounds` fits the narrower of the two fields of view. An empty box frames the
    /// unit cube.
    pub fn framing(bounds: &Aabb, width: u32, height: u32) -> Result<Camera, CameraError> {
        Camera::from_scene(&Camera::framing_view(bounds, width, height)?, width, height)
    }

    /// The look-at view [`Camera::framing`] builds its camera from (`from`, `at`, `up`, field
    /// of view; `hither` 0), in f64 as a scene file gives one: what a frame sequence orbits
    /// when the scene has no camera.
    pub fn framing_view(
        bounds: &Aabb,
        width: u32,
        height: u32,
    ) -> Result<scene::Camera, CameraError> {
        if width == 0 || height == 0 {
            return Err(CameraError::ImageSize { width, height });
        }
        let b = if bounds.is_empty() || !bounds.min.is_finite() || !bounds.max.is_finite() {
            Aabb::new(Vec3::ZERO, Vec3::ONE)
        } else {
            *bounds
        };
        // In f64: the extent of huge (but finite) f32 bounds would overflow.
        let (lo, hi) = (vec3_to_f64(b.min), vec3_to_f64(b.max));
        let center = (lo + hi) * 0.5;
        let mut radius = 0.5 * (hi - lo).length();
        if radius <= 0.0 {
            radius = 1.0;
        }
        let th = (0.5 * f64::from(FRAMING_FOV_Y_DEG).to_radians()).tan();
        let aspect = f64::from(width) / f64::from(height);
        let half = th.min(th * aspect).atan();
        let dist = radius / half.sin();
        let dir = glam::DVec3::new(0.0, 0.5, 1.0).normalize();
        let from = center + dir * dist;
        // The camera is built in this precision: it must be representable there.
        let (from_here, at_here) = (geo::vec3_from_f64(from), geo::vec3_from_f64(center));
        if !from_here.is_finite() || from_here == at_here {
            return Err(CameraError::Unframable {
                min: vec3_to_f64(b.min),
                max: vec3_to_f64(b.max),
            });
        }
        Ok(scene::Camera {
            from,
            at: center,
            up: glam::DVec3::Y,
            fov_y_deg: f64::from(FRAMING_FOV_Y_DEG),
            hither: 0.0,
        })
    }

    /// The view of [`Camera::for_scene`]: the scene's camera, or [`Camera::framing_view`] of
    /// `bounds` when it has none.
    pub fn view_for_scene(
        camera: Option<&scene::Camera>,
        bounds: &Aabb,
        width: u32,
        height: u32,
    ) -> Result<scene::Camera, CameraError> {
        match camera {
            Some(c) => Ok(*c),
            None => Camera::framing_view(bounds, width, height),
        }
    }

    /// The scene's camera, or [`Camera::framing`] of `bounds` when it has none.
    pub fn for_scene(
        camera: Option<&scene::Camera>,
        bounds: &Aabb,
        width: u32,
        height: u32,
    ) -> Result<Camera, CameraError> {
        match camera {
            Some(c) => Camera::from_scene(c, width, height),
            None => Camera::framing(bounds, width, height),
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub fn origin(&self) -> Vec3 {
        self.origin
    }

    /// The unit view direction.
    pub fn forward(&self) -> Vec3 {
        self.fwd
    }

    /// The primary ray through the centre of pixel `(x, y)`, row 0 at the top; its direction
    /// is a unit vector.
    #[inline]
    pub fn ray(&self, x: u32, y: u32) -> Ray {
        self.ray_at(x, y, 0.5, 0.5)
    }

    /// The ray through the point `(dx, dy)` of pixel `(x, y)`, both in `[0, 1)` from its
    /// top-left corner (`0.5, 0.5` is the centre).
    #[inline]
    pub fn ray_at(&self, x: u32, y: u32, dx: Real, dy: Real) -> Ray {
        let u = (2.0 * (x as Real + dx) / self.width as Real - 1.0) * self.half_w;
        let v = (1.0 - 2.0 * (y as Real + dy) / self.height as Real) * self.half_h;
        let d = (self.fwd + self.right * u + self.up * v).normalize();
        Ray::new(self.origin, d)
    }

    /// The rays [`Camera::ray_at`] gives the pixels `(x + l % 2, y + l / 2)` of lane `l`, at the
    /// same point of each, as a packet made straight from lanes: the same rays bit for bit
    /// (the divisions, square root and reciprocals four at a time). An inactive lane repeats
    /// pixel `(x, y)`.
    pub fn packet_2x2(
        &self,
        (x, y): (u32, u32),
        active: LaneMask,
        dx: Real,
        dy: Real,
    ) -> RayPacket {
        let pixel = |l: u32, along: u32, of: fn(u32) -> u32| {
            (along + if active >> l & 1 != 0 { of(l) } else { 0 }) as Real
        };
        let px = Lanes::from_array(std::array::from_fn(|l| pixel(l as u32, x, |l| l % 2)));
        let py = Lanes::from_array(std::array::from_fn(|l| pixel(l as u32, y, |l| l / 2)));
        let two = Lanes::splat(2.0);
        let u = (two * (px + Lanes::splat(dx)) / Lanes::splat(self.width as Real)
            - Lanes::splat(1.0))
            * Lanes::splat(self.half_w);
        let v = (Lanes::splat(1.0)
            - two * (py + Lanes::splat(dy)) / Lanes::splat(self.height as Real))
            * Lanes::splat(self.half_h);
        let (f, r, up) = (
            self.fwd.to_array(),
            self.right.to_array(),
            self.up.to_array(),
        );
        let d = [0, 1, 2]
            .map(|a| (Lanes::splat(f[a]) + Lanes::splat(r[a]) * u) + Lanes::splat(up[a]) * v);
        // `normalize`: `d * (1 / |d|)`; then `recip`.
        let rcp = Lanes::splat(1.0) / ((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]).sqrt();
        let dir = d.map(|c| c * rcp);
        let o = self.origin.to_array();
        RayPacket::from_lanes(
            o.map(Lanes::splat),
            dir,
            dir.map(|c| Lanes::splat(1.0) / c),
            active,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-5
    }

    #[test]
    fn pixel_rays_follow_the_peer_convention() {
        // Looking down -z with y up, 90 degrees: th = 1. 4x2 image: aspect 2.
        let c = Camera::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y, 90.0, 4, 2).unwrap();
        // right = fwd x up = (-z) x y = +x; up' = right x fwd = x x (-z) = +y.
        // Pixel (0, 0): u = (2 * 0.5 / 4 - 1) * 2 = -1.5, v = (1 - 2 * 0.5 / 2) = 0.5.
        let want = Vec3::new(-1.5, 0.5, -1.0).normalize();
        assert!(close(c.ray(0, 0).dir, want), "{:?}", c.ray(0, 0).dir);
        // Pixel (3, 1): u = (2 * 3.5 / 4 - 1) * 2 = 1.5, v = 1 - 2 * 1.5 / 2 = -0.5.
        let want = Vec3::new(1.5, -0.5, -1.0).normalize();
        assert!(close(c.ray(3, 1).dir, want));
        assert_eq!(c.ray(3, 1).origin, Vec3::ZERO);
        assert!((c.ray(2, 1).dir.length() - 1.0).abs() < 1e-6);
    }

    /// A 2x2 packet's lanes are the pixels' rays, bit for bit, inactive lanes repeating the
    /// block's first pixel, at any point of the pixels and for skewed views.
    #[test]
    fn packet_lanes_are_the_pixels_rays() {
        let bits = |r: &Ray| [r.origin, r.dir, r.inv_dir].map(|v| v.to_array().map(Real::to_bits));
        let cameras = [
            Camera::look_at(
                Vec3::new(4.5, 0.4, 2.0),
                Vec3::new(0.0, 0.0, 1.5),
                Vec3::Z,
                45.0,
                1024,
                1024,
            ),
            Camera::look_at(
                Vec3::new(1.0, 2.0, 3.0),
                Vec3::new(-4.0, 0.5, 7.0),
                Vec3::Z,
                30.0,
                33,
                17,
            ),
            Camera::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y, 90.0, 4, 2),
        ];
        for c in cameras.map(Result::unwrap) {
            for (x, y) in [(0, 0), (2, 0), (16, 8), (510, 300)] {
                let (x, y) = (x % c.width, y % c.height);
                for active in [0b1111, 0b0101, 0b0011, 0b1000] {
                    for (dx, dy) in [(0.5, 0.5), (0.0, 0.0), (0.99, 0.25)] {
                        let packet = c.packet_2x2((x, y), active, dx, dy);
                        for l in 0..4u32 {
                            let on = active >> l & 1 != 0;
                            let (px, py) = if on { (x + l % 2, y + l / 2) } else { (x, y) };
                            let want = c.ray_at(px, py, dx, dy);
                            assert_eq!(
                                bits(&packet.ray(l as usize)),
                                bits(&want),
                                "pixel ({px}, {py})"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn centre_of_an_odd_image_looks_forward() {
        let from = Vec3::new(1.0, 2.0, 3.0);
        let at = Vec3::new(-4.0, 0.5, 7.0);
        let c = Camera::look_at(from, at, Vec3::Z, 30.0, 33, 17).unwrap();
        assert!(close(c.ray(16, 8).dir, (at - from).normalize()));
        // Row 0 is the top: its ray leans toward the given up vector.
        assert!(c.ray(16, 0).dir.z > c.ray(16, 16).dir.z);
    }

    #[test]
    fn bad_cameras_are_errors_and_parallel_up_is_repaired() {
        assert!(matches!(
            Camera::look_at(Vec3::ONE, Vec3::ONE, Vec3::Y, 45.0, 8, 8),
            Err(CameraError::NoViewDirection { .. })
        ));
        assert!(matches!(
            Camera::look_at(Vec3::ZERO, Vec3::Z, Vec3::Y, 180.0, 8, 8),
            Err(CameraError::FieldOfView(_))
        ));
        assert!(Camera::look_at(Vec3::ZERO, Vec3::Z, Vec3::Y, Real::NAN, 8, 8).is_err());
        assert!(Camera::look_at(Vec3::ZERO, Vec3::Z, Vec3::Y, 45.0, 0, 8).is_err());
        for up in [Vec3::Y, Vec3::ZERO, Vec3::NAN] {
            let c = Camera::look_at(Vec3::ZERO, Vec3::Y * 3.0, up, 45.0, 8, 8).unwrap();
            for (x, y) in [(0, 0), (7, 7), (3, 4)] {
                assert!(c.ray(x, y).dir.is_finite(), "up {up:?}");
            }
        }
        // Huge distances do not overflow.
        let c = Camera::look_at(
            Vec3::splat(-1e38),
            Vec3::splat(1e38),
            Vec3::Y * 1e38,
            45.0,
            8,
            8,
        );
        assert!(c.unwrap().ray(4, 4).dir.is_finite());
    }

    #[test]
    fn framing_sees_the_whole_box() {
        let b = Aabb::new(Vec3::new(-3.0, 0.0, -1.0), Vec3::new(5.0, 2.0, 1.0));
        for (w, h) in [(64, 64), (128, 32), (32, 128)] {
            let c = Camera::framing(&b, w, h).unwrap();
            let center = Vec3::new(1.0, 1.0, 0.0);
            assert!(close(c.forward(), (center - c.origin()).normalize()));
            // Every corner of the box projects inside the image.
            for i in 0..8 {
                let p = Vec3::new(
                    if i & 1 == 0 { b.min.x } else { b.max.x },
                    if i & 2 == 0 { b.min.y } else { b.max.y },
                    if i & 4 == 0 { b.min.z } else { b.max.z },
                );
                let d = p - c.origin();
                let z = d.dot(c.fwd);
                assert!(z > 0.0);
                assert!((d.dot(c.right) / z).abs() <= c.half_w, "{w}x{h} corner {i}");
                assert!((d.dot(c.up) / z).abs() <= c.half_h, "{w}x{h} corner {i}");
            }
        }
        assert!(Camera::framing(&Aabb::EMPTY, 8, 8).is_ok());
        // Huge but finite bounds: framed when the camera position is representable in this
        // precision, an error when not.
        let big = Aabb::new(Vec3::splat(-1e30), Vec3::splat(1e30));
        assert!(Camera::framing(&big, 8, 8)
            .unwrap()
            .ray(4, 4)
            .dir
            .is_finite());
        let huge = Aabb::new(Vec3::splat(-0.9 * Real::MAX), Vec3::splat(0.9 * Real::MAX));
        assert!(matches!(
            Camera::framing(&huge, 8, 8),
            Err(CameraError::Unframable { .. })
        ));
    }
}
