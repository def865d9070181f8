//! The heavy-cable kernel's inputs, and its CPU twin.
//!
//! [`SaggingParams`] is the uniform block of `shaders/sagging.wgsl`
//! (binding 0), built from the same [`SagEvaluator`] (pulleys, weight per
//! metre, tension limits, the seven required forces) and grid the f64 CPU
//! reference uses; [`SagBuffers`] are its storage bindings (1: the masks,
//! four nodes a word; 2: four probe words a node when [`SagOverrides::probe`]).
//!
//! [`dispatch`] is the shader on the CPU: the same workgroup → node
//! arithmetic (`twin::divmod`), the same packing, and per node
//! [`node`], the algorithm of `physics::sagging` (per cable the interval
//! of horizontal tensions, and V(H)'s inflection when a branch and bound
//! needs it; per load case the vertices of P, the quick decision, the
//! branch and bound) in f32 with bounded iteration counts (each interval
//! end by the reference's own searches, `physics::roots` at f32), a fixed
//! stack and a fixed box cap, and its own exp and
//! log ([`exp`], [`ln`]: range reduction and polynomials in +, −, ×, /,
//! comparisons and bit casts only), so that every operation is one WGSL
//! operation that any IEEE f32 implementation rounds alike. The shader is a
//! transliteration of this file, function for function and operation for
//! operation; read them side by side. `tests/gpu_sag.rs` holds a GPU's
//! words against these bit for bit.
//!
//! - [`cable`]: one cable: the shader's f32 helpers and transcendentals,
//!   the catenary's state and slopes, the fallback regula falsi;
//! - [`pose`]: the pose's cables, each one's interval and inflection;
//! - [`decide`]: one load case's certificates, vertices and branch and bound.
//!
//! Rules both follow so that the driver's compiler cannot change a result
//! (Mesa's NIR applies "inexact" algebra to SPIR-V that does not forbid it):
//! no a·b + c is written where the two products share a factor, no
//! constant·(x·constant) or constant + (x + constant) chains, no
//! comparison of (a + b) with a, divisions are written as divisions (not
//! as products with a reciprocal, except `1/x` itself), no builtin
//! transcendental, dot product, `min`, `max` or `clamp` (comparisons and
//! selects instead), constants as exact f32 literals (checked against
//! [`CONSTANTS`] by a unit test). lavapipe fuses no multiply-adds; a GPU
//! that contracts a·b + c into an FMA rounds differently, and the tests say
//! so.

use super::mask_pipeline::PipelineConstants;
use bytemuck::{Pod, Zeroable};

use super::twin::divmod;
use crate::config::Scenario;
use crate::physics::sagging::SagEvaluator;

/// Decisions are exact in f32 outside this band around the extremes of
/// Σ V_i, relative to t_max (the f64 reference's is 10⁻⁷): τ = 10⁻⁵·t_max,
/// 9.8 mN for Table 1.
pub const TOLERANCE_REL: f64 = 1e-5;
/// A vertex of P may lie this far outside a box and is clamped onto it,
/// relative to t_max (f32 rounding of the 2 × 2 solve).
pub const VERTEX_SLACK_REL: f64 = 1e-6;
/// Boxes one decision may visit (the f64 reference allows 20,000); when
/// reached with boxes left the force is taken as held, as the reference
/// does at its cap.
pub const MAX_BOXES: u32 = 512;
/// Boxes the depth-first stack holds; a split that would overflow it
/// decides the force as held, like the box cap.
pub const STACK: usize = 48;
/// Golden-section steps for the least largest tension (in ln H), most
/// Brent steps for V(H)'s inflection and regula falsi steps for each
/// interval end.
pub const GOLDEN_STEPS: u32 = 40;
pub const INFLECTION_STEPS: u32 = 60;
/// Steps of each root search (`physics::roots` at f32).
pub const ROOT_STEPS: u32 = <f32 as crate::physics::roots::RootFloat>::BRACKETED_STEPS;
const _: () = assert!(ROOT_STEPS == <f32 as crate::physics::roots::RootFloat>::FROM_ABOVE_STEPS);

