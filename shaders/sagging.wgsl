// Workspace feasibility with heavy (sagging) cables: one slab of grid nodes,
// the seven load cases, in f32.
//
// One invocation per node. Its CPU twin is `backend::gpu::sagging_twin`:
// it takes what this shader gets (the `Params` block, the override
// constant, the workgroup counts), decodes node indices and packs masks as
// `main` does, and computes each node with `sagging_twin::node`; this file
// is a transliteration of that code, function for function and operation
// for operation, so read them side by side. tests/gpu_sag.rs holds every
// word this shader writes against the twin's, bit for bit.
//
// The algorithm is the f64 reference's (`physics::sagging`,
// `physics::catenary`): per cable, the interval [lo, hi] of horizontal
// tensions H within the limits (golden-section search for the least
// largest tension in ln H until one H is within t_max, then each end by
// the Illinois regula falsi, as the reference's search does; the lowest
// point at or above the ground) and, when a branch and bound
// needs it, V(H)'s inflection (Brent's method on V'(H), as the
// reference's); per load case, the vertices of the
// polygon P of H that make the horizontal force, a quick decision where Σ V
// at them straddles f_z, otherwise a depth-first branch and bound over boxes
// of H with linear bounds, on a private stack of STACK boxes and at most
// MAX_BOXES boxes a decision (either limit reached: held, as the reference
// does at its cap). exp and ln are our own (range reduction and
// polynomials in +, −, ×, /, comparisons and bit casts): WGSL's builtins
// have implementation-defined precision.
//
// So that no compiler can change a result (Mesa's NIR applies inexact
// algebra to SPIR-V that does not forbid it): no a·b + c·a sums with a
// shared factor, no constant·(x·constant) or constant + (x + constant)
// chains, no comparison of (a + b) with a, no builtin min, max, clamp, dot
// or transcendental, constants as exact f32 literals (a unit test reads
// them back against the twin's).
//
// Output: one byte per node (bit b: load case b held, the layout of
// `load::LoadCase`; the forces come in bit order), four nodes per u32 word;
// with WRITE_PROBE four words a node of digests and counts
// (`sagging_twin::Probe`).

