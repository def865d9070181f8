//! The wind load (docs/model.md, "Wind") held against independent
//! calculations.
//!
//! - At random rigs, poses and winds, the eroded-zonotope test (f + D ⊂ Z,
//!   every slab shrunk by F_w·‖q_xy‖) agrees with a brute force that puts the
//!   wind in 720 directions θ and solves each force f + F_w·(cos θ, sin θ, 0)
//!   with the λ-interval tension solver (eqs. 5–6, which shares nothing with
//!   the facets but J), for every load case and for an acceleration box.
//!   They may differ only in the band |margin| < 10⁻⁵·F_w + 10⁻⁶·t_max: 720
//!   directions miss the worst one by at most π/720, which is
//!   F_w·(1 − cos(π/720)) < 10⁻⁵·F_w of force, and the solver admits
//!   tensions within 10⁻⁹ of a limit.
//! - The margins and a_max with wind equal the smallest windless margin over
//!   the 720 directions, to the same band (the minimum over the disc is the
//!   eroded margin, exactly).
//! - Wind matters: Table 1 with a 15 m/s wind on a 0.5 m² platform has poses
//!   that hover without wind and not with it, and the brute force finds the
//!   direction that breaks them.
//! - A wind of force 0 is no wind, bit for bit, over a grid (bits, margins,
//!   capability, limit codes, set, winch, summary.json).

mod common;

use cablespace::backend::{EvalOptions, WinchCases, cpu};
use cablespace::geometry::{Motion, Robot};
use cablespace::load::{AccelerationSet, LoadCase};
use cablespace::physics::{PoseEvaluator, StructureMatrix, V3, Zonotope, solve};
use cablespace::wind::Wind;
use common::*;
use glam::DVec3;
use indicatif::ProgressBar;
use rand::RngExt;

const DIRECTIONS: usize = 720;

fn wind(force: f64) -> Wind {
    let (drag_area, density) = (0.6, 1.225);
    Wind { speed_m_s: (2.0 * force / (density * drag_area)).sqrt(), drag_area_m2: drag_area, air_density_kg_m3: density, force_n: force }
}

/// The robot with the wind `w` (N, on the platform) as part of its external
/// force: its required force is f − w.
fn with_wind_vector(robot: &Robot, w: DVec3) -> Robot {
    Robot { external_force: robot.external_force + w, ..robot.clone() }
}

fn direction(k: usize) -> DVec3 {
    let theta = std::f64::consts::TAU * k as f64 / DIRECTIONS as f64;
    DVec3::new(theta.cos(), theta.sin(), 0.0)
}

/// Brute force: the acceleration `a` is held in every one of the 720 wind
/// directions, by the λ-interval solver.
fn holds_in_every_direction(robot: &Robot, x: DVec3, a: DVec3, force: f64) -> bool {
    (0..DIRECTIONS).all(|k| solve(&with_wind_vector(robot, direction(k) * force), x, a).is_ok_and(|s| s.is_feasible()))
}

/// The smallest windless capacity margin over the 720 directions.
fn smallest_margin(robot: &Robot, x: DVec3, a: DVec3, force: f64) -> f64 {
    let Some(j) = StructureMatrix::at(&robot.four_pulleys().unwrap(), x) else { return f64::NEG_INFINITY };
    let z = Zonotope::new(&j, robot.tension_min, robot.tension_max);
    let f = cablespace::physics::required_force(robot, a);
    (0..DIRECTIONS).map(|k| z.margin(V3::from(f + direction(k) * force))).fold(f64::INFINITY, f64::min)
}

