//! The acceleration maps beyond the paper's six axis cases, and
//! `beyond.json`: the isotropic dynamic workspace against the six-axis one
//! ([`super::isotropic`]), the capability map and the cables that limit it
//! ([`super::capability`]), and the winch sizing ([`super::winch`]). Each is
//! shown on the same two sections of the grid ([`Planes`]): the vertical
//! median plane (y nearest 0) and the horizontal plane where the isotropic
//! and six-axis workspaces differ most.

use std::ops::Range;

use serde::Serialize;

use super::isotropic::{self, BoundaryInset, Comparison};
use super::titles::robot_title;
use super::{Rasterizer, capability, extent, finite_range, winch, write_figure};
use crate::backend::Engine;
use crate::config::Scenario;
use crate::error::Result;
use crate::geometry::Grid;
use crate::output::OutputDir;
use crate::render::Colormap;
use crate::render::colorize::FieldImage;
use crate::render::figure::{self, ColorBar, Figure};
use crate::volume::{NodeMaps, WorkspaceVolume};

/// What `beyond.json` reports.
#[derive(Debug, Clone, Serialize)]
pub struct AccelerationFindings {
    pub acceleration_m_s2: f64,
    pub grid_spacing_m: f64,
    pub static_nodes: u64,
    /// The paper's dynamic workspace: the six axis cases ±a·e_x, ±a·e_y, ±a·e_z.
    pub six_axis_nodes: u64,
    /// |Ẍ| = a in every direction.
    pub isotropic_nodes: u64,
    /// Six-axis nodes that fail some other direction of |Ẍ| = a.
    pub six_axis_only_nodes: u64,
    pub six_axis_only_m3: f64,
    /// Isotropic nodes outside the six-axis workspace (0: the ball contains
    /// the octahedron).
    pub isotropic_outside_six_axis_nodes: u64,
    pub isotropic_six_axis_ratio: Option<f64>,
    pub isotropic_static_ratio: Option<f64>,
    /// The sections drawn.
    pub median_plane_y_m: f64,
    pub difference_plane_z_m: f64,
    /// Six-axis-only nodes per grid layer: (z, nodes).
    pub six_axis_only_by_height: Vec<(f64, u64)>,
    /// The isotropic workspace for every threshold, from the one capability
    /// map: (a, nodes with a_max ≥ a, m³), a in steps of 0.25 m/s².
    pub isotropic_by_acceleration: Vec<(f64, u64, f64)>,
    /// How far inside the six-axis boundary the isotropic one lies, along
    /// lines from the rig's centre axis (bisection to 1 µm, f64).
    pub boundary_insets: Vec<BoundaryInset>,
    /// The files written, in order (for the run's printout).
    #[serde(skip)]
    pub files: Vec<String>,
}

/// Write `isotropic_difference.png`, `isotropic_difference_top.png`, and
/// where their maps were computed `isotropic_volume_vs_a.png`,
/// `capability.png`, `limits.png` and `winch.png`; then `beyond.json`.
/// The files of [`write_acceleration_maps`] besides the winch map: what a
/// run that cannot compute them removes, so a directory never pairs an old
/// capability map with new results.
const ACCELERATION_MAP_FILES: [&str; 11] = [
    "isotropic_difference.png",
    "isotropic_difference.svg",
    "isotropic_difference_top.png",
    "isotropic_difference_top.svg",
    "isotropic_volume_vs_a.png",
    "isotropic_volume_vs_a.svg",
    "capability.png",
    "capability.svg",
    "limits.png",
    "limits.svg",
    "beyond.json",
];

/// The winch map alone (`winch.png`), for heavy cables, where the
/// isotropic and capability maps are not defined (any left from an earlier
/// run go at the commit); the file written.
pub fn write_winch_map(scenario: &Scenario, volume: &WorkspaceVolume, maps: &NodeMaps, engine: &Engine, out: &OutputDir) -> Result<Option<&'static str>> {
    for name in ACCELERATION_MAP_FILES {
        out.remove(name);
    }
    let Some(w) = &maps.winch else { return Ok(None) };
    let raster = Rasterizer::new(engine)?;
    let comparison = Comparison::of(volume);
    let (lo, hi) = scenario.robot.pulley_bounds();
    let layout = SectionLayout::new(scenario, Planes::of(&scenario.grid, &comparison, (lo.y + hi.y) / 2.0), &raster);
    write_figure(out, "winch", &winch::winch_figure(&layout, w)?)?;
    Ok(Some("winch.png"))
}

