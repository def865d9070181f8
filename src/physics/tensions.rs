//! Cable tensions: the general solution (eq. 5), the admissible range of its
//! free parameter under the tension limits (eq. 6), and the minimum 2-norm
//! tension distribution.

use glam::DVec3;

use super::dynamics::required_force;
use super::real::{Real, V3, map4};
use super::structure::{StructureMatrix, is_full_rank};
use crate::geometry::Robot;

/// Eq. (5), particular part: t_d = J⁺ f, the minimum-norm solution of J t = f.
/// `pinv` holds the rows of J⁺ ([`StructureMatrix::pseudo_inverse`]).
#[inline(always)]
pub fn particular_tensions<T: Real>(pinv: &[V3<T>; 4], force: V3<T>) -> [T; 4] {
    map4!(pinv, |row| row.dot(force))
}

/// Eq. (5), general solution: t = t_d + λ·n.
#[inline(always)]
pub fn general_tensions<T: Real>(t_d: &[T; 4], n: &[T; 4], lambda: T) -> [T; 4] {
    [t_d[0] + lambda * n[0], t_d[1] + lambda * n[1], t_d[2] + lambda * n[2], t_d[3] + lambda * n[3]]
}

/// How far a tension may pass a limit and still count as within it,
/// relative to the tensions involved (t_min + max |t_d,i|): about 0.3 µN for
/// Table 1. Where the exact answer is
/// a tie (e.g. t_min = 0 on the plane through two pulleys, where the other
/// two cables must be at exactly 0 N) λ_l and λ_u come out a few ulps apart
/// in either order; without the slack the f64 reference would reject such
/// poses at random. The hyperplane-shifting test is exact there.
pub const LIMIT_SLACK: f64 = 1e-9;

/// The interval [λ_l, λ_u] of λ for which t_d + λ·n respects the limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LambdaInterval<T = f64> {
    pub lower: T,
    pub upper: T,
    /// [`LIMIT_SLACK`]·(|t_min| + max |t_d,i|), N. Every |n_i| ≤ 1 (they
    /// are minors of unit vectors), so moving λ by this much moves no
    /// tension by more.
    pub slack: T,
}

impl<T: Real> LambdaInterval<T> {
    /// Non-empty interval: some tension distribution within limits (to
    /// [`LIMIT_SLACK`]) exists.
    #[inline(always)]
    pub fn is_feasible(&self) -> T::Mask {
        self.lower.less_eq(self.upper + self.slack)
    }

    /// The minimum 2-norm choice λ* = clamp(0, λ_l, λ_u). Because t_d lies in
    /// the row space of J it is orthogonal to n, so ‖t_d + λn‖² = ‖t_d‖² +
    /// λ²‖n‖² is smallest at the admissible λ nearest 0. Only meaningful when
    /// the interval is feasible (at a tie, where λ_l exceeds λ_u by less than
    /// the slack, it is λ_u).
    #[inline(always)]
    pub fn min_norm_lambda(&self) -> T {
        T::zero().max_of(self.lower).min_of(self.upper)
    }
}

/// Eq. (6): t_min ≤ t_d,i + λ n_i ≤ t_max for every cable gives, for each i
/// with n_i ≠ 0, the ratios (t_min − t_d,i)/n_i and (t_max − t_d,i)/n_i;
/// λ_l is the largest of the smaller ratios, λ_u the smallest of the larger.
///
/// A cable with n_i = 0 is not moved by λ and needs t_min ≤ t_d,i ≤ t_max.
/// IEEE arithmetic gives exactly that without a branch: 1/(±0) = ±∞ makes
/// the pair (−∞, +∞) when t_d,i is within limits and an empty pair when it
/// is not; ordering the pair by the sign of 1/n_i (not of n_i) handles −0 and
/// +0 alike, and the NaN of 0·∞ at an exact limit is ignored by
/// `max_of`/`min_of`, as an unconstrained cable should be.
#[inline(always)]
pub fn lambda_interval<T: Real>(t_d: &[T; 4], n: &[T; 4], t_min: T, t_max: T) -> LambdaInterval<T> {
    let mut lower = T::splat(f64::NEG_INFINITY);
    let mut upper = T::splat(f64::INFINITY);
    for i in 0..4 {
        let inv = T::splat(1.0) / n[i];
        let r_min = (t_min - t_d[i]) * inv;
        let r_max = (t_max - t_d[i]) * inv;
        // n_i > 0 keeps the order of the two limits, n_i < 0 reverses it.
        let positive = inv.greater(T::zero());
        lower = lower.max_of(T::select(positive, r_min, r_max));
        upper = upper.min_of(T::select(positive, r_max, r_min));
    }
    let scale = t_d.iter().fold(t_min.abs(), |m, t| m.max_of(t.abs()));
    LambdaInterval { lower, upper, slack: scale * T::splat(LIMIT_SLACK) }
}

