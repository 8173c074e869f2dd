//! Options common to every backend, and each backend's own settings (plain data, always
//! compiled, so a program can carry them whatever features are on).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// A snapshot of a running solve, for progress callbacks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Progress {
    /// Nodes processed.
    pub nodes: u64,
    /// Open nodes.
    pub open: u64,
    /// Best objective found (model sense), if any.
    pub incumbent: Option<f64>,
    /// Best proven bound (model sense).
    pub bound: Option<f64>,
    /// Seconds since the start.
    pub seconds: f64,
}

/// A progress callback; called from the solving thread, so keep it cheap.
pub type ProgressCallback = Arc<dyn Fn(&Progress) + Send + Sync>;

/// Settings of the HiGHS backend's outer approximation of the quadratic cost.
#[derive(Clone, Debug, PartialEq)]
pub struct HighsSettings {
    /// Tangent cuts per square placed before the first solve, spaced geometrically around zero.
    pub initial_cuts: usize,
    /// Smallest magnitude of the geometric cut spacing, relative to the square's range.
    pub smallest_cut_scale: f64,
    /// Largest number of outer-approximation rounds (solve, add cuts at the incumbent, solve).
    pub max_oa_rounds: usize,
    /// Send a continuous QP (and, in the outer approximation of a MIQP, each fixed-integer QP)
    /// to HiGHS's own QP solver rather than linearising it. HiGHS's active-set solver is capped
    /// at 10 iterations per row and column; a continuous QP it leaves unsolved is then
    /// linearised after all, and the report's notes say so.
    pub native_qp: bool,
}

/// Most threads a solve may ask for ([`SolveOptions::threads`]): HiGHS starts one OS thread per
/// thread asked for, so a mistyped count would stall the machine before any message.
pub const MAX_THREADS: usize = 256;

impl Default for HighsSettings {
    fn default() -> Self {
        HighsSettings { initial_cuts: 8, smallest_cut_scale: 1e-4, max_oa_rounds: 30, native_qp: true }
    }
}

/// How the branch-and-bound picks a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Branching {
    /// The integer column farthest from integrality.
    MostFractional,
    /// Pseudocosts, initialised by capped strong branching.
    #[default]
    Pseudocost,
    /// Exactly-one groups branched as groups (halves of the group), columns otherwise.
    Sos1Groups,
}

/// How the branch-and-bound picks the next node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum NodeSelection {
    /// Depth-first until a first incumbent, then best-bound with plunging.
    #[default]
    DepthThenBestBound,
    /// Plain best-bound.
    BestBound,
}

