//! CT3 (facet point) and CT7 (regions) as disjunctions: the big-M and hull lowerings decide the
//! same scenes the same way, with the same optimum, on every compiled backend (each solve under
//! [`TIME_LIMIT`]); the hull's CT3 rows are the compact linear form
//! `p = Σ_f (T_f·a_f + s_f·e_f) + p₀`; and its relaxation bound is never below big-M's.

use crate::common::load;
use mico_backends::{BackendKind, SolveOptions, Status as BackendStatus};
use mico_contact::formulation::{formulate, FormulationOptions};
use mico_contact::planner::{plan, Plan, PlanOptions};
use mico_dsl::standard_form::ColumnOrigin;
use mico_dsl::{lower, DisjunctionLowering, LowerOptions, StandardForm};
use std::time::Duration;

/// Per-solve time limit of these tests.
const TIME_LIMIT: Duration = Duration::from_secs(8);

/// Scenes both lowerings decide well within the limit (block_lift_1f is infeasible).
const SCENES: &[&str] = &["block_slide_1f", "block_lift_2f", "block_lift_1f", "tool_pivot_1f"];

fn solve(name: &str, backend: BackendKind, disjunctions: DisjunctionLowering) -> Plan {
    let scene = load(name);
    let opts = PlanOptions {
        backend,
        solve: SolveOptions { time_limit: Some(TIME_LIMIT), ..crate::common::solve_options() },
        formulation: FormulationOptions { disjunctions, ..FormulationOptions::default() },
        ..crate::common::plan_options()
    };
    plan(&scene, &opts).unwrap_or_else(|e| panic!("{name} on {backend} ({disjunctions}): {e}"))
}

#[test]
fn both_lowerings_give_the_same_verdict_and_optimum() {
    let mut compared = 0;
    for &backend in &BackendKind::compiled() {
        for name in SCENES {
            let b = solve(name, backend, DisjunctionLowering::BigM);
            let h = solve(name, backend, DisjunctionLowering::Hull);
            let (bs, hs) = (&b.solution, &h.solution);
            eprintln!("{name} {backend}: bigm {}; hull {}", crate::common::brief(bs), crate::common::brief(hs));
            if crate::common::same_outcome(&format!("{name} on {backend}, bigm vs hull"), bs, hs) {
                compared += 1;
            }
        }
    }
    // not vacuous: most pairs decide (they take 0.01–8 s in a debug build; a loaded machine may
    // push one or two bnb solves of block_lift_2f past the limit)
    let total = SCENES.len() * BackendKind::compiled().len();
    assert!(compared + 2 >= total, "only {compared} of {total} pairs decided");
}

fn lowered(name: &str, disjunctions: DisjunctionLowering) -> (StandardForm, mico_contact::formulation::ContactModel) {
    let scene = load(name);
    let cm = formulate(&scene, &FormulationOptions { disjunctions, ..FormulationOptions::default() }).unwrap();
    (lower(&cm.model, &LowerOptions::default()).unwrap().form, cm)
}

