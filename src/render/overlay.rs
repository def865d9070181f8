//! Lines drawn over a plan view's raster in the rig's coordinates: the
//! pitch and the stands of the site, a covered rectangle, a camera path.
//! A raster of a map covers x ∈ `x`, y ∈ `y` with its pixel edges on the
//! range's ends (as [`super::colorize`] lays out the cells), row 0 at the
//! highest y; a point (x, y) is at pixel coordinates
//! ((x − x₀)/Δx, (y₁ − y)/Δy), pixel p covering [p, p + 1).

use std::ops::Range;

use glam::DVec2;

use super::Raster;
use crate::site::{Rect, Site};

/// A polyline in metres and how to draw it.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    pub points: Vec<DVec2>,
    /// Joins the last point to the first.
    pub closed: bool,
    pub style: Stroke,
}

/// A line's look: a colour over a wider halo of another, so that it reads
/// on any map colour; dashed or solid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    pub color: [u8; 4],
    pub halo: [u8; 4],
    /// Width of the line, px (the halo adds a pixel each side).
    pub width: f64,
    pub dashed: bool,
}

/// The pitch: white over black.
pub const PITCH: Stroke = Stroke { color: [255, 255, 255, 255], halo: [0, 0, 0, 255], width: 2.0, dashed: false };
/// The stands: dark grey dashes over white.
pub const STAND: Stroke = Stroke { color: [70, 70, 70, 255], halo: [255, 255, 255, 255], width: 2.0, dashed: true };
/// A covered rectangle: orange over black.
pub const RECTANGLE: Stroke = Stroke { color: [255, 140, 0, 255], halo: [0, 0, 0, 255], width: 2.0, dashed: false };

impl Outline {
    pub fn rect(r: &Rect, style: Stroke) -> Outline {
        Outline { points: r.corners().to_vec(), closed: true, style }
    }
}

/// The pitch and stand outlines of a site.
pub fn site_outlines(site: &Site) -> Vec<Outline> {
    let mut out: Vec<Outline> = site.stands.iter().map(|s| Outline { points: s.clone(), closed: true, style: STAND }).collect();
    out.extend(site.pitch.iter().map(|p| Outline::rect(p, PITCH)));
    out
}

/// Legend entries for the outlines a site draws.
pub fn site_legend(site: &Site) -> Vec<([u8; 4], &'static str)> {
    let mut legend = Vec::new();
    if site.pitch.is_some() {
        legend.push((PITCH.color, "pitch"));
    }
    if !site.stands.is_empty() {
        // Stands are dashed outlines on the map, and so is their swatch.
        legend.push((super::figure::outline_swatch(STAND.color), "stands"));
    }
    legend
}

/// Pixels to add (left, right, top, bottom) so that a raster over `x` × `y`
/// also covers every outline's points, with a margin of 8 px where it grows.
pub fn padding_for(raster: &Raster, x: &Range<f64>, y: &Range<f64>, outlines: &[Outline]) -> [u32; 4] {
    let mut pad = [0u32; 4];
    for p in outlines.iter().flat_map(|o| o.points.iter()) {
        let q = to_pixel(raster, x, y, *p);
        let need = |v: f64| if v > 0.0 { v.ceil() as u32 + 8 } else { 0 };
        pad[0] = pad[0].max(need(-q.x));
        pad[1] = pad[1].max(need(q.x - raster.width as f64));
        pad[2] = pad[2].max(need(-q.y));
        pad[3] = pad[3].max(need(q.y - raster.height as f64));
    }
    pad
}

/// The raster with `[left, right, top, bottom]` pixels of `fill` around it,
/// and the ranges it then covers (at the same metres per pixel).
pub fn pad(raster: &Raster, x: &Range<f64>, y: &Range<f64>, [l, r, t, b]: [u32; 4], fill: [u8; 4]) -> (Raster, Range<f64>, Range<f64>) {
    let (dx, dy) = ((x.end - x.start) / raster.width as f64, (y.end - y.start) / raster.height as f64);
    let (w, h) = (raster.width + l + r, raster.height + t + b);
    let mut out = Raster { width: w, height: h, pixels: vec![fill; (w * h) as usize] };
    for row in 0..raster.height {
        let src = &raster.pixels[(row * raster.width) as usize..((row + 1) * raster.width) as usize];
        let o = ((row + t) * w + l) as usize;
        out.pixels[o..o + src.len()].copy_from_slice(src);
    }
    (out, x.start - l as f64 * dx..x.end + r as f64 * dx, y.start - b as f64 * dy..y.end + t as f64 * dy)
}

