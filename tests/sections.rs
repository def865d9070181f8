//! The paper's section 3 from cablespace's sections: top surface, footprint
//! sweep, transversals, and the rasters of their images (GPU against the CPU
//! twins). The GPU parts need an adapter (CI: lavapipe) and fail without one.

mod common;

use cablespace::backend::gpu::GpuBackend;
use cablespace::backend::{Engine, EvalOptions, cpu};
use cablespace::render::colorize::{FieldImage, colorize_cpu};
use cablespace::render::gpu::RasterPipelines;
use cablespace::render::view::{ViewParams, pack_volume, view_cpu};
use cablespace::render::{Colormap, Raster};
use cablespace::sections::footprint::{ground_scenario, metrics};
use cablespace::sections::top_surface::TopSurface;
use cablespace::sections::transversal::{self, Line};
use cablespace::sections::Workspace;
use common::*;
use indicatif::ProgressBar;

fn gpu() -> GpuBackend {
    GpuBackend::open(None).unwrap_or_else(|e| {
        panic!("these tests need a GPU adapter ({e}); install mesa-vulkan-drivers libvulkan1 (scripts/test.sh does as root)")
    })
}

#[test]
fn top_surface_is_symmetric_and_refines_the_voxel_top_within_one_spacing() {
    let s = table1(&["grid.spacing=0.5"]);
    let top = TopSurface::compute(&s);
    let volume = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
    let g = s.grid;
    let mut columns = 0;
    let mut worst_asymmetry = 0f64;
    for j in 0..g.ny {
        for i in 0..g.nx {
            let n = j * g.nx + i;
            // The voxel top is the CPU volume's highest dynamic node.
            let from_volume = (0..g.nz).rev().find(|&k| Workspace::Dynamic.contains(volume.get(i, j, k)));
            match (top.dynamic[n], from_volume) {
                (Some(t), Some(k)) => {
                    columns += 1;
                    assert_eq!(t.voxel_m, g.node(i, j, k).z);
                    assert!(t.refined_m >= t.voxel_m && t.refined_m < t.voxel_m + g.spacing, "{t:?}");
                }
                (None, None) => {}
                (t, k) => panic!("column ({i},{j}): top {t:?} but volume top {k:?}"),
            }
            let h = |i: usize, j: usize| top.dynamic[j * g.nx + i].map(|t| t.refined_m);
            for m in [h(g.nx - 1 - i, j), h(i, g.ny - 1 - j), h(j, i)] {
                match (h(i, j), m) {
                    (Some(a), Some(b)) => worst_asymmetry = worst_asymmetry.max((a - b).abs()),
                    (None, None) => {}
                    _ => panic!("the square's symmetry maps a column with a top to one without, at ({i},{j})"),
                }
            }
        }
    }
    println!("{columns} columns; largest change of the top under x→−x, y→−y, x↔y: {worst_asymmetry:.2e} m");
    assert!(worst_asymmetry < 2e-6, "bisection tolerance is 1e-6 m");
    // Fig. 3: the corners rise toward the pulleys, and the centre bulges
    // above the lowest point of the median.
    let centre = top.dynamic[(g.ny / 2) * g.nx + g.nx / 2].unwrap().refined_m;
    let corner = top.dynamic[g.nx + 1].unwrap().refined_m;
    let median_min = (g.nx / 2..g.nx).filter_map(|i| top.dynamic[(g.ny / 2) * g.nx + i]).map(|t| t.refined_m).fold(f64::INFINITY, f64::min);
    println!("top: corner {corner:.3} m, centre {centre:.3} m, lowest on the median {median_min:.3} m");
    assert!(corner > centre && centre > median_min);
}

#[test]
fn footprint_shrinks_with_mast_height_and_stays_rectangular_from_4_m() {
    let base = table1(&[]);
    let mut previous: Option<(f64, f64)> = None;
    for h in [4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0] {
        let s = ground_scenario(&base, h, 0.25).unwrap();
        let v = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
        let m = metrics(&s, &v.data, Workspace::Dynamic);
        let fill = m.bbox_fill.unwrap();
        println!("H = {h} m: dynamic footprint {:.1} m², side {:.2} m, fill {fill:.4}", m.area_m2, m.side_m.unwrap());
        assert!(fill > 0.98, "not rectangular at H = {h}: fill {fill}");
        if let Some((area, side)) = previous {
            assert!(m.area_m2 <= area, "area grew from {area} to {} at H = {h}", m.area_m2);
            assert!(m.side_m.unwrap() <= side + 1e-9);
        }
        previous = Some((m.area_m2, m.side_m.unwrap()));
    }
    // Below 4 m the edges turn concave: the footprint fills its box far less.
    let s = ground_scenario(&base, 3.5, 0.25).unwrap();
    let v = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
    let fill = metrics(&s, &v.data, Workspace::Dynamic).bbox_fill.unwrap();
    println!("H = 3.5 m: fill {fill:.4}");
    assert!(fill < 0.9);
}

