//! Brent's method for the minimum of a function on an interval, written
//! once for the f64 reference (V(H)'s inflection, [`super::catenary`]) and
//! the heavy-cable GPU kernel's f32 twin, whose shader transliterates it.

use super::real::Real;

/// A scalar whose sign bit can be read (f64::copysign's rule, written so
/// that WGSL can say the same with a bit cast).
pub trait SignBit: Real<Mask = bool> + PartialOrd {
    fn sign_negative(self) -> bool;

    /// |self| with the sign of `sign`.
    #[inline(always)]
    fn with_sign_of(self, sign: Self) -> Self {
        let m = self.abs();
        if sign.sign_negative() { -m } else { m }
    }
}

impl SignBit for f64 {
    #[inline(always)]
    fn sign_negative(self) -> bool {
        self.is_sign_negative()
    }
}

impl SignBit for f32 {
    #[inline(always)]
    fn sign_negative(self) -> bool {
        self.is_sign_negative()
    }
}

/// The point where `f`, decreasing then increasing on [lo, hi] (lo < hi),
/// is least: Brent's method, parabolic steps through the last three points
/// and golden-section steps where those would not shrink the bracket, until
/// the bracket is within `tol_rel`·|x| + `tiny` of x, or `steps` steps.
pub fn brent_minimum<T: SignBit>(f: impl Fn(T) -> T, lo: T, hi: T, tol_rel: T, tiny: T, steps: usize) -> T {
    // (3 − √5)/2: the golden section's smaller part.
    let golden_part = T::splat(0.381_966_011_250_105_1);
    let (half, two, zero) = (T::splat(0.5), T::splat(2.0), T::zero());
    let (mut a, mut b) = (lo, hi);
    let mut x = a + golden_part * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x);
    let (mut fw, mut fv) = (fx, fx);
    // The last step and the one before it.
    let (mut d, mut e) = (zero, zero);
    for _ in 0..steps {
        let middle = half * (a + b);
        let tol = tol_rel * x.abs() + tiny;
        if (x - middle).abs() <= two * tol - half * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol {
            let r = (x - w) * (fx - fv);
            let q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            let mut q = two * (q - r);
            if q > zero {
                p = -p;
            } else {
                q = -q;
            }
            // The parabola's vertex, where it moves less than half the
            // step before last and stays inside the bracket.
            if p.abs() < (half * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                if x + d - a < two * tol || b - (x + d) < two * tol {
                    d = tol.with_sign_of(middle - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= middle { a - x } else { b - x };
            d = golden_part * e;
        }
        let u = if d.abs() >= tol { x + d } else { x + tol.with_sign_of(d) };
        let fu = f(u);
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    x
}
