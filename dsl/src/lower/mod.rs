//! Lowering: [`Model`] → [`StandardForm`], one pass per file.
//!
//! The pipeline, in order:
//! 1. model variables become the leading columns; linear constraints become rows
//!    ([`groups`] adds each group's row and SOS1 set);
//! 2. [`propagate`]: bound propagation over those rows, before any M is computed;
//! 3. [`mccormick`]: bilinear equalities → cell binaries, envelope rows or indicators;
//! 4. [`disjunction`]: disjunctions → indicators (big-M) or disaggregated copies and rows
//!    (hull), over the propagated bounds (their exactly-one rows are emitted in step 1);
//! 5. [`big_m`]: every indicator (the model's, the McCormick and disjunction passes') → rows
//!    with M derived from the propagated bounds;
//! 6. [`objective`]: the objective in minimisation form with its Hessian and squares;
//! 7. [`on_off`]: the claim of every on/off square (its expression vanishes with its binary)
//!    checked by propagation with the binary at 0.
//!
//! Every generated row and column records its source (see [`crate::standard_form::Origin`]).

pub mod big_m;
pub mod disjunction;
pub mod groups;
pub mod mccormick;
pub mod objective;
pub mod on_off;
pub mod propagate;
pub mod report;

use crate::bilinear::{Envelope, McCormickForm};
use crate::disjunction::DisjunctionLowering;
use crate::model::{BilinearId, ConstraintId, DisjunctionId, GroupId, IndicatorId, Model};
use crate::standard_form::{Column, ColumnOrigin, Origin, Row, Source, StandardForm};
use big_m::{BigMRecord, PendingIndicator, Side};
pub use propagate::{PropagationOptions, PropagationStats};
use thiserror::Error;

/// Settings of the lowering pipeline.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LowerOptions {
    /// Bound propagation.
    pub propagation: PropagationOptions,
    /// Force one McCormick form on every bilinear equality (otherwise each keeps its own).
    pub mccormick_form: Option<McCormickForm>,
    /// Force one lowering on every disjunction (otherwise each keeps its own).
    pub disjunction_lowering: Option<DisjunctionLowering>,
}

impl LowerOptions {
    /// No propagation: columns keep the model's bounds (used to write a model as it is).
    pub fn plain() -> Self {
        LowerOptions {
            propagation: PropagationOptions { enabled: false, ..PropagationOptions::default() },
            ..Self::default()
        }
    }
}

/// Why a model could not be lowered.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum LowerError {
    /// Bound propagation proved the model infeasible.
    #[error("infeasible: bounds of `{var}` crossed to [{lb}, {ub}] by rows {rows:?}")]
    Infeasible {
        /// Column name.
        var: String,
        /// Derived lower bound.
        lb: f64,
        /// Derived upper bound.
        ub: f64,
        /// Rows involved.
        rows: Vec<String>,
    },
    /// An indicator's expression is unbounded, so no valid M exists.
    #[error("indicator `{indicator}`: no finite big-M for its {side} side, because `{var}` has an infinite bound; bound the variable or give an explicit override")]
    UnboundedIndicator {
        /// Indicator name.
        indicator: String,
        /// Variable name.
        var: String,
        /// "upper" or "lower".
        side: &'static str,
    },
    /// The hull lowering of a disjunction needs finite bounds on a variable that has none.
    #[error("disjunction `{disjunction}`: variable `{var}` has bounds [{lb}, {ub}] after propagation; the hull lowering needs finite bounds on every variable its arms use (bound the variable or use the big-M lowering)")]
    UnboundedHull {
        /// Disjunction name.
        disjunction: String,
        /// Variable name.
        var: String,
        /// Its lower bound after propagation.
        lb: f64,
        /// Its upper bound after propagation.
        ub: f64,
    },
    /// An arm row of a big-M disjunction has no finite M.
    #[error("disjunction `{disjunction}`: arm row `{row}` has no finite big-M for its {side} side, because `{var}` has bounds [{lb}, {ub}] after propagation; bound the variable")]
    UnboundedDisjunction {
        /// Disjunction name.
        disjunction: String,
        /// The arm row (or local variable) name.
        row: String,
        /// Variable name.
        var: String,
        /// Its lower bound after propagation.
        lb: f64,
        /// Its upper bound after propagation.
        ub: f64,
        /// "upper" or "lower".
        side: &'static str,
    },
    /// An on/off square's expression is not proved zero when its binary is 0.
    #[error("on/off square {square} of the objective: with `{on}` = 0, bound propagation leaves its expression in [{lo}, {hi}], not at 0 (widest term: {widest}); add the rows that force it to 0 with `{on}`, or use a plain square")]
    OnOffSquare {
        /// Index of the square in the objective's decomposition.
        square: usize,
        /// The binary's name.
        on: String,
        /// The expression's lower end with the binary at 0.
        lo: f64,
        /// The expression's upper end with the binary at 0.
        hi: f64,
        /// The column whose term spans the widest range then, with its bounds.
        widest: String,
    },
    /// A bilinear factor is unbounded or its partition is invalid.
    #[error("bilinear `{bilinear}`: {detail}")]
    Bilinear {
        /// Bilinear name.
        bilinear: String,
        /// What is wrong (names the variable).
        detail: String,
    },
}

