//! Node-reduced relaxations: each node's QP without its fixed columns and without the row sides
//! its box cannot reach ([`super::relaxation::RelaxationMode::Reduce`]).
//!
//! Deep in the tree most binaries are fixed, and with them the forces, pieces and lever arms
//! they switch: a fixed column is a constant, and a big-M side whose binary is fixed at its
//! loose value holds over the whole box. Substituting the fixed columns (`b − A_F x_F`,
//! `q + P_{·F} x_F`) and leaving out every inequality side whose largest activity over the box is
//! within its right-hand side gives a QP with the same feasible set and optimum over the box, with
//! fewer rows and columns to factor at every interior-point iteration. The solver is then built
//! afresh for every node (its sparsity changes), which costs the symbolic analysis the in-place
//! update saves.
//!
//! The bound does not rest on the reduction: the multipliers are mapped back (zero for a side or
//! cone block left out) and the search's weak-duality bound is taken over the whole model, so
//! leaving out a side that was not redundant would only weaken it.

use super::relaxation::Template;
use clarabel::algebra::CscMatrix;
use clarabel::solver::SupportedConeT;

/// A side counts as redundant when its largest activity exceeds it by at most this, relative to
/// `max(1, |side|, Σ|a_k x_k|)` (the rounding of the activity sum), as for the root's
/// redundant sides.
const ROUNDING: f64 = 1e-12;

/// One node's reduced QP `min ½xᵀPx + qᵀx s.t. Ax + s = b, s ∈ K` over the open columns, and
/// the maps back to the model.
pub(crate) struct ReducedQp {
    /// The model column of each QP column.
    pub cols: Vec<usize>,
    /// Every model column's value when fixed (`NaN` for the open ones).
    pub fixed: Vec<f64>,
    /// The template side of each of the QP's side rows (they come first in `A`).
    pub sides: Vec<usize>,
    /// The perspective term of each cone block kept (they come last in `A`).
    pub cones: Vec<usize>,
    /// Upper triangle of the Hessian over the open columns.
    pub p: CscMatrix<f64>,
    /// Linear cost over the open columns.
    pub q: Vec<f64>,
    /// Constraint matrix.
    pub a: CscMatrix<f64>,
    /// Right-hand sides.
    pub b: Vec<f64>,
    /// The cones of `A`'s rows, in order.
    pub cone_spec: Vec<SupportedConeT<f64>>,
}

