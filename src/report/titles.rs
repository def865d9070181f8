//! The robot in a figure's title.

use crate::config::Scenario;
use crate::scenario::Rig;

/// "Venue: " when the site has a name.
fn venue(s: &Scenario) -> String {
    s.site.name.as_ref().map_or(String::new(), |n| format!("{n}: "))
}

/// The rig, mass, tension limits, acceleration and grid spacing.
pub(crate) fn robot_title(s: &Scenario) -> String {
    let rig = format!("{}{}", venue(s), s.rig.short_description());
    format!("{rig}, m = {} kg, {}{}, a = {} m/s²{}, grid {} m", s.robot.mass, tensions(s), cables(s), s.motion.acceleration, wind(s), s.grid.spacing)
}

/// ", cables 0.05 kg/m (sagging)" for heavy cables, else nothing.
fn cables(s: &Scenario) -> String {
    if s.robot.model().is_heavy() { format!(", {}", s.robot.cable.describe()) } else { String::new() }
}

/// ", wind 15 m/s (F_w = 82.7 N)" when a wind blows, else nothing.
fn wind(s: &Scenario) -> String {
    s.motion.wind.map_or(String::new(), |w| format!(", wind {} m/s (F_w = {:.1} N)", w.speed_m_s, w.force_n))
}

/// "t ∈ [10, 980] N", with the winches' rating when a safety factor
/// applies; per-cable limits that differ as "t ∈ [40, 5000/5000/3000/3000] N".
fn tensions(s: &Scenario) -> String {
    s.robot.describe_tensions_with("t ∈")
}

/// As [`robot_title`] without the mast height (which a sweep varies) and
/// the grid. Explicit pulleys of unequal heights are swept by scaling
/// ([`Rig::with_mast_height`]), and the title says so.
pub(crate) fn title_without_height(s: &Scenario) -> String {
    let rig = match &s.rig {
        Rig::Square { mast_spacing, .. } => format!("{}{}", venue(s), mast_spacing.describe()),
        Rig::Pulleys(p) => {
            let unequal = p.iter().any(|q| (q.z - p[0].z).abs() > 1e-9);
            let how = if unequal { "masts scaled in proportion, the highest at H" } else { "masts of height H" };
            let count = if p.len() == 4 { String::new() } else { format!("{} ", p.len()) };
            format!("{}{count}pulleys over {}, {how}", venue(s), crate::scenario::pulley_span(p))
        }
    };
    format!("{rig}, m = {} kg, {}{}, a = {} m/s²{}", s.robot.mass, tensions(s), cables(s), s.motion.acceleration, wind(s))
}
