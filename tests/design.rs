//! `cablespace design` checked from outside: at the value it returns, every
//! sampled node of the target box is in the dynamic workspace by the
//! facet-form test (`FourCableEvaluator::mask_by_facets`, not the λ-interval
//! code path the search uses), on a scenario loaded afresh with
//! `--set KEY=value`; one tolerance step cheaper (lower mast, lower t_max,
//! heavier platform) some node is not, and the binding node it names is one
//! of them. Table 1 and assets/rigs/rectangle-60x40.toml, at 1 m spacing.

use assert_cmd::Command;
use cablespace::config::{self, Override, Scenario, Source};
use cablespace::load::DYNAMIC_MASK;
use cablespace::physics::PoseEvaluator;
use glam::DVec3;
use serde_json::Value;

const RECTANGLE: &str = "assets/rigs/rectangle-60x40.toml";

fn cablespace() -> Command {
    let mut c = Command::cargo_bin("cablespace").unwrap();
    c.env_remove("CABLESPACE_MEMORY_LIMIT");
    c
}

/// The scenario of `config` (None: Table 1) with `key = value`.
fn scenario(config: Option<&str>, key: &str, value: f64) -> Scenario {
    let source = match config {
        Some(p) => Source::File(std::path::Path::new(p)),
        None => Source::Default,
    };
    let o: Override = format!("{key}={value}").parse().unwrap();
    config::load(source, &[o]).unwrap()
}

/// The box's nodes at `spacing` (spans are whole multiples of it here).
fn nodes(target: [[f64; 2]; 3], spacing: f64) -> Vec<DVec3> {
    let axis = |[lo, hi]: [f64; 2]| -> Vec<f64> {
        let n = ((hi - lo) / spacing).round() as usize;
        assert!((lo + n as f64 * spacing - hi).abs() < 1e-12, "the test's boxes span whole steps");
        (0..=n).map(|i| lo + i as f64 * spacing).collect()
    };
    let (xs, ys, zs) = (axis(target[0]), axis(target[1]), axis(target[2]));
    let mut out = Vec::new();
    for &z in &zs {
        for &y in &ys {
            for &x in &xs {
                out.push(DVec3::new(x, y, z));
            }
        }
    }
    out
}

/// The nodes outside the dynamic workspace (all six axis cases), by facets.
fn outside(s: &Scenario, nodes: &[DVec3]) -> Vec<DVec3> {
    let e = PoseEvaluator::new(&s.robot, &s.motion);
    nodes.iter().copied().filter(|x| e.four().unwrap().mask_by_facets(*x) & DYNAMIC_MASK != DYNAMIC_MASK).collect()
}

fn target_arg(t: [[f64; 2]; 3]) -> String {
    t.iter().map(|[a, b]| format!("{a}:{b}")).collect::<Vec<_>>().join(",")
}

