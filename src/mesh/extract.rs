//! The boundary surface of a set of grid nodes: a signed field on the
//! nodes (negative inside, its sign the set's, its magnitude a continuous
//! field's where there is one), padded one node outside the lattice, and
//! its zero level set by surface nets (`fast-surface-nets`), made manifold
//! where the nodes meet only diagonally.

use fast_surface_nets::ndshape::RuntimeShape;
use fast_surface_nets::{SurfaceNetsBuffer, surface_nets};
use glam::DVec3;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::volume::{allocate_zeroed, check_memory_for};

/// Lattice nodes before and after the nodes on each axis: one before, two
/// after (surface nets make no faces in the last layer of cells, so the
/// outermost node's cell needs one more layer beyond it).
const PAD_BEFORE: usize = 1;
const PAD_AFTER: usize = 2;

/// How far (as a fraction) each copy of a split vertex moves toward the
/// centre of its own sheet, so that the sheets stay apart in files that
/// store positions only (STL) and in readers that merge equal positions.
const SPLIT_SHIFT: f64 = 0.25;

/// A node lattice's signed field, padded: negative inside, never zero.
#[derive(Debug, Clone)]
pub struct SignedField {
    /// Nodes of the lattice itself, (x, y, z).
    pub nodes: [usize; 3],
    /// The padded lattice, x fastest; lattice node (i, j, k) is padded node
    /// (i + 1, j + 1, k + 1).
    pub values: Vec<f32>,
    /// Nodes where the continuous field's sign disagreed with the set's
    /// (the set wins; the magnitude is kept).
    pub sign_forced: u64,
    /// Nodes where the continuous field was not finite (a degenerate pose):
    /// their magnitude is the largest of their finite neighbours'.
    pub undefined: u64,
}

/// A triangle mesh: positions, unit vertex normals, counter-clockwise
/// triangles seen from outside.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Surface {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub indices: Vec<u32>,
    /// Vertices duplicated where two sheets of the surface met in one cell.
    pub split_vertices: usize,
}

fn padded_dims(nodes: [usize; 3]) -> [usize; 3] {
    nodes.map(|n| n + PAD_BEFORE + PAD_AFTER)
}

/// Nodes of the padded lattice of a lattice of `nodes`, saturating.
pub fn padded_len(nodes: [usize; 3]) -> u64 {
    padded_dims(nodes).iter().fold(1u64, |a, &n| a.saturating_mul(n as u64))
}

/// The number of triangles the surface of the nodes `inside` will have:
/// two per lattice edge (the pads' included) from a node inside to one
/// outside, as surface nets make one quad per such edge.
pub fn triangle_count(nodes: [usize; 3], inside: &(dyn Fn([usize; 3]) -> bool + Sync)) -> u64 {
    let [nx, ny, nz] = nodes;
    let crossings: u64 = (0..nz)
        .into_par_iter()
        .map(|k| {
            let mut n = 0u64;
            for j in 0..ny {
                for i in 0..nx {
                    if !inside([i, j, k]) {
                        continue;
                    }
                    let out = |d: usize, up: bool| {
                        let mut p = [i, j, k];
                        if up {
                            p[d] += 1;
                            p[d] >= nodes[d] || !inside(p)
                        } else {
                            p[d] == 0 || {
                                p[d] -= 1;
                                !inside(p)
                            }
                        }
                    };
                    n += (0..3).map(|d| out(d, false) as u64 + out(d, true) as u64).sum::<u64>();
                }
            }
            n
        })
        .sum();
    2 * crossings
}

