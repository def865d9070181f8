//! Tension distributions: the heavy-cable solution nearest the straight
//! cables' minimum-norm one, with its pulley-end tensions.

use glam::{DVec2, DVec3};

use super::*;

impl SagPose {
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
    pub(super) fn states(&self, h: &[f64; 4], fz: f64) -> [CableState; 4] {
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
    pub(super) fn on_segment(&self, f: DVec3, top: [f64; 4], bottom: [f64; 4]) -> [f64; 4] {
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
    pub(super) fn least_norm(&self, f: DVec3, t: [f64; 4]) -> Option<[f64; 4]> {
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

    /// Where the least-norm solution leaves the limits, the straight
    /// cable's minimum-norm tensions put one cable at a limit (λ clamped);
    /// so here: each cable in turn at each of its limits, the other three
    /// on the line (S3) leaves them, and Newton's method on (S4) along it
    /// from the point nearest the straight solution. Of the solutions
    /// inside the limits, the one of least Σ c_i H_i².
    pub(super) fn least_norm_at_a_limit(&self, f: DVec3, t: [f64; 4]) -> Option<[f64; 4]> {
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
