//! Throughput benchmark: grid-point evaluations per second (all seven load
//! cases per point) for the GPU backend, the CPU backend on all cores and on
//! one core, measured in the same run on the same grids.

use std::time::Instant;

use crate::progress::Progress;
use serde::Serialize;

use crate::backend::{cpu, gpu};
use crate::config::{self, Override, Scenario, Source};
use crate::error::{Error, Result};
use crate::load::{DYNAMIC_WORKSPACE, LoadCase};

/// The paper's mean time per tension solve (one pose, one load case), s.
pub const PAPER_SOLVE_S: f64 = 0.39e-3;

/// One backend on one grid: the best of the repeats.
#[derive(Debug, Clone, Serialize)]
pub struct Measurement {
    pub backend: String,
    pub points: usize,
    /// Best wall time of a whole evaluation (GPU: dispatch + readback), s.
    pub seconds: f64,
    pub points_per_second: f64,
    /// GPU only: best wall time of the dispatches alone (no readback), s.
    pub compute_seconds: Option<f64>,
    /// GPU only: `seconds − compute_seconds`, the readback's share, s.
    pub transfer_seconds: Option<f64>,
    pub compute_points_per_second: Option<f64>,
}

/// All backends on one grid size.
#[derive(Debug, Clone, Serialize)]
pub struct SizeReport {
    pub spacing_m: f64,
    pub points: usize,
    pub measurements: Vec<Measurement>,
}

#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    pub cpu: String,
    pub gpu: Option<String>,
    pub repeats: usize,
    pub sizes: Vec<SizeReport>,
    /// Heavy cables against straight ones on one grid, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sagging: Option<SagBench>,
    /// The backends over cable counts m (`--cables`), when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cables: Option<CablesBench>,
}

/// The sagging-cable evaluation (Table 1 with 0.05 kg/m cables) against the
/// straight-cable one on the same grid, each device in the same run.
#[derive(Debug, Clone, Serialize)]
pub struct SagBench {
    pub linear_density_kg_m: f64,
    pub spacing_m: f64,
    pub points: usize,
    /// cpu straight, cpu sagging, and gpu straight, gpu sagging with a GPU.
    pub measurements: Vec<Measurement>,
}

/// The cable density the sagging benchmark uses, kg/m.
pub const SAG_BENCH_DENSITY: f64 = 0.05;

/// The Table 1 grid spacing that gives about `points` nodes.
pub fn spacing_for(points: f64) -> Result<Scenario> {
    let nodes = |s: f64| (50.0 / s + 1.0).floor().powi(2) * ((15.0 / s + 1e-9).floor() + 1.0);
    let (mut lo, mut hi) = (1e-3f64, 50.0f64);
    for _ in 0..60 {
        let mid = (lo * hi).sqrt();
        if nodes(mid) > points { lo = mid } else { hi = mid }
    }
    let o: Override = format!("grid.spacing={hi}").parse()?;
    config::load(Source::Default, &[o])
}

fn best_of<T>(repeats: usize, mut run: impl FnMut() -> Result<T>) -> Result<f64> {
    let mut best = f64::INFINITY;
    for _ in 0..repeats.max(1) {
        let t0 = Instant::now();
        run()?;
        best = best.min(t0.elapsed().as_secs_f64());
    }
    Ok(best)
}

fn measurement(backend: &str, points: usize, seconds: f64, compute: Option<f64>) -> Measurement {
    Measurement {
        backend: backend.to_string(),
        points,
        seconds,
        points_per_second: points as f64 / seconds,
        compute_seconds: compute,
        transfer_seconds: compute.map(|c| (seconds - c).max(0.0)),
        compute_points_per_second: compute.map(|c| points as f64 / c),
    }
}

