//! # mico-macros
//!
//! The [`constraint!`] macro of mico: linear, indicator and bilinear constraints written as
//! comparisons, expanded to ordinary [`mico-dsl`](https://docs.rs/mico-dsl) calls. The macro
//! holds no semantics of its own: `constraint!(x + y <= 1.0)` *is*
//! `LinearConstraint::leq(x + y, 1.0)`, and everything it writes could be written by hand.
//!
//! ```
//! use mico_dsl::{Indicator, LinearConstraint, Model, Partition, VarSpec};
//! use mico_macros::constraint;
//!
//! let mut m = Model::new("demo");
//! let x = m.add_var(VarSpec::continuous(0.0, 4.0).named("x")).unwrap();
//! let y = m.add_var(VarSpec::continuous(-1.0, 1.0).named("y")).unwrap();
//! let w = m.add_var(VarSpec::free().named("w")).unwrap();
//! let z = m.add_var(VarSpec::binary().named("z")).unwrap();
//!
//! m.add(constraint!(x + 2.0 * y <= 3.0, name = "cap")).unwrap();
//! m.add(constraint!(0.0 <= x - y <= 1.0)).unwrap();
//! m.add(constraint!(z => x >= 1.0)).unwrap();
//! m.add(constraint!(!z => x == 0.0, big_m = 4.0, reason = "x <= 4 by its bounds")).unwrap();
//! let id = m.add(constraint!(w == x * y, pieces = 4)).unwrap();
//!
//! assert_eq!(m.constraints()[0], LinearConstraint::leq(x + 2.0 * y, 3.0).named("cap"));
//! assert_eq!(m.constraints()[1], LinearConstraint::range(0.0, x - y, 1.0));
//! assert_eq!(m.indicators()[0], Indicator::new(z, true, LinearConstraint::geq(x, 1.0)));
//! assert!(!m.indicators()[1].active_when);
//! assert_eq!(m.bilinears()[id.0].partition, Partition::Uniform(4));
//! ```
//!
//! The expansion names `mico-dsl` by the path under which the calling crate sees it: `::mico_dsl`
//! when it depends on `mico-dsl` (or is `mico-dsl`), `::mico::dsl` when it depends only on the
//! `mico` facade.
#![warn(missing_docs)]

mod expand;
mod parse;

use proc_macro::TokenStream;

