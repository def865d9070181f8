//! The platform's equation of motion (eq. 4).

use glam::DVec3;

use crate::geometry::Robot;

/// Eq. (4): m Ẍ = J t + W_g + W_e, so the cables must supply
/// f = m Ẍ − W_g − W_e for platform acceleration Ẍ (m/s²), in N, with
/// W_g = (0, 0, −m g).
#[inline(always)]
pub fn point_mass_force(mass: f64, gravity: f64, acceleration: DVec3, external: DVec3) -> DVec3 {
    acceleration * mass - DVec3::new(0.0, 0.0, -mass * gravity) - external
}

/// Eq. (4) for `robot` ([`point_mass_force`]).
#[inline(always)]
pub fn required_force(robot: &Robot, acceleration: DVec3) -> DVec3 {
    point_mass_force(robot.mass, robot.gravity, acceleration, robot.external_force)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hovering_needs_the_weight() {
        let robot = Robot::table1();
        assert_eq!(required_force(&robot, DVec3::ZERO), DVec3::new(0.0, 0.0, 26.5 * 9.8));
        // Accelerating upward at g doubles it.
        assert!((required_force(&robot, DVec3::Z * 9.8).z - 2.0 * 26.5 * 9.8).abs() < 1e-12);
    }
}
