//! All seven load cases at one pose of four straight cables, sharing the
//! per-pose work (unit vectors, null vector, pseudo-inverse): the inner loop
//! of the CPU backend. [`super::evaluator`] sends the rig's poses here when
//! its model is four straight cables.

use glam::DVec3;

use super::capability::{Capability, is_isotropic};
use super::dynamics::required_force;
pub use super::evaluator::{ModelPhysics, PoseEvaluator};
use super::real::{LaneVector, Real, V3, map4};
use super::structure::{StructureMatrix, is_full_rank};
use super::tensions::{LambdaInterval, general_tensions, lambda_interval, lambda_interval_per_cable, particular_tensions};
use super::zonotope::Zonotope;
use crate::geometry::{Motion, Robot};
use crate::load::LoadCase;

/// Per-robot constants of a rig of four straight cables, for evaluating
/// many poses: the λ-interval and zonotope kernel, generic over lanes.
#[derive(Debug, Clone, PartialEq)]
pub struct FourCableEvaluator {
    pub pulleys: [V3<f64>; 4],
    pub tension_min: f64,
    pub tension_max: f64,
    /// Each cable's (t_min,i, t_max,i) where they differ between cables
    /// ([`Robot::distinct_limits`]); `None`: the one range above, and every
    /// method runs the scalar code, bit for bit.
    pub cable_limits: Option<([f64; 4], [f64; 4])>,
    /// Required cable force f (eq. 4) of each load case, in bit order.
    pub forces: [V3<f64>; 7],
    /// m·a: how far the inertial cases' forces are from the static one, N.
    pub inertial: f64,
    /// The wind force F_w, N, in any horizontal direction with every case
    /// ([`crate::wind`]); 0 without wind, and then every method runs the
    /// windless code.
    pub wind: f64,
}

impl FourCableEvaluator {
    /// The rig's constants; `None` unless it has four pulleys.
    pub fn new(robot: &Robot, motion: &Motion) -> Option<Self> {
        Some(FourCableEvaluator {
            pulleys: robot.four_pulleys()?.map(V3::from),
            tension_min: robot.tension_min,
            tension_max: robot.tension_max,
            cable_limits: robot.distinct_limits(),
            forces: LoadCase::ALL.map(|c| V3::from(required_force(robot, c.acceleration(motion.acceleration)))),
            inertial: robot.mass * motion.acceleration,
            wind: crate::wind::force_of(motion.wind),
        })
    }

    /// Bitmasks of `N` poses at once, one per lane, for four straight cables.
    #[inline(always)]
    pub fn lane_masks<const N: usize, T: LaneVector<N>>(&self, x: V3<T>) -> [u8; N] {
        let f = self.feasibility::<T>(x);
        let mut masks = [0u8; N];
        for (bit, case) in f.iter().enumerate() {
            for (lane, ok) in T::mask_lanes(*case).into_iter().enumerate() {
                masks[lane] |= (ok as u8) << bit;
            }
        }
        masks
    }

    /// Feasibility of each load case (bit order) by the λ-interval method
    /// (eqs. 5–6), false where J is degenerate. Calls exactly the functions
    /// [`super::tensions::solve`] calls, so each lane's result is
    /// bit-identical to it.
    ///
    /// With wind the required force of a case is a disc of forces, which one
    /// λ interval cannot hold: the cases are then decided by the
    /// hyperplane-shifting test on the zonotope eroded by the disc
    /// ([`Self::feasibility_by_facets`]), which is exact.
    #[inline(always)]
    pub fn feasibility<T: Real>(&self, x: V3<T>) -> [T::Mask; 7] {
        if self.wind != 0.0 {
            return self.feasibility_by_facets(x);
        }
        let pulleys = map4!(self.pulleys, |b| V3::splat_from(b));
        let (j, defined) = StructureMatrix::at_unchecked(&pulleys, x);
        let n = j.null_vector();
        let pinv = j.pseudo_inverse(&n);
        let valid = defined & is_full_rank(&n);
        let mut feasible = [valid; 7];
        for (case, out) in feasible.iter_mut().enumerate() {
            let t_d = particular_tensions(&pinv, V3::splat_from(self.forces[case]));
            *out = valid & self.interval(&t_d, &n).is_feasible();
        }
        feasible
    }

