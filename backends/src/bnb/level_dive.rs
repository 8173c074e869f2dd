//! The level dive: a root heuristic that settles one branching-priority level per relaxation.
//!
//! For each priority level present among the open integer columns, highest first:
//! 1. the level's **decisions** are collected (see [`level_decisions`]): each SOS1 group whose
//!    members are all on the level, and every other open integer column of the level;
//! 2. they are fixed one after another, the most decided first (the relaxation's largest value
//!    in a group, the smallest distance to an integer for a column), each to its best choice
//!    that bound propagation does not refute; the next choices are tried in order when it does.
//!    A decision already fixed by earlier propagation is skipped. When a decision has no choice
//!    left, the fixing steps back to the decision before and takes its next choice (depth first,
//!    at most [`MAX_BACKTRACKS`] steps back per level);
//! 3. **one** relaxation is solved over the new box, and the next level starts from its point.
//!
//! It stops without a point when a level's decisions cannot all be settled, when a relaxation is
//! infeasible (or unusable), or when its bound reaches the cutoff. After the last level the
//! point is completed like any other ([`Worker::complete_point`]).
//!
//! The last level: when the point lost more bound in the last level than in all the levels
//! before it ([`crate::BnbSettings::last_level_dive`]), the last level's decisions are what went
//! wrong (choices the relaxation's values could not tell apart, such as the McCormick cells on
//! either side of a lever at a cell's edge): the fractional dive settles that level again, one
//! column per relaxation (or a flat-bound batch while the bound holds flat,
//! [`crate::BnbSettings::flat_dive_batches`]), from the box and point before it, and the better
//! point is kept. When
//! the earlier levels lost more, the point's gap is theirs, and a dive over the last level would
//! only cost relaxations.
//!
//! Why: the relaxation of a contact model may split a finger evenly between facets (0.5/0.5 on
//! the 2-finger block lift, every step), which the fractional dive resolves one column per
//! relaxation (27 relaxations there, when its steps fixed only columns within 1e-3 of an
//! integer with the pick); propagation, not a relaxation, is what ties the steps of
//! one finger together, so the level dive needs one relaxation per level (BENCHMARKS.md, "The
//! level dive").

use super::evaluate::{BoxResult, Candidate, Shared, Worker};
use super::heuristics::{column_choices, MAX_DIVE_SOLVES};
use super::presolve::Propagator;
use super::problem::Problem;

/// What a decision chooses among.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Choices {
    /// An SOS1 group's alternatives, best first; each is a list of `(column, value)`.
    Group(Vec<Vec<(usize, f64)>>),
    /// An integer column: its values are worked out when it is fixed, from the box of that
    /// moment (an earlier decision may have narrowed it), by [`column_choices`].
    Column(usize),
}

/// One decision of a level.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Decision {
    /// How decided the relaxation already is (larger first): a group's largest choice value,
    /// `1 − distance` to the nearest integer for a column.
    pub score: f64,
    /// The alternatives.
    pub choices: Choices,
}

fn level_of(p: &Problem, j: usize) -> i32 {
    p.priority.get(j).copied().unwrap_or(0)
}

/// The open decisions of priority `level` over the box `lb`/`ub` at the relaxation point `x`,
/// most decided first (ties keep the model's order).
///
/// - An SOS1 group whose members all have the level and one of them open: a choice per member
///   that may be 1 (that member 1, the others 0; valued by the member's `x`), and, for an
///   at-most-one group, all members 0 (valued `1 − Σx`).
/// - Any other open integer column of the level (also a member of a group that spans levels):
///   the values of [`column_choices`] at the moment it is fixed.
pub(crate) fn level_decisions(p: &Problem, level: i32, lb: &[f64], ub: &[f64], x: &[f64]) -> Vec<Decision> {
    let mut decisions = Vec::new();
    let mut in_group = vec![false; p.n];
    for g in &p.groups {
        if !g.cols.iter().all(|&j| level_of(p, j) == level) {
            continue;
        }
        for &j in &g.cols {
            in_group[j] = true;
        }
        if g.cols.iter().all(|&j| lb[j] >= ub[j]) {
            continue;
        }
        let mut valued: Vec<(f64, Vec<(usize, f64)>)> = g
            .cols
            .iter()
            .filter(|&&k| ub[k] >= 1.0)
            .map(|&k| (x[k], g.cols.iter().map(|&j| (j, if j == k { 1.0 } else { 0.0 })).collect()))
            .collect();
        if !g.exactly_one {
            let none = 1.0 - g.cols.iter().map(|&j| x[j]).sum::<f64>();
            valued.push((none, g.cols.iter().map(|&j| (j, 0.0)).collect()));
        }
        // stable: equal values keep the members' order
        valued.sort_by(|a, b| b.0.total_cmp(&a.0));
        let score = valued.first().map_or(f64::NEG_INFINITY, |v| v.0);
        decisions.push(Decision { score, choices: Choices::Group(valued.into_iter().map(|v| v.1).collect()) });
    }
    for &j in &p.int_cols {
        if in_group[j] || level_of(p, j) != level || lb[j] >= ub[j] {
            continue;
        }
        let near = x[j].round().max(lb[j]).min(ub[j]);
        decisions.push(Decision { score: 1.0 - (x[j] - near).abs(), choices: Choices::Column(j) });
    }
    decisions.sort_by(|a, b| b.score.total_cmp(&a.score));
    decisions
}

