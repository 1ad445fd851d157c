//! The little double-precision vector algebra the generators need (the facade has no direct
//! `glam` dependency, and the geometry crate exports only its `f32` vector).

use std::ops::{Add, Mul, Neg, Sub};

/// A 3-vector in `f64`: the generators compute in double precision and store `f32`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct V3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

pub(crate) const fn v3(x: f64, y: f64, z: f64) -> V3 {
    V3 { x, y, z }
}

impl V3 {
    pub const X: V3 = v3(1.0, 0.0, 0.0);
    pub const Y: V3 = v3(0.0, 1.0, 0.0);
    pub const Z: V3 = v3(0.0, 0.0, 1.0);

    pub fn dot(self, o: V3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    pub fn cross(self, o: V3) -> V3 {
        v3(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }

    pub fn length(self) -> f64 {
        self.dot(self).sqrt()
    }

    pub fn normalize(self) -> V3 {
        self * (1.0 / self.length())
    }

    /// The vector as the scene stores positions (f64).
    pub fn dvec(self) -> glam::DVec3 {
        glam::DVec3::new(self.x, self.y, self.z)
    }

    /// The nearest `f32` vector (colours and normals).
    pub fn f32(self) -> glam::Vec3 {
        glam::Vec3::new(self.x as f32, self.y as f32, self.z as f32)
    }
}

impl Add for V3 {
    type Output = V3;
    fn add(self, o: V3) -> V3 {
        v3(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl Sub for V3 {
    type Output = V3;
    fn sub(self, o: V3) -> V3 {
        v3(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl Neg for V3 {
    type Output = V3;
    fn neg(self) -> V3 {
        v3(-self.x, -self.y, -self.z)
    }
}

impl Mul<f64> for V3 {
    type Output = V3;
    fn mul(self, s: f64) -> V3 {
        v3(self.x * s, self.y * s, self.z * s)
    }
}

/// A 3×3 matrix, stored by rows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct M3 {
    pub rows: [V3; 3],
}

impl M3 {
    pub const IDENTITY: M3 = M3 {
        rows: [V3::X, V3::Y, V3::Z],
    };

    /// The right-handed (counter-clockwise) rotation by `angle` radians about the unit `axis`
    /// (Rodrigues' formula).
    pub fn rotation(axis: V3, angle: f64) -> M3 {
        let (s, c) = angle.sin_cos();
        let t = 1.0 - c;
        let V3 { x, y, z } = axis;
        M3 {
            rows: [
                v3(t * x * x + c, t * x * y - s * z, t * x * z + s * y),
                v3(t * x * y + s * z, t * y * y + c, t * y * z - s * x),
                v3(t * x * z - s * y, t * y * z + s * x, t * z * z + c),
            ],
        }
    }

    /// Uniform scale by `s`.
    pub fn scale(s: f64) -> M3 {
        M3 {
            rows: [V3::X * s, V3::Y * s, V3::Z * s],
        }
    }

    fn column(&self, j: usize) -> V3 {
        let c = |r: V3| [r.x, r.y, r.z][j];
        v3(c(self.rows[0]), c(self.rows[1]), c(self.rows[2]))
    }
}

impl Mul<V3> for M3 {
    type Output = V3;
    fn mul(self, v: V3) -> V3 {
        v3(
            self.rows[0].dot(v),
            self.rows[1].dot(v),
            self.rows[2].dot(v),
        )
    }
}

impl Mul for M3 {
    type Output = M3;
    fn mul(self, o: M3) -> M3 {
        let cols = [o.column(0), o.column(1), o.column(2)];
        let row = |r: V3| v3(r.dot(cols[0]), r.dot(cols[1]), r.dot(cols[2]));
        M3 {
            rows: [row(self.rows[0]), row(self.rows[1]), row(self.rows[2])],
        }
    }
}

/// An affine map `p -> linear * p + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Affine {
    pub linear: M3,
    pub offset: V3,
}

impl Affine {
    pub const IDENTITY: Affine = Affine {
        linear: M3::IDENTITY,
        offset: v3(0.0, 0.0, 0.0),
    };

    pub fn linear(linear: M3) -> Affine {
        Affine {
            linear,
            offset: v3(0.0, 0.0, 0.0),
        }
    }

    pub fn translation(offset: V3) -> Affine {
        Affine {
            linear: M3::IDENTITY,
            offset,
        }
    }

    pub fn point(&self, p: V3) -> V3 {
        self.linear * p + self.offset
    }

    /// `self ∘ o`: first `o`, then `self`.
    pub fn then_after(&self, o: &Affine) -> Affine {
        Affine {
            linear: self.linear * o.linear,
            offset: self.point(o.offset),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: V3, b: V3) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn rotations_are_counter_clockwise_and_compose() {
        let rz = M3::rotation(V3::Z, std::f64::consts::FRAC_PI_2);
        assert!(close(rz * V3::X, V3::Y));
        let rx = M3::rotation(V3::X, std::f64::consts::FRAC_PI_2);
        assert!(close(rx * V3::Y, V3::Z));
        assert!(close((rz * rx) * V3::Y, rz * (rx * V3::Y)));
        let a = Affine::translation(V3::Z).then_after(&Affine::linear(M3::scale(2.0)));
        assert!(close(a.point(V3::X), v3(2.0, 0.0, 1.0)));
    }
}
