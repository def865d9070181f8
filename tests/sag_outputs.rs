//! Heavy cables seen from outside: `cablespace sag`, the cable-density
//! study, `run`, `check-path` and the refusals, each against an independent
//! run of the binary (volumes counted from the written bitmask, not from
//! the summary that wrote it).

use std::path::Path;
use std::process::Command;

fn cablespace(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cablespace")).args(args).env("NODEVICE_SELECT", "1").env_remove("CABLESPACE_MEMORY_LIMIT").output().unwrap()
}

fn ok(args: &[&str]) -> String {
    let o = cablespace(args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Nodes of the static (bit 0) and dynamic (bits 0–6) workspaces in a
/// `workspace.npy` (header parsed here, not by the library).
fn counts(npy: &Path) -> (u64, u64) {
    let bytes = std::fs::read(npy).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY");
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let data = &bytes[10 + header_len..];
    let stat = data.iter().filter(|m| *m & 1 == 1).count() as u64;
    let dynamic = data.iter().filter(|m| *m & 0x7f == 0x7f).count() as u64;
    (stat, dynamic)
}

fn volume_counts(dir: &Path, density: f64) -> (u64, u64) {
    let out = dir.join(format!("v{density}"));
    ok(&["volume", "--set", "grid.spacing=2", "--set", &format!("cables.linear_density={density}"), "--backend", "cpu", "-q", "-o", out.to_str().unwrap()]);
    counts(&out.join("workspace.npy"))
}

#[test]
fn sag_command_and_study_agree_with_volume_runs() {
    let dir = tempfile::tempdir().unwrap();
    let sag = dir.path().join("sag");
    ok(&["sag", "--set", "grid.spacing=2", "--densities", "0,0.05,0.1", "--footprint-spacing", "2", "--backend", "cpu", "-q", "-o", sag.to_str().unwrap()]);
    for f in ["sag_top_surface.png", "sag_footprint.png", "sag_volume.png", "sag.csv", "sag.json"] {
        assert!(sag.join(f).is_file(), "{f}");
    }
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(sag.join("sag.json")).unwrap()).unwrap();
    let rows = json["densities"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    let study = dir.path().join("study");
    ok(&["batch", "assets/studies/cable-density.toml", "--set", "grid.spacing=2", "--backend", "cpu", "-q", "-o", study.to_str().unwrap()]);
    let results: serde_json::Value = serde_json::from_slice(&std::fs::read(study.join("results.json")).unwrap()).unwrap();
    let study_dynamic = |rho: f64| {
        results.as_array().unwrap().iter().find(|v| v["inputs"]["cables.linear_density"].as_f64() == Some(rho)).map(|v| v["counts"]["dynamic"].as_u64().unwrap())
    };
    for row in rows {
        let rho = row["linear_density_kg_m"].as_f64().unwrap();
        let (stat, dynamic) = volume_counts(dir.path(), rho);
        // 2 m grid: 8 m³ a node.
        assert_eq!(row["static_m3"].as_f64().unwrap(), stat as f64 * 8.0, "static at {rho}");
        assert_eq!(row["dynamic_m3"].as_f64().unwrap(), dynamic as f64 * 8.0, "dynamic at {rho}");
        assert_eq!(study_dynamic(rho), Some(dynamic), "the study at {rho}");
    }
    // The straight row is the straight code path: density 0 and no [cables] agree.
    let (s0, d0) = counts(&{
        let p = dir.path().join("plain");
        ok(&["volume", "--set", "grid.spacing=2", "--backend", "cpu", "-q", "-o", p.to_str().unwrap()]);
        p.join("workspace.npy")
    });
    assert_eq!((s0, d0), volume_counts(dir.path(), 0.0));
    // At 0.05 kg/m the dynamic workspace loses nodes (its top and, the cables kept off the ground, its lower edges).
    assert!(json["dynamic_lost_nodes"].as_u64().unwrap() > 0, "{json}");
    assert!(json["footprint_lost_nodes"].as_u64().unwrap() > 0, "{json}");
    assert!(json["top_lowered_most_m"].as_f64().unwrap() < -0.1, "the pulley-end tension carries the cable: the top must drop");
}

#[test]
fn run_with_heavy_cables_records_the_model_and_refuses_what_does_not_extend() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let text = ok(&[
        "run",
        "--set",
        "grid.spacing=2",
        "--set",
        "cables.linear_density=0.05",
        "--heights",
        "5,15",
        "--footprint-spacing",
        "2",
        "--backend",
        "cpu",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(text.contains("cables 0.05 kg/m (sagging)"), "{text}");
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["cables"]["linear_density_kg_m"], 0.05);
    assert_eq!(summary["config"]["cables"]["linear_density"], 0.05);
    assert!(!text.contains("paper"), "a heavy-cable rig is not the paper's: {text}");
    assert!(!out.join("capability.png").exists() && out.join("winch.png").exists());
    let (stat, dynamic) = counts(&out.join("workspace.npy"));
    assert_eq!(summary["counts"]["static"].as_u64().unwrap(), stat);
    assert_eq!(summary["counts"]["dynamic"].as_u64().unwrap(), dynamic);

    for (args, needle) in [
        (vec!["volume", "--set", "cables.linear_density=0.05", "--capability"], "cannot be computed with sagging cables"),
        (vec!["volume", "--set", "cables.linear_density=0.05", "--set", "wind.speed=10", "--set", "wind.drag_area=0.5"], "[wind] with sagging cables"),
        (vec!["volume", "--set", "cables.linear_density=0.05", "--set", "motion.acceleration_box=[1,1,1]"], "acceleration_box / acceleration_list with sagging"),
        (vec!["volume", "--set", "cables.axial_stiffness=1e6"], "axial_stiffness"),
    ] {
        let o = cablespace(&[&args[..], &["-o", dir.path().join("refused").to_str().unwrap()]].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"));
        assert!(!dir.path().join("refused").join("summary.json").exists());
    }
}

#[test]
fn check_path_commands_catenary_lengths_and_pulley_tensions() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("path");
    let o = cablespace(&["check-path", "assets/paths/crane_up.csv", "--set", "cables.linear_density=0.05", "--out", out.to_str().unwrap()]);
    assert!(o.status.code() == Some(0) || o.status.code() == Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("path_check.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    col("L1_m");
    let (x, y, z, t1) = (col("x_m"), col("y_m"), col("z_m"), col("t1_n"));
    let mut checked = 0;
    for line in lines {
        // The reason column may hold commas inside quotes; the numbers come first or last.
        let f: Vec<&str> = line.split(',').collect();
        let lengths = &f[f.len() - 4..];
        if lengths[0].is_empty() {
            continue;
        }
        let p = [f[x], f[y], f[z]].map(|v| v.parse::<f64>().unwrap());
        let chord = ((25.0 - p[0]).powi(2) + (25.0 - p[1]).powi(2) + (15.0 - p[2]).powi(2)).sqrt();
        let length: f64 = lengths[0].parse().unwrap();
        assert!(length > chord && length < chord * 1.05, "L1 {length} vs chord {chord}");
        assert!(f[t1].parse::<f64>().unwrap() >= 10.0);
        checked += 1;
    }
    assert!(checked > 100, "{checked}");
    // The winch reels in what the catenary's length loses: the duty's reel
    // speed against the central difference of the check's L1 column.
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| {
        let f: Vec<&str> = l.split(',').collect();
        let t: f64 = f[1].parse().unwrap();
        let l1: f64 = f[f.len() - 4].parse().unwrap_or(f64::NAN);
        vec![t, l1]
    }).collect();
    let duty = std::fs::read_to_string(out.join("path_winch.csv")).unwrap();
    let reel: Vec<f64> = duty.lines().skip(1).map(|l| l.split(',').nth(4).unwrap().parse().unwrap()).collect();
    let mut compared = 0;
    for i in 1..rows.len() - 1 {
        let (a, b) = (&rows[i - 1], &rows[i + 1]);
        if a[1].is_nan() || b[1].is_nan() || rows[i][1].is_nan() || ((rows[i][0] - a[0]) - (b[0] - rows[i][0])).abs() > 1e-12 {
            continue;
        }
        let expected = -(b[1] - a[1]) / (b[0] - a[0]);
        assert!((reel[i] - expected).abs() <= 1e-9 + 1e-6 * expected.abs(), "sample {i}: reel {} vs -dL/dt {expected}", reel[i]);
        compared += 1;
    }
    assert!(compared > 100, "{compared}");
}
