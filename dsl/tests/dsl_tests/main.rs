//! The integration tests of `mico-dsl`, one module per concern, built as one test binary:
//! every binary links the solvers, so one binary builds and links once, and its tests share
//! both cores instead of running binary after binary. Run one concern with
//! `cargo test --workspace --test dsl_tests <module>::`.

mod common;
mod io_errors;
mod io_lp;
mod io_read;
mod io_roundtrip;
mod io_support;
mod lower_big_m;
mod lower_check;
mod lower_disjunction;
mod lower_expected;
mod lower_mccormick;
mod lower_objective;
mod lower_propagate;
mod on_off_squares;
mod refine;
