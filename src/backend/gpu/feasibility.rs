//! The feasibility compute pipeline: slab planning, dispatch and readback.
//!
//! A grid is cut into slabs of whole rows small enough for the device's
//! buffer-binding, buffer-size and dispatch limits (and for a fixed memory
//! footprint). Two sets of buffers alternate, so the GPU computes slab s+1
//! while the host copies slab s out of its staging buffer.
//!
//! [`twin_run`] is the same run with the shader's CPU twin in place of the
//! GPU (the same plan, parameter blocks, dispatch counts and readback), so
//! everything but the device itself is tested without an adapter.

use std::time::Instant;

use super::context::GpuContext;
use super::mask_pipeline::{Bindings, Kernel, MaskKernel, Output};
pub use super::slab::{DEFAULT_SLAB_POINTS, Dispatch, SlabCut, SlabPlan, dispatches, plan_slabs, slab_cuts};
use super::twin::{self, FeasibilityParams, Overrides, SlabBuffers};
use crate::config::Scenario;
use crate::error::Result;
use crate::geometry::Grid;
use crate::physics::V3;
use crate::progress::Progress;
use crate::volume::{NodeMaps, WorkspaceVolume, allocate_zeroed};

const SHADER: &str = super::shader_source!("feasibility.wgsl");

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

/// One slab's dispatch of the four-cable kernel.
pub type SlabDispatch = Dispatch<FeasibilityParams>;

/// The dispatches of `plan`'s slabs in order, from the whole-grid
/// parameters `base` ([`FeasibilityParams::new`]).
pub fn slab_dispatches(plan: &SlabPlan, nx: u64, base: &FeasibilityParams, max_groups: u64) -> Vec<SlabDispatch> {
    dispatches(plan, nx, base, max_groups)
}

/// Everything the shader got and wrote over a run: the run's override
/// constants and set buffer (binding 5), and each slab's dispatch with its
/// readback ([`SlabBuffers::readback`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RawRun {
    pub overrides: Overrides,
    pub set_offsets: Vec<[f32; 4]>,
    pub slabs: Vec<(SlabDispatch, SlabBuffers)>,
}

/// What a run on the GPU and one on the twin share: the overrides, the set
/// buffer, the plan and the slabs' dispatches.
struct Prepared {
    overrides: Overrides,
    set_offsets: Vec<[f32; 4]>,
    plan: SlabPlan,
    dispatches: Vec<SlabDispatch>,
}

fn prepare(scenario: &Scenario, options: GpuOptions, offsets: &[V3<f32>], limits: &wgpu::Limits) -> Result<Prepared> {
    let grid = scenario.grid;
    let overrides =
        Overrides { margin: options.margin, isotropic: options.isotropic, capability: options.capability, set: !offsets.is_empty() };
    let plan = plan_slabs(&grid, limits, overrides.wide(), options.max_slab_points)?;
    let base = FeasibilityParams::new(scenario, offsets.len()).ok_or_else(|| crate::error::Error::Internal(format!("the four-cable kernel got a rig of {} pulleys", scenario.robot.pulleys.len())))?;
    let dispatches = slab_dispatches(&plan, grid.nx as u64, &base, limits.max_compute_workgroups_per_dimension as u64);
    Ok(Prepared { overrides, set_offsets: twin::set_buffer(offsets), plan, dispatches })
}

/// The host volumes a run fills, zeroed.
fn allocate(grid: Grid, overrides: Overrides) -> Result<(WorkspaceVolume, NodeMaps)> {
    let volume = WorkspaceVolume::zeroed(grid)?;
    let zeroed_f32 = |on: bool| if on { allocate_zeroed::<f32>(grid.len()).map(Some) } else { Ok(None) };
    let zeroed_u8 = |on: bool| if on { allocate_zeroed::<u8>(grid.len()).map(Some) } else { Ok(None) };
    let maps = NodeMaps {
        margin: zeroed_f32(overrides.margin)?,
        capability: zeroed_f32(overrides.capability)?,
        limit: zeroed_u8(overrides.capability)?,
        cables_at_limits: None,
        set: zeroed_u8(overrides.set)?,
        winch: None,
    };
    Ok((volume, maps))
}

