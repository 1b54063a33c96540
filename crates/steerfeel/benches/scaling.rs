//! Criterion bench: the fast scaling coefficient s* — one parameter set, and a batch of 16 sets
//! with HWA ratios spread over [0.5, 2] in parallel (rayon), whose time over 16 gives s* per
//! second on this machine.
//!
//! `cargo bench -p steerfeel --bench scaling` (not part of CI; the machine may be shared).

#![allow(missing_docs)] // criterion's macros generate undocumented functions

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rayon::prelude::*;
use steerfeel::{scaling_coefficient, Parameters, ScalingConfig};

const PATHS: [&str; 9] = [
    "hwa.motor.inertia",
    "hwa.worm.inertia",
    "hwa.column.inertia",
    "hwa.steering_wheel.inertia",
    "hwa.motor.shaft_stiffness",
    "hwa.torsion_bar.stiffness",
    "hwa.motor.damping",
    "hwa.motor.shaft_damping",
    "hwa.steering_wheel.damping",
];

/// 16 sets, ratio 2^(u - 1/2) x 2 for a fixed low-discrepancy u per key (in [0.5, 2]).
fn batch() -> Vec<Parameters> {
    (0..16)
        .map(|i| {
            let mut p = Parameters::embedded();
            for (k, path) in PATHS.iter().enumerate() {
                let u = ((i * 7 + k * 5) % 16) as f64 / 15.0; // in [0, 1]
                let ratio = 2f64.powf(2.0 * u - 1.0);
                let v = p.get(path).unwrap();
                p.set(path, v * ratio).unwrap();
            }
            p
        })
        .collect()
}

fn scaling(c: &mut Criterion) {
    let config = ScalingConfig::default();
    let default = Parameters::embedded();
    let mut g = c.benchmark_group("scaling");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("one_set_default", |b| {
        b.iter(|| scaling_coefficient(&default, &config).unwrap().scaling_coefficient)
    });
    let sets = batch();
    g.throughput(Throughput::Elements(sets.len() as u64));
    g.bench_function("batch_16_sets_parallel", |b| {
        b.iter(|| {
            sets.par_iter()
                .map(|p| scaling_coefficient(p, &config).map_or(f64::NAN, |r| r.scaling_coefficient))
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(benches, scaling);
criterion_main!(benches);
