//! SPD's `mount`: a fractal mountain (Carpenter's midpoint displacement on a square grid) with a
//! pyramid of four glass spheres in front of it, one light.
//!
//! Rebuilt from the facts of Eric Haines' `mount.c` (SPD 3.x), with its original ("faulty")
//! hash, which the SPD keeps for comparing ray tracers: the square `[-1, 1]²` at height 0 is
//! split `SF` times; each split moves the four edge midpoints by `h R g` and the centre by
//! `1.4142136 h R g`, where `h` is half the square's side, `R = sqrt(r² - 1)` with
//! `r = 2 / 2^(1 / (D - 1))` for the fractal dimension `D = 2.2`, and `g` the portable Gaussian
//! deviate of *Numerical Recipes*' GASDEV that SPD's library uses (`lib_gauss_rand`), seeded by
//! `21 + hash(x, y)` of the midpoint's grid coordinates. The finest squares are two triangles
//! each. The spheres (radius 0.17) touch: one on top of three, the pyramid centred at
//! (-0.8, 0.8, 1).

use super::math::{v3, M3, V3};
use super::{empty_scene, material, phong_power, MeshBuilder, View, SPD_BACKGROUND};
use scene::{Scene, SphereDesc};

/// SPD's default size factor: 8192 triangles.
pub const MOUNT_SIZE_FACTOR: u32 = 6;

/// The largest size factor [`mount`] accepts: SPD's hash shifts by `23 - SF`, `15 - SF` and
/// `7 - SF` bits.
pub const MAX_MOUNT_SIZE_FACTOR: u32 = 7;

/// The fractal dimension, between 2 and 3: the roughness of the mountain.
const FRACTAL_DIMENSION: f64 = 2.2;
/// SPD's choice of mountain (an offset of every seed).
const MOUNTAIN_NO: u64 = 21;
/// The centre's displacement against the edges', as SPD writes it (a rounded sqrt 2: the
/// mountain's heights follow this literal).
#[allow(clippy::approx_constant)]
const CENTRE_RISE: f64 = 1.4142136;
/// The square the mountain covers: corner and width.
const CORNER: f64 = -1.0;
const WIDTH: f64 = 2.0;

/// SPD's mountain at `size_factor` (its default is [`MOUNT_SIZE_FACTOR`]): `2 · 4^SF` triangles
/// and four glass spheres, one light, SPD's view, at 512 x 512 as SPD writes it.
///
/// # Panics
/// When `size_factor` is 0 or above [`MAX_MOUNT_SIZE_FACTOR`].
pub fn mount(size_factor: u32) -> Scene {
    assert!(
        (1..=MAX_MOUNT_SIZE_FACTOR).contains(&size_factor),
        "mount size factor {size_factor} is not in 1..={MAX_MOUNT_SIZE_FACTOR}"
    );
    let view = View {
        from: v3(-1.6, 1.6, 1.7),
        at: v3(0.0, 0.0, 0.0),
        up: v3(0.0, 0.0, 1.0),
        angle_deg: 45.0,
        hither: 0.01,
    };
    let mut scene = empty_scene(view, SPD_BACKGROUND, &[v3(-100.0, -100.0, 100.0)]);
    scene.resolution = Some((512, 512));
    scene.materials = vec![
        // Crystal: clear white, Kd 0.1, Ks 0.1, highlight angle 6.7 degrees, T 0.9, index 1.5.
        material([1.0, 1.0, 1.0, 0.1, 0.1, phong_power(6.7), 0.9, 1.5]),
        // The mountain: grey, matte.
        material([0.5, 0.45, 0.35, 1.0, 0.0, phong_power(0.0), 0.0, 0.0]),
    ];
    scene.spheres = pyramid(v3(-0.8, 0.8, 1.0), 0.17);

    let n = 1u32 << size_factor;
    let mut grid = Grid {
        size_factor,
        points: f64::from(n),
        roughness: {
            let ratio = 2.0 / (2f64.ln() / (FRACTAL_DIMENSION - 1.0)).exp();
            (ratio * ratio - 1.0).sqrt()
        },
        mesh: MeshBuilder::with_capacity(false, 6 << (2 * size_factor), 2 << (2 * size_factor)),
    };
    grid.grow(n, 0, 0, [0.0; 4]);
    scene.meshes = vec![grid.mesh.finish(1)];
    scene
}

/// Four touching spheres of radius `r`: one at `centre + (0, 0, r sqrt(3/2))`, three below it
/// at that offset turned by acos(-1/3) about (1, 1, 0)/√2 and then by 0, 120 and 240 degrees
/// about z.
fn pyramid(centre: V3, r: f64) -> Vec<SphereDesc> {
    let top = v3(0.0, 0.0, r * 1.5f64.sqrt());
    let axis = v3(1.0, 1.0, 0.0).normalize();
    let base = M3::rotation(axis, (-1.0f64 / 3.0).acos()) * top;
    let sphere = |c: V3| SphereDesc {
        center: c.dvec(),
        radius: r,
        material: 0,
    };
    let mut out = vec![sphere(centre + top)];
    for i in 0..3 {
        let turn = M3::rotation(V3::Z, f64::from(i) * 2.0 * std::f64::consts::PI / 3.0);
        out.push(sphere(centre + turn * base));
    }
    out
}

