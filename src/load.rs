//! Load cases and the bit layout of the workspace bitmask volume.
//!
//! This is the single definition shared by every backend: bit `b` of a voxel
//! is set when the pose is feasible for `LoadCase::ALL[b]`.

use glam::DVec3;

/// A load case, named by the direction of the platform acceleration Ẍ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum LoadCase {
    /// Ẍ = 0.
    Static = 0,
    PlusX = 1,
    MinusX = 2,
    PlusY = 3,
    MinusY = 4,
    PlusZ = 5,
    MinusZ = 6,
}

/// Bit 0: the static workspace.
pub const STATIC_BIT: u8 = 1 << LoadCase::Static as u8;
/// Bits 1–6: the six inertial cases.
pub const DYNAMIC_MASK: u8 = 0b0111_1110;
/// Bits 0–6: the dynamic workspace is the static one and the six inertial
/// cases. With straight cables the six imply the static case (the static
/// force is their mean and the force set is convex); with heavy cables the
/// force set is not convex and the static case is required explicitly.
pub const DYNAMIC_WORKSPACE: u8 = STATIC_BIT | DYNAMIC_MASK;

/// Whether a voxel's bitmask is in the dynamic workspace.
#[inline(always)]
pub const fn in_dynamic(mask: u8) -> bool {
    mask & DYNAMIC_WORKSPACE == DYNAMIC_WORKSPACE
}
/// Bit 7 (when asked for): the isotropic dynamic workspace, poses that
/// sustain an acceleration of magnitude a in every direction.
pub const ISOTROPIC_BIT: u8 = 1 << 7;

impl LoadCase {
    /// All cases in bit order.
    pub const ALL: [LoadCase; 7] = [
        LoadCase::Static,
        LoadCase::PlusX,
        LoadCase::MinusX,
        LoadCase::PlusY,
        LoadCase::MinusY,
        LoadCase::PlusZ,
        LoadCase::MinusZ,
    ];

    /// The six inertial cases whose intersection is the dynamic workspace.
    pub const DYNAMIC: [LoadCase; 6] = [
        LoadCase::PlusX,
        LoadCase::MinusX,
        LoadCase::PlusY,
        LoadCase::MinusY,
        LoadCase::PlusZ,
        LoadCase::MinusZ,
    ];

    /// This case's bit in the bitmask volume.
    #[inline(always)]
    pub const fn bit(self) -> u8 {
        1 << self as u8
    }

    /// Short label, as used in `summary.json` (`static`, `+x`, … `-z`).
    pub const fn label(self) -> &'static str {
        match self {
            LoadCase::Static => "static",
            LoadCase::PlusX => "+x",
            LoadCase::MinusX => "-x",
            LoadCase::PlusY => "+y",
            LoadCase::MinusY => "-y",
            LoadCase::PlusZ => "+z",
            LoadCase::MinusZ => "-z",
        }
    }

    /// Unit direction of Ẍ (zero for the static case).
    #[inline(always)]
    pub const fn direction(self) -> DVec3 {
        match self {
            LoadCase::Static => DVec3::ZERO,
            LoadCase::PlusX => DVec3::X,
            LoadCase::MinusX => DVec3::NEG_X,
            LoadCase::PlusY => DVec3::Y,
            LoadCase::MinusY => DVec3::NEG_Y,
            LoadCase::PlusZ => DVec3::Z,
            LoadCase::MinusZ => DVec3::NEG_Z,
        }
    }

    /// The direction as (axis, sign): Ẍ = sign · a · e_axis (sign 0 for the
    /// static case). Backends that exploit linearity use this form.
    pub fn axis_sign(self) -> (usize, f64) {
        let d = self.direction();
        match (0..3).find(|&axis| d[axis] != 0.0) {
            Some(axis) => (axis, d[axis]),
            None => (0, 0.0),
        }
    }

    /// Platform acceleration Ẍ for acceleration magnitude `a`, m/s².
    #[inline(always)]
    pub fn acceleration(self, a: f64) -> DVec3 {
        self.direction() * a
    }

    /// The case whose acceleration is this one mirrored by `m`, a signed
    /// permutation of the axes (used by symmetry tests and by the sections).
    pub fn mapped(self, map: impl Fn(DVec3) -> DVec3) -> LoadCase {
        let d = map(self.direction());
        *LoadCase::ALL.iter().find(|c| c.direction() == d).expect("axis maps preserve the six directions")
    }
}

/// A set of platform accelerations Ẍ, m/s², that a pose must sustain all of:
/// the corners of a box [−a_x, a_x]×[−a_y, a_y]×[−a_z, a_z] and any listed
/// vectors (e.g. a camera move's accelerations). The required forces are
/// affine in Ẍ and the available-force zonotope is convex, so sustaining
/// these points sustains their convex hull: the whole box, and every
/// acceleration between listed ones.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AccelerationSet {
    /// Half-widths (a_x, a_y, a_z) of the box, m/s².
    pub half_box: Option<DVec3>,
    /// Listed accelerations, m/s².
    pub listed: Vec<DVec3>,
}

impl AccelerationSet {
    pub fn is_empty(&self) -> bool {
        self.half_box.is_none() && self.listed.is_empty()
    }

    /// Every point of the set: the box's 8 corners (by convexity they
    /// stand for the whole box), then the listed vectors. Winch sizing takes
    /// the largest tension over all of them; feasibility needs only
    /// [`Self::hull_points`].
    pub fn points(&self) -> Vec<DVec3> {
        let mut points = Vec::new();
        if let Some(h) = self.half_box {
            for corner in 0..8 {
                let s = |bit: usize| if corner & (1 << bit) != 0 { 1.0 } else { -1.0 };
                points.push(DVec3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z));
            }
        }
        points.extend(&self.listed);
        points
    }

    /// The points the feasibility test needs: [`Self::points`] reduced to
    /// (a superset of) its convex hull's vertices, which by convexity decide
    /// the whole set. A straight camera move's accelerations reduce to two.
    pub fn hull_points(&self) -> Vec<DVec3> {
        crate::hull::hull_candidates(&self.points())
    }
}

/// Apply an axis map to every bit of a voxel's mask.
pub fn map_mask(mask: u8, map: impl Fn(DVec3) -> DVec3 + Copy) -> u8 {
    LoadCase::ALL
        .iter()
        .filter(|c| mask & c.bit() != 0)
        .fold(mask & !0x7f, |m, c| m | c.mapped(map).bit())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bits_are_the_documented_layout() {
        let bits: Vec<u8> = LoadCase::ALL.iter().map(|c| c.bit()).collect();
        assert_eq!(bits, [1, 2, 4, 8, 16, 32, 64]);
        assert_eq!(LoadCase::DYNAMIC.iter().fold(0, |m, c| m | c.bit()), DYNAMIC_MASK);
    }

    #[test]
    fn axis_sign_reproduces_the_direction() {
        for case in LoadCase::ALL {
            let (axis, sign) = case.axis_sign();
            let mut d = DVec3::ZERO;
            d[axis] = sign;
            assert_eq!(d, case.direction(), "{case:?}");
        }
    }

    #[test]
    fn mirroring_x_swaps_plus_and_minus_x() {
        let flip_x = |d: DVec3| DVec3::new(-d.x, d.y, d.z);
        assert_eq!(map_mask(LoadCase::PlusX.bit() | STATIC_BIT, flip_x), LoadCase::MinusX.bit() | STATIC_BIT);
        let swap_xy = |d: DVec3| DVec3::new(d.y, d.x, d.z);
        assert_eq!(map_mask(LoadCase::MinusY.bit(), swap_xy), LoadCase::MinusX.bit());
    }
}
