//! Feasibility of a pose with four heavy cables (docs/model.md, "Sagging
//! cables"), in f64: the CPU reference the GPU kernel is checked against.
//!
//! Cable i pulls the platform with H_i·ĥ_i + V_i(H_i)·e_z ([`Catenary`]). A
//! required force f is held iff some H in the box Π [lo_i, hi_i] (each
//! cable's horizontal tensions within its limits) satisfies
//!
//! Σ H_i·ĥ_i = f_xy   (two linear equations: a polygon P of H)       (S3)
//! Σ V_i(H_i) = f_z   (one smooth equation)                           (S4)
//!
//! P is convex and g = Σ V_i is continuous, so (S4) has a solution on P iff
//! min_P g ≤ f_z ≤ max_P g. Each V_i is concave below its inflection and
//! convex above, so on a box where every cable lies on one side, g is
//! bounded above and below by linear functions (tangents on concave sides,
//! chords on convex ones) whose extremes over the box ∩ (S3) are linear
//! programs, solved exactly at their vertices. Branch and bound on those
//! bounds decides each side: exact except where f_z is within
//! [`tolerance`] of min_P g or max_P g.

use glam::{DVec2, DVec3};

use super::catenary::{Admissible, CableState, Catenary, hyp};

/// Decisions are exact outside this band around the extremes of Σ V_i,
/// relative to the largest t_max (98 µN for Table 1).
pub const TOLERANCE_REL: f64 = 1e-7;

/// Below this horizontal span a cable is taken as vertical, m.
pub const VERTICAL_SPAN: f64 = 1e-9;

/// Boxes the branch and bound may visit for one decision.
const MAX_BOXES: usize = 20_000;

/// Why a cable can hold no tension at this pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CableLimit {
    /// Its largest tension exceeds t_max whatever the horizontal tension:
    /// it cannot hold its own weight here; the least it can have, N.
    OwnWeight { least_tension: f64 },
    /// It cannot keep its lowest tension at t_min within t_max.
    Slack,
    /// Within its limits it hangs below the ground (z = 0) at every
    /// tension: it would lie on the pitch.
    Ground,
    /// The platform is right below a pulley's level or above it with the
    /// cable vertical: it cannot pull the platform up.
    AbovePulley,
}

/// One cable at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagCable {
    /// ĥ: horizontal unit vector toward the pulley (zero for a vertical
    /// cable).
    pub dir: DVec2,
    pub catenary: Catenary,
    /// Horizontal tensions within the limits, N.
    pub lo: f64,
    pub hi: f64,
    /// V(H)'s inflection in [lo, hi] (NaN until a branch and bound needs it).
    pub inflection: f64,
    /// V′ at the inflection: the least slope of V on [lo, hi].
    pub inflection_slope: f64,
    /// V at `lo` and at `hi` (a vertical cable: the ends of its range), N:
    /// V increases with H, so these bound it.
    pub v_lo: f64,
    pub v_hi: f64,
    /// A vertical cable (the platform right below its pulley) pulls
    /// straight up with any V in this range, N.
    pub vertical: Option<(f64, f64)>,
}

impl SagCable {
    /// Upper (`sign` = 1) or lower (`sign` = −1) linear bound s·H + c of
    /// sign·V on [a, b].
    ///
    /// On one side of the inflection: a tangent where sign·V is concave,
    /// the chord where it is convex. Across it: V′ is least at the
    /// inflection (s₀ = V′(I)), so V(b) − s₀·(b − H) ≥ V(H) ≥ V(a) + s₀·(H − a);
    /// nearly exact for a taut cable, whose V′ hardly changes.
    fn bound(&self, a: f64, b: f64, sign: f64) -> (f64, f64) {
        let c = &self.catenary;
        if b - a <= 1e-15 * b {
            return (0.0, sign * c.vertical(b));
        }
        if a < self.inflection && self.inflection < b {
            let s = self.inflection_slope;
            return if sign > 0.0 { (s, c.vertical(b) - s * b) } else { (-s, -(c.vertical(a) - s * a)) };
        }
        let concave = b <= self.inflection;
        // sign·V is concave where V is concave and sign = 1, or V convex and
        // sign = −1: bounded above by a tangent; otherwise by the chord.
        if concave == (sign > 0.0) {
            let m = 0.5 * (a + b);
            let s = sign * c.vertical_slope(m);
            (s, sign * c.vertical(m) - s * m)
        } else {
            let (va, vb) = (c.vertical(a), c.vertical(b));
            let s = sign * (vb - va) / (b - a);
            (s, sign * va - s * a)
        }
    }

    /// sign·V at H (a vertical cable: its extreme in that direction).
    fn signed_value(&self, h: f64, sign: f64) -> f64 {
        match self.vertical {
            Some((lo, hi)) => {
                if sign > 0.0 {
                    hi
                } else {
                    -lo
                }
            }
            None => sign * self.catenary.vertical(h),
        }
    }
}

/// The four cables at one pose, ready to decide any required force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagPose {
    pub cables: [SagCable; 4],
    /// The first cable that can hold nothing here, and why.
    pub limit: Option<(usize, CableLimit)>,
    /// Every cable's reason, where it can hold nothing here.
    pub failed: [Option<CableLimit>; 4],
    /// Absolute tolerance of the decisions, N.
    pub tolerance: f64,
}

/// The extremes of Σ V over P's vertices: (value, vertex) for the largest
/// and the smallest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VertexExtremes {
    pub max: (f64, [f64; 4]),
    pub min: (f64, [f64; 4]),
}

/// The vertices of P in a box: at most 6 pairs × 4 corners.
#[derive(Debug, Clone, Copy)]
struct Vertices {
    h: [[f64; 4]; 24],
    n: usize,
}

impl Vertices {
    fn iter(&self) -> impl Iterator<Item = [f64; 4]> + '_ {
        self.h[..self.n].iter().copied()
    }
}

/// P's vertices for one horizontal force and what has been learnt of Σ V
/// on them ([`SagPose::face`]).
#[derive(Debug, Clone, Copy)]
pub struct Face {
    fxy: DVec2,
    vertices: Vertices,
    /// Σ V at the vertices guessed to have the largest and the smallest.
    guess: (f64, f64),
    /// Σ V's extremes over every vertex, once needed.
    extremes: Option<Option<VertexExtremes>>,
}

