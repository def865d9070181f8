//! Study files: a base robot and the variants to run on it, as sweep axes
//! (lists or `start:stop:step` ranges over any config key, cartesian
//! product) or an explicit list.
//!
//! ```toml
//! [study]
//! name = "mast-height"
//! outputs = ["footprint"]        # per variant, besides the summary: footprint, volume, sections, isotropic, capability, winch, coverage
//! footprint_spacing = 0.1        # m, for "footprint" (and "coverage"'s sections)
//! working_heights = [0, 5, 10]   # m, for "coverage" (else each variant's site.working_heights, else 0, H/3, 2H/3)
//! formats = ["npy"]              # for "volume"
//!
//! [base]
//! config = "table1"              # the built-in robot, or a TOML file relative to the study
//! set = { "grid.spacing" = 0.5 } # overrides for every variant
//!
//! [sweep]
//! "robot.mast_height" = "1:15:0.5"   # or a list: [4, 8, 15]
//!
//! # or instead of [sweep]:
//! # [[variant]]
//! # "robot.mass" = 30
//! # "motion.acceleration" = 3
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::config::{self, Override, Scenario, Source};
use crate::error::{Error, Result};
use crate::export::Format;

/// What a variant produces besides its summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Output {
    /// Ground footprint metrics (`footprint_spacing` grid at z = 0).
    Footprint,
    /// The volume files in `formats`.
    Volume,
    /// The section figures and data (no footprint sweep).
    Sections,
    /// The isotropic dynamic workspace (bit 7) and its counts.
    Isotropic,
    /// The capability map (a_max) and limit codes: summary figures, and
    /// `capability.*`/`limit.*` with "volume".
    Capability,
    /// Winch sizing: summary figures, and `winch.*` with "volume".
    Winch,
    /// Coverage at working heights, as `cablespace coverage` measures it:
    /// `coverage.{csv,json,png,svg}` per variant and its figures per height
    /// in the results.
    Coverage,
}

/// A variant's coverage sections: the heights and the spacing, resolved
/// as `cablespace coverage` resolves them for the variant's robot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoveragePlan {
    pub heights: Vec<f64>,
    pub spacing_m: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    study: StudySection,
    #[serde(default)]
    base: BaseSection,
    #[serde(default)]
    sweep: Option<toml::Table>,
    #[serde(default)]
    variant: Option<Vec<toml::Table>>,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudySection {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    outputs: Vec<Output>,
    /// Absent: 0.1 m for footprints, and `coverage`'s default for coverage.
    #[serde(default)]
    footprint_spacing: Option<f64>,
    #[serde(default = "default_formats")]
    formats: Vec<Format>,
    /// The coverage output's heights: a list, or a `start:stop:step` range.
    #[serde(default)]
    working_heights: Option<toml::Value>,
}

/// The footprint grid's spacing when the study gives none, m.
const DEFAULT_FOOTPRINT_SPACING: f64 = 0.1;

fn default_formats() -> Vec<Format> {
    vec![Format::Npy]
}

#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct BaseSection {
    #[serde(default)]
    config: Option<String>,
    #[serde(default)]
    set: toml::Table,
}

/// A parsed, expanded and validated study.
#[derive(Debug, Clone)]
pub struct Study {
    pub name: String,
    pub description: String,
    pub outputs: Vec<Output>,
    pub footprint_spacing: f64,
    pub formats: Vec<Format>,
    /// The robot every variant starts from, in words: the built-in Table 1
    /// robot or the robot file, with the overrides on it (`[base] set`,
    /// then `--set`) as `key = value`.
    pub base: String,
    /// The keys that vary, in file order (the CSV's input columns).
    pub keys: Vec<String>,
    pub variants: Vec<Variant>,
}

/// One variant: its inputs, its validated scenario and its identity.
#[derive(Debug, Clone)]
pub struct Variant {
    /// Position in the study (0-based).
    pub index: usize,
    /// The values of the study's keys, as TOML values.
    pub inputs: Vec<(String, toml::Value)>,
    pub scenario: Scenario,
    /// SHA-256 (hex, 16 digits) of everything that determines its results:
    /// the effective configuration and the study's output settings.
    pub hash: String,
    /// Its coverage sections, with the `coverage` output.
    pub coverage: Option<CoveragePlan>,
}

