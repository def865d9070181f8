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

/// √(a² + b²) without libm's hypot (half the run time of this model went
/// there); the values here stay far from overflow.
#[inline(always)]
pub fn hyp(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}

/// x beyond this overflows sinh x (the cable would be kilometres long).
const X_MAX: f64 = 700.0;

/// sinh x, cosh x and tanh x (x ≥ 0) from one exponential: e = eˣ − 1
/// (expm1, exact near 0) gives sinh = e(e+2) / (2(e+1)) and
/// cosh = ((e+1)² + 1) / (2(e+1)); beyond x = 20, tanh = 1 in f64.
#[inline(always)]
fn hyperbolic(x: f64) -> (f64, f64, f64) {
    if x > 20.0 {
        let s = 0.5 * x.exp();
        return (s, s, 1.0);
    }
    let e = x.exp_m1();
    let (num, den) = (e * (e + 2.0), (e + 1.0) * (e + 1.0) + 1.0);
    (num / (2.0 * (e + 1.0)), den / (2.0 * (e + 1.0)), num / den)
}

/// S = sinh x / x and S′, accurate down to x = 0 (series below 10⁻²),
/// with sinh x and tanh x.
#[inline(always)]
fn sinhc(x: f64) -> (f64, f64, f64, f64) {
    let (sh, ch, th) = hyperbolic(x);
    if x < 1e-2 {
        let x2 = x * x;
        let s = 1.0 + x2 / 6.0 * (1.0 + x2 / 20.0 * (1.0 + x2 / 42.0));
        let ds = x / 3.0 * (1.0 + x2 / 10.0 * (1.0 + x2 / 28.0));
        (s, ds, sh, th)
    } else {
        (sh / x, (x * ch - sh) / (x * x), sh, th)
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
        let (s, _, _, th) = sinhc(x);
        let length = hyp(self.rise, self.span * s);
        let a = self.rise / th;
        let vertical = 0.5 * self.weight * (a - length);
        let top = 0.5 * self.weight * (a + length);
        let tension_platform = hyp(h, vertical);
        let tension_pulley = hyp(h, top);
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
        let (s, ds, sh, _) = sinhc(x);
        let length = hyp(self.rise, self.span * s);
        (x / h) * 0.5 * self.weight * (self.rise / (sh * sh) + self.span * self.span * s * ds / length)
    }

    /// How far the cable's lowest point lies below the platform, m: (T_p − H)/w
    /// where the lowest point is inside the span (c·(cosh u₀ − 1), with
    /// c = H/w and c·cosh u₀ = T_p/w), else 0 (the platform end is the
    /// lowest, or the pulley is, which is below the platform only when the
    /// rise is negative). Decreasing in H.
    pub fn drop_below_platform(&self, h: f64) -> f64 {
        let s = self.state(h);
        if s.vertical <= 0.0 && s.vertical + self.weight * s.length >= 0.0 { (s.tension_platform - h) / self.weight } else { 0.0 }
    }

    /// The least H in [lo, hi] at which the cable's lowest point is at most
    /// `room` below the platform (it stays off the ground), `None` when not
    /// even at `hi`.
    pub fn clearance_floor(&self, room: f64, lo: f64, hi: f64) -> Option<f64> {
        let over = |h: f64| self.drop_below_platform(h) - room;
        if over(hi) > 0.0 {
            return None;
        }
        Some(root(lo, hi, over, false))
    }

    /// The largest distance of the cable from its chord, measured square
    /// to the chord, m: the vertical [`Self::sag`] times d/ℓ (both are
    /// largest where the cable runs parallel to the chord). Unlike the
    /// vertical sag it vanishes as the cable nears the vertical (a cable
    /// 1 µm off its pulley's vertical read 1.03 m of vertical sag).
    pub fn offset_from_chord(&self, h: f64) -> f64 {
        self.sag(h) * self.span / hyp(self.span, self.rise)
    }

    /// The largest sag of the cable below its chord, measured vertically, m.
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
            // Any H within t_max separates the two roots.
            if fc.min(fd) <= t_max {
                break;
            }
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
        let over = |h: f64| highest(h) - t_max;
        let lo_t = root(floor, h_best, over, false);
        let hi_t = root(h_best, t_max, over, true);
        // The lowest tension is increasing in H: one root.
        let under = |h: f64| t_min - self.state(h).tension_lowest;
        let lo = if under(lo_t) <= 0.0 {
            lo_t
        } else if under(hi_t) > 0.0 {
            return Ok(None);
        } else {
            root(lo_t, hi_t, under, false)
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
            // The bounds are valid to second order in the error here.
            if b - a <= 1e-10 * b {
                break;
            }
        }
        let m = 0.5 * (a + b);
        // A minimum at an end: no inflection inside.
        if m - lo <= 1e-9 * hi { lo } else if hi - m <= 1e-9 * hi { hi } else { m }
    }
}

/// The end of {g ≤ 0} in [a, b] where g changes sign once: the smallest H
/// with g(H) ≤ 0 when `g` falls through 0 (`rising` = false), the largest
/// when it rises through 0; found by the Illinois variant of regula falsi
/// (superlinear, and it keeps the bracket), to 10⁻¹⁵ of H. An end where
/// g ≤ 0 already is returned as it is.
fn root(mut a: f64, mut b: f64, g: impl Fn(f64) -> f64, rising: bool) -> f64 {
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
        assert!(least >= 70.0 * 15.0, "{least}");
    }

    /// The branch and bound's bounds rest on V(H) being concave below one
    /// inflection and convex above it. Measured here by central second
    /// differences of V (not the code's V′) over a wide log-spaced range of
    /// H for 4,000 random cables (spans 0.1–200 m, rises −30…60 m, weights
    /// 0.001–3 N/m): V″ changes sign at most once, from − to +, and the
    /// inflection the code finds lies where the sign changes.
    #[test]
    fn v_is_concave_then_convex() {
        let mut seed = 0x9e3779b97f4a7c15u64;
        let mut uniform = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..4000 {
            let span = 10f64.powf(-1.0 + 3.3 * uniform());
            let rise = -30.0 + 90.0 * uniform();
            let weight = 10f64.powf(-3.0 + 3.5 * uniform());
            let c = Catenary { span, rise, weight };
            // x = w·d/(2H) from 10⁻³ to 60.
            let hs: Vec<f64> = (0..=600).map(|k| weight * span / (2.0 * 60.0 * 10f64.powf(-(k as f64) / 600.0 * 4.78))).collect();
            let mut signs = Vec::new();
            for h in &hs {
                let e = 1e-3 * h;
                let d2 = (c.vertical(h + e) - 2.0 * c.vertical(*h) + c.vertical(h - e)) / (e * e);
                let scale = (c.vertical(h + e).abs() + c.vertical(*h).abs()) / (h * h);
                if d2.abs() > 1e-4 * scale {
                    signs.push((d2 > 0.0, *h));
                }
            }
            let changes: Vec<usize> = (1..signs.len()).filter(|&k| signs[k].0 != signs[k - 1].0).collect();
            assert!(changes.len() <= 1, "span {span} rise {rise} w {weight}: V'' changes sign {} times", changes.len());
            if let Some(&k) = changes.first() {
                assert!(!signs[k - 1].0 && signs[k].0, "span {span} rise {rise} w {weight}: convex then concave");
                let found = c.inflection(hs[0], *hs.last().unwrap());
                assert!(found >= signs[k - 1].1 * 0.98 && found <= signs[k].1 * 1.02, "inflection {found} not in [{}, {}]", signs[k - 1].1, signs[k].1);
            }
        }
    }
}
