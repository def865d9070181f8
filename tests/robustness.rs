//! Inputs and situations a careful user (or a fuzzer) meets at the edges:
//! a full standard output or error, an interrupted or blocked comparison,
//! densities and loads from 10⁻³⁰⁰ to 10³⁰⁰, a cable right below its
//! pulley, poses below the ground, malformed model files and results
//! directories. Each is either refused with exit 2 and a message naming
//! what to change, with nothing committed, or answered right (checked
//! against an independent computation where there is an answer).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use serde_json::Value;

mod common;
use common::margin_by_faces;

const BIN: &str = env!("CARGO_BIN_EXE_cablespace");

fn command(args: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.args(args).env("NODEVICE_SELECT", "1").env_remove("CABLESPACE_MEMORY_LIMIT").env_remove("WGPU_BACKEND").current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn cablespace(args: &[&str]) -> Output {
    command(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).to_string()
}

/// Exit 2, no panic, and every needle in the message.
fn refused(o: &Output, what: &str, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{what}: exit {:?}: {e}", o.status.code());
    assert!(!e.contains("panicked"), "{what}: {e}");
    for n in needles {
        assert!(e.contains(n), "{what}: the message lacks `{n}`: {e}");
    }
}

fn ok(o: &Output, what: &str) {
    assert!(o.status.success(), "{what}: exit {:?}: {}", o.status.code(), stderr(o));
}

/// Every file under `dir` (relative path → bytes).
fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for e in entries {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.insert(p.strip_prefix(root).unwrap().to_path_buf(), std::fs::read(&p).unwrap());
            }
        }
    }
    walk(dir, dir, &mut out);
    out
}

fn json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

fn write(path: &Path, text: &str) -> String {
    std::fs::write(path, text).unwrap();
    path.display().to_string()
}

/// Table 1 at a coarse grid, as a file (the spacing is the test's speed).
fn table1_at(dir: &Path, name: &str, extra: &str) -> String {
    let table1 = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/table1.toml")).unwrap();
    let text = table1.replace("spacing = 0.5", "spacing = 2.0");
    assert!(text.contains("spacing = 2.0"), "assets/table1.toml no longer sets grid.spacing = 0.5");
    write(&dir.join(name), &format!("{text}\n{extra}"))
}

fn counts(dir: &Path) -> (u64, u64) {
    let s = json(&dir.join("summary.json"));
    (s["counts"]["static"].as_u64().unwrap(), s["counts"]["dynamic"].as_u64().unwrap())
}

// ---------------------------------------------------------------------------
// Full standard output and standard error, for every command.
// ---------------------------------------------------------------------------

/// One invocation of each command, writing into `out` where it writes a
/// directory (or file), with its marker.
fn every_command(dir: &Path, out: &Path) -> Vec<(&'static str, Vec<String>)> {
    let o = out.display().to_string();
    let results = dir.join("results");
    let config = table1_at(dir, "rig.toml", "");
    let study = write(&dir.join("study.toml"), "[study]\nname = \"s\"\n[base]\nset = { \"grid.spacing\" = 2.0 }\n[sweep]\n\"robot.mass\" = [20, 30]\n");
    let path = write(&dir.join("move.csv"), "t,x,y,z\n0,0,0,5\n1,1,0,5\n2,2,0,5\n");
    let s = |v: &[&str]| v.iter().map(|a| a.to_string()).collect::<Vec<_>>();
    let r = results.display().to_string();
    let shards = dir.join("shards").display().to_string();
    vec![
        ("run", s(&["run", "-c", &config, "--footprint-spacing", "1", "--out", &o])),
        ("volume", s(&["volume", "-c", &config, "--out", &o])),
        ("sections", s(&["sections", "-c", &config, "--footprint-spacing", "1", "--out", &o])),
        ("coverage", s(&["coverage", "-c", &config, "--spacing", "1", "--out", &o])),
        ("sag", s(&["sag", "-c", &config, "--densities", "0,0.05", "--footprint-spacing", "2", "--out", &o])),
        ("footprint-sweep", s(&["footprint-sweep", "-c", &config, "--heights", "10,15", "--spacing", "1", "--out", &o])),
        ("report", s(&["report", &r])),
        ("compare", s(&["compare", &r, &r, "--names", "a,b", "--out", &o])),
        ("compare configs", s(&["compare", &config, &config, "--names", "a,b", "--out", &o])),
        ("tensions", s(&["tensions", "--at", "0,0,5"])),
        ("config", s(&["config"])),
        ("info", s(&["info"])),
        ("bench", s(&["bench", "--sizes", "1e3", "--backend", "cpu", "--repeat", "1"])),
        ("batch", s(&["batch", &study, "--out", &o])),
        ("merge", s(&["merge", &shards, "--out", &o])),
        ("import", s(&["import", "assets/import/spidercam.wcrfx", "--tension-min", "10", "--tension-max", "980", "-o", &format!("{o}.toml")])),
        ("check-path", s(&["check-path", &path, "-c", &config, "--out", &o])),
        ("min-mast-height", s(&["min-mast-height", "--footprint-side", "30", "--heights", "5:15", "--step", "2", "--tolerance", "0.1"])),
        ("design", s(&["design", "--target=-5:5,-5:5,0:4", "--vary", "robot.mass", "--set", "grid.spacing=2"])),
    ]
}

