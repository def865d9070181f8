//! The feasibility compute pipeline: slab planning, dispatch and readback.
//!
//! A grid is cut into slabs of whole rows small enough for the device's
//! buffer-binding, buffer-size and dispatch limits (and for a fixed memory
//! footprint). Two sets of buffers alternate, so the GPU computes slab s+1
//! while the host copies slab s out of its staging buffer.

use std::time::Instant;

use crate::progress::Progress;

use super::context::GpuContext;
use super::twin::{self, FeasibilityParams};
use crate::config::Scenario;
use crate::error::{Error, Result};
use crate::geometry::Grid;
use crate::volume::{NodeMaps, WorkspaceVolume, allocate_zeroed};

const SHADER: &str = include_str!("../../../shaders/feasibility.wgsl");
const WORKGROUP: u64 = 256;

/// Default largest slab, nodes: 64 MiB of margin or 16 MiB of masks per
/// buffer, and enough slabs on big grids for a useful progress bar.
pub const DEFAULT_SLAB_POINTS: u64 = 1 << 24;

/// How to run the pipeline (the acceleration-set volume comes with any
/// scenario that configures a set).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GpuOptions {
    /// Also compute the dynamic capacity margin volume.
    pub margin: bool,
    /// Set bit 7, the isotropic dynamic workspace.
    pub isotropic: bool,
    /// Also compute the capability (a_max) and limit-code volumes.
    pub capability: bool,
    /// Cap on nodes per slab (tests force chunking with a small one).
    pub max_slab_points: Option<u64>,
    /// Skip readback (benchmarks time the dispatches alone this way).
    pub skip_readback: bool,
}

/// How a grid is cut into slabs of whole rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SlabPlan {
    pub rows: u64,
    pub rows_per_slab: u64,
    pub slabs: u64,
    /// Nodes in a full slab.
    pub slab_points: u64,
}

/// Plan slabs for `grid` under the device `limits`.
pub fn plan_slabs(grid: &Grid, limits: &wgpu::Limits, wide_outputs: bool, max_slab_points: Option<u64>) -> Result<SlabPlan> {
    let nx = grid.nx as u64;
    let rows = (grid.ny * grid.nz) as u64;
    if rows > u32::MAX as u64 {
        return Err(Error::Invalid(format!("the GPU backend indexes rows with 32 bits; this grid has {rows} rows (ny·nz)")));
    }
    // Masks take ~1 byte per node (4 per word); margins, capability and aux
    // words 4 (each its own buffer).
    let bytes_per_point = if wide_outputs { 4 } else { 1 };
    let buffer_limit = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
    let by_buffers = buffer_limit / bytes_per_point;
    let max_groups = limits.max_compute_workgroups_per_dimension as u64;
    let by_dispatch = max_groups * max_groups * WORKGROUP;
    // The shader's index arithmetic is exact below 2^24 nodes per slab.
    let cap = [DEFAULT_SLAB_POINTS, by_buffers, by_dispatch, 1 << 24, max_slab_points.unwrap_or(u64::MAX)]
        .into_iter()
        .min()
        .unwrap_or(DEFAULT_SLAB_POINTS)
        // Keep whole words of packed masks.
        & !3;
    if nx > cap {
        return Err(Error::Invalid(format!(
            "a grid row of {nx} nodes exceeds the GPU backend's slab of at most {cap} nodes (its index arithmetic stops at 2^24 nodes, device buffers at {buffer_limit} bytes); use fewer nodes along x, or --backend cpu"
        )));
    }
    let rows_per_slab = (cap / nx).max(1);
    let slabs = rows.div_ceil(rows_per_slab).max(1);
    Ok(SlabPlan { rows, rows_per_slab, slabs, slab_points: rows_per_slab * nx })
}

/// The shader's outputs switched on (its override constants); each
/// combination is its own pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Outputs {
    margin: bool,
    isotropic: bool,
    capability: bool,
    set: bool,
}

impl Outputs {
    /// Whether any 4-byte-per-node buffer is written.
    fn wide(&self) -> bool {
        self.margin || self.capability || self.set
    }
}

/// The compiled pipelines: the common ones at start-up, others on first use.
pub struct FeasibilityPipeline {
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    pipelines: std::sync::Mutex<std::collections::HashMap<Outputs, wgpu::ComputePipeline>>,
}

