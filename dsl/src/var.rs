//! Decision variables: handles, kinds, bounds and names.

use serde::{Deserialize, Serialize};

/// A handle to a decision variable of a [`crate::Model`].
///
/// It is a small `Copy` index; arithmetic on it builds expressions:
///
/// ```
/// use mico_dsl::{Model, VarSpec};
/// let mut m = Model::new("demo");
/// let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
/// let y = m.add_var(VarSpec::continuous(0.0, 4.0).named("y")).unwrap();
/// let e = 2.0 * x + y - 3.0;
/// assert_eq!(e.eval(&[1.0, 1.0]), 0.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Var(pub(crate) usize);

impl Var {
    /// The variable's position in the model, which is also its column in the standard form.
    pub fn index(self) -> usize {
        self.0
    }

    /// A handle from a raw index. The caller guarantees that the model has that many variables;
    /// [`crate::Model`] methods check it and report an error otherwise.
    pub fn from_index(index: usize) -> Self {
        Var(index)
    }
}

/// What values a variable may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum VarKind {
    /// Any real value within its bounds.
    Continuous,
    /// 0 or 1.
    Binary,
    /// Any integer within its bounds.
    Integer,
}

impl VarKind {
    /// True for binary and general integer variables.
    pub fn is_integer(self) -> bool {
        !matches!(self, VarKind::Continuous)
    }
}

/// A variable as the model stores it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VarData {
    /// Unique name (generated as `x{index}` when the user gave none).
    pub name: String,
    /// Continuous, binary or integer.
    pub kind: VarKind,
    /// Lower bound, possibly `-inf`.
    pub lb: f64,
    /// Upper bound, possibly `+inf`.
    pub ub: f64,
    /// Branching priority (higher is branched first; 0 when none was given).
    #[serde(default)]
    pub priority: i32,
}

/// A description of a variable to add: kind, bounds and an optional name.
///
/// ```
/// use mico_dsl::{Model, VarSpec};
/// let mut m = Model::new("demo");
/// let z = m.add_var(VarSpec::binary().named("z")).unwrap();
/// let n = m.add_var(VarSpec::integer(0.0, 10.0)).unwrap();
/// let free = m.add_var(VarSpec::free()).unwrap();
/// assert_eq!(m.var(z).name, "z");
/// assert_eq!(m.var(free).lb, f64::NEG_INFINITY);
/// assert_eq!(m.var(n).ub, 10.0);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct VarSpec {
    /// Kind of the variable.
    pub kind: VarKind,
    /// Lower bound.
    pub lb: f64,
    /// Upper bound.
    pub ub: f64,
    /// Name, or `None` for a generated one.
    pub name: Option<String>,
    /// Branching priority for branch-and-bound backends (higher first; default 0).
    pub priority: i32,
}

impl VarSpec {
    /// A continuous variable in `[lb, ub]` (either may be infinite).
    pub fn continuous(lb: f64, ub: f64) -> Self {
        VarSpec { kind: VarKind::Continuous, lb, ub, name: None, priority: 0 }
    }

    /// A continuous variable with no bounds.
    pub fn free() -> Self {
        Self::continuous(f64::NEG_INFINITY, f64::INFINITY)
    }

    /// A continuous variable in `[0, +inf)`.
    pub fn nonnegative() -> Self {
        Self::continuous(0.0, f64::INFINITY)
    }

    /// A binary variable.
    pub fn binary() -> Self {
        VarSpec { kind: VarKind::Binary, lb: 0.0, ub: 1.0, name: None, priority: 0 }
    }

    /// A general integer variable in `[lb, ub]`.
    pub fn integer(lb: f64, ub: f64) -> Self {
        VarSpec { kind: VarKind::Integer, lb, ub, name: None, priority: 0 }
    }

    /// The same specification with a name.
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = Some(name.into());
        self
    }

    /// The same specification with a branching priority: backends that honour priorities
    /// ([`crate::StandardForm::priorities`]) branch on fractional columns of the highest
    /// priority first. Meaningful for integer variables; ignored by backends without priorities.
    ///
    /// ```
    /// use mico_dsl::{Model, VarSpec};
    /// let mut m = Model::new("demo");
    /// let z = m.add_var(VarSpec::binary().priority(2)).unwrap();
    /// assert_eq!(m.var(z).priority, 2);
    /// ```
    pub fn priority(mut self, priority: i32) -> Self {
        self.priority = priority;
        self
    }
}
