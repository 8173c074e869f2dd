//! The solution format: what a planner returns and what `mico verify` reads back from JSON.
//!
//! The JSON Schema (draft 2020-12) is `contact/schema/solution.schema.json`.
//!
//! # Conventions
//! - Indices (steps, fingers, facets, regions, vertices) are 0-based.
//! - Positions and forces are in the world frame: `[x, y]` in m, `[fx, fy]` in N; poses are
//!   `[x, y, θ]` (m, m, rad) of the object's body frame (origin at the centre of mass).
//! - JSON has no infinity: a number that is unknown or infinite is written `null`. `objective`
//!   is `null` when there is no plan; `bound` is `null` when no finite bound is known (−∞ while
//!   searching; +∞ by convention when the status is `infeasible`); `gap` is `null` when it is
//!   undefined or infinite; `nodes` is `null` when the backend does not count nodes.
//! - `facet` of a finger is `null` when it touches no facet; `facet` of an environment force is
//!   `null` for the transverse table under the vertex.
//! - A plan's finger forces act on the object; an environment force is the force the
//!   environment exerts on the object at that vertex.

use std::path::Path;

use serde::{Deserialize, Serialize};

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Solved to optimality (within the requested gap).
    Optimal,
    /// Proven infeasible.
    Infeasible,
    /// Stopped by the time limit.
    TimeLimit,
    /// Stopped by the node limit.
    NodeLimit,
    /// The objective is unbounded below.
    Unbounded,
    /// The backend failed numerically.
    NumericalError,
    /// Stopped by the caller's interrupt (`SolveOptions::interrupt`).
    Interrupted,
}

impl Status {
    /// The JSON spelling (`optimal`, `infeasible`, `time_limit`, `node_limit`, `unbounded`,
    /// `numerical_error`, `interrupted`).
    pub fn as_str(&self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::Infeasible => "infeasible",
            Status::TimeLimit => "time_limit",
            Status::NodeLimit => "node_limit",
            Status::Unbounded => "unbounded",
            Status::NumericalError => "numerical_error",
            Status::Interrupted => "interrupted",
        }
    }

    /// Whether the solve decided the problem (`optimal` or `infeasible`).
    pub fn decided(&self) -> bool {
        matches!(self, Status::Optimal | Status::Infeasible)
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A finger at one step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FingerSolution {
    /// Position `[x, y]` (m, world).
    pub position: [f64; 2],
    /// Force `[fx, fy]` on the object (N, world).
    pub force: [f64; 2],
    /// Object facet the finger is assigned to, `null` for none.
    #[serde(deserialize_with = "present")]
    pub facet: Option<usize>,
    /// Free-space region the finger is assigned to, `null` for none.
    #[serde(deserialize_with = "present")]
    pub region: Option<usize>,
    /// The model's torque `τ` (N·m) standing for `(p − q) × λ` in CT2.
    pub torque_surrogate: f64,
    /// How far (N·m) the McCormick envelope lets `τ` be from the exact cross product at this
    /// point (0 for an exact model).
    pub envelope_error_bound: f64,
}

/// The environment's force at one object vertex and one step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentForceSolution {
    /// Object vertex index.
    pub vertex: usize,
    /// Environment facet index, `null` for the transverse table.
    #[serde(deserialize_with = "present")]
    pub facet: Option<usize>,
    /// Force `[fx, fy]` on the object (N, world).
    pub force: [f64; 2],
}

/// One step of a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepSolution {
    /// Object pose `[x, y, θ]` (the scene's pose at this step).
    pub pose: [f64; 3],
    /// One entry per finger, in finger order.
    pub fingers: Vec<FingerSolution>,
    /// Environment forces; a contact not listed has zero force.
    pub environment: Vec<EnvironmentForceSolution>,
}

