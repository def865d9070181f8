//! Root searches on one cable's smooth monotone functions of H, written as
//! resumable searches: each says where it wants its function next
//! ([`NewtonBracketed::point`]) and takes the value and slope there
//! ([`NewtonBracketed::feed`]). A caller with one cable runs one search
//! ([`NewtonBracketed::run`]); [`crate::physics::catenary::admissible_four`]
//! drives the four cables of a pose together, their catenaries evaluated
//! side by side. Either way each search runs the same steps on the same
//! values, so the roots have the same bits.

/// Newton's method on g and its slope, kept inside a bracket: the boundary
/// of {g ≤ 0} between `inside` (g ≤ 0 there) and `outside` (g > 0), where g
/// changes sign once (bisection where a step leaves the bracket); returned
/// on the inside, within about 10⁻¹⁵ of it, as [`root`] does. With
/// `reciprocal` the steps are taken in 1/x (for functions nearly linear in
/// 1/H, as a cable's depth is: w·d²/(8H) for a level one).
#[derive(Debug, Clone, Copy)]
pub(crate) struct NewtonBracketed {
    a: f64,
    b: f64,
    x: f64,
    width: f64,
    step_then: f64,
    steps: u32,
    reciprocal: bool,
}

/// Evaluations a bracketed Newton search may make.
const BRACKETED_STEPS: u32 = 200;

impl NewtonBracketed {
    pub(crate) fn new(inside: f64, outside: f64, start: f64, reciprocal: bool) -> Self {
        let (a, b) = (inside, outside);
        let x = if start >= a.min(b) && start <= a.max(b) { start } else { middle(a, b) };
        NewtonBracketed { a, b, x, width: (b - a).abs(), step_then: f64::INFINITY, steps: 0, reciprocal }
    }

    /// Where g is wanted next.
    pub(crate) fn point(&self) -> f64 {
        self.x
    }

    /// g and its slope at [`Self::point`]: the root when found.
    pub(crate) fn feed(&mut self, gx: f64, slope: f64) -> Option<f64> {
        let x = self.x;
        if gx <= 0.0 {
            self.a = x;
        } else {
            self.b = x;
        }
        let (a, b) = (self.a, self.b);
        if (b - a).abs() <= 1e-15 * a.abs().max(b.abs()) {
            return Some(a);
        }
        let step = gx / slope;
        let mut next = if self.reciprocal { x / (1.0 + step / x) } else { x - step };
        if step.abs() <= 1e-15 * x.abs() {
            if gx <= 0.0 {
                return Some(x);
            }
            // The root is within a few ulps: confirm a point inside it.
            next = x + 1e-15 * x.abs() * (a - x).signum();
        }
        // Newton's steps must halve the bracket, or their own length, every
        // three; else bisect (far from the root, in a cable's exponential
        // regime, they crawl). Steps converging from one side leave the far
        // end of the bracket where it was, so the bracket alone would bisect
        // them.
        if self.steps % 3 == 2 {
            let now = (b - a).abs();
            if now > 0.5 * self.width && step.abs() > 0.5 * self.step_then {
                next = middle(a, b);
            }
            self.width = now;
            self.step_then = step.abs();
        }
        self.x = if next > a.min(b) && next < a.max(b) { next } else { middle(a, b) };
        self.steps += 1;
        (self.steps == BRACKETED_STEPS).then_some(a)
    }
}

/// The bracket's middle: geometric where it spans decades (H from w·d/1400
/// up to t_max), so that a bisection gains a factor each time.
fn middle(a: f64, b: f64) -> f64 {
    if a > 0.0 && b > 0.0 && a.max(b) > 4.0 * a.min(b) { (a * b).sqrt() } else { 0.5 * (a + b) }
}

/// The upper root of g = T_high − t_max on its rising, convex branch by
/// Newton's method from `start` in [lo, hi]: from above the root the steps
/// stay above it; from below the first step lands above it. It ends with
/// `None` where the slope is not positive on the way (the start lies left
/// of the least largest tension, or no H keeps it within t_max) or no point
/// with g ≤ 0 is found.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NewtonFromAbove {
    lo: f64,
    hi: f64,
    x: f64,
    inside: Option<f64>,
    steps: u32,
    /// Converged outside the root: the nearest point at or below it is
    /// sought at x − 4·10⁻¹⁶·2ᵏ·|x|, k = 0..5 (x, k).
    confirming: Option<(f64, u32)>,
}

/// Newton steps [`NewtonFromAbove`] may take.
const FROM_ABOVE_STEPS: u32 = 60;

impl NewtonFromAbove {
    pub(crate) fn new(lo: f64, hi: f64, start: f64) -> Self {
        NewtonFromAbove { lo, hi, x: start, inside: None, steps: 0, confirming: None }
    }

    /// Where g is wanted next.
    pub(crate) fn point(&self) -> f64 {
        match self.confirming {
            Some((x, k)) => x - 4e-16 * f64::from(1u32 << k) * x.abs(),
            None => self.x,
        }
    }

    /// g and its slope at [`Self::point`]: `Some` with the answer when done.
    pub(crate) fn feed(&mut self, gx: f64, slope: f64) -> Option<Option<f64>> {
        if let Some((x, k)) = self.confirming {
            if gx <= 0.0 {
                return Some(Some(self.point()));
            }
            if k == 5 {
                return Some(None);
            }
            self.confirming = Some((x, k + 1));
            return None;
        }
        let x = self.x;
        if gx <= 0.0 {
            self.inside = Some(x);
            if slope <= 0.0 {
                // Left of the least largest tension: the upper root is
                // further right; the caller's search finds it.
                return Some(None);
            }
        }
        if !(slope > 0.0) || !gx.is_finite() {
            return Some(None);
        }
        let step = gx / slope;
        if step.abs() <= 1e-15 * x.abs() {
            if gx <= 0.0 {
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
        (self.steps == FROM_ABOVE_STEPS).then_some(None)
    }
}

impl NewtonBracketed {
    /// The search run on one function g, returning (value, slope).
    pub(crate) fn run(mut self, mut g: impl FnMut(f64) -> (f64, f64)) -> f64 {
        loop {
            let (gx, slope) = g(self.point());
            if let Some(root) = self.feed(gx, slope) {
                return root;
            }
        }
    }
}

impl NewtonFromAbove {
    /// The search run on one function g, returning (value, slope).
    pub(crate) fn run(mut self, mut g: impl FnMut(f64) -> (f64, f64)) -> Option<f64> {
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