/// A problem with the study file itself, worded as one ("study file
/// s.toml is invalid: …"), not as a robot config. The error enum has no
/// study variant; `Range` (a user error, exit 2, no flag hint) carries the
/// message as it is.
fn study_error(path: &Path, what: &str, message: impl std::fmt::Display) -> Error {
    Error::Study(format!("study file {} {what}: {message}", path.display()))
}

fn invalid(path: &Path, message: impl std::fmt::Display) -> Error {
    study_error(path, "is invalid", message)
}

/// The unit of a config key's value, for axis labels and table headings
/// (`robot.tension_max` → `N`); None for unknown or unitless keys.
pub fn key_unit(key: &str) -> Option<&'static str> {
    const UNITS: [(&str, &str); 23] = [
        ("robot.mast_height", "m"),
        ("robot.mast_spacing", "m"),
        ("robot.centre", "m"),
        ("robot.pulleys", "m"),
        ("robot.mass", "kg"),
        ("robot.gravity", "m/s²"),
        ("robot.tension_min", "N"),
        ("robot.tension_max", "N"),
        ("robot.external_force", "N"),
        ("motion.acceleration", "m/s²"),
        ("motion.acceleration_box", "m/s²"),
        ("motion.acceleration_list", "m/s²"),
        ("grid.spacing", "m"),
        ("grid.x", "m"),
        ("grid.y", "m"),
        ("grid.z", "m"),
        ("cables.linear_density", "kg/m"),
        ("cables.axial_stiffness", "N"),
        ("wind.speed", "m/s"),
        ("wind.drag_area", "m²"),
        ("wind.air_density", "kg/m³"),
        ("site.pitch", "m"),
        ("site.working_heights", "m"),
    ];
    UNITS.iter().find(|(k, _)| *k == key).map(|(_, u)| *u)
}

/// A config key with its unit, `robot.tension_max (N)`; an unknown key as
/// it is.
pub fn key_label(key: &str) -> String {
    match key_unit(key) {
        Some(unit) => format!("{key} ({unit})"),
        None => key.to_string(),
    }
}

/// `key = value unit`, for a line or a point of a study (`robot.mass = 20 kg`).
pub fn key_value_label(key: &str, value: &str) -> String {
    match key_unit(key) {
        Some(unit) => format!("{key} = {value} {unit}"),
        None => format!("{key} = {value}"),
    }
}

/// Parse a study file and expand and validate every variant (so a bad
/// variant is reported before any work starts).
pub fn load(path: &Path) -> Result<Study> {
    load_with(path, &[])
}

