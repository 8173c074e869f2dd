//! The cuts implied by CT3, CT5 and CT7 (`FormulationOptions::region_cuts`,
//! `FormulationOptions::transition_cuts`): every integer point of the model meets them, so the
//! optima found without them satisfy every cut row and every combination gives the same verdict
//! and optimum; their relaxation is strictly tighter on the sagittal wall scene, whose root
//! squeezed the block with both fingers at every step.

use crate::common;

#[cfg(feature = "clarabel")]
use crate::common::relaxation_value;
use crate::common::{load, lowered};
use mico_backends::{BackendKind, SolveOptions};
use mico_contact::formulation::{formulate, FormulationOptions};
use mico_contact::planner::{plan, Plan, PlanOptions};
use mico_contact::solution::Status;
use std::time::Duration;

/// Per-solve time limit of these tests (only keeps a stuck solve from stalling them).
const TIME_LIMIT: Duration = Duration::from_secs(20);

/// Scenes that branch (2-finger pivots and the rotation) or end infeasible, decided within the
/// limit in a debug build with or without the cuts.
const SCENES: &[&str] =
    &["block_pivot_2f", "triangle_pivot_2f", "transverse_rotate_2f", "block_pivot_1f", "tool_slide_1f"];

/// The prefixes of the cut rows' names.
const CUT_ROWS: &[&str] = &["ct7_f[", "ct7_n[", "ct5_x["];

fn options(region_cuts: bool, transition_cuts: bool) -> FormulationOptions {
    FormulationOptions { region_cuts, transition_cuts, ..FormulationOptions::default() }
}

fn solve(name: &str, backend: BackendKind, form: &FormulationOptions) -> Plan {
    let opts = PlanOptions {
        backend,
        solve: SolveOptions { time_limit: Some(TIME_LIMIT), ..common::solve_options() },
        formulation: form.clone(),
        ..common::plan_options()
    };
    let (r, x) = (form.region_cuts, form.transition_cuts);
    plan(&load(name), &opts).unwrap_or_else(|e| panic!("{name} on {backend} (region cuts {r}, transition {x}): {e}"))
}

#[test]
fn the_optima_found_without_the_cuts_satisfy_every_cut_row() {
    let mut checked = 0;
    for &name in SCENES.iter().chain(&["block_lift_2f", "transverse_push_curve_1f"]) {
        let p = solve(name, BackendKind::Bnb, &options(false, false));
        if p.solution.status != Status::Optimal {
            continue;
        }
        let values = p.report.values.as_ref().unwrap_or_else(|| panic!("{name}: no point"));
        // the same variables in the same order: the cuts add rows only
        let with = formulate(&load(name), &options(true, true)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(with.model.num_vars(), values.len(), "{name}");
        let cuts: Vec<_> = with
            .model
            .constraints()
            .iter()
            .filter(|c| c.name.as_deref().is_some_and(|n| CUT_ROWS.iter().any(|p| n.starts_with(p))))
            .collect();
        assert!(!cuts.is_empty(), "{name}: no cut rows");
        for c in &cuts {
            let v = c.violation(values);
            // the point meets the model's rows to the solver's tolerance; a cut row is a sum
            // of binaries, each within that tolerance of 0 or 1
            assert!(v <= 1e-6, "{name}: cut {:?} violated by {v} at the optimum found without it", c.name);
        }
        eprintln!("{name}: {} cut rows hold at {}", cuts.len(), common::brief(&p.solution));
        checked += 1;
    }
    assert!(checked >= 4, "only {checked} scenes solved to optimality");
}

#[test]
fn every_combination_gives_the_same_verdict_and_optimum() {
    let forms = [(false, false), (true, false), (false, true), (true, true)];
    let what = |&(r, x): &(bool, bool)| format!("region cuts {r} transition cuts {x}");
    let (compared, total) =
        common::compare_forms(SCENES, &forms, what, |name, backend, &(r, x)| solve(name, backend, &options(r, x)));
    assert!(compared + 3 >= total, "only {compared} of {total} pairs decided");
}

/// The continuous relaxation of the sagittal wall scene (T = 10): the region cuts lift its bound
/// (a maximised margin, so a negative cost) by more than 2% (measured: from -2099.8 to -1915.5,
/// 8.8%), and the transition cuts on top of them never lower it.
#[cfg(feature = "clarabel")]
#[test]
fn the_cuts_tighten_the_sagittal_walls_relaxation() {
    let name = "wall_push_pivot_lift_2f";
    let without = relaxation_value(lowered(name, &options(false, false)), None);
    let with = relaxation_value(lowered(name, &options(true, true)), None);
    let regions = relaxation_value(lowered(name, &options(true, false)), None);
    eprintln!("{name}: relaxation without the cuts {without}, with the region cuts {regions}, with both {with}");
    assert!(regions > without + 0.02 * without.abs(), "{without} -> {regions}");
    assert!(with >= regions - 1e-6 * with.abs(), "{regions} -> {with}");
}
