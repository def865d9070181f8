//! Root searches on one cable's smooth monotone functions of H, written as
//! resumable searches: each says where it wants its function next
//! ([`NewtonBracketed::point`]) and takes the value and slope there
//! ([`NewtonBracketed::feed`]). A caller with one cable runs one search
//! ([`NewtonBracketed::run`]); [`crate::physics::catenary::admissible_four`]
//! drives the four cables of a pose together, their catenaries evaluated
//! side by side. Either way each search runs the same steps on the same
//! values, so the roots have the same bits.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// The numbers the searches run on: f64 for the reference, f32 for the
/// heavy-cable GPU kernel's twin (whose shader writes the same steps in
/// WGSL). `max`, `min` and `signum` are the shader's (`select` on one
/// comparison) in f32, and Rust's in f64; the searches never meet a NaN.
pub(crate) trait RootFloat: Copy + PartialOrd + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self> {
    /// The relative width at which a root counts as found: 10⁻¹⁵ in f64
    /// (about 5 ulps), 2⁻²² in f32 (2 ulps).
    const WIDTH: Self;
    /// The confirmation steps' unit below a root found from outside:
    /// 4·10⁻¹⁶ in f64, 2⁻²³ in f32 (about one ulp each).
    const NUDGE: Self;
    /// Evaluations a bracketed search, and steps a search from above, may take.
    const BRACKETED_STEPS: u32;
    const FROM_ABOVE_STEPS: u32;
    const ZERO: Self;
    const HALF: Self;
    const ONE: Self;
    const FOUR: Self;
    const INFINITY: Self;
    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
    fn max(self, other: Self) -> Self;
    fn min(self, other: Self) -> Self;
    fn signum(self) -> Self;
    fn is_finite(self) -> bool;
    fn from_u32(k: u32) -> Self;
}

impl RootFloat for f64 {
    const WIDTH: f64 = 1e-15;
    const NUDGE: f64 = 4e-16;
    const BRACKETED_STEPS: u32 = 200;
    const FROM_ABOVE_STEPS: u32 = 60;
    const ZERO: f64 = 0.0;
    const HALF: f64 = 0.5;
    const ONE: f64 = 1.0;
    const FOUR: f64 = 4.0;
    const INFINITY: f64 = f64::INFINITY;
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    fn max(self, other: f64) -> f64 {
        f64::max(self, other)
    }
    fn min(self, other: f64) -> f64 {
        f64::min(self, other)
    }
    fn signum(self) -> f64 {
        f64::signum(self)
    }
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    fn from_u32(k: u32) -> f64 {
        f64::from(k)
    }
}

impl RootFloat for f32 {
    const WIDTH: f32 = f32::from_bits(0x3480_0000); // 2⁻²²
    const NUDGE: f32 = f32::from_bits(0x3400_0000); // 2⁻²³
    const BRACKETED_STEPS: u32 = 40;
    const FROM_ABOVE_STEPS: u32 = 40;
    const ZERO: f32 = 0.0;
    const HALF: f32 = 0.5;
    const ONE: f32 = 1.0;
    const FOUR: f32 = 4.0;
    const INFINITY: f32 = f32::INFINITY;
    fn abs(self) -> f32 {
        f32::abs(self)
    }
    fn sqrt(self) -> f32 {
        f32::sqrt(self)
    }
    fn max(self, other: f32) -> f32 {
        if other > self { other } else { self }
    }
    fn min(self, other: f32) -> f32 {
        if other < self { other } else { self }
    }
    fn signum(self) -> f32 {
        if self < 0.0 { -1.0 } else { 1.0 }
    }
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    fn from_u32(k: u32) -> f32 {
        k as f32
    }
}

/// Newton's method on g and its slope, kept inside a bracket: the boundary
/// of {g ≤ 0} between `inside` (g ≤ 0 there) and `outside` (g > 0), where g
/// changes sign once (bisection where a step leaves the bracket); returned
/// on the inside, within about 10⁻¹⁵ of it, as [`root`] does. With
/// `reciprocal` the steps are taken in 1/x (for functions nearly linear in
/// 1/H, as a cable's depth is: w·d²/(8H) for a level one).
#[derive(Debug, Clone, Copy)]
pub(crate) struct NewtonBracketed<T = f64> {
    a: T,
    b: T,
    x: T,
    width: T,
    step_then: T,
    steps: u32,
    reciprocal: bool,
}

impl<T: RootFloat> NewtonBracketed<T> {
    pub(crate) fn new(inside: T, outside: T, start: T, reciprocal: bool) -> Self {
        let (a, b) = (inside, outside);
        let x = if start >= a.min(b) && start <= a.max(b) { start } else { middle(a, b) };
        NewtonBracketed { a, b, x, width: (b - a).abs(), step_then: T::INFINITY, steps: 0, reciprocal }
    }

    /// Where g is wanted next.
    pub(crate) fn point(&self) -> T {
        self.x
    }

    /// g and its slope at [`Self::point`]: the root when found.
    pub(crate) fn feed(&mut self, gx: T, slope: T) -> Option<T> {
        let x = self.x;
        if gx <= T::ZERO {
            self.a = x;
        } else {
            self.b = x;
        }
        let (a, b) = (self.a, self.b);
        if (b - a).abs() <= T::WIDTH * a.abs().max(b.abs()) {
            return Some(a);
        }
        let step = gx / slope;
        let mut next = if self.reciprocal { x / (T::ONE + step / x) } else { x - step };
        if step.abs() <= T::WIDTH * x.abs() {
            if gx <= T::ZERO {
                return Some(x);
            }
            // The root is within a few ulps: confirm a point inside it.
            next = x + T::WIDTH * x.abs() * (a - x).signum();
        }
        // Newton's steps must halve the bracket, or their own length, every
        // three; else bisect (far from the root, in a cable's exponential
        // regime, they crawl). Steps converging from one side leave the far
        // end of the bracket where it was, so the bracket alone would bisect
        // them.
        if self.steps % 3 == 2 {
            let now = (b - a).abs();
            if now > T::HALF * self.width && step.abs() > T::HALF * self.step_then {
                next = middle(a, b);
            }
            self.width = now;
            self.step_then = step.abs();
        }
        self.x = if next > a.min(b) && next < a.max(b) { next } else { middle(a, b) };
        self.steps += 1;
        (self.steps == T::BRACKETED_STEPS).then_some(a)
    }
}