/// Timings of one run, s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GpuTimings {
    pub slabs: u64,
    /// From the first submit to the last slab copied out.
    pub total_s: f64,
}

/// A run's output.
pub struct GpuOutput {
    pub volume: WorkspaceVolume,
    /// The maps asked for (never `winch`: see [`crate::backend::cpu::winch`]).
    pub maps: NodeMaps,
    pub timings: GpuTimings,
}

/// A 4-byte-per-node output buffer and its staging copy (absent when off).
struct WideOutput {
    storage: wgpu::Buffer,
    staging: Option<wgpu::Buffer>,
}

struct Slot {
    uniform: wgpu::Buffer,
    masks: wgpu::Buffer,
    masks_staging: wgpu::Buffer,
    margins: WideOutput,
    capability: WideOutput,
    aux: WideOutput,
    bind_group: wgpu::BindGroup,
}

/// A slab submitted to the GPU whose results are not yet copied out.
struct InFlight {
    slot: usize,
    first_node: usize,
    points: usize,
    submission: wgpu::SubmissionIndex,
}

impl FeasibilityPipeline {
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let device = &ctx.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("feasibility.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let storage = |binding, read_only| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("feasibility"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<FeasibilityParams>() as u64),
                    },
                    count: None,
                },
                storage(1, false),
                storage(2, false),
                storage(3, false),
                storage(4, false),
                storage(5, true),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("feasibility"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let compiled = FeasibilityPipeline { layout, pipeline_layout, module, pipelines: Default::default() };
        // The two pipelines every volume and section run uses.
        for margin in [false, true] {
            compiled.pipeline(ctx, Outputs { margin, isotropic: false, capability: false, set: false })?;
        }
        Ok(compiled)
    }

    /// The pipeline for `outputs`, compiled on first use.
    fn pipeline(&self, ctx: &GpuContext, outputs: Outputs) -> Result<wgpu::ComputePipeline> {
        let mut cache = self.pipelines.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(p) = cache.get(&outputs) {
            return Ok(p.clone());
        }
        let flag = |on: bool| if on { 1.0 } else { 0.0 };
        let constants = [
            ("WRITE_MARGIN", flag(outputs.margin)),
            ("ISOTROPIC", flag(outputs.isotropic)),
            ("WRITE_CAPABILITY", flag(outputs.capability)),
            ("WRITE_SET", flag(outputs.set)),
        ];
        let pipeline = ctx.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("feasibility"),
            layout: Some(&self.pipeline_layout),
            module: &self.module,
            entry_point: Some("main"),
            compilation_options: wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() },
            cache: None,
        });
        ctx.check("compiling the feasibility shader")?;
        cache.insert(outputs, pipeline.clone());
        Ok(pipeline)
    }

    fn slot(&self, ctx: &GpuContext, slab_points: u64, outputs: Outputs, set_offsets: &wgpu::Buffer) -> Slot {
        let device = &ctx.device;
        let mask_bytes = slab_points.div_ceil(4) * 4;
        let buffer = |label, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false })
        };
        let uniform = buffer(
            "params",
            std::mem::size_of::<FeasibilityParams>() as u64,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let masks = buffer("masks", mask_bytes, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC);
        let masks_staging = buffer("masks staging", mask_bytes, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST);
        // Outputs that are off get a 16-byte placeholder to bind.
        let wide = |label: &'static str, on: bool| {
            let bytes = if on { slab_points * 4 } else { 16 };
            WideOutput {
                storage: buffer(label, bytes, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC),
                staging: on.then(|| buffer(label, bytes, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST)),
            }
        };
        let margins = wide("margins", outputs.margin);
        let capability = wide("capability", outputs.capability);
        let aux = wide("aux", outputs.capability || outputs.set);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("feasibility"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: masks.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: margins.storage.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: capability.storage.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 4, resource: aux.storage.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 5, resource: set_offsets.as_entire_binding() },
            ],
        });
        Slot { uniform, masks, masks_staging, margins, capability, aux, bind_group }
    }

    /// Evaluate the scenario's grid.
    pub fn run(&self, ctx: &GpuContext, scenario: &Scenario, options: GpuOptions, progress: &dyn Progress) -> Result<GpuOutput> {
        let grid = scenario.grid;
        let offsets = twin::set_offsets_f32(scenario);
        let outputs = Outputs { margin: options.margin, isotropic: options.isotropic, capability: options.capability, set: !offsets.is_empty() };
        let plan = plan_slabs(&grid, &ctx.limits, outputs.wide(), options.max_slab_points)?;
        let mut volume = WorkspaceVolume::zeroed(grid)?;
        let zeroed_f32 = |on: bool| if on { allocate_zeroed::<f32>(grid.len()).map(Some) } else { Ok(None) };
        let zeroed_u8 = |on: bool| if on { allocate_zeroed::<u8>(grid.len()).map(Some) } else { Ok(None) };
        let mut maps = NodeMaps {
            margin: zeroed_f32(outputs.margin)?,
            capability: zeroed_f32(outputs.capability)?,
            limit: zeroed_u8(outputs.capability)?,
            set: zeroed_u8(outputs.set)?,
            winch: None,
        };
        if grid.is_empty() {
            return Ok(GpuOutput { volume, maps, timings: GpuTimings::default() });
        }
        let base = FeasibilityParams::new(scenario, offsets.len());
        let pipeline = self.pipeline(ctx, outputs)?;
        let mut offset_data: Vec<[f32; 4]> = offsets.iter().map(|o| [o.x, o.y, o.z, 0.0]).collect();
        if offset_data.is_empty() {
            offset_data.push([0.0; 4]);
        }
        let set_buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("set offsets"),
            size: (offset_data.len() * 16) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        ctx.queue.write_buffer(&set_buffer, 0, bytemuck::cast_slice(&offset_data));
        let slots = [self.slot(ctx, plan.slab_points, outputs, &set_buffer), self.slot(ctx, plan.slab_points, outputs, &set_buffer)];
        ctx.check("allocating slab buffers")?;
        let max_groups = ctx.limits.max_compute_workgroups_per_dimension as u64;
        let mass = scenario.robot.mass;
        progress.set_length(plan.slabs);

        let t0 = Instant::now();
        let mut pending: Option<InFlight> = None;
        let mut last_submission = None;
        for slab in 0..plan.slabs {
            let slot_index = (slab % 2) as usize;
            let slot = &slots[slot_index];
            let first_row = slab * plan.rows_per_slab;
            let rows = plan.rows_per_slab.min(plan.rows - first_row);
            let points = rows * grid.nx as u64;
            let groups = points.div_ceil(WORKGROUP);
            let groups_x = groups.min(max_groups);
            let groups_y = groups.div_ceil(groups_x);
            let params = base.for_slab(first_row, points as u32, groups_x as u32);
            ctx.queue.write_buffer(&slot.uniform, 0, bytemuck::bytes_of(&params));
            let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("slab") });
            {
                let mut pass =
                    encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("feasibility"), timestamp_writes: None });
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &slot.bind_group, &[]);
                pass.dispatch_workgroups(groups_x as u32, groups_y as u32, 1);
            }
            if !options.skip_readback {
                encoder.copy_buffer_to_buffer(&slot.masks, 0, &slot.masks_staging, 0, points.div_ceil(4) * 4);
                for out in [&slot.margins, &slot.capability, &slot.aux] {
                    if let Some(staging) = &out.staging {
                        encoder.copy_buffer_to_buffer(&out.storage, 0, staging, 0, points * 4);
                    }
                }
            }
            let submission = ctx.queue.submit([encoder.finish()]);
            last_submission = Some(submission.clone());
            // While this slab computes, copy out the previous one.
            if let Some(done) = pending.take() {
                read_back(ctx, &slots[done.slot], &done, mass, &mut volume, &mut maps)?;
                progress.inc(1);
            }
            let in_flight = InFlight { slot: slot_index, first_node: (first_row * grid.nx as u64) as usize, points: points as usize, submission };
            if options.skip_readback {
                progress.inc(1);
            } else {
                pending = Some(in_flight);
            }
        }
        if let Some(done) = pending.take() {
            read_back(ctx, &slots[done.slot], &done, mass, &mut volume, &mut maps)?;
            progress.inc(1);
        }
        if options.skip_readback {
            if let Some(s) = last_submission {
                ctx.wait(s)?;
            }
        }
        ctx.check("evaluating the grid")?;
        Ok(GpuOutput { volume, maps, timings: GpuTimings { slabs: plan.slabs, total_s: t0.elapsed().as_secs_f64() } })
    }
}

