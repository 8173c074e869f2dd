//! Big-M lowering of indicator constraints, with M derived from bounds.
//!
//! **Source form:** `z = 1 ⇒ lb ≤ aᵀx ≤ ub` (or `z = 0 ⇒ …`) on a binary `z`.
//! **Target form:** for the upper side, `aᵀx − ub ≤ M⁺·(1 − z)` (for `z = 0 ⇒`: `≤ M⁺·z`) with
//! `M⁺ = max(aᵀx) − ub` over the column bounds — the tightest valid M; for the lower side,
//! `aᵀx − lb ≥ −M⁻·(1 − z)` with `M⁻ = lb − min(aᵀx)`. A side with `M ≤ 0` holds whatever `z`
//! is and gives no row. An equality gives both rows.
//!
//! An infinite `max(aᵀx)` (or `min`) is an error naming the unbounded variable, unless the user
//! gave an override for that side (then the derived M is infinite and the override is used):
//! there is never a default constant. A user override smaller than the derived M is used and its
//! reason recorded in the row's origin; a larger one is replaced by the derived M (also recorded).

use crate::indicator::BigMOverride;
use crate::standard_form::{Column, Origin, Row};

/// An indicator over standard-form columns, waiting for this pass.
#[derive(Clone, Debug, PartialEq)]
pub struct PendingIndicator {
    /// Binary column.
    pub binary: usize,
    /// Value of the binary at which the constraint holds.
    pub active_when: bool,
    /// `(column, coefficient)` of `aᵀx` (the binary may appear).
    pub coeffs: Vec<(usize, f64)>,
    /// Lower bound of `aᵀx`.
    pub lb: f64,
    /// Upper bound of `aᵀx`.
    pub ub: f64,
    /// Base name for the generated rows.
    pub name: String,
    /// The model item.
    pub origin: Origin,
    /// User override, if any.
    pub big_m: Option<BigMOverride>,
}

/// Which side of an indicator a row enforces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// `aᵀx ≤ ub`.
    Upper,
    /// `aᵀx ≥ lb`.
    Lower,
}

/// The M chosen for one side of one indicator.
#[derive(Clone, Debug, PartialEq)]
pub struct BigMRecord {
    /// Name of the generated row (or of the indicator, when the side needed no row).
    pub row: String,
    /// Which side.
    pub side: Side,
    /// M derived from bounds.
    pub derived: f64,
    /// M used in the row.
    pub used: f64,
    /// The override's reason when a user value was used.
    pub reason: Option<String>,
    /// Column of the indicator's binary.
    pub binary: usize,
    /// Value of the binary at which the constraint holds.
    pub active_when: bool,
}

/// Why an indicator could not be lowered.
#[derive(Clone, Debug, PartialEq)]
pub struct UnboundedIndicator {
    /// Indicator name.
    pub indicator: String,
    /// The column whose infinite bound makes M infinite.
    pub column: usize,
    /// Which side needed it.
    pub side: Side,
}

/// The interval `[min, max]` of `Σ a_j x_j` over column bounds; on an infinite side, the first
/// column responsible.
pub fn expression_range(coeffs: &[(usize, f64)], cols: &[Column]) -> ((f64, Option<usize>), (f64, Option<usize>)) {
    let (mut lo, mut hi) = (0.0, 0.0);
    let (mut lo_bad, mut hi_bad) = (None, None);
    for &(j, a) in coeffs {
        let (l, h) = if a > 0.0 { (a * cols[j].lb, a * cols[j].ub) } else { (a * cols[j].ub, a * cols[j].lb) };
        if l.is_finite() {
            lo += l;
        } else {
            lo_bad.get_or_insert(j);
        }
        if h.is_finite() {
            hi += h;
        } else {
            hi_bad.get_or_insert(j);
        }
    }
    let lo = if lo_bad.is_some() { f64::NEG_INFINITY } else { lo };
    let hi = if hi_bad.is_some() { f64::INFINITY } else { hi };
    ((lo, lo_bad), (hi, hi_bad))
}