impl SignedField {
    /// The field of the nodes `inside` of a lattice of `nodes`, with its
    /// magnitude from `margin` (positive inside; non-finite where undefined)
    /// or, without one, ±1 (the surface then crosses every edge at its
    /// midpoint). The sign is always `inside`'s. Pads mirror the
    /// magnitude of the node they face, so the surface crosses the edge from
    /// an outer node inside to its pad half a spacing out.
    pub fn new(nodes: [usize; 3], inside: &(dyn Fn([usize; 3]) -> bool + Sync), margin: Option<&(dyn Fn([usize; 3]) -> f64 + Sync)>) -> Result<SignedField> {
        let [px, py, pz] = padded_dims(nodes);
        let mut values = allocate_zeroed::<f32>(px * py * pz)?;
        let layer = px * py;
        // Interior: the sign of `inside`, the field's magnitude (NaN with
        // that sign where the field is not finite, fixed below).
        let (forced, undefined) = values
            .par_chunks_mut(layer)
            .enumerate()
            .filter(|(z, _)| (PAD_BEFORE..PAD_BEFORE + nodes[2]).contains(z))
            .map(|(z, slab)| {
                let (mut forced, mut undefined) = (0u64, 0u64);
                for j in 0..nodes[1] {
                    for i in 0..nodes[0] {
                        let node = [i, j, z - PAD_BEFORE];
                        let is_in = inside(node);
                        let raw = margin.map_or(1.0, |m| m(node));
                        let magnitude = if raw.is_finite() {
                            forced += ((raw >= 0.0) != is_in && margin.is_some()) as u64;
                            raw.abs() as f32
                        } else {
                            undefined += 1;
                            f32::NAN
                        };
                        slab[(j + PAD_BEFORE) * px + i + PAD_BEFORE] = if is_in { -magnitude } else { magnitude };
                    }
                }
                (forced, undefined)
            })
            .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
        let index = |[i, j, k]: [usize; 3]| (k + PAD_BEFORE) * layer + (j + PAD_BEFORE) * px + i + PAD_BEFORE;
        // Undefined nodes: the largest finite neighbouring magnitude, so that
        // the surface next to them sits at most half way to them.
        if undefined > 0 {
            let mut fixes = Vec::new();
            for k in 0..nodes[2] {
                for j in 0..nodes[1] {
                    for i in 0..nodes[0] {
                        let at = index([i, j, k]);
                        if !values[at].is_nan() {
                            continue;
                        }
                        let mut largest = 0f32;
                        for d in 0..3 {
                            for up in [false, true] {
                                let mut p = [i, j, k];
                                if up && p[d] + 1 < nodes[d] {
                                    p[d] += 1;
                                } else if !up && p[d] > 0 {
                                    p[d] -= 1;
                                } else {
                                    continue;
                                }
                                let v = values[index(p)];
                                if v.is_finite() {
                                    largest = largest.max(v.abs());
                                }
                            }
                        }
                        fixes.push((at, largest.copysign(values[at])));
                    }
                }
            }
            for (at, v) in fixes {
                values[at] = v;
            }
        }
        // No zeros (a zero would put the surface on a node, where it
        // belongs to no side): magnitudes at least a millionth of the largest.
        let largest = values.iter().filter(|v| v.is_finite()).fold(0f32, |a, v| a.max(v.abs()));
        let floor = if largest > 0.0 { largest * 1e-6 } else { 1.0 };
        for k in 0..nodes[2] {
            for j in 0..nodes[1] {
                let row = index([0, j, k]);
                for v in &mut values[row..row + nodes[0]] {
                    if !(v.abs() >= floor) {
                        *v = floor.copysign(*v);
                    }
                }
            }
        }
        // Pads: outside, with the magnitude of the nearest lattice node.
        for z in 0..pz {
            for y in 0..py {
                for x in 0..px {
                    let p = [x, y, z];
                    let pad = (0..3).any(|d| p[d] < PAD_BEFORE || p[d] >= PAD_BEFORE + nodes[d]);
                    if pad {
                        let near: [usize; 3] = std::array::from_fn(|d| p[d].clamp(PAD_BEFORE, PAD_BEFORE + nodes[d] - 1) - PAD_BEFORE);
                        values[(z * py + y) * px + x] = values[index(near)].abs();
                    }
                }
            }
        }
        Ok(SignedField { nodes, values, sign_forced: forced, undefined })
    }

