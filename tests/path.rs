//! `check-path` and `--path-accelerations` refusing moves that are not
//! physical or too large to check: duplicated columns, magnitudes beyond the
//! stated bounds, time steps too short for finite differences, and more
//! samples than the cap (refused while reading).

use std::io::Write as _;
use std::path::Path;

use assert_cmd::Command;
use cablespace::trajectory::{MAX_ACCELERATION_M_S2, MAX_POSITION_M, MAX_SAMPLES, MAX_TIME_S, MIN_FD_STEP_S, Trajectory};

fn cablespace() -> Command {
    let mut c = Command::cargo_bin("cablespace").unwrap();
    c.env_remove("CABLESPACE_MEMORY_LIMIT").env("NODEVICE_SELECT", "1");
    c
}

/// `check-path` on `text` exits 2 with one line on stderr holding every
/// needle, and writes nothing.
fn refused(dir: &Path, text: &str, needles: &[&str]) {
    let path = dir.join("move.csv");
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    let assert = cablespace().arg("check-path").arg(&path).arg("--out").arg(&out).assert().code(2);
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    for needle in needles {
        assert!(stderr.contains(needle), "`{needle}` not in: {stderr} (for {text:?})");
    }
    assert_eq!(stderr.trim_end().lines().count(), 1, "not one line: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!out.exists(), "output left behind for {text:?}");
}

#[test]
fn check_path_refuses_a_header_naming_a_column_twice() {
    let dir = tempfile::tempdir().unwrap();
    for (text, needles) in [
        ("t,x,y,z,t\n0,0,0,5,9\n1,0,0,5,8\n2,0,0,5,7\n", &["names column t 2 times", "columns 1, 5"][..]),
        ("t,x,x,y,z\n0,0,3,0,5\n1,0,3,0,5\n2,0,3,0,5\n", &["names column x 2 times", "columns 2, 3"]),
        // Case-insensitive, as the columns are.
        ("t,x,y,z,Z\n0,0,0,5,6\n1,0,0,5,6\n2,0,0,5,6\n", &["names column z 2 times"]),
        ("t,x,y,z,ax,ay,az,AX\n0,0,0,5,0,0,0,1\n", &["names column ax 2 times"]),
    ] {
        refused(dir.path(), text, needles);
    }
    // Other columns are ignored, so their repeats are harmless.
    let path = dir.path().join("ok.csv");
    std::fs::write(&path, "t,x,y,z,note,note\n0,0,0,6,a,b\n1,0,0,6,c,d\n2,0,0,6,e,f\n").unwrap();
    cablespace().arg("check-path").arg(&path).arg("--out").arg(dir.path().join("ok")).assert().success();
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("ok/path_check.json")).unwrap()).unwrap();
    assert_eq!((report["samples"].as_u64(), report["feasible_samples"].as_u64()), (Some(3), Some(3)), "{report}");
}

#[test]
fn check_path_refuses_non_physical_magnitudes_naming_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let ok = "0,0,0,5\n1,0,0,5\n2,0,0,5\n";
    for (text, needles) in [
        ("t,x,y,z\n0,1e308,0,5\n1,0,0,5\n2,0,0,5\n".into(), vec!["line 2: x = `1e308`", "|x| ≤ 1e6 m"]),
        (format!("t,x,y,z\n{ok}3,0,-2e6,5\n"), vec!["line 5: y = `-2e6`", "|y| ≤ 1e6 m"]),
        // Comment lines count: the line is the file's.
        (format!("# a comment\nt,x,y,z\n# another\n{ok}4,0,0,1e7\n"), vec!["line 7: z = `1e7`", "|z| ≤ 1e6 m"]),
        (format!("t,x,y,z\n{ok}1e10,0,0,5\n"), vec!["line 5: t = `1e10`", "|t| ≤ 1e9 s"]),
        ("t,x,y,z,ax,ay,az\n0,0,0,5,0,0,1e308\n".into(), vec!["line 2: az = `1e308`", "|az| ≤ 1e4 m/s²"]),
        ("t,x,y,z,ax,ay,az\n0,0,0,5,0,0,0\n1,0,0,5,-20000,0,0\n".into(), vec!["line 3: ax = `-20000`", "|ax| ≤ 1e4 m/s²"]),
        // Steps so short that second differences overflow (1 m over 1e-300 s): refused
        // before they are computed, without printing 300 digits.
        ("t,x,y,z\n0,0,0,5\n1e-300,1,0,5\n2e-300,0,0,5\n".into(), vec!["line 3: t = 1e-300 s is only 1e-300 s", "at least 1e-6 s"]),
        // Finite, but far beyond any rig's acceleration: a jump of 1 m in 1 ms.
        ("t,x,y,z\n0,0,0,5\n0.001,0,0,5\n0.002,0,1,5\n0.003,0,1,5\n".into(), vec!["line 3: the acceleration ay = 1.000e6 m/s² by finite differences (of lines 2 to 4)", "|ay| ≤ 1e4 m/s²"]),
    ] {
        refused(dir.path(), &text, &needles);
    }
    // At the bounds, values are accepted (a pose 1,000 km away is infeasible, not malformed).
    let path = dir.path().join("edge.csv");
    std::fs::write(&path, "t,x,y,z,ax,ay,az\n-1e9,1e6,-1e6,1e6,1e4,-1e4,1e4\n1e9,0,0,5,0,0,0\n").unwrap();
    let assert = cablespace().arg("check-path").arg(&path).arg("--out").arg(dir.path().join("edge")).assert().code(1);
    let stdout = String::from_utf8_lossy(&assert.get_output().stdout).to_string();
    // No infinite number printed ("inf" only as in "infeasible").
    let no_inf = stdout.to_lowercase().match_indices("inf").all(|(i, _)| stdout.to_lowercase()[i..].starts_with("infeas"));
    assert!(no_inf && stdout.len() < 2000, "{stdout}");
    let t = Trajectory::read_csv(&path).unwrap();
    assert_eq!(t.samples.len(), 2);
    assert_eq!((MAX_POSITION_M, MAX_ACCELERATION_M_S2, MAX_TIME_S, MIN_FD_STEP_S), (1e6, 1e4, 1e9, 1e-6));
}

