//! A perspective view of the dynamic workspace (paper Fig. 3a): the bitmask
//! volume ray-marched voxel by voxel (Amanatides–Woo traversal), shaded by
//! face and coloured by height, with the masts, the pulleys and the ground.
//! `shaders/view.wgsl` renders it on the GPU; [`view_cpu`] is its CPU twin
//! (the same f32 operations in the same order).

use bytemuck::{Pod, Zeroable};
use glam::{DVec3, Vec3};

use super::colorize::pack;
use super::figure::Overlay;
use super::{BACKGROUND, Colormap, Raster};
use crate::config::Scenario;
use crate::load::DYNAMIC_WORKSPACE;
use crate::volume::WorkspaceVolume;

/// The WGSL `Params` of view.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct ViewParams {
    /// Camera position (xyz), tan of half the vertical field of view (w).
    pub eye: [f32; 4],
    /// Unit view direction (xyz), width / height (w).
    pub forward: [f32; 4],
    /// Unit right and up vectors of the image plane.
    pub right: [f32; 4],
    pub up: [f32; 4],
    /// Centre of voxel (0, 0, 0) (xyz), voxel size (w), m.
    pub origin: [f32; 4],
    /// Direction toward the light (xyz, unit).
    pub light: [f32; 4],
    /// Pulley exit points (xyz), m: the first `pulley_count`.
    pub pulleys: [[f32; 4]; crate::physics::many_cables::MAX_CABLES],
    pub nx: u32,
    pub ny: u32,
    pub nz: u32,
    pub width: u32,
    pub height: u32,
    pub lut_len: u32,
    /// Radius of the masts and of the pulley spheres, m.
    pub mast_radius: f32,
    pub pulley_radius: f32,
    /// Height mapped to the top of the colour map, m.
    pub z_color_max: f32,
    /// Half-extent of the ground drawn around the rig, m.
    pub ground_margin: f32,
    /// How many of `pulleys` the rig has.
    pub pulley_count: u32,
    pub _pad: u32,
}

const _: () = assert!(std::mem::size_of::<ViewParams>().is_multiple_of(16));

pub const MAST: [u8; 4] = [120, 120, 130, 255];
pub const PULLEY: [u8; 4] = [205, 40, 40, 255];
pub const GROUND: [u8; 4] = [226, 226, 222, 255];
pub const GROUND_LINE: [u8; 4] = [196, 196, 190, 255];
/// Ground grid line spacing, m.
pub const GROUND_GRID_M: f32 = 5.0;

impl ViewParams {
    /// A view of the scenario's rig from above one corner (azimuth −60°,
    /// elevation 28°), the whole pulley box in frame.
    pub fn new(s: &Scenario, width: u32, height: u32, lut_len: usize) -> Self {
        let (lo, hi) = s.robot.pulley_bounds();
        let lo = lo.min(s.grid.origin);
        let hi = hi.max(s.grid.node(s.grid.nx - 1, s.grid.ny - 1, s.grid.nz - 1));
        let centre = DVec3::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0, hi.z * 0.3);
        let radius = (hi - lo).length() / 2.0;
        let (azimuth, elevation) = ((-60f64).to_radians(), 28f64.to_radians());
        let toward_eye = DVec3::new(azimuth.cos() * elevation.cos(), azimuth.sin() * elevation.cos(), elevation.sin());
        let half_fov = 17.5f64.to_radians();
        let eye = centre + toward_eye * (radius / half_fov.sin()) * 1.02;
        let forward = (centre - eye).normalize();
        let right = forward.cross(DVec3::Z).normalize();
        let up = right.cross(forward);
        let light = DVec3::new(-0.35, -0.55, 0.76).normalize();
        let v4 = |v: DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
        let extent = (hi - lo).max_element();
        ViewParams {
            eye: v4(eye, half_fov.tan()),
            forward: v4(forward, width as f64 / height as f64),
            right: v4(right, 0.0),
            up: v4(up, 0.0),
            origin: v4(s.grid.origin, s.grid.spacing),
            light: v4(light, 0.0),
            pulleys: std::array::from_fn(|i| s.robot.pulleys.get(i).map_or([0.0; 4], |b| v4(*b, 0.0))),
            pulley_count: s.robot.pulleys.len() as u32,
            nx: s.grid.nx as u32,
            ny: s.grid.ny as u32,
            nz: s.grid.nz as u32,
            width,
            height,
            lut_len: lut_len as u32,
            mast_radius: (extent * 0.004) as f32,
            pulley_radius: (extent * 0.01) as f32,
            z_color_max: hi.z as f32,
            ground_margin: (extent * 0.08) as f32,
            _pad: 0,
        }
    }
}

