//! Camera moves: a CSV of timed positions (`t,x,y,z`, optionally the
//! accelerations `ax,ay,az`), their accelerations by finite differences, and
//! the check of every sample against the cable limits: what a rig operator
//! runs before flying a planned move.

use std::path::Path;

use glam::DVec3;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::geometry::Robot;
use crate::physics::capability::LimitCode;
use crate::physics::{StructureMatrix, V3, Zonotope, required_force, solve};

/// One sample of a move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Platform position X, m.
    pub position: DVec3,
    /// Platform acceleration Ẍ, m/s² (read, or by finite differences).
    pub acceleration: DVec3,
}

/// A camera move.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub samples: Vec<Sample>,
    /// Whether the file gave the accelerations (else finite differences).
    pub accelerations_given: bool,
    /// Columns of the file's header that are not read (not t, x, y, z,
    /// ax, ay, az): said to the user, who may have meant one of those.
    pub ignored_columns: Vec<String>,
}

/// Most samples a move may have: 200,000 (e.g. a 33-minute move at 100 Hz).
/// `check-path` holds every sample's check and its CSV and JSON reports in
/// memory, about 1.2 kB per sample at peak (measured peak RSS of
/// `check-path` on a circle by finite differences: 115 MB for 10⁵ samples,
/// 229 MB for 2·10⁵, 1.1 GB for 10⁶), so the cap keeps a check near
/// 230 MB. Enforced while reading: the file is streamed and reading stops at
/// the first row past the cap.
pub const MAX_SAMPLES: usize = 200_000;

/// Largest |x|, |y|, |z| a sample may have, m (1,000 km: far beyond any
/// rig, and small enough that f64 still resolves 10⁻¹⁰ m there).
pub const MAX_POSITION_M: f64 = 1e6;

/// Largest |ax|, |ay|, |az| a sample may have, m/s² (about 1,000 g; cable
/// robots fly a few m/s²), whether the file gives it or finite differences
/// compute it.
pub const MAX_ACCELERATION_M_S2: f64 = 1e4;

/// Largest |t| a sample may have, s (about 32 years).
pub const MAX_TIME_S: f64 = 1e9;

/// Shortest time step between samples when the accelerations come from
/// finite differences, s (1 µs, a 1 MHz sample rate): 1 mm of position noise
/// then becomes at most 4·10⁹ m/s², still a finite number.
pub const MIN_FD_STEP_S: f64 = 1e-6;

/// The columns a move's header may name, each at most once.
const COLUMNS: [&str; 7] = ["t", "x", "y", "z", "ax", "ay", "az"];

