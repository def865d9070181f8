//! Two rigs' results side by side (`cablespace compare A B`): both rigs'
//! volumes, coverage at working heights, capability and winch figures;
//! where one workspace holds nodes the other does not, node by node on one
//! grid that holds both; and a page in the report's style.
//!
//! Both sides are results directories (what `run` writes): the comparison
//! reads their summary.json, workspace.npy and the section files, so it
//! compares exactly what each run reported. The two grids must share a
//! spacing and be offset by whole spacings, so every node of one is a node
//! of the other or lies outside it; a node outside a rig's grid is outside
//! its workspace.

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::Value;

use super::html::{HtmlPage, Image, Table, generator_footer};
use super::workspace_page::{Results, decimal, num, thousands, trim};
use crate::error::{Error, Result};
use crate::geometry::Grid;
use crate::output::{OutputDir, ResultFiles};
use crate::render::colorize::{FieldImage, colorize_cpu};
use crate::render::figure;
use crate::render::{BACKGROUND, Colormap};
use crate::sections::Workspace;

/// The comparison page.
pub const COMPARE_PAGE: &str = "compare.html";

/// Bits of `difference.npy`: which rig's which workspace holds the node.
pub const A_STATIC: u8 = 1;
pub const A_DYNAMIC: u8 = 2;
pub const B_STATIC: u8 = 4;
pub const B_DYNAMIC: u8 = 8;

/// Classes of the difference figures.
const BOTH: [u8; 4] = [150, 150, 150, 255];
const ONLY_A: [u8; 4] = [230, 120, 20, 255];
const ONLY_B: [u8; 4] = [40, 110, 200, 255];

/// One side of the comparison: its results (a committed directory, or the
/// files a run has staged for this comparison's commit) and its name.
pub struct Side<'a> {
    pub name: &'a str,
    pub files: &'a (dyn ResultFiles + 'a),
}

/// Nodes in one rig's workspace and not the other's, and in both.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Overlap {
    pub only_a_nodes: u64,
    pub only_b_nodes: u64,
    pub both_nodes: u64,
    pub only_a_m3: f64,
    pub only_b_m3: f64,
    pub both_m3: f64,
}

/// One horizontal layer of the difference figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Layer {
    pub z_m: f64,
    /// Dynamic workspace.
    pub only_a_nodes: u64,
    pub only_b_nodes: u64,
    pub both_nodes: u64,
}

/// `compare.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    pub a: SideSummary,
    pub b: SideSummary,
    /// The grid of `difference.npy`, holding both rigs' grids.
    pub grid: Grid,
    pub static_workspace: Overlap,
    pub dynamic_workspace: Overlap,
    /// The dynamic workspace layer by layer at the working heights (the
    /// grid layer nearest each height).
    pub layers: Vec<Layer>,
    /// Files written.
    pub files: Vec<String>,
}

/// One rig's figures as its results report them.
#[derive(Debug, Clone, Serialize)]
pub struct SideSummary {
    pub name: String,
    pub results: PathBuf,
    pub rig: String,
    pub static_nodes: u64,
    pub dynamic_nodes: u64,
    pub static_m3: f64,
    pub dynamic_m3: f64,
    pub dynamic_static_ratio: Option<f64>,
    pub isotropic_m3: Option<f64>,
    pub median_capability_m_s2: Option<f64>,
    pub winch_max_tension_n: Option<f64>,
    pub winch_nodes_at_max: Option<u64>,
    /// Dynamic ground footprint side at the rig's own mast height, m.
    pub footprint_side_m: Option<f64>,
    /// (z, dynamic area m², static area m²) at each working height.
    pub coverage: Vec<[f64; 3]>,
}

struct Loaded<'a> {
    name: String,
    results: Results<'a, dyn ResultFiles + 'a>,
    mask: Vec<u8>,
}

fn invalid(path: &Path, why: impl Into<String>) -> Error {
    Error::Results { path: path.to_path_buf(), why: why.into() }
}

impl<'a> Loaded<'a> {
    fn read(side: &Side<'a>) -> Result<Self> {
        let mut results = Results::read(side.files)?;
        let at = side.files.location();
        let mask = results.mask.take().ok_or_else(|| invalid(at, "no workspace.npy (the bitmask volume `cablespace run` writes)"))?;
        Ok(Loaded { name: side.name.to_string(), results, mask })
    }

    fn grid(&self) -> Grid {
        self.results.scenario.grid
    }

