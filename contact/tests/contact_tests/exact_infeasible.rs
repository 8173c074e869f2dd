//! A scene whose M = 4 relaxation is feasible but whose physics is not ends `proven_infeasible`
//! in exact mode, on every compiled backend (each run under a stated time limit).
//!
//! The scene is the paper's curved push, `transverse_push_curve_1f`. Its infeasibility is
//! shown here independently of the model, from the scene's kinematics alone: every table
//! contact slides from t = 1, so the table forces are fixed, the single finger's force and
//! torque follow from the balance (CT1–CT2), and with them its line of action. Sticking holds
//! the finger at one body point from t = 1 to t = 2, but on every facet the two lines of action
//! cross it at body points more than a millimetre apart.

use crate::common::load;
use mico_backends::{BackendKind, SolveOptions};
use mico_contact::exact::{plan_exact, ExactOptions};
use mico_contact::geometry::Vec2;
use mico_contact::planner::{plan, PlanOptions};
use mico_contact::solution::Status;
use mico_contact::verdict::Verdict;
use mico_contact::Scene;
use std::time::Duration;

/// Time limit of one run (all exact-mode rounds together).
const TIME_LIMIT: Duration = Duration::from_secs(20);

const SCENE: &str = "transverse_push_curve_1f";

/// The finger force and torque (about the centroid) the balance leaves at step `t`, when every
/// environment contact slides (so its force is known).
fn finger_wrench(scene: &Scene, t: usize) -> (Vec2, f64) {
    let k = scene.kinematics().step(t);
    let m = scene.object().mass();
    let g = scene.plane().gravity_force(m);
    let mut force = k.linear_acceleration() * m - g;
    let mut torque = scene.object().inertia() * k.angular_acceleration();
    for c in &k.contacts {
        let f = c.table_sliding_force().expect("every contact slides from t = 1");
        force = force - f;
        torque -= (k.vertices[c.vertex] - k.pose.position()).cross(f);
    }
    (force, torque)
}

/// Where the line of action `(p − q) × F = τ` crosses facet `f` at step `t`, in metres along
/// the facet from its first vertex (a body-frame coordinate: sticking keeps it constant);
/// `None` when a finger on that facet cannot exert the force (it would have to pull).
fn crossing(scene: &Scene, t: usize, f: usize) -> Option<f64> {
    let (force, torque) = finger_wrench(scene, t);
    let facet = scene.world_facet(t, f);
    if force.dot(facet.inward_normal()) <= 0.0 {
        return None;
    }
    let q = scene.kinematics().step(t).pose.position();
    let e = facet.end - facet.start;
    let denom = e.cross(force);
    (denom.abs() > 1e-12).then(|| (torque - (facet.start - q).cross(force)) / denom * e.norm())
}

#[test]
fn physics_alone_rules_out_a_sticking_finger() {
    let scene = load(SCENE);
    for t in 1..scene.steps() {
        assert!(finger_wrench(&scene, t).0.norm() > 1e-3, "t = {t}: the finger must push");
    }
    let mut pushable = 0;
    for f in 0..scene.object().num_facets() {
        if let (Some(a), Some(b)) = (crossing(&scene, 1, f), crossing(&scene, 2, f)) {
            pushable += 1;
            assert!((a - b).abs() > 1e-3, "facet {f}: crossings {a} and {b} m");
        }
    }
    assert!(pushable > 0, "some facet can carry the push");
}

#[test]
fn relaxation_is_feasible_but_exact_mode_proves_infeasibility() {
    let scene = load(SCENE);
    for backend in BackendKind::compiled() {
        let opts = PlanOptions {
            backend,
            solve: SolveOptions { time_limit: Some(TIME_LIMIT), ..SolveOptions::default() },
            ..PlanOptions::default()
        };
        let relaxed = plan(&scene, &opts).expect("plain solve runs");
        assert_eq!(relaxed.solution.status, Status::Optimal, "{backend}: the relaxation has a plan");
        let v = relaxed.verification.as_ref().expect("a plan is verified");
        assert!(v.worst_torque_residual() > 1e-6, "{backend}: the relaxed plan cannot balance the torque");

        let e = plan_exact(&scene, &opts, &ExactOptions::default()).expect("exact mode runs");
        assert_eq!(e.verdict, Verdict::ProvenInfeasible, "{backend}");
        assert_eq!(e.plan.solution.verdict.as_deref(), Some("proven_infeasible"));
        assert!(e.plan.solution.steps.is_empty(), "{backend}: no plan comes with a proof");
    }
}

#[test]
fn without_tightening_refinement_alone_does_not_decide_in_a_few_rounds() {
    // What the bounds buy: the same loop without them is still undecided after 5 rounds.
    let scene = load(SCENE);
    let opts = PlanOptions {
        backend: BackendKind::compiled()[0],
        solve: SolveOptions { time_limit: Some(TIME_LIMIT), ..SolveOptions::default() },
        ..PlanOptions::default()
    };
    let exact = ExactOptions { max_rounds: 5, tighten_passes: 0, ..ExactOptions::default() };
    let e = plan_exact(&scene, &opts, &exact).expect("exact mode runs");
    assert_eq!(e.verdict, Verdict::Undecided);
}
