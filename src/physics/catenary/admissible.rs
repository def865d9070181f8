//! The horizontal tensions a cable can have at one pose: the interval its
//! limits (t_min, t_max) and the ground leave, found by root searches on
//! the catenary ([`AdmissibleSearch`]), one cable at a time or the four
//! cables of a pose side by side ([`admissible_four`]).

use super::{Admissible, CableState, Catenary, X_MAX, hyp};
use crate::physics::roots::{NewtonBracketed, NewtonFromAbove, root};

/// A cable's state at H with dV/dH and dV_top/dH
/// ([`Catenary::state_and_slopes`]).
type Evaluated = (CableState, f64, f64);

/// The search for one cable's [`Admissible`] interval, resumable: it asks
/// for the catenary at one H at a time ([`Self::point`]) and takes it
/// ([`Self::feed`]), so that the four cables of a pose can be evaluated
/// together. The upper end first (where the largest tension rises through
/// t_max, by Newton's method from above), then the lower bounds: the t_min
/// root (a few steps from the straight cable's estimate), then the ground
/// floor above it where the cable still dips too low there, then the slack
/// root of t_max where the largest tension exceeds it at that point.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AdmissibleSearch {
    cable: Catenary,
    t_min: f64,
    t_max: f64,
    room: f64,
    /// Below H_floor = w·d/1400 the cable would be longer than e^700 spans.
    floor: f64,
    /// The state and dV/dH at the last point any of the searches evaluated
    /// inside (g ≤ 0): where each root lies, so its state is not computed
    /// again.
    kept: Option<(CableState, f64)>,
    /// The upper end with its state and dV/dH, once found.
    upper: Option<(f64, CableState, f64)>,
    stage: Stage,
}

#[derive(Debug, Clone, Copy)]
enum Stage {
    Upper(NewtonFromAbove),
    TensionMin(NewtonBracketed),
    Ground(NewtonBracketed),
    Done(Admissible),
}

impl AdmissibleSearch {
    pub(crate) fn new(cable: Catenary, t_min: f64, t_max: f64, room: f64) -> Self {
        let floor = cable.weight * cable.span / (2.0 * X_MAX);
        let stage = Stage::Upper(cable.upper_end_search(t_max));
        AdmissibleSearch { cable, t_min, t_max, room, floor, kept: None, upper: None, stage }
    }

    /// The H at which the catenary is wanted next; `None` once decided.
    pub(crate) fn point(&self) -> Option<f64> {
        match &self.stage {
            Stage::Upper(s) => Some(s.point()),
            Stage::TensionMin(s) | Stage::Ground(s) => Some(s.point()),
            Stage::Done(_) => None,
        }
    }

    /// The answer, once [`Self::point`] is `None`.
    pub(crate) fn answer(&self) -> Option<Admissible> {
        match self.stage {
            Stage::Done(a) => Some(a),
            _ => None,
        }
    }

    /// The catenary at [`Self::point`] `h`.
    pub(crate) fn feed(&mut self, h: f64, (s, dv, dtop): Evaluated) {
        let c = self.cable;
        match self.stage {
            Stage::Upper(mut search) => {
                let (t, slope) = c.highest_of(h, &s, dv, dtop);
                self.keep(s, dv, t - self.t_max);
                match search.feed(t - self.t_max, slope) {
                    None => self.stage = Stage::Upper(search),
                    Some(None) => self.stage = Stage::Done(c.admissible_by_search(self.t_min, self.t_max, self.room)),
                    Some(Some(hi)) => self.after_upper_end(hi),
                }
            }
            Stage::TensionMin(mut search) => {
                let g = self.t_min - s.tension_lowest;
                self.keep(s, dv, g);
                match search.feed(g, -c.lowest_slope_of(h, &s, dv, dtop)) {
                    None => self.stage = Stage::TensionMin(search),
                    Some(t_lo) => self.after_tension_min(t_lo),
                }
            }
            Stage::Ground(mut search) => {
                let (g, slope) = c.depth_of(self.room, h, &s, dv);
                self.keep(s, dv, g);
                match search.feed(g, slope) {
                    None => self.stage = Stage::Ground(search),
                    Some(lo) => {
                        let (at_lo, slope_lo) = self.state_at(lo);
                        self.finish(at_lo, slope_lo);
                    }
                }
            }
            Stage::Done(_) => {}
        }
    }

    fn keep(&mut self, state: CableState, slope: f64, g: f64) {
        if g <= 0.0 {
            self.kept = Some((state, slope));
        }
    }

    /// The state and dV/dH at `h`: the kept ones when they are at `h` (the
    /// same bits as computing them), else computed.
    fn state_at(&self, h: f64) -> (CableState, f64) {
        match self.kept {
            Some((s, slope)) if s.horizontal.to_bits() == h.to_bits() => (s, slope),
            _ => {
                let (s, slope, _) = self.cable.state_and_slopes(h);
                (s, slope)
            }
        }
    }

