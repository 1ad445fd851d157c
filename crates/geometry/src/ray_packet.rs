//! Four rays at once: [`RayPacket`], the lanes of four [`Ray`]s per axis, and [`ShearedLanes`],
//! the watertight triangle test's per-ray constants four lanes at a time (the packet side of
//! `ray.rs`), with the conversions between four vectors and lanes per axis.

use super::{Lanes, Ray, Vec3};
use crate::lanes::Mask4;

/// Four vectors as lanes per axis: lane `l` of `[x, y, z]` is `v[l]`'s coordinate.
#[inline]
pub fn vec3_lanes(v: [Vec3; 4]) -> [Lanes; 3] {
    let a = v.map(|p| p.to_array());
    [0, 1, 2].map(|k| Lanes::from_array(a.map(|p| p[k])))
}

/// Lanes per axis as four vectors, the inverse of [`vec3_lanes`].
#[inline]
pub fn lane_vec3s(v: [Lanes; 3]) -> [Vec3; 4] {
    let [x, y, z] = v.map(Lanes::to_array);
    std::array::from_fn(|l| Vec3::new(x[l], y[l], z[l]))
}

/// Four rays traced together, lane by lane per axis, with the lane constants of the watertight
/// triangle test when the active rays share its axis permutation (as coherent rays do).
///
/// A lane's [`Ray`] is not stored: [`RayPacket::ray`] rebuilds it, bit for bit, from its origin,
/// direction and inverse direction, for the rare test that needs it alone. So a packet can be
/// made from four rays ([`RayPacket::new`]) or straight from lanes computed four at a time
/// ([`RayPacket::from_lanes`]), without going through four `Ray`s.
#[derive(Clone, Copy, Debug)]
pub struct RayPacket {
    /// The rays' origins, directions and inverse directions, per axis.
    pub origin: [Lanes; 3],
    pub dir: [Lanes; 3],
    pub inv_dir: [Lanes; 3],
    /// The lanes `sheared` was made for.
    pub active: Mask4,
    /// `None` when two active rays permute the axes differently: then each is tested alone.
    pub sheared: Option<ShearedLanes>,
}

/// The shared permutation `[kx, ky, kz]` and, per lane, the origin's permuted coordinates and
/// the shear constants `sx, sy, sz` (see [`Ray`]).
#[derive(Clone, Copy, Debug)]
pub struct ShearedLanes {
    pub k: [usize; 3],
    pub origin: [Lanes; 3],
    pub shear: [Lanes; 3],
}

impl RayPacket {
    /// The packet of `rays`, of which the lanes of `active` are traced.
    pub fn new(rays: &[Ray; 4], active: Mask4) -> Self {
        Self::from_lanes(
            vec3_lanes(rays.each_ref().map(|r| r.origin)),
            vec3_lanes(rays.each_ref().map(|r| r.dir)),
            vec3_lanes(rays.each_ref().map(|r| r.inv_dir)),
            active,
        )
    }

    /// The packet of the rays `origin + t dir` with `inv_dir = 1 / dir` (lane by lane, as
    /// [`Ray::with_inverse`] requires), of which the lanes of `active` are traced.
    #[inline]
    pub fn from_lanes(
        origin: [Lanes; 3],
        dir: [Lanes; 3],
        inv_dir: [Lanes; 3],
        active: Mask4,
    ) -> Self {
        RayPacket {
            sheared: ShearedLanes::of(&origin, &dir, &inv_dir, active),
            origin,
            dir,
            inv_dir,
            active,
        }
    }

    /// The packet with only the lanes of `active` (a subset of its own) left to trace: the
    /// shared permutation is that of the remaining lanes.
    pub fn narrowed(self, active: Mask4) -> Self {
        RayPacket {
            active,
            sheared: ShearedLanes::of(&self.origin, &self.dir, &self.inv_dir, active),
            ..self
        }
    }

    /// Lane `l`'s ray: the [`Ray`] it was made from, bit for bit.
    #[inline]
    pub fn ray(&self, l: usize) -> Ray {
        let at = |v: &[Lanes; 3]| Vec3::from_array(v.map(|c| c.to_array()[l]));
        Ray::with_inverse(at(&self.origin), at(&self.dir), at(&self.inv_dir))
    }
}

