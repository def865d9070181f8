//! Validated robot geometry, motion limits and the evaluation grid.
//!
//! These are the types every backend consumes. They are built only through
//! [`crate::config`], which guarantees the invariants documented here.

use glam::DVec3;
use serde::Serialize;

/// A point-mass camera robot on m cables, 3 ≤ m ≤ 16 (docs/model.md, "The
/// robot"); four on a square or rectangular rig.
///
/// Invariants (checked by `config`): all values finite, `mass > 0`,
/// `gravity >= 0`, `0 <= tension_min < tension_max`, pulleys pairwise distinct.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Pulley exit points B_i, m. Cable i runs from the platform to
    /// `pulleys[i]`; one per cable.
    pub pulleys: Vec<DVec3>,
    /// Platform mass m, kg.
    pub mass: f64,
    /// Gravitational acceleration g, m/s², acting along −z.
    pub gravity: f64,
    /// Lower cable tension limit t_min, N (with per-cable limits, the
    /// smallest of them).
    pub tension_min: f64,
    /// Upper cable tension limit t_max, N (with per-cable limits, the
    /// largest of them).
    pub tension_max: f64,
    /// External force W_e on the platform, N.
    pub external_force: DVec3,
    /// The safety factor on the winches: `tension_max` is their rating
    /// divided by it (1: the rating itself).
    pub safety_factor: f64,
    /// The winches' rated tension, N, as configured (`tension_max` ×
    /// `safety_factor` up to rounding; with per-cable limits, the largest).
    pub winch_rating: f64,
    /// Per-cable limits (`robot.tension_min` / `tension_max` given as arrays,
    /// one value per pulley), `None` when one range holds for all cables. The scalar fields
    /// above are then their envelope; the physics takes these.
    pub cable_limits: Option<CableLimits>,
    /// The cables: straight and massless, or heavy and sagging.
    pub cable: crate::cables::CableModel,
}

/// Each cable's own tension range (cable i runs to pulley i), N: the
/// working limits (`max` = `rating` / safety factor) and the winch ratings
/// as configured.
#[derive(Debug, Clone, PartialEq)]
pub struct CableLimits {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    pub rating: Vec<f64>,
}

impl Robot {
    /// Pulleys of a square rig: masts of height `h` at the corners of a square
    /// of side `b` centred on the origin, ordered counter-clockwise from (+,+).
    pub fn square_pulleys(h: f64, b: f64) -> [DVec3; 4] {
        Robot::rectangle_pulleys(h, b, b)
    }

    /// Pulleys of a rectangular rig: masts of height `h` at the corners of a
    /// `w` × `d` rectangle (x × y) centred on the origin, in the square
    /// rig's order.
    pub fn rectangle_pulleys(h: f64, w: f64, d: f64) -> [DVec3; 4] {
        let (sx, sy) = (w / 2.0, d / 2.0);
        [
            DVec3::new(sx, sy, h),
            DVec3::new(-sx, sy, h),
            DVec3::new(-sx, -sy, h),
            DVec3::new(sx, -sy, h),
        ]
    }

    /// Axis-aligned bounding box of the pulleys (min, max).
    pub fn pulley_bounds(&self) -> (DVec3, DVec3) {
        let lo = self.pulleys.iter().fold(DVec3::INFINITY, |a, p| a.min(*p));
        let hi = self.pulleys.iter().fold(DVec3::NEG_INFINITY, |a, p| a.max(*p));
        (lo, hi)
    }

    /// The paper's Table 1 robot, for unit tests (the shipped default is
    /// `assets/table1.toml`).
    #[cfg(test)]
    pub(crate) fn table1() -> Robot {
        Robot {
            pulleys: Robot::square_pulleys(15.0, 50.0).to_vec(),
            mass: 26.5,
            gravity: 9.8,
            tension_min: 10.0,
            tension_max: 980.0,
            external_force: DVec3::ZERO,
            safety_factor: 1.0,
            winch_rating: 980.0,
            cable_limits: None,
            cable: crate::cables::CableModel::STRAIGHT,
        }
    }

    /// The number of cables m (one per pulley).
    pub fn cables(&self) -> usize {
        self.pulleys.len()
    }

    /// The physics that decides this rig's poses. Validation refuses the
    /// combinations no model covers ([`RigModel::classify`]).
    pub fn model(&self) -> crate::physics::RigModel {
        crate::physics::RigModel::classify(self.cables(), self.cable).expect("a validated robot has a model")
    }

    /// The four pulleys of a four-cable rig, as the four-cable physics takes
    /// them; `None` for any other cable count.
    pub fn four_pulleys(&self) -> Option<[DVec3; 4]> {
        self.pulleys.as_slice().try_into().ok()
    }

    /// Cable i's lower limit t_min,i, N.
    pub fn cable_min(&self) -> Vec<f64> {
        self.cable_limits.as_ref().map_or_else(|| vec![self.tension_min; self.cables()], |c| c.min.clone())
    }

    /// Cable i's upper (working) limit t_max,i, N.
    pub fn cable_max(&self) -> Vec<f64> {
        self.cable_limits.as_ref().map_or_else(|| vec![self.tension_max; self.cables()], |c| c.max.clone())
    }

    /// Cable i's winch rating, N.
    pub fn cable_rating(&self) -> Vec<f64> {
        self.cable_limits.as_ref().map_or_else(|| vec![self.winch_rating; self.cables()], |c| c.rating.clone())
    }

