//! Incumbents shared through an `IncumbentExchange` (`SolveOptions::exchange`, which the race
//! gives its entrants): each backend publishes the points it finds, adopts a published point
//! that beats its own (bnb between batches, HiGHS at the start of an outer-approximation
//! round), still reaches the enumerated optimum (also from a published point that is not
//! optimal), and ignores an exchange made for another form; HiGHS publishes from its callback
//! in a single MIP run; `bnb` extends an adopted point over its perspective cones; the race
//! fills the caller's exchange.
#![cfg(all(feature = "highs", feature = "clarabel"))]

use crate::bnb_common::{close, enumerate, random_instance};
use mico_backends::exchange::IncumbentExchange;
use mico_backends::{BackendError, BackendKind, SolveOptions, SolveReport, Status};
use mico_dsl::{lower, LowerError, LowerOptions, StandardForm};
use std::sync::Arc;

/// The lowered random MIQPs that have an optimum, with it (minimisation form).
fn instances(count: u64) -> Vec<(u64, StandardForm, f64)> {
    (0..count)
        .filter_map(|seed| {
            let inst = random_instance(seed, 2 + (seed as usize % 7), 1 + (seed as usize % 3), 0.0);
            let form = match lower(&inst.model, &LowerOptions::default()) {
                Ok(l) => l.form,
                Err(LowerError::Infeasible { .. }) => return None,
                Err(e) => panic!("seed {seed}: lowering failed: {e}"),
            };
            let best = enumerate(&form)?;
            Some((seed, form, best))
        })
        .collect()
}

/// A solve; `None` when HiGHS declines the form (a square unbounded over the column bounds has
/// no tangent-cut outer approximation).
fn try_solve(kind: BackendKind, form: &StandardForm, exchange: Option<Arc<IncumbentExchange>>) -> Option<SolveReport> {
    let opts = SolveOptions { exchange, ..crate::solve_options() };
    match kind.instance().unwrap().solve(form, &opts) {
        Ok(r) => Some(r),
        Err(BackendError::Unsupported { .. }) if kind == BackendKind::Highs => None,
        Err(e) => panic!("{kind}: {e}"),
    }
}

fn solve(kind: BackendKind, form: &StandardForm, exchange: Option<Arc<IncumbentExchange>>) -> SolveReport {
    try_solve(kind, form, exchange).unwrap_or_else(|| panic!("{kind} declined the form"))
}

fn adopted(r: &SolveReport) -> Option<&String> {
    r.notes.iter().find(|n| n.starts_with("exchange: adopted"))
}

/// The optimal point of `form` from `bnb` alone, checked against the enumeration.
fn optimal_point(seed: u64, form: &StandardForm, best: f64) -> Vec<f64> {
    let r = solve(BackendKind::Bnb, form, None);
    assert_eq!(r.status, Status::Optimal, "seed {seed}: {:?}", r.notes);
    assert!(close(form.user_objective(r.objective.unwrap()), best, 1e-6), "seed {seed}");
    r.columns.unwrap()
}

#[test]
fn a_published_optimum_is_adopted_and_the_optimum_stays_the_enumerations() {
    let cases = instances(40);
    assert!(cases.len() >= 25, "only {} instances have an optimum", cases.len());
    let (mut nodes_with, mut nodes_without, mut highs_adopted) = (0u64, 0u64, 0usize);
    for (seed, form, best) in &cases {
        let x = optimal_point(*seed, form, *best);
        for kind in [BackendKind::Bnb, BackendKind::Highs] {
            let ex = Arc::new(IncumbentExchange::new(form, 1e-7, 1e-6));
            assert!(ex.publish(&x, "test").is_some(), "seed {seed}: the optimum is feasible");
            let Some(r) = try_solve(kind, form, Some(ex)) else { continue };
            assert_eq!(r.status, Status::Optimal, "seed {seed} {kind}: {:?}", r.notes);
            let got = form.user_objective(r.objective.unwrap());
            assert!(close(got, *best, 1e-6), "seed {seed} {kind}: {got} against the enumeration's {best}");
            // HiGHS adopts at an outer-approximation round, which only a quadratic cost has
            if kind == BackendKind::Bnb || form.objective.is_quadratic() {
                let note = adopted(&r).unwrap_or_else(|| panic!("seed {seed} {kind}: not adopted: {:?}", r.notes));
                assert!(note.starts_with("exchange: adopted 1 from test as "), "seed {seed} {kind}: {note}");
                if kind == BackendKind::Highs {
                    highs_adopted += 1;
                }
            }
            if kind == BackendKind::Bnb {
                nodes_with += r.nodes;
                nodes_without += solve(kind, form, None).nodes;
            }
        }
    }
    eprintln!(
        "bnb nodes: {nodes_with} with the optimum published, {nodes_without} without; HiGHS adopted on {highs_adopted}"
    );
    assert!(highs_adopted >= 10, "HiGHS adopted on {highs_adopted} instances only");
    assert!(nodes_with < nodes_without, "{nodes_with} nodes with the optimum against {nodes_without} without");
}

