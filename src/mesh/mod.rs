//! 3-D models of the workspaces: the boundary surface of the static,
//! dynamic and isotropic workspaces as glTF binary (the surface with the
//! masts, pulleys and ground) and binary STL (the surface alone), in metres
//! in the rig's coordinates, with `models.json` describing them.
//!
//! The surface is extracted from a continuous field, the capacity margin of
//! the workspace's load cases, whose sign is forced to the bitmask's at
//! every node, so it separates exactly the nodes the volume counts
//! ([`extract`]). The field is padded one node outside the grid, which puts
//! the surface half a spacing beyond the outer nodes where the workspace
//! meets the grid's faces: the boundary of the cells of side s centred on
//! the nodes that the voxel volume (count × s³) counts.

use glam::DVec3;
use serde::Serialize;

use crate::config::Scenario;
use crate::error::Result;
use crate::load::{ISOTROPIC_BIT, STATIC_BIT, in_dynamic};
use crate::output::OutputDir;
use crate::physics::pose::PoseEvaluator;
use crate::volume::WorkspaceVolume;

pub mod extract;
pub mod glb;
pub mod stl;

use extract::{SignedField, Surface, padded_len, triangle_count};

/// The most triangles one workspace's surface may have: above it the
/// surface is extracted on every k-th node (k the smallest stride that
/// fits), so that a fine grid's model stays a file a viewer opens (about
/// 12 MB of glTF, 25 MB of STL at the cap).
pub const MAX_TRIANGLES: u64 = 500_000;

/// The rotation of the glTF root node, (x, y, z, w): −90° about x, taking
/// the rig's z-up data to glTF's y-up frame, (x, y, z) → (x, z, −y).
pub const Z_UP_TO_Y_UP: [f32; 4] = [-std::f32::consts::FRAC_1_SQRT_2, 0.0, 0.0, std::f32::consts::FRAC_1_SQRT_2];

/// A workspace with a model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Workspace {
    Static,
    Dynamic,
    Isotropic,
}

impl Workspace {
    pub const ALL: [Workspace; 3] = [Workspace::Static, Workspace::Dynamic, Workspace::Isotropic];

    pub fn name(self) -> &'static str {
        match self {
            Workspace::Static => "static",
            Workspace::Dynamic => "dynamic",
            Workspace::Isotropic => "isotropic",
        }
    }

    /// Whether a node's bitmask is in this workspace.
    pub fn contains(self, mask: u8) -> bool {
        match self {
            Workspace::Static => mask & STATIC_BIT != 0,
            Workspace::Dynamic => in_dynamic(mask),
            Workspace::Isotropic => mask & ISOTROPIC_BIT != 0,
        }
    }

    /// The surface's colour in the glTF file (linear RGBA): the hues of
    /// the section figures' static (blue), dynamic (orange) and isotropic
    /// (green) workspaces.
    pub fn colour(self) -> [f32; 4] {
        match self {
            Workspace::Static => [0.10, 0.30, 0.65, 1.0],
            Workspace::Dynamic => [0.90, 0.35, 0.05, 1.0],
            Workspace::Isotropic => [0.10, 0.55, 0.15, 1.0],
        }
    }

    /// The continuous field whose zero level is this workspace's boundary,
    /// N, positive inside: the static case's capacity margin; the least of
    /// the seven cases' margins (a node of the dynamic workspace holds the
    /// static case and all six inertial ones); the static margin less m·a
    /// (isotropic: a_max ≥ a). −∞ where J is degenerate.
    fn margin(self, eval: &PoseEvaluator, x: DVec3) -> f64 {
        let m = eval.margins_at(x);
        match self {
            Workspace::Static => m[0],
            Workspace::Dynamic => m.iter().fold(f64::INFINITY, |a, &b| a.min(b)),
            Workspace::Isotropic => m[0] - eval.inertial,
        }
    }

    fn field(self, straight: bool) -> String {
        if !straight {
            return "the bitmask, ±1 at the nodes (heavy cables have no capacity margin): the surface crosses each edge at its midpoint".into();
        }
        match self {
            Workspace::Static => "capacity margin of the static load case, N",
            Workspace::Dynamic => "capacity margin, N: the least over the static and the six inertial load cases",
            Workspace::Isotropic => "capacity margin of the static load case less m·a, N (a_max − a, times m)",
        }
        .to_string()
        + ", its sign forced to the bitmask's at every node"
    }
}

