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
/// series, with no exponential: eight terms, the first one left out below
/// 10⁻¹⁸ of the sum. A taut stadium cable has x = w·d/(2H) of 0.01–0.3.
const SERIES_X: f64 = 0.5;

/// Σ c_k·y^k by Horner's rule.
#[inline(always)]
fn horner<const N: usize>(y: f64, c: [f64; N]) -> f64 {
    c.iter().rev().fold(0.0, |acc, c| acc * y + c)
}

/// S = sinh x / x and S′, accurate down to x = 0, with sinh x and coth x.
#[inline(always)]
fn sinhc(x: f64) -> (f64, f64, f64, f64) {
    if x < SERIES_X {
        // 1/(2k+1)! and 1/(2k)!, k = 0..7.
        const S: [f64; 8] = [1.0, 1.0 / 6.0, 1.0 / 120.0, 1.0 / 5040.0, 1.0 / 362880.0, 1.0 / 39916800.0, 1.0 / 6227020800.0, 1.0 / 1307674368000.0];
        const C: [f64; 8] = [1.0, 1.0 / 2.0, 1.0 / 24.0, 1.0 / 720.0, 1.0 / 40320.0, 1.0 / 3628800.0, 1.0 / 479001600.0, 1.0 / 87178291200.0];
        // S′ = Σ 2k·x^(2k−1)/(2k+1)!, k = 1..8.
        const DS: [f64; 8] = [2.0 / 6.0, 4.0 / 120.0, 6.0 / 5040.0, 8.0 / 362880.0, 10.0 / 39916800.0, 12.0 / 6227020800.0, 14.0 / 1307674368000.0, 16.0 / 355687428096000.0];
        let y = x * x;
        let s = horner(y, S);
        let sh = x * s;
        return (s, x * horner(y, DS), sh, horner(y, C) / sh);
    }
    let (sh, ch, th) = hyperbolic(x);
    (sh / x, (x * ch - sh) / (x * x), sh, 1.0 / th)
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
        let (state, x, s, ds, sh) = self.parts(h);
        let k = (x / h) * 0.5 * self.weight;
        let p = self.rise / (sh * sh);
        let q = self.span * self.span * s * ds / state.length;
        (state, k * (p + q), k * (p - q))
    }

    /// The state at `h` and the intermediate x, S, S′ and sinh x.
    #[inline(always)]
    fn parts(&self, h: f64) -> (CableState, f64, f64, f64, f64) {
        let x = self.x(h);
        let (s, ds, sh, coth) = sinhc(x);
        let length = hyp(self.rise, self.span * s);
        let a = self.rise * coth;
        let vertical = 0.5 * self.weight * (a - length);
        let top = 0.5 * self.weight * (a + length);
        let tension_platform = hyp(h, vertical);
        let tension_pulley = hyp(h, top);
        let tension_lowest = if vertical <= 0.0 && top >= 0.0 { h } else { tension_platform.min(tension_pulley) };
        (CableState { horizontal: h, vertical, tension_platform, tension_pulley, tension_lowest, length }, x, s, ds, sh)
    }

    /// The largest tension along the cable and its slope in H, at `h`,
    /// with dV/dH.
    #[inline]
    fn highest_and_slope(&self, h: f64) -> (CableState, f64, f64, f64) {
        let (s, dv, dtop) = self.state_and_slopes(h);
        let slope = if s.tension_pulley >= s.tension_platform { (h + (s.vertical + self.weight * s.length) * dtop) / s.tension_pulley } else { (h + s.vertical * dv) / s.tension_platform };
        (s, s.tension_highest(), slope, dv)
    }

    /// The lowest tension along the cable and its slope in H, at `h`,
    /// with dV/dH.
    #[inline]
    fn lowest_and_slope(&self, h: f64) -> (CableState, f64, f64) {
        let (s, dv, dtop) = self.state_and_slopes(h);
        let top = s.vertical + self.weight * s.length;
        let slope = if s.vertical <= 0.0 && top >= 0.0 {
            1.0
        } else if s.tension_platform <= s.tension_pulley {
            (h + s.vertical * dv) / s.tension_platform
        } else {
            (h + top * dtop) / s.tension_pulley
        };
        (s, slope, dv)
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
        Some(self.floor_by_newton(room, lo, hi, &Inside::default()))
    }

    /// The floor of [`Self::clearance_floor`] where the cable dips too low
    /// at `lo` and not at `hi`.
    fn floor_by_newton(&self, room: f64, lo: f64, hi: f64, inside: &Inside) -> f64 {
        // Newton's method on the depth below the platform where the lowest
        // point is inside the span, (T_p − H)/w − room, with slope
        // ((H + V·V′)/T_p − 1)/w; at room = 0 on −V instead (the lowest point
        // leaves the span as V reaches 0, where the depth has a double root).
        let g = |h: f64| {
            let (s, dv, _) = self.state_and_slopes(h);
            let inside_span = s.vertical <= 0.0 && s.vertical + self.weight * s.length >= 0.0;
            // Where the lowest point is the platform (V > 0), the depth
            // goes on smoothly as −(T_p − H)/w, the height of the catenary's
            // vertex below... above it: negative, as the depth's 0 is.
            let depth = |sign: f64| (sign * (s.tension_platform - h) / self.weight - room, sign * ((h + s.vertical * dv) / s.tension_platform - 1.0) / self.weight);
            let (value, slope) = match (inside_span, room > 0.0) {
                (true, true) => depth(1.0),
                (false, true) if s.vertical > 0.0 => depth(-1.0),
                (_, false) if s.vertical > 0.0 || inside_span => (-s.vertical, -dv),
                _ => (-room, 0.0),
            };
            inside.keep(s, dv, value);
            (value, slope)
        };
        // The parabola's estimate: a cable of weight w and horizontal
        // tension H hangs w·x²/(2H) below its lowest point, which gives
        // H = w·d² / (2·(√(room + h) + √room)²) for a depth `room`.
        let estimate = self.weight * self.span * self.span / (2.0 * ((room + self.rise).max(0.0).sqrt() + room.sqrt()).powi(2));
        newton_root_in(hi, lo, if estimate.is_finite() { estimate.clamp(lo, hi) } else { lo }, g, room > 0.0)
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
        match self.horizontal_interval_by_newton(t_min, t_max) {
            Some(interval) => Ok(interval),
            None => self.horizontal_interval_by_search(t_min, t_max),
        }
    }

    /// Everything [`Self::horizontal_interval`] and
    /// [`Self::clearance_floor`] say together, with V at both ends: the
    /// horizontal tensions at which the cable keeps its limits and its
    /// lowest point at most `room` below the platform.
    pub fn admissible(&self, t_min: f64, t_max: f64, room: f64) -> Admissible {
        let floor = self.weight * self.span / (2.0 * X_MAX);
        // Each root below is the last point its search evaluated inside, so
        // the state there is taken from the search, not computed again.
        let inside = Inside::default();
        let Some(hi) = self.upper_end_by_newton(t_max, &inside) else { return self.admissible_by_search(t_min, t_max, room) };
        let (at_hi, slope_hi) = inside.state_at(self, hi);
        if t_min - at_hi.tension_lowest > 0.0 {
            // The lowest tension increases with H: below t_min at the top of
            // the interval, it is everywhere.
            return Admissible::Slack;
        }
        if self.drop_of(&at_hi) - room > 0.0 {
            return Admissible::Ground;
        }
        // The three lower bounds (t_min, ground, the slack root of t_max):
        // the t_min root first (a few steps from the straight cable's
        // estimate), then the ground floor above it where the cable still
        // dips too low there, then the slack root where the largest tension
        // exceeds t_max at that point.
        let under = |h: f64| {
            let (s, slope, dv) = self.lowest_and_slope(h);
            inside.keep(s, dv, t_min - s.tension_lowest);
            (t_min - s.tension_lowest, -slope)
        };
        let chord = hyp(self.span, self.rise);
        let t_lo = if t_min <= 0.0 { floor } else { newton_root(hi, floor, (t_min * self.span / chord).clamp(floor, hi), under) };
        let (mut at_lo, mut slope_lo) = inside.state_at(self, t_lo);
        if self.drop_of(&at_lo) - room > 0.0 {
            let h = self.floor_by_newton(room, t_lo, hi, &inside);
            (at_lo, slope_lo) = inside.state_at(self, h);
        }
        if at_lo.tension_highest() <= t_max {
            // Within t_max at the lower end and at hi, so in between (the
            // largest tension is U-shaped).
            return Admissible::Interval { lo: at_lo.horizontal, hi, v_lo: at_lo.vertical, v_hi: at_hi.vertical, slope_lo, slope_hi };
        }
        // The slack root of the largest tension lies between the two.
        let over = |h: f64| self.state(h).tension_highest() - t_max;
        let (lo, slope_lo, _) = self.state_and_slopes(root(at_lo.horizontal, hi, over, false));
        Admissible::Interval { lo: lo.horizontal, hi, v_lo: lo.vertical, v_hi: at_hi.vertical, slope_lo, slope_hi }
    }

    /// [`Self::admissible`] from the searched interval.
    fn admissible_by_search(&self, t_min: f64, t_max: f64, room: f64) -> Admissible {
        match self.horizontal_interval_by_search(t_min, t_max) {
            Err(least) => Admissible::OwnWeight { least_tension: least },
            Ok(None) => Admissible::Slack,
            Ok(Some((lo, hi))) => match self.clearance_floor(room, lo, hi) {
                None => Admissible::Ground,
                Some(lo) => Admissible::Interval { lo, hi, v_lo: self.vertical(lo), v_hi: self.vertical(hi), slope_lo: self.vertical_slope(lo), slope_hi: self.vertical_slope(hi) },
            },
        }
    }

    /// The upper end of the interval: where the largest tension rises
    /// through t_max, by Newton's method from the straight cable's estimate
    /// (see [`Self::horizontal_interval_by_newton`]).
    fn upper_end_by_newton(&self, t_max: f64, inside: &Inside) -> Option<f64> {
        let floor = self.weight * self.span / (2.0 * X_MAX);
        let chord = hyp(self.span, self.rise);
        // The straight cable's H at t_max, less half the weight of its rise.
        let start = ((t_max - 0.5 * self.weight * self.rise.abs()) * self.span / chord).clamp(2.0 * floor, t_max);
        let over = |h: f64| {
            let (s, t, slope, dv) = self.highest_and_slope(h);
            inside.keep(s, dv, t - t_max);
            (t - t_max, slope)
        };
        newton_root_from_above(floor, t_max, start, over)
    }

    /// [`Self::horizontal_interval`] in a handful of evaluations, where the
    /// cable is taut enough for its largest tension to rise through t_max
    /// from the straight cable's estimate: the upper end by Newton's method
    /// on that rising branch (the largest tension is convex there, so the
    /// steps approach it from above), which gives a point within t_max and so
    /// separates the two roots; then the lower end of the t_min bound below
    /// it, and the slack root of the largest tension only where t_min's root
    /// lies beyond it. `None` where that does not apply (no point within
    /// t_max found this way): the search decides those.
    fn horizontal_interval_by_newton(&self, t_min: f64, t_max: f64) -> Option<Option<(f64, f64)>> {
        self.interval_ends_by_newton(t_min, t_max).map(|i| i.map(|(lo, hi)| (lo.horizontal, hi.horizontal)))
    }

    /// [`Self::horizontal_interval_by_newton`] with the cable's states at
    /// the two ends.
    fn interval_ends_by_newton(&self, t_min: f64, t_max: f64) -> Option<Option<(CableState, CableState)>> {
        let floor = self.weight * self.span / (2.0 * X_MAX);
        let chord = hyp(self.span, self.rise);
        let hi = self.upper_end_by_newton(t_max, &Inside::default())?;
        let state = self.state(hi);
        if t_min - state.tension_lowest > 0.0 {
            return Some(None);
        }
        if t_min <= 0.0 {
            // Only the largest tension bounds H below: the slack root.
            return None;
        }
        let under = |h: f64| {
            let (s, slope, _) = self.lowest_and_slope(h);
            (t_min - s.tension_lowest, -slope)
        };
        let (g_floor, _) = under(floor);
        let t_lo = if g_floor <= 0.0 { floor } else { newton_root(hi, floor, (t_min * self.span / chord).clamp(floor, hi), under) };
        let at_lo = self.state(t_lo);
        if at_lo.tension_highest() <= t_max {
            return Some(Some((at_lo, state)));
        }
        let over_at = |h: f64| self.state(h).tension_highest() - t_max;
        Some(Some((self.state(root(t_lo, hi, over_at, false)), state)))
    }

    /// [`Self::horizontal_interval`] by search: a golden-section search for
    /// the least largest tension, then the roots on either side of it.
    fn horizontal_interval_by_search(&self, t_min: f64, t_max: f64) -> Result<Option<(f64, f64)>, f64> {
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

/// The state and dV/dH at the last point a root search evaluated inside
/// (g ≤ 0): the point [`newton_root`] and [`newton_root_from_above`] return.
#[derive(Default)]
struct Inside(std::cell::Cell<Option<(CableState, f64)>>);

impl Inside {
    /// Note the state and dV/dH at a point where the search's function is `g`.
    fn keep(&self, state: CableState, slope: f64, g: f64) {
        if g <= 0.0 {
            self.0.set(Some((state, slope)));
        }
    }

    /// The state and dV/dH at `h`: the kept ones when they are at `h` (the
    /// same bits as computing them), else computed.
    fn state_at(&self, cable: &Catenary, h: f64) -> (CableState, f64) {
        match self.0.get() {
            Some((s, slope)) if s.horizontal.to_bits() == h.to_bits() => (s, slope),
            _ => {
                let (s, slope, _) = cable.state_and_slopes(h);
                (s, slope)
            }
        }
    }
}

/// The boundary of {g ≤ 0} between `inside` (g ≤ 0 there) and `outside`
/// (g > 0), where g changes sign once, by Newton's method on g and its
/// slope from `start` (bisection where a step leaves the bracket); returned
/// on the inside, within about 10⁻¹⁵ of it, as [`root`] does.
fn newton_root(inside: f64, outside: f64, start: f64, g: impl Fn(f64) -> (f64, f64)) -> f64 {
    newton_root_in(inside, outside, start, g, false)
}

/// [`newton_root`], with the steps taken in 1/x where `reciprocal` (for
/// functions nearly linear in 1/H, as a cable's depth is: w·d²/(8H) for a
/// level one).
fn newton_root_in(inside: f64, outside: f64, start: f64, g: impl Fn(f64) -> (f64, f64), reciprocal: bool) -> f64 {
    let (mut a, mut b) = (inside, outside);
    let between = |x: f64, a: f64, b: f64| x > a.min(b) && x < a.max(b);
    // The bracket's middle: geometric where it spans decades (H from
    // w·d/1400 up to t_max), so that a bisection gains a factor each time.
    let middle = |a: f64, b: f64| if a > 0.0 && b > 0.0 && a.max(b) > 4.0 * a.min(b) { (a * b).sqrt() } else { 0.5 * (a + b) };
    let mut x = if start >= a.min(b) && start <= a.max(b) { start } else { middle(a, b) };
    // Newton's steps must halve the bracket, or their own length, every
    // three; else bisect (far from the root, in a cable's exponential
    // regime, they crawl). Steps converging from one side leave the far end
    // of the bracket where it was, so the bracket alone would bisect them.
    let mut width = (b - a).abs();
    let mut step_then = f64::INFINITY;
    for step_count in 0..200 {
        let (gx, slope) = g(x);
        if gx <= 0.0 {
            a = x;
        } else {
            b = x;
        }
        if (b - a).abs() <= 1e-15 * a.abs().max(b.abs()) {
            break;
        }
        let step = gx / slope;
        let mut next = if reciprocal { x / (1.0 + step / x) } else { x - step };
        if step.abs() <= 1e-15 * x.abs() {
            if gx <= 0.0 {
                return x;
            }
            // The root is within a few ulps: confirm a point inside it.
            next = x + 1e-15 * x.abs() * (a - x).signum();
        }
        if step_count % 3 == 2 {
            let now = (b - a).abs();
            if now > 0.5 * width && step.abs() > 0.5 * step_then {
                next = middle(a, b);
            }
            width = now;
            step_then = step.abs();
        }
        x = if between(next, a, b) { next } else { middle(a, b) };
    }
    a
}

/// The upper root of g = T_high − t_max on its rising, convex branch by
/// Newton's method from `start` in [lo, hi]: from above the root the steps
/// stay above it; from below the first step lands above it. `None` where
/// the slope is not positive on the way (the start lies left of the least
/// largest tension, or no H keeps it within t_max) or no point with g ≤ 0
/// is found.
fn newton_root_from_above(lo: f64, hi: f64, start: f64, g: impl Fn(f64) -> (f64, f64)) -> Option<f64> {
    let mut x = start;
    let mut inside = None;
    for _ in 0..60 {
        let (gx, slope) = g(x);
        if gx <= 0.0 {
            inside = Some(x);
            if slope <= 0.0 {
                // Left of the least largest tension: the upper root is
                // further right; the caller's search finds it.
                return None;
            }
        }
        if !(slope > 0.0) || !gx.is_finite() {
            return None;
        }
        let step = gx / slope;
        if step.abs() <= 1e-15 * x.abs() {
            if gx <= 0.0 {
                return Some(x);
            }
            // The root is a few ulps below: the nearest point at or below it.
            return (0..6).map(|k| x - 4e-16 * f64::from(1u32 << k) * x.abs()).find(|p| g(*p).0 <= 0.0);
        }
        let next = x - step;
        if !(next > lo && next < hi) {
            return None;
        }
        if let Some(i) = inside
            && next < i
        {
            return None;
        }
        x = next;
    }
    None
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
