// Workspace feasibility of one slab of grid nodes, all seven load cases.
//
// One invocation per node. Its CPU twin is `backend::gpu::twin::dispatch`:
// it takes what this shader gets (the `Params` block, the set buffer, the
// override constants, the workgroup counts), decodes node indices and packs
// masks as `main` and `evaluate` do, and runs the generic physics
// (`physics::structure`, `physics::zonotope`, `physics::capability`) in f32
// for each node; this file is a transliteration of that code, operation for
// operation, so read them side by side. tests/gpu.rs holds every word this
// shader writes against the twin's, bit for bit.
//
// Formulation (f32): the hyperplane-shifting test of the paper's section 2.
// Every quantity is a dot or cross product of unit vectors and forces (no
// matrix inverse, no division by a small determinant), so f32 keeps its
// relative precision everywhere except within ~1e-6 of a facet. The facet
// test itself is scale-free: slabs stay in the units of q = u_a × u_b and
// only the margin is divided by ‖q‖. The six
// inertial cases reuse the static projection: q̂ᵀf_c = q̂ᵀf_0 + m·a·q̂ᵀd_c.
//
// Output: one byte per node (bit b: feasible for load case b, the layout of
// `load::LoadCase`; bit 7 the isotropic workspace when ISOTROPIC), four nodes
// packed per u32 word (little-endian, so the words read back as the CPU
// backend's byte volume); optionally the capacity margin (N) of the dynamic
// workspace, min over the six inertial cases (WRITE_MARGIN); the static
// capacity margin (N) and, in `aux`, the limit code of its facet
// (WRITE_CAPABILITY, `physics::capability`); and in `aux` bit 8 whether every
// acceleration of the set is sustained (WRITE_SET).

