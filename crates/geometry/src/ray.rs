//! The ray, [`Ray`]: origin and direction with the per-ray constants (inverse direction, the
//! watertight test's axis permutation and shear) that every intersection test shares.

use super::{Real, Vec3};

/// A ray `origin + t * dir`, with the per-ray constants that the intersection tests share.
///
/// The constructor precomputes the inverse direction (for slab tests and split planes) and the
/// shear of Woop, Benthin and Wald, "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013,
/// so that no per-primitive work repeats per-ray work.
///
/// # Numerical robustness
/// A zero direction component (+0 or -0) gives an infinite inverse component of the same sign;
/// every consumer in this workspace handles that. The direction need not be normalised but must
/// be finite and non-zero (checked in debug builds).
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    pub origin: Vec3,
    pub dir: Vec3,
    pub inv_dir: Vec3,
    /// Index of the largest direction component (the "z" of the sheared space) and the other two.
    pub(crate) kx: usize,
    pub(crate) ky: usize,
    pub(crate) kz: usize,
    /// Shear constants: `dir[kx]/dir[kz]`, `dir[ky]/dir[kz]`, `1/dir[kz]`.
    pub(crate) sx: Real,
    pub(crate) sy: Real,
    pub(crate) sz: Real,
}

impl Ray {
    /// Builds a ray and its per-ray constants.
    #[inline]
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Ray::with_inverse(origin, dir, dir.recip())
    }

    /// [`Ray::new`] given `inv_dir = dir.recip()` computed elsewhere (four rays at once, say):
    /// the same ray, bit for bit.
    #[inline]
    pub fn with_inverse(origin: Vec3, dir: Vec3, inv_dir: Vec3) -> Self {
        debug_assert!(origin.is_finite() && dir.is_finite(), "non-finite ray");
        debug_assert!(dir != Vec3::ZERO, "zero ray direction");
        let abs = dir.abs();
        let kz = if abs.x >= abs.y && abs.x >= abs.z {
            0
        } else if abs.y >= abs.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Keep the winding of the sheared triangle independent of the direction's sign.
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        // `1 / dir[kz]`, already in `inv_dir`.
        let sz = inv_dir[kz];
        Ray {
            origin,
            dir,
            inv_dir,
            kx,
            ky,
            kz,
            sx: dir[kx] * sz,
            sy: dir[ky] * sz,
            sz,
        }
    }

    /// The point at distance `t`.
    #[inline]
    pub fn at(&self, t: Real) -> Vec3 {
        self.origin + self.dir * t
    }
}
