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
//! end by the regula falsi of the reference's search, not its Newton
//! steps), a fixed stack and a fixed box
//! cap, and its own exp and
//! log ([`exp`], [`ln`]: range reduction and polynomials in +, −, ×, /,
//! comparisons and bit casts only), so that every operation is one WGSL
//! operation that any IEEE f32 implementation rounds alike. The shader is a
//! transliteration of this file, function for function and operation for
//! operation; read them side by side. `tests/gpu_sag.rs` holds a GPU's
//! words against these bit for bit.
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

// ---------------------------------------------------------------------------
// The per-node function, as the shader has it.

/// WGSL `select(a, b, c)`: b where c, else a.
#[inline(always)]
fn select(a: f32, b: f32, c: bool) -> f32 {
    if c { b } else { a }
}

/// b where b < a, else a (the shader's `min_of`).
#[inline(always)]
fn min_of(a: f32, b: f32) -> f32 {
    select(a, b, b < a)
}

/// b where b > a, else a (the shader's `max_of`).
#[inline(always)]
fn max_of(a: f32, b: f32) -> f32 {
    select(a, b, b > a)
}

/// The shader's `mix`: a digest step (wrapping u32 arithmetic as in WGSL,
/// where the rotation is written as two shifts).
#[inline(always)]
fn mix(d: u32, v: u32) -> u32 {
    d.rotate_left(5) ^ v.wrapping_mul(0x9e37_79b1)
}

/// e^x for |x| ≤ 80 (clamped beyond): x = k·ln2 + r, |r| ≤ ln2/2, with
/// ln2 split in a 9-bit head and a tail (k·LN2_HI is exact), e^r by its
/// Taylor polynomial of degree 7 (truncation < 6·10⁻⁹ relative) and 2^k
/// from the exponent bits.
pub fn exp(x: f32) -> f32 {
    let x = min_of(max_of(x, -EXP_ARG_MAX), EXP_ARG_MAX);
    let k = (x * INV_LN2 + 0.5).floor();
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let p = 1.0 + r * (1.0 + r * (0.5 + r * (E3 + r * (E4 + r * (E5 + r * (E6 + r * E7))))));
    let scale = f32::from_bits(((k as i32 + 127) as u32) << 23);
    p * scale
}

/// ln x for a positive normal x: x = 2^e·m with m in [√½, √2), ln m =
/// 2·atanh((m − 1)/(m + 1)) by its series to s⁹ (truncation < 10⁻⁹).
pub fn ln(x: f32) -> f32 {
    let bits = x.to_bits();
    let e = (bits >> 23) as i32 - 127;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let big = m > SQRT2;
    let m = select(m, m * 0.5, big);
    let e = if big { e + 1 } else { e };
    let s = (m - 1.0) / (m + 1.0);
    let z = s * s;
    let poly = s * (2.0 + z * (L3 + z * (L5 + z * (L7 + z * L9))));
    let ef = e as f32;
    ef * LN2_HI + (ef * LN2_LO + poly)
}

/// sinh x / x, its derivative, cosh x and sinh x at x ≥ 0: series below
/// [`SERIES_BELOW`] (no cancellation, and exact down to x → 0), from one
/// [`exp`] above.
#[derive(Debug, Clone, Copy)]
struct Hyperbolic {
    s: f32,
    ds: f32,
    cosh: f32,
    sinh: f32,
}

fn hyperbolic(x: f32) -> Hyperbolic {
    if x < SERIES_BELOW {
        let x2 = x * x;
        let s = 1.0 + x2 * (S1 + x2 * (S2 + x2 * (S3 + x2 * (S4 + x2 * S5))));
        let ds = x * (D1 + x2 * (D2 + x2 * (D3 + x2 * (D4 + x2 * D5))));
        let cosh = 1.0 + x2 * (C1 + x2 * (C2 + x2 * (C3 + x2 * (C4 + x2 * C5))));
        Hyperbolic { s, ds, cosh, sinh: x * s }
    } else {
        let e = exp(x);
        let ei = 1.0 / e;
        let sinh = (e - ei) * 0.5;
        let cosh = (e + ei) * 0.5;
        Hyperbolic { s: sinh / x, ds: (x * cosh - sinh) / (x * x), cosh, sinh }
    }
}

/// One cable at one pose (the shader keeps these in `cab`, one vec4 a
/// field over the four cables).
#[derive(Debug, Clone, Copy, Default)]
struct Cable {
    /// ĥ toward the pulley (zero for a vertical cable).
    dir: [f32; 2],
    span: f32,
    rise: f32,
    rise2: f32,
    /// w·d/2, N: x = half_wd / H.
    half_wd: f32,
    lo: f32,
    hi: f32,
    inflection: f32,
    vertical: bool,
    /// A vertical cable's range of V, N.
    vlo: f32,
    vhi: f32,
    /// V and V′ at lo and at hi (a cable that is not vertical).
    elo: f32,
    ehi: f32,
    slo: f32,
    shi: f32,
}

