//! The solver flags shared by `mico mps` and `mico solve`, and the lines both print about how
//! the race went.

use mico::backends::{BackendError, BackendKind, BnbSettings, SolveOptions, SolveReport};
use std::error::Error;
use std::time::Duration;

/// `--backend`, `--time-limit`, `--gap`, `--threads`, `--verbose` and the `bnb` flags
/// ([`BnbArgs`]).
#[derive(clap::Args, Debug, Clone)]
pub struct SolverArgs {
    /// Backend: `highs` or `bnb` (among those compiled in), or `race` (every compiled backend at once, each on its own thread; the first to decide wins and stops the others) [default: `bnb` for a scene, `race` for an MPS file, when both backends are compiled; else the one compiled]
    #[arg(long)]
    pub backend: Option<String>,
    /// Time limit in seconds.
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Relative gap at which a solve stops as optimal (the default is HiGHS's and Gurobi's).
    #[arg(long, default_value_t = mico::backends::DEFAULT_REL_GAP)]
    pub gap: f64,
    /// Threads per backend [default: the machine's cores up to 2 for `bnb`, 1 for `highs` and
    /// for each entrant of a race]
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print the solver's log.
    #[arg(long)]
    pub verbose: bool,
    /// The `bnb` settings.
    #[command(flatten)]
    pub bnb: BnbArgs,
}

/// `--reduced-costs`, `--strong-branching-candidates`, `--strong-branching-iterations`,
/// `--adaptive-strong-branching`, `--dive-after-level-dive`, `--last-level-dive`, `--probing`,
/// `--coefficient-tightening`, `--implied-bound-cuts`, `--mir-cuts`, `--drop-redundant-rows`,
/// `--propagated-qp-box`, `--node-reduction`, `--iterative-refinement`, `--parent-dual-bounds`,
/// `--flat-dive-batches`: the `bnb` settings a user can
/// change from the command line (shared by `solve`, `mps` and `bench`). A flag left out keeps the default of the context:
/// the planner's (`PlanOptions::default().solve.bnb`, i.e.
/// [`mico::contact::planner::planner_bnb_settings`]) for a scene, the library's for an MPS file.
#[derive(clap::Args, Debug, Clone)]
pub struct BnbArgs {
    /// `bnb`: narrow each node's integer columns by their reduced costs against the incumbent
    /// (`on` or `off`; the same optimum either way) [default: on]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub reduced_costs: Option<bool>,
    /// `bnb`: columns not yet in the pseudocosts that are strong-branched per node, most
    /// fractional first (0: none, pseudocosts then come from the nodes alone) [default: 0 for a
    /// scene, 8 for an MPS file]
    #[arg(long)]
    pub strong_branching_candidates: Option<usize>,
    /// `bnb`: interior-point iterations at most per strong-branching child solve (0: no cap,
    /// each child solved to Clarabel's tolerances) [default: 8]
    #[arg(long)]
    pub strong_branching_iterations: Option<u32>,
    /// `bnb`: stop strong branching once most of its capped children bound nothing above their
    /// node (`on` or `off`; with `off` their columns are strong-branched again) [default: on]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub adaptive_strong_branching: Option<bool>,
    /// `bnb`: run the root's fractional dive also when the level dive found a point (`on` or
    /// `off`; with `off` it runs only when the level dive found none) [default: off]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub dive_after_level_dive: Option<bool>,
    /// `bnb`: when the level dive's last level lost more bound than the levels before it, run
    /// the fractional dive over that level again (`on` or `off`) [default: on]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub last_level_dive: Option<bool>,
    /// `bnb`: in a fractional dive, after a step that left the bound flat, fix twice as many
    /// columns at the next step, kept only while the bound stays flat (`on` or `off`)
    /// [default: on]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub flat_dive_batches: Option<bool>,
    /// `bnb`: probe every open binary at the root, each value bound-propagated on its own (`on`
    /// or `off`; the same optimum either way) [default: on]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub probing: Option<bool>,
    /// `bnb`: shrink the binary coefficients of one-sided rows (big-M rows) to the root box
    /// after probing (`on` or `off`; the same optimum either way) [default: on]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub coefficient_tightening: Option<bool>,
    /// `bnb`: add the implied-bound cuts of root probing that the root relaxation violates
    /// (`on` or `off`; the same optimum either way; needs probing) [default: off]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub implied_bound_cuts: Option<bool>,
    /// `bnb`: add c-MIR cuts over rows aggregated along continuous columns where the root
    /// relaxation violates them (`on` or `off`; the same optimum either way) [default: on]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub mir_cuts: Option<bool>,
    /// `bnb`: leave out of the node QPs the row sides that hold over the root's QP box (`on` or
    /// `off`; the same relaxation optima either way, with fewer rows) [default: off]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub drop_redundant_rows: Option<bool>,
    /// `bnb`: give each node's QP the node's whole propagated box, continuous columns included
    /// (`on` or `off`; with `off` they take the model's bounds; the same optimum either way)
    /// [default: on for a scene, off for an MPS file]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub propagated_qp_box: Option<bool>,
    /// `bnb`: build each node's QP over its open columns and the row sides its box can reach,
    /// a fresh solver per node (`on` or `off`; with `off` one solver per worker is updated in
    /// place; the same relaxation either way) [default: on for a scene, off for an MPS file]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub node_reduction: Option<bool>,
    /// `bnb`: let Clarabel refine each KKT solve of the node QPs iteratively (`on` or `off`;
    /// the bounds stay valid either way, from the multipliers by weak duality) [default: off]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub iterative_refinement: Option<bool>,
    /// `bnb`: bound each node by its parent's multipliers over its own propagated box before
    /// its relaxation, closing it without one when that reaches the incumbent (`on` or `off`;
    /// the same optimum either way) [default: on]
    #[arg(long, value_parser = super::solve::parse_on_off, action = clap::ArgAction::Set)]
    pub parent_dual_bounds: Option<bool>,
}

