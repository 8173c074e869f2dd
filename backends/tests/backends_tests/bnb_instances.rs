//! Standard instances (`tests/data/*.mps`, read with `mico_dsl::io::read_mps_file`): the `bnb`
//! backend reaches the known optima of `tests/data/optima.csv` (relative 1e-6) or proves
//! infeasibility for the small MILPs, the LPs and the QPs; for lseu, bell5 and p0548 it either
//! solves them or, at its time limit, returns a bound ≤ the known optimum ≤ its incumbent.
#![cfg(feature = "clarabel")]

use mico_backends::{solve_model, BackendKind, SolveOptions, SolveReport, Status};
use mico_dsl::LowerOptions;
use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Duration;

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join("tests").join("data")
}

/// `instance -> Some(optimum)` or `None` for infeasible.
fn optima() -> HashMap<String, Option<f64>> {
    let text = std::fs::read_to_string(data_dir().join("optima.csv")).expect("tests/data/optima.csv");
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').map(str::trim).collect();
            let v = if f[2] == "infeasible" { None } else { Some(f[2].parse::<f64>().expect("optimum")) };
            (f[0].to_string(), v)
        })
        .collect()
}

fn solve(name: &str, seconds: f64) -> SolveReport {
    solve_with(name, seconds, crate::solve_options())
}

fn solve_with(name: &str, seconds: f64, opts: SolveOptions) -> SolveReport {
    let model = mico_dsl::io::read_mps_file(data_dir().join(format!("{name}.mps"))).expect("read MPS");
    let opts = SolveOptions { time_limit: Some(Duration::from_secs_f64(seconds)), ..opts };
    solve_model(&model, BackendKind::Bnb, &LowerOptions::default(), &opts).expect("solve")
}

/// The two values of the `c-MIR cuts:` note's root relaxation (`... -> ...`).
fn mir_root_values(r: &SolveReport) -> (f64, f64) {
    let note = r.notes.iter().find(|n| n.starts_with("c-MIR cuts: ")).unwrap_or_else(|| panic!("{:?}", r.notes));
    let tail = note.split("root relaxation ").nth(1).unwrap_or_else(|| panic!("{note}"));
    let mut v = tail.split(|c: char| c == ',' || c.is_whitespace()).filter(|w| !w.is_empty() && *w != "->");
    let mut next = || v.next().and_then(|w| w.parse::<f64>().ok()).unwrap_or_else(|| panic!("{note}"));
    (next(), next())
}

#[test]
fn mir_cuts_lift_the_root_and_keep_the_known_optima() {
    // egout and lseu are fixed-charge and knapsack structures where c-MIR cuts are known to
    // close much of the root gap; the optima must not move, and the bound must stay below them
    let optima = optima();
    let on = crate::solve_options();
    assert!(on.bnb.mir_cuts, "on by default");
    for (name, seconds) in [("egout", 20.0), ("flugpl", 20.0), ("small_mip", 20.0), ("lseu", 8.0), ("p0548", 8.0)] {
        let v = optima[name].expect("feasible instance");
        let r = solve_with(name, seconds, on.clone());
        let (before, after) = mir_root_values(&r);
        assert!(after >= before - 1e-6 * before.abs().max(1.0), "{name}: root {before} -> {after}");
        assert!(after <= v + 1e-6 * v.abs().max(1.0), "{name}: root {after} above the optimum {v}");
        if let Some(b) = r.bound {
            assert!(b <= v + 1e-6 * v.abs().max(1.0), "{name}: bound {b} above the known optimum {v}");
        }
        match r.status {
            Status::Optimal => {
                let got = r.objective.unwrap();
                assert!(rel(got, v) <= 1e-6, "{name}: optimal {got} vs known {v}");
            }
            Status::TimeLimit if seconds < 20.0 => {
                if let Some(o) = r.objective {
                    assert!(o >= v - 1e-9 * v.abs().max(1.0), "{name}: incumbent {o} below the known optimum {v}");
                }
            }
            s => panic!("{name}: {s} {:?}", r.notes),
        }
        // with cut rows in the search, its incumbent is solved again over the model's rows
        let polish = r.notes.iter().find(|n| n.starts_with("final polish: "));
        let added: usize = r
            .notes
            .iter()
            .find_map(|n| n.strip_prefix("c-MIR cuts: ")?.split(' ').next()?.parse().ok())
            .unwrap_or_else(|| panic!("{name}: the c-MIR note's count {:?}", r.notes));
        match (added, r.objective) {
            (0, _) | (_, None) => assert!(polish.is_none(), "{name}: {polish:?}"),
            _ => {
                let note = polish.unwrap_or_else(|| panic!("{name}: no final polish {:?}", r.notes));
                // (a solve stopped by its time limit keeps the limit: no polish after it)
                let expected = if r.status == Status::TimeLimit { "not run" } else { "objective" };
                assert!(note.contains(expected), "{name} ({}): {note}", r.status);
            }
        }
        if name == "egout" {
            // 511.6 -> 545.1 in a release build, 59% of the gap to the optimum 568.1: at least a
            // quarter of it must close
            assert!(after - before >= 0.25 * (v - before), "egout: root {before} -> {after}, optimum {v}");
        }
    }
}

