//! The invariants a configuration must meet to become a [`Scenario`]: the
//! rig, the platform and its tension limits, the motion and its
//! acceleration set, and the grid. Each refusal names the key.

use glam::DVec3;

use super::*;
use crate::geometry::{CableLimits, Grid, Motion, Robot};
use crate::load::AccelerationSet;
use crate::physics::many_cables::{MAX_CABLES, MIN_CABLES};
use crate::physics::{Feature, RigModel};

impl Config {
    /// The value this configuration has at a dotted key (`robot.mass`), if
    /// it sets one.
    pub fn value_at(&self, key: &str) -> Option<toml::Value> {
        let mut v = toml::Value::try_from(self).ok()?;
        for part in key.split('.') {
            v = v.as_table_mut()?.remove(part)?;
        }
        Some(v)
    }

    /// The configuration as TOML text (round-trips through [`load`]).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# could not serialise config: {e}\n"))
    }

    /// Check every invariant of [`Robot`], [`Motion`] and [`Grid`]; the message
    /// names the offending key and value.
    pub fn validate(&self) -> Result<Scenario, Invalid> {
        let (rig, robot, motion) = self.validate_rig()?;
        let grid = self.grid.resolve(&robot)?;
        if robot.cable.sags() && grid.origin.z < 0.0 {
            return Err(Invalid(format!(
                "grid.z starts at {} m, below the ground z = 0, where heavy cables (cables.linear_density > 0) may not hang: \
                 the platform flies above the ground (set grid.z = [0, …])",
                num(grid.origin.z)
            )));
        }
        let site = self.site.resolve(&robot)?;
        Ok(Scenario { rig, robot, motion, grid, grid_spec: self.grid.clone(), site, site_spec: self.site.clone() })
    }

    /// The grid's and the site's values (spacing, bounds, heights, outlines)
    /// without resolving the grid's size: for commands that evaluate single
    /// poses.
    pub fn validate_values_beyond_the_rig(&self, robot: &Robot) -> Result<(), Invalid> {
        let g = &self.grid;
        positive("grid.spacing", g.spacing)?;
        for (key, bounds) in [("grid.x", g.x), ("grid.y", g.y), ("grid.z", g.z)] {
            if let Some([a, b]) = bounds {
                finite(&format!("{key}[0]"), a)?;
                finite(&format!("{key}[1]"), b)?;
                if b < a {
                    return Err(Invalid(format!("{key} = [{}, {}] is empty: the upper bound is below the lower one", num(a), num(b))));
                }
            }
        }
        self.site.resolve(robot).map(drop)
    }

    /// Check the invariants of [`Robot`] and [`Motion`] (not the grid).
    pub fn validate_rig(&self) -> Result<(Rig, Robot, Motion), Invalid> {
        let r = &self.robot;
        if r.centre.is_some() && r.pulleys.is_some() {
            return Err(Invalid(
                "robot.centre places the mast rectangle of robot.mast_spacing; explicit robot.pulleys are already in the site's coordinates".into(),
            ));
        }
        let (rig, pulleys) = match (&r.pulleys, r.mast_height, r.mast_spacing) {
            (Some(p), None, None) => {
                if !(MIN_CABLES..=MAX_CABLES).contains(&p.len()) {
                    return Err(Invalid(format!(
                        "robot.pulleys has {} entries: a rig has {MIN_CABLES} to {MAX_CABLES} cables, one pulley each",
                        p.len()
                    )));
                }
                for (i, b) in p.iter().enumerate() {
                    for (c, v) in b.iter().enumerate() {
                        finite(&format!("robot.pulleys[{i}][{c}]"), *v)?;
                    }
                }
                let p: Vec<DVec3> = p.iter().copied().map(DVec3::from_array).collect();
                (Rig::Pulleys(p.clone()), p)
            }
            (Some(_), _, _) => {
                return Err(Invalid("give either robot.pulleys or robot.mast_height + robot.mast_spacing, not both \
                            (to set pulleys from the command line, start from a config file that has no mast_height/mast_spacing)"
                    .into()));
            }
            (None, Some(h), Some(spacing)) => {
                positive("robot.mast_height", h)?;
                let (w, d) = spacing.sides();
                match spacing {
                    MastSpacing::Square(b) => positive("robot.mast_spacing", b)?,
                    MastSpacing::Rectangle(_) => {
                        positive("robot.mast_spacing[0]", w)?;
                        positive("robot.mast_spacing[1]", d)?;
                    }
                }
                let centre = r.centre.unwrap_or([0.0, 0.0]);
                finite("robot.centre[0]", centre[0])?;
                finite("robot.centre[1]", centre[1])?;
                let pulleys = Robot::rectangle_pulleys(h, w, d).map(|p| p + DVec3::new(centre[0], centre[1], 0.0)).to_vec();
                (Rig::Square { mast_height: h, mast_spacing: spacing, centre }, pulleys)
            }
            (None, _, _) => {
                return Err(Invalid("the rig needs robot.mast_height and robot.mast_spacing (or robot.pulleys)".into()));
            }
        };
        // The keys the pulleys come from, for the messages about them.
        let from = match rig {
            Rig::Square { .. } => " (from robot.mast_height, robot.mast_spacing and robot.centre)",
            Rig::Pulleys(_) => " (robot.pulleys)",
        };
        for (i, p) in pulleys.iter().enumerate() {
            if p.abs().max_element() > MAX_COORDINATE_M {
                return Err(Invalid(format!(
                    "pulley {} at ({}, {}, {}) m{from} is more than {} m from the origin along an axis: cablespace resolves rigs up to 10 km",
                    i + 1,
                    num(p.x),
                    num(p.y),
                    num(p.z),
                    num(MAX_COORDINATE_M)
                )));
            }
        }
        let m = pulleys.len();
        for a in 0..m {
            for b in a + 1..m {
                let d = pulleys[a].distance(pulleys[b]);
                if d < MIN_PULLEY_DISTANCE {
                    return Err(Invalid(format!(
                        "pulleys {} and {} coincide{from} (at ({}, {}, {}) m, {d:.3e} m apart): each cable needs its own pulley",
                        a + 1,
                        b + 1,
                        num(pulleys[a].x),
                        num(pulleys[a].y),
                        num(pulleys[a].z)
                    )));
                }
            }
        }
        positive("robot.mass", r.mass)?;
        non_negative("robot.gravity", r.gravity)?;
        within_physical("robot.mass", r.mass, MASS_KG, "kg", "1 g to 100 t: a camera platform, or a heavy-lift rig")?;
        within_physical("robot.gravity", r.gravity, GRAVITY_M_S2, "m/s²", "0 (none) to 10 g; the Earth's is 9.81")?;
        let safety_factor = r.safety_factor.unwrap_or(1.0);
        let per_cable = r.tension_min.scalar().zip(r.tension_max.scalar()).is_none();
        for (name, limit) in [("tension_min", &r.tension_min), ("tension_max", &r.tension_max)] {
            if let TensionLimit::PerCable(v) = limit
                && v.len() != m
            {
                return Err(Invalid(format!(
                    "robot.{name} has {} values but the rig has {m} pulleys: give one number for all cables or one per pulley",
                    v.len()
                )));
            }
        }
        let (t_min, rating) = (r.tension_min.cables(m), r.tension_max.cables(m));
        // The key of cable i's value: `robot.tension_max` for one number,
        // `robot.tension_max[2] (cable 3)` for an array.
        let key = |name: &str, limit: &TensionLimit, i: usize| match limit {
            TensionLimit::All(_) => format!("robot.{name}"),
            TensionLimit::PerCable(_) => format!("robot.{name}[{i}] (cable {})", i + 1),
        };
        for i in 0..m {
            non_negative(&key("tension_min", &r.tension_min, i), t_min[i])?;
            positive(&key("tension_max", &r.tension_max, i), rating[i])?;
        }
        finite("robot.safety_factor", safety_factor)?;
        if safety_factor < 1.0 {
            return Err(Invalid(format!(
                "robot.safety_factor = {} must be at least 1 (the cables are held to tension_max / safety_factor)",
                num(safety_factor)
            )));
        }
        // The working limit; exactly tension_max without a factor.
        let working: Vec<f64> = rating.iter().map(|&t| if safety_factor == 1.0 { t } else { t / safety_factor }).collect();
        for i in 0..m {
            if t_min[i] >= working[i] {
                let (kmin, kmax) = (key("tension_min", &r.tension_min, i), key("tension_max", &r.tension_max, i));
                return Err(Invalid(if safety_factor == 1.0 {
                    format!("{kmin} ({}) must be less than {kmax} ({})", num(t_min[i]), num(rating[i]))
                } else {
                    format!(
                        "{kmin} ({}) must be less than the working limit {kmax} / robot.safety_factor = {} / {} = {} N",
                        num(t_min[i]),
                        num(rating[i]),
                        num(safety_factor),
                        num((working[i] * 100.0).round() / 100.0)
                    )
                }));
            }
        }
        for (c, v) in r.external_force.iter().enumerate() {
            finite(&format!("robot.external_force[{c}]"), *v)?;
            within_physical(&format!("robot.external_force[{c}]"), *v, (-FORCE_N.1, FORCE_N.1), "N", "up to 10⁷ N (a thousand tonnes) either way along each axis")?;
        }
        non_negative("motion.acceleration", self.motion.acceleration)?;
        within_physical("motion.acceleration", self.motion.acceleration, ACCELERATION_M_S2, "m/s²", "0 to 1000 m/s² (100 g)")?;
        let set = self.motion.acceleration_set()?;

        let robot = Robot {
            pulleys,
            mass: r.mass,
            gravity: r.gravity,
            tension_min: t_min.iter().copied().fold(f64::INFINITY, f64::min),
            tension_max: working.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            external_force: DVec3::from_array(r.external_force),
            safety_factor,
            winch_rating: rating.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            cable_limits: per_cable.then(|| CableLimits { min: t_min.clone(), max: working.clone(), rating: rating.clone() }),
            cable: match &self.cables {
                Some(c) => c.resolve()?,
                None => crate::cables::CableModel::STRAIGHT,
            },
        };
        let load = robot.gravity_force() + robot.external_force;
        if !(load.is_finite() && (robot.mass * self.motion.acceleration).is_finite()) {
            return Err(Invalid(format!(
                "robot.mass = {} kg with robot.gravity = {} m/s², robot.external_force and motion.acceleration = {} m/s² make a load that overflows: no tension range can hold it",
                num(r.mass),
                num(r.gravity),
                num(self.motion.acceleration)
            )));
        }
        let scale = robot.force_scale(self.motion.acceleration);
        for (i, &rating_i) in rating.iter().enumerate() {
            if rating_i > MAX_TENSION_RATIO * scale {
                return Err(Invalid(format!(
                    "{} = {} N is more than 10⁷× the load's force scale ({} N, the larger of m·g + |external force|, m·a and t_min): \
                     the margins and a_max would lose their precision against it; for a winch without a practical limit use tension_max = {} N, \
                     which gives the same workspace",
                    key("tension_max", &r.tension_max, i),
                    num(rating_i),
                    num_rounded(scale, 1),
                    num((MAX_TENSION_RATIO * scale).floor())
                )));
            }
        }
        // After the relative rule, whose message gives the largest useful t_max.
        for i in 0..m {
            for (name, limit, v) in [("tension_min", &r.tension_min, t_min[i]), ("tension_max", &r.tension_max, rating[i])] {
                within_physical(&key(name, limit, i), v, TENSION_N, "N", "up to 10¹⁰ N, beyond any winch")?;
            }
        }
        if let Some(line) = holds_no_pose(&robot) {
            return Err(Invalid(line));
        }
        let wind = match &self.wind {
            Some(w) => w.resolve(MAX_TENSION_RATIO * scale)?,
            None => None,
        };
        if robot.cable.sags() {
            if let Some((i, p)) = robot.pulleys.iter().enumerate().find(|(_, p)| p.z <= 0.0) {
                return Err(Invalid(format!(
                    "pulley {} is at z = {} m, not above the ground z = 0, where heavy cables (cables.linear_density > 0) may not hang: \
                     give every pulley a positive height",
                    i + 1,
                    num(p.z)
                )));
            }
            let w = robot.cable.weight(robot.gravity);
            if w < MIN_CABLE_WEIGHT_N_M {
                return Err(Invalid(format!(
                    "cables.linear_density = {} kg/m with robot.gravity = {} m/s² weighs {} N/m, below the {} N/m (about a 0.1 mm line) from which \
                     cablespace models heavy cables: lighter cables sag less than the model's tolerance (10⁻⁷ of t_max), so their workspace is the \
                     straight cables'; set cables.linear_density = 0",
                    num(robot.cable.linear_density),
                    num(robot.gravity),
                    num_rounded(w, 3),
                    num(MIN_CABLE_WEIGHT_N_M)
                )));
            }
        }
        let model = RigModel::classify(robot.cables(), robot.cable).map_err(Invalid)?;
        for (given, feature) in [(wind.is_some(), Feature::Wind), (!set.is_empty(), Feature::AccelerationSet)] {
            if let Some(why) = model.refusal(feature).filter(|_| given) {
                return Err(Invalid(format!("{} with sagging cables (cables.linear_density > 0) is not modelled: {why}", feature.describe())));
            }
        }
        Ok((rig, robot, Motion { acceleration: self.motion.acceleration, set, wind }))
    }
}

