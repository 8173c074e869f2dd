//! Evaluating a point against the original model, kind by kind.

use crate::error::ModelError;
use crate::model::Model;

/// The worst violation of one kind of requirement, and where it occurred.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Violation {
    /// The largest violation (0 when every item of this kind holds exactly).
    pub value: f64,
    /// The name of the worst item, when any is violated.
    pub at: Option<String>,
}

impl Violation {
    fn record(&mut self, value: f64, at: impl FnOnce() -> String) {
        if value > self.value {
            self.value = value;
            self.at = Some(at());
        }
    }
}

/// Worst violations of a point, each kind separately (absolute units of the model).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CheckReport {
    /// Variable bounds.
    pub bounds: Violation,
    /// Distance of integer variables from the nearest integer.
    pub integrality: Violation,
    /// Linear constraints.
    pub linear: Violation,
    /// Indicator constraints whose binary (rounded at 0.5) is active.
    pub indicators: Violation,
    /// Exactly-one and at-most-one rows.
    pub groups: Violation,
    /// Disjunctions: their exactly-one (at-most-one) row, the constraints of every active arm,
    /// and the local variables of every inactive arm (see [`crate::Disjunction::violation`]).
    pub disjunctions: Violation,
    /// Distance of `(u, v, w)` from the piecewise McCormick envelope (what a relaxation obeys).
    pub envelopes: Violation,
    /// The exact bilinear residual `|w − u·v|` (which a relaxation may leave).
    pub bilinear_exact: Violation,
    /// The objective value at the point.
    pub objective: f64,
}

impl CheckReport {
    /// The worst violation over every kind except the exact bilinear residual.
    pub fn worst_relaxed(&self) -> f64 {
        [
            &self.bounds,
            &self.integrality,
            &self.linear,
            &self.indicators,
            &self.groups,
            &self.disjunctions,
            &self.envelopes,
        ]
        .iter()
        .map(|v| v.value)
        .fold(0.0, f64::max)
    }

    /// True when every kind except the exact bilinear residual is within `tol`.
    pub fn passes_relaxed(&self, tol: f64) -> bool {
        self.worst_relaxed() <= tol
    }

    /// True when every kind, the exact bilinear residual included, is within `tol`.
    pub fn passes_exact(&self, tol: f64) -> bool {
        self.passes_relaxed(tol) && self.bilinear_exact.value <= tol
    }

    /// One line per kind, for logs.
    pub fn summary(&self) -> String {
        let row = |k: &str, v: &Violation| format!("{k:<14} {:.3e} {}\n", v.value, v.at.as_deref().unwrap_or(""));
        [
            row("bounds", &self.bounds),
            row("integrality", &self.integrality),
            row("linear", &self.linear),
            row("indicators", &self.indicators),
            row("groups", &self.groups),
            row("disjunctions", &self.disjunctions),
            row("envelopes", &self.envelopes),
            row("bilinear", &self.bilinear_exact),
        ]
        .concat()
    }
}

impl Model {
    /// Evaluates a point (one value per variable, by [`crate::Var::index`]) against this model:
    /// bounds, integrality, linear rows, indicator semantics, groups, disjunctions, and for bilinear terms both
    /// the envelope and the exact residual. Each kind's worst violation is reported separately.
    ///
    /// ```
    /// use mico_dsl::{Bilinear, Model, VarSpec};
    /// let mut m = Model::new("demo");
    /// let u = m.add_var(VarSpec::continuous(0.0, 1.0)).unwrap();
    /// let v = m.add_var(VarSpec::continuous(0.0, 1.0)).unwrap();
    /// let w = m.add_var(VarSpec::free()).unwrap();
    /// m.add(Bilinear::new(w, u, v)).unwrap();
    /// // (0.5, 0.5, 0) is inside the plain McCormick envelope, but 0.25 away from u·v
    /// let r = m.check(&[0.5, 0.5, 0.0]).unwrap();
    /// assert_eq!(r.envelopes.value, 0.0);
    /// assert_eq!(r.bilinear_exact.value, 0.25);
    /// ```
    pub fn check(&self, values: &[f64]) -> Result<CheckReport, ModelError> {
        self.check_with_envelopes(values, None)
    }

    /// Like [`Model::check`], but measures bilinear terms against the given envelopes (one per
    /// bilinear, in order) — the ones lowering actually used, over propagated bounds and refined
    /// breakpoints (see [`crate::StandardForm::envelopes`]) — instead of the model's own bounds.
    pub fn check_with_envelopes(
        &self,
        values: &[f64],
        envelopes: Option<&[crate::Envelope]>,
    ) -> Result<CheckReport, ModelError> {
        if values.len() != self.num_vars() {
            return Err(ModelError::WrongValueCount { expected: self.num_vars(), got: values.len() });
        }
        let mut r = CheckReport::default();
        for (i, d) in self.vars().iter().enumerate() {
            let x = values[i];
            let bv = if x.is_nan() { f64::INFINITY } else { (d.lb - x).max(x - d.ub).max(0.0) };
            r.bounds.record(bv, || d.name.clone());
            if d.kind.is_integer() {
                r.integrality.record((x - x.round()).abs(), || d.name.clone());
            }
        }
        for (i, c) in self.constraints().iter().enumerate() {
            r.linear.record(c.violation(values), || self.constraint_name(crate::ConstraintId(i)));
        }
        for (i, ind) in self.indicators().iter().enumerate() {
            if ind.is_active(values) {
                r.indicators.record(ind.constraint.violation(values), || self.indicator_name(crate::IndicatorId(i)));
            }
        }
        for (i, g) in self.groups().iter().enumerate() {
            r.groups.record(g.violation(values), || self.group_name(crate::GroupId(i)));
        }
        for (i, d) in self.disjunctions().iter().enumerate() {
            r.disjunctions.record(d.violation(values), || self.disjunction_name(crate::DisjunctionId(i)));
        }
        for (i, b) in self.bilinears().iter().enumerate() {
            let id = crate::BilinearId(i);
            let (u, v, w) = (values[b.u.index()], values[b.v.index()], values[b.w.index()]);
            r.bilinear_exact.record((w - u * v).abs(), || self.bilinear_name(id));
            let viol = match envelopes.and_then(|e| e.get(i)) {
                Some(env) => env.violation(u, v, w),
                None => self.envelope(id)?.violation(u, v, w),
            };
            r.envelopes.record(viol, || self.bilinear_name(id));
        }
        r.objective = self.objective().expr.eval(values);
        Ok(r)
    }
}