    /// Eq. (6) with this robot's limits: one range for all cables, or each
    /// cable's own.
    #[inline(always)]
    fn interval<T: Real>(&self, t_d: &[T; 4], n: &[T; 4]) -> LambdaInterval<T> {
        match &self.cable_limits {
            None => lambda_interval(t_d, n, T::splat(self.tension_min), T::splat(self.tension_max)),
            Some((lo, hi)) => lambda_interval_per_cable(t_d, n, &lo.map(T::splat), &hi.map(T::splat)),
        }
    }

    /// Capacity margin of each load case at `x` by the hyperplane-shifting
    /// test (section 2), N, in bit order; `-inf` where J is degenerate.
    #[inline(always)]
    pub fn margins<T: Real>(&self, x: V3<T>) -> [T; 7] {
        let (z, defined) = self.zonotope(x);
        let mut m = z.load_case_margins(V3::splat_from(self.forces[0]), T::splat(self.inertial));
        for value in &mut m {
            *value = T::select(defined, *value, T::splat(f64::NEG_INFINITY));
        }
        m
    }

    /// Feasibility of each load case at `x` by the hyperplane-shifting test:
    /// the second, independent implementation of [`Self::feasibility`];
    /// equal to `margins(x) >= 0`.
    #[inline(always)]
    pub fn feasibility_by_facets<T: Real>(&self, x: V3<T>) -> [T::Mask; 7] {
        let (z, defined) = self.zonotope(x);
        let mut ok = z.load_case_feasibility(V3::splat_from(self.forces[0]), T::splat(self.inertial));
        for value in &mut ok {
            *value = *value & defined;
        }
        ok
    }

    /// Bitmask of `x` by the hyperplane-shifting test.
    pub fn mask_by_facets(&self, x: DVec3) -> u8 {
        let f = self.feasibility_by_facets::<f64>(x.into());
        (0..7).fold(0u8, |m, b| m | ((f[b] as u8) << b))
    }

    /// What the pose does beyond the six axis cases: its capability (static
    /// margin and limit code), whether it is in the isotropic dynamic
    /// workspace, and whether it sustains every acceleration of the set whose
    /// offset forces m·Ẍ_j are `set_offsets` (meaningless when empty).
    #[inline(always)]
    pub fn beyond<T: Real>(&self, x: V3<T>, set_offsets: &[V3<T>]) -> Beyond<T> {
        let (z, defined) = self.zonotope(x);
        let f0 = V3::splat_from(self.forces[0]);
        let c = z.capability(f0);
        // The limit code means something only where the platform can hover.
        let hovers = defined & c.margin.greater_eq(T::zero());
        let capability = Capability {
            margin: T::select(defined, c.margin, T::splat(f64::NEG_INFINITY)),
            code: T::select(hovers, c.code, T::zero()),
        };
        Beyond {
            isotropic: is_isotropic(&capability, T::splat(self.inertial)) & defined,
            in_set: z.contains_all(f0, set_offsets) & defined,
            capability,
        }
    }

    /// [`PoseEvaluator::winch`] for four straight cables.
    pub fn winch(&self, x: DVec3, axis: bool, set_offsets: &[V3<f64>]) -> Option<(f64, usize)> {
        if self.wind != 0.0 {
            return self.winch_in_wind(x, axis, set_offsets);
        }
        let j = StructureMatrix::at(&self.pulleys.map(DVec3::from), x)?;
        let n = j.null_vector();
        if !is_full_rank(&n) {
            return None;
        }
        let pinv = j.pseudo_inverse(&n);
        let f0 = self.forces[0];
        let cases = if axis { &self.forces[..] } else { &self.forces[..1] };
        let forces = cases.iter().copied().chain(set_offsets.iter().map(|o| f0 + *o));
        let mut worst = (f64::NEG_INFINITY, 0);
        for force in forces {
            self.raise_to_tensions(&pinv, &n, force, &mut worst)?;
        }
        Some(worst)
    }

    /// [`PoseEvaluator::binding_wind`] for four straight cables, with wind.
    pub fn binding_wind(&self, x: DVec3, case: usize) -> DVec3 {
        let (z, defined) = self.zonotope::<f64>(x.into());
        let Some((_, slab, upper)) = z.binding_slab(self.forces[case]).filter(|_| defined && z.full_rank) else {
            return DVec3::ZERO;
        };
        let q = DVec3::from(slab.normal);
        let horizontal = (q.x * q.x + q.y * q.y).sqrt();
        if horizontal == 0.0 {
            return DVec3::ZERO;
        }
        let sign = if upper { 1.0 } else { -1.0 };
        DVec3::new(q.x, q.y, 0.0) * (sign * self.wind / horizontal)
    }

