//! Exact verdicts: refine the McCormick envelopes until a plan obeys exact physics or the
//! relaxation is proven infeasible.
//!
//! A loop around any backend (a spatial branch-and-bound on the bilinear terms, written as
//! successive refinement): solve the relaxation; if it is infeasible the exact problem is
//! infeasible (`proven_infeasible`); if its plan passes the verifier it is `verified`, with the
//! bracket *relaxation bound ≤ exact optimum ≤ plan cost*; if not, try *polishing* (the exact
//! problem at the plan's discrete choices and contact locations, a convex QP, solved by `bnb`'s
//! interior point whenever it is compiled, with the table disc's polygon refined by Kelley cuts
//! and doubled at each violating vertex). When that fails
//! too, the first time, tighten the bounds of the bilinear factors from the physics
//! ([`crate::tighten`]: OBBT over the finger's facet cases, which can itself prove
//! infeasibility) and solve again; after that, split, for every bilinear
//! term whose residual `|w − u·v|` exceeds the tolerance, the piece of `u` that holds the plan's
//! value at that value — the envelope is exact along `u = u*`, so the same plan cannot come
//! back — add a tangent facet to the table-friction polygon wherever a resting vertex's force
//! left the exact disc, and solve again. Every refinement keeps the model a relaxation, so
//! each round's bound stays valid for the exact problem and never decreases.

use crate::formulation::formulate;
use crate::kinematics::{ContactMode, ContactSupport};
use crate::planner::{to_solution, Plan, PlanError, PlanOptions, Prepared};
use crate::scene::Scene;
use crate::tighten::tighten_factors;
use crate::verdict::Verdict;
use crate::verify::verify;
use mico_backends::BackendKind;
use mico_dsl::{lower, BilinearId, LinearConstraint, LowerError, Partition};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// Options of exact mode.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactOptions {
    /// A bilinear residual above this (N·m) is refined.
    pub tolerance: f64,
    /// Largest number of refinement rounds.
    pub max_rounds: u32,
    /// Passes of bound tightening of the torque factors before the first solve (0: none);
    /// see [`crate::tighten`].
    pub tighten_passes: usize,
}

impl Default for ExactOptions {
    fn default() -> Self {
        ExactOptions { tolerance: 1e-6, max_rounds: 50, tighten_passes: 2 }
    }
}

/// The outcome of exact mode.
#[derive(Clone, Debug)]
pub struct ExactPlan {
    /// The last round's plan (its `solution` carries the verdict fields).
    pub plan: Plan,
    /// The verdict.
    pub verdict: Verdict,
    /// Refinement rounds after the first solve.
    pub rounds: u32,
    /// Worst exact torque residual of the last plan (N·m).
    pub worst_torque_residual: Option<f64>,
    /// A lower bound valid for the exact model (the refined relaxation's bound).
    pub exact_bound: Option<f64>,
    /// Wall time of all rounds (s).
    pub seconds: f64,
    /// Nodes summed over all rounds.
    pub nodes: u64,
    /// The bound tightening, when it ran (the torque factors' bounds before and after).
    pub tightening: Option<crate::tighten::Tightening>,
}

