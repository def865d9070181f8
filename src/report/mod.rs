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
//! - [`titles`]: the robot in a figure's title.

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
mod coverage;
mod footprint;
mod isotropic;
mod maps;
mod path;
mod sections;
mod titles;
mod winch;

pub use coverage::{CoverageFindings, write_coverage};
pub use footprint::{FootprintFindings, write_footprint_sweep};
pub use isotropic::BoundaryInset;
pub use maps::{AccelerationFindings, write_acceleration_maps};
pub use path::write_path_figure;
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

pub(crate) fn write_png(out: &OutputDir, name: &str, fig: &Figure) -> Result<()> {
    out.write_with(name, |w| fig.write_png(w)).map(|_| ())
}

/// The x and y ranges a map of the grid covers (half a spacing beyond the
/// outer nodes), m.
pub(crate) fn extent(s: &Scenario) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let g = s.grid;
    let half = g.spacing / 2.0;
    let hi = g.node(g.nx - 1, g.ny - 1, 0);
    (g.origin.x - half..hi.x + half, g.origin.y - half..hi.y + half)
}

pub(crate) const CABLE_COLORS: [RGBColor; 4] = [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(44, 160, 44), RGBColor(214, 39, 40)];
