//! Property tests of everything a user types: config text, `--set`
//! overrides, value ranges, shard specs. Any input gives a value or an
//! error, never a panic, and valid inputs mean what they say: a loaded
//! config round-trips, an override sets exactly its key, a range has the
//! stated count, first and last values, shards cover every variant once,
//! and a refusal names the key it refuses.

use cablespace::config::{self, Override, Scenario, Source, parse_values};
use cablespace::study::Shard;
use proptest::prelude::*;

const BIN: &str = env!("CARGO_BIN_EXE_cablespace");

/// Every integer widened to a float, as cablespace reads config numbers.
fn widen(v: &toml::Value) -> toml::Value {
    match v {
        toml::Value::Integer(i) => toml::Value::Float(*i as f64),
        toml::Value::Array(a) => toml::Value::Array(a.iter().map(widen).collect()),
        other => other.clone(),
    }
}

/// The scenario's effective configuration as a TOML value.
fn config_value(s: &Scenario) -> toml::Value {
    toml::Value::try_from(s.config()).unwrap()
}

/// `v` without the dotted `key` (no-op where it has none).
fn without(mut v: toml::Value, key: &str) -> toml::Value {
    let parts: Vec<&str> = key.split('.').collect();
    let (last, parents) = parts.split_last().unwrap();
    let mut node = &mut v;
    for p in parents {
        match node.as_table_mut().and_then(|t| t.get_mut(*p)) {
            Some(n) => node = n,
            None => return v,
        }
    }
    if let Some(t) = node.as_table_mut() {
        t.remove(*last);
    }
    v
}

fn table1() -> Scenario {
    config::load(Source::Default, &[]).unwrap()
}

/// A loaded scenario loads again, unchanged, from the TOML it prints.
fn round_trips(s: &Scenario) -> Result<(), TestCaseError> {
    let text = s.config().to_toml();
    let again = config::load(Source::Text { name: "round-trip", text: &text }, &[]);
    prop_assert!(again.is_ok(), "the printed config does not load: {:?}\n{text}", again.err());
    prop_assert_eq!(&again.unwrap(), s, "round trip changed the scenario:\n{}", text);
    Ok(())
}

/// The config keys cablespace has, by section.
fn known(section: &str) -> Option<&'static [&'static str]> {
    match section {
        "robot" => Some(&["mast_height", "mast_spacing", "pulleys", "mass", "gravity", "tension_min", "tension_max", "external_force"]),
        "motion" => Some(&["acceleration", "acceleration_box", "acceleration_list"]),
        "grid" => Some(&["spacing", "x", "y", "z"]),
        _ => None,
    }
}

/// What a refusal of `section.key = value` must name: the section when it
/// is unknown, else the key. A rig key (mast height or spacing, pulleys)
/// may instead be reported through the pulleys it moved, and a load key
/// (mass, gravity, external force) through the load's direction (never a
/// NaN one).
fn check_refusal_names_the_key(section: &str, key: &str, value_text: &str, message: &str) -> Result<(), TestCaseError> {
    prop_assert!(!message.contains('\n'), "not one line: {message}");
    match known(section) {
        None => prop_assert!(message.contains(&format!("`{section}`")), "refusal of {section}.{key} = {value_text} does not name `{section}`: {message}"),
        Some(keys) if !keys.contains(&key) => {
            prop_assert!(message.contains(&format!("`{key}`")), "refusal of {section}.{key} = {value_text} does not name `{key}`: {message}")
        }
        Some(_) => {
            let via_pulley = ["mast_height", "mast_spacing", "pulleys"].contains(&key) && message.contains("pulley");
            let via_load = ["mass", "gravity", "external_force"].contains(&key) && message.contains("the load's direction (");
            prop_assert!(message.contains(key) || via_pulley || via_load, "refusal of {section}.{key} = {value_text} does not name {key}: {message}");
            prop_assert!(!message.contains("NaN") || value_text.eq_ignore_ascii_case("nan"), "a NaN the user did not give: {message}");
        }
    }
    Ok(())
}

/// A finite mass or gravity whose weight m·g overflows to inf: refused
/// naming the keys (it once read as pulleys in a plane along (0, 0, NaN)).
const OVERFLOWING_WEIGHT: [(&str, &str); 2] = [("robot.mass", "1e308"), ("robot.gravity", "1e308")];