/// Where (x, y) falls on the raster, in pixel coordinates.
pub fn to_pixel(raster: &Raster, x: &Range<f64>, y: &Range<f64>, p: DVec2) -> DVec2 {
    DVec2::new((p.x - x.start) / (x.end - x.start) * raster.width as f64, (y.end - p.y) / (y.end - y.start) * raster.height as f64)
}

/// Draw `outlines` onto `raster` (a map over `x` × `y`): halos first, then
/// the lines, so that crossing lines stay visible; clipped to the raster.
pub fn draw(raster: &mut Raster, x: &Range<f64>, y: &Range<f64>, outlines: &[Outline]) {
    for pass in [true, false] {
        for o in outlines {
            let px: Vec<DVec2> = o.points.iter().map(|p| to_pixel(raster, x, y, *p)).collect();
            let mut segments: Vec<(DVec2, DVec2)> = px.windows(2).map(|w| (w[0], w[1])).collect();
            if o.closed && px.len() > 2 {
                segments.push((px[px.len() - 1], px[0]));
            }
            let (color, width) = if pass { (o.style.halo, o.style.width + 2.0) } else { (o.style.color, o.style.width) };
            // Dashes of 8 px with gaps of 5, continued across corners.
            let mut along = 0.0;
            for (a, b) in segments {
                let length = a.distance(b);
                let steps = (length * 4.0).ceil().max(1.0) as usize;
                for k in 0..=steps {
                    let t = k as f64 / steps as f64;
                    let s = along + t * length;
                    if o.style.dashed && s % 13.0 >= 8.0 {
                        continue;
                    }
                    stamp(raster, a + (b - a) * t, width, color);
                }
                along += length;
            }
        }
    }
}

