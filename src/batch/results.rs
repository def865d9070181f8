//! `results.csv`: one row per variant, the study's keys first.

use super::ResultRow;
use crate::error::{Error, Result};

/// The working heights of the rows' coverage, ascending, each once.
fn coverage_heights(rows: &[ResultRow]) -> Vec<f64> {
    let mut heights: Vec<f64> = rows.iter().flat_map(|r| r.coverage.iter().flatten().map(|c| c.z_m)).collect();
    heights.sort_by(f64::total_cmp);
    heights.dedup();
    heights
}

/// The coverage columns of height `z`: `coverage_z<z>_<workspace>_<figure>`,
/// z as written in metres (`coverage_z5_dynamic_m2`, `coverage_z2.5_…`).
fn coverage_columns(z: f64, with_pitch: bool) -> Vec<String> {
    let mut names = Vec::new();
    for ws in ["dynamic", "static"] {
        for figure in ["m2", "rect_x_m", "rect_y_m"] {
            names.push(format!("coverage_z{z}_{ws}_{figure}"));
        }
        if with_pitch {
            names.push(format!("coverage_z{z}_{ws}_pitch_percent"));
        }
    }
    names
}

/// The results table: inputs, then the summary figures, then the footprint
/// metrics (formatted as `footprint-sweep` formats them), then the coverage
/// at each working height (as `coverage.csv` formats it), then timing.
pub fn results_csv(keys: &[String], rows: &[ResultRow]) -> Result<String> {
    let heights = coverage_heights(rows);
    let with_pitch = rows.iter().flat_map(|r| r.coverage.iter().flatten()).any(|c| c.dynamic.pitch_covered_percent.is_some() || c.static_.pitch_covered_percent.is_some());
    let with_footprint = rows.iter().any(|r| r.footprint.is_some());
    let with_isotropic = rows.iter().any(|r| r.counts.isotropic.is_some());
    let with_set = rows.iter().any(|r| r.counts.set.is_some());
    let with_capability = rows.iter().any(|r| r.capability.is_some());
    let with_winch = rows.iter().any(|r| r.winch.is_some());
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = vec!["variant".into(), "hash".into()];
    header.extend(keys.iter().cloned());
    header.extend(["nodes", "spacing_m", "static_nodes", "dynamic_nodes"].map(String::from));
    header.extend(crate::load::LoadCase::DYNAMIC.iter().map(|c| format!("{}_nodes", c.label())));
    header.extend(["static_m3", "dynamic_m3", "dynamic_static_ratio"].map(String::from));
    if with_isotropic {
        header.extend(["isotropic_nodes", "isotropic_m3"].map(String::from));
    }
    if with_set {
        header.extend(["set_nodes", "set_m3"].map(String::from));
    }
    if with_capability {
        header.extend(["a_max_median_m_s2", "a_max_max_m_s2"].map(String::from));
    }
    if with_winch {
        header.extend(["winch_max_n", "winch_p95_n", "winch_median_n"].map(String::from));
    }
    if with_footprint {
        header.extend(
            [
                "footprint_H_m",
                "dynamic_area_m2",
                "dynamic_side_m",
                "dynamic_bbox_fill",
                "static_area_m2",
                "static_side_m",
                "static_bbox_fill",
            ]
            .map(String::from),
        );
    }
    if !heights.is_empty() {
        header.push("coverage_spacing_m".into());
        heights.iter().for_each(|&z| header.extend(coverage_columns(z, with_pitch)));
    }
    header.extend(["backend", "elapsed_s"].map(String::from));
    let fail = |e: csv::Error| Error::Internal(format!("writing CSV: {e}"));
    w.write_record(&header).map_err(fail)?;
    for r in rows {
        let mut rec: Vec<String> = vec![r.variant.to_string(), r.hash.clone()];
        for k in keys {
            rec.push(match r.inputs.get(k) {
                Some(serde_json::Value::String(s)) => s.clone(),
                Some(v) => v.to_string(),
                None => String::new(),
            });
        }
        let g = &r.grid;
        rec.push((g.nx * g.ny * g.nz).to_string());
        rec.push(g.spacing_m.to_string());
        rec.push(r.counts.static_.to_string());
        rec.push(r.counts.dynamic.to_string());
        rec.extend(crate::load::LoadCase::DYNAMIC.iter().map(|c| r.counts.case(*c).to_string()));
        rec.push(format!("{:.4}", r.volume_m3.static_));
        rec.push(format!("{:.4}", r.volume_m3.dynamic));
        rec.push(r.dynamic_static_ratio.map(|v| format!("{v:.6}")).unwrap_or_default());
        let count = |n: Option<u64>| n.map(|n| n.to_string()).unwrap_or_default();
        let m3 = |v: Option<f64>| v.map(|v| format!("{v:.4}")).unwrap_or_default();
        if with_isotropic {
            rec.extend([count(r.counts.isotropic), m3(r.volume_m3.isotropic)]);
        }
        if with_set {
            rec.extend([count(r.counts.set), m3(r.volume_m3.set)]);
        }
        if with_capability {
            let c = r.capability.as_ref();
            rec.extend([m3(c.and_then(|c| c.median_a_m_s2)), m3(c.map(|c| c.max_a_m_s2))]);
        }
        if with_winch {
            let w = r.winch.as_ref();
            rec.extend([m3(w.map(|w| w.max_tension_n)), m3(w.map(|w| w.p95_tension_n)), m3(w.map(|w| w.median_tension_n))]);
        }
        if with_footprint {
            match &r.footprint {
                Some(f) => {
                    rec.push(f.h_m.to_string());
                    rec.extend(f.csv_fields());
                }
                None => rec.extend(std::iter::repeat_n(String::new(), 7)),
            }
        }
        if !heights.is_empty() {
            let at = |z: f64| r.coverage.iter().flatten().find(|c| c.z_m == z);
            rec.push(r.coverage.as_ref().and_then(|c| c.first()).map(|c| c.spacing_m.to_string()).unwrap_or_default());
            for &z in &heights {
                match at(z) {
                    Some(c) => {
                        for f in [&c.dynamic, &c.static_] {
                            rec.extend([format!("{:.4}", f.area_m2), m3(f.rect_x_m), m3(f.rect_y_m)]);
                            if with_pitch {
                                rec.push(m3(f.pitch_covered_percent));
                            }
                        }
                    }
                    None => rec.extend(std::iter::repeat_n(String::new(), coverage_columns(z, with_pitch).len())),
                }
            }
        }
        rec.push(r.backend.clone());
        rec.push(format!("{:.4}", r.elapsed_s));
        w.write_record(&rec).map_err(fail)?;
    }
    let bytes = w.into_inner().map_err(|e| Error::Internal(format!("writing CSV: {e}")))?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

