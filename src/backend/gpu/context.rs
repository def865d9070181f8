//! Headless device setup: no surface, no window. The one place that talks to
//! wgpu's instance and adapters.
//!
//! `WGPU_BACKEND` (e.g. `vulkan`, `gl`) restricts the backends searched;
//! an adapter is chosen by name (`--adapter`, else `WGPU_ADAPTER_NAME`,
//! case-insensitive substring) or else by kind: discrete, integrated,
//! virtual, then CPU (software) adapters, native APIs before GL.

use std::sync::{Arc, Mutex};

use serde::Serialize;

use crate::error::Error;

/// What `cablespace info` prints for each adapter.
#[derive(Debug, Clone, Serialize)]
pub struct AdapterReport {
    pub name: String,
    pub backend: String,
    pub device_type: String,
    pub driver: String,
    pub driver_info: String,
    pub max_storage_buffer_binding_size: u64,
    pub max_buffer_size: u64,
    pub max_compute_workgroups_per_dimension: u32,
    pub max_compute_invocations_per_workgroup: u32,
    pub shader_f64: bool,
    pub timestamp_query: bool,
}

impl AdapterReport {
    fn new(adapter: &wgpu::Adapter) -> Self {
        let info = adapter.get_info();
        let limits = adapter.limits();
        let features = adapter.features();
        AdapterReport {
            name: info.name,
            backend: info.backend.to_str().to_string(),
            device_type: format!("{:?}", info.device_type),
            driver: info.driver,
            driver_info: info.driver_info,
            max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
            max_buffer_size: limits.max_buffer_size,
            max_compute_workgroups_per_dimension: limits.max_compute_workgroups_per_dimension,
            max_compute_invocations_per_workgroup: limits.max_compute_invocations_per_workgroup,
            shader_f64: features.contains(wgpu::Features::SHADER_F64),
            timestamp_query: features.contains(wgpu::Features::TIMESTAMP_QUERY),
        }
    }

    /// One line: name, backend, type, driver.
    pub fn describe(&self) -> String {
        let driver = if self.driver_info.is_empty() { self.driver.clone() } else { format!("{} {}", self.driver, self.driver_info) };
        format!("{} ({}, {}, {})", self.name, self.backend, self.device_type, driver.trim())
    }
}

/// How to get a GPU adapter on this kind of machine (for error messages).
pub const INSTALL_HINT: &str = "install a Vulkan driver: on Debian/Ubuntu `apt-get install mesa-vulkan-drivers libvulkan1` \
     gives the software adapter lavapipe; on a machine with a GPU, the vendor's driver";

/// An open device and queue, with what it was opened on.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter: AdapterReport,
    pub limits: wgpu::Limits,
    /// Errors wgpu reported asynchronously (its default is to panic).
    errors: Arc<Mutex<Vec<String>>>,
}

impl GpuContext {
    /// Block until `submission` has finished on the GPU.
    pub fn wait(&self, submission: wgpu::SubmissionIndex) -> Result<(), Error> {
        self.device
            .poll(wgpu::PollType::Wait { submission_index: Some(submission), timeout: None })
            .map(|_| ())
            .map_err(|e| Error::Gpu(format!("waiting for the GPU failed: {e}")))
    }

    /// Map the first `bytes` of `buffer` for reading, once `submission`
    /// (which writes it) has finished.
    pub fn map_read(&self, buffer: &wgpu::Buffer, bytes: u64, submission: wgpu::SubmissionIndex) -> Result<(), Error> {
        let (tx, rx) = std::sync::mpsc::channel();
        buffer.slice(..bytes).map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.wait(submission)?;
        rx.recv()
            .map_err(|_| Error::Gpu("the GPU dropped a readback".into()))?
            .map_err(|e| Error::Gpu(format!("mapping a readback buffer failed: {e}")))
    }

    /// Turn any error wgpu reported since the last check into an `Err`.
    pub fn check(&self, doing: &str) -> Result<(), Error> {
        let mut errors = self.errors.lock().unwrap_or_else(|p| p.into_inner());
        if errors.is_empty() {
            return Ok(());
        }
        let all = errors.drain(..).collect::<Vec<_>>().join("; ");
        Err(Error::Gpu(format!("{doing} on {}: {all}", self.adapter.describe())))
    }
}

/// Compute pipelines of one shader, one per set of override constants,
/// each compiled on first use and kept.
pub struct PipelineCache<K> {
    label: &'static str,
    pipelines: Mutex<std::collections::HashMap<K, wgpu::ComputePipeline>>,
}

