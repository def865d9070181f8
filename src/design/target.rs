//! "What rig covers this box?": the lowest mast height, the smallest winch
//! rating t_max or the largest payload such that a target box lies inside
//! the dynamic workspace (bits 1–6, the six axis cases at the configured
//! acceleration).
//!
//! The box is checked **sampled**: every node of a grid over the box at a
//! spacing of at most `spacing_m` (both ends of each axis included) must be
//! in the workspace by the f64 reference evaluator
//! ([`PoseEvaluator::mask`]). The box's surface nodes are tested first
//! (where it fails first), then its interior.
//!
//! Every value is searched on the lattice of multiples of the tolerance, so
//! the answer `v` is a lattice value at which the box is inside, and the
//! binding value `v ∓ tolerance` (one lattice step towards "cheaper") was
//! evaluated and is not.
//!
//! The searches, by what is known about feasibility along each parameter:
//! - **t_max: monotone.** More t_max never shrinks the workspace: the
//!   required force f = m·(Ẍ + g·e_z) − W_e does not depend on t_max, and the
//!   set of forces the cables can supply, {J t : t ∈ [t_min, t_max]⁴}, only
//!   grows with t_max (the box of tensions grows), so a load case feasible at
//!   t_max stays feasible above it. Bisection between a bracket: the
//!   configured t_max doubled until the box is inside (up to the range's top,
//!   by default the configuration's validity cap, 10⁷× the load's force
//!   scale) and t_min below.
//! - **mass: an interval, not monotone.** f is affine in m, so for each node
//!   and load case the masses that work are a line meeting a convex set: an
//!   interval; their intersection over the nodes and cases is an interval
//!   too. It need not reach down to 0: a lighter platform can fail where
//!   t_min's pretension is more than its weight can balance (0 is not in
//!   the zonotope there). So the largest payload is the top of that
//!   interval: from a feasible mass (the configured one, else the first
//!   found scanning down from the range's top) bisect upward.
//! - **mast height: not monotone.** Taller masts raise the top of the
//!   workspace but shrink its ground footprint, so the heights that work need
//!   not be one interval. Scan the range upward in steps and bisect the first
//!   transition, as `min-mast-height` does; a window of heights narrower
//!   than the step can be missed. Explicit-pulley rigs are scaled with
//!   their highest pulley at H ([`Scenario::with_mast_height`]).
//!
//! Every changed scenario is validated again as a whole: mast heights by
//! [`Scenario::with_mast_height`], t_max and mass on the effective
//! configuration ([`Scenario::config`], [`crate::config::Config::validate`]).

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::DVec3;
use rayon::prelude::*;
use serde::Serialize;

use crate::config::{MAX_TENSION_RATIO, Scenario};
use crate::error::{Error, Result};
use crate::inspect::inspect_pose;
use crate::load::LoadCase;
use crate::physics::PoseEvaluator;
use crate::sections::Workspace;

/// The most nodes a target box may be sampled at.
pub const MAX_BOX_NODES: usize = 20_000_000;

/// A rig parameter `design` varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parameter {
    /// `robot.mast_height`: the lowest H, m.
    MastHeight,
    /// `robot.tension_max`: the smallest t_max, N.
    TensionMax,
    /// `robot.mass`: the largest platform mass (payload), kg.
    Mass,
}

impl Parameter {
    pub const ALL: [Parameter; 3] = [Parameter::MastHeight, Parameter::TensionMax, Parameter::Mass];

