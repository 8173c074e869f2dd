//! The MPS reader on the standard instances and on small hand-written files.

use crate::io_support as support;

use mico_dsl::io::{read_mps, read_mps_with, MpsFormat};
use mico_dsl::{Sense, VarKind};
use support::{assert_same_model, data, instance, parse, INSTANCES};

fn kinds(m: &mico_dsl::Model) -> (usize, usize) {
    let binary = m.vars().iter().filter(|v| v.kind == VarKind::Binary).count();
    let integer = m.vars().iter().filter(|v| v.kind == VarKind::Integer).count();
    (binary, integer)
}

#[test]
fn every_instance_reads_with_the_expected_sizes() {
    // (name, rows, columns, binary, general integer), counted independently from the files.
    let expected = [
        ("adlittle", 56, 97, 0, 0),
        ("afiro", 27, 32, 0, 0),
        ("bell5", 91, 104, 30, 28),
        ("egout", 98, 141, 55, 0),
        ("flugpl", 18, 18, 0, 11),
        ("infeasible-mip0", 11, 9, 0, 6),
        ("infeasible-mip1", 38, 22, 11, 0),
        ("lseu", 28, 89, 89, 0),
        ("p0548", 176, 548, 548, 0),
        ("qjh_qmatrix", 1, 3, 0, 0),
        ("qjh_quadobj", 1, 3, 0, 0),
        ("small_mip", 5, 8, 2, 0),
    ];
    assert_eq!(expected.len(), INSTANCES.len());
    for (name, rows, cols, binary, integer) in expected {
        let m = instance(name);
        assert_eq!(m.constraints().len(), rows, "{name}: rows");
        assert_eq!(m.num_vars(), cols, "{name}: columns");
        assert_eq!(kinds(&m), (binary, integer), "{name}: (binary, integer)");
        assert_eq!(m.objective().sense, Sense::Minimize, "{name}");
    }
}

#[test]
fn small_mip_follows_the_documented_problem() {
    let m = instance("small_mip");
    assert_eq!(m.name(), "EXAMPLE");
    let v = |n: &str| m.var(m.var_by_name(n).unwrap()).clone();
    // Integer between markers without bounds: binary.
    for c in ["COL03", "COL04"] {
        assert_eq!((v(c).kind, v(c).lb, v(c).ub), (VarKind::Binary, 0.0, 1.0), "{c}");
    }
    assert_eq!((v("COL01").lb, v("COL01").ub), (2.5, f64::INFINITY));
    assert_eq!((v("COL02").lb, v("COL02").ub), (0.0, 4.1));
    assert_eq!((v("COL05").lb, v("COL05").ub), (0.5, 4.0));
    assert_eq!((v("COL08").lb, v("COL08").ub), (0.0, 4.3));
    let row = |n: &str| m.constraints().iter().find(|c| c.name.as_deref() == Some(n)).unwrap().clone();
    assert_eq!((row("ROW01").lb, row("ROW01").ub), (2.5, f64::INFINITY));
    assert_eq!((row("ROW02").lb, row("ROW02").ub), (f64::NEG_INFINITY, 2.1));
    assert_eq!((row("ROW03").lb, row("ROW03").ub), (4.0, 4.0));
    // G row with range 3.2: [1.8, 1.8 + 3.2]; L row with range 12: [15 − 12, 15].
    assert_eq!((row("ROW04").lb, row("ROW04").ub), (1.8, 1.8 + 3.2));
    assert_eq!((row("ROW05").lb, row("ROW05").ub), (3.0, 15.0));
    // Z = x1 + 2x5 − x8.
    let mut p = vec![0.0; 8];
    p[0] = 1.0;
    p[4] = 2.0;
    p[7] = 3.0;
    assert_eq!(m.objective().expr.eval(&p), 1.0 + 4.0 - 3.0);
}

#[test]
fn an_open_marker_section_is_closed_at_the_end_of_columns() {
    let m = instance("infeasible-mip1");
    let last = m.var(m.var_by_name("C21").unwrap());
    assert_eq!(last.kind, VarKind::Binary);
    assert_eq!(m.var(m.var_by_name("C10").unwrap()).kind, VarKind::Continuous);
}

