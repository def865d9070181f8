//! Beyond the paper's six axis cases, seen from outside: the isotropic
//! workspace inside the six-axis one on Table 1, acceleration sets, winch
//! sizing against the tension solver, `check-path` against an independent
//! calculation, and `min-mast-height` against `footprint-sweep`.

mod common;

use std::path::Path;

use assert_cmd::Command;
use cablespace::backend::{EvalOptions, cpu};
use cablespace::load::{DYNAMIC_MASK, ISOTROPIC_BIT, STATIC_BIT};
use cablespace::physics::PoseEvaluator;
use common::*;
use glam::{DMat3, DVec3};
use indicatif::ProgressBar;
use serde_json::Value;

fn cablespace() -> Command {
    let mut c = Command::cargo_bin("cablespace").unwrap();
    c.env_remove("CABLESPACE_MEMORY_LIMIT");
    c
}

fn evaluate(s: &cablespace::config::Scenario, options: EvalOptions) -> (Vec<u8>, cablespace::volume::NodeMaps) {
    let mut volume = cpu::evaluate(s, &ProgressBar::hidden()).unwrap();
    let maps = cpu::maps(s, &options, &mut volume, &ProgressBar::hidden()).unwrap();
    (volume.data, maps)
}

/// Every isotropic node is in the six-axis workspace (the ball of radius a
/// contains the six axis points), and on Table 1 some six-axis nodes are not
/// isotropic: the measured finding of README "Beyond the paper".
#[test]
fn the_six_axis_workspace_contains_the_isotropic_one_and_table1_shows_where_they_differ() {
    for spacing in ["0.5", "0.25"] {
        let s = table1(&[&format!("grid.spacing={spacing}")]);
        let (mask, maps) = evaluate(&s, EvalOptions { isotropic: true, capability: true, ..Default::default() });
        let iso = mask.iter().filter(|m| **m & ISOTROPIC_BIT != 0).count();
        let six = mask.iter().filter(|m| **m & DYNAMIC_MASK == DYNAMIC_MASK).count();
        let outside = mask.iter().filter(|m| **m & ISOTROPIC_BIT != 0 && **m & DYNAMIC_MASK != DYNAMIC_MASK).count();
        assert_eq!(outside, 0, "isotropic nodes outside the six-axis workspace at {spacing} m");
        assert!(iso < six, "at {spacing} m the isotropic workspace should be strictly smaller ({iso} vs {six})");
        // (Bit 7 against an a_max computed without cablespace:
        // one_capability_map_gives_the_isotropic_workspace_for_any_threshold.)
        let cap = maps.capability.unwrap();
        // a_max < g everywhere: downward accelerations of g or more need pushing cables.
        assert!(cap.iter().all(|c| *c < s.robot.gravity as f32), "a_max reaches g");
        let cell = s.grid.cell_volume();
        println!(
            "Table 1 at {spacing} m: six-axis {six} nodes ({:.1} m³), isotropic {iso} ({:.1} m³): {} nodes ({:.1} m³, {:.2} %) differ",
            six as f64 * cell,
            iso as f64 * cell,
            six - iso,
            (six - iso) as f64 * cell,
            100.0 * (six - iso) as f64 / six as f64
        );
    }
}

/// Box [−a, a]³ ⊃ ball ⊃ box [−a/√3, a/√3]³, so the set workspaces nest around
/// the isotropic one; a set of the six axis points is the dynamic workspace.
#[test]
fn acceleration_set_workspaces_nest_around_the_isotropic_one() {
    let a = 2.0;
    let run = |set: &[&str]| {
        let mut o: Vec<String> = vec!["grid.spacing=0.5".into()];
        o.extend(set.iter().map(|s| s.to_string()));
        let refs: Vec<&str> = o.iter().map(|s| s.as_str()).collect();
        let s = table1(&refs);
        let (mask, maps) = evaluate(&s, EvalOptions { isotropic: true, ..Default::default() });
        (mask, maps.set.unwrap())
    };
    let (mask, outer) = run(&[&format!("motion.acceleration_box=[{a}, {a}, {a}]")]);
    let inner_a = a / 3f64.sqrt() * (1.0 - 1e-9);
    let (_, inner) = run(&[&format!("motion.acceleration_box=[{inner_a}, {inner_a}, {inner_a}]")]);
    let axis = format!("motion.acceleration_list=[[{a},0,0],[-{a},0,0],[0,{a},0],[0,-{a},0],[0,0,{a}],[0,0,-{a}]]");
    let (_, axes) = run(&[&axis]);
    let (mut n_outer, mut n_iso, mut n_inner) = (0, 0, 0);
    for n in 0..mask.len() {
        let iso = mask[n] & ISOTROPIC_BIT != 0;
        assert!(outer[n] == 0 || iso, "box [−a, a]³ node {n} not isotropic");
        assert!(!iso || inner[n] == 1, "isotropic node {n} outside box [−a/√3, a/√3]³");
        assert_eq!(axes[n] == 1, mask[n] & DYNAMIC_MASK == DYNAMIC_MASK, "the six axis points as a set differ from the dynamic workspace at {n}");
        n_outer += outer[n] as usize;
        n_iso += iso as usize;
        n_inner += inner[n] as usize;
    }
    assert!(n_outer < n_iso && n_iso < n_inner, "{n_outer} {n_iso} {n_inner}");
    println!("Table 1 at 0.5 m, a = {a}: box ±a {n_outer} ⊂ isotropic {n_iso} ⊂ box ±a/√3 {n_inner} nodes");
}

