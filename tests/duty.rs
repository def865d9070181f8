//! The winches' duty along a move (`check-path`: path_winch.csv/json),
//! checked against physics that the code does not use: the work-energy
//! theorem (the winches' power over the move adds up to the platform's
//! gain in potential energy when it starts and ends at rest) and cable
//! lengths differentiated numerically from the move's exact positions.

use std::process::Command;

use glam::DVec3;
use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_cablespace");

/// A rest-to-rest quintic from `a` to `b` over `duration` s.
fn quintic(a: DVec3, b: DVec3, duration: f64) -> (impl Fn(f64) -> DVec3, impl Fn(f64) -> DVec3) {
    let s = move |t: f64| {
        let u = t / duration;
        10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5)
    };
    let s2 = move |t: f64| {
        let u = t / duration;
        (60.0 * u - 180.0 * u * u + 120.0 * u.powi(3)) / (duration * duration)
    };
    (move |t| a + (b - a) * s(t), move |t| (b - a) * s2(t))
}

#[test]
fn the_winches_do_the_work_that_lifts_the_platform() {
    let (a, b, duration, dt) = (DVec3::new(-8.0, 4.0, 2.0), DVec3::new(6.0, -5.0, 11.0), 6.0, 0.01);
    let (x, acc) = quintic(a, b, duration);
    let n = (duration / dt).round() as usize;
    let mut csv = String::from("t,x,y,z,ax,ay,az\n");
    for i in 0..=n {
        let t = i as f64 * dt;
        let (p, q) = (x(t), acc(t));
        csv += &format!("{t},{},{},{},{},{},{}\n", p.x, p.y, p.z, q.x, q.y, q.z);
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lift.csv");
    std::fs::write(&path, csv).unwrap();
    let out = dir.path().join("out");
    let o = Command::new(BIN).env("NODEVICE_SELECT", "1").args(["check-path", path.to_str().unwrap(), "--out", out.to_str().unwrap()]).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("winch rating the move needs"), "{stdout}");
    let duty: Value = serde_json::from_str(&std::fs::read_to_string(out.join("path_winch.json")).unwrap()).unwrap();
    let samples = duty["samples"].as_array().unwrap();
    assert_eq!(samples.len(), n + 1);
    let table1 = cablespace::config::load(cablespace::config::Source::Default, &[]).unwrap();
    let (m, g) = (table1.robot.mass, table1.robot.gravity);
    // Σ∫P dt (trapezoid) = m·g·Δz: the move starts and ends at rest.
    let power = |s: &Value| s["power_w"].as_array().unwrap().iter().map(|p| p.as_f64().unwrap()).sum::<f64>();
    let work: f64 = samples.windows(2).map(|w| 0.5 * (power(&w[0]) + power(&w[1])) * dt).sum();
    let lift = m * g * (b.z - a.z);
    assert!((work - lift).abs() < 1e-3 * lift, "the winches do {work:.3} J, lifting takes {lift:.3} J");
    // Reel-in speeds: minus the rate of each cable's exact length.
    for (i, s) in samples.iter().enumerate().skip(1).step_by(37) {
        if i == n {
            continue;
        }
        let t = i as f64 * dt;
        let length = |c: usize, t: f64| table1.robot.pulleys[c].distance(x(t));
        for c in 0..4 {
            let exact = -(length(c, t + 1e-6) - length(c, t - 1e-6)) / 2e-6;
            let got = s["reel_in_m_s"][c].as_f64().unwrap();
            assert!((got - exact).abs() < 1e-3, "t = {t}, cable {}: reel-in {got} m/s, the length changes at {}", c + 1, -exact);
        }
    }
    // The peaks are the samples' extremes; the rating is the largest tension.
    let check: Value = serde_json::from_str(&std::fs::read_to_string(out.join("path_check.json")).unwrap()).unwrap();
    assert_eq!(duty["rating_needed_n"], check["max_tension_n"]);
    for w in duty["winches"].as_array().unwrap() {
        let c = w["cable"].as_u64().unwrap() as usize - 1;
        let top = samples.iter().map(|s| s["power_w"][c].as_f64().unwrap()).fold(0.0, f64::max);
        assert_eq!(w["max_power_w"].as_f64().unwrap(), top);
    }
}

/// Over the workspace at a platform speed v: a cable reels at most v, so
/// the drive needs the largest tension × v and, on a drum of radius r,
/// v / (2πr) turns per second; refused without the winch map.
#[test]
fn the_drive_at_a_platform_speed_follows_from_the_winch_map() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let run = |args: &[&str]| Command::new(BIN).env("NODEVICE_SELECT", "1").args(args).output().unwrap();
    let o = run(&["volume", "-q", "--set", "grid.spacing=1", "--winch", "--platform-speed", "3.5", "--drum-radius", "0.2", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let s: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let w = &s["winch"];
    let t = w["max_tension_n"].as_f64().unwrap();
    assert_eq!(w["max_cable_speed_m_s"].as_f64().unwrap(), 3.5);
    assert!((w["max_power_w"].as_f64().unwrap() - t * 3.5).abs() < 1e-9);
    assert!((w["max_drum_speed_rpm"].as_f64().unwrap() - 3.5 / (2.0 * std::f64::consts::PI * 0.2) * 60.0).abs() < 1e-9);
    for bad in [vec!["volume", "--platform-speed", "3"], vec!["volume", "--winch", "--platform-speed", "-1"]] {
        let o = run(&[bad.as_slice(), &["--out", dir.path().join("bad").to_str().unwrap()]].concat());
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--platform-speed"), "{bad:?}");
    }
}
