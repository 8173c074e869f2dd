//! Root probing: every open binary is tried at 0 and at 1, each case propagated
//! ([`super::presolve`]) on its own.
//!
//! - When one value's propagation proves its box infeasible, the binary takes the other value
//!   (with that case's propagated box).
//! - When both fail, the problem is infeasible.
//! - When both hold, every column keeps only the *union* of its two propagated ranges: each
//!   feasible point has the binary at 0 or at 1, so it lies in one of the two boxes. This is how
//!   a bound that holds in both cases, but follows from neither row alone, reaches the root box.
//!   An example is a finger force bounded by one facet's rows when its binary is 1 and by
//!   another's when it is 0.
//!
//! Rounds repeat over the binaries still open, until a round changes nothing or
//! [`MAX_PROBING_ROUNDS`] have run. Each change is checked against the whole box by one full
//! propagation after its round. Like propagation, probing never removes a feasible point of the
//! problem, so the optimum is unchanged. What changes is the root box: it is what node
//! relaxations, their bounds, the perspective cones' ranges and every heuristic's propagation
//! start from. The cost is two seeded propagations per binary and round, and no relaxation.
//!
//! On the planner's scenes it fixes up to 32 binaries at the root (the tool pivot) and makes up
//! to 161 bound changes (the triangle), and the trees shrink: the tool pivot from 71 to 23 nodes,
//! the triangle from 57 to 13 (BENCHMARKS.md, "Root probing").

use super::implied_bounds::Candidates;
use super::presolve::{Infeasible, Propagator};
use super::problem::Problem;
use super::relaxation::Stopper;

/// Largest number of probing rounds.
pub(crate) const MAX_PROBING_ROUNDS: usize = 3;

/// A union bound is taken only when it tightens the box by more than this, relative to
/// `max(1, |bound|)` (the same rule as propagation's, so that rounds stop); any finite bound
/// replaces an infinite one.
const MIN_TIGHTENING: f64 = 1e-6;

/// Work budget of one probing, in column visits (each probe copies and compares the box, about
/// `5n` visits, besides its two propagations, which are capped on their own): probing stops
/// early on models where it would cost more. The planner's scenes take at most about
/// `1.3·10⁶` (358 probes of 530 columns, the 2-finger rotation).
const WORK_BUDGET: usize = 50_000_000;

/// True when `new` tightens the lower bound `old` (see [`MIN_TIGHTENING`]).
fn raises(new: f64, old: f64) -> bool {
    new > old && (old == f64::NEG_INFINITY || new - old > MIN_TIGHTENING * old.abs().max(1.0))
}

/// What probing did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct ProbingStats {
    /// Binaries probed (each at both values), over all rounds.
    pub probes: usize,
    /// Probes whose binary was fixed because one value failed (other columns the surviving
    /// case fixed are not counted).
    pub fixed: usize,
    /// Bound changes to the union of the two cases (a bound narrowed again in a later probe or
    /// round counts again).
    pub tightened: usize,
    /// Rounds run.
    pub rounds: usize,
    /// Probing stopped at its work budget ([`WORK_BUDGET`]) before its rounds were done.
    pub truncated: bool,
    /// Probing stopped at the time limit or the caller's interrupt before its rounds were done.
    pub stopped: bool,
}

