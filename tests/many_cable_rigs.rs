//! Rigs of any cable count through the command line, against independent
//! calculations: `cablespace volume` on random 3- to 8-cable rigs, every
//! node and load case of its bitmask against a linear program (SciPy's
//! HiGHS, tests/many_cable_rigs_check.py, which builds the cable directions
//! and forces itself), and `cablespace tensions` against a KKT-cell
//! enumeration of the minimum-norm tensions. Also: the shipped 3- and
//! 8-cable rigs run, and what an m-cable rig cannot have is refused.

use std::path::Path;
use std::process::Command;

use glam::DVec3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde_json::{Value, json};

fn cablespace() -> Command {
    Command::new(assert_cmd::cargo::cargo_bin("cablespace"))
}

fn python() -> String {
    std::env::var("CABLESPACE_PYTHON")
        .expect("the m-cable checks run tests/many_cable_rigs_check.py with numpy and scipy: run scripts/test.sh, or set CABLESPACE_PYTHON")
}

/// A random rig of `m` cables: pulleys on a jittered ring (radius 15–40 m)
/// at 8–25 m, alternately higher and lower; per-cable limits on odd rigs.
struct RandomRig {
    pulleys: Vec<DVec3>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    per_cable: bool,
    mass: f64,
    acceleration: f64,
}

fn random_rig(rng: &mut StdRng, m: usize, per_cable: bool) -> RandomRig {
    let radius = rng.random_range(15.0..40.0);
    let height = rng.random_range(8.0..25.0);
    let phase = rng.random_range(0.0..std::f64::consts::TAU);
    let pulleys = (0..m)
        .map(|i| {
            let th = phase + std::f64::consts::TAU * (i as f64 + rng.random_range(-0.2..0.2)) / m as f64;
            let r = radius * rng.random_range(0.85..1.15);
            let z: f64 = height * if i % 2 == 0 { rng.random_range(1.0..1.2) } else { rng.random_range(0.8..1.0) };
            DVec3::new((r * th.cos() * 1000.0).round() / 1000.0, (r * th.sin() * 1000.0).round() / 1000.0, (z * 1000.0).round() / 1000.0)
        })
        .collect();
    let mass: f64 = rng.random_range(5.0..80.0);
    let w = mass * 9.8;
    let t_min = (rng.random_range(0.0..0.1) * w).round();
    let t_max = (w * rng.random_range(1.0..6.0)).round();
    let (lo, hi) = if per_cable {
        ((0..m).map(|_| (t_min * rng.random_range(0.5..1.5)).round()).collect(), (0..m).map(|_| (t_max * rng.random_range(0.7..1.3)).round()).collect())
    } else {
        (vec![t_min; m], vec![t_max; m])
    };
    RandomRig { pulleys, lo, hi, per_cable, mass, acceleration: (rng.random_range(0.5..3.0) * 10.0f64).round() / 10.0 }
}

impl RandomRig {
    /// The rig's TOML on a grid of `n` × `n` × `n/2 + 1` nodes over the
    /// pulleys' box (the ground up to just below the lowest pulley).
    fn toml(&self, n: usize) -> (String, [f64; 3], f64, [usize; 3]) {
        let lo = self.pulleys.iter().fold(DVec3::INFINITY, |a, b| a.min(*b));
        let hi = self.pulleys.iter().fold(DVec3::NEG_INFINITY, |a, b| a.max(*b));
        let spacing = ((hi.x - lo.x).max(hi.y - lo.y) / (n - 1) as f64 * 100.0).ceil() / 100.0;
        let nz = n / 2 + 1;
        let top = (nz - 1) as f64 * spacing;
        let top = if top >= lo.z { ((lo.z - 0.1) / spacing).floor() * spacing } else { top };
        let (x0, y0) = ((lo.x * 100.0).floor() / 100.0, (lo.y * 100.0).floor() / 100.0);
        let list = |v: &[f64]| format!("[{}]", v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(", "));
        let limit = |v: &[f64]| if self.per_cable { list(v) } else { format!("{:?}", v[0]) };
        let pulleys = self.pulleys.iter().map(|p| format!("[{:?}, {:?}, {:?}]", p.x, p.y, p.z)).collect::<Vec<_>>().join(", ");
        let toml = format!(
            "[robot]\npulleys = [{pulleys}]\nmass = {:?}\ngravity = 9.8\ntension_min = {}\ntension_max = {}\n[motion]\nacceleration = {:?}\n[grid]\nspacing = {spacing:?}\nx = [{x0:?}, {:?}]\ny = [{y0:?}, {:?}]\nz = [0.0, {top:?}]\n",
            self.mass,
            limit(&self.lo),
            limit(&self.hi),
            self.acceleration,
            x0 + spacing * (n - 1) as f64,
            y0 + spacing * (n - 1) as f64,
        );
        let nz = (top / spacing).round() as usize + 1;
        (toml, [x0, y0, 0.0], spacing, [n, n, nz])
    }
}