/// P's vertex candidates of the full box as linear functions of f_xy:
/// with cables i, j at bounds, (S3) gives H_k = H_k⁰ + q_k·f_xy and
/// H_l = H_l⁰ + q_l·f_xy, so each load case's vertices cost two dot
/// products apiece ([`SagPose::vertex_basis`]).
#[derive(Debug, Clone, Copy)]
pub struct VertexBasis {
    /// Per pair of [`PAIRS`]: q_k and q_l, or `None` where cables k and l
    /// are parallel.
    q: [Option<(DVec2, DVec2)>; 6],
    /// Per pair and corner: H_k⁰, H_l⁰.
    base: [[f64; 2]; 24],
}

/// A box of horizontal tensions.
type HBox = ([f64; 4], [f64; 4]);

/// The six pairs (i, j) of cables held at bounds at a vertex of P, and the
/// other two (k, l) solved from (S3).
const PAIRS: [((usize, usize), (usize, usize)); 6] =
    [((0, 1), (2, 3)), ((0, 2), (1, 3)), ((0, 3), (1, 2)), ((1, 2), (0, 3)), ((1, 3), (0, 2)), ((2, 3), (0, 1))];

impl SagPose {
    /// The cables of weight `weight` N/m from the platform at `x` to
    /// `pulleys`, with each cable's limits.
    pub fn new(pulleys: &[DVec3; 4], x: DVec3, weight: f64, t_min: [f64; 4], t_max: [f64; 4]) -> SagPose {
        let mut failed = [None; 4];
        let mut limit = None;
        let scale = t_max.iter().fold(0f64, |a, b| a.max(*b));
        let cables = std::array::from_fn(|i| {
            let to = pulleys[i] - x;
            let span = to.truncate().length();
            let rise = to.z;
            let catenary = Catenary { span: span.max(VERTICAL_SPAN), rise, weight };
            let mut cable = SagCable { dir: DVec2::ZERO, catenary, lo: 0.0, hi: 0.0, inflection: 0.0, inflection_slope: 0.0, v_lo: 0.0, v_hi: 0.0, vertical: None };
            let mut fail = |why| {
                failed[i] = Some(why);
                if limit.is_none() {
                    limit = Some((i, why));
                }
            };
            if x.z < 0.0 {
                // The platform end itself is below the ground.
                fail(CableLimit::Ground);
                return cable;
            }
            if span < VERTICAL_SPAN {
                // Tension t_p at the platform, t_p + w·h at the pulley.
                if rise <= 0.0 {
                    fail(CableLimit::AbovePulley);
                } else if t_min[i].max(0.0) > t_max[i] - weight * rise {
                    fail(CableLimit::OwnWeight { least_tension: weight * rise + t_min[i].max(0.0) });
                } else {
                    cable.vertical = Some((t_min[i].max(0.0), t_max[i] - weight * rise));
                    (cable.v_lo, cable.v_hi) = (t_min[i].max(0.0), t_max[i] - weight * rise);
                }
                return cable;
            }
            cable.dir = to.truncate() / span;
            // The cable may not dip below the ground z = 0 (nor below the
            // platform where that stands lower).
            match catenary.admissible(t_min[i], t_max[i], x.z.max(0.0)) {
                Admissible::OwnWeight { least_tension } => fail(CableLimit::OwnWeight { least_tension }),
                Admissible::Slack => fail(CableLimit::Slack),
                Admissible::Ground => fail(CableLimit::Ground),
                Admissible::Interval { lo, hi, v_lo, v_hi } => {
                    (cable.lo, cable.hi, cable.v_lo, cable.v_hi) = (lo, hi, v_lo, v_hi);
                    // Found when a branch and bound needs it.
                    cable.inflection = f64::NAN;
                }
            }
            cable
        });
        SagPose { cables, limit, failed, tolerance: TOLERANCE_REL * scale }
    }

    fn full_box(&self) -> HBox {
        (self.cables.map(|c| c.lo), self.cables.map(|c| c.hi))
    }

    /// sign·Σ V_i at H.
    fn signed_sum(&self, h: &[f64; 4], sign: f64) -> f64 {
        (0..4).map(|i| self.cables[i].signed_value(h[i], sign)).sum()
    }

    /// The vertices of P ∩ `b`: two cables at bounds, the other two from (S3).
    fn vertices(&self, b: &HBox, fxy: DVec2) -> Vertices {
        let (lo, hi) = *b;
        let slack = 1e-12 * self.tolerance.max(1e-300) / TOLERANCE_REL;
        let mut out = Vertices { h: [[0.0; 4]; 24], n: 0 };
        for &((i, j), (k, l)) in &PAIRS {
            let (dk, dl) = (self.cables[k].dir, self.cables[l].dir);
            let det = dk.perp_dot(dl);
            if det.abs() < 1e-12 {
                continue;
            }
            for corner in 0..4 {
                if corner & 1 == 1 && lo[i] == hi[i] || corner & 2 == 2 && lo[j] == hi[j] {
                    continue;
                }
                let hi_i = if corner & 1 == 0 { lo[i] } else { hi[i] };
                let hi_j = if corner & 2 == 0 { lo[j] } else { hi[j] };
                let r = fxy - hi_i * self.cables[i].dir - hi_j * self.cables[j].dir;
                let hk = r.perp_dot(dl) / det;
                let hl = dk.perp_dot(r) / det;
                if hk < lo[k] - slack || hk > hi[k] + slack || hl < lo[l] - slack || hl > hi[l] + slack {
                    continue;
                }
                let h = &mut out.h[out.n];
                h[i] = hi_i;
                h[j] = hi_j;
                h[k] = hk.clamp(lo[k], hi[k]);
                h[l] = hl.clamp(lo[l], hi[l]);
                out.n += 1;
            }
        }
        out
    }

    /// The largest value of the linear upper bound of sign·g over the box
    /// ∩ (S3), at which vertex; `None` when the box misses P.
    fn bound_over(&self, b: &HBox, fxy: DVec2, sign: f64) -> Option<(f64, [f64; 4])> {
        let lines: [(f64, f64); 4] = std::array::from_fn(|i| {
            let c = &self.cables[i];
            match c.vertical {
                Some(_) => (0.0, c.signed_value(0.0, sign)),
                None => c.bound(b.0[i], b.1[i], sign),
            }
        });
        self.vertices(b, fxy)
            .iter()
            .map(|h| ((0..4).map(|i| lines[i].0 * h[i] + lines[i].1).sum::<f64>(), h))
            .fold(None, |best: Option<(f64, [f64; 4])>, (v, h)| match best {
                Some((bv, _)) if bv >= v => best,
                _ => Some((v, h)),
            })
    }

