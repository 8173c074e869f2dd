//! The node store and node selection.
//!
//! A node is the root box narrowed by the bound changes on its path; the path is a persistent
//! list shared with its ancestors ([`PathNode`]), so a node costs O(1) memory whatever its depth.
//!
//! Selection ([`NodeSelection`]):
//! - [`NodeSelection::DepthThenBestBound`]: a stack (depth-first, the preferred child first)
//!   until the first incumbent; then every open node moves to a best-bound heap and the search
//!   *plunges*: after a node is branched, its preferred child is processed next as long as its
//!   bound is in the better half of `[global bound, incumbent]` and the plunge is shorter than
//!   [`MAX_PLUNGE`]; its siblings go to the heap.
//! - [`NodeSelection::BestBound`]: always the open node with the smallest bound.
//!
//! Ties break on depth (deeper first) and then on creation order, so selection is
//! deterministic.

use super::parent_bound::ParentBound;
use crate::options::NodeSelection;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::sync::Arc;

/// Longest plunge (consecutive child selections) before returning to the heap.
pub(crate) const MAX_PLUNGE: u32 = 64;

/// A change of one column's bounds (intersected with what is already there).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BoundChange {
    /// Column.
    pub col: usize,
    /// New lower bound.
    pub lb: f64,
    /// New upper bound.
    pub ub: f64,
}

/// One step of a node's path: the changes made by one branching, and the rest of the path.
#[derive(Debug)]
pub(crate) struct PathNode {
    changes: Vec<BoundChange>,
    parent: Option<Arc<PathNode>>,
}

impl Drop for PathNode {
    // Iterative, so that dropping a very deep path cannot overflow the stack.
    fn drop(&mut self) {
        let mut next = self.parent.take();
        while let Some(arc) = next {
            match Arc::try_unwrap(arc) {
                Ok(mut node) => next = node.parent.take(),
                Err(_) => break,
            }
        }
    }
}

/// What the branching that created a node did (for pseudocost updates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BranchInfo {
    /// Branched column.
    pub col: usize,
    /// Up branch (`x ≥ ⌈v⌉`) or down branch.
    pub up: bool,
    /// Distance the branch moved the column (`v − ⌊v⌋` down, `⌈v⌉ − v` up).
    pub dist: f64,
    /// The parent's own bound.
    pub parent_bound: f64,
}

/// An open node.
#[derive(Clone, Debug)]
pub(crate) struct Node {
    /// Creation order (unique).
    pub id: u64,
    /// Depth (root 0).
    pub depth: u32,
    /// A valid lower bound on the node's optimum (minimisation form).
    pub bound: f64,
    /// Bound changes from the root box.
    pub path: Option<Arc<PathNode>>,
    /// The branching that created the node.
    pub branch: Option<BranchInfo>,
    /// Length of the plunge that led here (0 when taken from the heap).
    pub plunge: u32,
    /// The parent's dual bound, to bound the node over its own box before its relaxation
    /// ([`crate::BnbSettings::parent_dual_bounds`]; shared by the siblings).
    pub parent_bound: Option<Arc<ParentBound>>,
}

impl Node {
    /// The root node.
    pub fn root() -> Self {
        Node { id: 0, depth: 0, bound: f64::NEG_INFINITY, path: None, branch: None, plunge: 0, parent_bound: None }
    }

    /// A child with `changes` on top of this node's path (and no parent bound: see
    /// [`Node::parent_bound`]).
    pub fn child(&self, id: u64, changes: Vec<BoundChange>, bound: f64, branch: Option<BranchInfo>) -> Node {
        Node {
            id,
            depth: self.depth + 1,
            bound: bound.max(self.bound),
            path: Some(Arc::new(PathNode { changes, parent: self.path.clone() })),
            branch,
            plunge: 0,
            parent_bound: None,
        }
    }

