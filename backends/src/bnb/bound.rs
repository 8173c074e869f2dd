//! Valid lower bounds from the dual side, and checks of Clarabel's certificates.
//!
//! # The bound
//!
//! A node's problem is `min f(x) = c₀ + qᵀx + ½xᵀPx` (P ⪰ 0) over the rows
//! `σ_k a_kᵀx ≤ σ_k b_k` (one per row side `k`, `σ_k = ±1`; equalities with `=`) and the
//! node's box `l ≤ x ≤ u`. Let `z_k` be any multipliers with `z_k ≥ 0` on inequality sides and
//! of any sign on equalities (we take Clarabel's `z`, clamped into that cone). For every
//! feasible `x`, `Σ_k z_k σ_k (a_kᵀx − b_k) ≤ 0`, so
//!
//! ```text
//! f(x) ≥ c₀ + qᵀx + ½xᵀPx + Σ_k z_k σ_k (a_kᵀx − b_k)               (weak duality)
//! ```
//!
//! For any `x̂`, convexity gives `½xᵀPx ≥ −½x̂ᵀPx̂ + (Px̂)ᵀx` (it is `½(x−x̂)ᵀP(x−x̂) ≥ 0`).
//! With the reduced-cost residual `r = Px̂ + q + Σ_k z_k σ_k a_k`,
//!
//! ```text
//! f(x) ≥ c₀ − ½x̂ᵀPx̂ − Σ_k z_k σ_k b_k + rᵀx ≥ c₀ − ½x̂ᵀPx̂ − Σ_k z_k σ_k b_k + Σ_j min(r_j l_j, r_j u_j)
//! ```
//!
//! for every `x` in the box, hence for the node's optimum: this is the bound (in the brief's
//! notation `y = −σz`, `g(x̂, y) = −½x̂ᵀPx̂ + bᵀy + Σ_j min(r_j l_j, r_j u_j)`). It holds for any
//! `x̂` and any sign-correct `z`, so an inexact, early-stopped or failed interior-point solve still
//! gives a valid (if weaker) bound; at an exact optimum with `x̂ = x*` it equals the optimum (the
//! box multipliers are exactly the parts of `r`). The column bounds are deliberately *not* taken
//! from Clarabel's bound rows: the `min` over the box chooses the best bound multipliers
//! exactly, so the bound is as tight as the row multipliers allow. `x̂` is Clarabel's `x`
//! clipped into the box.
//!
//! **Infinite bounds.** The box is the node's box after propagation ([`super::presolve`]), so a
//! column that is unbounded in the model but bounded by its rows contributes finitely. For the
//! columns whose needed side (`l_j` when `r_j > 0`, `u_j` when `r_j < 0`) is still infinite and
//! that have curvature (`P_jj > 0`), `x̂` is moved on those columns to make their residuals
//! vanish (`P_UU δ = −r_U`; any `x̂` is allowed, so this is exact, not a tolerance). A remaining
//! term `r_j x_j` with an infinite needed side (a column without curvature) is **accepted only
//! when `|r_j| ≤ RESIDUAL_TOL · max(1, |q_j| + |(Px̂)_j| + Σ_k |z_k a_kj|)`**, contributing
//! `r_j x̂_j`; those acceptances are counted and reported in the solve's notes. A larger residual
//! makes the bound unavailable (`−∞`; the node then keeps its parent's bound).
//!
//! Finally the bound is lowered by `8 ε Σ|terms|` to cover the rounding of the sums.
//!
//! **Cone blocks.** A perspective block `b_c − A_c x ∈ K` (K a second-order cone, see
//! [`super::perspective`]) with a multiplier `y ∈ K` (K is self-dual) gives
//! `yᵀ(A_c x − b_c) ≤ 0` at every feasible point: a linear term exactly like a row side's, so it
//! adds `A_cᵀy` to `r` and `yᵀb_c` to the sum of the right-hand sides. Clarabel's `y` is moved
//! into the cone first (`y₀ ← max(y₀, ‖y₁..‖)`; any point of the cone is valid). The Farkas check
//! sums the blocks the same way.
//!
//! # Infeasibility
//!
//! A Farkas certificate is multipliers `z` (same signs) with, for the summed inequality
//! `wᵀx ≤ β` (`w = Σ z_k σ_k a_k`, `β = Σ z_k σ_k b_k`), `min over the box of wᵀx > β`. We check
//! Clarabel's `z` against the node box ourselves ([`farkas_holds`]); see the search for how
//! Clarabel's statuses are used.

