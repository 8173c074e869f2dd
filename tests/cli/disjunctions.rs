//! `--disjunctions` on `mico solve` and `mico bench`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn mico(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mico")).args(args).output().expect("run mico")
}

fn scene(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("contact/scenes").join(format!("{name}.toml")).display().to_string()
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_disjunctions");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn solve_takes_the_lowering_and_writes_its_rows() {
    let backend = mico::backends::BackendKind::compiled()[0].name();
    for lowering in ["hull", "bigm"] {
        let lp = tmp(&format!("block_lift_1f_{lowering}.lp"));
        let o = mico(&[
            "solve",
            &scene("block_lift_1f"),
            "--backend",
            backend,
            "--time-limit",
            "8",
            "--disjunctions",
            lowering,
            "--write-lp",
            lp.to_str().unwrap(),
        ]);
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{lowering}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(stdout.contains("infeasible"), "{lowering}: {stdout}");
        let text = std::fs::read_to_string(&lp).unwrap();
        // big-M rows of CT3 (`ct3_p…_ub`) exactly without the hull, free copies exactly with it
        let big_m_rows = text.lines().filter(|l| l.trim_start().starts_with("ct3_p") && l.contains("_ub:")).count();
        let free_rows = text.lines().filter(|l| l.contains("_free_hi_")).count();
        match lowering {
            "hull" => assert!(big_m_rows == 0 && free_rows > 0, "hull: {big_m_rows} big-M rows, {free_rows} free"),
            _ => assert!(big_m_rows > 0 && free_rows == 0, "bigm: {big_m_rows} big-M rows, {free_rows} free"),
        }
    }
    let o = mico(&["solve", &scene("block_lift_1f"), "--disjunctions", "convex"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected bigm or hull"));
}

#[test]
fn bench_compares_the_lowerings_side_by_side() {
    let dir = tmp("scenes");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(scene("block_lift_1f"), dir.join("block_lift_1f.toml")).unwrap();
    let csv = tmp("bench.csv");
    let backend = mico::backends::BackendKind::compiled()[0].name();
    let o = mico(&[
        "bench",
        "--scenes",
        dir.to_str().unwrap(),
        "--backends",
        backend,
        "--repeat",
        "1",
        "--time-limit",
        "8",
        "--disjunctions",
        "bigm,hull",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("scene,formulation,symmetry,disjunctions,backend,status"), "{}", lines[0]);
    assert_eq!(lines.len(), 3, "{text}");
    assert!(lines[1].starts_with(&format!("block_lift_1f,body,on,bigm,{backend},infeasible")), "{}", lines[1]);
    assert!(lines[2].starts_with(&format!("block_lift_1f,body,on,hull,{backend},infeasible")), "{}", lines[2]);
}
