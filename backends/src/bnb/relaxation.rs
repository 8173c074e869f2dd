//! The node relaxation: one Clarabel QP per worker, reused across nodes.
//!
//! Clarabel solves `min ½xᵀPx + qᵀx  s.t.  Ax + s = b, s ∈ K`. The relaxation of a node is laid
//! out as
//!
//! ```text
//! rows                         A            b        cone
//! equality rows (lb = ub)      a_i          lb_i     zero cone
//! upper sides  a_i x ≤ ub_i    a_i          ub_i     nonnegative
//! lower sides  a_i x ≥ lb_i   −a_i         −lb_i     nonnegative
//! column upper bounds          e_j          u_j      nonnegative
//! column lower bounds         −e_j         −l_j      nonnegative
//! perspective cones            see super::perspective           SOC(3) each
//! ```
//!
//! with `P` the upper triangle of the Hessian in CSC form. Integer columns are relaxed to their
//! bounds; a node's branching fixings and propagated integer bounds only change the last block of
//! `b`, so each worker builds its solver once (presolve off, zeros kept, so Clarabel allows
//! `update_b`) and overwrites `b` in place for every node. Only when a node has a finite bound on
//! a column side that has no row yet (an integer column unbounded at the root, once branched on)
//! is the solver rebuilt, with the union of the sides seen so far.
//!
//! A [`RelaxationMode::Rebuild`] mode builds a fresh solver for every solve instead; it exists to
//! measure what the in-place update saves (see the crate's benches and the backend notes).
//! [`RelaxationMode::Reduce`] (the backend's mode when [`crate::BnbSettings::node_reduction`] is
//! on, as in the planner) builds a fresh solver too, over the node's open columns and reachable
//! sides only ([`super::node_reduction`]): deep in the tree that QP is so much smaller that it
//! pays for the setup the in-place update saves.

use super::node_reduction::reduce;
use super::perspective::{cone_rhs, Perspective};
use super::problem::Problem;
use super::redundant_rows::RedundantSides;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultInfo, DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// One side of a model row as a Clarabel row: `sign · a_i x ≤ sign · rhs` (or `=` when `eq`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RowSide {
    /// Model row.
    pub row: usize,
    /// `+1` for an upper side or an equality, `−1` for a lower side.
    pub sign: f64,
    /// The side's value (`ub_i`, `lb_i`, or the equality's value).
    pub rhs: f64,
    /// Equality (zero cone, multiplier of any sign).
    pub eq: bool,
}

/// How the relaxation's solver is reused between solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RelaxationMode {
    /// Build the solver once, overwrite the bound part of `b` before each solve.
    #[default]
    UpdateInPlace,
    /// Build a fresh solver for every solve (for comparison).
    Rebuild,
    /// Build a fresh solver for every solve, over the node's open columns and the row sides its
    /// box can reach (`bnb/node_reduction.rs`).
    Reduce,
}

/// How a relaxation solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum QpStatus {
    /// Solved to full accuracy.
    Solved,
    /// Solved to reduced accuracy.
    AlmostSolved,
    /// Primal infeasibility certificate (`almost`: reduced accuracy).
    PrimalInfeasible {
        /// Reduced accuracy.
        almost: bool,
    },
    /// Dual infeasibility certificate (`almost`: reduced accuracy).
    DualInfeasible {
        /// Reduced accuracy.
        almost: bool,
    },
    /// Stopped by the time limit (the termination callback).
    Stopped,
    /// Stopped at [`Relaxation::iteration_cap`]: the iterate still gives a valid (weaker) bound.
    IterationCap,
    /// Iteration limit, numerical error or lack of progress.
    Failed,
}

/// The result of one relaxation solve.
#[derive(Clone, Debug)]
pub(crate) struct QpSolution {
    /// Outcome.
    pub status: QpStatus,
    /// Primal point (a ray for a dual infeasibility certificate).
    pub x: Vec<f64>,
    /// Multipliers of the model-row sides, in the order of [`Relaxation::sides`].
    pub z: Vec<f64>,
    /// Multipliers of the perspective cone blocks, three per term.
    pub y: Vec<f64>,
    /// The cone blocks' right-hand sides this solve used (three per term).
    pub cone_rhs: Vec<f64>,
    /// Interior-point iterations.
    pub iterations: u32,
}

