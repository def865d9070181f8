//! The target box and the grid of nodes it is checked at, surface first.

use super::*;

/// An axis-aligned target box, m: `[lo, hi]` per axis (lo ≤ hi; lo = hi
/// is a flat box, e.g. a pitch at one working height).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TargetBox {
    pub x: [f64; 2],
    pub y: [f64; 2],
    pub z: [f64; 2],
}

impl std::str::FromStr for TargetBox {
    type Err = Error;
    /// `X0:X1,Y0:Y1,Z0:Z1`, m.
    fn from_str(s: &str) -> Result<Self> {
        let bad = |why: String| Error::Range(format!("--target `{s}`: {why} (expected X0:X1,Y0:Y1,Z0:Z1 in metres, e.g. -20:20,-15:15,0:5)"));
        let parts: Vec<&str> = s.split(',').collect();
        if parts.len() != 3 {
            return Err(bad(format!("{} comma-separated ranges, not 3", parts.len())));
        }
        let mut axes = [[0.0; 2]; 3];
        for (axis, (part, name)) in parts.iter().zip(["x", "y", "z"]).enumerate() {
            let (a, b) = part.split_once(':').ok_or_else(|| bad(format!("the {name} range `{part}` is not LO:HI")))?;
            let number = |t: &str| t.trim().parse::<f64>().ok().filter(|v| v.is_finite());
            let (Some(lo), Some(hi)) = (number(a), number(b)) else {
                return Err(bad(format!("the {name} range `{part}` is not two finite numbers")));
            };
            if lo > hi {
                return Err(bad(format!("the {name} range {lo}:{hi} is empty (LO > HI)")));
            }
            let limit = crate::config::MAX_COORDINATE_M;
            if lo.abs().max(hi.abs()) > limit {
                return Err(bad(format!("the {name} range reaches beyond {} m: cablespace resolves rigs up to 10 km", crate::config::num(limit))));
            }
            axes[axis] = [lo, hi];
        }
        Ok(TargetBox { x: axes[0], y: axes[1], z: axes[2] })
    }
}

impl TargetBox {
    /// "x -20:20, y -15:15, z 0:5 m".
    pub fn describe(&self) -> String {
        format!("x {}:{}, y {}:{}, z {}:{} m", self.x[0], self.x[1], self.y[0], self.y[1], self.z[0], self.z[1])
    }

    pub(super) fn axes(&self) -> [[f64; 2]; 3] {
        [self.x, self.y, self.z]
    }
}

/// The box's nodes: per axis, `n` evenly spaced values from lo to hi (both
/// included) with the spacing at most the one asked for.
#[derive(Debug, Clone)]
pub struct BoxNodes {
    pub axes: [Vec<f64>; 3],
}

impl BoxNodes {
    pub fn new(target: &TargetBox, spacing: f64) -> Result<BoxNodes> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(Error::Range(format!("the sampling spacing {spacing} m must be a positive number of metres")));
        }
        let mut count = 1.0f64;
        let axes = target.axes().map(|[lo, hi]| {
            let intervals = ((hi - lo) / spacing - 1e-9).ceil().max(0.0);
            count *= intervals + 1.0;
            (intervals, lo, hi)
        });
        if count > MAX_BOX_NODES as f64 {
            return Err(Error::Range(format!(
                "the target box {} at {spacing} m spacing has {count:.3e} nodes, more than {MAX_BOX_NODES}: use a larger --spacing",
                target.describe()
            )));
        }
        Ok(BoxNodes {
            axes: axes.map(|(n, lo, hi)| {
                let n = n as usize;
                (0..=n).map(|i| if i == n { hi } else { lo + (hi - lo) * i as f64 / n.max(1) as f64 }).collect()
            }),
        })
    }

    pub fn len(&self) -> usize {
        self.axes.iter().map(Vec::len).product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn shape(&self) -> [usize; 3] {
        self.axes.each_ref().map(Vec::len)
    }

    /// Node `i` (x fastest).
    pub fn node(&self, i: usize) -> DVec3 {
        let [nx, ny, _] = self.shape();
        // + 0.0: no -0 in the outputs.
        DVec3::new(self.axes[0][i % nx], self.axes[1][(i / nx) % ny], self.axes[2][i / (nx * ny)]) + DVec3::ZERO
    }

    /// Whether node `i` is on the box's surface (an end of some axis).
    pub fn on_surface(&self, i: usize) -> bool {
        let [nx, ny, nz] = self.shape();
        let (a, b, c) = (i % nx, (i / nx) % ny, i / (nx * ny));
        a == 0 || a + 1 == nx || b == 0 || b + 1 == ny || c == 0 || c + 1 == nz
    }
}
