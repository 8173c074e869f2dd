//! The torque hull (`FormulationOptions::torque_hull`): each facet's share `s_f·L_f` of the
//! body-frame product within its own McCormick envelope, scaled by the facet's binary.
//!
//! It is a tighter relaxation of the same bilinear torque, not an exact reformulation, so the
//! checks are the ones a valid, tighter relaxation must pass:
//! - its rows hold at every point with the exact product, and at `T_f = 0` they force the
//!   facet's share to 0 (checked row by row on hand-built points);
//! - its optimum never falls below the optimum without it, and where it rises it stays below
//!   the cost of a plan that exact mode verified against the physics;
//! - a plan that satisfies the exact physics without it keeps its optimum with it;
//! - its continuous relaxation is never weaker, and strictly tighter on the 2-finger triangle;
//! - its rows are the ones documented, and the paper's form has none.

#[cfg(feature = "clarabel")]
use crate::common::relaxation_value;
use crate::common::{load, lowered};
use mico_backends::{BackendKind, SolveOptions};
use mico_contact::exact::{plan_exact, ExactOptions};
use mico_contact::formulation::{formulate, torque_hull_table, FormulationOptions, TorqueForm};
use mico_contact::planner::{plan, Plan, PlanOptions};
use mico_contact::solution::Status;
use mico_contact::verdict::Verdict;
use std::time::Duration;

/// Per-solve time limit of these tests.
const TIME_LIMIT: Duration = Duration::from_secs(20);

fn options(torque_hull: bool) -> FormulationOptions {
    FormulationOptions { torque_hull, ..FormulationOptions::default() }
}

fn solve(name: &str, backend: BackendKind, torque_hull: bool) -> Plan {
    let opts = PlanOptions {
        backend,
        solve: SolveOptions { time_limit: Some(TIME_LIMIT), ..crate::common::solve_options() },
        formulation: options(torque_hull),
        ..crate::common::plan_options()
    };
    plan(&load(name), &opts).unwrap_or_else(|e| panic!("{name} on {backend} (torque hull {torque_hull}): {e}"))
}

fn verdict(p: &Plan) -> Verdict {
    Verdict::of(p.solution.status, p.verification.as_ref())
}

fn tol(v: f64) -> f64 {
    1e-6 * v.abs().max(1.0)
}

/// Solves `name` with and without the hull on every compiled backend and checks the order of
/// the optima; returns, per backend, both plans when both decided.
fn compare(name: &str) -> Vec<(BackendKind, Plan, Plan)> {
    let mut decided = Vec::new();
    for backend in BackendKind::compiled() {
        let (off, on) = (solve(name, backend, false), solve(name, backend, true));
        let (a, b) = (&off.solution, &on.solution);
        eprintln!(
            "{name} {backend}: without the hull {}, with it {}",
            crate::common::brief(a),
            crate::common::brief(b)
        );
        if !(a.status.decided() && b.status.decided()) {
            continue; // a limit on a loaded machine: nothing to compare
        }
        if a.status == Status::Infeasible {
            // the hull only removes points: what had none still has none
            assert_eq!(b.status, Status::Infeasible, "{name} on {backend}");
        }
        if let (Some(x), Some(y)) = (a.objective, b.objective) {
            assert!(y >= x - tol(x), "{name} on {backend}: with the hull {y} below {x} without it");
        }
        decided.push((backend, off, on));
    }
    decided
}

#[test]
fn a_plan_that_satisfies_the_physics_keeps_its_optimum() {
    for name in ["block_slide_1f", "block_lift_2f"] {
        let decided = compare(name);
        assert!(!decided.is_empty(), "{name}: no backend decided both");
        for (backend, off, on) in decided {
            // the premise: without the hull the plan's torque is the exact product (not only within
            // the verifier's tolerance), so it satisfies every envelope, the facets' included
            let residual = off.verification.as_ref().map(|v| v.worst_torque_residual());
            assert!(residual.is_some_and(|r| r <= 1e-6), "{name} on {backend}: residual {residual:?}");
            let (x, y) = (off.solution.objective.unwrap(), on.solution.objective.unwrap());
            assert!((x - y).abs() <= tol(x), "{name} on {backend}: {x} without the hull, {y} with it");
            assert_eq!(verdict(&on), Verdict::Verified, "{name} on {backend}");
        }
    }
}

