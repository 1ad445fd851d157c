//! Deterministic random primitive soups shared by the benches, the tests and `cargo xtask`.
//!
//! A tiny generator (xorshift64*) keeps them free of extra dependencies and identical on every
//! machine, so that figures measured on them can be compared run to run.

use geometry::{Ray, Sphere, Triangle, Vec3};

/// xorshift64* (Vigna 2016): fast, deterministic, good enough for scattering primitives.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.max(1))
    }

    /// Uniform in `[0, 1)` with 24 random bits.
    pub fn next_f32(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32) / (1u64 << 24) as f32
    }

    /// Uniform in the unit cube.
    pub fn unit_vec(&mut self) -> Vec3 {
        Vec3::new(self.next_f32(), self.next_f32(), self.next_f32())
    }
}

/// `n` small triangles scattered through the unit cube, edges about `2.5 / n^(1/3)` long, so
/// that the density of the soup does not depend on `n`.
pub fn random_triangles(n: usize, seed: u64) -> Vec<Triangle> {
    let mut rng = Rng::new(seed);
    let size = 2.5 / (n.max(1) as f32).cbrt();
    (0..n)
        .map(|_| {
            let p = rng.unit_vec();
            let a = p + (rng.unit_vec() - 0.5) * size;
            let b = p + (rng.unit_vec() - 0.5) * size;
            Triangle::new(p, a, b)
        })
        .collect()
}

/// `n` spheres scattered through the unit cube, radii about `0.6 / n^(1/3)`.
pub fn random_spheres(n: usize, seed: u64) -> Vec<Sphere> {
    let mut rng = Rng::new(seed);
    let r = 0.6 / (n.max(1) as f32).cbrt();
    (0..n)
        .map(|_| Sphere::new(rng.unit_vec(), r * (0.5 + rng.next_f32())))
        .collect()
}

/// `n` rays from a point in front of the unit cube toward random points inside it.
pub fn random_rays(n: usize, seed: u64) -> Vec<Ray> {
    let mut rng = Rng::new(seed);
    let eye = Vec3::new(0.5, 0.5, -2.0);
    (0..n)
        .map(|_| Ray::new(eye, rng.unit_vec() - eye))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn soups_are_deterministic_and_in_the_cube() {
        let a = random_triangles(100, 7);
        assert_eq!(a, random_triangles(100, 7));
        assert_ne!(a, random_triangles(100, 8));
        let mut rng = Rng::new(3);
        for _ in 0..1000 {
            let x = rng.next_f32();
            assert!((0.0..1.0).contains(&x));
        }
        for s in random_spheres(100, 1) {
            assert!(s.radius > 0.0 && s.center.cmpge(Vec3::ZERO).all());
        }
    }
}
