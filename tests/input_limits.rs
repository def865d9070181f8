//! Inputs at the edges of what the model can answer: each is either answered
//! exactly (checked against an independent calculation) or refused with
//! exit 2 and the reason, never answered wrong.

use std::process::{Command, Output};

use serde_json::Value;

mod common;
use common::margin_by_faces;

const BIN: &str = env!("CARGO_BIN_EXE_cablespace");

fn cablespace(args: &[&str]) -> Output {
    Command::new(BIN).args(args).env_remove("WGPU_BACKEND").env_remove("CABLESPACE_SIMD").output().unwrap()
}

fn refused(args: &[&str], needles: &[&str]) -> String {
    let o = cablespace(args);
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "{args:?}: stderr lacks `{n}`: {stderr}");
    }
    stderr
}


#[test]
fn a_tension_max_beyond_ten_million_times_the_load_is_refused_with_the_largest_accepted() {
    // It used to report margin 0 N and a_max 0 at (0, 0, 5), "feasible".
    refused(&["tensions", "--at", "0,0,5", "--set", "robot.tension_max=1e20"], &["robot.tension_max = 1e20 N", "259.7 N", "tension_max = 2597000000 N"]);
    refused(&["volume", "--set", "robot.tension_max=2.6e9", "--out", "/nonexistent/never"], &["10⁷×"]);
    // At the largest accepted t_max the margins are exact: they equal the
    // direct face computation, and the static margin at (0, 0, 5) is the
    // t_min facets' 231.02 N, as with the real t_max of 980 N.
    let pulleys = [[25.0, 25.0, 15.0], [-25.0, 25.0, 15.0], [-25.0, -25.0, 15.0], [25.0, -25.0, 15.0]];
    let (m, g, a) = (26.5, 9.8, 2.0);
    let mut worst: f64 = 0.0;
    for t_max in ["980", "1e9", "2597000000"] {
        for at in [[0.0, 0.0, 5.0], [12.0, -7.0, 2.0], [-20.0, 18.0, 11.0], [3.0, 22.0, 0.5]] {
            let pose = format!("{},{},{}", at[0], at[1], at[2]);
            let o = cablespace(&["tensions", "--json", "--at", &pose, "--set", &format!("robot.tension_max={t_max}")]);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let report: Value = serde_json::from_slice(&o.stdout).unwrap();
            for case in report["cases"].as_array().unwrap() {
                let acc: Vec<f64> = case["acceleration_m_s2"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
                let f = [m * acc[0], m * acc[1], m * acc[2] + m * g];
                let expected = margin_by_faces(&pulleys, at, f, 10.0, t_max.parse().unwrap());
                let got = case["margin_n"].as_f64().unwrap();
                worst = worst.max((got - expected).abs());
                assert!((got - expected).abs() < 1e-6, "t_max {t_max}, {pose}, {}: {got} vs {expected}", case["case"]);
            }
            if at == [0.0, 0.0, 5.0] {
                let static_margin = report["cases"][0]["margin_n"].as_f64().unwrap();
                assert!((static_margin - 231.0174).abs() < 1e-3, "{static_margin}");
                let a_max = report["capability_m_s2"].as_f64().unwrap();
                assert!((a_max - 8.717638).abs() < 1e-5, "{a_max}");
                assert!(a_max > a);
            }
        }
    }
    println!("largest |margin − face margin| over 84 pose-cases: {worst:.3e} N");
}

#[test]
fn a_spacing_larger_than_the_grid_is_refused() {
    refused(&["volume", "--set", "grid.spacing=1e308", "--out", "/nonexistent/never"], &["grid.spacing = 1e308 m is larger than the grid itself"]);
    refused(&["volume", "--set", "grid.spacing=51", "--out", "/nonexistent/never"], &["larger than the grid itself (50 m across"]);
}

#[test]
fn pulleys_that_cannot_hold_any_pose_are_refused_and_a_tilted_rig_is_not() {
    let rig = |pulleys: &str| format!("[robot]\npulleys = {pulleys}\nmass = 26.5\ntension_min = 10\ntension_max = 980\n[motion]\nacceleration = 2\n");
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: String| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let vertical = write("vertical.toml", rig("[[-25, 0, 15], [25, 0, 15], [25, 0, 5], [-25, 0, 5]]"));
    refused(&["volume", "-c", &vertical, "--out", "/nonexistent/never"], &["the pulleys lie in one plane that contains the load's direction", "no pose can hold"]);
    let line = write("line.toml", rig("[[-25, 0, 15], [25, 0, 15], [10, 0, 15], [-10, 0, 15]]"));
    refused(&["tensions", "-c", &line, "--at", "0,1,5"], &["the pulleys lie on one line"]);
    // A plane tilted out of the vertical holds poses below it.
    let tilted = write("tilted.toml", rig("[[25, 25, 20], [-25, 25, 20], [-25, -25, 10], [25, -25, 10]]"));
    let out = dir.path().join("tilted");
    let o = cablespace(&["volume", "-q", "-c", &tilted, "--set", "grid.spacing=1", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["counts"]["static"].as_u64().unwrap() > 1000, "{}", summary["counts"]);
}

/// The refusal above, checked by the tension solver: on a rig whose pulleys
/// lie in a vertical plane, no pose of a dense sample (either side of the
/// plane, and in it) holds even the static load.
#[test]
fn no_pose_of_a_vertical_plane_rig_holds_the_static_load() {
    use cablespace::geometry::Robot;
    use glam::DVec3;
    let robot = Robot {
        pulleys: vec![DVec3::new(-25.0, 0.0, 15.0), DVec3::new(25.0, 0.0, 15.0), DVec3::new(25.0, 0.0, 5.0), DVec3::new(-25.0, 0.0, 5.0)],
        mass: 26.5,
        gravity: 9.8,
        tension_min: 0.0,
        tension_max: 1e5,
        external_force: DVec3::ZERO,
        safety_factor: 1.0,
        winch_rating: 1e5,
        cable_limits: None,
        cable: cablespace::cables::CableModel::STRAIGHT,
    };
    let (mut solved, mut in_plane) = (0, 0);
    for i in -10..=10 {
        for j in -10..=10 {
            for k in 0..=15 {
                let x = DVec3::new(i as f64 * 2.5, j as f64 * 0.5, k as f64);
                match cablespace::physics::solve(&robot, x, DVec3::ZERO) {
                    Ok(sol) => {
                        assert!(!sol.is_feasible(), "{x} holds the platform");
                        solved += 1;
                    }
                    // In the plane every cable lies in it: rank J < 3 (or at a pulley).
                    Err(e) => {
                        assert_eq!(x.y, 0.0, "{x} off the plane is degenerate: {e:?}");
                        in_plane += 1;
                    }
                }
            }
        }
    }
    // Every pose off the plane was solved, and found infeasible.
    assert_eq!((solved, in_plane), (21 * 20 * 16, 21 * 16));
}

#[test]
fn pulleys_below_the_ground_are_named_not_the_grid() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("pit.toml");
    std::fs::write(
        &p,
        "[robot]\npulleys = [[25, 25, -2], [-25, 25, -2], [-25, -25, -2], [25, -25, -2]]\nmass = 26.5\ntension_min = 10\ntension_max = 980\n[motion]\nacceleration = 2\n",
    )
    .unwrap();
    let e = refused(&["volume", "-c", p.to_str().unwrap(), "--out", "/nonexistent/never"], &["every pulley is below the ground z = 0", "set grid.z"]);
    assert!(!e.contains("is empty"), "{e}");
    let out = dir.path().join("pit");
    let o = cablespace(&["volume", "-q", "-c", p.to_str().unwrap(), "--set", "grid.z=[-15, -3]", "--set", "grid.spacing=2", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // ... on the grid it was given, where poses below the pulleys hold.
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["grid"]["origin_m"], serde_json::json!([-25.0, -25.0, -15.0]));
    assert_eq!(summary["grid"]["nz"].as_u64(), Some(7));
    assert!(summary["counts"]["dynamic"].as_u64().unwrap() > 1000, "{}", summary["counts"]);
}

#[test]
fn a_footprint_sweep_of_a_million_heights_is_refused_at_once() {
    let t0 = std::time::Instant::now();
    refused(&["footprint-sweep", "-q", "--heights", "1:1e6:1", "--out", "/nonexistent/never"], &["1000000 mast heights", "more than the 2000"]);
    refused(&["sections", "-q", "--heights", "1:3000:1", "--out", "/nonexistent/never"], &["3000 mast heights"]);
    assert!(t0.elapsed().as_secs() < 10);
}

#[test]
fn settings_that_are_ignored_say_so() {
    let o = Command::new(BIN).args(["tensions", "--at", "0,0,5"]).env("WGPU_BACKEND", "vulcan").env("CABLESPACE_SIMD", "avx9").output().unwrap();
    assert!(o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("warning: WGPU_BACKEND=vulcan: `vulcan` is no wgpu backend"), "{stderr}");
    assert!(stderr.contains("warning: CABLESPACE_SIMD=avx9 is ignored"), "{stderr}");
    let o = Command::new(BIN).args(["tensions", "--at", "0,0,5"]).env("WGPU_BACKEND", "Vulkan, gl").env("CABLESPACE_SIMD", "baseline").output().unwrap();
    assert!(!String::from_utf8_lossy(&o.stderr).contains("warning"), "known values: no warning");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = cablespace(&["volume", "--backend", "cpu", "--adapter", "foo", "--set", "grid.spacing=2", "--out", out.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning: --adapter foo is ignored with --backend cpu"));
}

#[test]
fn rigs_beyond_ten_kilometres_are_refused() {
    refused(&["tensions", "--set", "robot.mast_height=1e9", "--at", "5,5,0"], &["pulley 1 at (25, 25, 1000000000) m", "10 km"]);
    refused(&["footprint-sweep", "-q", "--heights", "15,1e5", "--out", "/nonexistent/never"], &["footprint sweep at H = 100000 m", "10 km"]);
    refused(&["volume", "--set", "grid.x=[-2e4, 0]", "--out", "/nonexistent/never"], &["grid.x = [-20000, 0] reaches beyond 10000 m"]);
    // Ten kilometres itself is answered, and the margin is still the
    // direct face computation's.
    let o = cablespace(&["tensions", "--json", "--set", "robot.mast_height=1e4", "--at", "5,5,0"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: Value = serde_json::from_slice(&o.stdout).unwrap();
    let pulleys = [[25.0, 25.0, 1e4], [-25.0, 25.0, 1e4], [-25.0, -25.0, 1e4], [25.0, -25.0, 1e4]];
    let got = report["cases"][0]["margin_n"].as_f64().unwrap();
    let expected = margin_by_faces(&pulleys, [5.0, 5.0, 0.0], [0.0, 0.0, 26.5 * 9.8], 10.0, 980.0);
    assert!((got - expected).abs() < 1e-6, "{got} vs {expected}");
}

/// Sections of a rectangular rig given by explicit pulleys: the footprint
/// sweep is written (pulleys scaled with the highest at H), and the
/// symmetry question of a square rig is "not applicable", not a number.
#[test]
fn sections_of_an_explicit_rectangular_rig_have_footprints_and_no_symmetry_number() {
    let dir = tempfile::tempdir().unwrap();
    let rig = dir.path().join("stadium.toml");
    std::fs::write(
        &rig,
        "[robot]\npulleys = [[60, 40, 30], [-60, 40, 32], [-60, -40, 28], [60, -40, 31]]\nmass = 40\ntension_min = 50\ntension_max = 4000\n[motion]\nacceleration = 3\n[grid]\nspacing = 2\n",
    )
    .unwrap();
    let out = dir.path().join("o");
    let o = cablespace(&["sections", "-c", rig.to_str().unwrap(), "--heights", "20,32", "--footprint-spacing", "1", "--out", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!stdout.contains("asymmetry") && !stdout.contains("n/a"), "{stdout}");
    assert!(!stdout.contains("paper"), "{stdout}");
    let findings: Value = serde_json::from_str(&std::fs::read_to_string(out.join("sections.json")).unwrap()).unwrap();
    assert!(findings["top_surface"]["max_asymmetry_m"].is_null(), "{}", findings["top_surface"]);
    let sweep = std::fs::read_to_string(out.join("footprint_sweep.csv")).unwrap();
    assert_eq!(sweep.lines().count(), 3, "{sweep}");
    // At H = 32 m (the rig's own highest mast) the row is the rig's own
    // footprint, as `footprint-sweep` gives it.
    let own = dir.path().join("own");
    let o = cablespace(&["footprint-sweep", "-q", "-c", rig.to_str().unwrap(), "--heights", "32", "--spacing", "1", "--out", own.to_str().unwrap()]);
    assert!(o.status.success());
    let own_row = std::fs::read_to_string(own.join("footprint_sweep.csv")).unwrap().lines().nth(1).unwrap().to_string();
    assert_eq!(sweep.lines().nth(2).unwrap(), own_row);
}

/// A footprint sweep defaults to the paper's sweep scaled to the rig's own
/// masts: 29 heights from H/15 to H (Table 1: 1, 1.5, …, 15 m).
#[test]
fn footprint_sweeps_default_to_heights_around_the_rigs_own_masts() {
    let dir = tempfile::tempdir().unwrap();
    let rig = dir.path().join("stadium.toml");
    std::fs::write(&rig, "[robot]\npulleys = [[60, 40, 30], [-60, 40, 32], [-60, -40, 28], [60, -40, 31]]\nmass = 40\ntension_min = 50\ntension_max = 4000\n[motion]\nacceleration = 3\n").unwrap();
    let heights = |args: &[&str]| -> Vec<f64> {
        let out = dir.path().join(format!("o{}", args.len()));
        let mut all = vec!["footprint-sweep", "-q", "--spacing", "2", "--out", out.to_str().unwrap()];
        all.extend_from_slice(args);
        let o = cablespace(&all);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let csv = std::fs::read_to_string(out.join("footprint_sweep.csv")).unwrap();
        csv.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect()
    };
    let own = heights(&["-c", rig.to_str().unwrap()]);
    assert_eq!(own.len(), 29);
    assert_eq!((own[0], own[28]), (2.13, 32.0), "{own:?}");
    let table1 = heights(&[]);
    let paper: Vec<f64> = (0..29).map(|k| 1.0 + 0.5 * k as f64).collect();
    assert_eq!(table1, paper);
}

/// A coverage section counts all it allocates against the memory budget
/// (bitmask, flags, figure field), not the bitmask alone: at 1 cm, Table 1's
/// plane is 25 million nodes, 25 MB of bitmask but over 150 MB in all.
#[test]
fn a_coverage_section_beyond_the_memory_budget_is_refused_before_work() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("never");
    let o = Command::new(BIN)
        .args(["coverage", "--spacing", "0.01", "--heights", "0", "--out", out.to_str().unwrap()])
        .env("CABLESPACE_MEMORY_LIMIT", "100M")
        .env("NODEVICE_SELECT", "1")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("the grid is too large") && err.contains("25010001 nodes"), "{err}");
    assert!(!out.exists(), "refused before the output directory is made");
}
