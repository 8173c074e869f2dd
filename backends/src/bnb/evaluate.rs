//! Evaluating one node in a worker: apply the path, propagate, solve the relaxation, bound it,
//! narrow its integer columns by their reduced costs against the incumbent, try the
//! heuristics, and choose the branching.
//!
//! How Clarabel's statuses are used:
//!
//! | status | the node is |
//! | --- | --- |
//! | `Solved`, `AlmostSolved` | bounded by [`super::bound::dual_bound`], its point used for branching and heuristics |
//! | `MaxIterations`, `NumericalError`, `InsufficientProgress` | bounded by the same formula from whatever `x`, `z` the solver stopped at (valid for any multipliers, only weaker), branched; a leaf with every integer fixed is *unresolved* |
//! | `PrimalInfeasible` | pruned (Clarabel's full-accuracy certificate); we also check the certificate on the node's box and count the ones our check could not confirm |
//! | `AlmostPrimalInfeasible` | pruned **only** when the certificate passes our own check on the node's box ([`super::bound::farkas_holds`]); otherwise treated like a failed solve (branched further, or unresolved at a leaf), so "almost" never proves infeasibility by itself |
//! | `DualInfeasible` (almost or not) | at the root, the search checks the ray and looks for a feasible point (unboundedness); elsewhere treated like a failed solve |
//! | stopped by the time limit | returned to the tree unevaluated |

use super::bound::{dual_bound, farkas_holds, ray_holds, ConeDuals};
use super::branching::{choose, ChildEval, ChildSpec, NodeView, Observation, Pseudocosts};
use super::parent_bound::ParentBound;
use super::presolve::Propagator;
use super::problem::Problem;
use super::reduced_cost::{tighten, Tightening};
use super::relaxation::{QpSolution, QpStatus, Relaxation, Stopper, Template};
use super::tree::Node;
use crate::options::BnbSettings;
use std::sync::Arc;

/// Tolerances of a search.
///
/// Besides the pruning rule ([`Tolerances::prunes`]), a node whose relaxation point is integral
/// and completes to a feasible point is closed when its bound is within
/// `max(prune_tol, 1e-7·max(1, |value|))` of that point's value: the two differ only by the
/// relaxation's accuracy, and branching on columns that are already integral would not close
/// that difference. The closed node's bound stays in the global bound, so the reported gap
/// shows it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tolerances {
    /// Integrality.
    pub int: f64,
    /// Row and bound feasibility (scaled by `max(1, |side|)`).
    pub feas: f64,
    /// Relative gap.
    pub rel_gap: f64,
    /// Absolute gap.
    pub abs_gap: f64,
}

impl Tolerances {
    /// The pruning tolerance at incumbent value `inc`: a node whose bound is at least
    /// `inc − prune_tol(inc)` cannot improve the incumbent by more than the requested gap.
    pub fn prune_tol(&self, inc: f64) -> f64 {
        if inc.is_finite() {
            self.abs_gap.max(self.rel_gap * inc.abs())
        } else {
            0.0
        }
    }

    /// True when a node with bound `bound` can be closed against incumbent value `inc`.
    pub fn prunes(&self, bound: f64, inc: f64) -> bool {
        inc.is_finite() && bound >= inc - self.prune_tol(inc)
    }
}

/// Read-only data shared by the workers during one batch.
pub(crate) struct Shared<'a> {
    /// The problem.
    pub p: &'a Problem,
    /// The root box after propagation.
    pub root_lb: &'a [f64],
    /// The root box after propagation.
    pub root_ub: &'a [f64],
    /// Settings.
    pub settings: &'a BnbSettings,
    /// Tolerances.
    pub tol: Tolerances,
    /// Incumbent value at the start of the batch (`+inf` when none).
    pub incumbent: f64,
    /// Pseudocosts at the start of the batch.
    pub pc: &'a Pseudocosts,
    /// Strong-branching candidates per node in this batch (0 once strong branching stopped).
    pub strong_candidates: usize,
}

/// Which heuristics to run at a node.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct HeuristicPlan {
    /// Rounding, then the fixed-integer QP.
    pub rounding: bool,
    /// Fractional diving.
    pub diving: bool,
    /// The level dive (root only, see [`super::level_dive`]).
    pub level_dive: bool,
}

