//! All seven load cases at one pose, sharing the per-pose work (unit vectors,
//! null vector, pseudo-inverse). This is the inner loop of the CPU backend.

use glam::DVec3;

use super::capability::{Capability, is_isotropic};
use super::dynamics::required_force;
use super::many_cables::Rig;
use super::many_pose::ManyCableEvaluator;
use super::model::RigModel;
use super::real::{LaneVector, Real, V3, map4};
use super::structure::{StructureMatrix, is_full_rank};
use super::tensions::{LambdaInterval, general_tensions, lambda_interval, lambda_interval_per_cable, particular_tensions};
use super::zonotope::Zonotope;
use crate::geometry::{Motion, Robot};
use crate::load::LoadCase;

/// The physics of the rig's model ([`RigModel`]) with its per-rig constants:
/// what [`PoseEvaluator`]'s entry points dispatch on.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelPhysics {
    /// Four straight cables: the λ-interval and zonotope code of
    /// [`PoseEvaluator`] itself.
    FourStraight,
    /// m ≠ 4 straight cables: every decision goes to the m-cable facets.
    ManyStraight(ManyCableEvaluator),
    /// Four heavy cables: every decision goes to the sagging-cable model.
    FourHeavy(super::sagging::SagEvaluator),
}

/// Per-robot constants for evaluating many poses.
///
/// Four straight cables run the λ-interval kernel below (generic over
/// lanes); the other models go to their own physics ([`ModelPhysics`]):
/// m-cable bitmasks on lanes through [`Self::lane_masks`], the rest one pose
/// at a time through the f64 entry points [`Self::mask`],
/// [`Self::margins_at`], [`Self::beyond_at`], [`Self::winch`] and
/// [`Self::binding_wind`] (the other lane-generic methods are four-straight-
/// cable only).
#[derive(Debug, Clone, PartialEq)]
pub struct PoseEvaluator {
    /// The four pulleys; NaN for a rig of another cable count.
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
    /// The rig model's own physics, where it is not the four straight
    /// cables'.
    pub physics: ModelPhysics,
}

impl PoseEvaluator {
    pub fn new(robot: &Robot, motion: &Motion) -> Self {
        let forces = LoadCase::ALL.map(|c| required_force(robot, c.acceleration(motion.acceleration)));
        let wind = crate::wind::force_of(motion.wind);
        let physics = match robot.model() {
            RigModel::FourStraight => ModelPhysics::FourStraight,
            RigModel::ManyStraight => ModelPhysics::ManyStraight(ManyCableEvaluator {
                // Validation guarantees 3..=16 finite pulleys and t_min ≤ t_max.
                rig: Rig::new(robot.pulleys.clone(), robot.cable_min(), robot.cable_max()).expect("a validated rig"),
                forces,
                inertial: robot.mass * motion.acceleration,
                wind,
            }),
            RigModel::FourHeavy => ModelPhysics::FourHeavy(super::sagging::SagEvaluator::new(robot, motion)),
        };
        PoseEvaluator {
            pulleys: robot.four_pulleys().unwrap_or([DVec3::NAN; 4]).map(V3::from),
            tension_min: robot.tension_min,
            tension_max: robot.tension_max,
            cable_limits: robot.distinct_limits(),
            forces: forces.map(V3::from),
            inertial: robot.mass * motion.acceleration,
            wind,
            physics,
        }
    }

    /// The heavy-cable physics, for a rig of heavy cables.
    pub fn sag(&self) -> Option<&super::sagging::SagEvaluator> {
        match &self.physics {
            ModelPhysics::FourHeavy(sag) => Some(sag),
            _ => None,
        }
    }

    /// The m-cable physics, for a rig of m ≠ 4 straight cables.
    pub fn many(&self) -> Option<&ManyCableEvaluator> {
        match &self.physics {
            ModelPhysics::ManyStraight(many) => Some(many),
            _ => None,
        }
    }

    /// Capacity margin of each load case at `x`, N, bit order, for any
    /// cable count ([`Self::margins`] for four cables).
    /// With heavy cables each case's margin is the sagging model's
    /// ([`super::sagging::SagPose::margin`]), not the straight cables'.
    pub fn margins_at(&self, x: DVec3) -> [f64; 7] {
        match &self.physics {
            ModelPhysics::FourHeavy(sag) => {
                let pose = sag.pose(x);
                std::array::from_fn(|c| pose.margin(sag.forces[c]))
            }
            ModelPhysics::ManyStraight(many) => many.margins(x),
            ModelPhysics::FourStraight => self.margins::<f64>(x.into()),
        }
    }