fn d3(a: [f32; 4]) -> DVec3 {
    DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64)
}

impl ViewParams {
    /// Where the view puts a point: image coordinates in px, pixel (i, j)
    /// covering [i, i + 1) × [j, j + 1), the inverse of the ray [`pixel`]
    /// casts through a pixel; `None` behind the camera.
    pub fn project(&self, p: DVec3) -> Option<(f64, f64)> {
        let rel = p - d3(self.eye);
        let depth = rel.dot(d3(self.forward));
        if !(depth > 0.0) {
            return None;
        }
        let (tan, aspect) = (self.eye[3] as f64, self.forward[3] as f64);
        let (sx, sy) = (rel.dot(d3(self.right)) / depth, rel.dot(d3(self.up)) / depth);
        Some(((sx / (tan * aspect) + 1.0) / 2.0 * self.width as f64, (1.0 - sy / tan) / 2.0 * self.height as f64))
    }

    /// Pixels per metre of a length across the line of sight at `p` (a
    /// perspective view has no single scale: it holds at `p`'s depth only).
    pub fn px_per_metre(&self, p: DVec3) -> f64 {
        let depth = (p - d3(self.eye)).dot(d3(self.forward));
        self.height as f64 / (2.0 * self.eye[3] as f64 * depth)
    }

    /// The rig's pulleys (the first `pulley_count` of `pulleys`).
    pub fn rig_pulleys(&self) -> &[[f32; 4]] {
        &self.pulleys[..self.pulley_count as usize]
    }

    /// The ground rectangle [`ground`] draws: x and y ranges, m.
    pub fn ground_extent(&self) -> ([f64; 2], [f64; 2]) {
        let (mut x, mut y) = ([f32::INFINITY, f32::NEG_INFINITY], [f32::INFINITY, f32::NEG_INFINITY]);
        for b in self.rig_pulleys() {
            (x[0], x[1]) = (x[0].min(b[0]), x[1].max(b[0]));
            (y[0], y[1]) = (y[0].min(b[1]), y[1].max(b[1]));
        }
        let m = self.ground_margin;
        ([(x[0] - m) as f64, (x[1] + m) as f64], [(y[0] - m) as f64, (y[1] + m) as f64])
    }

    /// The centre of the ground rectangle (z = 0).
    fn ground_centre(&self) -> DVec3 {
        let (x, y) = self.ground_extent();
        DVec3::new((x[0] + x[1]) / 2.0, (y[0] + y[1]) / 2.0, 0.0)
    }
}

