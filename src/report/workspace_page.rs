//! `report.html`: one run's results on one self-contained page, for the
//! client, the venue and the safety officer: the rig, what binds, the
//! volumes, the coverage at working heights, capability and winch sizing,
//! every figure, and the comparison with the paper for Table 1 only.
//!
//! The page is built from the files of the results (summary.json and the
//! other JSON files, the PNG figures, the 3-D models), never from state
//! held by the run that made them: `run` builds it from the files it is
//! about to commit, `cablespace report DIR` from a committed directory, and
//! both give the same page.

use std::path::Path;

use serde_json::Value;

use super::html::{HtmlPage, Image, Table, generator_footer};
use crate::config::Scenario;
use crate::error::{Error, Result};
use crate::output::ResultFiles;
use crate::volume::Summary;

/// The 3-D viewer inlined into the page (own WebGL code, no library).
const VIEWER: &str = include_str!("../../assets/viewer/viewer.js");

/// The file `run` and `report` write.
pub const REPORT_PAGE: &str = "report.html";

/// The report page of the results in `files`.
pub fn workspace_report(files: &(impl ResultFiles + ?Sized)) -> Result<String> {
    let results = Results::read(files)?;
    Ok(results.page().finish(&generator_footer()))
}

/// Decode a PNG whole (header, every chunk, the image data): a truncated or
/// forged file fails here, not as a broken image on the page.
fn check_png(bytes: &[u8]) -> Result<(), String> {
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().map_err(|e| e.to_string())?;
    let mut buf = vec![0; reader.output_buffer_size().ok_or("no image size")?];
    reader.next_frame(&mut buf).map(drop).map_err(|e| e.to_string())
}

/// The figures a report page embeds, when the directory has them.
const PAGE_FIGURES: [&str; 15] = [
    "view3d.png",
    "top_surface_static.png",
    "top_surface_dynamic.png",
    "top_surface_difference.png",
    "transversal_median.png",
    "transversal_diagonal.png",
    "coverage.png",
    "footprints.png",
    "footprint_vs_height.png",
    "capability.png",
    "limits.png",
    "isotropic_difference.png",
    "isotropic_difference_top.png",
    "isotropic_volume_vs_a.png",
    "winch.png",
];

/// What a page reads from one results directory.
pub(crate) struct Results<'a, F: ResultFiles + ?Sized> {
    pub files: &'a F,
    pub summary: Summary,
    pub scenario: Scenario,
    pub sections: Option<Value>,
    pub coverage: Option<Value>,
    pub beyond: Option<Value>,
    pub models: Option<Value>,
    /// The bitmask of `workspace.npy`, read once and checked against the
    /// summary's counts (`None` where the directory has no volume).
    pub mask: Option<Vec<u8>>,
}

fn invalid(path: &Path, why: impl Into<String>) -> Error {
    Error::Results { path: path.to_path_buf(), why: why.into() }
}