/// [`load`] with `extra` overrides on the study's base (after its `[base]
/// set`, before each variant's own keys, so a swept key keeps its values):
/// `cablespace batch STUDY --set grid.spacing=0.25`.
pub fn load_with(path: &Path, extra: &[Override]) -> Result<Study> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Study(format!("cannot read study file {}: {e}", path.display())))?;
    let table: toml::Table =
        text.parse().map_err(|e: toml::de::Error| study_error(path, "is not valid TOML", config::describe_toml_error(&text, &e)))?;
    let file = StudyFile::deserialize(toml::Value::Table(table))
        .map_err(|e| study_error(path, "does not match the study schema", e.message().split_whitespace().collect::<Vec<_>>().join(" ")))?;
    let s = &file.study;
    let name_ok = !s.name.is_empty()
        && !s.name.starts_with('.')
        && s.name.chars().all(|c| c.is_ascii_alphanumeric() || "._-".contains(c));
    if !name_ok {
        return Err(invalid(path, format!("study.name `{}` must be letters, digits, `.`, `_` or `-`, not starting with `.` (it names the results directory)", s.name)));
    }
    if s.outputs.contains(&Output::Volume) && s.formats.is_empty() {
        return Err(invalid(path, "outputs has \"volume\" but formats is empty: give e.g. formats = [\"npy\"]"));
    }
    if let Some(spacing) = s.footprint_spacing
        && !(spacing.is_finite() && spacing > 0.0)
    {
        return Err(invalid(path, format!("study.footprint_spacing = {spacing} must be positive")));
    }
    let working_heights = working_heights(path, s)?;
    let base_path: Option<PathBuf> = match file.base.config.as_deref() {
        None | Some("table1") => None,
        Some(p) => Some(path.parent().unwrap_or(Path::new(".")).join(p)),
    };
    let mut base_overrides = table_overrides(path, &file.base.set)?;
    base_overrides.extend(extra.iter().cloned());
    let (keys, rows) = match (&file.sweep, &file.variant) {
        (Some(_), Some(_)) => return Err(invalid(path, "give either [sweep] or [[variant]], not both")),
        (Some(sweep), None) => sweep_rows(path, sweep)?,
        (None, Some(list)) => variant_rows(path, list)?,
        (None, None) => (Vec::new(), vec![Vec::new()]),
    };
    // A --set of a key the study varies would be silently overruled by
    // every variant: refused, naming it.
    if let Some(o) = extra.iter().find(|o| keys.contains(&o.key())) {
        return Err(invalid(
            path,
            format!("--set {}: the study varies {} itself, so every variant would overrule it; drop the --set or change the study's values", o.key(), o.key()),
        ));
    }
    let mut variants = Vec::with_capacity(rows.len());
    for (index, inputs) in rows.into_iter().enumerate() {
        let mut overrides = base_overrides.clone();
        for (key, value) in &inputs {
            overrides.push(Override::new(key, value.clone()).map_err(|e| invalid(path, e))?);
        }
        let source = match &base_path {
            Some(p) => Source::File(p),
            None => Source::Default,
        };
        let scenario = config::load(source, &overrides).map_err(|e| match e {
            Error::ConfigInvalid { message, .. } | Error::ConfigSchema { message, .. } => {
                let hint = if message.contains("expected an array") || message.contains("invalid type") {
                    " (to sweep a key whose value is an array, list arrays: [[0, 0, 10], [0, 0, 20]])"
                } else {
                    ""
                };
                invalid(path, format!("variant {index} ({}): {message}{hint}", describe_inputs(&inputs)))
            }
            other => other,
        })?;
        let coverage = match s.outputs.contains(&Output::Coverage) {
            false => None,
            true => Some(coverage_plan(&scenario, working_heights.as_deref(), s.footprint_spacing).map_err(|e| {
                invalid(path, format!("variant {index} ({}): coverage: {e}", describe_inputs(&inputs)))
            })?),
        };
        let hash = variant_hash(&scenario, s, coverage.as_ref());
        let effective = scenario.config();
        // Keys a variant does not set show the value it ran with.
        let inputs = keys
            .iter()
            .map(|k| {
                let v = inputs.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone());
                (k.clone(), v.or_else(|| effective.value_at(k)).unwrap_or(toml::Value::String(String::new())))
            })
            .collect();
        variants.push(Variant { index, inputs, scenario, hash, coverage });
    }
    let robot = match &base_path {
        None => "the built-in Table 1 robot".to_string(),
        Some(p) => format!("robot file {}", p.display()),
    };
    // A key set twice (`[base] set`, then `--set`) shows the value it ran with.
    let mut set: Vec<(String, String)> = Vec::new();
    for o in &base_overrides {
        match set.iter_mut().find(|(k, _)| *k == o.key()) {
            Some(entry) => entry.1 = o.value.to_string(),
            None => set.push((o.key(), o.value.to_string())),
        }
    }
    let set: Vec<String> = set.into_iter().map(|(k, v)| format!("{k} = {v}")).collect();
    let base = if set.is_empty() { robot } else { format!("{robot} with {}", set.join(", ")) };
    Ok(Study {
        name: s.name.clone(),
        description: s.description.clone(),
        outputs: s.outputs.clone(),
        footprint_spacing: s.footprint_spacing.unwrap_or(DEFAULT_FOOTPRINT_SPACING),
        formats: s.formats.clone(),
        base,
        keys,
        variants,
    })
}

/// `study.working_heights`, checked: 1 to `MAX_HEIGHTS` finite heights at
/// or above the ground, and only with the `coverage` output.
fn working_heights(path: &Path, s: &StudySection) -> Result<Option<Vec<f64>>> {
    use crate::sections::coverage::MAX_HEIGHTS;
    let Some(value) = &s.working_heights else { return Ok(None) };
    if !s.outputs.contains(&Output::Coverage) {
        return Err(invalid(path, "study.working_heights is given but outputs has no \"coverage\": add it, or drop the heights"));
    }
    let bad = |m: String| invalid(path, format!("study.working_heights: {m}"));
    let heights: Vec<f64> = match value {
        toml::Value::String(text) => config::parse_values(text).map_err(|e| bad(e.to_string()))?,
        toml::Value::Array(items) => items
            .iter()
            .map(|v| match v {
                toml::Value::Float(f) => Ok(*f),
                toml::Value::Integer(i) => Ok(*i as f64),
                other => Err(bad(format!("{other} is not a height in metres"))),
            })
            .collect::<Result<_>>()?,
        toml::Value::Float(f) => vec![*f],
        toml::Value::Integer(i) => vec![*i as f64],
        other => return Err(bad(format!("{other} is not a list of heights in metres"))),
    };
    if heights.is_empty() || heights.len() > MAX_HEIGHTS {
        return Err(bad(format!("{} heights: give 1 to {MAX_HEIGHTS}", heights.len())));
    }
    if let Some(z) = heights.iter().find(|z| !(z.is_finite() && **z >= 0.0)) {
        return Err(bad(format!("{z} m must be a finite height at or above the ground (z = 0)")));
    }
    Ok(Some(heights))
}

