//! The top surface of a workspace (paper Fig. 3b): over each (x, y) column
//! of the grid, the highest height at which the pose is in the workspace.

use glam::DVec3;
use rayon::prelude::*;

use super::{Ray, Workspace};
use crate::config::Scenario;
use crate::geometry::Grid;
use crate::physics::PoseEvaluator;

/// The top of a workspace above one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnTop {
    /// Height of the highest grid node in the workspace, m.
    pub voxel_m: f64,
    /// The boundary above it, by bisection to [`TOLERANCE_M`], m (equal to
    /// `voxel_m` when that node is the grid's top).
    pub refined_m: f64,
}

/// The top of `ws` above (x, y): scan the grid's heights z0 + k·s from the
/// top down for the first node in the workspace, then bisect up the column
/// between it and the node above. `None` when the column holds no such node.
pub fn column_top(eval: &PoseEvaluator, ws: Workspace, grid: &Grid, x: f64, y: f64) -> Option<ColumnTop> {
    let column = Ray { origin: DVec3::new(x, y, 0.0), dir: DVec3::Z };
    column_top_over(eval, ws, grid, x, y, |k| ws.at(eval, column.at(grid.origin.z + k as f64 * grid.spacing)))
}

/// [`column_top`] over column (i, j) of `grid` with `masks`, the f64 CPU
/// backend's bitmask of it (whose bits are `eval.mask` at the nodes): the
/// scan reads the bits, only the bisection evaluates new poses.
pub fn column_top_in(eval: &PoseEvaluator, ws: Workspace, grid: &Grid, masks: &[u8], i: usize, j: usize) -> Option<ColumnTop> {
    let p = grid.node(i, j, 0);
    column_top_over(eval, ws, grid, p.x, p.y, |k| ws.contains(masks[grid.index(i, j, k)]))
}

/// The scan of [`column_top`] with `node_inside(k)` deciding the grid's own
/// node k of the column.
fn column_top_over(eval: &PoseEvaluator, ws: Workspace, grid: &Grid, x: f64, y: f64, node_inside: impl Fn(usize) -> bool) -> Option<ColumnTop> {
    let column = Ray { origin: DVec3::new(x, y, 0.0), dir: DVec3::Z };
    let height = |k: usize| grid.origin.z + k as f64 * grid.spacing;
    let top = (0..grid.nz).rev().find(|&k| node_inside(k))?;
    let voxel = height(top);
    let refined = if top + 1 < grid.nz { column.bisect(|p| ws.at(eval, p), voxel, height(top + 1)) } else { voxel };
    Some(ColumnTop { voxel_m: voxel, refined_m: refined })
}

/// Top surfaces over the grid's (x, y) columns, row-major (j, i); NaN where a
/// column holds none of the workspace.
#[derive(Debug, Clone, PartialEq)]
pub struct TopSurface {
    pub grid: Grid,
    pub dynamic: Vec<ColumnTopOrNone>,
    pub static_: Vec<ColumnTopOrNone>,
}

pub type ColumnTopOrNone = Option<ColumnTop>;

impl TopSurface {
    pub fn compute(scenario: &Scenario) -> TopSurface {
        Self::compute_from(scenario, None)
    }

    /// [`Self::compute`], reading the grid's nodes from `known`, the f64 CPU
    /// backend's bitmask of the scenario's grid (the same bits, without
    /// evaluating them again).
    pub fn compute_from(scenario: &Scenario, known: Option<&[u8]>) -> TopSurface {
        let grid = scenario.grid;
        let known = known.filter(|m| m.len() == grid.len());
        let eval = PoseEvaluator::new(&scenario.robot, &scenario.motion);
        let columns = |ws: Workspace| -> Vec<ColumnTopOrNone> {
            (0..grid.nx * grid.ny)
                .into_par_iter()
                .map(|n| match known {
                    Some(masks) => column_top_in(&eval, ws, &grid, masks, n % grid.nx, n / grid.nx),
                    None => {
                        let p = grid.position(n);
                        column_top(&eval, ws, &grid, p.x, p.y)
                    }
                })
                .collect()
        };
        TopSurface { grid, dynamic: columns(Workspace::Dynamic), static_: columns(Workspace::Static) }
    }

    pub fn of(&self, ws: Workspace) -> &[ColumnTopOrNone] {
        match ws {
            Workspace::Dynamic => &self.dynamic,
            Workspace::Static => &self.static_,
        }
    }

    /// Refined heights as f32 (NaN where empty), for rendering.
    pub fn heights(&self, ws: Workspace) -> Vec<f32> {
        self.of(ws).iter().map(|c| c.map_or(f32::NAN, |c| c.refined_m as f32)).collect()
    }

    /// Static minus dynamic top height (NaN where either is empty), m.
    pub fn difference(&self) -> Vec<f32> {
        self.static_
            .iter()
            .zip(&self.dynamic)
            .map(|(s, d)| match (s, d) {
                (Some(s), Some(d)) => (s.refined_m - d.refined_m) as f32,
                _ => f32::NAN,
            })
            .collect()
    }

    /// CSV: one row per column.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("i,j,x_m,y_m,top_dynamic_m,top_dynamic_voxel_m,top_static_m,top_static_voxel_m\n");
        let f = |c: &ColumnTopOrNone| c.map_or((String::new(), String::new()), |c| (format!("{:.6}", c.refined_m), format!("{}", c.voxel_m)));
        for n in 0..self.grid.nx * self.grid.ny {
            let (i, j, _) = self.grid.ijk(n);
            let p = self.grid.position(n);
            let (d, dv) = f(&self.dynamic[n]);
            let (s, sv) = f(&self.static_[n]);
            out.push_str(&format!("{i},{j},{},{},{d},{dv},{s},{sv}\n", p.x, p.y));
        }
        out
    }
}
