//! `path_plan.png` of `cablespace check-path`: a plan view (x–y, m) of the
//! camera move over the workspace.
//!
//! The background is the horizontal section of the workspace at the move's
//! lowest height ([`Scenario::with_plane_grid`], evaluated on the CPU):
//! dynamic (for the configured acceleration a along ±x, ±y, ±z), static
//! only, or neither, coloured as the ground footprints are. When the move's
//! height varies the subtitle says so: higher up the section of a rig whose
//! pulleys are above the move is usually smaller, so a sample drawn over the
//! workspace may still be outside it at its own height — its own check (the
//! colour of the line) is what decides. The move is drawn on top: samples
//! that pass in one colour, the infeasible windows in red, the start and
//! the end as rings that leave the line under them visible.
//!
//! The plotted area covers the pulleys' box and the move, but reaches at
//! most half the box's larger side beyond the box (where no cable robot has
//! a workspace): samples further out are clipped and counted in the
//! subtitle. The section's spacing is the scenario's grid spacing, coarsened
//! to at most [`MAX_CELLS`] cells across.

use std::ops::Range;

use super::write_figure;
use crate::config::Scenario;
use crate::error::Result;
use crate::output::OutputDir;
use crate::render::colorize::{FieldImage, colorize_cpu};
use crate::render::figure::{self, Figure};
use crate::render::{BACKGROUND, Colormap, Raster};
use crate::sections::Workspace;
use crate::trajectory::PathReport;

/// Most cells of the section along its wider side.
pub const MAX_CELLS: usize = 250;
/// Raster size target along the wider side, px.
const TARGET_PX: u32 = 760;

const STATIC_ONLY: [u8; 4] = PathPlan::STATIC_ONLY;
const DYNAMIC: [u8; 4] = PathPlan::DYNAMIC;
const FEASIBLE: [u8; 4] = PathPlan::FEASIBLE;
const INFEASIBLE: [u8; 4] = PathPlan::INFEASIBLE;
const START: [u8; 4] = PathPlan::START;
const END: [u8; 4] = PathPlan::END;

/// Half-width of the move's line, px.
const LINE_RADIUS: f64 = 1.6;
/// Radius of the dot on every infeasible sample (a one-sample window has no
/// line of its own), px.
const DOT_RADIUS: f64 = 2.6;
/// The start ring (inner, outer radius) and the end square (inner, outer
/// half-side), px.
/// The ring sits inside the square, so both show on a closed loop.
const START_RING: (f64, f64) = (3.6, 5.8);
const END_SQUARE: (f64, f64) = (7.2, 9.6);

/// Where a raster covering x ∈ `x`, y ∈ `y` (m) puts a point: the layout of
/// [`colorize_cpu`] (cell i from the left, row 0 at the highest y), so a
/// point falls in the pixel of the cell that holds it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanAxes {
    pub x: Range<f64>,
    pub y: Range<f64>,
    pub width: u32,
    pub height: u32,
}

impl PlanAxes {
    /// Continuous pixel coordinates of (x, y): (0, 0) is the raster's
    /// top-left corner, pixel (px, py) spans [px, px + 1) × [py, py + 1).
    pub fn to_pixel(&self, x: f64, y: f64) -> (f64, f64) {
        let u = (x - self.x.start) / (self.x.end - self.x.start) * self.width as f64;
        let v = (self.y.end - y) / (self.y.end - self.y.start) * self.height as f64;
        (u, v)
    }

    /// The pixel holding (x, y), if it is on the raster.
    pub fn pixel(&self, x: f64, y: f64) -> Option<(u32, u32)> {
        let (u, v) = self.to_pixel(x, y);
        let (px, py) = (u.floor(), v.floor());
        (px >= 0.0 && py >= 0.0 && px < self.width as f64 && py < self.height as f64).then_some((px as u32, py as u32))
    }
}

