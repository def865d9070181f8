//! Coverage at working heights, measured against independent calculations:
//! the section's cells, rectangle and pitch share evaluated pose by pose
//! with the facet-form feasibility test (not the engine's slab kernels),
//! the chords against a millimetre scan, the stadium coordinates against
//! the same rig at the origin.

use cablespace::backend::Engine;
use cablespace::config::{Override, Scenario, Source, load};
use cablespace::physics::PoseEvaluator;
use cablespace::sections::Workspace;
use cablespace::sections::coverage::{self, section};
use glam::DVec3;

const RECTANGLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/rigs/rectangle-60x40.toml");

fn rig(overrides: &[&str]) -> Scenario {
    let o: Vec<Override> = overrides.iter().map(|s| s.parse().unwrap()).collect();
    load(Source::File(std::path::Path::new(RECTANGLE)), &o).unwrap()
}

/// Is (x, y, z) in the dynamic workspace, by the facet form of the test.
fn dynamic_at(s: &Scenario, p: DVec3) -> bool {
    let eval = PoseEvaluator::new(&s.robot, &s.motion);
    Workspace::Dynamic.contains(eval.four().unwrap().mask_by_facets(p))
}

#[test]
fn the_largest_rectangle_is_inside_and_cannot_grow() {
    let s = rig(&["site.pitch=[50, 30]"]);
    let spacing = 0.5;
    for z in [0.0, 8.0, 16.5] {
        let (row, plane, _) = section(&s, z, spacing, &Engine::cpu()).unwrap();
        let rect = row.dynamic.largest_rectangle.expect("a dynamic section");
        // The nodes of the rectangle: cells of s × s, so nodes s/2 inside its edges.
        let g = plane.grid;
        let nodes_in = |x0: f64, x1: f64, y0: f64, y1: f64| {
            let mut all = true;
            let mut n = 0;
            for j in 0..g.ny {
                for i in 0..g.nx {
                    let p = g.node(i, j, 0);
                    if p.x > x0 && p.x < x1 && p.y > y0 && p.y < y1 {
                        n += 1;
                        all &= dynamic_at(&s, p);
                    }
                }
            }
            (n, all)
        };
        let [x0, x1] = rect.x_m;
        let [y0, y1] = rect.y_m;
        let (n, all) = nodes_in(x0, x1, y0, y1);
        assert!(all, "z = {z}: a node of the rectangle is outside the workspace");
        assert_eq!(n as f64 * spacing * spacing, rect.area(), "z = {z}: the rectangle is whole cells");
        // One more row or column on any side meets a node outside.
        for (ex0, ex1, ey0, ey1) in [(x0 - spacing, x1, y0, y1), (x0, x1 + spacing, y0, y1), (x0, x1, y0 - spacing, y1), (x0, x1, y0, y1 + spacing)] {
            assert!(!nodes_in(ex0, ex1, ey0, ey1).1, "z = {z}: the rectangle could grow");
        }
        // The area and the pitch's share, node by node.
        let (mut inside, mut on_pitch, mut pitch_in) = (0u64, 0u64, 0u64);
        let pitch = s.site.pitch.unwrap();
        for j in 0..g.ny {
            for i in 0..g.nx {
                let p = g.node(i, j, 0);
                let d = dynamic_at(&s, p);
                inside += d as u64;
                if pitch.contains(p.x, p.y) {
                    on_pitch += 1;
                    pitch_in += d as u64;
                }
            }
        }
        assert_eq!(row.dynamic.nodes, inside, "z = {z}");
        let share = 100.0 * pitch_in as f64 / on_pitch as f64;
        assert!((row.dynamic.pitch_covered_percent.unwrap() - share).abs() < 1e-9, "z = {z}: {share} %");
        let outside = (1.0 - share / 100.0) * pitch.area();
        assert!((row.dynamic.pitch_uncovered_m2.unwrap() - outside).abs() < 1e-9, "z = {z}: {outside} m² outside");
    }
}

#[test]
fn chords_agree_with_a_millimetre_scan() {
    let s = rig(&[]);
    for z in [0.0, 12.0] {
        let (row, _, _) = section(&s, z, 0.5, &Engine::cpu()).unwrap();
        for (axis, chord) in [(DVec3::X, row.dynamic.chord_x_m.unwrap()), (DVec3::Y, row.dynamic.chord_y_m.unwrap())] {
            // From the centre outward in 1 mm steps, each way, to the last pose inside.
            let reach = |sign: f64| (0..100_000).map(|k| k as f64 * 1e-3).take_while(|t| dynamic_at(&s, DVec3::new(0.0, 0.0, z) + axis * sign * *t)).last().unwrap();
            let scanned = reach(1.0) + reach(-1.0);
            assert!((chord - scanned).abs() <= 2e-3, "z = {z}, axis {axis}: chord {chord} m, scan {scanned} m");
        }
    }
}

#[test]
fn stadium_coordinates_move_the_rig_and_nothing_else() {
    let spacing = 0.5;
    let at_origin = rig(&[]);
    let moved = rig(&["robot.centre=[100, -50]"]);
    assert_eq!(moved.robot.pulleys[0], DVec3::new(130.0, -30.0, 25.0));
    for z in [0.0, 10.0] {
        let (a, _, _) = section(&at_origin, z, spacing, &Engine::cpu()).unwrap();
        let (b, _, _) = section(&moved, z, spacing, &Engine::cpu()).unwrap();
        assert_eq!(a.dynamic.nodes, b.dynamic.nodes, "z = {z}");
        assert_eq!(a.static_.nodes, b.static_.nodes, "z = {z}");
        let (ra, rb) = (a.dynamic.largest_rectangle.unwrap(), b.dynamic.largest_rectangle.unwrap());
        assert_eq!([ra.x_m[0] + 100.0, ra.x_m[1] + 100.0, ra.y_m[0] - 50.0, ra.y_m[1] - 50.0], [rb.x_m[0], rb.x_m[1], rb.y_m[0], rb.y_m[1]]);
        assert!((a.dynamic.chord_x_m.unwrap() - b.dynamic.chord_x_m.unwrap()).abs() < 1e-5);
    }
    // The default pitch centre follows the rig.
    let pitched = rig(&["robot.centre=[100, -50]", "site.pitch=[40, 20]"]);
    assert_eq!(pitched.site.pitch.unwrap().centre().to_array(), [100.0, -50.0]);
}

#[test]
fn the_ground_section_is_the_footprint() {
    // z = 0 at the footprint's spacing: the same nodes as the footprint sweep's row at the rig's own mast height.
    let s = rig(&[]);
    let (row, _, _) = section(&s, 0.0, 0.5, &Engine::cpu()).unwrap();
    let (footprint, _) = cablespace::sections::footprint::footprint_row(&s, 0.5, &Engine::cpu()).unwrap();
    assert_eq!(row.dynamic.nodes, footprint.dynamic.nodes);
    assert_eq!(row.dynamic.chord_x_m, footprint.dynamic.side_m);
    assert_eq!(coverage::default_heights(&s), vec![0.0, 8.3, 16.7]);
}
