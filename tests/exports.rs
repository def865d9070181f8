//! Exported volumes read back by independent readers (numpy, VTK, pynrrd;
//! scripts/check_exports.py) with identical voxels, origin and spacing.
//! scripts/test.sh provides the readers (CABLESPACE_PYTHON); without them
//! these tests fail and say so.

use std::path::Path;
use std::process::Command;

fn python() -> String {
    std::env::var("CABLESPACE_PYTHON").unwrap_or_else(|_| {
        panic!(
            "the export tests read the files with numpy, pynrrd and VTK: run scripts/test.sh (it creates target/test-venv), \\
             or set CABLESPACE_PYTHON to a python that has them"
        )
    })
}

fn export_and_check(dir: &Path, args: &[&str]) {
    let bin = assert_cmd::cargo::cargo_bin("cablespace");
    let out = dir.join("o");
    let status = Command::new(&bin)
        .args(["volume", "-q", "--backend", "cpu", "--margin", "--isotropic", "--capability", "--winch", "--format", "npy,vti,nrrd"])
        .args(["--set", "motion.acceleration_box=[1.0, 1.5, 0.5]", "--out"])
        .arg(&out)
        .args(args)
        .status()
        .unwrap();
    assert!(status.success());
    let check = Command::new(python()).arg("scripts/check_exports.py").arg(&out).output().unwrap();
    let text = String::from_utf8_lossy(&check.stdout).to_string() + &String::from_utf8_lossy(&check.stderr);
    println!("{text}");
    assert!(check.status.success(), "independent readers disagree:\n{text}");
    // Six volumes, each read three ways and checked against its meaning,
    // plus bit 7 and VTK's own threshold of the dynamic workspace.
    assert_eq!(text.matches("ok:").count(), 14, "{text}");
    assert!(text.contains("ok: threshold 127-255 keeps the"), "{text}");
}

#[test]
fn table1_exports_round_trip_through_numpy_vtk_and_pynrrd() {
    let dir = tempfile::tempdir().unwrap();
    export_and_check(dir.path(), &["--set", "grid.spacing=1"]);
}

#[test]
fn an_offset_non_dyadic_grid_round_trips_too() {
    let dir = tempfile::tempdir().unwrap();
    let rig = dir.path().join("rig.toml");
    std::fs::write(
        &rig,
        "[robot]\npulleys = [[31, 22, 17], [-28, 24, 13], [-30, -19, 15], [27, -21, 19]]\nmass = 40\ntension_min = 5\ntension_max = 1500\nexternal_force = [3, -2, 0]\n[motion]\nacceleration = 1.5\n[grid]\nspacing = 0.77\nx = [-12.3, 20.1]\ny = [-9.9, 14.2]\nz = [0.4, 12.9]\n",
    )
    .unwrap();
    export_and_check(dir.path(), &["--config", rig.to_str().unwrap()]);
}
