//! `cablespace compare A B`: two rigs side by side. Each side is a results
//! directory (from `run`) or a robot config, which is run first (the main
//! job, into `OUT/<name>/`) at the first rig's working heights, so the
//! coverage rows line up.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, Parser};

use cablespace::output::OutputDir;
use cablespace::report::compare::{self, Side};

use super::common::{EngineArgs, ValueList, finish, note, usage};
use super::sections::RunArgs;

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The first rig: a results directory (with summary.json and workspace.npy, from `run`) or a robot config (TOML).
    #[arg(value_name = "A")]
    pub a: PathBuf,
    /// The second rig, the same way; differences are the second minus the first.
    #[arg(value_name = "B")]
    pub b: PathBuf,
    /// Names of the two rigs in the tables and figures [default: the directories' or files' names].
    #[arg(long, value_name = "A,B", value_delimiter = ',')]
    pub names: Option<Vec<String>>,
    #[command(flatten)]
    pub engine: EngineArgs,
    /// Output directory: compare.{html,json,csv}, difference.npy, the difference figures, and the runs of configs given as A or B in subdirectories named after them.
    #[arg(long, short, value_name = "DIR", default_value = "compare")]
    pub out: PathBuf,
}

/// `run`'s flags at their defaults.
#[derive(Parser)]
struct DefaultRun {
    #[command(flatten)]
    run: RunArgs,
}

/// A side given on the command line: results, or a config to run first.
enum Input {
    Results(PathBuf),
    Config(PathBuf),
}

/// The side and its grid, read and validated before anything runs.
fn input(path: &Path) -> Result<(Input, cablespace::geometry::Grid)> {
    if path.is_dir() {
        Ok((Input::Results(path.to_path_buf()), compare::results_grid(path)?))
    } else if path.is_file() {
        let scenario = cablespace::config::load(cablespace::config::Source::File(path), &[])?;
        Ok((Input::Config(path.to_path_buf()), scenario.grid))
    } else {
        Err(usage(format!("{}: no such results directory or config file", path.display())))
    }
}

fn default_name(path: &Path) -> String {
    let name = if path.is_file() { path.file_stem().map(ToOwned::to_owned) } else { path.canonicalize().ok().and_then(|p| p.file_name().map(ToOwned::to_owned)) };
    name.map(|n| n.to_string_lossy().to_string()).unwrap_or_default()
}

/// The working heights of the first side, for the second's run.
fn heights_of(input: &Input) -> Result<Vec<f64>> {
    match input {
        Input::Config(path) => {
            let s = cablespace::config::load(cablespace::config::Source::File(path), &[])?;
            Ok(cablespace::sections::coverage::heights_for(&s, None)?)
        }
        Input::Results(dir) => {
            let rows = std::fs::read(dir.join("coverage.json")).ok().and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok());
            Ok(rows.and_then(|v| v.get("rows").and_then(|r| r.as_array()).map(|r| r.iter().filter_map(|row| row.get("z_m").and_then(|z| z.as_f64())).collect())).unwrap_or_default())
        }
    }
}

/// The directory name of a rig's run inside the comparison's directory:
/// its name with anything that is not a letter, a digit, `-`, `_` or `.`
/// replaced by `_` (names are labels and may hold any text).
fn directory_name(name: &str) -> String {
    let safe: String = name.chars().map(|c| if c.is_alphanumeric() || matches!(c, '-' | '_' | '.') { c } else { '_' }).collect();
    let safe = safe.trim_start_matches('.').to_string();
    if safe.is_empty() { "rig".to_string() } else { safe }
}

