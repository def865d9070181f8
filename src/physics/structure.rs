//! Cable geometry: cable vectors and lengths (eqs. 1–2), the structure matrix
//! J and its kinematics (eq. 3), its null vector and pseudo-inverse (eq. 5).
//!
//! Written over [`Real`] and branch-free: the CPU backend evaluates it for
//! several poses per instruction.

use glam::DVec3;

use super::real::{Real, V3, map4};

/// A 3×3 minor of J below this magnitude counts as zero when deciding
/// rank J = 3. Minors of unit vectors are at most 1; a pose this close to
/// degenerate needs tensions ~1e12 times the load, far beyond any t_max.
pub const RANK_EPS: f64 = 1e-12;

/// Eq. (1): cable vectors L_i = B_i − X, from the platform to each pulley.
#[inline(always)]
pub fn cable_vectors<T: Real>(pulleys: &[V3<T>; 4], x: V3<T>) -> [V3<T>; 4] {
    map4!(pulleys, |b| b - x)
}

/// Eq. (2): cable lengths ‖L_i‖.
#[inline(always)]
pub fn cable_lengths<T: Real>(vectors: &[V3<T>; 4]) -> [T; 4] {
    map4!(vectors, |l| l.length())
}

/// The structure matrix J = [u_1 u_2 u_3 u_4] (3×4), u_i = L_i/‖L_i‖.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StructureMatrix<T = f64> {
    /// Unit vectors u_i from the platform toward pulley i (columns of J).
    pub u: [V3<T>; 4],
    /// Cable lengths ‖L_i‖, m.
    pub lengths: [T; 4],
}

/// The 3×3 minors of J and the two cross products they were built from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Minors<T> {
    /// D_i = det(J with column i removed).
    pub d: [T; 4],
    /// u_0 × u_1.
    pub c01: V3<T>,
    /// u_2 × u_3.
    pub c23: V3<T>,
}

/// The symmetric 3×3 matrix (J Jᵀ)⁻¹, by its six distinct entries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SymmetricInverse<T> {
    pub xx: T,
    pub xy: T,
    pub xz: T,
    pub yy: T,
    pub yz: T,
    pub zz: T,
}

impl<T: Real> SymmetricInverse<T> {
    #[inline(always)]
    fn apply(&self, v: V3<T>) -> V3<T> {
        V3::new(
            self.xx * v.x + self.xy * v.y + self.xz * v.z,
            self.xy * v.x + self.yy * v.y + self.yz * v.z,
            self.xz * v.x + self.yz * v.y + self.zz * v.z,
        )
    }
}

impl StructureMatrix<f64> {
    /// J at platform position `x`; `None` when `x` is at a pulley, where u_i
    /// is undefined.
    pub fn at(pulleys: &[DVec3; 4], x: DVec3) -> Option<Self> {
        let (j, defined) = Self::at_unchecked(&pulleys.map(V3::from), x.into());
        defined.then_some(j)
    }
}

impl<T: Real> StructureMatrix<T> {
    /// J at `x` without branching; the mask is false where some cable has
    /// zero length (the unit vectors are then NaN and must not be used).
    #[inline(always)]
    pub fn at_unchecked(pulleys: &[V3<T>; 4], x: V3<T>) -> (Self, T::Mask) {
        let l = cable_vectors(pulleys, x);
        let lengths = cable_lengths(&l);
        let one = T::splat(1.0);
        let u = [
            l[0].scale(one / lengths[0]),
            l[1].scale(one / lengths[1]),
            l[2].scale(one / lengths[2]),
            l[3].scale(one / lengths[3]),
        ];
        let zero = T::zero();
        let defined =
            lengths[0].greater(zero) & lengths[1].greater(zero) & lengths[2].greater(zero) & lengths[3].greater(zero);
        (StructureMatrix { u, lengths }, defined)
    }

    /// J·t: the force the cables exert on the platform for tensions `t`, N.
    #[inline(always)]
    pub fn apply(&self, t: &[T; 4]) -> V3<T> {
        self.u[0].scale(t[0]) + self.u[1].scale(t[1]) + self.u[2].scale(t[2]) + self.u[3].scale(t[3])
    }

    /// Eq. (3): cable length rates L̇ = −Jᵀ Ẋ for platform velocity Ẋ, m/s.
    pub fn cable_rates(&self, velocity: V3<T>) -> [T; 4] {
        map4!(self.u, |u| -u.dot(velocity))
    }

    /// The four 3×3 minors D_i = det(J with column i removed), from two
    /// cross products (returned too: they are the pair normals u_0 × u_1 and
    /// u_2 × u_3 of the hyperplane-shifting test).
    #[inline(always)]
    pub fn minors(&self) -> Minors<T> {
        let [u0, u1, u2, u3] = self.u;
        let c01 = u0.cross(u1);
        let c23 = u2.cross(u3);
        Minors {
            d: [
                u1.dot(c23), // det(u1, u2, u3)
                u0.dot(c23), // det(u0, u2, u3)
                c01.dot(u3), // det(u0, u1, u3)
                c01.dot(u2), // det(u0, u1, u2)
            ],
            c01,
            c23,
        }
    }

