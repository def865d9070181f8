//! Figures a person reads without the code: axes in metres, ticks, colour
//! bars, legends and titles (plotters, with the DejaVu Sans font shipped in
//! `assets/fonts`) drawn around a raster, encoded as PNG and as SVG.
//!
//! Each figure function draws once per [`Surface`], with the same plotters
//! calls: on the RGB buffer the PNG encodes, and on an SVG document
//! ([`svg`]), so that the two files show the same drawing.

use std::io::Write;
use std::ops::Range;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::prelude::*;

use super::{Colormap, Raster};
use crate::error::{Error, Result};

mod grid;
mod line;
mod map;
mod svg;

pub use map::{map_figure, map_figure_with_axes, Overlay, picture_figure};
pub use line::{Series, Panel, line_figure};
pub use grid::grid_figure;

const FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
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

/// An RGB image ready to be written as PNG, and the same drawing as SVG.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Figure {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
    /// The title drawn on it (lines), also written into the PNG's metadata
    /// (`Title`: the first line; `Description`: the rest), so that what a
    /// figure says can be read and checked without reading its pixels.
    pub title: String,
    /// The drawing's SVG elements, in the pixels' coordinates (the body of
    /// the document [`Figure::write_svg`] writes).
    svg: String,
}

/// What a figure is drawn on.
trait Surface {
    type Backend<'b>: DrawingBackend
    where
        Self: 'b;
    /// A drawing session: plotters' backend over the whole figure.
    fn backend(&mut self) -> Self::Backend<'_>;
    /// A raster placed pixel for pixel with its top-left corner at
    /// (x0, y0), over what was drawn before it.
    fn raster(&mut self, raster: &Raster, x0: i32, y0: i32) -> Result<()>;
}

/// The PNG's pixels.
struct Pixels<'f>(&'f mut Figure);

impl Surface for Pixels<'_> {
    type Backend<'b>
        = BitMapBackend<'b>
    where
        Self: 'b;
    fn backend(&mut self) -> BitMapBackend<'_> {
        let size = (self.0.width, self.0.height);
        BitMapBackend::with_buffer(&mut self.0.rgb, size)
    }
    fn raster(&mut self, raster: &Raster, x0: i32, y0: i32) -> Result<()> {
        self.0.blit(raster, x0, y0);
        Ok(())
    }
}

/// The SVG's elements.
struct Vector {
    size: (u32, u32),
    body: String,
}

impl Surface for Vector {
    type Backend<'b> = svg::SvgBackend<'b>;
    fn backend(&mut self) -> svg::SvgBackend<'_> {
        svg::SvgBackend::new(&mut self.body, self.size)
    }
    fn raster(&mut self, raster: &Raster, x0: i32, y0: i32) -> Result<()> {
        svg::raster(&mut self.body, raster, x0, y0)
    }
}

/// One figure's drawing, made on any surface; `Layout` what it found out
/// about where things went (from the pixels' pass).
trait Draw {
    type Layout;
    fn draw<S: Surface>(&self, surface: &mut S) -> Result<Self::Layout>;
}

impl Figure {
    fn blank(width: u32, height: u32) -> Self {
        Figure { width, height, rgb: vec![255; (width * height * 3) as usize], title: String::new(), svg: String::new() }
    }

    fn titled(width: u32, height: u32, title: &str) -> Self {
        Figure { title: title.to_string(), ..Figure::blank(width, height) }
    }