impl Trajectory {
    /// Read a CSV with a header naming `t,x,y,z` and optionally `ax,ay,az`
    /// (any order, case-insensitive; other columns are not read and are
    /// listed in `ignored_columns`; none of these
    /// named twice). Times must increase strictly; without accelerations at
    /// least three samples are needed, a step of at least [`MIN_FD_STEP_S`],
    /// and the finite-difference accelerations must be within
    /// [`MAX_ACCELERATION_M_S2`]. Values beyond [`MAX_POSITION_M`],
    /// [`MAX_ACCELERATION_M_S2`] or [`MAX_TIME_S`] are refused, and so is a
    /// move of more than [`MAX_SAMPLES`] samples (without reading past the
    /// first row beyond the cap).
    pub fn read_csv(path: &Path) -> Result<Trajectory> {
        let bad = |message: String| Error::Move { path: path.to_path_buf(), message };
        // Streamed (the CSV reader buffers): a file past the cap is not read whole.
        let file = std::fs::File::open(path).map_err(|e| bad(format!("cannot read it ({e})")))?;
        let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).comment(Some(b'#')).from_reader(file);
        let header: Vec<String> = match reader.headers() {
            Ok(h) => h.iter().map(|h| h.to_ascii_lowercase()).collect(),
            Err(e) if e.is_io_error() => return Err(bad(format!("cannot read it ({e})"))),
            Err(e) => return Err(bad(format!("no CSV header ({e})"))),
        };
        for name in COLUMNS {
            let at: Vec<String> = header.iter().enumerate().filter(|(_, h)| *h == name).map(|(i, _)| (i + 1).to_string()).collect();
            if at.len() > 1 {
                return Err(bad(format!(
                    "the header `{}` names column {name} {} times (columns {}): which one holds the values is ambiguous; keep one",
                    header.join(","),
                    at.len(),
                    at.join(", ")
                )));
            }
        }
        let column = |name: &str| header.iter().position(|h| h == name);
        let missing: Vec<&str> = ["t", "x", "y", "z"].into_iter().filter(|c| column(c).is_none()).collect();
        if !missing.is_empty() {
            return Err(bad(format!(
                "the header `{}` lacks column(s) {}: a path needs t,x,y,z (s, m) and may give ax,ay,az (m/s²)",
                header.join(","),
                missing.join(", ")
            )));
        }
        let acc_columns: Vec<Option<usize>> = ["ax", "ay", "az"].into_iter().map(column).collect();
        let given = match acc_columns.iter().filter(|c| c.is_some()).count() {
            0 => false,
            3 => true,
            _ => return Err(bad("give all three of ax, ay, az or none of them".into())),
        };
        let index = |name: &str| column(name).unwrap_or(0);
        let (ti, xi, yi, zi) = (index("t"), index("x"), index("y"), index("z"));
        let mut samples: Vec<Sample> = Vec::new();
        // The file line of each sample (comments make it differ from the row).
        let mut lines: Vec<u64> = Vec::new();
        let mut record = csv::StringRecord::new();
        loop {
            let more = reader.read_record(&mut record);
            let line = reader.position().line();
            // The csv error names the record's own line; the reader has moved past it.
            let more = more.map_err(|e| match e.position() {
                Some(p) => bad(format!("line {}: {}", p.line(), csv_error_text(&e))),
                None => bad(format!("line {line}: {e}")),
            })?;
            if !more {
                break;
            }
            let line = record.position().map_or(line, |p| p.line());
            if samples.len() == MAX_SAMPLES {
                return Err(bad(format!(
                    "line {line}: more than {MAX_SAMPLES} samples, the most cablespace checks in one move (check-path needs about 1.2 kB of memory per sample); resample the move more coarsely (a longer time step, or every n-th row) or split it into parts"
                )));
            }
            let value = |c: usize, name: &str, bound: f64, unit: &str| -> Result<f64> {
                let field = record.get(c).unwrap_or("");
                let v = field
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| bad(format!("line {line}: {name} = `{field}` is not a finite number")))?;
                if v.abs() > bound {
                    return Err(bad(format!(
                        "line {line}: {name} = `{field}` is beyond the physical bound |{name}| ≤ {bound:e} {unit} (positions ≤ {MAX_POSITION_M:e} m, accelerations ≤ {MAX_ACCELERATION_M_S2:e} m/s², times ≤ {MAX_TIME_S:e} s)"
                    )));
                }
                Ok(v)
            };
            let position = DVec3::new(
                value(xi, "x", MAX_POSITION_M, "m")?,
                value(yi, "y", MAX_POSITION_M, "m")?,
                value(zi, "z", MAX_POSITION_M, "m")?,
            );
            let acceleration = if given {
                let a: Vec<f64> = acc_columns
                    .iter()
                    .zip(["ax", "ay", "az"])
                    .map(|(c, n)| value(c.unwrap_or(0), n, MAX_ACCELERATION_M_S2, "m/s²"))
                    .collect::<Result<_>>()?;
                DVec3::new(a[0], a[1], a[2])
            } else {
                DVec3::ZERO
            };
            let t = value(ti, "t", MAX_TIME_S, "s")?;
            if let Some(prev) = samples.last().map(|s: &Sample| s.t) {
                let (t_, prev_) = (short(t), short(prev));
                if t <= prev {
                    return Err(bad(format!("line {line}: t = {t_} s does not increase (the previous sample is at {prev_} s)")));
                }
                if !given && t - prev < MIN_FD_STEP_S {
                    return Err(bad(format!(
                        "line {line}: t = {t_} s is only {} s after the previous sample; finite differences need steps of at least {MIN_FD_STEP_S:e} s (resample the move, or give ax,ay,az)",
                        short(t - prev)
                    )));
                }
            }
            samples.push(Sample { t, position, acceleration });
            lines.push(line);
        }
        let needed = if given { 1 } else { 3 };
        if samples.len() < needed {
            return Err(bad(format!(
                "{} sample(s); finite differences need at least 3 (or give ax,ay,az)",
                samples.len()
            )));
        }
        if !given {
            let a = finite_difference_accelerations(&samples);
            // The ends repeat their neighbours: the interior samples cover all.
            for i in 1..samples.len() - 1 {
                for (name, v) in ["ax", "ay", "az"].into_iter().zip(a[i].to_array()) {
                    if !(v.is_finite() && v.abs() <= MAX_ACCELERATION_M_S2) {
                        return Err(bad(format!(
                            "line {}: the acceleration {name} = {v:.3e} m/s² by finite differences (of lines {} to {}) is beyond the physical bound |{name}| ≤ {MAX_ACCELERATION_M_S2:e} m/s²: the positions jump, or the time step is too small for their precision; resample the move, or give ax,ay,az",
                            lines[i],
                            lines[i - 1],
                            lines[i + 1]
                        )));
                    }
                }
            }
            for (s, a) in samples.iter_mut().zip(a) {
                s.acceleration = a;
            }
        }
        let ignored_columns = header.iter().filter(|h| !COLUMNS.contains(&h.as_str())).cloned().collect();
        Ok(Trajectory { samples, accelerations_given: given, ignored_columns })
    }
}