/// A feasible point found while evaluating a node.
#[derive(Clone, Debug)]
pub(crate) struct Candidate {
    /// Objective (minimisation form).
    pub value: f64,
    /// Full column vector.
    pub x: Vec<f64>,
    /// Which heuristic or event found it.
    pub source: &'static str,
}

/// What to do with an evaluated node.
#[derive(Clone, Debug)]
pub(crate) enum Verdict {
    /// Proven infeasible.
    Infeasible,
    /// Not evaluated (time limit): return it to the tree.
    Stopped,
    /// Root relaxation unbounded; `ray_ok` when the ray passed our check.
    Unbounded {
        /// The ray passed [`ray_holds`] and is integral-scalable on integer columns.
        ray_ok: bool,
    },
    /// Nothing more to do: closed by its bound, or a leaf. `unresolved` when it is a leaf whose
    /// relaxation neither produced a point nor a proof.
    Closed {
        /// Leaf without a point or a proof.
        unresolved: bool,
    },
    /// Branch into these children (preferred first).
    Branch(Vec<ChildSpec>),
}

/// Counters of one evaluation.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct EvalStats {
    /// Clarabel iterations.
    pub iterations: u64,
    /// Clarabel solves.
    pub solves: u64,
    /// Strong-branching child solves.
    pub strong: u64,
    /// Columns accepted by the residual tolerance in a bound (summed).
    pub tolerated: u64,
    /// Bounds that were unavailable (a large residual on an unbounded column).
    pub unavailable: u64,
    /// `PrimalInfeasible` statuses whose certificate our box check did not confirm.
    pub unconfirmed_infeasible: u64,
    /// `AlmostPrimalInfeasible` statuses rejected as proofs.
    pub rejected_almost: u64,
    /// Failed relaxation solves.
    pub failed: u64,
    /// Relaxation solves stopped at their iteration cap (strong branching's).
    pub capped: u64,
    /// Capped strong-branching children whose bound did not reach their node's.
    pub uninformative: u64,
    /// Nodes pruned by propagation.
    pub propagation_prunes: u64,
    /// Nodes closed by their parent's dual bound over their propagated box, without a
    /// relaxation ([`crate::BnbSettings::parent_dual_bounds`]).
    pub parent_bound_closures: u64,
    /// Integer columns narrowed by their reduced costs (summed over nodes).
    pub reduced_cost_fixings: u64,
    /// Relaxations solved again because reduced-cost tightening moved the box off the point.
    pub reduced_cost_resolves: u64,
    /// Fractional dives not run because the level dive had found a point.
    pub dives_skipped: u64,
    /// Level dives whose last level lost more bound than the levels before it, so that the
    /// fractional dive ran over it again.
    pub last_level_dives: u64,
    /// Of those, the dives that improved the level dive's point.
    pub last_level_dive_points: u64,
    /// Flat-bound batches a fractional dive kept ([`crate::BnbSettings::flat_dive_batches`]).
    pub flat_batches: u64,
    /// Integer columns those batches fixed.
    pub flat_batch_columns: u64,
    /// Flat-bound batches tried and not kept (the bound moved, or the batch failed).
    pub flat_batches_refused: u64,
}

impl EvalStats {
    /// Adds another evaluation's counters.
    pub fn add(&mut self, o: &EvalStats) {
        self.iterations += o.iterations;
        self.solves += o.solves;
        self.strong += o.strong;
        self.tolerated += o.tolerated;
        self.unavailable += o.unavailable;
        self.unconfirmed_infeasible += o.unconfirmed_infeasible;
        self.rejected_almost += o.rejected_almost;
        self.failed += o.failed;
        self.capped += o.capped;
        self.uninformative += o.uninformative;
        self.propagation_prunes += o.propagation_prunes;
        self.parent_bound_closures += o.parent_bound_closures;
        self.reduced_cost_fixings += o.reduced_cost_fixings;
        self.reduced_cost_resolves += o.reduced_cost_resolves;
        self.dives_skipped += o.dives_skipped;
        self.last_level_dives += o.last_level_dives;
        self.last_level_dive_points += o.last_level_dive_points;
        self.flat_batches += o.flat_batches;
        self.flat_batch_columns += o.flat_batch_columns;
        self.flat_batches_refused += o.flat_batches_refused;
    }
}

