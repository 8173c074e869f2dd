//! The HiGHS backend's outer approximation on small MIQPs built with the DSL, against optima
//! known by hand or by enumeration of the binaries. Every solve has a stated time limit
//! (`LIMIT`); the whole file runs in a few seconds.
#![cfg(feature = "highs")]

use mico_backends::{solve_model, BackendKind, SolveOptions, SolveReport, Status};
use mico_dsl::{Group, Indicator, LinExpr, LinearConstraint, LowerOptions, Model, QuadExpr, Var, VarSpec};
use std::time::Duration;

/// Time limit of every solve.
const LIMIT: Duration = Duration::from_secs(30);
/// Tolerance of the model check.
const CHECK_TOL: f64 = 1e-6;

/// A small deterministic generator (64-bit LCG, high bits).
struct Lcg(u64);

impl Lcg {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.next_f64() * n as f64) as usize).min(n - 1)
    }
}

fn opts() -> SolveOptions {
    SolveOptions { time_limit: Some(LIMIT), ..crate::solve_options() }
}

fn solve(m: &Model, o: &SolveOptions) -> SolveReport {
    solve_model(m, BackendKind::Highs, &LowerOptions::default(), o).expect("solve runs")
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1.0)
}

/// Asserts an optimal report at `opt`, with a tight, valid bracket and a passing point.
fn assert_optimal(r: &SolveReport, opt: f64, what: &str) {
    assert_eq!(r.status, Status::Optimal, "{what}: {r:?}");
    let (obj, bound) = (r.objective.expect("objective"), r.bound.expect("bound"));
    assert!(close(obj, opt, 2e-6), "{what}: objective {obj} vs optimum {opt}");
    assert!(bound <= opt + 1e-7 * opt.abs().max(1.0), "{what}: bound {bound} above the optimum {opt}");
    assert!(r.gap().unwrap() <= 1e-6 || obj - bound <= 1e-9, "{what}: gap {:?}", r.gap());
    let check = r.check.as_ref().expect("check");
    assert!(check.passes_relaxed(CHECK_TOL), "{what}: check fails\n{}", check.summary());
}

/// A separable MIQP whose optimum is computable per binary assignment in closed form:
/// minimise `Σ wᵢ(xᵢ − tᵢ)² + Σ cᵢzᵢ` with `xᵢ ∈ [−1, 1]`, `xᵢ ≤ zᵢ`, `xᵢ ≥ −z₍ᵢ₊₁₎`,
/// a knapsack `Σ aᵢzᵢ ≤ b` and a cardinality `Σ zᵢ ≥ k`.
struct Separable {
    w: Vec<f64>,
    t: Vec<f64>,
    c: Vec<f64>,
    a: Vec<f64>,
    b: f64,
    k: usize,
}

impl Separable {
    fn random(rng: &mut Lcg) -> Self {
        let m = 2 + rng.below(7); // 2..=8 binaries
        Separable {
            w: (0..m).map(|_| rng.uniform(0.1, 2.0)).collect(),
            t: (0..m).map(|_| rng.uniform(-1.5, 1.5)).collect(),
            c: (0..m).map(|_| rng.uniform(-0.5, 0.5)).collect(),
            a: (0..m).map(|_| rng.uniform(1.0, 5.0)).collect(),
            b: rng.uniform(2.0, 3.0 * m as f64),
            k: rng.below(m + 1),
        }
    }

