//! `cablespace volume`: the bitmask volume, the maps asked for and
//! summary.json; also the volume part of the main job (`run`).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use cablespace::backend::{EvalOptions, Engine};
use cablespace::config::Scenario;
use cablespace::physics::Feature;
use cablespace::output::OutputDir;

use super::common::{usage, EngineArgs, FormatList, ScenarioArgs, finish, progress_bar, select_engine, winch_cases_parser};
use super::format::summary_text;

#[derive(Debug, Clone, Args)]
pub struct VolumeArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub engine: EngineArgs,
    #[command(flatten)]
    pub files: VolumeFiles,
    #[command(flatten)]
    pub maps: MapArgs,
    /// Output directory (created if missing).
    #[arg(long, short, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

/// The volume files a run writes (`volume`, `run`).
#[derive(Debug, Clone, Args)]
pub struct VolumeFiles {
    /// Also write the margin volume: the dynamic capacity margin per node (N, f32; min over the six inertial cases).
    #[arg(long)]
    pub margin: bool,
    /// Volume formats, comma-separated: npy (numpy), vti (VTK/ParaView), nrrd (Slicer/ITK).
    #[arg(long, value_name = "LIST", default_value = "npy")]
    pub format: FormatList,
}

/// Beyond the paper's six axis cases (`run` turns all of these on).
#[derive(Debug, Args, Clone, PartialEq, Default)]
pub struct MapArgs {
    /// Add bit 7, the isotropic dynamic workspace (poses that sustain |Ẍ| = a in every direction), to the volume and its counts to summary.json.
    #[arg(long)]
    pub isotropic: bool,
    /// Also write the capability map (capability.*: a_max, the acceleration sustained in every direction, m/s²) and the limit-code volume (limit.*: which cables bind).
    #[arg(long)]
    pub capability: bool,
    /// Also write the winch-sizing volume (winch.*: the largest minimum-2-norm tension any cable needs over the load cases, N).
    #[arg(long)]
    pub winch: bool,
    #[command(flatten)]
    pub settings: MapSettings,
}

/// How the maps are computed (`volume` and `run` alike).
#[derive(Debug, Args, Clone, PartialEq, Default)]
pub struct MapSettings {
    /// Winch drum radius, m: summary.json then gives the winch torque too.
    #[arg(long, value_name = "M")]
    pub drum_radius: Option<f64>,
    /// Platform speed, m/s: summary.json then gives the cable speed, winch power (and, with --drum-radius, drum speed) it needs.
    #[arg(long, value_name = "M/S", allow_hyphen_values = true)]
    pub platform_speed: Option<f64>,
    /// Load cases the winch sizing covers besides the static one: all (the six axis cases and the acceleration set), axis, set.
    #[arg(long, default_value = "all", value_parser = winch_cases_parser())]
    pub winch_cases: cablespace::backend::WinchCases,
    /// Add a camera move's accelerations (CSV as for check-path) to the acceleration set: set.* then marks the poses that can fly all of them.
    #[arg(long, value_name = "PATH.csv")]
    pub path_accelerations: Option<PathBuf>,
}

impl MapArgs {
    /// Everything on, for the main job.
    pub(super) fn all(given: &MapArgs) -> Self {
        MapArgs { isotropic: true, capability: true, winch: true, ..given.clone() }
    }

    /// The scenario with the move's accelerations added to its set, if
    /// given; refuses winch sizing over a set the scenario lacks (before any
    /// output directory exists).
    pub(super) fn apply(&self, scenario: &mut Scenario) -> Result<()> {
        if let Some(path) = &self.settings.path_accelerations {
            let trajectory = cablespace::trajectory::Trajectory::read_csv(path)?;
            *scenario = cablespace::trajectory::with_move_accelerations(scenario, &trajectory)?.0;
        }
        if self.settings.winch_cases == cablespace::backend::WinchCases::Set && scenario.motion.set.is_empty() {
            return Err(usage(
                "--winch-cases set needs an acceleration set: set motion.acceleration_box or motion.acceleration_list, or give --path-accelerations",
            ));
        }
        Ok(())
    }

    pub(super) fn validate(&self, main_job: bool) -> Result<()> {
        if let Some(r) = self.settings.drum_radius {
            if !(r.is_finite() && r > 0.0) {
                return Err(usage(format!("--drum-radius {r} must be a positive number of metres")));
            }
            if !self.winch && !main_job {
                return Err(usage("--drum-radius sizes the winch: add --winch"));
            }
        }
        if let Some(v) = self.settings.platform_speed {
            if !(v.is_finite() && v > 0.0) {
                return Err(usage(format!("--platform-speed {v} must be a positive speed in m/s")));
            }
            if !self.winch && !main_job {
                return Err(usage("--platform-speed sizes the winch: add --winch"));
            }
        }
        if self.settings.winch_cases != cablespace::backend::WinchCases::All && !self.winch && !main_job {
            return Err(usage("--winch-cases chooses what the winch sizing covers: add --winch"));
        }
        Ok(())
    }
}