/// Whether a cable of weight `w` per metre, horizontal span `span` and rise
/// `rise` can hang between the platform and its pulley within `t_max`
/// (its lowest tension ≥ `t_min`), and if not the least largest tension it
/// would have there.
fn least_hanging_tension(w: f64, span: f64, rise: f64, t_min: f64, t_max: f64) -> Option<f64> {
    use crate::physics::catenary::Catenary;
    if span < crate::physics::sagging::VERTICAL_SPAN {
        let least = w * rise.abs() + t_min.max(0.0);
        return (least > t_max).then_some(least);
    }
    (Catenary { span, rise, weight: w }).horizontal_interval(t_min, t_max).err()
}

/// Why no pose of the grid can be held with heavy cables, when that follows
/// from their weight alone: at every node some cable's least largest
/// tension ([`crate::physics::catenary::Catenary::horizontal_interval`];
/// w·|h| for a vertical one) exceeds its t_max.
///
/// That least tension is the same for a rise h and −h (the same catenary
/// upside down) and grows with |h| at a given span (more cable hangs from
/// the higher end), so in each column of the grid the heights at which a
/// cable can hang are one run of layers around its pulley's height, found
/// by bisection; the column holds no pose when the runs of its cables do
/// not meet. The first column where they meet ends the check, so a
/// density that leaves any node does not cost a scan of the grid.
fn cables_too_heavy(robot: &Robot, grid: &crate::geometry::Grid) -> Option<String> {
    use rayon::prelude::*;
    if !robot.cable.sags() || grid.is_empty() {
        return None;
    }
    let w = robot.cable.weight(robot.gravity);
    let (t_min, t_max) = (robot.cable_min(), robot.cable_max());
    let z = |k: usize| grid.node(0, 0, k).z;
    let hangs = |c: usize, i: usize, j: usize, k: usize| {
        let (x, b) = (grid.node(i, j, k), robot.pulleys[c]);
        least_hanging_tension(w, (b - x).truncate().length(), b.z - x.z, t_min[c], t_max[c]).is_none()
    };
    // The layers of column (i, j) at which cable c hangs: an interval
    // around the layer nearest its pulley (None: at no layer).
    let run = |c: usize, i: usize, j: usize| -> Option<(usize, usize)> {
        let target = ((robot.pulleys[c].z - grid.origin.z) / grid.spacing).round().clamp(0.0, (grid.nz - 1) as f64) as usize;
        let best = [target.saturating_sub(1), target, (target + 1).min(grid.nz - 1)]
            .into_iter()
            .min_by(|a, b| (z(*a) - robot.pulleys[c].z).abs().total_cmp(&(z(*b) - robot.pulleys[c].z).abs()))
            .unwrap_or(target);
        if !hangs(c, i, j, best) {
            return None;
        }
        // Largest layer ≥ best that hangs, smallest ≤ best (monotone in |h|).
        let (mut lo, mut hi) = (best, grid.nz - 1);
        while lo < hi {
            let mid = (lo + hi).div_ceil(2);
            if hangs(c, i, j, mid) { lo = mid } else { hi = mid - 1 }
        }
        let top = lo;
        let (mut lo, mut hi) = (0, best);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if hangs(c, i, j, mid) { hi = mid } else { lo = mid + 1 }
        }
        Some((lo, top))
    };
    let column_holds = |n: usize| {
        let (i, j) = (n % grid.nx, n / grid.nx);
        let (mut lo, mut hi) = (0, grid.nz - 1);
        for c in 0..robot.pulleys.len() {
            match run(c, i, j) {
                Some((a, b)) => (lo, hi) = (lo.max(a), hi.min(b)),
                None => return false,
            }
            if lo > hi {
                return false;
            }
        }
        true
    };
    // The middle column first: where a rig most likely holds something.
    let (mi, mj) = (grid.nx / 2, grid.ny / 2);
    if column_holds(mj * grid.nx + mi) || (0..grid.nx * grid.ny).into_par_iter().any(column_holds) {
        return None;
    }
    // An example for the message: the middle column at the layer nearest
    // the pulleys' mean height, and its cable that fails worst there.
    let mean_z = robot.pulleys.iter().map(|p| p.z).sum::<f64>() / robot.pulleys.len() as f64;
    let k = ((mean_z - grid.origin.z) / grid.spacing).round().clamp(0.0, (grid.nz - 1) as f64) as usize;
    let x = grid.node(mi, mj, k);
    let worst = (0..robot.pulleys.len())
        .filter_map(|c| {
            let b = robot.pulleys[c];
            least_hanging_tension(w, (b - x).truncate().length(), b.z - x.z, t_min[c], t_max[c]).map(|t| (t / t_max[c], t, c))
        })
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let example = match worst {
        Some((_, t, c)) => format!(
            "; at ({}, {}, {}), for one, cable {} needs at least {} N > {} N",
            num((x.x * 100.0).round() / 100.0),
            num((x.y * 100.0).round() / 100.0),
            num((x.z * 100.0).round() / 100.0),
            c + 1,
            num((t * 10.0).round() / 10.0),
            num(t_max[c])
        ),
        None => String::new(),
    };
    Some(format!(
        "cables.linear_density = {} kg/m is too heavy for this rig: at every node of the grid some cable would pull more than its t_max at the pulley \
         just to hang there, so no pose can be held{example} (lighter cable, a grid nearer the pulleys' heights, or stronger winches)",
        num(robot.cable.linear_density)
    ))
}