/// The cable at horizontal tension h: V, V + w·L (the vertical force at
/// the pulley), the tension at the platform, the largest and the lowest.
#[derive(Debug, Clone, Copy)]
struct State {
    vertical: f32,
    top: f32,
    platform: f32,
    highest: f32,
    lowest: f32,
}

/// [`Cable::sloped`]: the state and the slopes the interval searches take.
#[derive(Debug, Clone, Copy)]
struct Sloped {
    s: State,
    pulley: f32,
    dv: f32,
    dtop: f32,
}

impl Sloped {
    /// The largest tension's slope in H: at the pulley where that end's
    /// tension is the larger.
    fn highest_slope(&self, h: f32) -> f32 {
        let s = &self.s;
        select((h + s.vertical * self.dv) / s.platform, (h + s.top * self.dtop) / self.pulley, self.pulley >= s.platform)
    }

    /// The lowest tension's slope in H: 1 where the lowest point is inside
    /// the span (the lowest tension is H), else the lower end's.
    fn lowest_slope(&self, h: f32) -> f32 {
        let s = &self.s;
        let end = select((h + s.top * self.dtop) / self.pulley, (h + s.vertical * self.dv) / s.platform, s.platform <= self.pulley);
        select(end, 1.0, s.vertical <= 0.0 && s.top >= 0.0)
    }

    /// The ground search's function and slope (`Catenary`'s depth): the
    /// lowest point's depth below the platform less `room`, V²/((T_p + H)·w)
    /// where it is inside the span (the depth (T_p − H)/w without its
    /// cancellation) with slope V·(V′ − V/(T_p + H))/(T_p·w), the same
    /// negated where the platform is the lowest point (V > 0); at room = 0,
    /// −V itself.
    fn depth(&self, h: f32, weight: f32, room: f32) -> (f32, f32) {
        let s = &self.s;
        let inside_span = s.vertical <= 0.0 && s.top >= 0.0;
        let depth = (s.vertical * s.vertical) / ((s.platform + h) * weight);
        let slope = (s.vertical * (self.dv - s.vertical / (s.platform + h))) / (s.platform * weight);
        if room > 0.0 {
            if inside_span {
                (depth - room, slope)
            } else if s.vertical > 0.0 {
                (-depth - room, -slope)
            } else {
                (-room, 0.0)
            }
        } else if s.vertical > 0.0 || inside_span {
            (-s.vertical, -self.dv)
        } else {
            (-room, 0.0)
        }
    }
}

impl State {
    /// `Catenary::drop_below_platform`: how far the lowest point lies below
    /// the platform, m, where it is inside the span, (T_p − H)/w written as
    /// V²/((T_p + H)·w) (no cancellation); else 0.
    fn drop(&self, h: f32, weight: f32) -> f32 {
        let inside = self.vertical <= 0.0 && self.top >= 0.0;
        select(0.0, (self.vertical * self.vertical) / ((self.platform + h) * weight), inside)
    }
}

impl Cable {
    #[inline(always)]
    fn x(&self, h: f32) -> f32 {
        min_of(self.half_wd / h, X_MAX)
    }

    /// `Catenary::state` (eqs. S1, S2).
    fn state(&self, hw: f32, h: f32) -> State {
        let x = self.x(h);
        let y = hyperbolic(x);
        let reach = self.span * y.s;
        let length = (self.rise2 + reach * reach).sqrt();
        let a = self.rise * (y.cosh / y.sinh);
        let vertical = hw * (a - length);
        let top = hw * (a + length);
        let h2 = h * h;
        let platform = (h2 + vertical * vertical).sqrt();
        let pulley = (h2 + top * top).sqrt();
        let highest = max_of(platform, pulley);
        let lowest = select(min_of(platform, pulley), h, vertical <= 0.0 && top >= 0.0);
        State { vertical, top, platform, highest, lowest }
    }

    /// `Catenary::state_and_slopes`: the state with the pulley's tension,
    /// V′ (as [`Self::slope`]) and dV_top/dH = h/(d·S²) − x²·d·S·S′/L, for
    /// the interval searches' Newton steps. The state's bits are
    /// [`Self::state`]'s.
    fn sloped(&self, hw: f32, h: f32) -> Sloped {
        let x = self.x(h);
        let y = hyperbolic(x);
        let reach = self.span * y.s;
        let length = (self.rise2 + reach * reach).sqrt();
        let a = self.rise * (y.cosh / y.sinh);
        let vertical = hw * (a - length);
        let top = hw * (a + length);
        let h2 = h * h;
        let platform = (h2 + vertical * vertical).sqrt();
        let pulley = (h2 + top * top).sqrt();
        let highest = max_of(platform, pulley);
        let lowest = select(min_of(platform, pulley), h, vertical <= 0.0 && top >= 0.0);
        let first = self.rise / (reach * y.s);
        let second = (x * x * reach * y.ds) / length;
        let second = select(second, 0.0, second.abs() < TINY);
        Sloped { s: State { vertical, top, platform, highest, lowest }, pulley, dv: first + second, dtop: first - second }
    }

