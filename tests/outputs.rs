//! Output directories are transactions: a run that fails leaves the previous
//! results exactly as they were, and a run that cannot print its summary
//! (standard output unwritable) is a failed run that commits nothing.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_cablespace");

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                files.insert(p.strip_prefix(dir).unwrap().display().to_string(), std::fs::read(&p).unwrap());
            }
        }
    }
    files
}

fn run(args: &[&str], out: &Path, stdout: Stdio) -> (Option<i32>, String) {
    let o = Command::new(BIN).args(args).arg("--out").arg(out).stdout(stdout).stderr(Stdio::piped()).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!stderr.contains("panicked"), "{stderr}");
    (o.status.code(), stderr)
}

fn dev_full() -> Stdio {
    Stdio::from(std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap())
}

#[test]
fn a_commit_that_fails_leaves_the_previous_results_as_they_were() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    let (code, stderr) = run(&["volume", "-q", "--margin", "--set", "grid.spacing=1"], &out, Stdio::null());
    assert_eq!(code, Some(0), "{stderr}");
    // Block one target of the second run with a directory.
    std::fs::create_dir_all(out.join("workspace.vti/blocker")).unwrap();
    let before = snapshot(&out);
    assert!(before.contains_key("summary.json") && before.contains_key("margin.npy"));
    let (code, stderr) = run(&["volume", "-q", "--format", "npy,vti", "--set", "grid.spacing=1", "--set", "robot.mass=40"], &out, Stdio::null());
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("workspace.vti"), "{stderr}");
    assert_eq!(snapshot(&out), before, "the failed run changed the directory");
}

#[test]
fn an_unwritable_standard_output_fails_the_run_and_commits_nothing() {
    let dir = tempfile::tempdir().unwrap();
    // A fresh directory: nothing is created.
    let fresh = dir.path().join("fresh");
    let (code, stderr) = run(&["run", "--set", "grid.spacing=1", "--heights", "4,15"], &fresh, dev_full());
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("cannot write to standard output"), "{stderr}");
    assert!(!fresh.exists(), "outputs were written although the run failed");
    // A directory with results: they stay as they were.
    let used = dir.path().join("used");
    let (code, stderr) = run(&["volume", "--set", "grid.spacing=1"], &used, Stdio::null());
    assert_eq!(code, Some(0), "{stderr}");
    let before = snapshot(&used);
    let (code, stderr) = run(&["volume", "--set", "grid.spacing=1", "--set", "robot.mass=40"], &used, dev_full());
    assert_eq!(code, Some(2), "{stderr}");
    assert_eq!(snapshot(&used), before);
    // check-path: an infeasible move is exit 1 when its report is printed,
    // and exit 2 (nothing committed) when it cannot be.
    let crane = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/paths/crane_up.csv");
    let (code, stderr) = run(&["check-path", crane], &dir.path().join("path-ok"), Stdio::null());
    assert_eq!(code, Some(1), "{stderr}");
    assert!(dir.path().join("path-ok/path_check.json").is_file(), "an infeasible move's report is committed");
    let (code, stderr) = run(&["check-path", crane], &dir.path().join("path-full"), dev_full());
    assert_eq!(code, Some(2), "{stderr}");
    assert!(!dir.path().join("path-full").exists());
    // --quiet prints nothing, so the run succeeds and commits its results.
    let quiet = dir.path().join("quiet");
    let (code, stderr) = run(&["volume", "-q", "--set", "grid.spacing=1"], &quiet, dev_full());
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(snapshot(&quiet).keys().collect::<Vec<_>>(), ["summary.json", "workspace.npy"]);
}

#[test]
fn help_and_version_that_cannot_be_printed_exit_2() {
    for flag in ["--help", "--version"] {
        let o = Command::new(BIN).arg(flag).stdout(dev_full()).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{flag}: {}", String::from_utf8_lossy(&o.stderr));
        let o = Command::new(BIN).arg(flag).output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{flag}");
        assert!(!o.stdout.is_empty());
    }
    // A bad flag is still clap's exit 2 with its message.
    let o = Command::new(BIN).args(["volume", "--bogus"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--bogus"));
}
