//! One pose inspected: what `cablespace tensions` reports, as a typed value
//! (the command only prints it).

use glam::DVec3;

use crate::error::{Error, Result};
use crate::geometry::{Motion, Robot};
use crate::load::LoadCase;
use crate::physics::{Degenerate, RigModel, V3, Zonotope};

/// One load case at the pose.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CaseReport {
    pub case: &'static str,
    pub acceleration_m_s2: [f64; 3],
    pub required_force_n: [f64; 3],
    pub feasible: bool,
    pub lambda_interval: Option<[f64; 2]>,
    pub min_norm_tensions_n: Option<Vec<f64>>,
    /// Where the case is infeasible: the tensions of the family
    /// t_d + λ·n (eq. 5) that miss the limits least (the largest miss made
    /// smallest), N, and by how much each cable misses its limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closest_tensions_n: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub limit_misses: Vec<LimitMiss>,
    pub margin_n: Option<f64>,
    /// margin / m: the acceleration the pose can add in every direction.
    pub margin_acceleration_m_s2: Option<f64>,
    /// Heavy cables: why the case is not held (the horizontal force out of
    /// reach, or too little or too much vertical force), N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Each cable's force on the platform and tensions along it, where the
    /// case is held (straight cables: from the minimum-norm tensions;
    /// heavy cables: the distribution of [`crate::physics::sagging`]).
    pub cables: Option<Vec<CableForce>>,
}

/// One cable of a tension distribution.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CableForce {
    /// 1-based.
    pub cable: usize,
    /// The force on the platform in the cable's vertical plane: toward the
    /// pulley, horizontally, N.
    #[serde(rename = "horizontal_N")]
    pub horizontal_n: f64,
    /// Upward, N.
    #[serde(rename = "vertical_N")]
    pub vertical_n: f64,
    #[serde(rename = "tension_platform_N")]
    pub tension_platform_n: f64,
    /// What the winch holds.
    #[serde(rename = "tension_pulley_N")]
    pub tension_pulley_n: f64,
    #[serde(rename = "tension_min_along_N")]
    pub tension_min_along_n: f64,
    /// The cable's length between platform and pulley (what a controller
    /// commands), m.
    pub length_m: f64,
    /// The largest distance of the cable from its chord, square to it, m
    /// ([`crate::physics::catenary::Catenary::offset_from_chord`]).
    pub sag_m: f64,
}

impl CableForce {
    /// A straight cable of tension `t` along `to_pulley` (B_i − X).
    fn straight(cable: usize, t: f64, to_pulley: DVec3) -> CableForce {
        let length = to_pulley.length();
        let (horizontal, vertical) = (t * to_pulley.truncate().length() / length, t * to_pulley.z / length);
        CableForce { cable, horizontal_n: horizontal, vertical_n: vertical, tension_platform_n: t, tension_pulley_n: t, tension_min_along_n: t, length_m: length, sag_m: 0.0 }
    }

    fn sagging(cable: usize, s: &crate::physics::catenary::CableState, sag: f64) -> CableForce {
        CableForce {
            cable,
            horizontal_n: s.horizontal,
            vertical_n: s.vertical,
            tension_platform_n: s.tension_platform,
            tension_pulley_n: s.tension_pulley,
            tension_min_along_n: s.tension_lowest,
            length_m: s.length,
            sag_m: sag,
        }
    }
}

/// A cable whose closest tension is outside its limits.
#[derive(Debug, Clone, serde::Serialize)]
pub struct LimitMiss {
    /// 1-based.
    pub cable: usize,
    /// `t_min` or `t_max`.
    pub limit: &'static str,
    /// By how much the tension misses it, N.
    pub by_n: f64,
}

/// The λ of the tension family t_d + λ·n that makes the largest limit miss
/// smallest: the miss is convex and piecewise linear in λ, so a ternary
/// search over a bracket of its breakpoints finds it.
fn least_miss_lambda(t_d: &[f64; 4], n: &[f64; 4], t_min: &[f64], t_max: &[f64]) -> f64 {
    let miss = |l: f64| (0..4).map(|i| (t_min[i] - (t_d[i] + l * n[i])).max(t_d[i] + l * n[i] - t_max[i]).max(0.0)).fold(0.0, f64::max);
    let breaks: Vec<f64> = (0..4).filter(|&i| n[i].abs() > 1e-300).flat_map(|i| [(t_min[i] - t_d[i]) / n[i], (t_max[i] - t_d[i]) / n[i]]).collect();
    let (mut lo, mut hi) = breaks.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    if !(lo.is_finite() && hi.is_finite()) {
        return 0.0;
    }
    for _ in 0..200 {
        let (a, b) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if miss(a) <= miss(b) { hi = b } else { lo = a }
    }
    (lo + hi) / 2.0
}

