//! The standard form as the branch-and-bound sees it: validated, with integer bounds rounded
//! inward, free rows dropped, duplicate Hessian entries merged, and both a row-wise and a
//! column-wise view of the constraint matrix (propagation needs both).

use super::perspective::Perspective;
use mico_dsl::group::GroupKind;
use mico_dsl::StandardForm;
use std::collections::BTreeMap;

/// A row `lb ≤ Σ a_j x_j ≤ ub` with at least one finite side.
#[derive(Clone, Debug)]
pub(crate) struct SparseRow {
    /// `(column, coefficient)`, no zeros.
    pub coeffs: Vec<(usize, f64)>,
    /// Lower side (`-inf` for none).
    pub lb: f64,
    /// Upper side (`+inf` for none).
    pub ub: f64,
}

/// An SOS1 set over binary columns.
#[derive(Clone, Debug)]
pub(crate) struct Sos {
    /// Member columns in the set's order.
    pub cols: Vec<usize>,
    /// `Σ = 1` (true) or `Σ ≤ 1` (false).
    pub exactly_one: bool,
}

/// Why a form cannot be turned into a [`Problem`].
#[derive(Debug)]
pub(crate) enum BuildError {
    /// Proven infeasible by inspection (crossed bounds, an empty row that cannot hold).
    Infeasible(String),
    /// Data the backend cannot handle (NaN, bad indices).
    Invalid(String),
}

/// The problem data the search works on (minimisation form).
#[derive(Clone, Debug)]
pub(crate) struct Problem {
    /// Number of columns.
    pub n: usize,
    /// Column lower bounds (integer columns rounded up).
    pub lb: Vec<f64>,
    /// Column upper bounds (integer columns rounded down).
    pub ub: Vec<f64>,
    /// Integrality per column.
    pub integer: Vec<bool>,
    /// The integer columns, ascending.
    pub int_cols: Vec<usize>,
    /// Rows with at least one finite side and at least one coefficient.
    pub rows: Vec<SparseRow>,
    /// Column view: for each column, `(row, coefficient)`.
    pub col_rows: Vec<Vec<(usize, f64)>>,
    /// Linear objective.
    pub q: Vec<f64>,
    /// Objective constant.
    pub c0: f64,
    /// Merged upper triangle `(i, j, h)`, `i ≤ j`, of the Hessian `P` in `½xᵀPx`, sorted by
    /// `(j, i)` (column-major, as a CSC matrix wants it).
    pub hess: Vec<(usize, usize, f64)>,
    /// SOS1 sets whose members are all binary.
    pub groups: Vec<Sos>,
    /// For each column, the groups it belongs to.
    pub col_groups: Vec<Vec<usize>>,
    /// Branching priority per column (higher first); empty when none was given.
    pub priority: Vec<i32>,
    /// Largest `|q_j|`, at least 1 (scale for tolerances).
    pub q_scale: f64,
    /// On/off squares moved into perspective cones, with their epigraph columns (the last
    /// columns; see [`super::perspective`]); empty when none were.
    pub perspective: Perspective,
}

/// Rounds an integer column's bounds inward, allowing `tol` of slack.
pub(crate) fn round_integer_bounds(lb: f64, ub: f64, tol: f64) -> (f64, f64) {
    let l = if lb.is_finite() { (lb - tol).ceil() } else { lb };
    let u = if ub.is_finite() { (ub + tol).floor() } else { ub };
    (l, u)
}

/// Necessary conditions for `P ⪰ 0` (the dual bound relies on convexity): non-negative
/// diagonal, and every 2×2 principal minor of an off-diagonal entry non-negative
/// (`h_ij² ≤ h_ii h_jj`, with a relative slack of `1e-9`). A full test would need a
/// factorisation; the modeling layer checks curvature before lowering, so this only catches
/// forms built or read without that check.
fn check_convexity(form: &StandardForm, n: usize, hess: &[(usize, usize, f64)]) -> Result<(), BuildError> {
    let mut diag = vec![0.0; n];
    for &(i, j, h) in hess {
        if i == j {
            diag[i] = h;
        }
    }
    for &(i, j, h) in hess {
        let bad = if i == j { h < 0.0 } else { h * h > diag[i] * diag[j] * (1.0 + 1e-9) + 1e-300 };
        if bad {
            return Err(BuildError::Invalid(format!(
                "the objective is not convex: Hessian entry ({}, {}) = {h} with diagonal {} and {}",
                form.columns[i].name, form.columns[j].name, diag[i], diag[j]
            )));
        }
    }
    Ok(())
}

