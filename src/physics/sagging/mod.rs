//! Feasibility of a pose with four heavy cables (docs/model.md, "Sagging
//! cables"), in f64: the CPU reference the GPU kernel is checked against.
//!
//! Cable i pulls the platform with H_i·ĥ_i + V_i(H_i)·e_z ([`Catenary`]). A
//! required force f is held iff some H in the box Π [lo_i, hi_i] (each
//! cable's horizontal tensions within its limits) satisfies
//!
//! Σ H_i·ĥ_i = f_xy   (two linear equations: a polygon P of H)       (S3)
//! Σ V_i(H_i) = f_z   (one smooth equation)                           (S4)
//!
//! P is convex and g = Σ V_i is continuous, so (S4) has a solution on P iff
//! min_P g ≤ f_z ≤ max_P g. Each V_i is concave below its inflection and
//! convex above, so on a box where every cable lies on one side, g is
//! bounded above and below by linear functions (tangents on concave sides,
//! chords on convex ones) whose extremes over the box ∩ (S3) are linear
//! programs, solved exactly at their vertices. Branch and bound on those
//! bounds decides each side: exact except where f_z is within
//! [`tolerance`] of min_P g or max_P g.

use glam::{DVec2, DVec3};

use super::catenary::{Admissible, CableState, Catenary, hyp};
use super::minimum::SignBit;

mod distribution;
mod evaluator;
mod search;
mod vertices;

pub use evaluator::SagEvaluator;

/// Decisions are exact outside this band around the extremes of Σ V_i,
/// relative to the largest t_max (98 µN for Table 1).
pub const TOLERANCE_REL: f64 = 1e-7;

/// Below this horizontal span a cable is taken as vertical, m.
pub const VERTICAL_SPAN: f64 = 1e-9;

/// Boxes the branch and bound may visit for one decision.
const MAX_BOXES: usize = 20_000;

/// Why a cable can hold no tension at this pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CableLimit {
    /// Its largest tension exceeds t_max whatever the horizontal tension:
    /// it cannot hold its own weight here; the least it can have, N.
    OwnWeight { least_tension: f64 },
    /// It cannot keep its lowest tension at t_min within t_max.
    Slack,
    /// Within its limits it hangs below the ground (z = 0) at every
    /// tension: it would lie on the pitch.
    Ground,
    /// The platform is right below a pulley's level or above it with the
    /// cable vertical: it cannot pull the platform up.
    AbovePulley,
}

/// One cable at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagCable {
    /// ĥ: horizontal unit vector toward the pulley (zero for a vertical
    /// cable).
    pub dir: DVec2,
    pub catenary: Catenary,
    /// Horizontal tensions within the limits, N.
    pub lo: f64,
    pub hi: f64,
    /// V(H)'s inflection in [lo, hi] (NaN until a branch and bound needs it).
    pub inflection: f64,
    /// V′ at the inflection: the least slope of V on [lo, hi].
    pub inflection_slope: f64,
    /// V at `lo` and at `hi` (a vertical cable: the ends of its range), N:
    /// V increases with H, so these bound it.
    pub v_lo: f64,
    pub v_hi: f64,
    /// V′ at `lo` and at `hi` (0 for a vertical cable): with V concave then
    /// convex, the tangents there and the chord bound V on [lo, hi]
    /// ([`SagCable::value_bounds`]).
    pub slope_lo: f64,
    pub slope_hi: f64,
    /// A vertical cable (the platform right below its pulley) pulls
    /// straight up with any V in this range, N.
    pub vertical: Option<(f64, f64)>,
}

impl SagCable {
    /// A cable not looked at (after another at a limit).
    const UNSET: SagCable = SagCable {
        dir: DVec2::ZERO,
        catenary: Catenary { span: 0.0, rise: 0.0, weight: 0.0 },
        lo: 0.0,
        hi: 0.0,
        inflection: 0.0,
        inflection_slope: 0.0,
        v_lo: 0.0,
        v_hi: 0.0,
        slope_lo: 0.0,
        slope_hi: 0.0,
        vertical: None,
    };

