//! The cost of MIQP1:
//!
//! ```text
//! J = w_f·Σ_{t,c} ‖λ_c(t)‖² + w_a·Σ_{t≥2,c} ‖p̈_c(t)‖² + w_e·Σ ‖λᵉ‖² − w_β·Σ_{t,c} β_c(t)
//! ```
//!
//! with `p̈_c(t) = (p_c(t) − 2p_c(t−1) + p_c(t−2))/dt²` (backward differences, from the third
//! step on) and `β` the friction margin of [`super::assignment`]. Written as a sum of squares,
//! so the backends can linearise it square by square; with [`ForceCost::Facet`] the force term
//! is written per facet, as on/off squares of the contact binaries.

use super::variables::Handles;
use super::{CostTerms, ForceCost};
use crate::scene::Scene;
use mico_dsl::{LinExpr, Model, ModelError, QuadExpr};

/// Sets the objective.
pub fn set(m: &mut Model, scene: &Scene, h: &Handles, terms: CostTerms, force: ForceCost) -> Result<(), ModelError> {
    let w = scene.cost();
    let dt2 = scene.trajectory().dt().powi(2);
    let mut j = QuadExpr::new();
    for (t, fingers) in h.fingers.iter().enumerate() {
        for (c, fv) in fingers.iter().enumerate() {
            if terms.force && w.force > 0.0 {
                if force == ForceCost::Facet && !fv.facets.is_empty() {
                    // ‖λ‖² = Σ_f ‖λ_f‖² at integer points: one facet carries the force, and
                    // CT4 zeroes the others' weights with their binaries.
                    for v in &fv.facets {
                        let [g1, g2] = scene.finger_cone(t, v.facet).rays();
                        j.add_square_on(w.force, g1.x * v.alpha1 + g2.x * v.alpha2, v.contact);
                        j.add_square_on(w.force, g1.y * v.alpha1 + g2.y * v.alpha2, v.contact);
                    }
                } else {
                    j.add_square(w.force, fv.fx.into());
                    j.add_square(w.force, fv.fy.into());
                }
            }
            if terms.acceleration && w.acceleration > 0.0 && t >= 2 {
                let (p1, p2) = (&h.fingers[t - 1][c], &h.fingers[t - 2][c]);
                let ax: LinExpr = (fv.px - 2.0 * p1.px + p2.px) * (1.0 / dt2);
                let ay: LinExpr = (fv.py - 2.0 * p1.py + p2.py) * (1.0 / dt2);
                j.add_square(w.acceleration, ax);
                j.add_square(w.acceleration, ay);
            }
            if let (true, Some(beta)) = (terms.margin && w.margin > 0.0, fv.beta) {
                j.linear -= w.margin * beta;
            }
        }
        if w.environment_force > 0.0 {
            for ev in &h.environment[t] {
                j.add_square(w.environment_force, ev.fx.into());
                j.add_square(w.environment_force, ev.fy.into());
            }
        }
    }
    m.minimize(j)
}
