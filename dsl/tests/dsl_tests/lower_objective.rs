//! Objective lowering: the minimisation form (constant, linear, ½xᵀHx) evaluates to the model's
//! objective (negated for maximisation), the square decomposition is the same function, and
//! non-convex objectives are rejected naming the term.

use crate::common;

use mico_dsl::lower::objective::lower_objective;
use mico_dsl::standard_form::QuadObjective;
use mico_dsl::{lower, LinExpr, LowerOptions, Model, ModelError, QuadExpr, Sense, Var, VarSpec};
use proptest::prelude::*;

#[derive(Clone, Debug)]
struct Quad {
    n: usize,
    /// (weight, coefficients per variable, constant)
    squares: Vec<(f64, Vec<f64>, f64)>,
    /// (i, j, c), i and j taken modulo n
    products: Vec<(usize, usize, f64)>,
    /// Gram factors B: adds Σ_k (b_kᵀx)² written as raw products (PSD, not as squares).
    gram: Vec<Vec<f64>>,
    linear: Vec<f64>,
    constant: f64,
    points: Vec<Vec<f64>>,
}

fn coef() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 3 => -3.0f64..3.0]
}

fn quad() -> impl Strategy<Value = Quad> {
    (1usize..=4).prop_flat_map(|n| {
        (
            Just(n),
            prop::collection::vec((-2.0f64..2.0, prop::collection::vec(coef(), n), -2.0f64..2.0), 0..4),
            prop::collection::vec((0..n, 0..n, -2.0f64..2.0), 0..4),
            prop::collection::vec(prop::collection::vec(coef(), n), 0..3),
            prop::collection::vec(coef(), n),
            -5.0f64..5.0,
            prop::collection::vec(prop::collection::vec(-4.0f64..4.0, n), 8),
        )
            .prop_map(|(n, squares, products, gram, linear, constant, points)| Quad {
                n,
                squares,
                products,
                gram,
                linear,
                constant,
                points,
            })
    })
}

fn vars(n: usize) -> Vec<Var> {
    (0..n).map(Var::from_index).collect()
}

/// The expression; `convex` keeps only non-negative square weights and drops raw products
/// (the Gram part is PSD either way).
fn expr(q: &Quad, convex: bool) -> QuadExpr {
    let xs = vars(q.n);
    let lin = |c: &[f64], k: f64| -> LinExpr { xs.iter().zip(c).map(|(&x, &a)| a * x).sum::<LinExpr>() + k };
    let mut e = QuadExpr::from(lin(&q.linear, q.constant));
    for (w, c, k) in &q.squares {
        let w = if convex { w.abs() } else { *w };
        e.add_square(w, lin(c, *k));
    }
    if !convex {
        for &(i, j, c) in &q.products {
            e.products.push((xs[i], xs[j], c));
        }
    }
    for b in &q.gram {
        for i in 0..q.n {
            for j in 0..q.n {
                if b[i] * b[j] != 0.0 {
                    e.products.push((xs[i], xs[j], b[i] * b[j]));
                }
            }
        }
    }
    e
}

fn decomposition_value(o: &QuadObjective, x: &[f64]) -> f64 {
    let s = &o.squares;
    s.constant
        + s.linear.iter().zip(x).map(|(a, v)| a * v).sum::<f64>()
        + s.terms.iter().map(|t| t.weight * t.inner(x).powi(2)).sum::<f64>()
}

fn scale_of(e: &QuadExpr, x: &[f64]) -> f64 {
    let mag = 1.0 + x.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let coef: f64 = e
        .squares
        .iter()
        .map(|s| s.weight.abs() * (1.0 + s.expr.terms.iter().map(|t| t.1.abs()).sum::<f64>()).powi(2))
        .sum::<f64>()
        + e.products.iter().map(|p| p.2.abs()).sum::<f64>()
        + e.linear.terms.iter().map(|t| t.1.abs()).sum::<f64>()
        + e.linear.constant.abs();
    (1.0 + coef) * mag * mag
}

