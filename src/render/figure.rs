//! Figures a person reads without the code: axes in metres, ticks, colour
//! bars, legends and titles (plotters, with the DejaVu Sans font shipped in
//! `assets/fonts`) drawn around a raster, encoded as PNG.

use std::io::Write;
use std::ops::Range;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::prelude::*;

use super::{Colormap, Raster};
use crate::error::{Error, Result};

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; failing to parse it is a build defect.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

fn drawing<T, E: std::fmt::Debug>(r: std::result::Result<T, E>) -> Result<T> {
    r.map_err(|e| Error::Render(format!("{e:?}")))
}

/// An RGB image ready to be written as PNG.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Figure {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Figure {
    fn blank(width: u32, height: u32) -> Self {
        Figure { width, height, rgb: vec![255; (width * height * 3) as usize] }
    }

    /// Copy a raster into the figure with its top-left corner at (x0, y0).
    fn blit(&mut self, raster: &Raster, x0: i32, y0: i32) {
        for y in 0..raster.height as i32 {
            for x in 0..raster.width as i32 {
                let (fx, fy) = (x0 + x, y0 + y);
                if fx < 0 || fy < 0 || fx >= self.width as i32 || fy >= self.height as i32 {
                    continue;
                }
                let p = raster.pixels[(y as u32 * raster.width + x as u32) as usize];
                let o = ((fy as u32 * self.width + fx as u32) * 3) as usize;
                self.rgb[o..o + 3].copy_from_slice(&p[..3]);
            }
        }
    }

    pub fn write_png(&self, w: &mut impl Write) -> std::io::Result<()> {
        use image::ImageEncoder;
        image::codecs::png::PngEncoder::new(w)
            .write_image(&self.rgb, self.width, self.height, image::ExtendedColorType::Rgb8)
            .map_err(std::io::Error::other)
    }
}

fn text(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

/// A title, and the lines after a newline as smaller subtitles.
fn draw_title(area: &DrawingArea<BitMapBackend, Shift>, title: &str) -> Result<()> {
    for (n, line) in title.lines().enumerate() {
        let (size, y) = if n == 0 { (17, 10) } else { (13, 16 + 18 * n as i32) };
        drawing(area.draw_text(line, &text(size), (12, y)))?;
    }
    Ok(())
}

/// A colour bar: the map, the values at its ends, and what they measure.
pub struct ColorBar<'a> {
    pub colormap: &'a Colormap,
    pub range: (f64, f64),
    pub label: &'a str,
}

