//! Complemented mixed-integer rounding (c-MIR) cuts over aggregated rows, in the manner of
//! Marchand and Wolsey (2001), separated at the root.
//!
//! A *base row* `Σ a_j x_j ≤ β` is one side of a model row, or a sum of sides aggregated along
//! a path of continuous columns: while the row has a continuous column strictly inside its
//! bounds at the relaxation point, the one farthest from its bounds is eliminated with another
//! row that contains it (the tightest one at the point). That is how a friction row, a big-M
//! row and a bound row become one inequality in the binaries the relaxation splits.
//!
//! On each base row the rounding runs in the space of the bound distances: every continuous
//! column is replaced by its distance `s ≥ 0` to its nearer bound (the terms with a positive
//! coefficient are dropped), every integer column by its distance `y ≥ 0` to a bound
//! (complemented when nearer the upper one), and for a divisor `δ`, with `f₀ = frac(β/δ)` and
//! `f_j = frac(g_j/δ)`,
//!
//! ```text
//! Σ (⌊g_j/δ⌋ + max(0, f_j − f₀)/(1 − f₀))·y_j + Σ_{c_j<0} c_j/(δ(1 − f₀))·s_j ≤ ⌊β/δ⌋
//! ```
//!
//! holds at every point with integer `y ≥ 0` and `s ≥ 0` that satisfies the base row. The
//! divisors tried are the coefficients of the integer columns strictly inside their bounds, the
//! best one halved up to three times, and then single complementations are flipped; the most
//! efficacious cut (violation over Euclidean norm) of each base row is kept. The bounds are the
//! root's propagated box, which holds every feasible point, so the cuts are globally valid.

use super::implied_bounds::{Candidates, ImpliedBound};
use super::problem::{Problem, SparseRow};

/// Most model rows aggregated into one base row (the start included).
const MAX_PATH: usize = 6;

/// Rows longer than this are not used to aggregate (they make dense, weak base rows).
const MAX_ROW_LEN: usize = 500;

/// Most divisors tried per base row (the first ones found).
const MAX_DIVISORS: usize = 8;

/// A cut is kept only when its Euclidean distance to the relaxation point is at least this.
pub(crate) const MIN_EFFICACY: f64 = 1e-4;

/// Fractional parts `f₀` of `β/δ` outside `[MIN_FRAC, MAX_FRAC]` give weak or ill-scaled cuts.
const MIN_FRAC: f64 = 0.05;
const MAX_FRAC: f64 = 0.99;

/// Coefficients under this (after scaling the largest to 1) are relaxed away with a bound.
const MIN_COEF: f64 = 1e-6;

/// A column is *at* a bound within this, relative to `max(1, |x_j|)`.
const AT_BOUND: f64 = 1e-9;

/// A coefficient of an aggregated row at most this fraction of the sum of the magnitudes that
/// made it (`Σ |λ·a_j|` over the rows added) is cancellation noise: it is relaxed away with the
/// column's bound instead of being rounded (a noise coefficient taken as a divisor gives cuts
/// that cut off feasible points).
const NOISE: f64 = 1e-9;

/// Two cuts whose normals have a cosine above this are treated as the same cut.
const MAX_PARALLEL: f64 = 0.995;

/// A c-MIR cut in the problem's columns: `Σ coeffs ≤ ub`, with its efficacy at the point it was
/// separated from.
#[derive(Clone, Debug)]
pub(crate) struct MirCut {
    /// The cut as a row (`lb = -inf`).
    pub row: SparseRow,
    /// Violation over the Euclidean norm of the coefficients, at the separation point.
    pub efficacy: f64,
}

/// What one call of [`separate`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct MirStats {
    /// Base rows the rounding ran on.
    pub base_rows: usize,
}

/// How a column enters the rounding: its distance to the lower bound (`x = l + d`) or to the
/// upper one (`x = u − d`).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Side {
    Lower,
    Upper,
}

/// How a continuous column enters the rounding: as [`Side`] does, or through a variable bound
/// `x ≥ at_zero + slope·z` (`VarLower`, `x = at_zero + slope·z + s`) or `x ≤ at_zero + slope·z`
/// (`VarUpper`, `x = at_zero + slope·z − s`).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Bound {
    Simple(Side),
    VarLower { binary: usize, at_zero: f64, slope: f64 },
    VarUpper { binary: usize, at_zero: f64, slope: f64 },
}

/// The base row over the bound distances: integer terms `(column, side, coefficient g, distance
/// y*)`, continuous terms kept in the cut (negative coefficient `c` on `s`), and the right-hand
/// side.
struct Distances {
    ints: Vec<(usize, Side, f64, f64)>,
    conts: Vec<(usize, Bound, f64, f64)>,
    beta: f64,
}

