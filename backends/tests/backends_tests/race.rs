//! The race (`BackendKind::Race`) and the interrupt it stops its losers with
//! (`SolveOptions::interrupt`): on small random MIQPs the race's verdict and optimum are the
//! enumeration's, whichever backend wins; a solve whose interrupt is raised before it starts,
//! or during a long MIP run (a single HiGHS run, so HiGHS's own callback must stop it), stops on
//! every backend with status `Interrupted`.
#![cfg(all(feature = "highs", feature = "clarabel"))]

use crate::bnb_common::{close, enumerate, random_instance};
use mico_backends::{solve_model, BackendKind, SolveOptions, Status};
use mico_dsl::{lower, LowerError, LowerOptions};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

#[test]
fn the_race_reaches_the_enumerated_verdict_and_optimum() {
    let (mut optimal, mut infeasible) = (0, 0);
    let mut winners = std::collections::BTreeSet::new();
    for seed in 0..60u64 {
        let inst = random_instance(seed, 1 + (seed as usize % 8), 1 + (seed as usize % 3), 0.15);
        let m = &inst.model;
        let expected = match lower(m, &LowerOptions::plain()) {
            Ok(l) => enumerate(&l.form).map(|v| l.form.user_objective(v)),
            Err(LowerError::Infeasible { .. }) => None,
            Err(e) => panic!("seed {seed}: lowering failed: {e}"),
        };
        let r = solve_model(m, BackendKind::Race, &LowerOptions::default(), &crate::solve_options()).unwrap();
        match expected {
            None => {
                assert_eq!(r.status, Status::Infeasible, "seed {seed}: {:?}", r.notes);
                infeasible += 1;
            }
            Some(best) => {
                assert_eq!(r.status, Status::Optimal, "seed {seed}: {:?}", r.notes);
                let got = r.objective.unwrap();
                assert!(close(got, best, 1e-6), "seed {seed}: race {got} vs enumeration {best} ({:?})", r.notes);
                assert!(r.check.as_ref().unwrap().passes_relaxed(1e-6), "seed {seed}");
                optimal += 1;
            }
        }
        // an instance the lowering proves infeasible never reaches the race (the report is the
        // race's own); the others name their winner
        match r.notes.iter().find(|n| n.starts_with("race: ")) {
            Some(note) => {
                assert!(r.backend == "highs" || r.backend == "bnb", "seed {seed}: backend {}", r.backend);
                assert!(note.starts_with(&format!("race: {} decided first", r.backend)), "seed {seed}: {note}");
                winners.insert(r.backend.clone());
            }
            None => assert!(r.backend == "race" && r.status == Status::Infeasible, "seed {seed}: {:?}", r.notes),
        }
    }
    eprintln!("race: {optimal} optimal, {infeasible} infeasible, winners {winners:?}");
    assert!(optimal >= 20 && infeasible >= 3, "{optimal} optimal, {infeasible} infeasible");
    assert!(!winners.is_empty(), "no instance reached the race");
}

/// A market-split instance (Cornuéjols and Dawande): 4 equality rows over 30 binaries with
/// random weights in 0..100 and right-hand sides half the row sums, the violations penalised.
/// Such instances take branch-and-bound solvers minutes; its objective is linear, so HiGHS
/// solves it in a single MIP run.
fn market_split() -> mico_dsl::Model {
    use mico_dsl::{LinExpr, LinearConstraint, Model, VarSpec};
    let mut rng = crate::xorshift::Rng::seeded(20261218);
    let mut m = Model::new("market_split");
    let x: Vec<_> = (0..30).map(|j| m.add_var(VarSpec::binary().named(format!("x{j}"))).unwrap()).collect();
    let mut cost = LinExpr::new();
    for i in 0..4 {
        let (mut row, mut total) = (LinExpr::new(), 0.0);
        for &v in &x {
            let a = (rng.next() * 100.0).floor();
            row += a * v;
            total += a;
        }
        let over = m.add_var(VarSpec::continuous(0.0, f64::INFINITY).named(format!("over{i}"))).unwrap();
        let under = m.add_var(VarSpec::continuous(0.0, f64::INFINITY).named(format!("under{i}"))).unwrap();
        m.add(LinearConstraint::equals(row - over + under, (total / 2.0).floor())).unwrap();
        cost += over + under;
    }
    m.minimize(cost).unwrap();
    m
}

#[test]
fn an_interrupt_raised_during_a_mip_run_stops_it() {
    let m = market_split();
    for kind in [BackendKind::Highs, BackendKind::Bnb, BackendKind::Race] {
        let flag = Arc::new(AtomicBool::new(false));
        let raiser = {
            let flag = flag.clone();
            std::thread::spawn(move || {
                std::thread::sleep(Duration::from_millis(300));
                flag.store(true, std::sync::atomic::Ordering::Relaxed);
            })
        };
        let opts =
            SolveOptions { interrupt: Some(flag), time_limit: Some(Duration::from_secs(60)), ..crate::solve_options() };
        let r = solve_model(&m, kind, &LowerOptions::default(), &opts).unwrap();
        raiser.join().unwrap();
        assert_eq!(r.status, Status::Interrupted, "{kind}: {:?}", r.notes);
        // stopped soon after the signal, not at the 60 s limit
        assert!(r.seconds < 20.0, "{kind}: stopped after {} s", r.seconds);
        if let (Some(o), Some(b)) = (r.objective, r.bound) {
            assert!(b <= o + 1e-9, "{kind}: bound {b} above the objective {o}");
        }
    }
}

#[test]
fn a_raised_interrupt_stops_every_backend_at_once() {
    // a model that needs branching: the random instance with the most binaries
    let inst = random_instance(7, 10, 3, 0.0);
    for kind in [BackendKind::Highs, BackendKind::Bnb, BackendKind::Race] {
        let opts = SolveOptions {
            interrupt: Some(Arc::new(AtomicBool::new(true))),
            time_limit: Some(Duration::from_secs(60)),
            ..crate::solve_options()
        };
        let r = solve_model(&inst.model, kind, &LowerOptions::default(), &opts).unwrap();
        assert_eq!(r.status, Status::Interrupted, "{kind}: {:?}", r.notes);
        assert!(r.seconds < 10.0, "{kind}: {} s", r.seconds);
    }
}

#[test]
fn after_a_race_returns_its_losers_stop_and_never_call_the_progress_callback() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let calls = Arc::new(AtomicUsize::new(0));
    let counter = calls.clone();
    let progress: mico_backends::ProgressCallback = Arc::new(move |_| {
        counter.fetch_add(1, Ordering::SeqCst);
    });
    let mut left_running = 0;
    for seed in 0..20u64 {
        let inst = random_instance(seed, 4 + (seed as usize % 6), 2, 0.0);
        let opts = SolveOptions { progress: Some(progress.clone()), ..crate::solve_options() };
        let r = solve_model(&inst.model, BackendKind::Race, &LowerOptions::default(), &opts).unwrap();
        let at_return = calls.load(Ordering::SeqCst);
        if r.notes.iter().any(|n| n.contains("still stopping at return")) {
            left_running += 1;
        }
        // (other tests' races may be running: the registry is not this test's to count)
        mico_backends::race::join_stragglers();
        assert_eq!(calls.load(Ordering::SeqCst), at_return, "seed {seed}: a loser called back after the return");
    }
    eprintln!("losers still stopping at return: {left_running} of 20");
}