pub fn run(args: &CompareArgs, quiet: bool) -> Result<()> {
    let ((a, grid_a), (b, grid_b)) = (input(&args.a)?, input(&args.b)?);
    // The grids must line up before either rig is run.
    compare::union_grid(&grid_a, &grid_b)?;
    let inputs = [a, b];
    let names = match &args.names {
        Some(n) if n.len() == 2 => [n[0].trim().to_string(), n[1].trim().to_string()],
        Some(n) => return Err(usage(format!("--names takes two names separated by a comma, not {}", n.len()))),
        None => {
            let (a, b) = (default_name(&args.a), default_name(&args.b));
            if a.is_empty() || b.is_empty() || a == b { ["A".to_string(), "B".to_string()] } else { [a, b] }
        }
    };
    if names[0] == names[1] || names.iter().any(|n| n.is_empty() || n.chars().count() > 80 || n.chars().any(char::is_control)) {
        return Err(usage(format!("--names {},{}: two different names of 1 to 80 characters on one line", names[0], names[1])));
    }
    let mut dir_names = names.clone().map(|n| directory_name(&n));
    if dir_names[0] == dir_names[1] {
        dir_names = [format!("{}-a", dir_names[0]), format!("{}-b", dir_names[1])];
    }
    let heights = heights_of(&inputs[0])?;
    // One transaction for the whole comparison: the runs of configs are
    // staged in subdirectories and commit with the comparison's own files,
    // so an interrupt or a failure anywhere leaves the directory as it was.
    let mut out = OutputDir::prepare(&args.out)?;
    out.remove_stale_temporaries();
    // Each side's results: committed before, or staged by its run now.
    let mut runs: Vec<Option<OutputDir>> = Vec::new();
    let staged = (|| -> Result<()> {
        for (input, dir_name) in inputs.iter().zip(&dir_names) {
            runs.push(match input {
                Input::Results(_) => None,
                Input::Config(path) => {
                    // Said before the subdirectory exists (a note that cannot
                    // be written must leave nothing behind).
                    if !quiet {
                        note(format!("running {} → {}", path.display(), args.out.join(dir_name).display()))?;
                    }
                    let sub = out.subdir(dir_name)?;
                    let mut run = DefaultRun::try_parse_from(["run"]).context("run's defaults")?.run;
                    run.scenario.config = Some(path.clone());
                    run.engine = args.engine.clone();
                    run.out = sub.path().to_path_buf();
                    if !heights.is_empty() {
                        run.sweep.working_heights = Some(ValueList(heights.clone()));
                    }
                    let staged = super::sections::stage_main_job(&run, &sub, quiet).with_context(|| format!("running {}", path.display()));
                    if let Err(e) = staged {
                        sub.abandon();
                        return Err(e);
                    }
                    Some(sub)
                }
            });
        }
        Ok(())
    })();
    let result = staged.and_then(|()| {
        let side = |i: usize| -> Result<&dyn cablespace::output::ResultFiles> {
            match (&runs[i], &inputs[i]) {
                (Some(sub), _) => Ok(sub),
                (None, Input::Results(dir)) => Ok(dir),
                (None, Input::Config(path)) => Err(anyhow::anyhow!("{} was not run", path.display())),
            }
        };
        let (a, b) = (side(0)?, side(1)?);
        Ok(compare::write_comparison(&Side { name: &names[0], files: a }, &Side { name: &names[1], files: b }, &out)?)
    });
    let comparison = match result {
        Ok(c) => c,
        Err(e) => {
            for sub in runs.into_iter().flatten() {
                sub.abandon();
            }
            out.abandon();
            return Err(e);
        }
    };
    for sub in runs.into_iter().flatten() {
        out.absorb(sub, Some(super::sections::MAIN_JOB_MARKER));
    }
    let d = &comparison.dynamic_workspace;
    let text = format!(
        "{}: {}\n{}: {}\ndynamic workspace: {} {:.1} m³, {} {:.1} m³; {} only {} nodes ({:.1} m³), {} only {} nodes ({:.1} m³), both {}\nwrote {} ({})\n",
        names[0],
        comparison.a.rig,
        names[1],
        comparison.b.rig,
        names[0],
        comparison.a.dynamic_m3,
        names[1],
        comparison.b.dynamic_m3,
        names[0],
        d.only_a_nodes,
        d.only_a_m3,
        names[1],
        d.only_b_nodes,
        d.only_b_m3,
        d.both_nodes,
        args.out.join(compare::COMPARE_PAGE).display(),
        comparison.files.join(", ")
    );
    finish(out, Ok(text), "compare.json", quiet)
}
