//! Coverage at working heights: the horizontal section of the workspace at
//! a height z (the ground footprint is z = 0), measured as a rig engineer
//! asks it: how much area, how far in x and in y, which axis-aligned
//! rectangle (the pitch one can cover) fits inside, and how much of the
//! site's pitch it covers.
//!
//! The section is a 2-D grid at height z over the pulley box
//! ([`Scenario::with_plane_grid`]), evaluated like any volume; a node is a
//! cell of s × s centred on it (area = nodes × s², extents and rectangles
//! to the cells' edges, so each edge is known to ±s/2). The chords through
//! the rig's centre are bisected to 1 µm on the f64 model.

use glam::DVec3;
use serde::Serialize;

use super::{Ray, Workspace};
use crate::config::Scenario;
use crate::error::{Error, Result};
use crate::geometry::Grid;
use crate::physics::PoseEvaluator;
use crate::site::Rect;

/// The most working heights one coverage run takes.
pub const MAX_HEIGHTS: usize = 256;

/// One workspace's section at one height.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlaneCoverage {
    /// Nodes of the section in the workspace.
    pub nodes: u64,
    /// nodes × s², m².
    pub area_m2: f64,
    /// The cells' extent along x and along y, m; `None` when empty.
    pub x_extent_m: Option<[f64; 2]>,
    pub y_extent_m: Option<[f64; 2]>,
    /// The chords through the point below the centre of the pulleys along x
    /// and along y (bisection
    /// at both ends), m; `None` when the centre is outside.
    pub chord_x_m: Option<f64>,
    pub chord_y_m: Option<f64>,
    /// The largest axis-aligned rectangle of cells all in the workspace
    /// (largest area; the first found of equals); `None` when empty.
    pub largest_rectangle: Option<Rect>,
    /// The pitch's nodes (those on or inside its outline) in the workspace,
    /// % of them; `None` without a pitch or when no node falls on it.
    pub pitch_covered_percent: Option<f64>,
    /// The pitch's area outside the workspace, m²: the share of its nodes
    /// outside × its area.
    pub pitch_uncovered_m2: Option<f64>,
}

/// The section at one height, both workspaces.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CoverageRow {
    pub z_m: f64,
    pub spacing_m: f64,
    pub dynamic: PlaneCoverage,
    #[serde(rename = "static")]
    pub static_: PlaneCoverage,
}

/// The default working heights: the ground, a third and two thirds of the
/// mast height (the highest pulley), to the decimetre.
pub fn default_heights(s: &Scenario) -> Vec<f64> {
    let h = s.rig.mast_height();
    vec![0.0, (h / 3.0 * 10.0).round() / 10.0, (h * 2.0 / 3.0 * 10.0).round() / 10.0]
}

/// The working heights of a run: `asked`, else the site's, else
/// [`default_heights`]; refused when more than [`MAX_HEIGHTS`], not finite or
/// below the ground.
pub fn heights_for(s: &Scenario, asked: Option<&[f64]>) -> Result<Vec<f64>> {
    heights_from(s, asked, "--working-heights (--heights for coverage)")
}

/// [`heights_for`] with the name of the setting that asked for them
/// (`study.working_heights`), for the messages.
pub fn heights_from(s: &Scenario, asked: Option<&[f64]>, asked_by: &str) -> Result<Vec<f64>> {
    // Which setting the heights came from, for the messages.
    let (heights, from) = match (asked, &s.site.working_heights) {
        (Some(h), _) => (h.to_vec(), asked_by),
        (None, Some(h)) => (h.clone(), "site.working_heights"),
        (None, None) => (default_heights(s), "the default working heights"),
    };
    if heights.is_empty() || heights.len() > MAX_HEIGHTS {
        return Err(Error::Range(format!("{from}: {} working heights: give 1 to {MAX_HEIGHTS}", heights.len())));
    }
    if let Some(z) = heights.iter().find(|z| !z.is_finite()) {
        return Err(Error::Range(format!("{from}: working height {z} is not a finite number of metres")));
    }
    // The ground is z = 0: a section below it would report coverage where
    // the platform cannot be.
    if let Some(z) = heights.iter().find(|z| **z < 0.0) {
        return Err(Error::Range(format!("{from}: working height {z} m is below the ground (z = 0); working heights are heights above it")));
    }
    if let Some(z) = heights.iter().find(|z| z.abs() > crate::config::MAX_COORDINATE_M) {
        return Err(Error::Range(format!("{from}: working height {} m is beyond 10 km", crate::config::num(*z))));
    }
    // The same section twice is a slip (one row would repeat another).
    for (i, z) in heights.iter().enumerate() {
        if heights[..i].contains(z) {
            return Err(Error::Range(format!("{from}: working height {z} m is listed twice; list each height once")));
        }
    }
    Ok(heights)
}