// The shader's constants, bit for bit (`const` lines of sagging.wgsl).
/// x = w·d/(2H) is capped here (sinh x stays finite in f32; the f64
/// reference caps at 700).
const X_MAX: f32 = 24.0;
/// Below this x, sinh x / x, its derivative and cosh x come from series.
const SERIES_BELOW: f32 = 1.0;
const VERTICAL_SPAN: f32 = f32::from_bits(0x3089_705f); // 1e-9 m
/// |sin| of the angle between two cables below which the 2 × 2 solve of
/// (S3) is skipped as parallel.
const PARALLEL: f32 = f32::from_bits(0x3586_37bd); // 1e-6
/// A box side at most this fraction of its upper end is a point.
const NARROW: f32 = f32::from_bits(0x3586_37bd); // 1e-6
/// Slope terms below this magnitude are taken as 0 (keeps denormals out).
const TINY: f32 = f32::from_bits(0x0da2_4260); // 1e-30
const GOLDEN: f32 = f32::from_bits(0x3f1e_377a); // (√5 − 1)/2
/// An interval end is found to this much of H (2⁻²², four ulps).
const ROOT_WIDTH: f32 = <f32 as crate::physics::roots::RootFloat>::WIDTH;
/// The unit of the confirming steps below a root found from above (`RootFloat::NUDGE`).
const ROOT_NUDGE: f32 = <f32 as crate::physics::roots::RootFloat>::NUDGE;
/// (3 − √5)/2, the golden section's smaller part (Brent's method, as
/// `physics::minimum::brent_minimum` rounds it to f32).
const GOLDEN_SMALL: f32 = f32::from_bits(0x3ec3_910d);
/// The inflection is found to this much of H (2⁻¹⁷): V′ is flat there.
const BRENT_TOL: f32 = f32::from_bits(0x3700_0000);
/// The least slope is lowered by this much of itself for f32's rounding.
const SLOPE_ROUNDING: f32 = f32::from_bits(0x3727_c5ac); // 1e-5
const INV_LN2: f32 = f32::from_bits(0x3fb8_aa3b);
const LN2_HI: f32 = f32::from_bits(0x3f31_8000); // 0.693359375, 9 bits
const LN2_LO: f32 = f32::from_bits(0xb95e_8083);
const SQRT2: f32 = f32::from_bits(0x3fb5_04f3);
const EXP_ARG_MAX: f32 = 80.0;
// e^r = 1 + r + r²/2 + r³·E3 + … + r⁷·E7 on |r| ≤ ln2/2.
const E3: f32 = f32::from_bits(0x3e2a_aaab);
const E4: f32 = f32::from_bits(0x3d2a_aaab);
const E5: f32 = f32::from_bits(0x3c08_8889);
const E6: f32 = f32::from_bits(0x3ab6_0b61);
const E7: f32 = f32::from_bits(0x3950_0d01);
// ln m = 2·atanh s = s·(2 + z·(L3 + z·(L5 + z·(L7 + z·L9)))), z = s².
const L3: f32 = f32::from_bits(0x3f2a_aaab);
const L5: f32 = f32::from_bits(0x3ecc_cccd);
const L7: f32 = f32::from_bits(0x3e92_4925);
const L9: f32 = f32::from_bits(0x3e63_8e39);
// sinh x / x = 1 + x²·(S1 + x²·(S2 + …)), 1/(2n+1)!.
const S1: f32 = f32::from_bits(0x3e2a_aaab);
const S2: f32 = f32::from_bits(0x3c08_8889);
const S3: f32 = f32::from_bits(0x3950_0d01);
const S4: f32 = f32::from_bits(0x3638_ef1d);
const S5: f32 = f32::from_bits(0x32d7_322b);
// d/dx (sinh x / x) = x·(D1 + x²·(D2 + …)), 2n/(2n+1)!.
const D1: f32 = f32::from_bits(0x3eaa_aaab);
const D2: f32 = f32::from_bits(0x3d08_8889);
const D3: f32 = f32::from_bits(0x3a9c_09c1);
const D4: f32 = f32::from_bits(0x37b8_ef1d);
const D5: f32 = f32::from_bits(0x3486_7f5b);
// cosh x = 1 + x²·(C1 + x²·(C2 + …)), 1/(2n)!.
const C1: f32 = 0.5;
const C2: f32 = f32::from_bits(0x3d2a_aaab);
const C3: f32 = f32::from_bits(0x3ab6_0b61);
const C4: f32 = f32::from_bits(0x37d0_0d01);
const C5: f32 = f32::from_bits(0x3493_f27e);

