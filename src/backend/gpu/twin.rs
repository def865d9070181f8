//! The shader's inputs, and its CPU twin.
//!
//! [`FeasibilityParams`] is the uniform block of `shaders/feasibility.wgsl`
//! (binding 0), built from the same [`PoseEvaluator`] (robot, tension limits,
//! load-case forces) and [`Grid`](crate::geometry::Grid) the CPU backend uses, so the two cannot
//! disagree on what they compute; [`set_buffer`] is binding 5 and
//! [`Overrides`] the pipeline's override constants.
//!
//! [`dispatch`] is the shader on the CPU: it takes what the shader gets (the
//! parameter block, the set buffer, the override constants, the workgroup
//! counts) and writes what it writes into the same [`SlabBuffers`] (bindings
//! 1–4), with the same workgroup → node arithmetic (the f32 `divmod`), the
//! same guards and the same packing of four masks a word. Each node's
//! numbers come from the generic physics (`physics::structure`,
//! `physics::zonotope`, `physics::capability`) at `f32`, which the shader
//! transliterates operation for operation. `tests/gpu.rs` holds a GPU's
//! buffers against it bit for bit; the unit tests of
//! [`super::feasibility`] cut grids into slabs on the CPU with it.

use super::mask_pipeline::PipelineConstants;
use bytemuck::{Pod, Zeroable};
use rayon::prelude::*;

use crate::config::Scenario;
use crate::load::{ISOTROPIC_BIT, LoadCase};
use crate::physics::pose::{FourCableEvaluator, set_offsets};
use crate::physics::zonotope::PAIR_EPS_SQ;
use crate::physics::{RANK_EPS, Real, V3};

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
    /// The wind force F_w, N, in any horizontal direction (0: no wind, and
    /// the shader skips the erosion of its slabs).
    pub wind_force: f32,
    pub _pad: u32,
}

// WGSL rounds a uniform struct up to 16 bytes; the Rust side must match.
const _: () = assert!(std::mem::size_of::<FeasibilityParams>().is_multiple_of(16));

/// The evaluator with pulleys expressed relative to the grid origin: the
/// platform's position is then `index · spacing`, small numbers that f32
/// holds exactly for dyadic spacings, and cable vectors lose nothing to the
/// rig's absolute coordinates.
/// `None` unless the rig has four pulleys.
pub fn relative_evaluator(scenario: &Scenario) -> Option<FourCableEvaluator> {
    let mut eval = FourCableEvaluator::new(&scenario.robot, &scenario.motion)?;
    let o = V3::from(scenario.grid.origin);
    eval.pulleys = eval.pulleys.map(|b| b - o);
    Some(eval)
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
    /// with `set_points` offsets in the set buffer ([`set_offsets_f32`]);
    /// `None` unless the rig has four pulleys.
    pub fn new(scenario: &Scenario, set_points: usize) -> Option<Self> {
        let eval = relative_evaluator(scenario)?;
        let v4 = |v: V3<f64>, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
        Some(FeasibilityParams {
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
            wind_force: eval.wind as f32,
            _pad: 0,
        })
    }
}

/// The acceleration set's offset forces m·Ẍ_j as the shader reads them
/// (f32, xyz; w unused).
pub fn set_offsets_f32(scenario: &Scenario) -> Vec<V3<f32>> {
    set_offsets(&scenario.robot, &scenario.motion).into_iter().map(V3::<f32>::from).collect()
}

/// The shader's binding 5: the offset forces ([`set_offsets_f32`]) as
/// `vec4<f32>` (w = 0), or one zero vector for a scenario without a set
/// (no empty buffer can be bound; the shader reads it only under WRITE_SET).
pub fn set_buffer(offsets: &[V3<f32>]) -> Vec<[f32; 4]> {
    let mut data: Vec<[f32; 4]> = offsets.iter().map(|o| [o.x, o.y, o.z, 0.0]).collect();
    if data.is_empty() {
        data.push([0.0; 4]);
    }
    data
}

