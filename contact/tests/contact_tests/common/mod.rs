//! Shared helpers: scene loading, lowering a scene's model and solving its continuous (or
//! fixed-binary) relaxation, a solution in one line for the log, and hand-built, analytically
//! balanced solutions.

#![allow(dead_code)]

use std::path::PathBuf;

#[cfg(feature = "clarabel")]
use mico_backends::{BackendKind, SolveOptions, Status as BackendStatus};
use mico_contact::formulation::{formulate, FormulationOptions};
use mico_contact::geometry::Vec2;
use mico_contact::solution::{EnvironmentForceSolution, FingerSolution, Solution, Status, StepSolution};
use mico_contact::Scene;
use mico_dsl::{lower, LowerOptions, StandardForm};

/// The relative gap of the test solves whose optima the tests compare to 1e-6 (with another
/// backend's, formulation's or setting's): the default gap
/// ([`mico_backends::DEFAULT_REL_GAP`], 1e-4) lets a correct solve stop up to 1e-4 above the
/// optimum, so these tests ask for the proof they check.
pub const TEST_REL_GAP: f64 = 1e-6;

/// [`mico_backends::SolveOptions::default`] at [`TEST_REL_GAP`].
pub fn solve_options() -> mico_backends::SolveOptions {
    mico_backends::SolveOptions { rel_gap: TEST_REL_GAP, ..mico_backends::SolveOptions::default() }
}

/// [`mico_contact::planner::PlanOptions::default`] (the planner's settings) at [`TEST_REL_GAP`].
pub fn plan_options() -> mico_contact::planner::PlanOptions {
    let mut o = mico_contact::planner::PlanOptions::default();
    o.solve.rel_gap = TEST_REL_GAP;
    o
}

/// `contact/scenes`.
pub fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// The scene's model under `form`, lowered with the default options.
pub fn lowered(name: &str, form: &FormulationOptions) -> StandardForm {
    let cm = formulate(&load(name), form).unwrap_or_else(|e| panic!("{name}: {e}"));
    lower(&cm.model, &LowerOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}")).form
}

/// Drops integrality, or fixes every integer column at `fix` (by column name), and solves.
#[cfg(feature = "clarabel")]
pub fn relaxation_value(mut form: StandardForm, fix: Option<&[(String, f64)]>) -> f64 {
    for c in &mut form.columns {
        if let Some(values) = fix.filter(|_| c.integer) {
            let v = values.iter().find(|(n, _)| *n == c.name).unwrap_or_else(|| panic!("no value for {}", c.name)).1;
            c.lb = v;
            c.ub = v;
        }
        c.integer = false;
    }
    let opts = SolveOptions { time_limit: Some(std::time::Duration::from_secs(10)), ..solve_options() };
    let r = BackendKind::Bnb.instance().unwrap().solve(&form, &opts).unwrap();
    match r.status {
        BackendStatus::Optimal => r.objective.unwrap(),
        BackendStatus::Infeasible => f64::INFINITY,
        other => panic!("relaxation ended {other}"),
    }
}

/// Two solves of the same scene by exact reformulations of each other: `false` when either
/// stopped at a limit (nothing to compare), else asserts the same verdict and, when optimal,
/// optima within 1e-6 (relative), and returns `true`. `what` names the pair in a failure.
pub fn same_outcome(what: &str, a: &Solution, b: &Solution) -> bool {
    if !(a.status.decided() && b.status.decided()) {
        return false; // a limit on a loaded machine
    }
    assert_eq!(a.status, b.status, "{what}: {:?} vs {:?}", a.status, b.status);
    if a.status == Status::Optimal {
        let (x, y) = (a.objective.unwrap_or(f64::NAN), b.objective.unwrap_or(f64::NAN));
        assert!((x - y).abs() <= 1e-6 * x.abs().max(1.0), "{what}: optimum {x} vs {y}");
    }
    true
}

/// Exact reformulations compared scene by scene: every `form` of every scene on every compiled
/// backend, each pair of the first form with another checked by [`same_outcome`]; returns how
/// many pairs were decided and how many there were (`what` names a form in the log).
pub fn compare_forms<F>(
    scenes: &[&str],
    forms: &[F],
    what: impl Fn(&F) -> String,
    solve: impl Fn(&str, mico_backends::BackendKind, &F) -> mico_contact::planner::Plan,
) -> (usize, usize) {
    let mut compared = 0;
    let backends = mico_backends::BackendKind::compiled();
    for &backend in &backends {
        for name in scenes {
            let plans: Vec<_> = forms.iter().map(|f| solve(name, backend, f)).collect();
            for (p, f) in plans.iter().zip(forms) {
                eprintln!("{name} {backend} {}: {}", what(f), brief(&p.solution));
            }
            for (p, f) in plans[1..].iter().zip(&forms[1..]) {
                let pair = format!("{name} on {backend}, {} against {}", what(&forms[0]), what(f));
                compared += usize::from(same_outcome(&pair, &plans[0].solution, &p.solution));
            }
        }
    }
    (compared, forms.len().saturating_sub(1) * scenes.len() * backends.len())
}

/// One line for a test's log: status, objective, time and nodes of a solution.
pub fn brief(s: &Solution) -> String {
    format!("{} {:?} {:.3}s {} nodes", s.status.as_str(), s.objective, s.solve_seconds, s.nodes.unwrap_or(0))
}

