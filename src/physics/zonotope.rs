//! The hyperplane-shifting test (paper section 2, the "uniform solution
//! strategy" of Liu, Qiu & Sheng 2010) and the capacity margin.
//!
//! A pose is feasible for a load iff the required force f lies in the
//! available-force zonotope Z = {J t : t ∈ [t_min, t_max]⁴}. Z's facets are
//! normal to q = u_a × u_b for the six cable pairs (a, b); along such a q the
//! other cables k project to p_k = q̂ᵀu_k, and Z spans
//! [Γ⁺_min − Γ⁻_max, Γ⁺_max − Γ⁻_min] with Γ^± the sums of |p_k|·t over the
//! cables on the positive / negative side. This module is independent of the
//! λ-interval solver of [`super::tensions`]: tests hold the two against each
//! other.

use super::real::{Real, V3};
use super::structure::{Minors, RANK_EPS, StructureMatrix};
use crate::load::LoadCase;

/// The six cable pairs (a, b) and, for each, the two other cables.
pub const PAIRS: [((usize, usize), (usize, usize)); 6] = [
    ((0, 1), (2, 3)),
    ((0, 2), (1, 3)),
    ((0, 3), (1, 2)),
    ((1, 2), (0, 3)),
    ((1, 3), (0, 2)),
    ((2, 3), (0, 1)),
];

/// A pair whose cross product has ‖q‖² below this spans no plane.
pub const PAIR_EPS_SQ: f64 = RANK_EPS * RANK_EPS;

/// One pair of opposite facets of the available-force zonotope: the slab
/// |qᵀf − center| ≤ half_width, kept in the units of q = u_a × u_b (not
/// normalised: the feasibility test is scale-free and needs no square root);
/// distances in newtons come from multiplying by 1/‖q‖.
///
/// The other two cables k, l project to p = qᵀu and each contributes
/// [p·t_min, p·t_max] (ordered by the sign of p), so the slab is
/// [Γ⁺_min − Γ⁻_max, Γ⁺_max − Γ⁻_min] = center ± half_width with
/// center = (p_k + p_l)·(t_min + t_max)/2 and
/// half_width = (|p_k| + |p_l|)·(t_max − t_min)/2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FacetSlab<T = f64> {
    /// q = u_a × u_b.
    pub normal: V3<T>,
    /// Centre of the slab along q, ‖q‖·N; 0 where u_a ∥ u_b.
    pub center: T,
    /// Half-width of the slab along q, ‖q‖·N; +∞ where u_a ∥ u_b (the pair
    /// spans no plane and bounds nothing).
    pub half_width: T,
    /// 1/‖q‖.
    pub inv_norm: T,
    /// q·u_k and q·u_l of the other two cables (k, l) = `PAIRS[i].1`: which
    /// of them sit at t_max or t_min on either facet.
    pub projections: [T; 2],
}

impl<T: Real> FacetSlab<T> {
    /// One pair (a, b): q = u_a × u_b, and the other two cables' projections
    /// q·u_k, q·u_l (3×3 minors of J).
    #[inline(always)]
    fn new(q: V3<T>, minor_k: T, minor_l: T, t_mid: T, t_half: T) -> Self {
        Self::with_extent(q, [minor_k, minor_l], (minor_k + minor_l) * t_mid, (minor_k.abs() + minor_l.abs()) * t_half)
    }

    /// [`Self::new`] with the two other cables' own limits: each contributes
    /// [p·t_min, p·t_max], so center = p_k·mid_k + p_l·mid_l and half-width
    /// = |p_k|·half_k + |p_l|·half_l (mid = (t_min + t_max)/2, half =
    /// (t_max − t_min)/2 of that cable).
    #[inline(always)]
    fn new_per_cable(q: V3<T>, minor_k: T, minor_l: T, (mid_k, half_k): (T, T), (mid_l, half_l): (T, T)) -> Self {
        Self::with_extent(q, [minor_k, minor_l], minor_k * mid_k + minor_l * mid_l, minor_k.abs() * half_k + minor_l.abs() * half_l)
    }