/// A variant's coverage sections as `cablespace coverage --heights …
/// --spacing …` takes them: the study's heights, else the robot's
/// `site.working_heights`, else the ground, H/3 and 2H/3; the study's
/// `footprint_spacing`, else 0.1 m (0.5 m with sagging cables); every
/// plane's grid validated.
fn coverage_plan(scenario: &Scenario, heights: Option<&[f64]>, spacing: Option<f64>) -> Result<CoveragePlan> {
    use crate::sections::coverage;
    let heights = coverage::heights_from(scenario, heights, "study.working_heights")?;
    let spacing_m = spacing.unwrap_or(scenario.robot.model().default_coverage_spacing());
    for z in &heights {
        coverage::plane_scenario(scenario, *z, spacing_m)?;
    }
    Ok(CoveragePlan { heights, spacing_m })
}

/// `key = value, …` for messages.
pub fn describe_inputs(inputs: &[(String, toml::Value)]) -> String {
    if inputs.is_empty() {
        return "the base robot".into();
    }
    inputs.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", ")
}

fn table_overrides(path: &Path, table: &toml::Table) -> Result<Vec<Override>> {
    table.iter().map(|(k, v)| Override::new(k, v.clone()).map_err(|e| invalid(path, e))).collect()
}

/// A sweep axis: a range string, a list, or a single value.
fn axis_values(path: &Path, key: &str, v: &toml::Value) -> Result<Vec<toml::Value>> {
    match v {
        toml::Value::String(s) => Ok(config::parse_values(s)
            .map_err(|e| invalid(path, format!("sweep.\"{key}\": {e}")))?
            .into_iter()
            .map(toml::Value::Float)
            .collect()),
        toml::Value::Array(a) if a.is_empty() => Err(invalid(path, format!("sweep.\"{key}\" has no values"))),
        toml::Value::Array(a) => Ok(a.clone()),
        other => Ok(vec![other.clone()]),
    }
}

type Rows = (Vec<String>, Vec<Vec<(String, toml::Value)>>);

fn sweep_rows(path: &Path, sweep: &toml::Table) -> Result<Rows> {
    let axes: Vec<(String, Vec<toml::Value>)> =
        sweep.iter().map(|(k, v)| Ok((k.clone(), axis_values(path, k, v)?))).collect::<Result<_>>()?;
    let total: usize = axes.iter().map(|(_, v)| v.len()).product();
    if total > 1_000_000 {
        return Err(invalid(path, format!("the sweep has {total} variants; at most a million")));
    }
    // Cartesian product, the last axis varying fastest.
    let mut rows: Vec<Vec<(String, toml::Value)>> = vec![Vec::new()];
    for (key, values) in &axes {
        rows = rows
            .into_iter()
            .flat_map(|row| {
                values.iter().map(move |v| {
                    let mut r = row.clone();
                    r.push((key.clone(), v.clone()));
                    r
                })
            })
            .collect();
    }
    Ok((axes.into_iter().map(|(k, _)| k).collect(), rows))
}

fn variant_rows(path: &Path, list: &[toml::Table]) -> Result<Rows> {
    if list.is_empty() {
        return Err(invalid(path, "[[variant]] list is empty"));
    }
    let mut keys: Vec<String> = Vec::new();
    for t in list {
        for k in t.keys() {
            if !keys.contains(k) {
                keys.push(k.clone());
            }
        }
    }
    let rows = list.iter().map(|t| t.iter().map(|(k, v)| (k.clone(), v.clone())).collect()).collect();
    Ok((keys, rows))
}

