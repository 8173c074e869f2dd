//! Reduced-cost tightening: narrowing a node's integer columns against the incumbent.
//!
//! A node's bound ([`super::bound::dual_bound`]) is `β = C + Σ_j min(r_j l_j, r_j u_j)` over the
//! node's box, and every feasible point `x` of the box has `f(x) ≥ C + Σ_j r_j x_j`. For one
//! column with `r_j > 0` every other term is at least its minimum, so every feasible point
//! (rows, cones and box) has
//!
//! ```text
//! f(x) ≥ β + r_j (x_j − l_j)        (and β + |r_j| (u_j − x_j) when r_j < 0).
//! ```
//!
//! A point can only improve the incumbent enough to matter when `f(x) < level`, with `level`
//! the pruning level `incumbent − max(abs_gap, rel_gap·|incumbent|)`. So an integer column
//! needs `x_j ≤ l_j + ⌊(level − β)/r_j⌋` (or `x_j ≥ u_j − ⌊(level − β)/|r_j|⌋`): every point cut
//! away has `f ≥ β + r_j·(that step + 1) > level`. This is the reduced-cost fixing of MILP
//! solvers; it holds for the convex QP relaxation because `β` is a Lagrangian bound (the
//! argument needs no optimality of Clarabel's point, only the sign-correct multipliers the bound
//! was computed from).
//!
//! A column whose residual the bound passed over (an infinite needed side and a residual below
//! the bound's tolerance, [`super::bound::RESIDUAL_TOL`]) has `r_j = 0` here and is never
//! narrowed; its small term is already in `β`, as it is in pruning.
//!
//! The parts cut away are not infeasible, only not improving: their smallest bound
//! ([`Tightening::excluded`]) must stay in the search's global bound, exactly like the bound of a
//! node closed by pruning.

use super::problem::Problem;
use super::tree::BoundChange;

/// Relative safety margin added to the room `level − β`, so that rounding in the bound's sums
/// can only make the tightening weaker (it keeps slightly more, never cuts more).
const ROOM_MARGIN: f64 = 1e-9;

/// The bound changes reduced-cost tightening makes on one node.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Tightening {
    /// New bounds, at most one change per column.
    pub changes: Vec<BoundChange>,
    /// A lower bound on every point the changes cut away (`+∞` when nothing is cut).
    pub excluded: f64,
}

impl Default for Tightening {
    /// Nothing cut away: no changes, and `+∞` for the cut part's bound (a derived `0.0` would
    /// cap the search's global bound at zero).
    fn default() -> Self {
        Tightening { changes: Vec::new(), excluded: f64::INFINITY }
    }
}

