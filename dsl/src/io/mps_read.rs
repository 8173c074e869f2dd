//! The MPS reader: free or fixed MPS text → [`Model`].

use super::MpsError;
use crate::constraint::LinearConstraint;
use crate::error::ModelError;
use crate::expr::{LinExpr, QuadExpr};
use crate::model::{Model, Sense};
use crate::var::{Var, VarSpec};
use std::collections::{BTreeMap, HashMap};
use std::io::BufRead;
use std::path::Path;

/// How the fields of an MPS data line are found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MpsFormat {
    /// Fixed format if the file needs it (see [`read_mps`]), free format otherwise.
    #[default]
    Auto,
    /// Fields are separated by whitespace; names cannot contain spaces.
    Free,
    /// Fields sit in the fixed columns 2–3, 5–12, 15–22, 25–36, 40–47 and 50–61, so names
    /// (at most 8 characters) may contain spaces. Numbers may run on to column 39 (field 4)
    /// and to the end of the line (field 6). Tabs are not expanded. (The model name is the first
    /// word after `NAME` in both formats.)
    Fixed,
}

/// Reads an MPS model (free or fixed format, detected) from `r`.
///
/// # Supported
/// - `NAME` (the first word after it; empty if none), `OBJSENSE` both as a section (`MAX` /
///   `MAXIMIZE` / `MIN` / `MINIMIZE` on the next line, indented or not) and on one line
///   (`OBJSENSE MAX`); `ENDATA` (required; anything after it is ignored, as in CPLEX and
///   HiGHS).
/// - `ROWS` (required, even for a model without constraints): `N`, `L`, `G`, `E`. The first
///   `N` row is the objective and must exist (a feasibility problem has an `N` row with no
///   entries, which is what [`write_mps`](super::write_mps) writes); further `N` rows are
///   ignored together with their entries in every section. A file with no ROWS section, or
///   a ROWS section with no `N` row, is an error, not an empty model.
/// - `COLUMNS` with `'MARKER' 'INTORG'` / `'INTEND'` lines; a marker section still open when
///   COLUMNS ends is closed there (the columns after `'INTORG'` are integer; HiGHS reads it
///   so, and `infeasible-mip1.mps` from its test set relies on it). A column's entries must be
///   contiguous; zero coefficients are dropped (but still create the column).
/// - `RHS` (an RHS `r` on the objective row is the objective constant `−r`) and `RANGES` with
///   the standard rules: `L` → `[rhs − |R|, rhs]`, `G` → `[rhs, rhs + |R|]`, `E` →
///   `[rhs, rhs + R]` for `R > 0` and `[rhs + R, rhs]` for `R < 0`. The vector name (field 1)
///   may be omitted; only one RHS and one RANGES vector are supported.
/// - `BOUNDS` of types `UP`, `LO`, `FX`, `FR`, `MI`, `PL`, `BV`, `LI`, `UI`. `BV`, `LI` and
///   `UI` make the column integer. `SC` and `SI` are rejected ("semi-continuous not
///   supported"). One bound vector only. Each side of a column is set by at most one line:
///   `UP`, `UI`, `PL` set the upper side, `LO`, `LI`, `MI` the lower one, `FX`, `FR`, `BV`
///   both, and a second line for a side already set is an error naming both lines (rather
///   than "the last one wins"). A column must be declared in COLUMNS: a BOUNDS line naming
///   any other column is an error (it is almost always a typo, and creating the column would
///   silently drop the intended bound; [`write_mps`](super::write_mps) gives every column a
///   COLUMNS entry, a zero objective coefficient if it has no other). `BV` takes no value;
///   a value of `0` or `1` is accepted and ignored (some writers emit one), any other value
///   is an error.
/// - `QUADOBJ` (each pair once, either triangle; an off-diagonal entry `q` stands for both
///   `Q_ij` and `Q_ji`) and `QMATRIX` (the full matrix, both triangles); both mean `½xᵀQx`.
///   So a QUADOBJ entry `(i, j, q)` adds `q·xᵢxⱼ` for `i ≠ j` and `½q·xᵢ²` for `i = j`,
///   and every QMATRIX entry adds `½q·xᵢxⱼ` (an unsymmetric QMATRIX thus means its
///   symmetric part).
///
/// # Conventions where the format is loose
/// - Default bounds are `[0, +inf)`. An integer column (between markers) that no BOUNDS line
///   mentions is binary, `[0, 1]` (the classic convention; `small_mip` relies on it).
/// - An `UP` (or `UI`) bound below zero on a column with no explicit lower bound (no earlier
///   `LO`, `LI`, `MI`, `FX`, `FR` or `BV` line) sets the lower bound to `-inf`; a later lower
///   bound line then replaces that `-inf`. This is the documented legacy MPS rule of CPLEX and
///   of HiGHS's fixed-format reader (`HMPSIO.cpp`); HiGHS's free-format reader keeps the lower
///   bound 0 instead. After an explicit `LO 0`, `UP -3` gives the crossed bounds `[0, -3]`,
///   an error.
/// - An integer column whose bounds end up exactly `[0, 1]` becomes a
///   [`VarKind::Binary`](crate::VarKind) variable; other integer columns are
///   [`VarKind::Integer`](crate::VarKind).
/// - Values of magnitude `>= 1e30` in RHS, RANGES and BOUNDS mean infinity; `inf`,
///   `infinity` (any case, signed) are accepted too. Coefficients must be finite. NaN is
///   rejected everywhere.
/// - Lines starting with `*` in column 1, and blank lines, are comments. Section headers
///   start in column 1; data lines start with a blank.
///
/// # Format detection
/// With [`MpsFormat::Auto`], the file is read as fixed format when a data line of ROWS,
/// COLUMNS, RHS, RANGES or BOUNDS has a number of whitespace-separated fields that only a
/// name with a space can explain (e.g. three fields in ROWS) and every data line of those
/// sections fits the fixed layout (blank separator columns, the needed fields present);
/// otherwise fields are split at whitespace, which reads free files and fixed files whose names
/// have no spaces alike (all of the usual test instances). When exactly one data line keeps a
/// file with spaced names from being read as fixed, and reading it as free format then fails
/// at a spaced name, the error points at that misaligned line and says which column is wrong
/// (the free-format error is quoted in the message). Use [`read_mps_with`] to force one
/// format.
///
/// # Errors
/// [`MpsError`] naming the line, the section and what was expected; never a panic.
///
/// # Example
/// ```
/// use mico_dsl::io::read_mps;
/// use mico_dsl::VarKind;
/// let text = "\
/// NAME          TINY
/// ROWS
///  N  COST
///  L  LIM1
/// COLUMNS
///     X         COST         1.0   LIM1         1.0
///     M         'MARKER'     'INTORG'
///     Z         COST        -2.0   LIM1         1.0
///     M         'MARKER'     'INTEND'
/// RHS
///     RHS       LIM1         1.5   COST        -4.0
/// QUADOBJ
///     X         X            2.0
/// ENDATA
/// ";
/// let m = read_mps(text.as_bytes()).unwrap();
/// assert_eq!(m.name(), "TINY");
/// assert_eq!(m.vars()[1].kind, VarKind::Binary); // integer, no bounds: binary
/// assert_eq!(m.constraints()[0].ub, 1.5);
/// // x + x² − 2z + 4 (the QUADOBJ entry 2.0 means ½·2·x²; RHS −4 on COST means +4)
/// assert_eq!(m.objective().expr.eval(&[3.0, 1.0]), 3.0 + 9.0 - 2.0 + 4.0);
/// ```
pub fn read_mps(r: impl BufRead) -> Result<Model, MpsError> {
    read_mps_with(r, MpsFormat::Auto)
}

