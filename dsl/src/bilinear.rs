//! Bilinear equalities `w = u·v` and their piecewise McCormick envelopes.
//!
//! The envelope of `w = u·v` over a box `[uL, uU] × [vL, vU]` (McCormick, 1976) is
//!
//! ```text
//! w ≥ vL·u + uL·v − uL·vL        w ≤ vL·u + uU·v − uU·vL
//! w ≥ vU·u + uU·v − uU·vU        w ≤ vU·u + uL·v − uL·vU
//! ```
//!
//! and its largest error `max |w − u·v|` over the box is `(uU − uL)(vU − vL)/4`, reached at the
//! centre. A piecewise envelope splits u's range at breakpoints (and optionally v's range at
//! zero, as the paper's CT8–CT9 do), picks one cell with a binary, and applies these four
//! inequalities with `u` (and `v`) confined to the cell. The paper's printed CT8 swaps `u_{k−1}`
//! and `u_k` in its second and third inequalities and bounds `w` where it means `u`; this module
//! implements the standard inequalities above, for general bounds.

use crate::var::Var;

/// How u's range is split into pieces.
#[derive(Clone, Debug, PartialEq)]
pub enum Partition {
    /// `n` pieces of equal width over u's (propagated) bounds; `Uniform(1)` is plain McCormick.
    Uniform(usize),
    /// Explicit, strictly increasing breakpoints covering u's bounds (first ≤ lb, last ≥ ub);
    /// breakpoints outside the bounds are clipped to them.
    Breakpoints(Vec<f64>),
}

/// How the choice of a cell is written as linear rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum McCormickForm {
    /// Disaggregated (convex-hull) form: copies of `u`, `v`, `w` per cell, scaled by its binary.
    /// Its LP relaxation is the convex hull of the union of cell envelopes.
    #[default]
    Hull,
    /// Each cell's inequalities as indicators of its binary, lowered with bound-derived big-M.
    BigM,
}

/// A bilinear equality `w = u·v`, relaxed by a piecewise McCormick envelope.
///
/// ```
/// use mico_dsl::{Bilinear, Model, VarSpec};
/// let mut m = Model::new("demo");
/// let u = m.add_var(VarSpec::continuous(-1.0, 1.0)).unwrap();
/// let v = m.add_var(VarSpec::continuous(0.0, 2.0)).unwrap();
/// let w = m.add_var(VarSpec::free()).unwrap();
/// let id = m.add(Bilinear::new(w, u, v).pieces(4)).unwrap();
/// // four pieces of width 0.5 over u, v of width 2: error 0.5·2/4
/// assert_eq!(m.envelope(id).unwrap().max_error(), 0.25);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Bilinear {
    /// The product variable.
    pub w: Var,
    /// The partitioned factor.
    pub u: Var,
    /// The other factor.
    pub v: Var,
    /// Pieces over `u`.
    pub partition: Partition,
    /// Also split `v` at zero when its bounds straddle zero (the paper's 2M cells).
    pub split_v_at_zero: bool,
    /// How the cell choice is written.
    pub form: McCormickForm,
    /// Optional name.
    pub name: Option<String>,
    /// Branching priority of the cell binaries (higher first; default 0).
    pub priority: i32,
}

impl Bilinear {
    /// `w = u·v` with plain McCormick (one piece, no binaries) in hull form.
    pub fn new(w: Var, u: Var, v: Var) -> Self {
        Bilinear {
            w,
            u,
            v,
            partition: Partition::Uniform(1),
            split_v_at_zero: false,
            form: McCormickForm::default(),
            name: None,
            priority: 0,
        }
    }

    /// `n` uniform pieces over u's bounds.
    pub fn pieces(mut self, n: usize) -> Self {
        self.partition = Partition::Uniform(n);
        self
    }

    /// Explicit breakpoints over u.
    pub fn breakpoints(mut self, b: impl Into<Vec<f64>>) -> Self {
        self.partition = Partition::Breakpoints(b.into());
        self
    }

