//! The scenario every command runs on: the single source of truth for the
//! rig, the platform, the motion requirement and the grid, validated once.
//!
//! Nothing downstream reads or edits the configuration file's text or its
//! raw sections: a changed scenario (another mast height, a ground grid,
//! more accelerations) comes from a method here, which re-validates it as a
//! whole, and the configuration echoed into `summary.json` is derived from
//! the scenario ([`Scenario::config`]).

use glam::DVec3;

use crate::config::{Config, GridSection, MastSpacing, MotionSection, RobotSection, SiteSection};
use crate::error::{Error, Result};
use crate::geometry::{Grid, Motion, Robot};
use crate::site::Site;

/// How the pulleys were given.
#[derive(Debug, Clone, PartialEq)]
pub enum Rig {
    /// Masts of one height on a square (the paper's: pulleys at
    /// (±B/2, ±B/2, H)) or a rectangle (±width/2, ±depth/2, H), centred on
    /// `centre` (x, y) in the site's coordinates.
    Square { mast_height: f64, mast_spacing: MastSpacing, centre: [f64; 2] },
    /// Pulley exit points, m: one per cable (3 to 16).
    Pulleys(Vec<DVec3>),
}

impl Rig {
    /// The rig with masts of height `h`: a square rig gets H = h; explicit
    /// pulleys have every z scaled by h / (the highest pulley's z), so the
    /// masts keep their ratios and the highest stands at h.
    pub fn with_mast_height(&self, h: f64) -> Result<Rig> {
        let top = self.mast_height();
        if let Rig::Pulleys(_) = self
            && top.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        {
            return Err(Error::ConfigInvalid {
                origin: format!("mast height {h} m"),
                message: format!("the highest pulley is at z = {top} m: scaling the masts needs pulleys above the ground"),
            });
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::ConfigInvalid { origin: format!("mast height {h} m"), message: format!("mast_height = {h} must be positive") });
        }
        Ok(match self {
            Rig::Square { mast_spacing, centre, .. } => Rig::Square { mast_height: h, mast_spacing: *mast_spacing, centre: *centre },
            Rig::Pulleys(p) => Rig::Pulleys(p.iter().map(|b| DVec3::new(b.x, b.y, b.z * h / top)).collect()),
        })
    }

    /// H of a square rig, else the highest pulley's z.
    pub fn mast_height(&self) -> f64 {
        match self {
            Rig::Square { mast_height, .. } => *mast_height,
            Rig::Pulleys(p) => p.iter().map(|b| b.z).fold(f64::NEG_INFINITY, f64::max),
        }
    }

    /// One line: the square rig's H and B, or "custom rig".
    pub fn short_description(&self) -> String {
        match self {
            Rig::Square { mast_height, mast_spacing, .. } => format!("H = {mast_height} m, {}", mast_spacing.describe()),
            Rig::Pulleys(p) if p.len() == 4 => format!("{}, masts {}", pulley_span(p), mast_range(p)),
            Rig::Pulleys(p) => format!("{} cables, {}, masts {}", p.len(), pulley_span(p), mast_range(p)),
        }
    }
}

/// "110 × 70 m": the extent of the pulleys in x and y.
pub fn pulley_span(p: &[DVec3]) -> String {
    let (lo, hi) = p.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), q| (a.min(*q), b.max(*q)));
    format!("{} × {} m", round_cm(hi.x - lo.x), round_cm(hi.y - lo.y))
}

/// "28–31 m", or "25 m" when the pulleys are at one height.
pub fn mast_range(p: &[DVec3]) -> String {
    let lo = p.iter().map(|q| q.z).fold(f64::INFINITY, f64::min);
    let hi = p.iter().map(|q| q.z).fold(f64::NEG_INFINITY, f64::max);
    if hi - lo < 5e-3 { format!("{} m", round_cm(hi)) } else { format!("{}–{} m", round_cm(lo), round_cm(hi)) }
}

fn round_cm(v: f64) -> f64 {
    (v * 100.0).round() / 100.0 + 0.0
}

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// How the pulleys of [`Self::robot`] were given.
    pub rig: Rig,
    pub robot: Robot,
    pub motion: Motion,
    pub grid: Grid,
    /// The grid as configured (spacing; bounds, or the defaults that follow
    /// the pulleys): what a changed rig re-resolves.
    pub grid_spec: GridSection,
    /// The pitch, stands and working heights around the rig.
    pub site: Site,
    /// The site as configured, for the configuration echo.
    pub site_spec: SiteSection,
}

/// A tension limit as the configuration gives it: one number, or the
/// cables' values where they differ.
fn echo_limit(scalar: f64, cables: Option<Vec<f64>>) -> crate::config::TensionLimit {
    match cables {
        Some(v) if v.iter().any(|x| *x != v[0]) => crate::config::TensionLimit::PerCable(v),
        Some(v) => crate::config::TensionLimit::All(v[0]),
        None => crate::config::TensionLimit::All(scalar),
    }
}

