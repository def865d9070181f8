//! The GPU backend on a real adapter (CI: Mesa lavapipe on Vulkan), held
//! against two references. These tests never pass for want of an adapter:
//! without one they fail and say what to install.
//!
//! - The f64 CPU reference, within a tolerance band: voxels whose f64
//!   capacity margin is within `BAND · t_max` of zero (for any of the seven
//!   load cases) may differ, since f32 rounding decides them; everywhere
//!   else the bits must match. The tests print how many voxels lie in the
//!   band and how many differ.
//! - The shader's CPU twin (`twin::dispatch`), bit for bit: every GPU run
//!   here keeps what each slab's dispatch got and wrote
//!   (`GpuBackend::run_raw`), the twin runs on the same parameter block, set
//!   buffer, override constants and workgroup counts, and every word of
//!   every buffer read back must be equal ([`assert_twin_matches`]).

mod common;

use cablespace::backend::{EvalOptions, cpu};
use cablespace::volume::NodeMaps;
use cablespace::backend::gpu::{GpuBackend, GpuOptions, RawRun, twin};
use cablespace::config::Scenario;
use cablespace::geometry::{Grid, Motion, Robot};
use cablespace::load::LoadCase;
use cablespace::physics::PoseEvaluator;
use common::*;
use glam::DVec3;
use indicatif::ProgressBar;

/// |margin| < BAND · t_max is "on the boundary" for f32.
const BAND: f64 = 1e-4;


/// What one or more GPU runs wrote against the twin: slabs and nodes
/// compared, and how many nodes differ in each buffer read back.
#[derive(Debug, Default, Clone, Copy, PartialEq)]
struct TwinComparison {
    slabs: usize,
    nodes: usize,
    /// Nodes compared in the margin, capability and aux buffers (0 where the
    /// pipeline does not write one).
    wide_nodes: [usize; 3],
    /// Nodes whose mask byte differs, and mask words whose padding past
    /// the slab differs.
    masks: usize,
    padding: usize,
    margins: usize,
    capability: usize,
    aux: usize,
}

impl TwinComparison {
    fn add(&mut self, o: TwinComparison) {
        self.slabs += o.slabs;
        self.nodes += o.nodes;
        for (a, b) in self.wide_nodes.iter_mut().zip(o.wide_nodes) {
            *a += b;
        }
        self.masks += o.masks;
        self.padding += o.padding;
        self.margins += o.margins;
        self.capability += o.capability;
        self.aux += o.aux;
    }

    fn differing(&self) -> usize {
        self.masks + self.padding + self.margins + self.capability + self.aux
    }
}

impl std::fmt::Display for TwinComparison {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let [m, c, a] = self.wide_nodes;
        write!(
            f,
            "{} slabs, {} nodes (margins {m}, capability {c}, aux {a}); differing: masks {}, mask padding {}, margins {}, capability {}, aux {}",
            self.slabs, self.nodes, self.masks, self.padding, self.margins, self.capability, self.aux
        )
    }
}