/// Settings of the branch-and-bound backend.
#[derive(Clone, Debug, PartialEq)]
pub struct BnbSettings {
    /// Branching rule.
    pub branching: Branching,
    /// Node selection.
    pub node_selection: NodeSelection,
    /// Strong-branching candidates evaluated at most per node while pseudocosts initialise.
    pub strong_branching_candidates: usize,
    /// Interior-point iterations at most per strong-branching child (`None`: solved to
    /// Clarabel's tolerances). Any iterate gives a valid bound, so a capped child only ranks
    /// the candidate by a weaker bound; node relaxations themselves are never capped.
    /// `Some(0)` stops every child at Clarabel's starting point (the CLI's
    /// `--strong-branching-iterations 0` means `None` instead). The cap is checked before
    /// Clarabel's own termination test, so a child that would converge at exactly the cap is
    /// reported as capped (its bound stays valid).
    pub strong_branching_iterations: Option<u32>,
    /// Stop strong branching for the rest of the search once at least 16 of its children
    /// stopped at their iteration cap with no bound above their node's and they are more than
    /// half of all its children, i.e. when capped children rank nothing. Pseudocosts then come
    /// from the nodes alone. Such children never record a pseudocost, whatever this setting: with
    /// it off, their columns are strong-branched again at later nodes. On the planner's scenes
    /// most capped children are like that (111 of 116 on the 2-finger rotation); on MIPLIB's
    /// flugpl and egout none are, and strong branching stays on; on bell5 it stops after 3
    /// nodes, and 30 s end at gap 6.5e-5 against 2.0e-3 without the stop (BENCHMARKS.md).
    pub adaptive_strong_branching: bool,
    /// Run rounding + fixed-integer QP and diving heuristics.
    pub heuristics: bool,
    /// Tolerance on integrality.
    pub integrality_tol: f64,
    /// Log a line every this many nodes (when verbose).
    pub log_every_nodes: u64,
    /// Log a line at least this often (when verbose).
    pub log_every_seconds: f64,
    /// Move every on/off square of the objective (`SquareTerm::on`, with a binary switch) into
    /// a perspective cone `s² ≤ t·z` (see the backend's documentation): the same optimum, a
    /// tighter relaxation.
    pub perspective: bool,
    /// Run the level dive at the root (with `heuristics`): one relaxation per branching-priority
    /// level, the level's decisions fixed by propagation in between (see the backend's
    /// documentation). Off, the root runs rounding and the fractional dive only.
    pub level_dive: bool,
    /// Run the root's fractional dive also when the level dive found a point. Off (the default),
    /// it runs only when the level dive found none: on the planner's scenes the fractional dive
    /// took 24–68% of the search's time, and after a level dive's point it did not
    /// pay. The 2-finger rotation takes 0.76 s without it against 1.49 s with it (the same
    /// tree); on the tool slide it improves the level dive's point, yet the search is faster
    /// without it (0.77 s against 1.35 s; BENCHMARKS.md). Dives deeper in the tree are not
    /// affected.
    pub dive_after_level_dive: bool,
    /// When the level dive's point lost more bound in its last level than in all the levels
    /// before it (the last level's decisions were ties the relaxation could not settle), run the
    /// fractional dive over that level again, from the box and point before it, and keep the
    /// better point (see the backend's documentation). On the planner's 2-finger rotation it
    /// finds the optimum at the root, and the tree takes 15 nodes instead of 30 (in the same
    /// time: the dive costs what the nodes saved; BENCHMARKS.md, "Coefficient tightening").
    pub last_level_dive: bool,
    /// Narrow each node's open integer columns by their reduced costs against the incumbent
    /// (the reduced-cost fixing of MILP solvers, from the node's Lagrangian bound; see the
    /// backend's documentation): the same optimum, fewer nodes.
    pub reduced_cost_tightening: bool,
    /// Probe every open binary at the root: each value propagated on its own, a value whose
    /// propagation fails fixes the binary to the other, and otherwise every column keeps the
    /// union of the two propagated ranges (see the backend's documentation): the same optimum, a
    /// tighter root box. On the planner's scenes the trees shrink (the tool pivot 71 → 23 nodes,
    /// the triangle 57 → 13; BENCHMARKS.md, "Root probing").
    pub probing: bool,
    /// Shrink the binary coefficients of one-sided rows to the root box (after propagation and
    /// probing): a big-M row `x − M·z ≤ 0` whose `x` the root box bounds by `U < M` becomes
    /// `x − U·z ≤ 0` (see the backend's documentation). The same integer-feasible points, a
    /// tighter relaxation.
    pub coefficient_tightening: bool,
    /// Add implied-bound cuts from root probing (`x ≤ u0 + (u1 − u0)·z` and its lower twin, from
    /// a binary's two probed boxes) where the root relaxation violates them, for at most 3
    /// rounds of at most 200 cuts (see the backend's documentation). Needs `probing`. Off by
    /// default: on the planner's scenes it shrinks some trees (the 2-finger block pivot, the
    /// triangle, the sagittal wall) and grows others (the tool pivot, the transverse wall), and
    /// no T = 5 scene crosses under 0.2 s (BENCHMARKS.md, "Coefficient tightening").
    pub implied_bound_cuts: bool,
    /// Add complemented mixed-integer rounding (c-MIR) cuts at the root: rows aggregated along
    /// continuous columns that sit strictly inside their bounds, bounds substituted, rounded with
    /// the best of a few divisors (see the backend's documentation). At most 30 per round for at
    /// most 6 rounds, stopping when a round raises the root value by under 0.1%. On by default: on
    /// the MIPLIB instances of `tests/data` every tree but flugpl's shrinks or stays (egout 46 → 2
    /// nodes, lseu 12775 → 1677, bell5 12062 → 4281, p0548 decided in 7.4 s instead of undecided at
    /// 30 s, flugpl 73 → 87). The planner keeps them on
    /// (`mico_contact::planner::planner_bnb_settings`: they halve the transverse wall's tree at
    /// T = 10 and cost each T = 5 scene of the problem set at most 0.09 s).
    pub mir_cuts: bool,
    /// Drop from the node QPs the inequality row sides that hold over the root's QP box (the
    /// model's bounds on continuous columns, the root's propagated box on integer ones): 11–39%
    /// of the planner's inequality sides, most of them on the tool pivot made so by probing and
    /// coefficient tightening (see the backend's documentation). Every node's relaxation has the same optimum, with fewer rows to factor;
    /// candidate points are still checked against every row. Off by default: an interior-point
    /// solver's point on a non-unique optimal face depends on the redundant rows too, so the
    /// trees change, and on the planner's 2-finger rotation the last-level dive then misses the
    /// optimum at the root (15 → 23 nodes; BENCHMARKS.md, "Redundant row sides").
    pub drop_redundant_rows: bool,
    /// Give each node's QP the node's whole propagated box, continuous columns included, not only
    /// its integer bounds. Propagation and root probing derive every such bound from the rows
    /// and integrality, so no integer-feasible point of the node is cut off, and the relaxation
    /// is at least as tight (tighter where probing's bounds, valid only at integer points, bite).
    /// Off by default in the library, where it was not measured to pay; on in the planner
    /// (`mico_contact::planner::planner_bnb_settings`), whose T = 10 wall scenes take 349 → 241
    /// and 170 → 139 nodes with it and the reduction below (BENCHMARKS.md, "Node QPs over the
    /// propagated box, reduced").
    pub propagated_qp_box: bool,
    /// Build each node's QP over its open columns only, the fixed ones substituted, and without
    /// the inequality sides its box cannot reach (a big-M side whose binary is fixed loose):
    /// the same relaxation optimum over the box with fewer rows and columns to factor, at the
    /// price of a solver built per node ([`crate::bnb::RelaxationMode::Reduce`]). On in the
    /// planner, where it saves 18% of the time of the T = 10 wall scenes' trees. Off by
    /// default in the library: where the optimum of a node QP is not unique, the interior-point
    /// point depends on the rows left out (it sits nearer the middle of the optimal face), and
    /// on a generated 10×5 region instance most-fractional branching then took 277,863 nodes
    /// instead of 259, SOS1-group branching 3538 instead of 243 (BENCHMARKS.md, same section).
    pub node_reduction: bool,
    /// Let Clarabel refine each KKT solve of the node QPs iteratively (Clarabel's own default).
    /// Off by default: a node's bound comes from its multipliers by weak duality, with the
    /// residual bounded over the node's box ([`crate::bnb`]), so it does not rest on the
    /// accuracy of the linear solves, and the refinement's extra triangular solves and
    /// matrix products cost 35–45% of the planner's time while the interior-point
    /// iteration counts stay the same (the 2-finger rotation 556 iterations with it, 554
    /// without; BENCHMARKS.md, "Clarabel's iterative refinement").
    pub iterative_refinement: bool,
    /// Bound each node, before its relaxation, by its parent's multipliers over its own
    /// propagated box (the weak-duality minorant behind the parent's bound holds for any box),
    /// and close it without the relaxation when that reaches the incumbent (see the backend's
    /// documentation). The same optimum; on the planner's T = 5 scenes 0–17% fewer
    /// interior-point iterations (the 2-finger block pivot 800 → 664, 7 of its 43 nodes closed
    /// so), at T = 10 2–7% (BENCHMARKS.md, "The parent's dual bound").
    pub parent_dual_bounds: bool,
    /// In a fractional dive, after a step that left the bound flat (risen by at most 1e-6 of
    /// it), fix twice as many columns at the next step (the pick and the next least fractional
    /// ones of its priority level), kept only when the bound stays flat, else back to the
    /// single pick (see the backend's documentation). On the planner's 2-finger rotation the
    /// last-level dive takes 9 relaxations instead of 20 and finds the same point (533 → 386
    /// interior-point iterations, the same 15-node tree); the other T = 5 scenes and MIPLIB's
    /// trees are unchanged (BENCHMARKS.md, "Flat-bound batches in the dive").
    pub flat_dive_batches: bool,
}

