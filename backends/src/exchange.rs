//! Incumbents shared between solves of the same form running at once (the race's entrants,
//! [`crate::race`]): each publishes the feasible points it finds, and each adopts a published
//! point that beats its own incumbent.
//!
//! Why: the two backends find good points and prove bounds on different scenes. HiGHS's
//! first outer-approximation round often has the optimal plan long before either backend has a
//! proof, and `bnb` prunes far more of its tree once it holds that plan as its cutoff: in the
//! race on the 2-finger in-place rotation it adopts HiGHS's plan and decides in 45 nodes
//! instead of 78 (BENCHMARKS.md, "Sharing incumbents in the race").
//!
//! **Soundness.** The exchange keeps a point only after checking it against the form (bounds,
//! integrality, rows and SOS1 sets, within the exchange's own tolerances, see
//! [`point_is_feasible`]) and evaluating the form's own objective there. An adopting backend
//! checks the point again at its own tolerances (`bnb` repairs it by its fixed-integer QP when
//! it misses them; HiGHS rounds and clips it as it does its own points, and skips it when it
//! still misses them), so its verdict rests on a point feasible for the form at the solve's
//! tolerances: its proof of optimality is its own bound against that point's cost, as with any
//! incumbent it found itself.
//!
//! **Who publishes and adopts.** `bnb` publishes every incumbent and adopts between node
//! batches. HiGHS publishes every improving MIP solution of a MIP run (from its callback, the
//! moment it finds it) and the best point of each outer-approximation round, and adopts at the
//! start of each round; a linear-cost MIP (one run, no rounds) only publishes, and a model
//! without integer columns (one LP or QP) neither publishes nor adopts.
//!
//! ```
//! use mico_backends::exchange::IncumbentExchange;
//! use mico_dsl::{lower, LinearConstraint, LowerOptions, Model, VarSpec};
//!
//! let mut m = Model::new("knap");
//! let x = m.add_var(VarSpec::binary().named("x")).unwrap();
//! let y = m.add_var(VarSpec::binary().named("y")).unwrap();
//! m.add(LinearConstraint::leq(1.0 * x + 1.0 * y, 1.0)).unwrap();
//! m.maximize(2.0 * x + 3.0 * y).unwrap();
//! let form = lower(&m, &LowerOptions::default()).unwrap().form;
//!
//! let ex = IncumbentExchange::new(&form, 1e-7, 1e-6);
//! assert_eq!(ex.publish(&[1.0, 1.0], "test"), None, "violates the row");
//! assert_eq!(ex.publish(&[1.0, 0.0], "test"), Some(1));
//! assert_eq!(ex.publish(&[0.0, 1.0], "test"), Some(2), "better: −3 against −2 in minimisation form");
//! assert_eq!(ex.publish(&[1.0, 0.0], "test"), None, "worse than the one kept");
//! let best = ex.newer_than(0).unwrap();
//! assert_eq!((best.cost, best.x.as_slice()), (-3.0, &[0.0, 1.0][..]));
//! assert!(ex.newer_than(best.generation).is_none());
//! ```

use mico_dsl::{GroupKind, StandardForm};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// How a backend's note on the points it adopted begins.
pub(crate) const NOTE_PREFIX: &str = "exchange: ";

/// A backend's account of the points it adopted from an exchange ("adopted 1 from highs"),
/// `None` when it adopted none.
pub fn summary(report: &crate::SolveReport) -> Option<&str> {
    report.note_after(NOTE_PREFIX)
}

/// The note a backend adds after adopting points, counted by publisher; `None` for none.
pub(crate) fn adoption_note(adopted: &BTreeMap<&'static str, u64>, how: &str) -> Option<String> {
    if adopted.is_empty() {
        return None;
    }
    let parts: Vec<String> = adopted.iter().map(|(from, k)| format!("{k} from {from}")).collect();
    Some(format!("{NOTE_PREFIX}adopted {} {how}", parts.join(", ")))
}

/// A point kept by an [`IncumbentExchange`].
#[derive(Clone, Debug, PartialEq)]
pub struct SharedPoint {
    /// One value per column of the form.
    pub x: Vec<f64>,
    /// The form's objective at `x`, in minimisation form ([`StandardForm::objective_value`]).
    pub cost: f64,
    /// Who published it (a backend's name).
    pub from: &'static str,
    /// Its number: each kept point gets the next one, starting at 1.
    pub generation: u64,
}

/// The best feasible point published so far for one form (see the module documentation).
#[derive(Debug)]
pub struct IncumbentExchange {
    form: Arc<StandardForm>,
    feasibility_tol: f64,
    integrality_tol: f64,
    best: Mutex<Option<SharedPoint>>,
    generation: AtomicU64,
}