    /// The slab of normal `q` with the centre and half-width the cables'
    /// limits give; undefined (bounding nothing) where u_a ∥ u_b.
    #[inline(always)]
    fn with_extent(q: V3<T>, projections: [T; 2], center: T, half_width: T) -> Self {
        let norm_sq = q.dot(q);
        let defined = norm_sq.greater(T::splat(PAIR_EPS_SQ));
        FacetSlab {
            normal: q,
            center: T::select(defined, center, T::zero()),
            half_width: T::select(defined, half_width, T::splat(f64::INFINITY)),
            inv_norm: T::splat(1.0) / norm_sq.sqrt(),
            projections,
        }
    }

    /// The slab shrunk by a horizontal disc of radius `wind` (N): the
    /// half-width less wind·‖(q_x, q_y)‖, the disc's support function along
    /// q. f + disc lies in the slab iff f lies in the shrunk one, exactly;
    /// a slab narrower than the disc becomes empty (negative half-width),
    /// and one that bounds nothing (+∞) stays so. See [`crate::wind`].
    #[inline(always)]
    pub fn eroded(&self, wind: T) -> Self {
        let q = self.normal;
        let horizontal = (q.x * q.x + q.y * q.y).sqrt();
        FacetSlab { half_width: self.half_width - wind * horizontal, ..*self }
    }

    /// Signed distance inside the slab of a projection s = qᵀf, N.
    #[inline(always)]
    pub fn margin_at(&self, s: T) -> T {
        (self.half_width - (s - self.center).abs()) * self.inv_norm
    }

    /// Whether a projection s = qᵀf lies in the slab. Equal to
    /// `margin_at(s) >= 0` bit for bit (for finite numbers h − d ≥ 0 exactly
    /// when d ≤ h, and 1/‖q‖ > 0 keeps the sign), without the margin's cost.
    #[inline(always)]
    pub fn contains_at(&self, s: T) -> T::Mask {
        (s - self.center).abs().less_eq(self.half_width)
    }

    /// Signed distance of f inside the slab, N (negative outside).
    #[inline(always)]
    pub fn margin(&self, force: V3<T>) -> T {
        self.margin_at(self.normal.dot(force))
    }

    /// The slab's unit normal q̂.
    #[inline(always)]
    pub fn unit_normal(&self) -> V3<T> {
        self.normal.scale(self.inv_norm)
    }

    /// The projections qᵀf_c of the seven load-case forces (bit order).
    /// They differ from the static force f_0 by m·a along one axis, so by
    /// linearity qᵀf_c = qᵀf_0 + m·a·(sign_c · q[axis_c]) with
    /// (axis_c, sign_c) = [`LoadCase::axis_sign`].
    #[inline(always)]
    pub fn load_case_projections(&self, static_force: V3<T>, inertial: T) -> [T; 7] {
        let s0 = self.normal.dot(static_force);
        let mut s = [s0; 7];
        for (value, case) in s.iter_mut().zip(LoadCase::ALL) {
            let (axis, sign) = case.axis_sign();
            *value = s0 + inertial * (T::splat(sign) * self.normal.component(axis));
        }
        s
    }
}

/// The zonotope's facet slabs at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Zonotope<T: Real = f64> {
    /// Slab of each pair in [`PAIRS`] order.
    pub slabs: [FacetSlab<T>; 6],
    /// rank J = 3: some 3×3 minor is non-zero, i.e. the zonotope is
    /// full-dimensional.
    pub full_rank: T::Mask,
}

impl<T: Real> Zonotope<T> {
    /// Build the facet slabs (section 2): for each pair, the Γ sums of the
    /// other two cables' projections onto q̂. The projections q·u_k are the
    /// four 3×3 minors D_i = det(J without column i), up to sign, so they are
    /// computed once from two cross products.
    #[inline(always)]
    pub fn new(j: &StructureMatrix<T>, t_min: T, t_max: T) -> Self {
        let half = T::splat(0.5);
        let (t_mid, t_half) = ((t_min + t_max) * half, (t_max - t_min) * half);
        let [u0, u1, u2, u3] = j.u;
        let Minors { d: [d0, d1, d2, d3], c01, c23 } = j.minors();
        let eps = T::splat(RANK_EPS);
        let full_rank = d0.abs().greater(eps) | d1.abs().greater(eps) | d2.abs().greater(eps) | d3.abs().greater(eps);
        // Pairs in PAIRS order; (q·u_k, q·u_l) by the sign of each permutation.
        let slabs = [
            FacetSlab::new(c01, d3, d2, t_mid, t_half),
            FacetSlab::new(u0.cross(u2), -d3, d1, t_mid, t_half),
            FacetSlab::new(u0.cross(u3), -d2, -d1, t_mid, t_half),
            FacetSlab::new(u1.cross(u2), d3, d0, t_mid, t_half),
            FacetSlab::new(u1.cross(u3), d2, -d0, t_mid, t_half),
            FacetSlab::new(c23, d1, d0, t_mid, t_half),
        ];
        Zonotope { slabs, full_rank }
    }