/// Plans a scene in exact mode.
pub fn plan_exact(scene: &Scene, opts: &PlanOptions, exact: &ExactOptions) -> Result<ExactPlan, PlanError> {
    let start = Instant::now();
    let mut contact = formulate(scene, &opts.formulation.for_backend(opts.backend))?;
    let mut exact_bound: Option<f64> = None;
    let mut nodes = 0;
    let mut round = 0u32;
    let mut tightened = exact.tighten_passes == 0;
    let mut tightening = None;
    let deadline = opts.solve.time_limit.map(|l| start + l);
    // Every exit carries the bracket so far and the bookkeeping.
    macro_rules! done {
        ($plan:expr, $verdict:expr, $round:expr, $worst:expr) => {
            return Ok(finish(
                $plan,
                $verdict,
                $round,
                $worst,
                exact_bound,
                Progress { start, nodes, tightening: tightening.clone() },
            ))
        };
    }
    loop {
        let mut solve = opts.solve.clone();
        // Each round gets the time left (at least 1 ms, so a backend still reports a status).
        solve.time_limit = deadline.map(|d| d.saturating_duration_since(Instant::now()).max(Duration::from_millis(1)));
        let lowered = match lower(&contact.model, &opts.lower) {
            Ok(l) => l,
            Err(LowerError::Infeasible { var, lb, ub, rows }) => {
                let prepared = Prepared {
                    contact,
                    form: None,
                    presolve_infeasible: Some(format!("bound propagation: `{var}` in [{lb}, {ub}] by {rows:?}")),
                };
                let plan = crate::planner::solve_prepared(scene, &prepared, opts)?;
                done!(plan, Verdict::ProvenInfeasible, round, None);
            }
            Err(e) => return Err(e.into()),
        };
        let form = lowered.form;
        // the last round's race may have left its loser stopping: not on this round's cores
        mico_backends::race::join_stragglers();
        let mut report = opts.backend.instance()?.solve(&form, &solve)?;
        report.attach_check(&contact.model, &form)?;
        nodes += report.nodes;
        if let Some(b) = report.bound.filter(|b| b.is_finite()) {
            exact_bound = Some(exact_bound.map_or(b, |e: f64| e.max(b)));
        }
        let solution = to_solution(scene, &contact, &report, Some(&form));
        let verification =
            if solution.steps.is_empty() { None } else { Some(verify(scene, &solution, &opts.tolerances)?) };
        let size = (form.num_cols(), form.num_integer(), form.num_rows());
        let worst = verification.as_ref().map(|v| v.worst_torque_residual());
        let verdict = Verdict::of(solution.status, verification.as_ref());
        let plan = Plan { solution, report, verification, size };
        match verdict {
            Verdict::Verified | Verdict::ProvenInfeasible => {
                done!(plan, verdict, round, worst);
            }
            Verdict::Undecided => {
                done!(plan, Verdict::Undecided, round, worst);
            }
            Verdict::Relaxed => {}
        }
        // Try the exact problem at the plan's contact locations before refining.
        if let Some(values) = &plan.report.values {
            if let Some(mut polished) = polish(scene, &contact, values, opts, &solve, deadline)? {
                nodes += polished.report.nodes;
                let worst = polished.verification.as_ref().map(|v| v.worst_torque_residual());
                // The relaxation's bound is the exact model's lower bound; the status is the
                // relaxation's (the polished QP is solved to optimality at fixed choices).
                polished.solution.status = plan.solution.status;
                polished.solution.bound = plan.solution.bound;
                polished.solution.gap = match (polished.solution.objective, plan.solution.bound) {
                    (Some(o), Some(b)) => Some((o - b).abs() / o.abs().max(1e-10)),
                    _ => None,
                };
                polished.solution.nodes = Some(nodes);
                done!(polished, Verdict::Verified, round, worst);
            }
        }
        let out_of_time = deadline.is_some_and(|d| Instant::now() >= d);
        if round >= exact.max_rounds || out_of_time || !plan.report.status.is_decided() {
            done!(plan, Verdict::Undecided, round, worst);
        }
        if !tightened {
            // The plan uses the envelopes' slack: before refining, derive the factors' bounds
            // from the physics (OBBT over facet cases) and solve again over the tighter box.
            tightened = true;
            let t = tighten_factors(&mut contact, opts.backend, &opts.lower, &solve, exact.tighten_passes)?;
            tightening = Some(t.clone());
            if let Some(why) = t.infeasible {
                let prepared = Prepared { contact, form: None, presolve_infeasible: Some(why) };
                let plan = crate::planner::solve_prepared(scene, &prepared, opts)?;
                done!(plan, Verdict::ProvenInfeasible, round + 1, None);
            }
            round += 1;
            continue;
        }
        // Refine where the plan sits.
        let values = plan.report.values.clone().unwrap_or_default();
        let mut refined = 0;
        for b in &form.bilinears {
            let (u, v, w) = (values[b.u], values[b.v], values[b.w]);
            if (w - u * v).abs() <= exact.tolerance {
                continue;
            }
            let model_u = contact.model.var(contact.model.bilinears()[b.source.0].u);
            let mut breaks = b.envelope.u_breaks.clone();
            if breaks.first().is_some_and(|&f| f > model_u.lb) {
                breaks.insert(0, model_u.lb);
            }
            if breaks.last().is_some_and(|&l| l < model_u.ub) {
                breaks.push(model_u.ub);
            }
            let mut env = b.envelope.clone();
            env.u_breaks = breaks;
            if env.split_u_at(u) {
                contact.model.set_partition(BilinearId(b.source.0), Partition::Breakpoints(env.u_breaks))?;
                refined += 1;
            }
        }
        refined += add_disc_cuts(scene, &mut contact, &values, "refine", None)?;
        if refined == 0 {
            // The plan fails for a reason refinement cannot address (e.g. solver accuracy).
            done!(plan, Verdict::Undecided, round, worst);
        }
        round += 1;
    }
}

