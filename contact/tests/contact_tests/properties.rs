//! Property tests of the geometry and the verifier.

use crate::common::{block_slide_solution, load};
use mico_contact::geometry::{centroid, polar_moment_about_centroid, HalfPlane, Pose, Vec2};
use mico_contact::{verify, Tolerances};
use proptest::prelude::*;

fn pose() -> impl Strategy<Value = Pose> {
    (-1.0..1.0f64, -1.0..1.0f64, -7.0..7.0f64).prop_map(|(x, y, t)| Pose::new(x, y, t))
}

fn point() -> impl Strategy<Value = Vec2> {
    (-1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y)| Vec2::new(x, y))
}

/// A regular `n`-gon of circumradius `r` about the origin, counter-clockwise.
fn regular_polygon(n: usize, r: f64) -> Vec<Vec2> {
    (0..n).map(|k| Vec2::new(r, 0.0).rotated(2.0 * std::f64::consts::PI * k as f64 / n as f64)).collect()
}

proptest! {
    #[test]
    fn body_world_round_trip(q in pose(), p in point()) {
        prop_assert!((q.to_body(q.to_world(p)) - p).norm() < 1e-12);
        prop_assert!((q.to_world(q.to_body(p)) - p).norm() < 1e-12);
    }

    #[test]
    fn half_planes_move_with_the_pose(q in pose(), p in point(), a in point(), b in -1.0..1.0f64) {
        prop_assume!(a.norm() > 1e-3);
        let h = HalfPlane::new(a, b);
        let w = h.to_world(q);
        prop_assert!((w.violation(q.to_world(p)) - h.violation(p)).abs() < 1e-12);
    }

    #[test]
    fn inertia_is_invariant_under_rigid_motion(q in pose(), n in 3usize..9, r in 0.01..0.5f64) {
        // A regular n-gon, moved rigidly: the moment about the centroid does not change.
        let poly = regular_polygon(n, r);
        let moved: Vec<Vec2> = poly.iter().map(|&v| q.to_world(v)).collect();
        let j0 = polar_moment_about_centroid(&poly).unwrap();
        let j1 = polar_moment_about_centroid(&moved).unwrap();
        prop_assert!((j0 - j1).abs() <= 1e-9 * j0.abs().max(1e-12));
        prop_assert!((centroid(&moved).unwrap() - q.position()).norm() < 1e-12);
    }

    #[test]
    fn block_slide_passes_for_any_allowed_finger_height(h in -0.02..0.02f64) {
        let scene = load("block_slide_1f");
        let r = verify(&scene, &block_slide_solution(&scene, h), &Tolerances::default()).unwrap();
        prop_assert!(r.passed(), "{}", r);
    }

    #[test]
    fn perturbed_finger_force_breaks_the_balance(t in 1usize..5, dx in -0.01..0.01f64, dy in -0.01..0.01f64) {
        prop_assume!(dx.hypot(dy) > 1e-4);
        let scene = load("block_slide_1f");
        let mut sol = block_slide_solution(&scene, 0.0);
        sol.steps[t].fingers[0].force[0] += dx;
        sol.steps[t].fingers[0].force[1] += dy;
        let r = verify(&scene, &sol, &Tolerances::default()).unwrap();
        let fb = r.check("force_balance").unwrap();
        prop_assert!(!fb.passed());
        prop_assert_eq!(fb.worst_at.unwrap().step, t);
        prop_assert!((fb.worst.unwrap() - dx.hypot(dy)).abs() < 1e-12);
    }
}

/// The case proptest found (shrunk) when the area formulas summed about the world origin: a
/// 1 cm triangle 1.3 m away lost its second moment to cancellation (relative error above 1e-9).
#[test]
fn inertia_of_a_small_polygon_far_from_the_origin() {
    let q = Pose::new(-0.9310750434564319, 0.9391671364322041, -5.783992365423046);
    let poly = regular_polygon(3, 0.01);
    let moved: Vec<Vec2> = poly.iter().map(|&v| q.to_world(v)).collect();
    let j0 = polar_moment_about_centroid(&poly).unwrap();
    let j1 = polar_moment_about_centroid(&moved).unwrap();
    assert!((j0 - j1).abs() <= 1e-9 * j0.abs(), "{j0} against {j1}");
    // An equilateral triangle of circumradius r: J = A·r²/4 with A = (3√3/4)·r² (side r√3:
    // J = √3·side⁴/48).
    let r2 = 0.01f64 * 0.01;
    let exact = 0.75 * 3f64.sqrt() * r2 * r2 / 4.0;
    assert!((j0 - exact).abs() <= 1e-12 * exact, "{j0} against {exact}");
    // And far away, 1 km off: the moment keeps its digits.
    let far: Vec<Vec2> = poly.iter().map(|&v| v + Vec2::new(1000.0, -700.0)).collect();
    let jf = polar_moment_about_centroid(&far).unwrap();
    assert!((jf - exact).abs() <= 1e-6 * exact, "{jf} against {exact}");
}
