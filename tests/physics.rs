//! Physics checks on random robots and poses: the two feasibility methods
//! against each other, residuals, tension bounds and optimality, the meaning
//! of the capacity margin, and the degenerate poses.

mod common;

use cablespace::load::{DYNAMIC_MASK, LoadCase, STATIC_BIT};
use cablespace::physics::{self, PoseEvaluator, StructureMatrix, Zonotope, tensions};
use common::*;
use glam::DVec3;
use rand::RngExt;

const ROBOTS: usize = 250;
const POSES_PER_ROBOT: usize = 400; // 10^5 poses, 7 load cases each

#[test]
fn lambda_interval_and_hyperplane_shifting_agree_outside_a_thin_band() {
    let mut rng = rng(1);
    let (mut checked, mut feasible, mut in_band, mut disagree_in_band) = (0u64, 0u64, 0u64, 0u64);
    for _ in 0..ROBOTS {
        let (robot, motion) = random_robot(&mut rng);
        let band = 1e-6 * robot.tension_max;
        for _ in 0..POSES_PER_ROBOT {
            let x = random_pose(&mut rng, &robot);
            for case in LoadCase::ALL {
                let acc = case.acceleration(motion.acceleration);
                let by_lambda = physics::solve(&robot, x, acc).map(|s| s.is_feasible()).unwrap_or(false);
                let force = physics::required_force(&robot, acc);
                let margin = StructureMatrix::at(&robot.four_pulleys().unwrap(), x)
                    .map(|j| Zonotope::new(&j, robot.tension_min, robot.tension_max).margin(force.into()))
                    .unwrap_or(f64::NEG_INFINITY);
                let by_facets = margin >= 0.0;
                checked += 1;
                feasible += by_lambda as u64;
                if margin.abs() < band {
                    in_band += 1;
                    disagree_in_band += (by_lambda != by_facets) as u64;
                } else {
                    assert_eq!(
                        by_lambda, by_facets,
                        "methods disagree at {x:?}, case {}, margin {margin} N, robot {robot:?}",
                        case.label()
                    );
                }
            }
        }
    }
    println!(
        "{checked} pose-load checks: {feasible} feasible, {in_band} within |margin| < 1e-6·t_max, {disagree_in_band} disagreements (all inside the band)"
    );
    let share = feasible as f64 / checked as f64;
    assert!(share > 0.15 && share < 0.85, "test poses should mix feasible and infeasible: {share}");
    // The band the methods may disagree in is thin: a few poses in 10^5.
    assert!(in_band * 10_000 < checked, "{in_band} of {checked} checks within the band");
}

/// J·t − f written from the pulleys, not through cablespace's structure
/// matrix or required force: Σ t_k (b_k − x)/|b_k − x| − (m·Ẍ + m·g·e_z − W_e).
fn residual_by_hand(robot: &cablespace::geometry::Robot, x: DVec3, acceleration: DVec3, t: &[f64; 4]) -> DVec3 {
    let pull: DVec3 = robot.pulleys.iter().zip(t).map(|(b, tk)| (*b - x) / (*b - x).length() * *tk).sum();
    let load = acceleration * robot.mass + DVec3::new(0.0, 0.0, robot.mass * robot.gravity) - robot.external_force;
    pull - load
}

#[test]
fn tensions_solve_j_t_equals_f_within_limits_and_with_minimum_norm() {
    let mut rng = rng(2);
    let (mut solved, mut worst_residual) = (0u64, 0f64);
    for _ in 0..ROBOTS {
        let (robot, motion) = random_robot(&mut rng);
        for _ in 0..POSES_PER_ROBOT / 4 {
            let x = random_pose(&mut rng, &robot);
            let case = LoadCase::ALL[rng.random_range(0..7)];
            let acceleration = case.acceleration(motion.acceleration);
            let Ok(sol) = physics::solve(&robot, x, acceleration) else { continue };
            let scale = sol.force.length().max(robot.tension_max);
            // The particular solution and every member of the family solve J t = f.
            for lambda in [0.0, 1.0, -3.0] {
                let t = tensions::general_tensions(&sol.particular, &sol.null_vector, lambda * scale);
                let r = residual_by_hand(&robot, x, acceleration, &t).length() / scale;
                assert!(r < 1e-9, "residual {r} at {x:?}");
            }
            let Some(t) = sol.min_norm_tensions() else { continue };
            solved += 1;
            let r = residual_by_hand(&robot, x, acceleration, &t).length() / sol.force.length().max(1e-300);
            worst_residual = worst_residual.max(r);
            assert!(r < 1e-9, "min-norm residual {r} at {x:?}");
            let tol = 1e-9 * robot.tension_max;
            for ti in t {
                assert!(ti >= robot.tension_min - tol && ti <= robot.tension_max + tol, "tension {ti} outside limits");
            }
            // No admissible λ gives a smaller 2-norm.
            let norm = |t: [f64; 4]| t.iter().map(|v| v * v).sum::<f64>().sqrt();
            let best = norm(t);
            let (lo, hi) = (sol.interval.lower, sol.interval.upper);
            for s in 0..=16 {
                let lambda = lo + (hi - lo) * s as f64 / 16.0;
                let other = norm(tensions::general_tensions(&sol.particular, &sol.null_vector, lambda));
                assert!(other >= best * (1.0 - 1e-12), "λ = {lambda} gives {other} < {best}");
            }
        }
    }
    println!("{solved} feasible poses solved; worst relative residual |J t − f|/|f| = {worst_residual:.2e}");
    assert!(solved > 1000);
}