    /// The configuration key.
    pub fn key(self) -> &'static str {
        match self {
            Parameter::MastHeight => "robot.mast_height",
            Parameter::TensionMax => "robot.tension_max",
            Parameter::Mass => "robot.mass",
        }
    }

    pub fn unit(self) -> &'static str {
        match self {
            Parameter::MastHeight => "m",
            Parameter::TensionMax => "N",
            Parameter::Mass => "kg",
        }
    }

    /// The default tolerance: 1 cm, 1 N, 0.1 kg.
    pub fn default_tolerance(self) -> f64 {
        match self {
            Parameter::MastHeight => 0.01,
            Parameter::TensionMax => 1.0,
            Parameter::Mass => 0.1,
        }
    }

    /// Whether the answer is the largest value (mass) rather than the smallest.
    pub fn largest(self) -> bool {
        self == Parameter::Mass
    }

    /// "lowest", "smallest" or "largest".
    pub fn superlative(self) -> &'static str {
        match self {
            Parameter::MastHeight => "lowest",
            Parameter::TensionMax => "smallest",
            Parameter::Mass => "largest",
        }
    }

    /// The parameter's value in a scenario.
    pub fn value_in(self, s: &Scenario) -> f64 {
        match self {
            Parameter::MastHeight => s.rig.mast_height(),
            // The rating, as configured (the working limit is it / safety factor).
            Parameter::TensionMax => s.robot.winch_rating,
            Parameter::Mass => s.robot.mass,
        }
    }

    /// The scenario with this parameter at `v`, validated again as a whole.
    pub fn scenario_at(self, base: &Scenario, v: f64) -> Result<Scenario> {
        let invalid = |message: String| Error::ConfigInvalid { origin: format!("{} = {v} {}", self.key(), self.unit()), message };
        match self {
            Parameter::MastHeight => base.with_mast_height(v),
            Parameter::TensionMax | Parameter::Mass => {
                let mut c = base.config();
                match self {
                    Parameter::TensionMax if base.robot.cable_limits.is_some() => {
                        return Err(invalid(
                            format!(
                                "--vary robot.tension_max searches one t_max for all cables, and this rig gives each cable its own ({}): give one robot.tension_max to search, or scale the per-cable values yourself",
                                base.robot.describe_tensions_with("t ∈")
                            ),
                        ));
                    }
                    Parameter::TensionMax => c.robot.tension_max = v.into(),
                    _ => c.robot.mass = v,
                }
                c.validate().map_err(|e| invalid(e.0))
            }
        }
    }
}

impl std::str::FromStr for Parameter {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Parameter::ALL.into_iter().find(|p| p.key() == s).ok_or_else(|| {
            format!("`{s}` cannot be varied: use one of {}", Parameter::ALL.map(|p| p.key()).join(", "))
        })
    }
}

/// An axis-aligned target box, m: `[lo, hi]` per axis (lo ≤ hi; lo = hi
/// is a flat box, e.g. a pitch at one working height).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TargetBox {
    pub x: [f64; 2],
    pub y: [f64; 2],
    pub z: [f64; 2],
}

impl std::str::FromStr for TargetBox {
    type Err = Error;
    /// `X0:X1,Y0:Y1,Z0:Z1`, m.
    fn from_str(s: &str) -> Result<Self> {
        let bad = |why: String| Error::Range(format!("--target `{s}`: {why} (expected X0:X1,Y0:Y1,Z0:Z1 in metres, e.g. -20:20,-15:15,0:5)"));
        let parts: Vec<&str> = s.split(',').collect();
        if parts.len() != 3 {
            return Err(bad(format!("{} comma-separated ranges, not 3", parts.len())));
        }
        let mut axes = [[0.0; 2]; 3];
        for (axis, (part, name)) in parts.iter().zip(["x", "y", "z"]).enumerate() {
            let (a, b) = part.split_once(':').ok_or_else(|| bad(format!("the {name} range `{part}` is not LO:HI")))?;
            let number = |t: &str| t.trim().parse::<f64>().ok().filter(|v| v.is_finite());
            let (Some(lo), Some(hi)) = (number(a), number(b)) else {
                return Err(bad(format!("the {name} range `{part}` is not two finite numbers")));
            };
            if lo > hi {
                return Err(bad(format!("the {name} range {lo}:{hi} is empty (LO > HI)")));
            }
            let limit = crate::config::MAX_COORDINATE_M;
            if lo.abs().max(hi.abs()) > limit {
                return Err(bad(format!("the {name} range reaches beyond {} m: cablespace resolves rigs up to 10 km", crate::config::num(limit))));
            }
            axes[axis] = [lo, hi];
        }
        Ok(TargetBox { x: axes[0], y: axes[1], z: axes[2] })
    }
}

impl TargetBox {
    /// "x -20:20, y -15:15, z 0:5 m".
    pub fn describe(&self) -> String {
        format!("x {}:{}, y {}:{}, z {}:{} m", self.x[0], self.x[1], self.y[0], self.y[1], self.z[0], self.z[1])
    }

    fn axes(&self) -> [[f64; 2]; 3] {
        [self.x, self.y, self.z]
    }
}

/// The box's nodes: per axis, `n` evenly spaced values from lo to hi (both
/// included) with the spacing at most the one asked for.
#[derive(Debug, Clone)]
pub struct BoxNodes {
    pub axes: [Vec<f64>; 3],
}

