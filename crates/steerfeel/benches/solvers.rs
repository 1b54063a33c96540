//! Criterion benches: the EPS right-hand side, one RK4 step, and one 5 s EPS run per solver.
//!
//! The models take their inputs at the right-hand side now; the kernels evaluate the pulse
//! signals there as the models did inside theirs before, so each bench measures the same work.
//!
//! `cargo bench -p steerfeel --bench solvers` (not part of CI; the machine may be shared).

#![allow(missing_docs)] // criterion's macros generate undocumented functions

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use steerfeel::{
    integrate, Dopri5, Eps, EpsPorts, InputSource, Inputs, Parameters, Rk4, Rodas4, Sampling, Signal, SolverConfig,
    System,
};

fn eps() -> Eps {
    Eps::new(*Parameters::embedded().eps())
}

fn pulse() -> Inputs {
    Inputs::motor(Signal::pulse(4.5, 0.125))
}

const FIVE_SECONDS: Sampling = Sampling {
    t_end: 5.0,
    interval: 1e-3,
};

fn kernels(c: &mut Criterion) {
    let eps = eps();
    let inputs = pulse();
    // A state in mid-motion (both flanks loaded differently, sliding).
    let x = integrate(
        &mut Rk4 { dt: 1e-5 }.stepper(),
        &eps,
        &inputs,
        [0.0; 10],
        Sampling {
            t_end: 0.1,
            interval: 0.1,
        },
        |_, _, _| {},
    )
    .unwrap();
    // The right-hand side with its inputs: the three signals at t, then the model.
    let rhs = |t: f64, x: &[f64; 10], dx: &mut [f64; 10]| {
        let u: EpsPorts = inputs.value(t);
        eps.rhs(t, x, &u, dx);
    };
    c.bench_function("eps_rhs", |b| {
        let mut dx = [0.0; 10];
        b.iter(|| {
            rhs(black_box(0.05), black_box(&x), &mut dx);
            black_box(dx)
        })
    });
    // The same state with slow sliding (C v ~ 0.5: tanh not saturated, as near reversals).
    let mut x_slow = x;
    let v = eps.contact().sliding_velocity(x[7], x[6]);
    x_slow[7] -= (v - 0.5 / 185.2) / eps.contact().sliding_velocity(1.0, 0.0);
    c.bench_function("eps_rhs_slow_sliding", |b| {
        let mut dx = [0.0; 10];
        b.iter(|| {
            rhs(black_box(0.05), black_box(&x_slow), &mut dx);
            black_box(dx)
        })
    });
    c.bench_function("eps_rk4_step", |b| {
        let mut y = x;
        b.iter(|| {
            Rk4::step(&eps, &inputs, black_box(0.05), 1e-5, 0.05 + 1e-5, &mut y);
            y = black_box(y);
        })
    });
    // 1000 steps back to back, as in a run (no observer between them).
    c.bench_function("eps_rk4_1000_steps", |b| {
        b.iter(|| {
            let mut y = x;
            let mut t = 0.05;
            for _ in 0..1000 {
                Rk4::step(&eps, &inputs, t, 1e-5, t + 1e-5, &mut y);
                t += 1e-5;
            }
            black_box(y)
        })
    });
}

fn runs(c: &mut Criterion) {
    let eps = eps();
    let inputs = pulse();
    let mut g = c.benchmark_group("eps_5s_run");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    let solvers: [(&str, SolverConfig); 8] = [
        ("rk4_dt1e-5", SolverConfig::Rk4(Rk4 { dt: 1e-5 })),
        ("rk4_dt1e-4", SolverConfig::Rk4(Rk4 { dt: 1e-4 })),
        ("dopri5_default_rtol1e-6_atol1e-8", SolverConfig::default()),
        (
            "dopri5_rtol1e-7_atol1e-9",
            SolverConfig::Dopri5(Dopri5::new(1e-7, 1e-9).unwrap()),
        ),
        (
            "dopri5_rtol1e-9_atol1e-11",
            SolverConfig::Dopri5(Dopri5::new(1e-9, 1e-11).unwrap()),
        ),
        (
            "rodas4_rtol1e-4_atol1e-6",
            SolverConfig::Rodas4(Rodas4::new(1e-4, 1e-6).unwrap()),
        ),
        (
            "rodas4_rtol1e-6_atol1e-8",
            SolverConfig::Rodas4(Rodas4::new(1e-6, 1e-8).unwrap()),
        ),
        (
            "rodas4_rtol1e-8_atol1e-10",
            SolverConfig::Rodas4(Rodas4::new(1e-8, 1e-10).unwrap()),
        ),
    ];
    for (name, solver) in solvers {
        g.bench_function(name, |b| {
            b.iter(|| {
                steerfeel::simulate(&eps, &inputs, solver, FIVE_SECONDS)
                    .unwrap()
                    .row(5000)[0]
            })
        });
    }
    // The literature set (the default when the performance issue was written): a stiffer worm
    // mode holds the explicit solvers nearer their stability limit.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../params/literature.toml");
    let literature = Parameters::from_file(std::path::Path::new(path)).unwrap();
    let eps_literature = Eps::new(*literature.eps());
    for (name, solver) in [
        ("literature_rk4_dt1e-4", SolverConfig::Rk4(Rk4 { dt: 1e-4 })),
        ("literature_dopri5_default_rtol1e-6_atol1e-8", SolverConfig::default()),
        (
            "literature_dopri5_rtol1e-7_atol1e-9",
            SolverConfig::Dopri5(Dopri5::new(1e-7, 1e-9).unwrap()),
        ),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                steerfeel::simulate(&eps_literature, &inputs, solver, FIVE_SECONDS)
                    .unwrap()
                    .row(5000)[0]
            })
        });
    }
    g.finish();
}

criterion_group!(benches, kernels, runs);
criterion_main!(benches);