/// A number for a message: plain where that is short, else in exponent form
/// (`{}` writes 1e-300 with 300 digits).
fn short(v: f64) -> String {
    if v == 0.0 || (1e-4..1e9).contains(&v.abs()) { v.to_string() } else { format!("{v:e}") }
}

/// Add a move's accelerations to the scenario's acceleration set (and to its
/// effective config), so the set workspace holds the poses from which the
/// whole move's accelerations can be flown. Repeated vectors (hovering
/// samples) are added once.
pub fn with_move_accelerations(scenario: &crate::config::Scenario, trajectory: &Trajectory) -> Result<(crate::config::Scenario, usize)> {
    // Equal vectors, as `==` sees them (+0.0 turns −0 into +0).
    let bits = |a: &DVec3| [(a.x + 0.0).to_bits(), (a.y + 0.0).to_bits(), (a.z + 0.0).to_bits()];
    let mut seen: std::collections::HashSet<_> = scenario.motion.set.listed.iter().map(bits).collect();
    let added: Vec<DVec3> = trajectory.samples.iter().map(|s| s.acceleration).filter(|a| seen.insert(bits(a))).collect();
    let n = scenario.motion.set.listed.len() + added.len();
    if n > crate::config::MAX_LISTED_ACCELERATIONS {
        return Err(Error::Request(format!(
            "the acceleration set would hold {n} distinct vectors, more than the {} cablespace tests per node; sample the move more coarsely",
            crate::config::MAX_LISTED_ACCELERATIONS
        )));
    }
    Ok((scenario.with_extra_accelerations(&added)?, added.len()))
}

/// Ẍ at each sample by the three-point second difference on a non-uniform
/// grid, a_i = 2·[(x_{i+1} − x_i)/h_+ − (x_i − x_{i−1})/h_−] / (h_− + h_+)
/// (second-order accurate for uniform steps); each end takes its neighbour's
/// value (the parabola through the first or last three samples). Needs at
/// least three samples.
pub fn finite_difference_accelerations(samples: &[Sample]) -> Vec<DVec3> {
    let n = samples.len();
    assert!(n >= 3, "finite differences need three samples");
    let mut a = vec![DVec3::ZERO; n];
    for i in 1..n - 1 {
        let (p, c, q) = (samples[i - 1], samples[i], samples[i + 1]);
        let (h_minus, h_plus) = (c.t - p.t, q.t - c.t);
        a[i] = ((q.position - c.position) / h_plus - (c.position - p.position) / h_minus) * (2.0 / (h_minus + h_plus));
    }
    a[0] = a[1];
    a[n - 1] = a[n - 2];
    a
}

