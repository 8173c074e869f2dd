//! Tangent cuts: an outer approximation of each weighted square of the objective.
//!
//! **Source form:** `weight·(cᵀx + offset)²` with `weight > 0`, one term of the objective's
//! [`SquareDecomposition`](mico_dsl::standard_form::SquareDecomposition).
//! **Target form:** `weight·t`, with an auxiliary column `s` tied by the row
//! `s − cᵀx = offset`, `s ∈ [lo, hi]` (the interval of `cᵀx + offset` over the column bounds),
//! `t ∈ [0, max(lo², hi²)]`, and tangent cuts `t ≥ 2·a·s − a²` at points `a ∈ [lo, hi]`.
//!
//! For an **on/off square** (the model forces `cᵀx + offset = 0` when a binary `z` is 0, see
//! [`SquareTerm::on`]) the cuts are those of the perspective `s²/z`: `t ≥ 2·a·s − a²·z`. At
//! `z = 1` they are the tangents; at `z = 0`, where `s = 0`, they say `t ≥ 0`; in between they
//! are tighter: two facets of one finger at `z = ½` each, pushing `±s` in opposite directions,
//! cost `2·(s²/½)` instead of the `0` of their cancelled sum.
//!
//! Every tangent lies below the parabola, so the linearised objective under-estimates the true
//! one everywhere: a MILP dual bound of the linearised model is a valid lower bound on the MIQP
//! optimum, and the true cost of any point it returns is an upper bound.
//!
//! Placement matters more than count. Cuts spread evenly over a wide range say nothing about the
//! scale where solutions live (with `s ∈ [−1, 1]` and `s* ≈ 0.05`, evenly spaced cuts put
//! `t ≈ 0` and the square costs nothing), so the initial cuts are spaced **geometrically**
//! around the point of `[lo, hi]` nearest zero — `±range·qᵏ` down to
//! `smallest_cut_scale·range`, plus that point — which bounds the relative error of the
//! approximation uniformly across scales. Later cuts are placed at incumbent values by the
//! outer-approximation loop.

use mico_dsl::standard_form::{Column, SquareTerm};

/// One square's epigraph: its columns in the HiGHS model and the tangent points placed so far.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Epigraph {
    /// Index of the square in the objective's decomposition.
    pub term: usize,
    /// Positive weight.
    pub weight: f64,
    /// Sparse coefficients over the standard form's columns.
    pub coeffs: Vec<(usize, f64)>,
    /// Constant inside the square.
    pub offset: f64,
    /// Lower end of the inner value's interval.
    pub lo: f64,
    /// Upper end of the inner value's interval.
    pub hi: f64,
    /// Tangent points placed so far.
    pub points: Vec<f64>,
    /// HiGHS column of `s`.
    pub s_col: usize,
    /// HiGHS column of `t`.
    pub t_col: usize,
    /// The on/off binary's column, for a square the model declared on/off
    /// ([`SquareTerm::on`]): its cuts are perspective cuts `t ≥ 2a·s − a²·z`.
    pub on: Option<usize>,
}

impl Epigraph {
    /// The inner value `cᵀx + offset` at a point of the standard form.
    pub(crate) fn inner(&self, x: &[f64]) -> f64 {
        self.coeffs.iter().map(|&(j, c)| c * x.get(j).copied().unwrap_or(0.0)).sum::<f64>() + self.offset
    }

    /// Upper bound of `t`: the largest square over the interval.
    pub(crate) fn t_upper(&self) -> f64 {
        (self.lo * self.lo).max(self.hi * self.hi)
    }

    /// The on/off binary's value at a point of the standard form (1 for a plain square).
    pub(crate) fn switch(&self, x: &[f64]) -> f64 {
        self.on.map_or(1.0, |z| x.get(z).copied().unwrap_or(1.0))
    }

    /// The smallest `t` the cuts placed so far allow at `s`, with the on/off binary at `z`
    /// (the approximation's value; `z = 1` for a plain square).
    pub(crate) fn approximation(&self, s: f64, z: f64) -> f64 {
        let z = if self.on.is_some() { z } else { 1.0 };
        self.points.iter().map(|&a| 2.0 * a * s - a * a * z).fold(0.0, f64::max)
    }

    /// The cut at `a` as HiGHS columns and coefficients, with its lower bound: the tangent
    /// `t − 2a·s ≥ −a²`, or for an on/off square its perspective `t − 2a·s + a²·z ≥ 0`.
    pub(crate) fn cut(&self, a: f64) -> (Vec<usize>, Vec<f64>, f64) {
        let (cs, lb) = tangent_row(a);
        match self.on {
            Some(z) => (vec![self.t_col, self.s_col, z], vec![1.0, cs, -lb], 0.0),
            None => (vec![self.t_col, self.s_col], vec![1.0, cs], lb),
        }
    }

