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
        // A short row is named by its own line, not the one after it.
        ("t,x,y,z\n0,0,0,5\n0.5,0,0\n1,0,0,5\n".into(), vec!["line 3: 3 fields where the header and the rows above have 4"]),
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

/// An RGB image read back from a PNG the command wrote.
struct Png {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Png {
    fn read(path: &Path) -> Png {
        let img = image::ImageReader::open(path).unwrap().decode().unwrap().to_rgb8();
        Png { width: img.width(), height: img.height(), rgb: img.into_raw() }
    }

    fn at(&self, x: u32, y: u32) -> [u8; 3] {
        let o = ((y * self.width + x) * 3) as usize;
        [self.rgb[o], self.rgb[o + 1], self.rgb[o + 2]]
    }

    fn dark(&self, x: u32, y: u32) -> bool {
        self.at(x, y).iter().all(|&c| c < 90)
    }
}

/// The plotting area of a map figure, found from its axes alone: the
/// y-axis is the longest vertical run of dark pixels, the x-axis the
/// longest horizontal one; the plot lies right of the one and above the
/// other, as long as they are. Returns (left, top, width, height), px.
fn plot_area(png: &Png) -> (u32, u32, u32, u32) {
    let longest = |n: u32, m: u32, dark: &dyn Fn(u32, u32) -> bool| {
        // (length, line, last index of the run) over lines 0..n of length m.
        let mut best = (0, 0, 0);
        for line in 0..n {
            let mut run = 0;
            for k in 0..m {
                run = if dark(line, k) { run + 1 } else { 0 };
                if run > best.0 {
                    best = (run, line, k);
                }
            }
        }
        best
    };
    let (vlen, vx, vend) = longest(png.width, png.height, &|x, y| png.dark(x, y));
    let (hlen, hy, hend) = longest(png.height, png.width, &|y, x| png.dark(x, y));
    // The axes meet at the plot's lower-left corner, just outside it.
    let (left, top) = (vx + 1, vend + 1 - vlen);
    assert!(hend + 1 - hlen == left && hy == vend + 1, "axes do not meet: x-axis row {hy} from column {}, y-axis column {vx} to row {vend}", hend + 1 - hlen);
    (left, top, hlen, vlen)
}

/// Where the figure shows world (x, y): through the plot's extent onto the
/// plotting area found from the axes.
fn figure_pixel(plan: &cablespace::report::PathPlan, area: (u32, u32, u32, u32), x: f64, y: f64) -> (f64, f64) {
    let (left, top, w, h) = area;
    let (xr, yr) = (&plan.axes.x, &plan.axes.y);
    (left as f64 + (x - xr.start) / (xr.end - xr.start) * w as f64, top as f64 + (yr.end - y) / (yr.end - yr.start) * h as f64)
}

fn rgb(c: [u8; 4]) -> [u8; 3] {
    [c[0], c[1], c[2]]
}

/// Writes `text` as a move, runs check-path, and returns the report, the
/// plan view the library makes of it, path_plan.png and its plotting area.
fn plan_of(dir: &Path, name: &str, text: &str, code: i32) -> (cablespace::trajectory::PathReport, cablespace::report::PathPlan, Png, (u32, u32, u32, u32), String) {
    let path = dir.join(format!("{name}.csv"));
    std::fs::write(&path, text).unwrap();
    let out = dir.join(name);
    let o = cablespace().arg("check-path").arg(&path).arg("--out").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(code), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout).to_string();
    let scenario = cablespace::config::load(cablespace::config::Source::Default, &[]).unwrap();
    let report = cablespace::trajectory::check(&scenario.robot, &Trajectory::read_csv(&path).unwrap());
    let plan = cablespace::report::PathPlan::new(&scenario, &report);
    let png = Png::read(&out.join("path_plan.png"));
    let area = plot_area(&png);
    assert_eq!((area.2, area.3), (plan.axes.width, plan.axes.height), "the plotting area is the raster, pixel for pixel");
    (report, plan, png, area, stdout)
}

