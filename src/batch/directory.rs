//! A study's output directory: its index (`study.json`), which study owns
//! it, and the lock that keeps two runs from writing it at once.

use std::path::Path;

use super::{StudyIndex, index};
use crate::error::{Error, Result};
use crate::output::OutputDir;
use crate::study::{Shard, Study};

/// The results files of a study's directory: they belong to its
/// `study.json` and go when it changes.
fn is_results_file(name: &str) -> bool {
    const RESULTS: [&str; 6] = ["results.csv", "results.json", "study.png", "study.svg", "study_series.json", "study.html"];
    RESULTS.contains(&name) || (name.starts_with("shard-") && name.ends_with(".json"))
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
                "it holds the results of study `{}` ({} variants, {shared} of them also in study `{}`, which replacing would reuse); give another output directory, or --replace to start `{}` there",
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
    index_dir.write_json("study.json", &new)?;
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

