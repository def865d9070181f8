// Workspace feasibility of one slab of grid nodes, all seven load cases.
//
// One invocation per node. Its CPU twin is `backend::gpu::twin`, which runs
// the generic physics (`physics::structure`, `physics::zonotope`) in f32 with
// the same inputs; this file is a transliteration of that code, operation for
// operation, so read them side by side.
//
// Formulation (f32): the hyperplane-shifting test of the paper's section 2.
// Every quantity is a dot or cross product of unit vectors and forces (no
// matrix inverse, no division by a small determinant), so f32 keeps its
// relative precision everywhere except within ~1e-6 of a facet.
//
// Output: one byte per node (bit b: feasible for load case b, the layout of
// `load::LoadCase`), four nodes packed per u32 word (little-endian, so the
// words read back as the CPU backend's byte volume); optionally the capacity
// margin (N) of the dynamic workspace, min over the six inertial cases.

struct Params {
    // Pulley exit points relative to the grid origin, m (w unused).
    pulleys: array<vec4<f32>, 4>,
    // Required cable force f of each load case in bit order, N (w unused).
    forces: array<vec4<f32>, 7>,
    spacing: f32,
    tension_min: f32,
    tension_max: f32,
    rank_eps: f32,
    nx: u32,
    ny: u32,
    // First grid row (j + ny·k) of this slab, and its node count.
    first_row: u32,
    points: u32,
    // Workgroups along x of the (2-D) dispatch.
    groups_x: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> masks: array<u32>;
@group(0) @binding(2) var<storage, read_write> margins: array<f32>;

// Specialised at pipeline creation: write the margin volume or not.
override WRITE_MARGIN: bool = false;

const WORKGROUP: u32 = 256u;
const PACKED_WORDS: u32 = 64u; // WORKGROUP / 4

// Each invocation's mask, packed into words by the first quarter of the
// workgroup after a barrier (plain stores: no atomics needed).
var<workgroup> node_masks: array<u32, 256>;

fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

fn cross3(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

// `Real::min_of`: b where b < a, else a.
fn min_of(a: f32, b: f32) -> f32 {
    return select(a, b, b < a);
}

struct Slab {
    normal: vec3<f32>,
    lower: f32,
    upper: f32,
    defined: bool,
    minor_nonzero: bool,
}

// `Zonotope::new`, one cable pair (a, b) with the other cables k, l.
fn facet_slab(ua: vec3<f32>, ub: vec3<f32>, uk: vec3<f32>, ul: vec3<f32>) -> Slab {
    let q = cross3(ua, ub);
    let norm = sqrt(dot3(q, q));
    let mk = dot3(q, uk);
    let ml = dot3(q, ul);
    var s: Slab;
    s.minor_nonzero = abs(mk) > params.rank_eps || abs(ml) > params.rank_eps;
    let inv = 1.0 / norm;
    let pk = mk * inv;
    let pl = ml * inv;
    let k_pos = pk > 0.0;
    let l_pos = pl > 0.0;
    let t_min = params.tension_min;
    let t_max = params.tension_max;
    s.lower = select(pk * t_max, pk * t_min, k_pos) + select(pl * t_max, pl * t_min, l_pos);
    s.upper = select(pk * t_min, pk * t_max, k_pos) + select(pl * t_min, pl * t_max, l_pos);
    s.normal = vec3<f32>(q.x * inv, q.y * inv, q.z * inv);
    s.defined = norm > params.rank_eps;
    return s;
}

struct NodeResult {
    mask: u32,
    dynamic_margin: f32,
}

// `FacetSlab::margin`, skipped (+inf) where the pair spans no plane.
fn slab_margin(s: Slab, f: vec3<f32>, inf: f32) -> f32 {
    let v = dot3(s.normal, f);
    let d = min_of(v - s.lower, s.upper - v);
    return select(inf, d, s.defined);
}

// Unit vector toward one pulley (eqs. 1-2); w = 0 where the cable has zero length.
fn unit_toward(pulley: vec3<f32>, x: vec3<f32>) -> vec4<f32> {
    let l = pulley - x;
    let len = sqrt(dot3(l, l));
    return vec4<f32>(l.x / len, l.y / len, l.z / len, select(0.0, 1.0, len > 0.0));
}

fn evaluate(local: u32) -> NodeResult {
    let row = params.first_row + local / params.nx;
    let i = local % params.nx;
    let j = row % params.ny;
    let k = row / params.ny;
    // Node position relative to the grid origin.
    let x = vec3<f32>(f32(i) * params.spacing, f32(j) * params.spacing, f32(k) * params.spacing);

    // `StructureMatrix::at_unchecked`. Everything below is written out with
    // constant indices: per-invocation arrays with dynamic indices would
    // live in scratch memory.
    let w0 = unit_toward(params.pulleys[0].xyz, x);
    let w1 = unit_toward(params.pulleys[1].xyz, x);
    let w2 = unit_toward(params.pulleys[2].xyz, x);
    let w3 = unit_toward(params.pulleys[3].xyz, x);
    let defined = w0.w > 0.0 && w1.w > 0.0 && w2.w > 0.0 && w3.w > 0.0;
    let u0 = w0.xyz;
    let u1 = w1.xyz;
    let u2 = w2.xyz;
    let u3 = w3.xyz;

    // `Zonotope::new`, pairs in `zonotope::PAIRS` order.
    let s0 = facet_slab(u0, u1, u2, u3);
    let s1 = facet_slab(u0, u2, u1, u3);
    let s2 = facet_slab(u0, u3, u1, u2);
    let s3 = facet_slab(u1, u2, u0, u3);
    let s4 = facet_slab(u1, u3, u0, u2);
    let s5 = facet_slab(u2, u3, u0, u1);
    let full_rank = s0.minor_nonzero || s1.minor_nonzero || s2.minor_nonzero || s3.minor_nonzero
        || s4.minor_nonzero || s5.minor_nonzero;

    let inf = bitcast<f32>(0x7f800000u);
    var result: NodeResult;
    result.mask = 0u;
    result.dynamic_margin = inf;
    for (var case_index = 0u; case_index < 7u; case_index++) {
        let f = params.forces[case_index].xyz;
        // `Zonotope::margin`: the running minimum over the defined slabs.
        var m = inf;
        m = min_of(m, slab_margin(s0, f, inf));
        m = min_of(m, slab_margin(s1, f, inf));
        m = min_of(m, slab_margin(s2, f, inf));
        m = min_of(m, slab_margin(s3, f, inf));
        m = min_of(m, slab_margin(s4, f, inf));
        m = min_of(m, slab_margin(s5, f, inf));
        m = select(-inf, m, full_rank);
        // `PoseEvaluator::margins`: undefined at a pulley.
        m = select(-inf, m, defined);
        result.mask = result.mask | (u32(m >= 0.0) << case_index);
        if (case_index > 0u) {
            result.dynamic_margin = min_of(result.dynamic_margin, m);
        }
    }
    return result;
}

@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) group_id: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let group = group_id.y * params.groups_x + group_id.x;
    let local = group * WORKGROUP + lid;
    var mask = 0u;
    if (local < params.points) {
        let r = evaluate(local);
        mask = r.mask;
        if (WRITE_MARGIN) {
            margins[local] = r.dynamic_margin;
        }
    }
    node_masks[lid] = mask;
    workgroupBarrier();
    let word = group * PACKED_WORDS + lid;
    if (lid < PACKED_WORDS && word * 4u < params.points) {
        let b = lid * 4u;
        masks[word] = node_masks[b] | (node_masks[b + 1u] << 8u) | (node_masks[b + 2u] << 16u) | (node_masks[b + 3u] << 24u);
    }
}
