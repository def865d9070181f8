//! Rigs with m = 3…16 cables (src/physics/many_cables.rs, the
//! groundwork) against independent solvers: feasibility against SciPy's
//! HiGHS LP, the minimum-norm tensions against a KKT-cell enumeration and a
//! KKT check in numpy (tests/many_cables_check.py, one python process for
//! all poses), and m = 4 against the four-cable code (zonotope.rs,
//! tensions.rs). Needs CABLESPACE_PYTHON with numpy and scipy
//! (scripts/test.sh makes one).

use cablespace::geometry::{CableLimits, Robot};
use cablespace::physics::dynamics::point_mass_force as required_force;
use cablespace::physics::many_cables::Rig;
use cablespace::physics::{StructureMatrix, Zonotope, tensions};
use glam::DVec3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde_json::{Value, json};

/// A random rig of m cables: pulleys on a jittered ring or on the outline
/// of a box, masts 8–20 m of unequal heights, per-cable limits.
struct Case {
    pulleys: Vec<DVec3>,
    t_min: Vec<f64>,
    t_max: Vec<f64>,
    mass: f64,
    external: DVec3,
}

fn random_rig(rng: &mut StdRng, m: usize) -> Case {
    let ring = rng.random_bool(0.5);
    let (w, d) = (rng.random_range(20.0..60.0), rng.random_range(20.0..60.0));
    let pulleys = (0..m)
        .map(|i| {
            let h = rng.random_range(8.0..20.0);
            let s = (i as f64 + rng.random_range(-0.3..0.3)) / m as f64;
            let (x, y) = if ring {
                let a = std::f64::consts::TAU * s;
                (0.5 * w * a.cos(), 0.5 * d * a.sin())
            } else {
                // Walk the box outline, perimeter 2(w + d), from (+w/2, −d/2).
                let mut p = s.rem_euclid(1.0) * 2.0 * (w + d);
                let mut corner = (0.5 * w, -0.5 * d);
                let mut out = (0.0, 0.0);
                for (len, dir) in [(d, (0.0, 1.0)), (w, (-1.0, 0.0)), (d, (0.0, -1.0)), (w, (1.0, 0.0))] {
                    if p <= len {
                        out = (corner.0 + dir.0 * p, corner.1 + dir.1 * p);
                        break;
                    }
                    p -= len;
                    corner = (corner.0 + dir.0 * len, corner.1 + dir.1 * len);
                }
                out
            };
            DVec3::new(x, y, h)
        })
        .collect();
    let t_min: Vec<f64> = (0..m).map(|_| rng.random_range(0.0..60.0)).collect();
    let t_max = t_min.iter().map(|lo| lo + rng.random_range(200.0..1500.0)).collect();
    let mass = rng.random_range(8.0..60.0);
    let external = DVec3::new(rng.random_range(-30.0..30.0), rng.random_range(-30.0..30.0), rng.random_range(-20.0..20.0));
    Case { pulleys, t_min, t_max, mass, external }
}

/// A pose inside the pulleys' bounding box below the lowest pulley, and an
/// acceleration up to 5 m/s² in any direction.
fn random_pose(rng: &mut StdRng, c: &Case) -> (DVec3, DVec3) {
    let lo = c.pulleys.iter().fold(DVec3::splat(f64::INFINITY), |a, b| a.min(*b));
    let hi = c.pulleys.iter().fold(DVec3::splat(f64::NEG_INFINITY), |a, b| a.max(*b));
    let x = DVec3::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y), rng.random_range(0.0..lo.z - 0.5));
    let a = DVec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)) * rng.random_range(0.0..5.0);
    (x, a)
}

fn python() -> String {
    std::env::var("CABLESPACE_PYTHON")
        .expect("the m-cable checks run tests/many_cables_check.py with numpy and scipy: run scripts/test.sh, or set CABLESPACE_PYTHON")
}