/// The CPU twin of [`FeasibilityPipeline::run`] on a device with `limits`:
/// the same plan, slabs and parameter blocks, [`twin::dispatch_slab`] in
/// place of the GPU, and the same readback into the host volumes. Returns
/// the output and everything the twin shader got and wrote.
pub fn twin_run(scenario: &Scenario, options: GpuOptions, limits: &wgpu::Limits) -> Result<(GpuOutput, RawRun)> {
    let t0 = Instant::now();
    let prepared = prepare(scenario, options, &twin::set_offsets_f32(scenario), limits)?;
    let (mut volume, mut maps) = allocate(scenario.grid, prepared.overrides)?;
    let mut raw = RawRun { overrides: prepared.overrides, set_offsets: prepared.set_offsets, slabs: Vec::new() };
    for dispatch in &prepared.dispatches {
        let buffers = twin::dispatch_slab(&dispatch.params, &raw.set_offsets, raw.overrides, dispatch.workgroups);
        let bytes = SlabBytes {
            masks: bytemuck::cast_slice(&buffers.masks),
            margins: raw.overrides.margin.then(|| bytemuck::cast_slice(&buffers.margins)),
            capability: raw.overrides.capability.then(|| bytemuck::cast_slice(&buffers.capability)),
            aux: raw.overrides.aux().then(|| bytemuck::cast_slice(&buffers.aux)),
        };
        read_slab(&bytes, dispatch, scenario.robot.mass, &mut volume, &mut maps);
        raw.slabs.push((*dispatch, buffers));
    }
    let timings = GpuTimings { slabs: prepared.dispatches.len() as u64, total_s: t0.elapsed().as_secs_f64() };
    Ok((GpuOutput { volume, maps, timings }, raw))
}

/// The compiled pipelines: the common ones at start-up, others on first use.
pub struct FeasibilityPipeline {
    kernel: Kernel<FourCables>,
}

/// The four-straight-cable kernel as the host sees it.
pub struct FourCables;

impl MaskKernel for FourCables {
    type Params = FeasibilityParams;
    type Overrides = Overrides;
    const FILE: &'static str = "feasibility.wgsl";
    const SOURCE: &'static str = SHADER;
    const WHAT: &'static str = "feasibility";
    /// Bindings 2–4: margins, static margins, aux words; 5: the set.
    const BINDINGS: Bindings = Bindings { outputs: 3, inputs: 1 };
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

impl FeasibilityPipeline {
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let compiled = FeasibilityPipeline { kernel: Kernel::new(ctx)? };
        // The two pipelines every volume and section run uses.
        for margin in [false, true] {
            compiled.pipeline(ctx, Overrides { margin, ..Default::default() })?;
        }
        Ok(compiled)
    }

    /// The pipeline for `overrides`, compiled on first use.
    fn pipeline(&self, ctx: &GpuContext, overrides: Overrides) -> Result<wgpu::ComputePipeline> {
        self.kernel.pipeline(ctx, &overrides)
    }

    /// Evaluate the scenario's grid.
    pub fn run(&self, ctx: &GpuContext, scenario: &Scenario, options: GpuOptions, progress: &dyn Progress) -> Result<GpuOutput> {
        self.run_with_set(ctx, scenario, options, &twin::set_offsets_f32(scenario), progress)
    }

    /// [`Self::run`] with the acceleration set's offset forces (its hull's,
    /// [`crate::physics::pose::set_offsets`]) already computed.
    pub fn run_with_set(&self, ctx: &GpuContext, scenario: &Scenario, options: GpuOptions, offsets: &[V3<f32>], progress: &dyn Progress) -> Result<GpuOutput> {
        self.run_keeping(ctx, scenario, options, offsets, progress, false).map(|(output, _)| output)
    }

    /// [`Self::run`], also returning everything the shader got and wrote,
    /// slab by slab (tests hold it against the twin; no slabs with
    /// `skip_readback`).
    pub fn run_raw(&self, ctx: &GpuContext, scenario: &Scenario, options: GpuOptions, progress: &dyn Progress) -> Result<(GpuOutput, RawRun)> {
        self.run_keeping(ctx, scenario, options, &twin::set_offsets_f32(scenario), progress, true)
    }

    fn run_keeping(
        &self,
        ctx: &GpuContext,
        scenario: &Scenario,
        options: GpuOptions,
        offsets: &[V3<f32>],
        progress: &dyn Progress,
        keep: bool,
    ) -> Result<(GpuOutput, RawRun)> {
        let grid = scenario.grid;
        let Prepared { overrides, set_offsets, plan, dispatches } = prepare(scenario, options, offsets, &ctx.limits)?;
        let (mut volume, mut maps) = allocate(grid, overrides)?;
        let mut raw = RawRun { overrides, set_offsets, slabs: Vec::new() };
        if grid.is_empty() {
            return Ok((GpuOutput { volume, maps, timings: GpuTimings::default() }, raw));
        }
        let set_buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("set offsets"),
            size: (raw.set_offsets.len() * 16) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        ctx.queue.write_buffer(&set_buffer, 0, bytemuck::cast_slice(&raw.set_offsets));
        let mass = scenario.robot.mass;
        let outputs = [overrides.margin, overrides.capability, overrides.aux()].map(|on| Output { words: 1, on });
        let t0 = Instant::now();
        let slabs = &mut raw.slabs;
        self.kernel.run(ctx, &overrides, plan.slab_points, &dispatches, &outputs, &[&set_buffer], progress, !options.skip_readback, |i, masks, outs| {
            let bytes = SlabBytes { masks, margins: outs[0], capability: outs[1], aux: outs[2] };
            read_slab(&bytes, &dispatches[i], mass, &mut volume, &mut maps);
            if keep {
                slabs.push((dispatches[i], bytes.to_buffers()));
            }
            Ok(())
        })?;
        ctx.check("evaluating the grid")?;
        let timings = GpuTimings { slabs: plan.slabs, total_s: t0.elapsed().as_secs_f64() };
        Ok((GpuOutput { volume, maps, timings }, raw))
    }
}

