//! Double-double 3-vectors for the oracle: [`D3`] over `twofloat::TwoFloat` (about 106 bits
//! of significand, Dekker's and Knuth's error-free transformations), so that the oracle's
//! rounding sits some thirty orders of magnitude below the f32 and f64 renders it judges.

use std::ops::{Add, Mul, Neg, Sub};
use twofloat::TwoFloat;

/// A double-double scalar.
pub type Dd = TwoFloat;

/// `x` as a double-double (exact).
pub fn dd(x: f64) -> Dd {
    TwoFloat::from_f64(x)
}

/// `x / y` in double-double: the quotient of the high words refined twice by the exact
/// remainder (long division, as Joldes, Muller and Popescu's Algorithm 17, 2017, with a second
/// correction). `twofloat`'s own `/` computes its reciprocal's residual `1 - y th` without a
/// fused multiply-add where none is compiled in, which leaves it with f64's accuracy only.
pub fn div(x: Dd, y: Dd) -> Dd {
    let q1 = x.hi() / y.hi();
    let r = x - y * q1;
    let q2 = r.hi() / y.hi();
    let r = r - y * q2;
    let q3 = r.hi() / y.hi();
    dd(q1) + q2 + q3
}

/// A 3-vector of double-doubles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct D3 {
    pub x: Dd,
    pub y: Dd,
    pub z: Dd,
}

impl D3 {
    pub fn new(x: Dd, y: Dd, z: Dd) -> D3 {
        D3 { x, y, z }
    }

    /// A vector of f64 components (exact).
    pub fn of(v: glam::DVec3) -> D3 {
        D3::new(dd(v.x), dd(v.y), dd(v.z))
    }

    /// The vector rounded to f64.
    pub fn hi(self) -> glam::DVec3 {
        glam::DVec3::new(self.x.hi(), self.y.hi(), self.z.hi())
    }

    pub fn dot(self, o: D3) -> Dd {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    pub fn cross(self, o: D3) -> D3 {
        D3::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }

    pub fn length(self) -> Dd {
        self.dot(self).sqrt()
    }

    /// The unit vector along `self` (NaN for zero).
    pub fn normalize(self) -> D3 {
        self * div(dd(1.0), self.length())
    }
}

impl Add for D3 {
    type Output = D3;
    fn add(self, o: D3) -> D3 {
        D3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl Sub for D3 {
    type Output = D3;
    fn sub(self, o: D3) -> D3 {
        D3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl Mul<Dd> for D3 {
    type Output = D3;
    fn mul(self, s: Dd) -> D3 {
        D3::new(self.x * s, self.y * s, self.z * s)
    }
}

impl Neg for D3 {
    type Output = D3;
    fn neg(self) -> D3 {
        D3::new(-self.x, -self.y, -self.z)
    }
}
