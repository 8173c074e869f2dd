//! Bound propagation: derived bounds are valid (points generated first, then rows they satisfy,
//! stay inside the tightened bounds), a fixed point is reached, integer bounds are rounded, and
//! crossed bounds are reported as infeasibility naming the rows.

use crate::common;

use mico_dsl::lower::propagate::{propagate, LocalPropagation, PropagationOptions};
use mico_dsl::{lower, LinExpr, LinearConstraint, LowerError, LowerOptions, Model, Var, VarSpec};
use proptest::prelude::*;

#[derive(Clone, Debug)]
struct VarCase {
    integer: bool,
    lo: f64,
    width: f64,
    /// 0: finite box, 1: no lower bound, 2: no upper bound, 3: free.
    open: u8,
}

#[derive(Clone, Debug)]
struct RowCase {
    /// One optional coefficient per variable.
    coefs: Vec<Option<f64>>,
    /// Slack below the smallest / above the largest activity of the points; `None` = infinite.
    below: Option<f64>,
    above: Option<f64>,
}

#[derive(Clone, Debug)]
struct System {
    vars: Vec<VarCase>,
    /// Points as fractions in [0, 1] per variable (mapped into the box, or into a window of
    /// width 20 next to a finite bound when the other side is open).
    points: Vec<Vec<f64>>,
    rows: Vec<RowCase>,
    /// Multiplies each variable's box (mixed magnitudes in one row stress rounding).
    scales: Vec<f64>,
}

fn system(scales: Vec<f64>) -> impl Strategy<Value = System> {
    (2usize..=4).prop_flat_map(move |n| {
        let var = (
            any::<bool>(),
            -10i32..=10,
            prop_oneof![1 => Just(0i32), 4 => 1i32..=10],
            prop_oneof![6 => Just(0u8), 1 => 1u8..=3],
        )
            .prop_map(|(integer, lo, w, open)| VarCase {
                integer,
                lo: f64::from(lo),
                width: f64::from(w),
                open,
            });
        let coef = prop_oneof![
            1 => Just(None),
            2 => (-4i32..=4).prop_filter("nonzero", |&a| a != 0).prop_map(|a| Some(f64::from(a))),
            2 => (-4.0f64..4.0).prop_filter("nonzero", |a| a.abs() > 1e-3).prop_map(Some),
        ];
        let slack = prop_oneof![2 => Just(Some(0.0)), 2 => (0.0f64..3.0).prop_map(Some), 1 => Just(None)];
        let row = (prop::collection::vec(coef, n), slack.clone(), slack).prop_map(|(coefs, below, above)| RowCase {
            coefs,
            below,
            above,
        });
        (
            prop::collection::vec(var, n),
            prop::collection::vec(
                prop::collection::vec(prop_oneof![2 => 0.0f64..=1.0, 1 => Just(0.0), 1 => Just(1.0)], n),
                1..=5,
            ),
            prop::collection::vec(row, 1..=5),
            prop::collection::vec(prop::sample::select(scales.clone()), n),
        )
            .prop_map(|(vars, points, rows, scales)| System { vars, points, rows, scales })
    })
}

