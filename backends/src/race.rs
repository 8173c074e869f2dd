//! The race ([`BackendKind::Race`]): every compiled backend solves the same form at once, each
//! on its own thread(s); the first to decide (optimal, infeasible or unbounded) wins, and the
//! others are stopped through [`SolveOptions::interrupt`].
//!
//! Why: the two backends are strong on different scenes (on the planner's problem set `bnb`
//! decides the 2-finger lift at its root in a fifth of HiGHS's time, HiGHS the 2-finger pivots
//! in a third of `bnb`'s), and a machine with two cores can run both for the price of one. The
//! winner's report is returned as it is (its backend, nodes and bound are the winner's), with
//! a note naming the winner and how each other backend ended; its verdict is the winner's own
//! proof, so the race needs no trust beyond the backends'.
//!
//! **The entrants share incumbents** through an [`IncumbentExchange`] (the caller's, when its
//! options carry one for this form, else the race's own; see [`crate::exchange`] for which
//! points each publishes and when): each adopts a published point that beats its own, `bnb`
//! between node batches (as its cutoff), HiGHS at the start of an outer-approximation round
//! (as the MIP start, with tangents there). On the 2-finger in-place rotation `bnb`
//! takes HiGHS's first-round optimum as its cutoff and decides in 45 nodes instead of 78
//! (BENCHMARKS.md, "Sharing incumbents in the race"). The verdict is still the winner's own
//! proof: its bound against a point the exchange checked against the form.
//!
//! Each entrant gets the caller's options otherwise as they are: `threads` is per entrant, a
//! MIP start goes to both, and a progress callback or a verbose log hears from both,
//! interleaved.
//!
//! A loser stops at its next check of the signal: `bnb` between the interior-point iterations
//! of its node solves, HiGHS at its interrupt callbacks (between the simplex iterations of an LP
//! or QP, and at the MIP solver's limit checks, which its presolve and its node LPs do not
//! reach). **The race returns as soon as the winner decides**, without waiting for the losers:
//! HiGHS in its presolve took up to 101 ms to reach a check on the 2-finger lift and 175 ms on
//! the in-place rotation, and the caller has its answer by then. The losers keep their thread
//! until they stop, and each is left in a registry: [`join_stragglers`] waits for them. The
//! bench calls it before each run, outside the timed part, so that no run shares the cores
//! with the last run's loser; exact mode calls it before each round's solve, and the `mico`
//! program before it exits. Until a loser stops it may still publish to the exchange and, with
//! `verbose`, print HiGHS's log. It no longer calls the caller's progress callback: the race
//! closes that gate before it returns (and when its own thread panics).
//!
//! **An `infeasible` is refuted by a checked point.** When an entrant reports the form
//! infeasible while the exchange already holds a point it checked against the form (published by
//! any entrant), the report is a contradiction, not a verdict: the race counts it as that
//! entrant's failure, says so in its notes, and waits for the others. HiGHS 1.16 has reported a
//! feasible model infeasible (README, "A wrong verdict of HiGHS 1.16"). The guard covers a
//! point published before the report arrives, not one found later.
//!
//! When no backend decides (every one at a limit, or failed), the report with an incumbent and
//! the smaller gap is returned (an incumbent beats none, a bound breaks the tie), and the notes
//! say so. A backend that returns an error loses; the race fails only when every backend does,
//! with the first error.

use crate::exchange::IncumbentExchange;
use crate::options::{Progress, ProgressCallback};
use crate::{Backend, BackendError, BackendKind, SolveOptions, SolveReport, Status};
use mico_dsl::StandardForm;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex, PoisonError, RwLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How often the race looks at the caller's own [`SolveOptions::interrupt`] while it waits.
const POLL: Duration = Duration::from_millis(5);

/// The threads of losers that were still stopping when their race returned.
static STRAGGLERS: Mutex<Vec<JoinHandle<()>>> = Mutex::new(Vec::new());

/// Waits until every loser that a race left running has stopped (see the module
/// documentation). A loser stops at its next check of the race's stop signal, usually within
/// milliseconds; call this before timing another solve, or before a process's work is done.
pub fn join_stragglers() {
    let handles = std::mem::take(&mut *STRAGGLERS.lock().unwrap_or_else(PoisonError::into_inner));
    for h in handles {
        // an entrant's panic is caught inside its thread: a join error cannot carry one
        let _ = h.join();
    }
}

/// How many losers of past races are still running.
pub fn stragglers_running() -> usize {
    let mut list = STRAGGLERS.lock().unwrap_or_else(PoisonError::into_inner);
    list.retain(|h| !h.is_finished());
    list.len()
}

