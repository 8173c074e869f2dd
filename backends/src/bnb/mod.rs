//! The branch-and-bound backend (`bnb`): this project's own exact MIQP solver over Clarabel QP
//! relaxations.
//!
//! ```text
//! StandardForm ─► Problem (validated; integer bounds rounded)          problem.rs
//!              ─► root propagation (rows, exactly-one groups)          presolve.rs
//!              ─► root probing (each open binary at 0 and at 1)        probing.rs
//!              ─► binary coefficients shrunk to the root box           coefficients.rs
//!              ─► on/off squares into perspective cones                perspective.rs
//!              ─► root cut loop (opt-in): implied-bound cuts,          root_cuts.rs, implied_bounds.rs
//!                  c-MIR cuts over aggregated rows                     mir.rs
//!              ─► row sides redundant over the root's QP box (opt-in)  redundant_rows.rs
//!              ─► Search: select a batch of nodes                      search.rs, tree.rs
//!                   └► per worker: path → propagation → Clarabel QP    evaluate.rs, relaxation.rs
//!                      → valid dual bound → reduced-cost tightening    bound.rs, reduced_cost.rs
//!                      → heuristics → branching                        heuristics.rs, branching.rs
//!                        (the root also runs the level dive)           level_dive.rs
//!                 (rayon over workers when threads > 1)                parallel.rs
//!              ─► final polish, after root cuts: the incumbent's       polish.rs
//!                  assignment solved over the model's rows alone
//!              ─► SolveReport (incumbent, bound, nodes, notes)         this file, log.rs
//! ```
//!
//! Every bound the search uses comes from the dual side (see [Bounds](self#bounds)): the
//! Lagrangian of the rows with Clarabel's multipliers, with the reduced-cost residual bounded
//! over the node's propagated box, so an inexact solve weakens a bound but never invalidates
//! it. Infeasibility is only reported when proved: by propagation, by a certificate, or by an
//! exhausted tree with no incumbent and no unresolved node.
//!
//! # Bounds
//!
//! For multipliers `z` (clamped into the dual cone), any point `x̂` and the residual
//! `r = Px̂ + q + Σ_k σ_k z_k a_k`, weak duality and convexity give
//! `f* ≥ c₀ − ½x̂ᵀPx̂ − Σ_k σ_k z_k b_k + Σ_j min(r_j l_j, r_j u_j)` over the node's box
//! (the derivation is in the private `bound` module). Where the needed side of a column's box
//! is infinite even after propagation, `x̂` is moved to zero the residual of columns with
//! curvature (exact), and a column without curvature is accepted only when its residual is
//! below `1e-8` relative to the size of its terms; every report's notes say how often that
//! happened and how often a bound was unavailable (the node then keeps its parent's bound).
//!
//! Clarabel's `PrimalInfeasible` prunes a node; `AlmostPrimalInfeasible` prunes only when the
//! certificate passes our own Farkas check on the node's box, and is otherwise treated like a
//! failed solve (branched further; at a leaf the node is *unresolved*, which forbids an
//! `Infeasible` answer and keeps its bound in the global bound).
//!
//! # Design decisions and their measurements
//!
//! Measured with `cargo bench -p mico-backends --no-default-features --features clarabel
//! --bench bnb` (release build, a 2-core machine shared with other builds, so ±15%):
//!
//! - **One solver per worker, `b` updated in place.** One node relaxation (propagation, QP,
//!   bound) on the planner-like `regions` instances takes 0.29 / 0.63 / 1.27 / 2.8 / 6.0 ms at
//!   40 / 80 / 160 / 320 / 640 columns, against 0.36 / 0.78 / 1.52 / 3.1 / 6.8 ms when the
//!   Clarabel solver is rebuilt for every node: updating in place is 11–20% faster (the saved
//!   part is Clarabel's setup: equilibration, KKT assembly, symbolic factorisation), so it is
//!   what the backend does ([`RelaxationMode::UpdateInPlace`]). (These figures were taken
//!   with Clarabel's iterative refinement on, before the next item.)
//! - **Clarabel's iterative refinement off** ([`crate::BnbSettings::iterative_refinement`]).
//!   A node's bound comes from its multipliers by weak duality, with the residual bounded over
//!   the node's box (see "Bounds" above), so it does not rest on how accurately each KKT
//!   system is solved; the interior-point method still converges in the same number of
//!   iterations (the 2-finger rotation: 556 with refinement, 554 without). The refinement's
//!   extra triangular solves and matrix products were 35–45% of the planner's time: `bnb`
//!   alone, medians of 5 measured twice, the 2-finger block pivot 0.46 → 0.28 s, the rotation
//!   0.39 → 0.23 s, the tool pivot 0.14 → 0.085 s, the triangle 0.155 → 0.087 s, each with the
//!   same tree; at T = 10 the transverse wall 9.98 → 5.79 s (441 nodes both), the sagittal wall
//!   23.2 → 10.6 s (884 → 737 nodes); on MIPLIB every instance keeps its optimum
//!   (BENCHMARKS.md, "Clarabel's iterative refinement").
//! - **Node throughput** (most-fractional, best-bound, heuristics off): about 3000 / 1500 / 680 /
//!   315 / 130 nodes/s at those sizes, i.e. a node costs about one relaxation; the tree's own
//!   work (paths, propagation, bounds, selection) and the deeper nodes' extra iterations add at most
//!   about 25% to the node time (perf: ~95% of a search's time is inside Clarabel).
//! - **Branching default: pseudocost** (initialised by capped strong branching). Over 15
//!   instances (planner-like region paths, cardinality portfolios, flugpl, egout, lseu, bell5;
//!   10 s limit) it solved 13 against 10 for most-fractional and SOS1-group branching, with a
//!   shifted geometric mean of 0.28 s against 0.8–0.9 s; on weak big-M formulations
//!   most-fractional and group branching can need 100× more nodes.
//! - **Perspective cones** ([`crate::BnbSettings::perspective`], on by default): each on/off
//!   square `w·s²` of a binary `z` becomes `w·t` with `s² ≤ t·z`, a rotated second-order cone
//!   in the node QP (Clarabel solves it as a conic program), so a fractional `z` pays `s²/z`.
//!   On the planner's 2-finger rotation the root bound rises from −1143.8 to −1130.5 (the
//!   optimum is −1130.24; HiGHS's MILP root with its perspective tangent cuts: −1134.3), and
//!   the 2-finger block lift is decided at the root (1 node instead of 10). Over the problem
//!   set the decided scenes took 21.0 s in all against 27.7 s without (BENCHMARKS.md).
//! - **The level dive at the root** ([`crate::BnbSettings::level_dive`], on by default): one
//!   relaxation per branching-priority level, the level's decisions fixed by propagation in
//!   between (`level_dive.rs`). The 2-finger block lift's root relaxation splits each finger
//!   0.5/0.5 between two facets; the fractional dive took 27 relaxations to its optimal plan
//!   (when it fixed only columns within 1e-3 of an integer with its pick), the level dive
//!   takes 3, and the lift is decided in 0.10 s instead of 0.45 s (medians of 5, BENCHMARKS.md,
//!   "The level dive"). Where it finds nothing it costs at most one relaxation per level. A
//!   decision whose every choice propagation refutes sends the fixing back to the decision
//!   before (at most `MAX_BACKTRACKS` = 32 times per level, propagations only): after root
//!   probing that is what lets it find its point on the 2-finger rotation and block pivot.
//!   When the point lost more bound in the last level than in all the levels before it, the
//!   fractional dive settles that level again from the box before it
//!   ([`crate::BnbSettings::last_level_dive`], on by default). On the 2-finger rotation the
//!   facet level keeps the bound (−1130.24 against the root's −1130.46) and the McCormick cells
//!   lose 3.3 (−1126.93); the dive finds the optimum −1130.24 at the root, and
//!   the tree takes 15 nodes instead of 30, in the same time.
//! - **The root's fractional dive only when the level dive found nothing**
//!   ([`crate::BnbSettings::dive_after_level_dive`], off by default). On the planner's scenes
//!   the fractional dive took 24–68% of the search, and after a level dive's point it did not
//!   pay: skipped there, the 2-finger rotation takes 0.76 s instead of 1.49 s with the same
//!   tree, the tool slide 0.77 s instead of 1.35 s. Its steps fix every open integer column
//!   within 0.1 of an integer together with its pick (BENCHMARKS.md, "The root's fractional
//!   dive").
//! - **Reduced-cost tightening** ([`crate::BnbSettings::reduced_cost_tightening`], on by
//!   default): a node's bound is `β = C + Σ_j min(r_j l_j, r_j u_j)` over its box, so a feasible
//!   point with `x_j = l_j + k` costs at least `β + r_j k` when `r_j > 0` (and one with
//!   `x_j = u_j − k` at least `β + |r_j| k` when `r_j < 0`); an open integer column is narrowed to the
//!   steps that can still beat the incumbent by more than the gap, the change is propagated and
//!   inherited by the children, and the part cut away keeps its bound in the global bound (it
//!   is not infeasible, only not improving). The relaxation is solved again only when the point
//!   left the narrowed box or came from a failed solve. On the planner's 2-finger block pivot
//!   `bnb` needs 23 nodes instead of 56, on the 2-finger rotation 26 instead of 78, with the
//!   same optima (BENCHMARKS.md, "Reduced-cost tightening"); where the incumbent comes late
//!   (the tool pivot, the tool slide, the triangle, measured before root probing) it does not
//!   fire.
//! - **The parent's dual bound over each child's box** ([`crate::BnbSettings::parent_dual_bounds`],
//!   on by default; `parent_bound.rs`): the weak-duality minorant `K + rᵀx` behind a node's
//!   bound holds wherever the rows do, so over a child's box, after the child's branching change
//!   is propagated, it bounds the child before its relaxation, and the child closes without one
//!   when that reaches the incumbent. It catches what reduced-cost tightening at the parent
//!   cannot see: the other columns that propagation narrows with the branched one. On the
//!   2-finger block pivot 7 of 43 nodes close so (the siblings of the plunge through the
//!   McCormick cells: 800 → 664 interior-point iterations, 0.31 → 0.26 s), on the other T = 5
//!   scenes 0–1 (0–17% fewer iterations), on the T = 10 walls 15 and 6; on MIPLIB flugpl 8,
//!   lseu 11, p0548 8, bell5 70, every optimum the known one (BENCHMARKS.md, "The parent's
//!   dual bound").
//! - **Root probing** ([`crate::BnbSettings::probing`], on by default): every open binary is
//!   propagated at 0 and at 1 on its own (`probing.rs`); a failing value fixes it, both failing
//!   prove infeasibility, otherwise each column keeps the union of the two ranges. It costs two
//!   seeded propagations per binary and round (at most 0.027 s on the planner's scenes), and the
//!   root box it leaves is what every node, bound, cone range and heuristic starts from. Over
//!   the planner's 8 feasible T = 5 scenes `bnb` needs 118 nodes instead of 238 (the tool pivot 23
//!   instead of 71, the triangle 13 instead of 57, the rotation 13 instead of 24). Three of the
//!   four 1-finger scenes the paper calls infeasible are proved so by probing alone, and the
//!   fourth (the block pivot) at the root, in 1 node instead of 17 (BENCHMARKS.md, "Root
//!   probing").
//! - **Coefficient tightening** ([`crate::BnbSettings::coefficient_tightening`], on by
//!   default): after probing, each open binary's coefficient in a one-sided row shrinks until the
//!   row is just redundant, over the root box, at the binary's slack value
//!   (`coefficients.rs`): a big-M row `x − M·z ≤ 0` whose `x` the root box bounds by `U < M`
//!   becomes `x − U·z ≤ 0`. The model's M comes from the declared bounds; this one from the
//!   bounds propagation and probing proved. Every integer point of the root box keeps its
//!   feasibility, so the optimum is the same. On the planner's scenes it shrinks 11–188
//!   coefficients per scene; the tool pivot's root bound rises from −242.1 to −170.5 (optimum
//!   −18.16), the tool slide's and the block slide's reach their optimum (−405.11). `bnb` alone,
//!   medians of 5: the tool pivot 0.29–0.34 → 0.15 s, the tool slide 0.16 → 0.06–0.09 s, the
//!   triangle 0.28–0.30 → 0.16 s, the block pivot 0.52 → 0.48 s; on MIPLIB, egout 1282 → 46
//!   nodes (BENCHMARKS.md, "Coefficient tightening"). A coefficient is not shrunk to under
//!   `MIN_KEPT` = 1e-6 of itself: rows that held at both values up to rounding got
//!   coefficients of 1e-9, and leaf relaxations of the triangle with a small cost failed.
//! - **Implied-bound cuts** ([`crate::BnbSettings::implied_bound_cuts`], off by default):
//!   probing's two boxes of a binary `z` give `x ≤ u0 + (u1 − u0)·z` and `x ≥ l0 + (l1 − l0)·z`
//!   for every continuous column whose ends differ (`implied_bounds.rs`); the root relaxation is
//!   solved and the ones it violates are added, at most 200 per round for at most 3 rounds. On
//!   the planner's scenes this shrinks some trees (the 2-finger block pivot 43 → 27 nodes, the
//!   rotation 15 → 7, the triangle 9 → 3, the sagittal wall at T = 10 884 → 316) and grows others
//!   (the tool pivot 17 → 23 nodes, 0.14 → 0.41 s; the transverse wall 441 → 682), so it is off
//!   (BENCHMARKS.md, "Coefficient tightening").
//! - **c-MIR cuts at the root** ([`crate::BnbSettings::mir_cuts`], on by default, and on the
//!   planner since 2026-12-25): rows aggregated along continuous columns strictly inside their
//!   bounds (simple, or variable bounds `x ≤ u₀ + (u₁ − u₀)·z` from root probing), each continuous
//!   column replaced by the nearer of those bounds, then complemented mixed-integer rounding with
//!   the best of a few divisors (`mir.rs`; the loop is `root_cuts.rs`: at most 30 cuts per round,
//!   at most 6 rounds, until a round raises the root value by under 0.1%). Coefficients that
//!   aggregation cancelled to rounding noise are relaxed away with their bounds, never rounded. On
//!   MIPLIB every tree but flugpl's shrinks or stays (`bnb` alone, release build, one run each:
//!   egout 46 → 2 nodes; lseu 12775 → 1677 nodes, 9.4 → 2.1 s; bell5 12062 → 4281 nodes, 21.7 →
//!   10.8 s; p0548 decided in 7.4 s where it stopped at 30 s with a gap of 0.19; flugpl 73 → 87
//!   nodes, 0.02 s). On the planner's scenes most trees shrink too (the 2-finger block pivot 43 →
//!   35 nodes, the triangle 9 → 5, the sagittal wall at T = 10 884 → 414, 26.2 → 13.3 s). On the
//!   T = 5 scenes the separation's root relaxations and the heavier node QPs cost more than they
//!   save, which kept them off the planner until the node QPs over the reduced propagated box made
//!   that cost small; they now halve the transverse wall's tree at T = 10 (241 → 99 nodes, about
//!   2.2 → 1.1 s) and every T = 5 scene still decides within 0.17 s
//!   (`mico_contact::planner::planner_bnb_settings`; BENCHMARKS.md, "c-MIR cuts back on in the
//!   planner").
//! - **The final polish after root cuts** (`polish.rs`): cut rows cost the interior-point
//!   solves accuracy. On the 2-finger triangle with the force and acceleration terms alone the
//!   search's fixed-integer QP with 30 c-MIR rows returned a point 1.4e-6 (relative) below the
//!   optimum of its own integer assignment and below HiGHS's proven bound, its rows held to
//!   1.1e-9. So when the root added cuts, the incumbent's assignment is solved once more over
//!   the model's rows alone (Clarabel's iterative refinement on), and that point is reported when
//!   it passes the model's check: there 0.0553807356 → 0.0553808131, above HiGHS's bound
//!   0.0553807997. It is one QP per solve, none without cuts (e.g. `--mir-cuts off`), and it
//!   does not run after the time limit. The bound is the search's: the gap may widen by the
//!   polish, never hide.
//! - **Redundant row sides dropped from the node QPs** ([`crate::BnbSettings::drop_redundant_rows`],
//!   off by default): an inequality side that holds over the root's QP box holds over every
//!   node's (`redundant_rows.rs`), so the node QPs can leave it out and keep their optima; the
//!   rows stay in the problem for every feasibility check. 11–39% of the planner's inequality
//!   sides are redundant over the root box (on the tool pivot 320 of 837, 74 without probing and
//!   coefficient tightening). Time per interior-point iteration falls by 0–18% (the tool pivot
//!   17%, the sagittal wall 18%, the rotation 2%, the block pivot within the noise), but an
//!   interior-point point on a non-unique optimal face depends on the redundant rows too, so the
//!   trees change both ways. On the rotation the last-level dive then misses the optimum at the
//!   root (15 → 23 nodes), so it is off (BENCHMARKS.md, "Redundant row sides").
//! - **Node QPs over the propagated box, reduced** ([`crate::BnbSettings::propagated_qp_box`],
//!   [`crate::BnbSettings::node_reduction`]; off in the library, on in the planner). The first
//!   gives continuous columns the node's propagated bounds, root probing's among them (valid at
//!   integer points only, so a tighter relaxation); the second builds each node's QP over its open
//!   columns and the sides its box can reach (`node_reduction.rs`), a fresh solver per node. On the
//!   planner's T = 10 wall scenes the box takes the trees from 349 to 241 and from 170 to 139
//!   nodes, and the reduction then saves 18% of the time on the same trees (about 40% of the row
//!   sides and 20% of the columns left out on average); together 2.31 → 1.65 s and 1.38 → 1.16 s
//!   (`mico solve`, medians of 5, interleaved, 2026-12-25). Off in the library: where a node QP's
//!   optimum is not unique the interior-point point depends on the sides left out, and on a
//!   generated 10×5 region instance most-fractional branching took 277,863 nodes instead of 259
//!   with the reduction (pseudocost branching 393 → 496; BENCHMARKS.md, "Node QPs over the
//!   propagated box, reduced").
//! - **Strong-branching children capped at 8 interior-point iterations**
//!   ([`crate::BnbSettings::strong_branching_iterations`]): the bound formula holds for any
//!   iterate's multipliers, so a capped child is only ranked by a weaker bound. Strong branching
//!   is most of a small tree's solves (132 of 193 on the 2-finger rotation), and a child solved
//!   to the tolerances takes about 15 iterations. Over the decided scenes of the problem set
//!   `bnb` took 12.7 s in all against 16.6 s uncapped (medians of 3, every scene faster or
//!   equal, the same optima; BENCHMARKS.md, "Strong branching on capped solves").
//! - **Strong branching stops when its capped children bound nothing**
//!   ([`crate::BnbSettings::adaptive_strong_branching`]): a capped child whose bound does not
//!   reach its node's records no pseudocost, and once at least 16 children were like that and
//!   they are more than half of all strong-branching children, no node strong-branches again. On the planner's scenes that is most of
//!   them (111 of 116 capped children on the 2-finger rotation); on flugpl and egout none, and
//!   their trees do not change (73 and 1335 nodes). The planner goes further and turns strong
//!   branching off (`mico_contact::planner::planner_bnb_settings`; BENCHMARKS.md, "Strong
//!   branching on the planner").
//! - **Node selection default: depth-first until an incumbent, then best-bound with plunging.**
//!   On the same 15 instances plain best-bound is as fast (0.279 s against 0.278 s geometric
//!   mean). On 5 harder instances stopped at 10 s the plunging search held the better
//!   incumbent on 3 (regions60x4 36.2 against 38.1, lseu 1120 against 1148, bell5 at the
//!   optimum against 8966413.7) and the worse on 2 (regions40x6 51.2 against 43.9, p0548 26267
//!   against 9596): close to a tie, so the existing default stays.
//!
//! # Example
//!
//! ```
//! use mico_backends::{solve_model, BackendKind, SolveOptions, Status};
//! use mico_dsl::{LinearConstraint, LowerOptions, Model, VarSpec};
//! let mut m = Model::new("knap");
//! let x: Vec<_> = (0..4).map(|i| m.add_var(VarSpec::binary().named(format!("x{i}"))).unwrap()).collect();
//! let w = [3.0, 4.0, 5.0, 6.0];
//! let v = [4.0, 5.0, 7.0, 8.0];
//! m.add(LinearConstraint::leq(x.iter().zip(&w).map(|(&xi, &wi)| wi * xi).sum::<mico_dsl::LinExpr>(), 10.0)).unwrap();
//! m.maximize(x.iter().zip(&v).map(|(&xi, &vi)| vi * xi).sum::<mico_dsl::LinExpr>()).unwrap();
//! let r = solve_model(&m, BackendKind::Bnb, &LowerOptions::default(), &SolveOptions::default()).unwrap();
//! assert_eq!(r.status, Status::Optimal);
//! assert!((r.objective.unwrap() - 13.0).abs() < 1e-6);
//! ```

