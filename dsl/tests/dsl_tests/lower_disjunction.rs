//! Disjunctions: the two lowerings against each other and against the definition, the exact
//! rows of the hull form, and the error paths.

use crate::common::{assert_dump, config, form_violation};
use mico_dsl::lower::propagate::propagate;
use mico_dsl::lower::PropagationOptions;
use mico_dsl::standard_form::{ColumnOrigin, StandardForm};
use mico_dsl::{
    lower, Disjunction, DisjunctionLowering, GroupKind, LinearConstraint, LowerError, LowerOptions, Model, ModelError,
    Var, VarSpec,
};
use proptest::prelude::*;

// ---- the property: same integer-feasible points ------------------------------------------

/// One random arm row: integer coefficients per shared variable (and on the arm's local
/// variable), a sense and integer sides.
#[derive(Clone, Debug)]
struct RowSpec {
    coeffs: Vec<i32>,
    local_coeff: i32,
    sense: u8,
    rhs: i32,
    width: i32,
}

/// One arm: its rows, and optionally a local variable's box.
type ArmSpec = (Vec<RowSpec>, Option<(i32, i32)>);

#[derive(Clone, Debug)]
struct Instance {
    boxes: Vec<(i32, i32)>,
    at_most_one: bool,
    arms: Vec<ArmSpec>,
}

fn row_spec(n: usize) -> impl Strategy<Value = RowSpec> {
    (prop::collection::vec(-2i32..=2, n), -1i32..=1, 0u8..4, -6i32..=6, 0i32..=3)
        .prop_map(|(coeffs, local_coeff, sense, rhs, width)| RowSpec { coeffs, local_coeff, sense, rhs, width })
}

fn instance() -> impl Strategy<Value = Instance> {
    (1usize..=3).prop_flat_map(|n| {
        let boxes = prop::collection::vec((-4i32..=2, 0i32..=5).prop_map(|(lb, w)| (lb, lb + w)), n);
        let arm = (
            prop::collection::vec(row_spec(n), 1..=3),
            prop::option::weighted(0.3, (-2i32..=1, 0i32..=3).prop_map(|(lb, w)| (lb, lb + w))),
        );
        (boxes, any::<bool>(), prop::collection::vec(arm, 2..=3)).prop_map(|(boxes, at_most_one, arms)| Instance {
            boxes,
            at_most_one,
            arms,
        })
    })
}

struct Built {
    model: Model,
    xs: Vec<Var>,
    zs: Vec<Var>,
    locals: Vec<Option<Var>>,
}

fn build(inst: &Instance) -> Built {
    let mut m = Model::new("prop");
    let xs: Vec<Var> = inst
        .boxes
        .iter()
        .enumerate()
        .map(|(i, &(lb, ub))| m.add_var(VarSpec::continuous(lb as f64, ub as f64).named(format!("x{i}"))).unwrap())
        .collect();
    let zs: Vec<Var> =
        (0..inst.arms.len()).map(|k| m.add_var(VarSpec::binary().named(format!("z{k}"))).unwrap()).collect();
    let locals: Vec<Option<Var>> = inst
        .arms
        .iter()
        .enumerate()
        .map(|(k, (_, l))| {
            l.map(|(lb, ub)| m.add_var(VarSpec::continuous(lb as f64, ub as f64).named(format!("v{k}"))).unwrap())
        })
        .collect();
    let mut d = if inst.at_most_one { Disjunction::at_most_one() } else { Disjunction::exactly_one() };
    for (k, (rows, _)) in inst.arms.iter().enumerate() {
        let cons: Vec<LinearConstraint> = rows
            .iter()
            .map(|r| {
                let mut e = mico_dsl::LinExpr::new();
                for (i, &a) in r.coeffs.iter().enumerate() {
                    e += a as f64 * xs[i];
                }
                if let Some(v) = locals[k] {
                    e += r.local_coeff as f64 * v;
                }
                let b = r.rhs as f64;
                match r.sense {
                    0 => LinearConstraint::leq(e, b),
                    1 => LinearConstraint::geq(e, b),
                    2 => LinearConstraint::equals(e, b),
                    _ => LinearConstraint::range(b, e, b + r.width as f64),
                }
            })
            .collect();
        d = d.arm_with_local(zs[k], cons, locals[k]);
    }
    m.add(d.named("d")).unwrap();
    Built { model: m, xs, zs, locals }
}

