//! The SVG twin of a figure's bitmap: a plotters drawing backend that writes
//! each line, polygon, circle and text as an SVG element, in the bitmap's
//! pixel coordinates, and rasters as embedded PNGs (`data:image/png`), so a
//! figure's `.svg` is self-contained and shows what its `.png` shows.
//!
//! Not plotters' own SVG backend: its rasters are written as `data:png`
//! (not a MIME type, so browsers show nothing) through a second `image`
//! crate, and its text size and baseline are approximations; here text
//! sits where the bitmap backend puts it (the same font layout).

use std::fmt::Write as _;

use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::{FontStyle, FontTransform};
use plotters_backend::{BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind};

use super::FAMILY;
use crate::error::{Error, Result};
use crate::render::Raster;

/// DejaVu Sans's em in units of the size plotters draws text at: ab_glyph
/// scales a font so that ascent − descent is the size (2384 units, of an
/// em of 2048; measured with ab_glyph 0.2.33 on assets/fonts/DejaVuSans.ttf).
const EM_PER_SIZE: f64 = 2048.0 / 2384.0;

/// The fonts asked for in the SVG: the one the PNG is drawn with, where the
/// viewer has it, else its generic family.
const SVG_FONTS: &str = "DejaVu Sans, Bitstream Vera Sans, Verdana, sans-serif";

/// Appends the elements of one drawing session to an SVG document's body.
pub(super) struct SvgBackend<'a> {
    body: &'a mut String,
    size: (u32, u32),
}

impl<'a> SvgBackend<'a> {
    pub(super) fn new(body: &'a mut String, size: (u32, u32)) -> Self {
        SvgBackend { body, size }
    }
}

/// `s` with XML's special characters escaped (text and attribute values).
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// `fill="#rrggbb"` (and its opacity when not opaque) under `attr`'s name.
fn paint(attr: &str, c: BackendColor) -> String {
    let (r, g, b) = c.rgb;
    if c.alpha >= 1.0 { format!("{attr}=\"#{r:02x}{g:02x}{b:02x}\"") } else { format!("{attr}=\"#{r:02x}{g:02x}{b:02x}\" {attr}-opacity=\"{}\"", c.alpha) }
}

/// A pixel's centre: the bitmap backend lights pixel (x, y), which covers
/// [x, x + 1) × [y, y + 1) in the SVG's coordinates.
fn centre(p: BackendCoord) -> String {
    format!("{},{}", p.0 as f64 + 0.5, p.1 as f64 + 0.5)
}

fn points(path: impl IntoIterator<Item = BackendCoord>) -> String {
    path.into_iter().map(centre).collect::<Vec<_>>().join(" ")
}

/// A line of `width` px: 1 px lines light both end pixels (square caps),
/// wider ones are the bitmap's rectangle between the ends (butt caps).
fn stroke(s: &impl BackendStyle) -> String {
    let width = s.stroke_width();
    let cap = if width <= 1 { "square" } else { "butt" };
    format!("{} stroke-width=\"{width}\" stroke-linecap=\"{cap}\" stroke-linejoin=\"round\" fill=\"none\"", paint("stroke", s.color()))
}