/// Every command with standard output on /dev/full, then with standard
/// error on it: exit 2 and nothing committed, where the command has
/// something to say there (a command that says nothing on standard error
/// in a normal run succeeds with stderr full, and writes what it writes
/// normally).
#[test]
fn every_command_into_a_full_device_exits_2_and_commits_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    ok(&cablespace(&["volume", "--backend", "cpu", "--set", "grid.spacing=2", "--out", results.to_str().unwrap(), "-q"]), "results for report and compare");
    let shards = dir.path().join("shards");
    let study = write(&dir.path().join("shard-study.toml"), "[study]\nname = \"m\"\n[base]\nset = { \"grid.spacing\" = 2.0 }\n[sweep]\n\"robot.mass\" = [20, 30]\n");
    ok(&cablespace(&["batch", &study, "--backend", "cpu", "-q", "--out", shards.to_str().unwrap()]), "a batch to merge");
    let results_without_page = || {
        let mut t = tree(&results);
        t.remove(Path::new("report.html"));
        t
    };
    let before_results = results_without_page();
    let before_shards = tree(&shards);
    let full = || std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    let mut said = Vec::new();
    for stream in ["stdout", "stderr"] {
        for (name, args) in every_command(dir.path(), &dir.path().join(format!("{stream}-out"))) {
            let out = dir.path().join(format!("{stream}-out"));
            let _ = std::fs::remove_dir_all(&out);
            let _ = std::fs::remove_file(format!("{}.toml", out.display()));
            let argv: Vec<&str> = args.iter().map(String::as_str).collect();
            // A normal run first: what it prints, and on which stream.
            let normal = command(&argv).stdin(Stdio::null()).output().unwrap();
            assert!(normal.status.code() == Some(0), "{name}: {}", stderr(&normal));
            let _ = std::fs::remove_dir_all(&out);
            let _ = std::fs::remove_file(format!("{}.toml", out.display()));
            let mut c = command(&argv);
            c.stdin(Stdio::null());
            if stream == "stdout" {
                c.stdout(full()).stderr(Stdio::null());
            } else {
                c.stderr(full()).stdout(Stdio::null());
            }
            // `report` writes into the results it reads: its page must not appear.
            let _ = std::fs::remove_file(results.join("report.html"));
            let status = c.status().unwrap();
            let speaks = if stream == "stdout" { !normal.stdout.is_empty() } else { !normal.stderr.is_empty() };
            let left = out.exists() || Path::new(&format!("{}.toml", out.display())).exists() || (name == "report" && results.join("report.html").exists());
            if speaks {
                assert_eq!(status.code(), Some(2), "{name} with {stream} on /dev/full");
                assert!(!left, "{name} with {stream} on /dev/full left {}", out.display());
            } else {
                assert_eq!(status.code(), Some(0), "{name} says nothing on {stream}, so a full {stream} is no failure");
            }
            said.push(format!("{name} {stream}: {}", status.code().unwrap_or(-1)));
            assert_eq!(results_without_page(), before_results, "{name} changed the results it read");
            assert_eq!(tree(&shards), before_shards, "{name} changed the batch it read");
        }
    }
    println!("{}", said.join("; "));
}

// ---------------------------------------------------------------------------
// compare: one transaction.
// ---------------------------------------------------------------------------

#[test]
fn a_compare_that_fails_or_is_interrupted_leaves_its_directory_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let a = table1_at(dir.path(), "a.toml", "");
    let b = table1_at(dir.path(), "b.toml", "");
    let b_text = std::fs::read_to_string(&b).unwrap().replace("mast_height = 15", "mast_height = 17");
    std::fs::write(&b, b_text).unwrap();
    let out = dir.path().join("D");
    let o = out.to_str().unwrap();
    ok(&cablespace(&["compare", &a, &b, "--backend", "cpu", "--out", o, "-q"]), "first compare");
    let first = tree(&out);
    assert!(first.contains_key(Path::new("compare.json")) && first.contains_key(Path::new("a/summary.json")) && first.contains_key(Path::new("b/summary.json")));

    // A changed a.toml, and a directory in the way of one of B's files: the
    // run of A must not land either.
    let a_text = std::fs::read_to_string(&a).unwrap().replace("mass = 26.5", "mass = 30");
    std::fs::write(&a, a_text).unwrap();
    std::fs::remove_file(out.join("b/winch.png")).unwrap();
    std::fs::create_dir_all(out.join("b/winch.png/blocker")).unwrap();
    let blocked = tree(&out);
    let e = cablespace(&["compare", &a, &b, "--backend", "cpu", "--out", o, "-q"]);
    refused(&e, "compare blocked", &["winch.png"]);
    assert_eq!(tree(&out), blocked, "a failed compare changed its directory");
    std::fs::remove_dir_all(out.join("b/winch.png")).unwrap();
    std::fs::write(out.join("b/winch.png"), &first[Path::new("b/winch.png")]).unwrap();
    assert_eq!(tree(&out), first);

    // Interrupted at random times while the two runs and the comparison
    // stage: exit 130 leaves D exactly as it was; a compare that finished
    // first left a consistent D (its compare.json describes its a/).
    let mut outcomes = BTreeMap::<&str, usize>::new();
    let mut rng_state = 0x2545_f491_u64;
    for _ in 0..12 {
        rng_state ^= rng_state << 13;
        rng_state ^= rng_state >> 7;
        rng_state ^= rng_state << 17;
        let delay = std::time::Duration::from_millis(200 + rng_state % 2500);
        let before = tree(&out);
        let child = command(&["compare", &a, &b, "--backend", "cpu", "--out", o, "-q"]).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
        std::thread::sleep(delay);
        // SAFETY: kill(2) on our own child's pid.
        unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
        let done = child.wait_with_output().unwrap();
        match done.status.code() {
            Some(130) => {
                *outcomes.entry("interrupted").or_default() += 1;
                assert_eq!(tree(&out), before, "an interrupted compare (after {delay:?}) changed its directory");
            }
            Some(0) => {
                *outcomes.entry("finished").or_default() += 1;
                let c = json(&out.join("compare.json"));
                let a_summary = json(&out.join("a/summary.json"));
                assert_eq!(c["a"]["dynamic_nodes"], a_summary["counts"]["dynamic"]);
            }
            other => panic!("compare interrupted after {delay:?}: exit {other:?}: {}", stderr(&done)),
        }
        assert!(!tree(&out).keys().any(|k| k.to_string_lossy().ends_with(".tmp")), "a temporary file was left");
    }
    println!("compare interrupts: {outcomes:?}");
    assert!(outcomes.get("interrupted").copied().unwrap_or(0) >= 4, "too few compares were interrupted mid-way: {outcomes:?}");
}