/// Sorts `(column, coefficient)` pairs, adds duplicates and drops zeros, in place; shared by the
/// passes that build rows.
pub fn merge(coeffs: &mut Vec<(usize, f64)>) {
    coeffs.sort_by_key(|t| t.0);
    let mut out: Vec<(usize, f64)> = Vec::with_capacity(coeffs.len());
    for &(j, a) in coeffs.iter() {
        match out.last_mut() {
            Some(last) if last.0 == j => last.1 += a,
            _ => out.push((j, a)),
        }
    }
    out.retain(|t| t.1 != 0.0);
    *coeffs = out;
}

/// Lowers one indicator into at most two rows.
pub fn lower_indicator(
    ind: &PendingIndicator,
    cols: &[Column],
) -> Result<(Vec<Row>, Vec<BigMRecord>), UnboundedIndicator> {
    let ((min, min_bad), (max, max_bad)) = expression_range(&ind.coeffs, cols);
    let mut rows = Vec::new();
    let mut records = Vec::new();
    let sides = [(Side::Upper, ind.ub, max - ind.ub, max_bad), (Side::Lower, ind.lb, ind.lb - min, min_bad)];
    for (side, rhs, derived, bad) in sides {
        if !rhs.is_finite() {
            continue;
        }
        let user = ind.big_m.as_ref().and_then(|o| match side {
            Side::Upper => o.upper,
            Side::Lower => o.lower,
        });
        // No finite M from bounds: only a user override for this side can lower it.
        if let (Some(column), None) = (bad, user) {
            return Err(UnboundedIndicator { indicator: ind.name.clone(), column, side });
        }
        let suffix = match side {
            Side::Upper => "ub",
            Side::Lower => "lb",
        };
        let row_name = format!("{}_{suffix}", ind.name);
        let (used, reason) = match user {
            Some(u) if u < derived => (u, ind.big_m.as_ref().map(|o| o.reason.clone())),
            Some(u) if u == derived => (derived, Some("user M equals the bound-derived M".to_string())),
            Some(_) => (derived, Some("user M exceeded the bound-derived M and was replaced by it".to_string())),
            None => (derived, None),
        };
        records.push(BigMRecord {
            row: row_name.clone(),
            side,
            derived,
            used,
            reason: reason.clone(),
            binary: ind.binary,
            active_when: ind.active_when,
        });
        if derived <= 0.0 {
            continue; // holds for every z within the bounds
        }
        // Upper: aᵀx + M·z ≤ ub + M (active at 1) or aᵀx − M·z ≤ ub (active at 0).
        // Lower: aᵀx − M·z ≥ lb − M (active at 1) or aᵀx + M·z ≥ lb (active at 0).
        let sign = match side {
            Side::Upper => 1.0,
            Side::Lower => -1.0,
        };
        let zcoef = if ind.active_when { sign * used } else { -sign * used };
        let shift = if ind.active_when { sign * used } else { 0.0 };
        let mut coeffs = ind.coeffs.clone();
        coeffs.push((ind.binary, zcoef));
        merge(&mut coeffs);
        let (lb, ub) = match side {
            Side::Upper => (f64::NEG_INFINITY, rhs + shift),
            Side::Lower => (rhs + shift, f64::INFINITY),
        };
        let mut detail =
            format!("{} side of `{}` when z = {}, M = {used:.6e}", suffix, ind.name, u8::from(ind.active_when));
        match &reason {
            Some(r) => detail.push_str(&format!(" (derived {derived:.6e}; {r})")),
            None => detail.push_str(" (from bounds)"),
        }
        rows.push(Row { name: row_name, coeffs, lb, ub, origin: Origin { source: ind.origin.source, detail } });
    }
    Ok((rows, records))
}