impl Problem {
    /// Validates and converts a standard form.
    pub fn from_form(form: &StandardForm, int_tol: f64) -> Result<Problem, BuildError> {
        let n = form.num_cols();
        let mut lb = Vec::with_capacity(n);
        let mut ub = Vec::with_capacity(n);
        let mut integer = Vec::with_capacity(n);
        for c in &form.columns {
            if c.lb.is_nan() || c.ub.is_nan() || c.lb == f64::INFINITY || c.ub == f64::NEG_INFINITY {
                return Err(BuildError::Invalid(format!("column `{}` has bounds [{}, {}]", c.name, c.lb, c.ub)));
            }
            let (l, u) = if c.integer { round_integer_bounds(c.lb, c.ub, int_tol) } else { (c.lb, c.ub) };
            if l > u {
                return Err(BuildError::Infeasible(format!(
                    "column `{}` has empty domain [{}, {}]{}",
                    c.name,
                    c.lb,
                    c.ub,
                    if c.integer { " (integer)" } else { "" }
                )));
            }
            lb.push(l);
            ub.push(u);
            integer.push(c.integer);
        }
        let int_cols: Vec<usize> = (0..n).filter(|&j| integer[j]).collect();

        let mut rows = Vec::with_capacity(form.num_rows());
        for r in &form.rows {
            if r.lb.is_nan() || r.ub.is_nan() || r.lb == f64::INFINITY || r.ub == f64::NEG_INFINITY {
                return Err(BuildError::Invalid(format!("row `{}` has bounds [{}, {}]", r.name, r.lb, r.ub)));
            }
            if r.lb > r.ub {
                return Err(BuildError::Infeasible(format!("row `{}` has empty range [{}, {}]", r.name, r.lb, r.ub)));
            }
            let mut merged: BTreeMap<usize, f64> = BTreeMap::new();
            for &(j, a) in &r.coeffs {
                if j >= n {
                    return Err(BuildError::Invalid(format!("row `{}` refers to column {j} of {n}", r.name)));
                }
                if !a.is_finite() {
                    return Err(BuildError::Invalid(format!("row `{}` has coefficient {a}", r.name)));
                }
                *merged.entry(j).or_insert(0.0) += a;
            }
            let coeffs: Vec<(usize, f64)> = merged.into_iter().filter(|e| e.1 != 0.0).collect();
            if coeffs.is_empty() {
                if r.lb > 1e-9 || r.ub < -1e-9 {
                    return Err(BuildError::Infeasible(format!("row `{}` reads {} ≤ 0 ≤ {}", r.name, r.lb, r.ub)));
                }
                continue;
            }
            if r.lb == f64::NEG_INFINITY && r.ub == f64::INFINITY {
                continue;
            }
            rows.push(SparseRow { coeffs, lb: r.lb, ub: r.ub });
        }
        let mut col_rows = vec![Vec::new(); n];
        for (i, r) in rows.iter().enumerate() {
            for &(j, a) in &r.coeffs {
                col_rows[j].push((i, a));
            }
        }

        let obj = &form.objective;
        let mut q = vec![0.0; n];
        for (j, &c) in obj.linear.iter().enumerate() {
            if j >= n {
                if c != 0.0 {
                    return Err(BuildError::Invalid(format!("objective has a coefficient for column {j} of {n}")));
                }
                continue;
            }
            if !c.is_finite() {
                return Err(BuildError::Invalid(format!("objective coefficient of `{}` is {c}", form.columns[j].name)));
            }
            q[j] = c;
        }
        if !obj.constant.is_finite() {
            return Err(BuildError::Invalid(format!("objective constant is {}", obj.constant)));
        }
        let mut h: BTreeMap<(usize, usize), f64> = BTreeMap::new();
        for &(i, j, v) in &obj.hessian {
            if i >= n || j >= n {
                return Err(BuildError::Invalid(format!("Hessian entry ({i}, {j}) outside {n} columns")));
            }
            if !v.is_finite() {
                return Err(BuildError::Invalid(format!("Hessian entry ({i}, {j}) is {v}")));
            }
            // keyed (column, row) so that iteration is column-major
            *h.entry((i.max(j), i.min(j))).or_insert(0.0) += v;
        }
        let hess: Vec<(usize, usize, f64)> =
            h.into_iter().filter(|e| e.1 != 0.0).map(|((j, i), v)| (i, j, v)).collect();
        check_convexity(form, n, &hess)?;

        let mut groups = Vec::new();
        let mut col_groups = vec![Vec::new(); n];
        for s in &form.sos1 {
            let mut cols = s.columns.clone();
            cols.dedup();
            let binary = cols.iter().all(|&j| j < n && integer[j] && lb[j] >= 0.0 && ub[j] <= 1.0);
            if !binary || cols.is_empty() {
                continue;
            }
            for &j in &cols {
                col_groups[j].push(groups.len());
            }
            groups.push(Sos { cols, exactly_one: s.kind == GroupKind::ExactlyOne });
        }
        let priority = if form.priorities.len() == n && form.priorities.iter().any(|&p| p != 0) {
            form.priorities.clone()
        } else {
            Vec::new()
        };
        let q_scale = q.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        Ok(Problem {
            n,
            lb,
            ub,
            integer,
            int_cols,
            rows,
            col_rows,
            q,
            c0: obj.constant,
            hess,
            groups,
            col_groups,
            priority,
            q_scale,
            perspective: Perspective { terms: Vec::new(), form_cols: n },
        })
    }

