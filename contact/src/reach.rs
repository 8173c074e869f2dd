//! Where a finger can be: bounds from the workspace and the free-space regions, per step.
//!
//! At every step a finger lies in the workspace and in one of the scene's free-space regions
//! (CT7). So its position lies in the bounding box of `∪_r (region_r(t) ∩ workspace)`, and a
//! finger touching facet `f` at step `t` at parameter `s` (CT3) has its point `a_f + s·e_f`
//! there; with sticking (CT5) the same body point lies there at step `t + 1` too. Each
//! condition on `s` is an interval per region (a segment against a convex polygon), so the
//! parameters a finger can use on facet `f` at step `t` form a union of intervals, computed here
//! exactly; the formulation keeps its hull `[lo, hi]` (within the facet margin) and drops a
//! facet whose set is empty (its binary fixed at 0). A facet flush against a wall, or one whose
//! body points reach the wall at the next step, is unusable.
//!
//! Every test is widened by [`REACH_TOL`] (m), so rounding never removes a usable point: the
//! bounds are implied by the model's rows, never stronger.

use crate::geometry::{Aabb, HalfPlane, Vec2};
use crate::scene::Scene;

/// Slack (m) on every half-plane test: bounds are widened, never tightened, by rounding.
pub const REACH_TOL: f64 = 1e-7;

/// The reachable set of one scene's fingers (the same for every finger: they share the
/// workspace and the regions).
#[derive(Clone, Debug, PartialEq)]
pub struct Reach {
    /// Per step: the bounding box of the free space inside the workspace (`None` when no region
    /// meets the workspace: then no plan exists).
    pub position: Vec<Option<Aabb>>,
    /// Per step and per finger facet (in the order of `Object::finger_facets`): the hull
    /// `[lo, hi]` of the contact parameters a finger can use, within the facet margin, or
    /// `None` when the facet cannot be touched at that step.
    pub contact: Vec<Vec<Option<(f64, f64)>>>,
}

/// The workspace as four half-planes.
fn workspace_planes(ws: Aabb) -> [HalfPlane; 4] {
    [
        HalfPlane::new(Vec2::new(1.0, 0.0), ws.max.x),
        HalfPlane::new(Vec2::new(-1.0, 0.0), -ws.min.x),
        HalfPlane::new(Vec2::new(0.0, 1.0), ws.max.y),
        HalfPlane::new(Vec2::new(0.0, -1.0), -ws.min.y),
    ]
}

/// Clips a convex polygon by a half-plane `a·p ≤ b + tol` (Sutherland–Hodgman, one edge).
fn clip(poly: &[Vec2], h: HalfPlane, tol: f64) -> Vec<Vec2> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    let n = poly.len();
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (dp, dq) = (h.violation(p) - tol, h.violation(q) - tol);
        if dp <= 0.0 {
            out.push(p);
        }
        if (dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0) {
            out.push(p + (q - p) * (dp / (dp - dq)));
        }
    }
    out
}

/// The parameters `s ∈ [lo, hi]` with `a·(start + s·edge) ≤ b + tol` for every half-plane, as
/// an interval (`None` when empty).
fn segment_interval(
    start: Vec2,
    edge: Vec2,
    planes: &[HalfPlane],
    (lo, hi): (f64, f64),
    tol: f64,
) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (lo, hi);
    for h in planes {
        let slope = h.a.dot(edge);
        let room = h.b + tol - h.a.dot(start);
        if slope.abs() <= 1e-15 {
            if room < 0.0 {
                return None;
            }
        } else if slope > 0.0 {
            hi = hi.min(room / slope);
        } else {
            lo = lo.max(room / slope);
        }
        if lo > hi {
            return None;
        }
    }
    Some((lo, hi))
}

/// Per scene region (in order), the parameters `s ∈ range` of the segment `start + s·edge` that
/// lie in the region and the workspace at step `t`'s pose, widened by [`REACH_TOL`] (`None`
/// where none do).
fn region_intervals(scene: &Scene, t: usize, start: Vec2, edge: Vec2, range: (f64, f64)) -> Vec<Option<(f64, f64)>> {
    let pose = scene.trajectory().poses()[t];
    let ws = workspace_planes(scene.fingers().workspace);
    scene
        .regions()
        .iter()
        .map(|r| {
            let planes: Vec<HalfPlane> = r.world_half_planes(pose).into_iter().chain(ws).collect();
            segment_interval(start, edge, &planes, range, REACH_TOL)
        })
        .collect()
}