/// One python process for every case.
fn run_python(cases: &[Value]) -> Vec<Value> {
    let dir = tempfile::tempdir().unwrap();
    let (input, output) = (dir.path().join("cases.json"), dir.path().join("out.json"));
    std::fs::write(&input, serde_json::to_string(cases).unwrap()).unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/many_cables_check.py");
    let out = std::process::Command::new(python()).arg(script).arg(&input).arg(&output).output().unwrap();
    assert!(out.status.success(), "many_cables_check.py failed:\n{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_str(&std::fs::read_to_string(&output).unwrap()).unwrap()
}

#[derive(Default, Debug)]
struct Counts {
    agree: usize,
    band: usize,
    disagree: usize,
    feasible: usize,
}

#[test]
fn m_cable_feasibility_and_tensions_agree_with_highs_and_a_kkt_enumeration() {
    let mut rng = StdRng::seed_from_u64(17);
    let (rigs, poses) = (25, 40);
    let mut cases = Vec::new();
    let mut ours = Vec::new();
    // m = 9…16 too, with the KKT check only (the enumeration's 3^m cells
    // would take minutes).
    for m in 3..=16 {
        for _ in 0..(if m <= 8 { rigs } else { 10 }) {
            let c = random_rig(&mut rng, m);
            let rig = Rig::new(c.pulleys.clone(), c.t_min.clone(), c.t_max.clone()).unwrap();
            let scale = c.t_max.iter().fold(0.0f64, |a, b| a.max(*b));
            for _ in 0..poses {
                let (x, a) = random_pose(&mut rng, &c);
                let f = required_force(c.mass, 9.81, a, c.external);
                let pose = rig.pose(x).unwrap();
                let verdict = pose.verdict(f);
                let t = pose.min_norm_tensions(f);
                // The QP by enumeration costs 3^m solves: every feasible pose.
                cases.push(json!({
                    "u": pose.u.iter().map(|u| u.to_array()).collect::<Vec<_>>(),
                    "lo": c.t_min, "hi": c.t_max, "f": f.to_array(),
                    "t": t, "qp": verdict.feasible && m <= 8,
                }));
                ours.push((m, scale, verdict, t));
            }
        }
    }
    let started = std::time::Instant::now();
    let theirs = run_python(&cases);
    let elapsed = started.elapsed().as_secs_f64();
    let mut counts: Vec<Counts> = (0..=16).map(|_| Counts::default()).collect();
    let (mut worst_qp, mut worst_kkt, mut qp_checked) = (0.0f64, 0.0f64, 0);
    for ((m, scale, verdict, t), r) in ours.iter().zip(&theirs) {
        let c = &mut counts[*m];
        c.feasible += verdict.feasible as usize;
        let lp = r["lp"].as_bool();
        if verdict.margin.abs() < 1e-7 * scale {
            c.band += 1;
            continue;
        }
        if lp == Some(verdict.feasible) {
            c.agree += 1;
        } else {
            c.disagree += 1;
            eprintln!("m = {m}: facets say {} (margin {} N), HiGHS {lp:?}", verdict.feasible, verdict.margin);
        }
        // The QP is None exactly where the facets say infeasible.
        assert_eq!(t.is_some(), verdict.feasible, "m = {m}: QP {t:?} against margin {}", verdict.margin);
        if let Some(t) = t {
            worst_kkt = worst_kkt.max(r["kkt"].as_f64().unwrap());
            if *m <= 8 {
                let q: Vec<f64> = serde_json::from_value(r["qp"].clone()).expect("the KKT enumeration found no cell at a feasible pose");
                let d = t.iter().zip(&q).fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
                let size = t.iter().fold(0.0f64, |a, x| a.max(x.abs()));
                worst_qp = worst_qp.max(d / size);
                qp_checked += 1;
            }
        }
    }
    println!("{} poses in one python call ({elapsed:.1} s)", ours.len());
    for (m, c) in counts.iter().enumerate().skip(3) {
        println!(
            "m = {m}: {} agree with HiGHS, {} in the band |margin| < 1e-7·t_max, {} disagree ({} feasible)",
            c.agree, c.band, c.disagree, c.feasible
        );
        let total = c.agree + c.band + c.disagree;
        assert_eq!(c.disagree, 0, "m = {m}");
        // Both verdicts must occur, or the comparison says little.
        assert!(c.feasible > total / 10 && c.feasible < total * 9 / 10, "m = {m}: {c:?}");
    }
    println!(
        "minimum-norm tensions: largest difference to the KKT enumeration {worst_qp:.2e} of max |t| ({qp_checked} feasible poses, m ≤ 8), \
         largest KKT violation {worst_kkt:.2e} of t_max (every feasible pose, m ≤ 16)"
    );
    assert!(worst_qp < 1e-9, "{worst_qp}");
    assert!(worst_kkt < 1e-9, "{worst_kkt}");
}

#[test]
fn four_cables_equal_the_four_cable_code() {
    let mut rng = StdRng::seed_from_u64(4);
    let (mut checked, mut feasible, mut band_lambda, mut tensions_checked) = (0, 0, 0, 0);
    let (mut worst_margin, mut worst_t) = (0.0f64, 0.0f64);
    for rig_index in 0..200 {
        let c = random_rig(&mut rng, 4);
        // Half the rigs with one range for all cables (the scalar path).
        let (t_min, t_max) = if rig_index % 2 == 0 { (vec![c.t_min[0]; 4], vec![c.t_max[0]; 4]) } else { (c.t_min.clone(), c.t_max.clone()) };
        let scale = t_max.iter().fold(0.0f64, |a, b| a.max(*b));
        let robot = Robot {
            pulleys: c.pulleys[..4].to_vec(),
            mass: c.mass,
            gravity: 9.81,
            tension_min: t_min[0],
            tension_max: t_max[0],
            external_force: c.external,
            safety_factor: 1.0,
            winch_rating: t_max[0],
            cable_limits: (rig_index % 2 == 1).then(|| CableLimits { min: t_min.clone(), max: t_max.clone(), rating: t_max.clone() }),
            cable: cablespace::cables::CableModel::STRAIGHT,
        };
        let rig = Rig::new(c.pulleys.clone(), t_min.clone(), t_max.clone()).unwrap();
        for _ in 0..250 {
            let (x, a) = random_pose(&mut rng, &c);
            let f = required_force(c.mass, 9.81, a, c.external);
            let pose = rig.pose(x).unwrap();
            let verdict = pose.verdict(f);
            let j = StructureMatrix::at(&robot.four_pulleys().unwrap(), x).unwrap();
            let z = Zonotope::of_robot(&j, &robot);
            let margin = z.margin(f.into());
            assert_eq!(verdict.feasible, z.contains(f.into()), "verdict at {x:?}: ours {verdict:?}, zonotope.rs margin {margin}");
            let d = (verdict.margin - margin).abs();
            assert!(d <= 1e-12 * scale, "margin at {x:?}: {} vs {margin}", verdict.margin);
            worst_margin = worst_margin.max(d / scale);
            checked += 1;
            feasible += verdict.feasible as usize;
            let solution = tensions::solve(&robot, x, a).unwrap();
            let ours = pose.min_norm_tensions(f);
            if margin.abs() < 1e-7 * scale {
                band_lambda += 1;
                continue;
            }
            // The λ interval (with its 1e-9 slack) against our exact verdict.
            assert_eq!(solution.is_feasible(), verdict.feasible, "λ interval at {x:?}, margin {margin}");
            if let (Some(t), Some(theirs)) = (ours, solution.min_norm_tensions()) {
                let size = theirs.iter().fold(0.0f64, |m, t| m.max(t.abs()));
                let d = t.iter().zip(theirs).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / size;
                assert!(d <= 1e-12, "tensions at {x:?}: {t:?} vs {theirs:?}");
                worst_t = worst_t.max(d);
                tensions_checked += 1;
            }
        }
    }
    println!(
        "m = 4: {checked} poses, {feasible} feasible: verdicts equal zonotope.rs at every one, margins within {worst_margin:.1e}·t_max; \
         λ-interval verdicts equal outside the band ({band_lambda} in it), minimum-norm tensions at {tensions_checked} poses within {worst_t:.1e} relative"
    );
    assert!(feasible > checked / 10 && feasible < checked * 9 / 10, "{feasible} of {checked}");
}