    /// Upper (`sign` = 1) or lower (`sign` = −1) linear bound s·H + c of
    /// sign·V on [a, b].
    ///
    /// On one side of the inflection: a tangent where sign·V is concave,
    /// the chord where it is convex. Across it: V′ is least at the
    /// inflection (s₀ = V′(I)), so V(b) − s₀·(b − H) ≥ V(H) ≥ V(a) + s₀·(H − a);
    /// nearly exact for a taut cable, whose V′ hardly changes.
    fn bound(&self, a: f64, b: f64, sign: f64) -> (f64, f64) {
        let c = &self.catenary;
        if b - a <= 1e-15 * b {
            return (0.0, sign * c.vertical(b));
        }
        if a < self.inflection && self.inflection < b {
            let s = self.inflection_slope;
            return if sign > 0.0 { (s, c.vertical(b) - s * b) } else { (-s, -(c.vertical(a) - s * a)) };
        }
        let concave = b <= self.inflection;
        // sign·V is concave where V is concave and sign = 1, or V convex and
        // sign = −1: bounded above by a tangent; otherwise by the chord.
        if concave == (sign > 0.0) {
            let m = 0.5 * (a + b);
            let s = sign * c.vertical_slope(m);
            (s, sign * c.vertical(m) - s * m)
        } else {
            let (va, vb) = (c.vertical(a), c.vertical(b));
            let s = sign * (vb - va) / (b - a);
            (s, sign * va - s * a)
        }
    }

    /// Bounds [lower, upper] of V(h) for h in [lo, hi], from the ends alone:
    /// V is concave below its inflection and convex above, so
    /// min(T_hi, C) ≤ V ≤ max(T_lo, C), with T_lo and T_hi its tangents at
    /// lo and hi and C its chord (a concave part lies above its chords and
    /// below its tangents, a convex part the reverse, and the inflection's
    /// value lies between the tangent from the other side and the curve).
    /// Exact at the ends; nearly so for a taut cable, whose V is nearly
    /// linear.
    #[inline]
    pub(super) fn value_bounds(&self, h: f64) -> (f64, f64) {
        end_bounds(h, [self.lo, self.hi], [self.v_lo, self.v_hi], [self.slope_lo, self.slope_hi])
    }

    /// sign·V at H (a vertical cable: its extreme in that direction).
    fn signed_value(&self, h: f64, sign: f64) -> f64 {
        match self.vertical {
            Some((lo, hi)) => {
                if sign > 0.0 {
                    hi
                } else {
                    -lo
                }
            }
            None => sign * self.catenary.vertical(h),
        }
    }
}

/// [`SagCable::value_bounds`] on any scalar: bounds (lower, upper) of V(h)
/// for h in `ends` = [lo, hi], from V and V′ there (`values`, `slopes`):
/// min(T_hi, C) ≤ V ≤ max(T_lo, C). The GPU kernel's twin calls it in f32.
#[inline]
pub fn end_bounds<T: SignBit>(h: T, ends: [T; 2], values: [T; 2], slopes: [T; 2]) -> (T, T) {
    let ([lo, hi], [v_lo, v_hi], [s_lo, s_hi]) = (ends, values, slopes);
    if h == lo {
        return (v_lo, v_lo);
    }
    if h == hi {
        return (v_hi, v_hi);
    }
    let chord = v_lo + (v_hi - v_lo) * ((h - lo) / (hi - lo));
    let from_lo = v_lo + s_lo * (h - lo);
    let from_hi = v_hi - s_hi * (hi - h);
    (from_hi.min_of(chord), from_lo.max_of(chord))
}

/// The four cables at one pose, ready to decide any required force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagPose {
    pub cables: [SagCable; 4],
    /// The first cable that can hold nothing here, and why.
    pub limit: Option<(usize, CableLimit)>,
    /// Every cable's reason, where it can hold nothing here.
    pub failed: [Option<CableLimit>; 4],
    /// Absolute tolerance of the decisions, N.
    pub tolerance: f64,
}

/// The extremes of Σ V over P's vertices: (value, vertex) for the largest
/// and the smallest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VertexExtremes {
    pub max: (f64, [f64; 4]),
    pub min: (f64, [f64; 4]),
}

/// The vertices of P in a box: at most 6 pairs × 4 corners.
#[derive(Debug, Clone, Copy)]
struct Vertices {
    h: [[f64; 4]; 24],
    n: usize,
}

impl Vertices {
    fn iter(&self) -> impl Iterator<Item = [f64; 4]> + '_ {
        self.h[..self.n].iter().copied()
    }
}