/// Narrows the open integer columns of the box `lb`/`ub` (in place) given the node's bound
/// `bound`, its reduced costs `r` (zero where the bound did not use the box) and the level a
/// point must stay below to matter. Nothing changes when the bound or the level is not finite.
pub(crate) fn tighten(p: &Problem, r: &[f64], bound: f64, level: f64, lb: &mut [f64], ub: &mut [f64]) -> Tightening {
    let mut out = Tightening::default();
    if !bound.is_finite() || !level.is_finite() || r.len() != p.n {
        return out;
    }
    let room = level - bound + ROOM_MARGIN * level.abs().max(bound.abs()).max(1.0);
    if room < 0.0 {
        // the node itself prunes; the caller closes it
        return out;
    }
    for &j in &p.int_cols {
        let (l, u, rj) = (lb[j], ub[j], r[j]);
        // only the cheap side (the one the bound used) must be finite
        let cheap_side_finite = if rj > 0.0 { l.is_finite() } else { u.is_finite() };
        if !cheap_side_finite || l >= u || rj == 0.0 || !rj.is_finite() {
            continue;
        }
        // the largest step away from the cheap side that can still matter
        let step = (room / rj.abs()).floor();
        if step >= u - l || !step.is_finite() {
            continue;
        }
        let cut_bound = bound + rj.abs() * (step + 1.0);
        let change = if rj > 0.0 {
            ub[j] = l + step;
            BoundChange { col: j, lb: l, ub: l + step }
        } else {
            lb[j] = u - step;
            BoundChange { col: j, lb: u - step, ub: u }
        };
        out.excluded = out.excluded.min(cut_bound);
        out.changes.push(change);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binaries(n: usize) -> Problem {
        Problem::binaries_for_tests(n, vec![], vec![])
    }

    #[test]
    fn a_binary_whose_reduced_cost_exceeds_the_room_is_fixed_at_its_cheap_side() {
        let p = binaries(3);
        let (mut lb, mut ub) = (vec![0.0; 3], vec![1.0; 3]);
        // room = 10 − 7 = 3: r = 4 fixes x0 at 0, r = −5 fixes x1 at 1, r = 2 leaves x2 open
        let t = tighten(&p, &[4.0, -5.0, 2.0], 7.0, 10.0, &mut lb, &mut ub);
        assert_eq!(ub, vec![0.0, 1.0, 1.0]);
        assert_eq!(lb, vec![0.0, 1.0, 0.0]);
        assert_eq!(t.changes.len(), 2);
        // the cut parts are bounded by 7 + 4 and 7 + 5
        assert_eq!(t.excluded, 11.0);
    }

    #[test]
    fn a_general_integer_keeps_the_steps_that_can_still_matter() {
        let mut p = binaries(1);
        p.ub[0] = 10.0;
        let (mut lb, mut ub) = (vec![2.0], vec![10.0]);
        // room 3.5, r = 1: x ≤ 2 + 3 (x = 6 costs at least 7 + 4 > 10.5)
        let t = tighten(&p, &[1.0], 7.0, 10.5, &mut lb, &mut ub);
        assert_eq!((lb[0], ub[0]), (2.0, 5.0));
        assert_eq!(t.excluded, 11.0);
    }

    #[test]
    fn the_default_cuts_nothing_away() {
        assert_eq!(Tightening::default(), Tightening { changes: vec![], excluded: f64::INFINITY });
    }

    #[test]
    fn only_the_cheap_side_needs_to_be_finite() {
        let mut p = binaries(2);
        p.ub[0] = f64::INFINITY;
        p.lb[1] = f64::NEG_INFINITY;
        let (mut lb, mut ub) = (vec![0.0, f64::NEG_INFINITY], vec![f64::INFINITY, 4.0]);
        // room 2.5: x0 ≤ 0 + 2 (r = 1), x1 ≥ 4 − 1 (r = −2); an r of the other sign would need
        // the infinite side, and is left alone
        let t = tighten(&p, &[1.0, -2.0], 0.0, 2.5, &mut lb, &mut ub);
        assert_eq!((lb[0], ub[0]), (0.0, 2.0));
        assert_eq!((lb[1], ub[1]), (3.0, 4.0));
        assert_eq!(t.excluded, 3.0);
        let (mut lb, mut ub) = (vec![0.0, f64::NEG_INFINITY], vec![f64::INFINITY, 4.0]);
        let t = tighten(&p, &[-1.0, 2.0], 0.0, 2.5, &mut lb, &mut ub);
        assert!(t.changes.is_empty());
    }

    #[test]
    fn nothing_changes_without_a_finite_level_or_when_the_node_prunes() {
        let p = binaries(1);
        for (bound, level) in [(0.0, f64::INFINITY), (f64::NEG_INFINITY, 1.0), (5.0, 4.0)] {
            let (mut lb, mut ub) = (vec![0.0], vec![1.0]);
            let t = tighten(&p, &[100.0], bound, level, &mut lb, &mut ub);
            assert!(t.changes.is_empty(), "bound {bound} level {level}");
            assert_eq!((lb[0], ub[0]), (0.0, 1.0));
            assert_eq!(t.excluded, f64::INFINITY);
        }
    }

    #[test]
    fn every_cut_point_is_above_the_level_and_every_kept_step_is_not_excluded() {
        // brute force over small boxes: the kept range is exactly the steps whose linear bound
        // stays at or below the level
        let mut p = binaries(1);
        p.ub[0] = 6.0;
        for r in [-3.0, -1.5, -0.25, 0.25, 1.0, 2.5, 7.0] {
            // levels on and between the steps, and one at the bound itself
            for level in [0.0, 0.9, 1.0, 2.0, 5.0, 7.5, 30.0] {
                let (mut lb, mut ub) = (vec![0.0], vec![6.0]);
                let t = tighten(&p, &[r], 0.0, level, &mut lb, &mut ub);
                for v in 0..=6 {
                    let v = f64::from(v);
                    let linear = if r > 0.0 { r * v } else { -r * (6.0 - v) };
                    let kept = lb[0] <= v && v <= ub[0];
                    if kept {
                        assert!(linear <= level * (1.0 + 1e-9) + 1e-9, "r {r} level {level} kept {v}");
                    } else {
                        assert!(linear > level, "r {r} level {level} cut {v}");
                        assert!(t.excluded <= linear, "r {r} level {level}: excluded {} > {linear}", t.excluded);
                    }
                }
            }
        }
    }
}
