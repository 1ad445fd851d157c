//! Four scalars at once, for ray packets: [`F32x4`] (one SSE register on x86-64) and [`F64x4`]
//! (two SSE2 registers), arrays on other targets.
//!
//! Every operation gives, lane for lane, the value of the scalar operation it replaces (`+`,
//! `-`, `*`, `f32::min`, `f32::max`, `f32::abs`, the comparisons), NaN included, so that a
//! packet decides exactly as the single ray would. (Only the sign of a zero that `min` or `max`
//! picks between `0.0` and `-0.0` may differ, which IEEE leaves open and no comparison sees.)
//! Comparisons return a lane mask: bit `l` set when lane `l` compares true.
//!
//! The lanes are written here rather than taken from `wide` or `pulp`. `wide` compiles the same
//! SSE2 instructions with the same results, but its current releases need a newer Rust than the
//! workspace's 1.87, it leaves the NaN rule of its one-instruction `fast_min`/`fast_max`
//! unspecified (the walks rely on "NaN gives the second operand", which spelled out costs four
//! instructions there), it has no f32/f64 lane conversions nor f64 to i32 truncation, and its
//! f64 select from a lane bitmask made a walk-like kernel a third slower. `pulp` dispatches at
//! run time to AVX2, AVX-512 or scalar code of varying width, which does not suit a four-ray
//! packet whose answers must be the same on every machine, and its fixed-width SSE form is these
//! intrinsics behind a token that itself needs `unsafe` to make.

/// Bit `l` set for each lane `l` of four.
pub type Mask4 = u32;

/// The operations a packet needs, as arrays: [`F32x4`] and [`F64x4`] where there is no SSE.
#[cfg_attr(target_arch = "x86_64", allow(unused_macros))]
macro_rules! portable_lanes {
    ($name:ident, $t:ty) => {
        /// Four lanes, as an array: the portable form.
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[repr(C, align(16))]
        pub struct $name(pub [$t; 4]);

        impl $name {
            /// Whether the lanes are one SIMD register (here: no, an array).
            pub const SIMD: bool = false;
            /// Every lane `+0.0`.
            pub const ZERO: Self = $name([0.0; 4]);

            #[inline(always)]
            pub fn splat(x: $t) -> Self {
                $name([x; 4])
            }
            #[inline(always)]
            pub fn from_array(a: [$t; 4]) -> Self {
                $name(a)
            }
            #[inline(always)]
            pub fn to_array(self) -> [$t; 4] {
                self.0
            }
            #[inline(always)]
            fn zip(self, o: Self, f: impl Fn($t, $t) -> $t) -> Self {
                $name(std::array::from_fn(|l| f(self.0[l], o.0[l])))
            }
            #[inline(always)]
            fn test(self, o: Self, f: impl Fn($t, $t) -> bool) -> Mask4 {
                (0..4).fold(0, |m, l| m | (f(self.0[l], o.0[l]) as Mask4) << l)
            }
            /// `self[l].min(o[l])`.
            #[inline(always)]
            pub fn min(self, o: Self) -> Self {
                self.zip(o, <$t>::min)
            }
            /// `self[l].max(o[l])`.
            #[inline(always)]
            pub fn max(self, o: Self) -> Self {
                self.zip(o, <$t>::max)
            }
            /// `self[l]` where it is below `o[l]`, else `o[l]` (also where either is NaN): one
            /// `minps` on x86-64, for operands whose NaN rule the caller has chosen.
            #[inline(always)]
            pub fn min_or_second(self, o: Self) -> Self {
                self.zip(o, |a, b| if a < b { a } else { b })
            }
            /// `self[l]` where it is above `o[l]`, else `o[l]` (also where either is NaN).
            #[inline(always)]
            pub fn max_or_second(self, o: Self) -> Self {
                self.zip(o, |a, b| if a > b { a } else { b })
            }
            #[inline(always)]
            pub fn abs(self) -> Self {
                $name(self.0.map(<$t>::abs))
            }
            #[inline(always)]
            pub fn sqrt(self) -> Self {
                $name(self.0.map(<$t>::sqrt))
            }
            /// `self[l].copysign(sign[l])`.
            #[inline(always)]
            pub fn copysign(self, sign: Self) -> Self {
                self.zip(sign, <$t>::copysign)
            }
            #[inline(always)]
            pub fn le(self, o: Self) -> Mask4 {
                self.test(o, |a, b| a <= b)
            }
            #[inline(always)]
            pub fn ge(self, o: Self) -> Mask4 {
                self.test(o, |a, b| a >= b)
            }
            #[inline(always)]
            pub fn lt(self, o: Self) -> Mask4 {
                self.test(o, |a, b| a < b)
            }
            #[inline(always)]
            pub fn eq(self, o: Self) -> Mask4 {
                self.test(o, |a, b| a == b)
            }
            /// Lane `l` of `yes` where `mask` has bit `l`, else of `no`.
            #[inline(always)]
            pub fn select(mask: Mask4, yes: Self, no: Self) -> Self {
                $name(std::array::from_fn(|l| {
                    if mask >> l & 1 != 0 {
                        yes.0[l]
                    } else {
                        no.0[l]
                    }
                }))
            }
        }

        impl std::ops::Add for $name {
            type Output = Self;
            #[inline(always)]
            fn add(self, o: Self) -> Self {
                self.zip(o, |a, b| a + b)
            }
        }
        impl std::ops::Sub for $name {
            type Output = Self;
            #[inline(always)]
            fn sub(self, o: Self) -> Self {
                self.zip(o, |a, b| a - b)
            }
        }
        impl std::ops::Mul for $name {
            type Output = Self;
            #[inline(always)]
            fn mul(self, o: Self) -> Self {
                self.zip(o, |a, b| a * b)
            }
        }
        impl std::ops::Div for $name {
            type Output = Self;
            #[inline(always)]
            fn div(self, o: Self) -> Self {
                self.zip(o, |a, b| a / b)
            }
        }
    };
}