#[test]
fn capacity_margin_is_the_radius_of_the_force_ball_the_cables_can_add() {
    // For a feasible pose with margin r, every f + 0.999·r·d is feasible by
    // the λ-interval method; pushing 1.001·r out through the binding facet is not.
    let mut rng = rng(3);
    let mut tested = 0;
    while tested < 2000 {
        let (robot, motion) = random_robot(&mut rng);
        let x = random_pose(&mut rng, &robot);
        let Some(j) = StructureMatrix::at(&robot.four_pulleys().unwrap(), x) else { continue };
        let z = Zonotope::new(&j, robot.tension_min, robot.tension_max);
        let f = physics::required_force(&robot, LoadCase::PlusX.acceleration(motion.acceleration));
        let r = z.margin(f.into());
        // Only poses well inside (a NaN margin is not one).
        if r.is_nan() || r <= 1e-3 * robot.tension_max {
            continue;
        }
        tested += 1;
        let n = j.null_vector();
        let pinv = j.pseudo_inverse(&n);
        let feasible = |force: DVec3| {
            let t_d = tensions::particular_tensions(&pinv, force.into());
            tensions::lambda_interval(&t_d, &n, robot.tension_min, robot.tension_max).is_feasible()
        };
        for _ in 0..8 {
            let d = random_direction(&mut rng);
            assert!(feasible(f + d * 0.999 * r), "inside the margin ball but infeasible at {x:?}");
        }
        let (_, slab, toward_upper) = z.binding_slab(f.into()).unwrap();
        let normal = DVec3::from(slab.unit_normal());
        let out = if toward_upper { normal } else { -normal };
        assert!(!feasible(f + out * 1.001 * r), "beyond the binding facet but feasible at {x:?}");
    }
}

#[test]
fn pose_kernel_matches_the_per_case_solver_bit_for_bit() {
    let mut rng = rng(4);
    for _ in 0..100 {
        let (robot, motion) = random_robot(&mut rng);
        let eval = PoseEvaluator::new(&robot, &motion);
        for _ in 0..200 {
            let x = random_pose(&mut rng, &robot);
            let expected = LoadCase::ALL.iter().fold(0u8, |m, c| {
                let ok = physics::solve(&robot, x, c.acceleration(motion.acceleration)).is_ok_and(|s| s.is_feasible());
                m | ((ok as u8) << *c as u8)
            });
            assert_eq!(eval.mask(x), expected, "at {x:?}");
        }
    }
}

#[test]
fn pulley_height_pulleys_and_outside_the_square_are_infeasible() {
    let s = table1(&[]);
    let eval = PoseEvaluator::new(&s.robot, &s.motion);
    let mut rng = rng(5);
    for _ in 0..10_000 {
        // z = H: all cables horizontal, rank J < 3.
        let x = DVec3::new(rng.random_range(-30.0..30.0), rng.random_range(-30.0..30.0), 15.0);
        assert_eq!(eval.mask(x), 0, "feasible at pulley height {x:?}");
        assert_eq!(eval.four().unwrap().mask_by_facets(x), 0);
        // Outside the footprint some cable would have to push.
        let (a, b) = (rng.random_range(25.001..60.0), rng.random_range(-60.0..60.0));
        let z = rng.random_range(0.0..15.0);
        // (An inertial case pulling back toward the square can still be
        // feasible out there; the static case and the dynamic workspace are not.)
        for x in [DVec3::new(a, b, z), DVec3::new(-a, b, z), DVec3::new(b, a, z), DVec3::new(b, -a, z)] {
            for mask in [eval.mask(x), eval.four().unwrap().mask_by_facets(x)] {
                assert_eq!(mask & STATIC_BIT, 0, "statically feasible outside the square at {x:?}");
                assert_ne!(mask & DYNAMIC_MASK, DYNAMIC_MASK, "dynamic workspace outside the square at {x:?}");
            }
        }
    }
    for &p in &s.robot.pulleys {
        assert_eq!(eval.mask(p), 0);
        assert_eq!(eval.four().unwrap().mask_by_facets(p), 0);
    }
}
