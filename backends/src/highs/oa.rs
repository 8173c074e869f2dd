//! The outer-approximation loop for a quadratic cost on HiGHS.
//!
//! 1. Each square of the objective's decomposition gets an epigraph with tangent cuts spaced
//!    geometrically around zero ([`super::tangent_cuts`]), perspective cuts for an on/off square
//!    whose switch is an integer column; an unbounded square is [`BackendError::Unsupported`].
//! 2. Round: solve the linearised MILP (or LP) for the time and nodes left, with half the gap
//!    tolerances (the other half is the cuts' budget), warm-started from the best point so far
//!    (its `t` set to the true squares, which every cut allows, so HiGHS starts with an
//!    incumbent whose surrogate cost is its true cost). A callback collects the improving
//!    solutions HiGHS finds on the way ([`super::callback`]).
//! 3. The true cost of every point found is an upper bound; the MILP's dual bound (a valid lower
//!    bound on the MIQP, since the cuts under-estimate) a lower bound; the best of each is kept.
//! 4. For a MIP with [`crate::HighsSettings::native_qp`], the integer columns are fixed at the
//!    values of up to [`QP_PER_ROUND`] distinct assignments among those points and the remaining
//!    continuous QP goes to HiGHS's QP solver: its optimum is the best point for that assignment
//!    (a better upper bound), and tangents there are the linearisation of the whole objective at
//!    that QP's optimum, which no point with that assignment can undercut, so an assignment is
//!    not revisited unless it can still improve (Duran–Grossmann outer approximation, which
//!    terminates). An assignment whose QP was solved once is not solved again.
//! 5. Stop when `true cost − bound` is within the gap tolerances (status optimal, honestly), or
//!    at the time, node or round limit with the bracket reported. Otherwise add a tangent at
//!    every square whose approximation at the new points is short of the true square and go
//!    to 2, adding rows to the same HiGHS model.
//!
//! **Tolerances.** HiGHS obeys rows only up to its feasibility tolerance, so each `t` may sit
//! that far below its cuts and each `s` that far off its row: the surrogate (and the dual bound)
//! are uncertain by about `tol·Σ w(1 + 2|s|)`, which for a small objective and many squares can
//! exceed the gap budget. The loop then tightens HiGHS's tolerance (down to [`MIN_FEAS_TOL`]),
//! scales HiGHS's objective up (its node pruning is absolute in objective units, see
//! [`super::milp::Built::set_objective_scale`]), and never adds a cut against that noise. When
//! even the tightest tolerance cannot close the bracket, the status is
//! [`Status::NumericalError`] with the bracket, not optimal.

use super::milp::{add_cut, build, Built, ObjectiveSpec};
use super::status::Outcome;
use super::tangent_cuts::{initial_points, inner_interval, Epigraph};
use super::{clean_point, gap_closed, RunContext, RunResult, Session, NAME};
use crate::exchange::{adoption_note, point_is_feasible};
use crate::{BackendError, SolveReport, Status};
use mico_dsl::StandardForm;
use std::collections::BTreeMap;

/// Improving MILP solutions collected per round (cuts are added at all of them).
const POOL_PER_ROUND: usize = 8;
/// The tightest feasibility tolerance this backend gives HiGHS. At 1e-10 HiGHS 1.16 called
/// wrong MILP optima optimal (2 of 200 random on/off-square instances in `tests/backends_tests/perspective.rs`,
/// e.g. −0.0444 against the true −0.1740); at 1e-9, none of 600.
pub(crate) const MIN_FEAS_TOL: f64 = 1e-9;
/// Fixed-integer QPs solved per round at most (distinct integer assignments, best first).
const QP_PER_ROUND: usize = 4;

/// The gap the requested tolerances allow at an incumbent of cost `upper`.
fn gap_budget(opts: &crate::SolveOptions, upper: f64) -> f64 {
    opts.abs_gap.max(opts.rel_gap * upper.abs().max(1e-10))
}

