//! The section figures and data files of `cablespace sections` (and of the
//! main job): sections computed by [`crate::sections`], rasters by the GPU
//! when the engine has one (else by their CPU twins), figures by
//! [`crate::render::figure`], every file written atomically.

use crate::progress::Progress;
use plotters::style::RGBColor;
use serde::Serialize;

use crate::backend::Engine;
use crate::config::Scenario;
use crate::error::Result;
use crate::output::OutputDir;
use crate::render::colorize::{FieldImage, colorize_cpu};
use crate::render::figure::{self, ColorBar, Figure, Panel, Series};
use crate::render::gpu::RasterPipelines;
use crate::render::view::{self, ViewParams};
use crate::render::{Colormap, Raster};
use crate::sections::footprint::{self, FootprintRow};
use crate::sections::top_surface::TopSurface;
use crate::sections::transversal::{self, Line, Transversal};
use crate::sections::Workspace;
use crate::volume::WorkspaceVolume;

mod beyond;
mod path;
pub use beyond::{BeyondFindings, write_beyond};
pub use path::write_path_figure;

/// What `sections` computes besides the volume.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionOptions {
    /// Mast heights of the footprint sweep, m.
    pub heights: Vec<f64>,
    /// Ground grid spacing of the footprint sweep, m.
    pub footprint_spacing: f64,
}

impl Default for SectionOptions {
    fn default() -> Self {
        SectionOptions { heights: (0..=28).map(|i| 1.0 + 0.5 * i as f64).collect(), footprint_spacing: 0.1 }
    }
}

/// Makes rasters on the engine's GPU, or with the CPU twins.
pub struct Rasterizer<'a> {
    gpu: Option<(&'a crate::backend::gpu::GpuContext, RasterPipelines)>,
}

impl<'a> Rasterizer<'a> {
    pub fn new(engine: &'a Engine) -> Result<Self> {
        Ok(Rasterizer {
            gpu: match engine.gpu_backend() {
                Some(g) => Some((&g.context, RasterPipelines::new(&g.context)?)),
                None => None,
            },
        })
    }

    pub fn describe(&self) -> &'static str {
        if self.gpu.is_some() { "gpu compute pass" } else { "cpu twin" }
    }

    pub fn colorize(&self, image: &FieldImage) -> Result<Raster> {
        match &self.gpu {
            Some((ctx, p)) => p.colorize(ctx, image),
            None => Ok(colorize_cpu(image)),
        }
    }

    pub fn view(&self, params: &ViewParams, volume: &[u32], colormap: &Colormap) -> Result<Raster> {
        match &self.gpu {
            Some((ctx, p)) => {
                let lut: Vec<u32> = colormap.colors.iter().map(|c| crate::render::colorize::pack(*c)).collect();
                p.view(ctx, params, volume, &lut)
            }
            None => Ok(view::view_cpu(params, volume, colormap)),
        }
    }
}

/// The paper's claims next to what the data says (sections.json).
#[derive(Debug, Clone, Serialize)]
pub struct Findings {
    pub rasters: &'static str,
    pub grid_spacing_m: f64,
    pub top_surface: TopSurfaceFindings,
    pub transversals: Vec<TransversalFindings>,
    pub footprint: Option<FootprintFindings>,
}