/// The model of a system, and its points (which satisfy every row by construction).
fn build(s: &System) -> (Model, Vec<Vec<f64>>) {
    let mut m = Model::new("prop");
    let mut xs: Vec<Var> = Vec::new();
    let mut boxes = Vec::new();
    for (i, v) in s.vars.iter().enumerate() {
        let k = s.scales[i];
        let (lo, hi) = (v.lo * k, (v.lo + v.width) * k);
        // integer variables keep integral model bounds
        let (lo, hi) = if v.integer { (lo.round(), hi.round()) } else { (lo, hi) };
        let (lb, ub) = match v.open {
            0 => (lo, hi),
            1 => (f64::NEG_INFINITY, hi),
            2 => (lo, f64::INFINITY),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        };
        let spec = if v.integer { VarSpec::integer(lb, ub) } else { VarSpec::continuous(lb, ub) };
        xs.push(m.add_var(spec.named(format!("x{i}"))).unwrap());
        boxes.push((lb, ub));
    }
    let points: Vec<Vec<f64>> = s
        .points
        .iter()
        .map(|fr| {
            boxes
                .iter()
                .zip(fr)
                .zip(&s.vars)
                .zip(&s.scales)
                .map(|(((&(lb, ub), &t), v), &k)| {
                    let (lo, hi) = match (lb.is_finite(), ub.is_finite()) {
                        (true, true) => (lb, ub),
                        (true, false) => (lb, lb + 20.0 * k),
                        (false, true) => (ub - 20.0 * k, ub),
                        (false, false) => (-20.0 * k, 20.0 * k),
                    };
                    let x = lo + t * (hi - lo);
                    if v.integer {
                        x.round().clamp(lb, ub)
                    } else {
                        x
                    }
                })
                .collect()
        })
        .collect();
    for (r, rc) in s.rows.iter().enumerate() {
        let e: LinExpr = xs.iter().zip(&rc.coefs).filter_map(|(&x, a)| a.map(|a| a * x)).sum();
        if e.normalized().terms.is_empty() {
            continue;
        }
        let acts: Vec<f64> = points.iter().map(|p| e.eval(p)).collect();
        let amin = acts.iter().copied().fold(f64::INFINITY, f64::min);
        let amax = acts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lb = rc.below.map_or(f64::NEG_INFINITY, |s| amin - s);
        let ub = rc.above.map_or(f64::INFINITY, |s| amax + s);
        if lb.is_finite() || ub.is_finite() {
            m.add(LinearConstraint::range(lb, e, ub).named(format!("r{r}"))).unwrap();
        }
    }
    (m, points)
}

fn check_system(s: &System) -> Result<(), TestCaseError> {
    let (m, points) = build(s);
    let opts = LowerOptions::default();
    let l = lower(&m, &opts).map_err(|e| TestCaseError::fail(format!("feasible system reported: {e}")))?;
    for (j, c) in l.form.columns.iter().enumerate() {
        let d = &m.vars()[j];
        prop_assert!(
            c.lb >= d.lb && c.ub <= d.ub,
            "{}: [{}, {}] wider than the model's [{}, {}]",
            c.name,
            c.lb,
            c.ub,
            d.lb,
            d.ub
        );
        for p in &points {
            prop_assert!(
                c.lb <= p[j] && p[j] <= c.ub,
                "{}: feasible value {} cut off by [{}, {}]",
                c.name,
                p[j],
                c.lb,
                c.ub
            );
        }
        if c.integer {
            for b in [c.lb, c.ub] {
                prop_assert!(!b.is_finite() || b == b.round(), "{}: integer bound {} not rounded", c.name, b);
            }
        }
    }
    // Fixed point: when the pass stopped before its limit, another run changes nothing.
    if l.propagation.passes < opts.propagation.max_passes {
        let mut cols = l.form.columns.clone();
        let again = propagate(&mut cols, &l.form.rows, &opts.propagation).unwrap();
        prop_assert_eq!(again.tightenings, 0, "not a fixed point after {} passes", l.propagation.passes);
        prop_assert_eq!(again.passes, 1);
        prop_assert_eq!(cols, l.form.columns.clone());
    }
    Ok(())
}

proptest! {
    #![proptest_config(common::config(1000, 0x9809_0001))]
    #[test]
    fn derived_bounds_keep_every_feasible_point(s in system(vec![1.0, 0.25, 3.0])) {
        check_system(&s)?;
    }
}

proptest! {
    #![proptest_config(common::config(1000, 0x9809_0002))]
    /// Mixed magnitudes in one row: rounding in `ub − (other terms)` must not cut off a
    /// feasible point of a small-range variable.
    #[test]
    fn derived_bounds_are_valid_at_mixed_magnitudes(s in system(vec![1.0, 1e4, 1e8])) {
        check_system(&s)?;
    }
}

