//! The backend a run uses, chosen once from the user's `--backend` and the
//! machine's adapters, with the reason for the choice.

use super::{BackendChoice, cpu, gpu};
use crate::error::{Error, Result};

/// The device an engine evaluates on.
pub enum Device {
    /// The f64 reference on all CPU cores.
    Cpu,
    /// An open GPU adapter with its pipelines (reused across a batch).
    Gpu(Box<gpu::GpuBackend>),
}

/// A backend ready to evaluate scenarios, and why it was chosen.
pub struct Engine {
    pub device: Device,
    /// Why this device: printed by `run` and recorded in summary.json.
    pub chosen_because: String,
    /// Chosen by `auto`: scenarios beyond the f32 shader's range run on the
    /// CPU instead of failing.
    pub cpu_fallback: bool,
}

impl Engine {
    /// The CPU backend, as asked for.
    pub fn cpu() -> Engine {
        Engine { device: Device::Cpu, chosen_because: "the CPU backend was asked for".into(), cpu_fallback: false }
    }

    /// A GPU backend, as asked for.
    pub fn gpu(backend: gpu::GpuBackend) -> Engine {
        Engine { device: Device::Gpu(Box::new(backend)), chosen_because: "the GPU backend was asked for".into(), cpu_fallback: false }
    }

    /// Resolve the user's choice. `auto` takes the fastest backend the
    /// machine really has: a hardware GPU adapter when there is one (or the
    /// one named with `adapter`), otherwise the CPU backend, which is
    /// faster than a software adapter such as lavapipe on the same cores
    /// (docs/gpu.md). `gpu` opens an adapter, software ones included.
    pub fn select(choice: BackendChoice, adapter: Option<&str>) -> Result<Engine> {
        match choice {
            BackendChoice::Cpu => Ok(Engine::cpu()),
            BackendChoice::Gpu => Ok(Engine::gpu(gpu::GpuBackend::open(adapter)?)),
            BackendChoice::Auto => {
                let named = adapter.is_some() || std::env::var("WGPU_ADAPTER_NAME").is_ok_and(|n| !n.is_empty());
                if !named && let Some(best) = gpu::list_adapters().first().filter(|a| a.device_type == "Cpu") {
                    let because = format!(
                        "auto: the only GPU adapter, {} ({}), is a software one, slower here than the CPU backend (asking for the GPU backend uses it)",
                        best.name, best.backend
                    );
                    return Ok(Engine { device: Device::Cpu, chosen_because: because, cpu_fallback: false });
                }
                match gpu::GpuBackend::open(adapter) {
                    Ok(g) => {
                        let because = format!("auto: GPU adapter {}", g.context.adapter.describe());
                        Ok(Engine { device: Device::Gpu(Box::new(g)), chosen_because: because, cpu_fallback: true })
                    }
                    Err(Error::NoGpuAdapter(hint)) => {
                        Ok(Engine { device: Device::Cpu, chosen_because: format!("auto: no GPU adapter found ({hint})"), cpu_fallback: false })
                    }
                    // A driver that fails to open a device is no reason to stop.
                    Err(Error::Gpu(why)) => Ok(Engine { device: Device::Cpu, chosen_because: format!("auto: {why}"), cpu_fallback: false }),
                    Err(e) => Err(e),
                }
            }
        }
    }

    /// The open GPU backend, if this engine has one.
    pub fn gpu_backend(&self) -> Option<&gpu::GpuBackend> {
        match &self.device {
            Device::Gpu(g) => Some(g),
            Device::Cpu => None,
        }
    }

    /// The device in words (for summary.json and messages).
    pub fn describe(&self) -> String {
        match &self.device {
            Device::Cpu => cpu::describe(),
            Device::Gpu(g) => g.describe(),
        }
    }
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

