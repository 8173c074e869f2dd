//! Validity of the dual bounds: at every node of small instances (every partial assignment of
//! the binaries is a node a binary branch-and-bound can create) the node relaxation's bound is
//! at most the node's true optimum, computed by enumerating the node's subtree with Clarabel;
//! a node the relaxation calls infeasible has no feasible assignment; and across random
//! instances the root bound is at most the optimum.
#![cfg(feature = "clarabel")]

use crate::bnb_common::{enumerate, enumerate_box, random_instance};
use mico_backends::bnb::{NodeRelaxation, NodeStatus};
use mico_dsl::{lower, LowerOptions, StandardForm};

fn slack(v: f64) -> f64 {
    1e-7 * v.abs().max(1.0)
}

/// Node `code` of a binary tree over the integer columns `ints`: digit `k` of `code` in base 3
/// leaves column `ints[k]` open (0), fixes it at 0 (1) or at 1 (2).
fn node_box(code: usize, ints: &[usize], lb0: &[f64], ub0: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (mut lb, mut ub) = (lb0.to_vec(), ub0.to_vec());
    let mut c = code;
    for &j in ints {
        match c % 3 {
            0 => {}
            1 => ub[j] = ub[j].min(0.0),
            _ => lb[j] = lb[j].max(1.0),
        }
        c /= 3;
    }
    (lb, ub)
}

/// Calls `visit(seed, code, form, relax, lb, ub, ints)` at every node box (crossing boxes left
/// out) of the random instances `base + seed` for `seed` in `seeds`, with `2 + seed % spread`
/// binaries and 2 continuous columns, one relaxation per instance.
#[allow(clippy::type_complexity)]
fn for_each_node(
    seeds: std::ops::Range<u64>,
    base: u64,
    spread: usize,
    mut visit: impl FnMut(u64, usize, &StandardForm, &mut NodeRelaxation, &[f64], &[f64], &[usize]),
) {
    for seed in seeds {
        let inst = random_instance(base + seed, 2 + (seed as usize % spread), 2, 0.1);
        let Ok(lowered) = lower(&inst.model, &LowerOptions::default()) else { continue };
        let form = lowered.form;
        let mut relax = NodeRelaxation::new(&form).unwrap();
        let (lb0, ub0) = relax.root_box();
        let ints: Vec<usize> = (0..form.num_cols()).filter(|&j| form.columns[j].integer).collect();
        for code in 0..3usize.pow(ints.len() as u32) {
            let (lb, ub) = node_box(code, &ints, &lb0, &ub0);
            if lb.iter().zip(&ub).all(|(l, u)| l <= u) {
                visit(seed, code, &form, &mut relax, &lb, &ub, &ints);
            }
        }
    }
}

#[test]
fn every_node_bound_is_below_the_subtree_optimum() {
    let mut nodes = 0usize;
    let mut infeasible_nodes = 0usize;
    for seed in 0..40u64 {
        let nb = 2 + (seed as usize % 4); // 2..=5 binaries: 3^5 = 243 nodes at most
        let inst = random_instance(1000 + seed, nb, 2, 0.1);
        let Ok(lowered) = lower(&inst.model, &LowerOptions::default()) else { continue };
        let form = lowered.form;
        let mut relax = NodeRelaxation::new(&form).unwrap();
        let (lb0, ub0) = relax.root_box();
        let ints: Vec<usize> = (0..form.num_cols()).filter(|&j| form.columns[j].integer).collect();
        let total = 3usize.pow(ints.len() as u32);
        for code in 0..total {
            let (lb, ub) = node_box(code, &ints, &lb0, &ub0);
            let truth = if lb.iter().zip(&ub).any(|(l, u)| l > u) { None } else { enumerate_box(&form, &lb, &ub) };
            let r = relax.solve(&lb, &ub).unwrap();
            nodes += 1;
            match (r.status, truth) {
                (NodeStatus::Infeasible, None) => infeasible_nodes += 1,
                (NodeStatus::Infeasible, Some(v)) => panic!("seed {seed} node {code}: called infeasible, optimum {v}"),
                (NodeStatus::Bounded { bound, .. }, Some(v)) => {
                    assert!(bound <= v + slack(v), "seed {seed} node {code}: bound {bound} above optimum {v}")
                }
                (NodeStatus::Bounded { .. }, None) => {}
                (s, _) => panic!("seed {seed} node {code}: {s:?}"),
            }
        }
        // one solver per instance, built once and updated in place
        assert_eq!(relax.builds(), 1, "seed {seed}");
    }
    assert!(nodes > 2000 && infeasible_nodes > 100, "{nodes} nodes, {infeasible_nodes} infeasible");
}

