//! One pose inspected: what `cablespace tensions` reports, as a typed value
//! (the command only prints it).

use glam::DVec3;

use crate::error::{Error, Result};
use crate::geometry::{Motion, Robot};
use crate::load::LoadCase;
use crate::physics::{Degenerate, V3, Zonotope};

/// One load case at the pose.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CaseReport {
    pub case: &'static str,
    pub acceleration_m_s2: [f64; 3],
    pub required_force_n: [f64; 3],
    pub feasible: bool,
    pub lambda_interval: Option<[f64; 2]>,
    pub min_norm_tensions_n: Option<[f64; 4]>,
    pub margin_n: Option<f64>,
    /// margin / m: the acceleration the pose can add in every direction.
    pub margin_acceleration_m_s2: Option<f64>,
}

/// Everything `cablespace tensions` reports about one pose.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PoseReport {
    pub position_m: [f64; 3],
    pub cable_lengths_m: [f64; 4],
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
}

/// The pose report at `x`: cable lengths; per load case the λ interval,
/// the minimum 2-norm tensions (eq. 6) and the capacity margin; the
/// capability a_max with its direction and limiting cables.
pub fn inspect_pose(robot: &Robot, motion: &Motion, x: DVec3) -> Result<PoseReport> {
    let lengths = crate::physics::structure::cable_lengths(&crate::physics::structure::cable_vectors(&robot.pulleys.map(V3::from), x.into()));
    if lengths.iter().any(|l| !l.is_finite()) {
        return Err(Error::Pose(format!(
            "the pose ({}, {}, {}) is too far from the rig for its cable lengths to be represented",
            x.x, x.y, x.z
        )));
    }
    let structure = crate::physics::StructureMatrix::at(&robot.pulleys, x);
    let zonotope = structure.map(|j| Zonotope::new(&j, robot.tension_min, robot.tension_max));
    let mut degenerate = None;
    let cases = LoadCase::ALL
        .iter()
        .map(|&case| {
            let acc = case.acceleration(motion.acceleration);
            let force = crate::physics::required_force(robot, acc);
            let margin = zonotope.map(|z| z.margin(force.into())).filter(|m| m.is_finite());
            let (feasible, interval, t) = match crate::physics::solve(robot, x, acc) {
                Ok(sol) => (
                    sol.is_feasible(),
                    Some([sol.interval.lower, sol.interval.upper]),
                    sol.min_norm_tensions(),
                ),
                Err(d) => {
                    degenerate = Some(match d {
                        Degenerate::AtPulley(i) => format!("the platform is at pulley {}", i + 1),
                        Degenerate::RankDeficient => "rank J < 3 (all cables in one plane through the platform)".into(),
                    });
                    (false, None, None)
                }
            };
            CaseReport {
                case: case.label(),
                acceleration_m_s2: acc.to_array(),
                required_force_n: force.to_array(),
                feasible,
                lambda_interval: interval,
                min_norm_tensions_n: t,
                margin_n: margin,
                margin_acceleration_m_s2: margin.map(|m| m / robot.mass),
            }
        })
        .collect::<Vec<_>>();
    let capability = zonotope
        .map(|z| z.capability(crate::physics::required_force(robot, DVec3::ZERO).into()))
        .filter(|c| c.margin.is_finite());
    Ok(PoseReport {
        position_m: x.to_array(),
        cable_lengths_m: lengths,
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
    })
}