mod bound;
mod branching;
mod coefficients;
mod evaluate;
mod heuristics;
mod implied_bounds;
mod level_dive;
mod log;
mod mir;
mod node_reduction;
mod parallel;
mod parent_bound;
mod perspective;
mod polish;
mod presolve;
mod probing;
mod problem;
mod reduced_cost;
mod redundant_rows;
mod relaxation;
mod root_cuts;
mod search;
mod tree;

pub use relaxation::RelaxationMode;

use crate::report::{SolveReport, Status};
use crate::{Backend, BackendError, SolveOptions};
use evaluate::{BoxResult, Worker};
use mico_dsl::{Sense, StandardForm};
use presolve::Propagator;
use problem::{BuildError, Problem};
use relaxation::{Stopper, Template};
use search::{End, Search};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The branch-and-bound backend (run-time name `"bnb"`).
pub struct BnbBackend;

impl Backend for BnbBackend {
    fn name(&self) -> &'static str {
        "bnb"
    }

    fn solve(&self, form: &StandardForm, opts: &SolveOptions) -> Result<SolveReport, BackendError> {
        let mode = if opts.bnb.node_reduction { RelaxationMode::Reduce } else { RelaxationMode::UpdateInPlace };
        solve_with_mode(form, opts, mode)
    }
}

