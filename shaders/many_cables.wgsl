// Workspace feasibility of one slab of grid nodes for a rig of m cables,
// 3 ≤ m ≤ 16, all seven load cases: the hyperplane-shifting test on the
// available-force zonotope of m generators (docs/model.md, "Any number of
// cables"). One invocation per node; the cable count is a parameter and
// every loop is bounded by it (one pipeline for every m).
//
// CPU twin: `backend::gpu::many_cables_twin::node`, the same f32 operations
// in the same order; read them side by side. tests/gpu_many_cables.rs holds
// every word this shader writes against the twin's, bit for bit.
//
// Per node: the unit vectors u_i = (B_i − X)/‖B_i − X‖; for every pair
// (a, b) with ‖q‖² > pair_eps_sq, q = u_a × u_b, the slab center ± half_width
// along q (center = Σ_k q·u_k (t_min,k + t_max,k)/2, half_width =
// Σ_k |q·u_k| (t_max,k − t_min,k)/2 over k ∉ {a, b}, less F_w·‖(q_x, q_y)‖
// with wind); case c's margin is the least (half_width − |q·f_c − center|)/‖q‖.
// A case is feasible where rank J = 3 (some |q·u_k| > rank_eps) and its
// margin is ≥ 0.
//
// Output: one byte per node (bit c: load case c, `load::LoadCase`), four
// nodes a u32 word (little-endian); with WRITE_MARGIN, the dynamic margin
// (min over the six inertial cases), N.

struct Params {
    // Pulley exit points relative to the grid origin, m (w unused); the
    // first `cables` are the rig's.
    pulleys: array<vec4<f32>, 16>,
    // Cable k's (t_min + t_max)/2 (x) and (t_max − t_min)/2 (y), N.
    limits: array<vec4<f32>, 16>,
    // Required cable force f of each load case, N, in bit order (w unused).
    forces: array<vec4<f32>, 7>,
    spacing: f32,
    rank_eps: f32,
    pair_eps_sq: f32,
    // Wind force F_w, N, in any horizontal direction; 0: no wind.
    wind_force: f32,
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
    // The rig's cable count m.
    cables: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> masks: array<u32>;
@group(0) @binding(2) var<storage, read_write> margins: array<f32>;

override WRITE_MARGIN: bool = false;
// 0: the cable count is `params.cables` (one pipeline for every m); 3..16:
// the pipeline is specialised to that count (its loops have constant
// bounds), and `params.cables` must equal it.
override FIXED_CABLES: u32 = 0u;

const MAX_CABLES: u32 = 16u;

fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

fn cross3(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

struct NodeResult {
    mask: u32,
    dynamic_margin: f32,
}

// `many_cables_twin::node`.
fn node(x: vec3<f32>) -> NodeResult {
    let inf = bitcast<f32>(0x7f800000u);
    let m = min(select(params.cables, FIXED_CABLES, FIXED_CABLES != 0u), MAX_CABLES);
    var r: NodeResult;
    r.mask = 0u;
    r.dynamic_margin = -inf;
    var u: array<vec3<f32>, 16>;
    for (var i = 0u; i < m; i++) {
        let l = params.pulleys[i].xyz - x;
        let length = sqrt(dot3(l, l));
        if (!(length > 0.0)) {
            return r;
        }
        u[i] = l * (1.0 / length);
    }
    var margin: array<f32, 7>;
    for (var c = 0u; c < 7u; c++) {
        margin[c] = inf;
    }
    var full_rank = false;
    for (var a = 0u; a < m; a++) {
        for (var b = a + 1u; b < m; b++) {
            let q = cross3(u[a], u[b]);
            let norm_sq = dot3(q, q);
            if (norm_sq <= params.pair_eps_sq) {
                continue;
            }
            var center = 0.0;
            var half_width = 0.0;
            for (var k = 0u; k < m; k++) {
                if (k == a || k == b) {
                    continue;
                }
                let p = dot3(q, u[k]);
                full_rank = full_rank || abs(p) > params.rank_eps;
                center = center + p * params.limits[k].x;
                half_width = half_width + abs(p) * params.limits[k].y;
            }
            if (params.wind_force != 0.0) {
                half_width = half_width - params.wind_force * sqrt(q.x * q.x + q.y * q.y);
            }
            let inv_norm = 1.0 / sqrt(norm_sq);
            for (var c = 0u; c < 7u; c++) {
                let s = dot3(q, params.forces[c].xyz);
                let d = (half_width - abs(s - center)) * inv_norm;
                margin[c] = select(margin[c], d, d < margin[c]);
            }
        }
    }
    if (!full_rank) {
        return r;
    }
    var dynamic = inf;
    for (var c = 0u; c < 7u; c++) {
        if (margin[c] >= 0.0) {
            r.mask = r.mask | (1u << c);
        }
        if (c > 0u) {
            dynamic = select(dynamic, margin[c], margin[c] < dynamic);
        }
    }
    r.dynamic_margin = dynamic;
    return r;
}

fn evaluate(local: u32) -> NodeResult {
    return node(slab_position(local));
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
    }
    store_masks(group, lid, mask);
}
