//! Building the HiGHS model through good_lp.
//!
//! The standard form's columns become good_lp variables (bounds, integrality), its rows good_lp
//! constraints, and the linear objective good_lp's objective; `good_lp::solvers::highs::highs`
//! turns that into a `HighsProblem`, and `HighsProblem::try_into_inner` hands over the
//! `highs::Model`, which [`super::driver::Highs`] then drives. good_lp stays the path that builds
//! the model, so its other MILP solvers remain one feature away.
//!
//! Where good_lp is in the way, the built HiGHS model is adjusted through the C API:
//! - **ranged rows** `lb ≤ aᵀx ≤ ub` (good_lp has only `≤`, `≥`, `=`) are added as `aᵀx ≤ ub`
//!   and get their lower bound with `Highs_changeRowBounds`, so they stay one row;
//! - **the objective constant** (good_lp's HiGHS backend drops it) is set with
//!   `Highs_changeObjectiveOffset`, so HiGHS's objective, dual bound and relative gap are in the
//!   model's units;
//! - rows with two infinite sides are left out (they constrain nothing).
//!
//! Infinite column bounds and bounded integer columns go through good_lp as they are.

use super::driver::Highs;
use super::tangent_cuts::{tangent_row, Epigraph};
use crate::BackendError;
use good_lp::{constraint, Expression, ProblemVariables, SolverModel, Variable};
use mico_dsl::StandardForm;

/// The objective to build.
#[derive(Clone, Copy, Debug)]
pub(crate) enum ObjectiveSpec<'a> {
    /// The form's linear part and constant (the Hessian, if any, is passed separately).
    Linear,
    /// The square decomposition's linear part and constant, plus `Σ weight·t` over the
    /// epigraphs (whose `s`, `t` columns and initial cuts are added).
    Epigraph(&'a [Epigraph]),
    /// Zero: the feasibility problem.
    Zero,
}

/// A built HiGHS model and where the standard form sits in it.
#[derive(Debug)]
pub(crate) struct Built {
    /// The HiGHS instance.
    pub highs: Highs,
    /// Number of standard-form columns (the first columns of the model).
    pub n: usize,
    /// True when some column is integer in the built model.
    pub is_mip: bool,
    /// The unscaled cost of every HiGHS column.
    costs: Vec<f64>,
    /// The unscaled objective constant.
    offset: f64,
    /// The factor HiGHS's objective is scaled by (see [`Built::set_objective_scale`]).
    pub scale: f64,
}

impl Built {
    /// Scales HiGHS's objective (costs and constant) by `k > 0`; values read back are divided
    /// by [`Built::scale`]. HiGHS prunes MIP nodes whose bound is within its feasibility
    /// tolerance (absolute, in objective units) of the incumbent, so its dual bound stays up
    /// to ~1e-7 below the incumbent: for an objective of size 1e-3 that is a relative 1e-4 gap.
    /// Scaling the objective up shrinks that fuzz in the model's units.
    pub(crate) fn set_objective_scale(&mut self, k: f64) -> Result<(), BackendError> {
        if !(k > 0.0 && k.is_finite()) || k == self.scale {
            return Ok(());
        }
        let scaled: Vec<f64> = self.costs.iter().map(|c| c * k).collect();
        self.highs.set_costs(&scaled)?;
        self.highs.set_objective_offset(self.offset * k)?;
        self.scale = k;
        Ok(())
    }
}

fn affine(coeffs: &[(usize, f64)], vars: &[Variable]) -> Expression {
    let mut e = Expression::with_capacity(coeffs.len());
    for &(j, a) in coeffs {
        e.add_mul(a, vars[j]);
    }
    e
}

