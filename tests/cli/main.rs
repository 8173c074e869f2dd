//! The `mico` program's tests, built as one test binary (see `contact/tests/contact_tests`).
//! Run one concern with `cargo test --workspace --test cli <module>::`.

mod commands;
mod disjunctions;
