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
use super::volume::{MapArgs, VolumeArgs, compute_and_write};

#[derive(Debug, Args)]
pub struct SectionsArgs {
    #[command(flatten)]
    pub volume: VolumeArgs,
    /// Mast heights of the footprint sweep, m: start:stop:step or a comma-separated list.
    #[arg(long, value_name = "RANGE", default_value = "1:15:0.5", allow_hyphen_values = true)]
    pub heights: ValueList,
    /// Ground grid spacing of the footprint sweep, m.
    #[arg(long, value_name = "M", default_value_t = 0.1)]
    pub footprint_spacing: f64,
}

pub fn run(args: &SectionsArgs, with_volume: bool, quiet: bool) -> Result<()> {
    if !with_volume && (args.volume.margin || args.volume.format.0 != [cablespace::export::Format::Npy] || args.volume.maps.any()) {
        return Err(usage(
            "--margin, --format, --isotropic, --capability, --winch, --drum-radius, --winch-cases and --path-accelerations choose volume files: they apply to `run` and `volume`, not to `sections`",
        ));
    }
    args.volume.maps.validate(true)?;
    let mut scenario = args.volume.scenario.load()?;
    args.volume.maps.apply(&mut scenario)?;
    cablespace::sections::footprint::check_sweep_heights(&args.heights.0)?;
    if !(args.footprint_spacing.is_finite() && args.footprint_spacing > 0.0) {
        return Err(usage(format!("--footprint-spacing {} must be a positive number of metres", args.footprint_spacing)));
    }
    let out = OutputDir::prepare(&args.volume.out)?;
    out.remove_stale_temporaries();
    let result = (|| -> Result<String> {
        let mut acceleration_maps = None;
        let engine = select_engine(&args.volume.engine, quiet)?;
        let (mut text, volume) = if with_volume {
            // The main job computes everything beyond the paper too.
            let all = MapArgs::all(&args.volume.maps);
            let (text, volume, maps) = compute_and_write(&args.volume, &all, &scenario, &engine, &out, quiet)?;
            acceleration_maps = Some(maps);
            (text, volume)
        } else {
            let bar = progress_bar(quiet, "workspace");
            let ev = engine.evaluate(&scenario, EvalOptions::default(), &bar)?;
            bar.finish_and_clear();
            (String::new(), ev.volume)
        };
        let bar = progress_bar(quiet, "sections");
        let options = SectionOptions { heights: args.heights.0.clone(), footprint_spacing: args.footprint_spacing };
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
