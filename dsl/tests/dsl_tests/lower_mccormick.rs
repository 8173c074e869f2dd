//! Piecewise McCormick lowering: the envelope contains the surface w = u·v, points of the
//! lowered rows are within the documented error of u·v, the error has the closed form and
//! shrinks with the number of pieces, the BigM and hull forms have the same integer-feasible
//! projections, and every hull-feasible fractional point projects into the big-M relaxation.

use crate::common;

use crate::common::{choose_cell, containing_cells, form_violation, padded};
use mico_dsl::bilinear::{envelope_max_error, Cell};
use mico_dsl::standard_form::{ColumnOrigin, Factor, StandardForm};
use mico_dsl::{lower, Bilinear, Envelope, LowerOptions, McCormickForm, Model, Partition, VarSpec};
use proptest::prelude::*;

#[derive(Clone, Debug)]
struct Case {
    u: (f64, f64),
    v: (f64, f64),
    partition: Partition,
    split: bool,
    /// Sample points as fractions of the box.
    samples: Vec<(f64, f64, f64)>,
    /// Convex weights (unnormalised) and per-cell points for the relaxation test.
    weights: Vec<f64>,
    cell_points: Vec<(f64, f64, f64)>,
}

fn interval() -> impl Strategy<Value = (f64, f64)> {
    (-5.0f64..5.0, prop_oneof![5 => 0.1f64..6.0, 1 => (1i32..=6).prop_map(f64::from)]).prop_map(|(lo, w)| (lo, lo + w))
}

fn case() -> impl Strategy<Value = Case> {
    (interval(), interval(), any::<bool>())
        .prop_flat_map(|(u, v, split)| {
            let partition = prop_oneof![
                3 => (1usize..=6).prop_map(Partition::Uniform),
                2 => (prop::collection::vec(0.02f64..0.98, 0..4), 0.0f64..1.0, 0.0f64..1.0).prop_map(move |(mut inner, a, b)| {
                    inner.sort_by(f64::total_cmp);
                    inner.dedup_by(|x, y| (*x - *y).abs() < 1e-3);
                    let mut bp = vec![u.0 - a];
                    bp.extend(inner.iter().map(|t| u.0 + t * (u.1 - u.0)));
                    bp.push(u.1 + b);
                    Partition::Breakpoints(bp)
                }),
            ];
            let f = || 0.0f64..=1.0;
            (
                Just(u),
                Just(v),
                partition,
                Just(split),
                prop::collection::vec((f(), f(), f()), 16),
                prop::collection::vec(0.01f64..1.0, 14),
                prop::collection::vec((f(), f(), f()), 14),
            )
        })
        .prop_map(|(u, v, partition, split, samples, weights, cell_points)| Case {
            u,
            v,
            partition,
            split,
            samples,
            weights,
            cell_points,
        })
}

fn model(c: &Case) -> Model {
    let mut m = Model::new("mc");
    let u = m.add_var(VarSpec::continuous(c.u.0, c.u.1).named("u")).unwrap();
    let v = m.add_var(VarSpec::continuous(c.v.0, c.v.1).named("v")).unwrap();
    let w = m.add_var(VarSpec::free().named("w")).unwrap();
    let b = Bilinear::new(w, u, v).split_v_at_zero(c.split).named("p");
    let b = match &c.partition {
        Partition::Uniform(n) => b.pieces(*n),
        Partition::Breakpoints(bp) => b.breakpoints(bp.clone()),
    };
    m.add(b).unwrap();
    m
}

fn lowered(m: &Model, form: McCormickForm) -> StandardForm {
    lower(m, &LowerOptions { mccormick_form: Some(form), ..LowerOptions::default() }).unwrap().form
}

/// `(max of the cell's under-estimators, min of its over-estimators)` at `(u, v)`.
fn sandwich(cell: &Cell, u: f64, v: f64) -> (f64, f64) {
    let mut under = f64::NEG_INFINITY;
    let mut over = f64::INFINITY;
    for cut in cell.cuts() {
        let r = cut.a * u + cut.b * v + cut.c;
        if cut.lower {
            under = under.max(r);
        } else {
            over = over.min(r);
        }
    }
    (under, over)
}

