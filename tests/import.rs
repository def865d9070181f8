//! Robot files from CASPR and WireX: the shipped samples import to the
//! Table 1 robot, point-mass models of any cable count import with their
//! own limits, and what cablespace cannot represent is refused clearly.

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
    // Six cables (a FAST-like rig) import as a six-pulley rig, in file order.
    let six: Vec<String> = (0..6).map(|i| cable(i, "0 0 0", 500.0)).collect();
    let imported = import(&caspr_file(dir.path(), &six), &ImportOptions::default()).unwrap();
    let pulleys = imported.config.robot.pulleys.clone().unwrap();
    assert_eq!(pulleys.len(), 6);
    assert_eq!(pulleys[4], [0.0, 25.0, 12.0]);
    assert_eq!(imported.config.validate().unwrap().robot.cables(), 6);
    // Seventeen are more than a rig may have.
    let many: Vec<String> = (0..17).map(|i| caspr_cable(&format!("c{i}"), &format!("{} {} 10", (i as f64).cos() * 20.0, (i as f64).sin() * 20.0), "0 0 0", 1.0, 500.0)).collect();
    expect(&caspr_file(dir.path(), &many), &ImportOptions::default(), "17 cables: cablespace models rigs of 3 to 16 cables");
    // A platform with a size: attachments that do not meet.
    let spread: Vec<String> = (0..4).map(|i| cable(i, if i == 2 { "0.3 0 0" } else { "0 0 0" }, 500.0)).collect();
    expect(&caspr_file(dir.path(), &spread), &ImportOptions::default(), "point-mass platform");
    expect(&caspr_file(dir.path(), &spread), &ImportOptions::default(), "rigid-body platform");
    // Per-cable limits are kept, cable by cable.
    let mixed: Vec<String> = (0..4).map(|i| cable(i, "0 0 0", if i == 1 { 800.0 } else { 500.0 })).collect();
    let p = caspr_file(dir.path(), &mixed);
    let imported = import(&p, &ImportOptions::default()).unwrap();
    assert_eq!(imported.config.robot.tension_max, cablespace::config::TensionLimit::PerCable(vec![500.0, 800.0, 500.0, 500.0]));
    assert!(imported.notes.iter().any(|n| n.contains("each keeps its own")), "{:?}", imported.notes);
    assert_eq!(imported.config.validate().unwrap().robot.cable_max(), vec![500.0, 800.0, 500.0, 500.0]);
    // ... and one range on the command line replaces them all.
    assert_eq!(import(&p, &limits()).unwrap().config.robot.tension_max, 980.0.into());
    // A cable without limits when others have them.
    let partial: Vec<String> = (0..4)
        .map(|i| if i == 3 { format!("<cable_ideal name=\"cable 4\" attachment_reference=\"com\"><attachments><attachment><link>0</link><location>{}</location></attachment><attachment><link>1</link><location>0 0 0</location></attachment></attachments></cable_ideal>", corner[3]) } else { cable(i, "0 0 0", 500.0) })
        .collect();
    expect(&caspr_file(dir.path(), &partial), &ImportOptions::default(), "cable 4 has no force limits in the file");
    // A valid file imports with the bodies file's mass.
    let good: Vec<String> = (0..4).map(|i| cable(i, "0 0 0", 500.0)).collect();
    let imported = import(&caspr_file(dir.path(), &good), &ImportOptions::default()).unwrap();
    assert_eq!((imported.config.robot.mass, imported.config.robot.tension_min), (12.0, 5.0.into()));
    // Two moving links.
    std::fs::write(dir.path().join("rig_bodies.xml"), "<links><link_rigid num=\"1\"><physical><mass>1</mass></physical></link_rigid><link_rigid num=\"2\"><physical><mass>1</mass></physical></link_rigid></links>").unwrap();
    expect(&dir.path().join("rig_cables.xml"), &ImportOptions::default(), "2 moving links");
    // A .wcrfx without limits, other XML, not XML.
    expect(Path::new("assets/import/spidercam.wcrfx"), &ImportOptions::default(), "give the tension range");
    let other = dir.path().join("other.xml");
    std::fs::write(&other, "<robot/>").unwrap();
    expect(&other, &ImportOptions::default(), "neither a CASPR cables file");
    std::fs::write(&other, "not < xml").unwrap();
    expect(&other, &ImportOptions::default(), "not XML");
}

/// `n` elements, each inside the one before, inside `open`/`close`.
fn nested(open: &str, n: usize, close: &str) -> String {
    format!("{open}{}{}{close}", "<a>".repeat(n), "</a>".repeat(n))
}