#[test]
fn without_cut_rows_there_is_no_final_polish() {
    // the polish exists for the cut rows' sake: without them the search's QP is the model's
    let mut off = crate::solve_options();
    off.bnb.mir_cuts = false;
    let r = solve_with("flugpl", 30.0, off);
    assert_eq!(r.status, Status::Optimal, "{:?}", r.notes);
    assert!(!r.notes.iter().any(|n| n.starts_with("final polish: ")), "{:?}", r.notes);
}

#[test]
fn parent_dual_bounds_close_nodes_and_keep_the_known_optima() {
    // flugpl and lseu: children closed by their parent's multipliers over their propagated box
    // (8 and 11 in a release build), with the known optima either way
    let optima = optima();
    let on = crate::solve_options();
    assert!(on.bnb.parent_dual_bounds, "on by default");
    let mut off = crate::solve_options();
    off.bnb.parent_dual_bounds = false;
    for name in ["flugpl", "lseu"] {
        let v = optima[name].expect("feasible instance");
        for (opts, setting) in [(&on, "on"), (&off, "off")] {
            let r = solve_with(name, 30.0, opts.clone());
            assert_eq!(r.status, Status::Optimal, "{name} {setting}: {:?}", r.notes);
            let got = r.objective.unwrap();
            assert!(rel(got, v) <= 1e-6, "{name} {setting}: optimal {got} vs known {v}");
            let note = r.notes.iter().find_map(|n| n.strip_prefix("parent dual bounds: "));
            match setting {
                "on" => {
                    let closed: u64 = note.and_then(|n| n.split(' ').next()?.parse().ok()).expect("the note's count");
                    assert!(closed > 0, "{name}: no node closed by its parent's bound");
                }
                _ => assert!(note.is_none(), "{name}: the note without the setting"),
            }
        }
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

#[test]
fn small_instances_reach_their_known_optima() {
    let optima = optima();
    for name in [
        "small_mip",
        "flugpl",
        "egout",
        "infeasible-mip0",
        "infeasible-mip1",
        "afiro",
        "adlittle",
        "qjh_quadobj",
        "qjh_qmatrix",
    ] {
        let known = optima.get(name).copied().unwrap_or_else(|| panic!("{name} missing from optima.csv"));
        let r = solve(name, 20.0);
        match known {
            None => assert_eq!(r.status, Status::Infeasible, "{name}: {:?} {:?}", r.objective, r.notes),
            Some(v) => {
                assert_eq!(r.status, Status::Optimal, "{name}: {:?}", r.notes);
                let got = r.objective.unwrap();
                assert!(rel(got, v) <= 1e-6, "{name}: {got} vs known {v}");
                let bound = r.bound.unwrap();
                assert!(bound <= got + 1e-9 * got.abs().max(1.0), "{name}: bound {bound} above {got}");
                assert!(rel(bound, v) <= 1e-6, "{name}: bound {bound} vs known {v}");
                let check = r.check.as_ref().unwrap();
                assert!(check.passes_relaxed(1e-6), "{name}: {}", check.summary());
            }
        }
    }
}

#[test]
fn harder_instances_are_solved_or_bracket_the_known_optimum() {
    let optima = optima();
    for name in ["lseu", "bell5", "p0548"] {
        let v = optima[name].expect("feasible instance");
        let r = solve(name, 10.0);
        match r.status {
            Status::Optimal => {
                let got = r.objective.unwrap();
                assert!(rel(got, v) <= 1e-6, "{name}: optimal {got} vs known {v}");
            }
            Status::TimeLimit => {
                let slack = 1e-9 * v.abs().max(1.0);
                if let Some(b) = r.bound {
                    assert!(b <= v + slack, "{name}: bound {b} above the known optimum {v}");
                }
                if let Some(o) = r.objective {
                    assert!(o >= v - slack, "{name}: incumbent {o} below the known optimum {v}");
                }
            }
            s => panic!("{name}: {s} {:?}", r.notes),
        }
    }
}
