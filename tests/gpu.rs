//! The GPU backend against the f64 CPU reference, on a real adapter (CI:
//! Mesa lavapipe on Vulkan). These tests never pass for want of an adapter:
//! without one they fail and say what to install.
//!
//! Tolerance band: voxels whose f64 capacity margin is within
//! `BAND · t_max` of zero (for any of the seven load cases) may differ,
//! since f32 rounding decides them; everywhere else the bits must match.
//! The tests print how many voxels lie in the band and how many differ.

mod common;

use cablespace::backend::cpu;
use cablespace::backend::gpu::{GpuBackend, GpuOptions, twin};
use cablespace::config::Scenario;
use cablespace::geometry::{Grid, Motion, Robot};
use cablespace::load::LoadCase;
use cablespace::physics::PoseEvaluator;
use common::*;
use glam::DVec3;
use indicatif::ProgressBar;

/// |margin| < BAND · t_max is "on the boundary" for f32.
const BAND: f64 = 1e-4;

/// The adapter the tests run on. `CABLESPACE_TEST_GPU_BACKEND` names the
/// wgpu backend they must get (default `vulkan`, what CI's lavapipe is; wgpu
/// silently falls back to GL without a Vulkan driver).
fn gpu() -> GpuBackend {
    let expected = std::env::var("CABLESPACE_TEST_GPU_BACKEND").unwrap_or_else(|_| "vulkan".into());
    let g = match GpuBackend::open(None) {
        Ok(g) => g,
        Err(e) => panic!(
            "GPU tests need a GPU adapter and found none ({e}).\n\
             Install the software Vulkan driver: apt-get install mesa-vulkan-drivers libvulkan1 \
             (scripts/test.sh does this when run as root), or set up your GPU's Vulkan driver."
        ),
    };
    assert_eq!(
        g.context.adapter.backend, expected,
        "GPU tests expect the {expected} backend but got {} (is the Vulkan ICD missing? install mesa-vulkan-drivers; \
         set CABLESPACE_TEST_GPU_BACKEND to test another backend)",
        g.context.adapter.describe()
    );
    g
}

#[derive(Debug, Default)]
struct Comparison {
    voxels: usize,
    in_band: usize,
    mismatched: usize,
    worst_mismatch_margin: f64,
}

/// Compare a GPU bitmask volume with the CPU reference voxel by voxel.
fn compare(s: &Scenario, gpu_mask: &[u8], cpu_mask: &[u8]) -> Comparison {
    let eval = PoseEvaluator::new(&s.robot, &s.motion);
    let g = s.grid;
    let band = BAND * s.robot.tension_max;
    let mut c = Comparison { voxels: g.len(), ..Default::default() };
    for k in 0..g.nz {
        for j in 0..g.ny {
            for i in 0..g.nx {
                let n = g.index(i, j, k);
                let margin = eval.margins::<f64>(g.node(i, j, k).into()).iter().fold(f64::INFINITY, |m, d| m.min(d.abs()));
                let near = margin < band;
                c.in_band += near as usize;
                if gpu_mask[n] != cpu_mask[n] {
                    c.mismatched += 1;
                    c.worst_mismatch_margin = c.worst_mismatch_margin.max(margin);
                    assert!(
                        near,
                        "GPU and CPU differ at node ({i},{j},{k}) = {:?}: gpu {:07b} cpu {:07b}, f64 margin {margin} N outside the band {band} N",
                        g.node(i, j, k),
                        gpu_mask[n],
                        cpu_mask[n]
                    );
                }
            }
        }
    }
    c
}

#[test]
fn table1_at_quarter_metre_matches_the_cpu_reference_outside_the_band() {
    let g = gpu();
    let s = table1(&["grid.spacing=0.25"]);
    let out = g.run(&s, GpuOptions::default(), &ProgressBar::hidden()).unwrap();
    let reference = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
    let c = compare(&s, &out.volume.data, &reference.data);
    // The twin runs the shader's arithmetic on the CPU: on lavapipe it agrees
    // bit for bit; a GPU that fuses multiply-adds may differ on the boundary.
    let (twin_mask, _) = twin::twin_volume(&s);
    let twin_differs = compare(&s, &out.volume.data, &twin_mask).mismatched;
    println!(
        "Table 1 at 0.25 m on {}: {} voxels, {} within |margin| < {BAND}·t_max, {} GPU/CPU mismatches (largest |margin| among them {:.3e} N); GPU vs its CPU twin: {twin_differs} differ",
        g.context.adapter.describe(),
        c.voxels,
        c.in_band,
        c.mismatched,
        c.worst_mismatch_margin
    );
    assert_eq!(out.volume.counts().static_ as usize, out.volume.data.iter().filter(|m| *m & 1 == 1).count());
}