/// Run the twin on exactly what each slab's dispatch got and hold the GPU's
/// readback against it bit for bit: every node's mask byte (and the last
/// word's padding), margin, static margin and aux word. Fails naming the
/// first difference and the counts of all of them.
///
/// The twin rounds every f32 operation as the shader writes it (no fused
/// multiply-add, correctly rounded division and square root), as lavapipe
/// does; a GPU that contracts `a * b + c` differs in the last bit of some
/// margins, and this test is where that shows.
fn assert_twin_matches(g: &GpuBackend, raw: &RawRun, what: &str) -> TwinComparison {
    let mut c = TwinComparison::default();
    let mut first: Option<String> = None;
    let mut note = |kind: &str, node: u64, gpu: String, twin: String| {
        first.get_or_insert_with(|| format!("{kind} of node {node}: GPU {gpu}, twin {twin}"));
    };
    assert!(!raw.slabs.is_empty(), "{what}: no slabs read back");
    for (d, gpu) in &raw.slabs {
        let t = twin::dispatch_slab(&d.params, &raw.set_offsets, raw.overrides, d.workgroups);
        let n = d.params.points as usize;
        assert_eq!(
            [gpu.masks.len(), gpu.margins.len(), gpu.capability.len(), gpu.aux.len()],
            [t.masks.len(), t.margins.len(), t.capability.len(), t.aux.len()],
            "{what}: buffer lengths"
        );
        assert_eq!(gpu.masks.len(), n.div_ceil(4), "{what}: mask words");
        c.slabs += 1;
        c.nodes += n;
        let node = |i: usize| d.first_node + i as u64;
        for i in 0..n {
            if gpu.mask(i) != t.mask(i) {
                c.masks += 1;
                note("mask", node(i), format!("{:08b}", gpu.mask(i)), format!("{:08b}", t.mask(i)));
            }
        }
        let last = n.div_ceil(4) - 1;
        let used = 8 * (n - 4 * last) as u32;
        if u64::from(gpu.masks[last]) >> used != u64::from(t.masks[last]) >> used {
            c.padding += 1;
            note("mask padding", node(n - 1), format!("{:#010x}", gpu.masks[last]), format!("{:#010x}", t.masks[last]));
        }
        for (k, (a, b)) in [(&gpu.margins, &t.margins), (&gpu.capability, &t.capability)].into_iter().enumerate() {
            c.wide_nodes[k] += a.len();
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                if x.to_bits() != y.to_bits() {
                    if k == 0 {
                        c.margins += 1;
                    } else {
                        c.capability += 1;
                    }
                    note(["margin", "static margin"][k], node(i), format!("{x:e} ({:#010x})", x.to_bits()), format!("{y:e} ({:#010x})", y.to_bits()));
                }
            }
        }
        c.wide_nodes[2] += gpu.aux.len();
        for (i, (x, y)) in gpu.aux.iter().zip(&t.aux).enumerate() {
            if x != y {
                c.aux += 1;
                note("aux", node(i), format!("{x:#x}"), format!("{y:#x}"));
            }
        }
    }
    assert_eq!(
        c.differing(),
        0,
        "{what} on {}: the GPU's buffers differ from the twin's: {c}; first: {}",
        g.context.adapter.describe(),
        first.unwrap_or_default()
    );
    c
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
                let margin = eval.four().unwrap().margins::<f64>(g.node(i, j, k).into()).iter().fold(f64::INFINITY, |m, d| m.min(d.abs()));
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
    let (out, raw) = g.run_raw(&s, GpuOptions::default(), &ProgressBar::hidden()).unwrap();
    let reference = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
    let c = compare(&s, &out.volume.data, &reference.data);
    // The twin runs the shader's arithmetic on the CPU on the same inputs:
    // every mask word equal.
    let t = assert_twin_matches(&g, &raw, "Table 1 at 0.25 m");
    println!(
        "Table 1 at 0.25 m on {}: {} voxels, {} within |margin| < {BAND}·t_max, {} GPU/CPU mismatches (largest |margin| among them {:.3e} N); GPU vs its CPU twin: {t}",
        g.context.adapter.describe(),
        c.voxels,
        c.in_band,
        c.mismatched,
        c.worst_mismatch_margin
    );
    assert_eq!(out.volume.counts().static_ as usize, out.volume.data.iter().filter(|m| *m & 1 == 1).count());
}