/// Run the benchmark on grids of about `sizes` nodes. `gpu`: the backend to
/// time, if any. `progress` ticks once per (size, backend).
pub fn run(sizes: &[f64], repeats: usize, gpu: Option<&gpu::GpuBackend>, progress: &dyn Progress) -> Result<BenchReport> {
    let one_core = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| Error::Internal(format!("cannot start a one-thread pool: {e}")))?;
    let hidden = crate::progress::Silent;
    progress.set_length((sizes.len() * if gpu.is_some() { 3 } else { 2 }) as u64);
    let mut reports = Vec::new();
    for &size in sizes {
        let scenario = spacing_for(size)?;
        let points = scenario.grid.len();
        let mut measurements = Vec::new();
        if let Some(g) = gpu {
            // Warm-up: first dispatches compile and allocate.
            g.run(&scenario, gpu::GpuOptions::default(), &hidden)?;
            let total = best_of(repeats, || g.run(&scenario, gpu::GpuOptions::default(), &hidden))?;
            let dispatch_only = gpu::GpuOptions { skip_readback: true, ..Default::default() };
            let compute = best_of(repeats, || g.run(&scenario, dispatch_only, &hidden))?;
            measurements.push(measurement("gpu", points, total, Some(compute.min(total))));
            progress.inc(1);
        }
        let all = best_of(repeats, || cpu::evaluate(&scenario, &hidden))?;
        measurements.push(measurement(&format!("cpu, {} threads", rayon::current_num_threads()), points, all, None));
        progress.inc(1);
        let single = best_of(repeats, || one_core.install(|| cpu::evaluate(&scenario, &hidden)))?;
        measurements.push(measurement("cpu, 1 thread", points, single, None));
        progress.inc(1);
        reports.push(SizeReport { spacing_m: scenario.grid.spacing, points, measurements });
    }
    Ok(BenchReport { cpu: cpu::describe(), gpu: gpu.map(|g| g.describe()), repeats, sizes: reports, sagging: None, cables: None })
}

/// Heavy against straight cables on a grid of about `size` nodes, on the
/// CPU (all cores) and the GPU when given; every case of every node.
pub fn run_sagging(size: f64, repeats: usize, gpu: Option<&gpu::GpuBackend>) -> Result<SagBench> {
    let hidden = crate::progress::Silent;
    let straight = spacing_for(size)?;
    let heavy = straight.with_cable_density(SAG_BENCH_DENSITY)?;
    let points = straight.grid.len();
    let mut measurements = Vec::new();
    let threads = rayon::current_num_threads();
    let cpu_straight = best_of(repeats, || cpu::evaluate(&straight, &hidden))?;
    let threads = if threads == 1 { "1 thread".to_string() } else { format!("{threads} threads") };
    measurements.push(measurement(&format!("cpu, {threads}, straight"), points, cpu_straight, None));
    let cpu_heavy = best_of(repeats, || cpu::evaluate(&heavy, &hidden))?;
    measurements.push(measurement(&format!("cpu, {threads}, sagging"), points, cpu_heavy, None));
    if let Some(g) = gpu {
        g.run(&straight, gpu::GpuOptions::default(), &hidden)?;
        let t = best_of(repeats, || g.run(&straight, gpu::GpuOptions::default(), &hidden))?;
        measurements.push(measurement("gpu, straight", points, t, None));
        g.run_sagging(&heavy, &hidden)?;
        let t = best_of(repeats, || g.run_sagging(&heavy, &hidden))?;
        measurements.push(measurement("gpu, sagging", points, t, None));
    }
    Ok(SagBench { linear_density_kg_m: SAG_BENCH_DENSITY, spacing_m: straight.grid.spacing, points, measurements })
}

impl SagBench {
    /// A Markdown table: points/s and each sagging row's ratio to the
    /// straight row of its device.
    pub fn to_markdown(&self) -> String {
        let mut t = format!(
            "Heavy cables ({} kg/m) against straight ones, Table 1 at {:.4} m ({} points, 7 cases each):\n\n| backend | time (s) | points/s | vs straight on the same device |\n|---|---|---|---|\n",
            self.linear_density_kg_m, self.spacing_m, self.points
        );
        for m in &self.measurements {
            let device = m.backend.rsplit_once(", ").map_or(m.backend.as_str(), |(d, _)| d);
            let straight = self.measurements.iter().find(|s| s.backend == format!("{device}, straight"));
            let ratio = straight.map_or(f64::NAN, |s| m.points_per_second / s.points_per_second);
            t.push_str(&format!("| {} | {:.4} | {:.3e} | {:.4}× |\n", m.backend, m.seconds, m.points_per_second, ratio));
        }
        t
    }
}

