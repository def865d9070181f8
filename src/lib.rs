//! cablespace: workspace explorer for four-cable camera robots
//! (Spidercam/Skycam-style), after Yu, Qiu & Su, "Dynamic workspace of a
//! high-speed cable-driven camera robot" (2013).
//!
//! Layout: [`config`] (TOML, overrides, validation) → [`scenario`] (the one
//! typed scenario every command runs on) with [`geometry`] (robot, grid)
//! and [`load`] (load cases, bit layout) → [`physics`] (the equations) →
//! [`backend`] (which device computes what, decided once in an evaluation
//! plan; the CPU reference and the GPU kernels) → [`job`] (evaluate,
//! summarise, stage; shared by every command and batch variant) →
//! [`volume`] and [`export`] (the volume, its maps, their files) →
//! [`output`] (transactional output directories). Sections and figures in
//! [`sections`], [`render`], [`report`]; studies in [`study`] and
//! [`batch`]. The binary (`main.rs`, `cli/`) is a thin layer over this
//! library: flags parsed and validated, one file per command.

// `!(a < b)` is how this code says "not less, or NaN": deliberate, so that a
// NaN input fails a range check instead of passing it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod backend;
pub mod batch;
pub mod bench;
pub mod cables;
pub mod config;
pub mod design;
pub mod duty;
pub mod error;
pub mod export;
pub mod geometry;
pub mod hull;
pub mod import;
pub mod inspect;
pub mod job;
pub mod load;
pub mod mesh;
pub mod output;
pub mod sections;
pub mod study;
pub mod trajectory;
pub mod physics;
pub mod progress;
pub mod render;
pub mod report;
pub mod scenario;
pub mod site;
pub mod volume;
pub mod wind;

pub use error::{Error, Result};