/// t_min = 0 puts the default grid's outer faces (the planes through two
/// pulleys) on an exact tie: the other two cables must be at exactly 0 N.
/// The f64 reference decides ties as exact arithmetic does (within
/// `LIMIT_SLACK`), and so does the shader: the volumes agree node for node.
#[test]
fn zero_minimum_tension_ties_on_the_outer_faces_are_decided_alike() {
    let g = gpu();
    let s = table1(&["robot.tension_min=0"]);
    let (out, raw) = g.run_raw(&s, GpuOptions::default(), &ProgressBar::hidden()).unwrap();
    let t = assert_twin_matches(&g, &raw, "t_min = 0");
    let reference = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
    let c = compare(&s, &out.volume.data, &reference.data);
    let eval = PoseEvaluator::new(&s.robot, &s.motion);
    let grid = s.grid;
    let by_facets = (0..grid.len()).filter(|&n| {
        let (i, j, k) = (n % grid.nx, (n / grid.nx) % grid.ny, n / (grid.nx * grid.ny));
        eval.four().unwrap().mask_by_facets(grid.node(i, j, k)) != reference.data[n]
    });
    assert_eq!(by_facets.count(), 0, "the two f64 methods disagree on ties");
    // On the face y = −25 m the static platform hangs from cables 3 and 4
    // alone: feasible wherever they reach it, ties or not.
    let face_static = (0..grid.nz)
        .flat_map(|k| (0..grid.nx).map(move |i| (i, k)))
        .filter(|&(i, k)| reference.data[grid.index(i, 0, k)] & 1 != 0)
        .count();
    println!("t_min = 0: {} GPU/CPU mismatches of {} voxels; {face_static} static nodes on the face y = -25 m; GPU vs its CPU twin: {t}", c.mismatched, c.voxels);
    assert_eq!(c.mismatched, 0);
    assert!(face_static > grid.nx * grid.nz / 3, "{face_static} static nodes on the face");
}

#[test]
fn twenty_random_robots_match_the_cpu_reference_outside_the_band() {
    let g = gpu();
    let mut rng = rng(21);
    let (mut voxels, mut in_band, mut mismatched) = (0, 0, 0);
    let mut twin_total = TwinComparison::default();
    for r in 0..20 {
        let (robot, motion) = random_robot(&mut rng);
        let s = scenario(robot, motion, 37, 29, 23);
        let (out, raw) = g.run_raw(&s, GpuOptions::default(), &ProgressBar::hidden()).unwrap();
        twin_total.add(assert_twin_matches(&g, &raw, &format!("random robot {r}")));
        let reference = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
        let c = compare(&s, &out.volume.data, &reference.data);
        let feasible = reference.data.iter().filter(|m| **m != 0).count();
        assert!(feasible > 0 || r > 0, "the first random robot should have a workspace");
        voxels += c.voxels;
        in_band += c.in_band;
        mismatched += c.mismatched;
    }
    println!("20 random robots: {voxels} voxels, {in_band} within the band, {mismatched} GPU/CPU mismatches, all within it; GPU vs its CPU twin: {twin_total}");
}

/// The f64 reference: bitmask (with bit 7 when asked for) and maps.
fn cpu_maps(s: &Scenario, options: EvalOptions) -> (Vec<u8>, NodeMaps) {
    let mut volume = cpu::evaluate(s, &ProgressBar::hidden()).unwrap();
    let maps = cpu::maps(s, &options, &mut volume, &ProgressBar::hidden()).unwrap();
    (volume.data, maps)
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
    let mut s = scenario(robot, motion, 37, 41, 19);
    s.motion.set.half_box = Some(DVec3::new(1.0, 0.5, 2.0));
    let all = GpuOptions { margin: true, isotropic: true, capability: true, ..Default::default() };
    let (whole, raw) = g.run_raw(&s, all, &ProgressBar::hidden()).unwrap();
    assert_eq!(whole.timings.slabs, 1);
    let t = assert_twin_matches(&g, &raw, "one dispatch");
    println!("one dispatch: GPU vs its CPU twin: {t}");
    let same_f32 = |a: &Option<Vec<f32>>, b: &Option<Vec<f32>>| a.as_ref().unwrap().iter().zip(b.as_ref().unwrap()).all(|(x, y)| x.to_bits() == y.to_bits());
    for cap in [37 * 3, 1000, 4096] {
        let (chunked, raw) = g.run_raw(&s, GpuOptions { max_slab_points: Some(cap), ..all }, &ProgressBar::hidden()).unwrap();
        assert!(chunked.timings.slabs > 1, "cap {cap} should force slabs");
        let t = assert_twin_matches(&g, &raw, &format!("cap {cap}"));
        assert_eq!(chunked.volume.data, whole.volume.data, "bitmask differs with {} slabs", chunked.timings.slabs);
        assert!(same_f32(&chunked.maps.margin, &whole.maps.margin), "margins differ with {} slabs", chunked.timings.slabs);
        assert!(same_f32(&chunked.maps.capability, &whole.maps.capability), "capability differs with {} slabs", chunked.timings.slabs);
        assert_eq!(chunked.maps.limit, whole.maps.limit, "limit codes differ with {} slabs", chunked.timings.slabs);
        assert_eq!(chunked.maps.set, whole.maps.set, "set volume differs with {} slabs", chunked.timings.slabs);
        println!(
            "cap {cap} nodes: {} slabs, identical to one dispatch (bitmask with bit 7, margin, capability, limits, box set); GPU vs its CPU twin: {t}",
            chunked.timings.slabs
        );
    }
}