/// The check of one sample.
#[derive(Debug, Clone, Serialize)]
pub struct SampleCheck {
    pub index: usize,
    pub t_s: f64,
    pub position_m: [f64; 3],
    pub acceleration_m_s2: [f64; 3],
    pub feasible: bool,
    /// Why not, when infeasible.
    pub reason: Option<String>,
    /// Minimum 2-norm tensions within the limits, N (when feasible).
    pub tensions_n: Option<Vec<f64>>,
    /// Capacity margin of the required force, N: how far inside (negative:
    /// outside) the available-force zonotope it is (null where J is
    /// degenerate).
    pub margin_n: Option<f64>,
    /// margin / m: the extra acceleration the sample can take in any direction.
    pub margin_m_s2: Option<f64>,
    /// The cables at a limit on the facet nearest the required force.
    pub limit: Option<String>,
    /// Heavy cables: each cable's length along its catenary, m (what a
    /// controller commands; longer than the chord).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arc_lengths_m: Option<Vec<f64>>,
}

/// The check of a whole move.
#[derive(Debug, Clone, Serialize)]
pub struct PathReport {
    /// The rig's cable count (the CSV's tension columns).
    #[serde(skip)]
    pub cables: usize,
    pub samples: usize,
    pub accelerations: &'static str,
    pub feasible_samples: usize,
    /// The first infeasible sample, if any.
    pub first_infeasible: Option<usize>,
    /// Every run of consecutive infeasible samples: first and last sample
    /// and their times, s.
    pub infeasible_windows: Vec<InfeasibleWindow>,
    /// Smallest margin over the move, N, and its sample.
    pub min_margin_n: Option<f64>,
    pub min_margin_index: Option<usize>,
    /// Largest tension any cable needs, N, its cable (1-based) and sample.
    pub max_tension_n: Option<f64>,
    pub max_tension_cable: Option<usize>,
    pub max_tension_index: Option<usize>,
    /// Largest |Ẍ| over the move, m/s².
    pub max_acceleration_m_s2: f64,
    /// Shortest time step, s.
    pub min_step_s: Option<f64>,
    /// With finite differences: how much acceleration 1 mm of position noise
    /// can become at the shortest step (4 · 1 mm / Δt²), m/s².
    pub noise_m_s2_per_mm: Option<f64>,
    /// Samples below the ground plane z = 0.
    pub below_ground_samples: usize,
    /// The tension limits (with per-cable limits, the smallest t_min and
    /// the largest t_max; each cable's are in `cable_limits_n`).
    pub tension_min_n: f64,
    pub tension_max_n: f64,
    /// Each cable's [t_min, t_max], N, where they differ between cables.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cable_limits_n: Option<Vec<[f64; 2]>>,
    /// The wind force F_w, N, from any horizontal direction, when one blows
    /// (each sample then holds for every direction, and its tensions are
    /// each cable's largest over [`crate::wind::WINCH_WIND_DIRECTIONS`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind_n: Option<f64>,
    /// Heavy cables: their linear density, kg/m (tensions are then the
    /// pulley ends', the margin the vertical-force one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cable_linear_density_kg_m: Option<f64>,
    pub checks: Vec<SampleCheck>,
}

/// A run of consecutive infeasible samples of a move.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InfeasibleWindow {
    pub first: usize,
    pub last: usize,
    pub from_s: f64,
    pub to_s: f64,
}

/// The runs of consecutive infeasible samples.
fn infeasible_windows(checks: &[SampleCheck]) -> Vec<InfeasibleWindow> {
    let mut windows: Vec<InfeasibleWindow> = Vec::new();
    for c in checks.iter().filter(|c| !c.feasible) {
        match windows.last_mut() {
            Some(w) if w.last + 1 == c.index => {
                w.last = c.index;
                w.to_s = c.t_s;
            }
            _ => windows.push(InfeasibleWindow { first: c.index, last: c.index, from_s: c.t_s, to_s: c.t_s }),
        }
    }
    windows
}

/// A csv error without its own "CSV error: record … (line …)" preamble, whose
/// line the caller gives.
fn csv_error_text(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
            format!("{len} fields where the header and the rows above have {expected_len}")
        }
        _ => e.to_string(),
    }
}

