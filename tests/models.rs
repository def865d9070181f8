//! The 3-D models of `run` (static/dynamic/isotropic .glb and .stl) read
//! back by independent readers (trimesh for both formats, numpy-stl for
//! STL; scripts/check_models.py) against the bitmask read by numpy, and the
//! extraction itself on fields whose surfaces are known exactly.
//! scripts/test.sh provides the readers (CABLESPACE_PYTHON); without them
//! these tests fail and say so.

use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

use cablespace::geometry::Grid;
use cablespace::mesh::extract::{SignedField, Surface};
use cablespace::mesh::{self, Workspace};
use glam::DVec3;
use serde_json::Value;

fn python() -> String {
    std::env::var("CABLESPACE_PYTHON").unwrap_or_else(|_| {
        panic!(
            "the model tests read the files with trimesh and numpy-stl: run scripts/test.sh (it creates target/test-venv), \\
             or set CABLESPACE_PYTHON to a python that has them"
        )
    })
}

/// scripts/check_models.py's measurements of `dir` (or of `files` in it).
fn measure(dir: &Path, files: &[&str]) -> Value {
    let out = Command::new(python()).arg("scripts/check_models.py").arg(dir).args(files).output().unwrap();
    assert!(out.status.success(), "check_models.py failed:\n{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn run(dir: &Path, args: &[&str]) {
    let bin = assert_cmd::cargo::cargo_bin("cablespace");
    let out = Command::new(bin).args(["run", "-q", "--backend", "cpu", "--out"]).arg(dir).args(args).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// Table 1 at 0.5 m, run once for the tests that read it.
fn table1() -> &'static (tempfile::TempDir, Value, Value) {
    static RUN: OnceLock<(tempfile::TempDir, Value, Value)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        run(dir.path(), &[]);
        let measured = measure(dir.path(), &[]);
        let models: Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("models.json")).unwrap()).unwrap();
        (dir, measured, models)
    })
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn v3(v: &Value) -> [f64; 3] {
    [f(&v[0]), f(&v[1]), f(&v[2])]
}

/// The voxel volumes of Table 1 at 0.5 m (README, summary.json).
const TABLE1_VOXEL_M3: [(&str, f64); 3] = [("static", 30309.75), ("dynamic", 24663.625), ("isotropic", 24518.125)];

/// How far the enclosed volume may be from nodes × s³. Measured on Table 1
/// at 0.5 m: static −0.15 %, dynamic +0.01 %, isotropic −0.06 %. Moving
/// the whole surface by a quarter spacing changes the volume by its area ×
/// s/4, 3.0–3.2 % of it here (area 7230, 6343, 6320 m²), so 0.5 % catches
/// a surface misplaced by about s/25 on average, e.g. on the nodes instead
/// of half a spacing out where the workspace meets the grid's faces.
const VOLUME_TOLERANCE: f64 = 0.005;

#[test]
fn table1_surfaces_are_closed_and_enclose_the_voxel_volume() {
    let (_, measured, _) = table1();
    for (name, voxel) in TABLE1_VOXEL_M3 {
        let w = &measured["workspaces"][name];
        let s = f(&measured["spacing"]);
        assert_eq!(f(&w["nodes"]) * s.powi(3), voxel, "{name}: the bitmask's count");
        let glb = &w["glb"]["geometries"][format!("{name} workspace")];
        let stl = &w["stl"]["trimesh"];
        for (reader, m) in [("trimesh glb", glb), ("trimesh stl", stl)] {
            assert_eq!(m["watertight"], true, "{name} ({reader}): not closed");
            assert_eq!(m["winding_consistent"], true, "{name} ({reader}): winding");
            assert_eq!(m["bodies"], 1, "{name} ({reader}): one piece");
            let volume = f(&m["volume"]);
            assert!(volume > 0.0, "{name} ({reader}): outward normals give a positive volume, got {volume}");
            let difference = volume / voxel - 1.0;
            println!("{name} ({reader}): {volume:.1} m³ against {voxel} m³ ({:+.3} %)", 100.0 * difference);
            assert!(difference.abs() < VOLUME_TOLERANCE, "{name} ({reader}): {volume} m³ against {voxel} m³");
        }
        // The three readers see one mesh.
        let numpy = &w["stl"]["numpy_stl"];
        assert_eq!(numpy["triangles"], glb["triangles"], "{name}");
        assert_eq!(stl["triangles"], glb["triangles"], "{name}");
        assert!((f(&numpy["volume"]) - f(&glb["volume"])).abs() < 1e-6 * voxel, "{name}: numpy-stl {} m³, trimesh {} m³", numpy["volume"], glb["volume"]);
    }
}