/// P's vertices for one horizontal force and what has been learnt of Σ V
/// on them ([`SagPose::face`]).
#[derive(Debug, Clone, Copy)]
pub struct Face {
    fxy: DVec2,
    vertices: Vertices,
    /// The vertices guessed to have the largest and the smallest Σ V.
    up: usize,
    down: usize,
    /// A lower bound of Σ V at `up` and an upper bound at `down`, from each
    /// cable's ends alone ([`SagCable::value_bounds`]), no evaluation.
    bounds: (f64, f64),
    /// Σ V at `up` and `down`, once needed.
    guess: Option<(f64, f64)>,
    /// Σ V's extremes over every vertex, once needed.
    extremes: Option<Option<VertexExtremes>>,
}

/// P's vertex candidates of the full box as linear functions of f_xy:
/// with cables i, j at bounds, (S3) gives H_k = H_k⁰ + q_k·f_xy and
/// H_l = H_l⁰ + q_l·f_xy, so each load case's vertices cost two dot
/// products apiece ([`SagPose::vertex_basis`]).
#[derive(Debug, Clone, Copy)]
pub struct VertexBasis {
    /// Per pair of [`PAIRS`]: q_k and q_l, or `None` where cables k and l
    /// are parallel.
    q: [Option<(DVec2, DVec2)>; 6],
    /// Per pair and corner: H_k⁰, H_l⁰.
    base: [[f64; 2]; 24],
}

/// A box of horizontal tensions.
type HBox = ([f64; 4], [f64; 4]);

/// The six pairs (i, j) of cables held at bounds at a vertex of P, and the
/// other two (k, l) solved from (S3).
const PAIRS: [((usize, usize), (usize, usize)); 6] =
    [((0, 1), (2, 3)), ((0, 2), (1, 3)), ((0, 3), (1, 2)), ((1, 2), (0, 3)), ((1, 3), (0, 2)), ((2, 3), (0, 1))];

impl SagPose {
    /// The cables of weight `weight` N/m from the platform at `x` to
    /// `pulleys`, with each cable's limits.
    pub fn new(pulleys: &[DVec3; 4], x: DVec3, weight: f64, t_min: [f64; 4], t_max: [f64; 4]) -> SagPose {
        Self::build(pulleys, x, weight, t_min, t_max, false)
    }

    /// [`Self::new`] up to the first cable at a limit: its `limit` is
    /// [`Self::new`]'s, the cables after it are left unset (for a decision
    /// that fails every case there).
    pub(super) fn new_until_a_limit(pulleys: &[DVec3; 4], x: DVec3, weight: f64, t_min: [f64; 4], t_max: [f64; 4]) -> SagPose {
        Self::build(pulleys, x, weight, t_min, t_max, true)
    }

    fn build(pulleys: &[DVec3; 4], x: DVec3, weight: f64, t_min: [f64; 4], t_max: [f64; 4], until_a_limit: bool) -> SagPose {
        let scale = t_max.iter().fold(0f64, |a, b| a.max(*b));
        // Each cable's horizontal vector to its pulley, its span and rise.
        let to = pulleys.map(|p| p - x);
        let span = to.map(|t| t.truncate().length());
        let mut cables: [SagCable; 4] = std::array::from_fn(|i| SagCable { catenary: Catenary { span: span[i].max(VERTICAL_SPAN), rise: to[i].z, weight }, ..SagCable::UNSET });
        // Each cable's outcome without a search where it has one (the
        // platform below the ground, a vertical cable); the others' searches
        // run side by side.
        let mut outcome: [Option<Result<(), CableLimit>>; 4] = [None; 4];
        for (i, cable) in cables.iter_mut().enumerate() {
            let rise = to[i].z;
            if x.z < 0.0 {
                // The platform end itself is below the ground.
                outcome[i] = Some(Err(CableLimit::Ground));
            } else if span[i] < VERTICAL_SPAN {
                // Tension t_p at the platform, t_p + w·h at the pulley.
                outcome[i] = Some(if rise <= 0.0 {
                    Err(CableLimit::AbovePulley)
                } else if t_min[i].max(0.0) > t_max[i] - weight * rise {
                    Err(CableLimit::OwnWeight { least_tension: weight * rise + t_min[i].max(0.0) })
                } else {
                    cable.vertical = Some((t_min[i].max(0.0), t_max[i] - weight * rise));
                    (cable.v_lo, cable.v_hi) = (t_min[i].max(0.0), t_max[i] - weight * rise);
                    Ok(())
                });
            }
        }
        // A cable decided at a limit before the first search ends them all
        // when only the first limit is wanted.
        let decided_at_a_limit = outcome.iter().position(|o| matches!(o, Some(Err(_))));
        let wanted: [bool; 4] = std::array::from_fn(|i| outcome[i].is_none() && !(until_a_limit && decided_at_a_limit.is_some_and(|j| j < i)));
        // The cable may not dip below the ground z = 0 (nor below the
        // platform where that stands lower).
        let catenaries = cables.map(|c| c.catenary);
        let admissible = super::catenary::admissible_four(&catenaries, t_min, t_max, x.z.max(0.0), wanted, until_a_limit);
        let mut failed = [None; 4];
        let mut limit = None;
        for i in 0..4 {
            if until_a_limit && limit.is_some() {
                // Left unset, as a decision that fails every case needs.
                cables[i] = SagCable { catenary: cables[i].catenary, ..SagCable::UNSET };
                continue;
            }
            let why = match (outcome[i], admissible[i]) {
                (Some(o), _) => o.err(),
                (None, Some(a)) => {
                    let cable = &mut cables[i];
                    cable.dir = to[i].truncate() / span[i];
                    match a {
                        Admissible::OwnWeight { least_tension } => Some(CableLimit::OwnWeight { least_tension }),
                        Admissible::Slack => Some(CableLimit::Slack),
                        Admissible::Ground => Some(CableLimit::Ground),
                        Admissible::Interval { lo, hi, v_lo, v_hi, slope_lo, slope_hi } => {
                            (cable.lo, cable.hi, cable.v_lo, cable.v_hi) = (lo, hi, v_lo, v_hi);
                            (cable.slope_lo, cable.slope_hi) = (slope_lo, slope_hi);
                            // Found when a branch and bound needs it.
                            cable.inflection = f64::NAN;
                            None
                        }
                    }
                }
                (None, None) => unreachable!("every cable without an outcome is searched until a limit is found"),
            };
            if let Some(why) = why {
                failed[i] = Some(why);
                limit.get_or_insert((i, why));
            }
        }
        SagPose { cables, limit, failed, tolerance: TOLERANCE_REL * scale }
    }