/// A time limit, the caller's interrupt and a stop flag shared by every solver of a search.
#[derive(Clone, Debug)]
pub(crate) struct Stopper {
    flag: Arc<AtomicBool>,
    deadline: Option<Instant>,
    /// The caller's stop signal ([`crate::SolveOptions::interrupt`]), only read.
    external: Option<Arc<AtomicBool>>,
}

impl Stopper {
    /// A stopper with an optional deadline and an optional external stop signal.
    pub fn new(deadline: Option<Instant>, external: Option<Arc<AtomicBool>>) -> Self {
        Stopper { flag: Arc::new(AtomicBool::new(false)), deadline, external }
    }

    /// True once the deadline passed or the external signal was raised (the own flag then
    /// stays set, so every solver sees it).
    pub fn is_stopped(&self) -> bool {
        if self.flag.load(Ordering::Relaxed) {
            return true;
        }
        let raised = self.external.as_ref().is_some_and(|f| f.load(Ordering::Relaxed));
        let late = self.deadline.is_some_and(|d| Instant::now() >= d);
        if raised || late {
            self.flag.store(true, Ordering::Relaxed);
        }
        raised || late
    }
}

/// The problem data every worker's solver is built from (shared).
#[derive(Debug)]
pub(crate) struct Template {
    /// Number of columns.
    pub n: usize,
    p: CscMatrix<f64>,
    /// Linear cost.
    pub q: Vec<f64>,
    /// Hessian entries `(i, j, h)`, upper triangle, sorted by column (as [`Problem::hess`]).
    pub hess: Vec<(usize, usize, f64)>,
    /// For each side, its signed coefficients `(column, sign · a)`.
    pub side_coeffs: Vec<Vec<(usize, f64)>>,
    /// For each perspective cone row (three per term), its entries `(column, a)`.
    pub cone_rows: Vec<Vec<(usize, f64)>>,
    /// Model-row sides, equalities first.
    pub sides: Vec<RowSide>,
    n_eq: usize,
    /// For each column, `(side index, signed coefficient)`, sorted by side.
    col_sides: Vec<Vec<(usize, f64)>>,
    /// For each column, `(cone row, coefficient)` over the perspective blocks' rows, sorted.
    col_cones: Vec<Vec<(usize, f64)>>,
    /// The perspective terms (their blocks' layout and right-hand sides).
    perspective: Perspective,
}

impl Template {
    /// Lays out the model rows of `p` (see the module documentation).
    pub fn new(p: &Problem) -> Self {
        Template::leaving_out(p, &RedundantSides::none(p))
    }

    /// Lays out the model rows of `p` but the inequality sides `left_out` marks (sides that
    /// hold over every node's QP box; see `redundant_rows.rs`).
    pub fn leaving_out(p: &Problem, left_out: &RedundantSides) -> Self {
        let mut sides = Vec::new();
        for (i, r) in p.rows.iter().enumerate() {
            if r.lb == r.ub {
                sides.push(RowSide { row: i, sign: 1.0, rhs: r.ub, eq: true });
            }
        }
        let n_eq = sides.len();
        for (i, r) in p.rows.iter().enumerate() {
            if r.lb == r.ub {
                continue;
            }
            if r.ub.is_finite() && !left_out.upper[i] {
                sides.push(RowSide { row: i, sign: 1.0, rhs: r.ub, eq: false });
            }
            if r.lb.is_finite() && !left_out.lower[i] {
                sides.push(RowSide { row: i, sign: -1.0, rhs: r.lb, eq: false });
            }
        }
        let mut col_sides = vec![Vec::new(); p.n];
        for (k, s) in sides.iter().enumerate() {
            for &(j, a) in &p.rows[s.row].coeffs {
                col_sides[j].push((k, s.sign * a));
            }
        }
        // P: upper triangle, column-major (Problem::hess is sorted that way)
        let mut colptr = vec![0usize; p.n + 1];
        let mut rowval = Vec::with_capacity(p.hess.len());
        let mut nzval = Vec::with_capacity(p.hess.len());
        for &(i, j, h) in &p.hess {
            colptr[j + 1] += 1;
            rowval.push(i);
            nzval.push(h);
        }
        for j in 0..p.n {
            colptr[j + 1] += colptr[j];
        }
        let pm = CscMatrix::new(p.n, p.n, colptr, rowval, nzval);
        let mut col_cones = vec![Vec::new(); p.n];
        let mut cone_rows = vec![Vec::new(); 3 * p.perspective.terms.len()];
        for (k, term) in p.perspective.terms.iter().enumerate() {
            for (i, j, a) in term.cone_entries() {
                col_cones[j].push((3 * k + i, a));
                cone_rows[3 * k + i].push((j, a));
            }
        }
        let side_coeffs =
            sides.iter().map(|s| p.rows[s.row].coeffs.iter().map(|&(j, a)| (j, s.sign * a)).collect()).collect();
        Template {
            n: p.n,
            p: pm,
            q: p.q.clone(),
            hess: p.hess.clone(),
            side_coeffs,
            cone_rows,
            sides,
            n_eq,
            col_sides,
            col_cones,
            perspective: p.perspective.clone(),
        }
    }
}

