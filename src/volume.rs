//! The workspace bitmask volume, its counts, and `summary.json`.

use serde::{Deserialize, Serialize};

use crate::config::{Config, Scenario};
use crate::error::{Bytes, Error, Result};
use crate::geometry::Grid;
use crate::load::{DYNAMIC_MASK, ISOTROPIC_BIT, LoadCase, STATIC_BIT};
use crate::physics::capability::LimitCode;

/// One u8 per grid node, bit b set when the pose is feasible for
/// `LoadCase::ALL[b]`; C order, shape (nz, ny, nx).
#[derive(Debug, Clone, PartialEq)]
pub struct WorkspaceVolume {
    pub grid: Grid,
    pub data: Vec<u8>,
}

impl WorkspaceVolume {
    /// A zeroed volume for `grid`, refusing grids that do not fit in memory
    /// (with the numbers) instead of letting the allocator abort.
    pub fn zeroed(grid: Grid) -> Result<Self> {
        Ok(WorkspaceVolume { grid, data: allocate_zeroed::<u8>(grid.len())? })
    }

    #[inline]
    pub fn get(&self, i: usize, j: usize, k: usize) -> u8 {
        self.data[self.grid.index(i, j, k)]
    }

    /// Number of nodes feasible for each load case, and in the dynamic
    /// workspace (all six inertial cases).
    pub fn counts(&self) -> Counts {
        let mut per_bit = [0u64; 8];
        let mut dynamic = 0u64;
        for &m in &self.data {
            for (b, c) in per_bit.iter_mut().enumerate() {
                *c += ((m >> b) & 1) as u64;
            }
            dynamic += (m & DYNAMIC_MASK == DYNAMIC_MASK) as u64;
        }
        Counts::from_bits(&per_bit, dynamic)
    }
}

/// Per-node results besides the bitmask, each present when asked for; all
/// in the bitmask's C order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NodeMaps {
    /// Dynamic capacity margin: min over the six inertial cases, N.
    pub margin: Option<Vec<f32>>,
    /// Capability a_max: the acceleration magnitude the pose sustains in
    /// every direction, m/s² (negative: the pose cannot even hover; −∞ where
    /// J is degenerate).
    pub capability: Option<Vec<f32>>,
    /// [`crate::physics::capability::LimitCode`] of the nearest facet.
    pub limit: Option<Vec<u8>>,
    /// 1 where every acceleration of the configured set is sustained.
    pub set: Option<Vec<u8>>,
    /// Winch sizing: the largest minimum-2-norm tension any cable needs over
    /// the load cases, N (NaN where a case is infeasible).
    pub winch: Option<Vec<f32>>,
}

/// Refuse `needed` bytes for a grid of `nodes` nodes when they exceed the
/// memory budget, with the numbers.
pub fn check_memory(nodes: usize, needed: u64) -> Result<()> {
    let budget = memory_budget()?;
    if budget.bytes.is_some_and(|available| needed > available) {
        return Err(Error::GridTooLarge { nodes, needed: Bytes(needed), available: Bytes(budget.bytes.unwrap_or(0)), by: budget.source });
    }
    Ok(())
}

/// Allocate `len` zeroed elements, checking the memory budget first.
pub fn allocate_zeroed<T: Default + Clone>(len: usize) -> Result<Vec<T>> {
    let needed = (len as u64).saturating_mul(std::mem::size_of::<T>() as u64);
    check_memory(len, needed)?;
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        let available = memory_budget().ok().and_then(|b| b.bytes).unwrap_or(0);
        Error::GridTooLarge { nodes: len, needed: Bytes(needed), available: Bytes(available), by: "is available on this machine" }
    })?;
    v.resize(len, T::default());
    Ok(v)
}

/// How much memory one volume may take, and who said so.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemoryBudget {
    /// Bytes; `None` where unknown.
    pub bytes: Option<u64>,
    pub source: &'static str,
}

