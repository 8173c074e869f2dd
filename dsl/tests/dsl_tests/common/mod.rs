//! Shared helpers of the lowering tests: a deterministic text dump of a `StandardForm`
//! (in the style of MathOptInterface's bridge tests, which compare a bridged model with an
//! expected model written as text), point extension for McCormick lowerings, and seeded
//! proptest configurations.

use mico_dsl::standard_form::{ColumnOrigin, Factor, Row, StandardForm};
use mico_dsl::GroupKind;
use proptest::test_runner::{Config, RngSeed};

/// A number as `{}` prints it, with `-0` shown as `0`.
pub fn num(x: f64) -> String {
    format!("{}", x + 0.0)
}

/// `2 x - 3 y + 1 z` (coefficients always written; `0` for an empty sum).
pub fn linear_text(coeffs: &[(usize, f64)], names: &[String]) -> String {
    let mut s = String::new();
    for (i, &(j, a)) in coeffs.iter().enumerate() {
        let a = a + 0.0;
        if i == 0 {
            s.push_str(&format!("{} {}", num(a), names[j]));
        } else if a < 0.0 {
            s.push_str(&format!(" - {} {}", num(-a), names[j]));
        } else {
            s.push_str(&format!(" + {} {}", num(a), names[j]));
        }
    }
    if s.is_empty() {
        s.push('0');
    }
    s
}

/// `name: lb <= expr <= ub`, `name: expr <= ub`, `name: expr >= lb`, `name: expr == rhs`
/// or `name: expr free`.
pub fn row_text(r: &Row, names: &[String]) -> String {
    let e = linear_text(&r.coeffs, names);
    let body = match (r.lb.is_finite(), r.ub.is_finite()) {
        (true, true) if r.lb == r.ub => format!("{e} == {}", num(r.lb)),
        (true, true) => format!("{} <= {e} <= {}", num(r.lb), num(r.ub)),
        (false, true) => format!("{e} <= {}", num(r.ub)),
        (true, false) => format!("{e} >= {}", num(r.lb)),
        (false, false) => format!("{e} free"),
    };
    format!("{}: {body}", r.name)
}

/// A deterministic text form of a standard form:
///
/// ```text
/// columns:
///   x in [0, 4]
///   z in [0, 1] integer
/// rows:
///   cap_ub: 1 x + 1 y + 4 z <= 5
/// sos1:
///   exactly-one {y0, y1} from Bilinear(BilinearId(0))
/// objective: minimize (model sense Minimize)
///   constant: 4
///   linear: -4 x + 1 y
///   hessian: x*x 2
///   squares (from model): constant 0; linear 1 y; 1 * (1 x - 2)^2
/// ```
///
/// Sections with nothing in them (`sos1`, `hessian`, `squares`) are left out.
pub fn dump(form: &StandardForm) -> String {
    let names: Vec<String> = form.columns.iter().map(|c| c.name.clone()).collect();
    let mut out = String::from("columns:\n");
    for c in &form.columns {
        out.push_str(&format!(
            "  {} in [{}, {}]{}\n",
            c.name,
            num(c.lb),
            num(c.ub),
            if c.integer { " integer" } else { "" }
        ));
    }
    out.push_str("rows:\n");
    for r in &form.rows {
        out.push_str(&format!("  {}\n", row_text(r, &names)));
    }
    if !form.sos1.is_empty() {
        out.push_str("sos1:\n");
        for s in &form.sos1 {
            let kind = match s.kind {
                GroupKind::ExactlyOne => "exactly-one",
                GroupKind::AtMostOne => "at-most-one",
            };
            let members: Vec<&str> = s.columns.iter().map(|&j| names[j].as_str()).collect();
            out.push_str(&format!("  {kind} {{{}}} from {:?}\n", members.join(", "), s.source));
        }
    }
    let o = &form.objective;
    out.push_str(&format!("objective: minimize (model sense {:?})\n", form.sense));
    out.push_str(&format!("  constant: {}\n", num(o.constant)));
    let dense = |v: &[f64]| -> Vec<(usize, f64)> {
        v.iter().enumerate().filter(|t| *t.1 != 0.0).map(|(j, &a)| (j, a)).collect()
    };
    out.push_str(&format!("  linear: {}\n", linear_text(&dense(&o.linear), &names)));
    if !o.hessian.is_empty() {
        let h: Vec<String> =
            o.hessian.iter().map(|&(i, j, v)| format!("{}*{} {}", names[i], names[j], num(v))).collect();
        out.push_str(&format!("  hessian: {}\n", h.join(", ")));
    }
    let sq = &o.squares;
    if !sq.terms.is_empty() {
        let terms: Vec<String> = sq
            .terms
            .iter()
            .map(|t| {
                let inner = linear_text(&t.coeffs, &names);
                let inner = if t.offset == 0.0 {
                    inner
                } else if t.offset < 0.0 {
                    format!("{inner} - {}", num(-t.offset))
                } else {
                    format!("{inner} + {}", num(t.offset))
                };
                format!("{} * ({inner})^2", num(t.weight))
            })
            .collect();
        out.push_str(&format!(
            "  squares ({}): constant {}; linear {}; {}\n",
            if sq.from_model { "from model" } else { "factorised" },
            num(sq.constant),
            linear_text(&dense(&sq.linear), &names),
            terms.join(" + ")
        ));
    }
    out
}

