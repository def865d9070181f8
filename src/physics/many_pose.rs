//! All seven load cases at one pose of a rig with m ≠ 4 cables: the
//! feasibility bits, capacity margins, capability, isotropic and set tests
//! and winch sizing of [`super::evaluator::PoseEvaluator`], from the facet slabs
//! and exact minimum-norm tensions of [`super::many_cables`].
//!
//! Four-cable rigs never come here: they keep the λ-interval kernel and its
//! SIMD lanes, bit for bit. The bitmask of a grid row runs on f64 lanes
//! ([`ManyCableEvaluator::lane_masks`], the CPU backend's SIMD row kernel);
//! everything else one pose at a time.

use glam::DVec3;

use super::capability::{CablesAtLimits, Capability};
pub use super::many_cables::SlabLimits;
use super::many_cables::{Facets, MAX_CABLES, Rig, Slab, min_norm_tensions, pair_slab, unit_vectors};
use super::real::{LaneVector, Real, V3};
use super::structure::RANK_EPS;
use super::zonotope::PAIR_EPS_SQ;

/// Per-rig constants of an m-cable rig, for many poses.
#[derive(Debug, Clone, PartialEq)]
pub struct ManyCableEvaluator {
    pub rig: Rig,
    /// Required cable force f (eq. 4) of each load case, in bit order.
    pub forces: [DVec3; 7],
    /// m·a, N.
    pub inertial: f64,
    /// The wind force F_w, N (0: none), in any horizontal direction.
    pub wind: f64,
}

/// The facet slabs at one pose, eroded by the wind's disc.
pub struct PoseFacets {
    pub u: Vec<DVec3>,
    pub facets: Facets,
}

impl ManyCableEvaluator {
    /// The pose's unit vectors and slabs; `None` at a pulley. With wind each
    /// slab's half-width shrinks by F_w·‖(q_x, q_y)‖: the disc of wind forces
    /// {f + w : w horizontal, ‖w‖ ≤ F_w} lies in the slab exactly when its
    /// centre lies in the eroded one (the disc's extent along q).
    pub fn facets(&self, x: DVec3) -> Option<PoseFacets> {
        let (u, _) = unit_vectors(self.rig.pulleys(), x)?;
        let mut facets = Facets::new(&u, self.rig.t_min(), self.rig.t_max());
        if self.wind != 0.0 {
            for s in &mut facets.slabs {
                s.half_width -= self.wind * (s.normal.x * s.normal.x + s.normal.y * s.normal.y).sqrt();
            }
        }
        Some(PoseFacets { u, facets })
    }

    /// Capacity margin of each load case, N, in bit order; −∞ at a pulley
    /// or where rank J < 3.
    pub fn margins(&self, x: DVec3) -> [f64; 7] {
        match self.facets(x) {
            Some(p) => self.forces.map(|f| p.facets.margin(f)),
            None => [f64::NEG_INFINITY; 7],
        }
    }

    /// Feasibility bitmask (bit layout of [`crate::load::LoadCase`]): a case
    /// is feasible when its margin is ≥ 0 (the test is exact).
    pub fn mask(&self, x: DVec3) -> u8 {
        self.margins(x).iter().enumerate().fold(0u8, |m, (b, d)| m | (((*d >= 0.0) as u8) << b))
    }

    /// [`Self::mask`] of `N` poses at once, one per lane: the operations of
    /// [`unit_vectors`], [`Facets::new`] (with the wind's erosion) and
    /// [`Facets::margin`] in the same order on every lane, so each lane's
    /// mask is the scalar one bit for bit (a slab a lane does not span, or a
    /// lane at a pulley, is masked out as the scalar path skips it).
    #[inline(always)]
    pub fn lane_masks<const N: usize, T: LaneVector<N>>(&self, x: V3<T>) -> [u8; N] {
        let m = self.rig.cables().min(MAX_CABLES);
        let pulleys: [V3<T>; MAX_CABLES] = std::array::from_fn(|i| V3::splat_from(V3::from(self.rig.pulleys().get(i).copied().unwrap_or(DVec3::ZERO))));
        let (t_min, t_max) = (self.rig.t_min(), self.rig.t_max());
        let mid: [T; MAX_CABLES] = std::array::from_fn(|k| if k < m { T::splat((t_min[k] + t_max[k]) * 0.5) } else { T::zero() });
        let half: [T; MAX_CABLES] = std::array::from_fn(|k| if k < m { T::splat((t_max[k] - t_min[k]) * 0.5) } else { T::zero() });
        let limits = SlabLimits { mid: &mid[..m], half: &half[..m], pair_eps_sq: T::splat(PAIR_EPS_SQ), rank_eps: T::splat(RANK_EPS) };
        let wind = (self.wind != 0.0).then(|| T::splat(self.wind));
        let (margin, valid) = facet_margins(&pulleys[..m], x, &limits, wind, &self.forces.map(|f| V3::splat_from(V3::from(f))));
        let mut masks = [0u8; N];
        for (bit, mc) in margin.iter().enumerate() {
            for (lane, ok) in T::mask_lanes(valid & mc.greater_eq(T::zero())).into_iter().enumerate() {
                masks[lane] |= (ok as u8) << bit;
            }
        }
        masks
    }

