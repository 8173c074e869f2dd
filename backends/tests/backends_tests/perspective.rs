//! On/off squares on the HiGHS backend: its outer approximation relaxes them by perspective
//! cuts `t ≥ 2a·s − a²·z`. On random instances where switched-on terms can cancel each other
//! (the situation of a finger spread over opposite facets) the optimum with on/off squares equals
//! the optimum with plain squares and the optimum of `bnb` (which solves the true MIQP, with the
//! squares in perspective cones); with the switches' integrality dropped (the model still a MIP), HiGHS
//! does not use the cuts (they would cut off feasible points) and agrees with `bnb`.

#![cfg(all(feature = "highs", feature = "clarabel"))]

use mico_backends::{solve_model, BackendKind, SolveOptions, Status};
use mico_dsl::{lower, LowerOptions, Model};
use std::time::Duration;

use crate::on_off_instances::instance;

fn opts() -> SolveOptions {
    SolveOptions { time_limit: Some(Duration::from_secs(20)), ..crate::solve_options() }
}

fn optimum(model: &Model, kind: BackendKind) -> f64 {
    let r = solve_model(model, kind, &LowerOptions::default(), &opts()).unwrap();
    assert_eq!(r.status, Status::Optimal, "{} on {kind}: {:?}", model.name(), r.notes);
    r.objective.unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-5 * a.abs().max(1.0)
}

#[test]
fn on_off_squares_keep_the_optimum_on_random_instances() {
    // seed 8 (and 159) caught the outer approximation tightening HiGHS's feasibility tolerance
    // to 2e-10, where HiGHS called a wrong MILP optimal (plain squares: −0.0444 against the true
    // −0.1740); the floor is now 1e-9
    for seed in 0..100 {
        let on_off = instance(seed, true);
        let plain = instance(seed, false);
        // the lowering proved every claim (the rows tie x_i to z_i)
        let form = lower(&on_off, &LowerOptions::default()).unwrap().form;
        assert!(form.objective.squares.terms.iter().all(|t| t.on.is_some()), "seed {seed}");
        let h_on = optimum(&on_off, BackendKind::Highs);
        let h_plain = optimum(&plain, BackendKind::Highs);
        let bnb = optimum(&on_off, BackendKind::Bnb);
        assert!(
            close(h_on, bnb) && close(h_plain, bnb),
            "seed {seed}: highs on/off {h_on}, plain {h_plain}, bnb {bnb}"
        );
    }
}

#[test]
fn relaxed_switches_get_no_perspective_cuts() {
    let mut compared = 0;
    for seed in 0..15 {
        let model = instance(seed, true);
        let mut form = lower(&model, &LowerOptions::default()).unwrap().form;
        for c in form.columns.iter_mut().filter(|c| c.name.starts_with('z')) {
            c.integer = false;
        }
        assert!(form.is_mip());
        let h = BackendKind::Highs.instance().unwrap().solve(&form, &opts()).unwrap();
        let b = BackendKind::Bnb.instance().unwrap().solve(&form, &opts()).unwrap();
        assert_eq!((h.status, b.status), (Status::Optimal, Status::Optimal), "seed {seed}");
        let (hv, bv) = (h.objective.unwrap(), b.objective.unwrap());
        assert!(close(hv, bv), "seed {seed}: HiGHS with relaxed switches {hv} vs bnb {bv}");
        let hb = h.bound.unwrap();
        assert!(hb <= bv + 1e-5 * bv.abs().max(1.0), "seed {seed}: HiGHS bound {hb} above the optimum {bv}");
        compared += 1;
    }
    assert_eq!(compared, 15);
}