/// Adds a tangent at every square whose approximation at one of `points` is short of the
/// square by more than a share of the gap budget (and more than HiGHS's tolerance can explain);
/// returns how many.
fn add_cuts_at(
    built: &mut Built,
    epis: &mut [Epigraph],
    points: &[Vec<f64>],
    budget: f64,
    feas_tol: f64,
) -> Result<usize, BackendError> {
    let share = 1e-3 * budget / epis.len().max(1) as f64;
    let mut added = 0usize;
    for p in points {
        for e in epis.iter_mut() {
            let s = e.inner(p).clamp(e.lo, e.hi);
            let short = s * s - e.approximation(s, e.switch(p));
            let noise = 2.0 * feas_tol * (1.0 + 2.0 * s.abs());
            if e.weight * short > share.max(e.weight * noise) && !e.has_point(s) {
                add_cut(&mut built.highs, e, s)?;
                e.points.push(s);
                added += 1;
            }
        }
    }
    Ok(added)
}

/// The linearised objective at a point (each `t` at its smallest value under the cuts).
fn surrogate_value(form: &StandardForm, epis: &[Epigraph], x: &[f64]) -> f64 {
    let sq = &form.objective.squares;
    let lin: f64 = sq.linear.iter().zip(x).map(|(c, v)| c * v).sum();
    sq.constant + lin + epis.iter().map(|e| e.weight * e.approximation(e.inner(x), e.switch(x))).sum::<f64>()
}

/// A full start for the linearised model: the point, each `s` at its inner value, each `t` at
/// the true square (which satisfies every tangent cut).
fn full_start(x: &[f64], epis: &[Epigraph]) -> Vec<f64> {
    let mut full = x.to_vec();
    for e in epis {
        let s = e.inner(x).clamp(e.lo, e.hi);
        full.push(s);
        full.push((s * s).min(e.t_upper()));
    }
    full
}

/// The best point found, by true cost (minimisation form).
struct Incumbent {
    cost: f64,
    x: Vec<f64>,
}

