//! Transversals of the top surface (paper Figs. 3c, 4, 5): along the median
//! plane (y through the rig's centre) and the diagonal plane, the top of the
//! dynamic workspace and, at each point of it, the cable lengths and
//! minimum 2-norm tensions of the load case that caps it.

use glam::DVec3;
use serde::Serialize;

use super::Workspace;
use super::top_surface::column_top;
use crate::config::Scenario;
use crate::load::LoadCase;
use crate::physics::{self, PoseEvaluator};

/// Which vertical plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Line {
    /// y = centre of the rig, x across it.
    Median,
    /// From the (−x, −y) corner of the pulley box to the (+x, +y) one.
    Diagonal,
}

impl Line {
    pub const BOTH: [Line; 2] = [Line::Median, Line::Diagonal];

    pub fn label(self) -> &'static str {
        match self {
            Line::Median => "median",
            Line::Diagonal => "diagonal",
        }
    }
}

/// One point of a transversal on the top surface.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfilePoint {
    /// Distance along the line from its start, m.
    pub s_m: f64,
    pub x_m: f64,
    pub y_m: f64,
    /// Top of the dynamic workspace (bisection), m.
    pub top_m: f64,
    /// Cable lengths at the top point, m.
    pub lengths_m: Vec<f64>,
    /// The inertial case with the smallest capacity margin there: the one
    /// that caps the top surface.
    pub binding_case: &'static str,
    /// Its minimum 2-norm tensions, N.
    pub tensions_n: Vec<f64>,
    /// 0-based index of the shortest cable and of the most loaded one (the
    /// first of equals: on the median, cables come in symmetric pairs).
    pub shortest_cable: usize,
    pub most_loaded_cable: usize,
    /// Whether the most loaded cable is among the shortest (equal lengths
    /// within 1e-9 m count as one).
    pub most_loaded_is_shortest: bool,
}