#[test]
fn each_backend_publishes_its_incumbent() {
    let mut highs_solved = 0;
    for (seed, form, best) in instances(20) {
        for kind in [BackendKind::Bnb, BackendKind::Highs] {
            let ex = Arc::new(IncumbentExchange::new(&form, 1e-7, 1e-6));
            let Some(r) = try_solve(kind, &form, Some(ex.clone())) else { continue };
            highs_solved += usize::from(kind == BackendKind::Highs);
            assert_eq!(r.status, Status::Optimal, "seed {seed} {kind}: {:?}", r.notes);
            let shared = ex.newer_than(0).unwrap_or_else(|| panic!("seed {seed} {kind}: nothing published"));
            assert_eq!(shared.from, kind.name(), "seed {seed}");
            // the exchange keeps the best point seen: the optimum, up to the solve's own gap
            assert!(close(shared.cost, best, 1e-6), "seed {seed} {kind}: published {} against {best}", shared.cost);
            // bnb never sees its own points again; HiGHS may adopt one of its own improving
            // solutions that a round's pool missed, but nothing else is in the exchange
            match adopted(&r) {
                None => {}
                Some(note) => assert!(
                    kind == BackendKind::Highs && note.starts_with("exchange: adopted 1 from highs"),
                    "seed {seed} {kind}: {note}"
                ),
            }
        }
    }
    assert!(highs_solved >= 8, "HiGHS solved {highs_solved} instances only");
}

#[test]
fn an_exchange_made_for_another_form_is_ignored() {
    let mut highs_solved = 0;
    for (seed, form_a, best_a) in instances(12).into_iter().take(6) {
        let x = optimal_point(seed, &form_a, best_a);
        // the same columns and rows, another cost: a different form
        let mut form_b = form_a.clone();
        form_b.objective.constant += 10.0;
        form_b.objective.squares.constant += 10.0;
        let offered = Arc::new(IncumbentExchange::new(&form_a, 1e-7, 1e-6));
        assert!(offered.publish(&x, "test").is_some());
        let empty = Arc::new(IncumbentExchange::new(&form_a, 1e-7, 1e-6));
        assert!(!offered.serves(&form_b), "seed {seed}");
        for kind in [BackendKind::Bnb, BackendKind::Highs] {
            for ex in [&offered, &empty] {
                let Some(r) = try_solve(kind, &form_b, Some(ex.clone())) else { continue };
                highs_solved += usize::from(kind == BackendKind::Highs);
                assert_eq!(r.status, Status::Optimal, "seed {seed} {kind}: {:?}", r.notes);
                let got = form_b.user_objective(r.objective.unwrap());
                let want = best_a + 10.0;
                assert!(close(got, want, 1e-6), "seed {seed} {kind}: {got} against {want}");
                assert!(adopted(&r).is_none(), "seed {seed} {kind}: {:?}", r.notes);
            }
        }
        assert_eq!(offered.newer_than(0).map(|p| p.generation), Some(1), "seed {seed}: published into");
        assert!(empty.newer_than(0).is_none(), "seed {seed}: published into");
    }
    assert!(highs_solved >= 4, "HiGHS solved {highs_solved} instances only");
}

/// `form` with one more row, `z_j = v`.
fn with_fixed(form: &StandardForm, j: usize, v: f64) -> StandardForm {
    let mut f = form.clone();
    f.rows.push(mico_dsl::standard_form::Row {
        name: format!("fix_{j}"),
        coeffs: vec![(j, 1.0)],
        lb: v,
        ub: v,
        origin: f.rows[0].origin.clone(),
    });
    f
}