/// Minimum-2-norm tensions of J t = f with t ∈ [t_min, t_max]⁴, written
/// without cablespace: the null vector n of J by cofactors, a particular
/// solution t_p with one cable at zero (the best-conditioned 3×3 solve), the
/// admissible λ of t_p + λn from the limits, and the λ of that interval
/// nearest the unconstrained minimum −(t_p·n)/|n|². Returns the tensions and
/// the width of the admissible interval in newtons (negative: infeasible,
/// by that much).
fn min_norm_by_hand(pulleys: &[DVec3; 4], t_min: f64, t_max: f64, x: DVec3, f: DVec3) -> ([f64; 4], f64) {
    let u: Vec<DVec3> = pulleys.iter().map(|b| (*b - x).normalize()).collect();
    let without = |k: usize| -> DMat3 {
        let c: Vec<DVec3> = (0..4).filter(|i| *i != k).map(|i| u[i]).collect();
        DMat3::from_cols(c[0], c[1], c[2])
    };
    let n: [f64; 4] = std::array::from_fn(|k| if k % 2 == 0 { 1.0 } else { -1.0 } * without(k).determinant());
    let slack_col = (0..4).max_by(|a, b| n[*a].abs().total_cmp(&n[*b].abs())).unwrap();
    let solved = without(slack_col).inverse() * f;
    let mut t_p = [0.0; 4];
    for (i, k) in (0..4).filter(|i| *i != slack_col).enumerate() {
        t_p[k] = solved[i];
    }
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..4 {
        let (a, b) = ((t_min - t_p[k]) / n[k], (t_max - t_p[k]) / n[k]);
        lo = lo.max(a.min(b));
        hi = hi.min(a.max(b));
    }
    let norm2: f64 = n.iter().map(|v| v * v).sum();
    let free = -(0..4).map(|k| t_p[k] * n[k]).sum::<f64>() / norm2;
    let lambda = free.max(lo).min(hi);
    (std::array::from_fn(|k| t_p[k] + lambda * n[k]), (hi - lo) * norm2.sqrt())
}