/// Local propagation of fixing one column at one point's value: every point with that value
/// stays inside the propagated bounds (the change cannot be infeasible, the point satisfies
/// every row); when no row reached its visit limit, the result is a fixed point of the sweeps;
/// and a second change starts again from the base bounds (it equals a fresh propagator's).
fn check_local(s: &System, col: usize, point: usize) -> Result<(), TestCaseError> {
    let (m, points) = build(s);
    let opts = LowerOptions::default();
    let l = lower(&m, &opts).map_err(|e| TestCaseError::fail(format!("feasible system reported: {e}")))?;
    let (cols, rows) = (&l.form.columns, &l.form.rows);
    let j = col % cols.len();
    let p = &points[point % points.len()];
    let mut local = LocalPropagation::new(cols.clone(), rows, &opts.propagation);
    // A first change elsewhere, so that the checked one also tests the reset: off every point
    // (it may cross, and leave rows waiting).
    let other = (j + 1) % cols.len();
    let _ = local.fix(other, p[other] + 7.0, p[other] + 7.0);
    let (got, stats) = local
        .fix(j, p[j], p[j])
        .map_err(|c| TestCaseError::fail(format!("x{j} = {} called infeasible: {c:?}", p[j])))?;
    let got = got.to_vec();
    for (k, c) in got.iter().enumerate() {
        prop_assert!(c.lb >= cols[k].lb && c.ub <= cols[k].ub, "{}: wider than the base bounds", c.name);
        for q in points.iter().filter(|q| q[j] == p[j]) {
            prop_assert!(c.lb <= q[k] && q[k] <= c.ub, "{}: value {} cut off by [{}, {}]", c.name, q[k], c.lb, c.ub);
        }
    }
    // a fixed point when neither the lowering's pass nor this call stopped at its limit
    if stats.passes < opts.propagation.max_passes && l.propagation.passes < opts.propagation.max_passes {
        let mut again = got.clone();
        let sweep = propagate(&mut again, rows, &opts.propagation).unwrap();
        prop_assert_eq!(sweep.tightenings, 0, "not a fixed point: {:?}", stats);
    }
    let mut fresh = LocalPropagation::new(cols.clone(), rows, &opts.propagation);
    let (alone, _) = fresh.fix(j, p[j], p[j]).unwrap();
    prop_assert_eq!(alone.to_vec(), got, "the second change kept bounds of the first");
    Ok(())
}

proptest! {
    #![proptest_config(common::config(1000, 0x9809_0003))]
    #[test]
    fn local_propagation_of_a_fixed_column_keeps_the_points_and_reaches_a_fixed_point(
        s in system(vec![1.0, 0.25, 3.0]),
        col in 0usize..4,
        point in 0usize..5,
    ) {
        check_local(&s, col, point)?;
    }
}

#[test]
fn local_propagation_follows_a_chain_and_reports_a_crossing() {
    // x0 = x1 = … = x5 on [0, 10], and x5 ≤ 4: fixing x0 at 2 reaches x5, fixing it at 7 crosses.
    let mut m = Model::new("chain");
    let xs: Vec<Var> =
        (0..6).map(|i| m.add_var(VarSpec::continuous(0.0, 10.0).named(format!("x{i}"))).unwrap()).collect();
    for w in xs.windows(2) {
        m.add(LinearConstraint::equals(w[0] - w[1], 0.0)).unwrap();
    }
    m.add(LinearConstraint::leq(xs[5], 4.0).named("cap")).unwrap();
    let opts = LowerOptions::plain();
    let l = lower(&m, &opts).unwrap();
    let mut local = LocalPropagation::new(l.form.columns.clone(), &l.form.rows, &PropagationOptions::default());
    let (cols, _) = local.fix(0, 2.0, 2.0).unwrap();
    for c in cols {
        assert!((c.lb - 2.0).abs() < 1e-9 && (c.ub - 2.0).abs() < 1e-9, "{}: [{}, {}]", c.name, c.lb, c.ub);
    }
    let crossed = local.fix(0, 7.0, 7.0).unwrap_err();
    assert!(crossed.rows.contains(&"cap".to_string()), "{crossed:?}");
    // After a crossing, the next change starts from the base bounds again.
    let (cols, _) = local.fix(3, 1.0, 1.0).unwrap();
    assert!(cols.iter().all(|c| (c.ub - 1.0).abs() < 1e-9), "{cols:?}");
}