#[test]
fn integer_columns_with_bounds_keep_them() {
    let m = instance("infeasible-mip0");
    let v = |n: &str| m.var(m.var_by_name(n).unwrap()).clone();
    // `a` is integer with only LO −100: not binary, upper bound stays +inf.
    assert_eq!((v("a").kind, v("a").lb, v("a").ub), (VarKind::Integer, -100.0, f64::INFINITY));
    assert_eq!((v("d").kind, v("d").lb, v("d").ub), (VarKind::Integer, -100.0, 100.0));
    assert_eq!((v("b").kind, v("b").lb, v("b").ub), (VarKind::Continuous, 0.0, 100.0));
    let m = instance("flugpl");
    let v = m.var(m.var_by_name("STM2").unwrap());
    assert_eq!((v.kind, v.lb, v.ub), (VarKind::Integer, 57.0, 75.0));
}

#[test]
fn quadobj_and_qmatrix_mean_the_same_objective() {
    let a = instance("qjh_quadobj");
    let b = instance("qjh_qmatrix");
    assert_eq!(support::normalized(&a.objective().expr), support::normalized(&b.objective().expr));
    // By hand: −x2 − 3x3 + ½(2x1² − 2x1x3 + 0.2x2² + 2x3²) = −x2 − 3x3 + x1² − x1x3 + 0.1x2² + x3².
    for m in [&a, &b] {
        let f = |x: [f64; 3]| m.objective().expr.eval(&x);
        assert!((f([1.0, 2.0, 3.0]) - (-2.0 - 9.0 + 1.0 - 3.0 + 0.4 + 9.0)).abs() < 1e-12);
        // The known optimum −5.25 is attained at (0.5, 5, 1.5).
        assert!((f([0.5, 5.0, 1.5]) - (-5.25)).abs() < 1e-12, "{}", f([0.5, 5.0, 1.5]));
        assert_eq!(f([0.0, 0.0, 0.0]), 0.0);
    }
    // The exact split: x1·x3 once with −1, squares with ½·diag.
    let (_, lin, quad) = support::normalized(&a.objective().expr);
    assert_eq!(lin.get(&1), Some(&-1.0));
    assert_eq!(quad.get(&(0, 0)), Some(&1.0));
    assert_eq!(quad.get(&(0, 2)), Some(&-1.0));
    assert_eq!(quad.get(&(1, 1)), Some(&0.1));
}

#[test]
fn fixed_instances_read_the_same_in_both_field_modes() {
    // These files are column-aligned with names without spaces: both readings must agree.
    for name in ["adlittle", "afiro", "bell5", "egout", "flugpl", "lseu", "p0548", "small_mip", "qjh_quadobj"] {
        let text = std::fs::read_to_string(data(name)).unwrap();
        let free = read_mps_with(text.as_bytes(), MpsFormat::Free).unwrap_or_else(|e| panic!("{name} free: {e}"));
        let fixed = read_mps_with(text.as_bytes(), MpsFormat::Fixed).unwrap_or_else(|e| panic!("{name} fixed: {e}"));
        assert_same_model(&free, &fixed);
    }
}

const SPACED: &str = "\
NAME          SPACED
ROWS
 N  COST
 L  LIM 1
 G  LIM 2
COLUMNS
    X ONE     COST               1.0   LIM 1              1.0
    X ONE     LIM 2              1.0
    Y TWO     COST               2.0   LIM 1              1.0
RHS
    RHS       LIM 1              4.0   LIM 2              1.0
BOUNDS
 UP BND       X ONE              3.0
 MI BND       Y TWO
ENDATA
";

