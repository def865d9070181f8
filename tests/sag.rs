//! Independent checks of the sagging-cable model (`[cables] linear_density`,
//! src/physics/catenary.rs and src/physics/sagging.rs), by methods other than
//! the closed form (eqs. S1, S2) and the branch and bound the code uses:
//!
//! 1. the cable's shape integrated from its tension, dr/ds = T(s)/|T(s)| with
//!    T(s) = (H, V + w·s), lands on the pulley, |T(s)| sampled along it
//!    gives the reported end and lowest tensions, and the sag and the lowest
//!    point's depth are where the integrated shape has them;
//! 2. feasibility of random rigs, poses and the seven load cases decided by
//!    brute force: each cable's horizontal tensions by a dense scan (not
//!    bisection, and without assuming one interval), the plane of horizontal
//!    balance clipped exactly (is P empty?), the extremes of Σ V_i over P by
//!    log-spaced grids and compass searches, against `holds`, `margin` and
//!    `vertical_range`;
//! 3. the tension distribution balances the required force within the limits
//!    (and each cable stays off the ground);
//! 4. Table 1 at a 2 m grid converges to the straight-cable bitmask as the
//!    density goes to 0, and density 0 is the straight code bit for bit;
//! 5. bad `[cables]` input is refused with exit 2 and one line.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use cablespace::backend::cpu;
use cablespace::cables::CableModel;
use cablespace::geometry::{CableLimits, Motion, Robot};
use cablespace::load::LoadCase;
use cablespace::physics::catenary::{Admissible, Catenary};
use cablespace::physics::required_force;
use cablespace::physics::sagging::{SagEvaluator, SagPose, TOLERANCE_REL};
use glam::{DVec2, DVec3};
use indicatif::ProgressBar;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;

const G: f64 = 9.8;

// ---------------------------------------------------------------------------
// An independent evaluation of one heavy cable.
// ---------------------------------------------------------------------------

/// One cable at one horizontal tension, from its parametric shape.
#[derive(Debug, Clone, Copy)]
struct Hang {
    /// Vertical force on the platform, N.
    v: f64,
    /// Length, m.
    length: f64,
    platform: f64,
    pulley: f64,
    lowest: f64,
    /// How far the lowest point lies below the platform, m (0 where an end
    /// is the lowest point).
    depth: f64,
}

impl Hang {
    fn highest(&self) -> f64 {
        self.platform.max(self.pulley)
    }
}

/// The cable of span `d`, rise `rise` and weight `w` per metre at horizontal
/// tension `h`, solved from its end conditions rather than from eq. S1.
///
/// Along the cable T(s) = (H, V + w·s); with sinh u = (V + w·s)/H the arc
/// element is ds = (H/w)·cosh u du, so dx = (H/w) du, dz = (H/w)·sinh u du and
/// |T| = H·cosh u. Between the platform end u_a and the pulley end u_b:
/// u_b − u_a = w·d/H (the span) and (H/w)·(cosh u_b − cosh u_a) = rise, i.e.
/// 2·sinh((u_a + u_b)/2)·sinh((u_b − u_a)/2) = w·rise/H. `None` where the cable
/// would be astronomically long (its tensions exceed any limit).
fn hang(d: f64, rise: f64, w: f64, h: f64) -> Option<Hang> {
    let half = w * d / (2.0 * h);
    if half.is_nan() || half >= 300.0 {
        return None;
    }
    let mid = (w * rise / (2.0 * h * half.sinh())).asinh();
    let (ua, ub) = (mid - half, mid + half);
    let (platform, pulley) = (h * ua.cosh(), h * ub.cosh());
    if !(platform.is_finite() && pulley.is_finite()) {
        return None;
    }
    let inside = ua <= 0.0 && ub >= 0.0;
    let lowest = if inside { h } else { platform.min(pulley) };
    // z(u) − z(u_a) = (H/w)·(cosh u − cosh u_a): the vertex u = 0 lies
    // (H/w)·(cosh u_a − 1) = (2H/w)·sinh²(u_a/2) below the platform.
    let depth = if inside { 2.0 * h / w * (0.5 * ua).sinh().powi(2) } else { 0.0 };
    Some(Hang { v: h * ua.sinh(), length: 2.0 * h * mid.cosh() * half.sinh() / w, platform, pulley, lowest, depth })
}

/// V alone (the brute force's inner loop): [`hang`]'s V = H·sinh(u_m − x)
/// with sinh u_m = q = w·rise / (2H·sinh x) expanded, so that one expm1
/// and one square root do.
#[inline]
fn vertical_of(d: f64, rise: f64, w: f64, h: f64) -> f64 {
    let half = w * d / (2.0 * h);
    let e = half.exp_m1();
    let sinh = 0.5 * e * (e + 2.0) / (e + 1.0);
    let cosh = sinh + 1.0 / (e + 1.0);
    let q = w * rise / (2.0 * h * sinh);
    h * (q * cosh - (1.0 + q * q).sqrt() * sinh)
}

// ---------------------------------------------------------------------------
// 1. The cable's shape by integration.
// ---------------------------------------------------------------------------

fn simpson_panel(a: f64, b: f64, fa: [f64; 2], fm: [f64; 2], fb: [f64; 2]) -> [f64; 2] {
    let k = (b - a) / 6.0;
    [k * (fa[0] + 4.0 * fm[0] + fb[0]), k * (fa[1] + 4.0 * fm[1] + fb[1])]
}

#[allow(clippy::too_many_arguments)]
fn adapt(f: &dyn Fn(f64) -> [f64; 2], a: f64, b: f64, fa: [f64; 2], fm: [f64; 2], fb: [f64; 2], whole: [f64; 2], tol: f64, depth: u32) -> [f64; 2] {
    let m = 0.5 * (a + b);
    let (flm, frm) = (f(0.5 * (a + m)), f(0.5 * (m + b)));
    let left = simpson_panel(a, m, fa, flm, fm);
    let right = simpson_panel(m, b, fm, frm, fb);
    let sum = [left[0] + right[0], left[1] + right[1]];
    let err = (sum[0] - whole[0]).abs().max((sum[1] - whole[1]).abs());
    if depth == 0 || err <= 15.0 * tol {
        return [sum[0] + (sum[0] - whole[0]) / 15.0, sum[1] + (sum[1] - whole[1]) / 15.0];
    }
    let l = adapt(f, a, m, fa, flm, fm, left, 0.5 * tol, depth - 1);
    let r = adapt(f, m, b, fm, frm, fb, right, 0.5 * tol, depth - 1);
    [l[0] + r[0], l[1] + r[1]]
}

/// ∫₀ᴸ f ds by adaptive Simpson over 256 starting panels.
fn integrate(f: &dyn Fn(f64) -> [f64; 2], length: f64, tol: f64) -> [f64; 2] {
    let panels = 256;
    let mut total = [0.0; 2];
    for k in 0..panels {
        let (a, b) = (length * k as f64 / panels as f64, length * (k + 1) as f64 / panels as f64);
        let (fa, fm, fb) = (f(a), f(0.5 * (a + b)), f(b));
        let r = adapt(f, a, b, fa, fm, fb, simpson_panel(a, b, fa, fm, fb), tol / panels as f64, 40);
        total[0] += r[0];
        total[1] += r[1];
    }
    total
}

/// The largest vertical distance of the cable below its chord: chord − z
/// has derivative (slope·H − (V + w·s))/|T| along s, so it peaks where the
/// cable runs parallel to the chord, s* = (slope·H − V)/w (clamped to the
/// cable); the position there by adaptive Simpson on dr/ds.
fn sag_by_integration(h: f64, v: f64, w: f64, length: f64, slope: f64) -> f64 {
    let s_star = ((slope * h - v) / w).clamp(0.0, length);
    if s_star == 0.0 {
        return 0.0;
    }
    let dir = |s: f64| {
        let vz = v + w * s;
        let n = h.hypot(vz);
        [h / n, vz / n]
    };
    let p = integrate(&dir, s_star, 1e-12 * length);
    (slope * p[0] - p[1]).max(0.0)
}

