//! Primal heuristics and the completion of integer assignments into feasible points.
//!
//! - **Completion** ([`Worker::complete_point`]): round the integer columns of a point; if the
//!   rounded point (continuous columns clipped to their bounds) satisfies every row within the
//!   feasibility tolerance it is a candidate as is; otherwise the integer columns are fixed to
//!   the rounded values, fixings are propagated (a cheap infeasibility check), and the
//!   *fixed-integer QP* over the continuous columns gives the best completion.
//! - **Rounding** ([`Worker::rounding`]): completion of the node relaxation's point, rounded
//!   group-wise first (the largest member of each exactly-one group to 1, the others to 0), then
//!   column-wise; plain column-wise rounding when the group-wise one fails.
//! - **Fractional diving** ([`Worker::dive`]): from the node's relaxation, repeatedly fix the
//!   least fractional integer column of the highest branching priority present to its nearest
//!   integer, together with every open integer column already within [`NEARLY_INTEGRAL`] of an
//!   integer, propagate and re-solve, until the relaxation is
//!   integral (then complete it), infeasible, no better than the incumbent, or
//!   [`MAX_DIVE_SOLVES`] steps have been taken. When the batch is infeasible the least fractional
//!   column alone is tried, in its rounding direction and then in the other.
//!   **Flat-bound batches** ([`crate::BnbSettings::flat_dive_batches`]): after a step that left
//!   the bound flat (risen by at most [`FLAT`], relative), the next step first fixes twice as
//!   many columns at once: the pick and the next least fractional open columns of its level,
//!   each to its nearest integer. The batch is kept only when its bound stays flat too, and the
//!   size doubles again; otherwise the step falls back to the single pick and the size to 1. On
//!   the 2-finger rotation the last-level dive settles McCormick cells whose fixing moves the
//!   bound by under 2e-4 in 1130: 9 relaxations instead of 20, the same point (BENCHMARKS.md,
//!   "Flat-bound batches in the dive").
//!
//! Every candidate is checked against the problem's own bounds and rows before it is returned,
//! and its value is the exact objective at the returned point.

use super::evaluate::{BoxResult, Candidate, Shared, Worker};
use super::problem::Problem;

/// Largest number of relaxation steps in one dive.
pub(crate) const MAX_DIVE_SOLVES: usize = 64;

/// Open integer columns this close to an integer are fixed together in a dive step. At 0.1
/// rather than 1e-3 the root dive of the 2-finger block pivot and triangle takes fewer
/// relaxations (66 against 76 solves in all on the block pivot, 64 against 76 on the
/// triangle; the searches 1.533 s against 1.761 s and 1.615 s against 1.875 s, the same trees);
/// at 0.2 the 1-finger block slide's dive no longer finds the optimum (BENCHMARKS.md, "The
/// root's fractional dive").
pub(crate) const NEARLY_INTEGRAL: f64 = 0.1;

/// A dive step whose bound rose by at most this, relative to `max(1, |bound|)`, held the bound
/// flat: the next step tries a batch twice the size (module documentation).
pub(crate) const FLAT: f64 = 1e-6;

/// A full point (integer columns already integral) as a candidate of `p`, when it passes the
/// problem's check (bounds, integrality and rows within the tolerances) with a finite value.
pub(crate) fn candidate(
    p: &Problem,
    x: Vec<f64>,
    feas_tol: f64,
    int_tol: f64,
    source: &'static str,
) -> Option<Candidate> {
    if p.scaled_violation(&x, feas_tol, int_tol) > 1.0 {
        return None;
    }
    let value = p.objective(&x);
    value.is_finite().then_some(Candidate { value, x, source })
}

impl Worker {
    /// Checks a full point (integer columns already integral) and returns it as a candidate.
    fn accept(&self, sh: &Shared, x: Vec<f64>, source: &'static str) -> Option<Candidate> {
        candidate(sh.p, x, sh.tol.feas, sh.tol.int, source)
    }

    /// Completes a point whose integer columns are (to be) rounded (see the module
    /// documentation).
    pub fn complete_point(
        &mut self,
        sh: &Shared,
        x: &[f64],
        source: &'static str,
    ) -> Result<Option<Candidate>, String> {
        let p = sh.p;
        if x.len() != p.n || x.iter().any(|v| !v.is_finite()) {
            return Ok(None);
        }
        let mut r: Vec<f64> = x.to_vec();
        for (j, v) in r.iter_mut().enumerate() {
            if p.integer[j] {
                *v = v.round();
            }
            *v = v.max(p.lb[j]).min(p.ub[j]);
        }
        if let Some(c) = self.accept(sh, r.clone(), source) {
            return Ok(Some(c));
        }
        if p.int_cols.is_empty() {
            return Ok(None);
        }
        Ok(self.fixed_integer_qp(p, sh.root_lb, sh.root_ub, &r)?.and_then(|y| self.accept(sh, y, source)))
    }

