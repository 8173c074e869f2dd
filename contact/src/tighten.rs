//! Physics-derived bounds of the torque's bilinear factors, by optimisation-based bound
//! tightening (OBBT) over the finger's facet cases.
//!
//! The scene gives each factor a geometric range (the lever `σ ∈ [0, 1]`, the force factor
//! `L ∈ [0, max|e|·α_max]` in the body form); the physics is much tighter. In the transverse
//! push, for instance, the table forces of sliding vertices are fixed, so CT1 fixes the finger's
//! force, and with it `L ≈ 3·10⁻³` against a geometric bound of `0.14`. A McCormick envelope
//! over the wide range lets the relaxation trade lever for force almost freely (its gap is
//! `Δσ·ΔL/4` per cell); over the tight range it is nearly exact.
//!
//! For each finger and step the range of every factor is computed over the model's continuous
//! relaxation (CT1–CT9 as rows, all integers relaxed) once per facet case — the finger on
//! facet f (`T_f = 1`, the others 0) — and for the case "no contact" (all `T_f = 0`), and the
//! union of those ranges becomes the factor's bounds (see [`mico_backends::tighten`]). Cases
//! make the bounds tight where plain OBBT is not: with the facet binaries relaxed, a force
//! spread over two opposite facets cancels out and could be of any size. The bounds are then
//! written into the model, so lowering derives every big-M and McCormick range from them.

use crate::formulation::{ContactModel, TorqueVars};
use crate::planner::PlanError;
use mico_backends::{BackendKind, Range, RangeQuery, SolveOptions};
use mico_dsl::{lower, LowerError, LowerOptions, Var};

/// One tightened factor.
#[derive(Clone, Debug, PartialEq)]
pub struct FactorBound {
    /// The variable's name.
    pub name: String,
    /// Bounds before.
    pub before: (f64, f64),
    /// Bounds after.
    pub after: (f64, f64),
}

/// The outcome of [`tighten_factors`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tightening {
    /// Every factor queried, with its bounds before and after.
    pub factors: Vec<FactorBound>,
    /// Set when tightening proved the model infeasible (every case of some factor is
    /// infeasible, or propagation failed on the tightened bounds); names the factor.
    pub infeasible: Option<String>,
    /// LPs solved.
    pub lps: usize,
    /// Wall time (s).
    pub seconds: f64,
}

/// Fixings `(column, value)` of one case.
type Case = Vec<(usize, f64)>;

/// The factors of every torque product, with the finger's facet binaries at that step.
fn factor_queries(contact: &ContactModel) -> Vec<(Var, Vec<Case>)> {
    let mut out = Vec::new();
    for fingers in &contact.handles.fingers {
        for fv in fingers {
            let binaries: Vec<usize> = fv.facets.iter().map(|f| f.contact.index()).collect();
            let mut cases: Vec<Case> = (0..binaries.len())
                .map(|k| binaries.iter().enumerate().map(|(i, &j)| (j, if i == k { 1.0 } else { 0.0 })).collect())
                .collect();
            // At most one facet per finger: "no contact" is a case too.
            cases.push(binaries.iter().map(|&j| (j, 0.0)).collect());
            let factors: Vec<Var> = match &fv.torque {
                TorqueVars::None => Vec::new(),
                TorqueVars::Body { sigma, lever_force, .. } => vec![*sigma, *lever_force],
                TorqueVars::Paper { rx, ry, .. } => vec![*rx, *ry, fv.fx, fv.fy],
            };
            for v in factors {
                out.push((v, cases.clone()));
            }
        }
    }
    out
}

/// Tightens the bounds of the torque factors of `contact` in place (`passes` rounds, each
/// re-lowering the model so that the next round sees the tighter big-M and envelopes), using
/// `backend` for the LPs. Stops early when a pass shrinks no range by more than 1%.
pub fn tighten_factors(
    contact: &mut ContactModel,
    backend: BackendKind,
    lower_opts: &LowerOptions,
    solve: &SolveOptions,
    passes: usize,
) -> Result<Tightening, PlanError> {
    let start = std::time::Instant::now();
    let queries = factor_queries(contact);
    let mut result = Tightening {
        factors: queries
            .iter()
            .map(|&(v, _)| {
                let d = contact.model.var(v);
                FactorBound { name: d.name.clone(), before: (d.lb, d.ub), after: (d.lb, d.ub) }
            })
            .collect(),
        ..Tightening::default()
    };
    let instance = backend.instance()?;
    let mut opts = solve.clone();
    opts.verbose = false;
    for _ in 0..passes {
        let form = match lower(&contact.model, lower_opts) {
            Ok(l) => l.form,
            Err(LowerError::Infeasible { var, lb, ub, .. }) => {
                result.infeasible = Some(format!("propagation on the tightened bounds: `{var}` in [{lb}, {ub}]"));
                break;
            }
            Err(e) => return Err(e.into()),
        };
        let rq: Vec<RangeQuery> =
            queries.iter().map(|(v, cases)| RangeQuery { column: v.index(), cases: cases.clone() }).collect();
        let (ranges, stats) = instance.relaxation_ranges(&form, &rq, &opts)?;
        result.lps += stats.lps;
        let mut shrunk = false;
        for ((v, _), (range, factor)) in queries.iter().zip(ranges.iter().zip(&mut result.factors)) {
            match *range {
                Range::Bounds { lo, hi } => {
                    let d = contact.model.var(*v);
                    let (old_lo, old_hi) = (d.lb, d.ub);
                    if (hi - lo) < 0.99 * (old_hi - old_lo) {
                        shrunk = true;
                    }
                    contact.model.set_bounds(*v, lo, hi)?;
                    factor.after = (lo, hi);
                }
                Range::Empty => {
                    result.infeasible = Some(format!("no facet case of `{}` has a feasible relaxation", factor.name));
                }
                Range::Unknown => {}
            }
        }
        if result.infeasible.is_some() || !shrunk {
            break;
        }
    }
    result.seconds = start.elapsed().as_secs_f64();
    Ok(result)
}
