//! Cuts implied by CT3, CT5 and CT7 together: valid at every integer point of the model, so
//! they change no optimum, but not implied by its relaxation, whose CT5 and CT7 rows are big-M
//! indicators that a fractional facet binary all but switches off.
//!
//! **Transition cuts** ([`super::FormulationOptions::transition_cuts`]). By CT5 a finger on facet
//! f at step t is, one step later, at a point of f's contact range (the body frame moves with
//! the object), so it cannot then be on a facet g whose range at t + 1 lies apart from it:
//!
//! ```text
//! T_f,c(t) + Σ_{g ∈ G_f(t)} T_g,c(t+1) ≤ 1,   G_f(t) = {g : f's range at t and g's at t+1 are disjoint}
//! ```
//!
//! (a clique, since at most one facet is active at t + 1; g may be f itself when the reach
//! bounds leave its two ranges apart).
//!
//! **Region cuts** ([`super::FormulationOptions::region_cuts`]). A finger on facet f at step t is
//! in a free-space region that holds a point of f's range at t (CT3 with CT7) and, by CT5, in one
//! that holds a point of the same range at t's body point one step later:
//!
//! ```text
//! T_f,c(t) ≤ Σ_{r ∋ F_f(t)} R_r,c(t),     T_f,c(t) ≤ Σ_{r ∋ F_f(t→t+1)} R_r,c(t+1)
//! ```
//!
//! written only when some region is left out (otherwise the row is `T ≤ 1`).
//!
//! Measured on the sagittal wall scene (T = 10): the root relaxation put each finger half on
//! the right and half on the left facet at t = 1 and 0.9 on the top facet at t = 2, squeezing
//! the block with both fingers at every step, while the optimum has one finger out of contact
//! for two steps as it moves; BENCHMARKS.md has the figures.

use super::variables::Handles;
use crate::geometry::{distance_to_segment, Vec2};
use crate::reach::facet_regions;
use crate::scene::{Facet, Scene};
use mico_dsl::{LinExpr, Model, ModelError};
use mico_macros::constraint;

/// Two contact ranges closer than this (m, in the body frame) count as touching, so that no
/// rounding of the model's equality rows can meet a cut's exclusion (only facets that share a
/// vertex inside both ranges come this close).
const RANGE_TOUCH_DISTANCE: f64 = 1e-6;

/// Adds the transition cuts for steps `0..T−1`, rows named `ct5_x[c][t][f]`; returns how many.
pub fn add_transition_cuts(m: &mut Model, scene: &Scene, h: &Handles) -> Result<usize, ModelError> {
    let object = scene.object();
    let mut added = 0;
    for t in 0..h.fingers.len().saturating_sub(1) {
        for (c, fv) in h.fingers[t].iter().enumerate() {
            let next = &h.fingers[t + 1][c];
            for v in &fv.facets {
                let here = contact_range(&object.facet(v.facet), v.s_range);
                let apart: Vec<_> = next
                    .facets
                    .iter()
                    .filter(|g| {
                        segment_distance(here, contact_range(&object.facet(g.facet), g.s_range)) > RANGE_TOUCH_DISTANCE
                    })
                    .map(|g| g.contact)
                    .collect();
                if apart.is_empty() {
                    continue;
                }
                let later: LinExpr = apart.into_iter().sum();
                m.add(constraint!(v.contact + later <= 1.0, name = format!("ct5_x[{c}][{t}][{}]", v.facet)))?;
                added += 1;
            }
        }
    }
    Ok(added)
}

/// Adds the region cuts for every step, rows named `ct7_f[c][t][f]` (at t) and
/// `ct7_n[c][t][f]` (at t + 1); returns how many.
pub fn add_region_cuts(m: &mut Model, scene: &Scene, h: &Handles) -> Result<usize, ModelError> {
    let steps = h.fingers.len();
    let mut added = 0;
    for t in 0..steps {
        for (c, fv) in h.fingers[t].iter().enumerate() {
            for v in &fv.facets {
                let mut at = vec![(t, "ct7_f")];
                if t + 1 < steps {
                    at.push((t + 1, "ct7_n"));
                }
                for (step, name) in at {
                    let regions = &h.fingers[step][c].regions;
                    if regions.is_empty() {
                        continue;
                    }
                    let holds = facet_regions(scene, step, v.facet, v.s_range);
                    if holds.iter().all(|&k| k) {
                        continue;
                    }
                    let allowed: LinExpr = regions.iter().zip(&holds).filter(|(_, &k)| k).map(|(&r, _)| r).sum();
                    m.add(constraint!(v.contact <= allowed, name = format!("{name}[{c}][{t}][{}]", v.facet)))?;
                    added += 1;
                }
            }
        }
    }
    Ok(added)
}

/// The body-frame segment of a facet's points with parameter in `[lo, hi]`.
fn contact_range(facet: &Facet, (lo, hi): (f64, f64)) -> (Vec2, Vec2) {
    (facet.point(lo), facet.point(hi))
}

/// The distance between two segments (0 when they cross).
fn segment_distance((a, b): (Vec2, Vec2), (c, d): (Vec2, Vec2)) -> f64 {
    // each segment's ends strictly on both sides of the other's line
    let side = |o: Vec2, p: Vec2, q: Vec2| (p - o).cross(q - o);
    if side(a, b, c) * side(a, b, d) < 0.0 && side(c, d, a) * side(c, d, b) < 0.0 {
        return 0.0;
    }
    [
        distance_to_segment(c, d, a),
        distance_to_segment(c, d, b),
        distance_to_segment(a, b, c),
        distance_to_segment(a, b, d),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_apart_touching_and_crossing() {
        let v = Vec2::new;
        // two sides of the unit square, their shared corner inside both
        assert!(segment_distance((v(0.0, 0.0), v(1.0, 0.0)), (v(1.0, 0.0), v(1.0, 1.0))) < 1e-15);
        // the middle 40% of each: apart by the corner's distance to both
        let d = segment_distance((v(0.3, 0.0), v(0.7, 0.0)), (v(1.0, 0.3), v(1.0, 0.7)));
        assert!((d - (0.09f64 + 0.09).sqrt()).abs() < 1e-12, "{d}");
        // crossing diagonals
        assert_eq!(segment_distance((v(0.0, 0.0), v(1.0, 1.0)), (v(0.0, 1.0), v(1.0, 0.0))), 0.0);
        // parallel, opposite sides
        assert!((segment_distance((v(0.0, 0.0), v(1.0, 0.0)), (v(0.0, 2.0), v(1.0, 2.0))) - 2.0).abs() < 1e-12);
    }
}
