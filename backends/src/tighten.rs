//! Optimisation-based bound tightening (OBBT): the range of a column over a model's continuous
//! relaxation, optionally split into cases.
//!
//! Minimising and maximising a column `x_j` over the relaxation (integrality dropped, the
//! objective ignored) gives bounds that every feasible point obeys. Propagation reads one row at
//! a time; OBBT sees all rows at once, e.g. that a finger's force is fixed by the object's
//! quasi-static balance (CT1) once the table forces are. Relaxing the integers can leave a range
//! loose where the binaries matter: a finger force spread over two opposite facets at
//! `T = ½` each cancels out and reaches any size. *Cases* fix that: when the integer points
//! of the model all lie in the union of some cases (one per arm of an exactly-one or
//! at-most-one group, each fixing that arm's binary to 1 and the rest to 0, plus the "none"
//! case of an at-most-one group), the range of `x_j` is the union of its ranges per case,
//! which is valid and often much tighter. A case whose relaxation is infeasible contributes
//! nothing; when every case is infeasible the model itself is infeasible.
//!
//! Every backend answers through [`Backend::relaxation_ranges`]: by default one
//! [`Backend::solve`] per side and case ([`relaxation_ranges_by_solves`]); HiGHS overrides it
//! with one warm-started LP whose bounds and costs change between solves. The results are
//! widened by a safety margin for the LP tolerances so that a range never cuts off a feasible
//! point.

use crate::{Backend, BackendError, SolveOptions, Status};
use mico_dsl::standard_form::{QuadObjective, SquareDecomposition};
use mico_dsl::{Sense, StandardForm};
use std::time::{Duration, Instant};

/// One range to compute.
#[derive(Clone, Debug, PartialEq)]
pub struct RangeQuery {
    /// The column whose range is wanted.
    pub column: usize,
    /// Cases, each a list of `(column, value)` fixings, that together cover every integer
    /// point of the model (the caller's claim: e.g. the arms of a group). Empty: one case
    /// without fixings.
    pub cases: Vec<Vec<(usize, f64)>>,
}

/// The outcome of one query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// Every feasible point has the column in `[lo, hi]`.
    Bounds {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// No case has a feasible relaxation: the model is infeasible.
    Empty,
    /// Not computed (a solve did not finish, or the time ran out); keep the old bounds.
    Unknown,
}

/// How the ranges were computed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TightenStats {
    /// LPs solved.
    pub lps: usize,
    /// Wall time (s).
    pub seconds: f64,
}

/// Relative safety margin added on each side of a computed range (times the column's old
/// width, at least an absolute `1e-9`): covers the LP solvers' feasibility tolerances.
pub const SAFETY_MARGIN: f64 = 1e-6;

/// The answer of one LP: the extreme value of `sign · x_j` for one case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SideValue {
    /// The optimum of `min sign·x_j` (a value the backend proves, e.g. its dual bound).
    Value(f64),
    /// The case's relaxation is infeasible.
    Infeasible,
    /// The LP did not finish.
    Unknown,
}

/// Checks the queries' column indices against a form with `n` columns.
pub(crate) fn validate(queries: &[RangeQuery], n: usize) -> Result<(), BackendError> {
    for q in queries {
        let bad = std::iter::once(q.column).chain(q.cases.iter().flatten().map(|&(j, _)| j)).find(|&j| j >= n);
        if let Some(j) = bad {
            return Err(BackendError::InvalidOption {
                option: "RangeQuery::column",
                value: j.to_string(),
                expected: "a column index of the standard form",
            });
        }
    }
    Ok(())
}

