//! `cablespace sag`: what heavy cables do to the rig's workspace, against
//! the same rig with straight massless cables, and over a range of
//! densities.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use cablespace::output::OutputDir;
use cablespace::physics::RigModel;

use super::common::{EngineArgs, ScenarioArgs, ValueList, finish, progress_bar, select_engine, usage};

/// The densities compared when none are given, kg/m.
const DEFAULT_DENSITIES: [f64; 7] = [0.0, 0.01, 0.02, 0.03, 0.05, 0.075, 0.1];

#[derive(Debug, Args)]
pub struct SagArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// The cable's linear density to compare with straight cables, kg/m (default: cables.linear_density of the config, else 0.05).
    #[arg(long, value_name = "KG_PER_M")]
    pub density: Option<f64>,
    /// Densities of the volume sweep, kg/m: start:stop:step or a comma-separated list (default: 0, 0.01, 0.02, 0.03, 0.05, 0.075, 0.1).
    #[arg(long, value_name = "RANGE")]
    pub densities: Option<ValueList>,
    /// Grid spacing of the ground footprints, m.
    #[arg(long, value_name = "M", default_value_t = 0.5)]
    pub footprint_spacing: f64,
    #[command(flatten)]
    pub engine: EngineArgs,
    /// Output directory for sag_top_surface.png, sag_footprint.png, sag_volume.png, sag.csv and sag.json (created if missing).
    #[arg(long, short, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

pub fn run(args: &SagArgs, quiet: bool) -> Result<()> {
    let base = args.scenario.load()?;
    if !RigModel::carries_heavy_cables(base.robot.cables()) {
        return Err(cablespace::Error::Range(format!(
            "cablespace sag compares heavy cables with straight ones, and heavy cables are modelled for four-cable rigs; this rig has {} pulleys",
            base.robot.cables()
        ))
        .into());
    }
    let configured = base.robot.cable.linear_density;
    let rho = args.density.unwrap_or(if configured > 0.0 { configured } else { 0.05 });
    if !(rho.is_finite() && rho > 0.0) {
        return Err(usage(format!("--density {rho} must be a positive number of kg per metre")));
    }
    let densities = args.densities.as_ref().map_or_else(|| DEFAULT_DENSITIES.to_vec(), |d| d.0.clone());
    if let Some(bad) = densities.iter().find(|d| !(d.is_finite() && **d >= 0.0)) {
        return Err(usage(format!("--densities: {bad} is not a density (kg/m ≥ 0)")));
    }
    if densities.len() > 50 {
        return Err(usage(format!("--densities lists {} values; at most 50 (each is a full workspace evaluation)", densities.len())));
    }
    if !(args.footprint_spacing.is_finite() && args.footprint_spacing > 0.0) {
        return Err(usage(format!("--footprint-spacing {} must be a positive number of metres", args.footprint_spacing)));
    }
    // Every scenario validated before any directory or work.
    let heavy = base.with_cable_density(rho)?;
    heavy.check_cables_can_hang().map_err(|m| cablespace::Error::ConfigInvalid { origin: format!("--density {rho}"), message: m.0 })?;
    for d in &densities {
        heavy.with_cable_density(*d)?.with_ground_grid(args.footprint_spacing)?;
    }
    let out = OutputDir::prepare(&args.out)?;
    out.remove_stale_temporaries();
    let result = (|| -> Result<String> {
        let engine = select_engine(&args.engine, quiet)?;
        let bar = progress_bar(quiet, "sag");
        let f = cablespace::report::write_sag_effect(&heavy, &densities, args.footprint_spacing, &engine, &out, &bar)?;
        bar.finish_and_clear();
        let mut t = format!("robot: {}\n", super::format::describe_robot(&heavy.rig, &heavy.robot, &heavy.motion));
        writeln!(t, "{:>12} {:>12} {:>12} {:>8} {:>14} {:>10}", "ρ kg/m", "static m³", "dynamic m³", "ratio", "footprint m²", "x side m")?;
        for r in &f.densities {
            writeln!(
                t,
                "{:>12} {:>12.1} {:>12.1} {:>7.2}% {:>14.1} {:>10}",
                r.linear_density_kg_m,
                r.static_m3,
                r.dynamic_m3,
                100.0 * r.ratio.unwrap_or(f64::NAN),
                r.footprint_m2,
                r.footprint_side_m.map_or("-".into(), |s| format!("{s:.3}"))
            )?;
        }
        writeln!(
            t,
            "dynamic workspace at {rho} kg/m against straight cables: {} nodes lost, {} gained, {} in both",
            f.dynamic_lost_nodes, f.dynamic_gained_nodes, f.dynamic_common_nodes
        )?;
        if let (Some(lo), Some(at), Some(hi), Some(hat)) = (f.top_lowered_most_m, f.top_lowered_most_at_m, f.top_raised_most_m, f.top_raised_most_at_m) {
            writeln!(t, "top surface: moves from {lo:+.2} m (at ({}, {})) to {hi:+.2} m (at ({}, {}))", at[0], at[1], hat[0], hat[1])?;
        }
        if let (Some(a), Some(b)) = (f.centre_top_straight_m, f.centre_top_sagging_m) {
            writeln!(t, "top at the middle of the grid ({}, {}): {a:.3} m straight, {b:.3} m with sag", f.centre_at_m[0], f.centre_at_m[1])?;
        }
        writeln!(
            t,
            "ground footprint (grid {} m): {} nodes lost, {} gained, {} in both",
            f.footprint_spacing_m, f.footprint_lost_nodes, f.footprint_gained_nodes, f.footprint_common_nodes
        )?;
        writeln!(t, "wrote sag_top_surface.png, sag_footprint.png, sag_volume.png, sag.csv, sag.json to {}", out.path().display())?;
        Ok(t)
    })();
    finish(out, result, "sag.json", quiet)
}