    /// The zero level set, in metres: lattice node (i, j, k) is at
    /// `origin + (i, j, k)·spacing`.
    pub fn surface(&self, origin: DVec3, spacing: f64) -> Result<Surface> {
        let dims = padded_dims(self.nodes);
        if self.values.iter().all(|v| *v > 0.0) {
            return Ok(Surface::default());
        }
        let shape_dims = dims.map(|n| n as u32);
        if dims.iter().any(|&n| n > u32::MAX as usize) || self.values.len() >= u32::MAX as usize {
            return Err(Error::Internal(format!("a 3-D model's lattice of {} nodes is beyond 32-bit indices", self.values.len())));
        }
        // The crate's vertex map takes 4 bytes a node; its vertices and
        // triangles, their f64 copies and the manifold fix's edge list and
        // corner sets under 160 bytes a triangle.
        let triangles = triangle_count_of_values(&self.values, dims);
        check_memory_for(
            self.values.len(),
            (self.values.len() as u64) * 4 + triangles * 160,
            &format!("a 3-D model of {triangles} triangles"),
            "the models' lattice is the volume's grid, set by grid.spacing: use a coarser spacing or smaller bounds",
        )?;
        let shape = RuntimeShape::<u32, 3>::new(shape_dims);
        let mut buffer = SurfaceNetsBuffer::default();
        surface_nets(&self.values, &shape, [0; 3], shape_dims.map(|n| n - 1), &mut buffer);
        // In lattice units (padded node (x, y, z) at (x, y, z)) until the
        // mesh is manifold: a vertex's cell is then its floor.
        let mut positions: Vec<[f64; 3]> = buffer.positions.iter().map(|p| p.map(f64::from)).collect();
        let mut indices = std::mem::take(&mut buffer.indices);
        drop(buffer);
        let split_vertices = make_manifold(&mut positions, &mut indices, |a, b| self.joined_inside(a, b));
        for p in &mut positions {
            *p = std::array::from_fn(|d| origin[d] + (p[d] - PAD_BEFORE as f64) * spacing);
        }
        let normals = vertex_normals(&positions, &indices);
        Ok(Surface { positions: positions.iter().map(|p| p.map(|c| c as f32)).collect(), normals, indices, split_vertices })
    }

    /// Whether the inside nodes of the face between the cells holding the
    /// lattice points `a` and `b` (two diagonal nodes inside, two outside)
    /// are joined across it: the field's bilinear value at the face's centre,
    /// the mean of its corners, is inside.
    fn joined_inside(&self, a: [f64; 3], b: [f64; 3]) -> bool {
        let [px, py, _] = padded_dims(self.nodes);
        let (ca, cb) = (a.map(|c| c.floor() as usize), b.map(|c| c.floor() as usize));
        let Some(d) = (0..3).find(|&d| ca[d] != cb[d]) else { return true };
        let mut corner = ca;
        corner[d] = ca[d].max(cb[d]);
        let (e, f) = ((d + 1) % 3, (d + 2) % 3);
        let mut sum = 0f64;
        for (de, df) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let mut p = corner;
            p[e] += de;
            p[f] += df;
            sum += self.values.get((p[2] * py + p[1]) * px + p[0]).map_or(1.0, |v| f64::from(*v));
        }
        sum < 0.0
    }
}

/// [`triangle_count`] of a padded field: two per edge whose ends differ in
/// sign.
fn triangle_count_of_values(values: &[f32], [px, py, _]: [usize; 3]) -> u64 {
    let strides = [1, px, px * py];
    let mut n = 0u64;
    for (at, v) in values.iter().enumerate() {
        for s in strides {
            if let Some(w) = values.get(at + s) {
                n += ((*v < 0.0) != (*w < 0.0)) as u64;
            }
        }
    }
    2 * n
}