use super::problem::Problem;
use super::relaxation::RowSide;

/// Multipliers of the perspective cone blocks (three per term) and the right-hand sides the
/// solve used; empty slices when the problem has no blocks.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ConeDuals<'a> {
    /// Clarabel's multipliers, three per block.
    pub y: &'a [f64],
    /// The blocks' right-hand sides, three per block.
    pub rhs: &'a [f64],
}

/// Block `k`'s multiplier moved into the second-order cone (`y₀ ≥ ‖(y₁, y₂)‖`), or `None` when
/// the duals do not match the problem's blocks (the blocks are then left out, i.e. `y = 0`).
fn cone_multiplier(p: &Problem, cones: &ConeDuals<'_>, k: usize) -> Option<[f64; 3]> {
    let m = 3 * p.perspective.terms.len();
    if cones.y.len() != m || cones.rhs.len() != m {
        return None;
    }
    let y = &cones.y[3 * k..3 * k + 3];
    if y.iter().any(|v| !v.is_finite()) {
        return None;
    }
    Some([y[0].max(y[1].hypot(y[2])), y[1], y[2]])
}

/// Relative residual below which a column with an infinite needed bound is accepted: `|r_j| ≤
/// RESIDUAL_TOL · max(1, |q_j| + |(Px̂)_j| + Σ_k |z_k a_kj|)` (the magnitude of the terms that
/// make up `r_j`, so the test asks the residual to vanish to about Clarabel's own feasibility
/// tolerance).
pub(crate) const RESIDUAL_TOL: f64 = 1e-8;

/// A dual bound and how it was obtained.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct DualBound {
    /// The bound (minimisation form), `−∞` when unavailable.
    pub value: f64,
    /// Columns whose infinite bound was passed over because their residual was below the
    /// tolerance.
    pub tolerated: usize,
    /// The reduced costs `r_j` of the columns whose term used a side of the box (`r_j l_j` or
    /// `r_j u_j`), 0 for the others; empty when the bound is unavailable. Every point `x` of the
    /// box has `f(x) ≥ value + Σ_j (r_j x_j − min(r_j l_j, r_j u_j))`, which is what
    /// [`super::reduced_cost`] uses.
    pub reduced_costs: Vec<f64>,
}

/// The sign-correct multiplier of side `s` from Clarabel's value.
fn clamp(s: &RowSide, z: f64) -> f64 {
    if s.eq {
        z
    } else {
        z.max(0.0)
    }
}

/// `r = Px̂ + q + Σ_k σ_k z_k a_k`, `x̂ᵀPx̂`, `Σ_k σ_k z_k b_k`, per-column magnitudes of the
/// terms of `r`, and the magnitude of the scalar terms.
struct Residual {
    r: Vec<f64>,
    rabs: Vec<f64>,
    quad: f64,
    bz: f64,
    mag: f64,
}

fn residual(p: &Problem, sides: &[RowSide], cones: &ConeDuals<'_>, xh: &[f64], z: &[f64]) -> Residual {
    let mut r = vec![0.0; p.n];
    p.hess_mul(xh, &mut r);
    let quad: f64 = r.iter().zip(xh).map(|(a, b)| a * b).sum();
    let mut rabs: Vec<f64> = r.iter().map(|v| v.abs()).collect();
    let mut mag = quad.abs() * 0.5 + p.c0.abs();
    for j in 0..p.n {
        r[j] += p.q[j];
        rabs[j] += p.q[j].abs();
    }
    let mut bz = 0.0;
    for (s, &zk) in sides.iter().zip(z) {
        let zk = clamp(s, zk);
        if zk == 0.0 {
            continue;
        }
        let w = s.sign * zk;
        for &(j, a) in &p.rows[s.row].coeffs {
            r[j] += w * a;
            rabs[j] += (w * a).abs();
        }
        bz += w * s.rhs;
        mag += (w * s.rhs).abs();
    }
    for (k, term) in p.perspective.terms.iter().enumerate() {
        let Some(y) = cone_multiplier(p, cones, k) else { continue };
        for (i, j, a) in term.cone_entries() {
            r[j] += y[i] * a;
            rabs[j] += (y[i] * a).abs();
        }
        for (w, rhs) in y.iter().zip(&cones.rhs[3 * k..3 * k + 3]) {
            bz += w * rhs;
            mag += (w * rhs).abs();
        }
    }
    Residual { r, rabs, quad, bz, mag }
}