    fn after_upper_end(&mut self, hi: f64) {
        let c = self.cable;
        let (at_hi, slope_hi) = self.state_at(hi);
        self.upper = Some((hi, at_hi, slope_hi));
        if self.t_min - at_hi.tension_lowest > 0.0 {
            // The lowest tension increases with H: below t_min at the top of
            // the interval, it is everywhere.
            self.stage = Stage::Done(Admissible::Slack);
        } else if c.drop_of(&at_hi) - self.room > 0.0 {
            self.stage = Stage::Done(Admissible::Ground);
        } else if self.t_min <= 0.0 {
            self.after_tension_min(self.floor);
        } else {
            let chord = hyp(c.span, c.rise);
            let start = (self.t_min * c.span / chord).clamp(self.floor, hi);
            self.stage = Stage::TensionMin(NewtonBracketed::new(hi, self.floor, start, false));
        }
    }

    fn after_tension_min(&mut self, t_lo: f64) {
        let (at_lo, slope_lo) = self.state_at(t_lo);
        if self.cable.drop_of(&at_lo) - self.room > 0.0 {
            let (hi, _, _) = self.upper.expect("the upper end comes first");
            self.stage = Stage::Ground(self.cable.ground_search(self.room, t_lo, hi));
        } else {
            self.finish(at_lo, slope_lo);
        }
    }

    fn finish(&mut self, at_lo: CableState, slope_lo: f64) {
        let c = self.cable;
        let (hi, at_hi, slope_hi) = self.upper.expect("the upper end comes first");
        let v_hi = at_hi.vertical;
        self.stage = Stage::Done(if at_lo.tension_highest() <= self.t_max {
            // Within t_max at the lower end and at hi, so in between (the
            // largest tension is U-shaped).
            Admissible::Interval { lo: at_lo.horizontal, hi, v_lo: at_lo.vertical, v_hi, slope_lo, slope_hi }
        } else {
            // The slack root of the largest tension lies between the two.
            let over = |h: f64| c.state(h).tension_highest() - self.t_max;
            let (lo, slope_lo, _) = c.state_and_slopes(root(at_lo.horizontal, hi, over, false));
            Admissible::Interval { lo: lo.horizontal, hi, v_lo: lo.vertical, v_hi, slope_lo, slope_hi }
        });
    }
}

/// [`Catenary::admissible`] of four cables at one pose (`None` where
/// `wanted` is false), their searches run side by side: each step
/// evaluates the four catenaries together, which keeps the processor busy
/// where one cable's Newton steps would wait on each other. The same bits
/// as four calls of [`Catenary::admissible`]. With `stop_at_a_limit`, the
/// searches of the cables after the first one found at a limit (no
/// interval) are abandoned (`None`).
pub fn admissible_four(cables: &[Catenary; 4], t_min: [f64; 4], t_max: [f64; 4], room: f64, wanted: [bool; 4], stop_at_a_limit: bool) -> [Option<Admissible>; 4] {
    let mut searches: [Option<AdmissibleSearch>; 4] = std::array::from_fn(|i| wanted[i].then(|| AdmissibleSearch::new(cables[i], t_min[i], t_max[i], room)));
    loop {
        let points: [Option<f64>; 4] = std::array::from_fn(|i| searches[i].as_ref().and_then(AdmissibleSearch::point));
        if points.iter().all(Option::is_none) {
            break;
        }
        let at = evaluate_four(cables, points);
        for i in 0..4 {
            if let (Some(search), Some(h)) = (&mut searches[i], points[i]) {
                search.feed(h, at[i]);
            }
        }
        if stop_at_a_limit
            && let Some(first) = searches.iter().position(|s| s.as_ref().and_then(AdmissibleSearch::answer).is_some_and(|a| !matches!(a, Admissible::Interval { .. })))
        {
            for s in &mut searches[first + 1..] {
                *s = None;
            }
        }
    }
    searches.map(|s| s.and_then(|s| s.answer()))
}

/// The four catenaries at their points (a cable with none: at x = 1/4,
/// in the series' range, its state unused).
#[inline]
fn evaluate_four(cables: &[Catenary; 4], h: [Option<f64>; 4]) -> [Evaluated; 4] {
    super::lanes::evaluate_four(cables, std::array::from_fn(|i| h[i].unwrap_or(2.0 * cables[i].weight * cables[i].span)))
}

