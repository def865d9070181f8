//! The catenary's equations (S1, S2 and their slopes) written once over
//! [`Real`], so that they run on f64 for one cable and on AVX lanes for the
//! four cables of a pose ([`evaluate_four`]). Each lane computes exactly
//! what the f64 code does (IEEE operations in the same order, the same
//! libm exponential lane by lane beyond the series), so the bits are the
//! same.

use super::{CableState, Catenary, SERIES_X, X_MAX, hyperbolic};
use crate::physics::real::Real;

/// A number type the catenary runs on: [`Real`] with sinh x / x.
pub(super) trait CatenaryReal: Real {
    /// S = sinh x / x, S′, sinh x and coth x ([`super::sinhc`]).
    fn sinhc(x: Self) -> (Self, Self, Self, Self);
}

impl CatenaryReal for f64 {
    #[inline(always)]
    fn sinhc(x: f64) -> (f64, f64, f64, f64) {
        if x < SERIES_X {
            return series(x);
        }
        let (sh, ch, th) = hyperbolic(x);
        (sh / x, (x * ch - sh) / (x * x), sh, 1.0 / th)
    }
}

/// Σ c_k·y^k by Horner's rule.
#[inline(always)]
fn horner<T: Real, const N: usize>(y: T, c: [f64; N]) -> T {
    c.iter().rev().fold(T::zero(), |acc, c| acc * y + T::splat(*c))
}

/// S, S′, sinh x and coth x from their Taylor series (x < [`SERIES_X`]):
/// eight terms, the first one left out below 10⁻¹⁸ of the sum.
#[inline(always)]
fn series<T: Real>(x: T) -> (T, T, T, T) {
    // 1/(2k+1)! and 1/(2k)!, k = 0..7.
    const S: [f64; 8] = [1.0, 1.0 / 6.0, 1.0 / 120.0, 1.0 / 5040.0, 1.0 / 362880.0, 1.0 / 39916800.0, 1.0 / 6227020800.0, 1.0 / 1307674368000.0];
    const C: [f64; 8] = [1.0, 1.0 / 2.0, 1.0 / 24.0, 1.0 / 720.0, 1.0 / 40320.0, 1.0 / 3628800.0, 1.0 / 479001600.0, 1.0 / 87178291200.0];
    // S′ = Σ 2k·x^(2k−1)/(2k+1)!, k = 1..8.
    const DS: [f64; 8] = [2.0 / 6.0, 4.0 / 120.0, 6.0 / 5040.0, 8.0 / 362880.0, 10.0 / 39916800.0, 12.0 / 6227020800.0, 14.0 / 1307674368000.0, 16.0 / 355687428096000.0];
    let y = x * x;
    let s = horner(y, S);
    let sh = x * s;
    (s, x * horner(y, DS), sh, horner(y, C) / sh)
}

/// √(a² + b²) ([`super::hyp`]).
#[inline(always)]
fn hyp<T: Real>(a: T, b: T) -> T {
    (a * a + b * b).sqrt()
}

/// The cable's state at H (eqs. S1, S2) and the intermediates x, S, S′
/// and sinh x its slopes need.
pub(super) struct Parts<T> {
    pub vertical: T,
    pub tension_platform: T,
    pub tension_pulley: T,
    pub tension_lowest: T,
    pub length: T,
    pub x: T,
    pub s: T,
    pub ds: T,
    pub sh: T,
}

/// [`Parts`] of the cable of horizontal span `span`, rise `rise` and weight
/// `weight` per metre at horizontal tension `h`.
#[inline(always)]
pub(super) fn parts<T: CatenaryReal>(span: T, rise: T, weight: T, h: T) -> Parts<T> {
    // x = w·d / (2H), at most X_MAX.
    let x = T::splat(X_MAX).min_of(weight * span / (T::splat(2.0) * h));
    let (s, ds, sh, coth) = T::sinhc(x);
    let length = hyp(rise, span * s);
    let a = rise * coth;
    let vertical = T::splat(0.5) * weight * (a - length);
    let top = T::splat(0.5) * weight * (a + length);
    let tension_platform = hyp(h, vertical);
    let tension_pulley = hyp(h, top);
    let lowest_inside = vertical.less_eq(T::zero()) & top.greater_eq(T::zero());
    let tension_lowest = T::select(lowest_inside, h, tension_platform.min_of(tension_pulley));
    Parts { vertical, tension_platform, tension_pulley, tension_lowest, length, x, s, ds, sh }
}

/// dV/dH and dV_top/dH from [`Parts`] ([`Catenary::state_and_slopes`]).
#[inline(always)]
pub(super) fn slopes<T: Real>(p: &Parts<T>, span: T, rise: T, weight: T, h: T) -> (T, T) {
    let k = (p.x / h) * T::splat(0.5) * weight;
    let first = rise / (p.sh * p.sh);
    let second = span * span * p.s * p.ds / p.length;
    (k * (first + second), k * (first - second))
}

/// The four cables' states and slopes at their H, on AVX lanes where the
/// processor has them: the bits of four calls of
/// [`Catenary::state_and_slopes`].
#[inline]
pub(super) fn evaluate_four(cables: &[Catenary; 4], h: [f64; 4]) -> [(CableState, f64, f64); 4] {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        // SAFETY: the processor has AVX, which is all that function uses.
        return unsafe { evaluate_four_avx(cables, h) };
    }
    std::array::from_fn(|i| cables[i].state_and_slopes(h[i]))
}

#[cfg(target_arch = "x86_64")]
impl CatenaryReal for crate::physics::simd::F64x4 {
    #[inline(always)]
    fn sinhc(x: Self) -> (Self, Self, Self, Self) {
        use crate::physics::real::LaneVector;
        let lanes = x.lanes();
        let series = series(x);
        if lanes.iter().all(|x| *x < SERIES_X) {
            return series;
        }
        // Some cable slack enough for its exponential: that lane as f64.
        let mut each = [series.0.lanes(), series.1.lanes(), series.2.lanes(), series.3.lanes()];
        for (i, x) in lanes.iter().enumerate() {
            if !(*x < SERIES_X) {
                let (s, ds, sh, coth) = <f64 as CatenaryReal>::sinhc(*x);
                (each[0][i], each[1][i], each[2][i], each[3][i]) = (s, ds, sh, coth);
            }
        }
        let pick = |k: usize| Self::from_lanes(each[k]);
        (pick(0), pick(1), pick(2), pick(3))
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn evaluate_four_avx(cables: &[Catenary; 4], h: [f64; 4]) -> [(CableState, f64, f64); 4] {
    use crate::physics::real::LaneVector;
    use crate::physics::simd::F64x4;
    let lane = |f: fn(&Catenary) -> f64| F64x4::from_lanes(std::array::from_fn(|i| f(&cables[i])));
    let (span, rise, weight) = (lane(|c| c.span), lane(|c| c.rise), lane(|c| c.weight));
    let hv = F64x4::from_lanes(h);
    let p = parts(span, rise, weight, hv);
    let (dv, dtop) = slopes(&p, span, rise, weight, hv);
    let (v, tp, tq, tl, len, dv, dtop) = (p.vertical.lanes(), p.tension_platform.lanes(), p.tension_pulley.lanes(), p.tension_lowest.lanes(), p.length.lanes(), dv.lanes(), dtop.lanes());
    std::array::from_fn(|i| (CableState { horizontal: h[i], vertical: v[i], tension_platform: tp[i], tension_pulley: tq[i], tension_lowest: tl[i], length: len[i] }, dv[i], dtop[i]))
}
