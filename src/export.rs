//! Volume exports for the tools engineers already use:
//!
//! - `npy`: numpy (`numpy.load`), shape (nz, ny, nx), C order;
//! - `vti`: VTK XML ImageData (ParaView, VTK, pyvista) with origin and
//!   spacing, the array as base64 binary (UInt64 header);
//! - `nrrd`: NRRD 0004 with `space directions` and `space origin` (3D
//!   Slicer, pynrrd, ITK), raw little-endian data.
//!
//! Every format stores the grid's nodes in x-fastest order, which is what
//! all three call their natural order.

use std::io::{self, Write};


use crate::geometry::Grid;
use crate::output::{write_npy_f32, write_npy_u8};

/// An export format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    Npy,
    Vti,
    Nrrd,
}

impl Format {
    pub fn extension(self) -> &'static str {
        match self {
            Format::Npy => "npy",
            Format::Vti => "vti",
            Format::Nrrd => "nrrd",
        }
    }
}

/// The data of one exported volume.
#[derive(Debug, Clone, Copy)]
pub enum Values<'a> {
    /// The bitmask volume.
    U8(&'a [u8]),
    /// The capacity-margin volume, N.
    F32(&'a [f32]),
}

impl Values<'_> {
    fn len(&self) -> usize {
        match self {
            Values::U8(v) => v.len(),
            Values::F32(v) => v.len(),
        }
    }

    /// Size of the little-endian data, bytes.
    fn byte_len(&self) -> usize {
        match self {
            Values::U8(v) => v.len(),
            Values::F32(v) => v.len() * 4,
        }
    }

    /// Write the little-endian data, in chunks (no copy of the whole volume).
    fn write_le(&self, w: &mut impl Write) -> io::Result<()> {
        match self {
            Values::U8(v) => w.write_all(v),
            Values::F32(v) => {
                let mut buf = Vec::with_capacity(1 << 16);
                for chunk in v.chunks(1 << 14) {
                    buf.clear();
                    buf.extend(chunk.iter().flat_map(|x| x.to_le_bytes()));
                    w.write_all(&buf)?;
                }
                Ok(())
            }
        }
    }
}

/// Write `values` on `grid` in `format`; `name` is the array's name inside
/// formats that have one.
pub fn write(w: &mut impl Write, format: Format, grid: &Grid, name: &str, values: Values) -> io::Result<()> {
    assert_eq!(values.len(), grid.len(), "volume and grid disagree");
    match format {
        Format::Npy => {
            let shape = [grid.nz as u64, grid.ny as u64, grid.nx as u64];
            match values {
                Values::U8(v) => write_npy_u8(w, &shape, v),
                Values::F32(v) => write_npy_f32(w, &shape, v),
            }
        }
        Format::Vti => write_vti(w, grid, name, values),
        Format::Nrrd => write_nrrd(w, grid, name, values),
    }
}