/// The metres of a view, drawn over it: the ground grid's lines labelled
/// along the two ground edges nearest the camera (x and y in m, at their
/// true place in the projection), and the directions of x, y and z at the
/// rig's centre as arrows in a corner.
pub fn view_guides(p: &ViewParams) -> Overlay {
    let mut o = Overlay::default();
    let (gx, gy) = p.ground_extent();
    let eye = d3(p.eye);
    let c = p.ground_centre();
    let size = (gx[1] - gx[0]).max(gy[1] - gy[0]);
    let tick = size * 0.012;
    let ink = [40, 40, 40, 255];
    let seg = |o: &mut Overlay, a: DVec3, b: DVec3, width: u32| {
        if let (Some(a), Some(b)) = (p.project(a), p.project(b)) {
            o.lines.push((a, b, ink, width));
        }
    };
    // The edges nearest the camera: along x at the y side of the eye, along
    // y at the x side of the eye; "outward" away from the ground's centre.
    let y_edge = if eye.y < c.y { gy[0] } else { gy[1] };
    let x_edge = if eye.x < c.x { gx[0] } else { gx[1] };
    let out_y = DVec3::Y * (y_edge - c.y).signum();
    let out_x = DVec3::X * (x_edge - c.x).signum();
    let step = ground_tick_step(size);
    for (axis, range, base, out) in [(DVec3::X, gx, DVec3::Y * y_edge, out_y), (DVec3::Y, gy, DVec3::X * x_edge, out_x)] {
        let (a, b) = (base + axis * range[0], base + axis * range[1]);
        seg(&mut o, a, b, 1);
        let first = (range[0] / step).ceil() as i64;
        let last = (range[1] / step).floor() as i64;
        for k in first..=last {
            let v = k as f64 * step;
            let at = base + axis * v;
            seg(&mut o, at, at + out * tick, 2);
            if let Some(q) = p.project(at + out * tick * 3.5) {
                o.labels.push((q, super::figure::tick_label(v, step)));
            }
        }
        let name = if axis == DVec3::X { "x (m)" } else { "y (m)" };
        // The axis name beyond the middle of its edge, between two labels.
        let mid = ((first + last) as f64 / 2.0).floor() * step + step / 2.0;
        if let Some(q) = p.project(base + axis * mid + out * tick * 8.0) {
            o.labels.push((q, name.into()));
        }
    }
    // Axis directions at the rig's centre, drawn as a gizmo in the lower
    // left corner: each arrow is the projection of a length along its axis
    // (foreshortened as the view foreshortens it), the longest 46 px.
    let centre = DVec3::new(c.x, c.y, p.z_color_max as f64 * 0.3);
    let arrows: Vec<(&str, (f64, f64))> = [("x", DVec3::X), ("y", DVec3::Y), ("z", DVec3::Z)]
        .into_iter()
        .filter_map(|(name, e)| {
            let (a, b) = (p.project(centre)?, p.project(centre + e)?);
            Some((name, (b.0 - a.0, b.1 - a.1)))
        })
        .collect();
    let longest = arrows.iter().map(|(_, d)| d.0.hypot(d.1)).fold(0.0, f64::max);
    if longest > 0.0 {
        let origin = (70.0, p.height as f64 - 60.0);
        for (name, d) in arrows {
            let k = 46.0 / longest;
            let tip = (origin.0 + d.0 * k, origin.1 + d.1 * k);
            o.lines.push((origin, tip, ink, 2));
            // The arrow head: two strokes back from the tip at ±25°.
            let (len, ang) = ((d.0 * k).hypot(d.1 * k), (d.1).atan2(d.0));
            if len > 8.0 {
                for turn in [-0.45f64, 0.45] {
                    let a = ang + std::f64::consts::PI + turn;
                    o.lines.push((tip, (tip.0 + 8.0 * a.cos(), tip.1 + 8.0 * a.sin()), ink, 2));
                }
            }
            let u = if len > 0.0 { (d.0 * k / len, d.1 * k / len) } else { (0.0, -1.0) };
            o.labels.push(((tip.0 + 10.0 * u.0, tip.1 + 10.0 * u.1), name.into()));
        }
    }
    o
}

/// The spacing of the labelled ground lines: a multiple of the grid's
/// [`GROUND_GRID_M`] (1, 2, 4, 10, 20 … of them) with at most 7 labels on
/// an edge `size` long.
fn ground_tick_step(size: f64) -> f64 {
    let mut step = GROUND_GRID_M as f64;
    for k in (0..12).flat_map(|e| [1.0, 2.0, 4.0].map(|m| m * 10f64.powi(e))) {
        step = GROUND_GRID_M as f64 * k;
        if size / step <= 7.0 {
            break;
        }
    }
    step
}

/// The volume as the shader reads it: four voxels' masks per word.
pub fn pack_volume(volume: &WorkspaceVolume) -> Vec<u32> {
    volume.data.chunks(4).map(|c| c.iter().enumerate().fold(0u32, |w, (b, m)| w | (*m as u32) << (8 * b))).collect()
}

