//! The command-line tool as a user sees it: outputs, and a clear exit-2 error
//! with no file left behind for every kind of bad input.

use std::path::Path;

use assert_cmd::Command;
use predicates::prelude::*;
use serde_json::Value;

fn cablespace() -> Command {
    let mut c = Command::cargo_bin("cablespace").unwrap();
    c.env_remove("CABLESPACE_MEMORY_LIMIT");
    c
}

/// Read a u8 `.npy` file without the writer's library: (shape, data).
fn read_npy_u8(path: &Path) -> (Vec<usize>, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY", "not an npy file");
    let (major, header_len, start) = match bytes[6] {
        1 => (1, u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        v => (v, u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize, 12),
    };
    assert!(major <= 3);
    let header = std::str::from_utf8(&bytes[start..start + header_len]).unwrap();
    assert!(header.contains("'descr': '|u1'"), "{header}");
    assert!(header.contains("'fortran_order': False"), "{header}");
    let shape_text = header.split("'shape': (").nth(1).unwrap().split(')').next().unwrap();
    let shape: Vec<usize> = shape_text.split(',').filter(|s| !s.trim().is_empty()).map(|s| s.trim().parse().unwrap()).collect();
    (shape, bytes[start + header_len..].to_vec())
}

#[test]
fn volume_writes_a_numpy_volume_and_a_summary_that_agree() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("res");
    cablespace()
        .args(["volume", "--set", "grid.spacing=1", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("dynamic / static"));
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let (shape, data) = read_npy_u8(&out.join("workspace.npy"));
    assert_eq!(shape, vec![16, 51, 51]);
    assert_eq!(data.len(), 16 * 51 * 51);
    let g = &summary["grid"];
    assert_eq!((g["nx"].as_u64(), g["ny"].as_u64(), g["nz"].as_u64()), (Some(51), Some(51), Some(16)));
    assert_eq!(g["spacing_m"].as_f64(), Some(1.0));
    assert_eq!(g["origin_m"], serde_json::json!([-25.0, -25.0, 0.0]));
    let count = |bit: u8| data.iter().filter(|&&m| m & (1 << bit) != 0).count() as u64;
    for (bit, key) in ["static", "+x", "-x", "+y", "-y", "+z", "-z"].iter().enumerate() {
        assert_eq!(summary["counts"][key].as_u64(), Some(count(bit as u8)), "{key}");
    }
    let dynamic = data.iter().filter(|&&m| m & 0x7e == 0x7e).count() as u64;
    assert_eq!(summary["counts"]["dynamic"].as_u64(), Some(dynamic));
    assert_eq!(summary["volume_m3"]["dynamic"].as_f64(), Some(dynamic as f64));
    let ratio = summary["dynamic_static_ratio"].as_f64().unwrap();
    assert!((ratio - dynamic as f64 / count(0) as f64).abs() < 1e-15);
    for key in ["backend", "elapsed_s", "points_per_second"] {
        assert!(!summary[key].is_null(), "summary.json lacks {key}");
    }
    // No temporary files are left beside the outputs.
    let mut names: Vec<String> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(names, ["summary.json", "workspace.npy"]);
}

#[test]
fn run_is_the_main_job_on_table1_into_out() {
    let dir = tempfile::tempdir().unwrap();
    cablespace()
        .current_dir(dir.path())
        .arg("run")
        .assert()
        .success()
        .stdout(predicate::str::contains("H = 15 m, B = 50 m").and(predicate::str::contains("81.37 %")));
    assert!(dir.path().join("out/workspace.npy").is_file());
    assert!(dir.path().join("out/summary.json").is_file());
}

#[test]
fn tensions_reports_every_load_case_at_a_pose() {
    let out = cablespace().args(["tensions", "--at", "0,0,5", "--json"]).assert().success();
    let report: Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let cases = report["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 7);
    let t = cases[0]["min_norm_tensions_n"].as_array().unwrap();
    // Centre hover: the weight shared equally, W / (4 u_z) with u_z = 10/√1350.
    let expected = 26.5 * 9.8 / (4.0 * 10.0 / 1350f64.sqrt());
    assert_eq!(t.len(), 4);
    for ti in t {
        assert!((ti.as_f64().unwrap() - expected).abs() < 1e-9, "{ti} vs {expected}");
    }
    // Just below a corner pulley no case can be held: each row says "no",
    // with no tensions.
    let out = cablespace().args(["tensions", "--at", "-24,-24,14.9"]).assert().success();
    let stdout = String::from_utf8_lossy(&out.get_output().stdout).to_string();
    assert!(stdout.contains("λ_l"), "{stdout}");
    for case in ["static", "+x", "-x", "+y", "-y", "+z", "-z"] {
        let row = stdout.lines().find(|l| l.split_whitespace().next() == Some(case)).unwrap_or_else(|| panic!("no {case} row: {stdout}"));
        assert_eq!(row.split_whitespace().nth(1), Some("no"), "{row}");
    }
    let out = cablespace().args(["tensions", "--at", "-24,-24,14.9", "--json"]).assert().success();
    let report: Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    for c in report["cases"].as_array().unwrap() {
        assert_eq!((c["feasible"].as_bool(), c["min_norm_tensions_n"].is_null()), (Some(false), true), "{c}");
    }
    cablespace()
        .args(["tensions", "--at", "25,25,15"])
        .assert()
        .success()
        .stdout(predicate::str::contains("at pulley 1"));
}

/// Run `volume` with `args` into a fresh directory; assert exit 2, a message
/// containing `needle`, no panic, and no output left behind.
fn rejects(args: &[&str], needle: &str) {
    rejects_with(args, needle, &[]);
}

fn rejects_with(args: &[&str], needle: &str, env: &[(&str, &str)]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut cmd = cablespace();
    cmd.current_dir(dir.path()).arg("volume").args(args).arg("--out").arg(&out);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let assert = cmd.assert().code(2);
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    assert!(stderr.contains(needle), "stderr lacks `{needle}`:\n{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.trim().lines().count() <= 3, "error should be one short paragraph:\n{stderr}");
    assert!(!out.exists(), "output directory left behind for {args:?}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "files left behind for {args:?}");
}

fn config_file(text: &str) -> tempfile::NamedTempFile {
    let f = tempfile::Builder::new().suffix(".toml").tempfile().unwrap();
    std::fs::write(f.path(), text).unwrap();
    f
}

const GOOD: &str = "[robot]\nmast_height = 15\nmast_spacing = 50\nmass = 26.5\ntension_min = 10\ntension_max = 980\n[motion]\nacceleration = 2\n";

#[test]
fn malformed_toml_is_rejected() {
    let f = config_file("[robot\nmass = 1");
    rejects(&["--config", f.path().to_str().unwrap()], "not valid TOML");
}

#[test]
fn unknown_keys_are_named() {
    let f = config_file(&format!("{GOOD}[grid]\nspacin = 0.5\n"));
    rejects(&["--config", f.path().to_str().unwrap()], "spacin");
    rejects(&["--set", "robot.masss=3"], "masss");
}

#[test]
fn missing_config_file_is_reported() {
    rejects(&["--config", "/nonexistent/robot.toml"], "cannot read config file");
}

#[test]
fn nan_and_negative_values_are_rejected() {
    rejects(&["--set", "robot.mass=nan"], "robot.mass = NaN is not a finite number");
    rejects(&["--set", "robot.mass=-1"], "robot.mass = -1 must be positive");
    rejects(&["--set", "robot.mast_height=-15"], "robot.mast_height = -15 must be positive");
    rejects(&["--set", "motion.acceleration=-2"], "must not be negative");
    rejects(&["--set", "robot.tension_min=-10"], "must not be negative");
    rejects(&["--set", "grid.x=[-inf, 5]"], "not a finite number");
}

#[test]
fn tension_limits_must_be_ordered() {
    rejects(&["--set", "robot.tension_min=980", "--set", "robot.tension_max=10"], "must be less than robot.tension_max");
    rejects(&["--set", "robot.tension_min=500", "--set", "robot.tension_max=500"], "must be less than");
}

#[test]
fn coincident_pulleys_are_rejected() {
    let f = config_file(
        "[robot]\npulleys = [[25, 25, 15], [-25, 25, 15], [25, 25, 15], [25, -25, 15]]\nmass = 26.5\ntension_min = 10\ntension_max = 980\n[motion]\nacceleration = 2\n",
    );
    rejects(&["--config", f.path().to_str().unwrap()], "pulleys 1 and 3 coincide");
}

#[test]
fn empty_and_zero_spacing_grids_are_rejected() {
    rejects(&["--set", "grid.spacing=0"], "grid.spacing = 0 must be positive");
    rejects(&["--set", "grid.x=[10, -10]"], "is empty");
}

#[test]
fn grids_beyond_memory_are_refused_with_the_numbers() {
    // 5001 × 5001 × 1501 nodes with the margin and capability maps (10
    // bytes a node): 350 GiB, beyond the memory of the machines this runs on
    // (a bitmask alone, 35 GiB, would fit some and start computing).
    rejects(&["--set", "grid.spacing=0.01", "--margin", "--capability"], "37540011501 nodes need 349.6 GiB of memory for the volume, but only");
    rejects(&["--set", "grid.spacing=0.01", "--margin", "--capability"], "is available on this machine");
    // The same check under an explicit budget: 501 × 501 × 151 nodes, a byte each.
    rejects_with(&["--set", "grid.spacing=0.1"], "37901151 nodes need 36.1 MiB of memory for the volume, but only 1.0 MiB is allowed by CABLESPACE_MEMORY_LIMIT", &[("CABLESPACE_MEMORY_LIMIT", "1M")]);
    rejects_with(&[], "CABLESPACE_MEMORY_LIMIT=`lots` is not a size", &[("CABLESPACE_MEMORY_LIMIT", "lots")]);
    // Beyond any machine: refused while validating.
    rejects(&["--set", "grid.spacing=0.001"], "more than the");
}

#[test]
fn unwritable_output_is_reported_before_computing() {
    for out in ["/proc/cablespace-out", "/dev/null/sub"] {
        let assert = cablespace().args(["volume", "--out", out]).assert().code(2);
        let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(stderr.contains("cannot write output"), "{stderr}");
    }
    // An existing file where the directory should be is left untouched.
    let f = config_file("keep me");
    let assert = cablespace().args(["volume", "--out"]).arg(f.path()).assert().code(2);
    assert!(String::from_utf8_lossy(&assert.get_output().stderr).contains("not a directory"));
    assert_eq!(std::fs::read_to_string(f.path()).unwrap(), "keep me");
}

#[test]
fn bad_flags_exit_2() {
    cablespace().args(["volume", "--set", "robot.mass"]).assert().code(2).stderr(predicate::str::contains("key=value"));
    cablespace().args(["tensions", "--at", "1,2"]).assert().code(2).stderr(predicate::str::contains("three"));
    cablespace().args(["volume", "--backend", "quantum"]).assert().code(2).stderr(predicate::str::contains("invalid value 'quantum' for '--backend"));
}

/// Integers read as reals, as cablespace reads config numbers.
fn widen(v: &toml::Value) -> toml::Value {
    match v {
        toml::Value::Integer(i) => toml::Value::Float(*i as f64),
        toml::Value::Array(a) => toml::Value::Array(a.iter().map(widen).collect()),
        toml::Value::Table(t) => toml::Value::Table(t.iter().map(|(k, v)| (k.clone(), widen(v))).collect()),
        other => other.clone(),
    }
}

#[test]
fn config_prints_the_effective_configuration() {
    let out = cablespace().args(["config", "--set", "robot.mast_height=4"]).assert().success();
    let stdout = String::from_utf8_lossy(&out.get_output().stdout).to_string();
    assert!(stdout.contains("mast_height = 4.0"), "{stdout}");
    // It is Table 1 with that one key changed, as TOML.
    let printed: toml::Value = toml::from_str(&stdout).unwrap_or_else(|e| panic!("not TOML ({e}):\n{stdout}"));
    let mut expected = widen(&toml::from_str(cablespace::config::TABLE1_TOML).unwrap());
    expected["robot"].as_table_mut().unwrap().insert("mast_height".into(), toml::Value::Float(4.0));
    // Keys Table 1 leaves to their defaults are printed with them.
    let defaults = [("robot", "gravity", toml::Value::Float(9.8)), ("robot", "external_force", toml::Value::Array(vec![toml::Value::Float(0.0); 3]))];
    for (section, key, value) in defaults {
        expected[section].as_table_mut().unwrap().entry(key).or_insert(value);
    }
    assert_eq!(printed, expected, "{stdout}");
    // And it loads as the same scenario the override gives.
    let file = config_file(&stdout);
    let again = cablespace::config::load(cablespace::config::Source::File(file.path()), &[]).unwrap();
    let direct = cablespace::config::load(cablespace::config::Source::Default, &["robot.mast_height=4".parse().unwrap()]).unwrap();
    assert_eq!(again, direct);
}

#[test]
fn outputs_are_world_readable_and_a_rerun_never_pairs_a_new_volume_with_an_old_summary() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("res");
    cablespace().args(["volume", "-q", "--set", "grid.spacing=1", "--out"]).arg(&out).assert().success();
    for f in ["summary.json", "workspace.npy"] {
        let mode = std::fs::metadata(out.join(f)).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode & 0o444, 0o444, "{f} has mode {mode:o}");
    }
    // The old summary is removed before a new volume is written, so a rerun
    // that cannot replace it stops before touching the volume: here
    // summary.json is a directory, and the old volume survives unchanged.
    let old_volume = std::fs::read(out.join("workspace.npy")).unwrap();
    std::fs::remove_file(out.join("summary.json")).unwrap();
    std::fs::create_dir(out.join("summary.json")).unwrap();
    std::fs::write(out.join("summary.json/keep"), "x").unwrap();
    cablespace()
        .args(["volume", "-q", "--set", "grid.spacing=1", "--set", "robot.mass=40", "--out"])
        .arg(&out)
        .assert()
        .code(2);
    assert_eq!(std::fs::read(out.join("workspace.npy")).unwrap(), old_volume);
}

#[test]
fn stdout_failures_are_errors_and_closed_pipes_are_not() {
    let bin = assert_cmd::cargo::cargo_bin("cablespace");
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    let out = std::process::Command::new(&bin).arg("config").stdout(full).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("standard output") && !stderr.contains("panicked"), "{stderr}");
    // A reader that stops early is not an error.
    let mut child = std::process::Command::new(&bin)
        .args(["tensions", "--at", "1,2,3", "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn single_pose_commands_ignore_the_grid_and_the_paper_label_is_for_table1_only() {
    cablespace().args(["tensions", "--at", "0,0,5", "--set", "grid.spacing=1e-9"]).assert().success();
    cablespace()
        .args(["tensions", "--at", "1e308,0,0"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("too far"));
    let dir = tempfile::tempdir().unwrap();
    cablespace()
        .current_dir(dir.path())
        .args(["volume", "--set", "robot.mass=40", "--set", "grid.spacing=1"])
        .assert()
        .success()
        .stdout(predicate::str::contains("dynamic / static").and(predicate::str::contains("paper").not()));
}

#[test]
fn an_interrupted_run_leaves_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("big");
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("cablespace"))
        .args(["volume", "-q", "--set", "grid.spacing=0.05", "--out"])
        .arg(&out)
        .spawn()
        .unwrap();
    // Wait until the run has created its output directory, then stop it.
    let t0 = std::time::Instant::now();
    while !out.exists() && t0.elapsed().as_secs() < 20 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(out.exists(), "the run never started");
    std::thread::sleep(std::time::Duration::from_millis(300));
    unsafe { libc_kill(child.id() as i32, 15) };
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status:?}");
    assert!(!out.exists(), "output directory left behind");
}

unsafe extern "C" {
    #[link_name = "kill"]
    fn libc_kill(pid: i32, sig: i32) -> i32;
}

#[test]
fn backend_gpu_without_an_adapter_is_a_clear_error_and_auto_falls_back_to_the_cpu() {
    // WGPU_BACKEND=dx12 on Linux: no adapter can exist.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let assert = cablespace()
        .env("WGPU_BACKEND", "dx12")
        .args(["volume", "--backend", "gpu", "--set", "grid.spacing=1", "--out"])
        .arg(&out)
        .assert()
        .code(2);
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    assert!(stderr.contains("no GPU adapter found") && stderr.contains("mesa-vulkan-drivers"), "{stderr}");
    assert!(stderr.contains("--backend cpu"), "{stderr}");
    assert!(!out.exists());
    let assert = cablespace()
        .env("WGPU_BACKEND", "dx12")
        .args(["volume", "--set", "grid.spacing=1", "--out"])
        .arg(&out)
        .assert()
        .success();
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    assert!(stderr.contains("using the CPU backend"), "{stderr}");
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["backend"].as_str().unwrap().starts_with("cpu"), "{summary}");
}