fn write_vti(w: &mut impl Write, g: &Grid, name: &str, values: Values) -> io::Result<()> {
    let (ty, components) = match values {
        Values::U8(_) => ("UInt8", 1),
        Values::F32(_) => ("Float32", 1),
    };
    let extent = format!("0 {} 0 {} 0 {}", g.nx - 1, g.ny - 1, g.nz - 1);
    let o = g.origin;
    let s = g.spacing;
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(w, r#"<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#)?;
    writeln!(w, r#"  <ImageData WholeExtent="{extent}" Origin="{} {} {}" Spacing="{s} {s} {s}" Direction="1 0 0 0 1 0 0 0 1">"#, o.x, o.y, o.z)?;
    writeln!(w, r#"    <Piece Extent="{extent}">"#)?;
    writeln!(w, r#"      <PointData Scalars="{name}">"#)?;
    writeln!(w, r#"        <DataArray type="{ty}" Name="{name}" NumberOfComponents="{components}" format="binary">"#)?;
    // Binary inline data: base64 of a UInt64 byte count followed by the
    // bytes, encoded as it streams out.
    {
        let mut encoder = base64::write::EncoderWriter::new(&mut *w, &base64::engine::general_purpose::STANDARD);
        encoder.write_all(&(values.byte_len() as u64).to_le_bytes())?;
        values.write_le(&mut encoder)?;
        encoder.finish()?;
    }
    writeln!(w)?;
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "      </PointData>")?;
    writeln!(w, "      <CellData/>")?;
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </ImageData>")?;
    writeln!(w, "</VTKFile>")
}

fn write_nrrd(w: &mut impl Write, g: &Grid, name: &str, values: Values) -> io::Result<()> {
    let ty = match values {
        Values::U8(_) => "uint8",
        Values::F32(_) => "float",
    };
    let s = g.spacing;
    let o = g.origin;
    writeln!(w, "NRRD0004")?;
    writeln!(w, "# cablespace {}: {name}", env!("CARGO_PKG_VERSION"))?;
    writeln!(w, "content: {name}")?;
    writeln!(w, "type: {ty}")?;
    writeln!(w, "dimension: 3")?;
    writeln!(w, "space dimension: 3")?;
    writeln!(w, "sizes: {} {} {}", g.nx, g.ny, g.nz)?;
    writeln!(w, "space directions: ({s},0,0) (0,{s},0) (0,0,{s})")?;
    writeln!(w, "space origin: ({},{},{})", o.x, o.y, o.z)?;
    writeln!(w, "space units: \"m\" \"m\" \"m\"")?;
    writeln!(w, "kinds: domain domain domain")?;
    writeln!(w, "endian: little")?;
    writeln!(w, "encoding: raw")?;
    writeln!(w)?;
    values.write_le(w)
}

/// Read a workspace bitmask written as `.npy` for `grid` (C order, shape
/// (nz, ny, nx), u8) from the file's bytes, refusing a file of another
/// shape or type (`name` for the messages).
pub fn read_mask_npy_bytes(name: &str, bytes: &[u8], grid: &Grid) -> Result<Vec<u8>, String> {
    let npy = npyz::NpyFile::new(bytes).map_err(|e| format!("{name} is not an .npy file: {e}"))?;
    let want = [grid.nz as u64, grid.ny as u64, grid.nx as u64];
    if npy.shape() != want || npy.order() != npyz::Order::C {
        return Err(format!("{name} has shape {:?}, not the summary's grid (nz, ny, nx) = {want:?} in C order", npy.shape()));
    }
    let is_u8 = matches!(npy.dtype(), npyz::DType::Plain(t) if t.type_char() == npyz::TypeChar::Uint && t.size_field() == 1);
    if !is_u8 {
        return Err(format!("{name} is not a u8 bitmask ({:?})", npy.dtype()));
    }
    npy.into_vec::<u8>().map_err(|e| format!("{name} cannot be read: {e}"))
}

/// Parse `npy,vti,nrrd`.
pub fn parse_formats(s: &str) -> Result<Vec<Format>, String> {
    let mut formats = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let f = [Format::Npy, Format::Vti, Format::Nrrd]
            .into_iter()
            .find(|f| f.extension().eq_ignore_ascii_case(part))
            .ok_or_else(|| format!("`{part}` is not an export format (npy, vti, nrrd)"))?;
        if !formats.contains(&f) {
            formats.push(f);
        }
    }
    if formats.is_empty() {
        return Err("give at least one format: npy, vti, nrrd".into());
    }
    Ok(formats)
}


/// One exported volume besides the bitmask: its file stem, its array name
/// inside formats that name arrays, and what it holds.
pub struct MapFile {
    pub stem: &'static str,
    pub array: &'static str,
    pub meaning: &'static str,
}

/// Every map a run may write, in `NodeMaps` order.
pub const MAP_FILES: [MapFile; 5] = [
    MapFile { stem: "margin", array: "margin_n", meaning: "dynamic capacity margin, N (min over the six inertial cases)" },
    MapFile { stem: "capability", array: "a_max_m_s2", meaning: "capability a_max: acceleration sustained in every direction, m/s²" },
    MapFile { stem: "limit", array: "limit_code", meaning: "cables at a limit on the nearest facet: bit i cable i+1 at t_max, bit 4+i at t_min" },
    MapFile { stem: "set", array: "set_workspace", meaning: "1 where every acceleration of the configured set is sustained" },
    MapFile { stem: "winch", array: "winch_tension_n", meaning: "largest minimum-2-norm cable tension over the load cases, N (NaN outside)" },
];

/// The maps of `maps` as exportable values, in [`MAP_FILES`] order.
pub fn map_values(maps: &crate::volume::NodeMaps) -> [Option<Values<'_>>; 5] {
    [
        maps.margin.as_deref().map(Values::F32),
        maps.capability.as_deref().map(Values::F32),
        maps.limit.as_deref().map(Values::U8),
        maps.set.as_deref().map(Values::U8),
        maps.winch.as_deref().map(Values::F32),
    ]
}

/// Stage the workspace volume and each map present in `maps`, in each
/// format, into `out`; files of formats not asked for, and maps not computed
/// this time, are marked for removal at commit (so an old file never sits
/// beside a new summary). Returns the staged paths.
pub fn stage_volumes(
    out: &crate::output::OutputDir,
    grid: &Grid,
    bitmask: &[u8],
    maps: &crate::volume::NodeMaps,
    formats: &[Format],
) -> crate::error::Result<Vec<std::path::PathBuf>> {
    let mut staged = Vec::new();
    let values = map_values(maps);
    for format in [Format::Npy, Format::Vti, Format::Nrrd] {
        let ext = format.extension();
        let workspace = format!("workspace.{ext}");
        if !formats.contains(&format) {
            out.remove(&workspace);
            for file in &MAP_FILES {
                out.remove(&format!("{}.{ext}", file.stem));
            }
            continue;
        }
        staged.push(out.write_with(&workspace, |w| write(w, format, grid, "workspace", Values::U8(bitmask)))?);
        for (file, v) in MAP_FILES.iter().zip(values.iter()) {
            let name = format!("{}.{ext}", file.stem);
            match v {
                Some(v) => staged.push(out.write_with(&name, |w| write(w, format, grid, file.array, *v))?),
                None => out.remove(&name),
            }
        }
    }
    Ok(staged)
}

#[cfg(test)]
mod tests {
    use super::*;
    use base64::Engine as _;
    use glam::DVec3;

    fn grid() -> Grid {
        Grid { nx: 3, ny: 2, nz: 2, spacing: 0.5, origin: DVec3::new(-1.0, 2.0, 0.0) }
    }

    #[test]
    fn nrrd_header_then_raw_bytes() {
        let mut out = Vec::new();
        let data: Vec<u8> = (0..12).collect();
        write(&mut out, Format::Nrrd, &grid(), "workspace", Values::U8(&data)).unwrap();
        let split = out.windows(2).position(|w| w == b"\n\n").unwrap() + 2;
        let header = String::from_utf8_lossy(&out[..split]);
        assert!(header.contains("sizes: 3 2 2"), "{header}");
        assert!(header.contains("space directions: (0.5,0,0) (0,0.5,0) (0,0,0.5)"), "{header}");
        assert!(header.contains("space origin: (-1,2,0)"), "{header}");
        assert_eq!(&out[split..], &data[..]);
    }

    #[test]
    fn vti_carries_extent_origin_spacing_and_the_bytes() {
        let mut out = Vec::new();
        let data: Vec<f32> = (0..12).map(|v| v as f32 - 3.5).collect();
        write(&mut out, Format::Vti, &grid(), "margin", Values::F32(&data)).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.contains(r#"WholeExtent="0 2 0 1 0 1""#), "{text}");
        assert!(text.contains(r#"Origin="-1 2 0" Spacing="0.5 0.5 0.5""#), "{text}");
        let b64 = text.lines().find(|l| !l.trim_start().starts_with('<')).unwrap();
        let raw = base64::engine::general_purpose::STANDARD.decode(b64).unwrap();
        assert_eq!(u64::from_le_bytes(raw[..8].try_into().unwrap()), 48);
        let back: Vec<f32> = raw[8..].chunks(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect();
        assert_eq!(back, data);
    }

    #[test]
    fn formats_parse() {
        assert_eq!(parse_formats("npy,VTI, nrrd,npy").unwrap(), vec![Format::Npy, Format::Vti, Format::Nrrd]);
        assert!(parse_formats("stl").is_err());
        assert!(parse_formats("").is_err());
    }
}