/// A config file that is Table 1 with `section.key = value`, loaded: either
/// the value lands at its key and nothing else changes (and the scenario
/// round-trips), or the refusal names the key.
fn check_one_key_config(section: &str, key: &str, value_text: &str) -> Result<bool, TestCaseError> {
    let mut table: toml::Table = config::TABLE1_TOML.parse().unwrap();
    let value: toml::Value = format!("v = {value_text}").parse::<toml::Table>().unwrap().remove("v").unwrap();
    table.entry(section.to_string()).or_insert_with(|| toml::Value::Table(Default::default())).as_table_mut().unwrap().insert(key.into(), value.clone());
    let text = toml::to_string(&table).unwrap();
    let dotted = format!("{section}.{key}");
    match config::load(Source::Text { name: "fuzz", text: &text }, &[]) {
        Ok(s) => {
            prop_assert!(known(section).is_some_and(|k| k.contains(&key)), "unknown {dotted} accepted");
            prop_assert_eq!(s.config().value_at(&dotted), Some(widen(&value)), "{} = {} did not land", dotted, value_text);
            prop_assert_eq!(without(config_value(&s), &dotted), without(config_value(&table1()), &dotted), "{} = {} changed other keys", dotted, value_text);
            round_trips(&s)?;
            Ok(true)
        }
        Err(e) => {
            let message = e.to_string();
            prop_assert!(message.starts_with("config (fuzz) "), "the refusal does not name the file: {message}");
            check_refusal_names_the_key(section, key, value_text, &message)?;
            Ok(false)
        }
    }
}

#[test]
fn a_config_with_one_key_changed_means_that_key_or_is_refused_naming_it() {
    // Every combination (384), written into Table 1's own sections.
    let mut accepted = 0;
    for section in ["robot", "motion", "grid", "other"] {
        for key in ["mass", "mast_height", "spacing", "x", "tension_min", "acceleration", "pulleys", "z", "gravity"] {
            for value in ["1", "-1", "0", "nan", "inf", "1e308", "[0, 1]", "[1, 0]", "\"s\"", "[[1,2,3]]", "true", "1e-300", "7.25", "[-3, 4.5]"] {
                accepted += check_one_key_config(section, key, value).map_err(|e| panic!("{section}.{key} = {value}: {e}")).unwrap() as usize;
            }
        }
    }
    // Both outcomes happen: valid values are accepted, not everything refused.
    assert!(accepted >= 15, "only {accepted} accepted");
}

#[test]
fn an_overflowing_weight_is_refused_naming_the_key() {
    for (key, value) in OVERFLOWING_WEIGHT {
        let (section, leaf) = key.split_once('.').unwrap();
        check_one_key_config(section, leaf, value).unwrap();
    }
}

/// Dotted keys, known and not; values as TOML text with what they must
/// read as (integers widened to floats).
fn override_key() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        "robot.mass",
        "robot.gravity",
        "robot.mast_height",
        "robot.mast_spacing",
        "robot.tension_min",
        "robot.tension_max",
        "robot.external_force",
        "robot.pulleys",
        "motion.acceleration",
        "motion.acceleration_box",
        "grid.spacing",
        "grid.x",
        "grid.z",
        "robot.masss",
        "motion.tension_max",
        "grid.nx",
        "other.mass",
    ])
    .prop_map(String::from)
}

