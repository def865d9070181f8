//! Explicit AVX2 and AVX-512 lanes for the CPU backend's kernel.
//!
//! With plain `[f64; 4]` lanes the compiler is free to vectorise along the
//! wrong dimension (it packed the four cables of one pose into a register and
//! reduced across it). `F64x4` pins the lane dimension to the four poses by
//! using AVX registers directly; each lane still computes exactly what the
//! scalar `f64` code does (IEEE add/sub/mul/div/sqrt, ordered comparisons, no
//! FMA contraction), so the bits equal the scalar reference.
//!
//! Soundness: the methods execute AVX instructions, so values of this type
//! may exist only in code that runs after AVX has been detected (the CPU
//! backend's `fill_row_avx2`/`fill_row_avx512`). The type is crate-private.

#![cfg(target_arch = "x86_64")]

use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

use super::real::{LaneVector, Real};

/// Four f64 lanes in an AVX register.
#[derive(Clone, Copy)]
pub(crate) struct F64x4(__m256d);

/// Four lane flags (all-ones or all-zeros bit patterns).
#[derive(Clone, Copy)]
pub(crate) struct Mask4(__m256d);

macro_rules! binary {
    ($trait:ident, $f:ident, $ty:ident, $intrinsic:ident) => {
        impl $trait for $ty {
            type Output = $ty;
            #[inline(always)]
            fn $f(self, o: $ty) -> $ty {
                // SAFETY: see the module documentation.
                $ty(unsafe { $intrinsic(self.0, o.0) })
            }
        }
    };
}

binary!(Add, add, F64x4, _mm256_add_pd);
binary!(Sub, sub, F64x4, _mm256_sub_pd);
binary!(Mul, mul, F64x4, _mm256_mul_pd);
binary!(Div, div, F64x4, _mm256_div_pd);
binary!(BitAnd, bitand, Mask4, _mm256_and_pd);
binary!(BitOr, bitor, Mask4, _mm256_or_pd);

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        // SAFETY: see the module documentation. Flips the sign bit, like f64 negation.
        F64x4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
    }
}

impl Not for Mask4 {
    type Output = Mask4;
    #[inline(always)]
    fn not(self) -> Mask4 {
        // SAFETY: see the module documentation.
        Mask4(unsafe { _mm256_xor_pd(self.0, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) })
    }
}

impl Real for F64x4 {
    type Mask = Mask4;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        // SAFETY: see the module documentation.
        F64x4(unsafe { _mm256_set1_pd(v) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: see the module documentation.
        F64x4(unsafe { _mm256_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: see the module documentation. Clears the sign bit, like f64::abs.
        F64x4(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
    }
    #[inline(always)]
    fn less(self, o: Self) -> Mask4 {
        // SAFETY: see the module documentation. Ordered: false with a NaN, as `<`.
        Mask4(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn less_eq(self, o: Self) -> Mask4 {
        // SAFETY: see the module documentation.
        Mask4(unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn equal(self, o: Self) -> Mask4 {
        // SAFETY: see the module documentation.
        Mask4(unsafe { _mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn select(m: Mask4, a: Self, b: Self) -> Self {
        // SAFETY: see the module documentation. blendv takes `a` where the mask's sign bit is set.
        F64x4(unsafe { _mm256_blendv_pd(b.0, a.0, m.0) })
    }
}

impl LaneVector<4> for F64x4 {
    #[inline(always)]
    fn from_lanes(v: [f64; 4]) -> Self {
        // SAFETY: see the module documentation.
        F64x4(unsafe { _mm256_loadu_pd(v.as_ptr()) })
    }

    #[inline(always)]
    fn lanes(self) -> [f64; 4] {
        let mut v = [0.0; 4];
        // SAFETY: see the module documentation.
        unsafe { _mm256_storeu_pd(v.as_mut_ptr(), self.0) };
        v
    }

    #[inline(always)]
    fn mask_lanes(m: Mask4) -> [bool; 4] {
        // SAFETY: see the module documentation.
        let bits = unsafe { _mm256_movemask_pd(m.0) };
        [bits & 1 != 0, bits & 2 != 0, bits & 4 != 0, bits & 8 != 0]
    }
}

/// Eight f64 lanes in an AVX-512 register.
#[derive(Clone, Copy)]
pub(crate) struct F64x8(__m512d);

/// Eight lane flags in an AVX-512 mask register.
#[derive(Clone, Copy)]
pub(crate) struct Mask8(__mmask8);

binary!(Add, add, F64x8, _mm512_add_pd);
binary!(Sub, sub, F64x8, _mm512_sub_pd);
binary!(Mul, mul, F64x8, _mm512_mul_pd);
binary!(Div, div, F64x8, _mm512_div_pd);

impl BitAnd for Mask8 {
    type Output = Mask8;
    #[inline(always)]
    fn bitand(self, o: Mask8) -> Mask8 {
        Mask8(self.0 & o.0)
    }
}

impl BitOr for Mask8 {
    type Output = Mask8;
    #[inline(always)]
    fn bitor(self, o: Mask8) -> Mask8 {
        Mask8(self.0 | o.0)
    }
}

impl Not for Mask8 {
    type Output = Mask8;
    #[inline(always)]
    fn not(self) -> Mask8 {
        Mask8(!self.0)
    }
}

impl Neg for F64x8 {
    type Output = F64x8;
    #[inline(always)]
    fn neg(self) -> F64x8 {
        // SAFETY: see the module documentation. Flips the sign bit, like f64 negation.
        F64x8(unsafe {
            _mm512_castsi512_pd(_mm512_xor_epi64(_mm512_castpd_si512(self.0), _mm512_set1_epi64(i64::MIN)))
        })
    }
}

impl Real for F64x8 {
    type Mask = Mask8;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        // SAFETY: see the module documentation.
        F64x8(unsafe { _mm512_set1_pd(v) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: see the module documentation.
        F64x8(unsafe { _mm512_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: see the module documentation. Clears the sign bit, like f64::abs.
        F64x8(unsafe { _mm512_abs_pd(self.0) })
    }
    #[inline(always)]
    fn less(self, o: Self) -> Mask8 {
        // SAFETY: see the module documentation. Ordered: false with a NaN, as `<`.
        Mask8(unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn less_eq(self, o: Self) -> Mask8 {
        // SAFETY: see the module documentation.
        Mask8(unsafe { _mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn equal(self, o: Self) -> Mask8 {
        // SAFETY: see the module documentation.
        Mask8(unsafe { _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn select(m: Mask8, a: Self, b: Self) -> Self {
        // SAFETY: see the module documentation. The blend takes its second operand where the mask is set.
        F64x8(unsafe { _mm512_mask_blend_pd(m.0, b.0, a.0) })
    }
}

impl LaneVector<8> for F64x8 {
    #[inline(always)]
    fn from_lanes(v: [f64; 8]) -> Self {
        // SAFETY: see the module documentation.
        F64x8(unsafe { _mm512_loadu_pd(v.as_ptr()) })
    }

    #[inline(always)]
    fn lanes(self) -> [f64; 8] {
        let mut v = [0.0; 8];
        // SAFETY: see the module documentation.
        unsafe { _mm512_storeu_pd(v.as_mut_ptr(), self.0) };
        v
    }

    #[inline(always)]
    fn mask_lanes(m: Mask8) -> [bool; 8] {
        let mut lanes = [false; 8];
        for (i, lane) in lanes.iter_mut().enumerate() {
            *lane = m.0 & (1 << i) != 0;
        }
        lanes
    }
}
