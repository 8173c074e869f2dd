//! The `mico` program end to end: exit codes, printed fields, files written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn mico(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mico")).args(args).output().expect("run mico")
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn data(name: &str) -> String {
    root().join("tests/data").join(name).display().to_string()
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// `bnb`'s default thread count on a scene, as the README states it: the machine's cores, up
/// to 2 (written out here rather than taken from the CLI, so that the tests check the rule).
fn default_bnb_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get().min(2))
}

#[test]
fn mps_solves_small_mip_on_every_backend_and_writes_json() {
    for backend in mico::backends::BackendKind::compiled() {
        let out = tmp(&format!("small_mip_{backend}.json"));
        let o = mico(&[
            "mps",
            &data("small_mip.mps"),
            "--backend",
            backend.name(),
            "--time-limit",
            "30",
            "--json",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{backend}: {}", String::from_utf8_lossy(&o.stderr));
        let j = json(&out);
        assert_eq!(j["status"], "optimal");
        assert_eq!(j["backend"], backend.name());
        let obj = j["objective"].as_f64().unwrap();
        assert!((obj - 3.236842105263158).abs() < 1e-6 * 3.24, "{backend}: {obj}");
        for field in ["bound", "gap", "nodes", "solve_seconds"] {
            assert!(j.get(field).is_some(), "{field}");
        }
    }
}

#[test]
fn mps_reports_infeasibility_with_exit_zero() {
    let o = mico(&["mps", &data("infeasible-mip0.mps"), "--time-limit", "30"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("infeasible"));
}

#[test]
fn unknown_backend_is_a_clear_error() {
    let o = mico(&["mps", &data("afiro.mps"), "--backend", "gurobi"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown backend `gurobi`"));
}

#[test]
fn convert_writes_lp_and_mps_that_read_back() {
    let lp = tmp("adlittle.lp");
    let o = mico(&["convert", &data("adlittle.mps"), lp.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&lp).unwrap();
    assert!(text.contains("Subject To") || text.contains("subject to"));
    let mps = tmp("adlittle.mps");
    assert!(mico(&["convert", &data("adlittle.mps"), mps.to_str().unwrap()]).status.success());
    let back = mico::dsl::io::read_mps_file(&mps).unwrap();
    let orig = mico::dsl::io::read_mps_file(data("adlittle.mps")).unwrap();
    assert_eq!(back.num_vars(), orig.num_vars());
    assert_eq!(back.constraints().len(), orig.constraints().len());
    let bad = mico(&["convert", &data("afiro.mps"), tmp("afiro.txt").to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("expected `.mps` or `.lp`"));
}

#[test]
fn solve_then_verify_a_scene() {
    let scene = root().join("contact/scenes/block_slide_1f.toml");
    let (plan, svg, anim, lp) = (tmp("slide.json"), tmp("slide.svg"), tmp("slide_anim.svg"), tmp("slide.lp"));
    // Exact mode: a plain solve's plan need only satisfy the relaxation (verdict `relaxed`,
    // which `verify` rejects); which optimum a backend lands on among ties is luck.
    let o = mico(&[
        "solve",
        scene.to_str().unwrap(),
        "--exact",
        "--time-limit",
        "30",
        "--json",
        plan.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--animation",
        anim.to_str().unwrap(),
        "--write-lp",
        lp.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}{}", String::from_utf8_lossy(&o.stderr));
    for field in ["status", "objective", "bound", "nodes", "verdict"] {
        assert!(stdout.contains(field), "{field} missing from:\n{stdout}");
    }
    let j = json(&plan);
    assert_eq!(j["status"], "optimal");
    assert_eq!(j["steps"].as_array().unwrap().len(), 5);
    assert!(
        std::fs::read_to_string(&svg).unwrap().starts_with("<svg")
            || std::fs::read_to_string(&svg).unwrap().contains("<svg")
    );
    assert!(std::fs::read_to_string(&anim).unwrap().contains("<animate"));
    assert!(std::fs::metadata(&lp).unwrap().len() > 0);

    let v = mico(&["verify", scene.to_str().unwrap(), plan.to_str().unwrap()]);
    assert_eq!(v.status.code(), Some(0), "{}", String::from_utf8_lossy(&v.stdout));

    // A plan whose finger force is changed no longer balances: exit 1.
    let mut bad = j.clone();
    let f = bad["steps"][2]["fingers"][0]["force"][0].as_f64().unwrap();
    bad["steps"][2]["fingers"][0]["force"][0] = serde_json::json!(f + 0.01);
    let bad_path = tmp("slide_bad.json");
    std::fs::write(&bad_path, serde_json::to_string(&bad).unwrap()).unwrap();
    let v = mico(&["verify", scene.to_str().unwrap(), bad_path.to_str().unwrap()]);
    assert_eq!(v.status.code(), Some(1));

    // Bad input: exit 2 with the reason.
    let v = mico(&["verify", scene.to_str().unwrap(), "/nonexistent/plan.json"]);
    assert_eq!(v.status.code(), Some(2));
    let v = mico(&["verify", scene.to_str().unwrap(), plan.to_str().unwrap(), "--tolerance-torque=-1"]);
    assert_eq!(v.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&v.stderr).contains("--tolerance-torque"));
}

#[test]
fn exact_mode_proves_a_one_finger_pivot_infeasible() {
    let scene = root().join("contact/scenes/block_pivot_1f.toml");
    let o = mico(&["solve", scene.to_str().unwrap(), "--exact", "--time-limit", "30"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("proven_infeasible"));
}

#[test]
fn print_bounds_lists_real_big_m_rows_and_envelopes() {
    use mico::contact::formulation::{formulate, FormulationOptions};
    use mico::contact::Scene;
    use mico::dsl::{lower, LowerOptions};
    let path = root().join("contact/scenes/block_slide_1f.toml");
    let o = mico(&["solve", path.to_str().unwrap(), "--time-limit", "30", "--print-bounds"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}{}", String::from_utf8_lossy(&o.stderr));
    // The table comes before the solve's summary.
    let table_at = stdout.find("big-M (").unwrap_or_else(|| panic!("no big-M table in:\n{stdout}"));
    assert!(table_at < stdout.find("status ").unwrap_or(0), "{stdout}");

    // The same numbers as the library's lowering of the same model (the CLI's defaults).
    let scene = Scene::load(&path).unwrap();
    let cm = formulate(&scene, &FormulationOptions { branching_priorities: true, ..Default::default() }).unwrap();
    let l = lower(&cm.model, &LowerOptions::default()).unwrap();
    assert!(stdout.contains(&format!("big-M ({} sides)", l.big_m.len())), "{stdout}");
    let rec = l.big_m.iter().find(|r| r.row.starts_with("ct7[0][2]") && r.used > 0.0).expect("a CT7 big-M");
    let line = stdout.lines().find(|s| s.trim_start().starts_with(&format!("{} ", rec.row))).unwrap_or_else(|| {
        panic!("row {} missing from:\n{stdout}", rec.row);
    });
    let binary = &l.form.columns[rec.binary].name;
    assert!(binary.starts_with("R[0][2]"), "{binary}");
    assert!(line.contains(binary.as_str()) && line.contains(&format!("{:.5e}", rec.used)), "{line}");
    assert!(line.contains("bounds: aᵀx ∈"), "{line}");

    assert!(stdout.contains(&format!("McCormick envelopes ({})", l.form.bilinears.len())), "{stdout}");
    let b = &l.form.bilinears[0];
    let w = &l.form.columns[b.w].name;
    let env = stdout.lines().find(|s| s.trim_start().starts_with(&format!("{w} "))).expect("envelope line");
    let breaks: Vec<String> = b.envelope.u_breaks.iter().map(|x| format!("{x:.5e}")).collect();
    assert_eq!(breaks.len(), scene.model().mccormick_pieces + 1);
    assert!(env.contains(&breaks.join(", ")), "{env}");
    assert!(env.contains(&l.form.columns[b.u].name) && env.contains(&l.form.columns[b.v].name), "{env}");

    // Without the flag, no table.
    let o = mico(&["solve", path.to_str().unwrap(), "--time-limit", "30"]);
    assert!(!String::from_utf8_lossy(&o.stdout).contains("big-M ("));
}

#[test]
fn bench_only_runs_the_named_scenes_and_rejects_unknown_ones() {
    let scenes = root().join("contact/scenes").display().to_string();
    let out = mico(&["bench", "--scenes", &scenes, "--only", "block_lift_1f", "--repeat", "1", "--time-limit", "8"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("block_lift_1f"), "{table}");
    assert!(!table.contains("block_lift_2f"), "{table}");
    let out = mico(&["bench", "--scenes", &scenes, "--only", "no_such_scene"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no_such_scene"), "{err}");
}

#[test]
fn bench_prints_the_bounds_of_each_scene_and_formulation() {
    let o = mico(&[
        "bench",
        "--only",
        "block_slide_1f,block_lift_1f",
        "--formulations",
        "body,paper",
        "--repeat",
        "1",
        "--time-limit",
        "30",
        "--print-bounds",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}{}", String::from_utf8_lossy(&o.stderr));
    // one table per scene and torque form, each before the comparison table
    for head in ["== block_slide_1f / body", "== block_slide_1f / paper", "== block_lift_1f / body"] {
        let at = stdout.find(head).unwrap_or_else(|| panic!("no `{head}` in:\n{stdout}"));
        assert!(stdout[at..].contains("big-M ("), "{stdout}");
        assert!(at < stdout.find("median of 1 runs").unwrap_or(0), "{stdout}");
    }
    assert_eq!(stdout.matches("big-M (").count(), 4, "{stdout}");
    // the model's settings head the comparison
    assert!(
        stdout.contains(
            "cost force,acceleration,margin, priorities on, force hull on, force cost auto, reach on, torque hull off, \
             region cuts on, transition cuts off"
        ),
        "{stdout}"
    );
}

#[test]
fn solve_runs_bnb_by_default_and_races_on_request() {
    let compiled = mico::backends::BackendKind::compiled();
    let scene = root().join("contact/scenes/block_slide_1f.toml");
    let run = |extra: &[&str]| {
        let mut args = vec!["solve", scene.to_str().unwrap(), "--time-limit", "30"];
        args.extend_from_slice(extra);
        let o = mico(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let field = |out: &str, name: &str| {
        out.lines().find_map(|l| l.strip_prefix(name).map(|v| v.trim().to_string())).unwrap_or_default()
    };
    let out = run(&[]);
    assert_eq!(field(&out, "status"), "optimal", "{out}");
    // the time before the solve, which `seconds` does not cover, has its own line
    let prepare = field(&out, "prepare");
    let before: f64 = prepare.split_whitespace().next().and_then(|v| v.parse().ok()).unwrap_or(-1.0);
    assert!(before >= 0.0 && prepare.ends_with("(reach bounds, formulation, lowering)"), "{out}");
    // the default: bnb when compiled (with the machine's cores up to 2), no race
    let expected = if compiled.contains(&mico::backends::BackendKind::Bnb) { "bnb" } else { compiled[0].name() };
    assert_eq!(field(&out, "backend"), expected, "{out}");
    assert!(field(&out, "race").is_empty(), "{out}");
    if expected == "bnb" {
        assert_eq!(field(&out, "threads"), format!("{} per backend", default_bnb_threads()), "{out}");
        assert_eq!(field(&run(&["--threads", "1"]), "threads"), "1 per backend", "--threads 1");
    }
    if compiled.len() < 2 {
        return;
    }
    // the race on request: one thread per entrant, the winner named
    let out = run(&["--backend", "race"]);
    assert_eq!(field(&out, "threads"), "1 per backend", "{out}");
    let backend = field(&out, "backend");
    assert!(backend == "highs" || backend == "bnb", "{out}");
    let race = field(&out, "race");
    assert!(race.starts_with(&format!("{backend} decided first after ")), "{out}");
    let loser = if backend == "highs" { "bnb" } else { "highs" };
    assert!(race.contains(&format!("{loser} ")), "{out}");
}

/// Runs `mico` with `args`, expects exit code 2 (an error) and returns its stderr.
fn fails(args: &[&str]) -> String {
    let o = mico(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{args:?} should fail: {err}");
    err
}

#[test]
fn nonsense_solver_flags_are_errors_that_name_the_flag() {
    let mps = data("small_mip.mps");
    // too large for a Duration (this panicked), a relative gap that calls anything optimal,
    // and a thread count that would stall the machine
    assert!(fails(&["mps", &mps, "--time-limit", "1e300"]).contains("--time-limit 1e300 is invalid"));
    assert!(fails(&["mps", &mps, "--gap", "2"]).contains("--gap 2 is invalid"));
    assert!(fails(&["mps", &mps, "--gap", "1"]).contains("[0, 1)"));
    assert!(fails(&["mps", &mps, "--threads", "100000"]).contains("--threads 100000 is invalid"));
    assert!(fails(&["mps", &mps, "--json", "/no/such/folder/r.json"]).contains("does not exist"));
    assert!(fails(&["convert", &mps, "/no/such/folder/m.lp"]).contains("does not exist"));
}

#[test]
fn solve_checks_its_flags_and_output_paths_before_solving() {
    let scene = root().join("contact/scenes/block_lift_1f.toml").display().to_string();
    assert!(fails(&["solve", &scene, "--cost", ","]).contains("empty cost term"));
    assert!(fails(&["solve", &scene, "--cost", "force,force"]).contains("listed twice"));
    assert!(fails(&["solve", &scene, "--pieces", "65"]).contains("between 1 and 64"));
    // exact-mode settings without exact mode would be ignored
    assert!(fails(&["solve", &scene, "--tolerance", "1e-3"]).contains("--exact"));
    // a pass count that is not a count
    assert!(fails(&["solve", &scene, "--tighten-passes", "two"]).contains("--tighten-passes"));
    assert!(fails(&["solve", &scene, "--json", "/no/such/folder/plan.json"]).contains("does not exist"));
    let lp = tmp("model_written_as_mps.lp");
    assert!(fails(&["solve", &scene, "--write-mps", lp.to_str().unwrap()]).contains("use --write-lp"));
    assert!(!lp.exists(), "nothing is written when a flag is rejected");
}

#[test]
fn bench_rejects_flags_it_would_ignore_or_repeat() {
    fn with<'a>(extra: &[&'a str]) -> Vec<&'a str> {
        [&["bench", "--only", "block_lift_1f", "--repeat", "1"][..], extra].concat()
    }
    assert!(fails(&with(&["--formulation", "paper"])).contains("--formulations"));
    assert!(fails(&with(&["--backends", "highs,highs"])).contains("listed twice"));
    assert!(fails(&with(&["--symmetry", "on,on"])).contains("listed twice"));
    assert!(fails(&with(&["--formulations", "body,body"])).contains("listed twice"));
    assert!(fails(&with(&["--csv", "/no/such/folder/bench.csv"])).contains("does not exist"));
}

#[test]
fn bench_only_skips_a_broken_scene_it_was_not_asked_for() {
    let dir = tmp("bench_with_a_broken_scene");
    std::fs::create_dir_all(&dir).unwrap();
    let good = root().join("contact/scenes/block_lift_1f.toml");
    std::fs::copy(&good, dir.join("block_lift_1f.toml")).unwrap();
    std::fs::write(dir.join("broken.toml"), "[object]\nmass = \"heavy\"\n").unwrap();
    let d = dir.to_str().unwrap();
    let o = mico(&["bench", "--scenes", d, "--only", "block_lift_1f", "--repeat", "1", "--backends", "highs"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("skipped"), "the broken scene is reported");
    assert!(String::from_utf8_lossy(&o.stdout).contains("block_lift_1f"));
    // named, the broken scene's own error is the answer
    let e = fails(&["bench", "--scenes", d, "--only", "broken", "--repeat", "1"]);
    assert!(e.contains("broken.toml") && e.contains("mass"), "{e}");
    // a name that no loaded scene has: that is the error, and the broken file is listed
    let e = fails(&["bench", "--scenes", d, "--only", "typo", "--repeat", "1"]);
    assert!(e.contains("no scene named `typo`") && e.contains("broken.toml"), "{e}");
}

#[test]
fn a_scene_decided_by_bound_propagation_says_why() {
    let o = mico(&["solve", &data("unreachable_regions.toml")]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("backend    none"), "{out}");
    assert!(out.contains("reason     bound propagation"), "{out}");
    assert!(out.contains("verdict    proven_infeasible"), "{out}");
    // there is no standard form to write: said, not silently skipped
    let mps = tmp("unreachable_regions.mps");
    let o = mico(&["solve", &data("unreachable_regions.toml"), "--write-mps", mps.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("nothing written"));
    assert!(!mps.exists());
    // a scene the backends decide has no such line
    let o = mico(&["solve", &root().join("contact/scenes/block_lift_1f.toml").display().to_string()]);
    assert!(!String::from_utf8_lossy(&o.stdout).contains("reason "));
}

#[test]
fn solve_takes_the_torque_hull_and_writes_and_prints_its_rows() {
    let scene = root().join("contact/scenes/block_lift_1f.toml").display().to_string();
    for (flag, rows) in [("on", true), ("off", false)] {
        let lp = tmp(&format!("block_lift_1f_torque_hull_{flag}.lp"));
        let o = mico(&[
            "solve",
            &scene,
            "--time-limit",
            "30",
            "--torque-hull",
            flag,
            "--print-bounds",
            "--write-lp",
            lp.to_str().unwrap(),
        ]);
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{flag}: {stdout}{}", String::from_utf8_lossy(&o.stderr));
        assert!(stdout.contains("infeasible"), "{flag}: {stdout}");
        assert_eq!(stdout.contains("torque hull envelopes ("), rows, "--print-bounds lists the shares: {stdout}");
        let text = std::fs::read_to_string(&lp).unwrap();
        assert_eq!(
            text.contains("ct8f_"),
            rows,
            "--torque-hull {flag}: the facet envelopes (names written with `_` for brackets)"
        );
    }
    let err = fails(&["solve", &scene, "--torque-hull", "yes"]);
    assert!(err.contains("--torque-hull") && err.contains("expected `on` or `off`"), "{err}");
}

#[test]
fn node_qp_flags_reach_bnb_and_its_note_says_what_the_node_qps_were() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    let scene = root().join("contact/scenes/tool_pivot_1f.toml").display().to_string();
    let note = |flags: &[&str]| {
        let mut args = vec!["solve", &scene, "--verbose"];
        args.extend_from_slice(flags);
        let o = mico(&args);
        let stdout = String::from_utf8_lossy(&o.stdout).to_string();
        assert!(o.status.success() && stdout.contains("status     optimal"), "{flags:?}: {stdout}");
        stdout.lines().find(|l| l.starts_with("note       node QPs: ")).map(str::to_string)
    };
    let both = note(&[]).expect("a node QP note by default");
    assert!(both.contains("over the propagated box") && both.contains("reduced to their open columns"), "{both}");
    let reduced = note(&["--propagated-qp-box", "off"]).expect("a node QP note");
    assert!(
        !reduced.contains("over the propagated box") && reduced.contains("reduced to their open columns"),
        "{reduced}"
    );
    let boxed = note(&["--node-reduction", "off"]).expect("a node QP note");
    assert!(boxed.contains("over the propagated box") && !boxed.contains("reduced to"), "{boxed}");
    assert_eq!(note(&["--node-reduction", "off", "--propagated-qp-box", "off"]), None);
    let err = fails(&["solve", &scene, "--node-reduction", "maybe"]);
    assert!(err.contains("--node-reduction") && err.contains("expected `on` or `off`"), "{err}");
}

#[test]
fn reduced_costs_flag_reaches_bnb_and_verbose_prints_its_note() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    let mps = data("small_mip.mps");
    for (flag, note) in [("on", true), ("off", false)] {
        let o = mico(&["mps", &mps, "--backend", "bnb", "--time-limit", "30", "--verbose", "--reduced-costs", flag]);
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{flag}: {stdout}{}", String::from_utf8_lossy(&o.stderr));
        assert!(stdout.contains("status     optimal"), "{flag}: {stdout}");
        // every note is printed with --verbose, the tightening's only when it is on
        assert!(stdout.contains("note       relaxations: "), "{flag}: {stdout}");
        assert_eq!(stdout.contains("note       reduced-cost tightening: "), note, "{flag}: {stdout}");
    }
    // without --verbose, no notes
    let o = mico(&["mps", &mps, "--backend", "bnb", "--time-limit", "30"]);
    assert!(!String::from_utf8_lossy(&o.stdout).contains("note       "));
    let err = fails(&["mps", &mps, "--reduced-costs", "yes"]);
    assert!(err.contains("--reduced-costs") && err.contains("expected `on` or `off`"), "{err}");
    let scene = root().join("contact/scenes/block_lift_1f.toml").display().to_string();
    let o = mico(&["bench", "--only", "block_lift_1f", "--repeat", "1", "--backends", "bnb", "--reduced-costs", "off"]);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success()
            && table.contains(
                "bnb: root probing on, coefficient tightening on, implied-bound cuts off, c-MIR cuts on, redundant rows dropped off, node QPs over the propagated box on, node reduction on, Clarabel iterative refinement off, parent dual bounds on, reduced-cost tightening off, no strong branching, root dive after a level dive's point off, last-level dive on, flat-bound dive batches on"
            ),
        "{table}"
    );
    let err = fails(&["bench", "--only", "block_lift_1f", "--reduced-costs", "maybe"]);
    assert!(err.contains("--reduced-costs"), "{err}");
    let err = fails(&["solve", &scene, "--reduced-costs", "1"]);
    assert!(err.contains("--reduced-costs"), "{err}");
}

#[test]
fn the_root_dive_runs_after_a_level_dive_point_only_when_asked() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    // the curved push without root probing: the level dive finds the plan at the root (with
    // probing, the root's rounding finds it first)
    let scene = root().join("contact/scenes/transverse_push_curve_1f.toml").display().to_string();
    let run = |flag: Option<&str>| -> (String, u64, bool) {
        let mut args = vec!["solve", &scene, "--backend", "bnb", "--time-limit", "60", "--verbose", "--probing", "off"];
        if let Some(f) = flag {
            args.extend_from_slice(&["--dive-after-level-dive", f]);
        }
        let o = mico(&args);
        let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
        assert!(o.status.success() && stdout.contains("status     optimal"), "{flag:?}: {stdout}");
        let found_by = stdout.lines().find_map(|l| l.strip_prefix("note       incumbents found by: ")).unwrap_or("");
        assert!(found_by.contains("level dive"), "{flag:?}: the level dive finds a point: {stdout}");
        let objective = stdout.lines().find_map(|l| l.strip_prefix("objective  ")).expect("objective").to_string();
        let solves = stdout
            .lines()
            .find_map(|l| l.strip_prefix("note       relaxations: "))
            .and_then(|n| n.split(' ').next())
            .and_then(|w| w.parse().ok())
            .expect("the relaxations note");
        (objective, solves, stdout.contains("note       root heuristics: the fractional dive did not run"))
    };
    let (default_obj, default_solves, default_skipped) = run(None);
    let (off_obj, off_solves, off_skipped) = run(Some("off"));
    let (on_obj, on_solves, on_skipped) = run(Some("on"));
    assert!(default_skipped && off_skipped && !on_skipped, "the note says when the dive did not run");
    assert_eq!((default_obj.as_str(), default_solves), (off_obj.as_str(), off_solves), "off is the default");
    assert_eq!(off_obj, on_obj, "the same optimum");
    assert!(off_solves < on_solves, "the dive's relaxations are saved: {off_solves} against {on_solves}");
    // where the level dive's point closes the root (the 2-finger block lift, 1 node), no dive
    // would have run either way, and the note does not say one was skipped
    let lift = root().join("contact/scenes/block_lift_2f.toml").display().to_string();
    let o = mico(&["solve", &lift, "--backend", "bnb", "--time-limit", "60", "--verbose"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && stdout.contains("nodes      1\n"), "{stdout}");
    assert!(!stdout.contains("root heuristics:"), "{stdout}");
    let err = fails(&["solve", &scene, "--dive-after-level-dive", "sometimes"]);
    assert!(err.contains("--dive-after-level-dive") && err.contains("expected `on` or `off`"), "{err}");
}

/// The `relaxations:` and `strong branching stopped` notes of `mico solve --backend bnb
/// --verbose` on a scene with these extra flags: (strong-branching solves, capped ones, the
/// stop note).
/// The model the `bnb` flags' tests solve: the default one without the region cuts, whose
/// trees these tests were written for (with the cuts the 2-finger pivots and the slide close in
/// a node or two, too few for strong branching, the parent's bound or the implied-bound cuts to
/// show; the cuts themselves are tested in `contact_tests/implied_cuts.rs`).
const BNB_FLAG_MODEL: &[&str] = &["--region-cuts", "off"];

fn strong_branching_notes(scene: &str, flags: &[&str]) -> (u64, u64, Option<String>) {
    let mut args = vec!["solve", scene, "--backend", "bnb", "--time-limit", "60", "--verbose"];
    args.extend_from_slice(BNB_FLAG_MODEL);
    args.extend_from_slice(flags);
    let o = mico(&args);
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success() && stdout.contains("status     optimal"), "{flags:?}: {stdout}");
    let note = stdout.lines().find_map(|l| l.strip_prefix("note       relaxations: ")).expect("the note");
    let number_before = |text: &str, marker: &str| -> u64 {
        let (head, _) = text.split_once(marker).unwrap_or_else(|| panic!("{marker}: {note}"));
        head.rsplit(" ")
            .next()
            .and_then(|w| w.trim_start_matches("(").parse().ok())
            .unwrap_or_else(|| panic!("{marker}: {note}"))
    };
    let strong = number_before(note, " strong-branching,");
    let capped = number_before(note, " of them stopped at their iteration cap");
    let stop = stdout.lines().find_map(|l| l.strip_prefix("note       strong branching stopped ")).map(str::to_string);
    (strong, capped, stop)
}

#[test]
fn strong_branching_iterations_flag_caps_the_strong_branching_solves() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    let scene = root().join("contact/scenes/block_slide_1f.toml").display().to_string();
    // strong branching is off by default on a scene, so it is asked for; without coefficient
    // tightening, which decides this scene at the root (no node left to strong-branch)
    let capped = |cap: &str| -> (u64, u64) {
        let flags = [
            "--strong-branching-candidates",
            "8",
            "--adaptive-strong-branching",
            "off",
            "--coefficient-tightening",
            "off",
            "--strong-branching-iterations",
            cap,
        ];
        let (strong, capped, _) = strong_branching_notes(&scene, &flags);
        (strong, capped)
    };
    let (strong3, capped3) = capped("3");
    assert!(strong3 > 0 && capped3 > 0, "a cap of 3 iterations stops children: {capped3} of {strong3}");
    let (_, capped40) = capped("40");
    assert!(capped40 < capped3, "a cap of 40 stops fewer children than 3 ({capped40} against {capped3})");
    assert_eq!(capped("0").1, 0, "0 means no cap");
    let err = fails(&["solve", &scene, "--strong-branching-iterations", "many"]);
    assert!(err.contains("--strong-branching-iterations"), "{err}");
}

#[test]
fn strong_branching_candidates_default_to_none_on_a_scene_and_stop_adaptively() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    let scene = root().join("contact/scenes/tool_slide_1f.toml").display().to_string();
    let (strong, _, stop) = strong_branching_notes(&scene, &[]);
    assert_eq!((strong, stop), (0, None), "the planner's default has no strong branching");
    // capped at 3 iterations, most of this scene's children bound nothing above their node (18
    // of the first 20 in a release build); without root probing, whose smaller tree ends
    // before the stop would matter
    let sb = ["--strong-branching-candidates", "8", "--strong-branching-iterations", "3", "--probing", "off"];
    let (strong_on, _, stop) = strong_branching_notes(&scene, &sb);
    assert!(strong_on > 0, "8 candidates strong-branch");
    let stop = stop.expect("strong branching stops");
    // "after N node(s): U of its S children had stopped ...", stopped by the documented rule
    // (`BnbSettings::adaptive_strong_branching`: at least 16 such children, more than half)
    let counts: Vec<u64> = stop.split([' ', ':']).filter_map(|w| w.parse().ok()).collect();
    assert!(stop.starts_with("after ") && counts.len() == 3, "{stop}");
    assert!(counts[1] >= 16 && 2 * counts[1] > counts[2] && counts[1] <= counts[2], "{stop}");
    let off = [&sb[..], &["--adaptive-strong-branching", "off"]].concat();
    let (strong_off, _, stop_off) = strong_branching_notes(&scene, &off);
    assert!(stop_off.is_none() && strong_off > strong_on, "without the stop: {strong_off} against {strong_on}");
    let err = fails(&["solve", &scene, "--strong-branching-candidates", "some"]);
    assert!(err.contains("--strong-branching-candidates"), "{err}");
    let err = fails(&["solve", &scene, "--adaptive-strong-branching", "yes"]);
    assert!(err.contains("--adaptive-strong-branching"), "{err}");
    // an MPS file keeps the library's default, strong branching on
    let mps = root().join("tests/data/flugpl.mps").display().to_string();
    let o = mico(&["mps", &mps, "--backend", "bnb", "--time-limit", "60", "--verbose"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && stdout.contains("status     optimal"), "{stdout}");
    let note = stdout.lines().find_map(|l| l.strip_prefix("note       relaxations: ")).expect("the note");
    assert!(!note.contains("(0 strong-branching"), "{note}");
    assert!(!stdout.contains("strong branching stopped"), "flugpl's capped children all bound something: {stdout}");
}

/// `--tighten-passes` before a plain solve: the torque factors' bounds narrow, the model solved
/// is a tighter relaxation (its optimum at least the untightened one's), and still a relaxation
/// of the physics (its optimum at most the cost of the plan exact mode verifies).
#[test]
fn tightening_before_a_plain_solve_narrows_the_factors_and_keeps_a_relaxation() {
    let backend = mico::backends::BackendKind::compiled()[0].name();
    let scene = root().join("contact/scenes/tool_pivot_1f.toml").display().to_string();
    let run = |extra: &[&str]| -> (String, f64) {
        let args = [&["solve", &scene, "--backend", backend, "--time-limit", "60"][..], extra].concat();
        let o = mico(&args);
        let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
        assert!(o.status.success() && stdout.contains("status     optimal"), "{extra:?}: {stdout}");
        let objective = stdout
            .lines()
            .find_map(|l| l.strip_prefix("objective  "))
            .and_then(|v| v.trim().parse::<f64>().ok())
            .unwrap_or_else(|| panic!("{extra:?}: no objective: {stdout}"));
        (stdout, objective)
    };
    let (plain, loose) = run(&[]);
    let tol = 1e-6 * loose.abs().max(1.0);
    assert!(!plain.contains("tightening "), "off by default: {plain}");
    let (zero, zero_objective) = run(&["--tighten-passes", "0"]);
    assert!(!zero.contains("tightening ") && (zero_objective - loose).abs() <= tol, "0 passes is the default: {zero}");
    let (tight, tightened) = run(&["--tighten-passes", "2", "--print-bounds"]);
    let summary = tight.lines().find(|l| l.starts_with("tightening ")).unwrap_or_else(|| panic!("{tight}"));
    let narrowed: usize = summary
        .split(": ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{summary}"));
    assert!(narrowed > 0, "{summary}");
    // the force factor of step 1 narrows (from its geometric range [0, |e|·A])
    let l1 = tight.lines().find(|l| l.trim_start().starts_with("L[0][1] ")).unwrap_or_else(|| panic!("{tight}"));
    // the numbers in brackets after the names (which have brackets of their own)
    let numbers = |line: &str| -> Vec<f64> {
        let from = line.find(" [").unwrap_or(line.len());
        line[from..].split(['[', ']', ',']).filter_map(|t| t.trim().parse::<f64>().ok()).collect()
    };
    let ends = numbers(l1);
    assert!(ends.len() == 4 && ends[3] < 0.9 * ends[1], "{l1}");
    // the McCormick table, printed after the tightening, shows the narrowed range of L[0][1]
    let envelope = tight.lines().find(|l| l.trim_start().starts_with("w[0][1] ")).unwrap_or_else(|| panic!("{tight}"));
    let ranges = numbers(envelope);
    assert!(ranges.len() >= 4 && (ranges[3] - ends[3]).abs() <= 1e-5 * ends[3], "{envelope} against {l1}");
    // the model solved is the narrowed one, a tighter relaxation on this scene (not on every
    // scene, since the pieces are laid out again over the narrowed ranges): the envelopes' slack
    // over the geometric range is worth more than 0.1% of its cost (-18.159 against -18.067)
    assert!(tightened > loose + 1e-3 * loose.abs(), "the narrowed model is solved: {tightened} against {loose}");
    let (exact, _) = run(&["--exact"]);
    assert!(exact.contains("verdict    verified"), "{exact}");
    let verified_cost = exact
        .lines()
        .find_map(|l| l.strip_prefix("objective  "))
        .and_then(|v| v.trim().parse::<f64>().ok())
        .unwrap_or_else(|| panic!("{exact}"));
    assert!(tightened <= verified_cost + tol, "still a relaxation: {tightened} against the verified {verified_cost}");
}

/// `mico solve <scene path> --backend bnb --verbose` with `extra`: its stdout, objective and
/// nodes (the solve must succeed and be optimal).
fn solve_bnb_verbose(scene: &str, extra: &[&str]) -> (String, f64, u64) {
    let mut args = vec!["solve", scene, "--backend", "bnb", "--time-limit", "60", "--verbose"];
    args.extend_from_slice(BNB_FLAG_MODEL);
    args.extend_from_slice(extra);
    let o = mico(&args);
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success() && stdout.contains("status     optimal"), "{extra:?}: {stdout}");
    let field = |name: &str| -> f64 {
        stdout
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or_else(|| panic!("{extra:?}: no {name}: {stdout}"))
    };
    let (objective, nodes) = (field("objective  "), field("nodes      ") as u64);
    (stdout, objective, nodes)
}

/// `mico solve <scene> --backend bnb --verbose` without `--<flag>`, with `on` and with `off`:
/// the default is `on` (the same optimum and tree); `on` prints the note `note`, whose `count` is
/// positive, and `off` none; `off` keeps the optimum with a larger tree; a value other than
/// `on`/`off` is an error naming the flag.
fn check_bnb_on_off_flag(scene: &str, flag: &str, note: &str, count: impl Fn(&str) -> u64) {
    let scene = root().join(format!("contact/scenes/{scene}.toml")).display().to_string();
    let option = format!("--{flag}");
    let (default, objective, nodes) = solve_bnb_verbose(&scene, &[]);
    let (on, on_objective, on_nodes) = solve_bnb_verbose(&scene, &[&option, "on"]);
    let (off, off_objective, off_nodes) = solve_bnb_verbose(&scene, &[&option, "off"]);
    let prefix = format!("note       {note}");
    let noted = |out: &str| -> u64 {
        let text = out.lines().find_map(|l| l.strip_prefix(prefix.as_str())).unwrap_or_else(|| panic!("{out}"));
        count(text)
    };
    assert!(noted(&default) > 0 && noted(&on) == noted(&default), "{default}");
    assert!(!off.contains(&prefix), "{off}");
    assert_eq!((objective, nodes), (on_objective, on_nodes), "the default is on");
    let tol = 1e-6 * objective.abs().max(1.0);
    assert!((objective - off_objective).abs() <= tol, "the same optimum: {objective} against {off_objective}");
    assert!(nodes < off_nodes, "a smaller tree: {nodes} nodes against {off_nodes}");
    let err = fails(&["solve", &scene, &option, "sometimes"]);
    assert!(err.contains(&option) && err.contains("expected `on` or `off`"), "{err}");
}

#[test]
fn root_probing_is_on_by_default_and_keeps_the_optimum() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    // the curved push: probing fixes binaries at the root, and the tree shrinks
    check_bnb_on_off_flag("transverse_push_curve_1f", "probing", "root probing: ", |note| {
        let head = note.split(" binary(ies) fixed").next().unwrap_or_default();
        head.rsplit(' ').next().and_then(|w| w.parse().ok()).unwrap_or_else(|| panic!("{note}"))
    });
}

#[test]
fn coefficient_tightening_is_on_by_default_and_keeps_the_optimum() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    // the 1-finger block slide: its big-M rows take the root box's bounds, and the root then
    // decides it (1 node against 3 without; BENCHMARKS.md, "Coefficient tightening")
    check_bnb_on_off_flag("block_slide_1f", "coefficient-tightening", "coefficient tightening: ", |note| {
        note.split(' ').next().and_then(|w| w.parse().ok()).unwrap_or_else(|| panic!("{note}"))
    });
}

/// `mico solve <scene> --backend bnb --verbose` without `--<flag>` and with `on`: the default
/// is `off` (no note starting with `note`), `on` prints that note and keeps the optimum; a value
/// other than `on`/`off` is an error naming the flag. Returns `on`'s note (after `note`) and the
/// nodes without and with the flag.
fn check_bnb_off_by_default_flag(scene: &str, flag: &str, note: &str) -> (String, u64, u64) {
    let ((default, nodes), (on, on_nodes)) = solve_with_and_without_flag(scene, flag, "on");
    let prefix = format!("note       {note}");
    assert!(!default.contains(&prefix), "{default}");
    let text = on.lines().find_map(|l| l.strip_prefix(prefix.as_str())).unwrap_or_else(|| panic!("{on}"));
    (text.to_string(), nodes, on_nodes)
}

/// Solves `scene` with `bnb`'s defaults and with `--{flag} {value}` (verbose), checks that both
/// reach the same optimum and that the flag refuses a value other than `on` or `off`; returns
/// each run's output and nodes (the defaults' first).
fn solve_with_and_without_flag(scene: &str, flag: &str, value: &str) -> ((String, u64), (String, u64)) {
    let scene = root().join(format!("contact/scenes/{scene}.toml")).display().to_string();
    let option = format!("--{flag}");
    let (default, objective, nodes) = solve_bnb_verbose(&scene, &[]);
    let (flagged, flagged_objective, flagged_nodes) = solve_bnb_verbose(&scene, &[&option, value]);
    let tol = 1e-6 * objective.abs().max(1.0);
    assert!(
        (objective - flagged_objective).abs() <= tol,
        "the same optimum: {objective} against {flagged_objective} with {option} {value}"
    );
    let err = fails(&["solve", &scene, &option, "sometimes"]);
    assert!(err.contains(&option) && err.contains("expected `on` or `off`"), "{err}");
    ((default, nodes), (flagged, flagged_nodes))
}

/// `mico bench` takes `--{flag} {value}` and its header says `{header} {value}` (followed by a
/// comma, or ending the line for the header's last setting).
fn check_bench_flag(flag: &str, value: &str, header: &str) {
    let option = format!("--{flag}");
    let args = ["bench", "--only", "block_lift_1f", "--repeat", "1", "--backends", "bnb", &option, value];
    let o = mico(&args);
    let table = String::from_utf8_lossy(&o.stdout);
    let said = [",", "\n"].iter().any(|end| table.contains(&format!("{header} {value}{end}")));
    assert!(o.status.success() && said, "{table}");
}

/// With its default, `--{flag}` (an on-by-default `bnb` setting) fires on `scene`: the note
/// `{note}K …` counts K > 0; with `off` the note is absent (and the optimum the same, checked by
/// [`solve_with_and_without_flag`]).
fn fires_by_default_only(scene: &str, flag: &str, note: &str) {
    let ((default, _), (off, _)) = solve_with_and_without_flag(scene, flag, "off");
    let prefix = format!("note       {note}");
    let line = default.lines().find_map(|l| l.strip_prefix(prefix.as_str())).unwrap_or_else(|| panic!("{default}"));
    assert!(note_word(line, 0) > 0, "{line}");
    assert!(!off.contains(&prefix), "{off}");
}

/// The number at word `i` of a note.
fn note_word(note: &str, i: usize) -> u64 {
    note.split(' ').nth(i).and_then(|w| w.parse().ok()).unwrap_or_else(|| panic!("word {i} of {note}"))
}

#[test]
fn implied_bound_cuts_are_off_by_default_and_keep_the_optimum() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    // the 2-finger triangle: the cuts the root relaxation violates shrink its tree (3 nodes
    // against 9 in a release build without c-MIR cuts, BENCHMARKS.md, "Coefficient tightening";
    // 3 against 5 with them, the default since 2026-12-25)
    let (note, nodes, on_nodes) =
        check_bnb_off_by_default_flag("triangle_pivot_2f", "implied-bound-cuts", "implied-bound cuts: ");
    assert!(note_word(&note, 4) > 0, "cuts added: {note}");
    assert!(on_nodes < nodes, "a smaller tree: {on_nodes} nodes against {nodes}");
}

#[test]
fn mir_cuts_are_on_by_default_and_keep_the_optimum() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    // the 2-finger triangle: c-MIR cuts raise its root relaxation (-924.67 -> -921.52 in a
    // release build, the optimum is -921.43)
    fires_by_default_only("triangle_pivot_2f", "mir-cuts", "c-MIR cuts: ");
}

#[test]
fn dropping_redundant_rows_is_off_by_default_and_keeps_the_optimum() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    // the tool pivot: after probing and coefficient tightening 320 of its 837 inequality sides
    // are redundant over the root's QP box (74 with both off) (BENCHMARKS.md, "Redundant row sides")
    let (note, _, _) = check_bnb_off_by_default_flag("tool_pivot_1f", "drop-redundant-rows", "redundant row sides: ");
    assert!(note_word(&note, 0) > 0 && note_word(&note, 0) < note_word(&note, 2), "{note}");
    // the bench takes the flag too and says so in its header
    check_bench_flag("drop-redundant-rows", "on", "redundant rows dropped");
}

#[test]
fn iterative_refinement_is_off_by_default_and_keeps_the_optimum() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    let ((default, _), (on, _)) = solve_with_and_without_flag("tool_pivot_1f", "iterative-refinement", "on");
    // the relaxations' note reads the setting back from the solvers that ran
    let relaxations = |out: &str| {
        out.lines().find(|l| l.starts_with("note       relaxations: ")).unwrap_or_else(|| panic!("{out}")).to_string()
    };
    assert!(relaxations(&default).ends_with("Clarabel iterative refinement off"), "{default}");
    assert!(relaxations(&on).ends_with("Clarabel iterative refinement on"), "{on}");
    check_bench_flag("iterative-refinement", "on", "Clarabel iterative refinement");
}

#[test]
fn bench_takes_the_gap_and_threads_of_solve_and_checks_them_first() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    let args =
        ["bench", "--only", "block_lift_1f", "--repeat", "1", "--backends", "bnb", "--gap", "1e-3", "--threads", "2"];
    let o = mico(&args);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && table.contains("relative gap 1e-3, 2 thread(s) per backend"), "{table}");
    assert!(table.contains("proven_infeasible"), "{table}");
    // the defaults are solve's
    let o = mico(&["bench", "--only", "block_lift_1f", "--repeat", "1", "--backends", "bnb"]);
    let table = String::from_utf8_lossy(&o.stdout);
    let defaults =
        format!("relative gap 1e-4, thread(s) per backend as `mico solve`'s defaults (bnb {})", default_bnb_threads());
    assert!(table.contains(&defaults), "{table}");
    for (flag, value, expected) in [("--gap", "1.5", "[0, 1)"), ("--threads", "0", "between 1 and 256")] {
        let err = fails(&["bench", "--only", "block_lift_1f", flag, value]);
        assert!(err.contains(&format!("{flag} {value} is invalid")) && err.contains(expected), "{err}");
    }
}

#[test]
fn parent_dual_bounds_are_on_by_default_and_keep_the_optimum() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    // the 3-finger block pivot: 12 of its 381 nodes close by their parent's bound in a release
    // build (the T = 5 scenes' trees, of 1 to 5 nodes with the facet priorities by step, leave
    // at most one; BENCHMARKS.md, "The parent's dual bound")
    fires_by_default_only("fingers/block_pivot_3f", "parent-dual-bounds", "parent dual bounds: ");
    check_bench_flag("parent-dual-bounds", "off", "parent dual bounds");
}

#[test]
fn flat_dive_batches_are_on_by_default_and_keep_the_optimum() {
    if !mico::backends::BackendKind::Bnb.is_compiled() {
        return;
    }
    // the 2-finger rotation: the last-level dive fixes McCormick cells that leave the bound flat,
    // 9 relaxations instead of 20 in a release build (BENCHMARKS.md, "Flat-bound batches in the
    // dive")
    fires_by_default_only("transverse_rotate_2f", "flat-dive-batches", "flat-bound dive batches: ");
    check_bench_flag("flat-dive-batches", "off", "flat-bound dive batches");
}
