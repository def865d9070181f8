//! The paper's section 3 as data: the top surface of the workspace (Fig. 3b),
//! the transversals along the median and diagonal planes with their cable
//! lengths and tensions (Figs. 3c, 4, 5), and the ground footprint versus
//! mast height (Fig. 6). Everything here is f64 on the CPU: sub-voxel
//! heights and lengths come from bisection on the feasibility condition of
//! [`crate::physics::PoseEvaluator`]. Images of these sections are in
//! [`crate::render`].

pub mod coverage;
pub mod footprint;
pub mod top_surface;
pub mod transversal;

use glam::DVec3;

use crate::load::{DYNAMIC_WORKSPACE, STATIC_BIT, in_dynamic};
use crate::physics::PoseEvaluator;

/// Which workspace a section is taken of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Workspace {
    /// Bit 0: the platform can hover.
    Static,
    /// Bits 0–6: it can also accelerate at a along ±x, ±y, ±z.
    Dynamic,
}

impl Workspace {
    pub const BOTH: [Workspace; 2] = [Workspace::Dynamic, Workspace::Static];

    /// Whether a voxel's bitmask is in this workspace.
    #[inline]
    pub fn contains(self, mask: u8) -> bool {
        match self {
            Workspace::Static => mask & STATIC_BIT != 0,
            Workspace::Dynamic => in_dynamic(mask),
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Workspace::Static => "static",
            Workspace::Dynamic => "dynamic",
        }
    }

    /// The load cases a pose must hold to be in this workspace.
    pub fn cases(self) -> u8 {
        match self {
            Workspace::Static => STATIC_BIT,
            Workspace::Dynamic => DYNAMIC_WORKSPACE,
        }
    }

    /// Whether pose `x` is in this workspace (f64 reference): its
    /// [`Self::cases`] only are decided.
    #[inline]
    pub fn at(self, eval: &PoseEvaluator, x: DVec3) -> bool {
        eval.holds_all(x, self.cases())
    }
}

/// A straight line of poses, `origin + t·dir` (t in m along the unit vector
/// `dir`): the lines along which sections find the workspace's boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    pub origin: DVec3,
    pub dir: DVec3,
}

impl Ray {
    /// The pose at parameter `t`.
    #[inline]
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + self.dir * t
    }

    /// The boundary of `inside` between `t_in` (inside) and `t_out`
    /// (outside), by bisection of t until the two are within
    /// [`TOLERANCE_M`] (or after 64 halvings): the last t inside.
    pub fn bisect(&self, inside: impl Fn(DVec3) -> bool, mut t_in: f64, mut t_out: f64) -> f64 {
        for _ in 0..64 {
            if (t_in - t_out).abs() <= TOLERANCE_M {
                break;
            }
            let mid = 0.5 * (t_in + t_out);
            if inside(self.at(mid)) { t_in = mid } else { t_out = mid }
        }
        t_in
    }

    /// How far `inside` holds walking from t = `from` towards larger t: in
    /// steps of `step` to the first pose outside, then [`Self::bisect`] back
    /// to the boundary; `reach` when it holds that far; `None` when the
    /// start `at(from)` is outside.
    pub fn exit(&self, inside: impl Fn(DVec3) -> bool, from: f64, reach: f64, step: f64) -> Option<f64> {
        if !inside(self.at(from)) {
            return None;
        }
        let mut s = 0.0;
        while s < reach {
            let next = (s + step).min(reach);
            if !inside(self.at(from + next)) {
                return Some(self.bisect(&inside, from + s, from + next) - from);
            }
            s = next;
        }
        Some(reach)
    }
}

/// Sub-voxel tolerance of every bisection, m.
pub const TOLERANCE_M: f64 = 1e-6;
