//! All seven load cases at one pose, sharing the per-pose work (unit vectors,
//! null vector, pseudo-inverse). This is the inner loop of the CPU backend.

use glam::DVec3;

use super::dynamics::required_force;
use super::structure::{StructureMatrix, is_full_rank};
use super::tensions::{lambda_interval, particular_tensions};
use super::zonotope::Zonotope;
use crate::geometry::{Motion, Robot};
use crate::load::LoadCase;

/// Per-robot constants for evaluating many poses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseEvaluator {
    pub pulleys: [DVec3; 4],
    pub tension_min: f64,
    pub tension_max: f64,
    /// Required cable force f (eq. 4) of each load case, in bit order.
    pub forces: [DVec3; 7],
}

impl PoseEvaluator {
    pub fn new(robot: &Robot, motion: &Motion) -> Self {
        PoseEvaluator {
            pulleys: robot.pulleys,
            tension_min: robot.tension_min,
            tension_max: robot.tension_max,
            forces: LoadCase::ALL.map(|c| required_force(robot, c.acceleration(motion.acceleration))),
        }
    }

    /// Feasibility bitmask of pose `x` (bit layout of [`LoadCase`]) by the
    /// λ-interval method (eqs. 5–6). Bit-identical to [`super::tensions::solve`]
    /// for each case's acceleration, since it calls the same functions.
    #[inline(always)]
    pub fn mask(&self, x: DVec3) -> u8 {
        let (j, defined) = StructureMatrix::at_unchecked(&self.pulleys, x);
        let n = j.null_vector();
        let pinv = j.pseudo_inverse();
        let mut mask = 0u8;
        for (bit, force) in self.forces.iter().enumerate() {
            let t_d = particular_tensions(&pinv, *force);
            let feasible = lambda_interval(&t_d, &n, self.tension_min, self.tension_max).is_feasible();
            mask |= (feasible as u8) << bit;
        }
        let valid = defined & is_full_rank(&n);
        mask & (0u8.wrapping_sub(valid as u8))
    }

    /// Capacity margin of each load case at `x` by the hyperplane-shifting
    /// test (section 2), N, in bit order; `-inf` where J is degenerate.
    #[inline(always)]
    pub fn margins(&self, x: DVec3) -> [f64; 7] {
        let (j, defined) = StructureMatrix::at_unchecked(&self.pulleys, x);
        let z = Zonotope::new(&j, self.tension_min, self.tension_max);
        self.forces.map(|f| if defined { z.margin(f) } else { f64::NEG_INFINITY })
    }

    /// Feasibility bitmask of `x` by the hyperplane-shifting test: the second,
    /// independent implementation of [`Self::mask`].
    pub fn mask_by_facets(&self, x: DVec3) -> u8 {
        self.margins(x).iter().enumerate().fold(0u8, |m, (bit, d)| m | (((*d >= 0.0) as u8) << bit))
    }
}
