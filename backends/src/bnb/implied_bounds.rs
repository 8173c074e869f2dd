//! Implied-bound cuts from root probing, separated at the root.
//!
//! When both values of an open binary `z` survive probing, each continuous column `x` lies in
//! `[l0, u0]` (z's propagated box at 0) or in `[l1, u1]` (at 1), so every feasible point
//! satisfies
//!
//! ```text
//! x ≤ u0 + (u1 − u0)·z        x ≥ l0 + (l1 − l0)·z
//! ```
//!
//! Probing keeps only the union `[min(l0, l1), max(u0, u1)]`; these rows also say which end
//! goes with which value, which a relaxation with `z` fractional otherwise loses. There are
//! thousands on the planner's scenes (3389–4294, against 823–1219 model rows), and all of them
//! together slow the relaxations and destabilise some (BENCHMARKS.md). They are therefore
//! *separated* in the root's cut loop (`root_cuts.rs`): the root relaxation is solved, the
//! candidates it violates are added (the most violated first, at most [`CUTS_PER_ROUND`]), and
//! this repeats. Each cut holds at every feasible point, so the optimum is unchanged.

use super::problem::{Problem, SparseRow};
use std::collections::BTreeMap;

/// Most cuts added per round.
pub(crate) const CUTS_PER_ROUND: usize = 200;

/// A candidate is kept only when its two ends differ by more than this, relative to
/// `max(1, |l0|, |l1|)` (resp. the upper ends): a smaller change is a coefficient the
/// interior-point solver handles badly for nothing.
const MIN_SPREAD: f64 = 1e-3;

/// A cut counts as violated when the relaxation point breaks it by more than this, relative to
/// `max(1, |side|)`.
const MIN_VIOLATION: f64 = 1e-6;

/// One candidate: column `column` is at most (`upper`) or at least `at_zero` when `binary` is 0
/// and `at_one` when it is 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ImpliedBound {
    pub binary: usize,
    pub column: usize,
    pub upper: bool,
    pub at_zero: f64,
    pub at_one: f64,
}

impl ImpliedBound {
    /// The cut as a row: `x − (at_one − at_zero)·z ≤ at_zero` (or `≥`).
    fn row(&self) -> SparseRow {
        let coeffs = vec![(self.column, 1.0), (self.binary, self.at_zero - self.at_one)];
        if self.upper {
            SparseRow { coeffs, lb: f64::NEG_INFINITY, ub: self.at_zero }
        } else {
            SparseRow { coeffs, lb: self.at_zero, ub: f64::INFINITY }
        }
    }

    /// By how much the point `x` breaks the cut, relative to `max(1, |side|)` (≤ 0: it holds).
    fn violation(&self, x: &[f64]) -> f64 {
        let act = x[self.column] + (self.at_zero - self.at_one) * x[self.binary];
        let by = if self.upper { act - self.at_zero } else { self.at_zero - act };
        by / self.at_zero.abs().max(1.0)
    }
}

/// The candidates probing found, the latest boxes of each binary replacing earlier ones.
#[derive(Debug, Default)]
pub(crate) struct Candidates {
    found: BTreeMap<(usize, usize, bool), (f64, f64)>,
}

impl Candidates {
    /// Records the candidates of binary `z` from its two propagated boxes.
    pub fn record(&mut self, p: &Problem, z: usize, zero: (&[f64], &[f64]), one: (&[f64], &[f64])) {
        let spread = |a: f64, b: f64| {
            a.is_finite() && b.is_finite() && (b - a).abs() > MIN_SPREAD * a.abs().max(b.abs()).max(1.0)
        };
        for k in 0..p.n {
            if p.integer[k] {
                continue;
            }
            if spread(zero.1[k], one.1[k]) {
                self.found.insert((z, k, true), (zero.1[k], one.1[k]));
            }
            if spread(zero.0[k], one.0[k]) {
                self.found.insert((z, k, false), (zero.0[k], one.0[k]));
            }
        }
    }

    /// How many there are.
    pub fn len(&self) -> usize {
        self.found.len()
    }

    /// The candidates whose binary is open in the root box `lb`/`ub` (a binary fixed since it was
    /// probed gives no choice to encode), by binary and column.
    pub fn at_open_binaries<'a>(&'a self, lb: &'a [f64], ub: &'a [f64]) -> impl Iterator<Item = ImpliedBound> + 'a {
        self.found
            .iter()
            .map(|(&(binary, column, upper), &(at_zero, at_one))| ImpliedBound {
                binary,
                column,
                upper,
                at_zero,
                at_one,
            })
            .filter(move |c| lb[c.binary] == 0.0 && ub[c.binary] == 1.0)
    }
}