#[test]
fn an_unknown_adapter_name_lists_the_adapters() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let assert = cablespace()
        .args(["volume", "--backend", "gpu", "--adapter", "no-such-gpu-anywhere", "--set", "grid.spacing=1", "--out"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no-such-gpu-anywhere"));
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    assert!(!out.exists());
    // Every adapter `cablespace info` finds is listed, by name and backend.
    let info = cablespace().args(["info", "--json"]).assert().success();
    let info: Value = serde_json::from_slice(&info.get_output().stdout).unwrap();
    let adapters = info["gpu_adapters"].as_array().unwrap();
    if adapters.is_empty() {
        assert!(stderr.contains("no GPU adapter found"), "{stderr}");
    }
    for a in adapters {
        let listed = format!("{} ({})", a["name"].as_str().unwrap(), a["backend"].as_str().unwrap());
        assert!(stderr.contains("found: ") && stderr.contains(&listed), "`{listed}` not in: {stderr}");
    }
}

#[test]
fn sections_writes_every_figure_and_data_file_as_valid_png_and_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sec");
    let assert = cablespace()
        .args(["sections", "--set", "grid.spacing=1", "--heights", "3,4,15", "--footprint-spacing", "0.5", "--out"])
        .arg(&out)
        .assert()
        .success();
    let stdout = String::from_utf8_lossy(&assert.get_output().stdout).to_string();
    assert!(stdout.contains("median transversal") && stdout.contains("ground footprint"), "{stdout}");
    let mut names: Vec<String> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    let expected = [
        "coverage.csv",
        "coverage.json",
        "coverage.png",
        "footprint_sweep.csv",
        "footprint_sweep.json",
        "footprint_vs_height.png",
        "footprints.png",
        "sections.json",
        "top_surface.csv",
        "top_surface_difference.png",
        "top_surface_dynamic.png",
        "top_surface_static.png",
        "transversal_diagonal.csv",
        "transversal_diagonal.png",
        "transversal_median.csv",
        "transversal_median.png",
        "view3d.png",
    ];
    // Every figure also as SVG (tests/figures.rs checks them).
    let mut expected: Vec<String> = expected.iter().flat_map(|n| [n.to_string()].into_iter().chain(n.strip_suffix(".png").map(|s| format!("{s}.svg")))).collect();
    expected.sort();
    assert_eq!(names, expected);
    for name in names.iter().filter(|n| n.ends_with(".png")) {
        let bytes = std::fs::read(out.join(name)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name}");
        let (w, h) = (u32::from_be_bytes(bytes[16..20].try_into().unwrap()), u32::from_be_bytes(bytes[20..24].try_into().unwrap()));
        assert!(w >= 400 && h >= 200, "{name} is {w}×{h}");
    }
    let sweep = std::fs::read_to_string(out.join("footprint_sweep.csv")).unwrap();
    assert!(sweep.starts_with("H_m,dynamic_area_m2,dynamic_side_m,dynamic_bbox_fill,"), "{sweep}");
    assert_eq!(sweep.lines().count(), 4);
    let findings: Value = serde_json::from_str(&std::fs::read_to_string(out.join("sections.json")).unwrap()).unwrap();
    assert!(findings["footprint"]["side_at_15_m"].as_f64().is_some());
}