    /// The shader's `least_slope`: a lower bound of V′ on [a, b] from its
    /// ends (`Catenary::least_slope_on` of the reference).
    fn least_slope(&self, a: f32, b: f32) -> f32 {
        let xa = self.x(a);
        let ya = hyperbolic(xa);
        let reach_a = self.span * ya.s;
        let first_a = self.rise / (reach_a * ya.s);
        let xb = self.x(b);
        let yb = hyperbolic(xb);
        let reach_b = self.span * yb.s;
        let length_b = (self.rise2 + reach_b * reach_b).sqrt();
        let first_b = self.rise / (reach_b * yb.s);
        let second_b = (xb * xb * reach_b * yb.ds) / length_b;
        let first = select(first_b, first_a, self.rise > 0.0);
        (first + second_b) - SLOPE_ROUNDING * (first.abs() + second_b.abs())
    }

    fn vertical_force(&self, hw: f32, h: f32) -> f32 {
        self.state(hw, h).vertical
    }

    /// `Catenary::vertical_slope`, as h/(d·S²) + x²·d·S·S′/L (the same
    /// quantity, with no 1/sinh²x to underflow).
    fn slope(&self, h: f32) -> f32 {
        let x = self.x(h);
        let y = hyperbolic(x);
        let reach = self.span * y.s;
        let length = (self.rise2 + reach * reach).sqrt();
        let first = self.rise / (reach * y.s);
        let second = (x * x * reach * y.ds) / length;
        first + select(second, 0.0, second.abs() < TINY)
    }
}

/// The end of {g ≤ 0} in [a, b] where g changes sign once: the smallest
/// such H when `rising` is false (g falls through 0), the largest when it
/// rises; by the Illinois variant of regula falsi, as the f64 reference's
/// `catenary::root`, to [`ROOT_WIDTH`] of H or [`ROOT_STEPS`] steps. An
/// end where g ≤ 0 already is returned as it is. A tension's excess is 0 at
/// one point only, so a point where it is 0 is returned; the ground's is 0
/// over a range (the platform on the ground), and nearly linear in 1/H (a
/// cable's depth is w·d²/(8H) for a level one), so its secant is taken in
/// 1/H.
fn root(mut a: f32, mut b: f32, g: impl Fn(f32) -> f32, rising: bool, limit: RootLimit) -> f32 {
    let ground = limit == RootLimit::Ground;
    let (mut ga, mut gb) = (g(a), g(b));
    if rising {
        std::mem::swap(&mut a, &mut b);
        std::mem::swap(&mut ga, &mut gb);
    }
    if ga <= 0.0 {
        return a;
    }
    if gb > 0.0 {
        return b;
    }
    let mut side = 0;
    for _ in 0..ROOT_STEPS {
        if (b - a).abs() <= ROOT_WIDTH * max_of(a.abs(), b.abs()) {
            break;
        }
        let mut m = if ground {
            let (ua, ub) = (1.0 / a, 1.0 / b);
            1.0 / (ub - gb * (ub - ua) / (gb - ga))
        } else {
            b - gb * (b - a) / (gb - ga)
        };
        if !(m > min_of(a, b) && m < max_of(a, b)) {
            m = 0.5 * (a + b);
        }
        let gm = g(m);
        if !ground && gm == 0.0 {
            // On the boundary itself (a cable whose lowest point is inside
            // the span has its lowest tension exactly H, so t_min − H is 0 at
            // H = t_min): the secant would stay there and only bisect.
            return m;
        }
        if gm > 0.0 {
            a = m;
            ga = gm;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            b = m;
            gb = gm;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
    }
    b
}

/// Which limit a [`root`] finds the end of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RootLimit {
    /// t_max on the largest tension or t_min on the lowest.
    Tension,
    /// The lowest point no lower than the ground.
    Ground,
}

/// Why a cable holds nothing (the probe's failing-cable code).
const FAIL_ABOVE: u32 = 1;
const FAIL_OWN_WEIGHT: u32 = 2;
const FAIL_SLACK: u32 = 3;
const FAIL_GROUND: u32 = 4;

/// The pose: four cables and the dets of the six (k, l) pairs.
struct Pose<'a> {
    p: &'a SaggingParams,
    c: [Cable; 4],
    det: [f32; 6],
    /// Whether `c[i].inflection` has been found.
    inflections: bool,
    /// Each cable's least slope on [lo, hi], once a case needs it.
    least_slopes: Option<[f32; 4]>,
}