/// The definition, written independently of the library: the binaries obey the kind, every
/// active arm's rows hold at the point, every inactive arm's local variable is 0.
fn holds_by_definition(inst: &Instance, x: &[f64], z: &[bool], local: &[f64]) -> bool {
    let active = z.iter().filter(|&&b| b).count();
    if active > 1 || (!inst.at_most_one && active == 0) {
        return false;
    }
    inst.arms.iter().enumerate().all(|(k, (rows, l))| {
        if let Some((lb, ub)) = l {
            if local[k] < *lb as f64 || local[k] > *ub as f64 {
                return false; // outside its box
            }
        }
        if !z[k] {
            return l.is_none() || local[k] == 0.0;
        }
        rows.iter().all(|r| {
            let mut a: f64 = r.coeffs.iter().zip(x).map(|(&c, &v)| c as f64 * v).sum();
            if l.is_some() {
                a += r.local_coeff as f64 * local[k];
            }
            let b = r.rhs as f64;
            let tol = 1e-9;
            match r.sense {
                0 => a <= b + tol,
                1 => a >= b - tol,
                2 => (a - b).abs() <= tol,
                _ => a >= b - tol && a <= b + r.width as f64 + tol,
            }
        })
    })
}

/// The full column vector of a lowering at model values: hull copies of the first active arm
/// equal the variable, the free copy equals it when no arm is active, every other copy is 0.
fn full_vector(form: &StandardForm, model_values: &[f64], z: &[bool]) -> Vec<f64> {
    let mut x = model_values.to_vec();
    x.resize(form.num_cols(), 0.0);
    let first = z.iter().position(|&b| b);
    for (j, c) in form.columns.iter().enumerate() {
        if let ColumnOrigin::DisjunctionCopy { arm, of, .. } = c.origin {
            x[j] = if arm == first { model_values[of.index()] } else { 0.0 };
        }
    }
    x
}

fn lowered(m: &Model, l: DisjunctionLowering) -> StandardForm {
    lower(m, &LowerOptions { disjunction_lowering: Some(l), ..LowerOptions::default() }).unwrap().form
}

