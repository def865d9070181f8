//! The twin's pose: each cable's interval (the reference's searches at
//! f32, `physics::roots`), the inflections, the failing cable's code.

use super::cable::*;
use super::*;

/// Why a cable holds nothing (the probe's failing-cable code).
pub(super) const FAIL_ABOVE: u32 = 1;
pub(super) const FAIL_OWN_WEIGHT: u32 = 2;
pub(super) const FAIL_SLACK: u32 = 3;
pub(super) const FAIL_GROUND: u32 = 4;

/// The pose: four cables and the dets of the six (k, l) pairs.
pub(super) struct Pose<'a> {
    pub(super) p: &'a SaggingParams,
    pub(super) c: [Cable; 4],
    pub(super) det: [f32; 6],
    /// Whether `c[i].inflection` has been found.
    pub(super) inflections: bool,
    /// Each cable's least slope on [lo, hi], once a case needs it.
    pub(super) least_slopes: Option<[f32; 4]>,
}

/// The six pairs (i, j) of cables held at bounds at a vertex of P, and the
/// other two (k, l) solved from (S3), in `sagging::PAIRS` order.
pub(super) const PAIRS: [[usize; 4]; 6] = [[0, 1, 2, 3], [0, 2, 1, 3], [0, 3, 1, 2], [1, 2, 0, 3], [1, 3, 0, 2], [2, 3, 0, 1]];

#[derive(Debug, Clone, Copy, Default)]
pub(super) struct HBox {
    pub(super) lo: [f32; 4],
    pub(super) hi: [f32; 4],
}

/// What one search reports for the probe.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct SearchStats {
    pub(super) boxes: u32,
    pub(super) depth: u32,
    pub(super) flags: u32,
    pub(super) digest: u32,
}

impl<'a> Pose<'a> {
    /// `SagPose::new`: each cable's interval, or the code of the first
    /// cable that holds nothing (0: none; the cables after it are not
    /// computed), and the cables' digest.
    pub(super) fn new(p: &'a SaggingParams, x: [f32; 3]) -> (Pose<'a>, u32, u32) {
        let hw = p.half_weight;
        let mut fail = 0u32;
        let mut digest = 0u32;
        let mut c = [Cable::default(); 4];
        for (i, cable) in c.iter_mut().enumerate() {
            let to = [p.pulleys[i][0] - x[0], p.pulleys[i][1] - x[1], p.pulleys[i][2] - x[2]];
            let span = (to[0] * to[0] + to[1] * to[1]).sqrt();
            let rise = to[2];
            cable.span = span;
            cable.rise = rise;
            cable.rise2 = rise * rise;
            let mut code = 0u32;
            if span < VERTICAL_SPAN {
                // Tension t_p at the platform, t_p + w·h at the pulley.
                let t_min = max_of(p.tension_min, 0.0);
                let top = p.tension_max - p.weight * rise;
                cable.vertical = true;
                cable.vlo = t_min;
                cable.vhi = top;
                if rise <= 0.0 {
                    code = FAIL_ABOVE;
                } else if t_min > top {
                    code = FAIL_OWN_WEIGHT;
                }
            } else {
                let inv = 1.0 / span;
                cable.dir = [to[0] * inv, to[1] * inv];
                cable.half_wd = hw * span;
                // The cable may not dip below the ground (nor below the
                // platform where that stands lower).
                let room = max_of(p.origin_z + x[2], 0.0);
                match Self::interval(cable, p, room) {
                    Ok((lo, hi)) => {
                        // The inflection is found when a branch and bound
                        // needs it ([`Self::find_inflections`]).
                        cable.lo = lo;
                        cable.hi = hi;
                        cable.elo = cable.vertical_force(hw, lo);
                        cable.ehi = cable.vertical_force(hw, hi);
                        cable.slo = cable.slope(lo);
                        cable.shi = cable.slope(hi);
                    }
                    Err(why) => code = why,
                }
            }
            for v in [cable.lo, cable.hi, cable.vlo, cable.vhi] {
                digest = mix(digest, v.to_bits());
            }
            if code != 0 {
                // The pose holds nothing: the other cables are not needed.
                fail = code | ((i as u32) << 4);
                break;
            }
        }
        digest = mix(digest, fail);
        let det = PAIRS.map(|[_, _, k, l]| c[k].dir[0] * c[l].dir[1] - c[k].dir[1] * c[l].dir[0]);
        (Pose { p, c, det, inflections: false, least_slopes: None }, fail, digest)
    }

    /// Each catenary cable's inflection, once per pose, before its first
    /// branch and bound (into the cases' digest).
    pub(super) fn find_inflections(&mut self, stats: &mut SearchStats) {
        if self.inflections {
            return;
        }
        self.inflections = true;
        for c in self.c.iter_mut().filter(|c| !c.vertical) {
            c.inflection = Self::inflection(c, c.lo, c.hi);
            stats.digest = mix(stats.digest, c.inflection.to_bits());
        }
    }

