//! The shipped rigs of assets/rigs/ (a 60 × 40 m rectangle given by its
//! sides, a 130 × 90 m stadium with unequal masts given by its pulleys, over a pitch with stands)
//! through the main commands: every text and data output speaks of the rig
//! itself, with no NaN, no "n/a" and no paper reference (those are the
//! Table 1 robot's alone).

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_cablespace");
const RIGS: [&str; 2] = ["assets/rigs/rectangle-60x40.toml", "assets/rigs/stadium-130x90.toml"];
/// How each rig's figures name it.
const NAMES: [&[&str]; 2] = [&["60 × 40 m"], &["Example Stadium"]];

fn run(args: &[&str], ok_codes: &[i32]) -> String {
    let o = Command::new(BIN).current_dir(env!("CARGO_MANIFEST_DIR")).args(args).env("NODEVICE_SELECT", "1").output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(ok_codes.contains(&o.status.code().unwrap_or(-1)), "{args:?}: {stderr}");
    String::from_utf8_lossy(&o.stdout).to_string()
}

fn assert_own(what: &str, text: &str) {
    for bad in ["NaN", "nan", "n/a", "paper"] {
        assert!(!text.contains(bad), "{what} says `{bad}`:\n{text}");
    }
}

/// The title a figure carries in its PNG metadata (`Title` and
/// `Description`, the lines drawn at its top).
fn png_title(path: &Path) -> String {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let reader = decoder.read_info().unwrap();
    let chunks = &reader.info().utf8_text;
    let get = |key: &str| chunks.iter().find(|c| c.keyword == key).map(|c| c.get_text().unwrap()).unwrap_or_default();
    format!("{}\n{}", get("Title"), get("Description"))
}

/// Every data file and every figure's title of `dir` speaks of the rig:
/// no NaN, n/a or paper; each title names the rig by one of `names`.
fn check_dir(dir: &Path, names: &[&str]) {
    let mut figures = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        match p.extension().and_then(|e| e.to_str()) {
            Some("json" | "csv") => {
                let text = std::fs::read_to_string(&p).unwrap();
                // JSON null stands for "none" (e.g. no footprint side), never NaN.
                assert_own(&p.display().to_string(), &text);
            }
            Some("png") => {
                let title = png_title(&p);
                assert!(title.trim().len() > 10, "{}: no title", p.display());
                assert_own(&p.display().to_string(), &title);
                assert!(names.iter().any(|n| title.contains(n)), "{}: the title does not name the rig ({names:?}):\n{title}", p.display());
                figures += 1;
            }
            _ => {}
        }
    }
    assert!(figures > 0 || !dir.join("summary.json").exists(), "{}: no figures", dir.display());
}

#[test]
fn the_rectangle_shorthand_is_the_rig_its_pulleys_give() {
    let from_sides = cablespace::config::load(cablespace::config::Source::File(Path::new(&format!("{}/{}", env!("CARGO_MANIFEST_DIR"), RIGS[0]))), &[]).unwrap();
    let pulleys = from_sides.robot.four_pulleys().unwrap().map(|p| p.to_array());
    assert_eq!(pulleys, [[30.0, 20.0, 25.0], [-30.0, 20.0, 25.0], [-30.0, -20.0, 25.0], [30.0, -20.0, 25.0]]);
    // The same rig given by its pulleys: the same workspace, node for node.
    let text = format!(
        "[robot]\npulleys = {pulleys:?}\nmass = 40\ntension_min = 20\ntension_max = 3000\n[motion]\nacceleration = 2.5\n[grid]\nspacing = 2\n"
    );
    let by_points = cablespace::config::load(cablespace::config::Source::Text { name: "points", text: &text }, &[]).unwrap();
    let coarse = from_sides.with_ground_grid(2.0).unwrap();
    let a = cablespace::backend::cpu::evaluate(&coarse, &cablespace::progress::Silent).unwrap();
    let b = cablespace::backend::cpu::evaluate(&by_points.with_ground_grid(2.0).unwrap(), &cablespace::progress::Silent).unwrap();
    assert_eq!(a.data, b.data);
    assert!(a.data.iter().any(|&m| m & 0x7e == 0x7e));
}