/// The tool pivot's relaxed plan leans on the aggregate envelope's slack (torque residual
/// 3.7e-4 N·m): the facets' envelopes remove part of it, so its optimum rises, and, the hull being
/// valid, stays at most the cost of a plan verified against the exact physics (exact mode, solved
/// without the hull).
#[test]
fn the_tool_pivot_optimum_rises_but_not_above_a_verified_plan() {
    let name = "tool_pivot_1f";
    let decided = compare(name);
    assert!(!decided.is_empty(), "{name}: no backend decided both");
    let opts = PlanOptions {
        backend: BackendKind::compiled()[0],
        solve: SolveOptions { time_limit: Some(TIME_LIMIT), ..crate::common::solve_options() },
        ..crate::common::plan_options()
    };
    let exact = plan_exact(&load(name), &opts, &ExactOptions::default()).unwrap();
    assert_eq!(exact.verdict, Verdict::Verified, "{name}: exact mode");
    let verified = exact.plan.solution.objective.unwrap();
    for (backend, off, on) in decided {
        let (x, y) = (off.solution.objective.unwrap(), on.solution.objective.unwrap());
        eprintln!("{name} {backend}: {x} without the hull, {y} with it, verified plan {verified}");
        assert!(y > x + 1e-4 * x.abs(), "{name} on {backend}: the hull did not raise {x} ({y})");
        assert!(y <= verified + tol(verified), "{name} on {backend}: {y} above the verified plan's {verified}");
    }
}

/// The relaxation with every integer dropped: the hull's is never below, and on the 2-finger
/// triangle pivot, whose relaxed plan has the largest torque residual of the set, strictly above.
#[cfg(feature = "clarabel")]
#[test]
fn the_continuous_relaxation_is_never_weaker() {
    let mut tighter = Vec::new();
    for name in ["block_pivot_2f", "triangle_pivot_2f", "transverse_rotate_2f", "tool_pivot_1f", "block_lift_2f"] {
        let off = relaxation_value(lowered(name, &options(false)), None);
        let on = relaxation_value(lowered(name, &options(true)), None);
        eprintln!("{name}: relaxation bound without the torque hull {off}, with it {on}");
        // every scene here has a plan: an infeasible relaxation (+∞) would be a hull cutting it off
        assert!(off.is_finite() && on.is_finite(), "{name}: relaxation {off} without, {on} with the hull");
        assert!(on >= off - tol(off), "{name}: {on} below {off}");
        if on > off + 1e-4 * off.abs().max(1.0) {
            tighter.push(name);
        }
    }
    assert!(tighter.contains(&"triangle_pivot_2f"), "not tighter on the triangle: {tighter:?}");
}

#[test]
fn the_rows_are_four_per_facet_and_one_sum_per_finger_and_step() {
    let scene = load("block_lift_2f");
    let count = |form: &FormulationOptions| {
        let cm = formulate(&scene, form).unwrap();
        let rows =
            cm.model.constraints().iter().filter(|c| c.name.as_deref().is_some_and(|n| n.starts_with("ct8f"))).count();
        let cols = cm.model.vars().iter().filter(|v| v.name.starts_with("ct8f")).count();
        (rows, cols, cm.handles)
    };
    let (rows, cols, h) = count(&options(true));
    let facets: usize = h.fingers.iter().flatten().map(|f| f.facets.len()).sum();
    let fingers: usize = h.fingers.iter().map(Vec::len).sum();
    assert!(facets > 0);
    assert_eq!(rows, 4 * facets + fingers);
    assert_eq!(cols, facets);
    assert_eq!(count(&options(false)).0, 0);
    let paper = FormulationOptions { torque: TorqueForm::Paper, ..options(true) };
    assert_eq!(count(&paper).0, 0, "the paper's form takes no torque hull");
}