impl BenchReport {
    /// A Markdown table (the one in README.md).
    pub fn to_markdown(&self) -> String {
        let mut t = String::new();
        t.push_str("| grid points | spacing (m) | backend | time (s) | points/s | compute only (s) | readback (s) | vs CPU all cores |\n");
        t.push_str("|---|---|---|---|---|---|---|---|\n");
        for s in &self.sizes {
            let cpu_all = s.measurements.iter().find(|m| m.backend.starts_with("cpu,") && !m.backend.ends_with("1 thread"));
            for m in &s.measurements {
                let ratio = cpu_all.map(|c| m.points_per_second / c.points_per_second).unwrap_or(f64::NAN);
                let opt = |v: Option<f64>| v.map(|v| format!("{v:.4}")).unwrap_or_else(|| "–".into());
                t.push_str(&format!(
                    "| {} | {:.4} | {} | {:.4} | {:.3e} | {} | {} | {:.2}× |\n",
                    s.points,
                    s.spacing_m,
                    m.backend,
                    m.seconds,
                    m.points_per_second,
                    opt(m.compute_seconds),
                    opt(m.transfer_seconds),
                    ratio
                ));
            }
        }
        t
    }
}

/// Rigs of m pulleys evenly on a ring for the m-cable benchmark: the ring
/// through Table 1's corners (radius 25√2 m about the centre, so m = 4 puts
/// the pulleys at (±25, ±25)), 15 m high, alternately 16 m and 14 m (no
/// two cables coplanar at every pose).
pub fn ring_pulleys(m: usize) -> Vec<glam::DVec3> {
    let radius = 25.0 * std::f64::consts::SQRT_2;
    (0..m)
        .map(|i| {
            let a = std::f64::consts::FRAC_PI_4 + std::f64::consts::TAU * i as f64 / m as f64;
            let h = if i % 2 == 0 { 16.0 } else { 14.0 };
            glam::DVec3::new(radius * a.cos(), radius * a.sin(), h)
        })
        .collect()
}

/// Feasible nodes per load case (bit order of [`LoadCase`]), static and
/// dynamic (all seven cases).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct CaseCounts {
    pub per_case: [usize; 7],
    #[serde(rename = "static")]
    pub static_nodes: usize,
    pub dynamic: usize,
}

impl CaseCounts {
    fn of_masks(masks: &[u8]) -> Self {
        let mut per_case = [0; 7];
        let mut dynamic = 0;
        for &m in masks {
            for (b, c) in per_case.iter_mut().enumerate() {
                *c += ((m >> b) & 1) as usize;
            }
            dynamic += (m & DYNAMIC_WORKSPACE == DYNAMIC_WORKSPACE) as usize;
        }
        CaseCounts { per_case, static_nodes: per_case[0], dynamic }
    }
}

/// One m of the m-cable benchmark.
#[derive(Debug, Clone, Serialize)]
pub struct CablesRow {
    pub cables: usize,
    pub pulleys_m: Vec<[f64; 3]>,
    /// The CPU backend as a run uses it (m = 4: the four-cable SIMD kernel;
    /// otherwise the m-cable facets), all cores: best wall time, s.
    pub cpu_seconds: f64,
    pub cpu_points_per_second: f64,
    /// CPU points/s against m = 4 (when 4 is in the list).
    pub cpu_vs_m4: Option<f64>,
    /// The GPU backend (m = 4: the four-cable kernel; otherwise the m-cable
    /// kernel), dispatch and readback, when there is an adapter.
    pub gpu_seconds: Option<f64>,
    pub gpu_points_per_second: Option<f64>,
    pub gpu_vs_m4: Option<f64>,
    /// The m-cable kernel as one pipeline for every m (the cable count read
    /// from the parameters) instead of one compiled for this m, as runs
    /// use; `None` at m = 4 and without a GPU.
    pub gpu_one_for_all_points_per_second: Option<f64>,
    /// The CPU backend's counts, and the GPU's (f32 can differ within the
    /// margin band; the table gives the difference).
    pub counts: CaseCounts,
    pub gpu_counts: Option<CaseCounts>,
}

