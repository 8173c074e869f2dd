//! Plans one scene with one backend and prints the outcome and the verifier's report.
//!
//! Run: `cargo run --release --example plan_scene -- contact/scenes/block_slide_1f.toml bnb`

use mico::backends::{BackendKind, SolveOptions};
use mico::contact::planner::{plan, PlanOptions};
use mico::contact::Scene;
use std::error::Error;
use std::time::Duration;

fn main() -> Result<(), Box<dyn Error>> {
    let result = run();
    // a race returns before its loser stops: let it stop before the process exits
    mico::backends::race::join_stragglers();
    result
}

fn run() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).ok_or("usage: plan_scene SCENE.toml [highs|bnb] [time-limit-s] [exact]")?;
    let backend: BackendKind = args.get(2).map(String::as_str).unwrap_or("bnb").parse()?;
    let limit: f64 = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(30.0);
    let scene = Scene::load(path)?;
    let opts = PlanOptions {
        backend,
        // the planner's own solver defaults (no strong branching in `bnb`), as `mico solve`
        solve: SolveOptions { time_limit: Some(Duration::from_secs_f64(limit)), ..PlanOptions::default().solve },
        ..PlanOptions::default()
    };
    if args.get(4).is_some_and(|a| a == "exact") {
        let e = mico::contact::exact::plan_exact(&scene, &opts, &Default::default())?;
        println!(
            "{}: exact verdict {} rounds {} residual {:?} bracket [{:?}, {:?}] nodes {} {:.3}s",
            scene.name(),
            e.verdict,
            e.rounds,
            e.worst_torque_residual,
            e.exact_bound,
            e.plan.solution.objective,
            e.nodes,
            e.seconds
        );
        return Ok(());
    }
    let p = plan(&scene, &opts)?;
    let s = &p.solution;
    println!(
        "{}: {} objective {:?} bound {:?} nodes {:?} {:.3}s size {:?} verdict {:?}",
        scene.name(),
        s.status.as_str(),
        s.objective,
        s.bound,
        s.nodes,
        s.solve_seconds,
        p.size,
        s.verdict
    );
    for n in &p.report.notes {
        println!("  note: {n}");
    }
    if let Some(v) = &p.verification {
        print!("{v}");
    }
    Ok(())
}