#[test]
fn footprint_sweep_rejects_bad_heights_and_scales_explicit_pulleys() {
    for (bad, why) in [("15:1:0.5", "stop is below start"), ("1:15:0", "must be positive"), ("a,b", "`a` is not a finite number"), ("1:15", "neither start:stop:step")] {
        rejects_sweep(&["--heights", bad], why);
    }
    rejects_sweep(&["--heights", "-1,4"], "mast_height = -1 must be positive");
    let f = config_file(
        "[robot]\npulleys = [[25, 25, 15], [-25, 25, 15], [-25, -25, 15], [25, -25, 15]]\nmass = 26.5\ntension_min = 10\ntension_max = 980\n[motion]\nacceleration = 2\n",
    );
    // Explicit pulleys scale with the highest one: the square rig given by
    // its pulleys sweeps exactly as the one given by H and B.
    let dir = tempfile::tempdir().unwrap();
    let sweep = |args: &[&str], out: &str| {
        cablespace().current_dir(dir.path()).args(["footprint-sweep", "-q", "--heights", "4,15", "--out", out]).args(args).assert().success();
        std::fs::read_to_string(dir.path().join(out).join("footprint_sweep.csv")).unwrap()
    };
    assert_eq!(sweep(&["--config", f.path().to_str().unwrap()], "pulleys"), sweep(&[], "table1"));
    let flat = config_file(
        "[robot]\npulleys = [[25, 25, 0], [-25, 25, 0], [-25, -25, 0], [25, -25, -1]]\nmass = 26.5\ntension_min = 10\ntension_max = 980\n[motion]\nacceleration = 2\n[grid]\nz = [-1, 0]\n",
    );
    rejects_sweep(&["--config", flat.path().to_str().unwrap()], "pulleys above the ground");
}

