//! Malformed MPS files: each error names the line, the section and what was expected, and
//! nothing panics.

use mico_dsl::io::{read_mps, MpsError};

const HEAD: &str = "NAME t\nROWS\n N obj\n L c1\n G c2\nCOLUMNS\n"; // lines 1-6

fn err(text: &str) -> MpsError {
    match read_mps(text.as_bytes()) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

/// Asserts the line, the section and a fragment of the message.
fn check(text: &str, line: usize, section: &str, fragment: &str) {
    let e = err(text);
    let shown = e.to_string();
    assert_eq!(e.line(), Some(line), "{shown}");
    assert!(shown.starts_with(&format!("line {line}, {section}")), "{shown}");
    assert!(shown.contains(fragment), "`{shown}` lacks `{fragment}`");
}

#[test]
fn unknown_section() {
    check(&format!("{HEAD}    x obj 1\nFOO\nENDATA\n"), 8, "COLUMNS section", "unknown section `FOO`");
}

#[test]
fn data_before_any_section() {
    check("    x obj 1\nNAME t\nENDATA\n", 1, "before NAME", "expected a section header");
}

#[test]
fn bad_row_type() {
    check("NAME t\nROWS\n N obj\n X c1\nENDATA\n", 4, "ROWS section", "unknown row type `X`");
}

#[test]
fn duplicate_row() {
    check("NAME t\nROWS\n N obj\n L c1\n G c1\nENDATA\n", 5, "ROWS section", "row `c1` is defined twice");
}

#[test]
fn unknown_row_in_columns() {
    check(&format!("{HEAD}    x obj 1 c9 2\nENDATA\n"), 7, "COLUMNS section", "unknown row `c9`");
}

#[test]
fn value_is_not_a_number() {
    check(
        &format!("{HEAD}    x c1 abc\nENDATA\n"),
        7,
        "COLUMNS section",
        "expected a number for the coefficient of column `x` in row `c1`, found `abc`",
    );
}

#[test]
fn nan_and_infinite_coefficients() {
    check(&format!("{HEAD}    x c1 nan\nENDATA\n"), 7, "COLUMNS section", "is NaN");
    check(&format!("{HEAD}    x c1 inf\nENDATA\n"), 7, "COLUMNS section", "expected a finite number");
}

#[test]
fn wrong_number_of_fields() {
    // Four fields cannot be a fixed-format line either: it reads as fixed, where the value
    // field (columns 25-36) is empty.
    let e = err(&format!("{HEAD}    x c1 1 c2\nENDATA\n"));
    assert_eq!(e.line(), Some(7), "{e}");
    check(&format!("{HEAD}    x c1 1\nRHS\n    rhs\nENDATA\n"), 9, "RHS section", "found 1 fields");
}

#[test]
fn duplicate_entry() {
    check(
        &format!("{HEAD}    x c1 1\n    x c1 2\nENDATA\n"),
        8,
        "COLUMNS section",
        "second entry for row `c1` (the first is at line 7)",
    );
}

#[test]
fn non_contiguous_column() {
    check(
        &format!("{HEAD}    x c1 1\n    y c1 1\n    x c2 1\nENDATA\n"),
        9,
        "COLUMNS section",
        "column `x` appears again",
    );
}

#[test]
fn markers_out_of_order() {
    check(
        &format!("{HEAD}    M 'MARKER' 'INTEND'\nENDATA\n"),
        7,
        "COLUMNS section",
        "'INTEND' marker without a preceding 'INTORG'",
    );
    check(
        &format!("{HEAD}    M 'MARKER' 'INTORG'\n    M 'MARKER' 'INTORG'\nENDATA\n"),
        8,
        "COLUMNS section",
        "'INTORG' marker inside an integer section",
    );
    check(&format!("{HEAD}    M 'MARKER' 'INTMID'\nENDATA\n"), 7, "COLUMNS section", "unknown marker `INTMID`");
}

#[test]
fn columns_before_rows() {
    check("NAME t\nCOLUMNS\n    x obj 1\nENDATA\n", 2, "COLUMNS section", "before ROWS");
}

#[test]
fn repeated_section() {
    check("NAME t\nROWS\n N obj\nROWS\nENDATA\n", 4, "ROWS section", "a second `ROWS` section");
}

#[test]
fn rhs_errors() {
    let body = format!("{HEAD}    x c1 1\nRHS\n");
    check(&format!("{body}    rhs c7 1\nENDATA\n"), 9, "RHS section", "unknown row `c7`");
    check(
        &format!("{body}    rhs c1 1\n    rhs c1 2\nENDATA\n"),
        10,
        "RHS section",
        "a second RHS for row `c1` (the first is at line 9)",
    );
    check(&format!("{body}    rhs c1 1\n    other c2 2\nENDATA\n"), 10, "RHS section", "a second RHS vector `other`");
    check(
        &format!("{body}ENDATA\n").replace("RHS\n", "RANGES\n    rng obj 1\n"),
        9,
        "RANGES section",
        "a range on the objective row",
    );
}

#[test]
fn semi_continuous_is_rejected_naming_the_line() {
    let text = format!("{HEAD}    x c1 1\nBOUNDS\n UP bnd x 4\n SC bnd x 3\nENDATA\n");
    let e = err(&text);
    assert!(matches!(e, MpsError::Unsupported { line: 10, .. }), "{e:?}");
    let shown = e.to_string();
    assert!(shown.starts_with("line 10, BOUNDS section"), "{shown}");
    assert!(shown.contains("semi-continuous not supported"), "{shown}");
    assert!(shown.contains("`x`"), "{shown}");
}

#[test]
fn bound_errors() {
    let body = format!("{HEAD}    x c1 1\nBOUNDS\n");
    check(&format!("{body} XX bnd x 4\nENDATA\n"), 9, "BOUNDS section", "unknown bound type `XX`");
    check(&format!("{body} UP x\nENDATA\n"), 9, "BOUNDS section", "needs a value");
    check(
        &format!("{body} UP bnd x four\nENDATA\n"),
        9,
        "BOUNDS section",
        "expected a number for the UP bound of column `x`, found `four`",
    );
    // Crossed bounds: the model rejects them; the error points at the last bound line.
    check(&format!("{body} LO bnd x 5\n UP bnd x 3\nENDATA\n"), 10, "BOUNDS section", "bounds [5, 3] are invalid");
}

#[test]
fn quadratic_errors() {
    let body = format!("{HEAD}    x c1 1\n    y c2 1\n");
    check(&format!("{body}QUADOBJ\n    x z 1\nENDATA\n"), 10, "QUADOBJ section", "unknown column `z`");
    check(
        &format!("{body}QUADOBJ\n    x y 1\n    y x 1\nENDATA\n"),
        11,
        "QUADOBJ section",
        "a second QUADOBJ entry for the pair (y, x) (the first is at line 10",
    );
    check(
        &format!("{body}QMATRIX\n    x y 1\n    x y 1\nENDATA\n"),
        11,
        "QMATRIX section",
        "a second QMATRIX entry (x, y)",
    );
    // Minimising a concave objective: the curvature check names the term; the error points at
    // the section.
    check(&format!("{body}QUADOBJ\n    x x -2\nENDATA\n"), 9, "QUADOBJ section", "objective is not convex");
}

#[test]
fn missing_endata() {
    check(&format!("{HEAD}    x c1 1\n"), 8, "COLUMNS section", "expected ENDATA");
}

#[test]
fn bad_objsense() {
    check("NAME t\nOBJSENSE\n    UP\nENDATA\n", 3, "OBJSENSE section", "expected MAX or MIN");
    check("NAME t\nOBJSENSE SIDEWAYS\nENDATA\n", 2, "OBJSENSE section", "expected MAX or MIN after OBJSENSE");
}

#[test]
fn unsupported_sections() {
    let e = err("NAME t\nROWS\n N obj\nSOS\n S1 SOS s1\nENDATA\n");
    assert!(matches!(e, MpsError::Unsupported { line: 4, .. }), "{e:?}");
    assert!(e.to_string().contains("SOS"), "{e}");
}

#[test]
fn invalid_utf8_is_a_read_error() {
    let mut bytes = b"NAME t\nROWS\n N obj\n L c\xff1\nENDATA\n".to_vec();
    bytes.push(b'\n');
    let e = read_mps(&bytes[..]).unwrap_err();
    assert!(matches!(e, MpsError::Read { line: 4, .. }), "{e:?}");
}

#[test]
fn missing_file() {
    let e = mico_dsl::io::read_mps_file("/nonexistent/dir/none.mps").unwrap_err();
    assert!(matches!(e, MpsError::Open { .. }));
    assert!(e.to_string().contains("none.mps"), "{e}");
    assert_eq!(e.line(), None);
}

#[test]
fn garbage_never_panics() {
    // Truncations and mutations of a valid file: each either reads or fails with a message.
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/small_mip.mps")).unwrap();
    for cut in (0..text.len()).step_by(7) {
        let _ = read_mps(&text.as_bytes()[..cut]);
    }
    let lines: Vec<&str> = text.lines().collect();
    for i in 0..lines.len() {
        for replacement in ["", " X", "    'MARKER'", " UP", "RHS", "    COL01 ROW01", "    COL01 ROW01 1 ROW02"] {
            let mut l = lines.clone();
            l[i] = replacement;
            let _ = read_mps(l.join("\n").as_bytes());
        }
    }
}

#[test]
fn a_bound_on_an_undeclared_column_is_an_error() {
    // A typo in BOUNDS used to create a new, unused column and drop the intended bound.
    let text = "NAME t\nROWS\n N obj\n L c1\nCOLUMNS\n    X obj 1 c1 1\nBOUNDS\n LO BND XX 3.0\nENDATA\n";
    check(text, 8, "BOUNDS section", "unknown column `XX` in a LO bound (expected a column declared in COLUMNS)");
    for line in [" BV BND XX", " FR BND XX", " UP XX 2", " MI XX"] {
        let text = format!("NAME t\nROWS\n N obj\nCOLUMNS\n    X obj 1\nBOUNDS\n{line}\nENDATA\n");
        check(&text, 7, "BOUNDS section", "unknown column `XX`");
    }
}

#[test]
fn an_rhs_line_ending_with_a_name_without_a_value() {
    let body = format!("{HEAD}    C1 c1 1\nRHS\n");
    let text = format!("{body}    RHS c1 10.0 c2\nENDATA\n");
    check(&text, 9, "RHS section", "the line ends with the row name `c2` without a value");
    assert!(!err(&text).to_string().contains("unknown row"), "{}", err(&text));
    check(&format!("{body}    RHS c1\nENDATA\n"), 9, "RHS section", "ends with the row name `c1` without a value");
    let text = format!("{body}ENDATA\n").replace("RHS\n", "RANGES\n    RNG c1 2 c2\n");
    check(&text, 9, "RANGES section", "ends with the row name `c2` without a value");
}

#[test]
fn a_bound_line_with_a_vector_and_a_column_but_no_value() {
    let text = format!("{HEAD}    x c1 1\nBOUNDS\n UP BND x\nENDATA\n");
    check(&text, 9, "BOUNDS section", "bound type `UP` on column `x` has no value");
}

#[test]
fn a_file_without_rows_is_rejected() {
    check("ENDATA\n", 1, "before NAME", "ENDATA without a ROWS section");
    check("NAME X\nENDATA\n", 2, "NAME section", "ENDATA without a ROWS section");
    check("NAME X\nOBJSENSE\n    MAX\nENDATA\n", 4, "OBJSENSE section", "ENDATA without a ROWS section");
}

#[test]
fn a_rows_section_without_an_objective_row_is_rejected() {
    check(
        "NAME t\nROWS\n L c1\nCOLUMNS\n    x c1 1\nENDATA\n",
        2,
        "ROWS section",
        "the ROWS section has no objective row (expected an `N` row",
    );
    check("NAME t\nROWS\nENDATA\n", 2, "ROWS section", "no objective row");
}

#[test]
fn bv_with_a_value_other_than_0_or_1() {
    let body = format!("{HEAD}    x c1 1\nBOUNDS\n");
    check(
        &format!("{body} BV bnd x 5\nENDATA\n"),
        9,
        "BOUNDS section",
        "BV bound of column `x` has the value `5` (expected no value, 0 or 1",
    );
    check(&format!("{body} BV bnd x yes\nENDATA\n"), 9, "BOUNDS section", "expected a number for the BV value");
}

#[test]
fn a_second_bound_on_the_same_side_of_a_column() {
    let body = format!("{HEAD}    x c1 1\nBOUNDS\n");
    check(
        &format!("{body} UP bnd x 4\n UP bnd x 5\nENDATA\n"),
        10,
        "BOUNDS section",
        "column `x` gets a second upper bound: `UP 5` (the first, `UP 4`, is at line 9",
    );
    check(
        &format!("{body} FX bnd x 3\n LO bnd x 1\nENDATA\n"),
        10,
        "BOUNDS section",
        "column `x` gets a second lower bound: `LO 1` (the first, `FX 3`, is at line 9",
    );
    check(&format!("{body} MI bnd x\n FR bnd x\nENDATA\n"), 10, "BOUNDS section", "second lower bound: `FR`");
    check(&format!("{body} BV bnd x\n UI bnd x 3\nENDATA\n"), 10, "BOUNDS section", "second upper bound: `UI 3`");
}

#[test]
fn a_negative_upper_bound_after_an_explicit_zero_lower_bound_is_crossed() {
    // The legacy "UP < 0 makes lb −inf" rule applies only when no lower bound was given.
    let text = format!("{HEAD}    x c1 1\nBOUNDS\n LO bnd x 0\n UP bnd x -3\nENDATA\n");
    check(&text, 10, "BOUNDS section", "bounds [0, -3] are invalid");
}

#[test]
fn a_misaligned_line_in_a_fixed_file_is_the_one_blamed() {
    // Names with spaces make this fixed format; line 7 has its row name one column too far
    // left (column 14 must be blank), so detection falls back to free format, which fails at
    // line 4.
    let text = "\
NAME          SPACED
ROWS
 N  COST
 L  LIM 1
COLUMNS
    X ONE     COST               1.0   LIM 1              1.0
    Y        LIM 1              2.0
RHS
    RHS       LIM 1              4.0
ENDATA
";
    let e = err(text);
    let shown = e.to_string();
    assert_eq!(e.line(), Some(7), "{shown}");
    assert!(shown.starts_with("line 7, COLUMNS section: this line does not fit the fixed MPS layout"), "{shown}");
    assert!(shown.contains("column 14 holds `L`, expected a blank"), "{shown}");
    assert!(shown.contains("line 4 has more fields than free format allows"), "{shown}");
    // Aligned, the same file reads.
    let fixed = text.replace("    Y        LIM 1", "    Y         LIM 1");
    let m = read_mps(fixed.as_bytes()).unwrap();
    assert_eq!(m.vars()[1].name, "Y");
}