#[test]
fn the_shortest_cable_reaches_t_max_on_the_top_surface() {
    let s = table1(&["grid.spacing=0.5"]);
    for line in Line::BOTH {
        let t = transversal::compute(&s, line);
        let f = t.finding;
        println!("{}: {} points, a cable at t_max at {}, the shortest at {} of those", line.label(), f.points, f.at_t_max, f.shortest_at_t_max);
        assert!(f.points > 50);
        assert_eq!(f.at_t_max, f.points, "every top point is capped by a cable at t_max");
        assert_eq!(f.shortest_at_t_max, f.at_t_max, "and it is the shortest cable");
        // The same from the points themselves, with lengths and the load
        // balance recomputed from the pulleys.
        let r = &s.robot;
        for p in &t.points {
            let x = glam::DVec3::new(p.x_m, p.y_m, p.top_m);
            let lengths = r.four_pulleys().unwrap().map(|b| b.distance(x));
            for (reported, length) in p.lengths_m.iter().zip(lengths) {
                assert!((reported - length).abs() < 1e-9, "{p:?}");
            }
            let shortest = lengths.iter().copied().fold(f64::INFINITY, f64::min);
            let (loaded, t_top) = (0..4).map(|k| (k, p.tensions_n[k])).fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
            assert!(t_top >= r.tension_max * (1.0 - 1e-3), "no cable at t_max at {x}: {:?}", p.tensions_n);
            assert!(lengths[loaded] <= shortest + 1e-9, "at {x} cable {} is at t_max, the shortest is {shortest} m: {lengths:?}", loaded + 1);
            // The tensions are within limits and hold the binding case's load.
            assert!(p.tensions_n.iter().all(|&x| (r.tension_min - 1e-6..=r.tension_max + 1e-6).contains(&x)));
            let case = cablespace::load::LoadCase::DYNAMIC.into_iter().find(|c| c.label() == p.binding_case).unwrap();
            let pull: glam::DVec3 = (0..4).map(|k| (r.pulleys[k] - x) / lengths[k] * p.tensions_n[k]).sum();
            let load = case.acceleration(s.motion.acceleration) * r.mass + glam::DVec3::new(0.0, 0.0, r.mass * r.gravity);
            assert!((pull - load).length() < 1e-6 * r.tension_max, "at {x}: J·t − f = {}", pull - load);
        }
    }
}

#[test]
fn colorized_rasters_on_the_gpu_equal_the_cpu_twin() {
    let g = gpu();
    let pipelines = RasterPipelines::new(&g.context).unwrap();
    let s = table1(&["grid.spacing=0.5"]);
    let top = TopSurface::compute(&s);
    let viridis = Colormap::viridis();
    for (nx, ny, target) in [(s.grid.nx, s.grid.ny, 600), (s.grid.nx, s.grid.ny, 64)] {
        let heights = top.heights(Workspace::Dynamic);
        let (w, h) = FieldImage::size_for(nx, ny, target);
        let image = FieldImage { field: &heights, nx, ny, width: w, height: h, range: (11.0, 15.0), colormap: &viridis, categorical: false };
        let a = pipelines.colorize(&g.context, &image).unwrap();
        let b = colorize_cpu(&image);
        assert_eq!((a.width, a.height), (w, h));
        assert_eq!(a.count_differences(&b), 0, "{w}×{h} raster differs");
        // Empty columns show the background, not the bottom of the map, and
        // only they do (north up: pixel row 0 is the last grid row).
        assert!(heights.iter().any(|v| v.is_nan()), "Table 1 has empty edge columns");
        let mut empty_pixels = 0;
        for py in 0..h {
            for px in 0..w {
                let (i, j) = ((px as usize * nx) / w as usize, ny - 1 - (py as usize * ny) / h as usize);
                let empty = heights[j * nx + i].is_nan();
                let pixel = b.pixels[(py * w + px) as usize];
                assert_eq!(pixel == cablespace::render::BACKGROUND, empty, "{w}×{h}: pixel ({px},{py}) of column ({i},{j}) is {pixel:?}");
                empty_pixels += empty as usize;
            }
        }
        assert!(empty_pixels > 0);
    }
}