/// Probes the open binaries of `p` over the (already propagated) box `lb`/`ub`, narrowing it
/// in place, and records in `implied` (when given) the implied-bound cuts of every binary both
/// of whose values hold. Stops early, keeping what it proved, once `stopper` says so (checked
/// before each binary). `Err` proves the problem infeasible: both values of the binary it
/// names fail propagation, or the narrowed box does.
pub(crate) fn probe(
    p: &Problem,
    prop: &mut Propagator,
    lb: &mut [f64],
    ub: &mut [f64],
    mut implied: Option<&mut Candidates>,
    stopper: &Stopper,
) -> Result<ProbingStats, ProbingInfeasible> {
    let mut stats = ProbingStats::default();
    let (mut l0, mut u0) = (lb.to_vec(), ub.to_vec());
    let (mut l1, mut u1) = (lb.to_vec(), ub.to_vec());
    let mut work = 0usize;
    'rounds: for _ in 0..MAX_PROBING_ROUNDS {
        stats.rounds += 1;
        let mut changed = false;
        for &j in &p.int_cols {
            if !(lb[j] == 0.0 && ub[j] == 1.0) {
                continue;
            }
            work += 5 * p.n;
            let stopped = stopper.is_stopped();
            if stopped || work > WORK_BUDGET {
                stats.stopped = stopped;
                stats.truncated = !stopped;
                if changed {
                    prop.run(p, lb, ub, None).map_err(|Infeasible| ProbingInfeasible { column: None })?;
                }
                break 'rounds;
            }
            stats.probes += 1;
            l0.copy_from_slice(lb);
            u0.copy_from_slice(ub);
            u0[j] = 0.0;
            let zero = prop.run(p, &mut l0, &mut u0, Some(&[j])).is_ok();
            l1.copy_from_slice(lb);
            u1.copy_from_slice(ub);
            l1[j] = 1.0;
            let one = prop.run(p, &mut l1, &mut u1, Some(&[j])).is_ok();
            match (zero, one) {
                (false, false) => return Err(ProbingInfeasible { column: Some(j) }),
                (true, false) => {
                    lb.copy_from_slice(&l0);
                    ub.copy_from_slice(&u0);
                    stats.fixed += 1;
                    changed = true;
                }
                (false, true) => {
                    lb.copy_from_slice(&l1);
                    ub.copy_from_slice(&u1);
                    stats.fixed += 1;
                    changed = true;
                }
                (true, true) => {
                    if let Some(c) = implied.as_deref_mut() {
                        c.record(p, j, (&l0, &u0), (&l1, &u1));
                    }
                    for k in 0..p.n {
                        let (lo, hi) = (l0[k].min(l1[k]), u0[k].max(u1[k]));
                        if raises(lo, lb[k]) {
                            lb[k] = lo;
                            stats.tightened += 1;
                            changed = true;
                        }
                        if raises(-hi, -ub[k]) {
                            ub[k] = hi;
                            stats.tightened += 1;
                            changed = true;
                        }
                    }
                }
            }
        }
        if !changed {
            break;
        }
        prop.run(p, lb, ub, None).map_err(|Infeasible| ProbingInfeasible { column: None })?;
    }
    Ok(stats)
}