impl Default for BnbSettings {
    fn default() -> Self {
        BnbSettings {
            branching: Branching::default(),
            node_selection: NodeSelection::default(),
            strong_branching_candidates: 8,
            strong_branching_iterations: Some(8),
            adaptive_strong_branching: true,
            heuristics: true,
            integrality_tol: 1e-6,
            log_every_nodes: 100,
            log_every_seconds: 1.0,
            perspective: true,
            level_dive: true,
            dive_after_level_dive: false,
            last_level_dive: true,
            flat_dive_batches: true,
            reduced_cost_tightening: true,
            probing: true,
            coefficient_tightening: true,
            implied_bound_cuts: false,
            mir_cuts: true,
            drop_redundant_rows: false,
            propagated_qp_box: false,
            node_reduction: false,
            iterative_refinement: false,
            parent_dual_bounds: true,
        }
    }
}

/// The default relative gap of every solve, [`SolveOptions::rel_gap`], and of the command line's
/// `--gap`: 1e-4, the default of HiGHS (`mip_rel_gap`) and Gurobi (`MIPGap`), so that "optimal"
/// means what it means in those solvers. A solve proves its point within this fraction of the
/// optimum and reports the bound it proved; ask for less (e.g. 1e-6) where a comparison needs it.
pub const DEFAULT_REL_GAP: f64 = 1e-4;

