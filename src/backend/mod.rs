//! Backends evaluate a scenario's grid into a [`WorkspaceVolume`] and the
//! per-node maps asked for.
//!
//! - [`cpu`]: the f64 reference, parallel over all cores.
//! - [`gpu`]: WGSL compute in f32 on any wgpu adapter.
//! - [`engine`]: the backend chosen for a run ([`Engine::select`]).
//! - [`plan`]: which device computes which output of one evaluation, and
//!   why, decided before any work ([`Engine::plan`]).

pub mod cpu;
mod engine;
pub mod gpu;
mod plan;

pub use engine::{Device, Engine, environment_warnings};
pub use plan::{DeviceKind, EvaluationPlan, Placement, Reason};


use crate::config::Scenario;
use crate::volume::{NodeMaps, WorkspaceVolume};

/// Which backend the user asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BackendChoice {
    /// The GPU backend when an adapter exists, else the CPU backend.
    Auto,
    /// f64 reference on all CPU cores.
    Cpu,
    /// f32 WGSL compute on a GPU adapter (an error when none is found).
    Gpu,
}

/// What to compute besides the bitmask (the acceleration-set volume comes
/// with any scenario that configures a set).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EvalOptions {
    /// The dynamic capacity margin (min over the six inertial cases), N.
    pub margin: bool,
    /// Bit 7: the isotropic dynamic workspace.
    pub isotropic: bool,
    /// The capability map (a_max) and the limit-code volume.
    pub capability: bool,
    /// The winch-sizing volume (the f64 reference computes it on either
    /// backend: it needs the tension solver, not just the facets).
    pub winch: bool,
    /// The load cases the winch sizing covers.
    pub winch_cases: WinchCases,
    /// GPU only: cap on nodes per slab.
    pub max_slab_points: Option<u64>,
}

/// The load cases winch sizing takes the largest tension over (the static
/// case always).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WinchCases {
    /// The six axis cases and the acceleration set, when configured.
    #[default]
    All,
    /// The six axis cases at motion.acceleration.
    Axis,
    /// The acceleration set only (box, list, a camera move's accelerations).
    Set,
}

impl BackendChoice {
    /// The names it is given by, in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 3] = ["auto", "cpu", "gpu"];
    pub const ALL: [BackendChoice; 3] = [BackendChoice::Auto, BackendChoice::Cpu, BackendChoice::Gpu];
}

impl std::str::FromStr for BackendChoice {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let i = Self::NAMES.iter().position(|n| n.eq_ignore_ascii_case(s)).ok_or_else(|| format!("`{s}` is not a backend ({})", Self::NAMES.join(", ")))?;
        Ok(Self::ALL[i])
    }
}

impl std::str::FromStr for WinchCases {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let i = Self::NAMES.iter().position(|n| n.eq_ignore_ascii_case(s)).ok_or_else(|| format!("`{s}` is not a set of winch cases ({})", Self::NAMES.join(", ")))?;
        Ok(Self::ALL[i])
    }
}

impl WinchCases {
    /// The names it is given by, in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 3] = ["all", "axis", "set"];
    pub const ALL: [WinchCases; 3] = [WinchCases::All, WinchCases::Axis, WinchCases::Set];

    pub fn axis(self) -> bool {
        self != WinchCases::Set
    }

    pub fn set(self) -> bool {
        self != WinchCases::Axis
    }
}

impl EvalOptions {
    /// Bytes per node of the bitmask and the maps asked for.
    pub fn bytes_per_node(&self, scenario: &Scenario) -> u64 {
        let set = !scenario.motion.set.is_empty();
        1 + 4 * self.margin as u64 + 5 * self.capability as u64 + set as u64 + 4 * self.winch as u64
    }
}

/// The result of a volume evaluation and what produced it.
pub struct Evaluation {
    pub volume: WorkspaceVolume,
    /// The per-node maps asked for.
    pub maps: NodeMaps,
    /// Which device computed what, and why.
    pub plan: EvaluationPlan,
    pub elapsed_s: f64,
}

impl Evaluation {
    /// Backend description for summary.json: the plan in one line.
    pub fn backend(&self) -> String {
        self.plan.describe()
    }
}