/// Interrupt `args` (which write `dir`, already holding a finished run that
/// took `duration`) at `trials` random times within that duration: an
/// interrupted run (exit 130) leaves `dir` byte for byte as it was, a
/// finished one leaves no temporary file.
fn interrupt_leaves_the_directory(name: &str, args: &[&str], dir: &Path, duration: std::time::Duration, trials: usize, seed: u64) -> BTreeMap<&'static str, usize> {
    let mut outcomes = BTreeMap::<&'static str, usize>::new();
    let mut state = seed;
    for _ in 0..trials {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        // Between 5 % and 95 % of a whole run: most trials land mid-way
        // however fast the job has become.
        let delay = duration.mul_f64(0.05 + 0.9 * (state % 1000) as f64 / 1000.0);
        let before = tree(dir);
        let child = command(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
        std::thread::sleep(delay);
        // SAFETY: kill(2) on our own child's pid.
        unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
        let done = child.wait_with_output().unwrap();
        match done.status.code() {
            Some(130) => {
                *outcomes.entry("interrupted").or_default() += 1;
                assert_eq!(tree(dir), before, "{name} interrupted after {delay:?} changed its directory");
            }
            Some(0) => *outcomes.entry("finished").or_default() += 1,
            other => panic!("{name} interrupted after {delay:?}: exit {other:?}: {}", stderr(&done)),
        }
        assert!(!tree(dir).keys().any(|k| k.to_string_lossy().ends_with(".tmp")), "{name}: a temporary file was left");
    }
    outcomes
}

#[test]
fn an_interrupted_run_or_sag_leaves_the_previous_results_as_they_were() {
    let dir = tempfile::tempdir().unwrap();
    let rig = table1_at(dir.path(), "rig.toml", "[cables]\nlinear_density = 0.05\n");
    for (name, extra, seed) in [("run", vec!["run", "--footprint-spacing", "1"], 0x9e37_79b9_u64), ("sag", vec!["sag", "--densities", "0,0.05,0.1", "--footprint-spacing", "2"], 0x85eb_ca6b)] {
        let out = dir.path().join(name);
        let o = out.to_str().unwrap();
        let mut args = extra.clone();
        args.extend(["-c", rig.as_str(), "--backend", "cpu", "-q", "--out", o]);
        let started = std::time::Instant::now();
        ok(&cablespace(&args), name);
        let outcomes = interrupt_leaves_the_directory(name, &args, &out, started.elapsed(), 8, seed);
        println!("{name} interrupts: {outcomes:?}");
        assert!(outcomes.get("interrupted").copied().unwrap_or(0) >= 3, "{name}: too few interrupted mid-way: {outcomes:?}");
    }
}

/// Names are labels: any text on one line, while the directories of the
/// runs get safe names.
#[test]
fn compare_names_are_labels_and_the_run_directories_get_safe_names() {
    let dir = tempfile::tempdir().unwrap();
    let a = table1_at(dir.path(), "a.toml", "");
    let b = table1_at(dir.path(), "b.toml", "[cables]\nlinear_density = 0.09\n");
    let out = dir.path().join("D");
    let o = cablespace(&["compare", &a, &b, "--backend", "cpu", "--names", "straight,heavy 0.09 kg/m", "--out", out.to_str().unwrap()]);
    ok(&o, "compare with a slash in a name");
    assert!(stdout(&o).contains("heavy 0.09 kg/m:"), "{}", stdout(&o));
    assert!(out.join("heavy_0.09_kg_m/summary.json").is_file() && out.join("straight/summary.json").is_file());
    assert_eq!(json(&out.join("compare.json"))["b"]["name"], "heavy 0.09 kg/m");
    let same = cablespace(&["compare", &a, &b, "--names", "x,x", "--out", out.to_str().unwrap()]);
    refused(&same, "two equal names", &["--names"]);
}

// ---------------------------------------------------------------------------
// Heavy cables: light ones, a cable right below its pulley, the ground.
// ---------------------------------------------------------------------------

