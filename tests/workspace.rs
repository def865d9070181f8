//! Whole-volume checks of the CPU backend on Table 1: symmetry, the SIMD
//! row kernel against a plain loop, and the paper's volume ratio.

mod common;

use cablespace::backend::cpu;
use cablespace::geometry::Grid;
use cablespace::load::map_mask;
use cablespace::physics::PoseEvaluator;
use cablespace::volume::WorkspaceVolume;
use common::*;
use glam::DVec3;
use indicatif::ProgressBar;

/// Smallest |margin| over the seven load cases at node (i, j, k).
fn min_abs_margin(eval: &PoseEvaluator, grid: &Grid, i: usize, j: usize, k: usize) -> f64 {
    eval.four().unwrap().margins::<f64>(grid.node(i, j, k).into()).iter().fold(f64::INFINITY, |m, d| m.min(d.abs()))
}

#[test]
fn table1_volume_has_the_square_symmetry() {
    let s = table1(&["grid.spacing=0.5"]);
    let v = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
    let g = v.grid;
    assert_eq!((g.nx, g.ny), (101, 101));
    let eval = PoseEvaluator::new(&s.robot, &s.motion);
    let band = 1e-6 * s.robot.tension_max;
    type AxisMap = fn(DVec3) -> DVec3;
    type NodeMap = Box<dyn Fn(usize, usize) -> (usize, usize)>;
    // (name, node map (i, j) -> (i', j'), acceleration map)
    let n = g.nx - 1;
    let symmetries: [(&str, NodeMap, AxisMap); 3] = [
        ("x → −x", Box::new(move |i, j| (n - i, j)), |d| DVec3::new(-d.x, d.y, d.z)),
        ("y → −y", Box::new(move |i, j| (i, n - j)), |d| DVec3::new(d.x, -d.y, d.z)),
        ("x ↔ y", Box::new(|i, j| (j, i)), |d| DVec3::new(d.y, d.x, d.z)),
    ];
    for (name, node_map, axis_map) in symmetries {
        // Nodes whose mask the symmetry changes (e.g. +x feasible, −x not):
        // the comparison is not of a volume with itself.
        let (mut mismatches, mut moved) = (0, 0);
        for k in 0..g.nz {
            for j in 0..g.ny {
                for i in 0..g.nx {
                    let (i2, j2) = node_map(i, j);
                    let mapped = map_mask(v.get(i, j, k), axis_map);
                    moved += (mapped != v.get(i, j, k)) as usize;
                    if mapped != v.get(i2, j2, k) {
                        mismatches += 1;
                        let m = min_abs_margin(&eval, &g, i, j, k);
                        assert!(m < band, "{name}: asymmetric node ({i},{j},{k}) with margin {m} N");
                    }
                }
            }
        }
        println!("{name}: {mismatches} mismatched nodes of {} (all within |margin| < {band} N); the map changes {moved} masks", g.len());
        assert!(moved > 1000, "{name}: the symmetry changes only {moved} masks");
        assert!(mismatches * 10_000 < g.len(), "{name}: {mismatches} asymmetric nodes");
    }
    let c = v.counts();
    assert!(c.dynamic > 0 && c.static_ < g.len() as u64, "{c:?}");
}

#[test]
fn simd_row_kernel_equals_a_plain_loop() {
    // The test crate compiles PoseEvaluator::mask for baseline x86-64; the
    // backend runs its AVX2/AVX-512 copy. Bits must be identical.
    let mut rng = rng(11);
    let (mut feasible, mut total) = (0, 0);
    for _ in 0..20 {
        let (robot, motion) = random_robot(&mut rng);
        let (lo, hi) = robot.pulley_bounds();
        let spacing = (hi - lo).max_element() / 37.3;
        let grid = Grid {
            nx: 41,
            ny: 39,
            nz: (hi.z / spacing) as usize + 2,
            spacing,
            origin: DVec3::new(lo.x - spacing, lo.y, 0.0),
        };
        let eval = PoseEvaluator::new(&robot, &motion);
        let mut fast = vec![0u8; grid.len()];
        cpu::fill(&eval, &grid, &mut fast, &ProgressBar::hidden());
        let mut plain = vec![0u8; grid.len()];
        for k in 0..grid.nz {
            for j in 0..grid.ny {
                for i in 0..grid.nx {
                    plain[grid.index(i, j, k)] = eval.mask(grid.node(i, j, k));
                }
            }
        }
        assert_eq!(fast, plain, "robot {robot:?}");
        feasible += plain.iter().filter(|m| **m != 0).count();
        total += plain.len();
    }
    // The robots' grids hold feasible and infeasible nodes both.
    assert!(feasible > total / 20 && feasible < total, "{feasible} of {total} nodes feasible");
    println!("row kernel ran with {}", cpu::simd_level());
}

#[test]
fn dynamic_to_static_ratio_converges_near_the_papers_81_4_percent() {
    const PAPER: f64 = 0.814;
    let mut rows = Vec::new();
    for spacing in [1.0, 0.5, 0.25] {
        let s = table1(&[&format!("grid.spacing={spacing}")]);
        let v: WorkspaceVolume = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
        let c = v.counts();
        let ratio = c.dynamic as f64 / c.static_ as f64;
        println!("spacing {spacing} m: static {} dynamic {} ratio {:.3} %", c.static_, c.dynamic, 100.0 * ratio);
        rows.push(ratio);
    }
    // The paper does not state its grid; at 0.5 m and finer we are within
    // half a percentage point of its figure, and the ratio settles.
    for r in &rows[1..] {
        assert!((r - PAPER).abs() < 0.005, "ratio {r} vs paper {PAPER}");
    }
    assert!((rows[2] - rows[1]).abs() < (rows[1] - rows[0]).abs(), "ratio does not converge: {rows:?}");
}

#[test]
fn the_f32_gpu_formulation_matches_the_f64_reference_outside_a_thin_band() {
    // The GPU shader's CPU twin: runs without a GPU, so the f32 formulation
    // is measured on every machine.
    use cablespace::backend::gpu::twin;
    for (name, s) in [("Table 1 at 0.5 m", table1(&["grid.spacing=0.5"])), ("Table 1 at 0.37 m", table1(&["grid.spacing=0.37"]))] {
        let mask: Vec<u8> = twin::twin_volume(&s, false).iter().map(|n| n.mask).collect();
        let reference = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
        let eval = PoseEvaluator::new(&s.robot, &s.motion);
        let band = 1e-4 * s.robot.tension_max;
        let g = s.grid;
        let mut mismatched = 0;
        for k in 0..g.nz {
            for j in 0..g.ny {
                for i in 0..g.nx {
                    let n = g.index(i, j, k);
                    if mask[n] != reference.data[n] {
                        mismatched += 1;
                        let m = min_abs_margin(&eval, &g, i, j, k);
                        assert!(m < band, "{name}: f32 and f64 differ at ({i},{j},{k}) with margin {m} N");
                    }
                }
            }
        }
        println!("{name}: f32 twin vs f64 reference: {mismatched} of {} voxels differ, all within |margin| < {band} N", g.len());
        assert!(mismatched * 10_000 < g.len(), "{name}: {mismatched} voxels differ");
        let dynamic = mask.iter().filter(|m| **m & 0x7e == 0x7e).count();
        assert!(dynamic > g.len() / 4 && dynamic < g.len(), "{name}: {dynamic} dynamic voxels of {}", g.len());
    }
}