    /// Branch and bound over boxes for sign·g ≥ `target` on P: a point of P
    /// that reaches it (within the tolerance), or `None` when every box is
    /// bounded below it. With `target` = None, the largest sign·g found
    /// (within the tolerance of the true one) and where.
    fn search(&self, fxy: DVec2, sign: f64, target: Option<f64>) -> Option<(f64, [f64; 4])> {
        self.with_inflections().search_with_inflections(fxy, sign, target)
    }

    fn search_with_inflections(&self, fxy: DVec2, sign: f64, target: Option<f64>) -> Option<(f64, [f64; 4])> {
        let mut best: Option<(f64, [f64; 4])> = None;
        let mut stack: Vec<HBox> = vec![self.full_box()];
        let mut visited = 0;
        while let Some(b) = stack.pop() {
            visited += 1;
            let Some((upper, h)) = self.bound_over(&b, fxy, sign) else { continue };
            let value = self.signed_sum(&h, sign);
            if best.is_none_or(|(v, _)| value > v) {
                best = Some((value, h));
            }
            let floor = match target {
                Some(t) => t,
                None => best.map_or(f64::NEG_INFINITY, |(v, _)| v),
            };
            if let Some(t) = target
                && value >= t
            {
                return Some((value, h));
            }
            if upper < floor + if target.is_some() { 0.0 } else { self.tolerance } {
                continue;
            }
            if upper - value <= self.tolerance || visited >= MAX_BOXES {
                // Within the tolerance of the target (or of the best).
                if target.is_some() {
                    return Some((value, h));
                }
                continue;
            }
            // Split the cable whose bound is loosest at the vertex.
            let gap = |i: usize| {
                let c = &self.cables[i];
                if c.vertical.is_some() || b.1[i] - b.0[i] <= 1e-15 * b.1[i] {
                    return f64::NEG_INFINITY;
                }
                let (s, k) = c.bound(b.0[i], b.1[i], sign);
                s * h[i] + k - sign * c.catenary.vertical(h[i])
            };
            let i = (0..4).max_by(|a, c| gap(*a).total_cmp(&gap(*c))).unwrap_or(0);
            if gap(i) == f64::NEG_INFINITY {
                // Nothing left to split: the bound is as tight as it gets.
                if target.is_some() {
                    return Some((value, h));
                }
                continue;
            }
            let mid = 0.5 * (b.0[i] + b.1[i]);
            let (mut left, mut right) = (b, b);
            left.1[i] = mid;
            right.0[i] = mid;
            // The half holding the vertex first.
            if h[i] <= mid {
                stack.push(right);
                stack.push(left);
            } else {
                stack.push(left);
                stack.push(right);
            }
        }
        if target.is_some() { None } else { best }
    }

    /// Is the required force `f` held (within [`Self::tolerance`])?
    pub fn holds(&self, f: DVec3) -> bool {
        self.witnesses(f).is_some()
    }

    /// The largest and the smallest Σ V over the vertices of P for the
    /// horizontal force `fxy`, each with its vertex; `None` where P is empty.
    /// Two cables sit at bounds at a vertex, so only the other two's V is
    /// evaluated.
    pub fn vertex_extremes(&self, fxy: DVec2) -> Option<VertexExtremes> {
        self.extremes_of(&self.vertices(&self.full_box(), fxy))
    }

    fn extremes_of(&self, vertices: &Vertices) -> Option<VertexExtremes> {
        let mut ext: Option<VertexExtremes> = None;
        for h in vertices.iter() {
            let (up, down) = self.vertex_sums(&h);
            match &mut ext {
                None => ext = Some(VertexExtremes { max: (up, h), min: (down, h) }),
                Some(e) => {
                    if up > e.max.0 {
                        e.max = (up, h);
                    }
                    if down < e.min.0 {
                        e.min = (down, h);
                    }
                }
            }
        }
        ext
    }

    /// Σ V at a vertex of the full box, reaching up and down (a vertical
    /// cable pulls anywhere in its range).
    #[inline]
    fn vertex_sums(&self, h: &[f64; 4]) -> (f64, f64) {
        let (mut up, mut down) = (0.0, 0.0);
        for (i, c) in self.cables.iter().enumerate() {
            let (u, d) = match c.vertical {
                Some(_) => (c.v_hi, c.v_lo),
                None if h[i] == c.lo => (c.v_lo, c.v_lo),
                None if h[i] == c.hi => (c.v_hi, c.v_hi),
                None => {
                    let v = c.catenary.vertical(h[i]);
                    (v, v)
                }
            };
            up += u;
            down += d;
        }
        (up, down)
    }

    /// The full box's vertex candidates for any f_xy.
    pub fn vertex_basis(&self) -> VertexBasis {
        let (lo, hi) = self.full_box();
        let mut basis = VertexBasis { q: [None; 6], base: [[0.0; 2]; 24] };
        for (p, &((i, j), (k, l))) in PAIRS.iter().enumerate() {
            let (dk, dl) = (self.cables[k].dir, self.cables[l].dir);
            let det = dk.perp_dot(dl);
            if det.abs() < 1e-12 {
                continue;
            }
            basis.q[p] = Some((DVec2::new(dl.y, -dl.x) / det, DVec2::new(-dk.y, dk.x) / det));
            for corner in 0..4 {
                let hi_i = if corner & 1 == 0 { lo[i] } else { hi[i] };
                let hi_j = if corner & 2 == 0 { lo[j] } else { hi[j] };
                let r = -(hi_i * self.cables[i].dir + hi_j * self.cables[j].dir);
                basis.base[4 * p + corner] = [r.perp_dot(dl) / det, dk.perp_dot(r) / det];
            }
        }
        basis
    }

    /// The vertices of P (the full box) for `fxy`, from the basis.
    fn vertices_from(&self, basis: &VertexBasis, fxy: DVec2) -> Vertices {
        let (lo, hi) = self.full_box();
        let slack = 1e-12 * self.tolerance.max(1e-300) / TOLERANCE_REL;
        let mut out = Vertices { h: [[0.0; 4]; 24], n: 0 };
        for (p, &((i, j), (k, l))) in PAIRS.iter().enumerate() {
            let Some((qk, ql)) = basis.q[p] else { continue };
            let (dk, dl) = (qk.dot(fxy), ql.dot(fxy));
            for corner in 0..4 {
                if corner & 1 == 1 && lo[i] == hi[i] || corner & 2 == 2 && lo[j] == hi[j] {
                    continue;
                }
                let [k0, l0] = basis.base[4 * p + corner];
                let (hk, hl) = (k0 + dk, l0 + dl);
                if hk < lo[k] - slack || hk > hi[k] + slack || hl < lo[l] - slack || hl > hi[l] + slack {
                    continue;
                }
                let h = &mut out.h[out.n];
                h[i] = if corner & 1 == 0 { lo[i] } else { hi[i] };
                h[j] = if corner & 2 == 0 { lo[j] } else { hi[j] };
                h[k] = hk.clamp(lo[k], hi[k]);
                h[l] = hl.clamp(lo[l], hi[l]);
                out.n += 1;
            }
        }
        out
    }

