//! The m-cable compute pipeline (`shaders/many_cables.wgsl`, rigs of 3 to
//! 16 cables other than four): slabs, dispatch and readback, in the
//! conventions of [`super::feasibility`] (slabs of whole rows within the
//! device's limits, two buffer sets alternating so the GPU computes slab
//! s+1 while the host copies slab s, one progress tick a slab). The shader
//! bounds its loops by the cable count: read from the parameters (one
//! pipeline for every m) or fixed by an override constant (a pipeline per
//! m, compiled on first use: what runs use, 1.25–1.6× faster on lavapipe
//! for m ≥ 6).
//!
//! [`twin_run`] is the same run with the shader's CPU twin
//! ([`super::many_cables_twin::dispatch`]) in place of the GPU.

use std::sync::Arc;

use super::context::GpuContext;
use super::slab::{Dispatch, SlabPlan, dispatches, plan_slabs};
use super::mask_pipeline::{Bindings, Kernel, MaskKernel, Output};
use super::many_cables_twin::{self, ManyBuffers, ManyCableParams, ManyOverrides};
use crate::config::Scenario;
use crate::error::{Error, Result};
use crate::progress::Progress;
use crate::volume::{WorkspaceVolume, allocate_zeroed};

const SHADER: &str = super::shader_source!("many_cables.wgsl");

/// How to run the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ManyOptions {
    /// Also write the dynamic capacity margin of every node.
    pub margin: bool,
    /// Compile a pipeline for this rig's cable count (constant loop
    /// bounds; what runs use) instead of the one pipeline for every m
    /// (`bench --cables` compares them); the words are the same.
    pub specialised: bool,
    /// Cap on nodes per slab (tests force chunking with a small one).
    pub max_slab_points: Option<u64>,
}

/// One slab's dispatch of the m-cable kernel.
pub type ManyDispatch = Dispatch<ManyCableParams>;

/// Everything the shader got and wrote over a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ManyRawRun {
    pub overrides: ManyOverrides,
    pub slabs: Vec<(ManyDispatch, ManyBuffers)>,
}

/// A run's host outputs: the bitmask and, when asked for, the dynamic
/// margin (f32, N).
#[derive(Debug, Clone, PartialEq)]
pub struct ManyOutput {
    pub volume: WorkspaceVolume,
    pub margin: Option<Vec<f32>>,
}

fn prepare(scenario: &Scenario, options: ManyOptions, limits: &wgpu::Limits) -> Result<(SlabPlan, Vec<ManyDispatch>)> {
    if scenario.robot.model() != crate::physics::RigModel::ManyStraight {
        return Err(Error::Internal("the m-cable kernel was given a rig of another model".into()));
    }
    let base = ManyCableParams::new(scenario)?;
    let plan = plan_slabs(&scenario.grid, limits, options.margin, options.max_slab_points)?;
    let dispatches = dispatches(&plan, scenario.grid.nx as u64, &base, limits.max_compute_workgroups_per_dimension as u64);
    Ok((plan, dispatches))
}

fn overrides_of(scenario: &Scenario, options: ManyOptions) -> ManyOverrides {
    ManyOverrides { margin: options.margin, fixed_cables: if options.specialised { scenario.robot.cables() as u32 } else { 0 } }
}

fn allocate(scenario: &Scenario, options: ManyOptions) -> Result<ManyOutput> {
    let volume = WorkspaceVolume::zeroed(scenario.grid)?;
    let margin = if options.margin { Some(allocate_zeroed::<f32>(scenario.grid.len())?) } else { None };
    Ok(ManyOutput { volume, margin })
}

/// Copy a slab's words into the host outputs.
fn read_slab(masks: &[u8], margins: Option<&[f32]>, dispatch: &ManyDispatch, out: &mut ManyOutput) {
    let first = dispatch.first_node as usize;
    let n = dispatch.params.points as usize;
    out.volume.data[first..first + n].copy_from_slice(&masks[..n]);
    if let (Some(m), Some(dst)) = (margins, out.margin.as_mut()) {
        dst[first..first + n].copy_from_slice(&m[..n]);
    }
}

/// The CPU twin of [`ManyCablePipeline::run`] on a device with `limits`.
pub fn twin_run(scenario: &Scenario, options: ManyOptions, limits: &wgpu::Limits) -> Result<(ManyOutput, ManyRawRun)> {
    let (_, dispatches) = prepare(scenario, options, limits)?;
    let overrides = overrides_of(scenario, options);
    let mut out = allocate(scenario, options)?;
    let mut raw = ManyRawRun { overrides, slabs: Vec::new() };
    for d in dispatches {
        let buffers = many_cables_twin::dispatch_slab(&d.params, overrides, d.workgroups);
        read_slab(bytemuck::cast_slice(&buffers.masks), overrides.margin.then_some(&buffers.margins[..]), &d, &mut out);
        raw.slabs.push((d, buffers));
    }
    Ok((out, raw))
}

/// The compiled shader and its pipelines, one per override value (the
/// margin on or off, each cable count when specialised), compiled on first
/// use.
pub struct ManyCablePipeline {
    kernel: Kernel<ManyCables>,
}

/// The m-cable kernel as the host sees it.
pub struct ManyCables;

impl MaskKernel for ManyCables {
    type Params = ManyCableParams;
    type Overrides = ManyOverrides;
    const FILE: &'static str = "many_cables.wgsl";
    const SOURCE: &'static str = SHADER;
    const WHAT: &'static str = "m-cable";
    /// Binding 2: the dynamic margin.
    const BINDINGS: Bindings = Bindings { outputs: 1, inputs: 0 };
}

