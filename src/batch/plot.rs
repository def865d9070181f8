//! The study's figure, `study.png` and `study.svg`: the main results against
//! the swept keys, one panel per result, drawn from the numbers of
//! `results.csv` itself (so the figure shows what the table says), and
//! those points in `study_series.json`.
//!
//! A sweep (the variants are the cartesian product of the keys' values, in
//! the study's order) puts the numeric key with the most values on x and
//! draws one line per combination of the other keys' values. Anything else
//! (a `[[variant]]` list, keys that are not numbers) puts the variant index
//! on x, one labelled point per variant.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::output::OutputDir;
use crate::render::figure::{self, Figure, Panel, Series};
use crate::study::{key_label, key_value_label};
use plotters::style::RGBColor;

/// The results plotted, where results.csv has them: its column, the
/// panel's axis label and the factor from the column to the axis.
const RESULTS: [(&str, &str, f64); 8] = [
    ("static_m3", "static workspace (m³)", 1.0),
    ("dynamic_m3", "dynamic workspace (m³)", 1.0),
    ("dynamic_static_ratio", "dynamic / static (%)", 100.0),
    ("isotropic_m3", "isotropic workspace (m³)", 1.0),
    ("static_side_m", "footprint side, static (m)", 1.0),
    ("dynamic_side_m", "footprint side, dynamic (m)", 1.0),
    ("a_max_median_m_s2", "capability a_max, median (m/s²)", 1.0),
    ("winch_max_n", "largest winch tension needed (N)", 1.0),
];

/// The panel of dynamic coverage: one series per working height (its
/// column `coverage_z<z>_dynamic_m2`) and line.
pub const COVERAGE_PANEL: &str = "coverage_z*_dynamic_m2";

/// The x axis: a swept key, or `variant` (the index).
pub const VARIANT: &str = "variant";
/// The x axis of a study whose variants are rigs of different cable counts.
pub const CABLES: &str = "cables";

/// The figure's numbers (`study_series.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyPlot {
    /// The results.csv column on x: a swept key, or `variant`.
    pub x: String,
    pub panels: Vec<PlotPanel>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlotPanel {
    /// The results.csv column plotted.
    pub column: String,
    pub label: String,
    /// y = scale × the column's value.
    pub scale: f64,
    pub series: Vec<PlotSeries>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlotSeries {
    /// The other keys' values (`key = value, …`), or the variant's inputs;
    /// empty for a study's only line; in the coverage panel led by the
    /// height (`z = 5 m`).
    pub label: String,
    /// The results.csv column of this series when it is not the panel's
    /// (the coverage panel: `coverage_z5_dynamic_m2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub column: Option<String>,
    pub points: Vec<PlotPoint>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlotPoint {
    pub variant: usize,
    pub x: f64,
    pub y: f64,
}

/// results.csv as columns of text.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn parse(csv_text: &str) -> Result<Table> {
        let fail = |e: csv::Error| Error::Internal(format!("reading back results.csv: {e}"));
        let mut reader = csv::Reader::from_reader(csv_text.as_bytes());
        let header = reader.headers().map_err(fail)?.iter().map(String::from).collect();
        let rows = reader.records().map(|r| r.map(|r| r.iter().map(String::from).collect())).collect::<std::result::Result<_, _>>().map_err(fail)?;
        Ok(Table { header, rows })
    }

    fn column(&self, name: &str) -> Option<Vec<&str>> {
        let i = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r.get(i).map_or("", String::as_str)).collect())
    }
}