    /// The per-cable limits of a four-cable rig when they differ between
    /// cables; `None` when one range holds for all (an array of four equal
    /// numbers included), and the physics then runs the scalar code, bit
    /// for bit. (Rigs of other cable counts take [`Self::cable_min`] and
    /// [`Self::cable_max`] directly.)
    pub fn distinct_limits(&self) -> Option<([f64; 4], [f64; 4])> {
        let c = self.cable_limits.as_ref()?;
        let same = |v: &[f64]| v.iter().all(|x| *x == v[0]);
        let four = |v: &[f64]| <[f64; 4]>::try_from(v).ok();
        (!(same(&c.min) && same(&c.max))).then(|| four(&c.min).zip(four(&c.max))).flatten()
    }

    /// The force scale of the loads the cables hold, N: the static load
    /// m·g + ‖W_e‖, or m·a or t_min where larger. Tension limits are
    /// resolved against it: a t_max many orders above it would swamp the
    /// load in the arithmetic (see [`crate::config::MAX_TENSION_RATIO`]).
    pub fn force_scale(&self, acceleration: f64) -> f64 {
        let t_min = self.cable_min().into_iter().fold(self.tension_min, f64::max);
        (self.mass * self.gravity + self.external_force.length()).max(self.mass * acceleration).max(t_min)
    }

    /// "t = [10, 980] N", or with a safety factor "t = [10, 490] N (980 N
    /// winches / safety factor 2)".
    /// With per-cable limits that differ, each side that differs lists the
    /// cables' values: "t = [40, 5000/5000/3000/3000] N".
    pub fn describe_tensions(&self) -> String {
        self.describe_tensions_with("t =")
    }

    /// [`Self::describe_tensions`] with its lead ("t =", "t ∈").
    pub fn describe_tensions_with(&self, lead: &str) -> String {
        let t = format!("{lead} [{}, {}] N", per_cable(&self.cable_min()), per_cable(&self.cable_max()));
        if self.safety_factor == 1.0 { t } else { format!("{t} ({} N winches / safety factor {})", per_cable(&self.cable_rating()), self.safety_factor) }
    }

    /// Gravity wrench W_g = m·(0, 0, −g), N (eq. 4).
    pub fn gravity_force(&self) -> DVec3 {
        DVec3::new(0.0, 0.0, -self.mass * self.gravity)
    }
}

/// One number when all cables' are equal, else "a/b/c/d…"; to 0.01 N (a
/// limit divided by a safety factor of 1.5 is 4666.67 N, not
/// 4666.666666666667).
pub fn per_cable(v: &[f64]) -> String {
    let n = |x: f64| crate::config::num((x * 100.0).round() / 100.0);
    if v.iter().all(|x| *x == v[0]) { n(v[0]) } else { v.iter().map(|x| n(*x)).collect::<Vec<_>>().join("/") }
}

/// Motion requirements: the acceleration magnitude of the six inertial cases
/// (and of the isotropic workspace), and an optional acceleration set.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// a, m/s² (>= 0).
    pub acceleration: f64,
    /// Box and listed accelerations (empty unless configured).
    pub set: crate::load::AccelerationSet,
    /// The wind load acting with every case (`None`: no wind).
    pub wind: Option<crate::wind::Wind>,
}

impl Motion {
    /// The six axis cases at `acceleration`, no acceleration set.
    pub fn new(acceleration: f64) -> Self {
        Motion { acceleration, set: Default::default(), wind: None }
    }
}

/// A node grid: both ends of each axis included, uniform spacing.
///
/// Node (k, j, i) sits at `origin + (i, j, k) · spacing`; volumes are stored
/// with i fastest (C order, shape (nz, ny, nx)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Grid {
    pub nx: usize,
    pub ny: usize,
    pub nz: usize,
    /// Node spacing, m (the same on all three axes).
    #[serde(rename = "spacing_m")]
    pub spacing: f64,
    /// Position of node (0, 0, 0), m.
    #[serde(rename = "origin_m", serialize_with = "serialize_dvec3")]
    pub origin: DVec3,
}

impl Grid {
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nx * self.ny * self.nz
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Position of node (i, j, k), m.
    #[inline(always)]
    pub fn node(&self, i: usize, j: usize, k: usize) -> DVec3 {
        self.origin + DVec3::new(i as f64, j as f64, k as f64) * self.spacing
    }

    /// Linear index of node (i, j, k) in a C-order (nz, ny, nx) volume.
    #[inline]
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.ny + j) * self.nx + i
    }

    /// Node (i, j, k) of linear index `n` in a C-order (nz, ny, nx) volume:
    /// the inverse of [`Self::index`].
    #[inline]
    pub fn ijk(&self, n: usize) -> (usize, usize, usize) {
        (n % self.nx, n / self.nx % self.ny, n / (self.nx * self.ny))
    }

    /// Position of the node of linear index `n`, m.
    #[inline]
    pub fn position(&self, n: usize) -> DVec3 {
        let (i, j, k) = self.ijk(n);
        self.node(i, j, k)
    }

    /// Volume represented by one node, m³.
    pub fn cell_volume(&self) -> f64 {
        self.spacing.powi(3)
    }

    /// Number of nodes on an axis from `lo` to `hi` (both included when `hi`
    /// is a whole number of spacings away; otherwise the last node is the one
    /// just below `hi`). The small slack keeps 50/0.1 from losing its last node
    /// to rounding.
    pub fn nodes_on_axis(lo: f64, hi: f64, spacing: f64) -> f64 {
        ((hi - lo) / spacing + 1e-9).floor() + 1.0
    }
}

pub(crate) fn serialize_dvec3<S: serde::Serializer>(v: &DVec3, s: S) -> Result<S::Ok, S::Error> {
    v.to_array().serialize(s)
}