impl ManyCablePipeline {
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        Ok(ManyCablePipeline { kernel: Kernel::new(ctx)? })
    }

    /// Evaluate the scenario's grid; with `keep`, also return every slab's
    /// dispatch and readback.
    pub fn run(&self, ctx: &GpuContext, scenario: &Scenario, options: ManyOptions, progress: &dyn Progress, keep: bool) -> Result<(ManyOutput, ManyRawRun)> {
        let (plan, dispatches) = prepare(scenario, options, &ctx.limits)?;
        let overrides = overrides_of(scenario, options);
        let mut out = allocate(scenario, options)?;
        let mut raw = ManyRawRun { overrides, slabs: Vec::new() };
        if dispatches.is_empty() {
            return Ok((out, raw));
        }
        let margin = Output { words: 1, on: overrides.margin };
        self.kernel.run(ctx, &overrides, plan.slab_points, &dispatches, &[margin], &[], progress, true, |i, masks, outputs| {
            let margin_bytes = outputs[0];
            let margins: Option<Vec<f32>> = margin_bytes.map(|b| b.chunks_exact(4).map(|w| f32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect());
            read_slab(masks, margins.as_deref(), &dispatches[i], &mut out);
            if keep {
                let words = masks.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect();
                raw.slabs.push((dispatches[i], ManyBuffers { masks: words, margins: margins.unwrap_or_default() }));
            }
            Ok(())
        })?;
        ctx.check("evaluating the m-cable rig's grid")?;
        Ok((out, raw))
    }
}

impl super::GpuBackend {
    /// The m-cable pipeline, compiled on first use (four-cable runs never
    /// pay for it).
    fn many_cable_pipeline(&self) -> Result<Arc<ManyCablePipeline>> {
        let mut slot = self.many_cables.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(p) = slot.as_ref() {
            return Ok(p.clone());
        }
        let p = Arc::new(ManyCablePipeline::new(&self.context)?);
        *slot = Some(p.clone());
        Ok(p)
    }

    /// The feasibility bitmask (and, with `options.margin`, the dynamic
    /// margin) of a rig of m ≠ 4 cables, in f32 on the GPU.
    pub fn run_many_cables(&self, scenario: &Scenario, options: ManyOptions, progress: &dyn Progress) -> Result<ManyOutput> {
        Ok(self.many_cable_pipeline()?.run(&self.context, scenario, options, progress, false)?.0)
    }

    /// [`Self::run_many_cables`], also returning everything the shader got
    /// and wrote, slab by slab: what tests hold against the twin.
    pub fn run_many_cables_raw(&self, scenario: &Scenario, options: ManyOptions, progress: &dyn Progress) -> Result<(ManyOutput, ManyRawRun)> {
        self.many_cable_pipeline()?.run(&self.context, scenario, options, progress, true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::gpu::twin::WORKGROUP;

    /// A five-cable rig on a 13 × 11 × 5 grid: rows of 13 nodes, so slabs
    /// end inside packed mask words and inside workgroups.
    fn scenario() -> Scenario {
        let text = "[robot]\npulleys = [[20, 0, 12], [6, 19, 11], [-16, 12, 13], [-16, -12, 12], [6, -19, 11]]\nmass = 20\ntension_min = 10\ntension_max = 1500\n[motion]\nacceleration = 2\n[grid]\nspacing = 3\n";
        let mut s = crate::config::load(crate::config::Source::Text { name: "five", text }, &[]).unwrap();
        s.grid = crate::geometry::Grid { nx: 13, ny: 11, nz: 5, spacing: 3.0, origin: glam::DVec3::new(-18.0, -15.0, 0.0) };
        s
    }

    #[test]
    fn twin_runs_cut_into_slabs_equal_one_dispatch_word_for_word() {
        let s = scenario();
        let wide = wgpu::Limits::default();
        let with_margin = ManyOptions { margin: true, ..Default::default() };
        let (whole, whole_raw) = twin_run(&s, with_margin, &wide).unwrap();
        assert_eq!(whole_raw.slabs.len(), 1);
        let held = whole.volume.data.iter().filter(|m| **m & 1 != 0).count();
        assert!(held > 100 && held < s.grid.len(), "{held}");
        let narrow = wgpu::Limits { max_compute_workgroups_per_dimension: 1, ..Default::default() };
        for (limits, cap) in [(&wide, Some(13 * 3)), (&wide, Some(100)), (&wide, Some(301)), (&narrow, Some(600))] {
            let (out, raw) = twin_run(&s, ManyOptions { max_slab_points: cap, ..with_margin }, limits).unwrap();
            assert!(raw.slabs.len() > 1);
            let mut next = 0;
            for (d, b) in &raw.slabs {
                let (first, n) = (d.first_node as usize, d.params.points as usize);
                assert_eq!(first, next);
                next += n;
                let [gx, gy] = d.workgroups.map(u64::from);
                assert!(gx <= limits.max_compute_workgroups_per_dimension as u64 && gx * gy * WORKGROUP as u64 >= n as u64);
                for node in 0..n {
                    assert_eq!(b.mask(node), whole_raw.slabs[0].1.mask(first + node));
                    assert_eq!(b.margins[node].to_bits(), whole_raw.slabs[0].1.margins[first + node].to_bits());
                }
            }
            assert_eq!(next, s.grid.len());
            assert_eq!(out.volume.data, whole.volume.data);
            assert_eq!(out.margin.as_ref().map(|m| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>()), whole.margin.as_ref().map(|m| m.iter().map(|v| v.to_bits()).collect()));
        }
        // Without the margin the masks are the same and no margin is read.
        let (plain, raw) = twin_run(&s, ManyOptions::default(), &wide).unwrap();
        assert_eq!(plain.volume.data, whole.volume.data);
        assert!(plain.margin.is_none() && raw.slabs[0].1.margins.is_empty());
    }
}
