//! The binary STL file of a workspace's surface (triangles only; the
//! rig's coordinates, z up, metres).

use std::io::{self, Write};

use glam::DVec3;

use super::extract::Surface;

/// Write `surface` as binary STL, each facet's normal from its winding.
pub fn write(w: &mut impl Write, surface: &Surface) -> io::Result<()> {
    let vertex = |v: u32| stl_io::Vertex::new(surface.positions[v as usize]);
    let triangles = surface.indices.chunks_exact(3).map(|t| {
        let [a, b, c] = [t[0], t[1], t[2]].map(|v| DVec3::from(surface.positions[v as usize].map(f64::from)));
        let normal = (b - a).cross(c - a).normalize_or_zero().as_vec3().to_array();
        stl_io::Triangle { normal: stl_io::Normal::new(normal), vertices: [vertex(t[0]), vertex(t[1]), vertex(t[2])] }
    });
    stl_io::write_stl(w, triangles)
}
