//! Symmetry breaking between interchangeable fingers: the rows appear only where fingers are
//! alike, and they never change the optimum (on every compiled backend, each solve under
//! [`TIME_LIMIT`]; a scene is compared where both versions decide within it).

use crate::common::load;
use mico_backends::{BackendKind, SolveOptions};
use mico_contact::formulation::{formulate, symmetry, FormulationOptions, SymmetryOrder};
use mico_contact::planner::{plan, PlanOptions};
use mico_contact::solution::Status;
use std::time::Duration;

/// Per-solve time limit of these tests.
const TIME_LIMIT: Duration = Duration::from_secs(8);

fn sym_rows(m: &mico_dsl::Model) -> usize {
    m.constraints().iter().filter(|c| c.name.as_deref().is_some_and(|n| n.starts_with("sym"))).count()
}

fn with(order: Option<SymmetryOrder>) -> FormulationOptions {
    FormulationOptions {
        symmetry_breaking: order.is_some(),
        symmetry_order: order.unwrap_or_default(),
        ..FormulationOptions::default()
    }
}

#[test]
fn rows_appear_only_for_interchangeable_fingers() {
    // One finger: nothing to order.
    let one = load("block_lift_1f");
    assert_eq!(sym_rows(&formulate(&one, &with(Some(SymmetryOrder::Lexicographic))).unwrap().model), 0);

    // Two identical fingers, three finger facets: one row per threshold, plus the lex row.
    let two = load("block_lift_2f");
    let facets = two.object().finger_facets().len();
    assert_eq!(facets, 3);
    assert_eq!(sym_rows(&formulate(&two, &with(None)).unwrap().model), 0, "off means no rows");
    assert_eq!(sym_rows(&formulate(&two, &with(Some(SymmetryOrder::FirstStep))).unwrap().model), facets);
    assert_eq!(sym_rows(&formulate(&two, &with(Some(SymmetryOrder::Lexicographic))).unwrap().model), facets + 1);

    // Make finger 1 different (a narrower workspace at one step): no rows.
    let mut cm = formulate(&two, &with(None)).unwrap();
    let px = cm.handles.fingers[3][1].px;
    assert!(symmetry::interchangeable(&cm.model, &cm.handles, 0, 1));
    cm.model.set_bounds(px, -0.1, 0.1).unwrap();
    assert!(!symmetry::interchangeable(&cm.model, &cm.handles, 0, 1));
    assert_eq!(symmetry::classes(&cm.model, &cm.handles), vec![vec![0], vec![1]]);
    assert_eq!(symmetry::add(&mut cm.model, &cm.handles, SymmetryOrder::Lexicographic).unwrap(), 0);
    assert_eq!(sym_rows(&cm.model), 0);
}

#[test]
fn the_rows_order_the_first_step_facets() {
    // The rows hold at a sorted assignment and cut off the swapped one.
    let scene = load("block_lift_2f");
    let cm = formulate(&scene, &with(Some(SymmetryOrder::FirstStep))).unwrap();
    let h = &cm.handles;
    let point = |fa: usize, fb: usize| {
        let mut x = vec![0.0; cm.model.num_vars()];
        x[h.fingers[0][0].facets[fa].contact.index()] = 1.0;
        x[h.fingers[0][1].facets[fb].contact.index()] = 1.0;
        x
    };
    let holds = |x: &[f64]| {
        cm.model
            .constraints()
            .iter()
            .filter(|c| c.name.as_deref().is_some_and(|n| n.starts_with("sym")))
            .all(|c| c.expr.eval(x) <= c.ub + 1e-9 && c.expr.eval(x) >= c.lb - 1e-9)
    };
    assert!(holds(&point(0, 2)), "finger 0 on the first facet, finger 1 on the last: sorted");
    assert!(holds(&point(1, 1)), "a tie is allowed");
    assert!(!holds(&point(2, 0)), "the swapped copy is cut off");
}

fn solve(scene: &mico_contact::Scene, backend: BackendKind, order: Option<SymmetryOrder>) -> (Status, Option<f64>) {
    let opts = PlanOptions {
        backend,
        solve: SolveOptions { time_limit: Some(TIME_LIMIT), rel_gap: 1e-7, ..crate::common::solve_options() },
        formulation: with(order),
        ..crate::common::plan_options()
    };
    let p = plan(scene, &opts).unwrap_or_else(|e| panic!("{}: {e}", scene.name()));
    (p.solution.status, p.solution.objective)
}

/// The T = 5 two-finger scenes solved with and without symmetry breaking on `backend`: no
/// version is infeasible, and where both decide their optima agree.
fn the_optimum_does_not_change_on(backend: BackendKind) {
    // The T = 5 two-finger scenes (the T = 10 ones do not decide within the limit).
    let scenes = ["block_lift_2f", "triangle_pivot_2f", "block_pivot_2f", "transverse_rotate_2f"];
    let mut compared = 0;
    for name in scenes {
        let scene = load(name);
        let (s0, j0) = solve(&scene, backend, None);
        let orders: &[SymmetryOrder] = if name == "block_lift_2f" {
            &[SymmetryOrder::FirstStep, SymmetryOrder::Lexicographic]
        } else {
            &[SymmetryOrder::FirstStep]
        };
        for &order in orders {
            let (s1, j1) = solve(&scene, backend, Some(order));
            eprintln!("{name} {backend:?} off: {s0:?} {j0:?}; {order:?}: {s1:?} {j1:?}");
            // Symmetry breaking removes no feasible class: an off-optimal scene stays feasible.
            assert_ne!(s1, Status::Infeasible, "{name} {backend:?} {order:?}");
            if let (Status::Optimal, Status::Optimal, Some(a), Some(b)) = (s0, s1, j0, j1) {
                let rel = (a - b).abs() / a.abs().max(b.abs()).max(1.0);
                assert!(rel <= 1e-6, "{name} {backend:?} {order:?}: off {a}, on {b} (rel {rel:.1e})");
                compared += 1;
            }
        }
    }
    assert!(compared >= 1, "{backend:?}: no scene decided with and without symmetry breaking");
}

// One test per backend, so that the two run side by side.
#[cfg(feature = "highs")]
#[test]
fn the_optimum_does_not_change_on_highs() {
    the_optimum_does_not_change_on(BackendKind::Highs);
}

#[cfg(feature = "clarabel")]
#[test]
fn the_optimum_does_not_change_on_bnb() {
    the_optimum_does_not_change_on(BackendKind::Bnb);
}