/// Distance from `p` to the segment `a`–`b`.
fn distance_to_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 { (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    let (cx, cy) = (a.0 + t * dx, a.1 + t * dy);
    ((p.0 - cx).powi(2) + (p.1 - cy).powi(2)).sqrt()
}

/// Colour every pixel whose centre `inside` accepts, within `reach` px of
/// the box `lo`–`hi` (continuous pixel coordinates), clipped to the raster.
fn fill(r: &mut Raster, lo: (f64, f64), hi: (f64, f64), reach: f64, color: [u8; 4], inside: impl Fn((f64, f64)) -> bool) {
    let clamp = |v: f64, n: u32| v.clamp(0.0, n as f64) as u32;
    let (x0, x1) = (clamp((lo.0 - reach).floor(), r.width), clamp((hi.0 + reach).ceil() + 1.0, r.width));
    let (y0, y1) = (clamp((lo.1 - reach).floor(), r.height), clamp((hi.1 + reach).ceil() + 1.0, r.height));
    for py in y0..y1 {
        for px in x0..x1 {
            if inside((px as f64 + 0.5, py as f64 + 0.5)) {
                r.pixels[(py * r.width + px) as usize] = color;
            }
        }
    }
}

/// A line of half-width `radius` px from `a` to `b` (pixel coordinates):
/// the pixels whose centres are within `radius` of the segment.
pub fn draw_segment(r: &mut Raster, a: (f64, f64), b: (f64, f64), radius: f64, color: [u8; 4]) {
    if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
        return;
    }
    // Far outside the raster: nothing to draw (and no huge box to scan).
    let (w, h) = (r.width as f64, r.height as f64);
    let lo = (a.0.min(b.0), a.1.min(b.1));
    let hi = (a.0.max(b.0), a.1.max(b.1));
    if hi.0 < -radius || hi.1 < -radius || lo.0 > w + radius || lo.1 > h + radius {
        return;
    }
    fill(r, lo, hi, radius, color, |p| distance_to_segment(p, a, b) <= radius);
}

/// A ring (annulus) around `c` between radii `inner` and `outer`, px.
pub fn draw_ring(r: &mut Raster, c: (f64, f64), (inner, outer): (f64, f64), color: [u8; 4]) {
    fill(r, c, c, outer, color, |p| {
        let d = ((p.0 - c.0).powi(2) + (p.1 - c.1).powi(2)).sqrt();
        d >= inner && d <= outer
    });
}

/// The outline of a square around `c`, between half-sides `inner` and `outer`, px.
pub fn draw_square(r: &mut Raster, c: (f64, f64), (inner, outer): (f64, f64), color: [u8; 4]) {
    fill(r, c, c, outer, color, |p| {
        let d = (p.0 - c.0).abs().max((p.1 - c.1).abs());
        d >= inner && d <= outer
    });
}

/// Draw the move onto a raster laid out by `axes`: each segment between two
/// samples coloured half by half after the sample at that end (so the line
/// turns red halfway to an infeasible sample), red on top of the rest, a red
/// dot on every infeasible sample, then the start ring and the end square.
pub fn draw_path(r: &mut Raster, axes: &PlanAxes, report: &PathReport) {
    let pts: Vec<(f64, f64)> = report.checks.iter().map(|c| axes.to_pixel(c.position_m[0], c.position_m[1])).collect();
    let ok: Vec<bool> = report.checks.iter().map(|c| c.feasible).collect();
    for pass in [true, false] {
        for i in 1..pts.len() {
            let mid = ((pts[i - 1].0 + pts[i].0) / 2.0, (pts[i - 1].1 + pts[i].1) / 2.0);
            for (end, feasible) in [(pts[i - 1], ok[i - 1]), (pts[i], ok[i])] {
                if feasible == pass {
                    draw_segment(r, end, mid, LINE_RADIUS, if pass { FEASIBLE } else { INFEASIBLE });
                }
            }
        }
        if pts.len() == 1 {
            // A single sample: its dot.
            if ok[0] == pass {
                draw_segment(r, pts[0], pts[0], DOT_RADIUS, if pass { FEASIBLE } else { INFEASIBLE });
            }
        }
    }
    for (p, _) in pts.iter().zip(&ok).filter(|(_, ok)| !**ok) {
        draw_segment(r, *p, *p, DOT_RADIUS, INFEASIBLE);
    }
    if let (Some(first), Some(last)) = (pts.first(), pts.last()) {
        draw_ring(r, *first, START_RING, START);
        draw_square(r, *last, END_SQUARE, END);
    }
}

/// `v` to the millimetre, without trailing zeros.
fn mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0 + 0.0
}

