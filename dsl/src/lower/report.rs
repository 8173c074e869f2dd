//! A readable table of what lowering derived: every big-M (row, binary, M, where it came from)
//! and every McCormick envelope (w, u, v, the factors' ranges, u's breakpoints).
//!
//! For `mico solve --print-bounds`: the numbers a reviewer needs to judge how tight a model is,
//! without reading the MPS file.

use super::big_m::{expression_range, Side};
use super::Lowered;
use std::collections::HashMap;
use std::fmt::Write as _;

/// The big-M and McCormick tables of a lowered model, one line per big-M side and per bilinear.
///
/// The big-M "source" says where M came from: `bounds` (the tightest M over the propagated
/// column bounds, naming the term of the widest range, the one that contributes most to M) or
/// the user override's reason. A side whose derived M is at most 0 holds for every value of the
/// binary and produced no row; it is listed as `(no row)`.
pub fn bounds_table(l: &Lowered) -> String {
    let form = &l.form;
    let rows: HashMap<&str, usize> = form.rows.iter().enumerate().map(|(i, r)| (r.name.as_str(), i)).collect();
    let col = |j: usize| form.columns.get(j).map_or("?", |c| c.name.as_str());
    let mut s = String::new();
    let _ = writeln!(s, "big-M ({} sides)", l.big_m.len());
    let _ = writeln!(
        s,
        "  {:<34} {:<16} {:<4} {:<5} {:>12} {:>12}  source",
        "row", "binary", "when", "side", "M", "derived"
    );
    for r in &l.big_m {
        let side = match r.side {
            Side::Upper => "ub",
            Side::Lower => "lb",
        };
        let row_idx = rows.get(r.row.as_str()).copied();
        let source = match (&r.reason, row_idx) {
            (Some(reason), _) => format!("user: {reason}"),
            (None, Some(i)) => {
                // The widest term a·x (other than the binary) drives M.
                let terms: Vec<(usize, f64)> =
                    form.rows[i].coeffs.iter().copied().filter(|&(j, _)| j != r.binary).collect();
                let widest = terms.iter().copied().max_by(|a, b| width(form, *a).total_cmp(&width(form, *b)));
                let ((lo, _), (hi, _)) = expression_range(&terms, &form.columns);
                match widest {
                    Some((j, a)) => format!(
                        "bounds: aᵀx ∈ [{lo:.4e}, {hi:.4e}], widest term {a:.4}·{} ∈ [{:.4e}, {:.4e}]",
                        col(j),
                        form.columns[j].lb,
                        form.columns[j].ub
                    ),
                    None => "bounds".to_string(),
                }
            }
            (None, None) => "bounds (no row: the side holds for both values of the binary)".to_string(),
        };
        let name = if row_idx.is_some() { r.row.clone() } else { format!("{} (no row)", r.row) };
        let _ = writeln!(
            s,
            "  {:<34} {:<16} {:<4} {:<5} {:>12.5e} {:>12.5e}  {}",
            name,
            col(r.binary),
            u8::from(r.active_when),
            side,
            r.used,
            r.derived,
            source
        );
    }
    let _ = writeln!(s, "McCormick envelopes ({})", form.bilinears.len());
    let _ = writeln!(
        s,
        "  {:<16} {:<16} {:<16} {:<27} {:<27} {:>6} {:>11}  u breakpoints",
        "w", "u", "v", "u range", "v range", "cells", "max error"
    );
    for b in &form.bilinears {
        let range =
            |j: usize| form.columns.get(j).map_or_else(|| "?".to_string(), |c| format!("[{:.5e}, {:.5e}]", c.lb, c.ub));
        let e = &b.envelope;
        let breaks: Vec<String> = e.u_breaks.iter().map(|x| format!("{x:.5e}")).collect();
        let mut breaks = breaks.join(", ");
        if e.v_breaks.len() > 2 {
            let v: Vec<String> = e.v_breaks.iter().map(|x| format!("{x:.5e}")).collect();
            let _ = write!(breaks, "; v breakpoints {}", v.join(", "));
        }
        let _ = writeln!(
            s,
            "  {:<16} {:<16} {:<16} {:<27} {:<27} {:>6} {:>11.4e}  {}",
            col(b.w),
            col(b.u),
            col(b.v),
            range(b.u),
            range(b.v),
            e.cell_count(),
            e.max_error(),
            breaks
        );
    }
    s
}

/// `|a|·(ub − lb)` of a term (infinite for an unbounded column).
fn width(form: &crate::StandardForm, (j, a): (usize, f64)) -> f64 {
    form.columns.get(j).map_or(0.0, |c| a.abs() * (c.ub - c.lb))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{lower, Bilinear, Indicator, LinearConstraint, LowerOptions, Model, VarSpec};

    #[test]
    fn the_table_names_rows_binaries_and_numbers() {
        let mut m = Model::new("t");
        let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
        let y = m.add_var(VarSpec::continuous(-1.0, 2.0).named("y")).unwrap();
        let w = m.add_var(VarSpec::free().named("w")).unwrap();
        let z = m.add_var(VarSpec::binary().named("z")).unwrap();
        m.add(Indicator::new(z, true, LinearConstraint::leq(x + y, 1.0).named("ind"))).unwrap();
        m.add(Bilinear::new(w, x, y).pieces(2).named("prod")).unwrap();
        let l = lower(&m, &LowerOptions::plain()).unwrap();
        let t = bounds_table(&l);
        // max(x + y) = 6, so M = 6 − 1 = 5; x is the widest term (range 4).
        let line = t.lines().find(|s| s.contains("ind_ub")).unwrap_or_else(|| panic!("{t}"));
        assert!(line.contains(" z ") && line.contains("5.00000e0") && line.contains("widest term 1.0000·x"), "{line}");
        let env =
            t.lines().find(|s| s.trim_start().starts_with("w ") && s.contains('[')).unwrap_or_else(|| panic!("{t}"));
        assert!(env.contains("[0.00000e0, 4.00000e0]") && env.contains("2.00000e0, 4.00000e0"), "{env}");
    }
}