impl BnbArgs {
    /// The `bnb` settings these flags describe, `defaults`' where a flag is left out (the
    /// planner's own for a scene, the library's for an MPS file).
    pub fn settings(&self, defaults: BnbSettings) -> BnbSettings {
        BnbSettings {
            reduced_cost_tightening: self.reduced_costs.unwrap_or(defaults.reduced_cost_tightening),
            strong_branching_candidates: self
                .strong_branching_candidates
                .unwrap_or(defaults.strong_branching_candidates),
            strong_branching_iterations: match self.strong_branching_iterations {
                None => defaults.strong_branching_iterations,
                Some(0) => None,
                Some(k) => Some(k),
            },
            adaptive_strong_branching: self.adaptive_strong_branching.unwrap_or(defaults.adaptive_strong_branching),
            dive_after_level_dive: self.dive_after_level_dive.unwrap_or(defaults.dive_after_level_dive),
            last_level_dive: self.last_level_dive.unwrap_or(defaults.last_level_dive),
            flat_dive_batches: self.flat_dive_batches.unwrap_or(defaults.flat_dive_batches),
            probing: self.probing.unwrap_or(defaults.probing),
            coefficient_tightening: self.coefficient_tightening.unwrap_or(defaults.coefficient_tightening),
            implied_bound_cuts: self.implied_bound_cuts.unwrap_or(defaults.implied_bound_cuts),
            mir_cuts: self.mir_cuts.unwrap_or(defaults.mir_cuts),
            drop_redundant_rows: self.drop_redundant_rows.unwrap_or(defaults.drop_redundant_rows),
            propagated_qp_box: self.propagated_qp_box.unwrap_or(defaults.propagated_qp_box),
            node_reduction: self.node_reduction.unwrap_or(defaults.node_reduction),
            iterative_refinement: self.iterative_refinement.unwrap_or(defaults.iterative_refinement),
            parent_dual_bounds: self.parent_dual_bounds.unwrap_or(defaults.parent_dual_bounds),
            ..defaults
        }
    }

    /// One line for a bench's header: the settings with `defaults` where a flag is left out.
    pub fn describe(&self, defaults: BnbSettings) -> String {
        let s = self.settings(defaults);
        let on_off = |b: bool| if b { "on" } else { "off" };
        let strong = if s.strong_branching_candidates == 0 {
            "no strong branching".to_string()
        } else {
            format!(
                "strong branching on at most {} candidate(s) per node, {}, adaptive stop {}",
                s.strong_branching_candidates,
                match s.strong_branching_iterations {
                    None => "children uncapped".to_string(),
                    Some(k) => format!("children capped at {k} iterations"),
                },
                on_off(s.adaptive_strong_branching)
            )
        };
        format!(
            "bnb: root probing {}, coefficient tightening {}, implied-bound cuts {}, c-MIR cuts {}, redundant rows dropped {}, node QPs over the propagated box {}, node reduction {}, Clarabel iterative refinement {}, parent dual bounds {}, reduced-cost tightening {}, {strong}, root dive after a level dive's point {}, last-level dive {}, flat-bound dive batches {}",
            on_off(s.probing),
            on_off(s.coefficient_tightening),
            on_off(s.implied_bound_cuts),
            on_off(s.mir_cuts),
            on_off(s.drop_redundant_rows),
            on_off(s.propagated_qp_box),
            on_off(s.node_reduction),
            on_off(s.iterative_refinement),
            on_off(s.parent_dual_bounds),
            on_off(s.reduced_cost_tightening),
            on_off(s.dive_after_level_dive),
            on_off(s.last_level_dive),
            on_off(s.flat_dive_batches)
        )
    }
}

impl SolverArgs {
    /// The chosen backend, `default` when `--backend` is not given (an error names the feature
    /// when it is not compiled in).
    pub fn backend(&self, default: BackendKind) -> Result<BackendKind, Box<dyn Error>> {
        match &self.backend {
            Some(name) => Ok(name.parse()?),
            None => Ok(default),
        }
    }

