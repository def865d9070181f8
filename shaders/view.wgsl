// Perspective view of the dynamic workspace: the bitmask volume ray-marched
// voxel by voxel (Amanatides-Woo), shaded by face and coloured by height,
// with masts, pulleys and the ground. CPU twin: `render::view` (the same f32
// operations in the same order; read them side by side).

struct Params {
    // Camera position (xyz), tan of half the vertical field of view (w).
    eye: vec4<f32>,
    // Unit view direction (xyz), width / height (w).
    forward: vec4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
    // Centre of voxel (0, 0, 0) (xyz), voxel size (w), m.
    origin: vec4<f32>,
    light: vec4<f32>,
    // The first pulley_count are the rig's (3 to 16).
    pulleys: array<vec4<f32>, 16>,
    nx: u32,
    ny: u32,
    nz: u32,
    width: u32,
    height: u32,
    lut_len: u32,
    mast_radius: f32,
    pulley_radius: f32,
    z_color_max: f32,
    ground_margin: f32,
    pulley_count: u32,
    _pad0: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
// Four voxels' bitmasks per word (bits 1-6 all set: dynamic workspace).
@group(0) @binding(1) var<storage, read> volume: array<u32>;
@group(0) @binding(2) var<storage, read> lut: array<u32>;
@group(0) @binding(3) var image: texture_storage_2d<rgba8uint, write>;

// Bits 0–6: the static case and the six inertial ones (load.rs).
const DYNAMIC_WORKSPACE: u32 = 0x7fu;
const BACKGROUND: vec4<u32> = vec4<u32>(246u, 246u, 246u, 255u);
const MAST: vec4<u32> = vec4<u32>(120u, 120u, 130u, 255u);
const PULLEY: vec4<u32> = vec4<u32>(205u, 40u, 40u, 255u);
const GROUND: vec4<u32> = vec4<u32>(226u, 226u, 222u, 255u);
const GROUND_LINE: vec4<u32> = vec4<u32>(196u, 196u, 190u, 255u);
const GROUND_GRID_M: f32 = 5.0;

struct Hit {
    t: f32,
    color: vec4<u32>,
    normal: vec3<f32>,
    shaded: bool,
    found: bool,
}

fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

fn unpack(c: u32) -> vec4<u32> {
    return vec4<u32>(c & 0xffu, (c >> 8u) & 0xffu, (c >> 16u) & 0xffu, c >> 24u);
}

fn miss() -> Hit {
    var h: Hit;
    h.t = bitcast<f32>(0x7f800000u);
    h.color = BACKGROUND;
    h.normal = vec3<f32>(0.0, 0.0, 1.0);
    h.shaded = false;
    h.found = false;
    return h;
}

fn sign_i(v: f32) -> i32 {
    if (v > 0.0) {
        return 1;
    }
    if (v < 0.0) {
        return -1;
    }
    return 0;
}

// `view::march`.
fn march(eye: vec3<f32>, dir: vec3<f32>) -> Hit {
    let inf = bitcast<f32>(0x7f800000u);
    let s = params.origin.w;
    let n = vec3<i32>(i32(params.nx), i32(params.ny), i32(params.nz));
    let lo = params.origin.xyz - vec3<f32>(s * 0.5);
    let hi = lo + vec3<f32>(f32(params.nx) * s, f32(params.ny) * s, f32(params.nz) * s);
    let inv = vec3<f32>(1.0 / dir.x, 1.0 / dir.y, 1.0 / dir.z);
    let t1 = (lo - eye) * inv;
    let t2 = (hi - eye) * inv;
    let tmin = min(t1, t2);
    let tmax = max(t1, t2);
    let t_near = max(max(tmin.x, tmin.y), tmin.z);
    let t_far = min(min(tmax.x, tmax.y), tmax.z);
    if (!(t_near <= t_far) || t_far < 0.0) {
        return miss();
    }
    var axis = 2;
    if (tmin.x >= tmin.y && tmin.x >= tmin.z) {
        axis = 0;
    } else if (tmin.y >= tmin.z) {
        axis = 1;
    }
    let t_start = max(t_near, 0.0);
    let start = eye + dir * t_start;
    let step = vec3<i32>(sign_i(dir.x), sign_i(dir.y), sign_i(dir.z));
    let rel = (start - lo) * (1.0 / s);
    var cell = vec3<i32>(i32(floor(rel.x)), i32(floor(rel.y)), i32(floor(rel.z)));
    var t_next = vec3<f32>(0.0);
    var t_delta = vec3<f32>(0.0);
    for (var a = 0; a < 3; a++) {
        cell[a] = clamp(cell[a], 0, n[a] - 1);
        let boundary = lo[a] + f32(cell[a] + select(0, 1, step[a] > 0)) * s;
        t_next[a] = select(inf, (boundary - eye[a]) * inv[a], dir[a] != 0.0);
        t_delta[a] = select(inf, s * abs(inv[a]), dir[a] != 0.0);
    }
    var t = t_start;
    let steps = params.nx + params.ny + params.nz + 3u;
    for (var k = 0u; k < steps; k++) {
        let index = u32((cell.z * n.y + cell.y) * n.x + cell.x);
        let mask = (volume[index / 4u] >> (8u * (index % 4u))) & 0xffu;
        if ((mask & DYNAMIC_WORKSPACE) == DYNAMIC_WORKSPACE) {
            var normal = vec3<f32>(0.0);
            normal[axis] = -f32(step[axis]);
            let z = params.origin.z + f32(cell.z) * s;
            let entry = u32(clamp(z / params.z_color_max, 0.0, 1.0) * 256.0);
            var h: Hit;
            h.t = t;
            h.color = unpack(lut[min(entry, params.lut_len - 1u)]);
            h.normal = normal;
            h.shaded = true;
            h.found = true;
            return h;
        }
        if (t_next.x <= t_next.y && t_next.x <= t_next.z) {
            axis = 0;
        } else if (t_next.y <= t_next.z) {
            axis = 1;
        } else {
            axis = 2;
        }
        t = t_next[axis];
        cell[axis] += step[axis];
        if (cell[axis] < 0 || cell[axis] >= n[axis]) {
            return miss();
        }
        t_next[axis] += t_delta[axis];
    }
    return miss();
}

// `view::mast`.
fn mast(b: vec3<f32>, eye: vec3<f32>, dir: vec3<f32>) -> Hit {
    let ox = eye.x - b.x;
    let oy = eye.y - b.y;
    let a = dir.x * dir.x + dir.y * dir.y;
    let half_b = ox * dir.x + oy * dir.y;
    let c = ox * ox + oy * oy - params.mast_radius * params.mast_radius;
    let disc = half_b * half_b - a * c;
    if (!(a > 0.0) || disc < 0.0) {
        return miss();
    }
    let t = (-half_b - sqrt(disc)) / a;
    let z = eye.z + t * dir.z;
    if (t <= 0.0 || z < 0.0 || z > b.z) {
        return miss();
    }
    var h: Hit;
    h.t = t;
    h.color = MAST;
    h.normal = vec3<f32>(ox + t * dir.x, oy + t * dir.y, 0.0) * (1.0 / params.mast_radius);
    h.shaded = true;
    h.found = true;
    return h;
}

// `view::pulley`.
fn pulley(b: vec3<f32>, eye: vec3<f32>, dir: vec3<f32>) -> Hit {
    let oc = eye - b;
    let half_b = dot3(oc, dir);
    let c = dot3(oc, oc) - params.pulley_radius * params.pulley_radius;
    let disc = half_b * half_b - c;
    if (disc < 0.0) {
        return miss();
    }
    let t = -half_b - sqrt(disc);
    if (t <= 0.0) {
        return miss();
    }
    var h: Hit;
    h.t = t;
    h.color = PULLEY;
    h.normal = (oc + dir * t) * (1.0 / params.pulley_radius);
    h.shaded = true;
    h.found = true;
    return h;
}

fn on_line(v: f32) -> bool {
    let u = v / GROUND_GRID_M;
    return abs(u - floor(u + 0.5)) < 0.015;
}

// `view::ground`.
fn ground(eye: vec3<f32>, dir: vec3<f32>) -> Hit {
    if (!(dir.z < 0.0)) {
        return miss();
    }
    let t = -eye.z / dir.z;
    let q = eye + dir * t;
    let inf = bitcast<f32>(0x7f800000u);
    var lo = vec2<f32>(inf, inf);
    var hi = vec2<f32>(-inf, -inf);
    for (var i = 0u; i < params.pulley_count; i++) {
        lo = vec2<f32>(min(lo.x, params.pulleys[i].x), min(lo.y, params.pulleys[i].y));
        hi = vec2<f32>(max(hi.x, params.pulleys[i].x), max(hi.y, params.pulleys[i].y));
    }
    let m = params.ground_margin;
    if (q.x < lo.x - m || q.x > hi.x + m || q.y < lo.y - m || q.y > hi.y + m) {
        return miss();
    }
    var h: Hit;
    h.t = t;
    h.color = select(GROUND, GROUND_LINE, on_line(q.x) || on_line(q.y));
    h.normal = vec3<f32>(0.0, 0.0, 1.0);
    h.shaded = false;
    h.found = true;
    return h;
}

fn nearer(best: Hit, h: Hit) -> Hit {
    if (h.found && h.t < best.t) {
        return h;
    }
    return best;
}

@compute @workgroup_size(16, 16)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= params.width || id.y >= params.height) {
        return;
    }
    // `view::pixel`.
    let tan_half = params.eye.w;
    let aspect = params.forward.w;
    let sx = ((f32(id.x) + 0.5) / f32(params.width) * 2.0 - 1.0) * tan_half * aspect;
    let sy = (1.0 - (f32(id.y) + 0.5) / f32(params.height) * 2.0) * tan_half;
    let d0 = params.forward.xyz + params.right.xyz * sx + params.up.xyz * sy;
    let dir = d0 * (1.0 / sqrt(dot3(d0, d0)));
    let eye = params.eye.xyz;
    var best = miss();
    best = nearer(best, march(eye, dir));
    for (var i = 0u; i < params.pulley_count; i++) {
        let b = params.pulleys[i].xyz;
        best = nearer(best, mast(b, eye, dir));
        best = nearer(best, pulley(b, eye, dir));
    }
    best = nearer(best, ground(eye, dir));
    var color = best.color;
    if (best.shaded) {
        let lambert = max(dot3(best.normal, params.light.xyz), 0.0);
        let shade = 0.35 + 0.65 * lambert;
        color = vec4<u32>(
            u32(f32(color.x) * shade + 0.5),
            u32(f32(color.y) * shade + 0.5),
            u32(f32(color.z) * shade + 0.5),
            255u,
        );
    }
    textureStore(image, vec2<i32>(i32(id.x), i32(id.y)), color);
}