#[test]
fn table1_surfaces_lie_half_a_spacing_around_the_outer_nodes() {
    let (_, measured, _) = table1();
    let s = f(&measured["spacing"]);
    let (grid_min, grid_max) = (v3(&measured["grid_min"]), v3(&measured["grid_max"]));
    for (name, _) in TABLE1_VOXEL_M3 {
        let w = &measured["workspaces"][name];
        let (lo, hi) = (v3(&w["node_min"]), v3(&w["node_max"]));
        let glb = &w["glb"]["geometries"][format!("{name} workspace")]["bounds"];
        let stl = &w["stl"]["numpy_stl"];
        for (reader, min, max) in [("glb", v3(&glb[0]), v3(&glb[1])), ("stl", v3(&stl["min"]), v3(&stl["max"]))] {
            for d in 0..3 {
                // Between the outer node and the next one out; exactly half
                // way where the workspace reaches the grid's face (the pad).
                for (bound, node, face, out) in [(min[d], lo[d], grid_min[d], -1.0), (max[d], hi[d], grid_max[d], 1.0)] {
                    let expected = node + out * s / 2.0;
                    let slack = if node == face { 1e-5 } else { s / 2.0 + 1e-5 };
                    assert!((bound - expected).abs() <= slack, "{name} {reader} axis {d}: bound {bound}, outer node {node}, grid face {face}");
                }
            }
            // Table 1's workspaces stand on the ground: z = 0 is a grid face.
            assert!((min[2] + s / 2.0).abs() < 1e-6, "{name} {reader}: bottom at {}", min[2]);
        }
    }
}

#[test]
fn table1_glb_has_masts_and_pulleys_at_the_configs_pulleys() {
    let (_, measured, models) = table1();
    let scenario = cablespace::config::load(cablespace::config::Source::Default, &[]).unwrap();
    for (name, _) in TABLE1_VOXEL_M3 {
        let g = &measured["workspaces"][name]["glb"]["geometries"];
        for (i, p) in scenario.robot.pulleys.iter().enumerate() {
            let pulley = &g[format!("pulley {}", i + 1)]["bounds"];
            let centre = DVec3::from(v3(&pulley[0])).midpoint(DVec3::from(v3(&pulley[1])));
            assert!(centre.distance(*p) < 1e-4, "{name}: pulley {} at {centre}, config {p}", i + 1);
            let mast = &g[format!("mast {}", i + 1)]["bounds"];
            let (lo, hi) = (v3(&mast[0]), v3(&mast[1]));
            assert!(((lo[0] + hi[0]) / 2.0 - p.x).abs() < 1e-4 && ((lo[1] + hi[1]) / 2.0 - p.y).abs() < 1e-4, "{name}: mast {} at {lo:?}..{hi:?}", i + 1);
            assert!(lo[2].abs() < 1e-6 && (hi[2] - p.z).abs() < 1e-4, "{name}: mast {} from {} to {} m, pulley at {}", i + 1, lo[2], hi[2], p.z);
        }
        let ground = &g["ground"]["bounds"];
        assert!(f(&ground[0][2]).abs() < 1e-9 && f(&ground[1][2]).abs() < 1e-9, "{name}: ground at z = 0");
        // Every node's transform takes the rig's z to glTF's y.
        let nodes = measured["workspaces"][name]["glb"]["nodes"].as_object().unwrap();
        assert_eq!(nodes.len(), 10, "{name}: workspace, 4 masts, 4 pulleys, ground: {nodes:?}");
        for (node, n) in nodes {
            let up = v3(&n["up"]);
            assert!((up[0]).abs() < 1e-6 && (up[1] - 1.0).abs() < 1e-6 && up[2].abs() < 1e-6, "{name}: node {node} takes z to {up:?}");
        }
        // models.json says the same as the readers.
        let entry = models["workspaces"].as_array().unwrap().iter().find(|m| m["name"] == name).unwrap();
        let glb = &g[format!("{name} workspace")];
        assert_eq!(entry["triangles"], glb["triangles"]);
        assert!((f(&entry["enclosed_volume_m3"]) - f(&glb["volume"])).abs() < 1e-6 * f(&glb["volume"]));
        assert_eq!(entry["stride"], 1);
        assert_eq!(entry["closed"], true);
    }
}