/// The plan view of one move: the section under it and the axes.
#[derive(Debug, Clone)]
pub struct PathPlan {
    /// The horizontal section the background shows (`None` when none could
    /// be made: no samples, or a height the configuration refuses).
    pub section: Option<Scenario>,
    /// Its bitmasks, one per node of the section's grid.
    pub masks: Vec<u8>,
    /// The section's height (the move's lowest z), m.
    pub z_m: f64,
    /// The move's highest z, m.
    pub z_max_m: f64,
    pub axes: PlanAxes,
    /// Samples outside the plotted area (clipped).
    pub clipped_samples: usize,
    /// Why there is no section, when there is none.
    pub no_section: Option<String>,
}

impl PathPlan {
    /// The colours of the figure (RGBA): the section's cells…
    pub const STATIC_ONLY: [u8; 4] = [176, 176, 176, 255];
    pub const DYNAMIC: [u8; 4] = [48, 104, 176, 255];
    /// …the move where its samples pass, in its infeasible windows, and
    /// the start ring and end square.
    pub const FEASIBLE: [u8; 4] = [245, 130, 0, 255];
    pub const INFEASIBLE: [u8; 4] = [215, 25, 25, 255];
    pub const START: [u8; 4] = [0, 170, 60, 255];
    pub const END: [u8; 4] = [140, 0, 170, 255];

    /// The plan view of `report`'s move for the rig, robot and motion of
    /// `base` (its grid sets only the spacing).
    pub fn new(base: &Scenario, report: &PathReport) -> PathPlan {
        let xy = || report.checks.iter().map(|c| (c.position_m[0], c.position_m[1]));
        let z_m = report.checks.iter().map(|c| c.position_m[2]).fold(f64::INFINITY, f64::min);
        let z_max_m = report.checks.iter().map(|c| c.position_m[2]).fold(f64::NEG_INFINITY, f64::max);
        // The pulleys' box, the move within the reach beyond it.
        let (plo, phi) = base.robot.pulley_bounds();
        let reach = (0.5 * (phi.x - plo.x).max(phi.y - plo.y)).max(1.0);
        let zone = ([plo.x - reach, phi.x + reach], [plo.y - reach, phi.y + reach]);
        let (mut bx, mut by) = ([plo.x, phi.x], [plo.y, phi.y]);
        for (x, y) in xy() {
            bx = [bx[0].min(x.max(zone.0[0])), bx[1].max(x.min(zone.0[1]))];
            by = [by[0].min(y.max(zone.1[0])), by[1].max(y.min(zone.1[1]))];
        }
        let widest = (bx[1] - bx[0]).max(by[1] - by[0]);
        let spacing = base.grid_spec.spacing.max(widest / MAX_CELLS as f64);
        let beyond_box = bx[0] < plo.x || bx[1] > phi.x || by[0] < plo.y || by[1] > phi.y;
        let section = if report.checks.is_empty() {
            Err("the move has no samples".to_string())
        } else {
            base.with_plane_grid(z_m, spacing).map_err(|e| e.to_string()).and_then(|plane| {
                if !beyond_box {
                    return Ok(plane);
                }
                // Widen the pulleys' box to the move (half a spacing beyond
                // it, so its outer samples are on cells of their own).
                let mut c = plane.config();
                let half = spacing / 2.0;
                c.grid.x = Some([bx[0] - half, bx[1] + half]);
                c.grid.y = Some([by[0] - half, by[1] + half]);
                c.validate().map_err(|e| e.0)
            })
        };
        let (section, masks, no_section) = match section.and_then(|s| crate::backend::cpu::evaluate(&s, &crate::progress::Silent).map(|v| (s, v.data)).map_err(|e| e.to_string())) {
            Ok((s, masks)) => (Some(s), masks, None),
            Err(why) => (None, Vec::new(), Some(why)),
        };
        let axes = match &section {
            Some(s) => {
                let (x, y) = super::extent(s);
                let (width, height) = FieldImage::size_for(s.grid.nx, s.grid.ny, TARGET_PX);
                PlanAxes { x, y, width, height }
            }
            None => {
                let (w, h) = ((bx[1] - bx[0]).max(1e-3), (by[1] - by[0]).max(1e-3));
                let (width, height) = if w >= h { (TARGET_PX, ((TARGET_PX as f64 * h / w).round() as u32).max(1)) } else { (((TARGET_PX as f64 * w / h).round() as u32).max(1), TARGET_PX) };
                PlanAxes { x: bx[0]..bx[0] + w, y: by[0]..by[0] + h, width, height }
            }
        };
        let clipped_samples = xy().filter(|&(x, y)| !(axes.x.contains(&x) && axes.y.contains(&y))).count();
        PathPlan { section, masks, z_m: mm(z_m), z_max_m: mm(z_max_m), axes, clipped_samples, no_section }
    }