/// The variable bounds of each continuous column, from root probing, at binaries open in the
/// root box.
#[derive(Debug, Default)]
pub(crate) struct VariableBounds {
    per_column: Vec<Vec<ImpliedBound>>,
}

impl VariableBounds {
    /// The candidates of `found` whose binary is open in the root box `lb`/`ub`, by column.
    pub fn new(n: usize, found: &Candidates, lb: &[f64], ub: &[f64]) -> Self {
        let mut per_column = vec![Vec::new(); n];
        for c in found.at_open_binaries(lb, ub) {
            per_column[c.column].push(c);
        }
        VariableBounds { per_column }
    }

    /// How many there are.
    pub fn len(&self) -> usize {
        self.per_column.iter().map(Vec::len).sum()
    }
}

/// The separator's view: the problem, the root box and the point.
struct Separator<'a> {
    p: &'a Problem,
    lb: &'a [f64],
    ub: &'a [f64],
    x: &'a [f64],
    /// For each continuous column, its bound nearest `x` (simple or variable) with its value at
    /// `x` ([`nearer_bound`]); `None` for integer columns and columns without bounds.
    nearest: Vec<Option<(Bound, f64)>>,
    /// Activity of each model row at `x`.
    activity: Vec<f64>,
    model_rows: usize,
}

/// Finds c-MIR cuts the point `x` violates, over the rows `0..model_rows` of `p`, the box
/// `lb`/`ub` and the variable bounds `vbs` (which must all hold at every feasible point), the
/// most efficacious first, no two nearly parallel, at most `limit`.
pub(crate) fn separate(
    p: &Problem,
    x: &[f64],
    (lb, ub): (&[f64], &[f64]),
    vbs: &VariableBounds,
    model_rows: usize,
    limit: usize,
) -> (Vec<MirCut>, MirStats) {
    let x: Vec<f64> = (0..p.n).map(|j| x[j].max(lb[j]).min(ub[j])).collect();
    let activity = p.rows[..model_rows].iter().map(|r| r.coeffs.iter().map(|&(j, a)| a * x[j]).sum()).collect();
    let nearest = (0..p.n).map(|j| if p.integer[j] { None } else { nearer_bound(j, &x, (lb, ub), vbs) }).collect();
    let sep = Separator { p, lb, ub, x: &x, nearest, activity, model_rows };
    let mut stats = MirStats::default();
    let mut cuts = Vec::new();
    let mut agg = Aggregate::new(p.n);
    for r in 0..model_rows {
        let row = &p.rows[r];
        if row.coeffs.len() > MAX_ROW_LEN {
            continue;
        }
        for sign in [1.0, -1.0] {
            let side = if sign > 0.0 { row.ub } else { -row.lb };
            if !side.is_finite() {
                continue;
            }
            agg.clear();
            agg.add(row, sign, side);
            let mut used = vec![r];
            loop {
                stats.base_rows += 1;
                if let Some(cut) = sep.round(&agg) {
                    cuts.push(cut);
                }
                if used.len() >= MAX_PATH || !sep.extend(&mut agg, &mut used) {
                    break;
                }
            }
        }
    }
    (select(cuts, limit), stats)
}

/// A dense aggregated row `Σ a_j x_j ≤ β` with the list of its touched columns, and for each
/// coefficient the sum of the magnitudes added into it (to tell cancellation noise from a value).
struct Aggregate {
    a: Vec<f64>,
    mag: Vec<f64>,
    touched: Vec<usize>,
    seen: Vec<bool>,
    beta: f64,
}

impl Aggregate {
    fn new(n: usize) -> Self {
        Aggregate { a: vec![0.0; n], mag: vec![0.0; n], touched: Vec::new(), seen: vec![false; n], beta: 0.0 }
    }

    fn clear(&mut self) {
        for &j in &self.touched {
            self.a[j] = 0.0;
            self.mag[j] = 0.0;
            self.seen[j] = false;
        }
        self.touched.clear();
        self.beta = 0.0;
    }

    /// Adds `λ·row ≤ rhs`, where `rhs` is `λ` times the side that `λ`'s sign makes valid (the
    /// upper one for `λ > 0`, the lower one for `λ < 0`).
    fn add(&mut self, row: &SparseRow, lambda: f64, rhs: f64) {
        for &(j, a) in &row.coeffs {
            if !self.seen[j] {
                self.seen[j] = true;
                self.touched.push(j);
            }
            self.a[j] += lambda * a;
            self.mag[j] += (lambda * a).abs();
        }
        self.beta += rhs;
    }