/// SPD's original hash of grid coordinates to a seed (16 bits), for size factor `c`.
fn hash(a: u64, b: u64, c: u32) -> u64 {
    ((a << (23 - c)) + (b << (15 - c)) + (a << (7 - c))) & 0xffff
}

/// The portable Gaussian deviate of SPD's `lib_gauss_rand` (*Numerical Recipes*' GASDEV over a
/// small linear congruential generator), from `seed`.
fn gauss(seed: u64) -> f64 {
    const M1: u64 = 134_456;
    const IA1: u64 = 8121;
    const IC1: u64 = 28_411;
    let mut ix2 = seed;
    loop {
        let ix1 = (IC1 + ix2 * IA1) % M1;
        ix2 = (IC1 + ix1 * IA1) % M1;
        let v1 = ix1 as f64 * 2.0 / M1 as f64 - 1.0;
        let v2 = ix2 as f64 * 2.0 / M1 as f64 - 1.0;
        let r = v1 * v1 + v2 * v2;
        if r < 1.0 {
            return v1 * (-2.0 * r.ln() / r).sqrt();
        }
    }
}

/// The midpoint displacement's state: the grid size and the mesh being written.
struct Grid {
    size_factor: u32,
    points: f64,
    roughness: f64,
    mesh: MeshBuilder,
}

impl Grid {
    /// The square of `width` cells at grid point `(x, y)` with corner heights `z` (lower left,
    /// lower right, upper right, upper left): two triangles, or four squares with displaced
    /// midpoints, in SPD's order.
    fn grow(&mut self, width: u32, x: u32, y: u32, z: [f64; 4]) {
        let [ll, lr, ur, ul] = z;
        if width == 1 {
            let at = |i: u32| CORNER + f64::from(i) * WIDTH / self.points;
            let (l, r, b, u) = (at(x), at(x + 1), at(y), at(y + 1));
            let c = [v3(l, b, ll), v3(r, b, lr), v3(r, u, ur), v3(l, u, ul)];
            for tri in [[0, 1, 2], [2, 3, 0]] {
                let v = tri.map(|k| self.mesh.vertex(c[k], None));
                self.mesh.triangle(v[0], v[1], v[2]);
            }
            return;
        }
        let half = width >> 1;
        let rise = f64::from(half) * WIDTH / self.points * self.roughness;
        let sf = self.size_factor;
        let g = |a: u32, b: u32| gauss(MOUNTAIN_NO + hash(u64::from(a), u64::from(b), sf));
        let lower = (ll + lr) / 2.0 + rise * g(x + half, y);
        let right = (lr + ur) / 2.0 + rise * g(x + width, y + half);
        let upper = (ur + ul) / 2.0 + rise * g(x + half, y + width);
        let left = (ul + ll) / 2.0 + rise * g(x, y + half);
        let middle = (ll + lr + ur + ul) / 4.0 + CENTRE_RISE * rise * g(x + half, y + half);
        self.grow(half, x, y, [ll, lower, middle, left]);
        self.grow(half, x + half, y, [lower, lr, right, middle]);
        self.grow(half, x + half, y + half, [middle, right, ur, upper]);
        self.grow(half, x, y + half, [left, middle, upper, ul]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_touching_spheres() {
        let s = mount(MOUNT_SIZE_FACTOR);
        assert_eq!(s.triangle_count(), 8192);
        assert_eq!(s.spheres.len(), 4);
        for (i, a) in s.spheres.iter().enumerate() {
            for b in &s.spheres[i + 1..] {
                let d = (a.center - b.center).length();
                assert!((d - 0.34).abs() < 1e-12, "{d}");
            }
        }
        assert!(s.materials[0].is_transmitter());
    }

    #[test]
    fn the_gaussian_deviates_look_gaussian() {
        let xs: Vec<f64> = (0..60_000).map(gauss).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / xs.len() as f64;
        assert!(mean.abs() < 0.05 && (var - 1.0).abs() < 0.1, "{mean} {var}");
    }

    /// SPD's hash repeats (its comment says so): seeds stay in 16 bits and depend on `a` and
    /// `b` through overlapping shifts.
    #[test]
    fn the_hash_is_spds() {
        // (1 << 17) + (1 << 1): the high bit falls off.
        assert_eq!(hash(1, 0, 6), 2);
        assert_eq!(hash(0, 1, 6), 1 << 9);
        assert!((0..64).all(|a| (0..64).all(|b| hash(a, b, 6) <= 0xffff)));
    }
}