/// True when column `j`'s term `r_j x_j` needs a side of the box that is infinite.
fn needs_infinite(r: f64, lb: f64, ub: f64) -> bool {
    (r > 0.0 && !lb.is_finite()) || (r < 0.0 && !ub.is_finite())
}

/// Moves `x̂` on the columns `u` (each with an infinite needed side and positive curvature) so
/// that their residuals vanish: `P_UU δ = −r_U` (dense Cholesky; skipped when not positive
/// definite or larger than 64 columns). Any `x̂` gives a valid bound, so this only removes the
/// need for those columns' missing bounds.
fn zero_residuals(p: &Problem, u: &[usize], r: &[f64], xh: &mut [f64]) -> bool {
    let k = u.len();
    if k == 0 || k > 64 {
        return false;
    }
    let mut pos = vec![usize::MAX; p.n];
    for (a, &j) in u.iter().enumerate() {
        pos[j] = a;
    }
    let mut m = vec![0.0; k * k];
    for &(i, j, h) in &p.hess {
        let (a, b) = (pos[i], pos[j]);
        if a != usize::MAX && b != usize::MAX {
            m[a * k + b] += h;
            if a != b {
                m[b * k + a] += h;
            }
        }
    }
    // Cholesky m = L Lᵀ in place (lower triangle)
    let dmax = (0..k).map(|a| m[a * k + a].abs()).fold(0.0f64, f64::max);
    for c in 0..k {
        let mut d = m[c * k + c];
        for t in 0..c {
            d -= m[c * k + t] * m[c * k + t];
        }
        if d.is_nan() || d <= 1e-12 * dmax.max(1e-300) {
            return false;
        }
        let d = d.sqrt();
        m[c * k + c] = d;
        for row in c + 1..k {
            let mut v = m[row * k + c];
            for t in 0..c {
                v -= m[row * k + t] * m[c * k + t];
            }
            m[row * k + c] = v / d;
        }
    }
    // solve L y = −r_U, Lᵀ δ = y
    let mut y: Vec<f64> = u.iter().map(|&j| -r[j]).collect();
    for row in 0..k {
        for t in 0..row {
            y[row] -= m[row * k + t] * y[t];
        }
        y[row] /= m[row * k + row];
    }
    for row in (0..k).rev() {
        for t in row + 1..k {
            y[row] -= m[t * k + row] * y[t];
        }
        y[row] /= m[row * k + row];
    }
    if y.iter().any(|v| !v.is_finite()) {
        return false;
    }
    for (a, &j) in u.iter().enumerate() {
        xh[j] += y[a];
    }
    true
}

/// The weak-duality bound of the module documentation over the box `lb ≤ x ≤ ub`.
/// `x` is any point (clipped into the box), `z` one multiplier per side.
pub(crate) fn dual_bound(
    p: &Problem,
    sides: &[RowSide],
    cones: &ConeDuals<'_>,
    x: &[f64],
    z: &[f64],
    lb: &[f64],
    ub: &[f64],
) -> DualBound {
    let unavailable = DualBound { value: f64::NEG_INFINITY, tolerated: 0, reduced_costs: Vec::new() };
    if z.len() != sides.len() || x.len() != p.n || z.iter().any(|v| !v.is_finite()) {
        return unavailable;
    }
    let mut xh: Vec<f64> = (0..p.n)
        .map(|j| {
            let v = if x[j].is_finite() { x[j] } else { 0.0 };
            v.max(lb[j]).min(ub[j])
        })
        .collect();
    let mut res = residual(p, sides, cones, &xh, z);
    // columns whose residual was zeroed (what is left is rounding, not a tolerance)
    let mut corrected = vec![false; p.n];
    // columns with an infinite needed side and curvature: move x̂ to zero their residuals
    if p.is_quadratic() {
        let mut diag = vec![0.0; p.n];
        for &(i, j, h) in &p.hess {
            if i == j {
                diag[i] += h;
            }
        }
        let u: Vec<usize> = (0..p.n).filter(|&j| needs_infinite(res.r[j], lb[j], ub[j]) && diag[j] > 0.0).collect();
        if zero_residuals(p, &u, &res.r, &mut xh) {
            res = residual(p, sides, cones, &xh, z);
            for &j in &u {
                corrected[j] = true;
            }
        }
    }
    let mut value = p.c0 - 0.5 * res.quad - res.bz;
    let mut mag = res.mag;
    let mut tolerated = 0;
    let mut reduced_costs = vec![0.0; p.n];
    for j in 0..p.n {
        let rj = res.r[j];
        let tol = RESIDUAL_TOL * res.rabs[j].max(1.0);
        let term = if rj > 0.0 {
            if lb[j].is_finite() {
                reduced_costs[j] = rj;
                rj * lb[j]
            } else if rj <= tol {
                tolerated += usize::from(!corrected[j]);
                rj * xh[j]
            } else {
                return unavailable;
            }
        } else if rj < 0.0 {
            if ub[j].is_finite() {
                reduced_costs[j] = rj;
                rj * ub[j]
            } else if -rj <= tol {
                tolerated += usize::from(!corrected[j]);
                rj * xh[j]
            } else {
                return unavailable;
            }
        } else {
            0.0
        };
        value += term;
        mag += term.abs();
    }
    if !value.is_finite() {
        return unavailable;
    }
    DualBound { value: value - 8.0 * f64::EPSILON * mag, tolerated, reduced_costs }
}