    /// `d` drawn on a white figure of this size, in pixels and in SVG.
    fn drawn<D: Draw>(width: u32, height: u32, title: &str, d: &D) -> Result<(Figure, D::Layout)> {
        let mut fig = Figure::titled(width, height, title);
        let layout = d.draw(&mut Pixels(&mut fig))?;
        let mut vector = Vector { size: (width, height), body: String::new() };
        d.draw(&mut vector)?;
        fig.svg = vector.body;
        Ok((fig, layout))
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

    /// The PNG, with the title as UTF-8 text chunks (the pixels encoded as
    /// the `image` crate's default PNG encoder does: balanced compression,
    /// adaptive filter).
    pub fn write_png(&self, w: &mut impl Write) -> std::io::Result<()> {
        let mut encoder = png::Encoder::new(w, self.width, self.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Balanced);
        encoder.set_filter(png::Filter::Adaptive);
        let (first, rest) = self.title.split_once('\n').unwrap_or((self.title.as_str(), ""));
        for (key, text) in [("Title", first), ("Description", rest), ("Software", "cablespace")] {
            if !text.is_empty() {
                encoder.add_itxt_chunk(key.to_string(), text.to_string()).map_err(std::io::Error::other)?;
            }
        }
        let mut writer = encoder.write_header().map_err(std::io::Error::other)?;
        writer.write_image_data(&self.rgb).map_err(std::io::Error::other)?;
        writer.finish().map_err(std::io::Error::other)
    }

    /// The SVG document: the same drawing, its rasters embedded as PNG
    /// data, the title as `<title>` and the subtitles as `<desc>`.
    pub fn svg_document(&self) -> String {
        svg::document(self.width, self.height, &self.title, &self.svg)
    }

    pub fn write_svg(&self, w: &mut impl Write) -> std::io::Result<()> {
        w.write_all(self.svg_document().as_bytes())
    }
}

/// The number of labels asked of plotters on a full axis, and on a small
/// multiple's.
const LABELS: usize = 11;
const SMALL_LABELS: usize = 3;

/// The step between the labelled ticks plotters puts on `range` when asked
/// for at most `n` labels (its own key points, so the formatter and the
/// ticks agree).
fn tick_step(range: &Range<f64>, n: usize) -> f64 {
    use plotters::coord::ranged1d::{BoldPoints, Ranged};
    use plotters::coord::types::RangedCoordf64;
    let coord: RangedCoordf64 = range.clone().into();
    let points = coord.key_points(BoldPoints(n));
    match points.as_slice() {
        [a, b, ..] => (b - a).abs(),
        _ => (range.end - range.start).abs(),
    }
}

/// A tick label: the shortest decimal at the precision of the tick step
/// (1000 for 1000.0, 0.25 for a 0.05 step, 0.001 for a 1e-3 step), and 0
/// for −0 (or for anything that rounds to zero at that precision).
pub fn tick_label(value: f64, step: f64) -> String {
    if !value.is_finite() {
        return format!("{value}");
    }
    // Decimals of the step: the fewest for which it is a whole number of
    // units (to a part in 10⁶ of the step, for 0.1 + 0.2 and the like).
    let step = step.abs();
    let decimals = if step > 0.0 && step.is_finite() {
        (0..=15).find(|&d| {
            let scaled = step * 10f64.powi(d);
            (scaled - scaled.round()).abs() <= 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(15)
    } else {
        6
    } as usize;
    let mut s = format!("{value:.decimals$}");
    if s.contains('.') {
        s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    if s.trim_start_matches('-').chars().all(|c| c == '0') {
        s = "0".into();
    }
    s
}

/// The labeller of an axis over `range` with at most `n` labels.
fn tick_formatter(range: &Range<f64>, n: usize) -> impl Fn(&f64) -> String + use<> {
    let step = tick_step(range, n);
    move |v: &f64| tick_label(*v, step)
}

fn text(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

/// A title, and the lines after a newline as smaller subtitles.
fn draw_title<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, title: &str) -> Result<()> {
    for (n, line) in title.lines().enumerate() {
        let (size, y) = if n == 0 { (17, 10) } else { (13, 16 + 18 * n as i32) };
        drawing(area.draw_text(line, &text(size), (12, y)))?;
    }
    Ok(())
}

/// The title with each subtitle line longer than `width` pixels broken
/// after a comma (DejaVu Sans at 13 px is at most about 7 px a character),
/// so that no line runs off the figure.
fn wrap_title(title: &str, width: u32) -> String {
    let fits = ((width.saturating_sub(24)) / 7).max(20) as usize;
    let mut out: Vec<String> = Vec::new();
    for (n, line) in title.lines().enumerate() {
        if n == 0 || line.chars().count() <= fits {
            out.push(line.to_string());
            continue;
        }
        let mut current = String::new();
        for part in line.split_inclusive(", ") {
            if !current.is_empty() && current.chars().count() + part.chars().count() > fits {
                out.push(current.trim_end().to_string());
                current = String::new();
            }
            current.push_str(part);
        }
        out.push(current.trim_end().to_string());
    }
    out.join("\n")
}

/// Room above the plot for a title of this many lines: [`TOP`] for a title
/// and two subtitles, 18 px for each line more.
fn top_of(title: &str) -> u32 {
    TOP.max(22 + 18 * title.lines().count() as u32)
}

/// A colour bar: the map, the values at its ends, and what they measure.
pub struct ColorBar<'a> {
    pub colormap: &'a Colormap,
    pub range: (f64, f64),
    pub label: &'a str,
}

/// Legend entries drawn under a plot: a swatch and a label. A colour with
/// alpha 255 is a filled square; one made by [`outline_swatch`] a dashed
/// outline.
pub type Legend<'a> = &'a [([u8; 4], &'a str)];

/// The legend colour of a dashed outline drawn in `color` (the stands of a
/// site): drawn as a square of dashes over the legend's white, not filled.
/// Its alpha is 0, which no filled swatch has (they are opaque).
pub const fn outline_swatch(color: [u8; 4]) -> [u8; 4] {
    [color[0], color[1], color[2], 0]
}

const LEFT: u32 = 78;
const PAD: u32 = 12;
const BOTTOM: u32 = 58;
/// Room for a title and two subtitle lines.
const TOP: u32 = 76;
const RIGHT: u32 = 18;
const BAR: u32 = 120;
const LEGEND_ROW: u32 = 24;

/// Labels asked of plotters on a colour bar.
const BAR_LABELS: usize = 8;

fn draw_color_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, bar: &ColorBar, top: u32) -> Result<()> {
    let (lo, hi) = bar.range;
    let (lo, hi) = if hi > lo { (lo, hi) } else { (lo, lo + 1.0) };
    let mut chart = drawing(
        ChartBuilder::on(area)
            .margin_top(top)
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
    let ticks = tick_formatter(&(lo..hi), BAR_LABELS);
    // A space between the tick mark and its label (they touched: "8" read as ".8").
    let fy = |v: &f64| format!(" {}", ticks(v));
    drawing(
        chart
            .configure_secondary_axes()
            .y_desc(bar.label)
            .label_style(text(12))
            .axis_desc_style(text(13))
            .y_labels(BAR_LABELS)
            .y_label_formatter(&fy)
            .draw(),
    )?;
    Ok(())
}


/// Where each legend entry goes: (x, row), wrapping to a new row before
/// `width` pixels.
fn legend_layout<'s>(labels: impl Iterator<Item = &'s str>, x0: i32, width: i32) -> Vec<(i32, i32)> {
    let mut x = x0;
    let mut row = 0;
    labels
        .map(|label| {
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
    legend_layout(legend.iter().map(|e| e.1), x0, width as i32).last().map_or(0, |(_, r)| *r as u32 + 1)
}

fn draw_legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, legend: Legend, x0: i32) -> Result<()> {
    let width = area.dim_in_pixel().0 as i32;
    for ((color, label), (x, row)) in legend.iter().zip(legend_layout(legend.iter().map(|e| e.1), x0, width)) {
        let y = 4 + row * LEGEND_ROW as i32;
        let rgb = RGBColor(color[0], color[1], color[2]);
        if color[3] == 0 {
            // A dashed outline of the filled square's 16 px, 2 px wide: three
            // dashes of 4 px on each side, the corners drawn (a filled
            // rectangle ends before its second corner).
            for a in [0, 6, 12] {
                for [(x0, y0), (x1, y1)] in [
                    [(x + a, y), (x + a + 4, y + 2)],
                    [(x + a, y + 14), (x + a + 4, y + 16)],
                    [(x, y + a), (x + 2, y + a + 4)],
                    [(x + 14, y + a), (x + 16, y + a + 4)],
                ] {
                    drawing(area.draw(&Rectangle::new([(x0, y0), (x1, y1)], rgb.filled())))?;
                }
            }
        } else {
            drawing(area.draw(&Rectangle::new([(x, y), (x + 16, y + 16)], rgb.filled())))?;
            drawing(area.draw(&Rectangle::new([(x, y), (x + 16, y + 16)], BLACK.stroke_width(1))))?;
        }
        drawing(area.draw_text(label, &text(13), (x + 22, y + 1)))?;
    }
    Ok(())
}

/// Figures one above the other, left-aligned on white.
pub fn stack_vertically(figures: &[Figure]) -> Figure {
    let w = figures.iter().map(|f| f.width).max().unwrap_or(1);
    let h = figures.iter().map(|f| f.height).sum::<u32>().max(1);
    let mut out = Figure::blank(w, h);
    // White where a narrower figure leaves room, as in the pixels.
    out.svg = format!("<rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n");
    out.title = figures.iter().map(|f| f.title.as_str()).filter(|t| !t.is_empty()).collect::<Vec<_>>().join("\n");
    let mut y0 = 0;
    for f in figures {
        for y in 0..f.height {
            let src = &f.rgb[(y * f.width * 3) as usize..((y + 1) * f.width * 3) as usize];
            let o = ((y0 + y) * w * 3) as usize;
            out.rgb[o..o + src.len()].copy_from_slice(src);
        }
        out.svg.push_str(&svg::nested(f.width, f.height, y0, &f.svg));
        y0 += f.height;
    }
    out
}

/// A point in a raster's pixels (x right, y down).
pub type PixelPoint = (f64, f64);

/// A straight line over a raster: from, to, colour, width (px).
pub type OverlayLine = (PixelPoint, PixelPoint, [u8; 4], u32);

#[cfg(test)]
mod tests {
    use super::line::*;
    use super::*;

    /// Long subtitles break after commas to fit the figure, keep every
    /// word, and make room above the plot; short ones stay as they are.
    #[test]
    fn long_subtitles_wrap_to_the_figure() {
        let sub = "Example Stadium: 130 × 90 m, masts 28–31 m, m = 124 kg, t ∈ [40, 5000] N (10000 N winches / safety factor 2), a = 2.5 m/s², wind 15 m/s (F_w = 82.7 N), grid 0.1 m";
        let title = format!("Top surface\n{sub}");
        let wrapped = wrap_title(&title, 500);
        let lines: Vec<&str> = wrapped.lines().collect();
        assert!(lines.len() >= 4, "{wrapped}");
        assert!(lines.iter().skip(1).all(|l| l.chars().count() <= (500 - 24) / 7), "{wrapped}");
        assert_eq!(lines[1..].join(" "), sub);
        assert!(top_of(&wrapped) > TOP);
        assert_eq!(wrap_title("a\nshort", 500), "a\nshort");
        assert_eq!(top_of("a\nb\nc"), TOP);
    }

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

    /// One tick formatter: the shortest decimal at the step's precision,
    /// never "1000.0" or "-0.0".
    #[test]
    fn tick_labels_are_the_shortest_decimals_at_the_steps_precision() {
        let cases = [
            (1000.0, 100.0, "1000"),
            (-0.0, 0.5, "0"),
            (-0.0, 1.0, "0"),
            (-1e-17, 0.1, "0"),
            (0.5, 0.5, "0.5"),
            (1.0, 0.5, "1"),
            (-1.5, 0.5, "-1.5"),
            (12.25, 0.25, "12.25"),
            (0.30000000000000004, 0.1, "0.3"),
            (0.003, 1e-3, "0.003"),
            (0.0, 1e-3, "0"),
            (2500.0, 500.0, "2500"),
            (11.2, 0.2, "11.2"),
        ];
        for (v, step, want) in cases {
            assert_eq!(tick_label(v, step), want, "{v} at a step of {step}");
        }
        // Over plotters' own ticks, on axes and colour bars alike.
        for (range, n) in [(-0.3..0.3, LABELS), (0.0..1000.0, LABELS), (11.07..12.23, LABELS), (0.0..0.004, BAR_LABELS), (-25.25..25.25, SMALL_LABELS), (0.0..14.9, BAR_LABELS)] {
            use plotters::coord::ranged1d::{BoldPoints, Ranged};
            let coord: plotters::coord::types::RangedCoordf64 = range.clone().into();
            let f = tick_formatter(&range, n);
            let labels: Vec<String> = coord.key_points(BoldPoints(n)).iter().map(&f).collect();
            assert!(labels.len() >= 2, "{range:?}: {labels:?}");
            for l in &labels {
                assert!(!l.starts_with("-0") || l.starts_with("-0."), "{range:?}: {labels:?}");
                assert!(!(l.contains('.') && l.ends_with('0')), "{range:?}: {labels:?}");
            }
            let unique: std::collections::BTreeSet<&String> = labels.iter().collect();
            assert_eq!(unique.len(), labels.len(), "{range:?}: ticks read alike: {labels:?}");
        }
    }

    fn has(fig: &Figure, xs: &Range<i32>, ys: &Range<i32>, color: RGBColor) -> usize {
        ys.clone()
            .flat_map(|y| xs.clone().map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let o = ((y as u32 * fig.width + x as u32) * 3) as usize;
                fig.rgb[o..o + 3] == [color.0, color.1, color.2]
            })
            .count()
    }

    fn line(label: &str, points: Vec<(f64, f64)>, color: RGBColor, width: u32, dashed: bool) -> Series {
        Series { label: label.into(), points, color, dashed, width }
    }

    /// Legends stay out of the data: with curves over the whole data range
    /// (every corner crowded), the plotting area is the same pixel for
    /// pixel with the legend and without it, and the legend is drawn.
    #[test]
    fn line_legends_are_drawn_outside_the_plotting_area() {
        let panel = |labelled: bool| {
            let series = (0..=20)
                .map(|k| {
                    let y = k as f64 / 20.0;
                    let label = if labelled { format!("a long legend label for curve number {k}") } else { String::new() };
                    line(&label, vec![(0.0, y), (1.0, 1.0 - y)], RGBColor(30, 30 + 10 * k as u8, 200), 2, false)
                })
                .collect();
            Panel { x_label: "x".into(), y_label: "y".into(), series }
        };
        let (with, areas) = line_figure_with_plot_areas(&[panel(true), panel(true)], "t", 700, 260).unwrap();
        let (without, _) = line_figure_with_plot_areas(&[panel(false), panel(false)], "t", 700, 260).unwrap();
        // Same panels, the legend rows moved the second one down.
        assert!(with.height > without.height);
        let (_, areas_without) = line_figure_with_plot_areas(&[panel(false), panel(false)], "t", 700, 260).unwrap();
        for ((xs, ys), (xs0, ys0)) in areas.iter().zip(&areas_without) {
            assert_eq!(xs.end - xs.start, xs0.end - xs0.start);
            for (y, y0) in ys.clone().zip(ys0.clone()) {
                let row = |f: &Figure, y: i32, xs: &Range<i32>| {
                    let o = ((y as u32 * f.width + xs.start as u32) * 3) as usize;
                    f.rgb[o..o + 3 * (xs.end - xs.start) as usize].to_vec()
                };
                assert!(row(&with, y, xs) == row(&without, y0, xs0), "a legend pixel in the plotting area, row {y}");
            }
        }
        // The legend is drawn (its labels' text), below the panels' plots.
        let text_pixels = |f: &Figure, below: i32| f.rgb.chunks(3).enumerate().filter(|(i, p)| (*i as u32 / f.width) as i32 > below && p.iter().all(|&c| c < 60)).count();
        assert!(text_pixels(&with, areas[1].1.end + 46) > 500, "no legend under the last panel");
    }

    /// Coinciding curves all stay visible, whatever order they come in
    /// (wider drawn first), and a limit line lies over the data it bounds.
    #[test]
    fn coinciding_curves_and_limit_lines_all_show() {
        let points: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, (i as f64 / 7.0).sin())).collect();
        let colors = [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(44, 160, 44), RGBColor(214, 39, 40)];
        let (wide, narrow, limit) = (RGBColor(10, 200, 10), RGBColor(200, 10, 10), RGBColor(118, 42, 160));
        for order in [[0usize, 1], [1, 0]] {
            let two = [line("wide", points.clone(), wide, 6, false), line("narrow", points.clone(), narrow, 2, false)];
            let mut series: Vec<Series> = order.iter().map(|&i| line(&two[i].label, two[i].points.clone(), two[i].color, two[i].width, false)).collect();
            // A limit at a value the curve holds for a stretch, given first.
            series.insert(0, line("limit", vec![(0.0, 0.0), (49.0, 0.0)], limit, 2, true));
            series.push(line("flat", vec![(0.0, 0.0), (49.0, 0.0)], RGBColor(90, 90, 90), 8, false));
            let (fig, areas) = line_figure_with_plot_areas(&[Panel { x_label: "x".into(), y_label: "y".into(), series }], "t", 600, 300).unwrap();
            let (xs, ys) = &areas[0];
            for c in [wide, narrow, limit] {
                assert!(has(&fig, xs, ys, c) > 60, "{c:?} hidden (order {order:?})");
            }
        }
        // The four cables, equal in pairs: each shows.
        let cables: Vec<Series> = (0..4).map(|c| line("c", if c == 0 || c == 3 { points.clone() } else { points.iter().map(|p| (p.0, -p.1)).collect() }, colors[c], [10, 7, 4, 2][c], false)).collect();
        let (fig, areas) = line_figure_with_plot_areas(&[Panel { x_label: "x".into(), y_label: "y".into(), series: cables }], "t", 600, 300).unwrap();
        for c in colors {
            assert!(has(&fig, &areas[0].0, &areas[0].1, c) > 60, "cable colour {c:?} hidden");
        }
    }

    /// The 3-D view's figure carries a colour bar and its overlay.
    #[test]
    fn pictures_draw_their_colour_bar_and_overlay() {
        let mut raster = Raster::new(300, 200);
        raster.pixels.iter_mut().for_each(|p| *p = [246, 246, 246, 255]);
        let map = Colormap::viridis();
        let bar = ColorBar { colormap: &map, range: (0.0, 15.0), label: "z (m)" };
        let overlay = Overlay { lines: vec![((10.0, 10.0), (100.0, 10.0), [250, 0, 250, 255], 2)], labels: vec![((150.0, 100.0), "10".into())] };
        let fig = picture_figure(&raster, Some(bar), &overlay, &[], "t").unwrap();
        let shown = map.colors.iter().filter(|c| fig.rgb.chunks(3).any(|p| p == &c[..3])).count();
        assert!(shown >= 60, "colour bar shows {shown} of the map's colours");
        // The line over the raster, in the raster's pixels: along row 10 from x = 10 to 100.
        let magenta = |x: i32, y: i32| has(&fig, &(x..x + 1), &(TOP as i32 + y - 1..TOP as i32 + y + 2), RGBColor(250, 0, 250)) > 0;
        let found = [magenta(11, 10), magenta(55, 10), magenta(99, 10), !magenta(55, 20), !magenta(120, 10)];
        assert!(found.iter().all(|&f| f), "{found:?}");
        // The label: dark pixels of its text on the light raster around (150, 100).
        let lit = (TOP as i32 + 90..TOP as i32 + 110).flat_map(|y| (140..160).map(move |x| (x, y))).filter(|&(x, y)| fig.rgb[((y as u32 * fig.width + x as u32) * 3) as usize] < 100).count();
        assert!(lit > 10, "the label is not drawn");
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
