//! Branching priorities of the contact model: facet binaries (earlier steps first) above region
//! binaries above McCormick cell binaries in the standard form, and `bnb` reaches the same
//! optimum with them.

use crate::common::load;
use mico_backends::{BackendKind, SolveOptions};
use mico_contact::formulation::{formulate, priorities, FormulationOptions};
use mico_contact::planner::{plan, PlanOptions};
use mico_contact::solution::Status;
use mico_dsl::standard_form::ColumnOrigin;
use mico_dsl::{lower, LowerOptions};
use std::time::Duration;

/// Per-solve time limit of these tests: generous, because without priorities the debug build
/// of `bnb` took 10.0 s and 70 nodes on the 2-finger lift at this gap (5.6 s in release, against
/// 1.5 s and 10 nodes with priorities; 2026-12-17); the limit only keeps a stuck solve from
/// stalling the tests.
const TIME_LIMIT: Duration = Duration::from_secs(30);

#[test]
fn priorities_reach_the_right_columns() {
    let scene = load("block_lift_2f");
    let off = formulate(&scene, &FormulationOptions { branching_priorities: false, ..Default::default() }).unwrap();
    assert!(lower(&off.model, &LowerOptions::default()).unwrap().form.priorities.is_empty());

    let cm = formulate(&scene, &FormulationOptions { branching_priorities: true, ..Default::default() }).unwrap();
    let f = lower(&cm.model, &LowerOptions::default()).unwrap().form;
    assert_eq!(f.priorities.len(), f.num_cols());
    let (mut facets, mut regions, mut cells) = (0, 0, 0);
    for (j, c) in f.columns.iter().enumerate() {
        let p = f.priorities[j];
        match c.origin {
            ColumnOrigin::CellBinary { .. } => {
                assert_eq!(p, priorities::CELL, "{}", c.name);
                cells += 1;
            }
            _ if c.name.starts_with("T[") => {
                // `T[c][t][f]`: earlier steps first, the last at FACET
                let t: usize = c.name.split(['[', ']']).nth(3).and_then(|s| s.parse().ok()).expect("T[c][t][f]");
                assert_eq!(p, priorities::facet_priority(t, scene.steps()), "{}", c.name);
                assert_eq!(p, priorities::FACET + (scene.steps() - 1 - t) as i32, "{}", c.name);
                facets += 1;
            }
            _ if c.name.starts_with("R[") => {
                assert_eq!(p, priorities::REGION, "{}", c.name);
                regions += 1;
            }
            _ => assert_eq!(p, 0, "{}", c.name),
        }
    }
    let (t, n) = (scene.steps(), scene.fingers().count);
    assert_eq!(facets, t * n * scene.object().finger_facets().len());
    assert_eq!(regions, t * n * scene.regions().len());
    assert_eq!(cells, t * n * scene.model().mccormick_pieces);
    // The order itself is checked when the test compiles.
    const { assert!(priorities::FACET > priorities::REGION && priorities::REGION > priorities::CELL) };
}

#[test]
fn bnb_reaches_the_same_optimum_with_priorities() {
    if !BackendKind::Bnb.is_compiled() {
        return;
    }
    let scene = load("block_lift_2f");
    let run = |on: bool| {
        let opts = PlanOptions {
            backend: BackendKind::Bnb,
            solve: SolveOptions { time_limit: Some(TIME_LIMIT), rel_gap: 1e-7, ..crate::common::solve_options() },
            formulation: FormulationOptions { branching_priorities: on, ..FormulationOptions::default() },
            ..crate::common::plan_options()
        };
        let p = plan(&scene, &opts).unwrap_or_else(|e| panic!("{e}"));
        (p.solution.status, p.solution.objective)
    };
    let (s0, j0) = run(false);
    let (s1, j1) = run(true);
    eprintln!("without priorities {s0:?} {j0:?}; with {s1:?} {j1:?}");
    assert_eq!((s0, s1), (Status::Optimal, Status::Optimal), "block_lift_2f decides within {TIME_LIMIT:?}");
    let (a, b) = (j0.unwrap_or(f64::NAN), j1.unwrap_or(f64::NAN));
    assert!((a - b).abs() <= 1e-6 * a.abs().max(1.0), "without {a}, with {b}");
}
