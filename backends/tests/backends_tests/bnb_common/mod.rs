//! Shared helpers of the `bnb_*` tests: a seeded PRNG, a generator of small random MIQPs built
//! with the DSL, and an exact enumerator that solves every binary assignment as a Clarabel QP.
#![allow(dead_code)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use mico_dsl::{Group, Indicator, LinExpr, LinearConstraint, Model, StandardForm, Var, VarSpec};

/// SplitMix64: small, seeded, good enough for test data.
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(1))
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn unif(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unif()
    }
    /// Uniform integer in [0, n).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unif() < p
    }
}

/// A random instance and what was built into it.
pub struct Instance {
    /// The model.
    pub model: Model,
    /// Binary variables.
    pub binaries: Vec<Var>,
    /// True when an integer-infeasible row was added on purpose.
    pub infeasible_by_construction: bool,
}

/// A random MIQP: `nb` binaries, `nc` continuous columns, objective `Σ_k (l_kᵀx)² + cᵀx` plus a
/// small diagonal on the continuous columns (so unbounded sides cannot make it unbounded), random
/// rows satisfied by a random point, sometimes an exactly-one group, an indicator, and (with
/// probability `p_infeasible`) an integer-infeasible row.
pub fn random_instance(seed: u64, nb: usize, nc: usize, p_infeasible: f64) -> Instance {
    let mut rng = Rng::new(seed);
    let mut m = Model::new(format!("rand{seed}"));
    let z: Vec<Var> = (0..nb).map(|i| m.add_var(VarSpec::binary().named(format!("z{i}"))).unwrap()).collect();
    let mut x = Vec::new();
    for i in 0..nc {
        let spec = match rng.below(6) {
            0 => VarSpec::continuous(f64::NEG_INFINITY, rng.range(0.5, 3.0)),
            1 => VarSpec::continuous(rng.range(-3.0, -0.5), f64::INFINITY),
            _ => VarSpec::continuous(rng.range(-3.0, -0.5), rng.range(0.5, 3.0)),
        };
        x.push(m.add_var(spec.named(format!("x{i}"))).unwrap());
    }
    let all: Vec<Var> = z.iter().chain(&x).copied().collect();
    // a reference point that the random rows keep feasible
    let zp: Vec<f64> = (0..nb).map(|_| f64::from(u8::from(rng.chance(0.5)))).collect();
    let xp: Vec<f64> = (0..nc).map(|_| rng.range(-0.5, 0.5)).collect();
    let point = |v: Var| -> f64 {
        let i = v.index();
        if i < nb {
            zp[i]
        } else {
            xp[i - nb]
        }
    };
    let nrows = 1 + rng.below(nb + nc);
    for r in 0..nrows {
        let mut e = LinExpr::new();
        let mut val = 0.0;
        for &v in &all {
            if rng.chance(0.5) {
                let a = (rng.range(-2.0, 2.0) * 4.0).round() / 4.0;
                if a != 0.0 {
                    e.add_term(v, a);
                    val += a * point(v);
                }
            }
        }
        if e.terms.is_empty() {
            continue;
        }
        let slack = rng.range(0.0, 1.5);
        let c = match rng.below(3) {
            0 => LinearConstraint::leq(e, val + slack),
            1 => LinearConstraint::geq(e, val - slack),
            _ => LinearConstraint::range(val - slack, e, val + slack),
        };
        m.add(c.named(format!("r{r}"))).unwrap();
    }
    if nb >= 3 && rng.chance(0.3) {
        m.add(Group::exactly_one(z[..3].to_vec()).named("g")).unwrap();
    }
    if nb >= 1 && nc >= 1 && rng.chance(0.3) {
        // z_last ⇒ x0 ≤ -0.25 (x0 needs a finite upper and lower bound for big-M)
        let j = x[0];
        let (lo, hi) = (m.var(j).lb, m.var(j).ub);
        if lo.is_finite() && hi.is_finite() {
            m.add(Indicator::new(z[nb - 1], true, LinearConstraint::leq(j, -0.25)).named("ind")).unwrap();
        }
    }
    let mut infeasible = false;
    if nb >= 2 && rng.chance(p_infeasible) {
        // z0 + z1 = 0.5 has no integer solution but a relaxed one
        m.add(LinearConstraint::equals(z[0] + z[1], 0.5).named("odd")).unwrap();
        infeasible = true;
    }
    // objective
    let mut obj = mico_dsl::QuadExpr::new();
    let nsq = 1 + rng.below(nb + nc);
    for _ in 0..nsq {
        let mut e = LinExpr::new();
        for &v in &all {
            if rng.chance(0.6) {
                e.add_term(v, rng.range(-1.5, 1.5));
            }
        }
        obj.add_square(1.0, e);
    }
    for &v in &x {
        obj.add_square(0.05, LinExpr::from(v));
    }
    let mut lin = LinExpr::new();
    for &v in &all {
        lin.add_term(v, rng.range(-2.0, 2.0));
    }
    let obj = obj + mico_dsl::QuadExpr::from(lin);
    if rng.chance(0.25) {
        m.maximize(obj.scaled(-1.0)).unwrap();
    } else {
        m.minimize(obj).unwrap();
    }
    Instance { model: m, binaries: z, infeasible_by_construction: infeasible }
}

