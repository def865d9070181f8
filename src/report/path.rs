//! The figure of `cablespace check-path`: tensions and margin over time.

use plotters::style::RGBColor;

use super::{CABLE_COLORS, write_png};
use crate::error::Result;
use crate::output::OutputDir;
use crate::render::figure::{self, Panel, Series};
use crate::trajectory::PathReport;

const GREY: RGBColor = RGBColor(60, 60, 60);
const RED: RGBColor = RGBColor(200, 40, 40);

/// Runs of consecutive samples where `value` exists, as (t, value) lines.
fn runs(report: &PathReport, value: impl Fn(usize) -> Option<f64>) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for (i, c) in report.checks.iter().enumerate() {
        match value(i) {
            Some(v) => {
                if !open {
                    out.push(Vec::new());
                    open = true;
                }
                if let Some(run) = out.last_mut() {
                    run.push((c.t_s, v));
                }
            }
            None => open = false,
        }
    }
    out
}

/// Lines of one quantity: the first run labelled, the others not.
fn series(label: &str, runs: Vec<Vec<(f64, f64)>>, color: RGBColor, width: u32) -> Vec<Series> {
    runs.into_iter()
        .enumerate()
        .map(|(n, points)| Series { label: if n == 0 { label.to_string() } else { String::new() }, points, color, dashed: false, width })
        .collect()
}

/// `path_check.png`: cable tensions with t_min and t_max, and the margin, over time.
pub fn write_path_figure(report: &PathReport, subtitle: &str, out: &OutputDir) -> Result<()> {
    let (t0, t1) = (report.checks.first().map_or(0.0, |c| c.t_s), report.checks.last().map_or(1.0, |c| c.t_s));
    let limit = |label: String, v: f64, color: RGBColor| Series { label, points: vec![(t0, v), (t1, v)], color, dashed: true, width: 1 };
    let marker = |lo: f64, hi: f64| {
        report.first_infeasible.map(|i| {
            let t = report.checks[i].t_s;
            Series { label: format!("first infeasible sample ({i}, t = {t} s)"), points: vec![(t, lo), (t, hi)], color: RED, dashed: true, width: 2 }
        })
    };
    let mut tensions = Vec::new();
    for cable in 0..4 {
        let r = runs(report, |i| report.checks[i].tensions_n.map(|t| t[cable]));
        tensions.extend(series(&format!("cable {}", cable + 1), r, CABLE_COLORS[cable], 2));
    }
    tensions.push(limit(format!("t_min = {} N", report.tension_min_n), report.tension_min_n, RGBColor(40, 80, 200)));
    tensions.push(limit(format!("t_max = {} N", report.tension_max_n), report.tension_max_n, RGBColor(150, 30, 30)));
    tensions.extend(marker(report.tension_min_n, report.tension_max_n));
    let mut margin = series("capacity margin", runs(report, |i| report.checks[i].margin_n), RGBColor(48, 104, 176), 2);
    margin.push(limit("0 (feasibility limit)".into(), 0.0, GREY));
    let (lo, hi) = report.checks.iter().filter_map(|c| c.margin_n).fold((0.0f64, 0.0f64), |(a, b), m| (a.min(m), b.max(m)));
    margin.extend(marker(lo, hi));
    let mut accel = series("|Ẍ|", runs(report, |i| Some(glam::DVec3::from_array(report.checks[i].acceleration_m_s2).length())), RGBColor(90, 90, 90), 3);
    for (axis, (name, color)) in [("a_x", RGBColor(31, 119, 180)), ("a_y", RGBColor(44, 160, 44)), ("a_z", RGBColor(214, 39, 40))].into_iter().enumerate() {
        accel.extend(series(name, runs(report, |i| Some(report.checks[i].acceleration_m_s2[axis])), color, 1));
    }
    let panels = [
        Panel { x_label: "t (s)".into(), y_label: "min 2-norm tension (N)".into(), series: tensions },
        Panel { x_label: "t (s)".into(), y_label: "margin (N)".into(), series: margin },
        Panel { x_label: "t (s)".into(), y_label: "acceleration (m/s²)".into(), series: accel },
    ];
    let verdict = match report.first_infeasible {
        Some(i) => format!("infeasible from sample {i} (t = {} s): {} of {} samples feasible", report.checks[i].t_s, report.feasible_samples, report.samples),
        None => format!("feasible at all {} samples", report.samples),
    };
    let fig = figure::line_figure(&panels, &format!("Camera move check: {verdict}\n{subtitle}"), 980, 280)?;
    write_png(out, "path_check.png", &fig)
}
