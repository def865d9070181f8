//! The wind load (docs/model.md, "Wind"): a horizontal force of magnitude
//! F_w = ½·ρ·v²·C_dA in any horizontal direction, acting together with every
//! load case.
//!
//! With wind the required force of a case is the set f + D, D the
//! horizontal disc of radius F_w, and a pose holds the case iff f + D ⊂ Z.
//! Along a facet slab with normal q the disc adds F_w·‖(q_x, q_y)‖ to the
//! extremes of qᵀf (its support function), so the test is the windless slab
//! test with every half-width shrunk by that amount: f ∈ Z ⊖ D, the erosion
//! of the zonotope by the disc ([`crate::physics::zonotope::FacetSlab::eroded`]),
//! exactly. A scenario without wind (no `[wind]`, speed 0 or drag area 0)
//! carries none and runs today's code.

use serde::{Deserialize, Serialize};

use crate::config::{Invalid, num};

/// Air density at sea level and 15 °C, kg/m³ (the default).
pub const DEFAULT_AIR_DENSITY: f64 = 1.225;

/// Winch sizing under wind takes the largest minimum-2-norm tension over this
/// many wind directions, evenly spaced from +x (the tensions depend on the
/// wind's direction and are not convex in it, so no finite set of directions
/// bounds them exactly; see docs/model.md).
pub const WINCH_WIND_DIRECTIONS: usize = 72;

/// The `[wind]` section of a configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindSection {
    /// Wind speed v, m/s.
    pub speed: f64,
    /// Drag area C_d·A of the platform, m².
    pub drag_area: f64,
    /// Air density ρ, kg/m³ (default 1.225).
    #[serde(default = "default_density")]
    pub air_density: f64,
}

fn default_density() -> f64 {
    DEFAULT_AIR_DENSITY
}

/// A validated wind with a non-zero force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wind {
    /// v, m/s.
    pub speed_m_s: f64,
    /// C_d·A, m².
    pub drag_area_m2: f64,
    /// ρ, kg/m³.
    pub air_density_kg_m3: f64,
    /// F_w = ½·ρ·v²·C_dA, N (> 0).
    pub force_n: f64,
}

impl Wind {
    /// F_w = ½·ρ·v²·C_dA, N.
    pub fn force(speed: f64, drag_area: f64, air_density: f64) -> f64 {
        0.5 * air_density * speed * speed * drag_area
    }

    /// The configuration section this wind was read from.
    pub fn section(&self) -> WindSection {
        WindSection { speed: self.speed_m_s, drag_area: self.drag_area_m2, air_density: self.air_density_kg_m3 }
    }

    /// "wind 15 m/s, C_dA 0.5 m², ρ 1.225 kg/m³: 68.9 N in any horizontal direction".
    pub fn describe(&self) -> String {
        format!(
            "wind {} m/s, C_dA {} m², ρ {} kg/m³: F_w = {:.1} N in any horizontal direction",
            num(self.speed_m_s),
            num(self.drag_area_m2),
            num(self.air_density_kg_m3),
            self.force_n
        )
    }
}

/// The F_w of an optional wind, N (0 without).
pub fn force_of(wind: Option<Wind>) -> f64 {
    wind.map_or(0.0, |w| w.force_n)
}

/// The unit wind directions (cos θ, sin θ) of winch sizing,
/// θ = 2π·i/[`WINCH_WIND_DIRECTIONS`].
pub fn winch_directions() -> Vec<[f64; 2]> {
    (0..WINCH_WIND_DIRECTIONS)
        .map(|i| {
            let theta = std::f64::consts::TAU * i as f64 / WINCH_WIND_DIRECTIONS as f64;
            [theta.cos(), theta.sin()]
        })
        .collect()
}

impl WindSection {
    /// The typed wind: every value finite and not negative, each refusal
    /// naming its key; `None` when the force is 0 (speed or drag area 0),
    /// which is no wind at all. `force_cap` (N) bounds F_w, as t_max is
    /// bounded, so that the margins keep their precision.
    pub fn resolve(&self, force_cap: f64) -> Result<Option<Wind>, Invalid> {
        for (key, v) in [("wind.speed", self.speed), ("wind.drag_area", self.drag_area), ("wind.air_density", self.air_density)] {
            if !v.is_finite() {
                return Err(Invalid(format!("{key} = {v} is not a finite number")));
            }
            if v < 0.0 {
                return Err(Invalid(format!("{key} = {} must not be negative", num(v))));
            }
        }
        for (key, v, range, unit, covers) in [
            ("wind.speed", self.speed, (0.0, 100.0), "m/s", "0 to 100 m/s; a hurricane blows 70"),
            ("wind.drag_area", self.drag_area, (0.0, 1e3), "m²", "0 to 1000 m² of platform"),
            ("wind.air_density", self.air_density, (0.0, 10.0), "kg/m³", "air at sea level is 1.225"),
        ] {
            crate::config::validate::within_physical(key, v, range, unit, covers)?;
        }
        if self.air_density == 0.0 {
            return Err(Invalid("wind.air_density = 0 must be positive (air at sea level: 1.225 kg/m³)".into()));
        }
        let force = Wind::force(self.speed, self.drag_area, self.air_density);
        if !force.is_finite() || force > force_cap {
            return Err(Invalid(format!(
                "wind.speed = {} m/s with wind.drag_area = {} m² and wind.air_density = {} kg/m³ make a wind force of {} N, \
                 more than 10⁷× the load's force scale ({} N): the margins would lose their precision against it",
                num(self.speed),
                num(self.drag_area),
                num(self.air_density),
                num(force),
                num(force_cap / crate::config::MAX_TENSION_RATIO)
            )));
        }
        Ok((force > 0.0).then_some(Wind { speed_m_s: self.speed, drag_area_m2: self.drag_area, air_density_kg_m3: self.air_density, force_n: force }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_force_is_half_rho_v_squared_cda() {
        let w = WindSection { speed: 15.0, drag_area: 0.5, air_density: DEFAULT_AIR_DENSITY }.resolve(1e9).unwrap().unwrap();
        assert!((w.force_n - 68.90625).abs() < 1e-12, "{}", w.force_n);
        assert_eq!(WindSection { speed: 0.0, drag_area: 0.5, air_density: 1.2 }.resolve(1e9).unwrap(), None);
        assert_eq!(WindSection { speed: 10.0, drag_area: 0.0, air_density: 1.2 }.resolve(1e9).unwrap(), None);
        for (s, key) in [
            (WindSection { speed: -1.0, drag_area: 0.5, air_density: 1.2 }, "wind.speed"),
            (WindSection { speed: f64::NAN, drag_area: 0.5, air_density: 1.2 }, "wind.speed"),
            (WindSection { speed: 1.0, drag_area: -0.5, air_density: 1.2 }, "wind.drag_area"),
            (WindSection { speed: 1.0, drag_area: 0.5, air_density: f64::INFINITY }, "wind.air_density"),
            (WindSection { speed: 1.0, drag_area: 0.5, air_density: 0.0 }, "wind.air_density"),
            (WindSection { speed: 1e200, drag_area: 0.5, air_density: 1.2 }, "wind.speed"),
        ] {
            let e = s.resolve(1e9).unwrap_err().0;
            assert!(e.contains(key), "{s:?}: {e}");
        }
        assert_eq!(winch_directions().len(), WINCH_WIND_DIRECTIONS);
    }
}
