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
//!
//! **Torque hull** ([`super::FormulationOptions::torque_hull`], body form only, off by default):
//! `w` is also the sum of per-facet shares `w_f ≈ s_f·L_f`, each within the McCormick envelope of
//! its own facet's ranges scaled by the facet's binary (`add_facet_envelopes`). A tighter
//! relaxation of the same product where a fractional finger spreads over facets, and on an
//! active facet whose contact range is narrower than `[0, 1]`; not an exact reformulation of the
//! aggregate envelope, so its optimum can be higher (measured: BENCHMARKS.md, "The torque hull").

use super::variables::{FacetShare, FingerVars, Handles, TorqueVars};
use super::{ContactModel, FormulationOptions, TorqueForm};
use crate::scene::Scene;
use mico_dsl::{LinExpr, LinearConstraint, Model, ModelError, Var, VarSpec};
use mico_macros::constraint;

/// Adds the torque surrogates (in `options.torque`'s form, envelopes of `pieces` pieces in
/// `options.mccormick_form`, with `options.torque_hull`) and records their variables in `h`.
pub fn add(
    m: &mut Model,
    scene: &Scene,
    h: &mut Handles,
    options: &FormulationOptions,
    pieces: usize,
) -> Result<(), ModelError> {
    let (mccormick, torque_hull) = (options.mccormick_form, options.torque_hull);
    let obj = scene.object();
    for t in 0..h.fingers.len() {
        let pose = scene.trajectory().poses()[t];
        for c in 0..h.fingers[t].len() {
            let fv = h.fingers[t][c].clone();
            let tag = |n: &str| format!("{n}[{c}][{t}]");
            let vars = match options.torque {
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
                    let shares =
                        if torque_hull { add_facet_envelopes(m, scene, &fv, w, &tag("ct8f"))? } else { Vec::new() };
                    TorqueVars::Body { sigma, lever_force, w, bilinear, shares }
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

/// The torque hull of one finger at one step (body form): `w = Σ_f w_f` with each facet's
/// `w_f ≈ s_f·L_f`, `L_f = |e_f|(α_f1 + α_f2)`, within the McCormick envelope of
/// `[lo, hi] × [0, L̄_f]` scaled by the facet's binary (its perspective):
///
/// ```text
/// lo·L_f ≤ w_f ≤ hi·L_f,   hi·L_f + L̄_f·s_f − hi·L̄_f·T_f ≤ w_f ≤ L̄_f·s_f + lo·L_f − lo·L̄_f·T_f
/// ```
///
/// with `[lo, hi]` the facet's contact range ([`super::FacetVars::s_range`]) and
/// `L̄_f = |e_f|·A_f`. At an integer point one facet is active, `w = w_f` and the other copies
/// are 0 (at `T_f = 0` the rows force `w_f = 0`), so nothing feasible is cut off; at a fractional
/// one each facet's share of the torque stays within its own lever range and force limit, where
/// the aggregate envelope of `σ·L` over `[0, 1] × [0, max_f L̄_f]` lets a finger spread over
/// facets combine one facet's lever with another's force. The share of facet f is the column
/// `{name}[f]`, its rows `{name}[f]lo`, `…hi`, `…lo2`, `…hi2`, and the sum row `{name}_sum`.
fn add_facet_envelopes(
    m: &mut Model,
    scene: &Scene,
    fv: &FingerVars,
    w: Var,
    name: &str,
) -> Result<Vec<FacetShare>, ModelError> {
    let mut sum = LinExpr::new();
    let mut shares = Vec::with_capacity(fv.facets.len());
    for v in &fv.facets {
        let (lo, hi) = v.s_range;
        let len = scene.object().facet(v.facet).length();
        let l_max = len * v.alpha_sum_max;
        let l_f: LinExpr = len * v.alpha1 + len * v.alpha2;
        let tag = |row: &str| format!("{name}[{}]{row}", v.facet);
        let w_f = m.add_var(VarSpec::continuous(0.0, hi * l_max).named(tag("")))?;
        let (s, on) = (LinExpr::from(v.s), LinExpr::from(v.contact));
        m.add(LinearConstraint::geq(w_f, lo * l_f.clone()).named(tag("lo")))?;
        m.add(LinearConstraint::leq(w_f, hi * l_f.clone()).named(tag("hi")))?;
        m.add(
            LinearConstraint::geq(w_f, hi * l_f.clone() + l_max * s.clone() - (hi * l_max) * on.clone())
                .named(tag("lo2")),
        )?;
        m.add(LinearConstraint::leq(w_f, l_max * s + lo * l_f - (lo * l_max) * on).named(tag("hi2")))?;
        sum += w_f;
        shares.push(FacetShare { w: w_f, l_max });
    }
    m.add(LinearConstraint::equals(w, sum).named(format!("{name}_sum")))?;
    Ok(shares)
}

/// The torque hull's envelopes of a model, one line per facet share (its column, the ranges of
/// `s_f` and `L_f` it was built from, and whether the facet's binary is fixed at 0), for
/// `--print-bounds`: these rows are written by the contact model itself, so the DSL's big-M and
/// McCormick tables do not list them. `None` when the model has no torque hull.
pub fn torque_hull_table(cm: &ContactModel) -> Option<String> {
    let m = &cm.model;
    let lines: Vec<String> = cm
        .handles
        .fingers
        .iter()
        .flatten()
        .flat_map(|fv| {
            let shares = match &fv.torque {
                TorqueVars::Body { shares, .. } => shares.as_slice(),
                _ => &[],
            };
            shares.iter().zip(&fv.facets).map(|(sh, v)| {
                let fixed = if m.var(v.contact).ub == 0.0 { "  (facet unreachable: T fixed at 0)" } else { "" };
                let s_range = format!("[{:.5e}, {:.5e}]", v.s_range.0, v.s_range.1);
                format!(
                    "  {:<20} {:<20} {s_range:<27} [0, {:.5e}]{fixed}",
                    m.var(sh.w).name,
                    m.var(v.contact).name,
                    sh.l_max
                )
            })
        })
        .collect();
    if lines.is_empty() {
        return None;
    }
    let mut s = format!("torque hull envelopes ({})\n", lines.len());
    s += &format!("  {:<20} {:<20} {:<27} L_f range\n", "w_f", "binary T_f", "s_f range");
    for l in lines {
        s += &l;
        s.push('\n');
    }
    Some(s)
}