#[test]
fn twenty_random_robots_match_the_cpu_reference_outside_the_band() {
    let g = gpu();
    let mut rng = rng(21);
    let (mut voxels, mut in_band, mut mismatched) = (0, 0, 0);
    for r in 0..20 {
        let (robot, motion) = random_robot(&mut rng);
        let s = scenario(robot, motion, 37, 29, 23);
        let out = g.run(&s, GpuOptions::default(), &ProgressBar::hidden()).unwrap();
        let reference = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
        let c = compare(&s, &out.volume.data, &reference.data);
        let feasible = reference.data.iter().filter(|m| **m != 0).count();
        assert!(feasible > 0 || r > 0, "the first random robot should have a workspace");
        voxels += c.voxels;
        in_band += c.in_band;
        mismatched += c.mismatched;
    }
    println!("20 random robots: {voxels} voxels, {in_band} within the band, {mismatched} GPU/CPU mismatches, all within it");
}

/// A scenario on an nx × ny × nz grid spanning the robot's pulley box.
fn scenario(robot: Robot, motion: Motion, nx: usize, ny: usize, nz: usize) -> Scenario {
    let (lo, hi) = robot.pulley_bounds();
    let spacing = ((hi.x - lo.x) / (nx - 1) as f64).max((hi.y - lo.y) / (ny - 1) as f64).max(hi.z / (nz - 1) as f64);
    let grid = Grid { nx, ny, nz, spacing, origin: DVec3::new(lo.x, lo.y, 0.0) };
    let mut s = table1(&[]);
    s.robot = robot;
    s.motion = motion;
    s.grid = grid;
    s
}

#[test]
fn chunked_runs_equal_a_single_dispatch_bit_for_bit() {
    let g = gpu();
    // nx = 37: rows are not a multiple of the 256-node workgroup nor of the
    // four nodes per packed word, so slab boundaries fall mid-word.
    let mut rng = rng(31);
    let (robot, motion) = random_robot(&mut rng);
    let s = scenario(robot, motion, 37, 41, 19);
    let whole = g.run(&s, GpuOptions { margin: true, ..Default::default() }, &ProgressBar::hidden()).unwrap();
    assert_eq!(whole.timings.slabs, 1);
    for cap in [37 * 3, 1000, 4096] {
        let chunked = g
            .run(&s, GpuOptions { margin: true, max_slab_points: Some(cap), ..Default::default() }, &ProgressBar::hidden())
            .unwrap();
        assert!(chunked.timings.slabs > 1, "cap {cap} should force slabs");
        assert_eq!(chunked.volume.data, whole.volume.data, "bitmask differs with {} slabs", chunked.timings.slabs);
        let (a, b) = (chunked.margin.as_ref().unwrap(), whole.margin.as_ref().unwrap());
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()), "margins differ with {} slabs", chunked.timings.slabs);
        println!("cap {cap} nodes: {} slabs, identical to one dispatch", chunked.timings.slabs);
    }
}

#[test]
fn gpu_margin_volume_agrees_with_the_f64_margin() {
    let g = gpu();
    let s = table1(&["grid.spacing=1"]);
    let out = g.run(&s, GpuOptions { margin: true, ..Default::default() }, &ProgressBar::hidden()).unwrap();
    let reference = cpu::dynamic_margin(&s, &ProgressBar::hidden()).unwrap();
    let gpu_margin = out.margin.unwrap();
    let mut worst = 0f64;
    for (a, b) in gpu_margin.iter().zip(&reference) {
        if b.is_finite() {
            worst = worst.max((*a as f64 - *b as f64).abs());
        } else {
            assert_eq!(a, b, "degenerate voxels are -inf on both");
        }
    }
    println!("dynamic margin, Table 1 at 1 m: largest |GPU f32 − CPU f64| = {worst:.3e} N");
    assert!(worst < BAND * s.robot.tension_max, "margin differs by {worst} N");
    // The margin's sign is the dynamic workspace.
    for (m, mask) in gpu_margin.iter().zip(&out.volume.data) {
        let dynamic = LoadCase::DYNAMIC.iter().all(|c| mask & c.bit() != 0);
        assert_eq!(*m >= 0.0, dynamic);
    }
}

#[test]
fn the_cli_lists_the_adapter_and_uses_it_for_the_main_job() {
    let _ = gpu();
    let info = assert_cmd::Command::cargo_bin("cablespace").unwrap().arg("info").assert().success();
    let text = String::from_utf8_lossy(&info.get_output().stdout).to_string();
    assert!(text.contains("vulkan") && text.contains("max storage binding"), "{text}");
    let dir = tempfile::tempdir().unwrap();
    let run = assert_cmd::Command::cargo_bin("cablespace").unwrap().current_dir(dir.path()).args(["run", "--margin"]).assert().success();
    let text = String::from_utf8_lossy(&run.get_output().stdout).to_string();
    assert!(text.contains("backend gpu"), "{text}");
    let cpu_out = dir.path().join("cpu");
    assert_cmd::Command::cargo_bin("cablespace")
        .unwrap()
        .args(["volume", "-q", "--backend", "cpu", "--margin", "--out"])
        .arg(&cpu_out)
        .assert()
        .success();
    // At Table 1's 0.5 m grid no node is close enough to a boundary for f32 to decide differently.
    assert_eq!(std::fs::read(dir.path().join("out/workspace.npy")).unwrap(), std::fs::read(cpu_out.join("workspace.npy")).unwrap());
    assert!(dir.path().join("out/margin.npy").is_file());
}
