//! Criterion bench: `simulate` (a recorded trajectory, 1 ms samples) of each model for 1 s with
//! the default solver.
//!
//! `cargo bench -p steerfeel --bench simulate` (not part of CI; the machine may be shared).

#![allow(missing_docs)] // criterion's macros generate undocumented functions

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use steerfeel::{simulate, Eps, Hwa, Inputs, Parameters, Rwa, Sampling, Signal, SolverConfig};

fn models(c: &mut Criterion) {
    let p = Parameters::embedded();
    let inputs = Inputs::motor(Signal::pulse(4.5, 0.125));
    let (eps, hwa, rwa) = (Eps::new(*p.eps()), Hwa::new(*p.hwa()), Rwa::new(*p.rwa()));
    let s = Sampling {
        t_end: 1.0,
        interval: 1e-3,
    };
    let solver = SolverConfig::default();
    let mut g = c.benchmark_group("simulate_1s_default_solver");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("eps", |b| b.iter(|| simulate(&eps, &inputs, solver, s).unwrap().len()));
    g.bench_function("hwa", |b| b.iter(|| simulate(&hwa, &inputs, solver, s).unwrap().len()));
    g.bench_function("rwa", |b| b.iter(|| simulate(&rwa, &inputs, solver, s).unwrap().len()));
    g.finish();
}

criterion_group!(benches, models);
criterion_main!(benches);
