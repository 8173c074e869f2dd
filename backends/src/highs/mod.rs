//! The HiGHS backend (feature `highs`): HiGHS as an LP / MILP / QP solver, with a convex
//! quadratic cost in a MIP replaced by an outer approximation.
//!
//! | standard form | what HiGHS solves | bound reported |
//! | --- | --- | --- |
//! | linear objective (LP or MILP) | the model itself | LP optimum / MIP dual bound |
//! | quadratic objective, no integer column, [`HighsSettings::native_qp`] | HiGHS's QP solver, capped at 10 iterations per row and column; the outer approximation below if it stops without an optimum | QP optimum |
//! | quadratic objective otherwise | a MILP (or LP) with tangent cuts, refined (module `oa`) | best MILP dual bound over the rounds |
//!
//! The model is built through good_lp (module `milp`); HiGHS is then driven through its C API
//! (module `driver`): options on the model itself (good_lp applies options only in its own `solve`),
//! row changes, MIP starts, and the info values good_lp does not read (MIP dual bound, node
//! count, iteration counts). Statuses are mapped one by one (module `status`): "unbounded or
//! infeasible" is resolved by solving the feasibility problem, never guessed.
//!
//! **Not passed to HiGHS:** branching priorities ([`mico_dsl::StandardForm::priorities`]) and
//! SOS1 sets ([`mico_dsl::StandardForm::sos1`]). HiGHS 1.16 has neither (its C API's only
//! "priorities" are for IIS computation and lexicographic objectives), so this backend ignores
//! them: the group rows (`Σ z ≤ 1` / `= 1`) are ordinary rows it solves as such, and its own
//! branching decides the order. Only the `bnb` backend honours priorities and SOS1 branching.
//!
//! ```
//! use mico_backends::{solve_model, BackendKind, SolveOptions, Status};
//! use mico_dsl::{LinearConstraint, LowerOptions, Model, VarSpec};
//! // z = 0 caps x at 0.02 (cost (0.02 − 0.06)² = 0.0016); z = 1 frees it for a price of 0.001.
//! let mut m = Model::new("doc");
//! let x = m.add_var(VarSpec::continuous(-1.0, 1.0).named("x")).unwrap();
//! let z = m.add_var(VarSpec::binary().named("z")).unwrap();
//! m.add(LinearConstraint::leq(x - 0.98 * z, 0.02)).unwrap();
//! m.minimize((x - 0.06).square() + 0.001 * z).unwrap();
//! // a proof to 1e-6 rather than the default gap of 1e-4
//! let opts = SolveOptions { rel_gap: 1e-6, ..SolveOptions::default() };
//! let r = solve_model(&m, BackendKind::Highs, &LowerOptions::default(), &opts).unwrap();
//! assert_eq!(r.status, Status::Optimal);
//! assert!((r.objective.unwrap() - 0.001).abs() < 1e-9); // the true cost, z = 1, x = 0.06
//! let (bound, surrogate) = (r.bound.unwrap(), r.surrogate_objective.unwrap());
//! assert!(bound <= 0.001 + 1e-12 && surrogate <= r.objective.unwrap() + 1e-12);
//! assert!(r.gap().unwrap() <= 1e-6);
//! ```
//!
//! [`HighsSettings::native_qp`]: crate::HighsSettings::native_qp

pub(crate) mod callback;
pub(crate) mod driver;
pub(crate) mod milp;
pub(crate) mod oa;
pub(crate) mod ranges;
pub(crate) mod status;
pub(crate) mod tangent_cuts;

use crate::exchange::IncumbentExchange;
use crate::{Backend, BackendError, Progress, SolveOptions, SolveReport, Status};
use callback::ProgressHook;
use driver::Highs;
use mico_dsl::StandardForm;
use milp::{build, Built, ObjectiveSpec};
use status::Outcome;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The backend's run-time name.
const NAME: &str = "highs";

/// The HiGHS backend (see the module documentation).
#[derive(Clone, Copy, Debug, Default)]
pub struct HighsBackend;