    /// True when a tangent at `a` is already placed (up to a relative 1e-9).
    pub(crate) fn has_point(&self, a: f64) -> bool {
        self.points.iter().any(|&p| (p - a).abs() <= 1e-9 * a.abs().max(1e-12))
    }
}

/// A tangent cut `t − 2a·s ≥ −a²` as `(coefficient of s, lower bound)`; the coefficient of `t`
/// is 1.
pub(crate) fn tangent_row(a: f64) -> (f64, f64) {
    (-2.0 * a, -a * a)
}

/// Why a square cannot be linearised: its inner value is unbounded over the column bounds.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct UnboundedSquare {
    /// Index of the square.
    pub term: usize,
    /// Names of the square's columns.
    pub columns: Vec<String>,
    /// Names and bounds of the columns that make it unbounded.
    pub culprits: Vec<String>,
}

impl std::fmt::Display for UnboundedSquare {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "square {} of the objective over [{}] is unbounded over the column bounds ({}), so it has no finite \
             tangent-cut outer approximation; bound these variables, or use the `bnb` backend (or HiGHS's QP solver \
             for a continuous model)",
            self.term,
            self.columns.join(", "),
            self.culprits.join(", ")
        )
    }
}

/// The interval of `cᵀx + offset` over the column bounds.
pub(crate) fn inner_interval(term: usize, sq: &SquareTerm, columns: &[Column]) -> Result<(f64, f64), UnboundedSquare> {
    let (mut lo, mut hi) = (sq.offset, sq.offset);
    let mut culprits = Vec::new();
    for &(j, c) in &sq.coeffs {
        let col = &columns[j];
        let (a, b) = if c >= 0.0 { (c * col.lb, c * col.ub) } else { (c * col.ub, c * col.lb) };
        if !a.is_finite() || !b.is_finite() {
            culprits.push(format!("`{}` in [{}, {}]", col.name, col.lb, col.ub));
        }
        lo += a;
        hi += b;
    }
    if culprits.is_empty() && lo.is_finite() && hi.is_finite() {
        Ok((lo, hi))
    } else {
        Err(UnboundedSquare {
            term,
            columns: sq.coeffs.iter().map(|&(j, _)| columns[j].name.clone()).collect(),
            culprits,
        })
    }
}

/// Geometric distances from `len` down to `floor` (at least one, `len` first).
fn geometric(len: f64, floor: f64, count: usize) -> Vec<f64> {
    if count == 0 || len <= 0.0 {
        return Vec::new();
    }
    if count == 1 || floor >= len {
        return vec![len];
    }
    let q = (floor / len).powf(1.0 / (count - 1) as f64);
    (0..count).map(|k| len * q.powi(k as i32)).collect()
}