#[cfg(not(target_arch = "x86_64"))]
portable_lanes!(F32x4, f32);
#[cfg(not(target_arch = "x86_64"))]
portable_lanes!(F64x4, f64);

#[cfg(target_arch = "x86_64")]
pub use sse::{F32x4, F64x4};

/// [`F32x4`] in one SSE register, [`F64x4`] in two. SSE2 is part of x86-64, so no feature
/// detection.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)] // SSE intrinsics are `unsafe fn`s; SSE2 is baseline on x86-64.
mod sse {
    use super::Mask4;
    use std::arch::x86_64::*;

    /// Four `f32` lanes in an SSE register.
    #[derive(Clone, Copy, Debug)]
    pub struct F32x4(__m128);

    impl PartialEq for F32x4 {
        fn eq(&self, o: &Self) -> bool {
            self.to_array() == o.to_array()
        }
    }

    // SAFETY (every `unsafe` block below): the intrinsics need SSE and SSE2, which every
    // x86-64 processor has; none of them touches memory.

    /// The lane mask `m` as a vector of all-ones / all-zeros lanes.
    #[inline(always)]
    fn lanes_of(m: Mask4) -> __m128 {
        unsafe {
            let bits = _mm_set_epi32(8, 4, 2, 1);
            let v = _mm_and_si128(_mm_set1_epi32(m as i32), bits);
            _mm_castsi128_ps(_mm_cmpeq_epi32(v, bits))
        }
    }

    /// `if nan(b) { a } else { m }` per lane: the NaN rule of `f32::min` and `f32::max` on
    /// top of `minps`/`maxps`, which answer their second operand when either is NaN.
    #[inline(always)]
    fn nan_takes_other(a: __m128, b: __m128, m: __m128) -> __m128 {
        unsafe {
            let b_nan = _mm_cmpunord_ps(b, b);
            _mm_or_ps(_mm_and_ps(b_nan, a), _mm_andnot_ps(b_nan, m))
        }
    }

