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

/// The horizontal tensions a cable can have at one pose
/// ([`Catenary::admissible`]), or why it has none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Admissible {
    /// H in [lo, hi], N, with V at each end, N, and V′ = dV/dH there.
    Interval { lo: f64, hi: f64, v_lo: f64, v_hi: f64, slope_lo: f64, slope_hi: f64 },
    /// Its largest tension exceeds t_max whatever H: the least it can have, N.
    OwnWeight { least_tension: f64 },
    /// Its lowest tension stays below t_min within t_max.
    Slack,
    /// It dips below the ground at every admissible H.
    Ground,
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

mod admissible;
mod lanes;

pub use admissible::admissible_four;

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

/// Below this x, S = sinh x / x, S′ and cosh x come from their Taylor
/// series, with no exponential ([`lanes`]). A taut stadium cable has
/// x = w·d/(2H) of 0.01–0.3.
const SERIES_X: f64 = 0.5;

/// S = sinh x / x and S′, accurate down to x = 0, with sinh x and coth x.
#[inline(always)]
fn sinhc(x: f64) -> (f64, f64, f64, f64) {
    <f64 as lanes::CatenaryReal>::sinhc(x)
}

impl Catenary {
    /// x = w·d / (2H), the catenary's half-span in units of its parameter.
    #[inline]
    fn x(&self, h: f64) -> f64 {
        (self.weight * self.span / (2.0 * h)).min(X_MAX)
    }

    /// The cable at horizontal tension `h` > 0 (eqs. S1, S2).
    pub fn state(&self, h: f64) -> CableState {
        self.parts(h).0
    }

    /// The state at `h` with the slopes dV/dH and dV_top/dH of its two end
    /// forces (V_top = V + w·L, the pulley's vertical tension): eqs. S1, S2
    /// differentiated in closed form, dx/dH = −x/H,
    /// dV/dH = k·(h / sinh²x + d²·S·S′ / L) and dV_top/dH = k·(h / sinh²x − d²·S·S′ / L),
    /// k = (x/H)·(w/2). The state's bits are those of [`Self::state`].
    #[inline]
    pub fn state_and_slopes(&self, h: f64) -> (CableState, f64, f64) {
        let p = lanes::parts(self.span, self.rise, self.weight, h);
        let (dv, dtop) = lanes::slopes(&p, self.span, self.rise, self.weight, h);
        (Self::state_of(h, &p), dv, dtop)
    }

    /// The state at `h` and the intermediate x, S, S′ and sinh x.
    #[inline(always)]
    fn parts(&self, h: f64) -> (CableState, f64, f64, f64, f64) {
        let p = lanes::parts(self.span, self.rise, self.weight, h);
        (Self::state_of(h, &p), p.x, p.s, p.ds, p.sh)
    }

    #[inline(always)]
    fn state_of(h: f64, p: &lanes::Parts<f64>) -> CableState {
        CableState { horizontal: h, vertical: p.vertical, tension_platform: p.tension_platform, tension_pulley: p.tension_pulley, tension_lowest: p.tension_lowest, length: p.length }
    }

    /// The largest tension along the cable and its slope in H, from the
    /// state at `h` and its slopes ([`Self::state_and_slopes`]).
    #[inline]
    fn highest_of(&self, h: f64, s: &CableState, dv: f64, dtop: f64) -> (f64, f64) {
        let slope = if s.tension_pulley >= s.tension_platform { (h + (s.vertical + self.weight * s.length) * dtop) / s.tension_pulley } else { (h + s.vertical * dv) / s.tension_platform };
        (s.tension_highest(), slope)
    }

    /// The slope in H of the lowest tension along the cable, from the state
    /// at `h` and its slopes.
    #[inline]
    fn lowest_slope_of(&self, h: f64, s: &CableState, dv: f64, dtop: f64) -> f64 {
        let top = s.vertical + self.weight * s.length;
        if s.vertical <= 0.0 && top >= 0.0 {
            1.0
        } else if s.tension_platform <= s.tension_pulley {
            (h + s.vertical * dv) / s.tension_platform
        } else {
            (h + top * dtop) / s.tension_pulley
        }
    }

    /// V(H), N (eq. S1).
    #[inline]
    pub fn vertical(&self, h: f64) -> f64 {
        let x = self.x(h);
        let (s, _, _, coth) = sinhc(x);
        // The same operations as in `parts`, so the same bits.
        0.5 * self.weight * (self.rise * coth - hyp(self.rise, self.span * s))
    }

