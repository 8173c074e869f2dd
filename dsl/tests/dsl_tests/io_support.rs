//! Helpers shared by the `io_*` tests.

use mico_dsl::io::{read_mps, read_mps_file, write_mps};
use mico_dsl::{lower, LowerOptions, Model, QuadExpr, StandardForm};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The instance files under `tests/data/` at the workspace root.
pub const INSTANCES: &[&str] = &[
    "adlittle",
    "afiro",
    "bell5",
    "egout",
    "flugpl",
    "infeasible-mip0",
    "infeasible-mip1",
    "lseu",
    "p0548",
    "qjh_qmatrix",
    "qjh_quadobj",
    "small_mip",
];

/// Path of an instance.
pub fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join("tests").join("data").join(format!("{name}.mps"))
}

/// Reads an instance, panicking with the reader's message on failure.
pub fn instance(name: &str) -> Model {
    read_mps_file(data(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Reads MPS text, panicking with the reader's message on failure.
pub fn parse(text: &str) -> Model {
    read_mps(text.as_bytes()).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// The model lowered without passes.
pub fn plain(m: &Model) -> StandardForm {
    lower(m, &LowerOptions::plain()).unwrap_or_else(|e| panic!("lowering {}: {e}", m.name())).form
}

/// MPS text of a form.
pub fn mps_text(form: &StandardForm) -> String {
    let mut out = Vec::new();
    write_mps(form, &mut out).unwrap_or_else(|e| panic!("writing {}: {e}", form.name));
    String::from_utf8(out).expect("the writer writes UTF-8")
}

/// Read → lower (plain) → write MPS → read.
pub fn round_trip(m: &Model) -> Model {
    let text = mps_text(&plain(m));
    read_mps(text.as_bytes()).unwrap_or_else(|e| panic!("re-reading {}: {e}\n{text}", m.name()))
}

/// `(constant, linear coefficients by variable, coefficient of xᵢxⱼ by (i, j) with i ≤ j)`.
pub type Normalized = (f64, BTreeMap<usize, f64>, BTreeMap<(usize, usize), f64>);

/// A quadratic expression as `(constant, linear coefficients, coefficient of xᵢxⱼ for i ≤ j)`,
/// with squares expanded and duplicates merged; zeros dropped.
pub fn normalized(q: &QuadExpr) -> Normalized {
    let mut lin = BTreeMap::new();
    let mut quad = BTreeMap::new();
    let mut constant = q.linear.constant;
    for &(v, a) in &q.linear.terms {
        *lin.entry(v.index()).or_insert(0.0) += a;
    }
    for &(a, b, c) in &q.products {
        let (i, j) = (a.index().min(b.index()), a.index().max(b.index()));
        *quad.entry((i, j)).or_insert(0.0) += c;
    }
    for s in &q.squares {
        let e = s.expr.normalized();
        for (p, &(vi, ai)) in e.terms.iter().enumerate() {
            *quad.entry((vi.index(), vi.index())).or_insert(0.0) += s.weight * ai * ai;
            for &(vj, aj) in &e.terms[p + 1..] {
                let (i, j) = (vi.index().min(vj.index()), vi.index().max(vj.index()));
                *quad.entry((i, j)).or_insert(0.0) += 2.0 * s.weight * ai * aj;
            }
            *lin.entry(vi.index()).or_insert(0.0) += 2.0 * s.weight * ai * e.constant;
        }
        constant += s.weight * e.constant * e.constant;
    }
    lin.retain(|_, v| *v != 0.0);
    quad.retain(|_, v| *v != 0.0);
    (constant, lin, quad)
}

/// Deterministic pseudo-random points in a box around each variable's bounds.
pub fn points(m: &Model, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let mut next = move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64)
    };
    (0..count)
        .map(|_| {
            m.vars()
                .iter()
                .map(|v| {
                    let lo = if v.lb.is_finite() { v.lb } else { -10.0 };
                    let hi = if v.ub.is_finite() { v.ub } else { lo.max(0.0) + 10.0 };
                    lo + (hi - lo) * next()
                })
                .collect()
        })
        .collect()
}

/// Asserts that two models are the same: name, variables (names, kinds, bounds), rows (names,
/// bounds, coefficients), objective (sense, normalized coefficients, values at random points).
pub fn assert_same_model(a: &Model, b: &Model) {
    let who = a.name();
    assert_eq!(a.name(), b.name(), "model name");
    assert_eq!(a.vars(), b.vars(), "{who}: variables");
    assert_eq!(a.constraints().len(), b.constraints().len(), "{who}: number of rows");
    for (ra, rb) in a.constraints().iter().zip(b.constraints()) {
        let name = ra.name.as_deref().unwrap_or("?");
        assert_eq!(ra.name, rb.name, "{who}: row name");
        assert_eq!((ra.lb, ra.ub), (rb.lb, rb.ub), "{who}: bounds of row `{name}`");
        assert_eq!(ra.expr.normalized(), rb.expr.normalized(), "{who}: coefficients of row `{name}`");
    }
    assert_eq!(a.objective().sense, b.objective().sense, "{who}: sense");
    assert_eq!(normalized(&a.objective().expr), normalized(&b.objective().expr), "{who}: objective coefficients");
    for p in points(a, 5, a.num_vars() as u64) {
        let (fa, fb) = (a.objective().expr.eval(&p), b.objective().expr.eval(&p));
        assert!((fa - fb).abs() <= 1e-12 * (1.0 + fa.abs()), "{who}: objective at {p:?}: {fa} vs {fb}");
    }
}
