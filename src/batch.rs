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
    pub pulleys_m: [[f64; 3]; 4],
    pub footprint: Option<FootprintRow>,
    /// Capability and winch figures, when asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub capability: Option<crate::volume::CapabilitySummary>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub winch: Option<crate::volume::WinchSummary>,
    /// Files written for the variant, relative to the batch's output directory.
    pub files: Vec<String>,
    /// The variant's effective configuration.
    pub config: Config,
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

fn json(value: &impl Serialize) -> Vec<u8> {
    (serde_json::to_string_pretty(value).unwrap_or_default() + "\n").into_bytes()
}

/// The results files of a study's directory: they belong to its
/// `study.json` and go when it changes.
fn is_results_file(name: &str) -> bool {
    name == "results.csv" || name == "results.json" || (name.starts_with("shard-") && name.ends_with(".json"))
}

/// The study recorded in `root/study.json`, if any.
fn recorded_index(root: &Path) -> Result<Option<StudyIndex>> {
    let path = root.join("study.json");
    match std::fs::read_to_string(&path) {
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| Error::BatchDirectory { path: path.clone(), why: format!("not a cablespace study index ({e}): is {} a batch output directory?", root.display()) }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(Error::output(path, e)),
    }
}

/// Make `root/study.json` this study's (merge and `plan` read it), refusing
/// a directory that holds another study's results unless `replace`.
///
/// The same study (by name) may have changed since it last ran here: then
/// the new `study.json` is committed together with the removal of the
/// results files of the old version, so `results.csv` never describes
/// another study than `study.json`; finished variants stay (they are found
/// by hash, and a variant both versions share is not run again).
pub fn write_index(study: &Study, root: &Path, replace: bool) -> Result<()> {
    let new = index(study);
    let old = recorded_index(root)?;
    if old.as_ref() == Some(&new) {
        return Ok(());
    }
    if let Some(old) = &old
        && old.name != new.name
        && !replace
    {
        let shared = old.variants.iter().filter(|o| new.variants.iter().any(|n| n.hash == o.hash)).count();
        return Err(Error::OtherStudy {
            path: root.to_path_buf(),
            why: format!(
                "it holds the results of study `{}` ({} variants, {shared} of them also in study `{}`, which a --replace would reuse); give another output directory, or --replace to start `{}` there",
                old.name,
                old.variants.len(),
                new.name,
                new.name
            ),
        });
    }
    let index_dir = OutputDir::prepare(root)?;
    if old.is_some() {
        for entry in std::fs::read_dir(root).map_err(|e| Error::output(root, e))?.flatten() {
            let name = entry.file_name().to_string_lossy().to_string();
            if is_results_file(&name) {
                index_dir.remove(&name);
            }
        }
    }
    index_dir.write("study.json", &json(&new))?;
    index_dir.commit(None).map(|_| ())
}

/// Exclusive use of a batch output directory for the time it is held: an
/// unsharded run holds the whole directory, a shard holds its own shard and
/// shares the directory with other shards (`flock` on the directory itself
/// and, for a shard, on `.shard-i-of-n.lock`; the kernel releases them when
/// the process ends, however it ends).
#[derive(Debug)]
pub struct DirLock {
    _files: Vec<std::fs::File>,
}

