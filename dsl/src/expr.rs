//! Sparse linear and quadratic expressions, with operator overloading.
//!
//! A [`LinExpr`] is `Σ aᵢ·xᵢ + c`. A [`QuadExpr`] is a weighted sum of squares of linear
//! expressions, plus raw products `a·xᵢ·xⱼ`, plus a linear part. Squares are kept as squares
//! (rather than expanded into a Hessian at once) so that the convexity check has a fast path and
//! backends that linearise the cost can do it square by square.

use crate::var::Var;
use std::collections::BTreeMap;
use std::iter::Sum;
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A sparse linear expression `Σ aᵢ·xᵢ + constant`.
///
/// ```
/// use mico_dsl::{LinExpr, Model, VarSpec};
/// let mut m = Model::new("demo");
/// let xs: Vec<_> = (0..3).map(|_| m.add_var(VarSpec::continuous(0.0, 1.0)).unwrap()).collect();
/// let total: LinExpr = xs.iter().map(|&x| 2.0 * x).sum();
/// assert_eq!(total.eval(&[1.0, 0.5, 0.0]), 3.0);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinExpr {
    /// Terms `(variable, coefficient)`; a variable may appear more than once until
    /// [`LinExpr::normalized`] merges them.
    pub terms: Vec<(Var, f64)>,
    /// The constant part.
    pub constant: f64,
}

impl LinExpr {
    /// The zero expression.
    pub fn new() -> Self {
        Self::default()
    }

    /// A constant expression.
    pub fn constant(c: f64) -> Self {
        LinExpr { terms: Vec::new(), constant: c }
    }

    /// `coef · var`.
    pub fn term(var: Var, coef: f64) -> Self {
        LinExpr { terms: vec![(var, coef)], constant: 0.0 }
    }

    /// Adds `coef · var` in place.
    pub fn add_term(&mut self, var: Var, coef: f64) -> &mut Self {
        self.terms.push((var, coef));
        self
    }

    /// The same expression with duplicate variables merged, zero coefficients dropped and terms
    /// sorted by variable index.
    pub fn normalized(&self) -> LinExpr {
        let mut map: BTreeMap<Var, f64> = BTreeMap::new();
        for &(v, a) in &self.terms {
            *map.entry(v).or_insert(0.0) += a;
        }
        LinExpr { terms: map.into_iter().filter(|&(_, a)| a != 0.0).collect(), constant: self.constant }
    }

    /// Value at a point given by one value per model variable (indexed by [`Var::index`]).
    /// A variable beyond the end of `values` counts as zero.
    pub fn eval(&self, values: &[f64]) -> f64 {
        self.terms.iter().map(|&(v, a)| a * values.get(v.0).copied().unwrap_or(0.0)).sum::<f64>() + self.constant
    }

    /// True when the expression has no variable terms (after merging).
    pub fn is_constant(&self) -> bool {
        self.normalized().terms.is_empty()
    }

    /// `self²` as a quadratic expression that remembers it is a square.
    pub fn square(self) -> QuadExpr {
        QuadExpr { squares: vec![Square { weight: 1.0, expr: self, on: None }], ..QuadExpr::default() }
    }

    /// Largest variable index used, if any.
    pub fn max_var(&self) -> Option<Var> {
        self.terms.iter().map(|t| t.0).max()
    }
}

impl From<Var> for LinExpr {
    fn from(v: Var) -> Self {
        LinExpr::term(v, 1.0)
    }
}

impl From<f64> for LinExpr {
    fn from(c: f64) -> Self {
        LinExpr::constant(c)
    }
}

impl From<&LinExpr> for LinExpr {
    fn from(e: &LinExpr) -> Self {
        e.clone()
    }
}

impl From<i32> for LinExpr {
    fn from(c: i32) -> Self {
        LinExpr::constant(f64::from(c))
    }
}

/// A weighted square `weight · (expr)²` inside a [`QuadExpr`].
#[derive(Clone, Debug, PartialEq)]
pub struct Square {
    /// Multiplier of the square (negative weights make the expression non-convex).
    pub weight: f64,
    /// The linear expression being squared.
    pub expr: LinExpr,
    /// An *on/off* square ([`QuadExpr::add_square_on`]): a binary whose value 0 forces `expr`
    /// to 0. The square's value is unchanged; backends may relax it by its perspective
    /// `weight·expr²/z`, which is exact at integer points and tighter in between.
    pub on: Option<Var>,
}