struct Params {
    // Pulley exit points relative to the grid origin, m (w unused).
    pulleys: array<vec4<f32>, 4>,
    // Bit of each load case (`load::LoadCase`): for axis a (x, y, z),
    // axis_bits[a].x is the bit of acceleration +a·e_a, .y that of −a·e_a;
    // static_bit.x is the static case's.
    axis_bits: array<vec4<u32>, 3>,
    static_bit: vec4<u32>,
    // Static required cable force f_0, N (xyz); inertial force m·a, N (w).
    static_force: vec4<f32>,
    spacing: f32,
    tension_min: f32,
    tension_max: f32,
    rank_eps: f32,
    pair_eps_sq: f32,
    // 1/nx and 1/ny, for index arithmetic without integer division.
    inv_nx: f32,
    inv_ny: f32,
    nx: u32,
    ny: u32,
    // First row (j, k) of this slab, and its node count.
    first_j: u32,
    first_k: u32,
    points: u32,
    // Workgroups along x of the (2-D) dispatch.
    groups_x: u32,
    // Offset forces m·Ẍ_j of the acceleration set (WRITE_SET), >= 1.
    set_count: u32,
    // Wind force F_w, N, in any horizontal direction; 0: no wind.
    wind_force: f32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> masks: array<u32>;
@group(0) @binding(2) var<storage, read_write> margins: array<f32>;
@group(0) @binding(3) var<storage, read_write> capability: array<f32>;
@group(0) @binding(4) var<storage, read_write> aux: array<u32>;
@group(0) @binding(5) var<storage, read> set_offsets: array<vec4<f32>>;

// Specialised at pipeline creation: each output on or off (what is off is
// dead code and compiled away).
override WRITE_MARGIN: bool = false;
override ISOTROPIC: bool = false;
override WRITE_CAPABILITY: bool = false;
override WRITE_SET: bool = false;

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

// `Real::max_of`: b where b > a, else a.
fn max_of(a: f32, b: f32) -> f32 {
    return select(a, b, b > a);
}

struct Slab {
    normal: vec3<f32>,
    center: f32,
    half_width: f32,
    inv_norm: f32,
    // q·u_k, q·u_l of the other two cables.
    projections: vec2<f32>,
}

// `FacetSlab::new`: q = u_a × u_b (not normalised) and the other cables'
// projections q·u_k, q·u_l (3×3 minors of J); the slab is center ± half_width.
fn facet_slab(q: vec3<f32>, minor_k: f32, minor_l: f32, t_mid: f32, t_half: f32) -> Slab {
    let inf = bitcast<f32>(0x7f800000u);
    let norm_sq = dot3(q, q);
    let defined = norm_sq > params.pair_eps_sq;
    var s: Slab;
    s.normal = q;
    s.center = select(0.0, (minor_k + minor_l) * t_mid, defined);
    s.half_width = select(inf, (abs(minor_k) + abs(minor_l)) * t_half, defined);
    s.inv_norm = 1.0 / sqrt(norm_sq);
    s.projections = vec2<f32>(minor_k, minor_l);
    // `FacetSlab::eroded` (`PoseEvaluator::zonotope` with wind): the wind's
    // disc takes F_w·‖(q_x, q_y)‖ off the half-width. Skipped without wind,
    // as the twin skips it.
    if (params.wind_force != 0.0) {
        s.half_width = s.half_width - params.wind_force * sqrt(q.x * q.x + q.y * q.y);
    }
    return s;
}

// The limit-code bits of one cable on the facet of slab `s` nearer the
// projection v (`Zonotope::capability`): bit `cable` at t_max, 4 + cable at t_min.
fn cable_limit_bits(upper: bool, p: f32, cable: u32) -> u32 {
    let at_max = (upper && p > 0.0) || (!upper && p < 0.0);
    let at_min = (upper && p < 0.0) || (!upper && p > 0.0);
    return select(0u, 1u << cable, at_max) + select(0u, 1u << (4u + cable), at_min);
}

// The limit code of slab `s` (other cables k, l) for projection v.
fn facet_code(s: Slab, v: f32, k: u32, l: u32) -> u32 {
    let upper = v > s.center;
    return cable_limit_bits(upper, s.projections.x, k) + cable_limit_bits(upper, s.projections.y, l);
}

// The extremes (lo, hi) of q·o over the acceleration set's offset forces
// (`Zonotope::contains_all`).
fn set_extremes(q: vec3<f32>) -> vec2<f32> {
    var lo = dot3(q, set_offsets[0].xyz);
    var hi = lo;
    for (var p = 1u; p < params.set_count; p++) {
        let d = dot3(q, set_offsets[p].xyz);
        lo = min_of(lo, d);
        hi = max_of(hi, d);
    }
    return vec2<f32>(lo, hi);
}

// `Zonotope::contains_all` for one slab: both extremes inside.
fn holds_set(s: Slab, v: f32) -> bool {
    let e = set_extremes(s.normal);
    return inside(s, v + e.y) && inside(s, v + e.x);
}

// `FacetSlab::margin_at`, N.
fn margin_at(s: Slab, v: f32) -> f32 {
    return (s.half_width - abs(v - s.center)) * s.inv_norm;
}

// `FacetSlab::contains_at`.
fn inside(s: Slab, v: f32) -> bool {
    return abs(v - s.center) <= s.half_width;
}

// Unit vector toward one pulley (eqs. 1-2); w = 0 where the cable has zero length.
fn unit_toward(pulley: vec3<f32>, x: vec3<f32>) -> vec4<f32> {
    let l = pulley - x;
    let len = sqrt(dot3(l, l));
    let inv = 1.0 / len;
    return vec4<f32>(l.x * inv, l.y * inv, l.z * inv, select(0.0, 1.0, len > 0.0));
}

struct NodeResult {
    mask: u32,
    dynamic_margin: f32,
    static_margin: f32,
    aux: u32,
}

fn evaluate(local: u32) -> NodeResult {
    // Node position relative to the grid origin.
    let x = slab_position(local);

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
    let t_mid = (params.tension_min + params.tension_max) * 0.5;
    let t_half = (params.tension_max - params.tension_min) * 0.5;
    let s0 = facet_slab(c01, d3, d2, t_mid, t_half);
    let s1 = facet_slab(cross3(u0, u2), -d3, d1, t_mid, t_half);
    let s2 = facet_slab(cross3(u0, u3), -d2, -d1, t_mid, t_half);
    let s3 = facet_slab(cross3(u1, u2), d3, d0, t_mid, t_half);
    let s4 = facet_slab(cross3(u1, u3), d2, -d0, t_mid, t_half);
    let s5 = facet_slab(c23, d1, d0, t_mid, t_half);
    let f0 = params.static_force.xyz;
    let v0 = dot3(s0.normal, f0);
    let v1 = dot3(s1.normal, f0);
    let v2 = dot3(s2.normal, f0);
    let v3 = dot3(s3.normal, f0);
    let v4 = dot3(s4.normal, f0);
    let v5 = dot3(s5.normal, f0);

    let inf = bitcast<f32>(0x7f800000u);
    let valid = full_rank && defined;
    var result: NodeResult;
    // Static case: the projections themselves.
    let ok_static = valid && inside(s0, v0) && inside(s1, v1) && inside(s2, v2) && inside(s3, v3) && inside(s4, v4)
        && inside(s5, v5);
    result.mask = u32(ok_static) << params.static_bit.x;
    result.dynamic_margin = inf;
    result.static_margin = -inf;
    result.aux = 0u;
    if (ISOTROPIC || WRITE_CAPABILITY) {
        // `Zonotope::capability` in `zonotope::PAIRS` order (other cables
        // (2,3), (1,3), (1,2), (0,3), (0,2), (0,1)); the first smallest wins.
        var best = inf;
        var code = 0u;
        let m0 = margin_at(s0, v0);
        code = select(code, facet_code(s0, v0, 2u, 3u), m0 < best);
        best = min_of(best, m0);
        let m1 = margin_at(s1, v1);
        code = select(code, facet_code(s1, v1, 1u, 3u), m1 < best);
        best = min_of(best, m1);
        let m2 = margin_at(s2, v2);
        code = select(code, facet_code(s2, v2, 1u, 2u), m2 < best);
        best = min_of(best, m2);
        let m3 = margin_at(s3, v3);
        code = select(code, facet_code(s3, v3, 0u, 3u), m3 < best);
        best = min_of(best, m3);
        let m4 = margin_at(s4, v4);
        code = select(code, facet_code(s4, v4, 0u, 2u), m4 < best);
        best = min_of(best, m4);
        let m5 = margin_at(s5, v5);
        code = select(code, facet_code(s5, v5, 0u, 1u), m5 < best);
        best = min_of(best, m5);
        result.static_margin = select(-inf, best, valid);
        // `PoseEvaluator::beyond`: a limit code only where the platform can hover.
        result.aux = select(0u, code, valid && best >= 0.0);
        // `capability::is_isotropic`: the margin covers m·a in every direction.
        let isotropic = result.static_margin >= params.static_force.w;
        if (ISOTROPIC) {
            result.mask = result.mask | (u32(isotropic) << 7u);
        }
    }
    if (WRITE_SET) {
        let ok_set = valid && holds_set(s0, v0) && holds_set(s1, v1) && holds_set(s2, v2) && holds_set(s3, v3)
            && holds_set(s4, v4) && holds_set(s5, v5);
        result.aux = result.aux | (u32(ok_set) << 8u);
    }
    // `FacetSlab::load_case_projections`: the inertial cases ±m·a·e_axis
    // shift each projection by ±m·a·q[axis].
    let ma = params.static_force.w;
    for (var axis = 0u; axis < 3u; axis++) {
        let t0 = ma * s0.normal[axis];
        let t1 = ma * s1.normal[axis];
        let t2 = ma * s2.normal[axis];
        let t3 = ma * s3.normal[axis];
        let t4 = ma * s4.normal[axis];
        let t5 = ma * s5.normal[axis];
        // `Zonotope::load_case_feasibility`, `PoseEvaluator::feasibility_by_facets`.
        let ok_plus = valid && inside(s0, v0 + t0) && inside(s1, v1 + t1) && inside(s2, v2 + t2)
            && inside(s3, v3 + t3) && inside(s4, v4 + t4) && inside(s5, v5 + t5);
        let ok_minus = valid && inside(s0, v0 - t0) && inside(s1, v1 - t1) && inside(s2, v2 - t2)
            && inside(s3, v3 - t3) && inside(s4, v4 - t4) && inside(s5, v5 - t5);
        let bits = params.axis_bits[axis];
        result.mask = result.mask | (u32(ok_plus) << bits.x) | (u32(ok_minus) << bits.y);
        if (WRITE_MARGIN) {
            // `Zonotope::load_case_margins`, `PoseEvaluator::margins`, then
            // the minimum over the inertial cases.
            var m_plus = inf;
            m_plus = min_of(m_plus, margin_at(s0, v0 + t0));
            m_plus = min_of(m_plus, margin_at(s1, v1 + t1));
            m_plus = min_of(m_plus, margin_at(s2, v2 + t2));
            m_plus = min_of(m_plus, margin_at(s3, v3 + t3));
            m_plus = min_of(m_plus, margin_at(s4, v4 + t4));
            m_plus = min_of(m_plus, margin_at(s5, v5 + t5));
            var m_minus = inf;
            m_minus = min_of(m_minus, margin_at(s0, v0 - t0));
            m_minus = min_of(m_minus, margin_at(s1, v1 - t1));
            m_minus = min_of(m_minus, margin_at(s2, v2 - t2));
            m_minus = min_of(m_minus, margin_at(s3, v3 - t3));
            m_minus = min_of(m_minus, margin_at(s4, v4 - t4));
            m_minus = min_of(m_minus, margin_at(s5, v5 - t5));
            result.dynamic_margin = min_of(result.dynamic_margin, select(-inf, m_plus, valid));
            result.dynamic_margin = min_of(result.dynamic_margin, select(-inf, m_minus, valid));
        }
    }
    return result;
}

@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) group_id: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let group = slab_group(group_id);
    let local = group * WORKGROUP + lid;
    var mask = 0u;
    if (local < params.points) {
        let r = evaluate(local);
        mask = r.mask;
        if (WRITE_MARGIN) {
            margins[local] = r.dynamic_margin;
        }
        if (WRITE_CAPABILITY) {
            capability[local] = r.static_margin;
        }
        if (WRITE_CAPABILITY || WRITE_SET) {
            aux[local] = r.aux;
        }
    }
    store_masks(group, lid, mask);
}