#[test]
fn cable_shape_integrated_from_its_tension_lands_on_the_pulley() {
    let mut rng = StdRng::seed_from_u64(0x5a6_0001);
    let (mut cables, mut states, mut own_weight, mut slack) = (0, 0, 0, 0);
    let (mut worst_landing, mut worst_tension, mut worst_sag, mut worst_hang) = (0f64, 0f64, 0f64, 0f64);
    while cables < 400 {
        let span = 10f64.powf(rng.random_range(-1.3..2.2));
        let rise = match rng.random_range(0..6) {
            0 => 0.0,
            1 => -rng.random_range(0.0..30.0),
            _ => rng.random_range(-10.0..40.0),
        };
        let rho: f64 = 10f64.powf(rng.random_range(-4.0..0.3));
        let w = rho * G;
        let t_min = if rng.random_bool(0.2) { 0.0 } else { rng.random_range(0.0..60.0) };
        let t_max = t_min + rng.random_range(100.0..5000.0);
        let cat = Catenary { span, rise, weight: w };
        let mut hs: Vec<f64> = Vec::new();
        match cat.horizontal_interval(t_min, t_max) {
            Ok(Some((lo, hi))) => {
                assert!(lo > 0.0 && lo <= hi && hi <= t_max, "{cat:?} [{t_min}, {t_max}]: interval [{lo}, {hi}]");
                hs.extend([lo, hi]);
                hs.extend((0..6).map(|_| lo * (hi / lo).powf(rng.random_range(0.0..1.0))));
                // Both ends meet the limits, and just outside them one is broken
                // (by this file's own evaluation of the cable).
                for (end, out) in [(lo, lo * (1.0 - 1e-6)), (hi, hi * (1.0 + 1e-6))] {
                    let c = hang(span, rise, w, end).expect("a cable within its limits has finite tensions");
                    let tol = 1e-9 * t_max;
                    assert!(c.lowest >= t_min - tol && c.highest() <= t_max + tol, "{cat:?} [{t_min}, {t_max}]: at H = {end}: lowest {} highest {}", c.lowest, c.highest());
                    let broken = hang(span, rise, w, out).is_none_or(|c| c.lowest < t_min || c.highest() > t_max);
                    assert!(broken, "{cat:?} [{t_min}, {t_max}]: H = {out} just outside [{lo}, {hi}] keeps both limits");
                }
            }
            Ok(None) => {
                slack += 1;
                hs.extend((0..4).map(|_| w * span / (2.0 * rng.random_range(0.01..8.0))));
            }
            Err(least) => {
                own_weight += 1;
                assert!(least > t_max, "{cat:?}: least tension {least} ≤ t_max {t_max} yet refused");
                hs.extend((0..4).map(|_| w * span / (2.0 * rng.random_range(0.01..8.0))));
            }
        }
        cables += 1;
        for &h in &hs {
            let s = cat.state(h);
            if !s.length.is_finite() || s.tension_pulley > 1e9 {
                continue;
            }
            states += 1;
            let ctx = format!("span {span} rise {rise} w {w} H {h}: {s:?}");
            assert_eq!(s.horizontal, h, "{ctx}");
            // Land on the pulley.
            let dir = |s_: f64| {
                let vz = s.vertical + w * s_;
                let n = h.hypot(vz);
                [h / n, vz / n]
            };
            let end = integrate(&dir, s.length, 1e-11 * s.length);
            let miss = (end[0] - span).hypot(end[1] - rise);
            worst_landing = worst_landing.max(miss / span);
            assert!(miss <= 1e-6 * span, "{ctx}: integrated end ({}, {}) misses the pulley ({span}, {rise}) by {miss}", end[0], end[1]);
            // Tensions sampled along the cable.
            let n = 20_000;
            let ds = s.length / n as f64;
            let (mut low, mut high) = (f64::INFINITY, 0f64);
            for k in 0..=n {
                let t = h.hypot(s.vertical + w * ds * k as f64);
                low = low.min(t);
                high = high.max(t);
            }
            let t0 = h.hypot(s.vertical);
            let t1 = h.hypot(s.vertical + w * s.length);
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
            for (name, got, want) in [("platform", s.tension_platform, t0), ("pulley", s.tension_pulley, t1), ("highest", s.tension_highest(), high)] {
                worst_tension = worst_tension.max(rel(got, want));
                assert!(rel(got, want) <= 1e-9, "{ctx}: {name} tension {got} vs sampled {want}");
            }
            // Between samples |T| can dip below the sampled least by at most w²Δs²/(8H).
            let dip = (w * ds).powi(2) / (8.0 * h);
            assert!(s.tension_lowest <= low * (1.0 + 1e-12) && s.tension_lowest >= low - dip - 1e-12 * low, "{ctx}: lowest {} vs sampled {low} (− {dip})", s.tension_lowest);
            worst_tension = worst_tension.max(((s.tension_lowest - low).abs() - dip).max(0.0) / low);
            // The largest sag below the chord.
            let sag = sag_by_integration(h, s.vertical, w, s.length, rise / span);
            let sag_tol = 1e-6 * span.max(rise.abs()).max(sag) + 1e-9;
            worst_sag = worst_sag.max((cat.sag(h) - sag).abs() / span.max(rise.abs()).max(sag));
            assert!((cat.sag(h) - sag).abs() <= sag_tol, "{ctx}: sag {} vs integrated {sag}", cat.sag(h));
            // Square to the chord (what `tensions` reports as sag_m): the
            // integrated point's distance from the chord's line.
            let square = sag / (1.0 + (rise / span).powi(2)).sqrt();
            assert!((cat.offset_from_chord(h) - square).abs() <= sag_tol, "{ctx}: offset {} vs integrated {square}", cat.offset_from_chord(h));
            // The lowest point's depth below the platform, at s* = −V/w where
            // the tension turns horizontal (inside the cable), by integration.
            let s_low = -s.vertical / w;
            let depth = if s_low > 0.0 && s_low < s.length { -integrate(&dir, s_low, 1e-12 * s.length)[1] } else { 0.0 };
            let depth_tol = 1e-6 * span.max(rise.abs()).max(depth) + 1e-9;
            worst_sag = worst_sag.max((cat.drop_below_platform(h) - depth).abs() / span.max(rise.abs()).max(depth));
            assert!((cat.drop_below_platform(h) - depth).abs() <= depth_tol, "{ctx}: drop below the platform {} vs integrated {depth}", cat.drop_below_platform(h));
            // This file's own evaluation (used by the brute force) agrees.
            let mine = hang(span, rise, w, h).unwrap();
            let scale = s.tension_highest();
            for (name, a, b) in
                [("V", mine.v, s.vertical), ("platform", mine.platform, s.tension_platform), ("pulley", mine.pulley, s.tension_pulley), ("lowest", mine.lowest, s.tension_lowest)]
            {
                worst_hang = worst_hang.max((a - b).abs() / scale);
                assert!((a - b).abs() <= 1e-9 * scale, "{ctx}: own {name} {a} vs library {b}");
            }
            assert!((mine.length - s.length).abs() <= 1e-9 * s.length, "{ctx}: own length {} vs {}", mine.length, s.length);
            assert!((mine.depth - depth).abs() <= depth_tol, "{ctx}: own depth {} vs integrated {depth}", mine.depth);
            let fast = vertical_of(span, rise, w, h);
            worst_hang = worst_hang.max((fast - mine.v).abs() / scale);
            assert!((fast - mine.v).abs() <= 1e-9 * scale, "{ctx}: vertical_of {fast} vs hang {}", mine.v);
        }
    }
    println!(
        "cable shape: {cables} cables ({own_weight} cannot hold their weight, {slack} cannot keep t_min), {states} states integrated; \
         worst landing miss {worst_landing:.2e}·span, tension {worst_tension:.2e} rel, sag and depth of the lowest point {worst_sag:.2e}·max(span, rise, sag), own evaluation {worst_hang:.2e}·T"
    );
}

// ---------------------------------------------------------------------------
// Random rigs.
// ---------------------------------------------------------------------------

#[derive(Debug, Clone)]
struct Rig {
    robot: Robot,
    motion: Motion,
}