/// Invocations per workgroup (`@workgroup_size(256)`).
pub const WORKGROUP: u32 = 256;
/// Packed mask words per workgroup, written by its first quarter.
pub const PACKED_WORDS: u32 = WORKGROUP / 4;

/// The shader's override constants: which outputs a pipeline writes (each
/// combination is its own pipeline; what is off is compiled away).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Overrides {
    /// WRITE_MARGIN: the dynamic margin into `margins`.
    pub margin: bool,
    /// ISOTROPIC: bit 7 of each mask.
    pub isotropic: bool,
    /// WRITE_CAPABILITY: the static margin into `capability`, its limit
    /// code into bits 0–7 of `aux`.
    pub capability: bool,
    /// WRITE_SET: bit 8 of `aux`.
    pub set: bool,
}

impl PipelineConstants for Overrides {
    fn constants(&self) -> Vec<(&'static str, f64)> {
        let flag = |on: bool| if on { 1.0 } else { 0.0 };
        vec![
            ("WRITE_MARGIN", flag(self.margin)),
            ("ISOTROPIC", flag(self.isotropic)),
            ("WRITE_CAPABILITY", flag(self.capability)),
            ("WRITE_SET", flag(self.set)),
        ]
    }
}

impl Overrides {
    /// Whether `aux` is written.
    pub fn aux(&self) -> bool {
        self.capability || self.set
    }

    /// Whether any 4-byte-per-node buffer is written.
    pub fn wide(&self) -> bool {
        self.margin || self.aux()
    }
}

/// The shader's read_write storage buffers, bindings 1–4, as `u32`/`f32`
/// words. Node `n` of a slab is byte `n % 4` (little-endian) of
/// `masks[n / 4]` and word `n` of each other buffer. (`==` compares the
/// floats by value; bit-for-bit comparisons use `to_bits`.)
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SlabBuffers {
    /// Binding 1: the masks, four nodes a word.
    pub masks: Vec<u32>,
    /// Binding 2: the dynamic capacity margin, N (WRITE_MARGIN).
    pub margins: Vec<f32>,
    /// Binding 3: the static capacity margin, N (WRITE_CAPABILITY).
    pub capability: Vec<f32>,
    /// Binding 4: limit code (bits 0–7, WRITE_CAPABILITY) and set bit (bit 8,
    /// WRITE_SET).
    pub aux: Vec<u32>,
}

impl SlabBuffers {
    /// Words of each binding for slabs of up to `slab_points` nodes, as the
    /// host allocates them: the masks in whole words, a word a node for each
    /// output that is on, and a 16-byte placeholder for each that is off.
    pub fn binding_words(slab_points: u64, overrides: Overrides) -> [u64; 4] {
        let wide = |on: bool| if on { slab_points } else { 4 };
        [slab_points.div_ceil(4), wide(overrides.margin), wide(overrides.capability), wide(overrides.aux())]
    }

    /// Zeroed bindings for slabs of up to `slab_points` nodes
    /// ([`Self::binding_words`]).
    pub fn bound(slab_points: u64, overrides: Overrides) -> Self {
        let [m, d, c, a] = Self::binding_words(slab_points, overrides).map(|w| w as usize);
        SlabBuffers { masks: vec![0; m], margins: vec![0.0; d], capability: vec![0.0; c], aux: vec![0; a] }
    }

    /// What the host copies out after a slab of `points` nodes: the first
    /// ⌈points/4⌉ mask words and the first `points` words of each output that
    /// is on (those that are off stay empty).
    pub fn readback(mut self, points: u64, overrides: Overrides) -> Self {
        let n = points as usize;
        let keep = |on: bool| if on { n } else { 0 };
        self.masks.truncate(n.div_ceil(4));
        self.margins.truncate(keep(overrides.margin));
        self.capability.truncate(keep(overrides.capability));
        self.aux.truncate(keep(overrides.aux()));
        self
    }

    /// The mask byte of node `n`.
    #[inline]
    pub fn mask(&self, n: usize) -> u8 {
        self.masks[n / 4].to_le_bytes()[n % 4]
    }
}

/// The shader's `NodeResult`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct NodeResult {
    mask: u32,
    dynamic_margin: f32,
    static_margin: f32,
    aux: u32,
}