/// A lattice, its grid, and STL/GLB files of a surface for the readers.
fn write_files(dir: &Path, stem: &str, surface: &Surface, grid: &Grid) {
    let stl = std::fs::File::create(dir.join(format!("{stem}.stl"))).unwrap();
    mesh::stl::write(&mut std::io::BufWriter::new(stl), surface).unwrap();
    let pulleys = [DVec3::new(30.0, 30.0, 20.0), DVec3::new(-30.0, 30.0, 20.0), DVec3::new(-30.0, -30.0, 20.0), DVec3::new(30.0, -30.0, 20.0)];
    let glb = std::fs::File::create(dir.join(format!("{stem}.glb"))).unwrap();
    mesh::glb::write(&mut std::io::BufWriter::new(glb), Workspace::Dynamic, surface, &mesh::glb::Rig::new(&pulleys, grid)).unwrap();
}

#[test]
fn a_sphere_field_gives_the_spheres_volume() {
    // Nodes 0.5 m apart, a ball of radius 7.3 m from its signed distance.
    let (n, s, r) = (41, 0.5, 7.3);
    let origin = DVec3::splat(-10.0);
    let at = |p: [usize; 3]| origin + DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) * s;
    let inside = |p: [usize; 3]| at(p).length() <= r;
    let distance = |p: [usize; 3]| r - at(p).length();
    let field = SignedField::new([n; 3], &inside, Some(&distance)).unwrap();
    assert_eq!(field.sign_forced, 0);
    let surface = field.surface(origin, s).unwrap();
    let exact = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let volume = mesh::enclosed_volume(&surface);
    println!("sphere: {volume:.2} m³ against {exact:.2} m³ ({:+.3} %)", 100.0 * (volume / exact - 1.0));
    // Surface nets put each vertex at the mean of its cell's edge
    // crossings, a point of a chord, inside a convex surface: measured
    // −0.50 % at r = 14.6 s.
    assert!((-0.01..0.0).contains(&(volume / exact - 1.0)), "{volume} against {exact}");
    let worst = surface.positions.iter().map(|p| (DVec3::from(p.map(f64::from)).length() - r).abs()).fold(0.0, f64::max);
    assert!(worst < 0.1 * s, "a vertex {worst} m off the sphere");
    assert!(mesh::is_closed(&surface));
    let grid = Grid { nx: n, ny: n, nz: n, spacing: s, origin };
    let dir = tempfile::tempdir().unwrap();
    write_files(dir.path(), "sphere", &surface, &grid);
    let m = measure(dir.path(), &["sphere.stl", "sphere.glb"]);
    let stl = &m["sphere.stl"]["trimesh"];
    assert_eq!(stl["watertight"], true);
    assert!((f(&stl["volume"]) - volume).abs() < 1e-6 * exact);
    assert!((f(&m["sphere.stl"]["numpy_stl"]["volume"]) - volume).abs() < 1e-6 * exact);
    assert_eq!(m["sphere.glb"]["geometries"]["dynamic workspace"]["watertight"], true);
}