/// The result of evaluating a node.
#[derive(Clone, Debug)]
pub(crate) struct Outcome {
    /// The node, its bound raised to what the evaluation proved.
    pub node: Node,
    /// What to do with it.
    pub verdict: Verdict,
    /// Feasible points found.
    pub candidates: Vec<Candidate>,
    /// Pseudocost observations.
    pub observations: Vec<Observation>,
    /// Counters.
    pub stats: EvalStats,
    /// A lower bound on the part of the node that reduced-cost tightening cut away (`+∞` when
    /// none): not infeasible, only not improving, so it stays in the global bound.
    pub excluded: f64,
    /// The node's dual bound for its children ([`crate::BnbSettings::parent_dual_bounds`]).
    pub parent_bound: Option<Arc<ParentBound>>,
}

/// What reduced-cost tightening left of a node.
enum Tightened {
    /// The node goes on over the narrowed box, with this bound and point.
    Kept {
        /// Valid bound of the narrowed box.
        bound: f64,
        /// Point in the narrowed box (the earlier point when it was inside).
        x: Vec<f64>,
        /// The point comes from a successful solve.
        usable: bool,
        /// The changes made (to pass on to the children) and the cut part's bound.
        tightening: Tightening,
    },
    /// The narrowed box is empty (propagation or the relaxation proved it): every point of the
    /// node that is left costs at least `excluded`, so the node closes with that bound.
    NotImproving {
        /// The bound of what was cut away.
        excluded: f64,
    },
    /// The relaxation of the narrowed box was stopped by the time limit: the node goes back to
    /// the tree whole (its path does not hold the changes).
    Stopped,
}

/// The result of solving a box.
#[derive(Clone, Debug)]
pub(crate) enum BoxResult {
    /// Proven infeasible (propagation or certificate).
    Infeasible,
    /// Time limit.
    Stopped,
    /// Relaxation unbounded (ray attached).
    Unbounded(Vec<f64>),
    /// A bound and, when `usable`, a point clipped into the box.
    Bounded {
        /// Valid bound (may be `−inf`).
        bound: f64,
        /// Point clipped into the box.
        x: Vec<f64>,
        /// The point comes from a successful solve.
        usable: bool,
        /// The bound's reduced costs ([`super::bound::DualBound::reduced_costs`]).
        reduced_costs: Vec<f64>,
    },
}

/// One worker: a relaxation solver and propagation work space.
pub(crate) struct Worker {
    /// The relaxation solver.
    pub relax: Relaxation,
    /// Propagation work space.
    pub prop: Propagator,
    /// Counters since the last [`Worker::take_stats`].
    pub stats: EvalStats,
    /// The QPs take the whole propagated box ([`crate::BnbSettings::propagated_qp_box`]), not
    /// only its integer bounds.
    pub propagated_box: bool,
}

impl Worker {
    /// A worker whose solver has bound rows for the finite sides of the root box.
    pub fn new(
        p: &Problem,
        template: Arc<Template>,
        root_lb: &[f64],
        root_ub: &[f64],
        stopper: Stopper,
        feas_tol: f64,
    ) -> Self {
        let (qlb, qub) = qp_box(p, root_lb, root_ub);
        Worker {
            relax: Relaxation::new(template, &qlb, &qub, stopper),
            prop: Propagator::new(p, feas_tol),
            stats: EvalStats::default(),
            propagated_box: false,
        }
    }

    /// Returns and resets the counters.
    pub fn take_stats(&mut self) -> EvalStats {
        std::mem::take(&mut self.stats)
    }

