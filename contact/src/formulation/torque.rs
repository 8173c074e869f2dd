//! CT8–CT9: the torque of each finger, relaxed by piecewise McCormick envelopes.
//!
//! The exact torque `(p_c − q)×λ_c` is bilinear. It is replaced by a surrogate `τ_c` built from
//! the DSL's bilinear equality `w = u·v` (lowered to M-piece envelopes with the standard
//! McCormick inequalities; the paper's printed CT8–CT9 contain typos, see
//! [`mico_dsl::bilinear`]). Two forms ([`TorqueForm`]):
//!
//! - **Paper** (world frame): the lever `r = R(θ)·Σ_f (a_f·T_f + e_f·s_f)` (zero off contact),
//!   `τ = w₁ − w₂` with `w₁ = r_x·λ_y`, `w₂ = r_y·λ_x`, each over M pieces of `r` and the force
//!   split at zero (2M cells), the lever bounded by the rotated object's bounding box.
//! - **Body** (default): `τ = Σ_f (α_f1·(a_f×γ_f1) + α_f2·(a_f×γ_f2)) + w`, `w = σ·L`, with
//!   `σ = Σ_f s_f ∈ [0, 1]` and `L = Σ_f |e_f|(α_f1 + α_f2) ≥ 0`; exact because `e_f × γ = |e_f|`
//!   for both rays of a counter-clockwise polygon and at most one facet is active. `L ≤ max_f |e_f|·A_f`
//!   with `A_f` the largest normal part the force limit allows on facet f.

use super::variables::{Handles, TorqueVars};
use super::TorqueForm;
use crate::scene::Scene;
use mico_dsl::{LinExpr, McCormickForm, Model, ModelError, VarSpec};
use mico_macros::constraint;

/// Adds the torque surrogates and records their variables in `h`.
pub fn add(
    m: &mut Model,
    scene: &Scene,
    h: &mut Handles,
    form: TorqueForm,
    mccormick: McCormickForm,
    pieces: usize,
) -> Result<(), ModelError> {
    let obj = scene.object();
    for t in 0..h.fingers.len() {
        let pose = scene.trajectory().poses()[t];
        for c in 0..h.fingers[t].len() {
            let fv = h.fingers[t][c].clone();
            let tag = |n: &str| format!("{n}[{c}][{t}]");
            let vars = match form {
                TorqueForm::Body => {
                    // L within the largest normal part the force limit allows, times |e|. The
                    // lever keeps [0, 1] and uniform pieces: bounding it by 1 − margin, or
                    // splitting only the contact range [margin, 1 − margin], moved the pieces and
                    // cost nodes on the problem set (measured, BENCHMARKS.md).
                    let l_max =
                        fv.facets.iter().map(|v| obj.facet(v.facet).length() * v.alpha_sum_max).fold(0.0, f64::max);
                    let sigma = m.add_var(VarSpec::continuous(0.0, 1.0).named(tag("sigma")))?;
                    let lever_force = m.add_var(VarSpec::continuous(0.0, l_max).named(tag("L")))?;
                    let w = m.add_var(VarSpec::continuous(0.0, l_max).named(tag("w")))?;
                    let s_sum: LinExpr = fv.facets.iter().map(|v| v.s).sum();
                    let mut l_sum = LinExpr::new();
                    let mut tau = LinExpr::from(w);
                    for v in &fv.facets {
                        let facet = obj.facet(v.facet);
                        let len = facet.length();
                        l_sum += len * v.alpha1 + len * v.alpha2;
                        let [g1, g2] = facet.friction_cone().rays();
                        tau += facet.start.cross(g1) * v.alpha1 + facet.start.cross(g2) * v.alpha2;
                    }
                    m.add(constraint!(sigma == s_sum, name = tag("sigma_def")))?;
                    m.add(constraint!(lever_force == l_sum, name = tag("L_def")))?;
                    m.add(constraint!(fv.tau == tau, name = tag("tau_def")))?;
                    let bilinear = m.add(
                        constraint!(w == sigma * lever_force, name = tag("ct8"), pieces = pieces).form(mccormick),
                    )?;
                    TorqueVars::Body { sigma, lever_force, w, bilinear }
                }
                TorqueForm::Paper => {
                    let world: Vec<_> = obj.vertices().iter().map(|&v| pose.rotate(v)).collect();
                    let (mut xlo, mut xhi, mut ylo, mut yhi) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
                    for v in &world {
                        xlo = xlo.min(v.x);
                        xhi = xhi.max(v.x);
                        ylo = ylo.min(v.y);
                        yhi = yhi.max(v.y);
                    }
                    let rx = m.add_var(VarSpec::continuous(xlo, xhi).named(tag("rx")))?;
                    let ry = m.add_var(VarSpec::continuous(ylo, yhi).named(tag("ry")))?;
                    let f_max = scene.fingers().force_max;
                    let w_max = f_max * xhi.abs().max(xlo.abs()).max(yhi.abs()).max(ylo.abs());
                    let w1 = m.add_var(VarSpec::continuous(-w_max, w_max).named(tag("w1")))?;
                    let w2 = m.add_var(VarSpec::continuous(-w_max, w_max).named(tag("w2")))?;
                    let mut rx_e = LinExpr::new();
                    let mut ry_e = LinExpr::new();
                    for v in &fv.facets {
                        let facet = obj.facet(v.facet);
                        let a = pose.rotate(facet.start);
                        let e = pose.rotate(facet.end - facet.start);
                        rx_e += a.x * v.contact + e.x * v.s;
                        ry_e += a.y * v.contact + e.y * v.s;
                    }
                    m.add(constraint!(rx == rx_e, name = tag("rx_def")))?;
                    m.add(constraint!(ry == ry_e, name = tag("ry_def")))?;
                    m.add(constraint!(fv.tau == w1 - w2, name = tag("tau_def")))?;
                    let b1 = m.add(
                        constraint!(w1 == rx * fv.fy, name = tag("ct8"), pieces = pieces, split_v_at_zero = true)
                            .form(mccormick),
                    )?;
                    let b2 = m.add(
                        constraint!(w2 == ry * fv.fx, name = tag("ct9"), pieces = pieces, split_v_at_zero = true)
                            .form(mccormick),
                    )?;
                    TorqueVars::Paper { rx, ry, w1, w2, bilinears: [b1, b2] }
                }
            };
            h.fingers[t][c].torque = vars;
        }
    }
    Ok(())
}
