//! `cablespace coverage`: the workspace's horizontal sections at working
//! heights: area, extent in x and y, the largest rectangle, the pitch.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use cablespace::output::OutputDir;
use cablespace::sections::coverage;

use super::common::{EngineArgs, ScenarioArgs, ValueList, finish, progress_bar, select_engine, usage};
use super::format::coverage_text;

#[derive(Debug, Args)]
pub struct CoverageArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Heights of the sections, m: start:stop:step or a comma-separated list (default: site.working_heights, else the ground, H/3 and 2H/3).
    #[arg(long, visible_alias = "working-heights", value_name = "Z", allow_hyphen_values = true)]
    pub heights: Option<ValueList>,
    /// Grid spacing of the sections, m [default: 0.1; 0.5 with sagging cables].
    #[arg(long, value_name = "M")]
    pub spacing: Option<f64>,
    #[command(flatten)]
    pub engine: EngineArgs,
    /// Output directory for coverage.csv, coverage.json and coverage.png (created if missing).
    #[arg(long, short, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

/// A coverage run checked in full before any work: every height's plane.
pub(super) struct CoveragePlan {
    pub heights: Vec<f64>,
    pub spacing: f64,
}

/// The spacing of horizontal sections and footprints: as given, else 0.1 m,
/// or 0.5 m with heavy cables (each pose a branch and bound: at 0.1 m a
/// footprint sweep takes minutes).
pub(super) fn plane_spacing(scenario: &cablespace::config::Scenario, given: Option<f64>) -> f64 {
    given.unwrap_or(scenario.robot.model().default_coverage_spacing())
}

/// The heights and spacing of a coverage run on `scenario`, each plane's
/// grid validated.
pub(super) fn plan(scenario: &cablespace::config::Scenario, heights: Option<&ValueList>, spacing: f64, flag: &str) -> Result<CoveragePlan> {
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(usage(format!("{flag} {spacing} must be a positive number of metres")));
    }
    let heights = coverage::heights_for(scenario, heights.map(|h| h.0.as_slice()))?;
    for z in &heights {
        coverage::checked_plane(scenario, *z, spacing, flag)?;
    }
    Ok(CoveragePlan { heights, spacing })
}

pub fn run(args: &CoverageArgs, quiet: bool) -> Result<()> {
    let scenario = args.scenario.load()?;
    let CoveragePlan { heights, spacing } = plan(&scenario, args.heights.as_ref(), plane_spacing(&scenario, args.spacing), "--spacing")?;
    let out = OutputDir::prepare(&args.out)?;
    out.remove_stale_temporaries();
    let result = (|| -> Result<String> {
        let engine = select_engine(&args.engine, quiet)?;
        let bar = progress_bar(quiet, "coverage");
        let f = cablespace::report::write_coverage(&scenario, &heights, spacing, &engine, &out, &bar)?;
        bar.finish_and_clear();
        let mut text = format!("robot: {}\n", super::format::describe_robot(&scenario.rig, &scenario.robot, &scenario.motion));
        text.push_str(&coverage_text(&f));
        text.push_str(&format!("wrote coverage.csv, coverage.json, coverage.png to {}\n", out.path().display()));
        Ok(text)
    })();
    finish(out, result, "coverage.json", quiet)
}
