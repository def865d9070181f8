//! Beyond the paper's six axis cases: what a pose can do for accelerations
//! in every direction, from the facet slabs of [`super::zonotope`].
//!
//! - The **capability** a_max(X) = (capacity margin of the static force) / m:
//!   the radius of the largest ball of required forces m·(Ẍ + g·e_z) − W_e
//!   around the static one inside the available-force zonotope Z, divided by
//!   m. For f inside a convex polytope the distance to its boundary is the
//!   smallest distance to a facet plane (the ball of that radius lies in
//!   every half-space, and touches the nearest plane at a boundary point), so
//!   the six slabs give it exactly.
//! - The **isotropic dynamic workspace** {X : a_max(X) ≥ a}: the poses that
//!   sustain |Ẍ| = a in every direction. The paper's six cases certify only
//!   the octahedron spanned by ±a·e_x, ±a·e_y, ±a·e_z, which the ball
//!   contains, so it is a subset of the six-axis workspace.
//! - **Acceleration sets** (a box's corners, listed vectors): every offset
//!   force m·Ẍ_j inside Z, via the extremes of q·(m·Ẍ_j) along each slab.
//! - The **limit code**: which cables are at t_max or t_min where the nearest
//!   facet is reached, i.e. which cables stop the pose from accelerating
//!   further in its weakest direction.

use super::real::{Real, V3};
use super::zonotope::{PAIRS, Zonotope};

/// Cables at a tension limit on a facet of the available-force zonotope:
/// bit i (i = 0..3) set when cable i + 1 is at t_max, bit 4 + i when it is at
/// t_min. A facet of pair (a, b) holds the two other cables at limits and
/// leaves a and b free, so a code has two bits set (0 where rank J < 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct LimitCode(pub u8);

impl LimitCode {
    /// 0-based cables at t_max.
    pub fn at_max(self) -> Vec<usize> {
        (0..4).filter(|i| self.0 & (1 << i) != 0).collect()
    }

    /// 0-based cables at t_min.
    pub fn at_min(self) -> Vec<usize> {
        (0..4).filter(|i| self.0 & (1 << (4 + i)) != 0).collect()
    }

    /// E.g. `cable 1 at t_max, cable 3 at t_min` (cables numbered from 1).
    pub fn describe(self) -> String {
        describe_limits(&self.at_max(), &self.at_min())
    }
}

/// [`LimitCode`] for a rig of m ≠ 4 cables (m ≤ 16): bit i set when cable
/// i + 1 is at t_max, bit 16 + i when it is at t_min. A facet of pair (a, b)
/// holds the m − 2 other cables at limits (those with qᵀu_k = 0 at
/// neither) and leaves a and b free; 0 where rank J < 3 or the pose cannot
/// hover.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct CablesAtLimits(pub u32);

impl CablesAtLimits {
    /// 0-based cables at t_max.
    pub fn at_max(self) -> Vec<usize> {
        (0..16).filter(|i| self.0 & (1 << i) != 0).collect()
    }

    /// 0-based cables at t_min.
    pub fn at_min(self) -> Vec<usize> {
        (0..16).filter(|i| self.0 & (1 << (16 + i)) != 0).collect()
    }

    /// As [`LimitCode::describe`].
    pub fn describe(self) -> String {
        describe_limits(&self.at_max(), &self.at_min())
    }
}

/// `cable 1 at t_max, cable 3 at t_min` for 0-based cable lists.
fn describe_limits(at_max: &[usize], at_min: &[usize]) -> String {
    let mut parts: Vec<String> = at_max.iter().map(|i| format!("cable {} at t_max", i + 1)).collect();
    parts.extend(at_min.iter().map(|i| format!("cable {} at t_min", i + 1)));
    if parts.is_empty() { "none (degenerate pose, or one that cannot hover)".into() } else { parts.join(", ") }
}

/// The capability of one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capability<T> {
    /// Capacity margin of the static force, N: the radius of the largest
    /// ball of forces around it that the cables can supply (negative when the
    /// static force itself is outside Z; −∞ where rank J < 3). Bit-identical
    /// to [`Zonotope::margin`].
    pub margin: T,
    /// The [`LimitCode`] of the nearest facet, as a number (0..=255).
    pub code: T,
}