/// Clarabel settings for node solves: quiet, presolve off (required for `update_b`), and
/// iterative refinement of the KKT solves only when asked for
/// ([`crate::BnbSettings::iterative_refinement`]).
fn settings(iterative_refinement: bool) -> Result<DefaultSettings<f64>, String> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .max_iter(200)
        .max_threads(1)
        .iterative_refinement_enable(iterative_refinement)
        .build()
        .map_err(|e| format!("Clarabel settings: {e}"))
}

/// A column whose box is at most this wide (relative to `max(1, |bound|)`) counts as fixed in
/// [`RelaxationMode::Reduce`].
const FIX_WIDTH: f64 = 1e-9;

/// Our status of a Clarabel solve (`stopper`: whether a callback stop was the time limit or the
/// caller rather than the iteration cap).
fn qp_status(status: SolverStatus, stopper: &Stopper) -> QpStatus {
    match status {
        SolverStatus::Solved => QpStatus::Solved,
        SolverStatus::AlmostSolved => QpStatus::AlmostSolved,
        SolverStatus::PrimalInfeasible => QpStatus::PrimalInfeasible { almost: false },
        SolverStatus::AlmostPrimalInfeasible => QpStatus::PrimalInfeasible { almost: true },
        SolverStatus::DualInfeasible => QpStatus::DualInfeasible { almost: false },
        SolverStatus::AlmostDualInfeasible => QpStatus::DualInfeasible { almost: true },
        // the callback stops for the time limit or the caller (the stopper) or for the cap
        SolverStatus::CallbackTerminated if !stopper.is_stopped() => QpStatus::IterationCap,
        SolverStatus::CallbackTerminated | SolverStatus::MaxTime => QpStatus::Stopped,
        _ => QpStatus::Failed,
    }
}

/// Solves with the iteration cap `cap` (published to the termination callback through
/// `callback_cap`) and reads the status; shared by both layouts of [`Relaxation::solve`]. A free
/// function so that it borrows the relaxation's fields beside its solver.
fn run_capped(
    solver: &mut DefaultSolver<f64>,
    callback_cap: &AtomicU32,
    cap: Option<u32>,
    stopper: &Stopper,
) -> QpStatus {
    callback_cap.store(cap.unwrap_or(u32::MAX), Ordering::Relaxed);
    solver.solve();
    qp_status(solver.solution.status, stopper)
}

/// Sizes of the reduced QPs a worker solved ([`RelaxationMode::Reduce`]).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ReducedSizes {
    /// Reduced QPs built.
    pub solves: u64,
    /// Their open columns, summed.
    pub columns: u64,
    /// Their side rows, summed.
    pub sides: u64,
}

impl std::ops::AddAssign for ReducedSizes {
    fn add_assign(&mut self, o: Self) {
        self.solves += o.solves;
        self.columns += o.columns;
        self.sides += o.sides;
    }
}