/// Solves a quadratic-cost form by outer approximation (see the module documentation).
pub(crate) fn solve(session: &mut Session<'_>) -> Result<SolveReport, BackendError> {
    let form = session.form;
    let opts = session.opts;
    let settings = &opts.highs;
    let n = form.num_cols();
    let mut epis = Vec::with_capacity(form.objective.squares.terms.len());
    for (k, sq) in form.objective.squares.terms.iter().enumerate() {
        let (lo, hi) = inner_interval(k, sq, &form.columns)
            .map_err(|e| BackendError::Unsupported { backend: NAME, detail: e.to_string() })?;
        epis.push(Epigraph {
            term: k,
            weight: sq.weight,
            coeffs: sq.coeffs.clone(),
            offset: sq.offset,
            lo,
            hi,
            points: initial_points(lo, hi, settings.initial_cuts, settings.smallest_cut_scale),
            s_col: n + 2 * k,
            t_col: n + 2 * k + 1,
            // Perspective cuts are valid inequalities of the integer points only: for a
            // continuous switch (a relaxed model) they would cut off feasible points.
            on: sq.on.filter(|&z| form.columns.get(z).is_some_and(|c| c.integer)),
        });
    }
    let initial_cuts: usize = epis.iter().map(|e| e.points.len()).sum();
    if !form.objective.squares.from_model {
        session.notes.push(format!(
            "the Hessian was factorised into {} squares (eigen-decomposition) for the outer approximation",
            epis.len()
        ));
    }
    let mut built = build(form, ObjectiveSpec::Epigraph(&epis), false)?;
    let is_mip = built.is_mip;
    let use_qp = is_mip && settings.native_qp;
    let mut fixed_qp = None;
    // Integer assignments whose fixed-integer QP was solved in an earlier round: its optimum is
    // already in the incumbent (or worse than it) and tangents there are already cuts, so a
    // later round that returns to the assignment (typically the MIP start) needs no new QP.
    let mut solved_assignments: Vec<Vec<f64>> = Vec::new();
    let integer_cols: Vec<usize> = form.columns.iter().enumerate().filter(|(_, c)| c.integer).map(|(j, _)| j).collect();

    let (mut rel, mut abs) = (0.5 * opts.rel_gap, 0.5 * opts.abs_gap);
    let mut best: Option<Incumbent> = None;
    let mut best_bound: Option<f64> = None;
    let mut status: Option<Status> = None;
    let (mut rounds, mut cuts_added, mut qp_solves, mut qp_improved) = (0usize, 0usize, 0usize, 0usize);
    let max_rounds = settings.max_oa_rounds.max(1);
    // The newest exchange generation looked at, and the points adopted from it by publisher.
    let mut exchange_seen = 0u64;
    let mut adopted: BTreeMap<&'static str, u64> = BTreeMap::new();
    // The smallest feasibility tolerance this solve may ask HiGHS for.
    let mut tolerance_floor = MIN_FEAS_TOL;

    while rounds < max_rounds {
        if session.time_up() {
            status = Some(Status::TimeLimit);
            break;
        }
        if is_mip && session.nodes_left() == Some(0) {
            status = Some(Status::NodeLimit);
            break;
        }
        rounds += 1;
        if let Some(shared) = session.exchange.as_ref().and_then(|ex| ex.newer_than(exchange_seen)) {
            // A point published for this form (possibly one of HiGHS's own improving solutions
            // that the round's pool missed): the MIP start when it beats ours by more than
            // HiGHS's tolerances move a cost, and tangents there, so that this round's bound is
            // tight where the incumbent is. It is rounded and clipped as HiGHS's own points are
            // and must then meet this solve's tolerances, whatever the exchange's were.
            exchange_seen = shared.generation;
            let x = clean_point(form, &shared.x, opts.feasibility_tol);
            let cost = form.objective_value(&x);
            let better = best.as_ref().is_none_or(|b| cost < b.cost - bound_slack(b.cost));
            if better && point_is_feasible(form, &x, opts.feasibility_tol, opts.feasibility_tol) {
                let budget = gap_budget(opts, cost);
                cuts_added += add_cuts_at(&mut built, &mut epis, std::slice::from_ref(&x), budget, session.feas_tol)?;
                best = Some(Incumbent { cost, x });
                *adopted.entry(shared.from).or_insert(0) += 1;
            }
        }
        session.configure(&mut built, rel, abs)?;
        if is_mip {
            match &best {
                Some(b) => built.highs.set_solution(&full_start(&b.x, &epis))?,
                None => {
                    let extra: Vec<(usize, f64)> = match &opts.start {
                        Some(start) => epis
                            .iter()
                            .filter(|e| e.coeffs.iter().all(|&(j, _)| j < start.len()))
                            .flat_map(|e| {
                                let s = e.inner(start).clamp(e.lo, e.hi);
                                [(e.s_col, s), (e.t_col, (s * s).min(e.t_upper()))]
                            })
                            .collect(),
                        None => Vec::new(),
                    };
                    session.apply_user_start(&mut built.highs, &extra)?;
                }
            }
        }
        let ctx = RunContext {
            collect: if is_mip { POOL_PER_ROUND } else { 0 },
            surrogate: true,
            incumbent: best.as_ref().map(|b| b.cost),
            bound_floor: best_bound,
        };
        let r: RunResult = session.run_with(&mut built, &ctx)?;
        if matches!(r.outcome, Outcome::Infeasible) && best.is_some() && session.feas_tol < opts.feasibility_tol {
            // Tangent cuts never cut off a feasible point, so "infeasible" after tightening the
            // feasibility tolerance means HiGHS cannot meet it (seen at 1e-10 on an objective of
            // 3e-3): go back to the requested tolerance for good and solve the round again.
            session.notes.push(format!(
                "round {rounds}: HiGHS found the model infeasible at feasibility tolerance {:e}; back to {:e}, \
                 no further tightening",
                session.feas_tol, opts.feasibility_tol
            ));
            session.feas_tol = opts.feasibility_tol;
            tolerance_floor = opts.feasibility_tol;
            continue;
        }
        if let Outcome::Error(name) = r.outcome {
            return Err(BackendError::Solver {
                backend: NAME,
                detail: format!("HiGHS did not solve the model: {name}"),
            });
        }
        let round_bound =
            r.bound.filter(|_| matches!(r.outcome, Outcome::Optimal | Outcome::TimeLimit | Outcome::NodeLimit));
        if let Some(b) = round_bound {
            let (merged, note) = merge_round_bound(best_bound, b, matches!(r.outcome, Outcome::Optimal));
            best_bound = Some(merged);
            if let Some(n) = note {
                session.notes.push(format!("round {rounds}: {n}"));
            }
        }
        let Some(x) = r.x.clone() else {
            status = Some(match r.outcome {
                Outcome::Infeasible if best.is_none() => Status::Infeasible,
                Outcome::Infeasible => {
                    session
                        .notes
                        .push("the linearised model became infeasible after adding cuts (numerical trouble)".into());
                    Status::NumericalError
                }
                Outcome::Unbounded => Status::Unbounded,
                Outcome::UnboundedOrInfeasible => session.resolve_unbounded_or_infeasible()?,
                Outcome::TimeLimit => Status::TimeLimit,
                Outcome::NodeLimit => Status::NodeLimit,
                Outcome::Optimal | Outcome::Numerical(_) | Outcome::Error(_) => {
                    session.notes.push(format!("round {rounds}: HiGHS ended with `{}` and no point", r.status_name));
                    Status::NumericalError
                }
            });
            break;
        };
        let cost = form.objective_value(&x);
        if best.as_ref().is_none_or(|b| cost < b.cost) {
            best = Some(Incumbent { cost, x: x.clone() });
        }
        // Points to refine at: the MILP's point, then its other improving solutions (best first).
        let mut new_points = vec![x];
        new_points.extend(r.pool.iter().rev().cloned());
        for p in &new_points[1..] {
            let c = form.objective_value(p);
            if best.as_ref().is_none_or(|b| c < b.cost) {
                best = Some(Incumbent { cost: c, x: p.clone() });
            }
        }

        if use_qp {
            // The best continuous point of each distinct integer assignment among them.
            let mut seen: Vec<Vec<f64>> = Vec::new();
            let candidates: Vec<Vec<f64>> = new_points.clone();
            for p in candidates {
                if seen.len() >= QP_PER_ROUND || session.time_up() {
                    break;
                }
                let assignment: Vec<f64> =
                    integer_cols.iter().map(|&j| p[j].round().clamp(form.columns[j].lb, form.columns[j].ub)).collect();
                if seen.contains(&assignment) || solved_assignments.contains(&assignment) {
                    continue;
                }
                if fixed_qp.is_none() {
                    let mut q = build(form, ObjectiveSpec::Linear, true)?;
                    q.highs.pass_hessian(&form.objective.hessian)?;
                    fixed_qp = Some(q);
                }
                let Some(q) = fixed_qp.as_mut() else { break };
                for (&j, &v) in integer_cols.iter().zip(&assignment) {
                    q.highs.change_col_bounds(j, v, v)?;
                }
                seen.push(assignment.clone());
                session.configure(q, rel, abs)?;
                let qr = session.run(q)?;
                qp_solves += 1;
                match (qr.outcome, qr.x) {
                    (Outcome::Optimal, Some(xq)) => {
                        solved_assignments.push(assignment);
                        let cq = form.objective_value(&xq);
                        if best.as_ref().is_none_or(|b| cq < b.cost) {
                            best = Some(Incumbent { cost: cq, x: xq.clone() });
                            qp_improved += 1;
                        }
                        new_points.push(xq);
                    }
                    (outcome, _) => {
                        session.notes.push(format!(
                            "round {rounds}: fixed-integer QP ended `{}` ({outcome:?}); kept the MILP point",
                            qr.status_name
                        ));
                    }
                }
            }
        }

        let upper = best.as_ref().map_or(f64::INFINITY, |b| b.cost);
        if let Some(lb) = best_bound.filter(|&lb| bound_above_point(lb, upper)) {
            // A lower bound above a feasible point's true cost is wrong (an earlier MILP was
            // reported optimal when it was not): keep only this round's bound, if consistent.
            best_bound = round_bound.filter(|&b| !bound_above_point(b, upper));
            session.notes.push(format!(
                "round {rounds}: HiGHS's bound {lb:.9e} lies above the true cost {upper:.9e} of a feasible point; \
                 discarded (kept {})",
                best_bound.map_or("none".to_string(), |b| format!("{b:.9e}"))
            ));
        }
        if let (Some(ex), Some(b)) = (&session.exchange, &best) {
            if let Some(g) = ex.publish(&b.x, NAME) {
                exchange_seen = exchange_seen.max(g);
            }
        }
        if opts.verbose {
            eprintln!(
                "highs OA round {rounds} ({:.3}s): MILP `{}` surrogate {:.9e} true {:.9e} best {:.9e} bound {} cuts {}",
                session.elapsed(),
                r.status_name,
                r.objective.unwrap_or(f64::NAN),
                cost,
                upper,
                best_bound.map_or("-".to_string(), |b| format!("{b:.9e}")),
                initial_cuts + cuts_added
            );
        }
        session.progress(Some(upper), best_bound);
        if best_bound.is_some_and(|lb| gap_closed(upper, lb, opts.rel_gap, opts.abs_gap)) {
            status = Some(Status::Optimal);
            break;
        }
        match r.outcome {
            Outcome::TimeLimit => {
                status = Some(Status::TimeLimit);
                break;
            }
            Outcome::NodeLimit => {
                status = Some(Status::NodeLimit);
                break;
            }
            Outcome::Numerical(name) => {
                session.notes.push(format!("round {rounds}: HiGHS ended with `{name}`"));
                status = Some(Status::NumericalError);
                break;
            }
            _ => {}
        }

        // Cuts: wherever the approximation is short of the square by more than a share of the
        // gap budget.
        let budget = gap_budget(opts, upper);
        // HiGHS's point obeys each row only up to its feasibility tolerance: every `t` may sit
        // that far below its cuts and every `s` that far off `cᵀx + offset`, so the surrogate
        // is uncertain by about `tol·Σ w(1 + 2|s|)`. When that exceeds a twentieth of the gap
        // budget, tighten the tolerance (cuts against that noise would separate nothing).
        let sensitivity = best
            .as_ref()
            .map_or(0.0, |b| epis.iter().map(|e| e.weight * (1.0 + 2.0 * e.inner(&b.x).abs())).sum::<f64>());
        if sensitivity > 0.0 {
            let wanted = (0.05 * budget / sensitivity).max(tolerance_floor);
            if wanted < 0.5 * session.feas_tol {
                session.feas_tol = wanted;
                session.notes.push(format!(
                    "round {rounds}: HiGHS feasibility tolerance tightened to {wanted:.1e} (its row tolerance, \
                     weighted by the squares' slopes, would exceed the gap budget {budget:.1e})"
                ));
            }
        }
        let added = add_cuts_at(&mut built, &mut epis, &new_points, budget, session.feas_tol)?;
        cuts_added += added;
        if is_mip {
            let k = session.objective_scale_for(upper);
            if k > 2.0 * built.scale {
                built.set_objective_scale(k)?;
                session.notes.push(format!(
                    "round {rounds}: HiGHS objective scaled by {k:.3e} (its absolute pruning tolerance would exceed the gap at this objective size)"
                ));
                continue;
            }
        }
        if added == 0 {
            // Nothing to separate at the points: the bracket is open by the MILP's own gap, or
            // by HiGHS's tolerances (the surrogate is exact at the point up to them).
            let milp_gap = match (r.objective, r.bound) {
                (Some(o), Some(b)) => o - b,
                _ => f64::INFINITY,
            };
            if milp_gap > 0.1 * budget && (rel > 0.0 || abs > 0.0) {
                rel = if rel > 1e-12 { rel / 10.0 } else { 0.0 };
                abs = if abs > 1e-15 { abs / 10.0 } else { 0.0 };
                session
                    .notes
                    .push(format!("round {rounds}: no cut separates; MILP gaps tightened to {rel:e} / {abs:e}"));
            } else if session.feas_tol > tolerance_floor && session.tighten_tolerance() {
                session.feas_tol = session.feas_tol.max(tolerance_floor);
                session.notes.push(format!(
                    "round {rounds}: no cut separates; HiGHS feasibility tolerance tightened to {:e}",
                    session.feas_tol
                ));
            } else {
                session.notes.push(format!(
                    "round {rounds}: no cut separates: the surrogate is exact at the point up to HiGHS's tightest \
                     tolerance ({:e}), yet the bracket [{}, {upper}] stays open by more than the gap budget {budget:.1e}; \
                     the requested gap is below what the solver resolves at this objective size",
                    session.feas_tol,
                    best_bound.map_or(f64::NEG_INFINITY, |b| b)
                ));
                status = Some(Status::NumericalError);
                break;
            }
        }
    }

    let status = match status {
        Some(s) => s,
        None => {
            let closed = match (&best, best_bound) {
                (Some(b), Some(lb)) => gap_closed(b.cost, lb, opts.rel_gap, opts.abs_gap),
                _ => false,
            };
            if closed {
                Status::Optimal
            } else {
                session.notes.push(format!(
                    "outer-approximation round limit (highs.max_oa_rounds = {max_rounds}) reached with the bracket open; \
                     reported as node_limit"
                ));
                Status::NodeLimit
            }
        }
    };

    let mut report = SolveReport::empty(NAME, status);
    let decided_empty = matches!(status, Status::Infeasible | Status::Unbounded);
    if !decided_empty {
        if let Some(b) = best {
            report.surrogate_objective = Some(form.user_objective(surrogate_value(form, &epis, &b.x)));
            report.set_point(form, b.x);
        }
        report.bound = best_bound.map(|b| form.user_objective(b));
    }
    let kind = if is_mip { "MILP" } else { "LP" };
    let mut note = format!(
        "outer approximation ({kind}): {rounds} round(s), {} squares, {initial_cuts} initial tangent cuts + {cuts_added} added",
        epis.len()
    );
    if use_qp {
        note.push_str(&format!(
            "; {qp_solves} fixed-integer QP solve(s) on HiGHS's QP solver, {qp_improved} improved the incumbent"
        ));
    }
    if let Some(g) = report.gap() {
        note.push_str(&format!("; final gap {g:.3e}"));
    }
    session.notes.push(note);
    if let Some(note) = adoption_note(&adopted, "as a round's MIP start") {
        session.notes.push(note);
    }
    Ok(report)
}

