//! Robot configuration files (TOML), `--set key=value` overrides, and their
//! validation into the [`Scenario`] every command runs on.
//!
//! The flow is: source text → TOML table → overrides applied → integers
//! widened to floats → typed [`Config`] (unknown keys rejected) → validated
//! [`Scenario`]. Nothing downstream sees an unvalidated number.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::geometry::{Motion, Robot};

/// The paper's Table 1 robot, shipped as `assets/table1.toml`.
pub const TABLE1_TOML: &str = include_str!("../../assets/table1.toml");

/// Grids larger than this many nodes are refused before any memory is
/// touched, whatever the machine (2^36 ≈ 6.9·10^10 nodes).
pub const MAX_GRID_NODES: f64 = (1u64 << 36) as f64;

/// Minimum distance between two pulleys, m.
const MIN_PULLEY_DISTANCE: f64 = 1e-6;

/// The largest t_max accepted, as a multiple of the load's force scale
/// ([`Robot::force_scale`]). The capacity margin and a_max subtract sums of
/// t_max-sized terms; their f64 rounding is ~10⁻¹⁶·t_max per term, so up to
/// 10⁷× the scale it stays below 10⁻⁸ of the loads (Table 1: t_max ≤
/// 2.597·10⁹ N, margins within 10⁻⁶ N of a direct face computation,
/// `tests/input_limits.rs`). Beyond it the margins would be wrong (at
/// 10²⁰ N they read 0), so such a t_max is refused: for a winch without a
/// practical limit, the largest accepted value gives the same workspace.
pub const MAX_TENSION_RATIO: f64 = 1e7;

/// The largest pulley or grid coordinate accepted, m. Ten kilometres is far
/// beyond any rig; beyond it the cables of a rig of stadium width become so
/// nearly parallel that the structure matrix loses its rank in f64 (masts of
/// 10⁹ m read as "rank J < 3") and the answers would be wrong.
pub const MAX_COORDINATE_M: f64 = 1e4;

/// The configuration file schema. Key names are a stable contract.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub robot: RobotSection,
    pub motion: MotionSection,
    #[serde(default)]
    pub grid: GridSection,
    /// What stands around the rig: the pitch, the stands, the working heights.
    #[serde(default, skip_serializing_if = "SiteSection::is_empty")]
    pub site: SiteSection,
    /// A wind load on the platform (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind: Option<crate::wind::WindSection>,
    /// The cable model (absent: straight massless cables).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cables: Option<crate::cables::CablesSection>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// H, m: square rig with pulleys at (±B/2, ±B/2, H).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mast_height: Option<f64>,
    /// B, m: distance between adjacent masts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mast_spacing: Option<MastSpacing>,
    /// (x, y) of the centre of the mast rectangle, m, in the site's own
    /// (stadium) coordinates; default (0, 0). Only with mast_spacing:
    /// explicit pulleys are already in the site's coordinates.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre: Option<[f64; 2]>,
    /// Explicit pulley exit points instead of H/B, m: one per cable, 3 to
    /// 16 of them (a square or rectangular rig has four).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pulleys: Option<Vec<[f64; 3]>>,
    pub mass: f64,
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// N: one number for all cables, or one per cable `[t1, t2, …]`.
    pub tension_min: TensionLimit,
    /// The winches' rated tension, N: with `safety_factor`, cables are
    /// held to tension_max / safety_factor. One number or one per cable.
    pub tension_max: TensionLimit,
    /// Safety factor on the winches (≥ 1; default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_factor: Option<f64>,
    #[serde(default)]
    pub external_force: [f64; 3],
}

/// A tension limit: one number for all cables, or `[t1, t2, …]`, cable
/// i's (cables numbered by pulley, one value per pulley).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum TensionLimit {
    All(f64),
    PerCable(Vec<f64>),
}

impl From<f64> for TensionLimit {
    fn from(v: f64) -> Self {
        TensionLimit::All(v)
    }
}

impl TensionLimit {
    /// Cable i's value for a rig of `m` cables (an array's own values,
    /// whatever its length: validation checks it against the pulleys).
    pub fn cables(&self, m: usize) -> Vec<f64> {
        match self {
            TensionLimit::All(v) => vec![*v; m],
            TensionLimit::PerCable(v) => v.clone(),
        }
    }

    /// The one value for all cables, if it is one number.
    pub fn scalar(&self) -> Option<f64> {
        match self {
            TensionLimit::All(v) => Some(*v),
            TensionLimit::PerCable(_) => None,
        }
    }
}

