//! The evaluation plan: which device computes each output of one
//! evaluation, and why, decided once before any work, so that no fallback
//! is discovered half-way through a run.

use super::{Device, Engine, EvalOptions, Evaluation, WinchCases, cpu, gpu};
use crate::config::Scenario;
use crate::physics::{Feature, RigModel};
use crate::error::{Error, Result};
use crate::physics::V3;
use crate::progress::Progress;
use crate::volume::NodeMaps;

/// The device an output is computed on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DeviceKind {
    /// The f64 CPU backend.
    Cpu,
    /// The f32 GPU backend.
    Gpu,
}

impl std::fmt::Display for DeviceKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            DeviceKind::Cpu => "cpu",
            DeviceKind::Gpu => "gpu",
        })
    }
}

/// Why an output is computed where it is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Reason {
    /// The engine's choice (`--backend`, or what `auto` found).
    Engine(String),
    /// `--backend auto` sends a scenario beyond the f32 range to the CPU.
    BeyondF32(String),
    /// The m-cable GPU kernel gives the bitmask and the margin only.
    ManyCableKernel,
    /// The acceleration set has more hull points than the shader tests.
    SetTooLong { points: usize },
    /// Winch sizing needs the f64 tension solver.
    WinchNeedsF64,
}

impl std::fmt::Display for Reason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Reason::Engine(why) => f.write_str(why),
            Reason::BeyondF32(why) => write!(f, "auto: {why}"),
            Reason::ManyCableKernel => f.write_str("the m-cable kernel computes the bitmask and the margin; the other maps come from the f64 CPU backend"),
            Reason::SetTooLong { points } => write!(
                f,
                "{points} hull points are more than the {} the shader tests per node (longer sets came out wrong on lavapipe)",
                gpu::MAX_SET_POINTS
            ),
            Reason::WinchNeedsF64 => f.write_str("winch sizing needs the f64 tension solver, which only the CPU backend has"),
        }
    }
}

impl serde::Serialize for Reason {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// Where one output is computed, and why there.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Placement {
    pub device: DeviceKind,
    pub why: Reason,
}

impl Placement {
    fn cpu(why: Reason) -> Self {
        Placement { device: DeviceKind::Cpu, why }
    }
    fn gpu(why: Reason) -> Self {
        Placement { device: DeviceKind::Gpu, why }
    }
}

/// Which device computes what for one scenario.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EvaluationPlan {
    #[serde(skip)]
    pub options: EvalOptions,
    /// The bitmask and the margin, isotropic and capability maps.
    pub volume: Placement,
    /// The isotropic and capability maps where they are not computed with
    /// the volume (a rig of m ≠ 4 cables on the GPU: its kernel gives the
    /// bitmask and the margin).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub maps: Option<Placement>,
    /// The acceleration-set map, when the scenario has a set.
    pub set: Option<Placement>,
    /// Winch sizing, when asked for.
    pub winch: Option<Placement>,
    /// The points of the acceleration set that are tested (its convex
    /// hull's), counted once here.
    pub set_points: usize,
    /// Their offset forces m·Ẍ_j, N: the hull is computed once, here, and
    /// both backends take it from the plan.
    #[serde(skip)]
    set_offsets: Vec<V3<f64>>,
    /// The device descriptions, for the one-line summary.
    #[serde(skip)]
    cpu_name: String,
    #[serde(skip)]
    gpu_name: Option<String>,
}

impl EvaluationPlan {
    /// The plan in one line, as summary.json's `backend` has it.
    pub fn describe(&self) -> String {
        let name = |p: &Placement| if p.device == DeviceKind::Gpu { self.gpu_name.clone().unwrap_or_default() } else { self.cpu_name.clone() };
        let mut text = name(&self.volume);
        if self.volume.device == DeviceKind::Cpu && self.gpu_name.is_some() {
            // A GPU engine that sends this scenario to the CPU says why.
            text = format!("{text} ({})", self.volume.why);
        }
        if self.maps.is_some() {
            text.push_str("; isotropic and capability maps: cpu f64");
        }
        if let Some(set) = &self.set
            && set.device != self.volume.device
        {
            if self.maps.is_some() || set.why == Reason::ManyCableKernel {
                text.push_str("; acceleration set: cpu f64");
            } else {
                text.push_str(&format!("; acceleration set ({} points > {}): cpu f64", self.set_points, gpu::MAX_SET_POINTS));
            }
        }
        if let Some(w) = &self.winch
            && w.device != self.volume.device
        {
            text.push_str("; winch sizing: cpu f64");
        }
        text
    }

    /// Each output's device and reason, one line each (printed by `run`).
    pub fn reasons(&self) -> Vec<String> {
        let placed = |p: &Placement| if p == &self.volume { format!("{}, with the volume", p.device) } else { format!("{} ({})", p.device, p.why) };
        let mut lines = vec![format!("volume and maps: {} ({})", self.volume.device, self.volume.why)];
        if let Some(m) = &self.maps {
            lines.push(format!("isotropic and capability maps: {} ({})", m.device, m.why));
        }
        if let Some(s) = &self.set {
            lines.push(format!("acceleration set ({} points tested): {}", self.set_points, placed(s)));
        }
        if let Some(w) = &self.winch {
            lines.push(format!("winch sizing: {}", placed(w)));
        }
        lines
    }
}