/// The bracket's middle: geometric where it spans decades (H from w·d/1400
/// up to t_max), so that a bisection gains a factor each time.
fn middle<T: RootFloat>(a: T, b: T) -> T {
    if a > T::ZERO && b > T::ZERO && a.max(b) > T::FOUR * a.min(b) { (a * b).sqrt() } else { T::HALF * (a + b) }
}

/// The upper root of g = T_high − t_max on its rising, convex branch by
/// Newton's method from `start` in [lo, hi]: from above the root the steps
/// stay above it; from below the first step lands above it. It ends with
/// `None` where the slope is not positive on the way (the start lies left
/// of the least largest tension, or no H keeps it within t_max) or no point
/// with g ≤ 0 is found.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NewtonFromAbove<T = f64> {
    lo: T,
    hi: T,
    x: T,
    inside: Option<T>,
    steps: u32,
    /// Converged outside the root: the nearest point at or below it is
    /// sought at x − NUDGE·2ᵏ·|x|, k = 0..5 (x, k).
    confirming: Option<(T, u32)>,
}

impl<T: RootFloat> NewtonFromAbove<T> {
    pub(crate) fn new(lo: T, hi: T, start: T) -> Self {
        NewtonFromAbove { lo, hi, x: start, inside: None, steps: 0, confirming: None }
    }

    /// Where g is wanted next.
    pub(crate) fn point(&self) -> T {
        match self.confirming {
            Some((x, k)) => x - T::NUDGE * T::from_u32(1u32 << k) * x.abs(),
            None => self.x,
        }
    }

    /// g and its slope at [`Self::point`]: `Some` with the answer when done.
    pub(crate) fn feed(&mut self, gx: T, slope: T) -> Option<Option<T>> {
        if let Some((x, k)) = self.confirming {
            if gx <= T::ZERO {
                return Some(Some(self.point()));
            }
            if k == 5 {
                return Some(None);
            }
            self.confirming = Some((x, k + 1));
            return None;
        }
        let x = self.x;
        if gx <= T::ZERO {
            self.inside = Some(x);
            if slope <= T::ZERO {
                // Left of the least largest tension: the upper root is
                // further right; the caller's search finds it.
                return Some(None);
            }
        }
        if !(slope > T::ZERO) || !gx.is_finite() {
            return Some(None);
        }
        let step = gx / slope;
        if step.abs() <= T::WIDTH * x.abs() {
            if gx <= T::ZERO {
                return Some(Some(x));
            }
            // The root is a few ulps below.
            self.confirming = Some((x, 0));
            return None;
        }
        let next = x - step;
        if !(next > self.lo && next < self.hi) {
            return Some(None);
        }
        if let Some(i) = self.inside
            && next < i
        {
            return Some(None);
        }
        self.x = next;
        self.steps += 1;
        (self.steps == T::FROM_ABOVE_STEPS).then_some(None)
    }
}

impl<T: RootFloat> NewtonBracketed<T> {
    /// The search run on one function g, returning (value, slope).
    pub(crate) fn run(mut self, mut g: impl FnMut(T) -> (T, T)) -> T {
        loop {
            let (gx, slope) = g(self.point());
            if let Some(root) = self.feed(gx, slope) {
                return root;
            }
        }
    }
}

impl<T: RootFloat> NewtonFromAbove<T> {
    /// The search run on one function g, returning (value, slope).
    pub(crate) fn run(mut self, mut g: impl FnMut(T) -> (T, T)) -> Option<T> {
        loop {
            let (gx, slope) = g(self.point());
            if let Some(root) = self.feed(gx, slope) {
                return root;
            }
        }
    }
}

/// The end of {g ≤ 0} in [a, b] where g changes sign once: the smallest H
/// with g(H) ≤ 0 when `g` falls through 0 (`rising` = false), the largest
/// when it rises through 0; found by the Illinois variant of regula falsi
/// (superlinear, and it keeps the bracket), to 10⁻¹⁵ of H. An end where
/// g ≤ 0 already is returned as it is.
pub(crate) fn root(mut a: f64, mut b: f64, g: impl Fn(f64) -> f64, rising: bool) -> f64 {
    // Orient so that g(a) > 0 ≥ g(b) becomes the falling case.
    let (mut ga, mut gb) = (g(a), g(b));
    if rising {
        std::mem::swap(&mut a, &mut b);
        std::mem::swap(&mut ga, &mut gb);
    }
    if ga <= 0.0 {
        return a;
    }
    if gb > 0.0 {
        // No sign change: the bracket is wrong; keep the end that was given as inside.
        return b;
    }
    let mut side = 0;
    for _ in 0..200 {
        if (b - a).abs() <= 1e-15 * a.abs().max(b.abs()) {
            break;
        }
        let mut m = b - gb * (b - a) / (gb - ga);
        if !(m > a.min(b) && m < a.max(b)) {
            m = 0.5 * (a + b);
        }
        let gm = g(m);
        if gm > 0.0 {
            a = m;
            ga = gm;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            b = m;
            gb = gm;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
    }
    b
}
