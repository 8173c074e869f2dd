//! The model: variables, linear constraints, indicators, bilinear equalities, groups, objective.

use crate::bilinear::{Bilinear, Envelope, Partition};
use crate::constraint::LinearConstraint;
use crate::disjunction::Disjunction;
use crate::error::ModelError;
use crate::expr::{LinExpr, QuadExpr};
use crate::group::Group;
use crate::indicator::Indicator;
use crate::var::{Var, VarData, VarKind, VarSpec};
use std::collections::HashMap;

/// Handle to a linear constraint of a model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ConstraintId(pub usize);
/// Handle to an indicator constraint of a model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct IndicatorId(pub usize);
/// Handle to a bilinear equality of a model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BilinearId(pub usize);
/// Handle to an exactly-one / at-most-one group of a model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct GroupId(pub usize);
/// Handle to a disjunction of a model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DisjunctionId(pub usize);

/// Minimise or maximise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Sense {
    /// Minimise (the objective must be convex).
    #[default]
    Minimize,
    /// Maximise (the objective must be concave).
    Maximize,
}

/// The objective: a sense and a quadratic expression.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Objective {
    /// Minimise or maximise.
    pub sense: Sense,
    /// What to optimise.
    pub expr: QuadExpr,
}

/// A mixed-integer convex model, free of anything solver-specific.
///
/// ```
/// use mico_dsl::{Bilinear, Indicator, LinearConstraint, Model, VarSpec};
/// let mut m = Model::new("quickstart");
/// let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
/// let y = m.add_var(VarSpec::continuous(-1.0, 1.0).named("y")).unwrap();
/// let w = m.add_var(VarSpec::free().named("w")).unwrap();
/// let z = m.add_var(VarSpec::binary().named("z")).unwrap();
/// m.add(LinearConstraint::leq(x + 2.0 * y, 3.0).named("cap")).unwrap();
/// m.add(Indicator::new(z, true, LinearConstraint::geq(x, 1.0))).unwrap();
/// m.add(Bilinear::new(w, x, y).pieces(4)).unwrap();
/// m.minimize((x - 2.0).square() + w - 5.0 * z).unwrap();
/// assert_eq!(m.num_vars(), 4);
/// ```
#[derive(Clone, Debug, Default)]
pub struct Model {
    name: String,
    vars: Vec<VarData>,
    var_names: HashMap<String, Var>,
    constraints: Vec<LinearConstraint>,
    indicators: Vec<Indicator>,
    bilinears: Vec<Bilinear>,
    groups: Vec<Group>,
    disjunctions: Vec<Disjunction>,
    objective: Objective,
    row_names: HashMap<String, String>,
}

/// Anything that can be added to a model with [`Model::add`].
pub trait AddToModel {
    /// The handle returned.
    type Handle;
    /// Validates `self` against the model and stores it.
    fn add_to(self, model: &mut Model) -> Result<Self::Handle, ModelError>;
}