/// A move of `rows` samples 1 ms apart with given (zero) accelerations.
fn write_move(path: &Path, rows: usize, tail: &[u8]) {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    writeln!(f, "t,x,y,z,ax,ay,az").unwrap();
    for i in 0..rows {
        writeln!(f, "{},0,0,6,0,0,0", i as f64 * 1e-3).unwrap();
    }
    f.write_all(tail).unwrap();
}

#[test]
fn moves_beyond_max_samples_are_refused_while_reading() {
    const { assert!(MAX_SAMPLES <= 250_000, "check-path needs about 1.2 kB of memory per sample: keep the cap low") };
    let dir = tempfile::tempdir().unwrap();
    // Exactly the cap reads.
    let path = dir.path().join("cap.csv");
    write_move(&path, MAX_SAMPLES, b"");
    assert_eq!(Trajectory::read_csv(&path).unwrap().samples.len(), MAX_SAMPLES);
    // One more is refused at its line; what follows it (here a malformed row
    // and bytes that are not UTF-8) is never read.
    let path = dir.path().join("big.csv");
    write_move(&path, MAX_SAMPLES + 1, b"not,a,row\n\xff\xfe\n");
    let cap_line = format!("line {}: more than {MAX_SAMPLES} samples", MAX_SAMPLES + 2);
    let out = dir.path().join("out");
    let assert = cablespace().arg("check-path").arg(&path).arg("--out").arg(&out).assert().code(2);
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    assert!(stderr.contains(&cap_line) && stderr.contains("resample the move"), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(!out.exists());
    // --path-accelerations reads the move the same way.
    let out = dir.path().join("volume");
    let assert = cablespace()
        .args(["volume", "-q", "--backend", "cpu", "--set", "grid.spacing=2", "--path-accelerations"])
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2);
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    assert!(stderr.contains(&cap_line), "{stderr}");
    assert!(!out.exists());
}

/// Every infeasible window of a move is reported, first and last sample:
/// the crane rise flown twice (the second rise 10 m further up is
/// replaced by the same rise after a 1 s hover) has two windows, each the
/// run of samples the per-sample check marks infeasible.
#[test]
fn check_path_reports_every_infeasible_window() {
    let dir = tempfile::tempdir().unwrap();
    let crane = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/paths/crane_up.csv")).unwrap();
    let rows: Vec<(f64, String)> = crane
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| {
            let (t, rest) = l.split_once(',').unwrap();
            (t.parse().unwrap(), rest.to_string())
        })
        .collect();
    let end = rows.last().unwrap().0;
    let mut text = String::from("t,x,y,z\n");
    for (t, rest) in &rows {
        text += &format!("{t},{rest}\n");
    }
    // Back down to the start, hovering 1 s, then the same rise again.
    for (t, rest) in &rows {
        text += &format!("{},{rest}\n", (end + 1.0 + t) * 1.0);
    }
    let path = dir.path().join("twice.csv");
    // The jump back down between the two copies is itself infeasible; the
    // windows are whatever runs the per-sample check finds.
    std::fs::write(&path, text).unwrap();
    let out = dir.path().join("o");
    let o = cablespace().args(["check-path", path.to_str().unwrap(), "--out", out.to_str().unwrap()]).output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("path_check.json")).unwrap()).unwrap();
    // The runs of infeasible samples, from the per-sample flags.
    let flags: Vec<bool> = report["checks"].as_array().unwrap().iter().map(|c| c["feasible"].as_bool().unwrap()).collect();
    let mut runs = Vec::new();
    let mut i = 0;
    while i < flags.len() {
        if !flags[i] {
            let start = i;
            while i + 1 < flags.len() && !flags[i + 1] {
                i += 1;
            }
            runs.push((start as u64, i as u64));
        }
        i += 1;
    }
    let windows: Vec<(u64, u64)> =
        report["infeasible_windows"].as_array().unwrap().iter().map(|w| (w["first"].as_u64().unwrap(), w["last"].as_u64().unwrap())).collect();
    assert_eq!(windows, runs);
    assert!(windows.len() >= 2, "{windows:?}");
    // The first window is the crane's braking (samples 114–125).
    assert_eq!(windows[0], (114, 125));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains(&format!("infeasible in {} windows: samples 114–125 (t = 2.28–2.5 s)", windows.len())), "{stdout}");
}