#[test]
fn gpu_margin_volume_agrees_with_the_f64_margin() {
    let g = gpu();
    let s = table1(&["grid.spacing=1"]);
    let (out, raw) = g.run_raw(&s, GpuOptions { margin: true, ..Default::default() }, &ProgressBar::hidden()).unwrap();
    let t = assert_twin_matches(&g, &raw, "dynamic margin, Table 1 at 1 m");
    let reference = cpu_maps(&s, EvalOptions { margin: true, ..Default::default() }).1.margin.unwrap();
    let gpu_margin = out.maps.margin.unwrap();
    let mut worst = 0f64;
    for (a, b) in gpu_margin.iter().zip(&reference) {
        if b.is_finite() {
            worst = worst.max((*a as f64 - *b as f64).abs());
        } else {
            assert_eq!(a, b, "degenerate voxels are -inf on both");
        }
    }
    println!("dynamic margin, Table 1 at 1 m: largest |GPU f32 − CPU f64| = {worst:.3e} N; GPU vs its CPU twin: {t}");
    assert!(worst < BAND * s.robot.tension_max, "margin differs by {worst} N");
    // The margin's sign is the dynamic workspace.
    for (m, mask) in gpu_margin.iter().zip(&out.volume.data) {
        let dynamic = LoadCase::DYNAMIC.iter().all(|c| mask & c.bit() != 0);
        assert_eq!(*m >= 0.0, dynamic);
    }
}

#[test]
fn the_cli_lists_the_adapter_and_uses_it_for_the_main_job() {
    let software = gpu().context.adapter.device_type == "Cpu";
    let info = assert_cmd::Command::cargo_bin("cablespace").unwrap().arg("info").assert().success();
    let text = String::from_utf8_lossy(&info.get_output().stdout).to_string();
    assert!(text.contains("vulkan") && text.contains("max storage binding"), "{text}");
    let dir = tempfile::tempdir().unwrap();
    // `auto` takes a hardware adapter, but on a software one (lavapipe, as
    // on CI) the CPU backend, which is faster there, and says why.
    let auto = assert_cmd::Command::cargo_bin("cablespace").unwrap().current_dir(dir.path()).args(["run", "--out", "auto"]).assert().success();
    let stdout = String::from_utf8_lossy(&auto.get_output().stdout).to_string();
    let stderr = String::from_utf8_lossy(&auto.get_output().stderr).to_string();
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("auto/summary.json")).unwrap()).unwrap();
    let plan = summary["plan"][0].as_str().unwrap().to_string();
    if software {
        assert!(stdout.contains("backend cpu"), "{stdout}");
        assert!(stderr.contains("is a software one, slower here than the CPU backend"), "{stderr}");
        assert!(plan.starts_with("volume and maps: cpu (auto: the only GPU adapter, "), "{plan}");
    } else {
        assert!(stdout.contains("backend gpu"), "{stdout}");
        assert!(plan.starts_with("volume and maps: gpu (auto: GPU adapter"), "{plan}");
    }
    // `--backend gpu` uses the adapter, software or not.
    let run = assert_cmd::Command::cargo_bin("cablespace").unwrap().current_dir(dir.path()).args(["run", "--margin", "--backend", "gpu"]).assert().success();
    let text = String::from_utf8_lossy(&run.get_output().stdout).to_string();
    assert!(text.contains("backend gpu"), "{text}");
    let cpu_out = dir.path().join("cpu");
    assert_cmd::Command::cargo_bin("cablespace")
        .unwrap()
        .args(["volume", "-q", "--backend", "cpu", "--margin", "--isotropic", "--out"])
        .arg(&cpu_out)
        .assert()
        .success();
    // At Table 1's 0.5 m grid no node is close enough to a boundary (of the
    // seven cases or of the isotropic test) for f32 to decide differently.
    let same = std::fs::read(dir.path().join("out/workspace.npy")).unwrap() == std::fs::read(cpu_out.join("workspace.npy")).unwrap();
    assert!(same, "the main job's GPU bitmask differs from the CPU backend's");
    for file in ["margin.npy", "capability.npy", "limit.npy", "winch.npy", "summary.json", "beyond.json", "capability.png", "isotropic_difference.png"] {
        assert!(dir.path().join("out").join(file).is_file(), "the main job wrote no {file}");
    }
}

