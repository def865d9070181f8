//! The rig parameters `design` varies: their keys, units, ranges and how a
//! value is put into a scenario.

use super::*;

/// A rig parameter `design` varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parameter {
    /// `robot.mast_height`: the lowest H, m.
    MastHeight,
    /// `robot.tension_max`: the smallest t_max, N.
    TensionMax,
    /// `robot.mass`: the largest platform mass (payload), kg.
    Mass,
    /// `robot.tension_min`: the largest least tension (the cables' pretension
    /// or slack limit), N.
    TensionMin,
    /// `motion.acceleration`: the largest acceleration of the axis cases, m/s².
    Acceleration,
}

impl Parameter {
    pub const ALL: [Parameter; 5] = [Parameter::MastHeight, Parameter::TensionMax, Parameter::Mass, Parameter::TensionMin, Parameter::Acceleration];

    /// The configuration key.
    pub fn key(self) -> &'static str {
        match self {
            Parameter::MastHeight => "robot.mast_height",
            Parameter::TensionMax => "robot.tension_max",
            Parameter::Mass => "robot.mass",
            Parameter::TensionMin => "robot.tension_min",
            Parameter::Acceleration => "motion.acceleration",
        }
    }

    pub fn unit(self) -> &'static str {
        match self {
            Parameter::MastHeight => "m",
            Parameter::TensionMax => "N",
            Parameter::Mass => "kg",
            Parameter::TensionMin => "N",
            Parameter::Acceleration => "m/s²",
        }
    }

    /// The default tolerance: 1 cm, 1 N, 0.1 kg, 0.01 m/s².
    pub fn default_tolerance(self) -> f64 {
        match self {
            Parameter::MastHeight => 0.01,
            Parameter::TensionMax | Parameter::TensionMin => 1.0,
            Parameter::Mass => 0.1,
            Parameter::Acceleration => 0.01,
        }
    }

    /// Whether the answer is the largest value (mass, t_min, acceleration)
    /// rather than the smallest (mast height, t_max).
    pub fn largest(self) -> bool {
        matches!(self, Parameter::Mass | Parameter::TensionMin | Parameter::Acceleration)
    }

    /// "lowest", "smallest" or "largest".
    pub fn superlative(self) -> &'static str {
        match self {
            Parameter::MastHeight => "lowest",
            Parameter::TensionMax => "smallest",
            Parameter::Mass | Parameter::TensionMin | Parameter::Acceleration => "largest",
        }
    }

    /// The parameter's value in a scenario.
    pub fn value_in(self, s: &Scenario) -> f64 {
        match self {
            Parameter::MastHeight => s.rig.mast_height(),
            // The rating, as configured (the working limit is it / safety factor).
            Parameter::TensionMax => s.robot.winch_rating,
            Parameter::Mass => s.robot.mass,
            Parameter::TensionMin => s.robot.tension_min,
            Parameter::Acceleration => s.motion.acceleration,
        }
    }

    /// The scenario with this parameter at `v`, validated again as a whole.
    pub fn scenario_at(self, base: &Scenario, v: f64) -> Result<Scenario> {
        let invalid = |message: String| Error::ConfigInvalid { origin: format!("{} = {v} {}", self.key(), self.unit()), message };
        match self {
            Parameter::MastHeight => base.with_mast_height(v),
            _ => {
                let mut c = base.config();
                // One value is searched for all cables: a rig that gives
                // each cable its own limit (of the one varied) is refused.
                let per_cable = match self {
                    Parameter::TensionMax => base.robot.cable_limits.is_some(),
                    Parameter::TensionMin => c.robot.tension_min.scalar().is_none(),
                    _ => false,
                };
                if per_cable {
                    let name = if self == Parameter::TensionMax { "t_max" } else { "t_min" };
                    return Err(Error::Range(format!(
                        "--vary {} searches one {name} for all cables, and this rig gives each cable its own ({}): give one {} to search, or scale the per-cable values yourself",
                        self.key(),
                        base.robot.describe_tensions_with("t ∈"),
                        self.key()
                    )));
                }
                match self {
                    Parameter::TensionMax => c.robot.tension_max = v.into(),
                    Parameter::TensionMin => c.robot.tension_min = v.into(),
                    Parameter::Acceleration => c.motion.acceleration = v,
                    _ => c.robot.mass = v,
                }
                c.validate().map_err(|e| invalid(e.0))
            }
        }
    }
}

impl std::str::FromStr for Parameter {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Parameter::ALL.into_iter().find(|p| p.key() == s).ok_or_else(|| {
            format!("`{s}` cannot be varied: use one of {}", Parameter::ALL.map(|p| p.key()).join(", "))
        })
    }
}