#[test]
fn footprint_rasters_differ_between_gpu_and_cpu_only_on_the_boundary() {
    let g = gpu();
    let pipelines = RasterPipelines::new(&g.context).unwrap();
    let engine = Engine::gpu(gpu());
    let base = table1(&[]);
    let colors = Colormap::categorical("footprint", &[[255, 255, 255, 255], [128, 128, 128, 255], [0, 0, 255, 255]]);
    let (mut differing, mut pixels) = (0, 0);
    for h in [3.0, 4.0, 15.0] {
        let s = ground_scenario(&base, h, 0.1).unwrap();
        let on_gpu = engine.evaluate(&s, EvalOptions::default(), &ProgressBar::hidden()).unwrap().volume;
        let on_cpu = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
        let field = |m: &[u8]| -> Vec<f32> {
            m.iter().map(|&m| if Workspace::Dynamic.contains(m) { 2.0 } else if Workspace::Static.contains(m) { 1.0 } else { 0.0 }).collect()
        };
        let (fg, fc) = (field(&on_gpu.data), field(&on_cpu.data));
        let boundary_nodes = fg.iter().zip(&fc).filter(|(a, b)| a != b).count();
        let (w, hh) = (s.grid.nx as u32, s.grid.ny as u32);
        let image = |f| FieldImage { field: f, nx: s.grid.nx, ny: s.grid.ny, width: w, height: hh, range: (0.0, 2.0), colormap: &colors, categorical: true };
        let a = pipelines.colorize(&g.context, &image(&fg)).unwrap();
        let b = colorize_cpu(&image(&fc));
        let d = a.count_differences(&b);
        // One pixel per node here, so differing pixels are differing nodes.
        assert_eq!(d, boundary_nodes);
        differing += d;
        pixels += (w * hh) as usize;
    }
    println!("footprint rasters: {differing} of {pixels} pixels differ (nodes on the feasibility boundary)");
    assert!(differing * 1000 < pixels, "more than 0.1 % of the pixels differ");
}

#[test]
fn the_gpu_view_matches_its_cpu_twin_except_at_a_few_edge_pixels() {
    let g = gpu();
    let pipelines = RasterPipelines::new(&g.context).unwrap();
    let s = table1(&["grid.spacing=0.5"]);
    let volume = cpu::evaluate(&s, &ProgressBar::hidden()).unwrap();
    let viridis = Colormap::viridis();
    let params = ViewParams::new(&s, 480, 320, viridis.colors.len());
    let packed = pack_volume(&volume);
    let lut: Vec<u32> = viridis.colors.iter().map(|c| u32::from_le_bytes(*c)).collect();
    let a: Raster = pipelines.view(&g.context, &params, &packed, &lut).unwrap();
    let b = view_cpu(&params, &packed, &viridis);
    let d = a.count_differences(&b);
    println!("3-D view, 480×320: {d} pixels differ between the GPU and the CPU twin");
    assert!(d * 200 < (a.width * a.height) as usize, "more than 0.5 % of the view differs");
    // The image shows the workspace, masts and pulleys: each, left out,
    // changes pixels, and the pulleys' are their red, shaded.
    let total = (b.width * b.height) as usize;
    let empty = view_cpu(&params, &vec![0; packed.len()], &viridis);
    let workspace = b.count_differences(&empty);
    let no_masts = view_cpu(&ViewParams { mast_radius: 0.0, ..params }, &packed, &viridis);
    let masts = b.count_differences(&no_masts);
    let no_pulleys = view_cpu(&ViewParams { pulley_radius: 0.0, ..params }, &packed, &viridis);
    let pulleys: Vec<[u8; 4]> = b.pixels.iter().zip(&no_pulleys.pixels).filter(|(a, b)| a != b).map(|(a, _)| *a).collect();
    println!("3-D view: workspace {workspace}, masts {masts}, pulleys {} of {total} pixels", pulleys.len());
    assert!(workspace * 10 > total, "the workspace covers {workspace} of {total} pixels");
    assert!(masts > 100, "the masts cover {masts} pixels");
    let [r, g, _, _] = cablespace::render::view::PULLEY.map(f32::from);
    let red = |p: &[u8; 4]| p[1] == p[2] && (f32::from(p[0]) / r - f32::from(p[1]) / g).abs() < 0.05;
    assert!(pulleys.len() > 20 && pulleys.iter().filter(|p| red(p)).count() * 10 > pulleys.len() * 9, "pulley pixels {pulleys:?}");
}
