//! `bnb`'s perspective cones (`BnbSettings::perspective`): on random models whose on/off
//! squares can cancel each other, the optimum with the cones equals the optimum without them
//! and the best over every binary assignment (each a Clarabel QP of the form, without cones);
//! the root relaxation's bound with the cones is never below the one without them, never above
//! that optimum, and strictly tighter on most instances.
#![cfg(feature = "clarabel")]

use crate::bnb_common::{close, enumerate};
use crate::on_off_instances::instance;
use mico_backends::bnb::{NodeRelaxation, NodeStatus};
use mico_backends::{solve_model, BackendKind, Status};
use mico_dsl::{lower, LowerOptions, StandardForm};

fn solve(form_model: &mico_dsl::Model, perspective: bool) -> (f64, f64) {
    let mut opts = crate::solve_options();
    opts.bnb.perspective = perspective;
    let r = solve_model(form_model, BackendKind::Bnb, &LowerOptions::default(), &opts).unwrap();
    assert_eq!(r.status, Status::Optimal, "{} (perspective {perspective}): {:?}", form_model.name(), r.notes);
    let got = r.objective.unwrap();
    let check = r.check.as_ref().unwrap();
    assert!(check.passes_relaxed(1e-6), "{}: {}", form_model.name(), check.summary());
    (got, r.bound.unwrap())
}

fn root_bound(form: &StandardForm, perspective: bool) -> f64 {
    let mut relax =
        if perspective { NodeRelaxation::with_perspective(form) } else { NodeRelaxation::new(form) }.unwrap();
    let (lb, ub) = relax.root_box();
    match relax.solve(&lb, &ub).unwrap().status {
        NodeStatus::Bounded { bound, .. } => bound,
        other => panic!("{}: root relaxation {other:?}", form.name),
    }
}

#[test]
fn perspective_cones_keep_the_optimum_of_the_enumeration() {
    for seed in 0..60 {
        let model = instance(seed, true);
        let form = lower(&model, &LowerOptions::default()).unwrap().form;
        let best = form.user_objective(enumerate(&form).unwrap_or_else(|| panic!("seed {seed}: infeasible")));
        let (with, with_bound) = solve(&model, true);
        let (without, _) = solve(&model, false);
        assert!(close(with, best, 1e-6), "seed {seed}: with cones {with}, enumeration {best}");
        assert!(close(without, best, 1e-6), "seed {seed}: without cones {without}, enumeration {best}");
        assert!(with_bound <= with + 1e-9 * with.abs().max(1.0), "seed {seed}: bound {with_bound} above {with}");
    }
}

#[test]
fn perspective_root_bounds_are_valid_and_tighter() {
    let mut tighter = 0;
    let runs = 40;
    for seed in 0..runs {
        let form = lower(&instance(seed, true), &LowerOptions::default()).unwrap().form;
        let best = enumerate(&form).unwrap_or_else(|| panic!("seed {seed}: infeasible"));
        let (plain, cones) = (root_bound(&form, false), root_bound(&form, true));
        let scale = best.abs().max(1.0);
        assert!(cones <= best + 1e-7 * scale, "seed {seed}: bound with cones {cones} above the optimum {best}");
        assert!(cones >= plain - 1e-7 * scale, "seed {seed}: bound with cones {cones} below the plain {plain}");
        if cones > plain + 1e-4 * scale {
            tighter += 1;
        }
    }
    assert!(2 * tighter > runs, "the cones tightened only {tighter} of {runs} root bounds");
}