/// Below 10⁻⁵ N/m of cable the model refuses (naming the key); at the
/// lightest it accepts, the bitmask is the straight cables' (an independent
/// computation: the straight λ-interval code), on the CPU and the GPU alike.
#[test]
fn vanishing_densities_are_refused_below_the_stated_floor_and_straight_above_it() {
    let dir = tempfile::tempdir().unwrap();
    for rho in ["1e-300", "1e-155", "1e-38", "1e-20", "1e-7", "1e-6"] {
        for backend in ["cpu", "gpu"] {
            let o = cablespace(&["volume", "--backend", backend, "--set", "grid.spacing=2", "--set", &format!("cables.linear_density={rho}"), "--out", dir.path().join("never").to_str().unwrap()]);
            refused(&o, rho, &["cables.linear_density", "below the 1e-5 N/m", "set cables.linear_density = 0"]);
            assert!(!dir.path().join("never").exists());
        }
    }
    let straight = dir.path().join("straight");
    ok(&cablespace(&["volume", "--backend", "cpu", "--set", "grid.spacing=2", "--out", straight.to_str().unwrap(), "-q"]), "straight");
    for backend in ["cpu", "gpu"] {
        let light = dir.path().join(format!("light-{backend}"));
        ok(&cablespace(&["volume", "--backend", backend, "--set", "grid.spacing=2", "--set", "cables.linear_density=1.1e-6", "--out", light.to_str().unwrap(), "-q"]), backend);
        assert_eq!(counts(&light), counts(&straight), "{backend}: the lightest heavy cable is not the straight workspace");
        assert_eq!(std::fs::read(light.join("workspace.npy")).unwrap(), std::fs::read(straight.join("workspace.npy")).unwrap(), "{backend}");
    }
    // Gravity makes the weight: light enough cables under a weak gravity are refused too.
    let o = cablespace(&["tensions", "--at", "0,0,5", "--set", "cables.linear_density=0.05", "--set", "robot.gravity=1e-300"]);
    refused(&o, "weak gravity", &["robot.gravity"]);
}

/// Heavy cables on a rig whose first pulley stands right above the pose:
/// the tension distribution is continuous as the pose moves off the
/// vertical (it once jumped from 166 to 17 to 240 N), it balances the
/// load (checked here from the reported forces), and a vertical cable has
/// no sag.
#[test]
fn a_cable_right_below_its_pulley_is_the_limit_of_the_cables_beside_it() {
    let dir = tempfile::tempdir().unwrap();
    let rig = write(
        &dir.path().join("v.toml"),
        "[robot]\npulleys = [[0,0,20],[20,0,10],[-10,17,10],[-10,-17,10]]\nmass = 26.5\ntension_min = 10\ntension_max = 980\n[motion]\nacceleration = 2\n[cables]\nlinear_density = 0.05\n",
    );
    let pulleys: [[f64; 3]; 4] = [[0.0, 0.0, 20.0], [20.0, 0.0, 10.0], [-10.0, 17.0, 10.0], [-10.0, -17.0, 10.0]];
    let mut by_x = Vec::new();
    for x in [0.0f64, 1e-9, 1e-6, 1e-4, 1e-3] {
        let at = format!("{x},0,5");
        let o = cablespace(&["tensions", "-c", &rig, "--at", &at, "--json"]);
        ok(&o, &at);
        let r: Value = serde_json::from_slice(&o.stdout).unwrap();
        let mut cases = Vec::new();
        for case in r["cases"].as_array().unwrap() {
            assert_eq!(case["feasible"], true, "{at} {}", case["case"]);
            let cables = case["cables"].as_array().unwrap();
            // The forces on the platform balance the required force: each
            // cable pulls H toward its pulley horizontally and V upward.
            let f: Vec<f64> = case["required_force_n"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            let mut sum = [0.0f64; 3];
            for (k, c) in cables.iter().enumerate() {
                let (dx, dy) = (pulleys[k][0] - x, pulleys[k][1]);
                let d = (dx * dx + dy * dy).sqrt();
                let h = c["horizontal_N"].as_f64().unwrap();
                if d > 0.0 {
                    sum[0] += h * dx / d;
                    sum[1] += h * dy / d;
                }
                sum[2] += c["vertical_N"].as_f64().unwrap();
            }
            for a in 0..3 {
                assert!((sum[a] - f[a]).abs() < 1e-6 * 980.0, "{at} {}: forces sum to {sum:?}, not {f:?}", case["case"]);
            }
            if x <= 1e-6 {
                assert!(cables[0]["sag_m"].as_f64().unwrap() < 1e-6, "{at}: a vertical cable sags {}", cables[0]["sag_m"]);
            }
            cases.push(cables.iter().map(|c| c["tension_pulley_N"].as_f64().unwrap()).collect::<Vec<f64>>());
        }
        by_x.push((x, cases));
    }
    let (_, at_zero) = &by_x[0];
    for (x, cases) in &by_x[1..] {
        for (c, (got, want)) in cases.iter().zip(at_zero).enumerate() {
            for k in 0..4 {
                // The tensions move by about 15 N per metre off the vertical.
                assert!((got[k] - want[k]).abs() <= 0.05 + 30.0 * x, "x = {x}, case {c}, cable {}: {} N against {} N right below the pulley", k + 1, got[k], want[k]);
            }
        }
    }
}

#[test]
fn heavy_cables_keep_above_the_ground() {
    let o = cablespace(&["tensions", "--at", "0,0,-1", "--set", "cables.linear_density=0.05"]);
    refused(&o, "a pose below the ground", &["below the ground z = 0"]);
    let dir = tempfile::tempdir().unwrap();
    let rig = write(
        &dir.path().join("low.toml"),
        "[robot]\npulleys = [[25,25,-5],[-25,25,-5],[-25,-25,-5],[25,-25,-5]]\nmass = 26.5\ntension_min = 10\ntension_max = 980\n[motion]\nacceleration = 2\n[grid]\nspacing = 2\nz = [-10, -6]\n[cables]\nlinear_density = 0.05\n",
    );
    refused(&cablespace(&["volume", "-c", &rig, "--out", dir.path().join("never").to_str().unwrap()]), "pulleys below the ground", &["pulley 1", "not above the ground"]);
    let low_grid = write(&dir.path().join("low-grid.toml"), &std::fs::read_to_string(&rig).unwrap().replace(",-5]", ",15]"));
    refused(&cablespace(&["volume", "-c", &low_grid, "--out", dir.path().join("never").to_str().unwrap()]), "a grid below the ground", &["grid.z starts at -10 m", "below the ground"]);
    // Straight cables have no ground rule: the same rig is geometry only.
    let straight = rig.replace("low.toml", "low3.toml");
    write(Path::new(&straight), &std::fs::read_to_string(&rig).unwrap().replace("[cables]\nlinear_density = 0.05\n", ""));
    ok(&cablespace(&["volume", "-c", &straight, "-q", "--out", dir.path().join("straight").to_str().unwrap()]), "straight below the ground");
}

/// A density whose cables cannot hang anywhere on the grid is refused at
/// once by every command that would evaluate it.
#[test]
fn cables_too_heavy_to_hang_are_refused_up_front_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let never = dir.path().join("never");
    let n = never.to_str().unwrap();
    for args in [
        vec!["volume", "--set", "cables.linear_density=5", "--out", n],
        vec!["run", "--set", "cables.linear_density=5", "--out", n],
        vec!["sections", "--set", "cables.linear_density=5", "--out", n],
        vec!["coverage", "--set", "cables.linear_density=5", "--out", n],
        vec!["sag", "--density", "5", "--out", n],
    ] {
        let started = std::time::Instant::now();
        let o = cablespace(&args);
        refused(&o, &args.join(" "), &["cables.linear_density = 5 kg/m is too heavy", "1307 N > 980 N"]);
        // Refused before any evaluation (a run of it took 9 s).
        assert!(started.elapsed().as_secs_f64() < 3.0, "{args:?} took {:?} to refuse", started.elapsed());
        assert!(!never.exists());
    }
}

