//! The whole job as a library call: formulate a scene, lower it, solve it with a backend,
//! read the plan back and verify it with exact physics.
//!
//! ```no_run
//! use mico_contact::planner::{plan, PlanOptions};
//! use mico_contact::Scene;
//! let scene = Scene::load("contact/scenes/block_slide_1f.toml")?;
//! let result = plan(&scene, &PlanOptions::default())?;
//! println!("{} {:?}", result.solution.status.as_str(), result.solution.objective);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::formulation::{formulate, ContactModel, FormulationError, FormulationOptions};
use crate::scene::Scene;
use crate::solution::{Solution, Status};
use crate::tighten::{tighten_factors, Tightening};
use crate::verdict::Verdict;
use crate::verify::{verify, Report, Tolerances, VerifyError};
use mico_backends::{BackendError, BackendKind, BnbSettings, SolveOptions, SolveReport};
use mico_dsl::{lower, LowerError, LowerOptions, StandardForm};
use thiserror::Error;

/// Options of [`plan`].
#[derive(Clone, Debug)]
pub struct PlanOptions {
    /// Which backend solves the model (default: [`default_backend`]).
    pub backend: BackendKind,
    /// Solver options (limits, gaps, threads). The default carries the planner's own `bnb`
    /// settings ([`planner_bnb_settings`]): to change one field, start from
    /// `PlanOptions::default().solve`, since `..SolveOptions::default()` brings back the
    /// library's.
    pub solve: SolveOptions,
    /// Formulation options (torque form, cost terms, pieces).
    pub formulation: FormulationOptions,
    /// Lowering options.
    pub lower: LowerOptions,
    /// Verifier tolerances.
    pub tolerances: Tolerances,
}

/// The backend a scene is planned on by default, here and by `mico solve`: `bnb` when it is
/// compiled, else the one compiled backend. On the paper's problem set `bnb` (it solves the true
/// MIQP, not a linearised cost) decides every scene sooner than HiGHS and, with its default
/// threads, the T = 10 scenes sooner than the race (BENCHMARKS.md, "The default backend of a
/// scene" and "Cuts implied by CT3, CT5 and CT7").
pub fn default_backend() -> BackendKind {
    if BackendKind::Bnb.is_compiled() {
        BackendKind::Bnb
    } else {
        BackendKind::compiled().first().copied().unwrap_or(BackendKind::Bnb)
    }
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            backend: default_backend(),
            solve: SolveOptions { bnb: planner_bnb_settings(), ..SolveOptions::default() },
            formulation: FormulationOptions::default(),
            lower: LowerOptions::default(),
            tolerances: Tolerances::default(),
        }
    }
}

/// The `bnb` settings the planner uses by default: the library's (c-MIR cuts included), without
/// strong branching, with node QPs over the whole propagated box and reduced to their open
/// columns and reachable sides.
///
/// A contact model's node relaxation is a conic program of some 500 columns; a strong-branching
/// child stopped at 8 interior-point iterations mostly bounds nothing above its node (111 of
/// 116 children on the 2-finger rotation), and solved to the tolerances it costs more than it
/// saves. With pseudocosts from the nodes alone the problem set's 9 decided scenes took 6.67 s
/// in all against 8.31 s with strong branching stopped adaptively (medians of 5, interleaved;
/// BENCHMARKS.md, "Strong branching on the planner").
///
/// The c-MIR cuts stay on, as in the library. When they were added (2026-12-24) they shrank most of
/// the planner's trees but cost the T = 5 scenes more than they saved (the tool pivot 0.14–0.16 s →
/// 0.41 s), and the planner turned them off. Over the node QPs described below, their cost on the
/// T = 5 scenes is small, and on the T = 10 transverse wall they more than halve the tree (241 →
/// 99 nodes, 2.19–2.23 s → 1.10–1.14 s; the sagittal wall 139 → 135 nodes, 1.44–1.49 s →
/// 1.50–1.59 s), while every T = 5 scene still decides in at most 0.17 s (the 2-finger rotation
/// 0.12 → 0.13–0.17 s, the tool pivot 0.06–0.07 → 0.15 s); `mico bench --backends bnb --repeat 5
/// --mir-cuts on|off`, two interleaved runs each, 2026-12-25 (BENCHMARKS.md, "c-MIR cuts back on in
/// the planner").
///
/// Deep in a contact tree most facet and region binaries are fixed, and with them the forces, lever
/// arms and big-M rows they switch. The propagated box (`BnbSettings::propagated_qp_box`) gives the
/// node QPs the bounds root probing derived for the continuous columns, and the reduction
/// (`BnbSettings::node_reduction`) leaves the fixed columns and the big-M sides they loosen out of
/// the QP: on the T = 10 wall scenes about 40% of the row sides. Together they take the transverse
/// wall from 349 to 241 nodes and the sagittal wall from 170 to 139 (without c-MIR cuts, the
/// default of the time), and 2.31 → 1.65 s and 1.38 → 1.16 s (`mico solve`, medians of 5,
/// interleaved, 2026-12-25; BENCHMARKS.md, "Node QPs over the propagated box, reduced").
pub fn planner_bnb_settings() -> BnbSettings {
    BnbSettings {
        strong_branching_candidates: 0,
        propagated_qp_box: true,
        node_reduction: true,
        ..BnbSettings::default()
    }
}

