//! Disjunctions → rows: big-M or convex hull.
//!
//! **Source form:** a [`Disjunction`]: arms `k` with binaries `z_k`, constraints
//! `lb_r ≤ a_rᵀx ≤ ub_r` and local variables `v` (zero unless the arm is active); exactly one
//! (at most one) arm active.
//!
//! **Target form**, in every lowering: the row `Σ_k z_k = 1` (`≤ 1`) and an SOS1 set over the
//! binaries ([`group_row`], emitted before propagation like a [`crate::Group`]'s), and for each
//! local variable `v` of arm k the indicator `z_k = 0 ⇒ v = 0` (the rows `lb·z_k ≤ v ≤ ub·z_k`
//! after the big-M pass). Then, by [`DisjunctionLowering`]:
//!
//! - **`BigM`**: each arm row becomes the indicator `z_k = 1 ⇒ lb_r ≤ a_rᵀx ≤ ub_r`, lowered by
//!   [`super::big_m`] with M derived from the propagated bounds (never a constant);
//! - **`Hull`** (Balas; Pyomo's `gdp.hull`): for every variable `x ∈ [lb, ub]` the arms use and
//!   that is not local, one copy `x^k` per arm (bounds `[min(lb, 0), max(ub, 0)]`) and, for an
//!   at-most-one disjunction, a free copy `x^0`, with
//!   ```text
//!   x = Σ_k x^k (+ x^0)                         (sum)
//!   lb·z_k ≤ x^k ≤ ub·z_k                        (lo, hi; a side with a zero bound is the column bound)
//!   lb·(1 − Σz) ≤ x^0 ≤ ub·(1 − Σz)              (free copy: no arm active, x only boxed)
//!   lb_r·z_k ≤ a_rᵀx^k ≤ ub_r·z_k                (each arm row on its copies, local variables as they are)
//!   ```
//!   Every such bound must be finite after propagation ([`HullError`] names the variable).
//!   With integer `z` the copies are determined (the active arm's copy is `x`, the others 0), so
//!   both lowerings have the same integer-feasible points; the hull's LP relaxation is the convex
//!   hull of the union of the arms within the box, contained in the big-M relaxation.
//!
//! Row names: the group row is `{name}_one`; big-M rows are the arm constraint's name (given, or
//! `{name}_a{k}_{j}`) with `_ub` / `_lb`; hull rows add `_h`, `_hub`, `_hlb`; copies are
//! `{name}_a{k}_{var}` and `{name}_free_{var}`, their rows `{name}_sum_{var}`,
//! `{name}_a{k}_lo_{var}`, `{name}_a{k}_hi_{var}`, `{name}_free_lo_{var}`, `{name}_free_hi_{var}`.

use super::big_m::{merge, PendingIndicator};
use crate::disjunction::{Disjunction, DisjunctionLowering};
use crate::group::GroupKind;
use crate::model::{DisjunctionId, Model};
use crate::standard_form::{Column, ColumnOrigin, Origin, Row, Sos1Set, Source};
use std::collections::HashMap;

/// What the pass adds for one disjunction.
#[derive(Clone, Debug, Default)]
pub struct DisjunctionOutput {
    /// New columns (hull copies), to be appended in order.
    pub columns: Vec<Column>,
    /// New rows.
    pub rows: Vec<Row>,
    /// Indicators for the big-M pass.
    pub indicators: Vec<PendingIndicator>,
}

/// A variable the hull must disaggregate, or a local variable, has an infinite bound.
#[derive(Clone, Debug, PartialEq)]
pub struct HullError {
    /// The column.
    pub column: usize,
    /// Its lower bound after propagation.
    pub lb: f64,
    /// Its upper bound after propagation.
    pub ub: f64,
}

