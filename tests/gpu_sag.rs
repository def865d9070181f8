//! The heavy-cable GPU kernel (`shaders/sagging.wgsl`) on a real adapter
//! (CI: Mesa lavapipe on Vulkan), held against two references. Like
//! tests/gpu.rs, these tests never pass for want of an adapter: without one
//! they fail and say what to install.
//!
//! - Its CPU twin (`backend::gpu::sagging_twin`), bit for bit: every mask
//!   byte, the padding of the last word, and the probe words (digests of
//!   every cable's interval and inflection and of every decision's vertex
//!   extremes and search results, box counts, depths).
//! - The f64 CPU reference (`backend::cpu::evaluate`, `physics::sagging`),
//!   outside a band: a voxel-case (node, load case) may differ only where
//!   the reference's signed margin `SagPose::margin(f)` is within
//!   [`BAND`]·t_max of 0 (the f32 kernel decides within τ = 10⁻⁵·t_max and
//!   rounds in f32). The tests print the mismatches and the band's size.

mod common;

use cablespace::backend::gpu::sagging::{SagOptions, SagRawRun};
use cablespace::backend::gpu::{GpuBackend, f32_range_problem, sagging_twin};
use cablespace::backend::{EvalOptions, Engine, cpu};
use cablespace::cables::CableModel;
use cablespace::config::Scenario;
use cablespace::geometry::Grid;
use cablespace::load::LoadCase;
use cablespace::physics::sagging::{SagEvaluator, SagPose};
use cablespace::volume::WorkspaceVolume;
use common::*;
use glam::DVec3;
use indicatif::ProgressBar;
use rand::RngExt;
use rayon::prelude::*;

/// |f64 margin| < BAND · t_max is "on the boundary" for the f32 kernel.
const BAND: f64 = 1e-4;


/// GPU against twin over a run.
#[derive(Debug, Default, Clone, Copy)]
struct TwinComparison {
    slabs: usize,
    nodes: usize,
    masks: usize,
    padding: usize,
    probes: usize,
}

impl std::fmt::Display for TwinComparison {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} slabs, {} nodes; differing: masks {}, mask padding {}, probes {}", self.slabs, self.nodes, self.masks, self.padding, self.probes)
    }
}

/// Run the twin on exactly what each slab's dispatch got and hold the GPU's
/// words against it bit for bit.
fn assert_twin_matches(g: &GpuBackend, raw: &SagRawRun, what: &str) -> TwinComparison {
    let mut c = TwinComparison::default();
    let mut first: Option<String> = None;
    assert!(!raw.slabs.is_empty(), "{what}: no slabs read back");
    for (d, gpu) in &raw.slabs {
        let t = sagging_twin::dispatch_slab(&d.params, raw.overrides, d.workgroups);
        let n = d.params.points as usize;
        assert_eq!((gpu.masks.len(), gpu.probe.len()), (t.masks.len(), t.probe.len()), "{what}: buffer lengths");
        c.slabs += 1;
        c.nodes += n;
        for i in 0..n {
            let node = d.first_node as usize + i;
            if gpu.mask(i) != t.mask(i) {
                c.masks += 1;
                first.get_or_insert_with(|| format!("mask of node {node}: GPU {:07b}, twin {:07b}", gpu.mask(i), t.mask(i)));
            }
            if raw.overrides.probe && gpu.probe(i) != t.probe(i) {
                c.probes += 1;
                first.get_or_insert_with(|| format!("probe of node {node}: GPU {:?}, twin {:?}", gpu.probe(i), t.probe(i)));
            }
        }
        let last = n.div_ceil(4) - 1;
        let used = 8 * (n - 4 * last) as u32;
        if u64::from(gpu.masks[last]) >> used != u64::from(t.masks[last]) >> used {
            c.padding += 1;
        }
    }
    assert_eq!(
        c.masks + c.padding + c.probes,
        0,
        "{what} on {}: the GPU's words differ from the twin's: {c}; first: {} (a GPU that contracts a·b + c into FMA or rounds \
         division or sqrt differently than IEEE would differ here)",
        g.context.adapter.describe(),
        first.unwrap_or_default()
    );
    c
}

/// The GPU's bitmask against the f64 reference, voxel-case by voxel-case.
#[derive(Debug, Default, Clone, Copy)]
struct Comparison {
    voxels: usize,
    /// Voxel-cases (node, load case) whose |f64 margin| < BAND·t_max.
    in_band: usize,
    /// Voxel-cases and voxels where the GPU's bit differs.
    mismatched_cases: usize,
    mismatched_voxels: usize,
    /// The largest |margin| / t_max among the mismatches.
    worst: f64,
}