/// A quadratic expression: `Σ wₖ·(aₖᵀx + bₖ)² + Σ cᵢⱼ·xᵢ·xⱼ + linear`.
///
/// ```
/// use mico_dsl::{Model, QuadExpr, VarSpec};
/// let mut m = Model::new("demo");
/// let x = m.add_var(VarSpec::continuous(-1.0, 1.0)).unwrap();
/// let y = m.add_var(VarSpec::continuous(-1.0, 1.0)).unwrap();
/// let q: QuadExpr = (x - y).square() + 0.5 * (x * y) + x;
/// assert_eq!(q.eval(&[1.0, 2.0]), 1.0 + 1.0 + 1.0);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QuadExpr {
    /// Weighted squares.
    pub squares: Vec<Square>,
    /// Raw products `(xᵢ, xⱼ, c)` meaning `c·xᵢ·xⱼ` (`i == j` allowed).
    pub products: Vec<(Var, Var, f64)>,
    /// The linear part, with the constant.
    pub linear: LinExpr,
}

impl QuadExpr {
    /// The zero expression.
    pub fn new() -> Self {
        Self::default()
    }

    /// Value at a point (one value per model variable).
    pub fn eval(&self, values: &[f64]) -> f64 {
        let val = |v: Var| values.get(v.0).copied().unwrap_or(0.0);
        let sq: f64 = self.squares.iter().map(|s| s.weight * s.expr.eval(values).powi(2)).sum();
        let pr: f64 = self.products.iter().map(|&(a, b, c)| c * val(a) * val(b)).sum();
        sq + pr + self.linear.eval(values)
    }

    /// True when there are no squares and no products with a nonzero coefficient.
    pub fn is_linear(&self) -> bool {
        self.squares.iter().all(|s| s.weight == 0.0 || s.expr.normalized().terms.is_empty())
            && self.products.iter().all(|p| p.2 == 0.0)
    }

    /// Adds `weight · expr²`.
    pub fn add_square(&mut self, weight: f64, expr: LinExpr) -> &mut Self {
        self.squares.push(Square { weight, expr, on: None });
        self
    }

    /// Adds the on/off square `weight · expr²` of an expression that the model forces to zero
    /// whenever the binary `on` is 0 (a force that exists only in contact, a flow only on an
    /// open arc). Its value is the plain square's; a backend may relax it by its *perspective*
    /// `weight·expr²/on` (tangent cuts `t ≥ 2a·expr − a²·on`), exact at integer points and
    /// tighter where `on` is fractional. Lowering checks the claim: with `on` fixed at 0, bound
    /// propagation over the model's rows must fix `expr` at 0, or it fails with
    /// [`crate::LowerError::OnOffSquare`].
    ///
    /// ```
    /// use mico_dsl::{lower, LinearConstraint, LowerOptions, Model, QuadExpr, VarSpec};
    /// let mut m = Model::new("on_off");
    /// let z = m.add_var(VarSpec::binary().named("z")).unwrap();
    /// let f = m.add_var(VarSpec::continuous(0.0, 2.0).named("f")).unwrap();
    /// m.add(LinearConstraint::leq(f - 2.0 * z, 0.0)).unwrap(); // f ≤ 2z: no force when z = 0
    /// let mut cost = QuadExpr::new();
    /// cost.add_square_on(1.0, f.into(), z);
    /// m.minimize(cost).unwrap();
    /// let form = lower(&m, &LowerOptions::default()).unwrap().form;
    /// assert_eq!(form.objective.squares.terms[0].on, Some(z.index()));
    /// ```
    pub fn add_square_on(&mut self, weight: f64, expr: LinExpr, on: Var) -> &mut Self {
        self.squares.push(Square { weight, expr, on: Some(on) });
        self
    }

    /// Multiplies every part by `k` (a square's weight is scaled, so `-q` keeps its squares).
    pub fn scaled(mut self, k: f64) -> Self {
        for s in &mut self.squares {
            s.weight *= k;
        }
        for p in &mut self.products {
            p.2 *= k;
        }
        self.linear = self.linear * k;
        self
    }

    /// Largest variable index used, if any.
    pub fn max_var(&self) -> Option<Var> {
        let a = self.squares.iter().filter_map(|s| s.expr.max_var()).max();
        let b = self.products.iter().map(|p| p.0.max(p.1)).max();
        let c = self.linear.max_var();
        a.max(b).max(c)
    }
}

impl From<LinExpr> for QuadExpr {
    fn from(e: LinExpr) -> Self {
        QuadExpr { linear: e, ..QuadExpr::default() }
    }
}

impl From<Var> for QuadExpr {
    fn from(v: Var) -> Self {
        QuadExpr::from(LinExpr::from(v))
    }
}

impl From<f64> for QuadExpr {
    fn from(c: f64) -> Self {
        QuadExpr::from(LinExpr::constant(c))
    }
}

