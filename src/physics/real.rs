//! The number types the physics is written over, so that each equation is
//! written once and runs as
//! - `f64`: the reference API (`solve`, `tensions`, tests),
//! - `F64xN`: [`LANES`] poses per instruction in the CPU backend (the compiler
//!   turns the lane loops into AVX2/AVX-512 vectors; lanes are independent,
//!   so every lane's bits equal the scalar `f64` result),
//! - `f32`: the CPU twin of the GPU shader.
//!
//! Comparisons return masks and `select` replaces `if`, so the code has no
//! data-dependent branches.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

use glam::DVec3;

/// A real number, or a fixed set of lanes of them.
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// Result of a comparison: `bool` for scalars, one flag per lane otherwise.
    type Mask: Copy + BitAnd<Output = Self::Mask> + BitOr<Output = Self::Mask> + Not<Output = Self::Mask>;

    fn splat(v: f64) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    fn less(self, other: Self) -> Self::Mask;
    fn less_eq(self, other: Self) -> Self::Mask;
    fn equal(self, other: Self) -> Self::Mask;
    /// `a` where `mask` holds, else `b`.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;

    #[inline(always)]
    fn greater(self, other: Self) -> Self::Mask {
        other.less(self)
    }

    #[inline(always)]
    fn greater_eq(self, other: Self) -> Self::Mask {
        other.less_eq(self)
    }

    /// The larger of the two; `self` if `other` is NaN.
    #[inline(always)]
    fn max_of(self, other: Self) -> Self {
        Self::select(other.greater(self), other, self)
    }

    /// The smaller of the two; `self` if `other` is NaN.
    #[inline(always)]
    fn min_of(self, other: Self) -> Self {
        Self::select(other.less(self), other, self)
    }

    #[inline(always)]
    fn zero() -> Self {
        Self::splat(0.0)
    }
}