impl<K: std::hash::Hash + Eq + Clone> PipelineCache<K> {
    pub fn new(label: &'static str) -> Self {
        PipelineCache { label, pipelines: Default::default() }
    }

    /// The pipeline of `module`'s `main` with the constants `constants`
    /// (the ones of `key`), compiling it on the first request.
    pub fn get(&self, ctx: &GpuContext, layout: &wgpu::PipelineLayout, module: &wgpu::ShaderModule, key: &K, constants: &[(&str, f64)]) -> Result<wgpu::ComputePipeline, Error> {
        let mut cache = self.pipelines.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(p) = cache.get(key) {
            return Ok(p.clone());
        }
        let pipeline = ctx.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(self.label),
            layout: Some(layout),
            module,
            entry_point: Some("main"),
            compilation_options: wgpu::PipelineCompilationOptions { constants, ..Default::default() },
            cache: None,
        });
        ctx.check(&format!("compiling the {} shader", self.label))?;
        cache.insert(key.clone(), pipeline.clone());
        Ok(pipeline)
    }
}

fn instance() -> wgpu::Instance {
    // `_from_env` honours WGPU_BACKEND and the debug/validation flags.
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

fn rank(info: &wgpu::AdapterInfo) -> (u8, u8) {
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    };
    let api = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 0,
        _ => 1,
    };
    (kind, api)
}

fn adapters(instance: &wgpu::Instance) -> Vec<wgpu::Adapter> {
    pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all().with_env()))
}

/// Every adapter wgpu finds, best first (the first is what `--backend auto`
/// uses when no name is given).
pub fn list_adapters() -> Vec<AdapterReport> {
    let mut found = adapters(&instance());
    found.sort_by_key(|a| rank(&a.get_info()));
    found.iter().map(AdapterReport::new).collect()
}

/// Open a device on the chosen adapter. `name`: case-insensitive substring of
/// the adapter name (falls back to `WGPU_ADAPTER_NAME`).
pub fn open(name: Option<&str>) -> Result<GpuContext, Error> {
    let instance = instance();
    let mut found = adapters(&instance);
    if found.is_empty() {
        let hint = match std::env::var("WGPU_BACKEND") {
            Ok(b) => format!("WGPU_BACKEND={b} limited the search; unset it, or {INSTALL_HINT}"),
            Err(_) => INSTALL_HINT.to_string(),
        };
        return Err(Error::NoGpuAdapter(hint));
    }
    found.sort_by_key(|a| rank(&a.get_info()));
    // An adapter is named "<name> (<backend>)", so `--adapter gl` or
    // `--adapter "llvmpipe (vulkan"` can tell two drivers of one device apart.
    let label = |a: &wgpu::Adapter| {
        let info = a.get_info();
        format!("{} ({})", info.name, info.backend.to_str())
    };
    let (wanted, from) = match name {
        Some(n) => (Some(n.to_string()), "the name"),
        None => (std::env::var("WGPU_ADAPTER_NAME").ok(), "WGPU_ADAPTER_NAME"),
    };
    let adapter = match wanted.filter(|n| !n.is_empty()) {
        None => found.swap_remove(0),
        Some(w) => {
            let needle = w.to_lowercase();
            match found.iter().position(|a| label(a).to_lowercase().contains(&needle)) {
                Some(i) => found.swap_remove(i),
                None => {
                    let names: Vec<String> = found.iter().map(label).collect();
                    return Err(Error::AdapterNotFound { wanted: w, from, found: names.join(", ") });
                }
            }
        }
    };
    let report = AdapterReport::new(&adapter);
    // Ask for everything the adapter offers: large slabs need its real
    // buffer and dispatch limits, not the WebGPU defaults.
    let limits = adapter.limits();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("cablespace"),
        required_features: wgpu::Features::empty(),
        required_limits: limits.clone(),
        experimental_features: wgpu::ExperimentalFeatures::disabled(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    }))
    .map_err(|e| Error::Gpu(format!("could not open a device on {}: {e}", report.describe())))?;
    let errors = Arc::new(Mutex::new(Vec::new()));
    let sink = errors.clone();
    device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
        sink.lock().unwrap_or_else(|p| p.into_inner()).push(one_line(&e.to_string()));
    }));
    Ok(GpuContext { device, queue, adapter: report, limits, errors })
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}