/// Row by row on hand-built points of the 2-finger lift: with one facet active, every `ct8f` row
/// of that finger and step holds when `w = w_f = s·L_f` is the exact product, at the ends and the
/// middle of the facet's contact range and at the corners of its force range (the force limit's
/// among them, `L_f = L̄_f`); with the facet half on, its rows allow exactly the perspective of a
/// corner of the envelope (so they are scaled by the binary); with the facet off, a nonzero share
/// violates a row.
#[test]
fn the_rows_hold_at_exact_products_and_zero_the_share_off_contact() {
    check_rows_at_hand_built_points("block_lift_2f");
    // slanted facets: the force limit's corner lies beyond either ray weight's own bound, so a
    // wrong `L̄_f` (one ray's bound instead of their sum's) breaks a row there
    let corner_beyond = check_rows_at_hand_built_points("triangle_pivot_2f");
    assert!(corner_beyond > 0, "the triangle has no facet whose A_f exceeds both ray bounds");
}

/// The checks of [`the_rows_hold_at_exact_products_and_zero_the_share_off_contact`] on finger 0
/// at step 1 of `name`; returns how many facets have `A_f` above both ray weights' bounds.
fn check_rows_at_hand_built_points(name: &str) -> usize {
    let scene = load(name);
    let cm = formulate(&scene, &options(true)).unwrap();
    let (m, h) = (&cm.model, &cm.handles);
    let (t, c) = (1, 0);
    let fv = &h.fingers[t][c];
    let w = match fv.torque {
        mico_contact::formulation::TorqueVars::Body { w, .. } => w,
        ref other => panic!("not the body form: {other:?}"),
    };
    let prefix = format!("ct8f[{c}][{t}]");
    let rows: Vec<_> =
        m.constraints().iter().filter(|r| r.name.as_deref().is_some_and(|n| n.starts_with(&prefix))).collect();
    assert_eq!(rows.len(), 4 * fv.facets.len() + 1);
    let (mut checked, mut corner_beyond) = (0, 0);
    for v in &fv.facets {
        let (lo, hi) = v.s_range;
        let len = scene.object().facet(v.facet).length();
        let w_f = m.var_by_name(&format!("{prefix}[{}]", v.facet)).expect("the facet's share");
        let (a1_max, a2_max) = (m.var(v.alpha1).ub, m.var(v.alpha2).ub);
        // the force limit's corner α₁ + α₂ = A_f (L_f = L̄_f), where the second pair of rows binds
        let a_sum = v.alpha_sum_max;
        let corner1 = (a1_max.min(a_sum), a_sum - a1_max.min(a_sum));
        let corner2 = (a_sum - a2_max.min(a_sum), a2_max.min(a_sum));
        for (a1, a2) in [corner1, corner2] {
            assert!(a1 <= a1_max + 1e-12 && a2 <= a2_max + 1e-12, "facet {}: A_f above α's bounds", v.facet);
        }
        for s in [lo, 0.5 * (lo + hi), hi] {
            for (a1, a2) in [(0.0, 0.0), (a1_max, 0.0), (0.0, a2_max), (0.5 * a1_max, 0.5 * a2_max), corner1, corner2] {
                if a1 + a2 > v.alpha_sum_max + 1e-12 {
                    continue; // outside the facet's force set (ct4)
                }
                let mut x = vec![0.0; m.vars().len()];
                let product = s * len * (a1 + a2);
                for (var, value) in
                    [(v.contact, 1.0), (v.s, s), (v.alpha1, a1), (v.alpha2, a2), (w_f, product), (w, product)]
                {
                    x[var.index()] = value;
                }
                for r in &rows {
                    assert!(r.violation(&x) <= 1e-9, "{:?} at s {s}, α ({a1}, {a2}): {}", r.name, r.violation(&x));
                }
                checked += 1;
            }
        }
        // half on (T_f = ½, the relaxation's perspective of a corner (s, L̄_f)): the share's own rows
        // allow exactly ½·s·L̄_f there, so they are scaled by T_f, not written for T_f = 1
        let own: Vec<_> = rows
            .iter()
            .filter(|r| r.name.as_deref().is_some_and(|n| n.starts_with(&format!("{prefix}[{}]", v.facet))))
            .collect();
        assert_eq!(own.len(), 4);
        let (a1, a2) = (0.5 * corner1.0, 0.5 * corner1.1);
        for s in [lo, hi] {
            let at = |share: f64| {
                let mut x = vec![0.0; m.vars().len()];
                for (var, value) in [(v.contact, 0.5), (v.s, 0.5 * s), (v.alpha1, a1), (v.alpha2, a2), (w_f, share)] {
                    x[var.index()] = value;
                }
                own.iter().map(|r| r.violation(&x)).fold(0.0, f64::max)
            };
            let exact = 0.5 * s * len * a_sum;
            assert!(at(exact) <= 1e-9, "facet {}: ½ on at s {s}: {}", v.facet, at(exact));
            let off_by = 0.25 * (hi - lo) * len * a_sum;
            let wrong = if s == lo { exact + off_by } else { exact - off_by };
            assert!(at(wrong) > 1e-6, "facet {}: ½ on at s {s}, a share {wrong} beside {exact} holds", v.facet);
        }
        // off contact (T_f = 0, s_f = 0, α = 0) the share must be 0
        let mut x = vec![0.0; m.vars().len()];
        x[w_f.index()] = 0.1;
        x[w.index()] = 0.1;
        assert!(rows.iter().any(|r| r.violation(&x) > 1e-3), "facet {}: a share without contact holds", v.facet);
        if a_sum > a1_max.max(a2_max) * (1.0 + 1e-9) {
            corner_beyond += 1;
        }
    }
    assert!(checked >= 3 * fv.facets.len(), "{name}: {checked} points");
    corner_beyond
}

