//! Criterion bench: `identify` on a bench log of 10 s at 1 kHz (the bench protocol run on an HWA
//! with its Eq. 5.3 ratios off the default set, a bench's noise) with the nine ratio parameters
//! free from the default set (the target: under 10 s), and one evaluation of the model
//! with its nine sensitivities (the cost of one iteration).
//!
//! `cargo bench -p steerfeel --bench identify` (not part of CI; the machine may be shared).

#![allow(missing_docs)] // criterion's macros generate undocumented functions

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use steerfeel::identify::{
    bench_protocol, evaluate, protocol_inputs, simulate_bench, BenchNoise, ProtocolConfig, ScalingCheck,
    BENCH_TOLERANCES,
};
use steerfeel::{identify, IdentifyConfig, Parameters, ScalingRatio, SystemKind};

fn bench(c: &mut Criterion) {
    let base = Parameters::embedded();
    let table = bench_protocol(&base, &ProtocolConfig::for_params(&base)).unwrap();
    let mut truth = base.clone();
    for (i, r) in ScalingRatio::ALL.into_iter().enumerate() {
        truth.set_ratio(r, [0.8, 1.25][i % 2]).unwrap();
    }
    let config = IdentifyConfig {
        free: ScalingRatio::ALL
            .iter()
            .map(|r| format!("hwa.{}.{}", r.section(), r.key()))
            .collect(),
        scaling_check: Some(ScalingCheck { samples: 0, seed: 1 }),
        ..IdentifyConfig::default()
    };
    let log = simulate_bench(
        SystemKind::Hwa,
        &truth,
        &protocol_inputs(&table),
        table.times(),
        &BenchNoise::bench(SystemKind::Hwa),
        1,
        BENCH_TOLERANCES,
    )
    .unwrap();
    let logs = [log];
    let mut group = c.benchmark_group("identify");
    group.sample_size(10).measurement_time(Duration::from_secs(20));
    group.bench_function("evaluation, 10 s at 1 kHz, 9 sensitivities", |b| {
        b.iter(|| evaluate(SystemKind::Hwa, &base, &config.free, &logs, config.tolerances).unwrap())
    });
    group.sample_size(10).measurement_time(Duration::from_secs(120));
    group.bench_function("hwa, 10 s at 1 kHz, 9 free", |b| {
        b.iter(|| identify(SystemKind::Hwa, &base, &logs, &config).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
