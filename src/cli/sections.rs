//! `cablespace run` (the main job) and `cablespace sections`: the section
//! figures and data, with the volume and every map for `run`.

use std::fmt::Write as _;

use anyhow::Result;
use clap::Args;

use cablespace::backend::EvalOptions;
use cablespace::output::OutputDir;
use cablespace::report::SectionOptions;

use std::path::PathBuf;

use super::common::{EngineArgs, ScenarioArgs, ValueList, finish, progress_bar, select_engine, usage};
use super::coverage::CoveragePlan;
use super::format::{acceleration_maps_text, coverage_text, findings_text, is_table1};
use super::volume::{MapArgs, MapSettings, VolumeArgs, VolumeFiles, VolumePlan, stage};

/// The footprint sweep of the section figures.
#[derive(Debug, Clone, Args)]
pub struct SweepFlags {
    /// Mast heights of the footprint sweep, m: start:stop:step or a comma-separated list (default: 29 heights from H/15 to the rig's mast height H; for Table 1 the paper's 1:15:0.5).
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub heights: Option<ValueList>,
    /// Grid spacing of the footprint sweep and of the coverage sections, m [default: 0.1; 0.5 with sagging cables, whose poses cost ~300× more].
    #[arg(long, value_name = "M")]
    pub footprint_spacing: Option<f64>,
    /// Heights of the coverage sections, m: start:stop:step or a list (default: site.working_heights, else the ground, H/3 and 2H/3).
    #[arg(long, value_name = "Z", allow_hyphen_values = true)]
    pub working_heights: Option<ValueList>,
}

/// `cablespace sections`: the figures and data only (no volume files).
#[derive(Debug, Args)]
pub struct SectionsArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub engine: EngineArgs,
    #[command(flatten)]
    pub sweep: SweepFlags,
    /// Output directory (created if missing).
    #[arg(long, short, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

/// `cablespace run`, the main job: the volume with every map (isotropic,
/// capability, winch), summary.json, and every section figure.
#[derive(Debug, Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub engine: EngineArgs,
    #[command(flatten)]
    pub files: VolumeFiles,
    #[command(flatten)]
    pub settings: MapSettings,
    #[command(flatten)]
    pub sweep: SweepFlags,
    /// Output directory (created if missing).
    #[arg(long, short, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

impl RunArgs {
    /// The volume job of the main job: `volume` with every map on.
    fn volume(&self) -> VolumeArgs {
        VolumeArgs {
            scenario: self.scenario.clone(),
            engine: self.engine.clone(),
            files: self.files.clone(),
            maps: MapArgs {
                isotropic: true,
                capability: true,
                winch: true,
                settings: self.settings.clone(),
            },
            out: self.out.clone(),
        }
    }
}

/// The sections (and, for `run`, the volume job) with every flag checked.
struct SectionsPlan {
    /// `run`: the volume and every map; `sections`: none.
    volume: Option<VolumePlan>,
    scenario: cablespace::config::Scenario,
    options: SectionOptions,
    coverage: CoveragePlan,
}

impl SweepFlags {
    fn options(&self, scenario: &cablespace::config::Scenario) -> Result<SectionOptions> {
        if let Some(h) = &self.heights {
            cablespace::sections::footprint::check_sweep_heights(&h.0)?;
        }
        let footprint_spacing = super::coverage::plane_spacing(scenario, self.footprint_spacing);
        if !(footprint_spacing.is_finite() && footprint_spacing > 0.0) {
            return Err(usage(format!("--footprint-spacing {footprint_spacing} must be a positive number of metres")));
        }
        let heights = self.heights.as_ref().map_or_else(|| cablespace::sections::footprint::default_heights(scenario), |h| h.0.clone());
        // One ground grid at a time: refused here when it cannot fit.
        let ground = scenario.with_ground_grid(footprint_spacing)?;
        let (g, per_node) = (ground.grid, cablespace::backend::EvalOptions::default().bytes_per_node(&ground) + 4);
        cablespace::volume::check_memory_for(
            g.len(),
            g.len() as u64 * per_node,
            "the footprint sweep's ground grid",
            &format!("its {} × {} nodes at {} m spacing are set by --footprint-spacing: give a coarser one", g.nx, g.ny, cablespace::config::num(footprint_spacing)),
        )?;
        Ok(SectionOptions { heights, footprint_spacing })
    }

