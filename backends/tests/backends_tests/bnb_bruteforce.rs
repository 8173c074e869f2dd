//! Brute force: on a few hundred small random MIQPs (seeded, at most 10 binaries, some
//! infeasible by construction) the `bnb` optimum equals the best over all binary assignments,
//! each solved as a Clarabel QP; infeasible instances are reported infeasible; every returned
//! point passes the model check.
#![cfg(feature = "clarabel")]

use crate::bnb_common;

use crate::bnb_common::{close, enumerate, random_instance};
use mico_backends::{solve_model, BackendKind, SolveOptions, Status};
use mico_dsl::{lower, LowerError, LowerOptions};

/// Instance `seed`: at most 10 binaries and 4 continuous columns, sizes drawn from the seed.
fn seeded_instance(seed: u64) -> bnb_common::Instance {
    let mut rng = bnb_common::Rng::new(seed ^ 0xABCD);
    let nb = 1 + rng.below(10);
    let nc = 1 + rng.below(4);
    random_instance(seed, nb, nc, 0.15)
}

/// Solves instance `seed` with `opts` and compares with the enumeration. Returns the status.
fn check_instance(seed: u64, opts: &SolveOptions) -> Status {
    check_model(seed, &seeded_instance(seed), opts).status
}

/// [`check_instance`] on a given instance; returns the report.
fn check_model(seed: u64, inst: &bnb_common::Instance, opts: &SolveOptions) -> mico_backends::SolveReport {
    let m = &inst.model;
    let expected = match lower(m, &LowerOptions::plain()) {
        Ok(l) => enumerate(&l.form).map(|v| l.form.user_objective(v)),
        Err(LowerError::Infeasible { .. }) => None,
        Err(e) => panic!("seed {seed}: lowering failed: {e}"),
    };
    if inst.infeasible_by_construction {
        assert!(expected.is_none(), "seed {seed}: constructed infeasible but enumeration found {expected:?}");
    }
    let r = solve_model(m, BackendKind::Bnb, &LowerOptions::default(), opts).unwrap();
    match expected {
        None => {
            assert_eq!(r.status, Status::Infeasible, "seed {seed}: {:?} {:?}", r.objective, r.notes);
            assert!(r.values.is_none());
        }
        Some(best) => {
            assert_eq!(r.status, Status::Optimal, "seed {seed}: {:?}", r.notes);
            let got = r.objective.unwrap();
            assert!(close(got, best, 1e-6), "seed {seed}: bnb {got} vs enumeration {best} ({:?})", r.notes);
            let check = r.check.as_ref().unwrap();
            assert!(check.passes_relaxed(1e-6), "seed {seed}: {}", check.summary());
            assert!((check.objective - got).abs() <= 1e-9 * got.abs().max(1.0));
            let bound = r.bound.unwrap();
            let sense_ok = match m.objective().sense {
                mico_dsl::Sense::Minimize => bound <= got + 1e-9 * got.abs().max(1.0),
                mico_dsl::Sense::Maximize => bound >= got - 1e-9 * got.abs().max(1.0),
            };
            assert!(sense_ok, "seed {seed}: bound {bound} on the wrong side of {got}");
            // and close to it: an optimal answer proves its value (a bound stuck at a constant,
            // e.g. a part of the tree closed with a made-up bound, fails here)
            assert!(
                (bound - got).abs() <= 1e-5 * got.abs().max(1.0),
                "seed {seed}: bound {bound} far from the optimum {got} ({:?})",
                r.notes
            );
        }
    }
    r
}

/// The same instances as feasibility problems (a constant objective): `bnb` is feasible exactly
/// where the enumeration is, and an optimal answer's bound is the constant itself, not an
/// interior-point value a little below it.
#[test]
fn constant_objectives_match_enumeration_with_the_constant_as_bound() {
    let opts = crate::solve_options();
    let (mut optimal, mut infeasible) = (0, 0);
    for seed in 0..150u64 {
        let mut inst = seeded_instance(seed);
        // both senses, so that the constant's sign in the minimisation form is exercised
        if seed % 2 == 0 {
            inst.model.minimize(2.5).unwrap();
        } else {
            inst.model.maximize(2.5).unwrap();
        }
        let r = check_model(seed, &inst, &opts);
        match r.status {
            Status::Optimal => {
                optimal += 1;
                assert_eq!((r.objective, r.bound), (Some(2.5), Some(2.5)), "seed {seed}: {:?}", r.notes);
            }
            Status::Infeasible => infeasible += 1,
            s => panic!("seed {seed}: {s}"),
        }
    }
    assert!(optimal > 50 && infeasible > 10, "{optimal} optimal, {infeasible} infeasible");
}

