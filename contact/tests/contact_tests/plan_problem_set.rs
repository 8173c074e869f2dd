//! The paper's problem set on every compiled backend, each solve under a stated time limit.
//!
//! For every scene and backend: the plan (if any) goes through the verifier, which must pass
//! every check except, possibly, the exact torque balance, whose residual must then stay within
//! what the McCormick envelopes allow (the relaxation may be feasible where physics is not).
//! Where a solve decides, its verdict is asserted against the physics (`EXPECTED`, from the
//! paper and from the independent per-step exact check behind `tests/data/plans/`); where it
//! hits the limit, bound ≤ incumbent. Where both backends decide they agree: same status, and
//! the `bnb` optimum (exact MIQP) lies in the HiGHS bracket [bound, true cost].

use crate::common;

use crate::common::load;
use mico_backends::{BackendKind, SolveOptions};
use mico_contact::planner::{plan, Plan, PlanOptions};
use mico_contact::solution::Status;
use std::time::Duration;

/// Per-solve time limit of these tests (full solves run in `mico bench`).
const TIME_LIMIT: Duration = Duration::from_secs(8);

/// Whether the relaxed model (M = 4) must be feasible: `Some(true)` for scenes with an exact
/// plan (feasible physics ⇒ feasible relaxation), `Some(false)` for scenes whose relaxation is
/// proven infeasible, `None` where only the exact mode of the refinement can decide.
const EXPECTED: &[(&str, Option<bool>)] = &[
    ("block_slide_1f", Some(true)),
    ("block_pivot_2f", Some(true)),
    ("block_lift_2f", Some(true)),
    ("triangle_pivot_2f", Some(true)),
    ("tool_slide_1f", Some(true)),
    ("tool_pivot_1f", Some(true)),
    ("transverse_rotate_2f", Some(true)),
    ("transverse_push_curve_1f", None),
    ("wall_push_pivot_lift_2f", Some(true)),
    ("transverse_wall_slide_pivot_2f", Some(true)),
    ("block_pivot_1f", None),
    ("triangle_pivot_1f", Some(false)),
    ("block_lift_1f", Some(false)),
    ("transverse_rotate_1f", Some(false)),
];

fn solve(name: &str, backend: BackendKind) -> Plan {
    let scene = load(name);
    let opts = PlanOptions {
        backend,
        // the planner's defaults, as `mico solve` uses them
        solve: SolveOptions { time_limit: Some(TIME_LIMIT), ..PlanOptions::default().solve },
        ..PlanOptions::default()
    };
    plan(&scene, &opts).unwrap_or_else(|e| panic!("{name} on {backend}: {e}"))
}

fn check_one(name: &str, backend: BackendKind, p: &Plan) {
    let s = &p.solution;
    let expected = EXPECTED.iter().find(|e| e.0 == name).map(|e| e.1).unwrap_or_else(|| panic!("{name} not listed"));
    match s.status {
        Status::Optimal => assert_ne!(expected, Some(false), "{name} on {backend}: feasible, expected infeasible"),
        Status::Infeasible => assert_ne!(expected, Some(true), "{name} on {backend}: infeasible, expected feasible"),
        _ => {
            if let (Some(o), Some(b)) = (s.objective, s.bound) {
                assert!(b <= o + 1e-6 * o.abs().max(1.0), "{name} on {backend}: bound {b} above incumbent {o}");
            }
        }
    }
    if let Some(report) = &p.report.check {
        assert!(report.passes_relaxed(1e-6), "{name} on {backend}: plan violates the model:\n{}", report.summary());
    }
    if let Some(v) = &p.verification {
        assert!(
            v.passed_up_to_relaxation(),
            "{name} on {backend}: the verifier rejects the plan beyond the relaxation:\n{v}"
        );
        // The verifier flags every torque residual the relaxation leaves.
        let flagged = v.check("torque_balance").is_some_and(|c| !c.passed());
        assert_eq!(flagged, v.worst_torque_residual() > v.tolerances.torque, "{name} on {backend}");
    }
}

fn check_scene(name: &str) {
    let plans: Vec<(BackendKind, Plan)> = BackendKind::compiled().into_iter().map(|b| (b, solve(name, b))).collect();
    for (b, p) in &plans {
        check_one(name, *b, p);
    }
    let decided: Vec<_> = plans.iter().filter(|(_, p)| p.solution.status.decided()).collect();
    if decided.len() == 2 {
        let (a, b) = (&decided[0].1.solution, &decided[1].1.solution);
        assert_eq!(a.status, b.status, "{name}: the backends disagree on the verdict");
    }
    let bnb = plans.iter().find(|(k, p)| *k == BackendKind::Bnb && p.solution.status == Status::Optimal);
    let highs = plans.iter().find(|(k, p)| *k == BackendKind::Highs && p.solution.status == Status::Optimal);
    if let (Some((_, bnb)), Some((_, highs))) = (bnb, highs) {
        let opt = bnb.solution.objective.unwrap_or(f64::NAN);
        let (lo, hi) =
            (highs.solution.bound.unwrap_or(f64::NEG_INFINITY), highs.solution.objective.unwrap_or(f64::INFINITY));
        let tol = 1e-5 * opt.abs().max(1.0);
        assert!(lo - tol <= opt && opt <= hi + tol, "{name}: bnb optimum {opt} outside the HiGHS bracket [{lo}, {hi}]");
    }
}

macro_rules! scene_tests {
    ($($name:ident),* $(,)?) => {
        $(#[test]
        fn $name() {
            check_scene(stringify!($name));
        })*
    };
}

scene_tests!(
    block_slide_1f,
    block_pivot_2f,
    block_lift_2f,
    triangle_pivot_2f,
    tool_slide_1f,
    tool_pivot_1f,
    transverse_rotate_2f,
    transverse_push_curve_1f,
    wall_push_pivot_lift_2f,
    transverse_wall_slide_pivot_2f,
    block_pivot_1f,
    triangle_pivot_1f,
    block_lift_1f,
    transverse_rotate_1f,
);

#[test]
fn the_test_list_covers_the_problem_set() {
    let dir = common::scenes_dir();
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let mut listed: Vec<String> = EXPECTED.iter().map(|e| e.0.to_string()).collect();
    listed.sort();
    assert_eq!(files, listed);
}
