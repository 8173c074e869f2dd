//! Code generation: the parsed input becomes ordinary `mico-dsl` calls.

use crate::parse::{CmpKind, Input, OptionArg, Relation};
use proc_macro2::{Span, TokenStream};
use proc_macro_crate::{crate_name, FoundCrate};
use quote::{format_ident, quote};
use syn::{BinOp, Error, Expr, ExprLit, ExprUnary, Ident, Lit, LitFloat, Result, UnOp};

/// Every option key, in the order they are documented.
const KEYS: &[&str] = &["name", "pieces", "breakpoints", "split_v_at_zero", "form", "priority", "big_m", "reason"];
/// Options that only a bilinear equality `w == u * v` takes.
const BILINEAR_KEYS: &[&str] = &["pieces", "breakpoints", "split_v_at_zero", "form", "priority"];

/// The path of the `mico-dsl` crate as seen from the crate being compiled.
pub fn dsl_path() -> TokenStream {
    resolve_path(crate_name("mico-dsl").ok(), || crate_name("mico").ok())
}

/// `mico-dsl` directly (or `::mico_dsl` inside mico-dsl itself, which declares
/// `extern crate self as mico_dsl`), else the facade's `mico::dsl`, else `::mico_dsl`.
fn resolve_path(dsl: Option<FoundCrate>, mico: impl FnOnce() -> Option<FoundCrate>) -> TokenStream {
    match dsl {
        Some(FoundCrate::Itself) => quote!(::mico_dsl),
        Some(FoundCrate::Name(name)) => {
            let name = format_ident!("{}", name);
            quote!(::#name)
        }
        None => match mico() {
            Some(FoundCrate::Itself) => quote!(::mico::dsl),
            Some(FoundCrate::Name(name)) => {
                let name = format_ident!("{}", name);
                quote!(::#name::dsl)
            }
            None => quote!(::mico_dsl),
        },
    }
}

/// What the comparison is, syntactically.
enum Shape {
    /// A linear constraint (one- or two-sided), with why it is not a product (for errors).
    Linear(TokenStream, &'static str),
    /// `w == a * b` (or `a * b == w`): `eq_product(w, a, b)`, whose types decide.
    Product(TokenStream),
}

/// Expands a parsed `constraint!` input with `dsl` as the path of `mico-dsl`.
pub fn expand(input: Input, dsl: &TokenStream) -> Result<TokenStream> {
    let Input { indicator, relation, options } = input;
    let shape = shape(relation, indicator.is_none(), dsl);
    let is_indicator = indicator.is_some();

    // Validate the options against the shape.
    let mut seen: Vec<&OptionArg> = Vec::new();
    for opt in &options {
        let key = opt.key.to_string();
        if !KEYS.contains(&key.as_str()) {
            return Err(Error::new(
                opt.key.span(),
                format!(
                    "unknown option `{key}`; expected one of {}",
                    KEYS.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", ")
                ),
            ));
        }
        if seen.iter().any(|o| o.key == opt.key) {
            return Err(Error::new(opt.key.span(), format!("option `{key}` is given twice")));
        }
        if let (true, Shape::Linear(_, why)) = (BILINEAR_KEYS.contains(&key.as_str()), &shape) {
            return Err(Error::new(
                opt.key.span(),
                format!("option `{key}` applies only to a bilinear equality `w == u * v` (or `u * v == w`){why}"),
            ));
        }
        if (key == "big_m" || key == "reason") && !is_indicator {
            return Err(Error::new(
                opt.key.span(),
                format!("option `{key}` applies only to an indicator constraint `z => lhs <= rhs`"),
            ));
        }
        seen.push(opt);
    }
    let find = |k: &str| options.iter().find(|o| o.key == k);
    let big_m = find("big_m");
    let reason = find("reason");
    match (big_m, reason) {
        (Some(m), None) => {
            return Err(Error::new(
                m.key.span(),
                "option `big_m` needs a `reason = \"...\"` as well: why the smaller M is valid is recorded \
                 with the model",
            ))
        }
        (None, Some(r)) => {
            return Err(Error::new(r.key.span(), "option `reason` goes with `big_m = ...`, which is missing"))
        }
        _ => {}
    }

    // The constraint itself.
    let mut out = match (indicator, shape) {
        (Some(cond), Shape::Linear(lin, _)) => {
            let binary = unparen(&cond.binary);
            let active = cond.active_when;
            let new = Ident::new("new", first_span(&cond.arrow.tokens));
            quote!(#dsl::Indicator::#new(#binary, #active, #lin))
        }
        (Some(_), Shape::Product(_)) => {
            return Err(Error::new(Span::call_site(), "internal error of `constraint!`: product under an indicator"))
        }
        (None, Shape::Linear(ts, _) | Shape::Product(ts)) => ts,
    };

    // Builder calls, in the order written (`big_m` and `reason` make one call).
    for opt in &options {
        let key = opt.key.to_string();
        let span = opt.key.span();
        let value = unparen(&opt.value);
        let call = match key.as_str() {
            "name" => {
                let method = Ident::new("named", span);
                quote!(.#method(#value))
            }
            "pieces" | "breakpoints" | "split_v_at_zero" | "priority" => {
                let method = &opt.key;
                quote!(.#method(#value))
            }
            "form" => {
                let method = &opt.key;
                let value = form_value(value, dsl);
                quote!(.#method(#value))
            }
            "big_m" => {
                let method = Ident::new("with_big_m", span);
                let m = float_literal(value.clone());
                let reason = reason.map(|r| unparen(&r.value));
                quote!(.#method(#m, #reason))
            }
            _ => continue, // `reason`, consumed with `big_m`
        };
        out.extend(call);
    }
    Ok(out)
}

const NOT_PRODUCT: &str = ", and this constraint is not written that way";
const UNDER_INDICATOR: &str = "; the constraint of an indicator is linear";
const NUMERIC_FACTOR: &str = "; a numeric literal factor makes this equality linear";

/// Builds the comparison; `allow_product` is false under an indicator (whose constraint is linear).
fn shape(relation: Relation, allow_product: bool, dsl: &TokenStream) -> Shape {
    match relation {
        Relation::Single { lhs, op, rhs } => {
            let mut why = NOT_PRODUCT;
            if op.kind == CmpKind::Eq {
                // The product goes on the right: `w == a * b`, else `a * b == w`.
                let found =
                    product(&rhs).map(|(a, b)| (&lhs, a, b)).or_else(|| product(&lhs).map(|(a, b)| (&rhs, a, b)));
                if let Some((w, a, b)) = found {
                    if !allow_product {
                        why = UNDER_INDICATOR;
                    } else if is_number(a) || is_number(b) {
                        // Linear for sure: keep the sides in the order written.
                        why = NUMERIC_FACTOR;
                    } else {
                        let (w, a, b) = (unparen(w), unparen(a), unparen(b));
                        return Shape::Product(quote!(#dsl::macro_support::eq_product(#w, #a, #b)));
                    }
                }
            }
            let f = match op.kind {
                CmpKind::Le => "leq",
                CmpKind::Ge => "geq",
                CmpKind::Eq => "equals",
            };
            let f = Ident::new(f, first_span(&op.tokens));
            let (lhs, rhs) = (unparen(&lhs), unparen(&rhs));
            Shape::Linear(quote!(#dsl::LinearConstraint::#f(#lhs, #rhs)), why)
        }
        Relation::Range { op, lo, mid, hi } => {
            let (lo, mid, hi) =
                (float_literal(unparen(&lo).clone()), unparen(&mid), float_literal(unparen(&hi).clone()));
            let range = Ident::new("range", first_span(&op.tokens));
            Shape::Linear(quote!(#dsl::LinearConstraint::#range(#lo, #mid, #hi)), NOT_PRODUCT)
        }
    }
}

/// The expression without its outer parentheses: each becomes a function argument, where they
/// would trip the `unused_parens` lint in the caller's crate.
fn unparen(e: &Expr) -> &Expr {
    match e {
        Expr::Paren(p) if p.attrs.is_empty() => unparen(&p.expr),
        _ => e,
    }
}

/// A numeric literal, possibly negated or in parentheses.
fn is_number(e: &Expr) -> bool {
    match e {
        Expr::Paren(p) => is_number(&p.expr),
        Expr::Group(g) => is_number(&g.expr),
        Expr::Unary(ExprUnary { op: UnOp::Neg(_), expr, .. }) => is_number(expr),
        Expr::Lit(ExprLit { lit: Lit::Int(_) | Lit::Float(_), .. }) => true,
        _ => false,
    }
}

/// The span of the first token (an operator's), so that errors about a call point at it.
fn first_span(tokens: &TokenStream) -> Span {
    tokens.clone().into_iter().next().map_or_else(Span::call_site, |t| t.span())
}

/// The factors of `a * b` at the top of an expression (through parentheses and invisible groups).
fn product(e: &Expr) -> Option<(&Expr, &Expr)> {
    match e {
        Expr::Paren(p) if p.attrs.is_empty() => product(&p.expr),
        Expr::Group(g) if g.attrs.is_empty() => product(&g.expr),
        Expr::Binary(b) if b.attrs.is_empty() && matches!(b.op, BinOp::Mul(_)) => Some((&b.left, &b.right)),
        _ => None,
    }
}

/// An unsuffixed integer literal (possibly negated) as a float literal, so that `0 <= x <= 1`
/// and `big_m = 10` type-check against `f64` parameters; any other expression is unchanged.
fn float_literal(e: Expr) -> Expr {
    match e {
        Expr::Lit(ExprLit { attrs, lit: Lit::Int(i) }) if i.suffix().is_empty() => {
            let f = LitFloat::new(&format!("{}.0", i.base10_digits()), i.span());
            Expr::Lit(ExprLit { attrs, lit: Lit::Float(f) })
        }
        // a `$lo:expr` fragment of `macro_rules!`, as in `constraint!($lo <= x <= $hi)`
        Expr::Group(g) if g.attrs.is_empty() && matches!(float_literal((*g.expr).clone()), Expr::Lit(_)) => {
            float_literal(*g.expr)
        }
        Expr::Unary(ExprUnary { attrs, op: UnOp::Neg(neg), expr }) => {
            Expr::Unary(ExprUnary { attrs, op: UnOp::Neg(neg), expr: Box::new(float_literal(*expr)) })
        }
        other => other,
    }
}

/// `form = Hull` / `form = BigM` as shorthand for `McCormickForm::Hull` / `McCormickForm::BigM`.
fn form_value(value: &Expr, dsl: &TokenStream) -> TokenStream {
    if let Expr::Path(p) = value {
        if p.attrs.is_empty() && p.qself.is_none() {
            if let Some(ident) = p.path.get_ident() {
                if ident == "Hull" || ident == "BigM" {
                    return quote!(#dsl::McCormickForm::#ident);
                }
            }
        }
    }
    quote!(#value)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn expand_str(s: &str) -> Result<String> {
        let input = crate::parse::parse(s.parse::<TokenStream>().expect("test input lexes"))?;
        Ok(expand(input, &quote!(::mico_dsl))?.to_string())
    }

    #[test]
    fn paths_are_resolved() {
        let name = |n: &str| Some(FoundCrate::Name(n.to_string()));
        assert_eq!(resolve_path(Some(FoundCrate::Itself), || None).to_string(), ":: mico_dsl");
        assert_eq!(resolve_path(name("dsl2"), || name("mico")).to_string(), ":: dsl2");
        assert_eq!(resolve_path(None, || name("mico")).to_string(), ":: mico :: dsl");
        assert_eq!(resolve_path(None, || name("facade")).to_string(), ":: facade :: dsl");
        assert_eq!(resolve_path(None, || None).to_string(), ":: mico_dsl");
    }

    #[test]
    fn expansions() {
        assert_eq!(
            expand_str("x + y <= 3.0, name = \"cap\"").expect("ok"),
            ":: mico_dsl :: LinearConstraint :: leq (x + y , 3.0) . named (\"cap\")"
        );
        assert_eq!(
            expand_str("1 >= x >= -2").expect("ok"),
            ":: mico_dsl :: LinearConstraint :: range (- 2.0 , x , 1.0)"
        );
        assert_eq!(
            expand_str("(u * v) == w, form = BigM").expect("ok"),
            ":: mico_dsl :: macro_support :: eq_product (w , u , v) . form (:: mico_dsl :: McCormickForm :: BigM)"
        );
        assert_eq!(
            expand_str("w == u * v, pieces = 4, priority = 2").expect("ok"),
            ":: mico_dsl :: macro_support :: eq_product (w , u , v) . pieces (4) . priority (2)"
        );
        let err = expand_str("x <= 1.0, priority = 2").expect_err("a linear row has no cells").to_string();
        assert!(err.contains("bilinear"), "{err}");
        assert_eq!(
            expand_str("!z => x == 0.0, big_m = 5, reason = \"r\"").expect("ok"),
            ":: mico_dsl :: Indicator :: new (z , false , :: mico_dsl :: LinearConstraint :: equals (x , 0.0)) \
             . with_big_m (5.0 , \"r\")"
        );
    }

    #[test]
    fn numeric_literal_factor_keeps_the_order_written() {
        assert_eq!(
            expand_str("2.0 * x == y + 4.0").expect("ok"),
            ":: mico_dsl :: LinearConstraint :: equals (2.0 * x , y + 4.0)"
        );
        assert_eq!(expand_str("k * x == y").expect("ok"), ":: mico_dsl :: macro_support :: eq_product (y , k , x)");
    }

    #[test]
    fn option_errors() {
        let err = |s: &str| expand_str(s).expect_err("must fail").to_string();
        assert!(err("x <= 1.0, nam = 1").starts_with("unknown option `nam`"));
        assert!(err("x <= 1.0, name = 1, name = 2").contains("given twice"));
        assert!(err("x <= y * z, pieces = 2").contains("bilinear"));
        assert!(err("z => w == u * v, pieces = 2").contains("indicator is linear"));
        assert!(err("w == 2.0 * u, pieces = 2").contains("numeric literal factor"));
        assert!(err("x <= 1.0, big_m = 1.0, reason = \"\"").contains("only to an indicator"));
        assert!(err("z => x <= 1.0, big_m = 1.0").contains("needs a `reason"));
        assert!(err("z => x <= 1.0, reason = \"r\"").contains("goes with `big_m"));
    }
}