/// path_plan.png: a move that leaves the workspace is drawn where it is —
/// red exactly around its infeasible samples, the move's colour elsewhere,
/// the start ring and end square at its ends — over the section at its
/// height, with the axes' ticks where their values are.
#[test]
fn check_path_plan_view_draws_the_move_where_it_is() {
    let dir = tempfile::tempdir().unwrap();
    // An open "U" (not symmetric in x or y, so a flipped axis shows) at z = 6 m leaving Table 1's 50 m rig on the +x side
    // (pulleys at x = 25 m, the move out to x = 32 m) and coming back,
    // hovering accelerations (0) so that only the position decides.
    let mut corners: Vec<(f64, f64)> = vec![(-15.0, -14.0), (32.0, -14.0), (32.0, 9.0), (-5.0, 9.0)];
    let mut text = String::from("t,x,y,z,ax,ay,az\n");
    let mut t = 0;
    for w in corners.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        let n = ((x1 - x0).hypot(y1 - y0) / 0.2).round() as usize;
        for k in 0..n {
            let s = k as f64 / n as f64;
            text += &format!("{},{},{},6,0,0,0\n", t as f64 / 10.0, x0 + s * (x1 - x0), y0 + s * (y1 - y0));
            t += 1;
        }
    }
    let (xe, ye) = corners.pop().unwrap();
    text += &format!("{},{xe},{ye},6,0,0,0\n", t as f64 / 10.0);
    let (report, plan, png, area, stdout) = plan_of(dir.path(), "out_and_back", &text, 1);
    assert!(stdout.contains("path_plan.png"), "{stdout}");
    assert!(plan.section.is_some() && plan.clipped_samples == 0, "{}", plan.describe());
    assert!(plan.axes.x.end >= 32.0, "the plot widens to the move: {:?}", plan.axes.x);
    assert!(report.feasible_samples > 10 && report.feasible_samples + 10 < report.samples, "{} of {}", report.feasible_samples, report.samples);
    let (red, orange, start, end) = (rgb(cablespace::report::PathPlan::INFEASIBLE), rgb(cablespace::report::PathPlan::FEASIBLE), rgb(cablespace::report::PathPlan::START), rgb(cablespace::report::PathPlan::END));
    let px: Vec<(f64, f64)> = report.checks.iter().map(|c| figure_pixel(&plan, area, c.position_m[0], c.position_m[1])).collect();
    let (first, last) = (px[0], *px.last().unwrap());
    let dist = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1);
    let at = |p: (f64, f64)| png.at(p.0 as u32, p.1 as u32);
    let near_ends = |p: (f64, f64)| dist(p, first) < 12.0 || dist(p, last) < 12.0;
    for (c, p) in report.checks.iter().zip(&px) {
        if near_ends(*p) {
            continue;
        }
        let nearest_other = report.checks.iter().zip(&px).filter(|(d, _)| d.feasible != c.feasible).map(|(_, q)| dist(*p, *q)).fold(f64::INFINITY, f64::min);
        if c.feasible && nearest_other > 5.0 {
            assert_eq!(at(*p), orange, "feasible sample {} at ({:.2}, {:.2}) m, pixel {p:?}", c.index, c.position_m[0], c.position_m[1]);
        } else if !c.feasible {
            assert_eq!(at(*p), red, "infeasible sample {} at ({:.2}, {:.2}) m, pixel {p:?}", c.index, c.position_m[0], c.position_m[1]);
        }
    }
    // Every red pixel is near an infeasible sample (within the line's and
    // the dot's width, or half a segment).
    let (left, top, w, h) = area;
    let mut reds = 0;
    for y in top..top + h {
        for x in left..left + w {
            if png.at(x, y) == red {
                reds += 1;
                let p = (x as f64 + 0.5, y as f64 + 0.5);
                let d = report.checks.iter().zip(&px).filter(|(c, _)| !c.feasible).map(|(_, q)| dist(p, *q)).fold(f64::INFINITY, f64::min);
                assert!(d <= 4.0, "red pixel ({x}, {y}) is {d:.1} px from any infeasible sample");
            }
        }
    }
    assert!(reds > 50, "{reds} red pixels");
    // The infeasible samples are where the section shows no workspace: just
    // outside them (off the line) the background is not the dynamic blue.
    let blue = rgb(cablespace::report::PathPlan::DYNAMIC);
    let outside = report.checks.iter().zip(&px).filter(|(c, _)| !c.feasible).map(|(_, p)| at((p.0, p.1 + 8.0))).filter(|c| *c == blue).count();
    assert_eq!(outside, 0, "infeasible samples drawn over the dynamic workspace");
    // Start ring and end square: their colour around the ends, on the ring.
    for (p, color, r) in [(first, start, 4.7), (last, end, 8.4)] {
        for (dx, dy) in [(r, 0.0), (-r, 0.0), (0.0, r), (0.0, -r)] {
            assert_eq!(at((p.0 + dx, p.1 + dy)), color, "marker around {p:?}");
        }
    }
    // The x-axis ticks sit at whole metres of the plot's extent (5 m steps
    // here): the figure's scale is the raster's.
    let below = top + h + 3;
    let ticks: Vec<u32> = (left..left + w).filter(|&x| png.dark(x, below) && !png.dark(x.saturating_sub(1), below)).collect();
    assert!(ticks.len() >= 5, "{ticks:?}");
    for tx in ticks {
        let v = plan.axes.x.start + (tx as f64 + 0.5 - left as f64) / w as f64 * (plan.axes.x.end - plan.axes.x.start);
        let m_per_px = (plan.axes.x.end - plan.axes.x.start) / w as f64;
        assert!((v - (v / 5.0).round() * 5.0).abs() <= 1.5 * m_per_px, "tick at column {tx} reads x = {v:.3} m");
    }
}

/// A feasible move has no red in its plan view, and the start and end
/// markers of a closed loop both show.
#[test]
fn check_path_plan_view_of_a_feasible_move_has_no_red() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/paths/orbit.csv")).unwrap();
    let (report, plan, png, area, _) = plan_of(dir.path(), "orbit", &text, 0);
    assert_eq!(report.feasible_samples, report.samples);
    assert_eq!(plan.z_m, 6.0);
    let (left, top, w, h) = area;
    let count = |c: [u8; 4]| (top..top + h).flat_map(|y| (left..left + w).map(move |x| (x, y))).filter(|&(x, y)| png.at(x, y) == rgb(c)).count();
    assert_eq!(count(cablespace::report::PathPlan::INFEASIBLE), 0);
    assert!(count(cablespace::report::PathPlan::FEASIBLE) > 500);
    assert!(count(cablespace::report::PathPlan::START) > 20 && count(cablespace::report::PathPlan::END) > 20);
}
