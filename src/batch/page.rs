//! `study.html`: a study on one self-contained page: what it is (name,
//! description, base robot, the keys swept and their values), its figure
//! (`study.svg`, embedded) and the main columns of `results.csv`, one row
//! per variant.

use crate::report::thousands;
use super::plot::StudyPlot;
use crate::render::figure::Figure;
use crate::report::html::{HtmlPage, Image, Table, generator_footer};
use crate::study::{Study, key_label};

/// Rows of the results table shown on the page; results.csv has them all.
const MAX_ROWS: usize = 2000;

/// The main results columns of results.csv, where it has them: column,
/// heading, the factor to the heading's unit and the decimals shown.
const COLUMNS: [(&str, &str, f64, usize); 8] = [
    ("static_m3", "static (m³)", 1.0, 1),
    ("dynamic_m3", "dynamic (m³)", 1.0, 1),
    ("dynamic_static_ratio", "dynamic / static (%)", 100.0, 2),
    ("isotropic_m3", "isotropic (m³)", 1.0, 1),
    ("static_side_m", "footprint side, static (m)", 1.0, 2),
    ("dynamic_side_m", "footprint side, dynamic (m)", 1.0, 2),
    ("a_max_median_m_s2", "capability a_max, median (m/s²)", 1.0, 2),
    ("winch_max_n", "largest winch tension needed (N)", 1.0, 1),
];

/// The heading of a coverage column of results.csv and its decimals
/// (`coverage_z5_dynamic_rect_x_m` → `z = 5 m: dynamic rectangle x (m)`, 2).
fn coverage_heading(column: &str) -> Option<(String, usize)> {
    let rest = column.strip_prefix("coverage_z")?;
    for ws in ["dynamic", "static"] {
        if let Some((z, figure)) = rest.split_once(&format!("_{ws}_")) {
            let (what, decimals) = match figure {
                "m2" => ("(m²)", 1),
                "rect_x_m" => ("rectangle x (m)", 2),
                "rect_y_m" => ("rectangle y (m)", 2),
                "pitch_percent" => ("pitch covered (%)", 2),
                _ => return None,
            };
            return Some((format!("z = {z} m: {ws} {what}"), decimals));
        }
    }
    None
}

/// A cell of results.csv for people: in the heading's unit, to `decimals`,
/// thousands grouped (`288068.0000` → `288,068.0`); a cell that is not a
/// number (empty: no value) as it is.
fn cell(text: &str, factor: f64, decimals: usize) -> String {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => thousands(v * factor, decimals),
        _ => text.to_string(),
    }
}