/// Polishing: the exact problem with the relaxed plan's discrete choices and each bilinear
/// term's partitioned factor `u` (the contact location) fixed at the plan's values. With `u`
/// fixed the envelope of `w = u·v` is the exact line `w = u*·v`, so the model is a convex QP;
/// its plan, when the verifier passes it, is a physically valid plan near the relaxed one.
fn polish(
    scene: &Scene,
    contact: &crate::formulation::ContactModel,
    values: &[f64],
    opts: &PlanOptions,
    solve: &mico_backends::SolveOptions,
    deadline: Option<Instant>,
) -> Result<Option<Plan>, PlanError> {
    let mut fixed = contact.clone();
    let model = &mut fixed.model;
    for (i, &value) in values.iter().enumerate().take(model.num_vars()) {
        let v = mico_dsl::Var::from_index(i);
        if model.var(v).kind.is_integer() {
            let x = value.round();
            model.set_bounds(v, x, x)?;
        }
    }
    for b in model.bilinears().to_vec() {
        let d = model.var(b.u);
        let x = values[b.u.index()].clamp(d.lb, d.ub);
        model.set_bounds(b.u, x, x)?;
    }
    for i in 0..model.bilinears().len() {
        model.set_partition(BilinearId(i), Partition::Uniform(1))?;
    }
    // With every choice fixed the model is a convex QP; the only relaxation left is the
    // table-friction polygon, tightened by tangent cuts of the exact disc (Kelley) until the
    // plan verifies or the cuts stop helping.
    let mut solve = solve.clone();
    // The polishing problem is a convex QP, degenerate once the disc cuts pile up: HiGHS's
    // active-set QP solver stalled on it (the 2-finger in-place rotation, 16.5 s on a QP of
    // 1524 rows), Clarabel's interior point does not, so `bnb` solves it whenever compiled.
    let polisher = if BackendKind::Bnb.is_compiled() { BackendKind::Bnb } else { opts.backend };
    // Per resting table vertex, the sides of its polygon so far (doubled at each violation).
    let mut sides = BTreeMap::new();
    for _ in 0..POLISH_DISC_ROUNDS {
        // Every QP gets only the time left, so polishing ends within the limit.
        if let Some(d) = deadline {
            let left = d.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            solve.time_limit = Some(left);
        }
        let mut form = match lower(&fixed.model, &opts.lower) {
            Ok(l) => l.form,
            Err(LowerError::Infeasible { .. }) => return Ok(None),
            Err(e) => return Err(e.into()),
        };
        // Every integer column is fixed (the model's by the plan, the cells' by their single
        // piece): solve the continuous QP it is, not a MIP with a linearised cost (HiGHS's outer
        // approximation stalled on it once the disc cuts made it large).
        if form.columns.iter().all(|c| !c.integer || c.lb == c.ub) {
            form.columns.iter_mut().for_each(|c| c.integer = false);
        }
        mico_backends::race::join_stragglers();
        let mut report = polisher.instance()?.solve(&form, &solve)?;
        let Some(x) = report.values.clone() else { return Ok(None) };
        report.attach_check(&fixed.model, &form)?;
        if polisher != opts.backend {
            report.notes.push(format!("polishing QP solved by `{polisher}` (an interior point method)"));
        }
        let mut solution = to_solution(scene, &fixed, &report, Some(&form));
        solution.backend = opts.backend.name().to_string();
        let verification = verify(scene, &solution, &opts.tolerances)?;
        if verification.passed() {
            let size = (form.num_cols(), form.num_integer(), form.num_rows());
            return Ok(Some(Plan { solution, report, verification: Some(verification), size }));
        }
        if add_disc_cuts(scene, &mut fixed, &x, "polish", Some(&mut sides))? == 0 {
            return Ok(None);
        }
    }
    Ok(None)
}