    fn summary(&self) -> SideSummary {
        let r = &self.results;
        let m = &r.summary;
        let coverage = r
            .coverage
            .as_ref()
            .and_then(|c| c.get("rows"))
            .and_then(Value::as_array)
            .map(|rows| rows.iter().filter_map(|row| Some([num(row, &["z_m"])?, num(row, &["dynamic", "area_m2"])?, num(row, &["static", "area_m2"])?])).collect())
            .unwrap_or_default();
        let footprint_side_m = r.sections.as_ref().and_then(|s| s.get("footprint")).and_then(|f| f.get("rows")).and_then(Value::as_array).and_then(|rows| {
            // The row at the rig's own height (the sweep ends there).
            let h = r.scenario.rig.mast_height();
            rows.iter().find(|row| num(row, &["H_m"]).is_some_and(|x| (x - h).abs() < 1e-6)).and_then(|row| num(row, &["dynamic", "side_m"]))
        });
        SideSummary {
            name: self.name.clone(),
            results: r.files.location().to_path_buf(),
            rig: super::titles::robot_title(&r.scenario),
            static_nodes: m.counts.static_,
            dynamic_nodes: m.counts.dynamic,
            static_m3: m.volume_m3.static_,
            dynamic_m3: m.volume_m3.dynamic,
            dynamic_static_ratio: m.dynamic_static_ratio,
            isotropic_m3: m.volume_m3.isotropic,
            median_capability_m_s2: m.capability.as_ref().and_then(|c| c.median_a_m_s2),
            winch_max_tension_n: m.winch.as_ref().map(|w| w.max_tension_n),
            winch_nodes_at_max: m.winch.as_ref().map(|w| w.nodes_at_max),
            footprint_side_m,
            coverage,
        }
    }
}

/// Node offsets of `inner` inside `outer` (both on the same lattice).
fn offset(outer: &Grid, inner: &Grid) -> [usize; 3] {
    let d = (inner.origin - outer.origin) / outer.spacing;
    [d.x.round() as usize, d.y.round() as usize, d.z.round() as usize]
}

/// The grid holding both, when they share a lattice: the same spacing, and
/// origins a whole number of spacings apart.
pub fn union_grid(a: &Grid, b: &Grid) -> Result<Grid> {
    let s = a.spacing;
    if (a.spacing - b.spacing).abs() > 1e-9 * s {
        return Err(Error::Incomparable(format!(
            "the second rig's grid spacing {} m differs from the first rig's {} m; compare needs one spacing (set grid.spacing the same in both)",
            trim(b.spacing),
            trim(s)
        )));
    }
    let shift = (b.origin - a.origin) / s;
    for (axis, d) in ["x", "y", "z"].iter().zip(shift.to_array()) {
        if (d - d.round()).abs() > 1e-6 {
            return Err(Error::Incomparable(format!(
                "the second rig's grid is offset from the first rig's by {} spacings in {axis}, not a whole number, so their nodes do not coincide (give both the same grid.{axis} bounds, or bounds a whole number of spacings apart)",
                decimal(d, 3)
            )));
        }
    }
    let top = |g: &Grid| g.node(g.nx - 1, g.ny - 1, g.nz - 1);
    let origin = a.origin.min(b.origin);
    let hi = top(a).max(top(b));
    let n = |lo: f64, hi: f64| ((hi - lo) / s).round() as usize + 1;
    Ok(Grid { nx: n(origin.x, hi.x), ny: n(origin.y, hi.y), nz: n(origin.z, hi.z), spacing: s, origin })
}

/// The grid of a results directory (its summary.json's), checked readable.
pub fn results_grid(dir: &Path) -> Result<Grid> {
    Ok(Results::read(dir)?.scenario.grid)
}

/// Stamp one rig's workspaces into the difference volume.
fn stamp(diff: &mut [u8], union: &Grid, side: &Loaded, static_bit: u8, dynamic_bit: u8) {
    let g = side.grid();
    let [oi, oj, ok] = offset(union, &g);
    for k in 0..g.nz {
        for j in 0..g.ny {
            for i in 0..g.nx {
                let m = side.mask[g.index(i, j, k)];
                let d = &mut diff[union.index(i + oi, j + oj, k + ok)];
                if Workspace::Static.contains(m) {
                    *d |= static_bit;
                }
                if Workspace::Dynamic.contains(m) {
                    *d |= dynamic_bit;
                }
            }
        }
    }
}

