//! Reduction of an acceleration set to the points that matter.
//!
//! A pose sustains every acceleration of a set exactly when it sustains the
//! vertices of the set's convex hull (the required force is affine in Ẍ and
//! the available-force zonotope is convex). A camera move sampled at 1 kHz
//! gives tens of thousands of vectors, most of them inside that hull: a
//! straight move's accelerations are collinear (two extremes matter), a move
//! in a plane gives a polygon. [`hull_candidates`] drops the points it can
//! prove are inside the hull of the kept ones and keeps the rest, so the set
//! test stays exact while its cost follows the hull, not the sample count.

use glam::DVec3;

/// Points within this fraction of the set's diameter of a plane, line or
/// point count as on it. A dropped point lies at most this far (relative)
/// outside the hull of the kept ones: for Table 1 and a 10 m/s² set that is
/// 3·10⁻¹¹ N of required force, far inside every tolerance of the tests.
pub const RELATIVE_TOLERANCE: f64 = 1e-12;

/// A subset of `points` (distinct, in their first order of appearance)
/// whose convex hull contains every point of `points` (to
/// [`RELATIVE_TOLERANCE`]). It holds every vertex of the hull; in one and
/// two dimensions it is exactly the vertex set, in three it may keep some
/// non-vertices (those the 3-D filter cannot rule out cheaply).
pub fn hull_candidates(points: &[DVec3]) -> Vec<DVec3> {
    let distinct = distinct(points);
    if distinct.len() <= 2 {
        return distinct;
    }
    let p0 = distinct[0];
    let p1 = farthest(&distinct, |p| p.distance_squared(p0));
    let diameter = p1.distance(p0);
    let tol = RELATIVE_TOLERANCE * diameter;
    if diameter == 0.0 {
        return vec![p0];
    }
    let e1 = (p1 - p0) / diameter;
    let off_line = |p: DVec3| (p - p0).reject_from_normalized(e1).length();
    let p2 = farthest(&distinct, off_line);
    if off_line(p2) <= tol {
        // Collinear: the two extremes along the line.
        let s = |i: &usize| (distinct[*i] - p0).dot(e1);
        let lo = (0..distinct.len()).min_by(|a, b| s(a).total_cmp(&s(b))).unwrap_or(0);
        let hi = (0..distinct.len()).max_by(|a, b| s(a).total_cmp(&s(b))).unwrap_or(0);
        return in_order(&distinct, vec![lo, hi]);
    }
    let normal = e1.cross(p2 - p0).normalize();
    let off_plane = |p: DVec3| (p - p0).dot(normal).abs();
    let p3 = farthest(&distinct, off_plane);
    if off_plane(p3) <= tol {
        let e2 = normal.cross(e1);
        let uv: Vec<[f64; 2]> = distinct.iter().map(|p| [(*p - p0).dot(e1), (*p - p0).dot(e2)]).collect();
        return in_order(&distinct, convex_polygon(&uv));
    }
    filter_3d(&distinct, [p0, p1, p2, p3], tol)
}

/// Distinct points (as `==` sees them), first occurrence first.
fn distinct(points: &[DVec3]) -> Vec<DVec3> {
    let mut seen = std::collections::HashSet::with_capacity(points.len());
    points
        .iter()
        .copied()
        .filter(|p| seen.insert([(p.x + 0.0).to_bits(), (p.y + 0.0).to_bits(), (p.z + 0.0).to_bits()]))
        .collect()
}

fn farthest(points: &[DVec3], key: impl Fn(DVec3) -> f64) -> DVec3 {
    points.iter().copied().max_by(|a, b| key(*a).total_cmp(&key(*b))).unwrap_or(DVec3::ZERO)
}

/// The points at `indices`, in the order they appear in `all` (keeps the
/// reduction deterministic and independent of the hull walk's order).
fn in_order(all: &[DVec3], mut indices: Vec<usize>) -> Vec<DVec3> {
    indices.sort_unstable();
    indices.dedup();
    indices.into_iter().map(|i| all[i]).collect()
}

