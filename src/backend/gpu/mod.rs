//! The GPU backend: WGSL compute on any wgpu adapter (Vulkan, Metal, DX12,
//! GL), headless.
//!
//! - [`context`]: instance, adapter choice, device (the only setup code).
//! - [`feasibility`]: the compute pipeline, slabs, dispatch and readback.
//! - [`twin`]: the shader's inputs and outputs, and its CPU twin.
//! - [`sagging`]: the heavy-cable pipeline (`shaders/sagging.wgsl`), and
//!   [`sagging_twin`] its inputs, outputs and CPU twin.
//! - [`mask_pipeline`]: the host side the heavy-cable and m-cable pipelines share
//!   (buffers, the double-buffered slab loop, readback).
//! - [`many_cables`]: the pipeline of rigs with m ≠ 4 cables
//!   (`shaders/many_cables.wgsl`), and [`many_cables_twin`] its inputs,
//!   outputs and CPU twin.

/// A mask shader's source: `shaders/prelude.wgsl` (slab indexing, `divmod`,
/// mask packing) joined in front of `shaders/<file>`.
macro_rules! shader_source {
    ($file:literal) => {
        concat!(
            include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/prelude.wgsl")),
            include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/", $file))
        )
    };
}
pub(crate) use shader_source;

pub mod context;
pub mod feasibility;
pub mod many_cables;
pub mod many_cables_twin;
pub mod mask_pipeline;
pub mod sagging;
pub mod sagging_twin;
pub mod slab;
pub mod twin;

use crate::progress::Progress;

pub use context::{AdapterReport, GpuContext, INSTALL_HINT, list_adapters};
pub use feasibility::{GpuOptions, GpuOutput, RawRun, SlabDispatch, SlabPlan, plan_slabs, slab_dispatches, twin_run};

use crate::config::Scenario;
use crate::physics::V3;
use crate::error::Result;

/// The largest t_max, as a multiple of the load's force scale (m·g + ‖W_e‖,
/// or m·a or t_min where larger), that the f32 shader resolves: its
/// rounding is ~10⁻⁷·t_max, so at 100× the scale it stays under 10⁻⁵ of the
/// forces it decides about. Beyond it a huge t_max ("unlimited winch")
/// would swamp the load and the f32 volume would be wrong.
pub const F32_MAX_TENSION_RATIO: f64 = 100.0;

/// Why the f32 GPU backend cannot be trusted with `scenario`, if it can't.
pub fn f32_range_problem(scenario: &Scenario) -> Option<String> {
    let r = &scenario.robot;
    if r.distinct_limits().is_some() {
        // The shader and its twin take one tension range (one t_min and one
        // t_max in the parameter block); per-cable limits are evaluated on
        // the f64 CPU backend.
        return Some(format!(
            "per-cable tension limits ({}): the f32 shader takes one tension range for all cables",
            r.describe_tensions_with("t ∈")
        ));
    }
    let scale = r.force_scale(scenario.motion.acceleration);
    let limit = F32_MAX_TENSION_RATIO * scale;
    (r.tension_max > limit).then(|| {
        format!(
            "tension_max = {} N is more than {F32_MAX_TENSION_RATIO}× the load's force scale ({scale:.1} N): \
             the f32 GPU backend cannot resolve the load against it",
            r.tension_max
        )
    })
}

/// The most acceleration-set points the shader tests per node. On lavapipe
/// sets of more than ~11,000 points came out wrong (a 13,000-point orbit arc
/// at 1 m: 29,202 set nodes against 28,732 from the f64 reference and from
/// the shader's own f32 twin), cause not found; larger sets get their set
/// map from the f64 CPU backend (which is faster for them on lavapipe).
pub const MAX_SET_POINTS: usize = 4096;

/// An open device with its pipelines, reusable across many scenarios.
pub struct GpuBackend {
    pub context: GpuContext,
    pipeline: feasibility::FeasibilityPipeline,
    /// The heavy-cable pipeline, compiled on first use ([`Self::run_sagging`]).
    sagging: std::sync::Mutex<Option<std::sync::Arc<sagging::SaggingPipeline>>>,
    /// The m-cable pipeline, compiled on first use ([`Self::run_many_cables`]).
    many_cables: std::sync::Mutex<Option<std::sync::Arc<many_cables::ManyCablePipeline>>>,
}

impl GpuBackend {
    /// Open the adapter (`name`: substring, or the best one) and compile the
    /// pipelines.
    pub fn open(name: Option<&str>) -> Result<Self> {
        let context = context::open(name)?;
        let pipeline = feasibility::FeasibilityPipeline::new(&context)?;
        Ok(GpuBackend { context, pipeline, sagging: Default::default(), many_cables: Default::default() })
    }

    pub fn run(&self, scenario: &Scenario, options: GpuOptions, progress: &dyn Progress) -> Result<GpuOutput> {
        straight_cables(scenario)?;
        self.pipeline.run(&self.context, scenario, options, progress)
    }

    /// [`Self::run`] with the set's offset forces (f64, as the plan
    /// computed them once) given.
    pub fn run_with_set(&self, scenario: &Scenario, options: GpuOptions, offsets: &[V3<f64>], progress: &dyn Progress) -> Result<GpuOutput> {
        straight_cables(scenario)?;
        let offsets: Vec<V3<f32>> = offsets.iter().copied().map(V3::<f32>::from).collect();
        self.pipeline.run_with_set(&self.context, scenario, options, &offsets, progress)
    }

    /// [`Self::run`], also returning everything the shader got and wrote,
    /// slab by slab: what tests hold against [`twin::dispatch`].
    pub fn run_raw(&self, scenario: &Scenario, options: GpuOptions, progress: &dyn Progress) -> Result<(GpuOutput, RawRun)> {
        straight_cables(scenario)?;
        self.pipeline.run_raw(&self.context, scenario, options, progress)
    }

    /// Backend description for summary.json.
    pub fn describe(&self) -> String {
        format!("gpu (f32, {})", self.context.adapter.describe())
    }
}

/// The straight-cable shader must never run a heavy-cable scenario (its
/// forces are a zonotope's): those go to [`GpuBackend::run_sagging`].
fn straight_cables(scenario: &Scenario) -> Result<()> {
    if scenario.robot.model().is_heavy() {
        return Err(crate::error::Error::Internal(
            "the straight-cable shader was given sagging cables (cables.linear_density > 0); they run on the heavy-cable kernel".into(),
        ));
    }
    Ok(())
}
