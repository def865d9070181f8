//! `cablespace tensions`: the pose report of one pose, printed.

use std::fmt::Write as _;

use anyhow::Result;
use clap::Args;
use glam::DVec3;

use cablespace::geometry::Robot;

use super::common::{ScenarioArgs, emit, parse_point};
use super::format::describe_robot;

#[derive(Debug, Args)]
pub struct TensionsArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Platform position x,y,z in metres, e.g. --at 0,0,5
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true)]
    pub at: DVec3,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &TensionsArgs) -> Result<()> {
    // A single pose needs no grid: validate only the rig and the motion.
    let (rig, robot, motion) = args.scenario.load_rig()?;
    super::common::refuse_wind(&motion, "tensions", "its tensions, λ intervals and margins")?;
    let x = args.at;
    let report = cablespace::inspect::inspect_pose(&robot, &motion, x)?;
    let lengths = report.cable_lengths_m.clone();
    if args.json {
        return emit(&(serde_json::to_string_pretty(&report)? + "\n"));
    }
    let mut t = String::new();
    writeln!(t, "robot: {}", describe_robot(&rig, &robot, &motion))?;
    let n = cablespace::config::num;
    writeln!(t, "pose X = ({}, {}, {}) m", n(x.x), n(x.y), n(x.z))?;
    if robot.model().is_heavy() {
        sagging_text(&mut t, &report)?;
        return emit(&t);
    }
    let cables: Vec<String> = lengths.iter().enumerate().map(|(i, l)| format!("L{} = {l:.4} m", i + 1)).collect();
    writeln!(t, "cable lengths: {}", cables.join(", "))?;
    if let Some(d) = &report.degenerate {
        writeln!(t, "degenerate pose: {d}; infeasible for every load case")?;
        return emit(&t);
    }
    // Four cables: the λ interval of eq. (6) and four tension columns; other
    // rigs: one column per cable (their tensions are no line t_d + λn).
    let m = robot.cables();
    let four = m == 4;
    let mut header = format!("{:<7} {:<9}", "case", "feasible");
    if four {
        header.push_str(&format!(" {:>12} {:>12}", "λ_l", "λ_u"));
    }
    for i in 1..=m {
        header.push_str(&format!(" {:>9}", format!("t{i} N")));
    }
    header.push_str(&format!(" {:>10} {:>10}", "margin N", "a_add m/s²"));
    writeln!(t, "{header}")?;
    for c in &report.cases {
        let mut row = format!("{:<7} {:<9}", c.case, if c.feasible { "yes" } else { "no" });
        if four {
            let [lo, hi] = c.lambda_interval.unwrap_or([f64::NAN; 2]);
            row.push_str(&format!(" {lo:>12.5e} {hi:>12.5e}"));
        }
        for i in 0..m {
            let v = c.min_norm_tensions_n.as_ref().map_or("-".to_string(), |t| format!("{:.2}", t[i]));
            row.push_str(&format!(" {v:>9}"));
        }
        row.push_str(&format!(" {:>10.3} {:>10.3}", c.margin_n.unwrap_or(f64::NAN), c.margin_acceleration_m_s2.unwrap_or(f64::NAN)));
        writeln!(t, "{row}")?;
    }
    for c in &report.cases {
        if let Some(closest) = &c.closest_tensions_n {
            let misses: Vec<String> = c.limit_misses.iter().map(|m| format!("cable {} misses {} by {:.2} N", m.cable, m.limit, m.by_n)).collect();
            let values: Vec<String> = closest.iter().map(|v| format!("{v:.2}")).collect();
            writeln!(t, "{}: infeasible; the tensions closest to the limits would be ({}) N: {}", c.case, values.join(", "), misses.join(", "))?;
        }
    }
    if report.above_pulleys {
        writeln!(t, "note: the pose is at or above the highest pulley: every cable pulls down or sideways, so none can hold the weight")?;
    }
    if let Some(a) = report.capability_m_s2.filter(|a| *a < 0.0) {
        writeln!(
            t,
            "capability: the platform cannot hover here (a_max = {a:.3} m/s²: the static load lies {:.3} N outside the forces the cables can supply)",
            -a * robot.mass
        )?;
    } else if let (Some(a), Some(cables), Some(iso), Some(d)) = (report.capability_m_s2, &report.limiting_cables, report.isotropic, report.weakest_direction) {
        let verdict = if iso { "in" } else { "outside" };
        writeln!(
            t,
            "capability a_max = {a:.3} m/s² in every direction, reached along Ẍ ∥ ({:.3}, {:.3}, {:.3}) with {cables}: {verdict} the isotropic workspace for a = {} m/s²",
            d[0],
            d[1],
            d[2],
            motion.acceleration
        )?;
    }
    let cables: Vec<String> = (0..m).map(|i| if i == 0 { format!("1 → pulley ({})", pulley(&robot, 0)) } else { format!("{} → ({})", i + 1, pulley(&robot, i)) }).collect();
    writeln!(t, "cables: {}", cables.join(", "))?;
    let how = if four { "λ* = clamp(0, λ_l, λ_u)" } else { "the exact solution of the bounded least-squares problem" };
    writeln!(
        t,
        "tensions: minimum 2-norm distribution ({how}); margin: hyperplane-shifting capacity margin \
         (negative when infeasible); a_add = margin / m, the acceleration the pose can add in every direction"
    )?;
    emit(&t)
}

