//! The paper's section 3 as data: the top surface of the workspace (Fig. 3b),
//! the transversals along the median and diagonal planes with their cable
//! lengths and tensions (Figs. 3c, 4, 5), and the ground footprint versus
//! mast height (Fig. 6). Everything here is f64 on the CPU: sub-voxel
//! heights and lengths come from bisection on the feasibility condition of
//! [`crate::physics::PoseEvaluator`]. Images of these sections are in
//! [`crate::render`].

pub mod footprint;
pub mod top_surface;
pub mod transversal;

use glam::DVec3;

use crate::load::{DYNAMIC_MASK, STATIC_BIT};
use crate::physics::PoseEvaluator;

/// Which workspace a section is taken of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Workspace {
    /// Bit 0: the platform can hover.
    Static,
    /// Bits 1–6: it can also accelerate at a along ±x, ±y, ±z.
    Dynamic,
}

impl Workspace {
    pub const BOTH: [Workspace; 2] = [Workspace::Dynamic, Workspace::Static];

    /// Whether a voxel's bitmask is in this workspace.
    #[inline]
    pub fn contains(self, mask: u8) -> bool {
        match self {
            Workspace::Static => mask & STATIC_BIT != 0,
            Workspace::Dynamic => mask & DYNAMIC_MASK == DYNAMIC_MASK,
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Workspace::Static => "static",
            Workspace::Dynamic => "dynamic",
        }
    }

    /// Whether pose `x` is in this workspace (f64 reference).
    #[inline]
    pub fn at(self, eval: &PoseEvaluator, x: DVec3) -> bool {
        self.contains(eval.mask(x))
    }
}

/// Bisect between a point `inside` and a point `outside` the workspace along
/// the segment joining them; returns the last inside point once the two are
/// within `tolerance` m (or after 64 halvings).
pub fn bisect(eval: &PoseEvaluator, ws: Workspace, mut inside: DVec3, mut outside: DVec3, tolerance: f64) -> DVec3 {
    for _ in 0..64 {
        if inside.distance(outside) <= tolerance {
            break;
        }
        let mid = (inside + outside) * 0.5;
        if ws.at(eval, mid) { inside = mid } else { outside = mid }
    }
    inside
}

/// Sub-voxel tolerance of every bisection, m.
pub const TOLERANCE_M: f64 = 1e-6;