#[test]
fn deeply_nested_model_files_are_refused_before_parsing() {
    // 20,000 levels overflowed the stack in roxmltree's recursive descent
    // (an abort, not an error) for all three kinds of file.
    let dir = tempfile::tempdir().unwrap();
    let good: Vec<String> = ["20 20 10", "-20 20 10", "-20 -20 10", "20 -20 10"]
        .iter()
        .enumerate()
        .map(|(i, p)| caspr_cable(&format!("cable {}", i + 1), p, "0 0 0", 5.0, 500.0))
        .collect();
    let cables = caspr_file(dir.path(), &good);
    // The rig imports before its bodies file is made deep.
    assert!(import(&cables, &ImportOptions::default()).is_ok());
    let bodies = dir.path().join("rig_bodies.xml");
    std::fs::write(&bodies, nested("<links>", 20_000, "</links>")).unwrap();
    let deep_cables = dir.path().join("deep_cables.xml");
    std::fs::write(&deep_cables, nested("<cables default_cable_set=\"a\"><cable_set id=\"a\">", 20_000, "</cable_set></cables>")).unwrap();
    let wcrfx = dir.path().join("deep.wcrfx");
    std::fs::write(&wcrfx, nested("<?xml version=\"1.0\"?><models><robot name=\"r\">", 20_000, "</robot></models>")).unwrap();
    for (file, named, options) in [
        (&deep_cables, &deep_cables, ImportOptions { mass: Some(1.0), ..Default::default() }),
        (&cables, &bodies, ImportOptions::default()),
        (&wcrfx, &wcrfx, limits()),
    ] {
        let e = import(file, &options).unwrap_err().to_string();
        assert!(e.contains(&format!("model file {} cannot be imported", named.display())), "{e}");
        assert!(e.contains("nested more than 256 elements deep"), "{e}");
    }
    // 256 levels are still accepted as XML (the file is then refused for what it has).
    std::fs::write(&wcrfx, nested("<models>", 255, "</models>")).unwrap();
    let e = import(&wcrfx, &limits()).unwrap_err().to_string();
    assert!(e.contains("no <robot>"), "{e}");
}

#[test]
fn the_binary_refuses_a_deeply_nested_file_with_exit_code_2_and_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("deep_cables.xml");
    std::fs::write(&file, nested("<cables><cable_set>", 20_000, "</cable_set></cables>")).unwrap();
    let out = assert_cmd::Command::cargo_bin("cablespace").unwrap().arg("import").arg(&file).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.starts_with("error: model file "), "{stderr}");
    assert!(stderr.contains("nested more than 256 elements deep"), "{stderr}");
    assert!(!stderr.contains("panicked") && !stderr.contains("overflow"), "{stderr}");
    assert!(out.stdout.is_empty());
}

#[test]
fn caspr_files_with_their_doctype_import() {
    // The shipped Table 1 rig is written as CASPR writes its model files,
    // DOCTYPE line first (both files): it imports (and is Table 1, above).
    let file = Path::new("assets/import/spidercam_cables.xml");
    let text = std::fs::read_to_string(file).unwrap();
    let doctype = "<!DOCTYPE cables SYSTEM \"../../../templates/cables.dtd\">";
    assert!(text.contains(doctype));
    assert!(std::fs::read_to_string("assets/import/spidercam_bodies.xml").unwrap().contains("<!DOCTYPE bodies_system SYSTEM"));
    let imported = import(file, &ImportOptions::default()).unwrap();
    // The other forms CASPR's files have: an internal subset with an ATTLIST
    // (Delta_planar), a PUBLIC identifier (RoboyLeftArm).
    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path().join("spidercam_cables.xml");
    std::fs::copy("assets/import/spidercam_bodies.xml", dir.path().join("spidercam_bodies.xml")).unwrap();
    for other in [
        "<!DOCTYPE cables [\n  <!ATTLIST cable_set id ID #REQUIRED>\n]>\n",
        "<!DOCTYPE cables\n  PUBLIC \"\" \"../../../templates/cables.dtd\">",
    ] {
        std::fs::write(&copy, text.replace(doctype, other)).unwrap();
        let again = import(&copy, &ImportOptions::default()).unwrap();
        assert_eq!(again.config.robot, imported.config.robot, "{other}");
    }
}

#[test]
fn caspr_point_mass_example_is_read_and_refused_for_being_planar() {
    // CASPR's own Example_point_XZ, verbatim but for its default set: its
    // DOCTYPE is accepted and its four cables read, but the rig is planar
    // (every pulley at y = 0, a vertical plane), so no pose of a spatial
    // point mass holds its weight: refused with that reason.
    let file = Path::new("assets/import/Example_point_XZ_cables.xml");
    let text = std::fs::read_to_string(file).unwrap();
    assert!(text.contains("<!DOCTYPE cables SYSTEM \"../../../templates/cables.dtd\">"));
    let e = import(file, &ImportOptions::default()).unwrap_err().to_string();
    assert!(e.contains("model file assets/import/Example_point_XZ_cables.xml cannot be imported"), "{e}");
    assert!(e.contains("the pulleys lie in one plane that contains the load's direction"), "{e}");
    // Its shipped default set has three cables.
    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path().join("Example_point_XZ_cables.xml");
    std::fs::copy("assets/import/Example_point_XZ_bodies.xml", dir.path().join("Example_point_XZ_bodies.xml")).unwrap();
    std::fs::write(&copy, text.replace("default_cable_set=\"4_cables\"", "default_cable_set=\"3_cables\"")).unwrap();
    // ... planar too (every pulley at y = 0): read as a three-cable rig and
    // refused for the same reason.
    let e = import(&copy, &ImportOptions::default()).unwrap_err().to_string();
    assert!(e.contains("the pulleys lie in one plane that contains the load's direction"), "{e}");
}