/// The horizontal-section scenario of `base` at height `z`: a grid over the
/// pulley box, widened to the site's pitch and stands when they reach
/// beyond it (no pose outside the pulleys' hull is in the workspace, but
/// the plan view shows the whole site).
pub fn plane_scenario(base: &Scenario, z: f64, spacing: f64) -> Result<Scenario> {
    let plane = base.with_plane_grid(z, spacing)?;
    let (mut lo, mut hi) = base.robot.pulley_bounds();
    let site_points = base.site.pitch.iter().flat_map(|p| p.corners()).chain(base.site.stands.iter().flatten().copied());
    let mut wider = false;
    for p in site_points {
        wider |= p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y;
        (lo.x, lo.y, hi.x, hi.y) = (lo.x.min(p.x), lo.y.min(p.y), hi.x.max(p.x), hi.y.max(p.y));
    }
    if !wider {
        return Ok(plane);
    }
    let mut spec = plane.grid_spec.clone();
    (spec.x, spec.y) = (Some([lo.x, hi.x]), Some([lo.y, hi.y]));
    let mut config = plane.config();
    config.grid = spec;
    config.validate().map_err(|m| Error::ConfigInvalid { origin: format!("horizontal section at z = {z} m over the site"), message: m.0 })
}

/// The section of `base` at height `z`, refused (with the numbers) when it
/// does not fit the memory budget: its bitmask, then per node its flag in
/// [`measure`] and its value in the figure's field (an f32).
pub fn checked_plane(base: &Scenario, z: f64, spacing: f64, flag: &str) -> Result<Scenario> {
    let plane = plane_scenario(base, z, spacing)?;
    let nodes = plane.grid.len();
    let per_node = crate::backend::EvalOptions::default().bytes_per_node(&plane) + 1 + 4;
    let (g, what) = (&plane.grid, format!("the coverage section at z = {} m", crate::config::num(z)));
    let fix = format!("its grid of {} × {} nodes at {} m spacing is set by {flag}: give a coarser one", g.nx, g.ny, crate::config::num(spacing));
    crate::volume::check_memory_for(nodes, (nodes as u64).saturating_mul(per_node), &what, &fix)?;
    Ok(plane)
}

/// Below the centre of the pulleys, at height `z`.
fn rig_centre(s: &Scenario, z: f64) -> DVec3 {
    let (lo, hi) = s.robot.pulley_bounds();
    DVec3::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0, z)
}

/// Evaluate the section of `base` at height `z` on `engine` and measure it;
/// also returns the plane's scenario and bitmask.
pub fn section(base: &Scenario, z: f64, spacing: f64, engine: &crate::backend::Engine) -> Result<(CoverageRow, Scenario, Vec<u8>)> {
    let plane = plane_scenario(base, z, spacing)?;
    let ev = engine.evaluate(&plane, crate::backend::EvalOptions::default(), &crate::progress::Silent)?;
    let masks = ev.volume.data;
    let row = CoverageRow { z_m: z, spacing_m: spacing, dynamic: measure(&plane, &masks, Workspace::Dynamic), static_: measure(&plane, &masks, Workspace::Static) };
    Ok((row, plane, masks))
}

