//! A field over the grid's (x, y) cells, coloured pixel by pixel: the raster
//! of the top-surface and footprint images. `shaders/colorize.wgsl` computes
//! it on the GPU; [`colorize_cpu`] is its CPU twin (same integer pixel→cell
//! mapping, same f32 arithmetic, same table).

use bytemuck::{Pod, Zeroable};

use super::{BACKGROUND, Colormap, Raster};

/// The WGSL `Params` of colorize.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct ColorizeParams {
    /// Cells of the field (row-major, j then i; row j = 0 at the lowest y).
    pub nx: u32,
    pub ny: u32,
    /// Raster size, pixels.
    pub width: u32,
    pub height: u32,
    /// Continuous maps: value v goes to entry ⌊256·(v − vmin)·inv_range⌋.
    pub vmin: f32,
    pub inv_range: f32,
    /// 0: continuous over the table; 1: categorical (entry = ⌊v⌋).
    pub categorical: u32,
    pub lut_len: u32,
    /// RGBA of empty (NaN) cells, packed little-endian.
    pub background: u32,
    pub _pad: [u32; 3],
}

/// A field to colour.
#[derive(Debug, Clone)]
pub struct FieldImage<'a> {
    /// nx × ny values, NaN where there is nothing to show.
    pub field: &'a [f32],
    pub nx: usize,
    pub ny: usize,
    pub width: u32,
    pub height: u32,
    /// Value range of a continuous map (ignored when categorical).
    pub range: (f32, f32),
    pub colormap: &'a Colormap,
    pub categorical: bool,
}

pub fn pack(c: [u8; 4]) -> u32 {
    u32::from_le_bytes(c)
}

/// Empty cells as the shader sees them. Not NaN: Vulkan drivers may assume
/// shaders see no NaN and fold `v != v` to false (lavapipe does).
pub const EMPTY: f32 = -1.0e30;

/// Anything at or below this is empty.
const EMPTY_BELOW: f32 = -1.0e29;

impl FieldImage<'_> {
    pub fn params(&self) -> ColorizeParams {
        let (lo, hi) = self.range;
        let span = if hi > lo { hi - lo } else { 1.0 };
        ColorizeParams {
            nx: self.nx as u32,
            ny: self.ny as u32,
            width: self.width,
            height: self.height,
            vmin: lo,
            inv_range: 1.0 / span,
            categorical: self.categorical as u32,
            lut_len: self.colormap.colors.len() as u32,
            background: pack(BACKGROUND),
            _pad: [0; 3],
        }
    }

    /// The field as the shader reads it: NaN (empty) replaced by [`EMPTY`].
    pub fn field_for_shader(&self) -> Vec<f32> {
        self.field.iter().map(|v| if v.is_nan() { EMPTY } else { *v }).collect()
    }

    /// The colour table as the shader reads it.
    pub fn lut(&self) -> Vec<u32> {
        self.colormap.colors.iter().map(|c| pack(*c)).collect()
    }

    /// Raster size for `nx × ny` cells, about `target` pixels across the
    /// wider side: whole pixels per cell when cells are fewer than that,
    /// else several cells per pixel (nearest cell).
    pub fn size_for(nx: usize, ny: usize, target: u32) -> (u32, u32) {
        let wide = nx.max(ny);
        if wide <= target as usize {
            let per_cell = (target as usize / wide) as u32;
            (nx as u32 * per_cell, ny as u32 * per_cell)
        } else {
            let scale = target as f64 / wide as f64;
            (((nx as f64 * scale).round() as u32).max(1), ((ny as f64 * scale).round() as u32).max(1))
        }
    }
}

/// The cell under pixel (px, py): integer arithmetic only, so the GPU and
/// the CPU agree exactly (image row 0 is the highest y).
#[inline]
pub fn cell_of(p: &ColorizeParams, px: u32, py: u32) -> (u32, u32) {
    let i = (px * p.nx) / p.width;
    let j = p.ny - 1 - (py * p.ny) / p.height;
    (i, j)
}

/// The colour of value `v` (from [`FieldImage::field_for_shader`]).
#[inline]
pub fn color_of(p: &ColorizeParams, lut: &[u32], v: f32) -> u32 {
    if v <= EMPTY_BELOW {
        return p.background;
    }
    let entry = if p.categorical == 1 {
        v.max(0.0) as u32
    } else {
        let t = ((v - p.vmin) * p.inv_range).clamp(0.0, 1.0);
        (t * 256.0) as u32
    };
    lut[entry.min(p.lut_len - 1) as usize]
}

/// The CPU twin of colorize.wgsl.
pub fn colorize_cpu(image: &FieldImage) -> Raster {
    let p = image.params();
    let lut = image.lut();
    let field = image.field_for_shader();
    let mut raster = Raster::new(p.width, p.height);
    for py in 0..p.height {
        for px in 0..p.width {
            let (i, j) = cell_of(&p, px, py);
            let v = field[(j * p.nx + i) as usize];
            raster.pixels[(py * p.width + px) as usize] = color_of(&p, &lut, v).to_le_bytes();
        }
    }
    raster
}
