//! What sag does to a rig (`cablespace sag`): the workspace with heavy
//! cables against the same rig with straight massless ones, side by side,
//! and the volumes over a range of cable densities.
//!
//! Files: `sag_top_surface.png` (the dynamic top surface of both and their
//! difference), `sag_footprint.png` (the ground footprints and where they
//! differ), `sag_volume.png` (static and dynamic volume against density),
//! `sag.csv` (one row per density) and `sag.json` (everything).

use plotters::style::RGBColor;
use serde::Serialize;

use super::titles::robot_title;
use super::{Rasterizer, extent, finite_range, legend_with_site, with_site, write_figure};
use crate::backend::{Engine, EvalOptions};
use crate::config::Scenario;
use crate::error::Result;
use crate::output::OutputDir;
use crate::progress::Progress;
use crate::render::figure::{self, ColorBar, Panel, Series};
use crate::render::colorize::FieldImage;
use crate::render::{BACKGROUND, Colormap};
use crate::sections::Workspace;
use crate::sections::footprint;
use crate::sections::top_surface::TopSurface;

/// One density of the sweep.
#[derive(Debug, Clone, Serialize)]
pub struct DensityRow {
    pub linear_density_kg_m: f64,
    pub static_m3: f64,
    pub dynamic_m3: f64,
    /// Dynamic / static.
    pub ratio: Option<f64>,
    /// The dynamic ground footprint's area and its chord along x through
    /// the rig's centre, m², m.
    pub footprint_m2: f64,
    pub footprint_side_m: Option<f64>,
}

/// Where the dynamic workspace moved.
#[derive(Debug, Clone, Serialize)]
pub struct SagFindings {
    pub linear_density_kg_m: f64,
    pub grid_spacing_m: f64,
    pub footprint_spacing_m: f64,
    /// The rig's own density first if it is in the sweep, 0 (straight) always.
    pub densities: Vec<DensityRow>,
    /// Nodes of the dynamic workspace only with straight cables, only with
    /// heavy ones, and in both.
    pub dynamic_lost_nodes: u64,
    pub dynamic_gained_nodes: u64,
    pub dynamic_common_nodes: u64,
    /// The top surface with heavy cables minus the straight one, over the
    /// columns where both exist: its least and largest value, m, and where.
    pub top_lowered_most_m: Option<f64>,
    pub top_lowered_most_at_m: Option<[f64; 2]>,
    pub top_raised_most_m: Option<f64>,
    pub top_raised_most_at_m: Option<[f64; 2]>,
    /// The grid column nearest the middle of the grid, (x, y), m, and the
    /// top there, straight and heavy, m.
    pub centre_at_m: [f64; 2],
    pub centre_top_straight_m: Option<f64>,
    pub centre_top_sagging_m: Option<f64>,
    /// Ground footprint nodes: straight only, heavy only, both.
    pub footprint_lost_nodes: u64,
    pub footprint_gained_nodes: u64,
    pub footprint_common_nodes: u64,
}

const LOST: [u8; 4] = [200, 60, 40, 255];
const GAINED: [u8; 4] = [40, 150, 70, 255];
const BOTH: [u8; 4] = [48, 104, 176, 255];