// ---- linear arithmetic ----------------------------------------------------------------------

impl<T: Into<LinExpr>> Add<T> for LinExpr {
    type Output = LinExpr;
    fn add(mut self, rhs: T) -> LinExpr {
        self += rhs;
        self
    }
}

impl<T: Into<LinExpr>> AddAssign<T> for LinExpr {
    fn add_assign(&mut self, rhs: T) {
        let r = rhs.into();
        self.terms.extend(r.terms);
        self.constant += r.constant;
    }
}

impl<T: Into<LinExpr>> Sub<T> for LinExpr {
    type Output = LinExpr;
    fn sub(mut self, rhs: T) -> LinExpr {
        self -= rhs;
        self
    }
}

impl<T: Into<LinExpr>> SubAssign<T> for LinExpr {
    fn sub_assign(&mut self, rhs: T) {
        let r = rhs.into();
        self.terms.extend(r.terms.into_iter().map(|(v, a)| (v, -a)));
        self.constant -= r.constant;
    }
}

impl Neg for LinExpr {
    type Output = LinExpr;
    fn neg(self) -> LinExpr {
        self * -1.0
    }
}

impl Mul<f64> for LinExpr {
    type Output = LinExpr;
    fn mul(mut self, k: f64) -> LinExpr {
        for t in &mut self.terms {
            t.1 *= k;
        }
        self.constant *= k;
        self
    }
}

impl Mul<LinExpr> for f64 {
    type Output = LinExpr;
    fn mul(self, e: LinExpr) -> LinExpr {
        e * self
    }
}

impl Mul<Var> for f64 {
    type Output = LinExpr;
    fn mul(self, v: Var) -> LinExpr {
        LinExpr::term(v, self)
    }
}

impl Mul<f64> for Var {
    type Output = LinExpr;
    fn mul(self, k: f64) -> LinExpr {
        LinExpr::term(self, k)
    }
}

impl<T: Into<LinExpr>> Add<T> for Var {
    type Output = LinExpr;
    fn add(self, rhs: T) -> LinExpr {
        LinExpr::from(self) + rhs
    }
}

impl<T: Into<LinExpr>> Sub<T> for Var {
    type Output = LinExpr;
    fn sub(self, rhs: T) -> LinExpr {
        LinExpr::from(self) - rhs
    }
}

impl Neg for Var {
    type Output = LinExpr;
    fn neg(self) -> LinExpr {
        LinExpr::term(self, -1.0)
    }
}

impl Add<Var> for f64 {
    type Output = LinExpr;
    fn add(self, v: Var) -> LinExpr {
        LinExpr::from(v) + self
    }
}

impl Sub<Var> for f64 {
    type Output = LinExpr;
    fn sub(self, v: Var) -> LinExpr {
        LinExpr::constant(self) - v
    }
}

impl Add<LinExpr> for f64 {
    type Output = LinExpr;
    fn add(self, e: LinExpr) -> LinExpr {
        e + self
    }
}

impl Sub<LinExpr> for f64 {
    type Output = LinExpr;
    fn sub(self, e: LinExpr) -> LinExpr {
        LinExpr::constant(self) - e
    }
}

impl Sum<LinExpr> for LinExpr {
    fn sum<I: Iterator<Item = LinExpr>>(iter: I) -> Self {
        let mut acc = LinExpr::new();
        for e in iter {
            acc += e;
        }
        acc
    }
}

impl Sum<Var> for LinExpr {
    fn sum<I: Iterator<Item = Var>>(iter: I) -> Self {
        LinExpr { terms: iter.map(|v| (v, 1.0)).collect(), constant: 0.0 }
    }
}

impl<'a> Sum<&'a Var> for LinExpr {
    fn sum<I: Iterator<Item = &'a Var>>(iter: I) -> Self {
        iter.copied().sum()
    }
}

// ---- quadratic arithmetic -------------------------------------------------------------------

impl Mul<Var> for Var {
    type Output = QuadExpr;
    fn mul(self, rhs: Var) -> QuadExpr {
        if self == rhs {
            LinExpr::from(self).square()
        } else {
            QuadExpr { products: vec![(self, rhs, 1.0)], ..QuadExpr::default() }
        }
    }
}

impl Mul<LinExpr> for LinExpr {
    type Output = QuadExpr;
    /// Expands `(aᵀx + b)(cᵀx + d)`; the product of an expression with itself is kept as a square.
    fn mul(self, rhs: LinExpr) -> QuadExpr {
        if self == rhs {
            return self.square();
        }
        let mut q = QuadExpr::new();
        for &(u, a) in &self.terms {
            for &(v, c) in &rhs.terms {
                q.products.push((u, v, a * c));
            }
        }
        q.linear = rhs.clone() * self.constant + LinExpr { terms: self.terms, constant: 0.0 } * rhs.constant;
        q.linear.constant = self.constant * rhs.constant;
        q
    }
}

