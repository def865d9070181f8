// A field over the grid's (x, y) cells, coloured pixel by pixel into an
// rgba8uint storage texture. CPU twin: `render::colorize::colorize_cpu`
// (same integer pixel-to-cell mapping, same f32 arithmetic, same table).

struct Params {
    nx: u32,
    ny: u32,
    width: u32,
    height: u32,
    vmin: f32,
    inv_range: f32,
    // 0: continuous over the table; 1: categorical (entry = floor(v)).
    categorical: u32,
    lut_len: u32,
    // RGBA of empty (NaN) cells, packed little-endian.
    background: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> field: array<f32>;
@group(0) @binding(2) var<storage, read> lut: array<u32>;
@group(0) @binding(3) var image: texture_storage_2d<rgba8uint, write>;

// `colorize::color_of`. Empty cells are -1e30, not NaN: drivers may assume
// shaders see no NaN.
fn color_of(v: f32) -> u32 {
    if (v <= -1.0e29) {
        return params.background;
    }
    var entry: u32;
    if (params.categorical == 1u) {
        entry = u32(max(v, 0.0));
    } else {
        let t = clamp((v - params.vmin) * params.inv_range, 0.0, 1.0);
        entry = u32(t * 256.0);
    }
    return lut[min(entry, params.lut_len - 1u)];
}

@compute @workgroup_size(16, 16)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= params.width || id.y >= params.height) {
        return;
    }
    // `colorize::cell_of`.
    let i = (id.x * params.nx) / params.width;
    let j = params.ny - 1u - (id.y * params.ny) / params.height;
    let c = color_of(field[j * params.nx + i]);
    let rgba = vec4<u32>(c & 0xffu, (c >> 8u) & 0xffu, (c >> 16u) & 0xffu, c >> 24u);
    textureStore(image, vec2<i32>(i32(id.x), i32(id.y)), rgba);
}