fn rejects_sweep(args: &[&str], needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let assert = cablespace().arg("footprint-sweep").args(args).arg("--out").arg(&out).assert().code(2);
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    assert!(stderr.contains(needle), "{stderr}");
    assert!(!out.exists());
}

/// docs/exports.md's ParaView recipe, applied to a `run` output: Threshold
/// 127–255 on `workspace` selects the dynamic workspace (bit 7 is set by
/// `run` and implies bits 0–6), 255 alone the isotropic one.
#[test]
fn the_documented_threshold_selects_the_dynamic_workspace_of_a_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    cablespace().args(["run", "-q", "--backend", "cpu", "--heights", "15", "--out"]).arg(&out).assert().success();
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let (_, data) = read_npy_u8(&out.join("workspace.npy"));
    let in_threshold = data.iter().filter(|&&v| (127..=255).contains(&v)).count() as u64;
    assert_eq!(in_threshold, summary["counts"]["dynamic"].as_u64().unwrap());
    assert_eq!(in_threshold, 197_309, "Table 1 at 0.5 m, as the docs say");
    assert_eq!(data.iter().filter(|&&v| v == 255).count() as u64, summary["counts"]["isotropic"].as_u64().unwrap());
    // The only values from 127 up are 127 and 255.
    assert!(data.iter().all(|&v| v <= 127 || v == 255));
}