proptest! {
    #![proptest_config(common::config(500, 0x0b1e_0001))]

    /// Any quadratic (convex or not): value of the lowered form = ±(model expression).
    #[test]
    fn lowered_value_equals_the_expression(q in quad(), maximise in any::<bool>()) {
        let e = expr(&q, false);
        let (sense, sign) = if maximise { (Sense::Maximize, -1.0) } else { (Sense::Minimize, 1.0) };
        let o = lower_objective(sense, &e, q.n);
        prop_assert_eq!(o.linear.len(), q.n);
        let mut last = None;
        for &(i, j, _) in &o.hessian {
            prop_assert!(i <= j && j < q.n, "entry ({i}, {j}) not upper triangular");
            prop_assert!(last < Some((i, j)), "entries not sorted and unique");
            last = Some((i, j));
        }
        for x in &q.points {
            let want = sign * e.eval(x);
            let got = o.value(x);
            prop_assert!((got - want).abs() <= 1e-9 * scale_of(&e, x), "value {got} vs {want} at {x:?}");
        }
    }

    /// Convex (minimise) or concave (maximise): the model accepts it, lowering gives the same
    /// objective as the pass alone, and the square decomposition is the same function with
    /// positive weights (the model's own squares when there are no raw products).
    #[test]
    fn square_decomposition_is_the_same_function(q in quad(), maximise in any::<bool>()) {
        let convex = expr(&q, true);
        let mut m = Model::new("obj");
        for i in 0..q.n {
            m.add_var(VarSpec::continuous(-10.0, 10.0).named(format!("x{i}"))).unwrap();
        }
        let e = if maximise { -convex.clone() } else { convex.clone() };
        if maximise {
            m.maximize(e.clone()).map_err(|err| TestCaseError::fail(format!("concave rejected: {err}")))?;
        } else {
            m.minimize(e.clone()).map_err(|err| TestCaseError::fail(format!("convex rejected: {err}")))?;
        }
        let l = lower(&m, &LowerOptions::default()).unwrap();
        let o = &l.form.objective;
        let sense = if maximise { Sense::Maximize } else { Sense::Minimize };
        prop_assert_eq!(o, &lower_objective(sense, &e, q.n));
        prop_assert_eq!(l.form.sense, sense);
        prop_assert_eq!(o.squares.from_model, convex.products.is_empty());
        for t in &o.squares.terms {
            prop_assert!(t.weight > 0.0, "square weight {}", t.weight);
        }
        for x in &q.points {
            let g = o.value(x);
            let d = decomposition_value(o, x);
            let tol = 1e-8 * scale_of(&convex, x);
            prop_assert!((g - d).abs() <= tol, "decomposition {d} vs value {g} at {x:?}");
            let user = if maximise { e.eval(x) } else { convex.eval(x) };
            prop_assert!((l.form.user_objective(g) - user).abs() <= tol);
            // ½xᵀHx ≥ 0 (PSD) in minimisation form
            let quad: f64 = o.hessian.iter().map(|&(i, j, h)| if i == j { 0.5 * h * x[i] * x[i] } else { h * x[i] * x[j] }).sum();
            prop_assert!(quad >= -tol, "negative curvature {quad} at {x:?}");
        }
    }
}

fn two_vars() -> (Model, Var, Var) {
    let mut m = Model::new("nc");
    let x = m.add_var(VarSpec::continuous(-1.0, 1.0).named("speed")).unwrap();
    let y = m.add_var(VarSpec::continuous(-1.0, 1.0).named("angle")).unwrap();
    (m, x, y)
}

fn not_convex(r: Result<(), ModelError>) -> (&'static str, String) {
    match r {
        Err(ModelError::NotConvex { expected, term, .. }) => (expected, term),
        other => panic!("expected NotConvex, got {other:?}"),
    }
}

#[test]
fn negative_square_is_named() {
    let (mut m, x, y) = two_vars();
    let (expected, term) = not_convex(m.minimize(x * x + -3.0 * (y - 1.0).square()));
    assert_eq!(expected, "convex");
    assert!(term.contains("angle") && term.contains("-3"), "{term}");
}

#[test]
fn indefinite_product_is_named() {
    let (mut m, x, y) = two_vars();
    let (_, term) = not_convex(m.minimize(x * y + 0.1 * (x * x)));
    assert!(term.contains("speed") && term.contains("angle"), "{term}");
}

#[test]
fn maximising_a_convex_square_is_rejected_as_not_concave() {
    let (mut m, x, _) = two_vars();
    let (expected, term) = not_convex(m.maximize((x - 0.5).square()));
    assert_eq!(expected, "concave");
    assert!(term.contains("speed"), "{term}");
    let err = m.maximize((x - 0.5).square()).unwrap_err().to_string();
    assert!(err.contains("concave") && err.contains("speed"), "{err}");
}

#[test]
fn rejected_objective_leaves_the_old_one() {
    let (mut m, x, y) = two_vars();
    m.minimize(x + y).unwrap();
    assert!(m.minimize(x * y).is_err());
    assert_eq!(m.objective().expr, QuadExpr::from(x + y));
}