/// The kernel's `MemAvailable` (Linux), lowered by `CABLESPACE_MEMORY_LIMIT`
/// when set (bytes, or a number with a K/M/G/T suffix in binary units, e.g.
/// `2G`, `512MiB`, `1.5G`).
pub fn memory_budget() -> Result<MemoryBudget> {
    let kernel = std::fs::read_to_string("/proc/meminfo").ok().and_then(|text| {
        let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
        let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kib * 1024)
    });
    let env = match std::env::var("CABLESPACE_MEMORY_LIMIT") {
        Ok(v) => Some(parse_size(&v).ok_or_else(|| {
            Error::Invalid(format!(
                "CABLESPACE_MEMORY_LIMIT=`{v}` is not a size: give bytes, or a number with K, M, G or T (binary units), e.g. 2G"
            ))
        })?),
        Err(_) => None,
    };
    Ok(match (kernel, env) {
        (Some(k), Some(e)) if e < k => MemoryBudget { bytes: Some(e), source: "is allowed by CABLESPACE_MEMORY_LIMIT" },
        (Some(k), _) => MemoryBudget { bytes: Some(k), source: "is available on this machine" },
        (None, Some(e)) => MemoryBudget { bytes: Some(e), source: "is allowed by CABLESPACE_MEMORY_LIMIT" },
        (None, None) => MemoryBudget { bytes: None, source: "is available on this machine" },
    })
}

/// Parse `123`, `64K`, `512MiB`, `2G`, `1.5T` (binary units).
fn parse_size(s: &str) -> Option<u64> {
    let s = s.trim();
    let digits_end = s.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(s.len());
    let (number, unit) = s.split_at(digits_end);
    let value: f64 = number.parse().ok()?;
    let shift = match unit.trim().to_ascii_uppercase().as_str() {
        "" | "B" => 0,
        "K" | "KB" | "KIB" => 10,
        "M" | "MB" | "MIB" => 20,
        "G" | "GB" | "GIB" => 30,
        "T" | "TB" | "TIB" => 40,
        _ => return None,
    };
    let bytes = value * (1u64 << shift) as f64;
    (bytes.is_finite() && bytes >= 0.0 && bytes < u64::MAX as f64).then_some(bytes as u64)
}

/// Node counts per load case (the `counts` object of summary.json).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    #[serde(rename = "static")]
    pub static_: u64,
    #[serde(rename = "+x")]
    pub plus_x: u64,
    #[serde(rename = "-x")]
    pub minus_x: u64,
    #[serde(rename = "+y")]
    pub plus_y: u64,
    #[serde(rename = "-y")]
    pub minus_y: u64,
    #[serde(rename = "+z")]
    pub plus_z: u64,
    #[serde(rename = "-z")]
    pub minus_z: u64,
    /// Nodes feasible for all six inertial cases.
    pub dynamic: u64,
    /// Nodes of the isotropic dynamic workspace (bit 7), when computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub isotropic: Option<u64>,
    /// Nodes sustaining the whole acceleration set, when one is configured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub set: Option<u64>,
}

impl Counts {
    fn from_bits(per_bit: &[u64; 8], dynamic: u64) -> Self {
        let c = |case: LoadCase| per_bit[case as usize];
        Counts {
            static_: c(LoadCase::Static),
            plus_x: c(LoadCase::PlusX),
            minus_x: c(LoadCase::MinusX),
            plus_y: c(LoadCase::PlusY),
            minus_y: c(LoadCase::MinusY),
            plus_z: c(LoadCase::PlusZ),
            minus_z: c(LoadCase::MinusZ),
            dynamic,
            isotropic: None,
            set: None,
        }
    }