#[derive(Debug, Clone, Serialize)]
pub struct TopSurfaceFindings {
    /// Largest change of the dynamic top surface under x → −x, y → −y and
    /// x ↔ y, m (0 for a perfectly symmetric surface); `None` where the
    /// surface exists at a node but not at its mirror image (a rig that is
    /// not square: the question does not apply).
    pub max_asymmetry_m: Option<f64>,
    pub centre_top_m: Option<f64>,
    /// Highest point of the dynamic top surface and where.
    pub max_top_m: f64,
    pub max_top_at_m: [f64; 2],
    /// Lowest top along the median between the centre and the edge.
    pub median_min_top_m: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct TransversalFindings {
    pub line: Line,
    pub finding: transversal::Finding,
    /// The load cases that cap the top surface along the line, with counts.
    pub binding_cases: Vec<(String, usize)>,
}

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

/// Write every section of `scenario` (whose volume `volume` is) into `out`.
pub fn write_sections(scenario: &Scenario, volume: &WorkspaceVolume, engine: &Engine, options: &SectionOptions, out: &OutputDir, progress: &dyn Progress) -> Result<Findings> {
    let raster = Rasterizer::new(engine)?;
    let title_robot = robot_title(scenario);
    let g = scenario.grid;
    let (xr, yr) = extent(scenario);
    progress.set_length(6);

    // Top surfaces (Fig. 3b).
    let top = TopSurface::compute(scenario);
    out.write("top_surface.csv", top.to_csv().as_bytes())?;
    let viridis = Colormap::viridis();
    let (w, h) = FieldImage::size_for(g.nx, g.ny, 600);
    // One colour scale for both surfaces, over the heights they reach.
    let (lo, hi) = finite_range(top.heights(Workspace::Dynamic).iter().chain(top.heights(Workspace::Static).iter()));
    for ws in Workspace::BOTH {
        let heights = top.heights(ws);
        let image = FieldImage { field: &heights, nx: g.nx, ny: g.ny, width: w, height: h, range: (lo, hi), colormap: &viridis, categorical: false };
        let r = raster.colorize(&image)?;
        let bar = ColorBar { colormap: &viridis, range: (lo as f64, hi as f64), label: "top height z (m)" };
        let legend = [(crate::render::BACKGROUND, "no workspace in the column")];
        let title = format!("Top surface of the {} workspace (paper Fig. 3b), bisection to 1 µm\n{title_robot}", ws.label());
        let fig = figure::map_figure(&r, xr.clone(), yr.clone(), Some(bar), &legend, &title)?;
        write_png(out, &format!("top_surface_{}.png", ws.label()), &fig)?;
    }
    let diff = top.difference();
    let diff_max = diff.iter().copied().filter(|v| v.is_finite()).fold(0f32, f32::max).max(1e-3);
    let magma = Colormap::magma();
    let image = FieldImage { field: &diff, nx: g.nx, ny: g.ny, width: w, height: h, range: (0.0, diff_max), colormap: &magma, categorical: false };
    let r = raster.colorize(&image)?;
    let bar = ColorBar { colormap: &magma, range: (0.0, diff_max as f64), label: "static − dynamic top (m)" };
    let title = format!("How much lower the dynamic top is than the static one (a = {} m/s²)\n{title_robot}", scenario.motion.acceleration);
    let fig = figure::map_figure(&r, xr.clone(), yr.clone(), Some(bar), &[(crate::render::BACKGROUND, "outside either workspace")], &title)?;
    write_png(out, "top_surface_difference.png", &fig)?;
    progress.inc(1);

    // 3-D view (Fig. 3a).
    let params = ViewParams::new(scenario, 960, 640, viridis.colors.len());
    let r = raster.view(&params, &view::pack_volume(volume), &viridis)?;
    let legend = [([60, 150, 140, 255], "dynamic workspace (coloured by height)"), (view::MAST, "masts"), (view::PULLEY, "pulleys")];
    let fig = figure::picture_figure(&r, &legend, &format!("Dynamic workspace (paper Fig. 3a), one cube per grid node\n{title_robot}"))?;
    write_png(out, "view3d.png", &fig)?;
    progress.inc(1);

    // Transversals (Figs. 3c, 4, 5).
    let mut transversals = Vec::new();
    for line in Line::BOTH {
        let t = transversal::compute(scenario, line);
        out.write(&format!("transversal_{}.csv", line.label()), t.to_csv().as_bytes())?;
        write_png(out, &format!("transversal_{}.png", line.label()), &transversal_figure(&t, &title_robot)?)?;
        let mut cases: Vec<(String, usize)> = Vec::new();
        for p in &t.points {
            match cases.iter_mut().find(|(c, _)| c == p.binding_case) {
                Some((_, n)) => *n += 1,
                None => cases.push((p.binding_case.to_string(), 1)),
            }
        }
        transversals.push(TransversalFindings { line, finding: t.finding, binding_cases: cases });
        progress.inc(1);
    }

    // Ground footprint versus mast height (Fig. 6).
    let footprint = if options.heights.is_empty() {
        None
    } else {
        Some(write_footprint_sweep(scenario, &options.heights, options.footprint_spacing, engine, &raster, out, &crate::progress::Silent)?)
    };
    progress.inc(1);

    let findings = Findings {
        rasters: raster.describe(),
        grid_spacing_m: g.spacing,
        top_surface: top_surface_findings(&top),
        transversals,
        footprint,
    };
    out.write("sections.json", (serde_json::to_string_pretty(&findings).unwrap_or_default() + "\n").as_bytes())?;
    progress.inc(1);
    Ok(findings)
}

/// The footprint sweep: data files and figures.
pub fn write_footprint_sweep(base: &Scenario, heights: &[f64], spacing: f64, engine: &Engine, raster: &Rasterizer, out: &OutputDir, progress: &dyn Progress) -> Result<FootprintFindings> {
    progress.set_length(heights.len() as u64);
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let mut extent_xy = None;
    let colors = Colormap::categorical("footprint", &[crate::render::BACKGROUND, GREY, BLUE]);
    for &h in heights {
        let s = footprint::ground_scenario(base, h, spacing)?;
        let (row, masks) = footprint::ground_footprint(&s, engine)?;
        let masks = &masks;
        rows.push(row);
        // 0 outside, 1 static only, 2 dynamic.
        let field: Vec<f32> = masks
            .iter()
            .map(|&m| if Workspace::Dynamic.contains(m) { 2.0 } else if Workspace::Static.contains(m) { 1.0 } else { 0.0 })
            .collect();
        let (w, hh) = FieldImage::size_for(s.grid.nx, s.grid.ny, 170);
        let image = FieldImage { field: &field, nx: s.grid.nx, ny: s.grid.ny, width: w, height: hh, range: (0.0, 2.0), colormap: &colors, categorical: true };
        panels.push((raster.colorize(&image)?, format!("H = {h} m")));
        extent_xy.get_or_insert_with(|| extent(&s));
        progress.inc(1);
    }
    let mut csv = String::from(FootprintRow::csv_header());
    rows.iter().for_each(|r| csv.push_str(&r.csv_line()));
    out.write("footprint_sweep.csv", csv.as_bytes())?;
    out.write("footprint_sweep.json", (serde_json::to_string_pretty(&rows).unwrap_or_default() + "\n").as_bytes())?;
    if let Some((xr, yr)) = extent_xy {
        let legend = [(BLUE, "dynamic workspace"), (GREY, "static only")];
        let title = format!("Ground footprint (z = 0) versus mast height (paper Fig. 6), grid {spacing} m\n{}", title_without_height(base));
        let fig = figure::grid_figure(&panels, 6, xr, yr, &legend, &title)?;
        write_png(out, "footprints.png", &fig)?;
    }
    write_png(out, "footprint_vs_height.png", &footprint_figure(&rows, &title_without_height(base))?)?;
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
    Ok(FootprintFindings { rows, side_at_4_m, side_at_15_m, area_change_4_to_15_percent: area_change, rectangular_from_m: rectangular_from })
}

fn top_surface_findings(top: &TopSurface) -> TopSurfaceFindings {
    let g = top.grid;
    let h = |i: usize, j: usize| top.dynamic[j * g.nx + i].map(|c| c.refined_m);
    let mut asym = 0f64;
    let mut max = (f64::NEG_INFINITY, [0.0, 0.0]);
    for j in 0..g.ny {
        for i in 0..g.nx {
            let v = h(i, j);
            let mirrors = [h(g.nx - 1 - i, j), h(i, g.ny - 1 - j), if g.nx == g.ny { h(j, i) } else { v }];
            for m in mirrors {
                match (v, m) {
                    (Some(a), Some(b)) => asym = asym.max((a - b).abs()),
                    (None, None) => {}
                    _ => asym = f64::INFINITY,
                }
            }
            if let Some(v) = v
                && v > max.0 {
                    let p = g.node(i, j, 0);
                    max = (v, [p.x, p.y]);
                }
        }
    }
    let (ci, cj) = (g.nx / 2, g.ny / 2);
    let median_min = (ci..g.nx).filter_map(|i| h(i, cj)).fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))));
    TopSurfaceFindings {
        max_asymmetry_m: asym.is_finite().then_some(asym),
        centre_top_m: h(ci, cj),
        max_top_m: max.0,
        max_top_at_m: max.1,
        median_min_top_m: median_min,
    }
}

