//! The force hull (per-facet force limit and friction margin, `FormulationOptions::force_hull`)
//! and the force cost per facet (`ForceCost::Facet`, on/off squares): neither changes an
//! integer-feasible point's cost, so every combination gives the same verdict and optimum, and
//! the same value once the binaries are fixed; the hull's relaxation is never weaker than the
//! paper's rows on the finger's total force, and strictly tighter where opposite facets can
//! cancel their forces.

use crate::common;

#[cfg(feature = "clarabel")]
use crate::common::relaxation_value;
use crate::common::{load, lowered};
use mico_backends::{BackendKind, SolveOptions};
use mico_contact::formulation::{ForceCost, FormulationOptions};
use mico_contact::planner::{plan, Plan, PlanOptions};
use mico_contact::solution::Status;
use mico_dsl::StandardForm;
use std::time::Duration;

/// Per-solve time limit of these tests.
const TIME_LIMIT: Duration = Duration::from_secs(10);

/// Scenes both forms decide well within the limit in a debug build (block_lift_1f is infeasible).
const SCENES: &[&str] = &["block_slide_1f", "block_lift_1f", "block_lift_2f", "transverse_push_curve_1f"];

/// The formulation with the hull on or off and the force cost per facet or on the total.
fn options(force_hull: bool, force_cost: ForceCost) -> FormulationOptions {
    FormulationOptions { force_hull, force_cost, ..FormulationOptions::default() }
}

fn solve(name: &str, backend: BackendKind, form: &FormulationOptions) -> Plan {
    let scene = load(name);
    let opts = PlanOptions {
        backend,
        solve: SolveOptions { time_limit: Some(TIME_LIMIT), ..crate::common::solve_options() },
        formulation: form.clone(),
        ..crate::common::plan_options()
    };
    let (h, c) = (form.force_hull, form.force_cost);
    plan(&scene, &opts).unwrap_or_else(|e| panic!("{name} on {backend} (force hull {h}, cost {c}): {e}"))
}

fn relative_tol(v: f64) -> f64 {
    1e-6 * v.abs().max(1.0)
}

#[test]
fn every_form_gives_the_same_verdict_and_optimum() {
    // the hull with the cost per facet, the paper's rows with the paper's cost, and the hull with
    // the paper's cost
    let forms = [(true, ForceCost::Facet), (false, ForceCost::Total), (true, ForceCost::Total)];
    let what = |&(h, c): &(bool, ForceCost)| format!("hull {h} cost {c}");
    let (compared, total) =
        common::compare_forms(SCENES, &forms, what, |name, backend, &(h, c)| solve(name, backend, &options(h, c)));
    assert!(compared + 2 >= total, "only {compared} of {total} pairs decided");
}

/// Every scene of the problem set: the hull's relaxation bound is never below the paper rows',
/// and on the 2-finger scenes, where a fractional finger can push on opposite facets at once, it
/// is strictly above it (by more than 1% of the bound on the block pivot).
#[cfg(feature = "clarabel")]
#[test]
fn the_hull_relaxation_is_never_weaker_and_tighter_with_two_fingers() {
    let mut tighter = Vec::new();
    for entry in std::fs::read_dir(common::scenes_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        // the paper's cost on both sides: this compares the rows
        let on = relaxation_value(lowered(&name, &options(true, ForceCost::Total)), None);
        let off = relaxation_value(lowered(&name, &options(false, ForceCost::Total)), None);
        eprintln!("{name}: relaxation bound with the hull {on}, with the paper rows {off}");
        assert!(on >= off - relative_tol(off), "{name}: hull {on} below {off}");
        if on > off + 1e-3 * off.abs().max(1.0) {
            tighter.push(name.clone());
        }
        if name == "block_pivot_2f" {
            assert!(on - off > 0.01 * off.abs(), "{name}: hull {on} not 1% above {off}");
        }
    }
    for name in ["block_lift_2f", "block_pivot_2f", "triangle_pivot_2f", "transverse_rotate_2f"] {
        assert!(tighter.iter().any(|n| n == name), "{name} not tighter: {tighter:?}");
    }
}

/// With every binary fixed at the optimal plan's values, the hull with the cost per facet and the
/// paper's form are the same convex problem: one facet carries the whole force, so the per-facet rows and squares
/// say what the rows and squares on the total say.
#[cfg(feature = "clarabel")]
#[test]
fn fixed_binaries_give_the_same_value_in_both_forms() {
    let hull = options(true, ForceCost::Facet);
    for name in ["block_lift_2f", "block_slide_1f"] {
        let p = solve(name, BackendKind::Bnb, &hull);
        assert_eq!(p.solution.status, Status::Optimal, "{name}");
        let form = lowered(name, &hull);
        let x = p.report.columns.as_ref().unwrap_or_else(|| panic!("{name}: no point"));
        let fix: Vec<(String, f64)> =
            form.columns.iter().zip(x).filter(|(c, _)| c.integer).map(|(c, &v)| (c.name.clone(), v.round())).collect();
        assert!(!fix.is_empty());
        let on = relaxation_value(form, Some(&fix));
        let off = relaxation_value(lowered(name, &options(false, ForceCost::Total)), Some(&fix));
        eprintln!(
            "{name}: fixed-binary value with the hull and cost per facet {on}, with the paper's rows and cost {off}"
        );
        assert!(on.is_finite(), "{name}: the optimum's assignment is infeasible");
        assert!((on - off).abs() <= 1e-5 * on.abs().max(1.0), "{name}: {on} vs {off}");
        let best = p.solution.objective.unwrap();
        assert!((on - best).abs() <= 1e-5 * best.abs().max(1.0), "{name}: fixed {on} vs optimum {best}");
    }
}

/// `auto` is the per-facet cost where the backend uses its perspective (HiGHS's cuts, `bnb`'s
/// cones); `formulate` alone reads it as the paper's.
#[test]
fn auto_force_cost_follows_the_backend() {
    assert_eq!(ForceCost::Auto.for_backend(BackendKind::Highs), ForceCost::Facet);
    assert_eq!(ForceCost::Auto.for_backend(BackendKind::Bnb), ForceCost::Facet);
    assert_eq!(ForceCost::Total.for_backend(BackendKind::Highs), ForceCost::Total);
    assert_eq!("facet".parse::<ForceCost>(), Ok(ForceCost::Facet));
    assert!("perspective".parse::<ForceCost>().unwrap_err().contains("expected `auto`, `total` or `facet`"));
    let on_off = |form: &StandardForm| form.objective.squares.terms.iter().filter(|t| t.on.is_some()).count();
    let auto = lowered("block_lift_2f", &FormulationOptions::default());
    let facet = lowered("block_lift_2f", &options(true, ForceCost::Facet));
    assert_eq!(on_off(&auto), 0);
    // two squares per facet, finger and step: 3 facets, 2 fingers, 5 steps
    assert_eq!(on_off(&facet), 2 * 3 * 2 * 5);
}