macro_rules! scalar_real {
    ($t:ty) => {
        impl Real for $t {
            type Mask = bool;

            #[inline(always)]
            fn splat(v: f64) -> Self {
                v as $t
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn less(self, other: Self) -> bool {
                self < other
            }
            #[inline(always)]
            fn less_eq(self, other: Self) -> bool {
                self <= other
            }
            #[inline(always)]
            fn equal(self, other: Self) -> bool {
                self == other
            }
            #[inline(always)]
            fn select(mask: bool, a: Self, b: Self) -> Self {
                if mask { a } else { b }
            }
        }
    };
}

scalar_real!(f64);
scalar_real!(f32);

/// A [`Real`] made of `N` f64 lanes (the CPU backend's kernel type).
pub trait LaneVector<const N: usize>: Real {
    fn from_lanes(v: [f64; N]) -> Self;
    fn lanes(self) -> [f64; N];
    fn mask_lanes(m: Self::Mask) -> [bool; N];
}

impl LaneVector<LANES> for F64xN {
    #[inline(always)]
    fn from_lanes(v: [f64; LANES]) -> Self {
        F64xN(v)
    }
    #[inline(always)]
    fn lanes(self) -> [f64; LANES] {
        self.0
    }
    #[inline(always)]
    fn mask_lanes(m: MaskN) -> [bool; LANES] {
        m.0
    }
}

/// Number of lanes of [`F64xN`].
pub const LANES: usize = 4;

/// [`LANES`] f64 lanes. Four keeps every live value of the kernel in AVX
/// registers; eight spills.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub struct F64xN(pub [f64; LANES]);

/// One flag per lane of [`F64xN`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MaskN(pub [bool; LANES]);

// Lane loops are written out (no `array::map`/`from_fn`, whose closures the
// inliner may leave as calls inside the AVX-512 kernel).
macro_rules! lanewise {
    ($trait:ident, $f:ident, $ty:ident, $op:tt) => {
        impl $trait for $ty {
            type Output = $ty;
            #[inline(always)]
            fn $f(self, o: $ty) -> $ty {
                let mut r = self.0;
                for i in 0..LANES {
                    r[i] = self.0[i] $op o.0[i];
                }
                $ty(r)
            }
        }
    };
}

/// `[f(a[0]), f(a[1]), f(a[2]), f(a[3])]` written out by the macro: no
/// closure, so nothing on the kernel's hot path is left as a call (a closure
/// is compiled without the kernel's AVX features and cannot take its
/// intrinsics inline).
macro_rules! map4 {
    ($a:expr, |$x:ident| $body:expr) => {{
        let a = $a;
        [
            {
                let $x = a[0];
                $body
            },
            {
                let $x = a[1];
                $body
            },
            {
                let $x = a[2];
                $body
            },
            {
                let $x = a[3];
                $body
            },
        ]
    }};
}
pub(crate) use map4;

lanewise!(Add, add, F64xN, +);
lanewise!(Sub, sub, F64xN, -);
lanewise!(Mul, mul, F64xN, *);
lanewise!(Div, div, F64xN, /);
lanewise!(BitAnd, bitand, MaskN, &);
lanewise!(BitOr, bitor, MaskN, |);

impl Neg for F64xN {
    type Output = F64xN;
    #[inline(always)]
    fn neg(self) -> F64xN {
        let mut r = self.0;
        for v in &mut r {
            *v = -*v;
        }
        F64xN(r)
    }
}

impl Not for MaskN {
    type Output = MaskN;
    #[inline(always)]
    fn not(self) -> MaskN {
        let mut r = self.0;
        for v in &mut r {
            *v = !*v;
        }
        MaskN(r)
    }
}

// Lane loops are written as the SIMD operations they stand for.
#[allow(clippy::needless_range_loop)]
impl Real for F64xN {
    type Mask = MaskN;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        F64xN([v; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let mut r = self.0;
        for v in &mut r {
            *v = v.sqrt();
        }
        F64xN(r)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let mut r = self.0;
        for v in &mut r {
            *v = v.abs();
        }
        F64xN(r)
    }
    #[inline(always)]
    fn less(self, o: Self) -> MaskN {
        let mut r = [false; LANES];
        for i in 0..LANES {
            r[i] = self.0[i] < o.0[i];
        }
        MaskN(r)
    }
    #[inline(always)]
    fn less_eq(self, o: Self) -> MaskN {
        let mut r = [false; LANES];
        for i in 0..LANES {
            r[i] = self.0[i] <= o.0[i];
        }
        MaskN(r)
    }
    #[inline(always)]
    fn equal(self, o: Self) -> MaskN {
        let mut r = [false; LANES];
        for i in 0..LANES {
            r[i] = self.0[i] == o.0[i];
        }
        MaskN(r)
    }
    #[inline(always)]
    fn select(m: MaskN, a: Self, b: Self) -> Self {
        let mut r = b.0;
        for i in 0..LANES {
            r[i] = if m.0[i] { a.0[i] } else { b.0[i] };
        }
        F64xN(r)
    }
}

/// A 3-vector over any [`Real`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct V3<T> {
    pub x: T,
    pub y: T,
    pub z: T,
}

impl<T: Real> V3<T> {
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> Self {
        V3 { x, y, z }
    }

    /// The same f64 vector in every lane (rounded for f32).
    #[inline(always)]
    pub fn splat_from(v: V3<f64>) -> Self {
        V3 { x: T::splat(v.x), y: T::splat(v.y), z: T::splat(v.z) }
    }

    /// Component `axis` (0, 1, 2 for x, y, z).
    #[inline(always)]
    pub fn component(self, axis: usize) -> T {
        match axis {
            0 => self.x,
            1 => self.y,
            _ => self.z,
        }
    }

    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        V3 { x: self.y * o.z - self.z * o.y, y: self.z * o.x - self.x * o.z, z: self.x * o.y - self.y * o.x }
    }

    #[inline(always)]
    pub fn length(self) -> T {
        self.dot(self).sqrt()
    }

    #[inline(always)]
    pub fn scale(self, s: T) -> Self {
        V3 { x: self.x * s, y: self.y * s, z: self.z * s }
    }
}

impl<T: Real> Add for V3<T> {
    type Output = V3<T>;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V3 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}

impl<T: Real> Sub for V3<T> {
    type Output = V3<T>;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V3 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

impl From<DVec3> for V3<f64> {
    #[inline(always)]
    fn from(v: DVec3) -> Self {
        V3 { x: v.x, y: v.y, z: v.z }
    }
}

impl From<V3<f64>> for DVec3 {
    #[inline(always)]
    fn from(v: V3<f64>) -> Self {
        DVec3::new(v.x, v.y, v.z)
    }
}

impl From<V3<f64>> for V3<f32> {
    #[inline(always)]
    fn from(v: V3<f64>) -> Self {
        V3 { x: v.x as f32, y: v.y as f32, z: v.z as f32 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_compute_like_scalars() {
        let a = F64xN([1.0, -2.0, 3.5, f64::NAN]);
        let b = F64xN::splat(2.0);
        for i in 0..LANES {
            let (x, y) = (a.0[i], b.0[i]);
            assert_eq!((a / b).0[i].to_bits(), (x / y).to_bits());
            assert_eq!(a.max_of(b).0[i].to_bits(), x.max_of(y).to_bits());
            assert_eq!(a.min_of(b).0[i].to_bits(), x.min_of(y).to_bits());
            assert_eq!(a.less(b).0[i], x.less(y));
        }
    }
}