struct Params {
    // Pulley exit points relative to the grid origin, m (w unused).
    pulleys: array<vec4<f32>, 4>,
    // Required cable force f of each load case, N, in bit order (w unused).
    forces: array<vec4<f32>, 7>,
    // Weight per metre w, N/m, and w/2.
    weight: f32,
    half_weight: f32,
    tension_min: f32,
    tension_max: f32,
    // τ, N: decisions are exact outside it.
    tolerance: f32,
    // How far outside a box a vertex of P may be computed, N.
    slack: f32,
    spacing: f32,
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
    // The grid origin's height, m (the ground is at 0).
    origin_z: f32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> masks: array<u32>;
@group(0) @binding(2) var<storage, read_write> probe: array<u32>;

override WRITE_PROBE: bool = false;


// Fixed sizes (`sagging_twin::COUNTS`).
const MAX_BOXES: u32 = 512u;
const STACK: u32 = 48u;
const GOLDEN_STEPS: u32 = 40u;
const INFLECTION_STEPS: u32 = 60u;
const ROOT_STEPS: u32 = 40u;

// Exact f32 values (`sagging_twin::CONSTANTS`).
const X_MAX: f32 = 24.0;
const SERIES_BELOW: f32 = 1.0;
const VERTICAL_SPAN: f32 = 9.9999997171806853657471947371959686279296875e-10;
const PARALLEL: f32 = 9.999999974752427078783512115478515625e-7;
const NARROW: f32 = 9.999999974752427078783512115478515625e-7;
const TINY: f32 = 1.0000000031710768509710513471352647538147514756461109453056224083411507308483123779296875e-30;
const GOLDEN: f32 = 0.61803400516510009765625;
const ROOT_WIDTH: f32 = 2.384185791015625e-7;
const ROOT_NUDGE: f32 = 1.1920928955078125e-7;
const GOLDEN_SMALL: f32 = 0.3819660246372222900390625;
const BRENT_TOL: f32 = 0.00000762939453125;
const SLOPE_ROUNDING: f32 = 0.00000999999974737875163555145263671875;
const INV_LN2: f32 = 1.44269502162933349609375;
const LN2_HI: f32 = 0.693359375;
const LN2_LO: f32 = -0.000212194441701285541057586669921875;
const SQRT2: f32 = 1.41421353816986083984375;
const EXP_ARG_MAX: f32 = 80.0;
const E3: f32 = 0.16666667163372039794921875;
const E4: f32 = 0.0416666679084300994873046875;
const E5: f32 = 0.008333333767950534820556640625;
const E6: f32 = 0.001388888922519981861114501953125;
const E7: f32 = 0.000198412701138295233249664306640625;
const L3: f32 = 0.666666686534881591796875;
const L5: f32 = 0.4000000059604644775390625;
const L7: f32 = 0.2857142984867095947265625;
const L9: f32 = 0.22222222387790679931640625;
const S1: f32 = 0.16666667163372039794921875;
const S2: f32 = 0.008333333767950534820556640625;
const S3: f32 = 0.000198412701138295233249664306640625;
const S4: f32 = 0.000002755731884462875314056873321533203125;
const S5: f32 = 2.50521079436794025241397321224212646484375e-8;
const D1: f32 = 0.3333333432674407958984375;
const D2: f32 = 0.0333333350718021392822265625;
const D3: f32 = 0.001190476235933601856231689453125;
const D4: f32 = 0.000022045855075703002512454986572265625;
const D5: f32 = 2.50521082989507704041898250579833984375e-7;
const C1: f32 = 0.5;
const C2: f32 = 0.0416666679084300994873046875;
const C3: f32 = 0.001388888922519981861114501953125;
const C4: f32 = 0.000024801587642286904156208038330078125;
const C5: f32 = 2.7557319981497130356729030609130859375e-7;

const FAIL_ABOVE: u32 = 1u;
const FAIL_OWN_WEIGHT: u32 = 2u;
const FAIL_SLACK: u32 = 3u;
const FAIL_GROUND: u32 = 4u;

// The four cables at this invocation's node, one vec4 a field.
struct Cables {
    dir_x: vec4<f32>,
    dir_y: vec4<f32>,
    span: vec4<f32>,
    rise: vec4<f32>,
    rise2: vec4<f32>,
    half_wd: vec4<f32>,
    lo: vec4<f32>,
    hi: vec4<f32>,
    inflection: vec4<f32>,
    vlo: vec4<f32>,
    vhi: vec4<f32>,
    // V and V' at lo and at hi (a cable that is not vertical).
    elo: vec4<f32>,
    ehi: vec4<f32>,
    slo: vec4<f32>,
    shi: vec4<f32>,
    // Bit i: cable i is vertical.
    vertical: u32,
}

var<private> cab: Cables;
// det of the (k, l) cables of each pair.
var<private> dets: array<f32, 6>;
// (i, j, k, l) of each pair, `sagging::PAIRS` order.
var<private> pairs: array<vec4<u32>, 6> = array<vec4<u32>, 6>(
    vec4<u32>(0u, 1u, 2u, 3u),
    vec4<u32>(0u, 2u, 1u, 3u),
    vec4<u32>(0u, 3u, 1u, 2u),
    vec4<u32>(1u, 2u, 0u, 3u),
    vec4<u32>(1u, 3u, 0u, 2u),
    vec4<u32>(2u, 3u, 0u, 1u),
);
// The branch and bound's boxes.
var<private> stack_lo: array<vec4<f32>, STACK>;
var<private> stack_hi: array<vec4<f32>, STACK>;
// The probe's counters (`SearchStats`).
var<private> st_boxes: u32;
var<private> st_depth: u32;
var<private> st_flags: u32;
var<private> st_digest: u32;
// Whether `cab.inflection` holds this node's inflections.
var<private> inflections_found: bool;
// Each cable's least slope V' on [lo, hi], once a case needs it.
var<private> least_slopes: vec4<f32>;
var<private> least_found: bool;

// `select(a, b, b < a)`.
fn min_of(a: f32, b: f32) -> f32 {
    return select(a, b, b < a);
}

fn max_of(a: f32, b: f32) -> f32 {
    return select(a, b, b > a);
}

fn mix(d: u32, v: u32) -> u32 {
    return ((d << 5u) | (d >> 27u)) ^ (v * 0x9e3779b1u);
}

fn is_vertical(i: u32) -> bool {
    return ((cab.vertical >> i) & 1u) != 0u;
}

// `sagging_twin::exp`.
fn exp_f(x_in: f32) -> f32 {
    let x = min_of(max_of(x_in, -EXP_ARG_MAX), EXP_ARG_MAX);
    let k = floor(x * INV_LN2 + 0.5);
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let p = 1.0 + r * (1.0 + r * (0.5 + r * (E3 + r * (E4 + r * (E5 + r * (E6 + r * E7))))));
    let scale = bitcast<f32>(u32(i32(k) + 127) << 23u);
    return p * scale;
}

// `sagging_twin::ln`.
fn ln_f(x: f32) -> f32 {
    let bits = bitcast<u32>(x);
    var e = i32(bits >> 23u) - 127;
    var m = bitcast<f32>((bits & 0x007fffffu) | 0x3f800000u);
    let big = m > SQRT2;
    m = select(m, m * 0.5, big);
    e = select(e, e + 1, big);
    let s = (m - 1.0) / (m + 1.0);
    let z = s * s;
    let poly = s * (2.0 + z * (L3 + z * (L5 + z * (L7 + z * L9))));
    let ef = f32(e);
    return ef * LN2_HI + (ef * LN2_LO + poly);
}

struct Hyperbolic {
    s: f32,
    ds: f32,
    cosh: f32,
    sinh: f32,
}

// `sagging_twin::hyperbolic`.
fn hyperbolic(x: f32) -> Hyperbolic {
    var y: Hyperbolic;
    if (x < SERIES_BELOW) {
        let x2 = x * x;
        y.s = 1.0 + x2 * (S1 + x2 * (S2 + x2 * (S3 + x2 * (S4 + x2 * S5))));
        y.ds = x * (D1 + x2 * (D2 + x2 * (D3 + x2 * (D4 + x2 * D5))));
        y.cosh = 1.0 + x2 * (C1 + x2 * (C2 + x2 * (C3 + x2 * (C4 + x2 * C5))));
        y.sinh = x * y.s;
    } else {
        let e = exp_f(x);
        let ei = 1.0 / e;
        y.sinh = (e - ei) * 0.5;
        y.cosh = (e + ei) * 0.5;
        y.s = y.sinh / x;
        y.ds = (x * y.cosh - y.sinh) / (x * x);
    }
    return y;
}

// One cable's geometry (`sagging_twin::Cable`).
struct Cat {
    span: f32,
    rise: f32,
    rise2: f32,
    half_wd: f32,
}

fn cat(i: u32) -> Cat {
    return Cat(cab.span[i], cab.rise[i], cab.rise2[i], cab.half_wd[i]);
}

fn catenary_x(c: Cat, h: f32) -> f32 {
    return min_of(c.half_wd / h, X_MAX);
}

struct State {
    vertical: f32,
    top: f32,
    platform: f32,
    highest: f32,
    lowest: f32,
}

// `Cable::parts`: the state with the pulley's tension and the
// intermediates its slopes need.
struct Parts {
    s: State,
    pulley: f32,
    x: f32,
    y: Hyperbolic,
    reach: f32,
    length: f32,
}

fn parts(c: Cat, h: f32) -> Parts {
    let x = catenary_x(c, h);
    let y = hyperbolic(x);
    let reach = c.span * y.s;
    let length = sqrt(c.rise2 + reach * reach);
    let a = c.rise * (y.cosh / y.sinh);
    let vertical = params.half_weight * (a - length);
    let top = params.half_weight * (a + length);
    let h2 = h * h;
    let platform = sqrt(h2 + vertical * vertical);
    let pulley = sqrt(h2 + top * top);
    var s: State;
    s.vertical = vertical;
    s.top = top;
    s.platform = platform;
    s.highest = max_of(platform, pulley);
    s.lowest = select(min_of(platform, pulley), h, vertical <= 0.0 && top >= 0.0);
    return Parts(s, pulley, x, y, reach, length);
}

// `Cable::state`.
fn state(c: Cat, h: f32) -> State {
    return parts(c, h).s;
}

// `State::drop`.
fn drop_below(s: State, h: f32) -> f32 {
    let inside = s.vertical <= 0.0 && s.top >= 0.0;
    return select(0.0, (s.vertical * s.vertical) / ((s.platform + h) * params.weight), inside);
}

fn vertical_force(c: Cat, h: f32) -> f32 {
    return state(c, h).vertical;
}

// `Cable::slope`.
fn slope(c: Cat, h: f32) -> f32 {
    let x = catenary_x(c, h);
    let y = hyperbolic(x);
    let reach = c.span * y.s;
    let length = sqrt(c.rise2 + reach * reach);
    let first = c.rise / (reach * y.s);
    let second = (x * x * reach * y.ds) / length;
    return first + select(second, 0.0, abs(second) < TINY);
}

// How far below the platform the node's cables may dip, m.
var<private> ground_room: f32;

// How far `h` is outside a limit (<= 0 inside): 0, the largest tension
// over t_max; 1, t_min over the lowest tension; 2, the lowest point's drop
// below the platform over ground_room.
fn excess(c: Cat, h: f32, test: u32) -> f32 {
    let s = state(c, h);
    if (test == 0u) {
        return s.highest - params.tension_max;
    }
    if (test == 1u) {
        return params.tension_min - s.lowest;
    }
    return drop_below(s, h) - ground_room;
}

// `sagging_twin::root`: the end of {excess <= 0} in [a, b] by the Illinois
// variant of regula falsi (the f64 reference's `catenary::root`), to
// ROOT_WIDTH of H; the smallest such H when `rising` is false (the excess
// falls through 0), the largest when it rises. A tension's excess is 0 at one
// point only, so a point where it is 0 is returned; the ground's (test 2) is
// 0 over a range and nearly linear in 1/H, so its secant is taken in 1/H.
fn root(c: Cat, a_in: f32, b_in: f32, test: u32, rising: bool) -> f32 {
    let ground = test == 2u;
    var a = a_in;
    var b = b_in;
    var ga = excess(c, a, test);
    var gb = excess(c, b, test);
    if (rising) {
        let t = a;
        a = b;
        b = t;
        let tg = ga;
        ga = gb;
        gb = tg;
    }
    if (ga <= 0.0) {
        return a;
    }
    if (gb > 0.0) {
        return b;
    }
    var side = 0;
    for (var n = 0u; n < ROOT_STEPS; n++) {
        if (abs(b - a) <= ROOT_WIDTH * max_of(abs(a), abs(b))) {
            break;
        }
        var m = 0.0;
        if (ground) {
            let ua = 1.0 / a;
            let ub = 1.0 / b;
            m = 1.0 / (ub - gb * (ub - ua) / (gb - ga));
        } else {
            m = b - gb * (b - a) / (gb - ga);
        }
        if (!(m > min_of(a, b) && m < max_of(a, b))) {
            m = 0.5 * (a + b);
        }
        let gm = excess(c, m, test);
        if (!ground && gm == 0.0) {
            // On the boundary itself: the secant would stay there and bisect.
            return m;
        }
        if (gm > 0.0) {
            a = m;
            ga = gm;
            if (side == -1) {
                gb = gb * 0.5;
            }
            side = -1;
        } else {
            b = m;
            gb = gm;
            if (side == 1) {
                ga = ga * 0.5;
            }
            side = 1;
        }
    }
    return b;
}

// `Sloped`: the state with the pulley's tension and the slopes the interval
// searches step on.
struct Sloped {
    s: State,
    pulley: f32,
    dv: f32,
    dtop: f32,
}

// `Cable::sloped`.
fn sloped(c: Cat, h: f32) -> Sloped {
    let p = parts(c, h);
    let first = c.rise / (p.reach * p.y.s);
    var second = (p.x * p.x * p.reach * p.y.ds) / p.length;
    second = select(second, 0.0, abs(second) < TINY);
    return Sloped(p.s, p.pulley, first + second, first - second);
}

// Whether x is neither infinite nor NaN (`f32::is_finite`).
fn is_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

// The interval searches' function and slope at h (`Sloped`'s): test 0,
// the largest tension over t_max; 1, t_min over the lowest tension; 2, the
// ground's depth over ground_room.
fn search_g(c: Cat, h: f32, test: u32) -> vec2<f32> {
    let e = sloped(c, h);
    if (test == 0u) {
        let slope = select((h + e.s.vertical * e.dv) / e.s.platform, (h + e.s.top * e.dtop) / e.pulley, e.pulley >= e.s.platform);
        return vec2<f32>(e.s.highest - params.tension_max, slope);
    }
    if (test == 1u) {
        let end = select((h + e.s.top * e.dtop) / e.pulley, (h + e.s.vertical * e.dv) / e.s.platform, e.s.platform <= e.pulley);
        let slope = select(end, 1.0, e.s.vertical <= 0.0 && e.s.top >= 0.0);
        return vec2<f32>(params.tension_min - e.s.lowest, -slope);
    }
    let room = ground_room;
    let inside_span = e.s.vertical <= 0.0 && e.s.top >= 0.0;
    let depth = (e.s.vertical * e.s.vertical) / ((e.s.platform + h) * params.weight);
    let slope = (e.s.vertical * (e.dv - e.s.vertical / (e.s.platform + h))) / (e.s.platform * params.weight);
    if (room > 0.0) {
        if (inside_span) {
            return vec2<f32>(depth - room, slope);
        }
        if (e.s.vertical > 0.0) {
            return vec2<f32>(-depth - room, -slope);
        }
        return vec2<f32>(-room, 0.0);
    }
    if (e.s.vertical > 0.0 || inside_span) {
        return vec2<f32>(-e.s.vertical, -e.dv);
    }
    return vec2<f32>(-room, 0.0);
}

// `roots::middle`.
fn middle(a: f32, b: f32) -> f32 {
    if (a > 0.0 && b > 0.0 && max_of(a, b) > 4.0 * min_of(a, b)) {
        return sqrt(a * b);
    }
    return 0.5 * (a + b);
}

// `roots::NewtonBracketed` at f32: the boundary of {g <= 0} between
// `inside` and `outside` by Newton's steps on search `test`, kept in the
// bracket (in 1/H where `reciprocal`).
fn newton_bracketed(c: Cat, inside: f32, outside: f32, start: f32, test: u32, reciprocal: bool) -> f32 {
    var a = inside;
    var b = outside;
    var x = middle(a, b);
    if (start >= min_of(a, b) && start <= max_of(a, b)) {
        x = start;
    }
    var width = abs(b - a);
    var step_then = bitcast<f32>(0x7f800000u);
    var steps = 0u;
    loop {
        let g = search_g(c, x, test);
        let gx = g.x;
        if (gx <= 0.0) {
            a = x;
        } else {
            b = x;
        }
        if (abs(b - a) <= ROOT_WIDTH * max_of(abs(a), abs(b))) {
            return a;
        }
        let step = gx / g.y;
        var next = x - step;
        if (reciprocal) {
            next = x / (1.0 + step / x);
        }
        if (abs(step) <= ROOT_WIDTH * abs(x)) {
            if (gx <= 0.0) {
                return x;
            }
            // The root is within a few ulps: confirm a point inside it.
            next = x + ROOT_WIDTH * abs(x) * select(1.0, -1.0, (a - x) < 0.0);
        }
        if (steps % 3u == 2u) {
            let now = abs(b - a);
            if (now > 0.5 * width && abs(step) > 0.5 * step_then) {
                next = middle(a, b);
            }
            width = now;
            step_then = abs(step);
        }
        if (next > min_of(a, b) && next < max_of(a, b)) {
            x = next;
        } else {
            x = middle(a, b);
        }
        steps += 1u;
        if (steps == ROOT_STEPS) {
            break;
        }
    }
    return a;
}

// `roots::NewtonFromAbove` at f32 on the largest tension's excess: the
// upper root from `start`, or -1 where the steps do not find it.
fn newton_from_above(c: Cat, lo: f32, hi: f32, start: f32) -> f32 {
    var x = start;
    var inside = 0.0;
    var has_inside = false;
    for (var n = 0u; n < ROOT_STEPS; n++) {
        let g = search_g(c, x, 0u);
        let gx = g.x;
        let slope = g.y;
        if (gx <= 0.0) {
            inside = x;
            has_inside = true;
            if (slope <= 0.0) {
                return -1.0;
            }
        }
        if (!(slope > 0.0) || !is_finite(gx)) {
            return -1.0;
        }
        let step = gx / slope;
        if (abs(step) <= ROOT_WIDTH * abs(x)) {
            if (gx <= 0.0) {
                return x;
            }
            // The root is a few ulps below.
            for (var k = 0u; k < 6u; k++) {
                let p = x - ROOT_NUDGE * f32(1u << k) * abs(x);
                if (search_g(c, p, 0u).x <= 0.0) {
                    return p;
                }
            }
            return -1.0;
        }
        let next = x - step;
        if (!(next > lo && next < hi)) {
            return -1.0;
        }
        if (has_inside && next < inside) {
            return -1.0;
        }
        x = next;
    }
    return -1.0;
}

// `Pose::interval` (with `ground_room` set): x = (lo, hi) and z = 0, or
// z = the failure code.
fn interval(c: Cat) -> vec3<f32> {
    let t_max = params.tension_max;
    let t_min = params.tension_min;
    let floor_h = c.half_wd / X_MAX;
    let chord = sqrt(c.span * c.span + c.rise2);
    // The straight cable's H at t_max, less half the weight of its rise.
    let start = min_of(max_of((t_max - params.half_weight * abs(c.rise)) * c.span / chord, 2.0 * floor_h), t_max);
    let hi = newton_from_above(c, floor_h, t_max, start);
    if (hi < 0.0) {
        return interval_by_search(c);
    }
    let at_hi = state(c, hi);
    if (t_min - at_hi.lowest > 0.0) {
        return vec3<f32>(0.0, 0.0, f32(FAIL_SLACK));
    }
    if (drop_below(at_hi, hi) - ground_room > 0.0) {
        return vec3<f32>(0.0, 0.0, f32(FAIL_GROUND));
    }
    var t_lo = floor_h;
    if (!(t_min <= 0.0)) {
        let start_lo = min_of(max_of(t_min * c.span / chord, floor_h), hi);
        t_lo = newton_bracketed(c, hi, floor_h, start_lo, 1u, false);
    }
    var lo = t_lo;
    if (drop_below(state(c, t_lo), t_lo) - ground_room > 0.0) {
        // The parabola's estimate of the floor.
        let room = ground_room;
        let root_sum = sqrt(max_of(room + c.rise, 0.0)) + sqrt(room);
        let estimate = (params.weight * c.span * c.span) / (2.0 * (root_sum * root_sum));
        let start_ground = select(t_lo, min_of(max_of(estimate, t_lo), hi), is_finite(estimate));
        lo = newton_bracketed(c, hi, t_lo, start_ground, 2u, room > 0.0);
    }
    if (state(c, lo).highest > t_max) {
        // The slack root of the largest tension lies between the two.
        lo = root(c, lo, hi, 0u, false);
    }
    return vec3<f32>(lo, hi, 0.0);
}

// `Pose::interval_by_search` (with `ground_room` set): x = (lo, hi) and
// z = 0, or z = the failure code.
fn interval_by_search(c: Cat) -> vec3<f32> {
    let t_max = params.tension_max;
    let floor_h = c.half_wd / X_MAX;
    var a = ln_f(floor_h);
    var b = ln_f(max_of(t_max, 2.0 * floor_h));
    var lc = b - GOLDEN * (b - a);
    var ld = a + GOLDEN * (b - a);
    var fc = state(c, exp_f(lc)).highest;
    var fd = state(c, exp_f(ld)).highest;
    for (var n = 0u; n < GOLDEN_STEPS; n++) {
        // Any H within t_max separates the two roots.
        if (min_of(fc, fd) <= t_max) {
            break;
        }
        let left = fc < fd;
        if (left) {
            b = ld;
            ld = lc;
            fd = fc;
        } else {
            a = lc;
            lc = ld;
            fc = fd;
        }
        let q = select(a + GOLDEN * (b - a), b - GOLDEN * (b - a), left);
        let fq = state(c, exp_f(q)).highest;
        if (left) {
            lc = q;
            fc = fq;
        } else {
            ld = q;
            fd = fq;
        }
    }
    let best_left = fc < fd;
    let h_best = exp_f(select(ld, lc, best_left));
    let t_best = select(fd, fc, best_left);
    if (t_best > t_max) {
        return vec3<f32>(0.0, 0.0, f32(FAIL_OWN_WEIGHT));
    }
    // The upper end first, then the t_min root below it, and the slack
    // root of the largest tension only where t_min's lies beyond it (the
    // reference's order: the slack side is steep and seldom binds).
    let hi_t = root(c, h_best, t_max, 0u, true);
    let t_min = params.tension_min;
    if (state(c, hi_t).lowest < t_min) {
        return vec3<f32>(0.0, 0.0, f32(FAIL_SLACK));
    }
    var lo = root(c, floor_h, hi_t, 1u, false);
    if (state(c, lo).highest > t_max) {
        lo = root(c, lo, h_best, 0u, false);
    }
    // `Catenary::clearance_floor`: the drop decreases with H.
    if (excess(c, hi_t, 2u) > 0.0) {
        return vec3<f32>(0.0, 0.0, f32(FAIL_GROUND));
    }
    return vec3<f32>(root(c, lo, hi_t, 2u, false), hi_t, 0.0);
}

// `SignBit::sign_negative`: the sign bit, so that -0 counts as negative.
fn sign_negative(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x80000000u) != 0u;
}