impl Rig {
    fn weight(&self) -> f64 {
        self.robot.cable.linear_density * self.robot.gravity
    }
    fn scale(&self) -> f64 {
        self.robot.cable_max().iter().fold(0f64, |a, b| a.max(*b))
    }
}

/// A Table 1-like rig: a jittered rectangle of masts of unequal heights,
/// platform 10–60 kg, t_min 0–30 N (a quarter of them 0.3–1.5 weights, a
/// quarter 0), t_max 2–8 weights above it (sometimes per cable),
/// cables of 0.005–0.2 kg/m (one in eight 0.5–3 kg/m), a = 0–4 m/s².
fn random_rig(rng: &mut StdRng) -> Rig {
    let (bx, by) = (rng.random_range(20.0..90.0), rng.random_range(20.0..90.0));
    let corners = [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)];
    let pulleys = corners.map(|(sx, sy)| DVec3::new(sx * bx / 2.0 * rng.random_range(0.8..1.2), sy * by / 2.0 * rng.random_range(0.8..1.2), rng.random_range(6.0..35.0)));
    let mass = rng.random_range(10.0..60.0);
    let t_min = match rng.random_range(0..8) {
        0 | 1 => 0.0,
        // A high floor: cables that cannot keep t_min (slack) occur.
        2 | 3 => mass * G * rng.random_range(0.3..1.5),
        _ => rng.random_range(0.0..30.0),
    };
    let t_max = t_min + mass * G * rng.random_range(2.0..8.0);
    let cable_limits = rng.random_bool(0.3).then(|| {
        let min = [0; 4].map(|_| t_min * rng.random_range(0.5..1.5));
        let max = [0; 4].map(|_| t_max * rng.random_range(0.8..1.2));
        CableLimits { min: min.to_vec(), max: max.to_vec(), rating: max.to_vec() }
    });
    let (tension_min, tension_max) = match &cable_limits {
        Some(c) => (c.min.iter().fold(f64::INFINITY, |a, b| a.min(*b)), c.max.iter().fold(0f64, |a, b| a.max(*b))),
        None => (t_min, t_max),
    };
    // One rig in eight has heavy cables (0.5–3 kg/m): some cannot hold their own weight.
    let (rho_lo, rho_hi): (f64, f64) = if rng.random_bool(0.125) { (0.5, 3.0) } else { (0.005, 0.2) };
    let rho = 10f64.powf(rng.random_range(rho_lo.log10()..rho_hi.log10()));
    let robot = Robot {
        pulleys: pulleys.to_vec(),
        mass,
        gravity: G,
        tension_min,
        tension_max,
        external_force: DVec3::ZERO,
        safety_factor: 1.0,
        winch_rating: tension_max,
        cable_limits,
        cable: CableModel { linear_density: rho },
    };
    Rig { robot, motion: Motion::new(rng.random_range(0.0..4.0)) }
}

