//! The ground footprint versus mast height (paper Fig. 6): for each mast
//! height H, the workspace at ground level (z = 0) on a 2-D grid, its area,
//! its side along the median line and how well it fills its bounding box
//! (1 for a rectangle; concave edges lower it).

use glam::DVec3;
use serde::Serialize;

use super::Workspace;
use crate::config::Scenario;
use crate::error::{Error, Result};
use crate::geometry::Grid;
use crate::physics::PoseEvaluator;

/// Figures of one footprint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct FootprintMetrics {
    /// Ground nodes in the workspace.
    pub nodes: u64,
    /// nodes × s², m².
    pub area_m2: f64,
    /// Length of the footprint's chord along the median line through the
    /// rig's centre (bisection at both ends), m; `None` when the centre is
    /// outside the footprint.
    pub side_m: Option<f64>,
    /// area / area of the nodes' bounding box (cells of s × s); `None` when
    /// empty.
    pub bbox_fill: Option<f64>,
}

/// One mast height of the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct FootprintRow {
    #[serde(rename = "H_m")]
    pub h_m: f64,
    pub dynamic: FootprintMetrics,
    #[serde(rename = "static")]
    pub static_: FootprintMetrics,
}

/// The most mast heights one footprint sweep takes: each is a ground grid to
/// evaluate (~20 ms at 0.1 m for Table 1 on two cores), so 2,000 heights
/// are under a minute, and a range like `1:1e6:1` is refused at once rather
/// than running for hours (silently, under `--quiet`).
pub const MAX_SWEEP_HEIGHTS: usize = 2_000;

/// The default mast heights of a footprint sweep: the paper's Fig. 6 sweep
/// (1 to 15 m in 0.5 m steps for its 15 m masts) scaled to the rig's own
/// mast height H (the highest pulley of an explicit rig): 29 heights from
/// H/15 to H, to the centimetre. For Table 1 they are the paper's heights
/// exactly.
pub fn default_heights(s: &Scenario) -> Vec<f64> {
    let h = s.rig.mast_height();
    (0..29).map(|k| ((h / 15.0 + k as f64 * (h - h / 15.0) / 28.0) * 100.0).round() / 100.0).collect()
}

/// Refuse a sweep of more heights than [`MAX_SWEEP_HEIGHTS`], or a height
/// below [`MIN_SWEEP_HEIGHT_M`].
pub fn check_sweep_heights(heights: &[f64]) -> Result<()> {
    check_sweep_count(heights)?;
    // A mast of 10⁻³⁰⁰ m is a slip, not a rig (the grid would be one layer
    // at the ground); the upper end is the configuration's 10 km.
    if let Some(h) = heights.iter().find(|h| !(h.is_finite() && **h >= MIN_SWEEP_HEIGHT_M)) {
        let what = if *h > 0.0 { "is below" } else { "must be positive and at least" };
        return Err(Error::Range(format!("footprint sweep: mast_height = {} {what} {} m", crate::config::num(*h), crate::config::num(MIN_SWEEP_HEIGHT_M))));
    }
    Ok(())
}

/// Refuse a sweep of more heights than [`MAX_SWEEP_HEIGHTS`] (before any
/// height is looked at: a range like `1:1e6:1` is refused at once).
pub fn check_sweep_count(heights: &[f64]) -> Result<()> {
    if heights.len() > MAX_SWEEP_HEIGHTS {
        return Err(Error::Range(format!(
            "the footprint sweep has {} mast heights, more than the {MAX_SWEEP_HEIGHTS} one sweep takes: use a larger step (e.g. 1:15:0.01 is 1,401 heights)",
            heights.len()
        )));
    }
    Ok(())
}

/// The lowest mast height of a footprint sweep, m.
pub const MIN_SWEEP_HEIGHT_M: f64 = 0.01;

/// The ground-level scenario of the rig with masts of height `h`
/// ([`Scenario::with_mast_height`]): the same robot and motion, a 2-D grid
/// at z = 0 over the pulley box.
pub fn ground_scenario(base: &Scenario, h: f64, spacing: f64) -> Result<Scenario> {
    base.with_mast_height(h).and_then(|at_h| at_h.with_ground_grid(spacing)).map_err(|e| match e {
        Error::ConfigInvalid { message, .. } => Error::ConfigInvalid { origin: format!("footprint sweep at H = {h} m"), message },
        other => other,
    })
}