/// The page of `study`, whose results.csv is `csv_text` and whose figure is
/// `figure` (of `plot`).
pub fn study_page(study: &Study, csv_text: &str, plot: &StudyPlot, figure: &Figure) -> crate::error::Result<String> {
    let fail = |e: csv::Error| crate::error::Error::Internal(format!("reading back results.csv: {e}"));
    let mut reader = csv::Reader::from_reader(csv_text.as_bytes());
    let header: Vec<String> = reader.headers().map_err(fail)?.iter().map(String::from).collect();
    let records: Vec<csv::StringRecord> = reader.records().collect::<std::result::Result<_, _>>().map_err(fail)?;
    let at = |name: &str| header.iter().position(|h| h == name);

    let subtitle = if study.description.is_empty() { format!("{} variants", study.variants.len()) } else { study.description.clone() };
    let mut page = HtmlPage::new(&format!("Study {}", study.name), &subtitle);

    page.section("study", "The study");
    let mut facts: Vec<(String, String)> = vec![("name".into(), study.name.clone())];
    if !study.description.is_empty() {
        facts.push(("description".into(), study.description.clone()));
    }
    facts.push(("base robot".into(), study.base.clone()));
    for (k, key) in study.keys.iter().enumerate() {
        let mut values: Vec<String> = Vec::new();
        for v in &study.variants {
            let text = v.inputs.get(k).map(|(_, value)| value.to_string()).unwrap_or_default();
            if !values.contains(&text) {
                values.push(text);
            }
        }
        facts.push((format!("swept: {}", key_label(key)), format!("{} ({} values)", values.join(", "), values.len())));
    }
    if study.keys.is_empty() {
        facts.push(("swept".into(), "nothing: the base robot alone".into()));
    }
    facts.push(("variants".into(), study.variants.len().to_string()));
    let outputs: Vec<String> = study.outputs.iter().map(|o| format!("{o:?}").to_lowercase()).collect();
    facts.push(("outputs per variant".into(), if outputs.is_empty() { "the summary".into() } else { format!("the summary, {}", outputs.join(", ")) }));
    page.key_values(&facts);
    page.note("Beside this page: results.csv and results.json (every column, one row per variant), study.png and study.svg (the figure), study_series.json (its points), variants/<hash>/ (each variant's files).");

    page.section("figure", "Results against the swept keys");
    let svg = figure.svg_document();
    let x = match plot.x.as_str() {
        super::plot::VARIANT => "the variant's index".to_string(),
        super::plot::CABLES => "the cable count (entries of robot.pulleys)".to_string(),
        key => key_label(key),
    };
    let caption = format!("The main results of results.csv against {x}, one panel per result");
    page.figures(&[Image { bytes: svg.as_bytes(), mime: "image/svg+xml", caption: &caption, file: Some("study.svg") }]);

    page.section("results", "Results");
    let mut head: Vec<String> = vec!["variant".into()];
    head.extend(study.keys.iter().map(|k| key_label(k)));
    let mut present: Vec<(usize, String, f64, usize)> = COLUMNS.iter().filter_map(|(c, h, f, d)| at(c).map(|i| (i, h.to_string(), *f, *d))).collect();
    present.extend(header.iter().enumerate().filter_map(|(i, c)| coverage_heading(c).map(|(h, d)| (i, h, 1.0, d))));
    head.extend(present.iter().map(|(_, h, _, _)| h.clone()));
    head.push("hash (variants/…)".into());
    let mut table = Table::new(head);
    let key_at: Vec<Option<usize>> = study.keys.iter().map(|k| at(k)).collect();
    // Keys may be text (arrays, names), right-aligned when numbers; the hash is text.
    let numbers = |i: Option<usize>| i.is_some_and(|i| records.iter().all(|r| r.get(i).is_some_and(|c| c.trim().parse::<f64>().is_ok())));
    table.numeric = std::iter::once(true).chain(key_at.iter().map(|&i| numbers(i))).chain(present.iter().map(|_| true)).chain([false]).collect();
    let get = |r: &csv::StringRecord, i: Option<usize>| i.and_then(|i| r.get(i)).unwrap_or("").to_string();
    for r in records.iter().take(MAX_ROWS) {
        let mut row = vec![get(r, at("variant"))];
        row.extend(key_at.iter().map(|&i| get(r, i)));
        row.extend(present.iter().map(|(i, _, f, d)| cell(&get(r, Some(*i)), *f, *d)));
        row.push(get(r, at("hash")));
        table.row(row);
    }
    page.table(&table);
    if records.len() > MAX_ROWS {
        page.note(&format!("The first {MAX_ROWS} of {} variants; results.csv has them all.", records.len()));
    }
    Ok(page.finish(&generator_footer()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cells for people: grouped thousands, the column's decimals, the
    /// ratio in per cent; text and empty cells as they are.
    #[test]
    fn cells_are_formatted_for_people() {
        assert_eq!(cell("288068.0000", 1.0, 1), "288,068.0");
        assert_eq!(cell("0.813700", 100.0, 2), "81.37");
        assert_eq!(cell("979.94", 1.0, 1), "979.9");
        assert_eq!(cell("1234567", 1.0, 0), "1,234,567");
        assert_eq!(cell("-1234.5", 1.0, 1), "−1,234.5");
        assert_eq!(cell("", 1.0, 1), "");
        assert_eq!(cell("cpu", 1.0, 1), "cpu");
        assert_eq!(coverage_heading("coverage_z5_dynamic_m2"), Some(("z = 5 m: dynamic (m²)".to_string(), 1)));
    }
}
