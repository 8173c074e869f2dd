//! Bound tightening (`Backend::relaxation_ranges`) on random MILPs (seeded), on every compiled
//! backend: every range contains the column's true MILP range (min and max of the column over
//! the integer-feasible points, solved as MILPs), ranges by cases are never wider than the
//! unconditional ones, an infeasible model gets `Range::Empty` where its LP relaxation is
//! empty, and HiGHS's warm-started path agrees with the generic one-solve-per-LP path.

#[cfg(feature = "highs")]
use mico_backends::tighten::relaxation_ranges_by_solves;
use mico_backends::{solve_model, BackendKind, Range, RangeQuery, SolveOptions, Status};
use mico_dsl::{lower, Group, LinExpr, LinearConstraint, LowerOptions, Model, Var, VarSpec};
use std::time::Duration;

use crate::xorshift::Rng;

/// Three binaries in an exactly-one group, each switching a box on the continuous variables
/// (`z_k = 1 ⇒ x ∈ box_k`, written with bound-derived big-M rows), plus random rows.
fn random_model(seed: u64) -> (Model, Vec<Var>, Vec<Var>) {
    let mut r = Rng::seeded(seed);
    let mut m = Model::new(format!("tighten{seed}"));
    let bins: Vec<Var> = (0..3).map(|_| m.add_var(VarSpec::binary()).unwrap()).collect();
    let xs: Vec<Var> = (0..3).map(|_| m.add_var(VarSpec::continuous(-10.0, 10.0)).unwrap()).collect();
    m.add(Group::exactly_one(bins.iter().copied())).unwrap();
    for (k, &z) in bins.iter().enumerate() {
        for (i, &x) in xs.iter().enumerate() {
            let lo = r.range(-8.0, 4.0).round();
            let hi = lo + r.range(1.0, 5.0).round();
            // x ≤ hi + 20(1 − z), x ≥ lo − 20(1 − z)
            m.add(LinearConstraint::leq(x + 20.0 * z, hi + 20.0).named(format!("hi{k}_{i}"))).unwrap();
            m.add(LinearConstraint::geq(x - 20.0 * z, lo - 20.0).named(format!("lo{k}_{i}"))).unwrap();
        }
    }
    for k in 0..2 {
        let e: LinExpr = xs.iter().map(|&x| r.range(-2.0, 2.0).round() * x).sum();
        m.add(LinearConstraint::leq(e, r.range(-3.0, 6.0).round()).named(format!("r{k}"))).unwrap();
    }
    m.minimize(LinExpr::from(xs[0])).unwrap();
    (m, bins, xs)
}

fn queries(bins: &[Var], xs: &[Var], by_cases: bool) -> Vec<RangeQuery> {
    let cases: Vec<Vec<(usize, f64)>> = if by_cases {
        (0..bins.len())
            .map(|k| bins.iter().enumerate().map(|(i, b)| (b.index(), if i == k { 1.0 } else { 0.0 })).collect())
            .collect()
    } else {
        Vec::new()
    };
    xs.iter().map(|x| RangeQuery { column: x.index(), cases: cases.clone() }).collect()
}

/// The true range of `x` over the MILP's feasible points, by two MILP solves.
fn milp_range(m: &Model, x: Var, kind: BackendKind, opts: &SolveOptions) -> Option<(f64, f64)> {
    let mut ends = [0.0; 2];
    for (k, sign) in [1.0, -1.0].into_iter().enumerate() {
        let mut mm = m.clone();
        mm.minimize(sign * x).unwrap();
        let r = solve_model(&mm, kind, &LowerOptions::default(), opts).unwrap();
        match r.status {
            Status::Optimal => ends[k] = sign * r.objective.unwrap(),
            Status::Infeasible => return None,
            other => panic!("{other}"),
        }
    }
    Some((ends[0], ends[1]))
}

