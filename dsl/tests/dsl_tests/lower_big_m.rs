//! Big-M lowering of indicators: the derived M is the tightest valid one (the true range of the
//! expression over the box, found at a vertex), the lowered rows are equivalent to the indicator
//! for integral z, user overrides, and the errors for unbounded expressions.

use crate::common;

use mico_dsl::lower::big_m::Side;
use mico_dsl::standard_form::Source;
use mico_dsl::{lower, Indicator, LinExpr, LinearConstraint, LowerError, LowerOptions, Model, Var, VarSpec};
use proptest::prelude::*;

#[derive(Clone, Copy, Debug)]
enum Kind {
    Le,
    Ge,
    Eq,
    Range,
}

#[derive(Clone, Debug)]
struct Case {
    boxes: Vec<(f64, f64)>,
    coefs: Vec<f64>,
    /// Anchor point as fractions of each box.
    anchor: Vec<f64>,
    kind: Kind,
    slack: (f64, f64),
    active_when: bool,
    /// Override as a multiple of the true M (None: no override).
    override_factor: Option<f64>,
    /// Extra sample points, as fractions of each box.
    samples: Vec<Vec<f64>>,
}

fn case() -> impl Strategy<Value = Case> {
    (1usize..=4)
        .prop_flat_map(|n| {
            let bx = prop::collection::vec(
                (-10.0f64..10.0, prop_oneof![3 => 0.0f64..10.0, 1 => Just(0.0)]).prop_map(|(lo, w)| (lo, lo + w)),
                n,
            );
            let coefs = prop::collection::vec(prop_oneof![4 => -5.0f64..5.0, 1 => (-3i32..=3).prop_map(f64::from)], n);
            let anchor = prop::collection::vec(0.0f64..=1.0, n);
            let kind = prop_oneof![Just(Kind::Le), Just(Kind::Ge), Just(Kind::Eq), Just(Kind::Range)];
            let slack = (-3.0f64..3.0, 0.0f64..3.0);
            let over = prop_oneof![2 => Just(None), 1 => Just(Some(0.5)), 1 => Just(Some(2.0))];
            let samples = prop::collection::vec(prop::collection::vec(0.0f64..=1.0, n), 12);
            (bx, coefs, anchor, kind, slack, any::<bool>(), over, samples)
        })
        .prop_map(|(boxes, coefs, anchor, kind, slack, active_when, override_factor, samples)| Case {
            boxes,
            coefs,
            anchor,
            kind,
            slack,
            active_when,
            override_factor,
            samples,
        })
}

fn at(boxes: &[(f64, f64)], fr: &[f64]) -> Vec<f64> {
    boxes.iter().zip(fr).map(|(&(lo, hi), &t)| lo + t * (hi - lo)).collect()
}

/// All 2ⁿ vertices of the box.
fn vertices(boxes: &[(f64, f64)]) -> Vec<Vec<f64>> {
    (0..1usize << boxes.len())
        .map(|mask| boxes.iter().enumerate().map(|(i, &(lo, hi))| if mask >> i & 1 == 1 { hi } else { lo }).collect())
        .collect()
}

