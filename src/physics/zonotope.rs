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

use glam::DVec3;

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
pub struct FacetSlab {
    /// The cable pair (a, b) whose plane the facets are parallel to.
    pub cables: (usize, usize),
    /// Unit normal q̂ = (u_a × u_b)/‖u_a × u_b‖.
    pub normal: DVec3,
    /// Γ⁺_min − Γ⁻_max, N.
    pub lower: f64,
    /// Γ⁺_max − Γ⁻_min, N.
    pub upper: f64,
    /// False when u_a ∥ u_b: the pair spans no plane and bounds nothing.
    pub defined: bool,
}

impl FacetSlab {
    /// Signed distance of f inside the slab, N (negative outside).
    #[inline(always)]
    pub fn margin(&self, force: DVec3) -> f64 {
        let s = self.normal.dot(force);
        (s - self.lower).min(self.upper - s)
    }
}

/// The zonotope's facet slabs at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Zonotope {
    pub slabs: [FacetSlab; 6],
    /// rank J = 3: some pair's normal has a non-zero projection on another
    /// cable, i.e. Z is full-dimensional.
    pub full_rank: bool,
}

impl Zonotope {
    /// Build the facet slabs (section 2): for each pair, the Γ sums of the
    /// other two cables' projections onto q̂.
    #[inline(always)]
    pub fn new(j: &StructureMatrix, t_min: f64, t_max: f64) -> Self {
        let mut full_rank = false;
        let slabs = PAIRS.map(|((a, b), (k, l))| {
            let q = j.u[a].cross(j.u[b]);
            let norm = q.length();
            // Unnormalised projections are the 3×3 minors of J.
            let (mk, ml) = (q.dot(j.u[k]), q.dot(j.u[l]));
            full_rank |= (mk.abs() > RANK_EPS) | (ml.abs() > RANK_EPS);
            let defined = norm > RANK_EPS;
            let normal = q / norm;
            let (pk, pl) = (mk / norm, ml / norm);
            // Each cable contributes [p·t_min, p·t_max] (ordered by the sign of p).
            let span = |p: f64| if p > 0.0 { (p * t_min, p * t_max) } else { (p * t_max, p * t_min) };
            let (k_lo, k_hi) = span(pk);
            let (l_lo, l_hi) = span(pl);
            FacetSlab { cables: (a, b), normal, lower: k_lo + l_lo, upper: k_hi + l_hi, defined }
        });
        Zonotope { slabs, full_rank }
    }

    /// Capacity margin of required force f, N: the smallest signed distance
    /// from f to a facet plane, positive inside Z. For f inside it is the
    /// radius of the largest ball of forces around f that the cables can
    /// supply; divided by the mass it is the acceleration the pose can add in
    /// every direction. `-inf` when rank J < 3.
    #[inline(always)]
    pub fn margin(&self, force: DVec3) -> f64 {
        let mut m = f64::INFINITY;
        for slab in &self.slabs {
            let d = slab.margin(force);
            m = if slab.defined & (d < m) { d } else { m };
        }
        if self.full_rank { m } else { f64::NEG_INFINITY }
    }

    /// The facet pair that binds (smallest margin) and whether f is nearer
    /// its upper facet (cables toward t_max) than its lower one.
    pub fn binding_slab(&self, force: DVec3) -> Option<(&FacetSlab, bool)> {
        self.slabs
            .iter()
            .filter(|s| s.defined)
            .min_by(|a, b| a.margin(force).total_cmp(&b.margin(force)))
            .map(|s| {
                let v = s.normal.dot(force);
                (s, s.upper - v < v - s.lower)
            })
    }

    /// Hyperplane-shifting feasibility: rank J = 3 and f within every slab.
    #[inline(always)]
    pub fn contains(&self, force: DVec3) -> bool {
        self.margin(force) >= 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Robot;

    #[test]
    fn margin_of_a_cube_like_zonotope_is_the_distance_to_the_nearest_face() {
        // Four cables along +x, +y, +z and −(x+y+z)/√3 at a pose: check one
        // facet distance by hand. Pair (0,1) has normal +z; the other cables
        // project 1 and −1/√3.
        let s = 1.0 / 3f64.sqrt();
        let j = StructureMatrix { u: [DVec3::X, DVec3::Y, DVec3::Z, DVec3::splat(-s)], lengths: [1.0; 4] };
        let z = Zonotope::new(&j, 0.0, 10.0);
        let slab = z.slabs[0];
        assert_eq!(slab.cables, (0, 1));
        assert!((slab.normal - DVec3::Z).length() < 1e-15);
        assert!((slab.lower - (-10.0 * s)).abs() < 1e-12);
        assert!((slab.upper - 10.0).abs() < 1e-12);
    }

    #[test]
    fn degenerate_at_pulley_height() {
        let pulleys = Robot::square_pulleys(15.0, 50.0);
        let j = StructureMatrix::at(&pulleys, DVec3::new(1.0, 2.0, 15.0)).unwrap();
        let z = Zonotope::new(&j, 10.0, 980.0);
        assert!(!z.full_rank);
        assert_eq!(z.margin(DVec3::new(0.0, 0.0, 100.0)), f64::NEG_INFINITY);
    }
}