impl Comparison {
    fn add(&mut self, o: Comparison) {
        self.voxels += o.voxels;
        self.in_band += o.in_band;
        self.mismatched_cases += o.mismatched_cases;
        self.mismatched_voxels += o.mismatched_voxels;
        self.worst = self.worst.max(o.worst);
    }
}

impl std::fmt::Display for Comparison {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} voxels ({} voxel-cases), {} voxel-cases within |margin| < {BAND}·t_max, {} GPU/CPU mismatches ({} voxels; largest |margin| among them {:.2e}·t_max)",
            self.voxels,
            7 * self.voxels,
            self.in_band,
            self.mismatched_cases,
            self.mismatched_voxels,
            self.worst
        )
    }
}

/// The f64 reference's signed margin of `f` at `pose` (`SagPose::margin`)
/// where it is within the band, `None` where it is not. The margin is
/// computed only where cheaper tests do not already place it outside: a
/// pose whose cables hold nothing (−∞), a force held at f_z ± band (the
/// vertical range reaches band beyond f_z both ways: margin ≥ band, to the
/// reference's tolerance of 10⁻⁷·t_max), an empty P with a horizontal
/// margin ≤ −band (the margin itself).
fn band_margin(pose: &SagPose, f: DVec3, band: f64) -> Option<f64> {
    if pose.limit.is_some() {
        return None;
    }
    let up = DVec3::Z * band;
    if pose.holds(f + up) && pose.holds(f - up) {
        return None;
    }
    if pose.horizontal_margin(f.truncate()) <= -band {
        return None;
    }
    let m = pose.margin(f);
    (m.abs() < band).then_some(m)
}

/// Compare the GPU's bitmask with the f64 CPU reference: every bit equal
/// outside the band, the rest counted.
fn compare(s: &Scenario, gpu: &WorkspaceVolume, what: &str) -> Comparison {
    let reference = cpu::evaluate(s, &ProgressBar::hidden()).unwrap();
    let eval = SagEvaluator::new(&s.robot, &s.motion);
    let t_max = s.robot.tension_max;
    let band = BAND * t_max;
    let g = s.grid;
    let per_node: Vec<(Comparison, Option<String>)> = (0..g.len())
        .into_par_iter()
        .map(|n| {
            let (i, j, k) = (n % g.nx, n / g.nx % g.ny, n / (g.nx * g.ny));
            let x = g.node(i, j, k);
            let pose = eval.pose(x);
            let mut c = Comparison { voxels: 1, ..Default::default() };
            let mut outside = None;
            for (b, f) in eval.forces.iter().enumerate() {
                let near = band_margin(&pose, *f, band);
                c.in_band += near.is_some() as usize;
                if (gpu.data[n] ^ reference.data[n]) >> b & 1 == 1 {
                    c.mismatched_cases += 1;
                    let margin = near.unwrap_or_else(|| pose.margin(*f));
                    c.worst = c.worst.max(margin.abs() / t_max);
                    if near.is_none() {
                        outside.get_or_insert_with(|| {
                            format!(
                                "{what}: GPU and CPU differ at node ({i},{j},{k}) = {x:?}, case {}: gpu {:07b} cpu {:07b}, f64 margin {margin} N outside the band {band} N",
                                LoadCase::ALL[b].label(),
                                gpu.data[n],
                                reference.data[n]
                            )
                        });
                    }
                }
            }
            c.mismatched_voxels = (gpu.data[n] != reference.data[n]) as usize;
            (c, outside)
        })
        .collect();
    let mut total = Comparison::default();
    for (c, outside) in per_node {
        if let Some(message) = outside {
            panic!("{message}");
        }
        total.add(c);
    }
    total
}

/// Probe totals over a run: decisions that went to branch and bound and
/// boxes they visited, the deepest stack, and decisions at a cap.
fn probe_totals(raw: &SagRawRun) -> (u64, u64, u32, usize) {
    let (mut searches, mut boxes, mut depth, mut capped) = (0u64, 0u64, 0u32, 0usize);
    for (d, b) in &raw.slabs {
        for n in 0..d.params.points as usize {
            let p = b.probe(n);
            searches += p.searches() as u64;
            boxes += p.boxes as u64;
            depth = depth.max(p.max_depth());
            capped += (p.hit_box_cap() || p.hit_stack()) as usize;
        }
    }
    (searches, boxes, depth, capped)
}

fn static_nodes(v: &WorkspaceVolume) -> usize {
    v.data.iter().filter(|m| **m & 1 != 0).count()
}

const PROBE: SagOptions = SagOptions { probe: true, max_slab_points: None };

