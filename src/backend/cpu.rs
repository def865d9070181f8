//! The CPU backend: the f64 reference, one rayon task per grid row.
//!
//! The row loop evaluates [`LANES`] poses at a time through
//! [`PoseEvaluator::lane_masks`], the same branch-free code as the scalar
//! reference on several lanes, which the compiler maps to vector registers. The loop is compiled three times
//! (baseline x86-64, AVX2+FMA, AVX-512) and the best one the processor has is
//! picked at run time. Rust never contracts a·b + c into an FMA on its own,
//! so all three produce identical bits.

use crate::progress::Progress;
use rayon::prelude::*;

use crate::config::Scenario;
use crate::error::Result;
use crate::geometry::Grid;
#[cfg(target_arch = "x86_64")]
use crate::physics::simd::{F64x4, F64x8};
use crate::backend::EvalOptions;
use crate::load::ISOTROPIC_BIT;
use crate::physics::pose::{all_set_offsets, set_offsets};
use crate::physics::{F64xN, LANES, LaneVector, PoseEvaluator, RigModel, V3};
use crate::volume::{NodeMaps, WorkspaceVolume, allocate_zeroed};

/// Evaluate the scenario's grid into a bitmask volume on the current rayon
/// pool (all cores unless called inside `ThreadPool::install`).
pub fn evaluate(scenario: &Scenario, progress: &dyn Progress) -> Result<WorkspaceVolume> {
    let mut volume = WorkspaceVolume::zeroed(scenario.grid)?;
    let eval = PoseEvaluator::new(&scenario.robot, &scenario.motion);
    fill(&eval, &scenario.grid, &mut volume.data, progress);
    Ok(volume)
}

/// The per-node maps `options` asks for (f64, one scalar pass), with the
/// isotropic bit (bit 7) set in `volume` when asked for. The
/// acceleration-set volume comes whenever the scenario has a set. Winch
/// sizing is [`winch`].
pub fn maps(scenario: &Scenario, options: &EvalOptions, volume: &mut WorkspaceVolume, progress: &dyn Progress) -> Result<NodeMaps> {
    maps_with_set(scenario, options, &set_offsets(&scenario.robot, &scenario.motion), volume, progress)
}

/// [`maps`] with the set's offset forces (its hull's, [`set_offsets`])
/// already computed.
pub fn maps_with_set(scenario: &Scenario, options: &EvalOptions, offsets: &[V3<f64>], volume: &mut WorkspaceVolume, progress: &dyn Progress) -> Result<NodeMaps> {
    let grid = scenario.grid;
    let with_set = !offsets.is_empty();
    let wanted = |on: bool| on && !grid.is_empty();
    let model = scenario.robot.model();
    let mut maps = NodeMaps {
        margin: if wanted(options.margin) { Some(allocate_zeroed::<f32>(grid.len())?) } else { None },
        capability: if wanted(options.capability) { Some(allocate_zeroed::<f32>(grid.len())?) } else { None },
        // The limit code has room for four cables; other rigs take 32 bits
        // (heavy cables have no capability map: the plan refuses it).
        limit: if wanted(options.capability) && model == RigModel::FourStraight { Some(allocate_zeroed::<u8>(grid.len())?) } else { None },
        cables_at_limits: if wanted(options.capability) && model == RigModel::ManyStraight { Some(allocate_zeroed::<u32>(grid.len())?) } else { None },
        set: if wanted(with_set) { Some(allocate_zeroed::<u8>(grid.len())?) } else { None },
        winch: None,
    };
    if !(options.margin || options.isotropic || options.capability || with_set) || grid.is_empty() {
        return Ok(maps);
    }
    let eval = PoseEvaluator::new(&scenario.robot, &scenario.motion);
    let mass = scenario.robot.mass;
    let rows = split_rows(&mut volume.data, &mut maps, grid.nx);
    progress.set_length(rows.len() as u64);
    progress.set_position(0);
    progress.set_message("maps");
    rows.into_par_iter().with_min_len(4).enumerate().for_each(|(row, mut out)| {
        let (j, k) = (row % grid.ny, row / grid.ny);
        for i in 0..grid.nx {
            let x = grid.node(i, j, k);
            if let Some(m) = out.margin.as_deref_mut() {
                let margins = eval.margins_at(x);
                m[i] = margins[1..].iter().fold(f64::INFINITY, |acc, &d| if d < acc { d } else { acc }) as f32;
            }
            if (options.isotropic || options.capability || with_set)
                && let Some(b) = eval.beyond_at(x, offsets)
            {
                if options.isotropic && b.isotropic {
                    out.mask[i] |= ISOTROPIC_BIT;
                }
                if let Some(c) = out.capability.as_deref_mut() {
                    c[i] = (b.capability.margin / mass) as f32;
                }
                if let Some(l) = out.limit.as_deref_mut() {
                    l[i] = b.capability.code as u8;
                }
                if let Some(l) = out.cables_at_limits.as_deref_mut() {
                    l[i] = b.capability.code as u32;
                }
                if let Some(s) = out.set.as_deref_mut() {
                    s[i] = b.in_set as u8;
                }
            }
        }
        progress.inc(1);
    });
    Ok(maps)
}

/// One grid row of the bitmask and of each map.
struct RowOut<'a> {
    mask: &'a mut [u8],
    margin: Option<&'a mut [f32]>,
    capability: Option<&'a mut [f32]>,
    limit: Option<&'a mut [u8]>,
    cables_at_limits: Option<&'a mut [u32]>,
    set: Option<&'a mut [u8]>,
}