pub(crate) fn finite_range<'a>(values: impl Iterator<Item = &'a f32>) -> (f32, f32) {
    let (lo, hi) = values.filter(|v| v.is_finite()).fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    if lo < hi { (lo, hi) } else if lo.is_finite() { (lo - 0.5, lo + 0.5) } else { (0.0, 1.0) }
}

pub(crate) fn write_png(out: &OutputDir, name: &str, fig: &Figure) -> Result<()> {
    out.write_with(name, |w| fig.write_png(w)).map(|_| ())
}

pub(crate) fn extent(s: &Scenario) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let g = s.grid;
    let half = g.spacing / 2.0;
    let hi = g.node(g.nx - 1, g.ny - 1, 0);
    (g.origin.x - half..hi.x + half, g.origin.y - half..hi.y + half)
}

pub(crate) fn robot_title(s: &Scenario) -> String {
    let rig = s.rig.short_description();
    format!(
        "{rig}, m = {} kg, t ∈ [{}, {}] N, a = {} m/s², grid {} m",
        s.robot.mass, s.robot.tension_min, s.robot.tension_max, s.motion.acceleration, s.grid.spacing
    )
}

fn title_without_height(s: &Scenario) -> String {
    let rig = match s.rig {
        crate::scenario::Rig::Square { mast_spacing, .. } => format!("B = {mast_spacing} m"),
        crate::scenario::Rig::Pulleys(_) => "custom rig".to_string(),
    };
    format!(
        "{rig}, m = {} kg, t ∈ [{}, {}] N, a = {} m/s²",
        s.robot.mass,
        s.robot.tension_min,
        s.robot.tension_max,
        s.motion.acceleration
    )
}