/// Check one pose under one platform acceleration: the λ-interval solver
/// (eqs. 4–6) decides and gives the tensions; the facets give the margin.
pub fn check_sample(robot: &Robot, index: usize, s: &Sample) -> SampleCheck {
    let Some(pulleys) = robot.four_pulleys() else {
        return check_sample_many(robot, 0.0, index, s);
    };
    let solution = solve(robot, s.position, s.acceleration);
    let (feasible, reason, tensions) = match &solution {
        Ok(sol) => match sol.min_norm_tensions() {
            Some(t) => (true, None, Some(t.to_vec())),
            None => (false, Some(infeasibility_reason(robot, sol)), None),
        },
        Err(crate::physics::Degenerate::AtPulley(i)) => (false, Some(format!("at pulley {}", i + 1)), None),
        Err(crate::physics::Degenerate::RankDeficient) => (false, Some("the cables span no volume here (rank J < 3)".into()), None),
        Err(crate::physics::Degenerate::CableCount(m)) => (false, Some(format!("{m} cables: not a four-cable rig")), None),
    };
    let (margin, limit) = match StructureMatrix::at(&pulleys, s.position) {
        Some(j) => {
            let z = Zonotope::of_robot(&j, robot);
            let c = z.capability(V3::from(required_force(robot, s.acceleration)));
            if c.margin.is_finite() { (Some(c.margin), Some(LimitCode(c.code as u8).describe())) } else { (None, None) }
        }
        None => (None, None),
    };
    SampleCheck {
        index,
        t_s: s.t,
        position_m: s.position.to_array(),
        acceleration_m_s2: s.acceleration.to_array(),
        feasible,
        reason,
        tensions_n: tensions,
        margin_n: margin,
        margin_m_s2: margin.map(|m| m / robot.mass),
        limit,
        arc_lengths_m: None,
    }
}

/// [`check_sample`] (and [`check_sample_in_wind`] with `wind` > 0 N) for a
/// rig of m ≠ 4 cables: the m-cable facets decide (eroded by the wind's
/// disc) and give the margin and the cables at a limit on the nearest
/// facet; the tensions are the exact minimum 2-norm ones (with wind, each
/// cable's largest over the sampled directions, as for four cables). A
/// four-cable rig gets [`check_sample`].
pub fn check_sample_many(robot: &Robot, wind: f64, index: usize, s: &Sample) -> SampleCheck {
    use crate::physics::many_cables::min_norm_tensions;
    let f = required_force(robot, s.acceleration);
    let (t_min, t_max) = (robot.cable_min(), robot.cable_max());
    let crate::physics::pose::ModelPhysics::ManyStraight(mut eval) = crate::physics::PoseEvaluator::new(robot, &crate::geometry::Motion::new(0.0)).physics else {
        return check_sample(robot, index, s);
    };
    // This sample's one required force, and the wind's disc around it.
    eval.forces = [f; 7];
    eval.wind = wind;
    let pose = eval.facets(s.position).filter(|p| p.facets.full_rank);
    let margin = pose.as_ref().map(|p| p.facets.margin(f));
    let feasible = margin.is_some_and(|m| m >= 0.0);
    let tensions = pose.as_ref().filter(|_| feasible).and_then(|p| {
        if wind == 0.0 {
            return min_norm_tensions(&p.u, &t_min, &t_max, f);
        }
        let mut worst: Option<Vec<f64>> = None;
        for d in crate::wind::winch_directions() {
            if let Some(t) = min_norm_tensions(&p.u, &t_min, &t_max, f + DVec3::new(wind * d[0], wind * d[1], 0.0)) {
                let e = worst.get_or_insert_with(|| t.clone());
                e.iter_mut().zip(&t).for_each(|(e, t)| *e = e.max(*t));
            }
        }
        worst
    });
    let limit = pose.as_ref().map(|p| eval.capability(p, f).1.describe());
    let reason = if feasible {
        None
    } else if pose.is_none() {
        Some(if robot.pulleys.contains(&s.position) { "at a pulley".into() } else { "the cables span no volume here (rank J < 3)".into() })
    } else if wind > 0.0 {
        Some(format!("the wind ({wind:.1} N) from some direction puts the required force {:.2} N outside the cables' reach", -margin.unwrap_or(0.0)))
    } else {
        Some(format!("no tensions within limits: the required force is {:.2} N outside the cables' reach", -margin.unwrap_or(0.0)))
    };
    SampleCheck {
        index,
        t_s: s.t,
        position_m: s.position.to_array(),
        acceleration_m_s2: s.acceleration.to_array(),
        feasible,
        reason,
        tensions_n: tensions,
        margin_n: margin.filter(|m| m.is_finite()),
        margin_m_s2: margin.filter(|m| m.is_finite()).map(|m| m / robot.mass),
        limit,
        arc_lengths_m: None,
    }
}