    /// The capacity margin of `force` and the [`CablesAtLimits`] code of the
    /// facet that sets it (the first of equal ones in pair order, as the
    /// four-cable code): on the facet of pair (a, b) on q's side the other
    /// cables with qᵀu_k > 0 are at t_max and those with qᵀu_k < 0 at t_min,
    /// on the opposite facet the reverse. The code is 0 where the margin is
    /// negative (the pose cannot hold `force`) or rank J < 3.
    pub fn capability(&self, p: &PoseFacets, force: DVec3) -> (f64, CablesAtLimits) {
        if !p.facets.full_rank {
            return (f64::NEG_INFINITY, CablesAtLimits(0));
        }
        let mut best: Option<(f64, &Slab)> = None;
        for slab in &p.facets.slabs {
            let d = slab.margin(force);
            if best.is_none_or(|(b, _)| d < b) {
                best = Some((d, slab));
            }
        }
        let Some((margin, slab)) = best else { return (f64::INFINITY, CablesAtLimits(0)) };
        if !(margin >= 0.0) {
            return (margin, CablesAtLimits(0));
        }
        let upper = slab.normal.dot(force) > slab.center;
        let mut code = 0u32;
        for (k, u) in p.u.iter().enumerate().filter(|(k, _)| *k != slab.pair.0 && *k != slab.pair.1) {
            let q = slab.normal.dot(*u);
            if q != 0.0 {
                code |= if (q > 0.0) == upper { 1 << k } else { 1 << (16 + k) };
            }
        }
        (margin, CablesAtLimits(code))
    }

    /// Capability (static margin and the [`CablesAtLimits`] code of its
    /// facet), the isotropic test and the acceleration set at `x`.
    pub fn beyond(&self, x: DVec3, set_offsets: &[V3<f64>]) -> super::pose::Beyond<f64> {
        let Some(p) = self.facets(x).filter(|p| p.facets.full_rank) else {
            return super::pose::Beyond {
                capability: Capability { margin: f64::NEG_INFINITY, code: 0.0 },
                isotropic: false,
                in_set: false,
            };
        };
        let f0 = self.forces[0];
        let (margin, code) = self.capability(&p, f0);
        let in_set = if set_offsets.is_empty() {
            margin >= 0.0
        } else {
            set_offsets.iter().all(|o| p.facets.margin(f0 + DVec3::from(*o)) >= 0.0)
        };
        super::pose::Beyond { capability: Capability { margin, code: code.0 as f64 }, isotropic: margin >= self.inertial, in_set }
    }

    /// The wind (N) that brings load case `case` nearest to a facet: F_w
    /// along the horizontal part of the binding slab's outward normal (as
    /// the four-cable [`super::pose::FourCableEvaluator::binding_wind`]).
    pub fn binding_wind(&self, x: DVec3, case: usize) -> DVec3 {
        if self.wind == 0.0 {
            return DVec3::ZERO;
        }
        let Some(p) = self.facets(x) else { return DVec3::ZERO };
        let f = self.forces[case];
        let Some(slab) = p.facets.binding(f) else { return DVec3::ZERO };
        let q = slab.normal;
        let horizontal = (q.x * q.x + q.y * q.y).sqrt();
        if horizontal == 0.0 {
            return DVec3::ZERO;
        }
        let sign = if q.dot(f) > slab.center { 1.0 } else { -1.0 };
        DVec3::new(q.x, q.y, 0.0) * (sign * self.wind / horizontal)
    }

