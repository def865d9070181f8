//! Design answers: the question the paper's section 3 answers by eye,
//! computed. [`min_mast_height`] finds the lowest mast height whose dynamic
//! ground footprint reaches a required side, and every range of heights that
//! does; [`design`] (in `design/target.rs`) the lowest mast height, smallest
//! t_max or largest payload whose dynamic workspace holds a target box.

use serde::Serialize;

use crate::config::Scenario;
use crate::error::{Error, Result};
use crate::sections::footprint::dynamic_side_at;

/// The search of [`min_mast_height`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MastSearch {
    /// Required side of the dynamic ground footprint along the median, m.
    pub footprint_side_m: f64,
    /// Heights scanned, m: from `lowest_m` to `highest_m` in `step_m`.
    pub lowest_m: f64,
    pub highest_m: f64,
    pub step_m: f64,
    /// Bisection tolerance on H, m (below `step_m`).
    pub tolerance_m: f64,
    /// Ground grid spacing of the side measurement (its outward search step
    /// is a quarter of this), m.
    pub spacing_m: f64,
}

/// The answer.
#[derive(Debug, Clone, Serialize)]
pub struct MastAnswer {
    pub footprint_side_m: f64,
    pub acceleration_m_s2: f64,
    /// The lowest H (within the tolerance) whose side reaches the target,
    /// and the side there; `None` when no height found reaches it.
    pub mast_height_m: Option<f64>,
    pub side_at_answer_m: Option<f64>,
    /// The side at the highest height known to fall short below the answer.
    pub side_below_answer_m: Option<f64>,
    /// Every range [from, to] of H (ends bisected) whose side reaches the
    /// target; `to` is the scan's top when the range runs past it.
    pub ranges_m: Vec<[f64; 2]>,
    /// The widest side found (scan, then golden-section refinement) and its H.
    pub widest_side_m: Option<f64>,
    pub widest_at_m: Option<f64>,
    /// The side at the configuration's own mast height, when it has one.
    pub configured_height_m: Option<f64>,
    pub side_at_configured_height_m: Option<f64>,
    /// Number of heights evaluated.
    pub evaluations: usize,
    /// Every scanned height and its side (the refinements are not listed).
    pub scan: Vec<(f64, Option<f64>)>,
    pub step_m: f64,
    pub tolerance_m: f64,
}