    fn model(&self) -> Model {
        let m = self.w.len();
        let mut model = Model::new("separable");
        let x = model.add_vars("x", m, VarSpec::continuous(-1.0, 1.0)).unwrap();
        let z = model.add_vars("z", m, VarSpec::binary()).unwrap();
        for i in 0..m {
            model.add(LinearConstraint::leq(x[i] - z[i], 0.0)).unwrap();
            model.add(LinearConstraint::geq(x[i] + z[(i + 1) % m], 0.0)).unwrap();
        }
        let knap: LinExpr = (0..m).map(|i| self.a[i] * z[i]).sum();
        model.add(LinearConstraint::leq(knap, self.b)).unwrap();
        let card: LinExpr = z.iter().map(|&v| LinExpr::from(v)).sum();
        model.add(LinearConstraint::geq(card, self.k as f64)).unwrap();
        let mut obj = QuadExpr::new();
        for ((&w, &t), &xi) in self.w.iter().zip(&self.t).zip(&x) {
            obj.add_square(w, xi - t);
        }
        let lin: LinExpr = (0..m).map(|i| self.c[i] * z[i]).sum();
        model.minimize(obj + lin).unwrap();
        model
    }

    /// The optimum by enumeration, `None` when no assignment is feasible.
    fn optimum(&self) -> Option<f64> {
        let m = self.w.len();
        let mut best: Option<f64> = None;
        for mask in 0u32..(1 << m) {
            let z: Vec<f64> = (0..m).map(|i| f64::from((mask >> i) & 1)).collect();
            let weight: f64 = (0..m).map(|i| self.a[i] * z[i]).sum();
            let count = mask.count_ones() as usize;
            if weight > self.b + 1e-12 || count < self.k {
                continue;
            }
            let mut cost = 0.0;
            for i in 0..m {
                let (lo, hi) = (-z[(i + 1) % m], z[i]);
                let xi = self.t[i].clamp(lo, hi);
                cost += self.w[i] * (xi - self.t[i]).powi(2) + self.c[i] * z[i];
            }
            best = Some(best.map_or(cost, |b: f64| b.min(cost)));
        }
        best
    }
}

#[test]
fn separable_miqps_match_enumeration() {
    let mut rng = Lcg(20240611);
    let (mut feasible, mut infeasible) = (0, 0);
    for case in 0..80 {
        let inst = Separable::random(&mut rng);
        let model = inst.model();
        let r = solve(&model, &opts());
        match inst.optimum() {
            Some(opt) => {
                feasible += 1;
                assert_optimal(&r, opt, &format!("case {case}"));
            }
            None => {
                infeasible += 1;
                assert_eq!(r.status, Status::Infeasible, "case {case}: {r:?}");
                assert!(r.values.is_none());
            }
        }
    }
    assert!(feasible > 40 && infeasible > 3, "feasible {feasible}, infeasible {infeasible}");
}

/// A coupled MIQP: `Σ_k (Σ_j Q_kj·x_j + Σ_j R_kj·z_j − q_k)² + cᵀz` over `x ∈ [−2, 2]ⁿ`,
/// binaries `z`, with `Σ x ≤ 1 + Σ z` and an exactly-one group over the first three binaries.
fn coupled(rng: &mut Lcg, n: usize, nz: usize) -> (Model, Vec<Var>) {
    let mut m = Model::new("coupled");
    let x = m.add_vars("x", n, VarSpec::continuous(-2.0, 2.0)).unwrap();
    let z = m.add_vars("z", nz, VarSpec::binary()).unwrap();
    let mut obj = QuadExpr::new();
    for _ in 0..n + 1 {
        let mut e = LinExpr::constant(-rng.uniform(-2.0, 2.0));
        for &xj in &x {
            e.add_term(xj, rng.uniform(-1.0, 1.0));
        }
        for &zj in &z {
            e.add_term(zj, rng.uniform(-1.0, 1.0));
        }
        obj.add_square(rng.uniform(0.2, 1.5), e);
    }
    let lin: LinExpr = z.iter().map(|&zj| rng.uniform(-0.3, 0.3) * zj).sum();
    let sx: LinExpr = x.iter().map(|&v| LinExpr::from(v)).sum();
    let sz: LinExpr = z.iter().map(|&v| LinExpr::from(v)).sum();
    m.add(LinearConstraint::leq(sx - sz, 1.0)).unwrap();
    m.add(Group::exactly_one(z[..3].to_vec())).unwrap();
    m.minimize(obj + lin).unwrap();
    (m, z)
}

