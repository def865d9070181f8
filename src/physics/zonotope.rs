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
use super::structure::{RANK_EPS, StructureMatrix};

/// The six cable pairs (a, b) and, for each, the two other cables.
pub const PAIRS: [((usize, usize), (usize, usize)); 6] = [
    ((0, 1), (2, 3)),
    ((0, 2), (1, 3)),
    ((0, 3), (1, 2)),
    ((1, 2), (0, 3)),
    ((1, 3), (0, 2)),
    ((2, 3), (0, 1)),
];

/// One pair of opposite facets of the available-force zonotope: the slab
/// lower ≤ q̂ᵀf ≤ upper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FacetSlab<T: Real = f64> {
    /// Unit normal q̂ = (u_a × u_b)/‖u_a × u_b‖.
    pub normal: V3<T>,
    /// Γ⁺_min − Γ⁻_max, N.
    pub lower: T,
    /// Γ⁺_max − Γ⁻_min, N.
    pub upper: T,
    /// False where u_a ∥ u_b: the pair spans no plane and bounds nothing.
    pub defined: T::Mask,
}

impl<T: Real> FacetSlab<T> {
    /// Signed distance of f inside the slab, N (negative outside).
    #[inline(always)]
    pub fn margin(&self, force: V3<T>) -> T {
        let s = self.normal.dot(force);
        (s - self.lower).min_of(self.upper - s)
    }
}

/// The zonotope's facet slabs at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Zonotope<T: Real = f64> {
    /// Slab of each pair in [`PAIRS`] order.
    pub slabs: [FacetSlab<T>; 6],
    /// rank J = 3: some pair's normal has a non-zero projection on another
    /// cable, i.e. the zonotope is full-dimensional.
    pub full_rank: T::Mask,
}

impl<T: Real> Zonotope<T> {
    /// Build the facet slabs (section 2): for each pair, the Γ sums of the
    /// other two cables' projections onto q̂.
    #[inline(always)]
    pub fn new(j: &StructureMatrix<T>, t_min: T, t_max: T) -> Self {
        let eps = T::splat(RANK_EPS);
        let slab = |((a, b), (k, l)): ((usize, usize), (usize, usize))| {
            let q = j.u[a].cross(j.u[b]);
            let norm = q.length();
            // Unnormalised projections are the 3×3 minors of J.
            let (mk, ml) = (q.dot(j.u[k]), q.dot(j.u[l]));
            let minor_nonzero = mk.abs().greater(eps) | ml.abs().greater(eps);
            let inv = T::splat(1.0) / norm;
            let (pk, pl) = (mk * inv, ml * inv);
            // Each cable adds [p·t_min, p·t_max], ordered by the sign of p.
            let (k_pos, l_pos) = (pk.greater(T::zero()), pl.greater(T::zero()));
            let lower = T::select(k_pos, pk * t_min, pk * t_max) + T::select(l_pos, pl * t_min, pl * t_max);
            let upper = T::select(k_pos, pk * t_max, pk * t_min) + T::select(l_pos, pl * t_max, pl * t_min);
            (FacetSlab { normal: q.scale(inv), lower, upper, defined: norm.greater(eps) }, minor_nonzero)
        };
        let (s0, r0) = slab(PAIRS[0]);
        let (s1, r1) = slab(PAIRS[1]);
        let (s2, r2) = slab(PAIRS[2]);
        let (s3, r3) = slab(PAIRS[3]);
        let (s4, r4) = slab(PAIRS[4]);
        let (s5, r5) = slab(PAIRS[5]);
        let slabs = [s0, s1, s2, s3, s4, s5];
        let full_rank = r0 | r1 | r2 | r3 | r4 | r5;
        Zonotope { slabs, full_rank }
    }

    /// Capacity margin of required force f, N: the smallest signed distance
    /// from f to a facet plane, positive inside the zonotope. For f inside it
    /// is the radius of the largest ball of forces around f that the cables
    /// can supply; divided by the mass it is the acceleration the pose can
    /// add in every direction. `-inf` when rank J < 3.
    #[inline(always)]
    pub fn margin(&self, force: V3<T>) -> T {
        let inf = T::splat(f64::INFINITY);
        let mut m = inf;
        for slab in &self.slabs {
            // A pair that spans no plane bounds nothing.
            m = m.min_of(T::select(slab.defined, slab.margin(force), inf));
        }
        T::select(self.full_rank, m, T::splat(f64::NEG_INFINITY))
    }

    /// Hyperplane-shifting feasibility: rank J = 3 and f within every slab.
    #[inline(always)]
    pub fn contains(&self, force: V3<T>) -> T::Mask {
        self.margin(force).greater_eq(T::zero())
    }
}

impl Zonotope<f64> {
    /// The facet pair that binds (smallest margin), with the index of its
    /// cable pair in [`PAIRS`], and whether f is nearer its upper facet
    /// (cables toward t_max) than its lower one.
    pub fn binding_slab(&self, force: V3<f64>) -> Option<(usize, &FacetSlab<f64>, bool)> {
        (0..6)
            .filter(|&i| self.slabs[i].defined)
            .min_by(|&a, &b| self.slabs[a].margin(force).total_cmp(&self.slabs[b].margin(force)))
            .map(|i| {
                let s = &self.slabs[i];
                let v = s.normal.dot(force);
                (i, s, s.upper - v < v - s.lower)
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
        assert!((DVec3::from(slab.normal) - DVec3::Z).length() < 1e-15);
        assert!((slab.lower - (-10.0 * s)).abs() < 1e-12);
        assert!((slab.upper - 10.0).abs() < 1e-12);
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