// ---------------------------------------------------------------------------
// design with heavy cables.
// ---------------------------------------------------------------------------

/// The margin design reports is the heavy cables' (what `tensions` says at
/// that node), and its binding sentence reads as one.
#[test]
fn design_with_heavy_cables_reports_their_margin() {
    let o = cablespace(&["design", "--target=-15:15,-15:15,0:4", "--vary", "robot.mass", "--set", "cables.linear_density=0.05", "--spacing", "2", "--json"]);
    ok(&o, "design");
    let d: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", stdout(&o)));
    let margin = &d["margin"];
    let node: Vec<f64> = margin["node"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let value = d["value"].as_f64().unwrap();
    let at = format!("{},{},{}", node[0], node[1], node[2]);
    let t = cablespace(&["tensions", "--at", &at, "--json", "--set", "cables.linear_density=0.05", "--set", &format!("robot.mass={value}")]);
    ok(&t, "tensions");
    let r: Value = serde_json::from_slice(&t.stdout).unwrap();
    let case = r["cases"].as_array().unwrap().iter().find(|c| c["case"] == margin["load_case"]).unwrap();
    let want = case["margin_n"].as_f64().unwrap();
    let got = margin["margin_n"].as_f64().unwrap();
    assert!((got - want).abs() < 1e-9 * 980.0, "design's margin {got} N, tensions' {want} N at {at}");
    // Straight cables would give tens of newtons here.
    assert!(got < 5.0, "{got}");
    let text = cablespace(&["design", "--target=-15:15,-15:15,0:4", "--vary", "robot.tension_max", "--set", "cables.linear_density=0.05", "--spacing", "2"]);
    let all = stdout(&text) + &stderr(&text);
    assert!(!all.contains("fails with at") && !all.contains("fails with"), "{all}");
}

// ---------------------------------------------------------------------------
// Empty workspaces, bounds on the physical inputs.
// ---------------------------------------------------------------------------

#[test]
fn an_empty_dynamic_workspace_is_said_once() {
    let dir = tempfile::tempdir().unwrap();
    let o = cablespace(&["run", "--backend", "cpu", "--set", "grid.spacing=2", "--set", "robot.gravity=0", "--footprint-spacing", "1", "--out", dir.path().join("g0").to_str().unwrap()]);
    ok(&o, "gravity 0");
    let text = stdout(&o);
    assert_eq!(text.matches("no dynamic workspace").count(), 2, "{text}");
    assert!(text.contains("no dynamic workspace: no node of the grid holds even the static load"), "{text}");
    assert!(text.contains("coverage at working heights: no dynamic workspace at z = "), "{text}");
    for bad in ["-inf", "inf m", "capped by ;", "(0 nodes)", "NaN"] {
        assert!(!text.contains(bad), "`{bad}` in {text}");
    }
}

/// Every physical input from 10⁻³⁰⁰ to 10³⁰⁰ (and its negative): refused
/// with exit 2 naming its key, or answered — and an answer is checked
/// against an independent calculation: the capacity margin of each load
/// case by the zonotope's faces written out here (straight cables), or
/// the straight cables' answer (vanishing densities).
#[test]
fn every_physical_input_across_600_decades_is_refused_naming_it_or_answered_right() {
    let pose = [3.0, -4.0, 6.0];
    let at = format!("{},{},{}", pose[0], pose[1], pose[2]);
    let exponents = [-300, -200, -100, -30, -10, -3, 0, 1, 3, 10, 30, 100, 200, 300];
    let keys: [(&str, &str); 10] = [
        ("robot.mass", "{v}"),
        ("robot.gravity", "{v}"),
        ("motion.acceleration", "{v}"),
        ("robot.external_force", "[0, 0, {v}]"),
        ("robot.tension_min", "{v}"),
        ("robot.tension_max", "{v}"),
        ("wind.speed", "{v}"),
        ("cables.linear_density", "{v}"),
        ("robot.mast_height", "{v}"),
        ("robot.mast_spacing", "{v}"),
    ];
    let (mut tried, mut refusals, mut answers) = (0, 0, 0);
    for (key, form) in keys {
        for e in exponents {
            for sign in [1.0, -1.0] {
                let v = sign * 10f64.powi(e);
                let value = form.replace("{v}", &format!("{v:e}"));
                let mut args = vec!["tensions".to_string(), "--json".into(), "--at".into(), at.clone(), "--set".into(), format!("{key}={value}")];
                if key == "wind.speed" {
                    args.extend(["--set".into(), "wind.drag_area=0.5".into()]);
                }
                if key == "robot.tension_min" {
                    // Below the rating, so that the key itself is tried.
                    args.extend(["--set".into(), "robot.tension_max=2e9".into()]);
                }
                let argv: Vec<&str> = args.iter().map(String::as_str).collect();
                let o = cablespace(&argv);
                tried += 1;
                let err = stderr(&o);
                assert!(!err.contains("panicked"), "{key} = {value}: {err}");
                match o.status.code() {
                    Some(2) => {
                        refusals += 1;
                        let leaf = key.rsplit('.').next().unwrap();
                        // A refusal names the key, or for a load the weight it makes.
                        let names = err.contains(key) || err.contains(leaf) || (key.starts_with("robot.") && err.contains("robot.mass"));
                        assert!(names, "{key} = {value} refused without naming it: {err}");
                        assert_eq!(err.trim_end().lines().filter(|l| l.starts_with("error")).count(), 1, "{err}");
                        // No 300-digit numbers in a message.
                        assert!(!err.split(|c: char| !c.is_ascii_digit()).any(|run| run.len() > 20), "{key} = {value}: {err}");
                    }
                    Some(0) => {
                        answers += 1;
                        let r: Value = serde_json::from_slice(&o.stdout).unwrap();
                        check_answer(key, v, &args, &r, pose);
                    }
                    other => panic!("{key} = {value}: exit {other:?}: {err}"),
                }
            }
        }
    }
    println!("physical inputs: {tried} tried, {refusals} refused naming their key, {answers} answered and checked");
    assert!(answers > 40 && refusals > 100, "{answers} answered, {refusals} refused");
}

/// An accepted input's pose report against an independent computation.
fn check_answer(key: &str, v: f64, args: &[String], r: &Value, pose: [f64; 3]) {
    if key == "cables.linear_density" && v > 0.0 {
        // Accepted densities are light (≥ 10⁻⁵ N/m) or real: the vanishing
        // ones must answer as straight cables do where those hold the
        // pose with room to spare.
        if v < 1e-4 {
            let straight = cablespace(&["tensions", "--json", "--at", &format!("{},{},{}", pose[0], pose[1], pose[2])]);
            let s: Value = serde_json::from_slice(&straight.stdout).unwrap();
            for (a, b) in r["cases"].as_array().unwrap().iter().zip(s["cases"].as_array().unwrap()) {
                assert_eq!(a["feasible"], b["feasible"], "{key} = {v:e}: {} differs from straight cables", a["case"]);
            }
        }
        return;
    }
    let cfg = cablespace(&["config"].iter().copied().chain(args.iter().skip(4).map(String::as_str)).collect::<Vec<_>>());
    let config: toml::Table = stdout(&cfg).parse().unwrap();
    let robot = config["robot"].as_table().unwrap();
    let f = |k: &str, d: f64| robot.get(k).and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64))).unwrap_or(d);
    if config.contains_key("wind") {
        // The wind's margins are checked against their own references in tests/wind.rs.
        return;
    }
    let h = f("mast_height", 15.0);
    let b = match robot.get("mast_spacing") {
        Some(v) => v.as_float().unwrap_or(50.0),
        None => 50.0,
    };
    let pulleys = [[b / 2.0, b / 2.0, h], [-b / 2.0, b / 2.0, h], [-b / 2.0, -b / 2.0, h], [b / 2.0, -b / 2.0, h]];
    let (m, g) = (f("mass", 26.5), f("gravity", 9.8));
    let ext: Vec<f64> = robot.get("external_force").and_then(|v| v.as_array()).map(|a| a.iter().map(|x| x.as_float().unwrap()).collect()).unwrap_or(vec![0.0; 3]);
    let a = config["motion"]["acceleration"].as_float().unwrap();
    let (t_min, t_max) = (f("tension_min", 10.0), f("tension_max", 980.0));
    let accelerations = [[0.0, 0.0, 0.0], [a, 0.0, 0.0], [-a, 0.0, 0.0], [0.0, a, 0.0], [0.0, -a, 0.0], [0.0, 0.0, a], [0.0, 0.0, -a]];
    for (case, acc) in r["cases"].as_array().unwrap().iter().zip(accelerations) {
        // Eq. 4: f = m·(ẍ + g ẑ) − external.
        let force = [m * acc[0] - ext[0], m * acc[1] - ext[1], m * (acc[2] + g) - ext[2]];
        let want = margin_by_faces(&pulleys, pose, force, t_min, t_max);
        let got = case["margin_n"].as_f64().unwrap_or(f64::NAN);
        let scale = t_max.max(force.iter().map(|x| x.abs()).fold(0.0, f64::max));
        assert!((got - want).abs() <= 1e-6 * scale, "{key} = {v:e}, case {}: margin {got} N against {want} N by the faces", case["case"]);
        assert_eq!(case["feasible"].as_bool().unwrap(), want >= -1e-9 * scale || got >= 0.0, "{key} = {v:e}, case {}", case["case"]);
    }
}


