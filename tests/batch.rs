//! Batch studies: the shipped studies, resuming after a kill, shards run by
//! two worker processes and merged, bad studies and full disks.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use serde_json::Value;

fn bin() -> PathBuf {
    assert_cmd::cargo::cargo_bin("cablespace")
}

fn cablespace(args: &[&str]) -> std::process::Output {
    Command::new(bin()).args(args).env("NODEVICE_SELECT", "1").output().unwrap()
}

fn ok(args: &[&str]) -> String {
    let out = cablespace(args);
    let text = String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{args:?} failed:\n{text}");
    text
}

/// results.json without what legitimately differs between runs.
fn rows(dir: &Path) -> Vec<Value> {
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    let mut rows: Vec<Value> = serde_json::from_str(&text).unwrap();
    for r in &mut rows {
        let o = r.as_object_mut().unwrap();
        o.remove("elapsed_s");
        o.remove("backend");
        // Throughput depends on the machine's load, not on the physics.
        o.remove("points_per_second");
    }
    rows
}

fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path).unwrap().lines().map(|l| l.split(',').map(String::from).collect()).collect()
}

#[test]
fn the_mast_height_study_matches_footprint_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let (b, f) = (dir.path().join("batch"), dir.path().join("sweep"));
    ok(&["batch", "assets/studies/mast-height.toml", "--backend", "cpu", "-q", "--out", b.to_str().unwrap()]);
    ok(&["footprint-sweep", "--backend", "cpu", "-q", "--heights", "1:15:0.5", "--out", f.to_str().unwrap()]);
    let batch = csv_rows(&b.join("results.csv"));
    let sweep = csv_rows(&f.join("footprint_sweep.csv"));
    assert_eq!(batch.len(), 30);
    assert_eq!(sweep.len(), 30);
    let col = |name: &str| batch[0].iter().position(|h| h == name).unwrap();
    let (h, first) = (col("robot.mast_height"), col("dynamic_area_m2"));
    // The same six columns, by name, in both files.
    assert_eq!(&batch[0][first..first + 6], &sweep[0][1..7]);
    let mut areas = Vec::new();
    for (i, (b, s)) in batch[1..].iter().zip(&sweep[1..]).enumerate() {
        // H = 1, 1.5, ..., 15 m in both.
        let height = 1.0 + 0.5 * i as f64;
        assert_eq!((b[h].parse::<f64>().unwrap(), s[0].parse::<f64>().unwrap()), (height, height));
        assert_eq!(b[col("footprint_H_m")].parse::<f64>().unwrap(), height);
        assert_eq!(&b[first..first + 6], &s[1..7], "footprint figures differ at H = {}", s[0]);
        areas.push(s[1].parse::<f64>().unwrap());
    }
    // Figures worth comparing: a footprint at every height, not one value.
    assert!(areas.iter().all(|a| *a > 0.0) && areas[0] < areas[areas.len() - 1], "{areas:?}");
}

/// A study slow enough on the CPU to be stopped midway.
fn slow_study(dir: &Path) -> PathBuf {
    let p = dir.join("slow.toml");
    std::fs::write(
        &p,
        "[study]\nname = \"slow\"\noutputs = [\"volume\"]\nformats = [\"npy\"]\n[base]\nset = { \"grid.spacing\" = 0.15 }\n[sweep]\n\"robot.mass\" = [20, 30, 40]\n\"motion.acceleration\" = [1, 2, 3]\n",
    )
    .unwrap();
    p
}

fn count_finished(out: &Path) -> usize {
    std::fs::read_dir(out.join("variants"))
        .map(|d| d.filter_map(|e| e.ok()).filter(|e| e.path().join("result.json").is_file()).count())
        .unwrap_or(0)
}