#[test]
fn fixed_format_names_with_spaces_are_detected_and_read() {
    let m = read_mps(SPACED.as_bytes()).unwrap();
    assert_eq!(m.vars()[0].name, "X ONE");
    assert_eq!((m.vars()[0].lb, m.vars()[0].ub), (0.0, 3.0));
    assert_eq!((m.vars()[1].lb, m.vars()[1].ub), (f64::NEG_INFINITY, f64::INFINITY));
    assert_eq!(m.constraints()[0].name.as_deref(), Some("LIM 1"));
    assert_eq!(m.constraints()[0].ub, 4.0);
    assert_eq!(m.constraints()[1].lb, 1.0);
    assert_eq!(m.objective().expr.eval(&[1.0, 1.0]), 3.0);
    // Forcing free format splits the names and fails with a message naming the line.
    let e = read_mps_with(SPACED.as_bytes(), MpsFormat::Free).unwrap_err();
    assert_eq!(e.line(), Some(4), "{e}");
}

#[test]
fn objsense_in_both_forms() {
    let body = "ROWS\n N obj\n L c\nCOLUMNS\n    x obj 1 c 1\nRHS\n    rhs c 4\nENDATA\n";
    for head in [
        "NAME t\nOBJSENSE\n    MAX\n",
        "NAME t\nOBJSENSE MAX\n",
        "NAME t\nOBJSENSE\nMAXIMIZE\n",
        "OBJSENSE\n  MAX\nNAME t\n",
    ] {
        let m = parse(&format!("{head}{body}"));
        assert_eq!(m.objective().sense, Sense::Maximize, "{head}");
    }
    let m = parse(&format!("NAME t\nOBJSENSE\n    MIN\n{body}"));
    assert_eq!(m.objective().sense, Sense::Minimize);
}

#[test]
fn ranges_follow_the_sign_rules() {
    let m = parse(
        "NAME r\nROWS\n N obj\n E e1\n E e2\n E e3\n L l\n G g\nCOLUMNS\n    x e1 1 e2 1\n    x e3 1 l 1\n    x g 1\n\
         RHS\n    rhs e1 10 e2 10\n    rhs e3 10 l 10\n    rhs g 10\nRANGES\n    rng e1 4 e2 -4\n    rng e3 0 l -4\n    rng g -4\nENDATA\n",
    );
    let b: Vec<(f64, f64)> = m.constraints().iter().map(|c| (c.lb, c.ub)).collect();
    assert_eq!(b, vec![(10.0, 14.0), (6.0, 10.0), (10.0, 10.0), (6.0, 10.0), (10.0, 14.0)]);
}

#[test]
fn every_bound_type() {
    let m = parse(
        "NAME b\nROWS\n N obj\n L c\nCOLUMNS\n    up c 1\n    lo c 1\n    fx c 1\n    fr c 1\n    mi c 1\n    pl c 1\n    bv c 1\n\
         \x20   li c 1\n    ui c 1\n    neg c 1\n    negb c 1\n    inf c 1\nRHS\n    rhs c 1\nBOUNDS\n UP bnd up 4\n LO bnd lo -2\n FX bnd fx 3.5\n\
         \x20FR bnd fr\n MI bnd mi\n PL bnd pl\n BV bnd bv\n LI bnd li 2\n UI bnd ui 7\n UP bnd neg -3\n LO bnd negb -5\n UP bnd negb -3\n\
         \x20UP bnd inf 1e30\n LO bnd inf -1e31\nENDATA\n",
    );
    let got: Vec<(&str, VarKind, f64, f64)> = m.vars().iter().map(|v| (v.name.as_str(), v.kind, v.lb, v.ub)).collect();
    let inf = f64::INFINITY;
    assert_eq!(
        got,
        vec![
            ("up", VarKind::Continuous, 0.0, 4.0),
            ("lo", VarKind::Continuous, -2.0, inf),
            ("fx", VarKind::Continuous, 3.5, 3.5),
            ("fr", VarKind::Continuous, -inf, inf),
            ("mi", VarKind::Continuous, -inf, inf),
            ("pl", VarKind::Continuous, 0.0, inf),
            ("bv", VarKind::Binary, 0.0, 1.0),
            ("li", VarKind::Integer, 2.0, inf),
            ("ui", VarKind::Integer, 0.0, 7.0),
            // UP < 0 on a column with lower bound 0: the lower bound becomes −inf.
            ("neg", VarKind::Continuous, -inf, -3.0),
            // ... but not when a lower bound was set.
            ("negb", VarKind::Continuous, -5.0, -3.0),
            // |value| >= 1e30 is infinite.
            ("inf", VarKind::Continuous, -inf, inf),
        ]
    );
}