#[test]
fn m_cable_volumes_agree_with_a_linear_program_at_every_node_and_case() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = StdRng::seed_from_u64(2026);
    let mut rigs = Vec::new();
    let mut poses_asked = Vec::new();
    for (index, m) in [3, 5, 6, 8, 3, 7].into_iter().enumerate() {
        let rig = random_rig(&mut rng, m, index % 2 == 1);
        let (toml, origin, spacing, [nx, ny, nz]) = rig.toml(9);
        let config = dir.path().join(format!("rig{index}.toml"));
        std::fs::write(&config, &toml).unwrap();
        let out = dir.path().join(format!("out{index}"));
        let run = cablespace().args(["volume", "--backend", "cpu", "--config"]).arg(&config).arg("--out").arg(&out).output().unwrap();
        assert!(run.status.success(), "{toml}\n{}", String::from_utf8_lossy(&run.stderr));
        let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(summary["grid"]["nx"], json!(nx), "{toml}");
        assert_eq!(summary["pulleys_m"].as_array().unwrap().len(), m);
        // Poses for the tension check: a few nodes the static case holds.
        // The bitmask is the npy file's last nx·ny·nz bytes (u1, C order).
        let bytes = std::fs::read(out.join("workspace.npy")).unwrap();
        let masks = &bytes[bytes.len() - nx * ny * nz..];
        let held: Vec<usize> = (0..masks.len()).filter(|n| masks[*n] & 1 != 0).collect();
        let poses: Vec<(DVec3, usize)> = (0..3)
            .filter(|_| !held.is_empty())
            .map(|k| {
                let n = held[(k * 7919 + 13) % held.len()];
                let (i, j, kz) = (n % nx, n / nx % ny, n / (nx * ny));
                (DVec3::new(origin[0] + i as f64 * spacing, origin[1] + j as f64 * spacing, kz as f64 * spacing), if k == 1 { 5 } else { 0 })
            })
            .collect();
        poses_asked.push((config.clone(), poses.clone(), rig.lo.clone(), rig.hi.clone()));
        rigs.push(json!({
            "pulleys": rig.pulleys.iter().map(|p| p.to_array()).collect::<Vec<_>>(),
            "lo": rig.lo, "hi": rig.hi, "mass": rig.mass, "gravity": 9.8, "acceleration": rig.acceleration,
            "grid": {"nx": nx, "ny": ny, "nz": nz, "spacing": spacing, "origin": origin},
            "workspace": out.join("workspace.npy"),
            "poses": poses.iter().map(|(x, c)| json!({"x": x.to_array(), "case": c})).collect::<Vec<_>>(),
        }));
    }
    let (input, output) = (dir.path().join("rigs.json"), dir.path().join("checked.json"));
    std::fs::write(&input, serde_json::to_string(&rigs).unwrap()).unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/many_cable_rigs_check.py");
    let started = std::time::Instant::now();
    let run = Command::new(python()).arg(script).arg(&input).arg(&output).output().unwrap();
    assert!(run.status.success(), "many_cable_rigs_check.py failed:\n{}", String::from_utf8_lossy(&run.stderr));
    let checked: Vec<Value> = serde_json::from_str(&std::fs::read_to_string(&output).unwrap()).unwrap();
    let (mut cases, mut band, mut feasible) = (0u64, 0u64, 0u64);
    for (r, (c, (config, poses, lo, hi))) in checked.iter().zip(&poses_asked).enumerate() {
        let m = r_cables(&rigs[r]);
        println!(
            "rig {r} ({m} cables): {} nodes × 7 cases: {} agree, {} in the band, {} disagree; {} feasible",
            c["nodes"], c["agree"], c["band"], c["disagreements"], c["feasible"]
        );
        assert_eq!(c["disagreements"], json!(0), "rig {r} ({m} cables): {}", c["disagree"]);
        cases += c["cases"].as_u64().unwrap();
        band += c["band"].as_u64().unwrap();
        feasible += c["feasible"].as_u64().unwrap();
        // The tensions `cablespace tensions` reports equal the enumeration's.
        let scale = hi.iter().chain(lo.iter()).fold(0.0f64, |a, b| a.max(b.abs()));
        for ((x, case), theirs) in poses.iter().zip(c["tensions"].as_array().unwrap()) {
            let report = tensions_json(config, *x);
            let ours = &report["cases"][*case]["min_norm_tensions_n"];
            match (ours.as_array(), theirs.as_array()) {
                (Some(a), Some(b)) => {
                    assert_eq!(a.len(), m);
                    for (p, q) in a.iter().zip(b) {
                        let (p, q) = (p.as_f64().unwrap(), q.as_f64().unwrap());
                        assert!((p - q).abs() <= 1e-9 * scale, "rig {r} at {x} case {case}: {p} vs {q}");
                    }
                }
                (None, None) => {}
                other => panic!("rig {r} at {x} case {case}: {other:?}"),
            }
        }
    }
    println!("{cases} node-cases in {:.1} s of LPs; {band} in the band; {feasible} feasible", started.elapsed().as_secs_f64());
    // The grids cross the boundary: both verdicts occur, and the band is thin.
    assert!(feasible > cases / 10 && feasible < cases * 9 / 10, "{feasible} of {cases}");
    assert!(band * 1000 < cases, "{band} of {cases} in the band");
}

