//! The ground footprint versus mast height (paper Fig. 6): one ground grid
//! per mast height, `footprint_sweep.csv`/`.json`, the footprints side by
//! side and their area, side and fill against the height.

use plotters::style::RGBColor;
use serde::Serialize;

use super::titles::title_without_height;
use super::{Rasterizer, extent, legend_with_site, with_site, write_figure};
use crate::backend::Engine;
use crate::config::Scenario;
use crate::error::Result;
use crate::output::OutputDir;
use crate::progress::Progress;
use crate::render::colorize::FieldImage;
use crate::render::figure::{self, Figure, Panel, Series};
use crate::render::{BACKGROUND, Colormap};
use crate::sections::Workspace;
use crate::sections::footprint::{self, FootprintRow};

#[derive(Debug, Clone, Serialize)]
pub struct FootprintFindings {
    pub rows: Vec<FootprintRow>,
    /// Dynamic footprint side along the median at H = 4 m and H = 15 m, when swept.
    pub side_at_4_m: Option<f64>,
    pub side_at_15_m: Option<f64>,
    /// Dynamic footprint area change from H = 4 m to H = 15 m, %.
    pub area_change_4_to_15_percent: Option<f64>,
    /// Lowest swept H from which every taller mast gives bbox_fill ≥ 0.99 (dynamic).
    pub rectangular_from_m: Option<f64>,
}

const GREY: [u8; 4] = [176, 176, 176, 255];
const BLUE: [u8; 4] = [48, 104, 176, 255];

/// The footprint sweep: data files and figures.
pub fn write_footprint_sweep(base: &Scenario, heights: &[f64], spacing: f64, engine: &Engine, raster: &Rasterizer, out: &OutputDir, progress: &dyn Progress) -> Result<FootprintFindings> {
    progress.set_length(heights.len() as u64);
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let mut extent_xy = None;
    let colors = Colormap::categorical("footprint", &[BACKGROUND, GREY, BLUE]);
    for &h in heights {
        let s = footprint::ground_scenario(base, h, spacing)?;
        let (row, masks) = footprint::ground_footprint(&s, engine)?;
        rows.push(row);
        // 0 outside, 1 static only, 2 dynamic.
        let field: Vec<f32> = masks
            .iter()
            .map(|&m| if Workspace::Dynamic.contains(m) { 2.0 } else if Workspace::Static.contains(m) { 1.0 } else { 0.0 })
            .collect();
        let (w, hh) = FieldImage::size_for(s.grid.nx, s.grid.ny, 170);
        let image = FieldImage { field: &field, nx: s.grid.nx, ny: s.grid.ny, width: w, height: hh, range: (0.0, 2.0), colormap: &colors, categorical: true };
        let (xr, yr) = extent(&s);
        let (r, xr, yr) = with_site(raster.colorize(&image)?, base, &xr, &yr);
        panels.push((r, format!("H = {h} m")));
        extent_xy.get_or_insert((xr, yr));
        progress.inc(1);
    }
    let mut csv = String::from(FootprintRow::csv_header());
    rows.iter().for_each(|r| csv.push_str(&r.csv_line()));
    out.write("footprint_sweep.csv", csv.as_bytes())?;
    out.write_json("footprint_sweep.json", &rows)?;
    if let Some((xr, yr)) = extent_xy {
        let legend = legend_with_site(&[(BLUE, "dynamic workspace"), (GREY, "static only")], base);
        let title = format!("Ground footprint (z = 0) versus mast height{}, grid {spacing} m\n{}", base.paper("Fig. 6"), title_without_height(base));
        let fig = figure::grid_figure(&panels, 6, xr, yr, &legend, &title)?;
        write_figure(out, "footprints", &fig)?;
    }
    write_figure(out, "footprint_vs_height", &footprint_figure(&rows, &title_without_height(base))?)?;
    Ok(footprint_findings(rows))
}

/// The paper's questions of a sweep: the sides at H = 4 and 15 m, the area
/// change between them, and from which height the footprint is a rectangle.
fn footprint_findings(rows: Vec<FootprintRow>) -> FootprintFindings {
    let at = |h: f64| rows.iter().find(|r| (r.h_m - h).abs() < 1e-9);
    let side = |h: f64| at(h).and_then(|r| r.dynamic.side_m);
    let area_change = match (at(4.0), at(15.0)) {
        (Some(a), Some(b)) if a.dynamic.area_m2 > 0.0 => Some(100.0 * (b.dynamic.area_m2 / a.dynamic.area_m2 - 1.0)),
        _ => None,
    };
    let mut rectangular_from = None;
    for r in rows.iter().rev() {
        if r.dynamic.bbox_fill.is_some_and(|f| f >= 0.99) {
            rectangular_from = Some(r.h_m);
        } else {
            break;
        }
    }
    let (side_at_4_m, side_at_15_m) = (side(4.0), side(15.0));
    FootprintFindings { rows, side_at_4_m, side_at_15_m, area_change_4_to_15_percent: area_change, rectangular_from_m: rectangular_from }
}

fn footprint_figure(rows: &[FootprintRow], title: &str) -> Result<Figure> {
    // The dynamic curve is the wider, drawn under the static one: where
    // they coincide (a fill of 1 for both), both stay visible.
    let series = |f: &dyn Fn(&FootprintRow) -> Option<f64>, label: &str, color: RGBColor| Series {
        label: label.into(),
        points: rows.iter().filter_map(|r| f(r).map(|v| (r.h_m, v))).collect(),
        color,
        dashed: false,
        width: if label == "dynamic" { 5 } else { 2 },
    };
    let (blue, grey, red) = (RGBColor(48, 104, 176), RGBColor(140, 140, 140), RGBColor(200, 60, 40));
    let area = Panel {
        x_label: "mast height H (m)".into(),
        y_label: "footprint area (m²)".into(),
        series: vec![series(&|r| Some(r.dynamic.area_m2), "dynamic", blue), series(&|r| Some(r.static_.area_m2), "static", grey)],
    };
    let side = Panel {
        x_label: "mast height H (m)".into(),
        y_label: "side along the median (m)".into(),
        series: vec![series(&|r| r.dynamic.side_m, "dynamic", blue), series(&|r| r.static_.side_m, "static", grey)],
    };
    let fill = Panel {
        x_label: "mast height H (m)".into(),
        y_label: "area / bounding-box area".into(),
        series: vec![series(&|r| r.dynamic.bbox_fill, "dynamic", blue), series(&|r| r.static_.bbox_fill, "static", grey), Series { label: "0.99".into(), points: vec![(rows.first().map_or(0.0, |r| r.h_m), 0.99), (rows.last().map_or(1.0, |r| r.h_m), 0.99)], color: red, dashed: true, width: 2 }],
    };
    figure::line_figure(&[area, side, fill], &format!("Ground footprint (z = 0) versus mast height\n{title}"), 900, 280)
}