/// Every named f32 constant of the shader, as the twin has it.
pub const CONSTANTS: &[(&str, f32)] = &[
    ("X_MAX", X_MAX),
    ("SERIES_BELOW", SERIES_BELOW),
    ("VERTICAL_SPAN", VERTICAL_SPAN),
    ("PARALLEL", PARALLEL),
    ("NARROW", NARROW),
    ("TINY", TINY),
    ("ROOT_WIDTH", ROOT_WIDTH),
    ("ROOT_NUDGE", ROOT_NUDGE),
    ("GOLDEN_SMALL", GOLDEN_SMALL),
    ("BRENT_TOL", BRENT_TOL),
    ("SLOPE_ROUNDING", SLOPE_ROUNDING),
    ("GOLDEN", GOLDEN),
    ("INV_LN2", INV_LN2),
    ("LN2_HI", LN2_HI),
    ("LN2_LO", LN2_LO),
    ("SQRT2", SQRT2),
    ("EXP_ARG_MAX", EXP_ARG_MAX),
    ("E3", E3),
    ("E4", E4),
    ("E5", E5),
    ("E6", E6),
    ("E7", E7),
    ("L3", L3),
    ("L5", L5),
    ("L7", L7),
    ("L9", L9),
    ("S1", S1),
    ("S2", S2),
    ("S3", S3),
    ("S4", S4),
    ("S5", S5),
    ("D1", D1),
    ("D2", D2),
    ("D3", D3),
    ("D4", D4),
    ("D5", D5),
    ("C1", C1),
    ("C2", C2),
    ("C3", C3),
    ("C4", C4),
    ("C5", C5),
];

/// Every named u32 constant of the shader.
pub const COUNTS: &[(&str, u32)] = &[
    ("MAX_BOXES", MAX_BOXES),
    ("STACK", STACK as u32),
    ("GOLDEN_STEPS", GOLDEN_STEPS),
    ("INFLECTION_STEPS", INFLECTION_STEPS),
    ("ROOT_STEPS", ROOT_STEPS),
];

/// The WGSL `Params` struct (uniform layout: the arrays of vec4 first).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct SaggingParams {
    /// Pulleys relative to the grid origin, m (w unused).
    pub pulleys: [[f32; 4]; 4],
    /// The required cable force f of each load case, N, in bit order (xyz;
    /// w unused): bit b of a mask is case b held.
    pub forces: [[f32; 4]; 7],
    /// Weight per metre of cable w = ρ·g, N/m, and w/2.
    pub weight: f32,
    pub half_weight: f32,
    pub tension_min: f32,
    pub tension_max: f32,
    /// τ = [`TOLERANCE_REL`]·t_max, N.
    pub tolerance: f32,
    /// [`VERTEX_SLACK_REL`]·t_max, N.
    pub slack: f32,
    pub spacing: f32,
    /// 1/nx and 1/ny (the shader divides indices in f32, then corrects).
    pub inv_nx: f32,
    pub inv_ny: f32,
    pub nx: u32,
    pub ny: u32,
    /// First row (j, k) of the slab.
    pub first_j: u32,
    pub first_k: u32,
    /// Nodes in the slab (< 2^24).
    pub points: u32,
    /// Workgroups along x of the 2-D dispatch.
    pub groups_x: u32,
    /// The grid origin's height, m: a platform at relative height z stands
    /// origin_z + z above the ground, where its cables must stay.
    pub origin_z: f32,
}

// WGSL rounds a uniform struct up to 16 bytes; the Rust side must match.
const _: () = assert!(std::mem::size_of::<SaggingParams>().is_multiple_of(16));

impl SaggingParams {
    /// Parameters for the whole grid of `scenario` (slab fields zero; see
    /// [`Self::for_slab`]), from the f64 reference's own evaluator.
    pub fn new(scenario: &Scenario) -> Self {
        let eval = SagEvaluator::new(&scenario.robot, &scenario.motion);
        let o = scenario.grid.origin;
        let v4 = |v: glam::DVec3| [v.x as f32, v.y as f32, v.z as f32, 0.0];
        // One tension range (per-cable limits run on the CPU backend).
        let t_min = eval.tension_min.iter().fold(f64::INFINITY, |a, b| a.min(*b));
        let t_max = eval.tension_max.iter().fold(0f64, |a, b| a.max(*b));
        let weight = eval.weight as f32;
        SaggingParams {
            pulleys: eval.pulleys.map(|b| v4(b - o)),
            forces: eval.forces.map(v4),
            weight,
            half_weight: 0.5 * weight,
            tension_min: t_min as f32,
            tension_max: t_max as f32,
            tolerance: (TOLERANCE_REL * t_max) as f32,
            slack: (VERTEX_SLACK_REL * t_max) as f32,
            spacing: scenario.grid.spacing as f32,
            inv_nx: 1.0 / scenario.grid.nx as f32,
            inv_ny: 1.0 / scenario.grid.ny as f32,
            nx: scenario.grid.nx as u32,
            ny: scenario.grid.ny as u32,
            first_j: 0,
            first_k: 0,
            points: 0,
            groups_x: 0,
            origin_z: o.z as f32,
        }
    }
}