/// Lock `root` (which must exist) for `shard`; refuses at once, with what
/// holds it, when another run of cablespace does.
pub fn lock(root: &Path, shard: Shard) -> Result<DirLock> {
    let busy = |why: String| Error::OutputInUse { path: root.to_path_buf(), why };
    let dir = std::fs::File::open(root).map_err(|e| Error::output(root, e))?;
    if shard == Shard::ALL {
        dir.try_lock().map_err(|_| busy("another `cablespace batch` is writing it; wait for that run to end, or give another output directory".into()))?;
        return Ok(DirLock { _files: vec![dir] });
    }
    dir.try_lock_shared().map_err(|_| busy("an unsharded `cablespace batch` is writing it; wait for that run to end".into()))?;
    let path = root.join(format!(".shard-{}-of-{}.lock", shard.index, shard.count));
    let own = std::fs::OpenOptions::new().create(true).truncate(false).write(true).open(&path).map_err(|e| Error::output(path, e))?;
    own.try_lock()
        .map_err(|_| busy(format!("another run of shard {}/{} is writing it; each shard runs once at a time", shard.index, shard.count)))?;
    Ok(DirLock { _files: vec![dir, own] })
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
    let name = |v: &Variant, e: Error| Error::Variant { index: v.index, inputs: crate::study::describe_inputs(&v.inputs), source: Box::new(e) };
    for v in &study.variants {
        let nodes = v.scenario.grid.len();
        crate::volume::check_memory(nodes, nodes as u64 * eval_options(study).bytes_per_node(&v.scenario)).map_err(|e| name(v, e))?;
        if study.outputs.contains(&Output::Footprint) || study.outputs.contains(&Output::Sections) {
            let ground = v.scenario.with_ground_grid(study.footprint_spacing).map_err(|e| name(v, e))?;
            let nodes = ground.grid.len();
            crate::volume::check_memory(nodes, nodes as u64).map_err(|e| name(v, e))?;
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
        written.push(out.write("results.csv", results_csv(&study.keys, &rows)?.as_bytes())?);
        written.push(out.write("results.json", &json(&rows))?);
    } else {
        let name = format!("shard-{}-of-{}.json", shard.index, shard.count);
        written.push(out.write(&name, &json(&rows))?);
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
        let request = job::VolumeRequest { options: eval_options(study), formats, drum_radius: None };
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
            pulleys_m: summary.pulleys_m,
            footprint,
            capability: summary.capability.clone(),
            winch: summary.winch.clone(),
            files: files.iter().map(rel).collect(),
            config: v.scenario.config(),
        };
        vout.write("result.json", &json(&row))?;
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

/// Gather the variant results under `dirs` into `out`'s results files.
/// A variant finished in several directories must have the same result in
/// each (timing and backend aside, which come from the first directory that
/// has it): conflicting copies are refused, naming both files and the
/// variant's hash, so the merge never depends on the order of `dirs`.
pub fn merge(dirs: &[PathBuf], out: &OutputDir) -> Result<Vec<ResultRow>> {
    let Some(first) = dirs.first() else {
        return Err(Error::Merge("it needs at least one batch output directory".into()));
    };
    let read_index = |d: &Path| -> Result<StudyIndex> {
        let p = d.join("study.json");
        let text = std::fs::read_to_string(&p)
            .map_err(|_| Error::BatchDirectory { path: d.to_path_buf(), why: "not a cablespace batch output directory (it has no study.json)".into() })?;
        serde_json::from_str(&text).map_err(|e| Error::BatchDirectory { path: p.clone(), why: format!("not a cablespace study index: {e}") })
    };
    let study = read_index(first)?;
    for d in &dirs[1..] {
        if read_index(d)? != study {
            return Err(Error::Merge(format!(
                "{} holds another study (or another version of it) than {}",
                d.display(),
                first.display()
            )));
        }
    }
    let mut rows = Vec::new();
    let mut missing = Vec::new();
    for entry in &study.variants {
        // Every directory's copy: they must agree, whatever the argument order.
        let mut copies = Vec::new();
        for d in dirs {
            if let Some(copy) = merge_copy(d, &entry.hash)? {
                copies.push(copy);
            }
        }
        let Some((first_path, first_row)) = copies.first() else {
            missing.push(entry.variant);
            continue;
        };
        for (path, row) in &copies[1..] {
            let differ = differing_fields(first_row, row);
            if !differ.is_empty() {
                return Err(Error::Merge(format!(
                    "variant {} (hash {}) has conflicting results: {} and {} differ in {}; delete the wrong copy's variants/{} directory and run the batch into that directory again (finished variants are skipped)",
                    entry.variant,
                    entry.hash,
                    first_path.display(),
                    path.display(),
                    differ.join(", "),
                    entry.hash
                )));
            }
        }
        // Copies agree but for timing and backend: those of the first directory.
        rows.push(ResultRow { variant: entry.variant, inputs: entry.inputs.clone(), ..first_row.clone() });
    }
    if !missing.is_empty() {
        let list: Vec<String> = missing.iter().take(20).map(|i| i.to_string()).collect();
        // Name the shards to rerun when the shard files tell their count.
        let shard_hint = shard_count(dirs)
            .map(|n| {
                let mut shards: Vec<usize> = missing.iter().map(|v| v % n).collect();
                shards.dedup();
                shards.sort_unstable();
                shards.dedup();
                let names: Vec<String> = shards.iter().map(|i| format!("{i}/{n}")).collect();
                format!(" (--shard {})", names.join(", "))
            })
            .unwrap_or_default();
        return Err(Error::Merge(format!(
            "{} of {} variants of study `{}` have no result yet (variant {}{}); run the batch{shard_hint} again: finished variants are skipped",
            missing.len(),
            study.variants.len(),
            study.name,
            list.join(", "),
            if missing.len() > 20 { ", …" } else { "" }
        )));
    }
    out.write("results.csv", results_csv(&study.keys, &rows)?.as_bytes())?;
    out.write("results.json", &json(&rows))?;
    out.write("study.json", &json(&study))?;
    Ok(rows)
}

/// For `merge`: the result of `hash` in batch output directory `dir` and its
/// path, or None when the variant has none there. A `result.json` that
/// cannot be read, is not a variant result or records another hash is
/// refused (naming it) rather than passed over for another directory's copy.
fn merge_copy(dir: &Path, hash: &str) -> Result<Option<(PathBuf, ResultRow)>> {
    let path = variant_dir(dir, hash).join("result.json");
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(Error::BatchDirectory { path: path.clone(), why: format!("cannot read it ({e})") }),
    };
    let rerun = format!("delete it and run the batch into {} again (finished variants are skipped)", dir.display());
    let row: ResultRow = serde_json::from_str(&text)
        .map_err(|e| Error::BatchDirectory { path: path.clone(), why: format!("not a cablespace variant result ({e}); {rerun}") })?;
    if row.hash != hash {
        return Err(Error::BatchDirectory { path: path.clone(), why: format!("records variant hash {}, not {hash} (its directory); {rerun}", row.hash) });
    }
    Ok(Some((path, row)))
}

/// For `merge`: the fields in which two copies of one variant's result
/// differ, leaving out what legitimately differs between runs of the same
/// variant (timing and backend) and what merge takes from the study index
/// (position and inputs).
fn differing_fields(a: &ResultRow, b: &ResultRow) -> Vec<String> {
    const RUN_SPECIFIC: [&str; 5] = ["variant", "inputs", "backend", "elapsed_s", "points_per_second"];
    let object = |r: &ResultRow| match serde_json::to_value(r) {
        Ok(serde_json::Value::Object(o)) => o,
        _ => serde_json::Map::new(),
    };
    let (a, b) = (object(a), object(b));
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).filter(|k| !RUN_SPECIFIC.contains(&k.as_str())).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter().filter(|k| a.get(k.as_str()) != b.get(k.as_str())).cloned().collect()
}

