//! Every number stays what it was: the outputs of a fixed set of commands on
//! the f64 CPU backend (volumes and maps, section data, footprint rows,
//! study CSVs, a checked path, a pose report, a mast-height answer), less
//! what legitimately differs between runs (timings, the backend's
//! description, the version), hashed and compared with
//! `tests/golden/outputs.sha256`.
//!
//! The HTML pages are left out: each is made of files hashed here (its
//! figures byte for byte, its numbers from the JSON files), and its wording
//! is checked by the page tests, not frozen.
//!
//! That manifest was written by the code before the application layer was
//! rebuilt (`CABLESPACE_GOLDEN=write cargo test --release --test golden`),
//! whose numbers the physics tests check independently; a refactor must
//! leave every line of it as it is. A deliberate change of a number (a new
//! model, a fixed defect) rewrites it in the same commit, saying why.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use sha2::{Digest, Sha256};

const BIN: &str = env!("CARGO_BIN_EXE_cablespace");
const MANIFEST: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/outputs.sha256");

/// Keys whose values depend on the machine or the run, not on the physics
/// (`plan`: which device computed what, and why).
const VOLATILE: [&str; 6] = ["elapsed_s", "points_per_second", "backend", "cablespace_version", "elapsed", "plan"];

fn strip(v: &mut Value) {
    match v {
        Value::Object(map) => {
            for k in VOLATILE {
                map.remove(k);
            }
            map.values_mut().for_each(strip);
        }
        Value::Array(items) => items.iter_mut().for_each(strip),
        _ => {}
    }
}

/// The bytes that must not change: JSON without volatile keys (canonical
/// form), CSV without volatile columns, anything else as it is.
fn normalized(path: &Path) -> Vec<u8> {
    let bytes = std::fs::read(path).unwrap();
    match path.extension().and_then(|e| e.to_str()) {
        Some("json") => {
            let mut v: Value = serde_json::from_slice(&bytes).unwrap();
            strip(&mut v);
            serde_json::to_vec(&v).unwrap()
        }
        Some("csv") => {
            let mut reader = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(bytes.as_slice());
            let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
            let header = rows.first().cloned().unwrap_or_default();
            let keep: Vec<usize> = (0..header.len()).filter(|&i| !VOLATILE.contains(&&header[i])).collect();
            let mut writer = csv::WriterBuilder::new().flexible(true).from_writer(Vec::new());
            for row in &rows {
                let cells: Vec<&str> = if row.len() == header.len() { keep.iter().map(|&i| &row[i]).collect() } else { row.iter().collect() };
                writer.write_record(cells).unwrap();
            }
            writer.into_inner().unwrap()
        }
        _ => bytes,
    }
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(files(&p));
        } else if !p.file_name().unwrap().to_string_lossy().starts_with('.') && p.extension().is_none_or(|e| e != "html") {
            out.push(p);
        }
    }
    out.sort();
    out
}

fn hash(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// (name, arguments, whether the command writes an output directory; if
/// not, its standard output is the result).
const RUNS: &[(&str, &[&str], bool)] = &[
    ("run", &["run", "--backend", "cpu"], true),
    ("volume-quarter", &["volume", "--backend", "cpu", "--margin", "--isotropic", "--capability", "--winch", "--drum-radius", "0.2", "--set", "grid.spacing=0.25"], true),
    ("volume-box", &["volume", "--backend", "cpu", "--capability", "--set", "motion.acceleration_box=[2,2,1]", "--set", "grid.spacing=1"], true),
    ("volume-orbit", &["volume", "--backend", "cpu", "--winch", "--winch-cases", "set", "--path-accelerations", "assets/paths/orbit.csv"], true),
    ("volume-rig", &["volume", "--backend", "cpu", "--margin", "--set", "robot.mast_height=6", "--set", "robot.mass=40", "--set", "robot.external_force=[5,-3,2]", "--set", "robot.tension_min=0"], true),
    ("sweep", &["footprint-sweep", "--backend", "cpu", "--heights", "2:15:0.25"], true),
    ("study-mast-height", &["batch", "assets/studies/mast-height.toml", "--backend", "cpu"], true),
    ("study-payload", &["batch", "assets/studies/payload-acceleration.toml", "--backend", "cpu"], true),
    ("study-isotropic", &["batch", "assets/studies/isotropic-acceleration.toml", "--backend", "cpu"], true),
    ("path-crane", &["check-path", "assets/paths/crane_up.csv"], true),
    ("tensions", &["tensions", "--json", "--at", "10,-5,12"], false),
    ("tensions-edge", &["tensions", "--json", "--at", "22.5,0,6"], false),
    ("min-mast-height", &["min-mast-height", "--footprint-side", "45", "--json"], false),
];

fn outputs() -> BTreeMap<String, String> {
    let tmp = tempfile::tempdir().unwrap();
    let mut manifest = BTreeMap::new();
    for (name, args, has_out) in RUNS {
        let out = tmp.path().join(name);
        let mut cmd = Command::new(BIN);
        cmd.current_dir(env!("CARGO_MANIFEST_DIR")).args(*args).arg("-q").env("NODEVICE_SELECT", "1");
        if *has_out {
            cmd.arg("--out").arg(&out);
        }
        let o = cmd.output().unwrap();
        assert!(o.status.code() == Some(0) || (*name == "path-crane" && o.status.code() == Some(1)), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        if *has_out {
            for f in files(&out) {
                let rel = f.strip_prefix(tmp.path()).unwrap().display().to_string();
                manifest.insert(rel, hash(&normalized(&f)));
            }
        } else {
            let path = tmp.path().join(format!("{name}.json"));
            std::fs::write(&path, &o.stdout).unwrap();
            manifest.insert(format!("{name} (stdout)"), hash(&normalized(&path)));
        }
    }
    manifest
}

#[test]
fn every_output_is_what_it_was() {
    let now = outputs();
    if std::env::var("CABLESPACE_GOLDEN").as_deref() == Ok("write") {
        let text: String = now.iter().map(|(k, v)| format!("{v}  {k}\n")).collect();
        std::fs::create_dir_all(Path::new(MANIFEST).parent().unwrap()).unwrap();
        std::fs::write(MANIFEST, text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(MANIFEST).expect("tests/golden/outputs.sha256 (write it with CABLESPACE_GOLDEN=write)");
    let before: BTreeMap<String, String> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let (h, name) = l.split_once("  ").unwrap();
            (name.to_string(), h.to_string())
        })
        .collect();
    let mut differ = Vec::new();
    for (name, h) in &before {
        match now.get(name) {
            Some(n) if n == h => {}
            Some(_) => differ.push(format!("changed: {name}")),
            None => differ.push(format!("missing: {name}")),
        }
    }
    for name in now.keys().filter(|k| !before.contains_key(*k)) {
        differ.push(format!("new: {name}"));
    }
    println!("{} outputs compared, {} differ", before.len(), differ.len());
    assert!(differ.is_empty(), "{} of {} outputs differ from tests/golden/outputs.sha256:\n{}", differ.len(), before.len(), differ.join("\n"));
}