    /// Is f_z beyond Σ V_i(hi_i) or below Σ V_i(lo_i) where every V_i
    /// increases with H_i, so that no point of the box reaches it? V′ =
    /// (h/d)/S² + x²·d·S·S′/L > 0 for a cable rising to its pulley (h ≥ 0);
    /// one falling to it (h < 0) may turn, and then this says nothing.
    fn beyond_the_ends(&self, fz: f64) -> bool {
        if self.cables.iter().any(|c| c.vertical.is_none() && c.catenary.rise < 0.0) {
            return false;
        }
        fz > self.cables.iter().map(|c| c.v_hi).sum::<f64>() || fz < self.cables.iter().map(|c| c.v_lo).sum::<f64>()
    }

    /// P's vertices for the horizontal force `fxy`, with a guess at the
    /// ones where Σ V is largest and smallest: each V replaced by its chord
    /// on [lo, hi] (nearly exact for taut cables).
    pub fn face(&self, basis: &VertexBasis, fxy: DVec2) -> Face {
        let vertices = self.vertices_from(basis, fxy);
        let slopes: [f64; 4] = std::array::from_fn(|i| {
            let c = &self.cables[i];
            if c.vertical.is_some() || c.hi <= c.lo { 0.0 } else { (c.v_hi - c.v_lo) / (c.hi - c.lo) }
        });
        // Σ V along the chords, less the constant Σ (V_i(lo_i) − s_i·lo_i).
        let chord = |h: &[f64; 4]| -> f64 { (0..4).map(|i| slopes[i] * h[i]).sum() };
        let (mut up, mut down) = (0, 0);
        let (mut best_up, mut best_down) = (f64::NEG_INFINITY, f64::INFINITY);
        for (k, h) in vertices.iter().enumerate() {
            let e = chord(&h);
            if e > best_up {
                (best_up, up) = (e, k);
            }
            if e < best_down {
                (best_down, down) = (e, k);
            }
        }
        let sums = if vertices.n == 0 { (f64::NEG_INFINITY, f64::INFINITY) } else { (self.vertex_sums(&vertices.h[up]).0, self.vertex_sums(&vertices.h[down]).1) };
        Face { fxy, vertices, guess: sums, extremes: None }
    }

    /// The decision for f_z on `face` from its vertices where they settle
    /// it, as [`Self::vertex_decision`] decides from all of them, but with
    /// Σ V first at the guessed vertices only: held where the guesses
    /// already bracket f_z; not held where f_z lies beyond Σ V_i(hi_i) or
    /// below Σ V_i(lo_i) or P is empty; else every vertex, then `None` where
    /// only a branch and bound can tell.
    pub fn face_decision(&self, face: &mut Face, fz: f64) -> Option<bool> {
        if face.vertices.n == 0 {
            return Some(false);
        }
        if self.beyond_the_ends(fz) {
            return Some(false);
        }
        let (top, bottom) = (face.guess.0 >= fz, face.guess.1 <= fz);
        if top && bottom {
            return Some(true);
        }
        let e = *face.extremes.get_or_insert_with(|| self.extremes_of(&face.vertices));
        self.vertex_decision(&e, fz)
    }

    /// The decision for f_z from the vertices alone, where they settle it:
    /// held where f_z lies between their extremes, not held where f_z lies
    /// beyond Σ V_i(hi_i) or below Σ V_i(lo_i) (each V_i increases with H_i,
    /// so no point of the box does better); `None` where only a branch and
    /// bound can tell.
    pub fn vertex_decision(&self, ext: &Option<VertexExtremes>, fz: f64) -> Option<bool> {
        let Some(e) = ext else { return Some(false) };
        if fz <= e.max.0 && fz >= e.min.0 {
            return Some(true);
        }
        if (fz > e.max.0 || fz < e.min.0) && self.beyond_the_ends(fz) {
            return Some(false);
        }
        None
    }

    /// Is f_z beyond what Σ V can reach on `face`, by the linear bounds
    /// V_i(hi_i) − s_i·(hi_i − H) ≥ V_i(H) ≥ V_i(lo_i) + s_i·(H − lo_i), s_i a
    /// lower bound of V_i′ on [lo_i, hi_i] ([`Catenary::least_slope_on`]):
    /// the bounds' extremes over P are at its vertices.
    fn beyond_the_slope_bound(&self, face: &Face, slopes: &[f64; 4], fz: f64) -> bool {
        let linear = |h: &[f64; 4]| (0..4).map(|i| slopes[i] * h[i]).sum::<f64>();
        let vertices = face.vertices.iter();
        if fz > face.guess.0 {
            let top: f64 = self.cables.iter().zip(slopes).map(|(c, s)| c.v_hi - s * c.hi).sum();
            top + vertices.map(|h| linear(&h)).fold(f64::NEG_INFINITY, f64::max) < fz
        } else {
            let bottom: f64 = self.cables.iter().zip(slopes).map(|(c, s)| c.v_lo - s * c.lo).sum();
            bottom + vertices.map(|h| linear(&h)).fold(f64::INFINITY, f64::min) > fz
        }
    }

    /// Each cable's inflection found, for the branch and bound.
    pub fn with_inflections(&self) -> SagPose {
        let mut pose = *self;
        for c in pose.cables.iter_mut().filter(|c| c.vertical.is_none()) {
            c.inflection = c.catenary.inflection(c.lo, c.hi);
            // Less 10⁻⁹ of it: the inflection is found to 10⁻⁶ of H, where
            // V′ is within 10⁻¹² of its least value.
            c.inflection_slope = c.catenary.vertical_slope(c.inflection) * (1.0 - 1e-9);
        }
        pose
    }