fn solver_error(detail: String) -> BackendError {
    BackendError::Solver { backend: "bnb", detail }
}

fn build_problem(form: &StandardForm, int_tol: f64) -> Result<Result<Problem, String>, BackendError> {
    match Problem::from_form(form, int_tol) {
        Ok(p) => Ok(Ok(p)),
        Err(BuildError::Infeasible(why)) => Ok(Err(why)),
        Err(BuildError::Invalid(detail)) => Err(BackendError::Unsupported { backend: "bnb", detail }),
    }
}

/// Solves `form` like [`BnbBackend`], with a choice of how node relaxations reuse their solver
/// (for benchmarks): `mode` is used whatever [`crate::BnbSettings::node_reduction`] says, while
/// the backend takes [`RelaxationMode::Reduce`] when it is on (the planner's setting) and
/// [`RelaxationMode::UpdateInPlace`] when it is off (the library's default).
pub fn solve_with_mode(
    form: &StandardForm,
    opts: &SolveOptions,
    mode: RelaxationMode,
) -> Result<SolveReport, BackendError> {
    let start = Instant::now();
    opts.validate()?;
    let int_tol = opts.bnb.integrality_tol;
    if !(int_tol > 0.0 && int_tol < 0.5) {
        return Err(BackendError::InvalidOption {
            option: "bnb.integrality_tol",
            value: int_tol.to_string(),
            expected: "a number in (0, 0.5)",
        });
    }
    let mut p = match build_problem(form, int_tol)? {
        Ok(p) => p,
        Err(why) => {
            let mut r = SolveReport::infeasible_by_presolve("bnb", why);
            r.seconds = start.elapsed().as_secs_f64();
            return Ok(r);
        }
    };
    if p.n == 0 {
        // nothing to decide: the rows were checked when the problem was built
        let mut r = SolveReport::empty("bnb", Status::Optimal);
        r.set_point(form, Vec::new());
        r.bound = r.objective;
        r.seconds = start.elapsed().as_secs_f64();
        return Ok(r);
    }
    let mut lb = p.lb.clone();
    let mut ub = p.ub.clone();
    let mut prop = Propagator::new(&p, opts.feasibility_tol);
    if prop.run(&p, &mut lb, &mut ub, None).is_err() {
        let mut r = SolveReport::infeasible_by_presolve("bnb", "infeasible by root propagation (rows, groups)".into());
        r.seconds = start.elapsed().as_secs_f64();
        return Ok(r);
    }
    // the time limit and the caller's interrupt, for the root's own work before the search
    let stopper = relaxation::Stopper::new(opts.time_limit.map(|d| start + d), opts.interrupt.clone());
    // probing's implied bounds feed the implied-bound cuts and the c-MIR cuts' variable bounds
    let mut implied = ((opts.bnb.implied_bound_cuts || opts.bnb.mir_cuts) && opts.bnb.probing)
        .then(implied_bounds::Candidates::default);
    let probing = if opts.bnb.probing {
        let probe_start = Instant::now();
        match probing::probe(&p, &mut prop, &mut lb, &mut ub, implied.as_mut(), &stopper) {
            Ok(stats) => Some((stats, probe_start.elapsed().as_secs_f64())),
            Err(e) => {
                let why = match e.column {
                    Some(j) => format!(
                        "infeasible by root probing: both values of binary column {} (`{}`) fail bound propagation",
                        j,
                        form.columns.get(j).map_or("?", |c| c.name.as_str())
                    ),
                    None => "infeasible by root probing: the probed box fails bound propagation".to_string(),
                };
                let mut r = SolveReport::infeasible_by_presolve("bnb", why);
                r.seconds = start.elapsed().as_secs_f64();
                return Ok(r);
            }
        }
    } else {
        None
    };
    let coefficients = opts.bnb.coefficient_tightening.then(|| coefficients::tighten(&mut p, &lb, &ub));
    if opts.bnb.perspective {
        p = perspective::apply(p, form, &mut lb, &mut ub);
    }
    // (without integer columns there is nothing to round: no root relaxation is spent on it)
    let with_mir = opts.bnb.mir_cuts && !p.int_cols.is_empty();
    // the problem before the root's cuts, for the final polish (polish.rs)
    let mut before_cuts: Option<Problem> = None;
    let separation = if (opts.bnb.implied_bound_cuts && implied.is_some()) || with_mir {
        before_cuts = Some(p.clone());
        let sep_start = Instant::now();
        let separators = root_cuts::Separators {
            implied_bound_cuts: opts.bnb.implied_bound_cuts,
            mir_cuts: with_mir,
            candidates: implied,
            iterative_refinement: opts.bnb.iterative_refinement,
        };
        let st = root_cuts::separate(&mut p, separators, &lb, &ub, stopper.clone()).map_err(solver_error)?;
        Some((st, sep_start.elapsed().as_secs_f64()))
    } else {
        None
    };
    let sign = match form.sense {
        Sense::Minimize => 1.0,
        Sense::Maximize => -1.0,
    };
    if opts.verbose {
        eprintln!(
            "bnb: {} columns ({} integer), {} rows, {} SOS1 groups, {} objective, {} perspective cones, {} thread(s)",
            p.perspective.form_cols,
            p.int_cols.len(),
            p.rows.len(),
            p.groups.len(),
            if p.is_quadratic() || !p.perspective.is_empty() { "quadratic" } else { "linear" },
            p.perspective.terms.len(),
            opts.threads
        );
    }
    let mut search = Search::new(&p, opts, lb.clone(), ub.clone(), start, sign, mode).map_err(solver_error)?;
    search.share_with(opts.exchange_for(form));
    search.try_start(form.model_columns).map_err(solver_error)?;
    let mut res = search.run().map_err(solver_error)?;
    let mut polish_iterations = 0;
    let cut_rows = before_cuts.as_ref().map_or(0, |m| p.rows.len() - m.rows.len());
    if let (Some(model), Some(inc), true) = (&before_cuts, &res.incumbent, cut_rows > 0) {
        let without = format!(
            "the incumbent's integer assignment solved again over the model's rows without the {cut_rows} cut row(s)"
        );
        let note = if stopper.is_stopped() {
            "final polish: not run, the time limit or an interrupt having stopped the solve first; the search's point is kept".to_string()
        } else {
            let polished =
                polish::polish(model, inc, &lb, &ub, stopper, opts.feasibility_tol, int_tol).map_err(solver_error)?;
            polish_iterations = polished.iterations;
            match polished.candidate {
                Some(c) => {
                    // (the search's own notes on its final gap describe the point before the polish)
                    let gap = if res.bound.is_finite() {
                        format!("; the absolute gap to the search's bound {:.3e}", c.value - res.bound)
                    } else {
                        String::new()
                    };
                    let note = format!(
                        "final polish: {without}: objective {:.10e} -> {:.10e}{gap}",
                        form.user_objective(inc.value),
                        form.user_objective(c.value)
                    );
                    res.incumbent = Some(c);
                    note
                }
                None => format!(
                    "final polish: {without} gave no point that passes the model's check; the search's point is kept"
                ),
            }
        };
        res.notes.push(note);
    }

    let mut report = SolveReport::empty("bnb", res.status);
    let mut notes = res.notes;
    if let Some((st, secs)) = probing {
        notes.push(format!(
            "root probing: {} binary probe(s) in {} round(s), {} binary(ies) fixed (the other value failed), {} bound change(s) to the union of both values' propagated boxes, {:.3} s{}",
            st.probes,
            st.rounds,
            st.fixed,
            st.tightened,
            secs,
            if st.truncated {
                "; stopped at its work budget"
            } else if st.stopped {
                "; stopped at the time limit or by an interrupt"
            } else {
                ""
            }
        ));
    }
    if let Some((st, secs)) = separation {
        let values = match st.values {
            Some((a, b)) => format!(", root relaxation {a:.6e} -> {b:.6e}"),
            None => String::new(),
        };
        if let Some((candidates, added)) = st.implied {
            notes.push(format!(
                "implied-bound cuts: {candidates} candidate(s) from probing, {added} added in {} root relaxation(s){values}, {secs:.3} s",
                st.rounds
            ));
        }
        if let Some((base_rows, added)) = st.mir {
            notes.push(format!(
                "c-MIR cuts: {added} added from {base_rows} aggregated base row(s), with {} variable bound(s) from probing, in {} root relaxation(s){values}, {secs:.3} s",
                st.variable_bounds, st.rounds
            ));
        }
    }
    if let Some(st) = coefficients {
        notes.push(format!(
            "coefficient tightening: {} binary coefficient(s) in {} row(s) shrunk to the root box",
            st.coefficients, st.rows
        ));
    }
    let mut nodes = res.nodes;
    let mut iterations = res.stats.iterations + polish_iterations;
    match res.end {
        End::Unbounded(false) => {
            report.status = Status::NumericalError;
            notes.insert(0, "root relaxation reported dual infeasible, but the ray did not pass the check (or moves integer columns by non-integral steps); unboundedness not certified".into());
        }
        End::Unbounded(true) => {
            // unbounded iff feasible: look for any feasible point
            let p0 = p.without_objective();
            let mut o2 = opts.clone();
            o2.start = None;
            o2.time_limit = opts.time_limit.map(|t| t.saturating_sub(start.elapsed()).max(Duration::from_millis(1)));
            let feas = Search::new(&p0, &o2, lb, ub, Instant::now(), sign, mode)
                .map_err(solver_error)?
                .run()
                .map_err(solver_error)?;
            nodes += feas.nodes;
            iterations += feas.stats.iterations;
            report.status = match (&feas.incumbent, feas.status) {
                (Some(_), _) => {
                    notes.insert(
                        0,
                        "root relaxation unbounded (ray checked) and a feasible point exists: unbounded".into(),
                    );
                    Status::Unbounded
                }
                (None, Status::Infeasible) => {
                    notes.insert(0, "root relaxation unbounded, but no feasible point exists".into());
                    Status::Infeasible
                }
                (None, s) => {
                    notes.insert(0, "root relaxation unbounded; the search for a feasible point stopped early".into());
                    s
                }
            };
        }
        _ => {
            if let Some(mut c) = res.incumbent {
                // the perspective cones' epigraph columns are the backend's own
                c.x.truncate(p.perspective.form_cols);
                report.set_point(form, c.x);
            }
            if res.bound.is_finite() {
                report.bound = Some(form.user_objective(res.bound));
            }
        }
    }
    report.nodes = nodes;
    report.iterations = iterations;
    report.notes = notes;
    report.seconds = start.elapsed().as_secs_f64();
    if opts.verbose {
        let show = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.9e}"));
        eprintln!(
            "bnb: {} | objective {} | bound {} | gap {} | {} nodes, {} iterations, {:.2}s",
            report.status,
            show(report.objective),
            show(report.bound),
            report.gap().map_or_else(|| "-".to_string(), |g| format!("{:.3e}", g)),
            report.nodes,
            report.iterations,
            report.seconds
        );
    }
    Ok(report)
}

