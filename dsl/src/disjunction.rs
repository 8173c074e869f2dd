//! Disjunctions: exactly one (or at most one) of several polyhedra holds.
//!
//! A [`Disjunction`] is a list of *arms*; arm `k` is a binary `z_k` and a set of linear
//! constraints `A_k x ≤ b_k` (each a [`LinearConstraint`], so ranges and equalities are allowed).
//! Its meaning is
//!
//! ```text
//! Σ_k z_k = 1   (or ≤ 1),      z_k = 1 ⇒ A_k x ≤ b_k   for every arm k
//! ```
//!
//! (with at most one, `Σ z = 0` leaves `x` only within its bounds). An arm may also declare
//! **local variables** (as Pyomo GDP's `LocalVars`): variables that are zero unless the arm is
//! active, e.g. a contact parameter that only means something on its facet. Local variables are
//! part of the meaning — `z_k = 0 ⇒ v = 0` — and the hull lowering does not disaggregate them.
//!
//! Two lowerings, chosen per disjunction with [`Disjunction::lowering`] or for all of them with
//! [`crate::LowerOptions::disjunction_lowering`] (see [`crate::lower::disjunction`]):
//! - [`DisjunctionLowering::BigM`]: every arm row becomes an indicator `z_k ⇒ row` whose M the
//!   big-M pass derives from the (propagated) variable bounds;
//! - [`DisjunctionLowering::Hull`]: the convex-hull reformulation of Balas (Pyomo's
//!   `gdp.hull`): disaggregated copies of the arms' variables, whose LP relaxation is the convex
//!   hull of the union of the arms intersected with the variable box — never weaker than big-M.
//!   It needs finite bounds on every variable the arms use.
//!
//! ```
//! use mico_dsl::{lower, Disjunction, DisjunctionLowering, LinearConstraint, LowerOptions, Model, VarSpec};
//! let mut m = Model::new("demo");
//! let x = m.add_var(VarSpec::continuous(0.0, 10.0).named("x")).unwrap();
//! let z1 = m.add_var(VarSpec::binary().named("z1")).unwrap();
//! let z2 = m.add_var(VarSpec::binary().named("z2")).unwrap();
//! // x ∈ [1, 2] or x ∈ [6, 8]
//! let d = Disjunction::exactly_one()
//!     .arm(z1, [LinearConstraint::range(1.0, x, 2.0)])
//!     .arm(z2, [LinearConstraint::geq(x, 6.0), LinearConstraint::leq(x, 8.0)])
//!     .lowering(DisjunctionLowering::Hull)
//!     .named("gap");
//! m.add(d).unwrap();
//! m.minimize(-1.0 * x).unwrap();
//! // the point x = 7, z2 = 1 satisfies the disjunction; x = 4 satisfies no arm
//! assert_eq!(m.check(&[7.0, 0.0, 1.0]).unwrap().disjunctions.value, 0.0);
//! assert!(m.check(&[4.0, 1.0, 0.0]).unwrap().disjunctions.value > 0.0);
//! let hull = lower(&m, &LowerOptions::default()).unwrap();
//! // one copy of x per arm
//! assert_eq!(hull.form.num_cols(), 5);
//! ```

use crate::constraint::LinearConstraint;
use crate::group::GroupKind;
use crate::var::Var;

/// How a disjunction is lowered to rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DisjunctionLowering {
    /// Each arm row as an indicator `z_k ⇒ row`, M derived from the variable bounds.
    #[default]
    BigM,
    /// The convex hull (Balas): disaggregated copies of the arms' variables.
    Hull,
}

impl std::str::FromStr for DisjunctionLowering {
    type Err = String;
    /// `bigm` or `hull`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim() {
            "bigm" | "big-m" | "big_m" => Ok(DisjunctionLowering::BigM),
            "hull" => Ok(DisjunctionLowering::Hull),
            other => Err(format!("`{other}` is not a disjunction lowering (expected bigm or hull)")),
        }
    }
}

impl std::fmt::Display for DisjunctionLowering {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            DisjunctionLowering::BigM => "bigm",
            DisjunctionLowering::Hull => "hull",
        })
    }
}