    /// Intersects `lb`/`ub` with the path's changes; returns the changed columns, or `None` when
    /// a column's bounds cross.
    pub fn apply(&self, lb: &mut [f64], ub: &mut [f64], changed: &mut Vec<usize>) -> Option<()> {
        changed.clear();
        let mut at = self.path.as_deref();
        while let Some(step) = at {
            for c in &step.changes {
                if c.lb > lb[c.col] {
                    lb[c.col] = c.lb;
                    changed.push(c.col);
                }
                if c.ub < ub[c.col] {
                    ub[c.col] = c.ub;
                    changed.push(c.col);
                }
                if lb[c.col] > ub[c.col] {
                    return None;
                }
            }
            at = step.parent.as_deref();
        }
        changed.sort_unstable();
        changed.dedup();
        Some(())
    }
}

/// Heap entry ordered so that `BinaryHeap` pops the smallest bound, then the deepest node,
/// then the oldest.
struct Entry(Node);

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.bound.total_cmp(&self.0.bound).then(self.0.depth.cmp(&other.0.depth)).then(other.0.id.cmp(&self.0.id))
    }
}

/// The open nodes.
pub(crate) struct Tree {
    selection: NodeSelection,
    heap: BinaryHeap<Entry>,
    stack: Vec<Node>,
    plunge: Option<Node>,
    depth_first: bool,
}

impl Tree {
    /// An empty tree with a selection rule.
    pub fn new(selection: NodeSelection) -> Self {
        Tree {
            selection,
            heap: BinaryHeap::new(),
            stack: Vec::new(),
            plunge: None,
            depth_first: selection == NodeSelection::DepthThenBestBound,
        }
    }

    /// Number of open nodes.
    pub fn len(&self) -> usize {
        self.heap.len() + self.stack.len() + usize::from(self.plunge.is_some())
    }

    /// True when no node is open.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Smallest bound over the open nodes (`+inf` when empty).
    pub fn min_bound(&self) -> f64 {
        let mut m = self.heap.peek().map_or(f64::INFINITY, |e| e.0.bound);
        for n in self.stack.iter().chain(self.plunge.iter()) {
            m = m.min(n.bound);
        }
        m
    }

    /// Called when the first incumbent is found: leaves the depth-first phase.
    pub fn incumbent_found(&mut self) {
        if self.depth_first {
            self.depth_first = false;
            for n in self.stack.drain(..) {
                self.heap.push(Entry(n));
            }
        }
    }

    /// Adds a node (a returned, unevaluated node or a child not plunged into).
    pub fn push(&mut self, node: Node) {
        if self.depth_first {
            self.stack.push(node);
        } else {
            self.heap.push(Entry(node));
        }
    }

    /// Adds the children of a branched node, the preferred one first in `children`.
    /// `global` and `incumbent` decide whether to plunge into the preferred child.
    pub fn push_children(&mut self, mut children: Vec<Node>, global: f64, incumbent: Option<f64>, parent_plunge: u32) {
        if children.is_empty() {
            return;
        }
        if self.depth_first {
            // preferred child on top of the stack
            while let Some(c) = children.pop() {
                self.stack.push(c);
            }
            return;
        }
        let plunging = self.selection == NodeSelection::DepthThenBestBound;
        if plunging && self.plunge.is_none() && parent_plunge < MAX_PLUNGE {
            let first = &children[0];
            let ok = match incumbent {
                Some(inc) if global.is_finite() => first.bound <= global + 0.5 * (inc - global),
                _ => true,
            };
            if ok {
                let mut c = children.remove(0);
                c.plunge = parent_plunge + 1;
                self.plunge = Some(c);
            }
        }
        for c in children {
            self.heap.push(Entry(c));
        }
    }

    /// Takes up to `k` nodes to evaluate: the plunge child first, then by the rule.
    pub fn pop_batch(&mut self, k: usize) -> Vec<Node> {
        let mut out = Vec::with_capacity(k);
        if let Some(n) = self.plunge.take() {
            out.push(n);
        }
        while out.len() < k {
            let next = if self.depth_first { self.stack.pop() } else { self.heap.pop().map(|e| e.0) };
            match next {
                Some(n) => out.push(n),
                None => break,
            }
        }
        out
    }