/// [`read_mps`] with a chosen field format.
pub fn read_mps_with(r: impl BufRead, format: MpsFormat) -> Result<Model, MpsError> {
    let mut lines = Vec::new();
    for (i, line) in r.lines().enumerate() {
        let mut line = line.map_err(|source| MpsError::Read { line: i + 1, source })?;
        if line.ends_with('\r') {
            line.pop();
        }
        lines.push(line);
    }
    match format {
        MpsFormat::Free => Parser::new(false).run(&lines),
        MpsFormat::Fixed => Parser::new(true).run(&lines),
        MpsFormat::Auto => {
            let detection = detect(&lines);
            if detection.fixed() {
                Parser::new(true).run(&lines)
            } else {
                Parser::new(false).run(&lines).map_err(|e| detection.blame(e))
            }
        }
    }
}

/// [`read_mps`] from a file.
pub fn read_mps_file(path: impl AsRef<Path>) -> Result<Model, MpsError> {
    let path = path.as_ref();
    let file = std::fs::File::open(path).map_err(|source| MpsError::Open { path: path.to_path_buf(), source })?;
    read_mps(std::io::BufReader::new(file))
}

// ---- sections -------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Section {
    Start,
    Name,
    ObjSense,
    Rows,
    Columns,
    Rhs,
    Ranges,
    Bounds,
    QuadObj,
    QMatrix,
}

impl Section {
    fn label(self) -> String {
        match self {
            Section::Start => "before NAME".into(),
            Section::Name => "NAME section".into(),
            Section::ObjSense => "OBJSENSE section".into(),
            Section::Rows => "ROWS section".into(),
            Section::Columns => "COLUMNS section".into(),
            Section::Rhs => "RHS section".into(),
            Section::Ranges => "RANGES section".into(),
            Section::Bounds => "BOUNDS section".into(),
            Section::QuadObj => "QUADOBJ section".into(),
            Section::QMatrix => "QMATRIX section".into(),
        }
    }
}

fn is_comment(line: &str) -> bool {
    line.starts_with('*') || line.trim().is_empty()
}

fn is_header(line: &str) -> bool {
    !line.starts_with(|c: char| c.is_whitespace())
}

fn is_marker(tokens: &[&str]) -> bool {
    tokens.len() >= 3 && tokens[1].trim_matches('\'') == "MARKER"
}

/// What format detection saw: the first data line that only names with spaces explain, and
/// the data lines that do not fit the fixed layout.
#[derive(Debug, Default)]
struct Detection {
    /// 1-based line number of the first data line with a field count free format rejects.
    odd: Option<usize>,
    /// The first data line that does not fit the fixed layout: line, section word, reason.
    misfit: Option<(usize, String, String)>,
    /// How many data lines do not fit the fixed layout.
    misfits: usize,
}

impl Detection {
    fn fixed(&self) -> bool {
        self.odd.is_some() && self.misfits == 0
    }

    /// When free-format reading failed at the line that only fixed format explains, and a
    /// single other line kept the file from being read as fixed, that line is the one to fix:
    /// the error names it, and keeps the free-format error as context.
    fn blame(&self, free_error: MpsError) -> MpsError {
        match (&self.misfit, self.odd) {
            (Some((line, section, reason)), Some(odd))
                if self.misfits == 1 && *line != odd && free_error.line() == Some(odd) =>
            {
                MpsError::Syntax {
                    line: *line,
                    section: format!("{section} section"),
                    message: format!(
                        "this line does not fit the fixed MPS layout ({reason}); line {odd} has more fields than free \
                         format allows (a name with a space, which only fixed format allows), so the file reads as \
                         fixed format except for this line, and reading it as free format fails: {free_error}"
                    ),
                }
            }
            _ => free_error,
        }
    }
}

