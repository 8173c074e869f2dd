//! Read → lower without passes → write MPS → read gives the same model.

use crate::io_support as support;

use mico_dsl::io::{read_mps, write_mps, IoError};
use mico_dsl::{lower, sum_of_squares, LinExpr, LinearConstraint, LowerOptions, Model, Sense, VarSpec};
use support::{assert_same_model, instance, mps_text, plain, round_trip, INSTANCES};

#[test]
fn every_instance_survives_a_round_trip() {
    for name in INSTANCES {
        let a = instance(name);
        let b = round_trip(&a);
        assert_same_model(&a, &b);
        // And the written text is a fixed point.
        assert_eq!(mps_text(&plain(&a)), mps_text(&plain(&b)), "{name}");
    }
}

#[test]
fn the_standard_form_objective_matches_the_model() {
    // Lowering then writing keeps the objective's value at random points (QP instances too).
    for name in ["qjh_quadobj", "qjh_qmatrix", "small_mip", "afiro"] {
        let a = instance(name);
        let form = plain(&a);
        for p in support::points(&a, 5, 7) {
            let user = form.user_objective(form.objective_value(&p));
            let model = a.objective().expr.eval(&p);
            assert!((user - model).abs() <= 1e-12 * (1.0 + model.abs()), "{name}: {user} vs {model}");
        }
    }
}

/// A model touching every feature the writer handles.
fn showcase(sense: Sense) -> Model {
    let mut m = Model::new("showcase");
    let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
    let y = m.add_var(VarSpec::free().named("y")).unwrap();
    let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    let n = m.add_var(VarSpec::integer(-3.0, 12.0).named("n")).unwrap();
    let k = m.add_var(VarSpec::integer(0.0, f64::INFINITY).named("k")).unwrap();
    let neg = m.add_var(VarSpec::continuous(f64::NEG_INFINITY, -2.5).named("neg")).unwrap();
    let fixed = m.add_var(VarSpec::continuous(1.25, 1.25).named("fixed")).unwrap();
    let lonely = m.add_var(VarSpec::continuous(-1.0, f64::INFINITY).named("lonely")).unwrap();
    let _unused = m.add_var(VarSpec::nonnegative().named("unused")).unwrap();
    m.add(LinearConstraint::leq(x + 2.0 * y - z, 7.0).named("le")).unwrap();
    m.add(LinearConstraint::geq(3.0 * n - k, -4.0).named("ge")).unwrap();
    m.add(LinearConstraint::equals(x + neg + fixed, 0.5).named("eq")).unwrap();
    m.add(LinearConstraint::range(0.1, 0.2 * x + y, 0.3).named("rng")).unwrap();
    m.add(LinearConstraint::range(-1e-9, 3.0 * k, 1e6).named("wide")).unwrap();
    m.add(LinearConstraint::geq(LinExpr::new(), -1.0).named("empty")).unwrap();
    let quad = sum_of_squares([x - 1.0, y + 2.0 * n]) + n * n + 0.5 * (x * y) + 0.0 * lonely;
    let lin = 3.0 * z - k + 0.25 * neg - 7.0;
    match sense {
        Sense::Minimize => m.minimize(quad + lin).unwrap(),
        Sense::Maximize => m.maximize(-quad + lin).unwrap(),
    }
    m
}

#[test]
fn a_model_built_with_the_dsl_survives_a_round_trip() {
    for sense in [Sense::Minimize, Sense::Maximize] {
        let a = showcase(sense);
        let text = mps_text(&plain(&a));
        let b = read_mps(text.as_bytes()).unwrap_or_else(|e| panic!("{e}\n{text}"));
        // The DSL keeps squares; the file has products: compare normalized coefficients and values.
        assert_same_model(&a, &b);
        if sense == Sense::Maximize {
            assert!(text.contains("OBJSENSE\n    MAX\n"), "{text}");
        }
    }
}

