//! The m-cable kernel (`shaders/many_cables.wgsl`) on a real adapter
//! (lavapipe on CI): every word it writes equals its CPU twin's, bit for
//! bit, over random rigs of 3 to 16 cables (per-cable limits, wind); its
//! masks equal the f64 CPU reference except at voxels within a stated band
//! of a facet, counted and reported; and the plan runs m-cable rigs on it.

mod common;

use cablespace::backend::gpu::many_cables::{ManyOptions, ManyRawRun, twin_run};
use cablespace::backend::{EvalOptions, Engine, cpu};
use cablespace::config::{Scenario, Source, load};
use cablespace::physics::PoseEvaluator;
use indicatif::ProgressBar;
use rand::RngExt;

/// A random rig of `m` cables on a jittered ring, its grid of about
/// 24 × 24 × 10 nodes over the pulleys (the ground to the lowest pulley).
fn random_rig(rng: &mut rand::rngs::StdRng, m: usize, index: usize) -> Scenario {
    let radius = rng.random_range(15.0..40.0);
    let height = rng.random_range(8.0..25.0);
    let pulleys: Vec<String> = (0..m)
        .map(|i| {
            let th = std::f64::consts::TAU * (i as f64 + rng.random_range(-0.2..0.2)) / m as f64;
            let r = radius * rng.random_range(0.85..1.15);
            let z: f64 = height * rng.random_range(0.8..1.2);
            format!("[{:.3}, {:.3}, {:.3}]", r * th.cos(), r * th.sin(), z)
        })
        .collect();
    let mass: f64 = rng.random_range(5.0..80.0);
    let w = mass * 9.8;
    let t_min = (rng.random_range(0.0..0.1) * w).round();
    let t_max = (w * rng.random_range(1.0..6.0)).round();
    let (lo, hi) = if index % 2 == 1 {
        let each = |v: f64, rng: &mut rand::rngs::StdRng| (0..m).map(|_| format!("{:.0}", v * rng.random_range(0.7..1.3))).collect::<Vec<_>>().join(", ");
        (format!("[{}]", each(t_min.max(1.0), rng)), format!("[{}]", each(t_max, rng)))
    } else {
        (format!("{t_min}"), format!("{t_max}"))
    };
    let wind = if index % 3 == 2 { format!("[wind]\nspeed = {:.1}\ndrag_area = 0.5\n", rng.random_range(3.0..12.0)) } else { String::new() };
    let text = format!(
        "[robot]\npulleys = [{}]\nmass = {mass:.2}\ntension_min = {lo}\ntension_max = {hi}\n[motion]\nacceleration = {:.1}\n[grid]\nspacing = {:.2}\n{wind}",
        pulleys.join(", "),
        rng.random_range(0.5..3.0),
        2.0 * radius / 23.0
    );
    load(Source::Text { name: "random rig", text: &text }, &[]).unwrap_or_else(|e| panic!("{text}\n{e}"))
}

/// Every slab's words from the GPU against the twin's, bit for bit.
fn assert_twin_matches(s: &Scenario, options: ManyOptions, raw: &ManyRawRun, what: &str) {
    let g = common::gpu();
    let (_, twin) = twin_run(s, options, &g.context.limits).unwrap();
    assert_eq!(raw.slabs.len(), twin.slabs.len(), "{what}");
    for ((d, gpu), (dt, cpu)) in raw.slabs.iter().zip(&twin.slabs) {
        assert_eq!(d, dt, "{what}: dispatches differ");
        assert_eq!(gpu.masks, cpu.masks, "{what}: mask words differ");
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&gpu.margins), bits(&cpu.margins), "{what}: margin words differ");
    }
}

