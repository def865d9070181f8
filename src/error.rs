//! The library's error type: one variant per kind of problem, each naming
//! what is wrong in the library's own terms (config keys, files, values).
//! The binary adds the command-line flags and hints (`cli::common::hint`)
//! and maps user errors to exit code 2.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("cannot read config file {path}")]
    ConfigRead { path: PathBuf, source: std::io::Error },

    #[error("config ({origin}) is not valid TOML: {message}")]
    ConfigSyntax { origin: String, message: String },

    #[error("config ({origin}) does not match the cablespace schema: {message}")]
    ConfigSchema { origin: String, message: String },

    #[error("config ({origin}) is invalid: {message}")]
    ConfigInvalid { origin: String, message: String },

    #[error("model file {path} cannot be imported: {message}")]
    Import { path: PathBuf, message: String },

    /// A model file that lacks what cablespace needs and the user can give.
    #[error("model file {path} cannot be imported: {message}")]
    ModelIncomplete { path: PathBuf, message: String },

    #[error("bad override `{raw}`: {message}")]
    Override { raw: String, message: String },

    /// `what` names the grid (the volume, a coverage section, the footprint
    /// sweep's ground grid), `fix` the key or flag that sets its size.
    #[error("the grid is too large: {nodes} nodes need {needed} of memory for {what}, but only {available} {by}; {fix}")]
    GridTooLarge { nodes: usize, needed: Bytes, available: Bytes, by: &'static str, what: String, fix: String },

    #[error("cannot write output {path}")]
    Output { path: PathBuf, source: std::io::Error },

    /// Another run is writing the output directory.
    #[error("output directory {path} is in use: {why}")]
    OutputInUse { path: PathBuf, why: String },

    /// The output directory holds another study's results.
    #[error("output directory {path} belongs to another study: {why}")]
    OtherStudy { path: PathBuf, why: String },

    /// Standard output is unwritable (e.g. redirected to a full disk).
    #[error("cannot write to standard output")]
    Stdout(#[source] std::io::Error),

    /// Standard error is unwritable: a note or warning the user should see
    /// cannot be shown, so the command stops before it commits anything.
    #[error("cannot write to standard error")]
    Stderr(#[source] std::io::Error),

    #[error("no GPU adapter found; {0}. The CPU backend needs none")]
    NoGpuAdapter(String),

    /// No adapter's name contains the one asked for (`from`: where the name
    /// came from, the caller's flag or WGPU_ADAPTER_NAME).
    #[error("no GPU adapter matches {from} `{wanted}`; found: {found} (see `cablespace info`)")]
    AdapterNotFound { wanted: String, from: &'static str, found: String },

    /// The scenario is beyond what the GPU backend resolves (its f32
    /// arithmetic, its buffer or index limits); the CPU backend takes it.
    #[error("{0}")]
    BeyondGpu(String),

    /// One variant of a study cannot run.
    #[error("variant {index} ({inputs}): {cause}")]
    Variant { index: usize, inputs: String, cause: Box<Error> },

    /// A directory that is not, or not entirely, a batch output directory
    /// of the study at hand (no or unreadable study.json, a foreign or
    /// corrupt variant result).
    #[error("{path}: {why}")]
    BatchDirectory { path: PathBuf, why: String },

    /// Shards whose results cannot be merged (missing or conflicting).
    #[error("cannot merge: {0}")]
    Merge(String),

    /// A camera move (CSV of timed positions) that cannot be checked.
    #[error("path {path}: {message}")]
    Move { path: PathBuf, message: String },

    /// A range of values to sweep or search that is empty or too long.
    #[error("{0}")]
    Range(String),

    /// Outputs asked for that the scenario cannot give (e.g. winch sizing
    /// over an acceleration set it does not have).
    #[error("{0}")]
    Request(String),

    /// An output the straight-cable model defines and heavy cables do not
    /// (the capacity margin, capability, isotropy: they need a zonotope).
    #[error("{0}")]
    NotWithSag(String),

    /// A pose the model cannot represent (too far from the rig).
    #[error("{0}")]
    Pose(String),

    /// An environment setting (e.g. CABLESPACE_MEMORY_LIMIT) with a value
    /// cablespace cannot use.
    #[error("{0}")]
    Setting(String),

    /// A directory given as results (`report DIR`, `compare A B`) that is
    /// not a complete cablespace output directory, or has files it cannot read.
    #[error("{path} is not a cablespace results directory: {why}")]
    Results { path: PathBuf, why: String },

    /// A study file that cannot be read, parsed or expanded into variants.
    #[error("{0}")]
    Study(String),

    /// Two rigs whose results cannot be set node by node side by side.
    #[error("cannot compare the two rigs: {0}")]
    Incomparable(String),

    /// A failure inside cablespace that no input explains.
    #[error("internal error: {0}")]
    Internal(String),

    #[error("GPU failure: {0}")]
    Gpu(String),

    #[error("drawing a figure failed: {0}")]
    Render(String),
}

impl Error {
    /// Whether the user can fix this (exit code 2). A device that fails
    /// mid-run is not the user's doing (exit code 1).
    pub fn is_user_error(&self) -> bool {
        match self {
            Error::Variant { cause, .. } => cause.is_user_error(),
            Error::Gpu(_) | Error::Render(_) | Error::Internal(_) => false,
            _ => true,
        }
    }

    pub(crate) fn output(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Output { path: path.into(), source }
    }
}

/// A byte count that prints in binary units (for error messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bytes(pub u64);

impl std::fmt::Display for Bytes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        const UNITS: [&str; 6] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB"];
        let mut v = self.0 as f64;
        let mut u = 0;
        while v >= 1024.0 && u + 1 < UNITS.len() {
            v /= 1024.0;
            u += 1;
        }
        if u == 0 { write!(f, "{} B", self.0) } else { write!(f, "{v:.1} {}", UNITS[u]) }
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