/// Options of one solve.
#[derive(Clone)]
pub struct SolveOptions {
    /// Wall-clock limit.
    pub time_limit: Option<Duration>,
    /// Relative gap at which a solve stops as optimal: `(incumbent − bound)/max(|incumbent|, 1e-10)`,
    /// in `[0, 1)` (default [`DEFAULT_REL_GAP`]).
    pub rel_gap: f64,
    /// Absolute gap at which a solve stops as optimal.
    pub abs_gap: f64,
    /// Node limit.
    pub node_limit: Option<u64>,
    /// Worker threads (1 is deterministic), at most [`MAX_THREADS`].
    pub threads: usize,
    /// Print a solver log to stderr.
    pub verbose: bool,
    /// Called as the solve proceeds.
    pub progress: Option<ProgressCallback>,
    /// A starting point: one value per model variable (the first `model_columns` columns).
    /// `bnb` fixes the model's columns at it and completes the generated ones; when that box is
    /// infeasible (a point that meets equality rows only to the tolerance), it fixes the start's
    /// integer values alone and solves for the rest.
    pub start: Option<Vec<f64>>,
    /// Feasibility tolerance on rows and bounds.
    pub feasibility_tol: f64,
    /// HiGHS backend settings.
    pub highs: HighsSettings,
    /// Branch-and-bound settings.
    pub bnb: BnbSettings,
    /// A stop signal another thread may raise: once it holds `true` the solve stops as it does
    /// at its time limit (keeping its incumbent and bound) and reports
    /// [`crate::Status::Interrupted`]. The race ([`crate::BackendKind::Race`]) stops its losers
    /// with it.
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Incumbents shared with other solves of the same form running at once (the race gives
    /// its entrants one): the solve publishes feasible points it finds and adopts a published
    /// one that beats its own (which points and when: [`crate::exchange`]). Ignored when the
    /// exchange serves another form.
    pub exchange: Option<Arc<crate::exchange::IncumbentExchange>>,
}

impl SolveOptions {
    /// [`SolveOptions::exchange`] when it serves `form`, the only exchange a solve of `form`
    /// may publish to or adopt from.
    pub fn exchange_for(&self, form: &mico_dsl::StandardForm) -> Option<Arc<crate::exchange::IncumbentExchange>> {
        self.exchange.clone().filter(|e| e.serves(form))
    }

