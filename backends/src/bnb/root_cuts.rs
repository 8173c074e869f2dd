//! The root's cut loop: solve the root relaxation, add the cuts its point violates, repeat.
//!
//! Two separators take part, each opt-in: the implied-bound cuts of root probing
//! (`implied_bounds.rs`) and c-MIR cuts over aggregated rows (`mir.rs`). Every cut holds at
//! every feasible point of the root box, so the optimum is unchanged. The loop stops after
//! [`ROUNDS`] relaxations (the implied-bound cuts alone) or [`MIR_ROUNDS`] (with c-MIR), when no
//! separator finds a violated cut, when a round raises the relaxation's value by less than
//! [`MIN_PROGRESS`] of its size (with c-MIR), or when a relaxation does not solve.

use super::evaluate::qp_box;
use super::implied_bounds::{Candidates, Pool};
use super::mir::{self, VariableBounds};
use super::problem::{Problem, SparseRow};
use super::relaxation::{QpStatus, Relaxation, Stopper, Template};
use std::sync::Arc;

/// Most root relaxations with the implied-bound cuts alone.
pub(crate) const ROUNDS: usize = 3;

/// Most root relaxations when c-MIR cuts take part.
pub(crate) const MIR_ROUNDS: usize = 6;

/// Most c-MIR cuts added per round.
pub(crate) const MIR_CUTS_PER_ROUND: usize = 30;

/// A round that raises the root value by less than this, relative to `max(1, |value|)`, ends
/// the loop when c-MIR cuts take part.
pub(crate) const MIN_PROGRESS: f64 = 1e-3;

/// What the loop did.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct CutStats {
    /// Implied-bound candidates from probing and cuts added, when that separator ran.
    pub implied: Option<(usize, usize)>,
    /// c-MIR base rows tried and cuts added, when that separator ran.
    pub mir: Option<(usize, usize)>,
    /// Variable bounds from probing the c-MIR cuts could substitute.
    pub variable_bounds: usize,
    /// Root relaxations solved.
    pub rounds: usize,
    /// The root relaxation's value before the first cut and after the last, when solved.
    pub values: Option<(f64, f64)>,
}

/// Which separators run, and root probing's implied bounds (`None` without probing).
pub(crate) struct Separators {
    /// Implied-bound cuts.
    pub implied_bound_cuts: bool,
    /// c-MIR cuts (with the implied bounds as variable bounds, when there are any).
    pub mir_cuts: bool,
    /// Root probing's implied bounds.
    pub candidates: Option<Candidates>,
    /// The root relaxations refine their KKT solves ([`crate::BnbSettings::iterative_refinement`]).
    pub iterative_refinement: bool,
}

/// Runs the loop on `p` at the root box `lb`/`ub` with the separators asked for, adding the
/// cuts to its rows (and column view). Stops early, keeping what was added, when a root
/// relaxation does not solve or `stopper` stops it.
pub(crate) fn separate(
    p: &mut Problem,
    separators: Separators,
    lb: &[f64],
    ub: &[f64],
    stopper: Stopper,
) -> Result<CutStats, String> {
    let with_mir = separators.mir_cuts;
    let vbs = match (&separators.candidates, with_mir) {
        (Some(c), true) => VariableBounds::new(p.n, c, lb, ub),
        _ => VariableBounds::default(),
    };
    let mut pool =
        separators.candidates.as_ref().filter(|_| separators.implied_bound_cuts).map(|c| Pool::new(c, lb, ub));
    let mut stats = CutStats {
        implied: pool.as_ref().map(|p| (p.candidates, 0)),
        mir: with_mir.then_some((0, 0)),
        variable_bounds: vbs.len(),
        ..CutStats::default()
    };
    let model_rows = p.rows.len();
    let rounds = if with_mir { MIR_ROUNDS } else { ROUNDS };
    let mut last_value = f64::NEG_INFINITY;
    for _ in 0..rounds {
        let (qlb, qub) = qp_box(p, lb, ub);
        let mut relax = Relaxation::new(Arc::new(Template::new(p)), &qlb, &qub, stopper.clone());
        relax.set_iterative_refinement(separators.iterative_refinement);
        let sol = relax.solve(&qlb, &qub)?;
        if !matches!(sol.status, QpStatus::Solved | QpStatus::AlmostSolved) {
            break;
        }
        stats.rounds += 1;
        let value = p.objective(&sol.x);
        stats.values = Some((stats.values.map_or(value, |v| v.0), value));
        if with_mir && stats.rounds > 1 && value - last_value < MIN_PROGRESS * value.abs().max(1.0) {
            break;
        }
        last_value = value;
        let mut new_rows: Vec<SparseRow> = Vec::new();
        if let (Some(pool), Some(st)) = (pool.as_mut(), stats.implied.as_mut()) {
            let rows = pool.take_violated(&sol.x);
            st.1 += rows.len();
            new_rows.extend(rows);
        }
        if let Some(st) = stats.mir.as_mut() {
            let (cuts, work) = mir::separate(p, &sol.x, (lb, ub), &vbs, model_rows, MIR_CUTS_PER_ROUND);
            st.0 += work.base_rows;
            st.1 += cuts.len();
            new_rows.extend(cuts.into_iter().map(|c| c.row));
        }
        if new_rows.is_empty() {
            break;
        }
        for row in new_rows {
            let r = p.rows.len();
            for &(j, a) in &row.coeffs {
                p.col_rows[j].push((r, a));
            }
            p.rows.push(row);
        }
    }
    Ok(stats)
}
