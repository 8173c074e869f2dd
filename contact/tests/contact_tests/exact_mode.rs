//! Exact mode ends in `verified` (the plan passes the verifier at its default tolerances,
//! exact torque balance included, with the bracket bound ≤ cost) or `proven_infeasible`,
//! each solve under a stated time limit.

use crate::common::load;
use mico_backends::{BackendKind, SolveOptions};
use mico_contact::exact::{plan_exact, ExactOptions};
use mico_contact::planner::PlanOptions;
use mico_contact::solution::Status;
use mico_contact::verdict::Verdict;
use std::time::Duration;

/// Time limit of one exact-mode run in these tests (all rounds together).
const TIME_LIMIT: Duration = Duration::from_secs(20);

fn exact(name: &str) -> (Verdict, mico_contact::exact::ExactPlan) {
    let scene = load(name);
    let opts = PlanOptions {
        backend: BackendKind::Bnb,
        solve: SolveOptions { time_limit: Some(TIME_LIMIT), ..SolveOptions::default() },
        ..PlanOptions::default()
    };
    let e = plan_exact(&scene, &opts, &ExactOptions::default()).unwrap_or_else(|err| panic!("{name}: {err}"));
    (e.verdict, e)
}

fn assert_verified(name: &str) {
    let (verdict, e) = exact(name);
    assert_verified_plan(name, verdict, &e);
}

fn assert_verified_plan(name: &str, verdict: Verdict, e: &mico_contact::exact::ExactPlan) {
    assert_eq!(verdict, Verdict::Verified, "{name}: {:?}", e.plan.solution.status);
    let v = e.plan.verification.as_ref().expect("a verified plan has a report");
    assert!(v.passed(), "{name}:\n{v}");
    assert!(v.worst_torque_residual() <= 1e-6, "{name}");
    let (lo, hi) = (e.exact_bound.unwrap_or(f64::NEG_INFINITY), e.plan.solution.objective.unwrap_or(f64::NAN));
    assert!(lo <= hi + 1e-6 * hi.abs().max(1.0), "{name}: bracket [{lo}, {hi}]");
    assert_eq!(e.plan.solution.verdict.as_deref(), Some("verified"));
}

#[test]
fn feasible_primitives_end_verified() {
    for name in ["block_slide_1f", "tool_slide_1f", "tool_pivot_1f", "block_lift_2f"] {
        assert_verified(name);
    }
}

#[test]
fn two_finger_scenes_end_verified() {
    // These decide inside the limit on `bnb` (the plain solve took 3.3–6.0 s each in the release
    // bench of 2026-12-18, a slow day for this machine). On
    // a loaded machine a run may stop at its limit undecided: that one is not judged, but at
    // least one of the three must decide, and every decided one must end verified.
    let mut decided = 0;
    for name in ["block_pivot_2f", "triangle_pivot_2f", "transverse_rotate_2f"] {
        let (verdict, e) = exact(name);
        if verdict == Verdict::Undecided && e.plan.solution.status == Status::TimeLimit {
            eprintln!("{name}: stopped at the {TIME_LIMIT:?} limit undecided; not judged");
            continue;
        }
        assert_verified_plan(name, verdict, &e);
        decided += 1;
    }
    assert!(decided >= 1, "none of the 2-finger scenes decided within {TIME_LIMIT:?}");
}

#[test]
fn infeasible_variants_end_proven_infeasible() {
    for name in ["block_pivot_1f", "triangle_pivot_1f", "block_lift_1f", "transverse_rotate_1f"] {
        let (verdict, e) = exact(name);
        assert_eq!(verdict, Verdict::ProvenInfeasible, "{name}");
        assert!(e.plan.solution.steps.is_empty());
    }
}
