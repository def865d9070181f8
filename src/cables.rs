//! The cable model (docs/model.md, "Sagging cables"): massless straight
//! cables (the paper's), or heavy ones that hang in a catenary.
//!
//! `[cables] linear_density = ρ` (kg/m) gives each cable the weight
//! w = ρ·g per metre. Density 0, or no `[cables]` section, is the straight
//! massless cable, computed by the straight-cable code with its numbers bit
//! for bit.

use serde::{Deserialize, Serialize};

use crate::config::{Invalid, num};

/// The `[cables]` section of a configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CablesSection {
    /// Mass per metre of cable ρ, kg/m (default 0: massless).
    #[serde(default)]
    pub linear_density: f64,
    /// Axial stiffness EA, N (the elastic catenary); not supported yet.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axial_stiffness: Option<f64>,
}

/// The cables as the physics takes them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CableModel {
    /// ρ, kg/m; 0: straight massless cables.
    pub linear_density: f64,
}

impl CableModel {
    /// Straight massless cables (the paper's model).
    pub const STRAIGHT: CableModel = CableModel { linear_density: 0.0 };

    /// Do the cables have weight (and so sag)?
    pub fn sags(&self) -> bool {
        self.linear_density > 0.0
    }

    /// Weight per metre w = ρ·g, N/m.
    pub fn weight(&self, gravity: f64) -> f64 {
        self.linear_density * gravity
    }

    /// The section that gives this model, for the configuration echo (none
    /// for straight cables).
    pub fn section(&self) -> Option<CablesSection> {
        self.sags().then_some(CablesSection { linear_density: self.linear_density, axial_stiffness: None })
    }

    /// One line for titles and summaries.
    pub fn describe(&self) -> String {
        if self.sags() { format!("cables {} kg/m (sagging)", num(self.linear_density)) } else { "straight massless cables".into() }
    }
}

impl CablesSection {
    /// Validate into the model.
    pub fn resolve(&self) -> Result<CableModel, Invalid> {
        let rho = self.linear_density;
        if !rho.is_finite() || rho < 0.0 {
            return Err(Invalid(format!("cables.linear_density = {} must be a finite number ≥ 0 (kg of cable per metre)", num(rho))));
        }
        if rho > 1e3 {
            return Err(Invalid(format!("cables.linear_density = {} kg/m is beyond any cable (a steel bar of 0.4 m diameter weighs 1000 kg/m)", num(rho))));
        }
        if let Some(ea) = self.axial_stiffness {
            if !ea.is_finite() || ea <= 0.0 {
                return Err(Invalid(format!("cables.axial_stiffness = {} must be a finite number > 0 (EA, N)", num(ea))));
            }
            return Err(Invalid(
                "cables.axial_stiffness (the elastic catenary) is not supported yet: cablespace models inextensible cables; leave it out".into(),
            ));
        }
        Ok(CableModel { linear_density: rho })
    }
}