#[test]
fn the_hull_of_ct3_is_the_compact_linear_form() {
    let name = "tool_pivot_1f";
    let scene = load(name);
    let (form, cm) = lowered(name, DisjunctionLowering::Hull);
    let col = |n: &str| form.columns.iter().position(|c| c.name == n).unwrap_or_else(|| panic!("no column {n}"));
    let ws = scene.fingers().workspace;
    // no big-M row is left in CT3 or CT7
    assert!(!form.rows.iter().any(|r| r.name.starts_with("ct3_p") && r.name.ends_with("_ub")));
    assert!(!form.rows.iter().any(|r| r.name.starts_with("ct7[") && r.name.ends_with("_ub")));
    for (t, fingers) in cm.handles.fingers.iter().enumerate() {
        for (c, fv) in fingers.iter().enumerate() {
            // only p is disaggregated (s_f is local to its facet): one copy per facet and a free one
            let d = format!("ct3[{c}][{t}]");
            let copies: Vec<&str> = form
                .columns
                .iter()
                .filter(|k| {
                    matches!(k.origin, ColumnOrigin::DisjunctionCopy { .. }) && k.name.starts_with(&format!("{d}_"))
                })
                .map(|k| k.name.as_str())
                .collect();
            assert_eq!(copies.len(), 2 * (fv.facets.len() + 1), "{copies:?}");
            // p_x = Σ_f p_x^f + p_x^0, and p_x^f = T_f·a_f,x + s_f·e_f,x
            let px = form.columns[fv.px.index()].name.clone();
            let sum = form.rows.iter().find(|r| r.name == format!("{d}_sum_{px}")).unwrap();
            assert_eq!(sum.coeffs.len(), fv.facets.len() + 2);
            for (k, v) in fv.facets.iter().enumerate() {
                let facet = scene.world_facet(t, v.facet);
                let copy = col(&format!("{d}_a{k}_{px}"));
                let row = form.rows.iter().find(|r| r.name == format!("ct3_p[{c}][{t}][{}]x_h", v.facet)).unwrap();
                let mut want = vec![
                    (copy, 1.0),
                    (v.s.index(), -(facet.end.x - facet.start.x)),
                    (v.contact.index(), -facet.start.x),
                ];
                want.retain(|t| t.1 != 0.0);
                want.sort_by_key(|t| t.0);
                assert_eq!(row.coeffs, want, "{}", row.name);
                assert_eq!((row.lb, row.ub), (0.0, 0.0));
            }
            // the free copy lies in (1 − Σ T_f)·box of p, the workspace (or within it, after propagation)
            let hi = form.columns[fv.px.index()].ub;
            assert!(hi <= ws.max.x + 1e-9);
            let free = form.rows.iter().find(|r| r.name == format!("{d}_free_hi_{px}")).unwrap();
            assert_eq!(free.ub, hi);
            for v in &fv.facets {
                assert!(free.coeffs.contains(&(v.contact.index(), hi)), "{}", free.name);
            }
        }
    }
}

/// The relaxation (integrality dropped) of the hull model is at least as tight as big-M's.
#[cfg(feature = "clarabel")]
#[test]
fn the_hull_relaxation_bound_is_never_below_big_m() {
    let opts = SolveOptions { time_limit: Some(TIME_LIMIT), ..crate::common::solve_options() };
    let bnb = BackendKind::Bnb.instance().unwrap();
    for name in SCENES {
        let mut bounds = Vec::new();
        for l in [DisjunctionLowering::BigM, DisjunctionLowering::Hull] {
            let (mut form, _) = lowered(name, l);
            for c in &mut form.columns {
                c.integer = false;
            }
            let r = bnb.solve(&form, &opts).unwrap();
            let v = match r.status {
                BackendStatus::Optimal => r.objective.unwrap(),
                BackendStatus::Infeasible => f64::INFINITY,
                other => panic!("{name} {l}: relaxation {other}"),
            };
            bounds.push(v);
        }
        eprintln!("{name}: relaxation bound bigm {} hull {}", bounds[0], bounds[1]);
        assert!(bounds[1] >= bounds[0] - 1e-6 * bounds[0].abs().max(1.0), "{name}: {bounds:?}");
    }
}

/// The 2-finger scenes on `bnb`: the hull lowering keeps big-M's verdict and optimum. Not on
/// HiGHS: HiGHS 1.16 reports the hull model of `triangle_pivot_2f` infeasible, although the
/// same model with its binaries fixed at `bnb`'s optimum is feasible to HiGHS itself (a HiGHS
/// bug, reproduced on the written MPS file with HiGHS alone; BENCHMARKS.md, "Torque form,
/// disjunction lowering and symmetry at the current defaults").
#[test]
fn both_lowerings_agree_on_the_two_finger_scenes_on_bnb() {
    if !BackendKind::Bnb.is_compiled() {
        return;
    }
    let mut compared = 0;
    let scenes = ["triangle_pivot_2f", "block_pivot_2f", "transverse_rotate_2f"];
    for name in scenes {
        let b = solve(name, BackendKind::Bnb, DisjunctionLowering::BigM);
        let h = solve(name, BackendKind::Bnb, DisjunctionLowering::Hull);
        let (bs, hs) = (&b.solution, &h.solution);
        eprintln!("{name} bnb: bigm {}; hull {}", crate::common::brief(bs), crate::common::brief(hs));
        compared += usize::from(crate::common::same_outcome(&format!("{name} on bnb, bigm vs hull"), bs, hs));
    }
    // each takes at most a few seconds in a debug build; one may reach the limit on a loaded machine
    assert!(compared + 1 >= scenes.len(), "only {compared} of {} pairs decided", scenes.len());
}
