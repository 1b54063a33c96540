//! Criterion bench: the whole paper experiment (stage a, the 13-member family, the refinement).
//!
//! `cargo bench -p steerfeel --bench paper` (not part of CI; the machine may be shared).

#![allow(missing_docs)] // criterion's macros generate undocumented functions

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use steerfeel::{run_experiment, Dopri5, ExperimentConfig, NoProgress, Parameters, Rk4, SolverConfig};

fn paper(c: &mut Criterion) {
    let params = Parameters::embedded();
    let mut g = c.benchmark_group("paper");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("default_solver", |b| {
        b.iter(|| {
            run_experiment(&params, &ExperimentConfig::default(), &NoProgress)
                .unwrap()
                .best
                .amplitude
        })
    });
    g.bench_function("dopri5_rtol1e-7_atol1e-9", |b| {
        let config = ExperimentConfig {
            solver: SolverConfig::Dopri5(Dopri5::new(1e-7, 1e-9).unwrap()),
            ..ExperimentConfig::default()
        };
        b.iter(|| run_experiment(&params, &config, &NoProgress).unwrap().best.amplitude)
    });
    g.bench_function("in_range_set_default_solver", |b| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../params/in-range.toml");
        let in_range = Parameters::from_file(std::path::Path::new(path)).unwrap();
        b.iter(|| {
            run_experiment(&in_range, &ExperimentConfig::default(), &NoProgress)
                .unwrap()
                .best
                .amplitude
        })
    });
    g.bench_function("rk4_dt1e-5", |b| {
        let config = ExperimentConfig {
            solver: SolverConfig::Rk4(Rk4 { dt: 1e-5 }),
            ..ExperimentConfig::default()
        };
        b.iter(|| run_experiment(&params, &config, &NoProgress).unwrap().best.amplitude)
    });
    g.finish();
}

criterion_group!(benches, paper);
criterion_main!(benches);
