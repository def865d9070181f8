//! `cablespace import`: a CASPR or WireX robot as a config.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use cablespace::output::OutputDir;

use super::common::{emit, finish};

#[derive(Debug, Args)]
pub struct ImportArgs {
    /// CASPR `*_cables.xml` or WireX `.wcrfx`.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// CASPR bodies file (default: `<name>_bodies.xml` beside `<name>_cables.xml`).
    #[arg(long, value_name = "FILE")]
    pub bodies: Option<PathBuf>,
    /// Cable tension limits, N (required for .wcrfx; override the file's otherwise).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub tension_min: Option<f64>,
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub tension_max: Option<f64>,
    /// Platform mass, kg (overrides the file's).
    #[arg(long, value_name = "KG", allow_hyphen_values = true)]
    pub mass: Option<f64>,
    /// Acceleration of the six inertial cases, m/s² (default 2).
    #[arg(long, value_name = "M/S²", allow_hyphen_values = true)]
    pub acceleration: Option<f64>,
    /// Write the TOML here (default: standard output).
    #[arg(long, short, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

pub fn run(args: &ImportArgs, quiet: bool) -> Result<()> {
    let options = cablespace::import::ImportOptions {
        bodies: args.bodies.clone(),
        tension_min: args.tension_min,
        tension_max: args.tension_max,
        mass: args.mass,
        acceleration: args.acceleration,
    };
    let imported = cablespace::import::import(&args.file, &options)?;
    let text = imported.to_toml(&args.file);
    match &args.out {
        None => emit(&text),
        Some(path) => {
            let (out, name) = OutputDir::for_file(path)?;
            out.write(&name, text.as_bytes())?;
            finish(out, Ok(format!("wrote {}\n", path.display())), &name, quiet)
        }
    }
}