impl<T: Into<QuadExpr>> Add<T> for QuadExpr {
    type Output = QuadExpr;
    fn add(mut self, rhs: T) -> QuadExpr {
        self += rhs;
        self
    }
}

impl<T: Into<QuadExpr>> AddAssign<T> for QuadExpr {
    fn add_assign(&mut self, rhs: T) {
        let r = rhs.into();
        self.squares.extend(r.squares);
        self.products.extend(r.products);
        self.linear += r.linear;
    }
}

impl<T: Into<QuadExpr>> Sub<T> for QuadExpr {
    type Output = QuadExpr;
    fn sub(self, rhs: T) -> QuadExpr {
        self + rhs.into().scaled(-1.0)
    }
}

impl Neg for QuadExpr {
    type Output = QuadExpr;
    fn neg(self) -> QuadExpr {
        self.scaled(-1.0)
    }
}

impl Mul<f64> for QuadExpr {
    type Output = QuadExpr;
    fn mul(self, k: f64) -> QuadExpr {
        self.scaled(k)
    }
}

impl Mul<QuadExpr> for f64 {
    type Output = QuadExpr;
    fn mul(self, q: QuadExpr) -> QuadExpr {
        q.scaled(self)
    }
}

impl Add<QuadExpr> for LinExpr {
    type Output = QuadExpr;
    fn add(self, q: QuadExpr) -> QuadExpr {
        q + self
    }
}

impl Sub<QuadExpr> for LinExpr {
    type Output = QuadExpr;
    fn sub(self, q: QuadExpr) -> QuadExpr {
        QuadExpr::from(self) - q
    }
}

impl Add<QuadExpr> for Var {
    type Output = QuadExpr;
    fn add(self, q: QuadExpr) -> QuadExpr {
        q + self
    }
}

impl Add<QuadExpr> for f64 {
    type Output = QuadExpr;
    fn add(self, q: QuadExpr) -> QuadExpr {
        q + self
    }
}

impl Sum<QuadExpr> for QuadExpr {
    fn sum<I: Iterator<Item = QuadExpr>>(iter: I) -> Self {
        let mut acc = QuadExpr::new();
        for q in iter {
            acc += q;
        }
        acc
    }
}

/// `Σ eᵢ²` over an iterator of linear expressions, each kept as a square.
///
/// ```
/// use mico_dsl::{sum_of_squares, Model, VarSpec};
/// let mut m = Model::new("demo");
/// let x = m.add_var(VarSpec::continuous(-1.0, 1.0)).unwrap();
/// let y = m.add_var(VarSpec::continuous(-1.0, 1.0)).unwrap();
/// let q = sum_of_squares([x - 1.0, y + 0.0]);
/// assert_eq!(q.squares.len(), 2);
/// assert_eq!(q.eval(&[1.0, 2.0]), 4.0);
/// ```
pub fn sum_of_squares<I, E>(iter: I) -> QuadExpr
where
    I: IntoIterator<Item = E>,
    E: Into<LinExpr>,
{
    QuadExpr {
        squares: iter.into_iter().map(|e| Square { weight: 1.0, expr: e.into(), on: None }).collect(),
        ..QuadExpr::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(i: usize) -> Var {
        Var(i)
    }

    #[test]
    fn linear_operators_combine_terms_and_constants() {
        let e = 2.0 * v(0) + v(1) - 3.0 - (v(0) * 0.5);
        let n = e.normalized();
        assert_eq!(n.terms, vec![(v(0), 1.5), (v(1), 1.0)]);
        assert_eq!(n.constant, -3.0);
        assert_eq!((-e).eval(&[2.0, 1.0]), -(3.0 + 1.0 - 3.0));
    }

    #[test]
    fn product_of_linear_expressions_expands_exactly() {
        let a = v(0) + 1.0;
        let b = 2.0 * v(1) - 3.0;
        let q = a.clone() * b.clone();
        for &(x, y) in &[(0.0, 0.0), (1.5, -2.0), (-3.0, 4.0)] {
            let p = [x, y];
            assert!((q.eval(&p) - a.eval(&p) * b.eval(&p)).abs() < 1e-12);
        }
    }

    #[test]
    fn self_products_stay_squares() {
        assert_eq!((v(0) * v(0)).squares.len(), 1);
        let e = v(0) - v(1);
        assert_eq!((e.clone() * e).squares.len(), 1);
        assert_eq!((-(v(0) * v(0))).squares[0].weight, -1.0);
    }
}