#[test]
fn a_box_of_nodes_is_closed_half_a_spacing_out_with_chamfered_edges() {
    // Nodes x 2..=9, y 1..=8, z 0..=5 of a 12 × 10 × 8 lattice, spacing 1 m,
    // the bitmask alone (±1): faces at 1.5 / 9.5, 0.5 / 8.5 and −0.5 (the
    // lattice's face: the pad) / 5.5.
    let box_ = |p: [usize; 3]| (2..=9).contains(&p[0]) && (1..=8).contains(&p[1]) && p[2] <= 5;
    let field = SignedField::new([12, 10, 8], &box_, None).unwrap();
    let surface = field.surface(DVec3::ZERO, 1.0).unwrap();
    assert!(mesh::is_closed(&surface));
    let (lo, hi) = surface.positions.iter().fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), p| {
        (std::array::from_fn(|d| lo[d].min(p[d])), std::array::from_fn(|d| hi[d].max(p[d])))
    });
    assert_eq!((lo, hi), ([1.5, 0.5, -0.5], [9.5, 8.5, 5.5]));
    // The flat faces are exact. An edge's cell averages two crossings half
    // a spacing out on each face, (s/2, s/2) → (s/4, s/4) from the outer
    // node: the cross-section loses a quadrilateral of 0.25 s² along every
    // edge (12 edges, 4 × (8 + 8 + 6) m); each corner's cell changes that
    // by less than half a cell (measured +0.25 s³ each).
    let volume = mesh::enclosed_volume(&surface);
    let chamfered = 8.0 * 8.0 * 6.0 - 0.25 * 4.0 * (8.0 + 8.0 + 6.0);
    println!("box: {volume} m³, the box less its edges' chamfers {chamfered} m³");
    assert!((volume - chamfered).abs() < 8.0 * 0.5, "{volume} against {chamfered}");
    // One more node along x adds one cross-section, exactly: the 8 × 6 m
    // rectangle less its four corners' chamfers (the corners cancel).
    let longer = |p: [usize; 3]| (2..=10).contains(&p[0]) && (1..=8).contains(&p[1]) && p[2] <= 5;
    let surface = SignedField::new([12, 10, 8], &longer, None).unwrap().surface(DVec3::ZERO, 1.0).unwrap();
    let added = mesh::enclosed_volume(&surface) - volume;
    assert!((added - (8.0 * 6.0 - 4.0 * 0.25)).abs() < 1e-5, "one node longer adds {added} m³");
}

#[test]
fn nodes_meeting_along_an_edge_give_a_closed_manifold_surface() {
    // Two cubes of 4³ nodes that touch only along a vertical edge: the
    // cell faces between (4, 4) and (5, 5) are inside on one diagonal and
    // outside on the other, where plain surface nets give four triangles
    // one edge.
    let cubes = |p: [usize; 3]| {
        let a = (1..=4).contains(&p[0]) && (1..=4).contains(&p[1]);
        let b = (5..=8).contains(&p[0]) && (5..=8).contains(&p[1]);
        (a || b) && (1..=4).contains(&p[2])
    };
    let dir = tempfile::tempdir().unwrap();
    let grid = Grid { nx: 10, ny: 10, nz: 6, spacing: 1.0, origin: DVec3::ZERO };
    // ±1: the face centre's mean is 0, not inside: the cubes stay apart.
    // With the two outside columns of those faces at −0.5 the mean is
    // inside: they are joined.
    let deeper = |p: [usize; 3]| match (cubes(p), p[0], p[1]) {
        (true, _, _) => 1.0,
        (false, 4, 5) | (false, 5, 4) => -0.5,
        _ => -1.0,
    };
    for (stem, margin, pieces) in [("apart", None, 2), ("joined", Some(&deeper as &(dyn Fn([usize; 3]) -> f64 + Sync)), 1)] {
        let field = SignedField::new([10, 10, 6], &cubes, margin).unwrap();
        let surface = field.surface(DVec3::ZERO, 1.0).unwrap();
        assert!(surface.split_vertices > 0, "{stem}: the shared edge's vertices are split");
        assert!(mesh::is_closed(&surface), "{stem}");
        write_files(dir.path(), stem, &surface, &grid);
        let m = measure(dir.path(), &[&format!("{stem}.stl"), &format!("{stem}.glb")]);
        let stl = &m[format!("{stem}.stl")]["trimesh"];
        let glb = &m[format!("{stem}.glb")]["geometries"]["dynamic workspace"];
        for (reader, r) in [("stl", stl), ("glb", glb)] {
            assert_eq!(r["watertight"], true, "{stem} {reader}");
            assert_eq!(r["winding_consistent"], true, "{stem} {reader}");
            assert_eq!(r["bodies"], pieces, "{stem} {reader}");
            // Two cubes of 4 m less their edges' chamfers, with the corners'
            // +0.25 s³ of the box, give or take the four cells along the
            // shared edge (measured +1.3 m³ apart, +3.1 m³ joined).
            let two = 2.0 * (64.0 - 0.25 * 4.0 * 12.0 + 8.0 * 0.25);
            println!("{stem} {reader}: {} m³, two chamfered cubes {two} m³", r["volume"]);
            assert!((f(&r["volume"]) - two).abs() < 4.0, "{stem} {reader}: {} m³ against {two}", r["volume"]);
        }
    }
}

