//! Incumbents shared through an `IncumbentExchange` (`SolveOptions::exchange`, which the race
//! gives its entrants): each backend publishes the points it finds, adopts a published point
//! that beats its own (bnb between batches, HiGHS at the start of an outer-approximation
//! round), still reaches the enumerated optimum, and ignores an exchange made for another form.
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
    let opts = SolveOptions { exchange, ..SolveOptions::default() };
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
                assert_eq!(mico_backends::exchange::summary(&r), note.strip_prefix("exchange: "));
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
            assert!(adopted(&r).is_none(), "seed {seed} {kind}: adopted its own point: {:?}", r.notes);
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
