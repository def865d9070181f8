//! The isotropic dynamic workspace (|Ẍ| = a in every direction) against the
//! paper's six-axis one: where they differ, node by node and column by
//! column; the isotropic volume for every a from the capability map; and
//! how far inside the six-axis boundary the isotropic one lies.

use glam::DVec3;
use plotters::style::RGBColor;
use serde::Serialize;

use super::maps::{AccelerationFindings, FieldStyle, SectionLayout};
use crate::config::Scenario;
use crate::error::Result;
use crate::geometry::Grid;
use crate::load::ISOTROPIC_BIT;
use crate::physics::PoseEvaluator;
use crate::render::colorize::FieldImage;
use crate::render::figure::{self, Figure};
use crate::render::{BACKGROUND, Colormap};
use crate::sections::{Ray, Workspace};
use crate::volume::WorkspaceVolume;

const ISOTROPIC: [u8; 4] = [48, 104, 176, 255];
const SIX_AXIS_ONLY: [u8; 4] = [230, 120, 30, 255];
const STATIC_ONLY: [u8; 4] = [176, 176, 176, 255];
const LIGHT_BLUE: [u8; 4] = [198, 219, 239, 255];
const LOSS_1: [u8; 4] = [253, 174, 97, 255];
const LOSS_2: [u8; 4] = [230, 85, 13, 255];
const LOSS_3: [u8; 4] = [127, 39, 4, 255];

/// The isotropic and six-axis workspaces of a volume, counted.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Comparison {
    pub static_nodes: u64,
    pub six_axis_nodes: u64,
    pub isotropic_nodes: u64,
    /// Six-axis nodes outside the isotropic workspace.
    pub six_axis_only_nodes: u64,
    /// Isotropic nodes outside the six-axis workspace.
    pub outside_six_axis_nodes: u64,
    /// Six-axis-only nodes per grid layer k.
    pub six_axis_only_by_layer: Vec<u64>,
    /// Per (x, y) column, row-major: its six-axis-only nodes, and whether it
    /// holds any six-axis node.
    column_six_axis_only: Vec<u32>,
    column_six_axis: Vec<bool>,
}

impl Comparison {
    pub fn of(volume: &WorkspaceVolume) -> Self {
        let g = volume.grid;
        let mut c = Comparison {
            static_nodes: 0,
            six_axis_nodes: 0,
            isotropic_nodes: 0,
            six_axis_only_nodes: 0,
            outside_six_axis_nodes: 0,
            six_axis_only_by_layer: vec![0; g.nz],
            column_six_axis_only: vec![0; g.nx * g.ny],
            column_six_axis: vec![false; g.nx * g.ny],
        };
        for (n, &m) in volume.data.iter().enumerate() {
            let (six_axis, isotropic) = (Workspace::Dynamic.contains(m), m & ISOTROPIC_BIT != 0);
            let (i, j, k) = g.ijk(n);
            let column = g.index(i, j, 0);
            c.six_axis_nodes += six_axis as u64;
            c.isotropic_nodes += isotropic as u64;
            c.static_nodes += Workspace::Static.contains(m) as u64;
            c.outside_six_axis_nodes += (isotropic && !six_axis) as u64;
            if six_axis && !isotropic {
                c.six_axis_only_nodes += 1;
                c.six_axis_only_by_layer[k] += 1;
                c.column_six_axis_only[column] += 1;
            }
            c.column_six_axis[column] |= six_axis;
        }
        c
    }
}

/// The class of a node: 0 isotropic, 1 six axis cases only, 2 static only;
/// `None` outside.
fn class(m: u8) -> Option<f32> {
    if m & ISOTROPIC_BIT != 0 {
        Some(0.0)
    } else if Workspace::Dynamic.contains(m) {
        Some(1.0)
    } else if Workspace::Static.contains(m) {
        Some(2.0)
    } else {
        None
    }
}