/// The six pairs (i, j) of cables held at bounds at a vertex of P, and the
/// other two (k, l) solved from (S3), in `sagging::PAIRS` order.
const PAIRS: [[usize; 4]; 6] = [[0, 1, 2, 3], [0, 2, 1, 3], [0, 3, 1, 2], [1, 2, 0, 3], [1, 3, 0, 2], [2, 3, 0, 1]];

#[derive(Debug, Clone, Copy, Default)]
struct HBox {
    lo: [f32; 4],
    hi: [f32; 4],
}

/// What one search reports for the probe.
#[derive(Debug, Clone, Copy, Default)]
struct SearchStats {
    boxes: u32,
    depth: u32,
    flags: u32,
    digest: u32,
}

impl<'a> Pose<'a> {
    /// `SagPose::new`: each cable's interval, or the code of the first
    /// cable that holds nothing (0: none; the cables after it are not
    /// computed), and the cables' digest.
    fn new(p: &'a SaggingParams, x: [f32; 3]) -> (Pose<'a>, u32, u32) {
        let hw = p.half_weight;
        let mut fail = 0u32;
        let mut digest = 0u32;
        let mut c = [Cable::default(); 4];
        for (i, cable) in c.iter_mut().enumerate() {
            let to = [p.pulleys[i][0] - x[0], p.pulleys[i][1] - x[1], p.pulleys[i][2] - x[2]];
            let span = (to[0] * to[0] + to[1] * to[1]).sqrt();
            let rise = to[2];
            cable.span = span;
            cable.rise = rise;
            cable.rise2 = rise * rise;
            let mut code = 0u32;
            if span < VERTICAL_SPAN {
                // Tension t_p at the platform, t_p + w·h at the pulley.
                let t_min = max_of(p.tension_min, 0.0);
                let top = p.tension_max - p.weight * rise;
                cable.vertical = true;
                cable.vlo = t_min;
                cable.vhi = top;
                if rise <= 0.0 {
                    code = FAIL_ABOVE;
                } else if t_min > top {
                    code = FAIL_OWN_WEIGHT;
                }
            } else {
                let inv = 1.0 / span;
                cable.dir = [to[0] * inv, to[1] * inv];
                cable.half_wd = hw * span;
                // The cable may not dip below the ground (nor below the
                // platform where that stands lower).
                let room = max_of(p.origin_z + x[2], 0.0);
                match Self::interval(cable, p, room) {
                    Ok((lo, hi)) => {
                        // The inflection is found when a branch and bound
                        // needs it ([`Self::find_inflections`]).
                        cable.lo = lo;
                        cable.hi = hi;
                        cable.elo = cable.vertical_force(hw, lo);
                        cable.ehi = cable.vertical_force(hw, hi);
                        cable.slo = cable.slope(lo);
                        cable.shi = cable.slope(hi);
                    }
                    Err(why) => code = why,
                }
            }
            for v in [cable.lo, cable.hi, cable.vlo, cable.vhi] {
                digest = mix(digest, v.to_bits());
            }
            if code != 0 {
                // The pose holds nothing: the other cables are not needed.
                fail = code | ((i as u32) << 4);
                break;
            }
        }
        digest = mix(digest, fail);
        let det = PAIRS.map(|[_, _, k, l]| c[k].dir[0] * c[l].dir[1] - c[k].dir[1] * c[l].dir[0]);
        (Pose { p, c, det, inflections: false, least_slopes: None }, fail, digest)
    }

    /// Each catenary cable's inflection, once per pose, before its first
    /// branch and bound (into the cases' digest).
    fn find_inflections(&mut self, stats: &mut SearchStats) {
        if self.inflections {
            return;
        }
        self.inflections = true;
        for c in self.c.iter_mut().filter(|c| !c.vertical) {
            c.inflection = Self::inflection(c, c.lo, c.hi);
            stats.digest = mix(stats.digest, c.inflection.to_bits());
        }
    }

