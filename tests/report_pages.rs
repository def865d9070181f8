//! The pages people open: `report.html` from `run` and `report DIR`, and
//! `compare A B` with its page, seen from outside: their numbers against
//! the files beside them (and, for compare, against two `volume` runs
//! counted by numpy), in a real headless browser, and their refusals.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn bin() -> Command {
    let mut c = Command::new(assert_cmd::cargo::cargo_bin("cablespace"));
    c.env("NODEVICE_SELECT", "1");
    c
}

fn cablespace(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn ok(o: &Output) {
    assert!(o.status.success(), "exit {:?}\n{}{}", o.status.code(), String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
}

fn json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

fn python() -> String {
    std::env::var("CABLESPACE_PYTHON").expect("the compare test counts with numpy: run scripts/test.sh, or set CABLESPACE_PYTHON")
}

/// `30309.75` → "30,309.8": the page's number format, written here again.
fn grouped(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    let (int, frac) = s.split_once('.').map_or((s.clone(), String::new()), |(i, f)| (i.to_string(), format!(".{f}")));
    let digits: Vec<char> = int.chars().collect();
    let mut out = String::new();
    for (i, c) in digits.iter().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(*c);
    }
    out + &frac
}

fn text_of(html: &str) -> String {
    // Drop the embedded images and scripts so searches hit text only.
    let mut s = html.to_string();
    while let Some(a) = s.find("data:image/") {
        let b = s[a..].find('"').map_or(s.len(), |b| a + b);
        s.replace_range(a..b, "DATA");
    }
    s
}

fn run_table1(dir: &Path) -> PathBuf {
    let out = dir.join("run");
    ok(&cablespace(&["run", "--backend", "cpu", "-q", "--out", out.to_str().unwrap()]));
    out
}

#[test]
fn the_report_shows_the_runs_numbers_and_report_dir_writes_the_same_page() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_table1(tmp.path());
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    let text = text_of(&page);
    let summary = json(&out.join("summary.json"));
    for (what, v, d) in [
        ("static m³", summary["volume_m3"]["static"].as_f64().unwrap(), 1),
        ("dynamic m³", summary["volume_m3"]["dynamic"].as_f64().unwrap(), 1),
        ("static nodes", summary["counts"]["static"].as_f64().unwrap(), 0),
        ("dynamic nodes", summary["counts"]["dynamic"].as_f64().unwrap(), 0),
        ("winch tension", summary["winch"]["max_tension_n"].as_f64().unwrap(), 1),
    ] {
        assert!(text.contains(&grouped(v, d)), "the report lacks the {what} {}", grouped(v, d));
    }
    let ratio = format!("{:.2} %", 100.0 * summary["dynamic_static_ratio"].as_f64().unwrap());
    assert!(text.contains(&ratio), "{ratio}");
    for row in json(&out.join("coverage.json"))["rows"].as_array().unwrap() {
        let area = grouped(row["dynamic"]["area_m2"].as_f64().unwrap(), 1);
        assert!(text.contains(&area), "coverage area {area}");
    }
    // Table 1: the paper's section, its figure and the binding limit.
    assert!(text.contains("Against the paper (Table 1)") && text.contains("dynamic / static volume 81.4 %"));
    assert!(text.contains("The cable limit t_max = 980 N binds"));
    // Every PNG of the run is in the page, byte for byte.
    let mut embedded = 0;
    for e in std::fs::read_dir(&out).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "png") {
            use base64::Engine as _;
            let b64 = base64::engine::general_purpose::STANDARD.encode(std::fs::read(&p).unwrap());
            assert!(page.contains(&b64), "{} is not embedded", p.display());
            embedded += 1;
        }
    }
    assert!(embedded >= 15, "{embedded} figures");
    // The static and dynamic models are in the interactive view, byte for byte.
    assert!(page.contains("<div id=\"model-view\"") && page.contains("CablespaceViewer.mount("));
    for name in ["dynamic", "static"] {
        use base64::Engine as _;
        let b64 = base64::engine::general_purpose::STANDARD.encode(std::fs::read(out.join(format!("{name}.glb"))).unwrap());
        assert!(page.contains(&format!("{{ name: \"{name}\", glb: \"{b64}\" }}")), "{name}.glb is not in the view");
    }
    // `report DIR` rebuilds the same page from the committed files.
    let before = std::fs::read(out.join("report.html")).unwrap();
    std::fs::remove_file(out.join("report.html")).unwrap();
    ok(&cablespace(&["report", out.to_str().unwrap()]));
    assert_eq!(std::fs::read(out.join("report.html")).unwrap(), before, "report DIR differs from run's page");

    let shot = tmp.path().join("report.png");
    let r = common::browser::assert_page_ok(&out.join("report.html"), &shot);
    println!("report.html: {} images, title {:?}, webgl {:?}", r.images.len(), r.title, r.webgl);
}