impl<'a, F: ResultFiles + ?Sized> Results<'a, F> {
    pub(crate) fn read(files: &'a F) -> Result<Self> {
        let at = files.location();
        let bytes = files.read("summary.json").ok_or_else(|| invalid(at, "no summary.json (write one with `cablespace run --out DIR` or `cablespace volume --out DIR`)"))?;
        let summary: Summary = serde_json::from_slice(&bytes).map_err(|e| invalid(at, format!("summary.json is not a cablespace summary: {e}")))?;
        let scenario = scenario_of(&summary, at)?;
        let g = &summary.grid;
        if (g.nx, g.ny, g.nz) != (scenario.grid.nx, scenario.grid.ny, scenario.grid.nz) || g.spacing_m != scenario.grid.spacing {
            return Err(invalid(
                at,
                format!(
                    "summary.json's grid ({} × {} × {} nodes at {} m) is not the grid of its own config ({} × {} × {} at {} m): the file was changed",
                    g.nx, g.ny, g.nz, g.spacing_m, scenario.grid.nx, scenario.grid.ny, scenario.grid.nz, scenario.grid.spacing
                ),
            ));
        }
        let json = |name: &str| -> Result<Option<Value>> {
            match files.read(name) {
                None => Ok(None),
                Some(b) => match serde_json::from_slice::<Value>(&b) {
                    Ok(v) if v.is_object() => Ok(Some(v)),
                    Ok(_) => Err(invalid(at, format!("{name} is not a cablespace {name} (not a JSON object)"))),
                    Err(e) => Err(invalid(at, format!("{name} is not JSON: {e}"))),
                },
            }
        };
        // Every figure the page embeds must be the PNG its name says, whole.
        for name in PAGE_FIGURES {
            if let Some(b) = files.read(name)
                && let Err(why) = check_png(&b)
            {
                return Err(invalid(at, format!("{name} is not a PNG image ({why}; rewrite the directory with `cablespace run --out DIR`)")));
            }
        }
        // The counts and volumes the page states are the bitmask's.
        let mask = match files.read("workspace.npy") {
            Some(bytes) => Some(crate::export::read_mask_npy_bytes("workspace.npy", &bytes, &scenario.grid).map_err(|why| invalid(at, why))?),
            None => None,
        };
        if let Some(mask) = &mask {
            let count = |w: crate::sections::Workspace| mask.iter().filter(|m| w.contains(**m)).count() as u64;
            let (st, dy) = (count(crate::sections::Workspace::Static), count(crate::sections::Workspace::Dynamic));
            let cell = scenario.grid.cell_volume();
            let c = &summary.counts;
            let v = &summary.volume_m3;
            let off = |stated: f64, nodes: u64| (stated - nodes as f64 * cell).abs() > 1e-9 * (nodes as f64 * cell).max(cell);
            if c.static_ != st || c.dynamic != dy || off(v.static_, st) || off(v.dynamic, dy) {
                return Err(invalid(
                    at,
                    format!(
                        "summary.json says {} static and {} dynamic nodes ({} and {} m³), but workspace.npy holds {st} and {dy} ({} and {} m³): the files do not belong together",
                        c.static_, c.dynamic, v.static_, v.dynamic, st as f64 * cell, dy as f64 * cell
                    ),
                ));
            }
        }
        Ok(Results { files, summary, scenario, sections: json("sections.json")?, coverage: json("coverage.json")?, beyond: json("beyond.json")?, models: json("models.json")?, mask })
    }

    /// A figure of the results, when the run wrote it.
    fn image(&self, name: &'static str, caption: &'static str) -> Option<(Vec<u8>, &'static str, &'static str)> {
        self.files.read(name).map(|b| (b, name, caption))
    }

    fn figures(&self, page: &mut HtmlPage, wanted: &[(&'static str, &'static str)]) {
        let found: Vec<_> = wanted.iter().filter_map(|(n, c)| self.image(n, c)).collect();
        let images: Vec<Image<'_>> = found.iter().map(|(b, n, c)| Image { bytes: b, mime: "image/png", caption: c, file: Some(n) }).collect();
        page.figures(&images);
    }

    fn page(&self) -> HtmlPage {
        let s = &self.scenario;
        let title = match &s.site.name {
            Some(venue) => format!("Workspace report: {venue}"),
            None => "Workspace report".to_string(),
        };
        let mut page = HtmlPage::new(&title, &super::titles::robot_title(s));
        page.section("findings", "Findings");
        page.key_values(&self.headline());
        page.warnings(&self.warnings());
        self.rig(&mut page);
        self.workspace(&mut page);
        self.models(&mut page);
        self.coverage(&mut page);
        self.footprint(&mut page);
        self.maps(&mut page);
        if s.is_table1() {
            self.paper(&mut page);
        }
        page
    }

    /// The figures a reader asks for first.
    fn headline(&self) -> Vec<(String, String)> {
        let m = &self.summary;
        let mut rows = vec![
            ("static workspace".to_string(), format!("{} m³ ({} nodes)", thousands(m.volume_m3.static_, 1), thousands(m.counts.static_ as f64, 0))),
            ("dynamic workspace".to_string(), format!("{} m³ ({} nodes)", thousands(m.volume_m3.dynamic, 1), thousands(m.counts.dynamic as f64, 0))),
        ];
        if let Some(r) = m.dynamic_static_ratio {
            rows.push(("dynamic / static".to_string(), format!("{:.2} %", 100.0 * r)));
        }
        if let (Some(v), Some(n)) = (m.volume_m3.isotropic, m.counts.isotropic) {
            rows.push(("isotropic workspace".to_string(), format!("{} m³ ({} nodes)", thousands(v, 1), thousands(n as f64, 0))));
        }
        for row in self.coverage_rows() {
            if let Some(area) = num(row, &["dynamic", "area_m2"]) {
                let z = num(row, &["z_m"]).unwrap_or(f64::NAN);
                let pitch = num(row, &["dynamic", "pitch_covered_percent"]).map_or(String::new(), |p| format!(", {} of the pitch", pitch_share(p)));
                rows.push((format!("dynamic coverage at z = {} m", decimal(z, 2)), format!("{} m²{pitch}", thousands(area, 1))));
            }
        }
        if let Some(w) = &m.winch {
            rows.push(("largest cable tension needed".to_string(), format!("{} N ({})", thousands(w.max_tension_n, 1), w.load_cases)));
            let sf = self.scenario.robot.safety_factor;
            if sf != 1.0 {
                rows.push(("winch rating needed".to_string(), format!("{} N (safety factor {})", thousands(w.max_tension_n * sf, 1), trim(sf))));
            }
        }
        rows
    }