/// What a node relaxation proved (see [`NodeRelaxation::solve`]).
#[derive(Clone, Debug, PartialEq)]
pub enum NodeStatus {
    /// A valid lower bound on the minimisation-form optimum over the box (`−inf` when the
    /// bound was unavailable), and the form's objective at the relaxation's (clipped) point when
    /// the solve succeeded.
    Bounded {
        /// Valid lower bound.
        bound: f64,
        /// The form's objective at the relaxation's clipped point, when the solve succeeded
        /// (with perspective cones: each on/off square as its square, not as its cone's `t`).
        primal: Option<f64>,
    },
    /// Proven infeasible (by propagation or a certificate).
    Infeasible,
    /// The relaxation is unbounded.
    Unbounded,
    /// Stopped.
    Stopped,
}

/// The result of one [`NodeRelaxation::solve`].
#[derive(Clone, Debug)]
pub struct NodeResult {
    /// Outcome.
    pub status: NodeStatus,
    /// The relaxation's point (clipped into the propagated box), when the solve succeeded.
    pub x: Option<Vec<f64>>,
    /// Clarabel iterations.
    pub iterations: u64,
}

/// Direct access to the backend's node relaxation of a standard form: propagation, the
/// Clarabel QP, and the valid dual bound, over a box of your choosing. For benchmarks (the time
/// of one relaxation, update-in-place against rebuild) and for tests of bound validity.
///
/// ```
/// use mico_backends::bnb::{NodeRelaxation, NodeStatus};
/// use mico_dsl::{lower, LowerOptions, Model, VarSpec};
/// let mut m = Model::new("one");
/// let x = m.add_var(VarSpec::continuous(-1.0, 1.0)).unwrap();
/// m.minimize((x - 0.25).square()).unwrap();
/// let form = lower(&m, &LowerOptions::default()).unwrap().form;
/// let mut relax = NodeRelaxation::new(&form).unwrap();
/// let (lb, ub) = relax.root_box();
/// let r = relax.solve(&lb, &ub).unwrap();
/// match r.status {
///     NodeStatus::Bounded { bound, .. } => assert!(bound <= 1e-9 && bound > -1e-6),
///     other => panic!("{other:?}"),
/// }
/// ```
pub struct NodeRelaxation {
    p: Problem,
    worker: Worker,
    /// The last bounded solve's multipliers, for [`NodeRelaxation::bound_over`].
    last: Option<parent_bound::ParentBound>,
}