/// The row `Σ z_k = 1` (`≤ 1`) of a disjunction and its SOS1 set.
pub fn group_row(d: &Disjunction, id: DisjunctionId, name: &str) -> (Row, Sos1Set) {
    let mut cols: Vec<usize> = d.arms.iter().map(|a| a.binary.index()).collect();
    cols.sort_unstable();
    let (lb, detail) = match d.kind {
        GroupKind::ExactlyOne => (1.0, "exactly one arm of the disjunction"),
        GroupKind::AtMostOne => (f64::NEG_INFINITY, "at most one arm of the disjunction"),
    };
    let row = Row {
        name: format!("{name}_one"),
        coeffs: cols.iter().map(|&j| (j, 1.0)).collect(),
        lb,
        ub: 1.0,
        origin: Origin { source: Source::Disjunction(id), detail: detail.into() },
    };
    (row, Sos1Set { columns: cols, kind: d.kind, source: Source::Disjunction(id) })
}

fn row(name: String, mut coeffs: Vec<(usize, f64)>, lb: f64, ub: f64, id: DisjunctionId, detail: String) -> Row {
    merge(&mut coeffs);
    Row { name, coeffs, lb, ub, origin: Origin { source: Source::Disjunction(id), detail } }
}

/// Lowers one disjunction (its group row excepted, see [`group_row`]) over the propagated
/// columns `cols`; the first new column gets index `cols.len()`.
pub fn lower_disjunction(
    model: &Model,
    id: DisjunctionId,
    lowering: DisjunctionLowering,
    cols: &[Column],
) -> Result<DisjunctionOutput, HullError> {
    let d = &model.disjunctions()[id.0];
    let name = model.disjunction_name(id);
    let src = Source::Disjunction(id);
    let mut out = DisjunctionOutput::default();
    // Local variables: z_k = 0 ⇒ v = 0, in both lowerings.
    for (k, arm) in d.arms.iter().enumerate() {
        for &v in &arm.local {
            let j = v.index();
            if lowering == DisjunctionLowering::Hull && !(cols[j].lb.is_finite() && cols[j].ub.is_finite()) {
                return Err(HullError { column: j, lb: cols[j].lb, ub: cols[j].ub });
            }
            out.indicators.push(PendingIndicator {
                binary: arm.binary.index(),
                active_when: false,
                coeffs: vec![(j, 1.0)],
                lb: 0.0,
                ub: 0.0,
                name: format!("{name}_a{k}_local_{}", cols[j].name),
                origin: Origin { source: src, detail: format!("arm {k}: local variable is 0 when inactive") },
                big_m: None,
            });
        }
    }
    match lowering {
        DisjunctionLowering::BigM => {
            for (k, arm) in d.arms.iter().enumerate() {
                for (r, c) in arm.constraints.iter().enumerate() {
                    let e = c.expr.normalized();
                    out.indicators.push(PendingIndicator {
                        binary: arm.binary.index(),
                        active_when: true,
                        coeffs: e.terms.iter().map(|&(v, a)| (v.index(), a)).collect(),
                        lb: c.lb,
                        ub: c.ub,
                        name: model.arm_constraint_name(id, k, r),
                        origin: Origin { source: src, detail: format!("arm {k}, row {r} (big-M)") },
                        big_m: None,
                    });
                }
            }
        }
        DisjunctionLowering::Hull => lower_hull(model, id, d, &name, cols, &mut out)?,
    }
    Ok(out)
}

