//! # mico
//!
//! A Rust modeling layer for mixed-integer convex optimization, and a global planner for
//! contact-trajectory optimization built on it.
//!
//! - [`dsl`]: variables, expressions, indicator and bilinear constraints, lowering, MPS/LP files;
//! - [`constraint!`]: readable syntax for constraints;
//! - [`backends`]: HiGHS (MILP with linearised cost) and an exact MIQP branch-and-bound on Clarabel;
//! - [`contact`]: the quasi-dynamic contact-trajectory model, scenes, verifier and pictures.
//!
//! ```
//! use mico::prelude::*;
//! let mut m = Model::new("demo");
//! let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
//! let z = m.add_var(VarSpec::binary().named("z")).unwrap();
//! m.add(constraint!(z => x <= 1.0)).unwrap();
//! m.minimize((x - 3.0).square() + 2.0 * z).unwrap();
//! assert_eq!(m.indicators().len(), 1);
//! ```
#![warn(missing_docs)]

pub use mico_backends as backends;
pub use mico_contact as contact;
pub use mico_dsl as dsl;
pub use mico_macros::constraint;

/// The items most programs need.
pub mod prelude {
    pub use mico_backends::{solve_model, BackendKind, SolveOptions, SolveReport, Status};
    pub use mico_dsl::{
        lower, sum_of_squares, Bilinear, Disjunction, DisjunctionLowering, Group, Indicator, LinExpr, LinearConstraint,
        LowerOptions, McCormickForm, Model, Partition, QuadExpr, Sense, StandardForm, Var, VarKind, VarSpec,
    };
    pub use mico_macros::constraint;
}