proptest! {
    #![proptest_config(config(600, 0xd15_0001))]
    #[test]
    fn big_m_and_hull_have_the_same_integer_feasible_points(
        inst in instance(),
        points in prop::collection::vec((prop::collection::vec(0u8..=8, 3), prop::collection::vec(any::<bool>(), 3), prop::collection::vec(0u8..=6, 3)), 12),
    ) {
        let b = build(&inst);
        let big_m = lowered(&b.model, DisjunctionLowering::BigM);
        let hull = lowered(&b.model, DisjunctionLowering::Hull);
        prop_assert!(hull.num_cols() > big_m.num_cols());
        let (mut feasible, mut infeasible) = (0, 0);
        for (grid, zbits, lgrid) in &points {
            // points on a grid of the box: quarters of the range
            let x: Vec<f64> = inst.boxes.iter().zip(grid).map(|(&(lb, ub), &g)| lb as f64 + (ub - lb) as f64 * (g as f64 / 8.0)).collect();
            let z: Vec<bool> = zbits[..inst.arms.len()].to_vec();
            let local: Vec<f64> = inst.arms.iter().zip(lgrid).map(|((_, l), &g)| match l {
                // half the time exactly 0 (an inactive arm needs it)
                Some((lb, ub)) if g >= 3 => *lb as f64 + (ub - lb) as f64 * ((g - 3) as f64 / 3.0),
                Some((lb, ub)) => 0f64.clamp(*lb as f64, *ub as f64),
                None => 0.0,
            }).collect();
            let mut values = vec![0.0; b.model.num_vars()];
            for (i, v) in b.xs.iter().enumerate() { values[v.index()] = x[i]; }
            for (k, v) in b.zs.iter().enumerate() { values[v.index()] = if z[k] { 1.0 } else { 0.0 }; }
            for (k, v) in b.locals.iter().enumerate() { if let Some(v) = v { values[v.index()] = local[k]; } }
            let tol = 1e-7;
            let in_big_m = form_violation(&big_m, &values) <= tol;
            let in_hull = form_violation(&hull, &full_vector(&hull, &values, &z)) <= tol;
            let by_def = holds_by_definition(&inst, &x, &z, &local);
            prop_assert_eq!(in_big_m, by_def, "big-M vs definition at x={:?} z={:?} local={:?}", x, z, local);
            prop_assert_eq!(in_hull, by_def, "hull vs definition at x={:?} z={:?} local={:?}", x, z, local);
            // the model's own check agrees too
            let report = b.model.check(&values).unwrap();
            prop_assert_eq!(report.disjunctions.value <= tol, by_def);
            if by_def { feasible += 1 } else { infeasible += 1 }
            // With z integral the hull's copies are determined (so checking one completion is
            // checking them all): fixing the binaries, the rows alone pin every copy of an
            // inactive arm (and the free copy once an arm is active) to 0.
            let active = z.iter().filter(|&&b| b).count();
            if active <= 1 && (inst.at_most_one || active == 1) {
                let mut cols = hull.columns.clone();
                for (k, v) in b.zs.iter().enumerate() {
                    let val = if z[k] { 1.0 } else { 0.0 };
                    cols[v.index()].lb = val;
                    cols[v.index()].ub = val;
                }
                let first = z.iter().position(|&b| b);
                if propagate(&mut cols, &hull.rows, &PropagationOptions::default()).is_ok() {
                    for c in &cols {
                        if let ColumnOrigin::DisjunctionCopy { arm, .. } = c.origin {
                            if arm != first {
                                prop_assert!(c.lb.abs() <= 1e-9 && c.ub.abs() <= 1e-9, "{} in [{}, {}]", c.name, c.lb, c.ub);
                            }
                        }
                    }
                }
            }
        }
        let _ = (feasible, infeasible);
    }
}

/// The property above is not vacuous: over its instances, both verdicts occur often.
#[test]
fn the_property_sees_both_verdicts() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::new(config(1, 0xd15_0002));
    let (mut yes, mut no) = (0, 0);
    for _ in 0..200 {
        let inst = instance().new_tree(&mut runner).unwrap().current();
        let b = build(&inst);
        let hull = lowered(&b.model, DisjunctionLowering::Hull);
        for k in 0..inst.arms.len() {
            for g in 0..=8 {
                let x: Vec<f64> =
                    inst.boxes.iter().map(|&(lb, ub)| lb as f64 + (ub - lb) as f64 * (g as f64 / 8.0)).collect();
                let z: Vec<bool> = (0..inst.arms.len()).map(|j| j == k).collect();
                let local = vec![0.0; inst.arms.len()];
                let mut values = vec![0.0; b.model.num_vars()];
                for (i, v) in b.xs.iter().enumerate() {
                    values[v.index()] = x[i];
                }
                values[b.zs[k].index()] = 1.0;
                let ok = form_violation(&hull, &full_vector(&hull, &values, &z)) <= 1e-7;
                assert_eq!(ok, holds_by_definition(&inst, &x, &z, &local));
                if ok {
                    yes += 1
                } else {
                    no += 1
                }
            }
        }
    }
    assert!(yes > 200 && no > 200, "feasible {yes}, infeasible {no}");
}

// ---- the exact rows ------------------------------------------------------------------------

