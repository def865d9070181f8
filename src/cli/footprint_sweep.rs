//! `cablespace footprint-sweep`: the ground footprint for each mast height.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use cablespace::output::OutputDir;

use super::common::{usage, EngineArgs, ScenarioArgs, ValueList, finish, progress_bar, select_engine};
use super::format::{footprint_text, is_table1};

#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Mast heights, m: start:stop:step or a comma-separated list (default: 29 heights from H/15 to the rig's mast height H; for Table 1 the paper's 1:15:0.5).
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub heights: Option<ValueList>,
    /// Ground grid spacing, m [default: 0.1; 0.5 with sagging cables].
    #[arg(long, value_name = "M")]
    pub spacing: Option<f64>,
    #[command(flatten)]
    pub engine: EngineArgs,
    /// Output directory (created if missing).
    #[arg(long, short, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

/// A footprint sweep checked in full before any work: the rig, and every
/// height's ground scenario.
struct SweepPlan {
    scenario: cablespace::config::Scenario,
    heights: Vec<f64>,
    spacing: f64,
}

impl SweepArgs {
    fn plan(&self) -> Result<SweepPlan> {
        let scenario = self.scenario.load()?;
        let spacing = super::coverage::plane_spacing(&scenario, self.spacing);
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(usage(format!("--spacing {spacing} must be a positive number of metres")));
        }
        let heights = self.heights.as_ref().map_or_else(|| cablespace::sections::footprint::default_heights(&scenario), |h| h.0.clone());
        // The count first; then each height's rig (it names what is wrong
        // with the rig itself, e.g. pulleys on the ground); then the bounds.
        cablespace::sections::footprint::check_sweep_count(&heights)?;
        for h in &heights {
            cablespace::sections::footprint::ground_scenario(&scenario, *h, spacing)?;
        }
        cablespace::sections::footprint::check_sweep_heights(&heights)?;
        Ok(SweepPlan { scenario, heights, spacing })
    }
}

pub fn run(args: &SweepArgs, quiet: bool) -> Result<()> {
    let SweepPlan { scenario, heights, spacing } = args.plan()?;
    let out = OutputDir::prepare(&args.out)?;
    out.remove_stale_temporaries();
    let result = (|| -> Result<String> {
        let engine = select_engine(&args.engine, quiet)?;
        let raster = cablespace::report::Rasterizer::new(&engine)?;
        let bar = progress_bar(quiet, "footprints");
        let f = cablespace::report::write_footprint_sweep(&scenario, &heights, spacing, &engine, &raster, &out, &bar)?;
        bar.finish_and_clear();
        let mut text = String::new();
        writeln!(text, "{:>6} {:>14} {:>10} {:>9} {:>14} {:>11} {:>9}", "H (m)", "dyn area m²", "dyn side m", "dyn fill", "static area m²", "st. side m", "st. fill")?;
        let o = |v: Option<f64>, p: usize| v.map(|v| format!("{v:.p$}")).unwrap_or_else(|| "-".into());
        for r in &f.rows {
            writeln!(
                text,
                "{:>6} {:>14.1} {:>10} {:>9} {:>14.1} {:>11} {:>9}",
                r.h_m,
                r.dynamic.area_m2,
                o(r.dynamic.side_m, 2),
                o(r.dynamic.bbox_fill, 4),
                r.static_.area_m2,
                o(r.static_.side_m, 2),
                o(r.static_.bbox_fill, 4)
            )?;
        }
        text.push_str(&footprint_text(&f, is_table1(&scenario)));
        writeln!(text, "wrote footprint_sweep.csv, footprint_sweep.json, footprints.png, footprint_vs_height.png to {}", out.path().display())?;
        Ok(text)
    })();
    finish(out, result, "footprint_sweep.json", quiet)
}
