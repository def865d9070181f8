//! Point-mass rigs with any number of cables m, 3 ≤ m ≤ 16, in f64: the
//! cable geometry (eqs. 1–2), the required force (eq. 4), the
//! hyperplane-shifting test and capacity margin (section 2, generalised to
//! m generators) and the minimum 2-norm tensions (an exact least-distance
//! QP). docs/model.md, "Any number of cables".
//!
//! Rigs of m ≠ 4 cables run on it ([`super::many_pose`]); four-cable rigs
//! keep their own code ([`super::zonotope`], [`super::tensions`],
//! [`super::pose`]), and `tests/many_cables.rs` holds this module against
//! it at m = 4.

use glam::DVec3;

use super::real::{Real, V3};
use super::structure::RANK_EPS;
use super::zonotope::PAIR_EPS_SQ;

/// Fewest cables: three span R³ at best (J square).
pub const MIN_CABLES: usize = 3;
/// Most cables a rig may have.
pub const MAX_CABLES: usize = 16;

/// Why a rig cannot be built.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum RigError {
    #[error("{0} cables: a rig has {MIN_CABLES} to {MAX_CABLES}")]
    Count(usize),
    #[error("{pulleys} pulleys but {limits} tension limits")]
    Lengths { pulleys: usize, limits: usize },
    #[error("cable {cable}: tension limits [{min}, {max}] N are not finite with min ≤ max")]
    Limits { cable: usize, min: f64, max: f64 },
    #[error("pulley {0} is not finite")]
    Pulley(usize),
}

/// A point-mass rig of m cables: pulleys B_i and each cable's
/// [t_min,i, t_max,i], N.
#[derive(Debug, Clone, PartialEq)]
pub struct Rig {
    pulleys: Vec<DVec3>,
    t_min: Vec<f64>,
    t_max: Vec<f64>,
}

impl Rig {
    pub fn new(pulleys: Vec<DVec3>, t_min: Vec<f64>, t_max: Vec<f64>) -> Result<Self, RigError> {
        let m = pulleys.len();
        if !(MIN_CABLES..=MAX_CABLES).contains(&m) {
            return Err(RigError::Count(m));
        }
        if t_min.len() != m || t_max.len() != m {
            return Err(RigError::Lengths { pulleys: m, limits: t_min.len().min(t_max.len()) });
        }
        if let Some(i) = pulleys.iter().position(|b| !b.is_finite()) {
            return Err(RigError::Pulley(i + 1));
        }
        for i in 0..m {
            let (min, max) = (t_min[i], t_max[i]);
            if !(min.is_finite() && max.is_finite() && min <= max) {
                return Err(RigError::Limits { cable: i + 1, min, max });
            }
        }
        Ok(Rig { pulleys, t_min, t_max })
    }

    /// The number of cables m.
    pub fn cables(&self) -> usize {
        self.pulleys.len()
    }

    pub fn pulleys(&self) -> &[DVec3] {
        &self.pulleys
    }

    pub fn t_min(&self) -> &[f64] {
        &self.t_min
    }

    pub fn t_max(&self) -> &[f64] {
        &self.t_max
    }

    /// The rig at platform position `x`: unit vectors and facet slabs;
    /// `None` when `x` is at a pulley (u_i undefined).
    pub fn pose(&self, x: DVec3) -> Option<Pose<'_>> {
        let (u, lengths) = unit_vectors(&self.pulleys, x)?;
        let facets = Facets::new(&u, &self.t_min, &self.t_max);
        Some(Pose { rig: self, u, lengths, facets })
    }
}

/// Eqs. (1–2) for m cables: L_i = B_i − X, ‖L_i‖, and u_i = L_i/‖L_i‖ (the
/// columns of the 3×m structure matrix J); `None` when some ‖L_i‖ = 0.
pub fn unit_vectors(pulleys: &[DVec3], x: DVec3) -> Option<(Vec<DVec3>, Vec<f64>)> {
    let mut u = Vec::with_capacity(pulleys.len());
    let mut lengths = Vec::with_capacity(pulleys.len());
    for b in pulleys {
        let l = *b - x;
        let length = l.length();
        if length <= 0.0 {
            return None;
        }
        // The reciprocal times L, as the four-cable code does.
        u.push(l * (1.0 / length));
        lengths.push(length);
    }
    Some((u, lengths))
}