    /// `Catenary::admissible` in f32, by the same searches
    /// (`physics::roots` at f32): the upper end by Newton's method from
    /// above, from the straight cable's estimate; the t_min root below it;
    /// the ground floor above that where the cable still dips too low
    /// there (steps in 1/H, from the parabola's estimate); the slack root
    /// of t_max where the largest tension exceeds it at that point. [lo, hi]
    /// with the lowest point at most `room` below the platform, or the
    /// failure code; where the upper end is not found that way, by search
    /// ([`Self::interval_by_search`]).
    pub(super) fn interval(c: &Cable, p: &SaggingParams, room: f32) -> Result<(f32, f32), u32> {
        use crate::physics::roots::{NewtonBracketed, NewtonFromAbove};
        let (hw, weight) = (p.half_weight, p.weight);
        let (t_min, t_max) = (p.tension_min, p.tension_max);
        let floor = c.half_wd / X_MAX;
        let chord = (c.span * c.span + c.rise2).sqrt();
        // The straight cable's H at t_max, less half the weight of its rise.
        let start = min_of(max_of((t_max - hw * c.rise.abs()) * c.span / chord, 2.0 * floor), t_max);
        let upper = NewtonFromAbove::new(floor, t_max, start).run(|h| {
            let e = c.sloped(hw, h);
            (e.s.highest - t_max, e.highest_slope(h))
        });
        let Some(hi) = upper else { return Self::interval_by_search(c, p, room) };
        let at_hi = c.state(hw, hi);
        if t_min - at_hi.lowest > 0.0 {
            return Err(FAIL_SLACK);
        }
        if at_hi.drop(hi, weight) - room > 0.0 {
            return Err(FAIL_GROUND);
        }
        let t_lo = if t_min <= 0.0 {
            floor
        } else {
            let start = min_of(max_of(t_min * c.span / chord, floor), hi);
            NewtonBracketed::new(hi, floor, start, false).run(|h| {
                let e = c.sloped(hw, h);
                (t_min - e.s.lowest, -e.lowest_slope(h))
            })
        };
        let mut lo = t_lo;
        if c.state(hw, t_lo).drop(t_lo, weight) - room > 0.0 {
            // The parabola's estimate of the floor: H = w·d²/(2·(√(room + h) + √room)²).
            let root_sum = max_of(room + c.rise, 0.0).sqrt() + room.sqrt();
            let estimate = (weight * c.span * c.span) / (2.0 * (root_sum * root_sum));
            let start = select(t_lo, min_of(max_of(estimate, t_lo), hi), estimate.is_finite());
            lo = NewtonBracketed::new(hi, t_lo, start, room > 0.0).run(|h| c.sloped(hw, h).depth(h, weight, room));
        }
        if c.state(hw, lo).highest > t_max {
            // The slack root of the largest tension lies between the two.
            lo = root(lo, hi, |h| c.state(hw, h).highest - t_max, false, RootLimit::Tension);
        }
        Ok((lo, hi))
    }

    /// `Catenary::horizontal_interval_by_search` in f32, then
    /// `Catenary::clearance_floor`: [lo, hi] with the lowest point at most
    /// `room` below the platform, or the failure code.
    pub(super) fn interval_by_search(c: &Cable, p: &SaggingParams, room: f32) -> Result<(f32, f32), u32> {
        let hw = p.half_weight;
        let t_max = p.tension_max;
        let floor = c.half_wd / X_MAX;
        let highest = |h: f32| c.state(hw, h).highest;
        // Golden-section search for the least largest tension, in ln H,
        // until one H is within t_max.
        let mut a = ln(floor);
        let mut b = ln(max_of(t_max, 2.0 * floor));
        let mut lc = b - GOLDEN * (b - a);
        let mut ld = a + GOLDEN * (b - a);
        let mut fc = highest(exp(lc));
        let mut fd = highest(exp(ld));
        for _ in 0..GOLDEN_STEPS {
            // Any H within t_max separates the two roots.
            if min_of(fc, fd) <= t_max {
                break;
            }
            let left = fc < fd;
            if left {
                b = ld;
                ld = lc;
                fd = fc;
            } else {
                a = lc;
                lc = ld;
                fc = fd;
            }
            let q = select(a + GOLDEN * (b - a), b - GOLDEN * (b - a), left);
            let fq = highest(exp(q));
            if left {
                lc = q;
                fc = fq;
            } else {
                ld = q;
                fd = fq;
            }
        }
        let best_left = fc < fd;
        let h_best = exp(select(ld, lc, best_left));
        let t_best = select(fd, fc, best_left);
        if t_best > t_max {
            return Err(FAIL_OWN_WEIGHT);
        }
        // The upper end first, then the t_min root below it, and the slack
        // root of the largest tension only where t_min's lies beyond it (the
        // reference's order: the slack side is steep and seldom binds).
        let over = |h: f32| highest(h) - t_max;
        let hi_t = root(h_best, t_max, over, true, RootLimit::Tension);
        let t_min = p.tension_min;
        let lowest = |h: f32| c.state(hw, h).lowest;
        if lowest(hi_t) < t_min {
            return Err(FAIL_SLACK);
        }
        let mut lo = root(floor, hi_t, |h| t_min - lowest(h), false, RootLimit::Tension);
        if highest(lo) > t_max {
            lo = root(lo, h_best, over, false, RootLimit::Tension);
        }
        // The lowest point's drop below the platform decreases with H.
        let below = |h: f32| c.state(hw, h).drop(h, p.weight) - room;
        if below(hi_t) > 0.0 {
            return Err(FAIL_GROUND);
        }
        Ok((root(lo, hi_t, below, false, RootLimit::Ground), hi_t))
    }

    /// `Catenary::inflection` in f32: the minimum of V′ on [lo, hi].
    pub(super) fn inflection(c: &Cable, lo: f32, hi: f32) -> f32 {
        if hi <= lo {
            return lo;
        }
        // Brent's method for the minimum of V′, as `Catenary::inflection`.
        let m = crate::physics::minimum::brent_minimum(|h| c.slope(h), lo, hi, BRENT_TOL, TINY, INFLECTION_STEPS as usize);
        if m - lo <= NARROW * hi {
            lo
        } else if hi - m <= NARROW * hi {
            hi
        } else {
            m
        }
    }
}
