//! The lattice of multiples of the tolerance a parameter is searched on,
//! its bisection, and the three searches (one per parameter's monotony).

use super::*;

/// The searched function: the box inside at the lattice value k·tolerance.
pub(super) struct Lattice<'a> {
    pub(super) base: &'a Scenario,
    pub(super) parameter: Parameter,
    pub(super) check: Check<'a>,
    pub(super) tolerance: f64,
    pub(super) decimals: usize,
    pub(super) evaluations: AtomicUsize,
    pub(super) on_step: &'a (dyn Fn(&DesignStep) + Sync),
    pub(super) started: std::time::Instant,
}

impl Lattice<'_> {
    /// k·tolerance, rounded to the tolerance's decimals (4.37, not
    /// 4.370000000000001).
    pub(super) fn value(&self, k: i64) -> f64 {
        let v = k as f64 * self.tolerance;
        if self.decimals <= 12 { format!("{v:.*}", self.decimals).parse().unwrap_or(v) } else { v }
    }

    pub(super) fn scenario(&self, k: i64) -> Result<Scenario> {
        self.parameter.scenario_at(self.base, self.value(k))
    }

    pub(super) fn inside(&self, k: i64) -> Result<bool> {
        let evaluation = self.evaluations.fetch_add(1, Ordering::Relaxed) + 1;
        let inside = self.check.inside(&Check::evaluator(&self.scenario(k)?));
        (self.on_step)(&DesignStep { value: self.value(k), inside, evaluation, seconds: self.started.elapsed().as_secs_f64() });
        Ok(inside)
    }

    /// Bisect between a lattice point that is inside and one that is not,
    /// until they are neighbours; returns (inside, outside).
    pub(super) fn bisect(&self, mut good: i64, mut bad: i64) -> Result<(i64, i64)> {
        while (good - bad).abs() > 1 {
            let mid = bad + (good - bad) / 2;
            if self.inside(mid)? { good = mid } else { bad = mid }
        }
        Ok((good, bad))
    }
}

/// The three searches of [`design`], one per parameter's monotony, over
/// lattice indices k (value k·tolerance); `scanned` collects the values
/// checked before any bisection (the failure's "best" is taken among them).
impl Lattice<'_> {
    /// The lowest mast height: scan up from `k_first` in steps of `step_k`
    /// to the first value inside, then bisect back to the one before.
    pub(super) fn lowest_inside(&self, k_first: i64, k_hi: i64, step_k: i64, scanned: &mut Vec<i64>) -> Result<Found> {
        let mut prev: Option<i64> = None;
        let mut hit = None;
        let mut k = k_first;
        loop {
            scanned.push(k);
            if self.inside(k)? {
                hit = Some(match prev {
                    None => (k, None),
                    Some(b) => {
                        let (good, bad) = self.bisect(k, b)?;
                        (good, Some(bad))
                    }
                });
                break;
            }
            if k == k_hi {
                break;
            }
            prev = Some(k);
            k = (k + step_k).min(k_hi);
        }
        Ok(hit)
    }

    /// The smallest t_max (covering is monotone in it): from `start` (the
    /// configured t_max, clamped to the range), doubled until the box is
    /// inside; below an inside value, the range's first valid value, unless
    /// that is inside too.
    pub(super) fn least_inside_from(&self, start: i64, k_first: i64, k_hi: i64, scanned: &mut Vec<i64>) -> Result<Found> {
        let mut k = start;
        let mut bad = None;
        let good = loop {
            scanned.push(k);
            if self.inside(k)? {
                break Some(k);
            }
            bad = Some(k);
            if k == k_hi {
                break None;
            }
            k = k.saturating_mul(2).min(k_hi);
        };
        Ok(match (good, bad) {
            (None, _) => None,
            (Some(g), Some(b)) => Some(self.bisect(g, b).map(|(g, b)| (g, Some(b)))?),
            (Some(g), None) if g == k_first => Some((g, None)),
            (Some(g), None) => {
                scanned.push(k_first);
                if self.inside(k_first)? { Some((k_first, None)) } else { Some(self.bisect(g, k_first).map(|(g, b)| (g, Some(b)))?) }
            }
        })
    }

    /// The largest value of a parameter whose covering values run from the
    /// range's first up to the answer (t_min always; the acceleration where
    /// the force sets are convex): from the configured value (clamped to
    /// the range), bisect up to the range's top where it covers the box,
    /// else down to the range's first value.
    pub(super) fn largest_monotone(&self, k_conf: i64, k_first: i64, k_hi: i64, scanned: &mut Vec<i64>) -> Result<Found> {
        let c = k_conf.clamp(k_first, k_hi);
        scanned.push(c);
        if self.inside(c)? {
            if c == k_hi {
                return Ok(Some((c, None)));
            }
            scanned.push(k_hi);
            if self.inside(k_hi)? {
                return Ok(Some((k_hi, None)));
            }
            let (good, bad) = self.bisect(c, k_hi)?;
            return Ok(Some((good, Some(bad))));
        }
        if c == k_first {
            return Ok(None);
        }
        scanned.push(k_first);
        if !self.inside(k_first)? {
            return Ok(None);
        }
        let (good, bad) = self.bisect(k_first, c)?;
        Ok(Some((good, Some(bad))))
    }

    /// The largest payload: a feasible mass (the configured one `k_conf`,
    /// else scanning down from the range's top), then bisect up to the top
    /// of the interval of masses that cover the box.
    /// `stepped` tells whether the scan ran (the configured mass did not
    /// cover the box).
    pub(super) fn largest_inside(&self, k_conf: i64, k_first: i64, k_hi: i64, step_k: i64, scanned: &mut Vec<i64>, stepped: &mut bool) -> Result<Found> {
        let mut anchor = None;
        let conf_checked = (k_first..=k_hi).contains(&k_conf);
        if conf_checked {
            scanned.push(k_conf);
            if self.inside(k_conf)? {
                anchor = Some((k_conf, None));
            }
        }
        *stepped = anchor.is_none();
        if anchor.is_none() {
            let mut prev = None;
            let mut k = k_hi;
            loop {
                if !(conf_checked && k == k_conf) {
                    scanned.push(k);
                    if self.inside(k)? {
                        anchor = Some((k, prev));
                        break;
                    }
                }
                if k == k_first {
                    break;
                }
                prev = Some(k);
                k = (k - step_k).max(k_first);
            }
        }
        Ok(match anchor {
            None => None,
            Some((a, above)) => {
                let above = match above {
                    Some(b) => Some(b),
                    None if a < k_hi => {
                        scanned.push(k_hi);
                        if self.inside(k_hi)? { None } else { Some(k_hi) }
                    }
                    None => None,
                };
                match above {
                    Some(b) => {
                        let (good, bad) = self.bisect(a, b)?;
                        Some((good, Some(bad)))
                    }
                    None => Some((k_hi, None)),
                }
            }
        })
    }
}

/// Decimals a tolerance is written with: 0.01 → 2, 1 → 0, 0.005 → 3.
pub(super) fn decimals_of(v: f64) -> usize {
    let s = format!("{v}");
    if s.contains(['e', 'E']) { 13 } else { s.split_once('.').map_or(0, |(_, d)| d.len()) }
}

/// Where a search ended: the answer and its neighbour outside the box
/// (`None` at the range's end), or `None` where no value of the range
/// covers it.
pub(super) type Found = Option<(i64, Option<i64>)>;
