//! Per-cable tension limits (`robot.tension_min` / `tension_max` as arrays
//! of 4): the workspace checked against the test's own tension family,
//! written here from the pulley geometry (t = t_p + λ·n, t_p the
//! least-squares solution, n J's null vector), not the library's solver or
//! facet test:
//!
//! - at random rigs, poses and limit vectors, the mask bit of the static and
//!   six axis cases (by the λ interval and by the facets) agrees with a
//!   brute-force scan over λ against the per-cable box, outside a band the
//!   scan cannot resolve (stated in `scan`);
//! - with wind, the facet test on the eroded zonotope agrees with 360 wind
//!   directions, each solved exactly by the test's own λ interval;
//! - four equal limits are the scalar rig bit for bit, and the per-cable
//!   formulas fed equal limits agree with the scalar ones;
//! - lowering one cable's t_max removes nodes only where that cable binds.

mod common;

use cablespace::config::{Override, Scenario, Source, load};
use cablespace::geometry::Robot;
use cablespace::load::LoadCase;
use cablespace::physics::{PoseEvaluator, StructureMatrix, V3, Zonotope};
use glam::{DMat3, DVec3};
use rand::RngExt;

fn table1(overrides: &[&str]) -> Scenario {
    let o: Vec<Override> = overrides.iter().map(|s| s.parse().unwrap()).collect();
    load(Source::Default, &o).unwrap()
}

/// The tension family at `x` for required force `f`: (t_p, n) with n
/// scaled to max |n_i| = 1; `None` near rank J < 3.
fn family(pulleys: &[DVec3; 4], x: DVec3, f: DVec3) -> Option<([f64; 4], [f64; 4])> {
    let u: Vec<DVec3> = pulleys.iter().map(|b| (*b - x).normalize()).collect();
    let det = |a: DVec3, b: DVec3, c: DVec3| DMat3::from_cols(a, b, c).determinant();
    let n = [det(u[1], u[2], u[3]), -det(u[0], u[2], u[3]), det(u[0], u[1], u[3]), -det(u[0], u[1], u[2])];
    let scale = n.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if scale < 1e-6 {
        return None;
    }
    let jjt = u.iter().fold(DMat3::ZERO, |m, ui| m + DMat3::from_cols(*ui * ui.x, *ui * ui.y, *ui * ui.z));
    let y = jjt.inverse() * f;
    let tp = [0, 1, 2, 3].map(|i| u[i].dot(y));
    Some((tp, n.map(|v| v / scale)))
}

/// The required force of load case `case` (bit order): m·(Ẍ + g·e_z) − W_e.
fn force(robot: &Robot, a: f64, case: usize) -> DVec3 {
    let acc = LoadCase::ALL[case].acceleration(a);
    (acc + DVec3::new(0.0, 0.0, robot.gravity)) * robot.mass - robot.external_force
}

/// Brute force: the largest, over λ on a grid of 40,000 steps covering
/// every λ that can matter, of the smallest distance of any cable's tension
/// t_p,i + λ n_i inside its own [t_min,i, t_max,i] (N; ≥ 0: feasible at that
/// λ), and the scan's resolution: the step in tension, ≥ the most the true
/// maximum can exceed the scanned one (every |n_i| ≤ 1). The scan decides
/// where the scanned value is ≥ 0 (a feasible λ was found) or < −step (none
/// exists); between the two is the band.
fn scan(tp: &[f64; 4], n: &[f64; 4], lo: &[f64; 4], hi: &[f64; 4]) -> (f64, f64) {
    let big = hi.iter().chain(tp.iter()).fold(0.0f64, |m, v| m.max(v.abs()));
    // The cable with |n_i| = 1 keeps every feasible λ within |λ| ≤ 2·big.
    let reach = 2.5 * big;
    let steps = 40_000;
    let step = 2.0 * reach / steps as f64;
    let slack = |l: f64| (0..4).map(|i| (tp[i] + l * n[i] - lo[i]).min(hi[i] - tp[i] - l * n[i])).fold(f64::INFINITY, f64::min);
    let best = (0..=steps).map(|k| slack(-reach + step * k as f64)).fold(f64::NEG_INFINITY, f64::max);
    (best, step)
}

/// The exact λ interval of the test's own family against the per-cable box.
fn interval(tp: &[f64; 4], n: &[f64; 4], lo: &[f64; 4], hi: &[f64; 4]) -> (f64, f64) {
    let (mut l, mut u) = (f64::NEG_INFINITY, f64::INFINITY);
    for i in 0..4 {
        if n[i].abs() < 1e-300 {
            if tp[i] < lo[i] || tp[i] > hi[i] {
                return (1.0, 0.0);
            }
            continue;
        }
        let (a, b) = ((lo[i] - tp[i]) / n[i], (hi[i] - tp[i]) / n[i]);
        l = l.max(a.min(b));
        u = u.min(a.max(b));
    }
    (l, u)
}