/// [`check_sample`] with heavy cables ([`crate::physics::sagging`]): the
/// pulley-end tensions of the distribution that holds the sample, the
/// cables' lengths along their catenaries, and the margin of the vertical
/// force; no limit code (there are no facets).
pub fn check_sample_sagging(eval: &crate::physics::sagging::SagEvaluator, robot: &Robot, index: usize, s: &Sample) -> SampleCheck {
    let pose = eval.pose(s.position);
    let f = required_force(robot, s.acceleration);
    let straight = eval.straight_tensions(s.position, f);
    let states = pose.distribution(f, straight);
    let margin = Some(pose.margin(f)).filter(|m| m.is_finite());
    let reason = match (&states, pose.limit) {
        (Some(_), _) => None,
        (None, Some((i, crate::physics::sagging::CableLimit::OwnWeight { least_tension }))) => {
            Some(format!("cable {} cannot hold its own weight here (needs at least {least_tension:.1} N > t_max)", i + 1))
        }
        (None, Some((i, crate::physics::sagging::CableLimit::Slack))) => Some(format!("cable {} cannot stay above t_min within t_max", i + 1)),
        (None, Some((i, crate::physics::sagging::CableLimit::Ground))) => Some(format!("cable {} would hang below the ground at every tension within its limits", i + 1)),
        (None, Some((i, crate::physics::sagging::CableLimit::AbovePulley))) => Some(format!("cable {} hangs straight down to its pulley", i + 1)),
        (None, None) if pose.horizontal_margin(f.truncate()) < 0.0 => Some("the cables cannot give the horizontal force within their limits".into()),
        (None, None) => Some("the cables cannot give the vertical force within their limits".into()),
    };
    SampleCheck {
        index,
        t_s: s.t,
        position_m: s.position.to_array(),
        acceleration_m_s2: s.acceleration.to_array(),
        feasible: states.is_some(),
        reason,
        tensions_n: states.map(|c| c.iter().map(|k| k.tension_pulley).collect()),
        margin_n: margin,
        // The vertical-force margin is no acceleration in every direction.
        margin_m_s2: None,
        limit: None,
        arc_lengths_m: states.map(|c| c.iter().map(|k| k.length).collect()),
    }
}

/// Which limit the tensions cannot meet: the cables whose bounds cross.
fn infeasibility_reason(robot: &Robot, sol: &crate::physics::TensionSolution) -> String {
    // At the λ nearest the admissible set, the cables that break a limit.
    let lambda = 0.5 * (sol.interval.lower + sol.interval.upper);
    let t = crate::physics::tensions::general_tensions(&sol.particular, &sol.null_vector, lambda);
    let mut parts = Vec::new();
    let (t_min, t_max) = (robot.cable_min(), robot.cable_max());
    for (i, ti) in t.iter().enumerate() {
        if *ti > t_max[i] * (1.0 + 1e-12) {
            parts.push(format!("cable {} needs {:.1} N > t_max", i + 1, ti));
        } else if *ti < t_min[i] * (1.0 - 1e-12) - 1e-12 {
            parts.push(format!("cable {} needs {:.1} N < t_min", i + 1, ti));
        }
    }
    if parts.is_empty() { "no tension distribution within [t_min, t_max]".into() } else { format!("no tensions within limits (e.g. {})", parts.join(", ")) }
}