impl<T: Real> Zonotope<T> {
    /// The capacity margin of `force` and the limit code of the facet that
    /// sets it (the first of equal ones, in [`PAIRS`] order).
    ///
    /// On the facet of slab (a, b) on the side of q = u_a × u_b, the bound is
    /// Γ⁺_max − Γ⁻_min: the other cables with q·u_k > 0 at t_max, those with
    /// q·u_k < 0 at t_min; on the opposite facet the reverse.
    #[inline(always)]
    pub fn capability(&self, force: V3<T>) -> Capability<T> {
        let zero = T::zero();
        let mut best = T::splat(f64::INFINITY);
        let mut code = zero;
        for (slab, &(_, (k, l))) in self.slabs.iter().zip(PAIRS.iter()) {
            let s = slab.normal.dot(force);
            let margin = slab.margin_at(s);
            let upper = s.greater(slab.center);
            let bits = |cable: usize, p: T| {
                let positive = p.greater(zero);
                let negative = p.less(zero);
                let at_max = (upper & positive) | (!upper & negative);
                let at_min = (upper & negative) | (!upper & positive);
                T::select(at_max, T::splat((1u32 << cable) as f64), zero)
                    + T::select(at_min, T::splat((1u32 << (4 + cable)) as f64), zero)
            };
            let slab_code = bits(k, slab.projections[0]) + bits(l, slab.projections[1]);
            let nearer = margin.less(best);
            best = T::select(nearer, margin, best);
            code = T::select(nearer, slab_code, code);
        }
        Capability {
            margin: T::select(self.full_rank, best, T::splat(f64::NEG_INFINITY)),
            code: T::select(self.full_rank, code, zero),
        }
    }

    /// Whether every force `static_force + offsets[j]` lies in Z (rank J = 3
    /// and each slab holds the extremes of q·offset_j). With no offsets,
    /// whether the static force does.
    #[inline(always)]
    pub fn contains_all(&self, static_force: V3<T>, offsets: &[V3<T>]) -> T::Mask {
        // One pass over the offsets, all six slabs per offset: a camera
        // move's list is read once per pose (it need not fit in cache six
        // times over).
        let Some(first) = offsets.first() else {
            let mut ok = self.full_rank;
            for slab in &self.slabs {
                ok = ok & slab.contains_at(slab.normal.dot(static_force));
            }
            return ok;
        };
        let normals = self.slabs.each_ref().map(|slab| slab.normal);
        let mut lo = normals.map(|n| n.dot(*first));
        let mut hi = lo;
        for o in &offsets[1..] {
            for s in 0..normals.len() {
                let d = normals[s].dot(*o);
                lo[s] = lo[s].min_of(d);
                hi[s] = hi[s].max_of(d);
            }
        }
        let mut ok = self.full_rank;
        for (s, slab) in self.slabs.iter().enumerate() {
            let s0 = slab.normal.dot(static_force);
            ok = ok & slab.contains_at(s0 + hi[s]) & slab.contains_at(s0 + lo[s]);
        }
        ok
    }
}

/// The isotropic test: the static margin covers an inertial force of
/// magnitude m·a in every direction.
#[inline(always)]
pub fn is_isotropic<T: Real>(capability: &Capability<T>, inertial: T) -> T::Mask {
    capability.margin.greater_eq(inertial)
}

#[cfg(test)]
mod tests {
    use glam::DVec3;
    use rand::{RngExt, SeedableRng};

    use super::*;
    use crate::geometry::{Motion, Robot};
    use crate::load::{AccelerationSet, DYNAMIC_MASK, LoadCase};
    use crate::physics::structure::StructureMatrix;
    use crate::physics::tensions::solve;
    use crate::physics::{PoseEvaluator, required_force};

    fn zonotope(robot: &Robot, x: DVec3) -> Zonotope<f64> {
        Zonotope::new(&StructureMatrix::at(&robot.four_pulleys().unwrap(), x).unwrap(), robot.tension_min, robot.tension_max)
    }

    /// Random poses inside the rig's footprint, below the pulleys.
    fn poses(rng: &mut impl RngExt, n: usize) -> Vec<DVec3> {
        (0..n).map(|_| DVec3::new(rng.random_range(-24.0..24.0), rng.random_range(-24.0..24.0), rng.random_range(0.0..14.5))).collect()
    }

