//! Line plots: panels of series over a shared x axis.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::*;

/// One curve of a line plot.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    /// Dashed reference lines (limits) instead of data.
    pub dashed: bool,
    /// Line width, px (wider lines drawn first stay visible under narrower
    /// ones where curves coincide).
    pub width: u32,
}

/// One panel of a line plot.
pub struct Panel {
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

pub(super) fn range_of(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !(lo < hi) {
        let c = if lo.is_finite() { lo } else { 0.0 };
        return c - 1.0..c + 1.0;
    }
    let pad = (hi - lo) * 0.06;
    lo - pad..hi + pad
}

/// Room under a line plot for its legend: rows of entries, px (0 without one).
pub(super) fn line_legend_height(entries: &[&Series], width: u32) -> u32 {
    match legend_layout(entries.iter().map(|s| s.label.as_str()), LINE_LEFT, width as i32).last() {
        None => 0,
        Some((_, row)) => (*row as u32 + 1) * LEGEND_ROW + 8,
    }
}

/// The plotting area's left edge in a line plot's panel: its margin and the
/// room for the y labels.
pub(super) const LINE_MARGIN: u32 = 12;
pub(super) const LINE_Y_LABELS: u32 = 70;
pub(super) const LINE_LEFT: i32 = (LINE_MARGIN + LINE_Y_LABELS) as i32;

/// Stacked line-plot panels sharing a title, each with axes and, in rows
/// under its axes, its legend (never over the curves).
pub fn line_figure(panels: &[Panel], title: &str, width: u32, panel_height: u32) -> Result<Figure> {
    line_figure_with_plot_areas(panels, title, width, panel_height).map(|(fig, _)| fig)
}

/// The order a panel's curves are drawn in: data first, wider under
/// narrower (a stable sort, so equal widths keep their order), so that
/// curves that coincide (cables in symmetric pairs) each stay visible as a
/// band around the narrower ones; the dashed limit lines last, on top of
/// the data they bound.
pub(super) fn draw_order(series: &[Series]) -> Vec<&Series> {
    let mut order: Vec<&Series> = series.iter().collect();
    order.sort_by_key(|s| (s.dashed, std::cmp::Reverse(s.width)));
    order
}

/// A plotting area in figure pixels: its x and y ranges.
type PlotArea = (Range<i32>, Range<i32>);

/// [`line_figure`], with each panel's plotting area.
pub(super) fn line_figure_with_plot_areas(panels: &[Panel], title: &str, width: u32, panel_height: u32) -> Result<(Figure, Vec<PlotArea>)> {
    register_font();
    let title = &wrap_title(title, width);
    let top = top_of(title);
    let entries: Vec<Vec<&Series>> = panels.iter().map(|p| p.series.iter().filter(|s| !s.label.is_empty()).collect()).collect();
    let heights: Vec<u32> = entries.iter().map(|e| panel_height + line_legend_height(e, width)).collect();
    let h = top + heights.iter().sum::<u32>();
    let d = LineDrawing { panels, entries, heights, title, top, width, panel_height };
    Figure::drawn(width, h, title, &d)
}

pub(super) struct LineDrawing<'a> {
    panels: &'a [Panel],
    /// Each panel's labelled series.
    entries: Vec<Vec<&'a Series>>,
    /// Each panel's height with its legend, px.
    heights: Vec<u32>,
    title: &'a str,
    top: u32,
    width: u32,
    panel_height: u32,
}

impl Draw for LineDrawing<'_> {
    type Layout = Vec<PlotArea>;
    fn draw<S: Surface>(&self, surface: &mut S) -> Result<Vec<PlotArea>> {
        let (width, panel_height) = (self.width, self.panel_height);
        let mut areas = Vec::new();
        let root = surface.backend().into_drawing_area();
        drawing(root.fill(&WHITE))?;
        draw_title(&root, self.title)?;
        let mut y0 = self.top;
        for ((panel, entries), panel_h) in self.panels.iter().zip(&self.entries).zip(&self.heights) {
            let area = root.clone().shrink((0, y0), (width, *panel_h));
            y0 += panel_h;
            let (chart_area, legend_area) = area.split_vertically(panel_height);
            let x = range_of(panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
            let y = range_of(panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
            let (fx, fy) = (tick_formatter(&x, LABELS), tick_formatter(&y, LABELS));
            let mut chart = drawing(
                ChartBuilder::on(&chart_area)
                    .margin(LINE_MARGIN)
                    .margin_right(24)
                    .x_label_area_size(46)
                    .y_label_area_size(LINE_Y_LABELS)
                    .build_cartesian_2d(x, y),
            )?;
            drawing(
                chart
                    .configure_mesh()
                    .x_labels(LABELS)
                    .y_labels(LABELS)
                    .x_label_formatter(&fx)
                    .y_label_formatter(&fy)
                    .x_desc(panel.x_label.as_str())
                    .y_desc(panel.y_label.as_str())
                    .label_style(text(12))
                    .axis_desc_style(text(13))
                    .light_line_style(RGBColor(235, 235, 235))
                    .draw(),
            )?;
            for s in draw_order(&panel.series) {
                let color = s.color;
                let style = color.stroke_width(s.width);
                if s.points.len() == 1 {
                    // A lone sample has no line to draw: mark it.
                    drawing(chart.draw_series(s.points.iter().map(|p| Circle::new(*p, 3 + s.width, color.filled()))))?;
                } else if s.dashed {
                    drawing(chart.draw_series(DashedLineSeries::new(s.points.iter().copied(), 8, 5, style)))?;
                } else {
                    drawing(chart.draw_series(LineSeries::new(s.points.iter().copied(), style)))?;
                }
            }
            // In figure pixels.
            areas.push(chart.plotting_area().get_pixel_range());
            // A series without a label (a continuation of another) stays out of the legend.
            draw_line_legend(&legend_area, entries)?;
        }
        drawing(root.present())?;
        Ok(areas)
    }
}

/// A line plot's legend: for each labelled series a short stretch of its
/// line (its colour, width and dashes) and its label, in rows.
pub(super) fn draw_line_legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[&Series]) -> Result<()> {
    let width = area.dim_in_pixel().0 as i32;
    for (s, (x, row)) in entries.iter().zip(legend_layout(entries.iter().map(|s| s.label.as_str()), LINE_LEFT, width)) {
        let y = 4 + row * LEGEND_ROW as i32 + 8;
        let style = s.color.stroke_width(s.width.min(10));
        if s.dashed {
            drawing(area.draw(&PathElement::new([(x, y), (x + 7, y)], style)))?;
            drawing(area.draw(&PathElement::new([(x + 11, y), (x + 18, y)], style)))?;
        } else {
            drawing(area.draw(&PathElement::new([(x, y), (x + 18, y)], style)))?;
        }
        drawing(area.draw_text(&s.label, &text(13).pos(Pos::new(HPos::Left, VPos::Center)), (x + 24, y)))?;
    }
    Ok(())
}
