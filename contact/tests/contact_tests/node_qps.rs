//! The planner's node QPs (`BnbSettings::propagated_qp_box`, `BnbSettings::node_reduction`, both
//! on in `planner_bnb_settings`): the four combinations give every scene the same verdict and
//! optimum, and HiGHS's (an independent solver on the MILP with the cost's outer
//! approximation); the propagated box never lowers a root bound. Root probing's bounds on
//! continuous columns hold only at integer points, so the box is a tighter QP; on these T = 5
//! scenes the root bounds agree to 1e-7 either way and the gain is deeper in the tree
//! (BENCHMARKS.md, "Node QPs over the propagated box, reduced": 349 → 241 nodes on the
//! transverse wall).

use crate::common::{brief, plan_with_bnb_settings, same_outcome};
use mico_backends::{BackendKind, BnbSettings};
use mico_contact::planner::{plan, planner_bnb_settings, Plan, PlanOptions};
use std::time::Duration;

/// Per-solve time limit: each of these scenes takes well under a second in a release build;
/// the limit only keeps a stuck solve from stalling the tests.
const TIME_LIMIT: Duration = Duration::from_secs(60);

/// Scenes that branch, one proven infeasible by its relaxations, and the 2-finger lift whose
/// root the propagated box decides.
const SCENES: [&str; 6] =
    ["block_pivot_2f", "tool_pivot_1f", "transverse_rotate_2f", "triangle_pivot_2f", "block_pivot_1f", "block_lift_2f"];

fn settings(propagated_qp_box: bool, node_reduction: bool) -> BnbSettings {
    BnbSettings { propagated_qp_box, node_reduction, ..planner_bnb_settings() }
}

#[test]
fn every_node_qp_combination_gives_the_same_verdicts_and_optima() {
    if !BackendKind::Bnb.is_compiled() {
        return;
    }
    let defaults = planner_bnb_settings();
    assert!(defaults.propagated_qp_box && defaults.node_reduction, "both on in the planner");
    let mut compared = 0;
    for name in SCENES {
        let plans: Vec<(String, Plan)> = [(true, true), (true, false), (false, true), (false, false)]
            .into_iter()
            .map(|(b, r)| {
                let what = format!("box {b}, reduction {r}");
                (what, plan_with_bnb_settings(name, BackendKind::Bnb, settings(b, r), TIME_LIMIT))
            })
            .collect();
        for (what, p) in &plans {
            eprintln!("{name} {what}: {}", brief(&p.solution));
        }
        for (what, p) in &plans[1..] {
            compared += usize::from(same_outcome(
                &format!("{name}: {what} against both on"),
                &plans[0].1.solution,
                &p.solution,
            ));
        }
        if BackendKind::Highs.is_compiled() {
            let h = plan_with_bnb_settings(name, BackendKind::Highs, planner_bnb_settings(), TIME_LIMIT);
            compared +=
                usize::from(same_outcome(&format!("{name}: bnb against HiGHS"), &plans[0].1.solution, &h.solution));
        }
    }
    let pairs = SCENES.len() * (3 + usize::from(BackendKind::Highs.is_compiled()));
    assert!(compared * 4 >= pairs * 3, "only {compared} of {pairs} pairs decided");
}

/// The bound `bnb` proves at the root: a solve stopped after its first node.
fn root_bound(name: &str, propagated_qp_box: bool) -> f64 {
    let opts = PlanOptions {
        backend: BackendKind::Bnb,
        solve: mico_backends::SolveOptions {
            time_limit: Some(TIME_LIMIT),
            node_limit: Some(1),
            bnb: settings(propagated_qp_box, true),
            ..crate::common::solve_options()
        },
        ..crate::common::plan_options()
    };
    let p = plan(&crate::common::load(name), &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
    p.solution.bound.unwrap_or_else(|| panic!("{name}: no bound ({})", brief(&p.solution)))
}

#[test]
fn the_propagated_box_never_lowers_a_root_bound() {
    if !BackendKind::Bnb.is_compiled() {
        return;
    }
    for name in ["block_pivot_2f", "tool_pivot_1f", "transverse_rotate_2f", "triangle_pivot_2f", "block_lift_2f"] {
        let (on, off) = (root_bound(name, true), root_bound(name, false));
        eprintln!("{name}: root bound {on} with the propagated box, {off} without");
        // the solver's tolerance on either bound
        assert!(on >= off - 1e-6 * off.abs().max(1.0), "{name}: {on} below {off}");
    }
}