#[test]
fn coupled_miqps_match_enumeration_over_native_qps() {
    // The optimum over each binary assignment comes from HiGHS's QP solver (the binaries fixed
    // by bounds, a continuous QP, so the native path); the outer approximation must find the
    // best of them.
    let mut rng = Lcg(7);
    for case in 0..12 {
        let (n, nz) = (2 + case % 3, 3 + case % 3);
        let (model, z) = coupled(&mut rng, n, nz);
        let r = solve(&model, &opts());
        let mut best = f64::INFINITY;
        for mask in 0u32..(1 << nz) {
            let mut fixed = model.clone();
            for (i, &zi) in z.iter().enumerate() {
                let v = f64::from((mask >> i) & 1);
                fixed.set_bounds(zi, v, v).unwrap();
            }
            let q = solve_model(&fixed, BackendKind::Highs, &LowerOptions::plain(), &opts()).unwrap();
            match q.status {
                Status::Optimal => best = best.min(q.objective.unwrap()),
                Status::Infeasible => {}
                s => panic!("case {case} mask {mask}: {s}"),
            }
        }
        assert_optimal(&r, best, &format!("coupled case {case}"));
    }
}

/// The scale problem: squares whose optimal values are ~0.05 inside ±1 bounds, where the binary
/// decisions hinge on the squares' exact cost. `z_i = 0` caps `x_i` at 0.02 (cost
/// `(0.02 − t_i)²`); `z_i = 1` frees it at a price `p`; the optimum picks per `i` the cheaper.
fn scale_model(targets: &[f64], price: f64) -> (Model, f64) {
    let mut m = Model::new("scale");
    let n = targets.len();
    let x = m.add_vars("x", n, VarSpec::continuous(-1.0, 1.0)).unwrap();
    let z = m.add_vars("z", n, VarSpec::binary()).unwrap();
    let mut obj = QuadExpr::new();
    let mut opt = 0.0;
    for i in 0..n {
        m.add(LinearConstraint::leq(x[i] - 0.98 * z[i], 0.02)).unwrap();
        obj.add_square(1.0, x[i] - targets[i]);
        opt += (targets[i] - 0.02).powi(2).min(price);
    }
    let lin: LinExpr = z.iter().map(|&v| price * v).sum();
    m.minimize(obj + lin).unwrap();
    (m, opt)
}

#[test]
fn small_squares_are_priced_at_their_scale() {
    let targets: Vec<f64> = (0..10).map(|i| 0.04 + 0.005 * i as f64).collect();
    let (model, opt) = scale_model(&targets, 0.001);
    // (t − 0.02)² ranges over 4e-4 .. 1.8e-3 around the price 1e-3: about half pick each way.
    let r = solve(&model, &opts());
    assert_optimal(&r, opt, "scale");
    // The decisions are the cheaper side for every i.
    let v = r.values.as_ref().unwrap();
    for (i, &t) in targets.iter().enumerate() {
        let want_free = (t - 0.02).powi(2) > 0.001;
        assert_eq!(v[10 + i] > 0.5, want_free, "z[{i}] with target {t}");
    }
    // The true cost is far from zero: a collapsed approximation would report ~0.
    assert!(r.objective.unwrap() > 5e-3);
    let surrogate = r.surrogate_objective.unwrap();
    assert!(surrogate <= r.objective.unwrap() + 1e-12 && close(surrogate, opt, 1e-5), "surrogate {surrogate}");
    eprintln!("scale: {:?}", r.notes);
}