/// Why no pose of `robot` can hold its static load, when that follows from
/// the pulleys alone: seen along the load (gravity plus the external force),
/// the pulleys lie on one line (they are collinear, or in a plane that
/// contains the load's direction, e.g. a vertical one). Then every cable
/// pulls to one side of that plane (or within it, where J has rank < 3), so
/// positive tensions have a net component across it that nothing balances.
fn holds_no_pose(robot: &Robot) -> Option<String> {
    let load = robot.gravity_force() + robot.external_force;
    if load.length() == 0.0 {
        return None;
    }
    let d = load.normalize();
    let flat: Vec<DVec3> = robot.pulleys.iter().map(|p| *p - d * p.dot(d)).collect();
    let span = robot.pulleys.iter().flat_map(|a| robot.pulleys.iter().map(move |b| a.distance(*b))).fold(0.0, f64::max);
    let mut area: f64 = 0.0;
    let m = flat.len();
    for a in 0..m {
        for b in a + 1..m {
            for c in b + 1..m {
                area = area.max((flat[b] - flat[a]).cross(flat[c] - flat[a]).length());
            }
        }
    }
    (area <= 1e-9 * span * span).then(|| {
        let line = robot.pulleys.iter().all(|p| (*p - robot.pulleys[0]).cross(robot.pulleys[1] - robot.pulleys[0]).length() <= 1e-9 * span * span);
        let what = if line {
            "the pulleys lie on one line".to_string()
        } else {
            format!("the pulleys lie in one plane that contains the load's direction ({:.3}, {:.3}, {:.3}), e.g. a vertical plane", d.x, d.y, d.z)
        };
        format!(
            "{what}, so no pose can hold the platform's load (the cables' pull always has a part across {} that nothing balances); \
             place the pulleys around the area the platform flies over",
            if line { "any plane through that line" } else { "that plane" }
        )
    })
}