fn overlap(diff: &[u8], a_bit: u8, b_bit: u8, cell: f64) -> Overlap {
    let mut o = Overlap::default();
    for &d in diff {
        match (d & a_bit != 0, d & b_bit != 0) {
            (true, true) => o.both_nodes += 1,
            (true, false) => o.only_a_nodes += 1,
            (false, true) => o.only_b_nodes += 1,
            _ => {}
        }
    }
    (o.only_a_m3, o.only_b_m3, o.both_m3) = (o.only_a_nodes as f64 * cell, o.only_b_nodes as f64 * cell, o.both_nodes as f64 * cell);
    o
}

/// The class of a difference node for the dynamic workspace: 0 neither,
/// 1 both, 2 A only, 3 B only.
fn class(d: u8) -> f32 {
    match (d & A_DYNAMIC != 0, d & B_DYNAMIC != 0) {
        (true, true) => 1.0,
        (true, false) => 2.0,
        (false, true) => 3.0,
        _ => 0.0,
    }
}

/// Compare the results in `a` and `b`; stage compare.json, compare.csv,
/// difference.npy, the difference figures and compare.html in `out`.
pub fn write_comparison(a: &Side, b: &Side, out: &OutputDir) -> Result<Comparison> {
    let (la, lb) = (Loaded::read(a)?, Loaded::read(b)?);
    let union = union_grid(&la.grid(), &lb.grid())?;
    let mut diff = crate::volume::allocate_zeroed::<u8>(union.len())?;
    stamp(&mut diff, &union, &la, A_STATIC, A_DYNAMIC);
    stamp(&mut diff, &union, &lb, B_STATIC, B_DYNAMIC);
    let cell = union.cell_volume();
    let (sa, sb) = (la.summary(), lb.summary());

    // The working heights: A's coverage heights, else the ground, a third
    // and two thirds of the union grid's height.
    let mut heights: Vec<f64> = sa.coverage.iter().map(|c| c[0]).collect();
    if heights.is_empty() {
        let top = union.node(0, 0, union.nz - 1).z;
        heights = vec![union.origin.z, union.origin.z + (top - union.origin.z) / 3.0, union.origin.z + 2.0 * (top - union.origin.z) / 3.0];
    }
    let layer_index = |z: f64| (((z - union.origin.z) / union.spacing).round().max(0.0) as usize).min(union.nz - 1);
    let plane = union.nx * union.ny;
    let layers: Vec<Layer> = heights
        .iter()
        .map(|&z| {
            let k = layer_index(z);
            let cells = &diff[k * plane..(k + 1) * plane];
            let count = |c: f32| cells.iter().filter(|&&d| class(d) == c).count() as u64;
            Layer { z_m: union.node(0, 0, k).z, only_a_nodes: count(2.0), only_b_nodes: count(3.0), both_nodes: count(1.0) }
        })
        .collect();

    let mut comparison = Comparison {
        static_workspace: overlap(&diff, A_STATIC, B_STATIC, cell),
        dynamic_workspace: overlap(&diff, A_DYNAMIC, B_DYNAMIC, cell),
        a: sa,
        b: sb,
        grid: union,
        layers,
        files: Vec::new(),
    };

    let shape = [union.nz as u64, union.ny as u64, union.nx as u64];
    out.write_with("difference.npy", |w| crate::output::write_npy_u8(w, &shape, &diff))?;
    let figures = difference_figures(&comparison, &diff, &la.name, &lb.name, &la.results.scenario.site)?;
    for (name, fig) in &figures {
        super::write_png(out, name, fig)?;
    }
    out.write("compare.csv", table_csv(&comparison).as_bytes())?;
    // The page embeds the PNGs just staged, not a second encoding of them.
    let pngs: Vec<(String, Vec<u8>)> = figures
        .iter()
        .map(|(n, _)| out.staged_bytes(n).map(|b| (n.to_string(), b)).ok_or_else(|| Error::Internal(format!("{n} was not staged"))))
        .collect::<Result<_>>()?;
    out.write(COMPARE_PAGE, page(&comparison, &pngs).finish(&generator_footer()).as_bytes())?;
    let mut files: Vec<String> = out.staged_paths().iter().filter_map(|p| p.file_name()).map(|n| n.to_string_lossy().to_string()).collect();
    files.push("compare.json".to_string());
    comparison.files = files;
    out.write_json("compare.json", &comparison)?;
    Ok(comparison)
}

