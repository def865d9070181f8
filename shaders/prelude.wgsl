// Joined in front of every mask shader (feasibility.wgsl, sagging.wgsl,
// many_cables.wgsl; `backend::gpu::shader_source`): slab indexing, the
// workgroup size and the packing of masks four nodes a word. Each shader
// declares `params` (with `points` and `groups_x`) and `masks`.

const WORKGROUP: u32 = 256u;
const PACKED_WORDS: u32 = 64u; // WORKGROUP / 4

// Each invocation's mask, packed into words by the first quarter of the
// workgroup after a barrier (plain stores: no atomics needed).
var<workgroup> node_masks: array<u32, 256>;

// The slab's workgroup index of a 2-D dispatch (x first).
fn slab_group(group_id: vec3<u32>) -> u32 {
    return group_id.y * params.groups_x + group_id.x;
}

// (n / d, n % d) for n < 2^24. Vector integer division is slow on CPU
// adapters (lavapipe), so divide in f32: n is exact, and the product's
// relative error of 2^-23 leaves the quotient at most one off (exact for
// d = 1), which exact integer arithmetic then corrects.
fn divmod(n: u32, d: u32, inv_d: f32) -> vec2<u32> {
    let ni = i32(n);
    let di = i32(d);
    var q = i32(f32(ni) * inv_d);
    var r = ni - q * di;
    q = select(q, q - 1, r < 0);
    r = select(r, r + di, r < 0);
    q = select(q, q + 1, r >= di);
    r = select(r, r - di, r >= di);
    return vec2<u32>(u32(q), u32(r));
}

// Node `local` of the slab relative to the grid origin, m: the slab
// starts at row `first_j` of layer `first_k` and runs x fastest. Slabs
// hold < 2^24 nodes, so `divmod` is exact here.
fn slab_position(local: u32) -> vec3<f32> {
    let row_i = divmod(local, params.nx, params.inv_nx);
    let i = row_i.y;
    let k_j = divmod(params.first_j + row_i.x, params.ny, params.inv_ny);
    let j = k_j.y;
    let k = params.first_k + k_j.x;
    return vec3<f32>(f32(i) * params.spacing, f32(j) * params.spacing, f32(k) * params.spacing);
}

// Store this invocation's 7-bit mask; the workgroup's first quarter packs
// four nodes a word (byte n of the slab is node n). Called by every
// invocation of the workgroup (it holds a barrier).
fn store_masks(group: u32, lid: u32, mask: u32) {
    node_masks[lid] = mask;
    workgroupBarrier();
    let word = group * PACKED_WORDS + lid;
    if (lid < PACKED_WORDS && word * 4u < params.points) {
        let b = lid * 4u;
        masks[word] = node_masks[b] | (node_masks[b + 1u] << 8u) | (node_masks[b + 2u] << 16u) | (node_masks[b + 3u] << 24u);
    }
}