/// Evaluate `heavy` (heavy cables) and the same rig with straight cables,
/// and each density of `densities`; write the figures and data to `out`.
pub fn write_sag_effect(heavy: &Scenario, densities: &[f64], footprint_spacing: f64, engine: &Engine, out: &OutputDir, progress: &dyn Progress) -> Result<SagFindings> {
    let rho = heavy.robot.cable.linear_density;
    let straight = heavy.with_cable_density(0.0)?;
    let raster = Rasterizer::new(engine)?;
    let g = heavy.grid;
    progress.set_length(densities.len() as u64 + 3);

    // The density sweep (the rig's own density and 0 included).
    let mut all: Vec<f64> = densities.iter().copied().chain([0.0, rho]).collect();
    all.sort_by(f64::total_cmp);
    all.dedup();
    let mut rows = Vec::new();
    let masks_at = |d: f64| -> Result<(Vec<u8>, DensityRow)> {
        let s = heavy.with_cable_density(d)?;
        let ev = engine.evaluate(&s, EvalOptions::default(), &crate::progress::Silent)?;
        let c = ev.volume.counts();
        let ground = s.with_ground_grid(footprint_spacing)?;
        let (row, _) = footprint::ground_footprint(&ground, engine)?;
        progress.inc(1);
        let cell = g.cell_volume();
        Ok((
            ev.volume.data,
            DensityRow {
                linear_density_kg_m: d,
                static_m3: c.static_ as f64 * cell,
                dynamic_m3: c.dynamic as f64 * cell,
                ratio: (c.static_ > 0).then(|| c.dynamic as f64 / c.static_ as f64),
                footprint_m2: row.dynamic.area_m2,
                footprint_side_m: row.dynamic.side_m,
            },
        ))
    };
    let mut straight_masks = Vec::new();
    let mut heavy_masks = Vec::new();
    for &d in &all {
        let (m, row) = masks_at(d)?;
        if d == 0.0 {
            straight_masks = m;
        } else if d == rho {
            heavy_masks = m;
        }
        rows.push(row);
    }
    if rho == 0.0 {
        heavy_masks = straight_masks.clone();
    }
    let (mut lost, mut gained, mut common) = (0u64, 0u64, 0u64);
    for (a, b) in straight_masks.iter().zip(&heavy_masks) {
        match (Workspace::Dynamic.contains(*a), Workspace::Dynamic.contains(*b)) {
            (true, true) => common += 1,
            (true, false) => lost += 1,
            (false, true) => gained += 1,
            _ => {}
        }
    }

    // Top surfaces and their difference.
    let title_robot = robot_title(heavy);
    // From the masks where the f64 CPU backend made them (the same bits).
    let cpu = matches!(engine.device, crate::backend::Device::Cpu);
    let tops = [
        TopSurface::compute_from(&straight, cpu.then_some(&straight_masks[..])),
        TopSurface::compute_from(heavy, cpu.then_some(&heavy_masks[..])),
    ];
    let heights = tops.each_ref().map(|t| t.heights(Workspace::Dynamic));
    let diff: Vec<f32> = heights[1].iter().zip(&heights[0]).map(|(b, a)| b - a).collect();
    let (xr, yr) = extent(heavy);
    let (w, h) = FieldImage::size_for(g.nx, g.ny, 420);
    let viridis = Colormap::viridis();
    let (lo, hi) = finite_range(heights[0].iter().chain(heights[1].iter()));
    let mut figures = Vec::new();
    for (k, label) in ["straight massless cables", "heavy cables"].iter().enumerate() {
        let image = FieldImage { field: &heights[k], nx: g.nx, ny: g.ny, width: w, height: h, range: (lo, hi), colormap: &viridis, categorical: false };
        let (r, px, py) = with_site(raster.colorize(&image)?, heavy, &xr, &yr);
        let bar = ColorBar { colormap: &viridis, range: (lo as f64, hi as f64), label: "top height z (m)" };
        let legend = legend_with_site(&[(BACKGROUND, "no dynamic workspace in the column")], heavy);
        let title = if k == 0 { format!("Top of the dynamic workspace with {label}") } else { format!("… with {label} ({rho} kg/m)") };
        figures.push(figure::map_figure(&r, px, py, Some(bar), &legend, &title)?);
    }
    let spread = diff.iter().filter(|v| v.is_finite()).fold(1e-3f32, |m, v| m.max(v.abs()));
    let diverging = Colormap::diverging();
    let image = FieldImage { field: &diff, nx: g.nx, ny: g.ny, width: w, height: h, range: (-spread, spread), colormap: &diverging, categorical: false };
    let (r, px, py) = with_site(raster.colorize(&image)?, heavy, &xr, &yr);
    let bar = ColorBar { colormap: &diverging, range: (-spread as f64, spread as f64), label: "heavy − straight top (m)" };
    let legend = legend_with_site(&[(BACKGROUND, "column empty in one of the two")], heavy);
    figures.push(figure::map_figure(&r, px, py, Some(bar), &legend, &format!("Where sag moves the top (blue: lower, red: higher)\n{title_robot}"))?);
    write_figure(out, "sag_top_surface", &figure::stack_vertically(&figures))?;
    progress.inc(1);
    let (ci, cj) = (g.nx / 2, g.ny / 2);
    let centre = |t: &TopSurface| t.dynamic[g.index(ci, cj, 0)].map(|c| c.refined_m);
    let extreme = |better: fn(f32, f32) -> bool| {
        let mut best: Option<(f32, usize)> = None;
        for (n, v) in diff.iter().enumerate().filter(|(_, v)| v.is_finite()) {
            if best.is_none_or(|(b, _)| better(*v, b)) {
                best = Some((*v, n));
            }
        }
        best.map(|(v, n)| {
            let p = g.position(n);
            (v as f64, [p.x, p.y])
        })
    };
    let lowered = extreme(|a, b| a < b);
    let raised = extreme(|a, b| a > b);

    // Ground footprints.
    let grounds = [straight.with_ground_grid(footprint_spacing)?, heavy.with_ground_grid(footprint_spacing)?];
    let ground_masks: Vec<Vec<u8>> =
        grounds.iter().map(|s| engine.evaluate(s, EvalOptions::default(), &crate::progress::Silent).map(|e| e.volume.data)).collect::<Result<_>>()?;
    let gg = grounds[0].grid;
    let (mut f_lost, mut f_gained, mut f_common) = (0u64, 0u64, 0u64);
    let field: Vec<f32> = ground_masks[0]
        .iter()
        .zip(&ground_masks[1])
        .map(|(a, b)| match (Workspace::Dynamic.contains(*a), Workspace::Dynamic.contains(*b)) {
            (true, true) => {
                f_common += 1;
                3.0
            }
            (true, false) => {
                f_lost += 1;
                1.0
            }
            (false, true) => {
                f_gained += 1;
                2.0
            }
            _ => 0.0,
        })
        .collect();
    let classes = Colormap::categorical("sag footprint", &[BACKGROUND, LOST, GAINED, BOTH]);
    let (w, h) = FieldImage::size_for(gg.nx, gg.ny, 600);
    let image = FieldImage { field: &field, nx: gg.nx, ny: gg.ny, width: w, height: h, range: (0.0, 3.0), colormap: &classes, categorical: true };
    let (gx, gy) = extent(&grounds[0]);
    let (r, px, py) = with_site(raster.colorize(&image)?, heavy, &gx, &gy);
    let legend = legend_with_site(&[(BOTH, "dynamic with both"), (LOST, "straight cables only"), (GAINED, "heavy cables only"), (BACKGROUND, "neither")], heavy);
    let title = format!(
        "Dynamic ground footprint (z = {}): straight vs {rho} kg/m cables\ngrid {footprint_spacing} m; {title_robot}",
        gg.origin.z
    );
    write_figure(out, "sag_footprint", &figure::map_figure(&r, px, py, None, &legend, &title)?)?;
    progress.inc(1);

    // Volumes against density.
    let blue = RGBColor(48, 104, 176);
    let grey = RGBColor(140, 140, 140);
    let series = |f: &dyn Fn(&DensityRow) -> Option<f64>, label: &str, color: RGBColor, width: u32| Series {
        label: label.into(),
        points: rows.iter().filter_map(|r| f(r).map(|v| (r.linear_density_kg_m, v))).collect(),
        color,
        dashed: false,
        width,
    };
    let panels = [
        Panel {
            x_label: "cable linear density (kg/m)".into(),
            y_label: "volume (m³)".into(),
            series: vec![series(&|r| Some(r.static_m3), "static", grey, 2), series(&|r| Some(r.dynamic_m3), "dynamic", blue, 4)],
        },
        Panel {
            x_label: "cable linear density (kg/m)".into(),
            y_label: "dynamic ground footprint (m², z = 0)".into(),
            series: vec![series(&|r| Some(r.footprint_m2), "dynamic footprint", blue, 4)],
        },
    ];
    let title = format!("Workspace volumes against cable density (0: straight massless cables)\n{}", robot_title(&straight));
    write_figure(out, "sag_volume", &figure::line_figure(&panels, &title, 900, 300)?)?;
    progress.inc(1);

    let mut csv = String::from("linear_density_kg_m,static_m3,dynamic_m3,dynamic_static_ratio,dynamic_footprint_m2,dynamic_footprint_side_m\n");
    for r in &rows {
        let o = |v: Option<f64>| v.map(|v| format!("{v:.6}")).unwrap_or_default();
        csv.push_str(&format!("{},{},{},{},{:.4},{}\n", r.linear_density_kg_m, r.static_m3, r.dynamic_m3, o(r.ratio), r.footprint_m2, o(r.footprint_side_m)));
    }
    out.write("sag.csv", csv.as_bytes())?;
    let findings = SagFindings {
        linear_density_kg_m: rho,
        grid_spacing_m: g.spacing,
        footprint_spacing_m: footprint_spacing,
        densities: rows,
        dynamic_lost_nodes: lost,
        dynamic_gained_nodes: gained,
        dynamic_common_nodes: common,
        top_lowered_most_m: lowered.map(|l| l.0),
        top_lowered_most_at_m: lowered.map(|l| l.1),
        top_raised_most_m: raised.map(|l| l.0),
        top_raised_most_at_m: raised.map(|l| l.1),
        centre_at_m: {
            let p = g.node(ci, cj, 0);
            [p.x, p.y]
        },
        centre_top_straight_m: centre(&tops[0]),
        centre_top_sagging_m: centre(&tops[1]),
        footprint_lost_nodes: f_lost,
        footprint_gained_nodes: f_gained,
        footprint_common_nodes: f_common,
    };
    out.write_json("sag.json", &findings)?;
    Ok(findings)
}
