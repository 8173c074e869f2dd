//! Coefficient tightening at the root: a binary's coefficient in a one-sided row is shrunk
//! until the row is just redundant at the binary's slack value, over the root box.
//!
//! Take a row `Σ_{k≠z} a_k x_k + a_z z ≤ b` (a `≥` row is the same with every sign flipped)
//! with `z` binary and `R` the largest value the rest `Σ_{k≠z} a_k x_k` takes over the box.
//!
//! - `a_z > 0`: the row binds at `z = 1` (`rest ≤ b − a_z`) and, when `R < b`, is slack at
//!   `z = 0`. With `d = b − R`, the row `rest + (a_z − d) z ≤ b − d` reads the same at `z = 1`,
//!   `rest ≤ R` (still redundant) at `z = 0`, and cuts more of the box between.
//! - `a_z < 0`: the row binds at `z = 0` (`rest ≤ b`) and, when `R < b − a_z`, is slack at
//!   `z = 1`. With `d = b − a_z − R`, the row `rest + (a_z + d) z ≤ b` reads the same at
//!   `z = 0` and `rest ≤ R` at `z = 1`.
//!
//! On a big-M row `x − M z ≤ 0` whose `x` the root box bounds by `U < M` this is `x − U z ≤ 0`:
//! the M the model derived from its declared bounds becomes the one root propagation and probing
//! proved. Every point of the box with `z ∈ {0, 1}` satisfies the new row exactly when it
//! satisfies the old one, and every feasible point lies in the root box (propagation and probing
//! remove none), so the problem keeps its feasible points and optimum; its relaxation, and the
//! propagation of every node, get tighter. `d` is shrunk by a margin for the rounding error of
//! `R`, so the new row never cuts a feasible point. Rows with two finite sides are left as they
//! are (tightening one side would loosen the other's row), and so is a coefficient that would
//! shrink to under [`MIN_KEPT`] of itself (a row that nearly holds at both values).

use super::problem::Problem;

/// A coefficient is changed only when it shrinks by more than this, relative to
/// `max(1, |a_z|)`.
const MIN_CHANGE: f64 = 1e-6;

/// Relative margin kept off `d` for the rounding error of the activity sum.
const SUM_MARGIN: f64 = 1e-9;

/// A coefficient is not shrunk below this fraction of itself. A row that nearly holds at both
/// values of its binary would get a coefficient at the scale of the rounding margin (1e-9 on the
/// planner's scenes, from rows whose other terms are at most their side over the box), which the
/// interior-point solver handles badly (leaf relaxations of the 2-finger triangle with a small
/// cost failed without a point), for no gain: such a row is nearly redundant anyway.
const MIN_KEPT: f64 = 1e-6;

/// What coefficient tightening did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct TighteningStats {
    /// Coefficients changed.
    pub coefficients: usize,
    /// Rows with at least one changed coefficient.
    pub rows: usize,
}

