//! The figure of `cablespace check-path`: tensions and margin over time.

use plotters::style::RGBColor;

use super::{LIMIT_WIDTH, T_MAX_COLOR, T_MIN_COLOR, limit_series, write_figure};
use crate::error::Result;
use crate::output::OutputDir;
use crate::render::figure::{self, Panel, Series};
use crate::trajectory::PathReport;

const GREY: RGBColor = RGBColor(60, 60, 60);
/// The first infeasible sample: a colour no cable, limit or curve here has.
const MARKER: RGBColor = RGBColor(220, 0, 170);
/// |Ẍ| and its components, in colours apart from the cables' (the axes are
/// not cables). The components nest like the cables (see [`super::CABLE_WIDTHS`]):
/// a_x and a_y are both 0 on a vertical move, and |Ẍ| is |a_z| there.
const ACCEL: [(&str, RGBColor, u32); 4] =
    [("|Ẍ|", RGBColor(90, 90, 90), 8), ("a_x", RGBColor(23, 190, 207), 6), ("a_y", RGBColor(188, 189, 34), 3), ("a_z", RGBColor(31, 60, 140), 2)];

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
    let limit = |label: String, v: f64, color: RGBColor| limit_series(label, v, (t0, t1), color);
    let marker = |lo: f64, hi: f64| {
        report.first_infeasible.map(|i| {
            let t = report.checks[i].t_s;
            Series { label: format!("first infeasible sample ({i}, t = {t} s)"), points: vec![(t, lo), (t, hi)], color: MARKER, dashed: true, width: LIMIT_WIDTH }
        })
    };
    let mut tensions = Vec::new();
    for cable in 0..report.cables {
        let r = runs(report, |i| report.checks[i].tensions_n.as_ref().map(|t| t[cable]));
        let (color, width) = super::cable_style(cable);
        tensions.extend(series(&format!("cable {}", cable + 1), r, color, width));
    }
    tensions.push(limit(format!("t_min = {} N", report.tension_min_n), report.tension_min_n, T_MIN_COLOR));
    tensions.push(limit(format!("t_max = {} N", report.tension_max_n), report.tension_max_n, T_MAX_COLOR));
    tensions.extend(marker(report.tension_min_n, report.tension_max_n));
    let heavy = report.cable_linear_density_kg_m.is_some();
    let mut margin = series(if heavy { "vertical-force margin (heavy cables)" } else { "capacity margin" }, runs(report, |i| report.checks[i].margin_n), RGBColor(48, 104, 176), 2);
    margin.push(limit("0 (feasibility limit)".into(), 0.0, GREY));
    let (lo, hi) = report.checks.iter().filter_map(|c| c.margin_n).fold((0.0f64, 0.0f64), |(a, b), m| (a.min(m), b.max(m)));
    margin.extend(marker(lo, hi));
    let (name, color, width) = ACCEL[0];
    let mut accel = series(name, runs(report, |i| Some(glam::DVec3::from_array(report.checks[i].acceleration_m_s2).length())), color, width);
    for (axis, (name, color, width)) in ACCEL[1..].iter().copied().enumerate() {
        accel.extend(series(name, runs(report, |i| Some(report.checks[i].acceleration_m_s2[axis])), color, width));
    }
    let panels = [
        Panel { x_label: "t (s)".into(), y_label: if heavy { "pulley-end tension (N)".into() } else { "min 2-norm tension (N)".into() }, series: tensions },
        Panel { x_label: "t (s)".into(), y_label: "margin (N)".into(), series: margin },
        Panel { x_label: "t (s)".into(), y_label: "acceleration (m/s²)".into(), series: accel },
    ];
    let verdict = match report.first_infeasible {
        Some(i) => format!("infeasible from sample {i} (t = {} s): {} of {} samples feasible", report.checks[i].t_s, report.feasible_samples, report.samples),
        None => format!("feasible at all {} samples", report.samples),
    };
    let fig = figure::line_figure(&panels, &format!("Camera move check: {verdict}\n{subtitle}"), 980, 280)?;
    write_figure(out, "path_check", &fig)
}
