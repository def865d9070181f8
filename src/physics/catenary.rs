//! One heavy, inextensible cable between the platform and its pulley: the
//! catenary in the cable's vertical plane (docs/model.md, "Sagging cables").
//!
//! The cable leaves the platform with horizontal tension H (the same all
//! along it) toward the pulley, a horizontal span d away and a rise h above
//! (h < 0: the pulley is lower). With weight w per metre, x = w·d / (2H)
//! and L the cable's length, the vertical force it exerts on the platform is
//!
//! V(H) = (w/2)·(h·coth x − L),  L = √(h² + (d·sinh x / x)²)      (S1, S2)
//!
//! and the vertical tension at the pulley is V + w·L. Everything here is
//! f64; the f32 twin of the GPU kernel has its own copy.

/// The cable's weight per metre and its geometry at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Catenary {
    /// Horizontal span platform → pulley, m (> 0).
    pub span: f64,
    /// Rise of the pulley above the platform, m.
    pub rise: f64,
    /// Weight per metre w = ρ·g, N/m (> 0).
    pub weight: f64,
}

/// The state of the cable at one horizontal tension.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CableState {
    /// H, N: the horizontal force on the platform, toward the pulley.
    pub horizontal: f64,
    /// V, N: the vertical force on the platform, upward (eq. S1).
    pub vertical: f64,
    /// Tension at the platform end √(H² + V²), N.
    pub tension_platform: f64,
    /// Tension at the pulley end √(H² + (V + wL)²), N.
    pub tension_pulley: f64,
    /// The lowest tension along the cable, N: H where the cable's lowest
    /// point lies inside the span, else the tension at its lower end.
    pub tension_lowest: f64,
    /// Length of the cable between the two ends, m (eq. S2).
    pub length: f64,
}

impl CableState {
    /// The largest tension along the cable, N: at its higher end.
    pub fn tension_highest(&self) -> f64 {
        self.tension_platform.max(self.tension_pulley)
    }
}

/// x beyond this overflows sinh x (the cable would be kilometres long).
const X_MAX: f64 = 700.0;

/// sinh x / x, and its derivative, accurate down to x = 0.
fn sinhc(x: f64) -> (f64, f64) {
    if x < 1e-3 {
        let x2 = x * x;
        (1.0 + x2 / 6.0 + x2 * x2 / 120.0, x / 3.0 + x * x2 / 30.0)
    } else {
        let s = x.sinh();
        (s / x, (x * x.cosh() - s) / (x * x))
    }
}

impl Catenary {
    /// x = w·d / (2H), the catenary's half-span in units of its parameter.
    #[inline]
    fn x(&self, h: f64) -> f64 {
        (self.weight * self.span / (2.0 * h)).min(X_MAX)
    }

    /// The cable at horizontal tension `h` > 0 (eqs. S1, S2).
    pub fn state(&self, h: f64) -> CableState {
        let x = self.x(h);
        let (s, _) = sinhc(x);
        let length = self.rise.hypot(self.span * s);
        let a = self.rise / x.tanh();
        let vertical = 0.5 * self.weight * (a - length);
        let top = 0.5 * self.weight * (a + length);
        let tension_platform = h.hypot(vertical);
        let tension_pulley = h.hypot(top);
        let tension_lowest = if vertical <= 0.0 && top >= 0.0 { h } else { tension_platform.min(tension_pulley) };
        CableState { horizontal: h, vertical, tension_platform, tension_pulley, tension_lowest, length }
    }

    /// V(H), N (eq. S1).
    #[inline]
    pub fn vertical(&self, h: f64) -> f64 {
        self.state(h).vertical
    }

    /// dV/dH (dimensionless), from eq. S1 differentiated in closed form:
    /// dV/dH = (x/H)·(w/2)·(h / sinh²x + d²·S·S′ / L), S = sinh x / x.
    pub fn vertical_slope(&self, h: f64) -> f64 {
        let x = self.x(h);
        let (s, ds) = sinhc(x);
        let length = self.rise.hypot(self.span * s);
        let sh = x.sinh();
        (x / h) * 0.5 * self.weight * (self.rise / (sh * sh) + self.span * self.span * s * ds / length)
    }

    /// The largest sag of the cable below its chord, m.
    pub fn sag(&self, h: f64) -> f64 {
        let c = h / self.weight;
        let v = self.vertical(h);
        // Arc parameter u at the platform: sinh u₀ = V/H.
        let u0 = (v / h).asinh();
        let slope = self.rise / self.span;
        // Where the catenary runs parallel to the chord.
        let xi = (c * (slope.asinh() - u0)).clamp(0.0, self.span);
        let z = c * ((u0 + xi / c).cosh() - u0.cosh());
        (slope * xi - z).max(0.0)
    }