#[test]
fn a_crossing_leaves_no_row_waiting_for_the_next_change() {
    // cap: a − d ≤ 4, link: a = b, cb: c = b. Fixing a at 20 crosses at `cap` while `link`
    // still waits; the next change must visit `link` again (c = 1 gives a = b = 1).
    let mut m = Model::new("stale");
    let a = m.add_var(VarSpec::continuous(0.0, 10.0).named("a")).unwrap();
    let b = m.add_var(VarSpec::continuous(0.0, 10.0).named("b")).unwrap();
    let c = m.add_var(VarSpec::continuous(0.0, 10.0).named("c")).unwrap();
    let d = m.add_var(VarSpec::continuous(0.0, 10.0).named("d")).unwrap();
    m.add(LinearConstraint::leq(a - d, 4.0).named("cap")).unwrap();
    m.add(LinearConstraint::equals(a - b, 0.0).named("link")).unwrap();
    m.add(LinearConstraint::equals(c - b, 0.0).named("cb")).unwrap();
    let l = lower(&m, &LowerOptions::plain()).unwrap();
    let opts = PropagationOptions::default();
    let mut local = LocalPropagation::new(l.form.columns.clone(), &l.form.rows, &opts);
    assert!(local.fix(a.index(), 20.0, 20.0).is_err());
    let got = local.fix(c.index(), 1.0, 1.0).unwrap().0.to_vec();
    let mut fresh = LocalPropagation::new(l.form.columns.clone(), &l.form.rows, &opts);
    let want = fresh.fix(c.index(), 1.0, 1.0).unwrap().0.to_vec();
    assert_eq!(got, want);
    assert!((got[a.index()].ub - 1.0).abs() < 1e-9, "{:?}", got[a.index()]);
}

#[test]
fn integer_bounds_are_rounded_inwards_and_continuous_ones_are_not() {
    let mut m = Model::new("round");
    let n = m.add_var(VarSpec::integer(0.0, 10.0).named("n")).unwrap();
    let y = m.add_var(VarSpec::continuous(0.0, 10.0).named("y")).unwrap();
    m.add(LinearConstraint::leq(2.0 * n, 5.0)).unwrap();
    m.add(LinearConstraint::geq(3.0 * n, 4.0)).unwrap();
    m.add(LinearConstraint::leq(2.0 * y, 5.0)).unwrap();
    let l = lower(&m, &LowerOptions::default()).unwrap();
    assert_eq!((l.form.columns[0].lb, l.form.columns[0].ub), (2.0, 2.0));
    let yu = l.form.columns[1].ub;
    assert!((2.5..=2.5 + 1e-9).contains(&yu), "{yu}");
    // An exact integral bound stays put despite the widening margin.
    let mut m = Model::new("exact");
    let n = m.add_var(VarSpec::integer(-10.0, 10.0)).unwrap();
    m.add(LinearConstraint::range(-3.0, 3.0 * n, 6.0)).unwrap();
    let l = lower(&m, &LowerOptions::default()).unwrap();
    assert_eq!((l.form.columns[0].lb, l.form.columns[0].ub), (-1.0, 2.0));
}

#[test]
fn a_chain_reaches_its_fixed_point_over_several_passes() {
    // x ≤ y, y ≤ z, z ≤ 3, listed so that one sweep cannot see it all.
    let mut m = Model::new("chain");
    let x = m.add_var(VarSpec::integer(0.0, 100.0).named("x")).unwrap();
    let y = m.add_var(VarSpec::integer(0.0, 100.0).named("y")).unwrap();
    let z = m.add_var(VarSpec::integer(0.0, 100.0).named("z")).unwrap();
    m.add(LinearConstraint::leq(x - y, 0.0)).unwrap();
    m.add(LinearConstraint::leq(y - z, 0.0)).unwrap();
    m.add(LinearConstraint::leq(z, 3.0)).unwrap();
    let l = lower(&m, &LowerOptions::default()).unwrap();
    let ubs: Vec<f64> = l.form.columns.iter().map(|c| c.ub).collect();
    assert_eq!(ubs, vec![3.0, 3.0, 3.0]);
    assert!(l.propagation.passes >= 3, "{:?}", l.propagation);
    assert_eq!(l.propagation.tightenings, 3);
}