fn temporaries(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for e in walk(dir) {
        let n = e.file_name().unwrap().to_string_lossy().to_string();
        if n.ends_with(".tmp") {
            found.push(e);
        }
    }
    found
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(walk(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}

#[test]
fn a_killed_batch_resumes_to_identical_results() {
    let dir = tempfile::tempdir().unwrap();
    let study = slow_study(dir.path());
    let (killed, fresh) = (dir.path().join("killed"), dir.path().join("fresh"));
    let mut child = Command::new(bin())
        .args(["batch", study.to_str().unwrap(), "--backend", "cpu", "-q", "--out", killed.to_str().unwrap()])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while count_finished(&killed) < 2 && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child.kill().unwrap(); // SIGKILL: no chance to clean up
    child.wait().unwrap();
    let done = count_finished(&killed);
    assert!((2..9).contains(&done), "{done} variants finished before the kill");
    assert!(!killed.join("results.json").exists(), "results written by an unfinished batch");
    let text = ok(&["batch", study.to_str().unwrap(), "--backend", "cpu", "--out", killed.to_str().unwrap()]);
    assert!(text.contains(&format!("ran {}, skipped {done}", 9 - done)), "{text}");
    ok(&["batch", study.to_str().unwrap(), "--backend", "cpu", "-q", "--out", fresh.to_str().unwrap()]);
    assert_eq!(rows(&killed), rows(&fresh));
    assert_eq!(temporaries(&killed), Vec::<PathBuf>::new(), "temporary files left behind");
    // A third run does nothing but rewrite the results.
    let text = ok(&["batch", study.to_str().unwrap(), "--backend", "cpu", "--out", killed.to_str().unwrap()]);
    assert!(text.contains("ran 0, skipped 9"), "{text}");
}

#[test]
fn two_shard_workers_and_merge_equal_one_batch() {
    let dir = tempfile::tempdir().unwrap();
    let study = "assets/studies/payload-acceleration.toml";
    let (shared, single) = (dir.path().join("shared"), dir.path().join("single"));
    // Two worker processes at once, into one output directory.
    let workers: Vec<_> = (0..2)
        .map(|i| {
            Command::new(bin())
                .args(["batch", study, "--backend", "cpu", "-q", "--shard", &format!("{i}/2"), "--out", shared.to_str().unwrap()])
                .spawn()
                .unwrap()
        })
        .collect();
    for mut w in workers {
        assert!(w.wait().unwrap().success());
    }
    assert!(shared.join("shard-0-of-2.json").is_file() && shared.join("shard-1-of-2.json").is_file());
    assert!(!shared.join("results.json").exists());
    ok(&["merge", shared.to_str().unwrap()]);
    ok(&["batch", study, "--backend", "cpu", "-q", "--out", single.to_str().unwrap()]);
    assert_eq!(rows(&shared), rows(&single));
    assert_eq!(rows(&single).len(), 20);
    // Shards in separate directories merge too; a missing shard is named.
    let (a, b, merged) = (dir.path().join("a"), dir.path().join("b"), dir.path().join("merged"));
    ok(&["batch", study, "--backend", "cpu", "-q", "--shard", "0/3", "--out", a.to_str().unwrap()]);
    ok(&["batch", study, "--backend", "cpu", "-q", "--shard", "1/3", "--out", b.to_str().unwrap()]);
    let out = cablespace(&["merge", a.to_str().unwrap(), b.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("6 of 20 variants") && stderr.contains("variant 2, 5, 8"), "{stderr}");
    assert!(!merged.exists());
}

#[test]
fn bad_studies_are_rejected_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("[study]\nname = \"x\"\n[sweep]\n\"robot.mass\" = \"1:0:1\"\n", "stop is below start"),
        ("[study]\nname = \"x\"\n[sweep]\n\"robot.mas\" = [1]\n", "robot.mas"),
        ("[study]\nname = \"x\"\nsurprise = 1\n", "surprise"),
        ("[study]\nname = \"x\"\n[sweep]\n\"robot.tension_min\" = [10, 2000]\n", "variant 1"),
        ("[study]\nname = \"x\"\noutputs = [\"everything\"]\n", "everything"),
    ];
    for (text, needle) in cases {
        let p = dir.path().join("s.toml");
        std::fs::write(&p, text).unwrap();
        let out_dir = dir.path().join("never");
        let out = cablespace(&["batch", p.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{text}: {stderr}");
        assert!(stderr.contains(needle), "{text}: {stderr}");
        assert!(!out_dir.exists());
    }
}

#[test]
fn a_full_disk_is_a_clear_error_with_nothing_left_behind() {
    // A file-size limit stands in for a full disk: writes past it fail with
    // EFBIG (SIGXFSZ ignored), as ENOSPC would.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let script = format!("trap '' XFSZ; ulimit -f 64; exec {} volume -q --backend cpu --out {}", bin().display(), out.display());
    let run = Command::new("sh").arg("-c").arg(&script).output().unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("cannot write output") && stderr.contains("workspace.npy"), "{stderr}");
    assert!(!out.exists(), "output left behind: {:?}", walk(&out));
}

/// Two copies of a variant in two directories must agree: a tampered copy
/// is refused whichever directory comes first, naming both files and the
/// variant's hash; copies that differ only in timing merge.
#[test]
fn merge_refuses_conflicting_copies_of_a_variant_in_either_order() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("tiny.toml");
    std::fs::write(
        &study,
        "[study]\nname = \"tiny\"\n[base]\nconfig = \"table1\"\nset = { \"grid.spacing\" = 1.0 }\n[sweep]\n\"robot.mass\" = [10.0, 30.0]\n",
    )
    .unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for d in [&a, &b] {
        ok(&["batch", study.to_str().unwrap(), "--backend", "cpu", "-q", "--out", d.to_str().unwrap()]);
    }
    // Two runs of one study: equal but for timing, so they merge.
    let merged = dir.path().join("merged");
    ok(&["merge", a.to_str().unwrap(), b.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert_eq!(rows(&merged), rows(&a));
    // Tamper with b's copy of one variant.
    let hash = rows(&a)[1]["hash"].as_str().unwrap().to_string();
    let (file_a, file_b) = (a.join("variants").join(&hash).join("result.json"), b.join("variants").join(&hash).join("result.json"));
    let mut row: Value = serde_json::from_str(&std::fs::read_to_string(&file_b).unwrap()).unwrap();
    let count = row["counts"]["static"].as_u64().unwrap();
    row["counts"]["static"] = Value::from(count + 1);
    std::fs::write(&file_b, serde_json::to_string_pretty(&row).unwrap()).unwrap();
    for (first, second, name) in [(&a, &b, "ab"), (&b, &a, "ba")] {
        let out_dir = dir.path().join(name);
        let out = cablespace(&["merge", first.to_str().unwrap(), second.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr).to_string();
        assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
        for needle in [file_a.to_str().unwrap(), file_b.to_str().unwrap(), &hash, "conflicting", "counts"] {
            assert!(stderr.contains(needle), "{name}: `{needle}` not in {stderr}");
        }
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(!out_dir.exists(), "{name}: merge output written");
    }
    // A copy that is not a variant result is named too, not passed over.
    std::fs::write(&file_b, "{").unwrap();
    let out_dir = dir.path().join("broken");
    let out = cablespace(&["merge", a.to_str().unwrap(), b.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(file_b.to_str().unwrap()) && stderr.contains("not a cablespace variant result"), "{stderr}");
    assert!(!out_dir.exists());
}

/// A batch directory belongs to one study: a changed version of it (same
/// name) drops the old results with the new study.json, another study is
/// refused unless --replace, and two runs at once are refused.
#[test]
fn a_batch_directory_holds_one_study_and_one_run_at_a_time() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = out.to_str().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let study = |name: &str, masses: &str| {
        format!("[study]\nname = \"{name}\"\noutputs = [\"volume\"]\n[base]\nset = {{ \"grid.spacing\" = 2 }}\n[sweep]\n\"robot.mass\" = [{masses}]\n")
    };
    let v1 = write("v1.toml", &study("s", "20, 30"));
    ok(&["batch", &v1, "--backend", "cpu", "-q", "--out", o]);
    // The same study, changed and stopped before it finishes (here: a
    // variant that cannot be computed after the first is): the old
    // results.csv must not sit beside the new study.json.
    let v2 = write("v2.toml", &study("s", "20, 40, 50"));
    let hashes = |p: &Path| -> Vec<String> {
        let index: Value = serde_json::from_str(&std::fs::read_to_string(p.join("study.json")).unwrap()).unwrap();
        index["variants"].as_array().unwrap().iter().map(|v| v["hash"].as_str().unwrap().to_string()).collect()
    };
    let plan = cablespace(&["batch", &v2, "--plan", "1", "--out", o]);
    assert!(plan.status.success(), "{}", String::from_utf8_lossy(&plan.stderr));
    assert_eq!(hashes(&out).len(), 3);
    assert!(!out.join("results.csv").exists() && !out.join("results.json").exists(), "results of the old version left beside the new study.json");
    ok(&["batch", &v2, "--backend", "cpu", "-q", "--out", o]);
    let result_hashes: Vec<String> = rows(&out).iter().map(|r| r["hash"].as_str().unwrap().to_string()).collect();
    assert_eq!(result_hashes, hashes(&out));
    // They are v2's variants, not v1's.
    let masses: Vec<f64> = rows(&out).iter().map(|r| r["inputs"]["robot.mass"].as_f64().unwrap()).collect();
    assert_eq!(masses, [20.0, 40.0, 50.0]);
    // Another study into the same directory: refused, nothing changed.
    let other = write("other.toml", &study("t", "25"));
    let before: Vec<(PathBuf, Vec<u8>)> = walk(&out).into_iter().map(|p| (p.clone(), std::fs::read(&p).unwrap())).collect();
    let refused = cablespace(&["batch", &other, "--backend", "cpu", "-q", "--out", o]);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("belongs to another study: it holds the results of study `s`") && stderr.contains("--replace"), "{stderr}");
    let after: Vec<(PathBuf, Vec<u8>)> = walk(&out).into_iter().map(|p| (p.clone(), std::fs::read(&p).unwrap())).collect();
    assert_eq!(before, after);
    // ... unless asked.
    ok(&["batch", &other, "--backend", "cpu", "-q", "--replace", "--out", o]);
    assert_eq!(rows(&out).len(), 1);
    assert_eq!(rows(&out)[0]["hash"].as_str().unwrap(), hashes(&out)[0]);
    // Two runs at once: the second is refused while the first holds it
    // (stopped with SIGSTOP once it has begun, so it cannot finish first),
    // and the first completes.
    let slow = slow_study(dir.path());
    let busy = dir.path().join("busy");
    let mut first = Command::new(bin())
        .args(["batch", slow.to_str().unwrap(), "--backend", "cpu", "-q", "--out", busy.to_str().unwrap()])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !busy.join("study.json").exists() && t0.elapsed().as_secs() < 30 {
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    signal(first.id(), libc::SIGSTOP);
    let second = cablespace(&["batch", slow.to_str().unwrap(), "--backend", "cpu", "-q", "--out", busy.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("is in use: another `cablespace batch` is writing it"), "{stderr}");
    let shard = cablespace(&["batch", slow.to_str().unwrap(), "--backend", "cpu", "-q", "--shard", "0/2", "--out", busy.to_str().unwrap()]);
    assert_eq!(shard.status.code(), Some(2), "{}", String::from_utf8_lossy(&shard.stderr));
    signal(first.id(), libc::SIGCONT);
    assert!(first.wait().unwrap().success());
    assert_eq!(rows(&busy).len(), 9);
    // The same shard twice at once is refused too; two shards are not.
    let shard_dir = dir.path().join("shards");
    let spawn = |s: &str| {
        Command::new(bin())
            .args(["batch", slow.to_str().unwrap(), "--backend", "cpu", "-q", "--shard", s, "--out", shard_dir.to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let a = spawn("0/2");
    let t0 = std::time::Instant::now();
    while !shard_dir.join("study.json").exists() && t0.elapsed().as_secs() < 30 {
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    signal(a.id(), libc::SIGSTOP);
    let again = cablespace(&["batch", slow.to_str().unwrap(), "--backend", "cpu", "-q", "--shard", "0/2", "--out", shard_dir.to_str().unwrap()]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("another run of shard 0/2"), "{}", String::from_utf8_lossy(&again.stderr));
    let b = spawn("1/2");
    signal(a.id(), libc::SIGCONT);
    assert!(a.wait_with_output().unwrap().status.success());
    assert!(b.wait_with_output().unwrap().status.success());
}

/// Size checks run before the output directory exists.
#[test]
fn a_batch_refused_for_its_size_leaves_no_directory() {
    let dir = tempfile::tempdir().unwrap();
    let fine = dir.path().join("fine.toml");
    std::fs::write(&fine, "[study]\nname = \"f\"\noutputs = [\"footprint\"]\nfootprint_spacing = 1e-6\n[sweep]\n\"robot.mass\" = [20]\n").unwrap();
    let out = dir.path().join("never");
    let o = cablespace(&["batch", fine.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("variant 0"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!out.exists(), "{:?}", walk(&out));
    let o = Command::new(bin())
        .args(["batch", "assets/studies/mast-height.toml", "--out", out.to_str().unwrap()])
        .env("CABLESPACE_MEMORY_LIMIT", "100K")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    // Its 0.1 m footprint grid, 501 × 501 nodes, is what does not fit.
    assert!(stderr.contains("variant 0") && stderr.contains("251001 nodes") && stderr.contains("only 100.0 KiB is allowed by CABLESPACE_MEMORY_LIMIT"), "{stderr}");
    assert!(!out.exists(), "{:?}", walk(&out));
}

fn signal(pid: u32, sig: i32) {
    // SAFETY: kill(2) on our own child.
    assert_eq!(unsafe { libc::kill(pid as i32, sig) }, 0);
}

/// The size check counts the maps a study asks for, before the directory
/// exists (a capability study needs 6 bytes per node, not 1).
#[test]
fn the_size_check_counts_the_maps_a_study_asks_for() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("cap.toml");
    std::fs::write(&study, "[study]\nname = \"cap\"\noutputs = [\"capability\"]\n[sweep]\n\"robot.mass\" = [20, 30]\n").unwrap();
    let out = dir.path().join("never");
    // Table 1 at 0.5 m: 316,231 nodes, 1.8 MiB with the capability maps.
    let o = Command::new(bin())
        .args(["batch", study.to_str().unwrap(), "--backend", "cpu", "--out", out.to_str().unwrap()])
        .env("CABLESPACE_MEMORY_LIMIT", "1M")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("variant 0") && stderr.contains("316231 nodes need 1.8 MiB"), "{stderr}");
    assert!(!out.exists(), "{:?}", walk(&out));
    // The same study without the maps, 309 KiB a variant, runs under the same limit.
    let plain = dir.path().join("plain.toml");
    std::fs::write(&plain, "[study]\nname = \"plain\"\n[sweep]\n\"robot.mass\" = [20, 30]\n").unwrap();
    let fits = dir.path().join("fits");
    let o = Command::new(bin())
        .args(["batch", plain.to_str().unwrap(), "--backend", "cpu", "-q", "--out", fits.to_str().unwrap()])
        .env("CABLESPACE_MEMORY_LIMIT", "1M")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(rows(&fits).len(), 2);
}

/// `batch --set` changes every variant's base; a --set of a swept key is
/// refused (every variant would overrule it, so it would be ignored).
#[test]
fn batch_set_overrides_the_base_of_every_variant() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("s.toml");
    std::fs::write(&study, "[study]\nname = \"s\"\n[sweep]\n\"robot.mass\" = [20, 30]\n").unwrap();
    let out = dir.path().join("o");
    for bad in ["robot.mass=99", "robot.mass=-1"] {
        let o = cablespace(&["batch", study.to_str().unwrap(), "--backend", "cpu", "-q", "--set", "grid.spacing=2", "--set", bad, "--out", out.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad}: {stderr}");
        assert!(stderr.contains("--set robot.mass: the study varies robot.mass"), "{stderr}");
        assert!(!out.exists());
    }
    ok(&["batch", study.to_str().unwrap(), "--backend", "cpu", "-q", "--set", "grid.spacing=2", "--out", out.to_str().unwrap()]);
    let rows = rows(&out);
    assert_eq!(rows.len(), 2);
    for (row, mass) in rows.iter().zip([20.0, 30.0]) {
        assert_eq!(row["config"]["grid"]["spacing"].as_f64(), Some(2.0));
        assert_eq!(row["config"]["robot"]["mass"].as_f64(), Some(mass));
        assert_eq!(row["grid"]["spacing_m"].as_f64(), Some(2.0));
    }
    // A bad override is refused before any directory exists.
    let never = dir.path().join("never");
    let o = cablespace(&["batch", study.to_str().unwrap(), "--set", "grid.spacing=-1", "--out", never.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!never.exists());
}

/// A variant's effective configuration (results.json's `config`) as a robot
/// file for the single-run commands.
fn robot_file(row: &Value, path: &Path) -> String {
    std::fs::write(path, toml::to_string(&row["config"]).unwrap()).unwrap();
    path.display().to_string()
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// coverage.csv read here: one map of column to cell per height.
fn coverage_csv(path: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader.records().map(|r| header.iter().cloned().zip(r.unwrap().iter().map(String::from)).collect()).collect()
}

/// Every coverage column of a study's variant is what `cablespace coverage`
/// writes for that variant's robot at the same heights and spacing: in
/// results.json the numbers of its coverage.json bit for bit (the
/// rectangle's sides as its x_max − x_min and y_max − y_min), in
/// results.csv the cells of its coverage.csv (the sides formatted as it
/// formats the corners); and the variant's own coverage.json rows are the
/// command's. `given` runs the command with `--heights`/`--spacing` (the
/// study's keys), else without (the robot's site.working_heights or 0, H/3,
/// 2H/3, and 0.1 m, as the study resolves them).
fn check_coverage_against_the_command(out: &Path, heights: &[(&str, f64)], given: Option<(&str, &str)>, pitch: bool) -> usize {
    let json = rows(out);
    let csv = coverage_csv(&out.join("results.csv"));
    assert_eq!(json.len(), csv.len());
    let header: Vec<String> = csv[0].keys().cloned().collect();
    let mut compared = 0;
    for (row, cells) in json.iter().zip(&csv) {
        let v = row["variant"].as_u64().unwrap();
        let dir = out.join(format!("command-{v}"));
        let robot = robot_file(row, &out.join(format!("robot-{v}.toml")));
        let mut args = vec!["coverage", "--config", &robot, "--backend", "cpu", "-q", "--out", dir.to_str().unwrap()];
        if let Some((h, s)) = given {
            args.extend(["--heights", h, "--spacing", s]);
        }
        ok(&args);
        let command = read_json(&dir.join("coverage.json"));
        let command_csv = coverage_csv(&dir.join("coverage.csv"));
        let variant = read_json(&out.join("variants").join(row["hash"].as_str().unwrap()).join("coverage.json"));
        assert_eq!(variant["rows"], command["rows"], "variant {v}: its coverage.json");
        let ours = row["coverage"].as_array().expect("a coverage list in results.json");
        let theirs = command["rows"].as_array().unwrap();
        assert_eq!(ours.len(), theirs.len(), "variant {v}: heights");
        for ((c, t), tc) in ours.iter().zip(theirs).zip(&command_csv) {
            let z = t["z_m"].as_f64().unwrap();
            assert_eq!(c["z_m"].as_f64(), Some(z));
            assert_eq!(c["spacing_m"], t["spacing_m"]);
            assert_eq!(cells["coverage_spacing_m"], tc["spacing_m"], "variant {v}");
            let name = heights.iter().find(|(_, h)| *h == z).unwrap_or_else(|| panic!("variant {v}: height {z} not expected")).0;
            for ws in ["dynamic", "static"] {
                let (c, t) = (&c[ws], &t[ws]);
                let col = |f: &str| format!("coverage_z{name}_{ws}_{f}");
                assert_eq!(c["area_m2"].as_f64(), t["area_m2"].as_f64(), "variant {v} z {z} {ws}: area");
                assert_eq!(cells[&col("m2")], tc[&format!("{ws}_area_m2")], "variant {v} z {z} {ws}: area cell");
                let rect = &t["largest_rectangle"];
                let side = |axis: &str| rect[axis].as_array().map(|e| e[1].as_f64().unwrap() - e[0].as_f64().unwrap());
                assert_eq!(c["rect_x_m"].as_f64(), side("x_m"), "variant {v} z {z} {ws}: rectangle x");
                assert_eq!(c["rect_y_m"].as_f64(), side("y_m"), "variant {v} z {z} {ws}: rectangle y");
                let cell = |s: Option<f64>| s.map(|s| format!("{s:.4}")).unwrap_or_default();
                assert_eq!(cells[&col("rect_x_m")], cell(side("x_m")), "variant {v} z {z} {ws}");
                assert_eq!(cells[&col("rect_y_m")], cell(side("y_m")), "variant {v} z {z} {ws}");
                assert_eq!(c["pitch_covered_percent"].as_f64(), t["pitch_covered_percent"].as_f64(), "variant {v} z {z} {ws}: pitch");
                assert_eq!(header.contains(&col("pitch_percent")), pitch);
                if pitch {
                    assert!(t["pitch_covered_percent"].is_f64());
                    assert_eq!(cells[&col("pitch_percent")], tc[&format!("{ws}_pitch_covered_percent")]);
                }
                compared += 1;
            }
        }
        // A height the variant does not have: empty cells.
        for (name, z) in heights {
            if !theirs.iter().any(|t| t["z_m"].as_f64() == Some(*z)) {
                assert_eq!(cells[&format!("coverage_z{name}_dynamic_m2")], "", "variant {v} at {z}");
            }
        }
    }
    compared
}

#[test]
fn a_studys_coverage_is_what_cablespace_coverage_writes() {
    let dir = tempfile::tempdir().unwrap();
    // The study's heights and spacing, a site with a pitch, a height above
    // the lowest rig's masts (an empty section), sections that differ.
    let p = dir.path().join("s.toml");
    std::fs::write(
        &p,
        "[study]\nname = \"c\"\noutputs = [\"coverage\"]\nworking_heights = \"0:9:4.5\"\nfootprint_spacing = 0.5\n\
         [base]\nset = { \"grid.spacing\" = 2.0, \"site.pitch\" = [40, 20] }\n\
         [sweep]\n\"robot.mass\" = [20, 60]\n\"robot.mast_height\" = [6, 12]\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    ok(&["batch", p.to_str().unwrap(), "--backend", "cpu", "-q", "--out", out.to_str().unwrap()]);
    let n = check_coverage_against_the_command(&out, &[("0", 0.0), ("4.5", 4.5), ("9", 9.0)], Some(("0,4.5,9", "0.5")), true);
    assert_eq!(n, 4 * 3 * 2);
    let csv = coverage_csv(&out.join("results.csv"));
    // The values differ between variants, and the empty section above a 6 m rig is 0 m² with no rectangle.
    let areas: Vec<&str> = csv.iter().map(|r| r["coverage_z4.5_dynamic_m2"].as_str()).collect();
    assert!(areas.iter().collect::<std::collections::BTreeSet<_>>().len() == 4, "{areas:?}");
    assert_eq!((csv[0]["coverage_z9_dynamic_m2"].as_str(), csv[0]["coverage_z9_dynamic_rect_x_m"].as_str()), ("0.0000", ""));

    // No heights or spacing in the study: each robot's site.working_heights,
    // else 0, H/3 and 2H/3; 0.1 m.
    std::fs::write(
        &p,
        "[study]\nname = \"d\"\noutputs = [\"coverage\"]\n[base]\nset = { \"grid.spacing\" = 2.0 }\n\
         [[variant]]\n\"robot.mast_height\" = 6\n[[variant]]\n\"robot.mast_height\" = 9\n\
         [[variant]]\n\"robot.mast_height\" = 9\n\"site.working_heights\" = [1.5]\n",
    )
    .unwrap();
    let out = dir.path().join("out-defaults");
    ok(&["batch", p.to_str().unwrap(), "--backend", "cpu", "-q", "--out", out.to_str().unwrap()]);
    let heights = [("0", 0.0), ("1.5", 1.5), ("2", 2.0), ("3", 3.0), ("4", 4.0), ("6", 6.0)];
    assert_eq!(check_coverage_against_the_command(&out, &heights, None, false), (3 + 3 + 1) * 2);
    let header: Vec<String> = coverage_csv(&out.join("results.csv"))[0].keys().filter(|k| k.ends_with("_dynamic_m2")).cloned().collect();
    let mut want: Vec<String> = heights.iter().map(|(n, _)| format!("coverage_z{n}_dynamic_m2")).collect();
    want.sort();
    assert_eq!(header, want);
}

/// The coverage output changes the variants' hashes (so results without it
/// are not taken for results with it), and a rerun resumes them.
#[test]
fn coverage_settings_are_part_of_the_variant_hash() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("s.toml");
    let out = dir.path().join("out");
    let base = "[base]\nset = { \"grid.spacing\" = 2.0 }\n[sweep]\n\"robot.mass\" = [20, 30]\n";
    let hashes = |text: &str| -> (Vec<String>, String) {
        std::fs::write(&p, text).unwrap();
        let log = ok(&["batch", p.to_str().unwrap(), "--backend", "cpu", "--out", out.to_str().unwrap()]);
        (rows(&out).iter().map(|r| r["hash"].as_str().unwrap().to_string()).collect(), log)
    };
    let (plain, _) = hashes(&format!("[study]\nname = \"h\"\n{base}"));
    let (with, log) = hashes(&format!("[study]\nname = \"h\"\noutputs = [\"coverage\"]\nworking_heights = [0]\n{base}"));
    assert!(log.contains("ran 2, skipped 0"), "{log}");
    let (higher, _) = hashes(&format!("[study]\nname = \"h\"\noutputs = [\"coverage\"]\nworking_heights = [1]\n{base}"));
    let (finer, _) = hashes(&format!("[study]\nname = \"h\"\noutputs = [\"coverage\"]\nworking_heights = [1]\nfootprint_spacing = 0.5\n{base}"));
    let (again, log) = hashes(&format!("[study]\nname = \"h\"\noutputs = [\"coverage\"]\nworking_heights = [1]\nfootprint_spacing = 0.5\n{base}"));
    assert!(log.contains("ran 0, skipped 2"), "{log}");
    assert_eq!(again, finer);
    let mut all: Vec<&String> = plain.iter().chain(&with).chain(&higher).chain(&finer).collect();
    all.sort();
    all.dedup();
    assert_eq!(all.len(), 8, "{plain:?} {with:?} {higher:?} {finer:?}");
    // A study without coverage keeps the hashes it had: result.json of a plain run is reused.
    let (plain_again, log) = hashes(&format!("[study]\nname = \"h\"\n{base}"));
    assert_eq!(plain_again, plain);
    assert!(log.contains("ran 0, skipped 2"), "{log}");
}

#[test]
fn bad_coverage_settings_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let study = |keys: &str| format!("[study]\nname = \"x\"\n{keys}\n[base]\nset = {{ \"grid.spacing\" = 2.0 }}\n[sweep]\n\"robot.mass\" = [20, 30]\n");
    let cases = [
        ("outputs = [\"coverage\"]\nworking_heights = [0, -1]", "study.working_heights: -1 m must be a finite height at or above the ground"),
        ("outputs = [\"coverage\"]\nworking_heights = []", "study.working_heights: 0 heights"),
        ("outputs = [\"coverage\"]\nworking_heights = \"0:300:1\"", "301 heights: give 1 to 256"),
        ("outputs = [\"coverage\"]\nworking_heights = [\"high\"]", "\"high\" is not a height"),
        ("outputs = [\"coverage\"]\nworking_heights = \"5:1:1\"", "study.working_heights"),
        ("outputs = [\"coverage\"]\nfootprint_spacing = 0", "study.footprint_spacing = 0 must be positive"),
        ("outputs = [\"coverage\"]\nfootprint_spacing = -0.5", "study.footprint_spacing = -0.5 must be positive"),
        ("working_heights = [0, 5]", "outputs has no \"coverage\""),
        // Sections too fine for the memory budget (256 MiB here): 10⁸
        // nodes, 1 byte each for the bitmask, 6 with the coverage's flags
        // and figure: refused by size, naming the variant.
        ("outputs = [\"coverage\"]\nworking_heights = [0]\nfootprint_spacing = 0.005", "variant 0 (robot.mass = 20): the grid is too large"),
    ];
    for (keys, needle) in cases {
        let p = dir.path().join("s.toml");
        std::fs::write(&p, study(keys)).unwrap();
        let out_dir = dir.path().join("never");
        let out = Command::new(bin())
            .args(["batch", p.to_str().unwrap(), "--backend", "cpu", "--out", out_dir.to_str().unwrap()])
            .env("NODEVICE_SELECT", "1")
            .env("CABLESPACE_MEMORY_LIMIT", "256M")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{keys}: {stderr}");
        assert!(stderr.contains(needle), "{keys}: {stderr}");
        assert!(!stderr.contains("panicked"), "{keys}: {stderr}");
        assert!(!out_dir.exists(), "{keys}: a directory was made");
    }
    // A variant's own site.working_heights are the robot's: refused as the config refuses them.
    let p = dir.path().join("s.toml");
    std::fs::write(&p, "[study]\nname = \"x\"\noutputs = [\"coverage\"]\n[[variant]]\n\"site.working_heights\" = [1, nan]\n").unwrap();
    let out = cablespace(&["batch", p.to_str().unwrap(), "--out", dir.path().join("never").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("variant 0"));
}