#[test]
fn hull_rows_of_an_at_most_one_disjunction() {
    let mut m = Model::new("t");
    let x = m.add_var(VarSpec::continuous(-1.0, 4.0).named("x")).unwrap();
    let s = m.add_var(VarSpec::continuous(0.0, 1.0).named("s")).unwrap();
    let z0 = m.add_var(VarSpec::binary().named("z0")).unwrap();
    let z1 = m.add_var(VarSpec::binary().named("z1")).unwrap();
    // z0 ⇒ x = 1 + 2 s (s local to arm 0);  z1 ⇒ x ≤ 0
    m.add(
        Disjunction::at_most_one()
            .arm_with_local(z0, [LinearConstraint::equals(x - 2.0 * s, 1.0).named("on")], [s])
            .arm(z1, [LinearConstraint::leq(x, 0.0).named("left")])
            .lowering(DisjunctionLowering::Hull)
            .named("d"),
    )
    .unwrap();
    let l = lower(&m, &LowerOptions::plain()).unwrap();
    assert_dump(
        &l.form,
        r#"
        columns:
          x in [-1, 4]
          s in [0, 1]
          z0 in [0, 1] integer
          z1 in [0, 1] integer
          d_a0_x in [-1, 4]
          d_a1_x in [-1, 4]
          d_free_x in [-1, 4]
        rows:
          d_one: 1 z0 + 1 z1 <= 1
          d_a0_lo_x: 1 z0 + 1 d_a0_x >= 0
          d_a0_hi_x: -4 z0 + 1 d_a0_x <= 0
          d_a1_lo_x: 1 z1 + 1 d_a1_x >= 0
          d_a1_hi_x: -4 z1 + 1 d_a1_x <= 0
          d_free_lo_x: -1 z0 - 1 z1 + 1 d_free_x >= -1
          d_free_hi_x: 4 z0 + 4 z1 + 1 d_free_x <= 4
          d_sum_x: 1 x - 1 d_a0_x - 1 d_a1_x - 1 d_free_x == 0
          on_h: -2 s - 1 z0 + 1 d_a0_x == 0
          left_hub: 1 d_a1_x <= 0
          d_a0_local_s_ub: 1 s - 1 z0 <= 0
        sos1:
          at-most-one {z0, z1} from Disjunction(DisjunctionId(0))
        objective: minimize (model sense Minimize)
          constant: 0
          linear: 0
        "#,
    );
    // the big-M form of the same: the arm rows as indicators, M from the bounds
    let b = lower(&m, &LowerOptions { disjunction_lowering: Some(DisjunctionLowering::BigM), ..LowerOptions::plain() })
        .unwrap();
    let names: Vec<&str> = b.form.rows.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["d_one", "d_a0_local_s_ub", "on_ub", "on_lb", "left_ub"]);
    assert_eq!(b.form.num_cols(), 4);
}

#[test]
fn the_per_disjunction_choice_and_the_override() {
    let mut m = Model::new("t");
    let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
    let z: Vec<Var> = (0..2).map(|k| m.add_var(VarSpec::binary().named(format!("z{k}"))).unwrap()).collect();
    m.add(
        Disjunction::exactly_one()
            .arm(z[0], [LinearConstraint::leq(x, 1.0)])
            .arm(z[1], [LinearConstraint::geq(x, 3.0)])
            .lowering(DisjunctionLowering::Hull),
    )
    .unwrap();
    assert_eq!(lower(&m, &LowerOptions::default()).unwrap().form.num_cols(), 5);
    let forced = LowerOptions { disjunction_lowering: Some(DisjunctionLowering::BigM), ..LowerOptions::default() };
    let l = lower(&m, &forced).unwrap();
    assert_eq!(l.form.num_cols(), 3);
    // M = 4 − 1 and 3 − 0, derived from x's bounds
    let used: Vec<f64> = l.big_m.iter().map(|r| r.used).collect();
    assert_eq!(used, [3.0, 3.0]);
    m.set_disjunction_lowering(DisjunctionLowering::BigM);
    assert_eq!(lower(&m, &LowerOptions::default()).unwrap().form.num_cols(), 3);
    assert_eq!("hull".parse::<DisjunctionLowering>(), Ok(DisjunctionLowering::Hull));
    assert_eq!("bigm".parse::<DisjunctionLowering>(), Ok(DisjunctionLowering::BigM));
    assert!("convex".parse::<DisjunctionLowering>().unwrap_err().contains("expected bigm or hull"));
    assert_eq!(m.disjunctions()[0].kind, GroupKind::ExactlyOne);
}

// ---- error paths ---------------------------------------------------------------------------

fn two_binaries(m: &mut Model) -> (Var, Var) {
    (m.add_var(VarSpec::binary().named("z0")).unwrap(), m.add_var(VarSpec::binary().named("z1")).unwrap())
}

