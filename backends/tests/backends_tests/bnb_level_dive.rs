//! The level dive of `bnb` (`BnbSettings::level_dive`) changes no optimum: on random models
//! with random branching priorities (up to three levels, SOS1 groups, indicators) the optimum
//! with and without it, and with the root's fractional dive after its point or not
//! (`BnbSettings::dive_after_level_dive`), equals the enumeration over every binary
//! assignment. What it is for, the contact planner's split relaxations, is tested on the 2-finger block lift in
//! `contact_tests::level_dive`.
#![cfg(feature = "clarabel")]

use crate::bnb_common::{close, enumerate, random_instance};
use crate::xorshift::Rng;
use mico_backends::{solve_model, BackendKind, BnbSettings, SolveOptions, Status};
use mico_dsl::{lower, LowerError, LowerOptions};

fn opts(level_dive: bool, dive_after_level_dive: bool) -> SolveOptions {
    SolveOptions {
        bnb: BnbSettings { level_dive, dive_after_level_dive, ..BnbSettings::default() },
        ..crate::solve_options()
    }
}

#[test]
fn random_models_with_priorities_reach_the_enumerated_optimum_either_way() {
    let (mut decided, mut found, mut skips) = (0, 0, 0);
    for seed in 0..120u64 {
        let mut rng = Rng::seeded(seed ^ 0x1E7E1);
        let nb = 2 + (rng.next() * 8.0) as usize;
        let nc = 1 + (rng.next() * 3.0) as usize;
        let mut inst = random_instance(seed, nb, nc, 0.1);
        for &v in &inst.binaries {
            inst.model.set_priority(v, (rng.next() * 3.0) as i32).unwrap();
        }
        let m = &inst.model;
        let expected = match lower(m, &LowerOptions::plain()) {
            Ok(l) => enumerate(&l.form).map(|v| l.form.user_objective(v)),
            Err(LowerError::Infeasible { .. }) => None,
            Err(e) => panic!("seed {seed}: lowering failed: {e}"),
        };
        // the root's fractional dive after a level dive's point: not run (the default), run
        for (level_dive, after) in [(true, false), (true, true), (false, false)] {
            let r = solve_model(m, BackendKind::Bnb, &LowerOptions::default(), &opts(level_dive, after)).unwrap();
            let by_level_dive =
                r.notes.iter().any(|n| n.starts_with("incumbents found by:") && n.contains("level dive"));
            assert!(level_dive || !by_level_dive, "seed {seed}: a level dive ran while off");
            let skipped = r.notes.iter().any(|n| n.starts_with("root heuristics: the fractional dive did not run"));
            assert!(!skipped || (level_dive && !after), "seed {seed}: the dive was skipped with {level_dive} {after}");
            skips += usize::from(skipped);
            found += usize::from(by_level_dive && !after);
            match expected {
                None => assert_eq!(r.status, Status::Infeasible, "seed {seed} level dive {level_dive}"),
                Some(best) => {
                    assert_eq!(r.status, Status::Optimal, "seed {seed} level dive {level_dive}: {:?}", r.notes);
                    let got = r.objective.unwrap();
                    assert!(close(got, best, 1e-6), "seed {seed} level dive {level_dive}: {got} vs {best}");
                    decided += usize::from(level_dive && !after);
                }
            }
        }
    }
    eprintln!("{decided} feasible instances, {found} incumbents found by the level dive, {skips} dives skipped");
    assert!(decided >= 60, "only {decided} feasible instances");
    // the heuristic is exercised, not merely switched on
    assert!(found >= 10, "the level dive found only {found} incumbents");
    // and the fractional dive was skipped after some of them
    assert!(skips >= 5, "the root dive was skipped only {skips} times");
}