impl BoxNodes {
    pub fn new(target: &TargetBox, spacing: f64) -> Result<BoxNodes> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(Error::Range(format!("the sampling spacing {spacing} m must be a positive number of metres")));
        }
        let mut count = 1.0f64;
        let axes = target.axes().map(|[lo, hi]| {
            let intervals = ((hi - lo) / spacing - 1e-9).ceil().max(0.0);
            count *= intervals + 1.0;
            (intervals, lo, hi)
        });
        if count > MAX_BOX_NODES as f64 {
            return Err(Error::Range(format!(
                "the target box {} at {spacing} m spacing has {count:.3e} nodes, more than {MAX_BOX_NODES}: use a larger --spacing",
                target.describe()
            )));
        }
        Ok(BoxNodes {
            axes: axes.map(|(n, lo, hi)| {
                let n = n as usize;
                (0..=n).map(|i| if i == n { hi } else { lo + (hi - lo) * i as f64 / n.max(1) as f64 }).collect()
            }),
        })
    }

    pub fn len(&self) -> usize {
        self.axes.iter().map(Vec::len).product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn shape(&self) -> [usize; 3] {
        self.axes.each_ref().map(Vec::len)
    }

    /// Node `i` (x fastest).
    pub fn node(&self, i: usize) -> DVec3 {
        let [nx, ny, _] = self.shape();
        // + 0.0: no -0 in the outputs.
        DVec3::new(self.axes[0][i % nx], self.axes[1][(i / nx) % ny], self.axes[2][i / (nx * ny)]) + DVec3::ZERO
    }

    /// Whether node `i` is on the box's surface (an end of some axis).
    pub fn on_surface(&self, i: usize) -> bool {
        let [nx, ny, nz] = self.shape();
        let (a, b, c) = (i % nx, (i / nx) % ny, i / (nx * ny));
        a == 0 || a + 1 == nx || b == 0 || b + 1 == ny || c == 0 || c + 1 == nz
    }
}

/// The search `design` runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignSearch {
    pub target: TargetBox,
    pub parameter: Parameter,
    /// Node spacing of the sampled check, m.
    pub spacing_m: f64,
    /// The answer's resolution (m, N or kg); values are its multiples.
    pub tolerance: f64,
    /// Scan step of the mast-height and mass scans (a multiple of the
    /// tolerance after rounding); `None`: ten tolerances.
    pub step: Option<f64>,
    /// The values searched; `None`: the parameter's default range.
    pub range: Option<[f64; 2]>,
}

/// A node outside the workspace and what fails there.
#[derive(Debug, Clone, Serialize)]
pub struct Binding {
    /// The parameter value it was found at.
    pub value: f64,
    /// The worst node outside: the smallest capacity margin over the six
    /// axis cases among the nodes outside, m.
    pub node: [f64; 3],
    /// The load case whose margin is smallest there (`+x` … `-z`), or
    /// `degenerate`.
    pub load_case: &'static str,
    /// The limit that binds: "cable 2 at t_max by 3.10 N", several joined
    /// by "; ", or why the pose has no tensions.
    pub limit: String,
    /// That case's capacity margin at the node, N (negative: outside).
    pub margin_n: Option<f64>,
    /// How many sampled nodes are outside at this value.
    pub nodes_outside: usize,
}

/// The smallest capacity margin over the box at the answer.
#[derive(Debug, Clone, Serialize)]
pub struct Margin {
    pub margin_n: f64,
    pub node: [f64; 3],
    pub load_case: &'static str,
}

/// The answer of [`design`].
#[derive(Debug, Clone, Serialize)]
pub struct DesignAnswer {
    pub parameter: &'static str,
    pub unit: &'static str,
    /// The answer (a multiple of the tolerance); `None` when no value in
    /// the range covers the box.
    pub value: Option<f64>,
    pub tolerance: f64,
    /// "lowest", "smallest" or "largest".
    pub sought: &'static str,
    pub target: TargetBox,
    /// The sampled check: node spacing (at most the one asked for, per
    /// axis), nodes per axis and in all.
    pub spacing_m: f64,
    pub nodes_per_axis: [usize; 3],
    pub nodes: usize,
    pub workspace: &'static str,
    pub acceleration_m_s2: f64,
    /// The range searched, and the scan step where there was a scan.
    pub range: [f64; 2],
    pub step: Option<f64>,
    /// The parameter's value in the configuration.
    pub configured: f64,
    /// Whether the configured value itself covers the box, and where it
    /// fails when not (coverage need not be monotone: a mast height above
    /// the lowest one can fail again, so the value one builds is checked on
    /// its own).
    pub configured_covers: Option<bool>,
    pub configured_binding: Option<Binding>,
    /// Where the box leaves the workspace one tolerance step from the
    /// answer (or, with no answer, at the best value: the one with the
    /// fewest nodes outside); `None` when the answer is the range's end.
    pub binding: Option<Binding>,
    /// The smallest capacity margin over the box at the answer.
    pub margin: Option<Margin>,
    /// With no answer, why not in words.
    pub failure: Option<String>,
    /// Number of parameter values evaluated.
    pub evaluations: usize,
    /// For the payload: the lightest mass that covers the box (the bottom
    /// of the interval whose top is `value`).
    pub lowest_value: Option<f64>,
}

