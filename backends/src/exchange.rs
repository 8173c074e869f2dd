//! Incumbents shared between solves of the same form running at once (the race's entrants,
//! [`crate::race`]): each publishes the feasible points it finds, and each adopts a published
//! point that beats its own incumbent.
//!
//! Why: the two backends find good points and prove bounds on different scenes. HiGHS's
//! first outer-approximation round often has the optimal plan long before either backend has a
//! proof, and `bnb` prunes far more of its tree once it holds that plan as its cutoff (on the
//! in-place rotation, 38 nodes instead of 78 with the optimum given as the start).
//!
//! **Soundness.** The exchange keeps a point only after checking it against the form (bounds,
//! integrality, rows and SOS1 sets, within the publisher's tolerances) and evaluating the
//! form's own objective there, so an adopting backend's verdict rests on a point that is
//! feasible for the form: its proof of optimality is its own bound against that point's cost,
//! as with any incumbent it found itself.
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
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// How a backend's note on the points it adopted begins.
pub(crate) const NOTE_PREFIX: &str = "exchange: ";

/// A backend's account of the points it adopted from an exchange ("adopted 1 from highs"),
/// `None` when it adopted none.
pub fn summary(report: &crate::SolveReport) -> Option<&str> {
    report.notes.iter().find_map(|n| n.strip_prefix(NOTE_PREFIX))
}

/// The note a backend adds after adopting points, counted by publisher; `None` for none.
pub(crate) fn adoption_note(adopted: &std::collections::BTreeMap<&'static str, u64>, how: &str) -> Option<String> {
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
    /// An empty exchange for `form`. A point is kept when every bound and row holds within
    /// `feasibility_tol` (relative to the row's size, as `bnb` measures it) and every integer
    /// column is within `integrality_tol` of an integer.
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

    /// Bounds, integrality, rows and SOS1 sets of the form at `x`.
    fn is_feasible(&self, x: &[f64]) -> bool {
        let f = &*self.form;
        let tol = self.feasibility_tol;
        if x.len() != f.num_cols() || x.iter().any(|v| !v.is_finite()) {
            return false;
        }
        let columns_ok = f.columns.iter().zip(x).all(|(c, &v)| {
            let scale = v.abs().max(1.0);
            c.lb - v <= tol * scale
                && v - c.ub <= tol * scale
                && (!c.integer || (v - v.round()).abs() <= self.integrality_tol)
        });
        let rows_ok = f.rows.iter().all(|r| {
            let mut scale = r.coeffs.iter().map(|&(j, a)| (a * x[j]).abs()).sum::<f64>().max(1.0);
            for b in [r.lb, r.ub] {
                if b.is_finite() {
                    scale = scale.max(b.abs());
                }
            }
            r.violation(x) <= tol * scale
        });
        let sets_ok = f.sos1.iter().all(|s| {
            let on = s.columns.iter().filter(|&&j| x[j].abs() > self.integrality_tol).count();
            match s.kind {
                GroupKind::AtMostOne => on <= 1,
                GroupKind::ExactlyOne => on == 1,
            }
        });
        columns_ok && rows_ok && sets_ok
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mico_dsl::{lower, Group, LinExpr, LinearConstraint, LowerOptions, Model, VarSpec};

    /// Columns a, b (exactly one), x ∈ [0, 4] with x ≤ 4a; cost (x − 3)².
    fn pick_one() -> StandardForm {
        let mut m = Model::new("pick");
        let a = m.add_var(VarSpec::binary().named("a")).unwrap();
        let b = m.add_var(VarSpec::binary().named("b")).unwrap();
        let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
        m.add(Group::exactly_one([a, b])).unwrap();
        m.add(LinearConstraint::leq(1.0 * x - 4.0 * a, 0.0)).unwrap();
        m.minimize((LinExpr::term(x, 1.0) + LinExpr::constant(-3.0)).square()).unwrap();
        let form = lower(&m, &LowerOptions::default()).unwrap().form;
        assert_eq!(form.num_cols(), 3);
        form
    }

    #[test]
    fn keeps_only_feasible_improving_points_and_counts_them() {
        let form = pick_one();
        let ex = IncumbentExchange::new(&form, 1e-7, 1e-6);
        assert_eq!(ex.generation(), 0);
        assert_eq!(ex.publish(&[1.0, 1.0, 0.0], "t"), None, "two of an exactly-one set");
        assert_eq!(ex.publish(&[0.0, 0.0, 0.0], "t"), None, "none of an exactly-one set");
        assert_eq!(ex.publish(&[0.5, 0.5, 0.0], "t"), None, "fractional");
        assert_eq!(ex.publish(&[0.0, 1.0, 1.0], "t"), None, "row x ≤ 4a broken");
        assert_eq!(ex.publish(&[1.0, 0.0, 4.5], "t"), None, "x above its bound");
        assert_eq!(ex.publish(&[1.0, 0.0, f64::NAN], "t"), None, "not a number");
        assert_eq!(ex.publish(&[1.0, 0.0], "t"), None, "too short");
        assert_eq!(ex.publish(&[0.0, 1.0, 0.0], "t"), Some(1), "cost 9");
        assert_eq!(ex.generation(), 1);
        assert_eq!(ex.publish(&[1.0, 0.0, 2.0], "u"), Some(2), "cost 1");
        assert_eq!(ex.publish(&[1.0, 0.0, 4.0], "t"), None, "cost 1 is no improvement on cost 1");
        let p = ex.newer_than(1).unwrap();
        assert_eq!((p.cost, p.from, p.generation), (1.0, "u", 2));
        assert!(ex.newer_than(2).is_none());
        assert!(ex.serves(&form));
        let mut other = form.clone();
        other.rows.clear();
        assert!(!ex.serves(&other));
    }

    #[test]
    fn a_row_holds_within_its_relative_tolerance() {
        let form = pick_one();
        let ex = IncumbentExchange::new(&form, 1e-7, 1e-6);
        // x − 4a ≤ 0 off by 2e-7 on a row of size 4: within 1e-7 · 4
        assert_eq!(ex.publish(&[1.0, 0.0, 4.0 + 2e-7], "t"), Some(1));
        let ex = IncumbentExchange::new(&form, 1e-7, 1e-6);
        assert_eq!(ex.publish(&[1.0, 0.0, 4.0 + 1e-5], "t"), None);
    }
}
