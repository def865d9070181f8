//! The robot in a figure's title.

use crate::config::Scenario;
use crate::scenario::Rig;

/// The rig, mass, tension limits, acceleration and grid spacing.
pub(crate) fn robot_title(s: &Scenario) -> String {
    let rig = s.rig.short_description();
    format!(
        "{rig}, m = {} kg, t ∈ [{}, {}] N, a = {} m/s², grid {} m",
        s.robot.mass, s.robot.tension_min, s.robot.tension_max, s.motion.acceleration, s.grid.spacing
    )
}

/// As [`robot_title`] without the mast height (which a sweep varies) and
/// the grid.
pub(crate) fn title_without_height(s: &Scenario) -> String {
    let rig = match s.rig {
        Rig::Square { mast_spacing, .. } => mast_spacing.describe(),
        Rig::Pulleys(_) => "custom rig".to_string(),
    };
    format!(
        "{rig}, m = {} kg, t ∈ [{}, {}] N, a = {} m/s²",
        s.robot.mass,
        s.robot.tension_min,
        s.robot.tension_max,
        s.motion.acceleration
    )
}