fn pulley(robot: &Robot, i: usize) -> String {
    let b = robot.pulleys[i];
    format!("{}, {}, {}", b.x, b.y, b.z)
}

/// The pose report of heavy cables: per case whether it is held and its
/// margin, then each held case's cables.
fn sagging_text(t: &mut String, report: &cablespace::inspect::PoseReport) -> Result<()> {
    let chords: Vec<String> = report.cable_lengths_m.iter().enumerate().map(|(i, l)| format!("{} = {l:.4} m", i + 1)).collect();
    writeln!(t, "chords (pulley to platform): {}", chords.join(", "))?;
    if let Some(why) = &report.cable_limit {
        writeln!(t, "{why}; infeasible for every load case")?;
        return Ok(());
    }
    if report.above_pulleys {
        writeln!(t, "the pose is at or above the highest pulley: the cables cannot hold the platform up")?;
    }
    writeln!(t, "{:<7} {:<9} {:>12}   pulley-end tensions t1..t4 N", "case", "feasible", "v-margin N")?;
    for c in &report.cases {
        // One "-" a cable where the case is not held, as the straight table has.
        let none = || vec!["-"; report.cable_lengths_m.len()].join("  ");
        let tensions = c.cables.as_ref().map_or_else(none, |cs| cs.iter().map(|k| format!("{:.2}", k.tension_pulley_n)).collect::<Vec<_>>().join("  "));
        writeln!(t, "{:<7} {:<9} {:>12.3}   {tensions}", c.case, if c.feasible { "yes" } else { "no" }, c.margin_n.unwrap_or(f64::NAN))?;
    }
    for c in &report.cases {
        if let Some(why) = &c.reason {
            writeln!(t, "{}: infeasible: {why}", c.case)?;
        }
    }
    if let Some(c) = report.cases.iter().find(|c| c.cables.is_some()) {
        writeln!(t, "{} case, cable by cable (forces on the platform; tensions along the cable):", c.case)?;
        writeln!(t, "{:<6} {:>10} {:>10} {:>11} {:>11} {:>11} {:>10} {:>8}", "cable", "H N", "V N", "platform N", "pulley N", "lowest N", "length m", "sag m")?;
        for k in c.cables.iter().flatten() {
            writeln!(
                t,
                "{:<6} {:>10.3} {:>10.3} {:>11.3} {:>11.3} {:>11.3} {:>10.4} {:>8.4}",
                k.cable, k.horizontal_n, k.vertical_n, k.tension_platform_n, k.tension_pulley_n, k.tension_min_along_n, k.length_m, k.sag_m
            )?;
        }
    }
    writeln!(t, "v-margin: how far the required vertical force is from the least or most the cables can give at this horizontal force (where that is possible at all), N")?;
    Ok(())
}
