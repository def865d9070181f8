//! The host side every mask kernel shares (the four-cable, heavy-cable and
//! m-cable shaders): a shader with a uniform parameter block (binding 0),
//! packed masks (binding 1, four nodes a word), per-node outputs of a few
//! words a node (bindings 2, 3, …, a 16-byte placeholder each when off) and
//! read-only inputs after them, run slab by slab with two buffer sets
//! alternating, so the GPU computes slab s+1 while the host copies slab s,
//! one progress tick a slab. The pipelines (one per override value) live
//! in the caller's [`PipelineCache`].

use super::context::{GpuContext, PipelineCache};
use super::slab::{Dispatch, SlabParams};
use crate::error::{Error, Result};
use crate::progress::Progress;

/// One slab to dispatch: its parameter block, workgroup counts and nodes.
pub struct SlabJob<'a> {
    pub params: &'a [u8],
    pub workgroups: [u32; 2],
    pub points: u64,
}

/// One per-node output binding: `words` 4-byte words a node, written by the
/// pipeline only when `on` (else bound as a placeholder, not read back).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Output {
    pub words: u64,
    pub on: bool,
}

/// A kernel's bindings after the masks: its per-node outputs, then its
/// read-only inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bindings {
    pub outputs: usize,
    pub inputs: usize,
}

/// A compiled shader module with its layouts.
pub struct MaskPipeline {
    label: &'static str,
    bindings: Bindings,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
}

/// A buffer the shader writes and, when it is read back, its staging copy.
struct Written {
    storage: wgpu::Buffer,
    staging: Option<wgpu::Buffer>,
}

struct Slot {
    uniform: wgpu::Buffer,
    masks: Written,
    outputs: Vec<Written>,
    bind_group: wgpu::BindGroup,
}

impl MaskPipeline {
    /// Compile `source` (what `what` names in errors) with a parameter block
    /// of `params_size` bytes and `bindings` after the masks.
    pub fn new(ctx: &GpuContext, label: &'static str, source: &'static str, params_size: u64, bindings: Bindings, what: &str) -> Result<Self> {
        let device = &ctx.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some(label), source: wgpu::ShaderSource::Wgsl(source.into()) });
        let storage = |binding, read_only| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only }, has_dynamic_offset: false, min_binding_size: None },
            count: None,
        };
        let mut entries = vec![wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: wgpu::BufferSize::new(params_size) },
            count: None,
        }];
        entries.extend((0..=bindings.outputs).map(|k| storage(1 + k as u32, false)));
        entries.extend((0..bindings.inputs).map(|k| storage((2 + bindings.outputs + k) as u32, true)));
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries: &entries });
        let pipeline_layout =
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some(label), bind_group_layouts: &[Some(&layout)], immediate_size: 0 });
        ctx.check(&format!("compiling the {what} shader"))?;
        Ok(MaskPipeline { label, bindings, layout, pipeline_layout, module })
    }

    /// The pipeline of `key`'s override `constants`, from `cache`.
    pub fn pipeline<K: std::hash::Hash + Eq + Clone>(&self, ctx: &GpuContext, cache: &PipelineCache<K>, key: &K, constants: &[(&str, f64)]) -> Result<wgpu::ComputePipeline> {
        cache.get(ctx, &self.pipeline_layout, &self.module, key, constants)
    }

    fn slot(&self, ctx: &GpuContext, params_size: u64, slab_points: u64, outputs: &[Output], inputs: &[&wgpu::Buffer], read_back: bool) -> Slot {
        let device = &ctx.device;
        let buffer = |label, size, usage| device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false });
        let written = |label: &'static str, bytes: u64, read: bool| Written {
            storage: buffer(label, bytes, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC),
            staging: read.then(|| buffer(label, bytes, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST)),
        };
        let uniform = buffer("params", params_size, wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST);
        let masks = written("masks", slab_points.div_ceil(4) * 4, read_back);
        // An output that is off is a 16-byte placeholder to bind.
        let outputs: Vec<Written> =
            outputs.iter().map(|o| written("per-node output", if o.on { slab_points * o.words * 4 } else { 16 }, read_back && o.on)).collect();
        let mut entries = vec![wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() }, wgpu::BindGroupEntry {
            binding: 1,
            resource: masks.storage.as_entire_binding(),
        }];
        entries.extend(outputs.iter().enumerate().map(|(k, o)| wgpu::BindGroupEntry { binding: 2 + k as u32, resource: o.storage.as_entire_binding() }));
        entries.extend(inputs.iter().enumerate().map(|(k, b)| wgpu::BindGroupEntry { binding: (2 + outputs.len() + k) as u32, resource: b.as_entire_binding() }));
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(self.label), layout: &self.layout, entries: &entries });
        Slot { uniform, masks, outputs, bind_group }
    }

    /// Run `jobs` in order on `pipeline` in slots of `slab_points` nodes
    /// with `outputs` (one per output binding) and `inputs` (one per input
    /// binding). With `read_back`, after each slab `read(index, mask bytes,
    /// output bytes)` gets the slab's first ⌈points/4⌉ mask words and, for
    /// each output that is on, its first points·words words, as little-endian
    /// bytes; without, nothing is copied out and the run ends when the last
    /// slab is computed (timing the kernel alone).
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        &self,
        ctx: &GpuContext,
        pipeline: &wgpu::ComputePipeline,
        slab_points: u64,
        outputs: &[Output],
        inputs: &[&wgpu::Buffer],
        jobs: &[SlabJob<'_>],
        progress: &dyn Progress,
        read_back: bool,
        mut read: impl FnMut(usize, &[u8], &[Option<&[u8]>]) -> Result<()>,
    ) -> Result<()> {
        if outputs.len() != self.bindings.outputs || inputs.len() != self.bindings.inputs {
            return Err(Error::Internal(format!("the {} kernel was given {} outputs and {} inputs for its {:?}", self.label, outputs.len(), inputs.len(), self.bindings)));
        }
        let Some(first) = jobs.first() else { return Ok(()) };
        let params_size = first.params.len() as u64;
        let slots = [0, 1].map(|_| self.slot(ctx, params_size, slab_points, outputs, inputs, read_back));
        ctx.check("allocating slab buffers")?;
        progress.set_length(jobs.len() as u64);
        let sizes = |n: u64| -> Vec<u64> { std::iter::once(n.div_ceil(4) * 4).chain(outputs.iter().map(|o| n * o.words * 4)).collect() };
        let mut pending: Option<(usize, wgpu::SubmissionIndex)> = None;
        let mut copy_out = |index: usize, submission: wgpu::SubmissionIndex| -> Result<()> {
            let slot = &slots[index % 2];
            let bytes = sizes(jobs[index].points);
            let written: Vec<&Written> = std::iter::once(&slot.masks).chain(&slot.outputs).collect();
            for (w, &n) in written.iter().zip(&bytes) {
                if let Some(s) = &w.staging {
                    ctx.map_read(s, n, submission.clone())?;
                }
            }
            {
                let mut views = Vec::with_capacity(written.len());
                for (w, &n) in written.iter().zip(&bytes) {
                    views.push(match &w.staging {
                        Some(s) => Some(s.slice(..n).get_mapped_range().map_err(|e| Error::Gpu(format!("{e}")))?),
                        None => None,
                    });
                }
                let outs: Vec<Option<&[u8]>> = views[1..].iter().map(|v| v.as_deref()).collect();
                read(index, views[0].as_deref().unwrap_or_default(), &outs)?;
            }
            for w in &written {
                if let Some(s) = &w.staging {
                    s.unmap();
                }
            }
            progress.inc(1);
            Ok(())
        };
        let mut last = None;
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
            let bytes = sizes(job.points);
            for (w, &n) in std::iter::once(&slot.masks).chain(&slot.outputs).zip(&bytes) {
                if let Some(staging) = &w.staging {
                    encoder.copy_buffer_to_buffer(&w.storage, 0, staging, 0, n);
                }
            }
            let submission = ctx.queue.submit([encoder.finish()]);
            if !read_back {
                progress.inc(1);
                last = Some(submission);
                continue;
            }
            // While this slab computes, copy out the previous one.
            if let Some((done, s)) = pending.take() {
                copy_out(done, s)?;
            }
            pending = Some((index, submission));
        }
        if let Some((done, s)) = pending.take() {
            copy_out(done, s)?;
        }
        if let Some(s) = last {
            ctx.wait(s)?;
        }
        Ok(())
    }
}

