//! The shader's inputs, and its CPU twin.
//!
//! [`FeasibilityParams`] is the uniform block of `shaders/feasibility.wgsl`,
//! built from the same [`PoseEvaluator`] (robot, tension limits, load-case
//! forces) and [`Grid`] the CPU backend uses, so the two cannot disagree on
//! what they compute. [`twin_node`] is what the shader computes at one node:
//! the generic physics at `f32` with pulleys relative to the grid origin.

use bytemuck::{Pod, Zeroable};
use rayon::prelude::*;

use crate::config::Scenario;
use crate::geometry::Grid;
use crate::load::{ISOTROPIC_BIT, LoadCase};
use crate::physics::zonotope::PAIR_EPS_SQ;
use crate::physics::pose::set_offsets;
use crate::physics::{PoseEvaluator, RANK_EPS, V3};

/// The WGSL `Params` struct (uniform layout: 16-byte aligned arrays first).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct FeasibilityParams {
    /// Pulleys relative to the grid origin, m (w unused).
    pub pulleys: [[f32; 4]; 4],
    /// Bit of each load case: `axis_bits[a] = [bit of +a·e_a, bit of −a·e_a, 0, 0]`.
    pub axis_bits: [[u32; 4]; 3],
    /// `[bit of the static case, 0, 0, 0]`.
    pub static_bit: [u32; 4],
    /// Required cable force of the static case f_0, N (xyz), and the inertial
    /// force magnitude m·a, N (w).
    pub static_force: [f32; 4],
    pub spacing: f32,
    pub tension_min: f32,
    pub tension_max: f32,
    pub rank_eps: f32,
    pub pair_eps_sq: f32,
    /// 1/nx and 1/ny (the shader divides indices in f32, then corrects).
    pub inv_nx: f32,
    pub inv_ny: f32,
    pub nx: u32,
    pub ny: u32,
    /// First row (j, k) of the slab.
    pub first_j: u32,
    pub first_k: u32,
    /// Nodes in the slab (< 2^24: the shader's index arithmetic needs it).
    pub points: u32,
    /// Workgroups along x of the 2-D dispatch.
    pub groups_x: u32,
    /// Offset forces of the acceleration set (at least 1 when it is used).
    pub set_count: u32,
    pub _pad: [u32; 2],
}

// WGSL rounds a uniform struct up to 16 bytes; the Rust side must match.
const _: () = assert!(std::mem::size_of::<FeasibilityParams>() % 16 == 0);

/// The evaluator with pulleys expressed relative to the grid origin: the
/// platform's position is then `index · spacing`, small numbers that f32
/// holds exactly for dyadic spacings, and cable vectors lose nothing to the
/// rig's absolute coordinates.
pub fn relative_evaluator(scenario: &Scenario) -> PoseEvaluator {
    let mut eval = PoseEvaluator::new(&scenario.robot, &scenario.motion);
    let o = V3::from(scenario.grid.origin);
    eval.pulleys = eval.pulleys.map(|b| b - o);
    eval
}

/// The bit of the load case with `LoadCase::axis_sign() == (axis, sign)`.
/// The shader evaluates the static case and ± each axis; this is where each
/// lands in the mask.
fn bit_of(axis: usize, sign: f64) -> u32 {
    let matches = |c: &&LoadCase| if sign == 0.0 { c.axis_sign().1 == 0.0 } else { c.axis_sign() == (axis, sign) };
    LoadCase::ALL.iter().find(matches).map(|c| *c as u32).expect("the load cases are static and ± each axis")
}

