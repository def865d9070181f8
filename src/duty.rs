//! The winches' duty along a camera move: how fast each cable is reeled,
//! how much power each winch delivers, and the rating the move needs.
//!
//! Cable i's length is l_i = |B_i − X|; along the move it changes at
//! dl_i/dt = −u_i·Ẋ (u_i the unit vector from the platform to pulley i), so
//! the reel-in speed is s_i = u_i·Ẋ (positive: the winch reels in). The
//! winch then delivers the power P_i = t_i·s_i (negative: it pays out
//! under load, braking). The platform velocity Ẋ comes from the positions
//! by the three-point first difference on uneven steps (second-order;
//! one-sided at the ends). With the minimum 2-norm tensions, Σ P_i =
//! (J·t)·Ẋ = (m(Ẍ + g·ẑ) − W_e)·Ẋ: the winches together do the work that
//! lifts and accelerates the platform (checked in the tests).
//!
//! With heavy cables a winch pays out the catenary's length L_i, which
//! depends on the tensions as well as the pose: the reel-in speed is then
//! −dL_i/dt by the same differences of the check's catenary lengths (the
//! chord's rate where a neighbouring sample is infeasible).

use glam::DVec3;
use serde::Serialize;

use crate::geometry::Robot;
use crate::trajectory::{PathReport, Sample, Trajectory};

/// One sample's duty.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampleDuty {
    pub t_s: f64,
    /// Platform velocity Ẋ, m/s.
    pub velocity_m_s: [f64; 3],
    /// Reel-in speed of each cable, m/s (negative: paying out).
    pub reel_in_m_s: Vec<f64>,
    /// Power each winch delivers, W (`None` where the sample is infeasible).
    pub power_w: Option<Vec<f64>>,
}

/// The peaks of one winch over the move.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WinchPeaks {
    /// 1-based cable number.
    pub cable: usize,
    /// Largest reel-in and pay-out speeds, m/s (both ≥ 0).
    pub max_reel_in_m_s: f64,
    pub max_pay_out_m_s: f64,
    /// Largest tension over the feasible samples, N.
    pub max_tension_n: Option<f64>,
    /// Largest power delivered (reeling in) and absorbed (paying out), W.
    pub max_power_w: Option<f64>,
    pub max_braking_w: Option<f64>,
}

/// The duty of a whole move.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WinchDuty {
    pub winches: Vec<WinchPeaks>,
    /// The rating the move needs: the largest tension × the safety factor, N.
    pub rating_needed_n: Option<f64>,
    pub safety_factor: f64,
    /// Largest platform speed, m/s.
    pub max_speed_m_s: f64,
    pub samples: Vec<SampleDuty>,
}

/// Ẋ at each sample: for interior samples the derivative of the parabola
/// through three neighbours, v_i = [h₋²(x₊ − x) + h₊²(x − x₋)] / (h₋h₊(h₋ + h₊));
/// at the ends the one-sided difference. A single sample stands still.
pub fn velocities(samples: &[Sample]) -> Vec<DVec3> {
    let n = samples.len();
    let mut v = vec![DVec3::ZERO; n];
    if n < 2 {
        return v;
    }
    for i in 1..n - 1 {
        let (p, c, q) = (samples[i - 1], samples[i], samples[i + 1]);
        let (hm, hp) = (c.t - p.t, q.t - c.t);
        v[i] = ((q.position - c.position) * (hm * hm) + (c.position - p.position) * (hp * hp)) / (hm * hp * (hm + hp));
    }
    v[0] = (samples[1].position - samples[0].position) / (samples[1].t - samples[0].t);
    v[n - 1] = (samples[n - 1].position - samples[n - 2].position) / (samples[n - 1].t - samples[n - 2].t);
    v
}

/// Heavy cables: each cable's reel-in speed −dL_i/dt from the catenary
/// lengths of the check (the length a winch pays out depends on the
/// tensions as well as the pose), by the same three-point differences as
/// [`velocities`]; `None` at a sample whose neighbours lack a length (an
/// infeasible sample), where the chord's rate stands in.
fn arc_rates(trajectory: &Trajectory, report: &PathReport) -> Vec<Option<Vec<f64>>> {
    let s = &trajectory.samples;
    let l = |i: usize| report.checks.get(i).and_then(|c| c.arc_lengths_m.as_ref());
    let n = s.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n.saturating_sub(1)));
            let (la, lc, lb) = (l(a)?, l(i)?, l(b)?);
            Some(
                (0..lc.len())
                    .map(|k| {
                        let rate = if a == i || b == i {
                            (lb[k] - la[k]) / (s[b].t - s[a].t)
                        } else {
                            let (hm, hp) = (s[i].t - s[a].t, s[b].t - s[i].t);
                            ((lb[k] - lc[k]) * (hm * hm) + (lc[k] - la[k]) * (hp * hp)) / (hm * hp * (hm + hp))
                        };
                        -rate
                    })
                    .collect(),
            )
        })
        .map(|r| r.filter(|_| n >= 2))
        .collect()
}