#[test]
fn objective_constant_is_minus_the_rhs_of_the_objective_row() {
    let m = parse("NAME k\nROWS\n N obj\nCOLUMNS\n    x obj 2\nRHS\n    rhs obj 7.5\nENDATA\n");
    assert_eq!(m.objective().expr.eval(&[1.0]), 2.0 - 7.5);
}

#[test]
fn extra_n_rows_and_their_entries_are_ignored() {
    let m = parse(
        "NAME n\nROWS\n N obj\n N other\n L c\nCOLUMNS\n    x obj 1 other 5\n    x c 1\nRHS\n    rhs other 3 c 2\nRANGES\n    rng other 1\nENDATA\n",
    );
    assert_eq!(m.constraints().len(), 1);
    assert_eq!(m.objective().expr.eval(&[2.0]), 2.0);
}

#[test]
fn a_marker_section_still_open_when_columns_ends_is_closed() {
    // `infeasible-mip1.mps` (copied unchanged from HiGHS) has an 'INTORG' without 'INTEND':
    // the columns after the marker are integer, the section ends with COLUMNS.
    let m = parse("NAME m\nROWS\n N obj\n L c\nCOLUMNS\n    x c 1\n    M 'MARKER' 'INTORG'\n    y c 1\nRHS\n    rhs c 1\nENDATA\n");
    assert_eq!(kinds(&m), (1, 0));
    assert_eq!(m.vars()[0].kind, VarKind::Continuous);
    assert_eq!(instance("infeasible-mip1").vars().iter().filter(|v| v.kind == VarKind::Binary).count(), 11);
}

#[test]
fn bv_accepts_no_value_or_0_or_1_and_pl_lifts_the_binary_default() {
    let m = parse(
        "NAME b\nROWS\n N obj\nCOLUMNS\n    a obj 1\n    b obj 1\n    c obj 1\n    M 'MARKER' 'INTORG'\n    n obj 1\n    M 'MARKER' 'INTEND'\nBOUNDS\n BV bnd a\n BV bnd b 1\n BV bnd c 0\n PL bnd n\nENDATA\n",
    );
    let got: Vec<(VarKind, f64, f64)> = m.vars().iter().map(|v| (v.kind, v.lb, v.ub)).collect();
    let b = (VarKind::Binary, 0.0, 1.0);
    assert_eq!(got, vec![b, b, b, (VarKind::Integer, 0.0, f64::INFINITY)]);
}

#[test]
fn bounds_on_different_sides_combine() {
    let m = parse(
        "NAME s\nROWS\n N obj\nCOLUMNS\n    x obj 1\n    y obj 1\n    z obj 1\nBOUNDS\n UP bnd x 4\n LO bnd x 1\n MI bnd y\n UP bnd y -2\n UP bnd z -3\n LO bnd z -7\nENDATA\n",
    );
    let got: Vec<(f64, f64)> = m.vars().iter().map(|v| (v.lb, v.ub)).collect();
    // z: the negative UP first makes lb −inf (legacy rule), the explicit LO then sets it.
    assert_eq!(got, vec![(1.0, 4.0), (f64::NEG_INFINITY, -2.0), (-7.0, -3.0)]);
}

#[test]
fn zero_entries_create_columns_and_comments_and_blank_lines_are_skipped() {
    let m = parse("* a comment\nNAME z\n\nROWS\n N obj\n L c\n* inside\nCOLUMNS\n    x obj 0\n    y c 0\n\nENDATA\ntrailing junk is ignored\n");
    assert_eq!(m.num_vars(), 2);
    assert!(m.constraints()[0].expr.terms.is_empty());
    assert!(m.objective().expr.linear.terms.is_empty());
}

#[test]
fn crlf_line_endings_are_accepted() {
    let m = parse("NAME w\r\nROWS\r\n N obj\r\n L c\r\nCOLUMNS\r\n    x obj 1 c 1\r\nRHS\r\n    rhs c 3\r\nENDATA\r\n");
    assert_eq!(m.constraints()[0].ub, 3.0);
}