#[test]
fn random_miqps_match_enumeration() {
    let opts = crate::solve_options();
    let (mut optimal, mut infeasible) = (0, 0);
    for seed in 0..300u64 {
        match check_instance(seed, &opts) {
            Status::Optimal => optimal += 1,
            Status::Infeasible => infeasible += 1,
            s => panic!("seed {seed}: {s}"),
        }
    }
    // the generator makes both kinds
    assert!(optimal > 150 && infeasible > 20, "{optimal} optimal, {infeasible} infeasible");
}

/// Instances `seeds` solved with `with` and `without` a setting, both against the enumeration
/// (optimal values, infeasibility, bounds, the same status); no note of the `without` solves
/// mentions `marker`. `inspect` sees the notes of each `with` solve.
fn setting_keeps_every_optimum(
    seeds: std::ops::Range<u64>,
    with: &SolveOptions,
    without: &SolveOptions,
    marker: &str,
    mut inspect: impl FnMut(u64, &[String]),
) {
    for seed in seeds {
        let status_without = check_instance(seed, without);
        let status_with = check_instance(seed, with);
        assert_eq!(status_without, status_with, "seed {seed}");
        let inst = seeded_instance(seed);
        let r = solve_model(&inst.model, BackendKind::Bnb, &LowerOptions::default(), with).unwrap();
        inspect(seed, &r.notes);
        let r = solve_model(&inst.model, BackendKind::Bnb, &LowerOptions::default(), without).unwrap();
        assert!(r.notes.iter().all(|n| !n.contains(marker)), "seed {seed}: `{marker}` without the setting");
    }
}

/// The number of column bounds reduced-cost tightening narrowed, read from a report's notes
/// (`None` when the search did not run, e.g. an instance decided by presolve).
fn reduced_cost_fixings(notes: &[String]) -> Option<u64> {
    let prefix = "reduced-cost tightening: ";
    let note = notes.iter().find_map(|n| n.strip_prefix(prefix))?;
    Some(note.split_whitespace().next().and_then(|w| w.parse().ok()).expect("a count"))
}

#[test]
fn reduced_cost_tightening_keeps_every_optimum_and_fires() {
    // both settings against the enumeration; the tightening must actually narrow bounds on
    // some instances, or this test would not exercise it
    let on = crate::solve_options();
    assert!(on.bnb.reduced_cost_tightening, "on by default");
    let mut off = crate::solve_options();
    off.bnb.reduced_cost_tightening = false;
    let mut fixings = 0;
    let mut instances_with_fixings = 0;
    setting_keeps_every_optimum(300..420, &on, &off, "reduced-cost tightening", |_, notes| {
        let n = reduced_cost_fixings(notes).unwrap_or(0);
        fixings += n;
        instances_with_fixings += u64::from(n > 0);
    });
    assert!(instances_with_fixings >= 5, "{fixings} fixings on {instances_with_fixings} instances");
}

#[test]
fn with_a_large_gap_the_bound_stays_below_the_enumerated_optimum() {
    // a loose gap prunes early, and the parts reduced-cost tightening cuts away are then far
    // from the incumbent: their bounds must stay in the global bound for it to be valid
    let opts = SolveOptions { rel_gap: 0.3, ..crate::solve_options() };
    let mut tightened = 0;
    for seed in 420..560u64 {
        let inst = seeded_instance(seed);
        let Ok(l) = lower(&inst.model, &LowerOptions::plain()) else { continue };
        let Some(best) = enumerate(&l.form).map(|v| l.form.user_objective(v)) else { continue };
        let r = solve_model(&inst.model, BackendKind::Bnb, &LowerOptions::default(), &opts).unwrap();
        assert_eq!(r.status, Status::Optimal, "seed {seed}: {:?}", r.notes);
        let (got, bound) = (r.objective.unwrap(), r.bound.unwrap());
        // the bound is a rigorous one (rounding only); the point is as accurate as the solves
        let slack = 1e-9 * best.abs().max(1.0);
        let accuracy = 1e-6 * best.abs().max(1.0);
        match inst.model.objective().sense {
            mico_dsl::Sense::Minimize => {
                assert!(bound <= best + slack, "seed {seed}: bound {bound} above the optimum {best} ({:?})", r.notes);
                assert!(got >= best - accuracy, "seed {seed}: {got} below the optimum {best}");
            }
            mico_dsl::Sense::Maximize => {
                assert!(bound >= best - slack, "seed {seed}: bound {bound} below the optimum {best} ({:?})", r.notes);
                assert!(got <= best + accuracy, "seed {seed}: {got} above the optimum {best}");
            }
        }
        tightened += u64::from(reduced_cost_fixings(&r.notes).unwrap_or(0) > 0);
    }
    assert!(tightened >= 5, "the tightening fired on {tightened} instances");
}