#[test]
fn writer_sections_and_conventions() {
    let text = mps_text(&plain(&showcase(Sense::Maximize)));
    let line = |fields: &[&str]| text.lines().any(|l| l.split_whitespace().eq(fields.iter().copied()));
    // The objective constant −7 − 1 (from −(x − 1)²) is the RHS 8 of the objective row.
    assert!(line(&["RHS", "obj", "8"]), "{text}");
    // Integer columns between markers, explicit bounds for each of them.
    assert!(line(&["MARKER0000", "'MARKER'", "'INTORG'"]), "{text}");
    assert!(line(&["BV", "BND", "z"]), "{text}");
    assert!(line(&["LO", "BND", "n", "-3"]) && line(&["UP", "BND", "n", "12"]), "{text}");
    assert!(line(&["LO", "BND", "k", "0"]) && line(&["PL", "BND", "k"]), "{text}");
    // Continuous bounds: only what differs from [0, inf).
    assert!(line(&["UP", "BND", "x", "4"]), "{text}");
    assert!(!text.lines().any(|l| l.contains(" LO ") && l.contains(" x ")), "{text}");
    assert!(line(&["FR", "BND", "y"]) && line(&["MI", "BND", "neg"]) && line(&["UP", "BND", "neg", "-2.5"]), "{text}");
    assert!(line(&["FX", "BND", "fixed", "1.25"]), "{text}");
    assert!(!text.lines().any(|l| l.contains("BND") && l.split_whitespace().any(|t| t == "unused")), "{text}");
    // A column with no entry exists through a zero objective coefficient.
    assert!(line(&["unused", "obj", "0"]), "{text}");
    // Two-sided rows get a RANGES entry; the quadratic part is the upper triangle, un-negated.
    assert!(text.contains("RANGES\n"), "{text}");
    assert!(line(&["x", "x", "-2"]) && line(&["x", "y", "-0.5"]), "{text}");
    assert!(text.ends_with("ENDATA\n"));
}

#[test]
fn the_objective_row_name_avoids_row_names() {
    let mut m = Model::new("clash");
    let x = m.add_var(VarSpec::continuous(0.0, 1.0).named("x")).unwrap();
    m.add(LinearConstraint::leq(x, 1.0).named("obj")).unwrap();
    m.minimize(2.0 * x).unwrap();
    let text = mps_text(&plain(&m));
    assert!(text.contains(" N  obj_1\n"), "{text}");
    assert_same_model(&m, &round_trip(&m));
}

#[test]
fn names_with_whitespace_are_refused_naming_the_item() {
    let mut m = Model::new("spaces");
    let x = m.add_var(VarSpec::continuous(0.0, 1.0).named("my x")).unwrap();
    m.minimize(x).unwrap();
    let form = lower(&m, &LowerOptions::plain()).unwrap().form;
    let mut out = Vec::new();
    let e = write_mps(&form, &mut out).unwrap_err();
    assert!(matches!(&e, IoError::InvalidName { what: "column", name, .. } if name == "my x"), "{e:?}");
    assert!(e.to_string().contains("`my x`"), "{e}");
    assert!(out.is_empty(), "nothing is written before the check");
}

#[test]
fn crossed_bounds_and_nan_are_refused() {
    let mut m = Model::new("crossed");
    let x = m.add_var(VarSpec::continuous(0.0, 1.0).named("x")).unwrap();
    m.add(LinearConstraint::range(2.0, x, 1.0).named("bad")).unwrap();
    let form = plain(&m);
    let e = write_mps(&form, Vec::new()).unwrap_err();
    assert!(matches!(&e, IoError::InvalidBounds { what: "row", name, .. } if name == "bad"), "{e:?}");
    let mut form = plain(&Model::new("nan"));
    form.columns.push(mico_dsl::standard_form::Column {
        name: "c".into(),
        lb: f64::NAN,
        ub: 1.0,
        integer: false,
        origin: mico_dsl::standard_form::ColumnOrigin::Variable(mico_dsl::Var::from_index(0)),
    });
    form.objective.linear.push(0.0);
    assert!(matches!(write_mps(&form, Vec::new()), Err(IoError::InvalidBounds { .. })));
}