impl Scenario {
    /// The effective configuration this scenario was validated from (file
    /// plus overrides plus any change made through the methods here), for
    /// `summary.json`, `cablespace config` and a study's variant hash.
    pub fn config(&self) -> Config {
        let r = &self.robot;
        let (mast_height, mast_spacing, centre, pulleys) = match &self.rig {
            Rig::Square { mast_height, mast_spacing, centre } => (Some(*mast_height), Some(*mast_spacing), (*centre != [0.0, 0.0]).then_some(*centre), None),
            Rig::Pulleys(p) => (None, None, None, Some(p.iter().map(|b| b.to_array()).collect())),
        };
        Config {
            robot: RobotSection {
                mast_height,
                mast_spacing,
                centre,
                pulleys,
                mass: r.mass,
                gravity: r.gravity,
                tension_min: echo_limit(r.tension_min, r.cable_limits.as_ref().map(|c| c.min.clone())),
                tension_max: echo_limit(r.winch_rating, r.cable_limits.as_ref().map(|c| c.rating.clone())),
                safety_factor: (r.safety_factor != 1.0).then_some(r.safety_factor),
                external_force: r.external_force.to_array(),
            },
            motion: MotionSection {
                acceleration: self.motion.acceleration,
                acceleration_box: self.motion.set.half_box.map(|b| b.to_array()),
                acceleration_list: self.motion.set.listed.iter().map(|a| a.to_array()).collect(),
            },
            grid: self.grid_spec.clone(),
            site: self.site_spec.clone(),
            wind: self.motion.wind.map(|w| w.section()),
            cables: r.cable.section(),
        }
    }

    /// The scenario with `change` applied to its configuration, validated
    /// again as a whole (so the robot, the motion and the grid agree).
    fn changed(&self, what: &str, change: impl FnOnce(&mut Config)) -> Result<Scenario> {
        let mut config = self.config();
        change(&mut config);
        config.validate().map_err(|message| Error::ConfigInvalid { origin: what.to_string(), message: message.0 })
    }

    /// Cables of linear density `rho`, kg/m (0: straight massless cables).
    pub fn with_cable_density(&self, rho: f64) -> Result<Scenario> {
        self.changed(&format!("the rig with cables of {rho} kg/m"), |c| {
            c.cables = (rho != 0.0).then_some(crate::cables::CablesSection { linear_density: rho, axial_stiffness: None });
        })
    }

    /// Masts of height `h` ([`Rig::with_mast_height`]); the grid bounds
    /// follow the new pulleys where they were not given.
    pub fn with_mast_height(&self, h: f64) -> Result<Scenario> {
        let rig = self.rig.with_mast_height(h)?;
        self.changed(&format!("the rig at mast height H = {h} m"), |c| match rig {
            Rig::Square { mast_height, .. } => c.robot.mast_height = Some(mast_height),
            Rig::Pulleys(p) => c.robot.pulleys = Some(p.iter().map(|b| b.to_array()).collect()),
        })
    }

    /// The same rig on a 2-D grid at z = 0 over the pulley box, at `spacing`.
    pub fn with_ground_grid(&self, spacing: f64) -> Result<Scenario> {
        self.changed("ground footprint", |c| c.grid = GridSection { spacing, x: None, y: None, z: Some([0.0, 0.0]) })
    }

    /// The same rig on a 2-D grid at height `z` over the pulley box, at
    /// `spacing` (a horizontal section; `z = 0` is [`Self::with_ground_grid`]).
    pub fn with_plane_grid(&self, z: f64, spacing: f64) -> Result<Scenario> {
        self.changed(&format!("horizontal section at z = {z} m"), |c| c.grid = GridSection { spacing, x: None, y: None, z: Some([z, z]) })
    }

    /// The same scenario with motion.acceleration = `a`.
    pub fn with_acceleration(&self, a: f64) -> Result<Scenario> {
        self.changed(&format!("acceleration {a} m/s²"), |c| c.motion.acceleration = a)
    }

    /// The same scenario with `extra` appended to the listed accelerations
    /// of its set.
    pub fn with_extra_accelerations(&self, extra: &[DVec3]) -> Result<Scenario> {
        self.changed("the acceleration set with a move's accelerations", |c| c.motion.acceleration_list.extend(extra.iter().map(|a| a.to_array())))
    }

    /// Whether this is the paper's Table 1 robot and motion on the default
    /// grid bounds (any spacing): where the paper's figures and numbers
    /// apply, and the only scenario whose outputs cite them.
    pub fn is_table1(&self) -> bool {
        let g = &self.grid_spec;
        let default_bounds = g.x.is_none() && g.y.is_none() && g.z.is_none();
        default_bounds
            && crate::config::load(crate::config::Source::Default, &[]).is_ok_and(|t| t.robot == self.robot && t.motion == self.motion)
    }

    /// " (paper Fig. …)" for Table 1, nothing for any other rig.
    pub fn paper(&self, figure: &str) -> String {
        if self.is_table1() { format!(" (paper {figure})") } else { String::new() }
    }

    /// The same scenario with no acceleration set (box or list).
    pub fn without_acceleration_set(&self) -> Scenario {
        let mut s = self.clone();
        s.motion.set = Default::default();
        s
    }
}

#[cfg(test)]
mod tests {
    use crate::config::{Source, load};

    #[test]
    fn only_table1_cites_the_paper() {
        let set = |s: &str| s.parse().unwrap();
        let t1 = load(Source::Default, &[]).unwrap();
        assert!(t1.is_table1());
        assert_eq!(t1.paper("Fig. 6"), " (paper Fig. 6)");
        // Any spacing is still Table 1; another rig, load or bounds are not.
        assert!(load(Source::Default, &[set("grid.spacing=0.25")]).unwrap().is_table1());
        for other in ["robot.mass=40", "robot.mast_height=25", "motion.acceleration=3", "grid.z=[0, 10]"] {
            let s = load(Source::Default, &[set(other)]).unwrap();
            assert!(!s.is_table1(), "{other}");
            assert_eq!(s.paper("Fig. 6"), "", "{other}");
        }
    }
}
