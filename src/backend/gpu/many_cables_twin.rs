//! The m-cable shader's inputs (`shaders/many_cables.wgsl`) and its CPU
//! twin.
//!
//! [`ManyCableParams`] is the uniform block (binding 0), built from the same
//! [`PoseEvaluator`] the f64 CPU backend uses (its m-cable rig and the seven
//! load cases' forces), pulleys relative to the grid origin. [`node`] is the
//! shader's `node` in f32, operation for operation; [`dispatch`] writes what
//! the shader writes (bindings 1–2) with the same workgroup → node
//! arithmetic and mask packing as [`super::twin::dispatch`].
//! `tests/gpu_many_cables.rs` holds a GPU's words against it bit for bit.

use super::mask_pipeline::PipelineConstants;
use bytemuck::{Pod, Zeroable};

use super::twin::{dispatch_workgroups, divmod};
use crate::config::Scenario;
use crate::error::{Error, Result};
use crate::physics::V3;
use crate::physics::many_cables::MAX_CABLES;
use crate::physics::many_pose::{SlabLimits, facet_margins};
use crate::physics::zonotope::PAIR_EPS_SQ;
use crate::physics::{PoseEvaluator, RANK_EPS};

/// The WGSL `Params` struct (uniform layout: the arrays of vec4 first).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct ManyCableParams {
    /// Pulleys relative to the grid origin, m (w unused); the first
    /// `cables` are the rig's, the rest zero.
    pub pulleys: [[f32; 4]; MAX_CABLES],
    /// Cable k's (t_min + t_max)/2 and (t_max − t_min)/2, N (z, w unused).
    pub limits: [[f32; 4]; MAX_CABLES],
    /// The required cable force of each load case, N, in bit order.
    pub forces: [[f32; 4]; 7],
    pub spacing: f32,
    pub rank_eps: f32,
    pub pair_eps_sq: f32,
    /// F_w, N (0: no wind).
    pub wind_force: f32,
    pub inv_nx: f32,
    pub inv_ny: f32,
    pub nx: u32,
    pub ny: u32,
    pub first_j: u32,
    pub first_k: u32,
    pub points: u32,
    pub groups_x: u32,
    /// The rig's cable count m.
    pub cables: u32,
    pub _pad: [u32; 3],
}

const _: () = assert!(std::mem::size_of::<ManyCableParams>().is_multiple_of(16));

impl ManyCableParams {
    /// Parameters for the whole grid of `scenario` (slab fields zero; see
    /// [`Self::for_slab`]); an internal error for a four-cable rig, which
    /// the four-cable kernel takes.
    pub fn new(scenario: &Scenario) -> Result<Self> {
        let eval = PoseEvaluator::new(&scenario.robot, &scenario.motion);
        let many = eval.many().ok_or_else(|| Error::Internal("the m-cable kernel was given a four-cable rig".into()))?;
        let o = scenario.grid.origin;
        let rig = &many.rig;
        let mut pulleys = [[0.0f32; 4]; MAX_CABLES];
        let mut limits = [[0.0f32; 4]; MAX_CABLES];
        for (k, b) in rig.pulleys().iter().enumerate() {
            let r = *b - o;
            pulleys[k] = [r.x as f32, r.y as f32, r.z as f32, 0.0];
            let (lo, hi) = (rig.t_min()[k], rig.t_max()[k]);
            limits[k] = [((lo + hi) * 0.5) as f32, ((hi - lo) * 0.5) as f32, 0.0, 0.0];
        }
        Ok(ManyCableParams {
            pulleys,
            limits,
            forces: many.forces.map(|f| [f.x as f32, f.y as f32, f.z as f32, 0.0]),
            spacing: scenario.grid.spacing as f32,
            rank_eps: RANK_EPS as f32,
            pair_eps_sq: PAIR_EPS_SQ as f32,
            wind_force: many.wind as f32,
            inv_nx: 1.0 / scenario.grid.nx as f32,
            inv_ny: 1.0 / scenario.grid.ny as f32,
            nx: scenario.grid.nx as u32,
            ny: scenario.grid.ny as u32,
            first_j: 0,
            first_k: 0,
            points: 0,
            groups_x: 0,
            cables: rig.cables() as u32,
            _pad: [0; 3],
        })
    }
}