/// The difference figures: the dynamic workspace at each working height and
/// in the vertical plane through the rig's centre (A only, B only, both).
fn difference_figures(c: &Comparison, diff: &[u8], name_a: &str, name_b: &str, site: &crate::site::Site) -> Result<Vec<(&'static str, figure::Figure)>> {
    let g = c.grid;
    let classes = Colormap::categorical("compare", &[BACKGROUND, BOTH, ONLY_A, ONLY_B]);
    let label_a = format!("{name_a} only");
    let label_b = format!("{name_b} only");
    let mut legend = vec![(BOTH, "both"), (ONLY_A, label_a.as_str()), (ONLY_B, label_b.as_str()), (BACKGROUND, "neither")];
    legend.extend(crate::render::overlay::site_legend(site));
    let half = g.spacing / 2.0;
    let top = g.node(g.nx - 1, g.ny - 1, g.nz - 1);
    let (x, y) = (g.origin.x - half..top.x + half, g.origin.y - half..top.y + half);
    let plane = g.nx * g.ny;
    let mut panels = Vec::new();
    let mut ranges = None;
    for layer in &c.layers {
        let k = ((layer.z_m - g.origin.z) / g.spacing).round() as usize;
        let field: Vec<f32> = diff[k * plane..(k + 1) * plane].iter().map(|&d| class(d)).collect();
        let (w, h) = FieldImage::size_for(g.nx, g.ny, 360);
        let image = FieldImage { field: &field, nx: g.nx, ny: g.ny, width: w, height: h, range: (0.0, 3.0), colormap: &classes, categorical: true };
        // The site drawn on each layer (the first rig's pitch and stands).
        let (raster, px, py) = super::draw_site(colorize_cpu(&image), site, &x, &y);
        ranges = Some((px, py));
        panels.push((raster, format!("z = {} m", decimal(layer.z_m, 2))));
    }
    let title = format!("Dynamic workspace at the working heights: {name_a} against {name_b}\ngrid {} m (the layer nearest each height)", trim(g.spacing));
    let (lx, ly) = ranges.unwrap_or((x.clone(), y));
    let layers = figure::grid_figure(&panels, panels.len().min(3), lx, ly, &legend, &title)?;

    // The vertical plane y = centre of the grid (x across, z up).
    let j = g.ny / 2;
    let mut field = Vec::with_capacity(g.nx * g.nz);
    for k in 0..g.nz {
        for i in 0..g.nx {
            field.push(class(diff[g.index(i, j, k)]));
        }
    }
    let (w, h) = FieldImage::size_for(g.nx, g.nz, 720);
    let image = FieldImage { field: &field, nx: g.nx, ny: g.nz, width: w, height: h, range: (0.0, 3.0), colormap: &classes, categorical: true };
    let z = g.origin.z - half..top.z + half;
    let title = format!("Dynamic workspace in the plane y = {} m: {name_a} against {name_b}\ngrid {} m", trim(g.node(0, j, 0).y), trim(g.spacing));
    let section = figure::map_figure_with_axes(&colorize_cpu(&image), (x, "x (m)"), (z, "z (m)"), None, &legend, &title)?;
    Ok(vec![("difference_layers.png", layers), ("difference_section.png", section)])
}

