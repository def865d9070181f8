//! The twin's one cable: the shader's f32 functions (`select`, `min_of`,
//! `max_of`, its own `exp` and `ln`), the catenary's state and slopes, and
//! the regula falsi the interval search falls back on.

use super::*;


/// WGSL `select(a, b, c)`: b where c, else a.
#[inline(always)]
pub(super) fn select(a: f32, b: f32, c: bool) -> f32 {
    if c { b } else { a }
}

/// b where b < a, else a (the shader's `min_of`).
#[inline(always)]
pub(super) fn min_of(a: f32, b: f32) -> f32 {
    select(a, b, b < a)
}

/// b where b > a, else a (the shader's `max_of`).
#[inline(always)]
pub(super) fn max_of(a: f32, b: f32) -> f32 {
    select(a, b, b > a)
}

/// The shader's `mix`: a digest step (wrapping u32 arithmetic as in WGSL,
/// where the rotation is written as two shifts).
#[inline(always)]
pub(super) fn mix(d: u32, v: u32) -> u32 {
    d.rotate_left(5) ^ v.wrapping_mul(0x9e37_79b1)
}

/// e^x for |x| ≤ 80 (clamped beyond): x = k·ln2 + r, |r| ≤ ln2/2, with
/// ln2 split in a 9-bit head and a tail (k·LN2_HI is exact), e^r by its
/// Taylor polynomial of degree 7 (truncation < 6·10⁻⁹ relative) and 2^k
/// from the exponent bits.
pub fn exp(x: f32) -> f32 {
    let x = min_of(max_of(x, -EXP_ARG_MAX), EXP_ARG_MAX);
    let k = (x * INV_LN2 + 0.5).floor();
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let p = 1.0 + r * (1.0 + r * (0.5 + r * (E3 + r * (E4 + r * (E5 + r * (E6 + r * E7))))));
    let scale = f32::from_bits(((k as i32 + 127) as u32) << 23);
    p * scale
}

/// ln x for a positive normal x: x = 2^e·m with m in [√½, √2), ln m =
/// 2·atanh((m − 1)/(m + 1)) by its series to s⁹ (truncation < 10⁻⁹).
pub fn ln(x: f32) -> f32 {
    let bits = x.to_bits();
    let e = (bits >> 23) as i32 - 127;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let big = m > SQRT2;
    let m = select(m, m * 0.5, big);
    let e = if big { e + 1 } else { e };
    let s = (m - 1.0) / (m + 1.0);
    let z = s * s;
    let poly = s * (2.0 + z * (L3 + z * (L5 + z * (L7 + z * L9))));
    let ef = e as f32;
    ef * LN2_HI + (ef * LN2_LO + poly)
}

/// sinh x / x, its derivative, cosh x and sinh x at x ≥ 0: series below
/// [`SERIES_BELOW`] (no cancellation, and exact down to x → 0), from one
/// [`exp`] above.
#[derive(Debug, Clone, Copy)]
pub(super) struct Hyperbolic {
    pub(super) s: f32,
    pub(super) ds: f32,
    pub(super) cosh: f32,
    pub(super) sinh: f32,
}

pub(super) fn hyperbolic(x: f32) -> Hyperbolic {
    if x < SERIES_BELOW {
        let x2 = x * x;
        let s = 1.0 + x2 * (S1 + x2 * (S2 + x2 * (S3 + x2 * (S4 + x2 * S5))));
        let ds = x * (D1 + x2 * (D2 + x2 * (D3 + x2 * (D4 + x2 * D5))));
        let cosh = 1.0 + x2 * (C1 + x2 * (C2 + x2 * (C3 + x2 * (C4 + x2 * C5))));
        Hyperbolic { s, ds, cosh, sinh: x * s }
    } else {
        let e = exp(x);
        let ei = 1.0 / e;
        let sinh = (e - ei) * 0.5;
        let cosh = (e + ei) * 0.5;
        Hyperbolic { s: sinh / x, ds: (x * cosh - sinh) / (x * x), cosh, sinh }
    }
}

/// One cable at one pose (the shader keeps these in `cab`, one vec4 a
/// field over the four cables).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Cable {
    /// ĥ toward the pulley (zero for a vertical cable).
    pub(super) dir: [f32; 2],
    pub(super) span: f32,
    pub(super) rise: f32,
    pub(super) rise2: f32,
    /// w·d/2, N: x = half_wd / H.
    pub(super) half_wd: f32,
    pub(super) lo: f32,
    pub(super) hi: f32,
    pub(super) inflection: f32,
    pub(super) vertical: bool,
    /// A vertical cable's range of V, N.
    pub(super) vlo: f32,
    pub(super) vhi: f32,
    /// V and V′ at lo and at hi (a cable that is not vertical).
    pub(super) elo: f32,
    pub(super) ehi: f32,
    pub(super) slo: f32,
    pub(super) shi: f32,
}