/// Scans the data lines of ROWS, COLUMNS, RHS, RANGES and BOUNDS: the file needs fixed format
/// when some line can only be explained by names with spaces *and* every line fits the fixed
/// layout; a free file with a malformed line stays free, so that its error points at that line.
fn detect(lines: &[String]) -> Detection {
    let mut section = "";
    let mut d = Detection::default();
    for (i, line) in lines.iter().enumerate() {
        if is_comment(line) {
            continue;
        }
        let tokens: Vec<&str> = line.split_whitespace().collect();
        if is_header(line) {
            section = tokens[0];
            if section == "ENDATA" {
                break;
            }
            continue;
        }
        let n = tokens.len();
        let odd = match section {
            "ROWS" => n != 2,
            "COLUMNS" => !is_marker(&tokens) && n != 3 && n != 5,
            "RHS" | "RANGES" => !(2..=5).contains(&n),
            "BOUNDS" => n > 4,
            _ => false,
        };
        if odd && d.odd.is_none() {
            d.odd = Some(i + 1);
        }
        if matches!(section, "ROWS" | "COLUMNS" | "RHS" | "RANGES" | "BOUNDS") && !is_marker(&tokens) {
            if let Err(reason) = fits_fixed(line, section) {
                d.misfits += 1;
                if d.misfit.is_none() {
                    d.misfit = Some((i + 1, section.to_string(), reason));
                }
                if d.misfits >= 2 {
                    // neither `fixed()` nor `blame()` can change any more (a free file misfits
                    // on almost every line: stop scanning it)
                    break;
                }
            }
        }
    }
    d
}

#[cfg(test)]
fn needs_fixed(lines: &[String]) -> bool {
    detect(lines).fixed()
}

/// `Ok` when `line` is a well-formed fixed-format data line of `section`: blanks between the
/// fields, and the fields the section needs present; otherwise what is wrong.
fn fits_fixed(line: &str, section: &str) -> Result<(), String> {
    let chars: Vec<char> = line.chars().collect();
    for col in [1, 4, 13, 14, 23, 24, 48, 49] {
        if let Some(c) = chars.get(col - 1).filter(|c| **c != ' ') {
            return Err(format!(
                "column {col} holds `{c}`, expected a blank (fixed format leaves columns 1, 4, 13-14, 23-24 and 48-49 blank)"
            ));
        }
    }
    let f = fixed_fields(line);
    let e = |i: usize| f[i].is_empty();
    let pairs_ok = !e(2) && !e(3) && e(4) == e(5);
    let (ok, expected) = match section {
        "ROWS" => (!e(0) && !e(1) && (2..6).all(e), "a row type in columns 2-3, a row name in columns 5-12, nothing after"),
        "COLUMNS" => (
            e(0) && !e(1) && pairs_ok,
            "a column name in columns 5-12, a row name in 15-22 and a value in 25-36, optionally a row name in 40-47 and a value in 50-61",
        ),
        "RHS" | "RANGES" => (
            e(0) && pairs_ok,
            "an optional vector name in columns 5-12, a row name in 15-22 and a value in 25-36, optionally a row name in 40-47 and a value in 50-61",
        ),
        "BOUNDS" => (
            !e(0) && !e(2) && e(4) && e(5),
            "a bound type in columns 2-3, a column name in 15-22, an optional value in 25-36, nothing after",
        ),
        _ => (true, ""),
    };
    if ok {
        Ok(())
    } else {
        Err(format!("expected {expected}"))
    }
}

/// Splits a data line into fields: at whitespace, or at the fixed columns (1-based inclusive
/// ranges, trimmed, empty when the line is shorter).
fn fixed_fields(line: &str) -> [String; 6] {
    let chars: Vec<char> = line.chars().collect();
    let field = |a: usize, b: usize| -> String {
        if chars.len() < a {
            return String::new();
        }
        chars[a - 1..b.min(chars.len())].iter().collect::<String>().trim().to_string()
    };
    [field(2, 3), field(5, 12), field(15, 22), field(25, 39), field(40, 47), field(50, usize::MAX)]
}

// ---- the parser -----------------------------------------------------------------------------

/// Where a row name points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum RowRef {
    Objective,
    /// An extra N row: ignored.
    Free,
    Row(usize),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RowType {
    L,
    G,
    E,
}

struct RowData {
    name: String,
    kind: RowType,
    line: usize,
    rhs: f64,
    rhs_line: Option<usize>,
    range: Option<(f64, usize)>,
    terms: Vec<(Var, f64)>,
}

struct ColData {
    name: String,
    line: usize,
    integer: bool,
    /// Integer from markers and not (yet) mentioned in BOUNDS: binary by default.
    default_binary: bool,
    lb: f64,
    ub: f64,
    /// The BOUNDS line that set the lower side, and how (`"LO 3"`), to reject a second one.
    lower_set: Option<(usize, String)>,
    /// Likewise for the upper side.
    upper_set: Option<(usize, String)>,
    cost: Option<f64>,
}

impl ColData {
    /// The last BOUNDS line that set either side of the column.
    fn last_bound_line(&self) -> Option<usize> {
        [&self.lower_set, &self.upper_set].into_iter().flatten().map(|(line, _)| *line).max()
    }
}

struct Parser {
    fixed: bool,
    section: Section,
    line: usize,
    seen: Vec<Section>,
    name: String,
    sense: Sense,
    rows: Vec<RowData>,
    row_index: HashMap<String, RowRef>,
    objective_name: Option<String>,
    objective_constant: Option<(f64, usize)>,
    cols: Vec<ColData>,
    col_index: HashMap<String, usize>,
    in_markers: bool,
    /// Entries of the current column, to detect duplicates: row → line.
    current_entries: HashMap<RowRef, usize>,
    rhs_vector: Option<String>,
    range_vector: Option<String>,
    bound_vector: Option<String>,
    /// Coefficient of xᵢxⱼ (i ≤ j) in the objective, and the line of the entry that set it.
    quad: BTreeMap<(usize, usize), (f64, usize)>,
    /// QMATRIX entries as given (ordered pairs), to reject duplicates.
    qmatrix_seen: HashMap<(usize, usize), usize>,
    quad_line: usize,
    /// The line of the ROWS header.
    rows_line: usize,
    ended: bool,
}

type Res<T> = Result<T, MpsError>;

/// The leading name field (if any) and the `(name, value)` pairs of a data line.
type Pairs = (Option<String>, Vec<(String, String)>);