    /// What the reader must not miss: the limits that bind, what was not
    /// computed and why, and where the grid may cut the workspace.
    fn warnings(&self) -> Vec<String> {
        let m = &self.summary;
        let s = &self.scenario;
        let mut w = Vec::new();
        if let Some(c) = &m.cables {
            w.push(format!("Heavy cables ({} kg/m, {}): not computed: {}.", trim(c.linear_density_kg_m), c.model, c.not_computed));
        }
        if let Some(top) = self.sections.as_ref().and_then(|v| num(v, &["top_surface", "max_top_m"])) {
            let grid_top = s.grid.origin.z + (s.grid.nz.saturating_sub(1)) as f64 * s.grid.spacing;
            if top >= grid_top - 1e-9 {
                w.push(format!("The workspace reaches the grid's top layer (z = {} m): it may extend above the grid; raise grid.z to see how far.", trim(grid_top)));
            }
        }
        if let Some(winch) = &m.winch
            && winch.nodes_at_max > 0
            && (winch.max_tension_n - s.robot.tension_max).abs() <= 1e-3 * s.robot.tension_max.max(1.0)
        {
            w.push(format!(
                "The cable limit t_max = {} N binds: {} nodes need it (it bounds the workspace there; stronger winches move that boundary).",
                decimal(winch.max_tension_n, 1),
                thousands(winch.nodes_at_max as f64, 0)
            ));
        }
        for row in self.coverage_rows() {
            if let (Some(z), Some(gap)) = (num(row, &["z_m"]), num(row, &["dynamic", "pitch_uncovered_m2"]))
                && gap > 0.0
            {
                w.push(format!("At z = {} m, {} m² of the pitch is outside the dynamic workspace.", decimal(z, 2), thousands(gap, 1)));
            }
        }
        if let Some(c) = &m.capability
            && let Some(top) = c.limits.first()
        {
            let share = 100.0 * top.nodes as f64 / m.counts.static_.max(1) as f64;
            w.push(format!("The limit nearest most often over the static workspace: {} ({} nodes, {share:.1} %).", top.cables, thousands(top.nodes as f64, 0)));
        }
        for t in self.sections.as_ref().and_then(|v| v.get("transversals")).and_then(Value::as_array).into_iter().flatten() {
            let line = t.get("line").and_then(Value::as_str).unwrap_or("?");
            let points = num(t, &["finding", "points"]).unwrap_or(0.0);
            let at_max = num(t, &["finding", "at_t_max"]).unwrap_or(0.0);
            let case = t.get("binding_cases").and_then(Value::as_array).and_then(|c| c.first()).and_then(|c| c.get(0)).and_then(Value::as_str);
            if let Some(case) = case {
                w.push(format!("Along the {line} transversal the top is capped by the {case} case; a cable is at t_max at {} of {} points.", trim(at_max), trim(points)));
            }
        }
        w
    }