fn number(cell: &str) -> Option<f64> {
    cell.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Whether the rows are the cartesian product of the keys' values, the
/// last key fastest (as `[sweep]` expands): then the values of each key
/// in order of first appearance, else None.
fn product_axes(keys: &[Vec<&str>]) -> Option<Vec<Vec<String>>> {
    let n = keys.first().map_or(0, Vec::len);
    let axes: Vec<Vec<String>> = keys
        .iter()
        .map(|col| {
            let mut seen: Vec<String> = Vec::new();
            for v in col {
                if !seen.iter().any(|s| s == v) {
                    seen.push(v.to_string());
                }
            }
            seen
        })
        .collect();
    if axes.iter().map(Vec::len).product::<usize>() != n {
        return None;
    }
    for row in 0..n {
        let mut stride = 1;
        for (col, axis) in keys.iter().zip(&axes).rev() {
            if col[row] != axis[(row / stride) % axis.len()] {
                return None;
            }
            stride *= axis.len();
        }
    }
    Some(axes)
}

/// The plot of a study's results (`keys` the swept keys, `csv_text` its
/// results.csv).
pub fn study_plot(keys: &[String], csv_text: &str) -> Result<StudyPlot> {
    let table = Table::parse(csv_text)?;
    let variants: Vec<usize> = table
        .column("variant")
        .ok_or_else(|| Error::Internal("results.csv has no variant column".into()))?
        .iter()
        .map(|v| v.parse().map_err(|_| Error::Internal(format!("results.csv: variant `{v}` is not an index"))))
        .collect::<Result<_>>()?;
    let key_columns: Vec<Vec<&str>> = keys.iter().map(|k| table.column(k).ok_or_else(|| Error::Internal(format!("results.csv has no column {k}")))).collect::<Result<_>>()?;
    // The x key: numeric in every row, the most values (the first of equals).
    let x_key = product_axes(&key_columns).and_then(|axes| {
        (0..keys.len())
            .filter(|&k| axes[k].len() >= 2 && key_columns[k].iter().all(|v| number(v).is_some()))
            .fold(None, |best: Option<usize>, k| match best {
                Some(b) if axes[b].len() >= axes[k].len() => Some(b),
                _ => Some(k),
            })
    });
    // Rigs given by their pulleys alone: the cable count is the x axis
    // when it tells every variant apart (the redundancy study).
    let counts: Option<Vec<f64>> = (x_key.is_none() && keys.len() == 1 && keys[0] == "robot.pulleys")
        .then(|| key_columns[0].iter().map(|v| serde_json::from_str::<Vec<serde_json::Value>>(v).ok().map(|a| a.len() as f64)).collect::<Option<Vec<f64>>>())
        .flatten()
        .filter(|c| c.iter().enumerate().all(|(i, a)| c[..i].iter().all(|b| b != a)));
    // Each row's line (by the other keys' values) and x.
    let (x_name, lines): (String, Vec<(String, f64)>) = match x_key {
        _ if counts.is_some() => (CABLES.to_string(), counts.clone().unwrap_or_default().into_iter().map(|c| (String::new(), c)).collect()),
        Some(k) => {
            let lines = (0..variants.len())
                .map(|row| {
                    let others: Vec<String> = (0..keys.len()).filter(|&j| j != k).map(|j| key_value_label(&keys[j], key_columns[j][row])).collect();
                    (others.join(", "), number(key_columns[k][row]).unwrap_or(f64::NAN))
                })
                .collect();
            (keys[k].clone(), lines)
        }
        None => {
            let lines = variants
                .iter()
                .enumerate()
                .map(|(row, &v)| {
                    let inputs: Vec<String> = keys.iter().zip(&key_columns).map(|(k, col)| key_value_label(k, col[row])).collect();
                    let label = if inputs.is_empty() { format!("variant {v}") } else { format!("variant {v}: {}", inputs.join(", ")) };
                    (label, v as f64)
                })
                .collect();
            (VARIANT.to_string(), lines)
        }
    };
    let mut names: Vec<&str> = Vec::new();
    for (label, _) in &lines {
        if !names.contains(&label.as_str()) {
            names.push(label);
        }
    }
    let mut panels = Vec::new();
    for (column, label, scale) in RESULTS {
        let Some(cells) = table.column(column) else { continue };
        let series: Vec<PlotSeries> = names
            .iter()
            .map(|name| {
                let mut points: Vec<PlotPoint> = (0..variants.len())
                    .filter(|&row| lines[row].0 == *name)
                    .filter_map(|row| Some(PlotPoint { variant: variants[row], x: lines[row].1, y: number(cells[row])? * scale }))
                    .collect();
                points.sort_by(|a, b| a.x.total_cmp(&b.x));
                PlotSeries { label: if names.len() == 1 && (x_key.is_some() || counts.is_some()) { String::new() } else { name.to_string() }, column: None, points }
            })
            .collect();
        if series.iter().any(|s| !s.points.is_empty()) {
            panels.push(PlotPanel { column: column.to_string(), label: label.to_string(), scale, series });
        }
    }
    // Dynamic coverage: a series per working height and line.
    let mut series = Vec::new();
    for column in table.header.iter().filter(|h| h.starts_with("coverage_z") && h.ends_with("_dynamic_m2")) {
        let z = &column["coverage_z".len()..column.len() - "_dynamic_m2".len()];
        let Some(cells) = table.column(column) else { continue };
        for name in &names {
            let mut points: Vec<PlotPoint> = (0..variants.len())
                .filter(|&row| lines[row].0 == *name)
                .filter_map(|row| Some(PlotPoint { variant: variants[row], x: lines[row].1, y: number(cells[row])? }))
                .collect();
            points.sort_by(|a, b| a.x.total_cmp(&b.x));
            let label = if names.len() == 1 && x_key.is_some() { format!("z = {z} m") } else { format!("z = {z} m, {name}") };
            if !points.is_empty() {
                series.push(PlotSeries { label, column: Some(column.clone()), points });
            }
        }
    }
    if !series.is_empty() {
        panels.push(PlotPanel { column: COVERAGE_PANEL.to_string(), label: "dynamic coverage (m²)".to_string(), scale: 1.0, series });
    }
    Ok(StudyPlot { x: x_name, panels })
}

/// Line `i` of `n`: the ten categorical colours, a ramp beyond ten.
fn color(i: usize, n: usize) -> RGBColor {
    if n <= 10 {
        let c = colorous::TABLEAU10[i % 10];
        RGBColor(c.r, c.g, c.b)
    } else {
        let c = colorous::VIRIDIS.eval_rational(i, n.max(2));
        RGBColor(c.r, c.g, c.b)
    }
}

/// The figure of `plot`, titled with the study's name and what it is.
pub fn study_figure(plot: &StudyPlot, name: &str, description: &str) -> Result<Figure> {
    let x_label = match plot.x.as_str() {
        VARIANT => "variant (index in results.csv)".to_string(),
        CABLES => "cables (entries of robot.pulleys)".to_string(),
        key => key_label(key),
    };
    let panels: Vec<Panel> = plot
        .panels
        .iter()
        .map(|p| {
            let n = p.series.len();
            let mut series = Vec::new();
            for (i, s) in p.series.iter().enumerate() {
                let pts: Vec<(f64, f64)> = s.points.iter().map(|q| (q.x, q.y)).collect();
                if pts.len() > 1 {
                    series.push(Series { label: s.label.clone(), points: pts.clone(), color: color(i, n), dashed: false, width: 2 });
                    // Each variant's point marked on its line (unlabelled: in the legend once).
                    series.extend(pts.iter().map(|&q| Series { label: String::new(), points: vec![q], color: color(i, n), dashed: false, width: 0 }));
                } else {
                    series.push(Series { label: s.label.clone(), points: pts, color: color(i, n), dashed: false, width: 2 });
                }
            }
            Panel { x_label: x_label.clone(), y_label: p.label.clone(), series }
        })
        .collect();
    if panels.is_empty() {
        return Err(Error::Internal("results.csv has no results to plot".into()));
    }
    let mut title = format!("Study {name}");
    if !description.is_empty() {
        title.push('\n');
        title.push_str(description);
    }
    figure::line_figure(&panels, &title, 900, 260)
}

/// `study.png`, `study.svg` and `study_series.json` of a study's results
/// into `out`; the plot and the files' names.
pub fn write_study_figure(out: &OutputDir, name: &str, description: &str, keys: &[String], csv_text: &str) -> Result<(StudyPlot, Figure)> {
    let plot = study_plot(keys, csv_text)?;
    let fig = study_figure(&plot, name, description)?;
    crate::report::write_figure(out, "study", &fig)?;
    out.write_json("study_series.json", &plot)?;
    Ok((plot, fig))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys<'a>(cols: &[&[&'a str]]) -> Vec<Vec<&'a str>> {
        cols.iter().map(|c| c.to_vec()).collect()
    }

    /// Sweeps are recognised as products in the study's order; other
    /// lists are not.
    #[test]
    fn sweeps_are_cartesian_products() {
        let sweep = keys(&[&["10", "10", "10", "40", "40", "40"], &["0", "1", "2", "0", "1", "2"]]);
        assert_eq!(product_axes(&sweep).unwrap(), vec![vec!["10", "40"], vec!["0", "1", "2"]]);
        let reordered = keys(&[&["10", "40", "10", "40"], &["0", "0", "1", "1"]]);
        assert!(product_axes(&reordered).is_none());
        let partial = keys(&[&["10", "10", "40"], &["0", "1", "0"]]);
        assert!(product_axes(&partial).is_none());
        assert_eq!(product_axes(&keys(&[&["3", "1", "2"]])).unwrap(), vec![vec!["3", "1", "2"]]);
    }

    const CSV: &str = "variant,hash,robot.mass,motion.acceleration,static_m3,dynamic_m3,dynamic_static_ratio,backend\n\
        0,a,10,0,100.5,100.5,1.000000,cpu\n\
        1,b,10,1,100.5,90.25,0.898010,cpu\n\
        2,c,10,2,100.5,80,0.796020,cpu\n\
        3,d,40,0,70,70,1.000000,cpu\n\
        4,e,40,1,70,50,0.714286,cpu\n\
        5,f,40,2,70,30,0.428571,cpu\n";

    /// Two keys: x the one with more values, a line per value of the other.
    #[test]
    fn a_sweep_plots_a_line_per_value_of_the_other_key() {
        let plot = study_plot(&["robot.mass".into(), "motion.acceleration".into()], CSV).unwrap();
        assert_eq!(plot.x, "motion.acceleration");
        assert_eq!(plot.panels.iter().map(|p| p.column.as_str()).collect::<Vec<_>>(), ["static_m3", "dynamic_m3", "dynamic_static_ratio"]);
        let dynamic = &plot.panels[1];
        assert_eq!(dynamic.series.iter().map(|s| s.label.as_str()).collect::<Vec<_>>(), ["robot.mass = 10 kg", "robot.mass = 40 kg"]);
        assert_eq!(dynamic.series[1].points, [PlotPoint { variant: 3, x: 0.0, y: 70.0 }, PlotPoint { variant: 4, x: 1.0, y: 50.0 }, PlotPoint { variant: 5, x: 2.0, y: 30.0 }]);
        assert!((plot.panels[2].series[0].points[1].y - 89.801).abs() < 1e-9);
    }

    /// Not a product (three of the six): one labelled point per variant at
    /// its index; two of them with one key constant are a product, swept
    /// along the other.
    #[test]
    fn a_variant_list_plots_a_point_per_variant() {
        let rows = |keep: &[usize]| -> String { CSV.lines().enumerate().filter(|(i, _)| *i == 0 || keep.contains(&(i - 1))).map(|(_, l)| format!("{l}\n")).collect() };
        let keys = ["robot.mass".to_string(), "motion.acceleration".to_string()];
        let plot = study_plot(&keys, &rows(&[0, 2, 4])).unwrap();
        assert_eq!(plot.x, VARIANT);
        let labels: Vec<&str> = plot.panels[0].series.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(labels, ["variant 0: robot.mass = 10 kg, motion.acceleration = 0 m/s²", "variant 2: robot.mass = 10 kg, motion.acceleration = 2 m/s²", "variant 4: robot.mass = 40 kg, motion.acceleration = 1 m/s²"]);
        assert_eq!(plot.panels[1].series[2].points, [PlotPoint { variant: 4, x: 4.0, y: 50.0 }]);
        let line = study_plot(&keys, &rows(&[1, 4])).unwrap();
        assert_eq!(line.x, "robot.mass");
        assert_eq!(line.panels[1].series[0].points.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>(), [(10.0, 90.25), (40.0, 50.0)]);
        let fig = study_figure(&plot, "t", "").unwrap();
        assert!(fig.svg_document().contains("variant 4: robot.mass = 40 kg"));
    }

    /// Rigs given by their pulleys plot against their cable count; equal
    /// counts fall back to the variant index.
    #[test]
    fn rigs_of_different_cable_counts_plot_against_the_count() {
        let csv = "variant,hash,robot.pulleys,static_m3,dynamic_m3,dynamic_static_ratio,backend\n\
            0,a,\"[[1,1,5],[-1,1,5],[-1,-1,5],[1,-1,5]]\",10,8,0.8,cpu\n\
            1,b,\"[[1,1,5],[0,1,5],[-1,1,5],[-1,-1,5],[0,-1,5],[1,-1,5]]\",11,9,0.82,cpu\n\
            2,c,\"[[1,0,5],[-1,1,5],[-1,-1,5]]\",7,5,0.71,cpu\n";
        let plot = study_plot(&["robot.pulleys".into()], csv).unwrap();
        assert_eq!(plot.x, CABLES);
        assert_eq!(plot.panels[0].series.len(), 1);
        assert_eq!(plot.panels[0].series[0].points.iter().map(|p| (p.variant, p.x, p.y)).collect::<Vec<_>>(), [(2, 3.0, 7.0), (0, 4.0, 10.0), (1, 6.0, 11.0)]);
        assert!(study_figure(&plot, "r", "").unwrap().svg_document().contains("cables (entries of robot.pulleys)"));
        let same = csv.replace("[[1,0,5],[-1,1,5],[-1,-1,5]]", "[[2,2,5],[-2,2,5],[-2,-2,5],[2,-2,5]]");
        assert_eq!(study_plot(&["robot.pulleys".into()], &same).unwrap().x, VARIANT);
    }

    /// The x axis names the key's unit, an unknown key as it is; the
    /// winch and capability columns, when results.csv has them, are panels.
    #[test]
    fn axes_carry_units_and_winch_and_capability_are_panels() {
        let csv = "variant,hash,robot.tension_max,static_m3,dynamic_m3,dynamic_static_ratio,a_max_median_m_s2,a_max_max_m_s2,winch_max_n,winch_p95_n,winch_median_n,backend\n\
            0,a,500,10,8,0.8,3.5,9,480.5,400,300,cpu\n\
            1,b,980,12,11,0.9167,5.1,9.4,979.9,885.2,404.9,cpu\n";
        let plot = study_plot(&["robot.tension_max".into()], csv).unwrap();
        let columns: Vec<&str> = plot.panels.iter().map(|p| p.column.as_str()).collect();
        assert_eq!(columns, ["static_m3", "dynamic_m3", "dynamic_static_ratio", "a_max_median_m_s2", "winch_max_n"]);
        assert_eq!(plot.panels[4].label, "largest winch tension needed (N)");
        assert_eq!(plot.panels[4].series[0].points.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>(), [(500.0, 480.5), (980.0, 979.9)]);
        assert_eq!(plot.panels[3].series[0].points[1].y, 5.1);
        let svg = study_figure(&plot, "t", "").unwrap().svg_document();
        for label in ["robot.tension_max (N)", "largest winch tension needed (N)", "capability a_max, median (m/s²)"] {
            assert!(svg.contains(&format!(">{label}<")), "the figure lacks {label:?}");
        }
        let other = study_plot(&["robot.colour".into()], &csv.replace("robot.tension_max", "robot.colour")).unwrap();
        assert!(study_figure(&other, "t", "").unwrap().svg_document().contains(">robot.colour<"));
    }
}