impl Parser {
    fn new(fixed: bool) -> Parser {
        Parser {
            fixed,
            section: Section::Start,
            line: 0,
            seen: Vec::new(),
            name: String::new(),
            sense: Sense::Minimize,
            rows: Vec::new(),
            row_index: HashMap::new(),
            objective_name: None,
            objective_constant: None,
            cols: Vec::new(),
            col_index: HashMap::new(),
            in_markers: false,
            current_entries: HashMap::new(),
            rhs_vector: None,
            range_vector: None,
            bound_vector: None,
            quad: BTreeMap::new(),
            qmatrix_seen: HashMap::new(),
            quad_line: 0,
            rows_line: 0,
            ended: false,
        }
    }

    fn syntax<T>(&self, message: impl Into<String>) -> Res<T> {
        Err(MpsError::Syntax { line: self.line, section: self.section.label(), message: message.into() })
    }

    fn unsupported<T>(&self, what: impl Into<String>) -> Res<T> {
        Err(MpsError::Unsupported { line: self.line, section: self.section.label(), what: what.into() })
    }

    fn number(&self, token: &str, what: &str) -> Res<f64> {
        match token.parse::<f64>() {
            Ok(v) if v.is_nan() => self.syntax(format!("{what} is NaN (expected a number)")),
            Ok(v) => Ok(v),
            Err(_) => self.syntax(format!("expected a number for {what}, found `{token}`")),
        }
    }

    /// A coefficient: finite.
    fn coefficient(&self, token: &str, what: &str) -> Res<f64> {
        let v = self.number(token, what)?;
        if v.is_finite() {
            Ok(v)
        } else {
            self.syntax(format!("{what} is {v} (expected a finite number)"))
        }
    }

    /// A bound-like value: `|v| >= 1e30` is infinite.
    fn bound_value(&self, token: &str, what: &str) -> Res<f64> {
        let v = self.number(token, what)?;
        Ok(if v >= 1e30 {
            f64::INFINITY
        } else if v <= -1e30 {
            f64::NEG_INFINITY
        } else {
            v
        })
    }

    fn run(mut self, lines: &[String]) -> Res<Model> {
        for (i, line) in lines.iter().enumerate() {
            self.line = i + 1;
            if is_comment(line) {
                continue;
            }
            if is_header(line) {
                self.header(line)?;
                if self.ended {
                    break;
                }
            } else {
                self.data(line)?;
            }
        }
        if !self.ended {
            self.line = lines.len() + 1;
            return self.syntax("unexpected end of file: expected ENDATA");
        }
        self.build()
    }

    fn header(&mut self, line: &str) -> Res<()> {
        let tokens: Vec<&str> = line.split_whitespace().collect();
        let word = tokens[0];
        // `OBJSENSE` followed by the sense in column 1 on the next line.
        if self.section == Section::ObjSense {
            if let Some(s) = parse_sense(word) {
                self.sense = s;
                return Ok(());
            }
        }
        let next = match word {
            "NAME" => Section::Name,
            "OBJSENSE" => Section::ObjSense,
            "ROWS" => Section::Rows,
            "COLUMNS" => Section::Columns,
            "RHS" => Section::Rhs,
            "RANGES" => Section::Ranges,
            "BOUNDS" => Section::Bounds,
            "QUADOBJ" => Section::QuadObj,
            "QMATRIX" => Section::QMatrix,
            "ENDATA" => {
                self.end_section()?;
                if !self.seen.contains(&Section::Rows) {
                    return self.syntax(
                        "ENDATA without a ROWS section (expected ROWS with at least the objective row `N` before ENDATA)",
                    );
                }
                self.ended = true;
                return Ok(());
            }
            "SOS" | "SETS" => return self.unsupported(format!("section `{word}` (SOS constraints)")),
            "QSECTION" | "QCMATRIX" => return self.unsupported(format!("section `{word}` (quadratic constraints)")),
            "CSECTION" => return self.unsupported("section `CSECTION` (cones)"),
            "INDICATORS" | "GENCONS" | "PWLOBJ" | "PWLNAM" | "PWLCON" | "DELAYEDROWS" | "MODELCUTS" | "USERCUTS"
            | "LAZYCONS" | "OBJSENSE:" | "OBJNAME" | "BRANCH" => {
                return self.unsupported(format!("section `{word}`"));
            }
            _ => {
                return self.syntax(format!(
                    "unknown section `{word}` (expected NAME, OBJSENSE, ROWS, COLUMNS, RHS, RANGES, BOUNDS, QUADOBJ, QMATRIX or ENDATA; data lines must start with a blank)"
                ))
            }
        };
        self.end_section()?;
        if self.seen.contains(&next) {
            self.section = next;
            return self.syntax(format!("a second `{word}` section (each section may appear once)"));
        }
        self.section = next;
        let needs_rows = matches!(
            next,
            Section::Columns | Section::Rhs | Section::Ranges | Section::Bounds | Section::QuadObj | Section::QMatrix
        );
        if needs_rows && !self.seen.contains(&Section::Rows) {
            return self.syntax(format!("`{word}` before ROWS (expected ROWS first)"));
        }
        if next == Section::Columns && self.seen.contains(&Section::Bounds) {
            return self.syntax("COLUMNS after BOUNDS (expected COLUMNS first)");
        }
        self.seen.push(next);
        match next {
            Section::Rows => self.rows_line = self.line,
            Section::Name => {
                // The first word in both formats (fixed-format files often put notes after it).
                self.name = tokens.get(1).map(|s| s.to_string()).unwrap_or_default();
            }
            Section::ObjSense => {
                if let Some(&s) = tokens.get(1) {
                    match parse_sense(s) {
                        Some(s) => self.sense = s,
                        None => return self.syntax(format!("expected MAX or MIN after OBJSENSE, found `{s}`")),
                    }
                }
            }
            Section::QuadObj | Section::QMatrix => {
                if !self.quad.is_empty() {
                    return self.syntax("both QUADOBJ and QMATRIX (expected one of them)");
                }
                self.quad_line = self.line;
            }
            _ => {}
        }
        Ok(())
    }