/// The box against one scenario.
struct Check<'a> {
    nodes: &'a BoxNodes,
}

impl Check<'_> {
    fn evaluator(s: &Scenario) -> PoseEvaluator {
        PoseEvaluator::new(&s.robot, &s.motion)
    }

    /// Whether every sampled node is in the dynamic workspace: surface
    /// nodes first, then the interior, stopping at the first node outside.
    fn inside(&self, e: &PoseEvaluator) -> bool {
        let n = self.nodes.len();
        let outside = |i: &usize| !Workspace::Dynamic.at(e, self.nodes.node(*i));
        let surface = (0..n).into_par_iter().filter(|i| self.nodes.on_surface(*i)).find_any(outside);
        surface.is_none() && (0..n).into_par_iter().filter(|i| !self.nodes.on_surface(*i)).find_any(outside).is_none()
    }

    /// Nodes outside, counted on the surface (and in the interior when the
    /// surface is all inside): how far a value is from covering the box.
    fn outside_count(&self, e: &PoseEvaluator) -> usize {
        let n = self.nodes.len();
        let count = |surface: bool| {
            (0..n)
                .into_par_iter()
                .filter(|i| self.nodes.on_surface(*i) == surface && !Workspace::Dynamic.at(e, self.nodes.node(*i)))
                .count()
        };
        match count(true) {
            0 => count(false),
            c => c,
        }
    }

    /// The smallest margin of the six axis cases at x, and its case.
    fn weakest(e: &PoseEvaluator, x: DVec3) -> (f64, usize) {
        let m = e.margins_at(x);
        (1..7).map(|c| (m[c], c)).fold((f64::INFINITY, 1), |a, b| if b.0 < a.0 { b } else { a })
    }

    /// The worst node outside and what binds there.
    fn binding(&self, s: &Scenario, value: f64) -> Result<Option<Binding>> {
        let e = Self::evaluator(s);
        let n = self.nodes.len();
        let (count, worst) = (0..n)
            .into_par_iter()
            .filter_map(|i| {
                let x = self.nodes.node(i);
                (!Workspace::Dynamic.at(&e, x)).then(|| (1usize, Some((Self::weakest(&e, x).0, i))))
            })
            .reduce(
                || (0, None),
                |a, b| {
                    let w = match (a.1, b.1) {
                        (Some(p), Some(q)) => Some(if q.0 < p.0 || (q.0 == p.0 && q.1 < p.1) { q } else { p }),
                        (p, q) => p.or(q),
                    };
                    (a.0 + b.0, w)
                },
            );
        let Some((_, i)) = worst else { return Ok(None) };
        let x = self.nodes.node(i);
        // With wind: the pose under the wind that binds its weakest case
        // (zero without wind), where the tensions miss their limits.
        let wind = e.binding_wind(x, Self::weakest(&e, x).1);
        let robot = if wind == DVec3::ZERO { s.robot.clone() } else { crate::geometry::Robot { external_force: s.robot.external_force - wind, ..s.robot.clone() } };
        let report = inspect_pose(&robot, &s.motion, x)?;
        let failing = report.cases.iter().filter(|c| c.case != LoadCase::Static.label() && !c.feasible);
        let case = failing.min_by(|a, b| a.margin_n.unwrap_or(f64::NEG_INFINITY).total_cmp(&b.margin_n.unwrap_or(f64::NEG_INFINITY)));
        let (load_case, limit, margin) = match case {
            Some(c) if report.degenerate.is_none() => {
                // Rigs of m ≠ 4 cables report no closest tensions: their
                // miss is the margin's.
                let outside = c.margin_n.filter(|m| *m < -1e-6 * s.robot.tension_max);
                let limit = if let Some(reason) = &c.reason {
                    // Heavy cables say why themselves.
                    reason.clone()
                } else if let Some(why) = &report.cable_limit {
                    why.clone()
                } else if let (true, Some(m)) = (c.limit_misses.is_empty(), outside) {
                    format!("the required force lies {:.2} N outside the forces the cables can supply", -m)
                } else if c.limit_misses.is_empty() {
                    "its tensions sit on a limit, within rounding".to_string()
                } else {
                    c.limit_misses.iter().map(|m| format!("cable {} at {} by {:.2} N", m.cable, m.limit, m.by_n)).collect::<Vec<_>>().join("; ")
                };
                (c.case, limit, c.margin_n)
            }
            _ => ("degenerate", report.degenerate.clone().unwrap_or_else(|| "no tensions hold the pose".into()), None),
        };
        Ok(Some(Binding { value, node: x.to_array(), load_case, limit, margin_n: margin, nodes_outside: count }))
    }

    /// The smallest margin over every node.
    ///
    /// With heavy cables each node's margin costs a branch and bound; cheap
    /// bounds first ([`PoseEvaluator::axis_margin_bounds_at`]) leave out
    /// every node whose lower bound (less the margin's tolerance) lies above
    /// the least upper bound: none of those can be the weakest.
    fn margin(&self, s: &Scenario) -> Margin {
        let e = Self::evaluator(s);
        let n = self.nodes.len();
        let candidates: Vec<usize> = match (0..n).into_par_iter().map(|i| e.axis_margin_bounds_at(self.nodes.node(i))).collect::<Option<Vec<_>>>() {
            None => (0..n).collect(),
            Some(bounds) => {
                let cut = bounds.iter().map(|b| b.1).fold(f64::INFINITY, f64::min);
                (0..n).filter(|&i| bounds[i].0 - bounds[i].2 <= cut).collect()
            }
        };
        let (m, c, i) = candidates
            .into_par_iter()
            .map(|i| {
                let (m, c) = Self::weakest(&e, self.nodes.node(i));
                (m, c, i)
            })
            .reduce(|| (f64::INFINITY, 1, usize::MAX), |a, b| if b.0 < a.0 || (b.0 == a.0 && b.2 < a.2) { b } else { a });
        Margin { margin_n: m, node: self.nodes.node(i.min(self.nodes.len() - 1)).to_array(), load_case: LoadCase::ALL[c].label() }
    }
}

