//! `mico mps FILE.mps [--backend highs|bnb] [--time-limit S] [--gap G] [--threads N] [--json OUT.json]`

use super::solver_args::{check_output_path, default_mps_backend, print_notes, print_race_lines, SolverArgs};
use super::CliResult;
use mico::backends::{solve_model, Status};
use mico::dsl::io::read_mps_file;
use mico::dsl::LowerOptions;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `mico mps`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// MPS file.
    file: PathBuf,
    #[command(flatten)]
    solver: SolverArgs,
    /// Write the result as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
}

pub fn run(a: Args) -> CliResult {
    let kind = a.solver.backend(default_mps_backend())?;
    let opts = a.solver.options(mico::backends::SolveOptions::default(), kind)?;
    if let Some(p) = &a.json {
        check_output_path("--json", p)?;
    }
    let model = read_mps_file(&a.file)?;
    let r = solve_model(&model, kind, &LowerOptions::default(), &opts)?;
    let fmt = |x: Option<f64>| x.map(|v| format!("{v:.10e}")).unwrap_or_else(|| "-".into());
    println!("instance   {}", a.file.display());
    println!("backend    {}", r.backend);
    print_race_lines(&r);
    println!("status     {}", r.status);
    println!("objective  {}", fmt(r.objective));
    println!("bound      {}", fmt(r.bound));
    println!("gap        {}", fmt(r.gap()));
    println!("nodes      {}", r.nodes);
    println!("seconds    {:.3}", r.seconds);
    print_notes(&r, a.solver.verbose);
    if let Some(path) = a.json {
        let j = serde_json::json!({
            "instance": a.file.display().to_string(),
            "backend": r.backend,
            "status": r.status.as_str(),
            "objective": r.objective,
            "bound": r.bound,
            "gap": r.gap(),
            "nodes": r.nodes,
            "solve_seconds": r.seconds,
        });
        std::fs::write(&path, serde_json::to_string_pretty(&j)?)
            .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
    }
    Ok(if matches!(r.status, Status::Optimal | Status::Infeasible) { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