/// The duty of `trajectory` with the tensions of its check `report`.
pub fn duty(robot: &Robot, trajectory: &Trajectory, report: &PathReport) -> WinchDuty {
    let v = velocities(&trajectory.samples);
    let arcs = if report.cable_linear_density_kg_m.is_some() { arc_rates(trajectory, report) } else { vec![None; trajectory.samples.len()] };
    let samples: Vec<SampleDuty> = trajectory
        .samples
        .iter()
        .zip(&v)
        .zip(&report.checks)
        .zip(&arcs)
        .map(|(((s, v), check), arc)| {
            let reel_in = arc.clone().unwrap_or_else(|| {
                robot
                    .pulleys
                    .iter()
                    .map(|b| {
                        let d = *b - s.position;
                        let l = d.length();
                        if l > 0.0 { d.dot(*v) / l } else { 0.0 }
                    })
                    .collect()
            });
            let power_w = check.tensions_n.as_ref().map(|t| t.iter().zip(&reel_in).map(|(t, r)| t * r).collect());
            SampleDuty { t_s: s.t, velocity_m_s: v.to_array(), reel_in_m_s: reel_in, power_w }
        })
        .collect();
    let fold = |f: &dyn Fn(&SampleDuty) -> Option<f64>| samples.iter().filter_map(f).fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
    let winches = (0..robot.cables())
        .map(|i| WinchPeaks {
            cable: i + 1,
            max_reel_in_m_s: fold(&|d| Some(d.reel_in_m_s[i])).unwrap_or(0.0).max(0.0),
            max_pay_out_m_s: fold(&|d| Some(-d.reel_in_m_s[i])).unwrap_or(0.0).max(0.0),
            max_tension_n: report.checks.iter().filter_map(|c| c.tensions_n.as_ref().map(|t| t[i])).fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x)))),
            max_power_w: fold(&|d| d.power_w.as_ref().map(|p| p[i])).map(|p| p.max(0.0)),
            max_braking_w: fold(&|d| d.power_w.as_ref().map(|p| -p[i])).map(|p| p.max(0.0)),
        })
        .collect();
    WinchDuty {
        winches,
        rating_needed_n: report.max_tension_n.map(|t| t * robot.safety_factor),
        safety_factor: robot.safety_factor,
        max_speed_m_s: v.iter().map(|v| v.length()).fold(0.0, f64::max),
        samples,
    }
}

impl WinchDuty {
    /// One row per sample.
    pub fn to_csv(&self) -> String {
        let m = self.winches.len();
        let columns = |f: &dyn Fn(usize) -> String| (1..=m).map(f).collect::<Vec<_>>().join(",");
        let mut out = format!("t_s,vx_m_s,vy_m_s,vz_m_s,{},{}\n", columns(&|i| format!("reel_in{i}_m_s")), columns(&|i| format!("power{i}_w")));
        for d in &self.samples {
            let p = d.power_w.as_ref().map_or_else(|| vec![String::new(); m], |p| p.iter().map(|v| v.to_string()).collect()).join(",");
            let [vx, vy, vz] = d.velocity_m_s;
            let r = d.reel_in_m_s.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(",");
            out.push_str(&format!("{},{vx},{vy},{vz},{r},{p}\n", d.t_s));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first difference is exact for parabolas on uneven steps.
    #[test]
    fn velocities_are_exact_for_parabolas() {
        let f = |t: f64| DVec3::new(1.5 * t * t - t, -0.25 * t * t, 3.0 + 2.0 * t);
        let df = |t: f64| DVec3::new(3.0 * t - 1.0, -0.5 * t, 2.0);
        let times = [0.0, 0.1, 0.35, 0.4, 0.9, 1.0];
        let s: Vec<Sample> = times.iter().map(|&t| Sample { t, position: f(t), acceleration: DVec3::ZERO }).collect();
        let v = velocities(&s);
        for i in 1..s.len() - 1 {
            assert!((v[i] - df(times[i])).length() < 1e-12, "{i}: {} vs {}", v[i], df(times[i]));
        }
    }
}