/// The shader's `divmod`: (n / d, n % d) from an f32 quotient corrected by
/// one either way, in i32 with WGSL's wrapping arithmetic. `as i32` from f32
/// truncates like WGSL's `i32(f32)` (both saturate out of range).
#[inline(always)]
pub fn divmod(n: u32, d: u32, inv_d: f32) -> (u32, u32) {
    let (ni, di) = (n as i32, d as i32);
    let mut q = (ni as f32 * inv_d) as i32;
    let mut r = ni.wrapping_sub(q.wrapping_mul(di));
    // Each `select` reads the values before it, as in the shader.
    let negative = r < 0;
    q = if negative { q.wrapping_sub(1) } else { q };
    r = if negative { r.wrapping_add(di) } else { r };
    let over = r >= di;
    q = if over { q.wrapping_add(1) } else { q };
    r = if over { r.wrapping_sub(di) } else { r };
    (q as u32, r as u32)
}

/// One invocation of the shader, before its stores: the generic physics at
/// f32 on exactly the parameter block's numbers.
struct Kernel<'a> {
    params: &'a FeasibilityParams,
    overrides: Overrides,
    /// Pulleys, tension limits, f_0 and m·a of `params`, widened to f64
    /// (exactly: the f32 physics rounds them back to the same f32).
    eval: FourCableEvaluator,
    /// The first `set_count` offsets of binding 5 (at least one: the shader
    /// reads `set_offsets[0]` whatever the count).
    offsets: Vec<V3<f32>>,
    /// Index into the physics' bit-ordered load-case arrays of the static
    /// case and of (+a·e_axis, −a·e_axis) per axis.
    static_case: usize,
    axis_cases: [[usize; 2]; 3],
}

impl<'a> Kernel<'a> {
    fn new(params: &'a FeasibilityParams, set_offsets: &[[f32; 4]], overrides: Overrides) -> Self {
        // The physics has these thresholds built in; the twin cannot honour others.
        assert!(
            params.rank_eps == RANK_EPS as f32 && params.pair_eps_sq == PAIR_EPS_SQ as f32,
            "the twin's physics has RANK_EPS and PAIR_EPS_SQ built in; these parameters carry {} and {}",
            params.rank_eps,
            params.pair_eps_sq
        );
        let v3 = |v: [f32; 4]| V3::new(v[0] as f64, v[1] as f64, v[2] as f64);
        let f0 = v3(params.static_force);
        let inertial = params.static_force[3] as f64;
        // The f32 paths below read only f_0 and m·a (`load_case_projections`
        // shifts f_0 by ±m·a per axis); the other cases' forces are filled in
        // for completeness.
        let forces = LoadCase::ALL.map(|c| {
            let (axis, sign) = c.axis_sign();
            let mut e = [0.0; 3];
            e[axis] = sign * inertial;
            f0 + V3::new(e[0], e[1], e[2])
        });
        let eval = FourCableEvaluator {
            pulleys: params.pulleys.map(v3),
            tension_min: params.tension_min as f64,
            tension_max: params.tension_max as f64,
            cable_limits: None,
            forces,
            inertial,
            wind: params.wind_force as f64,
        };
        let count = params.set_count.max(1) as usize;
        let offsets = if overrides.set { set_offsets[..count].iter().map(|o| V3::new(o[0], o[1], o[2])).collect() } else { Vec::new() };
        Kernel {
            params,
            overrides,
            eval,
            offsets,
            static_case: bit_of(0, 0.0) as usize,
            axis_cases: [0, 1, 2].map(|axis| [bit_of(axis, 1.0) as usize, bit_of(axis, -1.0) as usize]),
        }
    }

