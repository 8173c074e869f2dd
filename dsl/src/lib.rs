//! # mico-dsl
//!
//! The modeling layer of mico: variables, sparse linear and convex quadratic expressions,
//! linear constraints, **indicator constraints** `z ⇒ aᵀx ≤ b` (lowered to big-M with M derived
//! from variable bounds, never guessed), **bilinear equalities** `w = u·v` (lowered to piecewise
//! McCormick envelopes), exactly-one / at-most-one groups, **disjunctions** (exactly one of
//! several polyhedra holds, lowered to big-M or to the convex hull), and the lowering passes that
//! turn a [`Model`] into a solver-neutral [`StandardForm`]. Models are written as MPS or LP files for any
//! external solver, and MPS files read back in.
//!
//! ```
//! use mico_dsl::{lower, Bilinear, Indicator, LinearConstraint, LowerOptions, Model, VarSpec};
//! let mut m = Model::new("quickstart");
//! let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
//! let y = m.add_var(VarSpec::continuous(-1.0, 1.0).named("y")).unwrap();
//! let w = m.add_var(VarSpec::free().named("w")).unwrap();
//! let z = m.add_var(VarSpec::binary().named("z")).unwrap();
//! m.add(Indicator::new(z, true, LinearConstraint::leq(x + y, 1.0))).unwrap();
//! m.add(Bilinear::new(w, x, y).pieces(2)).unwrap();
//! m.minimize((x - 2.0).square() + w - z).unwrap();
//! let lowered = lower(&m, &LowerOptions::default()).unwrap();
//! // two McCormick cells add two binaries
//! assert_eq!(lowered.form.num_integer(), 3);
//! ```
#![warn(missing_docs)]

extern crate self as mico_dsl;

pub mod bilinear;
pub mod check;
pub mod constraint;
pub mod convexity;
pub mod disjunction;
pub mod error;
pub mod expr;
pub mod group;
pub mod indicator;
pub mod io;
pub mod lower;
pub mod macro_support;
pub mod model;
pub mod standard_form;
pub mod var;

pub use bilinear::{Bilinear, Envelope, McCormickForm, Partition};
pub use check::{CheckReport, Violation};
pub use constraint::{Comparison, LinearConstraint};
pub use disjunction::{Arm, Disjunction, DisjunctionLowering};
pub use error::ModelError;
pub use expr::{sum_of_squares, LinExpr, QuadExpr, Square};
pub use group::{Group, GroupKind};
pub use indicator::{BigMOverride, Indicator};
pub use lower::{lower, LowerError, LowerOptions, Lowered};
pub use model::{AddToModel, BilinearId, ConstraintId, DisjunctionId, GroupId, IndicatorId, Model, Objective, Sense};
pub use standard_form::StandardForm;
pub use var::{Var, VarData, VarKind, VarSpec};