#[test]
fn caspr_cogiro_is_refused_as_a_rigid_body_and_reads_as_eight_cables_at_a_point() {
    // CASPR's CoGiRo, verbatim: eight cables to eight points of a rigid
    // platform, which a point-mass model cannot represent.
    let file = Path::new("assets/import/CoGiRo_cables.xml");
    let e = import(file, &ImportOptions::default()).unwrap_err().to_string();
    assert!(e.contains("model file assets/import/CoGiRo_cables.xml cannot be imported"), "{e}");
    assert!(e.contains("rigid-body platform") && e.contains("cable 1 at [0.5032, -0.4928, 0.0]"), "{e}");
    // The same file with every platform attachment at the origin: an
    // 8-cable point-mass rig of CoGiRo's pulleys, its 0–5000 N limits and
    // its bodies file's 91.058 kg.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(file).unwrap();
    let mut point = String::new();
    let mut link1 = false;
    for line in text.lines() {
        if line.contains("<link>1</link>") {
            link1 = true;
        } else if link1 && line.contains("<location>") {
            point.push_str("          <location>0 0 0</location>\n");
            link1 = false;
            continue;
        }
        point.push_str(line);
        point.push('\n');
    }
    let copy = dir.path().join("CoGiRo_cables.xml");
    std::fs::write(&copy, point).unwrap();
    std::fs::copy("assets/import/CoGiRo_bodies.xml", dir.path().join("CoGiRo_bodies.xml")).unwrap();
    // t_min = 0 from the file: the platform hangs in the frame.
    let imported = import(&copy, &ImportOptions::default()).unwrap();
    let s = imported.config.validate().unwrap();
    assert_eq!(s.robot.cables(), 8);
    assert_eq!(s.robot.pulleys[0].to_array(), [-7.1775, -5.4361, 5.3911]);
    assert_eq!(s.robot.pulleys[7].to_array(), [7.1608, -5.5342, 5.3973]);
    assert_eq!((s.robot.mass, s.robot.tension_min, s.robot.tension_max), (91.058, 0.0, 5000.0));
    // It evaluates: a platform of 91 kg under eight 5 kN cables holds most
    // of the frame's volume below the pulleys.
    let v = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
    let held = v.data.iter().filter(|m| **m & 1 != 0).count();
    assert!(held > v.data.len() / 4, "{held} of {}", v.data.len());
}

#[test]
fn entity_declarations_are_refused_fast() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bomb_cables.xml");
    // Billion laughs: ten levels of ten references, 10^10 `lol`s.
    let mut bomb = String::from("<?xml version=\"1.0\"?>\n<!DOCTYPE cables [\n  <!ENTITY lol0 \"lol\">\n");
    for i in 1..10 {
        bomb.push_str(&format!("  <!ENTITY lol{i} \"{}\">\n", format!("&lol{};", i - 1).repeat(10)));
    }
    bomb.push_str("]>\n<cables default_cable_set=\"a\"><cable_set id=\"a\">&lol9;</cable_set></cables>\n");
    let external = "<!DOCTYPE cables [ <!ENTITY x SYSTEM \"/etc/passwd\"> ]><cables>&x;</cables>";
    let one = "<!DOCTYPE cables [ <!ENTITY m \"12\"> ]><cables>&m;</cables>";
    for text in [bomb.as_str(), external, one] {
        std::fs::write(&file, text).unwrap();
        let start = std::time::Instant::now();
        let e = import(&file, &ImportOptions { mass: Some(1.0), ..limits() }).unwrap_err().to_string();
        assert!(start.elapsed() < std::time::Duration::from_secs(1), "{:?}", start.elapsed());
        assert!(e.contains(&format!("model file {} cannot be imported", file.display())), "{e}");
        assert!(e.contains("declares an XML entity"), "{e}");
    }
}

#[test]
fn import_errors_are_about_the_model_file() {
    let dir = tempfile::tempdir().unwrap();
    let two: Vec<String> = (0..2).map(|i| caspr_cable(&format!("c{i}"), &format!("{i} 1 2"), "0 0 0", 1.0, 2.0)).collect();
    let file = caspr_file(dir.path(), &two);
    let e = import(&file, &ImportOptions::default()).unwrap_err();
    assert!(matches!(e, cablespace::Error::Import { .. }), "{e:?}");
    assert!(e.is_user_error());
    assert_eq!(e.to_string(), format!("model file {} cannot be imported: 2 cables: cablespace models rigs of 3 to 16 cables", file.display()));
    let missing = dir.path().join("missing_cables.xml");
    let e = import(&missing, &ImportOptions::default()).unwrap_err().to_string();
    assert!(e.starts_with(&format!("model file {} cannot be imported: cannot read it", missing.display())), "{e}");
    assert!(!e.contains("config"), "{e}");
}
