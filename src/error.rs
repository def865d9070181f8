//! The library's error type. Every variant is something a user can cause and
//! fix; the binary maps them all to exit code 2.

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

    #[error("bad --set `{raw}`: {message}")]
    Override { raw: String, message: String },

    #[error(
        "the grid is too large: {nodes} nodes need {needed} of memory for the volume, but only {available} {by}; use a coarser spacing (grid.spacing; --spacing or --footprint-spacing for footprint grids) or smaller grid bounds"
    )]
    GridTooLarge { nodes: usize, needed: Bytes, available: Bytes, by: &'static str },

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

    #[error("no GPU adapter found; {0}. The CPU backend (--backend cpu) needs none")]
    NoGpuAdapter(String),

    #[error("GPU failure: {0}")]
    Gpu(String),

    #[error("drawing a figure failed: {0}")]
    Render(String),

    #[error("{0}")]
    Invalid(String),
}

impl Error {
    /// Whether the user can fix this (exit code 2). A device that fails
    /// mid-run is not the user's doing (exit code 1).
    pub fn is_user_error(&self) -> bool {
        !matches!(self, Error::Gpu(_) | Error::Render(_))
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