    /// `Catenary::admissible` in f32, by the same searches
    /// (`physics::roots` at f32): the upper end by Newton's method from
    /// above, from the straight cable's estimate; the t_min root below it;
    /// the ground floor above that where the cable still dips too low
    /// there (steps in 1/H, from the parabola's estimate); the slack root
    /// of t_max where the largest tension exceeds it at that point. [lo, hi]
    /// with the lowest point at most `room` below the platform, or the
    /// failure code; where the upper end is not found that way, by search
    /// ([`Self::interval_by_search`]).
    fn interval(c: &Cable, p: &SaggingParams, room: f32) -> Result<(f32, f32), u32> {
        use crate::physics::roots::{NewtonBracketed, NewtonFromAbove};
        let (hw, weight) = (p.half_weight, p.weight);
        let (t_min, t_max) = (p.tension_min, p.tension_max);
        let floor = c.half_wd / X_MAX;
        let chord = (c.span * c.span + c.rise2).sqrt();
        // The straight cable's H at t_max, less half the weight of its rise.
        let start = min_of(max_of((t_max - hw * c.rise.abs()) * c.span / chord, 2.0 * floor), t_max);
        let upper = NewtonFromAbove::new(floor, t_max, start).run(|h| {
            let e = c.sloped(hw, h);
            (e.s.highest - t_max, e.highest_slope(h))
        });
        let Some(hi) = upper else { return Self::interval_by_search(c, p, room) };
        let at_hi = c.state(hw, hi);
        if t_min - at_hi.lowest > 0.0 {
            return Err(FAIL_SLACK);
        }
        if at_hi.drop(hi, weight) - room > 0.0 {
            return Err(FAIL_GROUND);
        }
        let t_lo = if t_min <= 0.0 {
            floor
        } else {
            let start = min_of(max_of(t_min * c.span / chord, floor), hi);
            NewtonBracketed::new(hi, floor, start, false).run(|h| {
                let e = c.sloped(hw, h);
                (t_min - e.s.lowest, -e.lowest_slope(h))
            })
        };
        let mut lo = t_lo;
        if c.state(hw, t_lo).drop(t_lo, weight) - room > 0.0 {
            // The parabola's estimate of the floor: H = w·d²/(2·(√(room + h) + √room)²).
            let root_sum = max_of(room + c.rise, 0.0).sqrt() + room.sqrt();
            let estimate = (weight * c.span * c.span) / (2.0 * (root_sum * root_sum));
            let start = select(t_lo, min_of(max_of(estimate, t_lo), hi), estimate.is_finite());
            lo = NewtonBracketed::new(hi, t_lo, start, room > 0.0).run(|h| c.sloped(hw, h).depth(h, weight, room));
        }
        if c.state(hw, lo).highest > t_max {
            // The slack root of the largest tension lies between the two.
            lo = root(lo, hi, |h| c.state(hw, h).highest - t_max, false, RootLimit::Tension);
        }
        Ok((lo, hi))
    }

    /// `Catenary::horizontal_interval_by_search` in f32, then
    /// `Catenary::clearance_floor`: [lo, hi] with the lowest point at most
    /// `room` below the platform, or the failure code.
    fn interval_by_search(c: &Cable, p: &SaggingParams, room: f32) -> Result<(f32, f32), u32> {
        let hw = p.half_weight;
        let t_max = p.tension_max;
        let floor = c.half_wd / X_MAX;
        let highest = |h: f32| c.state(hw, h).highest;
        // Golden-section search for the least largest tension, in ln H,
        // until one H is within t_max.
        let mut a = ln(floor);
        let mut b = ln(max_of(t_max, 2.0 * floor));
        let mut lc = b - GOLDEN * (b - a);
        let mut ld = a + GOLDEN * (b - a);
        let mut fc = highest(exp(lc));
        let mut fd = highest(exp(ld));
        for _ in 0..GOLDEN_STEPS {
            // Any H within t_max separates the two roots.
            if min_of(fc, fd) <= t_max {
                break;
            }
            let left = fc < fd;
            if left {
                b = ld;
                ld = lc;
                fd = fc;
            } else {
                a = lc;
                lc = ld;
                fc = fd;
            }
            let q = select(a + GOLDEN * (b - a), b - GOLDEN * (b - a), left);
            let fq = highest(exp(q));
            if left {
                lc = q;
                fc = fq;
            } else {
                ld = q;
                fd = fq;
            }
        }
        let best_left = fc < fd;
        let h_best = exp(select(ld, lc, best_left));
        let t_best = select(fd, fc, best_left);
        if t_best > t_max {
            return Err(FAIL_OWN_WEIGHT);
        }
        // The upper end first, then the t_min root below it, and the slack
        // root of the largest tension only where t_min's lies beyond it (the
        // reference's order: the slack side is steep and seldom binds).
        let over = |h: f32| highest(h) - t_max;
        let hi_t = root(h_best, t_max, over, true, RootLimit::Tension);
        let t_min = p.tension_min;
        let lowest = |h: f32| c.state(hw, h).lowest;
        if lowest(hi_t) < t_min {
            return Err(FAIL_SLACK);
        }
        let mut lo = root(floor, hi_t, |h| t_min - lowest(h), false, RootLimit::Tension);
        if highest(lo) > t_max {
            lo = root(lo, h_best, over, false, RootLimit::Tension);
        }
        // The lowest point's drop below the platform decreases with H.
        let below = |h: f32| c.state(hw, h).drop(h, p.weight) - room;
        if below(hi_t) > 0.0 {
            return Err(FAIL_GROUND);
        }
        Ok((root(lo, hi_t, below, false, RootLimit::Ground), hi_t))
    }