// `Pose::inflection`: `physics::minimum::brent_minimum` on V'.
fn inflection(c: Cat, lo: f32, hi: f32) -> f32 {
    if (hi <= lo) {
        return lo;
    }
    // Brent's method for the minimum of V', as `Catenary::inflection`.
    var a = lo;
    var b = hi;
    var x = a + GOLDEN_SMALL * (b - a);
    var w = x;
    var v = x;
    var fx = slope(c, x);
    var fw = fx;
    var fv = fx;
    var d = 0.0;
    var e = 0.0;
    for (var n = 0u; n < INFLECTION_STEPS; n++) {
        let middle = 0.5 * (a + b);
        let tol = BRENT_TOL * abs(x) + TINY;
        if (abs(x - middle) <= 2.0 * tol - 0.5 * (b - a)) {
            break;
        }
        var golden = true;
        if (abs(e) > tol) {
            let r = (x - w) * (fx - fv);
            let q0 = (x - v) * (fx - fw);
            var p = (x - v) * q0 - (x - w) * r;
            var q = 2.0 * (q0 - r);
            if (q > 0.0) {
                p = -p;
            } else {
                q = -q;
            }
            if (abs(p) < abs(0.5 * q * e) && p > q * (a - x) && p < q * (b - x)) {
                e = d;
                d = p / q;
                if (x + d - a < 2.0 * tol || b - (x + d) < 2.0 * tol) {
                    d = select(tol, -tol, sign_negative(middle - x));
                }
                golden = false;
            }
        }
        if (golden) {
            e = select(b - x, a - x, x >= middle);
            d = GOLDEN_SMALL * e;
        }
        var u = x + d;
        if (!(abs(d) >= tol)) {
            u = x + select(tol, -tol, sign_negative(d));
        }
        let fu = slope(c, u);
        if (fu <= fx) {
            if (u >= x) {
                a = x;
            } else {
                b = x;
            }
            v = w;
            fv = fw;
            w = x;
            fw = fx;
            x = u;
            fx = fu;
        } else {
            if (u < x) {
                a = u;
            } else {
                b = u;
            }
            if (fu <= fw || w == x) {
                v = w;
                fv = fw;
                w = u;
                fw = fu;
            } else if (fu <= fv || v == x || v == w) {
                v = u;
                fv = fu;
            }
        }
    }
    let m = x;
    if (m - lo <= NARROW * hi) {
        return lo;
    }
    if (hi - m <= NARROW * hi) {
        return hi;
    }
    return m;
}