#[test]
fn the_eroded_zonotope_agrees_with_720_wind_directions_solved_by_tensions() {
    let mut rng = rng(1401);
    let (mut checked, mut feasible, mut infeasible, mut in_band, mut windless_only) = (0usize, 0usize, 0usize, 0usize, 0usize);
    let mut worst_margin_gap: f64 = 0.0;
    for r in 0..24 {
        let (robot, base) = random_robot(&mut rng);
        let force = robot.mass * robot.gravity * rng.random_range(0.02..0.6);
        let motion = Motion { wind: Some(wind(force)), ..base.clone() };
        let eval = PoseEvaluator::new(&robot, &motion);
        let windless = PoseEvaluator::new(&robot, &base);
        assert_eq!(eval.wind, force);
        let band = 1e-5 * force + 1e-6 * robot.tension_max;
        let half_box = DVec3::new(rng.random_range(0.0..2.0), rng.random_range(0.0..2.0), rng.random_range(0.0..2.0));
        let set = AccelerationSet { half_box: Some(half_box), listed: vec![] };
        let offsets: Vec<V3<f64>> = set.hull_points().iter().map(|a| V3::from(*a * robot.mass)).collect();
        for _ in 0..60 {
            let x = random_pose(&mut rng, &robot);
            let mask = eval.mask(x);
            let margins = eval.four().unwrap().margins::<f64>(x.into());
            for case in LoadCase::ALL {
                let c = case as usize;
                let a = case.acceleration(motion.acceleration);
                let disc = mask & (1 << c) != 0;
                let brute = holds_in_every_direction(&robot, x, a, force);
                checked += 1;
                if disc != brute {
                    assert!(
                        margins[c].abs() < band,
                        "robot {r}, x = {x}, case {}: disc test {disc}, 720 directions {brute}, margin {} N outside the band {band} N",
                        case.label(),
                        margins[c]
                    );
                    in_band += 1;
                }
                feasible += disc as usize;
                infeasible += !disc as usize;
                windless_only += (!disc && windless.mask(x) & (1 << c) != 0) as usize;
                // The margin with wind is the smallest windless margin over the disc.
                let sampled = smallest_margin(&robot, x, a, force);
                if margins[c].is_finite() {
                    let gap = sampled - margins[c];
                    assert!(gap >= -1e-9 * robot.tension_max && gap < band, "robot {r}, x = {x}, case {}: margin {} vs sampled {sampled}", case.label(), margins[c]);
                    worst_margin_gap = worst_margin_gap.max(gap.abs());
                }
            }
            // The capability (static margin, a_max·m) is the static case's margin.
            let b = eval.four().unwrap().beyond::<f64>(x.into(), &offsets);
            assert_eq!(b.capability.margin.to_bits(), margins[0].to_bits(), "robot {r}, x = {x}: capability");
            // The acceleration box with the wind: every corner in every direction.
            let brute_set = set.hull_points().iter().all(|a| holds_in_every_direction(&robot, x, *a, force));
            if b.in_set != brute_set {
                let set_margin = set.hull_points().iter().map(|a| smallest_margin(&robot, x, *a, force)).fold(f64::INFINITY, f64::min);
                assert!(set_margin.abs() < band, "robot {r}, x = {x}: set {} vs 720 directions {brute_set}, margin {set_margin}", b.in_set);
                in_band += 1;
            }
        }
    }
    println!(
        "{checked} pose-cases at 24 random rigs and winds: {feasible} feasible, {infeasible} infeasible ({windless_only} of them feasible without wind), \
         {in_band} disagreements, all in the band; margins within {worst_margin_gap:.2e} N of the 720-direction minimum"
    );
    assert!(feasible > checked / 10 && infeasible > checked / 10 && windless_only > 50, "{feasible} / {infeasible} / {windless_only}");
}

/// Table 1 with the engineering example's wind (26.5 kg platform, C_dA
/// 0.5 m², 15 m/s): F_w = 68.9 N, and a pose at the edge of the windless
/// static workspace hovers without the wind but not with it.
#[test]
fn wind_makes_a_hovering_pose_infeasible_and_the_brute_force_finds_the_direction() {
    let calm = table1(&["grid.spacing=1"]);
    let windy = table1(&["grid.spacing=1", "wind.speed=15", "wind.drag_area=0.5"]);
    let w = windy.motion.wind.expect("a wind");
    assert!((w.force_n - 0.5 * 1.225 * 225.0 * 0.5).abs() < 1e-12);
    let (e0, e1) = (PoseEvaluator::new(&calm.robot, &calm.motion), PoseEvaluator::new(&windy.robot, &windy.motion));
    let g = calm.grid;
    let mut lost = 0;
    let mut witnessed = 0;
    for n in 0..g.len() {
        let x = g.position(n);
        let (m0, m1) = (e0.mask(x), e1.mask(x));
        assert_eq!(m1 & !m0 & 0x7f, 0, "{x}: feasible with wind but not without");
        if m0 & 1 != 0 && m1 & 1 == 0 {
            lost += 1;
            if witnessed < 20 {
                let breaks = (0..DIRECTIONS).find(|&k| !solve(&with_wind_vector(&calm.robot, direction(k) * w.force_n), x, DVec3::ZERO).is_ok_and(|s| s.is_feasible()));
                assert!(breaks.is_some() || e1.four().unwrap().margins::<f64>(x.into())[0].abs() < 1e-5 * w.force_n, "{x}: no direction breaks it");
                witnessed += breaks.is_some() as usize;
            }
        }
    }
    println!("Table 1 at 1 m, F_w = {:.3} N: {lost} nodes hover without the wind and not with it; the brute force breaks {witnessed} of the first 20", w.force_n);
    assert!(lost > 1000 && witnessed >= 19, "{lost} {witnessed}");
}