fn override_value() -> impl Strategy<Value = (String, toml::Value)> {
    let float = prop_oneof![-1e3f64..1e3, 1e-3f64..50.0, prop::num::f64::NORMAL];
    prop_oneof![
        float.clone().prop_map(|v| (format!("{v:?}"), toml::Value::Float(v))),
        (-100i64..1000).prop_map(|v| (v.to_string(), toml::Value::Float(v as f64))),
        prop::collection::vec(float, 2..=3).prop_map(|v| {
            let text = format!("[{}]", v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(", "));
            (text, toml::Value::Array(v.into_iter().map(toml::Value::Float).collect()))
        }),
        Just(("true".to_string(), toml::Value::Boolean(true))),
        Just(("\"4\"".to_string(), toml::Value::String("4".into()))),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn any_text_as_a_config_is_a_scenario_that_round_trips_or_a_config_error(text in "\\PC{0,200}") {
        match config::load(Source::Text { name: "fuzz", text: &text }, &[]) {
            Ok(s) => round_trips(&s)?,
            Err(e) => {
                prop_assert!(e.is_user_error());
                prop_assert!(e.to_string().starts_with("config (fuzz) "), "{}", e);
            }
        }
    }

    /// `--set k=v` sets exactly key k to v and nothing else, or the
    /// refusal names k.
    #[test]
    fn a_set_override_sets_exactly_its_key_or_is_refused_naming_it(key in override_key(), (text, value) in override_value()) {
        let arg = format!("{key}={text}");
        let o: Override = arg.parse().map_err(|e| TestCaseError::fail(format!("`{arg}` does not parse: {e}")))?;
        prop_assert_eq!(o.key(), key.clone());
        prop_assert_eq!(widen(&o.value), value.clone());
        match config::load(Source::Default, &[o]) {
            Ok(s) => {
                prop_assert_eq!(s.config().value_at(&key), Some(value));
                prop_assert_eq!(without(config_value(&s), &key), without(config_value(&table1()), &key), "{} changed other keys", arg);
                round_trips(&s)?;
            }
            Err(e) => {
                let message = e.to_string();
                prop_assert!(message.starts_with("config (built-in Table 1 robot"), "the refusal does not name the config: {}", message);
                let (section, leaf) = key.split_once('.').unwrap();
                let shown = if let toml::Value::Float(v) = value { config::num(v) } else { text.clone() };
                check_refusal_names_the_key(section, leaf, &shown, &message)?;
            }
        }
    }

    /// Any argument: an override whose key is the text before the first
    /// `=`, or a refusal quoting the argument; applied, a scenario or a
    /// config error.
    #[test]
    fn any_set_argument_is_its_key_and_value_or_a_refusal_quoting_it(arg in "\\PC{0,60}") {
        match arg.parse::<Override>() {
            Ok(o) => {
                let (key, _) = arg.split_once('=').unwrap();
                let parts: Vec<&str> = key.trim().split('.').map(str::trim).collect();
                prop_assert_eq!(o.path.clone(), parts.iter().map(|p| p.to_string()).collect::<Vec<_>>());
                if let Err(e) = config::load(Source::Default, &[o]) {
                    prop_assert!(e.is_user_error());
                }
            }
            Err(e) => prop_assert!(e.to_string().contains(&format!("`{arg}`: ")), "{}", e),
        }
    }

    #[test]
    fn numeric_overrides_land_where_they_say_and_size_the_grid(mass in 0.001f64..1e5, h in 0.01f64..1e3, spacing in 0.5f64..5.0) {
        let sets = [format!("robot.mass={mass}"), format!("robot.mast_height={h}"), format!("grid.spacing={spacing}")];
        let o: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
        let s = config::load(Source::Default, &o).unwrap();
        prop_assert_eq!(s.robot.mass, mass);
        prop_assert_eq!(s.grid.spacing, spacing);
        // All four masts at h, still on the 50 m square.
        for p in &s.robot.pulleys {
            prop_assert_eq!(p.z, h);
            prop_assert_eq!((p.x.abs(), p.y.abs()), (25.0, 25.0));
        }
        // Nothing else changed.
        let mut expected = config_value(&table1());
        for key in ["robot.mass", "robot.mast_height", "grid.spacing"] {
            expected = without(expected, key);
        }
        prop_assert_eq!(without(without(without(config_value(&s), "robot.mass"), "robot.mast_height"), "grid.spacing"), expected);
        // The default grid spans the pulleys: every node within [0, h] in z
        // and [−25, 25] across, the last within one spacing of the end.
        let count = |extent: f64| (extent / spacing + 1e-9).floor() as usize + 1;
        prop_assert_eq!((s.grid.nx, s.grid.ny, s.grid.nz), (count(50.0), count(50.0), count(h)));
        let top = s.grid.node(s.grid.nx - 1, s.grid.ny - 1, s.grid.nz - 1);
        prop_assert!(top.z <= h * (1.0 + 1e-12) && top.z > h - spacing, "top node z {} for h {h}", top.z);
        prop_assert!(top.x <= 25.0 + 1e-9 && top.x > 25.0 - spacing);
    }

    #[test]
    fn ranges_have_the_stated_count_first_and_last_values(start in -100.0f64..100.0, steps in 0usize..200, step in 0.01f64..10.0) {
        let stop = start + steps as f64 * step;
        let v = parse_values(&format!("{start}:{stop}:{step}")).unwrap();
        prop_assert_eq!(v.len(), steps + 1);
        prop_assert_eq!(v[0], start);
        let tol = 1e-9 * step.max(1.0) * (1.0 + start.abs() + stop.abs());
        prop_assert!((v[steps] - stop).abs() < tol, "last {} vs stop {stop}", v[steps]);
        for w in v.windows(2) {
            prop_assert!(((w[1] - w[0]) - step).abs() < tol, "step {} vs {step}", w[1] - w[0]);
        }
        // Backwards and non-positive steps are refused, naming the range.
        if steps > 0 {
            let e = parse_values(&format!("{stop}:{start}:{step}")).unwrap_err();
            prop_assert!(e.contains("stop is below start") && e.contains(&format!("`{stop}:{start}:{step}`")), "{}", e);
        }
        let e = parse_values(&format!("{start}:{stop}:-{step}")).unwrap_err();
        prop_assert!(e.contains("must be positive"), "{}", e);
    }

    #[test]
    fn comma_lists_are_exactly_their_numbers(values in prop::collection::vec(prop::num::f64::NORMAL | prop::num::f64::ZERO, 1..20)) {
        let text = values.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", ");
        prop_assert_eq!(parse_values(&text).unwrap(), values);
    }

    #[test]
    fn any_value_list_text_is_finite_values_or_an_error_quoting_it(text in "\\PC{0,40}") {
        match parse_values(&text) {
            Ok(v) => {
                prop_assert!(!v.is_empty() && v.iter().all(|x| x.is_finite()), "{:?}", v);
                if !text.contains(':') {
                    let direct: Vec<f64> = text.split(',').map(|t| t.trim().parse::<f64>().unwrap()).collect();
                    prop_assert_eq!(v, direct);
                }
            }
            Err(e) => prop_assert!(e.contains('`'), "{}", e),
        }
    }

    #[test]
    fn shards_partition_the_variants_exactly_once(count in 1usize..40, variants in 0usize..300) {
        let shards: Vec<Shard> = (0..count).map(|i| format!("{i}/{count}").parse().unwrap()).collect();
        for (i, s) in shards.iter().enumerate() {
            prop_assert_eq!((s.index, s.count), (i, count));
        }
        let mut sizes = vec![0usize; count];
        for v in 0..variants {
            let owners: Vec<usize> = (0..count).filter(|&i| shards[i].contains(v)).collect();
            prop_assert_eq!(owners.len(), 1, "variant {} in shards {:?}", v, owners);
            sizes[owners[0]] += 1;
        }
        // Balanced: shard sizes differ by at most one.
        prop_assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1, "{:?}", sizes);
        // An index at or past the count is refused, naming the spec.
        let e = format!("{count}/{count}").parse::<Shard>().unwrap_err();
        prop_assert!(e.contains(&format!("`{count}/{count}`")), "{}", e);
    }

    #[test]
    fn any_shard_text_is_i_of_n_or_an_error_quoting_it(text in "\\PC{0,40}") {
        match text.parse::<Shard>() {
            Ok(s) => {
                prop_assert!(s.index < s.count);
                let (i, n) = text.split_once('/').unwrap();
                prop_assert_eq!((i.trim().parse::<usize>().unwrap(), n.trim().parse::<usize>().unwrap()), (s.index, s.count));
            }
            Err(e) => prop_assert!(e.contains(&format!("`{text}`")), "{}", e),
        }
    }
}