    /// The shader's `evaluate(local)`.
    #[inline]
    fn evaluate(&self, local: u32) -> NodeResult {
        let p = self.params;
        let o = self.overrides;
        let (row, i) = divmod(local, p.nx, p.inv_nx);
        let (dk, j) = divmod(p.first_j.wrapping_add(row), p.ny, p.inv_ny);
        let k = p.first_k.wrapping_add(dk);
        let x = V3::new(i as f32 * p.spacing, j as f32 * p.spacing, k as f32 * p.spacing);

        // WGSL shifts by the amount modulo 32, like `wrapping_shl`.
        let ok = self.eval.feasibility_by_facets::<f32>(x);
        let mut mask = (ok[self.static_case] as u32).wrapping_shl(p.static_bit[0]);
        for (axis, [plus, minus]) in self.axis_cases.iter().enumerate() {
            mask |= (ok[*plus] as u32).wrapping_shl(p.axis_bits[axis][0]) | (ok[*minus] as u32).wrapping_shl(p.axis_bits[axis][1]);
        }
        let mut r = NodeResult { mask, dynamic_margin: f32::INFINITY, static_margin: f32::NEG_INFINITY, aux: 0 };
        if o.isotropic || o.capability || o.set {
            let b = self.eval.beyond::<f32>(x, &self.offsets);
            if o.isotropic || o.capability {
                r.static_margin = b.capability.margin;
                r.aux = b.capability.code as u32;
                if o.isotropic && b.isotropic {
                    r.mask |= ISOTROPIC_BIT as u32;
                }
            }
            if o.set {
                r.aux |= (b.in_set as u32) << 8;
            }
        }
        if o.margin {
            // The shader's order: +x, −x, +y, −y, +z, −z.
            let m = self.eval.margins::<f32>(x);
            for [plus, minus] in self.axis_cases {
                r.dynamic_margin = r.dynamic_margin.min_of(m[plus]);
                r.dynamic_margin = r.dynamic_margin.min_of(m[minus]);
            }
        }
        r
    }
}

/// The workgroup → node arithmetic and mask packing every shader here
/// shares, on the CPU: workgroup (x, y) of `dispatch_workgroups(workgroups[0],
/// workgroups[1], 1)` is group y·groups_x + x and invocation `lid` of it
/// node local = group·256 + lid of the slab; invocations with local <
/// points evaluate their node (`evaluate(local)`: its mask and the rest of
/// its result, workgroups in parallel as on a GPU) and `store` the rest into
/// the other bindings; after the barrier the first 64 invocations pack four
/// node masks a word (0 past the slab) into the words of `masks` below
/// ⌈points/4⌉. A store outside a buffer panics (on a GPU it would be clamped
/// or dropped).
pub fn dispatch_workgroups<R: Send>(
    groups_x: u32,
    points: u32,
    workgroups: [u32; 2],
    evaluate: impl Fn(u32) -> (u32, R) + Sync,
    mut store: impl FnMut(u32, R),
    masks: &mut [u32],
) {
    let groups: Vec<u32> = (0..workgroups[1]).flat_map(|y| (0..workgroups[0]).map(move |x| y.wrapping_mul(groups_x).wrapping_add(x))).collect();
    // Up to the barrier, every workgroup on its own.
    type Evaluated<R> = (u32, [u32; WORKGROUP as usize], Vec<(u32, R)>);
    let evaluated: Vec<Evaluated<R>> = groups
        .par_iter()
        .map(|&group| {
            let mut node_masks = [0u32; WORKGROUP as usize];
            let mut results = Vec::new();
            for lid in 0..WORKGROUP {
                let local = group.wrapping_mul(WORKGROUP).wrapping_add(lid);
                if local < points {
                    let (mask, r) = evaluate(local);
                    node_masks[lid as usize] = mask;
                    results.push((local, r));
                }
            }
            (group, node_masks, results)
        })
        .collect();
    for (group, node_masks, results) in evaluated {
        for (local, r) in results {
            store(local, r);
        }
        for lid in 0..PACKED_WORDS {
            let word = group.wrapping_mul(PACKED_WORDS).wrapping_add(lid);
            if word.wrapping_mul(4) < points {
                let m = &node_masks[(lid * 4) as usize..][..4];
                masks[word as usize] = m[0] | (m[1] << 8) | (m[2] << 16) | (m[3] << 24);
            }
        }
    }
}

