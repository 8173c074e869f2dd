//! SVG storyboards and animations: well-formed XML with the expected elements.

use crate::common::{block_slide_solution, load, scenes_dir, transverse_rotate_solution};
use mico_contact::render::{animation_svg, storyboard_svg, RenderOptions};
use mico_contact::Scene;

fn parse(svg: &str) -> roxmltree::Document<'_> {
    roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("not well-formed XML: {e}"))
}

fn count_class(doc: &roxmltree::Document, tag: &str, class_prefix: &str) -> usize {
    doc.descendants()
        .filter(|n| n.has_tag_name(tag))
        .filter(|n| n.attribute("class").is_some_and(|c| c.split(' ').any(|w| w == class_prefix)))
        .count()
}

fn save(name: &str, svg: &str) {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("render");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(name), svg).unwrap();
}

#[test]
fn storyboard_of_the_block_slide() {
    let scene = load("block_slide_1f");
    let sol = block_slide_solution(&scene, 0.0);
    let svg = storyboard_svg(&scene, Some(&sol), &RenderOptions::default()).unwrap();
    save("plan_block_slide_1f.svg", &svg);
    let doc = parse(&svg);
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    assert_eq!(count_class(&doc, "polygon", "object"), 5);
    for t in 0..5 {
        assert_eq!(count_class(&doc, "polygon", &format!("step-{t}")), 1);
    }
    assert_eq!(count_class(&doc, "polygon", "ghost"), 4);
    assert_eq!(count_class(&doc, "circle", "finger"), 5);
    // The finger pushes at t = 1..4; the floor pushes at both bottom vertices at every step.
    assert_eq!(count_class(&doc, "line", "finger-force"), 4);
    assert_eq!(count_class(&doc, "line", "env-force"), 10);
    assert_eq!(count_class(&doc, "line", "env-facet"), 5);
    assert!(svg.contains("force scale: 1 N"), "legend states the scale");
    assert!(svg.contains("block_slide_1f — optimal (hand)"));
    // Finger forces are green, environment forces blue.
    let colour = |class: &str| {
        doc.descendants()
            .find(|n| n.attribute("class") == Some(class))
            .and_then(|n| n.attribute("stroke"))
            .unwrap()
            .to_string()
    };
    assert_eq!(colour("finger-force"), "#2ca02c");
    assert_eq!(colour("env-force"), "#1f4fd6");
}

#[test]
fn animation_of_the_transverse_rotation() {
    let scene = load("transverse_rotate_2f");
    let sol = transverse_rotate_solution(&scene);
    let svg = animation_svg(&scene, Some(&sol), &RenderOptions::default()).unwrap();
    save("plan_transverse_rotate_2f_anim.svg", &svg);
    let doc = parse(&svg);
    let frames: Vec<_> = doc.descendants().filter(|n| n.attribute("class") == Some("frame")).collect();
    assert_eq!(frames.len(), 5);
    for (t, f) in frames.iter().enumerate() {
        let anim = f.children().find(|c| c.has_tag_name("animate")).unwrap();
        assert_eq!(anim.attribute("attributeName"), Some("visibility"));
        assert_eq!(anim.attribute("repeatCount"), Some("indefinite"));
        assert_eq!(anim.attribute("dur"), Some("4.000s"));
        assert_eq!(f.attribute("visibility"), Some(if t == 0 { "visible" } else { "hidden" }));
        let values = anim.attribute("values").unwrap().split(';').count();
        let times = anim.attribute("keyTimes").unwrap().split(';').count();
        assert_eq!(values, times);
    }
    assert_eq!(count_class(&doc, "polygon", "object"), 5);
    assert_eq!(count_class(&doc, "polygon", "trail"), 5);
    assert_eq!(count_class(&doc, "circle", "finger"), 10);
    assert_eq!(count_class(&doc, "rect", "table"), 1);
    let story = storyboard_svg(&scene, Some(&sol), &RenderOptions::default()).unwrap();
    save("plan_transverse_rotate_2f.svg", &story);
    parse(&story);
}

#[test]
fn every_scene_renders_without_a_solution() {
    let dir = scenes_dir();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let scene = Scene::load(&path).unwrap();
        let svg = storyboard_svg(&scene, None, &RenderOptions::default()).unwrap();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        save(&format!("{name}.svg"), &svg);
        let doc = parse(&svg);
        assert_eq!(count_class(&doc, "polygon", "object"), scene.steps(), "{name}");
        assert_eq!(count_class(&doc, "circle", "finger"), 0);
        let anim = animation_svg(&scene, None, &RenderOptions { columns: 3, ..RenderOptions::default() }).unwrap();
        parse(&anim);
    }
}

#[test]
fn titles_are_escaped_and_mismatches_rejected() {
    let scene = load("block_slide_1f");
    let sol = block_slide_solution(&scene, 0.0);
    let opts = RenderOptions { title: Some("a < b & \"c\"".into()), ..RenderOptions::default() };
    let svg = storyboard_svg(&scene, Some(&sol), &opts).unwrap();
    assert!(svg.contains("a &lt; b &amp; &quot;c&quot;"));
    parse(&svg);
    let other = load("wall_push_pivot_lift_2f");
    assert!(storyboard_svg(&other, Some(&sol), &RenderOptions::default()).is_err());
    let mut bad = sol.clone();
    bad.steps[0].environment[0].vertex = 7;
    assert!(animation_svg(&scene, Some(&bad), &RenderOptions::default()).is_err());
}