/// A pose inside the masts' footprint (slightly enlarged), above ground,
/// half of them in its middle half.
fn random_pose(rng: &mut StdRng, robot: &Robot) -> DVec3 {
    let (lo, hi) = robot.pulley_bounds();
    let (c, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
    let k = if rng.random_bool(0.5) { 0.5 } else { 1.05 };
    DVec3::new(c.x + half.x * k * rng.random_range(-1.0..1.0), c.y + half.y * k * rng.random_range(-1.0..1.0), rng.random_range(0.0..hi.z * 1.02))
}

/// Span, rise and horizontal unit vector of cable i at x, computed here.
fn geometry(robot: &Robot, x: DVec3, i: usize) -> (f64, f64, DVec2) {
    let to = robot.pulleys[i] - x;
    let d = to.truncate().length();
    (d, to.z, to.truncate() / d)
}

// ---------------------------------------------------------------------------
// 2. Feasibility by brute force.
// ---------------------------------------------------------------------------

/// A cable's horizontal tensions within its limits, by a dense scan of H.
#[derive(Debug, Clone)]
struct Scan {
    /// The runs of H where both limits hold (one, if the library is right).
    intervals: Vec<(f64, f64)>,
    /// The least largest tension over the scan, N.
    least_highest: f64,
    /// The least violation over the scan: the largest of (t_min − lowest)/t_max,
    /// (highest − t_max)/t_max and (depth − room)/max(room, 1 m).
    least_violation: f64,
}

/// Dense log-spaced scan of H over [H(x = 300), t_max] (H ≤ |T| ≤ t_max),
/// each change of feasibility narrowed by four nested scans of 64 points
/// (relative resolution ≈ 1e-10). Feasible: lowest tension ≥ t_min, largest
/// ≤ t_max, and the lowest point at most `room` below the platform (off the
/// ground: room = the platform's height; ∞ for the tension limits alone).
fn scan_cable(d: f64, rise: f64, w: f64, t_min: f64, t_max: f64, room: f64) -> Scan {
    // Relative: the tensions' to t_max, the depth's to the room (≥ 1 m).
    let violation = |h: f64| {
        hang(d, rise, w, h).map_or(f64::INFINITY, |c| ((t_min - c.lowest) / t_max).max((c.highest() - t_max) / t_max).max((c.depth - room) / room.max(1.0)))
    };
    let ok = |h: f64| violation(h) <= 0.0;
    let (a, b) = ((w * d / 600.0).ln(), t_max.ln());
    let n = 2000;
    let at = |k: usize| (a + (b - a) * k as f64 / n as f64).exp();
    let mut least_highest = f64::INFINITY;
    let mut least_violation = f64::INFINITY;
    let mut intervals = Vec::new();
    let mut start: Option<f64> = None;
    let mut prev = (at(0), false);
    // The ok-side end of a change of feasibility between p (ok = ok_p) and q.
    let narrow = |mut p: f64, mut q: f64, ok_p: bool| -> f64 {
        for _ in 0..4 {
            let (lp, lq) = (p.ln(), q.ln());
            let m = 64;
            let mut k = 1;
            while k < m {
                let h = (lp + (lq - lp) * k as f64 / m as f64).exp();
                if ok(h) != ok_p {
                    break;
                }
                k += 1;
            }
            let (np, nq) = ((lp + (lq - lp) * (k - 1) as f64 / m as f64).exp(), (lp + (lq - lp) * k as f64 / m as f64).exp());
            p = np;
            q = if k == m { q } else { nq };
        }
        if ok_p { p } else { q }
    };
    for k in 0..=n {
        let h = at(k);
        let c = hang(d, rise, w, h);
        if let Some(c) = c {
            least_highest = least_highest.min(c.highest());
        }
        let v = violation(h);
        least_violation = least_violation.min(v);
        let now = v <= 0.0;
        if k > 0 && now != prev.1 {
            let end = narrow(prev.0, h, prev.1);
            if now {
                start = Some(end);
            } else {
                intervals.push((start.take().unwrap_or(at(0)), end));
            }
        } else if k == 0 && now {
            start = Some(h);
        }
        prev = (h, now);
    }
    if let Some(s) = start {
        intervals.push((s, at(n)));
    }
    Scan { intervals, least_highest, least_violation }
}

type P2 = [f64; 2];

/// Sutherland–Hodgman: the part of `poly` with n·p ≤ c.
fn clip(poly: &[P2], n: P2, c: f64) -> Vec<P2> {
    let side = |p: &P2| n[0] * p[0] + n[1] * p[1] - c;
    let mut out = Vec::with_capacity(poly.len() + 2);
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (sp, sq) = (side(&p), side(&q));
        if sp <= 0.0 {
            out.push(p);
        }
        if (sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0) {
            let t = sp / (sp - sq);
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    out
}

fn area(poly: &[P2]) -> f64 {
    (0..poly.len())
        .map(|k| {
            let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
            p[0] * q[1] - p[1] * q[0]
        })
        .sum::<f64>()
        * 0.5
}

/// The plane of H with Σ H_i·ĥ_i = f_xy: H = h0 + α·e1 + β·e2 (e1, e2
/// orthonormal), and the box of horizontal tensions on it: clipped exactly,
/// it says whether P is empty, robustly so or not.
struct Plane {
    h0: [f64; 4],
    e: [[f64; 4]; 2],
    lo: [f64; 4],
    hi: [f64; 4],
}

impl Plane {
    fn new(dirs: &[DVec2; 4], fxy: DVec2, lo: [f64; 4], hi: [f64; 4]) -> Plane {
        // Minimum-norm particular solution through the 2×2 normal equations.
        let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
        for d in dirs {
            a += d.x * d.x;
            b += d.x * d.y;
            c += d.y * d.y;
        }
        let det = a * c - b * b;
        let y = DVec2::new((c * fxy.x - b * fxy.y) / det, (a * fxy.y - b * fxy.x) / det);
        let h0 = dirs.map(|d| d.dot(y));
        // The null space of D by Gram–Schmidt on the projector's columns.
        let proj = |j: usize| -> [f64; 4] {
            std::array::from_fn(|i| {
                let dj = dirs[j];
                let di = dirs[i];
                let inv = DVec2::new((c * dj.x - b * dj.y) / det, (a * dj.y - b * dj.x) / det);
                (if i == j { 1.0 } else { 0.0 }) - di.dot(inv)
            })
        };
        let dot = |p: &[f64; 4], q: &[f64; 4]| (0..4).map(|i| p[i] * q[i]).sum::<f64>();
        let mut basis: Vec<[f64; 4]> = Vec::new();
        for j in 0..4 {
            let mut v = proj(j);
            for e in &basis {
                let k = dot(&v, e);
                for i in 0..4 {
                    v[i] -= k * e[i];
                }
            }
            let n = dot(&v, &v).sqrt();
            if n > 1e-6 && basis.len() < 2 {
                basis.push(v.map(|x| x / n));
            }
        }
        assert_eq!(basis.len(), 2, "the four cables' horizontal directions span the plane");
        Plane { h0, e: [basis[0], basis[1]], lo, hi }
    }

    /// The polygon of the box widened by `grow` (N) on every side.
    fn polygon(&self, grow: f64) -> Vec<P2> {
        let r = (0..4).map(|i| self.hi[i].abs() + self.h0[i].abs() + grow.abs()).sum::<f64>() + 1.0;
        let mut poly = vec![[-r, -r], [r, -r], [r, r], [-r, r]];
        for i in 0..4 {
            let n = [self.e[0][i], self.e[1][i]];
            poly = clip(&poly, n, self.hi[i] + grow - self.h0[i]);
            poly = clip(&poly, [-n[0], -n[1]], self.h0[i] - self.lo[i] + grow);
            if poly.is_empty() {
                break;
            }
        }
        poly
    }
}

/// The horizontal balance (S3) with two cables' H given: the other two
/// solved from it, `None` outside the box.
struct Balance {
    dirs: [DVec2; 4],
    fxy: DVec2,
    lo: [f64; 4],
    hi: [f64; 4],
}

/// The six ways of choosing the two cables whose H are the coordinates.
const COORDS: [(usize, usize, usize, usize); 6] = [(0, 1, 2, 3), (0, 2, 1, 3), (0, 3, 1, 2), (1, 2, 0, 3), (1, 3, 0, 2), (2, 3, 0, 1)];

impl Balance {
    fn complete(&self, pair: usize, ha: f64, hb: f64) -> Option<[f64; 4]> {
        let (a, b, k, l) = COORDS[pair];
        let (dk, dl) = (self.dirs[k], self.dirs[l]);
        let det = dk.perp_dot(dl);
        if det.abs() < 1e-9 {
            return None;
        }
        let r = self.fxy - ha * self.dirs[a] - hb * self.dirs[b];
        let (hk, hl) = (r.perp_dot(dl) / det, dk.perp_dot(r) / det);
        // Relative to H itself: where H is small V can be steep (|dV/dH| ~ 10⁵).
        let fits = |h: f64, i: usize| h >= self.lo[i] * (1.0 - 1e-14) && h <= self.hi[i] * (1.0 + 1e-14);
        if !(fits(hk, k) && fits(hl, l)) {
            return None;
        }
        let mut h = [0.0; 4];
        h[a] = ha;
        h[b] = hb;
        h[k] = hk.clamp(self.lo[k], self.hi[k]);
        h[l] = hl.clamp(self.lo[l], self.hi[l]);
        Some(h)
    }
}

/// The least and largest g over P, and where.
#[derive(Debug, Clone, Copy)]
struct Extremes {
    min: (f64, [f64; 4]),
    max: (f64, [f64; 4]),
}

/// [min, max] of g over P by brute force. For each choice of two coordinate
/// cables (the other two from (S3)): a 33 × 33 grid of their H, log-spaced
/// over their intervals, and 301 log-spaced points along each of the four
/// edges of that box (where one cable is at a limit: P's edges, each seen
/// from three choices). Then compass searches in (ln H_a, ln H_b) (the step
/// doubles on a move and halves otherwise, down to 1e-11, at most 300
/// rounds): in 2-D from the best six grid points and the best of each
/// choice, in 1-D along each edge from its best point.
fn extremes(bal: &Balance, g: &dyn Fn(&[f64; 4]) -> f64) -> Option<Extremes> {
    let ln: [(f64, f64); 4] = std::array::from_fn(|i| (bal.lo[i].ln(), bal.hi[i].ln()));
    let logs = |i: usize| ln[i];
    // Exact at the ends (l0 + (l1 − l0)·1 need not be l1).
    let at = |(l0, l1): (f64, f64), t: f64| if t == 1.0 { l1 } else { l0 + (l1 - l0) * t };
    let value = |pair: usize, ua: f64, ub: f64| -> Option<f64> {
        let (a, b, _, _) = COORDS[pair];
        let (la, lb) = (logs(a), logs(b));
        if ua < la.0 || ua > la.1 || ub < lb.0 || ub > lb.1 {
            return None;
        }
        bal.complete(pair, ua.exp().clamp(bal.lo[a], bal.hi[a]), ub.exp().clamp(bal.lo[b], bal.hi[b])).map(|h| g(&h))
    };
    // (g, coordinates, ln H_a, ln H_b, where: 0 inside, 1 + 2·end: a at its
    // lower (end 0) or upper (end 1) limit, 2 + 2·end: b at one)
    type Sample = (f64, usize, f64, f64, u8);
    let mut samples: Vec<Sample> = Vec::new();
    let (n, m) = (32, 300);
    for (pair, &(a, b, _, _)) in COORDS.iter().enumerate() {
        let (la, lb) = (logs(a), logs(b));
        for i in 0..=n {
            for j in 0..=n {
                let (ua, ub) = (at(la, i as f64 / n as f64), at(lb, j as f64 / n as f64));
                if let Some(v) = value(pair, ua, ub) {
                    samples.push((v, pair, ua, ub, 0));
                }
            }
        }
        for end in [0u8, 1] {
            for k in 0..=m {
                let t = k as f64 / m as f64;
                let (ua, ub) = (at(la, end as f64), at(lb, t));
                if let Some(v) = value(pair, ua, ub) {
                    samples.push((v, pair, ua, ub, 1 + 2 * end));
                }
                let (ua, ub) = (at(la, t), at(lb, end as f64));
                if let Some(v) = value(pair, ua, ub) {
                    samples.push((v, pair, ua, ub, 2 + 2 * end));
                }
            }
        }
    }
    if samples.is_empty() {
        return None;
    }
    const ALL: [(f64, f64); 8] = [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)];
    const ALONG_B: [(f64, f64); 2] = [(0.0, 1.0), (0.0, -1.0)];
    const ALONG_A: [(f64, f64); 2] = [(1.0, 0.0), (-1.0, 0.0)];
    let mut result = Extremes { min: (f64::INFINITY, [0.0; 4]), max: (f64::NEG_INFINITY, [0.0; 4]) };
    for sign in [1.0, -1.0] {
        let search = |start: &Sample, moves: &[(f64, f64)], r0: f64| -> (f64, usize, f64, f64) {
            let (v0, pair, mut ua, mut ub, _) = *start;
            let mut v = sign * v0;
            let mut r = r0;
            let mut rounds = 0;
            while r > 1e-11 && rounds < 300 {
                rounds += 1;
                let found = moves.iter().filter_map(|(da, db)| value(pair, ua + r * da, ub + r * db).map(|w| (sign * w, ua + r * da, ub + r * db))).fold(None, |m: Option<(f64, f64, f64)>, c| match m {
                    Some(m) if m.0 >= c.0 => Some(m),
                    _ => Some(c),
                });
                match found {
                    Some((w, na, nb)) if w > v + 1e-15 * v.abs() => {
                        (v, ua, ub) = (w, na, nb);
                        r = (2.0 * r).min(r0);
                    }
                    _ => r *= 0.5,
                }
            }
            (v, pair, ua, ub)
        };
        let step = |pair: usize, k: usize| {
            let (a, b, _, _) = COORDS[pair];
            let (la, lb) = (logs(a), logs(b));
            ((la.1 - la.0).max(lb.1 - lb.0) / k as f64).max(1e-9)
        };
        let better = |p: &&Sample, q: &&Sample| (sign * p.0).total_cmp(&(sign * q.0));
        let top = samples.iter().max_by(better).unwrap();
        let mut best = (sign * top.0, top.1, top.2, top.3);
        let mut keep = |c: (f64, usize, f64, f64)| {
            if c.0 > best.0 {
                best = c;
            }
        };
        let mut inside: Vec<&Sample> = samples.iter().filter(|s| s.4 == 0).collect();
        inside.sort_by(|p, q| better(q, p));
        let mut starts: Vec<&Sample> = inside.iter().take(6).copied().collect();
        starts.extend((0..6).filter_map(|pair| samples.iter().filter(|s| s.1 == pair && s.4 == 0).max_by(better)));
        for start in starts {
            keep(search(start, &ALL, step(start.1, n)));
        }
        for pair in 0..COORDS.len() {
            for edge in 1..=4u8 {
                if let Some(s) = samples.iter().filter(|s| s.1 == pair && s.4 == edge).max_by(better) {
                    keep(search(s, if edge % 2 == 1 { &ALONG_B } else { &ALONG_A }, step(pair, m)));
                }
            }
        }
        let (a, b, _, _) = COORDS[best.1];
        let h = bal.complete(best.1, best.2.exp().clamp(bal.lo[a], bal.hi[a]), best.3.exp().clamp(bal.lo[b], bal.hi[b])).expect("the best point is in P");
        if sign > 0.0 {
            result.max = (sign * best.0, h);
        } else {
            result.min = (sign * best.0, h);
        }
    }
    Some(result)
}

/// What the brute force says about one pose.
enum Brute {
    /// Some cable has no horizontal tension within its limits.
    CableFails,
    /// The cables' scans: one interval each.
    Intervals([(f64, f64); 4]),
    /// A scan too close to call (narrow window, limit near the least tension).
    Band,
}

#[derive(Default, Debug)]
struct Tally {
    poses: usize,
    cable_checks: usize,
    cable_band: usize,
    multi_interval: usize,
    own_weight: usize,
    slack: usize,
    ground: usize,
    ground_floor: usize,
    cable_disagree: Vec<String>,
    decisions: usize,
    agree: usize,
    band: usize,
    disagree: Vec<String>,
    feasible: usize,
    ranges: usize,
    range_disagree: Vec<String>,
    edge_decisions: usize,
    edge_disagree: Vec<String>,
    worst_range: f64,
    worst_range_at: String,
    worst_lib_short: f64,
}

impl Tally {
    fn merge(mut self, o: Tally) -> Tally {
        self.poses += o.poses;
        self.cable_checks += o.cable_checks;
        self.cable_band += o.cable_band;
        self.multi_interval += o.multi_interval;
        self.own_weight += o.own_weight;
        self.slack += o.slack;
        self.ground += o.ground;
        self.ground_floor += o.ground_floor;
        self.cable_disagree.extend(o.cable_disagree);
        self.decisions += o.decisions;
        self.agree += o.agree;
        self.band += o.band;
        self.disagree.extend(o.disagree);
        self.feasible += o.feasible;
        self.ranges += o.ranges;
        self.range_disagree.extend(o.range_disagree);
        self.edge_decisions += o.edge_decisions;
        self.edge_disagree.extend(o.edge_disagree);
        if o.worst_range > self.worst_range {
            self.worst_range = o.worst_range;
            self.worst_range_at = o.worst_range_at;
        }
        self.worst_lib_short = self.worst_lib_short.max(o.worst_lib_short);
        self
    }
}

/// The library's verdict on one cable: its tension interval
/// ([`Catenary::horizontal_interval`]) cut by its ground clearance
/// ([`Catenary::clearance_floor`]), as [`SagPose::new`] combines them.
#[derive(Debug, Clone, Copy, PartialEq)]
enum LibCable {
    OwnWeight(f64),
    Slack,
    Ground,
    Interval(f64, f64),
}

fn lib_cable(cat: &Catenary, t_min: f64, t_max: f64, room: f64) -> (LibCable, Option<(f64, f64)>) {
    match cat.horizontal_interval(t_min, t_max) {
        Err(least) => (LibCable::OwnWeight(least), None),
        Ok(None) => (LibCable::Slack, None),
        Ok(Some((lo, hi))) => match cat.clearance_floor(room, lo, hi) {
            None => (LibCable::Ground, Some((lo, hi))),
            Some(floor) => (LibCable::Interval(lo.max(floor), hi), Some((lo, hi))),
        },
    }
}

/// The brute force's view of each cable at x (two scans: the tension limits
/// alone, and with the ground), checked against the library's.
fn brute_cables(rig: &Rig, x: DVec3, pose: &SagPose, tally: &mut Tally) -> Brute {
    let r = &rig.robot;
    let w = rig.weight();
    let (t_min, t_max) = (<[f64; 4]>::try_from(r.cable_min()).unwrap(), <[f64; 4]>::try_from(r.cable_max()).unwrap());
    let room = x.z.max(0.0);
    let mut out = [(0.0, 0.0); 4];
    let mut fails = false;
    let mut band = false;
    for i in 0..4 {
        let (d, rise, _) = geometry(r, x, i);
        let tension = scan_cable(d, rise, w, t_min[i], t_max[i], f64::INFINITY);
        let ground = scan_cable(d, rise, w, t_min[i], t_max[i], room);
        let cat = Catenary { span: d, rise, weight: w };
        let (lib, lib_tension) = lib_cable(&cat, t_min[i], t_max[i], room);
        tally.cable_checks += 1;
        let ctx = || format!("rig {:?} ρ {} x {x} cable {i}: span {d} rise {rise} limits [{}, {}]", r.pulleys, r.cable.linear_density, t_min[i], t_max[i]);
        // Too close to call: no interval but nearly one, or a very narrow one.
        let near = |s: &Scan| match s.intervals.first() {
            None => s.least_violation < 1e-6,
            Some(&(lo, hi)) => hi - lo < 1e-6 * hi,
        };
        if tension.intervals.len() > 1 || ground.intervals.len() > 1 {
            tally.multi_interval += 1;
            tally.cable_disagree.push(format!("{}: the feasible H form several runs {:?} / {:?}, library {lib:?}", ctx(), tension.intervals, ground.intervals));
            band = true;
            continue;
        }
        if near(&tension) || near(&ground) {
            tally.cable_band += 1;
            band = true;
            continue;
        }
        let close = |(lo, hi): (f64, f64), (a, b): (f64, f64)| (a - lo).abs() <= 1e-7 * hi && (b - hi).abs() <= 1e-7 * hi;
        // The tension interval alone.
        match (tension.intervals.first(), lib_tension) {
            (Some(&mine), Some(theirs)) if !close(mine, theirs) => tally.cable_disagree.push(format!("{}: tension limits: scanned {mine:?}, library {theirs:?}", ctx())),
            (Some(_), Some(_)) | (None, None) => {}
            (mine, theirs) => tally.cable_disagree.push(format!("{}: tension limits: scanned {mine:?}, library {theirs:?} ({lib:?})", ctx())),
        }
        let expect = match (tension.intervals.first(), ground.intervals.first()) {
            (None, _) if tension.least_highest > t_max[i] => "own weight",
            (None, _) => "slack",
            (Some(_), None) => "ground",
            (Some(_), Some(_)) => "interval",
        };
        match (expect, lib) {
            ("own weight", LibCable::OwnWeight(least)) => {
                fails = true;
                tally.own_weight += 1;
                // The least largest tension: ≤ every scanned one, and close to the least.
                if !(least <= tension.least_highest * (1.0 + 1e-9) && least >= tension.least_highest * (1.0 - 1e-3)) {
                    tally.cable_disagree.push(format!("{}: least tension {least}, scanned {}", ctx(), tension.least_highest));
                }
            }
            ("slack", LibCable::Slack) => {
                fails = true;
                tally.slack += 1;
            }
            ("ground", LibCable::Ground) => {
                fails = true;
                tally.ground += 1;
            }
            ("interval", LibCable::Interval(a, b)) => {
                let mine = ground.intervals[0];
                if !close(mine, (a, b)) {
                    tally.cable_disagree.push(format!("{}: scanned {mine:?} (off the ground at z = {room}), library [{a}, {b}]", ctx()));
                }
                if a > lib_tension.unwrap().0 {
                    tally.ground_floor += 1;
                }
                out[i] = mine;
                // SagPose takes the one-pass `admissible` (Newton from the
                // three bounds): the same interval as the two-step library
                // path to 10⁻¹² (10⁻⁵ where the ground floor at z = 0 is the
                // double root regula falsi stops short of), bit for bit the
                // pose's.
                let fast = match cat.admissible(t_min[i], t_max[i], room) {
                    Admissible::Interval { lo, hi, .. } => Some((lo, hi)),
                    _ => None,
                };
                let near = |(lo, hi): (f64, f64)| (a - lo).abs() <= if room > 0.0 { 1e-12 } else { 1e-5 } * hi && (b - hi).abs() <= 1e-12 * hi;
                if !fast.is_some_and(near) {
                    tally.cable_disagree.push(format!("{}: admissible {fast:?}, the two-step library [{a}, {b}]", ctx()));
                }
                if pose.limit.is_none() && fast != Some((pose.cables[i].lo, pose.cables[i].hi)) {
                    tally.cable_disagree.push(format!("{}: SagPose has [{}, {}], its catenary {fast:?}", ctx(), pose.cables[i].lo, pose.cables[i].hi));
                }
            }
            (expect, lib) => {
                tally.cable_disagree.push(format!("{}: by the scans {expect} ({:?} / {:?}), library {lib:?}", ctx(), tension.intervals, ground.intervals));
                band = true;
            }
        }
    }
    if band {
        Brute::Band
    } else if fails {
        if pose.limit.is_none() {
            tally.cable_disagree.push(format!("x {x}: a cable fails by the scan, SagPose has no limit"));
        }
        Brute::CableFails
    } else {
        if let Some(l) = pose.limit {
            tally.cable_disagree.push(format!("x {x}: every cable has an interval by the scan, SagPose limit {l:?}"));
        }
        Brute::Intervals(out)
    }
}

fn brute_rig(seed: u64, poses: usize) -> Tally {
    let mut rng = StdRng::seed_from_u64(seed);
    let rig = random_rig(&mut rng);
    let r = &rig.robot;
    let eval = SagEvaluator::new(r, &rig.motion);
    let scale = rig.scale();
    assert_eq!(eval.tension_max.to_vec(), r.cable_max());
    let forces = LoadCase::ALL.map(|c| required_force(r, c.acceleration(rig.motion.acceleration)));
    assert_eq!(eval.forces, forces, "SagEvaluator's forces are required_force of the seven cases");
    let w = rig.weight();
    // The decision band: 1e-5·t_max on Σ V − f_z (the brute force's extremes
    // are checked to be that close to the library's); on H, 1e-6·t_max.
    let (delta, delta_h) = (1e-5 * scale, 1e-6 * scale);
    let mut tally = Tally::default();
    for _ in 0..poses {
        let x = random_pose(&mut rng, r);
        tally.poses += 1;
        let pose = eval.pose(x);
        let mask = eval.mask(x);
        let holds: [bool; 7] = std::array::from_fn(|c| pose.holds(forces[c]));
        for (c, h) in holds.iter().enumerate() {
            assert_eq!(mask >> c & 1 == 1, *h, "mask bit {c} at {x}");
        }
        // The library's margin, from its range of Σ V where P is not empty
        // (as margin(f) computes it; checked once per pose).
        let mut checked_margin = false;
        let mut record = |tally: &mut Tally, c: usize, mine: Option<(bool, f64)>, what: String, range: Option<(f64, f64)>| {
            tally.decisions += 1;
            tally.feasible += holds[c] as usize;
            let fz = forces[c].z;
            let margin = match range {
                Some((la, lb)) if pose.horizontal_margin(forces[c].truncate()) >= 0.0 => {
                    let m = (lb - fz).min(fz - la);
                    if !checked_margin {
                        checked_margin = true;
                        assert!((pose.margin(forces[c]) - m).abs() <= 1e-9 * scale, "x {x}: margin {} vs range {la}..{lb} at f_z {fz}", pose.margin(forces[c]));
                    }
                    m
                }
                _ => pose.margin(forces[c]),
            };
            match mine {
                Some((feasible, gap)) if gap >= delta && margin.abs() >= delta => {
                    if feasible == holds[c] {
                        tally.agree += 1;
                    } else {
                        tally.disagree.push(format!(
                            "rig {:?} ρ {} m {} limits [{:?}, {:?}] a {} x {x} case {}: brute force {feasible} ({what}), holds {}, margin {margin}",
                            r.pulleys,
                            r.cable.linear_density,
                            r.mass,
                            r.cable_min(),
                            r.cable_max(),
                            rig.motion.acceleration,
                            LoadCase::ALL[c].label(),
                            holds[c]
                        ));
                    }
                }
                _ => tally.band += 1,
            }
        };
        let intervals = match brute_cables(&rig, x, &pose, &mut tally) {
            Brute::Band => {
                (0..7).for_each(|c| record(&mut tally, c, None, String::new(), None));
                continue;
            }
            Brute::CableFails => {
                (0..7).for_each(|c| record(&mut tally, c, Some((false, f64::INFINITY)), "a cable fails".into(), None));
                continue;
            }
            Brute::Intervals(iv) => iv,
        };
        let geo: [(f64, f64, DVec2); 4] = std::array::from_fn(|i| geometry(r, x, i));
        let dirs = geo.map(|g| g.2);
        let lo = intervals.map(|i| i.0);
        let hi = intervals.map(|i| i.1);
        let g = |h: &[f64; 4]| (0..4).map(|i| vertical_of(geo[i].0, geo[i].1, w, h[i])).sum::<f64>();
        // Five distinct horizontal forces: static and ±z share f_xy = 0.
        // (f_xy, the brute force's range of Σ V, the library's)
        type Range = Option<(f64, f64)>;
        let mut done: Vec<(DVec2, Range, Range)> = Vec::new();
        for (c, &f) in forces.iter().enumerate() {
            let fxy = f.truncate();
            let (range, lib_range) = match done.iter().find(|(p, _, _)| *p == fxy) {
                Some((_, r, l)) => (*r, *l),
                None => {
                    let lib_range = pose.vertical_range(fxy);
                    let plane = Plane::new(&dirs, fxy, lo, hi);
                    let (inner, outer) = (plane.polygon(-delta_h), plane.polygon(delta_h));
                    let bal = Balance { dirs, fxy, lo, hi };
                    let ext = (inner.len() >= 3 && area(&inner) > 0.0).then(|| extremes(&bal, &g).expect("a polygon of positive area holds grid points"));
                    let r = if let Some(e) = ext {
                        Some((e.min.0, e.max.0))
                    } else if outer.is_empty() {
                        None
                    } else {
                        // Neither robustly empty nor robustly not: a band case.
                        Some((f64::NAN, f64::NAN))
                    };
                    // The library's range of Σ V against the sampled one.
                    if let Some(e) = ext {
                        let (a, b) = (e.min.0, e.max.0);
                        // Required forces just outside the band around the brute
                        // force's extremes: held 2δ inside them, not 2δ outside.
                        if b - a > 4.0 * delta {
                            for (fz, expect) in [(b - 2.0 * delta, true), (b + 2.0 * delta, false), (a + 2.0 * delta, true), (a - 2.0 * delta, false)] {
                                tally.edge_decisions += 1;
                                if pose.holds(fxy.extend(fz)) != expect {
                                    tally.edge_disagree.push(format!(
                                        "seed {seed:#x} x {x} f ({}, {}, {fz}): holds {} but Σ V over P spans [{a}, {b}] by brute force (at H {:?} and {:?})",
                                        fxy.x, fxy.y, !expect, e.min.1, e.max.1
                                    ));
                                }
                            }
                        }
                        tally.ranges += 1;
                        match lib_range {
                            Some((la, lb)) => {
                                // The sampled extremes are values at points of P: the
                                // library's, within its tolerance of the true ones, may
                                // not fall short of them by more than that tolerance;
                                // and the brute force should find the library's points.
                                let lib_short = (la - a).max(b - lb);
                                let brute_short = (a - la).max(lb - b);
                                let diff = lib_short.abs().max(brute_short.abs()) / scale;
                                if diff > tally.worst_range {
                                    tally.worst_range = diff;
                                    tally.worst_range_at = format!("seed {seed:#x} x {x} fxy {fxy}: sampled [{a}, {b}] at {:?} / {:?}, library [{la}, {lb}]", e.min.1, e.max.1);
                                }
                                tally.worst_lib_short = tally.worst_lib_short.max(lib_short / pose.tolerance);
                                if lib_short > 2.0 * pose.tolerance || brute_short > delta {
                                    tally.range_disagree.push(format!(
                                        "seed {seed:#x} x {x} fxy {fxy}: Σ V over P sampled [{a}, {b}] (at H {:?} and {:?}), vertical_range [{la}, {lb}] (tolerance {})",
                                        e.min.1, e.max.1, pose.tolerance
                                    ));
                                }
                            }
                            None => tally.range_disagree.push(format!("x {x} fxy {fxy}: P not empty by clipping, vertical_range None")),
                        }
                    }
                    done.push((fxy, r, lib_range));
                    (r, lib_range)
                }
            };
            match range {
                None => record(&mut tally, c, Some((false, f64::INFINITY)), "P empty".into(), lib_range),
                Some((a, _)) if a.is_nan() => record(&mut tally, c, None, String::new(), lib_range),
                Some((a, b)) => {
                    let (lo_gap, hi_gap) = (f.z - a, b - f.z);
                    let feasible = lo_gap >= 0.0 && hi_gap >= 0.0;
                    let gap = if feasible { lo_gap.min(hi_gap) } else { (-lo_gap).max(-hi_gap) };
                    record(&mut tally, c, Some((feasible, gap)), format!("Σ V over P in [{a}, {b}], f_z {}", f.z), lib_range);
                }
            }
        }
    }
    tally
}

#[test]
fn feasibility_agrees_with_a_brute_force_scan() {
    let t0 = std::time::Instant::now();
    let rigs: Vec<u64> = (0..64).map(|k| 0x5a6_1000 + k).collect();
    let tally = rigs.par_iter().map(|&s| brute_rig(s, 40)).reduce(Tally::default, Tally::merge);
    let show = |v: &[String]| v.iter().take(5).cloned().collect::<Vec<_>>().join("\n  ");
    println!(
        "brute force: {} rigs, {} poses; cables: {} checked ({} cannot hold their weight, {} cannot keep t_min, {} would touch the ground, {} raised off it), {} in the band, {} with several feasible runs of H; \
         decisions: {} ({} held), {} agree, {} in the band, {} disagree; Σ V ranges compared: {} (worst difference {:.2e}·t_max, library short of the samples by at most {:.2}× its tolerance); \
         forces 2δ = 2e-5·t_max inside and outside the extremes: {} decided, {} disagree; {:.1} s",
        rigs.len(),
        tally.poses,
        tally.cable_checks,
        tally.own_weight,
        tally.slack,
        tally.ground,
        tally.ground_floor,
        tally.cable_band,
        tally.multi_interval,
        tally.decisions,
        tally.feasible,
        tally.agree,
        tally.band,
        tally.disagree.len(),
        tally.ranges,
        tally.worst_range,
        tally.worst_lib_short,
        tally.edge_decisions,
        tally.edge_disagree.len(),
        t0.elapsed().as_secs_f64()
    );
    println!("  largest range difference: {}", tally.worst_range_at);
    assert!(tally.cable_disagree.is_empty(), "{} cable intervals disagree:\n  {}", tally.cable_disagree.len(), show(&tally.cable_disagree));
    assert!(tally.range_disagree.is_empty(), "{} ranges of Σ V disagree:\n  {}", tally.range_disagree.len(), show(&tally.range_disagree));
    assert!(tally.disagree.is_empty(), "{} decisions disagree outside the band:\n  {}", tally.disagree.len(), show(&tally.disagree));
    assert!(tally.edge_disagree.is_empty(), "{} decisions next to the band disagree:\n  {}", tally.edge_disagree.len(), show(&tally.edge_disagree));
    // The test has teeth: both verdicts occur, decided outside the band.
    assert!(tally.feasible > 200 && tally.decisions - tally.feasible > 200, "{tally:?}");
    assert!(tally.band * 20 < tally.decisions, "band {} of {}", tally.band, tally.decisions);
}

// ---------------------------------------------------------------------------
// 3. The reported distribution balances the force within the limits.
// ---------------------------------------------------------------------------

#[test]
fn distributions_balance_the_required_force_within_the_limits() {
    let mut rng = StdRng::seed_from_u64(0x5a6_3000);
    let (mut held, mut refused, mut worst_balance, mut worst_limit) = (0, 0, 0f64, 0f64);
    let (mut unbalanced, mut outside, mut inconsistent): (Vec<String>, Vec<String>, Vec<String>) = Default::default();
    let mut unbalanced_at_limit = 0;
    for _ in 0..60 {
        let rig = random_rig(&mut rng);
        let r = &rig.robot;
        let eval = SagEvaluator::new(r, &rig.motion);
        let w = rig.weight();
        let (t_min, t_max) = (<[f64; 4]>::try_from(r.cable_min()).unwrap(), <[f64; 4]>::try_from(r.cable_max()).unwrap());
        for _ in 0..40 {
            let x = random_pose(&mut rng, r);
            let pose = eval.pose(x);
            for c in 0..7 {
                let f = required_force(r, LoadCase::ALL[c].acceleration(rig.motion.acceleration));
                let dist = eval.distribution(&pose, x, c);
                if !pose.holds(f) {
                    assert!(dist.is_none(), "x {x} case {c}: not held, yet a distribution {dist:?}");
                    refused += 1;
                    continue;
                }
                held += 1;
                let states = dist.unwrap_or_else(|| panic!("x {x} case {c}: held, but no distribution"));
                let ctx = || {
                    format!(
                        "pulleys {:?} ρ {} kg/m m {} kg limits {:?}..{:?} a {} x {x} case {}: H {:?}",
                        r.pulleys,
                        r.cable.linear_density,
                        r.mass,
                        t_min,
                        t_max,
                        rig.motion.acceleration,
                        LoadCase::ALL[c].label(),
                        states.map(|s| s.horizontal)
                    )
                };
                let mut sum = DVec3::ZERO;
                for (i, s) in states.iter().enumerate() {
                    let (d, rise, dir) = geometry(r, x, i);
                    sum += (s.horizontal * dir).extend(s.vertical);
                    // The state is the cable at its H (this file's evaluation).
                    let Some(mine) = hang(d, rise, w, s.horizontal) else {
                        inconsistent.push(format!("{}: cable {i} cannot hang", ctx()));
                        continue;
                    };
                    let tiny = 1e-9 * t_max[i];
                    for (name, a, b) in [("V", mine.v, s.vertical), ("lowest", mine.lowest, s.tension_lowest), ("highest", mine.highest(), s.tension_highest())] {
                        if (a - b).abs() > tiny {
                            inconsistent.push(format!("{}: cable {i}: own {name} {a} vs reported {b}", ctx()));
                        }
                    }
                    if mine.depth > x.z.max(0.0) + 1e-9 * (1.0 + mine.depth) {
                        outside.push(format!("{}: cable {i} hangs {} m below the platform at z = {}: under the ground", ctx(), mine.depth, x.z));
                    }
                    let over = (t_min[i] - mine.lowest).max(mine.highest() - t_max[i]);
                    worst_limit = worst_limit.max(over / t_max[i]);
                    if over > tiny || s.tension_lowest < t_min[i] - tiny || s.tension_highest() > t_max[i] + tiny {
                        outside.push(format!("{}: cable {i} outside [{}, {}]: lowest {} highest {}", ctx(), t_min[i], t_max[i], mine.lowest, mine.highest()));
                    }
                }
                let err = (sum - f).length() / f.length();
                worst_balance = worst_balance.max(err);
                if err > 1e-9 {
                    let at_limit: Vec<usize> = (0..4).filter(|&i| states[i].horizontal == pose.cables[i].lo || states[i].horizontal == pose.cables[i].hi).collect();
                    unbalanced_at_limit += !at_limit.is_empty() as usize;
                    unbalanced.push(format!(
                        "{}: Σ cable forces {sum} vs f {f} (relative {err:.2e}, Σ V − f_z = {:.3e} N = {:.2e}·t_max; cables at a limit of H: {at_limit:?})",
                        ctx(),
                        sum.z - f.z,
                        (sum.z - f.z) / rig.scale()
                    ));
                }
            }
        }
    }
    println!(
        "distributions: {held} held cases checked ({} unbalanced, {unbalanced_at_limit} of them with a cable at a limit of H; {} outside a limit, {} inconsistent states), {refused} refused ones give none; \
         worst balance {worst_balance:.2e}·|f|, worst excess over a limit {worst_limit:.2e}·t_max",
        unbalanced.len(),
        outside.len(),
        inconsistent.len()
    );
    let show = |v: &[String]| v.iter().take(3).cloned().collect::<Vec<_>>().join("\n  ");
    assert!(inconsistent.is_empty(), "{} states are not the cable at their H:\n  {}", inconsistent.len(), show(&inconsistent));
    assert!(outside.is_empty(), "{} distributions leave a limit:\n  {}", outside.len(), show(&outside));
    assert!(unbalanced.is_empty(), "{} of {held} distributions do not balance f:\n  {}", unbalanced.len(), show(&unbalanced));
    assert!(held > 500 && refused > 500, "{held} held, {refused} refused");
}

// ---------------------------------------------------------------------------
// 4. Light cables converge to straight ones.
// ---------------------------------------------------------------------------

fn volume(overrides: &[&str]) -> Vec<u8> {
    let s = common::table1(overrides);
    cpu::evaluate(&s, &ProgressBar::hidden()).unwrap().data
}

#[test]
fn light_cables_converge_to_the_straight_bitmask() {
    let straight = volume(&["grid.spacing=2"]);
    let zero = common::table1(&["grid.spacing=2", "cables.linear_density=0.0"]);
    assert!(!zero.robot.cable.sags());
    assert!(cablespace::physics::PoseEvaluator::new(&zero.robot, &zero.motion).sag().is_none(), "density 0 takes the straight code path");
    assert_eq!(cpu::evaluate(&zero, &ProgressBar::hidden()).unwrap().data, straight, "density 0 is the straight code bit for bit");
    let mut counts = Vec::new();
    // Down to the lightest cable modelled (10⁻⁵ N/m: 1.02·10⁻⁶ kg/m here).
    for rho in ["1e-2", "1e-3", "1e-5", "1.1e-6"] {
        let sag = volume(&["grid.spacing=2", &format!("cables.linear_density={rho}")]);
        assert_eq!(sag.len(), straight.len());
        let differ = sag.iter().zip(&straight).filter(|(a, b)| a != b).count();
        let bits = sag.iter().zip(&straight).map(|(a, b)| (a ^ b).count_ones() as usize).sum::<usize>();
        counts.push((rho, differ, bits));
    }
    println!("straight limit ({} nodes, Table 1 at 2 m): differing voxels (bits) by density: {counts:?}", straight.len());
    for k in 1..counts.len() {
        assert!(counts[k].1 <= counts[k - 1].1, "differing voxels do not decrease: {counts:?}");
    }
    assert!(counts[0].1 > counts[counts.len() - 1].1, "no convergence seen: {counts:?}");
    assert_eq!(counts.last().unwrap().1, 0, "1.1e-6 kg/m differs from straight cables: {counts:?}");
}

// ---------------------------------------------------------------------------
// 5. Bad input.
// ---------------------------------------------------------------------------

fn run_with_cables(dir: &Path, name: &str, cables: &str) -> Output {
    let table1 = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/table1.toml")).unwrap();
    let text = format!("{}\n[cables]\n{cables}\n", table1.replace("spacing = 0.5 ", "spacing = 2.0 "));
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    Command::new(env!("CARGO_BIN_EXE_cablespace"))
        .args(["volume", "--config", path.to_str().unwrap(), "--out", dir.join(name).to_str().unwrap()])
        .env("NODEVICE_SELECT", "1")
        .output()
        .unwrap()
}

fn assert_refused(o: &Output, what: &str, needle: &str) {
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!stderr.contains("panicked"), "{what}: {stderr}");
    assert_eq!(o.status.code(), Some(2), "{what}: exit {:?}, stderr: {stderr}", o.status.code());
    assert_eq!(stderr.trim_end().lines().count(), 1, "{what}: one line: {stderr}");
    assert!(stderr.contains(needle), "{what}: `{needle}` not named: {stderr}");
}