impl Backend for HighsBackend {
    fn name(&self) -> &'static str {
        NAME
    }

    fn solve(&self, form: &StandardForm, opts: &SolveOptions) -> Result<SolveReport, BackendError> {
        validate_form(form)?;
        let mut session = Session::new(form, opts)?;
        let mut report = if let Some(why) = trivially_infeasible(form) {
            SolveReport::infeasible_by_presolve(NAME, why)
        } else if form.num_cols() == 0 {
            empty_model(form)
        } else if !form.objective.is_quadratic() {
            solve_direct(&mut session, false)?
        } else if !form.is_mip() && opts.highs.native_qp {
            solve_continuous_qp(&mut session)?
        } else {
            oa::solve(&mut session)?
        };
        report.nodes = session.nodes;
        report.iterations = session.iterations;
        report.seconds = session.elapsed();
        if report.status == Status::TimeLimit && opts.interrupted() {
            report.status = Status::Interrupted;
        }
        let mut notes = std::mem::take(&mut session.notes);
        notes.append(&mut report.notes);
        report.notes = notes;
        Ok(report)
    }

    fn relaxation_ranges(
        &self,
        form: &StandardForm,
        queries: &[crate::RangeQuery],
        opts: &SolveOptions,
    ) -> Result<(Vec<crate::Range>, crate::TightenStats), BackendError> {
        validate_form(form)?;
        ranges::relaxation_ranges(form, queries, opts)
    }
}

/// Checks the indices and numbers of a form against its columns (a malformed form is an error,
/// never a panic).
fn validate_form(form: &StandardForm) -> Result<(), BackendError> {
    let n = form.num_cols();
    let bad = |detail: String| Err(BackendError::Unsupported { backend: NAME, detail });
    for r in &form.rows {
        if let Some(&(j, a)) = r.coeffs.iter().find(|&&(j, a)| j >= n || !a.is_finite()) {
            return bad(format!("row `{}` has coefficient {a} on column {j} (of {n})", r.name));
        }
        if r.lb.is_nan() || r.ub.is_nan() {
            return bad(format!("row `{}` has a NaN bound", r.name));
        }
    }
    for c in &form.columns {
        if c.lb.is_nan() || c.ub.is_nan() {
            return bad(format!("column `{}` has a NaN bound", c.name));
        }
    }
    let obj = &form.objective;
    if obj.linear.len() > n || obj.squares.linear.len() > n {
        return bad(format!("the objective has {} linear coefficients for {n} columns", obj.linear.len()));
    }
    if !obj.constant.is_finite() || obj.linear.iter().chain(&obj.squares.linear).any(|c| !c.is_finite()) {
        return bad("the objective has a non-finite coefficient".into());
    }
    if let Some(&(i, j, h)) = obj.hessian.iter().find(|&&(i, j, h)| i >= n || j >= n || !h.is_finite()) {
        return bad(format!("Hessian entry ({i}, {j}, {h}) is out of range or not finite"));
    }
    for (k, sq) in obj.squares.terms.iter().enumerate() {
        let out = sq.coeffs.iter().any(|&(j, c)| j >= n || !c.is_finite());
        if out || !(sq.weight > 0.0 && sq.weight.is_finite()) || !sq.offset.is_finite() {
            return bad(format!("square {k} of the objective is malformed"));
        }
    }
    Ok(())
}

/// Rows or columns whose bounds cross (HiGHS would reject the model rather than call it
/// infeasible).
fn trivially_infeasible(form: &StandardForm) -> Option<String> {
    for c in &form.columns {
        if c.lb > c.ub || c.lb == f64::INFINITY || c.ub == f64::NEG_INFINITY {
            return Some(format!("column `{}` has bounds [{}, {}]", c.name, c.lb, c.ub));
        }
    }
    for r in &form.rows {
        if r.lb > r.ub || r.lb == f64::INFINITY || r.ub == f64::NEG_INFINITY {
            return Some(format!("row `{}` has bounds [{}, {}]", r.name, r.lb, r.ub));
        }
    }
    None
}