// `Pose::new` at node position x (relative to the grid origin): fills
// `cab` and `dets`; returns (failure code, cables' digest).
fn setup(x: vec3<f32>) -> vec2<u32> {
    var fail = 0u;
    var digest = 0u;
    cab.vertical = 0u;
    for (var i = 0u; i < 4u; i++) {
        let to = params.pulleys[i].xyz - x;
        let span = sqrt(to.x * to.x + to.y * to.y);
        let rise = to.z;
        cab.span[i] = span;
        cab.rise[i] = rise;
        cab.rise2[i] = rise * rise;
        cab.dir_x[i] = 0.0;
        cab.dir_y[i] = 0.0;
        cab.half_wd[i] = 0.0;
        cab.lo[i] = 0.0;
        cab.hi[i] = 0.0;
        cab.inflection[i] = 0.0;
        cab.vlo[i] = 0.0;
        cab.vhi[i] = 0.0;
        cab.elo[i] = 0.0;
        cab.ehi[i] = 0.0;
        cab.slo[i] = 0.0;
        cab.shi[i] = 0.0;
        var code = 0u;
        if (span < VERTICAL_SPAN) {
            let t_min = max_of(params.tension_min, 0.0);
            let top = params.tension_max - params.weight * rise;
            cab.vertical = cab.vertical | (1u << i);
            cab.vlo[i] = t_min;
            cab.vhi[i] = top;
            if (rise <= 0.0) {
                code = FAIL_ABOVE;
            } else if (t_min > top) {
                code = FAIL_OWN_WEIGHT;
            }
        } else {
            let inv = 1.0 / span;
            cab.dir_x[i] = to.x * inv;
            cab.dir_y[i] = to.y * inv;
            cab.half_wd[i] = params.half_weight * span;
            ground_room = max_of(params.origin_z + x.z, 0.0);
            let c = cat(i);
            let r = interval(c);
            if (r.z != 0.0) {
                code = u32(r.z);
            } else {
                // The inflection is found when a branch and bound needs it.
                cab.lo[i] = r.x;
                cab.hi[i] = r.y;
                cab.elo[i] = vertical_force(c, r.x);
                cab.ehi[i] = vertical_force(c, r.y);
                cab.slo[i] = slope(c, r.x);
                cab.shi[i] = slope(c, r.y);
            }
        }
        digest = mix(digest, bitcast<u32>(cab.lo[i]));
        digest = mix(digest, bitcast<u32>(cab.hi[i]));
        digest = mix(digest, bitcast<u32>(cab.vlo[i]));
        digest = mix(digest, bitcast<u32>(cab.vhi[i]));
        if (code != 0u) {
            fail = code | (i << 4u);
            break;
        }
    }
    digest = mix(digest, fail);
    for (var p = 0u; p < 6u; p++) {
        let k = pairs[p].z;
        let l = pairs[p].w;
        dets[p] = cab.dir_x[k] * cab.dir_y[l] - cab.dir_y[k] * cab.dir_x[l];
    }
    return vec2<u32>(fail, digest);
}