/// The ranges of `queries` over `form`, with `side(case, column, sign)` solving one LP
/// `min sign·x_column` under the case's fixings. Shared by every backend's
/// [`Backend::relaxation_ranges`]; `deadline` stops it (the rest is [`Range::Unknown`]).
pub(crate) fn ranges_by_sides(
    form: &StandardForm,
    queries: &[RangeQuery],
    deadline: Option<Instant>,
    mut side: impl FnMut(&[(usize, f64)], usize, f64) -> Result<SideValue, BackendError>,
) -> Result<(Vec<Range>, TightenStats), BackendError> {
    let start = Instant::now();
    validate(queries, form.num_cols())?;
    let mut stats = TightenStats::default();
    let mut out = Vec::with_capacity(queries.len());
    let unconditional = [Vec::new()];
    for q in queries {
        let cases: &[Vec<(usize, f64)>] = if q.cases.is_empty() { &unconditional } else { &q.cases };
        let (old_lo, old_hi) = (form.columns[q.column].lb, form.columns[q.column].ub);
        let margin = (SAFETY_MARGIN * (old_hi - old_lo)).max(1e-9);
        let mut range: Option<(f64, f64)> = None;
        let mut unknown = false;
        'cases: for case in cases {
            // A case fixing a column outside its bounds holds no point.
            if case.iter().any(|&(j, v)| v < form.columns[j].lb - 1e-9 || v > form.columns[j].ub + 1e-9) {
                continue;
            }
            let mut ends = [0.0; 2];
            for (k, sign) in [1.0, -1.0].into_iter().enumerate() {
                if deadline.is_some_and(|d| Instant::now() >= d) {
                    unknown = true;
                    break 'cases;
                }
                stats.lps += 1;
                match side(case, q.column, sign)? {
                    SideValue::Value(v) if v.is_finite() => ends[k] = sign * v,
                    SideValue::Infeasible => continue 'cases,
                    _ => {
                        unknown = true;
                        break 'cases;
                    }
                }
            }
            let (lo, hi) = (ends[0] - margin, ends[1] + margin);
            range = Some(range.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
        }
        out.push(if unknown {
            Range::Unknown
        } else {
            match range {
                Some((lo, hi)) => {
                    let (lo, hi) = (lo.max(old_lo), hi.min(old_hi));
                    // Crossed ends (an LP answer outside the old box) are not trusted.
                    if lo <= hi {
                        Range::Bounds { lo, hi }
                    } else {
                        Range::Unknown
                    }
                }
                None => Range::Empty,
            }
        });
    }
    stats.seconds = start.elapsed().as_secs_f64();
    Ok((out, stats))
}

/// The backend-independent [`Backend::relaxation_ranges`]: one [`Backend::solve`] per LP.
pub fn relaxation_ranges_by_solves<B: Backend + ?Sized>(
    backend: &B,
    form: &StandardForm,
    queries: &[RangeQuery],
    opts: &SolveOptions,
) -> Result<(Vec<Range>, TightenStats), BackendError> {
    let mut lp = form.clone();
    for c in &mut lp.columns {
        c.integer = false;
    }
    lp.sos1.clear();
    lp.priorities.clear();
    lp.sense = Sense::Minimize;
    let deadline = opts.time_limit.map(|t| Instant::now() + t);
    let mut o = opts.clone();
    o.start = None;
    o.progress = None;
    ranges_by_sides(form, queries, deadline, |case, j, sign| {
        let mut case_lp = lp.clone();
        for &(k, value) in case {
            case_lp.columns[k].lb = value;
            case_lp.columns[k].ub = value;
        }
        set_linear_objective(&mut case_lp, j, sign);
        o.time_limit = deadline.map(|d| d.saturating_duration_since(Instant::now()).max(Duration::from_millis(1)));
        let report = backend.solve(&case_lp, &o)?;
        Ok(match report.status {
            Status::Infeasible => SideValue::Infeasible,
            Status::Optimal => report.bound.or(report.objective).map_or(SideValue::Unknown, SideValue::Value),
            _ => SideValue::Unknown,
        })
    })
}

/// Sets the objective to `sign · x_j`.
fn set_linear_objective(form: &mut StandardForm, j: usize, sign: f64) {
    let mut linear = vec![0.0; form.num_cols()];
    linear[j] = sign;
    form.objective = QuadObjective {
        constant: 0.0,
        linear: linear.clone(),
        hessian: Vec::new(),
        squares: SquareDecomposition { constant: 0.0, linear, terms: Vec::new(), from_model: true },
    };
}