    /// The fixed-integer QP of the integer values in `r`: those columns fixed in the box
    /// `lb`/`ub`, propagated, the relaxation solved over the continuous columns. Returns its
    /// point (integer columns at `r`'s values, every column clipped into the problem's bounds),
    /// or `None` when a value lies outside the box, propagation or the solve fails.
    pub fn fixed_integer_qp(
        &mut self,
        p: &Problem,
        lb: &[f64],
        ub: &[f64],
        r: &[f64],
    ) -> Result<Option<Vec<f64>>, String> {
        let (mut lb, mut ub) = (lb.to_vec(), ub.to_vec());
        for &j in &p.int_cols {
            if r[j] < lb[j] || r[j] > ub[j] {
                return Ok(None);
            }
            lb[j] = r[j];
            ub[j] = r[j];
        }
        let BoxResult::Bounded { x: mut y, usable: true, .. } =
            self.propagate_and_solve(p, &mut lb, &mut ub, Some(&p.int_cols))?
        else {
            return Ok(None);
        };
        for j in 0..p.n {
            if p.integer[j] {
                y[j] = r[j];
            }
            y[j] = y[j].max(p.lb[j]).min(p.ub[j]);
        }
        Ok(Some(y))
    }

    /// The box `lb`/`ub` with the columns of `fix` fixed to their values, propagated from them,
    /// and its relaxation: one step of a dive.
    fn fix_and_solve(
        &mut self,
        p: &Problem,
        lb: &[f64],
        ub: &[f64],
        fix: &[(usize, f64)],
    ) -> Result<(Vec<f64>, Vec<f64>, BoxResult), String> {
        let (mut tlb, mut tub) = (lb.to_vec(), ub.to_vec());
        for &(k, v) in fix {
            tlb[k] = v;
            tub[k] = v;
        }
        let seeds: Vec<usize> = fix.iter().map(|f| f.0).collect();
        let result = self.propagate_and_solve(p, &mut tlb, &mut tub, Some(&seeds))?;
        Ok((tlb, tub, result))
    }

    /// Rounding heuristic: completion of the relaxation point `x`, rounded group-wise first
    /// (in each exactly-one group the member of largest value becomes 1 and the others 0; in an
    /// at-most-one group likewise when that value is at least ½), then column-wise.
    pub fn rounding(&mut self, sh: &Shared, x: &[f64]) -> Result<Option<Candidate>, String> {
        let p = sh.p;
        let mut y = x.to_vec();
        for g in &p.groups {
            let mut best: Option<(usize, f64)> = None;
            for &j in &g.cols {
                if sh.root_ub[j] >= 1.0 && best.is_none_or(|b| x[j] > b.1) {
                    best = Some((j, x[j]));
                }
            }
            let Some((k, v)) = best else { continue };
            let one = g.exactly_one || v >= 0.5;
            for &j in &g.cols {
                y[j] = if j == k && one { 1.0 } else { 0.0 };
            }
        }
        if let Some(c) = self.complete_point(sh, &y, "rounding")? {
            return Ok(Some(c));
        }
        if p.groups.is_empty() {
            return Ok(None);
        }
        self.complete_point(sh, x, "rounding")
    }

