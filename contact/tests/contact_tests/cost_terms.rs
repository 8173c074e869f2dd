//! The cost's terms one by one (`CostTerms`): both backends reach the same optimum on a scene
//! where HiGHS's outer approximation once declared the model infeasible after tightening its
//! feasibility tolerance for a small objective (force + acceleration, no margin: J ≈ 0.055).
//! Each solve under a stated time limit: generous, because the debug build of `bnb` took 8.5 s
//! and 104 nodes on this cost (5.5 s in release; `mico solve … --backend bnb --cost
//! force,acceleration`, 2026-12-17); the limit only keeps a stuck solve from stalling the tests.

#![cfg(all(feature = "highs", feature = "clarabel"))]

use crate::common::load;
use mico_backends::{BackendKind, SolveOptions};
use mico_contact::formulation::{CostTerms, FormulationOptions};
use mico_contact::planner::{plan, PlanOptions};
use mico_contact::solution::Status;
use std::time::Duration;

const TIME_LIMIT: Duration = Duration::from_secs(30);

fn solve(backend: BackendKind, cost: CostTerms) -> (Status, Option<f64>) {
    let scene = load("triangle_pivot_2f");
    let opts = PlanOptions {
        backend,
        // the library's solver settings (c-MIR cuts on in `bnb`): before the final polish
        // (`backends/src/bnb/polish.rs`) `bnb` ended at 0.0553807356 here, 1.4e-6 below the
        // optimum of its own integer assignment, at a point whose rows held to 1.1e-9 in the
        // search's QP with the cut rows (the session notes of 2026-12-24)
        solve: SolveOptions { time_limit: Some(TIME_LIMIT), ..crate::common::solve_options() },
        formulation: FormulationOptions { cost, ..FormulationOptions::default() },
        ..crate::common::plan_options()
    };
    let p = plan(&scene, &opts).expect("plan runs");
    (p.solution.status, p.solution.objective)
}

#[test]
fn small_objectives_solve_on_both_backends_to_the_same_optimum() {
    let cost = CostTerms { force: true, acceleration: true, margin: false };
    let (hs, ho) = solve(BackendKind::Highs, cost);
    let (bs, bo) = solve(BackendKind::Bnb, cost);
    assert_eq!(hs, Status::Optimal, "highs");
    assert_eq!(bs, Status::Optimal, "bnb");
    let (h, b) = (ho.expect("highs objective"), bo.expect("bnb objective"));
    assert!((h - b).abs() <= 1e-6 * h.abs().max(b.abs()), "highs {h} vs bnb {b}");
}

#[test]
fn cost_terms_print_as_they_parse() {
    for spec in ["force,acceleration,margin", "force", "acceleration,margin", "none"] {
        let t: CostTerms = spec.parse().unwrap();
        assert_eq!(t.to_string(), spec);
        assert_eq!(t.to_string().parse::<CostTerms>().unwrap(), t);
    }
    assert_eq!("none".parse::<CostTerms>().unwrap(), CostTerms { force: false, acceleration: false, margin: false });
}

#[test]
fn empty_repeated_and_unknown_cost_terms_are_errors() {
    for (spec, says) in [
        ("", "empty"),
        (",", "empty"),
        ("force,", "empty"),
        ("force,force", "listed twice"),
        ("margin,acceleration,margin", "listed twice"),
        ("forces", "unknown"),
    ] {
        let e = spec.parse::<CostTerms>().expect_err(spec);
        assert!(e.contains(says), "{spec:?}: {e}");
    }
    // spaces around a name are fine
    assert_eq!(" force ".parse::<CostTerms>().unwrap(), CostTerms { force: true, acceleration: false, margin: false });
}

/// With no cost term the model is a feasibility problem: the first plan found is optimal. `bnb`
/// must stop there, with the bound at the objective's constant, rather than branch on the
/// relaxations' `1e-9`-scale noise around zero (before the constant objective became a bound
/// of every node it took 4421 nodes and 7.4 s on the triangle pivot and did not close the
/// block pivot in 20 s; `mico solve … --backend bnb --cost none`, 2026-12-25). The verdict is
/// HiGHS's as well, and the plan passes the verifier up to the relaxation.
#[test]
fn without_cost_terms_the_first_plan_found_closes_the_gap() {
    let none = CostTerms { force: false, acceleration: false, margin: false };
    for name in ["triangle_pivot_2f", "block_pivot_2f"] {
        let scene = load(name);
        for backend in [BackendKind::Bnb, BackendKind::Highs] {
            let defaults = PlanOptions::default();
            let opts = PlanOptions {
                backend,
                solve: SolveOptions { time_limit: Some(TIME_LIMIT), ..defaults.solve },
                formulation: FormulationOptions { cost: none, ..FormulationOptions::default() },
                ..defaults
            };
            let p = plan(&scene, &opts).expect("plan runs");
            let s = &p.solution;
            assert_eq!(s.status, Status::Optimal, "{name} on {backend}");
            assert_eq!(s.objective, Some(0.0), "{name} on {backend}");
            let v = p.verification.as_ref().expect("a plan is verified");
            assert!(v.passed_up_to_relaxation(), "{name} on {backend}:\n{v}");
            if backend == BackendKind::Bnb {
                assert_eq!(s.bound, Some(0.0), "{name}: the bound is the constant objective");
            }
        }
    }
}