fn lower_hull(
    model: &Model,
    id: DisjunctionId,
    d: &Disjunction,
    name: &str,
    cols: &[Column],
    out: &mut DisjunctionOutput,
) -> Result<(), HullError> {
    let shared = d.shared_vars();
    for v in &shared {
        let c = &cols[v.index()];
        if !(c.lb.is_finite() && c.ub.is_finite()) {
            return Err(HullError { column: v.index(), lb: c.lb, ub: c.ub });
        }
    }
    let binaries: Vec<usize> = d.arms.iter().map(|a| a.binary.index()).collect();
    let free = d.kind == GroupKind::AtMostOne;
    let mut next = cols.len();
    // copies[k][x] for arm k, and the free copies.
    let mut copies: Vec<HashMap<usize, usize>> = vec![HashMap::new(); d.arms.len()];
    for &v in &shared {
        let x = v.index();
        let (lb, ub, xname) = (cols[x].lb, cols[x].ub, cols[x].name.as_str());
        let mut sum = vec![(x, 1.0)];
        for (k, &z) in binaries.iter().enumerate() {
            out.columns.push(Column {
                name: format!("{name}_a{k}_{xname}"),
                lb: lb.min(0.0),
                ub: ub.max(0.0),
                integer: false,
                origin: ColumnOrigin::DisjunctionCopy { disjunction: id, arm: Some(k), of: v },
            });
            let xk = next;
            next += 1;
            copies[k].insert(x, xk);
            sum.push((xk, -1.0));
            if lb != 0.0 {
                out.rows.push(row(
                    format!("{name}_a{k}_lo_{xname}"),
                    vec![(xk, 1.0), (z, -lb)],
                    0.0,
                    f64::INFINITY,
                    id,
                    format!("arm {k}: copy of `{xname}` >= {lb}*z"),
                ));
            }
            if ub != 0.0 {
                out.rows.push(row(
                    format!("{name}_a{k}_hi_{xname}"),
                    vec![(xk, 1.0), (z, -ub)],
                    f64::NEG_INFINITY,
                    0.0,
                    id,
                    format!("arm {k}: copy of `{xname}` <= {ub}*z"),
                ));
            }
        }
        if free {
            out.columns.push(Column {
                name: format!("{name}_free_{xname}"),
                lb: lb.min(0.0),
                ub: ub.max(0.0),
                integer: false,
                origin: ColumnOrigin::DisjunctionCopy { disjunction: id, arm: None, of: v },
            });
            let x0 = next;
            next += 1;
            sum.push((x0, -1.0));
            // lb·(1 − Σz) ≤ x0 ≤ ub·(1 − Σz)  ⇔  x0 + lb·Σz ≥ lb,  x0 + ub·Σz ≤ ub
            for (bound, tag, lower) in [(lb, "lo", true), (ub, "hi", false)] {
                if bound == 0.0 {
                    continue;
                }
                let mut coeffs = vec![(x0, 1.0)];
                coeffs.extend(binaries.iter().map(|&z| (z, bound)));
                let (rl, ru) = if lower { (bound, f64::INFINITY) } else { (f64::NEG_INFINITY, bound) };
                out.rows.push(row(
                    format!("{name}_free_{tag}_{xname}"),
                    coeffs,
                    rl,
                    ru,
                    id,
                    format!("free copy of `{xname}` (no arm active) within {bound}*(1 - sum z)"),
                ));
            }
        }
        out.rows.push(row(
            format!("{name}_sum_{xname}"),
            sum,
            0.0,
            0.0,
            id,
            format!("`{xname}` = sum of its disjunct copies"),
        ));
    }
    for (k, arm) in d.arms.iter().enumerate() {
        let z = binaries[k];
        for (r, c) in arm.constraints.iter().enumerate() {
            let e = c.expr.normalized();
            // a·x^k (local variables stay) − b·z_k
            let coeffs: Vec<(usize, f64)> =
                e.terms.iter().map(|&(v, a)| (copies[k].get(&v.index()).copied().unwrap_or(v.index()), a)).collect();
            let rname = model.arm_constraint_name(id, k, r);
            let mut push = |suffix: &str, b: f64, lower: Option<bool>| {
                let mut cf = coeffs.clone();
                cf.push((z, -b));
                let (lb, ub) = match lower {
                    None => (0.0, 0.0),
                    Some(true) => (0.0, f64::INFINITY),
                    Some(false) => (f64::NEG_INFINITY, 0.0),
                };
                out.rows.push(row(format!("{rname}_{suffix}"), cf, lb, ub, id, format!("arm {k}, row {r} (hull)")));
            };
            if c.lb == c.ub && c.lb.is_finite() {
                push("h", c.ub, None);
                continue;
            }
            if c.ub.is_finite() {
                push("hub", c.ub, Some(false));
            }
            if c.lb.is_finite() {
                push("hlb", c.lb, Some(true));
            }
        }
    }
    Ok(())
}