/// A t_max far above the load ("unlimited winch") is beyond what the f32
/// shader resolves: `--backend gpu` refuses it with the numbers, `auto` runs
/// it on the f64 CPU backend and says so, and gets the CPU's volume.
#[test]
fn a_tension_limit_beyond_the_f32_range_is_not_run_on_the_gpu() {
    let _ = gpu();
    let dir = tempfile::tempdir().unwrap();
    let volume = |backend: &str, out: &str| {
        let mut c = assert_cmd::Command::cargo_bin("cablespace").unwrap();
        c.args(["volume", "-q", "--set", "robot.tension_max=1e9", "--set", "grid.spacing=1", "--backend", backend, "--out"])
            .arg(dir.path().join(out));
        c
    };
    let refused = volume("gpu", "gpu").assert().code(2);
    let err = String::from_utf8_lossy(&refused.get_output().stderr).to_string();
    assert!(err.contains("1000000000 N") && err.contains("f32") && err.contains("--backend cpu"), "{err}");
    assert!(!dir.path().join("gpu").exists());
    volume("auto", "auto").assert().success();
    volume("cpu", "cpu").assert().success();
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("auto/summary.json")).unwrap()).unwrap();
    assert!(summary["backend"].as_str().unwrap().starts_with("cpu (f64"), "{}", summary["backend"]);
    assert_eq!(std::fs::read(dir.path().join("auto/workspace.npy")).unwrap(), std::fs::read(dir.path().join("cpu/workspace.npy")).unwrap());
}

/// A set with more hull points than the shader takes (an orbit sampled at
/// 1 kHz: every sample is a vertex) gets its set map from the f64 CPU
/// backend: the GPU engine's set volume is the CPU's, and summary.json says
/// where it came from.
#[test]
fn long_acceleration_sets_are_tested_in_f64() {
    let _ = gpu();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("orbit.csv");
    let mut csv = String::from("t,x,y,z\n");
    for i in 0..=6000 {
        let t = i as f64 * 1e-3;
        let w = std::f64::consts::TAU / 6.0;
        csv += &format!("{t:?},{:?},{:?},6\n", 10.0 * (w * t).cos(), 10.0 * (w * t).sin());
    }
    std::fs::write(&path, csv).unwrap();
    let volume = |backend: &str| {
        let out = dir.path().join(backend);
        assert_cmd::Command::cargo_bin("cablespace")
            .unwrap()
            .args(["volume", "-q", "--set", "grid.spacing=2", "--backend", backend, "--path-accelerations"])
            .arg(&path)
            .arg("--out")
            .arg(&out)
            .assert()
            .success();
        out
    };
    let (gpu_out, cpu_out) = (volume("gpu"), volume("cpu"));
    assert_eq!(std::fs::read(gpu_out.join("set.npy")).unwrap(), std::fs::read(cpu_out.join("set.npy")).unwrap());
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(gpu_out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["backend"].as_str().unwrap().contains("acceleration set (5999 points > 4096): cpu f64"), "{}", summary["backend"]);
}

#[derive(Debug, Default)]
struct BeyondComparison {
    nodes: usize,
    isotropic_mismatched: usize,
    capability_max_diff: f64,
    limit_mismatched: usize,
    set_mismatched: usize,
}