    /// `Catenary::inflection` in f32: the minimum of V′ on [lo, hi].
    fn inflection(c: &Cable, lo: f32, hi: f32) -> f32 {
        if hi <= lo {
            return lo;
        }
        // Brent's method for the minimum of V′, as `Catenary::inflection`.
        let m = crate::physics::minimum::brent_minimum(|h| c.slope(h), lo, hi, BRENT_TOL, TINY, INFLECTION_STEPS as usize);
        if m - lo <= NARROW * hi {
            lo
        } else if hi - m <= NARROW * hi {
            hi
        } else {
            m
        }
    }

    /// sign·V_i at h (a vertical cable: its extreme in that direction).
    #[inline]
    fn signed_value(&self, i: usize, h: f32, sign: f32) -> f32 {
        let c = &self.c[i];
        if c.vertical {
            select(-c.vlo, c.vhi, sign > 0.0)
        } else {
            sign * c.vertical_force(self.p.half_weight, h)
        }
    }

    /// `SagCable::bound`: the linear upper bound s·H + k of sign·V_i on
    /// [a, b] (one side of the inflection): the tangent at the middle on a
    /// concave side, the chord on a convex one; a point for a narrow side.
    fn bound(&self, i: usize, a: f32, b: f32, sign: f32) -> (f32, f32) {
        let c = &self.c[i];
        let hw = self.p.half_weight;
        if c.vertical {
            return (0.0, self.signed_value(i, 0.0, sign));
        }
        if b - a <= NARROW * b {
            return (0.0, sign * c.vertical_force(hw, b));
        }
        let concave = b <= c.inflection;
        if concave == (sign > 0.0) {
            let m = 0.5 * (a + b);
            let s = sign * c.slope(m);
            (s, sign * c.vertical_force(hw, m) - s * m)
        } else {
            let va = c.vertical_force(hw, a);
            let vb = c.vertical_force(hw, b);
            let s = sign * (vb - va) / (b - a);
            (s, sign * va - s * a)
        }
    }

    /// Each vertex of P ∩ `b` (`SagPose::vertices`): two cables at bounds,
    /// the other two from (S3), clamped onto the box within the slack.
    fn vertices(&self, b: &HBox, fxy: [f32; 2], mut visit: impl FnMut(&[f32; 4])) {
        let slack = self.p.slack;
        for (pair, &[i, j, k, l]) in PAIRS.iter().enumerate() {
            let det = self.det[pair];
            if det.abs() < PARALLEL {
                continue;
            }
            let (di, dj, dk, dl) = (self.c[i].dir, self.c[j].dir, self.c[k].dir, self.c[l].dir);
            for corner in 0..4u32 {
                let upper_i = corner & 1 != 0;
                let upper_j = corner & 2 != 0;
                if upper_i && b.lo[i] == b.hi[i] || upper_j && b.lo[j] == b.hi[j] {
                    continue;
                }
                let hi_i = select(b.lo[i], b.hi[i], upper_i);
                let hi_j = select(b.lo[j], b.hi[j], upper_j);
                let rx = (fxy[0] - hi_i * di[0]) - hi_j * dj[0];
                let ry = (fxy[1] - hi_i * di[1]) - hi_j * dj[1];
                let hk = (rx * dl[1] - ry * dl[0]) / det;
                let hl = (dk[0] * ry - dk[1] * rx) / det;
                if hk < b.lo[k] - slack || hk > b.hi[k] + slack || hl < b.lo[l] - slack || hl > b.hi[l] + slack {
                    continue;
                }
                let mut h = [0.0; 4];
                h[i] = hi_i;
                h[j] = hi_j;
                h[k] = min_of(max_of(hk, b.lo[k]), b.hi[k]);
                h[l] = min_of(max_of(hl, b.lo[l]), b.hi[l]);
                visit(&h);
            }
        }
    }

    /// The largest value of Σ (s_i·H_i + k_i) over the vertices of P ∩ `b`,
    /// and its vertex (the first of equal values); `None` when the box
    /// misses P (`SagPose::bound_over`).
    fn best_vertex(&self, b: &HBox, fxy: [f32; 2], lines: &[(f32, f32); 4]) -> Option<(f32, [f32; 4])> {
        let mut best: Option<(f32, [f32; 4])> = None;
        self.vertices(b, fxy, |h| {
            let mut v = lines[0].0 * h[0] + lines[0].1;
            for (n, line) in lines.iter().enumerate().skip(1) {
                v += line.0 * h[n] + line.1;
            }
            if best.is_none_or(|(bv, _)| v > bv) {
                best = Some((v, *h));
            }
        });
        best
    }

