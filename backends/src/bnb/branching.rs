//! Branching rules ([`Branching`]) and pseudocosts.
//!
//! - **Most fractional**: the integer column whose relaxation value is farthest from an integer.
//! - **Pseudocost**: per column and direction, the average bound gain per unit of distance
//!   (`(child bound − parent bound) / distance`), learnt from every evaluated child. A column
//!   not yet observed in both directions is *strong-branched* first (both children solved,
//!   capped at [`crate::BnbSettings::strong_branching_candidates`] columns per node, most
//!   fractional first), which initialises its pseudocosts and gives the children's bounds. A
//!   child stopped at its iteration cap whose bound does not reach the node's records nothing
//!   ([`ChildEval::Uninformative`]): a gain of 0 would mark the column observed. The
//!   score is the product rule `max(Δ⁻, ε)·max(Δ⁺, ε)` of the estimated gains; a column with an
//!   infeasible strong-branching child wins outright.
//! - **SOS1 groups**: among exactly-one / at-most-one groups whose relaxation spreads weight over
//!   two or more open members, the one holding the most fractional member (ties: the first);
//!   its open members (in
//!   group order) are split where the cumulative weight crosses half (each half keeping some
//!   weight); one child fixes the first half to 0, the other the second half. Columns outside
//!   any fractional group are branched most-fractional.
//!
//! With [`mico_dsl::StandardForm::priorities`] given, only candidates of the highest priority
//! present are considered (a group counts with its members' highest priority).
//!
//! When no column is fractional but some integer column is still open (a numerically
//! integral point whose completion did not close the node), the first open column of highest
//! priority is split at its rounded value so that both children are non-empty.

use super::problem::Problem;
use super::tree::{BoundChange, BranchInfo};
use crate::options::Branching;

/// One observed gain per unit distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Observation {
    /// Column.
    pub col: usize,
    /// Up direction.
    pub up: bool,
    /// Gain per unit distance (≥ 0).
    pub per_unit: f64,
}

/// Pseudocost sums and counts per column and direction.
#[derive(Clone, Debug)]
pub(crate) struct Pseudocosts {
    sum: [Vec<f64>; 2],
    count: [Vec<u32>; 2],
    total: [f64; 2],
    total_count: [u64; 2],
}

impl Pseudocosts {
    /// No observations over `n` columns.
    pub fn new(n: usize) -> Self {
        Pseudocosts {
            sum: [vec![0.0; n], vec![0.0; n]],
            count: [vec![0; n], vec![0; n]],
            total: [0.0; 2],
            total_count: [0; 2],
        }
    }

    /// Records an observation.
    pub fn observe(&mut self, o: &Observation) {
        if !o.per_unit.is_finite() || o.per_unit < 0.0 {
            return;
        }
        let d = usize::from(o.up);
        self.sum[d][o.col] += o.per_unit;
        self.count[d][o.col] += 1;
        self.total[d] += o.per_unit;
        self.total_count[d] += 1;
    }

    /// True when the column was observed in both directions.
    pub fn initialised(&self, col: usize) -> bool {
        self.count[0][col] > 0 && self.count[1][col] > 0
    }

    /// Average gain per unit for a column and direction (the global average, or 1, when none).
    pub fn per_unit(&self, col: usize, up: bool) -> f64 {
        let d = usize::from(up);
        if self.count[d][col] > 0 {
            self.sum[d][col] / f64::from(self.count[d][col])
        } else if self.total_count[d] > 0 {
            self.total[d] / self.total_count[d] as f64
        } else {
            1.0
        }
    }
}

/// Product score of two estimated gains.
pub(crate) fn product_score(down: f64, up: f64) -> f64 {
    const EPS: f64 = 1e-6;
    down.max(EPS) * up.max(EPS)
}

