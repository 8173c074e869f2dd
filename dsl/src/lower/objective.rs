//! The objective: quadratic expression → minimisation form, Hessian and square decomposition.
//!
//! **Source form:** minimise `f` (convex) or maximise `f` (concave), with `f` a [`QuadExpr`].
//! **Target form:** minimise `g = ±f` as `c₀ + cᵀx + ½ xᵀHx` (H upper triangle), and the same `g`
//! as `c₀' + c'ᵀx + Σ wₖ(aₖᵀx + bₖ)²` with `wₖ > 0`: the model's own squares when it wrote `g`
//! as a non-negatively weighted sum of squares, otherwise an eigen-factorisation of H.

use crate::convexity::factor_into_squares;
use crate::expr::QuadExpr;
use crate::model::Sense;
use crate::standard_form::{QuadObjective, SquareDecomposition, SquareTerm};
use std::collections::BTreeMap;

/// Builds the minimisation-form objective over `ncols` columns.
pub fn lower_objective(sense: Sense, expr: &QuadExpr, ncols: usize) -> QuadObjective {
    let sign = match sense {
        Sense::Minimize => 1.0,
        Sense::Maximize => -1.0,
    };
    let g = expr.clone().scaled(sign);
    let mut linear = vec![0.0; ncols];
    let mut constant = g.linear.constant;
    for &(v, a) in &g.linear.terms {
        linear[v.index()] += a;
    }
    // Polynomial form: squares expanded.
    let mut h: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    let mut add_h = |i: usize, j: usize, val: f64| {
        let key = if i <= j { (i, j) } else { (j, i) };
        *h.entry(key).or_insert(0.0) += val;
    };
    let mut poly_linear = linear.clone();
    let mut poly_constant = constant;
    for s in &g.squares {
        let e = s.expr.normalized();
        // w (aᵀx + b)² = w Σ a_i a_j x_i x_j + 2 w b aᵀx + w b²; ½xᵀHx needs H_ij = 2 w a_i a_j.
        for (p, &(vi, ai)) in e.terms.iter().enumerate() {
            add_h(vi.index(), vi.index(), 2.0 * s.weight * ai * ai);
            for &(vj, aj) in &e.terms[p + 1..] {
                add_h(vi.index(), vj.index(), 2.0 * s.weight * ai * aj);
            }
            poly_linear[vi.index()] += 2.0 * s.weight * e.constant * ai;
        }
        poly_constant += s.weight * e.constant * e.constant;
    }
    for &(a, b, c) in &g.products {
        if a == b {
            add_h(a.index(), a.index(), 2.0 * c);
        } else {
            add_h(a.index(), b.index(), c);
        }
    }
    let hessian: Vec<(usize, usize, f64)> = h.into_iter().filter(|e| e.1 != 0.0).map(|((i, j), v)| (i, j, v)).collect();

    let own_squares = g.products.iter().all(|p| p.2 == 0.0) && g.squares.iter().all(|s| s.weight >= 0.0);
    let squares = if own_squares {
        let terms = g
            .squares
            .iter()
            .filter_map(|s| {
                let e = s.expr.normalized();
                if s.weight == 0.0 || e.terms.is_empty() {
                    constant += s.weight * e.constant * e.constant;
                    return None;
                }
                Some(SquareTerm {
                    weight: s.weight,
                    coeffs: e.terms.iter().map(|&(v, a)| (v.index(), a)).collect(),
                    offset: e.constant,
                    on: s.on.map(|v| v.index()),
                })
            })
            .collect();
        SquareDecomposition { constant, linear, terms, from_model: true }
    } else {
        let terms = factor_into_squares(&g)
            .into_iter()
            .map(|(w, c)| SquareTerm {
                weight: w,
                coeffs: c.into_iter().map(|(v, a)| (v.index(), a)).collect(),
                offset: 0.0,
                on: None,
            })
            .collect();
        SquareDecomposition { constant: poly_constant, linear: poly_linear.clone(), terms, from_model: false }
    };
    QuadObjective { constant: poly_constant, linear: poly_linear, hessian, squares }
}