impl Scenario {
    /// Refuse heavy cables that cannot hang anywhere on the grid
    /// ([`cables_too_heavy`]): checked for the grid a user asked for (a
    /// config loaded, the heavy rig of `sag`), not for the sections and
    /// sweeps derived from it, which may well be empty.
    pub fn check_cables_can_hang(&self) -> Result<(), Invalid> {
        match cables_too_heavy(&self.robot, &self.grid) {
            Some(line) => Err(Invalid(line)),
            None => Ok(()),
        }
    }
}

impl MotionSection {
    /// The validated acceleration set (box and list).
    fn acceleration_set(&self) -> Result<AccelerationSet, Invalid> {
        let half_box = match self.acceleration_box {
            Some(b) => {
                for (c, v) in b.iter().enumerate() {
                    non_negative(&format!("motion.acceleration_box[{c}]"), *v)?;
                }
                Some(DVec3::from_array(b))
            }
            None => None,
        };
        if self.acceleration_list.len() > MAX_LISTED_ACCELERATIONS {
            return Err(Invalid(format!(
                "motion.acceleration_list has {} vectors, more than the {MAX_LISTED_ACCELERATIONS} cablespace tests per node",
                self.acceleration_list.len()
            )));
        }
        for (i, a) in self.acceleration_list.iter().enumerate() {
            for (c, v) in a.iter().enumerate() {
                finite(&format!("motion.acceleration_list[{i}][{c}]"), *v)?;
            }
        }
        Ok(AccelerationSet { half_box, listed: self.acceleration_list.iter().map(|a| DVec3::from_array(*a)).collect() })
    }
}

