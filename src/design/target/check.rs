//! Whether a scenario's dynamic workspace holds the box's nodes, and the
//! node and limit that bind when it does not.

use super::*;

/// The box against one scenario.
pub(super) struct Check<'a> {
    pub(super) nodes: &'a BoxNodes,
}

impl Check<'_> {
    pub(super) fn evaluator(s: &Scenario) -> PoseEvaluator {
        PoseEvaluator::new(&s.robot, &s.motion)
    }

    /// Whether every sampled node is in the dynamic workspace: surface
    /// nodes first, then the interior, stopping at the first node outside.
    pub(super) fn inside(&self, e: &PoseEvaluator) -> bool {
        let n = self.nodes.len();
        let outside = |i: &usize| !Workspace::Dynamic.at(e, self.nodes.node(*i));
        let surface = (0..n).into_par_iter().filter(|i| self.nodes.on_surface(*i)).find_any(outside);
        surface.is_none() && (0..n).into_par_iter().filter(|i| !self.nodes.on_surface(*i)).find_any(outside).is_none()
    }

    /// Nodes outside, counted on the surface (and in the interior when the
    /// surface is all inside): how far a value is from covering the box.
    /// `None` where that is `limit` or more: the count stops once `limit`
    /// nodes are found outside (how the best of many failing values is found
    /// without counting each in full).
    pub(super) fn outside_count_below(&self, e: &PoseEvaluator, limit: usize) -> Option<usize> {
        let n = self.nodes.len();
        let count = |surface: bool| {
            let found = AtomicUsize::new(0);
            let reached = (0..n)
                .into_par_iter()
                .filter(|i| self.nodes.on_surface(*i) == surface)
                .any(|i| !Workspace::Dynamic.at(e, self.nodes.node(i)) && found.fetch_add(1, Ordering::Relaxed) + 1 >= limit);
            (!reached).then(|| found.into_inner())
        };
        match count(true)? {
            0 => count(false),
            c => Some(c),
        }
    }

    /// The smallest margin of the six axis cases at x, and its case.
    pub(super) fn weakest(e: &PoseEvaluator, x: DVec3) -> (f64, usize) {
        let m = e.margins_at(x);
        (1..7).map(|c| (m[c], c)).fold((f64::INFINITY, 1), |a, b| if b.0 < a.0 { b } else { a })
    }

    /// The worst node outside and what binds there.
    pub(super) fn binding(&self, s: &Scenario, value: f64) -> Result<Option<Binding>> {
        let e = Self::evaluator(s);
        let n = self.nodes.len();
        let (count, worst) = (0..n)
            .into_par_iter()
            .filter_map(|i| {
                let x = self.nodes.node(i);
                (!Workspace::Dynamic.at(&e, x)).then(|| (1usize, Some((Self::weakest(&e, x).0, i))))
            })
            .reduce(
                || (0, None),
                |a, b| {
                    let w = match (a.1, b.1) {
                        (Some(p), Some(q)) => Some(if q.0 < p.0 || (q.0 == p.0 && q.1 < p.1) { q } else { p }),
                        (p, q) => p.or(q),
                    };
                    (a.0 + b.0, w)
                },
            );
        let Some((_, i)) = worst else { return Ok(None) };
        let x = self.nodes.node(i);
        // With wind: the pose under the wind that binds its weakest case
        // (zero without wind), where the tensions miss their limits.
        let wind = e.binding_wind(x, Self::weakest(&e, x).1);
        let robot = if wind == DVec3::ZERO { s.robot.clone() } else { crate::geometry::Robot { external_force: s.robot.external_force - wind, ..s.robot.clone() } };
        let report = inspect_pose(&robot, &s.motion, x)?;
        let failing = report.cases.iter().filter(|c| c.case != LoadCase::Static.label() && !c.feasible);
        let case = failing.min_by(|a, b| a.margin_n.unwrap_or(f64::NEG_INFINITY).total_cmp(&b.margin_n.unwrap_or(f64::NEG_INFINITY)));
        let (load_case, limit, margin) = match case {
            Some(c) if report.degenerate.is_none() => {
                // Rigs of m ≠ 4 cables report no closest tensions: their
                // miss is the margin's.
                let outside = c.margin_n.filter(|m| *m < -1e-6 * s.robot.tension_max);
                let limit = if let Some(reason) = &c.reason {
                    // Heavy cables say why themselves.
                    reason.clone()
                } else if let Some(why) = &report.cable_limit {
                    why.clone()
                } else if let (true, Some(m)) = (c.limit_misses.is_empty(), outside) {
                    format!("the required force lies {:.2} N outside the forces the cables can supply", -m)
                } else if c.limit_misses.is_empty() {
                    "its tensions sit on a limit, within rounding".to_string()
                } else {
                    c.limit_misses.iter().map(|m| format!("cable {} at {} by {:.2} N", m.cable, m.limit, m.by_n)).collect::<Vec<_>>().join("; ")
                };
                (c.case, limit, c.margin_n)
            }
            _ => ("degenerate", report.degenerate.clone().unwrap_or_else(|| "no tensions hold the pose".into()), None),
        };
        Ok(Some(Binding { value, node: x.to_array(), load_case, limit, margin_n: margin, nodes_outside: count }))
    }

    /// The smallest margin over every node.
    ///
    /// With heavy cables each node's margin costs a branch and bound; cheap
    /// bounds first ([`PoseEvaluator::axis_margin_bounds_at`]) leave out
    /// every node whose lower bound (less the margin's tolerance) lies above
    /// the least upper bound: none of those can be the weakest.
    pub(super) fn margin(&self, s: &Scenario) -> Margin {
        let e = Self::evaluator(s);
        let n = self.nodes.len();
        let candidates: Vec<usize> = match (0..n).into_par_iter().map(|i| e.axis_margin_bounds_at(self.nodes.node(i))).collect::<Option<Vec<_>>>() {
            None => (0..n).collect(),
            Some(bounds) => {
                let cut = bounds.iter().map(|b| b.1).fold(f64::INFINITY, f64::min);
                (0..n).filter(|&i| bounds[i].0 - bounds[i].2 <= cut).collect()
            }
        };
        let (m, c, i) = candidates
            .into_par_iter()
            .map(|i| {
                let (m, c) = Self::weakest(&e, self.nodes.node(i));
                (m, c, i)
            })
            .reduce(|| (f64::INFINITY, 1, usize::MAX), |a, b| if b.0 < a.0 || (b.0 == a.0 && b.2 < a.2) { b } else { a });
        let kind = if s.robot.model().is_heavy() { "vertical-force margin" } else { "capacity margin" };
        Margin { margin_n: m, node: self.nodes.node(i.min(self.nodes.len() - 1)).to_array(), load_case: LoadCase::ALL[c].label(), kind }
    }
}
