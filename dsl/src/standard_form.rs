//! The solver-neutral standard form that lowering produces and backends consume.
//!
//! ```text
//! minimise    c₀ + cᵀx + ½ xᵀHx
//! subject to  row_lb ≤ A x ≤ row_ub,   col_lb ≤ x ≤ col_ub,   x_j ∈ ℤ for integer columns
//! ```
//!
//! A maximisation model is stored negated (so backends always minimise) with `sense` recording
//! the original direction; [`StandardForm::user_objective`] turns a minimised value back.
//! Columns `0..model_columns` are the model's variables in order, so a solution maps back by
//! truncation; later columns are generated (McCormick cell binaries, hull copies of bilinear
//! factors and of disjunctions' variables).

use crate::bilinear::Envelope;
use crate::group::GroupKind;
use crate::model::{BilinearId, ConstraintId, DisjunctionId, GroupId, IndicatorId, Sense};
use crate::var::Var;

/// Which model item a generated row or column comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// A linear constraint.
    Constraint(ConstraintId),
    /// An indicator constraint.
    Indicator(IndicatorId),
    /// A bilinear equality.
    Bilinear(BilinearId),
    /// An exactly-one / at-most-one group.
    Group(GroupId),
    /// A disjunction.
    Disjunction(DisjunctionId),
    /// A model variable.
    Variable(Var),
}

/// Where a row came from, and a short human description of what it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Origin {
    /// The model item.
    pub source: Source,
    /// E.g. `"upper side, M = 0.35 (from bounds)"` or `"cell 2: w >= vL*u + uL*v - uL*vL"`.
    pub detail: String,
}

/// Which factor a hull copy column stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Factor {
    /// The partitioned factor u.
    U,
    /// The other factor v.
    V,
    /// The product w.
    W,
}

/// Where a column came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnOrigin {
    /// A model variable.
    Variable(Var),
    /// The binary selecting one McCormick cell.
    CellBinary {
        /// The bilinear equality.
        bilinear: BilinearId,
        /// Cell index (see [`Envelope::cells`]).
        cell: usize,
    },
    /// A disaggregated copy of a factor in the hull form.
    CellCopy {
        /// The bilinear equality.
        bilinear: BilinearId,
        /// Cell index.
        cell: usize,
        /// Which factor.
        of: Factor,
    },
    /// A disaggregated copy of a variable in the hull form of a disjunction.
    DisjunctionCopy {
        /// The disjunction.
        disjunction: DisjunctionId,
        /// The arm whose copy it is; `None` for the free copy of an at-most-one disjunction
        /// (the part of the variable when no arm is active).
        arm: Option<usize>,
        /// The model variable it is a copy of.
        of: Var,
    },
}

/// A column (variable) of the standard form.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Unique name.
    pub name: String,
    /// Lower bound (`-inf` allowed).
    pub lb: f64,
    /// Upper bound (`+inf` allowed).
    pub ub: f64,
    /// Integrality.
    pub integer: bool,
    /// Where it came from.
    pub origin: ColumnOrigin,
}

/// A sparse row `lb ≤ Σ a_j x_j ≤ ub`.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Unique name.
    pub name: String,
    /// `(column, coefficient)`, sorted by column, no duplicates, no zeros.
    pub coeffs: Vec<(usize, f64)>,
    /// Lower bound (`-inf` allowed).
    pub lb: f64,
    /// Upper bound (`+inf` allowed).
    pub ub: f64,
    /// Where it came from.
    pub origin: Origin,
}

impl Row {
    /// `Σ a_j x_j` at a point.
    pub fn activity(&self, x: &[f64]) -> f64 {
        self.coeffs.iter().map(|&(j, a)| a * x[j]).sum()
    }

    /// How far a point is from satisfying the row.
    pub fn violation(&self, x: &[f64]) -> f64 {
        let a = self.activity(x);
        (self.lb - a).max(a - self.ub).max(0.0)
    }
}

/// A weighted square `weight·(Σ c_j x_j + offset)²`, `weight > 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct SquareTerm {
    /// Positive weight.
    pub weight: f64,
    /// Sparse coefficients.
    pub coeffs: Vec<(usize, f64)>,
    /// Constant inside the square.
    pub offset: f64,
    /// The binary column whose value 0 forces the inner value to 0 (an on/off square, see
    /// [`crate::QuadExpr::add_square_on`]); lowering has checked the claim by propagation.
    pub on: Option<usize>,
}

impl SquareTerm {
    /// The inner linear value `Σ c_j x_j + offset`.
    pub fn inner(&self, x: &[f64]) -> f64 {
        self.coeffs.iter().map(|&(j, c)| c * x[j]).sum::<f64>() + self.offset
    }
}

/// The objective written as `constant + linearᵀx + Σ weight·(cᵀx + offset)²` — the same
/// function as the polynomial form, for backends that linearise square by square.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SquareDecomposition {
    /// Constant outside the squares.
    pub constant: f64,
    /// Dense linear part outside the squares.
    pub linear: Vec<f64>,
    /// The squares (weights > 0).
    pub terms: Vec<SquareTerm>,
    /// True when the squares are the model's own (written as a sum of squares); false when the
    /// Hessian had to be factorised (eigen-decomposition).
    pub from_model: bool,
}

