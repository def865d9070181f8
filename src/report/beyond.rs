//! Figures and findings beyond the paper's six axis cases: the isotropic
//! dynamic workspace against the six-axis one, the capability map, the
//! cables that limit it, and the winch sizing. Each is shown on two sections
//! of the grid: the vertical median plane (y nearest 0) and the horizontal
//! plane where the isotropic and six-axis workspaces differ most.

use glam::DVec3;
use serde::Serialize;

use super::{Rasterizer, extent, finite_range, robot_title, write_png};
use crate::backend::Engine;
use crate::config::Scenario;
use crate::error::Result;
use crate::geometry::Grid;
use crate::load::ISOTROPIC_BIT;
use crate::output::OutputDir;
use crate::physics::PoseEvaluator;
use crate::physics::capability::LimitCode;
use crate::render::colorize::FieldImage;
use crate::render::figure::{self, ColorBar, Figure};
use crate::render::{BACKGROUND, Colormap};
use crate::sections::{Ray, Workspace};
use crate::volume::{NodeMaps, WorkspaceVolume};

/// What `beyond.json` reports.
#[derive(Debug, Clone, Serialize)]
pub struct BeyondFindings {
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
}

/// Where a line from the centre leaves the six-axis and the isotropic
/// workspaces.
#[derive(Debug, Clone, Serialize)]
pub struct BoundaryInset {
    /// `median` (+x), `diagonal` (+x+y) at height `z_m`, or `vertical` (up
    /// the centre axis).
    pub line: String,
    pub z_m: Option<f64>,
    /// Distance from the start point to each boundary, m.
    pub six_axis_m: f64,
    pub isotropic_m: f64,
    pub inset_m: f64,
}

/// Boundary insets along the median and diagonal at a few heights, and up
/// the centre axis.
fn boundary_insets(scenario: &Scenario) -> Vec<BoundaryInset> {
    let eval = PoseEvaluator::new(&scenario.robot, &scenario.motion);
    let six_axis = |x: DVec3| Workspace::Dynamic.at(&eval, x);
    let isotropic = |x: DVec3| eval.beyond::<f64>(x.into(), &[]).isotropic;
    let (lo, hi) = scenario.robot.pulley_bounds();
    let centre = DVec3::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), 0.0);
    let reach = (hi - lo).length();
    let step = scenario.grid.spacing / 4.0;
    let mut out = Vec::new();
    let mut push = |line: &str, z_m: Option<f64>, start: DVec3, dir: DVec3| {
        let ray = Ray { origin: start, dir };
        if let (Some(a), Some(b)) = (ray.exit(six_axis, 0.0, reach, step), ray.exit(isotropic, 0.0, reach, step)) {
            out.push(BoundaryInset { line: line.into(), z_m, six_axis_m: a, isotropic_m: b, inset_m: a - b });
        }
    };
    let top = lo.z.min(hi.z);
    for z in [0.0, 0.2, 0.4, 0.6].map(|f: f64| (f * top * 10.0).round() / 10.0) {
        let start = centre + DVec3::Z * z;
        push("median", Some(z), start, DVec3::X);
        push("diagonal", Some(z), start, DVec3::new(1.0, 1.0, 0.0).normalize());
    }
    push("vertical", None, centre, DVec3::Z);
    out
}

/// The two sections of every figure here.
#[derive(Debug, Clone, Copy)]
struct Planes {
    /// Row j of the vertical median plane.
    j: usize,
    /// Layer k of the horizontal plane.
    k: usize,
}

impl Planes {
    /// Volume indices of the median plane's nodes, row by row (z up).
    fn median_nodes(&self, g: &Grid) -> Vec<usize> {
        (0..g.nz).flat_map(|k| (0..g.nx).map(move |i| g.index(i, self.j, k))).collect()
    }

    /// Volume indices of the horizontal plane's nodes, row by row (y up).
    fn horizontal_nodes(&self, g: &Grid) -> Vec<usize> {
        (0..g.ny).flat_map(|j| (0..g.nx).map(move |i| g.index(i, j, self.k))).collect()
    }

    fn median(&self, g: &Grid, values: impl Fn(usize) -> f32) -> Vec<f32> {
        self.median_nodes(g).into_iter().map(values).collect()
    }

    fn horizontal(&self, g: &Grid, values: impl Fn(usize) -> f32) -> Vec<f32> {
        self.horizontal_nodes(g).into_iter().map(values).collect()
    }
}