/// The isotropic bit, capability, limit codes and set volume of a GPU run
/// against the f64 reference. Where they differ, the f64 quantity that
/// decides them must be within the band of its threshold: the static margin
/// of m·a (bit 7), the gap between the two nearest facets (limit code), the
/// set's margin of 0 (set volume).
fn compare_beyond(s: &Scenario, out: &cablespace::backend::gpu::GpuOutput) -> BeyondComparison {
    use cablespace::physics::{StructureMatrix, Zonotope};
    let (mask, maps) = cpu_maps(s, EvalOptions { isotropic: true, capability: true, ..Default::default() });
    let eval = PoseEvaluator::new(&s.robot, &s.motion);
    let band = BAND * s.robot.tension_max;
    let g = s.grid;
    let offsets = cablespace::physics::pose::set_offsets(&s.robot, &s.motion);
    let f0 = eval.forces[0];
    let zonotope = |n: usize| {
        let (i, r) = (n % g.nx, n / g.nx);
        let x = g.node(i, r % g.ny, r / g.ny);
        StructureMatrix::at(&s.robot.four_pulleys().unwrap(), x).map(|j| Zonotope::new(&j, s.robot.tension_min, s.robot.tension_max))
    };
    let mut c = BeyondComparison { nodes: g.len(), ..Default::default() };
    let (cap64, cap32) = (maps.capability.as_ref().unwrap(), out.maps.capability.as_ref().unwrap());
    for n in 0..g.len() {
        let margin = cap64[n] as f64 * s.robot.mass;
        if (mask[n] ^ out.volume.data[n]) & 0x80 != 0 {
            c.isotropic_mismatched += 1;
            let gap = (margin - s.robot.mass * s.motion.acceleration).abs();
            assert!(gap < band, "bit 7 differs at node {n}: static margin {margin} N is {gap} N from m·a, outside the band {band} N");
        }
        assert_eq!(mask[n] & 0x7f, out.volume.data[n] & 0x7f, "bits 0-6 at node {n} (checked against their band elsewhere)");
        if cap64[n].is_finite() {
            c.capability_max_diff = c.capability_max_diff.max((cap64[n] as f64 - cap32[n] as f64).abs());
        } else {
            assert_eq!(cap64[n], cap32[n], "degenerate nodes are -inf on both");
        }
        let (l64, l32) = (maps.limit.as_ref().unwrap()[n], out.maps.limit.as_ref().unwrap()[n]);
        if l64 != l32 {
            c.limit_mismatched += 1;
            let z = zonotope(n).expect("a degenerate node has code 0 on both");
            let mut m: Vec<f64> = z.slabs.iter().map(|slab| slab.margin(f0)).collect();
            m.sort_by(f64::total_cmp);
            assert!(m[1] - m[0] < band, "limit code differs at node {n} ({l64} vs {l32}) but the nearest facets are {} N apart", m[1] - m[0]);
        }
        if let (Some(a), Some(b)) = (&maps.set, &out.maps.set)
            && a[n] != b[n]
        {
            c.set_mismatched += 1;
            let z = zonotope(n).expect("degenerate nodes are outside the set on both");
            let set_margin = offsets.iter().map(|o| z.margin(f0 + *o)).fold(f64::INFINITY, f64::min);
            assert!(set_margin.abs() < band, "set volume differs at node {n}: set margin {set_margin} N outside the band");
        }
    }
    let tolerance = BAND * s.robot.tension_max / s.robot.mass;
    assert!(c.capability_max_diff < tolerance, "capability differs by {} m/s² (tolerance {tolerance})", c.capability_max_diff);
    c
}

