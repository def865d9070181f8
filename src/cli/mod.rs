//! Command-line interface, the ripgrep way: clap types (one file per
//! command), validated before any work, over the library; text formatting
//! in [`format`]; what every command shares in [`common`].

use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};

mod batch;
mod bench;
mod common;
mod compare;
mod coverage;
mod design;
mod footprint_sweep;
mod format;
mod import;
mod info;
mod path;
mod report;
mod sag;
mod sections;
mod tensions;
mod volume;

pub use common::{hint, is_user_error, parse_failure};

#[derive(Debug, Parser)]
#[command(
    name = "cablespace",
    version,
    about = "Workspace explorer for four-cable camera robots (Spidercam/Skycam-style)",
    long_about = "Computes the static and dynamic workspaces of a four-cable point-mass camera robot \
                  (Yu, Qiu & Su 2013) on a grid, as a bitmask volume plus a summary. With no --config \
                  every command uses the paper's Table 1 robot.",
    after_help = "Exit codes: 0 success; 1 a check that found a problem (check-path: an infeasible sample; min-mast-height, design: no value \
                  in the range does) or a device failure; 2 invalid input (config, flags, grid too large, unwritable output); 130 interrupted."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Print nothing but errors (no progress bar, no summary).
    #[arg(long, short, global = true)]
    pub quiet: bool,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// The main job: volume, summary and every section figure of the robot (default: Table 1) into ./out.
    Run(sections::RunArgs),
    /// The report page (report.html) of a results directory: rig, findings, volumes, coverage, capability, winch sizing and every figure, self-contained.
    Report(report::ReportArgs),
    /// Two rigs side by side: volumes, coverage, capability, winch figures, where their workspaces differ (figures, difference.npy) and compare.html; configs are run first.
    Compare(compare::CompareArgs),
    /// Compute the workspace bitmask volume: writes DIR/workspace.{npy,vti,nrrd} and DIR/summary.json.
    Volume(volume::VolumeArgs),
    /// Section figures and data: top surfaces, 3-D view, transversals, ground footprint versus mast height.
    Sections(sections::SectionsArgs),
    /// Coverage at working heights: horizontal sections of the workspace, their area, extent in x and y, largest rectangle and pitch coverage.
    Coverage(coverage::CoverageArgs),
    /// What sagging cables do to the workspace: heavy against straight cables side by side, and the volumes over a range of cable densities.
    Sag(sag::SagArgs),
    /// Ground footprint (z = 0) of the static and dynamic workspaces for a range of mast heights.
    FootprintSweep(footprint_sweep::SweepArgs),
    /// Cable lengths, λ interval, minimum 2-norm tensions and margin at one pose, for each load case.
    Tensions(tensions::TensionsArgs),
    /// Print the effective configuration (file plus --set overrides) as TOML.
    Config(common::ScenarioArgs),
    /// List the GPU adapters found (name, backend, type, driver, limits) and the CPU backend.
    Info(info::InfoArgs),
    /// Throughput of the GPU backend, the CPU backend on all cores and on one core, in one run.
    Bench(bench::BenchArgs),
    /// Run a study (base robot plus sweep axes or variants): one row per variant in results.csv/json; resumable.
    Batch(batch::BatchArgs),
    /// Merge the variant results of batch output directories (shards) into results.csv/json.
    Merge(batch::MergeArgs),
    /// Convert a CASPR cables file or a WireX .wcrfx into a cablespace robot config (TOML).
    Import(import::ImportArgs),
    /// Check a camera move (CSV of t,x,y,z): feasibility, tensions and margin per sample; exit 1 if infeasible.
    CheckPath(path::CheckPathArgs),
    /// The lowest mast height whose dynamic ground footprint reaches a required side (bisection over H).
    MinMastHeight(design::MinMastHeightArgs),
    Design(design::DesignArgs),
}

