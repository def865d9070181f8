//! `cablespace check-path`: every sample of a camera move against the cable
//! limits.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::common::{ScenarioArgs, finish};
use anyhow::Result;
use cablespace::config::{Override, Scenario};
use cablespace::output::OutputDir;
use cablespace::report::PathPlan;
use cablespace::trajectory::{self, Trajectory};

#[derive(Debug, Args)]
pub struct CheckPathArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// The move: CSV with a header and columns t,x,y,z (s, m), optionally ax,ay,az (m/s²; else finite differences).
    #[arg(value_name = "PATH.csv")]
    pub path: PathBuf,
    /// Output directory for path_check.csv, path_check.json, path_check.png and path_plan.png (created if missing).
    #[arg(long, short, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

/// Exit status 0 when every sample is feasible, 1 when some is not (the
/// outputs are written either way), 2 for bad input.
pub fn check_path(args: &CheckPathArgs, quiet: bool) -> Result<ExitCode> {
    let (rig, robot, motion) = args.scenario.load_rig()?;
    let move_ = Trajectory::read_csv(&args.path)?;
    if !move_.ignored_columns.is_empty() && !quiet {
        super::common::note(format!(
            "warning: {}: column(s) {} not read (check-path reads t, x, y, z and ax, ay, az)",
            args.path.display(),
            move_.ignored_columns.iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(", ")
        ))?;
    }
    let out = OutputDir::prepare(&args.out)?;
    out.remove_stale_temporaries();
    let report = trajectory::check_in_wind(&robot, motion.wind, &move_);
    let plan_base = plan_scenario(&args.scenario);
    // The venue's name, when the configuration names one, before the rig.
    let venue = plan_base.as_ref().ok().and_then(|s| s.site.name.as_ref()).map_or(String::new(), |n| format!("{n}: "));
    let mut wind = motion.wind.map_or(String::new(), |w| format!(", wind {} m/s (F_w = {:.1} N)", w.speed_m_s, w.force_n));
    if robot.model().is_heavy() {
        wind = format!(", {}{wind}", robot.cable.describe());
    }
    let result = (|| -> Result<String> {
        out.write("path_check.csv", report.to_csv().as_bytes())?;
        let subtitle = format!(
            "{venue}{}, m = {} kg, {}{wind}, g = {} m/s²; {} samples, accelerations {}",
            rig.short_description(),
            robot.mass,
            robot.describe_tensions(),
            robot.gravity,
            report.samples,
            report.accelerations
        );
        cablespace::report::write_path_figure(&report, &subtitle, &out)?;
        let plan = match &plan_base {
            Ok(base) => {
                let subtitle = format!("{venue}{}, m = {} kg, {}{wind}, g = {} m/s²; {} samples", rig.short_description(), robot.mass, robot.describe_tensions(), robot.gravity, report.samples);
                Ok(cablespace::report::write_path_plan(base, &report, &subtitle, &out)?)
            }
            Err(why) => Err(why.as_str()),
        };
        // The winches' duty: reel speeds, power, the rating the move needs.
        let duty = cablespace::duty::duty(&robot, &move_, &report);
        out.write("path_winch.csv", duty.to_csv().as_bytes())?;
        out.write_json("path_winch.json", &duty)?;
        out.write("path_check.json", (serde_json::to_string_pretty(&report)? + "\n").as_bytes())?;
        Ok(summary(&report, &duty, &args.path, &out, plan))
    })();
    let feasible = report.first_infeasible.is_none();
    finish(out, result, "path_check.json", quiet)?;
    Ok(if feasible { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

/// The scenario whose rig, robot and motion the plan view's section is
/// taken of (its grid gives only the spacing). The move is checked with the
/// rig and robot alone, so a grid the configuration cannot resolve (too many
/// nodes, pulleys below the default grid) must not stop the check: then the
/// section is taken at the default spacing, or, failing that, skipped (the
/// reason is printed).
fn plan_scenario(args: &ScenarioArgs) -> std::result::Result<Scenario, String> {
    let first = match args.load() {
        Ok(s) => return Ok(s),
        Err(e) => format!("{e:#}"),
    };
    for extra in [&["grid.z=[0, 0]"][..], &["grid.z=[0, 0]", "grid.spacing=0.1"]] {
        let mut retry = args.clone();
        retry.set.extend(extra.iter().filter_map(|o| o.parse::<Override>().ok()));
        if let Ok(s) = retry.load() {
            return Ok(s);
        }
    }
    Err(first)
}

/// The winches' peaks over the move, one line each, and the rating needed.
fn duty_text(d: &cablespace::duty::WinchDuty) -> String {
    let mut t = format!("winches along the move (platform speed up to {:.2} m/s; velocities by first differences of the positions):\n", d.max_speed_m_s);
    for w in &d.winches {
        let watts = |p: Option<f64>| p.map_or_else(|| "-".to_string(), |p| format!("{p:.0} W"));
        let _ = writeln!(
            t,
            "  cable {}: reel-in up to {:.2} m/s, pay-out up to {:.2} m/s; tension up to {}; power up to {} (braking up to {})",
            w.cable,
            w.max_reel_in_m_s,
            w.max_pay_out_m_s,
            w.max_tension_n.map_or_else(|| "-".to_string(), |v| format!("{v:.1} N")),
            watts(w.max_power_w),
            watts(w.max_braking_w)
        );
    }
    if let Some(r) = d.rating_needed_n {
        let sf = if d.safety_factor == 1.0 { String::new() } else { format!(" (the largest tension × safety factor {})", d.safety_factor) };
        let _ = writeln!(t, "  winch rating the move needs: {r:.1} N{sf}, over its feasible samples");
    }
    t
}

fn summary(r: &trajectory::PathReport, duty: &cablespace::duty::WinchDuty, path: &std::path::Path, out: &OutputDir, plan: std::result::Result<PathPlan, &str>) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "path {}: {} samples, accelerations {}, |Ẍ| up to {:.3} m/s²", path.display(), r.samples, r.accelerations, r.max_acceleration_m_s2);
    if let (Some(gain), Some(dt)) = (r.noise_m_s2_per_mm, r.min_step_s) {
        let _ = writeln!(
            t,
            "note: second differences turn 1 mm of position noise into up to {gain:.3} m/s² at the shortest step ({} s); give ax,ay,az when the planner has them",
            (dt * 1e9).round() / 1e9
        );
    }
    if let Some(w) = r.wind_n {
        let _ = writeln!(
            t,
            "wind: {w:.1} N from any horizontal direction; a sample holds when it holds the wind from every direction, and its tensions are each cable's largest over {} directions",
            cablespace::wind::WINCH_WIND_DIRECTIONS
        );
    }
    if r.below_ground_samples > 0 {
        let _ = writeln!(t, "note: {} samples are below the ground (z < 0)", r.below_ground_samples);
    }
    match r.first_infeasible {
        Some(i) => {
            let c = &r.checks[i];
            let _ = writeln!(
                t,
                "INFEASIBLE from sample {i} (t = {} s) at ({:.3}, {:.3}, {:.3}) m, Ẍ = ({:.3}, {:.3}, {:.3}) m/s²: {}",
                c.t_s,
                c.position_m[0],
                c.position_m[1],
                c.position_m[2],
                c.acceleration_m_s2[0],
                c.acceleration_m_s2[1],
                c.acceleration_m_s2[2],
                c.reason.as_deref().unwrap_or("infeasible")
            );
            let windows: Vec<String> = r
                .infeasible_windows
                .iter()
                .map(|w| format!("samples {}–{} (t = {}–{} s)", w.first, w.last, w.from_s, w.to_s))
                .collect();
            let _ = writeln!(t, "infeasible in {} window{}: {}", windows.len(), if windows.len() == 1 { "" } else { "s" }, windows.join(", "));
            let _ = writeln!(t, "{} of {} samples feasible", r.feasible_samples, r.samples);
        }
        None => {
            let _ = writeln!(t, "feasible at every sample");
        }
    }
    if let (Some(m), Some(i)) = (r.min_margin_n, r.min_margin_index) {
        let _ = writeln!(t, "smallest margin {m:.2} N at sample {i} (t = {} s)", r.checks[i].t_s);
    }
    if let (Some(v), Some(c), Some(i)) = (r.max_tension_n, r.max_tension_cable, r.max_tension_index) {
        let [lo, hi] = r.cable_limits_n.as_ref().map_or([r.tension_min_n, r.tension_max_n], |l| l[c - 1]);
        let whose = if r.cable_limits_n.is_some() { format!("cable {c}'s limits") } else { "limits".into() };
        let _ = writeln!(t, "largest tension {v:.1} N (cable {c}) at sample {i} (t = {} s); {whose} [{lo}, {hi}] N", r.checks[i].t_s);
    }
    t.push_str(&duty_text(duty));
    match plan {
        Ok(plan) => {
            let _ = writeln!(t, "plan view: {}", plan.describe());
            let _ = writeln!(t, "wrote path_check.csv, path_check.json, path_check.png, path_plan.png, path_winch.csv, path_winch.json to {}", out.path().display());
        }
        Err(why) => {
            let _ = writeln!(t, "note: no plan view (path_plan.png): {why}");
            let _ = writeln!(t, "wrote path_check.csv, path_check.json, path_check.png, path_winch.csv, path_winch.json to {}", out.path().display());
        }
    }
    t
}
