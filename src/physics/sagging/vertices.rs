//! P's vertices and the certified decisions taken on them before any
//! branch and bound: the vertices as linear functions of f_xy once per
//! pose, Σ V at the box's ends, linear bounds from V's least slope.

use glam::{DVec2, DVec3};

use super::*;

impl SagPose {
    /// The vertices of P ∩ `b`: two cables at bounds, the other two from (S3).
    pub(super) fn vertices(&self, b: &HBox, fxy: DVec2) -> Vertices {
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

    /// The largest and the smallest Σ V over the vertices of P for the
    /// horizontal force `fxy`, each with its vertex; `None` where P is empty.
    /// Two cables sit at bounds at a vertex, so only the other two's V is
    /// evaluated.
    pub fn vertex_extremes(&self, fxy: DVec2) -> Option<VertexExtremes> {
        self.extremes_of(&self.vertices(&self.full_box(), fxy))
    }

    pub(super) fn extremes_of(&self, vertices: &Vertices) -> Option<VertexExtremes> {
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
    pub(super) fn vertex_sums(&self, h: &[f64; 4]) -> (f64, f64) {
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
    pub(super) fn vertices_from(&self, basis: &VertexBasis, fxy: DVec2) -> Vertices {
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
        let bounds = if vertices.n == 0 { (f64::NEG_INFINITY, f64::INFINITY) } else { self.vertex_sum_bounds(&vertices.h[up], &vertices.h[down]) };
        Face { fxy, vertices, up, down, bounds, guess: None, extremes: None }
    }

    /// A lower bound of Σ V (reaching up) at `up` and an upper bound
    /// (reaching down) at `down`, from each cable's ends alone, less and
    /// more 10⁻¹² of the largest t_max for rounding: what certifies most
    /// faces without evaluating a catenary.
    fn vertex_sum_bounds(&self, up: &[f64; 4], down: &[f64; 4]) -> (f64, f64) {
        let (mut lower, mut upper) = (0.0, 0.0);
        for (i, c) in self.cables.iter().enumerate() {
            if c.vertical.is_some() {
                lower += c.v_hi;
                upper += c.v_lo;
            } else {
                lower += c.value_bounds(up[i]).0;
                upper += c.value_bounds(down[i]).1;
            }
        }
        let slack = 1e-12 * self.tolerance / TOLERANCE_REL;
        (lower - slack, upper + slack)
    }

    /// Σ V at the guessed vertices, evaluated once.
    fn guess(&self, face: &mut Face) -> (f64, f64) {
        *face.guess.get_or_insert_with(|| {
            if face.vertices.n == 0 {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                (self.vertex_sums(&face.vertices.h[face.up]).0, self.vertex_sums(&face.vertices.h[face.down]).1)
            }
        })
    }

    /// The decision for f_z on `face` from its vertices where they settle
    /// it, as [`Self::vertex_decision`] decides from all of them, but with
    /// Σ V first at the guessed vertices only: held where their bounds, and
    /// then their values, already bracket f_z; not held where P is empty;
    /// else every vertex,
    /// then `None` where only a branch and bound can tell. The caller has
    /// ruled out f_z beyond Σ V at the box's ends ([`Self::end_sums`],
    /// before P's vertices are built).
    pub(super) fn face_decision(&self, face: &mut Face, fz: f64) -> Option<bool> {
        if face.vertices.n == 0 {
            return Some(false);
        }
        if face.bounds.0 >= fz && face.bounds.1 <= fz {
            // Held: the guessed vertices bracket f_z by their bounds already.
            return Some(true);
        }
        let guess = self.guess(face);
        let (top, bottom) = (guess.0 >= fz, guess.1 <= fz);
        if top && bottom {
            return Some(true);
        }
        let e = *face.extremes.get_or_insert_with(|| self.extremes_of(&face.vertices));
        self.vertex_decision(&e, fz)
    }

    /// The decision for f_z from the vertices alone, where they settle it:
    /// held where f_z lies between their extremes, not held where P is
    /// empty; `None` where only a branch and bound can tell (f_z beyond Σ V
    /// at the box's ends is ruled out before, as for [`Self::face_decision`]).
    pub(super) fn vertex_decision(&self, ext: &Option<VertexExtremes>, fz: f64) -> Option<bool> {
        let Some(e) = ext else { return Some(false) };
        (fz <= e.max.0 && fz >= e.min.0).then_some(true)
    }

    /// (Σ V_i(lo_i), Σ V_i(hi_i)) where every V_i increases with H_i, so
    /// that no point of the box reaches an f_z outside them; `None` where
    /// that is not known. V′ = (h/d)/S² + x²·d·S·S′/L > 0 for a cable rising
    /// to its pulley (h ≥ 0); one falling to it (h < 0) may turn.
    pub(super) fn end_sums(&self) -> Option<(f64, f64)> {
        if self.cables.iter().any(|c| c.vertical.is_none() && c.catenary.rise < 0.0) {
            return None;
        }
        Some((self.cables.iter().map(|c| c.v_lo).sum::<f64>(), self.cables.iter().map(|c| c.v_hi).sum::<f64>()))
    }

    /// Is f_z beyond what Σ V can reach on `face`, by the linear bounds
    /// V_i(hi_i) − s_i·(hi_i − H) ≥ V_i(H) ≥ V_i(lo_i) + s_i·(H − lo_i), s_i a
    /// lower bound of V_i′ on [lo_i, hi_i] ([`Catenary::least_slope_on`]):
    /// the bounds' extremes over P are at its vertices.
    pub(super) fn beyond_the_slope_bound(&self, face: &mut Face, slopes: &[f64; 4], fz: f64) -> bool {
        let linear = |h: &[f64; 4]| (0..4).map(|i| slopes[i] * h[i]).sum::<f64>();
        let top_guess = self.guess(face).0;
        let vertices = face.vertices.iter();
        if fz > top_guess {
            let top: f64 = self.cables.iter().zip(slopes).map(|(c, s)| c.v_hi - s * c.hi).sum();
            top + vertices.map(|h| linear(&h)).fold(f64::NEG_INFINITY, f64::max) < fz
        } else {
            let bottom: f64 = self.cables.iter().zip(slopes).map(|(c, s)| c.v_lo - s * c.lo).sum();
            bottom + vertices.map(|h| linear(&h)).fold(f64::INFINITY, f64::min) > fz
        }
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
}