/// The winch volume is, at every node where all seven load cases are
/// feasible, the largest minimum-norm tension over them, here computed
/// without cablespace; NaN where one is infeasible.
#[test]
fn winch_sizing_is_the_largest_minimum_norm_tension_over_the_load_cases() {
    let s = table1(&["grid.spacing=1"]);
    let winch = cpu::winch(&s, cablespace::backend::WinchCases::All, &ProgressBar::hidden()).unwrap();
    let eval = PoseEvaluator::new(&s.robot, &s.motion);
    let g = s.grid;
    let r = &s.robot;
    let weight = DVec3::new(0.0, 0.0, r.mass * r.gravity);
    let (mut sized, mut infeasible, mut near_a_limit) = (0, 0, 0);
    for n in (0..g.len()).step_by(7) {
        let (i, row) = (n % g.nx, n / g.nx);
        let x = g.node(i, row % g.ny, row / g.ny);
        if r.pulleys.iter().all(|b| b.z == x.z) {
            // Pulley height: all cables horizontal, rank J < 3.
            assert!(winch[n].is_nan(), "node {n} at pulley height: winch {}", winch[n]);
            continue;
        }
        let cases: Vec<([f64; 4], f64)> =
            cablespace::load::LoadCase::ALL.iter().map(|c| min_norm_by_hand(&r.four_pulleys().unwrap(), r.tension_min, r.tension_max, x, c.acceleration(s.motion.acceleration) * r.mass + weight)).collect();
        let narrowest = cases.iter().map(|(_, width)| *width).fold(f64::INFINITY, f64::min);
        if narrowest.abs() < 1e-6 * r.tension_max {
            near_a_limit += 1; // the two computations may round either way
            continue;
        }
        if narrowest < 0.0 {
            assert!(winch[n].is_nan(), "node {n} at {x}: a case is infeasible by hand but winch {}", winch[n]);
            infeasible += 1;
            continue;
        }
        let worst = cases.iter().flat_map(|(t, _)| *t).fold(f64::NEG_INFINITY, f64::max);
        assert!((winch[n] as f64 - worst).abs() <= 1e-5 * worst, "node {n} at {x}: winch {} vs by hand {worst}", winch[n]);
        assert!(worst <= r.tension_max * (1.0 + 1e-12));
        assert_eq!(eval.mask(x) & (DYNAMIC_MASK | STATIC_BIT), DYNAMIC_MASK | STATIC_BIT);
        sized += 1;
    }
    assert!(sized > 1000 && infeasible > 1000, "{sized} sized, {infeasible} infeasible nodes");
    assert!(near_a_limit * 100 < sized, "{near_a_limit} nodes at a limit");
    println!("winch sizing at 1 m: {sized} nodes sized, {infeasible} infeasible, {near_a_limit} at a limit, as by hand");
}

/// Independent of cablespace: feasibility of J t = f with t ∈ [t_min, t_max]⁴
/// by vertex enumeration. The admissible tensions form a segment of the line
/// t_d + λn; when it is non-empty its ends have a cable at a limit, so some
/// choice of one cable at one limit solves the other three (a 3×3 system)
/// within the limits.
fn feasible_by_vertices(pulleys: &[DVec3; 4], t_min: f64, t_max: f64, x: DVec3, f: DVec3) -> bool {
    let u: Vec<DVec3> = pulleys.iter().map(|b| (*b - x).normalize()).collect();
    for k in 0..4 {
        for bound in [t_min, t_max] {
            let others: Vec<usize> = (0..4).filter(|i| *i != k).collect();
            let m = DMat3::from_cols(u[others[0]], u[others[1]], u[others[2]]);
            if m.determinant().abs() < 1e-12 {
                continue;
            }
            let t = m.inverse() * (f - u[k] * bound);
            let slack = 1e-9 * t_max;
            if t.to_array().iter().all(|v| *v >= t_min - slack && *v <= t_max + slack) {
                return true;
            }
        }
    }
    false
}

/// The shipped camera move, read and differenced without cablespace.
fn read_move(path: &Path) -> Vec<(f64, DVec3)> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], DVec3::new(v[1], v[2], v[3]))
        })
        .collect()
}

