//! Branching priorities of the contact model's binaries, for backends that honour them
//! ([`mico_dsl::StandardForm::priorities`]; the `bnb` backend does, HiGHS does not).
//!
//! Facet binaries `T` (CT3) first, then region binaries `R` (CT7), then the McCormick cell
//! binaries of the torque envelopes (CT8–CT9): the facet choice decides where a finger is and
//! which cone its force lies in, after which the region is nearly forced (a finger on facet f is
//! outside f) and the torque cell only tightens an envelope.
//!
//! Among the facet binaries, earlier steps first ([`facet_priority`]): a finger's facet at step t
//! fixes its body point at t + 1 (CT5), so fixing the contacts from the start lets propagation
//! and the implied cuts settle the next step's choices. Measured (BENCHMARKS.md, "Facet
//! priorities by step"): `bnb` needs 262 → 170 nodes on the sagittal wall (T = 10), 355 → 185 on
//! the T = 10 block pivot and 609 → 411 at T = 20, 331 → 240 with 3 fingers, against 325 → 349
//! on the transverse wall; the T = 5 trees stay within two nodes.

use super::variables::{FingerVars, Handles, TorqueVars};
use mico_dsl::{Model, ModelError};

/// Priority of the facet binaries of the last step (earlier steps rank higher, see
/// [`facet_priority`]).
pub const FACET: i32 = 3;
/// Priority of the region binaries.
pub const REGION: i32 = 2;
/// Priority of the McCormick cell binaries.
pub const CELL: i32 = 1;

/// The priority of the facet binaries of step `t` of `steps`: [`FACET`] at the last step, one
/// more for each step before it (so every facet binary ranks above the regions).
pub fn facet_priority(t: usize, steps: usize) -> i32 {
    let before_last = steps.saturating_sub(1).saturating_sub(t);
    FACET.saturating_add(i32::try_from(before_last).unwrap_or(i32::MAX - FACET))
}

/// Sets the priorities of every binary the formulation created (after [`super::torque::add`]).
pub fn set(m: &mut Model, h: &Handles) -> Result<(), ModelError> {
    let steps = h.fingers.len();
    for (t, row) in h.fingers.iter().enumerate() {
        for fv in row {
            set_finger(m, fv, facet_priority(t, steps))?;
        }
    }
    Ok(())
}

/// The priorities of one finger's binaries at one step, its facets' at `facet`.
fn set_finger(m: &mut Model, fv: &FingerVars, facet: i32) -> Result<(), ModelError> {
    for v in &fv.facets {
        m.set_priority(v.contact, facet)?;
    }
    for &z in &fv.regions {
        m.set_priority(z, REGION)?;
    }
    match &fv.torque {
        TorqueVars::Body { bilinear, .. } => m.set_bilinear_priority(*bilinear, CELL)?,
        TorqueVars::Paper { bilinears, .. } => {
            for &b in bilinears {
                m.set_bilinear_priority(b, CELL)?;
            }
        }
        TorqueVars::None => {}
    }
    Ok(())
}