    /// Solves the relaxation over the (propagated) box `lb ≤ x ≤ ub`: integer columns take the
    /// box's bounds, continuous columns the box's too when [`Worker::propagated_box`] is set and
    /// the model's otherwise, and the bound uses the whole propagated box.
    pub fn solve_box(&mut self, p: &Problem, lb: &[f64], ub: &[f64]) -> Result<BoxResult, String> {
        let sol: QpSolution = if self.propagated_box {
            self.relax.solve(lb, ub)?
        } else {
            let (qlb, qub) = qp_box(p, lb, ub);
            self.relax.solve(&qlb, &qub)?
        };
        self.stats.iterations += u64::from(sol.iterations);
        self.stats.solves += 1;
        let sides = self.relax.sides();
        let bounded = |worker: &mut Worker, usable: bool| {
            let sides = worker.relax.sides();
            let cones = ConeDuals { y: &sol.y, rhs: &sol.cone_rhs };
            let db = dual_bound(p, sides, &cones, &sol.x, &sol.z, lb, ub);
            worker.stats.tolerated += db.tolerated as u64;
            if db.value == f64::NEG_INFINITY {
                worker.stats.unavailable += 1;
            }
            let x: Vec<f64> = (0..p.n)
                .map(|j| {
                    let v = if sol.x[j].is_finite() { sol.x[j] } else { 0.0 };
                    v.max(lb[j]).min(ub[j])
                })
                .collect();
            BoxResult::Bounded { bound: db.value, x, usable, reduced_costs: db.reduced_costs }
        };
        Ok(match sol.status {
            QpStatus::Stopped => BoxResult::Stopped,
            QpStatus::Solved | QpStatus::AlmostSolved => bounded(self, true),
            QpStatus::PrimalInfeasible { almost } => {
                let cones = ConeDuals { y: &sol.y, rhs: &sol.cone_rhs };
                let confirmed = farkas_holds(p, sides, &cones, &sol.z, lb, ub);
                if confirmed {
                    BoxResult::Infeasible
                } else if !almost {
                    self.stats.unconfirmed_infeasible += 1;
                    BoxResult::Infeasible
                } else {
                    self.stats.rejected_almost += 1;
                    bounded(self, false)
                }
            }
            QpStatus::DualInfeasible { .. } => BoxResult::Unbounded(sol.x.clone()),
            QpStatus::Failed => {
                self.stats.failed += 1;
                bounded(self, false)
            }
            QpStatus::IterationCap => {
                self.stats.capped += 1;
                bounded(self, false)
            }
        })
    }

    /// Propagates the box `lb`/`ub` (seeded by `seeds`) and solves it.
    pub fn propagate_and_solve(
        &mut self,
        p: &Problem,
        lb: &mut [f64],
        ub: &mut [f64],
        seeds: Option<&[usize]>,
    ) -> Result<BoxResult, String> {
        if !self.propagate(p, lb, ub, seeds) {
            return Ok(BoxResult::Infeasible);
        }
        self.solve_box(p, lb, ub)
    }

    /// Propagates the box `lb`/`ub` from `seeds` (every row when `None`); false, counted as a
    /// propagation prune, when it proves the box infeasible.
    fn propagate(&mut self, p: &Problem, lb: &mut [f64], ub: &mut [f64], seeds: Option<&[usize]>) -> bool {
        let ok = self.prop.run(p, lb, ub, seeds).is_ok();
        if !ok {
            self.stats.propagation_prunes += 1;
        }
        ok
    }

    /// Narrows the open integer columns of the node's box by its reduced costs against the
    /// incumbent ([`super::reduced_cost`]), propagates the changes, and solves the narrowed box
    /// again when the point left it or did not come from a successful solve (so a leaf made by
    /// the narrowing is never closed without its own relaxation).
    #[allow(clippy::too_many_arguments)]
    fn tighten_by_reduced_costs(
        &mut self,
        sh: &Shared,
        lb: &mut [f64],
        ub: &mut [f64],
        bound: f64,
        x: Vec<f64>,
        usable: bool,
        reduced_costs: &[f64],
    ) -> Result<Tightened, String> {
        let p = sh.p;
        let level = sh.incumbent - sh.tol.prune_tol(sh.incumbent);
        let tightening = tighten(p, reduced_costs, bound, level, lb, ub);
        if tightening.changes.is_empty() {
            return Ok(Tightened::Kept { bound, x, usable, tightening });
        }
        let seeds: Vec<usize> = tightening.changes.iter().map(|c| c.col).collect();
        if !self.propagate(p, lb, ub, Some(&seeds)) {
            self.stats.reduced_cost_fixings += tightening.changes.len() as u64;
            return Ok(Tightened::NotImproving { excluded: tightening.excluded });
        }
        let feas = sh.tol.feas;
        let outside = (0..p.n).any(|j| {
            let tol = if p.integer[j] { sh.tol.int } else { feas * lb[j].abs().max(ub[j].abs()).max(1.0) };
            x[j] < lb[j] - tol || x[j] > ub[j] + tol
        });
        if !outside && usable {
            self.stats.reduced_cost_fixings += tightening.changes.len() as u64;
            let x = clip(&x, lb, ub);
            return Ok(Tightened::Kept { bound, x, usable, tightening });
        }
        let solved = self.solve_box(p, lb, ub)?;
        if matches!(solved, BoxResult::Stopped) {
            return Ok(Tightened::Stopped);
        }
        self.stats.reduced_cost_fixings += tightening.changes.len() as u64;
        self.stats.reduced_cost_resolves += 1;
        Ok(match solved {
            BoxResult::Infeasible => Tightened::NotImproving { excluded: tightening.excluded },
            BoxResult::Bounded { bound: b2, x, usable, .. } => {
                Tightened::Kept { bound: bound.max(b2), x, usable, tightening }
            }
            BoxResult::Stopped | BoxResult::Unbounded(_) => {
                self.stats.failed += 1;
                let x = clip(&x, lb, ub);
                Tightened::Kept { bound, x, usable: false, tightening }
            }
        })
    }