#[test]
fn an_empty_disjunction_is_an_error() {
    let mut m = Model::new("t");
    let e = m.add(Disjunction::exactly_one().named("none")).unwrap_err();
    assert_eq!(e, ModelError::EmptyDisjunction { name: "none".into() });
    assert!(e.to_string().contains("`none` has no arms"));
}

#[test]
fn a_non_binary_selector_is_an_error_naming_it() {
    let mut m = Model::new("t");
    let x = m.add_var(VarSpec::continuous(0.0, 2.0).named("x")).unwrap();
    let e = m.add(Disjunction::exactly_one().arm(x, [LinearConstraint::leq(x, 1.0)]).named("d")).unwrap_err();
    assert!(matches!(&e, ModelError::NotBinary { var, .. } if var == "x"), "{e}");
    assert!(e.to_string().contains("disjunction `d`"), "{e}");
}

#[test]
fn a_binary_selecting_two_arms_is_an_error() {
    let mut m = Model::new("t");
    let x = m.add_var(VarSpec::continuous(0.0, 2.0).named("x")).unwrap();
    let (z0, _) = two_binaries(&mut m);
    let e =
        m.add(Disjunction::exactly_one().arm(z0, [LinearConstraint::leq(x, 1.0)]).arm(z0, []).named("d")).unwrap_err();
    assert_eq!(e, ModelError::DuplicateArmBinary { name: "d".into(), var: "z0".into(), arms: (0, 1) });
}

#[test]
fn an_arm_using_a_selector_is_an_error() {
    let mut m = Model::new("t");
    let x = m.add_var(VarSpec::continuous(0.0, 2.0).named("x")).unwrap();
    let (z0, z1) = two_binaries(&mut m);
    let e = m
        .add(
            Disjunction::exactly_one()
                .arm(z0, [LinearConstraint::leq(x, 1.0)])
                .arm(z1, [LinearConstraint::leq(x + z0, 1.0)]),
        )
        .unwrap_err();
    assert_eq!(e, ModelError::ArmUsesSelector { name: "disj0".into(), arm: 1, var: "z0".into() });
}

#[test]
fn a_local_variable_used_by_another_arm_is_an_error() {
    let mut m = Model::new("t");
    let x = m.add_var(VarSpec::continuous(0.0, 2.0).named("x")).unwrap();
    let (z0, z1) = two_binaries(&mut m);
    let e = m
        .add(
            Disjunction::exactly_one()
                .arm_with_local(z0, [LinearConstraint::leq(x, 1.0)], [x])
                .arm(z1, [LinearConstraint::geq(x, 1.5)])
                .named("d"),
        )
        .unwrap_err();
    assert_eq!(e, ModelError::SharedLocalVar { name: "d".into(), var: "x".into(), arms: (0, 1) });
    assert!(e.to_string().contains("local to arm 0 but used by arm 1"), "{e}");
}

#[test]
fn duplicate_names_are_rejected_and_nothing_is_added() {
    let mut m = Model::new("t");
    let x = m.add_var(VarSpec::continuous(0.0, 2.0).named("x")).unwrap();
    let (z0, z1) = two_binaries(&mut m);
    m.add(LinearConstraint::leq(x, 2.0).named("cap")).unwrap();
    let e = m
        .add(Disjunction::exactly_one().arm(z0, [LinearConstraint::leq(x, 1.0).named("cap")]).arm(z1, []).named("d"))
        .unwrap_err();
    assert_eq!(e, ModelError::DuplicateName { what: "constraint", name: "cap".into() });
    assert!(m.disjunctions().is_empty());
    // the disjunction's name was not claimed either
    m.add(Disjunction::exactly_one().arm(z0, []).arm(z1, []).named("d")).unwrap();
}

#[test]
fn a_nan_in_an_arm_is_an_error() {
    let mut m = Model::new("t");
    let x = m.add_var(VarSpec::continuous(0.0, 2.0).named("x")).unwrap();
    let (z0, z1) = two_binaries(&mut m);
    let e = m
        .add(Disjunction::exactly_one().arm(z0, [LinearConstraint::leq(x, f64::NAN)]).arm(z1, []).named("d"))
        .unwrap_err();
    assert!(matches!(&e, ModelError::NotANumber { context, .. } if context.contains("disjunction `d`, arm 0")), "{e}");
}