    /// Closes the current section (ROWS: check that it has the objective row; COLUMNS: flush
    /// the last column, close open markers).
    fn end_section(&mut self) -> Res<()> {
        match self.section {
            Section::Rows if self.objective_name.is_none() => {
                self.line = self.rows_line;
                self.syntax(
                    "the ROWS section has no objective row (expected an `N` row; the first `N` row is the objective)",
                )
            }
            Section::Columns => {
                self.in_markers = false;
                self.current_entries.clear();
                Ok(())
            }
            _ => Ok(()),
        }
    }

    fn data(&mut self, line: &str) -> Res<()> {
        let tokens: Vec<&str> = line.split_whitespace().collect();
        match self.section {
            Section::Start => self.syntax("data line before NAME or ROWS (expected a section header in column 1)"),
            Section::Name => self.syntax("data line after NAME (expected a section header such as ROWS)"),
            Section::ObjSense => match parse_sense(tokens[0]) {
                Some(s) if tokens.len() == 1 => {
                    self.sense = s;
                    Ok(())
                }
                _ => self.syntax(format!("expected MAX or MIN, found `{}`", line.trim())),
            },
            Section::Rows => self.rows_line(line, &tokens),
            Section::Columns => self.columns_line(line, &tokens),
            Section::Rhs | Section::Ranges => self.rhs_line(line, &tokens),
            Section::Bounds => self.bounds_line(line, &tokens),
            Section::QuadObj | Section::QMatrix => self.quad_line(line, &tokens),
        }
    }

    fn rows_line(&mut self, line: &str, tokens: &[&str]) -> Res<()> {
        let (kind, name) = if self.fixed {
            let f = fixed_fields(line);
            (f[0].clone(), f[1].clone())
        } else {
            if tokens.len() != 2 {
                return self.syntax(format!(
                    "expected a row type (N, L, G or E) and a row name, found {} fields",
                    tokens.len()
                ));
            }
            (tokens[0].to_string(), tokens[1].to_string())
        };
        if name.is_empty() {
            return self.syntax("expected a row name after the row type");
        }
        if self.row_index.contains_key(&name) {
            return self.syntax(format!("row `{name}` is defined twice"));
        }
        let kind = match kind.to_ascii_uppercase().as_str() {
            "N" => {
                if self.objective_name.is_none() {
                    self.objective_name = Some(name.clone());
                    self.row_index.insert(name, RowRef::Objective);
                } else {
                    self.row_index.insert(name, RowRef::Free);
                }
                return Ok(());
            }
            "L" => RowType::L,
            "G" => RowType::G,
            "E" => RowType::E,
            other => {
                return self.syntax(format!("unknown row type `{other}` for row `{name}` (expected N, L, G or E)"))
            }
        };
        self.row_index.insert(name.clone(), RowRef::Row(self.rows.len()));
        self.rows.push(RowData {
            name,
            kind,
            line: self.line,
            rhs: 0.0,
            rhs_line: None,
            range: None,
            terms: Vec::new(),
        });
        Ok(())
    }

    /// `(first field, [(name, value)...])` of a COLUMNS/RHS/RANGES line; `first` is `None`
    /// when the line has no leading name field (RHS/RANGES without a vector name).
    fn pairs(&self, line: &str, tokens: &[&str], leading: Leading) -> Res<Pairs> {
        if self.fixed {
            let f = fixed_fields(line);
            let first = if f[1].is_empty() { None } else { Some(f[1].clone()) };
            let mut pairs = Vec::new();
            for (a, b) in [(2, 3), (4, 5)] {
                match (f[a].is_empty(), f[b].is_empty()) {
                    (true, true) if a == 4 => {}
                    (false, false) => pairs.push((f[a].clone(), f[b].clone())),
                    (false, true) => {
                        return self.syntax(format!(
                            "expected a value after `{}` (fixed format, columns {})",
                            f[a],
                            if a == 2 { "25-36" } else { "50-61" }
                        ))
                    }
                    _ => {
                        return self.syntax(format!(
                            "expected a name in columns {} (fixed format)",
                            if a == 2 { "15-22" } else { "40-47" }
                        ))
                    }
                }
            }
            if leading == Leading::Required && first.is_none() {
                return self.syntax("expected a column name in columns 5-12 (fixed format)");
            }
            return Ok((first, pairs));
        }
        let n = tokens.len();
        let has_first = match leading {
            Leading::Required => {
                if n != 3 && n != 5 {
                    return self.syntax(format!(
                        "expected a column name and one or two (row name, value) pairs, found {n} fields"
                    ));
                }
                true
            }
            Leading::Optional => {
                if !(2..=5).contains(&n) {
                    return self.syntax(format!(
                        "expected an optional vector name and one or two (row name, value) pairs, found {n} fields"
                    ));
                }
                n % 2 == 1
            }
        };
        let first = has_first.then(|| tokens[0].to_string());
        let rest = &tokens[usize::from(has_first)..];
        Ok((first, rest.chunks(2).map(|p| (p[0].to_string(), p[1].to_string())).collect()))
    }