/// A `--set` value that is not TOML (unquoted text) is refused with the
/// quoting that works; the quoted form is taken.
#[test]
fn unquoted_text_in_set_is_refused_with_the_quoted_form() {
    rejects(&["--set", "site.name=Foo"], "--set 'site.name=\"Foo\"'");
    let assert = cablespace().args(["config", "--set", "site.name=\"Foo\""]).assert().success();
    let text = String::from_utf8_lossy(&assert.get_output().stdout).to_string();
    assert!(text.contains("name = \"Foo\""), "{text}");
}

/// A study file's problems are named as the study file's, not a config's.
#[test]
fn study_file_errors_name_the_study_file() {
    let dir = tempfile::tempdir().unwrap();
    let refused = |study: &Path, needle: &str| {
        let assert = cablespace().current_dir(dir.path()).arg("batch").arg(study).args(["--out", "o"]).assert().code(2);
        let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(stderr.contains(needle), "stderr lacks `{needle}`:\n{stderr}");
        assert!(!stderr.contains("config (") && !stderr.contains("config file") && !stderr.contains("panicked"), "{stderr}");
        assert!(!dir.path().join("o").exists());
    };
    refused(Path::new("nosuchstudy.toml"), "cannot read study file nosuchstudy.toml");
    let bad = dir.path().join("s1.toml");
    std::fs::write(&bad, "[study]\nname = \"s1\"\n[[variant]]\n\"robot.mass\" = -1\n").unwrap();
    refused(&bad, &format!("study file {} is invalid: variant 0", bad.display()));
    std::fs::write(&bad, "[study]\nname = \"s1\"\nsweep = 3\n").unwrap();
    refused(&bad, "does not match the study schema");
}