/// Run `design --json`, check its answer independently, return it.
fn check(config: Option<&str>, target: [[f64; 2]; 3], key: &str) -> Value {
    let spacing = 1.0;
    let mut args = vec!["design".to_string(), "--target".into(), target_arg(target), "--vary".into(), key.into(), "--spacing".into(), "1".into(), "--json".into()];
    if let Some(c) = config {
        args.extend(["--config".to_string(), c.to_string()]);
    }
    let out = cablespace().args(&args).assert().success().get_output().stdout.clone();
    let j: Value = serde_json::from_slice(&out).unwrap();
    let (value, tol) = (j["value"].as_f64().unwrap(), j["tolerance"].as_f64().unwrap());
    assert_eq!(j["parameter"], key);
    assert_eq!(j["unit"], match key { "robot.mast_height" => "m", "robot.tension_max" | "robot.tension_min" => "N", "motion.acceleration" => "m/s²", _ => "kg" });
    assert_eq!(tol, match key { "robot.mast_height" | "motion.acceleration" => 0.01, "robot.tension_max" | "robot.tension_min" => 1.0, _ => 0.1 });
    let nodes = nodes(target, spacing);
    assert_eq!(j["nodes"].as_u64().unwrap() as usize, nodes.len());
    let at = outside(&scenario(config, key, value), &nodes);
    assert!(at.is_empty(), "{key} = {value}: {} nodes outside, e.g. {:?}", at.len(), at.first());
    // One step cheaper: the mast or winch 1 cm / 1 N less, the platform 0.1 kg
    // heavier, the least tension 1 N more, the acceleration 0.01 m/s² more.
    let largest = ["robot.mass", "robot.tension_min", "motion.acceleration"].contains(&key);
    let cheaper = if largest { value + tol } else { value - tol };
    let beyond = outside(&scenario(config, key, cheaper), &nodes);
    assert!(!beyond.is_empty(), "{key} = {cheaper} (one tolerance from {value}) still covers the box");
    let b = &j["binding"];
    assert!((b["value"].as_f64().unwrap() - cheaper).abs() < 1e-9 * cheaper.abs().max(1.0), "{b}");
    let node: Vec<f64> = b["node"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(beyond.contains(&DVec3::new(node[0], node[1], node[2])), "binding node {node:?} is outside at {cheaper}");
    assert_eq!(b["nodes_outside"].as_u64().unwrap() as usize, beyond.len());
    assert!(["+x", "-x", "+y", "-y", "+z", "-z"].contains(&b["load_case"].as_str().unwrap()), "{b}");
    assert!(b["limit"].as_str().unwrap().contains("at t_m"), "{b}");
    assert!(j["margin"]["margin_n"].as_f64().unwrap() >= 0.0);
    // The payload's interval: its bottom covers the box, 0.1 kg less does not.
    if key == "robot.mass" {
        let low = j["lowest_value"].as_f64().expect("the interval's bottom");
        assert!(low <= value);
        assert!(outside(&scenario(config, key, low), &nodes).is_empty(), "{low} kg, the interval's bottom, leaves nodes outside");
        if low - tol > 0.0 {
            assert!(!outside(&scenario(config, key, low - tol), &nodes).is_empty(), "{} kg still covers the box", low - tol);
        }
    }
    // The configured value, checked on its own by facets.
    let configured = j["configured"].as_f64().unwrap();
    let at_configured = outside(&scenario(config, key, configured), &nodes);
    assert_eq!(j["configured_covers"].as_bool().unwrap(), at_configured.is_empty(), "{key} = {configured}");
    if !at_configured.is_empty() {
        assert_eq!(j["configured_binding"]["nodes_outside"].as_u64().unwrap() as usize, at_configured.len());
    }
    println!("{} {key}: {value} {} (binding {b})", config.unwrap_or("Table 1"), j["unit"]);
    j
}

const T1_BOX: [[f64; 2]; 3] = [[-15.0, 15.0], [-15.0, 15.0], [0.0, 4.0]];
const RECT_BOX: [[f64; 2]; 3] = [[-20.0, 20.0], [-12.0, 12.0], [2.0, 15.0]];

#[test]
fn table1_lowest_mast_height() {
    let j = check(None, T1_BOX, "robot.mast_height");
    // The masts must clear the box: at least its top.
    assert!(j["value"].as_f64().unwrap() > 4.0);
}

#[test]
fn table1_smallest_tension_max_and_more_never_hurts() {
    let j = check(None, T1_BOX, "robot.tension_max");
    // Monotone in t_max: far above the answer the box stays inside.
    let v = j["value"].as_f64().unwrap();
    for t in [v + 100.0, 10.0 * v] {
        assert!(outside(&scenario(None, "robot.tension_max", t), &nodes(T1_BOX, 1.0)).is_empty(), "t_max = {t}");
    }
}

#[test]
fn table1_largest_mass() {
    check(None, T1_BOX, "robot.mass");
}

/// Mass is not monotone: near the ground at the rig's edge the configured
/// 26.5 kg platform is too light for t_min's pretension, and the largest
/// payload is the top of an interval that does not reach down to it.
#[test]
fn table1_largest_mass_of_an_interval_that_excludes_light_platforms() {
    let target = [[-21.0, 21.0], [-21.0, 21.0], [0.0, 3.0]];
    let j = check(None, target, "robot.mass");
    let v = j["value"].as_f64().unwrap();
    assert!(v > 26.5);
    assert!(!outside(&scenario(None, "robot.mass", 26.5), &nodes(target, 1.0)).is_empty(), "26.5 kg should fail at the edge");
}

/// The largest least tension: below it the box stays covered (a lower
/// t_min only widens every cable's tensions), down to slack cables.
#[test]
fn table1_largest_tension_min_and_less_never_hurts() {
    let j = check(None, T1_BOX, "robot.tension_min");
    let v = j["value"].as_f64().unwrap();
    assert!(v > 10.0, "the configured 10 N covers this box: {v}");
    for t in [0.0, 0.5 * v, v - 1.0] {
        assert!(outside(&scenario(None, "robot.tension_min", t), &nodes(T1_BOX, 1.0)).is_empty(), "t_min = {t}");
    }
}

/// The fix a client needs at the rig's edge near the ground: the
/// configured t_min = 10 N leaves nodes out (the far cables would go below
/// it as the platform accelerates), a lower t_min covers the box, where no
/// winch rating does.
#[test]
fn table1_edge_box_is_covered_by_a_lower_tension_min_not_by_stronger_winches() {
    let target = [[-21.0, 21.0], [-21.0, 21.0], [0.0, 3.0]];
    let j = check(None, target, "robot.tension_min");
    assert_eq!(j["configured_covers"], false);
    assert!(j["value"].as_f64().unwrap() < 10.0);
    assert!(!outside(&scenario(None, "robot.tension_max", 1e6), &nodes(target, 1.0)).is_empty(), "t_max = 10⁶ N would cover it");
}

/// The largest acceleration: below it the box stays covered (each case's
/// force moves along a line out of a convex set as a grows).
#[test]
fn table1_largest_acceleration_and_slower_never_hurts() {
    let j = check(None, T1_BOX, "motion.acceleration");
    let v = j["value"].as_f64().unwrap();
    assert!(v > 2.0, "the configured 2 m/s² covers this box: {v}");
    for a in [0.0, 0.5 * v, v - 0.01] {
        assert!(outside(&scenario(None, "motion.acceleration", a), &nodes(T1_BOX, 1.0)).is_empty(), "a = {a}");
    }
}

/// Every acceleration holds the static case: a box that fails at rest is
/// answered at once, with the static case's binding node, and no value.
#[test]
fn an_acceleration_cannot_cover_a_box_that_fails_at_rest() {
    let target = [[-24.0, 24.0], [-24.0, 24.0], [0.0, 2.0]];
    let out = cablespace()
        .args(["design", "--target", &target_arg(target), "--vary", "motion.acceleration", "--spacing", "1", "--json"])
        .assert()
        .code(1)
        .get_output()
        .clone();
    let j: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(j["value"].is_null(), "{j}");
    assert!(j["failure"].as_str().unwrap().contains("not even at rest"), "{j}");
    assert!(j["evaluations"].as_u64().unwrap() <= 3, "{j}");
    // Independently: at a = 0 some node is outside, by facets.
    let at_rest = outside(&scenario(None, "motion.acceleration", 0.0), &nodes(target, 1.0));
    assert_eq!(j["binding"]["nodes_outside"].as_u64().unwrap() as usize, at_rest.len());
    assert!(!at_rest.is_empty());
}

#[test]
fn rectangle_largest_tension_min() {
    check(Some(RECTANGLE), RECT_BOX, "robot.tension_min");
}

#[test]
fn rectangle_largest_acceleration() {
    check(Some(RECTANGLE), RECT_BOX, "motion.acceleration");
}

#[test]
fn rectangle_lowest_mast_height() {
    check(Some(RECTANGLE), RECT_BOX, "robot.mast_height");
}

#[test]
fn rectangle_smallest_tension_max() {
    check(Some(RECTANGLE), RECT_BOX, "robot.tension_max");
}

#[test]
fn rectangle_largest_mass() {
    check(Some(RECTANGLE), RECT_BOX, "robot.mass");
}

/// Bad input is refused with exit 2 and a one-line message, never a panic.
#[test]
fn bad_targets_exit_2_with_one_line() {
    for (target, says) in [
        ("1:2,3", "not 3"),
        ("-10:10,-10:10", "not 3"),
        ("5:1,0:1,0:1", "empty"),
        ("a:b,0:1,0:1", "not two finite numbers"),
        ("-10:10,-10:10,0:inf", "not two finite numbers"),
        ("-40:40,-10:10,0:5", "outside the rig"),
        ("-25:25,-10:10,0:5", "outside the rig"),
        ("-10:10,-10:10,0:15", "at or above"),
    ] {
        let out = cablespace().args(["design", "--target", target, "--vary", "robot.tension_max"]).assert().code(2).get_output().clone();
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{target}: {err}");
        assert!(err.starts_with("error: ") && err.contains(says), "{target}: {err}");
        assert!(out.stdout.is_empty());
    }
    for extra in [["--spacing", "0"], ["--tolerance", "-1"], ["--range", "9:8"], ["--range", "3"]] {
        let out = cablespace().args(["design", "--target", "-10:10,-10:10,0:5", "--vary", "robot.mast_height"]).args(extra).assert().code(2).get_output().clone();
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{extra:?}: {err}");
    }
    // One t_min searched for all cables: per-cable limits are refused
    // naming the key; a range above the working t_max (or above 1000 m/s²)
    // is searched up to its last valid value.
    let out = cablespace()
        .args(["design", "--target", "-10:10,-10:10,0:5", "--vary", "robot.tension_min", "--set", "robot.tension_min=[10,12,10,10]"])
        .assert()
        .code(2)
        .get_output()
        .clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.trim_end().lines().count() == 1 && err.contains("robot.tension_min") && err.contains("each cable its own"), "{err}");
    for (key, range, top) in [("robot.tension_min", "0:5000", 979.0), ("motion.acceleration", "0:2000", 1000.0)] {
        let out = cablespace().args(["design", "--target", "-10:10,-10:10,0:4", "--vary", key, "--range", range, "--spacing", "2", "--json"]).assert().success().get_output().clone();
        let j: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(j["value"].as_f64().is_some(), "{key} over {range}: {j}");
        assert_eq!(j["range"][1].as_f64().unwrap(), top, "{key}: the range as searched");
    }
    // Per-cable t_max is kept when t_min is varied.
    cablespace()
        .args(["design", "--target", "-10:10,-10:10,0:4", "--vary", "robot.tension_min", "--set", "robot.tension_max=[980,980,900,980]", "--spacing", "2", "--json"])
        .assert()
        .success();
}

