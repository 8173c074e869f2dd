//! Node presolve: bound propagation on a node's box.
//!
//! Two kinds of reasoning, both sound (they never remove a feasible point of the node):
//!
//! - **Exactly-one / at-most-one groups.** A member fixed to 1 fixes every other member to 0;
//!   two members at 1 is infeasible; for an exactly-one group, all members but one at 0 fixes
//!   the last to 1, and all at 0 is infeasible.
//! - **Activity-based tightening on rows** `lb ≤ Σ a_k x_k ≤ ub`. With the row's minimum
//!   activity `L = Σ min(a_k l_k, a_k u_k)` and maximum `U`, each column satisfies
//!   `a_j x_j ≤ ub − (L − min(a_j l_j, a_j u_j))` and `a_j x_j ≥ lb − (U − max(a_j l_j, a_j u_j))`
//!   (with the usual single-infinite-contribution rule). On a big-M row `x ≤ M z` this is what
//!   turns `z = 0` into `x ≤ 0`, and `x > 0` into `z ≥ 1` (rounded up for an integer column).
//!   `L > ub` or `U < lb` beyond the tolerance proves the node infeasible.
//!
//! Integer columns' new bounds are rounded inward (with `1e-6` of slack). A continuous bound
//! derived from a row is loosened by a margin covering the floating-point error of the activity
//! sums, and only accepted when it tightens by more than a relative `1e-6`, so that the
//! propagated box stays a valid outer box of the node's feasible set (the dual bound's box
//! correction relies on that) and propagation terminates. Work is capped per call.

use super::problem::{round_integer_bounds, Problem};
use std::collections::VecDeque;

/// Proof that a node has no feasible point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Infeasible;

#[derive(Clone, Copy, Debug)]
enum Item {
    Row(usize),
    Group(usize),
}

/// Reusable propagation work space (one per worker).
#[derive(Clone, Debug)]
pub(crate) struct Propagator {
    row_queued: Vec<bool>,
    group_queued: Vec<bool>,
    queue: VecDeque<Item>,
    /// Tolerance on row feasibility (scaled by `max(1, |side|)`).
    tol: f64,
    /// Work per call, in row and group entries visited: `20·(nnz + rows) + 1000` of the problem
    /// the work space was made for (counted once here, not at every call).
    budget: usize,
}

/// Integrality slack used when rounding derived bounds of integer columns.
const INT_SLACK: f64 = 1e-6;

impl Propagator {
    /// Work space for `p`, with `tol` the row-feasibility tolerance.
    pub fn new(p: &Problem, tol: f64) -> Self {
        Propagator {
            row_queued: vec![false; p.rows.len()],
            group_queued: vec![false; p.groups.len()],
            queue: VecDeque::new(),
            tol,
            budget: 20 * (p.rows.iter().map(|r| r.coeffs.len()).sum::<usize>() + p.rows.len()) + 1000,
        }
    }

    fn clear(&mut self) {
        for it in self.queue.drain(..) {
            match it {
                Item::Row(i) => self.row_queued[i] = false,
                Item::Group(g) => self.group_queued[g] = false,
            }
        }
    }

    fn touch(&mut self, p: &Problem, j: usize) {
        for &(i, _) in &p.col_rows[j] {
            if !self.row_queued[i] {
                self.row_queued[i] = true;
                self.queue.push_back(Item::Row(i));
            }
        }
        for &g in &p.col_groups[j] {
            if !self.group_queued[g] {
                self.group_queued[g] = true;
                self.queue.push_back(Item::Group(g));
            }
        }
    }