/// Tightens the binary coefficients of the one-sided rows of `p` over the root box `lb`/`ub`
/// (already propagated, and probed when probing is on), in place (rows and column view).
pub(crate) fn tighten(p: &mut Problem, lb: &[f64], ub: &[f64]) -> TighteningStats {
    let mut stats = TighteningStats::default();
    let binary_open = |j: usize| p.integer[j] && lb[j] == 0.0 && ub[j] == 1.0;
    let open: Vec<bool> = (0..p.n).map(binary_open).collect();
    for (i, row) in p.rows.iter_mut().enumerate() {
        // `sign · Σ a_k x_k ≤ b`
        let (sign, mut b) = match (row.lb.is_finite(), row.ub.is_finite()) {
            (false, true) => (1.0, row.ub),
            (true, false) => (-1.0, -row.lb),
            _ => continue,
        };
        if !row.coeffs.iter().any(|&(j, _)| open[j]) {
            continue;
        }
        // the largest activity of the signed row over the box, and the size of its terms
        let mut max_act = 0.0;
        let mut scale = b.abs();
        for &(j, a) in &row.coeffs {
            let c = sign * a;
            let hi = if c > 0.0 { c * ub[j] } else { c * lb[j] };
            max_act += hi;
            scale += hi.abs();
        }
        if !max_act.is_finite() {
            continue;
        }
        let mut changed = false;
        for k in 0..row.coeffs.len() {
            let (j, a) = row.coeffs[k];
            if !open[j] {
                continue;
            }
            let c = sign * a;
            let margin = SUM_MARGIN * scale.max(1.0);
            // `rest` is the largest activity without z; `slack` the row's slack at z's free value
            let (rest, slack) = if c > 0.0 {
                let rest = max_act - c;
                (rest, b - rest)
            } else {
                (max_act, b - c - max_act)
            };
            // `slack ≥ |c|`: the row holds at both values (up to rounding), nothing to tighten
            // towards; a coefficient shrunk to under MIN_KEPT of itself is left as it is
            let d = slack - margin;
            if d <= MIN_CHANGE * c.abs().max(1.0) || slack >= c.abs() - margin || c.abs() - d < MIN_KEPT * c.abs() {
                continue;
            }
            let new_c = if c > 0.0 {
                b -= d;
                c - d
            } else {
                c + d
            };
            max_act = rest + new_c.max(0.0);
            row.coeffs[k].1 = sign * new_c;
            stats.coefficients += 1;
            changed = true;
        }
        if changed {
            stats.rows += 1;
            if sign > 0.0 {
                row.ub = b;
            } else {
                row.lb = -b;
            }
            for &(j, a) in &row.coeffs {
                if let Some(e) = p.col_rows[j].iter_mut().find(|e| e.0 == i) {
                    e.1 = a;
                }
            }
        }
    }
    stats
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bnb::problem::{Problem, SparseRow};

    fn row(coeffs: Vec<(usize, f64)>, lb: f64, ub: f64) -> SparseRow {
        SparseRow { coeffs, lb, ub }
    }

    fn coeffs(p: &Problem, i: usize) -> Vec<f64> {
        p.rows[i].coeffs.iter().map(|e| e.1).collect()
    }

    const INF: f64 = f64::INFINITY;

    /// Column 0 continuous in `[lo, hi]`, column 1 binary, and the one row `coeffs` over them.
    fn one_row(coeffs: Vec<(usize, f64)>, row_lb: f64, row_ub: f64, lo: f64, hi: f64) -> Problem {
        Problem::rows_for_tests(2, &[1], vec![row(coeffs, row_lb, row_ub)], vec![], vec![lo, 0.0], vec![hi, 1.0])
    }

    #[test]
    fn a_big_m_row_takes_the_bound_of_the_box() {
        // x ∈ [0, 3], z (column 1) binary: x − 10z ≤ 0 becomes x − 3z ≤ 0
        let mut p = one_row(vec![(0, 1.0), (1, -10.0)], -INF, 0.0, 0.0, 3.0);
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        let st = tighten(&mut p, &lb, &ub);
        assert_eq!(st, TighteningStats { coefficients: 1, rows: 1 });
        let c = coeffs(&p, 0);
        assert!((c[1] + 3.0).abs() < 1e-6, "{c:?}");
        assert_eq!(p.rows[0].ub, 0.0);
        assert!((p.col_rows[1][0].1 + 3.0).abs() < 1e-6, "the column view follows");
    }

    #[test]
    fn a_positive_coefficient_moves_the_side_with_it() {
        // x ∈ [0, 4], z binary: x + 10z ≤ 12 (slack at z = 0 by 8) becomes x + 2z ≤ 4
        let mut p = one_row(vec![(0, 1.0), (1, 10.0)], -INF, 12.0, 0.0, 4.0);
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        tighten(&mut p, &lb, &ub);
        let c = coeffs(&p, 0);
        assert!((c[1] - 2.0).abs() < 1e-6 && (p.rows[0].ub - 4.0).abs() < 1e-6, "{c:?} ≤ {}", p.rows[0].ub);
    }

    #[test]
    fn a_greater_equal_row_is_tightened_with_its_signs_flipped() {
        // x ∈ [0, 3], z binary: x + 10z ≥ 5 is −x − 10z ≤ −5, slack at z = 1 by 5 (−x ≤ 5
        // against −x ≤ 0): the coefficient becomes 5, x + 5z ≥ 5
        let mut p = one_row(vec![(0, 1.0), (1, 10.0)], 5.0, INF, 0.0, 3.0);
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        tighten(&mut p, &lb, &ub);
        let c = coeffs(&p, 0);
        assert!((c[1] - 5.0).abs() < 1e-6 && p.rows[0].lb == 5.0, "{c:?} ≥ {}", p.rows[0].lb);
    }

    #[test]
    fn ranged_rows_redundant_rows_and_fixed_binaries_are_left() {
        let rows = vec![
            row(vec![(0, 1.0), (1, -10.0)], -1.0, 0.0),  // ranged
            row(vec![(0, 1.0), (1, -10.0)], -INF, 20.0), // redundant at both values
            row(vec![(0, 1.0), (2, -10.0)], -INF, 0.0),  // column 2 fixed at 1
        ];
        let mut p = Problem::rows_for_tests(3, &[1, 2], rows, vec![], vec![0.0, 0.0, 1.0], vec![3.0, 1.0, 1.0]);
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        assert_eq!(tighten(&mut p, &lb, &ub), TighteningStats::default());
    }

    #[test]
    fn a_row_that_holds_at_both_values_up_to_rounding_is_left() {
        // x ∈ [−1, 0]: x − z ≤ 0 holds at z = 0 with no slack to spare; shrinking would leave a
        // coefficient of the rounding margin's size (about 1e-9), which the QP solver handles
        // badly, for a row that is redundant anyway
        let mut p = one_row(vec![(0, 1.0), (1, -1.0)], -INF, 0.0, -1.0, 0.0);
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        assert_eq!(tighten(&mut p, &lb, &ub), TighteningStats::default());
        assert_eq!(coeffs(&p, 0), vec![1.0, -1.0]);
        // x ∈ [−1, 1e-8]: the row binds at z = 0 by 1e-8 only; the coefficient would shrink to
        // about 1e-8 of itself, under MIN_KEPT
        let mut p = one_row(vec![(0, 1.0), (1, -1.0)], -INF, 0.0, -1.0, 1e-8);
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        assert_eq!(tighten(&mut p, &lb, &ub), TighteningStats::default());
        // x ∈ [−1, 0.01]: shrunk to about 0.01
        let mut p = one_row(vec![(0, 1.0), (1, -1.0)], -INF, 0.0, -1.0, 0.01);
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        assert_eq!(tighten(&mut p, &lb, &ub).coefficients, 1);
        assert!((coeffs(&p, 0)[1] + 0.01).abs() < 1e-8, "{:?}", coeffs(&p, 0));
    }

    /// Every 0/1 point of the box, with the continuous column on a fine grid, satisfies the
    /// tightened rows exactly when it satisfies the original ones.
    #[test]
    fn integer_points_of_the_box_keep_their_feasibility() {
        let rows = vec![
            row(vec![(0, 1.0), (1, -7.0), (2, 4.0)], -INF, 2.0),
            row(vec![(0, -2.0), (1, 9.0), (2, -6.0)], -INF, 1.0),
            row(vec![(0, 1.5), (1, 5.0), (2, 5.0)], 3.0, INF),
        ];
        let p0 = Problem::rows_for_tests(3, &[1, 2], rows, vec![], vec![-1.0, 0.0, 0.0], vec![2.5, 1.0, 1.0]);
        let mut p = p0.clone();
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        let st = tighten(&mut p, &lb, &ub);
        assert!(st.coefficients >= 2, "{st:?}");
        let holds = |q: &Problem, x: &[f64]| {
            q.rows.iter().all(|r| {
                let a: f64 = r.coeffs.iter().map(|&(j, c)| c * x[j]).sum();
                a >= r.lb - 1e-9 && a <= r.ub + 1e-9
            })
        };
        for z1 in [0.0, 1.0] {
            for z2 in [0.0, 1.0] {
                for s in 0..=350 {
                    let x = [-1.0 + s as f64 * 0.01, z1, z2];
                    assert_eq!(holds(&p0, &x), holds(&p, &x), "at {x:?}");
                }
            }
        }
    }
}
