//! The integration tests of `mico-contact`, one module per concern, built as one test binary:
//! every binary links the solvers, so one binary builds and links once, and its tests share
//! both cores instead of running binary after binary. Run one concern with
//! `cargo test --workspace --test contact_tests <module>::`.

mod common;
mod cost_terms;
mod disjunctions;
mod exact_infeasible;
mod exact_mode;
mod exact_plans;
mod force_hull;
mod formulation_lowers;
mod implied_cuts;
mod level_dive;
mod node_qps;
mod plan_problem_set;
mod priorities;
mod properties;
mod race;
mod reach;
mod reduced_costs;
mod relaxation;
mod render;
mod scenes;
mod schema;
mod start;
mod symmetry;
mod torque_hull;
mod verify;