/// Solves the continuous QP of `form` with the columns in `fixed` fixed, `lb`/`ub` overriding
/// column bounds. Returns the minimisation-form optimum, or `None` when infeasible.
pub fn qp_with_bounds(form: &StandardForm, lb: &[f64], ub: &[f64]) -> Option<f64> {
    let n = form.num_cols();
    // rows: equalities first (form rows with lb == ub, and fixed columns), then inequalities
    let mut eq: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
    let mut ineq: Vec<(Vec<(usize, f64)>, f64)> = Vec::new(); // a x <= b
    for r in &form.rows {
        if r.lb == r.ub {
            eq.push((r.coeffs.clone(), r.ub));
            continue;
        }
        if r.ub.is_finite() {
            ineq.push((r.coeffs.clone(), r.ub));
        }
        if r.lb.is_finite() {
            ineq.push((r.coeffs.iter().map(|&(j, a)| (j, -a)).collect(), -r.lb));
        }
    }
    for j in 0..n {
        if lb[j] == ub[j] {
            eq.push((vec![(j, 1.0)], lb[j]));
            continue;
        }
        if ub[j].is_finite() {
            ineq.push((vec![(j, 1.0)], ub[j]));
        }
        if lb[j].is_finite() {
            ineq.push((vec![(j, -1.0)], -lb[j]));
        }
    }
    let m = eq.len() + ineq.len();
    let mut trip: Vec<(usize, usize, f64)> = Vec::new();
    let mut b = Vec::with_capacity(m);
    for (i, (c, rhs)) in eq.iter().chain(ineq.iter()).enumerate() {
        for &(j, a) in c {
            trip.push((i, j, a));
        }
        b.push(*rhs);
    }
    let a = csc(m, n, trip);
    let mut ptrip: Vec<(usize, usize, f64)> = Vec::new();
    for &(i, j, h) in &form.objective.hessian {
        ptrip.push((i.min(j), i.max(j), h));
    }
    let p = csc(n, n, ptrip);
    let q = form.objective.linear.clone();
    let mut cones = Vec::new();
    if !eq.is_empty() {
        cones.push(SupportedConeT::ZeroConeT(eq.len()));
    }
    if !ineq.is_empty() {
        cones.push(SupportedConeT::NonnegativeConeT(ineq.len()));
    }
    // a second attempt with other settings when the first is inconclusive
    let mut last = SolverStatus::Unsolved;
    for attempt in 0..3 {
        let settings = match attempt {
            0 => DefaultSettingsBuilder::default().verbose(false).build().unwrap(),
            1 => DefaultSettingsBuilder::default()
                .verbose(false)
                .equilibrate_enable(false)
                .max_iter(500)
                .build()
                .unwrap(),
            _ => DefaultSettingsBuilder::default()
                .verbose(false)
                .presolve_enable(false)
                .static_regularization_constant(1e-7)
                .max_iter(500)
                .build()
                .unwrap(),
        };
        let mut s = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).unwrap();
        s.solve();
        match s.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => return Some(form.objective.value(&s.solution.x)),
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => return None,
            other => last = other,
        }
    }
    panic!("enumerator QP ended with {last:?}")
}

fn csc(m: usize, n: usize, mut trip: Vec<(usize, usize, f64)>) -> CscMatrix<f64> {
    trip.sort_by_key(|t| (t.1, t.0));
    let mut merged: Vec<(usize, usize, f64)> = Vec::new();
    for t in trip {
        match merged.last_mut() {
            Some(l) if l.0 == t.0 && l.1 == t.1 => l.2 += t.2,
            _ => merged.push(t),
        }
    }
    let mut colptr = vec![0usize; n + 1];
    for t in &merged {
        colptr[t.1 + 1] += 1;
    }
    for j in 0..n {
        colptr[j + 1] += colptr[j];
    }
    CscMatrix::new(m, n, colptr, merged.iter().map(|t| t.0).collect(), merged.iter().map(|t| t.2).collect())
}

/// The minimisation-form optimum over all assignments of the integer (binary) columns of
/// `form` within the box `lb`/`ub`, each solved as a Clarabel QP; `None` when all are infeasible.
pub fn enumerate_box(form: &StandardForm, lb: &[f64], ub: &[f64]) -> Option<f64> {
    let ints: Vec<usize> = (0..form.num_cols()).filter(|&j| form.columns[j].integer).collect();
    assert!(ints.len() <= 14, "too many integer columns to enumerate");
    let mut best: Option<f64> = None;
    'assign: for mask in 0u32..(1u32 << ints.len()) {
        let mut l = lb.to_vec();
        let mut u = ub.to_vec();
        for (k, &j) in ints.iter().enumerate() {
            let v = f64::from((mask >> k) & 1);
            if v < l[j] || v > u[j] {
                continue 'assign;
            }
            l[j] = v;
            u[j] = v;
        }
        if let Some(v) = qp_with_bounds(form, &l, &u) {
            best = Some(best.map_or(v, |b: f64| b.min(v)));
        }
    }
    best
}