#[test]
fn reduced_node_qps_over_the_propagated_box_bound_every_node_at_least_as_tightly() {
    // the planner's node QP (open columns only, reachable sides only, the whole propagated box)
    // at every node of the trees above: still below the subtree's optimum, infeasible only where
    // the subtree is, and never below the model-box QP's bound (it is a relaxation over a
    // smaller set; on these instances probing derives no bound the rows do not imply, so the
    // two are equal to the solver's tolerance; contact_tests compares the planner's root bounds
    // with and without the box)
    use mico_backends::bnb::RelaxationMode;
    let (mut nodes, mut infeasible_nodes) = (0usize, 0usize);
    let mut plain_nodes = Vec::new();
    for_each_node(0..40, 1000, 4, |seed, code, _, relax, lb, ub, _| {
        let r = relax.solve(lb, ub).unwrap();
        plain_nodes.push((seed, code, r.status));
    });
    let mut k = 0usize;
    for_each_node(0..40, 1000, 4, |seed, code, form, relax, lb, ub, _| {
        relax.set_mode(RelaxationMode::Reduce);
        relax.set_propagated_box(true);
        let truth = enumerate_box(form, lb, ub);
        let r = relax.solve(lb, ub).unwrap();
        let (s0, c0, plain) = plain_nodes[k].clone();
        k += 1;
        assert_eq!((s0, c0), (seed, code));
        nodes += 1;
        match (r.status, truth) {
            (NodeStatus::Infeasible, None) => infeasible_nodes += 1,
            (NodeStatus::Infeasible, Some(v)) => panic!("seed {seed} node {code}: called infeasible, optimum {v}"),
            (NodeStatus::Bounded { bound, .. }, Some(v)) => {
                assert!(bound <= v + slack(v), "seed {seed} node {code}: bound {bound} above optimum {v}");
                if let NodeStatus::Bounded { bound: b0, .. } = plain {
                    assert!(bound >= b0 - 1e-6 * b0.abs().max(1.0), "seed {seed} node {code}: {bound} below {b0}");
                }
            }
            (NodeStatus::Bounded { .. }, None) => {}
            (s, _) => panic!("seed {seed} node {code}: {s:?}"),
        }
    });
    assert!(nodes > 2000 && infeasible_nodes > 100, "{nodes} nodes, {infeasible_nodes} infeasible");
}

#[test]
fn a_parent_s_bound_over_each_child_box_is_below_the_child_s_optimum() {
    // every node of the small trees above, then each of its children (one open binary fixed,
    // the continuous columns' boxes halved towards a random side): the parent's multipliers
    // over the child's box must stay below the child's true optimum; and they must bound more
    // than the parent's own bound on some children, or the check would test nothing
    let mut rng = crate::bnb_common::Rng::new(77);
    let (mut children, mut raised) = (0usize, 0usize);
    for_each_node(0..30, 3000, 4, |seed, code, form, relax, lb, ub, ints| {
        let NodeStatus::Bounded { bound, .. } = relax.solve(lb, ub).unwrap().status else { return };
        for &j in ints.iter().filter(|&&j| lb[j] < ub[j]) {
            for v in [0.0, 1.0] {
                let (mut clb, mut cub) = (lb.to_vec(), ub.to_vec());
                clb[j] = v;
                cub[j] = v;
                for k in (0..form.num_cols()).filter(|&k| !form.columns[k].integer) {
                    if clb[k].is_finite() && cub[k].is_finite() && rng.chance(0.5) {
                        let mid = 0.5 * (clb[k] + cub[k]);
                        if rng.chance(0.5) {
                            clb[k] = mid;
                        } else {
                            cub[k] = mid;
                        }
                    }
                }
                let from_parent = relax.bound_over(&clb, &cub).expect("a bounded solve came first");
                children += 1;
                if let Some(opt) = enumerate_box(form, &clb, &cub) {
                    assert!(
                        from_parent <= opt + slack(opt),
                        "seed {seed} node {code}, column {j} at {v}: {from_parent} above the child's optimum {opt}"
                    );
                }
                raised += usize::from(from_parent > bound + slack(bound));
            }
        }
    });
    assert!(children > 1000 && raised > 100, "{children} children, {raised} bounded above their parent");
}

