//! `cablespace run` (the main job) and `cablespace sections`: the section
//! figures and data, with the volume and every map for `run`.

use std::fmt::Write as _;

use anyhow::Result;
use clap::Args;

use cablespace::backend::EvalOptions;
use cablespace::output::OutputDir;
use cablespace::report::SectionOptions;

use super::common::{usage, ValueList, finish, progress_bar, select_engine};
use super::format::{acceleration_maps_text, findings_text, is_table1};
use super::volume::{VolumeArgs, VolumePlan, stage};

#[derive(Debug, Args)]
pub struct SectionsArgs {
    #[command(flatten)]
    pub volume: VolumeArgs,
    /// Mast heights of the footprint sweep, m: start:stop:step or a comma-separated list (default: 29 heights from H/15 to the rig's mast height H; for Table 1 the paper's 1:15:0.5).
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub heights: Option<ValueList>,
    /// Ground grid spacing of the footprint sweep, m.
    #[arg(long, value_name = "M", default_value_t = 0.1)]
    pub footprint_spacing: f64,
}

/// The sections (and, for `run`, the volume job) with every flag checked.
struct SectionsPlan {
    /// `run`: the volume and every map; `sections`: none.
    volume: Option<VolumePlan>,
    scenario: cablespace::config::Scenario,
    options: SectionOptions,
}

impl SectionsArgs {
    fn plan(&self, with_volume: bool) -> Result<SectionsPlan> {
        let v = &self.volume;
        if !with_volume && (v.margin || v.format.0 != [cablespace::export::Format::Npy] || v.maps.any()) {
            return Err(usage(
                "--margin, --format, --isotropic, --capability, --winch, --drum-radius, --winch-cases and --path-accelerations choose volume files: they apply to `run` and `volume`, not to `sections`",
            ));
        }
        if let Some(h) = &self.heights {
            cablespace::sections::footprint::check_sweep_heights(&h.0)?;
        }
        if !(self.footprint_spacing.is_finite() && self.footprint_spacing > 0.0) {
            return Err(usage(format!("--footprint-spacing {} must be a positive number of metres", self.footprint_spacing)));
        }
        let plan = v.plan(true)?;
        let scenario = plan.scenario.clone();
        let heights = self.heights.as_ref().map_or_else(|| cablespace::sections::footprint::default_heights(&scenario), |h| h.0.clone());
        let options = SectionOptions { heights, footprint_spacing: self.footprint_spacing };
        Ok(SectionsPlan { volume: with_volume.then_some(plan), scenario, options })
    }
}

pub fn run(args: &SectionsArgs, with_volume: bool, quiet: bool) -> Result<()> {
    let SectionsPlan { volume: volume_plan, scenario, options } = args.plan(with_volume)?;
    let out = OutputDir::prepare(&args.volume.out)?;
    out.remove_stale_temporaries();
    let result = (|| -> Result<String> {
        let engine = select_engine(&args.volume.engine, quiet)?;
        let (mut text, volume, acceleration_maps) = match &volume_plan {
            // The main job computes every map too.
            Some(plan) => {
                let (text, job) = stage(plan, &engine, &out, quiet)?;
                (text, job.evaluation.volume, Some(job.evaluation.maps))
            }
            None => {
                let bar = progress_bar(quiet, "workspace");
                let ev = engine.evaluate(&scenario, EvalOptions::default(), &bar)?;
                bar.finish_and_clear();
                (String::new(), ev.volume, None)
            }
        };
        let bar = progress_bar(quiet, "sections");
        let findings = cablespace::report::write_sections(&scenario, &volume, &engine, &options, &out, &bar)?;
        bar.finish_and_clear();
        text.push_str(&findings_text(&findings, is_table1(&scenario)));
        if let Some(maps) = &acceleration_maps {
            let findings = cablespace::report::write_acceleration_maps(&scenario, &volume, maps, &engine, &out)?;
            text.push_str(&acceleration_maps_text(&findings));
        }
        writeln!(text, "wrote the section figures and data to {}", out.path().display())?;
        Ok(text)
    })();
    finish(out, result, if with_volume { "summary.json" } else { "sections.json" }, quiet)
}