    /// With heavy cables, bounds [lower, upper] of the least margin over
    /// the six axis cases at `x` ([`super::sagging::SagPose::margin_bounds`])
    /// and the tolerance of [`Self::margins_at`] below the true margin:
    /// what lets a search for the weakest node skip most nodes' branch and
    /// bound. `None` for straight cables, whose margins are closed-form.
    pub fn axis_margin_bounds_at(&self, x: DVec3) -> Option<(f64, f64, f64)> {
        let sag = self.sag()?;
        let pose = sag.pose(x);
        let (lo, hi) = (1..7).map(|c| pose.margin_bounds(sag.forces[c])).fold((f64::INFINITY, f64::INFINITY), |a, b| (a.0.min(b.0), a.1.min(b.1)));
        Some((lo, hi, pose.tolerance))
    }

    /// [`Self::beyond`] at one pose, for any cable count.
    pub fn beyond_at(&self, x: DVec3, set_offsets: &[V3<f64>]) -> Beyond<f64> {
        match &self.physics {
            ModelPhysics::ManyStraight(many) => many.beyond(x, set_offsets),
            // Heavy cables: the plan refuses these maps (RigModel::refusal).
            ModelPhysics::FourStraight | ModelPhysics::FourHeavy(_) => self.beyond::<f64>(x.into(), set_offsets),
        }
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

    /// Feasibility bitmask of pose `x` (bit layout of [`LoadCase`]).
    #[inline(always)]
    pub fn mask(&self, x: DVec3) -> u8 {
        match &self.physics {
            ModelPhysics::FourHeavy(sag) => sag.mask(x),
            ModelPhysics::ManyStraight(many) => many.mask(x),
            ModelPhysics::FourStraight => {
                let f = self.feasibility::<f64>(x.into());
                (0..7).fold(0u8, |m, b| m | ((f[b] as u8) << b))
            }
        }
    }

    /// Whether pose `x` holds every load case of `wanted`:
    /// `mask(x) & wanted == wanted`, with heavy cables deciding only those
    /// cases and stopping at the first that fails.
    #[inline]
    pub fn holds_all(&self, x: DVec3, wanted: u8) -> bool {
        match &self.physics {
            ModelPhysics::FourHeavy(sag) => sag.holds_all(x, wanted),
            _ => self.mask(x) & wanted == wanted,
        }
    }

    /// Bitmasks of `N` poses at once, one per lane (any cable count).
    #[inline(always)]
    pub fn lane_masks<const N: usize, T: LaneVector<N>>(&self, x: V3<T>) -> [u8; N] {
        if let ModelPhysics::ManyStraight(many) = &self.physics {
            return many.lane_masks::<N, T>(x);
        }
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
    ///
    /// With wind, `None` where a case fails the exact disc test, and
    /// otherwise the largest tension over the wind in each of the
    /// [`crate::wind::WINCH_WIND_DIRECTIONS`] directions of
    /// [`crate::wind::winch_directions`] (a sampled worst: the tensions are
    /// not convex in the wind's direction).
    pub fn winch(&self, x: DVec3, axis: bool, set_offsets: &[V3<f64>]) -> Option<(f64, usize)> {
        match &self.physics {
            // Sets are refused with heavy cables (validation).
            ModelPhysics::FourHeavy(sag) => return sag.winch(x, axis),
            ModelPhysics::ManyStraight(many) => return many.winch(x, axis, set_offsets, wind_directions()),
            ModelPhysics::FourStraight => {}
        }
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

    /// The wind (N, added to the required force of load case `case`, bit
    /// order) that brings it nearest to a facet of Z: F_w along the
    /// horizontal part of the binding facet's outward normal, where the disc
    /// touches the eroded zonotope's nearest facet. Zero without wind, at
    /// degenerate poses and where that normal is vertical. The tensions a
    /// pose needs at the edge of a windy workspace are those under this wind.
    pub fn binding_wind(&self, x: DVec3, case: usize) -> DVec3 {
        if self.wind == 0.0 {
            return DVec3::ZERO;
        }
        if let ModelPhysics::ManyStraight(many) = &self.physics {
            return many.binding_wind(x, case);
        }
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
fn wind_directions() -> &'static [[f64; 2]] {
    static DIRECTIONS: std::sync::OnceLock<Vec<[f64; 2]>> = std::sync::OnceLock::new();
    DIRECTIONS.get_or_init(crate::wind::winch_directions)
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