#[test]
fn root_bound_is_below_the_optimum_across_random_instances() {
    let mut checked = 0;
    for seed in 0..120u64 {
        let inst = random_instance(5000 + seed, 1 + (seed as usize % 8), 1 + (seed as usize % 3), 0.1);
        let Ok(lowered) = lower(&inst.model, &LowerOptions::default()) else { continue };
        let form = lowered.form;
        let Some(opt) = enumerate(&form) else { continue };
        let mut relax = NodeRelaxation::new(&form).unwrap();
        let (lb, ub) = relax.root_box();
        match relax.solve(&lb, &ub).unwrap().status {
            NodeStatus::Bounded { bound, primal } => {
                assert!(bound <= opt + slack(opt), "seed {seed}: root bound {bound} above optimum {opt}");
                // and tight at the relaxation's own optimum
                if let Some(pv) = primal {
                    assert!(
                        bound <= pv + slack(pv) && bound >= pv - 1e-5 * pv.abs().max(1.0),
                        "seed {seed}: {bound} vs {pv}"
                    );
                }
                checked += 1;
            }
            s => panic!("seed {seed}: {s:?}"),
        }
    }
    assert!(checked > 80, "{checked}");
}

#[test]
fn update_in_place_rebuild_and_reduce_give_the_same_bounds() {
    use mico_backends::bnb::RelaxationMode;
    let inst = random_instance(77, 6, 3, 0.0);
    let form = lower(&inst.model, &LowerOptions::default()).unwrap().form;
    let mut a = NodeRelaxation::new(&form).unwrap();
    let mut b = NodeRelaxation::new(&form).unwrap();
    b.set_mode(RelaxationMode::Rebuild);
    let mut c = NodeRelaxation::new(&form).unwrap();
    c.set_mode(RelaxationMode::Reduce);
    let (lb0, ub0) = a.root_box();
    let ints: Vec<usize> = (0..form.num_cols()).filter(|&j| form.columns[j].integer).collect();
    let mut solved = 0u64;
    for k in 0..ints.len() {
        let (mut lb, mut ub) = (lb0.clone(), ub0.clone());
        ub[ints[k]] = 0.0;
        lb[ints[(k + 1) % ints.len()]] = 1.0;
        let (ra, rb, rc) = (a.solve(&lb, &ub).unwrap(), b.solve(&lb, &ub).unwrap(), c.solve(&lb, &ub).unwrap());
        match (ra.status, rb.status, rc.status) {
            (
                NodeStatus::Bounded { bound: x, .. },
                NodeStatus::Bounded { bound: y, .. },
                NodeStatus::Bounded { bound: w, .. },
            ) => {
                solved += 1;
                assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "{x} vs {y}");
                // the reduced QP is another problem with the same optimum: equal to the solver's
                // tolerance, not to the last digit
                assert!((x - w).abs() <= 1e-6 * x.abs().max(1.0), "{x} vs reduced {w}")
            }
            (x, y, w) => assert_eq!((x.clone(), x), (y, w)),
        }
    }
    assert_eq!(a.builds(), 1);
    // a rebuild per solved node (nodes infeasible by propagation need no solve)
    assert!(solved > 0 && b.builds() >= solved, "{solved} solved, {} builds", b.builds());
    assert!(c.builds() >= solved, "{solved} solved, {} reduced builds", c.builds());
}

#[test]
fn solves_stopped_at_an_iteration_cap_still_give_valid_bounds() {
    // strong branching ranks candidates by capped solves: their bounds must stay below the
    // node's true optimum, only weaker
    let (mut capped, mut finite) = (0usize, 0usize);
    for_each_node(0..15, 2000, 3, |seed, code, form, relax, lb, ub, _| {
        let Some(truth) = enumerate_box(form, lb, ub) else { return };
        for cap in [1u32, 3, 6] {
            relax.set_iteration_cap(Some(cap));
            let r = relax.solve(lb, ub).unwrap();
            assert!(r.iterations <= u64::from(cap) + 1, "seed {seed} node {code}: {} iterations", r.iterations);
            match r.status {
                NodeStatus::Bounded { bound, .. } => {
                    assert!(bound <= truth + slack(truth), "seed {seed} node {code} cap {cap}: {bound} > {truth}");
                    finite += usize::from(bound.is_finite());
                }
                NodeStatus::Infeasible => panic!("seed {seed} node {code} cap {cap}: infeasible, optimum {truth}"),
                s => panic!("seed {seed} node {code} cap {cap}: {s:?}"),
            }
            capped += 1;
        }
        relax.set_iteration_cap(None);
    });
    assert!(capped > 300 && finite > 100, "{capped} capped solves, {finite} finite bounds");
}
