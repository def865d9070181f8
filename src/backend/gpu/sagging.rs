//! The heavy-cable compute pipeline (`shaders/sagging.wgsl`): slabs,
//! dispatch and readback, in the conventions of [`super::feasibility`]
//! (slabs of whole rows within the device's limits, two buffer sets
//! alternating so the GPU computes slab s+1 while the host copies slab s,
//! one progress tick a slab).
//!
//! [`twin_run`] is the same run with the shader's CPU twin
//! ([`super::sagging_twin::dispatch`]) in place of the GPU: the same plan,
//! parameter blocks, dispatch counts and readback.

use std::sync::Arc;

use super::context::GpuContext;
use super::slab::{Dispatch, SlabPlan, plan_slabs};
use super::mask_pipeline::{Bindings, Kernel, MaskKernel, Output};
use super::sagging_twin::{self, PROBE_WORDS, SagBuffers, SagOverrides, SaggingParams};
use crate::config::Scenario;
use crate::error::{Error, Result};
use crate::progress::Progress;
use crate::volume::WorkspaceVolume;

const SHADER: &str = super::shader_source!("sagging.wgsl");

/// Default largest slab, nodes. A node costs the branch and bound, some
/// 10⁴–10⁵ times the straight kernel's work: small slabs keep each dispatch
/// short (no driver watchdog) and the progress bar moving.
pub const DEFAULT_SLAB_POINTS: u64 = 1 << 16;

/// How to run the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SagOptions {
    /// Also write the probe words ([`sagging_twin::Probe`]) of every node.
    pub probe: bool,
    /// Cap on nodes per slab (tests force chunking with a small one).
    pub max_slab_points: Option<u64>,
}

/// One slab's dispatch of the heavy-cable kernel.
pub type SagDispatch = Dispatch<SaggingParams>;

/// Everything the shader got and wrote over a run: the override constant
/// and each slab's dispatch with its readback.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SagRawRun {
    pub overrides: SagOverrides,
    pub slabs: Vec<(SagDispatch, SagBuffers)>,
}

/// The slabs of `scenario`'s grid on a device with `limits`.
pub fn plan(scenario: &Scenario, limits: &wgpu::Limits, options: SagOptions) -> Result<SlabPlan> {
    let buffer_limit = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
    // The probe takes 16 bytes a node; `plan_slabs` counts masks at one.
    let by_probe = if options.probe { buffer_limit / (4 * PROBE_WORDS as u64) } else { u64::MAX };
    let cap = [DEFAULT_SLAB_POINTS, by_probe, options.max_slab_points.unwrap_or(u64::MAX)].into_iter().min().unwrap_or(DEFAULT_SLAB_POINTS);
    plan_slabs(&scenario.grid, limits, false, Some(cap))
}

/// The dispatches of `plan`'s slabs in order, from the whole-grid
/// parameters `base`.
pub fn dispatches(plan: &SlabPlan, nx: u64, base: &SaggingParams, max_groups: u64) -> Vec<SagDispatch> {
    super::slab::dispatches(plan, nx, base, max_groups)
}

fn prepare(scenario: &Scenario, options: SagOptions, limits: &wgpu::Limits) -> Result<(SlabPlan, Vec<SagDispatch>)> {
    if scenario.robot.model() != crate::physics::RigModel::FourHeavy {
        return Err(Error::Internal("the heavy-cable kernel was given straight massless cables".into()));
    }
    let plan = plan(scenario, limits, options)?;
    let base = SaggingParams::new(scenario);
    let dispatches = dispatches(&plan, scenario.grid.nx as u64, &base, limits.max_compute_workgroups_per_dimension as u64);
    Ok((plan, dispatches))
}

/// Copy a slab's mask bytes (little-endian words: byte n is node n) into
/// the volume.
fn read_slab(masks: &[u8], dispatch: &SagDispatch, volume: &mut WorkspaceVolume) {
    let first = dispatch.first_node as usize;
    let n = dispatch.params.points as usize;
    volume.data[first..first + n].copy_from_slice(&masks[..n]);
}

/// The CPU twin of [`SaggingPipeline::run`] on a device with `limits`.
pub fn twin_run(scenario: &Scenario, options: SagOptions, limits: &wgpu::Limits) -> Result<(WorkspaceVolume, SagRawRun)> {
    let (_, dispatches) = prepare(scenario, options, limits)?;
    let overrides = SagOverrides { probe: options.probe };
    let mut volume = WorkspaceVolume::zeroed(scenario.grid)?;
    let mut raw = SagRawRun { overrides, slabs: Vec::new() };
    for d in dispatches {
        let buffers = sagging_twin::dispatch_slab(&d.params, overrides, d.workgroups);
        read_slab(bytemuck::cast_slice(&buffers.masks), &d, &mut volume);
        raw.slabs.push((d, buffers));
    }
    Ok((volume, raw))
}

/// The compiled shader and its pipelines, one per override value, compiled
/// on first use.
pub struct SaggingPipeline {
    kernel: Kernel<HeavyCables>,
}

/// The heavy-cable kernel as the host sees it.
pub struct HeavyCables;

impl MaskKernel for HeavyCables {
    type Params = SaggingParams;
    type Overrides = SagOverrides;
    const FILE: &'static str = "sagging.wgsl";
    const SOURCE: &'static str = SHADER;
    const WHAT: &'static str = "heavy-cable";
    /// Binding 2: the probe.
    const BINDINGS: Bindings = Bindings { outputs: 1, inputs: 0 };
}

/// Little-endian bytes as words.
fn words(b: &[u8]) -> Vec<u32> {
    b.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect()
}

