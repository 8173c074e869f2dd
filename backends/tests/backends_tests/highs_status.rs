//! Statuses of the HiGHS backend, each reported as what it is: infeasible, unbounded (HiGHS's
//! "unbounded or infeasible" resolved), time limit and node limit (with the incumbent and the
//! bound), unsupported models and invalid options. Every solve has a stated time limit.
#![cfg(feature = "highs")]

use mico_backends::highs::HighsBackend;
use mico_backends::{solve_model, Backend, BackendError, BackendKind, SolveOptions, SolveReport, Status};
use mico_dsl::{lower, LinExpr, LinearConstraint, LowerOptions, Model, QuadExpr, VarSpec};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Time limit of solves expected to finish.
const LIMIT: Duration = Duration::from_secs(30);

fn opts() -> SolveOptions {
    SolveOptions { time_limit: Some(LIMIT), ..crate::solve_options() }
}

/// Solves without bound propagation, so that HiGHS (not the lowering) has to decide.
fn solve_plain(m: &Model, o: &SolveOptions) -> Result<SolveReport, BackendError> {
    solve_model(m, BackendKind::Highs, &LowerOptions::plain(), o)
}

/// A market-split instance (Cornuéjols–Dawande): `Σⱼ aᵢⱼ xⱼ + sᵢ⁺ − sᵢ⁻ = ⌊Σⱼ aᵢⱼ / 2⌋`,
/// binaries `x`, minimising the total slack; notoriously hard for branch and bound at
/// `n = 10(m − 1)`. With `quadratic`, the slacks are one free-signed `sᵢ` each, squared.
fn market_split(m: usize, n: usize, seed: u64, quadratic: bool) -> Model {
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) % 100
    };
    let mut model = Model::new("market_split");
    let x = model.add_vars("x", n, VarSpec::binary()).unwrap();
    let mut obj = QuadExpr::new();
    for i in 0..m {
        let a: Vec<f64> = (0..n).map(|_| next() as f64).collect();
        let total: f64 = a.iter().sum();
        let rhs = (total / 2.0).floor();
        let mut row: LinExpr = (0..n).map(|j| a[j] * x[j]).sum();
        if quadratic {
            let s = model.add_var(VarSpec::continuous(-total, total).named(format!("s{i}"))).unwrap();
            row.add_term(s, 1.0);
            obj.add_square(1.0, LinExpr::from(s));
        } else {
            let sp = model.add_var(VarSpec::nonnegative().named(format!("sp{i}"))).unwrap();
            let sm = model.add_var(VarSpec::nonnegative().named(format!("sm{i}"))).unwrap();
            row.add_term(sp, 1.0);
            row.add_term(sm, -1.0);
            obj = obj + LinExpr::from(sp) + LinExpr::from(sm);
        }
        model.add(LinearConstraint::equals(row, rhs)).unwrap();
    }
    model.minimize(obj).unwrap();
    model
}

#[test]
fn infeasible_lp_and_milp_are_proven_by_highs() {
    let mut m = Model::new("inf_lp");
    let x = m.add_var(VarSpec::continuous(0.0, 1.0)).unwrap();
    let y = m.add_var(VarSpec::continuous(0.0, 1.0)).unwrap();
    m.add(LinearConstraint::geq(x + y, 3.0)).unwrap();
    m.minimize(x - y).unwrap();
    let r = solve_plain(&m, &opts()).unwrap();
    assert_eq!(r.status, Status::Infeasible, "{r:?}");
    assert!(r.objective.is_none() && r.bound.is_none() && r.values.is_none());

    // Infeasible only by integrality: 2z = 1.
    let mut m = Model::new("inf_mip");
    let z = m.add_var(VarSpec::integer(0.0, 5.0)).unwrap();
    let x = m.add_var(VarSpec::continuous(0.0, 1.0)).unwrap();
    m.add(LinearConstraint::equals(2.0 * z, 1.0)).unwrap();
    m.minimize(x + z).unwrap();
    let r = solve_plain(&m, &opts()).unwrap();
    assert_eq!(r.status, Status::Infeasible, "{r:?}");

    // The same with a quadratic cost goes through the outer approximation.
    m.minimize((x - 0.5).square() + z).unwrap();
    let r = solve_plain(&m, &opts()).unwrap();
    assert_eq!(r.status, Status::Infeasible, "{r:?}");
}

