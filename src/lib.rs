//! cablespace: workspace explorer for four-cable camera robots
//! (Spidercam/Skycam-style), after Yu, Qiu & Su, "Dynamic workspace of a
//! high-speed cable-driven camera robot" (2013).
//!
//! Layout: [`config`] (TOML, overrides, validation) → [`geometry`] (robot,
//! grid) and [`load`] (load cases, bit layout) → [`physics`] (the equations)
//! → [`backend`] (evaluate a grid) → [`volume`] (bitmask volume, summary) →
//! [`output`] (atomic files). The binary in `main.rs`/`cli.rs` is a thin
//! layer over this library.

pub mod backend;
pub mod batch;
pub mod bench;
pub mod config;
pub mod design;
pub mod error;
pub mod export;
pub mod geometry;
pub mod hull;
pub mod import;
pub mod inspect;
pub mod job;
pub mod load;
pub mod output;
pub mod sections;
pub mod study;
pub mod trajectory;
pub mod physics;
pub mod progress;
pub mod render;
pub mod report;
pub mod scenario;
pub mod volume;

pub use error::{Error, Result};