/// The shader's override constants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct SagOverrides {
    /// WRITE_PROBE: four words a node into binding 2 ([`Probe`]).
    pub probe: bool,
}

impl PipelineConstants for SagOverrides {
    fn constants(&self) -> Vec<(&'static str, f64)> {
        vec![("WRITE_PROBE", if self.probe { 1.0 } else { 0.0 })]
    }
}

/// Words a node in the probe buffer.
pub const PROBE_WORDS: usize = 4;

/// What the probe records of one node: digests of every intermediate
/// result's bits, so that GPU == twin is checked beyond the mask bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Probe {
    /// Digest of each cable's interval and vertical range, and the pose's
    /// failing cable.
    pub cables: u32,
    /// Digest of the inflections, each load case's vertex extremes and
    /// search results.
    pub cases: u32,
    /// Boxes visited over the seven decisions.
    pub boxes: u32,
    /// Bits 0–7: deepest stack; bit 8: a decision hit the box cap; bit 9:
    /// a split found the stack full; bit 10: a split found no cable to
    /// split; bits 16–23: decisions that went to branch and bound.
    pub flags: u32,
}

impl Probe {
    pub fn words(&self) -> [u32; PROBE_WORDS] {
        [self.cables, self.cases, self.boxes, self.flags]
    }

    pub fn from_words(w: &[u32]) -> Probe {
        Probe { cables: w[0], cases: w[1], boxes: w[2], flags: w[3] }
    }

    pub fn max_depth(&self) -> u32 {
        self.flags & 0xff
    }
    pub fn hit_box_cap(&self) -> bool {
        self.flags & 0x100 != 0
    }
    pub fn hit_stack(&self) -> bool {
        self.flags & 0x200 != 0
    }
    pub fn searches(&self) -> u32 {
        (self.flags >> 16) & 0xff
    }
}

/// The shader's storage buffers as words: binding 1 the masks (node n is
/// byte n % 4 of `masks[n / 4]`), binding 2 the probe ([`PROBE_WORDS`] a
/// node, or a 16-byte placeholder when off).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SagBuffers {
    pub masks: Vec<u32>,
    pub probe: Vec<u32>,
}

impl SagBuffers {
    /// Words of each binding for slabs of up to `slab_points` nodes.
    pub fn binding_words(slab_points: u64, overrides: SagOverrides) -> [u64; 2] {
        [slab_points.div_ceil(4), if overrides.probe { slab_points * PROBE_WORDS as u64 } else { 4 }]
    }

    /// Zeroed bindings for slabs of up to `slab_points` nodes.
    pub fn bound(slab_points: u64, overrides: SagOverrides) -> Self {
        let [m, p] = Self::binding_words(slab_points, overrides).map(|w| w as usize);
        SagBuffers { masks: vec![0; m], probe: vec![0; p] }
    }

    /// What the host copies out after a slab of `points` nodes.
    pub fn readback(mut self, points: u64, overrides: SagOverrides) -> Self {
        let n = points as usize;
        self.masks.truncate(n.div_ceil(4));
        self.probe.truncate(if overrides.probe { n * PROBE_WORDS } else { 0 });
        self
    }

    /// The mask byte of node `n`.
    #[inline]
    pub fn mask(&self, n: usize) -> u8 {
        self.masks[n / 4].to_le_bytes()[n % 4]
    }

    /// The probe of node `n` (when written).
    pub fn probe(&self, n: usize) -> Probe {
        Probe::from_words(&self.probe[n * PROBE_WORDS..][..PROBE_WORDS])
    }
}

mod cable;
mod decide;
mod pose;

use pose::{Pose, SearchStats};

/// What the shader computes at one node: the mask (bits 0–6, the bit
/// layout of `load::LoadCase`) and the probe.
pub fn node(p: &SaggingParams, x: [f32; 3]) -> (u8, Probe) {
    let (mut pose, fail, cables) = Pose::new(p, x);
    let mut probe = Probe { cables, ..Default::default() };
    if fail != 0 {
        return (0, probe);
    }
    let mut stats = SearchStats::default();
    let mut mask = 0u8;
    for (b, f) in p.forces.iter().enumerate() {
        if pose.holds(*f, &mut stats) {
            mask |= 1 << b;
        }
    }
    probe.cases = stats.digest;
    probe.boxes = stats.boxes;
    probe.flags = stats.depth.min(0xff) | stats.flags;
    (mask, probe)
}