/// Probing proved the problem infeasible.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct ProbingInfeasible {
    /// The binary both of whose values fail propagation (`None`: the narrowed box failed the
    /// full propagation after a round).
    pub column: Option<usize>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bnb::problem::{Problem, SparseRow};

    fn row(coeffs: Vec<(usize, f64)>, lb: f64, ub: f64) -> SparseRow {
        SparseRow { coeffs, lb, ub }
    }

    /// `x, y ∈ [0, 10]`, `z` (column 1) binary: `x − 5z ≤ 3` and `y − 5z ≤ 3` (at `z = 0`,
    /// `x, y ≤ 3`), `x + 6z ≤ 10` (at `z = 1`, `x ≤ 4`), and `extra`.
    fn problem(extra: Vec<SparseRow>) -> Problem {
        let inf = f64::INFINITY;
        let mut rows = vec![
            row(vec![(0, 1.0), (1, -5.0)], -inf, 3.0),
            row(vec![(2, 1.0), (1, -5.0)], -inf, 3.0),
            row(vec![(0, 1.0), (1, 6.0)], -inf, 10.0),
        ];
        rows.extend(extra);
        Problem::rows_for_tests(3, &[1], rows, vec![], vec![0.0; 3], vec![10.0, 1.0, 10.0])
    }

    fn propagated(p: &Problem) -> (Propagator, Vec<f64>, Vec<f64>) {
        let mut prop = Propagator::new(p, 1e-9);
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        prop.run(p, &mut lb, &mut ub, None).unwrap();
        (prop, lb, ub)
    }

    #[test]
    fn both_cases_feasible_keep_the_union_of_their_boxes() {
        let p = problem(Vec::new());
        let (mut prop, mut lb, mut ub) = propagated(&p);
        assert!((ub[0] - 8.0).abs() < 1e-6, "propagation alone: the first row at z = 1: {}", ub[0]);
        let stats = probe(&p, &mut prop, &mut lb, &mut ub, None, &Stopper::new(None, None)).unwrap();
        assert!((ub[0] - 4.0).abs() < 1e-6, "the union of x <= 3 and x <= 4: {}", ub[0]);
        assert_eq!((lb[1], ub[1]), (0.0, 1.0), "z stays open");
        assert_eq!(stats.fixed, 0);
        assert!(stats.tightened >= 1 && stats.probes >= 1, "{stats:?}");
    }

    #[test]
    fn the_union_replaces_an_infinite_bound() {
        // the same rows over a box where x has no upper bound yet (as before any propagation)
        let p = problem(Vec::new());
        let mut prop = Propagator::new(&p, 1e-9);
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        ub[0] = f64::INFINITY;
        probe(&p, &mut prop, &mut lb, &mut ub, None, &Stopper::new(None, None)).unwrap();
        assert!((ub[0] - 4.0).abs() < 1e-6, "{}", ub[0]);
    }

    #[test]
    fn a_value_whose_propagation_fails_fixes_the_binary_to_the_other() {
        // x + y >= 7: at z = 0 both are at most 3, which propagation finds only with z fixed
        let p = problem(vec![row(vec![(0, 1.0), (2, 1.0)], 7.0, f64::INFINITY)]);
        let (mut prop, mut lb, mut ub) = propagated(&p);
        assert_eq!((lb[1], ub[1]), (0.0, 1.0), "propagation alone leaves z open");
        let stats = probe(&p, &mut prop, &mut lb, &mut ub, None, &Stopper::new(None, None)).unwrap();
        assert_eq!((lb[1], ub[1]), (1.0, 1.0));
        assert!(ub[0] <= 4.0 + 1e-6 && lb[2] >= 3.0 - 1e-6, "z = 1's box: x <= 4, y >= 3");
        assert_eq!(stats.fixed, 1);
    }

    #[test]
    fn a_failing_one_fixes_the_binary_at_zero() {
        // x + 6z <= 10, y + 6z <= 8 and x + y >= 6.5: at z = 1, x <= 4 and y <= 2 fall short
        let inf = f64::INFINITY;
        let rows = vec![
            row(vec![(0, 1.0), (1, 6.0)], -inf, 10.0),
            row(vec![(2, 1.0), (1, 6.0)], -inf, 8.0),
            row(vec![(0, 1.0), (2, 1.0)], 6.5, inf),
        ];
        let p = Problem::rows_for_tests(3, &[1], rows, vec![], vec![0.0; 3], vec![10.0, 1.0, 10.0]);
        let (mut prop, mut lb, mut ub) = propagated(&p);
        assert_eq!((lb[1], ub[1]), (0.0, 1.0), "propagation alone leaves z open");
        let stats = probe(&p, &mut prop, &mut lb, &mut ub, None, &Stopper::new(None, None)).unwrap();
        assert_eq!((lb[1], ub[1]), (0.0, 0.0));
        assert!(lb.iter().zip(&ub).all(|(l, u)| l <= u), "a consistent box: {lb:?} {ub:?}");
        assert_eq!(stats.fixed, 1);
    }

    #[test]
    fn a_passed_deadline_stops_probing_before_its_first_binary() {
        let p = problem(Vec::new());
        let (mut prop, mut lb, mut ub) = propagated(&p);
        let before = (lb.clone(), ub.clone());
        let late = Stopper::new(Some(std::time::Instant::now()), None);
        let stats = probe(&p, &mut prop, &mut lb, &mut ub, None, &late).unwrap();
        assert!(stats.stopped && !stats.truncated && stats.probes == 0, "{stats:?}");
        assert_eq!((lb, ub), before, "nothing changed");
        // the caller's interrupt stops it too
        let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
        let (mut prop, mut lb, mut ub) = propagated(&p);
        let stats = probe(&p, &mut prop, &mut lb, &mut ub, None, &Stopper::new(None, Some(flag))).unwrap();
        assert!(stats.stopped && stats.probes == 0, "{stats:?}");
    }

    #[test]
    fn both_values_failing_prove_the_problem_infeasible() {
        // and y + 6z <= 8: at z = 1, x <= 4 and y <= 2, so x + y <= 6 < 7 there too
        let inf = f64::INFINITY;
        let p = problem(vec![row(vec![(0, 1.0), (2, 1.0)], 7.0, inf), row(vec![(2, 1.0), (1, 6.0)], -inf, 8.0)]);
        let (mut prop, mut lb, mut ub) = propagated(&p);
        assert_eq!((lb[1], ub[1]), (0.0, 1.0), "propagation alone leaves z open");
        assert_eq!(
            probe(&p, &mut prop, &mut lb, &mut ub, None, &Stopper::new(None, None)),
            Err(ProbingInfeasible { column: Some(1) })
        );
    }
}
