//! Benchmarks of the `bnb` backend on generated MIQPs of growing size:
//!
//! - `relaxation/*`: one node relaxation (propagation, Clarabel QP, dual bound), updating the
//!   solver in place against rebuilding it, versus relaxation size;
//! - `solve/*`: complete solves (default settings);
//! - a throughput table (nodes per second against relaxation size, heuristics off, a fixed node
//!   budget, median of 5 runs) printed to stderr before the criterion groups.
//!
//! Run with `cargo bench -p mico-backends --no-default-features --features clarabel --bench bnb`.

#[path = "../tests/backends_tests/bnb_common/mod.rs"]
mod bnb_common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mico_backends::bnb::{solve_with_mode, NodeRelaxation, RelaxationMode};
use mico_backends::options::{Branching, NodeSelection};
use mico_backends::SolveOptions;
use mico_dsl::{lower, LowerOptions, StandardForm};
use std::hint::black_box;
use std::time::Instant;

fn form_of(m: &mico_dsl::Model) -> StandardForm {
    lower(m, &LowerOptions::default()).expect("lower").form
}

/// Planner-like instances: `t` points, 6 regions each.
fn region_forms() -> Vec<(String, StandardForm)> {
    [5usize, 10, 20, 40, 80]
        .iter()
        .map(|&t| (format!("regions{t}x6"), form_of(&bnb_common::regions(t, 6, 1))))
        .collect()
}

fn size(form: &StandardForm) -> String {
    format!("{} cols, {} rows, {} int", form.num_cols(), form.num_rows(), form.num_integer())
}

/// Boxes that fix binary `k` to 0 in turn (so every solve has different data).
fn boxes(form: &StandardForm, relax: &NodeRelaxation) -> Vec<(Vec<f64>, Vec<f64>)> {
    let (lb, ub) = relax.root_box();
    let ints: Vec<usize> = (0..form.num_cols()).filter(|&j| form.columns[j].integer).collect();
    ints.iter()
        .take(16)
        .map(|&j| {
            let mut u = ub.clone();
            u[j] = 0.0;
            (lb.clone(), u)
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Prints nodes/s against relaxation size, and the time of one relaxation (median of 5).
fn throughput_table() {
    eprintln!(
        "\n{:<14} {:>34} {:>12} {:>12} {:>12} {:>10}",
        "instance", "size", "relax (ms)", "rebuild (ms)", "nodes/s", "iter/node"
    );
    for (name, form) in region_forms() {
        let mut relax = NodeRelaxation::new(&form).expect("relaxation");
        let bx = boxes(&form, &relax);
        let mut rebuild = NodeRelaxation::new(&form).expect("relaxation");
        rebuild.set_mode(RelaxationMode::Rebuild);
        let mut t_in = Vec::new();
        let mut t_re = Vec::new();
        for _ in 0..5 {
            let t = Instant::now();
            for (l, u) in &bx {
                black_box(relax.solve(l, u).expect("solve"));
            }
            t_in.push(t.elapsed().as_secs_f64() * 1e3 / bx.len() as f64);
            let t = Instant::now();
            for (l, u) in &bx {
                black_box(rebuild.solve(l, u).expect("solve"));
            }
            t_re.push(t.elapsed().as_secs_f64() * 1e3 / bx.len() as f64);
        }
        let mut opts = SolveOptions { node_limit: Some(300), ..SolveOptions::default() };
        opts.bnb.heuristics = false;
        opts.bnb.branching = Branching::MostFractional;
        opts.bnb.node_selection = NodeSelection::BestBound;
        let mut rates = Vec::new();
        let mut ipn = 0.0;
        for _ in 0..5 {
            let r = solve_with_mode(&form, &opts, RelaxationMode::UpdateInPlace).expect("solve");
            rates.push(r.nodes as f64 / r.seconds);
            ipn = r.iterations as f64 / r.nodes.max(1) as f64;
        }
        eprintln!(
            "{:<14} {:>34} {:>12.3} {:>12.3} {:>12.0} {:>10.1}",
            name,
            size(&form),
            median(t_in),
            median(t_re),
            median(rates),
            ipn
        );
    }
    eprintln!();
}

fn relaxation(c: &mut Criterion) {
    throughput_table();
    let mut g = c.benchmark_group("relaxation");
    g.sample_size(20);
    for (name, form) in region_forms() {
        for mode in [RelaxationMode::UpdateInPlace, RelaxationMode::Rebuild] {
            let mut relax = NodeRelaxation::new(&form).expect("relaxation");
            relax.set_mode(mode);
            let bx = boxes(&form, &relax);
            let mut k = 0usize;
            g.bench_function(BenchmarkId::new(format!("{mode:?}"), &name), |b| {
                b.iter(|| {
                    let (l, u) = &bx[k % bx.len()];
                    k += 1;
                    black_box(relax.solve(l, u).expect("solve"))
                })
            });
        }
    }
    g.finish();
}

fn solve(c: &mut Criterion) {
    let mut g = c.benchmark_group("solve");
    g.sample_size(10);
    let mut cases: Vec<(String, StandardForm)> = Vec::new();
    for n in [10usize, 20, 40] {
        cases.push((format!("portfolio{n}"), form_of(&bnb_common::portfolio(n, n / 4, 1))));
    }
    for t in [4usize, 6, 8] {
        cases.push((format!("regions{t}x5"), form_of(&bnb_common::regions(t, 5, 2))));
    }
    for (name, form) in &cases {
        g.bench_with_input(BenchmarkId::from_parameter(name), form, |b, form| {
            b.iter(|| {
                black_box(
                    solve_with_mode(form, &SolveOptions::default(), RelaxationMode::UpdateInPlace).expect("solve"),
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, relaxation, solve);
criterion_main!(benches);