pub fn write_acceleration_maps(scenario: &Scenario, volume: &WorkspaceVolume, maps: &NodeMaps, engine: &Engine, out: &OutputDir) -> Result<AccelerationFindings> {
    let raster = Rasterizer::new(engine)?;
    let comparison = Comparison::of(volume);
    let (lo, hi) = scenario.robot.pulley_bounds();
    let layout = SectionLayout::new(scenario, Planes::of(&scenario.grid, &comparison, (lo.y + hi.y) / 2.0), &raster);
    let by_acceleration = maps.capability.as_deref().map_or_else(Vec::new, |cap| isotropic::volume_by_acceleration(cap, &scenario.grid));
    let findings = AccelerationFindings::new(scenario, &comparison, &layout, by_acceleration);

    let mut figures = vec![
        ("isotropic_difference", isotropic::difference_figure(&layout, volume, &comparison)?),
        ("isotropic_difference_top", isotropic::column_loss_figure(&layout, &comparison)?),
    ];
    if let Some(cap) = &maps.capability {
        figures.push(("isotropic_volume_vs_a", isotropic::volume_figure(&layout, &findings)?));
        figures.push(("capability", capability::capability_figure(&layout, cap)?));
    }
    match (&maps.limit, &maps.cables_at_limits) {
        (Some(limit), _) => figures.push(("limits", capability::limits_figure(&layout, volume, limit)?)),
        (None, Some(codes)) => figures.push(("limits", capability::cables_at_limits_figure(&layout, volume, codes)?)),
        (None, None) => {}
    }
    if let Some(w) = &maps.winch {
        figures.push(("winch", winch::winch_figure(&layout, w)?));
    }
    let mut findings = findings;
    for (name, fig) in &figures {
        write_figure(out, name, fig)?;
        findings.files.push(format!("{name}.png"));
    }
    out.write_json("beyond.json", &findings)?;
    findings.files.push("beyond.json".into());
    Ok(findings)
}

impl AccelerationFindings {
    fn new(scenario: &Scenario, c: &Comparison, layout: &SectionLayout, isotropic_by_acceleration: Vec<(f64, u64, f64)>) -> Self {
        let g = scenario.grid;
        AccelerationFindings {
            acceleration_m_s2: scenario.motion.acceleration,
            grid_spacing_m: g.spacing,
            static_nodes: c.static_nodes,
            six_axis_nodes: c.six_axis_nodes,
            isotropic_nodes: c.isotropic_nodes,
            six_axis_only_nodes: c.six_axis_only_nodes,
            six_axis_only_m3: c.six_axis_only_nodes as f64 * g.cell_volume(),
            isotropic_outside_six_axis_nodes: c.outside_six_axis_nodes,
            isotropic_six_axis_ratio: (c.six_axis_nodes > 0).then(|| c.isotropic_nodes as f64 / c.six_axis_nodes as f64),
            isotropic_static_ratio: (c.static_nodes > 0).then(|| c.isotropic_nodes as f64 / c.static_nodes as f64),
            median_plane_y_m: layout.median_y_m,
            difference_plane_z_m: layout.plane_z_m,
            six_axis_only_by_height: c.six_axis_only_by_layer.iter().enumerate().map(|(k, n)| (g.node(0, 0, k).z, *n)).collect(),
            isotropic_by_acceleration,
            boundary_insets: isotropic::boundary_insets(scenario),
            files: Vec::new(),
        }
    }
}

/// The two sections of every figure here.
#[derive(Debug, Clone, Copy)]
pub(super) struct Planes {
    /// Row j of the vertical median plane.
    j: usize,
    /// Layer k of the horizontal plane.
    k: usize,
}

impl Planes {
    /// The median plane at the row nearest `centre_y` (below the centre of
    /// the pulleys); the horizontal plane at the layer with the most
    /// six-axis-only nodes (the lowest of equals; a third of the way up when
    /// there are none).
    fn of(g: &Grid, c: &Comparison, centre_y: f64) -> Self {
        let j = (((centre_y - g.origin.y) / g.spacing).round().max(0.0) as usize).min(g.ny.saturating_sub(1));
        let k = match c.six_axis_only_by_layer.iter().enumerate().max_by_key(|(k, n)| (**n, std::cmp::Reverse(*k))) {
            Some((k, n)) if *n > 0 => k,
            _ => g.nz / 3,
        };
        Planes { j, k }
    }

    /// Volume indices of the median plane's nodes, row by row (z up).
    fn median_nodes(&self, g: &Grid) -> Vec<usize> {
        (0..g.nz).flat_map(|k| (0..g.nx).map(move |i| g.index(i, self.j, k))).collect()
    }

    /// Volume indices of the horizontal plane's nodes, row by row (y up).
    fn horizontal_nodes(&self, g: &Grid) -> Vec<usize> {
        (0..g.ny).flat_map(|j| (0..g.nx).map(move |i| g.index(i, j, self.k))).collect()
    }

    /// The nodes of both planes, the median's first (a node on both counts twice).
    pub(super) fn nodes(&self, g: &Grid) -> impl Iterator<Item = usize> {
        self.median_nodes(g).into_iter().chain(self.horizontal_nodes(g))
    }
}