    /// `SagPose::search` with a target: is sign·g ≥ target somewhere on P
    /// (within τ)? Depth-first over boxes on a stack of [`STACK`], at most
    /// [`MAX_BOXES`] of them.
    fn search(&self, full: &HBox, fxy: [f32; 2], sign: f32, target: f32, stats: &mut SearchStats) -> bool {
        let tol = self.p.tolerance;
        let mut stack = [HBox::default(); STACK];
        stack[0] = *full;
        let mut sp = 1usize;
        let mut visited = 0u32;
        let held = |stats: &mut SearchStats, visited: u32, why: u32, value: f32| {
            stats.boxes += visited;
            stats.flags |= why;
            stats.digest = mix(mix(stats.digest, value.to_bits()), visited);
            true
        };
        while sp > 0 {
            if visited >= MAX_BOXES {
                return held(stats, visited, 0x100, 0.0);
            }
            sp -= 1;
            let b = stack[sp];
            visited += 1;
            // A cable straddling its inflection: split there first.
            let straddle = (0..4).find(|&i| {
                let c = &self.c[i];
                !c.vertical && b.lo[i] < c.inflection && c.inflection < b.hi[i]
            });
            if let Some(i) = straddle {
                if sp + 2 > STACK {
                    return held(stats, visited, 0x200, 0.0);
                }
                let (mut left, mut right) = (b, b);
                left.hi[i] = self.c[i].inflection;
                right.lo[i] = self.c[i].inflection;
                stack[sp] = right;
                stack[sp + 1] = left;
                sp += 2;
                stats.depth = stats.depth.max(sp as u32);
                continue;
            }
            let lines: [(f32, f32); 4] = std::array::from_fn(|i| self.bound(i, b.lo[i], b.hi[i], sign));
            let Some((upper, h)) = self.best_vertex(&b, fxy, &lines) else { continue };
            // sign·V_i at the vertex, and their sum (`signed_sum`).
            let vals: [f32; 4] = std::array::from_fn(|i| self.signed_value(i, h[i], sign));
            let value = ((vals[0] + vals[1]) + vals[2]) + vals[3];
            if value >= target {
                return held(stats, visited, 0, value);
            }
            if upper < target {
                continue;
            }
            if upper - value <= tol {
                return held(stats, visited, 0, upper);
            }
            // Split the cable whose bound is loosest at the vertex (the
            // last of equal gaps, as `max_by` takes).
            let mut split = 4usize;
            let mut widest = 0.0f32;
            for (i, line) in lines.iter().enumerate() {
                let c = &self.c[i];
                if c.vertical || b.hi[i] - b.lo[i] <= NARROW * b.hi[i] {
                    continue;
                }
                let gap = (line.0 * h[i] + line.1) - vals[i];
                if split == 4 || gap >= widest {
                    split = i;
                    widest = gap;
                }
            }
            if split == 4 {
                return held(stats, visited, 0x400, upper);
            }
            if sp + 2 > STACK {
                return held(stats, visited, 0x200, upper);
            }
            let i = split;
            let mid = 0.5 * (b.lo[i] + b.hi[i]);
            let (mut left, mut right) = (b, b);
            left.hi[i] = mid;
            right.lo[i] = mid;
            // The half holding the vertex first.
            if h[i] <= mid {
                stack[sp] = right;
                stack[sp + 1] = left;
            } else {
                stack[sp] = left;
                stack[sp + 1] = right;
            }
            sp += 2;
            stats.depth = stats.depth.max(sp as u32);
        }
        stats.boxes += visited;
        stats.digest = mix(stats.digest, visited);
        false
    }

    /// `SagPose::holds`: the vertex extremes of Σ V on P, then the branch
    /// and bound for each side they do not settle.
    /// The shader's `end_bounds`: (lower, upper) bounds of V_i(h) from its
    /// interval's ends (`SagCable::value_bounds` of the f64 reference).
    fn end_bounds(&self, i: usize, h: f32) -> (f32, f32) {
        let c = &self.c[i];
        crate::physics::sagging::end_bounds(h, [c.lo, c.hi], [c.elo, c.ehi], [c.slo, c.shi])
    }