#[test]
fn ranges_contain_the_milp_range_and_cases_tighten_them() {
    let opts = SolveOptions { time_limit: Some(Duration::from_secs(10)), ..crate::solve_options() };
    for kind in BackendKind::compiled() {
        let backend = kind.instance().unwrap();
        let (mut feasible, mut tighter) = (0, 0);
        for seed in 0..25 {
            let (m, bins, xs) = random_model(seed);
            let form = lower(&m, &LowerOptions::default()).unwrap().form;
            let (plain, _) = backend.relaxation_ranges(&form, &queries(&bins, &xs, false), &opts).unwrap();
            let (cased, stats) = backend.relaxation_ranges(&form, &queries(&bins, &xs, true), &opts).unwrap();
            assert!(stats.lps > 0);
            for (i, &x) in xs.iter().enumerate() {
                let truth = milp_range(&m, x, kind, &opts);
                match (truth, cased[i]) {
                    (Some((lo, hi)), Range::Bounds { lo: a, hi: b }) => {
                        feasible += 1;
                        assert!(a <= lo + 1e-9 && hi <= b + 1e-9, "seed {seed} x{i}: [{a}, {b}] misses [{lo}, {hi}]");
                        let Range::Bounds { lo: pa, hi: pb } = plain[i] else { panic!("seed {seed}: {:?}", plain[i]) };
                        // Two different LPs meet at the same end only to the solvers' accuracy
                        // (Clarabel's interior point: ~1e-8).
                        assert!(
                            pa <= a + 1e-7 && b <= pb + 1e-7,
                            "seed {seed} x{i}: cases widened the range: [{a}, {b}] vs [{pa}, {pb}]"
                        );
                        if b - a < 0.99 * (pb - pa) {
                            tighter += 1;
                        }
                    }
                    // An infeasible MILP may or may not have an empty relaxation by cases.
                    (None, _) => {}
                    (Some(t), other) => panic!("seed {seed} x{i}: feasible {t:?} but {other:?}"),
                }
            }
        }
        // The generator gives cases something to do.
        assert!(feasible >= 30 && tighter >= 10, "{kind}: feasible {feasible}, tighter {tighter}");
    }
}

#[test]
fn empty_relaxation_gives_empty_range() {
    let mut m = Model::new("empty");
    let x = m.add_var(VarSpec::continuous(0.0, 1.0)).unwrap();
    let y = m.add_var(VarSpec::continuous(0.0, 1.0)).unwrap();
    m.add(LinearConstraint::geq(x + y, 3.0).named("too_much")).unwrap();
    m.minimize(LinExpr::from(x)).unwrap();
    let mut lo = LowerOptions::default();
    lo.propagation.enabled = false;
    let form = lower(&m, &lo).unwrap().form;
    for kind in BackendKind::compiled() {
        let q = [RangeQuery { column: x.index(), cases: Vec::new() }];
        let (r, _) = kind.instance().unwrap().relaxation_ranges(&form, &q, &crate::solve_options()).unwrap();
        assert_eq!(r, vec![Range::Empty], "{kind}");
    }
}

#[test]
fn a_query_outside_the_form_is_an_error() {
    let (m, _, _) = random_model(1);
    let form = lower(&m, &LowerOptions::default()).unwrap().form;
    let q = [RangeQuery { column: form.num_cols(), cases: Vec::new() }];
    for kind in BackendKind::compiled() {
        let e = kind.instance().unwrap().relaxation_ranges(&form, &q, &crate::solve_options()).unwrap_err();
        assert!(e.to_string().contains("RangeQuery::column"), "{e}");
    }
}

#[cfg(feature = "highs")]
#[test]
fn highs_warm_started_ranges_match_the_generic_path() {
    let opts = crate::solve_options();
    let backend = BackendKind::Highs.instance().unwrap();
    for seed in 0..10 {
        let (m, bins, xs) = random_model(seed);
        let form = lower(&m, &LowerOptions::default()).unwrap().form;
        let q = queries(&bins, &xs, true);
        let (warm, _) = backend.relaxation_ranges(&form, &q, &opts).unwrap();
        let (cold, _) = relaxation_ranges_by_solves(backend.as_ref(), &form, &q, &opts).unwrap();
        for (a, b) in warm.iter().zip(&cold) {
            match (a, b) {
                (Range::Bounds { lo: a0, hi: a1 }, Range::Bounds { lo: b0, hi: b1 }) => {
                    assert!((a0 - b0).abs() < 1e-6 && (a1 - b1).abs() < 1e-6, "seed {seed}: {a:?} vs {b:?}")
                }
                _ => assert_eq!(a, b, "seed {seed}"),
            }
        }
    }
}