/// The interval of w allowed by the rows and column bounds of `form` at `x`, every other column
/// fixed (w and, in the hull form, the chosen cell's copy of w move together).
fn w_interval(form: &StandardForm, x: &[f64], cell: usize) -> (f64, f64) {
    let info = &form.bilinears[0];
    let mut tied = vec![info.w];
    for (j, c) in form.columns.iter().enumerate() {
        if let ColumnOrigin::CellCopy { cell: k, of: Factor::W, .. } = c.origin {
            if k == cell {
                tied.push(j);
            }
        }
    }
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for &j in &tied {
        lo = lo.max(form.columns[j].lb);
        hi = hi.min(form.columns[j].ub);
    }
    for r in &form.rows {
        let s: f64 = r.coeffs.iter().filter(|t| tied.contains(&t.0)).map(|t| t.1).sum();
        let a0: f64 = r.coeffs.iter().filter(|t| !tied.contains(&t.0)).map(|&(j, a)| a * x[j]).sum();
        if s == 0.0 {
            continue;
        }
        let (l, h) = ((r.lb - a0) / s, (r.ub - a0) / s);
        let (l, h) = if s > 0.0 { (l, h) } else { (h, l) };
        lo = lo.max(l);
        hi = hi.min(h);
    }
    (lo, hi)
}

fn with_w(form: &StandardForm, x: &[f64], cell: usize, w: f64) -> Vec<f64> {
    let mut y = x.to_vec();
    y[form.bilinears[0].w] = w;
    choose_cell(form, &mut y, 0, cell);
    y
}

