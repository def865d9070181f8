//! The evaluator of a rig's poses: [`PoseEvaluator`] with its model's
//! physics ([`ModelPhysics`], one variant per [`RigModel`]), and the entry
//! points every command and backend calls, each dispatching on the model:
//! four straight cables to the λ-interval and zonotope kernel
//! ([`super::pose`]), m straight cables to [`super::many_pose`], four heavy
//! cables to [`super::sagging`].

use glam::DVec3;

use super::dynamics::required_force;
use super::many_cables::Rig;
use super::many_pose::ManyCableEvaluator;
use super::model::RigModel;
use super::pose::{Beyond, FourCableEvaluator, wind_directions};
use super::real::{LaneVector, V3};
use crate::geometry::{Motion, Robot};
use crate::load::LoadCase;

/// The physics of the rig's model ([`RigModel`]) with its per-rig constants:
/// what [`PoseEvaluator`]'s entry points dispatch on.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelPhysics {
    /// Four straight cables: the λ-interval and zonotope kernel.
    FourStraight(FourCableEvaluator),
    /// m ≠ 4 straight cables: the m-cable facets.
    ManyStraight(ManyCableEvaluator),
    /// Four heavy cables: the sagging-cable model.
    FourHeavy(super::sagging::SagEvaluator),
}

/// Per-robot constants for evaluating many poses: the load cases every
/// model shares and the model's own physics ([`ModelPhysics`]), on which
/// each entry point dispatches. Four and m straight cables give bitmasks on
/// lanes ([`Self::lane_masks`]); heavy cables decide one pose at a time.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseEvaluator {
    /// Required cable force f (eq. 4) of each load case, in bit order.
    pub forces: [V3<f64>; 7],
    /// m·a: how far the inertial cases' forces are from the static one, N.
    pub inertial: f64,
    /// The wind force F_w, N, in any horizontal direction with every case
    /// ([`crate::wind`]); 0 without wind.
    pub wind: f64,
    /// The rig model's own physics.
    pub physics: ModelPhysics,
}

impl PoseEvaluator {
    pub fn new(robot: &Robot, motion: &Motion) -> Self {
        let forces = LoadCase::ALL.map(|c| required_force(robot, c.acceleration(motion.acceleration)));
        let wind = crate::wind::force_of(motion.wind);
        // Validation guarantees the model's pulley count, finite pulleys and
        // t_min ≤ t_max.
        let physics = match robot.model() {
            RigModel::FourStraight => ModelPhysics::FourStraight(FourCableEvaluator::new(robot, motion).expect("a validated four-cable rig")),
            RigModel::ManyStraight => ModelPhysics::ManyStraight(ManyCableEvaluator {
                rig: Rig::new(robot.pulleys.clone(), robot.cable_min(), robot.cable_max()).expect("a validated rig"),
                forces,
                inertial: robot.mass * motion.acceleration,
                wind,
            }),
            RigModel::FourHeavy => ModelPhysics::FourHeavy(super::sagging::SagEvaluator::new(robot, motion)),
        };
        PoseEvaluator { forces: forces.map(V3::from), inertial: robot.mass * motion.acceleration, wind, physics }
    }

    /// The four-straight-cable physics, for such a rig.
    pub fn four(&self) -> Option<&FourCableEvaluator> {
        match &self.physics {
            ModelPhysics::FourStraight(four) => Some(four),
            _ => None,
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
    /// cable count ([`FourCableEvaluator::margins`] for four cables).
    /// With heavy cables each case's margin is the sagging model's
    /// ([`super::sagging::SagPose::margin`]), not the straight cables'.
    pub fn margins_at(&self, x: DVec3) -> [f64; 7] {
        match &self.physics {
            ModelPhysics::FourHeavy(sag) => {
                let pose = sag.pose(x);
                std::array::from_fn(|c| pose.margin(sag.forces[c]))
            }
            ModelPhysics::ManyStraight(many) => many.margins(x),
            ModelPhysics::FourStraight(four) => four.margins::<f64>(x.into()),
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

    /// Capability, isotropy and the acceleration set at one pose
    /// ([`FourCableEvaluator::beyond`]), for straight cables of any count;
    /// `None` for heavy cables, whose force set is not the zonotope these
    /// need ([`RigModel::refusal`]).
    pub fn beyond_at(&self, x: DVec3, set_offsets: &[V3<f64>]) -> Option<Beyond<f64>> {
        match &self.physics {
            ModelPhysics::ManyStraight(many) => Some(many.beyond(x, set_offsets)),
            ModelPhysics::FourStraight(four) => Some(four.beyond::<f64>(x.into(), set_offsets)),
            ModelPhysics::FourHeavy(_) => None,
        }
    }

    /// Feasibility bitmask of pose `x` (bit layout of [`LoadCase`]).
    #[inline(always)]
    pub fn mask(&self, x: DVec3) -> u8 {
        match &self.physics {
            ModelPhysics::FourHeavy(sag) => sag.mask(x),
            ModelPhysics::ManyStraight(many) => many.mask(x),
            ModelPhysics::FourStraight(four) => {
                let f = four.feasibility::<f64>(x.into());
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

    /// Bitmasks of `N` poses at once, one per lane, for any model (heavy
    /// cables decide each lane's pose in turn).
    #[inline(always)]
    pub fn lane_masks<const N: usize, T: LaneVector<N>>(&self, x: V3<T>) -> [u8; N] {
        match &self.physics {
            ModelPhysics::ManyStraight(many) => many.lane_masks::<N, T>(x),
            ModelPhysics::FourStraight(four) => four.lane_masks::<N, T>(x),
            ModelPhysics::FourHeavy(sag) => {
                let (xs, ys, zs) = (T::lanes(x.x), T::lanes(x.y), T::lanes(x.z));
                std::array::from_fn(|l| sag.mask(DVec3::new(xs[l], ys[l], zs[l])))
            }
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
            ModelPhysics::FourHeavy(sag) => sag.winch(x, axis),
            ModelPhysics::ManyStraight(many) => many.winch(x, axis, set_offsets, wind_directions()),
            ModelPhysics::FourStraight(four) => four.winch(x, axis, set_offsets),
        }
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
        match &self.physics {
            ModelPhysics::ManyStraight(many) => many.binding_wind(x, case),
            ModelPhysics::FourStraight(four) => four.binding_wind(x, case),
            // Wind is refused with heavy cables (RigModel::refusal).
            ModelPhysics::FourHeavy(_) => DVec3::ZERO,
        }
    }
}
