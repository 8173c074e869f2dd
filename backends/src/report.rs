//! The report every backend returns.

use mico_dsl::{CheckReport, Model, StandardForm};
use serde::{Deserialize, Serialize};

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Optimal within the gap tolerances.
    Optimal,
    /// Proven infeasible.
    Infeasible,
    /// Proven unbounded.
    Unbounded,
    /// Stopped at the time limit.
    TimeLimit,
    /// Stopped at the node limit.
    NodeLimit,
    /// The solver could not proceed reliably.
    NumericalError,
    /// Stopped by [`crate::SolveOptions::interrupt`] (keeping its incumbent and bound).
    Interrupted,
}

impl Status {
    /// The JSON / CLI spelling: `optimal`, `infeasible`, `unbounded`, `time_limit`, `node_limit`,
    /// `numerical_error`, `interrupted`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::Infeasible => "infeasible",
            Status::Unbounded => "unbounded",
            Status::TimeLimit => "time_limit",
            Status::NodeLimit => "node_limit",
            Status::NumericalError => "numerical_error",
            Status::Interrupted => "interrupted",
        }
    }

    /// True for a decided outcome (optimal or infeasible).
    pub fn is_decided(self) -> bool {
        matches!(self, Status::Optimal | Status::Infeasible)
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The outcome of a solve, in the model's terms (its objective sense, its variables).
#[derive(Clone, Debug, PartialEq)]
pub struct SolveReport {
    /// Backend name.
    pub backend: String,
    /// How it ended.
    pub status: Status,
    /// The true objective of the original model at the returned point (real quadratic cost,
    /// whatever the backend optimised).
    pub objective: Option<f64>,
    /// The best proven bound on the true objective (below for minimisation, above for
    /// maximisation); `None` when nothing was proven.
    pub bound: Option<f64>,
    /// What the backend optimised at the returned point, when it differs from the true
    /// objective (the HiGHS backend's linearised cost).
    pub surrogate_objective: Option<f64>,
    /// Nodes processed.
    pub nodes: u64,
    /// Simplex / interior-point iterations, summed.
    pub iterations: u64,
    /// Wall time in seconds.
    pub seconds: f64,
    /// Values of the model's variables at the returned point.
    pub values: Option<Vec<f64>>,
    /// Values of every standard-form column.
    pub columns: Option<Vec<f64>>,
    /// The returned point checked against the model (set by [`crate::solve_model`]).
    pub check: Option<CheckReport>,
    /// Notes: e.g. how node bounds were made valid, outer-approximation rounds.
    pub notes: Vec<String>,
}

impl SolveReport {
    /// The rest of the first note that begins with `prefix` (how the race and the exchange
    /// find their own notes again).
    pub fn note_after(&self, prefix: &str) -> Option<&str> {
        self.notes.iter().find_map(|n| n.strip_prefix(prefix))
    }

    /// A report with nothing but a backend and a status.
    pub fn empty(backend: &str, status: Status) -> Self {
        SolveReport {
            backend: backend.to_string(),
            status,
            objective: None,
            bound: None,
            surrogate_objective: None,
            nodes: 0,
            iterations: 0,
            seconds: 0.0,
            values: None,
            columns: None,
            check: None,
            notes: Vec::new(),
        }
    }

    /// Infeasibility proven before any solver ran.
    pub fn infeasible_by_presolve(backend: &str, why: String) -> Self {
        let mut r = Self::empty(backend, Status::Infeasible);
        r.notes.push(why);
        r
    }

    /// True when the report carries a point.
    pub fn has_incumbent(&self) -> bool {
        self.values.is_some()
    }

    /// Relative gap `|objective − bound| / max(|objective|, 1e-10)`, when both exist.
    pub fn gap(&self) -> Option<f64> {
        match (self.objective, self.bound) {
            (Some(o), Some(b)) => Some(((o - b).abs() / o.abs().max(1e-10)).max(0.0)),
            _ => None,
        }
    }

    /// Checks the returned point against the model; the result goes in [`SolveReport::check`].
    pub fn attach_check(&mut self, model: &Model, form: &StandardForm) -> Result<(), mico_dsl::ModelError> {
        if let Some(v) = &self.values {
            let envs = form.envelopes();
            self.check = Some(model.check_with_envelopes(v, Some(&envs))?);
        }
        Ok(())
    }

    /// Fills objective, values and columns from a full column vector of `form`.
    pub fn set_point(&mut self, form: &StandardForm, x: Vec<f64>) {
        self.objective = Some(form.user_objective(form.objective_value(&x)));
        self.values = Some(form.model_values(&x));
        self.columns = Some(x);
    }
}