/// No value in the range: exit 1, saying what fails where at the best one.
#[test]
fn no_value_in_the_range_exits_1() {
    let out = cablespace()
        .args(["design", "--target", "-10:10,-10:10,0:5", "--vary", "robot.mast_height", "--range", "5:6", "--spacing", "1"])
        .assert()
        .code(1)
        .get_output()
        .clone();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("no robot.mast_height in 5:6 m") && text.contains("the worst node is") && text.contains("at t_max"), "{text}");
}

/// With a safety factor the answer is the winches' rating: twice the
/// working limit at a factor of 2, to the tolerance; the configured value
/// compared is the rating too.
#[test]
fn the_tension_answer_is_a_rating_under_a_safety_factor() {
    let plain = check(None, T1_BOX, "robot.tension_max");
    let out = cablespace()
        .args(["design", "--target", &target_arg(T1_BOX), "--vary", "robot.tension_max", "--spacing", "1", "--json", "--set", "robot.safety_factor=2"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let j: Value = serde_json::from_slice(&out).unwrap();
    let (a, b) = (plain["value"].as_f64().unwrap(), j["value"].as_f64().unwrap());
    assert!((b - 2.0 * a).abs() <= 2.0, "rating {b} N at factor 2, working limit {a} N at factor 1");
    assert_eq!(j["configured"].as_f64().unwrap(), 980.0);
}