impl ShearedLanes {
    /// The lane constants of the watertight test, when the rays of `active` share its axis
    /// permutation: [`Ray::with_inverse`]'s choice and constants, four lanes at a time.
    #[inline]
    fn of(
        origin: &[Lanes; 3],
        dir: &[Lanes; 3],
        inv_dir: &[Lanes; 3],
        active: Mask4,
    ) -> Option<Self> {
        let active = active & 0b1111;
        let [ax, ay, az] = dir.map(Lanes::abs);
        // `kz`: x when |x| is largest, else y when |y| >= |z|, else z; ties as the scalar test.
        let x_largest = ax.ge(ay) & ax.ge(az);
        let y_largest = !x_largest & ay.ge(az);
        let kz = if x_largest & active == active {
            0
        } else if y_largest & active == active {
            1
        } else if (x_largest | y_largest) & active == 0 {
            2
        } else {
            return None;
        };
        let negative = dir[kz].lt(Lanes::splat(0.0)) & active;
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if negative == active && active != 0 {
            std::mem::swap(&mut kx, &mut ky);
        } else if negative != 0 {
            return None;
        }
        let sz = inv_dir[kz];
        Some(ShearedLanes {
            k: [kx, ky, kz],
            origin: [origin[kx], origin[ky], origin[kz]],
            shear: [dir[kx] * sz, dir[ky] * sz, sz],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Real, RealBits};
    use super::*;
    use proptest::prelude::*;

    /// Every field of a ray, as bits.
    fn bits(r: &Ray) -> ([RealBits; 9], [usize; 3], [RealBits; 3]) {
        let v = [r.origin, r.dir, r.inv_dir].map(|v| v.to_array().map(Real::to_bits));
        (
            [v[0], v[1], v[2]].concat().try_into().unwrap(),
            [r.kx, r.ky, r.kz],
            [r.sx, r.sy, r.sz].map(Real::to_bits),
        )
    }

    /// Components that tie in magnitude, change sign or vanish, where the permutation's choice
    /// is decided by its tie rules.
    fn component() -> impl Strategy<Value = Real> {
        prop_oneof![
            Just(1.0 as Real),
            Just(-1.0),
            Just(0.0),
            Just(-0.0),
            Just(0.5),
            -2.0 as Real..2.0
        ]
    }

    proptest! {
        /// A lane's ray is the ray the packet was made from, field for field, and the shared
        /// permutation is there exactly when the active rays share theirs, with their constants.
        #[test]
        fn lanes_rebuild_their_rays_and_share_their_permutation(
            d in prop::array::uniform4(prop::array::uniform3(component())),
            o in prop::array::uniform4(prop::array::uniform3(-5.0 as Real..5.0)),
            active in 0u32..16,
        ) {
            let rays: [Ray; 4] = std::array::from_fn(|l| {
                let dir = Vec3::from(d[l]);
                Ray::new(Vec3::from(o[l]), if dir == Vec3::ZERO { Vec3::X } else { dir })
            });
            let packet = RayPacket::new(&rays, active);
            for (l, ray) in rays.iter().enumerate() {
                prop_assert_eq!(bits(&packet.ray(l)), bits(ray));
            }
            let lanes: Vec<usize> = (0..4).filter(|l| active >> l & 1 != 0).collect();
            let k = |r: &Ray| [r.kx, r.ky, r.kz];
            let shared = lanes.iter().all(|&l| k(&rays[l]) == k(&rays[lanes.first().copied().unwrap_or(0)]));
            prop_assert_eq!(packet.sheared.is_some(), shared || lanes.is_empty());
            if let (Some(s), Some(&first)) = (packet.sheared, lanes.first()) {
                prop_assert_eq!(s.k, k(&rays[first]));
                for &l in &lanes {
                    let r = &rays[l];
                    let at = |v: &[Lanes; 3]| v.map(|c| c.to_array()[l].to_bits());
                    prop_assert_eq!(at(&s.shear), [r.sx, r.sy, r.sz].map(Real::to_bits));
                    prop_assert_eq!(at(&s.origin), [r.kx, r.ky, r.kz].map(|a| r.origin[a].to_bits()));
                }
                // Narrowed to one lane, the permutation is that lane's.
                let one = packet.narrowed(1 << first);
                prop_assert_eq!(one.sheared.map(|s| s.k), Some(k(&rays[first])));
            }
        }
    }
}
