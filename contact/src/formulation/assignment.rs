//! CT3–CT4: finger–facet assignment with friction cones.
//!
//! ```text
//! T_f,c(t) = 1 ⇒ p_c(t) ∈ F_f(t), λ_c(t) ∈ FC_f(t)        (CT3)
//! Σ_f T_f,c(t) = 0 ⇒ λ_c(t) = 0                            (CT4)
//! ```
//!
//! Written per facet with disaggregated weights, an equivalent and tighter form of the paper's
//! convex combinations: the contact point is `a_f + s_f·e_f` with `0 ≤ s_f ≤ T_f`, the force is
//! `R(θ)·Σ_f (α_f1·γ_f1 + α_f2·γ_f2)` with `0 ≤ α_f1 + α_f2 ≤ A_f·T_f` (A_f the largest normal part the force limit allows on the facet), so an unassigned facet
//! carries neither point nor force (CT4 follows), an assigned one keeps the scene's
//! `finger_facet_margin` from the facet's ends (`margin·T_f ≤ s_f ≤ (1 − margin)·T_f`).
//!
//! **Force hull** ([`super::FormulationOptions::force_hull`], on by default). The force limit
//! `|λx|, |λy| ≤ F` and the friction margin `β ≤ 2·min(α₁, α₂)` of the active facet are, as the
//! paper writes them, rows on the finger's total force and total weights. A relaxation with
//! fractional `T_f` then spreads the finger over opposite facets whose forces cancel: each facet
//! carries weights up to its own limit while the sum stays inside the box, and the margin of the
//! sum is far above what any single facet allows (on the 2-finger block pivot the root LP put
//! `T = ⅓` on three facets and reached `−1184.7` against the optimum's `−1044.9`). With the hull
//! on, both are written per facet, scaled by its binary:
//!
//! ```text
//! −F·T_f ≤ (α_f1·γ_f1 + α_f2·γ_f2)_x,y ≤ F·T_f,     β_f ≤ 2·α_f1,  β_f ≤ 2·α_f2,     β = Σ_f β_f
//! ```
//!
//! — the convex hull (perspective) of the facet's force set, exact at every integer point (one
//! facet carries the whole force, the others none) and never weaker than the rows on the sums,
//! which it implies. The root LP of the block pivot then gives `−1056.1`.
//!
//! The finger's point is a [`Disjunction`] over the facets, at most one active: arm f is
//! `T_f = 1 ⇒ p = q + R(θ)(a_f + s_f·e_f)` with `s_f` local to the arm (it is 0 off the facet).
//! Lowered per [`super::FormulationOptions::disjunctions`]:
//! - big-M: two indicators per facet, M derived by the DSL from the workspace (the paper's form);
//! - hull: since q(t), R(t) are given, the arm is linear and its hull is
//!   `p = Σ_f (T_f·a_f^world + s_f·e_f^world) + p₀`, each term a copy `p^f` of `p` with
//!   `p^f = T_f·a_f^world + s_f·e_f^world` within `T_f·workspace`, and the free copy `p₀` (no
//!   facet) within `(1 − Σ_f T_f)·workspace` — no big-M at all.

use super::variables::{FacetVars, Handles};
use crate::scene::Facet;
use crate::scene::Scene;
use mico_dsl::{Disjunction, DisjunctionLowering, Indicator, LinExpr, LinearConstraint, Model, ModelError, Var};
use mico_macros::constraint;