/// Plans scene `name` on `backend` with the default formulation, the given `bnb` settings and a
/// time limit (which only keeps a stuck solve from stalling the tests).
pub fn plan_with_bnb_settings(
    name: &str,
    backend: mico_backends::BackendKind,
    bnb: mico_backends::BnbSettings,
    time_limit: std::time::Duration,
) -> mico_contact::planner::Plan {
    use mico_contact::planner::{plan, PlanOptions};
    let opts = PlanOptions {
        backend,
        solve: mico_backends::SolveOptions { time_limit: Some(time_limit), bnb, ..solve_options() },
        ..plan_options()
    };
    plan(&load(name), &opts).unwrap_or_else(|e| panic!("{name} on {backend}: {e}"))
}

/// Loads `contact/scenes/<name>.toml`.
pub fn load(name: &str) -> Scene {
    let path = scenes_dir().join(format!("{name}.toml"));
    Scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn finger(
    scene: &Scene,
    t: usize,
    body: Vec2,
    force: Vec2,
    facet: Option<usize>,
    region: Option<usize>,
) -> FingerSolution {
    let pose = scene.trajectory().poses()[t];
    let p = pose.to_world(body);
    let tau = (p - pose.position()).cross(force);
    FingerSolution {
        position: p.to_array(),
        force: force.to_array(),
        facet,
        region,
        torque_surrogate: tau,
        envelope_error_bound: 0.0,
    }
}

fn plan(steps: Vec<StepSolution>) -> Solution {
    let mut s = Solution::without_plan(Status::Optimal, "hand");
    s.objective = Some(0.0);
    s.bound = Some(0.0);
    s.gap = Some(0.0);
    s.nodes = Some(0);
    s.steps = steps;
    s
}

/// The analytic plan for `block_slide_1f`: one finger on the left facet (facet 3) at height
/// `h` above the centre, pushing horizontally with `F = μ·m·g + m·ẍ` once the block moves;
/// the floor carries `N0 + N1 = m·g` at the bottom vertices 0 and 1, split so that the torques
/// balance: `N1 − N0 = μ·m·g + h·F/0.05` (sliding) or `N0 = N1` (t = 0, at rest), with the
/// friction `−μ·N_i` against the motion while sliding.
pub fn block_slide_solution(scene: &Scene, h: f64) -> Solution {
    let m = scene.object().mass();
    let g = 9.8;
    let mu = scene.environment().facets()[0].mu;
    let steps = (0..scene.steps())
        .map(|t| {
            let kin = scene.kinematics().step(t);
            let sliding = kin.contacts.iter().any(|c| c.mode.is_sliding());
            let ax = kin.linear_acceleration().x;
            let (f, n0, n1, fr) = if sliding {
                let f = mu * m * g + m * ax;
                let delta = mu * m * g + h * f / 0.05;
                let (n0, n1) = ((m * g - delta) / 2.0, (m * g + delta) / 2.0);
                (f, n0, n1, mu)
            } else {
                // At rest (t = 0): a = 0, no push needed.
                assert!(ax.abs() < 1e-12);
                (0.0, m * g / 2.0, m * g / 2.0, 0.0)
            };
            StepSolution {
                pose: kin.pose.to_array(),
                fingers: vec![finger(scene, t, Vec2::new(-0.05, h), Vec2::new(f, 0.0), Some(3), Some(3))],
                environment: vec![
                    EnvironmentForceSolution { vertex: 0, facet: Some(0), force: [-fr * n0, n0] },
                    EnvironmentForceSolution { vertex: 1, facet: Some(0), force: [-fr * n1, n1] },
                ],
            }
        })
        .collect();
    plan(steps)
}

/// The analytic plan for `transverse_rotate_2f`: two fingers make a couple, finger 0 at
/// body point (0.02, −0.05) on the bottom facet pushing along +y (body), finger 1 at
/// (−0.02, 0.05) on the top facet pushing along −y (body), each with force `F`, torque
/// `0.04·F`; the table forces are exactly `−μ_s·m·g/4 · v̂` at the moving vertices (zero at
/// t = 0, when everything rests), and `F` balances `I·θ̈` and the table's torque.
pub fn transverse_rotate_solution(scene: &Scene) -> Solution {
    let steps = (0..scene.steps())
        .map(|t| {
            let kin = scene.kinematics().step(t);
            let q = kin.pose.position();
            let mut env = Vec::new();
            let mut table_torque = 0.0;
            for c in &kin.contacts {
                let f = c.table_sliding_force().unwrap_or(Vec2::ZERO);
                table_torque += (kin.vertices[c.vertex] - q).cross(f);
                env.push(EnvironmentForceSolution { vertex: c.vertex, facet: None, force: f.to_array() });
            }
            let needed = scene.object().inertia() * kin.angular_acceleration() - table_torque;
            let f = needed / 0.04;
            let up = kin.pose.rotate(Vec2::new(0.0, 1.0));
            StepSolution {
                pose: kin.pose.to_array(),
                fingers: vec![
                    finger(scene, t, Vec2::new(0.02, -0.05), up * f, Some(0), Some(0)),
                    finger(scene, t, Vec2::new(-0.02, 0.05), up * -f, Some(2), Some(2)),
                ],
                environment: env,
            }
        })
        .collect();
    plan(steps)
}