    /// The solve options these flags describe for a solve on `backend`, validated; `defaults`'
    /// where a flag has no say (the planner's own, `PlanOptions::default().solve`, for a scene;
    /// the library's for an MPS file), and [`default_threads`] without `--threads`.
    pub fn options(&self, defaults: SolveOptions, backend: BackendKind) -> Result<SolveOptions, Box<dyn Error>> {
        let opts = SolveOptions {
            time_limit: time_limit(self.time_limit)?,
            rel_gap: self.gap,
            threads: self.threads.unwrap_or_else(|| default_threads(backend)),
            verbose: self.verbose,
            bnb: self.bnb.settings(defaults.bnb.clone()),
            ..defaults
        };
        validate_flags(&opts)?;
        Ok(opts)
    }
}

/// The library's check of `opts` ([`SolveOptions::validate`]), its messages in terms of the
/// command-line flags (`--gap`, `--threads`); shared by `solve`, `mps` and `bench`.
pub fn validate_flags(opts: &SolveOptions) -> Result<(), Box<dyn Error>> {
    opts.validate().map_err(|e| -> Box<dyn Error> {
        let invalid =
            |flag: &str, value: String, expected: &str| format!("{flag} {value} is invalid: expected {expected}");
        match e {
            BackendError::InvalidOption { option: "rel_gap", value, expected } => {
                invalid("--gap", value, expected).into()
            }
            BackendError::InvalidOption { option: "threads", value, expected } => {
                invalid("--threads", value, expected).into()
            }
            other => other.into(),
        }
    })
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

/// With `--verbose`, prints the report's notes (how the backend reached its answer: bounds,
/// relaxations, tightenings, who found the incumbents), one `note` line each.
pub fn print_notes(report: &SolveReport, verbose: bool) {
    if verbose {
        for n in &report.notes {
            println!("note       {n}");
        }
    }
}

/// The backend `mico mps` runs without `--backend`: `race` when more than one backend is
/// compiled (on standard MILP instances HiGHS is the stronger, on MIQPs only `bnb` solves the
/// true problem; the first to decide wins, on cores the other would leave idle), else the one
/// compiled backend.
pub fn default_mps_backend() -> BackendKind {
    match BackendKind::compiled().as_slice() {
        [only] => *only,
        _ => BackendKind::Race,
    }
}

/// The threads a solve on `backend` runs with without `--threads`: for `bnb`, the machine's cores
/// up to 2 (its parallel node evaluation was measured on two; more are untested, pass
/// `--threads` for them); 1 for HiGHS and for each entrant of a race, which already gives each
/// backend a core of two.
pub fn default_threads(backend: BackendKind) -> usize {
    match backend {
        BackendKind::Bnb => std::thread::available_parallelism().map_or(1, |n| n.get().min(2)),
        _ => 1,
    }
}

/// Time limit from seconds, rejecting nonsense (including values too large for a `Duration`).
pub fn time_limit(s: Option<f64>) -> Result<Option<Duration>, String> {
    let invalid = |t: f64| {
        let shown = if t.abs() >= 1e6 { format!("{t:e}") } else { t.to_string() };
        format!("--time-limit {shown} is invalid: expected a positive number of seconds below 1e15")
    };
    match s {
        None => Ok(None),
        Some(t) if t.is_finite() && t > 0.0 && t < 1e15 => {
            Duration::try_from_secs_f64(t).map(Some).map_err(|_| invalid(t))
        }
        Some(t) => Err(invalid(t)),
    }
}

/// Checks, before any work, that `path` can be an output file: its folder exists and it is not
/// itself a folder (so a typo in a path fails at once, not after a long solve).
pub fn check_output_path(flag: &str, path: &std::path::Path) -> Result<(), String> {
    if path.is_dir() {
        return Err(format!("{flag} `{}` is a folder: expected a file path", path.display()));
    }
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    if !parent.is_dir() {
        return Err(format!("{flag} `{}`: the folder `{}` does not exist", path.display(), parent.display()));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_limits_too_large_for_a_duration_are_errors() {
        assert!(time_limit(Some(1e300)).is_err_and(|e| e.contains("--time-limit")));
        assert!(time_limit(Some(f64::NAN)).is_err());
        assert!(time_limit(Some(0.0)).is_err());
        assert_eq!(time_limit(Some(2.5)), Ok(Some(Duration::from_millis(2500))));
    }

    #[test]
    fn output_paths_need_an_existing_folder() {
        assert!(check_output_path("--json", std::path::Path::new("plan.json")).is_ok());
        assert!(check_output_path("--json", std::path::Path::new("/no/such/folder/plan.json"))
            .is_err_and(|e| e.contains("does not exist")));
        assert!(check_output_path("--svg", std::path::Path::new(".")).is_err_and(|e| e.contains("folder")));
    }
}