/// Adds CT3–CT4 for every finger and step.
pub fn add(
    m: &mut Model,
    scene: &Scene,
    h: &Handles,
    lowering: DisjunctionLowering,
    force_hull: bool,
) -> Result<(), ModelError> {
    let f_max = scene.fingers().force_max;
    for (t, fingers) in h.fingers.iter().enumerate() {
        for (c, fv) in fingers.iter().enumerate() {
            let mut fx = LinExpr::new();
            let mut fy = LinExpr::new();
            let mut point = Disjunction::at_most_one().lowering(lowering).named(format!("ct3[{c}][{t}]"));
            for v in &fv.facets {
                let facet = scene.world_facet(t, v.facet);
                // No point and no force off the facet (CT4 by construction); on it, the point
                // keeps the scene's margin from the facet's ends, and with the reach bounds
                // stays on the part a finger can reach (a facet it cannot reach has T_f = 0).
                let (lo, hi) = v.s_range;
                m.add(constraint!(v.s <= hi * v.contact, name = format!("ct3_s[{c}][{t}][{}]", v.facet)))?;
                if lo > 0.0 {
                    m.add(constraint!(v.s >= lo * v.contact, name = format!("ct3_m[{c}][{t}][{}]", v.facet)))?;
                }
                m.add(constraint!(
                    v.alpha1 + v.alpha2 <= v.alpha_sum_max * v.contact,
                    name = format!("ct4[{c}][{t}][{}]", v.facet)
                ))?;
                // T_f ⇒ p = q + R(a_f + s·e_f): the world facet starts at q + R·a_f.
                let rows = facet_point_rows(v, (fv.px, fv.py), &facet, &format!("ct3_p[{c}][{t}][{}]", v.facet));
                point = point.arm_with_local(v.contact, rows, [v.s]);
                let [g1, g2] = scene.finger_cone(t, v.facet).rays();
                if force_hull {
                    add_facet_force_hull(m, v, [g1, g2], f_max, &format!("[{c}][{t}][{}]", v.facet))?;
                }
                fx += g1.x * v.alpha1 + g2.x * v.alpha2;
                fy += g1.y * v.alpha1 + g2.y * v.alpha2;
            }
            m.add(constraint!(fv.fx == fx, name = format!("ct3_fx[{c}][{t}]")))?;
            m.add(constraint!(fv.fy == fy, name = format!("ct3_fy[{c}][{t}]")))?;
            if !fv.facets.is_empty() {
                m.add(point)?;
            }
            if let Some(beta) = fv.beta {
                if force_hull {
                    // The facets' shares (bounded in `add_facet_force_hull`).
                    let shares: LinExpr = fv.facets.iter().filter_map(|v| v.beta).sum();
                    m.add(constraint!(beta == shares, name = format!("margin[{c}][{t}]")))?;
                } else {
                    // Margin: λ − β·n stays in the cone iff both ray weights are at least β/2.
                    let a1: LinExpr = fv.facets.iter().map(|v| v.alpha1).sum();
                    let a2: LinExpr = fv.facets.iter().map(|v| v.alpha2).sum();
                    m.add(constraint!(2.0 * a1 >= beta, name = format!("margin1[{c}][{t}]")))?;
                    m.add(constraint!(2.0 * a2 >= beta, name = format!("margin2[{c}][{t}]")))?;
                }
            }
        }
    }
    Ok(())
}

/// The force hull of one facet (see the module documentation): the facet's own force
/// `α₁γ₁ + α₂γ₂` (world rays) within `F·T_f` per component, and its margin share `β_f` (when
/// present) at most twice each ray weight. Rows named `force_x{tag}`, `force_y{tag}` and
/// `margin1{tag}`, `margin2{tag}`.
fn add_facet_force_hull(
    m: &mut Model,
    v: &FacetVars,
    [g1, g2]: [crate::Vec2; 2],
    f_max: f64,
    tag: &str,
) -> Result<(), ModelError> {
    for (axis, (a, b)) in [("x", (g1.x, g2.x)), ("y", (g1.y, g2.y))] {
        let force: LinExpr = a * v.alpha1 + b * v.alpha2;
        m.add(constraint!(force.clone() <= f_max * v.contact, name = format!("force_{axis}u{tag}")))?;
        m.add(constraint!(force >= -f_max * v.contact, name = format!("force_{axis}l{tag}")))?;
    }
    if let Some(share) = v.beta {
        m.add(constraint!(2.0 * v.alpha1 >= share, name = format!("margin1{tag}")))?;
        m.add(constraint!(2.0 * v.alpha2 >= share, name = format!("margin2{tag}")))?;
    }
    Ok(())
}

/// `T_f = 1 ⇒ p = start + s_f·(end − start)` for a facet in the world frame: the finger at
/// `p` is at the facet's point of parameter `s_f` (two indicator rows, M derived from bounds).
/// Shared by CT3 (the point at the same step) and CT5 (the same body point one step later).
pub fn at_facet_point(
    m: &mut Model,
    v: &FacetVars,
    (px, py): (Var, Var),
    facet: &Facet,
    name: &str,
) -> Result<(), ModelError> {
    for row in facet_point_rows(v, (px, py), facet, name) {
        m.add(Indicator::new(v.contact, true, row))?;
    }
    Ok(())
}

/// The two rows `p = start + s_f·(end − start)` (named `{name}x`, `{name}y`) of a facet point.
pub fn facet_point_rows(v: &FacetVars, (px, py): (Var, Var), facet: &Facet, name: &str) -> [LinearConstraint; 2] {
    let edge = facet.end - facet.start;
    let (ax, ay, ex, ey) = (facet.start.x, facet.start.y, edge.x, edge.y);
    [
        LinearConstraint::equals(px - ex * v.s, ax).named(format!("{name}x")),
        LinearConstraint::equals(py - ey * v.s, ay).named(format!("{name}y")),
    ]
}