#[test]
fn initial_cuts_alone_give_a_valid_bracket() {
    // One round with few cuts cannot close the gap; the bound is still below the optimum and
    // the true cost of the point above it, and the status is not optimal.
    let targets: Vec<f64> = (0..10).map(|i| 0.04 + 0.005 * i as f64).collect();
    let (model, opt) = scale_model(&targets, 0.001);
    let mut o = opts();
    o.highs.max_oa_rounds = 1;
    o.highs.initial_cuts = 3;
    let r = solve(&model, &o);
    let (obj, bound) = (r.objective.unwrap(), r.bound.unwrap());
    assert!(bound <= opt + 1e-12 && opt <= obj + 1e-12, "bracket [{bound}, {obj}] vs {opt}");
    assert_ne!(r.status, Status::Optimal, "{r:?}");
    assert!(r.gap().unwrap() > 1e-6);
    assert!(r.notes.iter().any(|n| n.contains("round limit")), "{:?}", r.notes);
    assert!(r.check.as_ref().unwrap().passes_relaxed(CHECK_TOL));

    // The same on random separable instances, with every round count from 1 to 3.
    let mut rng = Lcg(99);
    for case in 0..30 {
        let inst = Separable::random(&mut rng);
        let Some(opt) = inst.optimum() else { continue };
        let mut o = opts();
        o.highs.max_oa_rounds = 1 + case % 3;
        o.highs.initial_cuts = 1 + case % 4;
        let r = solve(&inst.model(), &o);
        let (obj, bound) = (r.objective.unwrap(), r.bound.unwrap());
        let tol = 1e-7 * opt.abs().max(1.0);
        assert!(bound <= opt + tol && opt <= obj + tol, "case {case}: bracket [{bound}, {obj}] vs {opt}");
        if r.status == Status::Optimal {
            assert!(r.gap().unwrap() <= 1e-6 || obj - bound <= 1e-9, "case {case}: optimal with gap {:?}", r.gap());
        }
    }
}

#[test]
fn without_the_fixed_integer_qp_the_cuts_alone_converge() {
    let targets: Vec<f64> = (0..6).map(|i| 0.04 + 0.007 * i as f64).collect();
    let (model, opt) = scale_model(&targets, 0.001);
    let mut o = opts();
    o.highs.native_qp = false;
    o.highs.max_oa_rounds = 100;
    let r = solve(&model, &o);
    assert_optimal(&r, opt, "cuts only");
    eprintln!("cuts only: {:?}", r.notes);
}

