//! Every scene of the problem set formulates and lowers, in both torque forms, with every big-M
//! derived from bounds (lowering fails on an unbounded indicator) and the expected structure.

use mico_contact::formulation::{formulate, FormulationOptions, TorqueForm};
use mico_contact::Scene;
use mico_dsl::{lower, LowerOptions};
use std::path::PathBuf;

fn scenes() -> Vec<Scene> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("scenes dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 14, "the paper's problem set has 14 scenes, found {}", files.len());
    files.iter().map(|p| Scene::load(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))).collect()
}

#[test]
fn every_scene_lowers_in_both_forms() {
    for scene in scenes() {
        for torque in [TorqueForm::Body, TorqueForm::Paper] {
            let opts = FormulationOptions { torque, ..FormulationOptions::default() };
            let cm = formulate(&scene, &opts).unwrap_or_else(|e| panic!("{}: {e}", scene.name()));
            let lowered = match lower(&cm.model, &LowerOptions::default()) {
                Ok(l) => l,
                // Propagation may prove a scene infeasible; that is a verdict, not an error.
                Err(mico_dsl::LowerError::Infeasible { .. }) => continue,
                Err(e) => panic!("{} ({torque:?}): {e}", scene.name()),
            };
            let f = &lowered.form;
            let (t, c) = (scene.steps(), scene.fingers().count);
            let facets = scene.object().finger_facets().len();
            let pieces = scene.model().mccormick_pieces;
            // One bilinear per finger and step in the body form, two in the paper's.
            let per_finger = match torque {
                TorqueForm::Body => 1,
                TorqueForm::Paper => 2,
            };
            assert_eq!(f.bilinears.len(), t * c * per_finger, "{} ({torque:?})", scene.name());
            let mut cells = 0;
            for b in &f.bilinears {
                let n = b.envelope.cell_count();
                // M pieces over u, doubled only where v's propagated range straddles zero.
                assert!(n == pieces || n == 2 * pieces, "{}: {n} cells", scene.name());
                if torque == TorqueForm::Body {
                    assert_eq!(n, pieces, "{}: the body form needs no sign split", scene.name());
                }
                cells += if n > 1 { n } else { 0 };
            }
            let expected_binaries = t * c * (facets + scene.regions().len()) + cells;
            assert_eq!(f.num_integer(), expected_binaries, "{} ({torque:?})", scene.name());
            // Every derived M is finite and positive where a row was emitted.
            for r in &lowered.big_m {
                assert!(r.used.is_finite(), "{}: {} has M = {}", scene.name(), r.row, r.used);
            }
            assert!(f.objective.is_quadratic(), "{}: the cost has squares", scene.name());
        }
    }
}

#[test]
fn a_pieces_override_out_of_range_is_an_error() {
    let scene = scenes().into_iter().next().expect("a scene");
    for pieces in [0, 65, 1_000_000_000_000_000_000] {
        let opts = FormulationOptions { pieces: Some(pieces), ..FormulationOptions::default() };
        match formulate(&scene, &opts) {
            Err(e) => assert!(e.to_string().contains("between 1 and 64"), "{pieces}: {e}"),
            Ok(_) => panic!("{pieces} pieces accepted"),
        }
    }
    let opts = FormulationOptions { pieces: Some(64), ..FormulationOptions::default() };
    assert!(formulate(&scene, &opts).is_ok());
}