/// Scan H upward in `step_m`; bisect each crossing of the target side to
/// `tolerance_m`; refine the widest side by golden-section search around
/// the best scanned height, and when that peak reaches the target between
/// two short scanned heights, bisect its flanks too. The side is not
/// monotone in H (it rises steeply at low masts, then shrinks slowly), so
/// the answer is the lowest crossing; a window narrower than the scan step
/// away from the peak can be missed, which the step bounds.
pub fn min_mast_height(base: &Scenario, search: &MastSearch) -> Result<MastAnswer> {
    let s = search;
    let positive = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 { Ok(()) } else { Err(Error::Range(format!("the {name} {v} m must be a positive number of metres"))) }
    };
    positive("footprint side", s.footprint_side_m)?;
    positive("scan step", s.step_m)?;
    positive("tolerance", s.tolerance_m)?;
    positive("the ground grid spacing", s.spacing_m)?;
    positive("the lowest mast height", s.lowest_m)?;
    if !(s.highest_m.is_finite() && s.highest_m >= s.lowest_m) {
        return Err(Error::Range(format!("the mast-height range {}:{} is empty", s.lowest_m, s.highest_m)));
    }
    if s.highest_m > s.lowest_m && s.step_m > s.highest_m - s.lowest_m {
        return Err(Error::Range(format!("the scan step {} m is longer than the range {}:{}", s.step_m, s.lowest_m, s.highest_m)));
    }
    if s.tolerance_m >= s.step_m {
        return Err(Error::Range(format!("the tolerance {} m must be smaller than the scan step {} m", s.tolerance_m, s.step_m)));
    }
    let steps = ((s.highest_m - s.lowest_m) / s.step_m + 1e-9).floor() as usize;
    if steps > 1_000_000 {
        return Err(Error::Range(format!("the scan {}:{} in {} m steps has {steps} heights, more than a million; use a larger step", s.lowest_m, s.highest_m, s.step_m)));
    }
    let mut f = SideFunction { base, spacing_m: s.spacing_m, target_m: s.footprint_side_m, tolerance_m: s.tolerance_m, evaluations: 0 };
    let mut scan = Vec::with_capacity(steps + 1);
    for i in 0..=steps {
        let h = s.lowest_m + i as f64 * s.step_m;
        scan.push((h, f.side(h)?));
    }
    // The ranges: bisect where consecutive scanned heights change sides.
    let mut ranges: Vec<[f64; 2]> = Vec::new();
    let mut below_answer = None;
    let mut open: Option<f64> = f.reaches(scan[0].1).then_some(scan[0].0);
    for k in 1..scan.len() {
        let ((h0, v0), (h1, v1)) = (scan[k - 1], scan[k]);
        match (f.reaches(v0), f.reaches(v1)) {
            (false, true) => {
                let (h, below) = f.crossing((h0, v0), (h1, v1))?;
                if ranges.is_empty() && open.is_none() {
                    below_answer = below;
                }
                open = Some(h);
            }
            (true, false) => {
                let (h, _) = f.crossing((h1, v1), (h0, v0))?;
                ranges.push([open.take().unwrap_or(s.lowest_m), h]);
            }
            _ => {}
        }
    }
    if let Some(from) = open {
        ranges.push([from, scan[scan.len() - 1].0]);
    }
    // The widest side: golden-section search around the best scanned height.
    let best = scan.iter().enumerate().filter_map(|(i, (_, v))| v.map(|v| (i, v))).max_by(|a, b| a.1.total_cmp(&b.1));
    let (mut widest, mut widest_at) = (best.map(|b| b.1), best.map(|b| scan[b.0].0));
    if let Some((i, _)) = best {
        let (mut a, mut b) = (scan[i.saturating_sub(1)].0, scan[(i + 1).min(steps)].0);
        let phi = 0.5 * (5f64.sqrt() - 1.0);
        while b - a > s.tolerance_m * 0.1 {
            let (c, d) = (b - phi * (b - a), a + phi * (b - a));
            let (vc, vd) = (f.side(c)?.unwrap_or(f64::NEG_INFINITY), f.side(d)?.unwrap_or(f64::NEG_INFINITY));
            if vc >= vd { b = d } else { a = c }
        }
        let h = 0.5 * (a + b);
        let v = f.side(h)?;
        if let Some(v) = v.filter(|v| widest.is_none_or(|w| *v > w)) {
            (widest, widest_at) = (Some(v), Some(h));
        }
    }
    // A peak that reaches the target between two short scanned heights: a
    // window narrower than the step, found by the refinement.
    if let (Some(h), Some(v)) = (widest_at, widest)
        && v >= s.footprint_side_m && !ranges.iter().any(|r| r[0] <= h && h <= r[1]) {
            let lower = scan.iter().rev().find(|(x, _)| *x < h).copied();
            let upper = scan.iter().find(|(x, _)| *x > h).copied();
            let (from, below) = match lower {
                Some(l) => f.crossing(l, (h, Some(v)))?,
                None => (h, None),
            };
            let to = match upper {
                Some(u) => f.crossing(u, (h, Some(v)))?.0,
                None => h,
            };
            if ranges.iter().all(|r| r[0] > from) {
                below_answer = below;
            }
            ranges.push([from, to]);
            ranges.sort_by(|a, b| a[0].total_cmp(&b[0]));
        }
    let answer = ranges.first().map(|r| r[0]);
    let side_at_answer = match answer {
        Some(h) => f.side(h)?,
        None => None,
    };
    let configured = Some(base.rig.mast_height());
    let side_at_configured = match configured {
        Some(h) if h > 0.0 => f.side(h)?,
        _ => None,
    };
    Ok(MastAnswer {
        footprint_side_m: s.footprint_side_m,
        acceleration_m_s2: base.motion.acceleration,
        mast_height_m: answer,
        side_at_answer_m: side_at_answer,
        side_below_answer_m: if answer == Some(s.lowest_m) { None } else { below_answer },
        ranges_m: ranges,
        widest_side_m: widest,
        widest_at_m: widest_at,
        configured_height_m: configured,
        side_at_configured_height_m: side_at_configured,
        evaluations: f.evaluations,
        scan,
        step_m: s.step_m,
        tolerance_m: s.tolerance_m,
    })
}

/// The dynamic footprint side as a function of H, counting evaluations.
struct SideFunction<'a> {
    base: &'a Scenario,
    spacing_m: f64,
    target_m: f64,
    tolerance_m: f64,
    evaluations: usize,
}

impl SideFunction<'_> {
    fn side(&mut self, h: f64) -> Result<Option<f64>> {
        self.evaluations += 1;
        dynamic_side_at(self.base, h, self.spacing_m)
    }

    fn reaches(&self, v: Option<f64>) -> bool {
        v.is_some_and(|v| v >= self.target_m)
    }

    /// Bisect between a height whose side falls short and one whose side
    /// reaches the target, to the tolerance; returns the reaching end and
    /// the side at the short end.
    fn crossing(&mut self, short: (f64, Option<f64>), long: (f64, Option<f64>)) -> Result<(f64, Option<f64>)> {
        let (mut short, mut long) = (short, long);
        while (long.0 - short.0).abs() > self.tolerance_m {
            let mid = 0.5 * (short.0 + long.0);
            let v = self.side(mid)?;
            if self.reaches(v) { long = (mid, v) } else { short = (mid, v) }
        }
        Ok((long.0, short.1))
    }
}

mod target;
pub use target::{BoxNodes, Binding, DesignAnswer, DesignSearch, DesignStep, MAX_BOX_NODES, Margin, Parameter, TargetBox, design};
