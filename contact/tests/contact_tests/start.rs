//! A plan's own optimum given back as the MIP start of the same scene: `bnb` must take it.
#![cfg(feature = "clarabel")]

use crate::common::{load, plan_options};
use mico_backends::{BackendKind, Status};
use mico_contact::planner::{plan, PlanOptions};

#[test]
fn a_plans_own_optimum_is_taken_as_its_start() {
    // the curved push's optimum meets its equality rows only to the tolerance: with every model
    // column fixed at it the box is infeasible, and its integer values alone are completed
    for name in ["transverse_push_curve_1f", "block_slide_1f"] {
        let scene = load(name);
        let mut opts = PlanOptions { backend: BackendKind::Bnb, ..plan_options() };
        let cold = plan(&scene, &opts).unwrap();
        assert_eq!(cold.report.status, Status::Optimal, "{name}: {:?}", cold.report.notes);
        let best = cold.report.objective.unwrap();
        opts.solve.start = cold.report.values.clone();
        let warm = plan(&scene, &opts).unwrap();
        let note = warm.report.notes.iter().find(|n| n.starts_with("start: ")).cloned().unwrap_or_default();
        assert!(!note.starts_with("start: ignored") && !note.is_empty(), "{name}: {note}");
        let from_start = warm.report.notes.iter().any(|n| n.starts_with("incumbents found by:") && n.contains("start"));
        assert!(from_start, "{name}: {:?}", warm.report.notes);
        // the start's own objective, to the solves' accuracy, and the same optimum
        let given: f64 = note.rsplit(' ').next().and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
        assert!((given - best).abs() <= 1e-6 * best.abs().max(1.0), "{name}: start {given}, optimum {best}");
        assert_eq!(warm.report.status, Status::Optimal, "{name}");
        let got = warm.report.objective.unwrap();
        assert!((got - best).abs() <= 1e-6 * best.abs().max(1.0), "{name}: {got} against {best}");
    }
}