/// What a strong-branching child turned out to be.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum ChildEval {
    /// Proven infeasible.
    Infeasible,
    /// A valid bound (possibly `−inf`).
    Bound(f64),
    /// A valid bound from a solve stopped at its iteration cap that does not reach the node's
    /// own: no evidence of the child's gain, so no pseudocost observation (a gain of 0 would
    /// mark the column observed).
    Uninformative(f64),
    /// Not evaluated (time limit).
    Unknown,
}

/// One child of a branching: its bound changes, a known bound, and pseudocost bookkeeping.
#[derive(Clone, Debug)]
pub(crate) struct ChildSpec {
    /// Bound changes on top of the parent's path.
    pub changes: Vec<BoundChange>,
    /// A valid bound known for the child already (`−inf` when none), `+inf` when proven
    /// infeasible by strong branching.
    pub bound: f64,
    /// For pseudocost updates.
    pub branch: Option<BranchInfo>,
}

/// Everything a rule needs about the node.
pub(crate) struct NodeView<'a> {
    /// Problem.
    pub p: &'a Problem,
    /// Relaxation point (finite, clipped to the box) or `None` when unusable.
    pub x: Option<&'a [f64]>,
    /// Node box (after propagation).
    pub lb: &'a [f64],
    /// Node box (after propagation).
    pub ub: &'a [f64],
    /// The node's own bound.
    pub bound: f64,
    /// Integrality tolerance.
    pub int_tol: f64,
}

impl NodeView<'_> {
    fn open(&self, j: usize) -> bool {
        self.lb[j] < self.ub[j]
    }

    fn frac(&self, j: usize) -> f64 {
        match self.x {
            Some(x) => {
                let f = x[j] - x[j].floor();
                f.min(1.0 - f)
            }
            None => 0.0,
        }
    }

    /// Fractional open integer columns, restricted to the highest priority present.
    fn fractional(&self) -> Vec<usize> {
        let cands: Vec<usize> =
            self.p.int_cols.iter().copied().filter(|&j| self.open(j) && self.frac(j) > self.int_tol).collect();
        self.top_priority(cands)
    }

    fn top_priority(&self, cands: Vec<usize>) -> Vec<usize> {
        if self.p.priority.is_empty() || cands.is_empty() {
            return cands;
        }
        let top = cands.iter().map(|&j| self.p.priority[j]).max().unwrap_or(0);
        cands.into_iter().filter(|&j| self.p.priority[j] == top).collect()
    }
}

/// The two children of a column branch at value `v` (preferred first: the rounding direction).
pub(crate) fn column_children(view: &NodeView, col: usize, v: f64, bounds: [f64; 2]) -> Vec<ChildSpec> {
    let (lo, hi) = (view.lb[col], view.ub[col]);
    let mut fl = v.floor();
    let integral = (v - v.round()).abs() <= view.int_tol;
    if integral {
        // split an integral value so that both sides are non-empty
        let r = v.round().max(lo).min(hi);
        fl = if r >= hi { r - 1.0 } else { r };
    }
    let down = ChildSpec {
        changes: vec![BoundChange { col, lb: f64::NEG_INFINITY, ub: fl }],
        bound: bounds[0],
        branch: (!integral).then_some(BranchInfo { col, up: false, dist: v - fl, parent_bound: view.bound }),
    };
    let up = ChildSpec {
        changes: vec![BoundChange { col, lb: fl + 1.0, ub: f64::INFINITY }],
        bound: bounds[1],
        branch: (!integral).then_some(BranchInfo { col, up: true, dist: fl + 1.0 - v, parent_bound: view.bound }),
    };
    if v - fl >= 0.5 {
        vec![up, down]
    } else {
        vec![down, up]
    }
}

/// Most-fractional choice among `cands` (ties: lowest column).
fn most_fractional(view: &NodeView, cands: &[usize]) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for &j in cands {
        let f = view.frac(j);
        if best.is_none_or(|b| f > b.1) {
            best = Some((j, f));
        }
    }
    best.map(|b| b.0)
}

