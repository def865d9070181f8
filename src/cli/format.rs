//! Text for the terminal: the summaries and findings the commands print.

use std::fmt::Write as _;

use cablespace::config::{Rig, Scenario, num};
use cablespace::geometry::{Motion, Robot};
use cablespace::load::LoadCase;
use cablespace::volume::Summary;

/// One line describing the robot.
pub fn describe_robot(rig: &Rig, robot: &Robot, motion: &Motion) -> String {
    let wind = motion.wind.map_or(String::new(), |w| format!("; {}", w.describe()));
    format!("{}, a = {} m/s², g = {} m/s²{wind}", describe_rig(rig, robot), num(motion.acceleration), num(robot.gravity))
}

/// The rig, mass and tension limits (no motion requirement).
pub fn describe_rig(rig: &Rig, robot: &Robot) -> String {
    let rig = match rig {
        Rig::Square { mast_height, mast_spacing, centre } => {
            let at = if *centre == [0.0, 0.0] { String::new() } else { format!(" centred at ({}, {})", num(centre[0]), num(centre[1])) };
            let h = num(*mast_height);
            match mast_spacing {
                cablespace::config::MastSpacing::Square(b) => format!("square rig H = {h} m, B = {} m{at}", num(*b)),
                cablespace::config::MastSpacing::Rectangle([w, d]) => format!("rectangular rig {} × {} m{at}, H = {h} m", num(*w), num(*d)),
            }
        }
        Rig::Pulleys(_) => {
            let p: Vec<String> = robot.pulleys.iter().map(|b| format!("({}, {}, {})", num(b.x), num(b.y), num(b.z))).collect();
            format!("pulleys {}", p.join(" "))
        }
    };
    let cables = if robot.model().is_heavy() { format!(", {}", robot.cable.describe()) } else { String::new() };
    format!("{rig}, m = {} kg, {}{cables}", num(robot.mass), robot.describe_tensions())
}

/// Whether the scenario's rig, motion and grid bounds are the paper's Table 1
/// (any spacing), so that the paper's figures apply.
pub(super) fn is_table1(s: &Scenario) -> bool {
    s.is_table1()
}

/// The configured acceleration set in words.
pub(super) fn describe_set(m: &Motion) -> String {
    let mut parts = Vec::new();
    if let Some(b) = m.set.half_box {
        parts.push(format!("box ±{} × ±{} × ±{} m/s²", b.x, b.y, b.z));
    }
    match m.set.listed.len() {
        0 => {}
        1 => parts.push("1 listed acceleration".to_string()),
        n => parts.push(format!("{n} listed accelerations")),
    }
    let (all, tested) = (m.set.points().len(), m.set.hull_points().len());
    let tested = if tested < all { format!(" ({tested} of the {all} points tested: the rest lie inside their convex hull)") } else { String::new() };
    parts.join(" and ") + &tested
}