/// Map a slot's staging buffers and copy the slab into the host volumes:
/// static margins become a_max ([`twin::capability_from_margin`]), aux words
/// the limit code (bits 0–7) and the set bit (bit 8).
fn read_back(ctx: &GpuContext, slot: &Slot, slab: &InFlight, mass: f64, volume: &mut WorkspaceVolume, maps: &mut NodeMaps) -> Result<()> {
    let n = slab.points;
    let range = slab.first_node..slab.first_node + n;
    let mask_bytes = (n as u64).div_ceil(4) * 4;
    with_mapped(ctx, &slot.masks_staging, mask_bytes, slab, |view| volume.data[range.clone()].copy_from_slice(&view[..n]))?;
    let words = |bytes: &[u8]| bytes.chunks_exact(4).map(|b| [b[0], b[1], b[2], b[3]]).collect::<Vec<[u8; 4]>>();
    if let (Some(staging), Some(margin)) = (&slot.margins.staging, maps.margin.as_mut()) {
        with_mapped(ctx, staging, n as u64 * 4, slab, |view| {
            for (value, w) in margin[range.clone()].iter_mut().zip(words(view)) {
                *value = f32::from_le_bytes(w);
            }
        })?;
    }
    if let (Some(staging), Some(capability)) = (&slot.capability.staging, maps.capability.as_mut()) {
        with_mapped(ctx, staging, n as u64 * 4, slab, |view| {
            for (value, w) in capability[range.clone()].iter_mut().zip(words(view)) {
                *value = twin::capability_from_margin(f32::from_le_bytes(w), mass);
            }
        })?;
    }
    if let Some(staging) = &slot.aux.staging {
        with_mapped(ctx, staging, n as u64 * 4, slab, |view| {
            let aux: Vec<u32> = words(view).into_iter().map(u32::from_le_bytes).collect();
            if let Some(limit) = maps.limit.as_mut() {
                for (value, a) in limit[range.clone()].iter_mut().zip(&aux) {
                    *value = (a & 0xff) as u8;
                }
            }
            if let Some(set) = maps.set.as_mut() {
                for (value, a) in set[range.clone()].iter_mut().zip(&aux) {
                    *value = ((a >> 8) & 1) as u8;
                }
            }
        })?;
    }
    Ok(())
}