/// The cable at horizontal tension h: V, V + w·L (the vertical force at
/// the pulley), the tension at the platform, the largest and the lowest.
#[derive(Debug, Clone, Copy)]
pub(super) struct State {
    pub(super) vertical: f32,
    pub(super) top: f32,
    pub(super) platform: f32,
    pub(super) highest: f32,
    pub(super) lowest: f32,
}

/// [`Cable::parts`].
#[derive(Debug, Clone, Copy)]
struct Parts {
    s: State,
    pulley: f32,
    x: f32,
    y: Hyperbolic,
    reach: f32,
    length: f32,
}

/// [`Cable::sloped`]: the state and the slopes the interval searches take.
#[derive(Debug, Clone, Copy)]
pub(super) struct Sloped {
    pub(super) s: State,
    pub(super) pulley: f32,
    pub(super) dv: f32,
    pub(super) dtop: f32,
}

impl Sloped {
    /// The largest tension's slope in H: at the pulley where that end's
    /// tension is the larger.
    pub(super) fn highest_slope(&self, h: f32) -> f32 {
        let s = &self.s;
        select((h + s.vertical * self.dv) / s.platform, (h + s.top * self.dtop) / self.pulley, self.pulley >= s.platform)
    }

    /// The lowest tension's slope in H: 1 where the lowest point is inside
    /// the span (the lowest tension is H), else the lower end's.
    pub(super) fn lowest_slope(&self, h: f32) -> f32 {
        let s = &self.s;
        let end = select((h + s.top * self.dtop) / self.pulley, (h + s.vertical * self.dv) / s.platform, s.platform <= self.pulley);
        select(end, 1.0, s.vertical <= 0.0 && s.top >= 0.0)
    }

    /// The ground search's function and slope (`Catenary`'s depth): the
    /// lowest point's depth below the platform less `room`, V²/((T_p + H)·w)
    /// where it is inside the span (the depth (T_p − H)/w without its
    /// cancellation) with slope V·(V′ − V/(T_p + H))/(T_p·w), the same
    /// negated where the platform is the lowest point (V > 0); at room = 0,
    /// −V itself.
    pub(super) fn depth(&self, h: f32, weight: f32, room: f32) -> (f32, f32) {
        let s = &self.s;
        let inside_span = s.vertical <= 0.0 && s.top >= 0.0;
        let depth = (s.vertical * s.vertical) / ((s.platform + h) * weight);
        let slope = (s.vertical * (self.dv - s.vertical / (s.platform + h))) / (s.platform * weight);
        if room > 0.0 {
            if inside_span {
                (depth - room, slope)
            } else if s.vertical > 0.0 {
                (-depth - room, -slope)
            } else {
                (-room, 0.0)
            }
        } else if s.vertical > 0.0 || inside_span {
            (-s.vertical, -self.dv)
        } else {
            (-room, 0.0)
        }
    }
}

impl State {
    /// `Catenary::drop_below_platform`: how far the lowest point lies below
    /// the platform, m, where it is inside the span, (T_p − H)/w written as
    /// V²/((T_p + H)·w) (no cancellation); else 0.
    pub(super) fn drop(&self, h: f32, weight: f32) -> f32 {
        let inside = self.vertical <= 0.0 && self.top >= 0.0;
        select(0.0, (self.vertical * self.vertical) / ((self.platform + h) * weight), inside)
    }
}

impl Cable {
    #[inline(always)]
    pub(super) fn x(&self, h: f32) -> f32 {
        min_of(self.half_wd / h, X_MAX)
    }

    /// `Catenary::state` (eqs. S1, S2).
    pub(super) fn state(&self, hw: f32, h: f32) -> State {
        self.parts(hw, h).s
    }

    /// The state with the pulley's tension and the intermediates its
    /// slopes need (the shader's `parts`).
    fn parts(&self, hw: f32, h: f32) -> Parts {
        let x = self.x(h);
        let y = hyperbolic(x);
        let reach = self.span * y.s;
        let length = (self.rise2 + reach * reach).sqrt();
        let a = self.rise * (y.cosh / y.sinh);
        let vertical = hw * (a - length);
        let top = hw * (a + length);
        let h2 = h * h;
        let platform = (h2 + vertical * vertical).sqrt();
        let pulley = (h2 + top * top).sqrt();
        let highest = max_of(platform, pulley);
        let lowest = select(min_of(platform, pulley), h, vertical <= 0.0 && top >= 0.0);
        Parts { s: State { vertical, top, platform, highest, lowest }, pulley, x, y, reach, length }
    }