pub(super) fn summary_text(s: &Scenario, summary: &Summary) -> String {
    let g = &summary.grid;
    let c = &summary.counts;
    let mut t = String::new();
    let _ = writeln!(t, "robot: {}", describe_robot(&s.rig, &s.robot, &s.motion));
    let _ = writeln!(
        t,
        "grid: {} × {} × {} = {} nodes at {} m spacing; backend {}",
        g.nx,
        g.ny,
        g.nz,
        g.nx * g.ny * g.nz,
        g.spacing_m,
        summary.backend
    );
    for reason in summary.plan.iter().flatten() {
        let _ = writeln!(t, "  {reason}");
    }
    let _ = writeln!(t, "static workspace:  {:>10} nodes  {:>12.1} m³", c.static_, summary.volume_m3.static_);
    let _ = writeln!(t, "dynamic workspace: {:>10} nodes  {:>12.1} m³", c.dynamic, summary.volume_m3.dynamic);
    let paper = if is_table1(s) { "  (paper, Table 1: 81.4 %)" } else { "" };
    let _ = match summary.dynamic_static_ratio {
        Some(r) => writeln!(t, "dynamic / static:  {:.2} %{paper}", 100.0 * r),
        None => writeln!(t, "dynamic / static:  undefined (the static workspace is empty)"),
    };
    let per_case: Vec<String> =
        LoadCase::DYNAMIC.iter().map(|&case| format!("{} {}", case.label(), c.case(case))).collect();
    let _ = writeln!(t, "per load case:     {}", per_case.join(", "));
    if c.dynamic == 0 {
        // Said once here; the findings below leave out what an empty
        // workspace has not got (a top surface, transversals, a layer).
        let why = if c.static_ == 0 { "no node of the grid holds even the static load" } else { "no node of the grid holds all six axis cases" };
        let _ = writeln!(t, "no dynamic workspace: {why} (`cablespace tensions --at X,Y,Z` says why at a pose)");
    }
    let share = |n: u64| if c.static_ > 0 { format!("{:.2} % of static", 100.0 * n as f64 / c.static_ as f64) } else { "-".into() };
    if let (Some(n), Some(v), true) = (c.isotropic, summary.volume_m3.isotropic, c.static_ > 0) {
        let _ = writeln!(
            t,
            "isotropic (|Ẍ| = {} m/s² in every direction): {n} nodes  {v:.1} m³  ({}; {} nodes of the six-axis workspace fail some other direction)",
            s.motion.acceleration,
            share(n),
            c.dynamic.saturating_sub(n)
        );
    }
    if let (Some(n), Some(v)) = (c.set, summary.volume_m3.set) {
        let _ = writeln!(t, "acceleration set ({}): {n} nodes  {v:.1} m³  ({})", describe_set(&s.motion), share(n));
    }
    if let Some(cap) = summary.capability.as_ref().filter(|c| c.median_a_m_s2.is_some()) {
        let top: Vec<String> = cap.limits.iter().take(2).map(|l| format!("{} ({} nodes)", l.cables, l.nodes)).collect();
        // Rigs of m ≠ 4 cables have no limit-code map to count.
        let limits = if top.is_empty() { String::new() } else { format!("; most common limits: {}", top.join("; ")) };
        let _ = writeln!(
            t,
            "capability a_max: median {} m/s² over the static workspace, largest {:.3} m/s² at ({:.2}, {:.2}, {:.2}){limits}",
            cap.median_a_m_s2.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into()),
            cap.max_a_m_s2,
            cap.max_at_m[0],
            cap.max_at_m[1],
            cap.max_at_m[2],
        );
    }
    if let Some(w) = &summary.winch {
        let torque = w.max_torque_nm.map(|q| format!(", {q:.1} N·m on a {} m drum", w.drum_radius_m.unwrap_or(0.0))).unwrap_or_default();
        let _ = writeln!(
            t,
            "winch sizing: {:.1} N at most{torque}, {}; median {:.1} N, 95th percentile {:.1} N ({}; {} nodes)",
            w.max_tension_n,
            if w.nodes_at_max > 1 {
                let limit = if s.robot.cable_max().iter().any(|t_max| (w.max_tension_n - t_max).abs() < 1e-3) { " (t_max, which bounds the workspace there)" } else { "" };
                format!("needed at {} nodes{limit}", w.nodes_at_max)
            } else {
                format!("at ({:.2}, {:.2}, {:.2})", w.max_at_m[0], w.max_at_m[1], w.max_at_m[2])
            },
            w.median_tension_n,
            w.p95_tension_n,
            w.load_cases,
            w.nodes
        );
        if let (Some(v), Some(p)) = (w.platform_speed_m_s, w.max_power_w) {
            let drum = w.max_drum_speed_rpm.map(|r| format!(", the drum turning at up to {r:.0} rpm")).unwrap_or_default();
            let _ = writeln!(
                t,
                "  at a platform speed of {v} m/s: cables reel at up to {v} m/s (moving along a cable), a winch needs up to {p:.0} W at the largest tension{drum}"
            );
        }
        if s.robot.safety_factor != 1.0 {
            let _ = writeln!(
                t,
                "  with safety factor {}: winches rated {:.1} N at least ({} N configured)",
                s.robot.safety_factor,
                w.max_tension_n * s.robot.safety_factor,
                cablespace::geometry::per_cable(&s.robot.cable_rating())
            );
        }
    }
    let _ = writeln!(
        t,
        "evaluated in {:.3} s ({:.3e} grid points/s, 7 load cases each{})",
        summary.elapsed_s,
        summary.points_per_second,
        if c.isotropic.is_some() || c.set.is_some() || summary.capability.is_some() || summary.winch.is_some() {
            ", with the maps asked for"
        } else {
            ""
        }
    );
    t
}