#[test]
fn table1_with_heavy_cables_matches_the_twin_bit_for_bit_and_the_f64_reference_outside_the_band() {
    let g = gpu();
    for rho in ["0.05", "0.5"] {
        let s = table1(&["grid.spacing=2", &format!("cables.linear_density={rho}")]);
        let what = format!("Table 1, ρ = {rho} kg/m, 2 m");
        let (volume, raw) = g.run_sagging_raw(&s, PROBE, &ProgressBar::hidden()).unwrap();
        let t = assert_twin_matches(&g, &raw, &what);
        let c = compare(&s, &volume, &what);
        let (searches, boxes, depth, capped) = probe_totals(&raw);
        println!(
            "{what} on {}: {c}; GPU vs its CPU twin: {t}; {} static nodes; {searches} decisions by branch and bound, {boxes} boxes, deepest stack {depth}, {capped} nodes at a cap",
            g.context.adapter.describe(),
            static_nodes(&volume)
        );
        // Not a vacuous match: a workspace, and decisions by branch and bound.
        assert!(static_nodes(&volume) > s.grid.len() / 10, "{what}: {} static nodes", static_nodes(&volume));
        assert!(searches > 1000 && boxes > 10 * searches, "{what}: {searches} searches, {boxes} boxes");
    }
}

/// A random rig (tests/common's) with cables weighing 0.3 % to 20 % of
/// t_max over the rig's size, on an nx × ny × nz grid spanning its pulleys.
fn random_heavy_scenario(rng: &mut rand::rngs::StdRng, nx: usize, ny: usize, nz: usize) -> Scenario {
    let (mut robot, motion) = random_robot(rng);
    let (lo, hi) = robot.pulley_bounds();
    let size = (hi - lo).max_element().max(hi.z);
    robot.cable = CableModel { linear_density: robot.tension_max * rng.random_range(0.003..0.2) / (robot.gravity * size) };
    let spacing = ((hi.x - lo.x) / (nx - 1) as f64).max((hi.y - lo.y) / (ny - 1) as f64).max(hi.z / (nz - 1) as f64);
    let mut s = table1(&[]);
    s.robot = robot;
    s.motion = motion;
    s.grid = Grid { nx, ny, nz, spacing, origin: DVec3::new(lo.x, lo.y, 0.0) };
    s
}

#[test]
fn random_rigs_and_densities_match_the_twin_bit_for_bit_and_the_f64_reference_outside_the_band() {
    let g = gpu();
    let mut rng = rng(41);
    let mut total = Comparison::default();
    let mut nodes = 0;
    let mut with_workspace = 0;
    let (mut searches, mut boxes, mut depth, mut capped) = (0, 0, 0, 0);
    for r in 0..8 {
        let s = random_heavy_scenario(&mut rng, 17, 15, 13);
        let what = format!("random rig {r} (ρ = {:.3} kg/m, t ∈ [{:.0}, {:.0}] N)", s.robot.cable.linear_density, s.robot.tension_min, s.robot.tension_max);
        assert_eq!(f32_range_problem(&s), None, "{what}");
        let (volume, raw) = g.run_sagging_raw(&s, PROBE, &ProgressBar::hidden()).unwrap();
        nodes += assert_twin_matches(&g, &raw, &what).nodes;
        total.add(compare(&s, &volume, &what));
        let (s_, b, d, c) = probe_totals(&raw);
        (searches, boxes, depth, capped) = (searches + s_, boxes + b, depth.max(d), capped + c);
        with_workspace += (static_nodes(&volume) > 0) as usize;
    }
    println!(
        "8 random rigs with heavy cables: {total}; GPU vs its CPU twin: {nodes} nodes, 0 differing words; \
         {searches} decisions by branch and bound, {boxes} boxes, deepest stack {depth}, {capped} nodes at a cap"
    );
    assert!(with_workspace >= 4, "only {with_workspace} of 8 random rigs have a static workspace");
}

/// Three masts around a fourth in the middle: below the middle pulley its
/// cable hangs vertically (span 0: any V in [t_min, t_max − w·h]) and the
/// three around hold the horizontal force.
#[test]
fn a_vertical_cable_below_a_central_mast_is_decided_alike() {
    let g = gpu();
    let mut s = table1(&["cables.linear_density=0.2"]);
    let around = |deg: f64| DVec3::new(30.0 * deg.to_radians().cos(), 30.0 * deg.to_radians().sin(), 20.0);
    s.robot.pulleys = vec![around(90.0), around(210.0), around(330.0), DVec3::new(0.0, 0.0, 25.0)];
    // Node (15, 15, k) lies right below the middle pulley.
    s.grid = Grid { nx: 31, ny: 31, nz: 12, spacing: 2.0, origin: DVec3::new(-30.0, -30.0, 0.0) };
    let (volume, raw) = g.run_sagging_raw(&s, PROBE, &ProgressBar::hidden()).unwrap();
    let t = assert_twin_matches(&g, &raw, "central mast");
    let c = compare(&s, &volume, "central mast");
    let below: Vec<u8> = (0..s.grid.nz).map(|k| volume.get(15, 15, k)).collect();
    let eval = SagEvaluator::new(&s.robot, &s.motion);
    assert!(eval.pose(s.grid.node(15, 15, 3)).cables[3].vertical.is_some(), "the middle cable should be vertical there");
    println!("central mast: {c}; GPU vs its CPU twin: {t}; masks below the middle pulley: {below:?}");
    assert!(below.iter().filter(|m| **m & 1 != 0).count() >= 3, "the platform should hang below the middle pulley: {below:?}");
}

