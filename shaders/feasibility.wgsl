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
// relative precision everywhere except within ~1e-6 of a facet. The six
// inertial cases reuse the static projection: q̂ᵀf_c = q̂ᵀf_0 + m·a·q̂ᵀd_c.
//
// Output: one byte per node (bit b: feasible for load case b, the layout of
// `load::LoadCase`), four nodes packed per u32 word (little-endian, so the
// words read back as the CPU backend's byte volume); optionally the capacity
// margin (N) of the dynamic workspace, min over the six inertial cases.

// `load::LoadCase::axis_sign`: the case's acceleration is sign · a · e_axis.
struct LoadCase {
    sign: f32,
    axis: u32,
    _pad0: u32,
    _pad1: u32,
}

struct Params {
    // Pulley exit points relative to the grid origin, m (w unused).
    pulleys: array<vec4<f32>, 4>,
    // The load cases in bit order.
    cases: array<LoadCase, 7>,
    // Static required cable force f_0, N (xyz); inertial force m·a, N (w).
    static_force: vec4<f32>,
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

// Specialised at pipeline creation: write the margin volume or not (without
// it, the margin arithmetic below is dead code and compiled away).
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
}

// `FacetSlab::new`: pair normal q = u_a × u_b and the other cables'
// unnormalised projections (3×3 minors of J).
fn facet_slab(q: vec3<f32>, minor_k: f32, minor_l: f32) -> Slab {
    let inf = bitcast<f32>(0x7f800000u);
    let norm = sqrt(dot3(q, q));
    let defined = norm > params.rank_eps;
    let inv = 1.0 / norm;
    let pk = minor_k * inv;
    let pl = minor_l * inv;
    let k_pos = pk > 0.0;
    let l_pos = pl > 0.0;
    let t_min = params.tension_min;
    let t_max = params.tension_max;
    let lower = select(pk * t_max, pk * t_min, k_pos) + select(pl * t_max, pl * t_min, l_pos);
    let upper = select(pk * t_min, pk * t_max, k_pos) + select(pl * t_min, pl * t_max, l_pos);
    let normal = vec3<f32>(q.x * inv, q.y * inv, q.z * inv);
    var s: Slab;
    s.normal = vec3<f32>(select(0.0, normal.x, defined), select(0.0, normal.y, defined), select(0.0, normal.z, defined));
    s.lower = select(-inf, lower, defined);
    s.upper = select(inf, upper, defined);
    return s;
}

// `FacetSlab::load_case_projections`, one case: q̂ᵀf_0 + m·a·(sign · q̂[axis]).
fn project(s: Slab, s0: f32, c: LoadCase) -> f32 {
    return s0 + params.static_force.w * (c.sign * s.normal[c.axis]);
}

// `FacetSlab::margin_at`.
fn margin_at(s: Slab, v: f32) -> f32 {
    return min_of(v - s.lower, s.upper - v);
}

fn inside(s: Slab, v: f32) -> bool {
    return v >= s.lower && v <= s.upper;
}

// Unit vector toward one pulley (eqs. 1-2); w = 0 where the cable has zero length.
fn unit_toward(pulley: vec3<f32>, x: vec3<f32>) -> vec4<f32> {
    let l = pulley - x;
    let len = sqrt(dot3(l, l));
    return vec4<f32>(l.x / len, l.y / len, l.z / len, select(0.0, 1.0, len > 0.0));
}

struct NodeResult {
    mask: u32,
    dynamic_margin: f32,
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

    // `Zonotope::new`: the four minors from two cross products, then the
    // slabs in `zonotope::PAIRS` order.
    let c01 = cross3(u0, u1);
    let c23 = cross3(u2, u3);
    let d0 = dot3(u1, c23);
    let d1 = dot3(u0, c23);
    let d2 = dot3(c01, u3);
    let d3 = dot3(c01, u2);
    let eps = params.rank_eps;
    let full_rank = abs(d0) > eps || abs(d1) > eps || abs(d2) > eps || abs(d3) > eps;
    let s0 = facet_slab(c01, d3, d2);
    let s1 = facet_slab(cross3(u0, u2), -d3, d1);
    let s2 = facet_slab(cross3(u0, u3), -d2, -d1);
    let s3 = facet_slab(cross3(u1, u2), d3, d0);
    let s4 = facet_slab(cross3(u1, u3), d2, -d0);
    let s5 = facet_slab(c23, d1, d0);
    let f0 = params.static_force.xyz;
    let v0 = dot3(s0.normal, f0);
    let v1 = dot3(s1.normal, f0);
    let v2 = dot3(s2.normal, f0);
    let v3 = dot3(s3.normal, f0);
    let v4 = dot3(s4.normal, f0);
    let v5 = dot3(s5.normal, f0);

    let inf = bitcast<f32>(0x7f800000u);
    var result: NodeResult;
    result.mask = 0u;
    result.dynamic_margin = inf;
    for (var case_index = 0u; case_index < 7u; case_index++) {
        let c = params.cases[case_index];
        let p0 = project(s0, v0, c);
        let p1 = project(s1, v1, c);
        let p2 = project(s2, v2, c);
        let p3 = project(s3, v3, c);
        let p4 = project(s4, v4, c);
        let p5 = project(s5, v5, c);
        // `Zonotope::load_case_feasibility` and `PoseEvaluator::feasibility_by_facets`.
        let ok = full_rank && defined && inside(s0, p0) && inside(s1, p1) && inside(s2, p2) && inside(s3, p3)
            && inside(s4, p4) && inside(s5, p5);
        result.mask = result.mask | (u32(ok) << case_index);
        if (WRITE_MARGIN && case_index > 0u) {
            // `Zonotope::load_case_margins` and `PoseEvaluator::margins`.
            var m = inf;
            m = min_of(m, margin_at(s0, p0));
            m = min_of(m, margin_at(s1, p1));
            m = min_of(m, margin_at(s2, p2));
            m = min_of(m, margin_at(s3, p3));
            m = min_of(m, margin_at(s4, p4));
            m = min_of(m, margin_at(s5, p5));
            m = select(-inf, m, full_rank);
            m = select(-inf, m, defined);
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