impl NodeRelaxation {
    /// Builds the relaxation of `form` (one Clarabel solver, built at the first solve), with
    /// every on/off square a plain square.
    pub fn new(form: &StandardForm) -> Result<Self, BackendError> {
        Self::build(form, false)
    }

    /// Like [`NodeRelaxation::new`], with the on/off squares in perspective cones as the
    /// backend has them by default ([`crate::BnbSettings::perspective`]; their ranges from the
    /// form's own bounds, and no cone for a switch those bounds fix). Boxes and points stay over the form's columns: the cones' epigraph
    /// columns are internal.
    pub fn with_perspective(form: &StandardForm) -> Result<Self, BackendError> {
        Self::build(form, true)
    }

    fn build(form: &StandardForm, with_perspective: bool) -> Result<Self, BackendError> {
        let tol = SolveOptions::default();
        let mut p = build_problem(form, tol.bnb.integrality_tol)?
            .map_err(|why| BackendError::Unsupported { backend: "bnb", detail: format!("infeasible form: {why}") })?;
        if with_perspective {
            let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
            p = perspective::apply(p, form, &mut lb, &mut ub);
        }
        let template = Arc::new(Template::new(&p));
        let worker = Worker::new(&p, template, &p.lb, &p.ub, Stopper::new(None, None), tol.feasibility_tol);
        Ok(NodeRelaxation { p, worker, last: None })
    }