fn check_case(c: &Case) -> Result<(), TestCaseError> {
    let m = model(c);
    let scale = 1.0 + c.u.0.abs().max(c.u.1.abs()) * c.v.0.abs().max(c.v.1.abs());
    let tol = 1e-9 * scale;
    let env = m.envelope(mico_dsl::BilinearId(0)).unwrap();
    let bigm = lowered(&m, McCormickForm::BigM);
    let hull = lowered(&m, McCormickForm::Hull);
    prop_assert_eq!(&bigm.bilinears[0].envelope, &env);
    prop_assert_eq!(&hull.bilinears[0].envelope, &env);
    prop_assert_eq!(*env.u_breaks.last().unwrap(), c.u.1, "last breakpoint is not u's upper bound");
    prop_assert_eq!(env.u_breaks[0], c.u.0);
    let cells = env.cells();
    let ncells = cells.len();
    prop_assert_eq!(bigm.bilinears[0].cell_binaries.len(), if ncells > 1 { ncells } else { 0 });

    // Samples: random points, and every breakpoint pair (cell corners).
    let mut pts: Vec<(f64, f64, f64)> =
        c.samples.iter().map(|&(s, t, r)| (c.u.0 + s * (c.u.1 - c.u.0), c.v.0 + t * (c.v.1 - c.v.0), r)).collect();
    for &ub in &env.u_breaks {
        for &vb in &env.v_breaks {
            pts.push((ub, vb, 0.5));
        }
    }
    let (pmin, pmax) = (bigm.columns[2].lb, bigm.columns[2].ub);
    for &(u, v, r) in &pts {
        let exact = u * v;
        prop_assert!(
            env.violation(u, v, exact) <= 1e-12 * scale,
            "surface point ({u}, {v}, {exact}) outside the envelope"
        );
        let report = m.check_with_envelopes(&[u, v, exact], Some(&bigm.envelopes())).unwrap();
        prop_assert!(report.envelopes.value <= 1e-12 * scale && report.bilinear_exact.value == 0.0);
        let inside = containing_cells(&bigm, 0, u, v);
        prop_assert!(!inside.is_empty(), "({u}, {v}) in no cell of {:?}", env);
        for form in [&bigm, &hull] {
            for &k in &inside {
                // the surface point extends to a point of the lowered rows
                let x = with_w(form, &padded(form, &[u, v, exact]), k, exact);
                let viol = form_violation(form, &x);
                prop_assert!(viol <= tol, "surface point ({u}, {v}) cell {k} violates the lowered rows by {viol}");
                // the rows allow exactly the cell's sandwich, within max_error of u·v
                let (lo, hi) = w_interval(form, &x, k);
                let (under, over) = sandwich(&cells[k], u, v);
                prop_assert!(
                    (lo - under.max(pmin)).abs() <= tol && (hi - over.min(pmax)).abs() <= tol,
                    "cell {k} at ({u}, {v}): rows allow [{lo}, {hi}], envelope [{under}, {over}]"
                );
                prop_assert!(exact - lo <= cells[k].max_error() + tol && hi - exact <= cells[k].max_error() + tol);
                prop_assert!(hi - exact <= env.max_error() + tol && exact - lo <= env.max_error() + tol);
                for wx in [lo, hi, lo + r * (hi - lo)] {
                    let y = with_w(form, &x, k, wx);
                    prop_assert!(form_violation(form, &y) <= tol);
                    let rep = m.check_with_envelopes(&[u, v, wx], Some(&form.envelopes())).unwrap();
                    prop_assert!(
                        rep.envelopes.value <= tol,
                        "row-feasible point outside the envelope by {}",
                        rep.envelopes.value
                    );
                    prop_assert!(rep.bilinear_exact.value <= env.max_error() + tol);
                }
            }
        }
        // Same integer-feasible projection: for any w, a cell choice is feasible in the BigM form
        // iff it is in the hull form iff (u, v, w) is in that cell's envelope.
        let span = (pmax - pmin).max(1.0);
        let w = pmin - 0.1 * span + r * 1.2 * span;
        for (k, cell) in cells.iter().enumerate() {
            let expected = cell.violation(u, v, w);
            let vb = form_violation(&bigm, &with_w(&bigm, &padded(&bigm, &[u, v, w]), k, w));
            let vh = form_violation(&hull, &with_w(&hull, &padded(&hull, &[u, v, w]), k, w));
            if expected == 0.0 {
                prop_assert!(vb <= tol && vh <= tol, "in cell {k}'s envelope but rows violated: bigm {vb}, hull {vh}");
            } else if expected > 1e-6 * scale {
                prop_assert!(
                    vb > tol && vh > tol,
                    "outside cell {k}'s envelope by {expected} but rows hold: bigm {vb}, hull {vh}"
                );
            }
        }
    }

    // Hull LP relaxation never weaker: a hull-feasible fractional point (convex combination of
    // one point per cell, copies = λ_c·p_c, y = λ) projects into the big-M relaxation with the
    // same y. (No LP solver here, so points are constructed rather than optimised over.)
    if ncells > 1 {
        prop_assert!(ncells <= c.weights.len() && ncells <= c.cell_points.len());
        let total: f64 = c.weights.iter().take(ncells).sum();
        let lambda: Vec<f64> = c.weights.iter().take(ncells).map(|w| w / total).collect();
        let mut xh = vec![0.0; hull.num_cols()];
        let (mut uu, mut vv, mut ww) = (0.0, 0.0, 0.0);
        for (k, cell) in cells.iter().enumerate() {
            let (s, t, r) = c.cell_points[k];
            let pu = cell.u_lo + s * (cell.u_hi - cell.u_lo);
            let pv = cell.v_lo + t * (cell.v_hi - cell.v_lo);
            let (under, over) = sandwich(cell, pu, pv);
            let pw = under + r * (over - under);
            for (j, col) in hull.columns.iter().enumerate() {
                match col.origin {
                    ColumnOrigin::CellBinary { cell: q, .. } if q == k => xh[j] = lambda[k],
                    ColumnOrigin::CellCopy { cell: q, of, .. } if q == k => {
                        xh[j] = lambda[k]
                            * match of {
                                Factor::U => pu,
                                Factor::V => pv,
                                Factor::W => pw,
                            }
                    }
                    _ => {}
                }
            }
            uu += lambda[k] * pu;
            vv += lambda[k] * pv;
            ww += lambda[k] * pw;
        }
        xh[0] = uu;
        xh[1] = vv;
        xh[2] = ww;
        let bounds = |f: &StandardForm, x: &[f64]| {
            f.columns.iter().zip(x).map(|(col, &v)| (col.lb - v).max(v - col.ub).max(0.0)).fold(0.0, f64::max)
        };
        let hv = hull.max_row_violation(&xh).0.max(bounds(&hull, &xh));
        prop_assert!(hv <= tol, "constructed hull point violates the hull relaxation by {hv}");
        let mut xb = vec![uu, vv, ww];
        xb.extend(&lambda);
        prop_assert_eq!(xb.len(), bigm.num_cols());
        let (bv, at) = bigm.max_row_violation(&xb);
        let bv = bv.max(bounds(&bigm, &xb));
        prop_assert!(bv <= tol, "hull point projects outside the big-M relaxation by {bv} at {at:?}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(common::config(400, 0x3cc0_0001))]
    #[test]
    fn envelope_contains_the_surface_and_forms_agree(c in case()) {
        check_case(&c)?;
    }
}

proptest! {
    #![proptest_config(common::config(300, 0x3cc0_0002))]
    /// Closed form: M uniform pieces give max error (Δu/M)·Δv'/4, with Δv' the widest v piece;
    /// it is attained at a cell's centre, and strictly decreases with M.
    #[test]
    fn max_error_has_the_closed_form_and_shrinks(u in interval(), v in interval(), split in any::<bool>()) {
        let du = u.1 - u.0;
        let dv = if split && v.0 < 0.0 && v.1 > 0.0 { v.1.max(-v.0) } else { v.1 - v.0 };
        let mut last = f64::INFINITY;
        for pieces in 1..=10usize {
            let env = Envelope::new(u, v, &Partition::Uniform(pieces), split).unwrap();
            let e = env.max_error();
            let closed = du / pieces as f64 * dv / 4.0;
            prop_assert!((e - closed).abs() <= 1e-12 * (1.0 + closed), "M = {pieces}: {e} vs closed form {closed}");
            prop_assert!(e < last, "max error did not shrink at M = {pieces}: {e} >= {last}");
            prop_assert_eq!(envelope_max_error(u, v, &Partition::Uniform(pieces), split).unwrap(), e);
            last = e;
            for cell in env.cells() {
                let (cu, cv) = (0.5 * (cell.u_lo + cell.u_hi), 0.5 * (cell.v_lo + cell.v_hi));
                let (under, over) = sandwich(&cell, cu, cv);
                let gap = (over - cu * cv).max(cu * cv - under);
                prop_assert!((gap - cell.max_error()).abs() <= 1e-9 * (1.0 + gap), "centre gap {gap} vs {}", cell.max_error());
                prop_assert!(env.error_at(cu, cv) >= cell.max_error() - 1e-9 * (1.0 + gap));
            }
        }
    }
}

#[test]
fn last_uniform_breakpoint_is_the_upper_bound_exactly() {
    // −2 + (0.3 − (−2)) rounds below 0.3: the last cell used to miss u = 0.3, and the BigM form
    // got a `u ≤ u_k` indicator with M ≈ 5e-17.
    let (lo, hi) = (-2.0f64, 0.3f64);
    assert!(lo + (hi - lo) < hi, "the example no longer exercises the rounding");
    let env = Envelope::new((lo, hi), (0.0, 1.0), &Partition::Uniform(3), false).unwrap();
    assert_eq!(*env.u_breaks.last().unwrap(), hi);
    assert_eq!(env.violation(hi, 1.0, hi), 0.0);
    let mut m = Model::new("ulp");
    let u = m.add_var(VarSpec::continuous(lo, hi).named("u")).unwrap();
    let v = m.add_var(VarSpec::continuous(0.0, 1.0).named("v")).unwrap();
    let w = m.add_var(VarSpec::free().named("w")).unwrap();
    m.add(Bilinear::new(w, u, v).pieces(3).form(McCormickForm::BigM)).unwrap();
    let form = lower(&m, &LowerOptions::default()).unwrap().form;
    for r in &form.rows {
        for &(_, a) in &r.coeffs {
            assert!(a.abs() > 1e-9, "row {} has a coefficient {a}", r.name);
        }
    }
}

#[test]
fn breakpoints_are_clipped_to_propagated_bounds() {
    // Breakpoints −1, 0, 1, 2 over u ∈ [−1, 2]; a row u ≤ 0.5 propagates u to [−1, 0.5], so the
    // envelope lowering uses is [−1, 0, 0.5]: two cells, not three.
    let mut m = Model::new("clip");
    let u = m.add_var(VarSpec::continuous(-1.0, 2.0).named("u")).unwrap();
    let v = m.add_var(VarSpec::continuous(0.0, 1.0).named("v")).unwrap();
    let w = m.add_var(VarSpec::free().named("w")).unwrap();
    m.add(mico_dsl::LinearConstraint::leq(u, 0.5)).unwrap();
    m.add(Bilinear::new(w, u, v).breakpoints(vec![-1.0, 0.0, 1.0, 2.0])).unwrap();
    let l = lower(&m, &LowerOptions::default()).unwrap();
    let env = &l.form.bilinears[0].envelope;
    assert_eq!(env.u_breaks.len(), 3);
    assert_eq!(env.u_breaks[..2], [-1.0, 0.0]);
    assert!((env.u_breaks[2] - 0.5).abs() < 1e-9);
    assert_eq!(l.form.bilinears[0].cell_binaries.len(), 2);
    // …while the model's own envelope (Model::check without the lowering's envelopes) has three.
    assert_eq!(m.envelope(mico_dsl::BilinearId(0)).unwrap().cell_count(), 3);
}

#[test]
fn unbounded_factor_is_an_error_naming_it() {
    let mut m = Model::new("inf");
    let u = m.add_var(VarSpec::nonnegative().named("flow")).unwrap();
    let v = m.add_var(VarSpec::continuous(0.0, 1.0).named("v")).unwrap();
    let w = m.add_var(VarSpec::free().named("w")).unwrap();
    m.add(Bilinear::new(w, u, v).named("p")).unwrap();
    let err = lower(&m, &LowerOptions::default()).unwrap_err();
    assert!(err.to_string().contains("`flow`") && err.to_string().contains("`p`"), "{err}");
}