    /// Removes and returns every open node whose bound is at least `cutoff`.
    pub fn prune(&mut self, cutoff: f64) -> Vec<Node> {
        let mut pruned = Vec::new();
        let stack = std::mem::take(&mut self.stack);
        for n in stack {
            if n.bound >= cutoff {
                pruned.push(n);
            } else {
                self.stack.push(n);
            }
        }
        if self.heap.iter().any(|e| e.0.bound >= cutoff) {
            let heap = std::mem::take(&mut self.heap);
            for e in heap.into_vec() {
                if e.0.bound >= cutoff {
                    pruned.push(e.0);
                } else {
                    self.heap.push(e);
                }
            }
        }
        if self.plunge.as_ref().is_some_and(|n| n.bound >= cutoff) {
            pruned.extend(self.plunge.take());
        }
        pruned
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(id: u64, bound: f64, depth: u32) -> Node {
        Node { id, depth, bound, path: None, branch: None, plunge: 0, parent_bound: None }
    }

    #[test]
    fn best_bound_pops_smallest_then_deepest() {
        let mut t = Tree::new(NodeSelection::BestBound);
        t.push(node(1, 3.0, 1));
        t.push(node(2, 1.0, 1));
        t.push(node(3, 1.0, 4));
        t.push(node(4, 2.0, 2));
        let ids: Vec<u64> = (0..4).flat_map(|_| t.pop_batch(1)).map(|n| n.id).collect();
        assert_eq!(ids, vec![3, 2, 4, 1]);
    }

    #[test]
    fn depth_first_until_incumbent_then_plunge() {
        let mut t = Tree::new(NodeSelection::DepthThenBestBound);
        let root = Node::root();
        let a = root.child(1, vec![BoundChange { col: 0, lb: 1.0, ub: 1.0 }], 0.0, None);
        let b = root.child(2, vec![BoundChange { col: 0, lb: 0.0, ub: 0.0 }], 0.0, None);
        t.push_children(vec![a, b], 0.0, None, 0);
        assert_eq!(t.pop_batch(1)[0].id, 1);
        t.incumbent_found();
        let c = node(3, 0.5, 2);
        let d = node(4, 0.7, 2);
        t.push_children(vec![c, d], 0.0, Some(2.0), 0);
        // plunge into the preferred child even though node 2 has a smaller bound
        assert_eq!(t.pop_batch(1)[0].id, 3);
        assert_eq!(t.pop_batch(1)[0].id, 2);
        assert_eq!(t.len(), 1);
        assert_eq!(t.prune(0.6).len(), 1);
        assert!(t.is_empty());
    }

    #[test]
    fn paths_apply_and_detect_crossing() {
        let root = Node::root();
        let a = root.child(1, vec![BoundChange { col: 0, lb: 0.0, ub: 2.0 }], 0.0, None);
        let b = a.child(
            2,
            vec![BoundChange { col: 0, lb: 1.0, ub: 5.0 }, BoundChange { col: 1, lb: -1.0, ub: 0.0 }],
            0.0,
            None,
        );
        let (mut lb, mut ub) = (vec![-10.0, -10.0], vec![10.0, 10.0]);
        let mut changed = Vec::new();
        assert!(b.apply(&mut lb, &mut ub, &mut changed).is_some());
        assert_eq!((lb, ub, changed.clone()), (vec![1.0, -1.0], vec![2.0, 0.0], vec![0, 1]));
        let c = b.child(3, vec![BoundChange { col: 0, lb: 3.0, ub: 3.0 }], 0.0, None);
        let (mut lb, mut ub) = (vec![-10.0, -10.0], vec![10.0, 10.0]);
        assert!(c.apply(&mut lb, &mut ub, &mut changed).is_none());
    }
}