fn r_cables(rig: &Value) -> usize {
    rig["pulleys"].as_array().unwrap().len()
}

fn tensions_json(config: &Path, x: DVec3) -> Value {
    let at = format!("{},{},{}", x.x, x.y, x.z);
    let out = cablespace().args(["tensions", "--json", "--config"]).arg(config).args(["--at", &at]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn check_path_on_a_six_cable_rig_agrees_with_a_linear_program_at_every_sample() {
    // A move across a random six-cable rig at 0.4 of the lowest pulley's
    // height, its accelerations given (so the check and the LP see the same
    // ones): a sine in x and y and a vertical bob.
    let dir = tempfile::tempdir().unwrap();
    let mut rng = StdRng::seed_from_u64(77);
    let rig = random_rig(&mut rng, 6, true);
    let (toml, _, _, _) = rig.toml(9);
    let config = dir.path().join("rig.toml");
    std::fs::write(&config, &toml).unwrap();
    let z0 = rig.pulleys.iter().map(|p| p.z).fold(f64::INFINITY, f64::min) * 0.4;
    let r = rig.pulleys.iter().map(|p| p.truncate().length()).fold(f64::INFINITY, f64::min);
    let mut csv = String::from("t,x,y,z,ax,ay,az\n");
    for k in 0..=200 {
        let t = k as f64 * 0.05;
        let (x, y, z) = (r * (0.9 * (t / 10.0) - 0.45) * 2.0, 0.3 * r * (0.7 * t).sin(), z0 + 0.5 * (1.3 * t).sin());
        let (ax, ay, az) = (0.0, -0.3 * r * 0.49 * (0.7 * t).sin(), -0.5 * 1.69 * (1.3 * t).sin());
        csv.push_str(&format!("{t},{x},{y},{z},{ax},{ay},{az}\n"));
    }
    let path = dir.path().join("move.csv");
    std::fs::write(&path, &csv).unwrap();
    let out = dir.path().join("out");
    let run = cablespace().args(["check-path", "--config"]).arg(&config).arg(&path).arg("--out").arg(&out).output().unwrap();
    assert!(matches!(run.status.code(), Some(0) | Some(1)), "{}", String::from_utf8_lossy(&run.stderr));
    let report: Value = serde_json::from_str(&std::fs::read_to_string(out.join("path_check.json")).unwrap()).unwrap();
    let samples: Vec<Value> = report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| json!({"x": c["position_m"], "a": c["acceleration_m_s2"], "feasible": c["feasible"], "t": c["tensions_n"]}))
        .collect();
    let held = samples.iter().filter(|c| c["feasible"] == json!(true)).count();
    let input = json!([{
        "pulleys": rig.pulleys.iter().map(|p| p.to_array()).collect::<Vec<_>>(),
        "lo": rig.lo, "hi": rig.hi, "mass": rig.mass, "gravity": 9.8, "acceleration": rig.acceleration,
        "grid": {"nx": 0, "ny": 0, "nz": 0, "spacing": 1.0, "origin": [0.0, 0.0, 0.0]},
        "workspace": dir.path().join("none.npy"),
        "path": samples,
    }]);
    let (input_file, output) = (dir.path().join("rigs.json"), dir.path().join("checked.json"));
    std::fs::write(&input_file, serde_json::to_string(&input).unwrap()).unwrap();
    // An empty grid: only the path is checked (an empty workspace file).
    write_empty_npy(&dir.path().join("none.npy"));
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/many_cable_rigs_check.py");
    let run = Command::new(python()).arg(script).arg(&input_file).arg(&output).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let checked: Vec<Value> = serde_json::from_str(&std::fs::read_to_string(&output).unwrap()).unwrap();
    let p = &checked[0]["path"];
    println!("check-path, 6 cables: {} samples ({held} held): {} agree with HiGHS, {} in the band; tensions within {:e} of the largest limit", p["samples"], p["agree"], p["band"], p["tension_error"].as_f64().unwrap_or(f64::NAN));
    assert_eq!(p["samples"], json!(201));
    assert!(p["disagree"].as_array().unwrap().is_empty(), "{}", p["disagree"]);
    assert!(p["tension_error"].as_f64().unwrap() <= 1e-9, "{}", p["tension_error"]);
    assert!(held > 20 && held < 201, "{held} of 201 held: the move should cross the boundary");
}

/// A numpy file of shape (0, 0, 0), u1.
fn write_empty_npy(path: &Path) {
    let header = "{'descr': '|u1', 'fortran_order': False, 'shape': (0, 0, 0), }";
    let pad = 64 - (10 + header.len() + 1) % 64;
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    let len = (header.len() + pad + 1) as u16;
    bytes.extend_from_slice(&len.to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    bytes.extend(std::iter::repeat_n(b' ', pad));
    bytes.push(b'\n');
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn the_shipped_three_and_eight_cable_rigs_run_and_report_their_cables() {
    let dir = tempfile::tempdir().unwrap();
    for (rig, m) in [("assets/rigs/indoor-3-cable.toml", 3), ("assets/rigs/heavy-lift-8-cable.toml", 8)] {
        let out = dir.path().join(format!("{m}"));
        let run = cablespace().args(["volume", "--capability", "--config", rig, "--set", "grid.spacing=2", "--out"]).arg(&out).output().unwrap();
        assert!(run.status.success(), "{rig}: {}", String::from_utf8_lossy(&run.stderr));
        let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(summary["pulleys_m"].as_array().unwrap().len(), m, "{rig}");
        let dynamic = summary["counts"]["dynamic"].as_u64().unwrap();
        assert!(dynamic > 0, "{rig}");
        // The limits of the nearest facet: up to m − 2 cables named per code
        // (fewer where a cable lies in the facet's plane, as on the rig's
        // symmetry planes), none beyond cable m, shares summing to the
        // static workspace.
        let limits = summary["capability"]["limits"].as_array().unwrap();
        assert!(!limits.is_empty(), "{rig}");
        let total: u64 = limits.iter().map(|l| l["nodes"].as_u64().unwrap()).sum();
        assert_eq!(total, summary["counts"]["static"].as_u64().unwrap(), "{rig}");
        for l in limits {
            let named = l["cables"].as_str().unwrap();
            assert!(named.matches("cable ").count() <= m - 2 && !named.contains(&format!("cable {} ", m + 1)), "{rig}: {named}");
        }
        assert!(limits.iter().any(|l| l["cables"].as_str().unwrap().matches("cable ").count() == m - 2), "{rig}");
        // `tensions` lists one column per cable.
        let text = String::from_utf8(cablespace().args(["tensions", "--config", rig, "--at", "0,0,4"]).output().unwrap().stdout).unwrap();
        assert!(text.contains(&format!("t{m} N")) && !text.contains(&format!("t{} N", m + 1)), "{text}");
        assert!(!text.contains("λ_l"), "no λ interval for {m} cables:\n{text}");
    }
}

#[test]
fn what_an_m_cable_rig_cannot_have_is_refused_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let three = "[robot]\npulleys = [[10, 0, 8], [-5, 8.66, 8], [-5, -8.66, 8]]\nmass = 10\ntension_min = 5\ntension_max = 900\n[motion]\nacceleration = 1\n[grid]\nspacing = 1\n";
    let cases = [
        ("two pulleys", three.replace("[[10, 0, 8], [-5, 8.66, 8], [-5, -8.66, 8]]", "[[10, 0, 8], [-5, 8.66, 8]]"), "robot.pulleys has 2 entries: a rig has 3 to 16 cables"),
        ("limits of the wrong length", three.replace("tension_max = 900", "tension_max = [900, 900, 900, 900]"), "robot.tension_max has 4 values but the rig has 3 pulleys"),
        ("heavy cables", format!("{three}[cables]\nlinear_density = 0.1\n"), "sagging cables) is modelled for four-cable rigs"),
    ];
    for (what, toml, needle) in cases {
        let config = dir.path().join("rig.toml");
        std::fs::write(&config, &toml).unwrap();
        let out = cablespace().args(["volume", "--config"]).arg(&config).arg("--out").arg(dir.path().join("o")).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{what}: {stderr}");
        assert!(stderr.contains(needle), "{what}: {stderr}");
        assert!(!dir.path().join("o").exists(), "{what}: an output directory was left");
    }
    // `sag` compares heavy cables with straight ones: four-cable rigs only.
    let config = dir.path().join("rig.toml");
    std::fs::write(&config, three).unwrap();
    let out = cablespace().args(["sag", "--config"]).arg(&config).arg("--out").arg(dir.path().join("s")).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("heavy cables are modelled for four-cable rigs; this rig has 3 pulleys") && !stderr.contains("hint:"), "{stderr}");
    assert!(!dir.path().join("s").exists());
}
