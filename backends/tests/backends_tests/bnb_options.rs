//! Options of the `bnb` backend: every branching rule and node selection reaches the same
//! optima; two threads agree with one; one thread is deterministic; node and time limits return
//! the incumbent and the bound; starting points, priorities, continuous problems, general
//! integers, unbounded and infeasible relaxations, the progress callback.
#![cfg(feature = "clarabel")]

use crate::bnb_common;

use crate::bnb_common::{close, enumerate, portfolio, qp_with_bounds, random_instance, regions};
use mico_backends::bnb::BnbBackend;
use mico_backends::options::{Branching, NodeSelection};
use mico_backends::{solve_model, Backend, BackendKind, SolveOptions, SolveReport, Status};
use mico_dsl::{lower, LinearConstraint, LowerOptions, Model, VarSpec};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

const RULES: [Branching; 3] = [Branching::MostFractional, Branching::Pseudocost, Branching::Sos1Groups];
const SELECTIONS: [NodeSelection; 2] = [NodeSelection::DepthThenBestBound, NodeSelection::BestBound];

fn solve(m: &Model, opts: &SolveOptions) -> SolveReport {
    solve_model(m, BackendKind::Bnb, &LowerOptions::default(), opts).unwrap()
}

#[test]
fn every_rule_and_selection_reaches_the_enumerated_optimum() {
    let mut checked = 0;
    for seed in 0..30u64 {
        let inst = random_instance(2000 + seed, 6 + (seed as usize % 5), 2, 0.1);
        let expected = match lower(&inst.model, &LowerOptions::plain()) {
            Ok(l) => enumerate(&l.form).map(|v| l.form.user_objective(v)),
            Err(_) => None,
        };
        for rule in RULES {
            for sel in SELECTIONS {
                let mut opts = crate::solve_options();
                opts.bnb.branching = rule;
                opts.bnb.node_selection = sel;
                let r = solve(&inst.model, &opts);
                match expected {
                    None => assert_eq!(r.status, Status::Infeasible, "seed {seed} {rule:?} {sel:?}"),
                    Some(v) => {
                        assert_eq!(r.status, Status::Optimal, "seed {seed} {rule:?} {sel:?}");
                        assert!(
                            close(r.objective.unwrap(), v, 1e-6),
                            "seed {seed} {rule:?} {sel:?}: {:?} vs {v}",
                            r.objective
                        );
                        assert!(r.check.as_ref().unwrap().passes_relaxed(1e-6));
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked > 100, "{checked}");
}

#[test]
fn structured_instances_agree_across_rules_selections_and_threads() {
    // exactly-one groups with big-M (the planner's structure) and a cardinality portfolio
    for m in [regions(8, 4, 2), regions(10, 5, 3), portfolio(30, 6, 1)] {
        let mut values = Vec::new();
        for rule in RULES {
            for sel in SELECTIONS {
                for threads in [1, 2] {
                    let mut opts = SolveOptions { threads, ..crate::solve_options() };
                    opts.bnb.branching = rule;
                    opts.bnb.node_selection = sel;
                    let r = solve(&m, &opts);
                    assert_eq!(r.status, Status::Optimal, "{} {rule:?} {sel:?} {threads}", m.name());
                    assert!(r.check.as_ref().unwrap().passes_relaxed(1e-6));
                    values.push(r.objective.unwrap());
                }
            }
        }
        let best = values.iter().copied().fold(f64::INFINITY, f64::min);
        for v in &values {
            assert!(close(*v, best, 1e-6), "{}: {values:?}", m.name());
        }
    }
}

#[test]
fn two_threads_match_one_thread_on_random_instances() {
    for seed in 0..25u64 {
        let inst = random_instance(3000 + seed, 8 + (seed as usize % 3), 3, 0.1);
        let one = solve(&inst.model, &crate::solve_options());
        let two = solve(&inst.model, &SolveOptions { threads: 2, ..crate::solve_options() });
        assert_eq!(one.status, two.status, "seed {seed}");
        if let (Some(a), Some(b)) = (one.objective, two.objective) {
            assert!(close(a, b, 1e-6), "seed {seed}: {a} vs {b}");
        }
    }
}

#[test]
fn one_thread_is_deterministic() {
    let m = regions(8, 5, 11);
    let opts = crate::solve_options();
    let a = solve(&m, &opts);
    let b = solve(&m, &opts);
    assert!(a.nodes > 5, "{}", a.nodes);
    assert_eq!((a.nodes, a.iterations), (b.nodes, b.iterations));
    assert_eq!(a.objective.map(f64::to_bits), b.objective.map(f64::to_bits));
    assert_eq!(a.bound.map(f64::to_bits), b.bound.map(f64::to_bits));
    assert_eq!(a.values, b.values);
}

#[test]
fn node_limit_returns_the_incumbent_and_the_bound() {
    let m = regions(10, 5, 2);
    let full = solve(&m, &crate::solve_options());
    assert_eq!(full.status, Status::Optimal);
    assert!(full.nodes > 1);
    let r = solve(&m, &SolveOptions { node_limit: Some(1), ..crate::solve_options() });
    assert_eq!(r.status, Status::NodeLimit);
    assert_eq!(r.nodes, 1);
    let bound = r.bound.expect("a root bound");
    assert!(bound <= full.objective.unwrap() + 1e-9);
    if let Some(inc) = r.objective {
        assert!(bound <= inc, "{bound} > {inc}");
        assert!(r.check.as_ref().unwrap().passes_relaxed(1e-6));
    }
}

#[test]
fn time_limit_returns_the_incumbent_and_the_bound() {
    let m = regions(40, 8, 9);
    let t = std::time::Instant::now();
    let r = solve(&m, &SolveOptions { time_limit: Some(Duration::from_millis(300)), ..crate::solve_options() });
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
    assert_eq!(r.status, Status::TimeLimit);
    if let (Some(b), Some(o)) = (r.bound, r.objective) {
        assert!(b <= o, "{b} > {o}");
    }
    // an immediate limit proves nothing and returns nothing wrong
    let r = solve(&m, &SolveOptions { time_limit: Some(Duration::ZERO), ..crate::solve_options() });
    assert_eq!(r.status, Status::TimeLimit);
    assert!(r.objective.is_none() && r.bound.is_none());
}

#[test]
fn gap_limit_stops_early_with_a_valid_bound() {
    let m = regions(10, 5, 2);
    let exact = solve(&m, &crate::solve_options());
    let loose = solve(&m, &SolveOptions { rel_gap: 0.2, ..crate::solve_options() });
    assert_eq!(loose.status, Status::Optimal);
    let (o, b) = (loose.objective.unwrap(), loose.bound.unwrap());
    assert!(o - b <= 0.2 * o.abs() + 1e-9 && b <= exact.objective.unwrap() + 1e-9);
    assert!(loose.nodes <= exact.nodes);
}

#[test]
fn a_feasible_start_is_the_first_incumbent() {
    let m = regions(8, 5, 11);
    let best = solve(&m, &crate::solve_options());
    let mut opts = SolveOptions { start: best.values.clone(), node_limit: Some(1), ..crate::solve_options() };
    opts.bnb.heuristics = false;
    let r = solve(&m, &opts);
    assert!(r.notes.iter().any(|n| n.starts_with("start: feasible")), "{:?}", r.notes);
    assert!(close(r.objective.unwrap(), best.objective.unwrap(), 1e-9));
    // an infeasible start is ignored, and said so
    let mut bad = best.values.clone().unwrap();
    bad.iter_mut().for_each(|v| *v = 0.0);
    let r = solve(&m, &SolveOptions { start: Some(bad), ..crate::solve_options() });
    assert!(r.notes.iter().any(|n| n.starts_with("start: ignored")), "{:?}", r.notes);
    assert!(close(r.objective.unwrap(), best.objective.unwrap(), 1e-6));
    // a start of the wrong length too
    let r = solve(&m, &SolveOptions { start: Some(vec![0.0; 3]), ..crate::solve_options() });
    assert!(r.notes.iter().any(|n| n.contains("expected")), "{:?}", r.notes);
}

#[test]
fn continuous_problems_are_just_the_root() {
    let mut m = Model::new("qp");
    let x = m.add_var(VarSpec::continuous(-2.0, 2.0)).unwrap();
    let y = m.add_var(VarSpec::free()).unwrap();
    m.add(LinearConstraint::geq(x + y, 1.0)).unwrap();
    m.minimize((x - 3.0).square() + (y + 1.0).square()).unwrap();
    let r = solve(&m, &crate::solve_options());
    assert_eq!((r.status, r.nodes), (Status::Optimal, 1));
    // optimum: x = 2 (at its bound), y = -1 would give x + y = 1: feasible, f = 1
    assert!(close(r.objective.unwrap(), 1.0, 1e-6), "{:?}", r.objective);
    assert!(r.bound.unwrap() <= r.objective.unwrap());
    // an LP
    let mut m = Model::new("lp");
    let x = m.add_var(VarSpec::nonnegative()).unwrap();
    let y = m.add_var(VarSpec::nonnegative()).unwrap();
    m.add(LinearConstraint::leq(x + 2.0 * y, 4.0)).unwrap();
    m.add(LinearConstraint::leq(3.0 * x + y, 6.0)).unwrap();
    m.maximize(x + y).unwrap();
    let r = solve(&m, &crate::solve_options());
    assert_eq!((r.status, r.nodes), (Status::Optimal, 1));
    assert!(close(r.objective.unwrap(), 2.8, 1e-6));
    assert!(r.bound.unwrap() >= r.objective.unwrap());
}

#[test]
fn general_integers_match_enumeration() {
    for seed in 0..15u64 {
        let mut rng = bnb_common::Rng::new(seed);
        let mut m = Model::new("gint");
        let k: Vec<_> = (0..3).map(|_| m.add_var(VarSpec::integer(-2.0, 3.0)).unwrap()).collect();
        let x = m.add_var(VarSpec::continuous(-5.0, 5.0)).unwrap();
        m.add(LinearConstraint::leq(rng.range(0.5, 2.0) * k[0] + rng.range(0.5, 2.0) * k[1] - x, rng.range(0.0, 2.0)))
            .unwrap();
        m.add(LinearConstraint::geq(k[1] + k[2] + x, rng.range(-1.0, 1.0))).unwrap();
        let obj = (k[0] - rng.range(-2.0, 3.0)).square()
            + (k[1] + k[2] - rng.range(-2.0, 3.0)).square()
            + (x - k[2] - rng.range(-1.0, 1.0)).square();
        m.minimize(obj).unwrap();
        let form = lower(&m, &LowerOptions::plain()).unwrap().form;
        let mut best: Option<f64> = None;
        for code in 0..216 {
            let vals = [(code % 6) as f64 - 2.0, ((code / 6) % 6) as f64 - 2.0, (code / 36) as f64 - 2.0];
            let mut lb: Vec<f64> = form.columns.iter().map(|c| c.lb).collect();
            let mut ub: Vec<f64> = form.columns.iter().map(|c| c.ub).collect();
            for (i, v) in vals.iter().enumerate() {
                lb[i] = *v;
                ub[i] = *v;
            }
            if let Some(v) = qp_with_bounds(&form, &lb, &ub) {
                best = Some(best.map_or(v, |b: f64| b.min(v)));
            }
        }
        let r = solve(&m, &crate::solve_options());
        match best {
            Some(v) => {
                assert_eq!(r.status, Status::Optimal, "seed {seed}");
                assert!(close(r.objective.unwrap(), v, 1e-6), "seed {seed}: {:?} vs {v}", r.objective);
            }
            None => assert_eq!(r.status, Status::Infeasible, "seed {seed}"),
        }
    }
}

#[test]
fn unbounded_and_infeasible_relaxations_are_told_apart() {
    // unbounded: min -x with x >= 0 unbounded above, a binary elsewhere
    let mut m = Model::new("unb");
    let x = m.add_var(VarSpec::nonnegative()).unwrap();
    let z = m.add_var(VarSpec::binary()).unwrap();
    m.add(LinearConstraint::geq(x - z, 0.0)).unwrap();
    m.minimize(-1.0 * x + z).unwrap();
    let r = solve(&m, &crate::solve_options());
    assert_eq!(r.status, Status::Unbounded, "{:?}", r.notes);
    // an unbounded relaxation of an integer-infeasible problem is infeasible
    let mut m = Model::new("unb-inf");
    let x = m.add_var(VarSpec::nonnegative()).unwrap();
    let z = m.add_var(VarSpec::binary()).unwrap();
    let w = m.add_var(VarSpec::binary()).unwrap();
    m.add(LinearConstraint::equals(z + w, 1.5)).unwrap();
    m.minimize(-1.0 * x + z).unwrap();
    let r = solve(&m, &crate::solve_options());
    assert_eq!(r.status, Status::Infeasible, "{:?}", r.notes);
}

#[test]
fn priorities_are_accepted_and_keep_the_optimum() {
    let m = regions(6, 4, 21);
    let mut form = lower(&m, &LowerOptions::default()).unwrap().form;
    let plain = BnbBackend.solve(&form, &crate::solve_options()).unwrap();
    // branch on the last point's binaries first
    form.priorities = form.columns.iter().enumerate().map(|(j, c)| if c.integer { j as i32 } else { 0 }).collect();
    for rule in RULES {
        let mut opts = crate::solve_options();
        opts.bnb.branching = rule;
        let r = BnbBackend.solve(&form, &opts).unwrap();
        assert_eq!(r.status, Status::Optimal);
        assert!(close(r.objective.unwrap(), plain.objective.unwrap(), 1e-6), "{rule:?}");
    }
}

#[test]
fn progress_callback_and_log_report_the_search() {
    let m = regions(8, 5, 11);
    let calls = Arc::new(AtomicU64::new(0));
    let seen = calls.clone();
    let mut opts = SolveOptions {
        verbose: true,
        progress: Some(Arc::new(move |p: &mico_backends::Progress| {
            assert!(p.seconds >= 0.0);
            if let (Some(i), Some(b)) = (p.incumbent, p.bound) {
                assert!(b <= i + 1e-9);
            }
            seen.fetch_add(1, Ordering::Relaxed);
        })),
        ..crate::solve_options()
    };
    opts.bnb.log_every_nodes = 5;
    let r = solve(&m, &opts);
    assert_eq!(r.status, Status::Optimal);
    assert!(calls.load(Ordering::Relaxed) >= 2);
    assert!(r.iterations > 0 && r.seconds > 0.0);
}