    /// Winch sizing at `x`: the largest minimum 2-norm tension any cable
    /// needs over the static case, the six axis cases (when `axis`) and the
    /// forces f_0 + offset, N, and that cable (0-based); `None` where one
    /// of them is infeasible or rank J < 3. With wind: `None` where a case
    /// fails the exact disc test, else the largest over the sampled wind
    /// directions, as for four cables.
    pub fn winch(&self, x: DVec3, axis: bool, set_offsets: &[V3<f64>], directions: &[[f64; 2]]) -> Option<(f64, usize)> {
        let p = self.facets(x)?;
        if !p.facets.full_rank {
            return None;
        }
        let f0 = self.forces[0];
        let cases = if axis { &self.forces[..] } else { &self.forces[..1] };
        let forces: Vec<DVec3> = cases.iter().copied().chain(set_offsets.iter().map(|o| f0 + DVec3::from(*o))).collect();
        if self.wind != 0.0 && forces.iter().any(|f| p.facets.margin(*f) < 0.0) {
            return None;
        }
        let winds: Vec<DVec3> =
            if self.wind == 0.0 { vec![DVec3::ZERO] } else { directions.iter().map(|d| DVec3::new(self.wind * d[0], self.wind * d[1], 0.0)).collect() };
        let mut worst = (f64::NEG_INFINITY, 0);
        for f in &forces {
            for w in &winds {
                let t = min_norm_tensions(&p.u, self.rig.t_min(), self.rig.t_max(), *f + *w)?;
                for (cable, &ti) in t.iter().enumerate() {
                    if ti > worst.0 {
                        worst = (ti, cable);
                    }
                }
            }
        }
        Some(worst)
    }
}

/// Section 2 for m generators at pose `x` (m = `pulleys.len()` ≤
/// [`MAX_CABLES`]), on any number type: one pose in f64 or f32 (the GPU
/// kernel's twin), or f64 lanes (the CPU backend's row kernel). The capacity
/// margin of each of the seven `forces` (bit order), the slabs eroded by
/// the wind's disc when `wind` is given, and where the pose is defined (no
/// pulley at x, rank J = 3); the margins mean nothing where it is not.
/// The operations of [`unit_vectors`], [`Facets::new`] (each pair's slab is
/// [`pair_slab`], shared) with the wind's erosion
/// ([`ManyCableEvaluator::facets`]) and [`Facets::margin`] in their order,
/// so each result is theirs bit for bit in f64.
#[inline(always)]
pub fn facet_margins<T: Real>(pulleys: &[V3<T>], x: V3<T>, limits: &SlabLimits<'_, T>, wind: Option<T>, forces: &[V3<T>; 7]) -> ([T; 7], T::Mask) {
    let m = pulleys.len().min(MAX_CABLES);
    let (one, zero) = (T::splat(1.0), T::zero());
    let mut defined = one.greater(zero);
    let mut u = [V3::new(zero, zero, zero); MAX_CABLES];
    for (i, ui) in u.iter_mut().enumerate().take(m) {
        let l = pulleys[i] - x;
        let length = l.length();
        defined = defined & length.greater(zero);
        *ui = l.scale(one / length);
    }
    let mut margin = [T::splat(f64::INFINITY); 7];
    let mut full_rank = zero.greater(zero);
    for a in 0..m {
        for b in a + 1..m {
            let s = pair_slab(&u[..m], a, b, limits);
            full_rank = full_rank | s.full_rank;
            let q = s.normal;
            let half_width = match wind {
                Some(w) => s.half_width - w * (q.x * q.x + q.y * q.y).sqrt(),
                None => s.half_width,
            };
            let inv_norm = one / s.norm_sq.sqrt();
            for (c, mc) in margin.iter_mut().enumerate() {
                let d = (half_width - (q.dot(forces[c]) - s.center).abs()) * inv_norm;
                *mc = T::select(s.spans & d.less(*mc), d, *mc);
            }
        }
    }
    (margin, defined & full_rank)
}

#[cfg(test)]
mod tests {
    use glam::DVec3;
    use rand::{RngExt, SeedableRng};

    use super::*;
    use crate::physics::{F64xN, LANES};

