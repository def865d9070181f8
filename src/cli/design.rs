//! `cablespace min-mast-height`: the lowest mast height whose dynamic
//! ground footprint reaches a required side.

use std::fmt::Write as _;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;

use super::common::{usage, ScenarioArgs, emit};
use cablespace::design::{MastSearch, min_mast_height};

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
