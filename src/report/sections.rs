//! The paper's section 3 as figures and `sections.json`: the top surfaces
//! (Fig. 3b), the 3-D view (Fig. 3a), the transversals (Figs. 3c, 4, 5) and,
//! through [`super::footprint`], the ground footprint sweep (Fig. 6).

use plotters::style::RGBColor;
use serde::Serialize;

use super::footprint::{FootprintFindings, write_footprint_sweep};
use super::titles::robot_title;
use super::{Rasterizer, T_MAX_COLOR, cable_series, extent, finite_range, legend_with_site, limit_series, with_site, write_figure};
use crate::backend::Engine;
use crate::config::Scenario;
use crate::error::Result;
use crate::output::OutputDir;
use crate::progress::Progress;
use crate::render::colorize::FieldImage;
use crate::render::figure::{self, ColorBar, Figure, Panel, Series};
use crate::render::view::{self, ViewParams};
use crate::render::{BACKGROUND, Colormap};
use crate::sections::Workspace;
use crate::sections::top_surface::TopSurface;
use crate::sections::transversal::{self, Line, Transversal};
use crate::volume::WorkspaceVolume;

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

/// Write every section of `scenario` (whose volume `volume` is) into `out`.
pub fn write_sections(scenario: &Scenario, volume: &WorkspaceVolume, engine: &Engine, options: &SectionOptions, out: &OutputDir, progress: &dyn Progress) -> Result<Findings> {
    let raster = Rasterizer::new(engine)?;
    let title_robot = robot_title(scenario);
    let g = scenario.grid;
    let (xr, yr) = extent(scenario);
    progress.set_length(6);

    // Top surfaces (Fig. 3b).
    // The CPU backend's bits are the evaluator's at each node; a GPU's f32
    // bits may differ within its band, so those nodes are evaluated again.
    let cpu_bits = matches!(engine.device, crate::backend::Device::Cpu) && volume.grid == g;
    let top = TopSurface::compute_from(scenario, cpu_bits.then_some(&volume.data[..]));
    out.write("top_surface.csv", top.to_csv().as_bytes())?;
    let viridis = Colormap::viridis();
    let (w, h) = FieldImage::size_for(g.nx, g.ny, 600);
    // One colour scale for both surfaces, over the heights they reach.
    let (lo, hi) = finite_range(top.heights(Workspace::Dynamic).iter().chain(top.heights(Workspace::Static).iter()));
    for ws in Workspace::BOTH {
        let heights = top.heights(ws);
        let image = FieldImage { field: &heights, nx: g.nx, ny: g.ny, width: w, height: h, range: (lo, hi), colormap: &viridis, categorical: false };
        let (r, px, py) = with_site(raster.colorize(&image)?, scenario, &xr, &yr);
        let bar = ColorBar { colormap: &viridis, range: (lo as f64, hi as f64), label: "top height z (m)" };
        let legend = legend_with_site(&[(BACKGROUND, "no workspace in the column")], scenario);
        let title = format!("Top surface of the {} workspace{}, bisection to 1 µm\n{title_robot}", ws.label(), scenario.paper("Fig. 3b"));
        let fig = figure::map_figure(&r, px, py, Some(bar), &legend, &title)?;
        write_figure(out, &format!("top_surface_{}", ws.label()), &fig)?;
    }
    let diff = top.difference();
    let diff_max = diff.iter().copied().filter(|v| v.is_finite()).fold(0f32, f32::max).max(1e-3);
    let magma = Colormap::magma();
    let image = FieldImage { field: &diff, nx: g.nx, ny: g.ny, width: w, height: h, range: (0.0, diff_max), colormap: &magma, categorical: false };
    let (r, px, py) = with_site(raster.colorize(&image)?, scenario, &xr, &yr);
    let bar = ColorBar { colormap: &magma, range: (0.0, diff_max as f64), label: "static − dynamic top (m)" };
    let title = format!("How much lower the dynamic top is than the static one (a = {} m/s²)\n{title_robot}", scenario.motion.acceleration);
    let legend = legend_with_site(&[(BACKGROUND, "outside either workspace")], scenario);
    let fig = figure::map_figure(&r, px, py, Some(bar), &legend, &title)?;
    write_figure(out, "top_surface_difference", &fig)?;
    progress.inc(1);

    // 3-D view (Fig. 3a).
    let params = ViewParams::new(scenario, 960, 640, viridis.colors.len());
    let r = raster.view(&params, &view::pack_volume(volume), &viridis)?;
    let legend = [([60, 150, 140, 255], "dynamic workspace (coloured by height)"), (view::MAST, "masts"), (view::PULLEY, "pulleys")];
    // The colours are the height of each voxel's centre, 0 to z_color_max,
    // through the colour map (view.wgsl's lookup).
    let bar = ColorBar { colormap: &viridis, range: (0.0, params.z_color_max as f64), label: "height z of the node (m)" };
    let fig = figure::picture_figure(&r, Some(bar), &view::view_guides(&params), &legend, &format!("Dynamic workspace{}, one cube per grid node\n{title_robot}", scenario.paper("Fig. 3a")))?;
    write_figure(out, "view3d", &fig)?;
    progress.inc(1);

    // Transversals (Figs. 3c, 4, 5).
    let mut transversals = Vec::new();
    for line in Line::BOTH {
        let t = transversal::compute(scenario, line);
        out.write(&format!("transversal_{}.csv", line.label()), t.to_csv().as_bytes())?;
        write_figure(out, &format!("transversal_{}", line.label()), &transversal_figure(&t, &title_robot, &scenario.paper(if line == Line::Median { "Figs. 3c, 4" } else { "Figs. 3c, 5" }))?)?;
        transversals.push(TransversalFindings { line, finding: t.finding, binding_cases: binding_cases(&t) });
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
    out.write_json("sections.json", &findings)?;
    progress.inc(1);
    Ok(findings)
}

/// The load cases that cap the top along a transversal, with how many
/// points each caps, in order of first appearance.
fn binding_cases(t: &Transversal) -> Vec<(String, usize)> {
    let mut cases: Vec<(String, usize)> = Vec::new();
    for p in &t.points {
        match cases.iter_mut().find(|(c, _)| c == p.binding_case) {
            Some((_, n)) => *n += 1,
            None => cases.push((p.binding_case.to_string(), 1)),
        }
    }
    cases
}

fn top_surface_findings(top: &TopSurface) -> TopSurfaceFindings {
    let g = top.grid;
    let h = |i: usize, j: usize| top.dynamic[g.index(i, j, 0)].map(|c| c.refined_m);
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

/// `paper`: the paper's figures this one corresponds to, for Table 1.
fn transversal_figure(t: &Transversal, title_robot: &str, paper_transversal: &str) -> Result<Figure> {
    let s: Vec<f64> = t.points.iter().map(|p| p.s_m).collect();
    let along = |f: &dyn Fn(&transversal::ProfilePoint) -> f64| s.iter().copied().zip(t.points.iter().map(f)).collect::<Vec<_>>();
    let x_label = format!("distance along the {} transversal (m)", t.line.label());
    let profile = Panel {
        x_label: x_label.clone(),
        y_label: "top height z (m)".into(),
        series: vec![Series { label: "top of the dynamic workspace".into(), points: along(&|p| p.top_m), color: RGBColor(40, 40, 40), dashed: false, width: 2 }],
    };
    let mut tensions: Vec<Series> = (0..t.cables).map(|c| cable_series(c, along(&|p| p.tensions_n[c]))).collect();
    let (s0, s1) = (s.first().copied().unwrap_or(0.0), s.last().copied().unwrap_or(1.0));
    tensions.push(limit_series(format!("t_max = {} N", t.tension_max_n), t.tension_max_n, (s0, s1), T_MAX_COLOR));
    let tension_panel = Panel { x_label: x_label.clone(), y_label: "min 2-norm tension (N), binding case".into(), series: tensions };
    let lengths = Panel {
        x_label,
        y_label: "cable length (m)".into(),
        series: (0..t.cables).map(|c| cable_series(c, along(&|p| p.lengths_m[c]))).collect(),
    };
    let f = t.finding;
    let title = format!(
        "{} transversal of the dynamic top surface{}\na cable is at t_max at {} of {} points, and it is the shortest cable at {} of those; tensions of the case that caps the top (curves of equal cables coincide)\n{title_robot}",
        t.line.label(),
        paper_transversal,
        f.at_t_max,
        f.points,
        f.shortest_at_t_max
    );
    figure::line_figure(&[profile, tension_panel, lengths], &title, 980, 300)
}
