//! Small multiples: rasters in a grid of panels.

use std::ops::Range;

use plotters::prelude::*;

use super::*;

/// Space of a small multiple around its raster, px: caption above, tick
/// labels left and below, a margin right.
pub(super) const CELL_CAPTION: u32 = 20;
pub(super) const CELL_LEFT: u32 = 40;
pub(super) const CELL_BOTTOM: u32 = 22;
pub(super) const CELL_RIGHT: u32 = 10;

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
    let w = cell_w * columns as u32 + 20;
    let title = &wrap_title(title, w);
    let top = top_of(title);
    let h = top + cell_h * rows as u32 + LEGEND_ROW + 12;
    // plotters puts a range's ends on the first and last pixel's centre, a
    // raster's edges on its outer pixel edges: the chart's range is the
    // raster's less half a pixel at each end, so that both agree.
    let half = |r: &Range<f64>, n: u32| {
        let d = (r.end - r.start) / n as f64 / 2.0;
        r.start + d..r.end - d
    };
    let (x, y) = (half(&x, rw), half(&y, rh));
    let d = GridDrawing { panels, columns, x, y, legend, title, top, size: (w, h), cell: (cell_w, cell_h) };
    Ok(Figure::drawn(w, h, title, &d)?.0)
}

pub(super) struct GridDrawing<'a> {
    panels: &'a [(Raster, String)],
    columns: usize,
    x: Range<f64>,
    y: Range<f64>,
    legend: Legend<'a>,
    title: &'a str,
    top: u32,
    size: (u32, u32),
    cell: (u32, u32),
}

impl Draw for GridDrawing<'_> {
    type Layout = ();
    fn draw<S: Surface>(&self, surface: &mut S) -> Result<()> {
        let GridDrawing { panels, columns, ref x, ref y, legend, title, top, size: (w, h), cell: (cell_w, cell_h) } = *self;
        let (rw, rh) = (panels[0].0.width, panels[0].0.height);
        let mut origins = Vec::new();
        {
            let root = surface.backend().into_drawing_area();
            drawing(root.fill(&WHITE))?;
            draw_title(&root, title)?;
            for (n, (_, caption)) in panels.iter().enumerate() {
                let (col, row) = ((n % columns) as u32, (n / columns) as u32);
                let area = root.clone().shrink((col * cell_w, top + row * cell_h), (cell_w, CELL_CAPTION + rh + CELL_BOTTOM));
                drawing(area.draw_text(caption, &text(13).pos(Pos::new(HPos::Center, VPos::Top)), ((CELL_LEFT + rw / 2) as i32, 2)))?;
                let mut chart = drawing(
                    ChartBuilder::on(&area)
                        .margin_top(CELL_CAPTION)
                        .margin_right(CELL_RIGHT)
                        .x_label_area_size(CELL_BOTTOM)
                        .y_label_area_size(CELL_LEFT)
                        .build_cartesian_2d(x.clone(), y.clone()),
                )?;
                let (fx, fy) = (tick_formatter(x, SMALL_LABELS), tick_formatter(y, SMALL_LABELS));
                drawing(
                    chart
                        .configure_mesh()
                        .disable_mesh()
                        .x_labels(SMALL_LABELS)
                        .y_labels(SMALL_LABELS)
                        .x_label_formatter(&fx)
                        .y_label_formatter(&fy)
                        .label_style(text(10))
                        .draw(),
                )?;
                let (px, py) = chart.plotting_area().get_pixel_range();
                let size = ((px.end - px.start) as u32, (py.end - py.start) as u32);
                if size != (rw, rh) {
                    return Err(Error::Render(format!("a {rw}×{rh} panel would be drawn in a {}×{} plotting area", size.0, size.1)));
                }
                origins.push((px.start, py.start));
            }
            let legend_area = root.clone().shrink((0, h - LEGEND_ROW - 10), (w, LEGEND_ROW + 10));
            draw_legend(&legend_area, legend, 20)?;
            drawing(root.present())?;
        }
        for ((raster, _), (x0, y0)) in panels.iter().zip(origins) {
            surface.raster(raster, x0, y0)?;
        }
        Ok(())
    }
}