    /// Whether to split v at zero as well (doubling the cells when v's range straddles zero).
    pub fn split_v_at_zero(mut self, yes: bool) -> Self {
        self.split_v_at_zero = yes;
        self
    }

    /// How the cell choice is written.
    pub fn form(mut self, form: McCormickForm) -> Self {
        self.form = form;
        self
    }

    /// The same constraint with a name.
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = Some(name.into());
        self
    }

    /// Branching priority of the generated cell binaries (see [`crate::VarSpec::priority`]).
    pub fn priority(mut self, priority: i32) -> Self {
        self.priority = priority;
        self
    }
}

/// One cell `[u_lo, u_hi] × [v_lo, v_hi]` of a piecewise envelope.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    /// Lower end of u.
    pub u_lo: f64,
    /// Upper end of u.
    pub u_hi: f64,
    /// Lower end of v.
    pub v_lo: f64,
    /// Upper end of v.
    pub v_hi: f64,
}

/// One McCormick inequality `w (≥ or ≤) a·u + b·v + c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct McCormickCut {
    /// Coefficient of u.
    pub a: f64,
    /// Coefficient of v.
    pub b: f64,
    /// Constant.
    pub c: f64,
    /// True for `w ≥ …` (an underestimator), false for `w ≤ …`.
    pub lower: bool,
    /// A short label such as `w >= vL*u + uL*v - uL*vL`.
    pub label: &'static str,
}

impl McCormickCut {
    /// How far `(u, v, w)` is from satisfying the cut.
    pub fn violation(&self, u: f64, v: f64, w: f64) -> f64 {
        let rhs = self.a * u + self.b * v + self.c;
        if self.lower {
            (rhs - w).max(0.0)
        } else {
            (w - rhs).max(0.0)
        }
    }
}

impl Cell {
    /// The four McCormick inequalities of this cell.
    pub fn cuts(&self) -> [McCormickCut; 4] {
        let Cell { u_lo, u_hi, v_lo, v_hi } = *self;
        [
            McCormickCut { a: v_lo, b: u_lo, c: -u_lo * v_lo, lower: true, label: "w >= vL*u + uL*v - uL*vL" },
            McCormickCut { a: v_hi, b: u_hi, c: -u_hi * v_hi, lower: true, label: "w >= vU*u + uU*v - uU*vU" },
            McCormickCut { a: v_lo, b: u_hi, c: -u_hi * v_lo, lower: false, label: "w <= vL*u + uU*v - uU*vL" },
            McCormickCut { a: v_hi, b: u_lo, c: -u_lo * v_hi, lower: false, label: "w <= vU*u + uL*v - uL*vU" },
        ]
    }

    /// Largest `|w − u·v|` over this cell's envelope: `(u_hi − u_lo)(v_hi − v_lo)/4`.
    pub fn max_error(&self) -> f64 {
        (self.u_hi - self.u_lo) * (self.v_hi - self.v_lo) / 4.0
    }

    /// How far `(u, v, w)` is from this cell's envelope (box and cuts).
    pub fn violation(&self, u: f64, v: f64, w: f64) -> f64 {
        let boxv = (self.u_lo - u).max(u - self.u_hi).max(self.v_lo - v).max(v - self.v_hi).max(0.0);
        self.cuts().iter().map(|c| c.violation(u, v, w)).fold(boxv, f64::max)
    }
}

/// A piecewise McCormick envelope: a grid of cells over u's and v's breakpoints.
#[derive(Clone, Debug, PartialEq)]
pub struct Envelope {
    /// Breakpoints of u, strictly increasing, first = u's lower bound, last = upper bound.
    pub u_breaks: Vec<f64>,
    /// Breakpoints of v (two entries unless v is split).
    pub v_breaks: Vec<f64>,
}