    /// The largest a for which Ẍ = a·d is feasible by the λ-interval solver
    /// (eqs. 5–6), by bisection to 1e-12 relative.
    fn bisect_ray(robot: &Robot, x: DVec3, d: DVec3) -> f64 {
        let feasible = |a: f64| solve(robot, x, d * a).is_ok_and(|s| s.is_feasible());
        let (mut lo, mut hi) = (0.0, 1.0);
        while feasible(hi) {
            hi *= 2.0;
        }
        while hi - lo > 1e-12 * hi {
            let mid = 0.5 * (lo + hi);
            if feasible(mid) { lo = mid } else { hi = mid }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn slab_projections_are_the_other_cables_projections() {
        let robot = Robot::table1();
        let x = DVec3::new(3.0, -7.0, 4.0);
        let j = StructureMatrix::at(&robot.four_pulleys().unwrap(), x).unwrap();
        let z = zonotope(&robot, x);
        for (slab, &((a, b), (k, l))) in z.slabs.iter().zip(PAIRS.iter()) {
            let q = j.u[a].cross(j.u[b]);
            assert!((slab.projections[0] - q.dot(j.u[k])).abs() < 1e-15);
            assert!((slab.projections[1] - q.dot(j.u[l])).abs() < 1e-15);
        }
    }

    #[test]
    fn capability_margin_is_the_zonotope_margin_bit_for_bit() {
        let robot = Robot::table1();
        let f0 = V3::from(required_force(&robot, DVec3::ZERO));
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        for x in poses(&mut rng, 2000) {
            let z = zonotope(&robot, x);
            assert_eq!(z.capability(f0).margin.to_bits(), z.margin(f0).to_bits(), "{x}");
        }
    }

    /// a_max against bisection with the independent λ-interval solver: along
    /// the nearest facet's normal the ray leaves Z at exactly a_max; along
    /// any other direction no earlier.
    #[test]
    fn a_max_agrees_with_bisection_on_the_feasibility_test() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(2);
        let robots = [Robot::table1(), Robot { mass: 60.0, tension_min: 50.0, ..Robot::table1() }];
        let mut checked = 0;
        for robot in &robots {
            let f0 = V3::from(required_force(robot, DVec3::ZERO));
            for x in poses(&mut rng, 400) {
                let z = zonotope(robot, x);
                let cap = z.capability(f0);
                if !(cap.margin > 1e-3) {
                    continue;
                }
                let a_max = cap.margin / robot.mass;
                let normals: Vec<DVec3> = z.slabs.iter().map(|s| DVec3::from(s.unit_normal())).collect();
                let along_facets = normals.iter().flat_map(|n| [*n, -*n]).map(|d| bisect_ray(robot, x, d)).fold(f64::INFINITY, f64::min);
                // The λ-interval test admits tensions within LIMIT_SLACK of
                // the limits: forces within 2·slack (‖J‖ ≤ 2) beyond Z.
                let slack = 4.0 * crate::physics::tensions::LIMIT_SLACK * robot.tension_max / robot.mass;
                assert!((along_facets - a_max).abs() <= 1e-6 * a_max + slack, "{x}: bisection {along_facets} vs a_max {a_max}");
                for _ in 0..20 {
                    let d = DVec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)).normalize();
                    let r = bisect_ray(robot, x, d);
                    assert!(r >= a_max * (1.0 - 1e-9), "{x}: direction {d} leaves at {r} < a_max {a_max}");
                }
                checked += 1;
            }
        }
        assert!(checked > 300, "only {checked} poses in the static workspace");
    }

    /// At the point where the weakest direction meets the facet, the tension
    /// solution is unique and the cables of the limit code sit at their limits.
    #[test]
    fn the_limit_code_names_the_cables_at_limits_on_the_nearest_facet() {
        let robot = Robot::table1();
        let f0 = required_force(&robot, DVec3::ZERO);
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let mut checked = 0;
        for x in poses(&mut rng, 500) {
            let z = zonotope(&robot, x);
            let cap = z.capability(f0.into());
            if !(cap.margin > 1e-3) {
                continue;
            }
            let (index, slab, upper) = z.binding_slab(f0.into()).unwrap();
            let d = DVec3::from(slab.unit_normal()) * if upper { 1.0 } else { -1.0 };
            // Just inside the facet: the λ interval is nearly a point.
            let acceleration = d * (cap.margin * (1.0 - 1e-9) / robot.mass);
            let s = solve(&robot, x, acceleration).unwrap();
            let t = s.min_norm_tensions().expect("inside the facet");
            let code = LimitCode(cap.code as u8);
            let tol = 1e-4 * robot.tension_max;
            assert_eq!(code.at_max().len() + code.at_min().len(), 2, "{x}: {code:?}");
            for i in code.at_max() {
                assert!((t[i] - robot.tension_max).abs() < tol, "{x}: cable {i} at {} not t_max ({index})", t[i]);
            }
            for i in code.at_min() {
                assert!((t[i] - robot.tension_min).abs() < tol, "{x}: cable {i} at {} not t_min ({index})", t[i]);
            }
            checked += 1;
        }
        assert!(checked > 200);
    }

    /// Box [−a, a]³ ⊃ ball of radius a ⊃ octahedron of the six axis cases,
    /// and ball ⊃ box [−a/√3, a/√3]³, so the workspaces nest the other way.
    #[test]
    fn workspaces_nest_as_their_acceleration_sets_do() {
        let robot = Robot::table1();
        let mut rng = rand::rngs::StdRng::seed_from_u64(4);
        let f0 = V3::from(required_force(&robot, DVec3::ZERO));
        let offsets = |set: &AccelerationSet| set.points().iter().map(|p| V3::from(*p * robot.mass)).collect::<Vec<_>>();
        let mut counts = [0usize; 4];
        for a in [0.5, 2.0, 5.0] {
            let eval = PoseEvaluator::new(&robot, &Motion::new(a));
            let cube = offsets(&AccelerationSet { half_box: Some(DVec3::splat(a)), listed: vec![] });
            let inner_cube = offsets(&AccelerationSet { half_box: Some(DVec3::splat(a / 3f64.sqrt() * (1.0 - 1e-9))), listed: vec![] });
            for x in poses(&mut rng, 3000) {
                let z = zonotope(&robot, x);
                let iso = is_isotropic(&z.capability(f0), robot.mass * a);
                let six_axis = eval.mask(x) & DYNAMIC_MASK == DYNAMIC_MASK;
                let in_cube = z.contains_all(f0, &cube);
                let in_inner = z.contains_all(f0, &inner_cube);
                assert!(!iso || six_axis, "{x}, a = {a}: isotropic but not six-axis");
                assert!(!in_cube || iso, "{x}, a = {a}: box [−a, a]³ but not isotropic");
                assert!(!iso || in_inner, "{x}, a = {a}: isotropic but not box [−a/√3, a/√3]³");
                counts[0] += six_axis as usize;
                counts[1] += iso as usize;
                counts[2] += in_cube as usize;
                counts[3] += (six_axis && !iso) as usize;
            }
        }
        // The inclusions are strict somewhere (the test can fail both ways).
        assert!(counts[0] > counts[1] && counts[1] > counts[2] && counts[2] > 0 && counts[3] > 0, "{counts:?}");
    }

    /// The six axis accelerations as a listed set give the dynamic workspace
    /// bit for bit (the same projections s_0 ± m·a·q_axis).
    #[test]
    fn the_axis_points_as_a_set_are_the_dynamic_workspace() {
        let robot = Robot::table1();
        let a = 2.0;
        let eval = PoseEvaluator::new(&robot, &Motion::new(a));
        let offsets: Vec<V3<f64>> = LoadCase::DYNAMIC.iter().map(|c| V3::from(c.acceleration(a) * robot.mass)).collect();
        let f0 = eval.forces[0];
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        for x in poses(&mut rng, 5000) {
            let by_facets = eval.four().unwrap().mask_by_facets(x) & DYNAMIC_MASK == DYNAMIC_MASK;
            assert_eq!(zonotope(&robot, x).contains_all(f0, &offsets), by_facets, "{x}");
        }
    }

    #[test]
    fn limit_codes_describe_their_cables() {
        assert_eq!(LimitCode(0b0100_0001).describe(), "cable 1 at t_max, cable 3 at t_min");
        assert_eq!(LimitCode(0b0000_1010).at_max(), vec![1, 3]);
        assert_eq!(LimitCode(0).describe(), "none (degenerate pose, or one that cannot hover)");
    }
}
