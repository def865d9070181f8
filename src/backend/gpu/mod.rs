//! The GPU backend: WGSL compute on any wgpu adapter (Vulkan, Metal, DX12,
//! GL), headless.
//!
//! - [`context`]: instance, adapter choice, device (the only setup code).
//! - [`feasibility`]: the compute pipeline, slabs, dispatch and readback.
//! - [`twin`]: the shader's uniform block and its CPU twin.

pub mod context;
pub mod feasibility;
pub mod twin;

use indicatif::ProgressBar;

pub use context::{AdapterReport, GpuContext, INSTALL_HINT, list_adapters};
pub use feasibility::{GpuOptions, GpuOutput, SlabPlan, plan_slabs};

use crate::config::Scenario;
use crate::error::Result;

/// An open device with its pipelines, reusable across many scenarios.
pub struct GpuBackend {
    pub context: GpuContext,
    pipeline: feasibility::FeasibilityPipeline,
}

impl GpuBackend {
    /// Open the adapter (`name`: substring, or the best one) and compile the
    /// pipelines.
    pub fn open(name: Option<&str>) -> Result<Self> {
        let context = context::open(name)?;
        let pipeline = feasibility::FeasibilityPipeline::new(&context)?;
        Ok(GpuBackend { context, pipeline })
    }

    pub fn run(&self, scenario: &Scenario, options: GpuOptions, progress: &ProgressBar) -> Result<GpuOutput> {
        self.pipeline.run(&self.context, scenario, options, progress)
    }

    /// Backend description for summary.json.
    pub fn describe(&self) -> String {
        format!("gpu (f32, {})", self.context.adapter.describe())
    }
}