/// One worker's relaxation solver.
pub(crate) struct Relaxation {
    template: Arc<Template>,
    has_lb: Vec<bool>,
    has_ub: Vec<bool>,
    /// `(column, upper side?)` of the bound rows, in row order.
    bound_rows: Vec<(usize, bool)>,
    /// Widest finite value seen per bound row (used when a node leaves a side infinite).
    wide: Vec<f64>,
    b: Vec<f64>,
    /// The cone blocks' right-hand sides of the last [`Relaxation::fill_b`].
    cone_b: Vec<f64>,
    solver: Option<DefaultSolver<f64>>,
    /// How the solver is reused.
    pub mode: RelaxationMode,
    stopper: Stopper,
    /// Times the solver was (re)built.
    pub builds: u64,
    /// In [`RelaxationMode::Reduce`]: the reduced QPs solved, and the columns and side rows
    /// they had in all (for the report's averages).
    pub reduced: ReducedSizes,
    /// Interior-point iterations at most for the next solves (`None`: Clarabel's own limit).
    /// Any iterate's multipliers give a valid bound ([`super::bound`]), so a capped solve is
    /// only a weaker one; strong branching uses it to rank candidates cheaply.
    pub iteration_cap: Option<u32>,
    /// The cap as the termination callback reads it (`u32::MAX`: none).
    cap_for_callback: Arc<AtomicU32>,
    /// Clarabel refines each KKT solve iteratively
    /// ([`crate::BnbSettings::iterative_refinement`]); see [`Relaxation::set_iterative_refinement`].
    iterative_refinement: bool,
}

impl Relaxation {
    /// A relaxation with bound rows for the finite sides of `lb`/`ub`.
    pub fn new(template: Arc<Template>, lb: &[f64], ub: &[f64], stopper: Stopper) -> Self {
        let n = template.n;
        let mut r = Relaxation {
            template,
            has_lb: vec![false; n],
            has_ub: vec![false; n],
            bound_rows: Vec::new(),
            wide: Vec::new(),
            b: Vec::new(),
            cone_b: Vec::new(),
            solver: None,
            mode: RelaxationMode::UpdateInPlace,
            stopper,
            builds: 0,
            reduced: ReducedSizes::default(),
            iteration_cap: None,
            cap_for_callback: Arc::new(AtomicU32::new(u32::MAX)),
            iterative_refinement: false,
        };
        for j in 0..n {
            r.has_lb[j] = lb[j].is_finite();
            r.has_ub[j] = ub[j].is_finite();
        }
        r.relayout(lb, ub);
        r
    }

    /// Turns Clarabel's iterative refinement of the KKT solves on or off (off when built); a
    /// change takes effect from the next solve, with a new solver.
    pub fn set_iterative_refinement(&mut self, on: bool) {
        if self.iterative_refinement != on {
            self.iterative_refinement = on;
            self.solver = None;
        }
    }

    /// Whether the KKT solves are refined: the built solver's own setting, or the one the next
    /// build takes.
    pub fn refines(&self) -> bool {
        self.solver.as_ref().map_or(self.iterative_refinement, |s| s.settings().iterative_refinement_enable)
    }

    /// The model-row sides, in the order of [`QpSolution::z`].
    pub fn sides(&self) -> &[RowSide] {
        &self.template.sides
    }

    /// Adds bound rows for finite sides not yet present; true when the layout changed.
    fn extend(&mut self, lb: &[f64], ub: &[f64]) -> bool {
        let mut grew = false;
        for j in 0..self.template.n {
            if ub[j].is_finite() && !self.has_ub[j] {
                self.has_ub[j] = true;
                grew = true;
            }
            if lb[j].is_finite() && !self.has_lb[j] {
                self.has_lb[j] = true;
                grew = true;
            }
        }
        if grew {
            self.relayout(lb, ub);
        }
        grew
    }