/// `[wind]` with speed 0 (or drag area 0) is no wind: the scenario, its
/// configuration echo and every output of the CPU backend are the windless
/// ones bit for bit; and the eroded zonotope with F_w = 0 has the windless
/// margins bit for bit.
#[test]
fn a_wind_of_zero_force_is_no_wind_bit_for_bit() {
    let base = ["grid.spacing=1", "motion.acceleration_box=[1, 2, 0.5]"];
    let calm = table1(&base);
    for extra in [["wind.speed=0", "wind.drag_area=0.6"], ["wind.speed=12", "wind.drag_area=0"]] {
        let zero = table1(&[&base[..], &extra[..]].concat());
        assert_eq!(zero, calm, "{extra:?}");
        assert_eq!(zero.config().to_toml(), calm.config().to_toml());
        assert!(!zero.config().to_toml().contains("wind"));
    }
    let options = EvalOptions { margin: true, isotropic: true, capability: true, ..Default::default() };
    let mut v = cpu::evaluate(&calm, &ProgressBar::hidden()).unwrap();
    let maps = cpu::maps(&calm, &options, &mut v, &ProgressBar::hidden()).unwrap();
    let winch = cpu::winch(&calm, WinchCases::All, &ProgressBar::hidden()).unwrap();
    // The same scenario with a wind whose force is exactly 0 forced in.
    let mut forced = calm.clone();
    forced.motion.wind = Some(Wind { force_n: 0.0, ..wind(1.0) });
    assert_eq!(PoseEvaluator::new(&forced.robot, &forced.motion), PoseEvaluator::new(&calm.robot, &calm.motion));
    let mut v2 = cpu::evaluate(&forced, &ProgressBar::hidden()).unwrap();
    let maps2 = cpu::maps(&forced, &options, &mut v2, &ProgressBar::hidden()).unwrap();
    let winch2 = cpu::winch(&forced, WinchCases::All, &ProgressBar::hidden()).unwrap();
    assert_eq!(v.data, v2.data);
    let bits = |m: &Option<Vec<f32>>| m.as_ref().unwrap().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&maps.margin), bits(&maps2.margin));
    assert_eq!(bits(&maps.capability), bits(&maps2.capability));
    assert_eq!(maps.limit, maps2.limit);
    assert_eq!(maps.set, maps2.set);
    assert_eq!(winch.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), winch2.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    // Erosion by a disc of radius 0 changes no slab where the pose is defined.
    let g = calm.grid;
    let f0 = V3::from(cablespace::physics::required_force(&calm.robot, DVec3::ZERO));
    let mut compared = 0;
    for n in 0..g.len() {
        if let Some(j) = StructureMatrix::at(&calm.robot.four_pulleys().unwrap(), g.position(n)) {
            let z = Zonotope::new(&j, calm.robot.tension_min, calm.robot.tension_max);
            assert_eq!(z.eroded(0.0).margin(f0).to_bits(), z.margin(f0).to_bits(), "node {n}");
            compared += 1;
        }
    }
    assert!(compared > g.len() / 2);
}

/// Winch sizing under wind: NaN exactly where a case fails the disc test,
/// and the largest tension over the 72 directions it samples is within a
/// stated amount of (and never above) that over 720.
#[test]
fn winch_sizing_with_wind_samples_72_directions() {
    let windy = table1(&["grid.spacing=2", "wind.speed=15", "wind.drag_area=0.5"]);
    let w = windy.motion.wind.unwrap();
    let eval = PoseEvaluator::new(&windy.robot, &windy.motion);
    let g = windy.grid;
    let mut worst_gap: f64 = 0.0;
    let mut sized = 0;
    for n in 0..g.len() {
        let x = g.position(n);
        let sizing = eval.winch(x, true, &[]);
        let all = eval.mask(x) & 0x7f == 0x7f;
        assert_eq!(sizing.is_some(), all, "{x}: winch {sizing:?}, mask {:07b}", eval.mask(x));
        let Some((t, _)) = sizing else { continue };
        sized += 1;
        // 720 directions, by the tension solver.
        let mut fine: f64 = f64::NEG_INFINITY;
        for case in LoadCase::ALL {
            for k in 0..DIRECTIONS {
                let s = solve(&with_wind_vector(&windy.robot, direction(k) * w.force_n), x, case.acceleration(windy.motion.acceleration)).unwrap();
                if let Some(t) = s.min_norm_tensions() {
                    fine = fine.max(t.iter().copied().fold(f64::NEG_INFINITY, f64::max));
                }
            }
        }
        assert!(t <= fine + 1e-9 * fine, "{x}: 72 directions {t} above 720 {fine}");
        worst_gap = worst_gap.max(fine - t);
    }
    println!("winch sizing with F_w = {:.1} N at {sized} nodes: 72 directions are at most {worst_gap:.3} N below 720", w.force_n);
    assert!(sized > 100);
    assert!(worst_gap < 0.01 * windy.robot.tension_max, "{worst_gap}");
}