    /// The horizontal tensions at which the cable keeps its largest tension
    /// ≤ `t_max` and its lowest ≥ `t_min`: one interval [lo, hi] (the
    /// largest tension is U-shaped in H, the lowest increasing), or `Err`
    /// with the least largest tension the cable can have at this pose when
    /// that exceeds `t_max` (it cannot hold its own weight), or `Ok(None)`
    /// when the t_min bound leaves nothing.
    pub fn horizontal_interval(&self, t_min: f64, t_max: f64) -> Result<Option<(f64, f64)>, f64> {
        // The largest tension is ≥ H, so H ≤ t_max; below H_floor the
        // cable would be longer than e^700 spans.
        let floor = self.weight * self.span / (2.0 * X_MAX);
        let highest = |h: f64| self.state(h).tension_highest();
        // Golden-section search for the minimum of the largest tension, in ln H.
        let (mut a, mut b) = (floor.ln(), t_max.max(floor * 2.0).ln());
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
        let (mut fc, mut fd) = (highest(c.exp()), highest(d.exp()));
        for _ in 0..80 {
            if fc < fd {
                b = d;
                d = c;
                fd = fc;
                c = b - r * (b - a);
                fc = highest(c.exp());
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + r * (b - a);
                fd = highest(d.exp());
            }
        }
        let (h_best, t_best) = if fc < fd { (c.exp(), fc) } else { (d.exp(), fd) };
        if t_best > t_max {
            return Err(t_best);
        }
        // The two roots of largest tension = t_max on either side.
        let lo_t = bisect(floor, h_best, |h| highest(h) <= t_max);
        let hi_t = bisect_down(h_best, t_max, |h| highest(h) <= t_max);
        // The lowest tension is increasing in H: one root.
        let lo = if self.state(lo_t).tension_lowest >= t_min {
            lo_t
        } else if self.state(hi_t).tension_lowest < t_min {
            return Ok(None);
        } else {
            bisect(lo_t, hi_t, |h| self.state(h).tension_lowest >= t_min)
        };
        Ok(Some((lo, hi_t)))
    }

    /// The inflection of V(H) in [lo, hi]: V is concave below it and convex
    /// above (V′ is decreasing, then increasing), so it is the minimum of
    /// V′, found by golden-section search; `lo` or `hi` when V has no
    /// inflection inside.
    pub fn inflection(&self, lo: f64, hi: f64) -> f64 {
        if hi <= lo {
            return lo;
        }
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = (lo, hi);
        let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
        let (mut fc, mut fd) = (self.vertical_slope(c), self.vertical_slope(d));
        for _ in 0..80 {
            if fc < fd {
                b = d;
                d = c;
                fd = fc;
                c = b - r * (b - a);
                fc = self.vertical_slope(c);
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + r * (b - a);
                fd = self.vertical_slope(d);
            }
            if b - a <= 1e-14 * b {
                break;
            }
        }
        let m = 0.5 * (a + b);
        // A minimum at an end: no inflection inside.
        if m - lo <= 1e-9 * hi { lo } else if hi - m <= 1e-9 * hi { hi } else { m }
    }
}

/// The boundary of `ok` in [a, b] where `ok(a)` is false and `ok(b)` true
/// (or `ok` holds at `a`): the smallest value found true, to f64 precision.
fn bisect(mut a: f64, mut b: f64, ok: impl Fn(f64) -> bool) -> f64 {
    if ok(a) {
        return a;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if ok(m) { b = m } else { a = m }
    }
    b
}

/// The largest value found true in [a, b] where `ok(a)` holds and `ok(b)`
/// may not.
fn bisect_down(mut a: f64, mut b: f64, ok: impl Fn(f64) -> bool) -> f64 {
    if ok(b) {
        return b;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if ok(m) { a = m } else { b = m }
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cable(d: f64, h: f64) -> Catenary {
        Catenary { span: d, rise: h, weight: 0.05 * 9.8 }
    }

    #[test]
    fn light_cable_is_the_straight_line() {
        let c = Catenary { span: 30.0, rise: 12.0, weight: 1e-9 };
        let s = c.state(400.0);
        assert!((s.vertical - 400.0 * 12.0 / 30.0).abs() < 1e-6);
        assert!((s.length - 30f64.hypot(12.0)).abs() < 1e-9);
        assert!((s.tension_pulley - 400.0 * 30f64.hypot(12.0) / 30.0).abs() < 1e-6);
    }

    #[test]
    fn the_pulley_holds_the_weight_of_the_cable() {
        let c = cable(35.0, 15.0);
        for h in [5.0, 30.0, 300.0] {
            let s = c.state(h);
            let top = (s.tension_pulley.powi(2) - h * h).sqrt();
            assert!((top - s.vertical - c.weight * s.length).abs() < 1e-9 * top.max(1.0), "{h}");
        }
    }

    #[test]
    fn slope_is_the_derivative_of_the_vertical_force() {
        for (d, h) in [(35.0, 15.0), (70.0, 1.0), (5.0, -3.0), (0.3, 14.0)] {
            let c = cable(d, h);
            for hh in [2.0, 20.0, 200.0, 900.0] {
                let e = 1e-5 * hh;
                let fd = (c.vertical(hh + e) - c.vertical(hh - e)) / (2.0 * e);
                let slope = c.vertical_slope(hh);
                assert!((fd - slope).abs() <= 1e-6 * slope.abs().max(1.0), "d {d} h {h} H {hh}: {fd} vs {slope}");
            }
        }
    }

    #[test]
    fn interval_ends_meet_the_limits() {
        let c = cable(35.0, 15.0);
        let (lo, hi) = c.horizontal_interval(10.0, 980.0).unwrap().unwrap();
        assert!((c.state(hi).tension_highest() - 980.0).abs() < 1e-9);
        assert!((c.state(lo).tension_lowest - 10.0).abs() < 1e-9 || (c.state(lo).tension_highest() - 980.0).abs() < 1e-9);
        // A cable that weighs more than t_max over its rise cannot hang.
        let heavy = Catenary { span: 35.0, rise: 15.0, weight: 70.0 };
        let least = heavy.horizontal_interval(10.0, 980.0).unwrap_err();
        assert!(least > 980.0 && least >= 70.0 * 15.0);
    }
}