impl Model {
    /// An empty model.
    pub fn new(name: impl Into<String>) -> Self {
        Model { name: name.into(), ..Model::default() }
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Adds a variable.
    pub fn add_var(&mut self, spec: VarSpec) -> Result<Var, ModelError> {
        let index = self.vars.len();
        let name = spec.name.unwrap_or_else(|| format!("x{index}"));
        let (lb, ub) = match spec.kind {
            VarKind::Binary => (spec.lb.max(0.0), spec.ub.min(1.0)),
            _ => (spec.lb, spec.ub),
        };
        if lb.is_nan() || ub.is_nan() || lb > ub || lb == f64::INFINITY || ub == f64::NEG_INFINITY {
            return Err(ModelError::InvalidBounds { var: name, lb: spec.lb, ub: spec.ub });
        }
        if self.var_names.contains_key(&name) {
            return Err(ModelError::DuplicateName { what: "variable", name });
        }
        let v = Var(index);
        self.var_names.insert(name.clone(), v);
        self.vars.push(VarData { name, kind: spec.kind, lb, ub, priority: spec.priority });
        Ok(v)
    }

    /// Adds `n` variables named `name[i]`.
    pub fn add_vars(&mut self, name: &str, n: usize, spec: VarSpec) -> Result<Vec<Var>, ModelError> {
        (0..n).map(|i| self.add_var(spec.clone().named(format!("{name}[{i}]")))).collect()
    }

    /// Adds an `n1 × n2` family named `name[i][j]`, indexed as `p[i][j]`.
    ///
    /// ```
    /// use mico_dsl::{Model, VarSpec};
    /// let mut m = Model::new("demo");
    /// let p = m.add_vars_2d("p", 2, 5, VarSpec::continuous(-1.0, 1.0)).unwrap();
    /// assert_eq!(m.var(p[1][3]).name, "p[1][3]");
    /// ```
    pub fn add_vars_2d(
        &mut self,
        name: &str,
        n1: usize,
        n2: usize,
        spec: VarSpec,
    ) -> Result<Vec<Vec<Var>>, ModelError> {
        (0..n1)
            .map(|i| (0..n2).map(|j| self.add_var(spec.clone().named(format!("{name}[{i}][{j}]")))).collect())
            .collect()
    }

    /// Adds a constraint, indicator, bilinear equality, group or disjunction; returns its handle.
    pub fn add<T: AddToModel>(&mut self, item: T) -> Result<T::Handle, ModelError> {
        item.add_to(self)
    }

    /// Sets the objective to minimise `expr`, which must be convex.
    pub fn minimize(&mut self, expr: impl Into<QuadExpr>) -> Result<(), ModelError> {
        self.set_objective(Sense::Minimize, expr.into())
    }

    /// Sets the objective to maximise `expr`, which must be concave.
    pub fn maximize(&mut self, expr: impl Into<QuadExpr>) -> Result<(), ModelError> {
        self.set_objective(Sense::Maximize, expr.into())
    }

    /// Sets the objective, checking its curvature against the sense.
    pub fn set_objective(&mut self, sense: Sense, expr: QuadExpr) -> Result<(), ModelError> {
        self.check_quad_vars("objective", &expr)?;
        crate::convexity::check_curvature(self, sense, &expr)?;
        self.objective = Objective { sense, expr };
        Ok(())
    }

    /// Replaces a variable's bounds.
    pub fn set_bounds(&mut self, v: Var, lb: f64, ub: f64) -> Result<(), ModelError> {
        self.check_var("set_bounds", v)?;
        let data = &mut self.vars[v.0];
        if lb.is_nan() || ub.is_nan() || lb > ub {
            return Err(ModelError::InvalidBounds { var: data.name.clone(), lb, ub });
        }
        data.lb = lb;
        data.ub = ub;
        Ok(())
    }

    /// Sets a variable's branching priority (higher first; see [`VarSpec::priority`]).
    pub fn set_priority(&mut self, v: Var, priority: i32) -> Result<(), ModelError> {
        self.check_var("set_priority", v)?;
        self.vars[v.0].priority = priority;
        Ok(())
    }

    /// Number of variables.
    pub fn num_vars(&self) -> usize {
        self.vars.len()
    }

    /// A variable's data. Panics on a handle from another model; use [`Model::try_var`] otherwise.
    pub fn var(&self, v: Var) -> &VarData {
        &self.vars[v.0]
    }

    /// A variable's data, or `None` for a foreign handle.
    pub fn try_var(&self, v: Var) -> Option<&VarData> {
        self.vars.get(v.0)
    }

    /// All variables, by index.
    pub fn vars(&self) -> &[VarData] {
        &self.vars
    }

    /// The variable with this name.
    pub fn var_by_name(&self, name: &str) -> Option<Var> {
        self.var_names.get(name).copied()
    }

    /// Linear constraints.
    pub fn constraints(&self) -> &[LinearConstraint] {
        &self.constraints
    }

    /// Indicator constraints.
    pub fn indicators(&self) -> &[Indicator] {
        &self.indicators
    }

    /// Bilinear equalities.
    pub fn bilinears(&self) -> &[Bilinear] {
        &self.bilinears
    }

    /// Replaces a bilinear equality's partition of u (e.g. to refine it at a plan's value);
    /// the new envelope is validated against the current bounds.
    pub fn set_partition(&mut self, id: BilinearId, partition: Partition) -> Result<(), ModelError> {
        let count = self.bilinears.len();
        let b =
            self.bilinears.get_mut(id.0).ok_or(ModelError::UnknownHandle { what: "bilinear", index: id.0, count })?;
        let old = std::mem::replace(&mut b.partition, partition);
        if let Err(e) = self.envelope(id) {
            self.bilinears[id.0].partition = old;
            return Err(e);
        }
        Ok(())
    }

    /// Sets the branching priority of a bilinear equality's cell binaries (see
    /// [`Bilinear::priority`]).
    pub fn set_bilinear_priority(&mut self, id: BilinearId, priority: i32) -> Result<(), ModelError> {
        let count = self.bilinears.len();
        let b =
            self.bilinears.get_mut(id.0).ok_or(ModelError::UnknownHandle { what: "bilinear", index: id.0, count })?;
        b.priority = priority;
        Ok(())
    }

    /// Groups.
    pub fn groups(&self) -> &[Group] {
        &self.groups
    }

    /// Disjunctions.
    pub fn disjunctions(&self) -> &[Disjunction] {
        &self.disjunctions
    }

    /// Replaces the lowering of every disjunction (e.g. to compare the two on one model).
    pub fn set_disjunction_lowering(&mut self, lowering: crate::DisjunctionLowering) {
        for d in &mut self.disjunctions {
            d.lowering = lowering;
        }
    }

    /// The objective.
    pub fn objective(&self) -> &Objective {
        &self.objective
    }

    /// The display name of a constraint (given or generated).
    pub fn constraint_name(&self, id: ConstraintId) -> String {
        self.constraints[id.0].name.clone().unwrap_or_else(|| format!("c{}", id.0))
    }

    /// The display name of an indicator.
    pub fn indicator_name(&self, id: IndicatorId) -> String {
        self.indicators[id.0].constraint.name.clone().unwrap_or_else(|| format!("ind{}", id.0))
    }

    /// The display name of a bilinear equality.
    pub fn bilinear_name(&self, id: BilinearId) -> String {
        self.bilinears[id.0].name.clone().unwrap_or_else(|| format!("bil{}", id.0))
    }

    /// The display name of a group.
    pub fn group_name(&self, id: GroupId) -> String {
        self.groups[id.0].name.clone().unwrap_or_else(|| format!("grp{}", id.0))
    }

    /// The display name of a disjunction.
    pub fn disjunction_name(&self, id: DisjunctionId) -> String {
        self.disjunctions[id.0].name.clone().unwrap_or_else(|| format!("disj{}", id.0))
    }

    /// The display name of constraint `j` of arm `k` of a disjunction (given or generated).
    pub fn arm_constraint_name(&self, id: DisjunctionId, k: usize, j: usize) -> String {
        let d = &self.disjunctions[id.0];
        d.arms[k].constraints[j].name.clone().unwrap_or_else(|| format!("{}_a{k}_{j}", self.disjunction_name(id)))
    }

    /// The envelope of a bilinear equality over the model's current variable bounds.
    /// (Lowering uses the propagated bounds, which may be tighter.)
    pub fn envelope(&self, id: BilinearId) -> Result<Envelope, ModelError> {
        let b = &self.bilinears[id.0];
        let u = &self.vars[b.u.0];
        let v = &self.vars[b.v.0];
        Envelope::new((u.lb, u.ub), (v.lb, v.ub), &b.partition, b.split_v_at_zero)
            .map_err(|source| ModelError::Envelope { name: self.bilinear_name(id), source })
    }

    // ---- validation helpers ---------------------------------------------------------------

    pub(crate) fn check_var(&self, context: &str, v: Var) -> Result<(), ModelError> {
        if v.0 < self.vars.len() {
            Ok(())
        } else {
            Err(ModelError::UnknownVar { context: context.to_string(), index: v.0, count: self.vars.len() })
        }
    }

    fn check_binary(&self, context: &str, v: Var) -> Result<(), ModelError> {
        self.check_var(context, v)?;
        let d = &self.vars[v.0];
        let binary_like = d.kind == VarKind::Binary || (d.kind == VarKind::Integer && d.lb >= 0.0 && d.ub <= 1.0);
        if binary_like {
            Ok(())
        } else {
            Err(ModelError::NotBinary {
                context: context.to_string(),
                var: d.name.clone(),
                kind: format!("{:?}", d.kind),
            })
        }
    }

    fn check_lin_vars(&self, context: &str, e: &LinExpr) -> Result<(), ModelError> {
        for &(v, a) in &e.terms {
            self.check_var(context, v)?;
            if a.is_nan() {
                return Err(ModelError::NotANumber {
                    context: context.into(),
                    what: format!("coefficient of `{}`", self.vars[v.0].name),
                });
            }
        }
        if e.constant.is_nan() {
            return Err(ModelError::NotANumber { context: context.into(), what: "constant".into() });
        }
        Ok(())
    }

    fn check_quad_vars(&self, context: &str, q: &QuadExpr) -> Result<(), ModelError> {
        for s in &q.squares {
            self.check_lin_vars(context, &s.expr)?;
            if let Some(on) = s.on {
                self.check_binary(&format!("{context}: on/off square"), on)?;
            }
            if s.weight.is_nan() {
                return Err(ModelError::NotANumber { context: context.into(), what: "square weight".into() });
            }
        }
        for &(a, b, c) in &q.products {
            self.check_var(context, a)?;
            self.check_var(context, b)?;
            if c.is_nan() {
                return Err(ModelError::NotANumber { context: context.into(), what: "product coefficient".into() });
            }
        }
        self.check_lin_vars(context, &q.linear)
    }

    fn check_linear_constraint(&self, context: &str, c: &LinearConstraint) -> Result<(), ModelError> {
        self.check_lin_vars(context, &c.expr)?;
        if c.lb.is_nan() || c.ub.is_nan() {
            return Err(ModelError::NotANumber { context: context.into(), what: "bound".into() });
        }
        Ok(())
    }

    fn claim_row_name(&mut self, name: &Option<String>, what: &str) -> Result<(), ModelError> {
        if let Some(n) = name {
            if self.row_names.contains_key(n) {
                return Err(ModelError::DuplicateName { what: "constraint", name: n.clone() });
            }
            self.row_names.insert(n.clone(), what.to_string());
        }
        Ok(())
    }
}

impl AddToModel for LinearConstraint {
    type Handle = ConstraintId;
    fn add_to(self, m: &mut Model) -> Result<ConstraintId, ModelError> {
        let ctx = self.name.clone().unwrap_or_else(|| format!("c{}", m.constraints.len()));
        m.check_linear_constraint(&format!("constraint `{ctx}`"), &self)?;
        m.claim_row_name(&self.name, "constraint")?;
        m.constraints.push(self);
        Ok(ConstraintId(m.constraints.len() - 1))
    }
}

impl AddToModel for Indicator {
    type Handle = IndicatorId;
    fn add_to(self, m: &mut Model) -> Result<IndicatorId, ModelError> {
        let name = self.constraint.name.clone().unwrap_or_else(|| format!("ind{}", m.indicators.len()));
        let ctx = format!("indicator `{name}`");
        m.check_binary(&ctx, self.binary)?;
        m.check_linear_constraint(&ctx, &self.constraint)?;
        if let Some(o) = &self.big_m {
            for value in [o.lower, o.upper].into_iter().flatten() {
                if !value.is_finite() || value < 0.0 {
                    return Err(ModelError::InvalidBigM { name, value });
                }
            }
        }
        m.claim_row_name(&self.constraint.name, "indicator")?;
        m.indicators.push(self);
        Ok(IndicatorId(m.indicators.len() - 1))
    }
}

impl AddToModel for Bilinear {
    type Handle = BilinearId;
    fn add_to(self, m: &mut Model) -> Result<BilinearId, ModelError> {
        let name = self.name.clone().unwrap_or_else(|| format!("bil{}", m.bilinears.len()));
        let ctx = format!("bilinear `{name}`");
        for v in [self.w, self.u, self.v] {
            m.check_var(&ctx, v)?;
        }
        match &self.partition {
            Partition::Uniform(0) => {
                return Err(ModelError::Envelope { name, source: crate::bilinear::EnvelopeError::ZeroPieces })
            }
            Partition::Breakpoints(b)
                if b.len() < 2 || b.windows(2).any(|w| w[0].partial_cmp(&w[1]) != Some(std::cmp::Ordering::Less)) =>
            {
                let (lo, hi) = (m.vars[self.u.0].lb, m.vars[self.u.0].ub);
                return Err(ModelError::Envelope {
                    name,
                    source: crate::bilinear::EnvelopeError::BadBreakpoints { breaks: b.clone(), lo, hi },
                });
            }
            _ => {}
        }
        m.claim_row_name(&self.name, "bilinear")?;
        m.bilinears.push(self);
        Ok(BilinearId(m.bilinears.len() - 1))
    }
}

impl AddToModel for Group {
    type Handle = GroupId;
    fn add_to(self, m: &mut Model) -> Result<GroupId, ModelError> {
        let name = self.name.clone().unwrap_or_else(|| format!("grp{}", m.groups.len()));
        if self.vars.is_empty() {
            return Err(ModelError::EmptyGroup { name });
        }
        for &v in &self.vars {
            m.check_binary(&format!("group `{name}`"), v)?;
        }
        m.claim_row_name(&self.name, "group")?;
        m.groups.push(self);
        Ok(GroupId(m.groups.len() - 1))
    }
}

impl AddToModel for Disjunction {
    type Handle = DisjunctionId;
    fn add_to(self, m: &mut Model) -> Result<DisjunctionId, ModelError> {
        let name = self.name.clone().unwrap_or_else(|| format!("disj{}", m.disjunctions.len()));
        let ctx = format!("disjunction `{name}`");
        if self.arms.is_empty() {
            return Err(ModelError::EmptyDisjunction { name });
        }
        let mut selectors = std::collections::HashMap::new();
        for (k, arm) in self.arms.iter().enumerate() {
            m.check_binary(&ctx, arm.binary)?;
            if let Some(first) = selectors.insert(arm.binary, k) {
                return Err(ModelError::DuplicateArmBinary {
                    name,
                    var: m.vars[arm.binary.0].name.clone(),
                    arms: (first, k),
                });
            }
        }
        let mut owner = std::collections::HashMap::new();
        for (k, arm) in self.arms.iter().enumerate() {
            for &v in &arm.local {
                m.check_var(&ctx, v)?;
                if let Some(first) = owner.insert(v, k) {
                    if first != k {
                        return Err(ModelError::SharedLocalVar {
                            name,
                            var: m.vars[v.0].name.clone(),
                            arms: (first, k),
                        });
                    }
                }
            }
        }
        for (k, arm) in self.arms.iter().enumerate() {
            let arm_ctx = format!("{ctx}, arm {k}");
            for c in &arm.constraints {
                m.check_linear_constraint(&arm_ctx, c)?;
            }
            let used =
                arm.constraints.iter().flat_map(|c| c.expr.terms.iter().map(|t| t.0)).chain(arm.local.iter().copied());
            for v in used {
                if selectors.contains_key(&v) {
                    return Err(ModelError::ArmUsesSelector { name, arm: k, var: m.vars[v.0].name.clone() });
                }
                if let Some(&o) = owner.get(&v) {
                    if o != k {
                        return Err(ModelError::SharedLocalVar { name, var: m.vars[v.0].name.clone(), arms: (o, k) });
                    }
                }
            }
        }
        // Names: the disjunction's own, then every named arm constraint (all or nothing).
        let mut names: Vec<Option<String>> = vec![self.name.clone()];
        names.extend(self.arms.iter().flat_map(|a| a.constraints.iter().map(|c| c.name.clone())));
        let mut fresh = std::collections::HashSet::new();
        for n in names.iter().flatten() {
            if m.row_names.contains_key(n) || !fresh.insert(n.clone()) {
                return Err(ModelError::DuplicateName { what: "constraint", name: n.clone() });
            }
        }
        for n in &names {
            m.claim_row_name(n, "disjunction")?;
        }
        m.disjunctions.push(self);
        Ok(DisjunctionId(m.disjunctions.len() - 1))
    }
}
