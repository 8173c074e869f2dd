//! Scene files, validation errors, derived kinematics and the contact schedule.

use crate::common::{load, scenes_dir};
use mico_contact::geometry::Vec2;
use mico_contact::kinematics::{ContactMode, ContactSupport};
use mico_contact::scene::{RegionSource, SceneError};
use mico_contact::Scene;

const PAPER_SET: [&str; 14] = [
    "block_slide_1f",
    "block_pivot_2f",
    "block_lift_2f",
    "triangle_pivot_2f",
    "tool_slide_1f",
    "tool_pivot_1f",
    "transverse_push_curve_1f",
    "transverse_rotate_2f",
    "wall_push_pivot_lift_2f",
    "transverse_wall_slide_pivot_2f",
    "block_pivot_1f",
    "triangle_pivot_1f",
    "block_lift_1f",
    "transverse_rotate_1f",
];

fn toml_files(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_scene_file_loads() {
    let dir = scenes_dir();
    let mut files = toml_files(&dir);
    files.extend(toml_files(&dir.join("examples")));
    files.extend(toml_files(&dir.join("scaling")));
    files.extend(toml_files(&dir.join("fingers")));
    assert!(files.len() >= 23, "{files:?}");
    for f in files {
        let s = Scene::load(&f).unwrap_or_else(|e| panic!("{e}"));
        assert!(s.steps() >= 3);
        // The spec survives a round trip through TOML.
        let again = Scene::from_toml_str(&s.to_toml_string().unwrap()).unwrap();
        assert_eq!(again.spec(), s.spec(), "{}", f.display());
    }
}

#[test]
fn paper_set_is_complete_and_named_by_file() {
    for name in PAPER_SET {
        let s = load(name);
        assert_eq!(s.name(), name);
        let fingers = if name.ends_with("_2f") { 2 } else { 1 };
        assert_eq!(s.fingers().count, fingers, "{name}");
        let t = if name.starts_with("wall_") || name.starts_with("transverse_wall") { 10 } else { 5 };
        assert_eq!(s.steps(), t, "{name}");
        assert_eq!(s.model().mccormick_pieces, 4);
        assert!(!s.description().is_empty(), "{name}");
    }
    // The infeasible variants differ from their feasible twins only in the finger count.
    for (a, b) in [
        ("block_pivot_2f", "block_pivot_1f"),
        ("triangle_pivot_2f", "triangle_pivot_1f"),
        ("block_lift_2f", "block_lift_1f"),
        ("transverse_rotate_2f", "transverse_rotate_1f"),
    ] {
        let (mut sa, sb) = (load(a).spec().clone(), load(b).spec().clone());
        sa.fingers.count = sb.fingers.count;
        sa.name = sb.name.clone();
        sa.description = sb.description.clone();
        assert_eq!(sa, sb, "{a} vs {b}");
    }
}

#[test]
fn inertia_from_polygon() {
    let s = load("block_slide_1f");
    let want = 0.01 * (0.1f64.powi(2) + 0.1f64.powi(2)) / 12.0;
    assert!((s.object().inertia() - want).abs() < 1e-18, "{}", s.object().inertia());
    assert!(!s.object().inertia_given());
    // Equilateral triangle of side a: I = m a² / 12.
    let tri = load("triangle_pivot_2f");
    assert!((tri.object().inertia() - 0.01 * 0.01 / 12.0).abs() < 1e-12);
    // Given inertia wins.
    let ex = Scene::load(scenes_dir().join("examples/per_facet_mu.toml")).unwrap();
    assert_eq!(ex.object().inertia(), 2.0e-5);
    assert_eq!(ex.object().facet_mu(2), 1.0);
    assert_eq!(ex.object().finger_facets(), &[2, 3]);
}

#[test]
fn tool_is_non_convex_with_explicit_regions() {
    let s = load("tool_pivot_1f");
    assert_eq!(s.object().num_vertices(), 8);
    assert!(!s.object().is_convex());
    assert_eq!(s.regions().len(), 6);
    assert!(s.regions().iter().all(|r| matches!(r.source, RegionSource::Explicit { .. })));
    // The point under the tab, 1 cm below it, is free space in the "below tab" region.
    let pose = s.trajectory().poses()[0];
    let under_tab = pose.to_world(Vec2::new(0.085, -0.035));
    assert!(s.regions()[4].contains(pose, under_tab, 0.0));
    // The centre is in no region.
    assert!(s.regions().iter().all(|r| !r.contains(pose, pose.position(), 1e-9)));
}

#[test]
fn auto_regions_for_the_block() {
    let s = load("block_slide_1f");
    assert_eq!(s.regions().len(), 4);
    let pose = s.trajectory().poses()[2];
    let left = pose.to_world(Vec2::new(-0.06, 0.0));
    assert!(s.regions()[3].contains(pose, left, 0.0));
    assert!(!s.regions()[1].contains(pose, left, 0.0));
    // 1 mm clearance above the floor.
    let low = Vec2::new(pose.x - 0.06, 0.0005);
    assert!(!s.regions()[3].contains(pose, low, 0.0));
    assert!((s.regions()[3].violation(pose, low) - 0.0005).abs() < 1e-12);
    // A finger on the left facet is on the region's boundary.
    let on = pose.to_world(Vec2::new(-0.05, 0.01));
    assert!(s.regions()[3].violation(pose, on).abs() < 1e-12);
}

#[test]
fn accelerations_from_rest_and_from_constant_velocity() {
    let s = load("block_slide_1f");
    let k = s.kinematics();
    assert_eq!(k.step(0).acceleration.x, 0.0);
    assert!((k.step(1).acceleration.x - 1.0).abs() < 1e-9, "{:?}", k.step(1).acceleration);
    for t in 2..5 {
        assert!(k.step(t).acceleration.x.abs() < 1e-9);
        assert!((k.step(t).velocity.x - 0.1).abs() < 1e-9);
    }
    assert_eq!(k.step(0).velocity.x, 0.0);

    let c = Scene::load(scenes_dir().join("examples/transverse_constant_velocity.toml")).unwrap();
    let k = c.kinematics();
    for t in 0..c.steps() {
        assert!(k.step(t).acceleration.x.abs() < 1e-9, "t = {t}");
        assert!((k.step(t).velocity.x - 0.1).abs() < 1e-9, "t = {t}");
    }
    // Every vertex slides on the table from t = 0.
    assert!(k.step(0).contacts.iter().all(|c| c.mode.is_sliding()));
}

#[test]
fn pivot_angular_acceleration() {
    let s = load("block_pivot_2f");
    let k = s.kinematics();
    let th = 7.5f64.to_radians();
    assert!((k.step(1).angular_acceleration() - th / 0.01).abs() < 1e-6);
    assert!(k.step(2).angular_acceleration().abs() < 1e-6);
}

#[test]
fn schedule_block_slide() {
    let s = load("block_slide_1f");
    let k = s.kinematics();
    let c0: Vec<_> = k.step(0).contacts.iter().map(|c| (c.vertex, c.facet, c.mode)).collect();
    assert_eq!(c0, vec![(0, Some(0), ContactMode::Sticking), (1, Some(0), ContactMode::Sticking)]);
    for t in 1..5 {
        let c: Vec<_> = k.step(t).contacts.iter().map(|c| (c.vertex, c.facet)).collect();
        assert_eq!(c, vec![(0, Some(0)), (1, Some(0))]);
        for c in &k.step(t).contacts {
            assert_eq!(c.mode, ContactMode::Sliding { direction: Vec2::new(1.0, 0.0) });
            // The cone edge opposing motion points up and back.
            let e = c.sliding_edge().unwrap();
            assert!((e - Vec2::new(-0.1, 1.0)).norm() < 1e-15);
        }
    }
}

#[test]
fn schedule_block_pivot_and_lift() {
    let s = load("block_pivot_1f");
    for t in 1..5 {
        let c = &s.kinematics().step(t).contacts;
        assert_eq!(c.len(), 1, "t = {t}: {c:?}");
        assert_eq!((c[0].vertex, c[0].facet, c[0].mode), (0, Some(0), ContactMode::Sticking));
    }
    let l = load("block_lift_2f");
    assert_eq!(l.kinematics().step(0).contacts.len(), 2);
    for t in 1..5 {
        assert!(l.kinematics().step(t).contacts.is_empty());
    }
}

#[test]
fn schedule_wall_push_pivot_lift() {
    let s = load("wall_push_pivot_lift_2f");
    let k = s.kinematics();
    let list = |t: usize| -> Vec<(usize, Option<usize>, bool)> {
        k.step(t).contacts.iter().map(|c| (c.vertex, c.facet, c.mode.is_sliding())).collect()
    };
    assert_eq!(list(0), vec![(0, Some(0), false), (1, Some(0), false)]);
    assert_eq!(list(1), vec![(0, Some(0), true), (1, Some(0), true)]);
    // t = 3: the right facet reaches the wall; vertex 1 sits in the corner.
    assert_eq!(list(3), vec![(0, Some(0), true), (1, Some(0), true), (1, Some(1), false), (2, Some(1), false)]);
    // t = 4..6: the ladder-like tilt, corner 1 sliding left on the floor, corner 2 down the wall.
    for t in 4..7 {
        assert_eq!(list(t), vec![(1, Some(0), true), (2, Some(1), true)], "t = {t}");
        assert_eq!(k.step(t).contacts[0].mode, ContactMode::Sliding { direction: Vec2::new(-1.0, 0.0) });
        assert_eq!(k.step(t).contacts[1].mode, ContactMode::Sliding { direction: Vec2::new(0.0, -1.0) });
    }
    for t in 7..10 {
        assert_eq!(list(t), vec![(2, Some(1), true)], "t = {t}");
        assert_eq!(k.step(t).contacts[0].mode, ContactMode::Sliding { direction: Vec2::new(0.0, 1.0) });
    }
}

#[test]
fn schedule_transverse() {
    let s = load("transverse_rotate_2f");
    let limit = 0.3 * 0.01 * 9.8 / 4.0;
    assert!((s.table_force_per_vertex().unwrap() - limit).abs() < 1e-15);
    let poly = s.table_polygon().unwrap();
    assert_eq!(poly.len(), 8);
    assert!(poly.iter().all(|h| (h.b - limit).abs() < 1e-15));
    for t in 0..5 {
        let c = &s.kinematics().step(t).contacts;
        assert_eq!(c.len(), 4);
        for c in c {
            assert_eq!(c.facet, None);
            assert_eq!(c.support, ContactSupport::Table { limit });
            assert_eq!(c.mode.is_sliding(), t > 0);
            if let Some(f) = c.table_sliding_force() {
                assert!((f.norm() - limit).abs() < 1e-15);
            }
        }
    }
    let w = load("transverse_wall_slide_pivot_2f");
    let k = w.kinematics();
    for t in 1..5 {
        let facet: Vec<_> =
            k.step(t).contacts.iter().filter(|c| c.facet.is_some()).map(|c| (c.vertex, c.mode)).collect();
        let slide = ContactMode::Sliding { direction: Vec2::new(1.0, 0.0) };
        assert_eq!(facet, vec![(0, slide), (1, slide)], "t = {t}");
    }
    for t in 5..10 {
        let facet: Vec<_> =
            k.step(t).contacts.iter().filter(|c| c.facet.is_some()).map(|c| (c.vertex, c.mode)).collect();
        assert_eq!(facet, vec![(1, ContactMode::Sticking)], "t = {t}");
        // The pivot vertex also rests on the table; the others slide.
        let table: Vec<_> =
            k.step(t).contacts.iter().filter(|c| c.facet.is_none()).map(|c| c.mode.is_sliding()).collect();
        assert_eq!(table, vec![true, false, true, true]);
    }
}

// ---------------------------------------------------------------------------------------------
// Validation errors
// ---------------------------------------------------------------------------------------------

const BASE: &str = r#"
[object]
vertices = [[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]]
mass = 0.01
mu = 0.5

[[environment.facets]]
name = "floor"
from = [-1.0, 0.0]
to = [1.0, 0.0]
mu = 0.1

[trajectory]
dt = 0.1
poses = [[0.0, 0.05, 0.0], [0.01, 0.05, 0.0], [0.02, 0.05, 0.0]]

[fingers]
count = 1
workspace = { min = [-0.3, 0.0], max = [0.3, 0.3] }
force_max = 1.0
"#;

fn err(text: &str) -> SceneError {
    match Scene::from_toml_str(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

fn invalid(text: &str, field: &str, needle: &str) {
    let e = err(text);
    let msg = e.to_string();
    assert_eq!(e.field(), Some(field), "{msg}");
    assert!(msg.contains(needle), "`{needle}` not in: {msg}");
}

#[test]
fn base_scene_is_valid() {
    let s = Scene::from_toml_str(BASE).unwrap();
    assert_eq!(s.name(), "scene");
    assert_eq!(s.regions().len(), 4);
    assert!(!s.plane().is_transverse());
    assert_eq!(s.plane().gravity_force(1.0), Vec2::new(0.0, -9.8));
}

#[test]
fn polygon_errors() {
    let cw = BASE.replace(
        "[[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]]",
        "[[-0.05, -0.05], [-0.05, 0.05], [0.05, 0.05], [0.05, -0.05]]",
    );
    invalid(&cw, "object.vertices", "counter-clockwise");
    let bow = BASE.replace(
        "[[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]]",
        "[[-0.05, -0.05], [0.05, 0.05], [0.05, -0.05], [-0.05, 0.05], [-0.06, 0.0]]",
    );
    invalid(&bow, "object.vertices", "intersect");
    let two =
        BASE.replace("[[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]]", "[[-0.05, -0.05], [0.05, -0.05]]");
    invalid(&two, "object.vertices", "at least 3");
    let off = BASE.replace(
        "[[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]]",
        "[[0.0, -0.05], [0.1, -0.05], [0.1, 0.05], [0.0, 0.05]]",
    );
    invalid(&off, "object.vertices", "subtract (0.050000000, 0.000000000)");
    let dup = BASE.replace(
        "[[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]]",
        "[[-0.05, -0.05], [0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]]",
    );
    invalid(&dup, "object.vertices[2]", "distinct");
    let nan = BASE.replace("[0.05, 0.05], [-0.05", "[nan, 0.05], [-0.05");
    invalid(&nan, "object.vertices[2]", "finite");
}

#[test]
fn pose_inside_environment() {
    let e = BASE.replace("[0.02, 0.05, 0.0]]", "[0.02, 0.049, 0.0]]");
    invalid(&e, "trajectory.poses[2]", "inside environment facet 0 (floor)");
    // Within the contact tolerance is fine.
    let ok = BASE.replace("[0.02, 0.05, 0.0]]", "[0.02, 0.0499999995, 0.0]]");
    Scene::from_toml_str(&ok).unwrap();
}

#[test]
fn number_domain_errors() {
    invalid(&BASE.replace("mass = 0.01", "mass = 0.0"), "object.mass", "positive");
    invalid(&BASE.replace("mass = 0.01", "mass = -1"), "object.mass", "positive");
    invalid(&BASE.replace("mass = 0.01", "mass = nan"), "object.mass", "finite");
    invalid(&BASE.replace("mass = 0.01", "mass = 0.01\ninertia = 0.0"), "object.inertia", "positive");
    invalid(&BASE.replace("dt = 0.1", "dt = 0"), "trajectory.dt", "positive");
    invalid(&BASE.replace("mu = 0.5", "mu = -0.5"), "object.mu", "≥ 0");
    invalid(&BASE.replace("mu = 0.1", "mu = -0.1"), "environment.facets[0].mu", "≥ 0");
    invalid(&BASE.replace("mu = 0.5", "mu = [0.5, 0.5]"), "object.mu", "one per facet (4)");
    invalid(&BASE.replace("mu = 0.5", "mu = [0.5, 0.5, inf, 0.5]"), "object.mu[2]", "finite");
    invalid(&BASE.replace("mu = 0.5", "mu = 0.5\nfinger_facets = [1, 4]"), "object.finger_facets[1]", "0..4");
    invalid(&BASE.replace("mu = 0.5", "mu = 0.5\nfinger_facet_margin = 0.5"), "object.finger_facet_margin", "[0, 0.5)");
    invalid(&BASE.replace("count = 1", "count = 0"), "fingers.count", "between 1 and 16");
    // a huge count exhausted memory before any message
    invalid(&BASE.replace("count = 1", "count = 100000000000"), "fingers.count", "between 1 and 16");
    // numbers so large that the model's products overflow (1e300 gave an infinite Hessian entry)
    invalid(&BASE.replace("mu = 0.5", "mu = 1e300"), "object.mu", "magnitude at most 1e6");
    invalid(&BASE.replace("force_max = 1.0", "force_max = 1e300"), "fingers.force_max", "magnitude at most 1e6");
    invalid(&BASE.replace("max = [0.3, 0.3]", "max = [1e300, 0.3]"), "fingers.workspace.max", "magnitude at most 1e6");
    invalid(&BASE.replace("[0.02, 0.05, 0.0]]", "[0.02, 0.05, 1e20]]"), "trajectory.poses[2]", "magnitude at most 1e6");
    invalid(&BASE.replace("dt = 0.1", "dt = 1e-300"), "trajectory.dt", "at least 1e-4");
    invalid(&BASE.replace("force_max = 1.0", "force_max = 0.0"), "fingers.force_max", "positive");
    invalid(&BASE.replace("max = [0.3, 0.3]", "max = [0.3, -0.3]"), "fingers.workspace", "min < max");
    invalid(&BASE.replace("to = [1.0, 0.0]", "to = [-1.0, 0.0]"), "environment.facets[0].to", "distinct");
    let few = BASE.replace(
        "poses = [[0.0, 0.05, 0.0], [0.01, 0.05, 0.0], [0.02, 0.05, 0.0]]",
        "poses = [[0.0, 0.05, 0.0], [0.01, 0.05, 0.0]]",
    );
    invalid(&few, "trajectory.poses", "at least 3 poses");
    invalid(&(BASE.to_string() + "\n[model]\nmccormick_pieces = 0\n"), "model.mccormick_pieces", "between 1 and 64");
    let many = BASE.to_string() + "\n[model]\nmccormick_pieces = 1000000000000000000\n";
    invalid(&many, "model.mccormick_pieces", "between 1 and 64");
    invalid(
        &(BASE.to_string() + "\n[model]\ntable_polygon_sides = 2\n"),
        "model.table_polygon_sides",
        "between 3 and 64",
    );
    let sides = BASE.to_string() + "\n[model]\ntable_polygon_sides = 1000000000000\n";
    invalid(&sides, "model.table_polygon_sides", "between 3 and 64");
    invalid(&(BASE.to_string() + "\n[cost]\nmargin = -1.0\n"), "cost.margin", "≥ 0");
    invalid(&(BASE.to_string() + "\n[plane]\nkind = \"transverse\"\ntable_mu = -0.3\n"), "plane.table_mu", "≥ 0");
}

#[test]
fn arrays_of_the_wrong_length_are_errors_not_truncated() {
    // serde's fixed-size arrays through the toml crate dropped the extra elements silently
    for (from, to) in [
        ("[0.02, 0.05, 0.0]]", "[0.02, 0.05, 0.0, 1.0]]"),
        ("[0.05, 0.05], [-0.05, 0.05]]", "[0.05, 0.05], [-0.05, 0.05, 9.0]]"),
        ("min = [-0.3, 0.0]", "min = [-0.3, 0.0, 1.0]"),
        ("from = [-1.0, 0.0]", "from = [-1.0, 0.0, 5.0]"),
        ("to = [1.0, 0.0]", "to = [1.0]"),
    ] {
        let text = BASE.replace(from, to);
        assert_ne!(text, BASE, "{from} is in the base scene");
        match err(&text) {
            SceneError::Parse { message, .. } => assert!(message.contains("expected an array of exactly"), "{message}"),
            e => panic!("expected a parse error, got {e}"),
        }
    }
    let regions = BASE.to_string()
        + "\n[regions]\nmode = \"explicit\"\n[[regions.list]]\nobject = [{ a = [1.0, 0.0, 7.0], b = 1.0 }]\n";
    assert!(matches!(err(&regions), SceneError::Parse { message, .. } if message.contains("exactly 2")));
}

#[test]
fn region_errors() {
    let explicit_empty = BASE.to_string() + "\n[regions]\nmode = \"explicit\"\n";
    invalid(&explicit_empty, "regions.list", "at least one");
    let zero = BASE.to_string()
        + "\n[regions]\nmode = \"explicit\"\n[[regions.list]]\nobject = [{ a = [0.0, 0.0], b = 1.0 }]\n";
    invalid(&zero, "regions.list[0].object[0]", "non-zero");
    // x ≤ −0.05 and x ≥ 0.05: no point, so no plan could ever use the region
    let empty = BASE.to_string()
        + "\n[regions]\nmode = \"explicit\"\n[[regions.list]]\n\
           object = [{ a = [1.0, 0.0], b = -0.05 }, { a = [-1.0, 0.0], b = -0.05 }]\n";
    invalid(&empty, "regions.list[0].object", "has an interior");
    // a line (x ≤ 0 and x ≥ 0) has no interior either; in the world frame too
    let line = BASE.to_string()
        + "\n[regions]\nmode = \"explicit\"\n[[regions.list]]\n\
           world = [{ a = [1.0, 0.0], b = 0.0 }, { a = [-1.0, 0.0], b = 0.0 }]\n";
    invalid(&line, "regions.list[0].world", "has an interior");
    // a thin but real slab is fine
    let slab = BASE.to_string()
        + "\n[regions]\nmode = \"explicit\"\n[[regions.list]]\n\
           world = [{ a = [1.0, 0.0], b = 0.001 }, { a = [-1.0, 0.0], b = 0.0 }]\n";
    assert!(Scene::from_toml_str(&slab).is_ok());
    let auto_list =
        BASE.to_string() + "\n[regions]\nmode = \"auto\"\n[[regions.list]]\nobject = [{ a = [1.0, 0.0], b = 1.0 }]\n";
    invalid(&auto_list, "regions.list", "auto");
    let tool = BASE.replace(
        "[[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]]",
        "[[-0.089285714, 0.05], [-0.089285714, -0.05], [0.060714286, -0.05], [0.060714286, -0.025], [0.110714286, -0.025], [0.110714286, 0.025], [0.060714286, 0.025], [0.060714286, 0.05]]",
    );
    invalid(&tool, "regions.mode", "non-convex");
}

#[test]
fn unknown_fields_are_rejected() {
    for (text, needle) in [
        (BASE.to_string() + "\ncolour = \"red\"\n", "colour"),
        (BASE.replace("mass = 0.01", "mass = 0.01\nmas = 1"), "mas"),
        (BASE.replace("name = \"floor\"", "name = \"floor\"\nfriction = 0.1"), "friction"),
        (BASE.to_string() + "\n[plane]\nkind = \"sagittal\"\ntable_mu = 0.3\n", "table_mu"),
        (BASE.to_string() + "\n[plane]\nkind = \"vertical\"\n", "vertical"),
        (BASE.replace("dt = 0.1", "dt = 0.1\nbefore = \"moving\""), "moving"),
        (BASE.to_string() + "\n[regions]\nmode = \"explicit\"\n[[regions.list]]\nobjects = []\n", "objects"),
        (BASE.replace("force_max = 1.0", "force_max = 1.0\nforce_min = 0.0"), "force_min"),
    ] {
        match err(&text) {
            SceneError::Parse { message, .. } => assert!(message.contains(needle), "{needle}: {message}"),
            e => panic!("expected a parse error, got {e}"),
        }
    }
    // A missing required field is named.
    match err(&BASE.replace("mass = 0.01\n", "")) {
        SceneError::Parse { message, .. } => assert!(message.contains("mass"), "{message}"),
        e => panic!("{e}"),
    }
}

#[test]
fn errors_carry_the_file_path() {
    let dir = std::env::temp_dir().join(format!("mico-contact-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad_scene.toml");
    std::fs::write(&bad, BASE.replace("dt = 0.1", "dt = -0.1")).unwrap();
    let msg = Scene::load(&bad).unwrap_err().to_string();
    assert!(msg.contains("bad_scene.toml") && msg.contains("trajectory.dt"), "{msg}");
    let unparsable = dir.join("unparsable.toml");
    std::fs::write(&unparsable, "[object\n").unwrap();
    let msg = Scene::load(&unparsable).unwrap_err().to_string();
    assert!(msg.contains("unparsable.toml"), "{msg}");
    let missing = dir.join("missing.toml");
    let e = Scene::load(&missing).unwrap_err();
    assert!(matches!(e, SceneError::Io { .. }) && e.to_string().contains("missing.toml"));
    // The file stem names a scene without a name.
    let good = dir.join("my_scene.toml");
    std::fs::write(&good, BASE).unwrap();
    assert_eq!(Scene::load(&good).unwrap().name(), "my_scene");
    std::fs::remove_dir_all(&dir).ok();
}