    /// [`Self::new`] with each cable's own limits: Z = {J t : t_min,i ≤ t_i ≤
    /// t_max,i} = c + Σ g_i [−1, 1] with c = Σ u_i (t_min,i + t_max,i)/2 and
    /// g_i = u_i (t_max,i − t_min,i)/2; along q the other two cables k, l
    /// give the slab center p_k·mid_k + p_l·mid_l ± (|p_k|·half_k +
    /// |p_l|·half_l). Robots with one range use [`Self::new`], whose
    /// numbers are today's bit for bit.
    #[inline(always)]
    pub fn new_per_cable(j: &StructureMatrix<T>, t_min: &[T; 4], t_max: &[T; 4]) -> Self {
        let half = T::splat(0.5);
        let c: [(T, T); 4] = std::array::from_fn(|i| ((t_min[i] + t_max[i]) * half, (t_max[i] - t_min[i]) * half));
        let [u0, u1, u2, u3] = j.u;
        let Minors { d: [d0, d1, d2, d3], c01, c23 } = j.minors();
        let eps = T::splat(RANK_EPS);
        let full_rank = d0.abs().greater(eps) | d1.abs().greater(eps) | d2.abs().greater(eps) | d3.abs().greater(eps);
        // As in `new`: pair (a, b) = PAIRS[s].0, its other cables (k, l) = PAIRS[s].1.
        let slabs = [
            FacetSlab::new_per_cable(c01, d3, d2, c[2], c[3]),
            FacetSlab::new_per_cable(u0.cross(u2), -d3, d1, c[1], c[3]),
            FacetSlab::new_per_cable(u0.cross(u3), -d2, -d1, c[1], c[2]),
            FacetSlab::new_per_cable(u1.cross(u2), d3, d0, c[0], c[3]),
            FacetSlab::new_per_cable(u1.cross(u3), d2, -d0, c[0], c[2]),
            FacetSlab::new_per_cable(c23, d1, d0, c[0], c[1]),
        ];
        Zonotope { slabs, full_rank }
    }

    /// The zonotope eroded by the horizontal disc of radius `wind` (N),
    /// Z ⊖ D = {f : f + D ⊂ Z}: every slab shrunk by the disc
    /// ([`FacetSlab::eroded`]; erosion distributes over the slabs'
    /// intersection). Every test and margin below then holds the wind in any
    /// horizontal direction together with the load, exactly.
    #[inline(always)]
    pub fn eroded(&self, wind: T) -> Self {
        Zonotope { slabs: self.slabs.map(|s| s.eroded(wind)), full_rank: self.full_rank }
    }

    /// Capacity margin of required force f, N: the smallest signed distance
    /// from f to a facet plane, positive inside the zonotope. For f inside it
    /// is the radius of the largest ball of forces around f that the cables
    /// can supply; divided by the mass it is the acceleration the pose can
    /// add in every direction. `-inf` when rank J < 3.
    #[inline(always)]
    pub fn margin(&self, force: V3<T>) -> T {
        let mut m = T::splat(f64::INFINITY);
        for slab in &self.slabs {
            m = m.min_of(slab.margin(force));
        }
        T::select(self.full_rank, m, T::splat(f64::NEG_INFINITY))
    }

    /// Hyperplane-shifting feasibility: rank J = 3 and f within every slab.
    #[inline(always)]
    pub fn contains(&self, force: V3<T>) -> T::Mask {
        self.margin(force).greater_eq(T::zero())
    }