/// A form without columns: its rows are constants (HiGHS calls such a model empty).
fn empty_model(form: &StandardForm) -> SolveReport {
    match form.rows.iter().find(|r| r.lb > 1e-9 || r.ub < -1e-9) {
        Some(r) => SolveReport::infeasible_by_presolve(
            NAME,
            format!("row `{}` has no columns and bounds [{}, {}]", r.name, r.lb, r.ub),
        ),
        None => {
            let mut r = SolveReport::empty(NAME, Status::Optimal);
            r.set_point(form, Vec::new());
            r.bound = r.objective;
            r
        }
    }
}

/// State shared by every HiGHS run of one solve: the clock, the limits left, counters, notes.
pub(crate) struct Session<'a> {
    /// The form being solved.
    pub form: &'a StandardForm,
    /// The options.
    pub opts: &'a SolveOptions,
    started: Instant,
    /// Nodes over all runs.
    pub nodes: u64,
    /// Iterations over all runs.
    pub iterations: u64,
    /// Notes for the report.
    pub notes: Vec<String>,
    /// HiGHS's primal and MIP feasibility tolerance for the next runs: the option's value,
    /// tightened by [`Session::tighten_tolerance`] when HiGHS's LP tolerances keep its dual
    /// bound from closing the gap.
    pub feas_tol: f64,
    /// Incumbents shared with other solves of this form ([`SolveOptions::exchange`], when it
    /// serves this form).
    pub exchange: Option<Arc<IncumbentExchange>>,
}

/// What one HiGHS run produced.
#[derive(Debug)]
pub(crate) struct RunResult {
    /// The mapped status.
    pub outcome: Outcome,
    /// HiGHS's own name of the status.
    pub status_name: &'static str,
    /// The standard form's columns of that point, cleaned (see [`clean_point`]).
    pub x: Option<Vec<f64>>,
    /// HiGHS's objective (offset included) at that point.
    pub objective: Option<f64>,
    /// A valid lower bound on this model: the MIP dual bound, or the optimum of an LP / QP.
    pub bound: Option<f64>,
    /// Improving MIP solutions HiGHS found on the way (form columns, cleaned; newest last),
    /// when [`RunContext::collect`] asked for them.
    pub pool: Vec<Vec<f64>>,
}

/// How a run reports back while HiGHS works.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct RunContext {
    /// Improving MIP solutions to keep (0: none).
    pub collect: usize,
    /// True when HiGHS's objective is a surrogate (its incumbent is not reported as progress).
    pub surrogate: bool,
    /// The incumbent to report as progress (minimisation form).
    pub incumbent: Option<f64>,
    /// A bound from earlier runs (minimisation form).
    pub bound_floor: Option<f64>,
}

impl<'a> Session<'a> {
    fn new(form: &'a StandardForm, opts: &'a SolveOptions) -> Result<Self, BackendError> {
        opts.validate()?;
        let h = &opts.highs;
        if !(h.smallest_cut_scale > 0.0 && h.smallest_cut_scale < 1.0) {
            return Err(BackendError::InvalidOption {
                option: "highs.smallest_cut_scale",
                value: h.smallest_cut_scale.to_string(),
                expected: "a number in (0, 1)",
            });
        }
        if let Some(start) = &opts.start {
            if start.len() != form.model_columns {
                return Err(BackendError::InvalidOption {
                    option: "start",
                    value: format!("{} values", start.len()),
                    expected: "one value per model variable",
                });
            }
            if start.iter().any(|v| !v.is_finite()) {
                return Err(BackendError::InvalidOption {
                    option: "start",
                    value: "a non-finite value".into(),
                    expected: "finite values",
                });
            }
        }
        Ok(Session {
            form,
            opts,
            started: Instant::now(),
            nodes: 0,
            iterations: 0,
            notes: Vec::new(),
            feas_tol: opts.feasibility_tol,
            exchange: opts.exchange_for(form),
        })
    }