#[test]
fn unbounded_models_are_reported_unbounded() {
    // LP: x ≥ 0 with cost −x, no row bounds it.
    let mut m = Model::new("unb_lp");
    let x = m.add_var(VarSpec::nonnegative().named("x")).unwrap();
    let y = m.add_var(VarSpec::continuous(0.0, 1.0).named("y")).unwrap();
    m.add(LinearConstraint::geq(x - y, 0.0)).unwrap();
    m.minimize(-1.0 * x + y).unwrap();
    let r = solve_plain(&m, &opts()).unwrap();
    eprintln!("unbounded LP: {:?}", r.notes);
    assert_eq!(r.status, Status::Unbounded, "{r:?}");
    assert!(r.values.is_none());

    // MILP, the same with a binary and an integer column in the ray.
    let mut m = Model::new("unb_mip");
    let x = m.add_var(VarSpec::nonnegative().named("x")).unwrap();
    let k = m.add_var(VarSpec::integer(0.0, f64::INFINITY).named("k")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(LinearConstraint::leq(x - k, 0.5)).unwrap();
    m.add(LinearConstraint::leq(z + x, 100.0 + 3.0 * k)).unwrap();
    m.maximize(x + z).unwrap();
    let r = solve_plain(&m, &opts()).unwrap();
    eprintln!("unbounded MILP: {:?}", r.notes);
    assert_eq!(r.status, Status::Unbounded, "{r:?}");

    // A bounded quadratic cost with an unbounded linear part: the outer approximation's MILP
    // is unbounded, and so is the model.
    let mut m = Model::new("unb_miqp");
    let x = m.add_var(VarSpec::nonnegative().named("x")).unwrap();
    let y = m.add_var(VarSpec::continuous(-1.0, 1.0).named("y")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(LinearConstraint::geq(x - z, 0.0)).unwrap();
    m.minimize((y - 0.5).square() - x + z).unwrap();
    let r = solve_plain(&m, &opts()).unwrap();
    eprintln!("unbounded MIQP: {:?}", r.notes);
    assert_eq!(r.status, Status::Unbounded, "{r:?}");
}

#[test]
fn unbounded_or_infeasible_is_resolved_not_guessed() {
    // An improving ray (x, cost −1, no upper bound) and an LP-infeasible triangle
    // (a + b ≥ 6, b + c ≥ 6, a + c ≥ 6 but a + b + c ≤ 8.9) that bound propagation does not see:
    // HiGHS's MIP presolve (an integer column makes it a MIP) answers "unbounded or infeasible",
    // and the answer must be infeasible.
    let mut m = Model::new("both");
    let x = m.add_var(VarSpec::nonnegative().named("x")).unwrap();
    m.add_var(VarSpec::integer(0.0, 10.0).named("k")).unwrap();
    let a = m.add_var(VarSpec::continuous(0.0, 10.0).named("a")).unwrap();
    let b = m.add_var(VarSpec::continuous(0.0, 10.0).named("b")).unwrap();
    let c = m.add_var(VarSpec::continuous(0.0, 10.0).named("c")).unwrap();
    m.add(LinearConstraint::geq(a + b, 6.0)).unwrap();
    m.add(LinearConstraint::geq(b + c, 6.0)).unwrap();
    m.add(LinearConstraint::geq(a + c, 6.0)).unwrap();
    m.add(LinearConstraint::leq(a + b + c, 8.9)).unwrap();
    m.add(LinearConstraint::geq(x - a, 0.0)).unwrap();
    m.minimize(-1.0 * x + a).unwrap();
    let r = solve_plain(&m, &opts()).unwrap();
    assert_eq!(r.status, Status::Infeasible, "{r:?}");
    assert!(
        r.notes.iter().any(|n| n.contains("unbounded or infeasible")
            && n.contains("feasibility problem")
            && n.contains("infeasible")),
        "{:?}",
        r.notes
    );
    // Relax the triangle (a + b + c ≤ 9.5): now feasible, so the same answer means unbounded.
    let mut m2 = Model::new("ray");
    let x = m2.add_var(VarSpec::nonnegative().named("x")).unwrap();
    m2.add_var(VarSpec::integer(0.0, 10.0).named("k")).unwrap();
    let a = m2.add_var(VarSpec::continuous(0.0, 10.0).named("a")).unwrap();
    let b = m2.add_var(VarSpec::continuous(0.0, 10.0).named("b")).unwrap();
    let c = m2.add_var(VarSpec::continuous(0.0, 10.0).named("c")).unwrap();
    m2.add(LinearConstraint::geq(a + b, 6.0)).unwrap();
    m2.add(LinearConstraint::geq(b + c, 6.0)).unwrap();
    m2.add(LinearConstraint::geq(a + c, 6.0)).unwrap();
    m2.add(LinearConstraint::leq(a + b + c, 9.5)).unwrap();
    m2.add(LinearConstraint::geq(x - a, 0.0)).unwrap();
    m2.minimize(-1.0 * x + a).unwrap();
    let r = solve_plain(&m2, &opts()).unwrap();
    assert_eq!(r.status, Status::Unbounded, "{r:?}");
    assert!(r.notes.iter().any(|n| n.contains("has a solution, so the model is unbounded")), "{:?}", r.notes);
}

#[test]
fn time_limit_returns_the_incumbent_and_a_valid_bound() {
    let m = market_split(4, 30, 11, false);
    let limit = Duration::from_millis(1200);
    let seen: Arc<std::sync::Mutex<Vec<u64>>> = Arc::default();
    let log = seen.clone();
    let o = SolveOptions {
        time_limit: Some(limit),
        progress: Some(Arc::new(move |p: &mico_backends::Progress| {
            if let Ok(mut v) = log.lock() {
                v.push(p.nodes);
            }
        })),
        ..crate::solve_options()
    };
    let t = Instant::now();
    let r = solve_plain(&m, &o).unwrap();
    let wall = t.elapsed();
    // Progress comes while HiGHS runs (every 0.5 s), not only at the end.
    let nodes = seen.lock().unwrap().clone();
    assert!(nodes.len() >= 3, "progress calls: {nodes:?}");
    assert!(nodes.windows(2).all(|w| w[0] <= w[1]), "{nodes:?}");
    eprintln!(
        "market split at {limit:?}: {:?} objective {:?} bound {:?} nodes {} in {wall:?}",
        r.status, r.objective, r.bound, r.nodes
    );
    assert_eq!(r.status, Status::TimeLimit, "{r:?}");
    assert!(wall < limit + Duration::from_secs(2), "took {wall:?}");
    let bound = r.bound.expect("a bound at the time limit");
    assert!(bound >= 0.0 - 1e-9, "slack totals are non-negative: {bound}");
    if let Some(obj) = r.objective {
        assert!(bound <= obj + 1e-9, "bound {bound} above incumbent {obj}");
        assert!(r.check.as_ref().unwrap().passes_relaxed(1e-6));
    }
}

#[test]
fn node_limit_is_a_node_limit() {
    let m = market_split(4, 30, 5, false);
    let o = SolveOptions { time_limit: Some(LIMIT), node_limit: Some(20), ..crate::solve_options() };
    let r = solve_plain(&m, &o).unwrap();
    assert_eq!(r.status, Status::NodeLimit, "{r:?}");
    assert!(r.nodes >= 20 && r.nodes <= 40, "nodes {}", r.nodes);
    if let (Some(obj), Some(bound)) = (r.objective, r.bound) {
        assert!(bound <= obj + 1e-9);
    }
}

#[test]
fn outer_approximation_stops_at_the_time_limit_with_its_bracket() {
    let m = market_split(4, 30, 3, true);
    let limit = Duration::from_millis(500);
    let o = SolveOptions { time_limit: Some(limit), ..crate::solve_options() };
    let t = Instant::now();
    let r = solve_plain(&m, &o).unwrap();
    eprintln!(
        "quadratic market split at {limit:?}: {:?} objective {:?} bound {:?} surrogate {:?} nodes {} in {:?}; {:?}",
        r.status,
        r.objective,
        r.bound,
        r.surrogate_objective,
        r.nodes,
        t.elapsed(),
        r.notes
    );
    assert!(t.elapsed() < limit + Duration::from_secs(3), "took {:?}", t.elapsed());
    assert_eq!(r.status, Status::TimeLimit, "{r:?}");
    if let (Some(obj), Some(bound)) = (r.objective, r.bound) {
        assert!(bound <= obj + 1e-9, "bound {bound} above incumbent {obj}");
        let surrogate = r.surrogate_objective.unwrap();
        assert!(surrogate <= obj + 1e-9, "the surrogate under-estimates: {surrogate} vs {obj}");
        assert!(r.check.as_ref().unwrap().passes_relaxed(1e-6));
    }
}

#[test]
fn unbounded_square_in_a_mip_is_unsupported_and_named() {
    let mut m = Model::new("free_square");
    let f = m.add_var(VarSpec::free().named("free_one")).unwrap();
    let y = m.add_var(VarSpec::continuous(0.0, 1.0).named("y")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(LinearConstraint::leq(y - z, 0.0)).unwrap();
    m.minimize((f - y).square() + (y - 0.3).square() - z).unwrap();
    match solve_plain(&m, &opts()) {
        Err(e @ BackendError::Unsupported { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("free_one") && msg.contains("y"), "{msg}");
        }
        other => panic!("expected Unsupported, got {other:?}"),
    }
    // With the free variable bounded it solves: f = y = 0.3 + … , z = 1.
    m.set_bounds(f, -10.0, 10.0).unwrap();
    let r = solve_plain(&m, &opts()).unwrap();
    assert_eq!(r.status, Status::Optimal, "{r:?}");
    assert!((r.objective.unwrap() - (-1.0)).abs() < 1e-6, "{r:?}");
}

#[test]
fn invalid_options_are_errors() {
    let mut m = Model::new("opts");
    let x = m.add_var(VarSpec::continuous(0.0, 1.0)).unwrap();
    let z = m.add_var(VarSpec::binary()).unwrap();
    m.minimize(x + z).unwrap();
    let form = lower(&m, &LowerOptions::plain()).unwrap().form;
    let bad_start = SolveOptions { start: Some(vec![0.0]), ..opts() };
    assert!(matches!(HighsBackend.solve(&form, &bad_start), Err(BackendError::InvalidOption { option: "start", .. })));
    let mut bad_scale = opts();
    bad_scale.highs.smallest_cut_scale = 0.0;
    assert!(matches!(
        HighsBackend.solve(&form, &bad_scale),
        Err(BackendError::InvalidOption { option: "highs.smallest_cut_scale", .. })
    ));
    let zero_threads = SolveOptions { threads: 0, ..opts() };
    assert!(matches!(
        HighsBackend.solve(&form, &zero_threads),
        Err(BackendError::InvalidOption { option: "threads", .. })
    ));
}

#[test]
fn thread_count_can_change_between_solves_on_one_thread() {
    let m = market_split(2, 10, 1, false);
    for threads in [2, 1, 3, 1] {
        let o = SolveOptions { threads, ..opts() };
        let r = solve_plain(&m, &o).unwrap();
        assert_eq!(r.status, Status::Optimal, "threads {threads}: {r:?}");
    }
}

#[test]
fn progress_is_reported_and_start_is_used() {
    let m = market_split(2, 12, 2, true);
    let calls = Arc::new(AtomicUsize::new(0));
    let c = calls.clone();
    let mut o = opts();
    o.progress = Some(Arc::new(move |p: &mico_backends::Progress| {
        assert!(p.seconds >= 0.0);
        c.fetch_add(1, Ordering::Relaxed);
    }));
    let r = solve_plain(&m, &o).unwrap();
    assert_eq!(r.status, Status::Optimal, "{r:?}");
    assert!(calls.load(Ordering::Relaxed) >= 1);
    // Restart from the optimum: same value, and the note says a start was given.
    let mut o2 = opts();
    o2.start = r.values.clone();
    let r2 = solve_plain(&m, &o2).unwrap();
    assert_eq!(r2.status, Status::Optimal);
    assert!((r2.objective.unwrap() - r.objective.unwrap()).abs() <= 1e-6 * r.objective.unwrap().abs().max(1.0));
    assert!(r2.notes.iter().any(|n| n.contains("MIP start")), "{:?}", r2.notes);
}

#[test]
fn empty_and_trivial_forms() {
    // No variables: optimal at the constant.
    let mut m = Model::new("empty");
    m.minimize(QuadExpr::from(2.5)).unwrap();
    let r = solve_plain(&m, &opts()).unwrap();
    assert_eq!(r.status, Status::Optimal);
    assert_eq!(r.objective, Some(2.5));
    // Crossed bounds are infeasible before HiGHS runs.
    let mut m = Model::new("crossed");
    let x = m.add_var(VarSpec::continuous(0.0, 1.0)).unwrap();
    m.add(LinearConstraint::range(2.0, x, 1.0)).unwrap();
    m.minimize(x).unwrap();
    let r = solve_plain(&m, &opts()).unwrap();
    assert_eq!(r.status, Status::Infeasible, "{r:?}");
}

#[test]
fn milp_with_a_tiny_objective_still_closes_its_gap() {
    // A knapsack whose profits are of size 1e-5: HiGHS prunes within its absolute feasibility
    // tolerance (1e-7) of the incumbent, and its LP bounds are exact only up to that tolerance,
    // which at this size is a relative gap far above 1e-6; the backend must still report a
    // bracket within the tolerance (or not claim optimality).
    let n = 25;
    let mut m = Model::new("tiny");
    let x = m.add_vars("x", n, VarSpec::binary()).unwrap();
    let y = m.add_var(VarSpec::continuous(0.0, 1.0).named("y")).unwrap();
    let weights: Vec<f64> = (0..n).map(|i| 3.0 + ((i * 7919) % 13) as f64 + 0.37 * i as f64).collect();
    let profits: Vec<f64> = (0..n).map(|i| 1e-5 * (1.0 + ((i * 104729) % 17) as f64 * 0.731)).collect();
    let cap: LinExpr = (0..n).map(|i| weights[i] * x[i]).sum::<LinExpr>() + 2.5 * y;
    m.add(LinearConstraint::leq(cap, 41.3)).unwrap();
    let value: LinExpr = (0..n).map(|i| profits[i] * x[i]).sum::<LinExpr>() + 0.9e-5 * y;
    m.maximize(value).unwrap();
    let r = solve_plain(&m, &opts()).unwrap();
    eprintln!("tiny MILP: {:?} {:?} {:?} {:?}", r.status, r.objective, r.bound, r.notes);
    let (obj, bound) = (r.objective.unwrap(), r.bound.unwrap());
    assert!(bound >= obj - 1e-15, "maximisation: bound {bound} below incumbent {obj}");
    if r.status == Status::Optimal {
        assert!(r.gap().unwrap() <= 1e-6 || bound - obj <= 1e-9, "optimal with gap {:?}", r.gap());
    }
    assert!(r.check.as_ref().unwrap().passes_relaxed(1e-6));
}