#[test]
fn random_rigs_of_3_to_16_cables_match_the_twin_bit_for_bit_and_the_f64_reference_outside_the_band() {
    let g = common::gpu();
    let mut rng = common::rng(41);
    let (mut nodes, mut differ) = (0usize, 0usize);
    // Every cable count from 3 to 16 but four (the four-cable kernel's), and
    // a few again; every other rig also on the pipeline of the one-for-all
    // kind against the one specialised to its count: the same words.
    for (index, m) in (3..=16).filter(|m| *m != 4).chain([3, 6, 8]).enumerate() {
        let s = random_rig(&mut rng, m, index);
        let what = format!("rig {index} ({m} cables{})", if s.motion.wind.is_some() { ", wind" } else { "" });
        let options = ManyOptions { margin: true, max_slab_points: Some(1500), specialised: true };
        let (out, raw) = g.run_many_cables_raw(&s, options, &ProgressBar::hidden()).unwrap();
        assert!(raw.slabs.len() > 1, "{what}: slabs");
        assert_twin_matches(&s, options, &raw, &what);
        assert_eq!(raw.overrides.fixed_cables, m as u32);
        if index % 2 == 1 {
            let general = ManyOptions { specialised: false, ..options };
            let (_, raw_general) = g.run_many_cables_raw(&s, general, &ProgressBar::hidden()).unwrap();
            assert_eq!(raw_general.overrides.fixed_cables, 0);
            for ((_, a), (_, b)) in raw_general.slabs.iter().zip(&raw.slabs) {
                assert_eq!(a.masks, b.masks, "{what}: the one-for-all pipeline writes other masks");
                assert_eq!(a.margins.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), b.margins.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), "{what}: other margins");
            }
        }
        // The f32 masks against the f64 reference: equal except within
        // 1e-4·t_max of a facet (the f32 rounding of the projections).
        let reference = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
        let eval = PoseEvaluator::new(&s.robot, &s.motion);
        let band = 1e-4 * s.robot.tension_max;
        let mut here = 0;
        for n in 0..s.grid.len() {
            if out.volume.data[n] != reference.data[n] {
                here += 1;
                let closest = eval.margins_at(s.grid.position(n)).iter().fold(f64::INFINITY, |a, m| a.min(m.abs()));
                assert!(closest < band, "{what}: f32 and f64 differ at node {n} with every margin ≥ {closest} N");
            }
        }
        let held = reference.data.iter().filter(|m| **m & 1 != 0).count();
        println!("{what}: {} nodes, {held} static; f32 vs f64: {here} differ, all within {band:.3} N of a facet", s.grid.len());
        nodes += s.grid.len();
        differ += here;
    }
    println!("m-cable kernel vs f64 reference: {differ} of {nodes} voxels differ, all within the band");
    assert!(differ * 1000 < nodes, "{differ} of {nodes} voxels differ");
}

#[test]
fn the_plan_runs_m_cable_rigs_on_the_gpu_kernel_and_the_other_maps_in_f64() {
    let g = common::gpu();
    let text = std::fs::read_to_string("assets/rigs/indoor-3-cable.toml").unwrap();
    let s = load(Source::Text { name: "indoor", text: &text }, &["grid.spacing=0.5".parse().unwrap()]).unwrap();
    let engine = Engine::gpu(g);
    let options = EvalOptions { margin: true, isotropic: true, capability: true, ..Default::default() };
    let plan = engine.plan(&s, options).unwrap();
    assert_eq!(plan.volume.device, cablespace::backend::DeviceKind::Gpu);
    assert_eq!(plan.maps.as_ref().map(|m| m.device), Some(cablespace::backend::DeviceKind::Cpu));
    assert!(plan.reasons().iter().any(|r| r.contains("the m-cable kernel computes the bitmask and the margin")), "{:?}", plan.reasons());
    let e = engine.run(&s, plan, &ProgressBar::hidden()).unwrap();
    // The bitmask is the kernel's (bit 7 set from the f64 isotropic test),
    // the maps the CPU backend's.
    let Some(gpu) = engine.gpu_backend() else { unreachable!() };
    let kernel = gpu.run_many_cables(&s, ManyOptions { margin: true, ..Default::default() }, &ProgressBar::hidden()).unwrap();
    let mut cpu_volume = kernel.volume.clone();
    let cpu_maps = cpu::maps(&s, &EvalOptions { margin: false, ..options }, &mut cpu_volume, &ProgressBar::hidden()).unwrap();
    assert_eq!(e.volume.data, cpu_volume.data);
    assert_eq!(e.maps.capability, cpu_maps.capability);
    assert_eq!(e.maps.margin.map(|m| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>()), kernel.margin.map(|m| m.iter().map(|v| v.to_bits()).collect()));
    assert!(e.maps.limit.is_none(), "no limit-code map for three cables");
}

#[test]
fn the_cli_runs_an_eight_cable_rig_on_the_gpu() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gpu");
    let run = std::process::Command::new(assert_cmd::cargo::cargo_bin("cablespace"))
        .args(["volume", "--backend", "gpu", "--config", "assets/rigs/heavy-lift-8-cable.toml", "--set", "grid.spacing=2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["backend"].as_str().unwrap().starts_with("gpu"), "{}", summary["backend"]);
    let cpu_out = dir.path().join("cpu");
    let run = std::process::Command::new(assert_cmd::cargo::cargo_bin("cablespace"))
        .args(["volume", "--backend", "cpu", "--config", "assets/rigs/heavy-lift-8-cable.toml", "--set", "grid.spacing=2", "--out"])
        .arg(&cpu_out)
        .output()
        .unwrap();
    assert!(run.status.success());
    let cpu: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(cpu_out.join("summary.json")).unwrap()).unwrap();
    let (a, b) = (summary["counts"]["dynamic"].as_i64().unwrap(), cpu["counts"]["dynamic"].as_i64().unwrap());
    println!("8-cable rig at 2 m: dynamic {a} nodes on the GPU, {b} on the CPU");
    assert!((a - b).abs() * 1000 <= b, "{a} vs {b}");
}
