//! The CPU backend: the f64 reference, one rayon task per grid row.
//!
//! The row loop calls [`PoseEvaluator::mask`], which is branch-free, so the
//! compiler vectorises it across poses. The loop is compiled three times
//! (baseline x86-64, AVX2+FMA, AVX-512) and the best one the processor has is
//! picked at run time. Rust never contracts a·b + c into an FMA on its own,
//! so all three produce identical bits.

use indicatif::ProgressBar;
use rayon::prelude::*;

use crate::config::Scenario;
use crate::error::Result;
use crate::geometry::Grid;
use crate::physics::PoseEvaluator;
use crate::volume::WorkspaceVolume;

/// Evaluate the scenario's grid into a bitmask volume on the current rayon
/// pool (all cores unless called inside `ThreadPool::install`).
pub fn evaluate(scenario: &Scenario, progress: &ProgressBar) -> Result<WorkspaceVolume> {
    let mut volume = WorkspaceVolume::zeroed(scenario.grid)?;
    let eval = PoseEvaluator::new(&scenario.robot, &scenario.motion);
    fill(&eval, &scenario.grid, &mut volume.data, progress);
    Ok(volume)
}

/// Fill `out` (one byte per node of `grid`, C order) with feasibility masks.
pub fn fill(eval: &PoseEvaluator, grid: &Grid, out: &mut [u8], progress: &ProgressBar) {
    assert_eq!(out.len(), grid.len());
    if grid.is_empty() {
        return;
    }
    let rows_per_tick = (grid.ny * grid.nz / 200).max(1);
    progress.set_length((grid.ny * grid.nz) as u64);
    out.par_chunks_mut(grid.nx).with_min_len(4).enumerate().for_each(|(row, line)| {
        let (j, k) = (row % grid.ny, row / grid.ny);
        fill_row(eval, grid, j, k, line);
        if row % rows_per_tick == 0 {
            progress.inc(rows_per_tick as u64);
        }
    });
    progress.set_position(progress.length().unwrap_or(0));
}

/// The instruction set the row kernel runs with on this processor.
pub fn simd_level() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("avx512dq") {
            return "avx512";
        }
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return "avx2";
        }
    }
    "baseline"
}

/// Backend description for summary.json.
pub fn describe() -> String {
    format!("cpu (f64, {} threads, {})", rayon::current_num_threads(), simd_level())
}

fn fill_row(eval: &PoseEvaluator, grid: &Grid, j: usize, k: usize, out: &mut [u8]) {
    #[cfg(target_arch = "x86_64")]
    {
        match simd_level() {
            // SAFETY: the processor supports the features these were compiled for.
            "avx512" => return unsafe { fill_row_avx512(eval, grid, j, k, out) },
            "avx2" => return unsafe { fill_row_avx2(eval, grid, j, k, out) },
            _ => {}
        }
    }
    fill_row_generic(eval, grid, j, k, out)
}

#[inline(always)]
fn fill_row_generic(eval: &PoseEvaluator, grid: &Grid, j: usize, k: usize, out: &mut [u8]) {
    for (i, m) in out.iter_mut().enumerate() {
        *m = eval.mask(grid.node(i, j, k));
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn fill_row_avx2(eval: &PoseEvaluator, grid: &Grid, j: usize, k: usize, out: &mut [u8]) {
    fill_row_generic(eval, grid, j, k, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
unsafe fn fill_row_avx512(eval: &PoseEvaluator, grid: &Grid, j: usize, k: usize, out: &mut [u8]) {
    fill_row_generic(eval, grid, j, k, out)
}