    /// `Catenary::state_and_slopes`: the state with the pulley's tension,
    /// V′ (as [`Self::slope`]) and dV_top/dH = h/(d·S²) − x²·d·S·S′/L, for
    /// the interval searches' Newton steps. The state's bits are
    /// [`Self::state`]'s.
    pub(super) fn sloped(&self, hw: f32, h: f32) -> Sloped {
        let Parts { s, pulley, x, y, reach, length } = self.parts(hw, h);
        let first = self.rise / (reach * y.s);
        let second = (x * x * reach * y.ds) / length;
        let second = select(second, 0.0, second.abs() < TINY);
        Sloped { s, pulley, dv: first + second, dtop: first - second }
    }

    /// The shader's `least_slope`: a lower bound of V′ on [a, b] from its
    /// ends (`Catenary::least_slope_on` of the reference).
    pub(super) fn least_slope(&self, a: f32, b: f32) -> f32 {
        let xa = self.x(a);
        let ya = hyperbolic(xa);
        let reach_a = self.span * ya.s;
        let first_a = self.rise / (reach_a * ya.s);
        let xb = self.x(b);
        let yb = hyperbolic(xb);
        let reach_b = self.span * yb.s;
        let length_b = (self.rise2 + reach_b * reach_b).sqrt();
        let first_b = self.rise / (reach_b * yb.s);
        let second_b = (xb * xb * reach_b * yb.ds) / length_b;
        let first = select(first_b, first_a, self.rise > 0.0);
        (first + second_b) - SLOPE_ROUNDING * (first.abs() + second_b.abs())
    }

    pub(super) fn vertical_force(&self, hw: f32, h: f32) -> f32 {
        self.state(hw, h).vertical
    }

    /// `Catenary::vertical_slope`, as h/(d·S²) + x²·d·S·S′/L (the same
    /// quantity, with no 1/sinh²x to underflow).
    pub(super) fn slope(&self, h: f32) -> f32 {
        let x = self.x(h);
        let y = hyperbolic(x);
        let reach = self.span * y.s;
        let length = (self.rise2 + reach * reach).sqrt();
        let first = self.rise / (reach * y.s);
        let second = (x * x * reach * y.ds) / length;
        first + select(second, 0.0, second.abs() < TINY)
    }
}

/// The end of {g ≤ 0} in [a, b] where g changes sign once: the smallest
/// such H when `rising` is false (g falls through 0), the largest when it
/// rises; by the Illinois variant of regula falsi, as the f64 reference's
/// `catenary::root`, to [`ROOT_WIDTH`] of H or [`ROOT_STEPS`] steps. An
/// end where g ≤ 0 already is returned as it is. A tension's excess is 0 at
/// one point only, so a point where it is 0 is returned; the ground's is 0
/// over a range (the platform on the ground), and nearly linear in 1/H (a
/// cable's depth is w·d²/(8H) for a level one), so its secant is taken in
/// 1/H.
pub(super) fn root(mut a: f32, mut b: f32, g: impl Fn(f32) -> f32, rising: bool, limit: RootLimit) -> f32 {
    let ground = limit == RootLimit::Ground;
    let (mut ga, mut gb) = (g(a), g(b));
    if rising {
        std::mem::swap(&mut a, &mut b);
        std::mem::swap(&mut ga, &mut gb);
    }
    if ga <= 0.0 {
        return a;
    }
    if gb > 0.0 {
        return b;
    }
    let mut side = 0;
    for _ in 0..ROOT_STEPS {
        if (b - a).abs() <= ROOT_WIDTH * max_of(a.abs(), b.abs()) {
            break;
        }
        let mut m = if ground {
            let (ua, ub) = (1.0 / a, 1.0 / b);
            1.0 / (ub - gb * (ub - ua) / (gb - ga))
        } else {
            b - gb * (b - a) / (gb - ga)
        };
        if !(m > min_of(a, b) && m < max_of(a, b)) {
            m = 0.5 * (a + b);
        }
        let gm = g(m);
        if !ground && gm == 0.0 {
            // On the boundary itself (a cable whose lowest point is inside
            // the span has its lowest tension exactly H, so t_min − H is 0 at
            // H = t_min): the secant would stay there and only bisect.
            return m;
        }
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

/// Which limit a [`root`] finds the end of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum RootLimit {
    /// t_max on the largest tension or t_min on the lowest.
    Tension,
    /// The lowest point no lower than the ground.
    Ground,
}

