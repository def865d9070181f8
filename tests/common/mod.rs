//! Shared helpers for the integration tests: seeded random robots and poses.
#![allow(dead_code)]

pub mod browser;

use cablespace::config::{self, Scenario, Source};
use cablespace::geometry::{Motion, Robot};
use glam::DVec3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// The built-in Table 1 scenario with overrides.
pub fn table1(overrides: &[&str]) -> Scenario {
    let o: Vec<_> = overrides.iter().map(|s| s.parse().unwrap()).collect();
    config::load(Source::Default, &o).unwrap()
}

/// A random valid robot: a jittered rectangle of pulleys at unequal heights,
/// random mass, limits, acceleration and (sometimes) an external force.
pub fn random_robot(rng: &mut StdRng) -> (Robot, Motion) {
    let h = rng.random_range(3.0..40.0);
    let (bx, by) = (rng.random_range(10.0..120.0), rng.random_range(10.0..120.0));
    let corners = [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)];
    let pulleys = corners.map(|(sx, sy)| {
        DVec3::new(
            sx * bx / 2.0 * rng.random_range(0.85..1.15),
            sy * by / 2.0 * rng.random_range(0.85..1.15),
            h * rng.random_range(0.7..1.3),
        )
    });
    let mass = rng.random_range(2.0..100.0);
    let gravity = 9.8;
    let weight = mass * gravity;
    let tension_min = rng.random_range(0.0..0.2) * weight;
    let tension_max = tension_min + weight * rng.random_range(0.5..20.0);
    let external_force = if rng.random_bool(0.3) {
        DVec3::new(rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2)) * weight
    } else {
        DVec3::ZERO
    };
    let robot = Robot { pulleys: pulleys.to_vec(), mass, gravity, tension_min, tension_max, external_force, safety_factor: 1.0, winch_rating: tension_max, cable_limits: None, cable: cablespace::cables::CableModel::STRAIGHT };
    (robot, Motion::new(rng.random_range(0.0..10.0)))
}

/// A random pose in the robot's bounding box (slightly enlarged), above ground.
pub fn random_pose(rng: &mut StdRng, robot: &Robot) -> DVec3 {
    let (lo, hi) = robot.pulley_bounds();
    let pad = (hi - lo) * 0.05;
    DVec3::new(
        rng.random_range(lo.x - pad.x..hi.x + pad.x),
        rng.random_range(lo.y - pad.y..hi.y + pad.y),
        rng.random_range(0.0..hi.z * 1.02),
    )
}

/// A random unit vector.
pub fn random_direction(rng: &mut StdRng) -> DVec3 {
    loop {
        let v = DVec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let l = v.length();
        if l > 0.1 && l <= 1.0 {
            return v / l;
        }
    }
}

/// The adapter the tests run on. `CABLESPACE_TEST_GPU_BACKEND` names the
/// wgpu backend they must get (default `vulkan`, what CI's lavapipe is; wgpu
/// silently falls back to GL without a Vulkan driver).
pub fn gpu() -> cablespace::backend::gpu::GpuBackend {
    let expected = std::env::var("CABLESPACE_TEST_GPU_BACKEND").unwrap_or_else(|_| "vulkan".into());
    let g = match cablespace::backend::gpu::GpuBackend::open(None) {
        Ok(g) => g,
        Err(e) => panic!(
            "GPU tests need a GPU adapter and found none ({e}).\n\
             Install the software Vulkan driver: apt-get install mesa-vulkan-drivers libvulkan1 \
             (scripts/test.sh does this when run as root), or set up your GPU's Vulkan driver."
        ),
    };
    assert_eq!(
        g.context.adapter.backend, expected,
        "GPU tests expect the {expected} backend but got {} (is the Vulkan ICD missing? install mesa-vulkan-drivers; \
         set CABLESPACE_TEST_GPU_BACKEND to test another backend)",
        g.context.adapter.describe()
    );
    g
}

/// The capacity margin of force `f` at pose `x` by the zonotope's faces
/// written directly: along each facet normal n (pair a, b), the other cables
/// contribute [min, max](p_k·t_min, p_k·t_max), and the margin is the least
/// distance from n·f to a face. No centre/half-width subtraction, so t_max
/// cannot swamp t_min however large it is.
pub fn margin_by_faces(pulleys: &[[f64; 3]; 4], x: [f64; 3], f: [f64; 3], t_min: f64, t_max: f64) -> f64 {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross = |a: [f64; 3], b: [f64; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let u: Vec<[f64; 3]> = pulleys
        .iter()
        .map(|p| {
            let d = sub(*p, x);
            let l = dot(d, d).sqrt();
            [d[0] / l, d[1] / l, d[2] / l]
        })
        .collect();
    let mut margin = f64::INFINITY;
    for a in 0..4 {
        for b in a + 1..4 {
            let q = cross(u[a], u[b]);
            let norm = dot(q, q).sqrt();
            let n = [q[0] / norm, q[1] / norm, q[2] / norm];
            let (mut lower, mut upper) = (0.0, 0.0);
            for k in (0..4).filter(|&k| k != a && k != b) {
                let p = dot(n, u[k]);
                lower += (p * t_min).min(p * t_max);
                upper += (p * t_min).max(p * t_max);
            }
            let s = dot(n, f);
            margin = margin.min((s - lower).min(upper - s));
        }
    }
    margin
}
