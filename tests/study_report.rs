//! A study's figure and page: `batch` writes study.png/study.svg (the main
//! results against the swept keys), study_series.json (the points drawn)
//! and study.html; `merge` writes the figure too. The points are held
//! against results.csv as read here, the figure's SVG against its points,
//! the page against results.csv and the SVG.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use base64::Engine as _;
use serde_json::Value;

mod common;

const BIN: &str = env!("CARGO_BIN_EXE_cablespace");

fn ok(args: &[&str]) -> String {
    let out = Command::new(BIN).args(args).env("NODEVICE_SELECT", "1").output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{args:?} failed:\n{text}");
    text
}

/// A study file in `dir`: tiny grids, so the whole study takes a fraction
/// of a second.
fn study(dir: &Path, file: &str, text: &str) -> String {
    let p = dir.join(file);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

const SWEEP: &str = r#"[study]
name = "mass-and-acceleration"
description = "two masses & three accelerations <tiny grid>"
outputs = ["footprint"]
footprint_spacing = 1.0
[base]
set = { "grid.spacing" = 2.0 }
[sweep]
"robot.mass" = [20, 40]
"motion.acceleration" = [1.0, 2.0, 3.0]
"#;

const LIST: &str = r#"[study]
name = "three-rigs"
[base]
set = { "grid.spacing" = 2.0 }
[[variant]]
"robot.mass" = 30
[[variant]]
"robot.mass" = 50
"motion.acceleration" = 3
[[variant]]
"robot.mast_height" = 12
"#;

/// results.csv read here: one map of column to cell per row.
fn results(dir: &Path) -> Vec<BTreeMap<String, String>> {
    let mut reader = csv::Reader::from_path(dir.join("results.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader.records().map(|r| header.iter().cloned().zip(r.unwrap().iter().map(String::from)).collect()).collect()
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("`{s}` is not a number"))
}

/// `v` as the page writes it: `decimals` places, commas between groups of
/// three digits, a minus sign (U+2212) when it does not round to zero.
fn people(v: f64, decimals: usize) -> String {
    let digits = format!("{:.*}", decimals, v.abs());
    let (int, frac) = match digits.find('.') {
        Some(i) => (&digits[..i], &digits[i..]),
        None => (digits.as_str(), ""),
    };
    let groups: Vec<String> = int.as_bytes().rchunks(3).rev().map(|c| String::from_utf8(c.to_vec()).unwrap()).collect();
    let sign = if v < 0.0 && digits.bytes().any(|b| (b'1'..=b'9').contains(&b)) { "−" } else { "" };
    format!("{sign}{}{frac}", groups.join(","))
}

fn series(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("study_series.json")).unwrap()).unwrap()
}

/// Every point of study_series.json is a row of results.csv, and every row
/// with a value in a panel's column is one point of that panel: x the
/// swept key's (or the variant's index), y the column's value times the
/// panel's scale, in the line of the row's other keys. The panels: the
/// columns given.
fn check_points(dir: &Path, line_label: impl Fn(&BTreeMap<String, String>) -> String, columns: &[&str]) -> usize {
    let rows = results(dir);
    let plot = series(dir);
    let x = plot["x"].as_str().unwrap();
    let panels = plot["panels"].as_array().unwrap();
    assert_eq!(panels.iter().map(|p| p["column"].as_str().unwrap()).collect::<Vec<_>>(), columns);
    let mut points = 0;
    for panel in panels {
        let column = panel["column"].as_str().unwrap();
        let scale = if column == "dynamic_static_ratio" { 100.0 } else { 1.0 };
        assert_eq!(panel["scale"].as_f64(), Some(scale), "{column}");
        let mut seen = vec![0; rows.len()];
        for s in panel["series"].as_array().unwrap() {
            for p in s["points"].as_array().unwrap() {
                let v = p["variant"].as_u64().unwrap() as usize;
                let row = &rows[v];
                assert_eq!(num(&row["variant"]) as usize, v);
                seen[v] += 1;
                let want_x = if x == "variant" { v as f64 } else { num(&row[x]) };
                assert_eq!(p["x"].as_f64().unwrap(), want_x, "{column}, variant {v}: x");
                assert_eq!(p["y"].as_f64().unwrap(), num(&row[column]) * scale, "{column}, variant {v}: y");
                assert_eq!(s["label"].as_str().unwrap(), line_label(row), "{column}, variant {v}: line");
                points += 1;
            }
        }
        for (v, n) in seen.iter().enumerate() {
            let has_value = !rows[v][column].is_empty();
            assert_eq!(*n, usize::from(has_value), "{column}: variant {v} drawn {n} times");
        }
    }
    points
}