/// `--print-bounds`' torque hull table: one line per facet share, naming the share's column and
/// its facet's binary, with the contact range and force range the share's rows were built from
/// (read back from the `hi` and `lo2` rows' coefficients), and facets whose binary the reach
/// bounds fixed at 0 marked; no table without the hull.
#[test]
fn the_bounds_table_lists_every_share_with_the_ranges_of_its_rows() {
    for name in ["block_pivot_2f", "wall_push_pivot_lift_2f"] {
        let scene = load(name);
        assert!(torque_hull_table(&formulate(&scene, &options(false)).unwrap()).is_none(), "{name}");
        let cm = formulate(&scene, &options(true)).unwrap();
        let m = &cm.model;
        let table = torque_hull_table(&cm).expect("a table with the hull on");
        let mut listed = 0;
        for fv in cm.handles.fingers.iter().flatten() {
            let shares = match &fv.torque {
                mico_contact::formulation::TorqueVars::Body { shares, .. } => shares.clone(),
                other => panic!("not the body form: {other:?}"),
            };
            assert_eq!(shares.len(), fv.facets.len(), "{name}: one share per allowed facet");
            for (sh, v) in shares.iter().zip(&fv.facets) {
                let share = &m.var(sh.w).name;
                let row = |suffix: &str| {
                    let n = format!("{share}{suffix}");
                    m.constraints().iter().find(|r| r.name.as_deref() == Some(n.as_str())).expect("the share's row")
                };
                let coef = |r: &mico_dsl::LinearConstraint, x: mico_dsl::Var| {
                    r.expr.terms.iter().filter(|(y, _)| *y == x).map(|(_, a)| *a).sum::<f64>()
                };
                // hi: w_f ≤ hi·L_f, so α₁'s coefficient is −hi·|e_f|; lo2: its s coefficient is −L̄_f
                let len = scene.object().facet(v.facet).length();
                let hi = -coef(row("hi"), v.alpha1) / len;
                let l_max = -coef(row("lo2"), v.s);
                assert!((hi - v.s_range.1).abs() < 1e-12 && (l_max - sh.l_max).abs() < 1e-12, "{name} {share}");
                let line = table.lines().find(|l| l.split_whitespace().next() == Some(share.as_str())).expect("listed");
                assert!(line.contains(&m.var(v.contact).name), "{line}");
                assert!(line.contains(&format!("[{:.5e}, {:.5e}]", v.s_range.0, v.s_range.1)), "{line}");
                assert!(line.contains(&format!("[0, {:.5e}]", sh.l_max)), "{line}");
                assert_eq!(line.contains("unreachable"), m.var(v.contact).ub == 0.0, "{line}");
                listed += 1;
            }
        }
        assert!(table.starts_with(&format!("torque hull envelopes ({listed})\n")), "{name}: {table}");
        assert_eq!(table.lines().count(), listed + 2, "{name}: a title, a header and one line per share");
    }
}
