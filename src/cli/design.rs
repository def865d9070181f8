//! `cablespace min-mast-height`: the lowest mast height whose dynamic
//! ground footprint reaches a required side; `cablespace design`: the
//! lowest mast height, smallest t_max or largest payload whose dynamic
//! workspace holds a target box.

use std::fmt::Write as _;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;

use super::common::{emit, note, usage, ScenarioArgs};
use cablespace::design::{DesignAnswer, DesignSearch, DesignStep, MastSearch, Parameter, TargetBox, design, min_mast_height};

#[derive(Debug, Args)]
pub struct MinMastHeightArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Required side of the dynamic ground footprint (z = 0) along the median, m.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub footprint_side: f64,
    /// Acceleration of the six axis cases, m/s² (default: the config's motion.acceleration).
    #[arg(long, value_name = "M/S²", allow_hyphen_values = true)]
    pub acceleration: Option<f64>,
    /// Mast heights to scan, m: LOWEST:HIGHEST.
    #[arg(long, value_name = "LO:HI", default_value = "0.5:40")]
    pub heights: String,
    /// Scan step, m (bisection then refines every crossing; a window narrower than the step away from the widest side can be missed).
    #[arg(long, value_name = "M", default_value_t = 0.01, allow_hyphen_values = true)]
    pub step: f64,
    /// Tolerance of the answer, m.
    #[arg(long, value_name = "M", default_value_t = 0.001, allow_hyphen_values = true)]
    pub tolerance: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Exit status 0 with an answer, 1 when no scanned height reaches the side.