/// The result of planning a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solution {
    /// How the solve ended.
    pub status: Status,
    /// True objective of the plan (the MIQP cost `J` evaluated at it), `null` without a plan.
    #[serde(with = "finite_or_null")]
    pub objective: Option<f64>,
    /// Best proven lower bound on the optimum, `null` when not finite.
    #[serde(with = "finite_or_null")]
    pub bound: Option<f64>,
    /// Relative gap between objective and bound, `null` when undefined.
    #[serde(with = "finite_or_null")]
    pub gap: Option<f64>,
    /// Branch-and-bound nodes explored, `null` when unknown.
    #[serde(deserialize_with = "present")]
    pub nodes: Option<u64>,
    /// Wall-clock solve time (s).
    pub solve_seconds: f64,
    /// Backend name, e.g. `highs` or `bnb`.
    pub backend: String,
    /// The plan, one entry per step (empty without a plan).
    pub steps: Vec<StepSolution>,
    /// The verdict on the physical problem (`verified`, `proven_infeasible`, `relaxed`,
    /// `undecided`; see [`crate::verdict::Verdict`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verdict: Option<String>,
    /// Worst exact torque residual of the plan (N·m).
    #[serde(default, skip_serializing_if = "Option::is_none", with = "finite_or_null")]
    pub worst_torque_residual: Option<f64>,
    /// Envelope-refinement rounds of exact mode (0 for a plain solve).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refinement_rounds: Option<u32>,
    /// A lower bound valid for the exact (bilinear) problem.
    #[serde(default, skip_serializing_if = "Option::is_none", with = "finite_or_null")]
    pub exact_bound: Option<f64>,
}

/// Why a solution could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum SolutionError {
    /// The file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The JSON does not match the format.
    #[error("{}invalid solution JSON: {message}", prefix(path))]
    Json {
        /// The file, if any.
        path: Option<std::path::PathBuf>,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A number that must be finite is not (JSON cannot hold it).
    #[error("solution field `{field}` is {value}: expected a finite number")]
    NonFinite {
        /// Dotted path of the field.
        field: String,
        /// The value.
        value: f64,
    },
}

fn prefix(path: &Option<std::path::PathBuf>) -> String {
    path.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default()
}

impl Solution {
    /// A solution without a plan (e.g. `infeasible`, or a limit reached with no incumbent).
    pub fn without_plan(status: Status, backend: impl Into<String>) -> Solution {
        Solution {
            status,
            objective: None,
            bound: None,
            gap: None,
            nodes: None,
            solve_seconds: 0.0,
            backend: backend.into(),
            steps: Vec::new(),
            verdict: None,
            worst_torque_residual: None,
            refinement_rounds: None,
            exact_bound: None,
        }
    }

    /// Whether the solution carries a plan.
    pub fn has_plan(&self) -> bool {
        !self.steps.is_empty()
    }

    /// Checks that every number that must be finite is.
    pub fn check_finite(&self) -> Result<(), SolutionError> {
        let chk = |field: String, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(SolutionError::NonFinite { field, value: v })
            }
        };
        chk("solve_seconds".into(), self.solve_seconds)?;
        for (t, s) in self.steps.iter().enumerate() {
            for (i, v) in s.pose.iter().enumerate() {
                chk(format!("steps[{t}].pose[{i}]"), *v)?;
            }
            for (c, f) in s.fingers.iter().enumerate() {
                for i in 0..2 {
                    chk(format!("steps[{t}].fingers[{c}].position[{i}]"), f.position[i])?;
                    chk(format!("steps[{t}].fingers[{c}].force[{i}]"), f.force[i])?;
                }
                chk(format!("steps[{t}].fingers[{c}].torque_surrogate"), f.torque_surrogate)?;
                chk(format!("steps[{t}].fingers[{c}].envelope_error_bound"), f.envelope_error_bound)?;
            }
            for (k, e) in s.environment.iter().enumerate() {
                for i in 0..2 {
                    chk(format!("steps[{t}].environment[{k}].force[{i}]"), e.force[i])?;
                }
            }
        }
        Ok(())
    }

    /// Pretty JSON text (fails on a non-finite number that JSON cannot hold).
    pub fn to_json_pretty(&self) -> Result<String, SolutionError> {
        self.check_finite()?;
        serde_json::to_string_pretty(self).map_err(|e| SolutionError::Json { path: None, message: e.to_string() })
    }

    /// Parses JSON text.
    pub fn from_json_str(s: &str) -> Result<Solution, SolutionError> {
        serde_json::from_str(s).map_err(|e| SolutionError::Json { path: None, message: e.to_string() })
    }

    /// Reads a JSON file.
    pub fn load(path: impl AsRef<Path>) -> Result<Solution, SolutionError> {
        let path = path.as_ref();
        let text =
            std::fs::read_to_string(path).map_err(|source| SolutionError::Io { path: path.to_path_buf(), source })?;
        serde_json::from_str(&text)
            .map_err(|e| SolutionError::Json { path: Some(path.to_path_buf()), message: e.to_string() })
    }

    /// Writes a pretty JSON file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), SolutionError> {
        let path = path.as_ref();
        let text = self.to_json_pretty()?;
        std::fs::write(path, text + "\n").map_err(|source| SolutionError::Io { path: path.to_path_buf(), source })
    }
}