/// The measures of `ws` on a plane's bitmask.
pub fn measure(plane: &Scenario, masks: &[u8], ws: Workspace) -> PlaneCoverage {
    let g = plane.grid;
    let inside: Vec<bool> = (0..g.nx * g.ny).map(|n| ws.contains(masks[n])).collect();
    let s = g.spacing;
    let nodes = inside.iter().filter(|&&b| b).count() as u64;
    let (mut lo, mut hi) = ((usize::MAX, usize::MAX), (0usize, 0usize));
    for j in 0..g.ny {
        for i in 0..g.nx {
            if inside[j * g.nx + i] {
                lo = (lo.0.min(i), lo.1.min(j));
                hi = (hi.0.max(i), hi.1.max(j));
            }
        }
    }
    let edges = |i0: usize, j0: usize, i1: usize, j1: usize| {
        let (a, b) = (g.node(i0, j0, 0), g.node(i1, j1, 0));
        Rect { x_m: [a.x - s / 2.0, b.x + s / 2.0], y_m: [a.y - s / 2.0, b.y + s / 2.0] }
    };
    let bbox = (nodes > 0).then(|| edges(lo.0, lo.1, hi.0, hi.1));
    let eval = PoseEvaluator::new(&plane.robot, &plane.motion);
    let (pitch_covered_percent, pitch_uncovered_m2) = match plane.site.pitch {
        Some(pitch) => {
            let (mut on, mut covered) = (0u64, 0u64);
            for j in 0..g.ny {
                for i in 0..g.nx {
                    let p = g.node(i, j, 0);
                    if pitch.contains(p.x, p.y) {
                        on += 1;
                        covered += inside[j * g.nx + i] as u64;
                    }
                }
            }
            // The share of the pitch's nodes, applied to the pitch's own
            // area (its nodes, edges included, cover a little more).
            if on == 0 { (None, None) } else { (Some(100.0 * covered as f64 / on as f64), Some((on - covered) as f64 / on as f64 * pitch.area())) }
        }
        None => (None, None),
    };
    PlaneCoverage {
        nodes,
        area_m2: nodes as f64 * s * s,
        x_extent_m: bbox.map(|b| b.x_m),
        y_extent_m: bbox.map(|b| b.y_m),
        chord_x_m: chord(&eval, ws, &g, DVec3::X, rig_centre(plane, g.origin.z)),
        chord_y_m: chord(&eval, ws, &g, DVec3::Y, rig_centre(plane, g.origin.z)),
        largest_rectangle: largest_rectangle(&inside, g.nx, g.ny).map(|(i0, j0, i1, j1)| edges(i0, j0, i1, j1)),
        pitch_covered_percent,
        pitch_uncovered_m2,
    }
}

/// The chord of a plane's section along `axis` (x or y) through `centre`:
/// walk outward in quarter-spacing steps to the first point outside, then
/// bisect back to the boundary ([`Ray::exit`]), both ways, up to the grid's
/// edges.
pub fn chord(eval: &PoseEvaluator, ws: Workspace, g: &Grid, axis: DVec3, centre: DVec3) -> Option<f64> {
    let (lo, hi) = (g.origin, g.node(g.nx - 1, g.ny - 1, 0));
    let inside = |p: DVec3| ws.at(eval, p);
    let step = g.spacing / 4.0;
    // The line parameterised by the coordinate along `axis` itself, from
    // the centre to the grid's edge on either side.
    let (c, l, h) = (centre.dot(axis), lo.dot(axis), hi.dot(axis));
    let outward = |sign: f64, limit: f64| {
        let line = Ray { origin: centre - axis * c, dir: axis * sign };
        line.exit(inside, sign * c, limit, step)
    };
    Some(outward(1.0, h - c)? + outward(-1.0, c - l)?)
}