/// [`enumerate_box`] over the form's own bounds.
pub fn enumerate(form: &StandardForm) -> Option<f64> {
    let lb: Vec<f64> = form.columns.iter().map(|c| c.lb).collect();
    let ub: Vec<f64> = form.columns.iter().map(|c| c.ub).collect();
    enumerate_box(form, &lb, &ub)
}

/// `|a − b| ≤ tol · max(1, |b|)`.
pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

/// A cardinality-constrained mean-variance portfolio over `n` assets: `x_i ∈ [0, 1]`, binaries
/// `z_i` with `0.05 z_i ≤ x_i ≤ z_i`, `Σ x = 1`, `Σ z ≤ k`, minimise
/// `Σ_f (F_fᵀx)² + Σ d_i x_i² − 0.3 μᵀx` (a factor model).
pub fn portfolio(n: usize, k: usize, seed: u64) -> Model {
    let mut rng = Rng::new(seed);
    let mut m = Model::new(format!("portfolio{n}_{seed}"));
    let x: Vec<Var> =
        (0..n).map(|i| m.add_var(VarSpec::continuous(0.0, 1.0).named(format!("x{i}"))).unwrap()).collect();
    let z: Vec<Var> = (0..n).map(|i| m.add_var(VarSpec::binary().named(format!("z{i}"))).unwrap()).collect();
    for i in 0..n {
        m.add(LinearConstraint::leq(x[i] - z[i], 0.0).named(format!("on{i}"))).unwrap();
        m.add(LinearConstraint::geq(x[i] - 0.05 * z[i], 0.0).named(format!("min{i}"))).unwrap();
    }
    m.add(LinearConstraint::equals(x.iter().copied().sum::<LinExpr>(), 1.0).named("budget")).unwrap();
    m.add(LinearConstraint::leq(z.iter().copied().sum::<LinExpr>(), k as f64).named("card")).unwrap();
    let mut obj = mico_dsl::QuadExpr::new();
    for _ in 0..3 {
        let mut e = LinExpr::new();
        for &xi in &x {
            e.add_term(xi, rng.range(-0.5, 1.0));
        }
        obj.add_square(1.0, e);
    }
    let mut lin = LinExpr::new();
    for &xi in &x {
        obj.add_square(rng.range(0.05, 0.3), LinExpr::from(xi));
        lin.add_term(xi, -0.3 * rng.range(0.5, 1.5));
    }
    m.minimize(obj + mico_dsl::QuadExpr::from(lin)).unwrap();
    m
}

/// A path of `t` points in the plane, each in one of `r` random boxes (an exactly-one group per
/// point, big-M indicators for the box), from a start to a goal, minimising the squared step
/// lengths: the structure of the contact planner's MIQPs.
pub fn regions(t: usize, r: usize, seed: u64) -> Model {
    let mut rng = Rng::new(seed);
    let mut m = Model::new(format!("regions{t}x{r}_{seed}"));
    let boxes: Vec<[f64; 4]> = (0..r)
        .map(|_| {
            let (cx, cy) = (rng.range(-8.0, 8.0), rng.range(-8.0, 8.0));
            let (w, h) = (rng.range(1.0, 4.0), rng.range(1.0, 4.0));
            [cx - w, cx + w, cy - h, cy + h]
        })
        .collect();
    let mut prev: Option<(Var, Var)> = None;
    let mut obj = mico_dsl::QuadExpr::new();
    let start = (rng.range(-9.0, -6.0), rng.range(-9.0, 9.0));
    let goal = (rng.range(6.0, 9.0), rng.range(-9.0, 9.0));
    for s in 0..t {
        let px = m.add_var(VarSpec::continuous(-12.0, 12.0).named(format!("px{s}"))).unwrap();
        let py = m.add_var(VarSpec::continuous(-12.0, 12.0).named(format!("py{s}"))).unwrap();
        let bs: Vec<Var> = (0..r).map(|k| m.add_var(VarSpec::binary().named(format!("b{s}_{k}"))).unwrap()).collect();
        m.add(Group::exactly_one(bs.clone()).named(format!("one{s}"))).unwrap();
        for (k, bx) in boxes.iter().enumerate() {
            m.add(Indicator::new(bs[k], true, LinearConstraint::range(bx[0], px, bx[1])).named(format!("inx{s}_{k}")))
                .unwrap();
            m.add(Indicator::new(bs[k], true, LinearConstraint::range(bx[2], py, bx[3])).named(format!("iny{s}_{k}")))
                .unwrap();
        }
        match prev {
            None => {
                obj.add_square(1.0, px - start.0);
                obj.add_square(1.0, py - start.1);
            }
            Some((qx, qy)) => {
                obj.add_square(1.0, px - qx);
                obj.add_square(1.0, py - qy);
            }
        }
        prev = Some((px, py));
    }
    if let Some((qx, qy)) = prev {
        obj.add_square(1.0, qx - goal.0);
        obj.add_square(1.0, qy - goal.1);
    }
    m.minimize(obj).unwrap();
    m
}