/// A random rig with random per-cable limits, through the configuration.
fn random_rig(rng: &mut rand::rngs::StdRng, wind: Option<(f64, f64)>) -> Scenario {
    let (robot, motion) = common::random_robot(rng);
    let w = robot.mass * robot.gravity;
    let t_min: [f64; 4] = std::array::from_fn(|_| (rng.random_range(0.0..0.2) * w * 1e3).round() / 1e3);
    let t_max: [f64; 4] = std::array::from_fn(|i| ((t_min[i] + w * rng.random_range(0.3..8.0)) * 1e3).round() / 1e3);
    let p = robot.four_pulleys().unwrap().map(|b| format!("[{}, {}, {}]", b.x, b.y, b.z)).join(", ");
    let list = |v: [f64; 4]| format!("[{}]", v.map(|x| format!("{x:?}")).join(", "));
    let e = robot.external_force;
    let mut text = format!(
        "[robot]\npulleys = [{p}]\nmass = {:?}\ntension_min = {}\ntension_max = {}\nexternal_force = [{:?}, {:?}, {:?}]\n[motion]\nacceleration = {:?}\n",
        robot.mass,
        list(t_min),
        list(t_max),
        e.x,
        e.y,
        e.z,
        motion.acceleration
    );
    if let Some((speed, area)) = wind {
        text.push_str(&format!("[wind]\nspeed = {speed:?}\ndrag_area = {area:?}\n"));
    }
    let s = load(Source::Text { name: "random", text: &text }, &[]).unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(s.robot.cable_min(), t_min);
    assert_eq!(s.robot.cable_max(), t_max);
    assert!(s.robot.distinct_limits().is_some());
    s
}

#[test]
fn per_cable_feasibility_agrees_with_a_brute_force_scan_over_lambda() {
    let mut rng = common::rng(0x14_c0ffee);
    let (mut checked, mut feasible, mut band, mut per_cable_matters) = (0usize, 0usize, 0usize, 0usize);
    for rig in 0..24 {
        let s = random_rig(&mut rng, None);
        let r = &s.robot;
        let (lo, hi) = (<[f64; 4]>::try_from(r.cable_min()).unwrap(), <[f64; 4]>::try_from(r.cable_max()).unwrap());
        let eval = PoseEvaluator::new(r, &s.motion);
        // The same rig with one range (the envelope): per-cable limits must
        // change some answers.
        let envelope = PoseEvaluator::new(&Robot { cable_limits: None, ..r.clone() }, &s.motion);
        for _ in 0..120 {
            let x = common::random_pose(&mut rng, r);
            let (by_lambda, by_facets) = (eval.mask(x), eval.four().unwrap().mask_by_facets(x));
            per_cable_matters += (by_lambda != envelope.mask(x)) as usize;
            for case in 0..7 {
                let Some((tp, n)) = family(&r.four_pulleys().unwrap(), x, force(r, s.motion.acceleration, case)) else {
                    band += 1;
                    continue;
                };
                let (best, step) = scan(&tp, &n, &lo, &hi);
                let tol = 1e-7 * hi.iter().fold(0.0f64, |m, v| m.max(*v));
                if best < tol && best >= -step - tol {
                    band += 1;
                    continue;
                }
                let brute = best >= 0.0;
                for (how, mask) in [("λ interval", by_lambda), ("facets", by_facets)] {
                    assert_eq!(
                        mask >> case & 1 == 1,
                        brute,
                        "rig {rig} at {x}, case {case}, {how}: scan's best slack {best} N (step {step}), limits {lo:?} {hi:?}"
                    );
                }
                checked += 1;
                feasible += brute as usize;
            }
        }
    }
    assert!(checked > 18_000, "{checked} decided, {band} in the band");
    assert!(band * 50 < checked, "{band} in the band of {checked}");
    assert!(feasible > checked / 10 && feasible < checked * 9 / 10, "{feasible} of {checked} feasible");
    assert!(per_cable_matters > 100, "per-cable limits change only {per_cable_matters} masks against their envelope");
}