    fn columns_line(&mut self, line: &str, tokens: &[&str]) -> Res<()> {
        if is_marker(tokens) {
            return match tokens[2].trim_matches('\'') {
                "INTORG" if self.in_markers => {
                    self.syntax("'INTORG' marker inside an integer section (expected 'INTEND' first)")
                }
                "INTORG" => {
                    self.in_markers = true;
                    Ok(())
                }
                "INTEND" if !self.in_markers => self.syntax("'INTEND' marker without a preceding 'INTORG'"),
                "INTEND" => {
                    self.in_markers = false;
                    Ok(())
                }
                other => self.syntax(format!("unknown marker `{other}` (expected 'INTORG' or 'INTEND')")),
            };
        }
        let (col, pairs) = self.pairs(line, tokens, Leading::Required)?;
        let col = col.unwrap_or_default();
        let j = match self.col_index.get(&col) {
            Some(&j) if j + 1 == self.cols.len() => j,
            Some(&j) => {
                return self.syntax(format!(
                    "column `{col}` appears again after other columns (its entries started at line {}; a column's entries must be contiguous)",
                    self.cols[j].line
                ))
            }
            None => {
                self.current_entries.clear();
                let j = self.cols.len();
                self.col_index.insert(col.clone(), j);
                self.cols.push(ColData {
                    name: col.clone(),
                    line: self.line,
                    integer: self.in_markers,
                    default_binary: self.in_markers,
                    lb: 0.0,
                    ub: f64::INFINITY,
                    lower_set: None,
                    upper_set: None,
                    cost: None,
                });
                j
            }
        };
        for (row, value) in pairs {
            let Some(&target) = self.row_index.get(&row) else {
                return self.syntax(format!("column `{col}`: unknown row `{row}` (expected a row defined in ROWS)"));
            };
            let v = self.coefficient(&value, &format!("the coefficient of column `{col}` in row `{row}`"))?;
            if let Some(first) = self.current_entries.insert(target, self.line) {
                if target != RowRef::Free {
                    return self.syntax(format!(
                        "column `{col}` has a second entry for row `{row}` (the first is at line {first})"
                    ));
                }
            }
            match target {
                RowRef::Objective => self.cols[j].cost = Some(v),
                RowRef::Row(i) if v != 0.0 => self.rows[i].terms.push((Var::from_index(j), v)),
                _ => {}
            }
        }
        Ok(())
    }

    fn rhs_line(&mut self, line: &str, tokens: &[&str]) -> Res<()> {
        let (vector, pairs) = self.pairs(line, tokens, Leading::Optional)?;
        let ranges = self.section == Section::Ranges;
        if let Some(v) = vector {
            let slot = if ranges { &mut self.range_vector } else { &mut self.rhs_vector };
            match slot {
                None => *slot = Some(v),
                Some(first) if *first == v => {}
                Some(first) => {
                    let first = first.clone();
                    let what = if ranges { "RANGES" } else { "RHS" };
                    return self.unsupported(format!(
                        "a second {what} vector `{v}` (the first is `{first}`); more than one {what} vector is"
                    ));
                }
            }
        }
        if !self.fixed && tokens.len() % 2 == 0 {
            // An even count reads as pairs without a vector name; if the first field is not a
            // row but the second is, the line is rather `vector row value ... row` with the
            // last value missing.
            if !self.row_index.contains_key(tokens[0]) && self.row_index.contains_key(tokens[1]) {
                let last = tokens[tokens.len() - 1];
                return self.syntax(format!(
                    "the line ends with the row name `{last}` without a value (read as the vector name `{}` followed by (row name, value) pairs; expected an optional vector name and one or two (row name, value) pairs)",
                    tokens[0]
                ));
            }
        }
        for (row, value) in pairs {
            let Some(&target) = self.row_index.get(&row) else {
                return self.syntax(format!("unknown row `{row}` (expected a row defined in ROWS)"));
            };
            let v = self.bound_value(&value, &format!("the value for row `{row}`"))?;
            match (target, ranges) {
                (RowRef::Free, _) => {}
                (RowRef::Objective, false) => {
                    if let Some((_, first)) = self.objective_constant {
                        return self.syntax(format!(
                            "a second RHS for the objective row `{row}` (the first is at line {first})"
                        ));
                    }
                    if !v.is_finite() {
                        return self.syntax(format!(
                            "the RHS of the objective row `{row}` is infinite (expected a finite constant)"
                        ));
                    }
                    self.objective_constant = Some((-v, self.line));
                }
                (RowRef::Objective, true) => {
                    return self.syntax(format!("a range on the objective row `{row}` (expected a constraint row)"));
                }
                (RowRef::Row(i), false) => {
                    if let Some(first) = self.rows[i].rhs_line {
                        return self.syntax(format!("a second RHS for row `{row}` (the first is at line {first})"));
                    }
                    self.rows[i].rhs = v;
                    self.rows[i].rhs_line = Some(self.line);
                }
                (RowRef::Row(i), true) => {
                    if let Some((_, first)) = self.rows[i].range {
                        return self.syntax(format!("a second range for row `{row}` (the first is at line {first})"));
                    }
                    self.rows[i].range = Some((v, self.line));
                }
            }
        }
        Ok(())
    }

