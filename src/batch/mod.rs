//! Running a study: every variant (or one shard of them) on one engine,
//! each into its own directory under `OUT/variants/<hash>/`, then one row
//! per variant in `OUT/results.csv` and `OUT/results.json`.
//!
//! Resuming: a variant's directory is committed with `result.json` last, and
//! `result.json` records the variant's hash (configuration and output
//! settings). A rerun skips every variant whose `result.json` carries the
//! same hash, so an interrupted batch picks up where it stopped and a
//! changed study recomputes what changed.
//!
//! Sharding: `--shard i/n` runs variants i, i+n, i+2n, … and writes
//! `OUT/shard-i-of-n.json`; `merge` gathers the variant results of
//! one or more output directories into `results.csv`/`results.json`,
//! refusing (and naming them) when variants are missing.

use std::path::{Path, PathBuf};

use crate::progress::Progress;
use serde::{Deserialize, Serialize};

use crate::backend::{Engine, EvalOptions};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::export;
use crate::job;
use crate::output::OutputDir;
use crate::report::{self, SectionOptions};
use crate::sections::footprint::{self, FootprintRow};
use crate::study::{Output, Shard, Study, Variant};
use crate::volume::{Counts, GridSummary, VolumesM3};

mod directory;
mod merge;
mod page;
mod plot;
mod results;

pub use directory::{DirLock, lock, write_index};
pub use merge::merge;
pub use plot::{PlotPanel, PlotPoint, PlotSeries, StudyPlot, study_plot, write_study_figure};
pub use results::results_csv;

/// One variant's results: `result.json`, and a row of the results files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    pub variant: usize,
    pub hash: String,
    /// The values of the study's keys.
    pub inputs: serde_json::Map<String, serde_json::Value>,
    pub grid: GridSummary,
    pub counts: Counts,
    pub volume_m3: VolumesM3,
    pub dynamic_static_ratio: Option<f64>,
    pub backend: String,
    pub elapsed_s: f64,
    pub points_per_second: f64,
    /// Pulley exit points as used, m.
    pub pulleys_m: Vec<[f64; 3]>,
    pub footprint: Option<FootprintRow>,
    /// Capability and winch figures, when asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub capability: Option<crate::volume::CapabilitySummary>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub winch: Option<crate::volume::WinchSummary>,
    /// Coverage at the working heights, one entry per height in the
    /// variant's order, with the `coverage` output.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverage: Option<Vec<CoverageAt>>,
    /// Files written for the variant, relative to the batch's output directory.
    pub files: Vec<String>,
    /// The variant's effective configuration.
    pub config: Config,
}

/// One working height's coverage: the figures of `coverage.json`'s row at
/// that height (the variant's own `coverage.json` has the rest).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CoverageAt {
    pub z_m: f64,
    pub spacing_m: f64,
    pub dynamic: CoverageFigures,
    #[serde(rename = "static")]
    pub static_: CoverageFigures,
}

/// One workspace's section at one height.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CoverageFigures {
    /// nodes × s², m².
    pub area_m2: f64,
    /// The largest axis-aligned rectangle's sides along x and y, m; `None`
    /// when the section is empty.
    pub rect_x_m: Option<f64>,
    pub rect_y_m: Option<f64>,
    /// The site's pitch covered, %; `None` without a pitch.
    pub pitch_covered_percent: Option<f64>,
}

impl CoverageAt {
    fn of(row: &crate::sections::coverage::CoverageRow) -> CoverageAt {
        let figures = |c: &crate::sections::coverage::PlaneCoverage| CoverageFigures {
            area_m2: c.area_m2,
            rect_x_m: c.largest_rectangle.map(|r| r.width()),
            rect_y_m: c.largest_rectangle.map(|r| r.depth()),
            pitch_covered_percent: c.pitch_covered_percent,
        };
        CoverageAt { z_m: row.z_m, spacing_m: row.spacing_m, dynamic: figures(&row.dynamic), static_: figures(&row.static_) }
    }
}