/// One arm of a disjunction: a binary and the constraints that hold when it is 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Arm {
    /// The binary selecting this arm.
    pub binary: Var,
    /// The constraints enforced when `binary = 1`.
    pub constraints: Vec<LinearConstraint>,
    /// Variables that are zero unless this arm is active (not disaggregated by the hull).
    pub local: Vec<Var>,
}

impl Arm {
    /// True when the arm's binary (rounded at 0.5) is 1.
    pub fn is_active(&self, values: &[f64]) -> bool {
        values.get(self.binary.index()).copied().unwrap_or(0.0) >= 0.5
    }

    /// How far a point is from this arm's constraints (its local variables ignored).
    pub fn violation(&self, values: &[f64]) -> f64 {
        self.constraints.iter().map(|c| c.violation(values)).fold(0.0, f64::max)
    }
}

/// Exactly one (or at most one) of several sets of linear constraints holds (see the module
/// documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Disjunction {
    /// Exactly one or at most one arm is active.
    pub kind: GroupKind,
    /// The arms.
    pub arms: Vec<Arm>,
    /// How to lower it (unless [`crate::LowerOptions::disjunction_lowering`] overrides it).
    pub lowering: DisjunctionLowering,
    /// Optional name (the base of every generated row and column name).
    pub name: Option<String>,
}

impl Disjunction {
    /// An empty disjunction of which exactly one arm will hold.
    pub fn exactly_one() -> Self {
        Disjunction {
            kind: GroupKind::ExactlyOne,
            arms: Vec::new(),
            lowering: DisjunctionLowering::default(),
            name: None,
        }
    }

    /// An empty disjunction of which at most one arm will hold.
    pub fn at_most_one() -> Self {
        Disjunction { kind: GroupKind::AtMostOne, ..Self::exactly_one() }
    }

    /// Adds an arm: `binary = 1 ⇒ constraints`.
    pub fn arm(self, binary: Var, constraints: impl IntoIterator<Item = LinearConstraint>) -> Self {
        self.arm_with_local(binary, constraints, [])
    }

    /// Adds an arm with local variables: `binary = 1 ⇒ constraints`, and `binary = 0 ⇒ v = 0`
    /// for every `v` in `local`. A local variable may not appear in another arm.
    pub fn arm_with_local(
        mut self,
        binary: Var,
        constraints: impl IntoIterator<Item = LinearConstraint>,
        local: impl IntoIterator<Item = Var>,
    ) -> Self {
        self.arms.push(Arm {
            binary,
            constraints: constraints.into_iter().collect(),
            local: local.into_iter().collect(),
        });
        self
    }

    /// The same disjunction with this lowering.
    pub fn lowering(mut self, lowering: DisjunctionLowering) -> Self {
        self.lowering = lowering;
        self
    }

    /// The same disjunction with a name.
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = Some(name.into());
        self
    }

    /// How far a point is from satisfying the disjunction: the worst of the row `Σ z = 1`
    /// (`≤ 1`), the constraints of every active arm (binary rounded at 0.5), and the local
    /// variables of every inactive arm (which must be 0).
    pub fn violation(&self, values: &[f64]) -> f64 {
        let at = |v: Var| values.get(v.index()).copied().unwrap_or(0.0);
        let s: f64 = self.arms.iter().map(|a| at(a.binary)).sum();
        let mut worst = match self.kind {
            GroupKind::ExactlyOne => (s - 1.0).abs(),
            GroupKind::AtMostOne => (s - 1.0).max(0.0),
        };
        for arm in &self.arms {
            let v = if arm.is_active(values) {
                arm.violation(values)
            } else {
                arm.local.iter().map(|&v| at(v).abs()).fold(0.0, f64::max)
            };
            worst = worst.max(v);
        }
        worst
    }

    /// Every variable used by some arm's constraints that is not local to an arm, in order of
    /// first appearance: the variables the hull lowering disaggregates.
    pub fn shared_vars(&self) -> Vec<Var> {
        let local: std::collections::HashSet<Var> = self.arms.iter().flat_map(|a| a.local.iter().copied()).collect();
        let mut seen = std::collections::HashSet::new();
        let mut out = Vec::new();
        for arm in &self.arms {
            for c in &arm.constraints {
                for &(v, _) in &c.expr.terms {
                    if !local.contains(&v) && seen.insert(v) {
                        out.push(v);
                    }
                }
            }
        }
        out
    }
}
