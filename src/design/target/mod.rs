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

mod check;
mod nodes;
mod parameter;
mod search;

use check::Check;
use search::{Found, Lattice, decimals_of};
pub use nodes::{BoxNodes, TargetBox};
pub use parameter::Parameter;

/// The most nodes a target box may be sampled at.
pub const MAX_BOX_NODES: usize = 20_000_000;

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
    /// What the margin measures: the capacity margin (the distance of the
    /// required force to the boundary of the available forces) for
    /// straight cables; for heavy cables the vertical-force margin
    /// (docs/model.md, "Sagging cables").
    pub kind: &'static str,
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
        // From slack cables up to the working t_max.
        Parameter::TensionMin => [0.0, r.tension_max],
        // Up to the acceleration at which all the cables at t_max could not
        // push the platform along any axis (m·a ≤ m·t_max + |F|), at most the
        // configuration's cap.
        Parameter::Acceleration => {
            let cap = crate::config::validate::ACCELERATION_M_S2.1;
            [0.0, ((r.cables() as f64 * r.tension_max + r.external_force.length()) / r.mass).min(cap)]
        }
    })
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
    // The least working t_max over the cables: a t_min must stay below it.
    let least_t_max = base.robot.cable_max().iter().copied().fold(f64::INFINITY, f64::min);
    let valid = |k: i64| -> bool {
        let v = f.value(k);
        match p {
            Parameter::TensionMax => v > base.robot.tension_min * base.robot.safety_factor,
            // Below the working t_max; 0 (no pretension) and a = 0 (the
            // static case alone) are values too.
            Parameter::TensionMin => v >= 0.0 && v < least_t_max,
            Parameter::Acceleration => (0.0..=crate::config::validate::ACCELERATION_M_S2.1).contains(&v),
            _ => v > 0.0,
        }
    };
    let why_valid = match p {
        Parameter::TensionMin => format!(" (t_min must be below the working t_max, {least_t_max} N)"),
        Parameter::TensionMax => format!(" (the working t_max must be above t_min, {} N)", base.robot.tension_min),
        Parameter::Acceleration => " (from 0 to 1000 m/s²)".to_string(),
        _ => String::new(),
    };
    let k_first = (k_lo..=k_hi).find(|k| valid(*k)).ok_or_else(|| Error::Range(format!("the range {}:{} {} holds no valid {}{why_valid}", range[0], range[1], p.unit(), p.key())))?;
    // The range's last valid value (t_min below t_max): the values are
    // valid in one run from k_first.
    let clipped = !valid(k_hi);
    let k_hi = if valid(k_hi) {
        k_hi
    } else {
        let (mut good, mut bad) = (k_first, k_hi);
        while bad - good > 1 {
            let mid = good + (bad - good) / 2;
            if valid(mid) { good = mid } else { bad = mid }
        }
        good
    };
    // (answer, the neighbour outside or None at the range's end), or Err(best) with no answer.
    let configured = p.value_in(base);
    let k_conf = (configured / tol).round() as i64;
    let mut scanned: Vec<i64> = Vec::new();
    let mut mass_scan = false;
    let found: Found = match p {
        Parameter::MastHeight => f.lowest_inside(k_first, k_hi, step_k, &mut scanned)?,
        Parameter::TensionMax => f.least_inside_from(k_conf.clamp(k_first, k_hi), k_first, k_hi, &mut scanned)?,
        // Covering values from the range's first up to the answer: a raised
        // t_min shrinks every cable's tensions; a larger acceleration moves
        // each case's force along a line out of a convex force set.
        // With heavy cables the force set is not convex, so the covering
        // accelerations need not be one run from 0; but every a holds the
        // static case, which does not depend on it: the box fails at every
        // a where it fails at rest, and the same bisections give the top of
        // a covering run (the note says so).
        Parameter::TensionMin | Parameter::Acceleration => f.largest_monotone(k_conf, k_first, k_hi, &mut scanned)?,
        // Not so for the mass: from the configured value up, or scanned
        // down from the range's top.
        Parameter::Mass => f.largest_inside(k_conf, k_first, k_hi, step_k, &mut scanned, &mut mass_scan)?,
    };
    // Mast heights are scanned; a largest value only when the configured
    // one does not cover the box; t_max never.
    let scanned_in_steps = match p {
        Parameter::MastHeight => true,
        Parameter::TensionMax => false,
        Parameter::TensionMin | Parameter::Acceleration => false,
        Parameter::Mass => mass_scan,
    };
    // A default range as the lattice values it spans.
    // (A given range, its top cut to its last valid value.)
    let shown = match search.range {
        Some(r) if clipped => [r[0], f.value(k_hi)],
        Some(r) => r,
        None => [f.value(k_lo), f.value(k_hi)],
    };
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
        workspace: if p == Parameter::Acceleration {
            "dynamic (the six axis cases ±x, ±y, ±z at the acceleration searched)"
        } else {
            "dynamic (the six axis cases ±x, ±y, ±z at the configured acceleration)"
        },
        acceleration_m_s2: base.motion.acceleration,
        range: shown,
        step: scanned_in_steps.then(|| f.value(step_k)),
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
            // The best value: t_max at the top, t_min (and a monotone
            // acceleration) at the bottom; else the scanned value with the
            // fewest nodes outside.
            let best = match p {
                Parameter::TensionMax => k_hi,
                Parameter::TensionMin | Parameter::Acceleration => k_first,
                _ => {
                    // Each value counted only while it can still beat the
                    // best so far (the same first best as counting in full).
                    let mut best = (usize::MAX, k_hi);
                    for &k in &scanned {
                        if let Some(c) = f.check.outside_count_below(&Check::evaluator(&f.scenario(k)?), best.0)
                            && c < best.0
                        {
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
            let loads = if p == Parameter::Acceleration { String::new() } else { format!(" at a = {} m/s²", base.motion.acceleration) };
            // At a = 0 every case is the static one.
            let at = if p == Parameter::Acceleration && best == k_first && f.value(k_first) == 0.0 {
                match &binding {
                    Some(b) => format!(
                        ": not even at rest: at a = 0 ({} of {} nodes outside) the worst node is ({}, {}, {}), where the static case fails: {}; every acceleration holds the static case too, so none covers the box",
                        b.nodes_outside, nodes.len(), b.node[0], b.node[1], b.node[2], b.limit
                    ),
                    None => at,
                }
            } else {
                at
            };
            answer.failure = Some(format!(
                "no {} in {}:{} {} puts the target box {} inside the dynamic workspace{loads}{at}",
                p.key(),
                shown[0],
                shown[1],
                p.unit(),
                search.target.describe()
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
