//! The pose report of `tensions` where a load case is infeasible: the
//! tensions closest to the limits are a real tension distribution (they
//! hold the force: J·t = f, with the unit vectors written from the pulleys
//! here) and no other member of the family t_d + λ·n misses the limits by
//! less (a brute-force scan of λ).

use cablespace::inspect::inspect_pose;
use glam::DVec3;

mod common;

#[test]
fn the_closest_tensions_hold_the_force_and_miss_the_limits_least() {
    let s = common::table1(&[]);
    let (robot, motion) = (&s.robot, &s.motion);
    let mut checked = 0;
    for x in [DVec3::new(24.0, 24.0, 14.5), DVec3::new(0.0, 0.0, 14.9), DVec3::new(-24.9, 3.0, 1.0), DVec3::new(22.5, 0.0, 6.0), DVec3::new(10.0, -20.0, 14.0)] {
        let report = inspect_pose(robot, motion, x).unwrap();
        for c in report.cases.iter().filter(|c| !c.feasible) {
            let t = c.closest_tensions_n.clone().expect("an infeasible case reports its closest tensions");
            let f = DVec3::from_array(c.required_force_n);
            let held: DVec3 = (0..4).map(|i| (robot.pulleys[i] - x).normalize() * t[i]).sum();
            assert!((held - f).length() < 1e-6 * f.length().max(1.0), "{x} {}: J·t = {held} vs f = {f}", c.case);
            let miss = |t: &[f64]| t.iter().map(|&v| (robot.tension_min - v).max(v - robot.tension_max).max(0.0)).fold(0.0, f64::max);
            let reported = miss(&t);
            assert!(reported > 0.0, "{x} {}: infeasible but no miss", c.case);
            let largest = c.limit_misses.iter().map(|m| m.by_n).fold(0.0, f64::max);
            assert!((largest - reported).abs() < 1e-9, "{x} {}: {largest} vs {reported}", c.case);
            // Brute force over the family: the null vector of J from the
            // same pose, t(λ) = t + λ·n (any member of the family is t plus
            // a multiple of n).
            let sol = cablespace::physics::solve(robot, x, DVec3::from_array(c.acceleration_m_s2)).unwrap();
            let n = sol.null_vector;
            let scale = n.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let best = (-200_000..=200_000)
                .map(|k| {
                    let l = k as f64 * 1e-3 * 1e4 / scale / 200.0;
                    miss(&std::array::from_fn::<f64, 4, _>(|i| t[i] + l * n[i]))
                })
                .fold(f64::INFINITY, f64::min);
            assert!(reported <= best + 1e-6, "{x} {}: reported miss {reported} N, a scan finds {best} N", c.case);
            checked += 1;
        }
    }
    assert!(checked >= 10, "only {checked} infeasible cases checked");
}

#[test]
fn a_pose_above_the_pulleys_is_flagged() {
    let s = common::table1(&[]);
    assert!(inspect_pose(&s.robot, &s.motion, DVec3::new(0.0, 0.0, 16.0)).unwrap().above_pulleys);
    assert!(!inspect_pose(&s.robot, &s.motion, DVec3::new(0.0, 0.0, 5.0)).unwrap().above_pulleys);
}