    fn rig(&self, page: &mut HtmlPage) {
        let s = &self.scenario;
        let r = &s.robot;
        page.section("rig", "The rig");
        let mut kv = vec![("rig".to_string(), s.rig.short_description())];
        if let Some(venue) = &s.site.name {
            kv.push(("venue".to_string(), venue.clone()));
        }
        kv.push(("platform mass".to_string(), format!("{} kg (g = {} m/s²)", trim(r.mass), trim(r.gravity))));
        kv.push(("cable tensions".to_string(), r.describe_tensions()));
        kv.push(("cables".to_string(), r.cable.describe()));
        if r.external_force != glam::DVec3::ZERO {
            let f = r.external_force;
            kv.push(("external force".to_string(), format!("({}, {}, {}) N", trim(f.x), trim(f.y), trim(f.z))));
        }
        kv.push(("required acceleration".to_string(), format!("{} m/s² along ±x, ±y, ±z", trim(s.motion.acceleration))));
        if let Some(wind) = &s.motion.wind {
            kv.push(("wind".to_string(), wind.describe()));
        }
        let g = &s.grid;
        let top = g.origin + glam::DVec3::new((g.nx - 1) as f64, (g.ny - 1) as f64, (g.nz - 1) as f64) * g.spacing;
        kv.push((
            "grid".to_string(),
            format!(
                "{} × {} × {} = {} nodes at {} m, x {} … {} m, y {} … {} m, z {} … {} m",
                g.nx,
                g.ny,
                g.nz,
                thousands(g.len() as f64, 0),
                trim(g.spacing),
                trim(g.origin.x),
                trim(top.x),
                trim(g.origin.y),
                trim(top.y),
                trim(g.origin.z),
                trim(top.z)
            ),
        ));
        if let Some(p) = &s.site.pitch {
            kv.push((
                "pitch".to_string(),
                format!("{} × {} m: x {} … {} m, y {} … {} m", decimal(p.x_m[1] - p.x_m[0], 2), decimal(p.y_m[1] - p.y_m[0], 2), trim(p.x_m[0]), trim(p.x_m[1]), trim(p.y_m[0]), trim(p.y_m[1])),
            ));
        }
        if !s.site.stands.is_empty() {
            kv.push(("stands".to_string(), format!("{} outlines, drawn on every plan view", s.site.stands.len())));
        }
        if let Some(h) = &s.site.working_heights {
            kv.push(("working heights".to_string(), h.iter().map(|z| format!("{} m", decimal(*z, 2))).collect::<Vec<_>>().join(", ")));
        }
        page.key_values(&kv);
        let mut pulleys = Table::new(["cable", "pulley x (m)", "y (m)", "z (m)"]);
        for (i, p) in self.summary.pulleys_m.iter().enumerate() {
            pulleys.row([format!("{}", i + 1), trim(p[0]), trim(p[1]), trim(p[2])]);
        }
        page.table(&pulleys.with_caption("Pulley exit points (the cables' upper ends)"));
    }