/// The CPU twin of one `dispatch_workgroups(workgroups[0], workgroups[1], 1)`
/// of `shaders/feasibility.wgsl`, specialised by `overrides`, with `params`
/// bound at 0, `buffers` at 1–4 and `set_offsets` at 5: it writes into
/// `buffers` what the shader writes, word for word ([`dispatch_workgroups`]).
pub fn dispatch(params: &FeasibilityParams, set_offsets: &[[f32; 4]], overrides: Overrides, workgroups: [u32; 2], buffers: &mut SlabBuffers) {
    let kernel = Kernel::new(params, set_offsets, overrides);
    let SlabBuffers { masks, margins, capability, aux } = buffers;
    let store = |local: u32, r: NodeResult| {
        let n = local as usize;
        if overrides.margin {
            margins[n] = r.dynamic_margin;
        }
        if overrides.capability {
            capability[n] = r.static_margin;
        }
        if overrides.aux() {
            aux[n] = r.aux;
        }
    };
    dispatch_workgroups(params.groups_x, params.points, workgroups, |local| {
        let r = kernel.evaluate(local);
        (r.mask, r)
    }, store, masks);
}

/// [`dispatch`] into bindings of exactly the slab's size, returned as the
/// host reads them back ([`SlabBuffers::readback`]).
pub fn dispatch_slab(params: &FeasibilityParams, set_offsets: &[[f32; 4]], overrides: Overrides, workgroups: [u32; 2]) -> SlabBuffers {
    let points = params.points as u64;
    let mut buffers = SlabBuffers::bound(points, overrides);
    dispatch(params, set_offsets, overrides, workgroups, &mut buffers);
    buffers.readback(points, overrides)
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
    /// Limit code (bits 0–7) and set feasibility (bit 8, when the scenario
    /// has a set).
    pub aux: u32,
}

/// The twin over a whole grid, node by node in C order, with the isotropic
/// bit when `isotropic`: the GPU backend's slabs and dispatches
/// ([`super::feasibility::twin_run`] under `wgpu::Limits::default()`) with
/// every output on.
pub fn twin_volume(scenario: &Scenario, isotropic: bool) -> Vec<TwinNode> {
    let options = super::GpuOptions { margin: true, isotropic, capability: true, ..Default::default() };
    let (_, run) = super::feasibility::twin_run(scenario, options, &wgpu::Limits::default())
        .unwrap_or_else(|e| panic!("the twin cannot cut this grid into slabs: {e}"));
    let mut nodes = Vec::with_capacity(scenario.grid.len());
    for (slab, b) in &run.slabs {
        nodes.extend((0..slab.params.points as usize).map(|n| TwinNode {
            mask: b.mask(n),
            dynamic_margin: b.margins[n],
            static_margin: b.capability[n],
            aux: b.aux[n],
        }));
    }
    nodes
}

