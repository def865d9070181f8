//! All seven load cases at one pose, sharing the per-pose work (unit vectors,
//! null vector, pseudo-inverse). This is the inner loop of the CPU backend.

use glam::DVec3;

use super::capability::{Capability, is_isotropic};
use super::dynamics::required_force;
use super::real::{LaneVector, Real, V3, map4};
use super::structure::{StructureMatrix, is_full_rank};
use super::tensions::{general_tensions, lambda_interval, particular_tensions};
use super::zonotope::Zonotope;
use crate::geometry::{Motion, Robot};
use crate::load::LoadCase;

/// Per-robot constants for evaluating many poses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseEvaluator {
    pub pulleys: [V3<f64>; 4],
    pub tension_min: f64,
    pub tension_max: f64,
    /// Required cable force f (eq. 4) of each load case, in bit order.
    pub forces: [V3<f64>; 7],
    /// m·a: how far the inertial cases' forces are from the static one, N.
    pub inertial: f64,
}

impl PoseEvaluator {
    pub fn new(robot: &Robot, motion: &Motion) -> Self {
        PoseEvaluator {
            pulleys: robot.pulleys.map(V3::from),
            tension_min: robot.tension_min,
            tension_max: robot.tension_max,
            forces: LoadCase::ALL.map(|c| required_force(robot, c.acceleration(motion.acceleration)).into()),
            inertial: robot.mass * motion.acceleration,
        }
    }

    /// Feasibility of each load case (bit order) by the λ-interval method
    /// (eqs. 5–6), false where J is degenerate. Calls exactly the functions
    /// [`super::tensions::solve`] calls, so each lane's result is
    /// bit-identical to it.
    #[inline(always)]
    pub fn feasibility<T: Real>(&self, x: V3<T>) -> [T::Mask; 7] {
        let pulleys = map4!(self.pulleys, |b| V3::splat_from(b));
        let (j, defined) = StructureMatrix::at_unchecked(&pulleys, x);
        let n = j.null_vector();
        let pinv = j.pseudo_inverse(&n);
        let valid = defined & is_full_rank(&n);
        let (t_min, t_max) = (T::splat(self.tension_min), T::splat(self.tension_max));
        let mut feasible = [valid; 7];
        for (case, out) in feasible.iter_mut().enumerate() {
            let t_d = particular_tensions(&pinv, V3::splat_from(self.forces[case]));
            *out = valid & lambda_interval(&t_d, &n, t_min, t_max).is_feasible();
        }
        feasible
    }

    /// Feasibility bitmask of pose `x` (bit layout of [`LoadCase`]).
    #[inline(always)]
    pub fn mask(&self, x: DVec3) -> u8 {
        let f = self.feasibility::<f64>(x.into());
        (0..7).fold(0u8, |m, b| m | ((f[b] as u8) << b))
    }

    /// Bitmasks of `N` poses at once, one per lane.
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

    /// Winch sizing at `x`: the largest minimum-2-norm tension any cable
    /// needs over the static case, the six axis cases (when `axis`) and the
    /// forces `f_0 + set_offsets[j]`, N, and that cable (0-based); `None`
    /// where any of them is infeasible or J is degenerate.
    pub fn winch(&self, x: DVec3, axis: bool, set_offsets: &[V3<f64>]) -> Option<(f64, usize)> {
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
            let t_d = particular_tensions(&pinv, force);
            let interval = lambda_interval(&t_d, &n, self.tension_min, self.tension_max);
            if !interval.is_feasible() {
                return None;
            }
            let t = general_tensions(&t_d, &n, interval.min_norm_lambda());
            for (cable, &ti) in t.iter().enumerate() {
                if ti > worst.0 {
                    worst = (ti, cable);
                }
            }
        }
        Some(worst)
    }

    #[inline(always)]
    fn zonotope<T: Real>(&self, x: V3<T>) -> (Zonotope<T>, T::Mask) {
        let pulleys = map4!(self.pulleys, |b| V3::splat_from(b));
        let (j, defined) = StructureMatrix::at_unchecked(&pulleys, x);
        (Zonotope::new(&j, T::splat(self.tension_min), T::splat(self.tension_max)), defined)
    }
}

/// [`PoseEvaluator::beyond`]'s result.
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