/// What the transversal says about the paper's explanation of the top
/// surface: "the shortest cable carries the largest tension and reaches
/// t_max first".
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Finding {
    /// Points on the top surface.
    pub points: usize,
    /// Points where the most loaded cable is at t_max (within 0.1 %).
    pub at_t_max: usize,
    /// Of those, points where that cable is the shortest.
    pub shortest_at_t_max: usize,
    /// Points where the most loaded cable is the shortest, at any tension.
    pub shortest_most_loaded: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Transversal {
    pub line: Line,
    /// The rig's cable count (the CSV's columns).
    #[serde(skip)]
    pub cables: usize,
    pub points: Vec<ProfilePoint>,
    pub finding: Finding,
    pub tension_max_n: f64,
}

/// The transversal along `line`, sampled every grid spacing.
pub fn compute(scenario: &Scenario, line: Line) -> Transversal {
    let grid = scenario.grid;
    let eval = PoseEvaluator::new(&scenario.robot, &scenario.motion);
    let (lo, hi) = (grid.origin, grid.node(grid.nx - 1, grid.ny - 1, 0));
    let mid_y = (lo.y + hi.y) / 2.0;
    let (start, end) = match line {
        Line::Median => (DVec3::new(lo.x, mid_y, 0.0), DVec3::new(hi.x, mid_y, 0.0)),
        Line::Diagonal => (DVec3::new(lo.x, lo.y, 0.0), DVec3::new(hi.x, hi.y, 0.0)),
    };
    let length = start.distance(end);
    let samples = (length / grid.spacing).round().max(1.0) as usize + 1;
    let t_max = scenario.robot.tension_max;
    // Each cable against its own limit (all t_max with one range).
    let cable_max = scenario.robot.cable_max();
    let points: Vec<ProfilePoint> = (0..samples)
        .filter_map(|n| {
            let p = start.lerp(end, n as f64 / (samples - 1) as f64);
            let top = column_top(&eval, Workspace::Dynamic, &grid, p.x, p.y)?;
            let x = DVec3::new(p.x, p.y, top.refined_m);
            profile_point(scenario, &eval, x, start.distance(p))
        })
        .collect();
    let at_t_max: Vec<&ProfilePoint> =
        points.iter().filter(|p| p.tensions_n.iter().zip(&cable_max).any(|(t, max)| *t >= max * (1.0 - 1e-3))).collect();
    let finding = Finding {
        points: points.len(),
        at_t_max: at_t_max.len(),
        shortest_at_t_max: at_t_max.iter().filter(|p| p.most_loaded_is_shortest).count(),
        shortest_most_loaded: points.iter().filter(|p| p.most_loaded_is_shortest).count(),
    };
    Transversal { line, cables: scenario.robot.cables(), points, finding, tension_max_n: t_max }
}

fn profile_point(s: &Scenario, eval: &PoseEvaluator, x: DVec3, s_m: f64) -> Option<ProfilePoint> {
    if let Some(sag) = eval.sag() {
        // Heavy cables: the case of smallest margin (static included, which
        // the six no longer imply), its distribution's pulley-end tensions
        // and the cables' lengths along their catenaries.
        let pose = sag.pose(x);
        let cases = LoadCase::ALL.map(|c| (c, pose.margin(sag.forces[c as usize])));
        let (binding, _) = cases.into_iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
        let states = sag.distribution(&pose, x, binding as usize)?;
        return Some(point(s_m, x, states.map(|c| c.length).to_vec(), binding, states.map(|c| c.tension_pulley).to_vec()));
    }
    let margins = eval.margins_at(x);
    let binding = LoadCase::DYNAMIC.into_iter().min_by(|a, b| margins[*a as usize].total_cmp(&margins[*b as usize]))?;
    // With wind: the tensions under the wind that binds (the required force
    // grows by it, i.e. the external force loses it).
    let wind = eval.binding_wind(x, binding as usize);
    if let Some(many) = eval.many() {
        let lengths: Vec<f64> = s.robot.pulleys.iter().map(|b| b.distance(x)).collect();
        let pose = many.facets(x)?;
        let force = many.forces[binding as usize] + wind;
        let (t_min, t_max) = (s.robot.cable_min(), s.robot.cable_max());
        let tensions = crate::physics::many_cables::min_norm_tensions(&pose.u, &t_min, &t_max, force)?;
        return Some(point(s_m, x, lengths, binding, tensions));
    }
    let robot = if wind == DVec3::ZERO { s.robot.clone() } else { crate::geometry::Robot { external_force: s.robot.external_force - wind, ..s.robot.clone() } };
    let sol = physics::solve(&robot, x, binding.acceleration(s.motion.acceleration)).ok()?;
    let tensions = sol.min_norm_tensions()?;
    Some(point(s_m, x, sol.structure.lengths.to_vec(), binding, tensions.to_vec()))
}

fn point(s_m: f64, x: DVec3, lengths: Vec<f64>, binding: LoadCase, tensions: Vec<f64>) -> ProfilePoint {
    let argmin = |v: &[f64]| (0..v.len()).min_by(|a, b| v[*a].total_cmp(&v[*b])).unwrap_or(0);
    // First of the largest (max_by would take the last of equals).
    let argmax = |v: &[f64]| (0..v.len()).rev().max_by(|a, b| v[*a].total_cmp(&v[*b])).unwrap_or(0);
    let (shortest, most_loaded) = (argmin(&lengths), argmax(&tensions));
    let most_loaded_is_shortest = lengths[most_loaded] <= lengths[shortest] + 1e-9;
    ProfilePoint {
        s_m,
        x_m: x.x,
        y_m: x.y,
        top_m: x.z,
        lengths_m: lengths,
        binding_case: binding.label(),
        tensions_n: tensions,
        shortest_cable: shortest,
        most_loaded_cable: most_loaded,
        most_loaded_is_shortest,
    }
}

impl Transversal {
    pub fn to_csv(&self) -> String {
        let m = self.cables;
        let columns = |f: &dyn Fn(usize) -> String| (1..=m).map(f).collect::<Vec<_>>().join(",");
        let mut out = format!("s_m,x_m,y_m,top_m,{},binding_case,{},shortest_cable,most_loaded_cable\n", columns(&|i| format!("L{i}_m")), columns(&|i| format!("t{i}_n")));
        for p in &self.points {
            let l: Vec<String> = p.lengths_m.iter().map(|v| format!("{v:.4}")).collect();
            let t: Vec<String> = p.tensions_n.iter().map(|v| format!("{v:.3}")).collect();
            out.push_str(&format!(
                "{:.4},{:.4},{:.4},{:.6},{},{},{},{},{}\n",
                p.s_m,
                p.x_m,
                p.y_m,
                p.top_m,
                l.join(","),
                p.binding_case,
                t.join(","),
                p.shortest_cable + 1,
                p.most_loaded_cable + 1
            ));
        }
        out
    }
}