impl FeasibilityParams {
    /// Parameters for the whole grid (slab fields zero; see [`Self::for_slab`]),
    /// with `set_points` offsets in the set buffer ([`set_offsets_f32`]).
    pub fn new(scenario: &Scenario, set_points: usize) -> Self {
        let eval = relative_evaluator(scenario);
        let v4 = |v: V3<f64>, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
        FeasibilityParams {
            pulleys: eval.pulleys.map(|b| v4(b, 0.0)),
            axis_bits: [0, 1, 2].map(|axis| [bit_of(axis, 1.0), bit_of(axis, -1.0), 0, 0]),
            static_bit: [bit_of(0, 0.0), 0, 0, 0],
            static_force: v4(eval.forces[0], eval.inertial),
            spacing: scenario.grid.spacing as f32,
            tension_min: eval.tension_min as f32,
            tension_max: eval.tension_max as f32,
            rank_eps: RANK_EPS as f32,
            pair_eps_sq: PAIR_EPS_SQ as f32,
            inv_nx: 1.0 / scenario.grid.nx as f32,
            inv_ny: 1.0 / scenario.grid.ny as f32,
            nx: scenario.grid.nx as u32,
            ny: scenario.grid.ny as u32,
            first_j: 0,
            first_k: 0,
            points: 0,
            groups_x: 0,
            set_count: set_points.max(1) as u32,
            _pad: [0; 2],
        }
    }

    /// The slab starting at grid row `first_row` (= j + ny·k).
    pub fn for_slab(&self, first_row: u64, points: u32, groups_x: u32) -> Self {
        let ny = self.ny as u64;
        FeasibilityParams {
            first_j: (first_row % ny) as u32,
            first_k: (first_row / ny) as u32,
            points,
            groups_x,
            ..*self
        }
    }
}

/// The acceleration set's offset forces m·Ẍ_j as the shader reads them
/// (f32, xyz; w unused).
pub fn set_offsets_f32(scenario: &Scenario) -> Vec<V3<f32>> {
    set_offsets(&scenario.robot, &scenario.motion).into_iter().map(V3::<f32>::from).collect()
}

/// What the shader computes at one node, f32.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwinNode {
    /// Bits 0–6; bit 7 (isotropic) set only when asked for by the caller.
    pub mask: u8,
    /// Dynamic capacity margin, N (min over the six inertial cases).
    pub dynamic_margin: f32,
    /// Static capacity margin, N.
    pub static_margin: f32,
    /// Limit code (bits 0–7) and set feasibility (bit 8).
    pub aux: u32,
}

/// What the shader computes at node (i, j, k), with the isotropic bit when
/// `isotropic`.
#[inline]
pub fn twin_node(eval: &PoseEvaluator, offsets: &[V3<f32>], isotropic: bool, spacing: f32, i: usize, j: usize, k: usize) -> TwinNode {
    let x = V3::new(i as f32 * spacing, j as f32 * spacing, k as f32 * spacing);
    let feasible = eval.feasibility_by_facets::<f32>(x);
    let mut mask = feasible.iter().enumerate().fold(0u8, |m, (bit, ok)| m | ((*ok as u8) << bit));
    let margins = eval.margins::<f32>(x);
    let dynamic = margins[1..].iter().fold(f32::INFINITY, |acc, &d| if d < acc { d } else { acc });
    let b = eval.beyond::<f32>(x, offsets);
    if isotropic && b.isotropic {
        mask |= ISOTROPIC_BIT;
    }
    let set_bit = if offsets.is_empty() { 0 } else { (b.in_set as u32) << 8 };
    TwinNode { mask, dynamic_margin: dynamic, static_margin: b.capability.margin, aux: b.capability.code as u32 | set_bit }
}

/// The twin over a whole grid, node by node in C order.
pub fn twin_volume(scenario: &Scenario, isotropic: bool) -> Vec<TwinNode> {
    let grid: Grid = scenario.grid;
    let eval = relative_evaluator(scenario);
    let offsets = set_offsets_f32(scenario);
    let spacing = grid.spacing as f32;
    (0..grid.len())
        .into_par_iter()
        .map(|n| {
            let (i, row) = (n % grid.nx, n / grid.nx);
            twin_node(&eval, &offsets, isotropic, spacing, i, row % grid.ny, row / grid.ny)
        })
        .collect()
}

/// The capability a_max the GPU backend reports from a static margin (N):
/// the f32 division the host does after readback.
#[inline]
pub fn capability_from_margin(static_margin: f32, mass: f64) -> f32 {
    static_margin / mass as f32
}