/// `models.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Models {
    pub units: &'static str,
    /// How the coordinates are laid out in each file.
    pub frame: &'static str,
    pub max_triangles: u64,
    pub workspaces: Vec<Model>,
    pub rig: RigModel,
}

/// One workspace's model.
#[derive(Debug, Clone, Serialize)]
pub struct Model {
    pub name: &'static str,
    pub glb: String,
    pub stl: String,
    /// The field the surface was extracted from.
    pub field: String,
    /// Nodes of the workspace in the bitmask.
    pub nodes: u64,
    /// nodes × spacing³.
    pub voxel_volume_m3: f64,
    /// The volume the surface encloses.
    pub enclosed_volume_m3: f64,
    /// enclosed / voxel − 1.
    pub volume_difference: Option<f64>,
    pub vertices: usize,
    pub triangles: usize,
    /// The surface's bounding box (absent when the workspace is empty).
    pub bounds_m: Option<Bounds>,
    /// Extracted on every `stride`-th node along each axis (1: every node).
    pub stride: usize,
    /// stride × the grid's spacing.
    pub extraction_spacing_m: f64,
    /// Nodes where the field's sign disagreed with the bitmask's.
    pub sign_forced_nodes: u64,
    /// Nodes where the field is undefined (rank J < 3).
    pub undefined_nodes: u64,
    /// Vertices duplicated where two sheets met in one cell.
    pub split_vertices: usize,
    /// Every edge of the mesh belongs to exactly two triangles, running
    /// opposite ways along it (closed and consistently wound).
    pub closed: bool,
}

/// The surface's bounding box, m.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Bounds {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

/// The rig in the glTF files.
#[derive(Debug, Clone, Serialize)]
pub struct RigModel {
    pub pulleys_m: Vec<[f64; 3]>,
    /// Side of the masts' square section, m.
    pub mast_width_m: f64,
    /// Radius of the pulleys' spheres, m.
    pub pulley_radius_m: f64,
    /// The ground plane's height and extent, m.
    pub ground_z_m: f64,
    pub ground_m: [[f64; 2]; 2],
}

impl Models {
    /// One line per workspace for the run's summary.
    pub fn describe(&self) -> String {
        let mut text = String::from("3-D models (glb, stl; enclosed volume against nodes × s³):\n");
        for m in &self.workspaces {
            let stride = if m.stride > 1 { format!(" (stride {0}: one node in {0} along each axis)", m.stride) } else { String::new() };
            let difference = m.volume_difference.map_or(String::new(), |d| format!(" ({:+.2} %)", 100.0 * d));
            text.push_str(&format!(
                "  {}: {} triangles{stride}, {:.1} m³ against {:.1} m³{difference}\n",
                m.name, m.triangles, m.enclosed_volume_m3, m.voxel_volume_m3
            ));
        }
        text.push_str("wrote static.glb, dynamic.glb, static.stl, dynamic.stl");
        if self.workspaces.iter().any(|m| m.name == "isotropic") {
            text.push_str(", isotropic.glb, isotropic.stl");
        }
        text.push_str(", models.json\n");
        text
    }
}

/// Stage `{static,dynamic,isotropic}.{glb,stl}` and `models.json` in `out`
/// for the volume of `scenario` (the isotropic one when `isotropic`, i.e.
/// when bit 7 was computed).
pub fn write_models(scenario: &Scenario, volume: &WorkspaceVolume, isotropic: bool, out: &OutputDir) -> Result<Models> {
    let rig = glb::Rig::new(&scenario.robot.pulleys, &volume.grid);
    let workspaces = Workspace::ALL.into_iter().filter(|w| *w != Workspace::Isotropic || isotropic);
    if !isotropic {
        // No isotropic workspace this time: an earlier run's model goes.
        out.remove("isotropic.glb");
        out.remove("isotropic.stl");
    }
    let mut models = Vec::new();
    for workspace in workspaces {
        let (model, surface) = model(scenario, volume, workspace)?;
        out.write_with(&model.glb, |w| glb::write(w, workspace, &surface, &rig))?;
        out.write_with(&model.stl, |w| stl::write(w, &surface))?;
        models.push(model);
    }
    let models = Models {
        units: "m",
        frame: "the rig's coordinates, z up, in both files; in the .glb the vertex data are in these coordinates and the root node `rig` rotates them −90° about x into glTF's y-up frame: (x, y, z) → (x, z, −y)",
        max_triangles: MAX_TRIANGLES,
        workspaces: models,
        rig: rig.model(),
    };
    out.write_json("models.json", &models)?;
    Ok(models)
}