impl SaggingPipeline {
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        Ok(SaggingPipeline { kernel: Kernel::new(ctx)? })
    }

    /// Evaluate the scenario's grid; with `keep`, also return every slab's
    /// dispatch and readback.
    pub fn run(&self, ctx: &GpuContext, scenario: &Scenario, options: SagOptions, progress: &dyn Progress, keep: bool) -> Result<(WorkspaceVolume, SagRawRun)> {
        let (plan, dispatches) = prepare(scenario, options, &ctx.limits)?;
        let overrides = SagOverrides { probe: options.probe };
        let mut volume = WorkspaceVolume::zeroed(scenario.grid)?;
        let mut raw = SagRawRun { overrides, slabs: Vec::new() };
        if dispatches.is_empty() {
            return Ok((volume, raw));
        }
        let probe = Output { words: PROBE_WORDS as u64, on: overrides.probe };
        self.kernel.run(ctx, &overrides, plan.slab_points, &dispatches, &[probe], &[], progress, true, |i, masks, outputs| {
            let probe = outputs[0];
            read_slab(masks, &dispatches[i], &mut volume);
            if keep {
                raw.slabs.push((dispatches[i], SagBuffers { masks: words(masks), probe: probe.map(words).unwrap_or_default() }));
            }
            Ok(())
        })?;
        ctx.check("evaluating the grid with heavy cables")?;
        Ok((volume, raw))
    }
}

impl super::GpuBackend {
    /// The heavy-cable pipeline, compiled on first use (straight-cable runs
    /// never pay for it).
    fn sagging_pipeline(&self) -> Result<Arc<SaggingPipeline>> {
        let mut slot = self.sagging.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(p) = slot.as_ref() {
            return Ok(p.clone());
        }
        let p = Arc::new(SaggingPipeline::new(&self.context)?);
        *slot = Some(p.clone());
        Ok(p)
    }

    /// The feasibility bitmask of a scenario with heavy cables
    /// (`cables.linear_density > 0`), in f32 on the GPU.
    pub fn run_sagging(&self, scenario: &Scenario, progress: &dyn Progress) -> Result<WorkspaceVolume> {
        Ok(self.sagging_pipeline()?.run(&self.context, scenario, SagOptions::default(), progress, false)?.0)
    }

    /// [`Self::run_sagging`], also returning everything the shader got and
    /// wrote, slab by slab: what tests hold against the twin.
    pub fn run_sagging_raw(&self, scenario: &Scenario, options: SagOptions, progress: &dyn Progress) -> Result<(WorkspaceVolume, SagRawRun)> {
        self.sagging_pipeline()?.run(&self.context, scenario, options, progress, true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::gpu::twin::WORKGROUP;
    use crate::config::{self, Source};
    use glam::DVec3;

    /// Table 1 with heavy cables on a 13 × 11 × 5 grid: rows of 13 nodes,
    /// so slabs end inside packed mask words and inside workgroups.
    fn scenario() -> Scenario {
        let overrides = ["cables.linear_density=0.05"].map(|o| o.parse().unwrap());
        let mut s = config::load(Source::Default, &overrides).unwrap();
        s.grid = crate::geometry::Grid { nx: 13, ny: 11, nz: 5, spacing: 4.0, origin: DVec3::new(-24.0, -20.0, 1.0) };
        s
    }

    #[test]
    fn twin_runs_cut_into_slabs_equal_one_dispatch_word_for_word() {
        let s = scenario();
        let probe = SagOptions { probe: true, max_slab_points: None };
        let wide = wgpu::Limits::default();
        let (whole, whole_raw) = twin_run(&s, probe, &wide).unwrap();
        assert_eq!(whole_raw.slabs.len(), 1);
        let w = &whole_raw.slabs[0].1;
        assert!(whole.data.iter().filter(|m| **m & 1 != 0).count() > 100);
        let narrow = wgpu::Limits { max_compute_workgroups_per_dimension: 1, ..Default::default() };
        for (limits, cap) in [(&wide, Some(13 * 3)), (&wide, Some(100)), (&wide, Some(301)), (&narrow, Some(600))] {
            let (volume, raw) = twin_run(&s, SagOptions { max_slab_points: cap, ..probe }, limits).unwrap();
            let what = format!("cap {cap:?}, {} workgroups a dimension", limits.max_compute_workgroups_per_dimension);
            assert!(raw.slabs.len() > 1, "{what}");
            let mut next = 0;
            for (d, b) in &raw.slabs {
                let (first, n) = (d.first_node as usize, d.params.points as usize);
                assert_eq!(first, next, "{what}");
                next += n;
                let [gx, gy] = d.workgroups.map(u64::from);
                assert!(gx <= limits.max_compute_workgroups_per_dimension as u64 && gx * gy * WORKGROUP as u64 >= n as u64, "{what}");
                for node in 0..n {
                    assert_eq!(b.mask(node), w.mask(first + node), "{what}: mask of node {}", first + node);
                    assert_eq!(b.probe(node), w.probe(first + node), "{what}: probe of node {}", first + node);
                }
            }
            assert_eq!(next, s.grid.len(), "{what}");
            assert_eq!(volume.data, whole.data, "{what}");
        }
        // Without the probe the masks are the same and the probe is not read.
        let (plain, raw) = twin_run(&s, SagOptions::default(), &wide).unwrap();
        assert_eq!(plain.data, whole.data);
        assert!(raw.slabs[0].1.probe.is_empty());
    }

    #[test]
    fn straight_cables_are_not_given_to_the_heavy_cable_kernel() {
        let mut s = scenario();
        s.robot.cable = crate::cables::CableModel::STRAIGHT;
        let e = twin_run(&s, SagOptions::default(), &wgpu::Limits::default()).unwrap_err().to_string();
        assert!(e.contains("straight"), "{e}");
    }
}
