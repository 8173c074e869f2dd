//! Exact plans computed independently for the feasible scenes of the paper's set (see
//! `tests/data/plans/README.md`) pass the verifier, and render.

use crate::common::load;
use mico_contact::render::{animation_svg, storyboard_svg, RenderOptions};
use mico_contact::{verify, Solution, Tolerances};

#[test]
fn exact_plans_pass_the_verifier_and_render() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/plans");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "json") {
            continue;
        }
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let scene = load(&name);
        let sol = Solution::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let tight = Tolerances { torque: 1e-8, force: 1e-8, position: 1e-6 };
        let r = verify(&scene, &sol, &tight).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(r.passed(), "{name}:\n{r}");
        let regions = r.check("finger_region").unwrap();
        assert_eq!(regions.evaluated, scene.steps() * scene.fingers().count, "{name}");
        // Some finger pushes, and sticks, in every plan.
        assert!(r.check("finger_sticking").unwrap().evaluated > 0, "{name}");
        let svg = storyboard_svg(&scene, Some(&sol), &RenderOptions::default()).unwrap();
        roxmltree::Document::parse(&svg).unwrap();
        let anim = animation_svg(&scene, Some(&sol), &RenderOptions::default()).unwrap();
        roxmltree::Document::parse(&anim).unwrap();
        let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("render");
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join(format!("exact_{name}.svg")), svg).unwrap();
        std::fs::write(out.join(format!("exact_{name}_anim.svg")), anim).unwrap();
        names.push(name);
    }
    names.sort();
    assert_eq!(
        names,
        [
            "block_lift_2f",
            "block_pivot_2f",
            "block_slide_1f",
            "tool_pivot_1f",
            "tool_slide_1f",
            "transverse_rotate_2f",
            "transverse_wall_slide_pivot_2f",
            "triangle_pivot_2f",
            "wall_push_pivot_lift_2f",
        ]
    );
}