    impl F32x4 {
        /// Whether the lanes are one SIMD register (here: yes).
        pub const SIMD: bool = true;
        /// Every lane `+0.0` (all bits zero), usable in constants.
        // SAFETY: `__m128` is four `f32`s; all-zero bits are `+0.0` in each.
        pub const ZERO: Self = F32x4(unsafe { std::mem::transmute::<[f32; 4], __m128>([0.0; 4]) });

        #[inline(always)]
        pub fn splat(x: f32) -> Self {
            F32x4(unsafe { _mm_set1_ps(x) })
        }
        #[inline(always)]
        pub fn from_array(a: [f32; 4]) -> Self {
            F32x4(unsafe { _mm_set_ps(a[3], a[2], a[1], a[0]) })
        }
        #[inline(always)]
        pub fn to_array(self) -> [f32; 4] {
            let v = self.0;
            unsafe {
                [
                    _mm_cvtss_f32(v),
                    _mm_cvtss_f32(_mm_shuffle_ps::<0b01>(v, v)),
                    _mm_cvtss_f32(_mm_shuffle_ps::<0b10>(v, v)),
                    _mm_cvtss_f32(_mm_shuffle_ps::<0b11>(v, v)),
                ]
            }
        }
        /// `self[l].min(o[l])`.
        #[inline(always)]
        pub fn min(self, o: Self) -> Self {
            F32x4(nan_takes_other(self.0, o.0, unsafe {
                _mm_min_ps(self.0, o.0)
            }))
        }
        /// `self[l].max(o[l])`.
        #[inline(always)]
        pub fn max(self, o: Self) -> Self {
            F32x4(nan_takes_other(self.0, o.0, unsafe {
                _mm_max_ps(self.0, o.0)
            }))
        }
        /// `self[l]` where it is below `o[l]`, else `o[l]` (also where either is NaN): one
        /// `minps`, for operands whose NaN rule the caller has chosen.
        #[inline(always)]
        pub fn min_or_second(self, o: Self) -> Self {
            F32x4(unsafe { _mm_min_ps(self.0, o.0) })
        }
        /// `self[l]` where it is above `o[l]`, else `o[l]` (also where either is NaN).
        #[inline(always)]
        pub fn max_or_second(self, o: Self) -> Self {
            F32x4(unsafe { _mm_max_ps(self.0, o.0) })
        }
        #[inline(always)]
        pub fn abs(self) -> Self {
            F32x4(unsafe { _mm_and_ps(self.0, _mm_castsi128_ps(_mm_set1_epi32(i32::MAX))) })
        }
        #[inline(always)]
        pub fn sqrt(self) -> Self {
            F32x4(unsafe { _mm_sqrt_ps(self.0) })
        }
        /// `self[l].copysign(sign[l])`: the magnitude's bits with the sign's sign bit.
        #[inline(always)]
        pub fn copysign(self, sign: Self) -> Self {
            unsafe {
                let magnitude = _mm_castsi128_ps(_mm_set1_epi32(i32::MAX));
                F32x4(_mm_or_ps(
                    _mm_and_ps(magnitude, self.0),
                    _mm_andnot_ps(magnitude, sign.0),
                ))
            }
        }
        #[inline(always)]
        pub fn le(self, o: Self) -> Mask4 {
            unsafe { _mm_movemask_ps(_mm_cmple_ps(self.0, o.0)) as Mask4 }
        }
        #[inline(always)]
        pub fn ge(self, o: Self) -> Mask4 {
            unsafe { _mm_movemask_ps(_mm_cmpge_ps(self.0, o.0)) as Mask4 }
        }
        #[inline(always)]
        pub fn lt(self, o: Self) -> Mask4 {
            unsafe { _mm_movemask_ps(_mm_cmplt_ps(self.0, o.0)) as Mask4 }
        }
        #[inline(always)]
        pub fn eq(self, o: Self) -> Mask4 {
            unsafe { _mm_movemask_ps(_mm_cmpeq_ps(self.0, o.0)) as Mask4 }
        }
        /// Lane `l` of `yes` where `mask` has bit `l`, else of `no`.
        #[inline(always)]
        pub fn select(mask: Mask4, yes: Self, no: Self) -> Self {
            let m = lanes_of(mask);
            F32x4(unsafe { _mm_or_ps(_mm_and_ps(m, yes.0), _mm_andnot_ps(m, no.0)) })
        }
    }

