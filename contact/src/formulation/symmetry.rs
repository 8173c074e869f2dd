//! Symmetry breaking for interchangeable fingers.
//!
//! **Why it is valid.** Every finger's variables, bounds and rows (CT3–CT9) are built from the
//! same scene data, the dynamics (CT1–CT2) only sum over fingers, and the cost J is a sum of
//! per-finger terms (force, the finger's own acceleration, its margin β). So relabelling the
//! fingers by one permutation at every step maps a feasible plan to a feasible plan of the same
//! cost (sticking CT5 links a finger to itself, which a permutation applied at every step keeps).
//! Hence some optimum has its fingers sorted by any label-independent key, and an order on such a
//! key cuts off permuted copies, never every optimum.
//!
//! **The key.** `k_c(t) = Σ_f (i_f + 1)·T_{f,c}(t)`, with `i_f` the facet's position among the
//! scene's finger facets: 0 for no contact, else 1 + the facet's position.
//!
//! - [`SymmetryOrder::FirstStep`]: `k_a(0) ≤ k_b(0)` for consecutive interchangeable fingers
//!   `a < b`, written as one row per threshold `g`: `Σ_{i ≥ g} T_{i,a}(0) ≤ Σ_{i ≥ g} T_{i,b}(0)`
//!   ("if a is on a facet of position ≥ g, so is b"). At 0/1 points this is the same order; in
//!   the LP relaxation it is stronger than the single weighted row, which is the rows' sum.
//! - [`SymmetryOrder::Lexicographic`]: the same rows, plus the lexicographic order of the key
//!   sequences `(k(0), …, k(L−1))` written as one weighted row
//!   `Σ_t B^{L−1−t}·k_a(t) ≤ Σ_t B^{L−1−t}·k_b(t)`, `B = facets + 1`, exact for integer keys in
//!   `0..B`. It also orders fingers that tie at step 0. `L` is the longest prefix whose largest
//!   weight stays at most [`MAX_LEX_WEIGHT`], to keep the row's coefficients well scaled.
//!
//! Fingers are interchangeable when their variables have the same bounds and facets at every
//! step ([`interchangeable`]); fingers of the same scene always are today (the scene gives one
//! workspace and force bound to all), the check keeps the rows valid should that change.

use super::variables::{FingerVars, Handles};
use mico_dsl::{LinExpr, Model, ModelError};
use mico_macros::constraint;

/// Largest weight of the lexicographic row (see the module documentation).
pub const MAX_LEX_WEIGHT: f64 = 1000.0;

/// Which order the symmetry-breaking rows impose.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SymmetryOrder {
    /// Fingers sorted by their facet at the first step.
    #[default]
    FirstStep,
    /// Fingers sorted lexicographically by their facets over the first steps.
    Lexicographic,
}

/// True when fingers `a` and `b` can be swapped at every step: same facets, same region count,
/// same margin variable, and the same bounds on every variable of theirs in `m`.
pub fn interchangeable(m: &Model, h: &Handles, a: usize, b: usize) -> bool {
    h.fingers.iter().all(|step| match (step.get(a), step.get(b)) {
        (Some(x), Some(y)) => same_finger(m, x, y),
        _ => false,
    })
}

fn same_finger(m: &Model, x: &FingerVars, y: &FingerVars) -> bool {
    let bounds = |v: mico_dsl::Var| {
        let d = m.var(v);
        (d.lb, d.ub, d.kind)
    };
    let pairs = [(x.px, y.px), (x.py, y.py), (x.fx, y.fx), (x.fy, y.fy), (x.tau, y.tau)];
    pairs.iter().all(|&(u, v)| bounds(u) == bounds(v))
        && x.regions.len() == y.regions.len()
        && x.beta.is_some() == y.beta.is_some()
        && x.beta.zip(y.beta).is_none_or(|(u, v)| bounds(u) == bounds(v))
        && x.facets.len() == y.facets.len()
        && x.facets.iter().zip(&y.facets).all(|(f, g)| {
            f.facet == g.facet
                && [(f.contact, g.contact), (f.s, g.s), (f.alpha1, g.alpha1), (f.alpha2, g.alpha2)]
                    .iter()
                    .all(|&(u, v)| bounds(u) == bounds(v))
                && f.beta.is_some() == g.beta.is_some()
                && f.beta.zip(g.beta).is_none_or(|(u, v)| bounds(u) == bounds(v))
        })
}

/// Classes of interchangeable fingers (each sorted, in order of their first member).
pub fn classes(m: &Model, h: &Handles) -> Vec<Vec<usize>> {
    let n = h.fingers.first().map_or(0, Vec::len);
    let mut out: Vec<Vec<usize>> = Vec::new();
    for c in 0..n {
        match out.iter_mut().find(|class| interchangeable(m, h, class[0], c)) {
            Some(class) => class.push(c),
            None => out.push(vec![c]),
        }
    }
    out
}

/// The key `k_c(t)` of the module documentation.
fn key(h: &Handles, c: usize, t: usize) -> LinExpr {
    h.fingers[t][c].facets.iter().enumerate().map(|(i, v)| (i + 1) as f64 * v.contact).sum()
}

/// Adds the order rows between consecutive members of every class of interchangeable fingers;
/// returns how many rows were added (0 for one finger, or when no two fingers are alike).
pub fn add(m: &mut Model, h: &Handles, order: SymmetryOrder) -> Result<usize, ModelError> {
    let steps = h.fingers.len();
    if steps == 0 {
        return Ok(0);
    }
    let mut added = 0;
    for class in classes(m, h) {
        for pair in class.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let (fa, fb) = (&h.fingers[0][a].facets, &h.fingers[0][b].facets);
            for g in 0..fa.len() {
                let lhs: LinExpr = fa[g..].iter().map(|v| v.contact).sum();
                let rhs: LinExpr = fb[g..].iter().map(|v| v.contact).sum();
                m.add(constraint!(lhs <= rhs, name = format!("sym[{a}][{b}][{g}]")))?;
                added += 1;
            }
            if order == SymmetryOrder::Lexicographic && !fa.is_empty() {
                let base = (fa.len() + 1) as f64;
                // Longest prefix whose leading weight base^(L−1) stays within the limit.
                let mut len = 1;
                while len < steps && base.powi(len as i32) <= MAX_LEX_WEIGHT {
                    len += 1;
                }
                if len >= 2 {
                    let mut lhs = LinExpr::new();
                    let mut rhs = LinExpr::new();
                    for t in 0..len {
                        let w = base.powi((len - 1 - t) as i32);
                        lhs += w * key(h, a, t);
                        rhs += w * key(h, b, t);
                    }
                    m.add(constraint!(lhs <= rhs, name = format!("sym_lex[{a}][{b}]")))?;
                    added += 1;
                }
            }
        }
    }
    Ok(added)
}