proptest! {
    // Each case runs the binary: few cases.
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// A refused `--set` is exit 2, one line on stderr naming the key,
    /// nothing on stdout.
    #[test]
    fn a_refused_set_exits_2_with_one_line_naming_the_key(
        key in prop::sample::select(vec!["robot.mass", "robot.mast_height", "robot.mast_spacing", "robot.tension_max", "grid.spacing", "motion.acceleration", "robot.tension_min", "robot.masss"]),
        // ([1, 2] is a valid robot.mast_spacing: a 1 × 2 m rectangle.)
        value in prop::sample::select(vec!["-1", "nan", "-inf", "\"x\"", "[1, 2, 3]", "-1e-9"]),
    ) {
        let o = std::process::Command::new(BIN).args(["config", "--set", &format!("{key}={value}")]).output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr).to_string();
        prop_assert_eq!(o.status.code(), Some(2), "{}={}: {}", key, value, stderr);
        prop_assert!(o.stdout.is_empty(), "{}", String::from_utf8_lossy(&o.stdout));
        prop_assert_eq!(stderr.trim_end().lines().count(), 1, "{}", stderr);
        let leaf = key.split('.').nth(1).unwrap();
        prop_assert!(stderr.starts_with("error: ") && stderr.contains(leaf), "{}={}: {}", key, value, stderr);
    }
}