fn split_rows<'a>(mask: &'a mut [u8], maps: &'a mut NodeMaps, nx: usize) -> Vec<RowOut<'a>> {
    fn rows<T>(v: &mut Option<Vec<T>>, nx: usize, n: usize) -> Vec<Option<&mut [T]>> {
        match v {
            Some(v) => v.chunks_mut(nx).map(Some).collect(),
            None => (0..n).map(|_| None).collect(),
        }
    }
    let n = mask.len() / nx.max(1);
    let mut margin = rows(&mut maps.margin, nx, n).into_iter();
    let mut capability = rows(&mut maps.capability, nx, n).into_iter();
    let mut limit = rows(&mut maps.limit, nx, n).into_iter();
    let mut cables_at_limits = rows(&mut maps.cables_at_limits, nx, n).into_iter();
    let mut set = rows(&mut maps.set, nx, n).into_iter();
    mask.chunks_mut(nx.max(1))
        .map(|m| RowOut {
            mask: m,
            margin: margin.next().flatten(),
            capability: capability.next().flatten(),
            limit: limit.next().flatten(),
            cables_at_limits: cables_at_limits.next().flatten(),
            set: set.next().flatten(),
        })
        .collect()
}

/// Winch sizing of every node: the largest minimum-2-norm tension any cable
/// needs over the seven load cases and the acceleration set, N (NaN where
/// one of them is infeasible), f64 rounded to f32 for output.
pub fn winch(scenario: &Scenario, cases: crate::backend::WinchCases, progress: &dyn Progress) -> Result<Vec<f32>> {
    let grid = scenario.grid;
    let mut out = allocate_zeroed::<f32>(grid.len())?;
    let eval = PoseEvaluator::new(&scenario.robot, &scenario.motion);
    let offsets = if cases.set() { all_set_offsets(&scenario.robot, &scenario.motion) } else { Vec::new() };
    progress.set_length((grid.ny * grid.nz) as u64);
    progress.set_position(0);
    progress.set_message("winch");
    out.par_chunks_mut(grid.nx.max(1)).with_min_len(4).enumerate().for_each(|(row, line)| {
        let (j, k) = (row % grid.ny, row / grid.ny);
        for (i, w) in line.iter_mut().enumerate() {
            *w = eval.winch(grid.node(i, j, k), cases.axis(), &offsets).map_or(f32::NAN, |(t, _)| t as f32);
        }
        progress.inc(1);
    });
    Ok(out)
}

/// Fill `out` (one byte per node of `grid`, C order) with feasibility masks.
pub fn fill(eval: &PoseEvaluator, grid: &Grid, out: &mut [u8], progress: &dyn Progress) {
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

/// The instruction set the row kernel runs with on this processor
/// (`CABLESPACE_SIMD=baseline|avx2` lowers it, for benchmarks).
pub fn simd_level() -> &'static str {
    static LEVEL: std::sync::OnceLock<&'static str> = std::sync::OnceLock::new();
    LEVEL.get_or_init(|| {
        let best = detected_simd_level();
        match std::env::var("CABLESPACE_SIMD").as_deref() {
            Ok("baseline") => "baseline",
            Ok("avx2") if best == "avx512" => "avx2",
            _ => best,
        }
    })
}

/// The best instruction set the processor offers the row kernel.
pub fn detected_simd_level() -> &'static str {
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
    if let Some(sag) = eval.sag() {
        // Heavy cables: one pose at a time (a branch and bound per case).
        for (i, m) in out.iter_mut().enumerate() {
            *m = sag.mask(grid.node(i, j, k));
        }
        return;
    }
    #[cfg(target_arch = "x86_64")]
    {
        match simd_level() {
            // SAFETY: the processor supports the features these were compiled for.
            "avx512" => return unsafe { fill_row_avx512(eval, grid, j, k, out) },
            "avx2" => return unsafe { fill_row_avx2(eval, grid, j, k, out) },
            _ => {}
        }
    }
    fill_row_lanes::<LANES, F64xN>(eval, grid, j, k, out)
}

/// `N` poses per step along the row; the tail is padded with the row's
/// last node and its extra results dropped.
#[inline(always)]
fn fill_row_lanes<const N: usize, T: LaneVector<N>>(eval: &PoseEvaluator, grid: &Grid, j: usize, k: usize, out: &mut [u8]) {
    let start = grid.node(0, j, k);
    let (y, z) = (T::splat(start.y), T::splat(start.z));
    let last = out.len() - 1;
    for (chunk_index, chunk) in out.chunks_mut(N).enumerate() {
        let i0 = chunk_index * N;
        // Same arithmetic as Grid::node, lane by lane, so positions are bit-identical.
        let mut xs = [0.0; N];
        for (l, x) in xs.iter_mut().enumerate() {
            *x = grid.node((i0 + l).min(last), j, k).x;
        }
        let masks = eval.lane_masks::<N, T>(V3::new(T::from_lanes(xs), y, z));
        chunk.copy_from_slice(&masks[..chunk.len()]);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn fill_row_avx2(eval: &PoseEvaluator, grid: &Grid, j: usize, k: usize, out: &mut [u8]) {
    fill_row_lanes::<4, F64x4>(eval, grid, j, k, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
unsafe fn fill_row_avx512(eval: &PoseEvaluator, grid: &Grid, j: usize, k: usize, out: &mut [u8]) {
    fill_row_lanes::<8, F64x8>(eval, grid, j, k, out)
}