/// One pair of opposite facets of the available-force zonotope, normal to
/// q = u_a × u_b: the slab |qᵀf − center| ≤ half_width in the units of q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slab {
    /// The cable pair (a, b), 0-based, a < b.
    pub pair: (usize, usize),
    /// q = u_a × u_b.
    pub normal: DVec3,
    /// Σ_k p_k·(t_min,k + t_max,k)/2 over k ∉ {a, b}, p_k = qᵀu_k.
    pub center: f64,
    /// Σ_k |p_k|·(t_max,k − t_min,k)/2 over k ∉ {a, b}.
    pub half_width: f64,
    /// 1/‖q‖.
    pub inv_norm: f64,
}

impl Slab {
    /// Signed distance of f inside the slab, N (negative outside).
    pub fn margin(&self, force: DVec3) -> f64 {
        (self.half_width - (self.normal.dot(force) - self.center).abs()) * self.inv_norm
    }
}

/// The facet slabs of Z = {J t : t_min ≤ t ≤ t_max} at one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Facets {
    /// One slab per cable pair whose unit vectors span a plane, pairs in
    /// lexicographic order.
    pub slabs: Vec<Slab>,
    /// rank J = 3: some 3×3 minor qᵀu_k exceeds [`RANK_EPS`] in magnitude.
    pub full_rank: bool,
}

impl Facets {
    /// Section 2 for m generators: for each of the m(m−1)/2 pairs (a, b),
    /// q = u_a × u_b, and along q each other cable k contributes
    /// [p_k t_min,k, p_k t_max,k] (ordered by the sign of p_k = qᵀu_k), so Z
    /// spans center ± half_width. A pair with ‖q‖² ≤ [`PAIR_EPS_SQ`] (u_a ∥
    /// u_b) spans no plane and is left out, as the four-cable code gives it
    /// an infinite half-width. Every slab contains Z, and Z's facets are
    /// normal to some pair's q, so a full-dimensional Z is their
    /// intersection exactly. Cost: m(m−1)/2 pairs × (m − 2) projections.
    pub fn new(u: &[DVec3], t_min: &[f64], t_max: &[f64]) -> Self {
        let m = u.len().min(MAX_CABLES);
        let u: [V3<f64>; MAX_CABLES] = std::array::from_fn(|i| V3::from(u.get(i).copied().unwrap_or(DVec3::ZERO)));
        let mid: [f64; MAX_CABLES] = std::array::from_fn(|k| if k < m { (t_min[k] + t_max[k]) * 0.5 } else { 0.0 });
        let half: [f64; MAX_CABLES] = std::array::from_fn(|k| if k < m { (t_max[k] - t_min[k]) * 0.5 } else { 0.0 });
        let limits = SlabLimits { mid: &mid[..m], half: &half[..m], pair_eps_sq: PAIR_EPS_SQ, rank_eps: RANK_EPS };
        let mut slabs = Vec::with_capacity(m * (m - 1) / 2);
        let mut full_rank = false;
        for a in 0..m {
            for b in a + 1..m {
                let s = pair_slab(&u[..m], a, b, &limits);
                if !s.spans {
                    continue;
                }
                full_rank |= s.full_rank;
                slabs.push(Slab { pair: (a, b), normal: s.normal.into(), center: s.center, half_width: s.half_width, inv_norm: 1.0 / s.norm_sq.sqrt() });
            }
        }
        Facets { slabs, full_rank }
    }

    /// Capacity margin of f, N: min over the slabs of (half_width −
    /// |qᵀf − center|)/‖q‖, the signed distance to the nearest facet plane;
    /// −∞ where rank J < 3 (Z is flat, with no interior: the model counts
    /// such poses infeasible, as the four-cable code does).
    pub fn margin(&self, force: DVec3) -> f64 {
        if !self.full_rank {
            return f64::NEG_INFINITY;
        }
        self.slabs.iter().map(|s| s.margin(force)).fold(f64::INFINITY, f64::min)
    }

    /// The slab of smallest margin (the binding cable pair); `None` where
    /// rank J < 3.
    pub fn binding(&self, force: DVec3) -> Option<&Slab> {
        self.full_rank.then(|| self.slabs.iter().min_by(|a, b| a.margin(force).total_cmp(&b.margin(force)))).flatten()
    }
}