/// Slack allowed between MILP bounds of successive rounds, and between a bound and a feasible
/// point's cost, before they count as contradictions (HiGHS's tolerances move them slightly).
fn bound_slack(v: f64) -> f64 {
    1e-6 * v.abs().max(1.0)
}

/// True when a lower bound lies above a feasible point's cost by more than [`bound_slack`].
fn bound_above_point(bound: f64, cost: f64) -> bool {
    cost.is_finite() && bound > cost + bound_slack(cost)
}

/// Merges a round's MILP bound into the bound so far. Every bound is a valid lower bound on the
/// MIQP, so the larger is kept. A round solved to optimality has all the earlier rounds' cuts,
/// so its optimum can only rise: a drop beyond [`bound_slack`] means an earlier round was
/// reported optimal when it was not, so the smaller (this round's) bound is kept, with a note
/// saying so. A round stopped at a limit (`solved` false) has only its open tree's bound, which
/// may well lie below an earlier round's optimum: no contradiction, the larger is kept.
fn merge_round_bound(so_far: Option<f64>, round: f64, solved: bool) -> (f64, Option<String>) {
    match so_far {
        Some(b) if solved && round < b - bound_slack(b) => (
            round,
            Some(format!(
                "HiGHS's bound fell from {b:.9e} to {round:.9e} after adding cuts, which a correct \
                 solve cannot do; kept the smaller"
            )),
        ),
        Some(b) => (b.max(round), None),
        None => (round, None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_bounds_rise_and_a_drop_keeps_the_smaller() {
        assert_eq!(merge_round_bound(None, -10.0, true), (-10.0, None));
        assert_eq!(merge_round_bound(Some(-10.0), -9.0, true), (-9.0, None));
        // A tiny drop is tolerance, not a contradiction.
        assert_eq!(merge_round_bound(Some(-10.0), -10.000001, true), (-10.0, None));
        // The case seen on HiGHS: round 1 "optimal" at -807.5, round 2 at -922.4.
        let (b, note) = merge_round_bound(Some(-807.5), -922.4, true);
        assert_eq!(b, -922.4);
        assert!(note.is_some_and(|n| n.contains("fell")));
        // A round stopped at its time limit (the sagittal wall scene: round 1 optimal at
        // -1757.10, round 2 stopped with its open tree at -1846.85) keeps the earlier optimum.
        assert_eq!(merge_round_bound(Some(-1757.1), -1846.85, false), (-1757.1, None));
        assert_eq!(merge_round_bound(Some(-1757.1), -1750.0, false), (-1750.0, None));
    }

    #[test]
    fn a_bound_above_a_feasible_cost_is_detected() {
        assert!(bound_above_point(-807.5, -921.4));
        assert!(!bound_above_point(-921.4000001, -921.4));
        assert!(!bound_above_point(5.0, f64::INFINITY));
    }

    #[test]
    fn gap_closure_is_absolute_or_relative() {
        assert!(gap_closed(1.0, 1.0 - 1e-7, 1e-6, 0.0));
        assert!(!gap_closed(1.0, 1.0 - 1e-5, 1e-6, 0.0));
        assert!(gap_closed(0.0, -1e-10, 1e-6, 1e-9));
        assert!(!gap_closed(0.0, -1e-8, 1e-6, 1e-9));
    }
}