    /// Count for one load case.
    pub fn case(&self, case: LoadCase) -> u64 {
        match case {
            LoadCase::Static => self.static_,
            LoadCase::PlusX => self.plus_x,
            LoadCase::MinusX => self.minus_x,
            LoadCase::PlusY => self.plus_y,
            LoadCase::MinusY => self.minus_y,
            LoadCase::PlusZ => self.plus_z,
            LoadCase::MinusZ => self.minus_z,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VolumesM3 {
    #[serde(rename = "static")]
    pub static_: f64,
    pub dynamic: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub isotropic: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub set: Option<f64>,
}

/// `summary.json`: the stable description of one workspace computation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub grid: GridSummary,
    pub backend: String,
    pub counts: Counts,
    /// count × dx·dy·dz.
    pub volume_m3: VolumesM3,
    /// dynamic / static node count (null when the static workspace is empty).
    pub dynamic_static_ratio: Option<f64>,
    pub elapsed_s: f64,
    /// Grid points evaluated per second (all seven load cases per point).
    pub points_per_second: f64,
    pub cablespace_version: String,
    /// Pulley exit points B_1..B_4 as used (derived from H/B for square rigs), m.
    pub pulleys_m: [[f64; 3]; 4],
    /// The effective configuration the volume was computed from.
    pub config: Config,
    /// The capability map's figures, when computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub capability: Option<CapabilitySummary>,
    /// Winch sizing, when computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub winch: Option<WinchSummary>,
    /// Which device computed each output, and why ([`EvaluationPlan::reasons`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan: Option<Vec<String>>,
}

/// The capability map over the static workspace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CapabilitySummary {
    /// Largest a_max on the grid, m/s², and where.
    pub max_a_m_s2: f64,
    pub max_at_m: [f64; 3],
    /// Median a_max over the static workspace, m/s².
    pub median_a_m_s2: Option<f64>,
    /// The limit codes over the static workspace: which cables are at which
    /// limit on the nearest facet, and on how many nodes, most frequent first.
    pub limits: Vec<LimitShare>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitShare {
    pub code: u8,
    pub cables: String,
    pub nodes: u64,
}

/// Winch sizing over the nodes where every load case is feasible.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WinchSummary {
    /// Load cases the sizing covers.
    pub load_cases: String,
    /// The largest minimum-2-norm tension any cable needs, N, and where.
    pub max_tension_n: f64,
    pub max_at_m: [f64; 3],
    /// Nodes the sizing covers.
    pub nodes: u64,
    /// Nodes that need the largest tension (within 1 mN): many when it is
    /// t_max, which bounds the workspace.
    pub nodes_at_max: u64,
    /// Median and 95th percentile of the required tension over them, N.
    pub median_tension_n: f64,
    pub p95_tension_n: f64,
    /// Drum radius, m, and the winch torque it implies, N·m, when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drum_radius_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_torque_nm: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridSummary {
    pub nx: usize,
    pub ny: usize,
    pub nz: usize,
    pub spacing_m: f64,
    /// Position of node (0, 0, 0), m.
    pub origin_m: [f64; 3],
    /// Position of the last node (nx−1, ny−1, nz−1), m.
    pub max_m: [f64; 3],
}

impl Summary {
    pub fn new(scenario: &Scenario, volume: &WorkspaceVolume, backend: &str, elapsed_s: f64) -> Self {
        let g = volume.grid;
        let counts = volume.counts();
        let cell = g.cell_volume();
        Summary {
            grid: GridSummary {
                nx: g.nx,
                ny: g.ny,
                nz: g.nz,
                spacing_m: g.spacing,
                origin_m: g.origin.to_array(),
                max_m: g.node(g.nx.saturating_sub(1), g.ny.saturating_sub(1), g.nz.saturating_sub(1)).to_array(),
            },
            backend: backend.to_string(),
            counts,
            volume_m3: VolumesM3 { static_: counts.static_ as f64 * cell, dynamic: counts.dynamic as f64 * cell, isotropic: None, set: None },
            dynamic_static_ratio: (counts.static_ > 0).then(|| counts.dynamic as f64 / counts.static_ as f64),
            elapsed_s,
            points_per_second: if elapsed_s > 0.0 { g.len() as f64 / elapsed_s } else { 0.0 },
            cablespace_version: env!("CARGO_PKG_VERSION").to_string(),
            pulleys_m: scenario.robot.pulleys.map(|b| b.to_array()),
            config: scenario.config(),
            capability: None,
            winch: None,
            plan: None,
        }
    }

