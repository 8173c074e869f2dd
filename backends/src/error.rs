//! Backend errors.

use thiserror::Error;

/// Why a solve could not run (a solve that ran reports its outcome as a [`crate::Status`]).
#[derive(Debug, Error)]
pub enum BackendError {
    /// The name is not a backend mico knows.
    #[error("unknown backend `{name}` (expected `highs`, `bnb` or `race`)")]
    UnknownBackend {
        /// What was asked for.
        name: String,
    },
    /// The backend exists but this build does not include it.
    #[error("backend `{backend}` is not compiled into this build; rebuild with `--features {feature}`")]
    NotCompiled {
        /// Backend name.
        backend: &'static str,
        /// Cargo feature that compiles it.
        feature: &'static str,
    },
    /// The model could not be lowered.
    #[error("lowering failed: {0}")]
    Lowering(#[from] mico_dsl::LowerError),
    /// Checking the returned point against the model failed to run.
    #[error("model check failed: {0}")]
    Model(#[from] mico_dsl::ModelError),
    /// The standard form cannot be handled by this backend (e.g. an unbounded square for the
    /// linearised cost); names the column or term.
    #[error("{backend}: unsupported model: {detail}")]
    Unsupported {
        /// Backend name.
        backend: &'static str,
        /// What and where.
        detail: String,
    },
    /// An option value is out of range.
    #[error("option `{option}` = {value} is invalid: expected {expected}")]
    InvalidOption {
        /// Option name.
        option: &'static str,
        /// Given value.
        value: String,
        /// What is allowed.
        expected: &'static str,
    },
    /// The underlying solver failed in a way that is not a status.
    #[error("{backend}: solver failure: {detail}")]
    Solver {
        /// Backend name.
        backend: &'static str,
        /// Message.
        detail: String,
    },
}