/// One value the search has evaluated, reported as soon as it is decided
/// (the running account `design` prints).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignStep {
    /// The parameter's value, in its unit.
    pub value: f64,
    /// Whether the box is inside the dynamic workspace at it.
    pub inside: bool,
    /// Values evaluated so far, this one included.
    pub evaluation: usize,
    /// Seconds since the search began.
    pub seconds: f64,
}

/// The searched function: the box inside at the lattice value k·tolerance.
struct Lattice<'a> {
    base: &'a Scenario,
    parameter: Parameter,
    check: Check<'a>,
    tolerance: f64,
    decimals: usize,
    evaluations: AtomicUsize,
    on_step: &'a (dyn Fn(&DesignStep) + Sync),
    started: std::time::Instant,
}

impl Lattice<'_> {
    /// k·tolerance, rounded to the tolerance's decimals (4.37, not
    /// 4.370000000000001).
    fn value(&self, k: i64) -> f64 {
        let v = k as f64 * self.tolerance;
        if self.decimals <= 12 { format!("{v:.*}", self.decimals).parse().unwrap_or(v) } else { v }
    }

    fn scenario(&self, k: i64) -> Result<Scenario> {
        self.parameter.scenario_at(self.base, self.value(k))
    }

    fn inside(&self, k: i64) -> Result<bool> {
        let evaluation = self.evaluations.fetch_add(1, Ordering::Relaxed) + 1;
        let inside = self.check.inside(&Check::evaluator(&self.scenario(k)?));
        (self.on_step)(&DesignStep { value: self.value(k), inside, evaluation, seconds: self.started.elapsed().as_secs_f64() });
        Ok(inside)
    }

    /// Bisect between a lattice point that is inside and one that is not,
    /// until they are neighbours; returns (inside, outside).
    fn bisect(&self, mut good: i64, mut bad: i64) -> Result<(i64, i64)> {
        while (good - bad).abs() > 1 {
            let mid = bad + (good - bad) / 2;
            if self.inside(mid)? { good = mid } else { bad = mid }
        }
        Ok((good, bad))
    }
}

/// Decimals a tolerance is written with: 0.01 → 2, 1 → 0, 0.005 → 3.
fn decimals_of(v: f64) -> usize {
    let s = format!("{v}");
    if s.contains(['e', 'E']) { 13 } else { s.split_once('.').map_or(0, |(_, d)| d.len()) }
}

