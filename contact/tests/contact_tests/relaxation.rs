//! The continuous relaxation of a contact model (every binary relaxed to `[0, 1]`) is a convex
//! QP: every compiled backend solves it, to the same optimum. HiGHS 1.16's active-set QP solver
//! stops on it with "failed due to degeneracy" (the 2-finger lift), so the HiGHS backend must
//! carry on by its outer approximation rather than report a numerical error.

use crate::common::load;
use mico_backends::{BackendKind, SolveOptions, Status};
use mico_contact::formulation::{formulate, FormulationOptions};
use mico_dsl::{lower, LowerOptions, StandardForm};
use std::time::Duration;

/// The scene's model, lowered, with every integer column relaxed.
fn relaxed(name: &str) -> StandardForm {
    let cm = formulate(&load(name), &FormulationOptions::default()).unwrap();
    let mut form = lower(&cm.model, &LowerOptions::default()).unwrap().form;
    for c in &mut form.columns {
        c.integer = false;
    }
    assert!(!form.is_mip() && form.objective.is_quadratic());
    form
}

#[test]
fn the_relaxed_two_finger_lift_has_one_optimum_on_every_backend() {
    let form = relaxed("block_lift_2f");
    let opts = SolveOptions { time_limit: Some(Duration::from_secs(60)), ..crate::common::solve_options() };
    let mut optima = Vec::new();
    for kind in BackendKind::compiled() {
        let r = kind.instance().unwrap().solve(&form, &opts).unwrap();
        eprintln!("{kind}: {:?} {:?} bound {:?} {:?}", r.status, r.objective, r.bound, r.notes);
        assert_eq!(r.status, Status::Optimal, "{kind}: {:?}", r.notes);
        let (obj, bound) = (r.objective.unwrap(), r.bound.unwrap());
        assert!(bound <= obj + 1e-9 * obj.abs().max(1.0), "{kind}: bound {bound} above {obj}");
        // the point is feasible and its objective is the true (quadratic) cost
        let x = r.columns.as_ref().unwrap();
        assert!((form.objective_value(x) - obj).abs() <= 1e-9 * obj.abs().max(1.0), "{kind}");
        optima.push((kind, obj));
    }
    for w in optima.windows(2) {
        let ((a, x), (b, y)) = (w[0], w[1]);
        assert!((x - y).abs() <= 1e-6 * x.abs().max(1.0), "{a} {x} against {b} {y}");
    }
}
