//! Property tests of everything a user types: config text, `--set`
//! overrides, value ranges, shard specs. Any input gives a value or an
//! error, never a panic, and valid inputs mean what they say.

use cablespace::config::{self, Override, Source, parse_values};
use cablespace::study::Shard;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn any_text_as_a_config_is_a_scenario_or_an_error(text in "\\PC{0,200}") {
        let _ = config::load(Source::Text { name: "fuzz", text: &text }, &[]);
    }

    #[test]
    fn config_shaped_text_is_a_scenario_or_an_error(
        section in prop::sample::select(vec!["robot", "motion", "grid", "other"]),
        key in prop::sample::select(vec!["mass", "mast_height", "spacing", "x", "tension_min", "acceleration", "pulleys", "z"]),
        value in prop::sample::select(vec!["1", "-1", "0", "nan", "inf", "1e308", "[0, 1]", "[1, 0]", "\"s\"", "[[1,2,3]]", "true", "1e-300"]),
    ) {
        let text = format!("{}\n[{section}]\n{key} = {value}\n", config::TABLE1_TOML);
        let _ = config::load(Source::Text { name: "fuzz", text: &text }, &[]);
    }

    #[test]
    fn any_set_argument_parses_or_is_an_error_and_never_panics_when_applied(arg in "\\PC{0,60}") {
        if let Ok(o) = arg.parse::<Override>() {
            let _ = config::load(Source::Default, &[o]);
        }
    }

    #[test]
    fn numeric_overrides_land_where_they_say(mass in 0.001f64..1e6, h in 0.01f64..1e3, spacing in 0.5f64..5.0) {
        let o: Vec<Override> = [format!("robot.mass={mass}"), format!("robot.mast_height={h}"), format!("grid.spacing={spacing}")]
            .iter().map(|s| s.parse().unwrap()).collect();
        let s = config::load(Source::Default, &o).unwrap();
        prop_assert_eq!(s.robot.mass, mass);
        prop_assert_eq!(s.robot.pulleys[0].z, h);
        prop_assert_eq!(s.grid.spacing, spacing);
        prop_assert!(s.grid.nz >= 1);
    }

    #[test]
    fn ranges_are_inclusive_and_evenly_stepped(start in -100.0f64..100.0, steps in 0usize..200, step in 0.01f64..10.0) {
        let stop = start + steps as f64 * step;
        let v = parse_values(&format!("{start}:{stop}:{step}")).unwrap();
        prop_assert_eq!(v.len(), steps + 1);
        prop_assert_eq!(v[0], start);
        for w in v.windows(2) {
            prop_assert!(((w[1] - w[0]) - step).abs() < 1e-9 * step.max(1.0) * (1.0 + start.abs()));
        }
    }

    #[test]
    fn any_value_list_or_shard_text_is_a_value_or_an_error(text in "\\PC{0,40}") {
        let _ = parse_values(&text);
        let _ = text.parse::<Shard>();
    }
}