/// What a mask kernel is to the host: its shader, parameter block, override
/// constants and bindings. [`Kernel`] compiles it and runs it on the one
/// slab loop of [`MaskPipeline`].
pub trait MaskKernel {
    /// The uniform parameter block (binding 0), as the shader and its CPU
    /// twin read it.
    type Params: SlabParams;
    /// The pipeline-creation constants: one pipeline is compiled per value.
    type Overrides: PipelineConstants;
    /// The shader's file name, for labels.
    const FILE: &'static str;
    /// Its source with the prelude joined in front ([`super::shader_source`]).
    const SOURCE: &'static str;
    /// What errors call it ("compiling the … shader").
    const WHAT: &'static str;
    /// Its bindings after the masks.
    const BINDINGS: Bindings;
}

/// A kernel's override constants (WGSL `override`), one pipeline per value.
pub trait PipelineConstants: std::hash::Hash + Eq + Clone {
    /// The constants by their WGSL names.
    fn constants(&self) -> Vec<(&'static str, f64)>;
}

/// A compiled [`MaskKernel`] and its pipelines, one per override value,
/// compiled on first use.
pub struct Kernel<K: MaskKernel> {
    base: MaskPipeline,
    pipelines: PipelineCache<K::Overrides>,
}

impl<K: MaskKernel> Kernel<K> {
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let base = MaskPipeline::new(ctx, K::FILE, K::SOURCE, std::mem::size_of::<K::Params>() as u64, K::BINDINGS, K::WHAT)?;
        Ok(Kernel { base, pipelines: PipelineCache::new(K::WHAT) })
    }

    /// The pipeline of `overrides`, compiled on first use.
    pub fn pipeline(&self, ctx: &GpuContext, overrides: &K::Overrides) -> Result<wgpu::ComputePipeline> {
        self.base.pipeline(ctx, &self.pipelines, overrides, &overrides.constants())
    }

    /// [`MaskPipeline::run`] of `dispatches` on the pipeline of `overrides`.
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        &self,
        ctx: &GpuContext,
        overrides: &K::Overrides,
        slab_points: u64,
        dispatches: &[Dispatch<K::Params>],
        outputs: &[Output],
        inputs: &[&wgpu::Buffer],
        progress: &dyn Progress,
        read_back: bool,
        read: impl FnMut(usize, &[u8], &[Option<&[u8]>]) -> Result<()>,
    ) -> Result<()> {
        let pipeline = self.pipeline(ctx, overrides)?;
        let jobs: Vec<SlabJob<'_>> =
            dispatches.iter().map(|d| SlabJob { params: bytemuck::bytes_of(&d.params), workgroups: d.workgroups, points: d.params.points() as u64 }).collect();
        self.base.run(ctx, &pipeline, slab_points, outputs, inputs, &jobs, progress, read_back, read)
    }
}