#[test]
fn check_path_finds_the_first_infeasible_sample_an_independent_calculation_finds() {
    let s = table1(&[]);
    for (file, expect_infeasible) in [("assets/paths/crane_up.csv", true), ("assets/paths/orbit.csv", false)] {
        let samples = read_move(Path::new(file));
        let dt = samples[1].0 - samples[0].0;
        // Uniform steps: a_i = (x_{i+1} − 2x_i + x_{i−1}) / dt², ends as their neighbours.
        let n = samples.len();
        let mut acc: Vec<DVec3> = (0..n).map(|i| if i == 0 || i == n - 1 { DVec3::ZERO } else { (samples[i + 1].1 - samples[i].1 * 2.0 + samples[i - 1].1) / (dt * dt) }).collect();
        acc[0] = acc[1];
        acc[n - 1] = acc[n - 2];
        let weight = DVec3::new(0.0, 0.0, s.robot.mass * s.robot.gravity);
        let by_vertices: Vec<bool> =
            (0..n).map(|i| feasible_by_vertices(&s.robot.four_pulleys().unwrap(), s.robot.tension_min, s.robot.tension_max, samples[i].1, acc[i] * s.robot.mass + weight)).collect();
        let first = by_vertices.iter().position(|ok| !ok);
        assert_eq!(first.is_some(), expect_infeasible, "{file}: independent first infeasible sample {first:?}");

        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("check");
        let assert = cablespace().args(["check-path", file, "--out"]).arg(&out).assert().code(if expect_infeasible { 1 } else { 0 });
        let stdout = String::from_utf8_lossy(&assert.get_output().stdout).to_string();
        let report: Value = serde_json::from_str(&std::fs::read_to_string(out.join("path_check.json")).unwrap()).unwrap();
        assert_eq!(report["first_infeasible"].as_u64().map(|v| v as usize), first, "{file}: {stdout}");
        assert_eq!(report["samples"].as_u64(), Some(n as u64));
        for name in ["path_check.csv", "path_check.png"] {
            assert!(out.join(name).is_file(), "{name} missing");
        }
        // Every sample is judged as vertex enumeration judges it (the ones
        // after the first infeasible too), and the count of feasible ones is theirs.
        let checks = report["checks"].as_array().unwrap();
        assert_eq!(checks.len(), n);
        for (i, c) in checks.iter().enumerate() {
            assert_eq!(c["index"].as_u64(), Some(i as u64));
            assert_eq!(c["feasible"].as_bool(), Some(by_vertices[i]), "{file}: sample {i} (margin {} N)", c["margin_n"]);
            assert_eq!(c["tensions_n"].is_array(), by_vertices[i], "{file}: sample {i}: tensions iff feasible");
        }
        let feasible = by_vertices.iter().filter(|ok| **ok).count();
        assert_eq!(report["feasible_samples"].as_u64(), Some(feasible as u64), "{file}");
        // Every feasible sample's tensions are within limits and balance the load.
        for c in checks {
            if let Some(t) = c["tensions_n"].as_array() {
                let i = c["index"].as_u64().unwrap() as usize;
                let t: Vec<f64> = t.iter().map(|v| v.as_f64().unwrap()).collect();
                let x = samples[i].1;
                let force: DVec3 = (0..4).map(|k| (s.robot.pulleys[k] - x).normalize() * t[k]).sum();
                let a = DVec3::from_array([0, 1, 2].map(|k| c["acceleration_m_s2"][k].as_f64().unwrap()));
                assert!((force - (a * s.robot.mass + weight)).length() < 1e-6, "sample {i}: J·t ≠ f");
                assert!(t.iter().all(|v| *v >= s.robot.tension_min - 1e-9 && *v <= s.robot.tension_max + 1e-9));
                assert!((a - acc[i]).length() < 1e-6 * (1.0 + acc[i].length()), "sample {i}: acceleration {a} vs {}", acc[i]);
            }
        }
        if let Some(i) = first {
            assert!(stdout.contains(&format!("INFEASIBLE from sample {i}")), "{stdout}");
            println!("{file}: first infeasible sample {i} (t = {} s), by cablespace and by vertex enumeration", samples[i].0);
        }
    }
}

#[test]
fn check_path_rejects_malformed_moves_with_the_line() {
    let dir = tempfile::tempdir().unwrap();
    for (text, needle) in [
        ("t,x,y\n0,0,0\n", "lacks column(s) z"),
        ("t,x,y,z\n0,0,0,5\n1,0,0,5\n", "at least 3"),
        ("t,x,y,z\n0,0,0,5\n1,0,0,5\n1,0,0,5\n", "line 4: t = 1 s does not increase"),
        ("t,x,y,z\n0,0,0,5\n1,nan,0,5\n2,0,0,5\n", "line 3: x = `nan` is not a finite number"),
        ("t,x,y,z,ax\n0,0,0,5,1\n", "all three of ax, ay, az"),
    ] {
        let path = dir.path().join("move.csv");
        std::fs::write(&path, text).unwrap();
        let out = dir.path().join("out");
        let assert = cablespace().arg("check-path").arg(&path).arg("--out").arg(&out).assert().code(2);
        let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(stderr.contains(needle), "`{needle}` not in: {stderr}");
        assert!(!out.exists(), "output left behind for {text:?}");
    }
}