/// One slab's readback as bytes (little-endian words); each wide output
/// present when the pipeline wrote it.
struct SlabBytes<'a> {
    masks: &'a [u8],
    margins: Option<&'a [u8]>,
    capability: Option<&'a [u8]>,
    aux: Option<&'a [u8]>,
}

/// Little-endian 4-byte words.
fn le_words(bytes: &[u8]) -> impl Iterator<Item = [u8; 4]> + '_ {
    bytes.chunks_exact(4).map(|b| [b[0], b[1], b[2], b[3]])
}

impl SlabBytes<'_> {
    /// The same readback as words.
    fn to_buffers(&self) -> SlabBuffers {
        let u32s = |b: Option<&[u8]>| b.map(|b| le_words(b).map(u32::from_le_bytes).collect()).unwrap_or_default();
        let f32s = |b: Option<&[u8]>| b.map(|b| le_words(b).map(f32::from_le_bytes).collect()).unwrap_or_default();
        SlabBuffers { masks: u32s(Some(self.masks)), margins: f32s(self.margins), capability: f32s(self.capability), aux: u32s(self.aux) }
    }
}

/// Copy a slab's readback into the host volumes: mask bytes as they are,
/// static margins as a_max ([`twin::capability_from_margin`]), aux words as
/// the limit code (bits 0–7) and the set bit (bit 8).
fn read_slab(bytes: &SlabBytes, dispatch: &SlabDispatch, mass: f64, volume: &mut WorkspaceVolume, maps: &mut NodeMaps) {
    let first = dispatch.first_node as usize;
    let n = dispatch.params.points as usize;
    let range = first..first + n;
    volume.data[range.clone()].copy_from_slice(&bytes.masks[..n]);
    if let (Some(view), Some(margin)) = (bytes.margins, maps.margin.as_mut()) {
        for (value, w) in margin[range.clone()].iter_mut().zip(le_words(view)) {
            *value = f32::from_le_bytes(w);
        }
    }
    if let (Some(view), Some(capability)) = (bytes.capability, maps.capability.as_mut()) {
        for (value, w) in capability[range.clone()].iter_mut().zip(le_words(view)) {
            *value = twin::capability_from_margin(f32::from_le_bytes(w), mass);
        }
    }
    if let Some(view) = bytes.aux {
        let aux = || le_words(view).map(u32::from_le_bytes);
        if let Some(limit) = maps.limit.as_mut() {
            for (value, a) in limit[range.clone()].iter_mut().zip(aux()) {
                *value = (a & 0xff) as u8;
            }
        }
        if let Some(set) = maps.set.as_mut() {
            for (value, a) in set[range.clone()].iter_mut().zip(aux()) {
                *value = ((a >> 8) & 1) as u8;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::twin::WORKGROUP;
    use super::super::twin::tests::scenario;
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

    fn same_f32(a: &[f32], b: &[f32]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    fn same_maps(a: &NodeMaps, b: &NodeMaps) -> bool {
        let f = |x: &Option<Vec<f32>>, y: &Option<Vec<f32>>| match (x, y) {
            (Some(x), Some(y)) => same_f32(x, y),
            (None, None) => true,
            _ => false,
        };
        f(&a.margin, &b.margin) && f(&a.capability, &b.capability) && a.limit == b.limit && a.set == b.set && f(&a.winch, &b.winch)
    }

    #[test]
    fn twin_runs_cut_into_slabs_equal_one_whole_grid_dispatch_bit_for_bit() {
        // 37 × 41 × 19: rows of 37 nodes, so slab boundaries fall inside
        // packed mask words and inside workgroups; 779 rows (19 · 41) leave a
        // short last slab for most sizes.
        let s = scenario(37, 41, 19);
        let all = GpuOptions { margin: true, isotropic: true, capability: true, ..Default::default() };
        let wide = wgpu::Limits::default();
        let (whole, whole_raw) = twin_run(&s, all, &wide).unwrap();
        assert_eq!(whole_raw.slabs.len(), 1);
        assert!(whole_raw.overrides.set, "the scenario has a set");
        let w = &whole_raw.slabs[0].1;
        let n_all = s.grid.len();
        // At most 3 × 3 workgroups a dispatch (2,304 nodes): 2-D dispatches,
        // with idle workgroups where a slab needs 7 of the 9.
        let narrow = wgpu::Limits { max_compute_workgroups_per_dimension: 3, ..Default::default() };
        let cases = [
            (&wide, Some(37 * 3)),
            (&wide, Some(1000)),
            (&wide, Some(4096)),
            (&wide, Some(40)),
            (&wide, Some(301)),
            (&wide, Some(777)),
            (&narrow, None),
            (&narrow, Some(1800)),
        ];
        for (limits, cap) in cases {
            let options = GpuOptions { max_slab_points: cap, ..all };
            let (out, raw) = twin_run(&s, options, limits).unwrap();
            let plan = plan_slabs(&s.grid, limits, true, cap).unwrap();
            let what = format!(
                "cap {cap:?}, {} workgroups a dimension: {} slabs of {} nodes",
                limits.max_compute_workgroups_per_dimension, plan.slabs, plan.slab_points
            );
            assert!(raw.slabs.len() > 1 && raw.slabs.len() as u64 == plan.slabs, "{what}");
            assert_eq!((raw.overrides, &raw.set_offsets), (whole_raw.overrides, &whole_raw.set_offsets));
            // The slabs cover the grid once, in order, each dispatch within the
            // device's limits and with enough invocations.
            let mut next = 0;
            for (d, b) in &raw.slabs {
                let (first, n) = (d.first_node as usize, d.params.points as usize);
                assert_eq!(first, next, "{what}");
                next += n;
                let [gx, gy] = d.workgroups.map(u64::from);
                assert!(gx <= limits.max_compute_workgroups_per_dimension as u64 && gy <= limits.max_compute_workgroups_per_dimension as u64);
                assert!(gx * gy * WORKGROUP as u64 >= n as u64 && d.params.groups_x as u64 == gx, "{what}");
                let row = first as u64 / s.grid.nx as u64;
                assert_eq!((d.params.first_j as u64, d.params.first_k as u64), (row % s.grid.ny as u64, row / s.grid.ny as u64));
                // Its words are the whole grid's at its nodes, bit for bit.
                assert_eq!(b.masks.len(), n.div_ceil(4), "{what}");
                for node in 0..n {
                    assert_eq!(b.mask(node), w.mask(first + node), "{what}: mask at node {}", first + node);
                    assert_eq!(b.margins[node].to_bits(), w.margins[first + node].to_bits(), "{what}: margin at node {}", first + node);
                    assert_eq!(b.capability[node].to_bits(), w.capability[first + node].to_bits(), "{what}: capability at node {}", first + node);
                    assert_eq!(b.aux[node], w.aux[first + node], "{what}: aux at node {}", first + node);
                }
                // Past the slab's last node its last word holds zeros.
                assert_eq!(u64::from(b.masks[n.div_ceil(4) - 1]) >> (8 * (n - 4 * (n.div_ceil(4) - 1))), 0, "{what}");
            }
            assert_eq!(next, n_all, "{what}");
            // Assembled by the readback, the volumes are the whole run's.
            assert_eq!(out.volume.data, whole.volume.data, "{what}: bitmask");
            assert!(same_maps(&out.maps, &whole.maps), "{what}: maps");
            assert_eq!(out.timings.slabs, plan.slabs);
        }
        // The readback: bytes, a_max = margin / m, limit code and set bit.
        let m = whole.maps;
        for n in 0..n_all {
            assert_eq!(whole.volume.data[n], w.mask(n));
            assert_eq!(m.margin.as_ref().unwrap()[n].to_bits(), w.margins[n].to_bits());
            assert_eq!(m.capability.as_ref().unwrap()[n].to_bits(), twin::capability_from_margin(w.capability[n], s.robot.mass).to_bits());
            assert_eq!(u32::from(m.limit.as_ref().unwrap()[n]) | (u32::from(m.set.as_ref().unwrap()[n]) << 8), w.aux[n]);
        }
    }

    #[test]
    fn an_empty_grid_has_no_slabs_to_dispatch() {
        let mut s = scenario(37, 41, 19);
        s.grid.nz = 0;
        let (out, raw) = twin_run(&s, GpuOptions::default(), &wgpu::Limits::default()).unwrap();
        assert!(raw.slabs.is_empty() && out.volume.data.is_empty());
    }
}
