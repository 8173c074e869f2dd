//! The HiGHS backend on the standard instances (read with `mico_dsl::io::read_mps_file`):
//! known optima within a relative 1e-6, infeasibility proven, QPs on HiGHS's QP solver.
//! Every instance runs with a stated time limit (`LIMIT`), far above what it needs.
#![cfg(feature = "highs")]

use mico_backends::{solve_model, BackendError, BackendKind, SolveOptions, SolveReport, Status};
use mico_dsl::LowerOptions;
use std::path::PathBuf;
use std::time::Duration;

/// Time limit of every instance solve.
const LIMIT: Duration = Duration::from_secs(60);
/// Relative tolerance on known optima.
const REL: f64 = 1e-6;
/// Tolerance of the model check on returned points.
const CHECK_TOL: f64 = 1e-6;

/// The workspace root.
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The instance directory: the repository's `tests/data` when it holds the instances, else the
/// shared `../shared/instances` next to the workspace.
fn data_dir() -> PathBuf {
    let repo = root().join("tests").join("data");
    if repo.join("afiro.mps").exists() {
        repo
    } else {
        root().join("..").join("shared").join("instances")
    }
}

/// The known optimum of an instance (`None` for infeasible).
fn known(name: &str) -> Option<f64> {
    let dir = data_dir();
    let path = if dir.join("optima.csv").exists() {
        dir.join("optima.csv")
    } else {
        root().join("..").join("shared").join("instances").join("optima.csv")
    };
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.first() == Some(&name) {
            let v = f.get(2).copied().unwrap_or("");
            return if v.trim() == "infeasible" { None } else { Some(v.trim().parse().expect("optimum")) };
        }
    }
    panic!("{name} not in {}", path.display());
}

fn solve(name: &str, opts: &SolveOptions) -> Result<SolveReport, BackendError> {
    let path = data_dir().join(format!("{name}.mps"));
    let model = mico_dsl::io::read_mps_file(&path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    solve_model(&model, BackendKind::Highs, &LowerOptions::default(), opts)
}

fn opts() -> SolveOptions {
    SolveOptions { time_limit: Some(LIMIT), ..crate::solve_options() }
}

fn assert_optimum(name: &str, r: &SolveReport) {
    let opt = known(name).expect("feasible instance");
    assert_eq!(r.status, Status::Optimal, "{name}: {r:?}");
    let obj = r.objective.expect("objective");
    assert!((obj - opt).abs() <= REL * opt.abs().max(1.0), "{name}: objective {obj} vs known {opt}");
    let bound = r.bound.expect("bound");
    assert!(bound <= opt + REL * opt.abs().max(1.0), "{name}: bound {bound} above the optimum {opt}");
    let check = r.check.as_ref().expect("check attached");
    assert!(check.passes_relaxed(CHECK_TOL), "{name}: point fails the model check:\n{}", check.summary());
}

#[test]
fn lps_reach_known_optima() {
    for name in ["afiro", "adlittle"] {
        let r = solve(name, &opts()).unwrap();
        assert_optimum(name, &r);
        assert_eq!(r.nodes, 0);
        assert!(r.iterations > 0, "{name}: {r:?}");
    }
}

#[test]
fn milps_reach_known_optima() {
    for name in ["small_mip", "flugpl", "egout", "lseu", "bell5", "p0548"] {
        let r = solve(name, &opts()).unwrap();
        assert_optimum(name, &r);
        assert!(r.gap().unwrap() <= REL, "{name}: gap {:?}", r.gap());
        eprintln!(
            "{name}: objective {:?} bound {:?} nodes {} iterations {} {:.3}s",
            r.objective, r.bound, r.nodes, r.iterations, r.seconds
        );
    }
}

#[test]
fn infeasible_milps_are_proven_infeasible() {
    for name in ["infeasible-mip0", "infeasible-mip1"] {
        assert_eq!(known(name), None);
        let r = solve(name, &opts()).unwrap();
        assert_eq!(r.status, Status::Infeasible, "{name}: {r:?}");
        assert!(r.values.is_none() && r.objective.is_none());
        // without bound propagation, HiGHS itself must prove it
        let path = data_dir().join(format!("{name}.mps"));
        let model = mico_dsl::io::read_mps_file(&path).unwrap();
        let r = solve_model(&model, BackendKind::Highs, &LowerOptions::plain(), &opts()).unwrap();
        assert_eq!(r.status, Status::Infeasible, "{name} (plain lowering): {r:?}");
    }
}

#[test]
fn qps_reach_known_optima_on_the_native_qp_solver() {
    for name in ["qjh_quadobj", "qjh_qmatrix"] {
        let r = solve(name, &opts()).unwrap();
        assert_optimum(name, &r);
        assert!(r.notes.iter().any(|n| n.contains("QP solver")), "{name}: {:?}", r.notes);
    }
}

#[test]
fn qp_without_native_solver_needs_bounded_squares() {
    // qjh's variables are only bounded below, so its squares have no finite tangent-cut
    // approximation: the linearised path must refuse, naming the columns.
    let mut o = opts();
    o.highs.native_qp = false;
    match solve("qjh_quadobj", &o) {
        Err(BackendError::Unsupported { backend, detail }) => {
            assert_eq!(backend, "highs");
            assert!(detail.contains("x1") || detail.contains("x2") || detail.contains("x3"), "{detail}");
            assert!(detail.contains("inf"), "{detail}");
        }
        other => panic!("expected Unsupported, got {other:?}"),
    }
}

#[test]
fn qp_linearised_on_a_bounded_box_brackets_the_optimum() {
    // qjh_quadobj with every variable boxed in [0, 10] (the optimum lies inside): the outer
    // approximation over an LP must bracket the known optimum and close the gap.
    let path = data_dir().join("qjh_quadobj.mps");
    let mut model = mico_dsl::io::read_mps_file(&path).unwrap();
    for i in 0..model.num_vars() {
        let v = mico_dsl::Var::from_index(i);
        let lb = model.var(v).lb.max(0.0);
        model.set_bounds(v, lb, 10.0).unwrap();
    }
    let mut o = opts();
    o.highs.native_qp = false;
    o.highs.max_oa_rounds = 200;
    let r = solve_model(&model, BackendKind::Highs, &LowerOptions::default(), &o).unwrap();
    let opt = known("qjh_quadobj").unwrap();
    let (obj, bound) = (r.objective.unwrap(), r.bound.unwrap());
    assert!(bound <= opt + 1e-7 && opt <= obj + 1e-7, "bracket [{bound}, {obj}] vs {opt}");
    eprintln!("qjh_quadobj linearised: {:?} objective {obj} bound {bound} notes {:?}", r.status, r.notes);
    assert_eq!(r.status, Status::Optimal, "{r:?}");
    assert!((obj - opt).abs() <= 1e-5 * opt.abs(), "objective {obj} vs {opt}");
}