/// check-path in a wind: a sample holds exactly when the move's force holds
/// the wind from every direction — checked against 720 directions solved
/// one by one with the λ-interval solver (the wind as an external force),
/// outside the margin band — and its tensions are at least every sampled
/// direction's.
#[test]
fn check_path_holds_a_move_against_the_wind_from_every_direction() {
    use cablespace::trajectory::{Sample, Trajectory, check_in_wind};
    let overrides: Vec<cablespace::config::Override> = ["wind.speed=14", "wind.drag_area=0.6"].iter().map(|s| s.parse().unwrap()).collect();
    let s = cablespace::config::load(cablespace::config::Source::Default, &overrides).unwrap();
    let wind = s.motion.wind.expect("a wind");
    // A pass low across the rig and up a corner, with its accelerations.
    let samples: Vec<Sample> = (0..=240)
        .map(|i| {
            let t = i as f64 * 0.05;
            let position = glam::DVec3::new(-22.0 + 3.6 * t, -20.0 + 3.2 * t, 1.0 + 0.9 * t);
            let acceleration = glam::DVec3::new(2.0 * (0.7 * t).sin(), -1.5 * (0.5 * t).cos(), 0.8 * (0.9 * t).sin());
            Sample { t, position, acceleration }
        })
        .collect();
    let trajectory = Trajectory { samples: samples.clone(), accelerations_given: true, ignored_columns: Vec::new() };
    let report = check_in_wind(&s.robot, Some(wind), &trajectory);
    assert_eq!(report.wind_n, Some(wind.force_n));
    let band = 1e-5 * wind.force_n + 1e-6 * s.robot.tension_max;
    let (mut held, mut failed, mut in_band) = (0, 0, 0);
    for (c, sample) in report.checks.iter().zip(&samples) {
        let blown = |theta: f64| cablespace::geometry::Robot {
            external_force: s.robot.external_force + glam::DVec3::new(wind.force_n * theta.cos(), wind.force_n * theta.sin(), 0.0),
            ..s.robot.clone()
        };
        let solved: Vec<Option<[f64; 4]>> = (0..720)
            .map(|k| {
                let theta = std::f64::consts::TAU * k as f64 / 720.0;
                cablespace::physics::solve(&blown(theta), sample.position, sample.acceleration).ok().and_then(|sol| sol.min_norm_tensions())
            })
            .collect();
        let every = solved.iter().all(|t| t.is_some());
        if c.margin_n.is_some_and(|m| m.abs() < band) {
            in_band += 1;
            continue;
        }
        assert_eq!(c.feasible, every, "sample {} at {}: check-path says {}, 720 directions say {every}", c.index, sample.position, c.feasible);
        if c.feasible {
            held += 1;
            let t = c.tensions_n.clone().unwrap();
            for d in solved.iter().step_by(10).flatten() {
                for i in 0..4 {
                    assert!(t[i] >= d[i] - 1e-9 * d[i].abs(), "sample {}: cable {} at {} N below a direction's {} N", c.index, i + 1, t[i], d[i]);
                }
            }
        } else {
            failed += 1;
        }
    }
    assert!(held > 20 && failed > 5, "the move must both hold and fail in the wind: {held} held, {failed} failed ({in_band} in the band)");
    // Without the wind more of it holds.
    let calm = cablespace::trajectory::check(&s.robot, &trajectory);
    assert!(calm.feasible_samples > report.feasible_samples, "{} calm vs {} in the wind", calm.feasible_samples, report.feasible_samples);
}
