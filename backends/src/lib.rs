//! # mico-backends
//!
//! Solvers for mico's [`StandardForm`], each behind its own cargo feature, all returning the same
//! [`SolveReport`]:
//!
//! - `highs` ([`BackendKind::Highs`]): HiGHS as a MILP, built through good_lp; a convex quadratic
//!   cost is replaced by an outer approximation with tangent cuts, refined at the incumbent, so
//!   the report carries a valid lower bound and the true cost of the returned point.
//! - `clarabel` ([`BackendKind::Bnb`]): this project's own branch-and-bound over Clarabel QP
//!   relaxations, which solves the true MIQP.
//!
//! - `race` ([`BackendKind::Race`]): every compiled backend at once, each on its own thread;
//!   the first to decide wins and stops the others, and they share incumbents on the way
//!   (see [`race`] and [`exchange`]).
//!
//! The backend is chosen at run time among those compiled in:
//!
//! ```
//! use mico_backends::BackendKind;
//! // A backend compiled into this build parses; one that is not gives an error naming its feature.
//! let kind: Result<BackendKind, _> = "bnb".parse();
//! assert_eq!(kind.is_ok(), BackendKind::Bnb.is_compiled());
//! assert!("gurobi".parse::<BackendKind>().is_err());
//! ```
#![warn(missing_docs)]

pub mod error;
pub mod exchange;
pub mod options;
pub mod race;
pub mod report;
pub mod tighten;

#[cfg(feature = "clarabel")]
pub mod bnb;
#[cfg(feature = "highs")]
pub mod highs;

pub use error::BackendError;
pub use options::{BnbSettings, HighsSettings, Progress, ProgressCallback, SolveOptions, DEFAULT_REL_GAP, MAX_THREADS};
pub use report::{SolveReport, Status};
pub use tighten::{Range, RangeQuery, TightenStats};

use mico_dsl::{lower, LowerOptions, Model, StandardForm};
use std::fmt;
use std::str::FromStr;

/// A solver that consumes a standard form.
pub trait Backend: Send + Sync {
    /// The backend's run-time name (`"highs"` or `"bnb"`).
    fn name(&self) -> &'static str;
    /// Solves `form`. Limits, gaps and threads come from `opts`.
    fn solve(&self, form: &StandardForm, opts: &SolveOptions) -> Result<SolveReport, BackendError>;

    /// The range of each query's column over the continuous relaxation of `form`, case by
    /// case (optimisation-based bound tightening; see [`tighten`]). `opts.time_limit` bounds
    /// the whole call. The default solves one LP per side and case with [`Backend::solve`].
    fn relaxation_ranges(
        &self,
        form: &StandardForm,
        queries: &[RangeQuery],
        opts: &SolveOptions,
    ) -> Result<(Vec<Range>, TightenStats), BackendError> {
        tighten::relaxation_ranges_by_solves(self, form, queries, opts)
    }
}

/// The backends mico knows, whether or not compiled in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendKind {
    /// HiGHS MILP with a linearised cost (feature `highs`).
    Highs,
    /// Branch-and-bound over Clarabel QPs (feature `clarabel`).
    Bnb,
    /// Every compiled backend at once; the first to decide wins ([`race`]).
    Race,
}

impl BackendKind {
    /// Every solver mico knows (the race is not one: it runs them).
    pub const ALL: [BackendKind; 2] = [BackendKind::Highs, BackendKind::Bnb];

    /// The run-time name.
    pub fn name(self) -> &'static str {
        match self {
            BackendKind::Highs => "highs",
            BackendKind::Bnb => "bnb",
            BackendKind::Race => "race",
        }
    }

    /// True when the backend relaxes on/off squares ([`mico_dsl::QuadExpr::add_square_on`]) by
    /// their perspective: HiGHS by perspective tangent cuts, `bnb` by perspective cones (with its
    /// default [`BnbSettings::perspective`]).
    /// The race does when every compiled backend does.
    pub fn uses_perspective(self) -> bool {
        match self {
            BackendKind::Highs => true,
            BackendKind::Bnb => true,
            BackendKind::Race => Self::compiled().into_iter().all(Self::uses_perspective),
        }
    }

    /// The cargo feature that compiles it.
    pub fn feature(self) -> &'static str {
        match self {
            BackendKind::Highs => "highs",
            BackendKind::Bnb => "clarabel",
            BackendKind::Race => "highs` or `clarabel",
        }
    }

    /// True when compiled into this build (the race: when any backend is).
    pub fn is_compiled(self) -> bool {
        match self {
            BackendKind::Highs => cfg!(feature = "highs"),
            BackendKind::Bnb => cfg!(feature = "clarabel"),
            BackendKind::Race => cfg!(any(feature = "highs", feature = "clarabel")),
        }
    }

    /// The solvers compiled into this build (the race is not among them).
    pub fn compiled() -> Vec<BackendKind> {
        Self::ALL.into_iter().filter(|k| k.is_compiled()).collect()
    }

    /// An instance of the backend, or an error naming the feature that would compile it.
    pub fn instance(self) -> Result<Box<dyn Backend>, BackendError> {
        match self {
            #[cfg(feature = "highs")]
            BackendKind::Highs => Ok(Box::new(highs::HighsBackend)),
            #[cfg(feature = "clarabel")]
            BackendKind::Bnb => Ok(Box::new(bnb::BnbBackend)),
            BackendKind::Race if self.is_compiled() => Ok(Box::new(race::RaceBackend)),
            #[allow(unreachable_patterns)]
            other => Err(BackendError::NotCompiled { backend: other.name(), feature: other.feature() }),
        }
    }
}

impl fmt::Display for BackendKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for BackendKind {
    type Err = BackendError;
    fn from_str(s: &str) -> Result<Self, BackendError> {
        let kind = match s.trim().to_ascii_lowercase().as_str() {
            "highs" => BackendKind::Highs,
            "bnb" | "clarabel" => BackendKind::Bnb,
            "race" => BackendKind::Race,
            _ => return Err(BackendError::UnknownBackend { name: s.to_string() }),
        };
        if kind.is_compiled() {
            Ok(kind)
        } else {
            Err(BackendError::NotCompiled { backend: kind.name(), feature: kind.feature() })
        }
    }
}

/// Lowers `model`, solves it with `kind`, and checks the returned point against the model
/// (the report's [`SolveReport::check`]).
pub fn solve_model(
    model: &Model,
    kind: BackendKind,
    lower_opts: &LowerOptions,
    opts: &SolveOptions,
) -> Result<SolveReport, BackendError> {
    let lowered = match lower(model, lower_opts) {
        Ok(l) => l,
        Err(mico_dsl::LowerError::Infeasible { var, lb, ub, rows }) => {
            return Ok(SolveReport::infeasible_by_presolve(
                kind.name(),
                format!("bound propagation: `{var}` in [{lb}, {ub}] by {rows:?}"),
            ))
        }
        Err(e) => return Err(BackendError::Lowering(e)),
    };
    let mut report = kind.instance()?.solve(&lowered.form, opts)?;
    report.attach_check(model, &lowered.form)?;
    Ok(report)
}