/// Everything `cablespace tensions` reports about one pose.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PoseReport {
    pub position_m: [f64; 3],
    pub cable_lengths_m: Vec<f64>,
    pub degenerate: Option<String>,
    pub cases: Vec<CaseReport>,
    /// a_max: the acceleration the pose sustains in every direction, m/s².
    pub capability_m_s2: Option<f64>,
    /// The cables at a limit where a_max is reached.
    pub limiting_cables: Option<String>,
    /// Whether the pose is in the isotropic dynamic workspace at a.
    pub isotropic: Option<bool>,
    /// The direction of Ẍ in which a_max is reached (unit vector).
    pub weakest_direction: Option<[f64; 3]>,
    /// The pose is at or above the highest pulley: every cable pulls down
    /// (or sideways), so no tension holds the weight.
    pub above_pulleys: bool,
    /// Heavy cables: a cable that can hold no tension at this pose, and why.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cable_limit: Option<String>,
}

/// The pose report at `x`: cable lengths; per load case the λ interval,
/// the minimum 2-norm tensions (eq. 6) and the capacity margin; the
/// capability a_max with its direction and limiting cables.
pub fn inspect_pose(robot: &Robot, motion: &Motion, x: DVec3) -> Result<PoseReport> {
    let pulleys = match robot.model() {
        RigModel::FourHeavy => return inspect_sagging(robot, motion, x),
        RigModel::ManyStraight => return inspect_many(robot, motion, x),
        RigModel::FourStraight => robot.four_pulleys().expect("four cables"),
    };
    let lengths = crate::physics::structure::cable_lengths(&crate::physics::structure::cable_vectors(&pulleys.map(V3::from), x.into()));
    if lengths.iter().any(|l| !l.is_finite()) {
        return Err(Error::Pose(format!(
            "the pose ({}, {}, {}) is too far from the rig for its cable lengths to be represented",
            x.x, x.y, x.z
        )));
    }
    let structure = crate::physics::StructureMatrix::at(&pulleys, x);
    let zonotope = structure.map(|j| Zonotope::of_robot(&j, robot));
    let (t_min, t_max) = (robot.cable_min(), robot.cable_max());
    let mut degenerate = None;
    let cases = LoadCase::ALL
        .iter()
        .map(|&case| {
            let acc = case.acceleration(motion.acceleration);
            let force = crate::physics::required_force(robot, acc);
            let margin = zonotope.map(|z| z.margin(force.into())).filter(|m| m.is_finite());
            let mut closest = None;
            let mut misses = Vec::new();
            let (feasible, interval, t) = match crate::physics::solve(robot, x, acc) {
                Ok(sol) => {
                    if !sol.is_feasible() {
                        let l = least_miss_lambda(&sol.particular, &sol.null_vector, &t_min, &t_max);
                        let t: Vec<f64> = (0..4).map(|i| sol.particular[i] + l * sol.null_vector[i]).collect();
                        for (i, &ti) in t.iter().enumerate() {
                            if ti < t_min[i] {
                                misses.push(LimitMiss { cable: i + 1, limit: "t_min", by_n: t_min[i] - ti });
                            } else if ti > t_max[i] {
                                misses.push(LimitMiss { cable: i + 1, limit: "t_max", by_n: ti - t_max[i] });
                            }
                        }
                        closest = Some(t);
                    }
                    (sol.is_feasible(), Some([sol.interval.lower, sol.interval.upper]), sol.min_norm_tensions().map(|t| t.to_vec()))
                }
                Err(d) => {
                    degenerate = Some(match d {
                        Degenerate::AtPulley(i) => format!("the platform is at pulley {}", i + 1),
                        Degenerate::RankDeficient => "rank J < 3 (all cables in one plane through the platform)".into(),
                        Degenerate::CableCount(m) => format!("{m} cables: not a four-cable rig"),
                    });
                    (false, None, None)
                }
            };
            CaseReport {
                case: case.label(),
                acceleration_m_s2: acc.to_array(),
                required_force_n: force.to_array(),
                feasible,
                closest_tensions_n: closest,
                limit_misses: misses,
                lambda_interval: interval,
                cables: t.as_ref().filter(|_| feasible).map(|t| (0..4).map(|i| CableForce::straight(i + 1, t[i], pulleys[i] - x)).collect()),
                min_norm_tensions_n: t,
                margin_n: margin,
                margin_acceleration_m_s2: margin.map(|m| m / robot.mass),
                reason: None,
            }
        })
        .collect::<Vec<_>>();
    let capability = zonotope
        .map(|z| z.capability(crate::physics::required_force(robot, DVec3::ZERO).into()))
        .filter(|c| c.margin.is_finite());
    Ok(PoseReport {
        position_m: x.to_array(),
        above_pulleys: x.z >= robot.pulley_bounds().1.z,
        cable_lengths_m: lengths.to_vec(),
        degenerate,
        cases,
        capability_m_s2: capability.map(|c| c.margin / robot.mass),
        limiting_cables: capability.map(|c| crate::physics::capability::LimitCode(c.code as u8).describe()),
        isotropic: capability.map(|c| c.margin >= robot.mass * motion.acceleration),
        weakest_direction: zonotope.and_then(|z| {
            let (_, slab, upper) = z.binding_slab(crate::physics::required_force(robot, DVec3::ZERO).into())?;
            let n = DVec3::from(slab.unit_normal()) * if upper { 1.0 } else { -1.0 };
            Some(n.to_array())
        }),
        cable_limit: None,
    })
}