#[test]
fn huge_physical_inputs_are_refused_with_their_range() {
    for (set, needle) in [
        ("robot.mass=1e300", "robot.mass = 1e300 kg is outside [0.001, 100000] kg"),
        ("robot.gravity=1e300", "robot.gravity = 1e300 m/s² is outside"),
        ("motion.acceleration=1e300", "motion.acceleration = 1e300 m/s² is outside"),
        ("robot.external_force=[0,0,1e300]", "robot.external_force[2] = 1e300 N is outside"),
        ("robot.mass=1e-6", "robot.mass = 1e-6 kg is outside"),
        ("wind.speed=1e300", "wind.speed = 1e300 m/s is outside"),
    ] {
        let mut args = vec!["tensions", "--at", "0,0,5", "--set", set];
        if set.starts_with("wind.") {
            args.extend(["--set", "wind.drag_area=0.5"]);
        }
        let o = cablespace(&args);
        refused(&o, set, &[needle]);
    }
    let dir = tempfile::tempdir().unwrap();
    let xml = write(
        &dir.path().join("heavy.wcrfx"),
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/import/spidercam.wcrfx")).unwrap().replace("mass=\"26.5\"", "mass=\"1e300\""),
    );
    refused(&cablespace(&["import", &xml, "--tension-min", "10", "--tension-max", "980", "-o", dir.path().join("r.toml").to_str().unwrap()]), "an imported mass of 1e300", &["robot.mass"]);
    assert!(!dir.path().join("r.toml").exists());
}