/// Eq. (6) with each cable's own limits: t_min,i ≤ t_d,i + λ n_i ≤ t_max,i.
/// The same ratios and IEEE handling of n_i = 0 as [`lambda_interval`], whose
/// scalar limits it takes as four equal ones (the slack's scale is then
/// max_i |t_min,i| + …). Robots with one range for all cables call
/// [`lambda_interval`] itself, so their numbers are today's bit for bit.
#[inline(always)]
pub fn lambda_interval_per_cable<T: Real>(t_d: &[T; 4], n: &[T; 4], t_min: &[T; 4], t_max: &[T; 4]) -> LambdaInterval<T> {
    let mut lower = T::splat(f64::NEG_INFINITY);
    let mut upper = T::splat(f64::INFINITY);
    for i in 0..4 {
        let inv = T::splat(1.0) / n[i];
        let r_min = (t_min[i] - t_d[i]) * inv;
        let r_max = (t_max[i] - t_d[i]) * inv;
        let positive = inv.greater(T::zero());
        lower = lower.max_of(T::select(positive, r_min, r_max));
        upper = upper.min_of(T::select(positive, r_max, r_min));
    }
    let t_scale = t_min.iter().fold(T::zero(), |m, t| m.max_of(t.abs()));
    let scale = t_d.iter().fold(t_scale, |m, t| m.max_of(t.abs()));
    LambdaInterval { lower, upper, slack: scale * T::splat(LIMIT_SLACK) }
}

/// Eq. (6) for `robot`'s limits: [`lambda_interval`] with its one range, or
/// [`lambda_interval_per_cable`] where its cables' limits differ.
pub fn robot_lambda_interval(robot: &Robot, t_d: &[f64; 4], n: &[f64; 4]) -> LambdaInterval<f64> {
    match robot.distinct_limits() {
        Some((lo, hi)) => lambda_interval_per_cable(t_d, n, &lo, &hi),
        None => lambda_interval(t_d, n, robot.tension_min, robot.tension_max),
    }
}

/// Everything the tension solver knows about one pose under one load.
#[derive(Debug, Clone, PartialEq)]
pub struct TensionSolution {
    pub structure: StructureMatrix<f64>,
    /// Required cable force f (eq. 4), N.
    pub force: DVec3,
    /// Particular solution t_d = J⁺ f, N.
    pub particular: [f64; 4],
    /// Null vector n of J.
    pub null_vector: [f64; 4],
    /// Admissible λ (eq. 6).
    pub interval: LambdaInterval,
}

impl TensionSolution {
    pub fn is_feasible(&self) -> bool {
        self.interval.is_feasible()
    }

    /// Residual J·t − f of tensions `t`, N.
    pub fn residual(&self, t: &[f64; 4]) -> DVec3 {
        DVec3::from(self.structure.apply(t)) - self.force
    }

    /// Minimum 2-norm tensions within limits, N; `None` when infeasible.
    pub fn min_norm_tensions(&self) -> Option<[f64; 4]> {
        self.is_feasible()
            .then(|| general_tensions(&self.particular, &self.null_vector, self.interval.min_norm_lambda()))
    }
}

/// Why a pose has no tension solution at all.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Degenerate {
    /// The platform is at pulley `i` (0-based): u_i is undefined.
    AtPulley(usize),
    /// rank J < 3 (e.g. all cables horizontal at pulley height).
    RankDeficient,
    /// The rig has this many cables, not four: its tensions are no line
    /// t_d + λn ([`super::many_cables`] solves them).
    CableCount(usize),
}