    /// Is f held, for a pose [`Self::with_inflections`] and the vertex
    /// extremes `ext` at f's horizontal part?
    pub fn holds_beyond_the_vertices(&self, ext: &Option<VertexExtremes>, f: DVec3) -> bool {
        let Some(e) = ext else { return false };
        if f.z > e.max.0 {
            self.search_with_inflections(f.truncate(), 1.0, Some(f.z)).is_some()
        } else if f.z < e.min.0 {
            self.search_with_inflections(f.truncate(), -1.0, Some(-f.z)).is_some()
        } else {
            true
        }
    }

    /// Two points of P, one with Σ V ≥ f_z and one with Σ V ≤ f_z (the
    /// proof that f is held), or `None` when it is not.
    fn witnesses(&self, f: DVec3) -> Option<([f64; 4], [f64; 4])> {
        if self.limit.is_some() {
            return None;
        }
        let fxy = f.truncate();
        let e = self.vertex_extremes(fxy)?;
        let top = if e.max.0 >= f.z { e.max.1 } else { self.search(fxy, 1.0, Some(f.z))?.1 };
        let bottom = if e.min.0 <= f.z { e.min.1 } else { self.search(fxy, -1.0, Some(-f.z))?.1 };
        Some((top, bottom))
    }

    /// [min_P Σ V, max_P Σ V] for the horizontal force `fxy` (each within
    /// the tolerance), `None` where P is empty.
    pub fn vertical_range(&self, fxy: DVec2) -> Option<(f64, f64)> {
        if self.limit.is_some() {
            return None;
        }
        let max = self.search(fxy, 1.0, None)?.0;
        let min = -self.search(fxy, -1.0, None)?.0;
        Some((min, max))
    }

    /// Signed distance of `fxy` to the edge of the horizontal forces the
    /// cables can make, {Σ H_i·ĥ_i : H in the box}, N (a zonogon): ≥ 0 iff P
    /// is not empty.
    pub fn horizontal_margin(&self, fxy: DVec2) -> f64 {
        if self.limit.is_some() {
            return f64::NEG_INFINITY;
        }
        let centre: DVec2 = self.cables.iter().map(|c| 0.5 * (c.lo + c.hi) * c.dir).sum();
        let mut margin = f64::INFINITY;
        for e in &self.cables {
            if e.vertical.is_some() {
                continue;
            }
            let n = e.dir.perp();
            let reach: f64 = self.cables.iter().map(|c| 0.5 * (c.hi - c.lo) * n.dot(c.dir).abs()).sum();
            margin = margin.min(reach - n.dot(fxy - centre).abs());
        }
        margin
    }

    /// Signed margin of the required force `f`, N: the horizontal margin
    /// where P is empty, else min(max_P ΣV − f_z, f_z − min_P ΣV).
    pub fn margin(&self, f: DVec3) -> f64 {
        let horizontal = self.horizontal_margin(f.truncate());
        if horizontal < 0.0 {
            return horizontal.min(-0.0);
        }
        match self.vertical_range(f.truncate()) {
            Some((lo, hi)) => (hi - f.z).min(f.z - lo),
            None => horizontal.min(-0.0),
        }
    }

    /// Bounds [lower, upper] of the true [`Self::margin`] of `f` without a
    /// branch and bound: Σ V's extremes over P lie between its vertex
    /// extremes and the least-slope linear bounds; exact where P is empty
    /// or the cables hold nothing. [`Self::margin`] itself is within
    /// [`Self::tolerance`] below the true one.
    pub fn margin_bounds(&self, f: DVec3) -> (f64, f64) {
        let horizontal = self.horizontal_margin(f.truncate());
        if horizontal < 0.0 {
            let m = horizontal.min(-0.0);
            return (m, m);
        }
        let face = self.face(&self.vertex_basis(), f.truncate());
        let Some(e) = self.extremes_of(&face.vertices) else {
            let m = self.margin(f);
            return (m, m);
        };
        let slopes: [f64; 4] = std::array::from_fn(|i| {
            let c = &self.cables[i];
            if c.vertical.is_some() { 0.0 } else { c.catenary.least_slope_on(c.lo, c.hi) }
        });
        let linear = |h: &[f64; 4]| (0..4).map(|i| slopes[i] * h[i]).sum::<f64>();
        let top: f64 = self.cables.iter().zip(slopes).map(|(c, s)| c.v_hi - s * c.hi).sum::<f64>() + face.vertices.iter().map(|h| linear(&h)).fold(f64::NEG_INFINITY, f64::max);
        let bottom: f64 = self.cables.iter().zip(slopes).map(|(c, s)| c.v_lo - s * c.lo).sum::<f64>() + face.vertices.iter().map(|h| linear(&h)).fold(f64::INFINITY, f64::min);
        ((e.max.0 - f.z).min(f.z - e.min.0), (top - f.z).min(f.z - bottom))
    }

    /// A tension distribution that holds `f`: each cable's state. The one
    /// nearest the straight-cable minimum-norm distribution (a local
    /// minimum of Σ (H_i·ℓ_i/d_i)², found by Newton's method from it) where
    /// that stays within the limits; otherwise the solution of (S3, S4) on
    /// the segment between the two points that prove f is held.
    pub fn distribution(&self, f: DVec3, straight: Option<[f64; 4]>) -> Option<[CableState; 4]> {
        if self.limit.is_some() {
            return None;
        }
        // A least-norm solution inside the limits proves f held by itself.
        if let Some(h) = straight.and_then(|t| self.least_norm(f, t)) {
            return Some(self.states(&h, f.z));
        }
        let (top, bottom) = self.witnesses(f)?;
        let h = straight.and_then(|t| self.least_norm_at_a_limit(f, t)).unwrap_or_else(|| self.on_segment(f, top, bottom));
        Some(self.states(&h, f.z))
    }

    /// Each cable's state at H (a vertical cable takes the rest of f_z).
    fn states(&self, h: &[f64; 4], fz: f64) -> [CableState; 4] {
        let others: f64 = (0..4).filter(|i| self.cables[*i].vertical.is_none()).map(|i| self.cables[i].catenary.vertical(h[i])).sum();
        let verticals = self.cables.iter().filter(|c| c.vertical.is_some()).count().max(1) as f64;
        std::array::from_fn(|i| {
            let c = &self.cables[i];
            match c.vertical {
                None => c.catenary.state(h[i]),
                Some((lo, hi)) => {
                    let v = ((fz - others) / verticals).clamp(lo, hi);
                    let w = c.catenary.weight;
                    let rise = c.catenary.rise;
                    CableState { horizontal: 0.0, vertical: v, tension_platform: v, tension_pulley: v + w * rise, tension_lowest: v, length: rise }
                }
            }
        })
    }