/// The objective in minimisation form: `constant + linearᵀx + ½ xᵀHx`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QuadObjective {
    /// Constant.
    pub constant: f64,
    /// Dense linear coefficients, one per column.
    pub linear: Vec<f64>,
    /// Upper triangle `(i, j, h_ij)` with `i ≤ j` of the PSD Hessian H (so `½ xᵀHx`; an entry
    /// with `i < j` stands for both `h_ij` and `h_ji`).
    pub hessian: Vec<(usize, usize, f64)>,
    /// The same function as a sum of squares.
    pub squares: SquareDecomposition,
}

impl QuadObjective {
    /// Value at a point.
    pub fn value(&self, x: &[f64]) -> f64 {
        let lin: f64 = self.linear.iter().zip(x).map(|(c, v)| c * v).sum();
        let quad: f64 =
            self.hessian.iter().map(|&(i, j, h)| if i == j { 0.5 * h * x[i] * x[i] } else { h * x[i] * x[j] }).sum();
        self.constant + lin + quad
    }

    /// True when there is a quadratic part.
    pub fn is_quadratic(&self) -> bool {
        self.hessian.iter().any(|t| t.2 != 0.0)
    }
}

/// An SOS1 set: at most (or exactly) one of its columns is nonzero.
#[derive(Clone, Debug, PartialEq)]
pub struct Sos1Set {
    /// Binary columns.
    pub columns: Vec<usize>,
    /// Exactly one or at most one.
    pub kind: GroupKind,
    /// Where it came from.
    pub source: Source,
}

/// What lowering did with a bilinear equality: its columns and the envelope it used.
#[derive(Clone, Debug, PartialEq)]
pub struct BilinearColumns {
    /// The model item.
    pub source: BilinearId,
    /// Column of w.
    pub w: usize,
    /// Column of u.
    pub u: usize,
    /// Column of v.
    pub v: usize,
    /// The envelope over the propagated bounds.
    pub envelope: Envelope,
    /// Cell binaries (empty for a single cell).
    pub cell_binaries: Vec<usize>,
}

/// The standard form of a model (see the module documentation).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StandardForm {
    /// Model name.
    pub name: String,
    /// Columns; the first `model_columns` are the model's variables in order.
    pub columns: Vec<Column>,
    /// Rows.
    pub rows: Vec<Row>,
    /// Objective, minimisation form.
    pub objective: QuadObjective,
    /// The model's original sense.
    pub sense: Sense,
    /// SOS1 sets.
    pub sos1: Vec<Sos1Set>,
    /// Bilinear equalities and their envelopes.
    pub bilinears: Vec<BilinearColumns>,
    /// Number of leading columns that are model variables.
    pub model_columns: usize,
    /// Branching priority per column (higher first); empty means none given.
    pub priorities: Vec<i32>,
}

impl StandardForm {
    /// Number of columns.
    pub fn num_cols(&self) -> usize {
        self.columns.len()
    }

    /// Number of rows.
    pub fn num_rows(&self) -> usize {
        self.rows.len()
    }

    /// Number of integer columns.
    pub fn num_integer(&self) -> usize {
        self.columns.iter().filter(|c| c.integer).count()
    }

    /// True when some column is integer.
    pub fn is_mip(&self) -> bool {
        self.columns.iter().any(|c| c.integer)
    }

    /// Minimised objective at a point.
    pub fn objective_value(&self, x: &[f64]) -> f64 {
        self.objective.value(x)
    }

    /// Converts a minimised value (objective or bound) to the model's sense.
    pub fn user_objective(&self, minimised: f64) -> f64 {
        match self.sense {
            Sense::Minimize => minimised,
            Sense::Maximize => -minimised,
        }
    }

    /// The model variables' values from a full column vector.
    pub fn model_values(&self, x: &[f64]) -> Vec<f64> {
        x[..self.model_columns.min(x.len())].to_vec()
    }

    /// The envelopes used for each bilinear equality, in model order.
    pub fn envelopes(&self) -> Vec<Envelope> {
        self.bilinears.iter().map(|b| b.envelope.clone()).collect()
    }

    /// Worst row violation and the row's name.
    pub fn max_row_violation(&self, x: &[f64]) -> (f64, Option<&str>) {
        self.rows.iter().fold((0.0, None), |(m, at), r| {
            let v = r.violation(x);
            if v > m {
                (v, Some(r.name.as_str()))
            } else {
                (m, at)
            }
        })
    }

    /// Worst bound and integrality violation.
    pub fn max_column_violation(&self, x: &[f64]) -> f64 {
        self.columns
            .iter()
            .zip(x)
            .map(|(c, &v)| {
                let b = (c.lb - v).max(v - c.ub).max(0.0);
                if c.integer {
                    b.max((v - v.round()).abs())
                } else {
                    b
                }
            })
            .fold(0.0, f64::max)
    }
}