#[test]
fn min_mast_height_is_where_footprint_sweep_crosses_the_side() {
    let side = 45.0;
    let assert = cablespace().args(["min-mast-height", "--footprint-side", "45", "--json"]).assert().success();
    let answer: Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
    let h = answer["mast_height_m"].as_f64().unwrap();
    let tol = answer["tolerance_m"].as_f64().unwrap();
    // footprint-sweep, a separate command, at the answer and just below it.
    let dir = tempfile::tempdir().unwrap();
    let heights = format!("{},{}", h - 2.0 * tol, h);
    cablespace().current_dir(dir.path()).args(["footprint-sweep", "-q", "--heights", &heights]).assert().success();
    let csv = std::fs::read_to_string(dir.path().join("out/footprint_sweep.csv")).unwrap();
    let sides: Vec<f64> = csv.lines().skip(1).map(|l| l.split(',').nth(2).unwrap().parse().unwrap()).collect();
    assert!(sides[0] < side && sides[1] >= side - 5e-5, "side {} m at H − 2·tol, {} m at H = {h}", sides[0], sides[1]);
    // No scanned height below the answer reaches the side.
    for e in answer["scan"].as_array().unwrap() {
        let (eh, es) = (e[0].as_f64().unwrap(), e[1].as_f64());
        if eh < h - tol {
            assert!(es.is_none_or(|v| v < side), "H = {eh} m already gives {es:?}");
        }
    }
    println!("min-mast-height --footprint-side 45: H = {h:.3} m; footprint-sweep: {:.4} m at H − 2 mm, {:.4} m at H", sides[0], sides[1]);
    // The whole range of heights that reach the side, with both ends crossing it.
    let ranges = answer["ranges_m"].as_array().unwrap();
    assert_eq!(ranges[0][0].as_f64(), Some(h));
    let top = ranges[0][1].as_f64().unwrap();
    let heights = format!("{},{}", top, top + 2.0 * tol);
    cablespace().current_dir(dir.path()).args(["footprint-sweep", "-q", "--heights", &heights, "--out", "top"]).assert().success();
    let csv = std::fs::read_to_string(dir.path().join("top/footprint_sweep.csv")).unwrap();
    let sides: Vec<f64> = csv.lines().skip(1).map(|l| l.split(',').nth(2).unwrap().parse().unwrap()).collect();
    assert!(sides[0] >= side - 5e-5 && sides[1] < side, "range top {top}: sides {sides:?}");
    println!("sides ≥ 45 m for H from {h:.3} to {top:.3} m");
    // A side wider than the rig is out of reach: exit 1 and the widest found.
    let assert = cablespace().args(["min-mast-height", "--footprint-side", "60", "--heights", "1:20", "--step", "1"]).assert().code(1);
    let stdout = String::from_utf8_lossy(&assert.get_output().stdout).to_string();
    assert!(stdout.contains("no mast height in [1, 20] m") && stdout.contains("the widest is"), "{stdout}");
    cablespace().args(["min-mast-height", "--footprint-side", "-3"]).assert().code(2);
}

#[test]
fn volume_reports_the_isotropic_and_set_workspaces_in_summary_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("res");
    cablespace()
        .args(["volume", "-q", "--backend", "cpu", "--isotropic", "--capability", "--winch", "--drum-radius", "0.15"])
        .args(["--set", "motion.acceleration_box=[1.0, 1.0, 0.5]", "--format", "npy,vti", "--out"])
        .arg(&out)
        .assert()
        .success();
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let counts = &summary["counts"];
    let (iso, dynamic, set) = (counts["isotropic"].as_u64().unwrap(), counts["dynamic"].as_u64().unwrap(), counts["set"].as_u64().unwrap());
    assert!(iso <= dynamic && set > iso, "{counts}");
    let cell = summary["grid"]["spacing_m"].as_f64().unwrap().powi(3);
    assert!((summary["volume_m3"]["isotropic"].as_f64().unwrap() - iso as f64 * cell).abs() < 1e-9);
    let w = &summary["winch"];
    assert!((w["max_torque_nm"].as_f64().unwrap() - 0.15 * w["max_tension_n"].as_f64().unwrap()).abs() < 1e-9, "{w}");
    for f in ["workspace", "capability", "limit", "set", "winch"] {
        for ext in ["npy", "vti"] {
            assert!(out.join(format!("{f}.{ext}")).is_file(), "{f}.{ext} missing");
        }
    }
    // A plain rerun drops the maps it no longer computes.
    cablespace().args(["volume", "-q", "--backend", "cpu", "--out"]).arg(&out).assert().success();
    let mut names: Vec<String> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(names, ["summary.json", "workspace.npy"]);
    // Flags that need each other, or a volume, are refused.
    cablespace().args(["volume", "--drum-radius", "0.1"]).assert().code(2);
    cablespace().args(["sections", "--isotropic"]).assert().code(2);
}