    /// Raise `worst` (tension, cable) to the largest minimum 2-norm tension
    /// `force` needs; `None` when no tensions within the limits hold it.
    fn raise_to_tensions(&self, pinv: &[V3<f64>; 4], n: &[f64; 4], force: V3<f64>, worst: &mut (f64, usize)) -> Option<()> {
        let t_d = particular_tensions(pinv, force);
        let interval = self.interval(&t_d, n);
        if !interval.is_feasible() {
            return None;
        }
        let t = general_tensions(&t_d, n, interval.min_norm_lambda());
        for (cable, &ti) in t.iter().enumerate() {
            if ti > worst.0 {
                *worst = (ti, cable);
            }
        }
        Some(())
    }

    /// [`Self::winch`] with wind.
    fn winch_in_wind(&self, x: DVec3, axis: bool, set_offsets: &[V3<f64>]) -> Option<(f64, usize)> {
        let ok = self.feasibility_by_facets::<f64>(x.into());
        let (z, defined) = self.zonotope::<f64>(x.into());
        let f0 = self.forces[0];
        if !ok[0] || (axis && !ok.iter().all(|b| *b)) || !defined || (!set_offsets.is_empty() && !z.contains_all(f0, set_offsets)) {
            return None;
        }
        let j = StructureMatrix::at(&self.pulleys.map(DVec3::from), x)?;
        let n = j.null_vector();
        if !is_full_rank(&n) {
            return None;
        }
        let pinv = j.pseudo_inverse(&n);
        let cases = if axis { &self.forces[..] } else { &self.forces[..1] };
        let forces = cases.iter().copied().chain(set_offsets.iter().map(|o| f0 + *o));
        let directions = wind_directions();
        let mut worst = (f64::NEG_INFINITY, 0);
        for force in forces {
            for d in directions {
                self.raise_to_tensions(&pinv, &n, force + V3::new(self.wind * d[0], self.wind * d[1], 0.0), &mut worst)?;
            }
        }
        Some(worst)
    }

    /// The facet slabs at `x`, eroded by the wind's disc when there is wind.
    #[inline(always)]
    fn zonotope<T: Real>(&self, x: V3<T>) -> (Zonotope<T>, T::Mask) {
        let pulleys = map4!(self.pulleys, |b| V3::splat_from(b));
        let (j, defined) = StructureMatrix::at_unchecked(&pulleys, x);
        let z = match &self.cable_limits {
            None => Zonotope::new(&j, T::splat(self.tension_min), T::splat(self.tension_max)),
            Some((lo, hi)) => Zonotope::new_per_cable(&j, &lo.map(T::splat), &hi.map(T::splat)),
        };
        (if self.wind != 0.0 { z.eroded(T::splat(self.wind)) } else { z }, defined)
    }
}

/// [`crate::wind::winch_directions`], computed once.
pub(super) fn wind_directions() -> &'static [[f64; 2]] {
    static DIRECTIONS: std::sync::OnceLock<Vec<[f64; 2]>> = std::sync::OnceLock::new();
    DIRECTIONS.get_or_init(crate::wind::winch_directions)
}

/// [`FourCableEvaluator::beyond`]'s result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beyond<T: Real> {
    pub capability: Capability<T>,
    /// In the isotropic dynamic workspace: margin ≥ m·a.
    pub isotropic: T::Mask,
    /// Sustains every acceleration of the set.
    pub in_set: T::Mask,
}

/// The offset forces m·Ẍ_j of the acceleration set's hull points, N: what
/// the feasibility test of the set needs (the backends' shared definition:
/// m·Ẍ as one product per component, so the six axis points reproduce the
/// axis cases' projections exactly).
pub fn set_offsets(robot: &Robot, motion: &Motion) -> Vec<V3<f64>> {
    motion.set.hull_points().iter().map(|a| V3::from(*a * robot.mass)).collect()
}

/// The offset forces of every point of the set, N: winch sizing takes the
/// largest tension over all of them (a tension is not convex in the load, so
/// the hull's vertices do not bound it).
pub fn all_set_offsets(robot: &Robot, motion: &Motion) -> Vec<V3<f64>> {
    motion.set.points().iter().map(|a| V3::from(*a * robot.mass)).collect()
}