/// Indices of the strict vertices of the convex hull of planar points
/// (Andrew's monotone chain; points on edges are dropped, they are convex
/// combinations of the edge's ends).
fn convex_polygon(uv: &[[f64; 2]]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..uv.len()).collect();
    order.sort_by(|&a, &b| uv[a][0].total_cmp(&uv[b][0]).then(uv[a][1].total_cmp(&uv[b][1])));
    let cross = |o: usize, a: usize, b: usize| {
        (uv[a][0] - uv[o][0]) * (uv[b][1] - uv[o][1]) - (uv[a][1] - uv[o][1]) * (uv[b][0] - uv[o][0])
    };
    let chain = |iter: &mut dyn Iterator<Item = usize>| {
        let mut hull: Vec<usize> = Vec::new();
        for i in iter {
            while hull.len() >= 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], i) <= 0.0 {
                hull.pop();
            }
            hull.push(i);
        }
        hull.pop();
        hull
    };
    let mut ring = chain(&mut order.iter().copied());
    ring.extend(chain(&mut order.iter().rev().copied()));
    ring
}

/// Three dimensions: the Akl–Toussaint filter. The extreme points in a
/// fixed set of directions, plus the four points that span the set, are
/// points of the hull; so is their centroid g. Their own hull P is inside
/// the set's hull, so every point inside P can go. P's facets are found by
/// brute force over triples (there are at most ~100 vertices), in floating
/// point, so they only guide: a point is dropped when its barycentric
/// coordinates in a tetrahedron (g, facet) prove it inside, which is sound
/// whatever roundoff did to the facet search.
fn filter_3d(points: &[DVec3], spanning: [DVec3; 4], tol: f64) -> Vec<DVec3> {
    let mut directions = Vec::new();
    for x in -1..=1 {
        for y in -1..=1 {
            for z in -1..=1 {
                if (x, y, z) != (0, 0, 0) {
                    directions.push(DVec3::new(x as f64, y as f64, z as f64).normalize());
                }
            }
        }
    }
    // A Fibonacci sphere for the directions in between.
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let n = 64;
    for i in 0..n {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
        let r = (1.0 - z * z).sqrt();
        directions.push(DVec3::new(r * (golden * i as f64).cos(), r * (golden * i as f64).sin(), z));
    }
    let mut vertices: Vec<DVec3> = spanning.to_vec();
    for d in directions {
        let p = farthest(points, |p| p.dot(d));
        if !vertices.contains(&p) {
            vertices.push(p);
        }
    }
    let centroid = vertices.iter().copied().sum::<DVec3>() / vertices.len() as f64;
    // Candidate facets of P: triples with every vertex on one side.
    let mut facets: Vec<(DVec3, f64, glam::DMat3, glam::DMat3)> = Vec::new();
    let m = vertices.len();
    for a in 0..m {
        for b in a + 1..m {
            for c in b + 1..m {
                let (va, vb, vc) = (vertices[a], vertices[b], vertices[c]);
                let normal = (vb - va).cross(vc - va);
                if normal.length_squared() == 0.0 {
                    continue;
                }
                let normal = normal.normalize();
                let offset = normal.dot(va);
                let sign = if normal.dot(centroid) < offset { 1.0 } else { -1.0 };
                if vertices.iter().all(|v| sign * (v.dot(normal) - offset) <= tol) {
                    let tetra = glam::DMat3::from_cols(va - centroid, vb - centroid, vc - centroid);
                    if tetra.determinant().abs() > 0.0 {
                        facets.push((normal * sign, offset * sign, tetra, tetra.inverse()));
                    }
                }
            }
        }
    }
    // Proof that p is in the tetrahedron (g, a, b, c) ⊂ P: coordinates
    // λ = M⁻¹(p − g) non-negative with sum ≤ 1, and M·λ reproducing p − g.
    let proven_inside = |p: DVec3| {
        facets.iter().any(|(normal, offset, tetra, inverse)| {
            if p.dot(*normal) > offset + tol {
                return false;
            }
            let lambda = *inverse * (p - centroid);
            let eps = RELATIVE_TOLERANCE;
            if lambda.min_element() < -eps || lambda.element_sum() > 1.0 + eps {
                return false;
            }
            (*tetra * lambda - (p - centroid)).length() <= tol
        })
    };
    points.iter().copied().filter(|p| vertices.contains(p) || !proven_inside(*p)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// The support function max_j n·p_j in `directions`: equal for a set and
    /// its reduction exactly when the reduction lost no hull vertex (up to
    /// directions the sample misses, hence many of them).
    fn support_gap(all: &[DVec3], kept: &[DVec3], rng: &mut impl RngExt) -> f64 {
        let mut worst: f64 = 0.0;
        for _ in 0..4000 {
            let d = DVec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            if d.length() < 1e-3 {
                continue;
            }
            let d = d.normalize();
            let h = |s: &[DVec3]| s.iter().map(|p| p.dot(d)).fold(f64::NEG_INFINITY, f64::max);
            worst = worst.max(h(all) - h(kept));
        }
        worst
    }

    fn check(all: &[DVec3], kept: &[DVec3], rng: &mut impl RngExt) {
        assert!(kept.iter().all(|p| all.contains(p)), "kept points come from the set");
        let diameter = all.iter().flat_map(|a| all.iter().map(move |b| a.distance(*b))).fold(0.0, f64::max);
        let gap = support_gap(all, kept, rng);
        assert!(gap <= 1e-12 * diameter.max(1.0), "support function lost {gap}");
    }

    #[test]
    fn a_straight_move_keeps_its_two_extremes() {
        // Minimum-jerk profile along one direction: collinear accelerations.
        let d = DVec3::new(0.3, -0.2, 0.93).normalize();
        let all: Vec<DVec3> =
            (0..500).map(|i| d * (2.0 * std::f64::consts::PI * i as f64 / 499.0).sin() * 3.7).collect();
        let kept = hull_candidates(&all);
        assert_eq!(kept.len(), 2, "{kept:?}");
        check(&all, &kept, &mut rand::rngs::StdRng::seed_from_u64(1));
    }

    #[test]
    fn a_planar_move_keeps_its_polygon() {
        // An orbit's accelerations (a circle) plus points inside it.
        let mut rng = rand::rngs::StdRng::seed_from_u64(2);
        let mut all: Vec<DVec3> = (0..360)
            .map(|i| {
                let t = (i as f64).to_radians();
                DVec3::new(5.0 * t.cos(), 5.0 * t.sin(), 0.0)
            })
            .collect();
        let circle = all.len();
        all.extend((0..2000).map(|_| DVec3::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0), 0.0)));
        let kept = hull_candidates(&all);
        assert_eq!(kept.len(), circle, "every circle point is a vertex, no inner one is");
        check(&all, &kept, &mut rng);
        // The same in a tilted plane, with a hovering sample repeated.
        let tilt = glam::DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.7);
        let mut tilted: Vec<DVec3> = all.iter().map(|p| tilt * *p + DVec3::new(0.0, 0.0, 9.8)).collect();
        tilted.push(tilted[0]);
        let kept = hull_candidates(&tilted);
        assert_eq!(kept.len(), circle);
        check(&tilted, &kept, &mut rng);
    }

    #[test]
    fn a_cloud_keeps_its_outside_and_drops_its_inside() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let ball: Vec<DVec3> = (0..20_000)
            .map(|_| loop {
                let p = DVec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
                if p.length() <= 1.0 {
                    break p * 4.0;
                }
            })
            .collect();
        let started = std::time::Instant::now();
        let kept = hull_candidates(&ball);
        eprintln!("ball: {} of {} kept in {:?}", kept.len(), ball.len(), started.elapsed());
        assert!(kept.len() < ball.len() / 4, "{} of {} kept", kept.len(), ball.len());
        check(&ball, &kept, &mut rng);
        // A box's corners and points inside it: exactly the corners.
        let mut boxed: Vec<DVec3> = (0..8)
            .map(|c| DVec3::new(if c & 1 == 0 { -2.0 } else { 2.0 }, if c & 2 == 0 { -1.0 } else { 1.0 }, if c & 4 == 0 { -0.5 } else { 0.5 }))
            .collect();
        boxed.extend((0..1000).map(|_| DVec3::new(rng.random_range(-2.0..2.0), rng.random_range(-1.0..1.0), rng.random_range(-0.5..0.5))));
        let kept = hull_candidates(&boxed);
        assert_eq!(kept, boxed[..8].to_vec());
    }

    #[test]
    fn degenerate_sets() {
        assert!(hull_candidates(&[]).is_empty());
        let p = DVec3::new(1.0, 2.0, 3.0);
        assert_eq!(hull_candidates(&[p, p, p]), vec![p]);
        let q = DVec3::new(-1.0, 0.0, 3.0);
        assert_eq!(hull_candidates(&[p, q, p]), vec![p, q]);
        // A flat box (one half-width zero) is a rectangle: four corners.
        let flat: Vec<DVec3> = (0..8)
            .map(|c| DVec3::new(if c & 1 == 0 { -2.0 } else { 2.0 }, if c & 2 == 0 { -2.0 } else { 2.0 }, 0.0))
            .collect();
        assert_eq!(hull_candidates(&flat).len(), 4);
    }
}
