//! Row sides that no node relaxation can reach, left out of the node QPs.
//!
//! Every node's QP box lies inside the root's ([`super::evaluate::qp_box`]: the model's bounds
//! on continuous columns, the node's propagated box on integer ones, which branching and
//! propagation only narrow). A side `a·x ≤ b` whose largest activity over the root's QP box is
//! at most `b` therefore holds at every point of every node's QP, and leaving it out keeps every
//! node's feasible set and optimum (a dual bound from fewer rows is a bound of a relaxation, so
//! it would stay valid in any case). What it does change is the optimal point an interior-point
//! solver returns when the optimum is not unique (a central path depends on every row), so the
//! dives and branching see other points and the trees differ (`BnbSettings::drop_redundant_rows`).
//! On the planner's scenes 11–39% of the inequality sides are such sides after the root's
//! propagation, probing and coefficient tightening (the tool pivot 320 of 837; 74 with probing
//! and tightening off), each a KKT row Clarabel would factor at every interior-point iteration. The rows stay in the problem, so candidate points are still
//! checked against every one of them.

use super::problem::Problem;

/// A side counts as redundant when its largest activity exceeds it by at most this, relative to
/// `max(1, |side|, Σ|a_k x_k|)` (the rounding of the activity sum).
const ROUNDING: f64 = 1e-12;

/// Which inequality sides of each row hold over the whole box (equalities are never marked).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct RedundantSides {
    /// `upper[i]`: row `i`'s finite upper side holds over the box.
    pub upper: Vec<bool>,
    /// `lower[i]`: row `i`'s finite lower side holds over the box.
    pub lower: Vec<bool>,
}

impl RedundantSides {
    /// No side left out (every row of `p` kept).
    pub fn none(p: &Problem) -> Self {
        RedundantSides { upper: vec![false; p.rows.len()], lower: vec![false; p.rows.len()] }
    }

    /// The sides of `p`'s rows that hold over the box `lb`/`ub`.
    pub fn over_box(p: &Problem, lb: &[f64], ub: &[f64]) -> Self {
        let mut out = RedundantSides::none(p);
        for (i, row) in p.rows.iter().enumerate() {
            if row.lb == row.ub {
                continue;
            }
            let (mut lo, mut hi, mut size) = (0.0f64, 0.0f64, 0.0f64);
            for &(j, a) in &row.coeffs {
                let (at_lb, at_ub) = (a * lb[j], a * ub[j]);
                lo += at_lb.min(at_ub);
                hi += at_lb.max(at_ub);
                size += at_lb.abs().max(at_ub.abs());
            }
            // an infinite box side makes `hi` (or `lo`) and `size` infinite: such a side is kept
            if !size.is_finite() {
                out.upper[i] = row.ub.is_finite() && hi.is_finite() && hi <= row.ub;
                out.lower[i] = row.lb.is_finite() && lo.is_finite() && lo >= row.lb;
                continue;
            }
            let margin = |side: f64| ROUNDING * side.abs().max(size).max(1.0);
            out.upper[i] = row.ub.is_finite() && hi <= row.ub + margin(row.ub);
            out.lower[i] = row.lb.is_finite() && lo >= row.lb - margin(row.lb);
        }
        out
    }

    /// Number of sides left out.
    pub fn count(&self) -> usize {
        self.upper.iter().chain(&self.lower).filter(|&&r| r).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bnb::problem::SparseRow;
    use crate::bnb::relaxation::{RowSide, Template};

    fn row(coeffs: Vec<(usize, f64)>, lb: f64, ub: f64) -> SparseRow {
        SparseRow { coeffs, lb, ub }
    }

    #[test]
    fn a_side_is_redundant_when_the_box_cannot_reach_it() {
        // x ∈ [0, 2], y ∈ [-1, 1]
        let rows = vec![
            row(vec![(0, 1.0), (1, 1.0)], -1.0, 3.0), // activity in [-1, 3]: both sides hold
            row(vec![(0, 1.0), (1, -2.0)], -1.0, 3.0), // in [-2, 4]: neither
            row(vec![(0, 1.0)], f64::NEG_INFINITY, 2.5), // x ≤ 2.5 holds
            row(vec![(0, 1.0), (1, 1.0)], 0.5, 0.5),  // an equality is never left out
            row(vec![(0, 1.0), (1, 1.0)], -0.5, f64::INFINITY), // x + y ≥ -0.5 is reachable
        ];
        let p = Problem::rows_for_tests(2, &[], rows, vec![], vec![0.0, -1.0], vec![2.0, 1.0]);
        let r = RedundantSides::over_box(&p, &p.lb, &p.ub);
        assert_eq!(r.upper, vec![true, false, true, false, false]);
        assert_eq!(r.lower, vec![true, false, false, false, false]);
        assert_eq!(r.count(), 3);
        assert_eq!(RedundantSides::none(&p).count(), 0);
        // the relaxation's layout leaves exactly those sides out and keeps every other one
        let all = Template::new(&p).sides;
        let kept = Template::leaving_out(&p, &r).sides;
        assert_eq!(kept.len(), all.len() - r.count());
        let marked = |s: &RowSide| if s.sign > 0.0 { r.upper[s.row] } else { r.lower[s.row] };
        let expected: Vec<(usize, f64)> = all.iter().filter(|s| s.eq || !marked(s)).map(|s| (s.row, s.sign)).collect();
        assert_eq!(kept.iter().map(|s| (s.row, s.sign)).collect::<Vec<_>>(), expected);
    }

    #[test]
    fn an_infinite_box_side_keeps_the_sides_it_can_reach() {
        // x ∈ [0, inf), y ∈ [0, 1]: x ≤ 5 may be reached, x ≥ -1 never is; x − y ≥ -1 holds
        // (its lowest activity is finite) while its upper side is reachable
        let rows = vec![row(vec![(0, 1.0)], -1.0, 5.0), row(vec![(0, 1.0), (1, -1.0)], -1.0, 1e9)];
        let p = Problem::rows_for_tests(2, &[], rows, vec![], vec![0.0, 0.0], vec![f64::INFINITY, 1.0]);
        let r = RedundantSides::over_box(&p, &p.lb, &p.ub);
        assert_eq!((r.upper[0], r.lower[0]), (false, true));
        assert_eq!((r.upper[1], r.lower[1]), (false, true));
    }
}