// `Pose::find_inflections`: once per node, before its first branch and bound.
fn find_inflections() {
    if (inflections_found) {
        return;
    }
    inflections_found = true;
    for (var i = 0u; i < 4u; i++) {
        if (!is_vertical(i)) {
            cab.inflection[i] = inflection(cat(i), cab.lo[i], cab.hi[i]);
            st_digest = mix(st_digest, bitcast<u32>(cab.inflection[i]));
        }
    }
}

// `Pose::signed_value`.
fn signed_value(i: u32, h: f32, sign: f32) -> f32 {
    if (is_vertical(i)) {
        return select(-cab.vlo[i], cab.vhi[i], sign > 0.0);
    }
    return sign * vertical_force(cat(i), h);
}

// `Pose::bound`: (s, k) of the line s·H + k.
fn bound(i: u32, a: f32, b: f32, sign: f32) -> vec2<f32> {
    if (is_vertical(i)) {
        return vec2<f32>(0.0, signed_value(i, 0.0, sign));
    }
    let c = cat(i);
    if (b - a <= NARROW * b) {
        return vec2<f32>(0.0, sign * vertical_force(c, b));
    }
    let concave = b <= cab.inflection[i];
    if (concave == (sign > 0.0)) {
        let m = 0.5 * (a + b);
        let s = sign * slope(c, m);
        return vec2<f32>(s, sign * vertical_force(c, m) - s * m);
    }
    let va = vertical_force(c, a);
    let vb = vertical_force(c, b);
    let s = sign * (vb - va) / (b - a);
    return vec2<f32>(s, sign * va - s * a);
}

