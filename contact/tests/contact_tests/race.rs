//! The race (`--backend race`) on the planner: it returns the single backends' verdicts and
//! optima, its plan passes the verifier, and an interrupt raised in the middle of a long solve
//! stops it (and both its entrants) long before the time limit, with a valid bracket.

use crate::common::load;
use mico_backends::{BackendKind, SolveOptions};
use mico_contact::planner::{plan, Plan, PlanOptions};
use mico_contact::solution::Status;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Per-solve time limit: both scenes decide within a second (release); the limit only keeps a
/// stuck solve from stalling the tests.
const TIME_LIMIT: Duration = Duration::from_secs(60);

fn solve(name: &str, backend: BackendKind, interrupt: Option<Arc<AtomicBool>>) -> Plan {
    let opts = PlanOptions {
        backend,
        solve: SolveOptions { time_limit: Some(TIME_LIMIT), interrupt, ..crate::common::solve_options() },
        ..crate::common::plan_options()
    };
    plan(&load(name), &opts).unwrap_or_else(|e| panic!("{name} on {backend}: {e}"))
}

#[test]
fn the_race_returns_the_single_backends_verdicts() {
    if BackendKind::compiled().len() < 2 {
        return;
    }
    for name in ["block_lift_2f", "block_pivot_1f"] {
        let race = solve(name, BackendKind::Race, None);
        assert!(race.report.notes.iter().any(|n| n.starts_with("race: ")), "{name}: {:?}", race.report.notes);
        for kind in BackendKind::compiled() {
            let single = solve(name, kind, None);
            assert_eq!(race.solution.status, single.solution.status, "{name}: race against {kind}");
            if let (Some(a), Some(b)) = (race.solution.objective, single.solution.objective) {
                assert!((a - b).abs() <= 1e-6 * a.abs().max(1.0), "{name}: race {a}, {kind} {b}");
            }
        }
        if race.solution.status == Status::Optimal {
            let v = race.verification.as_ref().expect("an optimal plan is verified");
            assert!(v.passed_up_to_relaxation(), "{name}: the race's plan fails the verifier");
        }
    }
}

#[test]
fn an_interrupt_stops_a_long_solve_on_every_backend() {
    // the sagittal wall scene runs past 20 s on both backends
    let mut kinds = BackendKind::compiled();
    if kinds.len() > 1 {
        kinds.push(BackendKind::Race);
    }
    for kind in kinds {
        let flag = Arc::new(AtomicBool::new(false));
        let raiser = {
            let flag = flag.clone();
            std::thread::spawn(move || {
                std::thread::sleep(Duration::from_millis(500));
                flag.store(true, Ordering::Relaxed);
            })
        };
        let p = solve("wall_push_pivot_lift_2f", kind, Some(flag));
        raiser.join().unwrap();
        assert_eq!(p.solution.status, Status::Interrupted, "{kind}: {:?}", p.report.notes);
        // stopped within a few node solves of the signal, not at the 60 s limit
        assert!(p.report.seconds < 20.0, "{kind}: stopped after {} s", p.report.seconds);
        if let (Some(o), Some(b)) = (p.report.objective, p.report.bound) {
            assert!(b <= o + 1e-6 * o.abs().max(1.0), "{kind}: bound {b} above the objective {o}");
        }
    }
}
