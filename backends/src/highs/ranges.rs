//! Bound tightening on HiGHS: one LP (the form with every column continuous), warm-started
//! from one solve to the next while only column bounds (the case's fixings) and costs (the
//! column whose range is wanted) change. A dual-simplex re-solve after such a change takes a
//! few pivots, against a full model build per LP in the generic path.

use super::driver::Highs;
use super::milp::{build, ObjectiveSpec};
use crate::tighten::{ranges_by_sides, SideValue};
use crate::{BackendError, Range, RangeQuery, SolveOptions, TightenStats};
use mico_dsl::StandardForm;
use std::time::Instant;

/// [`crate::Backend::relaxation_ranges`] for HiGHS.
pub(crate) fn relaxation_ranges(
    form: &StandardForm,
    queries: &[RangeQuery],
    opts: &SolveOptions,
) -> Result<(Vec<Range>, TightenStats), BackendError> {
    opts.validate()?;
    let deadline = opts.time_limit.map(|t| Instant::now() + t);
    let mut built = build(form, ObjectiveSpec::Zero, true)?;
    let h: &mut Highs = &mut built.highs;
    h.set_option("output_flag", false)?;
    h.set_option("log_to_console", false)?;
    h.set_option("threads", 1i32)?;
    h.set_option("primal_feasibility_tolerance", opts.feasibility_tol)?;
    // Presolve would rebuild the reduced LP after every bound change and lose the basis.
    h.set_option("presolve", "off")?;
    if opts.interrupt.is_some() {
        h.enable_interrupt(opts.interrupt.clone())?;
    }
    let mut costs = vec![0.0; h.num_cols()];
    ranges_by_sides(form, queries, deadline, |case, j, sign| {
        if opts.interrupted() {
            // the caller stopped the solve: the rest is unknown, as after the deadline
            return Ok(SideValue::Unknown);
        }
        for &(k, v) in case {
            h.change_col_bounds(k, v, v)?;
        }
        costs[j] = sign;
        h.set_costs(&costs)?;
        costs[j] = 0.0;
        let left = deadline.map_or(f64::INFINITY, |d| d.saturating_duration_since(Instant::now()).as_secs_f64());
        h.set_option("time_limit", left.max(1e-3))?;
        let ran = h.run(1)?;
        let status = h.model_status();
        let value = if !ran {
            SideValue::Unknown
        } else if status == highs_sys::MODEL_STATUS_OPTIMAL {
            SideValue::Value(h.objective_value())
        } else if status == highs_sys::MODEL_STATUS_INFEASIBLE {
            SideValue::Infeasible
        } else {
            SideValue::Unknown
        };
        for &(k, _) in case {
            h.change_col_bounds(k, form.columns[k].lb, form.columns[k].ub)?;
        }
        Ok(value)
    })
}