    /// The nonzero terms `(column, coefficient, magnitude)`.
    fn terms_with_magnitudes(&self) -> impl Iterator<Item = (usize, f64, f64)> + '_ {
        self.touched.iter().map(|&j| (j, self.a[j], self.mag[j])).filter(|&(_, a, _)| a != 0.0)
    }
}

impl Separator<'_> {
    /// How far continuous column `j` is from its nearer bound at the point, simple or variable
    /// (infinite without bounds).
    fn distance(&self, j: usize) -> f64 {
        match self.nearest[j] {
            Some((Bound::Simple(Side::Lower) | Bound::VarLower { .. }, v)) => self.x[j] - v,
            Some((_, v)) => v - self.x[j],
            None => f64::INFINITY,
        }
    }

    /// Eliminates the aggregated row's continuous column farthest from its bounds with a row not
    /// yet used; false when every continuous column is at a bound or none can be eliminated.
    fn extend(&self, agg: &mut Aggregate, used: &mut Vec<usize>) -> bool {
        let mut cols: Vec<(f64, usize, f64)> = agg
            .terms_with_magnitudes()
            .filter(|&(j, a, mag)| !self.p.integer[j] && a.abs() > NOISE * mag)
            .map(|(j, a, _)| (self.distance(j), j, a))
            .filter(|&(d, j, _)| d > AT_BOUND * self.x[j].abs().max(1.0))
            .collect();
        cols.sort_by(|a, b| b.0.total_cmp(&a.0));
        for (_, j, aj) in cols {
            // the eliminating row: the tightest usable one at the point, relative to its size
            let mut best: Option<(f64, usize, f64, f64)> = None;
            for &(r, arj) in &self.p.col_rows[j] {
                if r >= self.model_rows || used.contains(&r) || self.p.rows[r].coeffs.len() > MAX_ROW_LEN {
                    continue;
                }
                let lambda = -aj / arj;
                if !(1e-4..=1e4).contains(&lambda.abs()) {
                    continue;
                }
                let row = &self.p.rows[r];
                // λ > 0 scales the `≤ ub` side, λ < 0 the `≥ lb` side (which then reads `≤ λ·lb`)
                let side = if lambda > 0.0 { row.ub } else { row.lb };
                if !side.is_finite() {
                    continue;
                }
                let slack = (side - self.activity[r]).abs() / arj.abs();
                if best.is_none_or(|b| slack < b.0) {
                    best = Some((slack, r, lambda, side));
                }
            }
            if let Some((_, r, lambda, side)) = best {
                agg.add(&self.p.rows[r], lambda, lambda * side);
                agg.a[j] = 0.0;
                used.push(r);
                return true;
            }
        }
        false
    }

    /// The base row over bound distances, or `None` when a column it needs has no finite
    /// bound or no integer column is left.
    fn distances(&self, agg: &Aggregate) -> Option<Distances> {
        let mut d = Distances { ints: Vec::new(), conts: Vec::new(), beta: agg.beta };
        // integer coefficients `(column, coefficient, magnitude)`, with what variable bounds
        // move onto binaries, merged per column
        let mut int_terms: Vec<(usize, f64, f64)> = Vec::new();
        let add_int = |terms: &mut Vec<(usize, f64, f64)>, j: usize, a: f64, mag: f64| match terms
            .iter_mut()
            .find(|t| t.0 == j)
        {
            Some(t) => {
                t.1 += a;
                t.2 += mag;
            }
            None => terms.push((j, a, mag)),
        };
        for (j, a, mag) in agg.terms_with_magnitudes() {
            if self.p.integer[j] {
                add_int(&mut int_terms, j, a, mag);
                continue;
            }
            if a.abs() <= NOISE * mag {
                d.beta -= self.relaxed_away(j, a)?;
                continue;
            }
            let (bound, value) = self.nearest[j]?;
            let xj = self.x[j];
            let (coef, dist) = match bound {
                Bound::Simple(Side::Lower) | Bound::VarLower { .. } => (a, xj - value),
                Bound::Simple(Side::Upper) | Bound::VarUpper { .. } => (-a, value - xj),
            };
            match bound {
                Bound::Simple(_) => d.beta -= a * value,
                Bound::VarLower { binary, at_zero, slope } | Bound::VarUpper { binary, at_zero, slope } => {
                    d.beta -= a * at_zero;
                    add_int(&mut int_terms, binary, a * slope, (a * slope).abs());
                }
            }
            if coef < 0.0 {
                d.conts.push((j, bound, coef, dist));
            }
        }
        // a binary of a variable bound may also be a term of the row: merged above, and what
        // cancelled to noise is relaxed away
        for (j, a, mag) in int_terms {
            let (l, u, xj) = (self.lb[j], self.ub[j], self.x[j]);
            if a == 0.0 {
                continue;
            }
            if a.abs() <= NOISE * mag {
                d.beta -= self.relaxed_away(j, a)?;
                continue;
            }
            if l == u {
                d.beta -= a * l;
                continue;
            }
            let side = match (l.is_finite(), u.is_finite()) {
                (false, false) => return None,
                (true, false) => Side::Lower,
                (false, true) => Side::Upper,
                (true, true) => {
                    if xj - l <= u - xj {
                        Side::Lower
                    } else {
                        Side::Upper
                    }
                }
            };
            match side {
                Side::Lower => {
                    d.beta -= a * l;
                    d.ints.push((j, side, a, xj - l));
                }
                Side::Upper => {
                    d.beta -= a * u;
                    d.ints.push((j, side, -a, u - xj));
                }
            }
        }
        (!d.ints.is_empty() && d.beta.is_finite()).then_some(d)
    }

    /// The least value of the term `a·x_j` over the column's bounds, which the right-hand side
    /// gives up when the term is dropped; `None` when that bound is infinite.
    fn relaxed_away(&self, j: usize, a: f64) -> Option<f64> {
        let bound = if a > 0.0 { self.lb[j] } else { self.ub[j] };
        bound.is_finite().then_some(a * bound)
    }

    /// The most efficacious c-MIR cut of the base row, in the problem's columns.
    fn round(&self, agg: &Aggregate) -> Option<MirCut> {
        let mut d = self.distances(agg)?;
        let mut divisors: Vec<f64> = Vec::new();
        for &(j, _, g, y) in &d.ints {
            let span = self.ub[j] - self.lb[j];
            if y > 1e-6 && y < span - 1e-6 && !divisors.iter().any(|&v| (v - g.abs()).abs() <= 1e-9 * v) {
                divisors.push(g.abs());
                if divisors.len() == MAX_DIVISORS {
                    break;
                }
            }
        }
        let mut best: Option<(f64, f64)> = None;
        for &delta in &divisors {
            if let Some(e) = efficacy(&d, delta) {
                if best.is_none_or(|b| e > b.0) {
                    best = Some((e, delta));
                }
            }
        }
        let (mut e_best, base) = best?;
        let mut delta = base;
        for k in [2.0, 4.0, 8.0] {
            if let Some(e) = efficacy(&d, base / k) {
                if e > e_best + 1e-12 {
                    (e_best, delta) = (e, base / k);
                }
            }
        }
        // flip single complementations (integer columns with both bounds finite)
        for i in 0..d.ints.len() {
            let (j, side, g, y) = d.ints[i];
            let span = self.ub[j] - self.lb[j];
            if !span.is_finite() || y <= 1e-6 {
                continue;
            }
            let flipped = match side {
                Side::Lower => (j, Side::Upper, -g, span - y),
                Side::Upper => (j, Side::Lower, -g, span - y),
            };
            // x = l + y = u − y' moves g·span between the sides: β' = β − g·span
            let beta = d.beta - g * span;
            let old = (d.ints[i], d.beta);
            d.ints[i] = flipped;
            d.beta = beta;
            match efficacy(&d, delta) {
                Some(e) if e > e_best + 1e-12 => e_best = e,
                _ => (d.ints[i], d.beta) = old,
            }
        }
        if e_best < MIN_EFFICACY {
            return None;
        }
        self.in_columns(&d, delta)
    }

    /// The cut of `d` with divisor `delta` back in the problem's columns, scaled to a largest
    /// coefficient of 1, tiny coefficients relaxed away with bounds, checked at the point.
    fn in_columns(&self, d: &Distances, delta: f64) -> Option<MirCut> {
        let (g, h, rhs) = rounded(d, delta)?;
        let mut coeffs: Vec<(usize, f64)> = Vec::with_capacity(g.len() + 2 * h.len());
        let mut ub = rhs;
        // the size of what the right-hand side was summed from, for the slack against rounding
        let mut ub_mag = rhs.abs();
        for (&(j, side, _, _), &c) in d.ints.iter().zip(&g) {
            match side {
                Side::Lower => {
                    coeffs.push((j, c));
                    ub += c * self.lb[j];
                    ub_mag += (c * self.lb[j]).abs();
                }
                Side::Upper => {
                    coeffs.push((j, -c));
                    ub -= c * self.ub[j];
                    ub_mag += (c * self.ub[j]).abs();
                }
            }
        }
        for (&(j, bound, _, _), &c) in d.conts.iter().zip(&h) {
            match bound {
                Bound::Simple(Side::Lower) => {
                    coeffs.push((j, c));
                    ub += c * self.lb[j];
                    ub_mag += (c * self.lb[j]).abs();
                }
                Bound::Simple(Side::Upper) => {
                    coeffs.push((j, -c));
                    ub -= c * self.ub[j];
                    ub_mag += (c * self.ub[j]).abs();
                }
                // c·s with s = x − at_zero − slope·z
                Bound::VarLower { binary, at_zero, slope } => {
                    coeffs.push((j, c));
                    coeffs.push((binary, -c * slope));
                    ub += c * at_zero;
                    ub_mag += (c * at_zero).abs();
                }
                // c·s with s = at_zero + slope·z − x
                Bound::VarUpper { binary, at_zero, slope } => {
                    coeffs.push((j, -c));
                    coeffs.push((binary, c * slope));
                    ub -= c * at_zero;
                    ub_mag += (c * at_zero).abs();
                }
            }
        }
        // a binary may appear twice (its own term and a variable bound's)
        coeffs.sort_unstable_by_key(|&(j, _)| j);
        coeffs.dedup_by(|later, first| {
            let same = later.0 == first.0;
            if same {
                first.1 += later.1;
            }
            same
        });
        coeffs.retain(|&(_, c)| c != 0.0);
        let scale = coeffs.iter().fold(0.0f64, |m, &(_, c)| m.max(c.abs()));
        if scale == 0.0 || !ub.is_finite() {
            return None;
        }
        ub /= scale;
        ub_mag /= scale;
        let mut kept = Vec::with_capacity(coeffs.len());
        for (j, c) in coeffs {
            let c = c / scale;
            if c.abs() >= MIN_COEF {
                kept.push((j, c));
                continue;
            }
            // c·x_j ≥ c·(its bound), so dropping the term keeps the cut valid with ub − that
            let bound = if c > 0.0 { self.lb[j] } else { self.ub[j] };
            if !bound.is_finite() {
                return None;
            }
            ub -= c * bound;
            ub_mag += (c * bound).abs();
        }
        // a little slack against the rounding of the arithmetic above
        ub += 1e-9 * ub_mag.max(1.0);
        let act: f64 = kept.iter().map(|&(j, c)| c * self.x[j]).sum();
        let norm = kept.iter().map(|&(_, c)| c * c).sum::<f64>().sqrt();
        let efficacy = (act - ub) / norm;
        (efficacy >= MIN_EFFICACY)
            .then_some(MirCut { row: SparseRow { coeffs: kept, lb: f64::NEG_INFINITY, ub }, efficacy })
    }
}