impl Catenary {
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
    /// lowest point at most `room` below the platform
    /// ([`AdmissibleSearch`]).
    pub fn admissible(&self, t_min: f64, t_max: f64, room: f64) -> Admissible {
        let mut search = AdmissibleSearch::new(*self, t_min, t_max, room);
        while let Some(h) = search.point() {
            search.feed(h, self.state_and_slopes(h));
        }
        search.answer().expect("a search ends with its answer")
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

    /// The search for the upper end of the interval: where the largest
    /// tension rises through t_max, by Newton's method from the straight
    /// cable's estimate (see [`Self::horizontal_interval_by_newton`]).
    fn upper_end_search(&self, t_max: f64) -> NewtonFromAbove {
        let floor = self.weight * self.span / (2.0 * X_MAX);
        let chord = hyp(self.span, self.rise);
        // The straight cable's H at t_max, less half the weight of its rise.
        let start = ((t_max - 0.5 * self.weight * self.rise.abs()) * self.span / chord).clamp(2.0 * floor, t_max);
        NewtonFromAbove::new(floor, t_max, start)
    }

    /// [`Self::upper_end_search`] run.
    fn upper_end_by_newton(&self, t_max: f64) -> Option<f64> {
        self.upper_end_search(t_max).run(|h: f64| {
            let (s, dv, dtop) = self.state_and_slopes(h);
            let (t, slope) = self.highest_of(h, &s, dv, dtop);
            (t - t_max, slope)
        })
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
    pub(super) fn horizontal_interval_by_newton(&self, t_min: f64, t_max: f64) -> Option<Option<(f64, f64)>> {
        let floor = self.weight * self.span / (2.0 * X_MAX);
        let chord = hyp(self.span, self.rise);
        let hi = self.upper_end_by_newton(t_max)?;
        let state = self.state(hi);
        if t_min - state.tension_lowest > 0.0 {
            return Some(None);
        }
        if t_min <= 0.0 {
            // Only the largest tension bounds H below: the slack root.
            return None;
        }
        let under = |h: f64| {
            let (s, dv, dtop) = self.state_and_slopes(h);
            (t_min - s.tension_lowest, -self.lowest_slope_of(h, &s, dv, dtop))
        };
        let (g_floor, _) = under(floor);
        let t_lo = if g_floor <= 0.0 { floor } else { NewtonBracketed::new(hi, floor, (t_min * self.span / chord).clamp(floor, hi), false).run(under) };
        let at_lo = self.state(t_lo);
        if at_lo.tension_highest() <= t_max {
            return Some(Some((at_lo.horizontal, state.horizontal)));
        }
        let over_at = |h: f64| self.state(h).tension_highest() - t_max;
        Some(Some((self.state(root(t_lo, hi, over_at, false)).horizontal, state.horizontal)))
    }

    /// [`Self::horizontal_interval`] by search: a golden-section search for
    /// the least largest tension, then the roots on either side of it.
    pub(super) fn horizontal_interval_by_search(&self, t_min: f64, t_max: f64) -> Result<Option<(f64, f64)>, f64> {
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

    /// The depth of the cable's lowest point below the platform, less
    /// `room`, and its slope in H, from the state at `h` and dV/dH: the
    /// function whose root is the ground floor. Where the lowest point is
    /// inside the span, (T_p − H)/w − room, with slope ((H + V·V′)/T_p − 1)/w;
    /// at room = 0 on −V instead (the lowest point leaves the span as V
    /// reaches 0, where the depth has a double root).
    #[inline]
    fn depth_of(&self, room: f64, h: f64, s: &CableState, dv: f64) -> (f64, f64) {
        let inside_span = s.vertical <= 0.0 && s.vertical + self.weight * s.length >= 0.0;
        // Where the lowest point is the platform (V > 0), the depth goes
        // on smoothly as −(T_p − H)/w: the height of the catenary's vertex
        // above the platform, negative, as the depth's 0 is.
        let depth = |sign: f64| (sign * (s.tension_platform - h) / self.weight - room, sign * ((h + s.vertical * dv) / s.tension_platform - 1.0) / self.weight);
        match (inside_span, room > 0.0) {
            (true, true) => depth(1.0),
            (false, true) if s.vertical > 0.0 => depth(-1.0),
            (_, false) if s.vertical > 0.0 || inside_span => (-s.vertical, -dv),
            _ => (-room, 0.0),
        }
    }

    /// The search for the floor of [`Self::clearance_floor`] where the
    /// cable dips too low at `lo` and not at `hi`: Newton's method on
    /// [`Self::depth_of`] (in 1/H where room > 0) from the parabola's
    /// estimate: a cable of weight w and horizontal tension H hangs
    /// w·x²/(2H) below its lowest point, which gives
    /// H = w·d² / (2·(√(room + h) + √room)²) for a depth `room`.
    fn ground_search(&self, room: f64, lo: f64, hi: f64) -> NewtonBracketed {
        let estimate = self.weight * self.span * self.span / (2.0 * ((room + self.rise).max(0.0).sqrt() + room.sqrt()).powi(2));
        NewtonBracketed::new(hi, lo, if estimate.is_finite() { estimate.clamp(lo, hi) } else { lo }, room > 0.0)
    }

    /// [`Self::ground_search`] run.
    pub(super) fn floor_by_newton(&self, room: f64, lo: f64, hi: f64) -> f64 {
        self.ground_search(room, lo, hi).run(|h: f64| {
            let (s, dv, _) = self.state_and_slopes(h);
            self.depth_of(room, h, &s, dv)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::uniform_from;
    use super::*;

    fn random_cable(uniform: &mut impl FnMut() -> f64) -> Catenary {
        Catenary { span: 10f64.powf(-1.0 + 2.5 * uniform()), rise: -20.0 + 80.0 * uniform(), weight: 10f64.powf(-3.0 + 3.0 * uniform()) }
    }

    /// The four catenaries evaluated together (on AVX lanes where the
    /// processor has them) have the bits of one at a time, taut and slack
    /// cables mixed in one step (x from 10⁻⁴ to 700, series and
    /// exponential).
    #[test]
    fn four_catenaries_at_once_are_four_at_a_time() {
        let mut uniform = uniform_from(0x9e3779b97f4a7c15u64);
        for _ in 0..20_000 {
            let cables: [Catenary; 4] = std::array::from_fn(|_| random_cable(&mut uniform));
            let h: [f64; 4] = std::array::from_fn(|i| cables[i].weight * cables[i].span / (2.0 * 10f64.powf(-4.0 + 6.9 * uniform())));
            let together = super::super::lanes::evaluate_four(&cables, h);
            for i in 0..4 {
                let alone = cables[i].state_and_slopes(h[i]);
                let bits = |(s, a, b): (CableState, f64, f64)| [s.horizontal, s.vertical, s.tension_platform, s.tension_pulley, s.tension_lowest, s.length, a, b].map(f64::to_bits);
                assert_eq!(bits(together[i]), bits(alone), "{:?} at H = {}", cables[i], h[i]);
            }
        }
    }

    /// [`admissible_four`] answers what four calls of
    /// [`Catenary::admissible`] do, bit for bit, for random cables, limits
    /// and platform heights (every kind of answer among them); with
    /// `stop_at_a_limit`, up to the first cable at a limit.
    #[test]
    fn four_searches_at_once_are_four_at_a_time() {
        let mut uniform = uniform_from(0x243f6a8885a308d3u64);
        let mut kinds = [0usize; 4];
        for _ in 0..5_000 {
            let cables: [Catenary; 4] = std::array::from_fn(|_| random_cable(&mut uniform));
            let t_max: [f64; 4] = std::array::from_fn(|_| 10f64.powf(1.0 + 3.0 * uniform()));
            let t_min: [f64; 4] = std::array::from_fn(|i| if uniform() < 0.1 { 0.0 } else { t_max[i] * 0.9 * uniform() });
            let room = if uniform() < 0.2 { 0.0 } else { 20.0 * uniform().powi(3) };
            let wanted: [bool; 4] = std::array::from_fn(|_| uniform() < 0.9);
            let alone: [Option<Admissible>; 4] = std::array::from_fn(|i| wanted[i].then(|| cables[i].admissible(t_min[i], t_max[i], room)));
            for a in alone.iter().flatten() {
                kinds[match a {
                    Admissible::Interval { .. } => 0,
                    Admissible::OwnWeight { .. } => 1,
                    Admissible::Slack => 2,
                    Admissible::Ground => 3,
                }] += 1;
            }
            let bits = |a: &Option<Admissible>| format!("{:?}", a.map(|a| match a {
                Admissible::Interval { lo, hi, v_lo, v_hi, slope_lo, slope_hi } => [lo, hi, v_lo, v_hi, slope_lo, slope_hi].map(f64::to_bits).to_vec(),
                Admissible::OwnWeight { least_tension } => vec![least_tension.to_bits()],
                Admissible::Slack => vec![1],
                Admissible::Ground => vec![2],
            }));
            let together = admissible_four(&cables, t_min, t_max, room, wanted, false);
            assert_eq!(together.iter().map(bits).collect::<Vec<_>>(), alone.iter().map(bits).collect::<Vec<_>>());
            let first = alone.iter().position(|a| a.is_some_and(|a| !matches!(a, Admissible::Interval { .. })));
            let stopped = admissible_four(&cables, t_min, t_max, room, wanted, true);
            for i in 0..4 {
                if first.is_none_or(|f| i <= f) {
                    assert_eq!(bits(&stopped[i]), bits(&alone[i]), "cable {i}, first at a limit {first:?}");
                }
            }
        }
        assert!(kinds.iter().all(|k| *k > 20), "every kind of answer is tried: {kinds:?}");
    }
}