/// Why an envelope could not be formed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EnvelopeError {
    /// A factor has an infinite or NaN bound.
    #[error("factor bounds must be finite, got [{lo}, {hi}]")]
    InfiniteBound {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// `Uniform(0)`.
    #[error("the number of pieces must be at least 1, got 0")]
    ZeroPieces,
    /// Breakpoints not strictly increasing or not covering the bounds.
    #[error("breakpoints {breaks:?} must be strictly increasing and cover [{lo}, {hi}]")]
    BadBreakpoints {
        /// Given breakpoints.
        breaks: Vec<f64>,
        /// Lower bound to cover.
        lo: f64,
        /// Upper bound to cover.
        hi: f64,
    },
}

impl Envelope {
    /// The envelope for u ∈ `[u_lo, u_hi]`, v ∈ `[v_lo, v_hi]`.
    pub fn new(
        (u_lo, u_hi): (f64, f64),
        (v_lo, v_hi): (f64, f64),
        partition: &Partition,
        split_v_at_zero: bool,
    ) -> Result<Self, EnvelopeError> {
        for (lo, hi) in [(u_lo, u_hi), (v_lo, v_hi)] {
            if !lo.is_finite() || !hi.is_finite() || lo > hi {
                return Err(EnvelopeError::InfiniteBound { lo, hi });
            }
        }
        let u_breaks = match partition {
            Partition::Uniform(0) => return Err(EnvelopeError::ZeroPieces),
            Partition::Uniform(n) => {
                if u_hi > u_lo {
                    // The last breakpoint is u_hi exactly: `u_lo + (u_hi − u_lo)` can round
                    // below it, cutting u = u_hi out of every cell.
                    let mut b: Vec<f64> = (0..*n).map(|k| u_lo + (u_hi - u_lo) * k as f64 / *n as f64).collect();
                    b.push(u_hi);
                    b
                } else {
                    vec![u_lo, u_hi]
                }
            }
            Partition::Breakpoints(b) => {
                let ok = b.len() >= 2
                    && b.windows(2).all(|w| w[0] < w[1])
                    && b.iter().all(|x| x.is_finite())
                    && b[0] <= u_lo
                    && b[b.len() - 1] >= u_hi;
                if !ok {
                    return Err(EnvelopeError::BadBreakpoints { breaks: b.clone(), lo: u_lo, hi: u_hi });
                }
                let mut out = vec![u_lo];
                out.extend(b.iter().copied().filter(|&x| x > u_lo && x < u_hi));
                out.push(u_hi);
                out.dedup();
                if out.len() == 1 {
                    out.push(u_hi);
                }
                out
            }
        };
        let v_breaks =
            if split_v_at_zero && v_lo < 0.0 && v_hi > 0.0 { vec![v_lo, 0.0, v_hi] } else { vec![v_lo, v_hi] };
        Ok(Envelope { u_breaks, v_breaks })
    }

    /// The cells, u-major (cell `i·(nv) + j` spans u piece `i` and v piece `j`).
    pub fn cells(&self) -> Vec<Cell> {
        let mut out = Vec::new();
        for uw in self.u_breaks.windows(2) {
            for vw in self.v_breaks.windows(2) {
                out.push(Cell { u_lo: uw[0], u_hi: uw[1], v_lo: vw[0], v_hi: vw[1] });
            }
        }
        out
    }

    /// Number of cells (binaries when more than one).
    pub fn cell_count(&self) -> usize {
        (self.u_breaks.len() - 1) * (self.v_breaks.len() - 1)
    }

    /// Largest `|w − u·v|` that the envelope allows anywhere on its box.
    pub fn max_error(&self) -> f64 {
        self.cells().iter().map(Cell::max_error).fold(0.0, f64::max)
    }