/// Check one sample in a wind of F_w = `wind` N from any horizontal
/// direction: it holds when the required force plus the wind's disc lies in
/// the available-force zonotope (the zonotope eroded by the disc, exactly,
/// as the workspace decides it); its tensions are each cable's largest
/// minimum 2-norm tension over the wind from each of
/// [`crate::wind::WINCH_WIND_DIRECTIONS`] directions (a sampled worst, as
/// winch sizing takes it).
pub fn check_sample_in_wind(robot: &Robot, wind: f64, index: usize, s: &Sample) -> SampleCheck {
    let Some(pulleys) = robot.four_pulleys() else {
        return check_sample_many(robot, wind, index, s);
    };
    let calm = check_sample(robot, index, s);
    let Some(j) = StructureMatrix::at(&pulleys, s.position) else { return calm };
    let z = Zonotope::of_robot(&j, robot).eroded(wind);
    let c = z.capability(V3::from(required_force(robot, s.acceleration)));
    if !c.margin.is_finite() {
        return calm;
    }
    let feasible = c.margin >= 0.0;
    let mut tensions: Option<Vec<f64>> = None;
    if feasible {
        for d in crate::wind::winch_directions() {
            let blown = Robot { external_force: robot.external_force + DVec3::new(wind * d[0], wind * d[1], 0.0), ..robot.clone() };
            // Within the margin band a direction may fail the λ test the
            // disc test passes: it then adds no tensions.
            if let Some(t) = solve(&blown, s.position, s.acceleration).ok().and_then(|sol| sol.min_norm_tensions()) {
                let e = tensions.get_or_insert(t.to_vec());
                (0..4).for_each(|i| e[i] = e[i].max(t[i]));
            }
        }
    }
    let limit = LimitCode(c.code as u8).describe();
    SampleCheck {
        feasible,
        reason: (!feasible).then(|| format!("the wind ({wind:.1} N) from some direction puts the required force {:.2} N outside the cables' reach ({limit})", -c.margin)),
        tensions_n: tensions,
        margin_n: Some(c.margin),
        margin_m_s2: Some(c.margin / robot.mass),
        limit: Some(limit),
        ..calm
    }
}

/// Check every sample of a move.
pub fn check(robot: &Robot, trajectory: &Trajectory) -> PathReport {
    check_in_wind(robot, None, trajectory)
}

/// [`check`] in a wind, when one blows.
pub fn check_in_wind(robot: &Robot, wind: Option<crate::wind::Wind>, trajectory: &Trajectory) -> PathReport {
    let sag = robot.model().is_heavy().then(|| crate::physics::sagging::SagEvaluator::new_with_acceleration(robot, 0.0));
    let checks: Vec<SampleCheck> = trajectory
        .samples
        .iter()
        .enumerate()
        .map(|(i, s)| match (wind, &sag) {
            (_, Some(e)) => check_sample_sagging(e, robot, i, s),
            (Some(w), None) => check_sample_in_wind(robot, w.force_n, i, s),
            (None, None) => check_sample(robot, i, s),
        })
        .collect();
    let first_infeasible = checks.iter().position(|c| !c.feasible);
    let min_step = trajectory.samples.windows(2).map(|w| w[1].t - w[0].t).min_by(f64::total_cmp);
    let min_margin = checks.iter().filter_map(|c| c.margin_n.map(|m| (m, c.index))).min_by(|a, b| a.0.total_cmp(&b.0));
    let max_tension = checks
        .iter()
        .filter_map(|c| c.tensions_n.clone().map(|t| (c.index, t)))
        .flat_map(|(i, t)| t.into_iter().enumerate().map(move |(cable, v)| (v, cable + 1, i)))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    PathReport {
        cables: robot.cables(),
        samples: checks.len(),
        accelerations: if trajectory.accelerations_given { "given in the file" } else { "by finite differences of the positions" },
        feasible_samples: checks.iter().filter(|c| c.feasible).count(),
        first_infeasible,
        infeasible_windows: infeasible_windows(&checks),
        min_margin_n: min_margin.map(|m| m.0),
        min_margin_index: min_margin.map(|m| m.1),
        max_tension_n: max_tension.map(|m| m.0),
        max_tension_cable: max_tension.map(|m| m.1),
        max_tension_index: max_tension.map(|m| m.2),
        max_acceleration_m_s2: trajectory.samples.iter().map(|s| s.acceleration.length()).fold(0.0, f64::max),
        min_step_s: min_step,
        noise_m_s2_per_mm: if trajectory.accelerations_given { None } else { min_step.map(|dt| 4.0 * 1e-3 / (dt * dt)) },
        below_ground_samples: trajectory.samples.iter().filter(|s| s.position.z < 0.0).count(),
        tension_min_n: robot.tension_min,
        tension_max_n: robot.tension_max,
        cable_limits_n: robot.cable_limits.as_ref().and_then(|c| {
            let same = |v: &[f64]| v.iter().all(|x| *x == v[0]);
            (!(same(&c.min) && same(&c.max))).then(|| c.min.iter().zip(&c.max).map(|(lo, hi)| [*lo, *hi]).collect())
        }),
        wind_n: wind.map(|w| w.force_n),
        cable_linear_density_kg_m: robot.model().is_heavy().then_some(robot.cable.linear_density),
        checks,
    }
}