/// The smallest stride k (every k-th node along each axis, from the first)
/// at which the surface of the grid's nodes `inside` has at most
/// `max_triangles` triangles.
pub fn stride_for(nodes: [usize; 3], inside: &(dyn Fn([usize; 3]) -> bool + Sync), max_triangles: u64) -> usize {
    let lattice = |k: usize| nodes.map(|n| (n - 1) / k + 1);
    let mut stride = 1;
    loop {
        let at = |p: [usize; 3]| inside(p.map(|c| c * stride));
        let fits = triangle_count(lattice(stride), &at) <= max_triangles && padded_len(lattice(stride)) < u32::MAX as u64;
        if fits || lattice(stride).iter().all(|&n| n == 1) {
            return stride;
        }
        stride += 1;
    }
}

/// One workspace's surface and its description.
fn model(scenario: &Scenario, volume: &WorkspaceVolume, workspace: Workspace) -> Result<(Model, Surface)> {
    let grid = volume.grid;
    let contains = |p: [usize; 3]| workspace.contains(volume.get(p[0], p[1], p[2]));
    let nodes = volume.data.iter().filter(|m| workspace.contains(**m)).count() as u64;
    let stride = stride_for([grid.nx, grid.ny, grid.nz], &contains, MAX_TRIANGLES);
    let lattice = |k: usize| [grid.nx, grid.ny, grid.nz].map(|n| (n - 1) / k + 1);
    let straight = !scenario.robot.model().is_heavy();
    let eval = PoseEvaluator::new(&scenario.robot, &scenario.motion);
    let inside = |p: [usize; 3]| contains(p.map(|c| c * stride));
    let margin = |p: [usize; 3]| workspace.margin(&eval, grid.node(p[0] * stride, p[1] * stride, p[2] * stride));
    let field = SignedField::new(lattice(stride), &inside, straight.then_some(&margin as &(dyn Fn([usize; 3]) -> f64 + Sync)))?;
    let spacing = grid.spacing * stride as f64;
    let surface = field.surface(grid.origin, spacing)?;
    let voxel = nodes as f64 * grid.spacing.powi(3);
    let enclosed = enclosed_volume(&surface);
    let name = workspace.name();
    let model = Model {
        name,
        glb: format!("{name}.glb"),
        stl: format!("{name}.stl"),
        field: workspace.field(straight),
        nodes,
        voxel_volume_m3: voxel,
        enclosed_volume_m3: enclosed,
        volume_difference: (voxel > 0.0).then(|| enclosed / voxel - 1.0),
        vertices: surface.positions.len(),
        triangles: surface.indices.len() / 3,
        bounds_m: bounds(&surface),
        stride,
        extraction_spacing_m: spacing,
        sign_forced_nodes: field.sign_forced,
        undefined_nodes: field.undefined,
        split_vertices: surface.split_vertices,
        closed: is_closed(&surface),
    };
    Ok((model, surface))
}

/// The volume a closed, outward-wound mesh encloses, m³: the sum of the
/// signed tetrahedra from a point (the bounding box's centre, for
/// precision) to each triangle.
pub fn enclosed_volume(surface: &Surface) -> f64 {
    let Some(b) = bounds(surface) else { return 0.0 };
    let centre = (DVec3::from(b.min) + DVec3::from(b.max)) / 2.0;
    let p = |v: u32| DVec3::from(surface.positions[v as usize].map(f64::from)) - centre;
    surface.indices.chunks_exact(3).map(|t| p(t[0]).dot(p(t[1]).cross(p(t[2])))).sum::<f64>() / 6.0
}

fn bounds(surface: &Surface) -> Option<Bounds> {
    let first = surface.positions.first()?.map(f64::from);
    let (mut min, mut max) = (first, first);
    for p in &surface.positions {
        for d in 0..3 {
            min[d] = min[d].min(f64::from(p[d]));
            max[d] = max[d].max(f64::from(p[d]));
        }
    }
    Some(Bounds { min, max })
}

/// Every edge in exactly two triangles, once each way.
pub fn is_closed(surface: &Surface) -> bool {
    let mut edges: Vec<(u32, u32)> = surface.indices.chunks_exact(3).flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]).collect();
    edges.sort_unstable();
    let directed_once = edges.windows(2).all(|w| w[0] != w[1]);
    directed_once && edges.iter().all(|&(a, b)| edges.binary_search(&(b, a)).is_ok())
}