    /// Seconds since the solve started.
    pub fn elapsed(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Seconds left of the time limit (`None` without a limit; may be ≤ 0). None are left once
    /// the caller's interrupt was raised: every loop then stops as at its time limit.
    pub fn time_left(&self) -> Option<f64> {
        if self.opts.interrupted() {
            return Some(0.0);
        }
        self.opts.time_limit.map(|t| t.as_secs_f64() - self.elapsed())
    }

    /// True when the time limit has passed.
    pub fn time_up(&self) -> bool {
        self.time_left().is_some_and(|t| t <= 0.0)
    }

    /// Nodes left of the node limit (`None` without a limit).
    pub fn nodes_left(&self) -> Option<u64> {
        self.opts.node_limit.map(|l| l.saturating_sub(self.nodes))
    }

    /// Sets the options of one run on a built model: output, threads, tolerances, the time
    /// left, and for a MIP the gaps (the absolute one in HiGHS's scaled units) and the nodes
    /// left.
    pub fn configure(&self, built: &mut Built, rel_gap: f64, abs_gap: f64) -> Result<(), BackendError> {
        let o = self.opts;
        let (mip, scale) = (built.is_mip, built.scale);
        let highs = &mut built.highs;
        highs.set_option("output_flag", o.verbose)?;
        highs.set_option("log_to_console", o.verbose)?;
        let threads = i32::try_from(o.threads).unwrap_or(i32::MAX);
        highs.set_option("threads", threads)?;
        highs.set_option("primal_feasibility_tolerance", self.feas_tol)?;
        highs.set_option("time_limit", self.time_left().map_or(f64::INFINITY, |t| t.max(0.0)))?;
        // Only HiGHS's QP solver reads it (an LP or MIP run ignores it).
        highs.set_option("qp_iteration_limit", qp_iteration_limit(self.form))?;
        if mip {
            highs.set_option("mip_feasibility_tolerance", self.feas_tol)?;
            highs.set_option("mip_rel_gap", rel_gap)?;
            highs.set_option("mip_abs_gap", abs_gap * scale)?;
            let nodes = self.nodes_left().map_or(i32::MAX, |n| i32::try_from(n).unwrap_or(i32::MAX));
            highs.set_option("mip_max_nodes", nodes)?;
        }
        Ok(())
    }

    /// Gives a MIP the user's start (model variables; HiGHS completes generated columns), with
    /// `extra` values for further columns.
    pub fn apply_user_start(&mut self, highs: &mut Highs, extra: &[(usize, f64)]) -> Result<(), BackendError> {
        if let Some(start) = &self.opts.start {
            let mut idx: Vec<usize> = (0..start.len()).collect();
            let mut val = start.clone();
            for &(j, v) in extra {
                idx.push(j);
                val.push(v);
            }
            highs.set_sparse_solution(&idx, &val)?;
            self.notes.push(format!("MIP start: {} model variables given (HiGHS completes the rest)", start.len()));
        }
        Ok(())
    }

    /// Runs HiGHS once on `built` and reads everything this backend reports.
    pub fn run(&mut self, built: &mut Built) -> Result<RunResult, BackendError> {
        self.run_with(built, &RunContext::default())
    }

    /// [`Session::run`] with callbacks: improving solutions collected, progress forwarded.
    pub fn run_with(&mut self, built: &mut Built, ctx: &RunContext) -> Result<RunResult, BackendError> {
        let progress = self.opts.progress.clone();
        let interrupt = self.opts.interrupt.clone();
        if interrupt.is_some() {
            built.highs.enable_interrupt(interrupt)?;
        }
        let share = self.exchange.clone().filter(|_| built.is_mip);
        if built.is_mip && (ctx.collect > 0 || progress.is_some() || share.is_some()) {
            built.highs.enable_callbacks(ctx.collect > 0 || share.is_some(), progress.is_some())?;
            let sign = self.form.user_objective(1.0);
            let (nodes_before, scale, form_cols) = (self.nodes, built.scale, built.n);
            built.highs.with_callbacks(|st| {
                st.solutions.clear();
                st.max_solutions = ctx.collect;
                st.exchange = share.map(|e| (e, form_cols));
                st.progress = progress.map(|callback| ProgressHook {
                    callback,
                    started: self.started,
                    every: Duration::from_millis(500),
                    last: None,
                    nodes_before,
                    scale,
                    sign,
                    incumbent_override: ctx.incumbent,
                    surrogate: ctx.surrogate,
                    bound_floor: ctx.bound_floor,
                });
            });
        }
        let ran = built.highs.run(self.opts.threads)?;
        let raw = built.highs.model_status();
        self.nodes += built.highs.nodes();
        self.iterations += built.highs.iterations();
        let node_limit_set = self.opts.node_limit.is_some();
        let outcome = status::classify(raw, node_limit_set);
        if !ran && matches!(outcome, Outcome::Error(_)) {
            return Err(BackendError::Solver {
                backend: NAME,
                detail: format!("HiGHS run failed with model status `{}`", status::status_name(raw)),
            });
        }
        let full = if built.highs.has_primal_solution() { built.highs.col_values() } else { None };
        let x = full.as_ref().map(|f| clean_point(self.form, &f[..built.n.min(f.len())], self.opts.feasibility_tol));
        let objective = full.as_ref().map(|_| built.highs.objective_value() / built.scale);
        let bound = if built.is_mip {
            built.highs.mip_dual_bound().map(|b| b / built.scale)
        } else if outcome == Outcome::Optimal {
            objective
        } else {
            None
        };
        let n = built.n;
        let pool = built
            .highs
            .with_callbacks(|st| std::mem::take(&mut st.solutions))
            .unwrap_or_default()
            .into_iter()
            .filter(|s| s.len() >= n)
            .map(|s| clean_point(self.form, &s[..n], self.opts.feasibility_tol))
            .collect();
        Ok(RunResult { outcome, status_name: status::status_name(raw), x, objective, bound, pool })
    }

    /// The objective scale at which HiGHS's absolute pruning tolerance (its feasibility
    /// tolerance, in objective units) is a twentieth of the gap budget at an objective of size
    /// `upper`: at least 1 (never scaled down), at most 1e6.
    pub fn objective_scale_for(&self, upper: f64) -> f64 {
        let o = self.opts;
        let budget = o.abs_gap.max(o.rel_gap * upper.abs());
        if budget > 0.0 {
            (self.feas_tol / (0.05 * budget)).clamp(1.0, 1e6)
        } else {
            1e6
        }
    }

    /// Divides HiGHS's feasibility tolerance by 100, down to 1e-10 (HiGHS's LP bounds are
    /// exact only up to row violations of that size, weighted by the duals, which at a small
    /// objective can exceed the gap budget). Returns false when already at the floor.
    pub fn tighten_tolerance(&mut self) -> bool {
        if self.feas_tol <= oa::MIN_FEAS_TOL {
            return false;
        }
        self.feas_tol = (self.feas_tol / 100.0).max(oa::MIN_FEAS_TOL);
        true
    }

    /// Reports progress (values in minimisation form are converted to the model's sense).
    pub fn progress(&self, incumbent: Option<f64>, bound: Option<f64>) {
        if let Some(cb) = &self.opts.progress {
            cb(&Progress {
                nodes: self.nodes,
                open: 0,
                incumbent: incumbent.map(|v| self.form.user_objective(v)),
                bound: bound.map(|v| self.form.user_objective(v)),
                seconds: self.elapsed(),
            });
        }
    }

    /// Decides a model HiGHS called "unbounded or infeasible" by solving its feasibility
    /// problem (same rows and columns, zero objective), which cannot be unbounded: infeasible
    /// there is infeasible; a feasible point there means the model is unbounded (HiGHS had found
    /// an improving ray of the relaxation, and a feasible MILP with rational data and an
    /// unbounded relaxation is unbounded).
    pub fn resolve_unbounded_or_infeasible(&mut self) -> Result<Status, BackendError> {
        let mut b = build(self.form, ObjectiveSpec::Zero, false)?;
        self.configure(&mut b, 0.0, 0.0)?;
        let r = self.run(&mut b)?;
        let prefix = "HiGHS reported `unbounded or infeasible`; the feasibility problem (zero objective)";
        let status = if r.x.is_some() {
            self.notes.push(format!("{prefix} has a solution, so the model is unbounded"));
            Status::Unbounded
        } else {
            match r.outcome {
                Outcome::Infeasible => {
                    self.notes.push(format!("{prefix} is infeasible, so the model is infeasible"));
                    Status::Infeasible
                }
                Outcome::TimeLimit => {
                    self.notes.push(format!("{prefix} was undecided at the time limit (or the caller's interrupt)"));
                    Status::TimeLimit
                }
                Outcome::NodeLimit => {
                    self.notes.push(format!("{prefix} was undecided at the node limit"));
                    Status::NodeLimit
                }
                Outcome::Error(name) => {
                    return Err(BackendError::Solver { backend: NAME, detail: format!("feasibility problem: {name}") })
                }
                other => {
                    self.notes.push(format!("{prefix} ended `{}` ({other:?})", r.status_name));
                    Status::NumericalError
                }
            }
        };
        Ok(status)
    }
}

/// True when `upper − lower` is within the absolute or the relative gap (relative to
/// `max(|upper|, 1e-10)`, as [`SolveReport::gap`]).
pub(crate) fn gap_closed(upper: f64, lower: f64, rel_gap: f64, abs_gap: f64) -> bool {
    let d = upper - lower;
    d <= abs_gap || d / upper.abs().max(1e-10) <= rel_gap
}

/// Rounds integer columns within `10·tol` of an integer and clamps values within
/// `10·tol·max(1, |bound|)` outside their bounds (HiGHS's solution obeys its tolerances, not
/// exact bounds); larger deviations are left for the model check to report.
pub(crate) fn clean_point(form: &StandardForm, raw: &[f64], tol: f64) -> Vec<f64> {
    form.columns
        .iter()
        .zip(raw)
        .map(|(c, &v)| {
            let mut v = v;
            if c.integer {
                let r = v.round();
                if (v - r).abs() <= 10.0 * tol {
                    v = r;
                }
            }
            if v < c.lb && c.lb - v <= 10.0 * tol * c.lb.abs().max(1.0) {
                v = c.lb;
            }
            if v > c.ub && v - c.ub <= 10.0 * tol * c.ub.abs().max(1.0) {
                v = c.ub;
            }
            v
        })
        .collect()
}

/// Iterations per row and column that HiGHS's active-set QP solver may take on one QP before
/// it is stopped. A fixed-integer QP of the 2-finger block lift (448 columns, 1058 rows) takes
/// 678 iterations (0.45 per row and column); the same model with its binaries relaxed made
/// HiGHS 1.16 fail "due to degeneracy" after about 800 iterations, or run past 60 s, where
/// Clarabel and the outer approximation each solve it in a fraction of a second.
const QP_ITERATIONS_PER_DIMENSION: usize = 10;

/// The cap on HiGHS's QP iterations for one QP of `form` ([`QP_ITERATIONS_PER_DIMENSION`] per
/// row and column, at least 1000).
fn qp_iteration_limit(form: &StandardForm) -> i32 {
    let limit = QP_ITERATIONS_PER_DIMENSION.saturating_mul(form.num_cols() + form.rows.len()).max(1000);
    i32::try_from(limit).unwrap_or(i32::MAX)
}

/// A continuous QP: HiGHS's QP solver, and when it stops without an optimum (its iteration cap
/// or a numerical failure, both seen with HiGHS 1.16 on relaxed contact models) the outer
/// approximation on LPs with the time left. The report's notes say which solved it.
fn solve_continuous_qp(session: &mut Session<'_>) -> Result<SolveReport, BackendError> {
    session.notes.push("continuous QP: HiGHS's QP solver (bound = QP optimum)".into());
    let direct = solve_direct(session, true)?;
    if direct.status != Status::NumericalError || session.time_up() {
        return Ok(direct);
    }
    session.notes.extend(direct.notes);
    session.notes.push(
        "HiGHS's QP solver stopped without an optimum: solved instead by the outer approximation (tangent cuts, LPs)"
            .into(),
    );
    oa::solve(session)
}

/// A linear objective (LP or MILP) or, with `qp`, a continuous QP on HiGHS's QP solver: one run.
fn solve_direct(session: &mut Session<'_>, qp: bool) -> Result<SolveReport, BackendError> {
    let form = session.form;
    let opts = session.opts;
    let mut built = build(form, ObjectiveSpec::Linear, false)?;
    if qp {
        built.highs.pass_hessian(&form.objective.hessian)?;
    }
    if session.time_up() {
        return Ok(SolveReport::empty(NAME, Status::TimeLimit));
    }
    session.configure(&mut built, opts.rel_gap, opts.abs_gap)?;
    if built.is_mip {
        session.apply_user_start(&mut built.highs, &[])?;
    } else if opts.start.is_some() {
        session.notes.push("start ignored: HiGHS uses MIP starts only".into());
    }
    let mut r = session.run(&mut built)?;
    if built.is_mip && r.outcome == Outcome::Optimal {
        if let (Some(x), Some(b)) = (r.x.clone(), r.bound) {
            let upper = form.objective_value(&x);
            let k = session.objective_scale_for(upper);
            if !gap_closed(upper, b, opts.rel_gap, opts.abs_gap) && k > 2.0 && !session.time_up() {
                // HiGHS's absolute pruning tolerance left the gap open at this objective size:
                // solve again with the objective scaled up, from the incumbent.
                built.set_objective_scale(k)?;
                session.tighten_tolerance();
                session.configure(&mut built, opts.rel_gap, opts.abs_gap)?;
                built.highs.set_solution(&x)?;
                let r2 = session.run(&mut built)?;
                session.notes.push(format!(
                    "gap {:.3e} left open by HiGHS's absolute tolerances at this objective size: solved again with the \
                     objective scaled by {k:.3e} and feasibility tolerance {:e}",
                    (upper - b) / upper.abs().max(1e-10),
                    session.feas_tol
                ));
                if r2.outcome == Outcome::Optimal && r2.x.is_some() {
                    r = r2;
                }
            }
        }
    }
    let mut report = SolveReport::empty(NAME, Status::NumericalError);
    let keep_point = |report: &mut SolveReport, r: &RunResult| {
        if let Some(x) = &r.x {
            report.set_point(form, x.clone());
        }
    };
    match r.outcome {
        Outcome::Optimal => {
            if let Some(x) = &r.x {
                let upper = form.objective_value(x);
                let closed = r.bound.is_some_and(|b| gap_closed(upper, b, opts.rel_gap, opts.abs_gap));
                report.status = if closed || !built.is_mip {
                    Status::Optimal
                } else {
                    report.notes.push(format!(
                        "HiGHS reported optimal, but its dual bound {:?} leaves a gap above rel_gap = {:e} / abs_gap = {:e}",
                        r.bound, opts.rel_gap, opts.abs_gap
                    ));
                    Status::NumericalError
                };
                keep_point(&mut report, &r);
                report.bound = r.bound.map(|b| form.user_objective(b));
            } else {
                report.notes.push("HiGHS reported optimal without a primal solution".into());
            }
        }
        Outcome::Infeasible => report.status = Status::Infeasible,
        Outcome::Unbounded => report.status = Status::Unbounded,
        Outcome::UnboundedOrInfeasible => report.status = session.resolve_unbounded_or_infeasible()?,
        Outcome::TimeLimit | Outcome::NodeLimit => {
            report.status = if r.outcome == Outcome::TimeLimit { Status::TimeLimit } else { Status::NodeLimit };
            keep_point(&mut report, &r);
            report.bound = r.bound.map(|b| form.user_objective(b));
        }
        Outcome::Numerical(name) => {
            report.notes.push(format!("HiGHS ended with `{name}`"));
            keep_point(&mut report, &r);
        }
        Outcome::Error(name) => {
            return Err(BackendError::Solver {
                backend: NAME,
                detail: format!("HiGHS did not solve the model: {name}"),
            })
        }
    }
    let incumbent = r.x.as_ref().map(|x| form.objective_value(x));
    session.progress(incumbent, r.bound);
    Ok(report)
}