/// The footprint row of a scenario (its own mast height): evaluate its
/// ground grid at `spacing` on `engine` and measure both workspaces.
pub fn footprint_row(s: &Scenario, spacing: f64, engine: &crate::backend::Engine) -> Result<(FootprintRow, Vec<u8>)> {
    ground_footprint(&s.with_ground_grid(spacing)?, engine)
}

/// The footprint row of a ground-level scenario ([`ground_scenario`],
/// [`Scenario::with_ground_grid`]) and its bitmask.
pub fn ground_footprint(ground: &Scenario, engine: &crate::backend::Engine) -> Result<(FootprintRow, Vec<u8>)> {
    let ev = engine.evaluate(ground, crate::backend::EvalOptions::default(), &crate::progress::Silent)?;
    let masks = ev.volume.data;
    let row = FootprintRow {
        // To the nanometre: masts scaled to h put the highest pulley at
        // top·h/top, which can miss h by one rounding (3.5999999999999996).
        h_m: (ground.rig.mast_height() * 1e9).round() / 1e9,
        dynamic: metrics(ground, &masks, Workspace::Dynamic),
        static_: metrics(ground, &masks, Workspace::Static),
    };
    Ok((row, masks))
}

/// Metrics of the footprint of `ws` from a ground-level bitmask.
pub fn metrics(scenario: &Scenario, masks: &[u8], ws: Workspace) -> FootprintMetrics {
    let g: Grid = scenario.grid;
    let (mut nodes, mut lo, mut hi) = (0u64, (usize::MAX, usize::MAX), (0usize, 0usize));
    for j in 0..g.ny {
        for i in 0..g.nx {
            if ws.contains(masks[g.index(i, j, 0)]) {
                nodes += 1;
                lo = (lo.0.min(i), lo.1.min(j));
                hi = (hi.0.max(i), hi.1.max(j));
            }
        }
    }
    let cell = g.spacing * g.spacing;
    let area = nodes as f64 * cell;
    let bbox_fill = (nodes > 0).then(|| area / (((hi.0 - lo.0 + 1) * (hi.1 - lo.1 + 1)) as f64 * cell));
    let eval = PoseEvaluator::new(&scenario.robot, &scenario.motion);
    FootprintMetrics { nodes, area_m2: area, side_m: median_side(&eval, ws, &g), bbox_fill }
}

/// The side of the dynamic ground footprint of a square rig with masts of
/// height `h` (the chord along the median through the centre, bisection to
/// 1 µm; `None` when the centre is outside). `spacing` sets the outward
/// search step (a quarter of it) and the extent, as in the sweep.
pub fn dynamic_side_at(base: &Scenario, h: f64, spacing: f64) -> Result<Option<f64>> {
    let ground = ground_scenario(base, h, spacing)?;
    let eval = PoseEvaluator::new(&ground.robot, &ground.motion);
    Ok(median_side(&eval, Workspace::Dynamic, &ground.grid))
}

/// The chord of the footprint along the median (y = centre) through the
/// centre of the ground grid ([`super::coverage::chord`] along x).
fn median_side(eval: &PoseEvaluator, ws: Workspace, g: &Grid) -> Option<f64> {
    let (lo, hi) = (g.origin, g.node(g.nx - 1, g.ny - 1, 0));
    super::coverage::chord(eval, ws, g, DVec3::X, DVec3::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0, g.origin.z))
}

impl FootprintRow {
    pub fn csv_header() -> &'static str {
        "H_m,dynamic_area_m2,dynamic_side_m,dynamic_bbox_fill,static_area_m2,static_side_m,static_bbox_fill\n"
    }

    /// The six metrics as CSV fields (no H), as both CSVs write them.
    pub fn csv_fields(&self) -> [String; 6] {
        let o = |v: Option<f64>| v.map(|v| format!("{v:.4}")).unwrap_or_default();
        [
            format!("{:.4}", self.dynamic.area_m2),
            o(self.dynamic.side_m),
            o(self.dynamic.bbox_fill),
            format!("{:.4}", self.static_.area_m2),
            o(self.static_.side_m),
            o(self.static_.bbox_fill),
        ]
    }

    pub fn csv_line(&self) -> String {
        format!("{},{}\n", self.h_m, self.csv_fields().join(","))
    }
}