    /// The standard form's objective at `x` (minimisation form, constant included): the
    /// perspective terms count as their squares, whatever the values of their `t` columns.
    pub fn objective(&self, x: &[f64]) -> f64 {
        let lin: f64 = self.q.iter().zip(x).map(|(c, v)| c * v).sum();
        self.c0 + lin + 0.5 * self.quad(x) + self.perspective.objective_correction(x)
    }

    /// True when the objective is the same at every point (no linear or quadratic term): every
    /// feasible point is then optimal, and its value `c0` is a bound of every node, however
    /// far below it an interior-point relaxation's inexact value falls.
    pub fn objective_is_constant(&self) -> bool {
        self.q.iter().all(|&v| v == 0.0) && self.hess.is_empty()
    }

    /// The same problem with a zero objective (for a search for any feasible point).
    pub fn without_objective(&self) -> Problem {
        let mut p0 = self.clone();
        p0.q.iter_mut().for_each(|v| *v = 0.0);
        p0.hess.clear();
        p0.c0 = 0.0;
        p0.q_scale = 1.0;
        p0.perspective.terms.iter_mut().for_each(|k| k.weight = 0.0);
        p0
    }

    /// `xᵀPx`.
    pub fn quad(&self, x: &[f64]) -> f64 {
        self.hess.iter().map(|&(i, j, h)| if i == j { h * x[i] * x[i] } else { 2.0 * h * x[i] * x[j] }).sum()
    }

    /// `out = P x`.
    pub fn hess_mul(&self, x: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for &(i, j, h) in &self.hess {
            out[i] += h * x[j];
            if i != j {
                out[j] += h * x[i];
            }
        }
    }

    /// True when the objective has a quadratic part.
    pub fn is_quadratic(&self) -> bool {
        !self.hess.is_empty()
    }

    /// Tolerance on row `i`'s violation at `x`: `tol · max(1, |finite sides|, Σ_j |a_ij x_j|)`
    /// (relative to the row's right-hand side and to the size of its terms, as interior-point
    /// residuals are).
    pub fn row_tol(&self, i: usize, x: &[f64], tol: f64) -> f64 {
        let r = &self.rows[i];
        let mut s = r.coeffs.iter().map(|&(j, a)| (a * x[j]).abs()).sum::<f64>().max(1.0);
        for v in [r.lb, r.ub] {
            if v.is_finite() {
                s = s.max(v.abs());
            }
        }
        tol * s
    }