/// Cutting-plane rounds of the polishing QP.
const POLISH_DISC_ROUNDS: usize = 200;

/// Adds, for every resting table contact whose force lies outside the exact disc, the disc's
/// tangent in the force's direction (which cuts the force off and keeps every force of the
/// disc). Returns how many cuts were added.
/// Largest polygon a polishing round doubles a vertex's table polygon to: 1024 sides are within
/// 5e-6 of the disc, relatively (the verifier's 1e-6 N on a radius of about 7e-3 N needs 256).
const POLISH_MAX_SIDES: usize = 1024;

/// Kelley cuts of the exact table disc at every resting vertex whose force leaves it: the
/// tangent at the force's direction. With `sides` (polishing), the vertex's polygon is also
/// doubled (tangents halfway between its current ones): at rest the vertices' table forces are
/// underdetermined, so a QP solver moves the force to a vertex whose polygon is still coarse, and
/// one tangent per round converged too slowly (the 2-finger in-place rotation on HiGHS, still
/// 6e-4 N outside after 59 rounds).
fn add_disc_cuts(
    scene: &Scene,
    contact: &mut crate::formulation::ContactModel,
    values: &[f64],
    tag: &str,
    mut sides: Option<&mut BTreeMap<(usize, usize), usize>>,
) -> Result<usize, PlanError> {
    let Some(radius) = scene.table_force_per_vertex() else { return Ok(0) };
    let base = scene.model().table_polygon_sides;
    let mut added = 0;
    for (t, contacts) in contact.handles.environment.iter().enumerate() {
        for (k, ev) in contacts.iter().enumerate() {
            let c = &scene.kinematics().step(t).contacts[k];
            if !(matches!(c.support, ContactSupport::Table { .. }) && c.mode == ContactMode::Sticking) {
                continue;
            }
            let (fx, fy) = (values[ev.fx.index()], values[ev.fy.index()]);
            let norm = fx.hypot(fy);
            // Cut well inside the verifier's tolerance so the next plan passes it.
            if norm > radius + 1e-9 {
                let (nx, ny) = (fx / norm, fy / norm);
                let n = contact.model.constraints().len();
                contact.model.add(
                    LinearConstraint::leq(nx * ev.fx + ny * ev.fy, radius).named(format!("disc_{tag}[{t}][{k}]#{n}")),
                )?;
                added += 1;
                if let Some(sides) = sides.as_deref_mut() {
                    let now = sides.entry((t, k)).or_insert(base);
                    if *now < POLISH_MAX_SIDES {
                        for j in 0..*now {
                            let a = std::f64::consts::PI * (2 * j + 1) as f64 / *now as f64;
                            let (cx, cy) = (a.cos(), a.sin());
                            contact.model.add(
                                LinearConstraint::leq(cx * ev.fx + cy * ev.fy, radius)
                                    .named(format!("disc_{tag}[{t}][{k}]@{}#{j}", 2 * *now)),
                            )?;
                        }
                        added += *now;
                        *now *= 2;
                    }
                }
            }
        }
    }
    Ok(added)
}

/// What every outcome of [`plan_exact`] carries besides its plan and verdict.
struct Progress {
    start: Instant,
    nodes: u64,
    tightening: Option<crate::tighten::Tightening>,
}

fn finish(
    mut plan: Plan,
    verdict: Verdict,
    rounds: u32,
    worst: Option<f64>,
    exact_bound: Option<f64>,
    progress: Progress,
) -> ExactPlan {
    let s = &mut plan.solution;
    s.verdict = Some(verdict.as_str().to_string());
    s.worst_torque_residual = worst;
    s.refinement_rounds = Some(rounds);
    s.exact_bound = exact_bound;
    ExactPlan {
        plan,
        verdict,
        rounds,
        worst_torque_residual: worst,
        exact_bound,
        seconds: progress.start.elapsed().as_secs_f64(),
        nodes: progress.nodes,
        tightening: progress.tightening,
    }
}