/// Each cable's tension range along a slab, as [`pair_slab`] takes it:
/// mid = (t_min + t_max)/2 and half = (t_max − t_min)/2 per cable, and the
/// thresholds of a spanning pair and of rank 3.
pub struct SlabLimits<'a, T> {
    pub mid: &'a [T],
    pub half: &'a [T],
    pub pair_eps_sq: T,
    pub rank_eps: T,
}

/// The slab of cable pair (a, b) before the wind, on any number type.
pub struct PairSlab<T: Real> {
    /// q = u_a × u_b.
    pub normal: V3<T>,
    pub norm_sq: T,
    /// ‖q‖² > [`PAIR_EPS_SQ`]: the pair spans a plane.
    pub spans: T::Mask,
    /// Σ_k p_k·mid_k and Σ_k |p_k|·half_k over k ∉ {a, b}, p_k = qᵀu_k.
    pub center: T,
    pub half_width: T,
    /// Some |p_k| > [`RANK_EPS`]: with `spans`, rank J = 3.
    pub full_rank: T::Mask,
}

/// Section 2's slab for pair (a, b) of the unit vectors `u`: written once
/// for [`Facets::new`] (f64, one pose) and
/// [`super::many_pose::facet_margins`] (f64 lanes and the GPU twin's f32),
/// so both sum the same products in the same order.
#[inline(always)]
pub fn pair_slab<T: Real>(u: &[V3<T>], a: usize, b: usize, limits: &SlabLimits<'_, T>) -> PairSlab<T> {
    let zero = T::zero();
    let q = u[a].cross(u[b]);
    let norm_sq = q.dot(q);
    let spans = norm_sq.greater(limits.pair_eps_sq);
    let (mut center, mut half_width) = (zero, zero);
    let mut full_rank = zero.greater(zero);
    for (k, uk) in u.iter().enumerate() {
        if k == a || k == b {
            continue;
        }
        let p = q.dot(*uk);
        full_rank = full_rank | p.abs().greater(limits.rank_eps);
        center = center + p * limits.mid[k];
        half_width = half_width + p.abs() * limits.half[k];
    }
    PairSlab { normal: q, norm_sq, spans, center, half_width, full_rank: spans & full_rank }
}

/// Feasibility of one required force at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// rank J = 3 and f ∈ Z (margin ≥ 0, no slack: the test is exact).
    pub feasible: bool,
    /// [`Facets::margin`], N.
    pub margin: f64,
}

/// A rig at one platform position.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose<'a> {
    pub rig: &'a Rig,
    /// Unit vectors u_i (columns of J).
    pub u: Vec<DVec3>,
    /// Cable lengths ‖L_i‖, m.
    pub lengths: Vec<f64>,
    pub facets: Facets,
}

impl Pose<'_> {
    /// The hyperplane-shifting test and capacity margin of required force f.
    pub fn verdict(&self, force: DVec3) -> Verdict {
        let margin = self.facets.margin(force);
        Verdict { feasible: margin >= 0.0, margin }
    }

    /// J t, N.
    pub fn apply(&self, t: &[f64]) -> DVec3 {
        self.u.iter().zip(t).fold(DVec3::ZERO, |s, (u, t)| s + *u * *t)
    }

    /// Minimum 2-norm tensions: argmin ‖t‖² subject to J t = f and
    /// t_min ≤ t ≤ t_max ([`min_norm_tensions`]); `None` when no tensions
    /// within the limits hold f or rank J < 3.
    pub fn min_norm_tensions(&self, force: DVec3) -> Option<Vec<f64>> {
        if !self.facets.full_rank {
            return None;
        }
        min_norm_tensions(&self.u, &self.rig.t_min, &self.rig.t_max, force)
    }
}

/// Householder QR of a tall matrix given by its columns (each of `rows`
/// entries): R in the upper triangle of `a`, Q = H_0 H_1 … as reflectors
/// H_j = I − β_j v_j v_jᵀ acting on entries j.. .
struct Qr {
    a: Vec<Vec<f64>>,
    reflectors: Vec<(Vec<f64>, f64)>,
}