/// Area-weighted vertex normals of counter-clockwise triangles, unit length
/// (+z where a vertex's triangles cancel).
fn vertex_normals(positions: &[[f64; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut sum = vec![DVec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| DVec3::from(positions[t[k] as usize]));
        let n = (b - a).cross(c - a);
        for &v in t {
            sum[v as usize] += n;
        }
    }
    sum.iter().map(|n| n.try_normalize().unwrap_or(DVec3::Z).as_vec3().to_array()).collect()
}

/// Union-find over triangle corners, with path halving.
struct Corners(Vec<u32>);

impl Corners {
    fn find(&mut self, mut c: u32) -> u32 {
        while self.0[c as usize] != c {
            let parent = self.0[self.0[c as usize] as usize];
            self.0[c as usize] = parent;
            c = parent;
        }
        c
    }

    fn union(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            self.0[a.max(b) as usize] = a.min(b);
        }
    }
}

/// The corner of triangle `t` at vertex `v`.
fn corner(indices: &[u32], t: u32, v: u32) -> u32 {
    let k = (0..3).find(|&k| indices[3 * t as usize + k] == v).unwrap_or(0);
    3 * t + k as u32
}

/// Whether triangle `t` runs along the edge from `a` to `b` (rather than
/// from `b` to `a`).
fn runs(indices: &[u32], t: u32, a: u32, b: u32) -> bool {
    let tri = &indices[3 * t as usize..3 * t as usize + 3];
    (0..3).any(|k| tri[k] == a && tri[(k + 1) % 3] == b)
}

/// Make the mesh a 2-manifold: where the set's nodes meet only diagonally
/// across a cell face, surface nets give one vertex to two sheets, and the
/// edge between two such cells belongs to four triangles. Around each such
/// edge the triangles are paired by angle so that the inside nodes are
/// joined across the face or kept apart as `joined_inside(a, b)` says for
/// the edge's two vertices; then each vertex whose triangles form more than
/// one fan is split, one copy per fan, and each copy moved a little toward
/// its fan. Returns the number of copies added.
fn make_manifold(positions: &mut Vec<[f64; 3]>, indices: &mut [u32], joined_inside: impl Fn([f64; 3], [f64; 3]) -> bool) -> usize {
    let triangles = (indices.len() / 3) as u32;
    let mut edges: Vec<(u32, u32, u32)> = Vec::with_capacity(indices.len());
    for t in 0..triangles {
        for k in 0..3 {
            let (a, b) = (indices[3 * t as usize + k], indices[3 * t as usize + (k + 1) % 3]);
            edges.push((a.min(b), a.max(b), t));
        }
    }
    edges.sort_unstable();
    let mut corners = Corners((0..indices.len() as u32).collect());
    let pair = |corners: &mut Corners, a: u32, b: u32, t: u32, u: u32| {
        corners.union(corner(indices, t, a), corner(indices, u, a));
        corners.union(corner(indices, t, b), corner(indices, u, b));
    };
    for group in edges.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        let (a, b) = (group[0].0, group[0].1);
        let tris: Vec<u32> = group.iter().map(|e| e.2).collect();
        if tris.len() == 2 {
            pair(&mut corners, a, b, tris[0], tris[1]);
            continue;
        }
        let joined = joined_inside(positions[a as usize], positions[b as usize]);
        for (t, u) in pair_around_edge(positions, indices, a, b, &tris, joined) {
            pair(&mut corners, a, b, t, u);
        }
    }
    // One vertex per fan: the first fan met keeps the vertex, each other
    // fan gets a copy.
    let vertices = positions.len();
    let original = indices.to_vec();
    let mut first_fan = vec![u32::MAX; vertices];
    let mut copy_of_fan: std::collections::HashMap<u32, u32> = Default::default();
    let mut source: Vec<u32> = Vec::new();
    for c in 0..indices.len() {
        let v = original[c] as usize;
        let fan = corners.find(c as u32);
        if first_fan[v] == u32::MAX {
            first_fan[v] = fan;
        } else if first_fan[v] != fan {
            indices[c] = *copy_of_fan.entry(fan).or_insert_with(|| {
                source.push(v as u32);
                (vertices + source.len() - 1) as u32
            });
        }
    }
    if source.is_empty() {
        return 0;
    }
    let mut split = vec![false; vertices];
    for &v in &source {
        split[v as usize] = true;
    }
    // Each fan's vertex moves toward the mean of its triangles' centroids.
    let mut toward: std::collections::HashMap<u32, (DVec3, f64)> = Default::default();
    for (t, tri) in indices.chunks_exact(3).enumerate() {
        let centroid = (0..3).map(|k| DVec3::from(positions[original[3 * t + k] as usize])).sum::<DVec3>() / 3.0;
        for &id in tri {
            let v = if (id as usize) < vertices { id } else { source[id as usize - vertices] };
            if split[v as usize] {
                let e = toward.entry(id).or_insert((DVec3::ZERO, 0.0));
                e.0 += centroid;
                e.1 += 1.0;
            }
        }
    }
    let copies: Vec<[f64; 3]> = source.iter().map(|&v| positions[v as usize]).collect();
    positions.extend(copies);
    for (id, (sum, n)) in toward {
        let p = DVec3::from(positions[id as usize]);
        positions[id as usize] = (p + (sum / n - p) * SPLIT_SHIFT).to_array();
    }
    source.len()
}