/// The pose report of a rig with m ≠ 4 cables: per case the verdict and
/// capacity margin from the m-cable facets and the exact minimum 2-norm
/// tensions ([`crate::physics::many_cables`]); the capability, its limiting
/// cables (those at a limit on the nearest facet) and weakest direction.
/// No λ interval: with m ≠ 4 the tensions are not one line t_d + λn.
fn inspect_many(robot: &Robot, motion: &Motion, x: DVec3) -> Result<PoseReport> {
    let lengths: Vec<f64> = robot.pulleys.iter().map(|b| b.distance(x)).collect();
    if lengths.iter().any(|l| !l.is_finite()) {
        return Err(Error::Pose(format!("the pose ({}, {}, {}) is too far from the rig for its cable lengths to be represented", x.x, x.y, x.z)));
    }
    let eval = crate::physics::PoseEvaluator::new(robot, motion);
    let many = eval.many().ok_or_else(|| Error::Internal("a four-cable rig in the m-cable report".into()))?;
    let pose = many.facets(x).filter(|p| p.facets.full_rank);
    let degenerate = match (&pose, robot.pulleys.iter().position(|b| *b == x)) {
        (_, Some(i)) => Some(format!("the platform is at pulley {}", i + 1)),
        (None, None) => Some("rank J < 3 (all cables in one plane through the platform)".into()),
        (Some(_), None) => None,
    };
    let (t_min, t_max) = (robot.cable_min(), robot.cable_max());
    let cases = LoadCase::ALL
        .iter()
        .map(|&case| {
            let acc = case.acceleration(motion.acceleration);
            let force = many.forces[case as usize];
            let margin = pose.as_ref().map(|p| p.facets.margin(force)).filter(|m| m.is_finite());
            let t = pose.as_ref().and_then(|p| crate::physics::many_cables::min_norm_tensions(&p.u, &t_min, &t_max, force));
            CaseReport {
                case: case.label(),
                acceleration_m_s2: acc.to_array(),
                required_force_n: force.to_array(),
                feasible: t.is_some(),
                lambda_interval: None,
                closest_tensions_n: None,
                limit_misses: Vec::new(),
                margin_n: margin,
                margin_acceleration_m_s2: margin.map(|m| m / robot.mass),
                reason: None,
                cables: t.as_ref().map(|t| t.iter().enumerate().map(|(i, ti)| CableForce::straight(i + 1, *ti, robot.pulleys[i] - x)).collect()),
                min_norm_tensions_n: t,
            }
        })
        .collect::<Vec<_>>();
    let f0 = many.forces[0];
    let capability = pose.as_ref().map(|p| many.capability(p, f0)).filter(|(m, _)| m.is_finite());
    let binding = pose.as_ref().and_then(|p| p.facets.binding(f0).copied());
    Ok(PoseReport {
        position_m: x.to_array(),
        above_pulleys: x.z >= robot.pulley_bounds().1.z,
        cable_lengths_m: lengths,
        degenerate,
        cases,
        capability_m_s2: capability.map(|(c, _)| c / robot.mass),
        limiting_cables: capability.map(|(_, code)| code.describe()),
        isotropic: capability.map(|(c, _)| c >= robot.mass * motion.acceleration),
        weakest_direction: binding.map(|s| {
            let sign = if s.normal.dot(f0) > s.center { 1.0 } else { -1.0 };
            (s.normal * (s.inv_norm * sign)).to_array()
        }),
        cable_limit: None,
    })
}