/// The initial tangent points for an interval `[lo, hi]`: the point `c` nearest zero, then
/// geometric distances from `c` towards each end, from the end itself down to
/// `smallest_scale·range` (`range = max(|lo|, |hi|)`), `count` points in all (split between
/// the two sides in proportion to how many each side can use).
pub(crate) fn initial_points(lo: f64, hi: f64, count: usize, smallest_scale: f64) -> Vec<f64> {
    if count == 0 {
        return Vec::new();
    }
    let c = 0.0f64.clamp(lo, hi);
    if hi <= lo {
        return vec![c];
    }
    let range = lo.abs().max(hi.abs());
    let floor = smallest_scale * range;
    let (up, down) = (hi - c, c - lo);
    let rest = count - 1;
    let (n_up, n_down) = match (up > 0.0, down > 0.0) {
        (true, true) => (rest - rest / 2, rest / 2),
        (true, false) => (rest, 0),
        (false, true) => (0, rest),
        (false, false) => (0, 0),
    };
    let mut pts = vec![c];
    pts.extend(geometric(up, floor, n_up).into_iter().map(|d| c + d));
    pts.extend(geometric(down, floor, n_down).into_iter().map(|d| c - d));
    let mut out: Vec<f64> = Vec::with_capacity(pts.len());
    for p in pts {
        let p = p.clamp(lo, hi);
        if !out.iter().any(|&q| (q - p).abs() <= 1e-12 * range.max(1e-300)) {
            out.push(p);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use mico_dsl::standard_form::ColumnOrigin;
    use mico_dsl::Var;

    fn col(name: &str, lb: f64, ub: f64) -> Column {
        Column { name: name.into(), lb, ub, integer: false, origin: ColumnOrigin::Variable(Var::from_index(0)) }
    }

    #[test]
    fn geometric_points_reach_the_small_scale() {
        let p = initial_points(-1.0, 1.0, 9, 1e-4);
        assert_eq!(p.len(), 9);
        assert!(p.contains(&0.0));
        assert!(p.contains(&1.0) && p.contains(&-1.0));
        let smallest = p.iter().filter(|v| **v > 0.0).fold(f64::INFINITY, |m, &v| m.min(v));
        assert!((smallest - 1e-4).abs() < 1e-12, "{p:?}");
        // a point within a factor 25 of 0.05 on each side
        assert!(p.iter().any(|&v| v > 0.0 && (v / 0.05).ln().abs() < 25f64.ln()), "{p:?}");
    }

    #[test]
    fn one_sided_interval_starts_at_its_end_nearest_zero() {
        let p = initial_points(2.0, 5.0, 4, 1e-3);
        assert_eq!(p[0], 2.0);
        assert!(p.iter().all(|&v| (2.0..=5.0).contains(&v)));
        assert!(p.contains(&5.0));
        assert_eq!(initial_points(3.0, 3.0, 5, 1e-3), vec![3.0]);
        assert!(initial_points(-1.0, 1.0, 0, 1e-3).is_empty());
    }

    /// `s = x₀ ∈ [−1, 1]` with 8 initial cuts, `s` and `t` in columns 1 and 2.
    fn unit_epigraph(on: Option<usize>) -> Epigraph {
        Epigraph {
            term: 0,
            weight: 1.0,
            coeffs: vec![(0, 1.0)],
            offset: 0.0,
            lo: -1.0,
            hi: 1.0,
            points: initial_points(-1.0, 1.0, 8, 1e-4),
            s_col: 1,
            t_col: 2,
            on,
        }
    }

    #[test]
    fn tangents_underestimate_and_touch() {
        let e = unit_epigraph(None);
        for k in -100..=100 {
            let s = k as f64 / 100.0;
            assert!(e.approximation(s, 0.3) <= s * s + 1e-15);
        }
        for &a in &e.points {
            assert!((e.approximation(a, 1.0) - a * a).abs() < 1e-15);
        }
        let (cs, lb) = tangent_row(0.5);
        // t - 2·0.5·s >= -0.25 at s = t = ... the parabola point (0.5, 0.25) is on the cut
        assert!((0.25 + cs * 0.5 - lb).abs() < 1e-15);
    }

    #[test]
    fn perspective_cuts_underestimate_the_perspective_and_vanish_when_off() {
        let e = unit_epigraph(Some(3));
        for k in -100..=100 {
            for z in [0.1, 0.5, 1.0] {
                let s = k as f64 / 100.0 * z;
                // below the perspective s²/z, and above the plain tangents' value where z < 1
                assert!(e.approximation(s, z) <= s * s / z + 1e-15, "{s} {z}");
            }
        }
        // at z = 1 the tangents; at z = 0 (s = 0) nothing
        for &a in &e.points {
            assert!((e.approximation(a, 1.0) - a * a).abs() < 1e-15);
        }
        assert_eq!(e.approximation(0.0, 0.0), 0.0);
        // a facet at z = ½ pushing s = ½ costs s²/z = ½ (the cut at a = 1), its plain square ¼
        assert!((e.approximation(0.5, 0.5) - 0.5).abs() < 1e-12);
        let (cols, vals, lb) = e.cut(0.5);
        assert_eq!(cols, vec![2, 1, 3]);
        assert_eq!((vals, lb), (vec![1.0, -1.0, 0.25], 0.0));
        assert_eq!(e.switch(&[0.0, 0.0, 0.0, 0.25]), 0.25);
    }

    #[test]
    fn unbounded_square_names_its_columns() {
        let cols = vec![col("x", 0.0, 1.0), col("y", f64::NEG_INFINITY, 3.0)];
        let sq = SquareTerm { weight: 1.0, coeffs: vec![(0, 1.0), (1, -2.0)], offset: 0.5, on: None };
        let err = inner_interval(0, &sq, &cols).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("x") && msg.contains("`y` in [-inf, 3]"), "{msg}");
        let sq = SquareTerm { weight: 1.0, coeffs: vec![(0, 2.0)], offset: -1.0, on: None };
        assert_eq!(inner_interval(0, &sq, &cols).unwrap(), (-1.0, 1.0));
    }
}