impl Qr {
    fn new(mut a: Vec<Vec<f64>>) -> Self {
        let p = a.len();
        let mut reflectors = Vec::with_capacity(p);
        for j in 0..p {
            let norm = a[j][j..].iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm == 0.0 {
                reflectors.push((vec![0.0; a[j].len() - j], 0.0));
                continue;
            }
            // alpha of the opposite sign to x_0 avoids cancellation in v_0.
            let alpha = if a[j][j] > 0.0 { -norm } else { norm };
            let mut v = a[j][j..].to_vec();
            v[0] -= alpha;
            let beta = 2.0 / v.iter().map(|x| x * x).sum::<f64>();
            for col in a.iter_mut().skip(j) {
                reflect(&v, beta, &mut col[j..]);
            }
            reflectors.push((v, beta));
        }
        Qr { a, reflectors }
    }

    /// R_ij.
    fn r(&self, i: usize, j: usize) -> f64 {
        self.a[j][i]
    }

    /// b ← Qᵀ b.
    fn apply_qt(&self, b: &mut [f64]) {
        for (j, (v, beta)) in self.reflectors.iter().enumerate() {
            reflect(v, *beta, &mut b[j..]);
        }
    }

    /// b ← Q b.
    fn apply_q(&self, b: &mut [f64]) {
        for (j, (v, beta)) in self.reflectors.iter().enumerate().rev() {
            reflect(v, *beta, &mut b[j..]);
        }
    }
}

/// x ← (I − β v vᵀ) x.
fn reflect(v: &[f64], beta: f64, x: &mut [f64]) {
    let s = beta * v.iter().zip(x.iter()).map(|(v, x)| v * x).sum::<f64>();
    for (x, v) in x.iter_mut().zip(v) {
        *x -= s * v;
    }
}

/// Least squares min ‖A z − b‖ for A of full column rank (columns `cols`),
/// by Householder QR; `None` where a diagonal of R vanishes (A rank-deficient).
fn least_squares(cols: Vec<Vec<f64>>, b: &[f64]) -> Option<Vec<f64>> {
    let p = cols.len();
    // More columns than rows are dependent.
    if p > b.len() {
        return None;
    }
    let scale = cols.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let qr = Qr::new(cols);
    let mut c = b.to_vec();
    qr.apply_qt(&mut c);
    let mut z = vec![0.0; p];
    for i in (0..p).rev() {
        let d = qr.r(i, i);
        if d.abs() <= 1e-13 * scale.max(f64::MIN_POSITIVE) {
            return None;
        }
        let s: f64 = (i + 1..p).map(|j| qr.r(i, j) * z[j]).sum();
        z[i] = (c[i] - s) / d;
    }
    Some(z)
}

/// Non-negative least squares min ‖E u − d‖, u ≥ 0 (Lawson & Hanson,
/// *Solving Least Squares Problems*, 1974, ch. 23, algorithm NNLS): an
/// active-set method that moves one column at a time into the passive set
/// (the largest component of the dual w = Eᵀ(d − E u)) and steps back along
/// the segment whenever a passive variable would turn negative. Lawson &
/// Hanson prove it terminates after finitely many steps at the exact
/// minimiser (the KKT conditions w ≤ 0 on the zero set, w = 0 on the
/// passive one); the iteration cap only guards rounding.
fn nnls(e: &[Vec<f64>], d: &[f64]) -> Vec<f64> {
    let n = e.len();
    let norm = e.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs())).max(1.0);
    let tol = 10.0 * f64::EPSILON * norm * (n.max(d.len()) as f64);
    let mut u = vec![0.0; n];
    let mut passive = vec![false; n];
    // A column just added whose own solution came out ≤ 0 (rounding) is
    // skipped until u changes, so the outer loop cannot pick it forever.
    let mut skip = vec![false; n];
    let residual = |u: &[f64]| -> Vec<f64> {
        let mut r = d.to_vec();
        for (col, uj) in e.iter().zip(u) {
            for (r, c) in r.iter_mut().zip(col) {
                *r -= c * uj;
            }
        }
        r
    };
    for _ in 0..(10 * n + 10) {
        let r = residual(&u);
        let w: Vec<f64> = e.iter().map(|c| c.iter().zip(&r).map(|(c, r)| c * r).sum()).collect();
        let Some(j) = (0..n).filter(|&j| !passive[j] && !skip[j] && w[j] > tol).max_by(|&a, &b| w[a].total_cmp(&w[b])) else {
            break;
        };
        passive[j] = true;
        let mut added = Some(j);
        for _ in 0..(3 * n + 3) {
            let index: Vec<usize> = (0..n).filter(|&i| passive[i]).collect();
            let Some(z) = least_squares(index.iter().map(|&i| e[i].clone()).collect(), d) else {
                // A dependent column: drop the one just added.
                if let Some(j) = added {
                    passive[j] = false;
                    skip[j] = true;
                }
                break;
            };
            if z.iter().all(|&v| v > 0.0) {
                for (&i, &v) in index.iter().zip(&z) {
                    u[i] = v;
                }
                skip.iter_mut().for_each(|s| *s = false);
                break;
            }
            if let Some(j) = added
                && z[index.iter().position(|&i| i == j).unwrap()] <= 0.0
            {
                // In exact arithmetic z_j > 0 after adding a column with
                // w_j > 0 (Lawson & Hanson, Lemma 23.17); rounding: undo.
                passive[j] = false;
                skip[j] = true;
                break;
            }
            added = None;
            // Step from u toward z until the first passive variable hits 0.
            let alpha = index
                .iter()
                .zip(&z)
                .filter(|(_, z)| **z <= 0.0)
                .map(|(&i, &z)| u[i] / (u[i] - z))
                .fold(f64::INFINITY, f64::min);
            for (&i, &z) in index.iter().zip(&z) {
                u[i] += alpha * (z - u[i]);
                if u[i] <= tol {
                    u[i] = 0.0;
                    passive[i] = false;
                }
            }
        }
    }
    u
}