    /// Bisection for Σ V = f_z between `top` (≥) and `bottom` (≤).
    fn on_segment(&self, f: DVec3, top: [f64; 4], bottom: [f64; 4]) -> [f64; 4] {
        let at = |t: f64| -> [f64; 4] { std::array::from_fn(|i| bottom[i] + t * (top[i] - bottom[i])) };
        let g = |t: f64| -> f64 {
            let h = at(t);
            (0..4)
                .map(|i| match self.cables[i].vertical {
                    Some((lo, hi)) => lo + t * (hi - lo),
                    None => self.cables[i].catenary.vertical(h[i]),
                })
                .sum::<f64>()
                - f.z
        };
        let (mut a, mut b) = (0.0, 1.0);
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if g(m) <= 0.0 { a = m } else { b = m }
        }
        at(0.5 * (a + b))
    }

    /// Newton's method on the optimality conditions of min Σ τ_i² subject
    /// to (S3, S4), from the straight cable's minimum-norm tensions `t`;
    /// `None` unless it converges inside the limits.
    ///
    /// τ_i = H_i·ℓ_i/d_i is the tension a straight cable would have with
    /// the same horizontal force, so the start is exactly `t`, the horizontal
    /// balance reads Σ τ_i·u_i,xy = f_xy with the straight unit vectors, and
    /// a vertical cable is no special case (u_xy = 0, V = τ − w·h/2). In H the steep cables' weights (ℓ/d)² made the system
    /// singular as a cable neared the vertical (a pose 10⁻⁴ m off a pulley's
    /// vertical got another distribution than one right below it).
    fn least_norm(&self, f: DVec3, t: [f64; 4]) -> Option<[f64; 4]> {
        let cab = |i: usize| &self.cables[i];
        // τ per unit H (∞ for a vertical cable, whose τ is V itself).
        let ratio: [f64; 4] = std::array::from_fn(|i| {
            let c = &cab(i).catenary;
            if cab(i).vertical.is_some() { f64::INFINITY } else { hyp(c.span, c.rise) / c.span }
        });
        // A vertical cable's τ is its tension half way up, V + w·h/2: the
        // limit of H·ℓ/d as d → 0 (V = H·h/d − w·L/2 + O(d²)), so that the
        // distribution right below a pulley is the limit of those beside it.
        let half_weight = |i: usize| 0.5 * cab(i).catenary.weight * cab(i).catenary.rise;
        let value = |i: usize, tau: f64| if cab(i).vertical.is_some() { tau - half_weight(i) } else { cab(i).catenary.vertical(tau / ratio[i]) };
        let slope = |i: usize, tau: f64| if cab(i).vertical.is_some() { 1.0 } else { cab(i).catenary.vertical_slope(tau / ratio[i]) / ratio[i] };
        let (lo, hi): ([f64; 4], [f64; 4]) = (
            std::array::from_fn(|i| cab(i).vertical.map_or(cab(i).lo * ratio[i], |v| v.0 + half_weight(i))),
            std::array::from_fn(|i| cab(i).vertical.map_or(cab(i).hi * ratio[i], |v| v.1 + half_weight(i))),
        );
        // The straight unit vectors' horizontal parts, ĥ·d/ℓ.
        let g: [DVec2; 4] = std::array::from_fn(|i| if cab(i).vertical.is_some() { DVec2::ZERO } else { cab(i).dir / ratio[i] });
        let mut tau = t;
        // A basis (e1, e2) of the τ that leave Σ τ_i·u_i,xy unchanged.
        let e1 = null_direction(g[1], g[2], g[3], 0)?;
        let e2 = null_direction(g[0], g[2], g[3], 1).or_else(|| null_direction(g[0], g[1], g[3], 2))?;
        let dot = |a: &[f64; 4], b: &[f64; 4]| (0..4).map(|i| a[i] * b[i]).sum::<f64>();
        let s0: [f64; 4] = std::array::from_fn(|i| slope(i, tau[i]));
        let grad: [f64; 4] = std::array::from_fn(|i| 2.0 * tau[i]);
        let g1 = [dot(&s0, &e1), dot(&s0, &e2)];
        let mut nu = (dot(&grad, &e1) * g1[0] + dot(&grad, &e2) * g1[1]) / (g1[0] * g1[0] + g1[1] * g1[1]).max(1e-300);
        let scale = self.tolerance / TOLERANCE_REL;
        for _ in 0..40 {
            if (0..4).any(|i| cab(i).vertical.is_none() && tau[i] <= 0.0) {
                return None;
            }
            let s: [f64; 4] = std::array::from_fn(|i| slope(i, tau[i]));
            let curv: [f64; 4] = std::array::from_fn(|i| {
                if cab(i).vertical.is_some() {
                    return 0.0;
                }
                let e = 1e-6 * tau[i];
                (slope(i, tau[i] + e) - slope(i, tau[i] - e)) / (2.0 * e)
            });
            let phi = (0..4).map(|i| value(i, tau[i])).sum::<f64>() - f.z;
            let r = [
                (0..4).map(|i| (2.0 * tau[i] - nu * s[i]) * e1[i]).sum::<f64>(),
                (0..4).map(|i| (2.0 * tau[i] - nu * s[i]) * e2[i]).sum::<f64>(),
                phi,
            ];
            if r[0].abs().max(r[1].abs()) < 1e-12 * scale && phi.abs() < 1e-11 * (f.length() + scale) {
                let inside = (0..4).all(|i| tau[i] >= lo[i] && tau[i] <= hi[i]);
                // Back to H; a vertical cable has none (its V is the rest of f_z).
                return inside.then(|| std::array::from_fn(|i| if cab(i).vertical.is_some() { 0.0 } else { tau[i] / ratio[i] }));
            }
            let k: [f64; 4] = std::array::from_fn(|i| 2.0 - nu * curv[i]);
            let kk = |a: &[f64; 4], b: &[f64; 4]| (0..4).map(|i| k[i] * a[i] * b[i]).sum::<f64>();
            let m = [
                [kk(&e1, &e1), kk(&e1, &e2), -dot(&s, &e1)],
                [kk(&e2, &e1), kk(&e2, &e2), -dot(&s, &e2)],
                [dot(&s, &e1), dot(&s, &e2), 0.0],
            ];
            let step = solve3(m, [-r[0], -r[1], -r[2]])?;
            for i in 0..4 {
                tau[i] += step[0] * e1[i] + step[1] * e2[i];
            }
            nu += step[2];
        }
        None
    }
}