/// Map `bytes` of a staging buffer once the slab's submission is done, hand
/// them to `f`, unmap.
fn with_mapped(ctx: &GpuContext, staging: &wgpu::Buffer, bytes: u64, slab: &InFlight, f: impl FnOnce(&[u8])) -> Result<()> {
    ctx.map_read(staging, bytes, slab.submission.clone())?;
    {
        let view = staging.slice(..bytes).get_mapped_range().map_err(|e| Error::Gpu(format!("{e}")))?;
        f(&view);
    }
    staging.unmap();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn grid(nx: usize, ny: usize, nz: usize) -> Grid {
        Grid { nx, ny, nz, spacing: 1.0, origin: DVec3::ZERO }
    }

    #[test]
    fn slabs_respect_buffer_and_dispatch_limits() {
        let limits = wgpu::Limits { max_storage_buffer_binding_size: 4000, max_buffer_size: 1 << 30, ..Default::default() };
        // Margins take 4 bytes a node: 1000 nodes a slab, i.e. 27 rows of 37.
        let plan = plan_slabs(&grid(37, 10, 10), &limits, true, None).unwrap();
        assert_eq!(plan.rows_per_slab, 27);
        assert_eq!(plan.slabs, 4);
        assert!(plan.slab_points * 4 <= 4000);
        // Masks alone take 1 byte: 4000 nodes.
        let plan = plan_slabs(&grid(37, 10, 10), &limits, false, None).unwrap();
        assert_eq!(plan.slabs, 1);
        // A caller's cap wins when smaller.
        let plan = plan_slabs(&grid(37, 10, 10), &limits, false, Some(100)).unwrap();
        assert_eq!((plan.rows_per_slab, plan.slabs), (2, 50));
    }

    #[test]
    fn a_row_longer_than_a_slab_is_refused_with_the_numbers() {
        let limits = wgpu::Limits { max_storage_buffer_binding_size: 400, ..Default::default() };
        let e = plan_slabs(&grid(500, 2, 2), &limits, true, None).unwrap_err().to_string();
        assert!(e.contains("500 nodes") && e.contains("100 nodes"), "{e}");
    }
}