    /// Evaluates a node (see the module documentation).
    pub fn evaluate(&mut self, sh: &Shared, node: Node, plan: HeuristicPlan) -> Result<Outcome, String> {
        let p = sh.p;
        let mut out = Outcome {
            node,
            verdict: Verdict::Stopped,
            candidates: Vec::new(),
            observations: Vec::new(),
            stats: EvalStats::default(),
            excluded: f64::INFINITY,
            parent_bound: None,
        };
        let mut lb = sh.root_lb.to_vec();
        let mut ub = sh.root_ub.to_vec();
        let mut seeds = Vec::new();
        if out.node.apply(&mut lb, &mut ub, &mut seeds).is_none() {
            out.verdict = Verdict::Infeasible;
            return Ok(out);
        }
        let is_root = out.node.path.is_none();
        let seeds_opt = if is_root { None } else { Some(&seeds[..]) };
        if !self.propagate(p, &mut lb, &mut ub, seeds_opt) {
            out.verdict = Verdict::Infeasible;
            out.stats = self.take_stats();
            return Ok(out);
        }
        // the parent's multipliers over this node's propagated box: closed without a relaxation
        // when that already reaches the incumbent (parent_bound.rs)
        if let Some(pb) = out.node.parent_bound.take() {
            let from_parent = pb.over(&lb, &ub);
            out.node.bound = out.node.bound.max(from_parent);
            if sh.tol.prunes(out.node.bound, sh.incumbent) {
                self.stats.parent_bound_closures += 1;
                out.verdict = Verdict::Closed { unresolved: false };
                out.stats = self.take_stats();
                return Ok(out);
            }
        }
        let res = self.solve_box(p, &lb, &ub)?;
        let (bound, x, usable, reduced_costs) = match res {
            BoxResult::Infeasible => {
                out.verdict = Verdict::Infeasible;
                out.stats = self.take_stats();
                return Ok(out);
            }
            BoxResult::Stopped => {
                out.verdict = Verdict::Stopped;
                out.stats = self.take_stats();
                return Ok(out);
            }
            BoxResult::Unbounded(ray) if is_root => {
                let ray_ok = ray_holds(p, &ray, &lb, &ub) && integral_scalable(p, &ray);
                out.verdict = Verdict::Unbounded { ray_ok };
                out.stats = self.take_stats();
                return Ok(out);
            }
            BoxResult::Unbounded(_) => {
                self.stats.failed += 1;
                (f64::NEG_INFINITY, lb.iter().zip(&ub).map(|(l, u)| mid(*l, *u)).collect(), false, Vec::new())
            }
            BoxResult::Bounded { bound, x, usable, reduced_costs } => (bound, x, usable, reduced_costs),
        };
        // before reduced-cost tightening narrows the box this bound was computed over
        if sh.settings.parent_dual_bounds {
            out.parent_bound = ParentBound::from_node(bound, &reduced_costs, &lb, &ub).map(Arc::new);
        }
        let prunes_already = sh.tol.prunes(out.node.bound.max(bound), sh.incumbent);
        let (bound, x, usable, tightening) = if sh.settings.reduced_cost_tightening && !prunes_already {
            match self.tighten_by_reduced_costs(sh, &mut lb, &mut ub, bound, x, usable, &reduced_costs)? {
                Tightened::Kept { bound, x, usable, tightening } => (bound, x, usable, tightening),
                Tightened::Stopped => {
                    out.verdict = Verdict::Stopped;
                    out.stats = self.take_stats();
                    return Ok(out);
                }
                Tightened::NotImproving { excluded } => {
                    // nothing left that could improve the incumbent: closed like a pruned node
                    out.node.bound = out.node.bound.max(bound).max(excluded);
                    out.verdict = Verdict::Closed { unresolved: false };
                    out.stats = self.take_stats();
                    return Ok(out);
                }
            }
        } else {
            (bound, x, usable, Tightening::default())
        };
        out.excluded = tightening.excluded;
        let node_bound = out.node.bound.max(bound);
        // pseudocost observation for the branching that created this node; when the tightening
        // above solved the narrowed box again, its gain is counted with the branching's (taking
        // the bound before the tightening instead gave the 2-finger rotation 61 nodes, not 26)
        if let Some(b) = out.node.branch {
            if usable && bound.is_finite() && b.parent_bound.is_finite() && b.dist > 0.0 {
                out.observations.push(Observation {
                    col: b.col,
                    up: b.up,
                    per_unit: (bound - b.parent_bound).max(0.0) / b.dist,
                });
            }
        }
        out.node.bound = node_bound;

        let mut cutoff = sh.incumbent;
        let integral = usable && p.int_cols.iter().all(|&j| (x[j] - x[j].round()).abs() <= sh.tol.int);
        if integral {
            if let Some(c) = self.complete_point(sh, &x, "relaxation")? {
                cutoff = cutoff.min(c.value);
                out.candidates.push(c);
            }
        }
        if !integral && usable && !sh.tol.prunes(node_bound, cutoff) {
            if plan.rounding {
                if let Some(c) = self.rounding(sh, &x)? {
                    cutoff = cutoff.min(c.value);
                    out.candidates.push(c);
                }
            }
            let mut level_found = false;
            if plan.level_dive && !sh.tol.prunes(node_bound, cutoff) {
                if let Some(c) = self.level_dive(sh, &lb, &ub, &x, node_bound, cutoff)? {
                    cutoff = cutoff.min(c.value);
                    out.candidates.push(c);
                    level_found = true;
                }
            }
            // the fractional dive after a level dive's point mostly repeats its work
            // (BnbSettings::dive_after_level_dive)
            if plan.diving && !sh.tol.prunes(node_bound, cutoff) {
                if level_found && !sh.settings.dive_after_level_dive {
                    // counted only where the dive would have run
                    self.stats.dives_skipped += 1;
                } else if let Some(c) = self.dive(sh, &lb, &ub, &x, cutoff)? {
                    cutoff = cutoff.min(c.value);
                    out.candidates.push(c);
                }
            }
        }

        // closed by bound? (a point that is integral closes its node up to the relaxation's
        // accuracy: its value and the node's bound differ only by the solver's tolerance)
        let closes = sh.tol.prunes(node_bound, cutoff)
            || (integral
                && !out.candidates.is_empty()
                && node_bound >= cutoff - sh.tol.prune_tol(cutoff).max(1e-7 * cutoff.abs().max(1.0)));
        if closes {
            out.verdict = Verdict::Closed { unresolved: false };
            out.stats = self.take_stats();
            return Ok(out);
        }
        let any_open = p.int_cols.iter().any(|&j| lb[j] < ub[j]);
        if !any_open {
            // a leaf: the relaxation is the fixed-integer QP
            let found = out
                .candidates
                .iter()
                .any(|c| c.value <= node_bound + sh.tol.prune_tol(c.value).max(1e-7 * c.value.abs().max(1.0)));
            // without a point close to its bound the leaf has neither a solution nor a proof
            out.verdict = Verdict::Closed { unresolved: !found };
            out.stats = self.take_stats();
            return Ok(out);
        }
        let view_x = if usable { Some(&x[..]) } else { None };
        let view = NodeView { p, x: view_x, lb: &lb, ub: &ub, bound: node_bound, int_tol: sh.tol.int };
        let cap = sh.strong_candidates;
        let mut strong_stats = EvalStats::default();
        let choice = {
            let worker = &mut *self;
            let lb_ref = &lb;
            let ub_ref = &ub;
            let mut strong = |col: usize, v: f64, up: bool| -> ChildEval {
                let mut clb = lb_ref.clone();
                let mut cub = ub_ref.clone();
                if up {
                    clb[col] = clb[col].max(v.ceil());
                } else {
                    cub[col] = cub[col].min(v.floor());
                }
                if clb[col] > cub[col] {
                    return ChildEval::Infeasible;
                }
                strong_stats.strong += 1;
                let capped_before = worker.stats.capped;
                worker.relax.iteration_cap = sh.settings.strong_branching_iterations;
                let solved = worker.propagate_and_solve(p, &mut clb, &mut cub, Some(&[col]));
                worker.relax.iteration_cap = None;
                let capped = worker.stats.capped > capped_before;
                match solved {
                    Ok(BoxResult::Infeasible) => ChildEval::Infeasible,
                    Ok(BoxResult::Stopped) | Err(_) => ChildEval::Unknown,
                    Ok(BoxResult::Unbounded(_)) => ChildEval::Bound(node_bound),
                    Ok(BoxResult::Bounded { bound, .. }) if capped && bound <= node_bound => {
                        strong_stats.uninformative += 1;
                        ChildEval::Uninformative(node_bound)
                    }
                    Ok(BoxResult::Bounded { bound, .. }) => ChildEval::Bound(bound.max(node_bound)),
                }
            };
            choose(sh.settings.branching, &view, sh.pc, cap, &mut strong)
        };
        self.stats.strong += strong_stats.strong;
        self.stats.uninformative += strong_stats.uninformative;
        out.observations.extend(choice.observations);
        let children: Vec<ChildSpec> = choice.children;
        if children.is_empty() {
            out.verdict = Verdict::Closed { unresolved: !usable };
        } else if children.iter().all(|c| c.bound == f64::INFINITY) {
            out.verdict = Verdict::Infeasible;
        } else {
            // both strong-branching children bounded above the cutoff: the node closes with the
            // smaller of their bounds
            let child_min = children.iter().map(|c| c.bound).fold(f64::INFINITY, f64::min);
            if sh.tol.prunes(child_min, cutoff) {
                out.node.bound = out.node.bound.max(child_min);
                out.verdict = Verdict::Closed { unresolved: false };
            } else {
                // the children cover only the box the reduced costs left
                let children = children
                    .into_iter()
                    .map(|mut c| {
                        let mut changes = tightening.changes.clone();
                        changes.append(&mut c.changes);
                        c.changes = changes;
                        c
                    })
                    .collect();
                out.verdict = Verdict::Branch(children);
            }
        }
        out.stats = self.take_stats();
        Ok(out)
    }
}