/// The rows of the comparison table: (quantity, A, B, B − A).
fn rows(c: &Comparison) -> Vec<[String; 4]> {
    let (a, b) = (&c.a, &c.b);
    let mut rows = Vec::new();
    let mut push = |what: String, x: Option<f64>, y: Option<f64>, decimals: usize| {
        let f = |v: Option<f64>| v.map_or("–".to_string(), |v| thousands(v, decimals));
        let d = match (x, y) {
            (Some(x), Some(y)) => thousands(y - x, decimals),
            _ => "–".to_string(),
        };
        rows.push([what, f(x), f(y), d]);
    };
    push("static workspace (m³)".into(), Some(a.static_m3), Some(b.static_m3), 1);
    push("dynamic workspace (m³)".into(), Some(a.dynamic_m3), Some(b.dynamic_m3), 1);
    push("static workspace (nodes)".into(), Some(a.static_nodes as f64), Some(b.static_nodes as f64), 0);
    push("dynamic workspace (nodes)".into(), Some(a.dynamic_nodes as f64), Some(b.dynamic_nodes as f64), 0);
    push("dynamic / static (%)".into(), a.dynamic_static_ratio.map(|r| 100.0 * r), b.dynamic_static_ratio.map(|r| 100.0 * r), 2);
    push("isotropic workspace (m³)".into(), a.isotropic_m3, b.isotropic_m3, 1);
    let mut zs: Vec<f64> = a.coverage.iter().chain(&b.coverage).map(|c| c[0]).collect();
    zs.sort_by(f64::total_cmp);
    zs.dedup_by(|p, q| (*p - *q).abs() < 1e-9);
    let at = |side: &SideSummary, z: f64, i: usize| side.coverage.iter().find(|c| (c[0] - z).abs() < 1e-9).map(|c| c[i]);
    for z in zs {
        push(format!("dynamic coverage at z = {} m (m²)", trim(z)), at(a, z, 1), at(b, z, 1), 1);
    }
    push("dynamic ground footprint side (m)".into(), a.footprint_side_m, b.footprint_side_m, 2);
    push("median capability a_max (m/s²)".into(), a.median_capability_m_s2, b.median_capability_m_s2, 3);
    push("largest winch tension needed (N)".into(), a.winch_max_tension_n, b.winch_max_tension_n, 1);
    push("nodes needing it".into(), a.winch_nodes_at_max.map(|n| n as f64), b.winch_nodes_at_max.map(|n| n as f64), 0);
    rows
}

fn table_csv(c: &Comparison) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let _ = w.write_record(["quantity", &c.a.name, &c.b.name, "difference (second − first)"]);
    for r in rows(c) {
        // Plain numbers in the CSV (no thousands separators, ASCII minus).
        let r: Vec<String> = r.iter().map(|s| if s == "–" { String::new() } else { s.replace(',', "").replace('−', "-") }).collect();
        let _ = w.write_record(&r);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

fn page(c: &Comparison, figures: &[(String, Vec<u8>)]) -> HtmlPage {
    let (a, b) = (&c.a, &c.b);
    let mut page = HtmlPage::new(&format!("Comparison: {} and {}", a.name, b.name), "Two rigs' workspaces, coverage, capability and winch figures, from their results directories");
    page.section("rigs", "The rigs");
    page.key_values(&[(a.name.clone(), a.rig.clone()), (b.name.clone(), b.rig.clone())]);
    page.note(&format!("Results: {} and {} (each with its own report.html).", a.results.display(), b.results.display()));
    page.section("results", "Results side by side");
    let mut t = Table::new(["quantity".to_string(), a.name.clone(), b.name.clone(), format!("{} − {}", b.name, a.name)]);
    for r in rows(c) {
        t.row(r);
    }
    page.table(&t);
    page.section("difference", "Where the workspaces differ");
    let mut d = Table::new(["workspace", &format!("{} only (nodes)", a.name), &format!("{} only (nodes)", b.name), "both (nodes)", &format!("{} only (m³)", a.name), &format!("{} only (m³)", b.name)]);
    for (label, o) in [("static", &c.static_workspace), ("dynamic", &c.dynamic_workspace)] {
        d.row([label.to_string(), thousands(o.only_a_nodes as f64, 0), thousands(o.only_b_nodes as f64, 0), thousands(o.both_nodes as f64, 0), thousands(o.only_a_m3, 1), thousands(o.only_b_m3, 1)]);
    }
    page.table(&d);
    page.note(&format!(
        "Node by node on one grid of {} × {} × {} nodes at {} m holding both rigs' grids; a node outside a rig's grid counts as outside its workspace.",
        c.grid.nx,
        c.grid.ny,
        c.grid.nz,
        trim(c.grid.spacing)
    ));
    let mut l = Table::new(["dynamic workspace at z (m)", &format!("{} only (nodes)", a.name), &format!("{} only (nodes)", b.name), "both (nodes)"]);
    for layer in &c.layers {
        l.row([decimal(layer.z_m, 2), thousands(layer.only_a_nodes as f64, 0), thousands(layer.only_b_nodes as f64, 0), thousands(layer.both_nodes as f64, 0)]);
    }
    page.table(&l);
    let captions = [("difference_layers.png", "The dynamic workspaces at the working heights"), ("difference_section.png", "The dynamic workspaces in the vertical plane through the centre")];
    let images: Vec<Image<'_>> = figures
        .iter()
        .map(|(n, bytes)| Image { bytes, mime: "image/png", caption: captions.iter().find(|(f, _)| f == n).map_or("", |(_, c)| c), file: Some(n) })
        .collect();
    page.figures(&images);
    page
}