impl IncumbentExchange {
    /// An empty exchange for (a copy of) `form`. A point is kept when [`point_is_feasible`]
    /// holds at `feasibility_tol` and `integrality_tol`; the race uses the solve's
    /// [`crate::SolveOptions::feasibility_tol`] and [`crate::BnbSettings::integrality_tol`].
    pub fn new(form: &StandardForm, feasibility_tol: f64, integrality_tol: f64) -> Self {
        IncumbentExchange {
            form: Arc::new(form.clone()),
            feasibility_tol,
            integrality_tol,
            best: Mutex::new(None),
            generation: AtomicU64::new(0),
        }
    }

    /// True when `form` is the form this exchange was made for (a backend solving another
    /// form, e.g. a presolved copy, must neither publish nor adopt).
    pub fn serves(&self, form: &StandardForm) -> bool {
        *self.form == *form
    }

    /// The number of the newest kept point, 0 when none; cheap, for polling.
    pub fn generation(&self) -> u64 {
        self.generation.load(Ordering::Acquire)
    }

    /// Offers a point of the form's columns. It is kept when it is feasible (see
    /// [`IncumbentExchange::new`]) and strictly cheaper than the point kept; the generation it
    /// was kept under is returned.
    pub fn publish(&self, x: &[f64], from: &'static str) -> Option<u64> {
        if !self.is_feasible(x) {
            return None;
        }

        let cost = self.form.objective_value(x);
        if !cost.is_finite() {
            return None;
        }
        let mut best = self.best.lock().ok()?;
        if best.as_ref().is_some_and(|b| cost >= b.cost) {
            return None;
        }
        let generation = self.generation.load(Ordering::Acquire) + 1;
        *best = Some(SharedPoint { x: x.to_vec(), cost, from, generation });
        self.generation.store(generation, Ordering::Release);
        Some(generation)
    }

    /// The kept point when it is newer than `generation`.
    pub fn newer_than(&self, generation: u64) -> Option<SharedPoint> {
        if self.generation() <= generation {
            return None;
        }
        self.best.lock().ok()?.clone()
    }

    /// Bounds, integrality, rows and SOS1 sets of the form at `x`, at this exchange's
    /// tolerances.
    fn is_feasible(&self, x: &[f64]) -> bool {
        point_is_feasible(&self.form, x, self.feasibility_tol, self.integrality_tol)
    }
}

/// True when `x` (one value per column of `form`) meets every column bound within
/// `feasibility_tol·max(1, |x_j|)`, puts every integer column within `integrality_tol` of an
/// integer, meets every row within `feasibility_tol` times the row's size (the largest of 1,
/// its finite sides and `Σ|a_j x_j|`, as `bnb` measures it), and has at most one (exactly one)
/// nonzero in every at-most-one (exactly-one) SOS1 set. A column index outside `x` (a
/// malformed form) makes the point infeasible rather than a panic.
pub fn point_is_feasible(form: &StandardForm, x: &[f64], feasibility_tol: f64, integrality_tol: f64) -> bool {
    let tol = feasibility_tol;
    if x.len() != form.num_cols() || x.iter().any(|v| !v.is_finite()) {
        return false;
    }
    let columns_ok = form.columns.iter().zip(x).all(|(c, &v)| {
        let scale = v.abs().max(1.0);
        c.lb - v <= tol * scale && v - c.ub <= tol * scale && (!c.integer || (v - v.round()).abs() <= integrality_tol)
    });
    let rows_ok = form.rows.iter().all(|r| {
        let mut activity = 0.0;
        let mut scale = 0.0f64;
        for &(j, a) in &r.coeffs {
            let Some(&v) = x.get(j) else { return false };
            activity += a * v;
            scale += (a * v).abs();
        }
        scale = scale.max(1.0);
        for b in [r.lb, r.ub] {
            if b.is_finite() {
                scale = scale.max(b.abs());
            }
        }
        (r.lb - activity).max(activity - r.ub) <= tol * scale
    });
    let sets_ok = form.sos1.iter().all(|s| {
        let mut on = 0usize;
        for &j in &s.columns {
            match x.get(j) {
                Some(v) if v.abs() > integrality_tol => on += 1,
                Some(_) => {}
                None => return false,
            }
        }
        match s.kind {
            GroupKind::AtMostOne => on <= 1,
            GroupKind::ExactlyOne => on == 1,
        }
    });
    columns_ok && rows_ok && sets_ok
}

#[cfg(test)]
mod tests {
    use super::*;
    use mico_dsl::{lower, Group, LinExpr, LinearConstraint, LowerOptions, Model, VarSpec};

