//! The figures and data files of `cablespace sections` and of the main job:
//! sections computed by [`crate::sections`], rasters by the GPU when the
//! engine has one (else by their CPU twins), figures by
//! [`crate::render::figure`], every file written atomically.
//!
//! - [`sections`]: the top surfaces, the 3-D view and the transversals
//!   (`sections.json`);
//! - [`footprint`]: the ground footprint versus mast height;
//! - [`maps`]: the acceleration maps (`beyond.json`), drawn by [`isotropic`]
//!   (isotropic against six-axis), [`capability`] (a_max and the limit
//!   codes) and [`winch`] (winch sizing);
//! - [`path`]: the camera-move check;
//! - [`titles`]: the robot in a figure's title;
//! - [`html`]: self-contained HTML pages (report, comparison, study).

use plotters::style::RGBColor;

use crate::backend::Engine;
use crate::config::Scenario;
use crate::error::Result;
use crate::output::OutputDir;
use crate::render::colorize::{FieldImage, colorize_cpu};
use crate::render::figure::Figure;
use crate::render::gpu::RasterPipelines;
use crate::render::view::{self, ViewParams};
use crate::render::{Colormap, Raster};

mod capability;
pub mod compare;
mod coverage;
mod footprint;
pub mod html;
mod isotropic;
mod maps;
mod path;
mod path_plan;
mod sag;
mod sections;
mod titles;
mod winch;
mod workspace_page;

pub use coverage::{CoverageFindings, write_coverage};
pub use footprint::{FootprintFindings, write_footprint_sweep};
pub use isotropic::BoundaryInset;
pub use maps::{AccelerationFindings, write_acceleration_maps, write_winch_map};
pub use sag::{DensityRow, SagFindings, write_sag_effect};
pub use path::write_path_figure;
pub use path_plan::{PathPlan, PlanAxes, write_path_plan};
pub use workspace_page::{REPORT_PAGE, workspace_report};
pub(crate) use workspace_page::thousands;
pub use sections::{Findings, SectionOptions, TopSurfaceFindings, TransversalFindings, write_sections};

/// Makes rasters on the engine's GPU, or with the CPU twins.
pub struct Rasterizer<'a> {
    gpu: Option<(&'a crate::backend::gpu::GpuContext, RasterPipelines)>,
}

impl<'a> Rasterizer<'a> {
    pub fn new(engine: &'a Engine) -> Result<Self> {
        Ok(Rasterizer {
            gpu: match engine.gpu_backend() {
                Some(g) => Some((&g.context, RasterPipelines::new(&g.context)?)),
                None => None,
            },
        })
    }

    pub fn describe(&self) -> &'static str {
        if self.gpu.is_some() { "gpu compute pass" } else { "cpu twin" }
    }

    pub fn colorize(&self, image: &FieldImage) -> Result<Raster> {
        match &self.gpu {
            Some((ctx, p)) => p.colorize(ctx, image),
            None => Ok(colorize_cpu(image)),
        }
    }

    pub fn view(&self, params: &ViewParams, volume: &[u32], colormap: &Colormap) -> Result<Raster> {
        match &self.gpu {
            Some((ctx, p)) => {
                let lut: Vec<u32> = colormap.colors.iter().map(|c| crate::render::colorize::pack(*c)).collect();
                p.view(ctx, params, volume, &lut)
            }
            None => Ok(view::view_cpu(params, volume, colormap)),
        }
    }
}

/// The range of the finite values (a unit range around a single value;
/// (0, 1) when there are none).
pub(crate) fn finite_range<'a>(values: impl Iterator<Item = &'a f32>) -> (f32, f32) {
    let (lo, hi) = values.filter(|v| v.is_finite()).fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    if lo < hi { (lo, hi) } else if lo.is_finite() { (lo - 0.5, lo + 0.5) } else { (0.0, 1.0) }
}

/// A figure's files: `NAME.png` and `NAME.svg`, the same drawing.
pub(crate) fn write_figure(out: &OutputDir, name: &str, fig: &Figure) -> Result<()> {
    out.write_with(&format!("{name}.png"), |w| fig.write_png(w))?;
    out.write_with(&format!("{name}.svg"), |w| fig.write_svg(w)).map(|_| ())
}

/// [`write_figure`] for a name given with its `.png`.
pub(crate) fn write_png(out: &OutputDir, name: &str, fig: &Figure) -> Result<()> {
    write_figure(out, name.strip_suffix(".png").unwrap_or(name), fig)
}

/// The x and y ranges a map of the grid covers (half a spacing beyond the
/// outer nodes), m.
pub(crate) fn extent(s: &Scenario) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let g = s.grid;
    let half = g.spacing / 2.0;
    let hi = g.node(g.nx - 1, g.ny - 1, 0);
    (g.origin.x - half..hi.x + half, g.origin.y - half..hi.y + half)
}

