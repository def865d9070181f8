//! How a grid is cut into slabs for the GPU kernels, and each slab's
//! dispatch: the same cut and the same parameter-block fields (`first_j`,
//! `first_k`, `points`, `groups_x`, read by `shaders/prelude.wgsl`) for
//! every kernel.

use super::twin::WORKGROUP;
use crate::error::{Error, Result};
use crate::geometry::Grid;

/// Default largest slab, nodes: 64 MiB of margin or 16 MiB of masks per
/// buffer, and enough slabs on big grids for a useful progress bar.
pub const DEFAULT_SLAB_POINTS: u64 = 1 << 24;

/// How a grid is cut into slabs of whole rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SlabPlan {
    pub rows: u64,
    pub rows_per_slab: u64,
    pub slabs: u64,
    /// Nodes in a full slab.
    pub slab_points: u64,
}

/// Plan slabs for `grid` under the device `limits`.
pub fn plan_slabs(grid: &Grid, limits: &wgpu::Limits, wide_outputs: bool, max_slab_points: Option<u64>) -> Result<SlabPlan> {
    let nx = grid.nx as u64;
    let rows = (grid.ny * grid.nz) as u64;
    if rows > u32::MAX as u64 {
        return Err(Error::BeyondGpu(format!("the GPU backend indexes rows with 32 bits; this grid has {rows} rows (ny·nz)")));
    }
    // Masks take ~1 byte per node (4 per word); margins, capability and aux
    // words 4 (each its own buffer).
    let bytes_per_point = if wide_outputs { 4 } else { 1 };
    let buffer_limit = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
    let by_buffers = buffer_limit / bytes_per_point;
    let max_groups = limits.max_compute_workgroups_per_dimension as u64;
    let by_dispatch = max_groups * max_groups * WORKGROUP as u64;
    // The shader's index arithmetic is exact below 2^24 nodes per slab.
    let cap = [DEFAULT_SLAB_POINTS, by_buffers, by_dispatch, 1 << 24, max_slab_points.unwrap_or(u64::MAX)]
        .into_iter()
        .min()
        .unwrap_or(DEFAULT_SLAB_POINTS)
        // Keep whole words of packed masks.
        & !3;
    if nx > cap {
        return Err(Error::BeyondGpu(format!(
            "a grid row of {nx} nodes exceeds the GPU backend's slab of at most {cap} nodes (its index arithmetic stops at 2^24 nodes, device buffers at {buffer_limit} bytes); use fewer nodes along x, or --backend cpu"
        )));
    }
    let rows_per_slab = (cap / nx).max(1);
    let slabs = rows.div_ceil(rows_per_slab).max(1);
    Ok(SlabPlan { rows, rows_per_slab, slabs, slab_points: rows_per_slab * nx })
}

/// Where one slab of a [`SlabPlan`] lies and how it is dispatched (both
/// kernels cut the grid the same way).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SlabCut {
    pub first_row: u64,
    /// Grid index of the slab's first node (its first row · nx).
    pub first_node: u64,
    pub points: u64,
    /// The `dispatch_workgroups(x, y, 1)` counts of [`WORKGROUP`]-wide groups.
    pub workgroups: [u32; 2],
}

/// `plan`'s slabs in order on a device with at most `max_groups`
/// workgroups per dimension. A grid with no nodes has none.
pub fn slab_cuts(plan: &SlabPlan, nx: u64, max_groups: u64) -> Vec<SlabCut> {
    if plan.rows == 0 || nx == 0 {
        return Vec::new();
    }
    (0..plan.slabs)
        .map(|slab| {
            let first_row = slab * plan.rows_per_slab;
            let rows = plan.rows_per_slab.min(plan.rows - first_row);
            let points = rows * nx;
            let groups = points.div_ceil(WORKGROUP as u64);
            let groups_x = groups.min(max_groups);
            let groups_y = groups.div_ceil(groups_x);
            SlabCut { first_row, first_node: first_row * nx, points, workgroups: [groups_x as u32, groups_y as u32] }
        })
        .collect()
}

/// A kernel's parameter block as slabs see it: the whole-grid block with
/// one slab's fields filled in.
pub trait SlabParams: bytemuck::Pod {
    /// The slab starting at grid row `first_row` (= j + ny·k), of `points`
    /// nodes in `groups_x` workgroups a dispatch row.
    fn for_slab(&self, first_row: u64, points: u32, groups_x: u32) -> Self;
    /// The slab's node count.
    fn points(&self) -> u32;
}

/// [`SlabParams`] for a block with the fields `ny`, `first_j`, `first_k`,
/// `points` and `groups_x` (all u32).
macro_rules! slab_params {
    ($($t:ty),*) => {$(
        impl $crate::backend::gpu::slab::SlabParams for $t {
            fn for_slab(&self, first_row: u64, points: u32, groups_x: u32) -> Self {
                let ny = self.ny as u64;
                Self { first_j: (first_row % ny) as u32, first_k: (first_row / ny) as u32, points, groups_x, ..*self }
            }
            fn points(&self) -> u32 {
                self.points
            }
        }
    )*};
}
pub(crate) use slab_params;

/// One slab's dispatch: what the shader gets besides the run's other
/// bindings and override constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dispatch<P> {
    /// Grid index of the slab's first node (its first row · nx).
    pub first_node: u64,
    /// Binding 0 for the slab (`params.points` nodes from `first_node`).
    pub params: P,
    /// The `dispatch_workgroups(x, y, 1)` counts: x at most `max_groups`,
    /// y as many rows of them as the slab needs.
    pub workgroups: [u32; 2],
}

/// The dispatches of `plan`'s slabs in order, from the whole-grid
/// parameters `base`, on a device with at most `max_groups` workgroups per
/// dimension. A grid with no nodes has none.
pub fn dispatches<P: SlabParams>(plan: &SlabPlan, nx: u64, base: &P, max_groups: u64) -> Vec<Dispatch<P>> {
    slab_cuts(plan, nx, max_groups)
        .into_iter()
        .map(|c| Dispatch { first_node: c.first_node, params: base.for_slab(c.first_row, c.points as u32, c.workgroups[0]), workgroups: c.workgroups })
        .collect()
}
