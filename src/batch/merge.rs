//! Merging the variant results of shard directories into one results file,
//! refusing missing and conflicting variants.

use std::path::{Path, PathBuf};

use super::{ResultRow, StudyIndex, results_csv, variant_dir};
use crate::error::{Error, Result};
use crate::output::OutputDir;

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
                format!(" (shards {})", names.join(", "))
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
    let csv = results_csv(&study.keys, &rows)?;
    out.write("results.csv", csv.as_bytes())?;
    out.write_json("results.json", &rows)?;
    // The study's description is not in its index: the figure names it alone.
    super::write_study_figure(out, &study.name, "", &study.keys, &csv)?;
    out.write_json("study.json", &study)?;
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