    /// Largest `|w − u·v|` that the envelope allows at a given `(u, v)`: the error bound of the
    /// cells that contain it (the closed form `min(…)` of the McCormick gap at that point).
    pub fn error_at(&self, u: f64, v: f64) -> f64 {
        self.cells()
            .iter()
            .filter(|c| c.u_lo <= u && u <= c.u_hi && c.v_lo <= v && v <= c.v_hi)
            .map(|c| {
                // over − under at (u, v), over the two active pieces; |w − uv| ≤ max(over − uv, uv − under)
                let cuts = c.cuts();
                let under = cuts[0].a * u + cuts[0].b * v + cuts[0].c;
                let under = under.max(cuts[1].a * u + cuts[1].b * v + cuts[1].c);
                let over = (cuts[2].a * u + cuts[2].b * v + cuts[2].c).min(cuts[3].a * u + cuts[3].b * v + cuts[3].c);
                (over - u * v).max(u * v - under).max(0.0)
            })
            .fold(0.0, f64::max)
    }

    /// How far `(u, v, w)` is from the union of the cells' envelopes (0 when inside one).
    pub fn violation(&self, u: f64, v: f64, w: f64) -> f64 {
        self.cells().iter().map(|c| c.violation(u, v, w)).fold(f64::INFINITY, f64::min)
    }

    /// Splits the u piece that contains `u` at `u` (no-op at an existing breakpoint or outside).
    /// Every refinement keeps the envelope a relaxation of `w = u·v`.
    pub fn split_u_at(&mut self, u: f64) -> bool {
        let lo = self.u_breaks[0];
        let hi = self.u_breaks[self.u_breaks.len() - 1];
        if !(u > lo && u < hi) || self.u_breaks.contains(&u) {
            return false;
        }
        let pos = self.u_breaks.partition_point(|&b| b < u);
        self.u_breaks.insert(pos, u);
        true
    }
}

/// The largest error of the piecewise McCormick envelope of `w = u·v` on the given box with
/// the given partition of u (and split of v at zero).
///
/// ```
/// use mico_dsl::bilinear::{envelope_max_error, Partition};
/// let e1 = envelope_max_error((0.0, 1.0), (0.0, 1.0), &Partition::Uniform(1), false).unwrap();
/// let e4 = envelope_max_error((0.0, 1.0), (0.0, 1.0), &Partition::Uniform(4), false).unwrap();
/// assert_eq!((e1, e4), (0.25, 0.0625));
/// ```
pub fn envelope_max_error(
    u: (f64, f64),
    v: (f64, f64),
    partition: &Partition,
    split_v_at_zero: bool,
) -> Result<f64, EnvelopeError> {
    Ok(Envelope::new(u, v, partition, split_v_at_zero)?.max_error())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_surface_point_is_inside_standard_envelope() {
        // The printed CT8 cuts off (u_k, 1, u_k); the standard inequalities must not.
        let env = Envelope::new((-0.1, 0.1), (0.0, 1.0), &Partition::Uniform(4), false).unwrap();
        for &uk in &env.u_breaks {
            assert!(env.violation(uk, 1.0, uk) < 1e-12, "u_k = {uk}");
        }
    }

    #[test]
    fn split_v_doubles_cells_only_when_straddling() {
        let a = Envelope::new((0.0, 1.0), (-1.0, 1.0), &Partition::Uniform(3), true).unwrap();
        assert_eq!(a.cell_count(), 6);
        let b = Envelope::new((0.0, 1.0), (0.5, 1.0), &Partition::Uniform(3), true).unwrap();
        assert_eq!(b.cell_count(), 3);
    }

    #[test]
    fn bad_breakpoints_are_rejected() {
        let e = Envelope::new((0.0, 1.0), (0.0, 1.0), &Partition::Breakpoints(vec![0.0, 0.5]), false);
        assert!(matches!(e, Err(EnvelopeError::BadBreakpoints { .. })));
        let e = Envelope::new((0.0, f64::INFINITY), (0.0, 1.0), &Partition::Uniform(2), false);
        assert!(matches!(e, Err(EnvelopeError::InfiniteBound { .. })));
    }
}