#[test]
fn the_shipped_rigs_speak_of_themselves_in_every_output() {
    let tmp = tempfile::tempdir().unwrap();
    for (n, rig) in RIGS.iter().enumerate() {
        let dir = |name: &str| tmp.path().join(format!("{n}-{name}"));
        let d = dir("run");
        let out = run(&["run", "-c", rig, "--set", "grid.spacing=2", "--footprint-spacing", "1", "--out", d.to_str().unwrap()], &[0]);
        assert_own(&format!("{rig}: run"), &out);
        check_dir(&d, NAMES[n]);
        let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
        assert!(summary["counts"]["dynamic"].as_u64().unwrap() > 0, "{rig}: no dynamic workspace");
        let sweep: Vec<String> = std::fs::read_to_string(d.join("footprint_sweep.csv")).unwrap().lines().map(String::from).collect();
        let top: f64 = sweep.last().unwrap().split(',').next().unwrap().parse().unwrap();
        let own_h = cablespace::config::load(cablespace::config::Source::File(&Path::new(env!("CARGO_MANIFEST_DIR")).join(rig)), &[]).unwrap().rig.mast_height();
        assert_eq!(top, own_h, "{rig}: the sweep ends at the rig's own mast height");
        // Coverage at the rig's working heights (the site's, else 0, H/3, 2H/3).
        let scenario = cablespace::config::load(cablespace::config::Source::File(&Path::new(env!("CARGO_MANIFEST_DIR")).join(rig)), &[]).unwrap();
        let coverage: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("coverage.json")).unwrap()).unwrap();
        let zs: Vec<f64> = coverage["rows"].as_array().unwrap().iter().map(|r| r["z_m"].as_f64().unwrap()).collect();
        assert_eq!(zs, cablespace::sections::coverage::heights_for(&scenario, None).unwrap(), "{rig}");
        assert_eq!(scenario.site.pitch.is_some(), coverage["rows"][0]["dynamic"]["pitch_covered_percent"].is_number(), "{rig}: the pitch's share when there is a pitch");
        let d = dir("sections");
        assert_own(&format!("{rig}: sections"), &run(&["sections", "-c", rig, "--set", "grid.spacing=2", "--footprint-spacing", "1", "--out", d.to_str().unwrap()], &[0]));
        check_dir(&d, NAMES[n]);
        let d = dir("coverage");
        assert_own(&format!("{rig}: coverage"), &run(&["coverage", "-c", rig, "--spacing", "1", "--out", d.to_str().unwrap()], &[0]));
        check_dir(&d, NAMES[n]);
        let d = dir("sweep");
        assert_own(&format!("{rig}: footprint-sweep"), &run(&["footprint-sweep", "-c", rig, "--spacing", "1", "--out", d.to_str().unwrap()], &[0]));
        check_dir(&d, NAMES[n]);
        assert_own(&format!("{rig}: min-mast-height"), &run(&["min-mast-height", "-c", rig, "--footprint-side", "30", "--heights", "5:40", "--step", "0.5"], &[0, 1]));
        // A dolly move across the rig at 10 m.
        let path = tmp.path().join(format!("{n}-move.csv"));
        let mut csv = String::from("t,x,y,z\n");
        for i in 0..=200 {
            let t = i as f64 * 0.04;
            let s = t / 8.0;
            csv += &format!("{t:.2},{:.6},0,10\n", -10.0 + 20.0 * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5)));
        }
        std::fs::write(&path, csv).unwrap();
        let d = dir("path");
        assert_own(&format!("{rig}: check-path"), &run(&["check-path", path.to_str().unwrap(), "-c", rig, "--out", d.to_str().unwrap()], &[0, 1]));
        check_dir(&d, NAMES[n]);
    }
}
