//! Speed benchmarks of the assembly problem (`cargo bench --bench assembly`):
//! - one Newton iteration (assembly of E, gradient and Hessian into the KKT
//!   values; numeric LDL^T factorization; solve; and all three), for the 8-rod
//!   assembly growing along the rods (m = 64, 512, 4096: about 1.6e4 to 1.05e6
//!   unknowns) and growing in pairs (p = 4, 8, 16, 32 at m = 8);
//! - the Fig. 9 workload: each end case, eps 0 -> -0.5 in 50 steps, m = 8 and 16;
//! - Newton against L-BFGS on the clamped elastica (64 edges, Delta/L = 0.1).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rodnet::evaluation::Derivatives;
use rodnet::evaluation::System;
use rodnet::scene::workloads::{case_scene, elastica_scene};

fn problem(text: &str) -> rodnet::driver::Problem {
    let scene = rodnet::scene::parse(text.as_bytes()).expect("scene");
    rodnet::driver::problem(&scene).expect("problem")
}

fn assembly_text(pairs: usize, m: usize) -> String {
    case_scene(3, m, 25).replace("\"pairs\": 4", &format!("\"pairs\": {pairs}"))
}

fn iteration_parts(c: &mut Criterion, group: &str, cases: &[(usize, usize)]) {
    let mut g = c.benchmark_group(group);
    g.sample_size(10);
    for &(pairs, m) in cases {
        let pb = problem(&assembly_text(pairs, m));
        let mut st = pb.state.clone();
        st.set_lambda(&pb.structure, 0.1);
        let mut sys = System::new(&pb.structure);
        let n = sys.n_unknowns();
        g.throughput(Throughput::Elements(n as u64));
        let id = format!("p{pairs}_m{m}_{n}");
        let ev = sys.evaluate(&st, Derivatives::Hessian);
        let vals = sys.kkt_values(&ev, &st.multipliers, 0.0);
        let rhs = sys.rhs(&ev, &st.multipliers);
        g.bench_with_input(BenchmarkId::new("assembly", &id), &n, |b, _| {
            b.iter(|| {
                let ev = sys.evaluate(&st, Derivatives::Hessian);
                sys.kkt_values(&ev, &st.multipliers, 0.0)
            })
        });
        g.bench_with_input(BenchmarkId::new("factorization", &id), &n, |b, _| {
            b.iter(|| sys.fact.factor(&vals).is_ok())
        });
        g.bench_with_input(BenchmarkId::new("solve", &id), &n, |b, _| {
            b.iter(|| sys.fact.solve(&vals, &rhs))
        });
        g.bench_with_input(BenchmarkId::new("iteration", &id), &n, |b, _| {
            b.iter(|| {
                let ev = sys.evaluate(&st, Derivatives::Hessian);
                let v = sys.kkt_values(&ev, &st.multipliers, 0.0);
                sys.fact.factor(&v).expect("factorization");
                sys.fact.solve(&v, &sys.rhs(&ev, &st.multipliers))
            })
        });
    }
    g.finish();
}

fn along_rods(c: &mut Criterion) {
    iteration_parts(
        c,
        "newton_iteration_along_rods",
        &[(4, 64), (4, 512), (4, 4096)],
    );
}

fn in_pairs(c: &mut Criterion) {
    iteration_parts(
        c,
        "newton_iteration_in_pairs",
        &[(4, 8), (8, 8), (16, 8), (32, 8)],
    );
}

fn solve(text: &str) -> rodnet::results::Results {
    let scene = rodnet::scene::parse(text.as_bytes()).expect("scene");
    rodnet::driver::solve(&scene, None, false, |_| {}).expect("solve")
}

fn fig9_workload(c: &mut Criterion) {
    let mut g = c.benchmark_group("fig9_workload_50_steps");
    g.sample_size(10);
    for m in [8usize, 16] {
        for case in 1..=4u32 {
            let text = case_scene(case, m, 50);
            g.bench_with_input(BenchmarkId::new(format!("case{case}"), m), &m, |b, _| {
                b.iter(|| solve(&text))
            });
        }
    }
    g.finish();
}

fn newton_vs_lbfgs(c: &mut Criterion) {
    let mut g = c.benchmark_group("newton_vs_lbfgs_elastica_64");
    g.sample_size(10);
    for method in ["newton", "lbfgs"] {
        let text = elastica_scene(64, 0.1, 10, method);
        g.bench_with_input(BenchmarkId::from_parameter(method), &method, |b, _| {
            b.iter(|| solve(&text))
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    along_rods,
    in_pairs,
    fig9_workload,
    newton_vs_lbfgs
);
criterion_main!(benches);