fn variant_hash(scenario: &Scenario, s: &StudySection, coverage: Option<&CoveragePlan>) -> String {
    // Without the coverage output the identity is what it always was, so
    // earlier results of such a study resume.
    #[derive(Serialize)]
    struct Identity<'a> {
        config: &'a config::Config,
        outputs: &'a [Output],
        footprint_spacing: f64,
        formats: &'a [Format],
        version: &'a str,
        #[serde(skip_serializing_if = "Option::is_none")]
        coverage: Option<&'a CoveragePlan>,
    }
    let config = scenario.config();
    let identity = Identity {
        config: &config,
        outputs: &s.outputs,
        footprint_spacing: s.footprint_spacing.unwrap_or(DEFAULT_FOOTPRINT_SPACING),
        formats: &s.formats,
        version: env!("CARGO_PKG_VERSION"),
        coverage,
    };
    let json = serde_json::to_string(&identity).unwrap_or_default();
    let digest = Sha256::digest(json.as_bytes());
    digest.iter().take(8).map(|b| format!("{b:02x}")).collect()
}

/// `i/n`: this worker runs the variants whose index is i modulo n.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}` is not a shard: write i/n with 0 ≤ i < n, e.g. 0/4");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    pub fn contains(&self, variant: usize) -> bool {
        variant % self.count == self.index
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn study(text: &str) -> Result<Study> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.toml");
        std::fs::write(&p, text).unwrap();
        load(&p)
    }

    #[test]
    fn sweeps_are_cartesian_products_in_file_order() {
        let s = study("[study]\nname = \"t\"\n[sweep]\n\"robot.mass\" = [20, 30]\n\"motion.acceleration\" = \"1:3:1\"\n").unwrap();
        assert_eq!(s.keys, ["robot.mass", "motion.acceleration"]);
        assert_eq!(s.variants.len(), 6);
        let v = &s.variants[4];
        assert_eq!((v.scenario.robot.mass, v.scenario.motion.acceleration), (30.0, 2.0));
        // Distinct configurations, distinct hashes.
        let mut hashes: Vec<_> = s.variants.iter().map(|v| v.hash.clone()).collect();
        hashes.sort();
        hashes.dedup();
        assert_eq!(hashes.len(), 6);
    }

    #[test]
    fn a_bad_variant_is_named_before_any_work() {
        let e = study("[study]\nname = \"t\"\n[[variant]]\n\"robot.mass\" = 20\n[[variant]]\n\"robot.mass\" = -1\n").unwrap_err().to_string();
        assert!(e.contains("variant 1") && e.contains("robot.mass = -1"), "{e}");
        let e = study("[study]\nname = \"t\"\n[sweep]\n\"robot.masss\" = [1]\n").unwrap_err().to_string();
        assert!(e.contains("masss"), "{e}");
    }

    /// Problems of the study file are named as the study file's, not a
    /// config's.
    #[test]
    fn study_file_errors_say_study_file() {
        let e = study("[study]\nname = \"t\"\n[[variant]]\n\"robot.mass\" = -1\n").unwrap_err().to_string();
        assert!(e.starts_with("study file ") && e.contains("s.toml is invalid: variant 0"), "{e}");
        assert!(!e.contains("config ("), "{e}");
        let e = study("[study\n").unwrap_err().to_string();
        assert!(e.starts_with("study file ") && e.contains("is not valid TOML"), "{e}");
        let e = study("[study]\nname = \"t\"\ncolour = 1\n").unwrap_err().to_string();
        assert!(e.starts_with("study file ") && e.contains("does not match the study schema"), "{e}");
        let e = load(Path::new("/nonexistent/nosuchstudy.toml")).unwrap_err();
        assert!(e.is_user_error());
        assert!(e.to_string().starts_with("cannot read study file /nonexistent/nosuchstudy.toml: "), "{e}");
    }

    #[test]
    fn known_keys_have_units() {
        assert_eq!(key_label("robot.tension_max"), "robot.tension_max (N)");
        assert_eq!(key_label("motion.acceleration"), "motion.acceleration (m/s²)");
        assert_eq!(key_label("cables.linear_density"), "cables.linear_density (kg/m)");
        assert_eq!(key_label("site.name"), "site.name");
        assert_eq!(key_value_label("robot.mass", "20"), "robot.mass = 20 kg");
        assert_eq!(key_value_label("robot.anything", "1"), "robot.anything = 1");
    }

    #[test]
    fn shards_partition_the_variants() {
        let s: Shard = "1/3".parse().unwrap();
        assert_eq!((0..9).filter(|&i| s.contains(i)).collect::<Vec<_>>(), [1, 4, 7]);
        for bad in ["3/3", "1", "a/b", "0/0"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
