//! The glTF binary file of a workspace: the surface, the four masts (from
//! the ground to each pulley), the pulleys and the ground plane, each its
//! own named node and mesh with its own material, under a root node `rig`
//! that turns the rig's z-up coordinates into glTF's y-up frame.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::{self, Write};

use glam::DVec3;
use gltf::json::{self, validation::Checked::Valid, validation::USize64};

use super::extract::Surface;
use super::{RigModel, Workspace, Z_UP_TO_Y_UP};
use crate::geometry::Grid;

/// One mesh of the scene (the surface's arrays borrowed, the rig's owned).
struct Part<'a> {
    name: String,
    material: u32,
    positions: Cow<'a, [[f32; 3]]>,
    normals: Cow<'a, [[f32; 3]]>,
    indices: Cow<'a, [u32]>,
}

/// Materials: the workspace (its colour), masts, pulleys, ground.
const MAST_COLOUR: [f32; 4] = [0.55, 0.55, 0.58, 1.0];
const PULLEY_COLOUR: [f32; 4] = [0.15, 0.15, 0.18, 1.0];
const GROUND_COLOUR: [f32; 4] = [0.62, 0.70, 0.55, 1.0];

/// The rig's parts, sized from its extent.
#[derive(Debug, Clone)]
pub struct Rig {
    pulleys: Vec<DVec3>,
    mast_width: f64,
    pulley_radius: f64,
    ground: [[f64; 2]; 2],
}

impl Rig {
    /// Masts 1/125 of the rig's larger side wide (0.4 m on Table 1's 50 m),
    /// pulleys of that radius, the ground under the pulleys and the grid
    /// with a tenth of that side around them.
    pub fn new(pulleys: &[DVec3], grid: &Grid) -> Rig {
        let top = grid.node(grid.nx - 1, grid.ny - 1, grid.nz - 1);
        let mut lo = [grid.origin.x, grid.origin.y];
        let mut hi = [top.x, top.y];
        for p in pulleys {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let side = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(grid.spacing);
        let margin = side / 10.0;
        Rig {
            pulleys: pulleys.to_vec(),
            mast_width: side / 125.0,
            pulley_radius: side / 125.0,
            ground: [[lo[0] - margin, lo[1] - margin], [hi[0] + margin, hi[1] + margin]],
        }
    }

    pub fn model(&self) -> RigModel {
        RigModel {
            pulleys_m: self.pulleys.iter().map(|p| p.to_array()).collect(),
            mast_width_m: self.mast_width,
            pulley_radius_m: self.pulley_radius,
            ground_z_m: 0.0,
            ground_m: self.ground,
        }
    }

    /// Masts (material 1), pulleys (2) and the ground (3). A pulley at or
    /// below the ground has no mast.
    fn parts(&self) -> Vec<Part<'static>> {
        let mut parts = Vec::new();
        let h = self.mast_width / 2.0;
        for (i, p) in self.pulleys.iter().enumerate() {
            if p.z > 0.0 {
                let (positions, normals, indices) = cuboid(DVec3::new(p.x - h, p.y - h, 0.0), DVec3::new(p.x + h, p.y + h, p.z));
                parts.push(Part { name: format!("mast {}", i + 1), material: 1, positions: positions.into(), normals: normals.into(), indices: indices.into() });
            }
        }
        for (i, p) in self.pulleys.iter().enumerate() {
            let (positions, normals, indices) = sphere(*p, self.pulley_radius);
            parts.push(Part { name: format!("pulley {}", i + 1), material: 2, positions: positions.into(), normals: normals.into(), indices: indices.into() });
        }
        let [[x0, y0], [x1, y1]] = self.ground.map(|c| c.map(|v| v as f32));
        parts.push(Part {
            name: "ground".into(),
            material: 3,
            positions: vec![[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]].into(),
            normals: vec![[0.0, 0.0, 1.0]; 4].into(),
            indices: vec![0, 1, 2, 0, 2, 3].into(),
        });
        parts
    }
}