/// a_max at `x` without cablespace: the smallest distance, along the 12
/// facet normals ±(u_a × u_b) of the available-force zonotope, that the
/// required force can move from the static one and stay feasible by vertex
/// enumeration (bisection), over m. Along the nearest facet's normal the ray
/// leaves exactly at the inscribed ball's radius, along any other no
/// earlier, so the least exit is the radius. None where the static load
/// itself is infeasible.
fn a_max_by_hand(robot: &cablespace::geometry::Robot, x: DVec3) -> Option<f64> {
    let f0 = DVec3::new(0.0, 0.0, robot.mass * robot.gravity) - robot.external_force;
    let feasible = |a: f64, d: DVec3| feasible_by_vertices(&robot.four_pulleys().unwrap(), robot.tension_min, robot.tension_max, x, f0 + d * (robot.mass * a));
    if !feasible(0.0, DVec3::ZERO) {
        return None;
    }
    let u: Vec<DVec3> = robot.pulleys.iter().map(|b| (*b - x).normalize()).collect();
    let mut best = f64::INFINITY;
    for a in 0..4 {
        for b in a + 1..4 {
            let q = u[a].cross(u[b]).normalize();
            for d in [q, -q] {
                if best.is_finite() && feasible(best, d) {
                    continue; // this ray leaves no earlier
                }
                let (mut lo, mut hi) = (0.0, 1.0);
                while feasible(hi, d) && hi < 1e3 {
                    hi *= 2.0;
                }
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if feasible(mid, d) { lo = mid } else { hi = mid }
                }
                best = best.min(0.5 * (lo + hi));
            }
        }
    }
    Some(best)
}

/// One capability map answers every threshold: the map is a_max computed
/// without cablespace (at a sample of nodes), bit 7 computed at a = 1, 2,
/// 3, 5 m/s² is a_max ≥ a there, and the isotropic workspace counted from
/// the a = 2 map equals bit 7 at each a (to the f32 rounding of the map).
#[test]
fn one_capability_map_gives_the_isotropic_workspace_for_any_threshold() {
    let s = table1(&["grid.spacing=0.5"]);
    let (_, maps) = evaluate(&s, EvalOptions { capability: true, ..Default::default() });
    let cap = maps.capability.unwrap();
    let g = s.grid;
    // Every 1,201st node: about 210 across the grid, inside and outside
    // the static workspace.
    let sample: Vec<(usize, Option<f64>)> = (0..g.len()).step_by(1201).map(|n| (n, a_max_by_hand(&s.robot, g.position(n)))).collect();
    let (mut inside, mut outside) = (0, 0);
    for &(n, by_hand) in &sample {
        let c = cap[n] as f64;
        match by_hand {
            Some(by_hand) => {
                assert!((c - by_hand).abs() <= 1e-5 * by_hand.max(1.0), "node {n} at {}: map {c} vs by hand {by_hand}", g.position(n));
                inside += 1;
            }
            None => {
                // The static load itself is infeasible: the map says so.
                assert!(c <= 1e-5, "node {n} at {}: map {c} but the static load is infeasible by hand", g.position(n));
                outside += 1;
            }
        }
    }
    assert!(inside > 100 && outside > 10, "{inside} sampled nodes inside, {outside} outside");
    for a in [1.0, 2.0, 3.0, 5.0] {
        let at_a = table1(&["grid.spacing=0.5", &format!("motion.acceleration={a}")]);
        let (mask, _) = evaluate(&at_a, EvalOptions { isotropic: true, ..Default::default() });
        for &(n, by_hand) in &sample {
            let by_hand = by_hand.unwrap_or(f64::NEG_INFINITY);
            if (by_hand - a).abs() > 1e-5 * a {
                assert_eq!(mask[n] & ISOTROPIC_BIT != 0, by_hand >= a, "a = {a}, node {n} at {}: a_max by hand {by_hand}", g.position(n));
            }
        }
        let direct = mask.iter().filter(|m| **m & ISOTROPIC_BIT != 0).count();
        let from_map = cap.iter().filter(|c| **c >= a as f32).count();
        let near = cap.iter().filter(|c| (**c - a as f32).abs() < 1e-5).count();
        assert!(direct.abs_diff(from_map) <= near, "a = {a}: {direct} by bit 7, {from_map} from the map ({near} nodes within rounding)");
        assert!(direct > 0 && direct < mask.len(), "a = {a}: {direct} isotropic nodes");
        println!("a = {a} m/s²: isotropic {direct} nodes by bit 7, {from_map} from the a = 2 capability map");
    }
}