pub(super) fn footprint_text(f: &cablespace::report::FootprintFindings, table1: bool) -> String {
    let o = |v: Option<f64>| v.map(|v| format!("{v:.2}")).unwrap_or_else(|| "n/a".into());
    if !f.rows.is_empty() && f.rows.iter().all(|r| r.dynamic.nodes == 0) {
        return format!("ground footprint, dynamic: empty at all {} mast heights of the sweep\n", f.rows.len());
    }
    if !table1 {
        // The paper's questions (sides at H = 4 and 15 m) are about its rig.
        let full: Vec<f64> = f.rows.iter().filter(|r| r.dynamic.bbox_fill.is_some_and(|v| v >= 0.99)).map(|r| r.h_m).collect();
        let n = f.rows.len();
        // The top of the sweep is the rig's own mast height by default.
        let top = f.rows.iter().max_by(|a, b| a.h_m.total_cmp(&b.h_m)).map_or(String::new(), |r| {
            let side = r.dynamic.side_m.map_or("no side along the median".to_string(), |s| format!("side {s:.2} m along the median"));
            format!("at the top of the sweep, H = {:.2} m: {:.1} m², {side}; ", r.h_m, r.dynamic.area_m2)
        });
        return match (f.rectangular_from_m, full.first(), full.last()) {
            (Some(h), _, _) => format!("ground footprint, dynamic: {top}area/bounding box ≥ 0.99 from H = {h:.2} m up ({} of {n} heights)\n", full.len()),
            (None, Some(lo), Some(hi)) => format!(
                "ground footprint, dynamic: {top}area/bounding box ≥ 0.99 at {} of {n} heights, between H = {lo:.2} and {hi:.2} m, but not at the top of the sweep\n",
                full.len()
            ),
            _ => format!("ground footprint, dynamic: {top}area/bounding box below 0.99 at all {n} heights of the sweep\n"),
        };
    }
    let paper = |s: &str| format!(" (paper: {s})");
    format!(
        "ground footprint, dynamic: side {} m at H = 4 m{}, {} m at H = 15 m{}; area change 4 → 15 m: {} %{}; area/bounding box ≥ 0.99 from H = {} m up{}\n",
        o(f.side_at_4_m),
        paper("48 m"),
        o(f.side_at_15_m),
        paper("45 m"),
        o(f.area_change_4_to_15_percent),
        paper("about −12 %"),
        o(f.rectangular_from_m),
        paper("a rectangle for H > 4 m, concave edges below")
    )
}

/// One line per working height: the dynamic section's area, extent, largest
/// rectangle and the pitch it covers.
pub(super) fn coverage_text(f: &cablespace::report::CoverageFindings) -> String {
    if !f.rows.is_empty() && f.rows.iter().all(|r| r.dynamic.area_m2 == 0.0) {
        let z: Vec<String> = f.rows.iter().map(|r| format!("{}", r.z_m)).collect();
        return format!("coverage at working heights: no dynamic workspace at z = {} m\n", z.join(", "));
    }
    let mut t = String::from("coverage at working heights (dynamic workspace; cells of s × s, edges ±s/2):\n");
    for r in &f.rows {
        let d = &r.dynamic;
        let _ = write!(t, "  z = {} m: {:.1} m²", r.z_m, d.area_m2);
        match (d.x_extent_m, d.y_extent_m, d.largest_rectangle) {
            (Some(x), Some(y), Some(rect)) => {
                let _ = write!(
                    t,
                    ", x {:.2} … {:.2} m, y {:.2} … {:.2} m; largest rectangle {:.2} × {:.2} m at x {:.2} … {:.2}, y {:.2} … {:.2}",
                    x[0], x[1], y[0], y[1], rect.width(), rect.depth(), rect.x_m[0], rect.x_m[1], rect.y_m[0], rect.y_m[1]
                );
            }
            _ => t.push_str(", no dynamic workspace at this height"),
        }
        if let (Some(p), Some(missing)) = (d.pitch_covered_percent, d.pitch_uncovered_m2) {
            // Rounded down, so that a gap never reads as 100 %.
            let _ = write!(t, "; pitch {} % covered ({missing:.1} m² outside)", (p * 100.0).floor() / 100.0);
        }
        t.push('\n');
    }
    if let Some(p) = f.pitch {
        let _ = writeln!(t, "  pitch: {} × {} m at x {} … {}, y {} … {}", p.width(), p.depth(), p.x_m[0], p.x_m[1], p.y_m[0], p.y_m[1]);
    }
    t
}