/// Solve the tensions of the robot at `x` accelerating at `acceleration`
/// (eqs. 4–6).
pub fn solve(robot: &Robot, x: DVec3, acceleration: DVec3) -> Result<TensionSolution, Degenerate> {
    let pulleys = robot.four_pulleys().ok_or(Degenerate::CableCount(robot.cables()))?;
    let structure = StructureMatrix::at(&pulleys, x).ok_or_else(|| {
        let i = robot.pulleys.iter().position(|b| b.distance(x) == 0.0).unwrap_or(0);
        Degenerate::AtPulley(i)
    })?;
    let null_vector = structure.null_vector();
    if !is_full_rank(&null_vector) {
        return Err(Degenerate::RankDeficient);
    }
    let force = required_force(robot, acceleration);
    let particular = particular_tensions(&structure.pseudo_inverse(&null_vector), force.into());
    let interval = robot_lambda_interval(robot, &particular, &null_vector);
    Ok(TensionSolution { structure, force, particular, null_vector, interval })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table1() -> Robot {
        Robot::table1()
    }

    #[test]
    fn centre_hover_shares_the_weight_equally() {
        // At the centre all cables are alike: each carries W / (4 u_z).
        let robot = table1();
        let x = DVec3::new(0.0, 0.0, 5.0);
        let s = solve(&robot, x, DVec3::ZERO).unwrap();
        let t = s.min_norm_tensions().unwrap();
        let l = (25.0f64 * 25.0 * 2.0 + 100.0).sqrt();
        let expected = 26.5 * 9.8 / (4.0 * 10.0 / l);
        for ti in t {
            assert!((ti - expected).abs() < 1e-9 * expected, "{ti} vs {expected}");
        }
    }

    #[test]
    fn particular_solution_is_orthogonal_to_the_null_vector() {
        let s = solve(&table1(), DVec3::new(7.0, -3.0, 2.0), DVec3::X * 2.0).unwrap();
        let dot: f64 = (0..4).map(|i| s.particular[i] * s.null_vector[i]).sum();
        assert!(dot.abs() < 1e-10, "{dot}");
    }

    /// λ interval with Table 1 limits.
    fn interval(t_d: [f64; 4], n: [f64; 4]) -> LambdaInterval<f64> {
        lambda_interval(&t_d, &n, 10.0, 980.0)
    }

    #[test]
    fn a_cable_the_null_vector_leaves_alone_is_checked_directly() {
        assert!(interval([500.0, 100.0, 100.0, 100.0], [0.0, 1.0, 1.0, 1.0]).is_feasible());
        assert!(!interval([990.0, 100.0, 100.0, 100.0], [0.0, 1.0, 1.0, 1.0]).is_feasible());
        assert!(!interval([5.0, 100.0, 100.0, 100.0], [-0.0, 1.0, 1.0, 1.0]).is_feasible());
        // Exactly at a limit, with either zero, is within limits; the other
        // cables alone bound λ.
        for zero in [0.0, -0.0] {
            for t in [10.0, 500.0, 980.0] {
                let at = interval([t, 100.0, 100.0, 100.0], [zero, 1.0, 1.0, 1.0]);
                assert_eq!((at.lower, at.upper), (-90.0, 880.0), "t_d = {t}, n = {zero}");
            }
        }
    }

    #[test]
    fn min_norm_lambda_is_zero_when_admissible() {
        let lambda = |lower: f64, upper: f64| LambdaInterval { lower, upper, slack: 0.0 }.min_norm_lambda();
        assert_eq!(lambda(-2.0, 3.0), 0.0);
        assert_eq!(lambda(1.5, 3.0), 1.5);
        assert_eq!(lambda(-4.0, -1.0), -1.0);
    }

    #[test]
    fn pulley_height_is_rank_deficient() {
        assert_eq!(solve(&table1(), DVec3::new(0.0, 0.0, 15.0), DVec3::ZERO), Err(Degenerate::RankDeficient));
        assert_eq!(solve(&table1(), DVec3::new(-25.0, 25.0, 15.0), DVec3::ZERO), Err(Degenerate::AtPulley(1)));
    }
}