    /// The section coloured (dynamic, static only, neither) with the move on top.
    pub fn raster(&self, report: &PathReport) -> Raster {
        let a = &self.axes;
        let mut r = match &self.section {
            Some(s) => {
                let field: Vec<f32> = self
                    .masks
                    .iter()
                    .map(|&m| if Workspace::Dynamic.contains(m) { 2.0 } else if Workspace::Static.contains(m) { 1.0 } else { 0.0 })
                    .collect();
                let colors = Colormap::categorical("path plan", &[BACKGROUND, STATIC_ONLY, DYNAMIC]);
                let image = FieldImage { field: &field, nx: s.grid.nx, ny: s.grid.ny, width: a.width, height: a.height, range: (0.0, 2.0), colormap: &colors, categorical: true };
                colorize_cpu(&image)
            }
            None => Raster { width: a.width, height: a.height, pixels: vec![BACKGROUND; (a.width * a.height) as usize] },
        };
        if let Some(s) = &self.section {
            crate::render::overlay::draw(&mut r, &a.x, &a.y, &crate::render::overlay::site_outlines(&s.site));
        }
        draw_path(&mut r, a, report);
        r
    }

    /// One line on the section: where it is taken, its spacing, the
    /// dynamic workspace's acceleration, clipped samples.
    pub fn describe(&self) -> String {
        let mut t = match (&self.section, &self.no_section) {
            (Some(s), _) => {
                let at = if self.z_max_m > self.z_m {
                    format!("workspace section at the move's lowest z = {} m (it climbs to {} m)", self.z_m, self.z_max_m)
                } else {
                    format!("workspace section at the move's height z = {} m", self.z_m)
                };
                format!("{at}, grid {} m; dynamic: a = {} m/s²", mm(s.grid.spacing), s.motion.acceleration)
            }
            (None, why) => format!("no workspace section: {}", why.as_deref().unwrap_or("none")),
        };
        if self.clipped_samples > 0 {
            let n = self.clipped_samples;
            t.push_str(&format!("; {n} sample{} beyond the plot", if n == 1 { "" } else { "s" }));
        }
        t
    }

    /// The figure: the raster with axes, a legend and the title.
    pub fn figure(&self, report: &PathReport, subtitle: &str) -> Result<Figure> {
        let verdict = match report.first_infeasible {
            Some(i) => {
                let n = report.infeasible_windows.len();
                format!("infeasible in {n} window{} from sample {i} (t = {} s)", if n == 1 { "" } else { "s" }, report.checks[i].t_s)
            }
            None => format!("feasible at all {} samples", report.samples),
        };
        let mut legend = vec![];
        if self.section.is_some() {
            legend.extend([(DYNAMIC, "dynamic workspace"), (STATIC_ONLY, "static only"), (BACKGROUND, "neither")]);
        }
        if let Some(s) = &self.section {
            legend.extend(crate::render::overlay::site_legend(&s.site));
        }
        legend.extend([(FEASIBLE, "move: feasible samples"), (INFEASIBLE, "infeasible windows"), (START, "start (ring)"), (END, "end (square)")]);
        let title = format!("Camera move, plan view: {verdict}\n{subtitle}\n{}", self.describe());
        figure::map_figure(&self.raster(report), self.axes.x.clone(), self.axes.y.clone(), None, &legend, &title)
    }
}