/// The pulleys' footprint: their convex hull in (x, y), counter-clockwise.
fn pulley_hull(s: &Scenario) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = s.robot.pulleys.iter().map(|b| [b.x, b.y]).collect();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut hull: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let points: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 { Box::new(p.iter()) } else { Box::new(p.iter().rev()) };
        for &q in points {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// Refuse a target no value of the parameter can bring into the workspace.
fn check_target(base: &Scenario, search: &DesignSearch, range: [f64; 2]) -> Result<()> {
    let t = &search.target;
    let hull = pulley_hull(base);
    let inside_hull = |x: f64, y: f64| {
        hull.len() >= 3
            && (0..hull.len()).all(|i| {
                let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
                (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]) > 0.0
            })
    };
    for (x, y) in [(t.x[0], t.y[0]), (t.x[1], t.y[0]), (t.x[1], t.y[1]), (t.x[0], t.y[1])] {
        if !inside_hull(x, y) {
            let corners: Vec<String> = hull.iter().map(|c| format!("({}, {})", c[0], c[1])).collect();
            return Err(Error::Range(format!(
                "the target box {} reaches outside the rig: its corner ({x}, {y}) is not strictly inside the masts' footprint {} in x, y, \
                 where no tensions hold the platform whatever {} is",
                t.describe(),
                corners.join(" – "),
                search.parameter.key()
            )));
        }
    }
    let top = match search.parameter {
        Parameter::MastHeight => range[1],
        _ => base.rig.mast_height(),
    };
    if t.z[1] >= top {
        let what = match search.parameter {
            Parameter::MastHeight => format!("the highest mast height searched ({top} m; --range sets it)"),
            _ => format!("the rig's highest pulley ({top} m)"),
        };
        return Err(Error::Range(format!(
            "the target box {} reaches z = {} m, at or above {what}: the platform hangs below the pulleys",
            t.describe(),
            t.z[1]
        )));
    }
    Ok(())
}

/// The parameter's default range.
fn default_range(base: &Scenario, parameter: Parameter, target: &TargetBox) -> Result<[f64; 2]> {
    let r = &base.robot;
    Ok(match parameter {
        // From the box's top to twice the rig's larger horizontal extent.
        Parameter::MastHeight => {
            let (lo, hi) = r.pulley_bounds();
            let span = (hi.x - lo.x).max(hi.y - lo.y);
            [target.z[1].max(0.0), (2.0 * span).max(2.0 * target.z[1])]
        }
        // Above t_min, up to the validity cap of the configuration.
        Parameter::TensionMax => [r.tension_min, MAX_TENSION_RATIO * r.force_scale(base.motion.acceleration)],
        // Up to the mass m vertical cables at t_max could lift at +z:
        // heavier is outside at every node.
        Parameter::Mass => {
            let lift = r.gravity + base.motion.acceleration;
            if lift <= 0.0 {
                return Err(Error::Range(
                    "robot.mass does not enter the loads with robot.gravity = 0 and motion.acceleration = 0: every payload gives the same workspace".into(),
                ));
            }
            [0.0, (r.cables() as f64 * r.tension_max + r.external_force.length()) / lift]
        }
    })
}

/// Where a search ended: the answer and its neighbour outside the box
/// (`None` at the range's end), or `None` where no value of the range
/// covers it.
type Found = Option<(i64, Option<i64>)>;

