//! # mico-contact
//!
//! The physics side of mico's contact-trajectory planner, after Aceituno-Cabezas & Rodriguez,
//! "A Global Quasi-Dynamic Model for Contact-Trajectory Optimization" (RSS 2020):
//!
//! - [`scene`]: scenes read from TOML (object polygon, environment facets, sagittal or
//!   transverse plane, the given object trajectory, fingers, model parameters, cost weights,
//!   free-space regions), validated with errors that name the field;
//! - [`kinematics`]: what the trajectory fixes — object accelerations by backward second
//!   differences, vertex motion, and the environment contact schedule with each contact's
//!   sticking or sliding mode;
//! - [`solution`]: the plan format a planner fills and `mico verify` reads back (JSON Schema in
//!   `contact/schema/solution.schema.json`);
//! - [`verify`](mod@verify): an independent check of a plan against exact physics;
//! - [`render`]: SVG storyboards and animations of a plan;
//! - [`geometry`], [`friction`]: the planar geometry and friction they share;
//! - [`reach`]: where a finger can be at each step, and which part of each facet it can touch,
//!   from the workspace and the free-space regions.
//!
//! The formulation CT1–CT9 (module `formulation`) is written separately on top of these.

#![warn(missing_docs)]

pub mod exact;
pub mod formulation;
pub mod friction;
pub mod geometry;
pub mod kinematics;
pub mod planner;
pub mod reach;
pub mod render;
pub mod scene;
pub mod solution;
pub mod tighten;
pub mod verdict;
pub mod verify;

pub use geometry::{Pose, Vec2};
pub use scene::{Scene, SceneError};
pub use solution::{Solution, Status};
pub use verify::{verify, Report, Tolerances};
