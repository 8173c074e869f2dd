//! Branching priorities of the contact model's binaries, for backends that honour them
//! ([`mico_dsl::StandardForm::priorities`]; the `bnb` backend does, HiGHS does not).
//!
//! Facet binaries `T` (CT3) first, then region binaries `R` (CT7), then the McCormick cell
//! binaries of the torque envelopes (CT8–CT9): the facet choice decides where a finger is and
//! which cone its force lies in, after which the region is nearly forced (a finger on facet f is
//! outside f) and the torque cell only tightens an envelope.

use super::variables::{Handles, TorqueVars};
use mico_dsl::{Model, ModelError};

/// Priority of the facet binaries.
pub const FACET: i32 = 3;
/// Priority of the region binaries.
pub const REGION: i32 = 2;
/// Priority of the McCormick cell binaries.
pub const CELL: i32 = 1;

/// Sets the priorities of every binary the formulation created (after [`super::torque::add`]).
pub fn set(m: &mut Model, h: &Handles) -> Result<(), ModelError> {
    for fv in h.fingers.iter().flatten() {
        for v in &fv.facets {
            m.set_priority(v.contact, FACET)?;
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
    }
    Ok(())
}