#[test]
fn per_cable_wind_agrees_with_360_directions_solved_exactly() {
    let mut rng = common::rng(0x14_0717);
    let (mut checked, mut band) = (0usize, 0usize);
    for rig in 0..8 {
        let speed = rng.random_range(3.0..20.0);
        let area = rng.random_range(0.1..1.0);
        let s = random_rig(&mut rng, Some((speed, area)));
        let r = &s.robot;
        let f_w = s.motion.wind.unwrap().force_n;
        let (lo, hi) = (<[f64; 4]>::try_from(r.cable_min()).unwrap(), <[f64; 4]>::try_from(r.cable_max()).unwrap());
        let eval = PoseEvaluator::new(r, &s.motion);
        for _ in 0..50 {
            let x = common::random_pose(&mut rng, r);
            let mask = eval.mask(x);
            let margins = eval.four().unwrap().margins::<f64>(x.into());
            for (case, &margin) in margins.iter().enumerate() {
                let f = force(r, s.motion.acceleration, case);
                let mut all = true;
                let mut degenerate = false;
                for k in 0..360 {
                    let th = k as f64 * std::f64::consts::TAU / 360.0;
                    match family(&r.four_pulleys().unwrap(), x, f + DVec3::new(th.cos(), th.sin(), 0.0) * f_w) {
                        Some((tp, n)) => {
                            let (l, u) = interval(&tp, &n, &lo, &hi);
                            all &= l <= u;
                        }
                        None => degenerate = true,
                    }
                }
                // 360 directions miss the worst by at most
                // F_w·(1 − cos(π/360)) < 4·10⁻⁵·F_w.
                if degenerate || margin.abs() < 4e-5 * f_w + 1e-6 * r.tension_max {
                    band += 1;
                    continue;
                }
                assert_eq!(mask >> case & 1 == 1, all, "rig {rig} at {x}, case {case}: margin {margin} N, F_w {f_w} N");
                checked += 1;
            }
        }
    }
    assert!(checked > 2_500 && band * 20 < checked, "{checked} checked, {band} in the band");
}

#[test]
fn four_equal_limits_are_the_scalar_rig_bit_for_bit() {
    let plain = table1(&["grid.spacing=1"]);
    let arrays = table1(&["grid.spacing=1", "robot.tension_min=[10, 10, 10, 10]", "robot.tension_max=[980, 980, 980, 980]"]);
    assert_eq!(plain.robot.cable_limits, None);
    assert!(arrays.robot.cable_limits.is_some() && arrays.robot.distinct_limits().is_none());
    let silent = &cablespace::progress::Silent;
    let (a, b) = (cablespace::backend::cpu::evaluate(&plain, silent).unwrap(), cablespace::backend::cpu::evaluate(&arrays, silent).unwrap());
    assert_eq!(a.data, b.data);
    let (ea, eb) = (PoseEvaluator::new(&plain.robot, &plain.motion), PoseEvaluator::new(&arrays.robot, &arrays.motion));
    for n in (0..plain.grid.len()).step_by(7) {
        let x = plain.grid.position(n);
        assert_eq!(ea.four().unwrap().margins::<f64>(x.into()).map(f64::to_bits), eb.four().unwrap().margins::<f64>(x.into()).map(f64::to_bits), "{x}");
        assert_eq!(ea.winch(x, true, &[]), eb.winch(x, true, &[]), "{x}");
    }
    // Echoed as one number, as before.
    let text = arrays.config().to_toml();
    assert!(text.contains("tension_max = 980.0") && text.contains("tension_min = 10.0"), "{text}");

    // The per-cable formulas themselves, fed four equal limits, agree with
    // the scalar ones (to rounding: they sum per cable) over a grid.
    let r = &plain.robot;
    let (lo, hi) = ([r.tension_min; 4], [r.tension_max; 4]);
    let mut differ = 0;
    for n in 0..plain.grid.len() {
        let x = plain.grid.position(n);
        let Some(j) = StructureMatrix::at(&r.four_pulleys().unwrap(), x) else { continue };
        let (zs, zp) = (Zonotope::new(&j, r.tension_min, r.tension_max), Zonotope::new_per_cable(&j, &lo, &hi));
        let f0: V3<f64> = force(r, 0.0, 0).into();
        let (ms, mp) = (zs.margin(f0), zp.margin(f0));
        if ms.is_finite() {
            assert!((ms - mp).abs() <= 1e-9 * r.tension_max, "{x}: {ms} vs {mp}");
        }
        differ += ((ms >= 0.0) != (mp >= 0.0)) as usize;
    }
    assert!(differ <= 2, "{differ} nodes decided differently");
}

