//! HiGHS model statuses, mapped one by one (good_lp folds "unbounded or infeasible" into
//! infeasible and every limit into a time limit; this module does not).

use highs_sys::HighsInt;

/// What one HiGHS run ended with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Outcome {
    /// Optimal (within the MIP gap for a MIP).
    Optimal,
    /// Proven infeasible.
    Infeasible,
    /// Proven unbounded.
    Unbounded,
    /// HiGHS (typically its presolve) proved that no finite optimum exists without deciding
    /// which of the two it is; the caller resolves it.
    UnboundedOrInfeasible,
    /// The time limit was reached, or the caller's interrupt was raised (the report then says
    /// `Interrupted`).
    TimeLimit,
    /// The node limit (`mip_max_nodes`) was reached.
    NodeLimit,
    /// HiGHS could not proceed reliably, or stopped for a reason this backend never asks for;
    /// the status name says which.
    Numerical(&'static str),
    /// HiGHS did not accept the model or did not run: a bug in the caller, not an outcome.
    Error(&'static str),
}

/// HiGHS's name of a raw model status.
pub(crate) fn status_name(raw: HighsInt) -> &'static str {
    match raw {
        highs_sys::MODEL_STATUS_NOTSET => "not set",
        highs_sys::MODEL_STATUS_LOAD_ERROR => "load error",
        highs_sys::MODEL_STATUS_MODEL_ERROR => "model error",
        highs_sys::MODEL_STATUS_PRESOLVE_ERROR => "presolve error",
        highs_sys::MODEL_STATUS_SOLVE_ERROR => "solve error",
        highs_sys::MODEL_STATUS_POSTSOLVE_ERROR => "postsolve error",
        highs_sys::MODEL_STATUS_MODEL_EMPTY => "empty model",
        highs_sys::MODEL_STATUS_OPTIMAL => "optimal",
        highs_sys::MODEL_STATUS_INFEASIBLE => "infeasible",
        highs_sys::MODEL_STATUS_UNBOUNDED_OR_INFEASIBLE => "unbounded or infeasible",
        highs_sys::MODEL_STATUS_UNBOUNDED => "unbounded",
        highs_sys::MODEL_STATUS_OBJECTIVE_BOUND => "objective bound reached",
        highs_sys::MODEL_STATUS_OBJECTIVE_TARGET => "objective target reached",
        highs_sys::MODEL_STATUS_REACHED_TIME_LIMIT => "time limit reached",
        highs_sys::MODEL_STATUS_REACHED_ITERATION_LIMIT => "iteration limit reached",
        highs_sys::MODEL_STATUS_UNKNOWN => "unknown",
        highs_sys::MODEL_STATUS_REACHED_SOLUTION_LIMIT => "solution limit reached",
        highs_sys::MODEL_STATUS_REACHED_INTERRUPT => "interrupted",
        highs_sys::MODEL_STATUS_REACHED_MEMORY_LIMIT => "memory limit reached",
        highs_sys::MODEL_STATUS_HIGHS_INTERRUPT => "interrupted by HiGHS",
        _ => "unrecognised status",
    }
}

/// Maps a raw model status. HiGHS reports its node limit (`mip_max_nodes`) as "solution limit"
/// (`kSolutionLimit`, shared with `mip_max_leaves` and `mip_max_improving_sols`, which this
/// backend never sets), so that status is a node limit exactly when a node limit was set.
pub(crate) fn classify(raw: HighsInt, node_limit_set: bool) -> Outcome {
    match raw {
        highs_sys::MODEL_STATUS_OPTIMAL => Outcome::Optimal,
        highs_sys::MODEL_STATUS_INFEASIBLE => Outcome::Infeasible,
        highs_sys::MODEL_STATUS_UNBOUNDED => Outcome::Unbounded,
        highs_sys::MODEL_STATUS_UNBOUNDED_OR_INFEASIBLE => Outcome::UnboundedOrInfeasible,
        // the interrupt callback answers only the caller's stop signal, a limit like the clock
        highs_sys::MODEL_STATUS_REACHED_TIME_LIMIT | highs_sys::MODEL_STATUS_REACHED_INTERRUPT => Outcome::TimeLimit,
        highs_sys::MODEL_STATUS_REACHED_SOLUTION_LIMIT if node_limit_set => Outcome::NodeLimit,
        highs_sys::MODEL_STATUS_NOTSET
        | highs_sys::MODEL_STATUS_LOAD_ERROR
        | highs_sys::MODEL_STATUS_MODEL_ERROR
        | highs_sys::MODEL_STATUS_MODEL_EMPTY => Outcome::Error(status_name(raw)),
        other => Outcome::Numerical(status_name(other)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statuses_are_not_folded() {
        assert_eq!(classify(highs_sys::MODEL_STATUS_UNBOUNDED_OR_INFEASIBLE, false), Outcome::UnboundedOrInfeasible);
        assert_eq!(classify(highs_sys::MODEL_STATUS_INFEASIBLE, false), Outcome::Infeasible);
        assert_eq!(classify(highs_sys::MODEL_STATUS_UNBOUNDED, false), Outcome::Unbounded);
        assert_eq!(classify(highs_sys::MODEL_STATUS_REACHED_TIME_LIMIT, true), Outcome::TimeLimit);
        assert_eq!(classify(highs_sys::MODEL_STATUS_REACHED_SOLUTION_LIMIT, true), Outcome::NodeLimit);
        // only the caller's interrupt triggers HiGHS's user interrupt: a limit, like the clock
        assert_eq!(classify(highs_sys::MODEL_STATUS_REACHED_INTERRUPT, false), Outcome::TimeLimit);
        assert_eq!(
            classify(highs_sys::MODEL_STATUS_REACHED_SOLUTION_LIMIT, false),
            Outcome::Numerical("solution limit reached")
        );
        assert_eq!(
            classify(highs_sys::MODEL_STATUS_REACHED_ITERATION_LIMIT, false),
            Outcome::Numerical("iteration limit reached")
        );
        assert_eq!(
            classify(highs_sys::MODEL_STATUS_HIGHS_INTERRUPT, false),
            Outcome::Numerical("interrupted by HiGHS")
        );
        assert_eq!(classify(highs_sys::MODEL_STATUS_MODEL_ERROR, false), Outcome::Error("model error"));
    }
}