const ISOTROPIC: [u8; 4] = [48, 104, 176, 255];
const SIX_AXIS_ONLY: [u8; 4] = [230, 120, 30, 255];
const STATIC_ONLY: [u8; 4] = [176, 176, 176, 255];
const LIGHT_BLUE: [u8; 4] = [198, 219, 239, 255];
const LOSS_1: [u8; 4] = [253, 174, 97, 255];
const LOSS_2: [u8; 4] = [230, 85, 13, 255];
const LOSS_3: [u8; 4] = [127, 39, 4, 255];
/// Limit codes by frequency (tab10), then "other".
const LIMIT_COLORS: [[u8; 4]; 8] = [
    [31, 119, 180, 255],
    [255, 127, 14, 255],
    [44, 160, 44, 255],
    [214, 39, 40, 255],
    [148, 103, 189, 255],
    [140, 86, 75, 255],
    [227, 119, 194, 255],
    [127, 127, 127, 255],
];

/// Write `isotropic_difference.png`, `capability.png`, `limits.png`,
/// `winch.png` (each map when computed) and `beyond.json`.
pub fn write_beyond(scenario: &Scenario, volume: &WorkspaceVolume, maps: &NodeMaps, engine: &Engine, out: &OutputDir) -> Result<BeyondFindings> {
    let g = scenario.grid;
    let raster = Rasterizer::new(engine)?;
    let title_robot = robot_title(scenario);
    let a = scenario.motion.acceleration;
    let class = |m: u8| -> Option<f32> {
        if m & ISOTROPIC_BIT != 0 {
            Some(0.0)
        } else if Workspace::Dynamic.contains(m) {
            Some(1.0)
        } else if Workspace::Static.contains(m) {
            Some(2.0)
        } else {
            None
        }
    };

    // Counts, and where the two workspaces differ.
    let (mut six_axis, mut iso, mut only, mut outside, mut stat) = (0u64, 0u64, 0u64, 0u64, 0u64);
    let mut by_layer = vec![0u64; g.nz];
    let mut column_only = vec![0u32; g.nx * g.ny];
    let mut column_dynamic = vec![false; g.nx * g.ny];
    for (n, &m) in volume.data.iter().enumerate() {
        let (d, i) = (Workspace::Dynamic.contains(m), m & ISOTROPIC_BIT != 0);
        six_axis += d as u64;
        iso += i as u64;
        stat += Workspace::Static.contains(m) as u64;
        outside += (i && !d) as u64;
        if d && !i {
            only += 1;
            by_layer[n / (g.nx * g.ny)] += 1;
            column_only[n % (g.nx * g.ny)] += 1;
        }
        column_dynamic[n % (g.nx * g.ny)] |= d;
    }
    let j = (((0.0 - g.origin.y) / g.spacing).round().max(0.0) as usize).min(g.ny.saturating_sub(1));
    let k = match by_layer.iter().enumerate().max_by_key(|(k, c)| (**c, std::cmp::Reverse(*k))) {
        Some((k, c)) if *c > 0 => k,
        _ => g.nz / 3,
    };
    let planes = Planes { j, k };
    // Rounded for labels (node positions carry float noise such as 0.19999…).
    let round = |v: f64| (v * 1e6).round() / 1e6;
    let (y_m, z_m) = (round(g.node(0, j, 0).y), round(g.node(0, 0, k).z));
    let (xr, yr) = extent(scenario);
    let half = g.spacing / 2.0;
    let zr = g.origin.z - half..g.node(0, 0, g.nz.saturating_sub(1)).z + half;
    let median_label = format!("vertical median plane y = {y_m} m");
    let plane_label = format!("horizontal plane z = {z_m} m");

    // A figure of two sections (median above, horizontal below) of one field.
    let sections = |name: &str, field: &dyn Fn(usize) -> f32, map: &Colormap, categorical: bool, range: (f32, f32), bar_label: &str, legend: figure::Legend, title: &str| -> Result<()> {
        let median = planes.median(&g, field);
        let horizontal = planes.horizontal(&g, field);
        let mut figs: Vec<Figure> = Vec::new();
        for (n, (values, ny, yrange, y_desc, label)) in
            [(median, g.nz, zr.clone(), "z (m)", &median_label), (horizontal, g.ny, yr.clone(), "y (m)", &plane_label)].into_iter().enumerate()
        {
            let (w, h) = FieldImage::size_for(g.nx, ny, 600);
            let image = FieldImage { field: &values, nx: g.nx, ny, width: w, height: h, range, colormap: map, categorical };
            let r = raster.colorize(&image)?;
            let bar = (!categorical).then_some(ColorBar { colormap: map, range: (range.0 as f64, range.1 as f64), label: bar_label });
            let t = if n == 0 { format!("{title}\n{title_robot}\n{label}") } else { label.to_string() };
            figs.push(figure::map_figure_with_axes(&r, (xr.clone(), "x (m)"), (yrange, y_desc), bar, legend, &t)?);
        }
        write_png(out, name, &figure::stack_vertically(&figs))
    };

    // Isotropic against six-axis: the classes on both planes, and how much
    // of each column's height the isotropic workspace loses.
    let classes = Colormap::categorical("isotropic", &[ISOTROPIC, SIX_AXIS_ONLY, STATIC_ONLY]);
    let class_field = |n: usize| class(volume.data[n]).unwrap_or(f32::NAN);
    let legend = [
        (ISOTROPIC, "isotropic: |Ẍ| = a in every direction"),
        (SIX_AXIS_ONLY, "six axis cases only"),
        (STATIC_ONLY, "static only"),
        (BACKGROUND, "outside"),
    ];
    let title = format!("Isotropic vs six-axis dynamic workspace (a = {a} m/s²): {only} nodes differ");
    sections("isotropic_difference.png", &class_field, &classes, true, (0.0, 2.0), "", &legend, &title)?;
    // Each column: how many of its six-axis nodes the isotropic workspace loses.
    let lost = Colormap::categorical("lost", &[LIGHT_BLUE, LOSS_1, LOSS_2, LOSS_3]);
    let loss: Vec<f32> = column_only
        .iter()
        .zip(&column_dynamic)
        .map(|(c, d)| if *d { (*c).min(3) as f32 } else { f32::NAN })
        .collect();
    let (w, h) = FieldImage::size_for(g.nx, g.ny, 600);
    let image = FieldImage { field: &loss, nx: g.nx, ny: g.ny, width: w, height: h, range: (0.0, 3.0), colormap: &lost, categorical: true };
    let r = raster.colorize(&image)?;
    let (one, two) = (format!("1 node ({} m)", g.spacing), format!("2 nodes ({} m)", 2.0 * g.spacing));
    let legend = [(LIGHT_BLUE, "none"), (LOSS_1, one.as_str()), (LOSS_2, two.as_str()), (LOSS_3, "3 or more"), (BACKGROUND, "no six-axis workspace")];
    let t = format!("Six-axis nodes of each column outside the isotropic workspace (a = {a} m/s²)\n{title_robot}\nseen from above");
    let fig = figure::map_figure(&r, xr.clone(), yr.clone(), None, &legend, &t)?;
    write_png(out, "isotropic_difference_top.png", &fig)?;

    let mut by_acceleration = Vec::new();
    if let Some(cap) = &maps.capability {
        // Any threshold from the one pass: sort a_max once, count above each a.
        let mut sorted: Vec<f32> = cap.iter().copied().filter(|v| *v >= 0.0).collect();
        sorted.sort_by(f32::total_cmp);
        let top = sorted.last().copied().unwrap_or(0.0) as f64;
        let mut thresholds: Vec<f64> = (0..).map(|i| i as f64 * 0.25).take_while(|a| *a < top).collect();
        thresholds.push(top);
        for a_k in thresholds {
            let below = sorted.partition_point(|v| (*v as f64) < a_k);
            let n = (sorted.len() - below) as u64;
            by_acceleration.push((a_k, n, n as f64 * g.cell_volume()));
        }
        let points: Vec<(f64, f64)> = by_acceleration.iter().map(|(a, _, v)| (*a, *v)).collect();
        let six = (a, six_axis as f64 * g.cell_volume());
        let panel = figure::Panel {
            x_label: "acceleration a (m/s²)".into(),
            y_label: "workspace volume (m³)".into(),
            series: vec![
                figure::Series { label: "isotropic: a_max ≥ a (from the capability map)".into(), points, color: plotters::style::RGBColor(48, 104, 176), dashed: false, width: 2 },
                figure::Series {
                    label: format!("six axis cases at a = {a} m/s²: {:.0} m³", six.1),
                    points: vec![(six.0, six.1 * 0.97), (six.0, six.1 * 1.03)],
                    color: plotters::style::RGBColor(230, 120, 30),
                    dashed: false,
                    width: 4,
                },
            ],
        };
        let fig = figure::line_figure(&[panel], &format!("Isotropic dynamic workspace volume versus the required acceleration\n{title_robot}"), 900, 420)?;
        write_png(out, "isotropic_volume_vs_a.png", &fig)?;

        // Only where the platform can hover; a_max < 0 means it cannot.
        let field = |n: usize| if cap[n] >= 0.0 { cap[n] } else { f32::NAN };
        let range = finite_range(planes.median(&g, field).iter().chain(planes.horizontal(&g, field).iter()));
        let viridis = Colormap::viridis();
        let title = "Capability a_max: the acceleration sustained in every direction".to_string();
        sections("capability.png", &field, &viridis, false, (0.0, range.1), "a_max (m/s²)", &[(BACKGROUND, "cannot hover")], &title)?;
    }
    if let Some(limit) = &maps.limit {
        // Codes ranked by how often they appear on the two planes.
        let mut counts = [0u64; 256];
        let in_static = |n: usize| Workspace::Static.contains(volume.data[n]);
        for n in planes.median_nodes(&g).into_iter().chain(planes.horizontal_nodes(&g)) {
            if in_static(n) {
                counts[limit[n] as usize] += 1;
            }
        }
        let mut ranked: Vec<usize> = (0..256).filter(|c| counts[*c] > 0).collect();
        ranked.sort_by(|a, b| counts[*b].cmp(&counts[*a]).then(a.cmp(b)));
        let shown = ranked.len().min(LIMIT_COLORS.len() - 1);
        let rank_of = |code: u8| ranked.iter().position(|c| *c == code as usize).map_or(shown, |r| r.min(shown)) as f32;
        let field = |n: usize| if in_static(n) { rank_of(limit[n]) } else { f32::NAN };
        let labels: Vec<String> = ranked[..shown].iter().map(|c| short_limit(LimitCode(*c as u8))).collect();
        let mut legend: Vec<([u8; 4], &str)> = labels.iter().enumerate().map(|(r, l)| (LIMIT_COLORS[r], l.as_str())).collect();
        if ranked.len() > shown {
            legend.push((LIMIT_COLORS[shown], "other"));
        }
        legend.push((BACKGROUND, "cannot hover"));
        let colors = Colormap::categorical("limits", &LIMIT_COLORS);
        let title = "Cables at a limit where a_max is reached (↑ t_max, ↓ t_min)";
        sections("limits.png", &field, &colors, true, (0.0, 7.0), "", &legend, title)?;
    }
    if let Some(winch) = &maps.winch {
        let field = |n: usize| winch[n];
        let range = finite_range(planes.median(&g, field).iter().chain(planes.horizontal(&g, field).iter()));
        let magma = Colormap::magma();
        let title = "Winch sizing: largest min-2-norm cable tension over the load cases";
        sections("winch.png", &field, &magma, false, range, "tension (N)", &[(BACKGROUND, "some load case infeasible")], title)?;
    }

    let cell = g.cell_volume();
    let findings = BeyondFindings {
        acceleration_m_s2: a,
        grid_spacing_m: g.spacing,
        static_nodes: stat,
        six_axis_nodes: six_axis,
        isotropic_nodes: iso,
        six_axis_only_nodes: only,
        six_axis_only_m3: only as f64 * cell,
        isotropic_outside_six_axis_nodes: outside,
        isotropic_six_axis_ratio: (six_axis > 0).then(|| iso as f64 / six_axis as f64),
        isotropic_static_ratio: (stat > 0).then(|| iso as f64 / stat as f64),
        median_plane_y_m: y_m,
        difference_plane_z_m: z_m,
        six_axis_only_by_height: by_layer.iter().enumerate().map(|(k, c)| (g.node(0, 0, k).z, *c)).collect(),
        isotropic_by_acceleration: by_acceleration,
        boundary_insets: boundary_insets(scenario),
    };
    out.write("beyond.json", (serde_json::to_string_pretty(&findings).unwrap_or_default() + "\n").as_bytes())?;
    Ok(findings)
}

/// `cable 1↑ 3↓`: cables at t_max (↑) and t_min (↓).
fn short_limit(code: LimitCode) -> String {
    let mut parts: Vec<String> = code.at_max().iter().map(|i| format!("{}↑", i + 1)).collect();
    parts.extend(code.at_min().iter().map(|i| format!("{}↓", i + 1)));
    format!("cables {}", parts.join(" "))
}