/// Why planning failed to run (an infeasible scene is a result, not an error).
#[derive(Debug, Error)]
pub enum PlanError {
    /// The scene could not be formulated.
    #[error(transparent)]
    Formulation(#[from] FormulationError),
    /// The model could not be lowered.
    #[error("lowering: {0}")]
    Lowering(#[from] LowerError),
    /// The backend failed.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The model rejected a change (e.g. a refinement).
    #[error("model: {0}")]
    Model(#[from] mico_dsl::ModelError),
    /// The verifier could not run on the plan.
    #[error("verifier: {0}")]
    Verify(#[from] VerifyError),
}

/// A formulated and lowered scene, ready for a backend (or to be written as MPS/LP).
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The model and its handles.
    pub contact: ContactModel,
    /// The standard form; `None` when propagation (or [`tighten_prepared`]) already proved
    /// infeasibility.
    pub form: Option<StandardForm>,
    /// Why propagation (or [`tighten_prepared`]) proved infeasibility, if it did.
    pub presolve_infeasible: Option<String>,
}

/// Formulates and lowers a scene.
pub fn prepare(
    scene: &Scene,
    formulation: &FormulationOptions,
    lower_opts: &LowerOptions,
) -> Result<Prepared, PlanError> {
    let contact = formulate(scene, formulation)?;
    match lower(&contact.model, lower_opts) {
        Ok(l) => Ok(Prepared { contact, form: Some(l.form), presolve_infeasible: None }),
        Err(LowerError::Infeasible { var, lb, ub, rows }) => Ok(Prepared {
            contact,
            form: None,
            presolve_infeasible: Some(format!("bound propagation: `{var}` in [{lb}, {ub}] by {rows:?}")),
        }),
        Err(e) => Err(e.into()),
    }
}

/// Narrows the torque factors' bounds of a prepared scene by OBBT over the finger's facet cases
/// (`passes` rounds of [`crate::tighten::tighten_factors`], on `opts.backend`, each within
/// `opts.solve`'s time limit) and lowers the model again with `opts.lower` (as [`plan`] does), so
/// that every big-M and McCormick range derives from the narrowed bounds. The narrowed model is
/// still a relaxation of the physics: every bound holds at every feasible point of the model. It
/// is usually a tighter one, but not always: the McCormick pieces are laid out again over the
/// narrowed ranges, so the new cells need not lie inside the old ones (measured in BENCHMARKS.md,
/// "Bound tightening before a plain solve").
///
/// Returns `None` (and leaves `prepared` as it is) when `passes` is 0 or propagation already
/// proved the scene infeasible. When tightening or the new lowering proves the scene infeasible,
/// `prepared` carries no form and says why. On an error the model's bounds may already be
/// narrowed while the form is the old one: discard `prepared`.
pub fn tighten_prepared(
    prepared: &mut Prepared,
    opts: &PlanOptions,
    passes: usize,
) -> Result<Option<Tightening>, PlanError> {
    if passes == 0 || prepared.form.is_none() {
        return Ok(None);
    }
    let t = tighten_factors(&mut prepared.contact, opts.backend, &opts.lower, &opts.solve, passes)?;
    if let Some(why) = &t.infeasible {
        prepared.form = None;
        prepared.presolve_infeasible = Some(format!("bound tightening: {why}"));
        return Ok(Some(t));
    }
    match lower(&prepared.contact.model, &opts.lower) {
        Ok(l) => prepared.form = Some(l.form),
        Err(LowerError::Infeasible { var, lb, ub, rows }) => {
            prepared.form = None;
            prepared.presolve_infeasible =
                Some(format!("bound propagation after tightening: `{var}` in [{lb}, {ub}] by {rows:?}"));
        }
        Err(e) => return Err(e.into()),
    }
    Ok(Some(t))
}

/// The outcome of planning a scene.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The plan in the JSON format.
    pub solution: Solution,
    /// The backend's report.
    pub report: SolveReport,
    /// The verifier's report on the plan (when there is one).
    pub verification: Option<Report>,
    /// Model size: (columns, integer columns, rows) of the standard form.
    pub size: (usize, usize, usize),
}

/// Maps a backend status to the plan format's.
pub fn status(s: mico_backends::Status) -> Status {
    match s {
        mico_backends::Status::Optimal => Status::Optimal,
        mico_backends::Status::Infeasible => Status::Infeasible,
        mico_backends::Status::Unbounded => Status::Unbounded,
        mico_backends::Status::TimeLimit => Status::TimeLimit,
        mico_backends::Status::NodeLimit => Status::NodeLimit,
        mico_backends::Status::NumericalError => Status::NumericalError,
        mico_backends::Status::Interrupted => Status::Interrupted,
    }
}

/// Solves a prepared scene.
pub fn solve_prepared(scene: &Scene, prepared: &Prepared, opts: &PlanOptions) -> Result<Plan, PlanError> {
    let Some(form) = &prepared.form else {
        let why = prepared.presolve_infeasible.clone().unwrap_or_default();
        let report = SolveReport::infeasible_by_presolve(opts.backend.name(), why);
        let mut solution = to_solution(scene, &prepared.contact, &report, None);
        solution.verdict = Some(Verdict::ProvenInfeasible.as_str().to_string());
        solution.refinement_rounds = Some(0);
        return Ok(Plan { solution, report, verification: None, size: (0, 0, 0) });
    };
    let mut report = opts.backend.instance()?.solve(form, &opts.solve)?;
    report.attach_check(&prepared.contact.model, form)?;
    let mut solution = to_solution(scene, &prepared.contact, &report, Some(form));
    let verification = if solution.steps.is_empty() { None } else { Some(verify(scene, &solution, &opts.tolerances)?) };
    // The relaxation's bound is also valid for the exact (bilinear) model.
    solution.verdict = Some(Verdict::of(solution.status, verification.as_ref()).as_str().to_string());
    solution.worst_torque_residual = verification.as_ref().map(|v| v.worst_torque_residual());
    solution.refinement_rounds = Some(0);
    solution.exact_bound = solution.bound;
    Ok(Plan { solution, report, verification, size: (form.num_cols(), form.num_integer(), form.num_rows()) })
}

/// The plan format of a backend's report on a formulated scene (`form`: the lowered model the
/// report belongs to, for the envelopes).
pub fn to_solution(
    scene: &Scene,
    contact: &ContactModel,
    report: &SolveReport,
    form: Option<&StandardForm>,
) -> Solution {
    let steps = match (&report.values, form) {
        (Some(v), Some(f)) => crate::formulation::extract::steps(scene, contact, v, &f.envelopes()),
        _ => Vec::new(),
    };
    let finite = |x: Option<f64>| x.filter(|v| v.is_finite());
    Solution {
        status: status(report.status),
        objective: finite(report.objective),
        bound: finite(report.bound),
        gap: finite(report.gap()),
        nodes: Some(report.nodes),
        solve_seconds: report.seconds,
        backend: report.backend.clone(),
        steps,
        verdict: None,
        worst_torque_residual: None,
        refinement_rounds: None,
        exact_bound: None,
    }
}

/// Formulates, lowers, solves and verifies a scene.
pub fn plan(scene: &Scene, opts: &PlanOptions) -> Result<Plan, PlanError> {
    let prepared = prepare(scene, &opts.formulation.for_backend(opts.backend), &opts.lower)?;
    solve_prepared(scene, &prepared, opts)
}