impl PathReport {
    /// One row per sample.
    pub fn to_csv(&self) -> String {
        let lengths = self.checks.iter().any(|c| c.arc_lengths_m.is_some());
        let m = self.cables;
        let columns = |f: &dyn Fn(usize) -> String| (1..=m).map(f).collect::<Vec<_>>().join(",");
        let mut out = format!(
            "index,t_s,x_m,y_m,z_m,ax_m_s2,ay_m_s2,az_m_s2,feasible,{},margin_n,margin_m_s2,limit,reason",
            columns(&|i| format!("t{i}_n"))
        );
        // Heavy cables: the lengths to command, after the straight schema.
        out.push_str(&if lengths { format!(",{}\n", columns(&|i| format!("L{i}_m"))) } else { "\n".into() });
        let opt = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
        let values = |v: &Option<Vec<f64>>| v.as_ref().map_or_else(|| vec![String::new(); m], |t| t.iter().map(|v| v.to_string()).collect()).join(",");
        for c in &self.checks {
            out.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},\"{}\",\"{}\"",
                c.index,
                c.t_s,
                c.position_m[0],
                c.position_m[1],
                c.position_m[2],
                c.acceleration_m_s2[0],
                c.acceleration_m_s2[1],
                c.acceleration_m_s2[2],
                c.feasible,
                values(&c.tensions_n),
                opt(c.margin_n),
                opt(c.margin_m_s2),
                c.limit.clone().unwrap_or_default(),
                c.reason.clone().unwrap_or_default()
            ));
            if lengths {
                out.push_str(&format!(",{}", values(&c.arc_lengths_m)));
            }
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples(f: impl Fn(f64) -> DVec3, times: &[f64]) -> Vec<Sample> {
        times.iter().map(|&t| Sample { t, position: f(t), acceleration: DVec3::ZERO }).collect()
    }

    #[test]
    fn second_differences_are_exact_for_parabolas_on_uneven_steps() {
        let f = |t: f64| DVec3::new(1.5 * t * t - t, -0.25 * t * t, 3.0 + 2.0 * t);
        let s = samples(f, &[0.0, 0.1, 0.35, 0.4, 0.9, 1.0]);
        let accelerations = finite_difference_accelerations(&s);
        assert_eq!(accelerations.len(), s.len());
        for a in accelerations {
            assert!((a - DVec3::new(3.0, -0.5, 0.0)).length() < 1e-9, "{a}");
        }
    }

    #[test]
    fn second_differences_converge_at_second_order_for_a_circle() {
        // x = R cos ωt: |Ẍ| = R ω².
        let (r, w) = (5.0, 1.3);
        let error = |h: f64| {
            let times: Vec<f64> = (0..=(2.0 / h) as usize).map(|i| i as f64 * h).collect();
            let s = samples(|t| DVec3::new(r * (w * t).cos(), r * (w * t).sin(), 5.0), &times);
            let a = finite_difference_accelerations(&s);
            (1..s.len() - 1).map(|i| (a[i] + (s[i].position - DVec3::new(0.0, 0.0, 5.0)) * w * w).length()).fold(0.0, f64::max)
        };
        let (e1, e2) = (error(0.02), error(0.01));
        assert!(e1 < 1e-3 && (e1 / e2 - 4.0).abs() < 0.2, "errors {e1}, {e2}");
    }
}
