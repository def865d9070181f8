//! The physics of docs/model.md, in f64, one equation per function with the
//! paper's equation number in its doc comment.
//!
//! - [`structure`]: cable vectors and lengths (eqs. 1–2), structure matrix J,
//!   cable rates (eq. 3), null vector and pseudo-inverse (eq. 5).
//! - [`dynamics`]: the required cable force (eq. 4).
//! - [`tensions`]: t = t_d + λn (eq. 5), the λ interval (eq. 6), minimum
//!   2-norm tensions.
//! - [`zonotope`]: the hyperplane-shifting test and capacity margin (section 2).
//! - [`catenary`], [`sagging`]: heavy cables (the catenary, and the
//!   seven load cases decided with it).
//! - [`evaluator`]: [`PoseEvaluator`], a rig's poses dispatched on its
//!   model's physics ([`ModelPhysics`]).
//! - [`pose`]: all seven load cases at one pose of four straight cables
//!   (the CPU backend's kernel).
//! - [`many_cables`], [`many_pose`]: rigs of m ≠ 4 cables (facet slabs of m
//!   generators, exact minimum-norm tensions, the seven cases at a pose).
//! - [`model`]: which of those decides a rig's poses ([`RigModel`]), and
//!   which outputs each computes.
//! - [`real`]: the number types (f64, f64 lanes, f32) all of it runs on.

pub mod capability;
pub mod catenary;
pub mod dynamics;
pub mod evaluator;
pub mod many_cables;
pub mod many_pose;
pub mod minimum;
pub mod model;
pub mod pose;
pub mod real;
pub(crate) mod roots;
pub mod sagging;
pub(crate) mod simd;
pub mod structure;
pub mod tensions;
pub mod zonotope;

pub use dynamics::required_force;
pub use model::{Feature, RigModel};
pub use evaluator::{ModelPhysics, PoseEvaluator};
pub use pose::FourCableEvaluator;
pub use structure::{RANK_EPS, StructureMatrix};
pub use tensions::{Degenerate, LambdaInterval, TensionSolution, solve};
pub use real::{F64xN, LANES, LaneVector, Real, V3};
pub use zonotope::Zonotope;