    /// True once [`SolveOptions::interrupt`] was raised.
    pub fn interrupted(&self) -> bool {
        self.interrupt.as_ref().is_some_and(|f| f.load(Ordering::Relaxed))
    }
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            time_limit: None,
            rel_gap: DEFAULT_REL_GAP,
            abs_gap: 1e-9,
            node_limit: None,
            threads: 1,
            verbose: false,
            progress: None,
            start: None,
            feasibility_tol: 1e-7,
            highs: HighsSettings::default(),
            bnb: BnbSettings::default(),
            interrupt: None,
            exchange: None,
        }
    }
}

impl std::fmt::Debug for SolveOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SolveOptions")
            .field("time_limit", &self.time_limit)
            .field("rel_gap", &self.rel_gap)
            .field("abs_gap", &self.abs_gap)
            .field("node_limit", &self.node_limit)
            .field("threads", &self.threads)
            .field("verbose", &self.verbose)
            .field("progress", &self.progress.as_ref().map(|_| "<callback>"))
            .field("start", &self.start.as_ref().map(|s| s.len()))
            .field("feasibility_tol", &self.feasibility_tol)
            .field("highs", &self.highs)
            .field("bnb", &self.bnb)
            .field("interrupt", &self.interrupt.as_ref().map(|f| f.load(Ordering::Relaxed)))
            .field("exchange", &self.exchange.as_ref().map(|e| e.generation()))
            .finish()
    }
}

impl SolveOptions {
    /// Checks values a user can set.
    pub fn validate(&self) -> Result<(), crate::BackendError> {
        let bad = |option, value: String, expected| Err(crate::BackendError::InvalidOption { option, value, expected });
        // at a relative gap of 1 any feasible point of a non-negative objective counts as optimal
        if !(self.rel_gap >= 0.0 && self.rel_gap < 1.0) {
            return bad("rel_gap", self.rel_gap.to_string(), "a number in [0, 1)");
        }
        if !(self.abs_gap >= 0.0 && self.abs_gap.is_finite()) {
            return bad("abs_gap", self.abs_gap.to_string(), "a finite number >= 0");
        }
        if !(1..=MAX_THREADS).contains(&self.threads) {
            return bad("threads", self.threads.to_string(), "between 1 and 256");
        }
        if !(self.feasibility_tol > 0.0 && self.feasibility_tol < 1.0) {
            return bad("feasibility_tol", self.feasibility_tol.to_string(), "a number in (0, 1)");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rejects(opts: SolveOptions, option: &str) {
        match opts.validate() {
            Err(crate::BackendError::InvalidOption { option: o, .. }) => assert_eq!(o, option),
            other => panic!("{option}: {other:?}"),
        }
    }

    #[test]
    fn gaps_of_one_or_more_and_absurd_thread_counts_are_rejected() {
        assert!(SolveOptions::default().validate().is_ok());
        // at a relative gap of 1 any feasible point would be reported optimal
        rejects(SolveOptions { rel_gap: 1.0, ..SolveOptions::default() }, "rel_gap");
        rejects(SolveOptions { rel_gap: 2.0, ..SolveOptions::default() }, "rel_gap");
        rejects(SolveOptions { rel_gap: f64::NAN, ..SolveOptions::default() }, "rel_gap");
        assert!(SolveOptions { rel_gap: 0.5, ..SolveOptions::default() }.validate().is_ok());
        rejects(SolveOptions { threads: 0, ..SolveOptions::default() }, "threads");
        rejects(SolveOptions { threads: MAX_THREADS + 1, ..SolveOptions::default() }, "threads");
        assert!(SolveOptions { threads: MAX_THREADS, ..SolveOptions::default() }.validate().is_ok());
        let e = SolveOptions { threads: 100_000, ..SolveOptions::default() }.validate().unwrap_err();
        assert!(e.to_string().contains(&MAX_THREADS.to_string()), "{e}");
    }
}
