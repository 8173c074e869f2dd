//! The final polish: the incumbent's integer assignment solved again over the model's own rows,
//! without the root's cut rows.
//!
//! Cuts hold at every integer-feasible point, so with the integer columns fixed the cut rows
//! remove no completion, and the fixed-integer QP has the same optimum with or without them. Its
//! *solves* differ: on the 2-finger triangle with the force and acceleration terms alone
//! (J ≈ 0.0554) the search's fixed-integer QP with 30 c-MIR cut rows returned a point whose
//! rows held to 1.1e-9 and whose value, 0.0553807356, lay 1.4e-6 (relative) below the optimum of
//! its own assignment (0.0553808130, bound and point of the same QP without the cuts) and below
//! HiGHS's proven bound (0.0553807997): the acceleration term weighs positions by 1/h², and
//! violations at the feasibility tolerance bought that much objective. The polish solves the
//! assignment's QP once more, without the cut rows and with Clarabel's iterative refinement, and
//! reports its point when that point passes the model's check; the note gives both values.
//!
//! It runs only when the root added cuts: without them the search's QP is the model's already.

use super::evaluate::{Candidate, Worker};
use super::heuristics::candidate;
use super::problem::Problem;
use super::relaxation::{Stopper, Template};
use std::sync::Arc;

/// The incumbent's assignment solved over `model` (the problem before the root's cuts: same
/// columns, fewer rows), at the root box `lb`/`ub`.
pub(crate) struct Polish {
    /// The polished point, when the fixed-integer QP solved and its point passed the model's
    /// check (bounds, integrality and every row of `model` within the feasibility tolerance).
    pub candidate: Option<Candidate>,
    /// Clarabel iterations spent.
    pub iterations: u64,
}

/// Fixes the integer columns of `incumbent` in the root box, propagates, and solves the
/// fixed-integer QP over `model`'s rows; `None` in [`Polish::candidate`] when the assignment
/// leaves the box, propagation or the solve fails, or the point fails the check.
pub(crate) fn polish(
    model: &Problem,
    incumbent: &Candidate,
    lb: &[f64],
    ub: &[f64],
    stopper: Stopper,
    feas_tol: f64,
    int_tol: f64,
) -> Result<Polish, String> {
    if incumbent.x.len() != model.n {
        return Ok(Polish { candidate: None, iterations: 0 });
    }
    let r: Vec<f64> =
        incumbent.x.iter().enumerate().map(|(j, &v)| if model.integer[j] { v.round() } else { v }).collect();
    let template = Arc::new(Template::new(model));
    let mut worker = Worker::new(model, template, lb, ub, stopper, feas_tol);
    // accuracy is the point of this one solve (the search turns the refinement off for speed)
    worker.relax.set_iterative_refinement(true);
    let point = worker.fixed_integer_qp(model, lb, ub, &r)?;
    Ok(Polish {
        candidate: point.and_then(|y| candidate(model, y, feas_tol, int_tol, incumbent.source)),
        iterations: worker.take_stats().iterations,
    })
}