    /// dV/dH (dimensionless), from eq. S1 differentiated in closed form:
    /// dV/dH = (x/H)·(w/2)·(h / sinh²x + d²·S·S′ / L), S = sinh x / x.
    pub fn vertical_slope(&self, h: f64) -> f64 {
        let x = self.x(h);
        let (s, ds, sh, _) = sinhc(x);
        let length = hyp(self.rise, self.span * s);
        (x / h) * 0.5 * self.weight * (self.rise / (sh * sh) + self.span * self.span * s * ds / length)
    }

    /// A lower bound of V′ on [a, b] from its two ends alone, no search:
    /// V′ = (h/d)/S² + x²·d·S·S′/L (eq. S1 differentiated, S = sinh x / x,
    /// x = w·d/(2H)). S, S′, S/L and x² all grow with x, so the second term
    /// is least at the smaller x (H = b) and the first at the larger x
    /// (H = a) where h > 0, at the smaller where h < 0. Loose on a wide
    /// interval, exact as it shrinks.
    pub fn least_slope_on(&self, a: f64, b: f64) -> f64 {
        let part = |h: f64| {
            let x = self.x(h);
            let (s, ds, _, _) = sinhc(x);
            (self.rise / (self.span * s * s), x * x * self.span * s * ds / hyp(self.rise, self.span * s))
        };
        let (first_a, _) = part(a);
        let (first_b, second_b) = part(b);
        let first = if self.rise > 0.0 { first_a } else { first_b };
        // Less a few ulps of rounding.
        (first + second_b) - 1e-12 * (first.abs() + second_b.abs())
    }

    /// How far the cable's lowest point lies below the platform, m: (T_p − H)/w
    /// where the lowest point is inside the span (c·(cosh u₀ − 1), with
    /// c = H/w and c·cosh u₀ = T_p/w), else 0 (the platform end is the
    /// lowest, or the pulley is, which is below the platform only when the
    /// rise is negative). Decreasing in H.
    pub fn drop_below_platform(&self, h: f64) -> f64 {
        self.drop_of(&self.state(h))
    }

    /// [`Self::drop_below_platform`] of a state.
    #[inline]
    fn drop_of(&self, s: &CableState) -> f64 {
        if !(s.vertical.is_finite() && s.length.is_finite()) {
            // A cable kilometres long (H near w·d/1400): as deep as it gets.
            return f64::INFINITY;
        }
        if s.vertical <= 0.0 && s.vertical + self.weight * s.length >= 0.0 { (s.tension_platform - s.horizontal) / self.weight } else { 0.0 }
    }

