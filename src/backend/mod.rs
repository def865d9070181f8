//! Backends evaluate a scenario's grid into a [`WorkspaceVolume`] (and, on
//! request, the dynamic capacity-margin volume).
//!
//! - [`cpu`]: the f64 reference, parallel over all cores.
//! - [`gpu`]: WGSL compute in f32 on any wgpu adapter.

pub mod cpu;
pub mod gpu;

use crate::progress::Progress;

use crate::config::Scenario;
use crate::error::{Error, Result};
use crate::volume::{NodeMaps, WorkspaceVolume};

/// Which backend the user asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BackendChoice {
    /// The GPU backend when an adapter exists, else the CPU backend.
    Auto,
    /// f64 reference on all CPU cores.
    Cpu,
    /// f32 WGSL compute on a GPU adapter (an error when none is found).
    Gpu,
}

/// What to compute besides the bitmask (the acceleration-set volume comes
/// with any scenario that configures a set).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EvalOptions {
    /// The dynamic capacity margin (min over the six inertial cases), N.
    pub margin: bool,
    /// Bit 7: the isotropic dynamic workspace.
    pub isotropic: bool,
    /// The capability map (a_max) and the limit-code volume.
    pub capability: bool,
    /// The winch-sizing volume (the f64 reference computes it on either
    /// backend: it needs the tension solver, not just the facets).
    pub winch: bool,
    /// The load cases the winch sizing covers.
    pub winch_cases: WinchCases,
    /// GPU only: cap on nodes per slab.
    pub max_slab_points: Option<u64>,
}

/// The load cases winch sizing takes the largest tension over (the static
/// case always).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WinchCases {
    /// The six axis cases and the acceleration set, when configured.
    #[default]
    All,
    /// The six axis cases at motion.acceleration.
    Axis,
    /// The acceleration set only (box, list, a camera move's accelerations).
    Set,
}

impl BackendChoice {
    /// The names it is given by, in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 3] = ["auto", "cpu", "gpu"];
    pub const ALL: [BackendChoice; 3] = [BackendChoice::Auto, BackendChoice::Cpu, BackendChoice::Gpu];
}

impl std::str::FromStr for BackendChoice {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let i = Self::NAMES.iter().position(|n| n.eq_ignore_ascii_case(s)).ok_or_else(|| format!("`{s}` is not a backend ({})", Self::NAMES.join(", ")))?;
        Ok(Self::ALL[i])
    }
}

impl std::str::FromStr for WinchCases {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let i = Self::NAMES.iter().position(|n| n.eq_ignore_ascii_case(s)).ok_or_else(|| format!("`{s}` is not a set of winch cases ({})", Self::NAMES.join(", ")))?;
        Ok(Self::ALL[i])
    }
}

impl WinchCases {
    /// The names it is given by, in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 3] = ["all", "axis", "set"];
    pub const ALL: [WinchCases; 3] = [WinchCases::All, WinchCases::Axis, WinchCases::Set];

    pub fn axis(self) -> bool {
        self != WinchCases::Set
    }

    pub fn set(self) -> bool {
        self != WinchCases::Axis
    }
}

impl EvalOptions {
    /// Bytes per node of the bitmask and the maps asked for.
    pub fn bytes_per_node(&self, scenario: &Scenario) -> u64 {
        let set = !scenario.motion.set.is_empty();
        1 + 4 * self.margin as u64 + 5 * self.capability as u64 + set as u64 + 4 * self.winch as u64
    }
}

/// A backend ready to evaluate scenarios (the GPU one holds an open device,
/// so batches reuse it).
pub enum Engine {
    Cpu,
    Gpu(Box<gpu::GpuBackend>),
}

/// The result of a volume evaluation and what produced it.
pub struct Evaluation {
    pub volume: WorkspaceVolume,
    /// The per-node maps asked for.
    pub maps: NodeMaps,
    /// Backend description for summary.json.
    pub backend: String,
    pub elapsed_s: f64,
}


/// The backend names `WGPU_BACKEND` may list (wgpu's own spellings).
const WGPU_BACKEND_NAMES: [&str; 10] = ["vulkan", "vk", "dx12", "d3d12", "metal", "mtl", "opengl", "gles", "gl", "webgpu"];

/// Warnings for the environment settings cablespace reads whose value it
/// does not know and so ignores: a typo there must not pass unnoticed
/// (wgpu itself skips unknown `WGPU_BACKEND` names silently).
pub fn environment_warnings() -> Vec<String> {
    let mut warnings = Vec::new();
    if let Ok(v) = std::env::var("WGPU_BACKEND") {
        let unknown: Vec<&str> = v.split(',').map(str::trim).filter(|b| !WGPU_BACKEND_NAMES.contains(&b.to_lowercase().as_str())).collect();
        if !unknown.is_empty() {
            warnings.push(format!(
                "WGPU_BACKEND={v}: `{}` is no wgpu backend ({}); {}",
                unknown.join("`, `"),
                WGPU_BACKEND_NAMES.join(", "),
                if unknown.len() == v.split(',').count() { "no GPU backend will be searched" } else { "ignored" }
            ));
        }
    }
    if let Ok(v) = std::env::var("CABLESPACE_SIMD") {
        match v.as_str() {
            "baseline" => {}
            "avx2" if cpu::detected_simd_level() != "baseline" => {}
            "avx2" => warnings.push("CABLESPACE_SIMD=avx2 is ignored: this processor lacks AVX2 and FMA".into()),
            other => warnings.push(format!("CABLESPACE_SIMD={other} is ignored: it takes baseline or avx2 (to lower the CPU kernel's instruction set)")),
        }
    }
    warnings
}