    /// The null vector of J (eq. 5): n_i = (−1)^i · D_i, 0-based i.
    /// J·n = 0 identically; n = 0 exactly when rank J < 3.
    #[inline(always)]
    pub fn null_vector(&self) -> [T; 4] {
        let [d0, d1, d2, d3] = self.minors().d;
        [d0, -d1, d2, -d3]
    }

    /// (J Jᵀ)⁻¹ by cofactors. By Cauchy–Binet det(J Jᵀ) = ‖n‖², the sum of
    /// the squared 3×3 minors, which is taken from the null vector `n`
    /// (better conditioned than expanding the Gram matrix).
    #[inline(always)]
    pub fn gram_inverse(&self, n: &[T; 4]) -> SymmetricInverse<T> {
        let [u0, u1, u2, u3] = self.u;
        // The six distinct entries of J Jᵀ = Σ u_i u_iᵀ.
        let xx = u0.x * u0.x + u1.x * u1.x + u2.x * u2.x + u3.x * u3.x;
        let xy = u0.x * u0.y + u1.x * u1.y + u2.x * u2.y + u3.x * u3.y;
        let xz = u0.x * u0.z + u1.x * u1.z + u2.x * u2.z + u3.x * u3.z;
        let yy = u0.y * u0.y + u1.y * u1.y + u2.y * u2.y + u3.y * u3.y;
        let yz = u0.y * u0.z + u1.y * u1.z + u2.y * u2.z + u3.y * u3.z;
        let zz = u0.z * u0.z + u1.z * u1.z + u2.z * u2.z + u3.z * u3.z;
        let det = n[0] * n[0] + n[1] * n[1] + n[2] * n[2] + n[3] * n[3];
        let inv = T::splat(1.0) / det;
        SymmetricInverse {
            xx: (yy * zz - yz * yz) * inv,
            xy: (xz * yz - xy * zz) * inv,
            xz: (xy * yz - xz * yy) * inv,
            yy: (xx * zz - xz * xz) * inv,
            yz: (xy * xz - xx * yz) * inv,
            zz: (xx * yy - xy * xy) * inv,
        }
    }

    /// The Moore–Penrose pseudo-inverse J⁺ = Jᵀ(J Jᵀ)⁻¹ (eq. 5), as its four
    /// rows: row i is u_iᵀ (J Jᵀ)⁻¹ (stored as a vector; the inverse is
    /// symmetric). Meaningful only when rank J = 3.
    #[inline(always)]
    pub fn pseudo_inverse(&self, n: &[T; 4]) -> [V3<T>; 4] {
        let g = self.gram_inverse(n);
        map4!(self.u, |u| g.apply(u))
    }
}

/// rank J = 3, judged from the null vector (some 3×3 minor is non-zero).
#[inline(always)]
pub fn is_full_rank<T: Real>(n: &[T; 4]) -> T::Mask {
    let eps = T::splat(RANK_EPS);
    n[0].abs().greater(eps) | n[1].abs().greater(eps) | n[2].abs().greater(eps) | n[3].abs().greater(eps)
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
        let p = j.pseudo_inverse(&j.null_vector());
        for e in [DVec3::X, DVec3::Y, DVec3::Z] {
            let t = p.map(|row| row.dot(e.into()));
            assert!((DVec3::from(j.apply(&t)) - e).length() < 1e-13);
        }
    }

    #[test]
    fn gram_inverse_inverts_the_gram_matrix() {
        // Cauchy–Binet in action: the cofactors over ‖n‖² invert Σ u uᵀ.
        let j = StructureMatrix::at(&table1(), DVec3::new(-5.0, 2.0, 9.0)).unwrap();
        let g = glam::DMat3::from_cols_array(&[0.0; 9]);
        let gram = j.u.iter().fold(g, |m, u| {
            let u = DVec3::from(*u);
            m + glam::DMat3::from_cols(u * u.x, u * u.y, u * u.z)
        });
        let inv = j.gram_inverse(&j.null_vector());
        for e in [DVec3::X, DVec3::Y, DVec3::Z] {
            let back = DVec3::from(inv.apply((gram * e).into()));
            assert!((back - e).length() < 1e-13, "{back:?}");
        }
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
        // Moving toward pulley 1 at 1 m/s: each cable k changes at −u_k·v.
        let v = (p[0] - x).normalize();
        let rates = j.cable_rates(v.into());
        assert!((rates[0] + 1.0).abs() < 1e-15);
        for k in 0..4 {
            let u = (p[k] - x).normalize();
            assert!((rates[k] + u.dot(v)).abs() < 1e-15, "cable {}: {} vs {}", k + 1, rates[k], -u.dot(v));
        }
    }
}
