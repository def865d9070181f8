//! `summary.json`: the stable description of one workspace computation, and
//! the statistics of the maps it reports.

use serde::{Deserialize, Serialize};

use super::{Counts, NodeMaps, WorkspaceVolume};
use crate::backend::WinchCases;
use crate::config::{Config, Scenario};
use crate::geometry::Grid;
use crate::load::{ISOTROPIC_BIT, STATIC_BIT};
use crate::physics::capability::LimitCode;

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
    pub pulleys_m: Vec<[f64; 3]>,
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
    /// The wind load every case was held against (absent: no wind): its
    /// speed, drag area, air density and force F_w.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind: Option<crate::wind::Wind>,
    /// The cable model, for heavy cables (absent: straight massless ones).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cables: Option<CablesSummary>,
}

/// How heavy cables were modelled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CablesSummary {
    pub model: String,
    pub linear_density_kg_m: f64,
    /// w = ρ·g, N/m.
    pub weight_n_m: f64,
    /// Decisions are exact except where the required vertical force is
    /// within this of the extremes the cables can give, N.
    pub tolerance_n: f64,
    /// What is not computed with heavy cables, and why.
    pub not_computed: String,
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
    /// limit on the nearest facet, and on how many nodes, most frequent first
    /// (for m ≠ 4 cables the codes of [`crate::physics::capability::CablesAtLimits`]).
    pub limits: Vec<LimitShare>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitShare {
    /// [`LimitCode`] (four cables) or [`crate::physics::capability::CablesAtLimits`].
    pub code: u32,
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
    /// With a platform speed v (m/s, any direction): the largest cable
    /// speed, v (moving along a cable), the power a winch needs at the
    /// largest tension, max_tension × v, W, and with a drum the drum's
    /// speed, rpm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platform_speed_m_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_cable_speed_m_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_power_w: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_drum_speed_rpm: Option<f64>,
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

impl GridSummary {
    pub fn of(g: &Grid) -> Self {
        GridSummary {
            nx: g.nx,
            ny: g.ny,
            nz: g.nz,
            spacing_m: g.spacing,
            origin_m: g.origin.to_array(),
            max_m: g.node(g.nx.saturating_sub(1), g.ny.saturating_sub(1), g.nz.saturating_sub(1)).to_array(),
        }
    }
}

impl Summary {
    pub fn new(scenario: &Scenario, volume: &WorkspaceVolume, backend: &str, elapsed_s: f64) -> Self {
        let g = volume.grid;
        let counts = volume.counts();
        let cell = g.cell_volume();
        Summary {
            grid: GridSummary::of(&g),
            backend: backend.to_string(),
            counts,
            volume_m3: VolumesM3 { static_: counts.static_ as f64 * cell, dynamic: counts.dynamic as f64 * cell, isotropic: None, set: None },
            dynamic_static_ratio: (counts.static_ > 0).then(|| counts.dynamic as f64 / counts.static_ as f64),
            elapsed_s,
            points_per_second: if elapsed_s > 0.0 { g.len() as f64 / elapsed_s } else { 0.0 },
            cablespace_version: env!("CARGO_PKG_VERSION").to_string(),
            pulleys_m: scenario.robot.pulleys.iter().map(|b| b.to_array()).collect(),
            config: scenario.config(),
            capability: None,
            winch: None,
            plan: None,
            wind: scenario.motion.wind,
            cables: scenario.robot.model().is_heavy().then(|| {
                let r = &scenario.robot;
                CablesSummary {
                    model: "inextensible catenary in each cable's vertical plane; t_max on the largest tension along the cable, t_min on the lowest".into(),
                    linear_density_kg_m: r.cable.linear_density,
                    weight_n_m: r.cable.weight(r.gravity),
                    tolerance_n: crate::physics::sagging::TOLERANCE_REL * r.tension_max,
                    not_computed: r.model().not_computed().unwrap_or_default(),
                }
            }),
        }
    }

    /// Add what the maps and bit 7 say: the isotropic count (when
    /// `isotropic`), the acceleration-set count, the capability and winch
    /// figures. `drive` turns the winch force into a torque, a power and a
    /// drum speed.
    pub fn with_maps(
        mut self,
        volume: &WorkspaceVolume,
        maps: &NodeMaps,
        isotropic: bool,
        scenario: &Scenario,
        winch_cases: WinchCases,
        drive: crate::job::WinchDrive,
    ) -> Self {
        let cell = volume.grid.cell_volume();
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
        if let Some(capability) = &maps.capability {
            self.capability = Some(CapabilitySummary::of(volume, capability, maps.limit.as_deref(), maps.cables_at_limits.as_deref()));
        }
        if let Some(winch) = &maps.winch {
            self.winch = WinchSummary::of(&volume.grid, winch, winch_load_cases(scenario, winch_cases), drive);
        }
        self
    }

    /// Record the evaluation plan's reasons.
    pub fn with_plan(mut self, plan: &crate::backend::EvaluationPlan) -> Self {
        self.plan = Some(plan.reasons());
        // The f32 heavy-cable kernel decides to its own, wider tolerance.
        if plan.volume.device == crate::backend::DeviceKind::Gpu
            && let Some(c) = self.cables.as_mut()
        {
            c.tolerance_n *= crate::backend::gpu::sagging_twin::TOLERANCE_REL / crate::physics::sagging::TOLERANCE_REL;
        }
        self
    }
}

impl CapabilitySummary {
    /// The largest a_max and where, its median over the static workspace,
    /// and the limit codes there (`limit` for four cables, `cables` for
    /// other counts; none without either).
    pub fn of(volume: &WorkspaceVolume, capability: &[f32], limit: Option<&[u8]>, cables: Option<&[u32]>) -> Self {
        let (best, at) = largest(capability);
        let in_static = |n: &usize| volume.data[*n] & STATIC_BIT != 0;
        let mut static_a: Vec<f32> = (0..volume.data.len()).filter(in_static).map(|n| capability[n]).collect();
        static_a.sort_by(f32::total_cmp);
        CapabilitySummary {
            max_a_m_s2: best as f64,
            max_at_m: volume.grid.position(at).to_array(),
            median_a_m_s2: (!static_a.is_empty()).then(|| static_a[static_a.len() / 2] as f64),
            limits: match (limit, cables) {
                (Some(limit), _) => limit_shares((0..volume.data.len()).filter(in_static).map(|n| limit[n])),
                (None, Some(c)) => cable_limit_shares((0..volume.data.len()).filter(in_static).map(|n| c[n])),
                (None, None) => Vec::new(),
            },
        }
    }
}

/// How often each limit code occurs in `codes`, most frequent first (equal
/// counts: the lower code first).
pub fn limit_shares(codes: impl IntoIterator<Item = u8>) -> Vec<LimitShare> {
    let mut counts = [0u64; 256];
    for code in codes {
        counts[code as usize] += 1;
    }
    let mut shares: Vec<LimitShare> = (0..256)
        .filter(|c| counts[*c] > 0)
        .map(|c| LimitShare { code: c as u32, cables: LimitCode(c as u8).describe(), nodes: counts[c] })
        .collect();
    shares.sort_by(|a, b| b.nodes.cmp(&a.nodes).then(a.code.cmp(&b.code)));
    shares
}

/// [`limit_shares`] of [`crate::physics::capability::CablesAtLimits`] codes
/// (rigs of m ≠ 4 cables).
pub fn cable_limit_shares(codes: impl IntoIterator<Item = u32>) -> Vec<LimitShare> {
    let mut counts: std::collections::HashMap<u32, u64> = std::collections::HashMap::new();
    for code in codes {
        *counts.entry(code).or_default() += 1;
    }
    let mut shares: Vec<LimitShare> = counts
        .into_iter()
        .map(|(code, nodes)| LimitShare { code, cables: crate::physics::capability::CablesAtLimits(code).describe(), nodes })
        .collect();
    shares.sort_by(|a, b| b.nodes.cmp(&a.nodes).then(a.code.cmp(&b.code)));
    shares
}

/// The load cases a winch sizing covers, in words.
fn winch_load_cases(scenario: &Scenario, cases: WinchCases) -> String {
    let a = scenario.motion.acceleration;
    let with_set = cases.set() && !scenario.motion.set.is_empty();
    let cases = match (cases.axis(), with_set) {
        (true, true) => format!("static, the six axis cases at a = {a} m/s² and the acceleration set"),
        (true, false) => format!("static and the six axis cases at a = {a} m/s²"),
        (false, _) => "static and the acceleration set".to_string(),
    };
    match scenario.motion.wind {
        Some(w) => format!(
            "{cases}, each with the {:.1} N wind from {} directions {}° apart (the largest of them: a sampled worst)",
            w.force_n,
            crate::wind::WINCH_WIND_DIRECTIONS,
            360 / crate::wind::WINCH_WIND_DIRECTIONS
        ),
        None => cases,
    }
}

impl WinchSummary {
    /// The sizing figures of a winch map on `grid` (NaN where a case is
    /// infeasible); `None` when no node is covered.
    pub fn of(grid: &Grid, winch: &[f32], load_cases: String, drive: crate::job::WinchDrive) -> Option<Self> {
        let crate::job::WinchDrive { drum_radius_m, platform_speed_m_s } = drive;
        let covered = winch.iter().filter(|v| v.is_finite()).count() as u64;
        if covered == 0 {
            return None;
        }
        let (best, at) = largest(winch);
        let nodes_at_max = winch.iter().filter(|v| (**v - best).abs() <= 1e-3).count() as u64;
        let mut finite: Vec<f32> = winch.iter().copied().filter(|v| v.is_finite()).collect();
        finite.sort_by(f32::total_cmp);
        let quantile = |q: f64| finite.get(((finite.len() as f64 - 1.0) * q).round() as usize).map_or(f64::NAN, |v| *v as f64);
        Some(WinchSummary {
            load_cases,
            max_tension_n: best as f64,
            max_at_m: grid.position(at).to_array(),
            nodes: covered,
            nodes_at_max,
            median_tension_n: quantile(0.5),
            p95_tension_n: quantile(0.95),
            drum_radius_m,
            max_torque_nm: drum_radius_m.map(|r| best as f64 * r),
            platform_speed_m_s,
            max_cable_speed_m_s: platform_speed_m_s,
            max_power_w: platform_speed_m_s.map(|v| best as f64 * v),
            max_drum_speed_rpm: platform_speed_m_s.zip(drum_radius_m).map(|(v, r)| v / (2.0 * std::f64::consts::PI * r) * 60.0),
        })
    }
}

/// The largest value and its first index (NaN never wins; (−∞, 0) when
/// nothing is larger).
fn largest(values: &[f32]) -> (f32, usize) {
    values.iter().enumerate().fold((f32::NEG_INFINITY, 0), |b, (n, v)| if *v > b.0 { (*v, n) } else { b })
}