impl Engine {
    /// Resolve the user's choice. With `Auto`, a missing adapter falls back
    /// to the CPU and the returned note says so.
    pub fn select(choice: BackendChoice, adapter: Option<&str>) -> Result<(Engine, Option<String>)> {
        match choice {
            BackendChoice::Cpu => Ok((Engine::Cpu, None)),
            BackendChoice::Gpu => Ok((Engine::Gpu(Box::new(gpu::GpuBackend::open(adapter)?)), None)),
            BackendChoice::Auto => match gpu::GpuBackend::open(adapter) {
                Ok(mut g) => {
                    g.cpu_fallback = true;
                    Ok((Engine::Gpu(Box::new(g)), None))
                }
                Err(Error::NoGpuAdapter(hint)) => {
                    Ok((Engine::Cpu, Some(format!("no GPU adapter found, using the CPU backend ({hint})"))))
                }
                // A driver that fails to open a device is no reason to stop.
                Err(Error::Gpu(why)) => Ok((Engine::Cpu, Some(format!("{why}; using the CPU backend")))),
                Err(e) => Err(e),
            },
        }
    }

    pub fn describe(&self) -> String {
        match self {
            Engine::Cpu => cpu::describe(),
            Engine::Gpu(g) => g.describe(),
        }
    }

    /// Evaluate `scenario`.
    pub fn evaluate(&self, scenario: &Scenario, options: EvalOptions, progress: &dyn Progress) -> Result<Evaluation> {
        // The volume and the maps together must fit the memory budget.
        let nodes = scenario.grid.len();
        if options.winch && options.winch_cases == WinchCases::Set && scenario.motion.set.is_empty() {
            return Err(Error::Invalid(
                "winch sizing over the acceleration set needs one: set motion.acceleration_box or motion.acceleration_list, or give --path-accelerations".into(),
            ));
        }
        crate::volume::check_memory(nodes, nodes as u64 * options.bytes_per_node(scenario))?;
        let t0 = std::time::Instant::now();
        // Where the f32 shader cannot be trusted: the whole scenario beyond
        // its tension range, or a set longer than it takes.
        let cpu_instead = match self {
            Engine::Gpu(g) => match gpu::f32_range_problem(scenario) {
                Some(why) if g.cpu_fallback => Some(why),
                Some(why) => return Err(Error::Invalid(format!("{why}; use --backend cpu (f64) or auto"))),
                None => None,
            },
            Engine::Cpu => None,
        };
        let (volume, mut maps, mut backend) = match self {
            Engine::Gpu(g) if cpu_instead.is_none() => {
                let gpu_options = gpu::GpuOptions {
                    margin: options.margin,
                    isotropic: options.isotropic,
                    capability: options.capability,
                    max_slab_points: options.max_slab_points,
                    skip_readback: false,
                };
                let set_points = crate::physics::pose::set_offsets(&scenario.robot, &scenario.motion).len();
                if set_points > gpu::MAX_SET_POINTS {
                    // The set map from the f64 CPU backend, the rest on the GPU.
                    let mut without_set = scenario.clone();
                    without_set.motion.set = Default::default();
                    let mut out = g.run(&without_set, gpu_options, progress)?;
                    out.maps.set = cpu::maps(scenario, &EvalOptions::default(), &mut out.volume, progress)?.set;
                    let backend = format!("{}; acceleration set ({set_points} points > {}): cpu f64", self.describe(), gpu::MAX_SET_POINTS);
                    (out.volume, out.maps, backend)
                } else {
                    let out = g.run(scenario, gpu_options, progress)?;
                    (out.volume, out.maps, self.describe())
                }
            }
            _ => {
                let mut volume = cpu::evaluate(scenario, progress)?;
                let maps = cpu::maps(scenario, &options, &mut volume, progress)?;
                let backend = match &cpu_instead {
                    Some(why) => format!("{} (auto: {why})", cpu::describe()),
                    None => cpu::describe(),
                };
                (volume, maps, backend)
            }
        };
        if options.winch {
            maps.winch = Some(cpu::winch(scenario, options.winch_cases, progress)?);
            if let (Engine::Gpu(_), None) = (self, &cpu_instead) {
                backend.push_str("; winch sizing: cpu f64");
            }
        }
        Ok(Evaluation { volume, maps, backend, elapsed_s: t0.elapsed().as_secs_f64() })
    }
}
