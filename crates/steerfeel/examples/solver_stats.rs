//! Step counts, time and final steering wheel angle of one 5 s EPS run per solver and tolerance.
//!
//! `cargo run --release -p steerfeel --example solver_stats`

use std::time::Instant;

use steerfeel::{Dopri5, Eps, Inputs, Parameters, Rk4, Rodas4, Sampling, Signal};

fn main() {
    let p = Parameters::embedded();
    let eps = Eps::new(p.eps, Inputs::motor(Signal::pulse(4.5, 0.125)));
    let sampling = Sampling {
        t_end: 5.0,
        interval: 1e-3,
    };
    let t0 = Instant::now();
    let reference = Rk4 { dt: 1e-6 }
        .integrate(&eps, [0.0; 10], sampling, |_, _, _| {})
        .unwrap()[0];
    println!(
        "rk4 dt 1e-6: theta_sw(5 s) = {reference:.12} ({:.1} ms)",
        t0.elapsed().as_secs_f64() * 1e3
    );
    let t0 = Instant::now();
    let r = Rk4 { dt: 1e-5 }
        .integrate(&eps, [0.0; 10], sampling, |_, _, _| {})
        .unwrap()[0];
    println!(
        "rk4 dt 1e-5: {r:.12} rel {:.2e} ({:.2} ms)",
        (r - reference).abs() / reference.abs(),
        t0.elapsed().as_secs_f64() * 1e3
    );
    for rtol in [1e-4, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10] {
        for atol_factor in [1e-2, 1e-4] {
            let atol = rtol * atol_factor;
            let t0 = Instant::now();
            let (x, s) = Dopri5::new(rtol, atol)
                .unwrap()
                .integrate_with_stats(&eps, [0.0; 10], sampling, |_, _, _| {})
                .unwrap();
            let dt = t0.elapsed().as_secs_f64() * 1e3;
            println!(
                "dopri5 rtol {rtol:e} atol {atol:e}: rel {:.2e} steps {} rej {} ({dt:.2} ms)",
                (x[0] - reference).abs() / reference.abs(),
                s.accepted,
                s.rejected
            );
            let t0 = Instant::now();
            let (x, s) = Rodas4::new(rtol, atol)
                .unwrap()
                .integrate_with_stats(&eps, [0.0; 10], sampling, |_, _, _| {})
                .unwrap();
            let dt = t0.elapsed().as_secs_f64() * 1e3;
            println!(
                "rodas4 rtol {rtol:e} atol {atol:e}: rel {:.2e} steps {} rej {} ({dt:.2} ms)",
                (x[0] - reference).abs() / reference.abs(),
                s.accepted,
                s.rejected
            );
        }
    }
}