#[test]
fn slabs_of_a_heavy_cable_run_equal_one_dispatch() {
    let g = gpu();
    let s = table1(&["grid.spacing=2", "cables.linear_density=0.05"]);
    let (whole, raw) = g.run_sagging_raw(&s, PROBE, &ProgressBar::hidden()).unwrap();
    assert_eq!(raw.slabs.len(), 1);
    // Rows of 26 nodes: slabs of 1000 and 4096 nodes end inside packed words.
    for cap in [26 * 3, 1000, 4096] {
        let (chunked, raw) = g.run_sagging_raw(&s, SagOptions { probe: true, max_slab_points: Some(cap) }, &ProgressBar::hidden()).unwrap();
        assert!(raw.slabs.len() > 1, "cap {cap} should force slabs");
        let t = assert_twin_matches(&g, &raw, &format!("cap {cap}"));
        assert_eq!(chunked.data, whole.data, "the bitmask differs with {} slabs", raw.slabs.len());
        println!("cap {cap}: {} slabs, identical to one dispatch; GPU vs its CPU twin: {t}", raw.slabs.len());
    }
}

/// The evaluation plan sends heavy cables to this kernel (the volume) and
/// winch sizing to the f64 CPU; the maps it cannot make stay refused.
#[test]
fn the_plan_runs_heavy_cables_on_the_gpu_kernel() {
    let g = gpu();
    let s = table1(&["grid.spacing=2", "cables.linear_density=0.05"]);
    assert_eq!(f32_range_problem(&s), None);
    let direct = g.run_sagging(&s, &ProgressBar::hidden()).unwrap();
    let engine = Engine::gpu(g);
    let winch = EvalOptions { winch: true, ..Default::default() };
    let plan = engine.plan(&s, winch).unwrap();
    assert_eq!((plan.volume.device, plan.winch.as_ref().map(|w| w.device)), (cablespace::backend::DeviceKind::Gpu, Some(cablespace::backend::DeviceKind::Cpu)), "{plan:?}");
    let run = engine.evaluate(&s, EvalOptions::default(), &ProgressBar::hidden()).unwrap();
    assert_eq!(run.plan.volume.device, cablespace::backend::DeviceKind::Gpu);
    assert_eq!(run.volume.data, direct.data, "the plan's GPU volume differs from run_sagging's");
    assert!(run.backend().starts_with("gpu (f32"), "{}", run.backend());
    for refused in [EvalOptions { margin: true, ..Default::default() }, EvalOptions { capability: true, ..Default::default() }] {
        let e = engine.plan(&s, refused).unwrap_err().to_string();
        assert!(e.contains("sagging cables"), "{e}");
    }
    // Per-cable limits still keep the f32 kernels off, heavy cables or not.
    let per_cable = table1(&["cables.linear_density=0.05", "robot.tension_max=[980, 980, 600, 980]"]);
    assert!(f32_range_problem(&per_cable).is_some_and(|why| why.contains("per-cable")));
}

#[test]
fn the_cli_runs_heavy_cables_on_the_gpu() {
    let g = gpu();
    let s = table1(&["grid.spacing=2", "cables.linear_density=0.05"]);
    let direct = g.run_sagging(&s, &ProgressBar::hidden()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sag");
    assert_cmd::Command::cargo_bin("cablespace")
        .unwrap()
        .args(["volume", "-q", "--backend", "gpu", "--set", "grid.spacing=2", "--set", "cables.linear_density=0.05", "--out"])
        .arg(&out)
        .assert()
        .success();
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let plan = summary["plan"][0].as_str().unwrap().to_string();
    assert!(plan.starts_with("volume and maps: gpu"), "{plan}");
    let npy = std::fs::read(out.join("workspace.npy")).unwrap();
    assert_eq!(&npy[npy.len() - direct.data.len()..], &direct.data[..], "the CLI's GPU bitmask differs from run_sagging's");
}