/// Builds the form (with `objective`) as a HiGHS model through good_lp. With `relax`, every
/// column is continuous (the fixed-integer QP subproblem fixes them by bounds instead).
pub(crate) fn build(form: &StandardForm, objective: ObjectiveSpec<'_>, relax: bool) -> Result<Built, BackendError> {
    let n = form.num_cols();
    let mut vars = ProblemVariables::new();
    let xs: Vec<Variable> = form
        .columns
        .iter()
        .map(|c| {
            let def = good_lp::variable().min(c.lb).max(c.ub);
            vars.add(if c.integer && !relax { def.integer() } else { def })
        })
        .collect();
    // Epigraph columns s_k, t_k follow the form's columns, in order.
    let mut epi_vars: Vec<(Variable, Variable)> = Vec::new();
    if let ObjectiveSpec::Epigraph(epis) = objective {
        for (k, e) in epis.iter().enumerate() {
            let s = vars.add(good_lp::variable().min(e.lo).max(e.hi));
            let t = vars.add(good_lp::variable().min(0.0).max(e.t_upper()));
            if (e.s_col, e.t_col) != (n + 2 * k, n + 2 * k + 1) {
                return Err(BackendError::Solver {
                    backend: "highs",
                    detail: format!("epigraph {k} expects columns ({}, {})", e.s_col, e.t_col),
                });
            }
            epi_vars.push((s, t));
        }
    }

    let (linear, constant): (&[f64], f64) = match objective {
        ObjectiveSpec::Linear => (&form.objective.linear, form.objective.constant),
        ObjectiveSpec::Epigraph(_) => (&form.objective.squares.linear, form.objective.squares.constant),
        ObjectiveSpec::Zero => (&[], 0.0),
    };
    let mut obj = Expression::with_capacity(n);
    let mut costs = vec![0.0; n + 2 * epi_vars.len()];
    for (j, &c) in linear.iter().enumerate().take(n) {
        if c != 0.0 {
            obj.add_mul(c, xs[j]);
            costs[j] = c;
        }
    }
    if let ObjectiveSpec::Epigraph(epis) = objective {
        for (e, &(_, t)) in epis.iter().zip(&epi_vars) {
            obj.add_mul(e.weight, t);
            costs[e.t_col] = e.weight;
        }
    }

    let mut problem = vars.minimise(obj).using(good_lp::solvers::highs::highs);
    let mut rows = 0usize;
    let mut ranged: Vec<(usize, f64, f64)> = Vec::new();
    for r in &form.rows {
        let e = affine(&r.coeffs, &xs);
        match (r.lb.is_finite(), r.ub.is_finite()) {
            (false, false) => continue,
            (true, true) if r.lb == r.ub => {
                problem.add_constraint(constraint::eq(e, r.lb));
            }
            (true, true) => {
                problem.add_constraint(constraint::leq(e, r.ub));
                ranged.push((rows, r.lb, r.ub));
            }
            (false, true) => {
                problem.add_constraint(constraint::leq(e, r.ub));
            }
            (true, false) => {
                problem.add_constraint(constraint::geq(e, r.lb));
            }
        }
        rows += 1;
    }
    let mut epi_rows = 0usize;
    if let ObjectiveSpec::Epigraph(epis) = objective {
        for (e, &(s, t)) in epis.iter().zip(&epi_vars) {
            epi_rows += 1 + e.points.len();
            // s − cᵀx = offset
            let mut link = Expression::from(s);
            for &(j, c) in &e.coeffs {
                link.add_mul(-c, xs[j]);
            }
            problem.add_constraint(constraint::eq(link, e.offset));
            for &a in &e.points {
                let (cs, lb) = tangent_row(a);
                let mut cut = Expression::from(t);
                cut.add_mul(cs, s);
                let lb = match e.on {
                    // perspective cut t − 2a·s + a²·z ≥ 0
                    Some(z) => {
                        cut.add_mul(-lb, xs[z]);
                        0.0
                    }
                    None => lb,
                };
                problem.add_constraint(constraint::geq(cut, lb));
            }
        }
    }

    let model = problem
        .try_into_inner()
        .map_err(|e| BackendError::Solver { backend: "highs", detail: format!("building the HiGHS model: {e}") })?;
    let mut highs = Highs::new(model);
    let expected_cols = n + 2 * epi_vars.len();
    if highs.num_cols() != expected_cols || highs.num_rows() != rows + epi_rows {
        return Err(BackendError::Solver {
            backend: "highs",
            detail: format!(
                "good_lp built {} columns and {} rows, expected {expected_cols} and {}",
                highs.num_cols(),
                highs.num_rows(),
                rows + epi_rows
            ),
        });
    }
    for (row, lb, ub) in ranged {
        highs.change_row_bounds(row, lb, ub)?;
    }
    if constant != 0.0 {
        highs.set_objective_offset(constant)?;
    }
    let is_mip = !relax && form.is_mip();
    Ok(Built { highs, n, is_mip, costs, offset: constant, scale: 1.0 })
}

/// Adds a tangent cut at `a` (a perspective cut for an on/off square) to a built model.
pub(crate) fn add_cut(highs: &mut Highs, e: &Epigraph, a: f64) -> Result<(), BackendError> {
    let (cols, vals, lb) = e.cut(a);
    highs.add_row(lb, f64::INFINITY, &cols, &vals)?;
    Ok(())
}