impl SagPose {
    /// Where the least-norm solution leaves the limits, the straight
    /// cable's minimum-norm tensions put one cable at a limit (λ clamped);
    /// so here: each cable in turn at each of its limits, the other three
    /// on the line (S3) leaves them, and Newton's method on (S4) along it
    /// from the point nearest the straight solution. Of the solutions
    /// inside the limits, the one of least Σ c_i H_i².
    fn least_norm_at_a_limit(&self, f: DVec3, t: [f64; 4]) -> Option<[f64; 4]> {
        let cat = |i: usize| &self.cables[i].catenary;
        let ratio: [f64; 4] = std::array::from_fn(|i| hyp(cat(i).span, cat(i).rise) / cat(i).span);
        let start: [f64; 4] = std::array::from_fn(|i| t[i] / ratio[i]);
        let mut best: Option<(f64, [f64; 4])> = None;
        for i in 0..4 {
            let others: Vec<usize> = (0..4).filter(|j| *j != i).collect();
            let d = |j: usize| self.cables[others[j]].dir;
            let Some(k) = null_direction(d(0), d(1), d(2), i) else { continue };
            for bound in [self.cables[i].lo, self.cables[i].hi] {
                // A point of the line: cables others[0], others[1] from (S3), others[2] = 0.
                let r = f.truncate() - bound * self.cables[i].dir;
                let det = d(0).perp_dot(d(1));
                if det.abs() < 1e-12 {
                    continue;
                }
                let mut base = [0.0; 4];
                base[i] = bound;
                base[others[0]] = r.perp_dot(d(1)) / det;
                base[others[1]] = d(0).perp_dot(r) / det;
                let at = |s: f64| -> [f64; 4] { std::array::from_fn(|j| base[j] + s * k[j]) };
                let kk: f64 = k.iter().map(|v| v * v).sum();
                let mut s = (0..4).map(|j| (start[j] - base[j]) * k[j]).sum::<f64>() / kk;
                let mut found = None;
                for _ in 0..60 {
                    let h = at(s);
                    if others.iter().any(|&j| h[j] <= 0.0) {
                        break;
                    }
                    let phi = (0..4).map(|j| cat(j).vertical(h[j])).sum::<f64>() - f.z;
                    if phi.abs() <= 1e-11 * (f.length() + self.tolerance / TOLERANCE_REL) {
                        found = Some(h);
                        break;
                    }
                    let slope: f64 = others.iter().map(|&j| cat(j).vertical_slope(h[j]) * k[j]).sum();
                    if slope == 0.0 || !slope.is_finite() {
                        break;
                    }
                    s -= phi / slope;
                }
                let Some(h) = found else { continue };
                let slack = 1e-9 * self.tolerance / TOLERANCE_REL;
                if (0..4).all(|j| h[j] >= self.cables[j].lo - slack && h[j] <= self.cables[j].hi + slack) {
                    let cost: f64 = (0..4).map(|j| (h[j] * ratio[j]).powi(2)).sum();
                    if best.is_none_or(|(c, _)| cost < c) {
                        best = Some((cost, std::array::from_fn(|j| h[j].clamp(self.cables[j].lo, self.cables[j].hi))));
                    }
                }
            }
        }
        best.map(|(_, h)| h)
    }
}

/// A direction of H with Σ H_i ĥ_i = 0 using the three cables other than
/// `skip` (the 2×3 system's null vector, by cross products).
fn null_direction(a: DVec2, b: DVec2, c: DVec2, skip: usize) -> Option<[f64; 4]> {
    let (ka, kb, kc) = (b.perp_dot(c), c.perp_dot(a), a.perp_dot(b));
    let norm = (ka * ka + kb * kb + kc * kc).sqrt();
    if norm < 1e-12 {
        return None;
    }
    let mut e = [0.0; 4];
    let others: Vec<usize> = (0..4).filter(|i| *i != skip).collect();
    e[others[0]] = ka / norm;
    e[others[1]] = kb / norm;
    e[others[2]] = kc / norm;
    Some(e)
}