    /// Chooses how the solver is reused between solves ([`RelaxationMode::UpdateInPlace`] until
    /// set).
    pub fn set_mode(&mut self, mode: RelaxationMode) {
        self.worker.relax.mode = mode;
    }

    /// Solves over the whole propagated box, continuous columns included, as the backend does
    /// when [`crate::BnbSettings::propagated_qp_box`] is on (the planner's setting); off until
    /// set: the continuous columns take the form's bounds.
    pub fn set_propagated_box(&mut self, on: bool) {
        self.worker.propagated_box = on;
    }

    /// The form's column bounds (integer columns rounded inward).
    pub fn root_box(&self) -> (Vec<f64>, Vec<f64>) {
        let n = self.p.perspective.form_cols;
        (self.p.lb[..n].to_vec(), self.p.ub[..n].to_vec())
    }

    /// Caps the interior-point iterations of the following solves (`None`: no cap), as strong
    /// branching does ([`crate::BnbSettings::strong_branching_iterations`]). A capped solve
    /// reports the bound of the iterate it stopped at, and no point.
    pub fn set_iteration_cap(&mut self, cap: Option<u32>) {
        self.worker.relax.iteration_cap = cap;
    }

    /// The last bounded [`NodeRelaxation::solve`]'s multipliers evaluated over another box `lb`
    /// ≤ x ≤ `ub` (one bound per column of the form; not propagated): the bound the backend
    /// gives a child before its relaxation ([`crate::BnbSettings::parent_dual_bounds`]). Valid
    /// for any box, since the weak-duality minorant behind a node's bound holds wherever the
    /// rows do; `None` before a bounded solve or for a box of the wrong length, `−∞` when the
    /// box leaves a needed side infinite.
    pub fn bound_over(&self, lb: &[f64], ub: &[f64]) -> Option<f64> {
        let (l, u) = self.full_box(lb, ub)?;
        self.last.as_ref().map(|pb| pb.over(&l, &u))
    }

