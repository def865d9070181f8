//! The branch and bound on boxes of horizontal tensions, and the margins
//! and vertical ranges it gives.

use glam::{DVec2, DVec3};

use super::*;

impl SagPose {
    /// The largest value of the linear upper bound of sign·g over the box
    /// ∩ (S3), at which vertex; `None` when the box misses P.
    pub(super) fn bound_over(&self, b: &HBox, fxy: DVec2, sign: f64) -> Option<(f64, [f64; 4])> {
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
    pub(super) fn search(&self, fxy: DVec2, sign: f64, target: Option<f64>) -> Option<(f64, [f64; 4])> {
        self.with_inflections().search_with_inflections(fxy, sign, target)
    }

    pub(super) fn search_with_inflections(&self, fxy: DVec2, sign: f64, target: Option<f64>) -> Option<(f64, [f64; 4])> {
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

    /// Two points of P, one with Σ V ≥ f_z and one with Σ V ≤ f_z (the
    /// proof that f is held), or `None` when it is not.
    pub(super) fn witnesses(&self, f: DVec3) -> Option<([f64; 4], [f64; 4])> {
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
}
