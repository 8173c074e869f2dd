//! On/off squares (`QuadExpr::add_square_on`): lowering keeps the switch on the square when
//! propagation proves the expression vanishes with it, rejects the claim when it does not
//! (naming the binary and the interval), and the model rejects a switch that is not binary.

use mico_dsl::{lower, LinearConstraint, LowerError, LowerOptions, Model, ModelError, QuadExpr, VarSpec};

/// `min (3f)² [on/off with z] + g²` with `0 ≤ f ≤ h ≤ 2`, and `h ≤ 2z` when `tie` is set (then
/// `z = 0` forces `h` and so `f` to 0, two rows away).
fn model(tie: bool) -> (Model, mico_dsl::Var) {
    let mut m = Model::new("on_off");
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    let f = m.add_var(VarSpec::continuous(0.0, 2.0).named("f")).unwrap();
    let g = m.add_var(VarSpec::continuous(-1.0, 1.0).named("g")).unwrap();
    let h = m.add_var(VarSpec::continuous(0.0, 2.0).named("h")).unwrap();
    m.add(LinearConstraint::leq(f - h, 0.0)).unwrap();
    if tie {
        m.add(LinearConstraint::leq(h - 2.0 * z, 0.0)).unwrap();
    }
    let mut cost = QuadExpr::new();
    cost.add_square_on(1.0, 3.0 * f + 0.0, z);
    cost.add_square(1.0, g.into());
    m.minimize(cost).unwrap();
    (m, z)
}

#[test]
fn a_proved_claim_keeps_the_switch_through_a_chain_of_rows() {
    let (m, z) = model(true);
    let form = lower(&m, &LowerOptions::default()).unwrap().form;
    let terms = &form.objective.squares.terms;
    assert_eq!(terms.len(), 2);
    assert_eq!(terms[0].on, Some(z.index()));
    assert_eq!(terms[1].on, None);
    // the value is the plain square's
    assert_eq!(form.objective.value(&[1.0, 0.5, 0.25, 1.0]), 2.25 + 0.0625);
    // even without propagation for the columns, the claim is checked with it
    let plain = lower(&m, &LowerOptions::plain()).unwrap().form;
    assert_eq!(plain.objective.squares.terms[0].on, Some(z.index()));
}

#[test]
fn an_unproved_claim_is_an_error_naming_the_switch_and_the_interval() {
    let (m, _) = model(false);
    let err = lower(&m, &LowerOptions::default()).unwrap_err();
    match &err {
        LowerError::OnOffSquare { square, on, lo, hi, widest } => {
            assert_eq!(*square, 0);
            assert_eq!(on, "z");
            assert_eq!((*lo, *hi), (0.0, 6.0));
            assert!(widest.contains("`f` in [0, 2]"), "{widest}");
        }
        other => panic!("expected OnOffSquare, got {other:?}"),
    }
    let msg = err.to_string();
    assert!(msg.contains("`z` = 0") && msg.contains("[0, 6]"), "{msg}");
}

#[test]
fn an_offset_that_survives_the_switch_is_rejected() {
    // (f + 1)² does not vanish at f = 0
    let mut m = Model::new("offset");
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    let f = m.add_var(VarSpec::continuous(0.0, 2.0).named("f")).unwrap();
    m.add(LinearConstraint::leq(f - 2.0 * z, 0.0)).unwrap();
    let mut cost = QuadExpr::new();
    cost.add_square_on(1.0, f + 1.0, z);
    m.minimize(cost).unwrap();
    assert!(matches!(lower(&m, &LowerOptions::default()), Err(LowerError::OnOffSquare { .. })));
}

#[test]
fn a_switch_that_cannot_be_zero_proves_nothing_is_needed() {
    // z ≥ 1 by a row: z = 0 is infeasible, so the claim holds vacuously
    let mut m = Model::new("always_on");
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    let f = m.add_var(VarSpec::continuous(0.0, 2.0).named("f")).unwrap();
    m.add(LinearConstraint::geq(1.0 * z, 1.0)).unwrap();
    let mut cost = QuadExpr::new();
    cost.add_square_on(1.0, f.into(), z);
    m.minimize(cost).unwrap();
    assert!(lower(&m, &LowerOptions::default()).is_ok());
}

