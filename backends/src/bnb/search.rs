//! The branch-and-bound loop: select a batch, evaluate it, apply the outcomes, stop on the gap,
//! an exhausted tree, or a limit.
//!
//! **Bound bookkeeping.** The global bound is the minimum of the open nodes' bounds and of the
//! bounds of every node closed without a proof of infeasibility (by its bound, at a leaf, or
//! unresolved), capped at the incumbent. Every term is a valid lower bound on the optimum of its
//! part of the tree, so the minimum is a valid lower bound on the problem's optimum, whatever
//! tolerance was used to close nodes. A constant objective is a bound of every node by itself,
//! so the global bound never falls below it (the relaxations' values may, by their accuracy).
//!
//! **Pruning.** A node is closed when its bound is at least `incumbent − max(abs_gap,
//! rel_gap·|incumbent|)` (see [`super::evaluate::Tolerances`]); the search stops as optimal as
//! soon as the global bound reaches that level.
//!
//! **Outcomes.** Optimal when the gap closes, or when the tree is exhausted with an incumbent
//! (the returned point is then optimal up to the relaxations' accuracy; a note gives the final
//! gap when it is above the requested one). Infeasible only when the tree is exhausted without
//! an incumbent and without unresolved nodes. A limit returns the incumbent and the bound.

use super::branching::Pseudocosts;
use super::evaluate::{qp_box, Candidate, EvalStats, HeuristicPlan, Outcome, Shared, Tolerances, Verdict, Worker};
use super::log::{Logger, Snapshot};
use super::parallel::evaluate_batch;
use super::problem::Problem;
use super::redundant_rows::RedundantSides;
use super::relaxation::{RelaxationMode, Stopper, Template};
use super::tree::{Node, Tree};
use crate::exchange::IncumbentExchange;
use crate::options::SolveOptions;
use crate::report::Status;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

/// The batch's read-only view, borrowing the search's fields one by one (so that the workers
/// can be borrowed mutably at the same time).
macro_rules! shared {
    ($s:expr) => {
        Shared {
            p: $s.p,
            root_lb: &$s.root_lb,
            root_ub: &$s.root_ub,
            settings: &$s.opts.bnb,
            tol: $s.tol,
            incumbent: $s.incumbent.as_ref().map_or(f64::INFINITY, |c| c.value),
            pc: &$s.pc,
            strong_candidates: $s.strong_candidates(),
        }
    };
}

/// Uninformative strong-branching children (capped, no bound above their node's) needed before
/// [`Search::review_strong_branching`] may stop strong branching: one node's children at the
/// default of 8 candidates per node.
const STRONG_BRANCHING_EVIDENCE: u64 = 16;

/// While the incumbent is more than this (relative to `max(1, |incumbent|)`) above the global
/// bound, rounding runs at every node, not every 20th. On the tool slide, whose level dive
/// finds a point 98.5% above the optimum, the rounding of node 15 then finds the optimum and
/// the tree has 26 nodes instead of 44; the triangle 57 instead of 61, MIPLIB's lseu 16765
/// instead of 18979; the other scenes keep their trees (BENCHMARKS.md, "The root's fractional
/// dive"). At every node whatever the gap, the rotation took 0.722 s against 0.481 s in the same
/// run.
const ROUNDING_GAP: f64 = 0.01;

/// How the loop ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum End {
    /// Gap closed.
    Gap,
    /// No open node left.
    Exhausted,
    /// Time limit.
    Time,
    /// Node limit.
    Nodes,
    /// Root relaxation unbounded (`true` when the ray was confirmed).
    Unbounded(bool),
}

/// What a search found.
#[derive(Clone, Debug)]
pub(crate) struct SearchResult {
    /// Status (Unbounded is decided by the caller from [`End::Unbounded`]).
    pub status: Status,
    /// How the loop ended.
    pub end: End,
    /// Best point.
    pub incumbent: Option<Candidate>,
    /// Global bound (minimisation form), `−inf` when none (the constant when the objective is
    /// one).
    pub bound: f64,
    /// Nodes evaluated.
    pub nodes: u64,
    /// Summed counters.
    pub stats: EvalStats,
    /// Notes for the report.
    pub notes: Vec<String>,
}

