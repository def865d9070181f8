//! Jobs: evaluate → summarise → stage. One function serves every command
//! that writes a volume (`run`, `volume`) and every batch variant; the
//! caller stages whatever else belongs to the run (sections, a variant's
//! result) and commits the directory once.

use std::path::PathBuf;

use crate::backend::{Engine, EvalOptions, Evaluation};
use crate::config::Scenario;
use crate::error::Result;
use crate::export::{self, Format};
use crate::output::OutputDir;
use crate::progress::Progress;
use crate::volume::Summary;

/// What a volume job computes and writes.
#[derive(Debug, Clone, Copy)]
pub struct VolumeRequest<'a> {
    pub options: EvalOptions,
    /// Volume formats to write (the bitmask and every map computed); empty:
    /// the summary only (a batch variant without the `volume` output).
    pub formats: &'a [Format],
    /// The winches' drum and the platform's speed: the summary then gives
    /// the torque, the drum speed and the power too.
    pub drive: WinchDrive,
}

/// What turns the winch map's tensions into a drive's figures.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WinchDrive {
    /// Drum radius, m: torque = tension × radius.
    pub drum_radius_m: Option<f64>,
    /// Platform speed, m/s, in any direction: a cable reels at most that
    /// fast (when the platform moves along it), so a winch needs at most
    /// tension × speed of power.
    pub platform_speed_m_s: Option<f64>,
}

/// A staged volume job.
pub struct VolumeJob {
    pub evaluation: Evaluation,
    pub summary: Summary,
    /// The files staged, `summary.json` last.
    pub files: Vec<PathBuf>,
}

/// Evaluate `scenario` on `engine` as `request` says, summarise it, and
/// stage the volume files and `summary.json` in `out` (nothing is in place
/// before `out` is committed, with `summary.json` as its marker).
pub fn stage_volume(scenario: &Scenario, engine: &Engine, request: VolumeRequest, out: &OutputDir, progress: &dyn Progress) -> Result<VolumeJob> {
    let evaluation = engine.evaluate(scenario, request.options, progress)?;
    let volume = &evaluation.volume;
    let summary = Summary::new(scenario, volume, &evaluation.backend(), evaluation.elapsed_s)
        .with_maps(volume, &evaluation.maps, request.options.isotropic, scenario, request.options.winch_cases, request.drive)
        .with_plan(&evaluation.plan);
    let mut files = Vec::new();
    if !request.formats.is_empty() {
        // Volumes of formats not asked for this time go.
        files = export::stage_volumes(out, &volume.grid, &volume.data, &evaluation.maps, request.formats)?;
    }
    files.push(out.write_json("summary.json", &summary)?);
    Ok(VolumeJob { evaluation, summary, files })
}