#[test]
fn a_continuous_switch_is_rejected_by_the_model() {
    let mut m = Model::new("not_binary");
    let z = m.add_var(VarSpec::continuous(0.0, 1.0).named("z")).unwrap();
    let f = m.add_var(VarSpec::continuous(0.0, 2.0).named("f")).unwrap();
    let mut cost = QuadExpr::new();
    cost.add_square_on(1.0, f.into(), z);
    match m.minimize(cost) {
        Err(ModelError::NotBinary { var, .. }) => assert_eq!(var, "z"),
        other => panic!("expected NotBinary, got {other:?}"),
    }
}

#[test]
fn a_claim_is_checked_from_the_fixed_point_of_every_row_even_without_propagation() {
    // x ≤ 10z, x − c + z ≥ 0, c ≥ d = 0 with c ∈ [−10, 0]: c = 0 only once the third row is
    // seen, and then z = 0 gives x = 0. Under `plain()` the columns keep the model's bounds, so
    // the check must reach that fixed point itself, not only the rows the switch touches.
    let mut m = Model::new("fixed_point");
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    let x = m.add_var(VarSpec::continuous(-10.0, 10.0).named("x")).unwrap();
    let c = m.add_var(VarSpec::continuous(-10.0, 0.0).named("c")).unwrap();
    let d = m.add_var(VarSpec::continuous(0.0, 0.0).named("d")).unwrap();
    m.add(LinearConstraint::leq(x - 10.0 * z, 0.0)).unwrap();
    m.add(LinearConstraint::geq(x - c + z, 0.0)).unwrap();
    m.add(LinearConstraint::geq(c - d, 0.0)).unwrap();
    let mut cost = QuadExpr::new();
    cost.add_square_on(1.0, x.into(), z);
    m.minimize(cost).unwrap();
    for opts in [LowerOptions::default(), LowerOptions::plain()] {
        let form = lower(&m, &opts).unwrap().form;
        assert_eq!(form.objective.squares.terms[0].on, Some(z.index()));
    }
}

#[test]
fn a_switch_whose_zero_is_infeasible_does_not_weaken_the_next_check() {
    // z1 = 0 is infeasible (cap), and its propagation stops with rows still waiting; z2 = 0
    // forces y = 0 and then u = 0 through `link`, which must still be visited.
    let mut m = Model::new("order");
    let z1 = m.add_var(VarSpec::binary().named("z1")).unwrap();
    let z2 = m.add_var(VarSpec::binary().named("z2")).unwrap();
    let d = m.add_var(VarSpec::continuous(0.0, 0.0).named("d")).unwrap();
    let y = m.add_var(VarSpec::continuous(0.0, 10.0).named("y")).unwrap();
    let u = m.add_var(VarSpec::continuous(0.0, 10.0).named("u")).unwrap();
    let w = m.add_var(VarSpec::continuous(0.0, 10.0).named("w")).unwrap();
    m.add(LinearConstraint::geq(z1 + d, 1.0).named("cap")).unwrap();
    m.add(LinearConstraint::leq(u - y + 1.0 * z1, 1.0).named("link")).unwrap();
    m.add(LinearConstraint::leq(y - 10.0 * z2, 0.0).named("rz2")).unwrap();
    let mut cost = QuadExpr::new();
    cost.add_square_on(1.0, w.into(), z1);
    cost.add_square_on(1.0, u.into(), z2);
    m.minimize(cost).unwrap();
    for opts in [LowerOptions::default(), LowerOptions::plain()] {
        let form = lower(&m, &opts).unwrap().form;
        let on: Vec<_> = form.objective.squares.terms.iter().map(|t| t.on).collect();
        assert_eq!(on, vec![Some(z1.index()), Some(z2.index())]);
    }
}