#[test]
fn at_the_default_gap_every_backend_answers_within_it_of_the_enumerated_optimum() {
    // the library's own default (HiGHS's and Gurobi's 1e-4): a decided solve's point lies within
    // that fraction of the optimum, and its bound on the optimum's side of it
    let opts = SolveOptions::default();
    assert_eq!(opts.rel_gap, mico_backends::DEFAULT_REL_GAP);
    for kind in [BackendKind::Bnb, BackendKind::Highs].into_iter().filter(|k| k.is_compiled()) {
        let mut decided = 0;
        for seed in 0..120u64 {
            let inst = seeded_instance(seed);
            let Ok(l) = lower(&inst.model, &LowerOptions::plain()) else { continue };
            let Some(best) = enumerate(&l.form).map(|v| l.form.user_objective(v)) else { continue };
            let r = match solve_model(&inst.model, kind, &LowerOptions::default(), &opts) {
                // HiGHS's tangent cuts need bounded squares (its documented limit)
                Err(mico_backends::BackendError::Unsupported { .. }) if kind == BackendKind::Highs => continue,
                r => r.unwrap(),
            };
            assert_eq!(r.status, Status::Optimal, "{kind} seed {seed}: {:?}", r.notes);
            let (got, bound) = (r.objective.unwrap(), r.bound.unwrap());
            // the enumeration's optimum is as accurate as Clarabel's gap tolerance (1e-8): the
            // bound may pass it by that much; the point is as accurate as the solves
            let (slack, accuracy) = (1e-8 * best.abs().max(1.0), 1e-6 * best.abs().max(1.0));
            let allowed = (opts.rel_gap * best.abs()).max(opts.abs_gap) + accuracy;
            let (worse, bound_past) = match inst.model.objective().sense {
                mico_dsl::Sense::Minimize => (got - best, bound - best),
                mico_dsl::Sense::Maximize => (best - got, best - bound),
            };
            assert!(bound_past <= slack, "{kind} seed {seed}: bound {bound} past the optimum {best} (point {got})");
            assert!(
                worse >= -accuracy && worse <= allowed,
                "{kind} seed {seed}: {got} against the optimum {best} (allowed {allowed:e})"
            );
            decided += 1;
        }
        assert!(decided >= 40, "{kind}: {decided} instances compared");
    }
}

/// The counts of a report's `root probing:` note: (binaries fixed, bound changes); `None`
/// without the note (probing off, or the problem decided before it).
fn probing_counts(notes: &[String]) -> Option<(u64, u64)> {
    let note = notes.iter().find_map(|n| n.strip_prefix("root probing: "))?;
    let count = |after: &str| -> u64 {
        let head = note.split(after).next().expect("the field");
        head.rsplit(' ').next().and_then(|w| w.parse().ok()).expect("a count")
    };
    Some((count(" binary(ies) fixed"), count(" bound change(s)")))
}

#[test]
fn root_probing_keeps_every_optimum_and_fires() {
    // both settings against the enumeration; probing must fix or narrow something on some
    // instances (and prove some infeasible), or this test would not exercise it
    let on = crate::solve_options();
    assert!(on.bnb.probing, "on by default");
    let mut off = crate::solve_options();
    off.bnb.probing = false;
    let (mut fixed, mut tightened, mut proved) = (0, 0, 0);
    setting_keeps_every_optimum(560..650, &on, &off, "root probing", |_, notes| {
        if let Some((f, t)) = probing_counts(notes) {
            fixed += u64::from(f > 0);
            tightened += u64::from(t > 0);
        }
        proved += u64::from(notes.iter().any(|n| n.starts_with("infeasible by root probing")));
    });
    assert!(fixed >= 5 && tightened >= 5 && proved >= 1, "fixed on {fixed}, tightened on {tightened}, proved {proved}");
}