/// The shader's `evaluate(local)`: node `local` of the slab.
fn evaluate(p: &SaggingParams, local: u32) -> (u8, Probe) {
    let (row, i) = divmod(local, p.nx, p.inv_nx);
    let (dk, j) = divmod(p.first_j.wrapping_add(row), p.ny, p.inv_ny);
    let k = p.first_k.wrapping_add(dk);
    node(p, [i as f32 * p.spacing, j as f32 * p.spacing, k as f32 * p.spacing])
}

/// The CPU twin of one `dispatch_workgroups(workgroups[0], workgroups[1], 1)`
/// of `shaders/sagging.wgsl`: it writes into `buffers` what the shader
/// writes, word for word ([`super::twin::dispatch_workgroups`]).
pub fn dispatch(params: &SaggingParams, overrides: SagOverrides, workgroups: [u32; 2], buffers: &mut SagBuffers) {
    let SagBuffers { masks, probe } = buffers;
    let store = |local: u32, p: Probe| {
        if overrides.probe {
            let n = local as usize * PROBE_WORDS;
            probe[n..n + PROBE_WORDS].copy_from_slice(&p.words());
        }
    };
    super::twin::dispatch_workgroups(params.groups_x, params.points, workgroups, |local| {
        let (m, p) = evaluate(params, local);
        (m as u32, p)
    }, store, masks);
}

/// [`dispatch`] into bindings of exactly the slab's size, returned as the
/// host reads them back.
pub fn dispatch_slab(params: &SaggingParams, overrides: SagOverrides, workgroups: [u32; 2]) -> SagBuffers {
    let points = params.points as u64;
    let mut buffers = SagBuffers::bound(points, overrides);
    dispatch(params, overrides, workgroups, &mut buffers);
    buffers.readback(points, overrides)
}

#[cfg(test)]
mod tests {
    use super::cable::{exp, hyperbolic, ln};
    use super::*;
    use crate::backend::gpu::slab::SlabParams;
    use crate::config::{self, Source};

    const SHADER: &str = crate::backend::gpu::shader_source!("sagging.wgsl");

    /// The literal of `const NAME: TYPE = LITERAL;` in the shader.
    fn shader_literal(name: &str, ty: &str) -> Option<String> {
        let lead = format!("const {name}: {ty} = ");
        SHADER.lines().find_map(|l| l.trim().strip_prefix(&lead).map(|rest| rest.trim_end_matches(';').trim().to_string()))
    }

    #[test]
    fn the_shader_has_the_twins_constants_bit_for_bit() {
        for (name, value) in CONSTANTS {
            let lit = shader_literal(name, "f32").unwrap_or_else(|| panic!("the shader has no f32 constant {name}"));
            let wide: f64 = lit.parse().unwrap_or_else(|e| panic!("{name} = {lit}: {e}"));
            // An exact f32 value: parsed to f64 (as naga does) and narrowed,
            // nothing is rounded twice.
            assert_eq!(wide as f32 as f64, wide, "{name} = {lit} is not exactly an f32");
            assert_eq!((wide as f32).to_bits(), value.to_bits(), "{name}: shader {lit}, twin {value:e}");
        }
        for (name, value) in COUNTS {
            let lit = shader_literal(name, "u32").unwrap_or_else(|| panic!("the shader has no u32 constant {name}"));
            assert_eq!(lit.trim_end_matches('u').parse::<u32>().unwrap(), *value, "{name}");
        }
        // And no f32 constant the twin does not know.
        let named: Vec<&str> = SHADER.lines().filter_map(|l| l.trim().strip_prefix("const ")?.split_once(": f32")).map(|(n, _)| n).collect();
        for n in &named {
            assert!(CONSTANTS.iter().any(|(c, _)| c == n), "shader constant {n} is not in the twin's CONSTANTS");
        }
        assert_eq!(named.len(), CONSTANTS.len());
    }

