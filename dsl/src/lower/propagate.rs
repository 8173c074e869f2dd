//! Bound propagation: linear rows → tighter column bounds.
//!
//! **Source form:** rows `lb ≤ Σ a_j x_j ≤ ub` and column bounds.
//! **Target form:** the same rows, with column bounds tightened by interval arithmetic:
//! for each row and column `k`, `a_k x_k ≤ ub − min(Σ_{j≠k} a_j x_j)` and
//! `a_k x_k ≥ lb − max(Σ_{j≠k} a_j x_j)`, integer bounds rounded inwards. Repeated to a fixed
//! point or a pass limit. Crossed bounds prove the model infeasible; the error names the rows
//! that last tightened each side of the column.
//!
//! Derived bounds are widened by a tiny margin, relative to the bound and to the magnitude of the
//! row's terms, so that rounding never cuts off a feasible point; an update smaller than
//! [`PropagationOptions::min_improvement`] (relative to the column's range) is not applied, which
//! guarantees termination.
//!
//! Two drivers share the row rule: [`propagate`] sweeps every row (the lowering's pass), and
//! [`LocalPropagation`] follows one change through the rows it reaches (the on/off check fixes
//! each switch in turn, and a sweep per switch made that check quadratic in the model's size).

use crate::standard_form::{Column, Row};

/// Settings of the propagation pass.
#[derive(Clone, Debug, PartialEq)]
pub struct PropagationOptions {
    /// Run the pass at all.
    pub enabled: bool,
    /// Largest number of sweeps over the rows.
    pub max_passes: usize,
    /// Smallest relative improvement of a bound that counts.
    pub min_improvement: f64,
    /// Tolerance for declaring bounds crossed.
    pub feasibility_tol: f64,
}

impl Default for PropagationOptions {
    fn default() -> Self {
        PropagationOptions { enabled: true, max_passes: 20, min_improvement: 1e-6, feasibility_tol: 1e-9 }
    }
}

/// What the pass did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PropagationStats {
    /// Sweeps performed.
    pub passes: usize,
    /// Bound changes applied.
    pub tightenings: usize,
}

/// Bounds crossed: the column, its bounds, and the rows that produced them.
#[derive(Clone, Debug, PartialEq)]
pub struct Crossed {
    /// Column index.
    pub column: usize,
    /// Derived lower bound.
    pub lb: f64,
    /// Derived upper bound.
    pub ub: f64,
    /// Names of the rows involved.
    pub rows: Vec<String>,
}

/// Interval `[min, max]` of `Σ a_j x_j` over the column bounds, with the number of infinite
/// contributions on each side (so that "all but one term" sums stay finite).
struct Activity {
    min: f64,
    max: f64,
    min_inf: usize,
    max_inf: usize,
    /// Σ of the finite |contributions|: the magnitude that rounding errors scale with.
    mag: f64,
}

fn activity(row: &Row, cols: &[Column]) -> Activity {
    let mut a = Activity { min: 0.0, max: 0.0, min_inf: 0, max_inf: 0, mag: 0.0 };
    for &(j, c) in &row.coeffs {
        let (lo, hi) = if c > 0.0 { (c * cols[j].lb, c * cols[j].ub) } else { (c * cols[j].ub, c * cols[j].lb) };
        if lo.is_finite() {
            a.min += lo;
            a.mag += lo.abs();
        } else {
            a.min_inf += 1;
        }
        if hi.is_finite() {
            a.max += hi;
            a.mag += hi.abs();
        } else {
            a.max_inf += 1;
        }
    }
    a
}

/// `b` moved outwards by a margin relative to itself and to `scale`, the magnitude of the
/// terms it was computed from (`(rhs − Σ others)/a` loses digits when they cancel).
fn widen(b: f64, up: bool, scale: f64) -> f64 {
    let eps = 1e-12 * (1.0 + b.abs() + scale);
    if up {
        b + eps
    } else {
        b - eps
    }
}

/// Which row last moved each side of each column, for the infeasibility report.
struct Why {
    lb: Vec<Option<usize>>,
    ub: Vec<Option<usize>>,
}