/// The two counts of a report's note starting with `prefix`: its first word and its fifth
/// (`N binary coefficient(s) in R row(s)`, `C candidate(s) from probing, A added`); `None`
/// without the note.
fn note_counts(notes: &[String], prefix: &str) -> Option<(u64, u64)> {
    Some((note_count(notes, prefix, 0)?, note_count(notes, prefix, 4)?))
}

/// The number at word `word` (from 0) of a report's note starting with `prefix`; `None`
/// without the note.
fn note_count(notes: &[String], prefix: &str, word: usize) -> Option<u64> {
    let note = notes.iter().find_map(|n| n.strip_prefix(prefix))?;
    Some(note.split(' ').nth(word).and_then(|w| w.parse().ok()).expect("a count"))
}

#[test]
fn coefficient_tightening_keeps_every_optimum_and_fires() {
    // the tightening must change coefficients on some instances, or this test would not
    // exercise it
    let on = crate::solve_options();
    assert!(on.bnb.coefficient_tightening, "on by default");
    let mut off = crate::solve_options();
    off.bnb.coefficient_tightening = false;
    let mut fired = 0;
    setting_keeps_every_optimum(650..740, &on, &off, "coefficient tightening", |seed, notes| {
        if let Some((coefficients, rows)) = note_counts(notes, "coefficient tightening: ") {
            assert!(rows <= coefficients, "seed {seed}: {rows} rows for {coefficients} coefficients");
            fired += u64::from(coefficients > 0);
        }
    });
    assert!(fired >= 5, "the tightening changed coefficients on {fired} instances");
}

#[test]
fn implied_bound_cuts_keep_every_optimum_and_fire() {
    // the separation must add cuts on some instances, or this test would not exercise them
    let off = crate::solve_options();
    assert!(!off.bnb.implied_bound_cuts, "off by default");
    let mut on = crate::solve_options();
    on.bnb.implied_bound_cuts = true;
    let mut fired = 0;
    setting_keeps_every_optimum(740..830, &on, &off, "implied-bound cuts", |seed, notes| {
        if let Some((candidates, added)) = note_counts(notes, "implied-bound cuts: ") {
            assert!(added <= candidates, "seed {seed}: {added} cuts from {candidates} candidates");
            fired += u64::from(added > 0);
        }
    });
    assert!(fired >= 5, "cuts were added on {fired} instances");
}

#[test]
fn mir_cuts_keep_every_optimum_and_fire() {
    // the separation must add cuts on some instances, or this test would not exercise them
    let on = crate::solve_options();
    assert!(on.bnb.mir_cuts, "on by default");
    let mut off = crate::solve_options();
    off.bnb.mir_cuts = false;
    let mut fired = 0;
    setting_keeps_every_optimum(920..1010, &on, &off, "c-MIR cuts", |_, notes| {
        // "c-MIR cuts: A added from B aggregated base row(s), ..."
        if let Some(added) = note_count(notes, "c-MIR cuts: ", 0) {
            fired += u64::from(added > 0);
        }
    });
    assert!(fired >= 5, "cuts were added on {fired} instances");
}

#[test]
fn iterative_refinement_keeps_every_optimum() {
    // the node bounds come from the multipliers by weak duality, so the linear solves' accuracy
    // must not change a verdict or an optimum: both settings against the enumeration
    let off = crate::solve_options();
    assert!(!off.bnb.iterative_refinement, "off by default");
    let mut on = crate::solve_options();
    on.bnb.iterative_refinement = true;
    let mut searched = 0;
    setting_keeps_every_optimum(1010..1100, &on, &off, "iterative refinement on", |_, notes| {
        // the relaxations' note says which way the solver ran (no note when presolve decided
        // the instance before the search)
        if let Some(note) = notes.iter().find(|n| n.starts_with("relaxations: ")) {
            assert!(note.ends_with("Clarabel iterative refinement on"), "{note}");
            searched += 1;
        }
    });
    assert!(searched >= 45, "the search ran on {searched} instances");
}