#[test]
fn a_custom_rigs_report_has_its_venue_and_no_paper() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("stadium");
    let config = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/rigs/stadium-130x90.toml");
    ok(&cablespace(&["run", "--backend", "cpu", "-q", "--config", config, "--set", "grid.spacing=2", "--footprint-spacing", "1", "--out", out.to_str().unwrap()]));
    let text = text_of(&std::fs::read_to_string(out.join("report.html")).unwrap());
    assert!(text.contains("<title>Workspace report: Example Stadium</title>"));
    assert!(!text.contains("Against the paper"), "the paper's figures are for Table 1 only");
    // Tension limits read as people write them, and the winch rating a
    // safety factor needs is on the page, not only the cable tension.
    let sf = tmp.path().join("sf");
    ok(&cablespace(&["run", "--backend", "cpu", "-q", "--set", "robot.safety_factor=1.5", "--set", "grid.spacing=1", "--footprint-spacing", "1", "--out", sf.to_str().unwrap()]));
    let sf_text = text_of(&std::fs::read_to_string(sf.join("report.html")).unwrap());
    assert!(sf_text.contains("t ∈ [10, 653.33] N (980 N winches / safety factor 1.5)"), "the title's limits");
    let winch = json(&sf.join("summary.json"))["winch"]["max_tension_n"].as_f64().unwrap();
    assert!(sf_text.contains(&format!("{} N (safety factor 1.5)", grouped(winch * 1.5, 1))), "the winch rating {}", grouped(winch * 1.5, 1));
    assert!(!sf_text.contains("653.333") && !sf_text.contains("0000000"), "unrounded numbers on the page");
    // The pitch and its coverage, and the four pulleys as configured.
    assert!(text.contains("pitch covered"));
    for p in ["65", "-65", "45", "-45", "28", "29", "30", "31"] {
        assert!(text.contains(&format!("<td class=\"num\">{p}</td>")), "pulley coordinate {p}");
    }
}