pub fn min_mast_height_cmd(args: &MinMastHeightArgs) -> Result<ExitCode> {
    let mut scenario = args.scenario.load()?;
    if let Some(a) = args.acceleration {
        scenario = scenario.with_acceleration(a)?;
    }
    let (lo, hi) = args
        .heights
        .split_once(':')
        .and_then(|(a, b)| Some((a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?)))
        .ok_or_else(|| usage(format!("--heights `{}` is not LOWEST:HIGHEST in metres, e.g. 0.5:40", args.heights)))?;
    let limit = cablespace::config::MAX_COORDINATE_M;
    if !(lo > 0.0 && hi <= limit && lo <= hi) {
        return Err(usage(format!("--heights `{}`: give mast heights 0 < LOWEST ≤ HIGHEST ≤ {} m", args.heights, cablespace::config::num(limit))));
    }
    if !(args.footprint_side.is_finite() && args.footprint_side > 0.0 && args.footprint_side <= 2.0 * limit) {
        return Err(usage(format!(
            "--footprint-side {} must be a positive side of at most {} m",
            cablespace::config::num(args.footprint_side),
            cablespace::config::num(2.0 * limit)
        )));
    }
    let search = MastSearch { footprint_side_m: args.footprint_side, lowest_m: lo, highest_m: hi, step_m: args.step, tolerance_m: args.tolerance, spacing_m: 0.1 };
    let answer = min_mast_height(&scenario, &search)?;
    let found = answer.mast_height_m.is_some();
    if args.json {
        emit(&(serde_json::to_string_pretty(&answer)? + "\n"))?;
    } else {
        let mut t = String::new();
        let o = |v: Option<f64>| v.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into());
        let (target, a) = (answer.footprint_side_m, answer.acceleration_m_s2);
        match answer.mast_height_m {
            Some(h) => {
                let below = match answer.side_below_answer_m {
                    Some(b) => format!("; {b:.3} m just below"),
                    None if h <= lo => " (already at the lowest height scanned)".to_string(),
                    None => String::new(),
                };
                let _ = writeln!(
                    t,
                    "lowest mast height for a {target} m dynamic ground footprint side at a = {a} m/s²: H = {h:.3} m (side {} m{below})",
                    o(answer.side_at_answer_m)
                );
                let ranges: Vec<String> = answer.ranges_m.iter().map(|r| format!("{:.3} to {:.3} m", r[0], r[1])).collect();
                let _ = writeln!(t, "mast heights whose side is at least {target} m: {}", ranges.join(", "));
            }
            None => match answer.widest_side_m {
                Some(w) => {
                    let _ = writeln!(
                        t,
                        "no mast height in [{lo}, {hi}] m gives a {target} m dynamic ground footprint side at a = {a} m/s²: the widest is {w:.3} m at H = {} m",
                        o(answer.widest_at_m)
                    );
                }
                None => {
                    let _ = writeln!(t, "no mast height in [{lo}, {hi}] m has the rig's centre in its dynamic ground footprint at a = {a} m/s²");
                }
            },
        }
        if let (Some(w), Some(h)) = (answer.widest_side_m, answer.widest_at_m)
            && answer.mast_height_m.is_some() {
                let _ = writeln!(t, "widest side {w:.3} m at H = {h:.3} m");
            }
        if let (Some(h), Some(v)) = (answer.configured_height_m, answer.side_at_configured_height_m) {
            let _ = writeln!(t, "at the configured H = {h} m the side is {v:.3} m");
        }
        let _ = writeln!(
            t,
            "({} heights evaluated: scan in {} m steps, bisection to {} m; side = chord of the footprint along the median, bisection to 1 µm)",
            answer.evaluations, answer.step_m, answer.tolerance_m
        );
        emit(&t)?;
    }
    Ok(if found { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

/// What rig covers a box: the lowest mast height, smallest t_max or largest payload with the box in the dynamic workspace (sampled).
#[derive(Debug, Args)]
pub struct DesignArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// The box to cover, m: X0:X1,Y0:Y1,Z0:Z1 (e.g. -20:20,-15:15,0:5; LO = HI is a flat box).
    #[arg(long, value_name = "X0:X1,Y0:Y1,Z0:Z1", allow_hyphen_values = true)]
    pub target: String,
    /// The parameter to vary: the lowest robot.mast_height, the smallest robot.tension_max, or the largest robot.mass,
    /// robot.tension_min (the cables' least tension) or motion.acceleration.
    #[arg(long, value_name = "KEY", value_parser = clap::builder::PossibleValuesParser::new(Parameter::ALL.map(|p| p.key())))]
    pub vary: String,
    /// The values searched, LO:HI (default: mast height from the box's top to twice the rig's width; t_max above t_min up to the
    /// configuration's cap, 10⁷× the load's force scale; mass up to what the rig's cables, all vertical at t_max, lift; t_min
    /// from 0 to t_max; acceleration from 0 to what all the cables at t_max could give the platform, at most 1000 m/s²).
    #[arg(long, value_name = "LO:HI", allow_hyphen_values = true)]
    pub range: Option<String>,
    /// Node spacing of the sampled check, m: every node of the box at this spacing (or just below, both ends included) must be inside.
    #[arg(long, value_name = "M", default_value_t = 0.5, allow_hyphen_values = true)]
    pub spacing: f64,
    /// Resolution of the answer (default: 0.01 m, 1 N, 0.1 kg, 0.01 m/s²); the answer is a multiple of it and one step
    /// cheaper fails.
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub tolerance: Option<f64>,
    /// Scan step of the mast-height scan, and of the mass scan where the configured mass does not cover the box (default: ten
    /// tolerances; a window narrower than the step can be missed). t_max, t_min and the acceleration are bisected, not scanned.
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub step: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Exit status 0 with an answer, 1 when no value in the range covers the box.
pub fn design_cmd(args: &DesignArgs, quiet: bool) -> Result<ExitCode> {
    let scenario = args.scenario.load()?;
    let parameter: Parameter = args.vary.parse().map_err(usage)?;
    let target: TargetBox = args.target.parse()?;
    let range = match &args.range {
        None => None,
        Some(r) => Some(
            r.split_once(':')
                .and_then(|(a, b)| Some([a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?]))
                .ok_or_else(|| usage(format!("--range `{r}` is not LO:HI in {}, e.g. 3:40", parameter.unit())))?,
        ),
    };
    let search = DesignSearch {
        target,
        parameter,
        spacing_m: args.spacing,
        tolerance: args.tolerance.unwrap_or(parameter.default_tolerance()),
        step: args.step,
        range,
    };
    // Each value on standard error as it is decided: a search over a large
    // box takes a while, and the values show it closing in.
    let failed_note = std::sync::Mutex::new(None);
    let on_step = |step: &DesignStep| {
        if quiet {
            return;
        }
        let verdict = if step.inside { "covers the box" } else { "does not cover it" };
        let line = format!("  {} = {} {}: {verdict} ({} evaluated, {:.1} s)", parameter.key(), cablespace::config::num(step.value), parameter.unit(), step.evaluation, step.seconds);
        if let (Err(e), Ok(mut first)) = (note(line), failed_note.lock()) {
            first.get_or_insert(e);
        }
    };
    let answer = design(&scenario, &search, &on_step)?;
    if let Some(e) = failed_note.into_inner().ok().flatten() {
        return Err(e);
    }
    // What the answer holds besides the box: the loads and, for explicit
    // pulleys scaled to a mast height, the pulleys it means.
    let loads = DesignLoads::of(&scenario, &answer, parameter)?;
    if args.json {
        let mut j = serde_json::to_value(&answer)?;
        j["loads"] = serde_json::to_value(&loads)?;
        emit(&(serde_json::to_string_pretty(&j)? + "\n"))?;
    } else {
        emit(&(loads.text() + &design_text(&answer)))?;
    }
    Ok(if answer.value.is_some() { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

/// The loads and rig behind a design answer, said with it.
#[derive(Debug, serde::Serialize)]
struct DesignLoads {
    /// The robot in words (mass, limits, safety factor).
    robot: String,
    /// The wind force, N, when one blows.
    wind_n: Option<f64>,
    wind: Option<String>,
    safety_factor: f64,
    /// With explicit pulleys and a mast-height answer: the pulleys at it
    /// (every mast scaled so that the highest stands at the answer), m.
    pulleys_at_answer_m: Option<Vec<[f64; 3]>>,
    /// A t_max answer is the winches' rating (the cables are held to it /
    /// safety factor); a mass answer is the top of an interval.
    note: Option<String>,
}

impl DesignLoads {
    fn of(s: &cablespace::config::Scenario, a: &DesignAnswer, p: Parameter) -> Result<Self> {
        let pulleys_at_answer_m = match (&s.rig, p, a.value) {
            (cablespace::config::Rig::Pulleys(_), Parameter::MastHeight, Some(v)) => Some(p.scenario_at(s, v)?.robot.pulleys.iter().map(|b| b.to_array()).collect()),
            _ => None,
        };
        let note = match p {
            Parameter::TensionMax if s.robot.safety_factor != 1.0 => Some(format!(
                "the answer is the winches' rating: the cables are held to it / safety factor {}",
                s.robot.safety_factor
            )),
            // The interval rests on a convex force set, which heavy cables do
            // not have (docs/capability.md).
            Parameter::Mass if s.robot.model().is_heavy() => Some(match a.lowest_value {
                Some(low) => format!(
                    "the masses found to cover the box run from {low} kg to the answer; with heavy cables the set of forces is not convex, so masses outside that range may cover it too"
                ),
                None => "with heavy cables the set of forces is not convex, so the masses that cover the box need not be one interval: this is the top of the one searched".to_string(),
            }),
            Parameter::Acceleration if s.robot.model().is_heavy() => Some(
                "with heavy cables the set of forces is not convex, so the accelerations that cover the box need not run from 0 up to the answer: this is the top of the run searched".to_string(),
            ),
            Parameter::Mass => Some(match a.lowest_value {
                Some(low) => format!(
                    "the masses that cover the box form an interval: from {low} kg (lighter, near the edges the far cables go slack) to the answer"
                ),
                None => "the masses that cover the box form an interval; this is its top".to_string(),
            }),
            _ => None,
        };
        Ok(DesignLoads {
            robot: super::format::describe_rig(&s.rig, &s.robot),
            wind_n: s.motion.wind.map(|w| w.force_n),
            wind: s.motion.wind.map(|w| w.describe()),
            safety_factor: s.robot.safety_factor,
            pulleys_at_answer_m,
            note,
        })
    }

    fn text(&self) -> String {
        let mut t = format!("robot: {}", self.robot);
        if let Some(w) = &self.wind {
            let _ = write!(t, "; {w}");
        }
        t.push('\n');
        if let Some(p) = &self.pulleys_at_answer_m {
            let list: Vec<String> = p.iter().map(|b| format!("({}, {}, {})", b[0], b[1], (b[2] * 1e4).round() / 1e4)).collect();
            let _ = writeln!(t, "note: the masts are scaled together, the highest to the answer: pulleys {}", list.join(" "));
        }
        if let Some(n) = &self.note {
            let _ = writeln!(t, "note: {n}");
        }
        t
    }
}

fn design_text(a: &DesignAnswer) -> String {
    let mut t = String::new();
    let u = a.unit;
    let node = |n: [f64; 3]| format!("({:.2}, {:.2}, {:.2})", n[0], n[1], n[2]);
    let [nx, ny, nz] = a.nodes_per_axis;
    // The acceleration is said unless it is what is searched.
    let loads = if a.parameter == Parameter::Acceleration.key() { String::new() } else { format!(" at a = {} m/s²", a.acceleration_m_s2) };
    let _ = writeln!(
        t,
        "{} {} covering the box {} in the dynamic workspace{loads} (a sampled check: {nx} × {ny} × {nz} = {} nodes at {:.3} m spacing, ends included)",
        a.sought, a.parameter, a.target.describe(), a.nodes, a.spacing_m
    );
    match a.value {
        Some(v) => {
            let _ = writeln!(t, "{} = {v} {u} (tolerance {} {u}; configured: {} {u})", a.parameter, a.tolerance, a.configured);
            match &a.binding {
                Some(b) => {
                    let _ = writeln!(
                        t,
                        "binding at {} {u}: {} of {} nodes outside; the worst is {}, load case {}: {}{}",
                        b.value,
                        b.nodes_outside,
                        a.nodes,
                        node(b.node),
                        b.load_case,
                        b.limit,
                        b.margin_n.map(|m| format!(" (margin {m:.2} N)")).unwrap_or_default()
                    );
                }
                None => {
                    let end = if a.sought == "largest" { "top" } else { "bottom" };
                    let _ = writeln!(t, "binding: none in the range: its {end}, {v} {u}, already covers the box (--range widens it)");
                }
            }
            if let Some(m) = &a.margin {
                let _ = writeln!(t, "smallest {} at {v} {u}: {:.2} N at {}, load case {}", m.kind, m.margin_n, node(m.node), m.load_case);
            }
        }
        None => {
            let _ = writeln!(t, "{}", a.failure.as_deref().unwrap_or("no value in the range covers the box"));
        }
    }
    match (a.configured_covers, &a.configured_binding) {
        (Some(true), _) => {
            let _ = writeln!(t, "the configured {} = {} {u} covers the box", a.parameter, a.configured);
        }
        (Some(false), Some(b)) => {
            let _ = writeln!(
                t,
                "the configured {} = {} {u} does NOT cover the box: {} of {} nodes outside, the worst {}, load case {}: {}",
                a.parameter,
                a.configured,
                b.nodes_outside,
                a.nodes,
                node(b.node),
                b.load_case,
                b.limit
            );
        }
        (Some(false), None) => {
            let _ = writeln!(t, "the configured {} = {} {u} does NOT cover the box", a.parameter, a.configured);
        }
        (None, _) => {}
    }
    // A bisection ran where the answer has a neighbour outside.
    let bisected = if a.value.is_some() && a.binding.is_some() { format!(", then bisection to {} {u}", a.tolerance) } else { String::new() };
    let how = match a.step {
        Some(s) => format!("scan in {s} {u} steps over {}:{} {u}{bisected}", a.range[0], a.range[1]),
        None => format!("bracket in {}:{} {u}{bisected}", a.range[0], a.range[1]),
    };
    let _ = writeln!(t, "({} value{} evaluated: {how})", a.evaluations, if a.evaluations == 1 { "" } else { "s" });
    t
}
