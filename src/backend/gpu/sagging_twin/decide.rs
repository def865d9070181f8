//! The twin's decisions for one load case: V's linear bounds, P's
//! vertices, the certificates from the cables' ends and the least slopes,
//! the branch and bound.

use super::cable::*;
use super::pose::*;
use super::*;

impl Pose<'_> {
    /// sign·V_i at h (a vertical cable: its extreme in that direction).
    #[inline]
    pub(super) fn signed_value(&self, i: usize, h: f32, sign: f32) -> f32 {
        let c = &self.c[i];
        if c.vertical {
            select(-c.vlo, c.vhi, sign > 0.0)
        } else {
            sign * c.vertical_force(self.p.half_weight, h)
        }
    }

    /// `SagCable::bound`: the linear upper bound s·H + k of sign·V_i on
    /// [a, b] (one side of the inflection): the tangent at the middle on a
    /// concave side, the chord on a convex one; a point for a narrow side.
    pub(super) fn bound(&self, i: usize, a: f32, b: f32, sign: f32) -> (f32, f32) {
        let c = &self.c[i];
        let hw = self.p.half_weight;
        if c.vertical {
            return (0.0, self.signed_value(i, 0.0, sign));
        }
        if b - a <= NARROW * b {
            return (0.0, sign * c.vertical_force(hw, b));
        }
        let concave = b <= c.inflection;
        if concave == (sign > 0.0) {
            let m = 0.5 * (a + b);
            let s = sign * c.slope(m);
            (s, sign * c.vertical_force(hw, m) - s * m)
        } else {
            let va = c.vertical_force(hw, a);
            let vb = c.vertical_force(hw, b);
            let s = sign * (vb - va) / (b - a);
            (s, sign * va - s * a)
        }
    }

    /// Each vertex of P ∩ `b` (`SagPose::vertices`): two cables at bounds,
    /// the other two from (S3), clamped onto the box within the slack.
    pub(super) fn vertices(&self, b: &HBox, fxy: [f32; 2], mut visit: impl FnMut(&[f32; 4])) {
        let slack = self.p.slack;
        for (pair, &[i, j, k, l]) in PAIRS.iter().enumerate() {
            let det = self.det[pair];
            if det.abs() < PARALLEL {
                continue;
            }
            let (di, dj, dk, dl) = (self.c[i].dir, self.c[j].dir, self.c[k].dir, self.c[l].dir);
            for corner in 0..4u32 {
                let upper_i = corner & 1 != 0;
                let upper_j = corner & 2 != 0;
                if upper_i && b.lo[i] == b.hi[i] || upper_j && b.lo[j] == b.hi[j] {
                    continue;
                }
                let hi_i = select(b.lo[i], b.hi[i], upper_i);
                let hi_j = select(b.lo[j], b.hi[j], upper_j);
                let rx = (fxy[0] - hi_i * di[0]) - hi_j * dj[0];
                let ry = (fxy[1] - hi_i * di[1]) - hi_j * dj[1];
                let hk = (rx * dl[1] - ry * dl[0]) / det;
                let hl = (dk[0] * ry - dk[1] * rx) / det;
                if hk < b.lo[k] - slack || hk > b.hi[k] + slack || hl < b.lo[l] - slack || hl > b.hi[l] + slack {
                    continue;
                }
                let mut h = [0.0; 4];
                h[i] = hi_i;
                h[j] = hi_j;
                h[k] = min_of(max_of(hk, b.lo[k]), b.hi[k]);
                h[l] = min_of(max_of(hl, b.lo[l]), b.hi[l]);
                visit(&h);
            }
        }
    }

    /// The largest value of Σ (s_i·H_i + k_i) over the vertices of P ∩ `b`,
    /// and its vertex (the first of equal values); `None` when the box
    /// misses P (`SagPose::bound_over`).
    pub(super) fn best_vertex(&self, b: &HBox, fxy: [f32; 2], lines: &[(f32, f32); 4]) -> Option<(f32, [f32; 4])> {
        let mut best: Option<(f32, [f32; 4])> = None;
        self.vertices(b, fxy, |h| {
            let mut v = lines[0].0 * h[0] + lines[0].1;
            for (n, line) in lines.iter().enumerate().skip(1) {
                v += line.0 * h[n] + line.1;
            }
            if best.is_none_or(|(bv, _)| v > bv) {
                best = Some((v, *h));
            }
        });
        best
    }

    /// `SagPose::search` with a target: is sign·g ≥ target somewhere on P
    /// (within τ)? Depth-first over boxes on a stack of [`STACK`], at most
    /// [`MAX_BOXES`] of them.
    pub(super) fn search(&self, full: &HBox, fxy: [f32; 2], sign: f32, target: f32, stats: &mut SearchStats) -> bool {
        let tol = self.p.tolerance;
        let mut stack = [HBox::default(); STACK];
        stack[0] = *full;
        let mut sp = 1usize;
        let mut visited = 0u32;
        let held = |stats: &mut SearchStats, visited: u32, why: u32, value: f32| {
            stats.boxes += visited;
            stats.flags |= why;
            stats.digest = mix(mix(stats.digest, value.to_bits()), visited);
            true
        };
        while sp > 0 {
            if visited >= MAX_BOXES {
                return held(stats, visited, 0x100, 0.0);
            }
            sp -= 1;
            let b = stack[sp];
            visited += 1;
            // A cable straddling its inflection: split there first.
            let straddle = (0..4).find(|&i| {
                let c = &self.c[i];
                !c.vertical && b.lo[i] < c.inflection && c.inflection < b.hi[i]
            });
            if let Some(i) = straddle {
                if sp + 2 > STACK {
                    return held(stats, visited, 0x200, 0.0);
                }
                let (mut left, mut right) = (b, b);
                left.hi[i] = self.c[i].inflection;
                right.lo[i] = self.c[i].inflection;
                stack[sp] = right;
                stack[sp + 1] = left;
                sp += 2;
                stats.depth = stats.depth.max(sp as u32);
                continue;
            }
            let lines: [(f32, f32); 4] = std::array::from_fn(|i| self.bound(i, b.lo[i], b.hi[i], sign));
            let Some((upper, h)) = self.best_vertex(&b, fxy, &lines) else { continue };
            // sign·V_i at the vertex, and their sum (`signed_sum`).
            let vals: [f32; 4] = std::array::from_fn(|i| self.signed_value(i, h[i], sign));
            let value = ((vals[0] + vals[1]) + vals[2]) + vals[3];
            if value >= target {
                return held(stats, visited, 0, value);
            }
            if upper < target {
                continue;
            }
            if upper - value <= tol {
                return held(stats, visited, 0, upper);
            }
            // Split the cable whose bound is loosest at the vertex (the
            // last of equal gaps, as `max_by` takes).
            let mut split = 4usize;
            let mut widest = 0.0f32;
            for (i, line) in lines.iter().enumerate() {
                let c = &self.c[i];
                if c.vertical || b.hi[i] - b.lo[i] <= NARROW * b.hi[i] {
                    continue;
                }
                let gap = (line.0 * h[i] + line.1) - vals[i];
                if split == 4 || gap >= widest {
                    split = i;
                    widest = gap;
                }
            }
            if split == 4 {
                return held(stats, visited, 0x400, upper);
            }
            if sp + 2 > STACK {
                return held(stats, visited, 0x200, upper);
            }
            let i = split;
            let mid = 0.5 * (b.lo[i] + b.hi[i]);
            let (mut left, mut right) = (b, b);
            left.hi[i] = mid;
            right.lo[i] = mid;
            // The half holding the vertex first.
            if h[i] <= mid {
                stack[sp] = right;
                stack[sp + 1] = left;
            } else {
                stack[sp] = left;
                stack[sp + 1] = right;
            }
            sp += 2;
            stats.depth = stats.depth.max(sp as u32);
        }
        stats.boxes += visited;
        stats.digest = mix(stats.digest, visited);
        false
    }

    /// `SagPose::holds`: the vertex extremes of Σ V on P, then the branch
    /// and bound for each side they do not settle.
    /// The shader's `end_bounds`: (lower, upper) bounds of V_i(h) from its
    /// interval's ends (`SagCable::value_bounds` of the f64 reference).
    pub(super) fn end_bounds(&self, i: usize, h: f32) -> (f32, f32) {
        let c = &self.c[i];
        crate::physics::sagging::end_bounds(h, [c.lo, c.hi], [c.elo, c.ehi], [c.slo, c.shi])
    }

    /// The shader's `decide_by_ends`: held, not held or open (`None`) from
    /// the cables' ends alone, as the f64 reference's `end_sums` and
    /// value bounds decide before any V at a vertex, with half of τ to spare
    /// for a held.
    pub(super) fn decide_by_ends(&self, fxy: [f32; 2], fz: f32, stats: &mut SearchStats) -> Option<bool> {
        let mut rising = true;
        let (mut end_top, mut end_bottom) = (0.0f32, 0.0f32);
        for c in &self.c {
            if c.vertical {
                end_top += c.vhi;
                end_bottom += c.vlo;
            } else {
                rising = rising && c.rise >= 0.0;
                end_top += c.ehi;
                end_bottom += c.elo;
            }
        }
        if rising && (fz > end_top || fz < end_bottom) {
            stats.digest = mix(stats.digest, 0xffff_fffe);
            return Some(false);
        }
        let full = HBox { lo: self.c.map(|c| c.lo), hi: self.c.map(|c| c.hi) };
        let mut top: Option<f32> = None;
        let mut bottom: Option<f32> = None;
        self.vertices(&full, fxy, |h| {
            let (mut up, mut down) = (0.0f32, 0.0f32);
            for (i, (c, &hi)) in self.c.iter().zip(h).enumerate() {
                if c.vertical {
                    up += c.vhi;
                    down += c.vlo;
                } else {
                    let b = self.end_bounds(i, hi);
                    up += b.0;
                    down += b.1;
                }
            }
            if top.is_none_or(|t| up > t) {
                top = Some(up);
            }
            if bottom.is_none_or(|t| down < t) {
                bottom = Some(down);
            }
        });
        let (Some(top), Some(bottom)) = (top, bottom) else {
            stats.digest = mix(stats.digest, 0xffff_ffff);
            return Some(false);
        };
        let margin = 0.5 * self.p.tolerance;
        if top >= fz + margin && bottom <= fz - margin {
            stats.digest = mix(mix(stats.digest, top.to_bits()), bottom.to_bits());
            return Some(true);
        }
        None
    }

    /// The shader's `beyond_slope_bound`: is f_z beyond what Σ V can reach
    /// on P (above its top where `up`, else below its bottom) by the least
    /// slopes' linear bounds, by half of τ (`beyond_the_slope_bound` of the
    /// reference)?
    pub(super) fn beyond_slope_bound(&mut self, fxy: [f32; 2], fz: f32, up: bool) -> bool {
        let slopes = *self.least_slopes.get_or_insert_with(|| self.c.map(|c| if c.vertical { 0.0 } else { c.least_slope(c.lo, c.hi) }));
        let mut base = 0.0f32;
        for (c, s) in self.c.iter().zip(slopes) {
            base += if c.vertical { select(c.vlo, c.vhi, up) } else { select(c.elo - s * c.lo, c.ehi - s * c.hi, up) };
        }
        let full = HBox { lo: self.c.map(|c| c.lo), hi: self.c.map(|c| c.hi) };
        let mut best: Option<f32> = None;
        self.vertices(&full, fxy, |h| {
            let mut lin = 0.0f32;
            for (s, hi) in slopes.iter().zip(h) {
                lin += s * hi;
            }
            if best.is_none_or(|b| if up { lin > b } else { lin < b }) {
                best = Some(lin);
            }
        });
        let Some(best) = best else { return false };
        let margin = 0.5 * self.p.tolerance;
        if up { base + best + margin < fz } else { base + best - margin > fz }
    }

    pub(super) fn holds(&mut self, f: [f32; 4], stats: &mut SearchStats) -> bool {
        let fxy = [f[0], f[1]];
        let fz = f[2];
        if let Some(held) = self.decide_by_ends(fxy, fz, stats) {
            return held;
        }
        let full = HBox { lo: self.c.map(|c| c.lo), hi: self.c.map(|c| c.hi) };
        // At the vertices of P: Σ V with vertical cables at the top of
        // their range and at its bottom (`signed_sum` of sign 1 and −1: the
        // same sums, since rounding is symmetric in sign).
        let hw = self.p.half_weight;
        let mut top: Option<f32> = None;
        let mut bottom: Option<f32> = None;
        self.vertices(&full, fxy, |h| {
            let v: [f32; 4] = std::array::from_fn(|i| {
                let c = &self.c[i];
                if c.vertical { 0.0 } else { c.vertical_force(hw, h[i]) }
            });
            let at = |i: usize, up: bool| {
                let c = &self.c[i];
                if c.vertical { select(c.vlo, c.vhi, up) } else { v[i] }
            };
            let mut up = at(0, true);
            let mut down = at(0, false);
            for i in 1..4 {
                up += at(i, true);
                down += at(i, false);
            }
            if top.is_none_or(|t| up > t) {
                top = Some(up);
            }
            if bottom.is_none_or(|t| down < t) {
                bottom = Some(down);
            }
        });
        let (Some(top), Some(bottom)) = (top, bottom) else {
            stats.digest = mix(stats.digest, 0xffff_ffff);
            return false;
        };
        stats.digest = mix(mix(stats.digest, top.to_bits()), bottom.to_bits());
        if !(top >= fz) {
            if self.beyond_slope_bound(fxy, fz, true) {
                stats.digest = mix(stats.digest, 0xffff_fffd);
                return false;
            }
            stats.flags += 1 << 16;
            self.find_inflections(stats);
            if !self.search(&full, fxy, 1.0, fz, stats) {
                return false;
            }
        }
        if !(bottom <= fz) {
            if self.beyond_slope_bound(fxy, fz, false) {
                stats.digest = mix(stats.digest, 0xffff_fffd);
                return false;
            }
            stats.flags += 1 << 16;
            self.find_inflections(stats);
            if !self.search(&full, fxy, -1.0, -fz, stats) {
                return false;
            }
        }
        true
    }
}