/// Deserialises an `Option` that must be present in the JSON (as a value or `null`): with a
/// `deserialize_with`, serde reports a missing field instead of defaulting it to `None`.
fn present<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    Option::<T>::deserialize(d)
}

/// Serde helpers writing a non-finite or absent `f64` as JSON `null`.
mod finite_or_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(x) if x.is_finite() => s.serialize_some(x),
            _ => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        Option::<f64>::deserialize(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn infinite_bound_is_null_and_reads_back_as_none() {
        let mut s = Solution::without_plan(Status::TimeLimit, "bnb");
        s.bound = Some(f64::NEG_INFINITY);
        let j = s.to_json_pretty().unwrap();
        assert!(j.contains("\"bound\": null"), "{j}");
        assert!(j.contains("\"status\": \"time_limit\""), "{j}");
        let back = Solution::from_json_str(&j).unwrap();
        assert_eq!(back.bound, None);
        assert_eq!(back.status, Status::TimeLimit);
    }

    #[test]
    fn unknown_field_rejected() {
        let j = r#"{"status":"optimal","objective":1.0,"bound":1.0,"gap":0.0,"nodes":3,
            "solve_seconds":0.1,"backend":"x","steps":[],"extra":1}"#;
        let e = Solution::from_json_str(j).unwrap_err().to_string();
        assert!(e.contains("extra"), "{e}");
    }

    #[test]
    fn reserved_fields_default() {
        let j = r#"{"status":"infeasible","objective":null,"bound":null,"gap":null,"nodes":null,
            "solve_seconds":0.1,"backend":"x","steps":[]}"#;
        let s = Solution::from_json_str(j).unwrap();
        assert_eq!(s.verdict, None);
        assert_eq!(s.refinement_rounds, None);
        let j2 = r#"{"status":"optimal","objective":1.5,"bound":1.0,"gap":0.5,"nodes":7,
            "solve_seconds":0.1,"backend":"x","steps":[],"verdict":"feasible",
            "worst_torque_residual":0.001,"refinement_rounds":2,"exact_bound":1.2}"#;
        let s2 = Solution::from_json_str(j2).unwrap();
        assert_eq!(s2.refinement_rounds, Some(2));
        assert_eq!(s2.exact_bound, Some(1.2));
    }

    #[test]
    fn nan_position_is_an_error() {
        let mut s = Solution::without_plan(Status::Optimal, "x");
        s.steps.push(StepSolution {
            pose: [0.0; 3],
            fingers: vec![FingerSolution {
                position: [f64::NAN, 0.0],
                force: [0.0; 2],
                facet: None,
                region: None,
                torque_surrogate: 0.0,
                envelope_error_bound: 0.0,
            }],
            environment: vec![],
        });
        let e = s.to_json_pretty().unwrap_err().to_string();
        assert!(e.contains("steps[0].fingers[0].position[0]"), "{e}");
    }
}