/// `path_plan.png`: the move over the workspace section at its height.
pub fn write_path_plan(base: &Scenario, report: &PathReport, subtitle: &str, out: &OutputDir) -> Result<PathPlan> {
    let plan = PathPlan::new(base, report);
    write_figure(out, "path_plan", &plan.figure(report, subtitle)?)?;
    Ok(plan)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::colorize::cell_of;

    /// A point goes to the pixel of the cell colorize shows it in: at the
    /// cell's node and near its corners, on grids upscaled (several pixels
    /// per cell) and downscaled, y up.
    #[test]
    fn points_land_on_the_pixels_of_their_cells() {
        for (nx, ny, target) in [(7usize, 4usize, 600u32), (151, 151, 600), (300, 120, 600), (900, 700, 600), (5, 9, 10)] {
            let (width, height) = FieldImage::size_for(nx, ny, target);
            let (s, ox, oy) = (0.25, -3.0, 2.0);
            let axes = PlanAxes { x: ox - s / 2.0..ox + (nx as f64 - 0.5) * s, y: oy - s / 2.0..oy + (ny as f64 - 0.5) * s, width, height };
            let field: Vec<f32> = (0..nx * ny).map(|n| n as f32).collect();
            let map = Colormap::categorical("ids", &[[0; 4]]);
            let image = FieldImage { field: &field, nx, ny, width, height, range: (0.0, 1.0), colormap: &map, categorical: true };
            let p = image.params();
            for j in (0..ny).step_by(ny.div_ceil(13)) {
                for i in (0..nx).step_by(nx.div_ceil(13)) {
                    let (x, y) = (ox + i as f64 * s, oy + j as f64 * s);
                    let (px, py) = axes.pixel(x, y).unwrap();
                    let (ci, cj) = cell_of(&p, px, py);
                    // Upscaled: exactly the cell; downscaled: the nearest-cell sampling is off by at most one.
                    let tol = if width as usize >= nx { 0 } else { 1 };
                    assert!((ci as i64 - i as i64).abs() <= tol && (cj as i64 - j as i64).abs() <= tol, "{nx}×{ny}: node ({i}, {j}) at pixel ({px}, {py}) shows cell ({ci}, {cj})");
                    if width as usize >= nx {
                        for (dx, dy) in [(-0.49, -0.49), (0.49, 0.49), (-0.49, 0.49), (0.49, -0.49)] {
                            let (px, py) = axes.pixel(x + dx * s, y + dy * s).unwrap();
                            assert_eq!(cell_of(&p, px, py), (i as u32, j as u32), "{nx}×{ny}: corner of cell ({i}, {j})");
                        }
                    }
                }
            }
            // y up: the highest y is row 0, the lowest the last row.
            assert_eq!(axes.pixel(ox, axes.y.end - 1e-9).unwrap().1, 0);
            assert_eq!(axes.pixel(ox, axes.y.start + 1e-9).unwrap().1, height - 1);
            assert!(axes.pixel(ox, oy + (ny - 1) as f64 * s).unwrap().1 < axes.pixel(ox, oy).unwrap().1);
            assert!(axes.pixel(ox - s, oy).is_none() && axes.pixel(ox, oy + ny as f64 * s).is_none());
        }
    }

    #[test]
    fn segments_rings_and_squares_cover_what_they_should() {
        let mut r = Raster { width: 40, height: 30, pixels: vec![BACKGROUND; 1200] };
        let red = INFEASIBLE;
        draw_segment(&mut r, (5.0, 5.5), (35.0, 5.5), 1.6, red);
        let at = |r: &Raster, x: u32, y: u32| r.pixels[(y * r.width + x) as usize];
        for x in 5..35 {
            assert_eq!(at(&r, x, 5), red);
            assert_eq!(at(&r, x, 4), red);
            assert_eq!(at(&r, x, 8), BACKGROUND);
        }
        assert_eq!(at(&r, 37, 5), BACKGROUND);
        // Far off the raster: nothing, and no panic.
        draw_segment(&mut r, (-1e9, -1e9), (-1e8, 1e9), 1.6, START);
        draw_segment(&mut r, (f64::NAN, 0.0), (1.0, 1.0), 1.6, START);
        assert!(!r.pixels.contains(&START));
        draw_ring(&mut r, (20.0, 20.0), (4.0, 6.0), START);
        assert_eq!(at(&r, 20, 20), BACKGROUND, "a ring is hollow");
        assert_eq!(at(&r, 25, 20), START);
        assert_eq!(at(&r, 20, 15), START);
        draw_square(&mut r, (20.0, 20.0), (1.0, 2.0), END);
        assert_eq!(at(&r, 21, 21), END);
        assert_eq!(at(&r, 20, 20), BACKGROUND);
        // Clipped at the edges.
        draw_ring(&mut r, (0.0, 0.0), (4.0, 6.0), END);
        assert_eq!(at(&r, 4, 0), END);
    }
}