    /// [`Self::margin`] of the seven load cases (bit order), from the static
    /// force f_0 and the inertial force magnitude m·a.
    #[inline(always)]
    pub fn load_case_margins(&self, static_force: V3<T>, inertial: T) -> [T; 7] {
        let mut m = [T::splat(f64::INFINITY); 7];
        for slab in &self.slabs {
            let s = slab.load_case_projections(static_force, inertial);
            for case in 0..7 {
                m[case] = m[case].min_of(slab.margin_at(s[case]));
            }
        }
        let undefined = T::splat(f64::NEG_INFINITY);
        for value in &mut m {
            *value = T::select(self.full_rank, *value, undefined);
        }
        m
    }

    /// Feasibility of the seven load cases (bit order): every slab contains
    /// the projection. Equals `load_case_margins(..) >= 0` bit for bit
    /// ([`FacetSlab::contains_at`]), at a fraction of the cost.
    #[inline(always)]
    pub fn load_case_feasibility(&self, static_force: V3<T>, inertial: T) -> [T::Mask; 7] {
        let mut ok = [self.full_rank; 7];
        for slab in &self.slabs {
            let s = slab.load_case_projections(static_force, inertial);
            for case in 0..7 {
                ok[case] = ok[case] & slab.contains_at(s[case]);
            }
        }
        ok
    }
}

impl Zonotope<f64> {
    /// The facet slabs of `robot`'s limits at J: [`Self::new`] with its one
    /// range, or [`Self::new_per_cable`] where its cables' limits differ.
    pub fn of_robot(j: &StructureMatrix<f64>, robot: &crate::geometry::Robot) -> Self {
        match robot.distinct_limits() {
            Some((lo, hi)) => Zonotope::new_per_cable(j, &lo, &hi),
            None => Zonotope::new(j, robot.tension_min, robot.tension_max),
        }
    }

    /// The facet pair that binds (smallest margin), with the index of its
    /// cable pair in [`PAIRS`], and whether f is nearer its upper facet
    /// (cables toward t_max) than its lower one.
    pub fn binding_slab(&self, force: V3<f64>) -> Option<(usize, &FacetSlab<f64>, bool)> {
        (0..6)
            .filter(|&i| self.slabs[i].half_width.is_finite())
            .min_by(|&a, &b| self.slabs[a].margin(force).total_cmp(&self.slabs[b].margin(force)))
            .map(|i| {
                let s = &self.slabs[i];
                (i, s, s.normal.dot(force) > s.center)
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Robot;
    use glam::DVec3;

    #[test]
    fn margin_of_a_cube_like_zonotope_is_the_distance_to_the_nearest_face() {
        // Four cables along +x, +y, +z and −(x+y+z)/√3 at a pose: check one
        // facet distance by hand. Pair (0,1) has normal +z; the other cables
        // project 1 and −1/√3.
        let s = 1.0 / 3f64.sqrt();
        let u = [DVec3::X, DVec3::Y, DVec3::Z, DVec3::splat(-s)].map(V3::from);
        let j = StructureMatrix { u, lengths: [1.0; 4] };
        let z = Zonotope::new(&j, 0.0, 10.0);
        let slab = z.slabs[0];
        assert_eq!(PAIRS[0].0, (0, 1));
        assert!((DVec3::from(slab.unit_normal()) - DVec3::Z).length() < 1e-15);
        // |q| = 1 here, so the bounds are already in newtons: [−10/√3, 10].
        assert!((slab.center - slab.half_width - (-10.0 * s)).abs() < 1e-12);
        assert!((slab.center + slab.half_width - 10.0).abs() < 1e-12);
        // f = 4·e_z: 4 + 10/√3 above the lower facet, 6 below the upper one.
        assert!((slab.margin(DVec3::new(0.0, 0.0, 4.0).into()) - 6.0).abs() < 1e-12);
    }

    #[test]
    fn degenerate_at_pulley_height() {
        let pulleys = Robot::square_pulleys(15.0, 50.0);
        let j = StructureMatrix::at(&pulleys, DVec3::new(1.0, 2.0, 15.0)).unwrap();
        let z = Zonotope::new(&j, 10.0, 980.0);
        assert!(!z.full_rank);
        assert_eq!(z.margin(DVec3::new(0.0, 0.0, 100.0).into()), f64::NEG_INFINITY);
    }
}