    /// Checks a full point against bounds, integrality and rows. Returns the worst scaled
    /// violation (0 when feasible within `tol`-scaled tolerances: a value `≤ 1` means feasible).
    pub fn scaled_violation(&self, x: &[f64], tol: f64, int_tol: f64) -> f64 {
        if x.len() != self.n || x.iter().any(|v| !v.is_finite()) {
            return f64::INFINITY;
        }
        let mut worst = 0.0f64;
        for (j, &v) in x.iter().enumerate() {
            let b = (self.lb[j] - v).max(v - self.ub[j]).max(0.0);
            worst = worst.max(b / (tol * (1.0f64).max(v.abs())));
            if self.integer[j] {
                worst = worst.max((v - v.round()).abs() / int_tol);
            }
        }
        for (i, r) in self.rows.iter().enumerate() {
            let a: f64 = r.coeffs.iter().map(|&(j, c)| c * x[j]).sum();
            let viol = (r.lb - a).max(a - r.ub).max(0.0);
            worst = worst.max(viol / self.row_tol(i, x, tol));
        }
        worst
    }
}

#[cfg(test)]
impl Problem {
    /// `n` columns (`int` the integer ones) with rows, SOS1 groups and a box, no objective: the
    /// fixture of propagation's and probing's unit tests.
    pub(crate) fn rows_for_tests(
        n: usize,
        int: &[usize],
        rows: Vec<SparseRow>,
        groups: Vec<Sos>,
        lb: Vec<f64>,
        ub: Vec<f64>,
    ) -> Problem {
        let integer: Vec<bool> = (0..n).map(|j| int.contains(&j)).collect();
        let mut col_rows = vec![Vec::new(); n];
        for (i, r) in rows.iter().enumerate() {
            for &(j, a) in &r.coeffs {
                col_rows[j].push((i, a));
            }
        }
        let mut col_groups = vec![Vec::new(); n];
        for (g, s) in groups.iter().enumerate() {
            for &j in &s.cols {
                col_groups[j].push(g);
            }
        }
        Problem {
            n,
            lb,
            ub,
            int_cols: int.to_vec(),
            integer,
            rows,
            col_rows,
            q: vec![0.0; n],
            c0: 0.0,
            hess: vec![],
            groups,
            col_groups,
            priority: vec![],
            q_scale: 1.0,
            perspective: Default::default(),
        }
    }

    /// `n` binary columns with the given priorities (empty: none) and SOS1 groups, no rows and
    /// no objective: the fixture of the heuristics' and branching's unit tests.
    pub(crate) fn binaries_for_tests(n: usize, priority: Vec<i32>, groups: Vec<Sos>) -> Problem {
        let mut col_groups = vec![Vec::new(); n];
        for (g, s) in groups.iter().enumerate() {
            for &j in &s.cols {
                col_groups[j].push(g);
            }
        }
        Problem {
            n,
            lb: vec![0.0; n],
            ub: vec![1.0; n],
            integer: vec![true; n],
            int_cols: (0..n).collect(),
            rows: vec![],
            col_rows: vec![vec![]; n],
            q: vec![0.0; n],
            c0: 0.0,
            hess: vec![],
            groups,
            col_groups,
            priority,
            q_scale: 1.0,
            perspective: Default::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::round_integer_bounds;

    #[test]
    fn integer_bounds_round_inward_with_slack() {
        assert_eq!(round_integer_bounds(0.2, 2.7, 1e-6), (1.0, 2.0));
        assert_eq!(round_integer_bounds(0.9999999, 2.0000001, 1e-6), (1.0, 2.0));
        assert_eq!(round_integer_bounds(f64::NEG_INFINITY, 3.5, 1e-6), (f64::NEG_INFINITY, 3.0));
    }
}