/// The QP of `t` over the box `lb ≤ x ≤ ub`, with `cone_b` the cone blocks' right-hand sides
/// ([`super::perspective::cone_rhs`]) and `fix_width` the width below which a column counts as
/// fixed (at the middle of its interval).
pub(crate) fn reduce(t: &Template, lb: &[f64], ub: &[f64], cone_b: &[f64], fix_width: f64) -> ReducedQp {
    let n = t.n;
    let mut fixed = vec![f64::NAN; n];
    let mut pos = vec![usize::MAX; n];
    let mut cols = Vec::new();
    for j in 0..n {
        let (l, u) = (lb[j], ub[j]);
        if l.is_finite() && u.is_finite() && u - l <= fix_width * l.abs().max(u.abs()).max(1.0) {
            fixed[j] = 0.5 * (l + u);
        } else {
            pos[j] = cols.len();
            cols.push(j);
        }
    }
    let m_free = cols.len();

    // sides: equalities with an open column; inequalities the box can reach
    let mut sides = Vec::new();
    let mut side_b = Vec::new();
    let mut n_eq = 0usize;
    for (k, s) in t.sides.iter().enumerate() {
        let coeffs = &t.side_coeffs[k];
        let rhs = s.sign * s.rhs;
        let mut shift = 0.0;
        let mut open = false;
        let (mut hi, mut size) = (0.0f64, 0.0f64);
        for &(j, a) in coeffs {
            if pos[j] == usize::MAX {
                shift += a * fixed[j];
            } else {
                open = true;
            }
            let (at_l, at_u) = (a * lb[j], a * ub[j]);
            hi += at_l.max(at_u);
            size += at_l.abs().max(at_u.abs());
        }
        let keep = if s.eq {
            open
        } else if !size.is_finite() {
            !(hi.is_finite() && hi <= rhs)
        } else {
            hi > rhs + ROUNDING * rhs.abs().max(size).max(1.0)
        };
        if keep {
            sides.push(k);
            side_b.push(rhs - shift);
            n_eq += usize::from(s.eq);
        }
    }

    // cone blocks with an open column
    let mut cones = Vec::new();
    let mut cone_rows_b = Vec::new();
    for k in 0..t.cone_rows.len() / 3 {
        let rows = &t.cone_rows[3 * k..3 * k + 3];
        if !rows.iter().any(|r| r.iter().any(|&(j, _)| pos[j] != usize::MAX)) {
            continue;
        }
        cones.push(k);
        for (i, r) in rows.iter().enumerate() {
            let shift: f64 = r.iter().filter(|&&(j, _)| pos[j] == usize::MAX).map(|&(j, a)| a * fixed[j]).sum();
            cone_rows_b.push(cone_b[3 * k + i] - shift);
        }
    }

    // bound rows of the open columns: upper then lower, column by column
    let mut bound_b = Vec::new();
    let mut bound_rows: Vec<(usize, f64)> = Vec::new(); // (QP column, coefficient)
    for (c, &j) in cols.iter().enumerate() {
        if ub[j].is_finite() {
            bound_rows.push((c, 1.0));
            bound_b.push(ub[j]);
        }
        if lb[j].is_finite() {
            bound_rows.push((c, -1.0));
            bound_b.push(-lb[j]);
        }
    }

    // A column by column: side rows, bound rows, cone rows
    let n_sides = sides.len();
    let bound_start = n_sides;
    let cone_start = bound_start + bound_rows.len();
    let mut m = cone_start + 3 * cones.len();
    let mut col_entries: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m_free];
    for (r, &k) in sides.iter().enumerate() {
        for &(j, a) in &t.side_coeffs[k] {
            if pos[j] != usize::MAX {
                col_entries[pos[j]].push((r, a));
            }
        }
    }
    for (r, &(c, v)) in bound_rows.iter().enumerate() {
        col_entries[c].push((bound_start + r, v));
    }
    for (ci, &k) in cones.iter().enumerate() {
        for i in 0..3 {
            for &(j, a) in &t.cone_rows[3 * k + i] {
                if pos[j] != usize::MAX {
                    col_entries[pos[j]].push((cone_start + 3 * ci + i, a));
                }
            }
        }
    }
    let mut b: Vec<f64> = side_b;
    b.extend(bound_b);
    b.extend(cone_rows_b);
    let dummy = m == 0;
    if dummy {
        m = 1;
        b = vec![1.0];
    }
    let mut colptr = Vec::with_capacity(m_free + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for entries in &mut col_entries {
        entries.sort_by_key(|e| e.0);
        for &(r, v) in entries.iter() {
            rowval.push(r);
            nzval.push(v);
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(m, m_free, colptr, rowval, nzval);

    // P over the open columns, q with the fixed columns' coupling
    let mut q: Vec<f64> = cols.iter().map(|&j| t.q[j]).collect();
    let mut pcolptr = vec![0usize; m_free + 1];
    let mut prow = Vec::new();
    let mut pval = Vec::new();
    for &(i, j, h) in &t.hess {
        match (pos[i] != usize::MAX, pos[j] != usize::MAX) {
            (true, true) => {
                pcolptr[pos[j] + 1] += 1;
                prow.push(pos[i]);
                pval.push(h);
            }
            (true, false) => q[pos[i]] += h * fixed[j],
            (false, true) => q[pos[j]] += h * fixed[i],
            (false, false) => {}
        }
    }
    // `hess` is sorted by column, so the kept entries are already in column order
    for c in 0..m_free {
        pcolptr[c + 1] += pcolptr[c];
    }
    let p = CscMatrix::new(m_free, m_free, pcolptr, prow, pval);

    let mut cone_spec = Vec::new();
    if n_eq > 0 {
        cone_spec.push(SupportedConeT::ZeroConeT(n_eq));
    }
    let n_nonneg = m - n_eq - 3 * cones.len();
    if n_nonneg > 0 {
        cone_spec.push(SupportedConeT::NonnegativeConeT(n_nonneg));
    }
    cone_spec.extend(cones.iter().map(|_| SupportedConeT::SecondOrderConeT(3)));
    ReducedQp { cols, fixed, sides, cones, p, q, a, b, cone_spec }
}

impl ReducedQp {
    /// The model point of a QP point (`ray`: a direction, zero in the fixed columns).
    pub fn model_point(&self, x: &[f64], ray: bool) -> Vec<f64> {
        let mut out: Vec<f64> = self.fixed.iter().map(|&v| if ray || v.is_nan() { 0.0 } else { v }).collect();
        for (c, &j) in self.cols.iter().enumerate() {
            out[j] = x.get(c).copied().unwrap_or(0.0);
        }
        out
    }

    /// The multipliers of every template side and of every cone row (zero where left out).
    pub fn model_duals(&self, z: &[f64], n_sides: usize, n_cone_rows: usize) -> (Vec<f64>, Vec<f64>) {
        let mut zs = vec![0.0; n_sides];
        for (r, &k) in self.sides.iter().enumerate() {
            zs[k] = z.get(r).copied().unwrap_or(0.0);
        }
        let mut y = vec![0.0; n_cone_rows];
        let cone_start = z.len().saturating_sub(3 * self.cones.len());
        for (ci, &k) in self.cones.iter().enumerate() {
            for i in 0..3 {
                y[3 * k + i] = z.get(cone_start + 3 * ci + i).copied().unwrap_or(0.0);
            }
        }
        (zs, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bnb::problem::{Problem, SparseRow};

    /// `z` binary, `x ∈ [0, 10]`, `y ∈ [−5, 5]`; `x − 10z ≤ 0`, `x + y = 3`, `x + y ≥ −20`;
    /// cost `x² + ½·zx + xy + z + 2x + 3y` (upper-triangle Hessian entries).
    fn fixture() -> Template {
        let row = |coeffs: Vec<(usize, f64)>, lb: f64, ub: f64| SparseRow { coeffs, lb, ub };
        let rows = vec![
            row(vec![(0, -10.0), (1, 1.0)], f64::NEG_INFINITY, 0.0),
            row(vec![(1, 1.0), (2, 1.0)], 3.0, 3.0),
            row(vec![(1, 1.0), (2, 1.0)], -20.0, f64::INFINITY),
        ];
        let mut p = Problem::rows_for_tests(3, &[0], rows, vec![], vec![0.0, 0.0, -5.0], vec![1.0, 10.0, 5.0]);
        p.q = vec![1.0, 2.0, 3.0];
        p.hess = vec![(0, 1, 0.5), (1, 1, 2.0), (1, 2, 1.0)];
        Template::new(&p)
    }

    fn side_rows(t: &Template, red: &ReducedQp) -> Vec<(usize, bool)> {
        red.sides.iter().map(|&k| (t.sides[k].row, t.sides[k].eq)).collect()
    }

    #[test]
    fn a_fixed_column_is_substituted_and_the_sides_it_loosens_are_left_out() {
        let t = fixture();
        // z = 1: x − 10z ≤ 0 becomes x ≤ 10, which the box already says; x + y ≥ −20 always holds
        let red = reduce(&t, &[1.0, 0.0, -5.0], &[1.0, 10.0, 5.0], &[], 0.0);
        assert_eq!(red.cols, vec![1, 2]);
        assert_eq!(red.fixed[0], 1.0);
        assert!(red.fixed[1].is_nan() && red.fixed[2].is_nan());
        assert_eq!(side_rows(&t, &red), vec![(1, true)]);
        // the z·x coupling moves into x's linear cost; P keeps x² and xy over (x, y)
        assert_eq!(red.q, vec![2.0 + 0.5, 3.0]);
        assert_eq!((red.p.colptr.clone(), red.p.rowval.clone()), (vec![0, 1, 2], vec![0, 0]));
        assert_eq!(red.p.nzval, vec![2.0, 1.0]);
        // rows: the equality, then x ≤ 10, −x ≤ 0, y ≤ 5, −y ≤ 5
        assert_eq!(red.b, vec![3.0, 10.0, 0.0, 5.0, 5.0]);
        assert!(matches!(red.cone_spec[..], [SupportedConeT::ZeroConeT(1), SupportedConeT::NonnegativeConeT(4)]));
    }

    #[test]
    fn a_side_the_box_can_reach_is_kept_with_the_fixed_part_moved_into_its_right_hand_side() {
        let t = fixture();
        // z = 0: x − 10z ≤ 0 becomes x ≤ 0, which binds; y fixed at 2 leaves x + y = 3 as x = 1
        let red = reduce(&t, &[0.0, 0.0, 2.0], &[0.0, 10.0, 2.0], &[], 0.0);
        assert_eq!(red.cols, vec![1]);
        assert_eq!(side_rows(&t, &red), vec![(1, true), (0, false)]);
        // equality first (x = 3 − 2), then x ≤ 0 from the big-M side, then x's bounds
        assert_eq!(red.b, vec![1.0, 0.0, 10.0, 0.0]);
        // y's coupling: x·y moves 1·2 into x's cost; z fixed at 0 adds nothing
        assert_eq!(red.q, vec![2.0 + 2.0]);
        assert!(matches!(red.cone_spec[..], [SupportedConeT::ZeroConeT(1), SupportedConeT::NonnegativeConeT(3)]));
    }

    #[test]
    fn points_and_multipliers_map_back_to_the_model() {
        let t = fixture();
        let red = reduce(&t, &[0.0, 0.0, 2.0], &[0.0, 10.0, 2.0], &[], 0.0);
        assert_eq!(red.model_point(&[0.7], false), vec![0.0, 0.7, 2.0]);
        assert_eq!(red.model_point(&[0.7], true), vec![0.0, 0.7, 0.0]);
        // template sides: the equality (0), x − 10z ≤ 0 (1), x + y ≥ −20 (2)
        let (z, y) = red.model_duals(&[4.0, 5.0, 6.0, 7.0], t.sides.len(), 0);
        assert_eq!(z, vec![4.0, 5.0, 0.0]);
        assert!(y.is_empty());
    }

    #[test]
    fn a_nearly_fixed_column_counts_as_fixed_at_its_middle() {
        let t = fixture();
        let red = reduce(&t, &[1.0, 4.0, -1.0 - 1e-12], &[1.0, 4.0 + 1e-10, -1.0], &[], 1e-9);
        assert!(red.cols.is_empty());
        assert!((red.fixed[1] - (4.0 + 5e-11)).abs() < 1e-15 && (red.fixed[2] + 1.0).abs() < 1e-11);
        // no open column: the equality is left out, and the QP is one dummy row
        assert!(red.sides.is_empty());
        assert_eq!(red.b, vec![1.0]);
    }
}
