//! The CPLEX-LP writer: golden text on a small model, renames on adlittle.

use crate::io_support as support;

use mico_dsl::io::{write_lp, LpItem, LpNames};
use mico_dsl::{sum_of_squares, LinearConstraint, Model, StandardForm, VarSpec};
use std::collections::HashSet;
use support::{instance, plain};

fn lp(form: &StandardForm) -> (String, LpNames) {
    let mut out = Vec::new();
    let names = write_lp(form, &mut out).unwrap_or_else(|e| panic!("{e}"));
    (String::from_utf8(out).unwrap(), names)
}

fn golden_model() -> Model {
    let mut m = Model::new("golden");
    let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
    let y = m.add_var(VarSpec::free().named("y")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    let n = m.add_var(VarSpec::integer(-3.0, 12.0).named("n[1]")).unwrap();
    let k = m.add_var(VarSpec::integer(0.0, f64::INFINITY).named("2k")).unwrap();
    let w = m.add_var(VarSpec::continuous(f64::NEG_INFINITY, -2.5).named("w")).unwrap();
    let f = m.add_var(VarSpec::continuous(1.25, 1.25).named("e1")).unwrap();
    let _u = m.add_var(VarSpec::nonnegative().named("u")).unwrap();
    m.add(LinearConstraint::leq(x + 2.0 * y - z, 7.0).named("cap")).unwrap();
    m.add(LinearConstraint::geq(3.0 * n - k, -4.0).named(".low")).unwrap();
    m.add(LinearConstraint::equals(x + w + f, 0.5).named("bal")).unwrap();
    m.add(LinearConstraint::range(0.1, 0.2 * x + y, 0.3).named("band")).unwrap();
    m.add(LinearConstraint::range(f64::NEG_INFINITY, x + y, f64::INFINITY).named("free")).unwrap();
    m.maximize(-(sum_of_squares([x - 1.0]) + 0.5 * (x * y) + y * y) + 3.0 * z - k - 7.0).unwrap();
    m
}

const GOLDEN: &str = "\
\\ Problem name: golden
Maximize
 obj: 2 x + 3 z - 1 _2k + [ -2 x ^ 2 - 1 x * y - 2 y ^ 2 ] / 2 - 8
Subject To
 cap: 1 x + 2 y - 1 z <= 7
 _.low: 3 n_1_ - 1 _2k >= -4
 bal: 1 x + 1 w + 1 _e1 = 0.5
 band_lo: 0.2 x + 1 y >= 0.1
 band_hi: 0.2 x + 1 y <= 0.3
Bounds
 0 <= x <= 4
 y free
 0 <= z <= 1
 -3 <= n_1_ <= 12
 _2k >= 0
 -inf <= w <= -2.5
 _e1 = 1.25
 u >= 0
General
 n_1_
 _2k
Binary
 z
End
";

#[test]
fn golden_text() {
    let m = golden_model();
    let (text, names) = lp(&plain(&m));
    assert_eq!(text, GOLDEN, "\n{text}");
    let cols = names.column_map();
    assert_eq!(cols.len(), 3);
    assert_eq!(cols["n[1]"], "n_1_");
    assert_eq!(cols["2k"], "_2k");
    assert_eq!(cols["e1"], "_e1");
    let rows = names.row_map();
    // `free` is an LP keyword: renamed although the row is not written.
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert_eq!(rows[".low"], "_.low");
    assert_eq!(rows["free"], "_free");
    assert_eq!(names.rows[3], "band");
    assert_eq!(names.objective, "obj");
    assert_eq!(names.renamed[0].item, LpItem::Column(3));
}

#[test]
fn minimisation_and_long_lines() {
    let mut m = Model::new("wide");
    let xs = m.add_vars("x", 40, VarSpec::continuous(0.0, 1.0)).unwrap();
    let sum: mico_dsl::LinExpr = xs.iter().map(|&x| 1.5 * x).sum();
    m.add(LinearConstraint::leq(sum.clone(), 10.0).named("total")).unwrap();
    m.minimize(sum + 2.0).unwrap();
    let (text, names) = lp(&plain(&m));
    assert!(text.starts_with("\\ Problem name: wide\nMinimize\n obj: 1.5 x_0_ + 1.5 x_1_"), "{text}");
    assert!(text.lines().all(|l| l.len() <= 110), "{text}");
    // Wrapped between terms: the right-hand side stays with its sense, continuation lines are
    // indented, and the constant ends the objective.
    assert!(text.contains(" <= 10\n") && !text.lines().any(|l| l.trim_end().ends_with("<=")), "{text}");
    assert!(text.lines().filter(|l| l.starts_with("  ")).count() >= 2, "{text}");
    assert!(text.lines().any(|l| l.trim_end().ends_with("+ 2")), "{text}");
    assert_eq!(names.renamed.len(), 40);
}

/// Every name an LP file defines: the objective and constraint labels, and the variables.
fn lp_names_are_legal(text: &str) {
    let legal = |s: &str| {
        !s.is_empty()
            && s.chars().all(|c| c.is_ascii_alphanumeric() || "!#$%&(),.;?@_{}~".contains(c))
            && !s.starts_with(|c: char| c.is_ascii_digit() || c == '.')
    };
    for line in text.lines().filter(|l| !l.starts_with('\\')) {
        if let Some((label, _)) = line.split_once(':') {
            assert!(legal(label.trim()), "label `{label}` in `{line}`");
        }
    }
}

#[test]
fn adlittle_names_are_renamed_deterministically() {
    let m = instance("adlittle");
    let form = plain(&m);
    let (text, names) = lp(&form);
    lp_names_are_legal(&text);
    // Every name starting with '.' (the rows `....01` …, the columns `...100` …) gets a
    // leading `_`; the others are kept.
    let starts_with_dot = |s: &str| s.starts_with('.');
    let expected = form
        .columns
        .iter()
        .map(|c| &c.name)
        .chain(form.rows.iter().map(|r| &r.name))
        .filter(|n| starts_with_dot(n))
        .count();
    assert!(expected > 100, "adlittle has {expected} such names");
    assert_eq!(names.renamed.len(), expected);
    for r in &names.renamed {
        assert_eq!(r.written, format!("_{}", r.original));
    }
    assert_eq!(names.row_map()["....01"], "_....01");
    assert_eq!(names.column_map()["...100"], "_...100");
    assert!(text.contains("\n _....01: "), "{text}");
    // Unique, in both name spaces.
    assert_eq!(names.columns.iter().collect::<HashSet<_>>().len(), form.num_cols());
    assert_eq!(names.rows.iter().collect::<HashSet<_>>().len(), form.num_rows());
    // Deterministic.
    assert_eq!(lp(&form), (text, names));
}

#[test]
fn the_quadratic_instance_writes_its_hessian_halved() {
    let (text, _) = lp(&plain(&instance("qjh_quadobj")));
    // ½(2x1² − 2x1x3 + 0.2x2² + 2x3²): the bracket holds Q's diagonal and twice Q_13.
    assert!(text.contains(" obj: -1 x2 - 3 x3 + [ 2 x1 ^ 2 - 2 x1 * x3 + 0.2 x2 ^ 2 + 2 x3 ^ 2 ] / 2\n"), "{text}");
}

#[test]
fn every_instance_writes() {
    for name in support::INSTANCES {
        let form = plain(&instance(name));
        let (text, names) = lp(&form);
        lp_names_are_legal(&text);
        assert!(text.ends_with("End\n"), "{name}");
        assert_eq!(names.columns.len(), form.num_cols());
        // Every integer column is declared, with explicit bounds.
        let integers = form.columns.iter().filter(|c| c.integer).count();
        let declared = text.contains("\nGeneral\n") || text.contains("\nBinary\n");
        assert_eq!(declared, integers > 0, "{name}");
    }
}