#[test]
fn maximisation_bound_is_above() {
    // maximise −(x − 0.3)² − (y + 0.2)² + z − 2·z·… written linearly: + 0.5 z, with x ≤ z.
    let mut m = Model::new("max");
    let x = m.add_var(VarSpec::continuous(-1.0, 1.0).named("x")).unwrap();
    let y = m.add_var(VarSpec::continuous(-1.0, 1.0).named("y")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(LinearConstraint::leq(x - z, 0.0)).unwrap();
    m.add(LinearConstraint::geq(y + x, 0.0)).unwrap();
    let mut obj = QuadExpr::new();
    obj.add_square(-1.0, x - 0.3);
    obj.add_square(-1.0, y + 0.2);
    m.maximize(obj + (-0.05) * z).unwrap();
    // z = 1: x, y with y ≥ −x: minimise (x − .3)² + (y + .2)² s.t. x + y ≥ 0 → project (.3, −.2)
    // onto x + y ≥ 0: (.3, −.2) has x + y = .1 ≥ 0, feasible: cost 0 − 0.05 = −0.05.
    // z = 0: x ≤ 0: x = 0, y ≥ 0 → y = 0: −(0.09 + 0.04) = −0.13.
    let r = solve(&m, &opts());
    assert_eq!(r.status, Status::Optimal);
    let (obj, bound) = (r.objective.unwrap(), r.bound.unwrap());
    assert!(close(obj, -0.05, 1e-6), "objective {obj}");
    assert!(bound >= -0.05 - 1e-9, "bound {bound} must be above the optimum");
    assert!(r.check.as_ref().unwrap().passes_relaxed(CHECK_TOL));
}

#[test]
fn indicators_groups_and_bilinear_terms_give_checked_points() {
    // Lowering adds big-M rows, McCormick cell binaries and copies; the returned point must
    // pass the model check (the exact bilinear residual aside), with a MIP start given for the
    // model's variables only.
    let mut m = Model::new("mixed");
    let u = m.add_var(VarSpec::continuous(0.0, 2.0).named("u")).unwrap();
    let v = m.add_var(VarSpec::continuous(-1.0, 1.0).named("v")).unwrap();
    let w = m.add_var(VarSpec::free().named("w")).unwrap();
    let a = m.add_var(VarSpec::binary().named("a")).unwrap();
    let b = m.add_var(VarSpec::binary().named("b")).unwrap();
    m.add(Indicator::new(a, true, LinearConstraint::geq(u, 1.5))).unwrap();
    m.add(Indicator::new(b, true, LinearConstraint::leq(u, 0.5))).unwrap();
    m.add(Group::exactly_one(vec![a, b])).unwrap();
    m.add(mico_dsl::Bilinear::new(w, u, v).pieces(4)).unwrap();
    m.minimize((u - 1.2).square() + (v - 0.4).square() + (w - 0.9).square() + 0.1 * a).unwrap();
    let mut o = opts();
    o.start = Some(vec![1.5, 0.5, 0.75, 1.0, 0.0]);
    let r = solve(&m, &o);
    assert_eq!(r.status, Status::Optimal, "{r:?}");
    assert!(r.check.as_ref().unwrap().passes_relaxed(CHECK_TOL), "{}", r.check.as_ref().unwrap().summary());
    assert!(r.notes.iter().any(|n| n.contains("MIP start")), "{:?}", r.notes);
    // The same without a start gives the same optimum.
    let r2 = solve(&m, &opts());
    assert!(close(r.objective.unwrap(), r2.objective.unwrap(), 1e-6));
    assert!(r.gap().unwrap() <= 1e-6);
}

/// A chain-structured MIQP: `Σ_k w_k (x_k + b_k·x_{k+1} + d_k·z_{k mod m} + o_k)² + cᵀz`,
/// `x ∈ [−1, 1]ⁿ`, `x_{j mod n} − z_j ≤ e_j`, exactly-one groups of five binaries.
fn chain(seed: u64, n: usize, nz: usize) -> Model {
    let mut rng = Lcg(seed);
    let mut m = Model::new("chain");
    let x = m.add_vars("x", n, VarSpec::continuous(-1.0, 1.0)).unwrap();
    let z = m.add_vars("z", nz, VarSpec::binary()).unwrap();
    let mut obj = QuadExpr::new();
    for k in 0..n {
        let mut e = LinExpr::constant(rng.uniform(-0.1, 0.1));
        e.add_term(x[k], 1.0);
        if k + 1 < n {
            e.add_term(x[k + 1], rng.uniform(-0.5, 0.5));
        }
        e.add_term(z[k % nz], rng.uniform(-0.1, 0.1));
        obj.add_square(rng.uniform(0.5, 2.0), e);
    }
    for (j, &zj) in z.iter().enumerate() {
        m.add(LinearConstraint::leq(x[j % n] - zj, rng.uniform(-0.05, 0.05))).unwrap();
    }
    for g in 0..nz / 5 {
        m.add(Group::exactly_one(z[5 * g..5 * g + 5].to_vec())).unwrap();
    }
    let lin: LinExpr = z.iter().map(|&v| rng.uniform(-0.01, 0.02) * v).sum();
    m.minimize(obj + lin).unwrap();
    m
}

#[test]
fn moderate_miqp_converges_and_both_refinements_agree() {
    // 30 continuous, 30 binaries, squares of size ~1e-3 around an objective of 0.02.
    let m = chain(30, 30, 30);
    let with_qp = solve(&m, &opts());
    assert_eq!(with_qp.status, Status::Optimal, "{:?}", with_qp.notes);
    assert!(with_qp.gap().unwrap() <= 1e-6);
    let mut o = opts();
    o.highs.native_qp = false;
    o.highs.max_oa_rounds = 100;
    let cuts_only = solve(&m, &o);
    // Cuts alone certify 1e-6 on this 0.02 objective only below HiGHS feasibility tolerance
    // 1e-9, the backend's floor (at 1e-10 HiGHS called wrong optima optimal, see
    // `tests/backends_tests/perspective.rs`): optimal, or an honest numerical error with a bracket within 1e-5.
    match cuts_only.status {
        Status::Optimal => {}
        Status::NumericalError => {
            assert!(cuts_only.gap().unwrap() <= 1e-5, "{:?}", cuts_only.notes);
            assert!(
                cuts_only.notes.iter().any(|n| n.contains("below what the solver resolves")),
                "{:?}",
                cuts_only.notes
            );
        }
        other => panic!("cuts only: {other} {:?}", cuts_only.notes),
    }
    let (a, b) = (with_qp.objective.unwrap(), cuts_only.objective.unwrap());
    assert!(close(a, b, 2e-6), "{a} vs {b}");
    // each bracket contains the other's incumbent
    assert!(with_qp.bound.unwrap() <= b + 1e-12 && cuts_only.bound.unwrap() <= a + 1e-12);
    for r in [&with_qp, &cuts_only] {
        assert!(r.check.as_ref().unwrap().passes_relaxed(CHECK_TOL));
    }
    eprintln!(
        "chain 30/30: fixed-integer QP {:.2}s {:?}; cuts only {:.2}s {:?}",
        with_qp.seconds,
        with_qp.notes.last(),
        cuts_only.seconds,
        cuts_only.notes.last()
    );
}

/// The `(rounds, fixed-integer QP solves)` of an outer-approximation report, from its note.
fn oa_counts(r: &SolveReport) -> (usize, usize) {
    let note = r.notes.iter().find(|n| n.starts_with("outer approximation")).expect("an outer-approximation note");
    let number_before = |word: &str| -> usize {
        let head = &note[..note.find(word).unwrap_or_else(|| panic!("`{word}` in {note}"))];
        head.split_whitespace().last().and_then(|w| w.parse().ok()).unwrap_or_else(|| panic!("a count in {note}"))
    };
    (number_before("round(s)"), number_before("fixed-integer QP"))
}

#[test]
fn an_assignment_already_solved_as_a_qp_is_not_solved_again() {
    // One feasible assignment (z = 1): every round's MILP returns it, and its QP is solved once.
    // The targets lie between the geometric tangent points, so the cuts need more than one round.
    let mut model = Model::new("one_assignment");
    let x = model.add_vars("x", 3, VarSpec::continuous(-2.0, 2.0)).unwrap();
    let z = model.add_var(VarSpec::binary().named("z")).unwrap();
    model.add(LinearConstraint::geq(LinExpr::from(z), 1.0)).unwrap();
    let sum: LinExpr = x.iter().map(|&v| LinExpr::from(v)).sum();
    model.add(LinearConstraint::leq(sum - 1.5 * z, 0.0)).unwrap();
    let targets = [0.737, -0.291, 1.113];
    let mut obj = QuadExpr::new();
    for (&xi, &t) in x.iter().zip(&targets) {
        obj.add_square(1.0, xi - t);
    }
    model.minimize(obj).unwrap();
    // The optimum by hand: project the targets onto Σx ≤ 1.5 (their sum 1.559 exceeds it).
    let shift = (targets.iter().sum::<f64>() - 1.5) / 3.0;
    let opt = 3.0 * shift * shift;
    let r = solve(&model, &opts());
    assert_optimal(&r, opt, "one assignment");
    let (rounds, qps) = oa_counts(&r);
    assert!(rounds >= 2, "the test needs several rounds to mean anything: {:?}", r.notes);
    assert_eq!(qps, 1, "{:?}", r.notes);
}