/// The QP box: integer columns from the node box, continuous columns from the model.
pub(crate) fn qp_box(p: &Problem, lb: &[f64], ub: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut qlb = p.lb.clone();
    let mut qub = p.ub.clone();
    for &j in &p.int_cols {
        qlb[j] = lb[j];
        qub[j] = ub[j];
    }
    (qlb, qub)
}

/// `x` clipped into the box `lb ≤ x ≤ ub`.
fn clip(x: &[f64], lb: &[f64], ub: &[f64]) -> Vec<f64> {
    x.iter().zip(lb.iter().zip(ub)).map(|(v, (l, u))| v.max(*l).min(*u)).collect()
}

fn mid(l: f64, u: f64) -> f64 {
    match (l.is_finite(), u.is_finite()) {
        (true, true) => 0.5 * (l + u),
        (true, false) => l,
        (false, true) => u,
        (false, false) => 0.0,
    }
}

/// True when the ray's integer components are (numerically) a multiple of an integer vector,
/// so that moving along a scaled ray keeps integer columns integral.
fn integral_scalable(p: &Problem, d: &[f64]) -> bool {
    let dmax = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if dmax == 0.0 {
        return false;
    }
    let ints: Vec<f64> = p.int_cols.iter().map(|&j| d[j] / dmax).filter(|v| v.abs() > 1e-9).collect();
    let Some(smallest) = ints.iter().map(|v| v.abs()).reduce(f64::min) else {
        return true;
    };
    ints.iter().all(|v| {
        let k = v / smallest;
        (k - k.round()).abs() <= 1e-6 * k.abs().max(1.0)
    })
}
