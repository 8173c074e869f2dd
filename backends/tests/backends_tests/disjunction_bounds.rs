//! The hull lowering of a disjunction is never weaker than the big-M lowering, measured by LP
//! bounds on random instances (seeded): the LP relaxation of the hull form has an optimum at
//! least the big-M form's (minimisation), both MILP optima are equal, and equal to the best of
//! one LP per arm (the disjunction enumerated by hand, with no disjunction in the model).
//! Solved with the `bnb` backend (Clarabel) and, when compiled, with HiGHS.

#![cfg(feature = "clarabel")]

use mico_backends::{solve_model, BackendKind, SolveOptions, SolveReport, Status};
use mico_dsl::{
    lower, Disjunction, DisjunctionLowering, LinExpr, LinearConstraint, LowerOptions, Model, StandardForm, Var, VarSpec,
};
use std::time::Duration;

use crate::xorshift::Rng;

/// One arm as data: rows `(coefficients, lb, ub)` over the shared variables.
type ArmRows = Vec<(Vec<f64>, f64, f64)>;

struct Instance {
    boxes: Vec<(f64, f64)>,
    at_most_one: bool,
    arms: Vec<ArmRows>,
    cost_x: Vec<f64>,
    cost_z: Vec<f64>,
}

fn random_instance(seed: u64) -> Instance {
    let mut r = Rng::seeded(seed);
    let n = 1 + (r.next() * 3.0) as usize;
    let boxes: Vec<(f64, f64)> = (0..n)
        .map(|_| {
            let lb = r.int(-5, 1);
            (lb, lb + r.int(1, 8))
        })
        .collect();
    let n_arms = 2 + (r.next() * 2.0) as usize;
    let arms = (0..n_arms)
        .map(|_| {
            // Rows through a neighbourhood of a random centre in the box: mostly feasible arms.
            let centre: Vec<f64> = boxes.iter().map(|&(l, u)| r.range(l, u)).collect();
            (0..1 + (r.next() * 3.0) as usize)
                .map(|_| {
                    let a: Vec<f64> = (0..n).map(|_| r.int(-3, 3)).collect();
                    let at: f64 = a.iter().zip(&centre).map(|(a, c)| a * c).sum();
                    match (r.next() * 4.0) as usize {
                        0 => (a, at.round(), at.round()),
                        1 => (a, f64::NEG_INFINITY, (at + r.range(0.0, 2.0)).round()),
                        2 => (a, (at - r.range(0.0, 2.0)).round(), f64::INFINITY),
                        _ => (a, (at - 1.0).round(), (at + 1.0).round()),
                    }
                })
                .collect()
        })
        .collect();
    let mut arms: Vec<ArmRows> = arms;
    let mut at_most_one = r.next() < 0.5;
    if seed % 8 == 7 {
        // Infeasible: exactly one arm, and every arm asks x0 beyond its box.
        at_most_one = false;
        let mut a = vec![0.0; n];
        a[0] = 1.0;
        for arm in &mut arms {
            arm.push((a.clone(), boxes[0].1 + 0.5, f64::INFINITY));
        }
    }
    Instance {
        at_most_one,
        cost_x: (0..n).map(|_| r.int(-4, 4)).collect(),
        // negative costs too: with at most one arm, "no arm" (x anywhere in its box) must not
        // always win
        cost_z: (0..n_arms).map(|_| r.int(-6, 2)).collect(),
        boxes,
        arms,
    }
}

fn expr(a: &[f64], xs: &[Var]) -> LinExpr {
    let mut e = LinExpr::new();
    for (&c, &x) in a.iter().zip(xs) {
        e += c * x;
    }
    e
}

/// The variables, and the objective `cost_x·x + cost_z·z`.
fn base(inst: &Instance, m: &mut Model) -> (Vec<Var>, Vec<Var>) {
    let xs: Vec<Var> = inst
        .boxes
        .iter()
        .enumerate()
        .map(|(i, &(l, u))| m.add_var(VarSpec::continuous(l, u).named(format!("x{i}"))).unwrap())
        .collect();
    let zs: Vec<Var> =
        (0..inst.arms.len()).map(|k| m.add_var(VarSpec::binary().named(format!("z{k}"))).unwrap()).collect();
    let obj = expr(&inst.cost_x, &xs) + expr(&inst.cost_z, &zs);
    m.minimize(obj).unwrap();
    (xs, zs)
}

fn disjunctive_model(inst: &Instance) -> Model {
    let mut m = Model::new("disj");
    let (xs, zs) = base(inst, &mut m);
    let mut d = if inst.at_most_one { Disjunction::at_most_one() } else { Disjunction::exactly_one() };
    for (k, rows) in inst.arms.iter().enumerate() {
        d = d.arm(zs[k], rows.iter().map(|(a, lb, ub)| LinearConstraint::range(*lb, expr(a, &xs), *ub)));
    }
    m.add(d.named("d")).unwrap();
    m
}

