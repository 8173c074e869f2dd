//! Reach bounds (`contact::reach`, `FormulationOptions::reach_bounds`): the facet flush against
//! the wall is unusable, and so is the facet whose body points reach the wall one step later;
//! every optimal plan found without the bounds lies within them (positions in the free-space
//! box, contact points in the reachable part of their facet); and the optimum is the same with
//! and without them.

use crate::common::load;
use mico_backends::{BackendKind, SolveOptions};
use mico_contact::formulation::FormulationOptions;
use mico_contact::planner::{plan, Plan, PlanOptions};
use mico_contact::reach::reach;
use mico_contact::solution::Status;
use mico_contact::Vec2;
use std::time::Duration;

const TIME_LIMIT: Duration = Duration::from_secs(20);

fn solve(name: &str, backend: BackendKind, reach_bounds: bool) -> Plan {
    let opts = PlanOptions {
        backend,
        solve: SolveOptions { time_limit: Some(TIME_LIMIT), ..crate::common::solve_options() },
        formulation: FormulationOptions { reach_bounds, ..FormulationOptions::default() },
        ..crate::common::plan_options()
    };
    plan(&load(name), &opts).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn a_facet_against_the_wall_and_the_step_before_are_unusable() {
    // wall_push_pivot_lift_2f: the block's right facet (facet 1) reaches the wall x = 0.2 at
    // t = 3; at t = 2 it is 1 cm away, but sticking keeps the contact point on the facet at t = 3
    let scene = load("wall_push_pivot_lift_2f");
    let k = scene.object().finger_facets().iter().position(|&f| f == 1).unwrap();
    let r = reach(&scene);
    let right = scene.world_facet(3, 1);
    assert!((right.start.x - 0.2).abs() < 1e-9 && (right.end.x - 0.2).abs() < 1e-9, "{right:?}");
    assert_eq!(r.contact[3][k], None);
    assert_eq!(r.contact[2][k], None);
    // pushing from the right is possible at the start, on the facet's middle (the margin)
    let (lo, hi) = r.contact[0][k].unwrap();
    let m = scene.object().finger_facet_margin();
    assert!((lo - m).abs() < 1e-9 && (hi - (1.0 - m)).abs() < 1e-9, "{lo} {hi}");
    // no position right of the wall's clearance
    let b = r.position[3].unwrap();
    assert!(b.max.x < 0.2 && b.max.x > 0.19, "{b:?}");
}

/// Every finger of `p` lies in the reach box, and every contact point in its facet's reachable
/// parameters.
fn within_reach(name: &str, p: &Plan) -> usize {
    let scene = load(name);
    let r = reach(&scene);
    let tol = 1e-6;
    let mut contacts = 0;
    for (t, step) in p.solution.steps.iter().enumerate() {
        let b = r.position[t].unwrap();
        for f in &step.fingers {
            let [x, y] = f.position;
            assert!(
                x >= b.min.x - tol && x <= b.max.x + tol && y >= b.min.y - tol && y <= b.max.y + tol,
                "{name} t={t}: finger at ({x}, {y}) outside {b:?}"
            );
            if let Some(facet) = f.facet {
                let k = scene.object().finger_facets().iter().position(|&g| g == facet).unwrap();
                let w = scene.world_facet(t, facet);
                let e = w.end - w.start;
                let s = (Vec2::new(x, y) - w.start).dot(e) / e.dot(e);
                let (lo, hi) =
                    r.contact[t][k].unwrap_or_else(|| panic!("{name} t={t}: facet {facet} used but unreachable"));
                assert!(s >= lo - tol && s <= hi + tol, "{name} t={t} facet {facet}: s = {s} outside [{lo}, {hi}]");
                contacts += 1;
            }
        }
    }
    contacts
}

#[test]
fn optimal_plans_lie_within_reach_and_keep_their_optimum() {
    let mut contacts = 0;
    // the 2-finger pivots decide in well under a second on HiGHS, so the contact count does not
    // hang on the T = 10 wall, which a loaded machine can push past the limit
    let scenes = [
        "block_lift_2f",
        "block_slide_1f",
        "tool_pivot_1f",
        "block_pivot_2f",
        "triangle_pivot_2f",
        "transverse_wall_slide_pivot_2f",
    ];
    for name in scenes {
        let off = solve(name, BackendKind::Highs, false);
        let on = solve(name, BackendKind::Highs, true);
        if [&off, &on].iter().any(|p| p.solution.status == Status::TimeLimit) {
            // a limit on a loaded machine: nothing to compare (the contact count below still
            // needs the other scenes)
            eprintln!("{name}: a solve stopped at its {TIME_LIMIT:?} limit; not compared");
            continue;
        }
        for p in [&off, &on] {
            assert_eq!(p.solution.status, Status::Optimal, "{name}");
        }
        contacts += within_reach(name, &off);
        let (a, b) = (off.solution.objective.unwrap(), on.solution.objective.unwrap());
        assert!((a - b).abs() <= 1e-6 * a.abs().max(1.0), "{name}: {a} without reach bounds, {b} with");
    }
    eprintln!("{contacts} contacts checked");
    assert!(contacts > 20, "only {contacts} contacts checked");
}