/// The search state.
pub(crate) struct Search<'a> {
    p: &'a Problem,
    opts: &'a SolveOptions,
    tol: Tolerances,
    root_lb: Vec<f64>,
    root_ub: Vec<f64>,
    workers: Vec<Worker>,
    pool: Option<rayon::ThreadPool>,
    tree: Tree,
    pc: Pseudocosts,
    incumbent: Option<Candidate>,
    closed_lb: f64,
    /// Smallest bound of the batch's nodes not yet applied (they are in neither the tree nor the
    /// closed set while their outcomes are processed).
    in_flight: f64,
    nodes: u64,
    next_id: u64,
    stats: EvalStats,
    unresolved: u64,
    logger: Logger,
    stopper: Stopper,
    found_by: BTreeMap<&'static str, u64>,
    notes: Vec<String>,
    /// `+1` / `−1`: minimisation-form values to the model's sense (for notes).
    sign: f64,
    /// Incumbents shared with other solves of the form ([`SolveOptions::exchange`]).
    exchange: Option<Arc<IncumbentExchange>>,
    /// The newest exchange generation looked at.
    exchange_seen: u64,
    /// Points adopted from the exchange, by publisher.
    adopted: BTreeMap<&'static str, u64>,
    /// When strong branching stopped: nodes done, uninformative children, children.
    strong_stopped: Option<(u64, u64, u64)>,
    /// The objective's value everywhere when it is a constant
    /// ([`Problem::objective_is_constant`]), a bound of every node; `-inf` otherwise.
    objective_floor: f64,
}

