//! Backends evaluate a scenario's grid into a [`crate::volume::WorkspaceVolume`].
//!
//! - [`cpu`]: the f64 reference, parallel over all cores.

pub mod cpu;

use indicatif::ProgressBar;

use crate::config::Scenario;
use crate::error::Result;
use crate::volume::WorkspaceVolume;

/// Which backend evaluates the volume.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendChoice {
    /// f64 reference on all CPU cores.
    Cpu,
}

/// The result of a volume evaluation and what produced it.
pub struct Evaluation {
    pub volume: WorkspaceVolume,
    /// Human-readable backend description for summary.json.
    pub backend: String,
    pub elapsed_s: f64,
}

/// Evaluate `scenario` on the chosen backend.
pub fn evaluate(scenario: &Scenario, choice: BackendChoice, progress: &ProgressBar) -> Result<Evaluation> {
    match choice {
        BackendChoice::Cpu => {
            let t0 = std::time::Instant::now();
            let volume = cpu::evaluate(scenario, progress)?;
            Ok(Evaluation { volume, backend: cpu::describe(), elapsed_s: t0.elapsed().as_secs_f64() })
        }
    }
}