/// A study with the isotropic, capability and winch outputs gives, per
/// variant, the figures `volume` gives for the same config.
#[test]
fn batch_studies_report_the_isotropic_capability_and_winch_figures_volume_reports() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("iso.toml");
    std::fs::write(
        &study,
        "[study]\nname = \"iso\"\noutputs = [\"isotropic\", \"capability\", \"winch\"]\n[base]\nconfig = \"table1\"\nset = { \"grid.spacing\" = 1.0 }\n[sweep]\n\"motion.acceleration\" = [2.0, 6.0]\n",
    )
    .unwrap();
    let out = dir.path().join("res");
    cablespace().args(["batch", "-q", "--backend", "cpu"]).arg(&study).arg("--out").arg(&out).assert().success();
    let rows: Vec<Value> = serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for col in ["isotropic_nodes", "isotropic_m3", "a_max_median_m_s2", "winch_max_n", "winch_p95_n"] {
        assert!(header.contains(&col), "results.csv lacks {col}: {header:?}");
    }
    for (row, a) in rows.iter().zip(["2", "6"]) {
        let vol = dir.path().join(format!("vol{a}"));
        cablespace()
            .args(["volume", "-q", "--backend", "cpu", "--isotropic", "--capability", "--winch", "--set", "grid.spacing=1"])
            .args(["--set", &format!("motion.acceleration={a}"), "--out"])
            .arg(&vol)
            .assert()
            .success();
        let summary: Value = serde_json::from_str(&std::fs::read_to_string(vol.join("summary.json")).unwrap()).unwrap();
        // The figures are there (not both absent) and are the variant's own.
        assert!(row["counts"]["isotropic"].as_u64().is_some_and(|n| n > 0), "a = {a}: {}", row["counts"]);
        assert!(row["capability"]["median_a_m_s2"].as_f64().is_some_and(|v| v > 0.0), "a = {a}: {}", row["capability"]);
        assert!(row["winch"]["max_tension_n"].as_f64().is_some_and(|v| v > 0.0), "a = {a}: {}", row["winch"]);
        assert_eq!(row["inputs"]["motion.acceleration"].as_f64(), Some(a.parse().unwrap()), "{}", row["inputs"]);
        assert_eq!(row["counts"], summary["counts"], "a = {a}");
        assert_eq!(row["capability"], summary["capability"], "a = {a}");
        assert_eq!(row["winch"], summary["winch"], "a = {a}");
    }
    // The sweep took effect: at 6 m/s² fewer nodes are isotropic and fewer
    // can be sized; a_max is the pose's own, the same at either a.
    let count = |r: &Value, k: &str| r["counts"][k].as_u64().unwrap();
    assert!(count(&rows[1], "isotropic") < count(&rows[0], "isotropic"), "{} vs {}", rows[0]["counts"], rows[1]["counts"]);
    assert!(rows[1]["winch"]["nodes"].as_u64() < rows[0]["winch"]["nodes"].as_u64(), "{} vs {}", rows[0]["winch"], rows[1]["winch"]);
    assert_eq!(rows[0]["capability"], rows[1]["capability"]);
}

/// A concrete pose the paper's test accepts and a diagonal acceleration
/// breaks (README "Beyond the paper"): (22.5, 0, 6) m on Table 1 passes all
/// six axis cases at 2 m/s², yet 2 m/s² along the weakest direction that
/// `tensions` reports is infeasible by vertex enumeration.
#[test]
fn a_six_axis_pose_fails_a_diagonal_acceleration_of_the_same_magnitude() {
    let assert = cablespace().args(["tensions", "--at", "22.5,0,6", "--json"]).assert().success();
    let report: Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
    let cases = report["cases"].as_array().unwrap();
    assert!(cases.iter().all(|c| c["feasible"].as_bool() == Some(true)), "all seven cases feasible");
    assert_eq!(report["isotropic"], Value::Bool(false));
    let d = DVec3::from_array([0, 1, 2].map(|k| report["weakest_direction"][k].as_f64().unwrap()));
    let s = table1(&[]);
    let x = DVec3::new(22.5, 0.0, 6.0);
    let weight = DVec3::new(0.0, 0.0, s.robot.mass * s.robot.gravity);
    let feasible = |a: DVec3| feasible_by_vertices(&s.robot.four_pulleys().unwrap(), s.robot.tension_min, s.robot.tension_max, x, a * s.robot.mass + weight);
    assert!(!feasible(d * 2.0), "2 m/s² along {d} should be infeasible");
    let a_max = report["capability_m_s2"].as_f64().unwrap();
    assert!(feasible(d * a_max * (1.0 - 1e-6)) && !feasible(d * a_max * (1.0 + 1e-6)), "a_max {a_max} is where the ray leaves");
    for axis in [DVec3::X, DVec3::NEG_X, DVec3::Y, DVec3::NEG_Y, DVec3::Z, DVec3::NEG_Z] {
        assert!(feasible(axis * 2.0));
    }
}