/// The priority levels of the open integer columns, highest first.
fn open_levels(p: &Problem, lb: &[f64], ub: &[f64]) -> Vec<i32> {
    let mut levels: Vec<i32> = p.int_cols.iter().filter(|&&j| lb[j] < ub[j]).map(|&j| level_of(p, j)).collect();
    levels.sort_unstable_by(|a, b| b.cmp(a));
    levels.dedup();
    levels
}

/// Largest number of steps back the level dive's fixing takes in one level (each costs one
/// propagation, no relaxation). With root probing the 2-finger rotation's first level had a
/// decision with no choice left after the earlier ones; stepping back finds the level dive's point
/// there (38 relaxations in all instead of 52) and on the 2-finger block pivot (48 instead of 65).
/// 4 steps sufficed on the rotation, 32 on the block pivot; 64 and 256 changed nothing more
/// (BENCHMARKS.md, "Root probing").
pub(crate) const MAX_BACKTRACKS: usize = 32;

/// A box: lower and upper bounds.
type BoundBox = (Vec<f64>, Vec<f64>);

/// Fixes the decisions in order, each to its first choice that propagation accepts (see the
/// module documentation), depth first: a decision with no choice left sends the fixing back to
/// the one before, which takes its next choice, at most [`MAX_BACKTRACKS`] times in all. Returns
/// whether anything was fixed, or `None` when the decisions cannot all be settled.
fn fix_by_propagation(
    prop: &mut Propagator,
    p: &Problem,
    decisions: &[Decision],
    lb: &mut [f64],
    ub: &mut [f64],
    x: &[f64],
) -> Option<bool> {
    let mut fixed = false;
    let mut backtracks = 0usize;
    // per decision settled: the box before it and the index of the choice it took
    let mut trail: Vec<(Vec<f64>, Vec<f64>, usize)> = Vec::with_capacity(decisions.len());
    let (mut i, mut first_choice) = (0usize, 0usize);
    while i < decisions.len() {
        let choices: Vec<Vec<(usize, f64)>> = match &decisions[i].choices {
            Choices::Group(c) => c.clone(),
            Choices::Column(j) => column_choices(x[*j], lb[*j], ub[*j]).into_iter().map(|v| vec![(*j, v)]).collect(),
        };
        // (the choice's index, its propagated box; `None` when earlier fixings imply it)
        let mut taken: Option<(usize, Option<BoundBox>)> = None;
        for (c, fix) in choices.iter().enumerate().skip(first_choice) {
            if fix.iter().any(|&(k, v)| v < lb[k] || v > ub[k]) {
                continue;
            }
            if fix.iter().all(|&(k, v)| lb[k] == v && ub[k] == v) {
                taken = Some((c, None));
                break;
            }
            let (mut tlb, mut tub) = (lb.to_vec(), ub.to_vec());
            for &(k, v) in fix {
                tlb[k] = v;
                tub[k] = v;
            }
            let cols: Vec<usize> = fix.iter().map(|f| f.0).collect();
            if prop.run(p, &mut tlb, &mut tub, Some(&cols)).is_ok() {
                taken = Some((c, Some((tlb, tub))));
                break;
            }
        }
        if let Some((c, new_box)) = taken {
            trail.push((lb.to_vec(), ub.to_vec(), c));
            if let Some((tlb, tub)) = new_box {
                lb.copy_from_slice(&tlb);
                ub.copy_from_slice(&tub);
                fixed = true;
            }
            i += 1;
            first_choice = 0;
        } else {
            // no choice left: back to the decision before, at its next choice
            let (plb, pub_, c) = trail.pop()?;
            if backtracks >= MAX_BACKTRACKS {
                return None;
            }
            backtracks += 1;
            lb.copy_from_slice(&plb);
            ub.copy_from_slice(&pub_);
            i -= 1;
            first_choice = c + 1;
        }
    }
    Some(fixed)
}

