//! Both backends on the same random MILPs (seeded): same status, same optimum (relative 1e-6),
//! and both points pass the model check. Runs only when both backends are compiled in.

#![cfg(all(feature = "highs", feature = "clarabel"))]

use mico_backends::{solve_model, BackendKind, SolveOptions, Status};
use mico_dsl::{Group, LinExpr, LinearConstraint, LowerOptions, Model, VarSpec};
use std::time::Duration;

use crate::xorshift::Rng;

fn random_milp(seed: u64) -> Model {
    let mut r = Rng::seeded(seed);
    let mut m = Model::new(format!("milp{seed}"));
    let nb = 3 + (r.next() * 6.0) as usize;
    let nc = 2 + (r.next() * 4.0) as usize;
    let bins: Vec<_> = (0..nb).map(|_| m.add_var(VarSpec::binary()).unwrap()).collect();
    let ints: Vec<_> = (0..2).map(|_| m.add_var(VarSpec::integer(-3.0, 5.0)).unwrap()).collect();
    let conts: Vec<_> = (0..nc).map(|_| m.add_var(VarSpec::continuous(-2.0, 4.0)).unwrap()).collect();
    let all: Vec<_> = bins.iter().chain(&ints).chain(&conts).copied().collect();
    for k in 0..(3 + (r.next() * 5.0) as usize) {
        let mut e = LinExpr::new();
        for &v in &all {
            if r.next() < 0.6 {
                e.add_term(v, r.range(-3.0, 3.0).round());
            }
        }
        // Mostly feasible: the right-hand side leaves room around a random point.
        let rhs = r.range(-2.0, 6.0).round();
        m.add(LinearConstraint::leq(e, rhs).named(format!("r{k}"))).unwrap();
    }
    if r.next() < 0.5 {
        m.add(Group::exactly_one(bins[..3].iter().copied())).unwrap();
    }
    if seed % 4 == 0 {
        // Feasible for the LP relaxation, infeasible in integers: only branching proves it.
        m.add(LinearConstraint::equals(2.0 * bins[0] + 2.0 * bins[1] + 2.0 * ints[0], 1.0).named("odd")).unwrap();
    }
    let obj: LinExpr = all.iter().map(|&v| r.range(-4.0, 4.0).round() * v).sum();
    m.minimize(obj).unwrap();
    m
}

#[test]
fn both_backends_give_the_same_optimum_on_random_milps() {
    let opts = SolveOptions { time_limit: Some(Duration::from_secs(10)), ..crate::solve_options() };
    let (mut optimal, mut infeasible) = (0, 0);
    for seed in 0..60 {
        let m = random_milp(seed);
        let h = solve_model(&m, BackendKind::Highs, &LowerOptions::default(), &opts).unwrap();
        let b = solve_model(&m, BackendKind::Bnb, &LowerOptions::default(), &opts).unwrap();
        assert_eq!(h.status, b.status, "seed {seed}");
        match h.status {
            Status::Optimal => {
                let (ho, bo) = (h.objective.unwrap(), b.objective.unwrap());
                assert!((ho - bo).abs() <= 1e-6 * ho.abs().max(1.0), "seed {seed}: highs {ho} vs bnb {bo}");
                for r in [&h, &b] {
                    let c = r.check.as_ref().unwrap();
                    assert!(c.passes_relaxed(1e-6), "seed {seed} {}: {}", r.backend, c.summary());
                }
                optimal += 1;
            }
            Status::Infeasible => infeasible += 1,
            other => panic!("seed {seed}: {other}"),
        }
    }
    // The generator gives both kinds, so the test compares both verdicts.
    assert!(optimal >= 20 && infeasible >= 3, "optimal {optimal}, infeasible {infeasible}");
}
