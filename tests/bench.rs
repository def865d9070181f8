//! `cablespace bench --cables`: the backends run for each m on a tiny grid,
//! a row per m; each row's counts equal `cablespace volume` on the same
//! ring rig and grid, and the general m-cable core agrees with the
//! four-cable kernel at m = 4. No timing assertions.

use assert_cmd::Command;
use serde_json::Value;

fn cablespace() -> Command {
    let mut c = Command::cargo_bin("cablespace").unwrap();
    c.env("NODEVICE_SELECT", "1").env_remove("CABLESPACE_MEMORY_LIMIT");
    c
}

#[test]
fn bench_cables_rows_and_the_m4_counts_equal_volume_on_the_same_grid() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("bench.json");
    let out = cablespace()
        .args(["bench", "--backend", "cpu", "--sizes", "3000", "--repeat", "1", "--sag-size", "0", "--cables", "3,4", "--json"])
        .arg(&json)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    for m in ["| 3 |", "| 4 |"] {
        assert!(text.contains(m), "no row {m}:\n{text}");
    }
    assert!(text.contains("The m-cable core at m = 4") && text.contains("counts agree in every case"), "{text}");

    let report: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let c = &report["cables"];
    let rows = c["rows"].as_array().unwrap();
    assert_eq!(rows.iter().map(|r| r["cables"].as_u64().unwrap()).collect::<Vec<_>>(), [3, 4]);
    assert_eq!(c["general_core_m4_counts_agree"], true);
    assert_eq!(rows[0]["cpu_vs_m4"].as_f64().map(|r| r > 0.0), Some(true));
    let m4 = &rows[1];
    let points = c["points"].as_u64().unwrap();
    assert!(m4["counts"]["static"].as_u64().unwrap() > 0 && m4["counts"]["dynamic"].as_u64().unwrap() > 0);
    assert!(m4["counts"]["static"].as_u64().unwrap() < points);

    // `cablespace volume` on each ring rig and the same Table 1 grid.
    for row in rows {
        let pulleys: Vec<String> = row["pulleys_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| format!("[{}]", p.as_array().unwrap().iter().map(|v| format!("{:?}", v.as_f64().unwrap())).collect::<Vec<_>>().join(", ")))
            .collect();
        let spacing = c["spacing_m"].as_f64().unwrap();
        let vol = dir.path().join(format!("vol{}", pulleys.len()));
        // Table 1 (assets/table1.toml) with the ring's pulleys instead of H/B.
        let config = dir.path().join("ring.toml");
        std::fs::write(
            &config,
            format!(
                "[robot]\npulleys = [{}]\nmass = 26.5\ngravity = 9.8\ntension_min = 10.0\ntension_max = 980.0\n\n[motion]\nacceleration = 2.0\n\n[grid]\nspacing = {spacing:?}\nx = [-25.0, 25.0]\ny = [-25.0, 25.0]\nz = [0.0, 15.0]\n",
                pulleys.join(", ")
            ),
        )
        .unwrap();
        let mut cmd = cablespace();
        cmd.args(["volume", "--backend", "cpu", "-c"]).arg(&config).arg("-o").arg(&vol);
        let out = cmd.output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let summary: Value = serde_json::from_str(&std::fs::read_to_string(vol.join("summary.json")).unwrap()).unwrap();
        let g = &summary["grid"];
        assert_eq!(g["nx"].as_u64().unwrap() * g["ny"].as_u64().unwrap() * g["nz"].as_u64().unwrap(), points);
        let counts = &summary["counts"];
        let cases = ["static", "+x", "-x", "+y", "-y", "+z", "-z"];
        let per_case: Vec<u64> = row["counts"]["per_case"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
        assert_eq!(per_case, cases.iter().map(|k| counts[*k].as_u64().unwrap()).collect::<Vec<_>>());
        assert_eq!(row["counts"]["static"], counts["static"]);
        assert_eq!(row["counts"]["dynamic"], counts["dynamic"]);
    }
}

#[test]
fn bench_cables_refuses_counts_outside_three_to_sixteen_and_an_empty_list() {
    for (list, needle) in [("2", "'2' is not a cable count in 3..=16"), ("4,17", "'17' is not a cable count in 3..=16"), ("", "the list is empty"), ("4,,6", "'' is not a cable count"), ("x", "'x' is not")] {
        let out = cablespace().args(["bench", "--backend", "cpu", "--sizes", "100", "--sag-size", "0", "--cables", list]).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "--cables {list:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "--cables {list:?}: {err}");
        assert!(out.stdout.is_empty(), "--cables {list:?} ran the bench");
    }
}