impl Worker {
    /// The level dive from the root's box `lb`/`ub`, relaxation point `x` and bound
    /// `node_bound` (see the module documentation); stops once a relaxation's bound reaches
    /// `cutoff`.
    pub fn level_dive(
        &mut self,
        sh: &Shared,
        lb: &[f64],
        ub: &[f64],
        x: &[f64],
        node_bound: f64,
        cutoff: f64,
    ) -> Result<Option<Candidate>, String> {
        let p = sh.p;
        let mut lb = lb.to_vec();
        let mut ub = ub.to_vec();
        let mut x = x.to_vec();
        let levels = open_levels(p, &lb, &ub);
        let (mut solves, mut pending) = (0usize, false);
        // the latest relaxation's bound, and the box, point and bound the last level starts from
        let mut bound = node_bound;
        let mut before_last: Option<(BoundBox, Vec<f64>, f64)> = None;
        for (k, &level) in levels.iter().enumerate() {
            if k + 1 == levels.len() {
                before_last = Some(((lb.clone(), ub.clone()), x.clone(), bound));
            }
            let decisions = level_decisions(p, level, &lb, &ub, &x);
            let Some(fixed) = fix_by_propagation(&mut self.prop, p, &decisions, &mut lb, &mut ub, &x) else {
                return Ok(None);
            };
            pending |= fixed;
            // at most MAX_DIVE_SOLVES relaxations, like the fractional dive: with more levels
            // than that, the last ones are settled from the same point
            let last = k + 1 == levels.len();
            if !pending || (!last && solves + 1 >= MAX_DIVE_SOLVES) {
                continue;
            }
            solves += 1;
            pending = false;
            match self.solve_box(p, &lb, &ub)? {
                BoxResult::Bounded { bound: b, x: y, usable: true, .. } => {
                    if sh.tol.prunes(b, cutoff) {
                        return Ok(None);
                    }
                    bound = b;
                    x = y;
                }
                _ => return Ok(None),
            }
        }
        let found = self.complete_point(sh, &x, "level dive")?;
        // the last level lost more bound than the levels before it: the fractional dive settles
        // that level again from the box and point before it (module documentation)
        let (Some(c), Some(((blb, bub), bx, before))) = (&found, before_last) else {
            return Ok(found);
        };
        let (lost_last, lost_before) = (c.value - before, before - node_bound);
        if !sh.settings.last_level_dive
            || !before.is_finite()
            || lost_last <= sh.tol.prune_tol(c.value)
            || lost_last <= lost_before
        {
            return Ok(found);
        }
        self.stats.last_level_dives += 1;
        match self.dive(sh, &blb, &bub, &bx, c.value.min(cutoff))? {
            Some(mut d) if d.value < c.value => {
                self.stats.last_level_dive_points += 1;
                d.source = "last-level dive";
                Ok(Some(d))
            }
            _ => Ok(found),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::problem::{Sos, SparseRow};
    use super::*;

    /// Exactly-one groups A = {0, 1}, B = {2, 3}, C = {4, 5}, and rows `x_a + x_b + x_c ≤ 2`
    /// for A's members `a` in `conflicting` and every `b` of B and `c` of C: with such an `a` at
    /// 1, either member of B at 1 leaves C no member, which propagation sees only once B is fixed.
    fn three_groups(conflicting: &[usize]) -> Problem {
        let groups = (0..3).map(|g| Sos { cols: vec![2 * g, 2 * g + 1], exactly_one: true }).collect();
        let mut rows = Vec::new();
        for &a in conflicting {
            for b in [2, 3] {
                for c in [4, 5] {
                    rows.push(SparseRow { coeffs: vec![(a, 1.0), (b, 1.0), (c, 1.0)], lb: f64::NEG_INFINITY, ub: 2.0 });
                }
            }
        }
        Problem::rows_for_tests(6, &[0, 1, 2, 3, 4, 5], rows, groups, vec![0.0; 6], vec![1.0; 6])
    }

    #[test]
    fn a_decision_with_no_choice_left_sends_the_fixing_back_one_decision() {
        // A is the most decided (0.9 on column 0), then B (0.6 on column 2), then C
        let x = [0.9, 0.1, 0.6, 0.4, 0.5, 0.5];
        let p = three_groups(&[0]);
        let decisions = level_decisions(&p, 0, &p.lb, &p.ub, &x);
        assert_eq!(decisions.len(), 3, "{decisions:?}");
        let mut prop = Propagator::new(&p, 1e-9);
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        // column 0 passes propagation on its own; B then has no choice left, so A steps to
        // column 1, and B and C take their first choices
        let mut probe = (lb.clone(), ub.clone());
        probe.0[0] = 1.0;
        assert!(prop.run(&p, &mut probe.0, &mut probe.1, Some(&[0])).is_ok());
        assert_eq!(fix_by_propagation(&mut prop, &p, &decisions, &mut lb, &mut ub, &x), Some(true));
        assert_eq!(lb, vec![0.0, 1.0, 1.0, 0.0, 1.0, 0.0]);
        assert_eq!(ub, lb);
        // when both members of A conflict, stepping back runs out of choices
        let p = three_groups(&[0, 1]);
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        let mut prop = Propagator::new(&p, 1e-9);
        assert_eq!(fix_by_propagation(&mut prop, &p, &decisions, &mut lb, &mut ub, &x), None);
    }

    #[test]
    fn decisions_are_groups_of_the_level_then_its_columns_most_decided_first() {
        // group A (cols 0-2, level 2, at most one), group B (cols 3-4, level 2, exactly one),
        // group C (cols 5-6) spans levels 2 and 1; col 7 level 2 on its own; col 8 level 1
        let groups = vec![
            Sos { cols: vec![0, 1, 2], exactly_one: false },
            Sos { cols: vec![3, 4], exactly_one: true },
            Sos { cols: vec![5, 6], exactly_one: true },
        ];
        let p = Problem::binaries_for_tests(9, vec![2, 2, 2, 2, 2, 2, 1, 2, 1], groups);
        let x = [0.5, 0.0, 0.5, 0.3, 0.7, 0.6, 0.4, 0.9, 0.5];
        let (lb, mut ub) = (p.lb.clone(), p.ub.clone());
        ub[2] = 0.0; // column 2 may not be 1
        let d = level_decisions(&p, 2, &lb, &ub, &x);
        let scores: Vec<f64> = d.iter().map(|d| d.score).collect();
        // col 7 (0.9), group B (0.7), col 5 (1 − 0.4 = 0.6), group A (0.5: column 0)
        assert_eq!(scores.len(), 4, "{d:?}");
        assert!((scores[0] - 0.9).abs() < 1e-12 && (scores[1] - 0.7).abs() < 1e-12, "{scores:?}");
        assert!((scores[2] - 0.6).abs() < 1e-12 && (scores[3] - 0.5).abs() < 1e-12, "{scores:?}");
        assert_eq!(d[0].choices, Choices::Column(7));
        assert_eq!(d[1].choices, Choices::Group(vec![vec![(3, 0.0), (4, 1.0)], vec![(3, 1.0), (4, 0.0)]]));
        assert_eq!(d[2].choices, Choices::Column(5));
        // group A: column 0 (0.5), then column 1 and none of them (both 0: the members first);
        // column 2 cannot be 1
        assert_eq!(
            d[3].choices,
            Choices::Group(vec![
                vec![(0, 1.0), (1, 0.0), (2, 0.0)],
                vec![(0, 0.0), (1, 1.0), (2, 0.0)],
                vec![(0, 0.0), (1, 0.0), (2, 0.0)]
            ])
        );
        // level 1: column 6 (in the spanning group, 0.4 from 0) before column 8 (0.5)
        let d1 = level_decisions(&p, 1, &lb, &ub, &x);
        assert_eq!(
            d1.iter().map(|d| d.choices.clone()).collect::<Vec<_>>(),
            vec![Choices::Column(6), Choices::Column(8)]
        );
        // a fixed group and fixed columns are no decisions
        let (mut lb2, mut ub2) = (lb.clone(), ub.clone());
        for j in [3, 4, 7] {
            lb2[j] = x[j].round();
            ub2[j] = x[j].round();
        }
        assert_eq!(level_decisions(&p, 2, &lb2, &ub2, &x).len(), 2);
        assert_eq!(open_levels(&p, &lb, &ub), vec![2, 1]);
    }
}