    fn full_box(&self) -> HBox {
        (self.cables.map(|c| c.lo), self.cables.map(|c| c.hi))
    }

    /// sign·Σ V_i at H.
    fn signed_sum(&self, h: &[f64; 4], sign: f64) -> f64 {
        (0..4).map(|i| self.cables[i].signed_value(h[i], sign)).sum()
    }
}

/// A direction of H with Σ H_i ĥ_i = 0 using the three cables other than
/// `skip` (the 2×3 system's null vector, by cross products).
fn null_direction(a: DVec2, b: DVec2, c: DVec2, skip: usize) -> Option<[f64; 4]> {
    let (ka, kb, kc) = (b.perp_dot(c), c.perp_dot(a), a.perp_dot(b));
    let norm = (ka * ka + kb * kb + kc * kc).sqrt();
    if norm < 1e-12 {
        return None;
    }
    let mut e = [0.0; 4];
    let others: Vec<usize> = (0..4).filter(|i| *i != skip).collect();
    e[others[0]] = ka / norm;
    e[others[1]] = kb / norm;
    e[others[2]] = kc / norm;
    Some(e)
}

/// Cramer's rule for a 3×3 system.
fn solve3(m: [[f64; 3]; 3], r: [f64; 3]) -> Option<[f64; 3]> {
    let det3 = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det3(m);
    if d.abs() < 1e-300 || !d.is_finite() {
        return None;
    }
    let col = |j: usize| {
        let mut a = m;
        for i in 0..3 {
            a[i][j] = r[i];
        }
        det3(a) / d
    };
    Some([col(0), col(1), col(2)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Robot;

    fn table1_pose(x: DVec3, density: f64) -> SagPose {
        SagPose::new(&Robot::square_pulleys(15.0, 50.0), x, density * 9.8, [10.0; 4], [980.0; 4])
    }

    #[test]
    fn the_centre_holds_the_platform() {
        let p = table1_pose(DVec3::new(0.0, 0.0, 5.0), 0.05);
        let f = DVec3::new(0.0, 0.0, 26.5 * 9.8);
        assert!(p.holds(f));
        let s = p.distribution(f, None).unwrap();
        let sum: DVec3 = (0..4).map(|i| s[i].horizontal * p.cables[i].dir.extend(0.0) + DVec3::Z * s[i].vertical).sum();
        assert!((sum - f).length() < 1e-9 * f.length(), "{sum} vs {f}");
    }

    /// The ends' bounds of V hold V at every sampled H of every cable's
    /// interval (V evaluated there, not bounded), and the bounds meet V at
    /// the ends: random poses of Table 1 and of a tall narrow rig, light and
    /// heavy cables, rising and falling ones.
    #[test]
    fn end_bounds_enclose_the_vertical_force() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(17);
        let rigs = [Robot::square_pulleys(15.0, 50.0), [DVec3::new(-6.0, -40.0, 30.0), DVec3::new(6.0, -40.0, 8.0), DVec3::new(6.0, 40.0, 30.0), DVec3::new(-6.0, 40.0, 8.0)]];
        let (mut checked, mut loose) = (0, 0f64);
        for _ in 0..3000 {
            let pulleys = rigs[rng.random_range(0..2)];
            let x = DVec3::new(rng.random_range(-20.0..20.0), rng.random_range(-20.0..20.0), rng.random_range(0.0..25.0));
            let weight = rng.random_range(0.05..2.0) * 9.8;
            let pose = SagPose::new(&pulleys, x, weight, [rng.random_range(0.0..50.0); 4], [rng.random_range(500.0..3000.0); 4]);
            for c in pose.cables.iter().filter(|c| c.vertical.is_none() && c.hi > c.lo && c.lo > 0.0) {
                assert_eq!(c.value_bounds(c.lo), (c.v_lo, c.v_lo));
                assert_eq!(c.value_bounds(c.hi), (c.v_hi, c.v_hi));
                for k in 1..64 {
                    let h = c.lo + (c.hi - c.lo) * (k as f64 / 64.0).powi(2);
                    let v = c.catenary.vertical(h);
                    let (lower, upper) = c.value_bounds(h);
                    let slack = 1e-12 * (v.abs() + c.hi);
                    assert!(lower <= v + slack && v <= upper + slack, "{x} {c:?} at H = {h}: V = {v} outside [{lower}, {upper}]");
                    loose = loose.max((upper - lower) / (c.v_hi - c.v_lo).abs().max(1e-9));
                    checked += 1;
                }
            }
        }
        // Enough cables had intervals, and the bounds are not all exact (the test can fail).
        assert!(checked > 100_000 && loose > 1e-3, "{checked} samples, widest bound {loose}");
    }

    /// The distribution balances the required force at off-centre poses
    /// and every case (the centre's symmetry would hide a wrong basis).
    #[test]
    fn distributions_balance_the_force() {
        let pulleys = Robot::square_pulleys(15.0, 50.0);
        let robot = Robot { cable: crate::cables::CableModel { linear_density: 0.05 }, ..Robot::table1() };
        let eval = SagEvaluator::new_with_acceleration(&robot, 2.0);
        let mut held = 0;
        for (x, y, z) in [(21.2, 0.0, 4.0), (-13.0, 7.0, 3.0), (5.0, -20.0, 11.0), (18.0, 18.0, 9.0), (-2.0, 21.0, 6.0)] {
            let x = DVec3::new(x, y, z);
            let pose = eval.pose(x);
            for case in 0..7 {
                let Some(s) = eval.distribution(&pose, x, case) else { continue };
                held += 1;
                let f = eval.forces[case];
                let sum: DVec3 = (0..4).map(|i| s[i].horizontal * (pulleys[i] - x).truncate().normalize().extend(0.0) + DVec3::Z * s[i].vertical).sum();
                assert!((sum - f).length() <= 1e-9 * f.length(), "{x} case {case}: {sum} vs {f}");
                for (i, c) in s.iter().enumerate() {
                    assert!(c.tension_lowest >= 10.0 - 1e-9 && c.tension_highest() <= 980.0 + 1e-9, "{x} case {case} cable {i}: {c:?}");
                }
            }
        }
        assert!(held >= 30, "{held}");
    }

    #[test]
    fn range_brackets_the_decision() {
        for (x, y, z) in [(0.0, 0.0, 5.0), (20.0, 3.0, 1.0), (24.0, 24.0, 0.5), (10.0, -22.0, 13.0)] {
            let p = table1_pose(DVec3::new(x, y, z), 0.05);
            let Some((lo, hi)) = p.vertical_range(DVec2::ZERO) else { continue };
            for fz in [lo - 1.0, lo + 1.0, 0.5 * (lo + hi), hi - 1.0, hi + 1.0] {
                let inside = fz >= lo && fz <= hi;
                assert_eq!(p.holds(DVec3::new(0.0, 0.0, fz)), inside, "({x},{y},{z}) fz {fz} in [{lo}, {hi}]");
            }
        }
    }
}
