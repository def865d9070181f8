//! Rasters of the section images, each computed by a GPU compute pass into
//! an offscreen texture ([`gpu`]) and, for tests and machines without an
//! adapter, by its CPU twin with the same inputs:
//!
//! - [`colorize`]: a field on the grid's (x, y) cells (a height map, a
//!   footprint) through a colour map;
//! - [`view`]: the dynamic workspace volume ray-marched in perspective, with
//!   masts and pulleys.
//!
//! [`figure`] draws axes, ticks, colour bars, legends and titles around a
//! raster (plotters) and encodes the PNG.

pub mod colorize;
pub mod figure;
pub mod gpu;
pub mod overlay;
pub mod view;

/// An RGBA8 image, row 0 at the top.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Raster {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[u8; 4]>,
}

impl Raster {
    pub fn new(width: u32, height: u32) -> Self {
        Raster { width, height, pixels: vec![[0, 0, 0, 255]; (width * height) as usize] }
    }

    /// Pixels that differ from `other` (same size assumed).
    pub fn count_differences(&self, other: &Raster) -> usize {
        self.pixels.iter().zip(&other.pixels).filter(|(a, b)| a != b).count()
    }
}

/// A colour lookup table of RGBA8 entries.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Colormap {
    pub name: &'static str,
    pub colors: Vec<[u8; 4]>,
}

impl Colormap {
    /// A 256-entry table sampled from a perceptual gradient (viridis etc.).
    pub fn gradient(name: &'static str, g: colorous::Gradient) -> Self {
        let colors = (0..256)
            .map(|i| {
                let c = g.eval_continuous(i as f64 / 255.0);
                [c.r, c.g, c.b, 255]
            })
            .collect();
        Colormap { name, colors }
    }

    pub fn viridis() -> Self {
        Self::gradient("viridis", colorous::VIRIDIS)
    }

    pub fn magma() -> Self {
        Self::gradient("magma", colorous::MAGMA)
    }

    /// Blue through white to red: signed differences around 0.
    pub fn diverging() -> Self {
        Self::gradient("red-blue", colorous::RED_BLUE).reversed()
    }

    fn reversed(mut self) -> Self {
        self.colors.reverse();
        self
    }

    /// A few named colours, indexed by integer field values.
    pub fn categorical(name: &'static str, colors: &[[u8; 4]]) -> Self {
        Colormap { name, colors: colors.to_vec() }
    }
}

/// Image background (no workspace), RGBA.
pub const BACKGROUND: [u8; 4] = [246, 246, 246, 255];