/// Minimum 2-norm tensions for m cables: min ‖t‖² subject to J t = f and
/// t_min ≤ t ≤ t_max, exactly; `None` when infeasible.
///
/// With J = [R; 0]ᵀQᵀ (Householder QR of Jᵀ), every solution of J t = f is
/// t = t_d + N z: t_d = J⁺f = Q [R⁻ᵀf; 0] and N the last m − 3 columns of
/// Q, orthonormal and orthogonal to t_d, so ‖t‖² = ‖t_d‖² + ‖z‖². The QP
/// is then the least-distance problem min ‖z‖ subject to G z ≥ h with
/// G = [N; −N], h = [t_min − t_d; t_d − t_max] (scaled by the largest
/// tension magnitude s), which Lawson & Hanson (ch. 23, §4) solve exactly
/// by one NNLS: min ‖E u − e_{k+1}‖, u ≥ 0, E = [Gᵀ; hᵀ], residual r.
/// r = 0 iff the constraints are infeasible (Farkas); otherwise
/// z = −r_{1..k}/r_{k+1}. Because ‖r‖² = 1/(1 + ‖z‖²) and ‖z‖ ≤ √m in the
/// scaled units (|t_i| ≤ s), feasible problems have ‖r‖² ≥ 1/(1 + m): the
/// verdict has a gap of that size, not a tolerance. For m = 3 (N empty)
/// t = J⁻¹f, feasible iff within the box. For m = 4 this is the λ clamp of
/// [`super::tensions`] (N = n/‖n‖). Tensions are clamped into their
/// limits at the end (rounding only).
pub fn min_norm_tensions(u: &[DVec3], t_min: &[f64], t_max: &[f64], force: DVec3) -> Option<Vec<f64>> {
    let m = u.len();
    let qr = Qr::new((0..3).map(|c| u.iter().map(|v| v[c]).collect()).collect());
    // Rᵀ w = f by forward substitution; J t_d = Rᵀ Qᵀ Q [w; 0] = f.
    let f = force.to_array();
    let mut w = [0.0; 3];
    for i in 0..3 {
        let d = qr.r(i, i);
        if d.abs() <= RANK_EPS {
            return None;
        }
        w[i] = (f[i] - (0..i).map(|j| qr.r(j, i) * w[j]).sum::<f64>()) / d;
    }
    let mut t_d = vec![0.0; m];
    t_d[..3].copy_from_slice(&w);
    qr.apply_q(&mut t_d);
    let k = m - 3;
    let within = |t: &[f64]| (0..m).all(|i| t_min[i] <= t[i] && t[i] <= t_max[i]);
    if k == 0 {
        return within(&t_d).then_some(t_d);
    }
    // Null-space basis: columns 3.. of Q.
    let basis: Vec<Vec<f64>> = (3..m)
        .map(|j| {
            let mut e = vec![0.0; m];
            e[j] = 1.0;
            qr.apply_q(&mut e);
            e
        })
        .collect();
    let s = t_min.iter().chain(t_max).chain(&t_d).fold(0.0f64, |a, t| a.max(t.abs())).max(f64::MIN_POSITIVE);
    // Columns of E = [Gᵀ; hᵀ]: for cable i, (N_i, (t_min,i − t_d,i)/s) and
    // (−N_i, (t_d,i − t_max,i)/s).
    let mut e = Vec::with_capacity(2 * m);
    for i in 0..m {
        let row: Vec<f64> = basis.iter().map(|col| col[i]).collect();
        let mut lower = row.clone();
        lower.push((t_min[i] - t_d[i]) / s);
        let mut upper: Vec<f64> = row.iter().map(|v| -v).collect();
        upper.push((t_d[i] - t_max[i]) / s);
        e.push(lower);
        e.push(upper);
    }
    let mut target = vec![0.0; k + 1];
    target[k] = 1.0;
    let coef = nnls(&e, &target);
    let mut r: Vec<f64> = target.iter().map(|t| -t).collect();
    for (col, c) in e.iter().zip(&coef) {
        for (r, v) in r.iter_mut().zip(col) {
            *r += v * c;
        }
    }
    let r_sq: f64 = r.iter().map(|v| v * v).sum();
    if r_sq < 0.5 / (1.0 + m as f64) {
        return None;
    }
    let z: Vec<f64> = r[..k].iter().map(|v| -v / r[k] * s).collect();
    let t: Vec<f64> = (0..m)
        .map(|i| {
            let ti = t_d[i] + basis.iter().zip(&z).map(|(col, z)| col[i] * z).sum::<f64>();
            ti.clamp(t_min[i], t_max[i])
        })
        .collect();
    Some(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three cables along the axes: Z is the box [lo, hi]³ itself.
    fn axes() -> Vec<DVec3> {
        vec![DVec3::X, DVec3::Y, DVec3::Z]
    }

    #[test]
    fn three_orthogonal_cables_give_the_box_and_its_face_distances() {
        let f = Facets::new(&axes(), &[1.0, 2.0, 3.0], &[10.0, 20.0, 30.0]);
        assert!(f.full_rank);
        assert_eq!(f.slabs.len(), 3);
        // Pair (0, 1): q = e_z, the other cable 2 spans z ∈ [3, 30].
        let s = f.slabs[0];
        assert_eq!((s.pair, s.normal, s.center, s.half_width), ((0, 1), DVec3::Z, 16.5, 13.5));
        // f = (4, 5, 6): distances 3, 3, 3 to the lower faces, 6, 15, 24 to
        // the upper ones.
        assert_eq!(f.margin(DVec3::new(4.0, 5.0, 6.0)), 3.0);
        assert_eq!(f.margin(DVec3::new(4.0, 19.5, 6.0)), 0.5);
        assert_eq!(f.margin(DVec3::new(0.0, 5.0, 6.0)), -1.0);
    }

    #[test]
    fn three_cables_agree_with_the_box_check_on_j_inverse_f() {
        // A skew square J: feasible iff J⁻¹ f lies in the box, by hand.
        let u = [DVec3::new(1.0, 0.2, 0.5), DVec3::new(-0.4, 1.0, 0.6), DVec3::new(0.1, -0.7, 0.9)].map(|v| v.normalize());
        let j = glam::DMat3::from_cols(u[0], u[1], u[2]);
        let (lo, hi) = ([5.0, 10.0, 0.0], [50.0, 80.0, 60.0]);
        let f = Facets::new(&u, &lo, &hi);
        let mut seen = [0; 2];
        for i in 0..2000 {
            // Tensions spread over the box enlarged by 20 % on each side.
            let frac = |a: f64| -0.2 + 1.4 * (0.5 + 0.5 * (i as f64 * a).sin());
            let spread = DVec3::new(frac(0.37), frac(0.91), frac(0.13));
            let g = j * (DVec3::from(lo) + spread * (DVec3::from(hi) - DVec3::from(lo)));
            let t = j.inverse() * g;
            let inside = (0..3).all(|k| lo[k] <= t[k] && t[k] <= hi[k]);
            let margin = f.margin(g);
            if margin.abs() > 1e-9 {
                assert_eq!(margin > 0.0, inside, "f = {g:?}, J⁻¹f = {t:?}");
                seen[inside as usize] += 1;
                // The unique tensions are J⁻¹f.
                let qp = min_norm_tensions(&u, &lo, &hi, g);
                assert_eq!(qp.is_some(), inside);
                if let Some(q) = qp {
                    assert!((0..3).all(|k| (q[k] - t[k]).abs() < 1e-11 * 100.0), "{q:?} vs {t:?}");
                }
            }
        }
        assert!(seen[0] > 100 && seen[1] > 100, "{seen:?}");
    }

    #[test]
    fn parallel_cables_add_no_slab_and_coplanar_ones_are_rank_deficient() {
        // Cables 0 and 1 parallel: their pair spans no plane.
        let u = vec![DVec3::X, DVec3::X, DVec3::Y, DVec3::Z];
        let f = Facets::new(&u, &[0.0; 4], &[1.0; 4]);
        assert_eq!(f.slabs.len(), 5);
        assert!(f.slabs.iter().all(|s| s.pair != (0, 1)));
        // Two generators along x: Z spans x ∈ [0, 2].
        assert!((f.margin(DVec3::new(1.9, 0.5, 0.5)) - 0.1).abs() < 1e-15);
        // All cables in the plane z = 0: flat Z, infeasible, margin −∞.
        let flat = [DVec3::X, DVec3::Y, DVec3::new(-1.0, -1.0, 0.0).normalize(), DVec3::new(1.0, -2.0, 0.0).normalize()];
        let f = Facets::new(&flat, &[0.0; 4], &[1.0; 4]);
        assert!(!f.full_rank);
        assert_eq!(f.margin(DVec3::new(0.1, 0.1, 0.0)), f64::NEG_INFINITY);
        assert!(min_norm_tensions(&flat, &[0.0; 4], &[1.0; 4], DVec3::new(0.1, 0.1, 0.0)).is_none());
    }

    #[test]
    fn min_norm_tensions_of_a_symmetric_star_by_hand() {
        // Six cables ±x, ±y, ±z: J t = f splits into t_+ − t_− = f_axis
        // per axis; the minimum norm is t_± = ±f/2 with no limit active,
        // and with t ≥ 1 the smaller one sits at 1 (t_+ = f + 1).
        let u = vec![DVec3::X, -DVec3::X, DVec3::Y, -DVec3::Y, DVec3::Z, -DVec3::Z];
        let t = min_norm_tensions(&u, &[-10.0; 6], &[10.0; 6], DVec3::new(2.0, -4.0, 6.0)).unwrap();
        let expected = [1.0, -1.0, -2.0, 2.0, 3.0, -3.0];
        assert!(t.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-14), "{t:?}");
        let t = min_norm_tensions(&u, &[1.0; 6], &[10.0; 6], DVec3::new(2.0, -4.0, 6.0)).unwrap();
        let expected = [3.0, 1.0, 1.0, 5.0, 7.0, 1.0];
        assert!(t.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-13), "{t:?}");
        // f_z = 10 needs t_+z = 11 > 10 with t_−z ≥ 1: infeasible.
        assert!(min_norm_tensions(&u, &[1.0; 6], &[10.0; 6], DVec3::new(0.0, 0.0, 10.0)).is_none());
        let f = Facets::new(&u, &[1.0; 6], &[10.0; 6]);
        assert!(f.margin(DVec3::new(0.0, 0.0, 10.0)) < 0.0 && f.margin(DVec3::new(0.0, 0.0, 8.9)) > 0.0);
    }

    #[test]
    fn rigs_outside_three_to_sixteen_cables_are_refused() {
        let p = |n: usize| (0..n).map(|i| DVec3::new(i as f64, 0.0, 1.0)).collect::<Vec<_>>();
        assert_eq!(Rig::new(p(2), vec![0.0; 2], vec![1.0; 2]), Err(RigError::Count(2)));
        assert_eq!(Rig::new(p(17), vec![0.0; 17], vec![1.0; 17]), Err(RigError::Count(17)));
        assert!(matches!(Rig::new(p(3), vec![0.0, 2.0, 0.0], vec![1.0; 3]), Err(RigError::Limits { cable: 2, .. })));
        assert!(Rig::new(p(16), vec![0.0; 16], vec![1.0; 16]).is_ok());
    }
}