#[test]
fn capability_isotropic_bit_limits_and_sets_match_the_f64_reference_outside_their_bands() {
    let g = gpu();
    let all = GpuOptions { isotropic: true, capability: true, ..Default::default() };
    let mut s = table1(&["grid.spacing=0.25", "motion.acceleration_box=[2.0, 2.0, 1.0]"]);
    s.motion.set.listed = vec![DVec3::new(3.0, -1.0, 0.5), DVec3::new(-0.5, 2.5, -1.5)];
    let (out, raw) = g.run_raw(&s, all, &ProgressBar::hidden()).unwrap();
    let c = compare_beyond(&s, &out);
    // The twin computes what the shader does, word for word.
    let t = assert_twin_matches(&g, &raw, "Table 1 at 0.25 m, isotropic + capability + set");
    println!(
        "Table 1 at 0.25 m, isotropic + capability + box/list set on {}: {} nodes; bit 7 differs at {}, limit code at {} (all at near-ties), \
         set at {}; largest |a_max GPU − CPU| {:.2e} m/s²; GPU vs its CPU twin: {t}",
        g.context.adapter.describe(),
        c.nodes,
        c.isotropic_mismatched,
        c.limit_mismatched,
        c.set_mismatched,
        c.capability_max_diff
    );
    let mut rng = rng(61);
    let mut total = BeyondComparison::default();
    let mut twin_total = TwinComparison::default();
    for r in 0..10 {
        let (robot, motion) = random_robot(&mut rng);
        let mut s = scenario(robot, motion, 33, 29, 21);
        s.motion.set.half_box = Some(DVec3::new(1.0, 2.0, 0.5));
        let (out, raw) = g.run_raw(&s, all, &ProgressBar::hidden()).unwrap();
        twin_total.add(assert_twin_matches(&g, &raw, &format!("random robot {r}, isotropic + capability + box set")));
        let c = compare_beyond(&s, &out);
        total.nodes += c.nodes;
        total.isotropic_mismatched += c.isotropic_mismatched;
        total.limit_mismatched += c.limit_mismatched;
        total.set_mismatched += c.set_mismatched;
        total.capability_max_diff = total.capability_max_diff.max(c.capability_max_diff);
    }
    println!("10 random robots: {total:?}; GPU vs its CPU twin: {twin_total}");
}

/// Each combination of the shader's override constants is its own pipeline,
/// compiled on its own (what is off is compiled away, and what is left may
/// be scheduled differently): all sixteen write the twin's words, here cut
/// into slabs of at most 5,000 nodes.
#[test]
fn every_pipeline_specialisation_writes_the_twins_words_bit_for_bit() {
    let g = gpu();
    let plain = table1(&["grid.spacing=1"]);
    let mut with_set = plain.clone();
    with_set.motion.set.half_box = Some(DVec3::new(2.0, 1.0, 3.0));
    with_set.motion.set.listed = vec![DVec3::new(-4.0, 0.5, 1.0)];
    let mut total = TwinComparison::default();
    for bits in 0..16u32 {
        let options = GpuOptions {
            margin: bits & 1 != 0,
            isotropic: bits & 2 != 0,
            capability: bits & 4 != 0,
            max_slab_points: Some(5000),
            ..Default::default()
        };
        let s = if bits & 8 != 0 { &with_set } else { &plain };
        let (_, raw) = g.run_raw(s, options, &ProgressBar::hidden()).unwrap();
        assert_eq!(raw.overrides.set, bits & 8 != 0);
        assert!(raw.slabs.len() > 1);
        total.add(assert_twin_matches(&g, &raw, &format!("{:?}", raw.overrides)));
    }
    println!("16 pipeline specialisations, Table 1 at 1 m in slabs of at most 5,000 nodes: GPU vs its CPU twin: {total}");
}

/// The largest set the GPU engine sends to the shader (`MAX_SET_POINTS`
/// hull points: a half circle, every point a vertex) writes the twin's
/// words. (On lavapipe, Table 1 at 1 m with a 13,000-point half circle of
/// radius 3 m/s² in the xy-plane: 18 of 41,616 nodes have the set bit where
/// the twin has not, 25,909 set nodes against 25,891; with 11,000 points
/// none differ; the cause is not found, and the engine stops at 4,096.)
#[test]
fn the_largest_acceleration_set_the_gpu_takes_writes_the_twins_words_bit_for_bit() {
    let g = gpu();
    let mut s = table1(&["grid.spacing=2"]);
    let count = cablespace::backend::gpu::MAX_SET_POINTS;
    s.motion.set.listed = (0..count)
        .map(|i| {
            let t = i as f64 / count as f64 * std::f64::consts::PI;
            DVec3::new(3.0 * t.cos(), 3.0 * t.sin(), 0.0)
        })
        .collect();
    let options = GpuOptions { capability: true, ..Default::default() };
    let (out, raw) = g.run_raw(&s, options, &ProgressBar::hidden()).unwrap();
    assert_eq!(raw.set_offsets.len(), count, "every point of the half circle is a hull vertex");
    let t = assert_twin_matches(&g, &raw, &format!("a {count}-point set"));
    let in_set = out.maps.set.unwrap().iter().filter(|v| **v != 0).count();
    assert!(in_set > 0);
    println!("{count}-point set, Table 1 at 2 m: {in_set} nodes sustain it; GPU vs its CPU twin: {t}");
}

