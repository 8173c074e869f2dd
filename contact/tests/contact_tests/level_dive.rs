//! `bnb`'s level dive (`BnbSettings::level_dive`) on the planner: the 2-finger block lift's root
//! relaxation splits each finger evenly between two facets at every step; the level dive settles
//! the facets (step by step), then the regions, then the McCormick cells, one relaxation per
//! priority level, and finds
//! the optimum at the root with far fewer relaxations than the fractional dive. The optimum is
//! HiGHS's (an independent solver on the MILP with the cost's outer approximation), with the
//! heuristic on or off, and the plan passes the physics verifier. The last-level dive
//! (`BnbSettings::last_level_dive`) finds the 2-finger rotation's optimum at the root.

use crate::common::plan_with_bnb_settings;
use mico_backends::{BackendKind, BnbSettings, SolveReport};
use mico_contact::planner::Plan;
use mico_contact::solution::Status;
use std::time::Duration;

/// Per-solve time limit: the lift takes about 0.1 s (release) with the level dive and 0.5 s
/// without; the limit only keeps a stuck solve from stalling the tests.
const TIME_LIMIT: Duration = Duration::from_secs(60);

/// The library's `bnb` settings with the level dive on or off, and without c-MIR cuts (on in the
/// library and, since 2026-12-25, on the planner): the cuts take the lift's root relaxation to
/// within 3e-5 of the optimum, so that a rounding of the root point can decide it before the level
/// dive runs (BENCHMARKS.md, "c-MIR cuts in `bnb`"), and this test is about the level dive.
fn solve(backend: BackendKind, level_dive: bool) -> Plan {
    let bnb = BnbSettings { level_dive, mir_cuts: false, ..BnbSettings::default() };
    plan_with_bnb_settings("block_lift_2f", backend, bnb, TIME_LIMIT)
}

/// The Clarabel solves of a `bnb` report (its `relaxations: N Clarabel solves` note).
fn solves(r: &SolveReport) -> u64 {
    r.notes
        .iter()
        .find_map(|n| n.strip_prefix("relaxations: ")?.split(' ').next()?.parse().ok())
        .unwrap_or_else(|| panic!("no relaxation count in {:?}", r.notes))
}

/// The distinct branching priorities of a scene's integer columns (the level dive's levels).
fn priority_levels(name: &str) -> u64 {
    let form = crate::common::lowered(name, &mico_contact::formulation::FormulationOptions::default());
    let mut levels: Vec<i32> =
        form.columns.iter().zip(&form.priorities).filter(|(c, _)| c.integer).map(|(_, &p)| p).collect();
    levels.sort_unstable();
    levels.dedup();
    levels.len() as u64
}

fn found_by(r: &SolveReport, heuristic: &str) -> bool {
    r.notes.iter().any(|n| n.starts_with("incumbents found by:") && n.contains(heuristic))
}

#[test]
fn the_level_dive_decides_the_two_finger_lift_at_the_root() {
    if !BackendKind::Bnb.is_compiled() {
        return;
    }
    let on = solve(BackendKind::Bnb, true);
    let off = solve(BackendKind::Bnb, false);
    for (name, p) in [("on", &on), ("off", &off)] {
        assert_eq!(p.solution.status, Status::Optimal, "level dive {name}: {:?}", p.report.notes);
        let v = p.verification.as_ref().expect("an optimal plan is verified");
        assert!(v.passed(), "level dive {name}: the plan fails the verifier");
    }
    assert!(found_by(&on.report, "level dive"), "{:?}", on.report.notes);
    assert_eq!(on.report.nodes, 1, "{:?}", on.report.notes);
    let (s_on, s_off) = (solves(&on.report), solves(&off.report));
    eprintln!("Clarabel solves: level dive {s_on}, without {s_off}");
    // root, one relaxation per priority level (the facets of each step, the regions, the
    // cells) and the fixed-integer QP
    let levels = priority_levels("block_lift_2f");
    assert!(s_on <= levels + 2 && s_on < s_off, "level dive {s_on} solves ({levels} levels), without {s_off}");
    let (a, b) = (on.solution.objective.unwrap(), off.solution.objective.unwrap());
    assert!((a - b).abs() <= 1e-6 * a.abs().max(1.0), "with {a}, without {b}");
    if BackendKind::Highs.is_compiled() {
        let h = solve(BackendKind::Highs, true);
        assert_eq!(h.solution.status, Status::Optimal, "{:?}", h.report.notes);
        let c = h.solution.objective.unwrap();
        assert!((a - c).abs() <= 1e-6 * a.abs().max(1.0), "bnb {a}, HiGHS {c}");
    }
}

/// The 2-finger in-place rotation: the level dive settles the facets at bound −1130.2406 (the
/// root's is −1130.46), then loses 3.3 in the McCormick cells, more than the facets lost. The last-level dive settles the cells again by the
/// fractional dive (one column per relaxation, or a flat-bound batch) and finds the optimum at the root; without it the tree finds it later (30 nodes
/// against 15 in a release build, BENCHMARKS.md).
#[test]
fn the_last_level_dive_finds_the_rotation_optimum_at_the_root() {
    if !BackendKind::Bnb.is_compiled() {
        return;
    }
    // the planner's settings without c-MIR cuts: over the cut rows the last-level dive does not
    // fire on this scene (its incumbents come from the fractional dive and rounding; 3 nodes
    // with the cuts or without, `mico bench --backends bnb --mir-cuts on|off`, 2026-12-25)
    let settings = |last_level_dive: bool| BnbSettings {
        last_level_dive,
        mir_cuts: false,
        ..mico_contact::planner::planner_bnb_settings()
    };
    let on = plan_with_bnb_settings("transverse_rotate_2f", BackendKind::Bnb, settings(true), TIME_LIMIT);
    let off = plan_with_bnb_settings("transverse_rotate_2f", BackendKind::Bnb, settings(false), TIME_LIMIT);
    for (name, p) in [("on", &on), ("off", &off)] {
        assert_eq!(p.solution.status, Status::Optimal, "last-level dive {name}: {:?}", p.report.notes);
    }
    assert!(settings(true).coefficient_tightening && mico_contact::planner::planner_bnb_settings().last_level_dive);
    let fired = |r: &SolveReport| r.notes.iter().any(|n| n.starts_with("level dive: its last level lost more bound"));
    assert!(fired(&on.report) && found_by(&on.report, "last-level dive"), "{:?}", on.report.notes);
    assert!(!fired(&off.report) && !found_by(&off.report, "last-level dive"), "{:?}", off.report.notes);
    let (a, b) = (on.solution.objective.unwrap(), off.solution.objective.unwrap());
    assert!((a - b).abs() <= 1e-6 * a.abs().max(1.0), "with {a}, without {b}");
    eprintln!("nodes: last-level dive {}, without {}", on.report.nodes, off.report.nodes);
    assert!(on.report.nodes < off.report.nodes, "{} nodes against {}", on.report.nodes, off.report.nodes);
    if BackendKind::Highs.is_compiled() {
        let h = plan_with_bnb_settings("transverse_rotate_2f", BackendKind::Highs, settings(true), TIME_LIMIT);
        assert_eq!(h.solution.status, Status::Optimal, "{:?}", h.report.notes);
        let c = h.solution.objective.unwrap();
        assert!((a - c).abs() <= 1e-6 * a.abs().max(1.0), "bnb {a}, HiGHS {c}");
    }
}
