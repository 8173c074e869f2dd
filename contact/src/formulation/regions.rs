//! CT7: non-penetration through free-space regions.
//!
//! ```text
//! R_r,c(t) = 1 ⇒ A_r(t)·p_c(t) ≤ b_r(t),   Σ_r R_r,c(t) = 1       (CT7)
//! ```
//!
//! The regions' body-frame half-planes move with the pose; world-frame ones stay. The regions of
//! one finger at one step are a [`Disjunction`] (exactly one), lowered per
//! [`super::FormulationOptions::disjunctions`]: big-M (each half-plane an indicator with M
//! derived from the workspace box) or the hull (a copy `p^r` of the finger's point per region,
//! `p = Σ_r p^r`, `A_r·p^r ≤ b_r·R_r`, `p^r ∈ R_r·workspace`).

use super::variables::Handles;
use crate::scene::Scene;
use mico_dsl::{Disjunction, DisjunctionLowering, LinearConstraint, Model, ModelError};

/// Adds CT7 for every finger and step.
pub fn add(m: &mut Model, scene: &Scene, h: &Handles, lowering: DisjunctionLowering) -> Result<(), ModelError> {
    for (t, fingers) in h.fingers.iter().enumerate() {
        let pose = scene.trajectory().poses()[t];
        for (c, fv) in fingers.iter().enumerate() {
            if fv.regions.is_empty() {
                continue;
            }
            let mut d = Disjunction::exactly_one().lowering(lowering).named(format!("ct7[{c}][{t}]"));
            for (r, (region, &z)) in scene.regions().iter().zip(&fv.regions).enumerate() {
                let rows: Vec<LinearConstraint> = region
                    .world_half_planes(pose)
                    .iter()
                    .enumerate()
                    .map(|(j, hp)| {
                        LinearConstraint::leq(hp.a.x * fv.px + hp.a.y * fv.py, hp.b)
                            .named(format!("ct7[{c}][{t}][{r}][{j}]"))
                    })
                    .collect();
                d = d.arm(z, rows);
            }
            m.add(d)?;
        }
    }
    Ok(())
}