    impl std::ops::Add for F32x4 {
        type Output = Self;
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            F32x4(unsafe { _mm_add_ps(self.0, o.0) })
        }
    }
    impl std::ops::Sub for F32x4 {
        type Output = Self;
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            F32x4(unsafe { _mm_sub_ps(self.0, o.0) })
        }
    }
    impl std::ops::Mul for F32x4 {
        type Output = Self;
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            F32x4(unsafe { _mm_mul_ps(self.0, o.0) })
        }
    }
    impl std::ops::Div for F32x4 {
        type Output = Self;
        #[inline(always)]
        fn div(self, o: Self) -> Self {
            F32x4(unsafe { _mm_div_ps(self.0, o.0) })
        }
    }

    /// Four `f64` lanes in two SSE2 registers: lanes 0-1 and 2-3.
    #[derive(Clone, Copy, Debug)]
    pub struct F64x4(__m128d, __m128d);

    impl PartialEq for F64x4 {
        fn eq(&self, o: &Self) -> bool {
            self.to_array() == o.to_array()
        }
    }

    /// Lanes `2 * half` and `2 * half + 1` of the mask `m` as all-ones / all-zeros lanes.
    #[inline(always)]
    fn halves_of(m: Mask4, half: u32) -> __m128d {
        let bit = |i: u32| -(((m >> (2 * half + i)) & 1) as i64);
        unsafe { _mm_castsi128_pd(_mm_set_epi64x(bit(1), bit(0))) }
    }

    #[inline(always)]
    fn nan_takes_other_pd(a: __m128d, b: __m128d, m: __m128d) -> __m128d {
        unsafe {
            let b_nan = _mm_cmpunord_pd(b, b);
            _mm_or_pd(_mm_and_pd(b_nan, a), _mm_andnot_pd(b_nan, m))
        }
    }

    macro_rules! f64_lanes {
        ($f:expr, $a:expr) => {
            F64x4(unsafe { $f($a.0) }, unsafe { $f($a.1) })
        };
        ($f:expr, $a:expr, $b:expr) => {
            F64x4(unsafe { $f($a.0, $b.0) }, unsafe { $f($a.1, $b.1) })
        };
    }

    macro_rules! f64_mask {
        ($f:expr, $a:expr, $b:expr) => {
            unsafe {
                (_mm_movemask_pd($f($a.0, $b.0)) | _mm_movemask_pd($f($a.1, $b.1)) << 2) as Mask4
            }
        };
    }

    impl F64x4 {
        /// Whether the lanes are SIMD registers (here: yes, two).
        pub const SIMD: bool = true;
        /// Every lane `+0.0` (all bits zero), usable in constants.
        // SAFETY: `__m128d` is two `f64`s; all-zero bits are `+0.0` in each.
        pub const ZERO: Self = F64x4(
            unsafe { std::mem::transmute::<[f64; 2], __m128d>([0.0; 2]) },
            unsafe { std::mem::transmute::<[f64; 2], __m128d>([0.0; 2]) },
        );

        #[inline(always)]
        pub fn splat(x: f64) -> Self {
            let v = unsafe { _mm_set1_pd(x) };
            F64x4(v, v)
        }
        #[inline(always)]
        pub fn from_array(a: [f64; 4]) -> Self {
            unsafe { F64x4(_mm_set_pd(a[1], a[0]), _mm_set_pd(a[3], a[2])) }
        }
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            unsafe {
                [
                    _mm_cvtsd_f64(self.0),
                    _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)),
                    _mm_cvtsd_f64(self.1),
                    _mm_cvtsd_f64(_mm_unpackhi_pd(self.1, self.1)),
                ]
            }
        }
        /// `self[l].min(o[l])`.
        #[inline(always)]
        pub fn min(self, o: Self) -> Self {
            let m = f64_lanes!(_mm_min_pd, self, o);
            F64x4(
                nan_takes_other_pd(self.0, o.0, m.0),
                nan_takes_other_pd(self.1, o.1, m.1),
            )
        }
        /// `self[l]` where it is below `o[l]`, else `o[l]` (also where either is NaN): `minpd`.
        #[inline(always)]
        pub fn min_or_second(self, o: Self) -> Self {
            f64_lanes!(_mm_min_pd, self, o)
        }
        /// `self[l]` where it is above `o[l]`, else `o[l]` (also where either is NaN).
        #[inline(always)]
        pub fn max_or_second(self, o: Self) -> Self {
            f64_lanes!(_mm_max_pd, self, o)
        }
        /// `self[l].max(o[l])`.
        #[inline(always)]
        pub fn max(self, o: Self) -> Self {
            let m = f64_lanes!(_mm_max_pd, self, o);
            F64x4(
                nan_takes_other_pd(self.0, o.0, m.0),
                nan_takes_other_pd(self.1, o.1, m.1),
            )
        }
        #[inline(always)]
        pub fn abs(self) -> Self {
            let magnitude = unsafe { _mm_castsi128_pd(_mm_set1_epi64x(i64::MAX)) };
            F64x4(unsafe { _mm_and_pd(self.0, magnitude) }, unsafe {
                _mm_and_pd(self.1, magnitude)
            })
        }
        #[inline(always)]
        pub fn sqrt(self) -> Self {
            f64_lanes!(_mm_sqrt_pd, self)
        }
        /// `self[l].copysign(sign[l])`.
        #[inline(always)]
        pub fn copysign(self, sign: Self) -> Self {
            let magnitude = unsafe { _mm_castsi128_pd(_mm_set1_epi64x(i64::MAX)) };
            let pick = |m: __m128d, s: __m128d| unsafe {
                _mm_or_pd(_mm_and_pd(magnitude, m), _mm_andnot_pd(magnitude, s))
            };
            F64x4(pick(self.0, sign.0), pick(self.1, sign.1))
        }
        #[inline(always)]
        pub fn le(self, o: Self) -> Mask4 {
            f64_mask!(_mm_cmple_pd, self, o)
        }
        #[inline(always)]
        pub fn ge(self, o: Self) -> Mask4 {
            f64_mask!(_mm_cmpge_pd, self, o)
        }
        #[inline(always)]
        pub fn lt(self, o: Self) -> Mask4 {
            f64_mask!(_mm_cmplt_pd, self, o)
        }
        #[inline(always)]
        pub fn eq(self, o: Self) -> Mask4 {
            f64_mask!(_mm_cmpeq_pd, self, o)
        }
        /// Lane `l` of `yes` where `mask` has bit `l`, else of `no`.
        #[inline(always)]
        pub fn select(mask: Mask4, yes: Self, no: Self) -> Self {
            let pick = |m: __m128d, y: __m128d, n: __m128d| unsafe {
                _mm_or_pd(_mm_and_pd(m, y), _mm_andnot_pd(m, n))
            };
            F64x4(
                pick(halves_of(mask, 0), yes.0, no.0),
                pick(halves_of(mask, 1), yes.1, no.1),
            )
        }
    }

    impl std::ops::Add for F64x4 {
        type Output = Self;
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            f64_lanes!(_mm_add_pd, self, o)
        }
    }
    impl std::ops::Sub for F64x4 {
        type Output = Self;
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            f64_lanes!(_mm_sub_pd, self, o)
        }
    }
    impl std::ops::Mul for F64x4 {
        type Output = Self;
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            f64_lanes!(_mm_mul_pd, self, o)
        }
    }
    impl std::ops::Div for F64x4 {
        type Output = Self;
        #[inline(always)]
        fn div(self, o: Self) -> Self {
            f64_lanes!(_mm_div_pd, self, o)
        }
    }

    impl F64x4 {
        /// [`F32x4::bin_indices`] for f64 lanes.
        #[inline(always)]
        pub fn bin_indices(self, top: f64) -> [u32; 4] {
            unsafe {
                let (zero, top) = (_mm_setzero_pd(), _mm_set1_pd(top));
                let lo = _mm_cvttpd_epi32(_mm_min_pd(_mm_max_pd(self.0, zero), top));
                let hi = _mm_cvttpd_epi32(_mm_min_pd(_mm_max_pd(self.1, zero), top));
                std::mem::transmute::<__m128i, [u32; 4]>(_mm_unpacklo_epi64(lo, hi))
            }
        }
    }

    impl F32x4 {
        /// `(self[l] as i32).clamp(0, top as i32) as u32` per lane, for `top` a whole number
        /// below 2^24: clamped as floats (NaN goes to 0, as the cast sends it), then truncated.
        #[inline(always)]
        pub fn bin_indices(self, top: f32) -> [u32; 4] {
            unsafe {
                let c = _mm_min_ps(_mm_max_ps(self.0, _mm_setzero_ps()), _mm_set1_ps(top));
                std::mem::transmute::<__m128i, [u32; 4]>(_mm_cvttps_epi32(c))
            }
        }
        /// `self[l] as f64`.
        #[inline(always)]
        pub fn widen(self) -> F64x4 {
            unsafe {
                F64x4(
                    _mm_cvtps_pd(self.0),
                    _mm_cvtps_pd(_mm_movehl_ps(self.0, self.0)),
                )
            }
        }
        /// `w[l] as f32` (rounded to nearest, as `as` rounds).
        #[inline(always)]
        pub fn from_wide(w: F64x4) -> Self {
            unsafe { F32x4(_mm_movelh_ps(_mm_cvtpd_ps(w.0), _mm_cvtpd_ps(w.1))) }
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl F32x4 {
    /// `(self[l] as i32).clamp(0, top as i32) as u32` per lane.
    #[inline(always)]
    pub fn bin_indices(self, top: f32) -> [u32; 4] {
        self.0.map(|x| (x as i32).clamp(0, top as i32) as u32)
    }
    /// `self[l] as f64`.
    #[inline(always)]
    pub fn widen(self) -> F64x4 {
        F64x4(self.0.map(|x| x as f64))
    }
    /// `w[l] as f32`.
    #[inline(always)]
    pub fn from_wide(w: F64x4) -> Self {
        F32x4(w.0.map(|x| x as f32))
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl F64x4 {
    /// `(self[l] as i32).clamp(0, top as i32) as u32` per lane.
    #[inline(always)]
    pub fn bin_indices(self, top: f64) -> [u32; 4] {
        self.0.map(|x| (x as i32).clamp(0, top as i32) as u32)
    }
}

impl F64x4 {
    /// The lanes themselves: [`F32x4::widen`] for the f64 build.
    #[inline(always)]
    pub fn widen(self) -> F64x4 {
        self
    }
    /// The lanes themselves: [`F32x4::from_wide`] for the f64 build.
    #[inline(always)]
    pub fn from_wide(w: F64x4) -> Self {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_constants_are_positive_zeros() {
        assert_eq!(F32x4::ZERO.to_array().map(f32::to_bits), [0; 4]);
        assert_eq!(F64x4::ZERO.to_array().map(f64::to_bits), [0; 4]);
    }

    /// Every lane operation against its scalar, bit for bit, over pairs of awkward values.
    macro_rules! lanes_match {
        ($name:ident, $lanes:ident, $t:ident) => {
            #[test]
            fn $name() {
                let odd: [$t; 8] = [
                    0.0,
                    -0.0,
                    1.5,
                    -2.25,
                    $t::INFINITY,
                    $t::NEG_INFINITY,
                    $t::NAN,
                    $t::MIN_POSITIVE / 4.0,
                ];
                for (i, &x) in odd.iter().enumerate() {
                    let a = [x, odd[(i + 1) % 8], odd[(i + 3) % 8], odd[(i + 5) % 8]];
                    for &y in &odd {
                        let b = [y, odd[(i + 2) % 8], odd[(i + 4) % 8], odd[(i + 7) % 8]];
                        let (va, vb) = ($lanes::from_array(a), $lanes::from_array(b));
                        let same = |v: $lanes, f: fn($t, $t) -> $t| {
                            let got = v.to_array();
                            for l in 0..4 {
                                let (g, w) = (got[l], f(a[l], b[l]));
                                // NaN payloads may differ, NaN-ness may not; so may the sign of
                                // a zero that min or max picks.
                                let zeros = g == 0.0 && w == 0.0;
                                assert!(
                                    g.to_bits() == w.to_bits()
                                        || (g.is_nan() && w.is_nan())
                                        || zeros,
                                    "{a:?} {b:?}"
                                );
                            }
                        };
                        same(va + vb, |p, q| p + q);
                        same(va - vb, |p, q| p - q);
                        same(va * vb, |p, q| p * q);
                        same(va / vb, |p, q| p / q);
                        same(va.min(vb), $t::min);
                        same(va.max(vb), $t::max);
                        same(va.min_or_second(vb), |p, q| if p < q { p } else { q });
                        same(va.max_or_second(vb), |p, q| if p > q { p } else { q });
                        same(va.abs(), |p, _| p.abs());
                        same(va.sqrt(), |p, _| p.sqrt());
                        same(va.copysign(vb), $t::copysign);
                        let mask = |f: fn($t, $t) -> bool| {
                            (0..4).fold(0, |m, l| m | (f(a[l], b[l]) as u32) << l)
                        };
                        assert_eq!(va.le(vb), mask(|p, q| p <= q));
                        assert_eq!(va.ge(vb), mask(|p, q| p >= q));
                        assert_eq!(va.lt(vb), mask(|p, q| p < q));
                        assert_eq!(va.eq(vb), mask(|p, q| p == q));
                        for m in 0..16 {
                            let s = $lanes::select(m, va, vb).to_array();
                            for l in 0..4 {
                                let want = if m >> l & 1 != 0 { a[l] } else { b[l] };
                                assert_eq!(s[l].to_bits(), want.to_bits());
                            }
                        }
                    }
                }
                assert_eq!(
                    $lanes::splat(2.0).min($lanes::splat($t::NAN)).to_array(),
                    [2.0; 4]
                );
            }
        };
    }

    /// The clamped truncation a binning uses, against the saturating cast it replaces.
    #[test]
    fn bin_indices_match_the_clamped_cast() {
        let odd = [
            -1.5,
            -0.5,
            -0.0,
            0.0,
            0.25,
            0.999,
            1.0,
            6.5,
            7.0,
            7.999,
            8.0,
            1e9,
            -1e9,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        let top = 7;
        for c in odd.chunks(4) {
            let a: [f32; 4] = c.try_into().unwrap();
            let want = a.map(|x| (x as i32).clamp(0, top) as u32);
            assert_eq!(F32x4::from_array(a).bin_indices(top as f32), want, "{a:?}");
            let wide = a.map(|x| x as f64);
            assert_eq!(
                F64x4::from_array(wide).bin_indices(top as f64),
                want,
                "{a:?}"
            );
        }
    }

    #[test]
    fn widening_and_narrowing_match_the_casts() {
        let odd = [1.0f32 / 3.0, -0.0, f32::INFINITY, f32::NAN];
        let wide = F32x4::from_array(odd).widen().to_array();
        for l in 0..4 {
            assert!(wide[l].to_bits() == (odd[l] as f64).to_bits() || wide[l].is_nan());
        }
        let odd = [1.0f64 / 3.0, 1e39, -1e-50, f64::MIN_POSITIVE];
        let narrow = F32x4::from_wide(F64x4::from_array(odd)).to_array();
        for l in 0..4 {
            assert_eq!(narrow[l].to_bits(), (odd[l] as f32).to_bits());
        }
    }

    lanes_match!(f32_lanes_match_the_scalar_operations, F32x4, f32);
    lanes_match!(f64_lanes_match_the_scalar_operations, F64x4, f64);
}