    /// Columns a, b (exactly one), x ∈ [0, 4] with x ≤ 4a, and c, a binary in no row or set;
    /// cost (x − 3)². Without `group_row`, the exactly-one set has no row of its own, so a
    /// point can break the set alone.
    fn pick_one(group_row: bool) -> StandardForm {
        let mut m = Model::new("pick");
        let a = m.add_var(VarSpec::binary().named("a")).unwrap();
        let b = m.add_var(VarSpec::binary().named("b")).unwrap();
        let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
        m.add_var(VarSpec::binary().named("c")).unwrap();
        m.add(Group::exactly_one([a, b])).unwrap();
        m.add(LinearConstraint::leq(1.0 * x - 4.0 * a, 0.0)).unwrap();
        m.minimize((LinExpr::term(x, 1.0) + LinExpr::constant(-3.0)).square()).unwrap();
        let mut form = lower(&m, &LowerOptions::default()).unwrap().form;
        assert_eq!((form.num_cols(), form.sos1.len()), (4, 1));
        if !group_row {
            // the set's own row a + b = 1
            form.rows.retain(|r| r.coeffs != [(0, 1.0), (1, 1.0)]);
            assert_eq!(form.rows.len(), 1, "only x − 4a ≤ 0 is left");
        }
        form
    }

    #[test]
    fn each_check_rejects_on_its_own() {
        let form = pick_one(false);
        let ok = |x: &[f64]| point_is_feasible(&form, x, 1e-7, 1e-6);
        assert!(ok(&[1.0, 0.0, 2.0, 0.0]));
        assert!(!ok(&[1.0, 1.0, 0.0, 0.0]), "two of an exactly-one set (no row says so)");
        assert!(!ok(&[0.0, 0.0, 0.0, 0.0]), "none of an exactly-one set (no row says so)");
        assert!(!ok(&[1.0, 0.0, 2.0, 0.5]), "c fractional, in no row or set");
        assert!(!ok(&[1.0, 0.0, -0.5, 0.0]), "x below its bound, the row x − 4a ≤ 0 holds");
        assert!(!ok(&[0.0, 1.0, 1e-5, 0.0]), "x ≤ 4a = 0 broken by 1e-5, within x's bounds");
        assert!(ok(&[0.0, 1.0, 5e-8, 0.0]), "… and met within 1e-7");
        assert!(!ok(&[1.0, 0.0, f64::NAN, 0.0]), "not a number");
        assert!(!ok(&[1.0, 0.0, 2.0]), "too short");
    }

    #[test]
    fn a_malformed_form_makes_a_point_infeasible_not_a_panic() {
        let mut form = pick_one(true);
        form.sos1[0].columns.push(9);
        assert!(!point_is_feasible(&form, &[1.0, 0.0, 2.0, 0.0], 1e-7, 1e-6));
        let mut form = pick_one(true);
        form.rows[0].coeffs.push((9, 1.0));
        assert!(!point_is_feasible(&form, &[1.0, 0.0, 2.0, 0.0], 1e-7, 1e-6));
    }

    #[test]
    fn keeps_only_feasible_improving_points_and_counts_them() {
        let form = pick_one(true);
        let ex = IncumbentExchange::new(&form, 1e-7, 1e-6);
        assert_eq!(ex.generation(), 0);
        assert_eq!(ex.publish(&[0.0, 1.0, 1.0, 0.0], "t"), None, "row x ≤ 4a broken");
        assert_eq!(ex.generation(), 0);
        assert_eq!(ex.publish(&[0.0, 1.0, 0.0, 0.0], "t"), Some(1), "cost 9");
        assert_eq!(ex.generation(), 1);
        assert_eq!(ex.publish(&[1.0, 0.0, 2.0, 1.0], "u"), Some(2), "cost 1");
        assert_eq!(ex.publish(&[1.0, 0.0, 4.0, 0.0], "t"), None, "cost 1 is no improvement on cost 1");
        let p = ex.newer_than(1).unwrap();
        assert_eq!((p.cost, p.from, p.generation, p.x), (1.0, "u", 2, vec![1.0, 0.0, 2.0, 1.0]));
        assert!(ex.newer_than(2).is_none());
        assert!(ex.serves(&form));
        let mut other = form.clone();
        other.rows.clear();
        assert!(!ex.serves(&other));
    }

    #[test]
    fn a_row_holds_within_its_relative_tolerance() {
        let form = pick_one(true);
        // x − 4a ≤ 0 at a = 1: the row's size is |x| + |4a| = 8, so x = 4 + 6e-7 (6e-7 over,
        // within 1e-7 · 8) passes and x = 4 + 9e-7 does not; x's bound is widened to 5 so that
        // only the row decides
        let mut wide = form.clone();
        wide.columns[2].ub = 5.0;
        assert!(point_is_feasible(&wide, &[1.0, 0.0, 4.0 + 6e-7, 0.0], 1e-7, 1e-6));
        assert!(!point_is_feasible(&wide, &[1.0, 0.0, 4.0 + 9e-7, 0.0], 1e-7, 1e-6));
        let ex = IncumbentExchange::new(&wide, 1e-7, 1e-6);
        assert_eq!(ex.publish(&[1.0, 0.0, 4.0 + 6e-7, 0.0], "t"), Some(1));
    }
}