#[test]
fn a_published_point_that_is_not_optimal_is_adopted_and_improved_on() {
    let (mut tested, mut highs_tested) = (0, 0);
    for (seed, form, best) in instances(40) {
        if form.rows.is_empty() {
            continue;
        }
        let x = optimal_point(seed, &form, best);
        // the best point with one binary flipped: feasible for `form`, and worse
        let Some(j) = (0..form.num_cols()).find(|&j| form.columns[j].integer) else { continue };
        let restricted = with_fixed(&form, j, 1.0 - x[j].round());
        let Some(worse) = enumerate(&restricted).filter(|&v| v > best + 1e-6 * best.abs().max(1.0)) else {
            continue;
        };
        let r = solve(BackendKind::Bnb, &restricted, None);
        assert!(close(restricted.user_objective(r.objective.unwrap()), worse, 1e-6), "seed {seed}");
        let y = r.columns.unwrap();
        for kind in [BackendKind::Bnb, BackendKind::Highs] {
            let ex = Arc::new(IncumbentExchange::new(&form, 1e-7, 1e-6));
            assert!(ex.publish(&y, "test").is_some(), "seed {seed}: the restricted optimum is feasible");
            let Some(r) = try_solve(kind, &form, Some(ex.clone())) else { continue };
            assert_eq!(r.status, Status::Optimal, "seed {seed} {kind}: {:?}", r.notes);
            let got = form.user_objective(r.objective.unwrap());
            assert!(close(got, best, 1e-6), "seed {seed} {kind}: {got}, the published point {worse}, optimum {best}");
            if kind == BackendKind::Bnb || form.objective.is_quadratic() {
                assert!(adopted(&r).is_some_and(|n| n.contains("1 from test")), "seed {seed} {kind}: {:?}", r.notes);
            }
            // the better point it found went back into the exchange
            let kept = ex.newer_than(0).unwrap();
            assert!(close(kept.cost, best, 1e-6) && kept.from == kind.name(), "seed {seed} {kind}: {kept:?}");
            tested += 1;
            highs_tested += usize::from(kind == BackendKind::Highs);
        }
    }
    assert!(tested >= 20 && highs_tested >= 8, "{tested} solves, {highs_tested} on HiGHS");
}

#[test]
fn highs_publishes_from_its_callback_in_a_single_mip_run() {
    use mico_dsl::{LinExpr, LinearConstraint, Model, VarSpec};
    // a knapsack: linear cost, so one MIP run and no outer-approximation rounds to publish at
    let mut m = Model::new("knap");
    let w = [3.0, 4.0, 5.0, 6.0, 7.0, 2.0];
    let v = [4.0, 5.0, 7.0, 8.0, 9.0, 2.5];
    let x: Vec<_> = (0..w.len()).map(|i| m.add_var(VarSpec::binary().named(format!("x{i}"))).unwrap()).collect();
    m.add(LinearConstraint::leq(x.iter().zip(&w).map(|(&xi, &wi)| wi * xi).sum::<LinExpr>(), 13.0)).unwrap();
    m.maximize(x.iter().zip(&v).map(|(&xi, &vi)| vi * xi).sum::<LinExpr>()).unwrap();
    let form = lower(&m, &LowerOptions::default()).unwrap().form;
    assert!(!form.objective.is_quadratic());
    let best = enumerate(&form).unwrap();
    let ex = Arc::new(IncumbentExchange::new(&form, 1e-7, 1e-6));
    let r = solve(BackendKind::Highs, &form, Some(ex.clone()));
    assert_eq!(r.status, Status::Optimal, "{:?}", r.notes);
    let kept = ex.newer_than(0).expect("HiGHS published nothing");
    assert_eq!(kept.from, "highs");
    assert!(close(kept.cost, best, 1e-9), "published {} against the enumeration's {best}", kept.cost);
}

#[test]
fn bnb_extends_an_adopted_point_over_its_perspective_cones() {
    let mut tested = 0;
    for seed in 0..12u64 {
        let model = crate::on_off_instances::instance(seed, true);
        let form = lower(&model, &LowerOptions::default()).unwrap().form;
        let Some(best) = enumerate(&form) else { continue };
        let x = optimal_point(seed, &form, best);
        let ex = Arc::new(IncumbentExchange::new(&form, 1e-7, 1e-6));
        assert!(ex.publish(&x, "test").is_some(), "seed {seed}");
        let r = solve(BackendKind::Bnb, &form, Some(ex));
        assert_eq!(r.status, Status::Optimal, "seed {seed}: {:?}", r.notes);
        assert!(close(form.user_objective(r.objective.unwrap()), best, 1e-6), "seed {seed}");
        assert!(form.objective.squares.terms.iter().any(|t| t.on.is_some()), "seed {seed}: no on/off square");
        assert!(adopted(&r).is_some_and(|n| n.contains("1 from test")), "seed {seed}: {:?}", r.notes);
        tested += 1;
    }
    assert!(tested >= 8, "{tested} instances");
}

#[test]
fn the_race_fills_the_callers_exchange() {
    let mut tested = 0;
    for (seed, form, best) in instances(16) {
        let ex = Arc::new(IncumbentExchange::new(&form, 1e-7, 1e-6));
        let r = solve(BackendKind::Race, &form, Some(ex.clone()));
        assert_eq!(r.status, Status::Optimal, "seed {seed}: {:?}", r.notes);
        assert!(close(form.user_objective(r.objective.unwrap()), best, 1e-6), "seed {seed}");
        let kept =
            ex.newer_than(0).unwrap_or_else(|| panic!("seed {seed}: the race did not use the caller's exchange"));
        assert!(close(kept.cost, best, 1e-6), "seed {seed}: {kept:?}");
        tested += 1;
    }
    assert!(tested >= 10, "{tested} instances");
}