struct Vertex {
    ok: bool,
    h: vec4<f32>,
}

// One candidate of `Pose::vertices`: pair `pair` (|det| ≥ PARALLEL checked
// by the caller), corner `corner` of the box (lo, hi).
fn vertex(lo: vec4<f32>, hi: vec4<f32>, fxy: vec2<f32>, pair: u32, corner: u32) -> Vertex {
    var v: Vertex;
    v.ok = false;
    let q = pairs[pair];
    let i = q.x;
    let j = q.y;
    let k = q.z;
    let l = q.w;
    let upper_i = (corner & 1u) != 0u;
    let upper_j = (corner & 2u) != 0u;
    if ((upper_i && lo[i] == hi[i]) || (upper_j && lo[j] == hi[j])) {
        return v;
    }
    let det = dets[pair];
    let slack = params.slack;
    let hi_i = select(lo[i], hi[i], upper_i);
    let hi_j = select(lo[j], hi[j], upper_j);
    let rx = (fxy.x - hi_i * cab.dir_x[i]) - hi_j * cab.dir_x[j];
    let ry = (fxy.y - hi_i * cab.dir_y[i]) - hi_j * cab.dir_y[j];
    let hk = (rx * cab.dir_y[l] - ry * cab.dir_x[l]) / det;
    let hl = (cab.dir_x[k] * ry - cab.dir_y[k] * rx) / det;
    if (hk < lo[k] - slack || hk > hi[k] + slack || hl < lo[l] - slack || hl > hi[l] + slack) {
        return v;
    }
    var h = vec4<f32>(0.0);
    h[i] = hi_i;
    h[j] = hi_j;
    h[k] = min_of(max_of(hk, lo[k]), hi[k]);
    h[l] = min_of(max_of(hl, lo[l]), hi[l]);
    v.ok = true;
    v.h = h;
    return v;
}

struct Best {
    found: bool,
    value: f32,
    h: vec4<f32>,
}

// `Pose::best_vertex` for the lines (ls[i]·H_i + lk[i]).
fn best_vertex(lo: vec4<f32>, hi: vec4<f32>, fxy: vec2<f32>, ls: vec4<f32>, lk: vec4<f32>) -> Best {
    var best: Best;
    best.found = false;
    best.value = 0.0;
    best.h = vec4<f32>(0.0);
    for (var pair = 0u; pair < 6u; pair++) {
        if (abs(dets[pair]) < PARALLEL) {
            continue;
        }
        for (var corner = 0u; corner < 4u; corner++) {
            let vx = vertex(lo, hi, fxy, pair, corner);
            if (!vx.ok) {
                continue;
            }
            let h = vx.h;
            var v = ls[0] * h[0] + lk[0];
            v += ls[1] * h[1] + lk[1];
            v += ls[2] * h[2] + lk[2];
            v += ls[3] * h[3] + lk[3];
            if (!best.found || v > best.value) {
                best.found = true;
                best.value = v;
                best.h = h;
            }
        }
    }
    return best;
}

// The `held` exit of a search.
fn held(visited: u32, why: u32, value: f32) -> bool {
    st_boxes += visited;
    st_flags = st_flags | why;
    st_digest = mix(mix(st_digest, bitcast<u32>(value)), visited);
    return true;
}