/// The bound of continuous column `j` nearest the point `x`, simple (from `lb`/`ub`) or variable
/// (from `vbs`), with its value at `x`; `None` when the column has neither kind.
fn nearer_bound(j: usize, x: &[f64], (lb, ub): (&[f64], &[f64]), vbs: &VariableBounds) -> Option<(Bound, f64)> {
    let xj = x[j];
    let mut lower = (Bound::Simple(Side::Lower), lb[j]);
    let mut upper = (Bound::Simple(Side::Upper), ub[j]);
    for vb in vbs.per_column.get(j).map_or(&[][..], Vec::as_slice) {
        let slope = vb.at_one - vb.at_zero;
        let value = vb.at_zero + slope * x[vb.binary];
        if vb.upper && value < upper.1 {
            upper = (Bound::VarUpper { binary: vb.binary, at_zero: vb.at_zero, slope }, value);
        } else if !vb.upper && value > lower.1 {
            lower = (Bound::VarLower { binary: vb.binary, at_zero: vb.at_zero, slope }, value);
        }
    }
    match (lower.1.is_finite(), upper.1.is_finite()) {
        (false, false) => None,
        (true, false) => Some(lower),
        (false, true) => Some(upper),
        (true, true) => Some(if xj - lower.1 <= upper.1 - xj { lower } else { upper }),
    }
}