fn v3(a: [f32; 4]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// Dot and cross products written out, so the CPU and the shader agree on
/// the order of operations.
fn dot(a: Vec3, b: Vec3) -> f32 {
    a.x * b.x + a.y * b.y + a.z * b.z
}

struct Hit {
    t: f32,
    color: [u8; 4],
    normal: Vec3,
    /// Flat-coloured (ground) hits are not shaded.
    shaded: bool,
}

/// The CPU twin of view.wgsl: one pixel.
pub fn pixel(p: &ViewParams, volume: &[u32], lut: &[u32], px: u32, py: u32) -> [u8; 4] {
    let tan = p.eye[3];
    let aspect = p.forward[3];
    let sx = ((px as f32 + 0.5) / p.width as f32 * 2.0 - 1.0) * tan * aspect;
    let sy = (1.0 - (py as f32 + 0.5) / p.height as f32 * 2.0) * tan;
    let d0 = v3(p.forward) + v3(p.right) * sx + v3(p.up) * sy;
    let dir = d0 * (1.0 / dot(d0, d0).sqrt());
    let eye = v3(p.eye);
    let mut best = Hit { t: f32::INFINITY, color: BACKGROUND, normal: Vec3::Z, shaded: false };
    let mut consider = |h: Option<Hit>| {
        if let Some(h) = h
            && h.t < best.t {
                best = h;
            }
    };
    consider(march(p, volume, lut, eye, dir));
    for &b in p.rig_pulleys() {
        consider(mast(p, v3(b), eye, dir));
        consider(pulley(p, v3(b), eye, dir));
    }
    consider(ground(p, eye, dir));
    if !best.shaded {
        return best.color;
    }
    let lambert = dot(best.normal, v3(p.light)).max(0.0);
    let shade = 0.35 + 0.65 * lambert;
    let c = best.color;
    let f = |v: u8| (v as f32 * shade + 0.5) as u8;
    [f(c[0]), f(c[1]), f(c[2]), 255]
}

/// First dynamic-workspace voxel along the ray.
fn march(p: &ViewParams, volume: &[u32], lut: &[u32], eye: Vec3, dir: Vec3) -> Option<Hit> {
    let s = p.origin[3];
    let n = [p.nx as i32, p.ny as i32, p.nz as i32];
    let lo = v3(p.origin) - Vec3::splat(s * 0.5);
    let hi = lo + Vec3::new(p.nx as f32 * s, p.ny as f32 * s, p.nz as f32 * s);
    let inv = Vec3::new(1.0 / dir.x, 1.0 / dir.y, 1.0 / dir.z);
    let (t1, t2) = ((lo - eye) * inv, (hi - eye) * inv);
    let (tmin, tmax) = (t1.min(t2), t1.max(t2));
    let t_near = tmin.x.max(tmin.y).max(tmin.z);
    let t_far = tmax.x.min(tmax.y).min(tmax.z);
    if !(t_near <= t_far) || t_far < 0.0 {
        return None;
    }
    // Entry face: the axis whose slab is entered last.
    let mut axis = if tmin.x >= tmin.y && tmin.x >= tmin.z { 0 } else if tmin.y >= tmin.z { 1 } else { 2 };
    let t_start = t_near.max(0.0);
    let start = eye + dir * t_start;
    let step = [sign(dir.x), sign(dir.y), sign(dir.z)];
    let rel = (start - lo) * (1.0 / s);
    let mut cell = [rel.x.floor() as i32, rel.y.floor() as i32, rel.z.floor() as i32];
    let d = [dir.x, dir.y, dir.z];
    let (o, l, iv) = ([eye.x, eye.y, eye.z], [lo.x, lo.y, lo.z], [inv.x, inv.y, inv.z]);
    let mut t_next = [0f32; 3];
    let mut t_delta = [0f32; 3];
    for a in 0..3 {
        cell[a] = cell[a].clamp(0, n[a] - 1);
        let boundary = l[a] + (cell[a] + (step[a] > 0) as i32) as f32 * s;
        t_next[a] = if d[a] != 0.0 { (boundary - o[a]) * iv[a] } else { f32::INFINITY };
        t_delta[a] = if d[a] != 0.0 { s * iv[a].abs() } else { f32::INFINITY };
    }
    let mut t = t_start;
    for _ in 0..(p.nx + p.ny + p.nz + 3) {
        let index = ((cell[2] * n[1] + cell[1]) * n[0] + cell[0]) as u32;
        let mask = (volume[(index / 4) as usize] >> (8 * (index % 4))) & 0xff;
        if mask & DYNAMIC_WORKSPACE as u32 == DYNAMIC_WORKSPACE as u32 {
            let mut normal = [0f32; 3];
            normal[axis] = -(step[axis] as f32);
            let z = p.origin[2] + cell[2] as f32 * s;
            let entry = ((z / p.z_color_max).clamp(0.0, 1.0) * 256.0) as u32;
            let color = lut[entry.min(p.lut_len - 1) as usize].to_le_bytes();
            return Some(Hit { t, color, normal: Vec3::from_array(normal), shaded: true });
        }
        axis = if t_next[0] <= t_next[1] && t_next[0] <= t_next[2] { 0 } else if t_next[1] <= t_next[2] { 1 } else { 2 };
        t = t_next[axis];
        cell[axis] += step[axis];
        if cell[axis] < 0 || cell[axis] >= n[axis] {
            return None;
        }
        t_next[axis] += t_delta[axis];
    }
    None
}

fn sign(v: f32) -> i32 {
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

/// A vertical mast from the ground to pulley `b`.
fn mast(p: &ViewParams, b: Vec3, eye: Vec3, dir: Vec3) -> Option<Hit> {
    let (ox, oy) = (eye.x - b.x, eye.y - b.y);
    let a = dir.x * dir.x + dir.y * dir.y;
    let half_b = ox * dir.x + oy * dir.y;
    let c = ox * ox + oy * oy - p.mast_radius * p.mast_radius;
    let disc = half_b * half_b - a * c;
    if !(a > 0.0) || disc < 0.0 {
        return None;
    }
    let t = (-half_b - disc.sqrt()) / a;
    let z = eye.z + t * dir.z;
    if t <= 0.0 || z < 0.0 || z > b.z {
        return None;
    }
    let normal = Vec3::new(ox + t * dir.x, oy + t * dir.y, 0.0) * (1.0 / p.mast_radius);
    Some(Hit { t, color: MAST, normal, shaded: true })
}

/// The pulley at `b`, a sphere.
fn pulley(p: &ViewParams, b: Vec3, eye: Vec3, dir: Vec3) -> Option<Hit> {
    let oc = eye - b;
    let half_b = dot(oc, dir);
    let c = dot(oc, oc) - p.pulley_radius * p.pulley_radius;
    let disc = half_b * half_b - c;
    if disc < 0.0 {
        return None;
    }
    let t = -half_b - disc.sqrt();
    if t <= 0.0 {
        return None;
    }
    let normal = (oc + dir * t) * (1.0 / p.pulley_radius);
    Some(Hit { t, color: PULLEY, normal, shaded: true })
}

/// The ground plane around the rig, with grid lines.
fn ground(p: &ViewParams, eye: Vec3, dir: Vec3) -> Option<Hit> {
    if !(dir.z < 0.0) {
        return None;
    }
    let t = -eye.z / dir.z;
    let q = eye + dir * t;
    let pulleys = p.rig_pulleys();
    let (lo_x, lo_y) = (pulleys.iter().map(|b| b[0]).fold(f32::INFINITY, f32::min), pulleys.iter().map(|b| b[1]).fold(f32::INFINITY, f32::min));
    let (hi_x, hi_y) = (pulleys.iter().map(|b| b[0]).fold(f32::NEG_INFINITY, f32::max), pulleys.iter().map(|b| b[1]).fold(f32::NEG_INFINITY, f32::max));
    let m = p.ground_margin;
    if q.x < lo_x - m || q.x > hi_x + m || q.y < lo_y - m || q.y > hi_y + m {
        return None;
    }
    let line = |v: f32| {
        let u = v / GROUND_GRID_M;
        (u - (u + 0.5).floor()).abs() < 0.015
    };
    let color = if line(q.x) || line(q.y) { GROUND_LINE } else { GROUND };
    Some(Hit { t, color, normal: Vec3::Z, shaded: false })
}

/// The CPU twin of view.wgsl: the whole image.
pub fn view_cpu(p: &ViewParams, volume: &[u32], colormap: &Colormap) -> Raster {
    let lut: Vec<u32> = colormap.colors.iter().map(|c| pack(*c)).collect();
    let mut raster = Raster::new(p.width, p.height);
    for py in 0..p.height {
        for px in 0..p.width {
            raster.pixels[(py * p.width + px) as usize] = pixel(p, volume, &lut, px, py);
        }
    }
    raster
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Source, load};

    fn table1_view() -> ViewParams {
        let s = load(Source::Default, &[]).unwrap();
        ViewParams::new(&s, 960, 640, 256)
    }

    /// The pixel `project` puts a point in, as the CPU twin renders it
    /// (nothing but masts, pulleys and the ground: an empty volume).
    fn rendered(p: &ViewParams, at: (f64, f64)) -> [u8; 4] {
        let volume = vec![0u32; (p.nx * p.ny * p.nz).div_ceil(4) as usize];
        let lut = vec![0u32; 256];
        pixel(p, &volume, &lut, at.0.floor() as u32, at.1.floor() as u32)
    }

    /// `project` is the inverse of the rays the view casts: each pulley
    /// lands on its own red sphere, the ground's near edges where the
    /// rendered ground ends, and each labelled ground line on a grid line
    /// of the raster (and not halfway between two), so the metres drawn
    /// over the view are the view's own.
    #[test]
    fn the_guides_are_true_to_the_projection() {
        let p = table1_view();
        for &b in p.rig_pulleys() {
            let at = p.project(d3(b)).unwrap();
            let c = rendered(&p, at);
            assert!(c[0] > 2 * c[1] && c[1] == c[2], "pulley at {at:?} renders {c:?}");
        }
        let (gx, gy) = p.ground_extent();
        let ground = |c: [u8; 4]| c == GROUND || c == GROUND_LINE;
        let is_line = |at: (f64, f64)| {
            (-1..=1).any(|dx| (-1..=1).any(|dy| rendered(&p, (at.0 + dx as f64, at.1 + dy as f64)) == GROUND_LINE))
        };
        // The near edges (the eye is at +x, −y): the ground ends there.
        for x in [-20.0, 0.0, 20.0] {
            assert!(ground(rendered(&p, p.project(DVec3::new(x, gy[0] + 0.5, 0.0)).unwrap())));
            assert!(!ground(rendered(&p, p.project(DVec3::new(x, gy[0] - 0.5, 0.0)).unwrap())));
        }
        for y in [-20.0, 0.0, 20.0] {
            assert!(ground(rendered(&p, p.project(DVec3::new(gx[1] - 0.5, y, 0.0)).unwrap())));
            assert!(!ground(rendered(&p, p.project(DVec3::new(gx[1] + 0.5, y, 0.0)).unwrap())));
        }
        let guides = view_guides(&p);
        let labelled: Vec<f64> = guides.labels.iter().filter_map(|(_, l)| l.parse().ok()).collect();
        assert_eq!(labelled, [-20.0, -10.0, 0.0, 10.0, 20.0, -20.0, -10.0, 0.0, 10.0, 20.0], "{:?}", guides.labels);
        for v in [-20.0, -10.0, 0.0, 10.0, 20.0] {
            for inward in [1.0, 2.0, 3.0] {
                assert!(is_line(p.project(DVec3::new(v, gy[0] + inward, 0.0)).unwrap()), "x = {v} m");
                assert!(!is_line(p.project(DVec3::new(v + 2.5, gy[0] + inward, 0.0)).unwrap()), "x = {v} + 2.5 m");
                assert!(is_line(p.project(DVec3::new(gx[1] - inward, v, 0.0)).unwrap()), "y = {v} m");
                assert!(!is_line(p.project(DVec3::new(gx[1] - inward, v + 2.5, 0.0)).unwrap()), "y = {v} + 2.5 m");
            }
        }
        // Each label is drawn beside its own line's end on the edge.
        for ((at, label), (v, on_x)) in guides.labels.iter().filter(|(_, l)| l.parse::<f64>().is_ok()).zip([-20.0, -10.0, 0.0, 10.0, 20.0].map(|v| (v, true)).into_iter().chain([-20.0, -10.0, 0.0, 10.0, 20.0].map(|v| (v, false)))) {
            let end = p.project(if on_x { DVec3::new(v, gy[0], 0.0) } else { DVec3::new(gx[1], v, 0.0) }).unwrap();
            assert!((at.0 - end.0).hypot(at.1 - end.1) < 40.0, "label {label} at {at:?}, its line ends at {end:?}");
        }
        // The scale at a point: a metre across the line of sight.
        let c = p.ground_centre();
        let (a, b) = (p.project(c).unwrap(), p.project(c + d3(p.right)).unwrap());
        assert!(((b.0 - a.0) - p.px_per_metre(c)).abs() < 1e-3 && (b.1 - a.1).abs() < 1e-3);
        // z points up the image.
        assert!(p.project(c + DVec3::Z).unwrap().1 < a.1);
    }

    #[test]
    fn ground_labels_are_few_and_on_grid_lines() {
        for (size, step) in [(58.0, 10.0), (30.0, 5.0), (120.0, 20.0), (250.0, 50.0), (1000.0, 200.0)] {
            assert_eq!(ground_tick_step(size), step, "size {size}");
        }
    }
}
