//! The perspective reformulation of on/off squares: each `w·s²` whose inner value `s = cᵀx + d`
//! the model forces to 0 when a binary `z` is 0 ([`SquareTerm::on`]) leaves the Hessian and
//! becomes `w·t` with a new column `t ∈ [0, max s²]` and the rotated second-order cone
//! `s² ≤ t·z`.
//!
//! At every integer point the two objectives agree (`z = 1`: `t = s²`; `z = 0`: `s = 0`, so
//! `t = 0`), so the optimum is unchanged. Between integer points the cone is the convex hull
//! of the two cases (Frangioni and Gentile's perspective relaxation): with `z = ½` the square
//! costs `2s²` instead of `s²`, so a relaxation that splits a finger's force over two facets at
//! `z = ½` each no longer gets it at a quarter of its cost.
//!
//! As a Clarabel cone block `b − Ax ∈ SOC(3)` the cone reads
//!
//! ```text
//! (t + z + σ,  t − z − σ,  2(cᵀx + d))  ∈  SOC(3)        ⇔   t·(z + σ) ≥ s²,  t + z + σ ≥ 0
//! ```
//!
//! with `σ = 0`. At a node where `z` is fixed to 0 that cone has no interior (every feasible
//! point lies on its boundary, `t + z = |t − z|`), which interior-point methods handle badly, so
//! there the relaxation uses `σ = 1` instead: `t ≥ s²`, which is implied by the model's `s = 0`
//! and is exactly as tight at `z = 0` (see [`cone_rhs`]). Any `σ ≥ 0` is valid.
//!
//! The dual bound treats a cone block like a row side: for `y` in the (self-dual) cone,
//! `yᵀ(b − Ax) ≥ 0` at every feasible point, so `yᵀ(Ax − b) ≤ 0` enters the Lagrangian as a
//! linear term (see the `bound` module); `y` is Clarabel's cone multiplier moved into the cone.

use super::problem::Problem;
use mico_dsl::standard_form::SquareDecomposition;
use mico_dsl::StandardForm;
use std::collections::BTreeMap;

/// One on/off square moved into a cone.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PerspectiveTerm {
    /// Weight `w > 0`.
    pub weight: f64,
    /// Coefficients `c` of the inner value over the form's columns.
    pub coeffs: Vec<(usize, f64)>,
    /// Constant `d` of the inner value.
    pub offset: f64,
    /// The binary column `z`.
    pub z: usize,
    /// The epigraph column `t` (after the form's columns).
    pub t: usize,
}

impl PerspectiveTerm {
    /// The inner value `cᵀx + d`.
    pub fn inner(&self, x: &[f64]) -> f64 {
        self.coeffs.iter().map(|&(j, c)| c * x[j]).sum::<f64>() + self.offset
    }

    /// The entries `(row i, column j, a_ij)` of `A` in the block `b − Ax ∈ SOC(3)` (rows
    /// `−(t + z)`, `−(t − z)`, `−2cᵀx`); the right-hand sides `b` are [`cone_rhs`]'s.
    pub fn cone_entries(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        [(0, self.t, -1.0), (0, self.z, -1.0), (1, self.t, -1.0), (1, self.z, 1.0)]
            .into_iter()
            .chain(self.coeffs.iter().map(|&(j, c)| (2, j, -2.0 * c)))
    }
}

/// The perspective terms of a problem (none when the reformulation is off or does not apply).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Perspective {
    /// The terms; their `t` columns are the problem's last columns, in order.
    pub terms: Vec<PerspectiveTerm>,
    /// Number of columns of the standard form (the `t` columns follow them).
    pub form_cols: usize,
}

impl Perspective {
    /// True when no square was moved into a cone.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// `Σ_k w_k (s_k² − t_k)`: what turns the reformulated objective at `x` into the form's
    /// objective (the `t` columns are ignored, the squares evaluated where they are).
    pub fn objective_correction(&self, x: &[f64]) -> f64 {
        self.terms
            .iter()
            .map(|k| {
                let s = k.inner(x);
                k.weight * (s * s - x[k.t])
            })
            .sum()
    }

    /// A point of the form's columns extended with `t_k = s_k²` (capped at its upper bound).
    pub fn extend_point(&self, x: &[f64], ub: &[f64]) -> Vec<f64> {
        let mut out = x.to_vec();
        for k in &self.terms {
            let s = k.inner(x);
            out.push((s * s).min(ub[k.t]));
        }
        out
    }
}