/// The rounded cut of `d` with divisor `delta`: coefficients of the integer distances, of the
/// kept continuous ones, and the right-hand side; `None` when `f₀` is out of range.
fn rounded(d: &Distances, delta: f64) -> Option<(Vec<f64>, Vec<f64>, f64)> {
    let b = d.beta / delta;
    if !b.is_finite() || b.abs() > 1e9 {
        return None;
    }
    let f0 = b - b.floor();
    if !(MIN_FRAC..=MAX_FRAC).contains(&f0) {
        return None;
    }
    let g = d
        .ints
        .iter()
        .map(|&(_, _, g, _)| {
            let a = g / delta;
            let fj = a - a.floor();
            a.floor() + (fj - f0).max(0.0) / (1.0 - f0)
        })
        .collect();
    let h = d.conts.iter().map(|&(_, _, c, _)| c / (delta * (1.0 - f0))).collect();
    Some((g, h, b.floor()))
}

/// Violation over norm of the rounded cut at the point's distances (`None`: no cut).
fn efficacy(d: &Distances, delta: f64) -> Option<f64> {
    let (g, h, rhs) = rounded(d, delta)?;
    let act: f64 = d.ints.iter().zip(&g).map(|(t, c)| c * t.3).sum::<f64>()
        + d.conts.iter().zip(&h).map(|(t, c)| c * t.3).sum::<f64>();
    let norm = g.iter().chain(&h).map(|c| c * c).sum::<f64>().sqrt();
    (norm > 0.0).then(|| (act - rhs) / norm)
}

