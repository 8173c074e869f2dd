//! The solver flags shared by `mico mps` and `mico solve`, and the lines both print about how
//! the race went.

use mico::backends::{BackendKind, SolveOptions, SolveReport};
use std::error::Error;
use std::time::Duration;

/// `--backend`, `--time-limit`, `--gap`, `--threads`, `--verbose`.
#[derive(clap::Args, Debug, Clone)]
pub struct SolverArgs {
    /// Backend: `highs` or `bnb` (among those compiled in), or `race` (every compiled backend at once, each on its own thread; the first to decide wins and stops the others)
    #[arg(long, default_value_t = default_backend())]
    pub backend: String,
    /// Time limit in seconds.
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Relative gap.
    #[arg(long, default_value_t = 1e-6)]
    pub gap: f64,
    /// Threads.
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Print the solver's log.
    #[arg(long)]
    pub verbose: bool,
}

impl SolverArgs {
    /// The chosen backend (an error names the feature when it is not compiled in).
    pub fn backend(&self) -> Result<BackendKind, Box<dyn Error>> {
        Ok(self.backend.parse()?)
    }

    /// The solve options these flags describe, validated.
    pub fn options(&self) -> Result<SolveOptions, Box<dyn Error>> {
        let opts = SolveOptions {
            time_limit: time_limit(self.time_limit)?,
            rel_gap: self.gap,
            threads: self.threads,
            verbose: self.verbose,
            ..SolveOptions::default()
        };
        opts.validate()?;
        Ok(opts)
    }
}

/// Prints the `race` line (who won, how the others ended) and the `shared` line (the points the
/// winner adopted from the other entrant) of a report that has them.
pub fn print_race_lines(report: &SolveReport) {
    if let Some(race) = mico::backends::race::summary(report) {
        println!("race       {race}");
    }
    if let Some(shared) = mico::backends::exchange::summary(report) {
        println!("shared     {shared}");
    }
}

/// `race` when more than one backend is compiled (the first to decide wins, on cores the other
/// would leave idle), else the one compiled backend.
pub fn default_backend() -> String {
    let compiled = BackendKind::compiled();
    match compiled.as_slice() {
        [] => "none".into(),
        [only] => only.name().to_string(),
        _ => BackendKind::Race.name().to_string(),
    }
}

/// Time limit from seconds, rejecting nonsense.
pub fn time_limit(s: Option<f64>) -> Result<Option<Duration>, String> {
    match s {
        None => Ok(None),
        Some(t) if t.is_finite() && t > 0.0 => Ok(Some(Duration::from_secs_f64(t))),
        Some(t) => Err(format!("--time-limit {t} is invalid: expected a positive number of seconds")),
    }
}
