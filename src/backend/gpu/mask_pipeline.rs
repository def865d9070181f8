//! The host side the heavy-cable and m-cable pipelines share: a shader with
//! a uniform parameter block (binding 0), packed masks (binding 1, four
//! nodes a word) and one more per-node output (binding 2, a 16-byte
//! placeholder when off), run slab by slab with two buffer sets
//! alternating, so the GPU computes slab s+1 while the host copies slab s,
//! one progress tick a slab.

use super::context::{GpuContext, PipelineCache};
use crate::error::{Error, Result};
use crate::progress::Progress;

/// One slab to dispatch: its parameter block, workgroup counts and nodes.
pub struct SlabJob<'a> {
    pub params: &'a [u8],
    pub workgroups: [u32; 2],
    pub points: u64,
}

/// How large a slot's bindings are: slabs of at most `slab_points` nodes,
/// binding 2 `extra_words` words a node (0: off).
#[derive(Debug, Clone, Copy)]
pub struct SlotSize {
    pub slab_points: u64,
    pub extra_words: u64,
}

/// A compiled shader module with its layouts; its pipelines (one per
/// override value) live in the caller's [`PipelineCache`].
pub struct MaskPipeline {
    label: &'static str,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
}

struct Slot {
    uniform: wgpu::Buffer,
    masks: wgpu::Buffer,
    masks_staging: wgpu::Buffer,
    extra: wgpu::Buffer,
    extra_staging: Option<wgpu::Buffer>,
    bind_group: wgpu::BindGroup,
}

impl MaskPipeline {
    /// Compile `source` (what `what` names in errors) with a parameter block
    /// of `params_size` bytes.
    pub fn new(ctx: &GpuContext, label: &'static str, source: &'static str, params_size: u64, what: &str) -> Result<Self> {
        let device = &ctx.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some(label), source: wgpu::ShaderSource::Wgsl(source.into()) });
        let storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only: false }, has_dynamic_offset: false, min_binding_size: None },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: wgpu::BufferSize::new(params_size) },
                    count: None,
                },
                storage(1),
                storage(2),
            ],
        });
        let pipeline_layout =
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some(label), bind_group_layouts: &[Some(&layout)], immediate_size: 0 });
        ctx.check(&format!("compiling the {what} shader"))?;
        Ok(MaskPipeline { label, layout, pipeline_layout, module })
    }

    /// The pipeline of `key`'s override `constants`, from `cache`.
    pub fn pipeline<K: std::hash::Hash + Eq + Clone>(&self, ctx: &GpuContext, cache: &PipelineCache<K>, key: &K, constants: &[(&str, f64)]) -> Result<wgpu::ComputePipeline> {
        cache.get(ctx, &self.pipeline_layout, &self.module, key, constants)
    }

    fn slot(&self, ctx: &GpuContext, params_size: u64, slab_points: u64, extra_words: u64) -> Slot {
        let device = &ctx.device;
        let buffer = |label, size, usage| device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false });
        let uniform = buffer("params", params_size, wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST);
        let mask_words = slab_points.div_ceil(4);
        let masks = buffer("masks", mask_words * 4, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC);
        let masks_staging = buffer("masks staging", mask_words * 4, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST);
        // Off, binding 2 is a 16-byte placeholder to bind.
        let extra_size = if extra_words > 0 { slab_points * extra_words * 4 } else { 16 };
        let extra = buffer("per-node output", extra_size, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC);
        let extra_staging = (extra_words > 0).then(|| buffer("per-node output staging", extra_size, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST));
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(self.label),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: masks.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: extra.as_entire_binding() },
            ],
        });
        Slot { uniform, masks, masks_staging, extra, extra_staging, bind_group }
    }

    /// Run `jobs` in order on `pipeline` in slots of `size`. After
    /// each slab `read(index, mask bytes, binding 2's bytes)` gets the
    /// slab's first ⌈points/4⌉ mask words and, when on, its first
    /// points·extra_words words, as little-endian bytes.
    pub fn run(
        &self,
        ctx: &GpuContext,
        pipeline: &wgpu::ComputePipeline,
        size: SlotSize,
        jobs: &[SlabJob<'_>],
        progress: &dyn Progress,
        mut read: impl FnMut(usize, &[u8], Option<&[u8]>) -> Result<()>,
    ) -> Result<()> {
        let Some(first) = jobs.first() else { return Ok(()) };
        let SlotSize { slab_points, extra_words } = size;
        let params_size = first.params.len() as u64;
        let slots = [self.slot(ctx, params_size, slab_points, extra_words), self.slot(ctx, params_size, slab_points, extra_words)];
        ctx.check("allocating slab buffers")?;
        progress.set_length(jobs.len() as u64);
        let mut pending: Option<(usize, wgpu::SubmissionIndex)> = None;
        let mut read_back = |index: usize, submission: wgpu::SubmissionIndex| -> Result<()> {
            let slot = &slots[index % 2];
            let n = jobs[index].points;
            let (mask_bytes, extra_bytes) = (n.div_ceil(4) * 4, n * extra_words * 4);
            ctx.map_read(&slot.masks_staging, mask_bytes, submission.clone())?;
            if let Some(s) = &slot.extra_staging {
                ctx.map_read(s, extra_bytes, submission)?;
            }
            {
                let masks = slot.masks_staging.slice(..mask_bytes).get_mapped_range().map_err(|e| Error::Gpu(format!("{e}")))?;
                let extra = match &slot.extra_staging {
                    Some(s) => Some(s.slice(..extra_bytes).get_mapped_range().map_err(|e| Error::Gpu(format!("{e}")))?),
                    None => None,
                };
                read(index, &masks, extra.as_deref())?;
            }
            slot.masks_staging.unmap();
            if let Some(s) = &slot.extra_staging {
                s.unmap();
            }
            progress.inc(1);
            Ok(())
        };
        for (index, job) in jobs.iter().enumerate() {
            let slot = &slots[index % 2];
            ctx.queue.write_buffer(&slot.uniform, 0, job.params);
            let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(self.label) });
            {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(self.label), timestamp_writes: None });
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &slot.bind_group, &[]);
                pass.dispatch_workgroups(job.workgroups[0], job.workgroups[1], 1);
            }
            encoder.copy_buffer_to_buffer(&slot.masks, 0, &slot.masks_staging, 0, job.points.div_ceil(4) * 4);
            if let Some(staging) = &slot.extra_staging {
                encoder.copy_buffer_to_buffer(&slot.extra, 0, staging, 0, job.points * extra_words * 4);
            }
            let submission = ctx.queue.submit([encoder.finish()]);
            // While this slab computes, copy out the previous one.
            if let Some((done, s)) = pending.take() {
                read_back(done, s)?;
            }
            pending = Some((index, submission));
        }
        if let Some((done, s)) = pending.take() {
            read_back(done, s)?;
        }
        Ok(())
    }
}