    /// The least H in [lo, hi] at which the cable's lowest point is at most
    /// `room` below the platform (it stays off the ground), `None` when not
    /// even at `hi`.
    pub fn clearance_floor(&self, room: f64, lo: f64, hi: f64) -> Option<f64> {
        let over = |h: f64| self.drop_below_platform(h) - room;
        if over(hi) > 0.0 {
            return None;
        }
        if over(lo) <= 0.0 {
            return Some(lo);
        }
        Some(self.floor_by_newton(room, lo, hi))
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

    /// The inflection of V(H) in [lo, hi]: V is concave below it and convex
    /// above (V′ is decreasing, then increasing), so it is the minimum of
    /// V′, found by Brent's method (parabolic steps through the last three
    /// points, golden-section steps where those would not shrink the
    /// bracket); `lo` or `hi` when V has no inflection inside.
    pub fn inflection(&self, lo: f64, hi: f64) -> f64 {
        if hi <= lo {
            return lo;
        }
        // V′ is flat at its minimum: an error δ in H moves V′ by O(δ²),
        // 10⁻¹² of V′ for a bracket of 10⁻⁶·H (the branch and bound's slope
        // bound allows 10⁻⁹).
        let m = super::minimum::brent_minimum(|h: f64| self.vertical_slope(h), lo, hi, 0.25e-6, f64::MIN_POSITIVE, 200);
        // A minimum at an end: no inflection inside.
        if m - lo <= 1e-6 * hi { lo } else if hi - m <= 1e-6 * hi { hi } else { m }
    }
}

/// Uniform numbers in [0, 1) from xorshift64 with `seed`: the random
/// cables of the tests below, the same sequence on every run.
#[cfg(test)]
fn uniform_from(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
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
        let mut uniform = uniform_from(0x9e3779b97f4a7c15u64);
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

#[cfg(test)]
mod interval_tests {
    use super::*;

    /// The Newton path and the search give the same interval (to 10⁻¹³ of
    /// t_max) for 20,000 random cables and limits; the Newton path answers
    /// nearly all of them.
    #[test]
    fn newton_interval_is_the_searched_one() {
        let mut uniform = uniform_from(0x2545f4914f6cdd1du64);
        let (mut newton, mut total) = (0, 0);
        for _ in 0..20_000 {
            let span = 10f64.powf(-1.0 + 2.5 * uniform());
            let rise = -20.0 + 80.0 * uniform();
            let weight = 10f64.powf(-3.0 + 3.0 * uniform());
            let t_max = 10f64.powf(1.5 + 3.0 * uniform());
            let t_min = if uniform() < 0.1 { 0.0 } else { t_max * 0.3 * uniform() };
            let c = Catenary { span, rise, weight };
            let searched = c.horizontal_interval_by_search(t_min, t_max);
            total += 1;
            let Some(fast) = c.horizontal_interval_by_newton(t_min, t_max) else { continue };
            newton += 1;
            let ctx = format!("span {span} rise {rise} w {weight} t [{t_min}, {t_max}]");
            match (fast, searched) {
                (None, Ok(None)) => {}
                (Some((a, b)), Ok(Some((c, d)))) => {
                    assert!((a - c).abs() <= 1e-13 * t_max && (b - d).abs() <= 1e-13 * t_max, "{ctx}: newton [{a}, {b}] search [{c}, {d}]");
                }
                (fast, searched) => panic!("{ctx}: newton {fast:?} search {searched:?}"),
            }
        }
        assert!(newton * 10 >= total * 8, "newton answered {newton} of {total}");
    }
}

#[cfg(test)]
mod slope_tests {
    use super::*;

    /// The end-point bound never exceeds V′ sampled densely on the
    /// interval (20,000 random cables and intervals), and it closes on the
    /// least V′ as the interval shrinks.
    #[test]
    fn least_slope_bounds_the_sampled_slope() {
        let mut uniform = uniform_from(0x6a09e667f3bcc909u64);
        for _ in 0..20_000 {
            let c = Catenary { span: 10f64.powf(-1.0 + 2.5 * uniform()), rise: -20.0 + 70.0 * uniform(), weight: 10f64.powf(-3.0 + 3.0 * uniform()) };
            let a = 10f64.powf(-1.0 + 3.5 * uniform());
            let b = a * (1.0 + 10f64.powf(-6.0 + 6.0 * uniform()));
            let bound = c.least_slope_on(a, b);
            let least = (0..=200).map(|k| c.vertical_slope(a + (b - a) * k as f64 / 200.0)).fold(f64::INFINITY, f64::min);
            assert!(bound <= least + 1e-12 * least.abs(), "{c:?} on [{a}, {b}]: bound {bound} above the least sampled slope {least}");
            if b - a <= 1e-5 * a {
                assert!(least - bound <= 1e-3 * least.abs() + 1e-9, "{c:?} on [{a}, {b}]: bound {bound} far below {least}");
            }
        }
    }
}

#[cfg(test)]
mod clearance_tests {
    use super::*;
    use crate::physics::roots::root;

    /// The Newton floor is the regula-falsi root of the depth (to 10⁻¹³ of
    /// the interval) for random cables at heights 0–20 m. At height 0 the
    /// depth (T_p − H)/w has a double root where V = 0 and cancels to 0 in
    /// f64 up to 10⁻⁵ of H before it, where regula falsi stops; Newton on
    /// −V finds V = 0 itself.
    #[test]
    fn newton_floor_is_the_bracketed_root() {
        let mut uniform = uniform_from(0x853c49e6748fea9bu64);
        let mut bound = 0;
        for _ in 0..20_000 {
            let c = Catenary { span: 10f64.powf(-1.0 + 2.5 * uniform()), rise: -10.0 + 60.0 * uniform(), weight: 10f64.powf(-3.0 + 3.0 * uniform()) };
            let room = if uniform() < 0.3 { 0.0 } else { 20.0 * uniform() * uniform() };
            let Ok(Some((lo, hi))) = c.horizontal_interval(5.0, 10f64.powf(2.0 + 2.0 * uniform())) else { continue };
            let over = |h: f64| c.drop_below_platform(h) - room;
            let fast = c.clearance_floor(room, lo, hi);
            let slow = (over(hi) <= 0.0).then(|| root(lo, hi, over, false));
            match (fast, slow) {
                (Some(a), Some(b)) => {
                    bound += (b > lo) as usize;
                    if room > 0.0 {
                        assert!((a - b).abs() <= 1e-13 * hi, "{c:?} room {room} [{lo}, {hi}]: newton {a} regula falsi {b}");
                    } else {
                        // Regula falsi stops short, where the depth cancels.
                        assert!(b <= a * (1.0 + 1e-13) && a - b <= 1e-4 * hi, "{c:?} room 0 [{lo}, {hi}]: newton {a} regula falsi {b}");
                    }
                    assert!(over(a) <= 0.0, "{c:?} room {room}: the floor {a} is below the ground");
                }
                (None, None) => {}
                other => panic!("{c:?} room {room}: {other:?}"),
            }
        }
        assert!(bound > 300, "the ground bound only {bound} cables");
    }
}