// ---------------------------------------------------------------------------
// Memory: refused before any work, naming the grid.
// ---------------------------------------------------------------------------

#[test]
fn a_run_that_cannot_fit_in_memory_is_refused_before_any_work_naming_its_grid() {
    let dir = tempfile::tempdir().unwrap();
    for limit in ["320K", "2M", "5M"] {
        let started = std::time::Instant::now();
        let o = command(&["run", "--backend", "cpu", "--out", dir.path().join("never").to_str().unwrap()]).env("CABLESPACE_MEMORY_LIMIT", limit).output().unwrap();
        refused(&o, limit, &["316231 nodes", "the volume and its 3-D models", "grid.spacing = 0.5 m", "allowed by CABLESPACE_MEMORY_LIMIT"]);
        assert!(started.elapsed().as_secs_f64() < 1.0, "{limit}: refused after {:?}", started.elapsed());
        assert!(!dir.path().join("never").exists());
    }
    // The coverage sections have their own grid and flag.
    let o = command(&["coverage", "--spacing", "0.01", "--out", dir.path().join("never").to_str().unwrap()]).env("CABLESPACE_MEMORY_LIMIT", "64M").output().unwrap();
    refused(&o, "coverage", &["the coverage section at z = 0 m", "--spacing"]);
}

// ---------------------------------------------------------------------------
// Model files and results directories.
// ---------------------------------------------------------------------------

#[test]
fn wirex_files_that_are_not_one_point_mass_robot_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/import/spidercam.wcrfx")).unwrap();
    let robot = &good[good.find("<robot").unwrap()..good.find("</robot>").unwrap() + "</robot>".len()];
    let geometry = &good[good.find("<geometry>").unwrap()..good.find("</geometry>").unwrap() + "</geometry>".len()];
    let cases = [
        ("6R6", good.replace("motionpattern=\"3T\"", "motionpattern=\"6R6\""), "motionpattern=\"6R6\""),
        ("2T", good.replace("motionpattern=\"3T\"", "motionpattern=\"2T\""), "motionpattern=\"2T\""),
        ("two robots", good.replace(robot, &format!("{robot}\n{robot}")), "2 <robot> elements"),
        ("two platforms", good.replace("<platform id=\"0\" name=\"camera\" mass=\"26.5\"/>", "<platform id=\"0\" mass=\"26.5\"/><platform id=\"1\" mass=\"3\"/>"), "2 <platform> elements"),
        ("two geometries", good.replace(geometry, &format!("{geometry}\n{}", geometry.replace("id=\"0\"", "id=\"4\""))), "2 <geometry> elements"),
    ];
    for (what, text, needle) in cases {
        assert_ne!(text, good, "{what}: the fixture did not change");
        let path = write(&dir.path().join(format!("{}.wcrfx", what.replace(' ', "_"))), &text);
        let o = cablespace(&["import", &path, "--tension-min", "10", "--tension-max", "980", "-o", dir.path().join("r.toml").to_str().unwrap()]);
        refused(&o, what, &[needle]);
    }
    ok(&cablespace(&["import", concat!(env!("CARGO_MANIFEST_DIR"), "/assets/import/spidercam.wcrfx"), "--tension-min", "10", "--tension-max", "980", "-o", dir.path().join("r.toml").to_str().unwrap()]), "the shipped file");
}