    /// Three cables: Z is the parallelepiped J·[t_min, t_max]; with
    /// t = J⁻¹f (a matrix inverse, not the slabs), the face of cable k at
    /// t_max lies (t_max,k − t_k)·|det J|/‖u_a × u_b‖ from f (a, b the
    /// other two), at t_min (t_k − t_min,k)·… . The nearest face is the
    /// capability's margin, and its cable and limit the code.
    #[test]
    fn three_cable_limit_codes_name_the_nearest_face_of_the_box() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let mut checked = 0;
        for _ in 0..50 {
            let pulleys: Vec<DVec3> = (0..3)
                .map(|i| {
                    let th = std::f64::consts::TAU * (i as f64 + rng.random_range(-0.2..0.2)) / 3.0;
                    DVec3::new(20.0 * th.cos(), 20.0 * th.sin(), rng.random_range(8.0..15.0))
                })
                .collect();
            let (lo, hi) = (vec![rng.random_range(0.0..20.0); 3], vec![rng.random_range(300.0..900.0); 3]);
            let mass = rng.random_range(5.0..20.0);
            let f0 = super::super::dynamics::point_mass_force(mass, 9.8, DVec3::ZERO, DVec3::ZERO);
            let eval = ManyCableEvaluator { rig: Rig::new(pulleys.clone(), lo.clone(), hi.clone()).unwrap(), forces: [f0; 7], inertial: 0.0, wind: 0.0 };
            for _ in 0..40 {
                let x = DVec3::new(rng.random_range(-8.0..8.0), rng.random_range(-8.0..8.0), rng.random_range(0.0..6.0));
                let Some(p) = eval.facets(x) else { continue };
                let (margin, code) = eval.capability(&p, f0);
                let j = glam::DMat3::from_cols(p.u[0], p.u[1], p.u[2]);
                let t = j.inverse() * f0;
                let det = j.determinant().abs();
                let mut faces = Vec::new();
                for k in 0..3 {
                    let (a, b) = ((k + 1) % 3, (k + 2) % 3);
                    let scale = det / p.u[a].cross(p.u[b]).length();
                    faces.push(((hi[k] - t[k]) * scale, k, true));
                    faces.push(((t[k] - lo[k]) * scale, k, false));
                }
                let (d, k, at_max) = faces.into_iter().min_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
                assert!((d - margin).abs() <= 1e-9 * hi[0], "at {x}: nearest face {d} N, capability {margin} N");
                if margin > 1e-6 {
                    let expected = if at_max { 1u32 << k } else { 1u32 << (16 + k) };
                    assert_eq!(code.0, expected, "at {x}: {}", code.describe());
                    checked += 1;
                } else if margin < 0.0 {
                    assert_eq!(code.0, 0);
                }
            }
        }
        assert!(checked > 500, "{checked}");
    }

    /// The lanes give each pose the scalar mask, bit for bit, on random rigs
    /// of 3 to 16 cables with and without wind, poses at pulleys included.
    #[test]
    fn lane_masks_equal_the_scalar_masks() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let mut held = 0;
        for m in (3..=16).chain([3, 5, 8]) {
            let pulleys: Vec<DVec3> = (0..m)
                .map(|i| {
                    let th = std::f64::consts::TAU * (i as f64 + rng.random_range(-0.3..0.3)) / m as f64;
                    DVec3::new(30.0 * th.cos(), 22.0 * th.sin(), rng.random_range(10.0..20.0))
                })
                .collect();
            let lo: Vec<f64> = (0..m).map(|_| rng.random_range(0.0..30.0)).collect();
            let hi: Vec<f64> = lo.iter().map(|l| l + rng.random_range(200.0..1500.0)).collect();
            let mass: f64 = rng.random_range(5.0..40.0);
            let a = rng.random_range(0.0..3.0);
            let forces = crate::load::LoadCase::ALL.map(|c| super::super::dynamics::point_mass_force(mass, 9.8, c.acceleration(a), DVec3::ZERO));
            let wind = if m % 3 == 0 { rng.random_range(0.0..40.0) } else { 0.0 };
            let eval = ManyCableEvaluator { rig: Rig::new(pulleys.clone(), lo, hi).unwrap(), forces, inertial: mass * a, wind };
            for step in 0..200 {
                let xs: [DVec3; LANES] = std::array::from_fn(|l| {
                    if step == 0 && l == 1 {
                        pulleys[2]
                    } else {
                        DVec3::new(rng.random_range(-32.0..32.0), rng.random_range(-24.0..24.0), rng.random_range(0.0..20.0))
                    }
                });
                let lanes = eval.lane_masks::<LANES, F64xN>(V3::new(
                    F64xN::from_lanes(xs.map(|p| p.x)),
                    F64xN::from_lanes(xs.map(|p| p.y)),
                    F64xN::from_lanes(xs.map(|p| p.z)),
                ));
                for (l, p) in xs.iter().enumerate() {
                    assert_eq!(lanes[l], eval.mask(*p), "{m} cables at {p}");
                    held += (lanes[l] & 1) as usize;
                }
            }
        }
        assert!(held > 1000, "{held}");
    }
}
