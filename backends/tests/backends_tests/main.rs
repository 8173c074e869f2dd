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

/// [`mico_backends::SolveOptions::default`] at a relative gap of 1e-6: these tests compare
/// optima to 1e-6 with enumeration, known optima or another backend, and the default gap
/// ([`mico_backends::DEFAULT_REL_GAP`], 1e-4) lets a correct solve stop up to 1e-4 above the
/// optimum, so they ask for the proof they check.
fn solve_options() -> mico_backends::SolveOptions {
    mico_backends::SolveOptions { rel_gap: 1e-6, ..mico_backends::SolveOptions::default() }
}
