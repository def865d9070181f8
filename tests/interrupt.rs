//! Interrupts at random early times, while the GPU adapter is probed and the
//! pipelines compiled, under CPU load: every run ends with exit status 130
//! (interrupted, partial outputs removed) or 0 (finished first), or, when the
//! signal came before the handler was installed, by SIGINT's default action.
//! Never an abort (heap corruption), a segfault or a panic, and never a
//! temporary file or a half-written result left behind.

use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use rand::{RngExt, SeedableRng};

const BIN: &str = env!("CARGO_BIN_EXE_cablespace");

/// Runs per command; two run side by side to load both cores.
const TRIALS: usize = 200;

/// No temporary file anywhere under `dir`, and a directory that holds files
/// holds its completion marker (`summary.json` of a volume run,
/// `result.json` of each finished batch variant; a batch directory itself
/// may hold `study.json` and finished variants only: it resumes).
fn check_dir(dir: &Path, marker: &str) -> Result<(), String> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
    let mut names = Vec::new();
    for e in entries {
        let e = e.unwrap();
        let n = e.file_name().to_string_lossy().to_string();
        if n.ends_with(".tmp") || n.starts_with(".cablespace-probe-") {
            return Err(format!("temporary {n} left in {}", dir.display()));
        }
        if e.path().is_dir() {
            check_dir(&e.path(), if n == "variants" { "" } else { "result.json" })?;
        } else {
            names.push(n);
        }
    }
    if !marker.is_empty() && !names.is_empty() && !names.iter().any(|n| n == marker) {
        return Err(format!("{} holds {names:?} but no {marker}: a partial result", dir.display()));
    }
    Ok(())
}

fn interrupt_many(name: &str, args: &[&str], out_flag: &str, marker: &str, seed: u64) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let tmp = tempfile::tempdir().unwrap();
    let mut outcomes = std::collections::BTreeMap::<String, usize>::new();
    let mut failures = Vec::new();
    for pair in 0..TRIALS / 2 {
        let mut children = Vec::new();
        for k in 0..2 {
            let dir = tmp.path().join(format!("{name}-{pair}-{k}"));
            let mut cmd = Command::new(BIN);
            cmd.args(args).arg(out_flag).arg(&dir).arg("--quiet").stdout(Stdio::null()).stderr(Stdio::piped());
            // The window the defect lived in: 25–55 ms after start.
            let delay = Duration::from_micros(rng.random_range(0..90_000));
            children.push((cmd.spawn().unwrap(), delay, dir));
        }
        let start = std::time::Instant::now();
        let mut order: Vec<usize> = (0..children.len()).collect();
        order.sort_by_key(|&i| children[i].1);
        for i in order {
            let (child, delay, _) = &children[i];
            if let Some(wait) = delay.checked_sub(start.elapsed()) {
                std::thread::sleep(wait);
            }
            // SAFETY: kill(2) on our own child's pid.
            unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
        }
        for (child, delay, dir) in children {
            let output = child.wait_with_output().unwrap();
            let status = output.status;
            let stderr = String::from_utf8_lossy(&output.stderr).to_string();
            let outcome = match (status.code(), status.signal()) {
                (Some(130), _) => "exit 130".to_string(),
                (Some(0), _) => "exit 0 (finished first)".to_string(),
                (None, Some(libc::SIGINT)) => "SIGINT before the handler".to_string(),
                (code, signal) => {
                    failures.push(format!("after {delay:?}: exit {code:?}, signal {signal:?}; stderr: {stderr}"));
                    "failure".to_string()
                }
            };
            if stderr.contains("panicked") {
                failures.push(format!("after {delay:?}: a panic: {stderr}"));
            }
            if let Err(e) = check_dir(&dir, marker) {
                failures.push(format!("after {delay:?}: {e}"));
            }
            *outcomes.entry(outcome).or_default() += 1;
        }
    }
    println!("{name}: {TRIALS} interrupts: {outcomes:?}");
    assert!(failures.is_empty(), "{name}: {} of {TRIALS} runs went wrong:\n{}", failures.len(), failures.join("\n"));
    assert!(outcomes.get("exit 130").copied().unwrap_or(0) > TRIALS / 4, "{name}: too few runs were interrupted mid-way: {outcomes:?}");
}

#[test]
fn interrupting_a_gpu_volume_run_at_random_early_times_never_crashes() {
    interrupt_many("volume", &["volume", "--backend", "gpu", "--set", "grid.spacing=1"], "--out", "summary.json", 11);
}

#[test]
fn interrupting_a_gpu_batch_at_random_early_times_never_crashes() {
    let study = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/studies/payload-acceleration.toml");
    // The batch directory itself: study.json at once, results.json at the end.
    interrupt_many("batch", &["batch", study, "--backend", "gpu"], "--out", "", 12);
}