/// Pair the triangles around the edge (a, b) (four, where two sheets meet),
/// sorted by the angle of their third vertex about the edge, each with a
/// neighbour: with the outside between the two triangles of a pair when
/// the inside is `joined` (each sheet then wraps an outside wedge), with the
/// inside between them otherwise, when that pairs opposite directions along
/// the edge; otherwise by direction alone.
fn pair_around_edge(positions: &[[f64; 3]], indices: &[u32], a: u32, b: u32, tris: &[u32], joined: bool) -> Vec<(u32, u32)> {
    let pa = DVec3::from(positions[a as usize]);
    let axis = (DVec3::from(positions[b as usize]) - pa).normalize_or_zero();
    let u = axis.any_orthonormal_vector();
    let w = axis.cross(u);
    let mut around: Vec<(f64, u32, bool, bool)> = tris
        .iter()
        .map(|&t| {
            let tri = &indices[3 * t as usize..3 * t as usize + 3];
            let third = tri.iter().copied().find(|&v| v != a && v != b).unwrap_or(a);
            let r = DVec3::from(positions[third as usize]) - pa;
            let angle = r.dot(w).atan2(r.dot(u));
            let [p0, p1, p2] = [0, 1, 2].map(|k| DVec3::from(positions[tri[k] as usize]));
            let normal = (p1 - p0).cross(p2 - p0);
            // Its outward normal faces the next triangle counter-clockwise.
            let faces_next = normal.dot(axis.cross(r)) > 0.0;
            (angle, t, runs(indices, t, a, b), faces_next)
        })
        .collect();
    around.sort_by(|x, y| x.0.total_cmp(&y.0));
    let n = around.len();
    // Pairs (i, i+1) from offset 0 or 1. Triangle 0's outward normal facing
    // triangle 1 puts the outside between them.
    let candidate = |offset: usize| -> Option<Vec<(u32, u32)>> {
        let pairs: Vec<(usize, usize)> = (0..n / 2).map(|p| ((offset + 2 * p) % n, (offset + 2 * p + 1) % n)).collect();
        pairs.iter().all(|&(i, j)| around[i].2 != around[j].2).then(|| pairs.iter().map(|&(i, j)| (around[i].1, around[j].1)).collect())
    };
    let outside_between = if around[0].3 { 0 } else { 1 };
    let offset = if joined { outside_between } else { 1 - outside_between };
    if n.is_multiple_of(2)
        && let Some(pairs) = candidate(offset).or_else(|| candidate(1 - offset))
    {
        return pairs;
    }
    let (forward, backward): (Vec<&(f64, u32, bool, bool)>, Vec<_>) = around.iter().partition(|x| x.2);
    forward.iter().zip(backward.iter()).map(|(f, r)| (f.1, r.1)).collect()
}