fn check_case(c: &Case) -> Result<(), TestCaseError> {
    let n = c.boxes.len();
    let mut m = Model::new("bigm");
    let xs: Vec<Var> = c
        .boxes
        .iter()
        .enumerate()
        .map(|(i, &(lo, hi))| m.add_var(VarSpec::continuous(lo, hi).named(format!("x{i}"))).unwrap())
        .collect();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    let expr: LinExpr = xs.iter().zip(&c.coefs).map(|(&x, &a)| a * x).sum();
    let x0 = at(&c.boxes, &c.anchor);
    let mut p0 = x0.clone();
    p0.push(0.0);
    let t = expr.eval(&p0);
    let (s1, s2) = c.slack;
    let con = match c.kind {
        Kind::Le => LinearConstraint::leq(expr.clone(), t + s1),
        Kind::Ge => LinearConstraint::geq(expr.clone(), t + s1),
        Kind::Eq => LinearConstraint::equals(expr.clone(), t),
        Kind::Range => LinearConstraint::range(t - s2, expr.clone(), t + s2),
    };
    // True extremes over the box: a linear function attains them at vertices.
    let verts = vertices(&c.boxes);
    let vals: Vec<f64> = verts.iter().map(|p| expr.eval(p)).collect();
    let vmax = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let vmin = vals.iter().copied().fold(f64::INFINITY, f64::min);
    let true_up = vmax - con.ub;
    let true_lo = con.lb - vmin;
    let scale = 1.0 + vmax.abs() + vmin.abs() + con.lb.abs().min(1e6) + con.ub.abs().min(1e6);
    let tol = 1e-9 * scale;

    let mut ind = Indicator::new(z, c.active_when, con.clone()).named("ind");
    if let Some(f) = c.override_factor {
        let up = (true_up * f).max(0.0);
        let lo = (true_lo * f).max(0.0);
        ind = ind.with_big_m_sides(con.lb.is_finite().then_some(lo), con.ub.is_finite().then_some(up), "test override");
    }
    m.add(ind).unwrap();
    let l = lower(&m, &LowerOptions::default()).unwrap();

    // Derived M equals the true range (so it is never below it), side by side.
    let sides = l.big_m.iter().map(|r| r.side).collect::<Vec<_>>();
    let expected_sides: Vec<Side> = [(Side::Upper, con.ub), (Side::Lower, con.lb)]
        .into_iter()
        .filter(|(_, b)| b.is_finite())
        .map(|(s, _)| s)
        .collect();
    prop_assert_eq!(sides, expected_sides);
    for r in &l.big_m {
        let truth = match r.side {
            Side::Upper => true_up,
            Side::Lower => true_lo,
        };
        prop_assert!(r.derived >= truth - tol, "derived M {} below true range {} ({:?})", r.derived, truth, r.side);
        prop_assert!(
            (r.derived - truth).abs() <= tol,
            "derived M {} is not the tightest {} ({:?})",
            r.derived,
            truth,
            r.side
        );
        match c.override_factor {
            Some(f) if f < 1.0 && truth > 0.0 => {
                prop_assert!((r.used - truth * f).abs() <= tol, "smaller override not kept: {r:?}");
                prop_assert_eq!(r.reason.as_deref(), Some("test override"));
            }
            _ => prop_assert!((r.used - r.derived).abs() <= tol, "used {} != derived {}", r.used, r.derived),
        }
    }
    let rows: Vec<_> = l.form.rows.iter().filter(|r| matches!(r.origin.source, Source::Indicator(_))).collect();
    prop_assert_eq!(rows.len(), l.big_m.iter().filter(|r| r.derived > 0.0).count(), "one row per side with M > 0");

    let small_override = matches!(c.override_factor, Some(f) if f < 1.0);
    let mut points: Vec<Vec<f64>> = verts.clone();
    points.push(x0);
    points.extend(c.samples.iter().map(|fr| at(&c.boxes, fr)));
    for p in &points {
        for zv in [0.0, 1.0] {
            let mut x = p.clone();
            x.push(zv);
            let active = (zv == 1.0) == c.active_when;
            let sem_viol = if active { con.violation(&x) } else { 0.0 };
            let row_viol = rows.iter().map(|r| r.violation(&x)).fold(0.0, f64::max);
            // indicator holds ⇒ rows hold (with an override smaller than the true M, only for
            // active z: inactive points may be cut off, which is what the user asserted)
            if sem_viol == 0.0 && (active || !small_override) {
                prop_assert!(
                    row_viol <= 4.0 * tol,
                    "point {x:?} satisfies the indicator but violates rows by {row_viol}"
                );
            }
            // rows hold with z integral ⇒ indicator holds
            if row_viol <= tol {
                prop_assert!(
                    sem_viol <= 4.0 * tol,
                    "point {x:?} satisfies the rows but violates the indicator by {sem_viol}"
                );
            }
        }
    }
    let _ = n;
    Ok(())
}

proptest! {
    #![proptest_config(common::config(1000, 0xB16_0001))]
    #[test]
    fn derived_m_is_the_true_range_and_rows_match_the_indicator(c in case()) {
        check_case(&c)?;
    }
}