// `Pose::search`: is sign·Σ V ≥ target somewhere on P (within τ)?
fn search(full_lo: vec4<f32>, full_hi: vec4<f32>, fxy: vec2<f32>, sign: f32, goal: f32) -> bool {
    let tol = params.tolerance;
    stack_lo[0] = full_lo;
    stack_hi[0] = full_hi;
    var sp = 1u;
    var visited = 0u;
    while (sp > 0u) {
        if (visited >= MAX_BOXES) {
            return held(visited, 0x100u, 0.0);
        }
        sp -= 1u;
        let lo = stack_lo[sp];
        let hi = stack_hi[sp];
        visited += 1u;
        // A cable straddling its inflection: split there first.
        var straddle = 4u;
        for (var i = 0u; i < 4u; i++) {
            if (!is_vertical(i) && lo[i] < cab.inflection[i] && cab.inflection[i] < hi[i]) {
                straddle = i;
                break;
            }
        }
        if (straddle < 4u) {
            if (sp + 2u > STACK) {
                return held(visited, 0x200u, 0.0);
            }
            var left_hi = hi;
            var right_lo = lo;
            left_hi[straddle] = cab.inflection[straddle];
            right_lo[straddle] = cab.inflection[straddle];
            stack_lo[sp] = right_lo;
            stack_hi[sp] = hi;
            stack_lo[sp + 1u] = lo;
            stack_hi[sp + 1u] = left_hi;
            sp += 2u;
            st_depth = max(st_depth, sp);
            continue;
        }
        var ls = vec4<f32>(0.0);
        var lk = vec4<f32>(0.0);
        for (var i = 0u; i < 4u; i++) {
            let line = bound(i, lo[i], hi[i], sign);
            ls[i] = line.x;
            lk[i] = line.y;
        }
        let best = best_vertex(lo, hi, fxy, ls, lk);
        if (!best.found) {
            continue;
        }
        let upper = best.value;
        let h = best.h;
        var vals = vec4<f32>(0.0);
        for (var i = 0u; i < 4u; i++) {
            vals[i] = signed_value(i, h[i], sign);
        }
        let value = ((vals[0] + vals[1]) + vals[2]) + vals[3];
        if (value >= goal) {
            return held(visited, 0u, value);
        }
        if (upper < goal) {
            continue;
        }
        if (upper - value <= tol) {
            return held(visited, 0u, upper);
        }
        // Split the cable whose bound is loosest at the vertex.
        var split = 4u;
        var widest = 0.0;
        for (var i = 0u; i < 4u; i++) {
            if (is_vertical(i) || hi[i] - lo[i] <= NARROW * hi[i]) {
                continue;
            }
            let gap = (ls[i] * h[i] + lk[i]) - vals[i];
            if (split == 4u || gap >= widest) {
                split = i;
                widest = gap;
            }
        }
        if (split == 4u) {
            return held(visited, 0x400u, upper);
        }
        if (sp + 2u > STACK) {
            return held(visited, 0x200u, upper);
        }
        let mid = 0.5 * (lo[split] + hi[split]);
        var left_hi = hi;
        var right_lo = lo;
        left_hi[split] = mid;
        right_lo[split] = mid;
        // The half holding the vertex first.
        if (h[split] <= mid) {
            stack_lo[sp] = right_lo;
            stack_hi[sp] = hi;
            stack_lo[sp + 1u] = lo;
            stack_hi[sp + 1u] = left_hi;
        } else {
            stack_lo[sp] = lo;
            stack_hi[sp] = left_hi;
            stack_lo[sp + 1u] = right_lo;
            stack_hi[sp + 1u] = hi;
        }
        sp += 2u;
        st_depth = max(st_depth, sp);
    }
    st_boxes += visited;
    st_digest = mix(st_digest, visited);
    return false;
}

// `Pose::end_bounds`: bounds (lower, upper) of V_i(h) from the ends of its
// interval: the tangents there and the chord enclose a V that is concave
// then convex.
fn end_bounds(i: u32, h: f32) -> vec2<f32> {
    let lo = cab.lo[i];
    let hi = cab.hi[i];
    if (h == lo) {
        return vec2<f32>(cab.elo[i], cab.elo[i]);
    }
    if (h == hi) {
        return vec2<f32>(cab.ehi[i], cab.ehi[i]);
    }
    let chord = cab.elo[i] + (cab.ehi[i] - cab.elo[i]) * ((h - lo) / (hi - lo));
    let from_lo = cab.elo[i] + cab.slo[i] * (h - lo);
    let from_hi = cab.ehi[i] - cab.shi[i] * (hi - h);
    return vec2<f32>(min_of(from_hi, chord), max_of(from_lo, chord));
}

// `Pose::decide_by_ends`: 1 held, 0 not held, 2 open, from the cables' ends
// alone (no V at a vertex): Σ V beyond its values at the box's ends where
// every cable rises to its pulley (each V then increases with H), then the
// vertices' end bounds bracketing f_z by half of τ.
fn decide_by_ends(fxy: vec2<f32>, fz: f32) -> u32 {
    var rising = true;
    var end_top = 0.0;
    var end_bottom = 0.0;
    for (var i = 0u; i < 4u; i++) {
        if (is_vertical(i)) {
            end_top += cab.vhi[i];
            end_bottom += cab.vlo[i];
        } else {
            rising = rising && cab.rise[i] >= 0.0;
            end_top += cab.ehi[i];
            end_bottom += cab.elo[i];
        }
    }
    if (rising && (fz > end_top || fz < end_bottom)) {
        st_digest = mix(st_digest, 0xfffffffeu);
        return 0u;
    }
    var any = false;
    var top = 0.0;
    var bottom = 0.0;
    for (var pair = 0u; pair < 6u; pair++) {
        if (abs(dets[pair]) < PARALLEL) {
            continue;
        }
        for (var corner = 0u; corner < 4u; corner++) {
            let vx = vertex(cab.lo, cab.hi, fxy, pair, corner);
            if (!vx.ok) {
                continue;
            }
            var up = 0.0;
            var down = 0.0;
            for (var i = 0u; i < 4u; i++) {
                if (is_vertical(i)) {
                    up += cab.vhi[i];
                    down += cab.vlo[i];
                } else {
                    let b = end_bounds(i, vx.h[i]);
                    up += b.x;
                    down += b.y;
                }
            }
            if (!any || up > top) {
                top = up;
            }
            if (!any || down < bottom) {
                bottom = down;
            }
            any = true;
        }
    }
    if (!any) {
        st_digest = mix(st_digest, 0xffffffffu);
        return 0u;
    }
    let margin = 0.5 * params.tolerance;
    if (top >= fz + margin && bottom <= fz - margin) {
        st_digest = mix(mix(st_digest, bitcast<u32>(top)), bitcast<u32>(bottom));
        return 1u;
    }
    return 2u;
}