/// The backends on one Table 1 grid for each m: rigs of m pulleys on the
/// ring through Table 1's corners ([`ring_pulleys`]); also the general
/// m-cable core run at m = 4 against the four-cable CPU kernel.
#[derive(Debug, Clone, Serialize)]
pub struct CablesBench {
    pub threads: usize,
    pub gpu: Option<String>,
    pub spacing_m: f64,
    pub points: usize,
    pub rows: Vec<CablesRow>,
    /// The m-cable core (physics::many_cables) on the m = 4 ring rig: what
    /// the four-cable kernel saves, and a check that both count alike.
    pub general_core_m4: Measurement,
    /// Its points/s over the four-cable CPU kernel's.
    pub general_core_m4_vs_four_cable: f64,
    pub general_core_m4_counts_agree: bool,
}

/// The bitmasks of every node of `scenario`'s grid by the m-cable core, for
/// the rig with `pulleys` and the scenario's mass, limits, acceleration and
/// external force; rayon over rows as the CPU backend.
pub fn many_cable_masks(scenario: &Scenario, pulleys: &[glam::DVec3]) -> Result<Vec<u8>> {
    use crate::physics::dynamics::point_mass_force;
    use crate::physics::many_cables::Rig;
    use rayon::prelude::*;
    let r = &scenario.robot;
    let m = pulleys.len();
    let rig = Rig::new(pulleys.to_vec(), vec![r.tension_min; m], vec![r.tension_max; m]).map_err(|e| Error::Internal(e.to_string()))?;
    let forces: Vec<glam::DVec3> =
        LoadCase::ALL.iter().map(|c| point_mass_force(r.mass, r.gravity, c.acceleration(scenario.motion.acceleration), r.external_force)).collect();
    let grid = scenario.grid;
    let mut out = crate::volume::allocate_zeroed::<u8>(grid.len())?;
    if grid.is_empty() {
        return Ok(out);
    }
    out.par_chunks_mut(grid.nx).with_min_len(4).enumerate().for_each(|(row, line)| {
        let (j, k) = (row % grid.ny, row / grid.ny);
        for (i, mask) in line.iter_mut().enumerate() {
            *mask = rig.pose(grid.node(i, j, k)).map_or(0, |p| forces.iter().enumerate().fold(0u8, |acc, (b, f)| acc | ((p.verdict(*f).feasible as u8) << b)));
        }
    });
    Ok(out)
}

/// The Table 1 scenario of the grid `base` on the ring rig of `m` cables.
fn ring_scenario(base: &Scenario, m: usize) -> Scenario {
    let mut s = base.clone();
    s.robot.pulleys = ring_pulleys(m);
    s
}