/// True when `z` proves that no point of the box satisfies the rows (see the module
/// documentation): `min_box wᵀx > β` with a relative margin of `1e-9`.
pub(crate) fn farkas_holds(
    p: &Problem,
    sides: &[RowSide],
    cones: &ConeDuals<'_>,
    z: &[f64],
    lb: &[f64],
    ub: &[f64],
) -> bool {
    if z.len() != sides.len() || z.iter().any(|v| !v.is_finite()) {
        return false;
    }
    let ys: Vec<[f64; 3]> = (0..p.perspective.terms.len()).filter_map(|k| cone_multiplier(p, cones, k)).collect();
    let ys = if ys.len() == p.perspective.terms.len() { ys } else { Vec::new() };
    let zmax = sides.iter().zip(z).fold(0.0f64, |m, (s, &v)| m.max(clamp(s, v).abs()));
    let zmax = ys.iter().flatten().fold(zmax, |m, v| m.max(v.abs()));
    if zmax == 0.0 {
        return false;
    }
    let mut w = vec![0.0; p.n];
    let mut beta = 0.0;
    let mut mag = 0.0;
    for (s, &zk) in sides.iter().zip(z) {
        let zk = clamp(s, zk) / zmax;
        if zk == 0.0 {
            continue;
        }
        let c = s.sign * zk;
        for &(j, a) in &p.rows[s.row].coeffs {
            w[j] += c * a;
        }
        beta += c * s.rhs;
        mag += (c * s.rhs).abs();
    }
    for ((k, term), y) in p.perspective.terms.iter().enumerate().zip(&ys) {
        for (i, j, a) in term.cone_entries() {
            w[j] += y[i] / zmax * a;
        }
        for (yi, rhs) in y.iter().zip(&cones.rhs[3 * k..3 * k + 3]) {
            beta += yi / zmax * rhs;
            mag += (yi / zmax * rhs).abs();
        }
    }
    let mut min_wx = 0.0;
    for j in 0..p.n {
        let wj = w[j];
        let t = if wj > 0.0 {
            if !lb[j].is_finite() {
                return false;
            }
            wj * lb[j]
        } else if wj < 0.0 {
            if !ub[j].is_finite() {
                return false;
            }
            wj * ub[j]
        } else {
            0.0
        };
        min_wx += t;
        mag += t.abs();
    }
    min_wx - beta > 1e-9 * (1.0 + mag)
}