/// How a field is drawn.
pub(super) struct FieldStyle<'a> {
    pub colormap: &'a Colormap,
    /// Values are class indices (no colour bar).
    pub categorical: bool,
    pub range: (f32, f32),
    pub bar_label: &'a str,
    pub legend: figure::Legend<'a>,
    pub title: &'a str,
}

/// The layout of every figure here: the planes, the axes and the labels.
pub(super) struct SectionLayout<'a> {
    pub grid: Grid,
    pub planes: Planes,
    pub raster: &'a Rasterizer<'a>,
    /// x and y extent of the grid; z of the median plane, m.
    pub x: Range<f64>,
    pub y: Range<f64>,
    z: Range<f64>,
    /// The planes' positions, rounded to 1 µm for labels (node positions
    /// carry float noise such as 0.19999…).
    pub median_y_m: f64,
    pub plane_z_m: f64,
    /// The robot line of every title.
    pub robot: String,
    /// a, m/s².
    pub acceleration: f64,
    /// Drawn on the horizontal plane.
    pub site: crate::site::Site,
}

impl<'a> SectionLayout<'a> {
    fn new(scenario: &Scenario, planes: Planes, raster: &'a Rasterizer<'a>) -> Self {
        let g = scenario.grid;
        let round = |v: f64| (v * 1e6).round() / 1e6;
        let (x, y) = extent(scenario);
        let half = g.spacing / 2.0;
        SectionLayout {
            grid: g,
            planes,
            raster,
            x,
            y,
            z: g.origin.z - half..g.node(0, 0, g.nz.saturating_sub(1)).z + half,
            median_y_m: round(g.node(0, planes.j, 0).y),
            plane_z_m: round(g.node(0, 0, planes.k).z),
            robot: robot_title(scenario),
            acceleration: scenario.motion.acceleration,
            site: scenario.site.clone(),
        }
    }

    /// A plan view's raster with the site drawn on it, widened to it
    /// ([`super::with_site`]), and the ranges it covers.
    pub fn with_site(&self, raster: crate::render::Raster) -> (crate::render::Raster, Range<f64>, Range<f64>) {
        super::draw_site(raster, &self.site, &self.x, &self.y)
    }

    /// The padding [`Self::with_site`] gives a plan view of `width` × `height` px.
    fn site_padding(&self, width: u32, height: u32) -> [u32; 4] {
        let probe = crate::render::Raster { width, height, pixels: Vec::new() };
        crate::render::overlay::padding_for(&probe, &self.x, &self.y, &crate::render::overlay::site_outlines(&self.site))
    }

    /// The range of `field`'s finite values on the two planes.
    pub fn range(&self, field: &dyn Fn(usize) -> f32) -> (f32, f32) {
        let values: Vec<f32> = self.planes.nodes(&self.grid).map(field).collect();
        finite_range(values.iter())
    }

    /// One field on the two planes: the median above (with the title), the
    /// horizontal plane below.
    pub fn figure(&self, field: &dyn Fn(usize) -> f32, style: &FieldStyle) -> Result<Figure> {
        let g = &self.grid;
        let median = self.planes.median_nodes(g).into_iter().map(field).collect::<Vec<f32>>();
        let horizontal = self.planes.horizontal_nodes(g).into_iter().map(field).collect::<Vec<f32>>();
        let sections = [
            (median, g.nz, self.z.clone(), "z (m)", format!("vertical median plane y = {} m", self.median_y_m)),
            (horizontal, g.ny, self.y.clone(), "y (m)", format!("horizontal plane z = {} m", self.plane_z_m)),
        ];
        let mut figs: Vec<Figure> = Vec::new();
        for (n, (values, ny, range, axis, label)) in sections.into_iter().enumerate() {
            let (w, h) = FieldImage::size_for(g.nx, ny, 600);
            let image = FieldImage { field: &values, nx: g.nx, ny, width: w, height: h, range: style.range, colormap: style.colormap, categorical: style.categorical };
            let r = self.raster.colorize(&image)?;
            let mut legend = style.legend.to_vec();
            // The plan view carries the site, widened where the site reaches
            // beyond the grid; the vertical plane above is widened alike in
            // x, so that the two keep one x axis.
            let (r, x, range) = if n == 1 {
                legend.extend(crate::render::overlay::site_legend(&self.site));
                self.with_site(r)
            } else {
                let [l, rt, _, _] = self.site_padding(r.width, r.height);
                crate::render::overlay::pad(&r, &self.x, &range, [l, rt, 0, 0], crate::render::BACKGROUND)
            };
            let bar = (!style.categorical).then_some(ColorBar { colormap: style.colormap, range: (style.range.0 as f64, style.range.1 as f64), label: style.bar_label });
            let title = if n == 0 { format!("{}\n{}\n{label}", style.title, self.robot) } else { label };
            figs.push(figure::map_figure_with_axes(&r, (x, "x (m)"), (range, axis), bar, &legend, &title)?);
        }
        Ok(figure::stack_vertically(&figs))
    }
}
