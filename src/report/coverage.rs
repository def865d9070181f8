//! Coverage at working heights as files: `coverage.csv`/`.json` (one row per
//! height, both workspaces) and `coverage.png` (the section at each height
//! with its largest rectangle and the site's pitch and stands).

use serde::Serialize;

use super::titles::robot_title;
use super::{Rasterizer, extent, write_figure};
use crate::backend::Engine;
use crate::config::Scenario;
use crate::error::Result;
use crate::output::OutputDir;
use crate::progress::Progress;
use crate::render::colorize::FieldImage;
use crate::render::overlay::{self, Outline};
use crate::render::{BACKGROUND, Colormap};
use crate::sections::Workspace;
use crate::sections::coverage::{self, CoverageRow, PlaneCoverage};

const GREY: [u8; 4] = [176, 176, 176, 255];
const BLUE: [u8; 4] = [48, 104, 176, 255];

/// What `coverage.json` holds.
#[derive(Debug, Clone, Serialize)]
pub struct CoverageFindings {
    /// The effective configuration the sections were taken of (rig, loads,
    /// wind, safety factor, site), to reproduce them.
    pub config: crate::config::Config,
    /// The pitch, when the site has one.
    pub pitch: Option<crate::site::Rect>,
    pub rows: Vec<CoverageRow>,
}

/// Sections at `heights` (spacing `spacing`), their files and figure.
pub fn write_coverage(base: &Scenario, heights: &[f64], spacing: f64, engine: &Engine, out: &OutputDir, progress: &dyn Progress) -> Result<CoverageFindings> {
    let raster = Rasterizer::new(engine)?;
    progress.set_length(heights.len() as u64);
    let colors = Colormap::categorical("coverage", &[BACKGROUND, GREY, BLUE]);
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let mut extent_xy = None;
    for &z in heights {
        let (row, plane, masks) = coverage::section(base, z, spacing, engine)?;
        let g = plane.grid;
        let field: Vec<f32> = masks
            .iter()
            .map(|&m| if Workspace::Dynamic.contains(m) { 2.0 } else if Workspace::Static.contains(m) { 1.0 } else { 0.0 })
            .collect();
        let (w, h) = FieldImage::size_for(g.nx, g.ny, 300);
        let image = FieldImage { field: &field, nx: g.nx, ny: g.ny, width: w, height: h, range: (0.0, 2.0), colormap: &colors, categorical: true };
        let mut r = raster.colorize(&image)?;
        let (xr, yr) = extent(&plane);
        let mut outlines = overlay::site_outlines(&base.site);
        outlines.extend(row.dynamic.largest_rectangle.iter().map(|rect| Outline::rect(rect, overlay::RECTANGLE)));
        overlay::draw(&mut r, &xr, &yr, &outlines);
        let caption = match row.dynamic.largest_rectangle {
            Some(rect) => format!("z = {z} m: rectangle {:.1} × {:.1} m", rect.width(), rect.depth()),
            None => format!("z = {z} m: no dynamic workspace"),
        };
        panels.push((r, caption));
        extent_xy.get_or_insert((xr, yr));
        rows.push(row);
        progress.inc(1);
    }
    let mut csv = csv_header();
    rows.iter().for_each(|r| csv.push_str(&csv_line(r)));
    out.write("coverage.csv", csv.as_bytes())?;
    let findings = CoverageFindings { config: base.config(), pitch: base.site.pitch, rows };
    out.write_json("coverage.json", &findings)?;
    if let Some((xr, yr)) = extent_xy {
        let mut legend = vec![(BLUE, "dynamic workspace"), (GREY, "static only"), (overlay::RECTANGLE.color, "largest dynamic rectangle")];
        legend.extend(overlay::site_legend(&base.site));
        let title = format!("Coverage at working heights: horizontal sections of the workspace\n{}", robot_title(&base.with_plane_grid(0.0, spacing)?));
        let fig = crate::render::figure::grid_figure(&panels, 3, xr, yr, &legend, &title)?;
        write_figure(out, "coverage", &fig)?;
    }
    Ok(findings)
}

const FIELDS: [&str; 14] = [
    "area_m2",
    "x_min_m",
    "x_max_m",
    "y_min_m",
    "y_max_m",
    "chord_x_m",
    "chord_y_m",
    "rect_x_min_m",
    "rect_x_max_m",
    "rect_y_min_m",
    "rect_y_max_m",
    "rect_area_m2",
    "pitch_covered_percent",
    "pitch_uncovered_m2",
];

fn csv_header() -> String {
    let mut h = vec!["z_m".to_string(), "spacing_m".to_string()];
    for ws in ["dynamic", "static"] {
        h.extend(FIELDS.iter().map(|f| format!("{ws}_{f}")));
    }
    h.join(",") + "\n"
}

fn fields(c: &PlaneCoverage) -> Vec<String> {
    let o = |v: Option<f64>| v.map(|v| format!("{v:.4}")).unwrap_or_default();
    let rect = c.largest_rectangle;
    vec![
        format!("{:.4}", c.area_m2),
        o(c.x_extent_m.map(|e| e[0])),
        o(c.x_extent_m.map(|e| e[1])),
        o(c.y_extent_m.map(|e| e[0])),
        o(c.y_extent_m.map(|e| e[1])),
        o(c.chord_x_m),
        o(c.chord_y_m),
        o(rect.map(|r| r.x_m[0])),
        o(rect.map(|r| r.x_m[1])),
        o(rect.map(|r| r.y_m[0])),
        o(rect.map(|r| r.y_m[1])),
        o(rect.map(|r| r.area())),
        o(c.pitch_covered_percent),
        o(c.pitch_uncovered_m2),
    ]
}

fn csv_line(r: &CoverageRow) -> String {
    let mut cells = vec![format!("{}", r.z_m), format!("{}", r.spacing_m)];
    cells.extend(fields(&r.dynamic));
    cells.extend(fields(&r.static_));
    cells.join(",") + "\n"
}