impl Engine {
    /// Decide, before any work, which device computes each output of
    /// `scenario` with `options`, and check that the outputs fit in memory.
    pub fn plan(&self, scenario: &Scenario, options: EvalOptions) -> Result<EvaluationPlan> {
        if options.winch && options.winch_cases == WinchCases::Set && scenario.motion.set.is_empty() {
            return Err(Error::Request(
                "winch sizing over the acceleration set needs one: set motion.acceleration_box or motion.acceleration_list, or add a camera move's accelerations".into(),
            ));
        }
        let model = scenario.robot.model();
        let asked = [(options.margin, Feature::Margin), (options.isotropic, Feature::Isotropic), (options.capability, Feature::Capability)];
        let refused: Vec<(Feature, &str)> = asked.iter().filter(|(on, _)| *on).filter_map(|&(_, f)| model.refusal(f).map(|why| (f, why))).collect();
        if let Some(&(_, why)) = refused.first() {
            let what: Vec<&str> = refused.iter().map(|(f, _)| f.describe()).collect();
            return Err(Error::NotWithSag(format!("{} cannot be computed with sagging cables (cables.linear_density > 0): {why}", what.join(", "))));
        }
        let nodes = scenario.grid.len();
        crate::volume::check_memory(nodes, nodes as u64 * options.bytes_per_node(scenario))?;
        let set_offsets = crate::physics::pose::set_offsets(&scenario.robot, &scenario.motion);
        let set_points = set_offsets.len();
        let volume = match &self.device {
            Device::Cpu => Placement::cpu(Reason::Engine(self.chosen_because.clone())),
            Device::Gpu(_) => match gpu::f32_range_problem(scenario) {
                Some(why) if self.cpu_fallback => Placement::cpu(Reason::BeyondF32(why)),
                Some(why) => return Err(Error::BeyondGpu(format!("{why}; the f64 CPU backend takes it"))),
                None => Placement::gpu(Reason::Engine(self.chosen_because.clone())),
            },
        };
        let many = model == RigModel::ManyStraight;
        let on_gpu = volume.device == DeviceKind::Gpu;
        let maps = (on_gpu && many && (options.isotropic || options.capability)).then(|| Placement::cpu(Reason::ManyCableKernel));
        let set = (!scenario.motion.set.is_empty()).then(|| {
            if on_gpu && many {
                Placement::cpu(Reason::ManyCableKernel)
            } else if on_gpu && set_points > gpu::MAX_SET_POINTS {
                Placement::cpu(Reason::SetTooLong { points: set_points })
            } else {
                volume.clone()
            }
        });
        let winch = options.winch.then(|| {
            if volume.device == DeviceKind::Cpu { volume.clone() } else { Placement::cpu(Reason::WinchNeedsF64) }
        });
        Ok(EvaluationPlan {
            options,
            volume,
            maps,
            set,
            winch,
            set_points,
            set_offsets,
            cpu_name: cpu::describe(),
            gpu_name: self.gpu_backend().map(|g| g.describe()),
        })
    }

    /// Carry out `plan` (made by [`Self::plan`] for `scenario`).
    pub fn run(&self, scenario: &Scenario, plan: EvaluationPlan, progress: &dyn Progress) -> Result<Evaluation> {
        let t0 = std::time::Instant::now();
        let options = plan.options;
        let (volume, mut maps) = match (&self.device, plan.volume.device, scenario.robot.model()) {
            // Heavy cables: the bitmask from the heavy-cable kernel (the
            // maps it cannot make are refused by the plan, sets by validation).
            (Device::Gpu(g), DeviceKind::Gpu, RigModel::FourHeavy) => (g.run_sagging(scenario, progress)?, NodeMaps::default()),
            // m ≠ 4 cables: the bitmask and the margin from the m-cable
            // kernel, the isotropic bit, capability and set maps in f64.
            (Device::Gpu(g), DeviceKind::Gpu, RigModel::ManyStraight) => {
                // A pipeline compiled for the rig's cable count: 1.25–1.6× the
                // one-for-all pipeline on lavapipe for m ≥ 6 (docs/model.md).
                let many = gpu::many_cables::ManyOptions { margin: options.margin, max_slab_points: options.max_slab_points, specialised: true };
                let out = g.run_many_cables(scenario, many, progress)?;
                let mut volume = out.volume;
                let mut maps = cpu::maps_with_set(scenario, &EvalOptions { margin: false, ..options }, &plan.set_offsets, &mut volume, progress)?;
                maps.margin = out.margin;
                (volume, maps)
            }
            (Device::Gpu(g), DeviceKind::Gpu, RigModel::FourStraight) => {
                let gpu_options = gpu::GpuOptions {
                    margin: options.margin,
                    isotropic: options.isotropic,
                    capability: options.capability,
                    max_slab_points: options.max_slab_points,
                    skip_readback: false,
                };
                if plan.set.as_ref().is_some_and(|s| s.device == DeviceKind::Cpu) {
                    // The set map from the f64 CPU backend, the rest on the GPU.
                    let mut out = g.run_with_set(&scenario.without_acceleration_set(), gpu_options, &[], progress)?;
                    out.maps.set = cpu::maps_with_set(scenario, &EvalOptions::default(), &plan.set_offsets, &mut out.volume, progress)?.set;
                    (out.volume, out.maps)
                } else {
                    let out = g.run_with_set(scenario, gpu_options, &plan.set_offsets, progress)?;
                    (out.volume, out.maps)
                }
            }
            _ => {
                let mut volume = cpu::evaluate(scenario, progress)?;
                let maps = cpu::maps_with_set(scenario, &options, &plan.set_offsets, &mut volume, progress)?;
                (volume, maps)
            }
        };
        if options.winch {
            maps.winch = Some(cpu::winch(scenario, options.winch_cases, progress)?);
        }
        Ok(Evaluation { volume, maps, plan, elapsed_s: t0.elapsed().as_secs_f64() })
    }

    /// Plan and run in one step.
    pub fn evaluate(&self, scenario: &Scenario, options: EvalOptions, progress: &dyn Progress) -> Result<Evaluation> {
        let plan = self.plan(scenario, options)?;
        self.run(scenario, plan, progress)
    }
}
