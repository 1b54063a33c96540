//! Criterion benchmarks: one 5 s EPS run under the reference pulse, and the whole paper experiment.
#![allow(missing_docs)] // criterion_group! generates undocumented items
//! Run with `cargo bench -p steerfeel` (not part of CI).

use criterion::{criterion_group, criterion_main, Criterion};
use steerfeel::{
    run_experiment, simulate, Eps, ExperimentConfig, Inputs, NoProgress, Parameters, Rk4, Sampling, Signal,
};

fn eps_run(c: &mut Criterion) {
    let p = Parameters::embedded();
    let eps = Eps::new(p.eps, Inputs::motor(Signal::pulse(4.5, 0.125)));
    let sampling = Sampling {
        t_end: 5.0,
        interval: 1e-3,
    };
    c.bench_function("eps_5s_rk4_dt1e-5", |b| {
        b.iter(|| simulate(&eps, &Rk4 { dt: 1e-5 }, sampling).unwrap())
    });
}

fn paper_run(c: &mut Criterion) {
    let p = Parameters::embedded();
    let config = ExperimentConfig::default();
    let mut group = c.benchmark_group("paper");
    group.sample_size(10);
    group.bench_function("paper_default", |b| {
        b.iter(|| run_experiment(&p, &config, &NoProgress).unwrap())
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default();
    targets = eps_run, paper_run
}
criterion_main!(benches);
