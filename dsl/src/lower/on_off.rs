//! On/off squares: checking the claim that lets a backend use a square's perspective.
//!
//! **Source form:** objective squares `w·(cᵀx + b)²` marked on/off by a binary column `z`
//! ([`crate::QuadExpr::add_square_on`]): the model is claimed to force `cᵀx + b = 0` whenever
//! `z = 0`.
//! **Target form:** the same squares, unchanged, once the claim is proved; otherwise
//! [`LowerError::OnOffSquare`].
//!
//! The perspective `w·(cᵀx + b)²/z` equals the square at `z = 1` and is 0 at `z = 0` only when
//! the inner value is 0 there; a relaxation built on it cuts off any point with `z = 0` and a
//! nonzero inner value. So the claim must hold on every feasible point, and it is proved here,
//! soundly: from the sweeps' fixed point over every row, fix `z` at 0 and propagate that change
//! through the rows it reaches ([`super::propagate::LocalPropagation`], the same row rule as
//! the sweeps), and require
//! the interval of `cᵀx + b` over the propagated bounds to be `[0, 0]` up to propagation's
//! rounding margin. (Propagation proving `z = 0` infeasible proves the claim too.) A claim that
//! holds but that propagation cannot see (it needs an LP) is rejected, with the interval found.

use super::propagate::{propagate, LocalPropagation, PropagationOptions};
use super::LowerError;
use crate::standard_form::{Column, SquareTerm, StandardForm};
use std::collections::BTreeMap;

/// Relative tolerance on the inner value's interval with `z = 0` (propagation widens every
/// derived bound by a margin of about 1e-9 of its terms).
const VANISHING_TOL: f64 = 1e-7;

/// Checks every on/off square of `form`'s objective (see the module documentation).
pub fn check(form: &StandardForm, opts: &PropagationOptions) -> Result<(), LowerError> {
    let terms = &form.objective.squares.terms;
    // The squares of each switch, switches in column order (so the first error is as before).
    let mut by_switch: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (k, t) in terms.iter().enumerate() {
        if let Some(z) = t.on {
            by_switch.entry(z).or_default().push(k);
        }
    }
    if by_switch.is_empty() {
        return Ok(()); // no claim to check: no propagation either
    }
    // The base: the sweeps' fixed point over every row, whatever the lowering's own pass did
    // (it may be off, it stops at its pass limit, and rows are added after it). From there,
    // fixing one switch reaches only the rows near it: local propagation keeps the check
    // linear in the model's size, where a sweep per switch was quadratic in T.
    let opts = PropagationOptions { enabled: true, ..opts.clone() };
    let mut base = form.columns.clone();
    if propagate(&mut base, &form.rows, &opts).is_err() {
        return Ok(()); // no feasible point at all: every claim holds
    }
    let mut local = LocalPropagation::new(base, &form.rows, &opts);
    for (&z, squares) in &by_switch {
        let Ok((cols, _)) = local.fix(z, 0.0, 0.0) else {
            continue; // z = 0 is infeasible: nothing to check
        };
        for &k in squares {
            let t = &terms[k];
            let (lo, hi) = interval(t, cols);
            let scale = 1.0 + magnitude(t, &form.columns);
            if !(lo >= -VANISHING_TOL * scale && hi <= VANISHING_TOL * scale) {
                return Err(LowerError::OnOffSquare {
                    square: k,
                    on: form.columns[z].name.clone(),
                    lo,
                    hi,
                    widest: widest(t, cols).unwrap_or_default(),
                });
            }
        }
    }
    Ok(())
}

/// The interval of `cᵀx + b` over `cols`' bounds.
fn interval(t: &SquareTerm, cols: &[Column]) -> (f64, f64) {
    t.coeffs.iter().fold((t.offset, t.offset), |(lo, hi), &(j, c)| {
        let (a, b) = if c >= 0.0 { (c * cols[j].lb, c * cols[j].ub) } else { (c * cols[j].ub, c * cols[j].lb) };
        (lo + a, hi + b)
    })
}

/// `|b| + Σ |c_j|·max(|l_j|, |u_j|)` over the finite bounds: the size rounding scales with.
fn magnitude(t: &SquareTerm, cols: &[Column]) -> f64 {
    let m = |v: f64| if v.is_finite() { v.abs() } else { 0.0 };
    t.offset.abs() + t.coeffs.iter().map(|&(j, c)| c.abs() * m(cols[j].lb).max(m(cols[j].ub))).sum::<f64>()
}

/// The column whose term spans the widest range with `z = 0`, with its bounds.
fn widest(t: &SquareTerm, cols: &[Column]) -> Option<String> {
    t.coeffs
        .iter()
        .map(|&(j, c)| (j, c.abs() * (cols[j].ub - cols[j].lb)))
        .filter(|&(_, w)| w > 0.0)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(j, _)| format!("`{}` in [{}, {}]", cols[j].name, cols[j].lb, cols[j].ub))
}