#[test]
fn unbounded_upper_side_names_the_variable() {
    let mut m = Model::new("inf");
    let x = m.add_var(VarSpec::continuous(0.0, 1.0).named("x")).unwrap();
    let y = m.add_var(VarSpec::nonnegative().named("load")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(Indicator::new(z, true, LinearConstraint::leq(x + y, 1.0)).named("cap")).unwrap();
    let err = lower(&m, &LowerOptions::default()).unwrap_err();
    match &err {
        LowerError::UnboundedIndicator { indicator, var, side } => {
            assert_eq!((indicator.as_str(), var.as_str(), *side), ("cap", "load", "upper"));
        }
        e => panic!("unexpected error {e}"),
    }
    assert!(err.to_string().contains("`load`"), "{err}");
}

#[test]
fn unbounded_lower_side_names_the_variable() {
    // x − y ≥ 0 with y unbounded above: min(x − y) = −inf on the lower side.
    let mut m = Model::new("inf");
    let x = m.add_var(VarSpec::continuous(0.0, 1.0).named("x")).unwrap();
    let y = m.add_var(VarSpec::nonnegative().named("y")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(Indicator::new(z, false, LinearConstraint::geq(x - y, 0.0)).named("low")).unwrap();
    let err = lower(&m, &LowerOptions::default()).unwrap_err();
    assert!(
        matches!(&err, LowerError::UnboundedIndicator { var, side: "lower", .. } if var == "y"),
        "unexpected error {err}"
    );
}

#[test]
fn only_the_side_that_needs_the_bound_fails() {
    // y ≤ 1 needs max(y) = 5, finite; the infinite lower bound does not matter.
    let mut m = Model::new("half");
    let y = m.add_var(VarSpec::continuous(f64::NEG_INFINITY, 5.0).named("y")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(Indicator::new(z, true, LinearConstraint::leq(y, 1.0)).named("ok")).unwrap();
    let l = lower(&m, &LowerOptions::default()).unwrap();
    assert_eq!(l.big_m.len(), 1);
    assert_eq!(l.big_m[0].derived, 4.0);
    // …but an equality needs both sides.
    m.add(Indicator::new(z, true, LinearConstraint::equals(y, 1.0)).named("both")).unwrap();
    let err = lower(&m, &LowerOptions::default()).unwrap_err();
    assert!(
        matches!(&err, LowerError::UnboundedIndicator { indicator, var, side: "lower" } if indicator == "both" && var == "y"),
        "{err}"
    );
}

#[test]
fn an_override_is_the_documented_way_out_of_an_unbounded_expression() {
    // The error message says "bound the variable or give an explicit override": an override on
    // the unbounded side is used (and recorded), the derived M being infinite.
    let mut m = Model::new("inf");
    let y = m.add_var(VarSpec::nonnegative().named("y")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(Indicator::new(z, true, LinearConstraint::leq(y, 1.0)).with_big_m(7.0, "y <= 8 physically").named("cap"))
        .unwrap();
    let l = lower(&m, &LowerOptions::default()).unwrap();
    assert_eq!(l.big_m[0].derived, f64::INFINITY);
    assert_eq!(l.big_m[0].used, 7.0);
    assert_eq!(l.big_m[0].reason.as_deref(), Some("y <= 8 physically"));
    let row = &l.form.rows[0];
    assert_eq!((row.coeffs.clone(), row.ub), (vec![(0, 1.0), (1, 7.0)], 8.0));
    // An override on the other side does not help the unbounded one.
    let mut m2 = Model::new("inf2");
    let y = m2.add_var(VarSpec::nonnegative().named("y")).unwrap();
    let z = m2.add_var(VarSpec::binary().named("z")).unwrap();
    m2.add(
        Indicator::new(z, true, LinearConstraint::leq(y, 1.0))
            .with_big_m_sides(Some(1.0), None, "lower only")
            .named("cap"),
    )
    .unwrap();
    assert!(matches!(lower(&m2, &LowerOptions::default()), Err(LowerError::UnboundedIndicator { .. })));
}

#[test]
fn sides_with_nonpositive_m_give_no_row_but_a_record() {
    // x ∈ [0, 4]: z ⇒ x ≤ 6 has M = −2, z ⇒ x ≥ −1 has M = −1: both hold for every z.
    let mut m = Model::new("slack");
    let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(Indicator::new(z, true, LinearConstraint::range(-1.0, x, 6.0)).named("loose")).unwrap();
    let l = lower(&m, &LowerOptions::default()).unwrap();
    assert!(l.form.rows.is_empty());
    let ms: Vec<(Side, f64)> = l.big_m.iter().map(|r| (r.side, r.derived)).collect();
    assert_eq!(ms, vec![(Side::Upper, -2.0), (Side::Lower, -1.0)]);
}

#[test]
fn binary_fixed_by_propagation_still_lowers() {
    // z ≥ 1 is a row; propagation fixes z = 1. The indicator is then always active; its row
    // x + 3z ≤ 4 forces x ≤ 1.
    let mut m = Model::new("fixed");
    let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    m.add(LinearConstraint::geq(z, 1.0).named("on")).unwrap();
    m.add(Indicator::new(z, true, LinearConstraint::leq(x, 1.0)).named("ind")).unwrap();
    let l = lower(&m, &LowerOptions::default()).unwrap();
    assert_eq!((l.form.columns[1].lb, l.form.columns[1].ub), (1.0, 1.0));
    let r = l.form.rows.iter().find(|r| r.name == "ind_ub").unwrap();
    assert_eq!((r.coeffs.clone(), r.ub), (vec![(0, 1.0), (1, 3.0)], 4.0));
}