    #[test]
    fn exp_and_ln_are_within_a_few_ulps() {
        let ulps = |got: f32, want: f64| ((got as f64 - want) / want).abs() / f32::EPSILON as f64;
        let mut worst = (0f64, 0f64);
        let mut x = -79.0f32;
        while x < 79.0 {
            worst.0 = worst.0.max(ulps(exp(x), (x as f64).exp()));
            x += 0.0137;
        }
        let mut y = 1e-30f32;
        while y < 1e30 {
            let want = (y as f64).ln();
            if want.abs() > 1e-3 {
                worst.1 = worst.1.max(ulps(ln(y), want));
            }
            y *= 1.0173;
        }
        assert!(worst.0 < 4.0 && worst.1 < 4.0, "exp {} ulp, ln {} ulp", worst.0, worst.1);
        // ln near 1 in absolute terms.
        for y in [0.999f32, 0.99999, 1.0, 1.00001, 1.001] {
            assert!((ln(y) as f64 - (y as f64).ln()).abs() < 2e-7, "ln {y}");
        }
    }

    #[test]
    fn hyperbolic_functions_match_f64_on_both_sides_of_the_series() {
        for x in [1e-20f32, 1e-6, 0.01, 0.3, 0.999, 1.0, 1.5, 7.0, 23.9] {
            let y = hyperbolic(x);
            let xd = x as f64;
            let rel = |got: f32, want: f64| ((got as f64 - want) / want).abs();
            assert!(rel(y.s, xd.sinh() / xd) < 1e-6, "sinh x / x at {x}: {}", y.s);
            assert!(rel(y.cosh, xd.cosh()) < 1e-6, "cosh {x}");
            assert!(rel(y.sinh, xd.sinh()) < 1e-6, "sinh {x}");
            let ds = if xd < 1e-3 { xd / 3.0 } else { (xd * xd.cosh() - xd.sinh()) / (xd * xd) };
            assert!(rel(y.ds, ds) < 2e-6, "d/dx sinh x / x at {x}: {} vs {ds}", y.ds);
        }
    }

    #[test]
    fn the_twin_decides_like_the_f64_reference_outside_the_band() {
        let overrides = ["grid.spacing=4", "cables.linear_density=0.1"].map(|o| o.parse().unwrap());
        let s = config::load(Source::Default, &overrides).unwrap();
        let p = SaggingParams::new(&s);
        let eval = SagEvaluator::new(&s.robot, &s.motion);
        let g = s.grid;
        let band = 1e-4 * s.robot.tension_max;
        let (mut held, mut searched) = (0, 0);
        for n in 0..g.len() {
            let (i, j, k) = (n % g.nx, n / g.nx % g.ny, n / (g.nx * g.ny));
            let (mask, probe) = node(&p, [i as f32 * p.spacing, j as f32 * p.spacing, k as f32 * p.spacing]);
            let x = g.node(i, j, k);
            let want = eval.mask(x);
            held += (mask & 1) as usize;
            searched += probe.searches();
            if mask != want {
                let pose = eval.pose(x);
                for b in (0..7).filter(|b| (mask ^ want) >> b & 1 == 1) {
                    let m = pose.margin(eval.forces[b]);
                    assert!(m.abs() < band, "node {x:?} case {b}: twin {mask:07b}, f64 {want:07b}, margin {m} N");
                }
            }
        }
        assert!(held > g.len() / 4 && searched > 100, "{held} static nodes, {searched} searches");
    }

    #[test]
    fn parameters_carry_the_reference_evaluators_numbers() {
        let overrides = ["cables.linear_density=0.05"].map(|o| o.parse().unwrap());
        let s = config::load(Source::Default, &overrides).unwrap();
        let p = SaggingParams::new(&s);
        let eval = SagEvaluator::new(&s.robot, &s.motion);
        assert_eq!(p.weight, (0.05 * 9.8) as f32);
        assert_eq!(p.half_weight, 0.5 * p.weight);
        assert_eq!((p.tension_min, p.tension_max), (10.0, 980.0));
        assert_eq!(p.tolerance, (TOLERANCE_REL * 980.0) as f32);
        for b in 0..7 {
            assert_eq!(p.forces[b][..3], [eval.forces[b].x as f32, eval.forces[b].y as f32, eval.forces[b].z as f32]);
        }
        let o = s.grid.origin;
        assert_eq!(p.pulleys[0][..3], [(25.0 - o.x) as f32, (25.0 - o.y) as f32, (15.0 - o.z) as f32]);
        assert_eq!(p.origin_z, o.z as f32);
        let slab = p.for_slab(2 * s.grid.ny as u64 + 3, 1000, 4);
        assert_eq!((slab.first_j, slab.first_k, slab.points, slab.groups_x), (3, 2, 1000, 4));
    }
}

crate::backend::gpu::slab::slab_params!(SaggingParams);