impl<'de> Deserialize<'de> for TensionLimit {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Limit;
        impl<'de> serde::de::Visitor<'de> for Limit {
            type Value = TensionLimit;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("one number (all cables) or an array of numbers (one per cable, in pulley order), N")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<TensionLimit, E> {
                Ok(TensionLimit::All(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<TensionLimit, E> {
                Ok(TensionLimit::All(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<TensionLimit, E> {
                Ok(TensionLimit::All(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<TensionLimit, A::Error> {
                let mut values = Vec::new();
                while let Some(v) = seq.next_element::<f64>()? {
                    values.push(v);
                }
                if values.is_empty() {
                    return Err(serde::de::Error::invalid_length(0, &self));
                }
                Ok(TensionLimit::PerCable(values))
            }
        }
        d.deserialize_any(Limit)
    }
}

/// The distance between the masts: one number B for the paper's square rig
/// (pulleys at (±B/2, ±B/2, H)), or `[width, depth]` for a rectangle
/// (pulleys at (±width/2, ±depth/2, H)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum MastSpacing {
    Square(f64),
    Rectangle([f64; 2]),
}

impl<'de> Deserialize<'de> for MastSpacing {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Spacing;
        impl<'de> serde::de::Visitor<'de> for Spacing {
            type Value = MastSpacing;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("one number B (a square rig) or [width, depth] (a rectangle), m")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<MastSpacing, E> {
                Ok(MastSpacing::Square(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<MastSpacing, E> {
                Ok(MastSpacing::Square(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<MastSpacing, A::Error> {
                let mut sides = Vec::new();
                while let Some(v) = seq.next_element::<f64>()? {
                    sides.push(v);
                }
                match sides[..] {
                    [w, d] => Ok(MastSpacing::Rectangle([w, d])),
                    _ => Err(serde::de::Error::invalid_length(sides.len(), &self)),
                }
            }
        }
        d.deserialize_any(Spacing)
    }
}

impl MastSpacing {
    /// (width along x, depth along y), m.
    pub fn sides(self) -> (f64, f64) {
        match self {
            MastSpacing::Square(b) => (b, b),
            MastSpacing::Rectangle([w, d]) => (w, d),
        }
    }

    /// "B = 50 m" or "60 × 40 m".
    pub fn describe(self) -> String {
        match self {
            MastSpacing::Square(b) => format!("B = {b} m"),
            MastSpacing::Rectangle([w, d]) => format!("{w} × {d} m"),
        }
    }
}

/// The site around the rig, in the rig's coordinates (m): drawn on every plan
/// view and measured by the coverage sections. Nothing here changes the
/// physics.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SiteSection {
    /// The venue's name, for titles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The pitch's length along x and width along y, m (e.g. [105, 68]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch: Option<[f64; 2]>,
    /// The pitch's centre (x, y), m; default: under the centre of the pulleys.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_centre: Option<[f64; 2]>,
    /// Stand outlines, each a polygon of (x, y) corners, m.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stands: Vec<Vec<[f64; 2]>>,
    /// Heights (m) at which `run` measures the coverage; default: the
    /// ground, a third and two thirds of the mast height.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub working_heights: Option<Vec<f64>>,
}

impl SiteSection {
    pub fn is_empty(&self) -> bool {
        *self == SiteSection::default()
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSection {
    pub acceleration: f64,
    /// Half-widths (a_x, a_y, a_z) of an acceleration box, m/s²: the
    /// acceleration-set workspace then holds the poses that sustain every
    /// acceleration in [−a_x, a_x]×[−a_y, a_y]×[−a_z, a_z].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration_box: Option<[f64; 3]>,
    /// Acceleration vectors, m/s², the acceleration-set workspace must also
    /// sustain (e.g. a camera move's).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub acceleration_list: Vec<[f64; 3]>,
}

/// Most listed accelerations a config may hold (each is tested at every
/// node; a camera move's samples are reduced to few distinct ones).
pub const MAX_LISTED_ACCELERATIONS: usize = 65_536;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSection {
    #[serde(default = "default_spacing")]
    pub spacing: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<[f64; 2]>,
}

impl Default for GridSection {
    fn default() -> Self {
        GridSection { spacing: default_spacing(), x: None, y: None, z: None }
    }
}

fn default_gravity() -> f64 {
    9.8
}

fn default_spacing() -> f64 {
    0.5
}

pub use crate::scenario::{Rig, Scenario};

pub(crate) mod validate;

/// A configuration value that breaks one of the model's invariants (the
/// message names the key); [`Error::ConfigInvalid`] adds where the
/// configuration came from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct Invalid(pub String);

/// One `--set key=value` override, e.g. `robot.mast_height=4`.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    pub path: Vec<String>,
    pub value: toml::Value,
    raw: String,
}

impl std::str::FromStr for Override {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self, Error> {
        let bad = |why: &str| Error::Override { raw: s.to_string(), message: why.to_string() };
        let (key, value) = s.split_once('=').ok_or_else(|| bad("expected key=value"))?;
        let key = key.trim();
        let path: Vec<String> = key.split('.').map(|p| p.trim().to_string()).collect();
        if path.iter().any(|p| p.is_empty()) {
            return Err(bad("the key must be dotted names such as robot.mast_height"));
        }
        // Parse the right-hand side as a TOML value: numbers, arrays, booleans.
        let doc = format!("v = {}", value.trim());
        let value = doc
            .parse::<toml::Table>()
            .ok()
            .and_then(|mut t| t.remove("v"))
            .ok_or_else(|| {
                // Text is a TOML string: in double quotes, kept by the shell in single ones.
                let text = value.trim().replace('\\', "\\\\").replace('"', "\\\"");
                let example = if text.contains('\'') { format!("{key}=\"{text}\", in quotes your shell keeps") } else { format!("--set '{key}=\"{text}\"'") };
                bad(&format!("the value is not a TOML value (a number like 4.5, an array like [0.0, 10.0], or text in double quotes); to set text, quote it: {example}"))
            })?;
        Ok(Override { path, value, raw: s.to_string() })
    }
}

impl Override {
    /// An override from a dotted key and a TOML value (study files).
    pub fn new(key: &str, value: toml::Value) -> Result<Self, String> {
        let path: Vec<String> = key.split('.').map(|p| p.trim().to_string()).collect();
        if path.iter().any(|p| p.is_empty()) {
            return Err(format!("`{key}` is not a dotted key such as robot.mast_height"));
        }
        Ok(Override { raw: format!("{key}={value}"), path, value })
    }

    /// The key as written, e.g. `robot.mast_height`.
    pub fn key(&self) -> String {
        self.path.join(".")
    }

    fn apply(&self, table: &mut toml::Table) -> Result<(), Error> {
        let (last, parents) = self.path.split_last().expect("path is non-empty by construction");
        let mut node = table;
        for part in parents {
            let entry = node.entry(part.clone()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            node = entry.as_table_mut().ok_or_else(|| Error::Override {
                raw: self.raw.clone(),
                message: format!("`{part}` is a value, not a section"),
            })?;
        }
        node.insert(last.clone(), self.value.clone());
        Ok(())
    }
}

/// Where a configuration comes from (for error messages).
#[derive(Debug, Clone)]
pub enum Source<'a> {
    /// The built-in Table 1 robot.
    Default,
    /// A TOML file on disk.
    File(&'a Path),
    /// TOML text with a name to report.
    Text { name: &'a str, text: &'a str },
}

impl Source<'_> {
    fn name(&self) -> String {
        match self {
            Source::Default => "built-in Table 1 robot".to_string(),
            Source::File(p) => p.display().to_string(),
            Source::Text { name, .. } => name.to_string(),
        }
    }
}

/// Load, override and validate a configuration.
pub fn load(source: Source<'_>, overrides: &[Override]) -> Result<Scenario, Error> {
    let (config, origin) = parse(source, overrides)?;
    let scenario = config.validate().map_err(|message| Error::ConfigInvalid { origin: origin.clone(), message: message.0 })?;
    scenario.check_cables_can_hang().map_err(|message| Error::ConfigInvalid { origin, message: message.0 })?;
    Ok(scenario)
}

/// Load and validate only the rig and motion (for single-pose commands, which
/// need no grid).
pub fn load_rig(source: Source<'_>, overrides: &[Override]) -> Result<(Rig, Robot, Motion), Error> {
    let (config, origin) = parse(source, overrides)?;
    // The grid's and site's values are checked too (a command that needs
    // no grid still refuses a config that says grid.spacing = 0), not the
    // grid's size, which such a command never allocates.
    let rig = config.validate_rig().map_err(|message| Error::ConfigInvalid { origin: origin.clone(), message: message.0 })?;
    config.validate_values_beyond_the_rig(&rig.1).map_err(|message| Error::ConfigInvalid { origin, message: message.0 })?;
    Ok(rig)
}

/// Source text → TOML table → overrides → integers widened → typed config.
/// Returns the config and a description of where it came from.
fn parse(source: Source<'_>, overrides: &[Override]) -> Result<(Config, String), Error> {
    let name = source.name();
    let origin = if overrides.is_empty() { name.clone() } else { format!("{name} with overrides") };
    let text = match &source {
        Source::Default => TABLE1_TOML.to_string(),
        Source::File(p) => std::fs::read_to_string(p)
            .map_err(|e| Error::ConfigRead { path: p.to_path_buf(), source: e })?,
        Source::Text { text, .. } => text.to_string(),
    };
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| Error::ConfigSyntax { origin: name.clone(), message: describe_toml_error(&text, &e) })?;
    for o in overrides {
        o.apply(&mut table)?;
    }
    widen_integers(&mut table);
    let config = Config::deserialize(toml::Value::Table(table))
        .map_err(|e| Error::ConfigSchema { origin: origin.clone(), message: plain_schema_message(&one_line(&e.to_string())) })?;
    Ok((config, origin))
}

/// serde's message without the Rust type names it carries ("expected
/// struct RobotSection in `robot`" reads "expected a table of keys
/// ([robot] …) in `robot`").
fn plain_schema_message(message: &str) -> String {
    let mut out = String::new();
    let mut rest = message;
    while let Some(at) = rest.find("struct ") {
        out.push_str(&rest[..at]);
        let after = &rest[at + "struct ".len()..];
        let end = after.find(|c: char| !c.is_alphanumeric()).unwrap_or(after.len());
        out.push_str("a table of keys (a [section] or { key = value, … })");
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// "line L, column C: message" in one line (toml's own Display draws a
/// multi-line source excerpt).
pub(crate) fn describe_toml_error(text: &str, e: &toml::de::Error) -> String {
    let message = one_line(e.message());
    match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!("line {line}, column {column}: {message}")
        }
        None => message,
    }
}

/// Every number in a cablespace config is real-valued: let users write `15`
/// for `15.0`, in files and in `--set`.
fn widen_integers(table: &mut toml::Table) {
    fn widen(v: &mut toml::Value) {
        match v {
            toml::Value::Integer(i) => *v = toml::Value::Float(*i as f64),
            toml::Value::Array(a) => a.iter_mut().for_each(widen),
            toml::Value::Table(t) => t.iter_mut().for_each(|(_, v)| widen(v)),
            _ => {}
        }
    }
    table.iter_mut().for_each(|(_, v)| widen(v));
}

/// Parse a list of values: `start:stop:step` (stop included when it is a
/// whole number of steps away, within 1e-9 of a step) or comma-separated
/// numbers, e.g. `1:15:0.5` or `4,8,15`.
pub fn parse_values(s: &str) -> Result<Vec<f64>, String> {
    let number = |t: &str| t.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| format!("`{t}` is not a finite number"));
    let parts: Vec<&str> = s.split(':').collect();
    let values = match parts[..] {
        [start, stop, step] => {
            let (start, stop, step) = (number(start)?, number(stop)?, number(step)?);
            if step <= 0.0 {
                return Err(format!("the step of `{s}` must be positive"));
            }
            if stop < start {
                return Err(format!("`{s}` is empty: stop is below start"));
            }
            let n = ((stop - start) / step + 1e-9).floor();
            if n > 1e6 {
                return Err(format!("`{s}` has {n:.0} values; at most a million"));
            }
            // start + i·step, rounded to the decimals the range was written
            // with, so 0.1:0.3:0.1 gives 0.3 and not 0.30000000000000004.
            let decimals = |t: &str| t.trim().split_once('.').map_or(0, |(_, d)| d.trim_end_matches(|c: char| !c.is_ascii_digit()).len());
            let places = decimals(parts[0]).max(decimals(parts[2]));
            (0..=n as usize)
                .map(|i| {
                    let v = start + i as f64 * step;
                    if places <= 12 && !parts[0].contains(['e', 'E']) && !parts[2].contains(['e', 'E']) {
                        format!("{v:.places$}").parse().unwrap_or(v)
                    } else {
                        v
                    }
                })
                .collect()
        }
        [_] => s.split(',').map(number).collect::<Result<Vec<_>, _>>()?,
        _ => return Err(format!("`{s}` is neither start:stop:step nor a comma-separated list")),
    };
    if values.is_empty() {
        return Err(format!("`{s}` gives no values"));
    }
    Ok(values)
}

/// A number as a person would write it: plain, or in exponent form when
/// very large or small.
pub fn num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) { format!("{v}") } else { format!("{v:e}") }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn set(s: &str) -> Override {
        s.parse().unwrap()
    }

    #[test]
    fn value_lists_and_ranges_parse() {
        assert_eq!(parse_values("1:2:0.5").unwrap(), vec![1.0, 1.5, 2.0]);
        assert_eq!(parse_values("4,8,15").unwrap(), vec![4.0, 8.0, 15.0]);
        assert_eq!(parse_values("1:15:0.5").unwrap().len(), 29);
        assert_eq!(parse_values("0.1:0.3:0.1").unwrap(), vec![0.1, 0.2, 0.3]);
        for bad in ["1:0:1", "1:2:0", "1:2", "a,b", "1:2:-1", ""] {
            assert!(parse_values(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn default_is_table1() {
        let s = load(Source::Default, &[]).unwrap();
        assert_eq!(s.robot.pulleys[0], DVec3::new(25.0, 25.0, 15.0));
        assert_eq!(s.robot.mass, 26.5);
        assert_eq!((s.robot.tension_min, s.robot.tension_max), (10.0, 980.0));
        assert_eq!(s.motion.acceleration, 2.0);
        assert_eq!((s.grid.nx, s.grid.ny, s.grid.nz), (101, 101, 31));
        assert_eq!(s.grid.origin, DVec3::new(-25.0, -25.0, 0.0));
    }

    #[test]
    fn overrides_accept_integers_and_arrays() {
        let s = load(Source::Default, &[set("robot.mast_height=4"), set("grid.x=[-10, 10]"), set("grid.spacing=1")]).unwrap();
        assert_eq!(s.robot.pulleys[2].z, 4.0);
        assert_eq!(s.grid.nx, 21);
        assert_eq!(s.grid.nz, 5);
    }

    #[test]
    fn unknown_key_is_named() {
        let e = load(Source::Default, &[set("robot.mast_heigth=4")]).unwrap_err().to_string();
        assert!(e.contains("mast_heigth"), "{e}");
    }

    #[test]
    fn effective_config_round_trips() {
        let s = load(Source::Default, &[set("robot.mass=30")]).unwrap();
        let text = s.config().to_toml();
        let again = load(Source::Text { name: "round-trip", text: &text }, &[]).unwrap();
        assert_eq!(s, again);
    }

    /// The site and the rig's centre: read, echoed, and refused with the key
    /// named when they make no sense.
    #[test]
    fn sites_and_centres_are_validated() {
        let s = load(Source::Default, &[set("robot.centre=[10, -5]"), set("site.pitch=[40, 20]"), set("site.working_heights=[2, 5]")]).unwrap();
        assert_eq!(s.robot.pulleys[0], DVec3::new(35.0, 20.0, 15.0));
        assert_eq!(s.site.pitch.unwrap().x_m, [-10.0, 30.0]);
        assert_eq!(s.grid.origin, DVec3::new(-15.0, -30.0, 0.0), "the grid follows the pulleys");
        let again = load(Source::Text { name: "echo", text: &s.config().to_toml() }, &[]).unwrap();
        assert_eq!(s, again);
        for (bad, key) in [
            ("site.pitch=[0, 68]", "site.pitch[0]"),
            ("site.pitch_centre=[1, 2]", "site.pitch_centre"),
            ("site.stands=[[[0, 0], [1, 1]]]", "site.stands[0]"),
            ("site.stands=[[[0, 0], [1, 1], [1e9, 0]]]", "site.stands[0][2][0]"),
            ("site.working_heights=[]", "site.working_heights"),
            ("site.working_heights=[1, nan]", "site.working_heights[1]"),
            ("site.name=\"\"", "site.name"),
            ("robot.centre=[inf, 0]", "robot.centre[0]"),
        ] {
            let e = load(Source::Default, &[set(bad)]).unwrap_err().to_string();
            assert!(e.contains(key), "{bad}: {e}");
        }
        let text = "[robot]\npulleys = [[1, 1, 5], [-1, 1, 5], [-1, -1, 5], [1, -1, 5]]\ncentre = [1, 1]\nmass = 1\ntension_min = 1\ntension_max = 100\n[motion]\nacceleration = 1\n";
        let e = load(Source::Text { name: "t", text }, &[]).unwrap_err().to_string();
        assert!(e.contains("robot.centre"), "{e}");
    }

    #[test]
    fn spacing_that_does_not_divide_the_extent_keeps_nodes_inside() {
        let s = load(Source::Default, &[set("grid.spacing=0.3")]).unwrap();
        let last = s.grid.node(s.grid.nx - 1, 0, 0).x;
        assert!(last <= 25.0 + 1e-9 && last > 25.0 - 0.3, "{last}");
    }
}
