//! Robot files from CASPR and WireX: the shipped samples import to the
//! Table 1 robot, and what cablespace cannot represent is refused clearly.

mod common;

use std::path::Path;

use cablespace::backend::cpu;
use cablespace::import::{ImportOptions, import};
use indicatif::ProgressBar;

fn limits() -> ImportOptions {
    ImportOptions { tension_min: Some(10.0), tension_max: Some(980.0), ..Default::default() }
}

#[test]
fn the_caspr_and_wirex_samples_are_the_table1_robot() {
    let table1 = common::table1(&[]);
    for (file, options) in [("assets/import/spidercam_cables.xml", ImportOptions::default()), ("assets/import/spidercam.wcrfx", limits())] {
        let imported = import(Path::new(file), &options).unwrap();
        let s = imported.config.validate().unwrap();
        assert_eq!(s.robot, table1.robot, "{file}");
        assert_eq!(s.motion, table1.motion);
        // Same workspace, node for node.
        assert_eq!(cpu::evaluate(&s, &ProgressBar::hidden()).unwrap(), cpu::evaluate(&table1, &ProgressBar::hidden()).unwrap());
        // The TOML it writes loads back to the same scenario.
        let text = imported.to_toml(Path::new(file));
        let again = cablespace::config::load(cablespace::config::Source::Text { name: "imported", text: &text }, &[]).unwrap();
        assert_eq!(again.robot, s.robot);
    }
}

fn caspr_cable(name: &str, pulley: &str, platform: &str, lo: f64, hi: f64) -> String {
    format!(
        "<cable_ideal name=\"{name}\" attachment_reference=\"com\"><properties><force_min>{lo}</force_min><force_max>{hi}</force_max></properties>\
         <attachments><attachment><link>0</link><location>{pulley}</location></attachment>\
         <attachment><link>1</link><location>{platform}</location></attachment></attachments></cable_ideal>"
    )
}

fn caspr_file(dir: &Path, cables: &[String]) -> std::path::PathBuf {
    let p = dir.join("rig_cables.xml");
    std::fs::write(&p, format!("<cables default_cable_set=\"a\"><cable_set id=\"a\">{}</cable_set></cables>", cables.concat())).unwrap();
    std::fs::write(
        dir.join("rig_bodies.xml"),
        "<links><link_rigid num=\"1\" name=\"p\"><physical><mass>12</mass></physical></link_rigid></links>",
    )
    .unwrap();
    p
}

#[test]
fn what_cablespace_cannot_represent_is_refused_with_what_the_file_has() {
    let dir = tempfile::tempdir().unwrap();
    let corner = ["20 20 10", "-20 20 10", "-20 -20 10", "20 -20 10", "0 25 12", "0 -25 12"];
    let cable = |i: usize, platform: &str, hi: f64| caspr_cable(&format!("cable {}", i + 1), corner[i], platform, 5.0, hi);
    let expect = |path: &Path, options: &ImportOptions, needle: &str| {
        let e = import(path, options).unwrap_err().to_string();
        assert!(e.contains(needle), "expected `{needle}` in: {e}");
    };
    // Six cables (a FAST-like rig).
    let six: Vec<String> = (0..6).map(|i| cable(i, "0 0 0", 500.0)).collect();
    expect(&caspr_file(dir.path(), &six), &ImportOptions::default(), "6 cables");
    // A platform with a size: attachments that do not meet.
    let spread: Vec<String> = (0..4).map(|i| cable(i, if i == 2 { "0.3 0 0" } else { "0 0 0" }, 500.0)).collect();
    expect(&caspr_file(dir.path(), &spread), &ImportOptions::default(), "point-mass platform");
    // Per-cable limits.
    let mixed: Vec<String> = (0..4).map(|i| cable(i, "0 0 0", if i == 1 { 800.0 } else { 500.0 })).collect();
    let p = caspr_file(dir.path(), &mixed);
    expect(&p, &ImportOptions::default(), "one tension range for all four cables");
    // ... which one range on the command line resolves.
    assert_eq!(import(&p, &limits()).unwrap().config.robot.tension_max, 980.0);
    // A valid file imports with the bodies file's mass.
    let good: Vec<String> = (0..4).map(|i| cable(i, "0 0 0", 500.0)).collect();
    let imported = import(&caspr_file(dir.path(), &good), &ImportOptions::default()).unwrap();
    assert_eq!((imported.config.robot.mass, imported.config.robot.tension_min), (12.0, 5.0));
    // Two moving links.
    std::fs::write(dir.path().join("rig_bodies.xml"), "<links><link_rigid num=\"1\"><physical><mass>1</mass></physical></link_rigid><link_rigid num=\"2\"><physical><mass>1</mass></physical></link_rigid></links>").unwrap();
    expect(&dir.path().join("rig_cables.xml"), &ImportOptions::default(), "2 moving links");
    // A .wcrfx without limits, other XML, not XML.
    expect(Path::new("assets/import/spidercam.wcrfx"), &ImportOptions::default(), "--tension-min and --tension-max");
    let other = dir.path().join("other.xml");
    std::fs::write(&other, "<robot/>").unwrap();
    expect(&other, &ImportOptions::default(), "neither a CASPR cables file");
    std::fs::write(&other, "not < xml").unwrap();
    expect(&other, &ImportOptions::default(), "not XML");
}