/// The three searches of [`design`], one per parameter's monotony, over
/// lattice indices k (value k·tolerance); `scanned` collects the values
/// checked before any bisection (the failure's "best" is taken among them).
impl Lattice<'_> {
    /// The lowest mast height: scan up from `k_first` in steps of `step_k`
    /// to the first value inside, then bisect back to the one before.
    fn lowest_inside(&self, k_first: i64, k_hi: i64, step_k: i64, scanned: &mut Vec<i64>) -> Result<Found> {
        let mut prev: Option<i64> = None;
        let mut hit = None;
        let mut k = k_first;
        loop {
            scanned.push(k);
            if self.inside(k)? {
                hit = Some(match prev {
                    None => (k, None),
                    Some(b) => {
                        let (good, bad) = self.bisect(k, b)?;
                        (good, Some(bad))
                    }
                });
                break;
            }
            if k == k_hi {
                break;
            }
            prev = Some(k);
            k = (k + step_k).min(k_hi);
        }
        Ok(hit)
    }

    /// The smallest t_max (covering is monotone in it): from `start` (the
    /// configured t_max, clamped to the range), doubled until the box is
    /// inside; below an inside value, the range's first valid value, unless
    /// that is inside too.
    fn least_inside_from(&self, start: i64, k_first: i64, k_hi: i64, scanned: &mut Vec<i64>) -> Result<Found> {
        let mut k = start;
        let mut bad = None;
        let good = loop {
            scanned.push(k);
            if self.inside(k)? {
                break Some(k);
            }
            bad = Some(k);
            if k == k_hi {
                break None;
            }
            k = k.saturating_mul(2).min(k_hi);
        };
        Ok(match (good, bad) {
            (None, _) => None,
            (Some(g), Some(b)) => Some(self.bisect(g, b).map(|(g, b)| (g, Some(b)))?),
            (Some(g), None) if g == k_first => Some((g, None)),
            (Some(g), None) => {
                scanned.push(k_first);
                if self.inside(k_first)? { Some((k_first, None)) } else { Some(self.bisect(g, k_first).map(|(g, b)| (g, Some(b)))?) }
            }
        })
    }

    /// The largest payload: a feasible mass (the configured one `k_conf`,
    /// else scanning down from the range's top), then bisect up to the top
    /// of the interval of masses that cover the box.
    fn largest_inside(&self, k_conf: i64, k_first: i64, k_hi: i64, step_k: i64, scanned: &mut Vec<i64>) -> Result<Found> {
        let mut anchor = None;
        let conf_checked = (k_first..=k_hi).contains(&k_conf);
        if conf_checked {
            scanned.push(k_conf);
            if self.inside(k_conf)? {
                anchor = Some((k_conf, None));
            }
        }
        if anchor.is_none() {
            let mut prev = None;
            let mut k = k_hi;
            loop {
                if !(conf_checked && k == k_conf) {
                    scanned.push(k);
                    if self.inside(k)? {
                        anchor = Some((k, prev));
                        break;
                    }
                }
                if k == k_first {
                    break;
                }
                prev = Some(k);
                k = (k - step_k).max(k_first);
            }
        }
        Ok(match anchor {
            None => None,
            Some((a, above)) => {
                let above = match above {
                    Some(b) => Some(b),
                    None if a < k_hi => {
                        scanned.push(k_hi);
                        if self.inside(k_hi)? { None } else { Some(k_hi) }
                    }
                    None => None,
                };
                match above {
                    Some(b) => {
                        let (good, bad) = self.bisect(a, b)?;
                        Some((good, Some(bad)))
                    }
                    None => Some((k_hi, None)),
                }
            }
        })
    }
}