    /// Add what the maps and bit 7 say: the isotropic count (when
    /// `isotropic`), the acceleration-set count, the capability and winch
    /// figures. `drum_radius_m` turns the winch force into a torque.
    pub fn with_maps(
        mut self,
        volume: &WorkspaceVolume,
        maps: &NodeMaps,
        isotropic: bool,
        scenario: &Scenario,
        winch_cases: crate::backend::WinchCases,
        drum_radius_m: Option<f64>,
    ) -> Self {
        let g = volume.grid;
        let cell = g.cell_volume();
        if isotropic {
            let n = volume.data.iter().filter(|m| **m & ISOTROPIC_BIT != 0).count() as u64;
            self.counts.isotropic = Some(n);
            self.volume_m3.isotropic = Some(n as f64 * cell);
        }
        if let Some(set) = &maps.set {
            let n = set.iter().filter(|v| **v != 0).count() as u64;
            self.counts.set = Some(n);
            self.volume_m3.set = Some(n as f64 * cell);
        }
        let position = |n: usize| {
            let (i, rest) = (n % g.nx, n / g.nx);
            g.node(i, rest % g.ny, rest / g.ny).to_array()
        };
        if let (Some(cap), Some(limit)) = (&maps.capability, &maps.limit) {
            let (best, at) = cap.iter().enumerate().fold((f32::NEG_INFINITY, 0), |b, (n, v)| if *v > b.0 { (*v, n) } else { b });
            let mut in_static: Vec<f32> =
                volume.data.iter().zip(cap).filter(|(m, _)| **m & STATIC_BIT != 0).map(|(_, a)| *a).collect();
            in_static.sort_by(f32::total_cmp);
            let mut counts = [0u64; 256];
            for (m, l) in volume.data.iter().zip(limit) {
                if m & STATIC_BIT != 0 {
                    counts[*l as usize] += 1;
                }
            }
            let mut limits: Vec<LimitShare> = (0..256)
                .filter(|c| counts[*c] > 0)
                .map(|c| LimitShare { code: c as u8, cables: LimitCode(c as u8).describe(), nodes: counts[c] })
                .collect();
            limits.sort_by(|a, b| b.nodes.cmp(&a.nodes).then(a.code.cmp(&b.code)));
            self.capability = Some(CapabilitySummary {
                max_a_m_s2: best as f64,
                max_at_m: position(at),
                median_a_m_s2: (!in_static.is_empty()).then(|| in_static[in_static.len() / 2] as f64),
                limits,
            });
        }
        if let Some(w) = &maps.winch {
            let covered = w.iter().filter(|v| v.is_finite()).count() as u64;
            let (best, at) = w.iter().enumerate().fold((f32::NEG_INFINITY, 0), |b, (n, v)| if *v > b.0 { (*v, n) } else { b });
            let a = scenario.motion.acceleration;
            let with_set = winch_cases.set() && !scenario.motion.set.is_empty();
            let cases = match (winch_cases.axis(), with_set) {
                (true, true) => format!("static, the six axis cases at a = {a} m/s² and the acceleration set"),
                (true, false) => format!("static and the six axis cases at a = {a} m/s²"),
                (false, _) => "static and the acceleration set".to_string(),
            };
            let nodes_at_max = w.iter().filter(|v| (**v - best).abs() <= 1e-3).count() as u64;
            let mut finite: Vec<f32> = w.iter().copied().filter(|v| v.is_finite()).collect();
            finite.sort_by(f32::total_cmp);
            let quantile = |q: f64| finite.get(((finite.len() as f64 - 1.0) * q).round() as usize).map_or(f64::NAN, |v| *v as f64);
            self.winch = (covered > 0).then(|| WinchSummary {
                median_tension_n: quantile(0.5),
                p95_tension_n: quantile(0.95),
                load_cases: cases,
                nodes_at_max,
                max_tension_n: best as f64,
                max_at_m: position(at),
                nodes: covered,
                drum_radius_m,
                max_torque_nm: drum_radius_m.map(|r| best as f64 * r),
            });
        }
        self
    }

    /// Record the evaluation plan's reasons.
    pub fn with_plan(mut self, plan: &crate::backend::EvaluationPlan) -> Self {
        self.plan = Some(plan.reasons());
        self
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("summary serialises") + "\n"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_binary_suffixes() {
        assert_eq!(parse_size("123"), Some(123));
        assert_eq!(parse_size("64K"), Some(64 << 10));
        assert_eq!(parse_size("2g"), Some(2 << 30));
        assert_eq!(parse_size("512MiB"), Some(512 << 20));
        assert_eq!(parse_size("1.5K"), Some(1536));
        for bad in ["x", "", "-1", "1e3", "1Q", "K"] {
            assert_eq!(parse_size(bad), None, "{bad}");
        }
    }
}