/// The fallback when nothing is fractional: the first open integer column of top priority.
fn fallback(view: &NodeView) -> Option<Vec<ChildSpec>> {
    let open: Vec<usize> = view.p.int_cols.iter().copied().filter(|&j| view.open(j)).collect();
    let open = view.top_priority(open);
    let j = *open.first()?;
    let v = view.x.map_or(view.lb[j], |x| x[j]);
    let v = if v.is_finite() { v.round().max(view.lb[j]).min(view.ub[j]) } else { view.lb[j] };
    let v = if v.is_finite() { v } else { 0.0 };
    Some(column_children(view, j, v, [f64::NEG_INFINITY; 2]))
}

/// The SOS1 group split of the module documentation, if some group is fractional.
fn group_children(view: &NodeView) -> Option<Vec<ChildSpec>> {
    let x = view.x?;
    let p = view.p;
    let top = if p.priority.is_empty() { None } else { view.fractional().first().map(|&j| p.priority[j]) };
    let mut best: Option<(usize, f64)> = None;
    for (g, s) in p.groups.iter().enumerate() {
        if let Some(t) = top {
            if !s.cols.iter().any(|&j| p.priority[j] == t && view.frac(j) > view.int_tol) {
                continue;
            }
        }
        let mut massive = 0usize;
        let mut fmax = 0.0f64;
        for &j in &s.cols {
            let w = x[j].clamp(0.0, 1.0);
            if view.open(j) && w > view.int_tol {
                massive += 1;
                fmax = fmax.max(view.frac(j));
            }
        }
        if massive < 2 {
            continue;
        }
        let score = fmax;
        if best.is_none_or(|b| score > b.1) {
            best = Some((g, score));
        }
    }
    let (g, _) = best?;
    let open: Vec<usize> = p.groups[g].cols.iter().copied().filter(|&j| view.open(j)).collect();
    let w: Vec<f64> = open.iter().map(|&j| x[j].clamp(0.0, 1.0)).collect();
    let total: f64 = w.iter().sum();
    let first_mass = w.iter().position(|&v| v > view.int_tol)?;
    let last_mass = w.iter().rposition(|&v| v > view.int_tol)?;
    let mut cum = 0.0;
    let mut split = first_mass;
    for (k, &v) in w.iter().enumerate() {
        cum += v;
        if cum >= 0.5 * total {
            split = k;
            break;
        }
    }
    let split = split.clamp(first_mass, last_mass - 1);
    let zero = |cols: &[usize]| cols.iter().map(|&j| BoundChange { col: j, lb: f64::NEG_INFINITY, ub: 0.0 }).collect();
    let (a, b) = open.split_at(split + 1);
    let mass_a: f64 = w[..=split].iter().sum();
    let kill_a = ChildSpec { changes: zero(a), bound: f64::NEG_INFINITY, branch: None };
    let kill_b = ChildSpec { changes: zero(b), bound: f64::NEG_INFINITY, branch: None };
    // prefer keeping the heavier half
    Some(if mass_a >= total - mass_a { vec![kill_b, kill_a] } else { vec![kill_a, kill_b] })
}

/// Result of choosing a branching.
pub(crate) struct Choice {
    /// The children, preferred first (empty when every integer column is fixed).
    pub children: Vec<ChildSpec>,
    /// Pseudocost observations made by strong branching.
    pub observations: Vec<Observation>,
    /// Strong-branching children evaluated.
    pub strong_evals: u32,
}