    fn coverage(&self, scenario: &cablespace::config::Scenario) -> Result<CoveragePlan> {
        super::coverage::plan(scenario, self.working_heights.as_ref(), super::coverage::plane_spacing(scenario, self.footprint_spacing), "--footprint-spacing")
    }
}

impl RunArgs {
    /// Every flag of the main job checked against the scenario.
    fn plan(&self) -> Result<SectionsPlan> {
        let volume = self.volume().plan(true)?;
        let scenario = volume.scenario.clone();
        let options = self.sweep.options(&scenario)?;
        let coverage = self.sweep.coverage(&scenario)?;
        Ok(SectionsPlan { volume: Some(volume), scenario, options, coverage })
    }
}

/// `cablespace run`.
pub fn run_main_job(args: &RunArgs, quiet: bool) -> Result<()> {
    let plan = args.plan()?;
    let out = OutputDir::prepare(&args.out)?;
    out.remove_stale_temporaries();
    let result = stage_all(plan, &args.engine, &out, quiet);
    finish(out, result, MAIN_JOB_MARKER, quiet)
}

/// The file whose presence says a main job's directory is complete.
pub const MAIN_JOB_MARKER: &str = "summary.json";

/// The main job staged into `out` (a directory that commits later, e.g.
/// with a comparison's): its summary text.
pub fn stage_main_job(args: &RunArgs, out: &OutputDir, quiet: bool) -> Result<String> {
    let plan = args.plan()?;
    out.remove_stale_temporaries();
    stage_all(plan, &args.engine, out, quiet)
}

/// `cablespace sections`.
pub fn run(args: &SectionsArgs, quiet: bool) -> Result<()> {
    let scenario = args.scenario.load()?;
    let options = args.sweep.options(&scenario)?;
    let coverage = args.sweep.coverage(&scenario)?;
    let out = OutputDir::prepare(&args.out)?;
    out.remove_stale_temporaries();
    let result = stage_all(SectionsPlan { volume: None, scenario, options, coverage }, &args.engine, &out, quiet);
    finish(out, result, "sections.json", quiet)
}

/// Stage every file of the plan in `out`; the text to print.
fn stage_all(plan: SectionsPlan, engine: &EngineArgs, out: &OutputDir, quiet: bool) -> Result<String> {
    let SectionsPlan { volume: volume_plan, scenario, options, coverage } = plan;
    let with_volume = volume_plan.is_some();
    let engine = select_engine(engine, quiet)?;
    let (mut text, volume, acceleration_maps) = match &volume_plan {
        // The main job computes every map too.
        Some(plan) => {
            let (mut text, job) = stage(plan, &engine, out, quiet)?;
            text += &cablespace::mesh::write_models(&scenario, &job.evaluation.volume, job.summary.counts.isotropic.is_some(), out)?.describe();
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
    let findings = cablespace::report::write_sections(&scenario, &volume, &engine, &options, out, &bar)?;
    bar.finish_and_clear();
    text.push_str(&findings_text(&findings, is_table1(&scenario)));
    let bar = progress_bar(quiet, "coverage");
    let covered = cablespace::report::write_coverage(&scenario, &coverage.heights, coverage.spacing, &engine, out, &bar)?;
    bar.finish_and_clear();
    text.push_str(&coverage_text(&covered));
    if let Some(maps) = acceleration_maps.as_ref().filter(|_| scenario.robot.model().is_heavy()) {
        // Heavy cables: no isotropic or capability maps (not defined).
        if let Some(name) = cablespace::report::write_winch_map(&scenario, &volume, maps, &engine, out)? {
            writeln!(text, "wrote {name} (heavy cables: no isotropic or capability maps, docs/model.md)")?;
        }
    } else if let Some(maps) = &acceleration_maps {
        let findings = cablespace::report::write_acceleration_maps(&scenario, &volume, maps, &engine, out)?;
        text.push_str(&acceleration_maps_text(&findings));
    }
    writeln!(text, "wrote the section figures and data to {}", out.path().display())?;
    if with_volume {
        // Last: the page shows the files this run commits.
        let page = cablespace::report::workspace_report(out)?;
        out.write(cablespace::report::REPORT_PAGE, page.as_bytes())?;
        writeln!(text, "wrote {} (open it in a browser: every figure is inside it)", out.path().join(cablespace::report::REPORT_PAGE).display())?;
    }
    Ok(text)
}
