//! The rig model: which physics decides a pose, from the cable count and the
//! cable model together, and which outputs each model computes. Decided once,
//! when the scenario is validated ([`RigModel::classify`]); the plan, the
//! commands and the reports match on it.

use serde::Serialize;

use crate::cables::CableModel;

/// The physics a rig's poses are decided by (docs/model.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RigModel {
    /// Four straight massless cables, the paper's model: the λ interval
    /// (eqs. 5–6) on lanes, the zonotope for margins and wind.
    FourStraight,
    /// 3 or 5–16 straight massless cables: the zonotope's facet slabs of m
    /// generators ([`super::many_cables`]).
    ManyStraight,
    /// Four heavy cables hanging in catenaries ([`super::sagging`]).
    FourHeavy,
}

/// An output or a load beyond the seven cases' bitmask that a model may not
/// compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feature {
    /// The capacity margin map (`margin.npy`).
    Margin,
    /// The isotropic dynamic workspace.
    Isotropic,
    /// The capability map (a_max per direction, limit codes).
    Capability,
    /// Wind on the platform.
    Wind,
    /// An acceleration set beyond the six axis cases.
    AccelerationSet,
}

impl Feature {
    pub const ALL: [Feature; 5] = [Feature::Margin, Feature::Isotropic, Feature::Capability, Feature::Wind, Feature::AccelerationSet];

    /// What the feature is, as a user reads it.
    pub fn describe(self) -> &'static str {
        match self {
            Feature::Margin => "the capacity margin",
            Feature::Isotropic => "the isotropic workspace",
            Feature::Capability => "the capability map",
            Feature::Wind => "[wind]",
            Feature::AccelerationSet => "motion.acceleration_box / acceleration_list",
        }
    }
}

impl RigModel {
    /// The model of `cables` cables of `cable`, or why none is: heavy
    /// cables are modelled on four-cable rigs.
    pub fn classify(cables: usize, cable: CableModel) -> Result<RigModel, String> {
        match (cables, cable.sags()) {
            (4, false) => Ok(RigModel::FourStraight),
            (_, false) => Ok(RigModel::ManyStraight),
            (m, true) if Self::carries_heavy_cables(m) => Ok(RigModel::FourHeavy),
            (m, true) => Err(format!(
                "cables.linear_density > 0 (sagging cables) is modelled for four-cable rigs; this rig has {m} pulleys (drop [cables] to run it with straight cables)"
            )),
        }
    }

    /// Whether a rig of `cables` cables can have heavy ones (four).
    pub fn carries_heavy_cables(cables: usize) -> bool {
        cables == 4
    }

    /// Whether the cables have weight and hang in catenaries.
    pub fn is_heavy(self) -> bool {
        matches!(self, RigModel::FourHeavy)
    }

    /// Whether the four-cable straight kernels (λ interval, eq. 6) apply.
    pub fn is_four_straight(self) -> bool {
        matches!(self, RigModel::FourStraight)
    }

    /// Why this model does not compute `feature`, or `None` where it does:
    /// the one place that says which outputs and loads each model supports.
    pub fn refusal(self, feature: Feature) -> Option<&'static str> {
        match (self, feature) {
            (RigModel::FourStraight | RigModel::ManyStraight, _) => None,
            (RigModel::FourHeavy, Feature::Margin | Feature::Isotropic | Feature::Capability) => Some(
                "those maps need the cables' available forces to be a zonotope, and heavy cables make that set curved and non-convex \
                 (docs/model.md, \"Sagging cables\"); the static, axis-case and dynamic workspaces and winch sizing can be computed",
            ),
            (RigModel::FourHeavy, Feature::Wind) => Some(
                "the wind's disc of forces is certified by eroding a convex force set, and heavy cables make the set of forces they can hold non-convex; drop one of the two",
            ),
            (RigModel::FourHeavy, Feature::AccelerationSet) => Some(
                "a set is certified at its hull's vertices only when the set of forces the cables can hold is convex, which heavy cables break; use the six axis cases",
            ),
        }
    }

    /// Everything this model does not compute, from [`Self::refusal`]: the
    /// features refused for one reason named together, then that reason
    /// ("the capacity margin, the isotropic workspace, the capability map:
    /// those maps need …. [wind]: …"); `None` where it computes all.
    pub fn not_computed(self) -> Option<String> {
        let mut groups: Vec<(Vec<&str>, &str)> = Vec::new();
        for f in Feature::ALL {
            let Some(why) = self.refusal(f) else { continue };
            match groups.iter_mut().find(|(_, w)| *w == why) {
                Some((names, _)) => names.push(f.describe()),
                None => groups.push((vec![f.describe()], why)),
            }
        }
        (!groups.is_empty()).then(|| groups.iter().map(|(names, why)| format!("{}: {why}", names.join(", "))).collect::<Vec<_>>().join(". "))
    }

    /// The grid spacing `coverage` and studies use when none is given, m:
    /// heavy-cable poses cost more, so their default grid is coarser.
    pub fn default_coverage_spacing(self) -> f64 {
        if self.is_heavy() { 0.5 } else { 0.1 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cable_count_and_weight_pick_the_model() {
        let heavy = CableModel { linear_density: 0.05 };
        assert_eq!(RigModel::classify(4, CableModel::STRAIGHT), Ok(RigModel::FourStraight));
        assert_eq!(RigModel::classify(3, CableModel::STRAIGHT), Ok(RigModel::ManyStraight));
        assert_eq!(RigModel::classify(8, CableModel::STRAIGHT), Ok(RigModel::ManyStraight));
        assert_eq!(RigModel::classify(4, heavy), Ok(RigModel::FourHeavy));
        assert!(RigModel::classify(6, heavy).unwrap_err().contains("6 pulleys"));
    }

    #[test]
    fn not_computed_names_each_refused_feature_once() {
        assert_eq!(RigModel::FourStraight.not_computed(), None);
        let text = RigModel::FourHeavy.not_computed().expect("heavy cables refuse some outputs");
        for f in Feature::ALL {
            assert_eq!(text.matches(f.describe()).count(), 1, "{f:?} in {text}");
            assert!(text.contains(RigModel::FourHeavy.refusal(f).unwrap()), "{f:?}'s reason in {text}");
        }
    }

    #[test]
    fn only_heavy_cables_refuse_features() {
        for f in [Feature::Margin, Feature::Isotropic, Feature::Capability, Feature::Wind, Feature::AccelerationSet] {
            assert_eq!(RigModel::FourStraight.refusal(f), None);
            assert_eq!(RigModel::ManyStraight.refusal(f), None);
            assert!(RigModel::FourHeavy.refusal(f).is_some());
        }
    }
}