#[test]
fn written_files_round_trip_through_a_file() {
    let a = instance("small_mip");
    let dir = std::env::temp_dir().join(format!("mico-io-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("small_mip.mps");
    mico_dsl::io::write_mps_file(&plain(&a), &path).unwrap();
    let b = mico_dsl::io::read_mps_file(&path).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert_same_model(&a, &b);
}

#[test]
fn fixed_and_free_inputs_round_trip_alike() {
    use mico_dsl::io::{read_mps_with, MpsFormat};
    for name in ["afiro", "bell5", "flugpl", "small_mip", "qjh_qmatrix"] {
        let text = std::fs::read_to_string(support::data(name)).unwrap();
        let fixed = read_mps_with(text.as_bytes(), MpsFormat::Fixed).unwrap();
        let free = read_mps_with(text.as_bytes(), MpsFormat::Free).unwrap();
        let (fixed_back, free_back) = (round_trip(&fixed), round_trip(&free));
        assert_same_model(&fixed, &fixed_back);
        assert_same_model(&free, &free_back);
        assert_same_model(&fixed_back, &free_back);
    }
}

#[test]
fn a_fixed_file_with_spaced_names_reads_but_cannot_be_written_as_free_mps() {
    let text = "\
NAME          SPACED
ROWS
 N  COST
 L  LIM 1
COLUMNS
    X ONE     COST               1.0   LIM 1              1.0
RHS
    RHS       LIM 1              4.0
ENDATA
";
    let m = read_mps(text.as_bytes()).unwrap();
    assert_eq!(m.vars()[0].name, "X ONE");
    let e = write_mps(&plain(&m), Vec::new()).unwrap_err();
    assert!(e.to_string().contains("column name `X ONE`"), "{e}");
}

#[test]
fn vector_names_avoid_row_and_column_names() {
    let mut m = Model::new("vectors");
    let x = m.add_var(VarSpec::continuous(0.0, 2.0).named("BND")).unwrap();
    let y = m.add_var(VarSpec::continuous(-1.0, 3.0).named("RNG")).unwrap();
    m.add(LinearConstraint::range(1.0, x + y, 4.0).named("RHS")).unwrap();
    m.minimize(x - y + 3.0).unwrap();
    let text = mps_text(&plain(&m));
    let line = |fields: &[&str]| text.lines().any(|l| l.split_whitespace().eq(fields.iter().copied()));
    assert!(line(&["RHS_1", "RHS", "4"]) && line(&["RHS_1", "obj", "-3"]), "{text}");
    assert!(line(&["RNG_1", "RHS", "3"]), "{text}");
    assert!(line(&["UP", "BND_1", "BND", "2"]) && line(&["LO", "BND_1", "RNG", "-1"]), "{text}");
    assert_same_model(&m, &round_trip(&m));
}

#[test]
fn an_empty_model_and_a_column_without_coefficients_round_trip() {
    // The writer always writes ROWS with the objective row, and gives a column with no
    // coefficients a zero objective entry, so the reader's "no ROWS section" and "column not
    // declared in COLUMNS" errors never hit its output.
    let empty = Model::new("empty");
    let text = mps_text(&plain(&empty));
    assert!(text.contains("ROWS\n N  obj\n"), "{text}");
    assert_same_model(&empty, &round_trip(&empty));

    let mut m = Model::new("lonely");
    let x = m.add_var(VarSpec::continuous(0.0, 2.0).named("x")).unwrap();
    m.add_var(VarSpec::continuous(1.0, 3.0).named("unused")).unwrap();
    m.add_var(VarSpec::integer(-2.0, 4.0).named("n")).unwrap();
    m.minimize(x).unwrap();
    let text = mps_text(&plain(&m));
    assert!(text.contains("    unused    obj       0\n"), "{text}");
    assert_same_model(&m, &round_trip(&m));
}
