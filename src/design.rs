//! Design answers: the question the paper's section 3 answers by eye,
//! computed. [`min_mast_height`] finds the lowest mast height whose dynamic
//! ground footprint reaches a required side.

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
    /// Bisection tolerance on H, m.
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
    /// and the side there; `None` when no scanned height reaches it.
    pub mast_height_m: Option<f64>,
    pub side_at_answer_m: Option<f64>,
    /// The side just below the answer (H − tolerance), m.
    pub side_below_answer_m: Option<f64>,
    /// The widest side scanned and its H, m.
    pub widest_side_m: Option<f64>,
    pub widest_at_m: Option<f64>,
    /// Every height evaluated: (H, side), scan then bisection.
    pub evaluations: Vec<(f64, Option<f64>)>,
    pub tolerance_m: f64,
}

/// Scan H upward in `step_m` to the first height whose side reaches the
/// target, then bisect between it and the scanned height below (where the
/// side is short) to `tolerance_m`. The side is not monotone in H (it rises
/// steeply at low masts, then shrinks slowly), so the scan finds the lowest
/// crossing at the scan's resolution and the bisection refines it.
pub fn min_mast_height(base: &Scenario, search: &MastSearch) -> Result<MastAnswer> {
    let s = search;
    let positive = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 { Ok(()) } else { Err(Error::Invalid(format!("{name} {v} must be a positive number of metres"))) }
    };
    positive("--footprint-side", s.footprint_side_m)?;
    positive("--step", s.step_m)?;
    positive("--tolerance", s.tolerance_m)?;
    positive("--spacing", s.spacing_m)?;
    positive("the lowest mast height", s.lowest_m)?;
    if s.highest_m < s.lowest_m {
        return Err(Error::Invalid(format!("the mast-height range {}:{} is empty", s.lowest_m, s.highest_m)));
    }
    let steps = ((s.highest_m - s.lowest_m) / s.step_m + 1e-9).floor() as usize;
    if steps > 100_000 {
        return Err(Error::Invalid(format!("the scan {}:{}:{} has {steps} heights; use a larger --step", s.lowest_m, s.highest_m, s.step_m)));
    }
    let mut evaluations = Vec::new();
    let mut side = |h: f64| -> Result<Option<f64>> {
        let v = dynamic_side_at(base, h, s.spacing_m)?;
        evaluations.push((h, v));
        Ok(v)
    };
    let reaches = |v: Option<f64>| v.is_some_and(|v| v >= s.footprint_side_m);
    let mut below: Option<f64> = None;
    let mut found = None;
    for i in 0..=steps {
        let h = s.lowest_m + i as f64 * s.step_m;
        if reaches(side(h)?) {
            found = Some(h);
            break;
        }
        below = Some(h);
    }
    let (mut answer, mut side_below) = (None, None);
    if let Some(mut hi) = found {
        if let Some(mut lo) = below {
            while hi - lo > s.tolerance_m {
                let mid = 0.5 * (lo + hi);
                if reaches(side(mid)?) { hi = mid } else { lo = mid }
            }
            side_below = side(hi - s.tolerance_m)?;
        }
        answer = Some(hi);
    }
    let side_at_answer = match answer {
        Some(h) => evaluations.iter().rev().find(|(x, _)| *x == h).and_then(|(_, v)| *v),
        None => None,
    };
    let widest = evaluations.iter().filter_map(|(h, v)| v.map(|v| (v, *h))).max_by(|a, b| a.0.total_cmp(&b.0));
    Ok(MastAnswer {
        footprint_side_m: s.footprint_side_m,
        acceleration_m_s2: base.motion.acceleration,
        mast_height_m: answer,
        side_at_answer_m: side_at_answer,
        side_below_answer_m: side_below,
        widest_side_m: widest.map(|w| w.0),
        widest_at_m: widest.map(|w| w.1),
        evaluations,
        tolerance_m: s.tolerance_m,
    })
}