/// Tightens the bounds of `row`'s columns from the row (one visit), pushing every column it
/// moves onto `moved`.
fn tighten_row(
    ri: usize,
    rows: &[Row],
    cols: &mut [Column],
    opts: &PropagationOptions,
    why: &mut Why,
    stats: &mut PropagationStats,
    moved: &mut Vec<usize>,
) -> Result<(), Crossed> {
    let row = &rows[ri];
    let act = activity(row, cols);
    for &(k, a) in &row.coeffs {
        let (klo, khi) = if a > 0.0 { (a * cols[k].lb, a * cols[k].ub) } else { (a * cols[k].ub, a * cols[k].lb) };
        // min / max of the other terms
        let rest_min = if klo.is_finite() {
            (act.min_inf == 0).then_some(act.min - klo)
        } else {
            (act.min_inf == 1).then_some(act.min)
        };
        let rest_max = if khi.is_finite() {
            (act.max_inf == 0).then_some(act.max - khi)
        } else {
            (act.max_inf == 1).then_some(act.max)
        };
        // a·x_k ≤ ub − rest_min ; a·x_k ≥ lb − rest_max
        let mut new_lb = f64::NEG_INFINITY;
        let mut new_ub = f64::INFINITY;
        let (mut lb_scale, mut ub_scale) = (0.0, 0.0);
        if let (Some(rm), true) = (rest_min, row.ub.is_finite()) {
            let t = (row.ub - rm) / a;
            let sc = (row.ub.abs() + act.mag) / a.abs();
            if a > 0.0 {
                new_ub = t;
                ub_scale = sc;
            } else {
                new_lb = t;
                lb_scale = sc;
            }
        }
        if let (Some(rm), true) = (rest_max, row.lb.is_finite()) {
            let t = (row.lb - rm) / a;
            let sc = (row.lb.abs() + act.mag) / a.abs();
            if a > 0.0 {
                if t > new_lb {
                    (new_lb, lb_scale) = (t, sc);
                }
            } else if t < new_ub {
                (new_ub, ub_scale) = (t, sc);
            }
        }
        let col = &mut cols[k];
        let range = col.ub - col.lb;
        let thresh = opts.min_improvement * if range.is_finite() { range.max(1e-6) } else { 1.0 };
        let mut changed = false;
        if new_lb.is_finite() {
            let mut nl = widen(new_lb, false, lb_scale);
            if col.integer {
                nl = (nl - 1e-9).ceil();
            }
            if nl > col.lb + thresh {
                col.lb = nl;
                why.lb[k] = Some(ri);
                stats.tightenings += 1;
                changed = true;
            }
        }
        if new_ub.is_finite() {
            let mut nu = widen(new_ub, true, ub_scale);
            if col.integer {
                nu = (nu + 1e-9).floor();
            }
            if nu < col.ub - thresh {
                col.ub = nu;
                why.ub[k] = Some(ri);
                stats.tightenings += 1;
                changed = true;
            }
        }
        if changed {
            moved.push(k);
        }
        if col.lb > col.ub + opts.feasibility_tol * (1.0 + col.lb.abs()) {
            // `ri` usually is one of the two already: keep each row once, in order.
            let mut names: Vec<String> = Vec::new();
            for r in [why.lb[k], why.ub[k], Some(ri)].into_iter().flatten() {
                if !names.contains(&rows[r].name) {
                    names.push(rows[r].name.clone());
                }
            }
            return Err(Crossed { column: k, lb: col.lb, ub: col.ub, rows: names });
        }
        if col.lb > col.ub {
            // crossed only by rounding noise: collapse onto the midpoint
            let mid = 0.5 * (col.lb + col.ub);
            col.lb = mid;
            col.ub = mid;
        }
    }
    Ok(())
}

/// Runs the pass over `rows`, tightening `cols` in place: sweeps over every row until a sweep
/// changes nothing or [`PropagationOptions::max_passes`] sweeps have run.
pub fn propagate(cols: &mut [Column], rows: &[Row], opts: &PropagationOptions) -> Result<PropagationStats, Crossed> {
    let mut stats = PropagationStats::default();
    if !opts.enabled {
        return Ok(stats);
    }
    let mut why = Why { lb: vec![None; cols.len()], ub: vec![None; cols.len()] };
    let mut moved = Vec::new();
    for pass in 0..opts.max_passes {
        stats.passes = pass + 1;
        moved.clear();
        for ri in 0..rows.len() {
            tighten_row(ri, rows, cols, opts, &mut why, &mut stats, &mut moved)?;
        }
        if moved.is_empty() {
            break;
        }
    }
    Ok(stats)
}