/// The caller's progress callback behind a gate the race closes before it returns, so that a
/// loser still stopping cannot call it afterwards. The lock makes closing wait for a call in
/// progress.
struct ProgressGate {
    open: Arc<RwLock<bool>>,
}

impl ProgressGate {
    /// The gate, and the callback to hand the entrants in place of `inner`.
    fn new(inner: ProgressCallback) -> (Self, ProgressCallback) {
        let open = Arc::new(RwLock::new(true));
        let gate = open.clone();
        let gated: ProgressCallback = Arc::new(move |p: &Progress| {
            let is_open = gate.read().unwrap_or_else(PoisonError::into_inner);
            if *is_open {
                inner(p);
            }
        });
        (ProgressGate { open }, gated)
    }

    fn close(&self) {
        *self.open.write().unwrap_or_else(PoisonError::into_inner) = false;
    }
}

/// Raises the stop signal and closes the progress gate when the race's own thread leaves
/// `solve`, by a return or by a panic: entrants still running then stop at their next check.
struct StopOnExit<'a> {
    stop: &'a AtomicBool,
    gate: Option<&'a ProgressGate>,
}

impl Drop for StopOnExit<'_> {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(g) = self.gate {
            g.close();
        }
    }
}

/// The race over every compiled backend (see the module documentation).
#[derive(Clone, Copy, Debug, Default)]
pub struct RaceBackend;

impl RaceBackend {
    /// The backends that take part: every compiled one.
    pub fn entrants() -> Vec<BackendKind> {
        BackendKind::compiled()
    }
}

/// How the race's note in a report begins.
const NOTE_PREFIX: &str = "race: ";

/// The race's account of a report it returned (who won, how the others ended), `None` for a
/// report that did not come from a race.
pub fn summary(report: &SolveReport) -> Option<&str> {
    report.note_after(NOTE_PREFIX)
}

/// The error when no backend is compiled in.
fn nothing_compiled() -> BackendError {
    BackendError::NotCompiled { backend: "race", feature: BackendKind::Race.feature() }
}

/// A finished entrant.
struct Finish {
    kind: BackendKind,
    result: Result<SolveReport, BackendError>,
    seconds: f64,
}

/// `result` unchanged, unless it reports the form infeasible while `exchange` holds a point
/// that passed its check against the form: then an error saying so (see the module
/// documentation).
fn refute_infeasible(
    kind: BackendKind,
    result: Result<SolveReport, BackendError>,
    exchange: &IncumbentExchange,
) -> Result<SolveReport, BackendError> {
    match result {
        Ok(r) if r.status == Status::Infeasible => match exchange.newer_than(0) {
            Some(p) => Err(BackendError::Solver {
                backend: kind.name(),
                detail: format!(
                    "reported infeasible, refuted by a feasible point from {} (cost {:e}) checked against the form",
                    p.from, p.cost
                ),
            }),
            None => Ok(r),
        },
        other => other,
    }
}

/// True when a report ends the race.
fn decides(r: &SolveReport) -> bool {
    r.status.is_decided() || r.status == Status::Unbounded
}

/// The better of two undecided reports: an incumbent beats none, then the smaller gap, then a
/// bound beats none; `a` on a tie.
fn better_undecided<'a>(a: &'a SolveReport, b: &'a SolveReport) -> &'a SolveReport {
    match (a.has_incumbent(), b.has_incumbent()) {
        (true, false) => return a,
        (false, true) => return b,
        _ => {}
    }
    let gap = |r: &SolveReport| r.gap().unwrap_or(f64::INFINITY);
    if gap(b) < gap(a) || (gap(b) == gap(a) && a.bound.is_none() && b.bound.is_some()) {
        b
    } else {
        a
    }
}

fn describe(f: &Finish) -> String {
    match &f.result {
        Ok(r) => format!("{} {} after {:.3} s", f.kind, r.status, f.seconds),
        Err(e) => format!("{} failed after {:.3} s ({e})", f.kind, f.seconds),
    }
}

