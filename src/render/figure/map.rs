//! Plan views and elevations: a raster on metre axes, and a picture with
//! lines and labels drawn over it.

use std::ops::Range;

use plotters::prelude::*;

use super::*;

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
    // PAD: room left of the y axis's rotated label, which plotters draws
    // at the label area's very edge (it was cut off there).
    let w = PAD + LEFT + raster.width + RIGHT + bar_w;
    let title = &wrap_title(title, w);
    let top = top_of(title);
    let legend_h = match legend_rows(legend, (PAD + LEFT) as i32, PAD + LEFT + raster.width + RIGHT) {
        0 => 0,
        rows => rows * LEGEND_ROW + 6,
    };
    let h = top + raster.height + BOTTOM + legend_h;
    let d = MapDrawing { raster, x: (x, x_desc), y: (y, y_desc), bar, legend, title, top };
    Ok(Figure::drawn(w, h, title, &d)?.0)
}

pub(super) struct MapDrawing<'a> {
    raster: &'a Raster,
    x: (Range<f64>, &'a str),
    y: (Range<f64>, &'a str),
    bar: Option<ColorBar<'a>>,
    legend: Legend<'a>,
    title: &'a str,
    top: u32,
}

impl Draw for MapDrawing<'_> {
    type Layout = ();
    fn draw<S: Surface>(&self, surface: &mut S) -> Result<()> {
        let MapDrawing { raster, x: (x, x_desc), y: (y, y_desc), bar, legend, title, top } = self;
        let (legend, top) = (*legend, *top);
        let plot_origin;
        {
            let root = surface.backend().into_drawing_area();
            drawing(root.fill(&WHITE))?;
            draw_title(&root, title)?;
            let (main, side) = root.split_horizontally(PAD + LEFT + raster.width + RIGHT);
            let (chart_area, legend_area) = main.split_vertically(top + raster.height + BOTTOM);
            let mut chart = drawing(
                ChartBuilder::on(&chart_area)
                    .margin_top(top)
                    .margin_left(PAD)
                    .margin_right(RIGHT)
                    .x_label_area_size(BOTTOM)
                    .y_label_area_size(LEFT)
                    .build_cartesian_2d(x.clone(), y.clone()),
            )?;
            let (fx, fy) = (tick_formatter(x, LABELS), tick_formatter(y, LABELS));
            drawing(
                chart
                    .configure_mesh()
                    .disable_mesh()
                    .x_labels(LABELS)
                    .y_labels(LABELS)
                    .x_label_formatter(&fx)
                    .y_label_formatter(&fy)
                    .x_desc(*x_desc)
                    .y_desc(*y_desc)
                    .label_style(text(13))
                    .axis_desc_style(text(14))
                    .draw(),
            )?;
            let (px, py) = chart.plotting_area().get_pixel_range();
            plot_origin = (px.start, py.start);
            if let Some(bar) = bar {
                draw_color_bar(&side, bar, top)?;
            }
            draw_legend(&legend_area, legend, (PAD + LEFT) as i32)?;
            drawing(root.present())?;
        }
        surface.raster(raster, plot_origin.0, plot_origin.1)
    }
}

/// Lines and labels drawn over a raster, in its pixels (x right, y down,
/// pixel (i, j) covering [i, i + 1) × [j, j + 1)).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overlay {
    pub lines: Vec<OverlayLine>,
    /// Text centred on a point.
    pub labels: Vec<(PixelPoint, String)>,
}

/// A raster with a title, an optional colour bar right of it, an overlay
/// (guides drawn over it) and a legend, no axes (the 3-D view).
pub fn picture_figure(raster: &Raster, bar: Option<ColorBar>, overlay: &Overlay, legend: Legend, title: &str) -> Result<Figure> {
    register_font();
    let legend_h = if legend.is_empty() { 0 } else { LEGEND_ROW + 6 };
    let bar_w = if bar.is_some() { BAR } else { 0 };
    let title = &wrap_title(title, raster.width + bar_w);
    let top = top_of(title);
    let (w, h) = (raster.width + bar_w, top + raster.height + legend_h);
    let d = PictureDrawing { raster, bar, overlay, legend, title, top, h };
    Ok(Figure::drawn(w, h, title, &d)?.0)
}

pub(super) struct PictureDrawing<'a> {
    raster: &'a Raster,
    bar: Option<ColorBar<'a>>,
    overlay: &'a Overlay,
    legend: Legend<'a>,
    title: &'a str,
    top: u32,
    h: u32,
}

impl Draw for PictureDrawing<'_> {
    type Layout = ();
    fn draw<S: Surface>(&self, surface: &mut S) -> Result<()> {
        let PictureDrawing { raster, bar, overlay, legend, title, top, h } = self;
        let (top, h) = (*top, *h);
        {
            let root = surface.backend().into_drawing_area();
            drawing(root.fill(&WHITE))?;
            draw_title(&root, title)?;
            let (main, side) = root.split_horizontally(raster.width);
            let (_, legend_area) = main.split_vertically(top + raster.height);
            draw_legend(&legend_area, legend, 12)?;
            if let Some(bar) = bar {
                // The bar beside the raster: the side column down to the raster's
                // foot (the bar leaves BOTTOM under itself for its ticks).
                let (column, _) = side.split_vertically((top + raster.height + BOTTOM).min(h));
                draw_color_bar(&column, bar, top)?;
            }
            drawing(root.present())?;
        }
        surface.raster(raster, 0, top as i32)?;
        {
            let root = surface.backend().into_drawing_area();
            let picture = root.clone().shrink((0, top), (raster.width, raster.height));
            let at = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
            for (a, b, c, width) in &overlay.lines {
                drawing(picture.draw(&PathElement::new([at(*a), at(*b)], RGBColor(c[0], c[1], c[2]).stroke_width(*width))))?;
            }
            for (p, label) in &overlay.labels {
                drawing(picture.draw_text(label, &text(13).pos(Pos::new(HPos::Center, VPos::Center)), at(*p)))?;
            }
            drawing(root.present())?;
        }
        Ok(())
    }
}