/// The isotropic workspace for every threshold from the one capability map:
/// (a, nodes with a_max ≥ a, m³), a in steps of 0.25 m/s² up to the largest
/// a_max, which comes last.
pub(super) fn volume_by_acceleration(capability: &[f32], g: &Grid) -> Vec<(f64, u64, f64)> {
    // Any threshold from the one pass: sort a_max once, count above each a.
    let mut sorted: Vec<f32> = capability.iter().copied().filter(|v| *v >= 0.0).collect();
    sorted.sort_by(f32::total_cmp);
    let top = sorted.last().copied().unwrap_or(0.0) as f64;
    let mut thresholds: Vec<f64> = (0..).map(|i| i as f64 * 0.25).take_while(|a| *a < top).collect();
    thresholds.push(top);
    thresholds
        .into_iter()
        .map(|a| {
            let below = sorted.partition_point(|v| (*v as f64) < a);
            let n = (sorted.len() - below) as u64;
            (a, n, n as f64 * g.cell_volume())
        })
        .collect()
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
pub(super) fn boundary_insets(scenario: &Scenario) -> Vec<BoundaryInset> {
    let eval = PoseEvaluator::new(&scenario.robot, &scenario.motion);
    let six_axis = |x: DVec3| Workspace::Dynamic.at(&eval, x);
    let isotropic = |x: DVec3| eval.beyond_at(x, &[]).is_some_and(|b| b.isotropic);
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

/// The classes on both planes (`isotropic_difference.png`).
pub(super) fn difference_figure(layout: &SectionLayout, volume: &WorkspaceVolume, c: &Comparison) -> Result<Figure> {
    let classes = Colormap::categorical("isotropic", &[ISOTROPIC, SIX_AXIS_ONLY, STATIC_ONLY]);
    let legend = [
        (ISOTROPIC, "isotropic: |Ẍ| = a in every direction"),
        (SIX_AXIS_ONLY, "six axis cases only"),
        (STATIC_ONLY, "static only"),
        (BACKGROUND, "outside"),
    ];
    let title = format!("Isotropic vs six-axis dynamic workspace (a = {} m/s²): {} nodes differ", layout.acceleration, c.six_axis_only_nodes);
    let style = FieldStyle { colormap: &classes, categorical: true, range: (0.0, 2.0), bar_label: "", legend: &legend, title: &title };
    layout.figure(&|n| class(volume.data[n]).unwrap_or(f32::NAN), &style)
}

/// Seen from above: how many of each column's six-axis nodes the isotropic
/// workspace loses (`isotropic_difference_top.png`).
pub(super) fn column_loss_figure(layout: &SectionLayout, c: &Comparison) -> Result<Figure> {
    let g = &layout.grid;
    let lost = Colormap::categorical("lost", &[LIGHT_BLUE, LOSS_1, LOSS_2, LOSS_3]);
    let loss: Vec<f32> = c
        .column_six_axis_only
        .iter()
        .zip(&c.column_six_axis)
        .map(|(n, any)| if *any { (*n).min(3) as f32 } else { f32::NAN })
        .collect();
    let (w, h) = FieldImage::size_for(g.nx, g.ny, 600);
    let image = FieldImage { field: &loss, nx: g.nx, ny: g.ny, width: w, height: h, range: (0.0, 3.0), colormap: &lost, categorical: true };
    let (r, x, y) = layout.with_site(layout.raster.colorize(&image)?);
    let (one, two) = (format!("1 node ({} m)", g.spacing), format!("2 nodes ({} m)", 2.0 * g.spacing));
    let mut legend = vec![(LIGHT_BLUE, "none"), (LOSS_1, one.as_str()), (LOSS_2, two.as_str()), (LOSS_3, "3 or more"), (BACKGROUND, "no six-axis workspace")];
    legend.extend(crate::render::overlay::site_legend(&layout.site));
    let title = format!("Six-axis nodes of each column outside the isotropic workspace (a = {} m/s²)\n{}\nseen from above", layout.acceleration, layout.robot);
    figure::map_figure(&r, x, y, None, &legend, &title)
}

/// The isotropic volume against a, with the six-axis volume at the
/// configured a (`isotropic_volume_vs_a.png`).
pub(super) fn volume_figure(layout: &SectionLayout, findings: &AccelerationFindings) -> Result<Figure> {
    let a = layout.acceleration;
    let points: Vec<(f64, f64)> = findings.isotropic_by_acceleration.iter().map(|(a, _, v)| (*a, *v)).collect();
    let six = (a, findings.six_axis_nodes as f64 * layout.grid.cell_volume());
    let panel = figure::Panel {
        x_label: "acceleration a (m/s²)".into(),
        y_label: "workspace volume (m³)".into(),
        series: vec![
            figure::Series { label: "isotropic: a_max ≥ a (from the capability map)".into(), points, color: RGBColor(48, 104, 176), dashed: false, width: 2 },
            figure::Series {
                label: format!("six axis cases at a = {a} m/s²: {:.0} m³", six.1),
                points: vec![(six.0, six.1 * 0.97), (six.0, six.1 * 1.03)],
                color: RGBColor(230, 120, 30),
                dashed: false,
                width: 4,
            },
        ],
    };
    figure::line_figure(&[panel], &format!("Isotropic dynamic workspace volume versus the required acceleration\n{}", layout.robot), 900, 420)
}