/// Run the command; every handler returns its exit code.
pub fn run(cli: Cli) -> Result<ExitCode> {
    if !cli.quiet {
        for w in cablespace::backend::environment_warnings() {
            common::note(format!("warning: {w}"))?;
        }
    }
    let quiet = cli.quiet;
    let ok = |r: Result<()>| r.map(|()| ExitCode::SUCCESS);
    match cli.command {
        Command::Run(args) => ok(sections::run_main_job(&args, quiet)),
        Command::Sections(args) => ok(sections::run(&args, quiet)),
        Command::Volume(args) => ok(volume::run(&args, quiet)),
        Command::Report(args) => ok(report::run(&args, quiet)),
        Command::Compare(args) => ok(compare::run(&args, quiet)),
        Command::Coverage(args) => ok(coverage::run(&args, quiet)),
        Command::Sag(args) => ok(sag::run(&args, quiet)),
        Command::FootprintSweep(args) => ok(footprint_sweep::run(&args, quiet)),
        Command::Tensions(args) => ok(tensions::run(&args)),
        Command::Config(args) => ok(common::emit(&args.load()?.config().to_toml())),
        Command::Info(args) => ok(info::run(&args)),
        Command::Bench(args) => ok(bench::run(&args, quiet)),
        Command::Batch(args) => ok(batch::run(&args, quiet)),
        Command::Merge(args) => ok(batch::merge(&args, quiet)),
        Command::Import(args) => ok(import::run(&args, quiet)),
        Command::CheckPath(args) => path::check_path(&args, quiet),
        Command::MinMastHeight(args) => design::min_mast_height_cmd(&args),
        Command::Design(args) => design::design_cmd(&args, quiet),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 1024, ..ProptestConfig::default() })]

        /// Any command line parses into the command it names first, or is
        /// a clap error with exit code 2 (none panics); a backend or format
        /// it accepts is one of the listed names.
        #[test]
        fn any_command_line_parses_or_is_an_error(args in prop::collection::vec(prop::sample::select(vec![
            "run", "volume", "tensions", "config", "info", "bench", "batch", "merge", "sections", "footprint-sweep",
            "--set", "robot.mass=2", "grid.spacing=nan", "=", "--at", "1,2,3", "-1,2", "--backend", "gpu", "cpu",
            "--format", "npy,vti", "nrrd,stl", "--heights", "1:15:0.5", "15:1", "--shard", "0/2", "3/2", "--out",
            "x", "--margin", "-q", "--repeat", "0", "--sizes", "1e5,abc", "--json", "--adapter", "", "\u{0}", "--",
        ]), 0..8)) {
            let mut argv = vec!["cablespace"];
            argv.extend(args.iter().copied());
            match Cli::try_parse_from(&argv) {
                Ok(cli) => {
                    // The subcommand: the first word that is not the global -q.
                    let first = args.iter().copied().find(|a| *a != "-q").unwrap_or_default();
                    let name = format!("{:?}", cli.command).to_lowercase().replace('"', "");
                    prop_assert!(name.starts_with(&first.replace('-', "")), "{argv:?} parsed as {name}");
                    let backend = match &cli.command {
                        Command::Volume(a) => Some(a.engine.backend),
                        Command::Batch(a) => Some(a.engine.backend),
                        _ => None,
                    };
                    if let Some(b) = backend {
                        let i = args.iter().rposition(|a| *a == "--backend").map(|i| args[i + 1]).unwrap_or("auto");
                        prop_assert_eq!(b, i.parse::<cablespace::backend::BackendChoice>().unwrap());
                    }
                }
                Err(e) => {
                    use clap::error::ErrorKind::*;
                    let informational = matches!(e.kind(), DisplayHelp | DisplayVersion | DisplayHelpOnMissingArgumentOrSubcommand);
                    prop_assert!(informational || e.exit_code() == 2, "{argv:?}: exit {} for {e}", e.exit_code());
                }
            }
        }
    }
}