/// The right-hand sides of every cone block for a relaxation over the box with upper bounds
/// `ub`: `σ = 1` where `z` is fixed to 0 (see the module documentation), `σ = 0` elsewhere.
pub(crate) fn cone_rhs(perspective: &Perspective, ub: &[f64]) -> Vec<f64> {
    let mut b = Vec::with_capacity(3 * perspective.terms.len());
    for k in &perspective.terms {
        let sigma = if ub[k.z] <= 0.0 { 1.0 } else { 0.0 };
        b.extend([sigma, -sigma, 2.0 * k.offset]);
    }
    b
}

/// The interval of `cᵀx + d` over the columns' bounds, when finite.
fn inner_range(lb: &[f64], ub: &[f64], coeffs: &[(usize, f64)], offset: f64) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (offset, offset);
    for &(j, c) in coeffs {
        let (a, b) = if c >= 0.0 { (c * lb[j], c * ub[j]) } else { (c * ub[j], c * lb[j]) };
        lo += a;
        hi += b;
    }
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

/// Rewrites `p` (built from `form`) with every eligible on/off square in a cone: its switch is a
/// binary column still open in the box `lb ≤ x ≤ ub` (the root's, after propagation and
/// probing) and its inner value is bounded over that box, which also gives each `t` its upper
/// bound. A square whose binary the root box already fixes stays a plain square: at `z = 1` it
/// is the square itself, and at `z = 0` the model forces `s = 0`. Cones for such binaries cost
/// accuracy: on the curved push, whose root probing fixes 9 binaries, they left every node
/// relaxation `AlmostSolved` and a leaf unresolved (a `numerical_error` status). `lb` and `ub` gain the `t` columns'
/// bounds. Returns `p` unchanged when the objective is not the model's own sum of squares or no
/// square qualifies. The objective's other squares, linear part and constant are rebuilt from
/// the decomposition (the same function as the Hessian form).
pub(crate) fn apply(mut p: Problem, form: &StandardForm, lb: &mut Vec<f64>, ub: &mut Vec<f64>) -> Problem {
    let sq: &SquareDecomposition = &form.objective.squares;
    let n = p.n;
    if !sq.from_model
        || lb.len() != n
        || ub.len() != n
        || sq.linear.len() > n
        || sq.terms.iter().any(|t| t.coeffs.iter().any(|&(j, _)| j >= n))
    {
        return p;
    }
    let binary = |z: usize| z < n && p.integer[z] && p.lb[z] >= 0.0 && p.ub[z] <= 1.0;
    let mut terms = Vec::new();
    let mut t_ub = Vec::new();
    let mut q: Vec<f64> = (0..n).map(|j| sq.linear.get(j).copied().unwrap_or(0.0)).collect();
    let mut c0 = sq.constant;
    let mut h: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    for term in &sq.terms {
        let range = inner_range(lb, ub, &term.coeffs, term.offset);
        if let (Some(z), Some((lo, hi))) = (term.on.filter(|&z| binary(z) && lb[z] < ub[z]), range) {
            terms.push(PerspectiveTerm {
                weight: term.weight,
                coeffs: term.coeffs.clone(),
                offset: term.offset,
                z,
                t: n + terms.len(),
            });
            t_ub.push((lo * lo).max(hi * hi));
            continue;
        }
        // w(cᵀx + d)² = w(cᵀx)² + 2wd·cᵀx + wd², and w(cᵀx)² = ½xᵀPx with P = 2w·ccᵀ (stored
        // once per pair i ≤ j, as `Problem::hess` wants)
        let mut c: BTreeMap<usize, f64> = BTreeMap::new();
        for &(j, a) in &term.coeffs {
            *c.entry(j).or_insert(0.0) += a;
        }
        c0 += term.weight * term.offset * term.offset;
        for (&i, &ci) in &c {
            q[i] += 2.0 * term.weight * term.offset * ci;
            for (&j, &cj) in c.range(i..) {
                *h.entry((j, i)).or_insert(0.0) += 2.0 * term.weight * ci * cj;
            }
        }
    }
    if terms.is_empty() {
        return p;
    }
    let k = terms.len();
    for (term, ub_t) in terms.iter().zip(&t_ub) {
        q.push(term.weight);
        p.lb.push(0.0);
        p.ub.push(*ub_t);
        p.integer.push(false);
        p.col_rows.push(Vec::new());
        p.col_groups.push(Vec::new());
        lb.push(0.0);
        ub.push(*ub_t);
    }
    if !p.priority.is_empty() {
        p.priority.extend(std::iter::repeat_n(0, k));
    }
    p.hess = h.into_iter().filter(|e| e.1 != 0.0).map(|((j, i), v)| (i, j, v)).collect();
    p.q_scale = q.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    p.q = q;
    p.c0 = c0;
    p.perspective = Perspective { terms, form_cols: n };
    p.n = n + k;
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use mico_dsl::{lower, LinearConstraint, LowerOptions, Model, QuadExpr, VarSpec};

    /// `3x² (on z) + 2(y + ½)² + 0.7z − x`, `x ∈ [−2z, 2z]`, `y ∈ [−1, 1]`.
    fn form() -> StandardForm {
        let mut m = Model::new("persp");
        let z = m.add_var(VarSpec::binary().named("z")).unwrap();
        let x = m.add_var(VarSpec::continuous(-2.0, 2.0).named("x")).unwrap();
        let y = m.add_var(VarSpec::continuous(-1.0, 1.0).named("y")).unwrap();
        m.add(LinearConstraint::leq(x - 2.0 * z, 0.0)).unwrap();
        m.add(LinearConstraint::geq(x + 2.0 * z, 0.0)).unwrap();
        let mut cost = QuadExpr::new();
        cost.add_square_on(3.0, x.into(), z);
        cost.add_square(2.0, y + 0.5);
        cost.linear += 0.7 * z;
        cost.linear -= 1.0 * x;
        m.minimize(cost).unwrap();
        lower(&m, &LowerOptions::default()).unwrap().form
    }

    #[test]
    fn the_reformulation_keeps_the_forms_objective() {
        let form = form();
        let n = form.num_cols();
        let p = Problem::from_form(&form, 1e-6).unwrap();
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        let p = apply(p, &form, &mut lb, &mut ub);
        assert_eq!(p.perspective.terms.len(), 1);
        assert_eq!((p.n, lb.len(), ub.len()), (n + 1, n + 1, n + 1));
        assert_eq!((lb[n], ub[n]), (0.0, 4.0));
        for point in [[1.0, 1.5, -0.3], [0.0, 0.0, 0.9], [0.4, -0.8, 0.2]] {
            let mut x = vec![0.0; n];
            for (c, v) in form.columns.iter().zip(&mut x) {
                *v = match c.name.as_str() {
                    "z" => point[0],
                    "x" => point[1],
                    "y" => point[2],
                    _ => 0.0,
                };
            }
            let ext = p.perspective.extend_point(&x, &ub);
            let want = form.objective.value(&x);
            // the form's objective whatever t is
            for t in [ext[n], 0.0, 3.0] {
                let mut e = ext.clone();
                e[n] = t;
                assert!((p.objective(&e) - want).abs() <= 1e-12, "{point:?}, t = {t}");
            }
            // the reformulated objective itself (w·t for the square) at t = s²
            let raw = p.objective(&ext) - p.perspective.objective_correction(&ext);
            assert!((raw - want).abs() <= 1e-12, "{point:?}: {raw} vs {want}");
        }
    }

    #[test]
    fn a_switch_fixed_off_shifts_its_cone_into_the_interior() {
        let form = form();
        let p = Problem::from_form(&form, 1e-6).unwrap();
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        let p = apply(p, &form, &mut lb, &mut ub);
        let z = p.perspective.terms[0].z;
        assert_eq!(cone_rhs(&p.perspective, &ub), vec![0.0, 0.0, 0.0]);
        ub[z] = 0.0;
        assert_eq!(cone_rhs(&p.perspective, &ub), vec![1.0, -1.0, 0.0]);
    }

    #[test]
    fn a_switch_the_root_box_fixes_keeps_its_plain_square() {
        let form = form();
        let p = Problem::from_form(&form, 1e-6).unwrap();
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        let open = apply(p.clone(), &form, &mut lb.clone(), &mut ub.clone());
        let z = open.perspective.terms[0].z;
        for v in [0.0, 1.0] {
            let (mut l, mut u) = (lb.clone(), ub.clone());
            (l[z], u[z]) = (v, v);
            let fixed = apply(p.clone(), &form, &mut l, &mut u);
            assert_eq!(fixed.perspective.terms.len(), open.perspective.terms.len() - 1, "z = {v}");
            assert!(fixed.perspective.terms.iter().all(|t| t.z != z), "z = {v}: no cone for it");
            assert!(fixed.hess.len() > open.hess.len(), "z = {v}: its square is in the Hessian");
        }
    }

    #[test]
    fn a_factorised_hessian_is_left_alone() {
        let mut form = form();
        form.objective.squares.from_model = false;
        let p = Problem::from_form(&form, 1e-6).unwrap();
        let (mut lb, mut ub) = (p.lb.clone(), p.ub.clone());
        let n = p.n;
        let p = apply(p, &form, &mut lb, &mut ub);
        assert!(p.perspective.is_empty());
        assert_eq!((p.n, lb.len()), (n, n));
    }
}