/// Chooses how to branch at a node. `strong(col, v, up)` evaluates one strong-branching child.
pub(crate) fn choose(
    rule: Branching,
    view: &NodeView,
    pc: &Pseudocosts,
    strong_cap: usize,
    strong: &mut dyn FnMut(usize, f64, bool) -> ChildEval,
) -> Choice {
    let mut choice = Choice { children: Vec::new(), observations: Vec::new(), strong_evals: 0 };
    let cands = view.fractional();
    let x = match view.x {
        Some(x) if !cands.is_empty() => x,
        _ => {
            choice.children = fallback(view).unwrap_or_default();
            return choice;
        }
    };
    match rule {
        Branching::MostFractional => {
            if let Some(j) = most_fractional(view, &cands) {
                choice.children = column_children(view, j, x[j], [f64::NEG_INFINITY; 2]);
            }
        }
        Branching::Sos1Groups => {
            if let Some(children) = group_children(view) {
                choice.children = children;
            } else if let Some(j) = most_fractional(view, &cands) {
                choice.children = column_children(view, j, x[j], [f64::NEG_INFINITY; 2]);
            }
        }
        Branching::Pseudocost => {
            // strong-branch uninitialised candidates, most fractional first
            let mut uninit: Vec<usize> = cands.iter().copied().filter(|&j| !pc.initialised(j)).collect();
            uninit.sort_by(|&a, &b| view.frac(b).total_cmp(&view.frac(a)).then(a.cmp(&b)));
            uninit.truncate(strong_cap);
            let mut sb: Vec<(usize, [f64; 2])> = Vec::new();
            let mut best: Option<(usize, f64, [f64; 2])> = None;
            for &j in &uninit {
                let v = x[j];
                let f = v - v.floor();
                let mut bounds = [f64::NEG_INFINITY; 2];
                let mut infeasible_child = false;
                let mut stopped = false;
                for (d, up) in [(0usize, false), (1usize, true)] {
                    choice.strong_evals += 1;
                    match strong(j, v, up) {
                        ChildEval::Infeasible => {
                            bounds[d] = f64::INFINITY;
                            infeasible_child = true;
                        }
                        ChildEval::Bound(b) => {
                            bounds[d] = b;
                            if b.is_finite() && view.bound.is_finite() {
                                let dist = if up { 1.0 - f } else { f };
                                choice.observations.push(Observation {
                                    col: j,
                                    up,
                                    per_unit: (b - view.bound).max(0.0) / dist,
                                });
                            }
                        }
                        ChildEval::Uninformative(b) => bounds[d] = b,
                        ChildEval::Unknown => stopped = true,
                    }
                }
                if infeasible_child {
                    best = Some((j, f64::INFINITY, bounds));
                    break;
                }
                if stopped {
                    break;
                }
                sb.push((j, bounds));
            }
            if best.is_none() {
                for &j in &cands {
                    let f = x[j] - x[j].floor();
                    let known = sb.iter().find(|e| e.0 == j).map(|e| e.1);
                    let (gd, gu) = match known {
                        Some(b) if b[0].is_finite() && b[1].is_finite() && view.bound.is_finite() => {
                            ((b[0] - view.bound).max(0.0), (b[1] - view.bound).max(0.0))
                        }
                        _ => (pc.per_unit(j, false) * f, pc.per_unit(j, true) * (1.0 - f)),
                    };
                    let s = product_score(gd, gu);
                    if best.as_ref().is_none_or(|b| s > b.1) {
                        best = Some((j, s, known.unwrap_or([f64::NEG_INFINITY; 2])));
                    }
                }
            }
            if let Some((j, _, bounds)) = best {
                choice.children = column_children(view, j, x[j], bounds);
            }
        }
    }
    if choice.children.is_empty() {
        choice.children = fallback(view).unwrap_or_default();
    }
    choice
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bnb::problem::Sos;

    #[test]
    fn most_fractional_prefers_the_rounding_direction() {
        let p = Problem::binaries_for_tests(3, vec![], vec![]);
        let x = [0.1, 0.6, 1.0];
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        let view = NodeView { p: &p, x: Some(&x), lb: &lb, ub: &ub, bound: 0.0, int_tol: 1e-6 };
        let c = choose(Branching::MostFractional, &view, &Pseudocosts::new(3), 0, &mut |_, _, _| ChildEval::Unknown);
        assert_eq!(c.children.len(), 2);
        assert_eq!(c.children[0].changes, vec![BoundChange { col: 1, lb: 1.0, ub: f64::INFINITY }]);
    }

    #[test]
    fn groups_split_by_weight_and_keep_mass_on_both_sides() {
        let p = Problem::binaries_for_tests(4, vec![], vec![Sos { cols: vec![0, 1, 2, 3], exactly_one: true }]);
        let x = [0.5, 0.0, 0.0, 0.5];
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        let view = NodeView { p: &p, x: Some(&x), lb: &lb, ub: &ub, bound: 0.0, int_tol: 1e-6 };
        let c = choose(Branching::Sos1Groups, &view, &Pseudocosts::new(4), 0, &mut |_, _, _| ChildEval::Unknown);
        let cols: Vec<Vec<usize>> = c.children.iter().map(|ch| ch.changes.iter().map(|b| b.col).collect()).collect();
        assert_eq!(cols, vec![vec![1, 2, 3], vec![0]]);
    }

    #[test]
    fn integral_open_column_is_split_nonempty() {
        let p = Problem::binaries_for_tests(1, vec![], vec![]);
        let x = [1.0];
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        let view = NodeView { p: &p, x: Some(&x), lb: &lb, ub: &ub, bound: 0.0, int_tol: 1e-6 };
        let c = choose(Branching::Pseudocost, &view, &Pseudocosts::new(1), 4, &mut |_, _, _| ChildEval::Unknown);
        let mut sides: Vec<(f64, f64)> = c.children.iter().map(|ch| (ch.changes[0].lb, ch.changes[0].ub)).collect();
        sides.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_eq!(sides, vec![(f64::NEG_INFINITY, 0.0), (1.0, f64::INFINITY)]);
    }

    #[test]
    fn strong_branching_initialises_pseudocosts() {
        let p = Problem::binaries_for_tests(2, vec![], vec![]);
        let x = [0.5, 0.3];
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        let view = NodeView { p: &p, x: Some(&x), lb: &lb, ub: &ub, bound: 1.0, int_tol: 1e-6 };
        // column 1 has large gains both ways
        let mut f = |j: usize, _v: f64, up: bool| {
            ChildEval::Bound(if j == 1 {
                5.0
            } else if up {
                1.1
            } else {
                4.0
            })
        };
        let c = choose(Branching::Pseudocost, &view, &Pseudocosts::new(2), 8, &mut f);
        assert_eq!(c.children[0].changes[0].col, 1);
        assert_eq!(c.observations.len(), 4);
        assert_eq!(c.children.iter().map(|ch| ch.bound).collect::<Vec<_>>(), vec![5.0, 5.0]);
    }

    #[test]
    fn uninformative_children_record_no_pseudocost_but_keep_their_bound() {
        let p = Problem::binaries_for_tests(2, vec![], vec![]);
        let x = [0.5, 0.3];
        let (lb, ub) = (p.lb.clone(), p.ub.clone());
        let view = NodeView { p: &p, x: Some(&x), lb: &lb, ub: &ub, bound: 1.0, int_tol: 1e-6 };
        // column 0's down child and both of column 1's stopped at their cap below the node
        let mut f = |j: usize, _v: f64, up: bool| {
            if j == 0 && up {
                ChildEval::Bound(3.0)
            } else {
                ChildEval::Uninformative(1.0)
            }
        };
        let c = choose(Branching::Pseudocost, &view, &Pseudocosts::new(2), 8, &mut f);
        assert_eq!(c.observations, vec![Observation { col: 0, up: true, per_unit: 2.0 / 0.5 }]);
        let mut pc = Pseudocosts::new(2);
        for o in &c.observations {
            pc.observe(o);
        }
        assert!(!pc.initialised(0) && !pc.initialised(1), "no column is observed both ways");
        // the children still carry a valid bound: the measured one, or the node's
        // column 0 has the one measured gain, so it is chosen
        assert_eq!(c.children[0].changes[0].col, 0);
        let mut bounds: Vec<f64> = c.children.iter().map(|ch| ch.bound).collect();
        bounds.sort_by(f64::total_cmp);
        assert_eq!(bounds, vec![1.0, 3.0]);
    }
}