fn svg_texts(doc: &roxmltree::Document) -> Vec<String> {
    doc.descendants().filter(|n| n.has_tag_name("text")).filter_map(|n| n.text().map(String::from)).collect()
}

/// The figure: a PNG that decodes, an SVG of its size naming the axes and
/// the lines, with a marker on every point drawn.
fn check_figure(dir: &Path, axis_labels: &[&str], points: usize) -> String {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(dir.join("study.png")).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let text = std::fs::read_to_string(dir.join("study.svg")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let root = doc.root_element();
    assert_eq!(root.attribute("width"), Some(info.width.to_string().as_str()));
    assert_eq!(root.attribute("height"), Some(info.height.to_string().as_str()));
    let texts = svg_texts(&doc);
    for label in axis_labels {
        assert!(texts.iter().any(|t| t == label), "study.svg does not name {label:?}: {texts:?}");
    }
    // One filled circle per point (lines carry a marker at each variant).
    let markers = doc.descendants().filter(|n| n.has_tag_name("circle")).count();
    assert_eq!(markers, points, "markers against points");
    text
}

/// The cells of the page's results table, row by row.
fn page_table(html: &str) -> Vec<Vec<String>> {
    let section = &html[html.find("id=\"results\"").expect("a results section")..];
    let body = &section[section.find("<tbody>").unwrap() + 7..section.find("</tbody>").unwrap()];
    body.split("<tr>")
        .filter(|r| !r.is_empty())
        .map(|r| {
            // "<td …>cell" pieces, then the row's "</tr>".
            let mut cells: Vec<String> = r.split("</td>").map(|c| c[c.rfind('>').map_or(0, |i| i + 1)..].replace("&amp;", "&")).collect();
            cells.pop();
            cells
        })
        .collect()
}

#[test]
fn a_sweep_plots_its_results_against_the_swept_keys() {
    let tmp = tempfile::tempdir().unwrap();
    let file = study(tmp.path(), "sweep.toml", SWEEP);
    let out = tmp.path().join("out");
    let text = ok(&["batch", &file, "--backend", "cpu", "--out", out.to_str().unwrap()]);
    for f in ["study.png", "study.svg", "study_series.json", "study.html"] {
        assert!(text.contains(&out.join(f).display().to_string()), "{f} not named in:\n{text}");
    }
    // x: the key with the most values; a line per mass.
    assert_eq!(series(&out)["x"], "motion.acceleration");
    let columns = ["static_m3", "dynamic_m3", "dynamic_static_ratio", "static_side_m", "dynamic_side_m"];
    let points = check_points(&out, |row| format!("robot.mass = {} kg", row["robot.mass"]), &columns);
    assert_eq!(points, 6 * columns.len());
    let labels = [
        "motion.acceleration (m/s²)",
        "static workspace (m³)",
        "dynamic workspace (m³)",
        "dynamic / static (%)",
        "footprint side, static (m)",
        "footprint side, dynamic (m)",
        "robot.mass = 20 kg",
        "robot.mass = 40 kg",
        "Study mass-and-acceleration",
    ];
    let svg = check_figure(&out, &labels, points);

    // The page: the study, the figure embedded (the SVG itself), the table.
    let html = std::fs::read_to_string(out.join("study.html")).unwrap();
    for part in ["Study mass-and-acceleration", "two masses &amp; three accelerations &lt;tiny grid&gt;", "the built-in Table 1 robot with grid.spacing = 2.0", "swept: robot.mass (kg)", "swept: motion.acceleration (m/s²)", "20, 40 (2 values)", ">robot.mass (kg)</th>", "against motion.acceleration (m/s²)", "1.0, 2.0, 3.0 (3 values)"] {
        assert!(html.contains(part), "study.html lacks {part:?}");
    }
    assert!(!html.contains("<tiny"), "unescaped description");
    let uri = html.split("src=\"data:image/svg+xml;base64,").nth(1).expect("the figure embedded as SVG").split('"').next().unwrap();
    assert_eq!(base64::engine::general_purpose::STANDARD.decode(uri).unwrap(), svg.as_bytes(), "the page's figure is study.svg");
    for attr in ["src=\"", "href=\""] {
        for link in html.split(attr).skip(1) {
            assert!(link.starts_with("data:") || link.starts_with('#'), "study.html links {}", &link[..link.len().min(60)]);
        }
    }
    let rows = results(&out);
    let table = page_table(&html);
    assert_eq!(table.len(), rows.len());
    for (cells, row) in table.iter().zip(&rows) {
        let f = |c: &str, d: usize| people(num(&row[c]), d);
        let want = [row["variant"].clone(), row["robot.mass"].clone(), row["motion.acceleration"].clone(), f("static_m3", 1), f("dynamic_m3", 1), people(num(&row["dynamic_static_ratio"]) * 100.0, 2), f("static_side_m", 2), f("dynamic_side_m", 2), row["hash"].clone()];
        assert_eq!(cells, &want, "page row of variant {}", row["variant"]);
    }

    // A changed version of the study takes the old figure and page with the old results.
    let changed = study(tmp.path(), "sweep2.toml", &SWEEP.replace("[20, 40]", "[20, 45]"));
    ok(&["batch", &changed, "--plan", "1", "--out", out.to_str().unwrap()]);
    for f in ["results.csv", "study.png", "study.svg", "study_series.json", "study.html"] {
        assert!(!out.join(f).exists(), "{f} of the old version left beside the new study.json");
    }
}

#[test]
fn a_variant_list_plots_a_labelled_point_per_variant() {
    let tmp = tempfile::tempdir().unwrap();
    let file = study(tmp.path(), "list.toml", LIST);
    let out = tmp.path().join("out");
    ok(&["batch", &file, "--backend", "cpu", "-q", "--out", out.to_str().unwrap()]);
    assert_eq!(series(&out)["x"], "variant");
    let keys = ["robot.mass", "motion.acceleration", "robot.mast_height"];
    let label = |row: &BTreeMap<String, String>| {
        let units = ["kg", "m/s²", "m"];
        let inputs: Vec<String> = keys.iter().zip(units).map(|(k, u)| format!("{k} = {} {u}", row[*k])).collect();
        format!("variant {}: {}", row["variant"], inputs.join(", "))
    };
    let points = check_points(&out, label, &["static_m3", "dynamic_m3", "dynamic_static_ratio"]);
    assert_eq!(points, 9);
    let rows = results(&out);
    let labels: Vec<String> = rows.iter().map(label).chain(["variant (index in results.csv)".to_string()]).collect();
    check_figure(&out, &labels.iter().map(String::as_str).collect::<Vec<_>>(), points);
    let table = page_table(&std::fs::read_to_string(out.join("study.html")).unwrap());
    let inputs: Vec<Vec<&str>> = table.iter().map(|cells| cells[..4].iter().map(String::as_str).collect()).collect();
    let want: Vec<Vec<&str>> = rows.iter().map(|r| vec![r["variant"].as_str(), &r["robot.mass"], &r["motion.acceleration"], &r["robot.mast_height"]]).collect();
    assert_eq!(inputs, want);
    assert_eq!(&inputs[1][..3], ["1", "50", "3"]);
}

/// `merge` writes the figure of the merged results: the same points as
/// one batch of the study.
#[test]
fn merge_writes_the_figure_of_the_merged_results() {
    let tmp = tempfile::tempdir().unwrap();
    let file = study(tmp.path(), "sweep.toml", SWEEP);
    let (shared, single): (PathBuf, PathBuf) = (tmp.path().join("shared"), tmp.path().join("single"));
    for i in 0..2 {
        ok(&["batch", &file, "--backend", "cpu", "-q", "--shard", &format!("{i}/2"), "--out", shared.to_str().unwrap()]);
    }
    assert!(!shared.join("study.png").exists(), "a shard wrote the study's figure");
    ok(&["merge", shared.to_str().unwrap()]);
    ok(&["batch", &file, "--backend", "cpu", "-q", "--out", single.to_str().unwrap()]);
    assert_eq!(series(&shared), series(&single));
    check_points(&shared, |row| format!("robot.mass = {} kg", row["robot.mass"]), &["static_m3", "dynamic_m3", "dynamic_static_ratio", "static_side_m", "dynamic_side_m"]);
    assert!(shared.join("study.svg").is_file() && !shared.join("study.html").exists());
}

/// study.html in headless Chromium, from a directory holding it alone:
/// no console errors, nothing fetched, the figure decoded at the SVG's
/// size, a screenshot that is not blank.
#[test]
fn the_study_page_is_whole_in_a_browser() {
    let tmp = tempfile::tempdir().unwrap();
    let file = study(tmp.path(), "sweep.toml", SWEEP);
    let out = tmp.path().join("out");
    ok(&["batch", &file, "--backend", "cpu", "-q", "--out", out.to_str().unwrap()]);
    let report = common::browser::assert_page_ok(&out.join("study.html"), &tmp.path().join("study-page.png"));
    assert_eq!(report.title, "Study mass-and-acceleration");
    let svg = std::fs::read_to_string(out.join("study.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let size = |a: &str| doc.root_element().attribute(a).unwrap().parse::<u32>().unwrap();
    let images: Vec<(u32, u32)> = report.images.iter().map(|i| (i.natural_width, i.natural_height)).collect();
    assert_eq!(images, [(size("width"), size("height"))], "the page's images");
}

const COVERAGE: &str = r#"[study]
name = "coverage-heights"
outputs = ["coverage"]
working_heights = [0, 4.5]
footprint_spacing = 0.5
[base]
set = { "grid.spacing" = 2.0, "site.pitch" = [40, 20] }
[sweep]
"robot.mass" = [20, 60]
"robot.mast_height" = [4, 8, 12]
"#;

/// The coverage panel: a line per working height and mass, its points
/// the results.csv cells of `coverage_z<z>_dynamic_m2` (read here) against
/// the mast height, every row once per height; the page's table shows
/// every coverage column as results.csv writes it.
#[test]
fn coverage_at_working_heights_is_a_panel_of_the_figure_and_columns_of_the_page() {
    let tmp = tempfile::tempdir().unwrap();
    let file = study(tmp.path(), "coverage.toml", COVERAGE);
    let out = tmp.path().join("out");
    ok(&["batch", &file, "--backend", "cpu", "-q", "--out", out.to_str().unwrap()]);
    let rows = results(&out);
    let plot = series(&out);
    assert_eq!(plot["x"], "robot.mast_height");
    let panels = plot["panels"].as_array().unwrap();
    let names: Vec<&str> = panels.iter().map(|p| p["column"].as_str().unwrap()).collect();
    assert_eq!(names, ["static_m3", "dynamic_m3", "dynamic_static_ratio", "coverage_z*_dynamic_m2"]);
    let panel = &panels[3];
    assert_eq!((panel["label"].as_str(), panel["scale"].as_f64()), (Some("dynamic coverage (m²)"), Some(1.0)));
    let series = panel["series"].as_array().unwrap();
    let mut want_lines = Vec::new();
    for z in ["0", "4.5"] {
        for m in ["20", "60"] {
            want_lines.push((format!("z = {z} m, robot.mass = {m} kg"), format!("coverage_z{z}_dynamic_m2")));
        }
    }
    let lines: Vec<(String, String)> = series.iter().map(|s| (s["label"].as_str().unwrap().to_string(), s["column"].as_str().unwrap().to_string())).collect();
    assert_eq!(lines, want_lines);
    let mut points = 0;
    for (s, (label, column)) in series.iter().zip(&want_lines) {
        let mut seen = Vec::new();
        for p in s["points"].as_array().unwrap() {
            let v = p["variant"].as_u64().unwrap() as usize;
            let row = &rows[v];
            assert_eq!(label, &format!("z = {} m, robot.mass = {} kg", &column[10..column.len() - 11], row["robot.mass"]));
            assert_eq!(p["x"].as_f64().unwrap(), num(&row["robot.mast_height"]), "{column} variant {v}");
            assert_eq!(p["y"].as_f64().unwrap(), num(&row[column]), "{column} variant {v}");
            seen.push(v);
        }
        let mass = label[label.rfind("= ").unwrap() + 2..].trim_end_matches(" kg");
        let want: Vec<usize> = rows.iter().filter(|r| r["robot.mass"] == mass).map(|r| num(&r["variant"]) as usize).collect();
        assert_eq!(seen, want, "{label}: one point per variant, by mast height");
        points += seen.len();
    }
    assert_eq!(points, 12);
    // Not every height is covered alike: the 4 m masts reach no 4.5 m section.
    assert_eq!(rows[0]["coverage_z4.5_dynamic_m2"], "0.0000");
    assert!(num(&rows[2]["coverage_z4.5_dynamic_m2"]) > 100.0);
    let mut labels: Vec<String> = lines.iter().map(|(l, _)| l.clone()).collect();
    labels.push("dynamic coverage (m²)".into());
    check_figure(&out, &labels.iter().map(String::as_str).collect::<Vec<_>>(), 3 * 6 + points);

    let html = std::fs::read_to_string(out.join("study.html")).unwrap();
    let columns: Vec<String> = ["0", "4.5"]
        .iter()
        .flat_map(|z| ["dynamic", "static"].into_iter().flat_map(move |ws| ["m2", "rect_x_m", "rect_y_m", "pitch_percent"].map(|f| format!("coverage_z{z}_{ws}_{f}"))))
        .collect();
    for (heading, z) in [("z = 4.5 m: dynamic (m²)", "4.5"), ("z = 0 m: static rectangle y (m)", "0"), ("z = 4.5 m: dynamic pitch covered (%)", "4.5")] {
        assert!(html.contains(&format!("<th>{heading}</th>")) || html.contains(heading), "study.html lacks {heading:?} ({z})");
    }
    let table = page_table(&html);
    for (cells, row) in table.iter().zip(&rows) {
        let mut want: Vec<String> = ["variant", "robot.mass", "robot.mast_height"].iter().map(|c| row[*c].clone()).collect();
        want.extend(["static_m3", "dynamic_m3"].map(|c| people(num(&row[c]), 1)));
        want.push(people(num(&row["dynamic_static_ratio"]) * 100.0, 2));
        // m² to 0.1, the rectangle's sides (m) and the pitch's share (%) to 0.01.
        // An empty cell (no value) stays empty.
        want.extend(columns.iter().map(|c| if row[c].is_empty() { String::new() } else { people(num(&row[c]), if c.ends_with("_m2") { 1 } else { 2 }) }));
        want.push(row["hash"].clone());
        assert_eq!(cells, &want, "page row of variant {}", row["variant"]);
    }
}

const WINCH: &str = r#"[study]
name = "tension-limit"
outputs = ["winch", "capability"]
[base]
set = { "grid.spacing" = 2.0 }
[sweep]
"robot.tension_max" = [600, 980, 1500]
"#;

/// A study with the winch and capability outputs: the figure has a panel of
/// the largest winch tension needed and one of the capability median, their
/// points results.csv's winch_max_n and a_max_median_m_s2 (read here), the x
/// axis names the key's unit; the page's table has both columns, in N to
/// 0.1 and m/s² to 0.01, the volumes with thousands separators.
#[test]
fn winch_and_capability_are_panels_and_columns_with_units() {
    let tmp = tempfile::tempdir().unwrap();
    let file = study(tmp.path(), "winch.toml", WINCH);
    let out = tmp.path().join("out");
    ok(&["batch", &file, "--backend", "cpu", "-q", "--out", out.to_str().unwrap()]);
    assert_eq!(series(&out)["x"], "robot.tension_max");
    let columns = ["static_m3", "dynamic_m3", "dynamic_static_ratio", "a_max_median_m_s2", "winch_max_n"];
    let points = check_points(&out, |_| String::new(), &columns);
    assert_eq!(points, 3 * columns.len());
    let labels = ["robot.tension_max (N)", "largest winch tension needed (N)", "capability a_max, median (m/s²)"];
    check_figure(&out, &labels, points);
    let rows = results(&out);
    // The winch needs more with a higher limit (the workspace grows to where
    // tensions are higher), and never more than the limit.
    let winch: Vec<f64> = rows.iter().map(|r| num(&r["winch_max_n"])).collect();
    assert!(winch[0] <= 600.0 && winch[1] <= 980.0 && winch[2] > winch[0], "{winch:?}");

    let html = std::fs::read_to_string(out.join("study.html")).unwrap();
    for heading in [">robot.tension_max (N)</th>", ">largest winch tension needed (N)</th>", ">capability a_max, median (m/s²)</th>"] {
        assert!(html.contains(heading), "study.html lacks {heading:?}");
    }
    let table = page_table(&html);
    assert_eq!(table.len(), 3);
    for (cells, row) in table.iter().zip(&rows) {
        let want = [
            row["variant"].clone(),
            row["robot.tension_max"].clone(),
            people(num(&row["static_m3"]), 1),
            people(num(&row["dynamic_m3"]), 1),
            people(num(&row["dynamic_static_ratio"]) * 100.0, 2),
            people(num(&row["a_max_median_m_s2"]), 2),
            people(num(&row["winch_max_n"]), 1),
            row["hash"].clone(),
        ];
        assert_eq!(cells, &want, "page row of variant {}", row["variant"]);
    }
    // Table 1's volumes run to tens of thousands of m³: grouped, one decimal.
    assert!(num(&rows[1]["static_m3"]) > 10_000.0);
    assert!(table[1][2].contains(',') && table[1][2].split('.').nth(1).map(str::len) == Some(1), "{}", table[1][2]);
}