/// The candidates still to separate, at an open binary of the root box.
#[derive(Debug)]
pub(crate) struct Pool {
    cuts: Vec<ImpliedBound>,
    /// Candidates probing found (before the open-binary filter).
    pub candidates: usize,
}

impl Pool {
    /// The candidates of `found` whose binary is open in the root box `lb`/`ub`.
    pub fn new(found: &Candidates, lb: &[f64], ub: &[f64]) -> Self {
        Pool { cuts: found.at_open_binaries(lb, ub).collect(), candidates: found.len() }
    }

    /// Removes and returns, as rows, the candidates the point `x` violates, the most violated
    /// first, at most [`CUTS_PER_ROUND`].
    pub fn take_violated(&mut self, x: &[f64]) -> Vec<SparseRow> {
        let mut violated: Vec<(f64, usize)> = self
            .cuts
            .iter()
            .enumerate()
            .map(|(i, c)| (c.violation(x), i))
            .filter(|&(v, _)| v > MIN_VIOLATION)
            .collect();
        violated.sort_by(|a, b| b.0.total_cmp(&a.0));
        violated.truncate(CUTS_PER_ROUND);
        let mut taken: Vec<usize> = violated.iter().map(|v| v.1).collect();
        taken.sort_unstable_by(|a, b| b.cmp(a));
        taken.into_iter().map(|i| self.cuts.swap_remove(i).row()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_candidate_is_the_row_through_both_ends() {
        // x ≤ 3 at z = 0 and x ≤ 8 at z = 1: x − 5z ≤ 3
        let c = ImpliedBound { binary: 1, column: 0, upper: true, at_zero: 3.0, at_one: 8.0 };
        let r = c.row();
        assert_eq!((r.coeffs.clone(), r.lb, r.ub), (vec![(0, 1.0), (1, -5.0)], f64::NEG_INFINITY, 3.0));
        // x = 8, z = 1 and x = 3, z = 0 are on it; x = 5, z = 0.2 breaks it by 1 (relative to 3)
        assert!(c.violation(&[8.0, 1.0]).abs() < 1e-12 && c.violation(&[3.0, 0.0]).abs() < 1e-12);
        assert!((c.violation(&[5.0, 0.2]) - 1.0 / 3.0).abs() < 1e-12);
        // x ≥ 2 at z = 0 and x ≥ −1 at z = 1: x + 3z ≥ 2
        let c = ImpliedBound { binary: 1, column: 0, upper: false, at_zero: 2.0, at_one: -1.0 };
        let r = c.row();
        assert_eq!((r.coeffs.clone(), r.lb, r.ub), (vec![(0, 1.0), (1, 3.0)], 2.0, f64::INFINITY));
        assert!(c.violation(&[-1.0, 1.0]).abs() < 1e-12 && c.violation(&[0.0, 0.5]) > 0.0);
    }

    #[test]
    fn candidates_need_two_finite_ends_that_differ() {
        // columns 0 and 2 continuous, 1 binary
        let p = Problem::rows_for_tests(3, &[1], vec![], vec![], vec![0.0; 3], vec![10.0, 1.0, 10.0]);
        let mut c = Candidates::default();
        let (l0, u0) = (vec![0.0, 0.0, 0.0], vec![3.0, 0.0, 10.0]);
        let (l1, u1) = (vec![2.0, 1.0, 0.0], vec![8.0, 1.0, f64::INFINITY]);
        c.record(&p, 1, (&l0, &u0), (&l1, &u1));
        // x₀'s both ends (0 → 2 and 3 → 8); x₂'s upper end is infinite at 1, its lower end equal;
        // the binary itself is no candidate
        let v: Vec<ImpliedBound> = c.at_open_binaries(&p.lb, &p.ub).collect();
        assert_eq!(v.len(), 2, "{v:?}");
        assert!(v.iter().all(|b| b.column == 0 && b.binary == 1));
        let mut c = Candidates::default();
        let u1_close = vec![3.0 + 1e-4, 1.0, 10.0];
        c.record(&p, 1, (&l0, &u0), (&l0, &u1_close));
        assert_eq!(c.len(), 0, "a spread under MIN_SPREAD is no candidate");
    }
}