#[test]
fn the_hull_of_an_unbounded_variable_is_an_error_naming_it_and_its_bound() {
    let mut m = Model::new("t");
    let x = m.add_var(VarSpec::continuous(0.0, 2.0).named("x")).unwrap();
    let y = m.add_var(VarSpec::nonnegative().named("y")).unwrap();
    let (z0, z1) = two_binaries(&mut m);
    m.add(
        Disjunction::exactly_one()
            .arm(z0, [LinearConstraint::leq(x + y, 1.0)])
            .arm(z1, [LinearConstraint::geq(x, 1.5)])
            .lowering(DisjunctionLowering::Hull)
            .named("d"),
    )
    .unwrap();
    let e = lower(&m, &LowerOptions::default()).unwrap_err();
    assert_eq!(e, LowerError::UnboundedHull { disjunction: "d".into(), var: "y".into(), lb: 0.0, ub: f64::INFINITY });
    assert!(e.to_string().contains("`y` has bounds [0, inf]"), "{e}");
    // with big-M the `≤` side needs max(x + y) = ∞ too: an error naming the row and the variable
    let forced = LowerOptions { disjunction_lowering: Some(DisjunctionLowering::BigM), ..LowerOptions::default() };
    let e = lower(&m, &forced).unwrap_err();
    assert!(
        matches!(&e, LowerError::UnboundedDisjunction { disjunction, row, var, side: "upper", .. }
            if disjunction == "d" && row == "d_a0_0" && var == "y"),
        "{e:?}"
    );
    // propagation can supply the missing bound: y ≤ 3 from a row makes both lowerings work
    m.add(LinearConstraint::leq(y, 3.0)).unwrap();
    assert!(lower(&m, &LowerOptions::default()).is_ok());
    assert!(lower(&m, &forced).is_ok());
}

#[test]
fn an_unbounded_local_variable_is_an_error_in_the_hull() {
    let mut m = Model::new("t");
    let x = m.add_var(VarSpec::continuous(0.0, 2.0).named("x")).unwrap();
    let v = m.add_var(VarSpec::free().named("v")).unwrap();
    let (z0, z1) = two_binaries(&mut m);
    m.add(
        Disjunction::at_most_one()
            .arm_with_local(z0, [LinearConstraint::leq(x - v, 1.0)], [v])
            .arm(z1, [])
            .lowering(DisjunctionLowering::Hull)
            .named("d"),
    )
    .unwrap();
    let e = lower(&m, &LowerOptions::default()).unwrap_err();
    assert!(matches!(&e, LowerError::UnboundedHull { var, lb, .. } if var == "v" && *lb == f64::NEG_INFINITY), "{e}");
}

#[test]
fn check_reports_the_worst_disjunction() {
    let mut m = Model::new("t");
    let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
    let (z0, z1) = two_binaries(&mut m);
    m.add(
        Disjunction::exactly_one()
            .arm(z0, [LinearConstraint::leq(x, 1.0)])
            .arm(z1, [LinearConstraint::geq(x, 3.0)])
            .named("d"),
    )
    .unwrap();
    let r = m.check(&[2.0, 1.0, 0.0]).unwrap();
    assert_eq!((r.disjunctions.value, r.disjunctions.at.as_deref()), (1.0, Some("d")));
    assert!(!r.passes_relaxed(1e-9));
    let r = m.check(&[3.5, 0.0, 1.0]).unwrap();
    assert_eq!(r.disjunctions.value, 0.0);
    // both binaries at 1: the exactly-one row is off by 1, and arm 1 (x ≥ 3) by 2 at x = 1
    assert_eq!(m.check(&[1.0, 1.0, 1.0]).unwrap().disjunctions.value, 2.0);
    assert_eq!(m.check(&[3.0, 1.0, 1.0]).unwrap().disjunctions.value, 2.0);
    assert_eq!(m.check(&[1.0, 1.0, 1.0][..]).unwrap().groups.value, 0.0);
    assert!(m.check(&[3.5, 0.0, 0.0]).unwrap().disjunctions.value > 0.0);
}