/// A volume job with every flag checked and the scenario loaded, before
/// any output directory exists or any work starts.
pub(super) struct VolumePlan {
    pub scenario: Scenario,
    pub options: EvalOptions,
    pub formats: Vec<cablespace::export::Format>,
    pub drive: cablespace::job::WinchDrive,
}

impl VolumeArgs {
    /// `main_job` (`run`): every map on.
    pub(super) fn plan(&self, main_job: bool) -> Result<VolumePlan> {
        self.maps.validate(main_job)?;
        let mut scenario = self.scenario.load()?;
        self.maps.apply(&mut scenario)?;
        let mut maps = if main_job { MapArgs::all(&self.maps) } else { self.maps.clone() };
        if main_job {
            // Maps the rig's model does not compute (summary.json's
            // cables.not_computed says why); asking for them by flag is
            // refused by the plan.
            let model = scenario.robot.model();
            maps.isotropic &= model.refusal(Feature::Isotropic).is_none();
            maps.capability &= model.refusal(Feature::Capability).is_none();
        }
        let options = EvalOptions {
            margin: self.files.margin,
            isotropic: maps.isotropic,
            capability: maps.capability,
            winch: maps.winch,
            winch_cases: maps.settings.winch_cases,
            ..Default::default()
        };
        // The volume and its maps must fit in memory: refused here, before
        // any directory or work (the backend checks again as it allocates).
        let g = scenario.grid;
        let fix = format!("its grid of {} × {} × {} nodes is set by grid.spacing = {} m and grid.x/y/z: use a coarser spacing or smaller bounds", g.nx, g.ny, g.nz, cablespace::config::num(g.spacing));
        // The main job then builds the 3-D models on a padded f32 field, with
        // 160 bytes a triangle (mesh::extract); the count is known only
        // after the volume, so it is estimated here as a box's surface of
        // two triangles per face of the grid, twice over (Table 1: 65,852
        // against the 61,252 of its static model), and checked exactly
        // again before the models are built.
        let (nx, ny, nz) = (g.nx as u64, g.ny as u64, g.nz as u64);
        let triangles = 4 * (nx * ny + ny * nz + nz * nx);
        let models = if main_job { (nx + 2) * (ny + 2) * (nz + 2) * 4 + triangles * 160 } else { 0 };
        let (what, needed) = if main_job { ("the volume and its 3-D models", g.len() as u64 * options.bytes_per_node(&scenario) + models) } else { ("the volume", g.len() as u64 * options.bytes_per_node(&scenario)) };
        cablespace::volume::check_memory_for(g.len(), needed, what, &fix)?;
        Ok(VolumePlan { scenario, options, formats: self.files.format.0.clone(), drive: cablespace::job::WinchDrive { drum_radius_m: maps.settings.drum_radius, platform_speed_m_s: maps.settings.platform_speed } })
    }
}

pub fn run(args: &VolumeArgs, quiet: bool) -> Result<()> {
    let plan = args.plan(false)?;
    // Fail on an unwritable destination before computing anything.
    let out = OutputDir::prepare(&args.out)?;
    out.remove_stale_temporaries();
    let result = select_engine(&args.engine, quiet).and_then(|engine| stage(&plan, &engine, &out, quiet).map(|(text, _)| text));
    finish(out, result, "summary.json", quiet)
}

/// Evaluate and stage the volume outputs of `plan`; returns the human
/// summary and the job (its volume and maps).
pub(super) fn stage(plan: &VolumePlan, engine: &Engine, out: &OutputDir, quiet: bool) -> Result<(String, cablespace::job::VolumeJob)> {
    let bar = progress_bar(quiet, "workspace");
    let request = cablespace::job::VolumeRequest { options: plan.options, formats: &plan.formats, drive: plan.drive };
    let job = cablespace::job::stage_volume(&plan.scenario, engine, request, out, &bar)?;
    bar.finish_and_clear();
    let mut text = summary_text(&plan.scenario, &job.summary);
    let names: Vec<String> = job.files.iter().map(|p| p.display().to_string()).collect();
    writeln!(text, "wrote {}", names.join(", "))?;
    Ok((text, job))
}