/// The lowest mast height, smallest t_max or largest payload whose dynamic
/// workspace holds every sampled node of the target box (module docs).
pub fn design(base: &Scenario, search: &DesignSearch, on_step: &(dyn Fn(&DesignStep) + Sync)) -> Result<DesignAnswer> {
    let p = search.parameter;
    let tol = search.tolerance;
    if !(tol.is_finite() && tol > 0.0) {
        return Err(Error::Range(format!("the tolerance {tol} {} must be positive", p.unit())));
    }
    let range = match search.range {
        Some(r) => r,
        None => default_range(base, p, &search.target)?,
    };
    if !(range[0].is_finite() && range[1].is_finite() && range[0] <= range[1]) {
        return Err(Error::Range(format!("the range {}:{} {} of {} is empty or not finite", range[0], range[1], p.unit(), p.key())));
    }
    if range[0] < 0.0 {
        return Err(Error::Range(format!("the range {}:{} {} of {} must not be negative", range[0], range[1], p.unit(), p.key())));
    }
    let nodes = BoxNodes::new(&search.target, search.spacing_m)?;
    check_target(base, search, range)?;
    if range[1] / tol > 1e15 {
        return Err(Error::Range(format!("the tolerance {tol} {} is too fine for the range up to {} {}: at most 10¹⁵ steps", p.unit(), range[1], p.unit())));
    }
    let step = search.step.unwrap_or(10.0 * tol);
    if !(step.is_finite() && step >= tol) {
        return Err(Error::Range(format!("the scan step {step} {} must be at least the tolerance {tol}", p.unit())));
    }
    let step_k = ((step / tol).round() as i64).max(1);
    let (k_lo, k_hi) = ((range[0] / tol - 1e-9).ceil() as i64, (range[1] / tol + 1e-9).floor() as i64);
    if k_hi < k_lo {
        return Err(Error::Range(format!("the range {}:{} {} holds no multiple of the tolerance {tol}", range[0], range[1], p.unit())));
    }
    if p != Parameter::TensionMax && (k_hi - k_lo) / step_k > 1_000_000 {
        return Err(Error::Range(format!("the range {}:{} in steps of {step} {} has more than a million values; use a larger --step", range[0], range[1], p.unit())));
    }
    let f = Lattice {
        base,
        parameter: p,
        check: Check { nodes: &nodes },
        tolerance: tol,
        decimals: decimals_of(tol),
        evaluations: AtomicUsize::new(0),
        on_step,
        started: std::time::Instant::now(),
    };
    // A value is valid where the configuration accepts it (t_max above
    // t_min, a positive mass or height).
    let valid = |k: i64| -> bool {
        let v = f.value(k);
        match p {
            Parameter::TensionMax => v > base.robot.tension_min * base.robot.safety_factor,
            _ => v > 0.0,
        }
    };
    let k_first = (k_lo..=k_hi).find(|k| valid(*k)).ok_or_else(|| Error::Range(format!("the range {}:{} {} holds no valid {}", range[0], range[1], p.unit(), p.key())))?;
    // (answer, the neighbour outside or None at the range's end), or Err(best) with no answer.
    let configured = p.value_in(base);
    let k_conf = (configured / tol).round() as i64;
    let mut scanned: Vec<i64> = Vec::new();
    let found: Found = match p {
        Parameter::MastHeight => f.lowest_inside(k_first, k_hi, step_k, &mut scanned)?,
        Parameter::TensionMax => f.least_inside_from(k_conf.clamp(k_first, k_hi), k_first, k_hi, &mut scanned)?,
        Parameter::Mass => f.largest_inside(k_conf, k_first, k_hi, step_k, &mut scanned)?,
    };
    // A default range as the lattice values it spans.
    let shown = if search.range.is_some() { range } else { [f.value(k_lo), f.value(k_hi)] };
    let mut answer = DesignAnswer {
        parameter: p.key(),
        unit: p.unit(),
        value: None,
        tolerance: tol,
        sought: p.superlative(),
        target: search.target,
        spacing_m: nodes
            .axes
            .iter()
            .map(|a| if a.len() > 1 { a[1] - a[0] } else { 0.0 })
            .fold(0.0, f64::max),
        nodes_per_axis: nodes.shape(),
        nodes: nodes.len(),
        workspace: "dynamic (the six axis cases ±x, ±y, ±z at the configured acceleration)",
        acceleration_m_s2: base.motion.acceleration,
        range: shown,
        step: matches!(p, Parameter::MastHeight | Parameter::Mass).then(|| f.value(step_k)),
        configured,
        configured_covers: None,
        configured_binding: None,
        binding: None,
        margin: None,
        failure: None,
        evaluations: 0,
        lowest_value: None,
    };
    match found {
        Some((good, bad)) => {
            let at = f.scenario(good)?;
            answer.value = Some(f.value(good));
            answer.margin = Some(f.check.margin(&at));
            if let Some(b) = bad {
                answer.binding = f.check.binding(&f.scenario(b)?, f.value(b))?;
            }
            if p == Parameter::Mass {
                // The masses that cover the box are an interval (one per
                // node, intersected): its bottom by bisection down to the
                // range's first valid mass — the least ballast that works.
                let low = if f.inside(k_first)? { k_first } else { f.bisect(good, k_first)?.0 };
                answer.lowest_value = Some(f.value(low));
            }
        }
        None => {
            // The best value: t_max at the top (monotone); else the scanned
            // value with the fewest nodes outside.
            let best = match p {
                Parameter::TensionMax => k_hi,
                _ => {
                    let mut best = (usize::MAX, k_hi);
                    for &k in &scanned {
                        let c = f.check.outside_count(&Check::evaluator(&f.scenario(k)?));
                        if c < best.0 {
                            best = (c, k);
                        }
                    }
                    best.1
                }
            };
            let binding = f.check.binding(&f.scenario(best)?, f.value(best))?;
            let at = match &binding {
                Some(b) => format!(
                    ": at the best, {} = {} {} ({} of {} nodes outside), the worst node is ({}, {}, {}), where {} fails: {}",
                    p.key(),
                    b.value,
                    p.unit(),
                    b.nodes_outside,
                    nodes.len(),
                    b.node[0],
                    b.node[1],
                    b.node[2],
                    b.load_case,
                    b.limit
                ),
                None => String::new(),
            };
            answer.failure = Some(format!(
                "no {} in {}:{} {} puts the target box {} inside the dynamic workspace at a = {} m/s²{at}",
                p.key(),
                shown[0],
                shown[1],
                p.unit(),
                search.target.describe(),
                base.motion.acceleration
            ));
            answer.binding = binding;
        }
    }
    // The configured value on its own (when the configuration accepts it).
    if let Ok(at) = p.scenario_at(base, configured) {
        let e = Check::evaluator(&at);
        let covers = f.check.inside(&e);
        answer.configured_covers = Some(covers);
        if !covers {
            answer.configured_binding = f.check.binding(&at, configured)?;
        }
    }
    answer.evaluations = f.evaluations.load(Ordering::Relaxed);
    Ok(answer)
}