#[test]
fn report_refuses_what_is_not_a_results_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("missing");
    let o = cablespace(&["report", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no such directory"));

    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let o = cablespace(&["report", empty.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no summary.json"), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_dir(&empty).unwrap().count(), 0, "nothing written");

    let o = cablespace(&["report", concat!(env!("CARGO_MANIFEST_DIR"), "/assets/table1.toml")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("it is a file"));

    std::fs::write(empty.join("summary.json"), "{\"grid\": 3}").unwrap();
    let o = cablespace(&["report", empty.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a cablespace summary"));
    assert!(!empty.join("report.html").exists());
}

/// Table 1 against Table 1 with masts 2 m higher.
#[test]
fn compare_agrees_with_two_volume_runs_counted_by_numpy() {
    let tmp = tempfile::tempdir().unwrap();
    let higher = tmp.path().join("higher.toml");
    let table1 = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/table1.toml")).unwrap();
    assert!(table1.contains("mast_height = 15.0"));
    std::fs::write(&higher, table1.replace("mast_height = 15.0", "mast_height = 17.0")).unwrap();
    let cmp = tmp.path().join("cmp");
    let o = cablespace(&[
        "compare",
        concat!(env!("CARGO_MANIFEST_DIR"), "/assets/table1.toml"),
        higher.to_str().unwrap(),
        "--backend",
        "cpu",
        "--out",
        cmp.to_str().unwrap(),
    ]);
    ok(&o);
    println!("{}", String::from_utf8_lossy(&o.stdout));

    // Two plain volume runs, counted by numpy on their own bitmasks.
    let (va, vb) = (tmp.path().join("va"), tmp.path().join("vb"));
    ok(&cablespace(&["volume", "--backend", "cpu", "-q", "--out", va.to_str().unwrap()]));
    ok(&cablespace(&["volume", "--backend", "cpu", "-q", "--config", higher.to_str().unwrap(), "--out", vb.to_str().unwrap()]));
    let script = r#"
import json, sys, numpy as np
va, vb, cmp = sys.argv[1:4]
a = np.load(va + "/workspace.npy"); b = np.load(vb + "/workspace.npy")
ga = json.load(open(va + "/summary.json"))["grid"]; gb = json.load(open(vb + "/summary.json"))["grid"]
s = ga["spacing_m"]; assert s == gb["spacing_m"]
lo = np.minimum(ga["origin_m"], gb["origin_m"])
hi = np.maximum(np.array(ga["origin_m"]) + s * (np.array([ga["nx"], ga["ny"], ga["nz"]]) - 1), np.array(gb["origin_m"]) + s * (np.array([gb["nx"], gb["ny"], gb["nz"]]) - 1))
n = np.rint((hi - lo) / s).astype(int) + 1
def place(m, g):
    out = np.zeros((n[2], n[1], n[0]), dtype=np.uint8)
    o = np.rint((np.array(g["origin_m"]) - lo) / s).astype(int)
    out[o[2]:o[2] + m.shape[0], o[1]:o[1] + m.shape[1], o[0]:o[0] + m.shape[2]] = m
    return out
A, B = place(a, ga), place(b, gb)
res = {}
for name, test in [("static", lambda m: (m & 1) == 1), ("dynamic", lambda m: (m & 0x7f) == 0x7f)]:
    x, y = test(A), test(B)
    res[name] = [int((x & ~y).sum()), int((~x & y).sum()), int((x & y).sum())]
d = np.load(cmp + "/difference.npy")
res["difference_equal"] = bool(d.shape == A.shape and np.array_equal((d & 2) != 0, (A & 0x7f) == 0x7f) and np.array_equal((d & 8) != 0, (B & 0x7f) == 0x7f)
    and np.array_equal((d & 1) != 0, (A & 1) == 1) and np.array_equal((d & 4) != 0, (B & 1) == 1))
k = lambda z: int(round((z - lo[2]) / s))
xa, xb = (A & 0x7f) == 0x7f, (B & 0x7f) == 0x7f
res["layers"] = {str(z): [int((xa[k(z)] & ~xb[k(z)]).sum()), int((~xa[k(z)] & xb[k(z)]).sum())] for z in [0.0, 5.0, 10.0]}
j = n[1] // 2
res["section"] = [int((xa[:, j] & ~xb[:, j]).sum()), int((~xa[:, j] & xb[:, j]).sum())]
print(json.dumps(res))
"#;
    let o = Command::new(python()).args(["-c", script, va.to_str().unwrap(), vb.to_str().unwrap(), cmp.to_str().unwrap()]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let np: Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = json(&cmp.join("compare.json"));
    for ws in ["static", "dynamic"] {
        let o = &c[format!("{ws}_workspace")];
        let got = [o["only_a_nodes"].as_u64().unwrap(), o["only_b_nodes"].as_u64().unwrap(), o["both_nodes"].as_u64().unwrap()];
        let want: Vec<u64> = np[ws].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
        assert_eq!(got.to_vec(), want, "{ws}: only A, only B, both");
        println!("{ws}: only Table 1 {}, only +2 m {}, both {}", got[0], got[1], got[2]);
    }
    assert!(np["difference_equal"].as_bool().unwrap(), "difference.npy is not the two bitmasks side by side");
    // Each rig's own figures are its volume run's.
    for (side, v) in [("a", &va), ("b", &vb)] {
        let s = json(&v.join("summary.json"));
        assert_eq!(c[side]["static_nodes"], s["counts"]["static"]);
        assert_eq!(c[side]["dynamic_nodes"], s["counts"]["dynamic"]);
        assert_eq!(c[side]["dynamic_m3"], s["volume_m3"]["dynamic"]);
    }
    // Higher masts: more volume, but a smaller ground footprint (A has nodes B lacks at the ground).
    let layers = c["layers"].as_array().unwrap();
    assert_eq!(layers.len(), 3);
    for l in layers {
        let z = l["z_m"].as_f64().unwrap();
        let want = &np["layers"][format!("{z:.1}")];
        assert_eq!([l["only_a_nodes"].as_u64().unwrap(), l["only_b_nodes"].as_u64().unwrap()].to_vec(), vec![want[0].as_u64().unwrap(), want[1].as_u64().unwrap()], "layer z = {z}");
    }
    assert!(np["layers"]["0.0"][0].as_u64().unwrap() > 0 && np["dynamic"][1].as_u64().unwrap() > 0);

    // The figures show a class where numpy finds its nodes: more pixels of
    // its colour than its legend swatch (at most 20 × 20 px) has, and no
    // more than the swatch where it has none.
    let pixels = |png: &str, rgb: [u8; 3]| image::open(cmp.join(png)).unwrap().to_rgb8().pixels().filter(|p| p.0 == rgb).count();
    let (only_a, only_b) = ([230, 120, 20], [40, 110, 200]);
    let layer_a: u64 = np["layers"].as_object().unwrap().values().map(|v| v[0].as_u64().unwrap()).sum();
    let layer_b: u64 = np["layers"].as_object().unwrap().values().map(|v| v[1].as_u64().unwrap()).sum();
    for (png, rgb, nodes) in [
        ("difference_layers.png", only_a, layer_a),
        ("difference_layers.png", only_b, layer_b),
        ("difference_section.png", only_a, np["section"][0].as_u64().unwrap()),
        ("difference_section.png", only_b, np["section"][1].as_u64().unwrap()),
    ] {
        let px = pixels(png, rgb);
        println!("{png}: {px} px of {rgb:?} for {nodes} nodes");
        assert_eq!(px > 400, nodes > 0, "{png}: {px} px of {rgb:?} for {nodes} nodes");
    }

    // The table in the CSV and on the page.
    let csv = std::fs::read_to_string(cmp.join("compare.csv")).unwrap();
    let a = json(&va.join("summary.json"));
    let b = json(&vb.join("summary.json"));
    let line = format!("dynamic workspace (nodes),{},{},{}", a["counts"]["dynamic"], b["counts"]["dynamic"], b["counts"]["dynamic"].as_i64().unwrap() - a["counts"]["dynamic"].as_i64().unwrap());
    assert!(csv.contains(&line), "{line}\n{csv}");
    let page = text_of(&std::fs::read_to_string(cmp.join("compare.html")).unwrap());
    assert!(page.contains(&grouped(c["dynamic_workspace"]["only_b_nodes"].as_f64().unwrap(), 0)));
    // Each config was run in full beside the comparison.
    assert!(cmp.join("table1/report.html").is_file() && cmp.join("higher/report.html").is_file());
    common::browser::assert_page_ok(&cmp.join("compare.html"), &tmp.path().join("compare.png"));
}

#[test]
fn compare_refuses_grids_that_do_not_line_up_and_bad_names() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    ok(&cablespace(&["volume", "--backend", "cpu", "-q", "--set", "grid.spacing=1", "--out", a.to_str().unwrap()]));
    ok(&cablespace(&["volume", "--backend", "cpu", "-q", "--set", "grid.spacing=2", "--out", b.to_str().unwrap()]));
    let out = tmp.path().join("cmp");
    let o = cablespace(&["compare", a.to_str().unwrap(), b.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("grid spacing 2 m differs from the first rig's 1 m"));
    assert!(!out.exists(), "refused before the output directory is made");

    // A config whose grid does not line up is refused before it runs.
    let coarse = tmp.path().join("coarse.toml");
    let table1 = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/table1.toml")).unwrap();
    std::fs::write(&coarse, table1.replace("spacing = 0.5", "spacing = 2.0")).unwrap();
    let o = cablespace(&["compare", a.to_str().unwrap(), coarse.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot compare the two rigs: the second rig's grid spacing 2 m"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!out.join("coarse").exists(), "the config was run although its grid cannot line up");
    let o = cablespace(&["compare", a.to_str().unwrap(), tmp.path().join("nothing").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no such results directory or config file"));
    let o = cablespace(&["compare", a.to_str().unwrap(), a.to_str().unwrap(), "--names", "x,x", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    // A bad config is refused before anything runs.
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, "[robot]\nmass = -1\n").unwrap();
    let o = cablespace(&["compare", bad.to_str().unwrap(), a.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.join("bad").exists());
}

#[test]
fn working_heights_below_the_ground_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    for args in [vec!["coverage", "--heights", "-5"], vec!["run", "--set", "site.working_heights=[-5]"]] {
        let mut a = args.clone();
        a.extend(["--out", out.to_str().unwrap()]);
        let o = cablespace(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("working height -5 m is below the ground"), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(!out.exists());
    }
}

/// Heavy cables: the page says what is not computed and why, and has no
/// capability section (the maps are not defined), but still its models.
#[test]
fn a_heavy_cable_report_says_what_it_leaves_out() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sag");
    ok(&cablespace(&["run", "--backend", "cpu", "-q", "--set", "cables.linear_density=0.05", "--set", "grid.spacing=2", "--footprint-spacing", "2", "--out", out.to_str().unwrap()]));
    let text = text_of(&std::fs::read_to_string(out.join("report.html")).unwrap());
    assert!(text.contains("Heavy cables (0.05 kg/m"), "the cable model");
    assert!(text.contains("not computed: the capacity margin, the isotropic workspace, the capability map: those maps need"), "the refused maps and why");
    assert!(text.contains("[wind]: the wind"), "wind refused and why");
    assert!(!text.contains("id=\"capability\""), "no capability section without the maps");
    assert!(text.contains("cables 0.05 kg/m (sagging)"));
    let models = json(&out.join("models.json"));
    assert!(models["workspaces"].as_array().unwrap().iter().all(|w| w["field"].as_str().unwrap().contains("bitmask")));
    assert!(text.contains("id=\"model-view\""));
}

/// A heavy-cable run into a directory that holds a straight run's results
/// takes the maps it cannot compute away with it, so neither the directory
/// nor `report DIR` pairs an old capability map with the new results.
#[test]
fn a_heavy_cable_run_over_a_straight_one_leaves_no_stale_maps() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let base = ["run", "--backend", "cpu", "-q", "--set", "grid.spacing=2", "--footprint-spacing", "2", "--out", out.to_str().unwrap()];
    ok(&cablespace(&base));
    for f in ["beyond.json", "capability.png", "capability.svg", "limits.png", "isotropic.glb", "isotropic.stl"] {
        assert!(out.join(f).exists(), "{f} from the straight run");
    }
    let mut heavy = base.to_vec();
    heavy.extend(["--set", "cables.linear_density=0.05"]);
    ok(&cablespace(&heavy));
    for f in ["beyond.json", "capability.png", "capability.svg", "limits.png", "limits.svg", "isotropic_difference.png", "isotropic_volume_vs_a.svg", "isotropic.glb", "isotropic.stl", "capability.npy", "limit.npy"] {
        assert!(!out.join(f).exists(), "{f} left from the straight run");
    }
    ok(&cablespace(&["report", out.to_str().unwrap()]));
    let text = text_of(&std::fs::read_to_string(out.join("report.html")).unwrap());
    assert!(!text.contains("id=\"capability\""), "report DIR shows a stale capability section");
}
