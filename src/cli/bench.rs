//! `cablespace bench`: throughput of each backend on Table 1 grids.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use cablespace::backend::BackendChoice;
use cablespace::output::OutputDir;

use super::common::{usage, backend_parser, emit, progress_bar, select_engine_for};

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Approximate grid sizes (nodes) of Table 1 grids, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1e5,1e6,1e7,3e7")]
    pub sizes: Vec<f64>,
    /// Repeats per measurement (the best is reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub repeat: u32,
    /// auto: include the GPU when an adapter exists; cpu: CPU only; gpu: require it.
    #[arg(long, default_value = "auto", value_parser = backend_parser())]
    pub backend: BackendChoice,
    /// GPU adapter name (part of it), as for `volume`.
    #[arg(long, value_name = "NAME")]
    pub adapter: Option<String>,
    /// Grid size (nodes) of the sagging-cable benchmark: Table 1 with 0.05 kg/m cables against straight ones on the same grid, CPU and GPU (0: skip it).
    #[arg(long, value_name = "NODES", default_value_t = 2e4)]
    pub sag_size: f64,
    /// Also time rigs of m cables for each m in LIST (3 to 16, comma-separated) on the smallest --sizes grid: the CPU and GPU backends, each against m = 4, and the general m-cable core against the four-cable CPU kernel.
    #[arg(long, value_name = "LIST")]
    pub cables: Option<String>,
    /// Also write the results as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

pub fn run(args: &BenchArgs, quiet: bool) -> Result<()> {
    if let Some(bad) = args.sizes.iter().find(|s| !(s.is_finite() && **s >= 1.0 && **s <= 2e9)) {
        return Err(usage(format!("--sizes: {bad} is not a grid size between 1 and 2e9 nodes")));
    }
    if !(args.sag_size.is_finite() && (args.sag_size == 0.0 || (1.0..=1e8).contains(&args.sag_size))) {
        return Err(usage(format!("--sag-size {} is not 0 or a grid size between 1 and 1e8 nodes", args.sag_size)));
    }
    let cables = match &args.cables {
        Some(list) => Some(cable_counts(list)?),
        None => None,
    };
    // Check the JSON destination before the benchmark, not after.
    let out = match &args.json {
        Some(path) => Some(OutputDir::for_file(path)?),
        None => None,
    };
    // The benchmark measures whatever GPU adapter there is, software ones
    // included: auto here means "the GPU too, when one exists".
    let engine = match args.backend {
        BackendChoice::Auto => match cablespace::backend::Engine::select(BackendChoice::Gpu, args.adapter.as_deref()) {
            Err(cablespace::Error::NoGpuAdapter(_)) => select_engine_for(BackendChoice::Cpu, None, quiet)?,
            other => other?,
        },
        choice => select_engine_for(choice, args.adapter.as_deref(), quiet)?,
    };
    let gpu = engine.gpu_backend();
    let bar = progress_bar(quiet, "bench");
    let mut report = cablespace::bench::run(&args.sizes, args.repeat as usize, gpu, &bar)?;
    if args.sag_size > 0.0 {
        report.sagging = Some(cablespace::bench::run_sagging(args.sag_size, args.repeat as usize, gpu)?);
    }
    if let Some(list) = &cables {
        let smallest = args.sizes.iter().copied().reduce(f64::min).unwrap_or(1e5);
        report.cables = Some(cablespace::bench::run_cables(list, smallest, args.repeat as usize, gpu)?);
    }
    bar.finish_and_clear();
    let mut t = String::new();
    writeln!(t, "CPU: {}", report.cpu)?;
    writeln!(t, "GPU: {}", report.gpu.as_deref().unwrap_or("none"))?;
    writeln!(t, "best of {} runs; 7 load cases per grid point\n", report.repeats)?;
    t.push_str(&report.to_markdown());
    if let Some(last) = report.sizes.last() {
        let fastest = last.measurements.iter().map(|m| m.points_per_second).fold(0.0, f64::max);
        let per_solve = 1.0 / (fastest * 7.0);
        writeln!(
            t,
            "\nlargest grid: fastest backend {:.3e} points/s = {:.2e} s per tension solve (one pose, one load case), {:.0}× faster than the paper's 0.39 ms",
            fastest,
            per_solve,
            cablespace::bench::PAPER_SOLVE_S / per_solve
        )?;
    }
    if let Some(s) = &report.sagging {
        writeln!(t)?;
        t.push_str(&s.to_markdown());
    }
    if let Some(c) = &report.cables {
        writeln!(t)?;
        t.push_str(&c.to_markdown());
    }
    // The table first: a failing JSON write must not lose the measurements.
    emit(&t)?;
    if let Some((dir, name)) = out {
        dir.write(&name, (serde_json::to_string_pretty(&report)? + "\n").as_bytes())?;
        dir.commit(None)?;
    }
    Ok(())
}

/// `--cables LIST`: cable counts m, each within 3..=16, at least one.
fn cable_counts(list: &str) -> Result<Vec<usize>> {
    use cablespace::physics::many_cables::{MAX_CABLES, MIN_CABLES};
    let range = format!("{MIN_CABLES}..={MAX_CABLES}");
    if list.trim().is_empty() {
        return Err(usage(format!("--cables: the list is empty; give cable counts m in {range}, e.g. --cables 3,4,6")));
    }
    list.split(',')
        .map(|item| match item.trim().parse::<usize>() {
            Ok(m) if (MIN_CABLES..=MAX_CABLES).contains(&m) => Ok(m),
            _ => Err(usage(format!("--cables: '{}' is not a cable count in {range} (the m-cable core takes {MIN_CABLES} to {MAX_CABLES} cables)", item.trim()))),
        })
        .collect()
}