    /// Propagates on the box `lb ≤ x ≤ ub` in place. `seeds` are the columns whose bounds
    /// changed since the box was last propagated (`None`: everything). Returns the number of
    /// bound changes made, or [`Infeasible`].
    pub fn run(
        &mut self,
        p: &Problem,
        lb: &mut [f64],
        ub: &mut [f64],
        seeds: Option<&[usize]>,
    ) -> Result<usize, Infeasible> {
        self.clear();
        match seeds {
            None => {
                for i in 0..p.rows.len() {
                    self.row_queued[i] = true;
                    self.queue.push_back(Item::Row(i));
                }
                for g in 0..p.groups.len() {
                    self.group_queued[g] = true;
                    self.queue.push_back(Item::Group(g));
                }
            }
            Some(cols) => {
                for &j in cols {
                    self.touch(p, j);
                }
            }
        }
        debug_assert_eq!(self.row_queued.len(), p.rows.len(), "a work space is for the problem it was made for");
        let mut budget = self.budget;
        let mut changes = 0usize;
        let mut changed: Vec<usize> = Vec::new();
        while let Some(item) = self.queue.pop_front() {
            let cost = match item {
                Item::Row(i) => {
                    self.row_queued[i] = false;
                    changed.clear();
                    self.propagate_row(p, i, lb, ub, &mut changed)?;
                    p.rows[i].coeffs.len() + 1
                }
                Item::Group(g) => {
                    self.group_queued[g] = false;
                    changed.clear();
                    propagate_group(p, g, lb, ub, &mut changed)?;
                    p.groups[g].cols.len() + 1
                }
            };
            changes += changed.len();
            for &j in &changed {
                self.touch(p, j);
            }
            if cost >= budget {
                break;
            }
            budget -= cost;
        }
        self.clear();
        Ok(changes)
    }