impl DrawingBackend for SvgBackend<'_> {
    type ErrorType = std::fmt::Error;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn present(&mut self) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn draw_pixel(&mut self, p: BackendCoord, color: BackendColor) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        if color.alpha > 0.0 {
            writeln!(self.body, "<rect x=\"{}\" y=\"{}\" width=\"1\" height=\"1\" {}/>", p.0, p.1, paint("fill", color)).map_err(DrawingErrorKind::DrawingError)?;
        }
        Ok(())
    }

    fn draw_line<S: BackendStyle>(&mut self, from: BackendCoord, to: BackendCoord, style: &S) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        if style.color().alpha == 0.0 || style.stroke_width() == 0 {
            return Ok(());
        }
        let (a, b) = ((from.0 as f64 + 0.5, from.1 as f64 + 0.5), (to.0 as f64 + 0.5, to.1 as f64 + 0.5));
        writeln!(self.body, "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" {}/>", a.0, a.1, b.0, b.1, stroke(style)).map_err(DrawingErrorKind::DrawingError)
    }

    fn draw_rect<S: BackendStyle>(&mut self, ul: BackendCoord, br: BackendCoord, style: &S, fill: bool) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let (x0, y0, x1, y1) = (ul.0.min(br.0), ul.1.min(br.1), ul.0.max(br.0), ul.1.max(br.1));
        let r = if fill {
            // The bitmap fills both corner pixels, within the figure.
            let (x1, y1) = (x1.min(self.size.0 as i32 - 1), y1.min(self.size.1 as i32 - 1));
            writeln!(self.body, "<rect x=\"{x0}\" y=\"{y0}\" width=\"{}\" height=\"{}\" {}/>", x1 - x0 + 1, y1 - y0 + 1, paint("fill", style.color()))
        } else {
            writeln!(self.body, "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" {}/>", x0 as f64 + 0.5, y0 as f64 + 0.5, x1 - x0, y1 - y0, stroke(style))
        };
        r.map_err(DrawingErrorKind::DrawingError)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(&mut self, path: I, style: &S) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        if style.color().alpha == 0.0 || style.stroke_width() == 0 {
            return Ok(());
        }
        writeln!(self.body, "<polyline points=\"{}\" {}/>", points(path), stroke(style)).map_err(DrawingErrorKind::DrawingError)
    }

    fn draw_circle<S: BackendStyle>(&mut self, c: BackendCoord, radius: u32, style: &S, fill: bool) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let how = if fill { paint("fill", style.color()) } else { stroke(style) };
        writeln!(self.body, "<circle cx=\"{}\" cy=\"{}\" r=\"{radius}\" {how}/>", c.0 as f64 + 0.5, c.1 as f64 + 0.5).map_err(DrawingErrorKind::DrawingError)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(&mut self, vert: I, style: &S) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        writeln!(self.body, "<polygon points=\"{}\" {}/>", points(vert), paint("fill", style.color())).map_err(DrawingErrorKind::DrawingError)
    }

    /// Text where the bitmap backend draws it: the layout box anchored at
    /// `pos` as plotters anchors it, the baseline half the size below the
    /// box's top (ab_glyph's placement), turned about `pos`.
    fn draw_text<T: BackendTextStyle>(&mut self, text: &str, style: &T, pos: BackendCoord) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let ((_, min_y), (_, max_y)) = style.layout_box(text).map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let height = max_y - min_y;
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        // Anchored by the viewer (start, middle, end), so that text stays
        // where it belongs in a fallback font of other widths.
        let anchor = match style.anchor().h_pos {
            HPos::Left => "start",
            HPos::Center => "middle",
            HPos::Right => "end",
        };
        let baseline = pos.1 as f64 + dy as f64 + style.size() / 2.0;
        let family = style.family();
        let fonts = if family.as_str() == FAMILY { SVG_FONTS.to_string() } else { escape(family.as_str()) };
        let weight = match style.style() {
            FontStyle::Bold => " font-weight=\"bold\"",
            FontStyle::Italic => " font-style=\"italic\"",
            FontStyle::Oblique => " font-style=\"oblique\"",
            FontStyle::Normal => "",
        };
        let turn = match style.transform() {
            FontTransform::None => String::new(),
            FontTransform::Rotate90 => format!(" transform=\"rotate(90 {} {})\"", pos.0, pos.1),
            FontTransform::Rotate180 => format!(" transform=\"rotate(180 {} {})\"", pos.0, pos.1),
            FontTransform::Rotate270 => format!(" transform=\"rotate(270 {} {})\"", pos.0, pos.1),
        };
        writeln!(
            self.body,
            "<text x=\"{}\" y=\"{baseline}\" font-family=\"{fonts}\" font-size=\"{:.3}\"{weight} text-anchor=\"{anchor}\" {}{turn}>{}</text>",
            pos.0,
            style.size() * EM_PER_SIZE,
            paint("fill", color),
            escape(text)
        )
        .map_err(DrawingErrorKind::DrawingError)
    }

    fn blit_bitmap(&mut self, pos: BackendCoord, (w, h): (u32, u32), src: &[u8]) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        let image = png_data_uri(w, h, src).map_err(|_| DrawingErrorKind::DrawingError(std::fmt::Error))?;
        push_image(self.body, pos, (w, h), &image);
        Ok(())
    }
}