/// The pose report with heavy cables: per case whether it is held, its
/// margin ([`crate::physics::sagging::SagPose::margin`]) and each cable's
/// forces and tensions; no λ interval, capability or isotropy (they need
/// the straight cables' zonotope).
fn inspect_sagging(robot: &Robot, motion: &Motion, x: DVec3) -> Result<PoseReport> {
    use crate::physics::sagging::{CableLimit, SagEvaluator};
    let chords: Vec<f64> = robot.pulleys.iter().map(|b| b.distance(x)).collect();
    if chords.iter().any(|l| !l.is_finite()) {
        return Err(Error::Pose(format!("the pose ({}, {}, {}) is too far from the rig for its cable lengths to be represented", x.x, x.y, x.z)));
    }
    if x.z < 0.0 {
        return Err(Error::Pose(format!(
            "the pose ({}, {}, {}) is below the ground z = 0, where heavy cables may not hang (give a height z ≥ 0)",
            x.x, x.y, x.z
        )));
    }
    let eval = SagEvaluator::new(robot, motion);
    let pose = eval.pose(x);
    let describe = |i: usize, why: CableLimit| match why {
        CableLimit::OwnWeight { least_tension } => format!(
            "cable {} cannot hold its own weight here: the least largest tension it can have is {least_tension:.1} N, above its t_max of {} N",
            i + 1,
            robot.cable_max()[i]
        ),
        CableLimit::Slack => format!("cable {} cannot keep its lowest tension at t_min = {} N without exceeding t_max here", i + 1, robot.cable_min()[i]),
        CableLimit::Ground => format!("cable {} would hang below the ground (z = 0) at every tension within its limits here", i + 1),
        CableLimit::AbovePulley => format!("cable {} runs straight down from the platform to its pulley: it cannot hold the platform up", i + 1),
    };
    let reasons: Vec<String> = (0..4).filter_map(|i| pose.failed[i].map(|why| describe(i, why))).collect();
    let cable_limit = (!reasons.is_empty()).then(|| reasons.join("; "));
    let cases = LoadCase::ALL
        .iter()
        .map(|&case| {
            let acc = case.acceleration(motion.acceleration);
            let force = eval.forces[case as usize];
            let states = eval.distribution(&pose, x, case as usize);
            let margin = Some(pose.margin(force)).filter(|m| m.is_finite());
            let reason = if states.is_some() || pose.limit.is_some() {
                None
            } else {
                let horizontal = pose.horizontal_margin(force.truncate());
                Some(match pose.vertical_range(force.truncate()) {
                    Some((_, hi)) if horizontal >= 0.0 && force.z > hi => format!(
                        "at this horizontal force the cables give at most {hi:.1} N upward within their limits, {:.1} N short of the {:.1} N needed",
                        force.z - hi,
                        force.z
                    ),
                    Some((lo, _)) if horizontal >= 0.0 => format!(
                        "within t_min and off the ground the cables pull up at least {lo:.1} N here, {:.1} N more than the {:.1} N needed: the platform is too light to be held here",
                        lo - force.z,
                        force.z
                    ),
                    _ => format!(
                        "the cables cannot make the horizontal force ({:.1}, {:.1}) N within their limits (out of reach by {:.1} N)",
                        force.x,
                        force.y,
                        -horizontal
                    ),
                })
            };
            CaseReport {
                case: case.label(),
                acceleration_m_s2: acc.to_array(),
                required_force_n: force.to_array(),
                feasible: states.is_some(),
                lambda_interval: None,
                min_norm_tensions_n: None,
                closest_tensions_n: None,
                limit_misses: Vec::new(),
                margin_n: margin,
                margin_acceleration_m_s2: None,
                reason,
                cables: states.map(|s| {
                    (0..4)
                        .map(|i| {
                            let sag = if pose.cables[i].vertical.is_some() { 0.0 } else { pose.cables[i].catenary.offset_from_chord(s[i].horizontal) };
                            CableForce::sagging(i + 1, &s[i], sag)
                        })
                        .collect()
                }),
            }
        })
        .collect::<Vec<_>>();
    Ok(PoseReport {
        position_m: x.to_array(),
        above_pulleys: x.z >= robot.pulley_bounds().1.z,
        cable_lengths_m: chords,
        degenerate: None,
        cases,
        capability_m_s2: None,
        limiting_cables: None,
        isotropic: None,
        weakest_direction: None,
        cable_limit,
    })
}