/// An axis-aligned box: 24 vertices (flat faces), counter-clockwise seen
/// from outside.
fn cuboid(lo: DVec3, hi: DVec3) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>) {
    let (mut positions, mut normals, mut indices) = (Vec::new(), Vec::new(), Vec::new());
    for d in 0..3 {
        let (u, v) = ((d + 1) % 3, (d + 2) % 3);
        for upper in [false, true] {
            let mut normal = [0.0f32; 3];
            normal[d] = if upper { 1.0 } else { -1.0 };
            // (u, v) corners counter-clockwise about +e_d (u × v = e_d),
            // reversed for the lower face.
            let mut square = [(0, 0), (1, 0), (1, 1), (0, 1)];
            if !upper {
                square.reverse();
            }
            let base = positions.len() as u32;
            for (a, b) in square {
                let mut p = [0.0f32; 3];
                p[d] = if upper { hi[d] } else { lo[d] } as f32;
                p[u] = if a == 1 { hi[u] } else { lo[u] } as f32;
                p[v] = if b == 1 { hi[v] } else { lo[v] } as f32;
                positions.push(p);
                normals.push(normal);
            }
            indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    (positions, normals, indices)
}

/// A latitude-longitude sphere, counter-clockwise seen from outside.
fn sphere(centre: DVec3, radius: f64) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>) {
    const RINGS: u32 = 8;
    const SEGMENTS: u32 = 16;
    let (mut positions, mut normals, mut indices) = (Vec::new(), Vec::new(), Vec::new());
    for r in 0..=RINGS {
        let polar = std::f64::consts::PI * r as f64 / RINGS as f64;
        for s in 0..=SEGMENTS {
            let azimuth = std::f64::consts::TAU * s as f64 / SEGMENTS as f64;
            let n = DVec3::new(polar.sin() * azimuth.cos(), polar.sin() * azimuth.sin(), polar.cos());
            positions.push((centre + n * radius).as_vec3().to_array());
            normals.push(n.as_vec3().to_array());
        }
    }
    let row = SEGMENTS + 1;
    for r in 0..RINGS {
        for s in 0..SEGMENTS {
            let (a, b, c, d) = (r * row + s, (r + 1) * row + s, (r + 1) * row + s + 1, r * row + s + 1);
            // From the north pole (+z) down: a, b, c turns counter-clockwise
            // seen from outside.
            if r > 0 {
                indices.extend([a, b, d]);
            }
            if r + 1 < RINGS {
                indices.extend([d, b, c]);
            }
        }
    }
    (positions, normals, indices)
}

fn material(name: &str, colour: [f32; 4], double_sided: bool) -> json::Material {
    json::Material {
        name: Some(name.into()),
        double_sided,
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor(colour),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(0.8),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Appends parts' arrays to one binary buffer and describes them.
struct Builder {
    root: json::Root,
    bin: Vec<u8>,
}

impl Builder {
    fn view(&mut self, bytes: &[u8], target: json::buffer::Target) -> json::Index<json::buffer::View> {
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64(bytes.len() as u64),
            byte_offset: Some(USize64(offset as u64)),
            byte_stride: None,
            name: None,
            target: Some(Valid(target)),
            extensions: None,
            extras: Default::default(),
        })
    }

    fn accessor(&mut self, view: json::Index<json::buffer::View>, count: usize, component: json::accessor::ComponentType, kind: json::accessor::Type, bounds: Option<([f32; 3], [f32; 3])>) -> json::Index<json::Accessor> {
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64(count as u64),
            component_type: Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(kind),
            min: bounds.map(|b| json::Value::from(b.0.to_vec())),
            max: bounds.map(|b| json::Value::from(b.1.to_vec())),
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// A mesh and its node; returns the node.
    fn part(&mut self, part: &Part) -> json::Index<json::Node> {
        use json::accessor::{ComponentType, Type};
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in part.positions.iter() {
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let positions = self.view(bytemuck::cast_slice(&part.positions), json::buffer::Target::ArrayBuffer);
        let positions = self.accessor(positions, part.positions.len(), ComponentType::F32, Type::Vec3, Some((lo, hi)));
        let normals = self.view(bytemuck::cast_slice(&part.normals), json::buffer::Target::ArrayBuffer);
        let normals = self.accessor(normals, part.normals.len(), ComponentType::F32, Type::Vec3, None);
        let indices = self.view(bytemuck::cast_slice(&part.indices), json::buffer::Target::ElementArrayBuffer);
        let indices = self.accessor(indices, part.indices.len(), ComponentType::U32, Type::Scalar, None);
        let attributes = BTreeMap::from([(Valid(json::mesh::Semantic::Positions), positions), (Valid(json::mesh::Semantic::Normals), normals)]);
        let mesh = self.root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(part.name.clone()),
            primitives: vec![json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: Default::default(),
                indices: Some(indices),
                material: Some(json::Index::new(part.material)),
                mode: Valid(json::mesh::Mode::Triangles),
                targets: None,
            }],
            weights: None,
        });
        self.root.push(json::Node { mesh: Some(mesh), name: Some(part.name.clone()), ..Default::default() })
    }
}

/// Write the `.glb` of `workspace`'s surface with the rig.
pub fn write(w: &mut impl Write, workspace: Workspace, surface: &Surface, rig: &Rig) -> io::Result<()> {
    let name = format!("{} workspace", workspace.name());
    let mut builder = Builder { root: json::Root::default(), bin: Vec::new() };
    builder.root.asset = json::Asset { generator: Some("cablespace".into()), version: "2.0".into(), ..Default::default() };
    for (material_name, colour, double_sided) in [(name.as_str(), workspace.colour(), false), ("mast", MAST_COLOUR, false), ("pulley", PULLEY_COLOUR, false), ("ground", GROUND_COLOUR, true)] {
        builder.root.push(material(material_name, colour, double_sided));
    }
    let mut parts = Vec::new();
    // An empty workspace has no mesh (glTF accessors need a count ≥ 1).
    if !surface.indices.is_empty() {
        parts.push(Part { name, material: 0, positions: Cow::Borrowed(&surface.positions), normals: Cow::Borrowed(&surface.normals), indices: Cow::Borrowed(&surface.indices) });
    }
    parts.extend(rig.parts());
    let children: Vec<_> = parts.iter().map(|p| builder.part(p)).collect();
    let root = builder.root.push(json::Node {
        name: Some("rig".into()),
        rotation: Some(json::scene::UnitQuaternion(Z_UP_TO_Y_UP)),
        children: Some(children),
        ..Default::default()
    });
    let scene = builder.root.push(json::Scene { extensions: None, extras: Default::default(), name: Some("cablespace".into()), nodes: vec![root] });
    builder.root.scene = Some(scene);
    builder.root.push(json::Buffer { byte_length: USize64(builder.bin.len() as u64), name: None, uri: None, extensions: None, extras: Default::default() });
    let json = json::serialize::to_vec(&builder.root).map_err(io::Error::other)?;
    let glb = gltf::Glb { header: gltf::binary::Header { magic: *b"glTF", version: 2, length: 0 }, json: Cow::Owned(json), bin: Some(Cow::Owned(builder.bin)) };
    glb.to_writer(w).map_err(|e| match e {
        gltf::Error::Io(e) => e,
        other => io::Error::other(other.to_string()),
    })
}