/// Winch sizing over the acceleration set only: a camera move's
/// accelerations, without the six axis cases.
#[test]
fn winch_sizing_can_cover_a_camera_moves_accelerations_alone() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str], out: &str| {
        cablespace()
            .args(["volume", "-q", "--backend", "cpu", "--winch", "--set", "grid.spacing=1", "--out"])
            .arg(dir.path().join(out))
            .args(extra)
            .assert()
            .success();
        let s: Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join(out).join("summary.json")).unwrap()).unwrap();
        s
    };
    let axis = run(&[], "axis");
    let set = run(&["--path-accelerations", "assets/paths/orbit.csv", "--winch-cases", "set"], "set");
    let all = run(&["--path-accelerations", "assets/paths/orbit.csv"], "all");
    let nodes = |s: &Value| s["winch"]["nodes"].as_u64().unwrap();
    // The orbit needs |Ẍ| ≤ 1 m/s² in the horizontal plane: gentler than the
    // six axis cases at 2 m/s², so it covers more nodes; both together fewer.
    assert!(nodes(&set) > nodes(&axis) && nodes(&all) <= nodes(&axis).min(nodes(&set)), "{} {} {}", nodes(&axis), nodes(&set), nodes(&all));
    assert!(set["winch"]["load_cases"].as_str().unwrap().starts_with("static and the acceleration set"));
    let no_set = cablespace().args(["volume", "--winch", "--winch-cases", "set", "--out"]).arg(dir.path().join("x")).assert().code(2);
    assert!(String::from_utf8_lossy(&no_set.get_output().stderr).contains("needs an acceleration set"));
    assert!(!dir.path().join("x").exists(), "output directory left behind");
}

/// The set workspace tests only the set's hull points; testing every point
/// of a long camera move gives the same nodes. The list mixes a straight
/// move (collinear), an orbit (planar), a 3-D helix and random points
/// inside, about 2,700 vectors.
#[test]
fn testing_only_the_hull_points_of_a_long_list_gives_the_same_set_workspace() {
    use cablespace::physics::pose::{all_set_offsets, set_offsets};
    use rand::{RngExt, SeedableRng};
    let mut s = table1(&["grid.spacing=1"]);
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let mut listed: Vec<DVec3> = Vec::new();
    listed.extend(read_move(Path::new("assets/paths/crane_up.csv")).windows(3).map(|w| {
        let (h0, h1) = (w[1].0 - w[0].0, w[2].0 - w[1].0);
        // Scaled from its 10 m/s² peak to 2 m/s², so some nodes sustain it.
        ((w[2].1 - w[1].1) / h1 - (w[1].1 - w[0].1) / h0) * (2.0 / (h0 + h1)) * 0.2
    }));
    listed.extend((0..400).map(|i| {
        let t = i as f64 * std::f64::consts::TAU / 400.0;
        DVec3::new(1.9 * t.cos(), 1.9 * t.sin(), 0.0)
    }));
    listed.extend((0..600).map(|i| {
        let t = i as f64 * std::f64::consts::TAU / 150.0;
        DVec3::new(1.5 * t.cos(), 1.5 * t.sin(), -1.0 + 2.0 * i as f64 / 600.0)
    }));
    listed.extend((0..1500).map(|_| DVec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-0.9..0.9))));
    s.motion.set.listed = listed;
    let (all, hull) = (all_set_offsets(&s.robot, &s.motion), set_offsets(&s.robot, &s.motion));
    assert!(hull.len() * 3 < all.len(), "{} hull points of {}", hull.len(), all.len());
    let (_, maps) = evaluate(&s, EvalOptions::default());
    let set = maps.set.unwrap();
    let eval = PoseEvaluator::new(&s.robot, &s.motion);
    let mut inside = 0;
    let g = s.grid;
    for (n, in_set) in set.iter().enumerate() {
        let x = g.node(n % g.nx, (n / g.nx) % g.ny, n / (g.nx * g.ny));
        let by_all = eval.four().unwrap().beyond::<f64>(x.into(), &all).in_set;
        assert_eq!(*in_set != 0, by_all, "node {x}: hull test {in_set}, all points {by_all}");
        inside += by_all as usize;
    }
    assert!(inside > 1000, "the set workspace should not be empty ({inside} nodes)");
    println!("{} listed vectors, {} tested; {inside} of {} nodes sustain them all", all.len(), hull.len(), set.len());
}
