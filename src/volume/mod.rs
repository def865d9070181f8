//! The workspace bitmask volume, the per-node maps beside it and its counts;
//! the memory budget every volume is allocated under ([`budget`]); and
//! `summary.json` with the statistics of the maps ([`summary`]).

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::geometry::Grid;
use crate::load::{LoadCase, in_dynamic};

pub mod budget;
pub mod summary;

pub use budget::{MemoryBudget, allocate_zeroed, check_memory, check_memory_for, memory_budget};
pub use summary::{CapabilitySummary, GridSummary, LimitShare, Summary, VolumesM3, WinchSummary, cable_limit_shares, limit_shares};

/// One u8 per grid node, bit b set when the pose is feasible for
/// `LoadCase::ALL[b]`; C order, shape (nz, ny, nx).
#[derive(Debug, Clone, PartialEq)]
pub struct WorkspaceVolume {
    pub grid: Grid,
    pub data: Vec<u8>,
}

impl WorkspaceVolume {
    /// A zeroed volume for `grid`, refusing grids that do not fit in memory
    /// (with the numbers) instead of letting the allocator abort.
    pub fn zeroed(grid: Grid) -> Result<Self> {
        Ok(WorkspaceVolume { grid, data: allocate_zeroed::<u8>(grid.len())? })
    }

    #[inline]
    pub fn get(&self, i: usize, j: usize, k: usize) -> u8 {
        self.data[self.grid.index(i, j, k)]
    }

    /// Number of nodes feasible for each load case, and in the dynamic
    /// workspace (all six inertial cases).
    pub fn counts(&self) -> Counts {
        let mut per_bit = [0u64; 8];
        let mut dynamic = 0u64;
        for &m in &self.data {
            for (b, c) in per_bit.iter_mut().enumerate() {
                *c += ((m >> b) & 1) as u64;
            }
            dynamic += in_dynamic(m) as u64;
        }
        Counts::from_bits(&per_bit, dynamic)
    }
}

/// Per-node results besides the bitmask, each present when asked for; all
/// in the bitmask's C order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NodeMaps {
    /// Dynamic capacity margin: min over the six inertial cases, N.
    pub margin: Option<Vec<f32>>,
    /// Capability a_max: the acceleration magnitude the pose sustains in
    /// every direction, m/s² (negative: the pose cannot even hover; −∞ where
    /// J is degenerate).
    pub capability: Option<Vec<f32>>,
    /// [`crate::physics::capability::LimitCode`] of the nearest facet
    /// (four-cable rigs).
    pub limit: Option<Vec<u8>>,
    /// [`crate::physics::capability::CablesAtLimits`] of the nearest facet
    /// (rigs of m ≠ 4 cables, whose code needs 32 bits).
    pub cables_at_limits: Option<Vec<u32>>,
    /// 1 where every acceleration of the configured set is sustained.
    pub set: Option<Vec<u8>>,
    /// Winch sizing: the largest minimum-2-norm tension any cable needs over
    /// the load cases, N (NaN where a case is infeasible).
    pub winch: Option<Vec<f32>>,
}

/// Node counts per load case (the `counts` object of summary.json).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    #[serde(rename = "static")]
    pub static_: u64,
    #[serde(rename = "+x")]
    pub plus_x: u64,
    #[serde(rename = "-x")]
    pub minus_x: u64,
    #[serde(rename = "+y")]
    pub plus_y: u64,
    #[serde(rename = "-y")]
    pub minus_y: u64,
    #[serde(rename = "+z")]
    pub plus_z: u64,
    #[serde(rename = "-z")]
    pub minus_z: u64,
    /// Nodes feasible for all six inertial cases.
    pub dynamic: u64,
    /// Nodes of the isotropic dynamic workspace (bit 7), when computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub isotropic: Option<u64>,
    /// Nodes sustaining the whole acceleration set, when one is configured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub set: Option<u64>,
}

impl Counts {
    fn from_bits(per_bit: &[u64; 8], dynamic: u64) -> Self {
        let c = |case: LoadCase| per_bit[case as usize];
        Counts {
            static_: c(LoadCase::Static),
            plus_x: c(LoadCase::PlusX),
            minus_x: c(LoadCase::MinusX),
            plus_y: c(LoadCase::PlusY),
            minus_y: c(LoadCase::MinusY),
            plus_z: c(LoadCase::PlusZ),
            minus_z: c(LoadCase::MinusZ),
            dynamic,
            isotropic: None,
            set: None,
        }
    }

    /// Count for one load case.
    pub fn case(&self, case: LoadCase) -> u64 {
        match case {
            LoadCase::Static => self.static_,
            LoadCase::PlusX => self.plus_x,
            LoadCase::MinusX => self.minus_x,
            LoadCase::PlusY => self.plus_y,
            LoadCase::MinusY => self.minus_y,
            LoadCase::PlusZ => self.plus_z,
            LoadCase::MinusZ => self.minus_z,
        }
    }
}