    /// A box over the form's columns extended by the internal columns' own bounds (the cones'
    /// epigraph columns); `None` when it does not have one bound per form column.
    fn full_box(&self, lb: &[f64], ub: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
        let n = self.p.perspective.form_cols;
        if lb.len() != n || ub.len() != n {
            return None;
        }
        let mut l = lb.to_vec();
        let mut u = ub.to_vec();
        l.extend_from_slice(&self.p.lb[n..]);
        u.extend_from_slice(&self.p.ub[n..]);
        Some((l, u))
    }

    /// Times the Clarabel solver was built so far.
    pub fn builds(&self) -> u64 {
        self.worker.relax.builds
    }

    /// Propagates the box `lb ≤ x ≤ ub` (one bound per column of the form) and solves the node
    /// relaxation over it.
    pub fn solve(&mut self, lb: &[f64], ub: &[f64]) -> Result<NodeResult, BackendError> {
        let n = self.p.perspective.form_cols;
        let Some((mut l, mut u)) = self.full_box(lb, ub) else {
            return Err(BackendError::InvalidOption {
                option: "box",
                value: format!("{} / {} values", lb.len(), ub.len()),
                expected: "one lower and one upper bound per column",
            });
        };
        if l.iter().zip(&u).any(|(a, b)| a > b) {
            return Ok(NodeResult { status: NodeStatus::Infeasible, x: None, iterations: 0 });
        }
        let r = self.worker.propagate_and_solve(&self.p, &mut l, &mut u, None).map_err(solver_error)?;
        let iterations = self.worker.take_stats().iterations;
        self.last = match &r {
            BoxResult::Bounded { bound, reduced_costs, .. } => {
                parent_bound::ParentBound::from_node(*bound, reduced_costs, &l, &u)
            }
            _ => None,
        };
        Ok(match r {
            BoxResult::Infeasible => NodeResult { status: NodeStatus::Infeasible, x: None, iterations },
            BoxResult::Stopped => NodeResult { status: NodeStatus::Stopped, x: None, iterations },
            BoxResult::Unbounded(_) => NodeResult { status: NodeStatus::Unbounded, x: None, iterations },
            BoxResult::Bounded { bound, mut x, usable, .. } => {
                let primal = usable.then(|| self.p.objective(&x));
                x.truncate(n);
                NodeResult { status: NodeStatus::Bounded { bound, primal }, x: usable.then_some(x), iterations }
            }
        })
    }
}