    fn workspace(&self, page: &mut HtmlPage) {
        let m = &self.summary;
        page.section("workspace", "Workspace volumes");
        let mut t = Table::new(["workspace", "nodes", "volume (m³)", "share of static"]);
        let share = |n: u64| if m.counts.static_ > 0 { format!("{:.2} %", 100.0 * n as f64 / m.counts.static_ as f64) } else { "–".to_string() };
        t.row(["static (hover)".to_string(), thousands(m.counts.static_ as f64, 0), thousands(m.volume_m3.static_, 1), share(m.counts.static_)]);
        t.row([format!("dynamic (a = {} m/s² along ±x, ±y, ±z)", trim(self.scenario.motion.acceleration)), thousands(m.counts.dynamic as f64, 0), thousands(m.volume_m3.dynamic, 1), share(m.counts.dynamic)]);
        if let (Some(n), Some(v)) = (m.counts.isotropic, m.volume_m3.isotropic) {
            t.row(["isotropic (a in every direction)".to_string(), thousands(n as f64, 0), thousands(v, 1), share(n)]);
        }
        if let (Some(n), Some(v)) = (m.counts.set, m.volume_m3.set) {
            t.row(["the configured acceleration set".to_string(), thousands(n as f64, 0), thousands(v, 1), share(n)]);
        }
        page.table(&t);
        let c = &m.counts;
        let mut cases = Table::new(["load case", "+x", "−x", "+y", "−y", "+z", "−z"]);
        cases.row(["feasible nodes".to_string(), n0(c.plus_x), n0(c.minus_x), n0(c.plus_y), n0(c.minus_y), n0(c.plus_z), n0(c.minus_z)]);
        page.table(&cases);
        page.note("Volumes count grid nodes × spacing³: each node stands for the cube of side s around it, which over-counts the boundary by about half a cell; they converge from above as the spacing shrinks.");
        if let Some(top) = &self.sections.as_ref().and_then(|v| v.get("top_surface")).cloned() {
            let mut kv = Vec::new();
            if let Some(c) = num(top, &["centre_top_m"]) {
                kv.push(("top of the dynamic workspace at the centre".to_string(), format!("{c:.2} m")));
            }
            if let Some(h) = num(top, &["max_top_m"]) {
                let at = top.get("max_top_at_m").and_then(Value::as_array).map(|a| a.iter().filter_map(Value::as_f64).map(|x| format!("{x:.1}")).collect::<Vec<_>>().join(", "));
                kv.push(("highest top".to_string(), format!("{h:.2} m{}", at.map_or(String::new(), |a| format!(" at ({a})")))));
            }
            page.key_values(&kv);
        }
        self.figures(
            page,
            &[
                ("view3d.png", "The workspace in 3-D"),
                ("top_surface_static.png", "Top surface of the static workspace"),
                ("top_surface_dynamic.png", "Top surface of the dynamic workspace"),
                ("top_surface_difference.png", "How much lower the dynamic top is than the static one"),
            ],
        );
        // Where each transversal runs, from its own data, so a venue can
        // place it.
        let lines: Vec<(String, &'static str)> = [("median", "transversal_median"), ("diagonal", "transversal_diagonal")]
            .iter()
            .filter_map(|(line, stem)| Some((self.transversal_caption(line, stem)?, *stem)))
            .collect();
        let found: Vec<(Vec<u8>, String, String)> = lines.iter().filter_map(|(c, stem)| Some((self.files.read(&format!("{stem}.png"))?, format!("{stem}.png"), c.clone()))).collect();
        let images: Vec<Image<'_>> = found.iter().map(|(b, n, c)| Image { bytes: b, mime: "image/png", caption: c, file: Some(n) }).collect();
        page.figures(&images);
    }

    /// "The median transversal: from (x, y) to (x, y), …" from the section's CSV.
    fn transversal_caption(&self, line: &str, stem: &str) -> Option<String> {
        let text = String::from_utf8(self.files.read(&format!("{stem}.csv"))?).ok()?;
        let mut rows = text.lines();
        let header: Vec<&str> = rows.next()?.split(',').collect();
        let (ix, iy) = (header.iter().position(|h| *h == "x_m")?, header.iter().position(|h| *h == "y_m")?);
        let point = |row: &str| -> Option<(f64, f64)> {
            let cells: Vec<&str> = row.split(',').collect();
            Some((cells.get(ix)?.parse().ok()?, cells.get(iy)?.parse().ok()?))
        };
        let body: Vec<&str> = rows.filter(|r| !r.is_empty()).collect();
        let (a, b) = (point(body.first()?)?, point(body.last()?)?);
        let how = if line == "median" { "parallel to x through the middle of the grid" } else { "along the grid's diagonal, from its lowest x and y corner" };
        Some(format!(
            "The {line} transversal section ({how}): the top of the workspaces from ({}, {}) to ({}, {}) m, and the tensions that cap it",
            decimal(a.0, 2),
            decimal(a.1, 2),
            decimal(b.0, 2),
            decimal(b.1, 2)
        ))
    }

    fn models(&self, page: &mut HtmlPage) {
        let Some(models) = &self.models else { return };
        page.section("model", "3-D models");
        let list: Vec<&Value> = models.get("workspaces").and_then(Value::as_array).map(|a| a.iter().collect()).unwrap_or_default();
        let mut t = Table::new(["workspace", "files", "triangles", "enclosed volume (m³)", "voxel volume (m³)"]);
        for m in &list {
            let name = m.get("name").and_then(Value::as_str).unwrap_or("?");
            let files: Vec<String> = ["glb", "stl"].iter().filter_map(|k| m.get(*k).and_then(Value::as_str)).map(String::from).collect();
            t.row([name.to_string(), files.join(", "), num(m, &["triangles"]).map_or("–".into(), |n| thousands(n, 0)), num(m, &["enclosed_volume_m3"]).map_or("–".into(), |v| thousands(v, 1)), num(m, &["voxel_volume_m3"]).map_or("–".into(), |v| thousands(v, 1))]);
        }
        page.table(&t);
        // The static and dynamic models in an interactive view (the
        // isotropic one is nearly the dynamic one: its file is beside).
        let embedded: Vec<(String, Vec<u8>)> = ["dynamic", "static"]
            .iter()
            .filter_map(|name| list.iter().find(|m| m.get("name").and_then(Value::as_str) == Some(name)))
            .filter_map(|m| m.get("glb").and_then(Value::as_str))
            .filter_map(|file| Some((file.trim_end_matches(".glb").to_string(), self.files.read(file)?)))
            .collect();
        if !embedded.is_empty() {
            use base64::Engine as _;
            page.raw("<div id=\"model-view\" class=\"model-view\"></div>");
            let models: Vec<String> = embedded
                .iter()
                .map(|(name, bytes)| format!("{{ name: {}, glb: \"{}\" }}", serde_json::Value::from(name.as_str()), base64::engine::general_purpose::STANDARD.encode(bytes)))
                .collect();
            page.script(VIEWER);
            page.script(&format!("CablespaceViewer.mount(document.getElementById(\"model-view\"), [{}]);", models.join(", ")));
        }
        page.note("The .glb files (workspace surface, masts, pulleys, ground) open in any glTF viewer, e.g. by dragging them onto a browser-based one or in Blender; the .stl files (the surface alone) in CAD tools. The surface lies half a grid spacing outside the outermost workspace nodes (so its volume compares with nodes × spacing³): it reaches that far below the ground too.");
    }

    fn coverage_rows(&self) -> Vec<&Value> {
        self.coverage.as_ref().and_then(|c| c.get("rows")).and_then(Value::as_array).map(|r| r.iter().collect()).unwrap_or_default()
    }

    fn coverage(&self, page: &mut HtmlPage) {
        let rows = self.coverage_rows();
        if rows.is_empty() {
            return;
        }
        page.section("coverage", "Coverage at working heights");
        let pitch = rows.iter().any(|r| num(r, &["dynamic", "pitch_covered_percent"]).is_some());
        let mut header = vec!["z (m)", "dynamic area (m²)", "x extent (m)", "y extent (m)", "largest rectangle (m)", "static area (m²)"];
        if pitch {
            header.push("pitch covered");
        }
        let mut t = Table::new(header);
        for r in rows {
            let d = r.get("dynamic");
            let extent = |k: &str| d.and_then(|d| d.get(k)).and_then(Value::as_array).map_or("–".to_string(), |a| span(a));
            let rect = d.and_then(|d| d.get("largest_rectangle")).map_or("–".to_string(), |rect| {
                let side = |k: &str| rect.get(k).and_then(Value::as_array).and_then(|a| Some(a.get(1)?.as_f64()? - a.first()?.as_f64()?));
                match (side("x_m"), side("y_m")) {
                    (Some(a), Some(b)) => format!("{a:.2} × {b:.2}"),
                    _ => "–".to_string(),
                }
            });
            let mut row = vec![
                decimal(num(r, &["z_m"]).unwrap_or(f64::NAN), 2),
                num(r, &["dynamic", "area_m2"]).map_or("–".into(), |a| thousands(a, 1)),
                extent("x_extent_m"),
                extent("y_extent_m"),
                rect,
                num(r, &["static", "area_m2"]).map_or("–".into(), |a| thousands(a, 1)),
            ];
            if pitch {
                row.push(num(r, &["dynamic", "pitch_covered_percent"]).map_or("–".into(), pitch_share));
            }
            t.row(row);
        }
        page.table(&t);
        self.figures(page, &[("coverage.png", "Horizontal sections of the workspaces at the working heights")]);
    }

    fn footprint(&self, page: &mut HtmlPage) {
        let fp = self.sections.as_ref().and_then(|v| v.get("footprint"));
        let rows: Vec<&Value> = fp.and_then(|f| f.get("rows")).and_then(Value::as_array).map(|r| r.iter().collect()).unwrap_or_default();
        if rows.is_empty() && self.files.read("footprints.png").is_none() {
            return;
        }
        page.section("footprint", "Ground footprint and mast height");
        if !rows.is_empty() {
            let mut t = Table::new(["mast height H (m)", "dynamic area (m²)", "dynamic side (m)", "static area (m²)", "static side (m)"]);
            let rig_h = self.scenario.rig.mast_height();
            for r in rows {
                let side = |w: &str| num(r, &[w, "side_m"]).map_or("–".to_string(), |s| format!("{s:.2}"));
                let h = num(r, &["H_m"]).unwrap_or(f64::NAN);
                let this = if (h - rig_h).abs() < 1e-6 { " (this rig)" } else { "" };
                t.row([
                    format!("{}{this}", decimal(h, 2)),
                    num(r, &["dynamic", "area_m2"]).map_or("–".into(), |a| thousands(a, 1)),
                    side("dynamic"),
                    num(r, &["static", "area_m2"]).map_or("–".into(), |a| thousands(a, 1)),
                    side("static"),
                ]);
            }
            page.table(&t);
            page.note("Side: the footprint's width along x through the rig's centre (the side of a near-rectangular footprint, area / bounding box ≥ 0.99; of another shape, its chord there); '–' where the centre is outside the footprint.");
        }
        self.figures(page, &[("footprints.png", "Ground footprints (z = 0) for a range of mast heights"), ("footprint_vs_height.png", "Footprint area and side against mast height")]);
    }

    fn maps(&self, page: &mut HtmlPage) {
        let m = &self.summary;
        if m.capability.is_some() || self.beyond.is_some() {
            page.section("capability", "Capability and the isotropic workspace");
            let mut kv = Vec::new();
            if let Some(c) = &m.capability {
                if let Some(med) = c.median_a_m_s2 {
                    kv.push(("median capability a_max over the static workspace".to_string(), format!("{med:.3} m/s²")));
                }
                kv.push(("largest a_max".to_string(), format!("{:.3} m/s² at ({:.1}, {:.1}, {:.1})", c.max_a_m_s2, c.max_at_m[0], c.max_at_m[1], c.max_at_m[2])));
            }
            if let Some(b) = &self.beyond
                && let Some(n) = num(b, &["six_axis_only_nodes"])
            {
                kv.push(("six-axis nodes that fail some other direction".to_string(), format!("{} ({} m³)", thousands(n, 0), thousands(num(b, &["six_axis_only_m3"]).unwrap_or(f64::NAN), 1))));
            }
            page.key_values(&kv);
            if let Some(c) = m.capability.as_ref().filter(|c| !c.limits.is_empty()) {
                let mut t = Table::new(["limits of the nearest facet", "nodes", "share of static"]);
                for l in c.limits.iter().take(6) {
                    t.row([l.cables.clone(), thousands(l.nodes as f64, 0), format!("{:.1} %", 100.0 * l.nodes as f64 / m.counts.static_.max(1) as f64)]);
                }
                page.table(&t);
            }
            self.figures(
                page,
                &[
                    ("capability.png", "Capability a_max: the acceleration each pose sustains in every direction"),
                    ("limits.png", "Which cables limit the capability"),
                    ("isotropic_difference.png", "Where the isotropic workspace is smaller than the six-axis one"),
                    ("isotropic_difference_top.png", "Six-axis nodes that fail some other direction, per column"),
                    ("isotropic_volume_vs_a.png", "Isotropic workspace volume against the acceleration"),
                ],
            );
        }
        if let Some(w) = &m.winch {
            page.section("winch", "Winch sizing");
            let mut kv = vec![
                ("load cases".to_string(), w.load_cases.clone()),
                ("largest tension needed".to_string(), format!("{} N at ({:.1}, {:.1}, {:.1})", thousands(w.max_tension_n, 1), w.max_at_m[0], w.max_at_m[1], w.max_at_m[2])),
                ("nodes needing it".to_string(), thousands(w.nodes_at_max as f64, 0)),
                ("median, 95th percentile".to_string(), format!("{} N, {} N", thousands(w.median_tension_n, 1), thousands(w.p95_tension_n, 1))),
                ("over".to_string(), format!("{} nodes", thousands(w.nodes as f64, 0))),
            ];
            let sf = self.scenario.robot.safety_factor;
            if sf != 1.0 {
                kv.push(("winch rating needed (× safety factor)".to_string(), format!("{} N: cables are held to the rating / {} ({} N configured)", thousands(w.max_tension_n * sf, 1), trim(sf), crate::geometry::per_cable(&self.scenario.robot.cable_rating()))));
            }
            if let Some(t) = w.max_torque_nm {
                kv.push(("winch torque".to_string(), format!("{} N·m", thousands(t, 1))));
            }
            if let Some(p) = w.max_power_w {
                kv.push(("winch power".to_string(), format!("{} W", thousands(p, 0))));
            }
            page.key_values(&kv);
            page.note("The tension is the minimum 2-norm distribution's largest cable tension (the distribution a controller that spreads the load evenly commands).");
            self.figures(page, &[("winch.png", "The largest cable tension each pose needs over the load cases")]);
        }
    }

    /// Table 1 only: every published figure the results reproduce.
    fn paper(&self, page: &mut HtmlPage) {
        page.section("paper", "Against the paper (Table 1)");
        page.paragraph("Yu, Qiu & Su, Dynamic workspace of a high-speed cable-driven camera robot, Engineering Mechanics 30(11), 2013: the published figures for this robot, and these results.");
        let mut t = Table::new(["paper", "these results"]);
        t.numeric = vec![false, false];
        if let Some(r) = self.summary.dynamic_static_ratio {
            t.row(["dynamic / static volume 81.4 %".to_string(), format!("{:.2} % at {} m", 100.0 * r, trim(self.scenario.grid.spacing))]);
        }
        let fp = self.sections.as_ref().and_then(|v| v.get("footprint"));
        if let Some(s4) = fp.and_then(|f| num(f, &["side_at_4_m"])) {
            t.row(["footprint side 48 m at H = 4 m".to_string(), format!("{s4:.2} m")]);
        }
        if let Some(s15) = fp.and_then(|f| num(f, &["side_at_15_m"])) {
            t.row(["footprint side 45 m at H = 15 m".to_string(), format!("{s15:.2} m (not reproduced: docs/paper.md)")]);
        }
        if let Some(c) = fp.and_then(|f| num(f, &["area_change_4_to_15_percent"])) {
            t.row(["footprint area −12 % from H = 4 m to 15 m".to_string(), format!("{c:.1} % (not reproduced: docs/paper.md)")]);
        }
        if let Some(h) = fp.and_then(|f| num(f, &["rectangular_from_m"])) {
            t.row(["footprint a rectangle for H > 4 m".to_string(), format!("area / bounding box ≥ 0.99 from H = {} m", trim(h))]);
        }
        if let Some(a) = self.sections.as_ref().and_then(|v| num(v, &["top_surface", "max_asymmetry_m"])) {
            t.row(["top surface symmetric about the central axis".to_string(), format!("largest change under the rig's symmetries {a:.2} m")]);
        }
        page.table(&t);
    }
}

/// The scenario summary.json was computed from (validated again, so a
/// hand-edited summary is refused as its config would be).
fn scenario_of(summary: &Summary, at: &Path) -> Result<Scenario> {
    let text = toml::to_string(&summary.config).map_err(|e| invalid(at, format!("summary.json's config cannot be read back: {e}")))?;
    let name = format!("{}", at.join("summary.json").display());
    crate::config::load(crate::config::Source::Text { name: &name, text: &text }, &[])
}

/// The number at `path` in `v`.
pub(crate) fn num(v: &Value, path: &[&str]) -> Option<f64> {
    path.iter().try_fold(v, |v, k| v.get(k))?.as_f64()
}

/// "a … b" of a two-number JSON array, to the centimetre.
fn span(a: &[Value]) -> String {
    match (a.first().and_then(Value::as_f64), a.get(1).and_then(Value::as_f64)) {
        (Some(lo), Some(hi)) => format!("{lo:.2} … {hi:.2}"),
        _ => "–".to_string(),
    }
}

/// `x` rounded to `places` decimals, without trailing zeros (3.6, not
/// 3.5999999999999996 or 3.60).
pub(crate) fn decimal(x: f64, places: usize) -> String {
    if !x.is_finite() {
        return "–".to_string();
    }
    let s = format!("{x:.places$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" { "0".to_string() } else { s }
}

/// A share of the pitch, %, to one decimal rounded down: a gap never reads
/// as 100.0 % (99.97 % is "99.9 %").
pub(crate) fn pitch_share(p: f64) -> String {
    if !p.is_finite() {
        return "–".to_string();
    }
    format!("{:.1} %", (p * 10.0).floor() / 10.0)
}

/// The shortest decimal of a configured value (15, 0.5, 26.5).
pub(crate) fn trim(x: f64) -> String {
    crate::config::num(x)
}

fn n0(n: u64) -> String {
    thousands(n as f64, 0)
}

/// `x` to `decimals` places with thousands separators: 30,309.8.
pub(crate) fn thousands(x: f64, decimals: usize) -> String {
    if !x.is_finite() {
        return "–".to_string();
    }
    let s = format!("{:.*}", decimals, x.abs());
    let (int, frac) = s.split_once('.').map_or((s.as_str(), None), |(i, f)| (i, Some(f)));
    let mut grouped = String::new();
    for (i, c) in int.chars().enumerate() {
        if i > 0 && (int.len() - i).is_multiple_of(3) {
            grouped.push(',');
        }
        grouped.push(c);
    }
    let sign = if x < 0.0 && s.chars().any(|c| c.is_ascii_digit() && c != '0') { "−" } else { "" };
    match frac {
        Some(f) => format!("{sign}{grouped}.{f}"),
        None => format!("{sign}{grouped}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thousands_groups_digits_and_keeps_the_sign() {
        assert_eq!(thousands(30309.75, 1), "30,309.8");
        assert_eq!(thousands(197309.0, 0), "197,309");
        assert_eq!(thousands(999.0, 0), "999");
        assert_eq!(thousands(-1234.5, 1), "−1,234.5");
        assert_eq!(thousands(-0.01, 1), "0.0");
        assert_eq!(thousands(f64::NAN, 1), "–");
    }

    #[test]
    fn a_pitch_with_a_gap_never_reads_as_covered() {
        assert_eq!(pitch_share(99.97), "99.9 %");
        assert_eq!(pitch_share(100.0), "100.0 %");
        assert_eq!(pitch_share(81.64), "81.6 %");
        assert_eq!(pitch_share(0.04), "0.0 %");
    }
}
