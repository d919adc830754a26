//! One Newton iteration (assembly of energy, gradient and Hessian + numeric LDL^T
//! factorization + solve) for a single rod of 1e2 .. 1e5 edges.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rodnet::evaluation::Derivatives;
use rodnet::evaluation::System;

/// A naturally helical rod (one turn per 100 edges, so the geometry per edge is the
/// same at every size), clamped at both ends, its top moved down.
fn rod(edges: usize) -> (rodnet::structure::Structure, rodnet::structure::State) {
    let turns = edges as f64 / 100.0;
    let text = format!(
        r#"{{"rods": [{{"name": "H", "shape": {{"helix": {{"radius": 0.1, "pitch": 0.3, "turns": {turns}}}}}}}],
  "supports": [{{"rod": "H", "end": "start", "translation": "fixed", "rotation": "clamped"}},
               {{"rod": "H", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [0, 0, -0.1]}}],
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "initial"}},
  "mesh": {{"edges": {edges}}}}}"#
    );
    let scene = rodnet::scene::parse(text.as_bytes()).expect("scene");
    let pb = rodnet::driver::problem(&scene).expect("problem");
    (pb.structure, pb.state)
}

fn newton_iteration(c: &mut Criterion) {
    let mut g = c.benchmark_group("newton_iteration");
    g.sample_size(10);
    for edges in [100usize, 1_000, 10_000, 100_000] {
        let (s, mut st) = rod(edges);
        st.set_lambda(&s, 0.1);
        let mut sys = System::new(&s);
        g.throughput(Throughput::Elements(sys.n_unknowns() as u64));
        g.bench_with_input(BenchmarkId::from_parameter(edges), &edges, |b, _| {
            b.iter(|| {
                let ev = sys.evaluate(&st, Derivatives::Hessian);
                let vals = sys.kkt_values(&ev, &st.multipliers, 0.0);
                sys.fact.factor(&vals).expect("factorization");
                let rhs = sys.rhs(&ev, &st.multipliers);
                sys.fact.solve(&vals, &rhs)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, newton_iteration);
criterion_main!(benches);