    fn bounds_line(&mut self, line: &str, tokens: &[&str]) -> Res<()> {
        let (kind, vector, col, value) = if self.fixed {
            let f = fixed_fields(line);
            let vector = if f[1].is_empty() { None } else { Some(f[1].clone()) };
            let value = if f[3].is_empty() { None } else { Some(f[3].clone()) };
            (f[0].clone(), vector, f[2].clone(), value)
        } else {
            let n = tokens.len();
            if !(2..=4).contains(&n) {
                return self.syntax(format!(
                    "expected a bound type, an optional vector name, a column name and a value, found {n} fields"
                ));
            }
            let kind = tokens[0].to_ascii_uppercase();
            let takes_value = !matches!(kind.as_str(), "FR" | "MI" | "PL" | "BV");
            let s = |i: usize| tokens[i].to_string();
            match (n, takes_value) {
                (4, _) => (kind, Some(s(1)), s(2), Some(s(3))),
                (3, true) if !self.col_index.contains_key(tokens[1]) && self.col_index.contains_key(tokens[2]) => {
                    // `UP BND x`: a vector name and a column, the value is missing.
                    return self.syntax(format!(
                        "bound type `{}` on column `{}` has no value (the line ends after the column name; expected: type, vector name, column, value)",
                        tokens[0], tokens[2]
                    ));
                }
                (3, true) => (kind, None, s(1), Some(s(2))),
                (3, false) => {
                    // `BV col 1` (no vector name, a value) or `BV vector col`.
                    if self.col_index.contains_key(tokens[1]) && !self.col_index.contains_key(tokens[2]) {
                        (kind, None, s(1), Some(s(2)))
                    } else {
                        (kind, Some(s(1)), s(2), None)
                    }
                }
                (2, false) => (kind, None, s(1), None),
                _ => {
                    return self.syntax(format!(
                        "bound type `{}` needs a value (expected: type, vector name, column, value)",
                        tokens[0]
                    ))
                }
            }
        };
        let kind = kind.to_ascii_uppercase();
        if col.is_empty() {
            return self.syntax("expected a column name (columns 15-22 in fixed format)");
        }
        if let Some(v) = vector {
            match &self.bound_vector {
                None => self.bound_vector = Some(v),
                Some(first) if *first == v => {}
                Some(first) => {
                    let first = first.clone();
                    return self.unsupported(format!(
                        "a second BOUNDS vector `{v}` (the first is `{first}`); more than one bound vector is"
                    ));
                }
            }
        }
        if matches!(kind.as_str(), "SC" | "SI") {
            let what = if kind == "SC" { "semi-continuous" } else { "semi-integer" };
            return self.unsupported(format!("{what} column `{col}` (bound type {kind}): {what}"));
        }
        if !matches!(kind.as_str(), "UP" | "LO" | "FX" | "FR" | "MI" | "PL" | "BV" | "LI" | "UI") {
            return self.syntax(format!("unknown bound type `{kind}` (expected UP, LO, FX, FR, MI, PL, BV, LI or UI)"));
        }
        let takes_value = !matches!(kind.as_str(), "FR" | "MI" | "PL" | "BV");
        let v = match (&value, takes_value) {
            (Some(t), true) => self.bound_value(t, &format!("the {kind} bound of column `{col}`"))?,
            (None, true) => return self.syntax(format!("bound type `{kind}` on column `{col}` needs a value")),
            (_, false) => 0.0,
        };
        // A column that COLUMNS does not declare is almost always a typo; creating it would
        // silently drop the intended bound. (Our writer gives every column a COLUMNS entry.)
        let Some(&j) = self.col_index.get(&col) else {
            return self
                .syntax(format!("unknown column `{col}` in a {kind} bound (expected a column declared in COLUMNS)"));
        };
        if kind == "BV" {
            if let Some(t) = &value {
                let b = self.number(t, &format!("the BV value of column `{col}`"))?;
                if b != 0.0 && b != 1.0 {
                    return self.syntax(format!(
                        "BV bound of column `{col}` has the value `{t}` (expected no value, 0 or 1: BV makes the column binary)"
                    ));
                }
            }
        }
        let line = self.line;
        let shown = if takes_value { format!("{kind} {}", value.as_deref().unwrap_or_default()) } else { kind.clone() };
        let (sets_lower, sets_upper) = match kind.as_str() {
            "UP" | "UI" | "PL" => (false, true),
            "LO" | "LI" | "MI" => (true, false),
            _ => (true, true),
        };
        let c = &self.cols[j];
        for (sets, side, previous) in [(sets_lower, "lower", &c.lower_set), (sets_upper, "upper", &c.upper_set)] {
            if let (true, Some((first, how))) = (sets, previous) {
                return self.syntax(format!(
                    "column `{col}` gets a second {side} bound: `{shown}` (the first, `{how}`, is at line {first}; expected at most one BOUNDS line per side of a column)"
                ));
            }
        }
        let c = &mut self.cols[j];
        if sets_lower {
            c.lower_set = Some((line, shown.clone()));
        }
        if sets_upper {
            c.upper_set = Some((line, shown));
        }
        c.default_binary = false;
        match kind.as_str() {
            "UP" | "UI" => {
                c.ub = v;
                // The legacy rule: a negative upper bound without an explicit lower bound
                // makes the lower bound -inf.
                if v < 0.0 && c.lower_set.is_none() && c.lb == 0.0 {
                    c.lb = f64::NEG_INFINITY;
                }
                c.integer |= kind == "UI";
            }
            "LO" | "LI" => {
                c.lb = v;
                c.integer |= kind == "LI";
            }
            "FX" => {
                c.lb = v;
                c.ub = v;
            }
            "FR" => {
                c.lb = f64::NEG_INFINITY;
                c.ub = f64::INFINITY;
            }
            "MI" => c.lb = f64::NEG_INFINITY,
            "PL" => c.ub = f64::INFINITY,
            // "BV"; the other types were rejected above.
            _ => {
                c.integer = true;
                c.lb = 0.0;
                c.ub = 1.0;
            }
        }
        Ok(())
    }

    fn quad_line(&mut self, line: &str, tokens: &[&str]) -> Res<()> {
        let (first, pairs) = if self.fixed {
            let f = fixed_fields(line);
            if f[1].is_empty() || f[2].is_empty() || f[3].is_empty() {
                return self.syntax("expected two column names and a value (fixed format: columns 5-12, 15-22, 25-36)");
            }
            (f[1].clone(), vec![(f[2].clone(), f[3].clone())])
        } else {
            if tokens.len() != 3 && tokens.len() != 5 {
                return self.syntax(format!(
                    "expected a column name and one or two (column name, value) pairs, found {} fields",
                    tokens.len()
                ));
            }
            (tokens[0].to_string(), tokens[1..].chunks(2).map(|p| (p[0].to_string(), p[1].to_string())).collect())
        };
        let qmatrix = self.section == Section::QMatrix;
        let Some(&i) = self.col_index.get(&first) else {
            return self.syntax(format!("unknown column `{first}` (expected a column defined in COLUMNS)"));
        };
        for (second, value) in pairs {
            let Some(&j) = self.col_index.get(&second) else {
                return self.syntax(format!("unknown column `{second}` (expected a column defined in COLUMNS)"));
            };
            let q = self.coefficient(&value, &format!("the entry ({first}, {second})"))?;
            let key = (i.min(j), i.max(j));
            // QUADOBJ: each unordered pair once; QMATRIX: each ordered pair once.
            if qmatrix {
                if let Some(prev) = self.qmatrix_seen.insert((i, j), self.line) {
                    return self
                        .syntax(format!("a second QMATRIX entry ({first}, {second}) (the first is at line {prev})"));
                }
            } else if let Some(&(_, prev)) = self.quad.get(&key) {
                return self.syntax(format!(
                    "a second QUADOBJ entry for the pair ({first}, {second}) (the first is at line {prev}; QUADOBJ lists each pair once)"
                ));
            }
            // ½xᵀQx: QUADOBJ off-diagonal q counts twice (q_ij and q_ji); QMATRIX lists both.
            let coef = if i != j && !qmatrix { q } else { 0.5 * q };
            let e = self.quad.entry(key).or_insert((0.0, self.line));
            e.0 += coef;
        }
        Ok(())
    }