    /// Recomputes the bound rows from `has_lb`/`has_ub` and drops the solver.
    fn relayout(&mut self, lb: &[f64], ub: &[f64]) {
        let old: Vec<((usize, bool), f64)> = self.bound_rows.iter().copied().zip(self.wide.iter().copied()).collect();
        self.bound_rows.clear();
        for j in 0..self.template.n {
            if self.has_ub[j] {
                self.bound_rows.push((j, true));
            }
            if self.has_lb[j] {
                self.bound_rows.push((j, false));
            }
        }
        let mut wide = Vec::with_capacity(self.bound_rows.len());
        let mut o = 0usize;
        for &(j, up) in &self.bound_rows {
            // `old` is in the same (column, side) order, so a merge walk finds earlier values
            while o < old.len() && (old[o].0 .0, !old[o].0 .1) < (j, !up) {
                o += 1;
            }
            let seen = if o < old.len() && old[o].0 == (j, up) { Some(old[o].1) } else { None };
            let now = if up { ub[j] } else { lb[j] };
            wide.push(match (seen, now.is_finite()) {
                (Some(s), true) if up => s.max(now),
                (Some(s), true) => s.min(now),
                (Some(s), false) => s,
                (None, _) => now,
            });
        }
        self.wide = wide;
        self.solver = None;
    }

    /// Installs the termination callback: the stopper, or the iteration cap.
    fn watch(&self, solver: &mut DefaultSolver<f64>) {
        let stop = self.stopper.clone();
        let cap = self.cap_for_callback.clone();
        solver.set_termination_callback(move |info: &DefaultInfo<f64>| {
            stop.is_stopped() || info.iterations >= cap.load(Ordering::Relaxed)
        });
    }

    /// [`Relaxation::solve`] in [`RelaxationMode::Reduce`]: a solver built for this box's open
    /// columns and reachable sides, its point and multipliers mapped back to the model's.
    fn solve_reduced(&mut self, lb: &[f64], ub: &[f64]) -> Result<QpSolution, String> {
        let t = self.template.clone();
        let red = reduce(&t, lb, ub, &self.cone_b, FIX_WIDTH);
        self.reduced += ReducedSizes { solves: 1, columns: red.cols.len() as u64, sides: red.sides.len() as u64 };
        if red.cols.is_empty() {
            // every column fixed: the point is the box, and zero multipliers bound it exactly
            // (the bound is its objective; its rows are checked where candidates are)
            return Ok(QpSolution {
                status: QpStatus::Solved,
                x: red.model_point(&[], false),
                z: vec![0.0; t.sides.len()],
                y: vec![0.0; self.cone_b.len()],
                cone_rhs: self.cone_b.clone(),
                iterations: 0,
            });
        }
        let mut solver =
            DefaultSolver::new(&red.p, &red.q, &red.a, &red.b, &red.cone_spec, settings(self.iterative_refinement)?)
                .map_err(|e| format!("Clarabel setup: {e}"))?;
        self.watch(&mut solver);
        self.builds += 1;
        let status = run_capped(&mut solver, &self.cap_for_callback, self.iteration_cap, &self.stopper);
        let sol = &solver.solution;
        let ray = matches!(status, QpStatus::DualInfeasible { .. });
        let x = red.model_point(&sol.x, ray);
        let (z, y) = red.model_duals(&sol.z, t.sides.len(), self.cone_b.len());
        Ok(QpSolution { status, x, z, y, cone_rhs: self.cone_b.clone(), iterations: sol.iterations })
    }