/// The union of the per-region intervals of a segment (regions with the workspace), sorted.
fn usable(scene: &Scene, t: usize, start: Vec2, edge: Vec2, range: (f64, f64)) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = if scene.regions().is_empty() {
        let ws = workspace_planes(scene.fingers().workspace);
        segment_interval(start, edge, &ws, range, REACH_TOL).into_iter().collect()
    } else {
        region_intervals(scene, t, start, edge, range).into_iter().flatten().collect()
    };
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Which of the scene's regions (in order) hold, inside the workspace, some point of object
/// facet `f` with parameter in `range` when the object is at step `t`'s pose — the regions a
/// finger on that part of the facet can be in at step `t` (CT7), widened by [`REACH_TOL`].
pub fn facet_regions(scene: &Scene, t: usize, f: usize, range: (f64, f64)) -> Vec<bool> {
    let facet = scene.world_facet(t, f);
    region_intervals(scene, t, facet.start, facet.end - facet.start, range).iter().map(Option::is_some).collect()
}

/// The intersection of two sorted unions of intervals.
fn intersect(a: &[(f64, f64)], b: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for &(p, q) in a {
        for &(r, s) in b {
            let (lo, hi) = (p.max(r), q.min(s));
            if lo <= hi {
                out.push((lo, hi));
            }
        }
    }
    out
}

/// Computes the reachable set of `scene` (see the module documentation).
pub fn reach(scene: &Scene) -> Reach {
    let ws = scene.fingers().workspace;
    let box_poly = [ws.min, Vec2::new(ws.max.x, ws.min.y), ws.max, Vec2::new(ws.min.x, ws.max.y)];
    let margin = scene.object().finger_facet_margin();
    let range = (margin, 1.0 - margin);
    let steps = scene.steps();
    let mut position = Vec::with_capacity(steps);
    let mut contact = Vec::with_capacity(steps);
    for t in 0..steps {
        let pose = scene.trajectory().poses()[t];
        position.push(if scene.regions().is_empty() {
            Some(ws)
        } else {
            let mut bbox: Option<Aabb> = None;
            for r in scene.regions() {
                let poly = r.world_half_planes(pose).into_iter().fold(box_poly.to_vec(), |p, h| clip(&p, h, REACH_TOL));
                for p in poly {
                    match bbox.as_mut() {
                        Some(b) => b.include(p),
                        None => bbox = Some(Aabb::new(p, p)),
                    }
                }
            }
            // clipping can overshoot the box by rounding: stay inside the workspace
            bbox.map(|b| {
                Aabb::new(
                    Vec2::new(b.min.x.max(ws.min.x), b.min.y.max(ws.min.y)),
                    Vec2::new(b.max.x.min(ws.max.x), b.max.y.min(ws.max.y)),
                )
            })
        });
        let row = scene
            .object()
            .finger_facets()
            .iter()
            .map(|&f| {
                let here = scene.world_facet(t, f);
                let mut set = usable(scene, t, here.start, here.end - here.start, range);
                if t + 1 < steps {
                    // sticking: the same body point one step later
                    let next = scene.world_facet(t + 1, f);
                    set = intersect(&set, &usable(scene, t + 1, next.start, next.end - next.start, range));
                }
                let lo = set.iter().map(|i| i.0).fold(f64::INFINITY, f64::min);
                let hi = set.iter().map(|i| i.1).fold(f64::NEG_INFINITY, f64::max);
                (lo <= hi).then_some((lo.max(range.0), hi.min(range.1)))
            })
            .collect();
        contact.push(row);
    }
    Reach { position, contact }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_segment_across_a_half_plane_keeps_its_inside_part() {
        // s ∈ [0, 1] on (0,0)→(1,0), with x ≤ 0.25
        let h = HalfPlane::new(Vec2::new(1.0, 0.0), 0.25);
        let i = segment_interval(Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), &[h], (0.0, 1.0), 0.0).unwrap();
        assert!((i.0 - 0.0).abs() < 1e-15 && (i.1 - 0.25).abs() < 1e-15, "{i:?}");
        // parallel and outside: empty
        let h = HalfPlane::new(Vec2::new(0.0, 1.0), -1.0);
        assert!(segment_interval(Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), &[h], (0.0, 1.0), 0.0).is_none());
    }

    #[test]
    fn clipping_a_square_by_a_diagonal_leaves_a_triangle() {
        let sq = [Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)];
        // x + y ≤ 1
        let tri = clip(&sq, HalfPlane::new(Vec2::new(1.0, 1.0), 1.0), 0.0);
        assert_eq!(tri.len(), 3, "{tri:?}");
        assert!(tri.iter().all(|p| p.x + p.y <= 1.0 + 1e-12));
    }

    #[test]
    fn intervals_intersect_piecewise() {
        let a = [(0.0, 0.3), (0.5, 0.9)];
        let b = [(0.2, 0.6)];
        assert_eq!(intersect(&a, &b), vec![(0.2, 0.3), (0.5, 0.6)]);
        assert!(intersect(&a, &[(0.35, 0.45)]).is_empty());
    }
}