pub(crate) const CABLE_COLORS: [RGBColor; 4] = [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(44, 160, 44), RGBColor(214, 39, 40)];

fn transversal_figure(t: &Transversal, title_robot: &str) -> Result<Figure> {
    let s: Vec<f64> = t.points.iter().map(|p| p.s_m).collect();
    let along = |f: &dyn Fn(&transversal::ProfilePoint) -> f64| s.iter().copied().zip(t.points.iter().map(f)).collect::<Vec<_>>();
    let x_label = format!("distance along the {} transversal (m)", t.line.label());
    let profile = Panel {
        x_label: x_label.clone(),
        y_label: "top height z (m)".into(),
        series: vec![Series { label: "top of the dynamic workspace".into(), points: along(&|p| p.top_m), color: RGBColor(40, 40, 40), dashed: false, width: 2 }],
    };
    let mut tensions: Vec<Series> = (0..4)
        .map(|c| Series { label: format!("cable {}", c + 1), points: along(&|p| p.tensions_n[c]), color: CABLE_COLORS[c], dashed: false, width: 7 - c as u32 * 2 })
        .collect();
    let (s0, s1) = (s.first().copied().unwrap_or(0.0), s.last().copied().unwrap_or(1.0));
    tensions.push(Series { label: format!("t_max = {} N", t.tension_max_n), points: vec![(s0, t.tension_max_n), (s1, t.tension_max_n)], color: RGBColor(60, 60, 60), dashed: true, width: 1 });
    let tension_panel = Panel { x_label: x_label.clone(), y_label: "min 2-norm tension (N), binding case".into(), series: tensions };
    let lengths = Panel {
        x_label,
        y_label: "cable length (m)".into(),
        series: (0..4)
            .map(|c| Series { label: format!("cable {}", c + 1), points: along(&|p| p.lengths_m[c]), color: CABLE_COLORS[c], dashed: false, width: 7 - c as u32 * 2 })
            .collect(),
    };
    let f = t.finding;
    let title = format!(
        "{} transversal of the dynamic top surface (paper Figs. 3c, {})\na cable is at t_max at {} of {} points, and it is the shortest cable at {} of those; tensions of the case that caps the top (curves of equal cables coincide)\n{title_robot}",
        t.line.label(),
        if t.line == Line::Median { 4 } else { 5 },
        f.at_t_max,
        f.points,
        f.shortest_at_t_max
    );
    figure::line_figure(&[profile, tension_panel, lengths], &title, 980, 300)
}

fn footprint_figure(rows: &[FootprintRow], title: &str) -> Result<Figure> {
    let series = |f: &dyn Fn(&FootprintRow) -> Option<f64>, label: &str, color: RGBColor| Series {
        label: label.into(),
        points: rows.iter().filter_map(|r| f(r).map(|v| (r.h_m, v))).collect(),
        color,
        dashed: false,
        width: 2,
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