/// Wind (docs/model.md, "Wind"): the shader erodes every slab by the disc of
/// radius `wind_force` from the parameter block. On Table 1 with the
/// example wind (15 m/s on 0.5 m², F_w = 68.9 N) and on ten random robots
/// with random winds, the GPU's bits match the f64 reference outside the
/// band, and every word of every pipeline (bits, margins, capability, limit
/// codes, set) equals the twin's.
#[test]
fn wind_loads_match_the_cpu_reference_outside_the_band_and_the_twin_bit_for_bit() {
    use rand::RngExt;
    let g = gpu();
    let all = GpuOptions { margin: true, isotropic: true, capability: true, ..Default::default() };
    let mut cases = vec![("Table 1 with wind".to_string(), table1(&["wind.speed=15", "wind.drag_area=0.5", "motion.acceleration_box=[1.0, 1.0, 0.5]"]))];
    let mut rng = rng(1402);
    for r in 0..10 {
        let (robot, mut motion) = random_robot(&mut rng);
        let force = robot.mass * robot.gravity * rng.random_range(0.02..0.5);
        motion.wind = Some(cablespace::wind::Wind { speed_m_s: 10.0, drag_area_m2: force / 61.25, air_density_kg_m3: 1.225, force_n: force });
        motion.set.half_box = Some(DVec3::new(1.0, 0.5, 1.5));
        cases.push((format!("random robot {r} with F_w = {force:.2} N"), scenario(robot, motion, 37, 29, 23)));
    }
    let (mut voxels, mut in_band, mut mismatched, mut lost) = (0, 0, 0, 0);
    let mut twin_total = TwinComparison::default();
    for (what, s) in &cases {
        let (out, raw) = g.run_raw(s, GpuOptions::default(), &ProgressBar::hidden()).unwrap();
        assert!(raw.slabs.iter().all(|(d, _)| d.params.wind_force == s.motion.wind.unwrap().force_n as f32), "{what}: wind_force");
        twin_total.add(assert_twin_matches(&g, &raw, what));
        let reference = cpu::evaluate(s, &ProgressBar::hidden()).unwrap();
        let c = compare(s, &out.volume.data, &reference.data);
        voxels += c.voxels;
        in_band += c.in_band;
        mismatched += c.mismatched;
        let calm = cpu::evaluate(&Scenario { motion: Motion { wind: None, ..s.motion.clone() }, ..s.clone() }, &ProgressBar::hidden()).unwrap();
        lost += calm.data.iter().zip(&reference.data).filter(|(a, b)| **a & 1 != 0 && **b & 1 == 0).count();
        let (out, raw) = g.run_raw(s, all, &ProgressBar::hidden()).unwrap();
        assert!(raw.overrides.set && raw.overrides.margin && raw.overrides.capability);
        twin_total.add(assert_twin_matches(&g, &raw, &format!("{what}, every output")));
        // The f32 static margin against the f64 one.
        let (_, maps) = cpu_maps(s, EvalOptions { capability: true, ..Default::default() });
        let (a, b) = (maps.capability.unwrap(), out.maps.capability.unwrap());
        let diff = a.iter().zip(&b).filter(|(x, _)| x.is_finite()).map(|(x, y)| (*x as f64 - *y as f64).abs()).fold(0.0, f64::max);
        assert!(diff < BAND * s.robot.tension_max / s.robot.mass, "{what}: a_max differs by {diff} m/s²");
    }
    println!(
        "wind, Table 1 and 10 random robots: {voxels} voxels, {in_band} within the band, {mismatched} GPU/CPU mismatches, all within it; \
         {lost} statically feasible nodes lost to the wind; GPU vs its CPU twin: {twin_total}"
    );
    assert!(lost > 0);
}
