//! The safety factor on the winches: cables are held to t_max / SF.
//! Checked against a brute-force search over the tension distributions of
//! each pose (not the facet test the workspace uses), and against the
//! same rig configured with the working limit directly.

use cablespace::config::{Override, Source, load};
use cablespace::physics::PoseEvaluator;
use glam::{DMat3, DVec3};

fn table1(overrides: &[&str]) -> cablespace::config::Scenario {
    let o: Vec<Override> = overrides.iter().map(|s| s.parse().unwrap()).collect();
    load(Source::Default, &o).unwrap()
}

/// Whether some tensions t with J·t = (0, 0, m·g) (hovering) lie in
/// [t_min, t_max]: the tensions are t_p + λ·n (t_p the least-squares
/// solution, n J's null vector); scan λ over every value that can matter,
/// in steps of 1e-4 of that range, and say how close a call it was (the
/// width of the feasible λ interval found, in steps; 0 when none).
fn hovers(robot: &cablespace::geometry::Robot, x: DVec3, t_min: f64, t_max: f64) -> (bool, f64) {
    let u: Vec<DVec3> = robot.pulleys.iter().map(|b| (*b - x).normalize()).collect();
    let f = DVec3::new(0.0, 0.0, robot.mass * robot.gravity);
    // J Jᵀ (3×3) and t_p = Jᵀ (J Jᵀ)⁻¹ f.
    let jjt = u.iter().fold(DMat3::ZERO, |m, ui| m + DMat3::from_cols(*ui * ui.x, *ui * ui.y, *ui * ui.z));
    let y = jjt.inverse() * f;
    let tp: Vec<f64> = u.iter().map(|ui| ui.dot(y)).collect();
    // The null vector: n_i = (−1)^i det(J without column i).
    let det = |a: DVec3, b: DVec3, c: DVec3| DMat3::from_cols(a, b, c).determinant();
    let n = [det(u[1], u[2], u[3]), -det(u[0], u[2], u[3]), det(u[0], u[1], u[3]), -det(u[0], u[1], u[2])];
    let scale = n.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if scale < 1e-12 {
        return (false, 0.0);
    }
    let n: Vec<f64> = n.iter().map(|v| v / scale).collect();
    let reach = 4.0 * (t_max + tp.iter().fold(0.0f64, |m, v| m.max(v.abs())));
    let steps = 20_000;
    let feasible = |l: f64| (0..4).all(|i| (t_min..=t_max).contains(&(tp[i] + l * n[i])));
    let inside = (0..=steps).filter(|&k| feasible(-reach + 2.0 * reach * k as f64 / steps as f64)).count();
    (inside > 0, inside as f64)
}

#[test]
fn the_workspace_holds_the_cables_to_the_rating_over_the_factor() {
    let mut state = 0x9e3779b97f4a7c15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % 1_000_000) as f64 / 1_000_000.0
    };
    let (mut agree, mut close, mut changed) = (0, 0, 0);
    for sf in [1.0, 1.5, 2.0, 3.0] {
        let s = table1(&[&format!("robot.safety_factor={sf}")]);
        assert_eq!(s.robot.tension_max, 980.0 / sf);
        let plain = table1(&[]);
        let eval = PoseEvaluator::new(&s.robot, &s.motion);
        let eval_plain = PoseEvaluator::new(&plain.robot, &plain.motion);
        for _ in 0..400 {
            let x = DVec3::new(-24.0 + 48.0 * next(), -24.0 + 48.0 * next(), 14.0 * next());
            let by_facets = eval.mask(x) & 1 == 1;
            let (brute, width) = hovers(&s.robot, x, 10.0, 980.0 / sf);
            changed += (by_facets != (eval_plain.mask(x) & 1 == 1)) as usize;
            // A feasible λ interval narrower than a few scan steps is a call
            // the scan cannot make: the margin band.
            if brute == by_facets {
                agree += 1;
            } else {
                assert!(width <= 3.0 || !brute, "SF {sf} at {x}: facets say {by_facets}, the scan found {width} steps");
                close += 1;
            }
        }
    }
    assert!(close <= 8, "{close} poses in the band");
    assert!(agree >= 1590, "{agree} of 1600 agree");
    assert!(changed > 50, "the factor must matter: {changed} poses change");
}

#[test]
fn a_factor_on_a_doubled_rating_is_the_plain_rig_bit_for_bit() {
    let a = table1(&["grid.spacing=1"]);
    let b = table1(&["grid.spacing=1", "robot.tension_max=1960", "robot.safety_factor=2"]);
    assert_eq!(a.robot.tension_max, b.robot.tension_max);
    let va = cablespace::backend::cpu::evaluate(&a, &cablespace::progress::Silent).unwrap();
    let vb = cablespace::backend::cpu::evaluate(&b, &cablespace::progress::Silent).unwrap();
    assert_eq!(va.data, vb.data);
    // Echoed as configured, and read back to the same scenario.
    let text = b.config().to_toml();
    assert!(text.contains("tension_max = 1960.0") && text.contains("safety_factor = 2.0"), "{text}");
    assert_eq!(load(Source::Text { name: "echo", text: &text }, &[]).unwrap(), b);
    // A factor that leaves no room above t_min is refused, naming both keys.
    let e = load(Source::Default, &["robot.safety_factor=100".parse().unwrap()]).unwrap_err().to_string();
    assert!(e.contains("robot.tension_min") && e.contains("robot.safety_factor"), "{e}");
}