/// Propagation of one change at a time over a fixed set of rows and base bounds: each call of
/// [`LocalPropagation::fix`] sets one column's bounds and visits only the rows it reaches (a
/// worklist: a row is visited again when one of its columns moves), so its cost follows the
/// change's reach, not the model's size. The next call starts again from the base bounds.
///
/// Each row is visited at most [`PropagationOptions::max_passes`] times per call, the
/// counterpart of the sweeps' limit. `opts.enabled` is not consulted: the caller asked for it.
pub struct LocalPropagation<'a> {
    rows: &'a [Row],
    opts: PropagationOptions,
    base: Vec<(f64, f64)>,
    cols: Vec<Column>,
    /// The rows of each column.
    col_rows: Vec<Vec<usize>>,
    why: Why,
    /// Columns whose bounds differ from `base` (each once), and their marks.
    touched: Vec<usize>,
    is_touched: Vec<bool>,
    /// Visits per row in this call, and the rows visited.
    visits: Vec<usize>,
    visited: Vec<usize>,
    /// Rows waiting for a visit, and their marks (a call that ends in a crossing leaves some).
    queue: std::collections::VecDeque<usize>,
    queued: Vec<bool>,
}

impl<'a> LocalPropagation<'a> {
    /// Prepares propagation over `rows` from the bounds of `cols`. A column whose bounds cross
    /// (by rounding noise) starts collapsed onto their midpoint, as the row rule would leave it.
    ///
    /// Only the changes made by [`LocalPropagation::fix`] are propagated: for the result to be
    /// as tight as a sweep's, `cols` should already be a fixed point of the sweeps over `rows`.
    pub fn new(mut cols: Vec<Column>, rows: &'a [Row], opts: &PropagationOptions) -> Self {
        let mut col_rows: Vec<Vec<usize>> = vec![Vec::new(); cols.len()];
        for (ri, row) in rows.iter().enumerate() {
            for &(k, _) in &row.coeffs {
                col_rows[k].push(ri);
            }
        }
        for c in cols.iter_mut().filter(|c| c.lb > c.ub) {
            let mid = 0.5 * (c.lb + c.ub);
            (c.lb, c.ub) = (mid, mid);
        }
        let n = cols.len();
        LocalPropagation {
            rows,
            opts: opts.clone(),
            base: cols.iter().map(|c| (c.lb, c.ub)).collect(),
            cols,
            col_rows,
            why: Why { lb: vec![None; n], ub: vec![None; n] },
            touched: Vec::new(),
            is_touched: vec![false; n],
            visits: vec![0; rows.len()],
            visited: Vec::new(),
            queue: std::collections::VecDeque::new(),
            queued: vec![false; rows.len()],
        }
    }

    /// Restores the base bounds of every column the previous call moved.
    fn reset(&mut self) {
        for &k in &self.touched {
            (self.cols[k].lb, self.cols[k].ub) = self.base[k];
            self.why.lb[k] = None;
            self.why.ub[k] = None;
            self.is_touched[k] = false;
        }
        self.touched.clear();
        for &r in &self.visited {
            self.visits[r] = 0;
        }
        self.visited.clear();
        for r in self.queue.drain(..) {
            self.queued[r] = false;
        }
    }

    fn touch(&mut self, k: usize) {
        if !self.is_touched[k] {
            self.is_touched[k] = true;
            self.touched.push(k);
        }
    }

    /// Sets column `k`'s bounds to `[lb, ub]` (from the base bounds) and propagates the change.
    /// Returns the columns with their propagated bounds, or the crossing that proves the
    /// change infeasible. `stats.passes` is the largest number of visits of one row.
    pub fn fix(&mut self, k: usize, lb: f64, ub: f64) -> Result<(&[Column], PropagationStats), Crossed> {
        self.reset();
        self.touch(k);
        self.cols[k].lb = lb;
        self.cols[k].ub = ub;
        let mut stats = PropagationStats::default();
        if self.opts.max_passes > 0 {
            for &r in &self.col_rows[k] {
                self.queued[r] = true;
                self.queue.push_back(r);
            }
        }
        let mut moved = Vec::new();
        while let Some(r) = self.queue.pop_front() {
            self.queued[r] = false;
            if self.visits[r] == 0 {
                self.visited.push(r);
            }
            self.visits[r] += 1;
            stats.passes = stats.passes.max(self.visits[r]);
            moved.clear();
            let result = tighten_row(r, self.rows, &mut self.cols, &self.opts, &mut self.why, &mut stats, &mut moved);
            for &j in &moved {
                self.touch(j);
            }
            result?;
            for &j in &moved {
                for &s in &self.col_rows[j] {
                    if !self.queued[s] && self.visits[s] < self.opts.max_passes {
                        self.queued[s] = true;
                        self.queue.push_back(s);
                    }
                }
            }
        }
        Ok((&self.cols, stats))
    }
}
