//! Criterion benchmarks of the core: right-hand-side evaluations, the RK4
//! ensemble of 10⁶ Case I trajectories, and DP5(4) on the paper's Case I run.
//!
//! `cargo bench -p casimir-core` prints times and throughputs;
//! `scripts/bench_compare.sh` prints the same figures next to a C `-O3
//! -march=native` loop and SciPy's DOP853, measured in one run.

use std::hint::black_box;

use casimir_core::ensemble::Ensemble;
use casimir_core::trajectory::sample;
use casimir_core::{Case, Dp54, Integrator, RigidBody, VectorField};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn paper_body() -> RigidBody {
    RigidBody::new([4.0, 1.5, 1.0], Case::I, 1.0).expect("valid")
}

fn rhs(c: &mut Criterion) {
    let body = paper_body();
    let mut group = c.benchmark_group("rhs");
    group.throughput(Throughput::Elements(1));
    group.bench_function("rigid body Case I", |b| {
        let x = [-0.1, 0.2, 0.175];
        b.iter(|| body.eval(black_box(&x)));
    });
    group.finish();
}

fn ensemble(c: &mut Criterion) {
    let body = paper_body();
    let n = 1_000_000;
    let steps = 10;
    let mut group = c.benchmark_group("ensemble rk4, 10^6 particles x 10 steps");
    group.sample_size(10);
    group.throughput(Throughput::Elements((n * steps) as u64));
    let threads = std::thread::available_parallelism().map_or(1, |p| p.get());
    for t in [1, threads] {
        let mut ens = Ensemble::benchmark(n);
        group.bench_function(format!("{t} thread(s)"), |b| {
            b.iter(|| ens.rk4(&body, 0.01, steps, t))
        });
    }
    group.finish();
}

fn dp54(c: &mut Criterion) {
    let body = paper_body();
    let x0 = [-0.1, 0.2, 0.175];
    let mut probe = Dp54::new(1e-10, 1e-12);
    sample(&body, &mut probe, &x0, &[200.0], |_, _| {}).expect("integrates");
    let work = probe.work();
    eprintln!(
        "dp54, paper Case I to t = 200 at rtol 1e-10, atol 1e-12: {} RHS evaluations, {} steps ({} rejected)",
        work.rhs_evals, work.steps, work.rejected
    );
    c.bench_function("dp54 paper Case I to t = 200, rtol 1e-10", |b| {
        b.iter(|| {
            let mut integrator = Dp54::new(1e-10, 1e-12);
            let mut end = x0;
            sample(&body, &mut integrator, black_box(&x0), &[200.0], |_, x| {
                end = *x
            })
            .expect("integrates");
            end
        });
    });
}

criterion_group!(benches, rhs, ensemble, dp54);
criterion_main!(benches);