/// A plan view's raster over x × y with the site's pitch and stands drawn on
/// it, widened (with the background) where the site reaches beyond it; the
/// ranges it then covers.
pub(crate) fn with_site(raster: crate::render::Raster, s: &Scenario, x: &std::ops::Range<f64>, y: &std::ops::Range<f64>) -> (crate::render::Raster, std::ops::Range<f64>, std::ops::Range<f64>) {
    draw_site(raster, &s.site, x, y)
}

/// [`with_site`] for a site on its own.
pub(crate) fn draw_site(raster: crate::render::Raster, site: &crate::site::Site, x: &std::ops::Range<f64>, y: &std::ops::Range<f64>) -> (crate::render::Raster, std::ops::Range<f64>, std::ops::Range<f64>) {
    use crate::render::overlay;
    let outlines = overlay::site_outlines(site);
    let padding = overlay::padding_for(&raster, x, y, &outlines);
    let (mut raster, x, y) = overlay::pad(&raster, x, y, padding, crate::render::BACKGROUND);
    overlay::draw(&mut raster, &x, &y, &outlines);
    (raster, x, y)
}

/// `legend` followed by the entries of the site's outlines.
pub(crate) fn legend_with_site<'a>(legend: &[([u8; 4], &'a str)], s: &Scenario) -> Vec<([u8; 4], &'a str)> {
    let mut all = legend.to_vec();
    all.extend(crate::render::overlay::site_legend(&s.site));
    all
}

pub(crate) const CABLE_COLORS: [RGBColor; 4] = [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(44, 160, 44), RGBColor(214, 39, 40)];

/// Line widths of the cables, px. Cables come in symmetric pairs (on the
/// median transversal 1 with 4 and 2 with 3; at the centre all four): their
/// curves coincide, and a line drawn over an equal one hides it. Each cable
/// is narrower than the one before and [`figure::line_figure`] draws wider
/// lines first, so coinciding cables nest: each shows as a band of 1 to
/// 1.5 px on either side of the narrower ones, cable 4 as the 2 px core.
///
/// [`figure::line_figure`]: crate::render::figure::line_figure
pub(crate) const CABLE_WIDTHS: [u32; 4] = [10, 7, 4, 2];

/// The tension limits' dashed lines, drawn over the cables, in colours no
/// cable has (and t_min's not t_max's).
pub(crate) const T_MIN_COLOR: RGBColor = RGBColor(140, 86, 75);
pub(crate) const T_MAX_COLOR: RGBColor = RGBColor(118, 42, 160);
/// Width of a limit line, px.
pub(crate) const LIMIT_WIDTH: u32 = 2;

/// Colours of cables 5 to 16 (rigs of more than four cables), after
/// [`CABLE_COLORS`]: the rest of the same categorical palette.
const MORE_CABLE_COLORS: [RGBColor; 12] = [
    RGBColor(148, 103, 189),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(174, 199, 232),
    RGBColor(255, 187, 120),
    RGBColor(152, 223, 138),
    RGBColor(255, 152, 150),
    RGBColor(197, 176, 213),
    RGBColor(196, 156, 148),
    RGBColor(247, 182, 210),
];

/// Cable `c`'s colour and line width (0-based): the first four as
/// [`CABLE_COLORS`] and [`CABLE_WIDTHS`], later ones 2 px in the palette's
/// further colours.
pub(crate) fn cable_style(c: usize) -> (RGBColor, u32) {
    match (CABLE_COLORS.get(c), CABLE_WIDTHS.get(c)) {
        (Some(color), Some(width)) => (*color, *width),
        _ => (MORE_CABLE_COLORS[(c - CABLE_COLORS.len()) % MORE_CABLE_COLORS.len()], 2),
    }
}

/// Cable `c`'s curve (0-based).
pub(crate) fn cable_series(c: usize, points: Vec<(f64, f64)>) -> crate::render::figure::Series {
    let (color, width) = cable_style(c);
    crate::render::figure::Series { label: format!("cable {}", c + 1), points, color, dashed: false, width }
}

/// A horizontal dashed limit line over `x0..x1`.
pub(crate) fn limit_series(label: String, value: f64, (x0, x1): (f64, f64), color: RGBColor) -> crate::render::figure::Series {
    crate::render::figure::Series { label, points: vec![(x0, value), (x1, value)], color, dashed: true, width: LIMIT_WIDTH }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every cable and every limit line has a colour of its own, far
    /// enough from the others to tell apart (the t_max line was once the
    /// grey of the curves it lay under).
    #[test]
    fn cables_and_limits_have_distinct_colours() {
        let colors: Vec<RGBColor> = CABLE_COLORS.iter().copied().chain([T_MIN_COLOR, T_MAX_COLOR]).collect();
        for (i, a) in colors.iter().enumerate() {
            for b in &colors[i + 1..] {
                let d = (a.0 as i32 - b.0 as i32).abs() + (a.1 as i32 - b.1 as i32).abs() + (a.2 as i32 - b.2 as i32).abs();
                assert!(d >= 90, "{a:?} and {b:?} are too alike ({d})");
            }
        }
        // Coinciding cables nest: each narrower, leaving a band of at least 1 px a side.
        assert!(CABLE_WIDTHS.windows(2).all(|w| w[0] >= w[1] + 2));
    }
}