/// The shard count of the `shard-i-of-n.json` files in `dirs`, if any.
fn shard_count(dirs: &[PathBuf]) -> Option<usize> {
    dirs.iter().filter_map(|d| std::fs::read_dir(d).ok()).flatten().flatten().find_map(|e| {
        let name = e.file_name().to_string_lossy().to_string();
        name.strip_prefix("shard-")?.strip_suffix(".json")?.split_once("-of-")?.1.parse().ok()
    })
}

/// The results table: inputs, then the summary figures, then the footprint
/// metrics (formatted as `footprint-sweep` formats them), then timing.
pub fn results_csv(keys: &[String], rows: &[ResultRow]) -> Result<String> {
    let with_footprint = rows.iter().any(|r| r.footprint.is_some());
    let with_isotropic = rows.iter().any(|r| r.counts.isotropic.is_some());
    let with_set = rows.iter().any(|r| r.counts.set.is_some());
    let with_capability = rows.iter().any(|r| r.capability.is_some());
    let with_winch = rows.iter().any(|r| r.winch.is_some());
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = vec!["variant".into(), "hash".into()];
    header.extend(keys.iter().cloned());
    header.extend(["nodes", "spacing_m", "static_nodes", "dynamic_nodes"].map(String::from));
    header.extend(crate::load::LoadCase::DYNAMIC.iter().map(|c| format!("{}_nodes", c.label())));
    header.extend(["static_m3", "dynamic_m3", "dynamic_static_ratio"].map(String::from));
    if with_isotropic {
        header.extend(["isotropic_nodes", "isotropic_m3"].map(String::from));
    }
    if with_set {
        header.extend(["set_nodes", "set_m3"].map(String::from));
    }
    if with_capability {
        header.extend(["a_max_median_m_s2", "a_max_max_m_s2"].map(String::from));
    }
    if with_winch {
        header.extend(["winch_max_n", "winch_p95_n", "winch_median_n"].map(String::from));
    }
    if with_footprint {
        header.extend(
            [
                "footprint_H_m",
                "dynamic_area_m2",
                "dynamic_side_m",
                "dynamic_bbox_fill",
                "static_area_m2",
                "static_side_m",
                "static_bbox_fill",
            ]
            .map(String::from),
        );
    }
    header.extend(["backend", "elapsed_s"].map(String::from));
    let fail = |e: csv::Error| Error::Internal(format!("writing CSV: {e}"));
    w.write_record(&header).map_err(fail)?;
    for r in rows {
        let mut rec: Vec<String> = vec![r.variant.to_string(), r.hash.clone()];
        for k in keys {
            rec.push(match r.inputs.get(k) {
                Some(serde_json::Value::String(s)) => s.clone(),
                Some(v) => v.to_string(),
                None => String::new(),
            });
        }
        let g = &r.grid;
        rec.push((g.nx * g.ny * g.nz).to_string());
        rec.push(g.spacing_m.to_string());
        rec.push(r.counts.static_.to_string());
        rec.push(r.counts.dynamic.to_string());
        rec.extend(crate::load::LoadCase::DYNAMIC.iter().map(|c| r.counts.case(*c).to_string()));
        rec.push(format!("{:.4}", r.volume_m3.static_));
        rec.push(format!("{:.4}", r.volume_m3.dynamic));
        rec.push(r.dynamic_static_ratio.map(|v| format!("{v:.6}")).unwrap_or_default());
        let count = |n: Option<u64>| n.map(|n| n.to_string()).unwrap_or_default();
        let m3 = |v: Option<f64>| v.map(|v| format!("{v:.4}")).unwrap_or_default();
        if with_isotropic {
            rec.extend([count(r.counts.isotropic), m3(r.volume_m3.isotropic)]);
        }
        if with_set {
            rec.extend([count(r.counts.set), m3(r.volume_m3.set)]);
        }
        if with_capability {
            let c = r.capability.as_ref();
            rec.extend([m3(c.and_then(|c| c.median_a_m_s2)), m3(c.map(|c| c.max_a_m_s2))]);
        }
        if with_winch {
            let w = r.winch.as_ref();
            rec.extend([m3(w.map(|w| w.max_tension_n)), m3(w.map(|w| w.p95_tension_n)), m3(w.map(|w| w.median_tension_n))]);
        }
        if with_footprint {
            match &r.footprint {
                Some(f) => {
                    rec.push(f.h_m.to_string());
                    rec.extend(f.csv_fields());
                }
                None => rec.extend(std::iter::repeat_n(String::new(), 7)),
            }
        }
        rec.push(r.backend.clone());
        rec.push(format!("{:.4}", r.elapsed_s));
        w.write_record(&rec).map_err(fail)?;
    }
    let bytes = w.into_inner().map_err(|e| Error::Internal(format!("writing CSV: {e}")))?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}