#[test]
fn flat_dive_batches_keep_every_optimum() {
    // a heuristic's change: the verdicts and optima against the enumeration with it on and off
    let on = crate::solve_options();
    assert!(on.bnb.flat_dive_batches, "on by default");
    let mut off = crate::solve_options();
    off.bnb.flat_dive_batches = false;
    setting_keeps_every_optimum(1160..1220, &on, &off, "flat-bound dive batches", |_, _| {});
}

#[test]
fn parent_dual_bounds_keep_every_optimum() {
    // on these small instances no child is closed by its parent's bound (the reduced-cost
    // tightening at the parent already settles what it would); the bound's validity is tested
    // child by child in bnb_bounds.rs and on MIPLIB instances where it fires in bnb_instances.rs
    let on = crate::solve_options();
    assert!(on.bnb.parent_dual_bounds, "on by default");
    let mut off = crate::solve_options();
    off.bnb.parent_dual_bounds = false;
    setting_keeps_every_optimum(1100..1160, &on, &off, "parent dual bounds", |_, _| {});
}

#[test]
fn dropping_redundant_rows_keeps_every_optimum_and_fires() {
    // the sides must be left out on some instances, or this test would not exercise it
    let off = crate::solve_options();
    assert!(!off.bnb.drop_redundant_rows, "off by default");
    let mut on = crate::solve_options();
    on.bnb.drop_redundant_rows = true;
    let mut fired = 0;
    setting_keeps_every_optimum(830..920, &on, &off, "redundant row sides", |_, notes| {
        // "redundant row sides: K of N inequality side(s) left out ..." (no note when presolve
        // decided the instance before the search)
        if let Some(left_out) = note_count(notes, "redundant row sides: ", 0) {
            fired += u64::from(left_out > 0);
        }
    });
    assert!(fired >= 5, "sides were left out on {fired} instances");
}

#[test]
fn node_qps_over_the_propagated_box_keep_every_optimum() {
    // off in the library, on in the planner: the verdicts and optima against the enumeration
    let off = crate::solve_options();
    assert!(!off.bnb.propagated_qp_box, "off by default");
    let mut on = crate::solve_options();
    on.bnb.propagated_qp_box = true;
    let mut noted = 0;
    setting_keeps_every_optimum(1220..1280, &on, &off, "over the propagated box", |_, notes| {
        noted += u64::from(notes.iter().any(|n| n.starts_with("node QPs: over the propagated box")));
    });
    assert!(noted >= 30, "the node QP note on {noted} instances");
}

#[test]
fn node_reduction_keeps_every_optimum_and_builds_a_solver_per_relaxation() {
    // on: a solver per relaxation, over fewer columns and sides; off: one per worker, updated
    // in place
    let off = crate::solve_options();
    assert!(!off.bnb.node_reduction, "off by default");
    let mut on = crate::solve_options();
    on.bnb.node_reduction = true;
    let (mut per_relaxation, mut smaller) = (0, 0);
    setting_keeps_every_optimum(1280..1340, &on, &off, "reduced to their open columns", |_, notes| {
        // "relaxations: S Clarabel solves (...), F failed; B solver build(s) across W worker(s); ..."
        if let Some(note) = notes.iter().find_map(|n| n.strip_prefix("relaxations: ")) {
            let solves: u64 = note.split(' ').next().and_then(|w| w.parse().ok()).expect("a count");
            let builds: u64 = note
                .split("; ")
                .nth(1)
                .and_then(|part| part.split(' ').next())
                .and_then(|w| w.parse().ok())
                .expect("a build count");
            per_relaxation += u64::from(solves > 2 && builds == solves);
        }
        // "node QPs: reduced to their open columns and reachable sides: C of N columns and S of
        // M row sides on average over K QP(s)"
        if let Some(sizes) =
            notes.iter().find_map(|n| n.strip_prefix("node QPs: reduced to their open columns and reachable sides: "))
        {
            let w: Vec<f64> = sizes.split(' ').filter_map(|w| w.parse().ok()).collect();
            assert!(w.len() >= 4 && w[0] <= w[1] && w[2] <= w[3], "{sizes}");
            smaller += u64::from(w[0] < w[1] && w[2] < w[3]);
        }
    });
    assert!(
        per_relaxation >= 5 && smaller >= 5,
        "a solver per relaxation on {per_relaxation} instances, smaller QPs on {smaller}"
    );
}