impl<'a> Search<'a> {
    /// Sets up a search over `p` whose root box (already propagated) is `root_lb`/`root_ub`.
    pub fn new(
        p: &'a Problem,
        opts: &'a SolveOptions,
        root_lb: Vec<f64>,
        root_ub: Vec<f64>,
        start: Instant,
        sign: f64,
        mode: RelaxationMode,
    ) -> Result<Self, String> {
        let tol = Tolerances {
            int: opts.bnb.integrality_tol,
            feas: opts.feasibility_tol,
            rel_gap: opts.rel_gap,
            abs_gap: opts.abs_gap,
        };
        let deadline = opts.time_limit.map(|d| start + d);
        let stopper = Stopper::new(deadline, opts.interrupt.clone());
        let left_out = if opts.bnb.drop_redundant_rows {
            let (qlb, qub) = qp_box(p, &root_lb, &root_ub);
            RedundantSides::over_box(p, &qlb, &qub)
        } else {
            RedundantSides::none(p)
        };
        let template = Arc::new(Template::leaving_out(p, &left_out));
        let mut notes = Vec::new();
        if opts.bnb.drop_redundant_rows {
            // the inequality sides: those the layout kept and those it left out
            let kept = template.sides.iter().filter(|s| !s.eq).count();
            notes.push(format!(
                "redundant row sides: {} of {} inequality side(s) left out of the node QPs (they hold over the root's QP box)",
                left_out.count(),
                kept + left_out.count()
            ));
        }
        let threads = opts.threads.max(1);
        let workers: Vec<Worker> = (0..threads)
            .map(|_| {
                let mut w = Worker::new(p, template.clone(), &root_lb, &root_ub, stopper.clone(), tol.feas);
                w.relax.mode = mode;
                w.propagated_box = opts.bnb.propagated_qp_box;
                w.relax.set_iterative_refinement(opts.bnb.iterative_refinement);
                w
            })
            .collect();
        let pool = if threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| format!("thread pool: {e}"))?,
            )
        } else {
            None
        };
        let logger = Logger::new(
            opts.verbose,
            opts.progress.clone(),
            opts.bnb.log_every_nodes,
            opts.bnb.log_every_seconds,
            start,
            sign,
        );
        let mut tree = Tree::new(opts.bnb.node_selection);
        tree.push(Node::root());
        Ok(Search {
            p,
            opts,
            tol,
            root_lb,
            root_ub,
            workers,
            pool,
            tree,
            pc: Pseudocosts::new(p.n),
            incumbent: None,
            closed_lb: f64::INFINITY,
            in_flight: f64::INFINITY,
            nodes: 0,
            next_id: 1,
            stats: EvalStats::default(),
            unresolved: 0,
            logger,
            stopper,
            found_by: BTreeMap::new(),
            notes,
            sign,
            exchange: None,
            exchange_seen: 0,
            adopted: BTreeMap::new(),
            strong_stopped: None,
            objective_floor: if p.objective_is_constant() { p.c0 } else { f64::NEG_INFINITY },
        })
    }

    /// Shares incumbents through `exchange` (which the caller has checked serves this form):
    /// every incumbent found is published, and a published point that beats the incumbent is
    /// adopted between batches.
    pub fn share_with(&mut self, exchange: Option<Arc<IncumbentExchange>>) {
        self.exchange = exchange;
    }

    /// Publishes an incumbent's form columns (the perspective cones' columns are this
    /// backend's own).
    fn publish(&mut self, c: &Candidate) {
        let Some(ex) = &self.exchange else { return };
        let cols = self.p.perspective.form_cols.min(c.x.len());
        if let Some(generation) = ex.publish(&c.x[..cols], "bnb") {
            // our own point: nothing to adopt up to here (a better one would have been kept)
            self.exchange_seen = self.exchange_seen.max(generation);
        }
    }

    /// Adopts the exchange's newest point when it beats the incumbent. The point was checked
    /// against the form by the exchange; it is checked again here against this backend's own
    /// tolerances, and repaired by the fixed-integer QP when it misses them.
    fn adopt_shared(&mut self) -> Result<(), String> {
        let Some(ex) = self.exchange.clone() else { return Ok(()) };
        let Some(shared) = ex.newer_than(self.exchange_seen) else { return Ok(()) };
        self.exchange_seen = shared.generation;
        let inc = self.inc_value();
        if shared.cost >= inc - self.tol.prune_tol(inc) {
            return Ok(());
        }
        let x = self.problem_point(shared.x);
        let found = {
            let sh = shared!(self);
            self.workers[0].complete_point(&sh, &x, "exchange")?
        };
        let s = self.workers[0].take_stats();
        self.stats.add(&s);
        if let Some(c) = found {
            if c.value < self.inc_value() {
                *self.adopted.entry(shared.from).or_insert(0) += 1;
                // a repair by the fixed-integer QP can beat the published point: share it back
                if c.value < shared.cost - self.tol.prune_tol(shared.cost) {
                    self.publish(&c);
                }
                self.offer(c);
            }
        }
        Ok(())
    }

    /// A point of the form's columns extended over the perspective cones' columns (which
    /// follow from it); any other point as it is.
    fn problem_point(&self, x: Vec<f64>) -> Vec<f64> {
        let p = self.p;
        if !p.perspective.is_empty() && x.len() == p.perspective.form_cols {
            p.perspective.extend_point(&x, &p.ub)
        } else {
            x
        }
    }

    fn inc_value(&self) -> f64 {
        self.incumbent.as_ref().map_or(f64::INFINITY, |c| c.value)
    }

    /// The least bound over the open, closed and in-flight nodes and the incumbent; never below
    /// the objective's constant when the objective is nothing else
    /// ([`Problem::objective_is_constant`]), so that the first feasible point of a
    /// feasibility model closes the gap instead of the relaxations' `1e-9`-scale noise around
    /// the constant keeping it open.
    fn global_bound(&self) -> f64 {
        let least = self.tree.min_bound().min(self.closed_lb).min(self.in_flight).min(self.inc_value());
        least.max(self.objective_floor)
    }

    fn snapshot(&self) -> Snapshot {
        Snapshot {
            nodes: self.nodes,
            open: self.tree.len() as u64,
            incumbent: self.inc_value(),
            bound: self.global_bound(),
        }
    }

    /// Strong-branching candidates per node from here on (none once strong branching stopped).
    fn strong_candidates(&self) -> usize {
        if self.strong_stopped.is_some() {
            0
        } else {
            self.opts.bnb.strong_branching_candidates
        }
    }

    /// Stops strong branching for the rest of the search once at least
    /// [`STRONG_BRANCHING_EVIDENCE`] children stopped at their iteration cap with no bound above
    /// their node's and they are more than half of all strong-branching children
    /// ([`crate::BnbSettings::adaptive_strong_branching`]). Reviewed after every node.
    fn review_strong_branching(&mut self) {
        let st = &self.stats;
        if self.strong_stopped.is_none()
            && self.opts.bnb.adaptive_strong_branching
            && st.uninformative >= STRONG_BRANCHING_EVIDENCE
            && 2 * st.uninformative > st.strong
        {
            self.strong_stopped = Some((self.nodes, st.uninformative, st.strong));
        }
    }

    fn close(&mut self, bound: f64) {
        self.closed_lb = self.closed_lb.min(bound);
    }

    /// Offers a feasible point; keeps it when it improves the incumbent.
    fn offer(&mut self, c: Candidate) {
        if c.value >= self.inc_value() {
            return;
        }
        let first = self.incumbent.is_none();
        *self.found_by.entry(c.source).or_insert(0) += 1;
        let marker = if c.source == "relaxation" { '*' } else { 'H' };
        if c.source != "exchange" {
            self.publish(&c);
        }
        self.incumbent = Some(c);
        if first {
            self.tree.incumbent_found();
        }
        let inc = self.inc_value();
        let cutoff = inc - self.tol.prune_tol(inc);
        for n in self.tree.prune(cutoff) {
            self.close(n.bound);
        }
        let s = self.snapshot();
        self.logger.tick(&s, Some(marker), false);
    }

    /// Tries the user's starting point (`opts.start`).
    pub fn try_start(&mut self, model_columns: usize) -> Result<(), String> {
        let Some(start) = self.opts.start.clone() else {
            return Ok(());
        };
        let p = self.p;
        let start = self.problem_point(start);
        let note = if start.len() == p.n {
            let ints_ok = p.int_cols.iter().all(|&j| (start[j] - start[j].round()).abs() <= self.tol.int);
            if !ints_ok {
                "start: ignored (an integer column is not integral)".to_string()
            } else {
                let found = {
                    let sh = shared!(self);
                    self.workers[0].complete_point(&sh, &start, "start")?
                };
                match found {
                    Some(c) => {
                        let direct = p.scaled_violation(&start, self.tol.feas, self.tol.int) <= 1.0;
                        let v = self.sign * c.value;
                        self.offer(c);
                        if direct {
                            format!("start: feasible, objective {v}")
                        } else {
                            format!("start: repaired by the fixed-integer QP, objective {v}")
                        }
                    }
                    None => "start: ignored (infeasible)".to_string(),
                }
            }
        } else if start.len() == model_columns && model_columns < p.n {
            // generated columns are unknown: fix the model's columns and complete the rest. A
            // start feasible only to the tolerance (equality rows met to 1e-9, say) can make that
            // box infeasible once every column is fixed: then its integer columns alone are
            // fixed and the continuous ones solved for, which gives a point at least as good for
            // the same assignment.
            // the point, and whether only its integer values were kept
            let mut found = None;
            for fix_continuous in [true, false] {
                let mut lb = self.root_lb.clone();
                let mut ub = self.root_ub.clone();
                let mut ok = true;
                let mut seeds = Vec::with_capacity(model_columns);
                for j in (0..model_columns).filter(|&j| fix_continuous || p.integer[j]) {
                    let v = if p.integer[j] { start[j].round() } else { start[j] };
                    if !v.is_finite() || v < lb[j] - self.tol.feas || v > ub[j] + self.tol.feas {
                        ok = false;
                        break;
                    }
                    let v = v.max(lb[j]).min(ub[j]);
                    lb[j] = v;
                    ub[j] = v;
                    seeds.push(j);
                }
                if !ok {
                    break;
                }
                let sh = shared!(self);
                let worker = &mut self.workers[0];
                if let super::evaluate::BoxResult::Bounded { x, usable: true, .. } =
                    worker.propagate_and_solve(p, &mut lb, &mut ub, Some(&seeds))?
                {
                    let point = match worker.complete_point(&sh, &x, "start")? {
                        Some(c) => Some(c),
                        None => worker.dive(&sh, &lb, &ub, &x, f64::INFINITY)?.map(|mut c| {
                            c.source = "start";
                            c
                        }),
                    };
                    if let Some(c) = point {
                        found = Some((c, !fix_continuous));
                        break;
                    }
                }
            }
            match found {
                Some((c, integers_only)) => {
                    let v = self.sign * c.value;
                    self.offer(c);
                    if integers_only {
                        format!("start: its integer values completed by a solve over the continuous and generated columns (fixing its continuous values too left the box infeasible), objective {v}")
                    } else {
                        format!("start: completed over the generated columns, objective {v}")
                    }
                }
                None => "start: ignored (could not be completed to a feasible point)".to_string(),
            }
        } else {
            format!("start: ignored (expected {} or {} values, got {})", model_columns, p.n, start.len())
        };
        self.notes.push(note);
        let s = self.workers[0].take_stats();
        self.stats.add(&s);
        Ok(())
    }

    /// Which heuristics run at a node (decided on the search thread, so it is deterministic):
    /// rounding, the level dive (when the settings ask for it) and the fractional dive at the
    /// root (the latter skipped once the level dive found a point, unless
    /// `dive_after_level_dive`; see `evaluate`); rounding every 20th node, at every node while
    /// the incumbent is more than [`ROUNDING_GAP`] above the global bound, and at every third
    /// depth while there is no incumbent; diving every 250th node, and every 50th while there
    /// is no incumbent.
    ///
    /// `batch_bound` is the least bound of the nodes popped with this one (no longer in the
    /// tree, so not in [`Search::global_bound`]).
    fn plan(&self, node: &Node, index: u64, batch_bound: f64) -> HeuristicPlan {
        if !self.opts.bnb.heuristics {
            return HeuristicPlan::default();
        }
        if node.path.is_none() {
            return HeuristicPlan { rounding: true, diving: true, level_dive: self.opts.bnb.level_dive };
        }
        let k = self.nodes + index;
        let none = self.incumbent.is_none();
        let bound = self.global_bound().min(batch_bound);
        let far = self.incumbent.as_ref().is_some_and(|c| c.value - bound > ROUNDING_GAP * c.value.abs().max(1.0));
        HeuristicPlan {
            rounding: (none && node.depth % 3 == 0) || far || k % 20 == 0,
            diving: (none && k % 50 == 0) || k % 250 == 0,
            level_dive: false,
        }
    }

    /// Applies one outcome: counters, pseudocosts, candidates, then the verdict.
    fn process(&mut self, out: Outcome) {
        self.stats.add(&out.stats);
        if let Verdict::Stopped = out.verdict {
            self.tree.push(out.node);
            return;
        }
        self.nodes += 1;
        self.review_strong_branching();
        // the part reduced-cost tightening cut away is closed by its bound
        self.close(out.excluded);
        for o in &out.observations {
            self.pc.observe(o);
        }
        for c in out.candidates {
            self.offer(c);
        }
        let node = out.node;
        let inc = self.inc_value();
        match out.verdict {
            Verdict::Stopped | Verdict::Infeasible => {}
            Verdict::Unbounded { .. } => {}
            Verdict::Closed { unresolved } => {
                self.close(node.bound);
                if unresolved {
                    self.unresolved += 1;
                }
            }
            Verdict::Branch(children) => {
                if self.tol.prunes(node.bound, inc) {
                    self.close(node.bound);
                    return;
                }
                let global = self.global_bound().min(node.bound);
                let mut open = Vec::with_capacity(children.len());
                for c in children {
                    let id = self.next_id;
                    self.next_id += 1;
                    let mut child = node.child(id, c.changes, c.bound, c.branch);
                    child.parent_bound = out.parent_bound.clone();
                    if child.bound == f64::INFINITY {
                        continue;
                    }
                    if self.tol.prunes(child.bound, inc) {
                        self.close(child.bound);
                        continue;
                    }
                    open.push(child);
                }
                let inc_opt = self.incumbent.as_ref().map(|c| c.value);
                self.tree.push_children(open, global, inc_opt, node.plunge);
            }
        }
    }

    /// What the node QPs were: over the whole propagated box, and how small the reduction made
    /// them on average (`None` when neither setting is on).
    fn node_qp_note(&self) -> Option<String> {
        let mut parts = Vec::new();
        if self.opts.bnb.propagated_qp_box {
            parts.push("over the propagated box (continuous columns included)".to_string());
        }
        let mut sizes = super::relaxation::ReducedSizes::default();
        for w in &self.workers {
            sizes += w.relax.reduced;
        }
        if sizes.solves > 0 {
            let per = |v: u64| v as f64 / sizes.solves as f64;
            let total_sides = self.workers.first().map_or(0, |w| w.relax.sides().len());
            parts.push(format!(
                "reduced to their open columns and reachable sides: {:.0} of {} columns and {:.0} of {} row sides on average over {} QP(s)",
                per(sizes.columns),
                self.p.n,
                per(sizes.sides),
                total_sides,
                sizes.solves
            ));
        }
        (!parts.is_empty()).then(|| format!("node QPs: {}", parts.join("; ")))
    }

    /// Runs the loop.
    pub fn run(mut self) -> Result<SearchResult, String> {
        let end = loop {
            let inc = self.inc_value();
            if self.incumbent.is_some() && self.tol.prunes(self.global_bound(), inc) {
                break End::Gap;
            }
            if self.tree.is_empty() {
                break End::Exhausted;
            }
            if self.stopper.is_stopped() {
                break End::Time;
            }
            // a point another solve published: adopted before the next batch is chosen, so
            // the batch is pruned against it (a gap it closes ends the loop next time round)
            self.adopt_shared()?;
            let inc = self.inc_value();
            let mut k = self.workers.len();
            if let Some(limit) = self.opts.node_limit {
                if self.nodes >= limit {
                    break End::Nodes;
                }
                k = k.min((limit - self.nodes) as usize);
            }
            let mut popped = Vec::with_capacity(k);
            for node in self.tree.pop_batch(k) {
                if self.tol.prunes(node.bound, inc) {
                    self.close(node.bound);
                } else {
                    popped.push(node);
                }
            }
            // the popped nodes are out of the tree: their bounds join the global bound the plan sees
            let batch_bound = popped.iter().map(|n| n.bound).fold(f64::INFINITY, f64::min);
            let mut batch = Vec::with_capacity(popped.len());
            for node in popped {
                let plan = self.plan(&node, batch.len() as u64, batch_bound);
                batch.push((node, plan));
            }
            if batch.is_empty() {
                continue;
            }
            let outcomes = {
                let sh = shared!(self);
                let pool = self.pool.as_ref();
                evaluate_batch(&mut self.workers, pool, &sh, batch)?
            };
            let mut unbounded = None;
            let bounds: Vec<f64> = outcomes.iter().map(|o| o.node.bound).collect();
            for (i, out) in outcomes.into_iter().enumerate() {
                if let Verdict::Unbounded { ray_ok } = out.verdict {
                    unbounded = Some(ray_ok);
                }
                self.in_flight = bounds[i..].iter().copied().fold(f64::INFINITY, f64::min);
                self.process(out);
            }
            self.in_flight = f64::INFINITY;
            if let Some(ok) = unbounded {
                break End::Unbounded(ok);
            }
            let s = self.snapshot();
            self.logger.tick(&s, None, false);
        };
        let s = self.snapshot();
        self.logger.tick(&s, None, true);
        Ok(self.finish(end))
    }

    fn finish(mut self, end: End) -> SearchResult {
        let bound = self.global_bound();
        let inc = self.inc_value();
        let gap_closed = self.incumbent.is_some() && self.tol.prunes(bound, inc);
        let status = match end {
            End::Gap => Status::Optimal,
            End::Exhausted => match (&self.incumbent, self.unresolved) {
                (Some(_), 0) => Status::Optimal,
                (Some(_), _) if gap_closed => Status::Optimal,
                (None, 0) => Status::Infeasible,
                _ => Status::NumericalError,
            },
            End::Time if self.opts.interrupted() => Status::Interrupted,
            End::Time => Status::TimeLimit,
            End::Nodes => Status::NodeLimit,
            End::Unbounded(_) => Status::NumericalError,
        };
        if end == End::Exhausted && status == Status::Optimal && !gap_closed {
            self.notes.push(format!(
                "tree exhausted; final gap {:.3e} (absolute) is above the requested gap because leaves were closed at the relaxations' accuracy",
                inc - bound
            ));
        }
        if self.unresolved > 0 {
            self.notes.push(format!(
                "{} leaf node(s) unresolved (relaxation failed without a point or a certificate); their parent bounds are kept in the bound",
                self.unresolved
            ));
        }
        let builds: u64 = self.workers.iter().map(|w| w.relax.builds).sum();
        let st = &self.stats;
        self.notes.push(format!(
            "node bounds: weak-duality bound from Clarabel's row multipliers with the reduced-cost residual bounded over the propagated node box (residuals of curved columns with an infinite needed bound zeroed exactly); other columns with an infinite needed bound accepted when |r_j| <= {:e}·max(1, |q_j| + |(Px)_j| + sum_k |z_k a_kj|): {} time(s); bounds unavailable: {}",
            super::bound::RESIDUAL_TOL,
            st.tolerated,
            st.unavailable
        ));
        self.notes.push(format!(
            "pruning: bound >= incumbent - max(abs_gap, rel_gap·|incumbent|); infeasibility: PrimalInfeasible pruned ({} not confirmed by the box check), AlmostPrimalInfeasible pruned only when confirmed ({} rejected); propagation pruned {} box(es)",
            st.unconfirmed_infeasible, st.rejected_almost, st.propagation_prunes
        ));
        if self.opts.bnb.parent_dual_bounds {
            self.notes.push(format!(
                "parent dual bounds: {} node(s) closed by their parent's multipliers over their propagated box, without a relaxation",
                st.parent_bound_closures
            ));
        }
        self.notes.push(format!(
            "relaxations: {} Clarabel solves ({} strong-branching, {} of them stopped at their iteration cap, {} of those with a bound not above their node's and no pseudocost recorded), {} failed; {} solver build(s) across {} worker(s); Clarabel iterative refinement {}",
            st.solves,
            st.strong,
            st.capped,
            st.uninformative,
            st.failed,
            builds,
            self.workers.len(),
            if self.workers.iter().all(|w| w.relax.refines()) { "on" } else { "off" }
        ));
        if let Some(note) = self.node_qp_note() {
            self.notes.push(note);
        }
        if let Some((nodes, uninformative, strong)) = self.strong_stopped {
            self.notes.push(format!(
                "strong branching stopped after {nodes} node(s): {uninformative} of its {strong} children had stopped at their iteration cap with no bound above their node's"
            ));
        }
        if st.dives_skipped > 0 {
            self.notes.push(
                "root heuristics: the fractional dive did not run, the level dive having found a point (dive_after_level_dive off)"
                    .to_string(),
            );
        }
        if st.last_level_dives > 0 {
            self.notes.push(format!(
                "level dive: its last level lost more bound than the levels before it {} time(s), and the fractional dive over that level improved its point {} time(s)",
                st.last_level_dives, st.last_level_dive_points
            ));
        }
        if st.flat_batches + st.flat_batches_refused > 0 {
            self.notes.push(format!(
                "flat-bound dive batches: {} kept, fixing {} integer column(s) with the bound flat, {} refused",
                st.flat_batches, st.flat_batch_columns, st.flat_batches_refused
            ));
        }
        if self.opts.bnb.reduced_cost_tightening {
            self.notes.push(format!(
                "reduced-cost tightening: {} integer column bound(s) narrowed against the incumbent, {} relaxation(s) solved again for it",
                st.reduced_cost_fixings, st.reduced_cost_resolves
            ));
        }
        if !self.found_by.is_empty() {
            let parts: Vec<String> = self.found_by.iter().map(|(k, v)| format!("{k} {v}")).collect();
            self.notes.push(format!("incumbents found by: {}", parts.join(", ")));
        }
        if let Some(note) = crate::exchange::adoption_note(&self.adopted, "as the incumbent") {
            self.notes.push(note);
        }
        SearchResult {
            status,
            end,
            incumbent: self.incumbent.take(),
            bound,
            nodes: self.nodes,
            stats: self.stats,
            notes: std::mem::take(&mut self.notes),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mico_dsl::{lower, LowerOptions, Model, VarSpec};

    /// `min x`, `x ∈ {0, …, 10}`: the search only needs a problem to exist.
    fn problem() -> Problem {
        let mut m = Model::new("one");
        let x = m.add_var(VarSpec::integer(0.0, 10.0).named("x")).unwrap();
        m.minimize(x).unwrap();
        Problem::from_form(&lower(&m, &LowerOptions::default()).unwrap().form, 1e-6).unwrap()
    }

    fn outcome(node: Node, verdict: Verdict, excluded: f64) -> Outcome {
        Outcome {
            node,
            verdict,
            candidates: Vec::new(),
            observations: Vec::new(),
            stats: EvalStats::default(),
            excluded,
            parent_bound: None,
        }
    }

    /// What reduced-cost tightening cut away is not infeasible, only not improving on the
    /// incumbent: its bound must stay in the global bound, whatever becomes of the node.
    #[test]
    fn the_part_cut_by_reduced_costs_stays_in_the_global_bound() {
        let p = problem();
        let opts = SolveOptions::default();
        for verdict in [Verdict::Closed { unresolved: false }, Verdict::Infeasible] {
            let mut s =
                Search::new(&p, &opts, p.lb.clone(), p.ub.clone(), Instant::now(), 1.0, RelaxationMode::default())
                    .unwrap();
            let mut root = s.tree.pop_batch(1).remove(0);
            root.bound = 7.0;
            s.process(outcome(root, verdict, 4.0));
            assert!(s.tree.is_empty());
            assert_eq!(s.global_bound(), 4.0);
        }
        // nothing cut away: the closed node's own bound
        let mut s =
            Search::new(&p, &opts, p.lb.clone(), p.ub.clone(), Instant::now(), 1.0, RelaxationMode::default()).unwrap();
        let mut root = s.tree.pop_batch(1).remove(0);
        root.bound = 7.0;
        s.process(outcome(root, Verdict::Closed { unresolved: false }, f64::INFINITY));
        assert_eq!(s.global_bound(), 7.0);
    }

    /// A constant objective bounds every node: a root whose relaxation came out a little below
    /// the constant (an interior-point solver's accuracy) leaves the global bound at the
    /// constant, while the same node of a real objective keeps its own bound.
    #[test]
    fn a_constant_objective_is_a_bound_of_every_node() {
        let mut m = Model::new("feasibility");
        let x = m.add_var(VarSpec::integer(0.0, 10.0).named("x")).unwrap();
        m.add(mico_dsl::LinearConstraint::leq(2.0 * x, 7.0)).unwrap();
        m.minimize(3.0).unwrap();
        let constant = Problem::from_form(&lower(&m, &LowerOptions::default()).unwrap().form, 1e-6).unwrap();
        assert!(constant.objective_is_constant());
        let real = problem();
        assert!(!real.objective_is_constant());
        let opts = SolveOptions::default();
        for (p, expected) in [(&constant, 3.0), (&real, 3.0 - 1e-8)] {
            let mut s =
                Search::new(p, &opts, p.lb.clone(), p.ub.clone(), Instant::now(), 1.0, RelaxationMode::default())
                    .unwrap();
            let mut root = s.tree.pop_batch(1).remove(0);
            root.bound = 3.0 - 1e-8;
            s.tree.push(root);
            assert_eq!(s.global_bound(), expected);
        }
    }

    /// Rounding runs at every node while the incumbent's gap to the global bound (which takes in
    /// the bounds of the batch being planned) exceeds `ROUNDING_GAP`, every 20th node, and at
    /// every third depth while there is no incumbent.
    #[test]
    fn rounding_runs_at_every_node_while_the_gap_is_wide() {
        let p = problem();
        let opts = SolveOptions::default();
        let mut s =
            Search::new(&p, &opts, p.lb.clone(), p.ub.clone(), Instant::now(), 1.0, RelaxationMode::default()).unwrap();
        let root = s.tree.pop_batch(1).remove(0);
        let inf = f64::INFINITY;
        assert!(s.plan(&root, 0, inf).rounding && s.plan(&root, 0, inf).diving, "the root runs them all");
        let change = |ub: f64| vec![super::super::tree::BoundChange { col: 0, lb: 0.0, ub }];
        let child = root.child(1, change(5.0), 0.0, None);
        let grandchild = child.child(2, change(4.0), 0.0, None);
        let deep = grandchild.child(3, change(3.0), 0.0, None);
        assert_eq!(deep.depth, 3);
        s.nodes = 1; // k = nodes + index: 1, not a multiple of 20
                     // no incumbent: every third depth
        assert!(!s.plan(&child, 0, inf).rounding && !s.plan(&grandchild, 0, inf).rounding);
        assert!(s.plan(&deep, 0, inf).rounding);
        // an incumbent of 100 over a bound of 98 (2%): every node; over 99.5 (0.5%): every 20th
        s.incumbent = Some(Candidate { value: 100.0, x: vec![0.0], source: "test" });
        assert!(s.plan(&child, 0, 98.0).rounding && s.plan(&grandchild, 0, 98.0).rounding);
        assert!(!s.plan(&child, 0, 99.5).rounding && !s.plan(&deep, 0, 99.5).rounding);
        assert!(s.plan(&child, 19, 99.5).rounding, "the 20th node");
        // the bound of the nodes still in the tree (or closed) counts as well as the batch's
        s.closed_lb = 98.0;
        assert!(s.plan(&child, 0, 99.5).rounding);
        s.closed_lb = inf;
        // relative to max(1, |incumbent|): an incumbent of 0.5 over a bound of 0.493 is not far
        // (0.007 < 0.01), though it would be relative to 0.5 alone (0.007 > 0.005)
        s.incumbent = Some(Candidate { value: 0.5, x: vec![0.0], source: "test" });
        assert!(!s.plan(&child, 0, 0.493).rounding);
        assert!(s.plan(&child, 0, 0.48).rounding);
    }

    /// Strong branching stops once more than half of at least 16 children bounded nothing above
    /// their node, and only with the setting on.
    #[test]
    fn strong_branching_stops_when_most_capped_children_bound_nothing() {
        let p = problem();
        let on = SolveOptions::default();
        let off = SolveOptions {
            bnb: crate::BnbSettings { adaptive_strong_branching: false, ..crate::BnbSettings::default() },
            ..SolveOptions::default()
        };
        let cases = [(&on, 16, 31, true), (&on, 15, 16, false), (&on, 16, 32, false), (&off, 40, 40, false)];
        for (opts, uninformative, strong, stops) in cases {
            let mut s =
                Search::new(&p, opts, p.lb.clone(), p.ub.clone(), Instant::now(), 1.0, RelaxationMode::default())
                    .unwrap();
            assert_eq!(s.strong_candidates(), 8);
            s.stats.uninformative = uninformative;
            s.stats.strong = strong;
            s.review_strong_branching();
            assert_eq!(s.strong_candidates(), if stops { 0 } else { 8 }, "{uninformative} of {strong}");
            // once stopped, it stays stopped
            s.stats.strong += 1000;
            s.review_strong_branching();
            assert_eq!(s.strong_candidates(), if stops { 0 } else { 8 });
        }
    }
}
