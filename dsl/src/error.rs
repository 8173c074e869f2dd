//! Errors of model building, checking and lowering.

use thiserror::Error;

/// An error while building or evaluating a [`crate::Model`].
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ModelError {
    /// A variable's bounds are NaN or crossed.
    #[error("variable `{var}`: bounds [{lb}, {ub}] are invalid (expected lb <= ub, neither NaN)")]
    InvalidBounds {
        /// Variable name.
        var: String,
        /// Given lower bound.
        lb: f64,
        /// Given upper bound.
        ub: f64,
    },
    /// Two variables, or two constraints, share a name.
    #[error("{what} name `{name}` is already used (names must be unique)")]
    DuplicateName {
        /// "variable" or "constraint".
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A handle refers to a variable the model does not have.
    #[error("{context}: variable index {index} does not exist (the model has {count} variables)")]
    UnknownVar {
        /// Where the handle was used.
        context: String,
        /// The index.
        index: usize,
        /// How many variables there are.
        count: usize,
    },
    /// A constraint handle refers to an item the model does not have.
    #[error("{what} handle {index} does not exist (the model has {count})")]
    UnknownHandle {
        /// Kind of item.
        what: &'static str,
        /// The index.
        index: usize,
        /// How many there are.
        count: usize,
    },
    /// A binary was expected.
    #[error("{context}: variable `{var}` must be binary, but it is {kind}")]
    NotBinary {
        /// Where.
        context: String,
        /// Variable name.
        var: String,
        /// Its kind.
        kind: String,
    },
    /// A coefficient or bound is NaN.
    #[error("{context}: {what} is NaN")]
    NotANumber {
        /// Where.
        context: String,
        /// Which number.
        what: String,
    },
    /// The objective is not convex (for minimisation) or concave (for maximisation).
    #[error("objective is not {expected}: {term} ({detail})")]
    NotConvex {
        /// "convex" or "concave".
        expected: &'static str,
        /// The offending term, written out.
        term: String,
        /// Why (eigenvalue, direction).
        detail: String,
    },
    /// A bilinear constraint's envelope is malformed.
    #[error("bilinear `{name}`: {source}")]
    Envelope {
        /// Bilinear name.
        name: String,
        /// What is wrong.
        #[source]
        source: crate::bilinear::EnvelopeError,
    },
    /// A group is empty.
    #[error("group `{name}` has no members")]
    EmptyGroup {
        /// Group name.
        name: String,
    },
    /// A point has the wrong number of values.
    #[error("point has {got} values, expected one per model variable ({expected})")]
    WrongValueCount {
        /// Variables in the model.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A big-M override is not a positive finite number.
    #[error("indicator `{name}`: big-M override {value} is invalid (expected a finite number >= 0)")]
    InvalidBigM {
        /// Indicator name.
        name: String,
        /// The value.
        value: f64,
    },
    /// A disjunction has no arms.
    #[error("disjunction `{name}` has no arms (expected at least one)")]
    EmptyDisjunction {
        /// Disjunction name.
        name: String,
    },
    /// Two arms of a disjunction share their binary.
    #[error("disjunction `{name}`: binary `{var}` selects arms {} and {} (expected one binary per arm)", arms.0, arms.1)]
    DuplicateArmBinary {
        /// Disjunction name.
        name: String,
        /// The binary.
        var: String,
        /// The two arms.
        arms: (usize, usize),
    },
    /// An arm's constraints (or local variables) use one of the disjunction's own binaries.
    #[error("disjunction `{name}`, arm {arm}: uses the disjunction's binary `{var}` in its constraints or local variables (expected the binaries only as arm switches)")]
    ArmUsesSelector {
        /// Disjunction name.
        name: String,
        /// The arm.
        arm: usize,
        /// The binary.
        var: String,
    },
    /// A variable local to one arm is used by another arm.
    #[error("disjunction `{name}`: variable `{var}` is local to arm {} but used by arm {} (expected a local variable in its own arm only)", arms.0, arms.1)]
    SharedLocalVar {
        /// Disjunction name.
        name: String,
        /// Variable name.
        var: String,
        /// The arm it is local to, and the other arm.
        arms: (usize, usize),
    },
}