#[test]
fn a_tampered_results_directory_is_refused_by_report_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let base = dir.path().join("base");
    ok(&cablespace(&["run", "--backend", "cpu", "--set", "grid.spacing=2", "--footprint-spacing", "1", "-q", "--out", base.to_str().unwrap()]), "run");
    let copy = |name: &str| {
        let d = dir.path().join(name);
        std::fs::create_dir_all(&d).unwrap();
        for (rel, bytes) in tree(&base) {
            std::fs::write(d.join(rel), bytes).unwrap();
        }
        d
    };
    let summary: Value = json(&base.join("summary.json"));
    let tamper_summary = |d: &Path, path: &[&str], v: Value| {
        let mut s = summary.clone();
        let mut at = &mut s;
        for k in &path[..path.len() - 1] {
            at = &mut at[*k];
        }
        at[path[path.len() - 1]] = v;
        std::fs::write(d.join("summary.json"), serde_json::to_vec(&s).unwrap()).unwrap();
    };
    type Tamper<'a> = Box<dyn Fn(&Path) + 'a>;
    let cases: Vec<(&str, Tamper, &str)> = vec![
        ("a fake PNG", Box::new(|d: &Path| std::fs::write(d.join("capability.png"), b"not a picture").unwrap()), "capability.png is not a PNG image"),
        ("sections.json null", Box::new(|d: &Path| std::fs::write(d.join("sections.json"), b"null").unwrap()), "sections.json is not a cablespace sections.json"),
        ("spacing 0", Box::new(move |d: &Path| tamper_summary(d, &["grid", "spacing_m"], Value::from(0.0))), "summary.json's grid"),
        ("nx 1e9", Box::new(move |d: &Path| tamper_summary(d, &["grid", "nx"], Value::from(1_000_000_000u64))), "summary.json's grid"),
        ("dynamic count", Box::new(move |d: &Path| tamper_summary(d, &["counts", "dynamic"], Value::from(999_999u64))), "but workspace.npy holds"),
        ("negative volume", Box::new(move |d: &Path| tamper_summary(d, &["volume_m3", "static"], Value::from(-5.0))), "but workspace.npy holds"),
        (
            "truncated PNG",
            Box::new(|d: &Path| {
                let b = std::fs::read(d.join("coverage.png")).unwrap();
                std::fs::write(d.join("coverage.png"), &b[..100]).unwrap()
            }),
            "coverage.png is not a PNG image",
        ),
        ("a bare PNG signature", Box::new(|d: &Path| std::fs::write(d.join("winch.png"), b"\x89PNG\r\n\x1a\n").unwrap()), "winch.png is not a PNG image"),
    ];
    for (what, tamper, needle) in cases {
        let d = copy(&what.replace(' ', "_"));
        std::fs::remove_file(d.join("report.html")).unwrap();
        tamper(&d);
        refused(&cablespace(&["report", d.to_str().unwrap()]), what, &[needle]);
        assert!(!d.join("report.html").exists(), "{what}: a report was written");
    }
    ok(&cablespace(&["report", base.to_str().unwrap()]), "the untouched directory");
}

#[test]
fn slips_in_flags_and_files_are_named() {
    refused(&cablespace(&["tensions", "--at", "0,0,5", "--set", "grid.spacing=0"]), "tensions with grid.spacing = 0", &["grid.spacing = 0 must be positive"]);
    refused(&cablespace(&["coverage", "--heights", "0,0,0", "--out", "/nonexistent/never"]), "duplicate heights", &["--working-heights (--heights for coverage)", "listed twice"]);
    let dir = tempfile::tempdir().unwrap();
    let site = table1_at(dir.path(), "site.toml", "[site]\nworking_heights = [2, 2]\n");
    refused(&cablespace(&["coverage", "-c", &site, "--out", "/nonexistent/never"]), "duplicate site heights", &["site.working_heights", "listed twice"]);
    let site = table1_at(dir.path(), "site2.toml", "[site]\nworking_heights = [-3]\n");
    refused(&cablespace(&["coverage", "-c", &site, "--out", "/nonexistent/never"]), "a site height below the ground", &["site.working_heights", "below the ground"]);
    let schema = cablespace(&["config", "--set", "robot=5"]);
    refused(&schema, "robot = 5", &["a table of keys"]);
    assert!(!stderr(&schema).contains("struct"), "{}", stderr(&schema));
    // check-path names the columns it does not read.
    let path = write(&dir.path().join("move.csv"), "t,x,y,z,roll\n0,0,0,5,0\n1,1,0,5,0\n2,2,0,5,0\n");
    let o = cablespace(&["check-path", &path, "--set", "grid.spacing=2", "--out", dir.path().join("p").to_str().unwrap()]);
    ok(&o, "check-path");
    assert!(stderr(&o).contains("column(s) `roll` not read"), "{}", stderr(&o));
}
