//! The seven load cases decided with heavy cables, per robot.

use glam::DVec3;

use super::*;

/// Per-robot constants for deciding the seven load cases with heavy cables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagEvaluator {
    pub pulleys: [DVec3; 4],
    /// Cable weight per metre, N/m.
    pub weight: f64,
    pub tension_min: [f64; 4],
    pub tension_max: [f64; 4],
    /// Required cable force f (eq. 4) of each load case, in bit order.
    pub forces: [DVec3; 7],
}

impl SagEvaluator {
    pub fn new(robot: &crate::geometry::Robot, motion: &crate::geometry::Motion) -> Self {
        Self::new_with_acceleration(robot, motion.acceleration)
    }

    /// The load cases at acceleration `a`, m/s².
    pub fn new_with_acceleration(robot: &crate::geometry::Robot, a: f64) -> Self {
        use crate::load::LoadCase;
        // Heavy cables are four-cable only (validation refuses the rest).
        let four = |v: Vec<f64>| <[f64; 4]>::try_from(v).unwrap_or([f64::NAN; 4]);
        SagEvaluator {
            pulleys: robot.four_pulleys().unwrap_or([DVec3::NAN; 4]),
            weight: robot.cable.weight(robot.gravity),
            tension_min: four(robot.cable_min()),
            tension_max: four(robot.cable_max()),
            forces: LoadCase::ALL.map(|c| crate::physics::required_force(robot, c.acceleration(a))),
        }
    }

    /// The cables at pose `x`.
    pub fn pose(&self, x: DVec3) -> SagPose {
        SagPose::new(&self.pulleys, x, self.weight, self.tension_min, self.tension_max)
    }

    /// Feasibility bitmask of pose `x` (bit layout of [`crate::load::LoadCase`]).
    ///
    /// The cables' intervals are found once for the seven cases, the
    /// vertices once per distinct horizontal force (the static and the two
    /// vertical cases share theirs), and the inflections and the branch and
    /// bound only for the cases the vertices leave open.
    pub fn mask(&self, x: DVec3) -> u8 {
        self.decide(x, 0x7f, false)
    }

    /// Whether pose `x` holds every load case of `wanted` (bit layout of
    /// [`crate::load::LoadCase`]): [`Self::mask`]'s decisions of those cases
    /// only, stopping at the first that fails (each case's decision is its
    /// own, so the answer is `mask(x) & wanted == wanted` bit for bit).
    pub fn holds_all(&self, x: DVec3, wanted: u8) -> bool {
        self.decide(x, wanted, true) & wanted == wanted
    }

    /// The mask bits of the cases in `wanted`; with `stop`, returned at the
    /// first of them found not held (later bits then left 0).
    fn decide(&self, x: DVec3, wanted: u8, stop: bool) -> u8 {
        // Any cable at a limit fails every case: the others are not needed.
        let pose = SagPose::new_until_a_limit(&self.pulleys, x, self.weight, self.tension_min, self.tension_max);
        if pose.limit.is_some() {
            return 0;
        }
        let basis = pose.vertex_basis();
        let mut faces: [Option<Face>; 5] = [None; 5];
        let mut face_of = [0usize; 7];
        let mut mask = 0u8;
        let mut open = 0u8;
        let ends = pose.end_sums();
        for (b, f) in self.forces.iter().enumerate().filter(|(b, _)| wanted >> b & 1 == 1) {
            if ends.is_some_and(|(lo, hi)| f.z > hi || f.z < lo) {
                // Not held: no point of the box reaches f_z (ruled out before P's vertices are built).
                if stop {
                    return mask;
                }
                continue;
            }
            let fxy = f.truncate();
            let k = match faces.iter().position(|g| g.as_ref().is_some_and(|g| g.fxy == fxy)) {
                Some(k) => k,
                None => {
                    let k = faces.iter().position(Option::is_none).unwrap_or(4);
                    faces[k] = Some(pose.face(&basis, fxy));
                    k
                }
            };
            face_of[b] = k;
            let face = faces[k].as_mut().expect("the face was just made");
            match pose.face_decision(face, f.z) {
                Some(false) if stop => return mask,
                Some(held) => mask |= (held as u8) << b,
                None => open |= 1 << b,
            }
        }
        if open != 0 {
            // A certificate without the inflections first: Σ V's linear
            // bounds from the least slopes over the full box.
            let slopes: [f64; 4] = std::array::from_fn(|i| {
                let c = &pose.cables[i];
                if c.vertical.is_some() { 0.0 } else { c.catenary.least_slope_on(c.lo, c.hi) }
            });
            for (b, f) in self.forces.iter().enumerate() {
                if open >> b & 1 == 1
                    && let Some(face) = &mut faces[face_of[b]]
                    && pose.beyond_the_slope_bound(face, &slopes, f.z)
                {
                    if stop {
                        return mask;
                    }
                    open &= !(1 << b);
                }
            }
        }
        if open != 0 {
            let pose = pose.with_inflections();
            for (b, f) in self.forces.iter().enumerate().filter(|(b, _)| open >> b & 1 == 1) {
                let e = faces[face_of[b]].as_ref().and_then(|face| face.extremes).flatten();
                let held = pose.holds_beyond_the_vertices(&e, *f);
                if stop && !held {
                    return mask;
                }
                mask |= (held as u8) << b;
            }
        }
        mask
    }
}

impl SagEvaluator {
    /// The straight cable's minimum-norm tensions for `f` at `x` (the start
    /// of the least-norm search), where J has full rank.
    pub fn straight_tensions(&self, x: DVec3, f: DVec3) -> Option<[f64; 4]> {
        use crate::physics::structure::is_full_rank;
        use crate::physics::tensions::particular_tensions;
        let j = crate::physics::StructureMatrix::at(&self.pulleys, x)?;
        let n = j.null_vector();
        if !is_full_rank(&n) {
            return None;
        }
        Some(particular_tensions(&j.pseudo_inverse(&n), f.into()))
    }

    /// The tension distribution of load case `case` (bit order) at `x`
    /// ([`SagPose::distribution`]).
    pub fn distribution(&self, pose: &SagPose, x: DVec3, case: usize) -> Option<[CableState; 4]> {
        let f = self.forces[case];
        pose.distribution(f, self.straight_tensions(x, f))
    }

    /// Winch sizing at `x`: the largest pulley-end tension of the
    /// distributions of the static case and (with `axis`) the six axis
    /// cases, and its cable; `None` where one of them is not held.
    pub fn winch(&self, x: DVec3, axis: bool) -> Option<(f64, usize)> {
        let cases = if axis { 7 } else { 1 };
        // A case not held has no distribution: decided first, by the
        // certified decisions that stop at the first failing case, rather
        // than by a least-norm search that cannot converge inside the limits.
        if !self.holds_all(x, (1u8 << cases) - 1) {
            return None;
        }
        let pose = self.pose(x);
        let mut worst = (f64::NEG_INFINITY, 0);
        for case in 0..cases {
            let states = self.distribution(&pose, x, case)?;
            for (i, s) in states.iter().enumerate() {
                if s.tension_pulley > worst.0 {
                    worst = (s.tension_pulley, i);
                }
            }
        }
        Some(worst)
    }
}