#[test]
fn lowering_one_cables_limit_removes_nodes_only_where_that_cable_binds() {
    let base = table1(&["grid.spacing=1"]);
    let low = table1(&["grid.spacing=1", "robot.tension_max=[980, 980, 600, 980]"]);
    let silent = &cablespace::progress::Silent;
    let (a, b) = (cablespace::backend::cpu::evaluate(&base, silent).unwrap(), cablespace::backend::cpu::evaluate(&low, silent).unwrap());
    let r = &base.robot;
    let (lo, hi) = (<[f64; 4]>::try_from(r.cable_min()).unwrap(), <[f64; 4]>::try_from(r.cable_max()).unwrap());
    let (mut lost, mut checked) = (0usize, 0usize);
    for (n, (&ma, &mb)) in a.data.iter().zip(&b.data).enumerate() {
        assert_eq!(mb & !ma, 0, "node {n} gains cases {:#b} with a lower limit", mb & !ma);
        let x = base.grid.position(n);
        for case in 0..7 {
            if ma >> case & 1 == 0 {
                continue;
            }
            let Some((tp, n_)) = family(&r.four_pulleys().unwrap(), x, force(r, base.motion.acceleration, case)) else { continue };
            // The least tension cable 3 can carry over the old rig's
            // feasible λ: the case survives iff it is at most 600 N.
            let (l, u) = interval(&tp, &n_, &lo, &hi);
            let t3 = (tp[2] + l * n_[2]).min(tp[2] + u * n_[2]);
            if (t3 - 600.0).abs() < 1e-6 || l > u {
                continue;
            }
            checked += 1;
            let kept = mb >> case & 1 == 1;
            assert_eq!(kept, t3 < 600.0, "{x} case {case}: cable 3 needs at least {t3} N");
            lost += !kept as usize;
        }
    }
    assert!(lost > 100, "lowering cable 3 to 600 N must matter: {lost} cases lost");
    assert!(checked > 100_000, "{checked}");
}

#[test]
fn per_cable_limits_are_validated_and_shown() {
    let bad = |set: &[&str]| {
        let o: Vec<Override> = set.iter().map(|s| s.parse().unwrap()).collect();
        load(Source::Default, &o).unwrap_err().to_string()
    };
    let e = bad(&["robot.tension_max=[980, 980, 5, 980]"]);
    assert!(e.contains("robot.tension_min (10) must be less than robot.tension_max[2] (cable 3) (5)"), "{e}");
    let e = bad(&["robot.tension_min=[10, 10, 10, 990]"]);
    assert!(e.contains("robot.tension_min[3] (cable 4) (990) must be less than robot.tension_max (980)"), "{e}");
    let e = bad(&["robot.tension_max=[980, 980, 3e9, 980]"]);
    assert!(e.contains("robot.tension_max[2] (cable 3)") && e.contains("10⁷"), "{e}");
    let e = bad(&["robot.tension_min=[10, -1, 10, 10]"]);
    assert!(e.contains("robot.tension_min[1] (cable 2)"), "{e}");
    let e = bad(&["robot.tension_max=[980, nan, 980, 980]"]);
    assert!(e.contains("robot.tension_max[1] (cable 2)"), "{e}");
    let e = bad(&["robot.tension_max=[980, 980, 980]"]);
    assert!(e.contains("robot.tension_max has 3 values but the rig has 4 pulleys"), "{e}");
    let e = bad(&["robot.tension_max=[980, 2000, 980, 980]", "robot.safety_factor=98"]);
    assert!(e.contains("robot.tension_max[0] (cable 1) / robot.safety_factor = 980 / 98"), "{e}");

    // The safety factor divides each cable's rating.
    let s = table1(&["robot.tension_min=40", "robot.tension_max=[5000, 5000, 3000, 3000]", "robot.safety_factor=2"]);
    assert_eq!(s.robot.cable_max(), [2500.0, 2500.0, 1500.0, 1500.0]);
    assert_eq!(s.robot.cable_rating(), [5000.0, 5000.0, 3000.0, 3000.0]);
    assert_eq!(s.robot.describe_tensions(), "t = [40, 2500/2500/1500/1500] N (5000/5000/3000/3000 N winches / safety factor 2)");
    // Echoed as configured, and read back to the same scenario.
    let text = s.config().to_toml();
    assert!(text.contains("tension_max = [5000.0, 5000.0, 3000.0, 3000.0]") && text.contains("tension_min = 40.0"), "{text}");
    assert_eq!(load(Source::Text { name: "echo", text: &text }, &[]).unwrap(), s);
    // The f32 shader takes one range: per-cable rigs go to the CPU.
    assert!(cablespace::backend::gpu::f32_range_problem(&s).is_some_and(|w| w.contains("per-cable")));
    assert!(cablespace::backend::gpu::f32_range_problem(&table1(&[])).is_none());

    // The winch sizing holds each cable to its own limit.
    let s = table1(&["grid.spacing=2", "robot.tension_max=[980, 980, 600, 980]"]);
    let eval = PoseEvaluator::new(&s.robot, &s.motion);
    let mut sized = 0;
    for n in 0..s.grid.len() {
        if let Some((t, cable)) = eval.winch(s.grid.position(n), true, &[]) {
            assert!(t <= s.robot.cable_max()[cable] * (1.0 + 1e-9), "cable {} at {t} N", cable + 1);
            sized += 1;
        }
    }
    assert!(sized > 1000, "{sized}");
}