/// True when `d` is (numerically) a direction of unboundedness of the relaxation over the box:
/// `Pd ≈ 0`, `qᵀd < 0`, every row and bound stays satisfied along it. Tolerances are relative
/// to `‖d‖∞ = 1`.
pub(crate) fn ray_holds(p: &Problem, d: &[f64], lb: &[f64], ub: &[f64]) -> bool {
    if d.len() != p.n || d.iter().any(|v| !v.is_finite()) {
        return false;
    }
    let dmax = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if dmax == 0.0 {
        return false;
    }
    let d: Vec<f64> = d.iter().map(|v| v / dmax).collect();
    let mut pd = vec![0.0; p.n];
    p.hess_mul(&d, &mut pd);
    let pscale = p.hess.iter().fold(1.0f64, |m, e| m.max(e.2.abs()));
    if pd.iter().any(|v| v.abs() > 1e-7 * pscale) {
        return false;
    }
    let qd: f64 = p.q.iter().zip(&d).map(|(a, b)| a * b).sum();
    if qd >= -1e-9 * p.q_scale {
        return false;
    }
    for j in 0..p.n {
        if (ub[j].is_finite() && d[j] > 1e-9) || (lb[j].is_finite() && d[j] < -1e-9) {
            return false;
        }
    }
    for r in &p.rows {
        let ad: f64 = r.coeffs.iter().map(|&(j, a)| a * d[j]).sum();
        let scale: f64 = r.coeffs.iter().map(|&(_, a)| a.abs()).sum::<f64>().max(1.0);
        if (r.ub.is_finite() && ad > 1e-8 * scale) || (r.lb.is_finite() && ad < -1e-8 * scale) {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bnb::problem::SparseRow;

    fn one_row_problem() -> (Problem, Vec<RowSide>) {
        // min (x0 - 2)^2 + x1 = x0^2 - 4 x0 + 4 + x1, s.t. x0 + x1 >= 1, x in [0, 1]^2
        let rows = vec![SparseRow { coeffs: vec![(0, 1.0), (1, 1.0)], lb: 1.0, ub: f64::INFINITY }];
        let p = Problem {
            n: 2,
            lb: vec![0.0, 0.0],
            ub: vec![1.0, 1.0],
            integer: vec![false, false],
            int_cols: vec![],
            col_rows: vec![vec![(0, 1.0)], vec![(0, 1.0)]],
            rows,
            q: vec![-4.0, 1.0],
            c0: 4.0,
            hess: vec![(0, 0, 2.0)],
            groups: vec![],
            col_groups: vec![vec![], vec![]],
            priority: vec![],
            q_scale: 4.0,
            perspective: Default::default(),
        };
        let sides = vec![RowSide { row: 0, sign: -1.0, rhs: 1.0, eq: false }];
        (p, sides)
    }

    #[test]
    fn exact_multipliers_give_the_optimum() {
        // optimum x = (1, 0), f = 1; the row is inactive there (z = 0)
        let (p, sides) = one_row_problem();
        let b = dual_bound(&p, &sides, &ConeDuals::default(), &[1.0, 0.0], &[0.0], &p.lb, &p.ub);
        assert!((b.value - 1.0).abs() < 1e-12, "{b:?}");
    }

    #[test]
    fn any_point_and_multiplier_give_a_lower_bound() {
        let (p, sides) = one_row_problem();
        for &(x0, x1, z) in &[(0.0, 0.0, 0.0), (0.3, 0.9, 2.0), (5.0, -3.0, 0.7), (1.0, 0.0, -4.0)] {
            let b = dual_bound(&p, &sides, &ConeDuals::default(), &[x0, x1], &[z], &p.lb, &p.ub);
            assert!(b.value <= 1.0 + 1e-12, "{x0} {x1} {z}: {b:?}");
        }
    }

    #[test]
    fn infinite_bounds_need_a_small_residual() {
        let (mut p, sides) = one_row_problem();
        p.ub[1] = f64::INFINITY;
        let ub = p.ub.clone();
        // r_1 = 1 > 0 uses the finite lower bound: still available
        assert!(dual_bound(&p, &sides, &ConeDuals::default(), &[1.0, 0.0], &[0.0], &p.lb, &ub).value.is_finite());
        p.q[1] = -1.0;
        // r_1 = -1 < 0 needs the infinite upper bound
        assert_eq!(
            dual_bound(&p, &sides, &ConeDuals::default(), &[1.0, 0.0], &[0.0], &p.lb, &ub).value,
            f64::NEG_INFINITY
        );
    }

    #[test]
    fn curved_free_columns_are_corrected_exactly() {
        // min x0² − 4x0 + 4 + x1² + x1, x0 in [0, 1], x1 free: optimum (1, −½), value ¾
        let (mut p, _) = one_row_problem();
        p.rows.clear();
        p.col_rows = vec![vec![], vec![]];
        p.hess = vec![(0, 0, 2.0), (1, 1, 2.0)];
        p.lb[1] = f64::NEG_INFINITY;
        p.ub[1] = f64::INFINITY;
        // from a point whose x1 residual is far from zero
        let b = dual_bound(&p, &[], &ConeDuals::default(), &[1.0, 3.0], &[], &p.lb, &p.ub);
        assert!((b.value - 0.75).abs() < 1e-12 && b.value <= 0.75 && b.tolerated == 0, "{b:?}");
    }

    #[test]
    fn farkas_certificate_is_checked_on_the_box() {
        let (p, sides) = one_row_problem();
        // x0 + x1 >= 3 cannot hold in [0,1]^2
        let mut sides3 = sides.clone();
        sides3[0].rhs = 3.0;
        assert!(farkas_holds(&p, &sides3, &ConeDuals::default(), &[1.0], &p.lb, &p.ub));
        assert!(!farkas_holds(&p, &sides, &ConeDuals::default(), &[1.0], &p.lb, &p.ub));
    }

    /// `min t` over `x² ≤ t·z` (one perspective block), `z ∈ [0, 1]`, `x ∈ [½, 1]`,
    /// `t ∈ [0, 1]`: optimum ¼ at `z = 1`, `x = ½`. Columns `z, x, t`.
    fn cone_problem() -> Problem {
        use crate::bnb::perspective::{Perspective, PerspectiveTerm};
        Problem {
            n: 3,
            lb: vec![0.0, 0.5, 0.0],
            ub: vec![1.0, 1.0, 1.0],
            integer: vec![true, false, false],
            int_cols: vec![0],
            col_rows: vec![vec![], vec![], vec![]],
            rows: vec![],
            q: vec![0.0, 0.0, 1.0],
            c0: 0.0,
            hess: vec![],
            groups: vec![],
            col_groups: vec![vec![], vec![], vec![]],
            priority: vec![],
            q_scale: 1.0,
            perspective: Perspective {
                terms: vec![PerspectiveTerm { weight: 1.0, coeffs: vec![(1, 1.0)], offset: 0.0, z: 0, t: 2 }],
                form_cols: 2,
            },
        }
    }

    #[test]
    fn cone_multipliers_give_valid_bounds_and_the_optimum() {
        let p = cone_problem();
        let rhs = [0.0, 0.0, 0.0];
        let x = [1.0, 0.5, 0.25];
        // the optimal multiplier (on the cone's boundary): a + b = 1, a − b = c², c = −½
        let exact = dual_bound(&p, &[], &ConeDuals { y: &[0.625, 0.375, -0.5], rhs: &rhs }, &x, &[], &p.lb, &p.ub);
        assert!((exact.value - 0.25).abs() < 1e-12 && exact.value <= 0.25, "{exact:?}");
        // any multiplier, moved into the cone, gives a bound at most the optimum
        // ([0, 1, −½] lies outside the cone: unprojected it would claim ½)
        for y in
            [[0.0, 1.0, -0.5], [0.0, 0.0, 0.0], [1.0, 0.9, -0.8], [0.2, -3.0, 1.0], [5.0, 0.0, -2.0], [0.6, 0.4, -0.45]]
        {
            let b = dual_bound(&p, &[], &ConeDuals { y: &y, rhs: &rhs }, &x, &[], &p.lb, &p.ub);
            assert!(b.value <= 0.25 + 1e-12, "{y:?}: {b:?}");
        }
        // duals of the wrong length leave the blocks out (a valid, weaker bound: 0 here)
        let none = dual_bound(&p, &[], &ConeDuals { y: &[1.0], rhs: &rhs }, &x, &[], &p.lb, &p.ub);
        assert!(none.value.abs() < 1e-12, "{none:?}");
    }

    #[test]
    fn a_cone_multiplier_proves_infeasibility_on_the_box() {
        // with t ≤ 0.1 the cone x² ≤ t·z ≤ 0.1 cannot hold at x ≥ ½: y = (√3.25, 1.5, −1) sums
        // to −3.30·t − 0.30·z + 2x ≤ 0, whose minimum over the box is 0.367 > 0
        let mut p = cone_problem();
        p.ub[2] = 0.1;
        let y = [3.25f64.sqrt(), 1.5, -1.0];
        let cones = ConeDuals { y: &y, rhs: &[0.0, 0.0, 0.0] };
        assert!(farkas_holds(&p, &[], &cones, &[], &p.lb, &p.ub));
        // at x ≥ 0.2 the same multiplier proves nothing (x = 0.2, z = 1, t = 0.1 is feasible)
        p.lb[1] = 0.2;
        assert!(!farkas_holds(&p, &[], &cones, &[], &p.lb, &p.ub));
    }
}