/// Most working heights and stand corners a site may list.
const MAX_WORKING_HEIGHTS: usize = 64;
const MAX_STAND_CORNERS: usize = 10_000;

impl SiteSection {
    /// The typed site: sizes positive, points finite and within
    /// [`MAX_COORDINATE_M`], polygons of at least three corners.
    fn resolve(&self, robot: &Robot) -> Result<crate::site::Site, Invalid> {
        use crate::site::{Rect, Site};
        use glam::DVec2;
        let within = |key: &str, v: f64| -> Result<(), Invalid> {
            finite(key, v)?;
            if v.abs() > MAX_COORDINATE_M {
                return Err(Invalid(format!("{key} = {} m is beyond {} m: cablespace resolves sites up to 10 km", num(v), num(MAX_COORDINATE_M))));
            }
            Ok(())
        };
        let (lo, hi) = robot.pulley_bounds();
        let pitch = match self.pitch {
            Some([length, width]) => {
                positive("site.pitch[0]", length)?;
                positive("site.pitch[1]", width)?;
                let centre = self.pitch_centre.unwrap_or([(lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0]);
                within("site.pitch_centre[0]", centre[0])?;
                within("site.pitch_centre[1]", centre[1])?;
                let rect = Rect::centred(DVec2::from_array(centre), [length, width]);
                for (c, v) in [rect.x_m, rect.y_m].concat().into_iter().enumerate() {
                    within(&format!("a corner of site.pitch ({})", ["x", "x", "y", "y"][c]), v)?;
                }
                Some(rect)
            }
            None if self.pitch_centre.is_some() => return Err(Invalid("site.pitch_centre needs site.pitch = [length, width]".into())),
            None => None,
        };
        let corners: usize = self.stands.iter().map(Vec::len).sum();
        if corners > MAX_STAND_CORNERS {
            return Err(Invalid(format!("site.stands have {corners} corners, more than the {MAX_STAND_CORNERS} a plan view draws")));
        }
        let mut stands = Vec::new();
        for (i, polygon) in self.stands.iter().enumerate() {
            if polygon.len() < 3 {
                return Err(Invalid(format!("site.stands[{i}] has {} corners: a stand outline is a polygon of at least 3 [x, y] corners", polygon.len())));
            }
            for (k, p) in polygon.iter().enumerate() {
                within(&format!("site.stands[{i}][{k}][0]"), p[0])?;
                within(&format!("site.stands[{i}][{k}][1]"), p[1])?;
            }
            stands.push(polygon.iter().map(|p| DVec2::from_array(*p)).collect());
        }
        if let Some(heights) = &self.working_heights {
            if heights.is_empty() || heights.len() > MAX_WORKING_HEIGHTS {
                return Err(Invalid(format!("site.working_heights lists {} heights: give 1 to {MAX_WORKING_HEIGHTS}", heights.len())));
            }
            for (i, z) in heights.iter().enumerate() {
                within(&format!("site.working_heights[{i}]"), *z)?;
            }
        }
        if let Some(name) = &self.name
            && (name.trim().is_empty() || name.chars().count() > 120 || name.contains(['\n', '\r']))
        {
            return Err(Invalid("site.name must be one line of 1 to 120 characters".into()));
        }
        Ok(Site { name: self.name.clone(), pitch, stands, working_heights: self.working_heights.clone() })
    }
}

impl GridSection {
    /// Resolve bounds (defaulting to the pulleys' bounding box above the
    /// ground) and node counts.
    fn resolve(&self, robot: &Robot) -> Result<Grid, Invalid> {
        positive("grid.spacing", self.spacing)?;
        let (lo, hi) = robot.pulley_bounds();
        if self.z.is_none() && hi.z < 0.0 {
            return Err(Invalid(format!(
                "every pulley is below the ground z = 0 (the highest at z = {} m), where the grid starts by default: \
                 set grid.z = [lowest, highest] to the heights the platform flies at",
                num(hi.z)
            )));
        }
        let axes = [
            ("grid.x", self.x.unwrap_or([lo.x, hi.x])),
            ("grid.y", self.y.unwrap_or([lo.y, hi.y])),
            ("grid.z", self.z.unwrap_or([0.0, hi.z])),
        ];
        let mut counts = [0usize; 3];
        let mut total = 1.0f64;
        for (axis, (key, [a, b])) in axes.iter().enumerate() {
            finite(&format!("{key}[0]"), *a)?;
            finite(&format!("{key}[1]"), *b)?;
            if a.abs().max(b.abs()) > MAX_COORDINATE_M {
                return Err(Invalid(format!("{key} = [{}, {}] reaches beyond {} m: cablespace resolves rigs up to 10 km", num(*a), num(*b), num(MAX_COORDINATE_M))));
            }
            if b < a {
                return Err(Invalid(format!("{key} = [{}, {}] is empty: the upper bound is below the lower one", num(*a), num(*b))));
            }
            let n = Grid::nodes_on_axis(*a, *b, self.spacing);
            if n > u32::MAX as f64 {
                return Err(Invalid(format!("{key} with spacing {} m needs {n:.3e} nodes: too many", num(self.spacing))));
            }
            total *= n;
            counts[axis] = n as usize;
        }
        let extent = axes.iter().map(|(_, [a, b])| b - a).fold(0.0, f64::max);
        if (extent > 0.0 && self.spacing > extent) || !(self.spacing.powi(3)).is_finite() {
            return Err(Invalid(format!(
                "grid.spacing = {} m is larger than the grid itself ({} m across at most): use a spacing of at most a fraction of the rig",
                num(self.spacing),
                num(extent)
            )));
        }
        if total > MAX_GRID_NODES {
            return Err(Invalid(format!(
                "the grid has {}×{}×{} = {total:.3e} nodes at spacing {} m, more than the {MAX_GRID_NODES:.3e} cablespace accepts; use a coarser grid.spacing or smaller bounds",
                counts[0], counts[1], counts[2], num(self.spacing)
            )));
        }
        Ok(Grid {
            nx: counts[0],
            ny: counts[1],
            nz: counts[2],
            spacing: self.spacing,
            origin: DVec3::new(axes[0].1[0], axes[1].1[0], axes[2].1[0]),
        })
    }
}


/// The ranges of the physical inputs (lowest, highest). Beyond them no rig
/// exists, and their products (weights, margins, wind forces) would
/// overflow or lose every digit; inside them the f64 arithmetic holds its
/// precision (`tests/input_limits.rs` sweeps every input from 10⁻³⁰⁰ to
/// 10³⁰⁰).
pub const MASS_KG: (f64, f64) = (1e-3, 1e5);
pub const GRAVITY_M_S2: (f64, f64) = (0.0, 100.0);
pub const ACCELERATION_M_S2: (f64, f64) = (0.0, 1e3);
/// Each component of the external force, N.
pub const FORCE_N: (f64, f64) = (0.0, 1e7);
/// A tension limit (t_min, t_max, a winch rating), N.
pub const TENSION_N: (f64, f64) = (0.0, 1e10);

/// The lightest heavy cable, w = ρ·g in N/m: below it the sag is under the
/// model's tolerance, and the catenary's w² terms would underflow (10⁻¹⁵⁵
/// kg/m in f64, 10⁻³⁷ in the GPU's f32).
pub const MIN_CABLE_WEIGHT_N_M: f64 = 1e-5;

/// `v` to `digits` decimals, or in exponent form when that would read 0.
fn num_rounded(v: f64, digits: i32) -> String {
    let p = 10f64.powi(digits);
    let r = (v * p).round() / p;
    if r == 0.0 && v != 0.0 { format!("{v:.2e}") } else { num(r) }
}

/// `v` (already finite) within `range`, else a refusal naming the key, the
/// range and what it covers.
pub(crate) fn within_physical(key: &str, v: f64, range: (f64, f64), unit: &str, covers: &str) -> Result<(), Invalid> {
    let (lo, hi) = range;
    if v.is_nan() || v < lo || v > hi {
        return Err(Invalid(format!("{key} = {} {unit} is outside [{}, {}] {unit} ({covers})", num(v), num(lo), num(hi))));
    }
    Ok(())
}

fn finite(key: &str, v: f64) -> Result<(), Invalid> {
    if v.is_finite() { Ok(()) } else { Err(Invalid(format!("{key} = {v} is not a finite number"))) }
}

fn positive(key: &str, v: f64) -> Result<(), Invalid> {
    finite(key, v)?;
    if v > 0.0 { Ok(()) } else { Err(Invalid(format!("{key} = {} must be positive", num(v)))) }
}

fn non_negative(key: &str, v: f64) -> Result<(), Invalid> {
    finite(key, v)?;
    if v >= 0.0 { Ok(()) } else { Err(Invalid(format!("{key} = {} must not be negative", num(v)))) }
}