/// Time the CPU and (when `gpu`) GPU backends for each m of `cables`
/// (3..=16, checked by the caller) on the Table 1 grid of about `size`
/// nodes, all in this one run.
pub fn run_cables(cables: &[usize], size: f64, repeats: usize, gpu: Option<&gpu::GpuBackend>) -> Result<CablesBench> {
    let hidden = crate::progress::Silent;
    let base = spacing_for(size)?;
    let points = base.grid.len();
    let threads = rayon::current_num_threads();
    let mut rows = Vec::new();
    for &m in cables {
        let s = ring_scenario(&base, m);
        let mut counts = None;
        let cpu_seconds = best_of(repeats, || {
            counts = Some(CaseCounts::of_masks(&cpu::evaluate(&s, &hidden)?.data));
            Ok(())
        })?;
        let (mut gpu_seconds, mut gpu_counts, mut one_for_all) = (None, None, None);
        if let Some(g) = gpu {
            let mut c = None;
            let seconds = best_of(repeats, || {
                let masks = if m == 4 {
                    g.run(&s, gpu::GpuOptions::default(), &hidden)?.volume.data
                } else {
                    // As a run does it: the pipeline compiled for this m.
                    g.run_many_cables(&s, gpu::many_cables::ManyOptions { specialised: true, ..Default::default() }, &hidden)?.volume.data
                };
                c = Some(CaseCounts::of_masks(&masks));
                Ok(())
            })?;
            gpu_seconds = Some(seconds);
            gpu_counts = c;
            if m != 4 {
                let general = gpu::many_cables::ManyOptions::default();
                let t = best_of(repeats, || Ok(g.run_many_cables(&s, general, &hidden)?.volume.data.len()))?;
                one_for_all = Some(points as f64 / t);
            }
        }
        rows.push(CablesRow {
            cables: m,
            pulleys_m: s.robot.pulleys.iter().map(|p| p.to_array()).collect(),
            cpu_seconds,
            cpu_points_per_second: points as f64 / cpu_seconds,
            cpu_vs_m4: None,
            gpu_seconds,
            gpu_points_per_second: gpu_seconds.map(|t| points as f64 / t),
            gpu_vs_m4: None,
            gpu_one_for_all_points_per_second: one_for_all,
            counts: counts.expect("best_of runs at least once"),
            gpu_counts,
        });
    }
    let m4 = rows.iter().find(|r| r.cables == 4).map(|r| (r.cpu_points_per_second, r.gpu_points_per_second));
    for r in &mut rows {
        r.cpu_vs_m4 = m4.map(|(c, _)| r.cpu_points_per_second / c);
        r.gpu_vs_m4 = m4.and_then(|(_, g)| Some(r.gpu_points_per_second? / g?));
    }
    // The general core at m = 4 against the four-cable kernel.
    let four = ring_scenario(&base, 4);
    let (mut general, mut kernel) = (None, None);
    let general_s = best_of(repeats, || {
        general = Some(CaseCounts::of_masks(&many_cable_masks(&four, &four.robot.pulleys)?));
        Ok(())
    })?;
    let kernel_s = best_of(repeats, || {
        kernel = Some(CaseCounts::of_masks(&cpu::evaluate(&four, &hidden)?.data));
        Ok(())
    })?;
    Ok(CablesBench {
        threads,
        gpu: gpu.map(|g| g.describe()),
        spacing_m: base.grid.spacing,
        points,
        rows,
        general_core_m4: measurement(&format!("m-cable core at m = 4, {threads} threads"), points, general_s, None),
        general_core_m4_vs_four_cable: kernel_s / general_s,
        general_core_m4_counts_agree: general == kernel,
    })
}

impl CablesBench {
    /// A Markdown table: one row per m.
    pub fn to_markdown(&self) -> String {
        let mut t = format!(
            "Rigs of m cables: m pulleys evenly on the ring through Table 1's corners, alternately 16 m and 14 m high; Table 1's mass, limits and a; \
             Table 1 grid at {:.4} m ({} points, 7 cases each). CPU: {} threads (m = 4 the four-cable SIMD kernel, otherwise the m-cable facets); \
             GPU: {} (m = 4 the four-cable kernel, otherwise the m-cable kernel compiled for that m; also as one pipeline for every m), dispatch and readback:\n\n",
            self.spacing_m,
            self.points,
            self.threads,
            self.gpu.as_deref().unwrap_or("none")
        );
        t.push_str("| m | CPU points/s | CPU vs m = 4 | GPU points/s | GPU vs m = 4 | GPU, one pipeline for all m | static | dynamic | GPU counts |\n|---|---|---|---|---|---|---|---|---|\n");
        let ratio = |v: Option<f64>| v.map_or_else(|| "–".into(), |v| format!("{v:.3}×"));
        let rate = |v: Option<f64>| v.map_or_else(|| "–".into(), |v| format!("{v:.3e}"));
        for r in &self.rows {
            let agree = match &r.gpu_counts {
                None => "–".to_string(),
                Some(c) if *c == r.counts => "equal".to_string(),
                Some(c) => format!("dynamic {:+}", c.dynamic as i64 - r.counts.dynamic as i64),
            };
            t.push_str(&format!(
                "| {} | {:.3e} | {} | {} | {} | {} | {} | {} | {agree} |\n",
                r.cables,
                r.cpu_points_per_second,
                ratio(r.cpu_vs_m4),
                rate(r.gpu_points_per_second),
                ratio(r.gpu_vs_m4),
                rate(r.gpu_one_for_all_points_per_second),
                r.counts.static_nodes,
                r.counts.dynamic
            ));
        }
        t.push_str(&format!(
            "\nThe m-cable core at m = 4: {:.3e} points/s, {:.3}× the four-cable CPU kernel on the same rig and grid; counts {}\n",
            self.general_core_m4.points_per_second,
            self.general_core_m4_vs_four_cable,
            if self.general_core_m4_counts_agree { "agree in every case" } else { "DIFFER" }
        ));
        t
    }
}