impl Backend for RaceBackend {
    fn name(&self) -> &'static str {
        "race"
    }

    fn solve(&self, form: &StandardForm, opts: &SolveOptions) -> Result<SolveReport, BackendError> {
        // options every backend checks: a bad one is the caller's error, not a lost race
        opts.validate()?;
        let entrants = Self::entrants();
        let Some(&only) = entrants.first() else {
            return Err(nothing_compiled());
        };
        if entrants.len() == 1 {
            let mut r = only.instance()?.solve(form, opts)?;
            r.notes.push(format!("{NOTE_PREFIX}{only} is the only compiled backend"));
            return Ok(r);
        }
        let started = Instant::now();
        let stop = Arc::new(AtomicBool::new(false));
        if opts.interrupted() {
            stop.store(true, Ordering::Relaxed);
        }
        // the caller's exchange when it gives one for this form, else the race's own
        let exchange = opts
            .exchange_for(form)
            .unwrap_or_else(|| Arc::new(IncumbentExchange::new(form, opts.feasibility_tol, opts.bnb.integrality_tol)));
        let (gate, progress) = match opts.progress.clone() {
            Some(cb) => {
                let (g, p) = ProgressGate::new(cb);
                (Some(g), Some(p))
            }
            None => (None, None),
        };
        let _exit = StopOnExit { stop: &stop, gate: gate.as_ref() };
        let entrant_opts =
            SolveOptions { interrupt: Some(stop.clone()), exchange: Some(exchange.clone()), progress, ..opts.clone() };
        // Owned by the entrants' threads, which may outlive this call (losers still stopping).
        let shared_form = Arc::new(form.clone());
        let mut finishes: Vec<Finish> = Vec::with_capacity(entrants.len());
        let mut winner: Option<usize> = None;
        let (tx, rx) = mpsc::channel::<Finish>();
        let mut handles: Vec<(BackendKind, JoinHandle<()>)> = Vec::with_capacity(entrants.len());
        for &kind in &entrants {
            let tx = tx.clone();
            let o = entrant_opts.clone();
            let f = shared_form.clone();
            let spawned = std::thread::Builder::new().name(format!("race-{kind}")).spawn(move || {
                // a panicking entrant loses (as one returning an error), and the race goes on
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    kind.instance().and_then(|b| b.solve(&f, &o))
                }))
                .unwrap_or_else(|_| {
                    Err(BackendError::Solver { backend: kind.name(), detail: "the solve panicked".into() })
                });
                // the race may have returned already: a loser's result then goes nowhere
                let _ = tx.send(Finish { kind, result, seconds: started.elapsed().as_secs_f64() });
            });
            match spawned {
                Ok(h) => handles.push((kind, h)),
                Err(e) => finishes.push(Finish {
                    kind,
                    result: Err(BackendError::Solver { backend: kind.name(), detail: format!("no thread: {e}") }),
                    seconds: started.elapsed().as_secs_f64(),
                }),
            }
        }
        drop(tx);
        while finishes.len() < entrants.len() && winner.is_none() {
            match rx.recv_timeout(POLL) {
                Ok(mut f) => {
                    f.result = refute_infeasible(f.kind, f.result, &exchange);
                    if f.result.as_ref().is_ok_and(decides) {
                        stop.store(true, Ordering::Relaxed);
                        winner = Some(finishes.len());
                    }
                    finishes.push(f);
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if opts.interrupted() {
                        stop.store(true, Ordering::Relaxed);
                    }
                }
                // every entrant has sent
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
        }
        // Losers that already stopped are reported as they ended; the others are left to stop.
        while let Ok(mut f) = rx.try_recv() {
            f.result = refute_infeasible(f.kind, f.result, &exchange);
            finishes.push(f);
        }
        if let Some(g) = &gate {
            g.close();
        }
        // losers left running were told to stop when the winner decided
        let stopped_at = winner.map_or(0.0, |w| finishes[w].seconds);
        let mut left: Vec<String> = Vec::new();
        {
            let mut list = STRAGGLERS.lock().unwrap_or_else(PoisonError::into_inner);
            list.retain(|h| !h.is_finished());
            for (kind, h) in handles {
                if finishes.iter().any(|f| f.kind == kind) {
                    // it has sent its result: only the thread's exit is left
                    let _ = h.join();
                } else {
                    left.push(format!("{kind} told to stop after {stopped_at:.3} s, still stopping at return"));
                    list.push(h);
                }
            }
        }
        let others = |keep: usize| -> Vec<String> {
            finishes.iter().enumerate().filter(|(i, _)| *i != keep).map(|(_, f)| describe(f)).collect()
        };
        let pick = winner.or_else(|| {
            finishes
                .iter()
                .enumerate()
                .filter_map(|(i, f)| f.result.as_ref().ok().map(|r| (i, r)))
                .reduce(|a, b| if std::ptr::eq(better_undecided(a.1, b.1), b.1) { b } else { a })
                .map(|(i, _)| i)
        });
        let Some(i) = pick else {
            // every entrant failed: the first error
            let first = finishes.into_iter().map(|f| f.result).find_map(Result::err);
            return Err(first.unwrap_or_else(nothing_compiled));
        };
        let mut rest = others(i);
        rest.extend(left);
        let f = finishes.swap_remove(i);
        let seconds = f.seconds;
        let kind = f.kind;
        let mut report = f.result?;
        let how = if winner.is_some() { "decided first" } else { "holds the better result (no backend decided)" };
        report.notes.push(format!("{NOTE_PREFIX}{kind} {how} after {seconds:.3} s; {}", rest.join("; ")));
        // the race's own clock: until it returns (losers still stopping are not waited for)
        report.seconds = started.elapsed().as_secs_f64();
        Ok(report)
    }

    fn relaxation_ranges(
        &self,
        form: &StandardForm,
        queries: &[crate::RangeQuery],
        opts: &SolveOptions,
    ) -> Result<(Vec<crate::Range>, crate::TightenStats), BackendError> {
        // LPs: no race, the first compiled backend (HiGHS when compiled) solves them
        let first = Self::entrants().into_iter().next().ok_or_else(nothing_compiled)?;
        first.instance()?.relaxation_ranges(form, queries, opts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(status: Status, objective: Option<f64>, bound: Option<f64>) -> SolveReport {
        let mut r = SolveReport::empty("x", status);
        r.objective = objective;
        r.bound = bound;
        if objective.is_some() {
            r.values = Some(vec![]);
        }
        r
    }

    #[test]
    fn a_closed_progress_gate_forwards_nothing() {
        use std::sync::atomic::AtomicUsize;
        let calls = Arc::new(AtomicUsize::new(0));
        let counter = calls.clone();
        let (gate, gated) = ProgressGate::new(Arc::new(move |_| {
            counter.fetch_add(1, Ordering::SeqCst);
        }));
        let p = Progress { nodes: 1, open: 0, incumbent: None, bound: None, seconds: 0.0 };
        gated(&p);
        assert_eq!(calls.load(Ordering::SeqCst), 1);
        gate.close();
        gated(&p);
        gated(&p);
        assert_eq!(calls.load(Ordering::SeqCst), 1);
    }

    #[test]
    fn an_infeasible_report_is_refuted_by_a_checked_point_only() {
        use mico_dsl::{lower, LinearConstraint, LowerOptions, Model, VarSpec};
        // x + y ≥ 1 over binaries: (1, 0) is feasible, (0, 0) is not
        let mut m = Model::new("refute");
        let x = m.add_var(VarSpec::binary().named("x")).unwrap();
        let y = m.add_var(VarSpec::binary().named("y")).unwrap();
        m.add(LinearConstraint::geq(1.0 * x + 1.0 * y, 1.0)).unwrap();
        m.minimize(1.0 * x + 2.0 * y).unwrap();
        let form = lower(&m, &LowerOptions::default()).unwrap().form;
        let exchange = IncumbentExchange::new(&form, 1e-7, 1e-6);
        let infeasible = || Ok(report(Status::Infeasible, None, None));
        // nothing published: the verdict stands
        assert!(refute_infeasible(BackendKind::Highs, infeasible(), &exchange).is_ok());
        // an infeasible point is not kept, so it refutes nothing
        assert!(exchange.publish(&[0.0, 0.0], "bnb").is_none());
        assert!(refute_infeasible(BackendKind::Highs, infeasible(), &exchange).is_ok());
        assert!(exchange.publish(&[1.0, 0.0], "bnb").is_some());
        let err = refute_infeasible(BackendKind::Highs, infeasible(), &exchange).unwrap_err().to_string();
        assert!(err.contains("reported infeasible") && err.contains("from bnb"), "{err}");
        // other reports pass unchanged
        let optimal = refute_infeasible(BackendKind::Bnb, Ok(report(Status::Optimal, Some(1.0), Some(1.0))), &exchange);
        assert_eq!(optimal.unwrap().status, Status::Optimal);
        let limit = refute_infeasible(BackendKind::Bnb, Ok(report(Status::TimeLimit, None, Some(0.0))), &exchange);
        assert_eq!(limit.unwrap().status, Status::TimeLimit);
    }

    #[test]
    fn an_undecided_race_keeps_the_incumbent_then_the_smaller_gap() {
        let none = report(Status::TimeLimit, None, Some(-10.0));
        let wide = report(Status::TimeLimit, Some(-5.0), Some(-10.0));
        let narrow = report(Status::TimeLimit, Some(-6.0), Some(-7.0));
        assert!(std::ptr::eq(better_undecided(&none, &wide), &wide));
        assert!(std::ptr::eq(better_undecided(&wide, &none), &wide));
        assert!(std::ptr::eq(better_undecided(&wide, &narrow), &narrow));
        assert!(std::ptr::eq(better_undecided(&narrow, &wide), &narrow));
        let bare = report(Status::TimeLimit, None, None);
        assert!(std::ptr::eq(better_undecided(&bare, &none), &none));
        assert!(decides(&report(Status::Infeasible, None, None)));
        assert!(!decides(&report(Status::NodeLimit, Some(1.0), Some(0.0))));
    }
}