    /// Fractional diving from a node with box `lb`/`ub` and relaxation point `x`; stops early
    /// once the dive's bound reaches `cutoff`.
    pub fn dive(
        &mut self,
        sh: &Shared,
        lb: &[f64],
        ub: &[f64],
        x: &[f64],
        cutoff: f64,
    ) -> Result<Option<Candidate>, String> {
        let p = sh.p;
        let mut lb = lb.to_vec();
        let mut ub = ub.to_vec();
        let mut x = x.to_vec();
        // the batch the next step tries while the bound holds flat (module documentation)
        let (mut batch, mut last_bound) = (1usize, f64::NEG_INFINITY);
        let flat = |bound: f64, last: f64| last.is_finite() && bound - last <= FLAT * last.abs().max(1.0);
        for _ in 0..MAX_DIVE_SOLVES {
            let (pick, settled) = dive_pick(p, &lb, &ub, &x, sh.tol.int);
            let Some(j) = pick else {
                return self.complete_point(sh, &x, "diving");
            };
            let values = column_choices(x[j], lb[j], ub[j]);
            let near = values[0];
            if sh.settings.flat_dive_batches && batch > 1 {
                let group = flat_batch(p, &lb, &ub, &x, j, batch, sh.tol.int);
                if group.len() > 1 {
                    if let (tlb, tub, BoxResult::Bounded { bound, x: y, usable: true, .. }) =
                        self.fix_and_solve(p, &lb, &ub, &group)?
                    {
                        if flat(bound, last_bound) && !sh.tol.prunes(bound, cutoff) {
                            self.stats.flat_batches += 1;
                            self.stats.flat_batch_columns += group.len() as u64;
                            (lb, ub, x, last_bound) = (tlb, tub, y, bound);
                            batch *= 2;
                            continue;
                        }
                    }
                    self.stats.flat_batches_refused += 1;
                }
                batch = 1;
            }
            // first try fixing the settled columns together with the pick, then the pick alone
            // (each direction once)
            let mut tries: Vec<Vec<(usize, f64)>> = Vec::new();
            if !settled.is_empty() {
                let mut with_settled: Vec<(usize, f64)> =
                    settled.iter().map(|&k| (k, x[k].round().max(lb[k]).min(ub[k]))).collect();
                if !settled.contains(&j) {
                    with_settled.push((j, near));
                }
                tries.push(with_settled);
            }
            tries.push(vec![(j, near)]);
            if let Some(&other) = values.get(1) {
                tries.push(vec![(j, other)]);
            }
            let mut solved = None;
            // every value tried is within the box: rounded ones are clamped into it, and
            // `column_choices` offers only values inside
            for fix in tries {
                match self.fix_and_solve(p, &lb, &ub, &fix)? {
                    (tlb, tub, BoxResult::Bounded { bound, x: y, usable: true, .. }) => {
                        solved = Some((tlb, tub, bound, y));
                        break;
                    }
                    (_, _, BoxResult::Infeasible) => continue,
                    _ => return Ok(None),
                }
            }
            let Some((tlb, tub, bound, y)) = solved else {
                return Ok(None);
            };
            if sh.tol.prunes(bound, cutoff) {
                return Ok(None);
            }
            batch = if flat(bound, last_bound) { 2 * batch } else { 1 };
            (lb, ub, x, last_bound) = (tlb, tub, y, bound);
        }
        self.complete_point(sh, &x, "diving")
    }
}

/// The pick `j` and the next least fractional open (fractional) integer columns of its
/// priority level, `size` in all, each at its nearest value in the box: a flat-bound batch.
fn flat_batch(
    p: &Problem,
    lb: &[f64],
    ub: &[f64],
    x: &[f64],
    j: usize,
    size: usize,
    int_tol: f64,
) -> Vec<(usize, f64)> {
    let level = |k: usize| p.priority.get(k).copied().unwrap_or(0);
    let mut open: Vec<(f64, usize)> = p
        .int_cols
        .iter()
        .filter(|&&k| k != j && lb[k] < ub[k] && level(k) == level(j))
        .map(|&k| ((x[k] - x[k].round()).abs(), k))
        .filter(|&(d, _)| d > int_tol)
        .collect();
    // stable: ties keep the model's order
    open.sort_by(|a, b| a.0.total_cmp(&b.0));
    std::iter::once(j)
        .chain(open.into_iter().map(|(_, k)| k))
        .take(size)
        .map(|k| (k, x[k].round().max(lb[k]).min(ub[k])))
        .collect()
}

/// The values to try for an integer column at relaxation value `x` within `[lb, ub]`: the
/// nearest integer in the box, then one on the other side of `x` (or, when `x` is integral or
/// that side is outside the box, the nearest other integer in the box). An integral `x` at a
/// side of the box (a binary at 1) thus gets the other side as its second choice.
pub(crate) fn column_choices(x: f64, lb: f64, ub: f64) -> Vec<f64> {
    let near = x.round().max(lb).min(ub);
    let mut out = vec![near];
    let toward = if x > near {
        near + 1.0
    } else if x < near {
        near - 1.0
    } else {
        f64::NAN
    };
    if let Some(&other) = [toward, near - 1.0, near + 1.0].iter().find(|&&v| v >= lb && v <= ub && v != near) {
        out.push(other);
    }
    out
}