#[test]
fn a_geometric_contraction_terminates_long_before_a_large_pass_limit() {
    // x = y/2 and y = x/2 over [0, 1]²: each sweep divides the upper bounds by 4, forever in
    // exact arithmetic. The relative improvement threshold has to stop it.
    let mut m = Model::new("contract");
    let x = m.add_var(VarSpec::continuous(0.0, 1.0).named("x")).unwrap();
    let y = m.add_var(VarSpec::continuous(0.0, 1.0).named("y")).unwrap();
    m.add(LinearConstraint::equals(x - 0.5 * y, 0.0)).unwrap();
    m.add(LinearConstraint::equals(y - 0.5 * x, 0.0)).unwrap();
    let opts = LowerOptions {
        propagation: PropagationOptions { max_passes: 100_000, ..PropagationOptions::default() },
        ..LowerOptions::default()
    };
    let l = lower(&m, &opts).unwrap();
    assert!(l.propagation.passes < 100, "{:?}", l.propagation);
    for c in &l.form.columns {
        assert!(c.lb <= 0.0 && 0.0 <= c.ub && c.ub < 1e-9, "{}: [{}, {}]", c.name, c.lb, c.ub);
    }
    let mut cols = l.form.columns.clone();
    assert_eq!(propagate(&mut cols, &l.form.rows, &opts.propagation).unwrap().tightenings, 0);
}

#[test]
fn disabled_propagation_keeps_the_model_bounds() {
    let mut m = Model::new("off");
    let x = m.add_var(VarSpec::continuous(0.0, 10.0)).unwrap();
    m.add(LinearConstraint::leq(x, 1.0)).unwrap();
    let l = lower(&m, &LowerOptions::plain()).unwrap();
    assert_eq!((l.form.columns[0].lb, l.form.columns[0].ub), (0.0, 10.0));
    assert_eq!(l.propagation.passes, 0);
}

#[test]
fn crossed_bounds_are_infeasible_and_name_the_rows_once_each() {
    // capx: x ≤ 1, capy: y ≤ 1, need: x + y ≥ 3 ⇒ x ≥ 2 > 1.
    let mut m = Model::new("infeasible");
    let x = m.add_var(VarSpec::continuous(0.0, 10.0).named("x")).unwrap();
    let y = m.add_var(VarSpec::continuous(0.0, 10.0).named("y")).unwrap();
    m.add(LinearConstraint::leq(x, 1.0).named("capx")).unwrap();
    m.add(LinearConstraint::leq(y, 1.0).named("capy")).unwrap();
    m.add(LinearConstraint::geq(x + y, 3.0).named("need")).unwrap();
    let err = lower(&m, &LowerOptions::default()).unwrap_err();
    match &err {
        LowerError::Infeasible { var, lb, ub, rows } => {
            assert_eq!(var, "x");
            assert!(lb > ub, "[{lb}, {ub}]");
            assert!(rows.contains(&"need".to_string()) && rows.contains(&"capx".to_string()), "{rows:?}");
            let mut uniq = rows.clone();
            uniq.sort();
            uniq.dedup();
            assert_eq!(uniq.len(), rows.len(), "rows named twice: {rows:?}");
        }
        e => panic!("unexpected error {e}"),
    }
    let text = err.to_string();
    assert!(text.contains("need") && text.contains("capx"), "{text}");
}

#[test]
fn a_contradictory_group_is_infeasible() {
    // z1 = z2 = 0 fixed, exactly one of {z1, z2}.
    let mut m = Model::new("grp");
    let z1 = m.add_var(VarSpec::binary().named("z1")).unwrap();
    let z2 = m.add_var(VarSpec::binary().named("z2")).unwrap();
    m.add(LinearConstraint::leq(z1 + z2, 0.0).named("off")).unwrap();
    m.add(mico_dsl::Group::exactly_one([z1, z2]).named("pick")).unwrap();
    let err = lower(&m, &LowerOptions::default()).unwrap_err();
    assert!(matches!(&err, LowerError::Infeasible { rows, .. } if rows.contains(&"pick".to_string())), "{err}");
}

#[test]
fn tightening_below_the_threshold_is_not_applied() {
    // x ≤ 10 − 1e-9 on [0, 10]: an improvement of 1e-10 of the range, below min_improvement.
    let mut m = Model::new("tiny");
    let x = m.add_var(VarSpec::continuous(0.0, 10.0)).unwrap();
    m.add(LinearConstraint::leq(x, 10.0 - 1e-9)).unwrap();
    let l = lower(&m, &LowerOptions::default()).unwrap();
    assert_eq!(l.form.columns[0].ub, 10.0);
    assert_eq!(l.propagation.tightenings, 0);
}