/// The expanded study, written at the start of every run (`study.json`), so
/// `merge` knows which variants to expect.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyIndex {
    pub name: String,
    pub keys: Vec<String>,
    pub variants: Vec<IndexEntry>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IndexEntry {
    pub variant: usize,
    pub hash: String,
    pub inputs: serde_json::Map<String, serde_json::Value>,
}

/// What a run did.
#[derive(Debug, Clone)]
pub struct BatchReport {
    pub ran: usize,
    pub skipped: usize,
    pub rows: Vec<ResultRow>,
    /// The results files written (unsharded runs) or the shard file.
    pub written: Vec<PathBuf>,
}

fn inputs_json(v: &Variant) -> serde_json::Map<String, serde_json::Value> {
    v.inputs.iter().map(|(k, val)| (k.clone(), serde_json::to_value(val).unwrap_or(serde_json::Value::Null))).collect()
}

fn index(study: &Study) -> StudyIndex {
    StudyIndex {
        name: study.name.clone(),
        keys: study.keys.clone(),
        variants: study.variants.iter().map(|v| IndexEntry { variant: v.index, hash: v.hash.clone(), inputs: inputs_json(v) }).collect(),
    }
}

fn variant_dir(out: &Path, hash: &str) -> PathBuf {
    out.join("variants").join(hash)
}

/// The finished result of `hash` under `out`, if any.
fn finished(out: &Path, hash: &str) -> Option<ResultRow> {
    let text = std::fs::read_to_string(variant_dir(out, hash).join("result.json")).ok()?;
    let row: ResultRow = serde_json::from_str(&text).ok()?;
    (row.hash == hash).then_some(row)
}

/// What every variant of `study` evaluates besides the bitmask.
fn eval_options(study: &Study) -> EvalOptions {
    let wants = |o: Output| study.outputs.contains(&o);
    EvalOptions { isotropic: wants(Output::Isotropic), capability: wants(Output::Capability), winch: wants(Output::Winch), ..Default::default() }
}

/// Every check a study's run makes before work, so that a study that cannot
/// run is refused before its output directory exists: each variant's grid
/// (and ground grid, for footprints) fits the memory budget.
pub fn check(study: &Study) -> Result<()> {
    let name = |v: &Variant, e: Error| Error::Variant { index: v.index, inputs: crate::study::describe_inputs(&v.inputs), cause: Box::new(e) };
    for v in &study.variants {
        let nodes = v.scenario.grid.len();
        crate::volume::check_memory(nodes, nodes as u64 * eval_options(study).bytes_per_node(&v.scenario)).map_err(|e| name(v, e))?;
        if study.outputs.contains(&Output::Footprint) || study.outputs.contains(&Output::Sections) {
            let ground = v.scenario.with_ground_grid(study.footprint_spacing).map_err(|e| name(v, e))?;
            let nodes = ground.grid.len();
            crate::volume::check_memory_for(nodes, nodes as u64, "the ground footprint", "its grid is set by study.footprint_spacing: give a coarser one")
                .map_err(|e| name(v, e))?;
        }
        if let Some(plan) = &v.coverage {
            for &z in &plan.heights {
                crate::sections::coverage::checked_plane(&v.scenario, z, plan.spacing_m, "study.footprint_spacing").map_err(|e| name(v, e))?;
            }
        }
    }
    Ok(())
}

/// The shards (of `count`) that still have unfinished variants under `out`.
pub fn incomplete_shards(study: &Study, root: &Path, count: usize) -> Vec<usize> {
    (0..count)
        .filter(|&i| {
            let shard = Shard { index: i, count };
            study.variants.iter().filter(|v| shard.contains(v.index)).any(|v| finished(root, &v.hash).is_none())
        })
        .collect()
}

