//! `bnb`'s reduced-cost tightening (`BnbSettings::reduced_cost_tightening`) on the planner: on
//! the 2-finger block pivot it narrows integer columns against the incumbent, and the optimum
//! is the same with it on or off, and HiGHS's (an independent solver on the MILP with the
//! cost's outer approximation).

use crate::common::plan_with_bnb_settings;
use mico_backends::{BackendKind, BnbSettings, SolveReport};
use mico_contact::planner::Plan;
use mico_contact::solution::Status;
use std::time::Duration;

/// Per-solve time limit: the pivot takes 3–5 s on `bnb` (release build) either way; the limit
/// only keeps a stuck solve from stalling the tests.
const TIME_LIMIT: Duration = Duration::from_secs(120);

fn solve(backend: BackendKind, reduced_cost_tightening: bool) -> Plan {
    let bnb = BnbSettings { reduced_cost_tightening, ..BnbSettings::default() };
    plan_with_bnb_settings("block_pivot_2f", backend, bnb, TIME_LIMIT)
}

/// The narrowed bounds of a `bnb` report (its `reduced-cost tightening: N ...` note), `None`
/// when the note is missing.
fn fixings(r: &SolveReport) -> Option<u64> {
    r.notes.iter().find_map(|n| n.strip_prefix("reduced-cost tightening: ")?.split(' ').next()?.parse().ok())
}

#[test]
fn reduced_cost_tightening_keeps_the_block_pivots_optimum() {
    if !BackendKind::Bnb.is_compiled() {
        return;
    }
    let on = solve(BackendKind::Bnb, true);
    let off = solve(BackendKind::Bnb, false);
    for (name, p) in [("on", &on), ("off", &off)] {
        assert_eq!(p.solution.status, Status::Optimal, "tightening {name}: {:?}", p.report.notes);
    }
    let n = fixings(&on.report).unwrap_or_else(|| panic!("no tightening note in {:?}", on.report.notes));
    assert!(n > 0, "the tightening never fired: {:?}", on.report.notes);
    assert_eq!(fixings(&off.report), None, "off writes no note: {:?}", off.report.notes);
    eprintln!("nodes: tightening on {} ({n} bounds narrowed), off {}", on.report.nodes, off.report.nodes);
    let (a, b) = (on.solution.objective.unwrap(), off.solution.objective.unwrap());
    assert!((a - b).abs() <= 1e-6 * a.abs().max(1.0), "on {a}, off {b}");
    // each bound is a valid lower bound on the other run's optimum
    for (name, p, other) in [("on", &on, b), ("off", &off, a)] {
        let bound = p.solution.bound.unwrap();
        assert!(bound <= other + 1e-6 * other.abs().max(1.0), "{name}: bound {bound} above {other}");
    }
    if BackendKind::Highs.is_compiled() {
        let h = solve(BackendKind::Highs, true);
        assert_eq!(h.solution.status, Status::Optimal, "{:?}", h.report.notes);
        let c = h.solution.objective.unwrap();
        assert!((a - c).abs() <= 1e-6 * a.abs().max(1.0), "bnb {a}, HiGHS {c}");
    }
}
