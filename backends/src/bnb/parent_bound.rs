//! The parent's dual bound over a child's box: a bound on each child before its relaxation.
//!
//! A node's bound comes from multipliers `z` by weak duality ([`super::bound`]): for every `x`
//! that satisfies the model rows and cones, `f(x) ≥ K + rᵀx`, where `r` is the reduced-cost
//! residual and `K` collects the rest. Over the node's box that gives the node's bound
//! `K + Σ_j min(r_j l_j, r_j u_j)`. The inequality itself does not depend on the box: over a
//! child's box `[l', u']` the same multipliers give `K + Σ_j min(r_j l'_j, r_j u'_j)`, a valid
//! bound on the child. After the child's branching change has been propagated, columns other
//! than the branched one have narrowed too, so this bound can reach the incumbent where the
//! parent's reduced-cost tightening (one column at a time, without propagation) did not: the
//! child then closes without its relaxation. On the planner's 2-finger block pivot 7 of its 43
//! nodes close so, the siblings of the plunge through the McCormick cells
//! ([`crate::BnbSettings::parent_dual_bounds`]; BENCHMARKS.md, "The parent's dual bound").

/// The affine minorant `K + rᵀx` of a node's objective (over its rows and cones), kept for its
/// children.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ParentBound {
    /// `K`.
    constant: f64,
    /// `(column, r_j)` for every nonzero reduced cost the node's bound used.
    terms: Vec<(usize, f64)>,
}

/// Slack on the bound, relative to the magnitude of the terms summed into it: `K` is recovered
/// by subtracting the box terms from the node's bound, so the child's sum carries the rounding
/// of both sums (far below this).
const ROUNDING: f64 = 1e-9;

impl ParentBound {
    /// The minorant behind the node's bound `bound`, which [`super::bound::dual_bound`]
    /// computed over the box `lb`/`ub` with the reduced costs `reduced_costs`; `None` when the
    /// bound is not finite or no reduced costs came with it.
    pub fn from_node(bound: f64, reduced_costs: &[f64], lb: &[f64], ub: &[f64]) -> Option<Self> {
        if !bound.is_finite() || reduced_costs.is_empty() {
            return None;
        }
        let mut constant = bound;
        let mut terms = Vec::new();
        for (j, &r) in reduced_costs.iter().enumerate() {
            if r == 0.0 {
                continue;
            }
            // the side the bound used is finite (a column with an infinite needed side has a
            // zero reduced cost in `reduced_costs`)
            let t = (r * lb[j]).min(r * ub[j]);
            if !t.is_finite() {
                return None;
            }
            constant -= t;
            terms.push((j, r));
        }
        constant.is_finite().then_some(ParentBound { constant, terms })
    }

    /// The bound over the box `lb`/`ub` (a child's, after propagation), `−∞` when a needed side
    /// is infinite.
    pub fn over(&self, lb: &[f64], ub: &[f64]) -> f64 {
        let mut value = self.constant;
        let mut magnitude = self.constant.abs();
        for &(j, r) in &self.terms {
            let t = (r * lb[j]).min(r * ub[j]);
            value += t;
            magnitude += t.abs();
        }
        if value.is_finite() {
            value - ROUNDING * magnitude
        } else {
            f64::NEG_INFINITY
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn over_the_node_s_own_box_it_gives_the_node_s_bound() {
        let (lb, ub) = (vec![0.0, -1.0, 0.0], vec![1.0, 2.0, 5.0]);
        let r = [2.0, -0.5, 0.0];
        // bound = K + min(0, 2) + min(0.5, -1) = K - 1 with K = 3
        let pb = ParentBound::from_node(2.0, &r, &lb, &ub).unwrap();
        assert!((pb.over(&lb, &ub) - 2.0).abs() < 1e-8);
        // a child with column 0 at 1 and column 1 at most 0: K + 2 + 0 = 5
        let v = pb.over(&[1.0, -1.0, 0.0], &[1.0, 0.0, 5.0]);
        assert!((v - 5.0).abs() < 1e-8 && v <= 5.0, "{v}");
    }

    #[test]
    fn no_bound_without_reduced_costs_or_with_an_infinite_side() {
        assert_eq!(ParentBound::from_node(f64::NEG_INFINITY, &[1.0], &[0.0], &[1.0]), None);
        assert_eq!(ParentBound::from_node(1.0, &[], &[], &[]), None);
        assert_eq!(ParentBound::from_node(1.0, &[1.0], &[f64::NEG_INFINITY], &[1.0]), None);
        let pb = ParentBound::from_node(1.0, &[1.0], &[0.0], &[1.0]).unwrap();
        assert_eq!(pb.over(&[f64::NEG_INFINITY], &[1.0]), f64::NEG_INFINITY);
    }
}