/// The result of lowering: the standard form and what the passes decided.
#[derive(Clone, Debug, PartialEq)]
pub struct Lowered {
    /// The standard form.
    pub form: StandardForm,
    /// Every big-M chosen, by row.
    pub big_m: Vec<BigMRecord>,
    /// What propagation did.
    pub propagation: PropagationStats,
}

/// Lowers a model to standard form (see the module documentation).
pub fn lower(model: &Model, opts: &LowerOptions) -> Result<Lowered, LowerError> {
    let mut form = StandardForm {
        name: model.name().to_string(),
        model_columns: model.num_vars(),
        sense: model.objective().sense,
        ..StandardForm::default()
    };
    for (i, d) in model.vars().iter().enumerate() {
        // An integer column's bounds are rounded inwards (a fractional bound holds no integer).
        let (lb, ub) = if d.kind.is_integer() { ((d.lb - 1e-9).ceil(), (d.ub + 1e-9).floor()) } else { (d.lb, d.ub) };
        if lb > ub {
            return Err(LowerError::Infeasible { var: d.name.clone(), lb, ub, rows: vec!["integrality".into()] });
        }
        form.columns.push(Column {
            name: d.name.clone(),
            lb,
            ub,
            integer: d.kind.is_integer(),
            origin: ColumnOrigin::Variable(crate::Var::from_index(i)),
        });
    }
    for (i, c) in model.constraints().iter().enumerate() {
        let id = ConstraintId(i);
        let e = c.expr.normalized();
        form.rows.push(Row {
            name: model.constraint_name(id),
            coeffs: e.terms.iter().map(|&(v, a)| (v.index(), a)).collect(),
            lb: c.lb,
            ub: c.ub,
            origin: Origin { source: Source::Constraint(id), detail: "linear constraint".into() },
        });
    }
    for (i, g) in model.groups().iter().enumerate() {
        let id = GroupId(i);
        let (row, sos) = groups::lower_group(g, id, &model.group_name(id));
        form.rows.push(row);
        form.sos1.push(sos);
    }
    for (i, d) in model.disjunctions().iter().enumerate() {
        let id = DisjunctionId(i);
        let (row, sos) = disjunction::group_row(d, id, &model.disjunction_name(id));
        form.rows.push(row);
        form.sos1.push(sos);
    }

    // A row without variables either always holds or proves the model infeasible.
    for r in &form.rows {
        if r.coeffs.is_empty() && (r.lb > 1e-9 || r.ub < -1e-9) {
            return Err(LowerError::Infeasible {
                var: "(none)".into(),
                lb: r.lb,
                ub: r.ub,
                rows: vec![r.name.clone()],
            });
        }
    }
    let propagation = propagate::propagate(&mut form.columns, &form.rows, &opts.propagation).map_err(|c| {
        LowerError::Infeasible { var: form.columns[c.column].name.clone(), lb: c.lb, ub: c.ub, rows: c.rows }
    })?;

    let mut pending: Vec<PendingIndicator> = Vec::new();
    for (i, ind) in model.indicators().iter().enumerate() {
        let id = IndicatorId(i);
        let e = ind.constraint.expr.normalized();
        pending.push(PendingIndicator {
            binary: ind.binary.index(),
            active_when: ind.active_when,
            coeffs: e.terms.iter().map(|&(v, a)| (v.index(), a)).collect(),
            lb: ind.constraint.lb,
            ub: ind.constraint.ub,
            name: model.indicator_name(id),
            origin: Origin { source: Source::Indicator(id), detail: String::new() },
            big_m: ind.big_m.clone(),
        });
    }

    for (i, b) in model.bilinears().iter().enumerate() {
        let id = BilinearId(i);
        let name = model.bilinear_name(id);
        let (w, u, v) = (b.w.index(), b.u.index(), b.v.index());
        let cu = &form.columns[u];
        let cv = &form.columns[v];
        for (c, tag) in [(cu, "u"), (cv, "v")] {
            if !c.lb.is_finite() || !c.ub.is_finite() {
                return Err(LowerError::Bilinear {
                    bilinear: name,
                    detail: format!(
                        "factor {tag} = `{}` has bounds [{}, {}]; McCormick envelopes need finite bounds",
                        c.name, c.lb, c.ub
                    ),
                });
            }
        }
        let envelope = Envelope::new((cu.lb, cu.ub), (cv.lb, cv.ub), &b.partition, b.split_v_at_zero)
            .map_err(|e| LowerError::Bilinear { bilinear: name.clone(), detail: e.to_string() })?;
        // w lies in the interval of u·v over the box.
        let p = [cu.lb * cv.lb, cu.lb * cv.ub, cu.ub * cv.lb, cu.ub * cv.ub];
        let (pmin, pmax) =
            (p.iter().copied().fold(f64::INFINITY, f64::min), p.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        let cw = &mut form.columns[w];
        cw.lb = cw.lb.max(pmin);
        cw.ub = cw.ub.min(pmax);
        if cw.lb > cw.ub {
            return Err(LowerError::Infeasible {
                var: cw.name.clone(),
                lb: cw.lb,
                ub: cw.ub,
                rows: vec![name.clone()],
            });
        }
        let mut b = b.clone();
        if let Some(f) = opts.mccormick_form {
            b.form = f;
        }
        let (out, info) = mccormick::lower_bilinear(&b, id, &name, &envelope, (w, u, v), form.columns.len());
        form.columns.extend(out.columns);
        form.rows.extend(out.rows);
        pending.extend(out.indicators);
        form.sos1.extend(out.sos1);
        form.bilinears.push(info);
    }

    for (i, d) in model.disjunctions().iter().enumerate() {
        let id = DisjunctionId(i);
        let lowering = opts.disjunction_lowering.unwrap_or(d.lowering);
        let out = disjunction::lower_disjunction(model, id, lowering, &form.columns).map_err(|e| {
            LowerError::UnboundedHull {
                disjunction: model.disjunction_name(id),
                var: form.columns[e.column].name.clone(),
                lb: e.lb,
                ub: e.ub,
            }
        })?;
        form.columns.extend(out.columns);
        form.rows.extend(out.rows);
        pending.extend(out.indicators);
    }

    let mut records = Vec::new();
    for ind in &pending {
        let (rows, recs) = big_m::lower_indicator(ind, &form.columns).map_err(|e| {
            let side = match e.side {
                Side::Upper => "upper",
                Side::Lower => "lower",
            };
            let col = &form.columns[e.column];
            match ind.origin.source {
                Source::Disjunction(id) => LowerError::UnboundedDisjunction {
                    disjunction: model.disjunction_name(id),
                    row: e.indicator,
                    var: col.name.clone(),
                    lb: col.lb,
                    ub: col.ub,
                    side,
                },
                _ => LowerError::UnboundedIndicator { indicator: e.indicator, var: col.name.clone(), side },
            }
        })?;
        form.rows.extend(rows);
        records.extend(recs);
    }

    form.priorities = priorities(model, &form.columns);
    form.objective = objective::lower_objective(model.objective().sense, &model.objective().expr, form.columns.len());
    on_off::check(&form, &opts.propagation)?;
    Ok(Lowered { form, big_m: records, propagation })
}

/// Branching priority per column: a model variable's own, a cell binary its bilinear's, a hull
/// copy (McCormick cell or disjunction arm) 0 (copies are continuous). Empty when every priority is 0, so a model without
/// priorities lowers as before.
fn priorities(model: &Model, columns: &[Column]) -> Vec<i32> {
    let p: Vec<i32> = columns
        .iter()
        .map(|c| match c.origin {
            ColumnOrigin::Variable(v) => model.try_var(v).map_or(0, |d| d.priority),
            ColumnOrigin::CellBinary { bilinear, .. } => model.bilinears().get(bilinear.0).map_or(0, |b| b.priority),
            ColumnOrigin::CellCopy { .. } | ColumnOrigin::DisjunctionCopy { .. } => 0,
        })
        .collect();
    if p.iter().all(|&x| x == 0) {
        Vec::new()
    } else {
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LinearConstraint, VarSpec};

    #[test]
    fn a_row_without_variables_that_cannot_hold_is_infeasible() {
        let mut m = Model::new("t");
        let x = m.add_var(VarSpec::continuous(0.0, 1.0)).unwrap();
        // x − x ≥ 1 has no variables left after merging.
        m.add(LinearConstraint::geq(x - x, 1.0).named("impossible")).unwrap();
        match lower(&m, &LowerOptions::default()) {
            Err(LowerError::Infeasible { rows, .. }) => assert_eq!(rows, vec!["impossible".to_string()]),
            other => panic!("expected infeasibility, got {other:?}"),
        }
        let mut ok = Model::new("t");
        let y = ok.add_var(VarSpec::continuous(0.0, 1.0)).unwrap();
        ok.add(LinearConstraint::leq(y - y, 1.0)).unwrap();
        assert!(lower(&ok, &LowerOptions::default()).is_ok());
    }

    #[test]
    fn priorities_reach_their_columns() {
        use crate::Bilinear;
        let mut none = Model::new("t");
        none.add_var(VarSpec::binary()).unwrap();
        assert!(lower(&none, &LowerOptions::default()).unwrap().form.priorities.is_empty());

        let mut m = Model::new("t");
        let z = m.add_var(VarSpec::binary().named("z").priority(5)).unwrap();
        let y = m.add_var(VarSpec::binary().named("y")).unwrap();
        let u = m.add_var(VarSpec::continuous(0.0, 1.0).named("u")).unwrap();
        let v = m.add_var(VarSpec::continuous(0.0, 1.0).named("v")).unwrap();
        let w = m.add_var(VarSpec::free().named("w")).unwrap();
        m.set_priority(y, -1).unwrap();
        let id = m.add(Bilinear::new(w, u, v).pieces(3).priority(2)).unwrap();
        let l = lower(&m, &LowerOptions::default()).unwrap();
        let f = &l.form;
        assert_eq!(f.priorities.len(), f.num_cols());
        assert_eq!((f.priorities[z.index()], f.priorities[y.index()], f.priorities[u.index()]), (5, -1, 0));
        let cells = &f.bilinears[id.0].cell_binaries;
        assert_eq!(cells.len(), 3);
        for (j, c) in f.columns.iter().enumerate() {
            let want = match c.origin {
                ColumnOrigin::CellBinary { .. } => 2,
                ColumnOrigin::Variable(x) if x == z => 5,
                ColumnOrigin::Variable(x) if x == y => -1,
                _ => 0,
            };
            assert_eq!(f.priorities[j], want, "column {}", c.name);
        }
        assert!(cells.iter().all(|&j| f.priorities[j] == 2));
        let foreign = crate::Var::from_index(99);
        assert!(m.set_priority(foreign, 1).is_err());
    }

    #[test]
    fn integer_bounds_are_rounded_inwards() {
        let mut m = Model::new("t");
        m.add_var(VarSpec::integer(0.5, 3.7)).unwrap();
        let l = lower(&m, &LowerOptions::plain()).unwrap();
        assert_eq!((l.form.columns[0].lb, l.form.columns[0].ub), (1.0, 3.0));
        let mut none = Model::new("t");
        none.add_var(VarSpec::integer(0.2, 0.8).named("n")).unwrap();
        assert!(
            matches!(lower(&none, &LowerOptions::plain()), Err(LowerError::Infeasible { ref var, .. }) if var == "n")
        );
    }
}