    fn propagate_row(
        &mut self,
        p: &Problem,
        i: usize,
        lb: &mut [f64],
        ub: &mut [f64],
        changed: &mut Vec<usize>,
    ) -> Result<(), Infeasible> {
        let r = &p.rows[i];
        // minimum / maximum activity, their finite parts and infinite contributions
        let (mut min_fin, mut max_fin) = (0.0f64, 0.0f64);
        let (mut min_inf, mut max_inf) = (0usize, 0usize);
        let (mut min_inf_col, mut max_inf_col) = (usize::MAX, usize::MAX);
        let mut scale = 0.0f64;
        for &(j, a) in &r.coeffs {
            let (lo, hi) = if a > 0.0 { (a * lb[j], a * ub[j]) } else { (a * ub[j], a * lb[j]) };
            if lo.is_finite() {
                min_fin += lo;
                scale += lo.abs();
            } else {
                min_inf += 1;
                min_inf_col = j;
            }
            if hi.is_finite() {
                max_fin += hi;
                scale += hi.abs();
            } else {
                max_inf += 1;
                max_inf_col = j;
            }
        }
        let rhs_mag = [r.lb, r.ub].iter().filter(|v| v.is_finite()).fold(0.0f64, |m, v| m.max(v.abs()));
        let tol_ub = self.tol * r.ub.abs().max(1.0) + 1e-12 * scale;
        let tol_lb = self.tol * r.lb.abs().max(1.0) + 1e-12 * scale;
        if min_inf == 0 && r.ub.is_finite() && min_fin > r.ub + tol_ub {
            return Err(Infeasible);
        }
        if max_inf == 0 && r.lb.is_finite() && max_fin < r.lb - tol_lb {
            return Err(Infeasible);
        }
        let can_ub = r.ub.is_finite() && min_inf <= 1;
        let can_lb = r.lb.is_finite() && max_inf <= 1;
        if !can_ub && !can_lb {
            return Ok(());
        }
        for &(j, a) in &r.coeffs {
            let (lo, hi) = if a > 0.0 { (a * lb[j], a * ub[j]) } else { (a * ub[j], a * lb[j]) };
            // a_j x_j ≤ ub − (rest of the minimum activity)
            let mut new_hi_ax = f64::INFINITY; // bound on a_j x_j from above
            if can_ub {
                let rest = if min_inf == 0 {
                    Some(min_fin - lo)
                } else if min_inf_col == j {
                    Some(min_fin)
                } else {
                    None
                };
                if let Some(rest) = rest {
                    new_hi_ax = r.ub - rest;
                }
            }
            let mut new_lo_ax = f64::NEG_INFINITY;
            if can_lb {
                let rest = if max_inf == 0 {
                    Some(max_fin - hi)
                } else if max_inf_col == j {
                    Some(max_fin)
                } else {
                    None
                };
                if let Some(rest) = rest {
                    new_lo_ax = r.lb - rest;
                }
            }
            // to bounds on x_j
            let (cand_lb, cand_ub) =
                if a > 0.0 { (new_lo_ax / a, new_hi_ax / a) } else { (new_hi_ax / a, new_lo_ax / a) };
            let margin_abs = 1e-12 * (scale + rhs_mag) / a.abs();
            self.tighten(p, j, cand_lb, cand_ub, margin_abs, lb, ub, changed)?;
        }
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn tighten(
        &mut self,
        p: &Problem,
        j: usize,
        cand_lb: f64,
        cand_ub: f64,
        margin_abs: f64,
        lb: &mut [f64],
        ub: &mut [f64],
        changed: &mut Vec<usize>,
    ) -> Result<(), Infeasible> {
        let mut new_lb = lb[j];
        let mut new_ub = ub[j];
        if p.integer[j] {
            let (l, u) = round_integer_bounds(
                if cand_lb.is_finite() { cand_lb - margin_abs } else { f64::NEG_INFINITY },
                if cand_ub.is_finite() { cand_ub + margin_abs } else { f64::INFINITY },
                INT_SLACK,
            );
            if l > new_lb && l.abs() < 1e15 {
                new_lb = l;
            }
            if u < new_ub && u.abs() < 1e15 {
                new_ub = u;
            }
            if new_lb > new_ub {
                return Err(Infeasible);
            }
        } else {
            if cand_lb.is_finite() && cand_lb.abs() < 1e15 {
                let v = cand_lb - margin_abs - 1e-9 * cand_lb.abs().max(1.0);
                let step = 1e-6 * lb[j].abs().max(1.0);
                if !lb[j].is_finite() || v > lb[j] + step {
                    new_lb = v;
                }
            }
            if cand_ub.is_finite() && cand_ub.abs() < 1e15 {
                let v = cand_ub + margin_abs + 1e-9 * cand_ub.abs().max(1.0);
                let step = 1e-6 * ub[j].abs().max(1.0);
                if !ub[j].is_finite() || v < ub[j] - step {
                    new_ub = v;
                }
            }
            if new_lb > new_ub {
                let tol = self.tol * new_lb.abs().max(new_ub.abs()).max(1.0);
                if new_lb > new_ub + tol {
                    return Err(Infeasible);
                }
                // crossed within tolerance: keep the box non-empty without excluding the point
                let lo = new_lb.min(new_ub);
                let hi = new_lb.max(new_ub);
                new_lb = lo.max(lb[j]);
                new_ub = hi.min(ub[j]);
                if new_lb > new_ub {
                    new_lb = lb[j];
                    new_ub = ub[j];
                }
            }
        }
        if new_lb != lb[j] || new_ub != ub[j] {
            lb[j] = new_lb;
            ub[j] = new_ub;
            changed.push(j);
        }
        Ok(())
    }
}

fn propagate_group(
    p: &Problem,
    g: usize,
    lb: &mut [f64],
    ub: &mut [f64],
    changed: &mut Vec<usize>,
) -> Result<(), Infeasible> {
    let s = &p.groups[g];
    let mut ones = 0usize;
    let mut one_col = usize::MAX;
    let mut open = 0usize;
    let mut open_col = usize::MAX;
    for &j in &s.cols {
        if lb[j] >= 0.5 {
            ones += 1;
            one_col = j;
        }
        if ub[j] >= 0.5 {
            open += 1;
            open_col = j;
        }
    }
    if ones > 1 {
        return Err(Infeasible);
    }
    if ones == 1 {
        for &j in &s.cols {
            if j != one_col && ub[j] > 0.0 {
                if lb[j] > 0.0 {
                    return Err(Infeasible);
                }
                ub[j] = 0.0;
                changed.push(j);
            }
        }
        return Ok(());
    }
    if s.exactly_one {
        if open == 0 {
            return Err(Infeasible);
        }
        if open == 1 && lb[open_col] < 1.0 {
            lb[open_col] = 1.0;
            changed.push(open_col);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bnb::problem::{Sos, SparseRow};

    fn problem(n: usize, int: &[usize], rows: Vec<SparseRow>, groups: Vec<Sos>, lb: Vec<f64>, ub: Vec<f64>) -> Problem {
        Problem::rows_for_tests(n, int, rows, groups, lb, ub)
    }

    #[test]
    fn big_m_row_follows_its_binary() {
        // x - 10 z <= 0, x in [0, 10], z binary
        let rows = vec![SparseRow { coeffs: vec![(0, 1.0), (1, -10.0)], lb: f64::NEG_INFINITY, ub: 0.0 }];
        let p = problem(2, &[1], rows, vec![], vec![0.0, 0.0], vec![10.0, 1.0]);
        let mut prop = Propagator::new(&p, 1e-7);
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        ub[1] = 0.0;
        prop.run(&p, &mut lb, &mut ub, Some(&[1])).unwrap();
        assert!(ub[0] < 1e-8, "{ub:?}");
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        lb[0] = 0.5;
        prop.run(&p, &mut lb, &mut ub, Some(&[0])).unwrap();
        assert_eq!(lb[1], 1.0);
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        lb[0] = 0.5;
        ub[1] = 0.0;
        assert_eq!(prop.run(&p, &mut lb, &mut ub, None), Err(Infeasible));
    }

    #[test]
    fn exactly_one_groups_propagate_both_ways() {
        let rows = vec![SparseRow { coeffs: vec![(0, 1.0), (1, 1.0), (2, 1.0)], lb: 1.0, ub: 1.0 }];
        let groups = vec![Sos { cols: vec![0, 1, 2], exactly_one: true }];
        let p = problem(3, &[0, 1, 2], rows, groups, vec![0.0; 3], vec![1.0; 3]);
        let mut prop = Propagator::new(&p, 1e-7);
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        lb[1] = 1.0;
        prop.run(&p, &mut lb, &mut ub, Some(&[1])).unwrap();
        assert_eq!((ub[0], ub[2]), (0.0, 0.0));
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        ub[0] = 0.0;
        ub[2] = 0.0;
        prop.run(&p, &mut lb, &mut ub, Some(&[0, 2])).unwrap();
        assert_eq!(lb[1], 1.0);
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        ub.iter_mut().for_each(|u| *u = 0.0);
        assert_eq!(prop.run(&p, &mut lb, &mut ub, Some(&[0, 1, 2])), Err(Infeasible));
    }

    #[test]
    fn infinite_bounds_tighten_from_one_contribution() {
        // x + y <= 4, x >= 1 (x unbounded above), y in [0, inf): x <= 4, y <= 3
        let rows = vec![SparseRow { coeffs: vec![(0, 1.0), (1, 1.0)], lb: f64::NEG_INFINITY, ub: 4.0 }];
        let p = problem(2, &[], rows, vec![], vec![1.0, 0.0], vec![f64::INFINITY, f64::INFINITY]);
        let mut prop = Propagator::new(&p, 1e-7);
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        prop.run(&p, &mut lb, &mut ub, None).unwrap();
        assert!((ub[0] - 4.0).abs() < 1e-6 && ub[0] >= 4.0, "{ub:?}");
        assert!((ub[1] - 3.0).abs() < 1e-6 && ub[1] >= 3.0, "{ub:?}");
    }
}