// `Cable::least_slope`: a lower bound of V' on [a, b] from its two ends (the
// reference's `Catenary::least_slope_on`): h/(d·S²) at the larger x (H = a)
// where h > 0, else at H = b, plus x²·d·S·S'/L at H = b; less
// SLOPE_ROUNDING of it for f32's rounding.
fn least_slope(c: Cat, a: f32, b: f32) -> f32 {
    let xa = catenary_x(c, a);
    let ya = hyperbolic(xa);
    let reach_a = c.span * ya.s;
    let first_a = c.rise / (reach_a * ya.s);
    let xb = catenary_x(c, b);
    let yb = hyperbolic(xb);
    let reach_b = c.span * yb.s;
    let length_b = sqrt(c.rise2 + reach_b * reach_b);
    let first_b = c.rise / (reach_b * yb.s);
    let second_b = (xb * xb * reach_b * yb.ds) / length_b;
    let first = select(first_b, first_a, c.rise > 0.0);
    return (first + second_b) - SLOPE_ROUNDING * (abs(first) + abs(second_b));
}

// `Pose::find_least_slopes`: once per node, before its first slope bound.
fn find_least_slopes() {
    if (least_found) {
        return;
    }
    least_found = true;
    for (var i = 0u; i < 4u; i++) {
        if (is_vertical(i)) {
            least_slopes[i] = 0.0;
        } else {
            least_slopes[i] = least_slope(cat(i), cab.lo[i], cab.hi[i]);
        }
    }
}

// `Pose::beyond_slope_bound`: is f_z beyond what Σ V can reach on P (above
// its top where `up`, else below its bottom) by the least slopes' linear
// bounds V(hi) - s·(hi - H) >= V(H) >= V(lo) + s·(H - lo), by half of τ?
fn beyond_slope_bound(fxy: vec2<f32>, fz: f32, up: bool) -> bool {
    find_least_slopes();
    var base = 0.0;
    for (var i = 0u; i < 4u; i++) {
        if (is_vertical(i)) {
            base += select(cab.vlo[i], cab.vhi[i], up);
        } else {
            base += select(cab.elo[i] - least_slopes[i] * cab.lo[i], cab.ehi[i] - least_slopes[i] * cab.hi[i], up);
        }
    }
    var any = false;
    var best = 0.0;
    for (var pair = 0u; pair < 6u; pair++) {
        if (abs(dets[pair]) < PARALLEL) {
            continue;
        }
        for (var corner = 0u; corner < 4u; corner++) {
            let vx = vertex(cab.lo, cab.hi, fxy, pair, corner);
            if (!vx.ok) {
                continue;
            }
            var lin = 0.0;
            for (var i = 0u; i < 4u; i++) {
                lin += least_slopes[i] * vx.h[i];
            }
            if (!any || select((lin < best), (lin > best), up)) {
                best = lin;
            }
            any = true;
        }
    }
    if (!any) {
        return false;
    }
    let margin = 0.5 * params.tolerance;
    if (up) {
        return base + best + margin < fz;
    }
    return base + best - margin > fz;
}

// `Pose::holds`.
fn holds(f: vec4<f32>) -> bool {
    let fxy = f.xy;
    let fz = f.z;
    let by_ends = decide_by_ends(fxy, fz);
    if (by_ends != 2u) {
        return by_ends == 1u;
    }
    let full_lo = cab.lo;
    let full_hi = cab.hi;
    var found = false;
    var top = 0.0;
    var bottom = 0.0;
    for (var pair = 0u; pair < 6u; pair++) {
        if (abs(dets[pair]) < PARALLEL) {
            continue;
        }
        for (var corner = 0u; corner < 4u; corner++) {
            let vx = vertex(full_lo, full_hi, fxy, pair, corner);
            if (!vx.ok) {
                continue;
            }
            var v = vec4<f32>(0.0);
            for (var i = 0u; i < 4u; i++) {
                if (!is_vertical(i)) {
                    v[i] = vertical_force(cat(i), vx.h[i]);
                }
            }
            var up = select(v[0], cab.vhi[0], is_vertical(0u));
            var down = select(v[0], cab.vlo[0], is_vertical(0u));
            for (var i = 1u; i < 4u; i++) {
                up += select(v[i], cab.vhi[i], is_vertical(i));
                down += select(v[i], cab.vlo[i], is_vertical(i));
            }
            if (!found || up > top) {
                top = up;
            }
            if (!found || down < bottom) {
                bottom = down;
            }
            found = true;
        }
    }
    if (!found) {
        st_digest = mix(st_digest, 0xffffffffu);
        return false;
    }
    st_digest = mix(mix(st_digest, bitcast<u32>(top)), bitcast<u32>(bottom));
    if (!(top >= fz)) {
        if (beyond_slope_bound(fxy, fz, true)) {
            st_digest = mix(st_digest, 0xfffffffdu);
            return false;
        }
        st_flags += 1u << 16u;
        find_inflections();
        if (!search(full_lo, full_hi, fxy, 1.0, fz)) {
            return false;
        }
    }
    if (!(bottom <= fz)) {
        if (beyond_slope_bound(fxy, fz, false)) {
            st_digest = mix(st_digest, 0xfffffffdu);
            return false;
        }
        st_flags += 1u << 16u;
        find_inflections();
        if (!search(full_lo, full_hi, fxy, -1.0, -fz)) {
            return false;
        }
    }
    return true;
}

struct NodeResult {
    mask: u32,
    probe: vec4<u32>,
}

// `sagging_twin::node` at node `local` of the slab.
fn evaluate(local: u32) -> NodeResult {
    let x = slab_position(local);
    var r: NodeResult;
    r.mask = 0u;
    let pose = setup(x);
    r.probe = vec4<u32>(pose.y, 0u, 0u, 0u);
    if (pose.x != 0u) {
        return r;
    }
    st_boxes = 0u;
    st_depth = 0u;
    st_flags = 0u;
    st_digest = 0u;
    inflections_found = false;
    least_found = false;
    for (var b = 0u; b < 7u; b++) {
        if (holds(params.forces[b])) {
            r.mask = r.mask | (1u << b);
        }
    }
    r.probe = vec4<u32>(pose.y, st_digest, st_boxes, min(st_depth, 255u) | st_flags);
    return r;
}

@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) group_id: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let group = slab_group(group_id);
    let local = group * WORKGROUP + lid;
    var mask = 0u;
    if (local < params.points) {
        let r = evaluate(local);
        mask = r.mask;
        if (WRITE_PROBE) {
            let w = local * 4u;
            probe[w] = r.probe.x;
            probe[w + 1u] = r.probe.y;
            probe[w + 2u] = r.probe.z;
            probe[w + 3u] = r.probe.w;
        }
    }
    store_masks(group, lid, mask);
}