/// Cramer's rule for a 3×3 system.
fn solve3(m: [[f64; 3]; 3], r: [f64; 3]) -> Option<[f64; 3]> {
    let det3 = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det3(m);
    if d.abs() < 1e-300 || !d.is_finite() {
        return None;
    }
    let col = |j: usize| {
        let mut a = m;
        for i in 0..3 {
            a[i][j] = r[i];
        }
        det3(a) / d
    };
    Some([col(0), col(1), col(2)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Robot;

    fn table1_pose(x: DVec3, density: f64) -> SagPose {
        SagPose::new(&Robot::square_pulleys(15.0, 50.0), x, density * 9.8, [10.0; 4], [980.0; 4])
    }

    #[test]
    fn the_centre_holds_the_platform() {
        let p = table1_pose(DVec3::new(0.0, 0.0, 5.0), 0.05);
        let f = DVec3::new(0.0, 0.0, 26.5 * 9.8);
        assert!(p.holds(f));
        let s = p.distribution(f, None).unwrap();
        let sum: DVec3 = (0..4).map(|i| s[i].horizontal * p.cables[i].dir.extend(0.0) + DVec3::Z * s[i].vertical).sum();
        assert!((sum - f).length() < 1e-9 * f.length(), "{sum} vs {f}");
    }

    /// The distribution balances the required force at off-centre poses
    /// and every case (the centre's symmetry would hide a wrong basis).
    #[test]
    fn distributions_balance_the_force() {
        let pulleys = Robot::square_pulleys(15.0, 50.0);
        let robot = Robot { cable: crate::cables::CableModel { linear_density: 0.05 }, ..Robot::table1() };
        let eval = SagEvaluator::new_with_acceleration(&robot, 2.0);
        let mut held = 0;
        for (x, y, z) in [(21.2, 0.0, 4.0), (-13.0, 7.0, 3.0), (5.0, -20.0, 11.0), (18.0, 18.0, 9.0), (-2.0, 21.0, 6.0)] {
            let x = DVec3::new(x, y, z);
            let pose = eval.pose(x);
            for case in 0..7 {
                let Some(s) = eval.distribution(&pose, x, case) else { continue };
                held += 1;
                let f = eval.forces[case];
                let sum: DVec3 = (0..4).map(|i| s[i].horizontal * (pulleys[i] - x).truncate().normalize().extend(0.0) + DVec3::Z * s[i].vertical).sum();
                assert!((sum - f).length() <= 1e-9 * f.length(), "{x} case {case}: {sum} vs {f}");
                for (i, c) in s.iter().enumerate() {
                    assert!(c.tension_lowest >= 10.0 - 1e-9 && c.tension_highest() <= 980.0 + 1e-9, "{x} case {case} cable {i}: {c:?}");
                }
            }
        }
        assert!(held >= 30, "{held}");
    }

    #[test]
    fn range_brackets_the_decision() {
        for (x, y, z) in [(0.0, 0.0, 5.0), (20.0, 3.0, 1.0), (24.0, 24.0, 0.5), (10.0, -22.0, 13.0)] {
            let p = table1_pose(DVec3::new(x, y, z), 0.05);
            let Some((lo, hi)) = p.vertical_range(DVec2::ZERO) else { continue };
            for fz in [lo - 1.0, lo + 1.0, 0.5 * (lo + hi), hi - 1.0, hi + 1.0] {
                let inside = fz >= lo && fz <= hi;
                assert_eq!(p.holds(DVec3::new(0.0, 0.0, fz)), inside, "({x},{y},{z}) fz {fz} in [{lo}, {hi}]");
            }
        }
    }
}

/// Per-robot constants for deciding the seven load cases with heavy cables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagEvaluator {
    pub pulleys: [DVec3; 4],
    /// Cable weight per metre, N/m.
    pub weight: f64,
    pub tension_min: [f64; 4],
    pub tension_max: [f64; 4],
    /// Required cable force f (eq. 4) of each load case, in bit order.
    pub forces: [DVec3; 7],
}

impl SagEvaluator {
    pub fn new(robot: &crate::geometry::Robot, motion: &crate::geometry::Motion) -> Self {
        Self::new_with_acceleration(robot, motion.acceleration)
    }

    /// The load cases at acceleration `a`, m/s².
    pub fn new_with_acceleration(robot: &crate::geometry::Robot, a: f64) -> Self {
        use crate::load::LoadCase;
        // Heavy cables are four-cable only (validation refuses the rest).
        let four = |v: Vec<f64>| <[f64; 4]>::try_from(v).unwrap_or([f64::NAN; 4]);
        SagEvaluator {
            pulleys: robot.four_pulleys().unwrap_or([DVec3::NAN; 4]),
            weight: robot.cable.weight(robot.gravity),
            tension_min: four(robot.cable_min()),
            tension_max: four(robot.cable_max()),
            forces: LoadCase::ALL.map(|c| super::required_force(robot, c.acceleration(a))),
        }
    }

    /// The cables at pose `x`.
    pub fn pose(&self, x: DVec3) -> SagPose {
        SagPose::new(&self.pulleys, x, self.weight, self.tension_min, self.tension_max)
    }

    /// Feasibility bitmask of pose `x` (bit layout of [`crate::load::LoadCase`]).
    ///
    /// The cables' intervals are found once for the seven cases, the
    /// vertices once per distinct horizontal force (the static and the two
    /// vertical cases share theirs), and the inflections and the branch and
    /// bound only for the cases the vertices leave open.
    pub fn mask(&self, x: DVec3) -> u8 {
        let pose = self.pose(x);
        if pose.limit.is_some() {
            return 0;
        }
        let basis = pose.vertex_basis();
        let mut faces: [Option<Face>; 5] = [None; 5];
        let mut face_of = [0usize; 7];
        let mut mask = 0u8;
        let mut open = 0u8;
        for (b, f) in self.forces.iter().enumerate() {
            let fxy = f.truncate();
            let k = match faces.iter().position(|g| g.is_some_and(|g| g.fxy == fxy)) {
                Some(k) => k,
                None => {
                    let k = faces.iter().position(Option::is_none).unwrap_or(4);
                    faces[k] = Some(pose.face(&basis, fxy));
                    k
                }
            };
            face_of[b] = k;
            let face = faces[k].as_mut().expect("the face was just made");
            match pose.face_decision(face, f.z) {
                Some(held) => mask |= (held as u8) << b,
                None => open |= 1 << b,
            }
        }
        if open != 0 {
            // A certificate without the inflections first: Σ V's linear
            // bounds from the least slopes over the full box.
            let slopes: [f64; 4] = std::array::from_fn(|i| {
                let c = &pose.cables[i];
                if c.vertical.is_some() { 0.0 } else { c.catenary.least_slope_on(c.lo, c.hi) }
            });
            for (b, f) in self.forces.iter().enumerate() {
                if open >> b & 1 == 1
                    && let Some(face) = &faces[face_of[b]]
                    && pose.beyond_the_slope_bound(face, &slopes, f.z)
                {
                    open &= !(1 << b);
                }
            }
        }
        if open != 0 {
            let pose = pose.with_inflections();
            for (b, f) in self.forces.iter().enumerate().filter(|(b, _)| open >> b & 1 == 1) {
                let e = faces[face_of[b]].and_then(|face| face.extremes).flatten();
                mask |= (pose.holds_beyond_the_vertices(&e, *f) as u8) << b;
            }
        }
        mask
    }
}

impl SagEvaluator {
    /// The straight cable's minimum-norm tensions for `f` at `x` (the start
    /// of the least-norm search), where J has full rank.
    pub fn straight_tensions(&self, x: DVec3, f: DVec3) -> Option<[f64; 4]> {
        use super::structure::is_full_rank;
        use super::tensions::particular_tensions;
        let j = super::StructureMatrix::at(&self.pulleys, x)?;
        let n = j.null_vector();
        if !is_full_rank(&n) {
            return None;
        }
        Some(particular_tensions(&j.pseudo_inverse(&n), f.into()))
    }

    /// The tension distribution of load case `case` (bit order) at `x`
    /// ([`SagPose::distribution`]).
    pub fn distribution(&self, pose: &SagPose, x: DVec3, case: usize) -> Option<[CableState; 4]> {
        let f = self.forces[case];
        pose.distribution(f, self.straight_tensions(x, f))
    }

    /// Winch sizing at `x`: the largest pulley-end tension of the
    /// distributions of the static case and (with `axis`) the six axis
    /// cases, and its cable; `None` where one of them is not held.
    pub fn winch(&self, x: DVec3, axis: bool) -> Option<(f64, usize)> {
        let pose = self.pose(x);
        let cases = if axis { 7 } else { 1 };
        let mut worst = (f64::NEG_INFINITY, 0);
        for case in 0..cases {
            let states = self.distribution(&pose, x, case)?;
            for (i, s) in states.iter().enumerate() {
                if s.tension_pulley > worst.0 {
                    worst = (s.tension_pulley, i);
                }
            }
        }
        Some(worst)
    }
}