    /// The shader's `decide_by_ends`: held, not held or open (`None`) from
    /// the cables' ends alone, as the f64 reference's `end_sums` and
    /// value bounds decide before any V at a vertex, with half of τ to spare
    /// for a held.
    fn decide_by_ends(&self, fxy: [f32; 2], fz: f32, stats: &mut SearchStats) -> Option<bool> {
        let mut rising = true;
        let (mut end_top, mut end_bottom) = (0.0f32, 0.0f32);
        for c in &self.c {
            if c.vertical {
                end_top += c.vhi;
                end_bottom += c.vlo;
            } else {
                rising = rising && c.rise >= 0.0;
                end_top += c.ehi;
                end_bottom += c.elo;
            }
        }
        if rising && (fz > end_top || fz < end_bottom) {
            stats.digest = mix(stats.digest, 0xffff_fffe);
            return Some(false);
        }
        let full = HBox { lo: self.c.map(|c| c.lo), hi: self.c.map(|c| c.hi) };
        let mut top: Option<f32> = None;
        let mut bottom: Option<f32> = None;
        self.vertices(&full, fxy, |h| {
            let (mut up, mut down) = (0.0f32, 0.0f32);
            for (i, (c, &hi)) in self.c.iter().zip(h).enumerate() {
                if c.vertical {
                    up += c.vhi;
                    down += c.vlo;
                } else {
                    let b = self.end_bounds(i, hi);
                    up += b.0;
                    down += b.1;
                }
            }
            if top.is_none_or(|t| up > t) {
                top = Some(up);
            }
            if bottom.is_none_or(|t| down < t) {
                bottom = Some(down);
            }
        });
        let (Some(top), Some(bottom)) = (top, bottom) else {
            stats.digest = mix(stats.digest, 0xffff_ffff);
            return Some(false);
        };
        let margin = 0.5 * self.p.tolerance;
        if top >= fz + margin && bottom <= fz - margin {
            stats.digest = mix(mix(stats.digest, top.to_bits()), bottom.to_bits());
            return Some(true);
        }
        None
    }

    /// The shader's `beyond_slope_bound`: is f_z beyond what Σ V can reach
    /// on P (above its top where `up`, else below its bottom) by the least
    /// slopes' linear bounds, by half of τ (`beyond_the_slope_bound` of the
    /// reference)?
    fn beyond_slope_bound(&mut self, fxy: [f32; 2], fz: f32, up: bool) -> bool {
        let slopes = *self.least_slopes.get_or_insert_with(|| self.c.map(|c| if c.vertical { 0.0 } else { c.least_slope(c.lo, c.hi) }));
        let mut base = 0.0f32;
        for (c, s) in self.c.iter().zip(slopes) {
            base += if c.vertical { select(c.vlo, c.vhi, up) } else { select(c.elo - s * c.lo, c.ehi - s * c.hi, up) };
        }
        let full = HBox { lo: self.c.map(|c| c.lo), hi: self.c.map(|c| c.hi) };
        let mut best: Option<f32> = None;
        self.vertices(&full, fxy, |h| {
            let mut lin = 0.0f32;
            for (s, hi) in slopes.iter().zip(h) {
                lin += s * hi;
            }
            if best.is_none_or(|b| if up { lin > b } else { lin < b }) {
                best = Some(lin);
            }
        });
        let Some(best) = best else { return false };
        let margin = 0.5 * self.p.tolerance;
        if up { base + best + margin < fz } else { base + best - margin > fz }
    }

    fn holds(&mut self, f: [f32; 4], stats: &mut SearchStats) -> bool {
        let fxy = [f[0], f[1]];
        let fz = f[2];
        if let Some(held) = self.decide_by_ends(fxy, fz, stats) {
            return held;
        }
        let full = HBox { lo: self.c.map(|c| c.lo), hi: self.c.map(|c| c.hi) };
        // At the vertices of P: Σ V with vertical cables at the top of
        // their range and at its bottom (`signed_sum` of sign 1 and −1: the
        // same sums, since rounding is symmetric in sign).
        let hw = self.p.half_weight;
        let mut top: Option<f32> = None;
        let mut bottom: Option<f32> = None;
        self.vertices(&full, fxy, |h| {
            let v: [f32; 4] = std::array::from_fn(|i| {
                let c = &self.c[i];
                if c.vertical { 0.0 } else { c.vertical_force(hw, h[i]) }
            });
            let at = |i: usize, up: bool| {
                let c = &self.c[i];
                if c.vertical { select(c.vlo, c.vhi, up) } else { v[i] }
            };
            let mut up = at(0, true);
            let mut down = at(0, false);
            for i in 1..4 {
                up += at(i, true);
                down += at(i, false);
            }
            if top.is_none_or(|t| up > t) {
                top = Some(up);
            }
            if bottom.is_none_or(|t| down < t) {
                bottom = Some(down);
            }
        });
        let (Some(top), Some(bottom)) = (top, bottom) else {
            stats.digest = mix(stats.digest, 0xffff_ffff);
            return false;
        };
        stats.digest = mix(mix(stats.digest, top.to_bits()), bottom.to_bits());
        if !(top >= fz) {
            if self.beyond_slope_bound(fxy, fz, true) {
                stats.digest = mix(stats.digest, 0xffff_fffd);
                return false;
            }
            stats.flags += 1 << 16;
            self.find_inflections(stats);
            if !self.search(&full, fxy, 1.0, fz, stats) {
                return false;
            }
        }
        if !(bottom <= fz) {
            if self.beyond_slope_bound(fxy, fz, false) {
                stats.digest = mix(stats.digest, 0xffff_fffd);
                return false;
            }
            stats.flags += 1 << 16;
            self.find_inflections(stats);
            if !self.search(&full, fxy, -1.0, -fz, stats) {
                return false;
            }
        }
        true
    }
}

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