/// Legend entries drawn under a plot: a swatch and a label.
pub type Legend<'a> = &'a [([u8; 4], &'a str)];

const LEFT: u32 = 78;
const BOTTOM: u32 = 58;
/// Room for a title and two subtitle lines.
const TOP: u32 = 76;
const RIGHT: u32 = 18;
const BAR: u32 = 120;
const LEGEND_ROW: u32 = 24;

/// A raster over x ∈ `x`, y ∈ `y` (m) with axes, an optional colour bar,
/// a legend and a title. The raster is placed pixel for pixel.
pub fn map_figure(raster: &Raster, x: Range<f64>, y: Range<f64>, bar: Option<ColorBar>, legend: Legend, title: &str) -> Result<Figure> {
    map_figure_with_axes(raster, (x, "x (m)"), (y, "y (m)"), bar, legend, title)
}

/// [`map_figure`] with named axes (e.g. a vertical section's x and z).
pub fn map_figure_with_axes(
    raster: &Raster,
    (x, x_desc): (Range<f64>, &str),
    (y, y_desc): (Range<f64>, &str),
    bar: Option<ColorBar>,
    legend: Legend,
    title: &str,
) -> Result<Figure> {
    register_font();
    let bar_w = if bar.is_some() { BAR } else { 0 };
    let w = LEFT + raster.width + RIGHT + bar_w;
    let legend_h = match legend_rows(legend, LEFT as i32, LEFT + raster.width + RIGHT) {
        0 => 0,
        rows => rows * LEGEND_ROW + 6,
    };
    let h = TOP + raster.height + BOTTOM + legend_h;
    let mut fig = Figure::blank(w, h);
    let plot_origin;
    {
        let root = BitMapBackend::with_buffer(&mut fig.rgb, (w, h)).into_drawing_area();
        drawing(root.fill(&WHITE))?;
        draw_title(&root, title)?;
        let (main, side) = root.split_horizontally(LEFT + raster.width + RIGHT);
        let (chart_area, legend_area) = main.split_vertically(TOP + raster.height + BOTTOM);
        let mut chart = drawing(
            ChartBuilder::on(&chart_area)
                .margin_top(TOP)
                .margin_right(RIGHT)
                .x_label_area_size(BOTTOM)
                .y_label_area_size(LEFT)
                .build_cartesian_2d(x.clone(), y.clone()),
        )?;
        drawing(
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(x_desc)
                .y_desc(y_desc)
                .label_style(text(13))
                .axis_desc_style(text(14))
                .draw(),
        )?;
        let (px, py) = chart.plotting_area().get_pixel_range();
        plot_origin = (px.start, py.start);
        if let Some(bar) = &bar {
            draw_color_bar(&side, bar, raster.height)?;
        }
        draw_legend(&legend_area, legend, LEFT as i32)?;
        drawing(root.present())?;
    }
    fig.blit(raster, plot_origin.0, plot_origin.1);
    Ok(fig)
}

fn draw_color_bar(area: &DrawingArea<BitMapBackend, Shift>, bar: &ColorBar, height: u32) -> Result<()> {
    let (lo, hi) = bar.range;
    let (lo, hi) = if hi > lo { (lo, hi) } else { (lo, lo + 1.0) };
    let mut chart = drawing(
        ChartBuilder::on(area)
            .margin_top(TOP)
            .margin_bottom(BOTTOM)
            // BAR = 10 + 24 (the bar) + 70 (ticks and the rotated label) + 16.
            .margin_left(10)
            .margin_right(16)
            .y_label_area_size(0)
            .right_y_label_area_size(70)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map(|c| c.set_secondary_coord(0.0..1.0, lo..hi)),
    )?;
    // One band per pixel row (a band per table entry would be thinner than
    // a pixel on short bars, and plotters draws nothing for those).
    let (_, rows) = chart.plotting_area().get_pixel_range();
    let bands = ((rows.end - rows.start).max(1)) as usize;
    let n = bar.colormap.colors.len();
    let step = (hi - lo) / bands as f64;
    drawing(chart.draw_series((0..bands).map(|i| {
        let c = bar.colormap.colors[((i as f64 + 0.5) / bands as f64 * n as f64) as usize % n];
        let y0 = lo + i as f64 * step;
        Rectangle::new([(0.0, y0), (1.0, y0 + step * 1.5)], RGBColor(c[0], c[1], c[2]).filled())
    })))?;
    drawing(
        chart
            .configure_secondary_axes()
            .y_desc(bar.label)
            .label_style(text(12))
            .axis_desc_style(text(13))
            .y_labels(8)
            .draw(),
    )?;
    let _ = height;
    Ok(())
}


/// Where each legend entry goes: (x, row), wrapping to a new row before
/// `width` pixels.
fn legend_layout(legend: Legend, x0: i32, width: i32) -> Vec<(i32, i32)> {
    let mut x = x0;
    let mut row = 0;
    legend
        .iter()
        .map(|(_, label)| {
            let w = 30 + 8 * label.chars().count() as i32;
            if x > x0 && x + w > width {
                x = x0;
                row += 1;
            }
            let at = (x, row);
            x += w;
            at
        })
        .collect()
}

/// Rows a legend takes within `width` pixels.
fn legend_rows(legend: Legend, x0: i32, width: u32) -> u32 {
    legend_layout(legend, x0, width as i32).last().map_or(0, |(_, r)| *r as u32 + 1)
}

fn draw_legend(area: &DrawingArea<BitMapBackend, Shift>, legend: Legend, x0: i32) -> Result<()> {
    let width = area.dim_in_pixel().0 as i32;
    for ((color, label), (x, row)) in legend.iter().zip(legend_layout(legend, x0, width)) {
        let y = 4 + row * LEGEND_ROW as i32;
        drawing(area.draw(&Rectangle::new([(x, y), (x + 16, y + 16)], RGBColor(color[0], color[1], color[2]).filled())))?;
        drawing(area.draw(&Rectangle::new([(x, y), (x + 16, y + 16)], BLACK.stroke_width(1))))?;
        drawing(area.draw_text(label, &text(13), (x + 22, y + 1)))?;
    }
    Ok(())
}

/// Figures one above the other, left-aligned on white.
pub fn stack_vertically(figures: &[Figure]) -> Figure {
    let w = figures.iter().map(|f| f.width).max().unwrap_or(1);
    let h = figures.iter().map(|f| f.height).sum::<u32>().max(1);
    let mut out = Figure::blank(w, h);
    let mut y0 = 0;
    for f in figures {
        for y in 0..f.height {
            let src = &f.rgb[(y * f.width * 3) as usize..((y + 1) * f.width * 3) as usize];
            let o = ((y0 + y) * w * 3) as usize;
            out.rgb[o..o + src.len()].copy_from_slice(src);
        }
        y0 += f.height;
    }
    out
}

/// A raster with a title and a legend, no axes (the 3-D view).
pub fn picture_figure(raster: &Raster, legend: Legend, title: &str) -> Result<Figure> {
    register_font();
    let legend_h = if legend.is_empty() { 0 } else { LEGEND_ROW + 6 };
    let (w, h) = (raster.width, TOP + raster.height + legend_h);
    let mut fig = Figure::blank(w, h);
    {
        let root = BitMapBackend::with_buffer(&mut fig.rgb, (w, h)).into_drawing_area();
        drawing(root.fill(&WHITE))?;
        draw_title(&root, title)?;
        let (_, legend_area) = root.split_vertically(TOP + raster.height);
        draw_legend(&legend_area, legend, 12)?;
        drawing(root.present())?;
    }
    fig.blit(raster, 0, TOP as i32);
    Ok(fig)
}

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

fn range_of(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !(lo < hi) {
        let c = if lo.is_finite() { lo } else { 0.0 };
        return c - 1.0..c + 1.0;
    }
    let pad = (hi - lo) * 0.06;
    lo - pad..hi + pad
}

/// The plot corner with the fewest data points near it, for the legend.
fn emptiest_corner(panel: &Panel, x: &Range<f64>, y: &Range<f64>) -> SeriesLabelPosition {
    let (w, h) = (x.end - x.start, y.end - y.start);
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let crowding = |right: bool, upper: bool| {
        panel
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(px, py)| {
                let in_x = if right { *px > x.end - 0.45 * w } else { *px < x.start + 0.45 * w };
                let in_y = if upper { *py > y.end - 0.4 * h } else { *py < y.start + 0.4 * h };
                in_x && in_y
            })
            .count()
    };
    corners.into_iter().min_by_key(|(_, r, u)| crowding(*r, *u)).map_or(SeriesLabelPosition::UpperRight, |c| c.0)
}

/// Stacked line-plot panels sharing a title, each with axes and a legend.
pub fn line_figure(panels: &[Panel], title: &str, width: u32, panel_height: u32) -> Result<Figure> {
    register_font();
    let h = TOP + panel_height * panels.len() as u32;
    let mut fig = Figure::blank(width, h);
    {
        let root = BitMapBackend::with_buffer(&mut fig.rgb, (width, h)).into_drawing_area();
        drawing(root.fill(&WHITE))?;
        draw_title(&root, title)?;
        let (_, body) = root.split_vertically(TOP);
        for (panel, area) in panels.iter().zip(body.split_evenly((panels.len(), 1))) {
            let x = range_of(panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
            let y = range_of(panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
            let legend_at = emptiest_corner(panel, &x, &y);
            let mut chart = drawing(
                ChartBuilder::on(&area)
                    .margin(12)
                    .margin_right(24)
                    .x_label_area_size(46)
                    .y_label_area_size(70)
                    .build_cartesian_2d(x, y),
            )?;
            drawing(
                chart
                    .configure_mesh()
                    .x_desc(panel.x_label.as_str())
                    .y_desc(panel.y_label.as_str())
                    .label_style(text(12))
                    .axis_desc_style(text(13))
                    .light_line_style(RGBColor(235, 235, 235))
                    .draw(),
            )?;
            for s in &panel.series {
                let color = s.color;
                let style = color.stroke_width(s.width);
                // A series without a label (a continuation of another) stays out of the legend.
                let drawn = if s.points.len() == 1 {
                    // A lone sample has no line to draw: mark it.
                    drawing(chart.draw_series(s.points.iter().map(|p| Circle::new(*p, 3 + s.width, color.filled()))))?
                } else if s.dashed {
                    drawing(chart.draw_series(DashedLineSeries::new(s.points.iter().copied(), 8, 5, style)))?
                } else {
                    drawing(chart.draw_series(LineSeries::new(s.points.iter().copied(), style)))?
                };
                if !s.label.is_empty() {
                    drawn.label(s.label.as_str()).legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color.stroke_width(2)));
                }
            }
            drawing(
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(RGBColor(160, 160, 160))
                    .label_font(text(12))
                    .position(legend_at)
                    .draw(),
            )?;
        }
        drawing(root.present())?;
    }
    Ok(fig)
}

/// Space of a small multiple around its raster, px: caption above, tick
/// labels left and below, a margin right.
const CELL_CAPTION: u32 = 20;
const CELL_LEFT: u32 = 40;
const CELL_BOTTOM: u32 = 22;
const CELL_RIGHT: u32 = 10;

/// Small multiples: rasters of equal size in a grid, each with its own
/// caption, over a common extent; a shared legend and title. Each panel's
/// plotting area is exactly its raster, so the raster is drawn at the scale
/// of its axes (refused otherwise, never drawn at another scale).
pub fn grid_figure(panels: &[(Raster, String)], columns: usize, x: Range<f64>, y: Range<f64>, legend: Legend, title: &str) -> Result<Figure> {
    register_font();
    let Some((first, _)) = panels.first() else {
        return Err(Error::Render("no panels".into()));
    };
    let (rw, rh) = (first.width, first.height);
    let columns = columns.clamp(1, panels.len());
    let rows = panels.len().div_ceil(columns);
    let (cell_w, cell_h) = (CELL_LEFT + rw + CELL_RIGHT, CELL_CAPTION + rh + CELL_BOTTOM + 14);
    let (w, h) = (cell_w * columns as u32 + 20, TOP + cell_h * rows as u32 + LEGEND_ROW + 12);
    let mut fig = Figure::blank(w, h);
    let mut origins = Vec::new();
    // plotters puts a range's ends on the first and last pixel's centre, a
    // raster's edges on its outer pixel edges: the chart's range is the
    // raster's less half a pixel at each end, so that both agree.
    let half = |r: &Range<f64>, n: u32| {
        let d = (r.end - r.start) / n as f64 / 2.0;
        r.start + d..r.end - d
    };
    let (x, y) = (half(&x, rw), half(&y, rh));
    {
        let root = BitMapBackend::with_buffer(&mut fig.rgb, (w, h)).into_drawing_area();
        drawing(root.fill(&WHITE))?;
        draw_title(&root, title)?;
        for (n, (_, caption)) in panels.iter().enumerate() {
            let (col, row) = ((n % columns) as u32, (n / columns) as u32);
            let area = root.clone().shrink((col * cell_w, TOP + row * cell_h), (cell_w, CELL_CAPTION + rh + CELL_BOTTOM));
            drawing(area.draw_text(caption, &text(13).pos(Pos::new(HPos::Center, VPos::Top)), ((CELL_LEFT + rw / 2) as i32, 2)))?;
            let mut chart = drawing(
                ChartBuilder::on(&area)
                    .margin_top(CELL_CAPTION)
                    .margin_right(CELL_RIGHT)
                    .x_label_area_size(CELL_BOTTOM)
                    .y_label_area_size(CELL_LEFT)
                    .build_cartesian_2d(x.clone(), y.clone()),
            )?;
            drawing(chart.configure_mesh().disable_mesh().x_labels(3).y_labels(3).label_style(text(10)).draw())?;
            let (px, py) = chart.plotting_area().get_pixel_range();
            let size = ((px.end - px.start) as u32, (py.end - py.start) as u32);
            if size != (rw, rh) {
                return Err(Error::Render(format!("a {rw}×{rh} panel would be drawn in a {}×{} plotting area", size.0, size.1)));
            }
            origins.push((px.start, py.start, size.0, size.1));
        }
        let legend_area = root.clone().shrink((0, h - LEGEND_ROW - 10), (w, LEGEND_ROW + 10));
        draw_legend(&legend_area, legend, 20)?;
        drawing(root.present())?;
    }
    for ((raster, _), (x0, y0, _, _)) in panels.iter().zip(origins) {
        fig.blit(raster, x0, y0);
    }
    Ok(fig)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The colour bar is drawn: its column carries the colormap's first and
    /// last colours (it once had zero width).
    #[test]
    fn map_figures_draw_their_colour_bar() {
        let raster = Raster::new(100, 80);
        let map = Colormap::viridis();
        let bar = ColorBar { colormap: &map, range: (0.0, 1.0), label: "value" };
        let fig = map_figure(&raster, 0.0..1.0, 0.0..1.0, Some(bar), &[], "t").unwrap();
        // The raster is black: every colormap colour in the figure is the bar's.
        let shown = map.colors.iter().filter(|c| fig.rgb.chunks(3).any(|p| p == &c[..3])).count();
        assert!(shown >= 60, "colour bar shows {shown} of the map's colours");
    }

    /// Centres of the runs of dark pixels along a line of the figure.
    fn dark_runs(fig: &Figure, pixels: impl Iterator<Item = (u32, u32)>, along_x: bool) -> Vec<f64> {
        let mut runs: Vec<(u32, u32)> = Vec::new();
        for (x, y) in pixels {
            let o = ((y * fig.width + x) * 3) as usize;
            if fig.rgb[o..o + 3].iter().all(|&c| c < 90) {
                let at = if along_x { x } else { y };
                match runs.last_mut() {
                    Some((_, end)) if *end + 1 == at => *end = at,
                    _ => runs.push((at, at)),
                }
            }
        }
        runs.into_iter().map(|(a, b)| (a + b) as f64 / 2.0).collect()
    }

    /// Small multiples are drawn at the scale of their own axes: the tick
    /// marks of ±20 m and 0 sit where the raster's pixels put those
    /// coordinates, to one pixel (the footprint panels once filled only
    /// 92 % of their axes, pinned top-left).
    #[test]
    fn small_multiples_are_drawn_at_the_scale_of_their_axes() {
        for (rw, rh) in [(170u32, 170u32), (170, 113), (101, 150)] {
            let mut raster = Raster::new(rw, rh);
            raster.pixels.iter_mut().for_each(|p| *p = [200, 30, 30, 255]);
            let (x, y) = (-25.25..25.25, -16.75..16.75);
            let panels = vec![(raster.clone(), "a".to_string()), (raster, "b".to_string())];
            let fig = grid_figure(&panels, 6, x.clone(), y.clone(), &[], "t").unwrap();
            // The first panel's raster: its bounding box in the figure.
            let red: Vec<(u32, u32)> = (0..fig.height)
                .flat_map(|py| (0..fig.width).map(move |px| (px, py)))
                .filter(|&(px, py)| {
                    let o = ((py * fig.width + px) * 3) as usize;
                    fig.rgb[o..o + 3] == [200, 30, 30]
                })
                .filter(|&(px, _)| px < fig.width / 2)
                .collect();
            let (x0, x1) = (red.iter().map(|p| p.0).min().unwrap(), red.iter().map(|p| p.0).max().unwrap());
            let (y0, y1) = (red.iter().map(|p| p.1).min().unwrap(), red.iter().map(|p| p.1).max().unwrap());
            assert_eq!((x1 - x0 + 1, y1 - y0 + 1), (rw, rh), "the raster is drawn whole");
            // Tick marks below the plot (x) and left of it (y).
            // The pixel (index) whose cell holds v.
            let at_x = |v: f64| x0 as f64 + (v - x.start) / (x.end - x.start) * rw as f64 - 0.5;
            let at_y = |v: f64| y0 as f64 + (y.end - v) / (y.end - y.start) * rh as f64 - 0.5;
            let x_ticks = (y1 + 2..y1 + 8)
                .map(|row| dark_runs(&fig, (x0..=x1).map(|px| (px, row)), true))
                .find(|r| r.len() == 3)
                .expect("three x tick marks below the panel");
            let y_ticks = (x0.saturating_sub(8)..x0.saturating_sub(1))
                .rev()
                .map(|col| dark_runs(&fig, (y0..=y1).map(|py| (col, py)), false))
                .find(|r| r.len() == 3)
                .expect("three y tick marks left of the panel");
            for (tick, v) in x_ticks.iter().zip([-20.0, 0.0, 20.0]) {
                assert!((tick - at_x(v)).abs() <= 1.0, "{rw}×{rh}: x = {v} m tick at {tick} px, the raster puts it at {:.1}", at_x(v));
            }
            for (tick, v) in y_ticks.iter().zip([10.0, 0.0, -10.0]) {
                assert!((tick - at_y(v)).abs() <= 1.0, "{rw}×{rh}: y = {v} m tick at {tick} px, the raster puts it at {:.1}", at_y(v));
            }
        }
    }
}