/// Compares a dump with an expected text (leading/trailing blank lines and each line's
/// indentation common to the literal ignored), printing both on mismatch.
pub fn assert_dump(form: &StandardForm, expected: &str) {
    let got = dump(form);
    let want = unindent(expected);
    if got.trim_end() != want.trim_end() {
        let diff: Vec<String> = got
            .lines()
            .zip(want.lines())
            .enumerate()
            .filter(|(_, (g, w))| g != w)
            .map(|(i, (g, w))| format!("line {}:\n   got: {g}\n  want: {w}", i + 1))
            .collect();
        panic!(
            "standard form differs from the expected model\n--- got ---\n{got}--- want ---\n{want}\n--- first differences ---\n{}\n(line counts: got {}, want {})",
            diff.join("\n"),
            got.lines().count(),
            want.lines().count()
        );
    }
}

/// Removes the common leading indentation of a multi-line literal and the first empty line.
pub fn unindent(s: &str) -> String {
    let lines: Vec<&str> = s.lines().skip_while(|l| l.trim().is_empty()).collect();
    let indent =
        lines.iter().filter(|l| !l.trim().is_empty()).map(|l| l.len() - l.trim_start().len()).min().unwrap_or(0);
    let mut out = String::new();
    for l in lines {
        out.push_str(if l.len() >= indent { &l[indent..] } else { l.trim_start() });
        out.push('\n');
    }
    out
}

/// Extends model values `(…, u, v, w, …)` to a full column vector of `form` for the McCormick
/// lowering of bilinear `b` (index into `form.bilinears`) with cell `cell` chosen: that cell's
/// binary is 1 and its hull copies equal the originals; every other binary and copy is 0.
/// Columns of other bilinears are left as they are in `x` (which must have `num_cols` entries).
pub fn choose_cell(form: &StandardForm, x: &mut [f64], b: usize, cell: usize) {
    let info = &form.bilinears[b];
    let (u, v, w) = (x[info.u], x[info.v], x[info.w]);
    for (j, c) in form.columns.iter().enumerate() {
        match c.origin {
            ColumnOrigin::CellBinary { bilinear, cell: k } if bilinear.0 == b => {
                x[j] = if k == cell { 1.0 } else { 0.0 };
            }
            ColumnOrigin::CellCopy { bilinear, cell: k, of } if bilinear.0 == b => {
                x[j] = if k != cell {
                    0.0
                } else {
                    match of {
                        Factor::U => u,
                        Factor::V => v,
                        Factor::W => w,
                    }
                };
            }
            _ => {}
        }
    }
}

/// Model values padded with zeros to the form's column count.
pub fn padded(form: &StandardForm, model_values: &[f64]) -> Vec<f64> {
    let mut x = model_values.to_vec();
    x.resize(form.num_cols(), 0.0);
    x
}

/// The cells of bilinear `b`'s envelope that contain `(u, v)` (closed cells).
pub fn containing_cells(form: &StandardForm, b: usize, u: f64, v: f64) -> Vec<usize> {
    form.bilinears[b]
        .envelope
        .cells()
        .iter()
        .enumerate()
        .filter(|(_, c)| c.u_lo <= u && u <= c.u_hi && c.v_lo <= v && v <= c.v_hi)
        .map(|(k, _)| k)
        .collect()
}

/// Worst violation of rows, column bounds and integrality at `x`.
pub fn form_violation(form: &StandardForm, x: &[f64]) -> f64 {
    form.max_row_violation(x).0.max(form.max_column_violation(x))
}

/// A seeded, quiet proptest configuration with `cases` cases.
pub fn config(cases: u32, seed: u64) -> Config {
    Config { cases, rng_seed: RngSeed::Fixed(seed), failure_persistence: None, ..Config::default() }
}
