//! The verifier on hand-built solutions: correct analytic plans pass, and each perturbation
//! fails the check it should.

use crate::common::{block_slide_solution, load, transverse_rotate_solution};
use mico_contact::geometry::Vec2;
use mico_contact::solution::{EnvironmentForceSolution, Solution, Status};
use mico_contact::verify::{verify_with, TorqueClass, VerifyError, VerifyOptions};
use mico_contact::{verify, Report, Scene, Tolerances};

fn run(scene: &Scene, sol: &Solution) -> Report {
    verify(scene, sol, &Tolerances::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// The names of the failed checks.
fn failed(r: &Report) -> Vec<&'static str> {
    r.failed().iter().map(|c| c.name).collect()
}

fn refresh_torque(sol: &mut Solution, scene: &Scene) {
    for (t, s) in sol.steps.iter_mut().enumerate() {
        let q = scene.trajectory().poses()[t].position();
        for f in &mut s.fingers {
            f.torque_surrogate = (Vec2::from_array(f.position) - q).cross(Vec2::from_array(f.force));
        }
    }
}

#[test]
fn analytic_block_slide_passes() {
    let scene = load("block_slide_1f");
    let sol = block_slide_solution(&scene, 0.0);
    let r = run(&scene, &sol);
    assert!(r.passed(), "{r}");
    assert!(r.warnings.is_empty(), "{r}");
    assert!(r.torque.iter().all(|t| t.class == TorqueClass::Balanced));
    assert!(r.worst_torque_residual() < 1e-12);
    // Every check that applies was evaluated.
    for name in [
        "force_balance",
        "torque_balance",
        "finger_friction_cone",
        "finger_sticking",
        "environment_friction_cone",
        "environment_sliding",
        "finger_on_facet",
        "finger_region",
    ] {
        assert!(r.check(name).unwrap().evaluated > 0, "{name}");
    }
    // Hand numbers: at t = 1 the finger pushes with mu m g + m a = 0.0098 + 0.01 N.
    assert!((sol.steps[1].fingers[0].force[0] - 0.0198).abs() < 1e-9);
    assert!((sol.steps[3].fingers[0].force[0] - 0.0098).abs() < 1e-9);
    let text = r.to_string();
    assert!(text.contains("PASS") && text.contains("torque_balance"), "{text}");
}

#[test]
fn analytic_block_slide_off_centre_passes_except_the_margin() {
    let scene = load("block_slide_1f");
    // 1.5 cm above the centre: inside the middle 40% of the facet — still fine.
    let r = run(&scene, &block_slide_solution(&scene, 0.015));
    assert!(r.passed(), "{r}");
    // 4 cm above: physically balanced, but within the 30% end margin of the facet.
    let r = run(&scene, &block_slide_solution(&scene, 0.04));
    assert_eq!(failed(&r), vec!["finger_facet_margin"], "{r}");
    // The middle 40% of the 0.1 m facet ends 0.02 m above the centre: 0.02 m beyond it.
    let worst = r.check("finger_facet_margin").unwrap().worst.unwrap();
    assert!((worst - 0.02).abs() < 1e-9, "{worst}");
}

#[test]
fn json_round_trip_verifies_the_same() {
    let scene = load("block_slide_1f");
    let sol = block_slide_solution(&scene, 0.0);
    let back = Solution::from_json_str(&sol.to_json_pretty().unwrap()).unwrap();
    assert_eq!(back, sol);
    assert_eq!(run(&scene, &back), run(&scene, &sol));
}

#[test]
fn torque_off_fails_torque_balance() {
    let scene = load("block_slide_1f");
    let mut sol = block_slide_solution(&scene, 0.0);
    // Shift the floor's normal forces at t = 2: the force balance holds, the torque does not.
    let e = &mut sol.steps[2].environment;
    let d = 0.001;
    e[0].force[1] += d;
    e[0].force[0] -= 0.1 * d;
    e[1].force[1] -= d;
    e[1].force[0] += 0.1 * d;
    let r = run(&scene, &sol);
    assert_eq!(failed(&r), vec!["torque_balance", "model_torque_balance"], "{r}");
    let worst = r.check("torque_balance").unwrap().worst.unwrap();
    assert!((worst - 2.0 * 0.05 * d).abs() < 1e-9, "{worst}");
    assert_eq!(r.check("torque_balance").unwrap().worst_at.unwrap().step, 2);
    assert_eq!(r.torque[2].class, TorqueClass::Violation);
    assert!(!r.passed_up_to_relaxation());
}

#[test]
fn relaxation_allowance_is_reported() {
    let scene = load("block_slide_1f");
    let mut sol = block_slide_solution(&scene, 0.0);
    // The finger 2 mm higher at every step than the exact balance needs, with the surrogate τ
    // still the balancing value and an envelope bound of 1.5× the surrogate's error: the model
    // balances, the exact torque does not, and the envelopes allow the difference.
    let shift = 0.002;
    for (t, s) in sol.steps.iter_mut().enumerate() {
        let f = &mut s.fingers[0];
        f.position[1] += shift;
        let exact =
            (Vec2::from_array(f.position) - scene.trajectory().poses()[t].position()).cross(Vec2::from_array(f.force));
        f.envelope_error_bound = 1.5 * (exact - f.torque_surrogate).abs();
    }
    let r = run(&scene, &sol);
    assert_eq!(r.torque[0].class, TorqueClass::Balanced, "{r}");
    for t in 1..5 {
        assert_eq!(r.torque[t].class, TorqueClass::AllowedByRelaxation, "{r}");
        assert!((r.torque[t].residual.abs() - shift * sol.steps[t].fingers[0].force[0]).abs() < 1e-12);
    }
    assert!(!r.passed());
    assert_eq!(failed(&r), vec!["torque_balance"], "{r}");
    assert!(r.passed_up_to_relaxation(), "{r}");
    assert!(r.to_string().contains("allowed by the relaxation"));
    // With a bound smaller than the error the recorded bound is wrong, and the residual is a
    // real violation.
    sol.steps[3].fingers[0].envelope_error_bound /= 3.0;
    let r = run(&scene, &sol);
    assert!(failed(&r).contains(&"envelope_bound"), "{r}");
    assert_eq!(r.torque[3].class, TorqueClass::Violation);
    assert!(!r.passed_up_to_relaxation());
}

#[test]
fn force_outside_the_finger_cone() {
    let scene = load("block_slide_1f");
    let mut sol = block_slide_solution(&scene, 0.0);
    // Add a tangential (vertical) pull of 0.6 × normal at t = 2 and let the floor take it.
    let f = &mut sol.steps[2].fingers[0];
    let extra = 0.6 * f.force[0];
    f.force[1] += extra;
    let r = run(&scene, &sol);
    let fc = r.check("finger_friction_cone").unwrap();
    assert!(!fc.passed(), "{r}");
    assert!((fc.worst.unwrap() - 0.1 * sol.steps[2].fingers[0].force[0]).abs() < 1e-9);
    assert_eq!(fc.worst_at.unwrap().step, 2);
    assert_eq!(fc.worst_at.unwrap().finger, Some(0));
}

#[test]
fn finger_inside_the_object() {
    let scene = load("block_slide_1f");
    let mut sol = block_slide_solution(&scene, 0.0);
    // At t = 0 the finger does not push; put it 1 cm inside the block.
    sol.steps[0].fingers[0].position[0] += 0.01;
    let r = run(&scene, &sol);
    assert!(failed(&r).contains(&"finger_in_object"), "{r}");
    let c = r.check("finger_in_object").unwrap();
    assert!((c.worst.unwrap() - 0.01).abs() < 1e-12);
    assert!(failed(&r).contains(&"finger_region"), "{r}");
    // The path from inside to the facet is through the object: a warning, not a failure.
    assert!(r.warnings.iter().any(|w| w.step == 0 && w.finger == 0), "{r}");
}

#[test]
fn finger_inside_the_environment() {
    let scene = load("block_slide_1f");
    let mut sol = block_slide_solution(&scene, 0.0);
    sol.steps[0].fingers[0].position = [-0.2, -0.01];
    let r = run(&scene, &sol);
    assert!(failed(&r).contains(&"finger_in_environment"), "{r}");
    let c = r.check("finger_in_environment").unwrap();
    assert!((c.worst.unwrap() - 0.01).abs() < 1e-12);
    assert_eq!(c.worst_at.unwrap().facet, Some(0));
}

#[test]
fn finger_sliding_on_the_facet() {
    let scene = load("block_slide_1f");
    let mut sol = block_slide_solution(&scene, 0.0);
    // The finger pushes at t = 1 and is 5 mm lower on the facet at t = 2 (torques rebalanced).
    let d = 0.005;
    sol.steps[2].fingers[0].position[1] -= d;
    let f2 = sol.steps[2].fingers[0].force[0];
    let e = &mut sol.steps[2].environment;
    // The finger now makes torque +d·F; rebalance with the normal forces (Δτ = 0.05·(ΔN1 − ΔN0)).
    let dn = d * f2 / 0.1;
    e[1].force[1] -= dn;
    e[1].force[0] += 0.1 * dn;
    e[0].force[1] += dn;
    e[0].force[0] -= 0.1 * dn;
    refresh_torque(&mut sol, &scene);
    let r = run(&scene, &sol);
    assert_eq!(failed(&r), vec!["finger_sticking"], "{r}");
    let c = r.check("finger_sticking").unwrap();
    assert!((c.worst.unwrap() - d).abs() < 1e-12);
    assert_eq!(c.worst_at.unwrap().step, 1);
}

#[test]
fn force_without_contact() {
    let scene = load("block_slide_1f");
    let mut sol = block_slide_solution(&scene, 0.0);
    // At t = 4 (the last step, no sticking after it) move the pushing finger 1 cm off the facet.
    sol.steps[4].fingers[0].position[0] -= 0.01;
    refresh_torque(&mut sol, &scene);
    let r = run(&scene, &sol);
    let names = failed(&r);
    assert!(names.contains(&"finger_force_off_contact"), "{r}");
    assert!(names.contains(&"finger_on_facet"), "{r}");
    let c = r.check("finger_force_off_contact").unwrap();
    assert!((c.worst.unwrap() - 0.0098).abs() < 1e-9);
}

#[test]
fn facet_assignment_missing_or_forbidden() {
    let scene = load("block_slide_1f");
    let mut sol = block_slide_solution(&scene, 0.0);
    sol.steps[2].fingers[0].facet = None;
    let r = run(&scene, &sol);
    assert_eq!(failed(&r), vec!["finger_facet_assignment"], "{r}");
    // Facet 0 (the bottom) is not in finger_facets.
    sol.steps[2].fingers[0].facet = Some(0);
    let r = run(&scene, &sol);
    assert_eq!(failed(&r), vec!["finger_facet_assignment"], "{r}");
    // The wrong facet (the right one, 1) although allowed: the finger is 0.1 m from it.
    sol.steps[2].fingers[0].facet = Some(1);
    let r = run(&scene, &sol);
    assert!(failed(&r).contains(&"finger_on_facet"), "{r}");
}

#[test]
fn finger_force_bound_and_workspace() {
    let scene = load("block_slide_1f");
    let mut sol = block_slide_solution(&scene, 0.0);
    sol.steps[0].fingers[0].position = [-0.4, 0.05];
    let r = run(&scene, &sol);
    assert!(failed(&r).contains(&"finger_workspace"), "{r}");
    assert!((r.check("finger_workspace").unwrap().worst.unwrap() - 0.1).abs() < 1e-12);
    let mut sol = block_slide_solution(&scene, 0.0);
    // 1.5 N squeeze against the floor is over the 1 N bound (balance kept by the floor).
    sol.steps[4].fingers[0].force[0] += 1.5;
    sol.steps[4].environment[0].force[0] -= 1.5;
    let r = run(&scene, &sol);
    assert!(failed(&r).contains(&"finger_force_bound"), "{r}");
}

#[test]
fn environment_force_checks() {
    let scene = load("block_slide_1f");
    // Friction along the motion instead of against it.
    let mut sol = block_slide_solution(&scene, 0.0);
    for e in &mut sol.steps[2].environment {
        e.force[0] = -e.force[0];
    }
    sol.steps[2].fingers[0].force[0] -= 2.0 * 0.0098;
    refresh_torque(&mut sol, &scene);
    let r = run(&scene, &sol);
    assert!(failed(&r).contains(&"environment_sliding"), "{r}");
    // A floor force at a vertex that does not touch the floor (vertex 2, the top right).
    let mut sol = block_slide_solution(&scene, 0.0);
    sol.steps[1].environment.push(EnvironmentForceSolution { vertex: 2, facet: Some(0), force: [0.0, 0.01] });
    let r = run(&scene, &sol);
    assert!(failed(&r).contains(&"environment_force_off_contact"), "{r}");
    // A pulling floor at rest (t = 0) is outside the cone.
    let mut sol = block_slide_solution(&scene, 0.0);
    sol.steps[0].environment[0].force[1] = -0.01;
    sol.steps[0].environment[1].force[1] += 0.01 + 0.049;
    let r = run(&scene, &sol);
    assert!(failed(&r).contains(&"environment_friction_cone"), "{r}");
}

#[test]
fn analytic_transverse_rotation_passes() {
    let scene = load("transverse_rotate_2f");
    let sol = transverse_rotate_solution(&scene);
    let r = run(&scene, &sol);
    assert!(r.passed(), "{r}");
    assert!(r.check("table_sliding").unwrap().evaluated == 16);
    assert!(r.check("table_disc").unwrap().evaluated == 4);
    // The couple: about 0.06 N at t = 1 (inertia plus the table's torque), less later.
    let f1 = Vec2::from_array(sol.steps[1].fingers[0].force).norm();
    let f2 = Vec2::from_array(sol.steps[2].fingers[0].force).norm();
    assert!(f1 > f2 && f2 > 0.05, "{f1} {f2}");
}

#[test]
fn transverse_table_force_checks() {
    let scene = load("transverse_rotate_2f");
    // A moving vertex with a table force inside the disc but not the sliding one.
    let mut sol = transverse_rotate_solution(&scene);
    let e = &mut sol.steps[2].environment[0];
    e.force = [e.force[0] * 0.5, e.force[1] * 0.5];
    let r = run(&scene, &sol);
    let names = failed(&r);
    assert!(names.contains(&"table_sliding"), "{r}");
    // A resting vertex (t = 0) with a force beyond the exact disc but inside the octagon's
    // corner: radius·1.05 along 22.5° (the octagon reaches radius / cos 22.5° = 1.082·radius).
    let mut sol = transverse_rotate_solution(&scene);
    let limit = scene.table_force_per_vertex().unwrap();
    let a = 22.5f64.to_radians();
    let f = Vec2::new(a.cos(), a.sin()) * (1.05 * limit);
    sol.steps[0].environment[0].force = f.to_array();
    sol.steps[0].environment[2].force = (-f).to_array();
    let r = run(&scene, &sol);
    let names = failed(&r);
    assert!(names.contains(&"table_disc"), "{r}");
    assert!(scene.table_polygon().unwrap().iter().all(|h| h.contains(f, 0.0)));
    let c = r.check("table_disc").unwrap();
    assert!((c.worst.unwrap() - 0.05 * limit).abs() < 1e-12);
    assert_eq!(c.worst_at.unwrap().vertex, Some(0));
    // A one-finger rotation: the missing couple is a real torque violation.
    let one = load("transverse_rotate_1f");
    let mut sol = transverse_rotate_solution(&scene);
    for s in &mut sol.steps {
        s.fingers.truncate(1);
    }
    let r = run(&one, &sol);
    assert!(failed(&r).contains(&"torque_balance") && failed(&r).contains(&"force_balance"), "{r}");
}

#[test]
fn structural_errors() {
    let scene = load("block_slide_1f");
    let sol = block_slide_solution(&scene, 0.0);
    let none = Solution::without_plan(Status::Infeasible, "hand");
    assert!(matches!(verify(&scene, &none, &Tolerances::default()), Err(VerifyError::NoPlan { .. })));
    let mut short = sol.clone();
    short.steps.pop();
    assert!(matches!(verify(&scene, &short, &Tolerances::default()), Err(VerifyError::StepCount { .. })));
    let two = load("block_pivot_2f");
    assert!(matches!(verify(&two, &sol, &Tolerances::default()), Err(VerifyError::FingerCount { .. })));
    let mut bad = sol.clone();
    bad.steps[1].fingers[0].facet = Some(9);
    let e = verify(&scene, &bad, &Tolerances::default()).unwrap_err().to_string();
    assert!(e.contains("steps[1].fingers[0].facet"), "{e}");
    let mut bad = sol.clone();
    bad.steps[1].environment[0].facet = None;
    assert!(matches!(verify(&scene, &bad, &Tolerances::default()), Err(VerifyError::TableInSagittal { .. })));
    let mut bad = sol.clone();
    bad.steps[1].environment[1].vertex = 0;
    assert!(matches!(verify(&scene, &bad, &Tolerances::default()), Err(VerifyError::DuplicateEnvironment { .. })));
    let mut bad = sol.clone();
    bad.steps[1].fingers[0].force[0] = f64::NAN;
    assert!(matches!(verify(&scene, &bad, &Tolerances::default()), Err(VerifyError::NonFinite(_))));
    // A pose that differs from the scene's fails the pose check.
    let mut moved = sol;
    moved.steps[3].pose[2] = 0.01;
    let r = run(&scene, &moved);
    assert!(failed(&r).contains(&"pose"), "{r}");
}

#[test]
fn tolerances_are_configurable() {
    let scene = load("block_slide_1f");
    let mut sol = block_slide_solution(&scene, 0.0);
    sol.steps[2].environment[0].force[1] += 1e-5;
    let r = run(&scene, &sol);
    assert!(!r.passed());
    let loose = VerifyOptions { tolerances: Tolerances { torque: 1e-5, force: 1e-4, position: 1e-6 }, path_samples: 8 };
    let r = verify_with(&scene, &sol, &loose).unwrap();
    assert!(r.passed(), "{r}");
    assert_eq!(r.tolerances.force, 1e-4);
}