#[test]
fn the_stride_is_the_smallest_that_keeps_the_triangles_under_the_cap() {
    let n = 61;
    let ball = |p: [usize; 3]| p.iter().map(|&c| (c as f64 - 30.0).powi(2)).sum::<f64>() <= 27.0 * 27.0;
    let triangles = |k: usize| {
        let lattice = [(n - 1) / k + 1; 3];
        let at = |p: [usize; 3]| ball(p.map(|c| c * k));
        let surface = SignedField::new(lattice, &at, None).unwrap().surface(DVec3::ZERO, k as f64).unwrap();
        surface.indices.len() as u64 / 3
    };
    let full = triangles(1);
    for cap in [full, full - 1, full / 4, 3000, 500] {
        let k = mesh::stride_for([n; 3], &ball, cap);
        println!("cap {cap}: stride {k}, {} triangles", triangles(k));
        assert!(triangles(k) <= cap, "cap {cap}: stride {k} gives {}", triangles(k));
        assert!(k == 1 || triangles(k - 1) > cap, "cap {cap}: stride {} would do", k - 1);
    }
    assert_eq!(mesh::stride_for([n; 3], &ball, full), 1);
}

#[test]
fn heavy_cables_are_meshed_from_the_bitmask() {
    let dir = tempfile::tempdir().unwrap();
    run(dir.path(), &["--set", "cables.linear_density=0.05", "--set", "grid.spacing=2", "--footprint-spacing", "2", "--heights", "15"]);
    assert!(!dir.path().join("isotropic.glb").exists(), "no isotropic workspace with heavy cables");
    let models: Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("models.json")).unwrap()).unwrap();
    let measured = measure(dir.path(), &[]);
    for name in ["static", "dynamic"] {
        let entry = models["workspaces"].as_array().unwrap().iter().find(|m| m["name"] == name).unwrap();
        assert!(entry["field"].as_str().unwrap().starts_with("the bitmask"), "{entry}");
        let w = &measured["workspaces"][name];
        let stl = &w["stl"]["trimesh"];
        assert_eq!(stl["watertight"], true, "{name}");
        let voxel = f(&w["nodes"]) * 8.0;
        let difference = f(&stl["volume"]) / voxel - 1.0;
        println!("{name}, heavy cables at 2 m: {:+.2} %", 100.0 * difference);
        // The ±1 field crosses every edge at its midpoint, the voxel
        // boundary, but surface nets chamfer its edges (0.25 s² per metre,
        // as for the box): measured −1.5 % and −1.8 % at s = 2 m.
        assert!((-0.03..0.0).contains(&difference), "{name}: {difference}");
    }
}