/// The optimum by enumeration: one plain LP per arm (its binary fixed at 1, the others at 0),
/// and for at-most-one the LP with every binary at 0; `None` when every one is infeasible.
fn enumerated_optimum(inst: &Instance, kind: BackendKind, opts: &SolveOptions) -> Option<f64> {
    let mut best: Option<f64> = None;
    let choices: Vec<Option<usize>> = (0..inst.arms.len()).map(Some).chain(inst.at_most_one.then_some(None)).collect();
    for choice in choices {
        let mut m = Model::new("arm");
        let (xs, zs) = base(inst, &mut m);
        for (k, &z) in zs.iter().enumerate() {
            let v = if choice == Some(k) { 1.0 } else { 0.0 };
            m.set_bounds(z, v, v).unwrap();
        }
        if let Some(k) = choice {
            for (a, lb, ub) in &inst.arms[k] {
                m.add(LinearConstraint::range(*lb, expr(a, &xs), *ub)).unwrap();
            }
        }
        let rep = solve_model(&m, kind, &LowerOptions::default(), opts).unwrap();
        match rep.status {
            Status::Optimal => {
                let v = rep.objective.unwrap();
                best = Some(best.map_or(v, |b: f64| b.min(v)));
            }
            Status::Infeasible => {}
            other => panic!("enumeration LP: {other}"),
        }
    }
    best
}

fn form(m: &Model, l: DisjunctionLowering) -> StandardForm {
    lower(m, &LowerOptions { disjunction_lowering: Some(l), ..LowerOptions::default() }).unwrap().form
}

fn relaxed(f: &StandardForm) -> StandardForm {
    let mut f = f.clone();
    for c in &mut f.columns {
        c.integer = false;
    }
    f
}

/// The optimum of a solve, `+inf` when infeasible.
fn value(rep: &SolveReport, what: &str) -> f64 {
    match rep.status {
        Status::Optimal => rep.objective.unwrap_or_else(|| panic!("{what}: optimal without objective")),
        Status::Infeasible => f64::INFINITY,
        other => panic!("{what}: {other}"),
    }
}

fn close(a: f64, b: f64) -> bool {
    (a.is_infinite() && a == b) || (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1.0)
}

fn run(kind: BackendKind) {
    let opts = SolveOptions { time_limit: Some(Duration::from_secs(10)), ..crate::solve_options() };
    let backend = kind.instance().unwrap();
    let (mut stronger, mut optimal, mut infeasible) = (0, 0, 0);
    for seed in 0..80 {
        let inst = random_instance(seed);
        let m = disjunctive_model(&inst);
        let (big_m, hull) = (form(&m, DisjunctionLowering::BigM), form(&m, DisjunctionLowering::Hull));
        let lp_big_m = value(&backend.solve(&relaxed(&big_m), &opts).unwrap(), "big-M LP");
        let lp_hull = value(&backend.solve(&relaxed(&hull), &opts).unwrap(), "hull LP");
        assert!(lp_hull >= lp_big_m - 1e-6, "{kind} seed {seed}: hull LP {lp_hull} < big-M LP {lp_big_m}");
        let mip_big_m = value(&backend.solve(&big_m, &opts).unwrap(), "big-M MILP");
        let mip_hull = value(&backend.solve(&hull, &opts).unwrap(), "hull MILP");
        assert!(close(mip_big_m, mip_hull), "{kind} seed {seed}: MILP big-M {mip_big_m} vs hull {mip_hull}");
        let enumerated = enumerated_optimum(&inst, kind, &opts).unwrap_or(f64::INFINITY);
        assert!(close(mip_hull, enumerated), "{kind} seed {seed}: MILP {mip_hull} vs enumeration {enumerated}");
        // the relaxations are relaxations
        assert!(lp_hull <= mip_hull + 1e-6, "{kind} seed {seed}: hull LP {lp_hull} above the optimum {mip_hull}");
        if lp_hull > lp_big_m + 1e-4 {
            stronger += 1;
        }
        if mip_hull.is_finite() {
            optimal += 1;
        } else {
            infeasible += 1;
        }
    }
    eprintln!("{kind}: hull LP strictly stronger on {stronger} of 80; {optimal} optimal, {infeasible} infeasible");
    // not vacuous: the hull is often strictly stronger, and both verdicts occur
    assert!(
        stronger >= 10 && optimal >= 30 && infeasible >= 1,
        "stronger {stronger}, optimal {optimal}, infeasible {infeasible}"
    );
}

#[test]
fn hull_lp_bounds_dominate_big_m_with_bnb() {
    run(BackendKind::Bnb);
}

#[cfg(feature = "highs")]
#[test]
fn hull_lp_bounds_dominate_big_m_with_highs() {
    run(BackendKind::Highs);
}