    fn build(&self) -> Result<DefaultSolver<f64>, String> {
        let t = &self.template;
        let n = t.n;
        let n_sides = t.sides.len();
        let n_cone_rows = 3 * t.perspective.terms.len();
        let cone_start = n_sides + self.bound_rows.len();
        let mut m = cone_start + n_cone_rows;
        // bound-row index per (column, side)
        let mut row_of_ub = vec![usize::MAX; n];
        let mut row_of_lb = vec![usize::MAX; n];
        for (k, &(j, up)) in self.bound_rows.iter().enumerate() {
            if up {
                row_of_ub[j] = n_sides + k;
            } else {
                row_of_lb[j] = n_sides + k;
            }
        }
        let dummy = m == 0;
        if dummy {
            m = 1;
        }
        let mut colptr = Vec::with_capacity(n + 1);
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        colptr.push(0);
        for j in 0..n {
            for &(k, a) in &t.col_sides[j] {
                rowval.push(k);
                nzval.push(a);
            }
            // bound rows come after every side and the upper row precedes the lower one
            let (ru, rl) = (row_of_ub[j], row_of_lb[j]);
            let mut pair = [(ru, 1.0), (rl, -1.0)];
            pair.sort_by_key(|p| p.0);
            for (r, v) in pair {
                if r != usize::MAX {
                    rowval.push(r);
                    nzval.push(v);
                }
            }
            // cone rows come last
            for &(r, v) in &t.col_cones[j] {
                rowval.push(cone_start + r);
                nzval.push(v);
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, n, colptr, rowval, nzval);
        let mut b = self.b.clone();
        if dummy {
            b = vec![1.0];
        }
        let mut cones = Vec::new();
        if t.n_eq > 0 {
            cones.push(SupportedConeT::ZeroConeT(t.n_eq));
        }
        // `m` counts the dummy row of an empty layout as nonnegative
        if m > t.n_eq + n_cone_rows {
            cones.push(SupportedConeT::NonnegativeConeT(m - t.n_eq - n_cone_rows));
        }
        cones.extend((0..t.perspective.terms.len()).map(|_| SupportedConeT::SecondOrderConeT(3)));
        let mut solver = DefaultSolver::new(&t.p, &t.q, &a, &b, &cones, settings(self.iterative_refinement)?)
            .map_err(|e| format!("Clarabel setup: {e}"))?;
        self.watch(&mut solver);
        Ok(solver)
    }

    fn fill_b(&mut self, lb: &[f64], ub: &[f64]) {
        let t = &self.template;
        self.b.clear();
        self.b.extend(t.sides.iter().map(|s| s.sign * s.rhs));
        for (k, &(j, up)) in self.bound_rows.iter().enumerate() {
            let v = if up {
                if ub[j].is_finite() {
                    ub[j]
                } else {
                    self.wide[k]
                }
            } else if lb[j].is_finite() {
                -lb[j]
            } else {
                -self.wide[k]
            };
            self.b.push(v);
        }
        self.cone_b = cone_rhs(&t.perspective, ub);
        self.b.extend_from_slice(&self.cone_b);
    }

    /// Solves the relaxation over the box `lb ≤ x ≤ ub`.
    pub fn solve(&mut self, lb: &[f64], ub: &[f64]) -> Result<QpSolution, String> {
        self.extend(lb, ub);
        self.fill_b(lb, ub);
        let n_sides = self.template.sides.len();
        if self.stopper.is_stopped() {
            return Ok(QpSolution {
                status: QpStatus::Stopped,
                x: vec![0.0; self.template.n],
                z: vec![0.0; n_sides],
                y: vec![0.0; self.cone_b.len()],
                cone_rhs: self.cone_b.clone(),
                iterations: 0,
            });
        }
        if self.mode == RelaxationMode::Reduce {
            return self.solve_reduced(lb, ub);
        }
        let rebuild = self.mode == RelaxationMode::Rebuild || self.solver.is_none();
        if rebuild {
            self.solver = Some(self.build()?);
            self.builds += 1;
        } else if let Some(s) = self.solver.as_mut() {
            if !self.b.is_empty() {
                s.update_b(&self.b).map_err(|e| format!("Clarabel update_b: {e}"))?;
            }
        }
        let Some(solver) = self.solver.as_mut() else {
            return Err("Clarabel solver missing".into());
        };
        let status = run_capped(solver, &self.cap_for_callback, self.iteration_cap, &self.stopper);
        let sol = &solver.solution;
        let z = if sol.z.len() >= n_sides { sol.z[..n_sides].to_vec() } else { vec![0.0; n_sides] };
        let n_cone_rows = self.cone_b.len();
        let y = if n_cone_rows > 0 && sol.z.len() >= n_cone_rows {
            sol.z[sol.z.len() - n_cone_rows..].to_vec()
        } else {
            vec![0.0; n_cone_rows]
        };
        Ok(QpSolution { status, x: sol.x.clone(), z, y, cone_rhs: self.cone_b.clone(), iterations: sol.iterations })
    }
}