/// An RGB8 image as a `data:image/png;base64,…` URI.
fn png_data_uri(width: u32, height: u32, rgb: &[u8]) -> std::io::Result<String> {
    use base64::Engine as _;
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(std::io::Error::other)?;
        writer.write_image_data(rgb).map_err(std::io::Error::other)?;
        writer.finish().map_err(std::io::Error::other)?;
    }
    Ok(format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bytes)))
}

/// An embedded image drawn pixel for pixel (no smoothing when zoomed, as
/// the map's cells are data).
fn push_image(body: &mut String, pos: BackendCoord, (w, h): (u32, u32), uri: &str) {
    let _ = writeln!(
        body,
        "<image x=\"{}\" y=\"{}\" width=\"{w}\" height=\"{h}\" preserveAspectRatio=\"none\" image-rendering=\"optimizeSpeed\" style=\"image-rendering:pixelated\" href=\"{uri}\"/>",
        pos.0, pos.1
    );
}

/// A raster into the body with its top-left corner at (x0, y0), its alpha
/// left out as the bitmap's blit leaves it out.
pub(super) fn raster(body: &mut String, raster: &Raster, x0: i32, y0: i32) -> Result<()> {
    let rgb: Vec<u8> = raster.pixels.iter().flat_map(|p| [p[0], p[1], p[2]]).collect();
    let uri = png_data_uri(raster.width, raster.height, &rgb).map_err(|e| Error::Render(format!("encoding a raster for the SVG: {e}")))?;
    push_image(body, (x0, y0), (raster.width, raster.height), &uri);
    Ok(())
}

/// The whole document: the drawing's elements under an `<svg>` of the
/// figure's size, its title and subtitles as `<title>` and `<desc>` (as
/// the PNG carries them in its text chunks).
pub(super) fn document(width: u32, height: u32, title: &str, body: &str) -> String {
    let (first, rest) = title.split_once('\n').unwrap_or((title, ""));
    let mut s = String::with_capacity(body.len() + 400);
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    // Spaces in labels are kept (a tick label's leading space parts it from its tick).
    let _ = writeln!(s, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\" xml:space=\"preserve\">");
    let _ = writeln!(s, "<title>{}</title>", escape(first));
    if !rest.is_empty() {
        let _ = writeln!(s, "<desc>{}</desc>", escape(rest));
    }
    s.push_str(body);
    s.push_str("</svg>\n");
    s
}

/// `body` (a figure's elements) placed at (0, y0) of an enclosing drawing,
/// clipped to its own size.
pub(super) fn nested(width: u32, height: u32, y0: u32, body: &str) -> String {
    format!("<svg x=\"0\" y=\"{y0}\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\" overflow=\"hidden\">\n{body}</svg>\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn special_characters_are_escaped() {
        assert_eq!(escape("a < b & \"c\" > 'd'"), "a &lt; b &amp; &quot;c&quot; &gt; &apos;d&apos;");
    }

    /// The embedded raster decodes to the raster's pixels.
    #[test]
    fn rasters_embed_as_png_data() {
        use base64::Engine as _;
        let mut r = Raster::new(3, 2);
        r.pixels[4] = [10, 20, 30, 128];
        let mut body = String::new();
        raster(&mut body, &r, 5, 7).unwrap();
        let uri = body.split("href=\"").nth(1).unwrap().split('"').next().unwrap();
        let bytes = base64::engine::general_purpose::STANDARD.decode(uri.strip_prefix("data:image/png;base64,").unwrap()).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (3, 2));
        assert_eq!(&buf[12..15], &[10, 20, 30]);
        assert!(body.contains("x=\"5\" y=\"7\" width=\"3\" height=\"2\""), "{body}");
    }
}
