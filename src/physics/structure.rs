//! Cable geometry: cable vectors and lengths (eqs. 1–2), the structure matrix
//! J and its kinematics (eq. 3), its null vector and pseudo-inverse (eq. 5).
//!
//! Everything here is branch-free and `#[inline(always)]`: the CPU backend
//! evaluates it for millions of poses and relies on the compiler vectorising
//! the loop over poses.

use glam::{DMat3, DVec3};

/// A 3×3 minor of J below this magnitude counts as zero when deciding
/// rank J = 3. Minors of unit vectors are at most 1; a pose this close to
/// degenerate needs tensions ~1e12 times the load, far beyond any t_max.
pub const RANK_EPS: f64 = 1e-12;

/// Eq. (1): cable vectors L_i = B_i − X, from the platform to each pulley.
#[inline(always)]
pub fn cable_vectors(pulleys: &[DVec3; 4], x: DVec3) -> [DVec3; 4] {
    pulleys.map(|b| b - x)
}

/// Eq. (2): cable lengths ‖L_i‖.
#[inline(always)]
pub fn cable_lengths(vectors: &[DVec3; 4]) -> [f64; 4] {
    vectors.map(|l| l.length())
}

/// The structure matrix J = [u_1 u_2 u_3 u_4] (3×4), u_i = L_i/‖L_i‖.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StructureMatrix {
    /// Unit vectors u_i from the platform toward pulley i (columns of J).
    pub u: [DVec3; 4],
    /// Cable lengths ‖L_i‖, m.
    pub lengths: [f64; 4],
}

impl StructureMatrix {
    /// J at platform position `x`; `None` when `x` is at a pulley, where u_i
    /// is undefined.
    pub fn at(pulleys: &[DVec3; 4], x: DVec3) -> Option<Self> {
        let (j, defined) = Self::at_unchecked(pulleys, x);
        defined.then_some(j)
    }

    /// J at `x` without branching; the flag is false when some cable has zero
    /// length (the unit vectors are then NaN and must not be used).
    #[inline(always)]
    pub fn at_unchecked(pulleys: &[DVec3; 4], x: DVec3) -> (Self, bool) {
        let l = cable_vectors(pulleys, x);
        let lengths = cable_lengths(&l);
        let u = [l[0] / lengths[0], l[1] / lengths[1], l[2] / lengths[2], l[3] / lengths[3]];
        let defined = (lengths[0] > 0.0) & (lengths[1] > 0.0) & (lengths[2] > 0.0) & (lengths[3] > 0.0);
        (StructureMatrix { u, lengths }, defined)
    }

    /// J·t: the force the cables exert on the platform for tensions `t`, N.
    #[inline(always)]
    pub fn apply(&self, t: &[f64; 4]) -> DVec3 {
        self.u[0] * t[0] + self.u[1] * t[1] + self.u[2] * t[2] + self.u[3] * t[3]
    }

    /// Eq. (3): cable length rates L̇ = −Jᵀ Ẋ for platform velocity Ẋ, m/s.
    pub fn cable_rates(&self, velocity: DVec3) -> [f64; 4] {
        self.u.map(|u| -u.dot(velocity))
    }

    /// The null vector of J (eq. 5): n_i = (−1)^(i) · det(J with column i
    /// removed), 0-based i. J·n = 0 identically; n = 0 exactly when rank J < 3.
    #[inline(always)]
    pub fn null_vector(&self) -> [f64; 4] {
        let [u0, u1, u2, u3] = self.u;
        let c23 = u2.cross(u3);
        let c01 = u0.cross(u1);
        let d0 = u1.dot(c23); // det(u1, u2, u3)
        let d1 = u0.dot(c23); // det(u0, u2, u3)
        let d2 = c01.dot(u3); // det(u0, u1, u3)
        let d3 = c01.dot(u2); // det(u0, u1, u2)
        [d0, -d1, d2, -d3]
    }

    /// The Gram matrix J·Jᵀ = Σ u_i u_iᵀ. By Cauchy–Binet its determinant is
    /// ‖n‖², the sum of the squared 3×3 minors.
    #[inline(always)]
    pub fn gram(&self) -> DMat3 {
        let outer = |u: DVec3| DMat3::from_cols(u * u.x, u * u.y, u * u.z);
        outer(self.u[0]) + outer(self.u[1]) + outer(self.u[2]) + outer(self.u[3])
    }

    /// The Moore–Penrose pseudo-inverse J⁺ = Jᵀ(J Jᵀ)⁻¹ (eq. 5), as its four
    /// rows: row i is u_iᵀ (J Jᵀ)⁻¹ (stored as a vector; the Gram inverse is
    /// symmetric). Meaningful only when rank J = 3.
    #[inline(always)]
    pub fn pseudo_inverse(&self) -> [DVec3; 4] {
        let g_inv = self.gram().inverse();
        self.u.map(|u| g_inv * u)
    }
}

/// rank J = 3, judged from the null vector (some 3×3 minor is non-zero).
#[inline(always)]
pub fn is_full_rank(n: &[f64; 4]) -> bool {
    (n[0].abs() > RANK_EPS) | (n[1].abs() > RANK_EPS) | (n[2].abs() > RANK_EPS) | (n[3].abs() > RANK_EPS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Robot;

    fn table1() -> [DVec3; 4] {
        Robot::square_pulleys(15.0, 50.0)
    }

    #[test]
    fn null_vector_spans_the_kernel() {
        for x in [DVec3::new(0.0, 0.0, 5.0), DVec3::new(12.0, -7.0, 1.0), DVec3::new(-24.0, 24.0, 14.0)] {
            let j = StructureMatrix::at(&table1(), x).unwrap();
            let n = j.null_vector();
            let jn = j.apply(&n);
            assert!(jn.length() < 1e-15, "J·n = {jn:?} at {x:?}");
            assert!(is_full_rank(&n));
        }
    }

    #[test]
    fn pseudo_inverse_is_a_right_inverse() {
        let j = StructureMatrix::at(&table1(), DVec3::new(3.0, 8.0, 6.0)).unwrap();
        let p = j.pseudo_inverse();
        for e in [DVec3::X, DVec3::Y, DVec3::Z] {
            let t = p.map(|row| row.dot(e));
            assert!((j.apply(&t) - e).length() < 1e-13);
        }
    }

    #[test]
    fn gram_determinant_is_the_null_vector_norm() {
        // Cauchy–Binet, a check that the minors are the right ones.
        let j = StructureMatrix::at(&table1(), DVec3::new(-5.0, 2.0, 9.0)).unwrap();
        let n = j.null_vector();
        let n2: f64 = n.iter().map(|v| v * v).sum();
        assert!((j.gram().determinant() - n2).abs() < 1e-14);
    }

    #[test]
    fn rank_is_deficient_at_pulley_height_and_undefined_at_a_pulley() {
        let j = StructureMatrix::at(&table1(), DVec3::new(3.0, -4.0, 15.0)).unwrap();
        assert!(!is_full_rank(&j.null_vector()));
        assert!(StructureMatrix::at(&table1(), DVec3::new(25.0, 25.0, 15.0)).is_none());
    }

    #[test]
    fn cable_rates_are_minus_j_transpose_velocity() {
        // Moving straight toward pulley 0 at 1 m/s shortens cable 0 at 1 m/s.
        let p = table1();
        let x = DVec3::new(1.0, 2.0, 3.0);
        let j = StructureMatrix::at(&p, x).unwrap();
        let rates = j.cable_rates((p[0] - x).normalize());
        assert!((rates[0] + 1.0).abs() < 1e-15);
    }
}