pub(super) fn acceleration_maps_text(b: &cablespace::report::AccelerationFindings) -> String {
    if b.six_axis_nodes == 0 {
        // No dynamic workspace (said with the volume): nothing to compare.
        return format!("wrote {}\n", b.files.join(", "));
    }
    let ratio = b.isotropic_six_axis_ratio.map(|r| format!("{:.2} %", 100.0 * r)).unwrap_or_else(|| "-".into());
    let most = b.six_axis_only_by_height.iter().map(|(_, n)| *n).max().unwrap_or(0);
    let mut t = format!(
        "isotropic vs six-axis (a = {} m/s²): {} of {} six-axis nodes fail some other direction ({:.1} m³; isotropic / six-axis {ratio}); \
         the layer with the most is z = {} m ({most} nodes); {} isotropic nodes outside the six-axis workspace\n",
        b.acceleration_m_s2, b.six_axis_only_nodes, b.six_axis_nodes, b.six_axis_only_m3, b.difference_plane_z_m, b.isotropic_outside_six_axis_nodes
    );
    t.push_str(&format!("wrote {}\n", b.files.join(", ")));
    t
}

pub(super) fn findings_text(f: &cablespace::report::Findings, table1: bool) -> String {
    let mut t = String::new();
    let ts = &f.top_surface;
    if !ts.max_top_m.is_finite() {
        // No dynamic workspace (said with the volume): no top surface and
        // no transversal through it.
        if let Some(fp) = &f.footprint {
            t.push_str(&footprint_text(fp, table1));
        }
        let _ = writeln!(t, "rasters: {}", f.rasters);
        return t;
    }
    let _ = writeln!(
        t,
        "top surface (dynamic): centre {}, highest {:.2} m at ({}, {}){}",
        ts.centre_top_m.map(|v| format!("{v:.2} m")).unwrap_or_else(|| "outside the workspace".into()),
        ts.max_top_m,
        ts.max_top_at_m[0],
        ts.max_top_at_m[1],
        // The symmetry question is a symmetric rig's (the mirrors x → −x and
        // y → −y, and x ↔ y on a square grid).
        ts.max_asymmetry_m
            .map(|a| {
                let a = if a == 0.0 || a >= 0.01 { format!("{a:.2}") } else { format!("{a:.2e}") };
                format!(", largest change under the rig's mirror symmetries {a} m")
            })
            .unwrap_or_default()
    );
    for tr in &f.transversals {
        let cases: Vec<String> = tr.binding_cases.iter().map(|(c, n)| format!("{c} at {n}")).collect();
        let fd = tr.finding;
        let _ = writeln!(
            t,
            "{} transversal: {} points, capped by {}; a cable at t_max at {} points, the shortest one at {} of them",
            tr.line.label(),
            fd.points,
            cases.join(", "),
            fd.at_t_max,
            fd.shortest_at_t_max
        );
    }
    if let Some(fp) = &f.footprint {
        t.push_str(&footprint_text(fp, table1));
    }
    let _ = writeln!(t, "rasters: {}", f.rasters);
    t
}