/// Run the shard's variants of `study` on `engine` into `out`, which the
/// caller has locked for the shard ([`lock`]) and given this study's index
/// ([`write_index`]).
pub fn run(study: &Study, engine: &Engine, out: &OutputDir, _lock: &DirLock, shard: Shard, progress: &dyn Progress) -> Result<BatchReport> {
    let root = out.path().to_path_buf();
    check(study)?;
    let mine: Vec<&Variant> = study.variants.iter().filter(|v| shard.contains(v.index)).collect();
    progress.set_length(mine.len() as u64);
    let (mut ran, mut skipped, mut rows) = (0, 0, Vec::new());
    for v in mine {
        let row = match finished(&root, &v.hash) {
            // The stored row may come from an earlier version of the study
            // (or from an identical variant): its position and inputs are
            // this study's.
            Some(row) => {
                skipped += 1;
                ResultRow { variant: v.index, inputs: inputs_json(v), ..row }
            }
            None => {
                ran += 1;
                run_variant(study, v, engine, &root)?
            }
        };
        rows.push(row);
        progress.inc(1);
    }
    let mut written = Vec::new();
    if shard == Shard::ALL {
        let csv = results_csv(&study.keys, &rows)?;
        written.push(out.write("results.csv", csv.as_bytes())?);
        written.push(out.write_json("results.json", &rows)?);
        let (plot, figure) = write_study_figure(out, &study.name, &study.description, &study.keys, &csv)?;
        written.extend(["study.png", "study.svg", "study_series.json"].map(|name| root.join(name)));
        written.push(out.write("study.html", page::study_page(study, &csv, &plot, &figure)?.as_bytes())?);
    } else {
        let name = format!("shard-{}-of-{}.json", shard.index, shard.count);
        written.push(out.write_json(&name, &rows)?);
    }
    Ok(BatchReport { ran, skipped, rows, written })
}

/// One variant into `OUT/variants/<hash>/`, committed with `result.json` last.
fn run_variant(study: &Study, v: &Variant, engine: &Engine, root: &Path) -> Result<ResultRow> {
    let dir = variant_dir(root, &v.hash);
    let vout = OutputDir::prepare(&dir)?;
    // A run killed outright may have left temporaries behind.
    vout.remove_stale_temporaries();
    let result = (|| -> Result<ResultRow> {
        let hidden = crate::progress::Silent;
        let formats: &[export::Format] = if study.outputs.contains(&Output::Volume) { &study.formats } else { &[] };
        let request = job::VolumeRequest { options: eval_options(study), formats, drive: Default::default() };
        let job::VolumeJob { evaluation: ev, summary, .. } = job::stage_volume(&v.scenario, engine, request, &vout, &hidden)?;
        if study.outputs.contains(&Output::Sections) {
            let options = SectionOptions { heights: Vec::new(), footprint_spacing: study.footprint_spacing };
            report::write_sections(&v.scenario, &ev.volume, engine, &options, &vout, &hidden)?;
        }
        let footprint = if study.outputs.contains(&Output::Footprint) {
            Some(footprint::footprint_row(&v.scenario, study.footprint_spacing, engine)?.0)
        } else {
            None
        };
        // `cablespace coverage`'s files and numbers, into the variant's directory.
        let coverage = match &v.coverage {
            Some(plan) => Some(report::write_coverage(&v.scenario, &plan.heights, plan.spacing_m, engine, &vout, &hidden)?.rows.iter().map(CoverageAt::of).collect()),
            None => None,
        };
        let files = vout.staged_paths();
        let rel = |p: &PathBuf| p.strip_prefix(root).unwrap_or(p).display().to_string();
        let row = ResultRow {
            variant: v.index,
            hash: v.hash.clone(),
            inputs: inputs_json(v),
            grid: summary.grid,
            counts: summary.counts,
            volume_m3: summary.volume_m3,
            dynamic_static_ratio: summary.dynamic_static_ratio,
            backend: summary.backend.clone(),
            elapsed_s: summary.elapsed_s,
            points_per_second: summary.points_per_second,
            pulleys_m: summary.pulleys_m.clone(),
            footprint,
            capability: summary.capability.clone(),
            winch: summary.winch.clone(),
            coverage,
            files: files.iter().map(rel).collect(),
            config: v.scenario.config(),
        };
        vout.write_json("result.json", &row)?;
        Ok(row)
    })();
    match result {
        Ok(row) => {
            vout.commit(Some("result.json"))?;
            Ok(row)
        }
        Err(e) => {
            vout.abandon();
            Err(e)
        }
    }
}