#[test]
fn bad_cable_input_is_refused_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    for (name, cables, needle) in [
        ("negative", "linear_density = -1", "cables.linear_density"),
        ("nan", "linear_density = nan", "cables.linear_density"),
        ("infinite", "linear_density = inf", "cables.linear_density"),
        ("beyond", "linear_density = 1e4", "cables.linear_density"),
        ("no_pose_hangs", "linear_density = 200", "cables.linear_density"),
        ("stiffness", "axial_stiffness = -5", "cables.axial_stiffness"),
        ("stiffness_nan", "linear_density = 0.05\naxial_stiffness = nan", "cables.axial_stiffness"),
    ] {
        assert_refused(&run_with_cables(dir.path(), name, cables), cables, needle);
    }
    // A sane density runs.
    let o = run_with_cables(dir.path(), "ok", "linear_density = 0.05");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// 50 kg/m (w = 490 N/m) with t_max = 980 N: every pose has at least three
/// cables spanning ≥ 25 m, each of which needs ≥ (w/2)·ℓ > 6 kN at its
/// pulley, so no pose can be held; the input should be refused, not
/// answered with an empty workspace.
#[test]
fn a_cable_too_heavy_for_every_pose_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    // The physics agrees: at every node some cable can hold nothing.
    let mut s = common::table1(&["grid.spacing=2"]);
    s.robot.cable = CableModel { linear_density: 50.0 };
    let eval = SagEvaluator::new(&s.robot, &s.motion);
    let held = (0..s.grid.len())
        .filter(|n| {
            let (i, j, k) = (n % s.grid.nx, n / s.grid.nx % s.grid.ny, n / (s.grid.nx * s.grid.ny));
            eval.pose(s.grid.node(i, j, k)).limit.is_none()
        })
        .count();
    assert_eq!(held, 0, "nodes with every cable within its limits");
    assert_refused(&run_with_cables(dir.path(), "heavy", "linear_density = 50"), "linear_density = 50", "cables.linear_density");
}

#[test]
fn tolerance_is_relative_to_the_largest_t_max() {
    let p = SagPose::new(&Robot::square_pulleys(15.0, 50.0), DVec3::new(1.0, 2.0, 5.0), 0.05 * G, [10.0; 4], [500.0, 980.0, 700.0, 600.0]);
    assert_eq!(p.tolerance, TOLERANCE_REL * 980.0);
}