/// A linear, indicator or bilinear constraint written as a comparison.
///
/// The result is a value to pass to `Model::add`: a `LinearConstraint`, an `Indicator` or a
/// `Bilinear` of `mico-dsl`.
///
/// # Grammar
///
/// ```text
/// constraint!( [CONDITION =>] RELATION {, OPTION} [,] )
///
/// CONDITION := {"!"} EXPR                      the binary variable; each `!` flips it
/// RELATION  := EXPR CMP EXPR                   CMP is `<=`, `>=` or `==`
///            | EXPR "<=" EXPR "<=" EXPR        lo <= expr <= hi
///            | EXPR ">=" EXPR ">=" EXPR        hi >= expr >= lo
/// OPTION    := IDENT "=" EXPR
/// ```
///
/// `EXPR` is any Rust expression. The input is split at *top-level* punctuation only: commas,
/// `=>` and comparisons inside `( … )`, `[ … ]` or `{ … }` belong to the expression around them,
/// so `f(a, b) <= v[i]` is one comparison. A top-level comma always starts an option, so an
/// expression with a comma outside any brackets (a turbofish `f::<A, B>()`, a closure
/// `|a, b| …`) must be wrapped in parentheses.
///
/// # Expansion
///
/// | written | expands to |
/// | --- | --- |
/// | `a <= b`, `a >= b`, `a == b` | `LinearConstraint::leq(a, b)`, `::geq(a, b)`, `::equals(a, b)` |
/// | `lo <= e <= hi`, `hi >= e >= lo` | `LinearConstraint::range(lo, e, hi)` (`lo`, `hi` are `f64`) |
/// | `w == a * b`, `a * b == w` | `macro_support::eq_product(w, a, b)` |
/// | `z => c`, `!z => c` | `Indicator::new(z, true, c)`, `Indicator::new(z, false, c)` |
///
/// `w == a * b` (a product at the top of one side, possibly in parentheses) is bilinear or
/// linear according to the types: when `w`, `a` and `b` are all variables it is a `Bilinear`,
/// and when a factor is an `f64` it is a `LinearConstraint`. Two cases are settled by syntax
/// alone and expand to `LinearConstraint::equals(lhs, rhs)`, sides in the order written: a
/// factor that is a numeric literal (`2.0 * x == y`), and any product under an indicator (whose
/// constraint is always linear). Note that `k * x == y` with `k: f64` becomes
/// `eq_product(y, k, x)`, which stores `y - k·x = 0` rather than `k·x - y = 0`: the same set. In a range, and in `big_m`, an unsuffixed integer literal such as `0` or `-1`
/// is written as the float literal `0.0` or `-1.0`.
///
/// # Options
///
/// | option | applies to | expands to |
/// | --- | --- | --- |
/// | `name = n` | any | `.named(n)` |
/// | `pieces = n` | `w == u * v` | `.pieces(n)` |
/// | `breakpoints = b` | `w == u * v` | `.breakpoints(b)` |
/// | `split_v_at_zero = yes` | `w == u * v` | `.split_v_at_zero(yes)` |
/// | `form = f` | `w == u * v` | `.form(f)`; `Hull` and `BigM` alone mean `McCormickForm::Hull` / `::BigM` |
/// | `priority = p` | `w == u * v` | `.priority(p)`: branching priority of the cell binaries |
/// | `big_m = m, reason = r` | `z => …` | `.with_big_m(m, r)`; `big_m` without `reason` is an error |
///
/// Each option may be given once. A bilinear-only option is an error unless the constraint is
/// written `w == u * v` (or `u * v == w`) outside an indicator; if it is written that way but a
/// factor is a number, the method is missing on `LinearConstraint` and the compiler says so at
/// the option.
///
/// # Examples
///
/// ```
/// use mico_dsl::{McCormickForm, Model, VarSpec};
/// use mico_macros::constraint;
///
/// let mut m = Model::new("demo");
/// let p = m.add_vars("p", 3, VarSpec::continuous(-1.0, 1.0)).unwrap();
/// let on = m.add_vars("on", 3, VarSpec::binary()).unwrap();
/// let (u, v, w) = (p[0], p[1], p[2]);
/// for i in 0..3 {
///     // a range, named with a runtime string
///     m.add(constraint!(-0.5 <= p[i] - 0.1 * p[(i + 1) % 3] <= 0.5, name = format!("step[{i}]"))).unwrap();
///     // an indicator with a range under it
///     m.add(constraint!(on[i] => 0 <= p[i] <= 1)).unwrap();
/// }
/// // bilinear, with options
/// let b = m
///     .add(constraint!(u * v == w, breakpoints = vec![-1.0, 0.0, 1.0], split_v_at_zero = true, form = BigM))
///     .unwrap();
/// assert_eq!(m.bilinears()[b.0].form, McCormickForm::BigM);
/// // a numeric factor makes the same syntax linear
/// m.add(constraint!(w == 2.0 * u)).unwrap();
/// assert_eq!(m.constraints().len(), 4);
/// ```
///
/// Malformed input is a compile error pointing at the offending token:
///
/// ```compile_fail
/// # use mico_dsl::{Model, VarSpec};
/// # use mico_macros::constraint;
/// # let mut m = Model::new("demo");
/// # let x = m.add_var(VarSpec::continuous(0.0, 1.0)).unwrap();
/// # let z = m.add_var(VarSpec::binary()).unwrap();
/// // error: option `big_m` needs a `reason = "..."` as well
/// m.add(constraint!(z => x <= 0.5, big_m = 1.0)).unwrap();
/// ```
#[proc_macro]
pub fn constraint(input: TokenStream) -> TokenStream {
    let dsl = expand::dsl_path();
    match parse::parse(input.into()).and_then(|parsed| expand::expand(parsed, &dsl)) {
        Ok(tokens) => tokens.into(),
        Err(err) => err.to_compile_error().into(),
    }
}
