//! The integration tests of `mico-backends`, one module per concern, built as one test binary:
//! every binary links the solvers, so one binary builds and links once, and its tests share
//! both cores instead of running binary after binary. Run one concern with
//! `cargo test --workspace --test backends_tests <module>::`.

mod agreement;
mod bnb_bounds;
mod bnb_bruteforce;
mod bnb_common;
mod bnb_instances;
mod bnb_level_dive;
mod bnb_options;
mod bnb_perspective;
mod disjunction_bounds;
mod exchange;
mod highs_instances;
mod highs_miqp;
mod highs_status;
mod on_off_instances;
mod perspective;
mod race;
mod tighten;
mod xorshift;