/// The most efficacious cuts first, none nearly parallel to one taken before, at most `limit`.
fn select(mut cuts: Vec<MirCut>, limit: usize) -> Vec<MirCut> {
    cuts.sort_by(|a, b| b.efficacy.total_cmp(&a.efficacy));
    let norm = |r: &SparseRow| r.coeffs.iter().map(|&(_, c)| c * c).sum::<f64>().sqrt();
    let mut taken: Vec<MirCut> = Vec::new();
    for cut in cuts {
        if taken.len() == limit {
            break;
        }
        let n1 = norm(&cut.row);
        let parallel = taken.iter().any(|t| {
            let dot = sparse_dot(&cut.row.coeffs, &t.row.coeffs);
            dot / (n1 * norm(&t.row)) > MAX_PARALLEL
        });
        if !parallel {
            taken.push(cut);
        }
    }
    taken
}

/// The dot product of two rows sorted by column.
fn sparse_dot(a: &[(usize, f64)], b: &[(usize, f64)]) -> f64 {
    let (mut i, mut k, mut s) = (0, 0, 0.0);
    while i < a.len() && k < b.len() {
        match a[i].0.cmp(&b[k].0) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => k += 1,
            std::cmp::Ordering::Equal => {
                s += a[i].1 * b[k].1;
                i += 1;
                k += 1;
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn row(coeffs: Vec<(usize, f64)>, lb: f64, ub: f64) -> SparseRow {
        SparseRow { coeffs, lb, ub }
    }

    /// The single cut `separate` finds, as `(coefficients, ub)` divided by the magnitude of
    /// column `by`'s coefficient.
    fn only_cut(p: &Problem, x: &[f64], vbs: &VariableBounds, by: usize) -> (Vec<(usize, f64)>, f64) {
        let (cuts, _) = separate(p, x, (&p.lb, &p.ub), vbs, p.rows.len(), 10);
        assert_eq!(cuts.len(), 1, "{cuts:?}");
        let c = &cuts[0].row;
        let k = c.coeffs.iter().find(|t| t.0 == by).map(|t| t.1.abs()).expect("the column is in the cut");
        (c.coeffs.iter().map(|&(j, a)| (j, a / k)).collect(), c.ub / k)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-7
    }

    #[test]
    fn a_single_row_rounds_to_the_textbook_mir_cut() {
        // y − s ≤ 1.5 with y ∈ {0..3}, s ≥ 0: the MIR cut is y − 2s ≤ 1, violated at (1.5, 0)
        let p = Problem::rows_for_tests(
            2,
            &[0],
            vec![row(vec![(0, 1.0), (1, -1.0)], f64::NEG_INFINITY, 1.5)],
            vec![],
            vec![0.0, 0.0],
            vec![3.0, 10.0],
        );
        let (coeffs, ub) = only_cut(&p, &[1.5, 0.0], &VariableBounds::default(), 0);
        assert!(close(coeffs[0].1, 1.0) && close(coeffs[1].1, -2.0) && close(ub, 1.0), "{coeffs:?} ≤ {ub}");
    }

    /// `x ≥ 2.5` over `x ∈ [0, 10]` and a binary `z` (column 1) in no row.
    fn only_a_lower_bound_row() -> Problem {
        let rows = vec![row(vec![(0, 1.0)], 2.5, f64::INFINITY)];
        Problem::rows_for_tests(2, &[1], rows, vec![], vec![0.0, 0.0], vec![10.0, 1.0])
    }

    #[test]
    fn a_path_through_a_big_m_row_gives_the_binary_its_bound() {
        // x ≥ 2.5 and x ≤ 10·z: aggregated along x, −10z ≤ −2.5, which rounds to z ≥ 1
        let rows =
            vec![row(vec![(0, 1.0)], 2.5, f64::INFINITY), row(vec![(0, 1.0), (1, -10.0)], f64::NEG_INFINITY, 0.0)];
        let p = Problem::rows_for_tests(2, &[1], rows, vec![], vec![0.0, 0.0], vec![10.0, 1.0]);
        let (coeffs, ub) = only_cut(&p, &[2.5, 0.25], &VariableBounds::default(), 1);
        assert_eq!(coeffs.len(), 1, "{coeffs:?}");
        assert!(coeffs[0].0 == 1 && close(coeffs[0].1, -1.0) && close(ub, -1.0), "{coeffs:?} ≤ {ub}");
        // at z = 1 the cut holds; without the big-M row there is nothing to round
        let p = only_a_lower_bound_row();
        assert!(separate(&p, &[2.5, 0.25], (&p.lb, &p.ub), &VariableBounds::default(), 1, 10).0.is_empty());
    }

    #[test]
    fn a_variable_bound_from_probing_replaces_the_big_m_row() {
        // the same x ≥ 2.5, and probing's x ≤ 0 at z = 0, x ≤ 10 at z = 1 (x ≤ 10·z)
        let p = only_a_lower_bound_row();
        let mut found = Candidates::default();
        found.record(&p, 1, (&[0.0, 0.0], &[0.0, 0.0]), (&[0.0, 1.0], &[10.0, 1.0]));
        let vbs = VariableBounds::new(2, &found, &p.lb, &p.ub);
        assert_eq!(vbs.len(), 1);
        let (coeffs, ub) = only_cut(&p, &[2.5, 0.25], &vbs, 1);
        assert!(coeffs.iter().all(|&(j, a)| j == 1 || a.abs() < 1e-9), "{coeffs:?}");
        assert!(close(ub, -1.0), "{coeffs:?} ≤ {ub}");
    }

    #[test]
    fn cancellation_noise_is_never_rounded() {
        // x + 0.7z = 0.3 and the same row times 3 (x ∈ [−100, 100], z ∈ {0..3}): eliminating x
        // leaves z the coefficient 2.1 − 3·0.7 ≈ 4e-16 and β ≈ 1e-16, whose quotient is O(1);
        // rounded, it gave both z ≤ 0 and z ≥ 1. Every cut must hold at every (0.3 − 0.7z, z).
        let rows = vec![row(vec![(0, 1.0), (1, 0.7)], 0.3, 0.3), row(vec![(0, 3.0), (1, 2.1)], 0.9, 0.9)];
        let p = Problem::rows_for_tests(2, &[1], rows, vec![], vec![-100.0, 0.0], vec![100.0, 3.0]);
        let (cuts, _) = separate(&p, &[0.09, 0.3], (&p.lb, &p.ub), &VariableBounds::default(), 2, 10);
        for cut in &cuts {
            for z in 0..=3 {
                let z = f64::from(z);
                let at = [0.3 - 0.7 * z, z];
                let act: f64 = cut.row.coeffs.iter().map(|&(j, c)| c * at[j]).sum();
                assert!(act <= cut.row.ub + 1e-9, "{:?} cuts off {at:?}", cut.row);
            }
        }
    }

    /// The feasible interval of the continuous column 0 of `p` with the integer columns at
    /// `ints` (columns 1..), or `None` when empty.
    fn interval(p: &Problem, ints: &[f64]) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (p.lb[0], p.ub[0]);
        for r in &p.rows {
            let rest: f64 = r.coeffs.iter().filter(|t| t.0 != 0).map(|&(j, a)| a * ints[j - 1]).sum();
            let c = r.coeffs.iter().find(|t| t.0 == 0).map_or(0.0, |t| t.1);
            let (l, u) = (r.lb - rest, r.ub - rest);
            if c == 0.0 {
                if l > 1e-12 || u < -1e-12 {
                    return None;
                }
            } else if c > 0.0 {
                (lo, hi) = (lo.max(l / c), hi.min(u / c));
            } else {
                (lo, hi) = (lo.max(u / c), hi.min(l / c));
            }
        }
        (lo <= hi).then_some((lo, hi))
    }

    /// Every integer assignment of columns 1.. of `p` (binaries, and a last column in 0..=3).
    fn assignments(p: &Problem) -> Vec<Vec<f64>> {
        let mut all = vec![Vec::new()];
        for j in 1..p.n {
            let vals: Vec<f64> = (p.lb[j] as i64..=p.ub[j] as i64).map(|v| v as f64).collect();
            all = all.into_iter().flat_map(|a| vals.iter().map(move |&v| [a.clone(), vec![v]].concat())).collect();
        }
        all
    }

    proptest! {
        // instances without a feasible point are rejected (there is nothing to check): allow
        // many, so that 300 are checked
        #![proptest_config(ProptestConfig { cases: 300, max_global_rejects: 100_000, ..ProptestConfig::default() })]

        /// One continuous column in [0, 10], 2–4 binaries and an integer in 0..=3, random rows and
        /// a random point; variable bounds computed by enumeration. Every cut holds at every
        /// feasible point (checked at both ends of the continuous column's feasible interval of
        /// every integer assignment).
        #[test]
        fn every_cut_holds_at_every_feasible_point(
            binaries in 2usize..=4,
            coefs in proptest::collection::vec(proptest::collection::vec(-6i32..=6, 6), 2..=5),
            sides in proptest::collection::vec((-20i32..=20, 0u8..4), 5),
            point in proptest::collection::vec(0.0f64..1.0, 6),
            tenths in proptest::bool::ANY,
            duplicate in 0u8..4,
        ) {
            let n = binaries + 2;
            let mut rows = Vec::new();
            // multiples of 0.5 are exact in binary, multiples of 0.7 are not (cancellation noise)
            let unit = if tenths { 0.7 } else { 0.5 };
            for (k, c) in coefs.iter().enumerate() {
                let coeffs: Vec<(usize, f64)> = (0..n).map(|j| (j, f64::from(c[j]) * unit)).filter(|t| t.1 != 0.0).collect();
                if coeffs.is_empty() {
                    continue;
                }
                let (s, kind) = sides[k];
                let s = f64::from(s) * 0.5;
                // sides mostly slack at the box's centre, so that most instances are feasible
                let (lb, ub) = match kind {
                    0 => (f64::NEG_INFINITY, s + 6.0),
                    1 => (s - 6.0, f64::INFINITY),
                    2 => (s - 3.0, s + 3.0),
                    _ => (s * 0.1, s * 0.1),
                };
                rows.push(row(coeffs, lb, ub));
            }
            // the first row again, scaled by 3, 1.3 or 0.7 (linearly dependent rows)
            if let (Some(first), Some(k)) = (rows.first().cloned(), [None, Some(3.0), Some(1.3), Some(0.7)][usize::from(duplicate)]) {
                let coeffs = first.coeffs.iter().map(|&(j, a)| (j, a * k)).collect();
                rows.push(row(coeffs, first.lb * k, first.ub * k));
            }
            let int: Vec<usize> = (1..n).collect();
            let mut lb = vec![0.0; n];
            let mut ub = vec![1.0; n];
            ub[0] = 10.0;
            ub[n - 1] = 3.0;
            lb[0] = 0.0;
            let p = Problem::rows_for_tests(n, &int, rows, vec![], lb, ub);
            let feasible: Vec<(Vec<f64>, (f64, f64))> =
                assignments(&p).into_iter().filter_map(|a| interval(&p, &a).map(|i| (a, i))).collect();
            prop_assume!(!feasible.is_empty());
            // the variable bounds of x at each binary, from the feasible points themselves
            let mut found = Candidates::default();
            for z in 1..=binaries {
                let ends = |v: f64| {
                    let xs: Vec<(f64, f64)> = feasible.iter().filter(|f| f.0[z - 1] == v).map(|f| f.1).collect();
                    (!xs.is_empty()).then(|| (xs.iter().map(|i| i.0).fold(f64::INFINITY, f64::min), xs.iter().map(|i| i.1).fold(f64::NEG_INFINITY, f64::max)))
                };
                if let (Some(e0), Some(e1)) = (ends(0.0), ends(1.0)) {
                    let (mut l0, mut u0, mut l1, mut u1) = (p.lb.clone(), p.ub.clone(), p.lb.clone(), p.ub.clone());
                    (l0[0], u0[0], l1[0], u1[0]) = (e0.0, e0.1, e1.0, e1.1);
                    (l0[z], u0[z], l1[z]) = (0.0, 0.0, 1.0);
                    found.record(&p, z, (&l0, &u0), (&l1, &u1));
                }
            }
            let vbs = VariableBounds::new(n, &found, &p.lb, &p.ub);
            let x: Vec<f64> = (0..n).map(|j| point[j] * p.ub[j]).collect();
            let (cuts, _) = separate(&p, &x, (&p.lb, &p.ub), &vbs, p.rows.len(), 50);
            for cut in &cuts {
                prop_assert!(cut.efficacy >= MIN_EFFICACY);
                for (a, (xl, xu)) in &feasible {
                    for x0 in [*xl, *xu] {
                        let act: f64 = cut.row.coeffs.iter().map(|&(j, c)| c * if j == 0 { x0 } else { a[j - 1] }).sum();
                        prop_assert!(act <= cut.row.ub + 1e-7, "cut {:?} fails at x = {x0}, {a:?}: {act}", cut.row);
                    }
                }
            }
        }
    }
}