/// The override constants: whether the dynamic margin is written, and
/// whether the pipeline is specialised to one cable count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct ManyOverrides {
    /// WRITE_MARGIN: the dynamic margin into binding 2.
    pub margin: bool,
    /// FIXED_CABLES: 0 for one pipeline over every m (the cable count read
    /// from the parameters), else the m this pipeline is compiled for (its
    /// loop bounds constant). The same words either way.
    pub fixed_cables: u32,
}

impl PipelineConstants for ManyOverrides {
    fn constants(&self) -> Vec<(&'static str, f64)> {
        vec![("WRITE_MARGIN", if self.margin { 1.0 } else { 0.0 }), ("FIXED_CABLES", self.fixed_cables as f64)]
    }
}

/// Bindings 1–2 as words: the masks (four nodes a word) and, with
/// WRITE_MARGIN, the dynamic margin of each node, N.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ManyBuffers {
    pub masks: Vec<u32>,
    pub margins: Vec<f32>,
}

impl ManyBuffers {
    /// Words of each binding for slabs of up to `slab_points` nodes (a
    /// 16-byte placeholder for the margins when they are off).
    pub fn binding_words(slab_points: u64, overrides: ManyOverrides) -> [u64; 2] {
        [slab_points.div_ceil(4), if overrides.margin { slab_points } else { 4 }]
    }

    pub fn bound(slab_points: u64, overrides: ManyOverrides) -> Self {
        let [m, d] = Self::binding_words(slab_points, overrides).map(|w| w as usize);
        ManyBuffers { masks: vec![0; m], margins: vec![0.0; d] }
    }

    /// What the host copies out after a slab of `points` nodes.
    pub fn readback(mut self, points: u64, overrides: ManyOverrides) -> Self {
        let n = points as usize;
        self.masks.truncate(n.div_ceil(4));
        self.margins.truncate(if overrides.margin { n } else { 0 });
        self
    }

    /// The mask byte of node `n`.
    pub fn mask(&self, n: usize) -> u8 {
        self.masks[n / 4].to_le_bytes()[n % 4]
    }
}

type V = [f32; 3];

/// The shader's `node` at relative position `x`: the mask and the dynamic
/// margin, N (−∞ at a pulley or where rank J < 3). It is the physics
/// itself, [`facet_margins`], at f32 on the parameter block's numbers.
pub fn node(p: &ManyCableParams, x: V) -> (u8, f32) {
    let m = (p.cables as usize).min(MAX_CABLES);
    let v = |a: [f32; 4]| V3::new(a[0], a[1], a[2]);
    let pulleys: [V3<f32>; MAX_CABLES] = p.pulleys.map(v);
    let (mid, half): (Vec<f32>, Vec<f32>) = p.limits[..m].iter().map(|l| (l[0], l[1])).unzip();
    let limits = SlabLimits { mid: &mid, half: &half, pair_eps_sq: p.pair_eps_sq, rank_eps: p.rank_eps };
    let wind = (p.wind_force != 0.0).then_some(p.wind_force);
    let (margin, valid) = facet_margins(&pulleys[..m], V3::new(x[0], x[1], x[2]), &limits, wind, &p.forces.map(v));
    if !valid {
        return (0, f32::NEG_INFINITY);
    }
    let mut mask = 0u8;
    let mut dynamic = f32::INFINITY;
    for (c, &mc) in margin.iter().enumerate() {
        if mc >= 0.0 {
            mask |= 1 << c;
        }
        if c > 0 && mc < dynamic {
            dynamic = mc;
        }
    }
    (mask, dynamic)
}

