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
use super::feasibility::{SlabPlan, plan_slabs, slab_cuts};
use super::sagging_twin::{self, PROBE_WORDS, SagBuffers, SagOverrides, SaggingParams};
use crate::config::Scenario;
use crate::error::{Error, Result};
use crate::progress::Progress;
use crate::volume::WorkspaceVolume;

const SHADER: &str = include_str!("../../../shaders/sagging.wgsl");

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

/// One slab's dispatch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagDispatch {
    /// Grid index of the slab's first node.
    pub first_node: u64,
    /// Binding 0 for the slab.
    pub params: SaggingParams,
    /// The `dispatch_workgroups(x, y, 1)` counts.
    pub workgroups: [u32; 2],
}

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
    slab_cuts(plan, nx, max_groups)
        .into_iter()
        .map(|c| SagDispatch { first_node: c.first_node, params: base.for_slab(c.first_row, c.points as u32, c.workgroups[0]), workgroups: c.workgroups })
        .collect()
}

fn prepare(scenario: &Scenario, options: SagOptions, limits: &wgpu::Limits) -> Result<(SlabPlan, Vec<SagDispatch>)> {
    if !scenario.robot.cable.sags() {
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

/// The compiled pipelines, one per override value, compiled on first use.
pub struct SaggingPipeline {
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    pipelines: super::context::PipelineCache<SagOverrides>,
}

struct Slot {
    uniform: wgpu::Buffer,
    masks: wgpu::Buffer,
    masks_staging: wgpu::Buffer,
    probe: wgpu::Buffer,
    probe_staging: Option<wgpu::Buffer>,
    bind_group: wgpu::BindGroup,
}

struct InFlight {
    slot: usize,
    dispatch: SagDispatch,
    submission: wgpu::SubmissionIndex,
}

impl SaggingPipeline {
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let device = &ctx.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("sagging.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only: false }, has_dynamic_offset: false, min_binding_size: None },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("sagging"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<SaggingParams>() as u64),
                    },
                    count: None,
                },
                storage(1),
                storage(2),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("sagging"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        ctx.check("compiling the heavy-cable shader")?;
        Ok(SaggingPipeline { layout, pipeline_layout, module, pipelines: super::context::PipelineCache::new("heavy-cable") })
    }

    fn pipeline(&self, ctx: &GpuContext, overrides: SagOverrides) -> Result<wgpu::ComputePipeline> {
        self.pipelines.get(ctx, &self.pipeline_layout, &self.module, &overrides, &overrides.constants())
    }

    fn slot(&self, ctx: &GpuContext, slab_points: u64, overrides: SagOverrides) -> Slot {
        let device = &ctx.device;
        let buffer = |label, size, usage| device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false });
        let uniform = buffer("sagging params", std::mem::size_of::<SaggingParams>() as u64, wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST);
        let [mask_words, probe_words] = SagBuffers::binding_words(slab_points, overrides);
        let masks = buffer("sagging masks", mask_words * 4, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC);
        let masks_staging = buffer("sagging masks staging", mask_words * 4, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST);
        // Off, the probe is a 16-byte placeholder to bind.
        let probe = buffer("sagging probe", probe_words * 4, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC);
        let probe_staging =
            overrides.probe.then(|| buffer("sagging probe staging", probe_words * 4, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST));
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sagging"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: masks.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: probe.as_entire_binding() },
            ],
        });
        Slot { uniform, masks, masks_staging, probe, probe_staging, bind_group }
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
        let pipeline = self.pipeline(ctx, overrides)?;
        let slots = [self.slot(ctx, plan.slab_points, overrides), self.slot(ctx, plan.slab_points, overrides)];
        ctx.check("allocating slab buffers")?;
        progress.set_length(plan.slabs);
        let mut kept = keep.then_some(&mut raw.slabs);
        let mut pending: Option<InFlight> = None;
        for (slab, dispatch) in dispatches.iter().enumerate() {
            let slot_index = slab % 2;
            let slot = &slots[slot_index];
            let points = dispatch.params.points as u64;
            ctx.queue.write_buffer(&slot.uniform, 0, bytemuck::bytes_of(&dispatch.params));
            let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("sagging slab") });
            {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("sagging"), timestamp_writes: None });
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &slot.bind_group, &[]);
                pass.dispatch_workgroups(dispatch.workgroups[0], dispatch.workgroups[1], 1);
            }
            encoder.copy_buffer_to_buffer(&slot.masks, 0, &slot.masks_staging, 0, points.div_ceil(4) * 4);
            if let Some(staging) = &slot.probe_staging {
                encoder.copy_buffer_to_buffer(&slot.probe, 0, staging, 0, points * 4 * PROBE_WORDS as u64);
            }
            let submission = ctx.queue.submit([encoder.finish()]);
            // While this slab computes, copy out the previous one.
            if let Some(done) = pending.take() {
                read_back(ctx, &slots[done.slot], &done, &mut volume, kept.as_deref_mut())?;
                progress.inc(1);
            }
            pending = Some(InFlight { slot: slot_index, dispatch: *dispatch, submission });
        }
        if let Some(done) = pending.take() {
            read_back(ctx, &slots[done.slot], &done, &mut volume, kept)?;
            progress.inc(1);
        }
        ctx.check("evaluating the grid with heavy cables")?;
        Ok((volume, raw))
    }
}

/// Map a slot's staging buffers once its submission is done, copy the
/// masks into the volume and, when `kept`, keep the slab's words.
fn read_back(ctx: &GpuContext, slot: &Slot, slab: &InFlight, volume: &mut WorkspaceVolume, kept: Option<&mut Vec<(SagDispatch, SagBuffers)>>) -> Result<()> {
    let n = slab.dispatch.params.points as u64;
    let mask_bytes = n.div_ceil(4) * 4;
    let probe_bytes = n * 4 * PROBE_WORDS as u64;
    ctx.map_read(&slot.masks_staging, mask_bytes, slab.submission.clone())?;
    if let Some(p) = &slot.probe_staging {
        ctx.map_read(p, probe_bytes, slab.submission.clone())?;
    }
    {
        let masks = slot.masks_staging.slice(..mask_bytes).get_mapped_range().map_err(|e| Error::Gpu(format!("{e}")))?;
        read_slab(&masks, &slab.dispatch, volume);
        if let Some(kept) = kept {
            let words = |b: &[u8]| b.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect::<Vec<u32>>();
            let probe = match &slot.probe_staging {
                Some(p) => words(&p.slice(..probe_bytes).get_mapped_range().map_err(|e| Error::Gpu(format!("{e}")))?),
                None => Vec::new(),
            };
            kept.push((slab.dispatch, SagBuffers { masks: words(&masks), probe }));
        }
    }
    slot.masks_staging.unmap();
    if let Some(p) = &slot.probe_staging {
        p.unmap();
    }
    Ok(())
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