/// The largest-area axis-aligned rectangle of `true` cells in an `nx × ny`
/// row-major grid (row j = 0 first), as inclusive cell indices (i0, j0, i1,
/// j1): for each row, the column heights of consecutive `true` cells ending
/// there, and the largest rectangle under that histogram with a stack of
/// increasing heights (O(nx·ny)). Ties keep the first found.
pub fn largest_rectangle(cells: &[bool], nx: usize, ny: usize) -> Option<(usize, usize, usize, usize)> {
    let mut heights = vec![0usize; nx];
    let mut best: Option<(usize, (usize, usize, usize, usize))> = None;
    let mut stack: Vec<usize> = Vec::with_capacity(nx + 1);
    for j in 0..ny {
        for i in 0..nx {
            heights[i] = if cells[j * nx + i] { heights[i] + 1 } else { 0 };
        }
        stack.clear();
        for i in 0..=nx {
            let h = if i < nx { heights[i] } else { 0 };
            while let Some(&top) = stack.last() {
                if heights[top] < h {
                    break;
                }
                stack.pop();
                let height = heights[top];
                // The bar at `top` extends left to just after the bar now on
                // the stack top and right to just before i.
                let left = stack.last().map_or(0, |&k| k + 1);
                let area = height * (i - left);
                if height > 0 && best.is_none_or(|(a, _)| area > a) {
                    best = Some((area, (left, j + 1 - height, i - 1, j)));
                }
            }
            stack.push(i);
        }
    }
    best.map(|(_, r)| r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Every rectangle, its cells counted with a 2-D prefix sum: the
    /// largest area of one that is all `true`.
    fn brute_force_area(cells: &[bool], nx: usize, ny: usize) -> usize {
        let mut sum = vec![0usize; (nx + 1) * (ny + 1)];
        for j in 0..ny {
            for i in 0..nx {
                sum[(j + 1) * (nx + 1) + i + 1] = cells[j * nx + i] as usize + sum[j * (nx + 1) + i + 1] + sum[(j + 1) * (nx + 1) + i] - sum[j * (nx + 1) + i];
            }
        }
        let mut best = 0;
        for j0 in 0..ny {
            for j1 in j0..ny {
                for i0 in 0..nx {
                    for i1 in i0..nx {
                        let area = (i1 - i0 + 1) * (j1 - j0 + 1);
                        let filled = sum[(j1 + 1) * (nx + 1) + i1 + 1] + sum[j0 * (nx + 1) + i0] - sum[j0 * (nx + 1) + i1 + 1] - sum[(j1 + 1) * (nx + 1) + i0];
                        if filled == area {
                            best = best.max(area);
                        }
                    }
                }
            }
        }
        best
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        /// The histogram-stack rectangle is all `true` and as large as the
        /// largest one an exhaustive search finds.
        #[test]
        fn the_largest_rectangle_is_the_exhaustive_search_s(nx in 1usize..9, ny in 1usize..9, density in 0.3f64..1.0, seed in any::<u64>()) {
            let mut state = seed | 1;
            let cells: Vec<bool> = (0..nx * ny).map(|_| {
                state ^= state << 13; state ^= state >> 7; state ^= state << 17;
                (state % 1000) as f64 / 1000.0 < density
            }).collect();
            let expected = brute_force_area(&cells, nx, ny);
            match largest_rectangle(&cells, nx, ny) {
                None => prop_assert_eq!(expected, 0),
                Some((i0, j0, i1, j1)) => {
                    prop_assert!(i0 <= i1 && j0 <= j1 && i1 < nx && j1 < ny);
                    for j in j0..=j1 { for i in i0..=i1 { prop_assert!(cells[j * nx + i], "cell ({i}, {j}) of the rectangle is outside"); } }
                    prop_assert_eq!((i1 - i0 + 1) * (j1 - j0 + 1), expected);
                }
            }
        }
    }

    #[test]
    fn a_full_grid_is_its_own_largest_rectangle() {
        assert_eq!(largest_rectangle(&[true; 12], 4, 3), Some((0, 0, 3, 2)));
        assert_eq!(largest_rectangle(&[false; 12], 4, 3), None);
    }
}