/// The shader's `evaluate` at node `local` of the slab.
fn evaluate(p: &ManyCableParams, local: u32) -> (u8, f32) {
    let (row, i) = divmod(local, p.nx, p.inv_nx);
    let (dk, j) = divmod(p.first_j.wrapping_add(row), p.ny, p.inv_ny);
    let k = p.first_k.wrapping_add(dk);
    node(p, [i as f32 * p.spacing, j as f32 * p.spacing, k as f32 * p.spacing])
}

/// The CPU twin of one `dispatch_workgroups(workgroups[0], workgroups[1], 1)`
/// ([`super::twin::dispatch_workgroups`]).
pub fn dispatch(params: &ManyCableParams, overrides: ManyOverrides, workgroups: [u32; 2], buffers: &mut ManyBuffers) {
    let ManyBuffers { masks, margins } = buffers;
    let store = |local: u32, d: f32| {
        if overrides.margin {
            margins[local as usize] = d;
        }
    };
    dispatch_workgroups(params.groups_x, params.points, workgroups, |local| {
        let (m, d) = evaluate(params, local);
        (m as u32, d)
    }, store, masks);
}

/// [`dispatch`] into bindings of exactly the slab's size, as the host reads
/// them back.
pub fn dispatch_slab(params: &ManyCableParams, overrides: ManyOverrides, workgroups: [u32; 2]) -> ManyBuffers {
    let points = params.points as u64;
    let mut buffers = ManyBuffers::bound(points, overrides);
    dispatch(params, overrides, workgroups, &mut buffers);
    buffers.readback(points, overrides)
}

#[cfg(test)]
mod tests {
    use super::super::twin::{PACKED_WORDS, WORKGROUP};
    use super::*;

    const SHADER: &str = crate::backend::gpu::shader_source!("many_cables.wgsl");

    #[test]
    fn the_shader_has_the_twins_sizes() {
        for (name, value) in [("WORKGROUP", WORKGROUP as usize), ("PACKED_WORDS", PACKED_WORDS as usize), ("MAX_CABLES", MAX_CABLES)] {
            let lead = format!("const {name}: u32 = ");
            let lit = SHADER.lines().find_map(|l| l.trim().strip_prefix(&lead).map(|r| r.split(';').next().unwrap_or("").trim_end_matches('u').to_string()));
            assert_eq!(lit.and_then(|l| l.parse::<usize>().ok()), Some(value), "{name}");
        }
        assert!(SHADER.contains(&format!("pulleys: array<vec4<f32>, {MAX_CABLES}>")) && SHADER.contains(&format!("limits: array<vec4<f32>, {MAX_CABLES}>")));
    }

    #[test]
    fn params_carry_the_rig_relative_to_the_grid_origin() {
        let text = "[robot]\npulleys = [[10, 0, 8], [-5, 8.66, 8], [-5, -8.66, 9]]\nmass = 10\ntension_min = [5, 6, 7]\ntension_max = 900\n[motion]\nacceleration = 1\n[grid]\nspacing = 1\n";
        let s = crate::config::load(crate::config::Source::Text { name: "three", text }, &[]).unwrap();
        let p = ManyCableParams::new(&s).unwrap();
        assert_eq!(p.cables, 3);
        let o = s.grid.origin;
        assert_eq!(p.pulleys[2], [(-5.0 - o.x) as f32, (-8.66 - o.y) as f32, (9.0 - o.z) as f32, 0.0]);
        assert_eq!(p.limits[1][..2], [453.0, 447.0]);
        assert_eq!(p.pulleys[3], [0.0; 4]);
        // Four cables are the four-cable kernel's.
        let four = crate::config::load(crate::config::Source::Default, &[]).unwrap();
        assert!(ManyCableParams::new(&four).unwrap_err().to_string().contains("four-cable rig"));
    }
}

crate::backend::gpu::slab::slab_params!(ManyCableParams);