/// A square of `width` px centred on `at`.
fn stamp(raster: &mut Raster, at: DVec2, width: f64, color: [u8; 4]) {
    let half = width / 2.0;
    let (x0, x1) = ((at.x - half).round() as i64, (at.x + half).round() as i64);
    let (y0, y1) = ((at.y - half).round() as i64, (at.y + half).round() as i64);
    for py in y0.max(0)..y1.min(raster.height as i64) {
        for px in x0.max(0)..x1.min(raster.width as i64) {
            raster.pixels[(py as u32 * raster.width + px as u32) as usize] = color;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rectangle's outline lands on the pixels its corners map to: on a
    /// 100 × 50 px raster of [−10, 10] × [−5, 5] m, the edge x = 5 m is
    /// pixel column 75 and y = 2.5 m is row 12.5, and the inside stays as
    /// it was.
    #[test]
    fn outlines_land_where_their_coordinates_are() {
        let mut r = Raster::new(100, 50);
        let rect = Rect { x_m: [-5.0, 5.0], y_m: [-2.5, 2.5] };
        draw(&mut r, &(-10.0..10.0), &(-5.0..5.0), &[Outline::rect(&rect, PITCH)]);
        let at = |x: u32, y: u32| r.pixels[(y * 100 + x) as usize];
        // The right edge's white core: columns 74 and 75 at mid-height.
        assert_eq!(at(74, 25), PITCH.color);
        assert_eq!(at(75, 25), PITCH.color);
        assert_eq!(at(77, 25), [0, 0, 0, 255], "outside the halo the raster is as it was");
        assert_eq!(at(76, 25), PITCH.halo);
        // The top edge y = 2.5 m: rows 12 and 13 at the centre column.
        assert_eq!(at(50, 12), PITCH.color);
        assert_eq!(at(50, 13), PITCH.color);
        assert_eq!(at(50, 25), [0, 0, 0, 255], "the inside is untouched");
        // A raster padded to cover an outline beyond it keeps its metres per
        // pixel, and the outline lands inside.
        let far = [Outline { points: vec![DVec2::new(-14.0, 0.0), DVec2::new(11.9, 7.0)], closed: false, style: PITCH }];
        let p = padding_for(&r, &(-10.0..10.0), &(-5.0..5.0), &far);
        assert_eq!(p, [20 + 8, 10 + 8, 10 + 8, 0]);
        let (wide, xr, yr) = pad(&r, &(-10.0..10.0), &(-5.0..5.0), p, [9, 9, 9, 255]);
        assert_eq!((wide.width, wide.height), (100 + 46, 50 + 18));
        assert!(((xr.end - xr.start) / wide.width as f64 - 0.2).abs() < 1e-12 && ((yr.end - yr.start) / wide.height as f64 - 0.2).abs() < 1e-12);
        assert_eq!(wide.pixels[((25 + 18) * wide.width + 28 + 74) as usize], PITCH.color, "the old raster sits at its offset");
        assert_eq!(padding_for(&wide, &xr, &yr, &far), [0; 4]);
        // Dashed lines leave gaps.
        let mut d = Raster::new(100, 50);
        draw(&mut d, &(-10.0..10.0), &(-5.0..5.0), &[Outline { points: vec![DVec2::new(-9.0, 0.0), DVec2::new(9.0, 0.0)], closed: false, style: STAND }]);
        let row: Vec<bool> = (5..95).map(|x| d.pixels[(25 * 100 + x) as usize] == STAND.color).collect();
        assert!(row.iter().any(|&b| b) && row.iter().any(|&b| !b), "a dashed line has dashes and gaps");
    }

    /// The legend draws the stands as they are drawn on the map, a dashed
    /// outline in their colour over white, and the pitch as a filled
    /// swatch: under a figure, the stands' square is dashes of the stand
    /// colour around a white inside, the pitch's square is white inside a
    /// black border.
    #[test]
    fn the_stands_swatch_is_a_dashed_outline() {
        let site = Site {
            name: None,
            pitch: Some(Rect { x_m: [-5.0, 5.0], y_m: [-2.5, 2.5] }),
            stands: vec![vec![DVec2::new(-9.0, -4.0), DVec2::new(9.0, -4.0), DVec2::new(9.0, -3.0)]],
            working_heights: None,
        };
        let legend = site_legend(&site);
        assert_eq!(legend.iter().map(|e| e.1).collect::<Vec<_>>(), ["pitch", "stands"]);
        let mut raster = Raster::new(300, 40);
        raster.pixels.iter_mut().for_each(|p| *p = [0, 0, 0, 255]);
        let fig = super::super::figure::map_figure(&raster, -10.0..10.0, -5.0..5.0, None, &legend, "t").unwrap();
        let at = |x: u32, y: u32| -> [u8; 3] {
            let i = ((y * fig.width + x) * 3) as usize;
            [fig.rgb[i], fig.rgb[i + 1], fig.rgb[i + 2]]
        };
        // The stands' square: its top-left corner starts 4 px of stand
        // colour rightwards and downwards (no antialiased text does).
        let stand = [STAND.color[0], STAND.color[1], STAND.color[2]];
        let corner = (0..fig.height - 4)
            .flat_map(|y| (0..fig.width - 4).map(move |x| (x, y)))
            .find(|&(x, y)| (0..4).all(|d| at(x + d, y) == stand && at(x, y + d) == stand))
            .expect("the stands swatch in the stand colour");
        let (x0, y0) = corner;
        assert!(y0 > fig.height - 30, "the swatch is in the legend under the map (row {y0} of {})", fig.height);
        // Dashes on every side, a white inside.
        for side in [(0..16).map(|d| at(x0 + d, y0)).collect::<Vec<_>>(), (0..16).map(|d| at(x0 + d, y0 + 15)).collect(), (0..16).map(|d| at(x0, y0 + d)).collect(), (0..16).map(|d| at(x0 + 15, y0 + d)).collect()] {
            let on = side.iter().filter(|&&c| c == stand).count();
            assert!((9..16).contains(&on), "a dashed side: {side:?}");
        }
        for (dx, dy) in [(8, 8), (4, 4), (12, 12), (3, 8)] {
            assert_eq!(at(x0 + dx, y0 + dy), [255, 255, 255], "the stands swatch is not filled (at +{dx}, +{dy})");
        }
        // The pitch's swatch, the entry before (30 px + 8 a letter of
        // "pitch" to the left), is filled white inside a black border.
        let xp = x0 - (30 + 8 * 5);
        assert_eq!(at(xp + 8, y0 + 8), [255, 255, 255], "the pitch swatch is filled white");
        assert_eq!(at(xp, y0 + 8), [0, 0, 0], "the pitch swatch's border");
    }
}