/// The capability a_max the GPU backend reports from a static margin (N):
/// the f32 division the host does after readback.
#[inline]
pub fn capability_from_margin(static_margin: f32, mass: f64) -> f32 {
    static_margin / mass as f32
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::backend::gpu::slab::SlabParams;
    use crate::config::{self, Source};
    use glam::DVec3;

    /// Table 1's robot on an nx × ny × nz grid spanning its pulleys, with a
    /// box and two listed accelerations as its set.
    pub(crate) fn scenario(nx: usize, ny: usize, nz: usize) -> Scenario {
        let mut s = config::load(Source::Default, &[]).unwrap();
        let (lo, hi) = s.robot.pulley_bounds();
        let spacing = ((hi.x - lo.x) / (nx - 1) as f64).max((hi.y - lo.y) / (ny - 1) as f64).max(hi.z / (nz - 1) as f64);
        s.grid = crate::geometry::Grid { nx, ny, nz, spacing, origin: DVec3::new(lo.x, lo.y, 0.0) };
        s.motion.set.half_box = Some(DVec3::new(1.0, 0.5, 2.0));
        s.motion.set.listed = vec![DVec3::new(3.0, -1.0, 0.5), DVec3::new(-0.5, 2.5, -1.5)];
        s
    }

    /// The twin as it was before it took the shader's buffers: node (i, j, k)
    /// from the scenario's evaluator, every output computed.
    fn node_reference(eval: &FourCableEvaluator, offsets: &[V3<f32>], spacing: f32, i: usize, j: usize, k: usize) -> TwinNode {
        let x = V3::new(i as f32 * spacing, j as f32 * spacing, k as f32 * spacing);
        let feasible = eval.feasibility_by_facets::<f32>(x);
        let mut mask = feasible.iter().enumerate().fold(0u8, |m, (bit, ok)| m | ((*ok as u8) << bit));
        let margins = eval.margins::<f32>(x);
        let dynamic = margins[1..].iter().fold(f32::INFINITY, |acc, &d| if d < acc { d } else { acc });
        let b = eval.beyond::<f32>(x, offsets);
        if b.isotropic {
            mask |= ISOTROPIC_BIT;
        }
        let set_bit = if offsets.is_empty() { 0 } else { (b.in_set as u32) << 8 };
        TwinNode { mask, dynamic_margin: dynamic, static_margin: b.capability.margin, aux: b.capability.code as u32 | set_bit }
    }

    fn same(a: &TwinNode, b: &TwinNode) -> bool {
        a.mask == b.mask
            && a.dynamic_margin.to_bits() == b.dynamic_margin.to_bits()
            && a.static_margin.to_bits() == b.static_margin.to_bits()
            && a.aux == b.aux
    }

    #[test]
    fn divmod_is_exact_below_2_pow_24_and_on_the_row_index_range_above() {
        for d in [1u32, 2, 3, 37, 41, 1000, 4097, (1 << 24) - 1] {
            let inv = 1.0 / d as f32;
            let bad = (0..1u32 << 24).filter(|&n| divmod(n, d, inv) != (n / d, n % d)).count();
            assert_eq!(bad, 0, "divisor {d}");
        }
        // The row index first_j + row reaches ny + 2^24/nx: past 2^24 by
        // less than the divisor ny when nx = 1.
        for d in 2u32..=4096 {
            let inv = 1.0 / d as f32;
            assert!((1u32 << 24..(1 << 24) + d).all(|n| divmod(n, d, inv) == (n / d, n % d)), "divisor {d}");
        }
    }

    #[test]
    fn the_dispatch_twin_keeps_the_node_twins_numbers_at_every_node() {
        // One slab of the whole grid, every output on: node n of the
        // dispatch is node (i, j, k) = (n % nx, n / nx % ny, n / (nx·ny)).
        let s = scenario(37, 29, 23);
        let offsets = set_offsets_f32(&s);
        let params = FeasibilityParams::new(&s, offsets.len()).unwrap();
        let points = s.grid.len() as u32;
        let groups = points.div_ceil(WORKGROUP);
        let params = params.for_slab(0, points, groups);
        let all = Overrides { margin: true, isotropic: true, capability: true, set: true };
        let b = dispatch_slab(&params, &set_buffer(&offsets), all, [groups, 1]);
        let eval = relative_evaluator(&s).unwrap();
        let g = s.grid;
        let mut feasible = 0;
        for n in 0..g.len() {
            let (i, j, k) = (n % g.nx, n / g.nx % g.ny, n / (g.nx * g.ny));
            let want = node_reference(&eval, &offsets, g.spacing as f32, i, j, k);
            let got = TwinNode { mask: b.mask(n), dynamic_margin: b.margins[n], static_margin: b.capability[n], aux: b.aux[n] };
            assert!(same(&got, &want), "node ({i},{j},{k}): dispatch {got:?}, node twin {want:?}");
            feasible += (got.mask & 1) as usize;
        }
        // The last word's unused bytes are 0.
        assert_eq!(b.masks.len(), g.len().div_ceil(4));
        assert_eq!(b.masks[b.masks.len() - 1] >> (8 * (g.len() % 4)), 0);
        assert!(feasible > g.len() / 10 && feasible < g.len(), "{feasible} statically feasible nodes of {}", g.len());
    }

    #[test]
    fn outputs_that_are_off_are_not_written_and_do_not_change_the_masks() {
        let s = scenario(37, 11, 7);
        let offsets = set_offsets_f32(&s);
        let points = s.grid.len() as u32;
        let groups = points.div_ceil(WORKGROUP);
        let params = FeasibilityParams::new(&s, offsets.len()).unwrap().for_slab(0, points, groups);
        let set = set_buffer(&offsets);
        let all = Overrides { margin: true, isotropic: true, capability: true, set: true };
        let reference = dispatch_slab(&params, &set, all, [groups, 1]);
        for bits in 0..16u32 {
            let o = Overrides { margin: bits & 1 != 0, isotropic: bits & 2 != 0, capability: bits & 4 != 0, set: bits & 8 != 0 };
            // Bindings larger than the slab, filled with a sentinel: only
            // what the shader writes changes.
            let slab_points = points as u64 + 300;
            let mut b = SlabBuffers::bound(slab_points, o);
            let sentinel = 0xdead_beef_u32;
            b.masks.fill(sentinel);
            b.margins.fill(f32::from_bits(sentinel));
            b.capability.fill(f32::from_bits(sentinel));
            b.aux.fill(sentinel);
            dispatch(&params, &set, o, [groups, 1], &mut b);
            let n = points as usize;
            assert!(b.masks[n.div_ceil(4)..].iter().all(|w| *w == sentinel), "{o:?}: a mask word past the slab was written");
            for (name, on, words) in [
                ("margins", o.margin, b.margins.iter().map(|v| v.to_bits()).collect::<Vec<_>>()),
                ("capability", o.capability, b.capability.iter().map(|v| v.to_bits()).collect()),
                ("aux", o.aux(), b.aux.clone()),
            ] {
                let written = if on { n } else { 0 };
                assert_eq!(words.len() as u64, if on { slab_points } else { 4 }, "{o:?}: {name} binding size");
                assert!(words[written..].iter().all(|w| *w == sentinel), "{o:?}: {name} written past what the shader writes");
            }
            let b = b.readback(points as u64, o);
            let isotropic = if o.isotropic { 0xff } else { 0x7f };
            for node in 0..n {
                assert_eq!(b.mask(node), reference.mask(node) & isotropic, "{o:?}: mask of node {node}");
                if o.margin {
                    assert_eq!(b.margins[node].to_bits(), reference.margins[node].to_bits(), "{o:?}: margin of node {node}");
                }
                if o.capability {
                    assert_eq!(b.capability[node].to_bits(), reference.capability[node].to_bits(), "{o:?}: capability of node {node}");
                }
                // Without capability (and isotropic) the limit code is 0, without a set bit 8.
                let code = if o.capability || o.isotropic { 0xff } else { 0 };
                let set_bit = if o.set { 0x100 } else { 0 };
                if o.aux() {
                    assert_eq!(b.aux[node], reference.aux[node] & (code | set_bit), "{o:?}: aux of node {node}");
                }
            }
        }
    }

    #[test]
    fn a_two_dimensional_dispatch_numbers_workgroups_by_rows_of_groups_x() {
        // 9 workgroups of which the slab needs 7, as 3 × 3: the last two
        // evaluate nothing, and the result is the 1-D dispatch's.
        let s = scenario(37, 8, 6);
        let offsets = set_offsets_f32(&s);
        let points = s.grid.len() as u32;
        assert_eq!(points.div_ceil(WORKGROUP), 7);
        let base = FeasibilityParams::new(&s, offsets.len()).unwrap();
        let set = set_buffer(&offsets);
        let all = Overrides { margin: true, isotropic: true, capability: true, set: true };
        let flat = dispatch_slab(&base.for_slab(0, points, 7), &set, all, [7, 1]);
        let square = dispatch_slab(&base.for_slab(0, points, 3), &set, all, [3, 3]);
        assert_eq!(flat.masks, square.masks);
        assert!(flat.margins.iter().zip(&square.margins).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert!(flat.capability.iter().zip(&square.capability).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert_eq!(flat.aux, square.aux);
    }
}

crate::backend::gpu::slab::slab_params!(FeasibilityParams);
