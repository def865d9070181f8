//! The feasibility compute pipeline: slab planning, dispatch and readback.
//!
//! A grid is cut into slabs of whole rows small enough for the device's
//! buffer-binding, buffer-size and dispatch limits (and for a fixed memory
//! footprint). Two sets of buffers alternate, so the GPU computes slab s+1
//! while the host copies slab s out of its staging buffer.

use std::time::Instant;

use indicatif::ProgressBar;

use super::context::GpuContext;
use super::twin::FeasibilityParams;
use crate::config::Scenario;
use crate::error::{Error, Result};
use crate::geometry::Grid;
use crate::volume::{WorkspaceVolume, allocate_zeroed};

const SHADER: &str = include_str!("../../../shaders/feasibility.wgsl");
const WORKGROUP: u64 = 256;

/// Default largest slab, nodes: 64 MiB of margin or 16 MiB of masks per
/// buffer, and enough slabs on big grids for a useful progress bar.
pub const DEFAULT_SLAB_POINTS: u64 = 1 << 24;

/// How to run the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GpuOptions {
    /// Also compute the dynamic capacity margin volume.
    pub margin: bool,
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
pub fn plan_slabs(grid: &Grid, limits: &wgpu::Limits, margin: bool, max_slab_points: Option<u64>) -> Result<SlabPlan> {
    let nx = grid.nx as u64;
    let rows = (grid.ny * grid.nz) as u64;
    if rows > u32::MAX as u64 {
        return Err(Error::Invalid(format!("the GPU backend indexes rows with 32 bits; this grid has {rows} rows (ny·nz)")));
    }
    // Masks take ~1 byte per node (4 per word), margins 4.
    let bytes_per_point = if margin { 4 } else { 1 };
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

/// The compiled pipeline (with and without the margin output).
pub struct FeasibilityPipeline {
    layout: wgpu::BindGroupLayout,
    masks_only: wgpu::ComputePipeline,
    with_margin: wgpu::ComputePipeline,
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
    /// Dynamic capacity margin per node (N), when asked for.
    pub margin: Option<Vec<f32>>,
    pub timings: GpuTimings,
}

struct Slot {
    uniform: wgpu::Buffer,
    masks: wgpu::Buffer,
    masks_staging: wgpu::Buffer,
    margins: wgpu::Buffer,
    margins_staging: Option<wgpu::Buffer>,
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
        let storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: false },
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
                storage(1),
                storage(2),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("feasibility"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = |write_margin: bool| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(if write_margin { "feasibility+margin" } else { "feasibility" }),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some("main"),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &[("WRITE_MARGIN", if write_margin { 1.0 } else { 0.0 })],
                    ..Default::default()
                },
                cache: None,
            })
        };
        let compiled = FeasibilityPipeline { masks_only: pipeline(false), with_margin: pipeline(true), layout };
        ctx.check("compiling the feasibility shader")?;
        Ok(compiled)
    }

    fn slot(&self, ctx: &GpuContext, slab_points: u64, margin: bool) -> Slot {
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
        let margin_bytes = if margin { slab_points * 4 } else { 16 };
        let margins = buffer("margins", margin_bytes, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC);
        let margins_staging = margin.then(|| {
            buffer("margins staging", margin_bytes, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST)
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("feasibility"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: masks.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: margins.as_entire_binding() },
            ],
        });
        Slot { uniform, masks, masks_staging, margins, margins_staging, bind_group }
    }

    /// Evaluate the scenario's grid.
    pub fn run(&self, ctx: &GpuContext, scenario: &Scenario, options: GpuOptions, progress: &ProgressBar) -> Result<GpuOutput> {
        let grid = scenario.grid;
        let plan = plan_slabs(&grid, &ctx.limits, options.margin, options.max_slab_points)?;
        let mut volume = WorkspaceVolume::zeroed(grid)?;
        let mut margin = if options.margin { Some(allocate_zeroed::<f32>(grid.len())?) } else { None };
        if grid.is_empty() {
            return Ok(GpuOutput { volume, margin, timings: GpuTimings::default() });
        }
        let base = FeasibilityParams::new(scenario);
        let slots = [self.slot(ctx, plan.slab_points, options.margin), self.slot(ctx, plan.slab_points, options.margin)];
        ctx.check("allocating slab buffers")?;
        let pipeline = if options.margin { &self.with_margin } else { &self.masks_only };
        let max_groups = ctx.limits.max_compute_workgroups_per_dimension as u64;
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
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &slot.bind_group, &[]);
                pass.dispatch_workgroups(groups_x as u32, groups_y as u32, 1);
            }
            if !options.skip_readback {
                encoder.copy_buffer_to_buffer(&slot.masks, 0, &slot.masks_staging, 0, points.div_ceil(4) * 4);
                if let Some(staging) = &slot.margins_staging {
                    encoder.copy_buffer_to_buffer(&slot.margins, 0, staging, 0, points * 4);
                }
            }
            let submission = ctx.queue.submit([encoder.finish()]);
            last_submission = Some(submission.clone());
            // While this slab computes, copy out the previous one.
            if let Some(done) = pending.take() {
                read_back(ctx, &slots[done.slot], &done, &mut volume, margin.as_deref_mut())?;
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
            read_back(ctx, &slots[done.slot], &done, &mut volume, margin.as_deref_mut())?;
            progress.inc(1);
        }
        if options.skip_readback {
            if let Some(s) = last_submission {
                ctx.wait(s)?;
            }
        }
        ctx.check("evaluating the grid")?;
        Ok(GpuOutput { volume, margin, timings: GpuTimings { slabs: plan.slabs, total_s: t0.elapsed().as_secs_f64() } })
    }
}

/// Map a slot's staging buffers and copy the slab into the host volumes.
fn read_back(ctx: &GpuContext, slot: &Slot, slab: &InFlight, volume: &mut WorkspaceVolume, margin: Option<&mut [f32]>) -> Result<()> {
    let map = |buffer: &wgpu::Buffer, bytes: u64| ctx.map_read(buffer, bytes, slab.submission.clone());
    let n = slab.points;
    let mask_bytes = (n as u64).div_ceil(4) * 4;
    map(&slot.masks_staging, mask_bytes)?;
    {
        let view = slot.masks_staging.slice(..mask_bytes).get_mapped_range().map_err(|e| Error::Gpu(format!("{e}")))?;
        volume.data[slab.first_node..slab.first_node + n].copy_from_slice(&view[..n]);
    }
    slot.masks_staging.unmap();
    if let (Some(staging), Some(margin)) = (&slot.margins_staging, margin) {
        let bytes = n as u64 * 4;
        map(staging, bytes)?;
        {
            let view = staging.slice(..bytes).get_mapped_range().map_err(|e| Error::Gpu(format!("{e}")))?;
            let out = &mut margin[slab.first_node..slab.first_node + n];
            for (value, bytes) in out.iter_mut().zip(view.chunks_exact(4)) {
                *value = f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
            }
        }
        staging.unmap();
    }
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
