//! `Model::check`: each kind of requirement detects its own violation, and only that kind moves.

use crate::common;

use mico_dsl::{
    lower, Bilinear, CheckReport, Group, Indicator, LinearConstraint, LowerOptions, Model, ModelError, VarSpec,
};
use proptest::prelude::*;

/// x, y ∈ [0, 1] continuous, n ∈ [0, 5] integer, z binary, u, v ∈ [0, 1], w free,
/// g1, g2, g3 binaries. Items: `lin: x + y ≤ 1`, `on: z ⇒ x ≤ 0.2`, `off: !z ⇒ y ≥ 0.5`,
/// `pick: exactly one of g1, g2`, `amo: at most one of g2, g3`, `prod: w = u·v` (one piece).
fn model() -> Model {
    let mut m = Model::new("check");
    let x = m.add_var(VarSpec::continuous(0.0, 1.0).named("x")).unwrap();
    let y = m.add_var(VarSpec::continuous(0.0, 1.0).named("y")).unwrap();
    let _n = m.add_var(VarSpec::integer(0.0, 5.0).named("n")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    let u = m.add_var(VarSpec::continuous(0.0, 1.0).named("u")).unwrap();
    let v = m.add_var(VarSpec::continuous(0.0, 1.0).named("v")).unwrap();
    let w = m.add_var(VarSpec::free().named("w")).unwrap();
    let g1 = m.add_var(VarSpec::binary().named("g1")).unwrap();
    let g2 = m.add_var(VarSpec::binary().named("g2")).unwrap();
    let g3 = m.add_var(VarSpec::binary().named("g3")).unwrap();
    m.add(LinearConstraint::leq(x + y, 1.0).named("lin")).unwrap();
    m.add(Indicator::new(z, true, LinearConstraint::leq(x, 0.2)).named("on")).unwrap();
    m.add(Indicator::new(z, false, LinearConstraint::geq(y, 0.5)).named("off")).unwrap();
    m.add(Group::exactly_one([g1, g2]).named("pick")).unwrap();
    m.add(Group::at_most_one([g2, g3]).named("amo")).unwrap();
    m.add(Bilinear::new(w, u, v).named("prod")).unwrap();
    m.minimize(x + 2.0 * y).unwrap();
    m
}

//               x    y    n    z    u    v    w    g1   g2   g3
const GOOD: [f64; 10] = [0.1, 0.6, 2.0, 1.0, 0.5, 0.5, 0.25, 1.0, 0.0, 0.0];

fn with(changes: &[(usize, f64)]) -> Vec<f64> {
    let mut p = GOOD.to_vec();
    for &(i, v) in changes {
        p[i] = v;
    }
    p
}

fn kinds(r: &CheckReport) -> [(&'static str, f64, Option<String>); 7] {
    [
        ("bounds", r.bounds.value, r.bounds.at.clone()),
        ("integrality", r.integrality.value, r.integrality.at.clone()),
        ("linear", r.linear.value, r.linear.at.clone()),
        ("indicators", r.indicators.value, r.indicators.at.clone()),
        ("groups", r.groups.value, r.groups.at.clone()),
        ("envelopes", r.envelopes.value, r.envelopes.at.clone()),
        ("bilinear", r.bilinear_exact.value, r.bilinear_exact.at.clone()),
    ]
}

/// Asserts that exactly the listed kinds are violated, with these values and places.
fn expect(p: &[f64], violated: &[(&str, f64, &str)]) {
    let r = model().check(p).unwrap();
    for (kind, value, at) in kinds(&r) {
        match violated.iter().find(|v| v.0 == kind) {
            Some(&(_, want, place)) => {
                assert!((value - want).abs() < 1e-12, "{kind}: {value} vs {want}\n{}", r.summary());
                assert_eq!(at.as_deref(), Some(place), "{kind}\n{}", r.summary());
            }
            None => assert_eq!(value, 0.0, "{kind} should hold\n{}", r.summary()),
        }
    }
}

#[test]
fn a_feasible_point_passes_every_kind() {
    expect(&GOOD, &[]);
    let r = model().check(&GOOD).unwrap();
    assert!(r.passes_exact(0.0));
    assert_eq!(r.objective, 0.1 + 1.2);
}

#[test]
fn bounds() {
    expect(&with(&[(0, -0.25)]), &[("bounds", 0.25, "x")]);
    expect(&with(&[(2, 7.0)]), &[("bounds", 2.0, "n")]);
}

#[test]
fn integrality() {
    expect(&with(&[(2, 2.25)]), &[("integrality", 0.25, "n")]);
    // a binary at 0.25 with nothing depending on it: only integrality
    expect(&with(&[(9, 0.25)]), &[("integrality", 0.25, "g3")]);
}

#[test]
fn linear() {
    // x + y = 0.1 + 1.0 → 0.1 over
    expect(&with(&[(1, 1.0)]), &[("linear", 0.1, "lin")]);
}

#[test]
fn indicator_only_when_active() {
    // z = 1: `on` active, x = 0.5 violates x ≤ 0.2 by 0.3
    expect(&with(&[(0, 0.5), (1, 0.5)]), &[("indicators", 0.3, "on")]);
    // z = 0: `on` inactive (x = 0.5 is fine), `off` active and y = 0.6 ≥ 0.5 holds
    expect(&with(&[(0, 0.4), (3, 0.0)]), &[]);
    // z = 0 and y = 0.25: `off` violated by 0.25
    expect(&with(&[(0, 0.4), (1, 0.25), (3, 0.0)]), &[("indicators", 0.25, "off")]);
    // fractional z rounds at 0.5: z = 0.75 activates `on`
    let p = with(&[(0, 0.5), (1, 0.5), (3, 0.75)]);
    expect(&p, &[("indicators", 0.3, "on"), ("integrality", 0.25, "z")]);
}

#[test]
fn groups() {
    // g1 = g2 = 1: `pick` sums to 2 (off by 1); `amo` holds
    expect(&with(&[(8, 1.0)]), &[("groups", 1.0, "pick")]);
    // none picked
    expect(&with(&[(7, 0.0)]), &[("groups", 1.0, "pick")]);
    // g2 = g3 = 1, g1 = 0: pick holds, amo over by 1
    expect(&with(&[(7, 0.0), (8, 1.0), (9, 1.0)]), &[("groups", 1.0, "amo")]);
}

#[test]
fn envelope_versus_exact_bilinear_residual() {
    // (0.5, 0.5, 0): inside the plain McCormick envelope of [0, 1]², 0.25 from u·v
    expect(&with(&[(6, 0.0)]), &[("bilinear", 0.25, "prod")]);
    // (0.5, 0.5, 1): above both over-estimators (0.5): envelope violated by 0.5, exact by 0.75
    expect(&with(&[(6, 1.0)]), &[("envelopes", 0.5, "prod"), ("bilinear", 0.75, "prod")]);
    // with two pieces, u = 0.5 is a breakpoint where the envelope is exact: w = 0 violates the
    // cell cut w ≥ vU·u + uU·v − uU·vU = 0.5 + 0.25 − 0.5 by 0.25
    let mut m = model();
    m.set_partition(mico_dsl::BilinearId(0), mico_dsl::Partition::Uniform(2)).unwrap();
    let r = m.check(&with(&[(6, 0.0)])).unwrap();
    assert!((r.envelopes.value - 0.25).abs() < 1e-12, "{}", r.summary());
    assert!(r.passes_relaxed(0.3) && !r.passes_relaxed(0.2));
}

#[test]
fn worst_relaxed_ignores_the_exact_residual() {
    let r = model().check(&with(&[(6, 0.0)])).unwrap();
    assert_eq!(r.worst_relaxed(), 0.0);
    assert!(r.passes_relaxed(1e-12) && !r.passes_exact(1e-12));
}

#[test]
fn wrong_length_is_an_error() {
    assert!(matches!(model().check(&[0.0; 3]), Err(ModelError::WrongValueCount { expected: 10, got: 3 })));
}

#[test]
fn nan_is_a_bounds_violation() {
    let r = model().check(&with(&[(0, f64::NAN)])).unwrap();
    assert_eq!(r.bounds.value, f64::INFINITY);
    assert_eq!(r.bounds.at.as_deref(), Some("x"));
}

#[test]
fn check_with_lowering_envelopes_uses_propagated_bounds() {
    // u ∈ [0, 4] in the model, propagated to [0, 1] by `cap`. At (u, v, w) = (1, 0.5, 0.9):
    // - lowering's envelope over [0, 1]²: w ≤ vL·u + uU·v − uU·vL = 0.5 is violated by 0.4;
    // - the model's envelope over [0, 4] × [0, 1]: w ≥ 0, w ≥ u + 4v − 4 = −1, w ≤ 4v = 2,
    //   w ≤ u = 1 all hold.
    let mut m = Model::new("env");
    let u = m.add_var(VarSpec::continuous(0.0, 4.0).named("u")).unwrap();
    let v = m.add_var(VarSpec::continuous(0.0, 1.0).named("v")).unwrap();
    let w = m.add_var(VarSpec::free().named("w")).unwrap();
    m.add(LinearConstraint::leq(u, 1.0).named("cap")).unwrap();
    m.add(Bilinear::new(w, u, v).named("prod")).unwrap();
    let l = lower(&m, &LowerOptions::default()).unwrap();
    let q = [1.0, 0.5, 0.9];
    assert_eq!(m.check(&q).unwrap().envelopes.value, 0.0);
    let t = m.check_with_envelopes(&q, Some(&l.form.envelopes())).unwrap().envelopes.value;
    assert!((t - 0.4).abs() < 1e-9, "{t}");
}

proptest! {
    #![proptest_config(common::config(200, 0xc4ec_0001))]
    /// A random box point with w = u·v and a consistent choice of z, groups: everything holds
    /// except what the point was made to violate.
    #[test]
    fn random_feasible_points_pass(x in 0.0f64..0.2, y in 0.5f64..0.8, u in 0.0f64..1.0, v in 0.0f64..1.0, n in 0i32..=5, z in any::<bool>()) {
        let p = [x, y, f64::from(n), f64::from(u8::from(z)), u, v, u * v, 1.0, 0.0, 0.0];
        let r = model().check(&p).unwrap();
        prop_assert!(r.passes_exact(1e-12), "{}", r.summary());
    }
}