    fn model_err<T>(&self, line: usize, section: Section, source: ModelError) -> Res<T> {
        Err(MpsError::Model { line, section: section.label(), source })
    }

    fn build(self) -> Res<Model> {
        let mut m = Model::new(self.name.clone());
        for c in &self.cols {
            let (lb, ub) = if c.default_binary { (0.0, 1.0) } else { (c.lb, c.ub) };
            let spec = if c.integer && lb == 0.0 && ub == 1.0 {
                VarSpec::binary()
            } else if c.integer {
                VarSpec::integer(lb, ub)
            } else {
                VarSpec::continuous(lb, ub)
            };
            let (line, section) = match c.last_bound_line() {
                Some(l) => (l, Section::Bounds),
                None => (c.line, Section::Columns),
            };
            if let Err(e) = m.add_var(spec.named(c.name.clone())) {
                return self.model_err(line, section, e);
            }
        }
        for r in &self.rows {
            let (mut lb, mut ub) = match r.kind {
                RowType::L => (f64::NEG_INFINITY, r.rhs),
                RowType::G => (r.rhs, f64::INFINITY),
                RowType::E => (r.rhs, r.rhs),
            };
            if let Some((range, _)) = r.range {
                match r.kind {
                    RowType::L => lb = r.rhs - range.abs(),
                    RowType::G => ub = r.rhs + range.abs(),
                    RowType::E if range > 0.0 => ub = r.rhs + range,
                    RowType::E if range < 0.0 => lb = r.rhs + range,
                    RowType::E => {}
                }
            }
            let line = r.range.map(|x| x.1).or(r.rhs_line).unwrap_or(r.line);
            let section = if r.range.is_some() {
                Section::Ranges
            } else if r.rhs_line.is_some() {
                Section::Rhs
            } else {
                Section::Rows
            };
            if lb.is_nan() || ub.is_nan() || lb > ub || lb == f64::INFINITY || ub == f64::NEG_INFINITY {
                return Err(MpsError::Syntax {
                    line,
                    section: section.label(),
                    message: format!(
                        "row `{}` gets the bounds [{lb}, {ub}] (expected lb <= ub with finite sides where set)",
                        r.name
                    ),
                });
            }
            let c = LinearConstraint {
                expr: LinExpr { terms: r.terms.clone(), constant: 0.0 },
                lb,
                ub,
                name: Some(r.name.clone()),
            };
            if let Err(e) = m.add(c) {
                return self.model_err(r.line, Section::Rows, e);
            }
        }
        let mut expr = QuadExpr::new();
        for (j, c) in self.cols.iter().enumerate() {
            if let Some(v) = c.cost.filter(|&v| v != 0.0) {
                expr.linear.terms.push((Var::from_index(j), v));
            }
        }
        expr.linear.constant = self.objective_constant.map_or(0.0, |c| c.0);
        for (&(i, j), &(q, _)) in &self.quad {
            if q != 0.0 {
                expr.products.push((Var::from_index(i), Var::from_index(j), q));
            }
        }
        let section = if self.seen.contains(&Section::QMatrix) { Section::QMatrix } else { Section::QuadObj };
        if let Err(e) = m.set_objective(self.sense, expr) {
            return self.model_err(self.quad_line, section, e);
        }
        Ok(m)
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Leading {
    Required,
    Optional,
}

fn parse_sense(word: &str) -> Option<Sense> {
    match word.to_ascii_uppercase().as_str() {
        "MAX" | "MAXIMIZE" | "MAXIMISE" => Some(Sense::Maximize),
        "MIN" | "MINIMIZE" | "MINIMISE" => Some(Sense::Minimize),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_fields_follow_the_columns() {
        let f = fixed_fields(" UP BND1      COL 02             4.1");
        assert_eq!(f[0], "UP");
        assert_eq!(f[1], "BND1");
        assert_eq!(f[2], "COL 02");
        assert_eq!(f[3], "4.1");
        assert_eq!(f[4], "");
        let f = fixed_fields("    MY COL    ROW 1              1.5   ROW 2           -2.");
        assert_eq!((f[1].as_str(), f[2].as_str(), f[3].as_str()), ("MY COL", "ROW 1", "1.5"));
        assert_eq!((f[4].as_str(), f[5].as_str()), ("ROW 2", "-2."));
        assert_eq!(fixed_fields(" N")[1], "");
    }

    #[test]
    fn detection_needs_a_spaced_name() {
        let free: Vec<String> =
            ["ROWS", " N obj", " L c1", "COLUMNS", "    x obj 1 c1 2"].iter().map(|s| s.to_string()).collect();
        assert!(!needs_fixed(&free));
        let fixed: Vec<String> = ["ROWS", " N  obj", " L  my row"].iter().map(|s| s.to_string()).collect();
        assert!(needs_fixed(&fixed));
        // A malformed free line that does not fit the fixed layout keeps the file free.
        let broken: Vec<String> = ["ROWS", " N obj", " L my row and more"].iter().map(|s| s.to_string()).collect();
        assert!(!needs_fixed(&broken));
    }
}
