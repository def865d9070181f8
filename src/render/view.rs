//! A perspective view of the dynamic workspace (paper Fig. 3a): the bitmask
//! volume ray-marched voxel by voxel (Amanatides–Woo traversal), shaded by
//! face and coloured by height, with the masts, the pulleys and the ground.
//! `shaders/view.wgsl` renders it on the GPU; [`view_cpu`] is its CPU twin
//! (the same f32 operations in the same order).

use bytemuck::{Pod, Zeroable};
use glam::{DVec3, Vec3};

use super::colorize::pack;
use super::{BACKGROUND, Colormap, Raster};
use crate::config::Scenario;
use crate::load::DYNAMIC_MASK;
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
    /// Pulley exit points (xyz), m.
    pub pulleys: [[f32; 4]; 4],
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
    pub _pad: [u32; 2],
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
            pulleys: s.robot.pulleys.map(|b| v4(b, 0.0)),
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
            _pad: [0; 2],
        }
    }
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
    for b in p.pulleys {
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
        if mask & DYNAMIC_MASK as u32 == DYNAMIC_MASK as u32 {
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
    let (lo_x, lo_y) = (p.pulleys.iter().map(|b| b[0]).fold(f32::INFINITY, f32::min), p.pulleys.iter().map(|b| b[1]).fold(f32::INFINITY, f32::min));
    let (hi_x, hi_y) = (p.pulleys.iter().map(|b| b[0]).fold(f32::NEG_INFINITY, f32::max), p.pulleys.iter().map(|b| b[1]).fold(f32::NEG_INFINITY, f32::max));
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