/// The next column a dive fixes, and the open columns already (nearly) integral: the least
/// fractional open integer column among those of the highest branching priority that still has
/// a fractional one. With the model's priorities (facets, then regions, then McCormick cells) a
/// dive settles the decisions the others depend on first, and each later relaxation follows
/// them. On the 2-finger block pivot, where the level dive finds nothing, this dive finds the
/// optimal plan at the root (as it did on the 2-finger block lift before the level dive); the
/// dive that ignored priorities found no plan on either (BENCHMARKS.md).
fn dive_pick(p: &Problem, lb: &[f64], ub: &[f64], x: &[f64], int_tol: f64) -> (Option<usize>, Vec<usize>) {
    let priority = |j: usize| p.priority.get(j).copied().unwrap_or(0);
    let mut pick: Option<(usize, f64)> = None;
    let mut settled: Vec<usize> = Vec::new();
    for &j in &p.int_cols {
        if lb[j] >= ub[j] {
            continue;
        }
        let d = (x[j] - x[j].round()).abs();
        if d <= NEARLY_INTEGRAL {
            settled.push(j);
        }
        if d <= int_tol {
            continue;
        }
        let better = |(b, bd): (usize, f64)| {
            let (pj, pb) = (priority(j), priority(b));
            pj > pb || (pj == pb && d < bd)
        };
        if pick.is_none_or(better) {
            pick = Some((j, d));
        }
    }
    (pick.map(|(j, _)| j), settled)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn column_choices_stay_in_the_box_and_offer_the_other_side() {
        // fractional: nearest, then the other side of x
        assert_eq!(column_choices(0.3, 0.0, 1.0), vec![0.0, 1.0]);
        assert_eq!(column_choices(0.7, 0.0, 1.0), vec![1.0, 0.0]);
        // a binary at a side of the box gets the other side (x + 1 = 2 is outside)
        assert_eq!(column_choices(1.0, 0.0, 1.0), vec![1.0, 0.0]);
        assert_eq!(column_choices(0.0, 0.0, 1.0), vec![0.0, 1.0]);
        // a box narrowed past x: the nearest integer in it, then the next one inside
        assert_eq!(column_choices(3.2, 5.0, 10.0), vec![5.0, 6.0]);
        assert_eq!(column_choices(12.0, 5.0, 10.0), vec![10.0, 9.0]);
        // a fixed column has one value
        assert_eq!(column_choices(0.4, 1.0, 1.0), vec![1.0]);
    }

    #[test]
    fn the_dive_fixes_the_highest_priority_first_then_the_least_fractional() {
        // column 0: nearly integral, low priority; 1: fractional 0.4, high; 2: fractional 0.15,
        // high; 3: fractional 0.05, low; 4: fixed
        let x = [0.9995, 0.4, 0.85, 0.05, 0.5];
        let mut p = Problem::binaries_for_tests(5, vec![0, 2, 2, 0, 5], vec![]);
        let (lb, mut ub) = (p.lb.clone(), p.ub.clone());
        ub[4] = 0.0;
        let (pick, settled) = dive_pick(&p, &lb, &ub, &x, 1e-6);
        assert_eq!(pick, Some(2));
        // nearly integral: columns 0 and 3, whatever their priority
        assert_eq!(settled, vec![0, 3]);
        // without priorities: the least fractional of all (column 0 is 5e-4 from 1)
        p.priority.clear();
        assert_eq!(dive_pick(&p, &lb, &ub, &x, 1e-6).0, Some(0));
        // nothing fractional: no pick
        let integral = [1.0, 0.0, 1.0, 0.0, 0.0];
        assert_eq!(dive_pick(&p, &lb, &ub, &integral, 1e-6).0, None);
    }

    #[test]
    fn a_flat_batch_takes_the_pick_then_the_least_fractional_open_columns_of_its_level() {
        // level 2: columns 0 (0.3), 1 (0.45), 2 (0.1), 3 (integral), 4 (0.2, fixed by the box);
        // level 1: column 5 (0.05, the least fractional of all, but another level)
        let x = [0.3, 0.55, 0.9, 1.0, 0.2, 0.05];
        let p = Problem::binaries_for_tests(6, vec![2, 2, 2, 2, 2, 1], vec![]);
        let (lb, mut ub) = (p.lb.clone(), p.ub.clone());
        ub[4] = 0.0;
        // the pick first (whatever its fractionality), then 2 (0.1 from 1), then 1 (0.45)
        assert_eq!(flat_batch(&p, &lb, &ub, &x, 0, 3, 1e-6), vec![(0, 0.0), (2, 1.0), (1, 1.0)]);
        // the size is a cap: the level has no more fractional open columns than these
        assert_eq!(flat_batch(&p, &lb, &ub, &x, 0, 8, 1e-6).len(), 3);
        assert_eq!(flat_batch(&p, &lb, &ub, &x, 1, 2, 1e-6), vec![(1, 1.0), (2, 1.0)]);
        // a pick of level 1 has no other fractional open column on its level
        assert_eq!(flat_batch(&p, &lb, &ub, &x, 5, 4, 1e-6), vec![(5, 0.0)]);
        // a column the box fixes is left out (column 0 at 1)
        let mut lb2 = lb.clone();
        lb2[0] = 1.0;
        assert_eq!(flat_batch(&p, &lb2, &ub, &x, 2, 2, 1e-6), vec![(2, 1.0), (1, 1.0)]);
    }
}
